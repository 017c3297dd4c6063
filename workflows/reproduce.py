"""``viscocrack reproduce``: regenerate the figures of Pla et al., "Straight cracks in
dynamic brittle fracture", from six sweep files (``inputs/sweeps/repro_*.toml``).

* ``repro_velos``    -- Fig. f:velos: terminal velocity / c_R against Delta and strain,
  several eta0 and W, each curve ending where the crack branches;
* ``repro_escalado`` -- Fig. f:escalado: eta0 v against eps^2 W_phys, a straight line
  fitted for v < 0.3 c_R (pooled with the members of ``repro_velos``), its intercept
  compared with the Griffith prediction (eps^2 W)_0 = 2 K u_th^2 / (a (lambda + 2 mu));
* ``repro_inertial`` -- Fig. f:inertial: undamped cracks (eta0 = 0, velocity Verlet);
* ``repro_noise``    -- Fig. f:ruido: noise xi at T = 100 on eta0 = 1, W = 50: the
  crack shapes (a-d, ``noise.png``) and, from the members' atom dumps, the sign maps
  of the Cotterell-Rice quantity sigma_yy - sigma_xx with the crack mid-strip (e-h,
  ``noise_cr.png``; :func:`cotterell_rice_data`);
* ``repro_branching`` -- the branching velocity against eta0 (W = 50, L = 300; the
  paper: ~0.7 c_R, shifted only for eta0 > 7): the fastest straight crack and the tip
  velocity just before the first branch (:mod:`viscocrack.analysis.onset`);
* ``repro_seed``     -- the minimum seed length for self-sustained growth against eta0
  at Delta = 2 (the paper: it decreases with dissipation).

``--quick`` uses the ``repro_*_quick.toml`` variants (shorter strips, fewer points;
about a quarter of an hour on one core).  Every sweep is resumable: a rerun skips the members
already finished, so ``viscocrack reproduce`` after a kill only runs what is left and
just redraws the figures when nothing is.

Outputs (``-o DIR``, default ``runs/reproduce`` or ``runs/reproduce-quick``):
``DIR/<sweep name>/`` (the sweeps' folders and tables), ``DIR/velos.png``,
``DIR/escalado.png``, ``DIR/inertial.png``, ``DIR/noise.png``, ``DIR/noise_cr.png``
(when the noise members have atom dumps; otherwise a message says why not),
``DIR/branching.png``, ``DIR/seed.png`` and ``DIR/numbers.json``
(every number the figures show).

CLI wiring (in ``workflows/cli.py``)::

    from .reproduce import add_reproduce_parser, reproduce_main
    add_reproduce_parser(sub)
    ...
    if args.command == "reproduce":
        return reproduce_main(args)
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import sys

import numpy as np

from . import theory

__all__ = ["FIGURES", "sweep_file", "run_reproduction", "fit_line", "griffith_intercept",
           "classify", "velos_data", "collapse_data", "branching_data", "seed_data",
           "cotterell_rice_data", "plot_velos", "plot_collapse", "plot_shapes",
           "plot_cotterell_rice_maps", "plot_branching", "plot_seed", "noise_cr_figure",
           "make_figures", "add_reproduce_parser", "reproduce_main"]

FIGURES = ("velos", "escalado", "inertial", "noise", "branching", "seed")
COLLAPSE_VMAX = 0.3  # fit eta0 v vs eps^2 W on the straight cracks with v < 0.3 c_R
ETA_COLORS = {0.0: "k", 0.5: "tab:blue", 1.0: "tab:orange", 1.5: "tab:green", 2.0: "tab:red"}
BRANCH_WINDOW = 10.0    # [a] advance before the first branch over which its tip velocity is fitted
SEED_GROW_MARGIN = 20.0  # [a] advance beyond the end of the seed cut that counts as growth
PAPER_BRANCH_CR = 0.7   # the paper's branching threshold, in its own c_R ...
PAPER_CR_OVER_CT = 0.9325  # ... which it takes as 0.9325 c_T (ours: 0.9194 c_T)


# ---- files ------------------------------------------------------------------------------
def _sweeps_dir() -> pathlib.Path:
    """inputs/sweeps of the installed package (viscocrack/inputs) or of the source tree."""
    here = pathlib.Path(__file__).resolve().parent
    for d in (here.parent / "inputs" / "sweeps", here.parent.parent / "inputs" / "sweeps"):
        if (d / "repro_velos.toml").is_file():
            return d
    raise FileNotFoundError("inputs/sweeps/repro_velos.toml not found next to "
                            f"{here} (is viscocrack installed with its inputs?)")


def sweep_file(figure: str, quick: bool = False, folder: str | os.PathLike | None = None
               ) -> pathlib.Path:
    """The sweep file of one figure (``repro_<figure>[_quick].toml``)."""
    d = pathlib.Path(folder) if folder is not None else _sweeps_dir()
    return d / f"repro_{figure}{'_quick' if quick else ''}.toml"


def run_reproduction(output: str | os.PathLike, quick: bool = False, *, figures=FIGURES,
                     ranks_per_run: int = 1, retry_failed: bool = False, progress: bool = True,
                     mode: str = "auto", sweeps_folder=None,
                     rerun_stale: bool = False) -> dict[str, pathlib.Path]:
    """Run (or resume) the sweeps of ``figures``; returns figure -> sweep output folder."""
    from .sweep import load_sweep, run_sweep

    out = pathlib.Path(output)
    out.mkdir(parents=True, exist_ok=True)
    folders = {}
    for fig in figures:
        path = sweep_file(fig, quick, sweeps_folder)
        name = load_sweep(path).name
        folders[fig] = pathlib.Path(run_sweep(path, ranks_per_run=ranks_per_run,
                                              retry_failed=retry_failed, progress=progress,
                                              output=out / name, mode=mode,
                                              rerun_stale=rerun_stale))
    return folders


# ---- numbers ----------------------------------------------------------------------------
def fit_line(x, y) -> dict:
    """Least-squares y = slope x + intercept; also R^2 and the x-intercept x0."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    n = int(x.size)
    if n < 2 or np.ptp(x) == 0:
        return {"n": n, "slope": math.nan, "intercept": math.nan, "r2": math.nan,
                "x0": math.nan}
    slope, intercept = np.polyfit(x, y, 1)
    res = y - (slope * x + intercept)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res ** 2)) / ss_tot if ss_tot > 0 else 1.0
    return {"n": n, "slope": float(slope), "intercept": float(intercept), "r2": r2,
            "x0": float(-intercept / slope) if slope != 0 else math.nan}


