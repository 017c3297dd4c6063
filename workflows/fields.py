"""The fields part of a run's report: stress, Cotterell-Rice and T-stress, energy and
heat, from a run folder's atom dump (the analyses are in :mod:`viscocrack.analysis`;
this module finds their inputs in the folder and writes their figures).
"""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
from MDAnalysis.analysis.results import Results

from viscocrack.analysis import theory
from viscocrack.analysis.columns import DUMP_COLUMNS
from viscocrack.analysis.dump2d import frame_layout
from viscocrack.analysis.energy import energy_budget
from viscocrack.analysis.figures import (plot_cotterell_rice, plot_energy_budget, plot_heat_map,
                                         plot_stress_maps)
from viscocrack.analysis.hdf5 import open_h5, read_h5_group
from viscocrack.analysis.heat import heat_h5_group, heat_map, heating_estimate
from viscocrack.analysis.readers import read_events, read_thermo, universe
from viscocrack.analysis.stress import StressField, frame_index
from viscocrack.analysis.tips import crack_path, tip_track

from .lattice import StripParams, build_strip
from .rundir import run_logs

__all__ = ["analyze_fields", "check_dump_complete", "run_stress", "run_thermo"]


def add_window_seam(u, W: int, rows: int) -> None:
    """Give a moving window's universe the bonds its rows make across the wrap.

    The window's atom IDs are 1 + i + W (j mod rows): as rows move from the back to the
    front, the top row bonds to the row of slot 0, a bond the data file (a strip of
    ``rows`` rows) does not have.  With those bonds added, every frame's intact bonds are
    in the topology; the bonds that the move takes apart (the old front to the old back,
    a window's length apart) are excluded frame by frame by their length
    (:class:`~viscocrack.analysis.stress.StressField`'s ``max_bond``).
    """
    longer = build_strip(StripParams(W=W, L=rows + 1))
    b = longer.bonds[(longer.row[longer.bonds] == rows).any(axis=1)]
    ids = np.where(b >= rows * W, b - rows * W, b) + 1        # row `rows` is slot 0
    index = {int(t): k for k, t in enumerate(u.atoms.ids)}
    old = [tuple(map(int, b)) for b in u.bonds.indices]
    # the data file's bond types come as a tuple that cannot grow: set the bonds anew
    u.delete_bonds(old)
    u.add_bonds(old + [(index[int(p)], index[int(q)]) for p, q in ids])


def run_thermo(out: pathlib.Path) -> dict:
    """Thermo of the run and of its resumed parts, each step once (a resumed part
    starts at the step of its restart file: from there on its rows win)."""
    parts = [read_thermo(p) for p in run_logs(out)]
    merged = {k: np.asarray(v) for k, v in parts[0].items()}
    for part in parts[1:]:
        if not len(part.get("Step", [])):
            continue
        keep = merged["Step"] < part["Step"][0]
        cols = set(merged) & set(part)
        merged = {k: np.concatenate([merged[k][keep], np.asarray(part[k])]) for k in cols}
    return merged


def check_dump_complete(path):
    """(frames started, frames complete) of a text dump (:func:`frame_layout`: only the
    frame layout is read, line by line; the numbers are parsed by the reader)."""
    started = complete = 0
    for *_, ok in frame_layout(path):
        started += 1
        complete += ok is True
    if not started:
        raise ValueError(f"LAMMPS dump file {str(path)!r} is empty (the run may have "
                         "died before its first dump)")
    return started, complete


