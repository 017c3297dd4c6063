"""Names shared by the parts of the sweep package: the schema, the columns of the
table, the member states and the sweep's errors."""

from __future__ import annotations

import signal

SCHEMA = "viscocrack-sweep-1"

# The CrackParams fields of sweep schema 1.  A member id hashes every one of these
# (defaults included, so a changed default gives new ids and nothing stale is
# reused) plus any later field only when it differs from its default (so adding a
# field to CrackParams, e.g. noise = 0, keeps the ids of existing sweeps).
HASH_FIELDS_V1 = (
    "W", "L", "strain", "eta0", "u_th", "K", "dt", "integrator", "seed_speed",
    "seed_release", "seed_length", "tip_margin", "tmax", "grip_columns", "break_mode",
    "thermo_every", "dump_every", "events_every", "restart_every", "dt_force",
)

SWEEP_KEYS = ("name", "output", "description", "repeat")
SEED_FIELDS = ("noise_seed", "seed")  # the field `repeat` steps, the first CrackParams has
TOP_KEYS = ("sweep", "base", "grid", "member")

# summary.json scalars written by report.write_report, with their table types
SUMMARY_COLUMNS = {
    "terminal_velocity": float, "terminal_velocity_cR": float, "terminal_velocity_cT": float,
    "terminal_velocity_err_cR": float, "branched": bool, "n_tips": int,
    "n_side_branches": int, "broken_bonds": int, "crack_length": float,
    "reached_far_edge": bool, "energy_balance_residual": float, "c_R": float, "c_T": float,
    "wall_time_s": float, "matom_steps_per_s": float, "lammps_matom_steps_per_s": float,
    "steps": int, "np": int,
}
DERIVED_COLUMNS = ("delta", "dt_crit", "griffith_strain")
MEMBER_COLUMNS = {"index": int, "id": str, "status": str, "error": str, "dir": str}

FINISHED = "finished"
FAILED = "failed"
PENDING = "pending"


class SweepError(ValueError):
    """The sweep file or the sweep's setup is wrong; raised before anything runs."""


class SweepInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped a serial sweep; the running member is left unfinished."""

    def __init__(self, signum: int):
        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum = signum


