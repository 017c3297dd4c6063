"""The exact steady state of a forced crack (analysis/steady_theory.py, steady_field.py): against a
LAMMPS forced crack, against itself (two independent routes to the same number), and
its argument checks."""

from __future__ import annotations

import numpy as np
import pytest

from viscocrack.analysis import steady_field as sf
from viscocrack.analysis import steady_theory as st
from viscocrack.analysis import theory
from viscocrack.workflows.params import CrackParams
from viscocrack.workflows.run import run_crack

CR = theory.wave_speed_R()
W, ETA0, V = 12, 1.0, 0.5          # node columns, dissipation, speed [c_R]
WIDTH = float(theory.strip_width(W))


def forced(strain):
    advance = round(10 * WIDTH)
    return CrackParams(W=W, eta0=ETA0, strain=strain, forced=True, seed_speed=V * CR,
                       window=round(4 * WIDTH), advance=advance, dt=0.02,
                       tmax=1.2 * advance / (V * CR) + 50, dump_every=0, thermo_every=50)


@pytest.fixture(scope="module")
def lammps(tmp_path_factory):
    """The summaries of two forced cracks (W = 12, eta0 = 1, 0.5 c_R) at two strains."""
    base = tmp_path_factory.mktemp("steady_theory")
    return {eps: run_crack(forced(eps), base / f"eps{eps:g}", progress=False)
            for eps in (0.0025, 0.005)}


def test_the_theory_is_the_lammps_forced_crack(lammps):
    """The deck's bonds keep their true directions, an O(strain) difference from the
    linear theory (measured: +0.12 % at strain 0.0025, +0.26 % at 0.005); the O(dt) lag
    of a time-stepped cut is fitted out by analysis.steady.cut_stretch (dt = 0.01 and
    0.02 agree to 3e-5).  So: the raw run within 0.5 %, the linear extrapolation to zero
    strain within 0.1 % (measured -0.03 %)."""
    for s in lammps.values():
        assert abs(s["forced_drift"]) < 1e-3 and s["broken_bonds"] > 150   # steady
    r = {eps: s["forced_stretch_at_cut"] / (st.S_AFF_PER_EPS * eps) for eps, s in lammps.items()}
    th = st.cut_stretch_ratio(V, ETA0, W)
    assert r[0.0025] == pytest.approx(th, rel=5e-3)
    assert 2 * r[0.0025] - r[0.005] == pytest.approx(th, rel=1e-3)
    # Delta(v) as viscocrack's forced crack reports it (Delta_applied u_th / s*)
    assert st.steady_branch([V], ETA0, W)["delta"][0] == pytest.approx(
        lammps[0.0025]["forced_delta"], rel=5e-3)


def test_the_undamped_product_is_the_limit_of_the_damped_integral():
    """eta0 = 0 is a finite product over the radiation wavenumbers (phase counting); for
    eta0 > 0 an integral over the kernel's phase and modulus: two independent routes.
    A quadratic in eta0 through 0.0025, 0.005, 0.01 meets the product at eta0 = 0."""
    e = np.array([0.0025, 0.005, 0.01])
    r = np.array([st.cut_stretch_ratio(V, x, W) for x in e])
    limit = np.polyval(np.polyfit(e, r, 2), 0.0)
    assert limit == pytest.approx(st.cut_stretch_ratio(V, 0.0, W), rel=1e-4)


