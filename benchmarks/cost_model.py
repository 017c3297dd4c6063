#!/usr/bin/env python3
"""The cost model of docs/cost_model.md, evaluated on a bench_speed.py result.

    python benchmarks/cost_model.py [benchmarks/speed_results.json] [--atoms 1e8]
                                    [--ranks 256,1024,4096] [--out benchmarks/COST.md]

Reads the rates, the weak scaling and the STREAM bandwidths that bench_speed.py measured,
sets them against the bytes and flops one step moves and computes per atom (the tables
below, counted from the code of the bond loop and the fixes), and estimates what a run of
``--atoms`` atoms would cost on a cluster of such cores.  Writes COST.md (markdown) and
prints it.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent

# Bytes moved per atom and step between the core and memory by the kelvin/break scene
# (1 rank, 2D, newton_bond off, no pair style, fix nve/2d, neighbor check every 5 steps),
# when the strip does not fit in cache.  LAMMPS keeps x, v, f as 3 doubles per atom
# (24 B, z included), mask and type as ints; the books are two doubles; the bond list is
# 3 ints per bond and a triangular lattice has 3 bonds per atom.  Each pass streams its
# arrays once (the bond loop's window, two rows of the strip, stays in cache).
# (pass, bytes read, bytes written)
TRAFFIC = (
    ("fix nve/2d initial_integrate: kick + drift (mask, type, x, v, f -> x, v)", 80, 48),
    ("neighbor displacement check every 5 steps (x, xhold) / 5", 10, 0),
    ("force clear: memset of f (read for ownership + write)", 24, 24),
    ("books: clear heat_last (read for ownership + write)", 8, 8),
    ("bond loop: bond list 3 x 12 B, x, v, f, heat, heat_last -> f, heat, heat_last", 124, 40),
    ("fix nve/2d final_integrate: kick (mask, type, v, f -> v)", 56, 24),
)

# The lower-bound kernel (kernel/lower_bound.cpp): (x, y) pairs of 16 B, CSR bonds by the
# lower atom (start 8 B, count 4 B per atom; partner 4 B and threshold 8 B per bond), the
# two half kicks, the drift and the force clear in one pass.
TRAFFIC_LOWER_BOUND = (
    ("bond loop: start, count, 3 x (partner, u_th), x, v, f -> f", 96, 16),
    ("one pass: kick, kick, drift, zero f (type, x, v, f -> x, v, f)", 52, 48),
)

# Floating-point work per bond in the bond loop's fast path (no energy or virial this
# step, 2D): del (2), r^2 (3), dr (1), break test (2), dv (2), r n.dv (3), spring and
# dashpot forces (6), f on both atoms (6), dashpot power and the books (5) = 30 flops,
# plus one square root and one division; per atom the integrator adds 12.
FLOPS_PER_BOND = 30
SQRT_DIV_PER_BOND = 2
BONDS_PER_ATOM = 3
FLOPS_INTEGRATOR = 12


def traffic(rows):
    return sum(r + w for _, r, w in rows)


def rate(summary, size, ranks, style):
    g = summary.get(size, {}).get(str(ranks)) or summary.get(size, {}).get(ranks)
    if not g:
        return None
    r = g["rate"].get(style)
    return r["median"] if r else None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", nargs="?", default=str(HERE / "speed_results.json"),
                    help="speed_results.json of bench_speed.py (default: %(default)s)")
    ap.add_argument("--atoms", type=float, default=1e8, help="atoms of the cluster run")
    ap.add_argument("--ranks", default="256,1024,4096", help="comma list of rank counts")
    ap.add_argument("--crack-speed", type=float, default=0.3,
                    help="crack speed for the time of one crack [a/tau] (default 0.3 = 0.54 c_R)")
    ap.add_argument("--dt", type=float, default=0.05, help="time step [tau]")
    ap.add_argument("--out", default=str(HERE / "COST.md"))
    args = ap.parse_args(argv)
    if args.atoms <= 0:
        ap.error("--atoms must be > 0")
    if args.crack_speed <= 0 or args.dt <= 0:
        ap.error("--crack-speed and --dt must be > 0")
    ranks = [int(r) for r in args.ranks.split(",")]
    if any(r < 1 for r in ranks):
        ap.error("--ranks must be >= 1")

    res = json.loads(pathlib.Path(args.results).read_text())
    S = res["summary"]
    env = res["environment"]
    streams = [s for s in env.get("stream", []) if s]
    one = [s for s in streams if s.get("copies", 1) == 1]
    many = [s for s in streams if s.get("copies", 1) > 1]
    if not one:
        raise SystemExit(f"{args.results} has no STREAM figures: rerun bench_speed.py")
    # STREAM's copy counts 16 B per element; the cache moves 24 (it reads the line it writes)
    bw1 = max(s["copy_gbs"] for s in one) * 1.5
    bwn = max(s["copy_gbs"] for s in many) * 1.5 if many else None
    ncopies = many[0]["copies"] if many else 1

    B = traffic(TRAFFIC)
    B_lb = traffic(TRAFFIC_LOWER_BOUND)
    flops = FLOPS_PER_BOND * BONDS_PER_ATOM + FLOPS_INTEGRATOR

    L = []
    w = L.append
    w("# Cost model, evaluated (benchmarks/cost_model.py)")
    w("")
    w(f"From `{pathlib.Path(args.results).name}` of {env.get('date', '?')} ({env.get('cpu', '?')}, "
      f"{env.get('cores', '?')} cores). The model is explained in docs/cost_model.md.")
    w("")
    w("## Bytes per atom and step")
    w("")
    w("| pass | read B | written B |")
    w("|---|---|---|")
    for name, r, wr in TRAFFIC:
        w(f"| {name} | {r} | {wr} |")
    w(f"| **kelvin/break scene: {B} B** | {sum(r for _, r, _ in TRAFFIC)} | "
      f"{sum(x for _, _, x in TRAFFIC)} |")
    for name, r, wr in TRAFFIC_LOWER_BOUND:
        w(f"| lower bound: {name} | {r} | {wr} |")
    w(f"| **lower bound: {B_lb} B** | {sum(r for _, r, _ in TRAFFIC_LOWER_BOUND)} | "
      f"{sum(x for _, _, x in TRAFFIC_LOWER_BOUND)} |")
    w("")
    w(f"Flops per atom and step: {flops} ({FLOPS_PER_BOND} per bond x {BONDS_PER_ATOM} bonds "
      f"+ {FLOPS_INTEGRATOR} in the integrator), plus {SQRT_DIV_PER_BOND * BONDS_PER_ATOM} "
      f"square roots and divisions. Arithmetic intensity {flops / B:.2f} flop/B: low enough for "
      "the step to be bandwidth-bound where the memory cannot feed that traffic (compare "
      "the bound below with the measured rate).")
    w("")
    w("## Against the bandwidth")
    w("")
    w(f"Memory traffic one core sustains (STREAM copy x 3/2): **{bw1:.1f} GB/s**"
      + (f"; {ncopies} cores at once: **{bwn:.1f} GB/s** in all" if bwn else "") + ".")
    w("")
    w("| strip, ranks | measured Matom-steps/s | bandwidth bound | measured / bound |")
    w("|---|---|---|---|")
    rows = [("large", 1, "kelvin/break", B, bw1), ("half", 1, "kelvin/break", B, bw1),
            ("large", 1, "lower bound", B_lb, bw1)]
    if bwn:
        rows.append(("large", ncopies, "kelvin/break", B, bwn))
    for size, nr, style, bytes_, bw in rows:
        m = rate(S, size, nr, style)
        if m is None:
            continue
        bound = bw * 1e9 / bytes_ / 1e6
        w(f"| {style}, {size}, {nr} rank(s) | {m:.1f} | {bound:.1f} | {m / bound:.2f} |")
    m_small = rate(S, "small", 1, "kelvin/break")
    if m_small:
        w(f"| kelvin/break, small (in cache), 1 rank | {m_small:.1f} | (cache) | - |")
    w("")
    gflops = {s: f"{m * flops / 1e3:.2f} GFlop/s" if m else "?"
              for s, m in (("large", rate(S, "large", 1, "kelvin/break")), ("small", m_small))}
    w(f"Flop rate of the large strip on 1 rank: {gflops['large']}; the small strip: "
      f"{gflops['small']}.")
    w("")

    # cluster estimate from the weak scaling
    g2 = S.get("large", {}).get("2") or S.get("large", {}).get(2) or {}
    weak = (g2.get("weak_efficiency") or {}).get("kelvin/break")
    r_half = rate(S, "half", 1, "kelvin/break")
    w("## A 1e8-atom run on a cluster")
    w("")
    if not (weak and r_half):
        w("Needs the half strip on 1 rank and the large strip on 2 ranks (weak scaling).")
    else:
        e = weak["median"]
        atoms = args.atoms
        # a square-ish strip: L = 4 W, crack runs along L
        Wn = math.sqrt(atoms / 4)
        Ln = 4 * Wn
        t_crack = Ln / args.crack_speed
        steps = t_crack / args.dt
        work = atoms * steps
        w(f"Per-rank rate at {int(S['half']['1']['natoms']) if 'half' in S else '?'} atoms "
          f"per rank: {r_half:.1f} Matom-steps/s (half strip, 1 rank); weak-scaling "
          f"efficiency 1 -> 2 ranks: {e:.2f} (range {weak['min']:.2f}-{weak['max']:.2f}). "
          "Assumed: the same per-core rate and the measured weak efficiency on every node "
          "(memory bandwidth per core as here), ghost exchange with neighbours only "
          "(surface, not volume), no load imbalance from the crack.")
        w("")
        w(f"Strip of {atoms:.0e} atoms, W = {Wn:.0f} x L = {Ln:.0f} nodes; one crack across L at "
          f"{args.crack_speed} a/tau takes {t_crack:.3g} tau = {steps:.3g} steps of dt = "
          f"{args.dt}: {work:.3g} atom-steps.")
        w("")
        w("| ranks | atoms per rank | wall time per step | wall time per crack | core-hours |")
        w("|---|---|---|---|---|")
        for p in ranks:
            per = atoms / p
            tstep = per / (r_half * 1e6 * e)
            wall = tstep * steps
            w(f"| {p} | {per:.3g} | {tstep * 1e3:.2f} ms | {wall / 3600:.2f} h | "
              f"{wall * p / 3600:.0f} |")
        w("")
        w("Below about 1e4 atoms per rank the ghost shell (two atom rows around each "
          "sub-domain) and the latency of two messages per step start to count; the "
          "table stops well above that.")
    w("")
    text = "\n".join(L)
    pathlib.Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
