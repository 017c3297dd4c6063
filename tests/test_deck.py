"""The crack deck against the one record of its interface: its -var variables are the
CrackParams deck fields (with the same defaults) and the run-set extras, its thermo and
dump columns are the ones the analyses read."""

from __future__ import annotations

import dataclasses
import re

import pytest

from viscocrack.analysis import columns
from viscocrack.workflows import deck
from viscocrack.workflows.params import CrackParams, deck_fields


def test_the_deck_variables_are_the_record():
    defaults = deck.deck_defaults()
    fields = {f.metadata["deck"]: f for f in deck_fields()}
    derived = CrackParams().derived_deck_vars()
    assert set(defaults) == set(fields) | set(deck.DECK_ONLY) | set(derived)
    assert not set(fields) & set(deck.DECK_ONLY)
    p = CrackParams()
    for name, f in fields.items():
        want = p.deck_vars()[name]
        got = defaults[name]
        try:
            assert float(got) == pytest.approx(float(want)), name
        except ValueError:
            assert got == want, name
    assert float(defaults["tip_band"]) == deck.TIP_BAND


def test_every_crack_params_field_reaches_the_deck_or_the_strip():
    # W, L, strain, grip_columns and held_columns shape the data file, window sets L,
    # advance the stop (ystop), crack_line_only the thresholds; every other field is a -var
    strip = {"W", "L", "strain", "grip_columns", "window", "advance", "held_columns",
             "crack_line_only"}
    names = {f.name for f in dataclasses.fields(CrackParams)}
    assert {f.name for f in deck_fields()} == names - strip


def _logical_lines(text):
    return re.sub(r"&\n", " ", text).splitlines()


def test_thermo_and_dump_columns_are_the_analysis_contract():
    text = deck.deck_path().read_text()
    thermo = [ln.split()[2:] for ln in _logical_lines(text) if ln.startswith("thermo_style")]
    assert thermo == [list(columns.THERMO_KEYWORDS)]
    dump = [ln for ln in _logical_lines(text) if "dump atoms all custom" in ln]
    assert len(dump) == 1
    words = next(q for q in dump[0].split('"') if q.startswith("dump atoms")).split()
    assert tuple(words[words.index("dump.atoms.lammpstrj") + 1:]) == columns.DUMP_KEYWORDS
    assert set(columns.THERMO.values()) <= set(columns.THERMO_COLUMNS)


def test_the_thermo_parser_reads_a_deck_row():
    row = " ".join(str(float(i)) for i in range(len(columns.THERMO_COLUMNS)))
    parsed = deck.parse_thermo(row)
    assert parsed["Step"] == 0.0 and parsed["CPULeft"] == len(columns.THERMO_COLUMNS) - 1
    assert deck.parse_thermo("Step Time KinEng") is None
