"""The installed package: plugin found, version guard, the demonstration crack end to end."""

from __future__ import annotations

import json

import pytest

import viscocrack
from viscocrack.workflows import launch
from viscocrack.workflows.demo import DemoParams, run_demo


def test_plugin_installed_and_named_for_autoload():
    path = launch.plugin_path()
    assert path.name.endswith("plugin.so")  # LAMMPS's autoloader only loads such names
    assert str(path.parent) == launch.plugin_dir()


def test_version_guard(monkeypatch):
    assert launch.check_lammps_version() == viscocrack.LAMMPS_BUILD_VERSION
    monkeypatch.setattr(viscocrack, "LAMMPS_BUILD_VERSION", "2024.8.29.1.0")
    with pytest.raises(launch.LammpsVersionError, match="compiled against lammps 2024.8.29.1.0"):
        launch.open_lammps()


def test_demo_crack_runs_through_the_strip(tmp_path):
    summary = run_demo(DemoParams(), tmp_path)
    assert (tmp_path / "crack.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "summary.json").read_text())["broken_bonds"] == summary["broken_bonds"]
    assert summary["delta"] > 1
    # the seed (2*20 - 1 bonds) and then a crack that runs by itself to the far edge
    assert summary["broken_bonds"] > 200
    assert summary["crack_top_y"] > 0.95 * summary["strip_top_y"]


def test_demo_rejects_bad_parameters():
    with pytest.raises(ValueError, match=r"DemoParams.seed = 500 is out of range"):
        DemoParams(seed=500)
