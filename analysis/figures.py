"""Figures of the analyses: the crack picture, stress and Cotterell-Rice maps, the
energy budget and the heat map.  Each takes the result of its analysis and either
returns a matplotlib figure or, given ``path``, writes a PNG atomically (a killed
run never leaves half a picture).  matplotlib is imported only when drawing.
"""

from __future__ import annotations

import pathlib

import numpy as np

from .energy import EnergyBudget
from .files import atomic_savefig
from .heat import HeatMap
from .readers import Events
from .readers import check_events as _check_events
from .stress import COMPONENTS, frame_index

__all__ = ["plot_crack", "plot_stress_maps", "plot_cotterell_rice", "plot_energy_budget",
           "plot_heat_map"]


def plot_stress_maps(results, frame: int = -1, *, kind: str = "elastic", where: str = "tip",
                     path=None, vmax: float | None = None):
    """sigma_xx, sigma_yy, sigma_xy maps of one frame (three panels).

    Parameters
    ----------
    results : StressField.results
    frame : int
        Index into the analysed frames.
    kind : {"elastic", "total"}
    where : {"tip", "lab"}
        Tip-frame grid or lab grid.
    path : path, optional
        Write a PNG there (atomically); otherwise return the figure.
    vmax : float, optional
        Colour range +-vmax (default: the 99th percentile of |sigma|).
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if kind not in ("elastic", "total") or where not in ("tip", "lab"):
        raise ValueError(f"kind = {kind!r}, where = {where!r}: need kind 'elastic'|'total' "
                         "and where 'tip'|'lab'")
    f = frame_index(results, frame)
    pre = "tip_" if where == "tip" else ""
    g = results[f"{pre}sigma_{kind}"][f]
    xe, ye = results[f"{pre}x_edges"], results[f"{pre}y_edges"]
    if vmax is None:
        fin = np.abs(g[np.isfinite(g)])
        vmax = float(np.percentile(fin, 99)) if fin.size else 1.0
    aspect = (ye[-1] - ye[0]) / (xe[-1] - xe[0])
    fig, axes = plt.subplots(1, 3, figsize=(10, min(9, 1.0 + 3.0 * aspect)), sharey=True)
    for k, ax in enumerate(axes):
        im = ax.pcolormesh(xe, ye, g[k], cmap="RdBu_r", vmin=-vmax, vmax=vmax, shading="flat")
        ax.set_aspect("equal")
        ax.set_title(f"sigma_{COMPONENTS[k]} ({kind})", fontsize=9)
        ax.set_xlabel("x - x_tip / a" if where == "tip" else "x / a")
    axes[0].set_ylabel("y - y_tip / a" if where == "tip" else "y / a")
    fig.colorbar(im, ax=axes, shrink=0.8, label="2D stress [K]")
    fig.suptitle(f"t = {results.time[f]:.1f}", fontsize=9)
    if path is None:
        return fig
    atomic_savefig(fig, path)
    plt.close(fig)
    return pathlib.Path(path)


def plot_cotterell_rice(results, frame: int = -1, *, kind: str = "elastic", path=None,
                        tip_frame: bool = False, ax=None, events: Events | None = None):
    """Sign map of sigma_par - sigma_perp (dark grey > 0, light grey < 0), as the
    lower panels of the paper's noise figure, with the tip marked.

    Parameters are those of :func:`plot_stress_maps`; ``tip_frame`` draws the
    tip grid instead of the lab grid.

    Parameters
    ----------
    ax : matplotlib Axes, optional
        Draw into this panel (and return it; ``path`` is then not allowed):
        several maps side by side, as ``viscocrack reproduce``'s noise_cr.png.
    events : Events, optional
        Overlay the bonds broken up to the frame's step (red dots at their
        midpoints [a]): the crack path at that time.
    """
    import matplotlib

    if path is not None:
        if ax is not None:
            raise ValueError("plot_cotterell_rice: give path (own figure) or ax (a panel), not both")
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    if kind not in ("elastic", "total"):
        raise ValueError(f"kind = {kind!r} is not allowed: need 'elastic' or 'total'")
    f = frame_index(results, frame)
    pre = "tip_" if tip_frame else ""
    cr = results[f"{pre}cr_{kind}"][f]
    xe, ye = results[f"{pre}x_edges"], results[f"{pre}y_edges"]
    sign = np.where(np.isfinite(cr), np.sign(cr), np.nan)
    fig = None
    if ax is None:
        aspect = (ye[-1] - ye[0]) / (xe[-1] - xe[0])
        fig, ax = plt.subplots(figsize=(3.6, min(10, 1.2 + 3.0 * aspect)))
    ax.pcolormesh(xe, ye, sign, cmap=ListedColormap(["0.85", "0.35"]), vmin=-1, vmax=1,
                  shading="flat")
    tip = np.asarray(results.tip[f], float)
    if events is not None and len(events):
        # the same rule as StressField: a bond counts as broken from its event's step on
        step = int(results.step[f])
        sel = (np.asarray(events.step) <= step if step >= 0 else
               np.asarray(events.time) <= results.time[f] + 1e-9 * max(1.0, abs(results.time[f])))
        shift = tip if tip_frame and np.all(np.isfinite(tip)) else np.zeros(2)
        ax.plot(np.asarray(events.x)[sel] - shift[0], np.asarray(events.y)[sel] - shift[1],
                ".", color="tab:red", ms=2, mew=0)
    mark = np.zeros(2) if tip_frame else tip
    if np.all(np.isfinite(mark)):
        ax.plot(*mark, "r^", ms=6, mfc="none")
    ax.set_aspect("equal")
    ax.set_xlabel("x - x_tip / a" if tip_frame else "x / a")
    ax.set_ylabel("y - y_tip / a" if tip_frame else "y / a")
    t = results.t_stress[f] if kind == "elastic" else results.t_stress_total[f]
    ax.set_title(f"sign of sigma_par - sigma_perp ({kind})\ndark > 0, light < 0; "
                 f"t = {results.time[f]:.0f}, T = {t:.3g}", fontsize=8)
    if fig is None:
        return ax
    fig.tight_layout()
    if path is None:
        return fig
    atomic_savefig(fig, path)
    plt.close(fig)
    return pathlib.Path(path)


def plot_energy_budget(budget: EnergyBudget, path=None):
    """Where the released energy went, over time, and the balance residual.

    Upper panel: released energy, kinetic, dissipated, broken and grip work
    (energy units); lower panel: the relative residual. Writes a PNG to
    ``path`` (atomically) or returns the figure.
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    b = budget
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6, 5), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(b.time, b.released, "k", lw=1.5, label="released (elastic given up + work)")
    ax.stackplot(b.time, b.kinetic, b.dissipated, b.broken,
                 labels=["kinetic", "dissipated (heat)", "carried by broken bonds"],
                 colors=["C0", "C3", "C2"], alpha=0.6)
    if np.any(b.grip_work != 0):
        ax.plot(b.time, b.grip_work, "C4--", label="grip work")
    if np.any(b.noise_work != 0):
        ax.plot(b.time, b.noise_work, "C5:", label="work of the noise force")
    ax.set_ylabel("energy [K a^2]")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"energy budget; grips {b.grips.split(':')[0]}", fontsize=9)
    ax2.plot(b.time, b.residual, "k", lw=0.8)
    ax2.axhline(0, color="0.6", lw=0.5)
    ax2.set_ylabel("residual")
    ax2.set_xlabel("time [sqrt(m/K)]")
    ax2.set_title(f"max |residual| = {b.residual_max:.2e} of the released energy", fontsize=8)
    fig.tight_layout()
    if path is None:
        return fig
    atomic_savefig(fig, path)
    plt.close(fig)
    return pathlib.Path(path)


