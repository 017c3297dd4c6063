#!/usr/bin/env python3
"""Write the inputs of the compatibility checks (tests/compat/compat_check.py): for each
scene a data file ``SCENE.data`` and the deck's ``-var`` arguments ``SCENE.vars``, made by
viscocrack itself (workflows.lattice + datafile, and the arguments ``viscocrack run``
passes), so that any LAMMPS can run them without viscocrack's Python.

  python tests/compat/make_inputs.py DIR

Scenes: ``crack`` (viscocrack run --W 30 --L 120 --strain 0.045), ``window`` (a W = 30,
L = 90 strip, -var window_ahead 45 -var ystop 250: the moving window), ``forced`` (a
strip with seed_bond_type=True, -var forced 1 -var seed_speed 0.3 -var seed_release 0).
``nprocs`` is not in the files: the check passes it for the ranks it runs on.
"""
from __future__ import annotations

import pathlib
import shlex
import sys

from viscocrack.workflows.datafile import write_data
from viscocrack.workflows.deck import crack_deck_args
from viscocrack.workflows.lattice import StripParams, build_strip
from viscocrack.workflows.params import CrackParams


def _args_with(args: list[str], **override) -> list[str]:
    pairs = dict(zip(args[1::3], args[2::3]))
    pairs.update({k: str(v) for k, v in override.items()})
    out = []
    for k, v in pairs.items():
        out += ["-var", k, v]
    return out


def scenes() -> dict[str, tuple]:
    """scene -> (strip, -var arguments)"""
    crack = CrackParams(W=30, L=120, strain=0.045)
    s_crack = build_strip(crack.strip_params())
    win = CrackParams(W=30, L=90, strain=0.045)
    s_win = build_strip(win.strip_params())
    forced = CrackParams(W=30, L=120, strain=0.045)
    sp = forced.strip_params()
    s_forced = build_strip(StripParams(**{**sp.__dict__, "seed_bond_type": True}))
    return {
        "crack": (s_crack, crack_deck_args(crack, s_crack)),
        "window": (s_win, _args_with(crack_deck_args(win, s_win), window_ahead=45, ystop=250)),
        "forced": (s_forced, _args_with(crack_deck_args(forced, s_forced), forced=1,
                                        seed_speed=0.3, seed_release=0)),
    }


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    out = pathlib.Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    for name, (strip, args) in scenes().items():
        write_data(strip, out / f"{name}.data")
        # the data file is given by the check (it runs in a folder of its own)
        args = _args_with(args, data=f"{name}.data")
        (out / f"{name}.vars").write_text(shlex.join(args) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