def griffith_intercept(u_th: float = 0.1, K: float = 1.0, a: float = 1.0) -> float:
    """(eps^2 W_phys)_0 = 2 K u_th^2 / (a (lambda + 2 mu)): where G = Gamma (0.0154)."""
    return 2.0 * K * u_th ** 2 / (a * (theory.lame_lambda(K) + 2.0 * theory.shear_modulus(K)))


def classify(t: dict) -> np.ndarray:
    """Per row of a sweep table: "failed"/"pending"; "trapped" (the crack never ran
    ahead of the seed cut: the front moves at the seed's speed); "branched"; "grips"
    (not branched, but bonds next to the grips broke: the clamped edges failed);
    "arrested" (no terminal velocity, nothing branched: the crack stopped); or
    "straight".  A terminal velocity above 1.2 c_R (a few fragments near the far edge
    stopping the run) counts as none: see :func:`velocity_column`.

    Trapped needs both: the seed fix never saw the crack lead its cut (``seed_state``
    0; 1 means the crack outran the cut, 2 that the cut stopped at its length and the
    crack went on or not by itself) and a front no faster than 1.5 x the cut.  The
    velocity alone calls slow cracks that did outrun the cut (eta0 >= 7) trapped."""
    n = len(t["id"])
    out = np.array(["pending"] * n, dtype=object)
    cR = theory.wave_speed_R(K=1.0)
    v_all = velocity_column(t)
    state = np.asarray(t.get("seed_state", np.full(n, np.nan)), float)
    for i in range(n):
        st = str(t["status"][i])
        if st != "finished":
            out[i] = st
            continue
        v = float(v_all[i])
        seed = float(t["seed_speed"][i]) / (float(t["c_R"][i]) if np.isfinite(t["c_R"][i]) else cR)
        outran = state[i] in (1.0, 2.0)
        if not outran and np.isfinite(v) and v < 1.5 * seed:
            out[i] = "trapped"
        elif int(t["branched"][i]) == 1:
            out[i] = "branched"
        elif int(t["grip_breaks"][i]) > 0:
            out[i] = "grips"
        elif not np.isfinite(v):
            out[i] = "arrested"
        else:
            out[i] = "straight"
    return out


