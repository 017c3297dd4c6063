#!/usr/bin/env python3
"""The steady-state branches of docs/steady_state.md from one or more finished sweeps of
`viscocrack steady`, with the exact linear theory, and the table of docs/steady_state.md.

    python benchmarks/steady_figure.py runs/steady/W50t runs/steady/W50h \\
        [--figure docs/steady_theory.png] [--no-theory]

Each argument is the output folder of a `viscocrack steady` sweep (its members/table.h5).
The branches of all of them are drawn together (the same (W, eta0) in two sweeps: their
points are joined, and at the same speed the later argument wins), as `viscocrack steady`
draws its own steady.png, and printed as
the markdown rows of the sweep table of docs/steady_state.md (Delta against the theory,
drift, off-line and crack-line ratios) with each branch's trapping threshold, velocity
gap and consistency limit.  The theory's v_c costs a few consistency solves per branch
(seconds each at W = 50).
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from viscocrack.analysis import steady_theory
from viscocrack.workflows import steady
from viscocrack.workflows.sweep import read_table

ROOT = pathlib.Path(__file__).resolve().parent.parent


def merged_curves(folders) -> dict:
    """``{(W, eta0): curve}`` of :func:`viscocrack.workflows.steady.steady_curves` over the
    sweeps in ``folders``: the points of a branch found in several are joined (at the
    same speed, to 1e-9 c_R, the later folder's point replaces the earlier one) and the
    branch's features are read again from the joined points."""
    curves = {}
    for folder in folders:
        table = pathlib.Path(folder) / "members" / "table.h5"
        if not table.exists():
            raise SystemExit(f"{folder}: no members/table.h5 (not a viscocrack steady sweep)")
        for key, c in steady.steady_curves(read_table(table)).items():
            old = curves.get(key)
            if old is not None:
                keep = ~np.isclose(old["forced_speed_cR"][:, None], c["forced_speed_cR"][None, :],
                                   rtol=0.0, atol=1e-9).any(axis=1)
                c = {k: np.concatenate([old[k][keep], c[k]]) for k in c
                     if k != "features" and k in old}
                order = np.argsort(c["forced_speed_cR"])
                c = {k: v[order] for k, v in c.items()}
                c["features"] = steady.branch_features(c["forced_speed_cR"], c["forced_delta"],
                                                       c["forced_ratio_offline"])
            curves[key] = c
    return curves


def table_rows(curves: dict) -> list[str]:
    """Markdown rows: eta0, v, Delta theory, Delta LAMMPS, difference, drift, ratios."""
    rows = ["| eta0 | v [c_R] | Delta theory | Delta LAMMPS | rel. diff | drift | "
            "ratio_offline | ratio_line |", "|---|---|---|---|---|---|---|---|"]
    for (W, eta0), c in sorted(curves.items()):
        v = c["forced_speed_cR"]
        try:
            theory = steady_theory.steady_branch(v, eta0, W)["delta"]
        except (RuntimeError, ValueError):    # outside the theory (odd W, ...): no column
            theory = [float("nan")] * len(v)
        for j in range(len(v)):
            d, t = c["forced_delta"][j], theory[j]
            rows.append(f"| {eta0:g} | {v[j]:g} | {t:.4f} | {d:.4f} | {100 * (d / t - 1):+.2f} % | "
                        f"{100 * c['forced_drift'][j]:+.2f} % | "
                        f"{c['forced_ratio_offline'][j]:.3f} | {c['forced_ratio_line'][j]:.3f} |")
    return rows


def feature_rows(curves: dict) -> list[str]:
    rows = ["| W | eta0 | Delta_c | v_gap | gap resolved | v_c |", "|---|---|---|---|---|---|"]
    for (W, eta0), c in sorted(curves.items()):
        f = c["features"]
        vc = "none up to " + f"{c['forced_speed_cR'].max():g}" if f["v_c"] is None else f"{f['v_c']:.3f}"
        if f["delta_c"] is None:    # no self-consistent point on the branch
            rows.append(f"| {W} | {eta0:g} | - | - | - | {vc} |")
            continue
        rows.append(f"| {W} | {eta0:g} | {f['delta_c']:.4f} | {f['v_gap']:g} | "
                    f"{'yes' if f['gap_resolved'] else 'no (a bound)'} | {vc} |")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweeps", nargs="+", help="output folders of viscocrack steady")
    ap.add_argument("--figure", default=str(ROOT / "docs" / "steady_theory.png"))
    ap.add_argument("--no-theory", action="store_true", help="no dashed theory branches")
    args = ap.parse_args(argv)
    curves = merged_curves(args.sweeps)
    if not curves:
        raise SystemExit("no finished member in these sweeps")
    theory = None if args.no_theory else steady._theory_curves(curves)
    steady.plot_steady(curves, args.figure, theory)
    print("\n".join(table_rows(curves)))
    print()
    print("\n".join(feature_rows(curves)))
    if theory:
        print()
        print("theory v_c: " + ", ".join(
            f"W {W}, eta0 {e:g}: {t['v_c']:.3f}" for (W, e), t in sorted(theory.items())
            if t.get("v_c") is not None))
    print(f"wrote {args.figure}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
