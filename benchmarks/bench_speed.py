#!/usr/bin/env python3
"""Speed of bond_style kelvin/break against bpm/spring, harmonic and a C++ lower bound.

One command (see benchmarks/README.md):

    python benchmarks/bench_speed.py [--repeats 5] [--sizes small,large] [--ranks 1,2] [--quick]

The same lattice and crack scene (a pre-strained triangular strip with fixed grips and a
seed cut, viscocrack.workflows.lattice) is run with

  A  bond_style kelvin/break                    (decks/in.kelvin_break.lmp)
  B  bond_style bpm/spring smooth no, same K, eta0 and u_th (decks/in.bpm_spring.lmp)
  C  bond_style harmonic, no dashpot, no breaking (decks/in.harmonic.lmp)
  K  a standalone C++ kernel of the same step (kernel/lower_bound.cpp; 1 core only)
  F  the floor: deck A with bond_style zero (decks/in.floor.lmp), what every bond style
     pays in that deck (integrator passes, force clear, neighbour check)

interleaved A B C K F A B C K F ... for every strip size and number of MPI ranks.  Every
number reported is a median over the repeats with its min-max spread, or a ratio taken
within one round of the interleaved runs (then the median and spread of those ratios).
The rate is atoms x steps / LAMMPS's loop time (the timed run only, no setup), in
Matom-steps/s.  Writes RESULTS.md, speed.png and speed_results.json next to this script
(or into --out).  Needs the viscocrack package installed in the Python that runs it
(its lmp, mpiexec and the plugin), and a C++ compiler (g++ or $CXX).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import os
import pathlib
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
DECKS = HERE / "decks"
KERNEL_SRC = HERE / "kernel" / "lower_bound.cpp"

KB, BPM, HARM, LB, FLOOR = "kelvin/break", "bpm/spring", "harmonic", "lower bound", "floor"
STYLES = (KB, BPM, HARM, LB, FLOOR)
DECK_OF = {KB: "in.kelvin_break.lmp", BPM: "in.bpm_spring.lmp", HARM: "in.harmonic.lmp",
           FLOOR: "in.floor.lmp"}
# the target for the crack scene: kelvin/break at this fraction of the lower bound
TARGET_LB = 0.8

# model parameters (lattice units K = m = a = 1), as inputs/in.demo.lmp
K_SPRING, ETA0, U_TH, DT = 1.0, 1.0, 0.1, 0.05


@dataclasses.dataclass(frozen=True)
class Size:
    name: str
    W: int
    L: int
    eps: float      # pre-strain
    seed: int       # rows of centre-line bonds cut from the lower edge
    steps: int
    every: int      # thermo / broken-bond output interval
    quick_steps: int
    quick_every: int
    only_ranks: tuple = ()    # run on these rank counts only (empty: all)


SIZES = {
    # the paper's strip; eps = 0.04 gives Delta = 2.1 and a straight crack that runs
    # ~70 rows in 4000 steps (0.035 and 0.045 run too)
    "small": Size("small", 50, 275, 0.04, 40, 4000, 500, 1000, 250),
    # 800 000 atoms; the same strain and seed fraction.  500 steps are 25 time units: the
    # crack is only starting (the first bonds beyond the seed break after ~25 time units)
    "large": Size("large", 400, 2000, 0.04, 290, 500, 100, 100, 50),
    # half the large strip on 1 rank: the base of the weak scaling (the work per rank of
    # the large strip on 2 ranks)
    "half": Size("half", 400, 1000, 0.04, 145, 500, 100, 100, 50, only_ranks=(1,)),
}
WEAK = ("half", "large", 2)    # base size on 1 rank, size on N ranks, N

SECTIONS = ("Pair", "Bond", "Neigh", "Comm", "Output", "Modify", "Other")


# ---------------------------------------------------------------------------
# scene: data files
# ---------------------------------------------------------------------------


def prepare_scene(size: Size, workdir: pathlib.Path) -> dict:
    """Write the pre-strained data file (kelvin/break, harmonic, kernel) and the
    unstrained one with the same box (bpm/spring, strained in the deck).  Cached."""
    from viscocrack.workflows.datafile import write_data
    from viscocrack.workflows.lattice import StripParams, build_strip

    d = workdir / f"scene-{size.name}"
    d.mkdir(parents=True, exist_ok=True)
    key = {"W": size.W, "L": size.L, "eps": size.eps, "seed": size.seed, "u_th": U_TH,
           "format": 2}
    meta_path = d / "scene.json"
    if meta_path.exists():
        meta = json.loads(meta_path.read_text())
        if meta.get("key") == key and (d / "strained.data").exists() and (d / "flat.data").exists():
            return meta

    def strip(eps):
        s = build_strip(StripParams(W=size.W, L=size.L, prestrain=eps, u_th=U_TH,
                                    seed_bond_type=True))
        # only the lowest `seed` rows of centre-line bonds form the seed cut (as demo.py)
        mid_y = s.reference_positions[s.bonds].mean(axis=1)[:, 1]
        types = np.where((s.bond_types == 2) & (mid_y < size.seed), 2, 1)
        return dataclasses.replace(s, bond_types=types)

    strained = strip(size.eps)
    flat = dataclasses.replace(strip(0.0), box=strained.box)    # same box as the strained one
    write_data(strained, d / "strained.data", bond_types=2, comment="bench_speed: pre-strained")
    write_data(flat, d / "flat.data", bond_types=2,
               comment=f"bench_speed: unstrained, box of prestrain={size.eps!r}")
    meta = {
        "key": key,
        "dir": str(d),
        "natoms": strained.n_atoms,
        "nbonds": strained.n_bonds,
        "nseed": int((strained.bond_types == 2).sum()),
        "centre_x": float(strained.centre_x),
        # check of the bpm/spring route: the affine map of the unstrained positions is
        # the pre-strained data file
        "affine_max_err": float(np.abs(
            flat.positions[:, 0] + size.eps * (flat.positions[:, 0] - strained.centre_x)
            - strained.positions[:, 0]).max()),
    }
    meta_path.write_text(json.dumps(meta, indent=1) + "\n")
    return meta


# ---------------------------------------------------------------------------
# running
# ---------------------------------------------------------------------------


def _descendants(pid):
    """PIDs of the process tree under pid (Linux /proc)."""
    children = {}
    for st in pathlib.Path("/proc").glob("[0-9]*/stat"):
        try:
            text = st.read_text()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2:].split()
        children.setdefault(int(fields[1]), []).append(int(st.parent.name))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += children.get(p, [])
    return out


def _hwm_mb(pid, names):
    """VmHWM (peak resident set of the current program image) of pid in MB, if its
    executable's name is one of names."""
    try:
        if os.path.basename(os.readlink(f"/proc/{pid}/exe")) not in names:
            return None
        for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def _run(cmd, cwd, env, names):
    """Run cmd; return (returncode, wall seconds, peak resident set in MB of the largest
    process whose executable is one of names: the LAMMPS binary of one rank, or the
    kernel).  The peak is VmHWM, sampled every 0.2 s (it never decreases, and memory is
    allocated in the setup, before the timed loop); wait4's ru_maxrss would include the
    Python process the child was forked from."""
    t0 = time.perf_counter()
    peak = {}
    with open(cwd / "stdout.txt", "wb") as out, open(cwd / "stderr.txt", "wb") as err:
        p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=out, stderr=err)
        while p.poll() is None:
            for q in _descendants(p.pid):
                h = _hwm_mb(q, names)
                if h is not None:
                    peak[q] = max(peak.get(q, 0.0), h)
            try:
                p.wait(timeout=0.2)
            except subprocess.TimeoutExpired:
                pass
    return p.returncode, time.perf_counter() - t0, (max(peak.values()) if peak else None)


