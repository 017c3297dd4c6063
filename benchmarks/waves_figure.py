#!/usr/bin/env python3
"""The waves scene, measured in full: wave speeds, lattice dispersion, temporal damping
and the attenuation alpha(omega) of driven plane waves, with the paper's figure.

    python benchmarks/waves_figure.py [--figure docs/waves_attenuation.png]
                                      [--workdir DIR] [--quick] [--json FILE]

Every run goes through the plain deck inputs/in.waves.lmp and the installed plugin
(viscocrack.workflows.waves).  Prints the tables of docs/waves.md (markdown) and writes
the figure: alpha/omega against omega/omega_max (omega_max = sqrt(3) K/eta0, the
paper's unit) for longitudinal and transverse waves along y, with the exact damped
lattice dispersion, the paper's continuum formula and the measured points.
Lattice units K = m = a = 1; eta0 = 1 (the paper's value).  Takes a few minutes on
one core (about 9 minutes; --quick: four frequencies, Verlet only, 3 minutes).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import tempfile
import time

from viscocrack.analysis import theory
from viscocrack.analysis import dispersion as D
from viscocrack.workflows import waves as W

ROOT = pathlib.Path(__file__).resolve().parent.parent
FRACTIONS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.25, 1.5)
QUICK = (0.1, 0.4, 0.8, 1.5)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def speeds_section(base):
    rows = []
    for pol, c in (("L", theory.wave_speed_L()), ("T", theory.wave_speed_T())):
        r = W.run_standing(W.StandingWave(ny=200, n=1, pol=pol, dt=0.05), base / f"speed_{pol}")
        rows.append({"method": "standing wave, k = 2 pi/200", "pol": pol, "c": r.speed,
                     "c_theory": c, "err": r.speed / c - 1,
                     "lattice": r.params.omega0 / r.params.k,
                     "err_lattice": r.speed / (r.params.omega0 / r.params.k) - 1})
        p = W.run_pulse(W.Pulse(ny=400, pol=pol, width=4.0, dt=0.05), base / f"pulse_{pol}")
        rows.append({"method": "Gaussian pulse, w = 4a, centroid", "pol": pol, "c": p.speed,
                     "c_theory": c, "err": p.speed / c - 1, "lattice": p.speed_lattice,
                     "err_lattice": p.speed / p.speed_lattice - 1})
        log(f"speeds {pol}: standing {r.speed:.6f}, pulse {p.speed:.6f} (c = {c:.6f})")
    return rows


def dispersion_section(base, ns):
    rows = []
    for pol in W.POLARISATIONS:
        for n in ns:
            r = W.run_standing(W.StandingWave(ny=64, n=n, pol=pol, dt=0.02, periods=2),
                               base / f"disp_{pol}_{n}")
            w = r.params.omega0
            rows.append({"pol": pol, "n": n, "k": r.params.k, "omega": r.omega, "omega_lattice": w,
                         "err": r.omega / w - 1,
                         "err_verlet": r.omega / abs(r.s_discrete[0].imag) - 1,
                         "err_w2": r.w2_inferred / r.w2_theory - 1,
                         "omega_continuum": r.params.k * (theory.wave_speed_L() if pol == "L"
                                                          else theory.wave_speed_T())})
    log("dispersion done")
    return rows


def damped_section(base, ns):
    rows = []
    for pol in W.POLARISATIONS:
        for n in ns:
            for integ in ("verlet", "heun"):
                p = W.StandingWave(ny=64, n=n, pol=pol, eta0=1.0, dt=0.01, integrator=integ, periods=3)
                r = W.run_standing(p, base / f"damp_{pol}_{n}_{integ}")
                s, th, dt = r.s[0], r.s_theory[0], r.s_discrete[0]
                rows.append({"pol": pol, "n": n, "k": p.k, "integrator": integ,
                             "decay": -s.real, "decay_theory": -th.real,
                             "err_decay": s.real / th.real - 1, "err_decay_dt": s.real / dt.real - 1,
                             "omega": abs(s.imag), "omega_theory": abs(th.imag),
                             "err_omega": (abs(s.imag) / abs(th.imag) - 1) if th.imag else 0.0,
                             "decay2": -r.s[1].real, "decay2_theory": -r.s_theory[1].real,
                             "eta0_inferred": r.eta0_inferred})
    log("damped standing waves done")
    return rows


def attenuation_section(base, fractions, integrators):
    out = {}
    for pol in W.POLARISATIONS:
        for integ in integrators:
            res = W.attenuation_sweep(
                fractions, pol=pol, eta0=1.0, workdir=base / f"att_{integ}", integrator=integ,
                progress=lambda r: log(f"driven {r.params.pol} {r.params.integrator} "
                                       f"w/wm = {r.params.omega / D.paper_omega_max(1.0):.2f}: "
                                       f"alpha {r.alpha:.6f} lattice {r.k_theory.imag:.6f} "
                                       f"({r.seconds:.1f} s)"))
            out[(pol, integ)] = res
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figure", default=str(ROOT / "docs" / "waves_attenuation.png"))
    ap.add_argument("--workdir", default=None, help="keep the runs here (default: a temporary folder)")
    ap.add_argument("--json", default=None, help="also write every number to this JSON file")
    ap.add_argument("--quick", action="store_true", help="four frequencies, verlet only")
    args = ap.parse_args(argv)

    base = pathlib.Path(args.workdir or tempfile.mkdtemp(prefix="waves_figure_"))
    t0 = time.perf_counter()
    fractions = QUICK if args.quick else FRACTIONS
    integrators = ("verlet",) if args.quick else ("verlet", "heun")

    speeds = speeds_section(base)
    disp = dispersion_section(base, (1, 4, 8, 16, 24, 32, 40, 48, 56) if not args.quick else (4, 24))
    damped = damped_section(base, (2, 8, 16, 32, 48) if not args.quick else (8,))
    att = attenuation_section(base, fractions, integrators)

    W.attenuation_figure(att[("L", "verlet")], args.figure, eta0=1.0, pol="L", extra=att[("T", "verlet")])
    log(f"figure: {args.figure}")

    print("## Wave speeds\n")
    print(W.markdown_table(speeds, [
        ("method", "method", ""), ("pol", "pol", ""), ("c", "measured c", ".6f"),
        ("c_theory", "c_L or c_T", ".6f"), ("err", "error vs c", "+.2e"),
        ("lattice", "exact lattice", ".6f"), ("err_lattice", "error vs lattice", "+.2e")]))
    print("\n## Standing waves, eta0 = 0 (ny = 64, dt = 0.02, verlet)\n")
    print(W.markdown_table(disp, [
        ("pol", "pol", ""), ("n", "n", "d"), ("k", "k [1/a]", ".4f"), ("omega", "measured omega", ".6f"),
        ("omega_lattice", "exact branch", ".6f"), ("err", "error", "+.1e"),
        ("err_verlet", "error vs Verlet-exact", "+.1e"), ("err_w2", "w^2 inferred error", "+.1e"),
        ("omega_continuum", "c k", ".4f")]))
    print("\n## Damped standing waves, eta0 = 1 (ny = 64, dt = 0.01)\n")
    print(W.markdown_table(damped, [
        ("pol", "pol", ""), ("n", "n", "d"), ("k", "k", ".4f"), ("integrator", "integrator", ""),
        ("decay", "decay -Re s", ".6f"), ("decay_theory", "theory", ".6f"), ("err_decay", "error", "+.1e"),
        ("err_decay_dt", "error vs dt-exact", "+.1e"), ("omega", "Im s", ".6f"),
        ("omega_theory", "theory", ".6f"), ("decay2", "2nd root -Re s", ".5f"),
        ("decay2_theory", "theory", ".5f")]))
    for (pol, integ), res in att.items():
        print(f"\n## Driven waves, pol {pol}, eta0 = 1, {integ}\n")
        print(W.markdown_table([r.row() for r in res], [
            ("omega/omega_max", "w/w_max", ".2f"), ("omega", "omega", ".4f"), ("dt", "dt", ".5f"),
            ("ny", "ny", "d"), ("alpha", "alpha measured", ".6f"), ("alpha_lattice", "alpha lattice", ".6f"),
            ("err_lattice", "error", "+.1e"), ("err_lattice_dt", "error vs dt-exact", "+.1e"),
            ("alpha_continuum", "alpha continuum", ".6f"), ("err_continuum", "meas/cont - 1", "+.3f"),
            ("re_k", "Re k measured", ".6f"), ("re_k_lattice", "Re k lattice", ".6f"),
            ("err_re_k_lattice", "error", "+.1e"), ("re_k_continuum", "Re k continuum", ".6f"),
            ("residual", "fit residual", ".0e"), ("steady", "window change", ".0e")]))
    print(f"\nwall time {time.perf_counter() - t0:.0f} s", file=sys.stderr)

    if args.json:
        blob = {"speeds": speeds, "dispersion": disp, "damped": damped,
                "driven": {f"{p}_{i}": [r.row() for r in res] for (p, i), res in att.items()}}
        pathlib.Path(args.json).write_text(json.dumps(blob, indent=1, default=float))


if __name__ == "__main__":
    main()
