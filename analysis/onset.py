"""Onsets: where a crack first branches, and whether it grows on once its seed stops.

Input is an :class:`~viscocrack.analysis.readers.Events` (broken bonds, their times
and midpoints; see :func:`~viscocrack.analysis.readers.read_events`).  Lengths are
in length units (lattice units: a = 1), times in time units (sqrt(m/K)); length
parameters (``window``, ``grip_band``, ``grow_margin``, ``arrest_margin``) are given
in units of the lattice spacing ``a``.  The crack runs along ``axis`` ("y" in the
crack scene: from the lower edge upwards).

Branching onset (:func:`branch_onset`)
--------------------------------------
1. The branches are those of :func:`~viscocrack.analysis.tips.crack_path` (same
   ``link``, ``min_branch``, ``branch_length``): the first branch is the macroscopic
   branch (kind ``"branch"``, at least ``branch_length`` a long) of the main crack
   whose first bond broke first; side branches (shorter) do not count.
2. The tip velocity just before it is the least-squares slope of the main tip's
   advance samples (:func:`~viscocrack.analysis.velocity.advance_samples` of
   :func:`~viscocrack.analysis.tips.tip_history`) broken strictly before that first
   bond, over the last ``window`` a of advance: a one-sided window, so nothing of
   the slowing or jumping after the branch enters.
3. ``grip_time`` is the time of the first broken bond within ``grip_band`` a of a
   grip (the outer node columns, ``grip_x``), of any cluster; ``grip_first`` says
   it came before the branch, i.e. the clamped edges were failing (and unloading
   the strip) when the crack branched, so that branch is not the tip's own
   instability alone.

Seed growth (:func:`seed_growth`)
---------------------------------
The seed is cut from the lower edge (``start``) along the crack line and stops at
``start + seed_length``.  The *advance* is how far the main crack's final tip lies
beyond the end of the seed: ``s_tip - start - seed_length``.  Outcome:

* ``"grows"``: advance >= ``grow_margin`` (default 20 a), or the tip reached the far
  edge (within ``edge`` a of ``s_far``): the crack ran on by itself;
* ``"arrests"``: advance < ``arrest_margin`` (default 2 a): at most a few bonds
  beyond the cut broke;
* ``"partial"``: in between: it grew beyond the seed, then stopped (e.g. a
  branching inertial crack that arrests) or the run ended first.

:func:`minimum_seed` turns the outcomes of a set of seed lengths into the minimum
length for self-sustained growth: the shortest length that grows with every longer
length growing too, and the longest length below it that did not grow (the bracket).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import nonneg as _nonneg
from .checks import positive as _positive
from .readers import Events
from .readers import check_events as _check_events
from .tips import crack_path, tip_history
from .velocity import advance_samples

__all__ = ["BranchOnset", "SeedGrowth", "SEED_OUTCOMES", "branch_onset", "minimum_seed",
           "seed_growth"]

#: Outcomes of :func:`seed_growth`.
SEED_OUTCOMES = ("grows", "partial", "arrests")


# ---------------------------------------------------------------------------
# branching onset
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class BranchOnset:
    """Where and how fast the main crack first branched (see :func:`branch_onset`).

    Attributes
    ----------
    branched : bool
        The main crack has a macroscopic branch.
    time : float
        Time the first branch's first bond broke (time units); NaN if none.
    position : float
        Its branch point's coordinate along the axis (length units); NaN if none.
    x : float
        The branch point's coordinate across the axis (length units); NaN if none.
    angle : float
        Direction of the branch against the axis (degrees, as ``Branch.angle``).
    length : float
        Its length (length units).
    velocity : float
        Main tip velocity over the last ``window`` a before ``time`` (length/time);
        NaN if fewer than 3 advance samples lie in that window.
    n_samples : int
        Advance samples in that window.
    window : float
        Window used (length units).
    grip_time : float
        Time of the first break within ``grip_band`` of a grip (time units); NaN if
        none or if no ``grip_x`` was given.
    grip_first : bool
        The grips started failing before the branch (``grip_time < time``).
    n_branches : int
        Macroscopic branches of the main crack.
    """

    branched: bool
    time: float
    position: float
    x: float
    angle: float
    length: float
    velocity: float
    n_samples: int
    window: float
    grip_time: float
    grip_first: bool
    n_branches: int


def _grip_time(events, grip_x, grip_band, across):
    if grip_x is None or not len(events):
        return math.nan
    lo, hi = float(grip_x[0]), float(grip_x[1])
    if not hi > lo:
        raise ValueError(f"grip_x = {grip_x!r} is out of range: need (low, high) with high > low")
    c = events.xy[:, across]
    near = (c < lo + grip_band) | (c > hi - grip_band)
    return float(events.time[near].min()) if np.any(near) else math.nan


def branch_onset(events: Events, axis: str = "y", a: float = 1.0, *, window: float = 10.0,
                 grip_x: tuple[float, float] | None = None, grip_band: float = 3.0,
                 link: float = 1.5, min_branch: float = 3.0,
                 branch_length: float = 10.0) -> BranchOnset:
    """The first macroscopic branch of the main crack and the tip velocity before it.

    Rule in the module docstring (Branching onset).

    Parameters
    ----------
    events : Events
    axis : {"y", "x", "-y", "-x"}, default "y"
        Crack direction.
    a : float, default 1.0
        Lattice spacing (length units).
    window : float, default 10.0
        Advance (units of a) before the branch over which the velocity is fitted, > 0.
    grip_x : (float, float), optional
        Coordinates across the axis of the two grips' outer node columns (length
        units), e.g. the strip's min and max x; None: no grip test.
    grip_band : float, default 3.0
        A break within this (units of a) of a grip is a grip break (the rule of
        ``summary.json``'s ``grip_breaks``), > 0.
    link, min_branch, branch_length : float
        The branch rule of :func:`~viscocrack.analysis.tips.find_branches` (units of a).

    Returns
    -------
    BranchOnset
    """
    _check_events(events)
    a = _positive("a", a)
    w = _positive("window", window) * a
    band = _positive("grip_band", grip_band) * a
    path = crack_path(events, axis=axis, a=a, link=link, min_branch=min_branch,
                      branch_length=branch_length)
    along = 0 if axis.endswith("x") else 1
    across = 1 - along
    sign = -1.0 if axis.startswith("-") else 1.0
    grip_t = _grip_time(events, grip_x, band, across)
    tree = path.tree
    first = [b for b in path.branches
             if b.kind == "branch" and tree.component[b.nodes[0]] == tree.main_component]
    nan = math.nan
    if not first:
        return BranchOnset(False, nan, nan, nan, nan, nan, nan, 0, w, grip_t, False, 0)
    b = min(first, key=lambda br: (br.start_time, sign * br.start[along]))
    t, s = tip_history(events, axis=axis, a=a, link=link)
    tt, ss = advance_samples(t, s)
    before = tt < b.start_time
    tt, ss = tt[before], ss[before]
    v, n = nan, 0
    if tt.size:
        sel = ss >= ss[-1] - w
        n = int(np.count_nonzero(sel))
        if n >= 3:
            v = float(np.polyfit(tt[sel], ss[sel], 1)[0])
    return BranchOnset(
        branched=True, time=float(b.start_time), position=float(sign * b.start[along]),
        x=float(b.start[across]), angle=float(b.angle), length=float(b.length), velocity=v,
        n_samples=n, window=w, grip_time=grip_t,
        grip_first=bool(np.isfinite(grip_t) and grip_t < b.start_time), n_branches=len(first))


# ---------------------------------------------------------------------------
# seed growth
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SeedGrowth:
    """Did the crack grow on by itself after its seed stopped (:func:`seed_growth`)?

    Attributes
    ----------
    outcome : {"grows", "partial", "arrests"}
    advance : float
        Final main tip beyond the end of the seed (length units; about 0 or slightly
        negative for a crack that stopped with its seed).
    tip : float
        Final main tip coordinate along the axis (length units); NaN without events.
    seed_end : float
        ``start + seed_length`` (length units).
    reached_far_edge : bool
        The tip came within ``edge`` of ``s_far`` (False if no ``s_far``).
    grow_time : float
        Time the main tip first passed ``seed_end + grow_margin`` (time units); NaN
        if it never did.
    """

    outcome: str
    advance: float
    tip: float
    seed_end: float
    reached_far_edge: bool
    grow_time: float


def seed_growth(events: Events, seed_length: float, start: float = 0.0, axis: str = "y",
                a: float = 1.0, *, s_far: float | None = None, edge: float = 4.0,
                grow_margin: float = 20.0, arrest_margin: float = 2.0,
                link: float = 1.5) -> SeedGrowth:
    """Outcome of a crack whose seed stopped at ``seed_length`` (module docstring).

    Parameters
    ----------
    events : Events
    seed_length : float
        Length of the cut (length units), > 0.
    start : float, default 0.0
        Coordinate along the axis at which the cut started (length units): the
        strip's lower edge in the crack scene.
    axis : {"y", "x", "-y", "-x"}, default "y"
    a : float, default 1.0
        Lattice spacing (length units).
    s_far : float, optional
        Far edge along the axis (length units).
    edge : float, default 4.0
        A tip within this of ``s_far`` (units of a) reached the far edge (the crack
        deck stops a run 3 a before it), >= 0.
    grow_margin : float, default 20.0
        Advance beyond the seed (units of a) that counts as growth, > arrest_margin.
    arrest_margin : float, default 2.0
        Advance below this (units of a) is an arrest, > 0.
    link : float, default 1.5
        Link distance of the crack tree (units of a): only the main crack counts.

    Returns
    -------
    SeedGrowth
    """
    _check_events(events)
    a = _positive("a", a)
    length = _positive("seed_length", seed_length)
    grow = _positive("grow_margin", grow_margin) * a
    arrest = _positive("arrest_margin", arrest_margin) * a
    if not grow > arrest:
        raise ValueError(f"grow_margin = {grow_margin!r} is out of range: need grow_margin > "
                         f"arrest_margin = {arrest_margin!r}")
    edge = _nonneg("edge", edge) * a
    sign = -1.0 if axis.startswith("-") else 1.0
    end = sign * float(start) + length
    t, s = tip_history(events, axis=axis, a=a, link=link)
    if not s.size:
        return SeedGrowth("arrests", -length, math.nan, end, False, math.nan)
    tip = float(s[-1])
    adv = tip - end
    far = bool(s_far is not None and tip >= sign * float(s_far) - edge)
    passed = np.flatnonzero(s >= end + grow)
    grow_t = float(t[passed[0]]) if passed.size else math.nan
    outcome = "grows" if (adv >= grow or far) else ("arrests" if adv < arrest else "partial")
    return SeedGrowth(outcome, adv, tip, end, far, grow_t)


def minimum_seed(lengths, outcomes) -> dict:
    """Minimum seed length for self-sustained growth from a set of runs.

    Parameters
    ----------
    lengths : array_like
        Seed lengths (length units).
    outcomes : sequence of str
        The :func:`seed_growth` outcome of each (``"grows"``, ``"partial"``,
        ``"arrests"``); other values (e.g. ``"failed"``) are ignored.

    Returns
    -------
    dict
        ``l_min``: the shortest length that grows with every longer length growing
        too (NaN if the longest length does not grow); ``l_below``: the longest
        length shorter than ``l_min`` that did not grow (NaN if none: ``l_min`` is
        an upper bound only); ``monotonic``: no length below ``l_min`` grew;
        ``n``: runs used.
    """
    ln = np.asarray(lengths, dtype=float).reshape(-1)
    oc = np.asarray(list(outcomes), dtype=object).reshape(-1)
    if ln.size != oc.size:
        raise ValueError(f"lengths and outcomes must have the same length, got {ln.size} "
                         f"and {oc.size}")
    use = np.isin(oc, SEED_OUTCOMES) & np.isfinite(ln)
    ln, oc = ln[use], oc[use]
    order = np.argsort(ln, kind="stable")
    ln, grows = ln[order], oc[order] == "grows"
    out = {"l_min": math.nan, "l_below": math.nan, "monotonic": True, "n": int(ln.size)}
    if not ln.size or not grows[-1]:
        return out
    bad = np.flatnonzero(~grows)
    k = int(bad[-1]) + 1 if bad.size else 0    # first index of the all-grow tail
    out["l_min"] = float(ln[k])
    if bad.size:
        out["l_below"] = float(ln[k - 1])
    out["monotonic"] = not bool(np.any(grows[:k]))
    return out