def run_lammps(style, size, scene, ranks, steps, every, rundir, tools):
    rundir.mkdir(parents=True, exist_ok=True)
    sd = pathlib.Path(scene["dir"])
    data = sd / ("flat.data" if style == BPM else "strained.data")
    cmd = [tools["lmp"], "-in", str(DECKS / DECK_OF[style]), "-log", "log.lammps",
           "-screen", "none", "-nocite",
           "-var", "data", str(data), "-var", "steps", str(steps), "-var", "every", str(every),
           "-var", "K", repr(K_SPRING), "-var", "dt", repr(DT)]
    if style in (KB, BPM):
        cmd += ["-var", "eta0", repr(ETA0), "-var", "uth", repr(U_TH)]
    elif style == FLOOR:    # its r0 gives the ghost shell of kelvin/break's u_th
        cmd += ["-var", "uth", repr(U_TH)]
    if style == BPM:
        cmd += ["-var", "eps", repr(size.eps), "-var", "cx", repr(scene["centre_x"])]
    if ranks > 1:
        cmd = [tools["mpiexec"], "-n", str(ranks)] + cmd
    rc, wall, rss = _run(cmd, rundir, tools["env"], ("lmp",))
    log = rundir / "log.lammps"
    if rc != 0:
        tail = log.read_text()[-2000:] if log.exists() else ""
        raise RuntimeError(f"{style} on {ranks} rank(s) failed (exit {rc}) in {rundir}:\n{tail}")
    res = parse_log(log.read_text())
    res.update(wall_s=wall, peak_rss_mb=rss)
    # physics check: bonds broken and the top of the crack
    row = res.pop("thermo_last")
    if style == KB:
        res["broken"] = int(round(float(row["c_kb[3]"])))
        ev = _load(rundir / "events.txt", cols=8)
        res["crack_top_y"] = float(ev[:, 5].max()) if len(ev) else None
    elif style == BPM:
        res["broken"] = scene["nbonds"] - int(row["Bonds"])
        ev = _load_dump_local(rundir / "broken.txt")
        res["crack_top_y"] = float(ev[:, 4].max()) if len(ev) else None
    else:
        res["broken"] = 0
        res["crack_top_y"] = None
    res["ke"] = float(row["KinEng"])
    return res


def _load(path, cols):
    if not path.exists():
        return np.zeros((0, cols))
    return np.loadtxt(path, comments="#", ndmin=2).reshape(-1, cols)


def _load_dump_local(path):
    """Rows of a dump local file (time id1 id2 x y), all snapshots together."""
    rows, skip = [], 0
    if not path.exists():
        return np.zeros((0, 5))
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: NUMBER OF ENTRIES"):
            skip = int(lines[i + 1])
        if lines[i].startswith("ITEM: ENTRIES"):
            rows += [list(map(float, l.split())) for l in lines[i + 1:i + 1 + skip]]
            i += skip
        i += 1
    return np.array(rows).reshape(-1, 5)


