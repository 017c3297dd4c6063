"""The crack scene's parameters: one typed record, validated once, mapped onto the
variables of ``inputs/in.crack.lmp``.

Definitions (lattice units K = m = a = 1; the paper leaves these open, see DESIGN.md):

* ``W`` nodes across the strip (x), ``L`` nodes along it (y), paper orientation;
  the physical width is ``W_phys = (W - 1) sqrt(3)/2 a`` (outer node to outer node).
* ``strain`` is the affine uniaxial strain eps_x = dW_phys / W_phys applied to the
  whole strip before the run (eps_y = 0); the outermost ``grip_columns`` columns on
  each side are then held fixed (clamped in x and y).  Delta = sqrt(G/Gamma) with
  G = (1/2)(lambda + 2 mu) eps^2 W_phys and Gamma = K u_th^2 / a.
* the seed: bonds crossing the centre line are cut from the lower edge upward at
  ``seed_speed``; cutting stops when the tip leads the cut by ``seed_release`` or the
  cut reaches ``seed_length``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from . import stability, theory
from .lattice import StripParams

__all__ = ["CrackParams", "DtLimitError"]


class DtLimitError(ValueError):
    """The time step is beyond the integrator's stability limit."""


def _check(name, value, ok, need):
    if not ok:
        raise ValueError(f"CrackParams.{name} = {value!r} is out of range: need {need}")


