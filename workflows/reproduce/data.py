"""The numbers behind the reproduction figures, from the sweeps' tables and member
folders: terminal-velocity curves, the collapse fit, crack shapes, branching onsets,
minimum seed lengths and the Cotterell-Rice maps of the noisy cracks."""

from __future__ import annotations

import math
import pathlib

import numpy as np

from viscocrack.analysis import theory
from viscocrack.analysis.hdf5 import open_h5
from viscocrack.analysis.onset import branch_onset, minimum_seed, seed_growth
from viscocrack.analysis.readers import read_events, read_positions, read_thermo
from viscocrack.analysis.tips import crack_path

from ..fields import run_stress
from ..sweep import read_table

COLLAPSE_VMAX = 0.3  # fit eta0 v vs eps^2 W on the straight cracks with v < 0.3 c_R
BRANCH_WINDOW = 10.0    # [a] advance before the first branch over which its tip velocity is fitted
SEED_GROW_MARGIN = 20.0  # [a] advance beyond the end of the seed cut that counts as growth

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
            with open_h5(h5) as f:
                if "velocity/position" in f:
                    rec["vel_pos"] = f["velocity/position"][()]
                    rec["vel_v"] = f["velocity/velocity"][()] / float(t["c_R"][i])
        out.append(rec)
    return out

def _member_events(folder):
    """Events, the strip's (xmin, xmax) and (ymin, ymax) of one member folder."""
    d = pathlib.Path(folder)
    pos = read_positions(d / "strip.data")
    return (read_events(d / "events.txt"), (float(pos[:, 0].min()), float(pos[:, 0].max())),
            (float(pos[:, 1].min()), float(pos[:, 1].max())))

def _cut_at_release(folder, y0: float) -> float:
    """Length of the seed cut [a] when the crack outran it (seed state 1, the default
    release rule), from the last thermo row; NaN if the cut was not released."""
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
