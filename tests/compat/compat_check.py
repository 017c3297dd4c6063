#!/usr/bin/env python3
"""LAMMPS-version compatibility check of the viscocrack styles, through plain decks.

Needs only the Python standard library and a LAMMPS executable (any version, any
MPI, plugin or compiled in), so CI can run it against cached LAMMPS builds.  The
scenes' inputs come from tests/compat/make_inputs.py (which needs viscocrack):

  python tests/compat/make_inputs.py inputs
  # reference: the wheel's LAMMPS of a viscocrack environment (plugin autoloaded)
  compat_check.py --lmp .venv/bin/lmp --inputs inputs --workdir ref --only scenes1
  # plugin route (LAMMPS with the PLUGIN package)
  compat_check.py --lmp /opt/lammps-2021/bin/lmp --plugin build/viscocrackplugin.so \\
      --mpirun "mpirun -np 2 --oversubscribe" --inputs inputs --reference ref
  # compiled in (package VISCOCRACK): no --plugin
  compat_check.py --lmp /opt/lammps-2021-static/bin/lmp --mpirun "mpirun -np 2" ...

Checks: two atoms (undamped frequency, damped oscillator against the exact solution
and its energy books, breaking in tension/compression, break tension keeps a
compressed bond, substep yes: the break at the crossing, also through a restart
file), a broken bond whose atoms fly apart across two ranks (old LAMMPS
has no partial bond topology for plugin styles), and the deck inputs/in.crack.lmp on
1 and N ranks for each scene: crack (a free crack), window (the moving window),
forced (a forced crack).  With --reference, each scene's 1-rank event file must be
bit-identical to the reference's and its closing line ("done at time, tip, broken")
the same; on N ranks the closing line must be the reference's.  Prints one line per
check and a closing "N passed, N failed" line; exit 1 on any failure.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import pathlib
import re
import shlex
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]

PREAMBLE = """units lj
dimension 2
atom_style bond
boundary {boundary}
special_bonds lj/coul 1 1 1
comm_modify vel yes
newton on off
atom_modify map array
{processors}
read_data two.data
bond_style kelvin/break {style_args}
bond_coeff 1 {K} 1.0 {eta0} {uth}
compute kb all kelvin/break
thermo_style custom step ke ebond c_kb[1] c_kb[2] c_kb[3]
thermo_modify norm no
timestep {dt}
"""

TWO = """two atoms

2 atoms
1 atom types
1 bonds
1 bond types

-10 10 xlo xhi
-10 10 ylo yhi
-0.5 0.5 zlo zhi

Masses

1 1.0

Atoms # bond

1 1 1 {x1!r} 0.0 0.0
2 1 1 {x2!r} 0.0 0.0

Velocities

1 {v1!r} 0.0 0.0
2 {v2!r} 0.0 0.0

Bonds

1 1 1 2
"""


class Runner:
    def __init__(self, args):
        # the decks run in their own folders: relative paths of programs are made absolute
        absolute = lambda w: str(pathlib.Path(w).resolve()) if "/" in w and os.path.exists(w) else w
        self.lmp = [absolute(w) for w in shlex.split(args.lmp)]
        self.mpirun = [absolute(w) for w in shlex.split(args.mpirun)] if args.mpirun else []
        self.plugin = args.plugin
        self.work = pathlib.Path(args.workdir).resolve()
        self.work.mkdir(parents=True, exist_ok=True)
        self.env = dict(os.environ)
        self.env.pop("LAMMPS_PLUGIN_PATH", None)
        for kv in args.env or []:
            k, _, v = kv.partition("=")
            self.env[k] = v
        self.timeout = args.timeout
        self.nprocs = args.nprocs

    def run(self, name: str, deck: str, files: dict | None = None, parallel: bool = False,
            extra: list[str] | None = None, head: bool = True) -> tuple[int, str, pathlib.Path]:
        d = self.work / name
        d.mkdir(parents=True, exist_ok=True)
        for fn, text in (files or {}).items():
            (d / fn).write_text(text)
        load = f"plugin load {self.plugin}\n" if self.plugin and head else ""
        (d / "in.check").write_text(load + deck)
        cmd = (self.mpirun if parallel else []) + self.lmp + [
            "-in", "in.check", "-log", "log.lammps", "-nocite"] + (extra or [])
        try:
            p = subprocess.run(cmd, cwd=d, env=self.env, capture_output=True, text=True,
                               timeout=self.timeout, stdin=subprocess.DEVNULL)
            out, rc = p.stdout + p.stderr, p.returncode
        except subprocess.TimeoutExpired as e:
            out, rc = f"TIMEOUT after {self.timeout} s\n{e.stdout or ''}", 124
        (d / "screen.txt").write_text(out)
        return rc, out, d


def last_thermo(out: str, ncols: int) -> list[float]:
    rows = []
    for line in out.splitlines():
        w = line.split()
        if len(w) == ncols:
            try:
                rows.append([float(x) for x in w])
            except ValueError:
                pass
    if not rows:
        raise AssertionError("no thermo rows found")
    return rows[-1]


def errors(out: str) -> str:
    return " | ".join(ln.strip() for ln in out.splitlines() if "ERROR" in ln)[:400]


def exact_damped(t, A, K, eta0, m=1.0):
    mu = m / 2
    g = eta0 / (2 * mu)
    w0sq = K / mu
    if g * g < w0sq:
        wd = math.sqrt(w0sq - g * g)
        return A * math.exp(-g * t) * (math.cos(wd * t) + g / wd * math.sin(wd * t))
    s = math.sqrt(g * g - w0sq)
    s1, s2 = -g + s, -g - s
    c1 = A * s2 / (s2 - s1)
    return c1 * math.exp(s1 * t) + (A - c1) * math.exp(s2 * t)


def two(x2, v=0.0, x1=0.0):
    return TWO.format(x1=x1, x2=x2, v1=-v, v2=v)


def deck(boundary="f f p", processors="", style_args="", K=1.0, eta0=0.0, uth=0.1, dt=1e-3):
    return PREAMBLE.format(boundary=boundary, processors=processors, style_args=style_args,
                           K=K, eta0=eta0, uth=uth, dt=dt)


# ---------------------------------------------------------------------- checks

def check_frequency(r: Runner):
    K, A, dt, n = 2.5, 0.02, 1e-3, 20000
    d = deck(K=K, dt=dt) + f"""variable u equal x[2]-x[1]-1.0
