"""viscocrack reproduce: the fit on synthetic data, the sweep files, and the figure
pipeline on a real sweep of three tiny strips (a few seconds of LAMMPS)."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest

from viscocrack.workflows import reproduce as rp
from viscocrack.workflows.sweep import load_sweep, read_table, run_sweep


def test_fit_line_is_exact_on_a_line():
    x = np.array([0.02, 0.03, 0.05, 0.08])
    fit = rp.fit_line(x, 7.5 * x - 0.12)
    assert fit["n"] == 4
    assert fit["slope"] == pytest.approx(7.5, rel=1e-12)
    assert fit["intercept"] == pytest.approx(-0.12, rel=1e-12)
    assert fit["x0"] == pytest.approx(0.016, rel=1e-12)
    assert fit["r2"] == pytest.approx(1.0, abs=1e-12)
    noisy = rp.fit_line(x, 7.5 * x - 0.12 + np.array([0.01, -0.01, 0.01, -0.01]))
    assert 0 < noisy["r2"] < 1
    assert math.isnan(rp.fit_line([0.1], [1.0])["slope"])


def test_griffith_intercept_is_the_physics_notes_number():
    # (eps^2 W)_0 = 2 K u_th^2 / (a (lambda + 2 mu)) = 0.0154 with W physical
    assert rp.griffith_intercept() == pytest.approx(0.0154, abs=5e-5)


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
    col = rp.collapse_data([t])
    assert col["used"].tolist() == [True, True, True, True, False, False]
    assert col["fit"]["slope"] == pytest.approx(10.0, rel=1e-9)
    assert col["fit"]["intercept"] == pytest.approx(-0.2, rel=1e-9)
    assert col["fit"]["x0"] == pytest.approx(0.02, rel=1e-9)
    assert col["fit"]["x0_over_griffith"] == pytest.approx(0.02 / rp.griffith_intercept())


def test_sweep_files_load_and_quick_is_smaller():
    for fig in rp.FIGURES:
        full, quick = load_sweep(rp.sweep_file(fig)), load_sweep(rp.sweep_file(fig, True))
        assert full.name == f"repro_{fig}" and quick.name == f"repro_{fig}_quick"
        assert not [m for m in quick.members if m.error], quick.name
        assert max(m.params.L for m in quick.members) < min(m.params.L for m in full.members)


def test_cli_wiring():
    parser = argparse.ArgumentParser()
    rp.add_reproduce_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["reproduce", "--quick", "-o", "x", "--figures", "velos"])
    assert args.quick and args.output == "x" and args.figures == "velos"
    args.figures = "nonsense"
    assert rp.reproduce_main(args) == 2


def test_pipeline_on_a_tiny_real_sweep(tmp_path):
    sweep = tmp_path / "repro_tiny.toml"
    sweep.write_text('[sweep]\nname = "repro_tiny"\n[base]\nL = 30\nW = 12\nseed_release = 2.0\n'
                     'tmax = 300.0\ndump_every = 0\n[grid]\neta0 = [1.0, 2.0]\n'
                     'strain = [0.07]\n[[member]]\neta0 = 1.0\nstrain = 0.03\n')
    folder = run_sweep(sweep, progress=False, output=tmp_path / "repro_tiny")
    t = read_table(folder)
    assert (t["status"] == "finished").all()
    kinds = rp.classify(t)
    # strain 0.03 is below the Griffith strain of W = 12 (0.040): the seed cut never
    # lets go, the front moves at the seed speed
    assert kinds[t["strain"] == 0.03].tolist() == ["trapped"]
    assert set(kinds[t["strain"] == 0.07]) <= {"straight", "branched", "grips", "arrested"}
    nums = rp.make_figures({"velos": folder, "inertial": folder, "noise": folder},
                           tmp_path / "figs", tag="test")
    for name in ("velos.png", "escalado.png", "inertial.png", "noise.png", "numbers.json"):
        assert (tmp_path / "figs" / name).stat().st_size > 1000, name
    saved = json.loads((tmp_path / "figs" / "numbers.json").read_text())
    assert {c["eta0"] for c in saved["velos"]} == {1.0, 2.0}
    assert len(nums["inertial"]) == 3 and all(r["n_tips"] >= 1 for r in nums["inertial"])
    assert saved["escalado"]["fit"]["griffith_x0"] == pytest.approx(rp.griffith_intercept())
