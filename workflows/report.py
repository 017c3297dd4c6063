"""The run folder's products, from the files of a finished (or interrupted) run:
``crack.png``, ``velocity.png``, ``summary.json`` and ``results.h5``.

Everything here reads only what the run wrote (``params.json``, ``run.json``,
``strip.data``, ``events.txt``, the logs, the atom dump), so ``viscocrack analyze
RUN_DIR`` regenerates it at any time.  Files are written to a temporary name and
renamed, so an interrupted report never leaves a half-written file; ``summary.json``
is written last: its presence means the report is complete.

A summary never presents what cannot be the crack's velocity as one: a fit faster
than c_R (a mode-I crack cannot outrun the Rayleigh speed; such fits follow breaks
elsewhere, e.g. failing grips) is withheld, with the reason in
``terminal_velocity_withheld``.  Files cut short (an interrupted write) and runs that
did not finish are named in ``warnings``.
"""

from __future__ import annotations

import math
import os
import pathlib

import numpy as np

from viscocrack.analysis import theory
from viscocrack.analysis.energy import energy_budget
from viscocrack.analysis.figures import plot_crack
from viscocrack.analysis.files import atomic_savefig, atomic_write, write_json
from viscocrack.analysis.hdf5 import write_h5_groups
from viscocrack.analysis.readers import read_events, read_positions
from viscocrack.analysis.steady import forced_crack, read_stretch_watch
from viscocrack.analysis.tips import crack_path, tip_history
from viscocrack.analysis.velocity import terminal_velocity, tip_velocity

from .deck import TIP_BAND, crack_geometry
from .lattice import build_strip
from .fields import analyze_fields, check_dump_complete, run_thermo
from .rundir import RunDirError, read_json, read_params, run_logs

__all__ = ["write_report", "run_state", "file_warnings"]


def run_state(out: pathlib.Path) -> str:
    """"finished" (the deck's last line), "error" (LAMMPS stopped with ERROR) or
    "interrupted" (killed or still running), from the last log part."""
    logs = run_logs(out)
    text = logs[-1].read_text(errors="replace") if logs else ""
    if "viscocrack: done" in text:
        return "finished"
    if "ERROR" in text:
        return "error"
    return "interrupted"


def file_warnings(out: pathlib.Path) -> list[str]:
    """Files of the run cut short by an interrupted write, one line each."""
    notes = []
    for log in run_logs(out):
        data = log.read_bytes()
        if data and not data.endswith(b"\n"):
            notes.append(f"{log} is truncated (its last line has no newline): its complete "
                         "rows are used")
    ev = out / "events.txt"
    data = ev.read_bytes() if ev.is_file() else b""
    if data and not data.endswith(b"\n"):
        notes.append(f"{ev} is truncated (its last row has no newline): that row is dropped")
    dump = out / "dump.atoms.lammpstrj"
    if dump.is_file():
        try:
            started, complete = check_dump_complete(dump)
        except ValueError as exc:
            notes.append(str(exc))
        else:
            if complete < started:
                notes.append(f"{dump} is truncated: frame {started} is cut off and dropped")
    return notes


