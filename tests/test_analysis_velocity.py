"""Tip velocity, terminal velocity and oscillation on synthetic cracks with known
answers, and on the real demo crack."""

from __future__ import annotations

import json

import numpy as np
import pytest

from test_analysis_synthetic import oscillating, straight, with_side_branches, write_events
from viscocrack.analysis.readers import read_events, read_thermo
from viscocrack.analysis.tips import crack_path, find_branches, tip_history
from viscocrack.analysis.velocity import (advance_samples, oscillation_amplitude,
                                          terminal_velocity, tip_velocity, to_c_R, to_c_T)
from viscocrack.analysis import theory


def history(tmp_path, pts):
    return tip_history(read_events(write_events(tmp_path / "events.txt", pts)))


def test_units_come_from_theory():
    assert to_c_R(theory.wave_speed_R()) == pytest.approx(1.0, rel=1e-15)
    assert to_c_T(0.6124) == pytest.approx(1.0, abs=1e-4)
    # c_R scales as sqrt(K): at K = 4 a speed of 2 c_R(1) is one c_R
    assert to_c_R(2 * theory.wave_speed_R(), K=4.0) == pytest.approx(1.0, rel=1e-15)


def test_constant_speed_is_exact(tmp_path):
    """Bonds at y = 0.5, 1.0, ... broken at t = y / v: v(t) = v everywhere and the
    terminal velocity is v, to 1e-9, with a vanishing error."""
    v = 0.3
    t, s = history(tmp_path, straight(v=v, n=240))
    prof = tip_velocity(t, s)
    assert len(prof) == 240 and np.all(prof.n >= 11)
    assert np.max(np.abs(prof.v - v)) < 1e-9
    assert np.array_equal(prof.s, s) and np.array_equal(prof.t, t)
    prof_t = tip_velocity(t, s, window=20.0, kind="time")
    assert np.max(np.abs(prof_t.v - v)) < 1e-9
    tv = terminal_velocity(t, s)
    assert abs(tv.v - v) < 1e-9 and tv.err < 1e-9
    assert tv.s_window == (0.5, 115.0)                  # far edge: last 5 a dropped
    vr, er = tv.in_c_R()
    assert vr == pytest.approx(v / theory.wave_speed_R(), rel=1e-9) and er < 1e-8
    assert tv.in_c_T()[0] == pytest.approx(v / theory.wave_speed_T(), rel=1e-9)
    assert terminal_velocity(t, s, s_far=130.0).s_window[1] == 120.0


def test_plateaus_are_dropped(tmp_path):
    """Side branches add event times at which the main tip does not move: the
    velocity of the main tip is unchanged by them."""
    v = 0.3
    t, s = history(tmp_path, with_side_branches(v=v))
    ta, sa = advance_samples(t, s)
    assert len(ta) == 200 and len(t) > 200
    assert np.max(np.abs(tip_velocity(t, s).v - v)) < 1e-9
    assert abs(terminal_velocity(t, s).v - v) < 1e-9


def test_start_up_is_discarded(tmp_path):
    """A crack accelerating as v(s) = V (1 - exp(-s/l)): the steady window starts
    where the smoothed v first comes within 10 % of its later mean."""
    V, ell = 0.3, 10.0
    s_f = np.linspace(0.0, 150.0, 150 * 400 + 1)
    vf = V * (1 - np.exp(-(s_f + 0.05) / ell))
    inv = 1 / vf
    t_f = np.r_[0.0, np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(s_f))]
    idx = np.arange(200, len(s_f), 200)
    t, s = history(tmp_path, list(zip(t_f[idx], np.full(idx.size, 12.5), s_f[idx])))
    tv = terminal_velocity(t, s)
    s_90 = ell * np.log(10.0)                           # v = 0.9 V
    assert s_90 - 5.0 < tv.s_window[0] < s_90 + 8.0
    assert tv.v == pytest.approx(V, rel=0.03)
    assert 0 < tv.err < 0.03 * V
    # the error covers the remaining drift: the halves differ
    assert tv.v_second > tv.v_first and tv.err_halves > tv.err_fit


def test_oscillation_amplitude_is_recovered(tmp_path):
    """v(s) = V (1 + eps sin(2 pi s / lam)): amplitude eps V within 10 %, the
    terminal velocity is the time-mean speed V sqrt(1 - eps^2) (harmonic mean)."""
    V, eps, lam = 0.3, 0.2, 40.0
    t, s = history(tmp_path, oscillating(v=V, eps=eps, lam=lam, n=600))
    osc = oscillation_amplitude(t, s, window=4.0)
    assert osc.amplitude == pytest.approx(eps * V, rel=0.10)
    assert osc.peak_to_peak == pytest.approx(2 * eps * V, rel=0.10)
    assert osc.relative == pytest.approx(eps, rel=0.12)
    tv = osc.steady
    assert tv.v == pytest.approx(V * np.sqrt(1 - eps**2), rel=0.02)
    assert np.isfinite(tv.err) and tv.err > 0
    # the stated smoothing attenuation: window 10 a on lam = 40 a
    x = np.pi * 10.0 / lam
    F = 3 * (np.sin(x) - x * np.cos(x)) / x**3
    osc10 = oscillation_amplitude(t, s, window=10.0)
    assert osc10.amplitude == pytest.approx(F * eps * V, rel=0.05)
    # a steady crack does not oscillate
    t0, s0 = history(tmp_path, straight(v=V, n=300))
    assert oscillation_amplitude(t0, s0).amplitude < 1e-9


def test_no_steady_window_is_a_clear_error(tmp_path):
    t, s = history(tmp_path, straight(v=0.3, n=12))
    with pytest.raises(ValueError, match="no steady window"):
        terminal_velocity(t, s)
    with pytest.raises(ValueError, match="non-decreasing"):
        tip_velocity([0, 2, 1], [0, 1, 2])
    with pytest.raises(ValueError, match="window"):
        tip_velocity([0, 1, 2], [0, 1, 2], window=-1)
    with pytest.raises(ValueError, match="kind"):
        tip_velocity([0, 1, 2], [0, 1, 2], kind="space")


def test_demo_crack(tmp_path):
    """The real demo scene: a monotone tip that reaches the top, a terminal
    velocity between 0.3 and 0.95 c_R with a finite error, no macroscopic branch."""
    from viscocrack.workflows.demo import DemoParams, run_demo

    p = DemoParams()
    summary = run_demo(p, tmp_path)
    ev = read_events(tmp_path / "events.txt")
    assert len(ev) == summary["broken_bonds"] > p.seed
    t, s = tip_history(ev)
    assert np.all(np.diff(t) > 0) and np.all(np.diff(s) >= 0)
    assert s[-1] > summary["strip_top_y"] - 2.0
    tv = terminal_velocity(t, s, s_far=summary["strip_top_y"])
    v_r, err_r = tv.in_c_R()
    assert 0.3 < v_r < 0.95 and np.isfinite(err_r) and 0 < err_r < 0.1
    cp = crack_path(ev)
    assert not cp.branched and cp.branches[0].kind == "main"
    assert all(b.kind != "branch" for b in find_branches(ev))
    th = read_thermo(tmp_path / "log.lammps")
    assert th["Step"][-1] == p.steps and th["c_kb[3]"][-1] == len(ev)
    (tmp_path / "velocity.json").write_text(json.dumps(
        {"v_over_cR": v_r, "err_over_cR": err_r, "s_window": tv.s_window}))