@dataclass(frozen=True)
class CrackParams:
    """Parameters of one crack run (lattice units).

    Parameters
    ----------
    W, L : int
        Nodes across (x) and along (y) the strip; W >= 4, L >= 4.
    strain : float
        Affine pre-strain eps_x of the strip [dimensionless], 0 < strain and every
        bond below its threshold.
    eta0 : float
        Dashpot constant along each bond [sqrt(K m)], >= 0.
    u_th : float
        Breaking threshold on |r - r0| [a], > 0.
    K : float
        Spring constant [K].
    dt : float
        Time step [sqrt(m/K)], 0 < dt <= the stability limit of the integrator.
    integrator : str
        "verlet" (LAMMPS fix nve) or "heun" (fix heun, the paper's method: two force
        evaluations per step).
    seed_speed : float
        Speed of the seed cut [a / sqrt(m/K)], 0 < seed_speed < c_T / 2.
    seed_release : float
        Stop cutting once the tip leads the cut by this [a]; 0 never.
    seed_length : float or None
        Stop cutting once the cut is this long [a]; None: no limit.
    tip_margin : float
        Stop the run when the tip is this close to the far edge [a].
    tmax : float
        Time limit [sqrt(m/K)].
    grip_columns : int
        Node columns held by each grip.
    break_mode : str
        "both" (|r - r0| > u_th, the paper's rule) or "tension".
    thermo_every, dump_every, events_every, restart_every : int
        Output cadences [steps]; dump_every = 0 writes no atom dumps.
    dt_force : bool
        Run even if dt exceeds the stability limit (a warning is printed).
    noise_xi, noise_T : float
        The paper's random force per node: <g_i . g_i> = noise_xi * noise_T, new every
        step ("step") or per unit time ("white": noise_xi * noise_T / dt per step);
        noise_xi = 0 switches it off.
    noise_seed : int
        Seed of the noise; the same seed gives the same run on any rank count.
    noise_kind : str
        "step" (the paper's correlation, per time step) or "white".
    """

    W: int = 50
    L: int = 275
    strain: float = 0.035
    eta0: float = 1.0
    u_th: float = 0.1
    K: float = 1.0
    dt: float = 0.05
    integrator: str = "verlet"
    seed_speed: float = 0.05
    seed_release: float = 3.0
    seed_length: float | None = None
    tip_margin: float = 3.0
    tmax: float = 2000.0
    grip_columns: int = 1
    break_mode: str = "both"
    thermo_every: int = 200
    dump_every: int = 2000
    events_every: int = 200
    restart_every: int = 10000
    dt_force: bool = False
    noise_xi: float = 0.0
    noise_T: float = 100.0
    noise_seed: int = 20001
    noise_kind: str = "step"

    def __post_init__(self):
        _check("W", self.W, isinstance(self.W, int) and self.W >= 4, "an integer W >= 4")
        _check("L", self.L, isinstance(self.L, int) and self.L >= 4, "an integer L >= 4")
        _check("strain", self.strain, self.strain > 0, "strain > 0")
        _check("eta0", self.eta0, self.eta0 >= 0, "eta0 >= 0")
        _check("u_th", self.u_th, self.u_th > 0, "u_th > 0")
        _check("K", self.K, self.K > 0, "K > 0")
        _check("dt", self.dt, self.dt > 0, "dt > 0")
        _check("integrator", self.integrator, self.integrator in ("verlet", "heun"),
               "'verlet' or 'heun'")
        _check("noise_xi", self.noise_xi, self.noise_xi >= 0, "noise_xi >= 0")
        _check("noise_T", self.noise_T, self.noise_T >= 0, "noise_T >= 0")
        _check("noise_seed", self.noise_seed, isinstance(self.noise_seed, int) and self.noise_seed >= 1,
               "an integer noise_seed >= 1")
        _check("noise_kind", self.noise_kind, self.noise_kind in ("step", "white"),
               "'step' or 'white'")
        cT = theory.wave_speed_T(K=self.K)
        _check("seed_speed", self.seed_speed, 0 < self.seed_speed < 0.5 * cT,
               f"0 < seed_speed < c_T/2 = {0.5 * cT:.4f}")
        _check("seed_release", self.seed_release, self.seed_release >= 0, "seed_release >= 0")
        if self.seed_length is not None:
            _check("seed_length", self.seed_length, 0 < self.seed_length < self.L - 2,
                   f"0 < seed_length < L - 2 = {self.L - 2}")
        _check("tip_margin", self.tip_margin, 0 <= self.tip_margin < self.L / 2,
               f"0 <= tip_margin < L/2 = {self.L / 2}")
        _check("tmax", self.tmax, self.tmax > 0, "tmax > 0")
        _check("break_mode", self.break_mode, self.break_mode in ("both", "tension"),
               "'both' or 'tension'")
        for name in ("thermo_every", "events_every", "restart_every"):
            v = getattr(self, name)
            _check(name, v, isinstance(v, int) and v >= 1, f"an integer {name} >= 1")
        _check("dump_every", self.dump_every, isinstance(self.dump_every, int) and self.dump_every >= 0,
               "an integer dump_every >= 0")
        # lattice checks (W, L, grips, strain below the threshold) live in StripParams
        try:
            self.strip_params()
        except ValueError as exc:
            raise ValueError(str(exc).replace("StripParams.prestrain", "CrackParams.strain")
                             .replace("StripParams.", "CrackParams.")) from None
        limit = self.dt_crit
        if self.dt > limit and not self.dt_force:
            if limit == 0.0:
                raise DtLimitError(
                    f"CrackParams.dt = {self.dt}: {self.integrator} has no stable time step at "
                    f"eta0 = {self.eta0} (every undamped mode grows by 1 + (w dt)^4/4 per step); "
                    "use integrator='verlet', or dt_force=True (--dt-force) to run anyway")
            raise DtLimitError(
                f"CrackParams.dt = {self.dt} exceeds the {self.integrator} stability limit "
                f"dt_crit = {limit:.4f} for eta0 = {self.eta0} (K = {self.K}, m = 1); use "
                f"dt <= {limit:.4f}, or dt_force=True (--dt-force) to run anyway")

    # ---- derived quantities -------------------------------------------------------------
    @property
    def dt_crit(self) -> float:
        """Stability limit of the integrator for the undeformed lattice [sqrt(m/K)]."""
        return float(stability.dt_crit_closed_form(self.integrator, self.eta0, K=self.K, m=1.0))

    @property
    def delta(self) -> float:
        """Delta = sqrt(G / Gamma) of the clamped strip."""
        return float(theory.delta(self.strain, self.W, self.u_th, K=self.K))

    def strip_params(self) -> StripParams:
        return StripParams(W=self.W, L=self.L, grip_columns=self.grip_columns,
                           prestrain=self.strain, u_th=self.u_th)

    def deck_vars(self) -> dict[str, str]:
        """``-var`` values for inputs/in.crack.lmp (data file name not included)."""
        v = {
            "K": self.K, "eta0": self.eta0, "uth": self.u_th, "break": self.break_mode,
            "dt": self.dt, "dt_force": int(self.dt_force), "seed_speed": self.seed_speed,
            "seed_release": self.seed_release,
            "seed_length": self.seed_length if self.seed_length is not None else 1e30,
            "tip_margin": self.tip_margin, "tmax": self.tmax,
            "thermo_every": self.thermo_every, "dump_every": self.dump_every,
            "events_every": self.events_every, "restart_every": self.restart_every,
            "integrator": self.integrator, "noise_xi": self.noise_xi, "noise_T": self.noise_T,
            "noise_seed": self.noise_seed, "noise_kind": self.noise_kind,
        }
        return {k: repr(x) if isinstance(x, float) else str(x) for k, x in v.items()}

    def as_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["delta"] = self.delta
        d["dt_crit"] = self.dt_crit
        d["griffith_strain"] = float(theory.griffith_strain(self.W, self.u_th, K=self.K))
        return d

    @property
    def n_steps(self) -> int:
        return math.ceil(self.tmax / self.dt)
