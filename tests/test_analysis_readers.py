"""Readers: event files, LAMMPS logs (from real runs) and MDAnalysis universes of a
lattice data file plus a real dump. Missing or truncated files give clear errors
and are never modified."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import preamble, run_lmp, two_atoms_data
from test_analysis_synthetic import HEADER, row, straight, write_events
from viscocrack.analysis.readers import read_events, read_thermo, read_thermo_runs, universe
from viscocrack.workflows.lattice import StripParams, build_strip
from viscocrack.workflows.datafile import write_data


def unchanged(path, before):
    assert path.read_bytes() == before, f"{path} was modified"


# --- events --------------------------------------------------------------------

def test_events_columns(tmp_path):
    path = write_events(tmp_path / "e.txt", straight(n=20))
    ev = read_events(path)
    assert len(ev) == 20 and ev.source == str(path)
    assert ev.step.dtype == np.int64 and ev.id1.dtype == np.int64 and ev.x.dtype == np.float64
    assert ev.xy.shape == (20, 2)
    with pytest.raises(ValueError):
        ev.x[0] = 1.0                                     # read-only
    sub = ev.subset(ev.y > 5.0)
    assert len(sub) == 10 and sub.y.min() == 5.5


def test_header_only_is_empty(tmp_path):
    path = tmp_path / "e.txt"
    path.write_text(HEADER)
    ev = read_events(path)
    assert len(ev) == 0 and ev.time.shape == (0,)


def test_missing_event_file(tmp_path):
    path = tmp_path / "run" / "events.txt"
    with pytest.raises(FileNotFoundError, match=r"broken-bond event file .*run/events\.txt.* does not exist"):
        read_events(path)
    assert not path.exists()


def test_truncated_event_file(tmp_path):
    """A row cut off mid-line (an interrupted write): error with file and line,
    and the file is not modified."""
    path = write_events(tmp_path / "events.txt", straight(n=10))
    text = path.read_text()
    path.write_text(text[: text.rindex("\n", 0, -1) + 25])      # last row cut short
    before = path.read_bytes()
    with pytest.raises(ValueError) as exc:
        read_events(path)
    msg = str(exc.value)
    assert str(path) in msg and "line 12" in msg and "truncated" in msg
    unchanged(path, before)
    # the complete rows of a run that died
    assert len(read_events(path, drop_truncated=True)) == 9
    unchanged(path, before)
    # a last row cut inside its last number still has 8 fields: still truncated
    path.write_text(text[:-3])
    with pytest.raises(ValueError, match="line 12: the last row has no newline"):
        read_events(path)


@pytest.mark.parametrize("bad, why", [
    (row(5, 1.0, 3, 4, 0.0, 1.0).replace(" 0.10000000000000001", ""), "7 fields"),
    (row(5, 1.0, 3, 4, 0.0, 1.0).replace("5 1 3", "5.5 1 3"), "step = '5.5' is not an integer"),
    (row(5, 1.0, 4, 3, 0.0, 1.0), "id1 = 4 is not smaller than id2 = 3"),
    (row(5, 1.0, 3, 4, 0.0, 1.0).replace(" 0 0.1", " zero 0.1"), "not a number"),
    (row(0, 0.0, 3, 4, 0.0, 1.0), "not sorted by step"),
])
def test_malformed_rows(tmp_path, bad, why):
    path = tmp_path / "events.txt"
    path.write_text(HEADER + row(2, 0.5, 1, 2, 0.0, 0.5) + bad + row(9, 2.0, 5, 6, 0.0, 1.5))
    before = path.read_bytes()
    with pytest.raises(ValueError, match="line 4") as exc:
        read_events(path)
    assert why in str(exc.value) and str(path) in str(exc.value)
    unchanged(path, before)


def test_not_an_event_file(tmp_path):
    empty = tmp_path / "empty.txt"
    empty.write_text("")
    with pytest.raises(ValueError, match="empty.*no '#' header"):
        read_events(empty)
    other = tmp_path / "demo.data"
    other.write_text("LAMMPS data\n\n2 atoms\n")
    with pytest.raises(ValueError, match="line 1: expected the '#' header"):
        read_events(other)


def test_real_event_file(tmp_path):
    """An event file written by the plugin (two atoms pulled apart)."""
    (tmp_path / "two.data").write_text(two_atoms_data(1.02))
    run_lmp(TWO_ATOM_DECK.format(v2=8.0), tmp_path)
    ev = read_events(tmp_path / "events.txt")
    assert len(ev) == 1 and (ev.id1[0], ev.id2[0]) == (1, 2)
    assert ev.stretch[0] > 0.1 and ev.time[0] == pytest.approx(ev.step[0] * 0.01)


# --- thermo ----------------------------------------------------------------------

# two runs; in the second, atom 2 is shot out: its bond breaks (an event), it leaves
# the fixed box (a WARNING inside the thermo block) and fix print writes into the block
TWO_ATOM_DECK = "\n".join(preamble("f f p")) + """
read_data two.data
bond_style kelvin/break
bond_coeff 1 1.0 1.0 0.1 0.1
fix nve all nve
fix ev all kelvin/break/events 1 events.txt
compute kb all kelvin/break
thermo_style custom step time ke ebond c_kb[1] c_kb[2] c_kb[3]
thermo_modify norm no lost warn lost/bond ignore
thermo 10
timestep 0.01
run 100
velocity all set 0 0 0
group a2 id 2
velocity a2 set {v2} 0 0
fix p all print 50 "hello from fix print at step $(step)"
run 300
"""


@pytest.fixture
def two_atom_log(tmp_path):
    (tmp_path / "two.data").write_text(two_atoms_data(1.02))
    run_lmp(TWO_ATOM_DECK.format(v2=8.0), tmp_path)
    return tmp_path / "log.lammps"


def test_read_thermo_real_log(two_atom_log):
    text = two_atom_log.read_text()
    assert "WARNING: Lost atoms" in text and "hello from fix print" in text
    before = two_atom_log.read_bytes()
    runs = read_thermo_runs(two_atom_log)
    assert len(runs) == 2
    assert list(runs[0]) == ["Step", "Time", "KinEng", "E_bond", "c_kb[1]", "c_kb[2]", "c_kb[3]"]
    assert np.array_equal(runs[0]["Step"], np.arange(0, 101, 10))
    assert np.array_equal(runs[1]["Step"], np.arange(100, 401, 10))
    th = read_thermo(two_atom_log)
    assert th["Step"].dtype == np.int64 and th["KinEng"].dtype == np.float64
    assert np.array_equal(th["Step"], np.r_[runs[0]["Step"], runs[1]["Step"]])
    assert np.allclose(th["Time"], th["Step"] * 0.01)
    assert th["E_bond"][0] == pytest.approx(0.5 * 0.02**2)
    assert th["c_kb[3]"][12] == 1.0                     # the bond broke at step 102
    unchanged(two_atom_log, before)


def test_read_thermo_interrupted_mid_block(two_atom_log, tmp_path):
    """A log cut in the middle of a thermo row of the second run (no Loop time):
    the complete rows are kept, the cut one is dropped."""
    text = two_atom_log.read_text()
    cut = text.index("\n       250 ") + 20                  # inside the row of step 250
    trunc = tmp_path / "cut.lammps"
    trunc.write_text(text[:cut])
    before = trunc.read_bytes()
    runs = read_thermo_runs(trunc)
    assert np.array_equal(runs[1]["Step"], np.arange(100, 241, 10))
    th = read_thermo(trunc)
    assert th["Step"][-1] == 240 and len(th["Step"]) == 11 + 15
    assert all(len(v) == 26 for v in th.values())
    unchanged(trunc, before)
    # cut right after a complete row: that row is kept
    cut2 = text.index("\n       250 ") + 1
    trunc.write_text(text[:cut2])
    assert read_thermo(trunc)["Step"][-1] == 240
    trunc.write_text(text[: text.index("\n", cut2) + 1])
    assert read_thermo(trunc)["Step"][-1] == 250


def test_read_thermo_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"LAMMPS log file .*nolog\.lammps"):
        read_thermo(tmp_path / "nolog.lammps")
    log = tmp_path / "log.lammps"
    log.write_text("LAMMPS (22 Jul 2025 - Update 4)\nread_data x.data\nERROR: no file\n")
    with pytest.raises(ValueError, match="no thermo block"):
        read_thermo(log)


# --- MDAnalysis universe -----------------------------------------------------------

DUMP_DECK = "\n".join(preamble("f f p")) + """
read_data strip.data
bond_style kelvin/break
bond_coeff 1 1.0 1.0 1.0 0.1
velocity all create 0.01 4928 loop geom
fix nve all nve
fix 2d all enforce2d
compute ke all ke/atom
dump d2 all custom 10 traj2d.dump id type x y vx vy c_ke
dump d3 all custom 10 traj3d.dump id type x y z vx vy vz c_ke
dump_modify d2 sort -1 format float %.10g
dump_modify d3 sort -1 format float %.10g
timestep 0.05
run 30
"""


@pytest.fixture(scope="module")
def strip_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("strip")
    strip = build_strip(StripParams(W=6, L=8, prestrain=0.01))
    write_data(strip, d / "strip.data")
    run_lmp(DUMP_DECK, d)
    return d, strip


def test_universe_data_only(strip_run):
    d, strip = strip_run
    u = universe(d / "strip.data")
    assert u.atoms.n_atoms == strip.n_atoms
    assert len(u.bonds) == strip.n_bonds
    got = np.sort(u.bonds.indices, axis=1)
    assert np.array_equal(got[np.lexsort((got[:, 1], got[:, 0]))], strip.bonds)
    assert np.array_equal(u.atoms.types.astype(int), strip.types)
    assert np.array_equal(u.atoms.ids, strip.ids)
    assert np.allclose(u.atoms.positions[:, :2], strip.positions, atol=1e-5)


def test_bond_indices_are_the_bond_groups(strip_run):
    """bond_indices (no bond group built) gives u.bonds.indices, also after the bonds are
    set anew with added ones, as a moving window's wrap bonds are (fields.py)."""
    from viscocrack.analysis.readers import bond_indices

    d, strip = strip_run
    u = universe(d / "strip.data")
    assert np.array_equal(bond_indices(u), u.bonds.indices)
    old = [tuple(map(int, b)) for b in u.bonds.indices]
    u.delete_bonds(old)
    u.add_bonds(old[5:] + [(7, 0), (3, 40)])
    got = bond_indices(u)
    assert np.array_equal(got, u.bonds.indices) and len(got) == len(old) - 3
    assert [0, 7] in got.tolist() and [3, 40] in got.tolist()


