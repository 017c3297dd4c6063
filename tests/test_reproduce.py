"""viscocrack reproduce: the fit on synthetic data, the sweep files, and the figure
pipeline on real sweeps of tiny strips (a few seconds of LAMMPS each), with and
without atom dumps (the Cotterell-Rice maps, noise_cr.png)."""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pytest

from viscocrack.workflows.fields import run_stress
from viscocrack.workflows import cli, reproduce as rp
from viscocrack.workflows.reproduce import data as rd
from viscocrack.analysis import theory
from viscocrack.workflows.sweep import load_sweep, read_table, run_sweep


def test_fit_line_is_exact_on_a_line():
    x = np.array([0.02, 0.03, 0.05, 0.08])
    fit = rd.fit_line(x, 7.5 * x - 0.12)
    assert fit["n"] == 4
    assert fit["slope"] == pytest.approx(7.5, rel=1e-12)
    assert fit["intercept"] == pytest.approx(-0.12, rel=1e-12)
    assert fit["x0"] == pytest.approx(0.016, rel=1e-12)
    assert fit["r2"] == pytest.approx(1.0, abs=1e-12)
    noisy = rd.fit_line(x, 7.5 * x - 0.12 + np.array([0.01, -0.01, 0.01, -0.01]))
    assert 0 < noisy["r2"] < 1
    assert math.isnan(rd.fit_line([0.1], [1.0])["slope"])


def test_griffith_intercept_is_the_physics_notes_number():
    # (eps^2 W)_0 = 2 K u_th^2 / (a (lambda + 2 mu)) = 0.0154 with W physical
    assert rd.griffith_intercept() == pytest.approx(0.0154, abs=5e-5)


def test_collapse_fit_uses_only_slow_straight_cracks():
    # synthetic table: eta0 v / c_R = 10 (eps^2 W_phys - 0.02), plus a fast and a branched row
    W = np.array([25, 25, 50, 50, 50, 50])
    wphys = (W - 1) * math.sqrt(3) / 2
    x = np.array([0.022, 0.024, 0.025, 0.026, 0.06, 0.07])
    strain = np.sqrt(x / wphys)
    eta0 = np.array([2.0, 2.0, 1.5, 2.0, 1.0, 1.0])
    v = 10 * (x - 0.02) / eta0
    t = {"status": np.array(["finished"] * 6, dtype=object), "W": W, "eta0": eta0,
         "strain": strain, "v_cR": v,
         "kind": np.array(["straight"] * 5 + ["branched"], dtype=object)}
    col = rd.collapse_data([t])
    assert col["used"].tolist() == [True, True, True, True, False, False]
    assert col["fit"]["slope"] == pytest.approx(10.0, rel=1e-9)
    assert col["fit"]["intercept"] == pytest.approx(-0.2, rel=1e-9)
    assert col["fit"]["x0"] == pytest.approx(0.02, rel=1e-9)
    assert col["fit"]["x0_over_griffith"] == pytest.approx(0.02 / rd.griffith_intercept())


def test_sweep_files_load_and_quick_is_smaller():
    for fig in rp.FIGURES:
        full, quick = load_sweep(rp.sweep_file(fig)), load_sweep(rp.sweep_file(fig, True))
        assert full.name == f"repro_{fig}" and quick.name == f"repro_{fig}_quick"
        assert not [m for m in quick.members if m.error], quick.name
        assert max(m.params.L for m in quick.members) < min(m.params.L for m in full.members)


def test_onset_sweep_file_loads_and_has_no_quick_variant():
    s = load_sweep(rp.sweep_file("onset", quick=True))
    assert s.name == "repro_onset" and not [m for m in s.members if m.error]
    assert {m.params.W for m in s.members} == {50, 100}
    assert all(m.params.held_columns == 3 for m in s.members)


def test_cli_wiring():
    args = cli.build_parser().parse_args(["reproduce", "--quick", "-o", "x", "--figures",
                                          "velos"])
    assert args.quick and args.output == "x" and args.figures == "velos"
    assert cli.main(["reproduce", "--figures", "nonsense"]) == 2


def test_classify_trapped_needs_the_seed_state():
    """A slow crack that outran the seed cut (eta0 >= 7) is not trapped; a front at the
    cut's speed that never led it is."""
    cR = theory.wave_speed_R(K=1.0)
    vseed = 0.05 / cR
    t = {"id": np.array(["a", "b", "c", "d"]), "status": np.array(["finished"] * 4),
         "seed_speed": np.full(4, 0.05), "c_R": np.full(4, cR),
         "terminal_velocity_cR": np.array([1.2 * vseed, 1.2 * vseed, 1.2 * vseed, 0.6]),
         "seed_state": np.array([1, 0, 2, 1]), "branched": np.array([0, 0, 0, 0]),
         "grip_breaks": np.array([0, 0, 0, 0])}
    assert rd.classify(t).tolist() == ["straight", "trapped", "straight", "straight"]
    # without the seed state (older tables) the velocity rule alone decides
    del t["seed_state"]
    assert rd.classify(t).tolist() == ["trapped", "trapped", "trapped", "straight"]