def velocity_column(t: dict, vmax: float = 1.2) -> np.ndarray:
    """terminal_velocity_cR with values above ``vmax`` c_R (not a crack speed) as NaN."""
    v = np.asarray(t["terminal_velocity_cR"], float).copy()
    v[~(v <= vmax)] = np.nan
    return v


def _read(folder) -> dict:
    from .sweep import read_table

    t = read_table(folder)
    t["kind"] = classify(t)
    t["v_cR"] = velocity_column(t)
    t["folder"] = np.array([str(pathlib.Path(folder) / d) for d in t["dir"]], dtype=object)
    return t


def velos_data(t: dict) -> list[dict]:
    """One record per (W, eta0) curve: Delta, strain, v/c_R, kind, sorted by Delta, and
    the branching onset (first Delta whose crack branched, the last straight v)."""
    curves = []
    keys = sorted({(int(w), float(e)) for w, e in zip(t["W"], t["eta0"])})
    for W, eta in keys:
        sel = (t["W"] == W) & (t["eta0"] == eta) & (t["status"] == "finished")
        if not np.any(sel):
            continue
        o = np.argsort(t["delta"][sel])
        c = {"W": W, "eta0": eta,
             "delta": t["delta"][sel][o], "strain": t["strain"][sel][o],
             "v": t["v_cR"][sel][o], "err": t["terminal_velocity_err_cR"][sel][o],
             "kind": t["kind"][sel][o], "grip_breaks": t["grip_breaks"][sel][o]}
        br = np.flatnonzero(c["kind"] == "branched")
        ok = np.flatnonzero(c["kind"] == "straight")
        c["branch_delta"] = float(c["delta"][br[0]]) if br.size else math.nan
        before = ok[ok < br[0]] if br.size else ok
        c["v_max_straight"] = float(c["v"][before].max()) if before.size else math.nan
        c["v_first_branched"] = float(c["v"][br[0]]) if br.size else math.nan
        run = np.flatnonzero(c["kind"] != "trapped")
        c["trapped_below_delta"] = float(c["delta"][run[0]]) if run.size else math.nan
        c["trapped_max_delta"] = (float(c["delta"][c["kind"] == "trapped"].max())
                                  if np.any(c["kind"] == "trapped") else math.nan)
        curves.append(c)
    return curves


def collapse_data(tables: list[dict], vmax: float = COLLAPSE_VMAX) -> dict:
    """x = eps^2 W_phys, y = eta0 v / c_R for every running crack (not trapped) with
    eta0 > 0; the fit uses the straight ones with v < vmax c_R."""
    xs, ys, etas, kinds = [], [], [], []
    for t in tables:
        sel = ((t["status"] == "finished") & (t["eta0"] > 0) & (t["kind"] != "trapped")
               & np.isfinite(t["v_cR"]))
        wphys = (t["W"][sel] - 1) * math.sqrt(3) / 2
        xs.append(t["strain"][sel] ** 2 * wphys)
        ys.append(t["eta0"][sel] * t["v_cR"][sel])
        etas.append(t["eta0"][sel])
        kinds.append(t["kind"][sel])
    x, y = np.concatenate(xs), np.concatenate(ys)
    eta, kind = np.concatenate(etas), np.concatenate(kinds)
    v = np.where(eta > 0, y / np.where(eta > 0, eta, 1), np.nan)
    use = (kind == "straight") & (v < vmax)
    fit = fit_line(x[use], y[use])
    fit["vmax_cR"] = vmax
    g = griffith_intercept()
    fit["griffith_x0"] = g
    fit["x0_over_griffith"] = fit["x0"] / g if np.isfinite(fit["x0"]) else math.nan
    fit["delta_c_implied"] = (math.sqrt(fit["x0_over_griffith"])
                              if np.isfinite(fit["x0_over_griffith"]) and fit["x0_over_griffith"] > 0
                              else math.nan)
    fit_all = fit_line(x[kind == "straight"], y[kind == "straight"])  # context: every straight crack
    return {"x": x, "y": y, "eta0": eta, "kind": kind, "used": use, "fit": fit,
            "fit_all_straight": fit_all}


