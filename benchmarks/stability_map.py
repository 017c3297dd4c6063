"""Measured stability limits of velocity Verlet (fix nve) and Heun (fix heun) against the
amplification-matrix theory (analysis/stability.py, docs/stability.md).

For each eta0 in {0, 0.5, 1, 2, 7} and both integrators: a periodic 12 x 12 lattice
(kelvin/break, breaking off) starts from tiny thermal noise; a run is *unstable* if its
energy grows by 1e6 within the step budget.  It reports the runs at 0.9 and 1.1
dt_crit, the measured per-step energy growth at 1.1 dt_crit beside rho^2 of the theory,
and a measured dt_crit found by bisection on the stable/unstable verdict; Heun at
eta0 = 0 (unstable for every dt) is measured against |G|^2 = 1 + (w dt)^4/4.

Writes benchmarks/STABILITY.md and benchmarks/stability_dt_crit.png.
Run: python benchmarks/stability_map.py
"""

from __future__ import annotations

import pathlib
import tempfile

import numpy as np

from viscocrack.workflows import open_lammps, stability
from viscocrack.workflows.periodic import build_periodic
from viscocrack.workflows.datafile import write_periodic_data

HERE = pathlib.Path(__file__).resolve().parent
ETA0S = (0.0, 0.5, 1.0, 2.0, 7.0)


def energies(data, integrator, eta0, dt, nmax=3000, T=1e-40, stop=1e30):
    """Total energy per step until it grows by ``stop`` or nmax steps."""
    lmp = open_lammps()
    for c in ("units lj", "dimension 2", "atom_style bond", "boundary p p p",
              "special_bonds lj/coul 1 1 1", "comm_modify vel yes", f"read_data {data}",
              "bond_style kelvin/break break off", f"bond_coeff 1 1.0 1.0 {eta0} 0.1",
              f"velocity all create {T} 87287 dist gaussian mom yes rot no loop geom",
              "fix int all heun" if integrator == "heun" else "fix int all nve",
              "fix 2d all enforce2d", "thermo_style custom step etotal", "thermo_modify norm no",
              "thermo 1", f"timestep {dt}", "run 0 post no"):
        lmp.command(c)
    e = [lmp.get_thermo("etotal")]
    chunk = 1 if nmax <= 600 else 10
    while len(e) * chunk < nmax and e[-1] < stop * e[0]:
        try:
            lmp.command(f"run {chunk} pre no post no")
        except Exception:  # blew up past the ghost cutoff
            e.append(np.inf)
            break
        e.append(lmp.get_thermo("etotal"))
    lmp.close()
    return np.array(e), chunk


def heun_undamped_growth(data, dt, n=400):
    """Energy growth per step of the top mode (w_max = sqrt(6): neighbouring columns
    moving against each other along x) under Heun at eta0 = 0."""
    lmp = open_lammps()
    for c in ("units lj", "dimension 2", "atom_style bond", "boundary p p p",
              "special_bonds lj/coul 1 1 1", "comm_modify vel yes", f"read_data {data}",
              "bond_style kelvin/break break off", "bond_coeff 1 1.0 1.0 0.0 0.1",
              "variable col atom floor(x/(sqrt(3)/2)+0.5)",
              "variable dx atom 1e-3*(1-2*(v_col%2))",
              "displace_atoms all move v_dx 0 0",
              "fix int all heun", "fix 2d all enforce2d", "thermo_style custom step etotal",
              "thermo_modify norm no", f"timestep {dt}", "run 0 post no"):
        lmp.command(c)
    e0 = lmp.get_thermo("etotal")
    lmp.command(f"run {n} pre no post no")
    e1 = lmp.get_thermo("etotal")
    lmp.close()
    return (e1 / e0) ** (1.0 / n)


def unstable(data, integrator, eta0, dt):
    e, _ = energies(data, integrator, eta0, dt, nmax=4000, T=1e-20, stop=1e8)
    return e[-1] > 1e6 * e[0]


