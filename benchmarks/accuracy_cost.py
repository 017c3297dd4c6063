"""The terminal velocity to 0.1 % for the cost of the default run: predicted dashpot
velocities (``verlet_predict``, second order) against velocity Verlet breaking at the
crossing (``substep yes``) and at the step (``substep no``), in the moving window, with
Richardson extrapolation in dt (issue 16, part 2).

Sweeps (resumable; a rerun only draws): ``benchmarks/sweeps/accuracy_dt.toml`` (step
breaking, dt = 0.2 ... 0.00625, advance 600 a), ``accuracy_cost.toml`` (step breaking,
dt = 0.1, 0.05, advance 100 ... 400 a), ``accuracy_substep.toml`` (crossing breaking,
dt = 0.1 ... 0.0125 at advance 400 a and dt = 0.1 ... 0.025 at 200 a) and
``accuracy_predict.toml`` (predicted Verlet, crossing breaking, dt = 0.1 ... 0.0125 at
advance 400 a and 0.1 ... 0.025 at 200 a) and ``accuracy_default.toml`` (the default run,
``viscocrack run``'s 50 x 275 strip, the three ways): the cost to beat.  Scene: W = 50,
eta0 = 1, strain 0.035, window 168 a.

The reference is the second-order Richardson limit ``(4 v(dt/2) - v(dt))/3`` of the two
finest predicted-Verlet runs; its uncertainty is the larger of its distance from the
next-coarser pair's limit and from the first-order limit ``2 v(dt/2) - v(dt)`` of the two
finest crossing runs of plain Verlet (an independent extrapolation).

Writes ``benchmarks/ACCURACY_COST.md`` and ``benchmarks/accuracy_cost.png``.
Run:  python benchmarks/accuracy_cost.py [--plot-only] [-o runs/bench-accuracy]
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from viscocrack.analysis.files import atomic_savefig, write_json
from viscocrack.workflows.sweep import read_table, run_sweep

HERE = pathlib.Path(__file__).resolve().parent
SWEEPS = ("accuracy_dt", "accuracy_cost", "accuracy_substep", "accuracy_predict",
          "accuracy_default")
TOL = 1e-3  # the target: 0.1 % of the converged terminal velocity


def _method(t: dict, i: int) -> str:
    if str(t["integrator"][i]) == "verlet_predict":
        return "predicted"
    return "crossing" if t["substep"][i] == 1 else "step"


def _rows(t: dict, sweep: str) -> list[dict]:
    rows = []
    for i in np.flatnonzero(t["status"] == "finished"):
        rows.append({"sweep": sweep, "method": _method(t, i),
                     "window": float(t["window"][i]), "dt": float(t["dt"][i]),
                     "advance": float(t["advance"][i]),
                     "v": float(t["terminal_velocity_cR"][i]),
                     "v_err": float(t["terminal_velocity_err_cR"][i]),
                     "wall": float(t["wall_time_s"][i]),
                     "residual": float(t["energy_balance_residual"][i])})
    return rows


def richardson(coarse: dict, fine: dict, order: int = 1) -> dict:
    """Extrapolation in dt of two runs at dt and dt/2 (same scene, advance) for an error of
    the given order: ``v = (2^p v(dt/2) - v(dt)) / (2^p - 1)``; the cost is both runs'."""
    if not np.isclose(coarse["dt"], 2 * fine["dt"]):
        raise ValueError(f"richardson needs dt and dt/2; got {coarse['dt']} and {fine['dt']}")
    g = 2.0 ** order
    return {**fine, "method": fine["method"] + " + Richardson", "dt": coarse["dt"],
            "v": (g * fine["v"] - coarse["v"]) / (g - 1.0),
            "v_err": float(np.hypot(g * fine["v_err"], coarse["v_err"]) / (g - 1.0)),
            "wall": coarse["wall"] + fine["wall"], "residual": max(coarse["residual"], fine["residual"]),
            "pair": (coarse["dt"], fine["dt"])}


