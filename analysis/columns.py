"""What the crack deck writes, column by column: the contract between
``inputs/in.crack.lmp`` and the readers and analyses.

The deck's ``thermo_style custom`` keywords, the headers LAMMPS prints for them, and
the energy term each one holds (``thermo_modify norm no``: totals, not per atom);
the per-atom columns of its atom dump; the event file's columns are
:data:`viscocrack.analysis.readers.EVENT_COLUMNS`.  ``tests/test_deck.py`` holds the
deck against these tuples, so a change of the deck that is not made here fails.

Examples
--------
>>> THERMO["dissipated"]
'c_kb[1]'
>>> thermo_header("ke")
'KinEng'
"""

from __future__ import annotations

__all__ = ["THERMO_KEYWORDS", "THERMO_COLUMNS", "THERMO", "DUMP_KEYWORDS", "DUMP_COLUMNS",
           "STRESS_TOTAL", "STRESS_DASHPOT", "HEAT_COLUMN", "thermo_header"]

#: thermo_style custom keywords of the crack deck, in order
THERMO_KEYWORDS = ("step", "time", "ke", "ebond", "c_kb[1]", "c_kb[2]", "c_kb[3]",
                   "f_seed[1]", "f_seed[2]", "v_tip", "v_wnoise", "v_win", "v_wout",
                   "cpuremain")

# the header LAMMPS prints for a keyword (the others are printed as written)
_HEADERS = {"step": "Step", "time": "Time", "ke": "KinEng", "ebond": "E_bond",
            "cpuremain": "CPULeft"}


def thermo_header(keyword: str) -> str:
    """The column header LAMMPS prints for a ``thermo_style custom`` keyword."""
    return _HEADERS.get(keyword, keyword)


#: thermo column headers of the crack deck, in order
THERMO_COLUMNS = tuple(thermo_header(k) for k in THERMO_KEYWORDS)

#: energy term (and bookkeeping) -> thermo header.  Energies in K a^2.
THERMO = {
    "step": "Step",
    "time": "Time",
    "kinetic": "KinEng",            # kinetic energy
    "elastic": "E_bond",            # spring energy of the intact bonds
    "dissipated": "c_kb[1]",        # dashpot heat, cumulative
    "broken": "c_kb[2]",            # elastic energy carried away by broken bonds
    "n_broken": "c_kb[3]",          # broken bonds
    "seed_front": "f_seed[1]",      # front of the seed cut [a]
    "seed_state": "f_seed[2]",      # 0 cutting, 1 released by the crack, 2 at its length
    "tip": "v_tip",                 # crack tip along the strip [a]
    "noise_work": "v_wnoise",       # work of the random force (fix kelvin/noise)
    "window_in": "v_win",           # energy brought in with material added by the window
    "window_out": "v_wout",         # mechanical energy taken out with dropped material
    "cpu_left": "CPULeft",
}

#: per-atom keywords of the deck's ``dump atoms`` (after id type x y vx vy)
DUMP_KEYWORDS = ("id", "type", "x", "y", "vx", "vy", "c_s[1]", "c_s[2]", "c_s[4]",
                 "c_kba[1]", "c_kba[4]", "c_kba[5]", "c_kba[6]")
#: the stress and heat columns the analyses read
DUMP_COLUMNS = DUMP_KEYWORDS[6:]
#: total (spring + dashpot) virial xx yy xy of compute stress/atom [energy]
STRESS_TOTAL = ("c_s[1]", "c_s[2]", "c_s[4]")
#: the dashpot part of the same virial, from compute kelvin/break/atom
STRESS_DASHPOT = ("c_kba[4]", "c_kba[5]", "c_kba[6]")
#: per-atom cumulative dashpot heat
HEAT_COLUMN = "c_kba[1]"