@pytest.mark.parametrize("dump", ["traj2d.dump", "traj3d.dump"])
def test_universe_with_dump(strip_run, dump):
    d, strip = strip_run
    u = universe(d / "strip.data", d / dump, dt=0.05, additional_columns=["c_ke"])
    assert len(u.trajectory) == 4 and len(u.bonds) == strip.n_bonds
    steps, times = [], []
    for ts in u.trajectory:
        steps.append(ts.data["step"])
        times.append(ts.time)
        vel = u.atoms.velocities
        assert vel.shape == (strip.n_atoms, 3) and np.all(vel[:, 2] == 0)
        # extra columns follow the atoms' order (by ID)
        assert np.allclose(ts.data["c_ke"], 0.5 * (vel**2).sum(axis=1), rtol=1e-4, atol=1e-12)
    assert steps == [0, 10, 20, 30] and np.allclose(times, [0, 0.5, 1.0, 1.5])
    # neither reader holds the trajectory in memory (a 645 MB dump took 2.8 GB that way)
    from MDAnalysis.coordinates.memory import MemoryReader
    assert not isinstance(u.trajectory, MemoryReader)
    u.trajectory[0]
    # positions are in the run's coordinates (MDAnalysis's box-corner shift undone)
    assert np.allclose(u.atoms.positions[:, :2], strip.positions, atol=1e-5)
    assert np.allclose(u.atoms.positions[:, 2], 0.0)
    u.trajectory[-1]
    assert np.abs(u.atoms.velocities[:, :2]).max() > 0
    assert not np.allclose(u.atoms.positions[:, :2], strip.positions, atol=1e-6)


