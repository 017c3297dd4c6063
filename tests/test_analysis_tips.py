"""Crack tips and branches from synthetic event files with known answers."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from test_analysis_synthetic import X0, branched, straight, with_side_branches, write_events
from viscocrack.analysis.readers import Events, read_events
from viscocrack.analysis.figures import plot_crack
from viscocrack.analysis.tips import crack_path, crack_tree, find_branches, tip_history, tip_track


def events_of(tmp_path, pts, name="events.txt"):
    return read_events(write_events(tmp_path / name, pts))


def test_straight_crack_tip_is_exact(tmp_path):
    """Bonds at y = 0.5, 1.0, ... broken at t = y / v: s(t) is exactly those points."""
    v, n = 0.3, 200
    ev = events_of(tmp_path, straight(v=v, n=n))
    t, s = tip_history(ev)
    y = 0.5 * np.arange(1, n + 1)
    assert np.array_equal(s, y)
    assert np.array_equal(t, y / v)
    tr = tip_track(ev)
    assert np.array_equal(tr.y, y) and np.allclose(tr.x, X0, atol=0.031)

    cp = crack_path(ev)
    assert cp.n_tips == 1 and not cp.branched and cp.n_side == 0 and cp.n_clusters == 1
    main = cp.main
    assert main.kind == "main" and main.parent == -1
    assert np.allclose(main.tip, [X0 + 0.03 * (-1) ** (n - 1), y[-1]])
    assert main.start[1] == 0.5 and main.tip_time == pytest.approx(y[-1] / v, rel=1e-15)
    assert len(main.nodes) == n
    assert abs(main.angle) < 0.1
    # the path is the tip's history
    assert np.all(np.diff(main.path_t) > 0)
    assert np.array_equal(main.position_at(10.0), main.path_xy[np.flatnonzero(main.path_t <= 10)[-1]])
    assert np.all(np.isnan(main.position_at(0.0)))


def test_tip_history_samples_every_event_time(tmp_path):
    """Events that do not move the tip still give samples (s unchanged); ties at
    one time give one sample after all of them."""
    pts = [(1.0, X0, 0.5), (2.0, X0, 1.0), (3.0, X0 + 3, 0.2), (4.0, X0, 1.5), (4.0, X0, 2.0)]
    ev = events_of(tmp_path, pts)
    t, s = tip_history(ev, main_cluster=False)
    assert np.array_equal(t, [1.0, 2.0, 3.0, 4.0])
    assert np.array_equal(s, [0.5, 1.0, 1.0, 2.0])
    t, s = tip_history(ev, axis="-y", main_cluster=False)
    assert np.array_equal(s, [-0.5, -0.5, -0.2, -0.2])
    t, s = tip_history(ev, axis="x", main_cluster=False)
    assert np.array_equal(s, [X0, X0, X0 + 3, X0 + 3])
    # by default only the main crack (the tree of the first bond) counts
    t, s = tip_history(ev)
    assert np.array_equal(t, [1.0, 2.0, 4.0]) and np.array_equal(s, [0.5, 1.0, 2.0])


def test_main_cluster_ignores_detached_breaks(tmp_path):
    pts = straight(v=0.3, n=40) + [(5.1, X0 + 8.0, 60.0)]     # one bond far ahead
    ev = events_of(tmp_path, pts)
    assert tip_history(ev, main_cluster=False)[1].max() == 60.0
    t, s = tip_history(ev)
    assert s.max() == 20.0 and 5.1 not in t
    cp = crack_path(ev)
    assert cp.n_clusters == 2 and cp.n_tips == 1          # the single break is no tip
    # a long crack detached from the main one (e.g. along a grip), broken top down
    grip = [(50.0 + k, X0 + 10.0, 60.0 - 0.5 * k) for k in range(50)]
    ev = events_of(tmp_path, pts + grip, name="grip.txt")
    cp = crack_path(ev)
    assert cp.n_clusters == 3 and [b.kind for b in cp.branches] == ["main", "detached"]
    det = cp.branches[1]
    assert det.start[1] == 60.0 and det.tip[1] == 35.5 and det.length == pytest.approx(24.5)
    assert tip_history(ev)[1].max() == 20.0
    # the largest cluster (50 bonds against 40) as the main crack
    cp = crack_path(ev, main="largest")
    # its trunk ends at its root (the furthest bond along +y); the rest hangs off it
    assert [b.kind for b in cp.branches] == ["main", "branch", "detached"]
    assert cp.main.tip[1] == 60.0 and cp.branches[2].tip[1] == 20.0
    assert tip_history(ev, main="largest")[1].max() == 60.0


def test_branching_crack(tmp_path):
    """A crack that splits at (X0, 30) into two arms at +-30 degrees: both tips are
    found, the branch point is within one lattice spacing, branched is True."""
    pts, p_branch, tips = branched(v=0.3, y_branch=30.0, arm=25.0, angle=30.0)
    ev = events_of(tmp_path, pts)
    cp = crack_path(ev)
    assert cp.branched and cp.n_branches == 1 and cp.n_tips == 2 and cp.n_side == 0
    main, br = cp.branches
    assert (main.kind, br.kind, br.parent) == ("main", "branch", 0)
    found = sorted([tuple(main.tip), tuple(br.tip)])
    assert np.allclose(found, sorted(map(tuple, tips)), atol=1e-9)
    assert np.linalg.norm(br.start - p_branch) <= 1.0
    assert br.start_time == pytest.approx(30.0 / 0.3 + 0.5 / 0.3, abs=1.0 / 0.3)
    assert br.length == pytest.approx(25.0, abs=1.0)
    assert br.tip_time == pytest.approx((30.0 + 25.0) / 0.3, rel=1e-12)
    assert abs(abs(br.angle) - 30.0) < 3.0 and np.sign(br.angle) == -np.sign(main.tip[0] - X0)
    # the main tip runs up the trunk, then up one arm: s(t) keeps increasing
    t, s = tip_history(ev)
    assert s[-1] == pytest.approx(30.0 + 25.0 * math.cos(math.radians(30)), abs=1e-9)
    # each arm's history is monotone in time and in arc length
    for b in cp.branches:
        assert np.all(np.diff(b.path_t) >= 0) and np.all(np.diff(b.path_arc) > 0)
    # with a branch_length above the arm length the arm is a side branch
    cp2 = crack_path(ev, branch_length=30.0)
    assert not cp2.branched and cp2.n_side == 1


def test_side_branches_lengths_and_spacing(tmp_path):
    sides = ((20.0, 4.0), (40.0, 6.0), (60.0, 8.0), (80.0, 5.0))
    ev = events_of(tmp_path, with_side_branches(sides=sides))
    cp = crack_path(ev)
    assert not cp.branched and cp.n_side == 4 and cp.n_tips == 5      # roughness dropped
    assert np.allclose(cp.side_lengths, [ln for _, ln in sides], atol=1.0)
    assert np.allclose(cp.side_positions, [yb for yb, _ in sides], atol=1.0)
    assert cp.side_spacing == pytest.approx(20.0, abs=1.0)
    assert np.allclose(cp.side_spacings, 20.0, atol=1.0)
    for b in cp.branches[1:]:
        assert b.kind == "side" and b.parent == 0
        assert abs(abs(b.angle) - 60.0) < 5.0
    assert cp.main.tip[1] == 100.0
    # min_branch above the shortest side branch drops it
    assert crack_path(ev, min_branch=4.5).n_side == 3
    # lengths are in units of a: the same crack on a lattice twice as large
    ev2 = Events(ev.step, ev.time, ev.id1, ev.id2, 2 * ev.x, 2 * ev.y, ev.z, ev.stretch)
    cp2 = crack_path(ev2, a=2.0)
    assert np.allclose(cp2.side_lengths, 2 * cp.side_lengths)


def test_tree_joins_a_crack_nucleated_ahead(tmp_path):
    """A break ahead of the tip grows into a short crack that the main crack then
    joins: one tree, rooted at the first bond, its main path through the join."""
    main = straight(v=0.3, n=40, zigzag=0.0)                       # y up to 20 by t = 66.7
    ahead = [(30.0 + k, X0, 25.0 + 0.5 * k) for k in range(6)]     # 25 .. 27.5, t = 30 .. 35
    late = [(67.0 + k, X0, 20.5 + 0.5 * k) for k in range(9)]      # closes 20.5 .. 24.5
    ev = events_of(tmp_path, main + ahead + late)
    tree = crack_tree(ev)
    assert tree.n_clusters == 1
    roots = tree.roots
    assert len(roots) == 1 and ev.y[roots[0]] == 0.5
    br = find_branches(ev)
    assert len(br) == 1 and br[0].tip[1] == 27.5
    assert br[0].length == pytest.approx(27.0, abs=1e-9)


def test_bad_arguments(tmp_path):
    ev = events_of(tmp_path, straight(n=10))
    with pytest.raises(ValueError, match="axis"):
        tip_history(ev, axis="z")
    with pytest.raises(ValueError, match="branch_length"):
        find_branches(ev, min_branch=5.0, branch_length=4.0)
    with pytest.raises(ValueError, match="link"):
        crack_tree(ev, link=0.0)
    with pytest.raises(TypeError, match="Events"):
        tip_history(np.zeros((3, 8)))
    empty = Events.empty()
    assert [len(x) for x in tip_history(empty)] == [0, 0]
    assert find_branches(empty) == []
    assert crack_path(empty).n_tips == 0


def test_plot_crack(tmp_path):
    import matplotlib.pyplot as plt

    pts, _, _ = branched()
    ev = events_of(tmp_path, pts)
    lattice = np.array([[x, y] for x in np.arange(0, 25, 0.866) for y in np.arange(0, 60, 1.0)])
    ax = plot_crack(ev, lattice, branches=find_branches(ev))
    ax.figure.savefig(tmp_path / "crack.png")
    assert (tmp_path / "crack.png").stat().st_size > 1000
    assert len(ax.collections) >= 1
    plt.close(ax.figure)
