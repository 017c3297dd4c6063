"""The run folder's products, from the files of a finished (or interrupted) run:
``crack.png``, ``velocity.png``, ``summary.json`` and ``results.h5``.

Everything here reads only what the run wrote (``params.json``, ``run.json``,
``strip.data``, ``events.txt``, ``log.lammps``), so ``viscocrack analyze RUN_DIR``
regenerates it at any time.  Files are written to a temporary name and renamed,
so an interrupted report never leaves a half-written file.
"""

from __future__ import annotations

import json
import math
import os
import pathlib

import numpy as np

from viscocrack.analysis.files import atomic_write as _atomic_write
from viscocrack.analysis.readers import read_positions

from . import theory

__all__ = ["write_report", "energy_books"]




def energy_books(thermo: dict) -> dict:
    """Energy terms over time from the crack deck's thermo columns.

    Returns time, kinetic, elastic, dissipated, broken (energy carried away by broken
    bonds), noise_work (work of the random force), total = kinetic + elastic +
    dissipated + broken - noise_work (constant: the grips are fixed and do no work),
    released = elastic(0) - elastic(t) and the relative residual
    max |total - total(0)| / max(released).
    """
    t = thermo["Time"]
    ke, pe = thermo["KinEng"], thermo["E_bond"]
    diss, brk = thermo["c_kb[1]"], thermo["c_kb[2]"]
    noise = thermo.get("v_wnoise", np.zeros_like(t))
    total = ke + pe + diss + brk - noise
    released = pe[0] - pe
    scale = float(np.max(released)) if len(released) else 0.0
    resid = float(np.max(np.abs(total - total[0])) / scale) if scale > 0 else math.nan
    return {"time": t, "kinetic": ke, "elastic": pe, "dissipated": diss, "broken": brk,
            "noise_work": noise, "n_broken": thermo["c_kb[3]"], "total": total,
            "released": released,
            "residual": resid}


