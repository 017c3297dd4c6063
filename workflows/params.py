"""The crack scene's parameters: one typed record, validated once, that the deck
variables, the command line and the sweep files all read.

Definitions (lattice units K = m = a = 1; the paper leaves these open, see
``docs/glossary.md``):

* ``W`` nodes across the strip (x), ``L`` nodes along it (y), paper orientation;
  the physical width is ``W_phys = (W - 1) sqrt(3)/2 a`` (outer node to outer node).
* ``strain`` is the affine uniaxial strain eps_x = dW_phys / W_phys applied to the
  whole strip before the run (eps_y = 0); the outermost ``grip_columns`` columns on
  each side are then held fixed (clamped in x and y).  Delta = sqrt(G/Gamma) with
  G = (1/2)(lambda + 2 mu) eps^2 W_phys and Gamma = K u_th^2 / a.
* the seed crack: bonds crossing the centre line are cut from the lower edge upward
  at ``seed_speed``; cutting stops when the tip leads the cut by ``seed_release`` or
  the cut reaches ``seed_length``.

Each field carries its contract in its metadata: ``deck`` is the ``-var`` name of
``inputs/in.crack.lmp`` (None: not a deck variable), ``help`` the line of
``viscocrack run --help``.

Examples
--------
>>> p = CrackParams(W=30, L=120, strain=0.045)
>>> round(p.delta, 3)
1.817
>>> p.deck_vars()["uth"]
'0.1'
>>> CrackParams(W=3)
Traceback (most recent call last):
...
ValueError: CrackParams.W = 3 is out of range: need an integer 4 <= W <= 100000
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field

from viscocrack.analysis import stability, theory
from viscocrack.analysis.checks import as_float, as_int, fail, one_of, require

from .lattice import StripParams

__all__ = ["CrackParams", "DtLimitError", "default_window", "max_atoms", "deck_fields"]

_OWNER = "CrackParams"
#: most time steps a run may ask for (LAMMPS counts steps in 64 bits; this is a
#: year of a small strip on one core)
MAX_STEPS = 10**10
#: the crack deck's integrators (in.crack.lmp; stability limits in analysis.stability)
INTEGRATORS = ("verlet", "verlet_predict", "heun")
#: the integrators whose steps place breaks (and the seed's timed cuts) inside the step
VERLET_INTEGRATORS = ("verlet", "verlet_predict")
#: most output steps between two outputs
MAX_EVERY = 10**9


def default_window(W: int) -> float:
    """The shortest window that keeps a crack's terminal velocity within 0.5 % of the full
    strip's, measured for W = 25, 50, 100 and eta0 = 0.5 ... 2 (benchmarks/WINDOW.md):
    3 W_phys + 40 a."""
    return float(math.ceil(3.0 * float(theory.strip_width(W)) + 40.0))


def max_atoms() -> int:
    """Largest strip this machine can hold: about 1 kB per atom in LAMMPS and as much
    again while the data file is built, against the physical memory."""
    try:
        mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):   # pragma: no cover - not Linux
        mem = 16 * 2**30
    return int(mem // 2048)


_DEFAULT_L = 275


class DtLimitError(ValueError):
    """The time step is beyond the integrator's stability limit."""


