"""Forced steady cracks: the steady-state branch Delta(v) and its consistency limit.

A *forced crack* (``CrackParams(forced=True)``) cuts the crack line's bonds on a
schedule, a bond with midpoint y_b at t* = (y_b - y0) / v, and lets no other bond
break; the largest stretch of the intact bonds of each type is recorded per interval
(``stretch.txt``, compute kelvin/break/stretch; bond type 1: off the crack line, 2:
the crack line ahead of the cut).  In the steady state:

* **the stretch at the cut** s* is the stretch of a crack-line bond at its scheduled
  cut.  The recorded stretch is that of the step t_n of the cut's record, the first
  step past t*, late by delta = t_n - t* in [0, dt), so it is s* + s' delta; over
  many bonds delta is spread evenly, and the straight-line fit of the recorded
  stretches against delta gives s* (its intercept) free of that O(dt) delay.  That
  holds for both cuts of the seed: at the step (``seed_substep`` off), where the
  bond's force is gone from t_n on and the dynamics keep an O(dt) error of their own,
  and at the schedule (on: the force acts until t*, the time column says t*), which
  converges at higher order.
* **the branch**: the field of the linear lattice is proportional to the applied
  strain, so a free crack that breaks at u_th runs steadily at v when it is driven at
  ``Delta(v) = Delta_applied u_th / s*``.
* **consistency**: the steady state of a free crack exists only while no other bond
  reaches s* first: the largest stretch of the off-line bonds over the steady part,
  ``ratio_offline = max / s*``, and of the crack-line bonds still ahead of the cut,
  ``ratio_line``, must stay below 1.  Where ``ratio_offline`` reaches 1, a straight
  steady crack stops being self-consistent (a side branch starts).  |r - r0| is the
  breaking rule (break both); the tension-only ratios are given too.

Lattice units K = m = a = 1.

Examples
--------
>>> import numpy as np
>>> v, dt, y0 = 0.3, 0.05, 0.0
>>> yb = np.arange(1, 400) * 0.5 + 0.25                 # crack-line midpoints
>>> tn = np.ceil((yb - y0) / v / dt) * dt               # the first step past t*
>>> s = 0.1 + 0.02 * (tn - (yb - y0) / v)               # recorded: s* + s' delta
>>> fit = cut_stretch(tn, yb, s, speed=v, y0=y0)
>>> round(fit.s_star, 12), round(fit.rate, 9)
(0.1, 0.02)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import theory
from .checks import positive as _positive
from .readers import Events, check_events

__all__ = ["CutStretch", "ForcedCrack", "StretchWatch", "cut_stretch", "forced_crack",
           "read_stretch_watch"]

BULK, LINE = 1, 2   # bond types of a forced crack's strip: off the line, the crack line


@dataclass(frozen=True)
class StretchWatch:
    """The largest stretches per interval from ``stretch.txt``.

    ``step`` (n,) the end step of each interval; the others (n, ntypes), column t-1
    for bond type t: ``absval`` largest |r - r0| and its midpoint ``x``, ``y`` and
    ``at`` (step); ``ten`` largest r - r0 and ``tx``, ``ty``, ``tat``.
    """

    step: np.ndarray
    absval: np.ndarray
    x: np.ndarray
    y: np.ndarray
    at: np.ndarray
    ten: np.ndarray
    tx: np.ndarray
    ty: np.ndarray
    tat: np.ndarray


def read_stretch_watch(path) -> StretchWatch:
    """Read the fix ave/time file of compute kelvin/break/stretch (mode vector)."""
    steps, blocks = [], []
    with open(path) as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.startswith("#")]
    k = 0
    while k < len(lines):
        head = lines[k].split()
        if len(head) != 2:
            raise ValueError(f"{path}: line {k + 1} is not a block header 'step rows'")
        step, n = int(head[0]), int(head[1])
        rows = [list(map(float, ln.split()[1:])) for ln in lines[k + 1:k + 1 + n]]
        if len(rows) < n or any(len(r) != 8 for r in rows):
            break   # a block cut short by an interrupted write
        steps.append(step)
        blocks.append(rows)
        k += 1 + n
    if not blocks:
        raise ValueError(f"{path} holds no complete block of stretches")
    a = np.array(blocks)                # (n, ntypes, 8)
    return StretchWatch(np.array(steps), *(a[:, :, c] for c in range(8)))


@dataclass(frozen=True)
class CutStretch:
    """The straight-line fit of the recorded cut stretches against the cut delay.

    ``s_star`` the stretch at the scheduled cut (intercept) and ``err`` its standard
    error; ``rate`` the stretch rate s' (slope); ``scatter`` the rms residual; ``n``
    the bonds used; ``by_orientation`` s* of the two bond families of the crack line
    (a check of the steady state's glide symmetry)."""

    s_star: float
    err: float
    rate: float
    scatter: float
    n: int
    by_orientation: tuple


def cut_stretch(t, y, stretch, *, speed: float, y0: float) -> CutStretch:
    """s* from the cuts of a forced crack (times, midpoints, recorded stretches).

    Parameters
    ----------
    t, y, stretch : array_like
        Event times, midpoint y [a] and stretch r - r0 [a] of the cut bonds.
    speed : float
        The forced speed v [a/time].
    y0 : float
        Where the cut started (the seed's start) [a].  The two bond families of the
        crack line have midpoints at 1/4 and 3/4 of a row above y0.
    """
    speed = _positive("speed", speed)
    t, y, s = (np.asarray(v, float) for v in (t, y, stretch))
    if len(t) < 8:
        raise ValueError(f"cut_stretch: {len(t)} cuts are too few for a fit (need 8)")
    delay = t - (y - y0) / speed
    A = np.column_stack([np.ones_like(delay), delay])
    coef, *_ = np.linalg.lstsq(A, s, rcond=None)
    res = s - A @ coef
    dof = max(1, len(s) - 2)
    cov = np.linalg.pinv(A.T @ A) * (res @ res) / dof
    fam = np.floor(2.0 * (y - y0)) % 2       # midpoints a/2 apart alternate families
    by = []
    for f in (0, 1):
        sel = fam == f
        if sel.sum() >= 4:
            c, *_ = np.linalg.lstsq(A[sel], s[sel], rcond=None)
            by.append(float(c[0]))
        else:
            by.append(math.nan)
    return CutStretch(float(coef[0]), float(math.sqrt(cov[0, 0])), float(coef[1]),
                      float(np.sqrt(np.mean(res**2))), int(len(s)), tuple(by))


@dataclass(frozen=True)
class ForcedCrack:
    """The steady state of one forced crack (see the module docstring).

    Attributes
    ----------
    speed : float
        v [a/time]; ``speed_cR`` in units of c_R.
    cut : CutStretch
        s* over the steady part; ``drift`` its relative change from the first to the
        second half of that part (steady: small).
    delta : float
        Delta(v) = delta_applied u_th / s*.
    ratio_offline, ratio_line : float
        Largest |r - r0| over the steady part of the off-line bonds, and of the
        crack-line bonds ahead of the cut, over s*; ``*_tension`` the same in tension.
    offline_where : dict
        Where the off-line maximum was: ``dy`` along the crack from the cut front
        (> 0 ahead), ``dx`` across from the crack line, ``step``.
    steady_from : float
        y [a] from which the cuts count as steady.
    """

    speed: float
    speed_cR: float
    cut: CutStretch
    drift: float
    delta: float
    delta_applied: float
    ratio_offline: float
    ratio_offline_tension: float
    ratio_line: float
    ratio_line_tension: float
    offline_where: dict
    steady_from: float


def forced_crack(events: Events, watch: StretchWatch, *, speed: float, y0: float,
                 xc: float, dt: float, delta_applied: float, u_th: float = 0.1,
                 K: float = 1.0, steady_fraction: float = 0.5) -> ForcedCrack:
    """Analyse a forced crack run (its events and stretch watch).

    Parameters
    ----------
    events : Events
        The cut bonds (every broken bond of a forced run is a cut).
    watch : StretchWatch
        From :func:`read_stretch_watch`.
    speed, y0, xc, dt : float
        Forced speed [a/time], start of the cut [a], x of the crack line [a], time step.
    delta_applied : float
        Delta of the applied strain.
    u_th : float
        The threshold of the free crack the branch is for [a].
    steady_fraction : float
        The last fraction of the crack's advance that counts as steady (0.5: the second
        half).
    """
    check_events(events)
    if not 0 < steady_fraction < 1:
        raise ValueError(f"steady_fraction = {steady_fraction!r} is out of range: need 0 < "
                         "steady_fraction < 1")
    y = np.asarray(events.y, float)
    if len(y) < 16:
        raise ValueError(f"forced_crack: {len(y)} cut bonds are too few (the crack did not run)")
    y_end = float(y.max())
    y_from = y_end - steady_fraction * (y_end - y0)
    sel = y >= y_from
    # the time of each record's stretch and midpoint: its step.  A cut at the step (the
    # seed's substep no) has that time in the time column too; a cut at its schedule
    # (substep yes) has the schedule there, and its stretch is still the step's
    t = np.asarray(events.step, float) * float(dt)
    s = np.asarray(events.stretch, float)
    cut = cut_stretch(t[sel], y[sel], s[sel], speed=speed, y0=y0)
    mid = y_from + 0.5 * (y_end - y_from)
    first = cut_stretch(t[sel & (y < mid)], y[sel & (y < mid)], s[sel & (y < mid)],
                        speed=speed, y0=y0)
    second = cut_stretch(t[sel & (y >= mid)], y[sel & (y >= mid)], s[sel & (y >= mid)],
                         speed=speed, y0=y0)
    drift = (second.s_star - first.s_star) / cut.s_star

    # the watch over the same time: intervals that end after the first steady cut
    t_from = float(t[sel].min())
    keep = watch.step * dt >= t_from
    if not keep.any():
        raise ValueError("forced_crack: the stretch watch has no interval in the steady part")
    ntypes = watch.absval.shape[1]
    off = BULK - 1
    line = LINE - 1 if ntypes >= LINE else None
    k = int(np.argmax(np.where(keep, watch.absval[:, off], -np.inf)))
    at = float(watch.at[k, off]) * dt
    where = {"dy": float(watch.y[k, off] - (y0 + speed * at)),
             "dx": float(watch.x[k, off] - xc), "step": int(watch.at[k, off])}
    s_star = cut.s_star
    rl = float(np.max(watch.absval[keep, line])) / s_star if line is not None else math.nan
    rlt = float(np.max(watch.ten[keep, line])) / s_star if line is not None else math.nan
    cR = float(theory.wave_speed_R(K=K))
    return ForcedCrack(
        speed=float(speed), speed_cR=float(speed) / cR, cut=cut, drift=float(drift),
        delta=float(delta_applied) * float(u_th) / s_star, delta_applied=float(delta_applied),
        ratio_offline=float(watch.absval[k, off]) / s_star,
        ratio_offline_tension=float(np.max(watch.ten[keep, off])) / s_star,
        ratio_line=rl, ratio_line_tension=rlt, offline_where=where, steady_from=y_from)

