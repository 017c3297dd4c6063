"""Stress fields through real LAMMPS: homogeneous strain (bulk and free edges), static
cracks against K_I / sqrt(2 pi r), the T-stress fit, the run-folder analysis and its errors."""

from __future__ import annotations

import dataclasses
import shutil

import h5py
import numpy as np
import pytest

from conftest import preamble
from test_analysis_energy import short_run
from viscocrack.analysis.readers import read_events, universe
from viscocrack.analysis.columns import DUMP_COLUMNS
from viscocrack.analysis.hdf5 import write_h5_groups
from viscocrack.analysis.stress import StressField, affine_stress, crack_line
from viscocrack.analysis.tstress import fit_t_stress
from viscocrack.workflows.fields import analyze_fields
from viscocrack.analysis import theory
from viscocrack.workflows.lattice import StripParams, bonds_crossing_centre, build_strip
from viscocrack.workflows.datafile import write_data
from viscocrack.workflows.periodic import build_periodic
from viscocrack.workflows.datafile import write_periodic_data

A0 = theory.area_per_node()
DUMP = "id type x y vx vy " + " ".join(DUMP_COLUMNS)


def bond_style(lmp, eta0=0.0, style="break off"):
    """The bond style and the per-atom computes of inputs/in.crack.lmp."""
    lmp.command(f"bond_style kelvin/break {style}")
    lmp.command(f"bond_coeff * 1.0 1.0 {eta0} 0.1")
    lmp.command("compute s all stress/atom NULL bond")
    lmp.command("compute kba all kelvin/break/atom")


def dump_state(lmp, path):
    """One full-precision dump of the current state (run 0)."""
    lmp.command(f"dump d all custom 1 {path} {DUMP}")
    lmp.command("dump_modify d format float %.16g")
    lmp.command("run 0")


# ---- homogeneous states ---------------------------------------------------------------


def test_periodic_lattice_strain_and_strain_rate(lmp, tmp_path):
    """Bulk: elastic stress = (lambda + 2 mu, lambda) eps to 1e-3; the dashpot part of an
    affine strain rate = eta0 / K times the elastic moduli (DESIGN.md), to 1e-3."""
    eps, rate, eta0 = (1e-4, -4e-5), 2e-4, 0.7
    data = write_periodic_data(build_periodic(12, 12, strain=eps), tmp_path / "lat.data")
    lmp.commands_list(preamble("p p p"))
    lmp.command(f"read_data {data}")
    lx = lmp.extract_box()[1][0] - lmp.extract_box()[0][0]
    lmp.command(f"velocity all ramp vx 0 {rate * lx} x 0 {lx} sum no units box")
    bond_style(lmp, eta0=eta0)
    dump_state(lmp, tmp_path / "d.lammpstrj")
    u = universe(data, tmp_path / "d.lammpstrj", additional_columns=True)
    sf = StressField(u, eta0=eta0, bin_size=2.0).run()
    el = sf.results.atoms_elastic[0]
    d = sf.results.atoms_total[0] - el
    want = theory.affine_node_stress(np.diag(eps))
    assert want[0, 0] == pytest.approx(1.2990 * eps[0] + 0.4330 * eps[1], rel=1e-3)
    scale = np.abs(want).max()
    assert np.max(np.abs(el - [want[0, 0], want[1, 1], want[0, 1]])) < 1e-3 * scale
    assert not sf.results.surface[0].any()
    # dashpot part: affine velocities only away from the periodic x boundary
    x = u.atoms.positions[:, 0]
    inside = (x > 1.5) & (x < lx - 1.5)
    want_d = theory.affine_node_stress(np.diag([rate, 0.0]), K=eta0)
    assert np.max(np.abs(d[inside] - [want_d[0, 0], want_d[1, 1], want_d[0, 1]])) \
        < 1e-3 * np.abs(want_d).max()
    # grid means are the same numbers
    g = sf.results.sigma_elastic[0]
    assert np.nanmax(np.abs(g[0] - want[0, 0])) < 1e-3 * scale


