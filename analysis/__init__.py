"""Readers and analyses of viscocrack runs, and the model they compare with.

Layers, from the bottom (a module imports only from layers below it):

model
    :mod:`~viscocrack.analysis.theory` (continuum constants, wave speeds, Griffith,
    Delta, Yoffe, the dynamic crack-tip field, PMMA units),
    :mod:`~viscocrack.analysis.stability` (integrator amplification, dt_crit),
    :mod:`~viscocrack.analysis.dispersion` (damped lattice dispersion).
plumbing
    :mod:`~viscocrack.analysis.checks` (argument checks), :mod:`~viscocrack.analysis.files`
    (atomic writes), :mod:`~viscocrack.analysis.columns` (what the crack deck writes),
    :mod:`~viscocrack.analysis.hdf5` (results groups).
readers
    :func:`read_events` (broken-bond events), :func:`read_thermo` (LAMMPS log
    thermo), :func:`universe` (MDAnalysis Universe of a data file + dump),
    :mod:`~viscocrack.analysis.lammps_data` (data files, their MDAnalysis topology).
analyses
    :mod:`~viscocrack.analysis.tips` (tip history, crack tree, branches),
    :mod:`~viscocrack.analysis.velocity` (v(t), v(s), terminal velocity),
    :mod:`~viscocrack.analysis.onset` (branch onset, seed growth),
    :mod:`~viscocrack.analysis.stress` (:class:`StressField`, an AnalysisBase),
    :mod:`~viscocrack.analysis.tstress` (T-stress fit),
    :mod:`~viscocrack.analysis.energy` (energy budget, :class:`GripWork`),
    :mod:`~viscocrack.analysis.heat` (heat map, temperature rise),
    :mod:`~viscocrack.analysis.steady` (forced steady cracks: Delta(v), consistency).
figures
    :mod:`~viscocrack.analysis.figures`.

Each module's docstring states its rules (branch and side-branch rule,
smoothing, steady window, uncertainty). Lattice units: K = m = a = 1.
"""

from .readers import Events, read_events, read_thermo, read_thermo_runs, universe
from .tips import (Branch, CrackPath, CrackTree, TipTrack, crack_path, crack_tree,
                   find_branches, tip_history, tip_track)
from .energy import EnergyBudget, GripWork, energy_budget
from .heat import HeatMap, heat_map, temperature_rise
from .stress import StressField
from .velocity import (Oscillation, TerminalVelocity, VelocityProfile, oscillation_amplitude,
                       terminal_velocity, tip_velocity, to_c_R, to_c_T)
from .onset import BranchOnset, SeedGrowth, branch_onset, minimum_seed, seed_growth

__all__ = [
    "Branch", "BranchOnset", "CrackPath", "CrackTree", "EnergyBudget", "Events", "GripWork",
    "HeatMap", "Oscillation", "SeedGrowth", "StressField", "TerminalVelocity", "TipTrack",
    "VelocityProfile", "branch_onset", "crack_path", "crack_tree", "energy_budget",
    "find_branches", "heat_map", "minimum_seed", "oscillation_amplitude", "read_events",
    "read_thermo", "read_thermo_runs", "seed_growth", "temperature_rise", "terminal_velocity",
    "tip_history", "tip_track", "tip_velocity", "to_c_R", "to_c_T", "universe",
]