def shape_data(t: dict) -> list[dict]:
    """Broken bonds, tip velocity and side branches of every finished member."""
    from viscocrack.analysis.readers import read_events
    from viscocrack.analysis.tips import crack_path

    import h5py

    out = []
    for i in np.flatnonzero(t["status"] == "finished"):
        d = pathlib.Path(t["folder"][i])
        ev = read_events(d / "events.txt")
        path = crack_path(ev, axis="y")
        rec = {"dir": str(d), "strain": float(t["strain"][i]), "delta": float(t["delta"][i]),
               "eta0": float(t["eta0"][i]), "noise_xi": float(t["noise_xi"][i]),
               "noise_T": float(t["noise_T"][i]), "W": int(t["W"][i]), "L": int(t["L"][i]),
               "x": np.asarray(ev.x), "y": np.asarray(ev.y),
               "v_cR": float(t["v_cR"][i]),
               "kind": str(t["kind"][i]), "branched": int(t["branched"][i]),
               "n_tips": int(t["n_tips"][i]), "n_side_branches": int(t["n_side_branches"][i]),
               "n_side_main": int(len(path.side_positions)),
               "side_positions": np.asarray(path.side_positions, float),
               "side_spacing": float(path.side_spacing),
               "grip_breaks": int(t["grip_breaks"][i]),
               "reached_far_edge": int(t["reached_far_edge"][i])}
        rec["vel_pos"] = rec["vel_v"] = np.zeros(0)
        h5 = d / "results.h5"
        if h5.is_file():
            with h5py.File(h5, "r") as f:
                if "velocity/position" in f:
                    rec["vel_pos"] = f["velocity/position"][()]
                    rec["vel_v"] = f["velocity/velocity"][()] / float(t["c_R"][i])
        out.append(rec)
    return out


def _member_events(folder):
    """Events, the strip's (xmin, xmax) and (ymin, ymax) of one member folder."""
    from viscocrack.analysis.readers import read_events, read_positions

    d = pathlib.Path(folder)
    pos = read_positions(d / "strip.data")
    return (read_events(d / "events.txt"), (float(pos[:, 0].min()), float(pos[:, 0].max())),
            (float(pos[:, 1].min()), float(pos[:, 1].max())))


def _cut_at_release(folder, y0: float) -> float:
    """Length of the seed cut [a] when the crack outran it (seed state 1, the default
    release rule), from the last thermo row; NaN if the cut was not released."""
    from viscocrack.analysis.readers import read_thermo

    th = read_thermo(pathlib.Path(folder) / "log.lammps")
    if not len(th.get("f_seed[2]", ())) or th["f_seed[2]"][-1] != 1:
        return math.nan
    return float(th["f_seed[1]"][-1]) - y0


