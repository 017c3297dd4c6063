#!/usr/bin/env python3
"""Speed of kelvin/break in a plain deck of the kind a user writes, and what each deck
setting that the bond style's doc page names is worth.

One command (see benchmarks/README.md):

    python benchmarks/bench_plain.py [--repeats 5] [--steps 2000] [--nx 120 --ny 80]

The deck (decks/plain/) builds a triangular lattice in LAMMPS (create_atoms,
create_bonds), starts it thermal, and integrates it with fix nve + fix enforce2d,
neighbor checks every step and newton on on -- no data file, no viscocrack scene.  The
same deck runs with bond_style bpm/spring (same K, eta0, breaking strain; BPM styles
that break need newton_bond off) and with bond_style harmonic.  Then kelvin/break runs
with one setting changed at a time (neigh_modify every 5, newton_bond off, skin 1,
fix nve/2d, all three, simd no), and harmonic/omp with 2 OpenMP threads against 2 MPI ranks.

All configurations run interleaved, round by round; every ratio is taken within a round
and reported as the median (min-max) over the rounds.  The rate is atoms x steps /
LAMMPS's loop time.  Writes PLAIN.md and plain_results.json next to this script (or
into --out).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import os
import pathlib
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_speed import _run, environment_info, med_spread, parse_log  # noqa: E402

DECKS = HERE / "decks" / "plain"


@dataclasses.dataclass(frozen=True)
class Config:
    name: str
    deck: str
    vars: tuple = ()          # (name, value) pairs for -var
    ranks: int = 1
    threads: int = 1          # OpenMP threads (-sf omp -pk omp N when > 1)
    note: str = ""


PLAIN = "kelvin/break plain"
BPM = "bpm/spring plain"
FLOOR = "floor plain"
# the target for the plain deck: kelvin/break this many times as fast as bpm/spring
TARGET_BPM = 1.8
CONFIGS = (
    Config(PLAIN, "in.kelvin_break.lmp", note="fix nve + fix enforce2d, neigh every 1, newton on on"),
    Config(BPM, "in.bpm_spring.lmp", note="the same deck; newton on off (BPM breaking needs it)"),
    Config("harmonic plain", "in.harmonic.lmp", note="no dashpot, no breaking"),
    Config("kelvin/break every 5", "in.kelvin_break.lmp", (("every", "5"),),
           note="neigh_modify every 5 delay 0 check yes"),
    Config("kelvin/break newton_bond off", "in.kelvin_break.lmp", (("newton", "off"),)),
    Config("kelvin/break skin 1", "in.kelvin_break.lmp", (("skin", "1.0"),),
           note="neighbor 1.0 bin: fewer bond-list builds, a wider ghost shell"),
    Config("kelvin/break nve/2d", "in.kelvin_break.lmp", (("integ", "nve/2d"),),
           note="fix nve/2d in place of fix nve + fix enforce2d"),
    Config("kelvin/break all three", "in.kelvin_break.lmp",
           (("every", "5"), ("newton", "off"), ("integ", "nve/2d"))),
    Config("kelvin/break simd no", "in.kelvin_break.lmp", (("simd", "no"),),
           note="the generic build of the bond kernel"),
    Config("bpm/spring every 5", "in.bpm_spring.lmp", (("every", "5"),)),
    Config(FLOOR, "in.kelvin_break.lmp", (("bond", "zero"),),
           note="bond_style zero, at rest: what every bond style pays in the plain deck"),
    Config("harmonic 2 ranks", "in.harmonic.lmp", ranks=2),
    Config("harmonic/omp 2 threads", "in.harmonic.lmp", threads=2, note="-sf omp -pk omp 2"),
)

# (what, numerator, denominator): rate ratios, > 1 means the numerator is faster
RATIOS = (
    ("kelvin/break : bpm/spring, the plain deck", PLAIN, BPM),
    ("kelvin/break : harmonic, the plain deck", PLAIN, "harmonic plain"),
    ("neigh_modify every 5 : every 1", "kelvin/break every 5", PLAIN),
    ("newton_bond off : on", "kelvin/break newton_bond off", PLAIN),
    ("skin 1 : skin 0.3", "kelvin/break skin 1", PLAIN),
    ("fix nve/2d : fix nve + fix enforce2d", "kelvin/break nve/2d", PLAIN),
    ("all three : plain", "kelvin/break all three", PLAIN),
    ("simd yes : simd no", PLAIN, "kelvin/break simd no"),
    ("kelvin/break all three : bpm/spring plain", "kelvin/break all three", BPM),
    ("kelvin/break all three : bpm/spring every 5", "kelvin/break all three", "bpm/spring every 5"),
    ("harmonic/omp 1 rank x 2 threads : 2 MPI ranks", "harmonic/omp 2 threads", "harmonic 2 ranks"),
    ("harmonic 2 MPI ranks : 1 rank", "harmonic 2 ranks", "harmonic plain"),
)


def run_config(cfg, args, tools, rundir):
    rundir.mkdir(parents=True, exist_ok=True)
    cmd = [tools["lmp"], "-in", str(DECKS / cfg.deck), "-log", "log.lammps", "-screen", "none",
           "-nocite", "-var", "nx", str(args.nx), "-var", "ny", str(args.ny),
           "-var", "steps", str(args.steps)]
    for k, v in cfg.vars:
        cmd += ["-var", k, v]
    env = dict(tools["env"], OMP_NUM_THREADS=str(cfg.threads))
    if cfg.threads > 1:
        cmd += ["-sf", "omp", "-pk", "omp", str(cfg.threads)]
    if cfg.ranks > 1:
        cmd = [tools["mpiexec"], "-n", str(cfg.ranks)] + cmd
    rc, wall, rss = _run(cmd, rundir, env, ("lmp",))
    log = rundir / "log.lammps"
    if rc != 0:
        tail = log.read_text()[-2000:] if log.exists() else ""
        raise RuntimeError(f"{cfg.name} failed (exit {rc}) in {rundir}:\n{tail}")
    res = parse_log(log.read_text())
    res["kernel"] = next((line.split(":")[1].split()[0] for line in log.read_text().splitlines()
                          if line.startswith("bond style kelvin/break:") and "kernel" in line), None)
    res.update(wall_s=wall, peak_rss_mb=rss, config=cfg.name)
    res["temp"] = float(res.pop("thermo_last")["Temp"])
    return res


def analyse(runs, configs, nrounds):
    by = {c.name: [r for r in runs if r["config"] == c.name] for c in configs}
    rates = {name: med_spread([r["rate"] for r in rs]) for name, rs in by.items()}
    ratios = []
    for what, a, b in RATIOS:
        if a not in by or b not in by:
            continue
        per_round = [ra["rate"] / rb["rate"] for ra, rb in zip(by[a], by[b])]
        ratios.append({"what": what, "a": a, "b": b, **med_spread(per_round)})
    return {"rates": rates, "ratios": ratios, "budget": budget(by)}


def budget(by):
    """Per round, in ns per atom-step: kelvin/break plain's loop and Bond section, the
    floor, bpm/spring's loop, and the compute() time that TARGET_BPM x bpm/spring's rate
    leaves over the floor (T_bpm / TARGET_BPM - T_floor); with kelvin/break's Bond
    section over it (infinite if the floor alone is over the target).  Rounds are paired
    by their index, as the ratios are.  {} unless all three ran."""
    if not all(by.get(k) for k in (PLAIN, BPM, FLOOR)):
        return {}
    rows = {k: [] for k in ("kb", "kb_bond", "floor", "bpm", "budget", "kb_bond_over_budget")}
    for kb, bpm, fl in zip(by[PLAIN], by[BPM], by[FLOOR]):
        ns = 1e9 / (kb["natoms"] * kb["steps"])
        t = {"kb": kb["loop_s"] * ns, "kb_bond": kb["breakdown"]["Bond"]["avg_s"] * ns,
             "floor": fl["loop_s"] * ns, "bpm": bpm["loop_s"] * ns}
        t["budget"] = t["bpm"] / TARGET_BPM - t["floor"]
        t["kb_bond_over_budget"] = t["kb_bond"] / t["budget"] if t["budget"] > 0 else float("inf")
        for k, v in t.items():
            rows[k].append(v)
    return {k: med_spread(v) for k, v in rows.items()}


def fmt(s, digits=3):
    if s is None:
        return "-"
    g = lambda x: f"{x:.{digits}g}"  # noqa: E731
    return f"{g(s['median'])} ({g(s['min'])}-{g(s['max'])})"


def write_report(path, res, args, info, configs, runs, loads, duration):
    first = next(r for r in runs if r["config"] == PLAIN)
    L = [
        "# kelvin/break in a plain deck (benchmarks/bench_plain.py)", "",
        f"Generated by `python benchmarks/bench_plain.py {' '.join(args.argv)}`".rstrip() +
        f" on {info['date']}: {info.get('cpu', '?')}, {info['cores']} cores, "
        f"{first['natoms']} atoms, {args.steps} steps per run, {args.repeats} rounds. "
        f"Load average {loads[0][0]:.2f} at the start, {loads[-1][0]:.2f} at the end; "
        f"{duration / 60:.1f} min.", "",
        "The deck (decks/plain/in.kelvin_break.lmp) is the one a user writes from the doc "
        "page's example: the lattice made by create_atoms and create_bonds, a thermal start "
        "(T = 0.05, u_th = 0.1, eta0 = 0.5), fix nve + fix enforce2d, `neigh_modify every 1 "
        "delay 0 check yes`, `newton on on`.  Every configuration runs once per round, the "
        "rounds interleaved; **every ratio is taken within a round; the tables give the "
        "median (min-max) over the rounds.**  Rates are atoms x steps / LAMMPS's loop "
        "time, in Matom-steps/s.", "",
        "## Configurations", "",
        "| configuration | ranks x threads | rate | Bond % | Modify % | Neigh % | kernel | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in configs:
        rs = [r for r in runs if r["config"] == c.name]
        pct = lambda k: med_spread([r["breakdown"].get(k, {}).get("pct") for r in rs])  # noqa: E731
        L.append(f"| {c.name} | {c.ranks} x {c.threads} | {fmt(res['rates'][c.name])} | "
                 f"{fmt(pct('Bond'))} | {fmt(pct('Modify'))} | {fmt(pct('Neigh'))} | "
                 f"{rs[0]['kernel'] or '-'} | {c.note} |")
    L += ["", "## Ratios (within each round; > 1: the first is faster)", "",
          "| ratio | median (min-max) |", "|---|---|"]
    for r in res["ratios"]:
        L.append(f"| {r['what']} | {fmt(r)} |")
    b = res.get("budget")
    if b:
        L += ["", f"## The budget for {TARGET_BPM:g} x bpm/spring", "",
              "Nanoseconds per atom-step, per round, then median (min-max). floor: the plain "
              "deck with `bond_style zero` and no thermal start (fix nve, fix enforce2d, the "
              "force clear, the displacement check every step; nothing moves, so nothing is "
              f"rebuilt). budget = T(bpm/spring) / {TARGET_BPM:g} - T(floor): the compute() "
              f"time per atom-step that leaves kelvin/break {TARGET_BPM:g}x as fast as "
              "bpm/spring in this deck; over 1 in the last column, kelvin/break's Bond section "
              "(the books included) takes more than that.", "",
              "| kelvin/break | its Bond | floor | bpm/spring | budget | kb Bond / budget |",
              "|---|---|---|---|---|---|",
              "| " + " | ".join(fmt(b[k]) for k in ("kb", "kb_bond", "floor", "bpm", "budget",
                                                   "kb_bond_over_budget")) + " |"]
    ke = {c.name: [r["temp"] for r in runs if r["config"] == c.name] for c in configs}
    same = all(len(set(v)) == 1 for v in ke.values())
    L += ["", "Physics check: the temperature at the last step is "
          f"{'the same in every round of each configuration' if same else 'NOT the same in every round'}"
          f"; kelvin/break plain {ke[PLAIN][0]:.10g}, bpm/spring plain {ke[BPM][0]:.10g}.", ""]
    path.write_text("\n".join(L))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5, help="rounds (default 5)")
    ap.add_argument("--steps", type=int, default=2000, help="steps per run (default 2000)")
    ap.add_argument("--nx", type=int, default=120, help="lattice cells along x (default 120)")
    ap.add_argument("--ny", type=int, default=80, help="lattice cells along y (default 80)")
    ap.add_argument("--workdir", default=os.path.join(tempfile.gettempdir(), "viscocrack-plain"))
    ap.add_argument("--out", default=str(HERE))
    args = ap.parse_args(argv)
    args.argv = argv
    for name in ("repeats", "steps", "nx", "ny"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be >= 1")
    configs = CONFIGS if (os.cpu_count() or 1) >= 2 else tuple(
        c for c in CONFIGS if c.ranks * c.threads == 1)

    from viscocrack.workflows import launch

    tools = {"lmp": launch.lmp_executable(), "mpiexec": launch.mpiexec(),
             "env": launch.lammps_environment(), "cxx": "c++"}
    info = environment_info(tools)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    work = pathlib.Path(args.workdir) / f"runs-{stamp}"
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0, loads, runs = time.perf_counter(), [os.getloadavg()], []
    total = args.repeats * len(configs)
    for rnd in range(args.repeats):
        for c in configs:
            tag = f"r{rnd}-{c.name.replace('/', '_').replace(' ', '_')}"
            r = run_config(c, args, tools, work / tag)
            r["round"] = rnd
            runs.append(r)
            print(f"[{len(runs)}/{total}] round {rnd + 1}: {c.name}: {r['rate']:.3g} "
                  "Matom-steps/s", flush=True)
    loads.append(os.getloadavg())
    res = analyse(runs, configs, args.repeats)
    write_report(out / "PLAIN.md", res, args, info, configs, runs, loads,
                 time.perf_counter() - t0)
    (out / "plain_results.json").write_text(json.dumps(
        {"info": info, "args": {k: v for k, v in vars(args).items()}, "runs": runs,
         "result": res}, indent=1, default=str) + "\n")
    print(f"wrote {out / 'PLAIN.md'} and {out / 'plain_results.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
