"""The reproduction figures, each drawn from the numbers of
:mod:`viscocrack.workflows.reproduce.data` and written atomically."""

from __future__ import annotations

import math
import pathlib

import numpy as np

from viscocrack.analysis import theory
from viscocrack.analysis.figures import plot_cotterell_rice
from viscocrack.analysis.files import atomic_savefig

from .data import CR_AHEAD, SEED_GROW_MARGIN, cotterell_rice_data

ETA_COLORS = {0.0: "k", 0.5: "tab:blue", 1.0: "tab:orange", 1.5: "tab:green", 2.0: "tab:red"}
PAPER_BRANCH_CR = 0.7   # the paper's branching threshold, in its own c_R (0.9325 c_T)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path, title: str = "", rect=None) -> pathlib.Path:
    """Finish a reproduction figure: optional suptitle, tight layout, written atomically
    (a killed run leaves the old picture or the new one, never half of one), closed."""
    import matplotlib.pyplot as plt

    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=rect)
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return pathlib.Path(path)


def plot_velos(curves: list[dict], path, title: str = "") -> pathlib.Path:
    """v/c_R against Delta (top) and strain (bottom), one panel per W, one colour per
    eta0: filled = straight, X = branched (the curve ends there), open red ring = the
    grips broke too, down triangle at 0 = trapped (crack never ran ahead of the seed)."""
    plt = _plt()
    Ws = sorted({c["W"] for c in curves})
    fig, axes = plt.subplots(2, max(len(Ws), 1), figsize=(4.2 * max(len(Ws), 1), 7),
                             squeeze=False, sharey=True)
    for j, W in enumerate(Ws):
        for c in (c for c in curves if c["W"] == W):
            col = ETA_COLORS.get(c["eta0"], None)
            for row, xk in ((0, "delta"), (1, "strain")):
                ax = axes[row, j]
                x, v, k = c[xk], c["v"], c["kind"]
                br = np.flatnonzero(k == "branched")
                end = br[0] + 1 if br.size else len(x)
                line = np.isfinite(v[:end]) & (k[:end] != "trapped")
                ax.plot(x[:end][line], v[:end][line], "-", color=col, lw=1)
                s = k == "straight"
                ax.plot(x[s], v[s], "o", color=col, ms=5,
                        label=f"eta0={c['eta0']:g}" if row == 0 else None)
                b = (k == "branched") | (k == "grips")
                ax.plot(x[b], v[b], "X", color=col, ms=8)
                g = c["grip_breaks"] > 0
                ax.plot(x[g], v[g], "o", mfc="none", mec="r", ms=11)
                tr = k == "trapped"
                ax.plot(x[tr], np.zeros(tr.sum()), "v", color=col, ms=6)
                nv = ~np.isfinite(v) & (k != "trapped")
                ax.plot(x[nv], np.full(nv.sum(), -0.03), "s", mfc="none", mec=col, ms=6)
        for row, xl in ((0, "Delta = sqrt(G/Gamma)"), (1, "strain eps_x")):
            ax = axes[row, j]
            ax.axhline(theory.yoffe_speed() / theory.wave_speed_R(), color="gray", ls=":", lw=1)
            ax.set_xlabel(xl)
            ax.set_title(f"W = {W}")
            ax.grid(alpha=0.3)
        axes[0, j].set_ylim(-0.06, 1.0)
        axes[1, j].set_ylim(-0.06, 1.0)
    axes[0, 0].set_ylabel("terminal velocity / c_R")
    axes[1, 0].set_ylabel("terminal velocity / c_R")
    axes[0, 0].legend(fontsize=8, loc="lower right")
    fig.suptitle((title + "\n" if title else "") + "o straight, X branched (last point), "
                 "red ring: grips broke, v at 0: trapped, open square: no terminal velocity "
                 "(arrested / fragmented); dotted: Yoffe 0.684 c_R", fontsize=9)
    return _save(fig, path)


