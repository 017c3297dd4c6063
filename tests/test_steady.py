"""Forced steady cracks: their steady state, the branch Delta(v) against a free crack,
its independence of the applied strain, the consistency ratios, viscocrack steady."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from viscocrack.analysis import theory
from viscocrack.workflows import cli
from viscocrack.workflows.params import CrackParams
from viscocrack.workflows.run import run_crack
from viscocrack.workflows.steady import branch_features as features

CR = theory.wave_speed_R()
W = 16
WIDTH = float(theory.strip_width(W))
EPS_G = float(theory.griffith_strain(W))


def forced(v_cR, delta_applied=1.84, eta0=1.0):
    return CrackParams(W=W, eta0=eta0, strain=delta_applied * EPS_G, forced=True,
                       seed_speed=v_cR * CR, window=4 * WIDTH, advance=10 * WIDTH, dt=0.02,
                       tmax=12 * WIDTH / (v_cR * CR) + 50, dump_every=0, thermo_every=50)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("steady")
    out = {"a": run_crack(forced(0.5), base / "a", progress=False),
           "b": run_crack(forced(0.5, delta_applied=0.92), base / "b", progress=False),
           "c": run_crack(forced(0.5, delta_applied=0.46), base / "c", progress=False)}
    return base, out


def test_a_forced_crack_reaches_a_steady_state_with_the_lattice_symmetry(runs):
    s = runs[1]["a"]
    assert s["broken_bonds"] > 200 and s["grip_breaks"] == 0
    assert abs(s["forced_drift"]) < 2e-3                  # s* the same over the steady part
    fam = s["forced_stretch_families"]
    # the two bond families of the crack line are images of each other (glide symmetry)
    assert fam[0] == pytest.approx(fam[1], rel=2e-4)
    assert s["forced_stretch_err"] < 1e-3 * s["forced_stretch_at_cut"]
    assert s["forced_speed_cR"] == pytest.approx(0.5, rel=1e-12)
    # the crack line rises to the cut: no crack-line bond ahead beyond s* (up to the
    # jitter of time-stepped cuts), and the off-line bonds stay below it at 0.5 c_R
    assert s["forced_ratio_line"] < 1 + 5 * s["forced_stretch_scatter"] / s["forced_stretch_at_cut"]
    assert 0.5 < s["forced_ratio_offline"] < 1


def test_the_branch_is_the_linear_lattice_s_up_to_a_first_order_nonlinearity(runs):
    """The linear lattice scales with the strain, so Delta(v) does not depend on the
    applied strain; the geometric nonlinearity of the bonds moves it by an amount
    proportional to the strain: halving the strain halves the change (measured at W =
    16: -2.1 % from Delta_applied 0.92 to 1.84, -1.0 % from 0.46 to 0.92)."""
    a, b, c = (runs[1][k]["forced_delta"] for k in "abc")
    d1, d2 = a - b, b - c
    assert abs(d1) < 0.05 * b
    assert d1 == pytest.approx(2 * d2, rel=0.3)
    linear = c - d2                           # extrapolated to zero strain
    assert abs(c - linear) < 0.015 * linear


def test_a_seed_that_cuts_at_the_schedule_converges_at_higher_order(tmp_path):
    """The seed's substep yes cuts each bond at its scheduled time: Delta then moves by
    2.7e-5 from dt = 0.04 to 0.02 (W = 16, 0.5 c_R), against 1.0e-3 for cuts at the step
    (whose fit against the delay already removes the first-order bias of the stretch,
    not that of the dynamics); measured at W = 50 in docs/steady_state.md."""
    import dataclasses

    d = {}
    for dt in (0.04, 0.02):
        for sub in (False, True):
            p = dataclasses.replace(forced(0.5), dt=dt, seed_substep=sub)
            s = run_crack(p, tmp_path / f"r{dt}{sub}", progress=False)
            assert s["broken_bonds"] > 200 and s["grip_breaks"] == 0
            d[dt, sub] = s
    step = abs(d[0.04, False]["forced_delta"] - d[0.02, False]["forced_delta"])
    timed = abs(d[0.04, True]["forced_delta"] - d[0.02, True]["forced_delta"])
    assert timed < 0.1 * step, (timed, step)
    assert timed < 1e-4 * d[0.02, True]["forced_delta"]
    # the cuts at the step approach the timed value (4.9e-4 off at dt = 0.02)
    assert abs(d[0.02, False]["forced_delta"] - d[0.02, True]["forced_delta"]) > 3 * timed
    # and the stretches at the cut scatter less about their fit (no step jitter)
    assert d[0.02, True]["forced_stretch_err"] < 0.3 * d[0.02, False]["forced_stretch_err"]


def test_timed_cuts_alike_on_two_ranks(tmp_path):
    """The seed's timed cuts on 2 MPI ranks (the deck's newton_bond off: a bond across
    the ranks is cut on both) give the crack of 1 rank: the same cuts at the same steps
    and times, Delta to 1e-9."""
    import dataclasses

    from viscocrack.analysis.readers import read_events

    p = dataclasses.replace(forced(0.5), dt=0.04, seed_substep=True)
    one = run_crack(p, tmp_path / "np1", progress=False)
    two = run_crack(p, tmp_path / "np2", np=2, progress=False)
    e1, e2 = read_events(tmp_path / "np1" / "events.txt"), read_events(tmp_path / "np2" / "events.txt")
    assert len(e1.step) == len(e2.step) > 100
    o1, o2 = np.lexsort((e1.id2, e1.id1)), np.lexsort((e2.id2, e2.id1))
    assert np.array_equal(e1.id1[o1], e2.id1[o2]) and np.array_equal(e1.step[o1], e2.step[o2])
    assert np.allclose(e1.time[o1], e2.time[o2], rtol=0, atol=1e-9)
    assert two["forced_delta"] == pytest.approx(one["forced_delta"], rel=1e-9)


def test_a_free_crack_at_delta_of_v_runs_at_v(runs, tmp_path):
    """The free crack (only the crack line can break, so it stays straight; in a window,
    so it is long and steady) driven at the Delta the forced crack at 0.5 c_R needs, runs
    at 0.5 c_R."""
    a = runs[1]["a"]
    free = CrackParams(W=W, eta0=1.0, strain=a["forced_delta"] * EPS_G, crack_line_only=True,
                       window=4 * WIDTH, advance=10 * WIDTH, dt=0.02, dump_every=0,
                       tmax=20 * WIDTH / (0.2 * CR))
    s = run_crack(free, tmp_path / "free", progress=False)
    assert s["ran_by_itself"] and not s["branched"]
    assert s["terminal_velocity_cR"] == pytest.approx(0.5, abs=0.01)


def _steady_figure():
    """benchmarks/steady_figure.py, which is a script, not part of the package."""
    import importlib.util

    path = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "steady_figure.py"
    spec = importlib.util.spec_from_file_location("steady_figure", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_steady_figure_rows_a_branch_without_a_consistent_point():
    """A branch whose every point is inconsistent has no threshold: its row says so
    instead of failing (benchmarks/steady_figure.py)."""
    steady_figure = _steady_figure()
    v = np.array([0.1, 0.2])
    c = {"forced_speed_cR": v, "forced_delta": np.array([1.8, 1.5]),
         "forced_ratio_offline": np.array([1.4, 1.1])}
    c["features"] = features(v, c["forced_delta"], c["forced_ratio_offline"])
    assert steady_figure.feature_rows({(50, 0.0): c})[2] == "| 50 | 0 | - | - | - | none up to 0.2 |"


def test_branch_features_read_the_threshold_the_gap_and_the_limit():
    v = np.array([0.1, 0.2, 0.3, 0.5, 0.7, 0.8])
    delta = np.array([2.0, 1.7, 1.75, 1.9, 2.2, 2.5])
    ratio = np.array([0.8, 0.85, 0.86, 0.9, 0.98, 1.04])
    f = features(v, delta, ratio)
    assert f["delta_c"] == 1.7 and f["v_gap"] == 0.2 and f["gap_resolved"]
    assert f["v_c"] == pytest.approx(0.7 + 0.1 * (1 - 0.98) / (1.04 - 0.98))
    assert f["stable"] == [0.2, f["v_c"]]
    assert features(v, delta, ratio * 0.5)["v_c"] is None
    assert f["v_lo"] is None


def test_branch_features_read_the_limit_above_the_gap_when_slow_cracks_are_inconsistent():
    # eta0 = 0 at W = 50 (runs/steady): off-line bonds outstretch the cut ones at 0.1-0.4 c_R
    v = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
    delta = np.array([1.79, 1.48, 1.45, 1.36, 1.15, 1.17, 1.23, 1.31, 1.43])
    ratio = np.array([1.41, 1.11, 1.19, 1.06, 0.84, 0.83, 0.89, 0.98, 1.21])
    f = features(v, delta, ratio)
    assert f["delta_c"] == 1.15 and f["v_gap"] == 0.5
    assert f["v_c"] == pytest.approx(0.8 + 0.1 * 0.02 / 0.23)
    assert f["v_lo"] == pytest.approx(0.4 + 0.1 * 0.06 / 0.22)
    # the minimum sits next to the inconsistent part: a bound, not a resolved gap
    assert not f["gap_resolved"] and f["stable"] == [0.5, f["v_c"]]


def test_viscocrack_steady_writes_the_curve(tmp_path):
    out = tmp_path / "st"
    assert cli.main(["steady", "--eta0", "1", "--W", str(W), "--speeds", "0.4,0.6",
                     "--window-widths", "3", "--advance-widths", "6", "-o", str(out), "-q"]) == 0
    curves = json.loads((out / "steady.json").read_text())
    assert len(curves) == 1 and curves[0]["W"] == W and len(curves[0]["forced_delta"]) == 2
    d = curves[0]["forced_delta"]
    assert 1.2 < d[0] < d[1] < 4          # faster cracks need more driving here
    assert (out / "steady.png").stat().st_size > 1000 and (out / "steady.h5").is_file()
    # benchmarks/steady_figure.py reads the finished sweep back: the table of
    # docs/steady_state.md and its figure; the table prints Delta to 4 decimals and the
    # difference to 2 (half a unit of the last digit is the tolerance)
    steady_figure = _steady_figure()
    rows = steady_figure.table_rows(steady_figure.merged_curves([out]))
    assert len(rows) == 4
    cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows[2:]]
    assert [float(c[3]) for c in cells] == pytest.approx(d, abs=5e-5)
    from viscocrack.analysis import steady_theory
    t = steady_theory.steady_branch([0.4, 0.6], 1.0, W)["delta"]
    assert [float(c[2]) for c in cells] == pytest.approx(list(t), abs=5e-5)
    assert [float(c[4].rstrip(" %")) for c in cells] == pytest.approx(
        [100 * (a / b - 1) for a, b in zip(d, t)], abs=5e-3)
    fig = tmp_path / "fig.png"
    assert steady_figure.main([str(out), "--figure", str(fig), "--no-theory"]) == 0
    assert fig.stat().st_size > 1000
    # the same sweep twice: its points are joined once, not repeated
    twice = steady_figure.merged_curves([out, out])
    assert list(twice[(W, 1.0)]["forced_speed_cR"]) == pytest.approx([0.4, 0.6], abs=1e-9)
    assert twice[(W, 1.0)]["features"]["delta_c"] == pytest.approx(d[0])
    with pytest.raises(SystemExit, match="not a viscocrack steady sweep"):
        steady_figure.merged_curves([tmp_path])
    # a rerun finds the members done and runs nothing
    assert cli.main(["steady", "--eta0", "1", "--W", str(W), "--speeds", "0.4,0.6",
                     "--window-widths", "3", "--advance-widths", "6", "-o", str(out), "-q"]) == 0


@pytest.mark.parametrize("argv,message", [
    (["--W", "15"], "even W"),
    (["--speeds", "0.5,1.2"], "0 < v < 1"),
    (["--eta0", "-1"], "eta0"),
])
def test_viscocrack_steady_refuses_bad_input(tmp_path, capsys, argv, message):
    assert cli.main(["steady", *argv, "-o", str(tmp_path / "x")]) == 2
    assert message in capsys.readouterr().err