def test_pipeline_on_a_tiny_real_sweep(tmp_path):
    sweep = tmp_path / "repro_tiny.toml"
    sweep.write_text('[sweep]\nname = "repro_tiny"\n[base]\nL = 30\nW = 12\nseed_release = 2.0\n'
                     'tmax = 300.0\ndump_every = 0\n[grid]\neta0 = [1.0, 2.0]\n'
                     'strain = [0.07]\n[[member]]\neta0 = 1.0\nstrain = 0.03\n')
    folder = run_sweep(sweep, progress=False, output=tmp_path / "repro_tiny")
    t = read_table(folder)
    assert (t["status"] == "finished").all()
    kinds = rd.classify(t)
    # strain 0.03 is below the Griffith strain of W = 12 (0.040): the seed cut never
    # lets go, the front moves at the seed speed
    assert kinds[t["strain"] == 0.03].tolist() == ["trapped"]
    assert set(kinds[t["strain"] == 0.07]) <= {"straight", "branched", "grips", "arrested"}
    nums = rp.make_figures({"velos": folder, "inertial": folder, "noise": folder},
                           tmp_path / "figs", tag="test")
    for name in ("velos.png", "collapse.png", "inertial.png", "noise.png", "numbers.json"):
        assert (tmp_path / "figs" / name).stat().st_size > 1000, name
    saved = json.loads((tmp_path / "figs" / "numbers.json").read_text())
    assert {c["eta0"] for c in saved["velos"]} == {1.0, 2.0}
    assert len(nums["inertial"]) == 3 and all(r["n_tips"] >= 1 for r in nums["inertial"])
    assert saved["collapse"]["fit"]["griffith_x0"] == pytest.approx(rd.griffith_intercept())


def _tiny_noise_sweep(tmp_path, name, body, folder):
    """A noise sweep on a W = 25, L = 40 strip at Delta = 2 (eta0 = 1, T = 100), run for real."""
    sweep = tmp_path / f"{name}.toml"
    sweep.write_text(f'[sweep]\nname = "{name}"\n[base]\nW = 25\nL = 40\neta0 = 1.0\n'
                     'strain = 0.0544\nnoise_T = 100.0\nnoise_kind = "step"\ntmax = 300.0\n'
                     + body)
    return run_sweep(sweep, progress=False, output=folder)


def test_noise_cotterell_rice_maps_from_the_members_dumps(tmp_path):
    # --quick must dump atoms, or `viscocrack reproduce --quick` draws no maps
    assert all(m.params.dump_every > 0 for m in load_sweep(rp.sweep_file("noise", True)).members)
    folder = _tiny_noise_sweep(tmp_path, "repro_tiny_noise",
                               'dump_every = 200\n[grid]\nnoise_xi = [0.0, 2e-7]\n'
                               '[[member]]\nnoise_xi = 1e-9\ndump_every = 0\n',
                               tmp_path / "noise")
    t = read_table(folder)
    assert (t["status"] == "finished").all()
    nums = rp.make_figures({"noise": folder}, tmp_path / "figs", tag="test")
    for name in ("noise.png", "noise_cr.png"):
        assert (tmp_path / "figs" / name).stat().st_size > 1000, name
    cr = json.loads((tmp_path / "figs" / "numbers.json").read_text())["noise_cr"]
    assert cr["figure"] == "noise_cr.png"
    assert [m["noise_xi"] for m in cr["members"]] == [0.0, 2e-7]
    # the member without dumps is named, with the reason; the figure is still drawn
    assert [w["noise_xi"] for w in cr["without_fields"]] == [1e-9]
    assert "1 of 3" in cr["message"] and "no atom dump" in cr["message"]
    for m in cr["members"]:
        for k in ("t_stress", "cr_at_r_star", "k_fit", "tip_y", "tip_speed_cR", "time"):
            assert m[k] is not None and math.isfinite(m[k]), (m["noise_xi"], k)
        assert m["n_fit"] >= 4 and m["source"] == "results.h5"
        assert 0 <= m["positive_fraction_ahead"] <= 1
        # the numbers are the report's (read from results.h5, not a second analysis) ...
        summary = json.loads((pathlib.Path(m["dir"]) / "summary.json").read_text())
        assert m["t_stress"] == pytest.approx(summary["t_stress_at_tip"], rel=1e-12)
        assert m["cr_at_r_star"] == pytest.approx(summary["cotterell_rice_at_r_star"], rel=1e-12)
        assert m["time"] == summary["t_stress_frame_time"]
        # ... at a frame with the crack mid-strip: dumps every 10 time units, the tip
        # moves < 0.6 a per time unit, so the nearest frame is within 3 a of the middle
        _, _, (y0, y1) = rd._member_events(m["dir"])
        assert abs(m["tip_y"] - 0.5 * (y0 + y1)) < 3.0, (m["tip_y"], y0, y1)
    assert nums["noise_cr"]["members"][0]["t_stress"] == cr["members"][0]["t_stress"]
    # a member whose results.h5 lacks the fields: computed from its dump, the same numbers
    m0 = cr["members"][0]
    (pathlib.Path(m0["dir"]) / "results.h5").unlink()
    assert run_stress(m0["dir"], compute=False) is None
    R, f, source = run_stress(m0["dir"])
    assert source == "dump" and R.time[f] == m0["time"]
    assert R.t_stress[f] == pytest.approx(m0["t_stress"], rel=1e-9)


