"""The moving window against the full strip: accuracy, the shortest window, long
cracks and the cost per unit of crack advance.  Writes ``benchmarks/WINDOW.md`` and
``benchmarks/window_*.png`` from three sweeps (``benchmarks/sweeps/window_*.toml``),
which it runs first (resumable: a rerun only draws):

* ``window_accuracy``: W = 50, eta0 = 0.5, 1, 2, strain 0.035 and 0.04, the full
  strip (L = 560) and windows of 64, 96, 128 and 192 a, advance 500 a;
* ``window_width``: eta0 = 1, Delta 1.84, W = 25 and 100, full strips and windows of
  1.5 to 4.5 W_phys;
* ``window_long``: W = 50, eta0 = 1, strain 0.035: the window of 3 W_phys + 40 a for
  1 000, 3 000 and 10 000 a, and full strips for 1 000, 2 750 and 3 000 a.

Run:  python benchmarks/window.py [--plot-only] [-o runs/bench-window]
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from viscocrack.analysis import theory
from viscocrack.analysis.files import atomic_savefig, write_json
from viscocrack.analysis.readers import read_events
from viscocrack.analysis.tips import tip_history
from viscocrack.analysis.velocity import tip_velocity
from viscocrack.workflows.sweep import read_table, run_sweep

HERE = pathlib.Path(__file__).resolve().parent
SWEEPS = ("window_accuracy", "window_width", "window_long")
CR = theory.wave_speed_R()


def profile(folder: pathlib.Path, step: float = 25.0):
    """The tip velocity [c_R] averaged over bins of ``step`` a of the crack's path."""
    t, s = tip_history(read_events(folder / "events.txt"))
    p = tip_velocity(t, s)
    edges = np.arange(0.0, float(p.s.max()) + step, step)
    mid, v = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (p.s >= a) & (p.s < b)
        if sel.any():
            mid.append(0.5 * (a + b))
            v.append(float(p.v[sel].mean()) / CR)
    return np.array(mid), np.array(v)


def accuracy_rows(t: dict, out: pathlib.Path) -> list[dict]:
    rows = []
    for key in sorted({(int(w), float(e), float(s)) for w, e, s in
                       zip(t["W"], t["eta0"], t["strain"])}):
        W, eta0, strain = key
        sel = (t["W"] == W) & (t["eta0"] == eta0) & (t["strain"] == strain) & \
              (t["status"] == "finished")
        full = sel & (t["window"] == 0)
        if not full.any():
            continue
        vf = float(t["terminal_velocity_cR"][full][0])
        fi = int(np.flatnonzero(full)[0])
        mid_f, vp_f = profile(out / t["dir"][fi])
        width = float(theory.strip_width(W))
        for i in np.flatnonzero(sel & (t["window"] > 0)):
            mid, vp = profile(out / t["dir"][i])
            n = min(len(vp), len(vp_f))
            rows.append({"W": W, "eta0": eta0, "strain": strain, "delta": float(t["delta"][i]),
                         "window": float(t["window"][i]), "window_widths": float(t["window"][i]) / width,
                         "v_full": vf, "v_window": float(t["terminal_velocity_cR"][i]),
                         "rel": float(t["terminal_velocity_cR"][i]) / vf - 1.0,
                         "profile_max_dev": float(np.max(np.abs(vp[1:n] - vp_f[1:n]))) if n > 1 else None,
                         "wall_window": float(t["wall_time_s"][i]),
                         "wall_full": float(t["wall_time_s"][fi]),
                         "residual": float(t["energy_balance_residual"][i])})
    return rows


def long_rows(t: dict) -> list[dict]:
    rows = []
    for i in np.flatnonzero(t["status"] == "finished"):
        adv = float(t["advance"][i])
        steps = float(t["steps"][i])
        # a windowed run holds the window's rows, not the strip length L it was given
        L = int(round(float(t["window"][i]))) if float(t["window"][i]) > 0 else int(t["L"][i])
        n_atoms = int(t["W"][i]) * L
        rows.append({"advance": adv, "window": float(t["window"][i]), "L": L,
                     "atoms": n_atoms, "atom_steps_per_a": n_atoms * steps / adv,
                     "wall_per_a": float(t["wall_time_s"][i]) / adv,
                     "v": float(t["terminal_velocity_cR"][i]),
                     "residual": float(t["energy_balance_residual"][i]), "dir": str(t["dir"][i])})
    return sorted(rows, key=lambda r: (r["window"] == 0, r["advance"]))