@pytest.mark.parametrize("orientation", ["paper", "rotated"])
def test_free_edges_read_the_bulk_stress(lmp, tmp_path, orientation):
    """A homogeneously deformed strip with free edges (zig-zag or straight): with the
    direction rule every atom, edge atoms included, gives the homogeneous stress
    (finite-strain virial) to 1e-3; S / A0 alone does not at the edges."""
    F = np.array([[1.01, 0.003], [0.0, 1.0 - 0.01 / 3]])
    strip = build_strip(StripParams(W=16, L=20, orientation=orientation))
    pos = strip.reference_positions @ F.T
    data = write_data(dataclasses.replace(strip, positions=pos), tmp_path / "s.data")
    lmp.commands_list(preamble("f f p"))
    lmp.command(f"read_data {data}")
    bond_style(lmp)
    dump_state(lmp, tmp_path / "d.lammpstrj")
    u = universe(data, tmp_path / "d.lammpstrj", additional_columns=True)
    sf = StressField(u, eta0=0.0).run()
    R = sf.results
    want = affine_stress(F, orientation=orientation)
    want3 = np.array([want[0, 0], want[1, 1], want[0, 1]])
    ok = ~R.incomplete[0]
    assert ok.sum() >= strip.n_atoms - 8                 # corners only
    assert R.surface[0].sum() > 60            # the edges are in the test
    err = np.abs(R.atoms_elastic[0][ok] - want3).max() / np.abs(want3).max()
    assert err < 1e-3, err
    assert np.all(np.abs(R.atoms_total[0] - R.atoms_elastic[0]) < 1e-12)   # no dashpot
    # the plain per-node area would be wrong at the edges
    ts = u.trajectory[0]
    naive = np.column_stack([ts.data[c] for c in ("c_s[1]", "c_s[2]", "c_s[4]")]) / A0
    edge = R.surface[0] & ok
    assert np.abs(naive[edge] - want3).max() > 0.1 * np.abs(want3).max()
    # the first-order formula of theory agrees to O(strain)
    lin = theory.affine_node_stress(F - np.eye(2)) if orientation == "paper" else None
    if lin is not None:
        assert np.abs(want - lin).max() < 0.03 * np.abs(lin).max()


# ---- static cracks --------------------------------------------------------------------


def minimize_pe(lmp, data, dump=None):
    """Relax with CG (grips = type 2 held), return the total bond energy."""
    lmp.command("clear")
    lmp.commands_list(preamble("f f p"))
    lmp.command(f"read_data {data}")
    bond_style(lmp)
    lmp.command("group held type 2 3")
    lmp.command("fix hold held setforce 0 0 0")
    lmp.command("fix 2d all enforce2d")
    lmp.command("thermo_style custom step pe fnorm")
    lmp.command("thermo_modify norm no")
    lmp.command("min_style cg")
    lmp.command("minimize 0 1e-10 20000 40000")
    assert lmp.get_thermo("fnorm") < 1e-9
    pe = lmp.get_thermo("pe")
    if dump is not None:
        dump_state(lmp, dump)
    return pe


def cut_crack(strip, y_last):
    """The strip without the bonds across the centre line with (reference) midpoint
    y <= y_last."""
    cross = bonds_crossing_centre(strip)
    mid = strip.reference_positions[strip.bonds[cross]].mean(axis=1)[:, 1]
    keep = np.setdiff1d(np.arange(strip.n_bonds), cross[mid <= y_last + 1e-9])
    return dataclasses.replace(strip, bonds=strip.bonds[keep], bond_types=strip.bond_types[keep])


def crossing_midpoints(strip):
    cross = bonds_crossing_centre(strip)
    return np.sort(strip.reference_positions[strip.bonds[cross]].mean(axis=1)[:, 1])


def crack_line_ratio(sf, u, K):
    x = np.asarray(u.trajectory[0].positions[:, :2], float)
    idx, d1, _ = crack_line(x, sf.results.tip[0], "y", r_max=10.0)
    band = d1 >= 3.0
    sxx = sf.results.atoms_elastic[0][idx[band], 0]
    return d1[band], sxx * np.sqrt(2 * np.pi * d1[band]) / K