def write_report(run_dir: str | os.PathLike, *, echo=None, progress: bool = False) -> dict:
    """Analyse a crack run folder and write its pictures, summary and HDF5 file.

    Parameters
    ----------
    run_dir : path
        The run folder.
    echo : callable, optional
        Called with each warning line (the CLI prints them).
    progress : bool
        A progress bar over the atom dump's frames (``viscocrack analyze``).

    Returns
    -------
    dict
        The summary written to ``summary.json``.

    Raises
    ------
    RunDirError
        The folder is not a run or a file it needs is missing or unreadable.
    """
    out = pathlib.Path(run_dir)
    params_obj = read_params(out)
    for name in ("events.txt", "log.lammps", "strip.data"):
        if not (out / name).is_file():
            raise RunDirError(f"{out / name} is missing: is {out} a viscocrack crack run?")
    params = read_json(out / "params.json", "a parameter file")
    run = read_json(out / "run.json", "a run record") if (out / "run.json").is_file() else {}
    warnings = file_warnings(out)
    state = run_state(out)
    if state != "finished":
        warnings.append(f"the run in {out} did not finish ({state}): the report covers the "
                        "part that ran" + ("; continue it with --resume" if state ==
                                           "interrupted" else ""))
    try:
        events = read_events(out / "events.txt", drop_truncated=True)
    except ValueError as exc:
        raise RunDirError(f"{out / 'events.txt'} cannot be read: {exc}") from None
    thermo = run_thermo(out)
    if not len(thermo.get("Step", [])):
        raise RunDirError(f"{out} has no thermo rows in its logs: LAMMPS stopped before its "
                          "first step (see lammps.out)")
    budget = energy_budget(thermo)

    K = params_obj.K
    cR, cT = theory.wave_speed_R(K=K), theory.wave_speed_T(K=K)
    t, s = tip_history(events, axis="y")
    path = crack_path(events, axis="y")
    positions = read_positions(out / "strip.data")
    # the far end of the crack's path: the strip's edge, or where the run stops when it
    # is given an advance (a windowed run has no far edge)
    geo = crack_geometry(build_strip(params_obj.strip_params()), params_obj)
    y_far = (geo["ycut"], geo["ystop"] + (0.0 if params_obj.advance > 0 else params_obj.tip_margin))
    try:
        term = terminal_velocity(t, s, s_far=y_far[1])
        v_term, v_err = float(term.v), float(term.err)
    except (ValueError, AttributeError):
        term, v_term, v_err = None, math.nan, math.nan
    withheld = None
    if math.isfinite(v_term) and v_term > cR:
        withheld = (f"the fitted tip speed {v_term / cR:.2f} c_R is faster than c_R: a mode-I "
                    "crack cannot outrun the Rayleigh speed, so the fit follows breaks "
                    "elsewhere (failing grips, fragments), not a crack")
        warnings.append(f"terminal velocity withheld: {withheld}")
    try:
        prof = tip_velocity(t, s)
        v_t, v_s, v_v = prof.t, prof.s, prof.v
    except ValueError:
        v_t = v_s = v_v = np.array([])
    x_lo, x_hi = positions[:, 0].min(), positions[:, 0].max()
    ex = np.asarray(events.x)
    seed_col = thermo.get("f_seed[2]", np.array([]))
    shown = None if withheld else v_term
    summary = dict(params)
    summary.update({
        "delta": params_obj.delta,
        "terminal_velocity": shown,
        "terminal_velocity_cR": None if shown is None else shown / cR,
        "terminal_velocity_cT": None if shown is None else shown / cT,
        "terminal_velocity_err_cR": None if shown is None else v_err / cR,
        "terminal_velocity_withheld": withheld,
        "branched": bool(path.branched),
        "n_tips": int(path.n_tips),
        "n_side_branches": int(path.n_side),
        "broken_bonds": int(len(events)),
        # breaks next to the grips: the clamped edges failing, not the crack
        "grip_breaks": int(np.sum((ex < x_lo + TIP_BAND) | (ex > x_hi - TIP_BAND))),
        "crack_length": float(s[-1] - y_far[0]) if len(s) else 0.0,
        "reached_far_edge": bool(len(s) and s[-1] > geo["ystop"] - 1.0),
        # 1: the crack outran the seed cut (ran by itself); 2: the cut stopped at its
        # length; 0: the cut was still the front when the run ended (trapped crack)
        "seed_state": int(seed_col[-1]) if len(seed_col) else None,
        "ran_by_itself": bool(len(seed_col) and seed_col[-1] == 1),
        "energy_balance_residual": budget.residual_max,
        "energy_released": budget.released_max,
        "run_state": state,
        "warnings": warnings,
        "c_R": cR, "c_T": cT,
        "wall_time_s": run.get("wall_time_s", math.nan),
        "matom_steps_per_s": run.get("matom_steps_per_s", math.nan),
        "lammps_matom_steps_per_s": _lammps_performance(run_logs(out)),
        "steps": run.get("steps"),
        "np": run.get("np"),
        "segments": len(run.get("segments", [])) or None,
    })
    if params_obj.forced:
        summary.update(_forced_summary(out, params_obj, events, geo, warnings))
    if params_obj.windowed:
        win = thermo.get("v_win", np.zeros(1))
        summary.update({
            "window_energy_in": float(win[-1]),
            "window_energy_out": float(thermo.get("v_wout", np.zeros(1))[-1]),
            "crack_advance": float(s[-1] - geo["ycut"]) if len(s) else 0.0,
            # the cost of the crack: atom-steps per unit of advance
            "atom_steps_per_a": (float(run["n_atoms"] * run.get("steps_integrated", 0)
                                       / (s[-1] - geo["ycut"]))
                                 if len(s) and s[-1] > geo["ycut"] and run.get("n_atoms")
                                 else None),
        })
    # stress, Cotterell-Rice, heat maps and T-stress need the atom dumps
    fields = None
    if (out / "dump.atoms.lammpstrj").is_file():
        try:
            fields = analyze_fields(out, allow_truncated=True, thermo=thermo,
                                    progress=progress)
            summary.update(fields["summary"])
        except ValueError as exc:  # e.g. too few frames: say so, keep the rest
            summary["fields_error"] = str(exc)
    else:
        summary["fields_error"] = "no atom dumps (dump_every = 0): no stress or heat maps"
    summary = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in summary.items()}
    _plot_crack(out, events, path, summary, positions)
    _plot_velocity(out, v_s, v_v, term, withheld, cR, summary)
    _write_h5(out, params, run, events, (t, s), (v_t, v_s, v_v), budget, summary, fields)
    write_json(out / "summary.json", summary)
    if echo is not None:
        for w in warnings:
            echo(f"warning: {w}")
    return summary