#: the order of each method's dt error (benchmarks/ACCURACY_COST.md shows it)
ORDER = {"crossing": 1, "step": 1, "predicted": 2}


def analyse(out: pathlib.Path) -> dict:
    rows = []
    for s in SWEEPS:
        p = out / s / "table.h5"
        if p.is_file():
            rows += _rows(read_table(p), s)
    win = [r for r in rows if r["window"] > 0]

    def finest(method):
        sel = sorted([r for r in win if r["method"] == method and r["advance"] == 400.0],
                     key=lambda r: r["dt"])
        if len(sel) < 3:
            raise SystemExit(f"accuracy_cost: the {method} runs at advance 400 a are missing "
                             f"(found {len(sel)}); run without --plot-only")
        return sel

    pred, cross = finest("predicted"), finest("crossing")
    ref = richardson(pred[1], pred[0], order=2)
    ref_next = richardson(pred[2], pred[1], order=2)
    ref_cross = richardson(cross[1], cross[0], order=1)
    unc = max(abs(ref_next["v"] - ref["v"]), abs(ref_cross["v"] - ref["v"]))
    extra = []
    for adv in sorted({r["advance"] for r in win}):
        for m in ORDER:
            sel = {r["dt"]: r for r in win if r["method"] == m and r["advance"] == adv}
            for dt in sorted(sel):
                if 2 * dt in sel and dt >= 0.025:
                    extra.append(richardson(sel[2 * dt], sel[dt], order=ORDER[m]))
    for r in rows + extra:
        r["error"] = abs(r["v"] / ref["v"] - 1.0)
    default = [r for r in rows if r["sweep"] == "accuracy_default"]
    return {"reference": ref["v"], "reference_uncertainty": unc, "reference_pair": ref["pair"],
            "reference_crossing": ref_cross["v"], "rows": rows, "richardson": extra,
            "default": default}


def plot(res: dict, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9.4, 4.8))
    win = [r for r in res["rows"] if r["window"] > 0]
    styles = {"step": ("C0", "o"), "crossing": ("C1", "s"), "predicted": ("C2", "v"),
              "step + Richardson": ("C0", "^"), "crossing + Richardson": ("C3", "D"),
              "predicted + Richardson": ("C2", "P")}
    for m, (col, mk) in styles.items():
        sel = [r for r in win + res["richardson"] if r["method"] == m]
        if not sel:
            continue
        ax.loglog([r["wall"] for r in sel], [max(r["error"], 1e-6) for r in sel], mk, color=col,
                  mfc="none" if "Richardson" not in m else col, label=f"window, {m}")
        for r in sel:
            ax.annotate(f"{r['dt']:g}/{r['advance']:g}", (r["wall"], max(r["error"], 1e-6)),
                        fontsize=6, textcoords="offset points", xytext=(3, 2))
    for r in res["default"]:
        ax.axvline(r["wall"], color={"step": "k", "crossing": "0.5"}.get(r["method"], "C2"),
                   ls=":", lw=0.8)
        # its own estimator uncertainty (the short strip's fit) as the upper bar
        ax.errorbar(r["wall"], max(r["error"], 1e-6), yerr=[[0.0], [r["v_err"] / res["reference"]]],
                    fmt="kx", capsize=3, lw=0.8,
                    label=f"default run (50 x 275, dt {r['dt']:g}, {r['method']}) "
                          "+ its estimator uncertainty")
    ax.axhline(TOL, color="k", lw=0.8)
    ax.axhspan(1e-6, res["reference_uncertainty"] / res["reference"], color="0.9",
               label="reference uncertainty")
    ax.set_xlabel("wall time [s] (one core, shared machine)")
    ax.set_ylabel("|v / v_ref - 1|")
    ax.set_title(f"W 50, eta0 1, strain 0.035; v_ref = {res['reference']:.5f} c_R "
                 "(labels dt / advance)", fontsize=8)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)