def branching_data(t: dict, window: float = BRANCH_WINDOW) -> list[dict]:
    """One record per (W, eta0) of a branching sweep: per run (sorted by Delta) its
    kind, terminal velocity and :func:`~viscocrack.analysis.onset.branch_onset`; and
    the two measures of the branching velocity (units of c_R):

    * ``v_straight_max``: the fastest straight crack's terminal velocity among the
      runs below the first Delta whose main crack branched (``delta_straight_max``);
    * ``v_before_branch``: in that first branched run (``branch_delta``), the main
      tip's velocity over the last ``window`` a [a] before its first macroscopic
      branch; ``branch_grip_first`` says whether the grips had started failing.

    Each run also has ``cut_at_release`` [a], the length of the seed cut when the
    crack ran ahead of it (NaN if it never did).
    """
    from viscocrack.analysis.onset import branch_onset

    recs = []
    keys = sorted({(int(w), float(e)) for w, e in zip(t["W"], t["eta0"])})
    for W, eta in keys:
        sel = np.flatnonzero((t["W"] == W) & (t["eta0"] == eta) & (t["status"] == "finished"))
        if not sel.size:
            continue
        sel = sel[np.argsort(t["delta"][sel], kind="stable")]
        runs = []
        for i in sel:
            ev, gx, (y0, _) = _member_events(t["folder"][i])
            ons = branch_onset(ev, grip_x=gx, window=window)
            cR = float(t["c_R"][i])
            runs.append({"delta": float(t["delta"][i]), "strain": float(t["strain"][i]),
                         "dt": float(t["dt"][i]), "kind": str(t["kind"][i]),
                         "v": float(t["v_cR"][i]), "grip_breaks": int(t["grip_breaks"][i]),
                         "branched": bool(ons.branched), "branch_y": ons.position,
                         "branch_time": ons.time, "v_before_branch": ons.velocity / cR,
                         "grip_time": ons.grip_time, "grip_first": bool(ons.grip_first),
                         # context for the seed study: how long the cut was when the
                         # crack ran ahead of it (seed_release > 0 runs)
                         "cut_at_release": _cut_at_release(t["folder"][i], y0),
                         "dir": str(t["folder"][i])})
        br = [k for k, r in enumerate(runs) if r["branched"]]
        below = runs[:br[0]] if br else runs
        straight = [r for r in below if r["kind"] == "straight" and np.isfinite(r["v"])]
        fast = max(straight, key=lambda r: r["v"]) if straight else None
        first = runs[br[0]] if br else None
        recs.append({
            "W": W, "eta0": eta, "runs": runs,
            "v_straight_max": fast["v"] if fast else math.nan,
            "delta_straight_max": fast["delta"] if fast else math.nan,
            "branch_delta": first["delta"] if first else math.nan,
            "v_before_branch": first["v_before_branch"] if first else math.nan,
            "branch_y": first["branch_y"] if first else math.nan,
            "branch_grip_first": bool(first["grip_first"]) if first else False,
            "first_branched_kind": first["kind"] if first else "",
            "v_first_branched_terminal": first["v"] if first else math.nan,
            # context: the Delta at which the grips first broke (any run)
            "grip_delta": next((r["delta"] for r in runs if r["grip_breaks"] > 0), math.nan)})
    return recs


def seed_data(t: dict, grow_margin: float = SEED_GROW_MARGIN) -> list[dict]:
    """One record per (W, eta0, Delta) of a seed sweep: per seed length (sorted) the
    :func:`~viscocrack.analysis.onset.seed_growth` outcome, and the minimum length
    for self-sustained growth (:func:`~viscocrack.analysis.onset.minimum_seed`:
    ``l_min`` [a], the bracket ``l_below`` [a], ``monotonic``)."""
    from viscocrack.analysis.onset import minimum_seed, seed_growth

    recs = []
    fin = t["status"] == "finished"
    keys = sorted({(int(w), float(e), round(float(d), 6))
                   for w, e, d, f in zip(t["W"], t["eta0"], t["delta"], fin) if f})
    for W, eta, delta in keys:
        sel = np.flatnonzero(fin & (t["W"] == W) & (t["eta0"] == eta)
                             & np.isclose(t["delta"], delta) & np.isfinite(t["seed_length"]))
        if not sel.size:
            continue
        sel = sel[np.argsort(t["seed_length"][sel], kind="stable")]
        runs = []
        for i in sel:
            ev, _, (y0, y1) = _member_events(t["folder"][i])
            g = seed_growth(ev, float(t["seed_length"][i]), start=y0, s_far=y1,
                            edge=float(t["tip_margin"][i]) + 1.0, grow_margin=grow_margin)
            runs.append({"seed_length": float(t["seed_length"][i]), "outcome": g.outcome,
                         "advance": g.advance, "reached_far_edge": bool(g.reached_far_edge),
                         "grow_time": g.grow_time, "kind": str(t["kind"][i]),
                         "v": float(t["v_cR"][i]), "branched": int(t["branched"][i]),
                         "dir": str(t["folder"][i])})
        m = minimum_seed([r["seed_length"] for r in runs], [r["outcome"] for r in runs])
        recs.append({"W": W, "eta0": eta, "delta": delta, "strain": float(t["strain"][sel[0]]),
                     "runs": runs, **m})
    return recs


