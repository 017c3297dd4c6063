"""Energy budget of a run: where the elastic energy released by the crack went.

Energy budget (:func:`energy_budget`)
-------------------------------------
From the thermo columns of ``inputs/in.crack.lmp`` (``thermo_modify norm no``:
totals, not per atom; :data:`viscocrack.analysis.columns.THERMO`)::

    KinEng    kinetic energy E_kin
    E_bond    elastic (spring) energy of the intact bonds E_el
    c_kb[1]   energy dissipated by the dashpots Q (the heat)
    c_kb[2]   energy carried away by broken bonds E_br
    c_kb[3]   number of broken bonds
    v_wnoise  work of the random force of fix kelvin/noise W_noise (0 without noise)
    v_win     energy brought in with material a moving window added E_in (0 without)
    v_wout    mechanical energy taken out with material it dropped E_out (0 without)

Grip work: the deck holds the grips fixed (the grip atoms are not integrated
and have zero velocity), so they do no work: ``W_grip = 0``. For a deck that
moves them, pass the accumulated work (a thermo column name or an array), or
estimate it from the dump with :class:`GripWork`.

With ``total = E_kin + E_el + Q + E_br + E_out - E_in - W_grip - W_noise``, the
books close when ``total(t) = total(0)``. The energy *released* by time t is

    released(t) = E_el(0) + E_kin(0) + E_in(t) - E_el(t) - E_out(t) + W_grip(t) + W_noise(t)

(elastic energy given up, plus the initial kinetic energy, the energy brought in and
the external work, less what was taken out); at balance it equals ``E_kin(t) + Q(t) +
E_br(t)``, so the budget shows where the released energy went. The residual is
``(total(t) - total(0)) / max_t released(t)`` and ``residual_max`` its largest
magnitude: the one definition of the energy residual of the package (summary.json,
results.h5 ``/energy`` and the sweep tables all read it).

Examples
--------
>>> import numpy as np
>>> th = {"Time": np.array([0.0, 1.0]), "KinEng": np.array([0.0, 0.2]),
...       "E_bond": np.array([1.0, 0.5]), "c_kb[1]": np.array([0.0, 0.25]),
...       "c_kb[2]": np.array([0.0, 0.05])}
>>> b = energy_budget(th)
>>> float(b.released_max), float(b.residual_max)
(0.5, 0.0)

The heat map and the temperature rise are in :mod:`viscocrack.analysis.heat`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from .columns import THERMO
from .readers import bond_indices, read_thermo

__all__ = ["EnergyBudget", "GripWork", "energy_budget"]

# terms that enter the books with a sign, and may be absent from an older log
_OPTIONAL = ("noise_work", "window_in", "window_out")


@dataclass(frozen=True, eq=False)
class EnergyBudget:
    """Energy terms over time (energy units, K a^2 in lattice units); see the module.

    Attributes
    ----------
    time, step : numpy.ndarray
    kinetic, elastic, dissipated, broken, grip_work, noise_work : numpy.ndarray
    window_in, window_out : numpy.ndarray
        Energy brought in / taken out by a moving window (zeros without one).
    n_broken : numpy.ndarray
    total : numpy.ndarray
        kinetic + elastic + dissipated + broken + window_out - window_in - grip_work
        - noise_work.
    released : numpy.ndarray
        elastic(0) + kinetic(0) + window_in - elastic - window_out + grip_work
        + noise_work.
    residual : numpy.ndarray
        (total - total(0)) / max(released), dimensionless.
    residual_max : float
        max |residual| (NaN if nothing was released).
    released_max : float
    grips : str
        "fixed (no work)" or where the grip work came from.
    """

    time: np.ndarray
    step: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    dissipated: np.ndarray
    broken: np.ndarray
    n_broken: np.ndarray
    grip_work: np.ndarray
    noise_work: np.ndarray
    window_in: np.ndarray
    window_out: np.ndarray
    total: np.ndarray
    released: np.ndarray
    residual: np.ndarray
    residual_max: float
    released_max: float
    grips: str

    def fractions(self) -> dict:
        """Shares of the released energy at the last time: kinetic, dissipated, broken."""
        r = self.released[-1]
        if not r > 0:
            return {"kinetic": math.nan, "dissipated": math.nan, "broken": math.nan}
        return {"kinetic": float(self.kinetic[-1] / r),
                "dissipated": float(self.dissipated[-1] / r),
                "broken": float(self.broken[-1] / r)}

    def h5_group(self) -> dict:
        """The arrays of the /energy group (docs/results_schema.md)."""
        g = {k: np.asarray(getattr(self, k)) for k in (
            "time", "step", "kinetic", "elastic", "dissipated", "broken", "n_broken",
            "grip_work", "noise_work", "window_in", "window_out", "total", "released")}
        g["relative_residual"] = np.asarray(self.residual)
        g["attrs"] = {"residual": self.residual_max, "released_max": self.released_max,
                      "grips": self.grips,
                      "balance": "kinetic + elastic + dissipated + broken + window_out "
                                 "- window_in - grip_work - noise_work = const",
                      "released": "elastic(0) + kinetic(0) + window_in - elastic - window_out "
                                  "+ grip_work + noise_work"}
        return g


def energy_budget(thermo, *, grip_work=None, dt: float | None = None) -> EnergyBudget:
    """Energy budget over time from the thermo output of a crack run.

    Parameters
    ----------
    thermo : dict or path
        :func:`~viscocrack.analysis.readers.read_thermo` output, or the log file.
        Needs ``KinEng``, ``E_bond``, ``c_kb[1]``, ``c_kb[2]`` and ``Time`` (or
        ``Step`` and ``dt``); ``c_kb[3]``, ``v_wnoise`` (work of the noise
        force), ``v_win`` and ``v_wout`` (moving window) are optional (0 if absent). A row repeated at the
        meeting step of two ``run`` commands is kept once.
    grip_work : None, str or array_like
        None: fixed grips, no work. A thermo column name holding the
        accumulated work done on the system by the grips, or an array of it
        (one value per thermo row, energy units).
    dt : float, optional
        Time step, if the thermo has no ``Time`` column.

    Returns
    -------
    EnergyBudget

    Raises
    ------
    ValueError
        A needed column is missing (the message lists what is there).
    """
    if not isinstance(thermo, dict):
        thermo = read_thermo(thermo)
    need = [THERMO[k] for k in ("kinetic", "elastic", "dissipated", "broken")]
    missing = [c for c in need if c not in thermo]
    if missing:
        raise ValueError(
            f"energy_budget: thermo columns {missing} are missing (have {sorted(thermo)}); "
            "need thermo_style custom ... ke ebond c_kb[1] c_kb[2] with compute kb all "
            "kelvin/break and thermo_modify norm no")
    n = len(thermo[need[0]])
    if "Step" in thermo:
        step = np.asarray(thermo["Step"])
        keep = np.r_[True, step[1:] != step[:-1]] if n else np.zeros(0, bool)
    else:
        step = np.full(n, -1)
        keep = np.ones(n, bool)
    if "Time" in thermo:
        time = np.asarray(thermo["Time"], float)
    elif "Step" in thermo and dt is not None:
        time = np.asarray(thermo["Step"], float) * float(dt)
    else:
        raise ValueError("energy_budget: the thermo has no 'Time' column; pass dt= (and "
                         "have a 'Step' column)")
    col = {k: np.asarray(thermo[c], float)[keep] for k, c in THERMO.items()
           if c in thermo and k not in ("time", "step")}
    time, step = time[keep], np.asarray(step)[keep]
    if len(time) == 0:
        raise ValueError("energy_budget: the thermo has no rows")
    if grip_work is None:
        work = np.zeros(len(time))
        grips = "fixed (no work): the deck does not integrate the grip atoms"
    elif isinstance(grip_work, str):
        if grip_work not in thermo:
            raise ValueError(f"energy_budget: grip_work column {grip_work!r} is not in the "
                             f"thermo (have {sorted(thermo)})")
        work = np.asarray(thermo[grip_work], float)[keep]
        grips = f"moving: thermo column {grip_work}"
    else:
        work = np.asarray(grip_work, float).reshape(-1)
        if work.size == keep.size:
            work = work[keep]
        if work.size != len(time):
            raise ValueError(f"energy_budget: grip_work has {work.size} values, need one per "
                             f"thermo row ({len(time)})")
        grips = "moving: work given"
    ke, pe, q, br = col["kinetic"], col["elastic"], col["dissipated"], col["broken"]
    nb = col.get("n_broken", np.full(len(time), np.nan))
    noise, w_in, w_out = (col.get(k, np.zeros(len(time))) for k in _OPTIONAL)
    total = ke + pe + q + br + w_out - w_in - work - noise
    released = pe[0] + ke[0] + w_in - pe - w_out + work + noise
    rmax = float(np.max(released))
    if rmax > 0:
        residual = (total - total[0]) / rmax
        resid_max = float(np.max(np.abs(residual)))
    else:
        residual = np.full(len(time), np.nan)
        resid_max = math.nan
    return EnergyBudget(time=time, step=step, kinetic=ke, elastic=pe, dissipated=q, broken=br,
                        n_broken=nb, grip_work=work, noise_work=noise, window_in=w_in,
                        window_out=w_out, total=total,
                        released=released,
                        residual=residual, residual_max=resid_max, released_max=rmax,
                        grips=grips)


class GripWork(AnalysisBase):
    """Work done by the grips, estimated from the dumped frames.

    ``W(t_k) = sum_{l<k} (F_l + F_{l+1})/2 . (x_{l+1} - x_l)`` over the grip
    atoms (trapezoid rule between dump frames), with the force of the grip on
    the system ``F = -(force of the bonds on the grip atoms)``, spring
    ``K (r - r0)`` and dashpot ``eta0 n.(v_i - v_j)`` from the dumped positions
    and velocities. Its error is second order in the dump interval; dump often.

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From ``readers.universe(data, dump, dt=...)``.
    events : Events, optional
        Broken bonds (removed from the step of their event).
    grip_types : tuple of int
        Atom types of the grips.
    K, r0, eta0 : float
        Bond coefficients.
    tol : float
        Grips that move less than this (length units) over the run are fixed:
        the work is exactly 0.

    Attributes
    ----------
    results.time, results.work : numpy.ndarray
        Frame times and accumulated grip work (energy units), after :meth:`run`.
    results.moved : bool
        Whether the grips moved (else work is identically 0).
    """

    def __init__(self, universe, *, events=None, grip_types=(2, 3), K: float = 1.0,
                 r0: float = 1.0, eta0: float = 0.0, tol: float = 1e-9, **kwargs):
        super().__init__(universe.trajectory, **kwargs)
        self._u = universe
        try:
            types = np.asarray(universe.atoms.types, dtype=np.int64)
        except (TypeError, ValueError):
            raise ValueError("GripWork: atom types are not integers") from None
        self._grip = np.isin(types, grip_types)
        if not self._grip.any():
            raise ValueError(f"GripWork: no atoms of types {grip_types}")
        self._events, self._K, self._r0, self._eta0, self._tol = events, K, r0, eta0, tol

    def _prepare(self):
        u = self._u
        self._bonds = bond_indices(u)
        brk = np.full(len(self._bonds), np.iinfo(np.int64).max)
        ev = self._events
        if ev is not None and len(ev):
            ids = np.asarray(u.atoms.ids, dtype=np.int64)
            idx = {int(k): i for i, k in enumerate(ids)}
            key = {(int(p), int(q)): b for b, (p, q) in enumerate(np.sort(self._bonds, axis=1))}
            for s, i1, i2 in zip(ev.step, ev.id1, ev.id2):
                p, q = idx.get(int(i1)), idx.get(int(i2))
                if p is None or q is None:
                    continue
                b = key.get((min(p, q), max(p, q)))
                if b is not None:
                    brk[b] = min(brk[b], s)
        self._broken_at = brk
        self._times, self._pos, self._force = [], [], []

    def _single_frame(self):
        ts = self._ts
        x = np.asarray(ts.positions[:, :2], float)
        v = np.asarray(ts.velocities[:, :2], float) if ts.has_velocities else np.zeros_like(x)
        step = ts.data.get("step", None)
        intact = self._broken_at > (int(step) if step is not None else -1)
        bi, bj = self._bonds[intact, 0], self._bonds[intact, 1]
        d = x[bi] - x[bj]
        r = np.hypot(d[:, 0], d[:, 1])
        n = d / r[:, None]
        f = self._K * (r - self._r0) + self._eta0 * np.einsum("ij,ij->i", n, v[bi] - v[bj])
        # bond forces on the atoms: -f n on i, +f n on j (bincount: fast on large frames)
        F = np.column_stack([np.bincount(bj, weights=f * n[:, c], minlength=len(x))
                             - np.bincount(bi, weights=f * n[:, c], minlength=len(x))
                             for c in range(2)])
        self._times.append(float(ts.time))
        self._pos.append(x[self._grip])
        self._force.append(-F[self._grip])  # force of the grips on the system

    def _conclude(self):
        pos, force = np.array(self._pos), np.array(self._force)
        moved = bool(np.max(np.abs(pos - pos[0])) > self._tol) if len(pos) else False
        work = np.zeros(len(self._times))
        if moved:
            # the grip moves its atoms against the bonds: work on the system is
            # -F_bonds . dx = force . dx
            inc = np.einsum("kij,kij->k", 0.5 * (force[1:] + force[:-1]), pos[1:] - pos[:-1])
            work[1:] = np.cumsum(inc)
        self.results.time = np.array(self._times)
        self.results.work = work
        self.results.moved = moved