def test_the_field_meets_the_closed_form_at_the_cut_and_the_far_states():
    """The field (Plemelj factor + inverse transform) at the cut is the closed-form s_cut;
    far ahead every bond is affine, far behind the halves have relaxed to their grips
    (the crack line's virtual stretch is the opening, (W - 1) s_aff)."""
    Ws = 8
    bonds, f = sf.steady_field(0.7, 1.0, Ws, [0.0, -400.0, 400.0])
    saff = np.array([st.S_AFF_PER_EPS if b[0] == "d" else 0.0 for b in bonds])
    line = [bonds.index(("d", Ws // 2 - 1, s)) for s in (1, -1)]
    off = [j for j in range(len(bonds)) if j not in line]
    assert f[0, line[0]] == pytest.approx(0.75 * st.cut_stretch_ratio(0.7, 1.0, Ws), rel=2e-4)
    np.testing.assert_allclose(f[2], saff, atol=1e-5)
    np.testing.assert_allclose(f[1, line], 0.75 * (Ws - 1), rtol=1e-5)
    np.testing.assert_allclose(f[1, off], 0.0, atol=1e-5)


def test_the_kernel_limits_and_symmetry():
    k = np.array([0.3, 1.7, 5.0])
    L, Lm = st.kernel(k, V, ETA0, W), st.kernel(-k, V, ETA0, W)
    np.testing.assert_allclose(Lm, np.conj(L), rtol=1e-12)
    assert st.kernel([0.0], V, ETA0, W)[0] == pytest.approx(1 / (W - 1), rel=1e-12)
    assert abs(st.kernel([1e6], V, ETA0, W)[0] - 1) < 1e-5


def test_the_branch_minimum_is_a_minimum():
    d, vg = st.branch_minimum(ETA0, W)
    around = st.steady_branch([vg - 0.02, vg + 0.02], ETA0, W)["delta"]
    assert 0.05 < vg < 0.95 and np.all(around > d)


def test_viscocrack_steady_draws_the_theory_next_to_the_measured_branch(tmp_path):
    from viscocrack.workflows import steady as ws

    v = np.array([0.4, 0.6])
    c = {"forced_speed_cR": v, "forced_delta": np.array([1.75, 1.9]),
         "forced_ratio_offline": np.array([0.8, 0.85])}
    c["features"] = ws.branch_features(v, c["forced_delta"], c["forced_ratio_offline"])
    t = ws._theory_curves({(16, 1.0): c})[(16, 1.0)]
    np.testing.assert_allclose(t["delta"], st.steady_branch(t["v"], 1.0, 16)["delta"])
    assert t["v_c"] is None                 # the measured branch is far from its limit
    ws.plot_steady({(16, 1.0): c}, tmp_path / "steady.png", {(16, 1.0): {**t, "v_c": 0.7}})
    assert (tmp_path / "steady.png").stat().st_size > 1000


@pytest.mark.parametrize("call,message", [
    (lambda: st.cut_stretch_ratio(0.0, 1.0, 12), "v = 0.0 is out of range: need the speed "
                                                  "in units of c_R, 0 < v < 1"),
    (lambda: st.cut_stretch_ratio([0.5, 1.0], 1.0, 12), "0 < v < 1"),
    (lambda: st.cut_stretch_ratio(0.5, -0.1, 12), "eta0 = -0.1 is out of range: need a "
                                                  "dissipation eta0 >= 0"),
    (lambda: st.cut_stretch_ratio(0.5, 1.0, 13), "W = 13 is out of range: need an even"),
    (lambda: st.cut_stretch_ratio(0.5, 1.0, 2), "W = 2 is out of range"),
    (lambda: st.cut_stretch_ratio(0.5, 1.0, 12.0), "W = 12.0 is not an integer"),
    (lambda: st.steady_branch([0.5], 1.0, 12, K=0), "K = 0.0 is out of range: need a spring"),
    (lambda: sf.consistency(0.5, 0.0, 12), "eta0 = 0.0 is out of range: need eta0 > 0"),
    (lambda: sf.steady_field(0.5, 0.0, 12, [0.0]), "eta0 > 0"),
    (lambda: sf.side_branch_onset(1.0, 12, v_from=1.5), "v_from = 1.5 is out of range"),
])
def test_bad_input_is_refused_with_the_allowed_range(call, message):
    with pytest.raises(ValueError, match=message.replace(".", r"\.").replace("(", r"\(")):
        call()
