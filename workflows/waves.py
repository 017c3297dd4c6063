"""The waves scene: wave speeds, lattice dispersion and viscous attenuation, measured
with the plain deck ``inputs/in.waves.lmp`` in a fully periodic lattice and compared
with :mod:`viscocrack.analysis.theory`.

Every wave runs along y, a lattice axis (the paper's orientation), with wave vector
(0, k); its polarisation is ``"L"`` (displacement along y) or ``"T"`` (along x).  Along
this axis the two branches decouple, so a displacement field e cos(k Y) of either
polarisation is one lattice eigenmode and the lattice is in effect a chain of half-rows
a/2 apart.  Lattice units K = m = a = 1, time sqrt(m/K).

Three experiments (all through the real LAMMPS and the plugin, ``break off``):

``standing``  u = amp e cos(k Y), v = 0 in a periodic box Ly = ny a, k = 2 pi n/Ly.
    The deck writes the mode amplitude q(t) = (2/N) sum u.e cos(k Y) every ``stride``
    steps.  For the linear lattice q obeys, exactly, the two-term recurrence of the
    integrator (docs/stability.md): q_{n+1} = (z1 + z2) q_n - z1 z2 q_{n-1}.  A
    least-squares fit of that recurrence (Prony's method) gives the two roots z per
    step; s = ln(z)/dt are the measured temporal roots (frequency Im s, decay -Re s),
    compared with :func:`theory.damped_mode_roots`.  The integrator's recurrence also
    inverts exactly: for velocity Verlet (``fix nve``; z^2 - (2 - w^2 h^2 - E w^2 h) z + 1 - E w^2 h)
    w^2 = (1 - z1)(1 - z2)/h^2 and E = (1 - z1 z2)/(w^2 h), E = eta0/K, which checks
    the force of the bond style against the dynamical matrix with no dt error.
``pulse``  a Gaussian u = amp e exp(-(Y - y0)^2/2w^2) launched towards +y with
    v = -c du/dY.  The centroid of u^2 moves at the spectrum-weighted group velocity
    (:func:`~viscocrack.analysis.dispersion.pulse_centroid_speed`), within about 1e-3 of c_L or c_T for w = 4a.
``driven``  one row of atoms (one atom per column) driven at frequency omega in a long
    periodic strip, by a force (default) or a prescribed displacement, switched on
    with a smooth ramp that leaves no zero-frequency content; the deck averages
    W u cos(omega t) and W u sin(omega t) per half-row over whole drive periods
    (lock-in, W a Hann weight).  In the steady state U(d) = 2 <W u e^{i omega t}>
    = B1 exp(i k d) (+ B2 exp(i k2 d) for L, an evanescent near field) on each side
    of the source, d the distance from it and k = Re k + i alpha; a least-squares
    fit of that form gives alpha(omega) and Re k(omega), compared with
    :func:`theory.damped_wavenumber` (the exact damped lattice dispersion), with the
    same dispersion at the integrator's dt (:func:`~viscocrack.analysis.dispersion.discrete_damped_wavenumber`), and
    with the continuum (the paper's Eq. e:atenvso, :func:`~viscocrack.analysis.dispersion.continuum_wavenumber`).

The strip is made long enough that a wave that goes round the periodic box is weaker
than the direct one by exp(-``wrap``) where it is measured, and the run long enough
that the front of the ramped wave has passed the measured region; the change of alpha
between the last two lock-in windows is reported as a check of the steady state.
"""

from __future__ import annotations

import math
import pathlib
import tempfile
import time
from dataclasses import dataclass

import numpy as np

from viscocrack.analysis import stability, theory
from viscocrack.analysis.dispersion import (AXIS, continuum_wavenumber, discrete_damped_wavenumber,
                                            discrete_mode_roots, evanescent_wavenumber, order_roots,
                                            paper_omega_max, prony_roots, pulse_centroid_speed)
from .deck import deck_path
from .launch import open_lammps
from .periodic import build_periodic
from .datafile import write_periodic_data