def plot_heat_map(hm: HeatMap, path=None):
    """The heat map: adiabatic temperature rise (PMMA, K) per bin, lab frame, and
    the heat in the tip frame if it was computed. PNG to ``path`` or the figure."""
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    has_tip = hm.tip_heat is not None
    aspect = (hm.y_edges[-1] - hm.y_edges[0]) / (hm.x_edges[-1] - hm.x_edges[0])
    fig, axes = plt.subplots(1, 2 if has_tip else 1, figsize=(7 if has_tip else 3.8,
                                                               min(10, 1.5 + 3.0 * aspect)))
    axes = np.atleast_1d(axes)
    dT = np.where(hm.delta_T_K > 0, hm.delta_T_K, np.nan)
    fin = dT[np.isfinite(dT)]
    norm = LogNorm(vmin=max(fin.max() * 1e-4, fin.min()), vmax=fin.max()) if fin.size else None
    im = axes[0].pcolormesh(hm.x_edges, hm.y_edges, dT, cmap="inferno", norm=norm)
    fig.colorbar(im, ax=axes[0], shrink=0.7, label="adiabatic Delta T, PMMA [K]")
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("x / a")
    axes[0].set_ylabel("y / a")
    axes[0].set_title(f"heat {hm.total:.3g} K a^2 at t = {hm.time:.0f}", fontsize=8)
    if has_tip:
        th = np.where(hm.tip_heat > 0, hm.tip_heat, np.nan)
        f2 = th[np.isfinite(th)]
        n2 = LogNorm(vmin=max(f2.max() * 1e-4, f2.min()), vmax=f2.max()) if f2.size else None
        im2 = axes[1].pcolormesh(hm.tip_x_edges, hm.tip_y_edges, th, cmap="inferno", norm=n2)
        fig.colorbar(im2, ax=axes[1], shrink=0.7, label="heat per bin [K a^2]")
        axes[1].plot(0, 0, "c^", mfc="none")
        axes[1].set_aspect("equal")
        axes[1].set_xlabel("x - x_tip / a")
        axes[1].set_ylabel("y - y_tip / a")
        axes[1].set_title("tip frame", fontsize=8)
    fig.tight_layout()
    if path is None:
        return fig
    atomic_savefig(fig, path)
    plt.close(fig)
    return pathlib.Path(path)


