"""kelvin/break under MPI: plain `lmp` (plugin by entry point), 1 and 2 ranks,
newton_bond on and off: same broken bonds, same energies, with velocity Verlet (fix nve)
and with predicted dashpot velocities (fix nve/2d predict yes, whose predictions of the
ghost atoms travel by its own forward communication)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import NPROC, preamble, read_events, run_lmp
from viscocrack.workflows.periodic import build_periodic
from viscocrack.workflows.datafile import write_periodic_data

# a hot periodic lattice in which some bonds break
SCENE = "\n".join(preamble("p p p", newton="off {newton}")) + """
read_data lat.data
bond_style kelvin/break
bond_coeff 1 1.0 1.0 0.3 0.1
velocity all create 0.03 4928 dist gaussian mom yes rot no loop geom
{integrate}
compute kb all kelvin/break
timestep 0.002
"""
#: the integrating fixes of the scenes, by integrator
INTEGRATE = {"verlet": "fix nve all nve\nfix 2d all enforce2d",
             "verlet_predict": "fix nve all nve/2d predict yes"}
RESULT = 'print "RESULT $(ke:%.17g) $(ebond:%.17g) $(c_kb[1]:%.17g) $(c_kb[2]:%.17g) $(c_kb[3]:%.17g)"\n'

DECK = SCENE + """
fix ev all kelvin/break/events 50 events.txt
thermo_style custom step ke ebond c_kb[1] c_kb[2] c_kb[3]
thermo_modify norm no
run 1500
""" + RESULT


def run_scene(tmp_path, np_, newton, integrator="verlet"):
    d = tmp_path / f"np{np_}_{newton}"
    d.mkdir()
    write_periodic_data(build_periodic(24, 24), d / "lat.data")
    proc = run_lmp(DECK.format(newton=newton, integrate=INTEGRATE[integrator]), d, np_=np_)
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")][-1]
    return np.array(line.split()[1:], dtype=float), read_events(d / "events.txt")


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
@pytest.mark.parametrize("integrator", ["verlet", "verlet_predict"])
def test_same_breaks_and_energies_on_1_and_2_ranks(tmp_path, integrator):
    ref, ev_ref = run_scene(tmp_path, 1, "off", integrator)
    assert ref[4] > 50  # plenty of bonds broke
    # one row per broken bond, no duplicates
    keys_ref = {(int(s), int(a), int(b)) for s, a, b in ev_ref[:, [0, 2, 3]]}
    assert len(keys_ref) == len(ev_ref) == int(ref[4])
    for np_, newton in [(2, "off"), (1, "on"), (2, "on")]:
        res, ev = run_scene(tmp_path, np_, newton, integrator)
        keys = {(int(s), int(a), int(b)) for s, a, b in ev[:, [0, 2, 3]]}
        assert keys == keys_ref, (np_, newton)
        assert len(ev) == len(ev_ref)
        assert res == pytest.approx(ref, rel=1e-9), (np_, newton)


# Ghost rows of the books are summed into their owners only when the books are read,
# before atoms migrate and at the end of a run.  A run cut short by fix halt (at step
# 650, between two outputs, so no compute has read the books) skips the end-of-run
# collection: the next run must pick the rows up, and the per-atom heat (dump) must add
# up to the global books at every output.
DECK_HALT = SCENE + """
compute kba all kelvin/break/atom
thermo_style custom step ke ebond c_kb[1] c_kb[2] c_kb[3]
thermo_modify norm no format float %.17g
thermo 125
dump d all custom 125 heat.dump id c_kba[1] c_kba[2]
dump_modify d format float %.17g
variable stop equal step>=650
fix halt all halt 25 v_stop > 0.5 error continue
run 1500
unfix halt
run 500
""" + RESULT


def _dump_sums(path):
    sums, step, rows = {}, None, []
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1]); i += 2
        elif lines[i].startswith("ITEM: NUMBER OF ATOMS"):
            n = int(lines[i + 1]); i += 2
        elif lines[i].startswith("ITEM: ATOMS"):
            rows = np.array([ln.split() for ln in lines[i + 1:i + 1 + n]], dtype=float)
            sums[step] = rows[:, 1:].sum(axis=0)
            i += 1 + n
        else:
            i += 1
    return sums


def _thermo_books(text):
    out = {}
    for ln in text.splitlines():
        parts = ln.split()
        if len(parts) == 6 and parts[0].isdigit():
            out[int(parts[0])] = np.array(parts[3:5], dtype=float)
    return out


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
def test_books_per_atom_add_up_through_a_halted_run(tmp_path):
    results = {}
    for np_, newton in [(1, "off"), (2, "on")]:
        d = tmp_path / f"halt_np{np_}_{newton}"
        d.mkdir()
        write_periodic_data(build_periodic(24, 24), d / "lat.data")
        proc = run_lmp(DECK_HALT.format(newton=newton, integrate=INTEGRATE["verlet"]), d, np_=np_)
        line = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")][-1]
        results[(np_, newton)] = np.array(line.split()[1:], dtype=float)
        sums = _dump_sums(d / "heat.dump")
        thermo = _thermo_books(proc.stdout)
        common = sorted(set(sums) & set(thermo))
        assert 625 in common and 1125 in common
        for s in common:
            assert sums[s] == pytest.approx(thermo[s], rel=1e-12, abs=1e-15), (np_, newton, s)
    ref = results[(1, "off")]
    assert ref[4] > 50
    assert results[(2, "on")] == pytest.approx(ref, rel=1e-9)


# Breaking at the crossing (substep yes): a restart written at a step in which bonds broke
# keeps their weighted last force (gathered from every rank), which the resumed run
# (another rank count, either newton) adds to its setup forces; the books and the breaks
# are those of the uninterrupted run.
SUB = SCENE.replace("bond_style kelvin/break", "bond_style kelvin/break substep yes")
RESUMED = "\n".join(preamble("p p p", newton="off {newton}")[:-1]) + """
read_restart at_break.restart
{integrate}
compute kb all kelvin/break
fix ev all kelvin/break/events 50 events.txt append yes
run {left}
""" + RESULT


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
@pytest.mark.parametrize("integrator", ["verlet", "verlet_predict"])
def test_a_restart_at_a_crossing_break_step_resumes_exactly_on_other_ranks(tmp_path, integrator):
    total = 1000
    integrate = INTEGRATE[integrator]
    ref_dir = tmp_path / "ref"
    ref_dir.mkdir()
    write_periodic_data(build_periodic(24, 24), ref_dir / "lat.data")
    events = "fix ev all kelvin/break/events 50 events.txt\n"
    proc = run_lmp(SUB.format(newton="on", integrate=integrate) + events + f"run {total}\n"
                   + RESULT, ref_dir)
    ref = np.array([ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")][-1]
                   .split()[1:], dtype=float)
    ev_ref = read_events(ref_dir / "events.txt")
    n = int(ev_ref[ev_ref[:, 0] >= 300, 0][0])      # a step at which bonds broke
    keys_ref = {(int(s), int(a), int(b)) for s, a, b in ev_ref[:, [0, 2, 3]]}
    # (ranks writing the restart, ranks resuming, newton_bond)
    for np_w, np_, newton in [(1, 2, "off"), (1, 2, "on"), (2, 1, "on")]:
        d = tmp_path / f"np{np_w}to{np_}_{newton}"
        d.mkdir()
        write_periodic_data(build_periodic(24, 24), d / "lat.data")
        run_lmp(SUB.format(newton=newton, integrate=integrate) + events
                + f"run {n}\nwrite_restart at_break.restart\n", d, np_=np_w)
        proc = run_lmp(RESUMED.format(newton=newton, left=total - n, integrate=integrate), d,
                       np_=np_)
        res = np.array([ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")][-1]
                       .split()[1:], dtype=float)
        ev = read_events(d / "events.txt")
        keys = {(int(s), int(a), int(b)) for s, a, b in ev[:, [0, 2, 3]]}
        assert len(ev) == len(ev_ref) and keys == keys_ref, (np_w, np_, newton)
        assert res == pytest.approx(ref, rel=1e-9), (np_w, np_, newton)
