"""Crack-tip velocity: v(t) and v(s), the terminal velocity, its oscillation.

Input is a tip history ``(t, s)``: time (time units) and tip position along
the crack (length units), e.g. from
:func:`~viscocrack.analysis.tips.tip_history`, or a branch's
``(path_t, path_arc)``. Lengths given as parameters (``window`` for
``kind="advance"``, ``edge``, ``min_length``) are in units of the lattice
spacing ``a`` (lattice units: a = 1). Velocities are in length/time; divide by
:func:`~viscocrack.analysis.theory.wave_speed_R` /
:func:`~viscocrack.analysis.theory.wave_speed_T` (or use :func:`to_c_R` /
:func:`to_c_T`) for units of c_R or c_T of the lattice (c_R = 0.9194 c_T = 0.5630 in lattice
units, not the paper's 0.9325 c_T).

Samples (all functions)
-----------------------
A tip history sampled at every event time holds plateaus: times at which some
bond broke but the tip did not move. Only the *advance samples* are used:
the first sample and every sample whose ``s`` is larger than the previous
one, i.e. the times at which the tip reached each new position. For a crack
along a lattice row these are ~a/2 apart in ``s``.

Smoothing (:func:`tip_velocity`)
--------------------------------
``v`` at advance sample i is the slope of an ordinary least-squares line
``s = c + v t`` through all advance samples j in a window centred on i:
``|s_j - s_i| <= window*a/2`` (``kind="advance"``, default: a window of
``window`` lattice spacings of crack advance, default 10) or
``|t_j - t_i| <= window/2`` (``kind="time"``, window in time units). Near the
ends the window is cut off (one-sided). Fewer than ``min_points`` samples
(default 3) give NaN. A crack at constant speed gives that speed exactly at
every sample. To first order in its amplitude, a velocity oscillating
sinusoidally with wavelength ``lam`` in crack advance comes out multiplied by
``F(x) = 3 (sin x - x cos x) / x**3``, ``x = pi window a / lam`` (the
least-squares slope is a parabolically weighted mean of v): ``F = 0.99`` for
``lam = 10 window a``, ``0.94`` for ``4 window a``, ``0.77`` for ``2 window a``.

Steady window (:func:`terminal_velocity`)
------------------------------------------
1. Advance samples with ``s > s_far - edge*a`` are dropped (``s_far``: the far
   edge of the strip if given, else the last tip position; default
   ``edge = 5``), so the approach to the far edge, where the crack runs into
   a free edge, is excluded.
2. ``v_i`` = :func:`tip_velocity` of the remaining samples (same ``window``).
3. ``v_ref`` = mean of ``v_i`` over the samples in the second half of the
   remaining range of ``s``.
4. The window starts at the first sample with ``|v_i - v_ref| <= tol*v_ref``
   (default ``tol = 0.1``): the start-up (seed, acceleration) is discarded
   until the velocity first comes within 10 % of its later mean. Later
   excursions (oscillations) are kept. It ends at the last remaining sample.
5. It must span at least ``min_length*a`` of advance (default 10) and hold at
   least 6 samples, else ``ValueError``.

Terminal velocity and its uncertainty
-------------------------------------
``V`` = slope of the least-squares line ``s = c + V t`` through the advance
samples of the steady window (raw samples, not the smoothed ``v``). Its
uncertainty combines two parts in quadrature::

    err = sqrt(err_fit**2 + err_halves**2)
    err_fit    = sqrt(sum(r**2) / (n - 2) / sum((t - mean(t))**2))
    err_halves = |V_1 - V_2| / 2

``err_fit`` is the standard error of the slope (residuals r; it treats the
lattice-scale jitter as independent noise), ``V_1`` and ``V_2`` are the
slopes of separate fits to the first and the second half of the window's
samples (by count), so a residual drift or a slow oscillation across the
window shows up in ``err_halves``.

Oscillation (:func:`oscillation_amplitude`)
-------------------------------------------
Within the steady window, the smoothed ``v_i`` (the :func:`tip_velocity` of
all advance samples, same ``window``) about their mean: the rms, the
sinusoidal amplitude ``sqrt(2) * rms`` and the peak-to-peak ``max - min``.
The samples are evenly spaced in crack advance, so these are averages over
crack length (the paper plots v against crack length).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from viscocrack.analysis import theory
from .checks import positive as _positive

__all__ = [
    "Oscillation",
    "TerminalVelocity",
    "VelocityProfile",
    "advance_samples",
    "oscillation_amplitude",
    "terminal_velocity",
    "tip_velocity",
    "to_c_R",
    "to_c_T",
]

_KINDS = ("advance", "time")
_MIN_STEADY_SAMPLES = 6


# ---------------------------------------------------------------------------
# units
# ---------------------------------------------------------------------------


def to_c_R(v, K: float = 1.0, m: float = 1.0, a: float = 1.0):
    """Velocity (or velocity error) ``v`` [length/time] in units of c_R."""
    return np.asarray(v, dtype=float) / theory.wave_speed_R(K, m, a)


def to_c_T(v, K: float = 1.0, m: float = 1.0, a: float = 1.0):
    """Velocity (or velocity error) ``v`` [length/time] in units of c_T."""
    return np.asarray(v, dtype=float) / theory.wave_speed_T(K, m, a)


# ---------------------------------------------------------------------------
# samples and local fits
# ---------------------------------------------------------------------------


def advance_samples(t, s):
    """The advance samples of a tip history (module docstring, Samples).

    Parameters
    ----------
    t : array_like
        Times, non-decreasing (time units).
    s : array_like
        Tip positions, non-decreasing (length units).

    Returns
    -------
    t, s : numpy.ndarray
        The first sample and every sample with ``s`` larger than before.

    Raises
    ------
    ValueError
        Shapes differ, values are not finite, t decreases or s decreases.
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    s = np.asarray(s, dtype=float).reshape(-1)
    if t.shape != s.shape:
        raise ValueError(f"t and s must have the same length, got {t.size} and {s.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(s))):
        raise ValueError("t and s must be finite")
    if np.any(np.diff(t) < 0):
        raise ValueError("t must be non-decreasing (a tip history sorted by time)")
    if np.any(np.diff(s) < 0):
        raise ValueError("s must be non-decreasing (a tip position that never recedes, "
                         "e.g. from tip_history)")
    if t.size == 0:
        return t, s
    keep = np.r_[True, s[1:] > s[:-1]]
    return t[keep], s[keep]


def _slope(t, s):
    """OLS slope of s on t, its standard error, and n; NaN if degenerate."""
    n = t.size
    if n < 2:
        return np.nan, np.nan
    tc = t - t.mean()
    stt = float(tc @ tc)
    if stt <= 0:
        return np.nan, np.nan
    sc = s - s.mean()
    v = float(tc @ sc) / stt
    if n < 3:
        return v, np.nan
    r = sc - v * tc
    return v, float(np.sqrt((r @ r) / (n - 2) / stt))


@dataclass(frozen=True, eq=False)
class VelocityProfile:
    """Smoothed tip velocity at the advance samples (see :func:`tip_velocity`).

    Attributes
    ----------
    t : numpy.ndarray
        Times of the advance samples (time units): v(t) is ``(t, v)``.
    s : numpy.ndarray
        Tip positions there (length units): v(s) is ``(s, v)``.
    v : numpy.ndarray
        Velocity (length/time); NaN where the window held too few samples.
    n : numpy.ndarray of int
        Number of samples in each window.
    window : float
        Window width (length units for kind "advance", time units for "time").
    kind : {"advance", "time"}
    """

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    n: np.ndarray
    window: float
    kind: str

    def __len__(self):
        return int(self.t.size)


def tip_velocity(t, s, window: float = 10.0, *, a: float = 1.0, kind: str = "advance",
                 min_points: int = 3) -> VelocityProfile:
    """Tip velocity v(t) and v(s) by windowed linear least squares.

    See the module docstring (Samples, Smoothing) for the rule.

    Parameters
    ----------
    t, s : array_like
        Tip history: times (time units) and positions (length units), both
        non-decreasing, e.g. from ``tip_history``.
    window : float, default 10.0
        Full window width: in units of a of crack advance for
        ``kind="advance"``, in time units for ``kind="time"``.
    a : float, default 1.0
        Lattice spacing (length units).
    kind : {"advance", "time"}, default "advance"
        Whether the window is centred in crack advance or in time.
    min_points : int, default 3
        Fewest samples for a fit (>= 2); fewer give NaN.

    Returns
    -------
    VelocityProfile
    """
    a = _positive("a", a)
    w = _positive("window", window)
    if kind not in _KINDS:
        raise ValueError(f"kind = {kind!r} is not allowed: need one of {_KINDS}")
    if int(min_points) != min_points or min_points < 2:
        raise ValueError(f"min_points = {min_points!r} is out of range: need an integer >= 2")
    tt, ss = advance_samples(t, s)
    half = 0.5 * w * (a if kind == "advance" else 1.0)
    key = ss if kind == "advance" else tt
    slack = 1e-9 * max(half, 1.0)
    lo = np.searchsorted(key, key - half - slack, side="left")
    hi = np.searchsorted(key, key + half + slack, side="right")
    v = np.full(tt.size, np.nan)
    for i, (j0, j1) in enumerate(zip(lo.tolist(), hi.tolist())):
        if j1 - j0 >= min_points:
            v[i] = _slope(tt[j0:j1], ss[j0:j1])[0]
    return VelocityProfile(t=tt, s=ss, v=v, n=(hi - lo).astype(np.int64),
                           window=half * 2, kind=kind)


# ---------------------------------------------------------------------------
# terminal velocity
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TerminalVelocity:
    """Terminal velocity over the steady window (see :func:`terminal_velocity`).

    Attributes
    ----------
    v : float
        Terminal velocity V (length/time).
    err : float
        Its uncertainty ``sqrt(err_fit**2 + err_halves**2)`` (length/time).
    err_fit : float
        Standard error of the least-squares slope (length/time).
    err_halves : float
        ``|v_first - v_second| / 2`` (length/time).
    v_first, v_second : float
        Slopes fitted to the first and second half of the window's samples.
    v_ref : float
        Mean smoothed velocity of the later half (step 3 of the rule).
    t_window, s_window : tuple of float
        First and last time (time units) and tip position (length units) of
        the steady window.
    n : int
        Number of advance samples in it.
    """

    v: float
    err: float
    err_fit: float
    err_halves: float
    v_first: float
    v_second: float
    v_ref: float
    t_window: tuple
    s_window: tuple
    n: int

    def in_c_R(self, K: float = 1.0, m: float = 1.0, a: float = 1.0):
        """``(v, err)`` in units of the lattice's c_R."""
        c = theory.wave_speed_R(K, m, a)
        return self.v / c, self.err / c

    def in_c_T(self, K: float = 1.0, m: float = 1.0, a: float = 1.0):
        """``(v, err)`` in units of the lattice's c_T."""
        c = theory.wave_speed_T(K, m, a)
        return self.v / c, self.err / c


def _steady_indices(tt, ss, window, tol, edge, s_far, min_length, a):
    """Steady window (slice into the advance samples) and v_ref; rule steps 1-5."""
    if tt.size == 0:
        raise ValueError("no steady window: the tip history is empty")
    end_s = float(ss[-1]) if s_far is None else float(s_far)
    keep = ss <= end_s - edge * a
    n_keep = int(np.count_nonzero(keep))        # s is increasing: a prefix
    if n_keep < _MIN_STEADY_SAMPLES:
        raise ValueError(
            f"no steady window: only {n_keep} tip positions lie more than edge = "
            f"{edge:g} a before the far end s = {end_s:g}; need at least "
            f"{_MIN_STEADY_SAMPLES} (a longer crack, or a smaller edge)"
        )
    t_k, s_k = tt[:n_keep], ss[:n_keep]
    prof = tip_velocity(t_k, s_k, window, a=a)
    v = prof.v
    mid = 0.5 * (s_k[0] + s_k[-1])
    later = (s_k >= mid) & np.isfinite(v)
    if not np.any(later):
        raise ValueError("no steady window: no velocity in the later half of the crack "
                         f"(window = {window:g} a is too wide for {n_keep} samples?)")
    v_ref = float(v[later].mean())
    if not v_ref > 0:
        raise ValueError(f"no steady window: the later mean velocity is {v_ref:g} <= 0")
    near = np.flatnonzero(np.abs(v - v_ref) <= tol * v_ref)
    if near.size == 0:
        raise ValueError(f"no steady window: the smoothed velocity never comes within "
                         f"tol = {tol:g} of its later mean {v_ref:.4g}")
    i0 = int(near[0])
    span = float(s_k[-1] - s_k[i0])
    n = n_keep - i0
    if span < min_length * a or n < _MIN_STEADY_SAMPLES:
        raise ValueError(
            f"no steady window: the velocity first comes within tol = {tol:g} of its "
            f"later mean {v_ref:.4g} at s = {s_k[i0]:.4g}, leaving {span:.4g} of crack "
            f"advance ({n} samples) before s = {s_k[-1]:.4g}; need min_length = "
            f"{min_length:g} a and {_MIN_STEADY_SAMPLES} samples (the crack may still "
            "be accelerating: a longer strip, a larger tol or a smaller min_length)"
        )
    return i0, n_keep, v_ref


def terminal_velocity(t, s, *, window: float = 10.0, tol: float = 0.1,
                      edge: float = 5.0, s_far: float | None = None,
                      min_length: float = 10.0, a: float = 1.0) -> TerminalVelocity:
    """Terminal velocity of a crack over its steady window, with an uncertainty.

    The steady-window rule and the uncertainty are stated in the module
    docstring (Steady window; Terminal velocity and its uncertainty).

    Parameters
    ----------
    t, s : array_like
        Tip history (time units, length units), both non-decreasing.
    window : float, default 10.0
        Smoothing window of :func:`tip_velocity`, units of a of crack advance.
    tol : float, default 0.1
        Relative band about the later mean velocity that ends the start-up.
    edge : float, default 5.0
        Advance excluded before the far end (units of a), >= 0.
    s_far : float, optional
        Position of the far edge along the axis (length units); default: the
        last tip position.
    min_length : float, default 10.0
        Shortest steady window (units of a).
    a : float, default 1.0
        Lattice spacing (length units).

    Returns
    -------
    TerminalVelocity

    Raises
    ------
    ValueError
        No steady window (the message says which step failed and why).
    """
    a = _positive("a", a)
    tol = _positive("tol", tol)
    min_length = _positive("min_length", min_length)
    edge = float(edge)
    if not np.isfinite(edge) or edge < 0:
        raise ValueError(f"edge = {edge!r} is out of range: need a finite edge >= 0")
    tt, ss = advance_samples(t, s)
    i0, i1, v_ref = _steady_indices(tt, ss, window, tol, edge, s_far, min_length, a)
    tw, sw = tt[i0:i1], ss[i0:i1]
    v, err_fit = _slope(tw, sw)
    h = tw.size // 2
    v1, _ = _slope(tw[:h], sw[:h])
    v2, _ = _slope(tw[h:], sw[h:])
    err_halves = 0.5 * abs(v1 - v2)
    return TerminalVelocity(
        v=v, err=float(np.hypot(err_fit, err_halves)), err_fit=err_fit,
        err_halves=float(err_halves), v_first=v1, v_second=v2, v_ref=v_ref,
        t_window=(float(tw[0]), float(tw[-1])), s_window=(float(sw[0]), float(sw[-1])),
        n=int(tw.size),
    )


# ---------------------------------------------------------------------------
# oscillation
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Oscillation:
    """Velocity oscillation in the steady window (see :func:`oscillation_amplitude`).

    Attributes
    ----------
    rms : float
        Root mean square of ``v_i - mean`` (length/time).
    amplitude : float
        ``sqrt(2) * rms``: the amplitude of a sinusoid with that rms.
    peak_to_peak : float
        ``max(v_i) - min(v_i)`` (length/time).
    mean : float
        Mean of the smoothed ``v_i`` in the window (length/time).
    n : int
        Number of samples.
    window : float
        Smoothing window used (length units).
    steady : TerminalVelocity
        The steady window.
    """

    rms: float
    amplitude: float
    peak_to_peak: float
    mean: float
    n: int
    window: float
    steady: TerminalVelocity

    @property
    def relative(self) -> float:
        """``amplitude / steady.v``, dimensionless."""
        return self.amplitude / self.steady.v


def oscillation_amplitude(t, s, *, window: float = 10.0,
                          steady: TerminalVelocity | None = None, a: float = 1.0,
                          **steady_kwargs) -> Oscillation:
    """Oscillation of the smoothed tip velocity about its steady mean.

    Rule in the module docstring (Oscillation). Choose ``window`` well below
    the oscillation's wavelength: the amplitude comes out multiplied by
    ``F(pi window a / lam)`` (module docstring, Smoothing).

    Parameters
    ----------
    t, s : array_like
        Tip history (time units, length units).
    window : float, default 10.0
        Smoothing window (units of a of crack advance).
    steady : TerminalVelocity, optional
        Steady window; default ``terminal_velocity(t, s, window=window, a=a,
        **steady_kwargs)``.
    a : float, default 1.0
        Lattice spacing (length units).

    Returns
    -------
    Oscillation
    """
    a = _positive("a", a)
    if steady is None:
        steady = terminal_velocity(t, s, window=window, a=a, **steady_kwargs)
    elif steady_kwargs:
        raise TypeError("pass either steady or the keyword arguments of terminal_velocity")
    prof = tip_velocity(t, s, window, a=a)
    s0, s1 = steady.s_window
    sel = (prof.s >= s0) & (prof.s <= s1) & np.isfinite(prof.v)
    v = prof.v[sel]
    if v.size < 2:
        raise ValueError(f"oscillation: only {v.size} smoothed velocities in the steady window")
    mean = float(v.mean())
    rms = float(np.sqrt(np.mean((v - mean) ** 2)))
    return Oscillation(rms=rms, amplitude=float(np.sqrt(2.0) * rms),
                       peak_to_peak=float(v.max() - v.min()), mean=mean, n=int(v.size),
                       window=prof.window, steady=steady)