def analyze_fields(run_dir, *, frame="half", bin_size: float = 1.0, r_band=(3.0, 10.0),
                   r_star: float = 5.0, write_figures: bool = True,
                   allow_truncated: bool = False, thermo: dict | None = None,
                   progress: bool = False) -> dict:
    """Stress, Cotterell-Rice, energy and heat analysis of a crack run folder.

    Reads ``strip.data``, ``dump.atoms.lammpstrj``, ``events.txt``, ``log.lammps``
    and ``params.json`` (K, eta0, dt, u_th). Every input is checked before
    anything is written; figures are written to temporary names and renamed,
    so a failure leaves every existing file as it was.

    Parameters
    ----------
    run_dir : path
    frame : "half", "last" or int
        The dump frame of the reported T-stress and of the single-frame maps:
        "half" = the frame whose tip is nearest to the middle of the strip (the
        paper's figures show the crack "advanced half the length of the
        system"), "last", or an index into the dump's frames.
    bin_size, r_band, r_star
        As :class:`StressField`.
    write_figures : bool
        Write ``stress_maps.png`` (tip frame, elastic), ``stress_maps_total.png``,
        ``cotterell_rice.png``, ``energy_budget.png`` and ``heat_map.png``.
    allow_truncated : bool
        Analyse a dump whose last frame is cut off (interrupted run) by
        dropping that frame; by default it is an error.
    thermo : dict, optional
        The run's thermo (every log part, :func:`run_thermo`), if already read.
    progress : bool
        A progress bar over the dump's frames on stderr (MDAnalysis's).

    Returns
    -------
    dict with keys
        ``"summary"``: JSON-ready extra keys for summary.json (``t_stress_at_tip``
        and its definition, ``energy_balance_residual``, ``n_tips``, heat totals,
        temperature rise);
        ``"stress"``, ``"heat"``, ``"energy"``: ``{dataset: numpy array, "attrs":
        {...}}`` for the HDF5 groups /stress, /heat, /energy (write them with
        :func:`write_h5_groups`);
        ``"figures"``: list of the PNG paths written.

    Raises
    ------
    FileNotFoundError
        A needed file is missing (the message names it).
    ValueError
        A file is malformed or truncated (the message names it and says why).
    """
    out = pathlib.Path(run_dir)
    if not out.is_dir():
        raise FileNotFoundError(f"run folder {str(out)!r} does not exist")
    need = {"strip.data": "lattice data file", "dump.atoms.lammpstrj": "atom dump",
            "events.txt": "broken-bond event file", "log.lammps": "LAMMPS log",
            "params.json": "run parameters"}
    for name, what in need.items():
        if not (out / name).is_file():
            raise FileNotFoundError(
                f"{what} {str(out / name)!r} is missing: analyze_fields needs "
                f"{', '.join(need)} (a crack run with dump_every > 0)")
    params = json.loads((out / "params.json").read_text())
    K = float(params.get("K", 1.0))
    eta0 = float(params.get("eta0", 1.0))
    dt = float(params.get("dt", 0.05))
    u_th = float(params.get("u_th", 0.1))
    dump = out / "dump.atoms.lammpstrj"
    n_frames, n_complete = check_dump_complete(dump)
    if n_complete < n_frames and not allow_truncated:
        raise ValueError(
            f"LAMMPS dump file {str(dump)!r} is truncated: frame {n_frames} of {n_frames} "
            "is cut off (an interrupted run?); analyze_fields(..., allow_truncated=True) "
            "drops it")
    events = read_events(out / "events.txt")
    if thermo is None:
        thermo = run_thermo(out)
    log_text = (out / "log.lammps").read_bytes()
    if log_text and not log_text.endswith(b"\n") and not allow_truncated:
        raise ValueError(f"LAMMPS log file {str(out / 'log.lammps')!r} is truncated (its last "
                         "line has no newline); analyze_fields(..., allow_truncated=True) "
                         "uses its complete rows")
    budget = energy_budget(thermo)
    u = universe(out / "strip.data", dump, dt=dt, additional_columns=list(DUMP_COLUMNS))
    if params.get("window", 0.0) > 0:
        add_window_seam(u, int(params["W"]), int(params["L"]))

    track = tip_track(events, axis="y")
    sf = StressField(u, events=events, tip=track if len(track) else None, K=K, eta0=eta0,
                     bin_size=bin_size, r_band=r_band, r_star=r_star,
                     store_atoms=False)  # the report uses the grids only: no per-frame atom arrays
    sf.run(verbose=progress)
    R = sf.results
    nf = len(R.time)
    # the frame "half": the tip nearest the middle of the crack's path (the strip's, or
    # of the advance of a run that stops at one: a windowed strip is not the path)
    ys = u.trajectory[0].positions[:, 1]    # one read of frame 0
    y0, y1 = float(ys.min()), float(ys.max())
    if params.get("advance", 0.0) > 0:
        y1 = y0 + float(params["advance"])
    if frame == "half":
        ty = R.tip[:, 1]
        if np.any(np.isfinite(ty)):
            f = int(np.nanargmin(np.abs(np.where(np.isfinite(ty), ty, np.inf) - 0.5 * (y0 + y1))))
        else:
            f = nf - 1
    elif frame == "last":
        f = nf - 1
    else:
        f = frame_index(R, frame)

    def tip_of(k):
        return R.tip[k] if np.all(np.isfinite(R.tip[k])) else None

    hm_last = heat_map(u, frame=nf - 1, bin_size=bin_size, tip=tip_of(nf - 1))
    heating = heating_estimate(u, events=events, frame=nf - 1, eta0=eta0, u_th=u_th, K=K)
    path = crack_path(events, axis="y")
    # thermo value of the books at the last dump step
    step_last = int(R.step[-1])
    diss_thermo = math.nan
    if "Step" in thermo and "c_kb[1]" in thermo:
        hit = np.flatnonzero(thermo["Step"] == step_last)
        if hit.size:
            diss_thermo = float(thermo["c_kb[1]"][hit[0]])
    fit = R.fits[f][0]
    summary = {
        "t_stress_at_tip": _finite(fit.t_stress),
        "t_stress_definition": (
            "T = r^0 coefficient of the fit T + c r of (sigma_yy - sigma_xx) - K (Sigma11 - "
            f"Sigma22)/sqrt(2 pi rho) over the crack-line atoms {fit.r_band[0]:g} a <= r <= "
            f"{fit.r_band[1]:g} a ahead of the tip, K from sigma_xx = K Sigma22/sqrt(2 pi rho) "
            "+ B sqrt(rho), Freund steady mode-I field at the tip speed; elastic stress, "
            "per-atom area sqrt(3)/2 a^2 with the "
            "direction rule at surfaces; tip = the first intact bond, a/2 ahead of the "
            "front-most broken bond"),
        "t_stress_r_band": list(fit.r_band),
        "t_stress_band_mean": _finite(fit.t_mean),
        "t_stress_free_fit": _finite(fit.t_free),
        "t_stress_k_fit": _finite(fit.k),
        "t_stress_total_stress": _finite(R.fits[f][1].t_stress),
        "cotterell_rice_at_r_star": _finite(fit.cr_at_r_star),
        "cotterell_rice_r_star": fit.r_star,
        "t_stress_frame_time": float(R.time[f]),
        "t_stress_tip_y": _finite(R.tip[f, 1]),
        "t_stress_tip_speed_cR": _finite(fit.speed / theory.wave_speed_R(K=K)),
        "t_stress_singular_ratio": _finite(fit.ratio),
        "energy_balance_residual": _finite(budget.residual_max),
        "energy_released": _finite(budget.released_max),
        "n_tips": int(path.n_tips),
        "heat_total": _finite(hm_last.total),
        "heat_total_thermo": _finite(diss_thermo),
        "heat_total_note": ("a moving window: the heat map holds the atoms in the window at "
                            "the last dump; heat_total_thermo counts the rows taken out too"
                            if params.get("window", 0.0) > 0 else None),
        "heat_frame_time": float(hm_last.time),
        "delta_T_max_lattice": _finite(heating["delta_T_max_lattice"]),
        "delta_T_max_K_PMMA": _finite(heating["delta_T_max_K"]),
        "delta_T_crack_faces_K_PMMA": _finite(heating["delta_T_faces_mean_K"]),
        "heating_peclet_PMMA": _finite(heating["peclet"]),
    }
    stress = sf.h5_group()
    stress["attrs"]["frame_reported"] = f
    heat = heat_h5_group(hm_last, heating)
    energy = budget.h5_group()
    figures = []
    if write_figures:
        figures.append(plot_stress_maps(R, f, kind="elastic", where="tip",
                                        path=out / "stress_maps.png"))
        figures.append(plot_stress_maps(R, f, kind="total", where="tip",
                                        path=out / "stress_maps_total.png"))
        figures.append(plot_cotterell_rice(R, f, kind="elastic", path=out / "cotterell_rice.png"))
        figures.append(plot_energy_budget(budget, path=out / "energy_budget.png"))
        figures.append(plot_heat_map(hm_last, path=out / "heat_map.png"))
    return {"summary": summary, "stress": stress, "heat": heat, "energy": energy,
            "figures": [str(p) for p in figures]}