def _forced_summary(out, p, events, geo, warnings) -> dict:
    """The steady state of a forced crack: s*, Delta(v) and the consistency ratios."""
    if not (out / "stretch.txt").is_file():
        return {"forced_error": f"{out / 'stretch.txt'} is missing"}
    try:
        f = forced_crack(events, read_stretch_watch(out / "stretch.txt"), speed=p.seed_speed,
                         y0=geo["ycut"], xc=geo["xcut"], dt=p.dt, delta_applied=p.delta,
                         u_th=p.u_th, K=p.K)
    except ValueError as exc:
        return {"forced_error": str(exc)}
    if abs(f.drift) > 2e-3:
        warnings.append(f"the forced crack is not steady: its stretch at the cut changed by "
                        f"{f.drift:.2%} over the steady part; run a longer --advance")
    return {"forced_stretch_at_cut": f.cut.s_star, "forced_stretch_err": f.cut.err,
            "forced_stretch_scatter": f.cut.scatter, "forced_stretch_rate": f.cut.rate,
            "forced_stretch_families": list(f.cut.by_orientation), "forced_drift": f.drift,
            "forced_delta": f.delta, "forced_speed_cR": f.speed_cR,
            "forced_ratio_offline": f.ratio_offline,
            "forced_ratio_offline_tension": f.ratio_offline_tension,
            "forced_ratio_line": f.ratio_line, "forced_ratio_line_tension": f.ratio_line_tension,
            "forced_offline_dy": f.offline_where["dy"], "forced_offline_dx": f.offline_where["dx"],
            "forced_steady_from": f.steady_from}


def _lammps_performance(logs) -> float | None:
    val = None
    for log in logs:
        for line in log.read_text(errors="replace").splitlines():
            if line.startswith("Performance:") and "Matom-step/s" in line:
                val = float(line.split(",")[-1].split()[0])
    return val


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _plot_crack(out, events, path, summary, positions):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(3.6, 9))
    plot_crack(events, lattice_positions=positions, ax=ax, branches=path.branches)
    ax.set_title(f"Delta = {summary['delta']:.2f}, eta0 = {summary['eta0']:g}\n"
                 f"W = {summary['W']}, strain = {summary['strain']:g}", fontsize=9)
    fig.tight_layout()
    atomic_savefig(fig, out / "crack.png")
    plt.close(fig)


def _plot_velocity(out, s, v, term, withheld, cR, summary):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.6))
    if len(v):
        ax.plot(s, v / cR, lw=1, label="tip velocity (10 a window)")
    if term is not None and withheld is None:
        ax.axhline(term.v / cR, color="C1", ls="--",
                   label=f"terminal {term.v / cR:.3f} +- {term.err / cR:.3f} c_R")
    elif withheld is not None:
        ax.text(0.02, 0.95, "no terminal velocity: the fit is faster than c_R\n"
                "(breaks elsewhere, e.g. failing grips, not a crack)", transform=ax.transAxes,
                va="top", fontsize=8, color="C3")
    ax.axhline(1.0, color="k", lw=0.6)
    ax.axhline(theory.yoffe_speed() / theory.wave_speed_R(), color="0.5", lw=0.6, ls=":",
               label="Yoffe 0.684 c_R")
    ax.set_xlabel("tip position y / a")
    ax.set_ylabel("v / c_R")
    top = max(1.05, float(np.nanmax(v / cR)) * 1.05) if len(v) and withheld else 1.05
    ax.set_ylim(0, top)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"Delta = {summary['delta']:.2f}, eta0 = {summary['eta0']:g}", fontsize=9)
    fig.tight_layout()
    atomic_savefig(fig, out / "velocity.png")
    plt.close(fig)


def _write_h5(out, params, run, events, tips, vel, budget, summary, fields=None):
    import h5py

    def attr(v):
        return "None" if v is None else v

    def write(p):
        with h5py.File(p, "w") as h5:
            h5.attrs["schema"] = "viscocrack-run-1"
            g = h5.create_group("params")
            for k, v in params.items():
                g.attrs[k] = attr(v)
            g = h5.create_group("run")
            for k, v in run.items():
                if k != "segments":
                    g.attrs[k] = attr(v)
            g = h5.create_group("events")
            for name in ("step", "time", "id1", "id2", "x", "y", "stretch"):
                g.create_dataset(name, data=np.asarray(getattr(events, name)))
            g = h5.create_group("tips")
            g.create_dataset("time", data=tips[0])
            g.create_dataset("position", data=tips[1])
            g = h5.create_group("velocity")
            g.create_dataset("time", data=vel[0])
            g.create_dataset("position", data=vel[1])
            g.create_dataset("velocity", data=vel[2])
            tv = summary["terminal_velocity"]
            g.attrs["terminal"] = tv if tv is not None else np.nan
            te = summary["terminal_velocity_err_cR"]
            g.attrs["terminal_err_cR"] = te if te is not None else np.nan
            groups = {"energy": budget.h5_group()}
            if fields is not None:
                groups.update({k: fields[k] for k in ("stress", "heat") if k in fields})
            write_h5_groups(h5, groups)

    atomic_write(out / "results.h5", write)