def test_universe_errors(strip_run, tmp_path):
    d, _ = strip_run
    with pytest.raises(FileNotFoundError, match=r"LAMMPS data file .*missing\.data"):
        universe(tmp_path / "missing.data")
    with pytest.raises(FileNotFoundError, match=r"LAMMPS dump file .*missing\.dump"):
        universe(d / "strip.data", tmp_path / "missing.dump")
    # a 2D dump cut in its last frame: the complete frames are kept, file untouched
    text = (d / "traj2d.dump").read_text()
    cut = tmp_path / "cut.dump"
    cut.write_text(text[: len(text) - 200])
    before = cut.read_bytes()
    assert len(universe(d / "strip.data", cut).trajectory) == 3
    unchanged(cut, before)
    bad = tmp_path / "bad.dump"
    bad.write_text("not a dump\n")
    with pytest.raises(ValueError, match=r"LAMMPS dump file .*bad\.dump"):
        universe(d / "strip.data", bad)


# ---- the completeness check of a dump reads it line by line -----------------------------

def _synthetic_dump(n_frames, n_atoms):
    rows = b"".join(b"%d 1 %.6f %.6f 0.0 0.0\n" % (i + 1, 0.5 * i, 0.25 * i)
                    for i in range(n_atoms))
    head = (b"ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\nITEM: BOX BOUNDS ff ff pp\n"
            b"0 10\n0 10\n-0.5 0.5\nITEM: ATOMS id type x y vx vy\n")
    frames = [head % (100 * k, n_atoms) + rows for k in range(n_frames)]
    return b"".join(frames), [sum(len(f) for f in frames[:k]) for k in range(n_frames)]


