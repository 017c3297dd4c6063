"""Bad input, misuse and faults, as a user meets them (docs/reliability.md lists them):
each gets one line that names the problem, exit 2 before anything runs, and nothing
already written is lost or mixed."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys

import pytest

from viscocrack.workflows import launch

TINY = ["--W", "12", "--L", "30", "--strain", "0.07", "--tmax", "300", "--dump-every", "0", "-q"]


def vc(*args, cwd=None, timeout=300):
    """``viscocrack ARGS`` as a user runs it: exit code, stdout, stderr."""
    proc = subprocess.run([str(launch._bin_dir() / "viscocrack"), *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)
    return proc.returncode, proc.stdout, proc.stderr


def one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rel") / "run"
    rc, _, err = vc("run", *TINY, "--dump-every", "100", "-o", out)
    assert rc == 0, err
    return out


# ---- run folders --------------------------------------------------------------------------
def test_a_folder_that_holds_a_run_is_not_overwritten(tiny_run, tmp_path):
    before = (tiny_run / "summary.json").read_text()
    rc, _, err = vc("run", *TINY, "--strain", "0.08", "-o", tiny_run)
    line = one_line(err)
    assert rc == 2 and str(tiny_run) in line
    assert "--resume" in line and "--overwrite" in line and "new folder" in line
    assert (tiny_run / "summary.json").read_text() == before      # nothing touched


def test_overwrite_replaces_the_run_and_mixes_nothing(tiny_run, tmp_path):
    out = tmp_path / "again"
    shutil.copytree(tiny_run, out)
    (out / "notes.txt").write_text("mine")
    rc, _, err = vc("run", *TINY, "--strain", "0.08", "--dump-every", "0", "-o", out,
                    "--overwrite")
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["strain"] == 0.08
    assert not (out / "dump.atoms.lammpstrj").exists()     # the old run's dump is gone
    assert s["fields_error"].startswith("no atom dumps")    # ... so nothing was read from it
    assert (out / "notes.txt").read_text() == "mine"        # what is not the run's stays


@pytest.mark.parametrize("cmd", ["run", "sweep", "reproduce", "analyze"])
@pytest.mark.parametrize("where", ["file", "under_file", "unwritable"])
def test_unusable_output_folders_get_one_line(tmp_path, cmd, where):
    f = tmp_path / "a_file"
    f.write_text("x")
    path = {"file": f, "under_file": f / "sub", "unwritable": "/proc/viscocrack/x"}[where]
    sweep = tmp_path / "s.toml"
    sweep.write_text('[sweep]\nname = "s"\n[base]\nW = 12\nL = 30\ntmax = 100.0\n')
    argv = {"run": ["run", *TINY, "-o", path], "sweep": ["sweep", sweep, "-o", path, "-q"],
            "reproduce": ["reproduce", "--quick", "--figures", "velos", "-o", path, "-q"],
            "analyze": ["analyze", path]}[cmd]
    rc, _, err = vc(*argv)
    line = one_line(err)
    assert rc == 2 and str(path) in line


# ---- values -------------------------------------------------------------------------------
@pytest.mark.parametrize("flag,value,name", [
    ("--strain", "inf", "strain"), ("--strain", "nan", "strain"), ("--eta0", "1e300", "eta0"),
    ("--W", "10000000", "W"), ("--L", "0", "L"), ("--tmax", "1e300", "tmax"),
    ("--dt", "-0.01", "dt"), ("--u-th", "inf", "u_th"), ("--seed-speed", "1e30", "seed_speed"),
    ("--seed-length", "-3", "seed_length"), ("--noise-xi", "1e300", "noise_xi"),
    ("--noise-T", "nan", "noise_T"), ("--noise-seed", "0", "noise_seed"), ("--np", "0", "np"),
    ("--np", "99", "np"), ("--K", "inf", "K"), ("--tip-margin", "1e9", "tip_margin"),
    ("--thermo-every", "0", "thermo_every"), ("--window", "inf", "window"),
    ("--advance", "-5", "advance"),
])
def test_every_numeric_parameter_is_checked_before_lammps(tmp_path, flag, value, name):
    out = tmp_path / "o"
    rc, _, err = vc("run", *TINY, flag, value, "-o", out)
    line = one_line(err)
    assert rc == 2 and re.search(rf"\b{name}\b", line), line
    assert "need" in line or "range" in line
    assert not (out / "log.lammps").exists()


def test_an_impossible_velocity_is_withheld_not_reported(tmp_path):
    """Strain 0.13 on a 30-node strip: the grips fail in fragments; a fit of their
    breaks runs faster than c_R and is not a crack's velocity."""
    out = tmp_path / "frag"
    rc, so, err = vc("run", "--W", "30", "--L", "120", "--strain", "0.13", "--dump-every", "0",
                     "-q", "-o", out)
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    if s["terminal_velocity_withheld"] is None:          # the fit stayed below c_R
        assert s["terminal_velocity_cR"] <= 1.0
    else:
        assert s["terminal_velocity_cR"] is None and "faster than c_R" in s["terminal_velocity_withheld"]
        assert "withheld" in err and "terminal_velocity_cR" not in so


