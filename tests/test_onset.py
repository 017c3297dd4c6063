"""Branching onset and seed growth (viscocrack.analysis.onset): exact answers on
synthetic event files, then the same analyses, and the reproduce figures built on
them, on real LAMMPS runs of a few seconds (strips W = 50, L = 60 and 80)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from test_analysis_synthetic import X0, branched, straight, write_events
from viscocrack.analysis.onset import branch_onset, minimum_seed, seed_growth
from viscocrack.analysis.readers import read_events, read_positions
from viscocrack.analysis.tips import crack_path, tip_history
from viscocrack.analysis.velocity import tip_velocity
from viscocrack.workflows import reproduce as rp
from viscocrack.workflows.reproduce import data as rd
from viscocrack.analysis import theory
from viscocrack.workflows.sweep import read_table, run_sweep

CR = theory.wave_speed_R()


# ---- synthetic: known answers ------------------------------------------------------------
def test_branch_onset_of_a_synthetic_fork(tmp_path):
    """A trunk at v = 0.3 up to y = 30, then two arms: the onset is at the fork (within
    one bond: the tree may hang the branch on the other arm's first bond), the arms'
    first bonds break at 30/v + 0.5/v, and the velocity before that is exactly v."""
    v = 0.3
    pts, fork, _ = branched(v=v, y_branch=30.0, arm=25.0, angle=30.0)
    ev = read_events(write_events(tmp_path / "e.txt", pts))
    on = branch_onset(ev)
    assert on.branched and on.n_branches == 1
    assert on.position == pytest.approx(fork[1], abs=0.5)
    assert on.x == pytest.approx(X0, abs=0.5)
    assert on.time == pytest.approx(30.0 / v + 0.5 / v, rel=1e-12)
    assert on.velocity == pytest.approx(v, rel=1e-9)
    assert on.n_samples == 21                          # y = 20.0, 20.5, ..., 30.0
    assert on.length == pytest.approx(25.0, abs=0.5)
    assert abs(abs(on.angle) - 30.0) < 3.0
    assert math.isnan(on.grip_time) and not on.grip_first
    # a shorter window uses fewer samples, same speed
    on5 = branch_onset(ev, window=5.0)
    assert on5.n_samples == 11 and on5.velocity == pytest.approx(v, rel=1e-9)


def test_branch_onset_grip_test(tmp_path):
    """A break at a grip before the fork sets grip_first; one after it does not."""
    pts, _, _ = branched(v=0.3, y_branch=30.0)
    grips = (0.0, 25.0)
    early = read_events(write_events(tmp_path / "a.txt", pts + [(50.0, 1.0, 60.0)]))
    late = read_events(write_events(tmp_path / "b.txt", pts + [(150.0, 24.0, 60.0)]))
    a, b = branch_onset(early, grip_x=grips), branch_onset(late, grip_x=grips)
    assert a.grip_first and a.grip_time == pytest.approx(50.0)
    assert not b.grip_first and b.grip_time == pytest.approx(150.0)
    assert a.position == b.position == pytest.approx(30.0, abs=0.5)   # a detached break: not the crack
    assert math.isnan(branch_onset(early).grip_time)          # no grip_x: no grip test


def test_branch_onset_of_a_straight_crack_and_side_branches(tmp_path):
    ev = read_events(write_events(tmp_path / "s.txt", straight(v=0.3, n=200)))
    on = branch_onset(ev)
    assert not on.branched and on.n_branches == 0
    assert math.isnan(on.velocity) and math.isnan(on.position)
    # arms shorter than branch_length (10 a) are side branches: no onset
    pts, _, _ = branched(v=0.3, y_branch=30.0, arm=6.0)
    assert not branch_onset(read_events(write_events(tmp_path / "t.txt", pts))).branched


def test_onset_parameter_errors(tmp_path):
    ev = read_events(write_events(tmp_path / "s.txt", straight(n=20)))
    with pytest.raises(ValueError, match="window"):
        branch_onset(ev, window=0.0)
    with pytest.raises(ValueError, match="grip_band"):
        branch_onset(ev, grip_band=-1.0)
    with pytest.raises(ValueError, match="grip_x"):
        branch_onset(ev, grip_x=(5.0, 5.0))
    with pytest.raises(ValueError, match="seed_length"):
        seed_growth(ev, 0.0)
    with pytest.raises(ValueError, match="grow_margin"):
        seed_growth(ev, 5.0, grow_margin=1.0, arrest_margin=2.0)
    with pytest.raises(ValueError, match="edge"):
        seed_growth(ev, 5.0, edge=-1.0)
    with pytest.raises(TypeError):
        branch_onset(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="same length"):
        minimum_seed([1.0, 2.0], ["grows"])


def test_seed_growth_outcomes(tmp_path):
    """A straight crack from y = 0.5 to 50: advance = 50 - seed_length."""
    ev = read_events(write_events(tmp_path / "s.txt", straight(v=0.3, n=100, zigzag=0.0)))
    g = seed_growth(ev, 10.0)
    assert g.outcome == "grows" and g.advance == pytest.approx(40.0)
    assert g.grow_time == pytest.approx(30.0 / 0.3)   # tip passes 10 + 20 at t = 30 / v
    assert seed_growth(ev, 49.0).outcome == "arrests"
    p = seed_growth(ev, 40.0)
    assert p.outcome == "partial" and p.advance == pytest.approx(10.0) and math.isnan(p.grow_time)
    far = seed_growth(ev, 40.0, s_far=53.0)           # within 4 a of the far edge: grew
    assert far.outcome == "grows" and far.reached_far_edge
    assert seed_growth(ev, 5.0, start=46.0).outcome == "arrests"   # cut from y = 46 to 51
    assert seed_growth(ev, 10.0, grow_margin=45.0).outcome == "partial"


def test_minimum_seed_rule():
    m = minimum_seed([3, 4, 5, 6, 8], ["arrests", "partial", "grows", "grows", "grows"])
    assert (m["l_min"], m["l_below"], m["monotonic"], m["n"]) == (5.0, 4.0, True, 5)
    # an isolated growth below an arrest: the all-grow tail starts above the arrest
    m = minimum_seed([8, 3, 5, 4], ["grows", "grows", "grows", "arrests"])
    assert (m["l_min"], m["l_below"], m["monotonic"]) == (5.0, 4.0, False)
    m = minimum_seed([3, 4, 5], ["grows", "grows", "grows"])
    assert m["l_min"] == 3.0 and math.isnan(m["l_below"])    # an upper bound only
    assert math.isnan(minimum_seed([3, 4], ["grows", "arrests"])["l_min"])
    m = minimum_seed([3, 4, 5], ["arrests", "failed", "grows"])   # failed runs ignored
    assert (m["l_min"], m["l_below"], m["n"]) == (5.0, 3.0, 2)


# ---- real LAMMPS runs -----------------------------------------------------------------------
# W = 50: strain = Delta * eps_G(50), eps_G = 0.019048
BRANCH_SWEEP = """
[sweep]
name = "repro_tiny_branching"
[base]
W = 50
L = 80
eta0 = 0.5
tmax = 400.0
dump_every = 0
[grid]
strain = [0.0381, 0.0438]
"""
SEED_SWEEP = """
[sweep]
name = "repro_tiny_seed"
[base]
W = 50
L = 60
eta0 = 1.0
strain = 0.0381
seed_release = 0.0
tmax = 300.0
dump_every = 0
[grid]
seed_length = [3.0, 8.0]
"""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """Two tiny sweeps (4 runs, a few seconds): eta0 = 0.5 at Delta 2.0 and 2.3 (L = 80),
    and seeds of 3 a and 8 a at eta0 = 1, Delta 2.0 (L = 60)."""
    d = tmp_path_factory.mktemp("onset")
    out = {}
    for name, text in (("branching", BRANCH_SWEEP), ("seed", SEED_SWEEP)):
        f = d / f"{name}.toml"
        f.write_text(text)
        out[name] = run_sweep(f, progress=False, output=d / name)
        assert (read_table(out[name])["status"] == "finished").all(), name
    out["dir"] = d
    return out


def _member(folder, **match):
    t = read_table(folder)
    i = [k for k in range(len(t["id"])) if all(np.isclose(t[c][k], v) for c, v in match.items())]
    assert len(i) == 1, match
    return folder / t["dir"][i[0]], {c: t[c][i[0]] for c in t}


def test_branch_onset_on_a_real_crack(tiny):
    """Delta 2.3, eta0 = 0.5, L = 80: the crack forks; the onset is where the main path
    first sheds a branch >= 10 a, and the one-sided velocity before it agrees with the
    centred 10 a profile of the tip a few a earlier."""
    d, row = _member(tiny["branching"], strain=0.0438)
    ev = read_events(d / "events.txt")
    pos = read_positions(d / "strip.data")
    gx = (pos[:, 0].min(), pos[:, 0].max())
    on = branch_onset(ev, grip_x=gx)
    assert on.branched and row["branched"] == 1
    assert 0.3 < on.velocity / CR < 1.0, on.velocity / CR
    # the fork lies on the crack, above the seed release and below the final tip
    t, s = tip_history(ev)
    assert 5.0 < on.position < s[-1] - 10.0
    # the tip had passed the branch point by the time the branch's first bond broke
    assert np.interp(on.time, t, s) >= on.position - 1.0
    prof = tip_velocity(t, s)
    k = np.flatnonzero((prof.t < on.time) & (prof.s <= on.position - 5.0))[-1]
    assert on.velocity == pytest.approx(prof.v[k], rel=0.1)
    # grip test, by hand: breaks within 3 a of the outer columns
    near = (ev.x < gx[0] + 3.0) | (ev.x > gx[1] - 3.0)
    first_grip = ev.time[near].min() if near.any() else math.inf
    assert on.grip_first == (first_grip < on.time)
    assert int(near.sum()) == row["grip_breaks"]
    # no macroscopic branch of the main crack broke before the onset
    path = crack_path(ev)
    main = path.tree.main_component
    starts = [b.start_time for b in path.branches
              if b.kind == "branch" and path.tree.component[b.nodes[0]] == main]
    assert min(starts) == on.time


def test_branch_onset_on_a_real_straight_crack(tiny):
    d, row = _member(tiny["branching"], strain=0.0381)
    on = branch_onset(read_events(d / "events.txt"))
    assert not on.branched and math.isnan(on.velocity) and row["branched"] == 0


def test_seed_growth_on_real_runs(tiny):
    """A 3 a cut stops and nothing beyond it breaks; from an 8 a cut the crack runs to
    the far edge.  seed_release = 0: in both runs the cut stopped at its length."""
    short, srow = _member(tiny["seed"], seed_length=3.0)
    long_, lrow = _member(tiny["seed"], seed_length=8.0)
    for d, row in ((short, srow), (long_, lrow)):
        assert json.loads((d / "summary.json").read_text())["seed_state"] == 2
    pos = read_positions(short / "strip.data")
    y0, y1 = pos[:, 1].min(), pos[:, 1].max()
    ev_s, ev_l = read_events(short / "events.txt"), read_events(long_ / "events.txt")
    g_s = seed_growth(ev_s, 3.0, start=y0, s_far=y1)
    g_l = seed_growth(ev_l, 8.0, start=y0, s_far=y1)
    assert g_s.outcome == "arrests" and ev_s.y.max() <= y0 + 3.0 + 2.0
    assert g_l.outcome == "grows" and g_l.reached_far_edge and lrow["reached_far_edge"] == 1
    assert g_l.advance == pytest.approx(lrow["crack_length"] - 8.0, abs=1e-9)


def test_reproduce_branching_and_seed_figures(tiny):
    out = tiny["dir"] / "figs"
    nums = rp.make_figures({"branching": tiny["branching"], "seed": tiny["seed"]}, out,
                           tag="test")
    for name in ("branching.png", "seed.png", "numbers.json"):
        assert (out / name).stat().st_size > 1000, name
    saved = json.loads((out / "numbers.json").read_text())
    (br,) = saved["branching"]["per_eta0"]
    assert br["eta0"] == 0.5 and br["W"] == 50
    t = rd._read(tiny["branching"])
    lo, hi = np.argsort(t["delta"])
    # the first branched run is Delta 2.3; the fastest straight one below it Delta 2.0
    assert br["branch_delta"] == pytest.approx(t["delta"][hi])
    on = branch_onset(read_events(tiny["branching"] / t["dir"][hi] / "events.txt"))
    assert br["v_before_branch"] == pytest.approx(on.velocity / t["c_R"][hi], rel=1e-12)
    assert t["kind"][lo] == "straight" and not branch_onset(
        read_events(tiny["branching"] / t["dir"][lo] / "events.txt")).branched
    assert br["v_straight_max"] == pytest.approx(t["v_cR"][lo], rel=1e-12)
    assert br["delta_straight_max"] == pytest.approx(t["delta"][lo])
    assert nums["branching"]["per_eta0"][0]["runs"][1]["branched"]
    (sd,) = saved["seed"]["per_eta0"]
    assert [r["outcome"] for r in sd["runs"]] == ["arrests", "grows"]
    assert (sd["l_min"], sd["l_below"], sd["monotonic"]) == (8.0, 3.0, True)
