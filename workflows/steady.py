"""``viscocrack steady``: the steady-state branch Delta(v) of forced cracks and its
consistency limit, for a set of dissipations and strip widths.

Each point is a forced crack (:class:`~viscocrack.workflows.params.CrackParams` with
``forced=True``: the crack line is cut at v, no other bond breaks), run in a moving
window until steady, a member of one sweep (so it resumes, and runs as an MPI ensemble
under ``mpiexec``).  From each member's report (:mod:`viscocrack.analysis.steady`):
the stretch at the cut s*, ``Delta(v) = Delta_applied u_th / s*``, and the ratio of
the largest off-line stretch to s* (a straight steady crack is self-consistent while
it is below 1).  The curves go to ``steady.h5`` and ``steady.json`` and are drawn in
``steady.png``.

Read off each branch (:func:`branch_features`): the trapping threshold Delta_c (the
smallest Delta of a steady crack), the smallest steady velocity (the velocity gap,
where Delta(v) has its minimum), the unstable part (dDelta/dv < 0, below it) and the
stable part, and v_c, the velocity above which the steady state is no longer
self-consistent.

Examples
--------
>>> p = SteadyParams(eta0=(1.0,), W=(50,), speeds=(0.3, 0.5))
>>> m = p.members()
>>> len(m), m[0]["forced"], round(float(m[0]["seed_speed"]) / 0.56302, 3)
(2, True, 0.3)
"""

from __future__ import annotations

import json
import math
import os
import pathlib
from dataclasses import dataclass

import numpy as np

from viscocrack.analysis import stability, steady_field, steady_theory, theory
from viscocrack.analysis.checks import as_float, as_int, require
from viscocrack.analysis.files import atomic_savefig, atomic_write, write_json

from .rundir import make_output_dir
from .sweep import read_table, run_sweep

__all__ = ["SteadyParams", "run_steady", "steady_curves", "branch_features", "plot_steady"]

_OWNER = "SteadyParams"


#: the forced cracks' integrator and seed: predicted Verlet, the seed cutting each bond at
#: its scheduled time, so that Delta(v) is converged in dt already at dt = 0.04
#: (docs/steady_state.md §10: 1.3e-4 from dt = 0.04 to 0.02, 1e-5 from 0.02 to 0.01; the W
#: = 50 sweep there was made with plain Verlet and cuts at the step, 0.3 % lower)
INTEGRATOR = "verlet_predict"
SEED_SUBSTEP = True