def markdown(res: dict) -> str:
    ref, unc = res["reference"], res["reference_uncertainty"]
    lines = ["# The terminal velocity against its cost: predicted Verlet, breaking at the "
             "crossing", "",
             "Generated by `benchmarks/accuracy_cost.py` from `benchmarks/sweeps/accuracy_*.toml`.",
             "Methods: *step* and *crossing* are velocity Verlet (dashpots at the half-step "
             "velocity) breaking at the step and at the crossing; *predicted* is "
             "`integrator = verlet_predict` (fix nve/2d predict yes), breaking at the crossing. "
             "A Richardson row extrapolates two runs at dt and dt/2 with the method's order "
             "(1, 1 and 2).", "",
             f"Reference v_ref = {ref:.6f} c_R: the second-order Richardson limit of the "
             f"predicted runs at dt = {res['reference_pair'][0]:g} and "
             f"{res['reference_pair'][1]:g}; uncertainty {unc:.1e} c_R ({100 * unc / ref:.4f} %: "
             "its distance from the next-coarser pair's limit and from the first-order limit of "
             f"the two finest crossing runs, {res['reference_crossing']:.6f}). Each run's own "
             "estimator uncertainty (`terminal_velocity_err_cR`) is given beside it.", "",
             "![accuracy against cost](accuracy_cost.png)", "",
             "| method | window | dt | advance [a] | v [c_R] | estimator err | error | wall [s] | "
             "energy residual |", "|---|---|---|---|---|---|---|---|---|"]
    allrows = sorted(res["rows"] + res["richardson"],
                     key=lambda r: (r["window"] == 0, r["method"], r["advance"], -r["dt"]))
    for r in allrows:
        dt = f"{r['pair'][0]:g} + {r['pair'][1]:g}" if "pair" in r else f"{r['dt']:g}"
        lines.append(f"| {r['method']} | {r['window'] or 'full strip'} | {dt} | {r['advance']:g} | "
                     f"{r['v']:.6f} | {r['v_err']:.1e} | {100 * r['error']:.3f} % | {r['wall']:.1f} | "
                     f"{r['residual']:.1e} |")
    # a run counts only if its own estimator resolves the tolerance (the default run's
    # short strip does not: its terminal-velocity fit is uncertain to ~0.5 %)
    ok = [r for r in allrows if r["error"] <= TOL and r["residual"] <= 1e-3
          and r["v_err"] <= 0.5 * TOL * ref]
    best = min(ok, key=lambda r: r["wall"]) if ok else None
    # the default run before issue 16: velocity Verlet, breaking at the step
    default = [r for r in res["default"] if r["method"] == "step"]
    lines += [""]
    if best:
        lines.append(f"Cheapest within {100 * TOL:g} % with books to 1e-3: **{best['method']}, "
                     f"dt {best.get('pair', best['dt'])}, advance {best['advance']:g} a, "
                     f"{best['wall']:.1f} s**" +
                     (f" against {default[0]['wall']:.1f} s for the default run of the issue "
                      "(velocity Verlet breaking at the step, the full 50 x 275 strip; ratio "
                      f"{best['wall'] / default[0]['wall']:.2f})." if default else "."))
    else:
        lines.append(f"No run here is within {100 * TOL:g} % with its books closed to 1e-3.")
    lines += ["", "A run counts when its error is within the tolerance, its estimator uncertainty "
              "below half of it and its energy residual (for a Richardson pair: the larger of "
              "the two runs') within 1e-3. Wall times are of single runs on a shared machine, "
              "some from earlier days: compare them as rough costs (the steps of each run are in "
              "its table)."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", default="runs/bench-accuracy")
    ap.add_argument("--plot-only", action="store_true")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.output)
    if not args.plot_only:
        for s in SWEEPS:
            run_sweep(HERE / "sweeps" / f"{s}.toml", output=out / s, progress=True)
    res = analyse(out)
    write_json(HERE / "accuracy_cost.json", res)
    plot(res, HERE / "accuracy_cost.png")
    (HERE / "ACCURACY_COST.md").write_text(markdown(res))
    print((HERE / "ACCURACY_COST.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
