"""kelvin/break under MPI: plain `lmp` (plugin by entry point), 1 and 2 ranks,
newton_bond on and off: same broken bonds, same energies."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import NPROC, read_events, run_lmp
from viscocrack.workflows.periodic import build_periodic, write_periodic_data

DECK = """
units lj
dimension 2
atom_style bond
boundary p p p
special_bonds lj/coul 1 1 1
comm_modify vel yes
newton off {newton}
read_data lat.data
bond_style kelvin/break
bond_coeff 1 1.0 1.0 0.3 0.1
velocity all create 0.03 4928 dist gaussian mom yes rot no loop geom
fix nve all nve
fix 2d all enforce2d
fix ev all kelvin/break/events 50 events.txt
compute kb all kelvin/break
thermo_style custom step ke ebond c_kb[1] c_kb[2] c_kb[3]
thermo_modify norm no
timestep 0.002
run 1500
print "RESULT $(ke:%.17g) $(ebond:%.17g) $(c_kb[1]:%.17g) $(c_kb[2]:%.17g) $(c_kb[3]:%.17g)"
"""


def run_scene(tmp_path, np_, newton):
    d = tmp_path / f"np{np_}_{newton}"
    d.mkdir()
    write_periodic_data(build_periodic(24, 24), d / "lat.data")
    proc = run_lmp(DECK.format(newton=newton), d, np_=np_)
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")][-1]
    return np.array(line.split()[1:], dtype=float), read_events(d / "events.txt")


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
def test_same_breaks_and_energies_on_1_and_2_ranks(tmp_path):
    ref, ev_ref = run_scene(tmp_path, 1, "off")
    assert ref[4] > 50  # plenty of bonds broke
    # one row per broken bond, no duplicates
    keys_ref = {(int(s), int(a), int(b)) for s, a, b in ev_ref[:, [0, 2, 3]]}
    assert len(keys_ref) == len(ev_ref) == int(ref[4])
    for np_, newton in [(2, "off"), (1, "on"), (2, "on")]:
        res, ev = run_scene(tmp_path, np_, newton)
        keys = {(int(s), int(a), int(b)) for s, a, b in ev[:, [0, 2, 3]]}
        assert keys == keys_ref, (np_, newton)
        assert len(ev) == len(ev_ref)
        assert res == pytest.approx(ref, rel=1e-9), (np_, newton)