def plot_collapse(col: dict, path, title: str = "") -> pathlib.Path:
    plt = _plt()
    fit = col["fit"]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for eta in sorted(set(col["eta0"].tolist())):
        s = col["eta0"] == eta
        c = ETA_COLORS.get(eta, None)
        u = s & col["used"]
        ax.plot(col["x"][u], col["y"][u], "o", color=c, label=f"eta0={eta:g}" if u.any() else None)
        o = s & ~col["used"]
        ax.plot(col["x"][o], col["y"][o], "o", mfc="none", color=c,
                label=None if u.any() else f"eta0={eta:g}")
    if np.isfinite(fit["slope"]):
        xx = np.linspace(min(fit["x0"], col["x"].min()) * 0.95, col["x"].max(), 50)
        ax.plot(xx, fit["slope"] * xx + fit["intercept"], "k-", lw=1,
                label=f"fit v<{fit['vmax_cR']:g} c_R: slope {fit['slope']:.3g}, "
                      f"x0 {fit['x0']:.4f}, R2 {fit['r2']:.3f}")
    ax.axvline(fit["griffith_x0"], color="gray", ls="--", lw=1,
               label=f"Griffith (eps^2 W)_0 = {fit['griffith_x0']:.4f}")
    ax.axhline(0, color="gray", lw=0.5)
    ax.set_xlabel("eps^2 W_phys  [a]   (W_phys = (W-1) sqrt(3)/2)")
    ax.set_ylabel("eta0 v / c_R")
    ax.legend(fontsize=7)
    ax.set_title((title + ": " if title else "") + "filled: fitted (straight, v < 0.3 c_R); open: not fitted",
                 fontsize=9)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_shapes(recs: list[dict], path, label, title: str = "") -> pathlib.Path:
    """Crack shapes (broken bonds, x across, y along) and tip velocity against position."""
    plt = _plt()
    n = max(len(recs), 1)
    fig, axes = plt.subplots(2, n, figsize=(2.6 * n, 8), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 1]})
    for j, r in enumerate(recs):
        ax = axes[0, j]
        ax.plot(r["x"], r["y"], ".", ms=1.5, color="k")
        for yp in r["side_positions"]:
            ax.axhline(yp, color="tab:red", lw=0.4, alpha=0.6)
        wphys = (r["W"] - 1) * math.sqrt(3) / 2
        ax.set_xlim(0, wphys * (1 + r["strain"]))
        ax.set_ylim(0, r["L"])
        ax.set_aspect("equal")
        ax.set_title(f"{label(r)}\n{r['kind']}, tips {r['n_tips']}, side {r['n_side_branches']}",
                     fontsize=8)
        ax.set_xlabel("x [a]")
        axes[1, j].plot(r["vel_pos"], r["vel_v"], "-", lw=0.8)
        axes[1, j].set_ylim(0, 1.1)
        axes[1, j].set_xlabel("tip position y [a]")
        axes[1, j].grid(alpha=0.3)
    axes[0, 0].set_ylabel("y [a]")
    axes[1, 0].set_ylabel("tip velocity / c_R")
    return _save(fig, path, title)


def plot_cotterell_rice_maps(recs: list[dict], path, title: str = "") -> pathlib.Path:
    """One panel per record of :func:`cotterell_rice_data`: the sign of the elastic
    sigma_yy - sigma_xx on the lab grid (dark > 0, light < 0, as the paper's Fig.
    f:ruido e-h) at the reported frame, the bonds broken by then (red dots), the tip
    (red triangle); titled with the fitted T-stress and the raw value at r_star."""
    plt = _plt()
    n = max(len(recs), 1)
    # panels as tall as the strip (2.6 in wide each), plus room for the titles
    aspect = (np.ptp(recs[0]["results"].y_edges) / np.ptp(recs[0]["results"].x_edges)
              if recs else 3.0)
    fig, axes = plt.subplots(1, n, figsize=(max(2.6 * n, 5.2), min(12.0, 2.2 * aspect + 2.2)),
                             squeeze=False, sharey=True)
    for ax, r in zip(axes[0], recs):
        plot_cotterell_rice(r["results"], r["frame"], ax=ax, events=r["events"])
        ax.set_title(f"xi {r['noise_xi']:g}, t = {r['time']:.0f}\n"
                     f"tip y = {r['tip_y']:.0f} a, v = {r['tip_speed_cR']:.2f} c_R\n"
                     f"T = {r['t_stress']:.4f}, cr({r['r_star']:g} a) = {r['cr_at_r_star']:.4f}\n"
                     f"dark {100 * r['positive_fraction_ahead']:.0f} % of {CR_AHEAD:g} a ahead",
                     fontsize=7)
        ax.label_outer()
    band = "-".join(f"{v:g}" for v in recs[0]["r_band"]) if recs else "?"
    fig.suptitle((title + "\n" if title else "") + "sign of sigma_yy - sigma_xx (elastic): "
                 "dark > 0, light < 0\nred dots: bonds broken by then, triangle: tip\n"
                 f"T: T-stress fitted {band} a ahead (stable if T < 0), cr: raw value [K]",
                 fontsize=8)
    return _save(fig, path, rect=(0, 0, 1, 0.95))  # room for the four-line suptitle