@dataclass(frozen=True)
class SteadyParams:
    """The forced cracks of one steady-state study (lattice units).

    Parameters
    ----------
    eta0 : tuple of float
        Dissipations, each >= 0.
    W : tuple of int
        Strip widths (nodes), even (the crack line's bonds are a type of their own).
    speeds : tuple of float
        Forced speeds in units of c_R, each in (0, 1).
    delta_applied : float
        Delta of the applied strain (the branch does not depend on it in the linear
        lattice; the geometric nonlinearity is measured by changing it).
    window_widths, advance_widths : float
        Window and crack advance in units of the strip's width W_phys.
    dt : float or None
        Time step; default min(0.02, dt_crit / 2) (dt_crit of predicted Verlet): with
        the seed cutting at the schedule Delta moves by 1.3e-4 from dt = 0.04 to 0.02
        and by 1e-5 from 0.02 to 0.01 (W = 50, eta0 = 1, 0.6 c_R).
    """

    eta0: tuple = (0.5, 1.0, 2.0)
    W: tuple = (50,)
    speeds: tuple = tuple(round(0.1 * k, 2) for k in range(1, 10))
    delta_applied: float = 1.84
    window_widths: float = 4.0
    advance_widths: float = 10.0
    dt: float | None = None

    def __post_init__(self):
        o = _OWNER
        for name in ("eta0", "W", "speeds"):
            v = getattr(self, name)
            require(o, name, v, isinstance(v, (tuple, list)) and len(v) > 0, "a non-empty list")
            object.__setattr__(self, name, tuple(v))
        for e in self.eta0:
            as_float(o, "eta0", e, 0.0, 1e3)
        for w in self.W:
            as_int(o, "W", w, 8, 10_000)
            require(o, "W", w, w % 2 == 0, "an even W (the crack line between two columns)")
        for v in self.speeds:
            as_float(o, "speeds", v, 0.0, 1.0, lo_open=True, hi_open=True,
                     need="speeds in units of c_R, 0 < v < 1")
        as_float(o, "delta_applied", self.delta_applied, 0.1, 10.0)
        as_float(o, "window_widths", self.window_widths, 1.5, 100.0)
        as_float(o, "advance_widths", self.advance_widths, 2.0, 1000.0)
        if self.dt is not None:
            as_float(o, "dt", self.dt, 0.0, 1.0, lo_open=True)

    def time_step(self, eta0: float) -> float:
        if self.dt is not None:
            return self.dt
        return min(0.02, 0.5 * stability.dt_crit_closed_form(INTEGRATOR, eta0))

    def members(self) -> list[dict]:
        """One CrackParams dict per forced crack (the sweep's members)."""
        cR = theory.wave_speed_R()
        out = []
        for W in self.W:
            width = float(theory.strip_width(W))
            strain = self.delta_applied * float(theory.griffith_strain(W))
            window = float(max(math.ceil(self.window_widths * width), 20))
            advance = float(math.ceil(self.advance_widths * width))
            for eta0 in self.eta0:
                for v in self.speeds:
                    out.append({"W": W, "eta0": eta0, "strain": strain, "forced": True,
                                "integrator": INTEGRATOR, "seed_substep": SEED_SUBSTEP,
                                "seed_speed": v * cR, "window": window, "advance": advance,
                                "dt": self.time_step(eta0),
                                "tmax": round(1.2 * advance / (v * cR) + 50.0, 1),
                                "dump_every": 0, "thermo_every": 50, "restart_every": 50000})
        return out


def _toml_value(v) -> str:
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return str(int(v)) if isinstance(v, (int, np.integer)) else str(v)