def _f(default, deck, help, **more):
    return field(default=default, metadata={"deck": deck, "help": help, **more})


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
        Breaking threshold on |r - r0| [a], 0 < u_th < 1.
    K : float
        Spring constant [K].
    dt : float
        Time step [sqrt(m/K)], 0 < dt <= the stability limit of the integrator.
    integrator : str
        "verlet_predict" (fix nve/2d predict yes: the dashpots see the velocity
        predicted at the end of the step, second order in dt; the default), "verlet"
        (velocity Verlet, fix nve/2d: they see the half-step velocity, first order) or
        "heun" (fix heun, the paper's method: two force evaluations per step).
    seed_speed : float
        Speed of the seed cut [a / sqrt(m/K)], 0 < seed_speed < c_T/2.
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
    substep : bool
        A bond that crosses u_th within a step acts until the crossing (bond style
        keyword ``substep yes``; velocity Verlet): break times are no longer rounded
        up to the step, which otherwise locks a steady crack's period to whole steps.
    seed_substep : bool
        The seed cuts each bond at the time its front passes the bond's midpoint (fix
        kelvin/break/seed ``substep yes``; with ``substep`` and velocity Verlet), not
        at the first step after: a forced crack then converges at second order in dt.
        Off by default, as the results of the sweeps were made.
    thermo_every, dump_every, events_every, restart_every : int
        Output cadences [steps]; dump_every = 0 writes no atom dumps.
    dt_force : bool
        Run even if dt exceeds the stability limit (a warning is printed).
    noise_xi, noise_T : float
        The paper's random force per node: <g_i . g_i> = noise_xi * noise_T, new every
        step ("step") or per unit time ("white": noise_xi * noise_T / dt per step);
        noise_xi = 0 switches it off.
    noise_seed : int
        Random seed of the noise (not the seed crack); the same number gives the
        same run on any rank count.
    noise_kind : str
        "step" (the paper's correlation, per time step) or "white".
    window : float
        Length of a moving window along the strip [a] (fix kelvin/break/window): the
        strip holds this many rows, and as the crack runs the rows far behind the tip
        are moved ahead of it; 0: no window, the whole strip of L rows.  Sets L.
    advance : float
        Stop once the crack has advanced this far from the lower edge [a]; 0: at the
        far edge (needed with a window).
    window_ahead : float or None
        Intact strip the window keeps ahead of the tip [a]; None: half the window.
    window_shift, window_hold : int
        Rows the window moves at a time; rows at its front held at the affine state.
    forced : bool
        A forced crack: the seed cut is the crack and runs at ``seed_speed`` (0 <
        seed_speed < c_R) to the end, no bond breaks by itself (``break_mode`` becomes
        "off", ``seed_release`` 0), and the largest stretch of the intact bonds of each
        type is recorded (``stretch.txt``); needs an even W (the crack line's bonds are
        type 2).
    crack_line_only : bool
        Only the crack line's bonds can break (as the steady-state theory assumes);
        needs an even W.
    held_columns : int
        Bonds with an atom within this many columns of a grip never break (the grips
        hold); 0: they break like the others.
    """

    W: int = _f(50, None, "nodes across the strip")
    L: int = _f(_DEFAULT_L, None, "nodes along the strip")
    strain: float = _f(0.035, None, "affine pre-strain eps_x of the strip")
    eta0: float = _f(1.0, "eta0", "dashpot constant along each bond")
    u_th: float = _f(0.1, "uth", "breaking threshold on |r - r0| [a]")
    K: float = _f(1.0, "K", "spring constant")
    dt: float = _f(0.05, "dt", "time step")
    integrator: str = _f("verlet_predict", "integrator", "verlet (fix nve/2d), verlet_predict (the "
                                                 "dashpots at the predicted velocity: second "
                                                 "order) or heun (the paper's, 2 force "
                                                 "evaluations per step)",
                         choices=INTEGRATORS)
    seed_speed: float = _f(0.05, "seed_speed", "speed of the seed cut [a/time]")
    seed_release: float = _f(3.0, "seed_release", "stop cutting when the tip leads the cut "
                                                   "by this [a]; 0: never")
    seed_length: float | None = _f(None, "seed_length", "stop cutting at this seed length "
                                                        "[a] (default: when the crack runs)")
    tip_margin: float = _f(3.0, "tip_margin", "stop when the tip is this close to the far "
                                               "edge [a]")
    tmax: float = _f(2000.0, "tmax", "time limit")
    grip_columns: int = _f(1, None, "node columns held by each grip")
    break_mode: str = _f("both", "break", "both (|r - r0| > u_th) or tension",
                         choices=("both", "tension"), cli="--break")
    substep: bool = _f(True, "substep", "a bond crossing u_th within a step acts until the "
                                         "crossing (velocity Verlet)")
    seed_substep: bool = _f(False, "seed_substep", "the seed cuts each bond at the time its "
                                                   "front passes it (with substep)")
    thermo_every: int = _f(200, "thermo_every", "thermo output every this many steps")
    dump_every: int = _f(2000, "dump_every", "atom dump every this many steps, 0 for none")
    events_every: int = _f(200, "events_every", "flush the event file every this many steps")
    restart_every: int = _f(10000, "restart_every", "restart file every this many steps")
    dt_force: bool = _f(False, "dt_force", "run even if dt exceeds the stability limit")
    noise_xi: float = _f(0.0, "noise_xi", "noise amplitude: <g.g> = xi T per step (0: none)")
    noise_T: float = _f(100.0, "noise_T", "noise temperature")
    noise_seed: int = _f(20001, "noise_seed", "random seed of the noise")
    noise_kind: str = _f("step", "noise_kind", "step (the paper's, per step) or white",
                         choices=("step", "white"))
    window: float = _f(0.0, None, "moving window of this length along the strip [a]; sets L "
                                  "(0: the whole strip; auto: 3 W_phys + 40)", cli_auto=True)
    advance: float = _f(0.0, None, "stop when the crack has advanced this far [a] (0: at the "
                                   "far edge; needed with --window)")
    window_ahead: float | None = _f(None, "window_ahead", "strip the window keeps ahead of the "
                                                          "tip [a] (default: half the window)")
    window_shift: int = _f(10, "window_shift", "rows the window moves at a time")
    window_hold: int = _f(2, "window_hold", "front rows of the window held at the affine state")
    forced: bool = _f(False, "forced", "a forced crack: the seed cut runs at --seed-speed to the "
                                       "end, no bond breaks by itself, stretches are recorded")
    crack_line_only: bool = _f(False, None, "only the crack line's bonds can break")
    held_columns: int = _f(0, None, "bonds within this many columns of a grip never break")

    def __post_init__(self):
        o = _OWNER
        set_ = lambda name, v: object.__setattr__(self, name, v)   # noqa: E731 (frozen)
        W = as_int(o, "W", self.W, 4, 100_000)
        window = as_float(o, "window", self.window, 0.0, 1e6)
        set_("window", window)
        if window > 0:
            # the strip of a windowed run is the window
            rows = int(round(window))
            if self.L not in (rows, _DEFAULT_L):
                raise fail(o, "L", self.L, f"L = window = {rows} (the strip of a windowed run "
                           "is the window: give one of them)")
            set_("L", rows)
        L = as_int(o, "L", self.L, 4, 100_000_000)
        cap = max_atoms()
        require(o, "W", W, W * L <= cap,
                f"W * L <= {cap} atoms (this machine's memory); W * L = {W * L}")
        set_("W", W)
        set_("L", L)
        set_("strain", as_float(o, "strain", self.strain, 0.0, lo_open=True,
                                need="strain > 0"))
        set_("eta0", as_float(o, "eta0", self.eta0, 0.0, 1e4, need="eta0 >= 0 (at most 1e4)"))
        set_("u_th", as_float(o, "u_th", self.u_th, 0.0, 1.0, lo_open=True, hi_open=True))
        set_("K", as_float(o, "K", self.K, 0.0, 1e6, lo_open=True))
        set_("dt", as_float(o, "dt", self.dt, 0.0, 10.0, lo_open=True, need="dt > 0"))
        one_of(o, "integrator", self.integrator, INTEGRATORS)
        require(o, "forced", self.forced, isinstance(self.forced, bool), "True or False")
        require(o, "crack_line_only", self.crack_line_only,
                isinstance(self.crack_line_only, bool), "True or False")
        if self.forced:
            cR = theory.wave_speed_R(K=self.K)
            set_("seed_speed", as_float(o, "seed_speed", self.seed_speed, 0.0, cR,
                                        lo_open=True, hi_open=True,
                                        need=f"0 < seed_speed < c_R = {cR:.4f} for a forced "
                                             "crack"))
            set_("break_mode", "off")
            set_("seed_release", 0.0)
            require(o, "seed_length", self.seed_length, self.seed_length is None,
                    "None for a forced crack (its cut runs to the end)")
        else:
            cT = theory.wave_speed_T(K=self.K)
            set_("seed_speed", as_float(o, "seed_speed", self.seed_speed, 0.0, 0.5 * cT,
                                        lo_open=True, hi_open=True,
                                        need=f"0 < seed_speed < c_T/2 = {0.5 * cT:.4f}"))
        set_("seed_release", as_float(o, "seed_release", self.seed_release, 0.0, float(L)))
        if self.seed_length is not None:
            set_("seed_length", as_float(o, "seed_length", self.seed_length, 0.0, L - 2.0,
                                         lo_open=True, hi_open=True,
                                         need=f"0 < seed_length < L - 2 = {L - 2}"))
        set_("tip_margin", as_float(o, "tip_margin", self.tip_margin, 0.0, L / 2, hi_open=True,
                                    need=f"0 <= tip_margin < L/2 = {L / 2}"))
        set_("tmax", as_float(o, "tmax", self.tmax, 0.0, lo_open=True, need="tmax > 0"))
        steps = math.ceil(self.tmax / self.dt)
        require(o, "tmax", self.tmax, steps <= MAX_STEPS,
                f"tmax / dt <= {MAX_STEPS:.0e} steps (got {steps:.3g})")
        one_of(o, "break_mode", self.break_mode, ("both", "tension", "off") if self.forced
               else ("both", "tension"))
        for name in ("thermo_every", "events_every", "restart_every"):
            set_(name, as_int(o, name, getattr(self, name), 1, MAX_EVERY))
        set_("dump_every", as_int(o, "dump_every", self.dump_every, 0, MAX_EVERY))
        require(o, "dt_force", self.dt_force, isinstance(self.dt_force, bool), "True or False")
        require(o, "substep", self.substep, isinstance(self.substep, bool), "True or False")
        require(o, "seed_substep", self.seed_substep, isinstance(self.seed_substep, bool),
                "True or False")
        if self.seed_substep:
            # the timed cut is the bond style's crossing rule: velocity Verlet's steps
            require(o, "seed_substep", self.seed_substep,
                    self.substep and self.integrator in VERLET_INTEGRATORS,
                    f"False with substep = {self.substep} and integrator = "
                    f"{self.integrator!r} (the seed's timed cut needs substep = True and "
                    "integrator verlet or verlet_predict)")
        set_("noise_xi", as_float(o, "noise_xi", self.noise_xi, 0.0))
        set_("noise_T", as_float(o, "noise_T", self.noise_T, 0.0))
        # an rms random force of a spring stretched by a (K a) per step is already far
        # beyond any noise that leaves bonds intact
        require(o, "noise_xi", self.noise_xi, self.noise_xi * self.noise_T <= 1.0,
                f"noise_xi * noise_T <= 1 (K a)^2; got {self.noise_xi * self.noise_T:.3g}")
        set_("noise_seed", as_int(o, "noise_seed", self.noise_seed, 1, 2**63 - 1))
        one_of(o, "noise_kind", self.noise_kind, ("step", "white"))
        self._check_window(W, L)
        # lattice checks (grips, strain below the threshold) live in StripParams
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

    def _check_window(self, W: int, L: int) -> None:
        o, set_ = _OWNER, (lambda name, v: object.__setattr__(self, name, v))
        set_("advance", as_float(o, "advance", self.advance, 0.0, 1e9))
        set_("window_shift", as_int(o, "window_shift", self.window_shift, 1, 10_000))
        set_("window_hold", as_int(o, "window_hold", self.window_hold, 0, 10_000))
        if self.window == 0:
            require(o, "window_ahead", self.window_ahead, self.window_ahead is None,
                    "None without a window (give window > 0)")
            require(o, "advance", self.advance, self.advance < L - 1 - self.tip_margin,
                    f"advance < L - 1 - tip_margin = {L - 1 - self.tip_margin:g} without a "
                    "window (the strip ends there); 0 runs to the far edge")
            return
        width = float(theory.strip_width(W))
        short = max(20.0, 1.5 * width)
        require(o, "window", self.window, self.window >= short,
                f"window >= max(20, 1.5 W_phys) = {short:.4g} a for W = {W}: a shorter window "
                "changes the crack")
        require(o, "advance", self.advance, self.advance > 0,
                "advance > 0 with a window: the crack advance at which the run stops [a]")
        ahead = 0.5 * L if self.window_ahead is None else self.window_ahead
        set_("window_ahead", as_float(o, "window_ahead", ahead, 2.0, 0.75 * L,
                                      need=f"2 <= window_ahead <= 3/4 of the window = "
                                           f"{0.75 * L:g} a"))
        require(o, "window_shift", self.window_shift,
                self.window_shift + self.window_hold + 2 <= L // 2,
                f"window_shift + window_hold + 2 <= window / 2 = {L // 2} rows")
        if self.seed_length is not None:
            require(o, "seed_length", self.seed_length, self.seed_length < L - self.window_ahead,
                    f"seed_length < window - window_ahead = {L - self.window_ahead:g} a (the seed "
                    "is cut inside the first window)")
        need_t = self.advance / theory.wave_speed_R(K=self.K)
        require(o, "tmax", self.tmax, self.tmax >= need_t,
                f"tmax >= advance / c_R = {need_t:.4g} (even a crack at c_R needs that long to "
                f"advance {self.advance:g} a); give a larger tmax")

    @property
    def windowed(self) -> bool:
        return self.window > 0

    # ---- derived quantities -------------------------------------------------------------
    @property
    def dt_crit(self) -> float:
        """Stability limit of the integrator for the undeformed lattice [sqrt(m/K)]."""
        return float(stability.dt_crit_closed_form(self.integrator, self.eta0, K=self.K, m=1.0))

    @property
    def delta(self) -> float:
        """Delta = sqrt(G / Gamma) of the clamped strip."""
        return float(theory.delta(self.strain, self.W, self.u_th, K=self.K))

    @property
    def n_steps(self) -> int:
        return math.ceil(self.tmax / self.dt)

    def strip_params(self) -> StripParams:
        # the crack line's bonds are a type of their own where a run treats them apart
        return StripParams(W=self.W, L=self.L, grip_columns=self.grip_columns,
                           prestrain=self.strain, u_th=self.u_th,
                           seed_bond_type=self.forced or self.crack_line_only,
                           held_columns=self.held_columns)

    def deck_vars(self) -> dict[str, str]:
        """``-var`` values of ``inputs/in.crack.lmp`` (the data file and the strip's
        geometry not included: :func:`viscocrack.workflows.deck.crack_deck_args`)."""
        out = {}
        for f in deck_fields():
            x = getattr(self, f.name)
            if f.name == "window_ahead":
                x = x if self.windowed else 0.0             # the deck's "no window"
            elif x is None:
                x = 1e30                                    # the deck's "no limit"
            elif isinstance(x, bool):
                x = int(x)
            out[f.metadata["deck"]] = repr(x) if isinstance(x, float) else str(x)
        out.update(self.derived_deck_vars())
        return out

    def derived_deck_vars(self) -> dict[str, str]:
        """Deck variables that follow from several fields: the thresholds by bond type."""
        return {"uth_bulk": "none" if self.crack_line_only else repr(self.u_th),
                "uth_held": "none"}

    def as_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["delta"] = self.delta
        d["dt_crit"] = self.dt_crit
        d["griffith_strain"] = float(theory.griffith_strain(self.W, self.u_th, K=self.K))
        return d

    @classmethod
    def from_dict(cls, values: dict, where: str = "parameters") -> CrackParams:
        """A record from a dict that may hold derived keys too (``params.json``)."""
        if not isinstance(values, dict):
            raise fail("", where, type(values).__name__, "a JSON object of CrackParams fields",
                       "is not an object")
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in values.items() if k in names})


def deck_fields() -> list[dataclasses.Field]:
    """The fields of :class:`CrackParams` that are variables of the crack deck."""
    return [f for f in dataclasses.fields(CrackParams) if f.metadata.get("deck")]