__all__ = [
    "DECK",
    "POLARISATIONS",
    "INTEGRATORS",
    "DRIVES",
    "StandingWave",
    "Pulse",
    "DrivenWave",
    "StandingResult",
    "PulseResult",
    "DrivenResult",
    "fit_driven",
    "run_deck",
    "run_standing",
    "run_pulse",
    "run_driven",
    "wave_speeds",
    "attenuation_sweep",
    "attenuation_figure",
    "markdown_table",
]

DECK = "in.waves.lmp"
POLARISATIONS = ("L", "T")
#: integrators of the deck: ``verlet`` (fix nve, dashpots at half-step velocities),
#: ``verlet_predict`` (fix nve/2d predict yes, at the predicted velocity) and ``heun``
#: (fix heun); the names of :mod:`viscocrack.analysis.stability` and in.crack.lmp
INTEGRATORS = ("verlet", "verlet_predict", "heun")
DRIVES = ("force", "move")


def _check(cls, name, value, ok, need):
    if not ok:
        raise ValueError(f"{cls}.{name} = {value!r} is out of range: need {need}")


def _check_common(cls, p):
    _check(cls, "pol", p.pol, p.pol in POLARISATIONS, "'L' (along y) or 'T' (along x)")
    _check(cls, "eta0", p.eta0, p.eta0 >= 0, "eta0 >= 0")
    _check(cls, "integrator", p.integrator, p.integrator in INTEGRATORS,
           "'verlet', 'verlet_predict' or 'heun'")
    _check(cls, "amp", p.amp, 0 < p.amp <= 1e-2, "0 < amp <= 1e-2 (linear waves)")
    _check(cls, "nx", p.nx, p.nx >= 4 and p.nx % 2 == 0, "an even nx >= 4")


def _dt_force(integrator, eta0) -> dict[str, str]:
    """The deck refuses Heun without damping (no stable dt); the driver allows it."""
    return {"dt_force": "1"} if integrator == "heun" and eta0 == 0 else {}


def _check_dt(cls, name, dt, integrator, eta0):
    """dt below the integrator's stability limit (docs/stability.md).  Heun without
    damping has no stable dt; it is allowed (energy grows by (w dt)^4/4 per step)."""
    _check(cls, name, dt, dt > 0, f"{name} > 0")
    if integrator == "heun" and eta0 == 0:
        return
    dtc = stability.dt_crit_closed_form(integrator, eta0)
    label = {"verlet": "velocity-Verlet", "verlet_predict": "predicted velocity-Verlet"}.get(
        integrator, "Heun")
    _check(cls, name, dt, dt < dtc, f"{name} < {dtc:.4f} ({label} limit for eta0 = {eta0})")


# ----------------------------------------------------------------------------- theory


# ----------------------------------------------------------------------- experiments


@dataclass(frozen=True)
class StandingWave:
    """A standing wave u = amp e cos(k Y), k = 2 pi n/(ny a), started at rest.

    ny, nx : nodes per column (box length ny a) and columns; n : wave index (k);
    pol : 'L' or 'T'; eta0 : dashpot; dt, integrator : as the deck; periods : run
    length in periods of the undamped mode (shortened for strongly damped modes to
    14 decay times of the slowest root); stride : output interval [steps], default
    about 0.25 rad of the fastest root; amp : amplitude [a].
    """

    ny: int = 64
    n: int = 1
    pol: str = "L"
    eta0: float = 0.0
    dt: float = 0.02
    integrator: str = "verlet"
    periods: float = 1.0
    stride: int | None = None
    amp: float = 1e-3
    nx: int = 4

    def __post_init__(self):
        _check_common("StandingWave", self)
        _check("StandingWave", "ny", self.ny, self.ny >= 4, "ny >= 4")
        _check("StandingWave", "n", self.n, 1 <= self.n < self.ny, "1 <= n < ny")
        _check("StandingWave", "periods", self.periods, self.periods > 0, "periods > 0")
        _check_dt("StandingWave", "dt", self.dt, self.integrator, self.eta0)

    @property
    def k(self) -> float:
        """Wavenumber [1/a]."""
        return 2 * math.pi * self.n / self.ny

    @property
    def omega0(self) -> float:
        """Undamped frequency of the mode, exact lattice branch [1/time]."""
        return math.sqrt(float(np.real(theory.branch_frequency_squared(self.k, AXIS, self.pol))))

    def steps(self) -> tuple[int, int]:
        """(number of steps, output stride)."""
        s = discrete_mode_roots(self.k, self.pol, self.eta0)
        fastest = float(np.max(np.abs(s)))
        stride = self.stride or max(1, int(round(0.25 / (fastest * self.dt))))
        t = self.periods * 2 * math.pi / self.omega0
        slow = -float(np.max(s.real))
        if slow > 0:
            t = min(t, 14.0 / slow)
        nout = max(40, int(math.ceil(t / (stride * self.dt))))
        return nout * stride, stride

    def deck_vars(self) -> dict[str, str]:
        nsteps, stride = self.steps()
        return {"mode": "standing", "pol": self.pol, "eta0": repr(self.eta0), "dt": repr(self.dt),
                "integrator": self.integrator, "amp": repr(self.amp), "kwave": repr(self.k),
                "nsteps": str(nsteps), "every": str(stride), **_dt_force(self.integrator, self.eta0)}