def test_static_crack_follows_the_K_field(lmp, tmp_path):
    """A static crack loaded by the K_I displacement field (kappa = 2) on the atoms beyond
    R = 25 a from the tip: sigma_xx ahead of the tip = K_I / sqrt(2 pi r) within 10 % over
    3 a < r < 10 a with K_I = sqrt(E' G), G from the energy released by one more lattice
    step of crack (measured: 3 %); the fitted T-stress is ~0."""
    R, K_imp = 25.0, 0.02
    strip = build_strip(StripParams(W=66, L=58))
    xc = strip.centre_x
    mids = crossing_midpoints(strip)
    y_last = mids[np.searchsorted(mids, strip.positions[:, 1].mean())]
    origin = np.array([xc, y_last + 0.5])               # the first intact bond
    mu, kappa = theory.shear_modulus(), 2.0
    p = strip.reference_positions - origin
    r, th = np.hypot(p[:, 0], p[:, 1]), np.arctan2(p[:, 0], p[:, 1])   # theta from +y
    c = K_imp / (2 * mu) * np.sqrt(r / (2 * np.pi))
    u_along = c * np.cos(th / 2) * (kappa - 1 + 2 * np.sin(th / 2) ** 2)
    u_open = c * np.sin(th / 2) * (kappa + 1 - 2 * np.cos(th / 2) ** 2)
    pos = strip.reference_positions + np.column_stack([u_open, u_along])
    types = np.where(r > R, 2, 1)                        # the loaded ring is held
    loaded = dataclasses.replace(strip, positions=pos, types=types)
    d1 = write_data(cut_crack(loaded, y_last), tmp_path / "l.data")
    d2 = write_data(cut_crack(loaded, y_last + 1.0), tmp_path / "l1.data")
    e1 = minimize_pe(lmp, d1, dump=tmp_path / "l.lammpstrj")
    e2 = minimize_pe(lmp, d2)
    G = e1 - e2                                          # per unit advance (a = 1)
    K_G = np.sqrt(theory.youngs_modulus() * G)
    assert K_G == pytest.approx(K_imp, rel=0.03)
    u = universe(d1, tmp_path / "l.lammpstrj", additional_columns=True)
    sf = StressField(u, tip=(xc, y_last), speed=0.0, eta0=0.0).run()
    rr, ratio = crack_line_ratio(sf, u, K_G)
    assert len(rr) >= 12
    assert np.max(np.abs(ratio - 1)) < 0.10, dict(zip(rr.round(2), ratio.round(4)))
    fit = sf.results.fits[0][0]
    assert fit.k == pytest.approx(K_G, rel=0.05)
    assert abs(fit.t_stress) < 0.02 * K_G / np.sqrt(2 * np.pi * 5.0)


def test_static_crack_in_a_clamped_strip(lmp, tmp_path):
    """Crack of length 50 a from the lower edge of the clamped W = 50 strip at eps = 0.01:
    G from the energy = (1/2)(lambda + 2 mu) eps^2 W_phys to 2 %; the strip is far from
    K-dominated over 3 a < r < 10 a (sigma_xx is 1.25 to 1.8 times K/sqrt(2 pi r), the
    strip's next term), but the two-term fit sigma_xx sqrt(2 pi r) = K (1 + beta r)
    returns K = sqrt(E' G) to 5 % (measured 0.1 %); T ~ -2 mu eps."""
    eps = 0.01
    strip = build_strip(StripParams(W=50, L=100, prestrain=eps))
    mids = crossing_midpoints(strip)
    y_last = mids[np.searchsorted(mids, strip.positions[:, 1].min() + 50.0)]
    d1 = write_data(cut_crack(strip, y_last), tmp_path / "c.data")
    d2 = write_data(cut_crack(strip, y_last + 1.0), tmp_path / "c1.data")
    e1 = minimize_pe(lmp, d1, dump=tmp_path / "c.lammpstrj")
    e2 = minimize_pe(lmp, d2)
    G = e1 - e2
    assert G == pytest.approx(float(theory.strip_energy_release(eps, 50)), rel=0.02)
    K_G = np.sqrt(theory.youngs_modulus() * G)
    u = universe(d1, tmp_path / "c.lammpstrj", additional_columns=True)
    sf = StressField(u, tip=(strip.centre_x, y_last), speed=0.0, eta0=0.0).run()
    rr, ratio = crack_line_ratio(sf, u, K_G)
    assert 1.15 < ratio.min() and ratio.max() < 2.0       # not K-dominated here
    (k0, k1), *_ = np.linalg.lstsq(np.column_stack([np.ones_like(rr), rr]), ratio, rcond=None)
    assert k0 == pytest.approx(1.0, abs=0.05)
    fit = sf.results.fits[0][0]                          # the same, inside fit_t_stress
    assert fit.k == pytest.approx(K_G, rel=0.05)
    assert 0.6 < fit.t_stress / (-theory.SQRT3 / 2 * eps) < 1.1   # same sign and size


# ---- the T-stress fit on synthetic fields ---------------------------------------------