# Cotterell-Rice numbers per member (the reported frame's values of the /stress group)
CR_KEYS = ("t_stress", "t_mean", "t_free", "k_fit", "cr_at_r_star", "n_fit", "t_stress_total",
           "cr_at_r_star_total", "ratio")
CR_AHEAD = 10.0  # [a] depth and half width of the box ahead of the tip (positive_fraction_ahead)


def _positive_fraction_ahead(R, f: int, size: float = CR_AHEAD) -> float:
    """Fraction of the tip-grid bins with sigma_yy - sigma_xx > 0 (elastic) among the
    non-empty ones with 0 < y - y_tip <= size and |x - x_tip| <= size [a]: the sign of
    the map just ahead of the tip, where the paper reads stability; NaN without bins."""
    xc = 0.5 * (R.tip_x_edges[1:] + R.tip_x_edges[:-1])
    yc = 0.5 * (R.tip_y_edges[1:] + R.tip_y_edges[:-1])
    box = R.tip_cr_elastic[f][np.ix_((yc > 0) & (yc <= size), np.abs(xc) <= size)]
    box = box[np.isfinite(box)]
    return float(np.mean(box > 0)) if box.size else math.nan


def cotterell_rice_data(t: dict, *, compute: bool = True) -> tuple[list[dict], list[dict]]:
    """The Cotterell-Rice sign maps of a sweep's finished members (Fig. f:ruido e-h).

    Per member, the stress fields of its run folder
    (:func:`~viscocrack.analysis.stress.run_stress`: the ``/stress`` group its report
    wrote to ``results.h5``, else computed from its atom dump if ``compute``) at the
    reported frame, the one whose tip is nearest the middle of the strip (the paper's
    "advanced half the length of the system").

    Returns
    -------
    records : list of dict
        Members with fields, sorted by noise_xi: ``noise_xi``, ``noise_T``, ``strain``,
        ``frame``, ``time`` [sqrt(m/K)], ``tip_x``, ``tip_y`` [a], ``tip_speed_cR``,
        ``r_star``, ``r_band`` [a] and, at that frame (units of K, force/length;
        :mod:`viscocrack.analysis.stress`): ``cr_at_r_star`` (raw sigma_yy - sigma_xx
        at r_star ahead of the tip), ``t_stress`` (fitted T-stress; Cotterell-Rice:
        straight path stable for T < 0), ``t_mean``, ``t_free``, ``k_fit``
        [K a^(1/2)], ``n_fit``, ``ratio`` (the singular field's R(v)), the ``_total``
        (springs + dashpots) variants; ``positive_fraction_ahead`` (the dark share of
        the map within :data:`CR_AHEAD` a ahead of the tip); ``source`` ("results.h5"
        or "dump"); and, for drawing, ``results`` (the /stress arrays) and ``events``.
    without : list of dict
        Finished members without fields: ``dir``, ``noise_xi``, ``dump`` (whether it
        has an atom dump, then not analysable) and ``reason``.
    """
    from viscocrack.analysis.readers import read_events
    from viscocrack.analysis.stress import run_stress

    recs, without = [], []
    for i in np.flatnonzero(t["status"] == "finished"):
        d = pathlib.Path(t["folder"][i])
        base = {"dir": str(d), "noise_xi": float(t["noise_xi"][i])}
        try:
            got = run_stress(d, compute=compute)
        except (ValueError, FileNotFoundError) as exc:
            without.append({**base, "dump": True, "reason": f"atom dump not analysable: {exc}"})
            continue
        if got is None:
            without.append({**base, "dump": False, "reason": "no atom dump (dump_every = 0)"})
            continue
        R, f, source = got
        recs.append({**base, "noise_T": float(t["noise_T"][i]), "strain": float(t["strain"][i]),
                     "frame": f, "time": float(R.time[f]), "tip_x": float(R.tip[f, 0]),
                     "tip_y": float(R.tip[f, 1]),
                     "tip_speed_cR": float(R.speed[f]) / float(t["c_R"][i]),
                     "r_star": float(R.attrs["r_star"]),
                     "r_band": [float(v) for v in R.attrs["r_band"]],
                     **{k: R[k][f].item() for k in CR_KEYS},
                     "positive_fraction_ahead": _positive_fraction_ahead(R, f), "source": source,
                     "results": R, "events": read_events(d / "events.txt")})
    recs.sort(key=lambda r: r["noise_xi"])
    return recs, without