def write_report(run_dir: str | os.PathLike) -> dict:
    """Analyse a crack run folder and write its pictures, summary and HDF5 file.

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    from viscocrack.analysis.readers import read_events
    from viscocrack.analysis.tips import crack_path, plot_crack, tip_history
    from viscocrack.analysis.velocity import terminal_velocity, tip_velocity

    out = pathlib.Path(run_dir)
    for name in ("params.json", "events.txt", "log.lammps"):
        if not (out / name).is_file():
            raise FileNotFoundError(f"{out / name} is missing: is {out} a viscocrack crack run?")
    params = json.loads((out / "params.json").read_text())
    run = json.loads((out / "run.json").read_text()) if (out / "run.json").is_file() else {}
    events = read_events(out / "events.txt")
    thermo = _run_thermo(out)
    books = energy_books(thermo)

    cR = theory.wave_speed_R(K=params["K"])
    cT = theory.wave_speed_T(K=params["K"])
    t, s = tip_history(events, axis="y")
    path = crack_path(events, axis="y")
    positions = read_positions(out / "strip.data")
    y_far = (float(positions[:, 1].min()), float(positions[:, 1].max()))
    try:
        term = terminal_velocity(t, s, s_far=y_far[1])
        v_term, v_err = float(term.v), float(term.err)
    except (ValueError, AttributeError):
        term, v_term, v_err = None, math.nan, math.nan
    try:
        prof = tip_velocity(t, s)
        v_t, v_s, v_v = prof.t, prof.s, prof.v
    except ValueError:
        v_t = v_s = v_v = np.array([])

    summary = dict(params)
    summary.update({
        "delta": params["delta"],
        "terminal_velocity": v_term,
        "terminal_velocity_cR": v_term / cR,
        "terminal_velocity_cT": v_term / cT,
        "terminal_velocity_err_cR": v_err / cR,
        "branched": bool(path.branched),
        "n_tips": int(path.n_tips),
        "n_side_branches": int(path.n_side),
        "broken_bonds": int(len(events)),
        # breaks next to the grips (within 3 a): the clamped edges failing, not the crack
        "grip_breaks": int(np.sum((np.asarray(events.x) < positions[:, 0].min() + 3.0) |
                                  (np.asarray(events.x) > positions[:, 0].max() - 3.0))),
        "crack_length": float(s[-1] - y_far[0]) if len(s) else 0.0,
        "reached_far_edge": bool(len(s) and s[-1] > y_far[1] - params["tip_margin"] - 1.0),
        # 1: the crack outran the seed cut (ran by itself); 2: the cut stopped at its
        # length; 0: the cut was still the front when the run ended (trapped crack)
        "seed_state": int(thermo["f_seed[2]"][-1]) if len(thermo["f_seed[2]"]) else None,
        "ran_by_itself": bool(len(thermo["f_seed[2]"]) and thermo["f_seed[2]"][-1] == 1),
        "energy_balance_residual": books["residual"],
        "c_R": cR, "c_T": cT,
        "wall_time_s": run.get("wall_time_s", math.nan),
        "matom_steps_per_s": run.get("matom_steps_per_s", math.nan),
        "lammps_matom_steps_per_s": _lammps_performance(out / "log.lammps"),
        "steps": run.get("steps"),
        "np": run.get("np"),
    })
    # stress, Cotterell-Rice, heat maps and T-stress need the atom dumps
    fields = None
    if (out / "dump.atoms.lammpstrj").is_file():
        from viscocrack.analysis.stress import analyze_fields

        try:
            fields = analyze_fields(out, allow_truncated=True)
            summary.update(fields["summary"])
        except ValueError as exc:  # e.g. too few frames: say so, keep the rest
            summary["fields_error"] = str(exc)
    else:
        summary["fields_error"] = "no atom dumps (dump_every = 0): no stress or heat maps"
    summary = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in summary.items()}
    _plot_crack(out, events, path, summary, plot_crack, positions)
    _plot_velocity(out, v_s, v_v, term, cR, summary)
    _write_h5(out, params, run, events, (t, s), (v_t, v_s, v_v), books, summary, fields)
    # last: a summary.json means the report is complete
    _atomic_write(out / "summary.json",
                  lambda p: pathlib.Path(p).write_text(json.dumps(summary, indent=2) + "\n"))
    return summary


def _run_thermo(out: pathlib.Path) -> dict:
    """Thermo of the run and of its resumed parts, each step once (a resumed part
    repeats the step of its restart file: the later rows win)."""
    from viscocrack.analysis.readers import read_thermo
    from .run import run_logs

    parts = [read_thermo(p) for p in run_logs(out)]
    merged = {k: np.asarray(v) for k, v in parts[0].items()}
    for part in parts[1:]:
        start = part["Step"][0]
        keep = merged["Step"] < start
        merged = {k: np.concatenate([merged[k][keep], np.asarray(part[k])]) for k in merged}
    return merged


def _lammps_performance(log: pathlib.Path) -> float | None:
    val = None
    for line in log.read_text().splitlines():
        if line.startswith("Performance:") and "Matom-step/s" in line:
            val = float(line.split(",")[-1].split()[0])
    return val


def _plot_crack(out, events, path, summary, plot_crack, positions):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3.6, 9))
    plot_crack(events, lattice_positions=positions, ax=ax, branches=path.branches)
    ax.set_title(f"Delta = {summary['delta']:.2f}, eta0 = {summary['eta0']:g}\n"
                 f"W = {summary['W']}, strain = {summary['strain']:g}", fontsize=9)
    fig.tight_layout()
    _atomic_write(out / "crack.png", lambda p: fig.savefig(p, dpi=120, format="png"))
    plt.close(fig)


def _plot_velocity(out, s, v, term, cR, summary):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.6))
    if len(v):
        ax.plot(s, v / cR, lw=1, label="tip velocity (10 a window)")
    if term is not None:
        ax.axhline(term.v / cR, color="C1", ls="--",
                   label=f"terminal {term.v / cR:.3f} +- {term.err / cR:.3f} c_R")
    ax.axhline(1.0, color="k", lw=0.6)
    ax.axhline(theory.yoffe_speed() / theory.wave_speed_R(), color="0.5", lw=0.6, ls=":",
               label="Yoffe 0.684 c_R")
    ax.set_xlabel("tip position y / a")
    ax.set_ylabel("v / c_R")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"Delta = {summary['delta']:.2f}, eta0 = {summary['eta0']:g}", fontsize=9)
    fig.tight_layout()
    _atomic_write(out / "velocity.png", lambda p: fig.savefig(p, dpi=120, format="png"))
    plt.close(fig)


def _write_h5(out, params, run, events, tips, vel, books, summary, fields=None):
    import h5py

    def write(p):
        with h5py.File(p, "w") as h5:
            h5.attrs["schema"] = "viscocrack-run-1"
            g = h5.create_group("params")
            for k, v in params.items():
                g.attrs[k] = "None" if v is None else v
            g = h5.create_group("run")
            for k, v in run.items():
                g.attrs[k] = v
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
            g.attrs["terminal"] = summary["terminal_velocity"] if summary["terminal_velocity"] is not None else np.nan
            g.attrs["terminal_err_cR"] = summary["terminal_velocity_err_cR"] if summary["terminal_velocity_err_cR"] is not None else np.nan
            g = h5.create_group("energy")
            for k in ("time", "kinetic", "elastic", "dissipated", "broken", "noise_work",
                      "n_broken", "total", "released"):
                g.create_dataset(k, data=books[k])
            g.attrs["residual"] = books["residual"]
            if fields is not None:
                from viscocrack.analysis.stress import write_h5_groups

                write_h5_groups(h5, {k: fields[k] for k in ("stress", "heat") if k in fields})

    _atomic_write(out / "results.h5", write)
