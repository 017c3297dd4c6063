"""Synthetic broken-bond event files with known answers, for the analysis tests.

``write_events`` writes the exact format of ``fix kelvin/break/events`` (two '#'
lines, then ``%lld %.17g %lld %lld %.17g %.17g %.17g %.17g`` rows sorted by
step), independently of the reader. The generators return the rows of cracks
whose tips, branches and velocities are known exactly. Lattice units, a = 1.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

from viscocrack.analysis.readers import read_events

HEADER = ("# kelvin/break broken-bond events, one row per bond, written by viscocrack\n"
          "# step time id1 id2 x y z stretch\n")
DT = 1e-3          # time step of the synthetic runs: steps are distinct unless meant equal
X0 = 12.5          # x of the crack line


def row(step, time, id1, id2, x, y, z=0.0, stretch=0.1):
    """One event row, formatted as the fix's fprintf does."""
    return "%d %.17g %d %d %.17g %.17g %.17g %.17g\n" % (step, time, id1, id2, x, y, z, stretch)


def write_events(path, points, header=True):
    """Write an event file from ``points`` = iterable of (time, x, y).

    Steps are ``round(time / DT)``; rows are sorted by step (stable); atom IDs
    are made up (distinct, id1 < id2). Returns the path.
    """
    pts = sorted(((float(t), float(x), float(y)) for t, x, y in points),
                 key=lambda p: round(p[0] / DT))
    text = HEADER if header else ""
    for k, (t, x, y) in enumerate(pts):
        text += row(round(t / DT), t, 2 * k + 1, 2 * k + 2, x, y)
    path = pathlib.Path(path)
    path.write_text(text)
    return path


# --- cracks with known answers ------------------------------------------------

def straight(v=0.3, n=200, dy=0.5, t0=0.0, zigzag=0.03):
    """Bonds broken at y = dy, 2 dy, ... n dy at t = t0 + y / v; x zig-zags by
    +-zigzag about X0 like the demo crack's alternating diagonal bonds."""
    y = dy * np.arange(1, n + 1)
    x = X0 + zigzag * (-1.0) ** np.arange(n)
    return list(zip(t0 + y / v, x, y))


def branched(v=0.3, y_branch=30.0, arm=25.0, angle=30.0, dy=0.5):
    """A straight trunk up to (X0, y_branch), then two arms at +-angle degrees
    from +y growing simultaneously at speed v. Returns points, branch point, tips."""
    pts = straight(v=v, n=int(round(y_branch / dy)), dy=dy, zigzag=0.0)
    t_b = y_branch / v
    r = dy * np.arange(1, int(round(arm / dy)) + 1)
    tips = []
    for sgn in (+1, -1):
        th = math.radians(sgn * angle)
        x, y = X0 + r * math.sin(th), y_branch + r * math.cos(th)
        pts += list(zip(t_b + r / v, x, y))
        tips.append((x[-1], y[-1]))
    return pts, np.array([X0, y_branch]), np.array(tips)


def with_side_branches(v=0.3, length=100.0, sides=((20.0, 4.0), (40.0, 6.0), (60.0, 8.0),
                                                   (80.0, 5.0)), v_side=0.2, angle=60.0,
                       dy=0.5, rough=(30.0, 50.0)):
    """A straight crack along y with side branches (position, length) at
    +-angle degrees from +y, alternating sides, each grown from the trunk after
    the tip passed; plus single extra broken bonds (roughness) beside the trunk
    at the positions ``rough``."""
    pts = straight(v=v, n=int(round(length / dy)), dy=dy, zigzag=0.0)
    for k, (yb, ln) in enumerate(sides):
        th = math.radians(angle * (1 if k % 2 == 0 else -1))
        r = dy * np.arange(1, int(round(ln / dy)) + 1)
        t = yb / v + 1.0 + r / v_side
        pts += list(zip(t, X0 + r * math.sin(th), yb + r * math.cos(th)))
    for yr in rough:
        pts.append((yr / v + 2.0, X0 + 0.5 * math.sin(math.radians(60)),
                    yr + 0.5 * math.cos(math.radians(60))))
    return pts


def oscillating(v=0.3, eps=0.2, lam=40.0, n=600, dy=0.5, sub=200):
    """A straight crack whose speed oscillates with crack length:
    v(s) = v (1 + eps sin(2 pi s / lam)); t(s) = int_0^s ds'/v(s') (trapezoid on
    ``sub`` points per bond, relative error ~1e-9)."""
    s_fine = np.linspace(0.0, n * dy, n * sub + 1)
    inv = 1.0 / (v * (1.0 + eps * np.sin(2 * np.pi * s_fine / lam)))
    t_fine = np.r_[0.0, np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(s_fine))]
    y = s_fine[sub::sub]
    t = t_fine[sub::sub]
    return list(zip(t, np.full(n, X0), y))


# --- the helpers themselves ----------------------------------------------------

def test_writer_round_trips(tmp_path):
    pts = straight(v=0.3, n=50)
    ev = read_events(write_events(tmp_path / "e.txt", pts))
    assert len(ev) == 50
    t, x, y = (np.array(c) for c in zip(*pts))
    assert np.array_equal(ev.time, t) and np.array_equal(ev.x, x) and np.array_equal(ev.y, y)
    assert np.all(ev.id1 < ev.id2) and np.all(np.diff(ev.step) >= 0)


def test_writer_matches_the_fix_format():
    """A row of a real event file (demo crack) and the helper format agree."""
    real = "193 9.6500000000000004 615 616 12.511193962900471 20.212871352392728 0 0.1000313344510011\n"
    assert row(193, 9.65, 615, 616, 12.511193962900471, 20.212871352392728, 0.0,
               0.1000313344510011) == real


@pytest.mark.parametrize("eps", [0.0, 0.2])
def test_oscillating_generator_is_accurate(eps):
    pts = oscillating(eps=eps, n=80)
    t = np.array([p[0] for p in pts])
    s = np.array([p[2] for p in pts])
    if eps == 0.0:
        assert np.allclose(t, s / 0.3, rtol=1e-12)
    # local speed from the exact derivative matches v(s) at midpoints
    vm = np.diff(s) / np.diff(t)
    sm = 0.5 * (s[1:] + s[:-1])
    ref = 0.3 * (1 + eps * np.sin(2 * np.pi * sm / 40.0))
    assert np.allclose(vm, ref, rtol=2e-3)