fix nve all nve
fix pr all print 1 "${{u}}" file u.txt screen no
run {n}
"""
    rc, out, wd = r.run("frequency", d, {"two.data": two(1.0 + A)})
    if rc:
        return False, f"rc={rc} {errors(out)}"
    u = [float(x) for x in (wd / "u.txt").read_text().split()[1:] if x[0] in "-0123456789"]
    tc = []
    for k in range(len(u) - 1):
        if u[k] < 0 <= u[k + 1]:
            tc.append((k - u[k] / (u[k + 1] - u[k])) * dt)
    if len(tc) < 5:
        return False, f"only {len(tc)} zero crossings"
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    omega, ref = 2 * math.pi / period, math.sqrt(2 * K)
    rel = abs(omega / ref - 1)
    return rel < 1e-4, f"omega={omega:.6f} exact={ref:.6f} rel={rel:.1e}"


def check_damped(r: Runner):
    K, A, dt, eta0, n, every = 1.0, 0.05, 2e-4, 0.3, 60000, 50
    d = deck(K=K, eta0=eta0, dt=dt) + f"""variable u equal x[2]-x[1]-1.0
fix nve all nve
fix pr all print {every} "${{u}}" file u.txt screen no
thermo {n}
run {n}
"""
    rc, out, wd = r.run("damped", d, {"two.data": two(1.0 + A)})
    if rc:
        return False, f"rc={rc} {errors(out)}"
    u = [float(x) for x in (wd / "u.txt").read_text().split()[1:] if x[0] in "-0123456789"]
    err = max(abs(ui - exact_damped(i * every * dt, A, K, eta0)) for i, ui in enumerate(u)) / A
    step, ke, eb, q, ebr, nb = last_thermo(out, 6)
    e0 = 0.5 * K * A * A
    rel = abs((ke + eb + q + ebr) / e0 - 1)
    ok = err < 1e-3 and rel < 1e-4 and q > 0.5 * e0
    return ok, f"max|u-exact|/A={err:.1e} books rel={rel:.1e} dissipated={q:.3e}"


def check_breaking(r: Runner):
    res = []
    for tag, x2, style, expect in (("tension", 1.15, "", 1), ("compression", 0.85, "", 1),
                                   ("tension-only", 0.85, "break tension", 0),
                                   ("off", 1.3, "break off", 0)):
        d = deck(style_args=style) + "fix nve all nve\nthermo 1\nrun 1\n"
        rc, out, _ = r.run(f"break-{tag}", d, {"two.data": two(x2)})
        if rc:
            return False, f"{tag}: rc={rc} {errors(out)}"
        nb = last_thermo(out, 6)[5]
        res.append((tag, nb))
        if nb != expect:
            return False, f"{tag}: broken={nb} expected {expect}"
    return True, " ".join(f"{t}={int(n)}" for t, n in res)


def check_flyapart(r: Runner):
    if not r.mpirun:
        return None, "skipped (no --mpirun)"
    d = deck(boundary="p p p", processors="processors 2 1 1", uth=0.05, dt=0.01) + """fix nve all nve/2d