def growth(data, integrator, eta0, dt):
    e, chunk = energies(data, integrator, eta0, dt, nmax=600)
    late = np.log(e[len(e) // 2:])
    return float(np.exp(np.polyfit(chunk * np.arange(len(late)), late, 1)[0]))


def measured_dt_crit(data, integrator, eta0, guess):
    lo, hi = 0.8 * guess, 1.2 * guess
    while unstable(data, integrator, eta0, lo):
        lo *= 0.8
    while not unstable(data, integrator, eta0, hi):
        hi *= 1.2
    for _ in range(8):
        mid = 0.5 * (lo + hi)
        if unstable(data, integrator, eta0, mid):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


def main() -> int:
    rows, heun0 = [], []
    with tempfile.TemporaryDirectory() as tmp:
        data = write_periodic_data(build_periodic(12, 12), pathlib.Path(tmp) / "lat.data")
        for integ in ("verlet", "heun"):
            for eta0 in ETA0S:
                dtc = stability.dt_crit_closed_form(integ, eta0)
                if dtc == 0.0:  # Heun, undamped: every dt is unstable
                    for dt in (0.05, 0.1, 0.2):
                        g = heun_undamped_growth(data, dt)
                        heun0.append((dt, g, 1 + (np.sqrt(6) * dt) ** 4 / 4))
                    continue
                st09 = not unstable(data, integ, eta0, 0.9 * dtc)
                un11 = unstable(data, integ, eta0, 1.1 * dtc)
                g = growth(data, integ, eta0, 1.1 * dtc)
                rho = stability.max_spectral_radius(integ, 1.1 * dtc, eta0)
                dtm, err = measured_dt_crit(data, integ, eta0, dtc)
                rows.append(dict(integrator=integ, eta0=eta0, dt_crit=dtc, measured=dtm, err=err,
                                 stable09=st09, unstable11=un11, growth=g, rho2=rho ** 2))
                print(rows[-1], flush=True)
    lines = ["# Stability limits: theory against LAMMPS", "",
             "Made by `python benchmarks/stability_map.py` (periodic 12 x 12 lattice, energy growth "
             "by 1e6 within 4000 steps counts as unstable).", "",
             "| integrator | eta0 | dt_crit theory | dt_crit measured | stable at 0.9 | unstable at 1.1 | "
             "growth/step at 1.1 measured | rho^2 theory |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['integrator']} | {r['eta0']:g} | {r['dt_crit']:.4f} | {r['measured']:.4f} "
                     f"+- {r['err']:.4f} | {'yes' if r['stable09'] else 'NO'} | "
                     f"{'yes' if r['unstable11'] else 'NO'} | {r['growth']:.4f} | {r['rho2']:.4f} |")
    lines += ["", "Heun at eta0 = 0 (no stable dt): energy growth per step of the top mode "
              "(w_max = sqrt(6), columns moving against each other)",
              "", "| dt | measured | 1 + (w_max dt)^4/4 |", "|---|---|---|"]
    lines += [f"| {dt:g} | {g:.6f} | {p:.6f} |" for dt, g, p in heun0]
    (HERE / "STABILITY.md").write_text("\n".join(lines) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    e = np.linspace(0, 7.5, 300)
    for integ, c in (("verlet", "C0"), ("heun", "C1")):
        ax.plot(e, [stability.dt_crit_closed_form(integ, x) for x in e], c, label=f"{integ} theory")
        sel = [r for r in rows if r["integrator"] == integ]
        ax.errorbar([r["eta0"] for r in sel], [r["measured"] for r in sel],
                    yerr=[r["err"] for r in sel], fmt="o", color=c, label=f"{integ} measured")
    ax.set_xlabel("eta0 / sqrt(K m)")
    ax.set_ylabel("dt_crit / sqrt(m/K)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("stability limit of the damped triangular lattice", fontsize=10)
    fig.tight_layout()
    fig.savefig(HERE / "stability_dt_crit.png", dpi=120)
    print((HERE / "STABILITY.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