def plot(acc: list[dict], long: list[dict], out: pathlib.Path, path: pathlib.Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    ax = axes[0]
    for n, key in enumerate(sorted({(r["W"], r["eta0"], r["strain"]) for r in acc})):
        rs = sorted([r for r in acc if (r["W"], r["eta0"], r["strain"]) == key],
                    key=lambda r: r["window_widths"])
        ax.plot([r["window_widths"] for r in rs], [100 * r["rel"] for r in rs], "o-", ms=3,
                label=f"W {key[0]}, eta0 {key[1]:g}, eps {key[2]:g}")
    ax.axhspan(-0.5, 0.5, color="0.9")
    ax.set_xlabel("window / W_phys")
    ax.set_ylabel("terminal velocity, window - full [%]")
    ax.legend(fontsize=6)
    ax = axes[1]
    win = [r for r in long if r["window"] > 0]
    if win:
        r = max(win, key=lambda r: r["advance"])
        mid, v = profile(out / r["dir"], step=100.0)
        ax.plot(mid, v, lw=1)
        ax.set_title(f"window {r['window']:g} a, {r['advance']:g} a of crack", fontsize=9)
    ax.set_xlabel("tip position y / a")
    ax.set_ylabel("v / c_R (100 a bins)")
    ax = axes[2]
    for kind, sel, mk in (("window", [r for r in long if r["window"] > 0], "o-"),
                          ("full strip", [r for r in long if r["window"] == 0], "s-")):
        if sel:
            ax.loglog([r["advance"] for r in sel], [r["atom_steps_per_a"] for r in sel], mk,
                      label=kind)
    ax.set_xlabel("crack advance [a]")
    ax.set_ylabel("atom-steps per a of advance")
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)


def markdown(acc, long) -> str:
    lines = ["# The moving window against the full strip", "",
             "Generated by `benchmarks/window.py` from the sweeps `benchmarks/sweeps/window_*.toml`.",
             "Terminal velocities from the same estimator on both (the steady window of "
             "analysis/velocity.py); `profile` is the largest difference of the 25 a-binned tip "
             "velocity along the path, in c_R.", "",
             "## Accuracy", "",
             "| W | eta0 | strain | Delta | window [a] | window / W_phys | v full [c_R] | v window | "
             "difference | profile | residual | wall window / full |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in acc:
        lines.append(f"| {r['W']} | {r['eta0']:g} | {r['strain']:g} | {r['delta']:.2f} | "
                     f"{r['window']:g} | {r['window_widths']:.2f} | {r['v_full']:.5f} | "
                     f"{r['v_window']:.5f} | {100 * r['rel']:+.3f} % | "
                     f"{r['profile_max_dev'] if r['profile_max_dev'] is None else round(r['profile_max_dev'], 4)} | "
                     f"{r['residual']:.1e} | {r['wall_window'] / r['wall_full']:.2f} |")
    lines += ["", "## Long cracks and the cost per unit of advance", "",
              "| advance [a] | window [a] | rows | atoms | atom-steps per a | wall s per a | "
              "v [c_R] | residual |", "|---|---|---|---|---|---|---|---|"]
    for r in long:
        lines.append(f"| {r['advance']:g} | {r['window'] or 'full'} | {r['L']} | {r['atoms']} | "
                     f"{r['atom_steps_per_a']:.3g} | {r['wall_per_a']:.3g} | {r['v']:.5f} | "
                     f"{r['residual']:.1e} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", default="runs/bench-window")
    ap.add_argument("--plot-only", action="store_true")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.output)
    tables = {}
    for name in SWEEPS:
        if not args.plot_only:
            run_sweep(HERE / "sweeps" / f"{name}.toml", output=out / name)
        if (out / name / "table.h5").is_file():
            tables[name] = read_table(out / name)
    acc = []
    for name in ("window_accuracy", "window_width"):
        if name in tables:
            acc += accuracy_rows(tables[name], out / name)
    long = long_rows(tables["window_long"]) if "window_long" in tables else []
    write_json(HERE / "window.json", {"accuracy": acc, "long": long})
    (HERE / "WINDOW.md").write_text(markdown(acc, long))
    plot(acc, long, out / "window_long", HERE / "window.png")
    print(f"WINDOW.md, window.json and window.png in {HERE}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
