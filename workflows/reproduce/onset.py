"""The branching onset with grips that hold (``repro_onset.toml``, ``--figures onset``):
the terminal velocity against Delta up to the first branched crack in the moving window
at W = 50, the same steps on the full strip (L = 300) and at W = 100, noise below the
onset; on request, the straight steady crack's consistency limit v_c of the exact steady
state of the linearised strip (:mod:`viscocrack.analysis.steady_field`).
"""

from __future__ import annotations

import math

import numpy as np

from viscocrack.analysis import steady_field, theory
from viscocrack.analysis.files import atomic_savefig

from .data import branching_data
from .plots import PAPER_BRANCH_CR, _eta_color, _plt

def _masks(t: dict) -> dict:
    """The noise-free members per geometry, ``"W50 window"``, ``"W50 L300"``, ..."""
    win = t["window"].astype(float) > 0
    quiet = t["noise_xi"].astype(float) == 0 if "noise_xi" in t else np.ones(win.shape, bool)
    labels = np.array([f"W{int(w)} window" if wn else f"W{int(w)} L{int(l)}"
                       for w, l, wn in zip(t["W"], t["L"], win)])
    order = sorted(set(labels[quiet]), key=lambda g: (int(g.split()[0][1:]), g))
    return {g: quiet & (labels == g) for g in order}


def _subset(t: dict, mask) -> dict:
    return {k: (v[mask] if isinstance(v, np.ndarray) and v.shape[:1] == mask.shape else v)
            for k, v in t.items()}


def noise_data(t: dict) -> list[dict]:
    """Per (Delta, xi) of the noisy members: how many of the realisations branched."""
    if "noise_xi" not in t:
        return []
    xi = t["noise_xi"].astype(float)
    fin = t["status"] == "finished"
    recs = []
    for d, x in sorted({(round(float(d), 3), float(x)) for d, x, f in
                        zip(t["delta"], xi, fin) if x > 0 and f}):
        sel = fin & (xi == x) & np.isclose(t["delta"].astype(float), d, atol=5e-4)
        br = t["branched"][sel].astype(bool)
        recs.append({"delta": d, "noise_xi": x, "runs": int(sel.sum()), "branched": int(br.sum()),
                     "side_branches": [int(n) for n in t["n_side_branches"][sel]],
                     "v": [float(v) for v in t["v_cR"][sel]],
                     "seeds": [int(s) for s in t["noise_seed"][sel]]})
    return recs


def theory_onsets(etas, Ws=(50, 100)) -> dict:
    """v_c(eta0) / c_R of the exact steady state (linearised bonds) for each W; minutes
    per point at W = 50."""
    out = {}
    for W in Ws:
        vals = []
        for e in etas:
            try:
                vals.append(float(steady_field.side_branch_onset(e, W)))
            except Exception:  # noqa: BLE001 - a theory point that cannot be had is left out
                vals.append(math.nan)
        out[W] = vals
    return out


def onset_data(t: dict, with_theory: bool = False) -> dict:
    """Per geometry, :func:`~viscocrack.workflows.reproduce.data.branching_data`; the
    noise table; and, with ``with_theory`` (minutes per point: off in the reproduction,
    whose text quotes docs/steady_state.md), the steady state's v_c per eta0."""
    geo = {g: branching_data(_subset(t, m)) for g, m in _masks(t).items()}
    etas = sorted({r["eta0"] for recs in geo.values() for r in recs})
    Ws = sorted({int(g.split()[0][1:]) for g in geo})
    return {"geometries": geo, "noise": noise_data(t), "theory_eta0": etas,
            "theory_v_c": theory_onsets(etas, Ws) if with_theory else {}}


def plot_onset(res: dict, path, title: str = ""):
    """Left: v / c_R against Delta (W = 50 window: lines, o straight, X branched; L = 300:
    open squares; W = 100: diamonds).  Right: the fastest straight crack (o) and the tip
    before the first branch (X) against eta0 per geometry; the theory's v_c (dashed),
    Yoffe's 0.684 c_R and the paper's 0.7 c_R."""
    plt = _plt()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.5, 4.6))
    geo = res["geometries"]
    w0 = min((int(g.split()[0][1:]) for g in geo), default=0)

    def style(g):  # the narrowest strip's window: lines; its full strip: squares; wider: diamonds
        if g == f"W{w0} window":
            return "o", "-", 6, True
        return ("s", "none", 9, False) if g.startswith(f"W{w0} ") else ("D", "none", 7, False)

    for g, recs in geo.items():
        mk, ls, ms, main = style(g)
        for r in recs:
            c = _eta_color(r["eta0"])
            d = np.array([q["delta"] for q in r["runs"]])
            v = np.array([q["v"] for q in r["runs"]])
            b = np.array([q["branched"] for q in r["runs"]], bool)
            ax.plot(d[~b], v[~b], marker=mk, ls=ls, color=c, ms=ms, lw=1,
                    mfc=c if main else "none", label=f"eta0 {r['eta0']:g}" if main else None)
            ax.plot(d[b], np.where(np.isfinite(v[b]), v[b], 0.02), "X", color=c, ms=ms + 2,
                    mfc=c if main else "none")
            e = r["eta0"]
            if np.isfinite(r["v_straight_max"]):
                bx.plot(e, r["v_straight_max"], mk, color=c, ms=ms + 1,
                        mfc=c if main else "none")
            if np.isfinite(r["v_before_branch"]):
                bx.plot(e, r["v_before_branch"], "X", color=c, ms=ms + 2,
                        mfc=c if main else "none")
    for g in geo:
        mk, _, _, main = style(g)
        ax.plot([], [], mk, color="0.3", mfc="0.3" if main else "none", label=g)
    ax.plot([], [], "X", color="0.3", label="branched")
    yoffe = theory.yoffe_speed() / theory.wave_speed_R()
    paper = PAPER_BRANCH_CR * theory.PAPER_CR_OVER_CT / (theory.wave_speed_R() / theory.wave_speed_T())
    for a in (ax, bx):
        a.axhline(yoffe, color="gray", ls=":", lw=1.2)
        a.axhline(paper, color="k", ls="--", lw=0.8)
        a.set_ylim(0, 1.02)
        a.grid(alpha=0.3)
    etas = res.get("theory_eta0", [])
    for W, vc in res.get("theory_v_c", {}).items():
        bx.plot(etas, vc, "--", color="C0" if W == w0 else "C3", lw=1,
                label=f"steady state: v_c, W = {W}")
    bx.plot([], [], ":", color="gray", label=f"Yoffe {yoffe:.3f} c_R")
    bx.plot([], [], "--", color="k", lw=0.8, label=f"paper 0.7 c_R(paper) = {paper:.3f}")
    bx.plot([], [], "o", color="0.3", label="fastest straight crack")
    bx.plot([], [], "X", color="0.3", label="tip before the 1st branch")
    if etas and min(etas) > 0:
        bx.set_xscale("log")
        bx.set_xticks(etas)
        bx.set_xticklabels([f"{e:g}" for e in etas])
    ax.set_xlabel("Delta = sqrt(G / Gamma)")
    ax.set_ylabel("terminal velocity / c_R")
    ax.legend(fontsize=6, ncol=2, loc="lower right")
    bx.set_xlabel("eta0 [sqrt(K m)]")
    bx.set_ylabel("v / c_R")
    bx.legend(fontsize=6, loc="lower left")
    ax.set_title(title or "branching onset, grips held", fontsize=9)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path
