"""The demonstration scene: a small pre-strained strip with a seed cut, run with the
plain deck ``inputs/in.demo.lmp``, and a picture of the crack from its broken bonds.

The plain deck shows the plugin, a data file and the event file working end to end,
with no Python between LAMMPS and its files (``viscocrack demo``).
"""

from __future__ import annotations

import dataclasses
import json
import pathlib
import subprocess
import time

import numpy as np

from viscocrack.analysis import theory
from viscocrack.analysis.figures import plot_crack
from viscocrack.analysis.files import atomic_savefig
from viscocrack.analysis.readers import read_events

from . import launch
from .deck import deck_path
from .lattice import StripParams, build_strip
from .datafile import write_data

__all__ = ["DemoParams", "run_demo"]


@dataclasses.dataclass(frozen=True)
class DemoParams:
    """Demonstration strip; lattice units (K = m = a = 1).

    W, L : nodes across (x) and along (y); strain : affine uniaxial strain eps_x;
    seed : rows of bonds cut from the lower edge; eta0, u_th, dt, steps : as the deck.
    """

    W: int = 30
    L: int = 120
    strain: float = 0.045
    seed: int = 20
    eta0: float = 1.0
    u_th: float = 0.1
    dt: float = 0.05
    steps: int = 8000
    np: int = 1

    def __post_init__(self):
        if not 0 < self.seed < self.L - 2:
            raise ValueError(f"DemoParams.seed = {self.seed} is out of range: need 0 < seed < L - 2")
        if self.np < 1:
            raise ValueError(f"DemoParams.np = {self.np} is out of range: need np >= 1")
        if self.steps < 1:
            raise ValueError(f"DemoParams.steps = {self.steps} is out of range: need steps >= 1")


def run_demo(params: DemoParams, outdir: str | pathlib.Path) -> dict:
    """Write the data file, run the deck with ``lmp`` (under ``mpiexec`` if np > 1),
    draw ``crack.png`` and write ``summary.json`` into ``outdir``."""
    out = pathlib.Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    strip = build_strip(StripParams(W=params.W, L=params.L, prestrain=params.strain,
                                    u_th=params.u_th, seed_bond_type=True))
    # only the lowest `seed` rows of centre-line bonds form the seed cut
    mid_y = strip.reference_positions[strip.bonds].mean(axis=1)[:, 1]
    types = np.where((strip.bond_types == 2) & (mid_y < params.seed), 2, 1)
    strip = dataclasses.replace(strip, bond_types=types)
    write_data(strip, out / "demo.data", bond_types=2)

    cmd = [*launch.lammps_command(params.np), "-in", str(deck_path("in.demo.lmp")), "-log",
           "log.lammps", *launch.deck_plugin_args()]
    for k, v in (("data", "demo.data"), ("eta0", params.eta0), ("uth", params.u_th),
                 ("dt", params.dt), ("steps", params.steps)):
        cmd += ["-var", k, str(v)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=out, env=launch.lammps_environment())
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"LAMMPS failed (exit {proc.returncode}); see {out / 'log.lammps'}")


    events = read_events(out / "events.txt")
    summary = {
        "params": dataclasses.asdict(params),
        "delta": float(theory.delta(params.strain, params.W, params.u_th)),
        "broken_bonds": int(len(events)),
        "crack_top_y": float(np.max(events.y)) if len(events) else None,
        "strip_top_y": float(strip.positions[:, 1].max()),
        "wall_time_s": wall,
        "matom_steps_per_s": strip.n_atoms * params.steps / wall / 1e6,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    _plot(strip, events, out / "crack.png", summary)
    return summary


def _plot(strip, events, path, summary):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt


    fig, ax = plt.subplots(figsize=(3.2, 8))
    plot_crack(events, lattice_positions=strip.positions, ax=ax)
    ax.set_title(f"broken bonds, Delta = {summary['delta']:.2f}")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