def run_kernel(size, scene, steps, rundir, tools):
    rundir.mkdir(parents=True, exist_ok=True)
    data = pathlib.Path(scene["dir"]) / "strained.data"
    cmd = [tools["kernel"], str(data), str(steps), "--dt", repr(DT), "--K", repr(K_SPRING),
           "--r0", "1.0", "--eta0", repr(ETA0), "--uth", f"1:{U_TH!r}", "--uth", "2:0.0",
           "--grip-types", "2,3"]
    rc, wall, _ = _run(cmd, rundir, tools["env"], ("lower_bound",))
    if rc != 0:
        raise RuntimeError(f"lower bound kernel failed (exit {rc}) in {rundir}")
    k = json.loads((rundir / "stdout.txt").read_text().strip().splitlines()[-1])
    return {
        "natoms": k["atoms"], "steps": k["steps"], "ranks": 1, "loop_s": k["loop_s"],
        "rate": k["matom_steps_per_s"], "broken": k["broken"], "ke": k["ke"],
        "bond_s": k["bond_s"],
        "crack_top_y": None, "mem_mb_rank": k["array_bytes_per_atom"] * k["atoms"] / 2**20,
        "peak_rss_mb": k["peak_rss_mb"], "wall_s": wall, "breakdown": {}, "nghost": 0.0, "neigh_builds": 0,
    }


# ---------------------------------------------------------------------------
# LAMMPS log
# ---------------------------------------------------------------------------

_LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)
_MEM = re.compile(r"^Per MPI rank memory allocation \(min/avg/max\) = (\S+) \| (\S+) \| (\S+) Mbytes",
                  re.M)


def parse_log(text: str) -> dict:
    """The last run with steps > 0 of a LAMMPS log: loop time, rate, timing breakdown
    (% of the loop time, and seconds averaged over ranks), memory, ghosts, last thermo row."""
    loops = [m for m in _LOOP.finditer(text) if int(m.group(3)) > 0]
    if not loops:
        raise ValueError("no 'Loop time' line of a run with steps in the log")
    m = loops[-1]
    loop_s, ranks, steps, natoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    before, after = text[:m.start()], text[m.end():]
    mem = list(_MEM.finditer(before))[-1]
    # thermo: the last header line before the loop line, the last row before it
    hdr_at = before.rfind("\n   Step") if "\n   Step" in before else before.rfind("\nStep")
    block = before[hdr_at:].strip().splitlines()
    names = block[0].split()
    last = next(l.split() for l in reversed(block[1:]) if len(l.split()) == len(names))
    thermo_last = dict(zip(names, last))
    # timing breakdown
    breakdown = {}
    tb = after[after.index("MPI task timing breakdown"):]
    for line in tb.splitlines()[3:]:
        if not line.strip():
            break
        cells = [c.strip() for c in line.split("|")]
        breakdown[cells[0]] = {"avg_s": float(cells[2]), "pct": float(cells[5])}
    ng = re.search(r"^Nghost:\s+(\S+) ave", after, re.M)
    nb = re.search(r"^Neighbor list builds = (\d+)", after, re.M)
    return {
        "natoms": natoms, "steps": steps, "ranks": ranks, "loop_s": loop_s,
        "rate": natoms * steps / loop_s / 1e6,
        "breakdown": breakdown,
        "mem_mb_rank": float(mem.group(2)),
        "nghost": float(ng.group(1)) if ng else None,
        "neigh_builds": int(nb.group(1)) if nb else None,
        "thermo_last": thermo_last,
    }


# ---------------------------------------------------------------------------
# statistics and report
# ---------------------------------------------------------------------------