def plot_crack(events: Events, lattice_positions=None, ax=None, *, branches=None,
               cmap: str = "viridis", size: float = 6.0, colorbar: bool = True):
    """The crack picture: broken bonds over the lattice, coloured by time.

    Parameters
    ----------
    events : Events
    lattice_positions : array_like (N, 2+) or object with ``.positions``, optional
        Node positions drawn as light grey dots (length units): e.g.
        ``Strip.positions``, an MDAnalysis ``Universe.atoms`` or an array.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure (3.2 x 8 in) is made if None.
    branches : list of Branch, optional
        From :func:`find_branches`: tips are marked (triangle: main, square:
        branch, dot: side, diamond: detached) and branch points crossed.
    cmap : str, default "viridis"
        Colour map of the breaking time.
    size : float, default 6
        Marker size of the broken bonds (points^2).
    colorbar : bool, default True
        Add a colour bar "time of breaking".

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    _check_events(events)
    if ax is None:
        _, ax = plt.subplots(figsize=(3.2, 8))
    if lattice_positions is not None:
        p = getattr(lattice_positions, "positions", lattice_positions)
        p = np.asarray(p, dtype=float)
        ax.plot(p[:, 0], p[:, 1], ",", color="0.75", zorder=0)
    if len(events):
        sc = ax.scatter(events.x, events.y, c=events.time, s=size, cmap=cmap, zorder=2)
        if colorbar:
            ax.figure.colorbar(sc, ax=ax, label="time of breaking")
    marks = {"main": "^", "branch": "s", "side": "o", "detached": "D"}
    for b in branches or []:
        ax.plot(*b.tip, marks[b.kind], mfc="none", mec="red", ms=7, zorder=3)
        if b.kind != "main":
            ax.plot(*b.start, "x", color="red", ms=6, zorder=3)
    ax.set_aspect("equal")
    ax.set_xlabel("x / a")
    ax.set_ylabel("y / a")
    return ax