def _eta_color(eta: float):
    """The velos colours for eta0 <= 2; others from a fixed cycle (same eta0, same colour)."""
    if eta in ETA_COLORS:
        return ETA_COLORS[eta]
    extra = {4.0: "tab:purple", 7.0: "tab:brown", 10.0: "tab:olive"}
    return extra.get(eta, "tab:gray")


def plot_branching(recs: list[dict], path, title: str = "") -> pathlib.Path:
    """Left: branching velocity / c_R against eta0, both measures (filled circle: the
    fastest straight crack; X: tip velocity before the first branch, open when the
    grips had already started failing; grey dots: the same for the later branched
    runs), Yoffe's 0.684 c_R and the paper's 0.7 c_R.  Right: terminal velocity
    against Delta per eta0 (o straight, X branched, red ring: grips broke)."""
    plt = _plt()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.6))
    yoffe = theory.yoffe_speed() / theory.wave_speed_R()
    Ws = sorted({r["W"] for r in recs})
    marks = dict(zip(Ws, ("o", "s", "D", "^")))
    for r in recs:
        e, c, mk = r["eta0"], _eta_color(r["eta0"]), marks.get(r["W"], "o")
        later = [q for q in r["runs"] if q["branched"] and q["delta"] > r["branch_delta"]]
        ax.plot([e] * len(later), [q["v_before_branch"] for q in later], ".", color="0.6", ms=5)
        if np.isfinite(r["v_straight_max"]):
            ax.plot(e, r["v_straight_max"], mk, color=c, ms=8)
            ax.annotate(f"{r['delta_straight_max']:.2f}", (e, r["v_straight_max"]),
                        textcoords="offset points", xytext=(6, -3), fontsize=7, color=c)
        if np.isfinite(r["v_before_branch"]):
            ax.plot(e, r["v_before_branch"], "X", ms=10, mec=c,
                    mfc="none" if r["branch_grip_first"] else c)
            ax.annotate(f"{r['branch_delta']:.2f}", (e, r["v_before_branch"]),
                        textcoords="offset points", xytext=(6, -10), fontsize=7, color=c)
    ax.axhline(yoffe, color="gray", ls=":", lw=1.2, label=f"Yoffe {yoffe:.3f} c_R")
    paper = PAPER_BRANCH_CR * theory.PAPER_CR_OVER_CT / (theory.wave_speed_R() / theory.wave_speed_T())
    ax.axhline(paper, color="k", ls="--", lw=0.8,
               label=f"paper: 0.7 c_R(paper) = {paper:.3f} c_R")
    ax.plot([], [], "o", color="0.3", label="fastest straight crack (Delta)")
    ax.plot([], [], "X", color="0.3", ms=9, label="tip before 1st branch (Delta)")
    ax.plot([], [], "X", mfc="none", mec="0.3", ms=9, label="... grips already failing")
    ax.plot([], [], ".", color="0.6", label="later branched runs")
    etas = sorted({r["eta0"] for r in recs})
    if etas and min(etas) > 0:
        from matplotlib.ticker import NullFormatter

        ax.set_xscale("log")
        ax.set_xticks(etas)
        ax.set_xticklabels([f"{e:g}" for e in etas])
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("eta0  [sqrt(K m)]")
    ax.set_ylabel("v / c_R")
    ax.set_ylim(0, 1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title("branching velocity" + (f", W = {Ws[0]}" if len(Ws) == 1 else ""), fontsize=9)
    for r in recs:
        c = _eta_color(r["eta0"])
        d = np.array([q["delta"] for q in r["runs"]])
        v = np.array([q["v"] for q in r["runs"]])
        k = np.array([q["kind"] for q in r["runs"]], dtype=object)
        s = k == "straight"
        bx.plot(d[s], v[s], "o-", color=c, ms=5, lw=1, label=f"eta0={r['eta0']:g}")
        b = np.array([q["branched"] for q in r["runs"]], bool)
        bx.plot(d[b], np.where(np.isfinite(v[b]), v[b], -0.03), "X", color=c, ms=8)
        g = np.array([q["grip_breaks"] > 0 for q in r["runs"]], bool)
        bx.plot(d[g], np.where(np.isfinite(v[g]), v[g], -0.03), "o", mfc="none", mec="r", ms=11)
        other = ~s & ~b
        bx.plot(d[other], np.where(np.isfinite(v[other]), v[other], -0.03), "v", color=c, ms=6)
    bx.axhline(yoffe, color="gray", ls=":", lw=1.2)
    bx.set_xlabel("Delta = sqrt(G/Gamma)")
    bx.set_ylabel("terminal velocity / c_R")
    bx.set_ylim(-0.06, 1.0)
    bx.grid(alpha=0.3)
    bx.legend(fontsize=7, loc="lower right", ncol=2)
    bx.set_title("o straight, X branched, v other (trapped, arrested, grips); "
                 "red ring: grips broke", fontsize=8)
    return _save(fig, path, title)


def plot_seed(recs: list[dict], path, title: str = "") -> pathlib.Path:
    """Seed length against eta0: filled green circle = grows and reaches the far edge,
    open green circle = grows by >= the margin but is short of the far edge when the
    run ends (stopped, or the time limit), orange triangle = partial, red x = arrests;
    black line: the minimum seed length for self-sustained growth, bars down to the
    longest shorter seed that did not grow."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8.4, 4.8))
    style = {"grows": dict(marker="o", color="tab:green", ms=7),
             "partial": dict(marker="^", color="tab:orange", ms=7),
             "arrests": dict(marker="x", color="tab:red", ms=7, mew=1.5)}
    groups = sorted({(r["W"], r["delta"]) for r in recs})
    for gi, (W, delta) in enumerate(groups):
        rs = sorted((r for r in recs if (r["W"], r["delta"]) == (W, delta)), key=lambda r: r["eta0"])
        dx = 0.06 * (gi - (len(groups) - 1) / 2)
        for r in rs:
            for q in r["runs"]:
                st = dict(style[q["outcome"]])
                if q["outcome"] == "grows" and not q["reached_far_edge"]:
                    st["mfc"] = "none"
                ax.plot(r["eta0"] + dx, q["seed_length"], ls="none", **st)
        e = np.array([r["eta0"] for r in rs]) + dx
        lmin = np.array([r["l_min"] for r in rs])
        below = np.array([r["l_below"] for r in rs])
        ok = np.isfinite(lmin)
        ax.plot(e[ok], lmin[ok], "k-", lw=1.2,
                label=f"minimum seed, W = {W}, Delta = {delta:.2f}")
        lo = np.where(np.isfinite(below), lmin - below, 0.0)
        ax.errorbar(e[ok], lmin[ok], yerr=[lo[ok], np.zeros(ok.sum())], fmt="none",
                    ecolor="k", capsize=3, lw=0.8)
    for name, st in style.items():
        ax.plot([], [], ls="none", label=name, **st)
    ax.plot([], [], ls="none", marker="o", color="tab:green", mfc="none", ms=7,
            label="grows, short of the far edge at the end")
    ax.set_xlabel("eta0  [sqrt(K m)]")
    ax.set_ylabel("seed length  [a]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title((title + "\n" if title else "") + "seed cut stops at its length; grows: "
                 f"the crack runs >= {SEED_GROW_MARGIN:g} a beyond it (or to the far edge)",
                 fontsize=8)
    return _save(fig, path)


def noise_cr_figure(t: dict, path, tag: str = "") -> dict:
    """Draw ``path`` (noise_cr.png, :func:`plot_cotterell_rice_maps`) from the noise
    sweep's table ``t`` if any finished member has stress fields; returns its numbers
    (``members``: :func:`cotterell_rice_data` without the arrays), the members without
    fields, and ``message``: why there is no figure, or which members it lacks ("" if
    none).  A stale ``path`` from an earlier drawing is removed when nothing is drawn."""
    recs, without = cotterell_rice_data(t)
    path = pathlib.Path(path)
    n_fin = int(np.sum(t["status"] == "finished"))
    msg = ""
    if recs:
        plot_cotterell_rice_maps(recs, path,
                                 title=f"Cotterell-Rice sign maps, crack mid-strip {tag}")
        if without:
            msg = (f"{path.name}: {len(without)} of {n_fin} finished noise members have no "
                   "stress fields: " + "; ".join(f"xi {w['noise_xi']:g}: {w['reason']}"
                                                 for w in without))
    else:
        path.unlink(missing_ok=True)
        if not n_fin:
            why = "the noise sweep has no finished member"
        elif not any(w["dump"] for w in without):
            why = f"none of the {n_fin} finished noise members has atom dumps"
        else:
            why = (f"none of the {n_fin} finished noise members has stress fields ("
                   + "; ".join(f"xi {w['noise_xi']:g}: {w['reason']}" for w in without) + ")")
        msg = (f"{path.name} not drawn: {why}. The Cotterell-Rice maps need dump_every > 0 "
               "in the noise sweep file (repro_noise.toml and repro_noise_quick.toml set "
               "1000); dump_every is part of the member id, so a rerun runs new members")
    return {"figure": path.name if recs else None, "message": msg,
            "members": [{k: v for k, v in r.items() if k not in ("results", "events")}
                        for r in recs],
            "without_fields": without}