def med_spread(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None
    return {"median": statistics.median(xs), "min": min(xs), "max": max(xs), "n": len(xs)}


def fmt(s, digits=3):
    if s is None:
        return "-"
    return f"{s['median']:.{digits}g} ({s['min']:.{digits}g}-{s['max']:.{digits}g})"


def efficiency(rate1, rate_n, n):
    """rate(n ranks) / (n rate(1 rank)) per style, from the medians; the spread pairs the
    extremes (slowest n-rank run over the fastest 1-rank run .. fastest over slowest)."""
    out = {}
    for s, r1 in rate1.items():
        rn = rate_n.get(s)
        if rn is None or r1 is None:
            continue
        out[s] = {"median": rn["median"] / (n * r1["median"]), "min": rn["min"] / (n * r1["max"]),
                  "max": rn["max"] / (n * r1["min"]), "n": min(rn["n"], r1["n"])}
    return out


def reach(by, rounds, natoms, steps):
    """What a bond style can reach in this deck, per round of 1-rank runs, in ns per
    atom-step: kelvin/break's loop and its Bond section, the floor (bond_style zero),
    the lower bound's loop and its bond loop.  From them: `attainable`, the fraction of
    the lower bound that a bond style would reach if its compute() ran as fast as the
    kernel's bond loop over the floor (T_lb / (T_floor + T_lb,bond)); `budget`, the
    compute() time per atom-step that TARGET_LB x the lower bound leaves over the floor
    (T_lb / TARGET_LB - T_floor); and kelvin/break's Bond time over that budget.
    Rounds without all three are left out; {} if none has them.  A budget <= 0 (the
    floor alone over the target) gives an infinite ratio."""
    ns = 1e9 / (natoms * steps)
    rows = {k: [] for k in ("kb", "kb_bond", "kb_rest", "floor", "lb", "lb_bond",
                            "attainable", "budget", "kb_bond_over_budget")}
    for k in rounds:
        if not all((k, s) in by for s in (KB, FLOOR, LB)):
            continue
        kb, fl, lb = by[(k, KB)], by[(k, FLOOR)], by[(k, LB)]
        t = {"kb": kb["loop_s"] * ns, "kb_bond": kb["breakdown"]["Bond"]["avg_s"] * ns,
             "floor": fl["loop_s"] * ns, "lb": lb["loop_s"] * ns, "lb_bond": lb["bond_s"] * ns}
        t["kb_rest"] = t["kb"] - t["kb_bond"]
        t["attainable"] = t["lb"] / (t["floor"] + t["lb_bond"])
        t["budget"] = t["lb"] / TARGET_LB - t["floor"]
        t["kb_bond_over_budget"] = t["kb_bond"] / t["budget"] if t["budget"] > 0 else float("inf")
        for key, v in t.items():
            rows[key].append(v)
    return {key: med_spread(v) for key, v in rows.items()} if rows["kb"] else {}


def analyse(runs, sizes, ranks_list):
    """runs: list of dicts with size, ranks, round, style and the measurements."""
    out = {}
    for size in sizes:
        for nr in ranks_list:
            sel = [r for r in runs if r["size"] == size and r["ranks"] == nr]
            if not sel:
                continue
            g = out.setdefault(size, {}).setdefault(nr, {})
            styles = [s for s in STYLES if any(r["style"] == s for r in sel)]
            g["rate"] = {s: med_spread([r["rate"] for r in sel if r["style"] == s]) for s in styles}
            # ratios within each round of interleaved runs
            rounds = sorted({r["round"] for r in sel})
            by = {(r["round"], r["style"]): r for r in sel}
            g["ratio"] = {}
            for other in (BPM, HARM, LB):
                xs = [by[(k, KB)]["rate"] / by[(k, other)]["rate"]
                      for k in rounds if (k, KB) in by and (k, other) in by]
                if xs:
                    g["ratio"][f"{KB} : {other}"] = med_spread(xs)
            g["reach"] = reach(by, rounds, sel[0]["natoms"], sel[0]["steps"])
            g["breakdown"] = {}
            for s in styles:
                if s == LB:
                    continue
                g["breakdown"][s] = {
                    sec: med_spread([r["breakdown"][sec]["pct"] for r in sel
                                     if r["style"] == s and sec in r["breakdown"]])
                    for sec in SECTIONS}
            g["mem_bytes_per_atom"] = {
                s: med_spread([r["mem_mb_rank"] * nr * 2**20 / r["natoms"] for r in sel
                               if r["style"] == s]) for s in styles}
            g["peak_rss_mb"] = {s: med_spread([r["peak_rss_mb"] for r in sel if r["style"] == s])
                                for s in styles}
            g["broken"] = {s: med_spread([r["broken"] for r in sel if r["style"] == s]) for s in styles}
            g["crack_top_y"] = {s: med_spread([r["crack_top_y"] for r in sel if r["style"] == s])
                                for s in styles}
            g["ke"] = {s: med_spread([r["ke"] for r in sel if r["style"] == s]) for s in styles}
            g["nghost"] = {s: med_spread([r["nghost"] for r in sel if r["style"] == s]) for s in styles}
            g["neigh_builds"] = {s: med_spread([r["neigh_builds"] for r in sel if r["style"] == s])
                                 for s in styles}
            g["load_before"] = med_spread([r["load_before"] for r in sel])
            g["natoms"] = sel[0]["natoms"]
            g["steps"] = sel[0]["steps"]
    # parallel efficiency: rate(2 ranks) / (2 rate(1 rank)), from the medians; the spread
    # combines the extremes (min at 2 / max at 1 .. max at 2 / min at 1)
    for size, g in out.items():
        rks = sorted(g)
        if 1 not in g:
            continue
        for nr in rks:
            if nr == 1:
                continue
            g[nr]["parallel_efficiency"] = efficiency(g[1]["rate"], g[nr]["rate"], nr)
    # weak scaling: the same atoms per rank, rate(N ranks, N x atoms) / (N rate(1 rank))
    base, big, nw = WEAK
    if base in out and 1 in out[base] and big in out and nw in out[big]:
        out[big][nw]["weak_efficiency"] = efficiency(out[base][1]["rate"], out[big][nw]["rate"], nw)
    # marginal memory per atom from the peak RSS of the two sizes
    if "small" in out and "large" in out:
        for nr in out["large"]:
            if nr not in out["small"]:
                continue
            dn = out["large"][nr]["natoms"] - out["small"][nr]["natoms"]
            mm = {}
            for s, big in out["large"][nr]["peak_rss_mb"].items():
                small = out["small"][nr]["peak_rss_mb"].get(s)
                if big and small:
                    mm[s] = (big["median"] - small["median"]) * nr * 2**20 / dn
            out["large"][nr]["rss_bytes_per_atom_marginal"] = mm
    return out


def environment_info(tools):
    info = {"date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "python": platform.python_version(), "machine": platform.machine(),
            "cores": os.cpu_count()}
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["cpu"] = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        info["cxx"] = subprocess.run([tools["cxx"], "--version"], capture_output=True,
                                     text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        pass
    return info


def write_report(path, res, args, env, runs, scenes, loads, duration):
    L = []
    w = L.append
    w("# Speed of `bond_style kelvin/break` (benchmarks/bench_speed.py)")
    w("")
    w(f"Generated by `{' '.join(['python', 'benchmarks/bench_speed.py'] + args.argv)}` on "
      f"{env['date']}: {env.get('cpu', '?')}, {env['cores']} cores, {env.get('lammps', '?')}, "
      f"{env.get('cxx', '?')}. The machine may have been shared with other work: load average "
      f"{loads[0][0]:.2f} at the start, {loads[1][0]:.2f} at the end; the benchmark took "
      f"{duration / 60:.1f} min.")
    w("")
    w(f"Runs were interleaved ({' '.join(args.styles)}, repeated {args.repeats} times) for every "
      "size and rank count. **Every entry is the median over the repeats, with the min-max spread "
      "in parentheses.** Ratios are taken within each round of interleaved runs, then the median "
      "and spread of those ratios are given. The rate is atoms x steps / LAMMPS's loop time "
      "(the timed run, no setup or file reading), in Matom-steps/s. It is not a wall-clock time "
      "of one run, and the absolute rates depend on what else ran on the machine.")
    w("")
    w("Scene: triangular strip (paper orientation), pre-strain eps, seed cut of bond type 2 "
      f"(u_th = 0) in the lowest rows, grips = atom types 2 and 3 not integrated, K = {K_SPRING:g}, "
      f"eta0 = {ETA0:g}, u_th = {U_TH:g}, dt = {DT:g}, no pair style, skin 1.0, neighbor check every "
      "5 steps, 1 OpenMP thread per rank. Integrator: fix nve/2d (the viscocrack scene) for "
      "kelvin/break, fix nve + fix enforce2d for the LAMMPS styles.")
    w("")
    w("| size | W x L | atoms | bonds | eps | seed rows | seed bonds | steps |")
    w("|---|---|---|---|---|---|---|---|")
    for name, sc in scenes.items():
        sz = SIZES[name]
        steps = next(g["steps"] for g in res[name].values())
        w(f"| {name} | {sz.W} x {sz.L} | {sc['natoms']} | {sc['nbonds']} | {sz.eps:g} | "
          f"{sz.seed} | {sc['nseed']} | {steps} |")
    w("")

    w("## Rate, Matom-steps/s")
    w("")
    styles = [s for s in STYLES if s in args.styles]
    w("| size | ranks | " + " | ".join(styles) + " |")
    w("|---|---|" + "---|" * len(styles))
    for name, gs in res.items():
        for nr, g in sorted(gs.items()):
            w(f"| {name} | {nr} | " + " | ".join(fmt(g["rate"].get(s)) for s in styles) + " |")
    w("")
    w("The lower bound is a serial program; it runs only in the 1-rank rounds. 1-min load "
      "average of the machine before each run, median (min-max) per row: " + "; ".join(
          f"{name} {nr} rank(s) {fmt(g['load_before'], 2)}"
          for name, gs in res.items() for nr, g in sorted(gs.items())) + ".")
    w("")

    w("## Ratios (within each round)")
    w("")
    keys = [f"{KB} : {o}" for o in (BPM, HARM, LB) if o in styles]
    w("| size | ranks | " + " | ".join(keys) + " |")
    w("|---|---|" + "---|" * len(keys))
    for name, gs in res.items():
        for nr, g in sorted(gs.items()):
            w(f"| {name} | {nr} | " + " | ".join(fmt(g["ratio"].get(k)) for k in keys) + " |")
    w("")
    w("A ratio below 1 means kelvin/break is slower.")
    w("")

    rch = [(name, gs[1]["reach"]) for name, gs in res.items() if 1 in gs and gs[1].get("reach")]
    if rch:
        w("## What a bond style can reach in this deck (1 rank)")
        w("")
        w("Nanoseconds per atom-step, per round, then median (min-max). kelvin/break: its loop "
          "and its Bond section (compute(), the books included); rest = the loop less Bond. "
          "floor: the same deck with `bond_style zero` (decks/in.floor.lmp): fix nve/2d, the "
          "force clear, the displacement check and the output, which no bond style can "
          "shorten. lower bound: its loop and its bond loop alone. *attainable* = "
          "T(lower bound) / (T(floor) + T(lower bound's bond loop)): the fraction of the lower "
          "bound a bond style would reach if its compute() were as fast as the kernel's bond "
          f"loop. *budget* = T(lower bound) / {TARGET_LB:g} - T(floor): the compute() time "
          f"that {TARGET_LB:g} x the lower bound leaves; over 1 in the last column, "
          "kelvin/break's Bond section takes more than that.")
        w("")
        w("| size | kelvin/break | its Bond | rest | floor | lower bound | its bond loop | "
          "attainable | budget | kb Bond / budget |")
        w("|---|---|---|---|---|---|---|---|---|---|")
        for name, r in rch:
            w(f"| {name} | " + " | ".join(fmt(r[k]) for k in (
                "kb", "kb_bond", "kb_rest", "floor", "lb", "lb_bond", "attainable", "budget",
                "kb_bond_over_budget")) + " |")
        w("")

    if any(nr > 1 for gs in res.values() for nr in gs):
        w("## Parallel efficiency, rate(N ranks) / (N x rate(1 rank))")
        w("")
        w("From the medians; the spread pairs the extremes (slowest N-rank run over the fastest "
          "1-rank run .. fastest over slowest). The 1- and N-rank runs are not interleaved with "
          "each other, so load from other work on the machine enters here more than in the ratios.")
        w("")
        lst = [s for s in styles if s != LB]
        w("| size | ranks | " + " | ".join(lst) + " |")
        w("|---|---|" + "---|" * len(lst))
        for name, gs in res.items():
            for nr, g in sorted(gs.items()):
                if "parallel_efficiency" in g:
                    w(f"| {name} | {nr} | " + " | ".join(
                        fmt(g["parallel_efficiency"].get(s)) for s in lst) + " |")
        w("")

    base, big, nw = WEAK
    if big in res and nw in res[big] and res[big][nw].get("weak_efficiency"):
        we = res[big][nw]["weak_efficiency"]
        w(f"## Weak scaling, rate({big} on {nw} ranks) / ({nw} x rate({base} on 1 rank))")
        w("")
        w(f"The {base} strip ({SIZES[base].W} x {SIZES[base].L}) has the atoms per rank of the "
          f"{big} strip on {nw} ranks; an efficiency of 1 means the time per step stays the same "
          "when the strip and the ranks grow together. Spread as above.")
        w("")
        lst = [s for s in styles if s in we]
        w("| ranks | " + " | ".join(lst) + " |")
        w("|---|" + "---|" * len(lst))
        w(f"| 1 -> {nw} | " + " | ".join(fmt(we.get(s)) for s in lst) + " |")
        w("")

    st = [s for s in env.get("stream", []) if s]
    if st:
        w("## Memory bandwidth")
        w("")
        w("`kernel/stream.cpp` (the STREAM kernels, 256 MiB per array, best of 5), before and "
          "after the benchmark, one copy and one copy per core at once (the sum: what the "
          "cores share); GB/s as STREAM counts them (a store once; the cache also reads the "
          "line it writes, so the traffic of copy is 3/2 of the figure).")
        w("")
        w("| when | copies | copy | scale | add | triad | read |")
        w("|---|---|---|---|---|---|---|")
        for k, s in enumerate(st):
            when = "before" if k < len(st) / 2 else "after"
            w(f"| {when} | {s.get('copies', 1)} | {s['copy_gbs']:.1f} | {s['scale_gbs']:.1f} | "
              f"{s['add_gbs']:.1f} | {s['triad_gbs']:.1f} | {s['read_gbs']:.1f} |")
        w("")
        w("docs/cost_model.md sets the rates above against these figures.")
        w("")

    w("## LAMMPS timing breakdown, % of the loop time")
    w("")
    w("From LAMMPS's 'MPI task timing breakdown' (%total, averaged over ranks); medians "
      "(min-max). Bond = the bond style's compute(); Modify = all fixes (nve, enforce2d, and "
      "for kelvin/break its energy-books fix and the event fix; for bpm/spring its "
      "special-bond and history fixes and store/local); Neigh = rebuilding the bond list; "
      "Comm = ghost and exchange communication.")
    w("")
    w("| size | ranks | style | " + " | ".join(s for s in SECTIONS if s != "Pair") + " |")
    w("|---|---|---|" + "---|" * (len(SECTIONS) - 1))
    for name, gs in res.items():
        for nr, g in sorted(gs.items()):
            for s, b in g["breakdown"].items():
                w(f"| {name} | {nr} | {s} | " + " | ".join(
                    fmt(b[sec], 3) for sec in SECTIONS if sec != "Pair") + " |")
    w("")

    w("## Memory")
    w("")
    w("'LAMMPS' = LAMMPS's own estimate ('Per MPI rank memory allocation', avg x ranks / atoms); "
      "for the lower bound, the bytes of its arrays. 'peak RSS' = the largest resident set "
      "of one process (one rank), which includes the Python wrapper of `lmp`, the "
      "shared libraries and MPI, so only the difference between the sizes is per atom.")
    w("")
    w("| size | ranks | style | LAMMPS bytes/atom | peak RSS MB (one process) |")
    w("|---|---|---|---|---|")
    for name, gs in res.items():
        for nr, g in sorted(gs.items()):
            for s in styles:
                if s in g["rate"]:
                    w(f"| {name} | {nr} | {s} | {fmt(g['mem_bytes_per_atom'].get(s), 4)} | "
                      f"{fmt(g['peak_rss_mb'].get(s), 4)} |")
    if "large" in res:
        for nr, g in sorted(res["large"].items()):
            mm = g.get("rss_bytes_per_atom_marginal")
            if mm:
                w("")
                w(f"Marginal resident memory per atom, {nr} rank(s) "
                  "((peak RSS large - peak RSS small) x ranks / (atoms large - atoms small)): "
                  + ", ".join(f"{s} {v:.0f} B" for s, v in mm.items()) + ".")
    w("")

    w("## Same physics? (broken bonds, crack top, kinetic energy at the end)")
    w("")
    w("bpm/spring stores each bond's rest length at its first force evaluation, so its deck "
      "reads the unstrained strip, runs `run 0` (r0 = a), then pre-strains it with "
      "`displace_atoms ... move v_dx` (dx = eps (x - cx)); the largest difference between "
      "that map and the pre-strained data file is "
      + ", ".join(f"{sc['affine_max_err']:.1e} ({n})" for n, sc in scenes.items())
      + ". harmonic does not break and the floor computes no forces (0 by construction).")
    w("")
    w("| size | ranks | style | broken bonds | crack top y | KE |")
    w("|---|---|---|---|---|---|")
    for name, gs in res.items():
        for nr, g in sorted(gs.items()):
            for s in styles:
                if s in g["rate"]:
                    w(f"| {name} | {nr} | {s} | {fmt(g['broken'].get(s), 6)} | "
                      f"{fmt(g['crack_top_y'].get(s), 4)} | {fmt(g['ke'].get(s), 6)} |")
    w("")
    w("| size | ranks | style | ghost atoms per rank | bond-list rebuilds |")
    w("|---|---|---|---|---|")
    for name, gs in res.items():
        for nr, g in sorted(gs.items()):
            for s in styles:
                if s in g["rate"] and s != LB:
                    w(f"| {name} | {nr} | {s} | {fmt(g['nghost'].get(s), 4)} | "
                      f"{fmt(g['neigh_builds'].get(s), 4)} |")
    w("")
    w("Raw per-run numbers: `speed_results.json`; chart: `speed.png`.")
    w("")
    path.write_text("\n".join(L))


def plot(path, res, styles):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = list(res)
    # the floor runs 3-8x as fast as any style: it goes into the time split below, not
    # among the rate bars
    styles = [s for s in styles if s != FLOOR]
    split = [name for name in sizes if 1 in res[name] and res[name][1].get("reach")]
    fig, axes = plt.subplots(2 if split else 1, len(sizes), figsize=(5.2 * len(sizes),
                             7.4 if split else 4.2), squeeze=False)
    colors = {KB: "tab:red", BPM: "tab:blue", HARM: "tab:gray", LB: "tab:green",
              FLOOR: "tab:olive"}
    for ax, name in zip(axes[-1] if split else [], sizes):
        r = res[name][1].get("reach")
        if not r:
            ax.set_axis_off()
            continue
        med = {k: v["median"] for k, v in r.items()}
        rows = [("kelvin/break", [("compute()", med["kb_bond"], colors[KB]),
                                  ("rest", med["kb_rest"], "mistyrose")]),
                ("lower bound", [("bond loop", med["lb_bond"], colors[LB]),
                                 ("rest", med["lb"] - med["lb_bond"], "honeydew")]),
                ("floor + lower\nbound's bond loop", [("bond loop", med["lb_bond"], colors[LB]),
                                                     ("floor", med["floor"], colors[FLOOR])])]
        for y, (label, parts) in enumerate(rows):
            left = 0.0
            for part, width, color in parts:
                ax.barh(y, width, left=left, color=color, edgecolor="k", linewidth=0.5)
                ax.text(left + width / 2, y, f"{part}\n{width:.1f}", ha="center", va="center",
                        fontsize=7)
                left += width
        target = med["lb"] / TARGET_LB
        ax.axvline(target, color="k", ls="--", lw=1)
        ax.annotate(f"{TARGET_LB:g} x lower bound", (target, len(rows) - 0.5), fontsize=8,
                    ha="right", xytext=(-3, 0), textcoords="offset points")
        ax.set_yticks(range(len(rows)))
        ax.set_yticklabels([row[0] for row in rows], fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("ns per atom-step, 1 rank (median)")
        ax.set_title(f"{name}: attainable {med['attainable']:.2f} of the lower bound",
                     fontsize=10)
        ax.grid(axis="x", alpha=0.3)
    for ax, name in zip(axes[0], sizes):
        gs = res[name]
        rks = sorted(gs)
        width = 0.8 / len(styles)
        for k, s in enumerate(styles):
            xs, ys, lo, hi = [], [], [], []
            for p, nr in enumerate(rks):
                st = gs[nr]["rate"].get(s)
                if st is None:
                    continue
                xs.append(p + (k - (len(styles) - 1) / 2) * width)
                ys.append(st["median"])
                lo.append(st["median"] - st["min"])
                hi.append(st["max"] - st["median"])
            if xs:
                ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, color=colors[s], label=s)
        ax.set_xticks(range(len(rks)))
        ax.set_xticklabels([f"{nr} rank{'s' if nr > 1 else ''}" for nr in rks])
        g0 = next(iter(gs.values()))
        ax.set_title(f"{name}: {g0['natoms']} atoms, {g0['steps']} steps")
        ax.set_ylabel("Matom-steps/s (median, min-max)")
        ax.grid(axis="y", alpha=0.3)
        # ratio kelvin/break : bpm/spring above each group
        top = max(v["max"] for g in gs.values() for k, v in g["rate"].items()
                  if v and k in styles)
        ax.set_ylim(0, 1.25 * top)
        for p, nr in enumerate(rks):
            r = gs[nr]["ratio"].get(f"{KB} : {BPM}")
            if r:
                gt = max(v["max"] for k, v in gs[nr]["rate"].items() if v and k in styles)
                ax.annotate(f"kb : bpm = {r['median']:.2f}\n({r['min']:.2f}-{r['max']:.2f})",
                            (p, gt), xytext=(0, 4), textcoords="offset points", ha="center",
                            fontsize=8)
    axes[0][-1].legend(fontsize=8, loc="upper right")
    fig.suptitle("bond-only step rate, interleaved runs (higher is faster)"
                 + ("; below: where a step's time goes" if split else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


# ---------------------------------------------------------------------------
# main
# ---------------------------------------------------------------------------


def run_stream(workdir, cxx, mpiexec=None, copies=1):
    """Memory bandwidth (kernel/stream.cpp), GB/s: one copy, or `copies` copies at once
    (started by mpiexec; the figures are then the sums over the copies, i.e. what the
    cores share).  {} if it cannot be built or run."""
    exe = workdir / "stream"
    src = HERE / "kernel" / "stream.cpp"
    try:
        if not exe.exists() or exe.stat().st_mtime < src.stat().st_mtime:
            subprocess.run([cxx, "-O3", "-march=native", "-std=c++17", "-o", str(exe), str(src)],
                           check=True)
        cmd = [str(exe), "256", "5"]
        if copies > 1:
            cmd = [mpiexec, "-n", str(copies)] + cmd
        out = subprocess.run(cmd, capture_output=True, text=True, check=True)
        rows = [json.loads(ln) for ln in out.stdout.splitlines() if ln.strip().startswith("{")]
        if len(rows) != copies:
            raise ValueError(f"expected {copies} result lines, got {len(rows)}")
        res = {k: sum(r[k] for r in rows) for k in rows[0] if k.endswith("_gbs")}
        res["copies"] = copies
        return res
    except (OSError, subprocess.CalledProcessError, ValueError) as e:
        print(f"stream bandwidth not measured: {e}", flush=True)
        return {}


def build_kernel(workdir, cxx):
    exe = workdir / "lower_bound"
    if not exe.exists() or exe.stat().st_mtime < KERNEL_SRC.stat().st_mtime:
        cmd = [cxx, "-O3", "-march=native", "-std=c++17", "-o", str(exe), str(KERNEL_SRC)]
        print("building the lower bound:", " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
    return str(exe)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=None,
                    help="rounds of interleaved runs (default 5; 3 with --quick)")
    ap.add_argument("--sizes", default="small,large,half",
                    help="comma list of: small, large, half (half: 1 rank only, the base of "
                         "the weak scaling)")
    ap.add_argument("--ranks", default="1,2", help="comma list of MPI rank counts")
    ap.add_argument("--styles", default="kelvin/break,bpm/spring,harmonic,lower bound,floor",
                    help="comma list of styles (default: all five)")
    ap.add_argument("--quick", action="store_true",
                    help=f"fewer steps (small {SIZES['small'].quick_steps}, "
                         f"large {SIZES['large'].quick_steps}) and 3 repeats: a smoke test")
    ap.add_argument("--steps", default=None,
                    help="override the steps per size, e.g. small=2000,large=300")
    ap.add_argument("--workdir", default=os.path.join(tempfile.gettempdir(), "viscocrack-bench"),
                    help="data files, run directories, the kernel binary (default: %(default)s)")
    ap.add_argument("--out", default=str(HERE),
                    help="where RESULTS.md, speed.png and speed_results.json go "
                         "(default: benchmarks/)")
    args = ap.parse_args(argv)
    args.argv = argv
    if args.repeats is None:
        args.repeats = 3 if args.quick else 5
    if args.repeats < 1:
        ap.error("--repeats must be >= 1")
    sizes = [s.strip() for s in args.sizes.split(",") if s.strip()]
    for s in sizes:
        if s not in SIZES:
            ap.error(f"unknown size {s!r}: use {', '.join(SIZES)}")
    ranks_list = [int(r) for r in args.ranks.split(",")]
    ncores = os.cpu_count() or 1
    if any(r < 1 or r > ncores for r in ranks_list):
        ap.error(f"--ranks must be between 1 and the {ncores} cores (oversubscribed MPI is "
                 "hundreds of times slower and measures nothing useful)")
    args.styles = [s.strip().replace("lower-bound", LB) for s in args.styles.split(",")]
    for s in args.styles:
        if s not in STYLES:
            ap.error(f"unknown style {s!r}: use {', '.join(STYLES)}")
    steps_over = {}
    if args.steps:
        for item in args.steps.split(","):
            k, v = item.split("=")
            steps_over[k.strip()] = int(v)

    from viscocrack.workflows import launch

    workdir = pathlib.Path(args.workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = launch.lammps_environment()
    env["OMP_NUM_THREADS"] = "1"
    tools = {"lmp": launch.lmp_executable(), "mpiexec": launch.mpiexec(), "env": env,
             "cxx": os.environ.get("CXX") or shutil.which("g++") or "c++"}
    if LB in args.styles:
        tools["kernel"] = build_kernel(workdir, tools["cxx"])
    info = environment_info(tools)
    nmax = max(ranks_list)
    info["stream"] = [run_stream(workdir, tools["cxx"])]
    if nmax > 1:
        info["stream"].append(run_stream(workdir, tools["cxx"], tools["mpiexec"], nmax))

    t_start = time.perf_counter()
    loads = [os.getloadavg()]
    runs, scenes = [], {}
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    for name in sizes:
        size = SIZES[name]
        steps = steps_over.get(name, size.quick_steps if args.quick else size.steps)
        every = min(size.quick_every if args.quick else size.every, steps)
        print(f"[{name}] writing/reusing the data files ({size.W} x {size.L})", flush=True)
        scene = prepare_scene(size, workdir)
        scenes[name] = scene
        for nr in ranks_list:
            if size.only_ranks and nr not in size.only_ranks:
                continue
            for rnd in range(args.repeats):
                for style in args.styles:
                    if style == LB and nr != 1:
                        continue
                    tag = f"{name}-np{nr}-r{rnd}-{style.replace('/', '_').replace(' ', '_')}"
                    rundir = workdir / f"runs-{stamp}" / tag
                    load = os.getloadavg()[0]
                    if style == LB:
                        r = run_kernel(size, scene, steps, rundir, tools)
                    else:
                        r = run_lammps(style, size, scene, nr, steps, every, rundir, tools)
                    r.update(size=name, ranks=nr, round=rnd, style=style, load_before=load)
                    runs.append(r)
                    print(f"  {name:5s} np={nr} round {rnd + 1}/{args.repeats} {style:12s} "
                          f"{r['rate']:8.2f} Matom-steps/s  broken {r['broken']}", flush=True)
    loads.append(os.getloadavg())
    duration = time.perf_counter() - t_start
    info["stream"].append(run_stream(workdir, tools["cxx"]))
    if nmax > 1:
        info["stream"].append(run_stream(workdir, tools["cxx"], tools["mpiexec"], nmax))

    # LAMMPS version from one log
    logs = list((workdir / f"runs-{stamp}").glob("*/log.lammps"))
    if logs:
        info["lammps"] = logs[0].read_text().splitlines()[0].strip()

    res = analyse(runs, sizes, ranks_list)
    (out / "speed_results.json").write_text(json.dumps(
        {"environment": info, "args": vars(args) | {"argv": argv}, "scenes": scenes,
         "load_average": loads, "duration_s": duration, "summary": res, "runs": runs},
        indent=1, default=str) + "\n")
    write_report(out / "RESULTS.md", res, args, info, runs, scenes, loads, duration)
    plot(out / "speed.png", res, [s for s in STYLES if s in args.styles])
    print((out / "RESULTS.md").read_text())
    print(f"wrote {out / 'RESULTS.md'}, {out / 'speed.png'}, {out / 'speed_results.json'}")


if __name__ == "__main__":
    main()