def sweep_text(params: SteadyParams, name: str = "steady") -> str:
    """The sweep file of the study (every member written out)."""
    lines = ["# forced steady cracks of viscocrack steady (workflows/steady.py)",
             "[sweep]", f'name = "{name}"',
             f'description = "forced cracks: eta0 {list(params.eta0)}, W {list(params.W)}, '
             f'v/c_R {list(params.speeds)}"', ""]
    for m in params.members():
        lines.append("[[member]]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in m.items()]
        lines.append("")
    return "\n".join(lines)


def run_steady(params: SteadyParams, output: str | os.PathLike, *, ranks_per_run: int = 1,
               progress: bool = True, mode: str = "auto", retry_failed: bool = False,
               draw_theory: bool = True) -> dict:
    """Run (or resume) the forced cracks and write the curves; returns them.  ``draw_theory``:
    draw the exact branches and v_c (:mod:`~viscocrack.analysis.steady_theory`) too."""
    out = make_output_dir(output, "steady output folder")
    path = out / "steady.toml"
    text = sweep_text(params)
    if not path.is_file() or path.read_text() != text:
        atomic_write(path, lambda p: pathlib.Path(p).write_text(text))
    folder = run_sweep(path, ranks_per_run, retry_failed, progress, output=out / "members",
                       mode=mode)
    curves = steady_curves(read_table(folder))
    write_curves(curves, out, draw_theory=draw_theory)
    return curves


# ---- the curves ---------------------------------------------------------------------------
_KEYS = ("forced_speed_cR", "forced_delta", "forced_stretch_at_cut", "forced_stretch_err",
         "forced_ratio_offline", "forced_ratio_offline_tension", "forced_ratio_line",
         "forced_offline_dy", "forced_offline_dx", "forced_drift", "strain", "dt")


def steady_curves(table: dict) -> dict:
    """Group a sweep table of forced cracks into branches: ``{(W, eta0): {key: array}}``
    sorted by speed, with :func:`branch_features` of each under ``"features"``."""
    fin = np.asarray(table["status"]) == "finished"
    curves = {}
    for W in sorted(set(np.asarray(table["W"])[fin].tolist())):
        for eta0 in sorted(set(np.asarray(table["eta0"])[fin].tolist())):
            sel = fin & (np.asarray(table["W"]) == W) & (np.asarray(table["eta0"]) == eta0)
            if not sel.any():
                continue
            c = {k: np.asarray(table[k], float)[sel] for k in _KEYS if k in table}
            order = np.argsort(c["forced_speed_cR"])
            c = {k: v[order] for k, v in c.items()}
            c["features"] = branch_features(c["forced_speed_cR"], c["forced_delta"],
                                            c["forced_ratio_offline"])
            curves[(int(W), float(eta0))] = c
    return curves


def branch_features(v, delta, ratio) -> dict:
    """Trapping threshold, velocity gap, stable part and consistency limits of a branch.

    ``v`` [c_R] increasing, ``delta`` Delta(v), ``ratio`` the off-line stretch over s*.

    - ``delta_c`` and ``v_gap``: the minimum of Delta over the self-consistent points
      (``ratio < 1``) and its velocity: the smallest steady velocity; below it
      dDelta/dv < 0 (unstable).  ``gap_resolved`` is False when the minimum is at the
      slowest point measured (then it is a bound, not a gap).
    - ``v_c``: the consistency limit above the gap, where ``ratio`` first reaches 1 on
      the way up from ``v_gap`` (linear interpolation), None if it never does;
      ``v_lo``: the same on the way down (a slow crack whose off-line bonds are the more
      stretched ones, as at eta0 = 0), None if the branch is consistent down to its end.
    - ``stable``: ``[v_gap, v_c]`` (v_c the fastest point measured when None).

    Examples
    --------
    >>> f = branch_features([0.1, 0.3, 0.5, 0.7, 0.9], [1.8, 1.4, 1.2, 1.3, 1.5],
    ...                     [1.2, 0.9, 0.8, 0.9, 1.1])
    >>> f["delta_c"], f["v_gap"], round(f["v_c"], 3), round(f["v_lo"], 3)
    (1.2, 0.5, 0.8, 0.233)
    """
    v, delta, ratio = (np.asarray(a, float) for a in (v, delta, ratio))
    ok = np.isfinite(v) & np.isfinite(delta) & np.isfinite(ratio)
    v, delta, ratio = v[ok], delta[ok], ratio[ok]
    none = {"v_c": None, "v_lo": None, "delta_c": None, "v_gap": None, "gap_resolved": False,
            "stable": [None, None]}
    cons = ratio < 1.0
    if not cons.any():
        return none
    k = int(np.argmin(np.where(cons, delta, np.inf)))

    def crossing(j_out, j_in):
        # ratio is < 1 at j_in and >= 1 at j_out, neighbours
        lo, hi = sorted((j_in, j_out))
        return float(np.interp(1.0, ratio[lo:hi + 1], v[lo:hi + 1])) if ratio[hi] > ratio[lo] \
            else float(np.interp(1.0, ratio[lo:hi + 1][::-1], v[lo:hi + 1][::-1]))

    up = np.flatnonzero(~cons[k:])
    v_c = crossing(k + int(up[0]), k + int(up[0]) - 1) if up.size else None
    down = np.flatnonzero(~cons[:k])
    v_lo = crossing(int(down[-1]), int(down[-1]) + 1) if down.size else None
    return {"v_c": v_c, "v_lo": v_lo, "delta_c": float(delta[k]), "v_gap": float(v[k]),
            "gap_resolved": bool(k > 0 and (v_lo is None or v[k - 1] > v_lo)),
            "stable": [float(v[k]), v_c if v_c is not None else float(v[k:][cons[k:]].max())]}


def write_curves(curves: dict, out: pathlib.Path, draw_theory: bool = True) -> None:
    import h5py

    def write(p):
        with h5py.File(p, "w") as h5:
            h5.attrs["schema"] = "viscocrack-steady-1"
            for (W, eta0), c in curves.items():
                g = h5.create_group(f"W{W}/eta0_{eta0:g}")
                for k, v in c.items():
                    if k != "features":
                        g.create_dataset(k, data=v)
                for k, v in c["features"].items():
                    g.attrs[k] = json.dumps(v)

    atomic_write(out / "steady.h5", write)
    write_json(out / "steady.json", [{"W": W, "eta0": eta0, **c["features"],
                                      **{k: v.tolist() for k, v in c.items() if k != "features"}}
                                     for (W, eta0), c in curves.items()])
    if curves:
        plot_steady(curves, out / "steady.png", _theory_curves(curves) if draw_theory else None)


def _theory_curves(curves: dict) -> dict:
    """The exact steady branches of the measured ones (analysis.steady_theory), for
    plot_steady: ``{(W, eta0): {"v", "delta", "v_c"}}``.  v_c (eta0 > 0 only, a few
    consistency solves of seconds each at W = 50) only where the measured branch reaches
    or nears its limit (off-line ratio >= 0.95), looked for from 0.2 c_R below it."""
    out = {}
    for (W, eta0), c in curves.items():
        v, r = (np.asarray(c[k], float) for k in ("forced_speed_cR", "forced_ratio_offline"))
        grid = np.linspace(0.05, 0.95, 10 if eta0 == 0 else 19)
        try:
            b = steady_theory.steady_branch(grid, eta0, W)
            t = {"v": b["v"], "delta": b["delta"], "v_c": None}
            near = c["features"].get("v_c") or (float(v[np.argmax(r)]) if len(v) and
                                                np.max(r) >= 0.95 else None)
            if eta0 > 0 and near is not None:
                v_from = max(float(b["v"][np.argmin(b["delta"])]), near - 0.2, 0.05)
                v_max = min(near + 0.1, 0.95)
                if v_from < v_max:
                    t["v_c"] = steady_field.side_branch_onset(
                        eta0, W, v_from=v_from, step=0.1, v_max=v_max, xtol=5e-3)
        except (RuntimeError, ValueError):
            continue        # outside the theory (W < 4 or odd, an unhandled kernel index)
        out[(W, eta0)] = t
    return out


def plot_steady(curves: dict, path, theory_curves: dict | None = None):
    """Delta against v/c_R for every branch, the inconsistent points open, v_c marked;
    below: the off-line ratio against v/c_R with the limit 1.  ``theory_curves``
    ``{(W, eta0): {"v", "delta", "v_c"}}`` (v in c_R): the exact branches, dashed, and
    their v_c (dashed vertical lines; the measured v_c dotted)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6.4, 7.2), sharex=True,
                                 gridspec_kw={"height_ratios": [2, 1]})
    for n, ((W, eta0), c) in enumerate(sorted(curves.items())):
        col = f"C{n % 10}"
        v, d, r = c["forced_speed_cR"], c["forced_delta"], c["forced_ratio_offline"]
        ok = r < 1
        ax.plot(v, d, "-", color=col, lw=0.8)
        ax.plot(v[ok], d[ok], "o", color=col, ms=4, label=f"W {W}, eta0 {eta0:g}")
        ax.plot(v[~ok], d[~ok], "o", color=col, ms=4, mfc="none")
        bx.plot(v, r, "o-", color=col, ms=3, lw=0.8)
        vc = c["features"].get("v_c")
        if vc is not None:
            bx.axvline(vc, color=col, ls=":", lw=0.8)
        if theory_curves and (W, eta0) in theory_curves:
            t = theory_curves[(W, eta0)]
            ax.plot(t["v"], t["delta"], "--", color=col, lw=0.8)
            if t.get("v_c") is not None:
                for a in (ax, bx):
                    a.axvline(t["v_c"], color=col, ls="--", lw=0.6)
    bx.axhline(1.0, color="k", lw=0.8)
    ax.set_ylabel("Delta = sqrt(G / Gamma)")
    ax.set_title("forced steady cracks: filled self-consistent, open not"
                 + ("; dashed: exact linear theory" if theory_curves else ""), fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    bx.set_xlabel("v / c_R")
    bx.set_ylabel("max off-line stretch / s*")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
