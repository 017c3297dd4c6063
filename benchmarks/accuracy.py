"""Accuracy against cost of the integrators (velocity Verlet = fix nve, predicted Verlet =
fix nve/2d predict yes, Heun = fix heun).

For fixed physical questions, the error against wall time and force evaluations over
a range of dt, for both integrators:

* ``crack``: the terminal velocity of the default crack (50 x 275, eta0 = 1, strain
  0.035); error against a reference run at a small dt.
* ``drift``: the energy error of an undamped periodic lattice (eta0 = 0) after a
  fixed time: velocity Verlet oscillates with an O(dt^2) amplitude, Heun grows by
  1 + (w dt)^4/4 per step.
* ``wave``: the attenuation of a damped plane wave, if ``viscocrack.workflows.waves``
  provides ``attenuation_error(integrator, dt)``.

Writes ``benchmarks/ACCURACY.md`` (tables and the conclusion) and
``benchmarks/accuracy_<question>.png`` (error against wall time, one line per
integrator, points labelled by dt).  Run:  python benchmarks/accuracy.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent


def crack_question(quick: bool) -> list[dict]:
    from viscocrack.workflows.run import run_crack
    from viscocrack.workflows.params import CrackParams

    L = 120 if quick else 275
    # breaking at the step, as Heun has no other (the crossing: accuracy_cost.py)
    base = dict(W=50, L=L, dump_every=0, tmax=2000.0, substep=False)
    grid = {"verlet": [0.2, 0.1, 0.05, 0.025], "heun": [0.2, 0.1, 0.05, 0.025]}
    ref_dt = 0.01 if quick else 0.005
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        ref = run_crack(CrackParams(dt=ref_dt, **base), pathlib.Path(tmp) / "ref", progress=False)
        v_ref = ref["terminal_velocity_cR"]
        for integ, dts in grid.items():
            for dt in dts:
                s = run_crack(CrackParams(dt=dt, integrator=integ, **base),
                              pathlib.Path(tmp) / f"{integ}-{dt}", progress=False)
                evals = (2 if integ == "heun" else 1) * s["steps"]
                rows.append({"integrator": integ, "dt": dt, "value": s["terminal_velocity_cR"],
                             "energy_residual": s["energy_balance_residual"],
                             "stat_err": s["terminal_velocity_err_cR"],
                             "error": abs(s["terminal_velocity_cR"] - v_ref),
                             "wall_s": s["wall_time_s"], "force_evals": evals,
                             "reference": v_ref, "ref_dt": ref_dt})
                print(rows[-1], flush=True)
    return rows


def drift_question(quick: bool) -> list[dict]:
    from viscocrack.workflows import open_lammps
    from viscocrack.workflows.datafile import write_periodic_data
    from viscocrack.workflows.periodic import build_periodic

    t_end = 100.0 if quick else 400.0
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        data = write_periodic_data(build_periodic(60, 60), pathlib.Path(tmp) / "lat.data")
        for integ in ("verlet", "heun"):
            for dt in (0.2, 0.1, 0.05, 0.025):
                lmp = open_lammps()
                for c in ("units lj", "dimension 2", "atom_style bond", "boundary p p p",
                          "special_bonds lj/coul 1 1 1", "comm_modify vel yes",
                          f"read_data {data}", "bond_style kelvin/break break off",
                          "bond_coeff 1 1.0 1.0 0.0 0.1",
                          "velocity all create 1e-3 4928 dist gaussian mom yes rot no loop geom",
                          "fix int all heun" if integ == "heun" else "fix int all nve",
                          "fix 2d all enforce2d", "thermo_style custom step etotal",
                          "thermo_modify norm no", f"timestep {dt}", "run 0 post no"):
                    lmp.command(c)
                e0 = lmp.get_thermo("etotal")
                n = int(round(t_end / dt))
                t0 = time.perf_counter()
                errs = []
                try:
                    for _ in range(20):
                        lmp.command(f"run {n // 20} pre no post no")
                        errs.append(abs(lmp.get_thermo("etotal") - e0) / e0)
                except Exception:  # blew up: atoms flew past the ghost cutoff
                    errs.append(float("inf"))
                wall = time.perf_counter() - t0
                lmp.close()
                rows.append({"integrator": integ, "dt": dt, "error": max(errs), "wall_s": wall,
                             "force_evals": (2 if integ == "heun" else 1) * n})
                print(rows[-1], flush=True)
    return rows


def wave_question(quick: bool) -> list[dict]:
    try:
        from viscocrack.workflows.waves import attenuation_error
    except ImportError:
        return []
    from viscocrack.analysis.stability import dt_crit_closed_form

    rows = []
    for integ in ("verlet", "verlet_predict", "heun"):
        # the driven wave has eta0 = 1: predicted Verlet's limit is 0.1602
        for dt in [d for d in (0.2, 0.1, 0.05, 0.025) if d < dt_crit_closed_form(integ, 1.0)]:
            t0 = time.perf_counter()
            err, evals = attenuation_error(integ, dt)
            rows.append({"integrator": integ, "dt": dt, "error": err,
                         "wall_s": time.perf_counter() - t0, "force_evals": evals})
            print(rows[-1], flush=True)
    return rows


def chart(rows: list[dict], question: str, ylabel: str) -> pathlib.Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for integ, style in (("verlet", "o-"), ("verlet_predict", "v-."), ("heun", "s--")):
        sel = [r for r in rows if r["integrator"] == integ and 0 < r["error"] < float("inf")]
        if not sel:
            continue
        for ax, key in zip(axes, ("wall_s", "force_evals")):
            ax.loglog([r[key] for r in sel], [r["error"] for r in sel], style, label=integ)
            for r in sel:
                ax.annotate(f"{r['dt']:g}", (r[key], r["error"]), fontsize=7,
                            textcoords="offset points", xytext=(3, 3))
    axes[0].set_xlabel("wall time [s]")
    axes[1].set_xlabel("force evaluations")
    for ax in axes:
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=8)
        ax.grid(True, which="both", lw=0.3)
    fig.suptitle(f"accuracy against cost: {question} (labels: dt)", fontsize=10)
    fig.tight_layout()
    path = HERE / f"accuracy_{question}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def table(rows: list[dict]) -> str:
    out = ["| integrator | dt | error | wall [s] | force evaluations |", "|---|---|---|---|---|"]
    for r in rows:
        err = "blew up" if r["error"] == float("inf") else f"{r['error']:.3g}"
        out.append(f"| {r['integrator']} | {r['dt']:g} | {err} | {r['wall_s']:.2f} | "
                   f"{r['force_evals']} |")
    return "\n".join(out)


def cheapest(rows: list[dict], tol: float) -> dict | None:
    ok = [r for r in rows if r["error"] <= tol]
    return min(ok, key=lambda r: r["wall_s"]) if ok else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller scenes (minutes, not tens)")
    ap.add_argument("--questions", default="crack,drift,wave")
    args = ap.parse_args(argv)
    # questions not rerun keep their last results
    old = HERE / "accuracy.json"
    results = json.loads(old.read_text()) if old.is_file() else {}
    labels = {"crack": ("|v - v_ref| / c_R", 0.005), "drift": ("max |E - E0| / E0", 1e-3),
              "wave": ("relative error of alpha", 0.02)}
    funcs = {"crack": crack_question, "drift": drift_question, "wave": wave_question}
    for q in args.questions.split(","):
        results[q] = funcs[q](args.quick)
    (HERE / "accuracy.json").write_text(json.dumps(results, indent=1) + "\n")
    lines = ["# Accuracy against cost: velocity Verlet (fix nve), predicted Verlet (fix nve/2d "
             "predict yes, the wave) and Heun (fix heun)", "",
             "Made by `python benchmarks/accuracy.py" + (" --quick" if args.quick else "") + "`; "
             "wall times are of one run each on this machine (shared; compare within a table). "
             "These runs break bonds at the step; breaking at the crossing (the default since "
             "issue 16) and Richardson in dt are in ACCURACY_COST.md.", ""]
    for q, rows in results.items():
        if not rows:
            lines += [f"## {q}", "", "not measured (no implementation available)", ""]
            continue
        ylabel, tol = labels[q]
        chart(rows, q, ylabel)
        best = cheapest(rows, tol)
        lines += [f"## {q}", "", f"![{q}](accuracy_{q}.png)", "", table(rows), ""]
        if q == "crack":
            lines += [f"Reference: verlet at dt = {rows[0]['ref_dt']}, v = {rows[0]['reference']:.4f} c_R; "
                      f"the statistical error of one measurement is about {np.median([r['stat_err'] for r in rows]):.3f} c_R.", ""]
        lines += [f"Cheapest run with error <= {tol:g}: " +
                  (f"**{best['integrator']} at dt = {best['dt']:g}** ({best['wall_s']:.1f} s)" if best else "none"), ""]
        if q == "crack":
            lines += ["Energy books of the same runs (residual relative to the energy released):", "",
                      "| integrator | dt | energy residual |", "|---|---|---|"]
            lines += [f"| {r['integrator']} | {r['dt']:g} | {r['energy_residual']:.2g} |" for r in rows]
            both = [r for r in rows if r["error"] <= tol and r["energy_residual"] <= 1e-3]
            pick = min(both, key=lambda r: r["force_evals"]) if both else None
            lines += ["", "Conclusion (among these step-breaking runs; the CLI default since issue 16 "
                      "is predicted Verlet breaking at the crossing, ACCURACY_COST.md): the "
                      "cheapest run whose terminal velocity is within "
                      f"{tol:g} c_R of the reference and whose energy books close to 1e-3 is " +
                      (f"**{pick['integrator']} at dt = {pick['dt']:g}**." if pick else "none of these."), ""]
    (HERE / "ACCURACY.md").write_text("\n".join(lines) + "\n")
    print((HERE / "ACCURACY.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