@dataclass(frozen=True)
class Pulse:
    """A Gaussian pulse of width ``width`` [a] launched towards +y at the long-wave
    speed of its branch, centred at Ly/4; it runs ``travel`` Ly (no wrap-around).

    ny : nodes per column (Ly = ny a); dt [time]; stride : output interval [steps].
    """

    ny: int = 400
    pol: str = "L"
    width: float = 4.0
    travel: float = 0.5
    dt: float = 0.05
    stride: int = 20
    eta0: float = 0.0
    integrator: str = "verlet"
    amp: float = 1e-3
    nx: int = 4

    def __post_init__(self):
        _check_common("Pulse", self)
        _check("Pulse", "width", self.width, self.width >= 1, "width >= 1 a")
        _check("Pulse", "travel", self.travel, 0 < self.travel < 0.7, "0 < travel < 0.7")
        need = 12 * self.width / (1 - self.travel)
        _check("Pulse", "ny", self.ny, self.ny >= need,
               f"ny >= 12 width/(1 - travel) = {need:.0f} (the pulse must not wrap round)")
        _check_dt("Pulse", "dt", self.dt, self.integrator, self.eta0)

    @property
    def speed(self) -> float:
        return theory.wave_speed_L() if self.pol == "L" else theory.wave_speed_T()

    def deck_vars(self) -> dict[str, str]:
        t = self.travel * self.ny / self.speed
        nsteps = int(math.ceil(t / (self.dt * self.stride))) * self.stride
        return {"mode": "pulse", "pol": self.pol, "eta0": repr(self.eta0), "dt": repr(self.dt),
                "integrator": self.integrator, "amp": repr(self.amp), "width": repr(self.width),
                "nsteps": str(nsteps), "every": str(self.stride), **_dt_force(self.integrator, self.eta0)}