def test_dump_check_counts_frames_in_memory_independent_of_the_file(tmp_path):
    """(started, complete) of whole and cut dumps, with a traced peak far below the file's
    size (reading the file whole, as before, peaks above it)."""
    import tracemalloc

    from viscocrack.workflows.fields import check_dump_complete

    data, starts = _synthetic_dump(30, 20000)
    path = tmp_path / "dump.atoms.lammpstrj"
    path.write_bytes(data)
    tracemalloc.start()
    counts = check_dump_complete(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert counts == (30, 30)
    assert len(data) > 2e7 and peak < 1e6
    last = starts[-1]
    for cut, expect in [(len(data) - 1, (30, 29)),     # the last row loses its newline
                        (len(data) - 200, (30, 29)),   # rows missing
                        (last + 20, (30, 29)),         # inside the header
                        (last, (29, 29))]:             # between two frames
        path.write_bytes(data[:cut])
        assert check_dump_complete(path) == expect, cut
    path.write_bytes(b"\n \n")
    with pytest.raises(ValueError, match="is empty"):
        check_dump_complete(path)


@pytest.mark.parametrize("native", [True, False], ids=["C++ parser", "loadtxt"])
def test_dump_frame_parse_and_its_errors(tmp_path, native):
    """A frame parses to the numbers of the file, sorted by ID; a malformed number or a
    short row is an error that names the file and the frame.  The C++ parser is built
    with the plugin (it is 6 times faster than numpy's loadtxt, its fallback)."""
    from viscocrack.analysis.dump2d import _index_dump, _native_parser, _read_dump_frame

    assert _native_parser() is not None    # pip install . builds it

    data, starts = _synthetic_dump(3, 50)
    path = tmp_path / "d.lammpstrj"
    path.write_bytes(data)
    offsets, steps, cols = _index_dump(path, 50)
    assert list(steps) == [0, 100, 200] and list(offsets[:, 0]) == starts
    assert list(offsets[:-1, 1]) == starts[1:] and offsets[-1, 1] == len(data)
    names, table, lo, hi = _read_dump_frame(path, offsets[1], 50, 1, native=native)
    assert names == ["id", "type", "x", "y", "vx", "vy"]
    assert np.array_equal(table[:, 0], np.arange(1, 51)) and table[7, 2] == 3.5
    for old, new, why in [(b"8 1 3.500000", b"8 1 3.5x0000", "frame 1: malformed frame"),
                          (b"8 1 3.500000 1.750000 0.0 0.0\n", b"8 1 3.500000 1.750000 0.0\n",
                           "frame 1: rows do not all have 6 columns")]:
        frame = data[starts[1]:starts[2]]
        assert old in frame
        path.write_bytes(data[:starts[1]] + frame.replace(old, new, 1) + data[starts[2]:])
        spans = _index_dump(path, 50)[0]
        with pytest.raises(ValueError, match=why) as exc:
            _read_dump_frame(path, spans[1], 50, 1, native=native)
        assert str(path) in str(exc.value)


def test_both_dump_parsers_give_the_same_doubles():
    """The C++ parser and numpy's loadtxt agree bit for bit on LAMMPS's number formats
    (%.10g, %g, %.17g, exponents, signs, inf and nan)."""
    from viscocrack.analysis.dump2d import _parse_rows

    rng = np.random.default_rng(7)
    v = rng.standard_normal(3000) * 10.0 ** rng.integers(-12, 12, 3000)
    rows = [b"%.10g %g %.17g %d" % (a, a, a, i) for i, a in enumerate(v)]
    rows += [b"inf -inf nan 1e308", b"-0 0.0 1E-5 +2.5", b"5e-324 -1.7976931348623157e308 3 4"]
    body = b"\n".join(rows) + b"\n"
    n = len(rows)
    a = _parse_rows(body, n, 4, "test", native=True)
    b = _parse_rows(body, n, 4, "test", native=False)
    assert a.shape == b.shape == (n, 4)
    finite = np.isfinite(b)
    assert np.array_equal(a[finite].view(np.int64), b[finite].view(np.int64))   # bit for bit
    assert np.array_equal(a, b, equal_nan=True) and np.signbit(a[-2, 0])        # -0 kept