@pytest.mark.parametrize("v_over_cR", [0.0, 0.3, 0.6])
def test_t_stress_fit_recovers_T_and_K(v_over_cR):
    """sigma = K Sigma(theta, v)/sqrt(2 pi rho) + B sqrt(rho) + (T + c rho) e_par e_par on
    the two columns beside the crack line: the fit returns T and K; the raw value at
    r* = 5 a is T plus the dynamic singular excess (Cotterell-Rice caveat)."""
    v = v_over_cR * theory.wave_speed_R()
    K, T = 0.2, -0.03
    y = np.arange(0.5, 12.0, 0.5)
    x = np.where(np.arange(len(y)) % 2, 0.433, -0.433)
    rho, th = np.hypot(x, y), np.arctan2(x, y)
    if v > 0:
        s11, s22, _ = theory.mode_I_angular_stress(th, v)
    else:
        s11 = np.cos(th / 2) * (1 - np.sin(th / 2) * np.sin(1.5 * th))
        s22 = np.cos(th / 2) * (1 + np.sin(th / 2) * np.sin(1.5 * th))
    w = K / np.sqrt(2 * np.pi * rho)
    fit = fit_t_stress(y, x, w * s11 + T, w * s22, v)
    assert fit.t_stress == pytest.approx(T, rel=1e-9)
    assert fit.t_mean == pytest.approx(T, rel=1e-9)
    assert fit.k == pytest.approx(K, rel=1e-9)
    B, c = 0.004, -3e-4                                  # next terms of the expansion
    fit2 = fit_t_stress(y, x, w * s11 + B * np.sqrt(rho) + T + c * rho,
                        w * s22 + B * np.sqrt(rho), v)
    assert fit2.t_stress == pytest.approx(T, rel=1e-9)
    assert fit2.k == pytest.approx(K, rel=1e-9) and fit2.slope == pytest.approx(c, rel=1e-6)
    assert fit.ratio == pytest.approx(theory.dynamic_crack_line_ratio(v))
    excess = (fit.ratio - 1) * K / np.sqrt(2 * np.pi * 5.0)
    assert fit.cr_at_r_star == pytest.approx(T + excess, rel=0.05, abs=2e-4)
    if v_over_cR == 0.6:
        assert fit.cr_at_r_star > T + 0.5 * excess      # raw value reads "less stable"


def test_fit_t_stress_bad_input():
    with pytest.raises(ValueError, match="r_band"):
        fit_t_stress([1.0], [0.0], [0.0], [0.0], r_band=(5, 3))
    with pytest.raises(ValueError, match="speed"):
        fit_t_stress([1.0], [0.0], [0.0], [0.0], speed=0.7)
    assert np.isnan(fit_t_stress([1.0], [0.0], [0.0], [0.0]).t_stress)   # too few atoms


# ---- a real run: sanity far ahead, analyze_fields, HDF5, errors ------------------------


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return short_run(tmp_path_factory)


def test_far_ahead_of_the_crack_cr_is_minus_2_mu_eps(run_dir):
    """Frame 0 (affine clamped strip): sigma_par - sigma_perp = the finite-strain virial
    to 1e-3 and -(sqrt 3/2) K eps to O(eps); later frames keep it far ahead of the tip."""
    import json

    p = json.loads((run_dir / "params.json").read_text())
    eps = p["strain"]
    u = universe(run_dir / "strip.data", run_dir / "dump.atoms.lammpstrj", dt=p["dt"],
                 additional_columns=True)
    sf = StressField(u, events=read_events(run_dir / "events.txt"), eta0=p["eta0"]).run()
    R = sf.results
    exact = affine_stress(np.diag([1 + eps, 1.0]))
    ok = ~R.incomplete[0] & ~np.isin(u.atoms.types.astype(int), (2, 3))
    cr0 = R.atoms_elastic[0][ok, 1] - R.atoms_elastic[0][ok, 0]
    assert np.max(np.abs(cr0 - (exact[1, 1] - exact[0, 0]))) < 1e-3 * abs(exact[0, 0])
    assert np.median(cr0) == pytest.approx(-theory.SQRT3 / 2 * eps, rel=0.1)
    # half way, 20 a to 40 a ahead of the tip: between the clamped value and the value of
    # a free end (sigma_yy = 0, sigma_xx = E eps): the short strip's free ends relax it
    f = int(np.nanargmin(np.abs(R.tip[:, 1] - 50.0)))
    yc = 0.5 * (R.y_edges[1:] + R.y_edges[:-1])
    xc = 0.5 * (R.x_edges[1:] + R.x_edges[:-1])
    far = (yc > R.tip[f, 1] + 20) & (yc < R.tip[f, 1] + 40)
    mid = np.abs(xc - R.tip[f, 0]) < 10
    ratio = np.nanmean(R.cr_elastic[f][np.ix_(far, mid)]) / (exact[1, 1] - exact[0, 0])
    assert 1.0 < ratio < theory.youngs_modulus() / (2 * theory.shear_modulus()) + 0.1, ratio
    # the T-stress of the running crack is negative (a straight, stable crack)
    assert R.t_stress[f] < 0 and R.fits[f][0].n >= 10
    assert R.speed[f] / theory.wave_speed_R() > 0.3