def test_analyze_shows_its_progress_over_the_frames_unless_quiet(tiny_run, tmp_path):
    out = tmp_path / "again"
    shutil.copytree(tiny_run, out)
    n = (out / "dump.atoms.lammpstrj").read_text().count("ITEM: TIMESTEP")
    rc, _, err = vc("analyze", out)
    assert rc == 0, err
    assert re.search(rf"\b{n}/{n}\b", err), err       # the bar reached every frame
    rc, _, err = vc("analyze", out, "-q")
    assert rc == 0 and not re.search(rf"\b{n}/{n}\b", err), err


# ---- damaged files ----------------------------------------------------------------------------
def test_truncated_files_are_named_in_the_summary_and_on_screen(tiny_run, tmp_path):
    out = tmp_path / "cut"
    shutil.copytree(tiny_run, out)
    log = (out / "log.lammps").read_bytes()
    # cut the last thermo block in the middle of a row, as a killed write leaves it
    (out / "log.lammps").write_bytes(log[: log.rindex(b"Loop time of") - 25])
    dump = (out / "dump.atoms.lammpstrj").read_bytes()
    (out / "dump.atoms.lammpstrj").write_bytes(dump[: len(dump) - 100])
    ev = (out / "events.txt").read_bytes()
    (out / "events.txt").write_bytes(ev[:-5])
    rc, _, err = vc("analyze", out)
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    text = " ".join(s["warnings"])
    for name in ("log.lammps", "dump.atoms.lammpstrj", "events.txt"):
        assert name in text and name in err
    assert "did not finish" in text


@pytest.mark.parametrize("name,content", [
    ("params.json", ""), ("params.json", "[1, 2]"), ("params.json", '{"W": "wide"}'),
    ("run.json", "{not json"),
])
def test_analyze_and_resume_name_a_corrupt_file(tiny_run, tmp_path, name, content):
    out = tmp_path / "bad"
    shutil.copytree(tiny_run, out)
    (out / name).write_text(content)
    # resume reads params.json first; run.json only matters to analyze (the run finished)
    for argv in (["analyze", out], ["run", "--resume", out])[: 2 if name == "params.json" else 1]:
        rc, _, err = vc(*argv)
        line = one_line(err)
        assert rc == 2 and name in line, line


def test_analyze_and_resume_name_a_missing_folder(tmp_path):
    for argv in (["analyze", tmp_path / "nope"], ["run", "--resume", tmp_path / "nope"]):
        rc, _, err = vc(*argv)
        assert rc == 2 and "does not exist" in one_line(err)


def test_a_corrupt_results_file_is_named(tiny_run, tmp_path):
    from viscocrack.workflows.fields import run_stress

    out = tmp_path / "h5"
    shutil.copytree(tiny_run, out)
    (out / "results.h5").write_bytes(b"not hdf5")
    with pytest.raises(ValueError, match=r"results.h5 is not a readable results file"):
        run_stress(out)


def test_a_sweep_member_with_a_broken_summary_runs_again(tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text('[sweep]\nname = "s"\n[base]\nL = 30\nstrain = 0.07\ntmax = 300.0\n'
                     'dump_every = 0\n[grid]\nW = [12, 14]\n')
    out = tmp_path / "out"
    assert vc("sweep", sweep, "-o", out, "-q")[0] == 0
    members = sorted((out / "members").iterdir())
    for content in ("", '{"terminal_velocity": 0.3', "[]"):
        (members[0] / "summary.json").write_text(content)
        rc, so, err = vc("sweep", sweep, "-o", out, "-q")
        assert rc == 0, err
        assert str(members[0] / "summary.json") in err and "runs again" in err
        assert "Traceback" not in err
        s = json.loads((members[0] / "summary.json").read_text())
        assert isinstance(s, dict) and math.isfinite(s["terminal_velocity"])


# ---- decks and pages ------------------------------------------------------------------------------
def test_a_seed_line_outside_the_strip_says_so(tiny_run, tmp_path):
    from viscocrack.workflows.deck import deck_path

    proc = subprocess.run([launch.lmp_executable(), "-in", str(deck_path()), "-var", "data",
                           str(tiny_run / "strip.data"), "-var", "xcut", "500", "-var", "tmax",
                           "5", "-var", "dump_every", "0", "-log", "none", "-nocite"],
                          cwd=tmp_path, capture_output=True, text=True, env=launch.lammps_environment())
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert "the cut line x = 500 lies outside the atoms" in proc.stdout


def _cpp_messages(code: str) -> list[str]:
    """The string literals of C++ source, adjacent literals joined as the compiler does."""
    joined = re.sub(r'"\s*\n\s*"', "", code)
    return re.findall(r'"((?:[^"\\]|\\.)*)"', joined)


def test_the_heun_page_quotes_the_errors_the_code_prints():
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "lammps_plugin"
    page = " ".join((src / "fix_heun.rst").read_text().split())
    messages = _cpp_messages((src / "fix_heun.cpp").read_text())
    quoted = re.findall(r'"(Fix heun[^"]*)"', page)
    assert len(quoted) >= 3, quoted
    for q in quoted:
        # the page writes the fix's ID and style where the code formats them
        want = q.replace("ID (style)", "{} ({})")
        assert any(want in m for m in messages), q