# ---- figures ----------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path, title: str = "", rect=None) -> pathlib.Path:
    """Finish a reproduction figure: optional suptitle, tight layout, written atomically
    (a killed run leaves the old picture or the new one, never half of one), closed."""
    import matplotlib.pyplot as plt

    from viscocrack.analysis.files import atomic_savefig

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
    from viscocrack.analysis.stress import plot_cotterell_rice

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
    paper = PAPER_BRANCH_CR * PAPER_CR_OVER_CT / (theory.wave_speed_R() / theory.wave_speed_T())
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


def _jsonable(o):
    if isinstance(o, dict):
        return {k: _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, (np.floating, float)):
        return None if not math.isfinite(float(o)) else float(o)
    if isinstance(o, np.integer):
        return int(o)
    return o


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


def make_figures(folders: dict, output, tag: str = "") -> dict:
    """Draw the figures of the sweeps in ``folders`` (figure -> sweep folder) into
    ``output``; returns (and writes to ``output/numbers.json``) the numbers shown."""
    out = pathlib.Path(output)
    out.mkdir(parents=True, exist_ok=True)
    numbers: dict = {"tag": tag, "c_R_over_c_T": theory.wave_speed_R() / theory.wave_speed_T(),
                     "yoffe_cR": theory.yoffe_speed() / theory.wave_speed_R()}
    tables = {k: _read(v) for k, v in folders.items()}
    if "velos" in tables:
        curves = velos_data(tables["velos"])
        plot_velos(curves, out / "velos.png", title=f"terminal velocity {tag}")
        numbers["velos"] = [{k: c[k] for k in ("W", "eta0", "delta", "strain", "v", "err",
                                                "kind", "grip_breaks", "branch_delta",
                                                "v_max_straight", "v_first_branched",
                                                "trapped_max_delta")} for c in curves]
    pooled = [tables[k] for k in ("velos", "escalado") if k in tables]
    if pooled:
        col = collapse_data(pooled)
        plot_collapse(col, out / "escalado.png", title=f"collapse {tag}")
        numbers["escalado"] = {"fit": col["fit"], "fit_all_straight": col["fit_all_straight"],
                               "n_points": int(col["x"].size),
                               "x": col["x"], "y": col["y"], "eta0": col["eta0"],
                               "kind": col["kind"], "used": col["used"]}
    keep = ("strain", "delta", "eta0", "noise_xi", "v_cR", "kind", "branched", "n_tips",
            "n_side_branches", "n_side_main", "side_positions", "side_spacing",
            "grip_breaks", "reached_far_edge", "dir")
    if "inertial" in tables:
        recs = sorted(shape_data(tables["inertial"]), key=lambda r: r["strain"])
        plot_shapes(recs, out / "inertial.png",
                    lambda r: f"strain {r['strain']:g} (Delta {r['delta']:.2f})",
                    title=f"inertial cracks, eta0 = 0, verlet {tag}")
        numbers["inertial"] = [{k: r[k] for k in keep} for r in recs]
    if "noise" in tables:
        recs = sorted(shape_data(tables["noise"]), key=lambda r: r["noise_xi"])
        plot_shapes(recs, out / "noise.png",
                    lambda r: f"xi {r['noise_xi']:g}, T {r['noise_T']:g}",
                    title=f"noise, eta0 = 1, W = 50, strain {recs[0]['strain'] if recs else '?'}"
                          f" {tag}; red lines: side branches off the main crack")
        numbers["noise"] = [{k: r[k] for k in keep} for r in recs]
        numbers["noise_cr"] = noise_cr_figure(tables["noise"], out / "noise_cr.png", tag)
    if "branching" in tables:
        recs = branching_data(tables["branching"])
        plot_branching(recs, out / "branching.png", title=f"branching velocity {tag}")
        numbers["branching"] = {"window_a": BRANCH_WINDOW, "yoffe_cR": numbers["yoffe_cR"],
                                "paper_cR": PAPER_BRANCH_CR, "per_eta0": recs}
    if "seed" in tables:
        recs = seed_data(tables["seed"])
        plot_seed(recs, out / "seed.png", title=f"minimum seed length {tag}")
        numbers["seed"] = {"grow_margin_a": SEED_GROW_MARGIN, "per_eta0": recs}
    (out / "numbers.json").write_text(json.dumps(_jsonable(numbers), indent=1))
    return numbers