def test_analyze_fields_writes_figures_and_groups(run_dir, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    res = analyze_fields(out)
    s = res["summary"]
    assert s["t_stress_at_tip"] < 0
    assert s["energy_balance_residual"] < 1e-3 and s["n_tips"] == 1
    assert s["heat_total"] == pytest.approx(s["heat_total_thermo"], rel=1e-5)
    assert "first intact bond" in s["t_stress_definition"]
    for name in ("stress_maps.png", "stress_maps_total.png", "cotterell_rice.png",
                 "energy_budget.png", "heat_map.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with h5py.File(tmp_path / "x.h5", "w") as h5:
        write_h5_groups(h5, {k: res[k] for k in ("stress", "heat")})
    with h5py.File(tmp_path / "x.h5") as h5:
        nf = h5["stress/time"].shape[0]
        assert h5["stress/sigma_elastic"].shape[:2] == (nf, 3)
        assert h5["stress/t_stress"].shape == (nf,)
        assert h5["heat/heat"][()].sum() == pytest.approx(s["heat_total"], rel=1e-12)
        assert "area_rule" in h5["stress"].attrs


def _sentinel(out):
    (out / "stress_maps.png").write_bytes(b"old figure")
    for name in ("cotterell_rice.png", "energy_budget.png", "heat_map.png"):
        (out / name).unlink(missing_ok=True)


def _untouched(out):
    assert (out / "stress_maps.png").read_bytes() == b"old figure"
    assert not any((out / n).exists() for n in ("cotterell_rice.png", "energy_budget.png",
                                                "heat_map.png"))
    assert not list(out.glob(".*.tmp"))


@pytest.mark.parametrize("name", ["dump.atoms.lammpstrj", "events.txt", "log.lammps",
                                  "strip.data"])
def test_missing_file_is_named_and_nothing_is_written(run_dir, tmp_path, name):
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    _sentinel(out)
    (out / name).unlink()
    with pytest.raises(FileNotFoundError, match=name):
        analyze_fields(out)
    _untouched(out)


def test_truncated_or_empty_dump(run_dir, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    _sentinel(out)
    dump = out / "dump.atoms.lammpstrj"
    full = dump.read_bytes()
    dump.write_bytes(full[: len(full) - 5000])           # the last frame cut off
    with pytest.raises(ValueError, match="truncated"):
        analyze_fields(out)
    _untouched(out)
    res = analyze_fields(out, allow_truncated=True, write_figures=False)
    assert len(res["stress"]["time"]) == full.count(b"ITEM: TIMESTEP") - 1
    _untouched(out)
    dump.write_bytes(b"")
    with pytest.raises(ValueError, match="empty"):
        analyze_fields(out)
    _untouched(out)


def test_truncated_events_and_log(run_dir, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    _sentinel(out)
    ev = out / "events.txt"
    ev.write_bytes(ev.read_bytes()[:-7])
    with pytest.raises(ValueError, match="truncated"):
        analyze_fields(out)
    _untouched(out)
    shutil.copy(run_dir / "events.txt", ev)
    log = out / "log.lammps"
    log.write_bytes(log.read_bytes()[:-3])
    with pytest.raises(ValueError, match="truncated"):
        analyze_fields(out)
    _untouched(out)


def test_dump_without_stress_columns(run_dir, tmp_path):
    u = universe(run_dir / "strip.data", run_dir / "dump.atoms.lammpstrj",
                 additional_columns=["c_s[1]"])
    with pytest.raises(ValueError, match=r"c_kba\[4\]"):
        StressField(u)