thermo 100
run 1000
"""
    rc, out, _ = r.run("flyapart", d, {"two.data": two(0.56, v=1.0, x1=-0.56)}, parallel=True)
    if rc:
        return False, f"rc={rc} {errors(out)}"
    nb = last_thermo(out, 6)[5]
    return nb == 1, f"broken={nb:.0f} (atoms 18 a apart on 2 ranks, no 'Bond atoms missing')"


def _events(d: pathlib.Path) -> list[list[float]]:
    return [[float(x) for x in ln.split()] for ln in (d / "events.txt").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]


def check_substep(r: Runner):
    """bond_style kelvin/break substep yes: two atoms flung apart at relative speed V
    (eta0 = 0) break at the crossing t_c = asin(u_th w / V) / w, w = sqrt(2), which the
    event's time gives to 1 % of dt (substep no: the step after), and leave at
    (V/2) cos(w t_c) to within 25 dt^2; the keyword survives write_restart / read_restart (the
    continued run breaks at the same time, to the last digits)."""
    V, dt, uth = 0.5, 0.031, 0.1
    w = math.sqrt(2.0)
    tc = math.asin(uth * w / V) / w
    vexact = 0.5 * V * math.cos(w * tc)
    files = {"two.data": two(1.0, v=0.5 * V)}
    tail = "fix ev all kelvin/break/events 1 events.txt\nfix nve all nve\nthermo 1\n"
    end = "variable v2 equal vx[2]\nrun {n}\nprint \"v2 $(v_v2:%.15g)\"\n"
    res = {}
    for tag, style in (("no", "substep no"), ("yes", "substep yes")):
        d = deck(style_args=style, uth=uth, dt=dt) + tail + end.format(n=20)
        rc, out, wd = r.run(f"substep-{tag}", d, files)
        if rc:
            return False, f"{tag}: rc={rc} {errors(out)}"
        ev = _events(wd)
        m = re.search(r"^v2 (\S+)$", out, re.M)
        if len(ev) != 1 or not m:
            return False, f"{tag}: {len(ev)} events, v2 line {'found' if m else 'missing'}"
        res[tag] = (ev[0][1], float(m.group(1)))
    t_yes, v_yes = res["yes"]
    err_yes, err_no = abs(v_yes - vexact) / vexact, abs(res["no"][1] - vexact) / vexact
    if abs(t_yes - tc) > 0.01 * dt:
        return False, f"event time {t_yes:.6g}, crossing {tc:.6g}"
    if err_yes > 25 * dt * dt:
        return False, f"final speed error {err_yes:.2e} (substep no {err_no:.2e})"
    # substep no: the break at the first step past the crossing
    t_no = res["no"][0]
    if abs(t_no / dt - round(t_no / dt)) > 1e-6 or not 0 < t_no - tc <= dt:
        return False, f"substep no: event time {t_no!r}, not the step after {tc:.6g}"
    # through a restart file, 3 steps before the break
    d1 = deck(style_args="substep yes", uth=uth, dt=dt) + "fix nve all nve\nrun 3\nwrite_restart two.restart\n"
    rc, out, wd = r.run("substep-restart", d1, files)
    if rc:
        return False, f"restart: rc={rc} {errors(out)}"
    d2 = (f"read_restart two.restart\ncomm_modify vel yes\ntimestep {dt}\n"
          "compute kb all kelvin/break\n" + tail + end.format(n=17))
    rc, out, wd = r.run("substep-restart", d2)
    if rc:
        return False, f"continued: rc={rc} {errors(out)}"
    ev = _events(wd)
    m = re.search(r"^v2 (\S+)$", out, re.M)
    if len(ev) != 1 or not m or abs(ev[0][1] - t_yes) > 1e-12 or abs(float(m.group(1)) - v_yes) > 1e-12:
        return False, (f"continued from a restart: events {ev}, v2 {m and m.group(1)}; "
                       f"uninterrupted: time {t_yes!r}, v2 {v_yes!r}")
    return True, (f"event at {t_yes:.6f} (crossing {tc:.6f}; substep no {t_no:.6f}), speed "
                  f"error {err_yes:.1e} (substep no {err_no:.1e}); the same through a restart")


SCENES = ("crack", "window", "forced")
DONE = re.compile(r"viscocrack: done at time (\S+), tip (\S+), broken (\d+)")


def check_scene(r: Runner, inputs: pathlib.Path, scene: str, parallel: bool,
                reference: pathlib.Path | None):
    if inputs is None:
        return None, "skipped (no --inputs)"
    if parallel and not r.mpirun:
        return None, "skipped (no --mpirun)"
    data, vars_ = inputs / f"{scene}.data", inputs / f"{scene}.vars"
    if not data.is_file():
        return None, f"skipped (no {data})"
    deck_text = (REPO / "inputs" / "in.crack.lmp").read_text()
    name = f"{scene}-np" + (str(r.nprocs) if parallel else "1")
    extra = shlex.split(vars_.read_text()) + ["-var", "nprocs", str(r.nprocs if parallel else 1)]
    if r.plugin:   # the deck loads it itself (-var plugin), as viscocrack run does
        extra += ["-var", "plugin", r.plugin]
    t0 = time.perf_counter()
    rc, out, wd = r.run(name, deck_text, {data.name: data.read_text()}, parallel=parallel,
                        extra=extra, head=False)
    wall = time.perf_counter() - t0
    if rc:
        return False, f"rc={rc} {errors(out)}"
    m = DONE.search(out)
    if not m:
        return False, "no 'viscocrack: done' line"
    done = m.group(0)
    ev = wd / "events.txt"
    md5 = hashlib.md5(ev.read_bytes()).hexdigest() if ev.is_file() else "-"
    (wd / "result.json").write_text(json.dumps({"done": done, "events_md5": md5}) + "\n")
    msg = f"{done.removeprefix('viscocrack: ')}; events md5 {md5[:8]}; wall {wall:.1f}s"
    if reference is None:
        return True, msg
    # the same rank count: the same events, bit for bit (the sums run in the same order);
    # another rank count: the same closing line (the events differ in the last digits)
    same = reference / name / "result.json"
    ref_file = same if same.is_file() else reference / f"{scene}-np1" / "result.json"
    if not ref_file.is_file():
        return False, f"{msg}; no reference {ref_file}"
    ref = json.loads(ref_file.read_text())
    if done != ref["done"]:
        return False, f"{msg}; reference: {ref['done']}"
    if ref_file == same:
        if md5 != ref["events_md5"]:
            return False, f"{msg}; events differ from the reference ({ref['events_md5'][:8]})"
        return True, msg + "; events = reference"
    return True, msg + f"; closing line = reference ({ref_file.parent.name})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lmp", required=True, help="LAMMPS executable (a command line)")
    ap.add_argument("--plugin", help="viscocrackplugin.so to load (absolute path); omit if compiled in "
                                     "or autoloaded")
    ap.add_argument("--mpirun", help='launcher for the parallel checks, e.g. "mpirun -np 2"')
    ap.add_argument("--nprocs", type=int, default=2, help="ranks the launcher starts (default 2)")
    ap.add_argument("--inputs", type=pathlib.Path, help="folder written by make_inputs.py")
    ap.add_argument("--reference", type=pathlib.Path,
                    help="workdir of a reference check whose scene results must be matched")
    ap.add_argument("--env", action="append", help="KEY=VALUE for the LAMMPS processes")
    ap.add_argument("--workdir", default="compat-check")
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--only", help="comma-separated subset of: frequency,damped,breaking,flyapart,substep,"
                                   "SCENE1,SCENEN for SCENE in crack,window,forced; scenes1, scenesN "
                                   "and twoatoms name groups")
    args = ap.parse_args(argv)
    if args.plugin:
        args.plugin = str(pathlib.Path(args.plugin).resolve())
    r = Runner(args)
    inputs = args.inputs.resolve() if args.inputs else None
    reference = args.reference.resolve() if args.reference else None
    checks = {
        "frequency": lambda: check_frequency(r),
        "damped": lambda: check_damped(r),
        "breaking": lambda: check_breaking(r),
        "flyapart": lambda: check_flyapart(r),
        "substep": lambda: check_substep(r),
    }
    for scene in SCENES:
        checks[f"{scene}1"] = lambda s=scene: check_scene(r, inputs, s, False, reference)
    for scene in SCENES:
        checks[f"{scene}N"] = lambda s=scene: check_scene(r, inputs, s, True, reference)
    groups = {"twoatoms": ["frequency", "damped", "breaking", "flyapart", "substep"],
              "scenes1": [f"{s}1" for s in SCENES], "scenesN": [f"{s}N" for s in SCENES]}
    only = list(checks)
    if args.only:
        only = [c for w in args.only.split(",") for c in groups.get(w, [w])]
        unknown = [c for c in only if c not in checks]
        if unknown:
            ap.error(f"unknown checks {unknown}; choose from {list(checks)} or {list(groups)}")
    npass = nfail = nskip = 0
    for name in only:
        t0 = time.perf_counter()
        try:
            ok, msg = checks[name]()
        except Exception as e:  # a check that cannot even parse its output fails
            ok, msg = False, f"{type(e).__name__}: {e}"
        tag = "SKIP" if ok is None else ("PASS" if ok else "FAIL")
        npass += ok is True
        nfail += ok is False
        nskip += ok is None
        print(f"{tag} {name:10s} {time.perf_counter() - t0:6.1f}s  {msg}", flush=True)
    print(f"{npass} passed, {nfail} failed, {nskip} skipped")
    return 1 if nfail else 0


if __name__ == "__main__":
    sys.exit(main())
