"""Readers and analyses of viscocrack runs: crack tips, velocities, stress, energy.

Modules
-------
readers
    :func:`read_events` (broken-bond events), :func:`read_thermo` (LAMMPS log
    thermo), :func:`universe` (MDAnalysis Universe of a data file + dump).
tips
    :func:`tip_history` (main tip s(t)), :func:`crack_tree`,
    :func:`find_branches`, :func:`crack_path` (branches, side branches),
    :func:`plot_crack` (the crack picture).
velocity
    :func:`tip_velocity` (v(t), v(s)), :func:`terminal_velocity` (with an
    uncertainty), :func:`oscillation_amplitude`, :func:`to_c_R`, :func:`to_c_T`.
onset
    :func:`branch_onset` (first macroscopic branch, tip velocity before it, grips
    failing first?), :func:`seed_growth` (does a crack grow on once its seed stops),
    :func:`minimum_seed`.

stress
    :class:`StressField` (MDAnalysis AnalysisBase: per-atom stress with a stated
    surface rule, elastic and total, lab and tip-frame grids, Cotterell-Rice map,
    T-stress), :func:`analyze_fields` (a run folder's fields), :func:`run_stress`
    (a finished run's fields, from its results.h5).
energy
    :func:`energy_budget`, :func:`heat_map`, :func:`temperature_rise`.

Each module's docstring states its rules (branch and side-branch rule,
smoothing, steady window, uncertainty). Lattice units: K = m = a = 1.
"""

from .readers import Events, read_events, read_thermo, read_thermo_runs, universe
from .tips import (Branch, CrackPath, CrackTree, TipTrack, crack_path, crack_tree,
                   find_branches, plot_crack, tip_history, tip_track)
from .energy import EnergyBudget, HeatMap, energy_budget, heat_map, temperature_rise
from .stress import StressField, analyze_fields, run_stress
from .velocity import (Oscillation, TerminalVelocity, VelocityProfile, oscillation_amplitude,
                       terminal_velocity, tip_velocity, to_c_R, to_c_T)
from .onset import BranchOnset, SeedGrowth, branch_onset, minimum_seed, seed_growth

__all__ = [
    "BranchOnset",
    "EnergyBudget",
    "SeedGrowth",
    "branch_onset",
    "minimum_seed",
    "seed_growth",
    "HeatMap",
    "StressField",
    "analyze_fields",
    "run_stress",
    "energy_budget",
    "heat_map",
    "temperature_rise",
    "Branch",
    "CrackPath",
    "CrackTree",
    "Events",
    "Oscillation",
    "TerminalVelocity",
    "TipTrack",
    "VelocityProfile",
    "crack_path",
    "crack_tree",
    "find_branches",
    "oscillation_amplitude",
    "plot_crack",
    "read_events",
    "read_thermo",
    "read_thermo_runs",
    "terminal_velocity",
    "tip_history",
    "tip_track",
    "tip_velocity",
    "to_c_R",
    "to_c_T",
    "universe",
]