@dataclass(frozen=True)
class DrivenWave:
    """Plane waves driven at real frequency ``omega`` [1/time] from one row of atoms.

    pol, eta0 (> 0), integrator : as the deck.  dt_max : largest time step; the step
    is dt = T/N with N = ceil(T/min(dt_max, phase/omega)) steps per period T, so
    that the lock-in window holds whole periods exactly (phase = omega dt).  ramp :
    length of the drive's smoothstep ramp, in periods.  window, window_time : the
    lock-in window is the smallest whole number of periods that is at least
    ``window`` periods and ``window_time`` long (Hann-weighted unless lockin = 'box';
    a long window rejects the slow long-wave modes of the strip that the start of
    the drive leaves ringing).  d_min : distance [a] from the
    driven row where the fit starts; span : the fit ends where the wave has decayed
    by exp(-span), at least ``min_span`` a further; wrap : the strip is long enough
    that the wave that goes round the box is exp(-wrap) weaker than the direct one
    where it is measured.  settle : extra periods after the ramped front has crossed
    the fitted region.  ny : override the strip length (nodes per column).  drive :
    'force' (a force amp g(t) [K a] on each driven atom, every atom integrated; works
    with both integrators) or 'move' (the driven atoms displaced by amp g(t) [a];
    verlet only).

    The L branch along y has a second, evanescent root (Im k about 1.2-1.4/a); it is
    fitted together with the acoustic one (:func:`fit_driven`), so the fit may start
    next to the source.
    """

    omega: float
    pol: str = "L"
    eta0: float = 1.0
    integrator: str = "verlet"
    dt_max: float = 0.02
    phase: float = 0.005
    ramp: float = 4.0
    window: int = 4
    window_time: float = 40.0
    d_min: float = 1.0
    span: float = 4.0
    min_span: float = 5.0
    wrap: float = 9.0
    settle: float = 4.0
    lockin: str = "hann"
    drive: str = "force"
    amp: float = 1e-3
    nx: int = 4
    ny: int | None = None

    def __post_init__(self):
        _check_common("DrivenWave", self)
        _check("DrivenWave", "omega", self.omega, self.omega > 0, "omega > 0")
        _check("DrivenWave", "lockin", self.lockin, self.lockin in ("hann", "box"), "'hann' or 'box'")
        _check("DrivenWave", "drive", self.drive, self.drive in DRIVES, "'force' or 'move'")
        _check("DrivenWave", "drive", self.drive, self.drive == "force" or self.integrator != "heun",
               "'force' with integrator 'heun' (fix heun allows no other integrating fix)")
        _check("DrivenWave", "eta0", self.eta0, self.eta0 > 0, "eta0 > 0 (damped waves)")
        _check("DrivenWave", "d_min", self.d_min, self.d_min >= 0.5, "d_min >= 0.5 a")
        for name in ("dt_max", "phase", "ramp", "span", "min_span", "wrap", "window_time"):
            _check("DrivenWave", name, getattr(self, name), getattr(self, name) > 0, f"{name} > 0")
        _check("DrivenWave", "window", self.window, int(self.window) == self.window >= 1,
               "an integer window >= 1 (periods)")
        _check_dt("DrivenWave", "dt_max", self.dt_max, self.integrator, self.eta0)
        if self.ny is not None:
            need = 2 * (self.fit_range[1] + 1)
            _check("DrivenWave", "ny", self.ny, self.ny >= need, f"ny >= {need:.0f}")

    @property
    def k_theory(self) -> complex:
        """Exact damped lattice wavenumber (continuous time) [1/a]."""
        return complex(theory.damped_wavenumber(self.omega, AXIS, self.pol, self.eta0))

    @property
    def period(self) -> float:
        return 2 * math.pi / self.omega

    @property
    def steps_per_period(self) -> int:
        return int(math.ceil(self.period / min(self.dt_max, self.phase / self.omega)))

    @property
    def dt(self) -> float:
        return self.period / self.steps_per_period

    @property
    def window_periods(self) -> int:
        """Lock-in window [periods]."""
        return max(int(self.window), int(math.ceil(self.window_time / self.period - 1e-9)))

    @property
    def fit_range(self) -> tuple[float, float]:
        """Distances [a] from the driven row over which U(Y) is fitted."""
        d0 = self.d_min
        return d0, max(d0 + self.min_span, self.span / self.k_theory.imag)

    @property
    def rows(self) -> int:
        """Nodes per column (strip length Ly = rows a)."""
        if self.ny is not None:
            return self.ny
        d1 = self.fit_range[1]
        n = int(math.ceil(2 * d1 + self.wrap / self.k_theory.imag)) + 4
        return n + n % 2

    def steps(self) -> tuple[int, int]:
        """(number of steps, lock-in window in steps)."""
        navg = self.window_periods * self.steps_per_period
        k = self.k_theory
        # the ramped front crosses the fitted region at about the phase speed; allow
        # for a slower group velocity at high frequency
        t = (self.ramp + self.settle) * self.period + self.fit_range[1] / (0.6 * self.omega / k.real)
        nblocks = int(math.ceil(t / (navg * self.dt))) + 2
        return nblocks * navg, navg

    def deck_vars(self) -> dict[str, str]:
        nsteps, navg = self.steps()
        return {"mode": "driven", "pol": self.pol, "eta0": repr(self.eta0), "dt": repr(self.dt),
                "integrator": self.integrator, "amp": repr(self.amp), "omega": repr(self.omega),
                "ramp": repr(self.ramp * self.period), "navg": str(navg), "nsteps": str(nsteps),
                "row": str(self.rows // 2), "window": self.lockin, "drive": self.drive,
                "thermo_every": str(max(1000, nsteps // 10))}


# --------------------------------------------------------------------------- running


def run_deck(variables: dict[str, str], nx: int, ny: int, workdir: str | pathlib.Path,
             *, log: bool = True) -> pathlib.Path:
    """Write the periodic lattice nx x ny, run ``inputs/in.waves.lmp`` with
    ``variables`` (as -var) in ``workdir`` and return the path of its output file."""
    workdir = pathlib.Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    data = write_periodic_data(build_periodic(nx, ny), workdir / "waves.data")
    out = workdir / f"waves.{variables['mode']}.out"
    args = []
    for name, value in {**variables, "data": str(data), "out": str(out)}.items():
        args += ["-var", name, str(value)]
    lmp = open_lammps(args, log=workdir / "log.lammps" if log else None)
    try:
        lmp.file(str(deck_path(DECK)))
    finally:
        lmp.close()
    return out


def _workdir(workdir):
    return pathlib.Path(workdir) if workdir is not None else pathlib.Path(tempfile.mkdtemp(prefix="waves_"))


def _read_ave_time(path) -> np.ndarray:
    rows = [ln.split() for ln in pathlib.Path(path).read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    return np.array(rows, dtype=float)


def _read_ave_chunk(path) -> list[np.ndarray]:
    """Blocks of a fix ave/chunk file: arrays (nchunk, 4) of chunk, count, values."""
    lines = [ln.split() for ln in pathlib.Path(path).read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    blocks, i = [], 0
    while i < len(lines):
        n = int(lines[i][1])
        blocks.append(np.array(lines[i + 1:i + 1 + n], dtype=float))
        i += 1 + n
    return blocks


# --------------------------------------------------------------------------- analysis


@dataclass(frozen=True)
class StandingResult:
    """A measured standing wave.  s : measured temporal roots [1/time] (slowest decay
    first); s_theory : theory.damped_mode_roots (continuous time); s_discrete : the
    integrator's exact roots at dt; w2_inferred, eta0_inferred : the lattice w^2 and
    dashpot recovered from the integrator's recurrence (verlet/heun); w2_theory : the
    exact branch."""

    params: StandingWave
    s: np.ndarray
    s_theory: np.ndarray
    s_discrete: np.ndarray
    w2_inferred: float
    eta0_inferred: float
    w2_theory: float
    seconds: float

    @property
    def omega(self) -> float:
        """Measured angular frequency |Im s| [1/time] (0 for an overdamped mode)."""
        return float(np.abs(self.s[0].imag))

    @property
    def speed(self) -> float:
        """omega/k [a/time]: the wave speed at long wavelength."""
        return self.omega / self.params.k


def run_standing(p: StandingWave, workdir=None) -> StandingResult:
    """Run one standing wave through the deck and measure its temporal roots."""
    wd = _workdir(workdir)
    t0 = time.perf_counter()
    nsteps, stride = p.steps()
    out = run_deck(p.deck_vars(), p.nx, p.ny, wd)
    seconds = time.perf_counter() - t0
    data = _read_ave_time(out)
    q = data[:, 2] / p.amp
    z = prony_roots(q, stride)
    h = p.dt
    s = np.log(z) / h
    if p.integrator == "verlet":
        w2 = float(np.real((1 - z[0]) * (1 - z[1]))) / h**2
        E = float(np.real(1 - z[0] * z[1])) / (w2 * h)
    elif p.integrator == "verlet_predict":
        # the cubic (stability.characteristic_polynomial) at each root is linear in
        # s^2 = w^2 h^2 and sigma = E w^2 h: the real and imaginary parts at both roots
        # (a complex pair, or two real roots of an overdamped mode), in least squares
        zz = np.asarray(z[:2], complex)
        a, b = zz * zz, 1.5 * zz * zz - 2.0 * zz + 0.5
        rhs = -(zz**3 - 2.0 * zz * zz + zz)
        A = np.concatenate([np.stack([a.real, b.real], 1), np.stack([a.imag, b.imag], 1)])
        s2, sigma = np.linalg.lstsq(A, np.concatenate([rhs.real, rhs.imag]), rcond=None)[0]
        w2 = float(s2) / h**2
        E = float(sigma) / (w2 * h)
    else:
        lam = (-1 + np.sqrt(2 * z - 1)) / h
        w2 = float(np.real(lam[0] * lam[1]))
        E = -float(np.real(lam[0] + lam[1])) / w2
    return StandingResult(
        params=p, s=order_roots(s),
        s_theory=discrete_mode_roots(p.k, p.pol, p.eta0),
        s_discrete=discrete_mode_roots(p.k, p.pol, p.eta0, p.dt, p.integrator),
        w2_inferred=w2, eta0_inferred=E,
        w2_theory=float(np.real(theory.branch_frequency_squared(p.k, AXIS, p.pol))),
        seconds=seconds)


@dataclass(frozen=True)
class PulseResult:
    """A measured pulse: centroid speed [a/time] from a straight-line fit of the
    centroid of u^2 against time, the lattice prediction and the long-wave speed."""

    params: Pulse
    speed: float
    speed_lattice: float
    speed_continuum: float
    seconds: float


def run_pulse(p: Pulse, workdir=None) -> PulseResult:
    wd = _workdir(workdir)
    t0 = time.perf_counter()
    out = run_deck(p.deck_vars(), p.nx, p.ny, wd)
    seconds = time.perf_counter() - t0
    data = _read_ave_time(out)
    t, centroid = data[:, 1], data[:, 3] / data[:, 2]
    speed = float(np.polyfit(t, centroid, 1)[0])
    return PulseResult(p, speed, pulse_centroid_speed(p.pol, p.width), p.speed, seconds)


@dataclass(frozen=True)
class DrivenResult:
    """A measured driven wave.  k_plus, k_minus : complex k from the +y and -y sides
    (Re k from the phase, Im k = alpha from ln|U|); k : their mean; k_previous : the
    same from the previous lock-in window (steady-state check); residual : rms of
    the fit of ln U [relative]; k_theory : theory.damped_wavenumber; k_discrete :
    the same at the run's dt and integrator; k_continuum : the paper's continuum."""

    params: DrivenWave
    k_plus: complex
    k_minus: complex
    k_previous: complex
    residual: float
    k_theory: complex
    k_discrete: complex
    k_continuum: complex
    seconds: float

    @property
    def k(self) -> complex:
        return (self.k_plus + self.k_minus) / 2

    @property
    def alpha(self) -> float:
        return self.k.imag

    def row(self) -> dict:
        """Numbers for a table: omega/omega_max, alpha and Re k measured and by theory."""
        p = self.params
        wm = paper_omega_max(p.eta0)
        return {
            "pol": p.pol, "omega": p.omega, "omega/omega_max": p.omega / wm, "dt": p.dt,
            "ny": p.rows, "alpha": self.alpha, "alpha_lattice": self.k_theory.imag,
            "alpha_lattice_dt": self.k_discrete.imag, "alpha_continuum": self.k_continuum.imag,
            "err_lattice": self.alpha / self.k_theory.imag - 1,
            "err_lattice_dt": self.alpha / self.k_discrete.imag - 1,
            "err_continuum": self.alpha / self.k_continuum.imag - 1,
            "re_k": self.k.real, "re_k_lattice": self.k_theory.real,
            "re_k_continuum": self.k_continuum.real,
            "err_re_k_lattice": self.k.real / self.k_theory.real - 1,
            "err_re_k_lattice_dt": self.k.real / self.k_discrete.real - 1,
            "err_re_k_continuum": self.k.real / self.k_continuum.real - 1,
            "sides": abs(self.k_plus.imag - self.k_minus.imag) / self.alpha,
            "steady": abs(self.k_previous.imag - self.alpha) / self.alpha,
            "residual": self.residual, "seconds": self.seconds,
        }


def _fit_roots(d, U, guesses):
    """Fit U(d) = sum_j B_j exp(i k_j d) with relative weights (variable projection:
    the B_j by linear least squares for given k_j).  Returns (k, B, rms residual)."""
    from scipy.optimize import least_squares

    d = np.asarray(d, float)
    w = 1 / np.abs(U)

    def solve(x):
        ks = x[0::2] + 1j * x[1::2]
        E = np.exp(1j * np.outer(d, ks))
        B, *_ = np.linalg.lstsq(E * w[:, None], U * w, rcond=None)
        return ks, B, (E @ B - U) * w

    def resid(x):
        r = solve(x)[2]
        return np.concatenate([r.real, r.imag])

    x0 = np.array([[g.real, g.imag] for g in guesses]).ravel()
    sol = least_squares(resid, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    ks, B, r = solve(sol.x)
    return ks, B, float(np.sqrt(np.mean(np.abs(r) ** 2)))


def fit_driven(block: np.ndarray, p: DrivenWave) -> tuple[complex, complex, float]:
    """Complex k on the +y and -y sides of the driven row from one lock-in block.

    U = 2 (<W u cos> + i <W u sin>) per half-row, d the distance from the nearer
    driven half-row.  On each side U(d) is fitted in p.fit_range by B1 exp(i k1 d)
    (+ B2 exp(i k2 d) for the L branch, whose evanescent root is a near field),
    starting from the continuous-time theory; k1 is returned for both sides, with
    the larger rms relative residual of the two fits.
    """
    hrow = block[:, 0].astype(int)           # chunk = round(2 Y) + 1
    Y = (hrow - 1) / 2.0
    U = 2.0 * (block[:, 2] + 1j * block[:, 3])
    j0 = p.rows // 2
    d0, d1 = p.fit_range
    guesses = [p.k_theory]
    k2 = evanescent_wavenumber(p.k_theory, p.pol)
    if k2 is not None:
        guesses.append(k2)
    out, res = [], []
    for d in (Y - (j0 + 0.5), j0 - Y):
        sel = (d >= d0 - 1e-9) & (d <= d1 + 1e-9)
        ks, _, r = _fit_roots(d[sel], U[sel], guesses)
        out.append(complex(ks[0]))
        res.append(r)
    return out[0], out[1], max(res)


def run_driven(p: DrivenWave, workdir=None) -> DrivenResult:
    """Run one driven wave through the deck and measure k(omega) = Re k + i alpha."""
    wd = _workdir(workdir)
    t0 = time.perf_counter()
    out = run_deck(p.deck_vars(), p.nx, p.rows, wd)
    seconds = time.perf_counter() - t0
    blocks = _read_ave_chunk(out)
    kp, km, res = fit_driven(blocks[-1], p)
    kp0, km0, _ = fit_driven(blocks[-2], p)
    return DrivenResult(
        params=p, k_plus=kp, k_minus=km, k_previous=(kp0 + km0) / 2, residual=res,
        k_theory=p.k_theory,
        k_discrete=discrete_damped_wavenumber(p.omega, p.pol, p.eta0, p.dt, p.integrator),
        k_continuum=complex(continuum_wavenumber(p.omega, p.pol, p.eta0)),
        seconds=seconds)


# ------------------------------------------------------------------------------ sweeps


def wave_speeds(ny: int = 200, dt: float = 0.05, workdir=None) -> dict[str, StandingResult]:
    """c_L and c_T from the n = 1 standing wave of a box ny a long (k = 2 pi/ny)."""
    base = _workdir(workdir)
    return {pol: run_standing(StandingWave(ny=ny, n=1, pol=pol, dt=dt), base / f"speed_{pol}")
            for pol in POLARISATIONS}


def attenuation_sweep(fractions=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8), pol="L",
                      eta0=1.0, workdir=None, progress=None, **kwargs) -> list[DrivenResult]:
    """Driven waves at omega = f omega_max (the paper's omega_max, :func:`paper_omega_max`)."""
    base = _workdir(workdir)
    wm = paper_omega_max(eta0)
    out = []
    for f in fractions:
        r = run_driven(DrivenWave(omega=f * wm, pol=pol, eta0=eta0, **kwargs),
                       base / f"driven_{pol}_{f:.3f}")
        if progress:
            progress(r)
        out.append(r)
    return out


# ------------------------------------------------------------------------------ output


def attenuation_figure(results, path, eta0: float = 1.0, pol: str = "L", extra=None):
    """The paper's attenuation figure: alpha/omega against omega/omega_max (the
    continuum maximum, :func:`paper_omega_max`), with the exact damped lattice
    dispersion, the paper's continuum formula and the measured points; a second
    panel shows Re k(omega).  ``extra``: further results (other polarisation),
    drawn with open markers and their own curves.  Writes a PNG to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    wm = paper_omega_max(eta0)
    f = np.linspace(0.01, 2.0, 400)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
    sets = [(pol, results, "o", "C0", "C1")]
    if extra:
        sets.append((extra[0].params.pol, extra, "s", "C2", "C3"))
    for p, res, marker, c_lat, c_con in sets:
        kl = theory.damped_wavenumber(f * wm, AXIS, p, eta0)
        kc = continuum_wavenumber(f * wm, p, eta0)
        ax1.plot(f, kl.imag / (f * wm), color=c_lat, label=f"{p}: exact damped lattice")
        ax1.plot(f, kc.imag / (f * wm), "--", color=c_con, label=f"{p}: continuum (paper Eq. e:atenvso)")
        ax2.plot(f, kl.real, color=c_lat, label=f"{p}: exact damped lattice")
        ax2.plot(f, kc.real, "--", color=c_con, label=f"{p}: continuum")
        fm = np.array([r.params.omega / wm for r in res])
        ax1.plot(fm, [r.alpha / r.params.omega for r in res], marker, color="k",
                 mfc="none" if marker == "s" else "k", label=f"{p}: LAMMPS, driven waves")
        ax2.plot(fm, [r.k.real for r in res], marker, color="k",
                 mfc="none" if marker == "s" else "k", label=f"{p}: LAMMPS")
    ax1.set_xlabel(r"$\omega/\omega_{\max}$,  $\omega_{\max}=\sqrt{3}K/\eta_0$")
    ax1.set_ylabel(r"$\alpha/\omega$  [$a^{-1}\sqrt{m/K}$]")
    ax1.set_title(f"attenuation along y, $\\eta_0$ = {eta0:g}")
    ax2.set_xlabel(r"$\omega/\omega_{\max}$")
    ax2.set_ylabel(r"Re $k$  [1/a]")
    ax2.set_title("dispersion")
    for ax in (ax1, ax2):
        ax.set_xlim(0, 2.0)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = pathlib.Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def markdown_table(rows: list[dict], columns: list[tuple[str, str, str]]) -> str:
    """A markdown table from dict rows; columns: (key, header, format)."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    sep = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(format(r[k], f) if not isinstance(r[k], str) else r[k]
                              for k, _, f in columns) + " |" for r in rows]
    return "\n".join([head, sep, *body])


def attenuation_error(integrator: str, dt: float, fraction: float = 0.5, eta0: float = 1.0,
                      pol: str = "L", workdir=None) -> tuple[float, int]:
    """Relative error of the measured attenuation alpha of a driven wave at
    omega = fraction * omega_max (the paper's), against the exact damped lattice
    dispersion, at time step (at most) dt; and the force evaluations it took.
    For benchmarks/accuracy.py (error against cost)."""
    p = DrivenWave(omega=fraction * paper_omega_max(eta0), pol=pol, eta0=eta0,
                   integrator=integrator, dt_max=dt, phase=1e9)
    r = run_driven(p, workdir)
    nsteps, _ = p.steps()
    return abs(r.alpha / r.k_theory.imag - 1.0), (2 if integrator == "heun" else 1) * nsteps
