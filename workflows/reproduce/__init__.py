"""``viscocrack reproduce``: regenerate the figures of Pla et al., "Straight cracks in
dynamic brittle fracture", from six sweep files (``inputs/sweeps/repro_*.toml``).

* ``repro_velos``    -- Fig. f:velos: terminal velocity / c_R against Delta and strain,
  several eta0 and W, each curve ending where the crack branches;
* ``repro_collapse`` -- Fig. f:escalado (the collapse): eta0 v against eps^2 W_phys, a straight line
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

Beyond the paper, on request (``--figures onset``; not in the default set, hours on
2 cores, no quick variant): ``repro_onset`` -- the branching onset with grips that
hold, in the moving window at W = 50, on the full 50 x 300 strip and at W = 100, with
noise below the onset, against the steady state's consistency limit
(:mod:`~viscocrack.workflows.reproduce.onset`).

``--quick`` uses the ``repro_*_quick.toml`` variants (shorter strips, fewer points;
about a quarter of an hour on one core).  Every sweep is resumable: a rerun skips the members
already finished, so ``viscocrack reproduce`` after a kill only runs what is left and
just redraws the figures when nothing is.

Outputs (``-o DIR``, default ``runs/reproduce`` or ``runs/reproduce-quick``):
``DIR/<sweep name>/`` (the sweeps' folders and tables), ``DIR/velos.png``,
``DIR/collapse.png``, ``DIR/inertial.png``, ``DIR/noise.png``, ``DIR/noise_cr.png``
(when the noise members have atom dumps; otherwise a message says why not),
``DIR/branching.png``, ``DIR/seed.png`` and ``DIR/numbers.json``
(every number the figures show).

The command line is ``viscocrack reproduce`` (:mod:`viscocrack.workflows.cli`).
"""

from __future__ import annotations

import json
import os
import pathlib

from viscocrack.analysis import theory

from ..deck import deck_path
from ..rundir import make_output_dir
from ..sweep import load_sweep, run_sweep
from .data import (BRANCH_WINDOW, SEED_GROW_MARGIN, _jsonable, _read, branching_data,
                   collapse_data, seed_data, shape_data, velos_data)
from .onset import onset_data, plot_onset
from .plots import (PAPER_BRANCH_CR, noise_cr_figure, plot_branching, plot_collapse, plot_seed,
                    plot_shapes, plot_velos)

__all__ = ["FIGURES", "EXTRA_FIGURES", "sweep_file", "run_reproduction", "make_figures"]

FIGURES = ("velos", "collapse", "inertial", "noise", "branching", "seed")
EXTRA_FIGURES = ("onset",)  # drawn only when asked for (--figures onset)


# ---- files ------------------------------------------------------------------------------
def _sweeps_dir() -> pathlib.Path:
    """inputs/sweeps of the installed package (viscocrack/inputs) or of the source tree."""
    return deck_path("sweeps/repro_velos.toml").parent


def sweep_file(figure: str, quick: bool = False, folder: str | os.PathLike | None = None
               ) -> pathlib.Path:
    """The sweep file of one figure (``repro_<figure>[_quick].toml``; the extra figures
    have no quick variant)."""
    d = pathlib.Path(folder) if folder is not None else _sweeps_dir()
    quick = quick and figure not in EXTRA_FIGURES
    return d / f"repro_{figure}{'_quick' if quick else ''}.toml"


def run_reproduction(output: str | os.PathLike, quick: bool = False, *, figures=FIGURES,
                     ranks_per_run: int = 1, retry_failed: bool = False, progress: bool = True,
                     mode: str = "auto", sweeps_folder=None,
                     rerun_stale: bool = False) -> dict[str, pathlib.Path]:
    """Run (or resume) the sweeps of ``figures``; returns figure -> sweep output folder."""
    out = make_output_dir(output, "reproduction output folder")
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
# ---- figures ----------------------------------------------------------------------------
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
    pooled = [tables[k] for k in ("velos", "collapse") if k in tables]
    if pooled:
        col = collapse_data(pooled)
        plot_collapse(col, out / "collapse.png", title=f"collapse {tag}")
        numbers["collapse"] = {"fit": col["fit"], "fit_all_straight": col["fit_all_straight"],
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
    if "onset" in tables:
        res = onset_data(tables["onset"])
        plot_onset(res, out / "onset.png", title=f"branching onset, grips held {tag}")
        numbers["onset"] = res
    (out / "numbers.json").write_text(json.dumps(_jsonable(numbers), indent=1))
    return numbers