def test_noise_cotterell_rice_without_dumps_says_why(tmp_path, capsys):
    # named as the --quick noise sweep's folder, so --plot-only draws from it
    out = tmp_path / "rq"
    _tiny_noise_sweep(tmp_path, "repro_noise_quick", 'dump_every = 0\n[grid]\nnoise_xi = [2e-7]\n',
                      out / load_sweep(rp.sweep_file("noise", True)).name)
    (out / "noise_cr.png").write_bytes(b"stale")       # from an earlier drawing: removed
    assert cli.main(["reproduce", "--quick", "--plot-only", "--figures", "noise",
                     "-o", str(out), "-q"]) == 0
    said = capsys.readouterr().out
    assert "noise_cr.png not drawn" in said and "none of the 1 finished noise members has atom dumps" in said
    assert "dump_every > 0" in said
    assert (out / "noise.png").stat().st_size > 1000 and not (out / "noise_cr.png").exists()
    cr = json.loads((out / "numbers.json").read_text())["noise_cr"]
    assert cr["figure"] is None and cr["members"] == [] and cr["message"] in said


def test_onset_figure_splits_geometries_and_counts_noise(tmp_path):
    """The onset figure (``--figures onset``) on a tiny real sweep: the windowed, the
    full-strip and the noisy members are kept apart (a noisy run in the noise-free
    curve, or a full strip in the window's, would change the counts), the noise table
    counts every realisation, and the figure is drawn."""
    from viscocrack.workflows.reproduce import onset as ro

    sweep = tmp_path / "repro_onset_tiny.toml"
    sweep.write_text('[sweep]\nname = "repro_onset_tiny"\n[base]\nW = 12\neta0 = 1.0\n'
                     'held_columns = 1\ndump_every = 0\nseed_release = 2.0\n'
                     '[[grid]]\nwindow = [40.0]\nadvance = [40.0]\ntmax = [400.0]\n'
                     'strain = [0.07, 0.08]\n'
                     '[[grid]]\nL = [30]\ntmax = [300.0]\nstrain = [0.07]\n'
                     '[[grid]]\nwindow = [40.0]\nadvance = [40.0]\ntmax = [400.0]\n'
                     'strain = [0.07]\nnoise_xi = [1e-6]\nnoise_seed = [20001, 20002]\n')
    folder = run_sweep(sweep, progress=False, output=tmp_path / "repro_onset_tiny")
    t = rd._read(folder)
    assert (t["status"] == "finished").all()
    res = ro.onset_data(t, with_theory=False)
    geo = res["geometries"]
    assert sorted(geo) == ["W12 L30", "W12 window"]
    assert [len(r["runs"]) for r in geo["W12 window"]] == [2]
    assert [len(r["runs"]) for r in geo["W12 L30"]] == [1]
    assert [(n["runs"], n["noise_xi"], sorted(n["seeds"])) for n in res["noise"]] == \
        [(2, 1e-6, [20001, 20002])]
    noisy = t["noise_xi"] > 0
    assert res["noise"][0]["branched"] == int(t["branched"][noisy].astype(bool).sum())
    nums = rp.make_figures({"onset": folder}, tmp_path / "figs", tag="test")
    assert (tmp_path / "figs" / "onset.png").stat().st_size > 1000
    assert set(nums["onset"]["geometries"]) == {"W12 L30", "W12 window"}