# ---- CLI --------------------------------------------------------------------------------
def add_reproduce_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``reproduce`` command to a ``viscocrack`` subparsers object."""
    p = subparsers.add_parser(
        "reproduce", help="regenerate the paper's figures from the repro_*.toml sweeps",
        description="Run (or resume) inputs/sweeps/repro_{velos,escalado,inertial,noise,"
                    "branching,seed}[_quick].toml and draw velos.png, escalado.png, "
                    "inertial.png, noise.png, noise_cr.png (Cotterell-Rice sign maps; needs "
                    "the noise members' atom dumps), branching.png and seed.png with "
                    "numbers.json (docs/REPRODUCTION.md).")
    _add_arguments(p)
    return p


def _add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true",
                   help="the reduced *_quick.toml sweeps (about 15 minutes on one core)")
    p.add_argument("-o", "--output", default=None,
                   help="output folder (default runs/reproduce or runs/reproduce-quick)")
    p.add_argument("--figures", default=",".join(FIGURES),
                   help=f"comma-separated subset of {','.join(FIGURES)} (noise draws "
                        "noise.png and noise_cr.png)")
    p.add_argument("--ranks-per-run", type=int, default=1, metavar="K")
    p.add_argument("--retry-failed", action="store_true")
    p.add_argument("--rerun-stale", action="store_true",
                   help="rerun finished members that ran with another in.crack.lmp")
    p.add_argument("--mode", choices=("auto", "serial", "mpi"), default="auto")
    p.add_argument("--plot-only", action="store_true",
                   help="draw the figures from what the sweeps have finished; run nothing")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line")


def reproduce_main(args) -> int:
    """Run ``viscocrack reproduce``; returns the exit status (0 ok, 2 bad arguments)."""
    from .sweep import SweepError, launcher_rank0, load_sweep

    figs = [f.strip() for f in args.figures.split(",") if f.strip()]
    bad = [f for f in figs if f not in FIGURES]
    if bad:
        print(f"viscocrack reproduce: unknown figure(s) {bad}; choose from {FIGURES}",
              file=sys.stderr)
        return 2
    out = pathlib.Path(args.output or ("runs/reproduce-quick" if args.quick else "runs/reproduce"))
    try:
        if args.plot_only:
            folders = {f: out / load_sweep(sweep_file(f, args.quick)).name for f in figs}
            folders = {f: d for f, d in folders.items() if (d / "table.h5").is_file()}
        else:
            folders = run_reproduction(out, args.quick, figures=figs,
                                       ranks_per_run=args.ranks_per_run,
                                       retry_failed=args.retry_failed,
                                       progress=not args.quiet, mode=args.mode,
                                       rerun_stale=args.rerun_stale)
    except (SweepError, FileNotFoundError) as exc:
        print(f"viscocrack reproduce: {exc}", file=sys.stderr)
        return 2
    if not launcher_rank0():  # ensemble: rank 0 draws
        return 0
    nums = make_figures(folders, out, tag="(--quick)" if args.quick else "")
    print(f"figures and numbers.json in {out}")
    if nums.get("noise_cr", {}).get("message"):
        print(f"  {nums['noise_cr']['message']}")
    fit = nums.get("escalado", {}).get("fit")
    if fit:
        print(f"  collapse fit (v < {fit['vmax_cR']:g} c_R, {fit['n']} points): slope "
              f"{fit['slope']:.4g}, intercept {fit['intercept']:.4g}, R^2 {fit['r2']:.4f}, "
              f"x0 {fit['x0']:.4g} vs Griffith {fit['griffith_x0']:.4g}")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m viscocrack.workflows.reproduce",
                                description=__doc__.split("\n\n")[0])
    _add_arguments(p)
    return reproduce_main(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