def run_stress(run_dir, *, compute: bool = True):
    """The stress fields of a crack run folder and the frame its report is about.

    Read from the ``/stress`` group of ``results.h5`` when the run's report wrote it
    (a run with atom dumps, :func:`viscocrack.workflows.report.write_report`);
    otherwise, if the folder has an atom dump and ``compute`` is set, computed with
    :func:`analyze_fields` (``write_figures=False``: nothing is written).

    Parameters
    ----------
    run_dir : path
        A crack run folder.
    compute : bool
        Compute the fields from the dump when ``results.h5`` lacks them.

    Returns
    -------
    (results, frame, source) or None
        ``results``: the arrays of the /stress group (docs/results_schema.md) with
        attribute access, as :attr:`StressField.results` (the group's attributes in
        ``results.attrs``), so :func:`plot_cotterell_rice` and
        :func:`plot_stress_maps` take it; ``frame``: the reported frame (the one
        whose tip is nearest the middle of the strip, ``analyze_fields(frame="half")``);
        ``source``: "results.h5" or "dump". None if the run has no atom dump.

    Raises
    ------
    ValueError
        The dump exists but cannot be analysed (e.g. truncated, too few frames;
        from :func:`analyze_fields`), or results.h5's /stress lacks the reported frame.
    """
    out = pathlib.Path(run_dir)
    group, source = None, "results.h5"
    if (out / "results.h5").is_file():
        with open_h5(out / "results.h5") as h5:
            group = read_h5_group(h5, "stress")
    if group is None:
        if not compute or not (out / "dump.atoms.lammpstrj").is_file():
            return None
        group = analyze_fields(out, write_figures=False, allow_truncated=True)["stress"]
        source = "dump"
    attrs = group.pop("attrs")
    if attrs.get("frame_reported") is None:
        raise ValueError(f"{str(out / 'results.h5')!r}: its /stress group has no "
                         "frame_reported attribute (an older report): rerun "
                         f"`viscocrack analyze {out}`")
    res = Results(**group)
    res.attrs = attrs
    return res, frame_index(res, int(attrs["frame_reported"])), source


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else None
