"""Where the dissipated energy went: the heat (dissipation) map of a run and the
temperature rise it means, in lattice units and for PMMA.

Heat map (:func:`heat_map`)
---------------------------
Per-atom accumulated dashpot heat ``Q_i`` (dump column ``c_kba[1]``: each bond
books half of its dissipated energy to each of its atoms) summed over square
bins of ``bin_size`` (energy per bin; ``density`` = per unit area), in the lab
frame and relative to the tip. Every atom of the frame falls in the lab grid,
so the map integrates to ``sum_i Q_i``, which is ``c_kb[1]`` of the same step.

Temperature rise (:func:`temperature_rise`, :func:`heating_estimate`)
----------------------------------------------------------------------
The heat stays where it is deposited while the tip passes (see the Peclet
number below), so the temperature rise of node i is adiabatic::

    Delta T_i = Q_i / C_node

* lattice units: ``C_node = 2 k_B`` (a 2D node: two kinetic and two potential
  quadratic degrees of freedom, classical equipartition; k_B = 1 in LAMMPS
  ``units lj``), so ``Delta T_i = Q_i / 2`` in units of ``K a^2 / k_B``, the
  temperature of ``compute temp`` and of the paper's noise section;
* kelvin for PMMA: ``C_node = m c_e`` with the node mass m and the specific
  heat c_e of Table I, ``Delta T_i = (Q_i / m) / c_e``. ``Q_i / m`` is an energy
  per mass, a velocity squared: in lattice units it converts with
  ``(c_T,PMMA / c_T,lattice)^2``, ``c_T,lattice = sqrt(3/8) a sqrt(K/m)``. So

      Delta T_i [K] = (Q_i / (K a^2)) (K a^2 / m) (c_T,PMMA / c_T,lattice)^2 / c_e
                    = (8/3) c_T,PMMA^2 / c_e * Q_i / (K a^2)        (m = 1)

  independent of the lattice spacing a and of the sheet thickness d. With the
  corrected mapping (physics-notes 5.3: ``m = (sqrt 3/2) rho a^2 d``, ``mu d =
  sqrt 3 K/4``) and with the paper's (``m = 3 rho a^2 d/8``, ``K = 8 c_T^2 m/(3a^2)``)
  alike, since K a^2/m = 8 c_T^2/3 in both. Default ``c_T,PMMA = sqrt(E / (2 (1 + nu)
  rho)) = 929 m/s`` from Table I's E, nu, rho (physics-notes 5.8; Table I's c_R =
  989 m/s would mean c_T = 1076 m/s and 1.34 times the Delta T); c_e = 0.28
  cal/(g K) = 1171.5 J/(kg K). The factor is 1966 K per unit of Q_i / (K a^2).

The paper's heating section balances diffusion and the dissipated power at a
tip of size a, ``kappa nabla^2 T ~ -(1/(rho c_e)) dE/dt``, i.e. a steady state.
It needs the heat to stay near the tip for the diffusion time ``a^2 / D``
(``D = kappa_th / (rho c_e) = 0.0140 cm^2/s``, physics-notes 5.7), but the tip
passes a node in ``a / v``: the Peclet number ``v a / D`` (with ``a = l_ch =
59.3 um``, the paper's node size) is ~10^4, so the steady estimate does not
apply and the adiabatic ``Delta T_i`` is the temperature rise (an upper bound:
diffusion later spreads it over ``sqrt(D t)``). :func:`heating_estimate` reports
both, the steady one with the paper's dissipation scale ``K^2 u_th^2 / eta0``
per node and unit time and with the measured per-node power.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import theory
from .columns import HEAT_COLUMN
from .tips import tip_history

__all__ = ["HeatMap", "PMMA_C_T", "heat_h5_group", "heat_map", "heating_estimate",
           "temperature_rise"]


#: PMMA transverse speed from Table I's E, nu, rho: sqrt(E / (2 (1 + nu) rho)) [m/s].
PMMA_C_T = math.sqrt(theory.PMMA_TABLE_I["E"] / (2 * (1 + theory.PMMA_TABLE_I["nu"])
                                                 * theory.PMMA_TABLE_I["rho"]))


@dataclass(frozen=True, eq=False)
class HeatMap:
    """Accumulated dashpot heat on a grid (see :func:`heat_map`).

    Attributes
    ----------
    time : float
    step : int
    x_edges, y_edges : numpy.ndarray
        Lab grid (length units).
    heat : numpy.ndarray (ny, nx)
        Heat per bin (energy units).
    count : numpy.ndarray (ny, nx)
        Atoms per bin.
    density : numpy.ndarray (ny, nx)
        Heat per unit area (energy/length^2).
    delta_T_lattice, delta_T_K : numpy.ndarray (ny, nx)
        Adiabatic temperature rise of the bin's nodes (mean heat per node /
        C_node): lattice units (K a^2 / k_B) and kelvin for PMMA (NaN in empty bins).
    total : float
        sum_i Q_i over all atoms (energy units).
    mapped : float
        Sum of ``heat`` (equals ``total``: every atom is in the grid).
    tip : numpy.ndarray (2,) or None
    tip_x_edges, tip_y_edges, tip_heat, tip_count : arrays or None
        The same relative to the tip (only atoms inside the window).
    per_atom : numpy.ndarray (N,)
        Q_i.
    positions : numpy.ndarray (N, 2)
    """

    time: float
    step: int
    x_edges: np.ndarray
    y_edges: np.ndarray
    heat: np.ndarray
    count: np.ndarray
    density: np.ndarray
    delta_T_lattice: np.ndarray
    delta_T_K: np.ndarray
    total: float
    mapped: float
    tip: np.ndarray | None
    tip_x_edges: np.ndarray | None
    tip_y_edges: np.ndarray | None
    tip_heat: np.ndarray | None
    tip_count: np.ndarray | None
    per_atom: np.ndarray
    positions: np.ndarray


def temperature_rise(heat, *, m: float = 1.0, K: float = 1.0, a: float = 1.0,
                     c_T: float = PMMA_C_T, c_e: float = theory.PMMA_TABLE_I["c_e"]):
    """Adiabatic temperature rise of nodes that absorbed ``heat`` (module docstring).

    Parameters
    ----------
    heat : array_like
        Heat per node (energy units of the run, K a^2 in lattice units).
    m, K, a : float
        Node mass, spring constant, lattice spacing of the run.
    c_T : float
        Transverse speed of the material [m/s] (default PMMA, 929 m/s).
    c_e : float
        Specific heat [J/(kg K)] (default PMMA, 1171.5).

    Returns
    -------
    delta_T_lattice, delta_T_K : numpy.ndarray
        ``heat / 2`` (units K a^2 / k_B) and ``(heat/m) (c_T / c_T,lattice)^2 / c_e``
        [kelvin].
    """
    q = np.asarray(heat, float)
    ct_lat = float(theory.wave_speed_T(K=K, m=m, a=a))
    return q / 2.0, (q / m) * (c_T / ct_lat) ** 2 / c_e


def _frame_index(u, frame):
    n = u.trajectory.n_frames
    f = int(frame)
    if not -n <= f < n:
        raise ValueError(f"frame = {frame} is out of range: the dump has {n} frames")
    return f % n


def _frame(u, frame):
    return u.trajectory[_frame_index(u, frame)]


def _edges(lo, hi, h):
    k = max(1, int(math.ceil((hi - lo) / h)))
    return lo + h * np.arange(k + 1)


def heat_map(universe, frame: int = -1, *, bin_size: float = 1.0, tip=None,
             tip_window=((-15.0, 15.0), (-40.0, 10.0)), column: str = HEAT_COLUMN,
             m: float = 1.0, K: float = 1.0, a: float = 1.0) -> HeatMap:
    """The accumulated dashpot heat of one dump frame on a grid.

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From ``readers.universe(data, dump, additional_columns=[..., "c_kba[1]"])``.
    frame : int
        Dump frame index (default the last).
    bin_size : float
        Bin edge (units of a).
    tip : (float, float), optional
        Tip point of that frame; adds the tip-frame map over ``tip_window``
        (``((x_min, x_max), (y_min, y_max))`` relative to the tip, units of a).
    column : str
        The per-atom heat column.
    m, K, a : float
        Of the run, for the temperature rise.

    Returns
    -------
    HeatMap
    """
    ts = _frame(universe, frame)
    if column not in ts.data:
        raise ValueError(f"heat_map: the dump has no per-atom column {column!r} (dump "
                         "c_kba[1] of compute kelvin/break/atom; read it with "
                         "readers.universe(..., additional_columns=True))")
    h = float(bin_size) * a
    if not h > 0:
        raise ValueError(f"bin_size = {bin_size!r} is out of range: need bin_size > 0")
    x = np.asarray(ts.positions[:, :2], float)
    q = np.asarray(ts.data[column], float)
    lo, hi = x.min(axis=0) - h, x.max(axis=0) + h
    xe, ye = _edges(lo[0], hi[0], h), _edges(lo[1], hi[1], h)
    heat, _, _ = np.histogram2d(x[:, 0], x[:, 1], bins=[xe, ye], weights=q)
    cnt, _, _ = np.histogram2d(x[:, 0], x[:, 1], bins=[xe, ye])
    heat, cnt = heat.T, cnt.T.astype(np.int64)
    with np.errstate(invalid="ignore", divide="ignore"):
        per_node = np.where(cnt > 0, heat / cnt, np.nan)
    dT_lat, dT_K = temperature_rise(per_node, m=m, K=K, a=a)
    tip_arr = txe = tye = th = tc = None
    if tip is not None:
        tip_arr = np.asarray(tip, float).reshape(2)
        (wx0, wx1), (wy0, wy1) = tip_window
        txe, tye = _edges(wx0 * a, wx1 * a, h), _edges(wy0 * a, wy1 * a, h)
        rel = x - tip_arr
        th, _, _ = np.histogram2d(rel[:, 0], rel[:, 1], bins=[txe, tye], weights=q)
        tc, _, _ = np.histogram2d(rel[:, 0], rel[:, 1], bins=[txe, tye])
        th, tc = th.T, tc.T.astype(np.int64)
    step = ts.data.get("step", -1)
    return HeatMap(time=float(ts.time), step=int(step), x_edges=xe, y_edges=ye, heat=heat,
                   count=cnt, density=heat / h**2, delta_T_lattice=dT_lat, delta_T_K=dT_K,
                   total=float(q.sum()), mapped=float(heat.sum()), tip=tip_arr,
                   tip_x_edges=txe, tip_y_edges=tye, tip_heat=th, tip_count=tc,
                   per_atom=q, positions=x)


def heating_estimate(universe, *, events=None, frame: int = -1, eta0: float = 1.0,
                     u_th: float = 0.1, K: float = 1.0, m: float = 1.0, a: float = 1.0,
                     c_T: float = PMMA_C_T, c_e: float = theory.PMMA_TABLE_I["c_e"],
                     kappa: float = theory.PMMA_TABLE_I["kappa"],
                     rho: float = theory.PMMA_TABLE_I["rho"], a_phys: float | None = None,
                     speed: float | None = None) -> dict:
    """Temperature rise at the crack from the per-atom heat (module docstring).

    Parameters
    ----------
    universe : MDAnalysis.Universe
    events : Events, optional
        Broken bonds: the atoms that lost a bond (broken by the frame's time)
        are the crack-face atoms; the crack length (for the heat per unit
        length) and the tip speed (for the Peclet number) come from them.
    frame : int
        Dump frame (default the last).
    eta0, u_th, K, m, a : float
        Of the run (lattice units).
    c_T, c_e, kappa, rho : float
        Material: transverse speed [m/s], specific heat [J/(kg K)], thermal
        conductivity [W/(m K)], density [kg/m^3] (default PMMA, Table I).
    a_phys : float, optional
        Node size [m] for the steady (diffusive) estimate and the Peclet number;
        default l_ch = 59.3 um (Table I).
    speed : float, optional
        Crack speed (lattice units) for the Peclet number; default: mean speed
        of the main tip from the events.

    Returns
    -------
    dict
        ``delta_T_max_lattice``, ``delta_T_max_K``: largest adiabatic rise of one
        node; ``delta_T_faces_mean_lattice``, ``delta_T_faces_mean_K``: mean over
        the crack-face atoms; ``heat_per_length``: heat per unit crack length
        (energy/length) and ``heat_per_length_over_gamma`` (against Gamma = K
        u_th^2 / a); ``K_per_unit_heat``: kelvin per unit Q_i/(K a^2);
        ``peclet``: v a_phys / D; ``diffusion_time_s``, ``passage_time_s``: a_phys^2 / D
        and a_phys / v; ``steady_delta_T_K_paper_scale`` and
        ``steady_delta_T_K_measured_power``: the paper's steady balance
        ``Delta T = P / ((sqrt 3/2) kappa d)`` with P = K^2 u_th^2 / eta0 and with the
        largest measured per-node power between the last two frames.
    """
    # the frame before first, so that the trajectory ends at ``frame`` after two reads
    f_idx = _frame_index(universe, frame)
    prev = None
    if f_idx > 0:
        ts_prev = universe.trajectory[f_idx - 1]
        if HEAT_COLUMN in ts_prev.data:
            prev = (np.asarray(ts_prev.data[HEAT_COLUMN], float).copy(), float(ts_prev.time))
    ts = universe.trajectory[f_idx]
    if HEAT_COLUMN not in ts.data:
        raise ValueError(f"heating_estimate: the dump has no column {HEAT_COLUMN!r}")
    q = np.asarray(ts.data[HEAT_COLUMN], float)
    t_now = float(ts.time)
    dT_lat, dT_K = temperature_rise(q, m=m, K=K, a=a, c_T=c_T, c_e=c_e)
    per_unit = float(temperature_rise(1.0, m=m, K=K, a=a, c_T=c_T, c_e=c_e)[1])
    out = {"delta_T_max_lattice": float(dT_lat.max()), "delta_T_max_K": float(dT_K.max()),
           "K_per_unit_heat": per_unit, "c_T_material": c_T, "c_e_material": c_e,
           "frame_time": t_now}
    # power per node between the last two frames (a lower bound of the peak power)
    p_meas = math.nan
    if prev is not None:
        dq = q - prev[0]
        dtime = t_now - prev[1]
        if dtime > 0:
            p_meas = float(dq.max() / dtime)
    faces = np.zeros(len(q), bool)
    crack_len = math.nan
    v = speed
    if events is not None and len(events):
        done = events.time <= t_now + 1e-9 * max(1.0, t_now)
        if done.any():
            ids = np.asarray(universe.atoms.ids, dtype=np.int64)
            faces = np.isin(ids, np.r_[events.id1[done], events.id2[done]])

            tt, ss = tip_history(events.subset(done))
            crack_len = float(ss[-1] - ss[0]) if len(ss) else math.nan
            if v is None and len(tt) > 1 and tt[-1] > tt[0]:
                # the running part: from the first tip advance beyond 5 a to the end
                k0 = int(np.searchsorted(ss, ss[0] + 5 * a))
                k0 = min(k0, len(tt) - 2)
                v = float((ss[-1] - ss[k0]) / (tt[-1] - tt[k0])) if tt[-1] > tt[k0] else math.nan
    out["n_face_atoms"] = int(faces.sum())
    out["delta_T_faces_mean_lattice"] = float(dT_lat[faces].mean()) if faces.any() else math.nan
    out["delta_T_faces_mean_K"] = float(dT_K[faces].mean()) if faces.any() else math.nan
    gamma = theory.fracture_energy(u_th, K=K, a=a)
    out["heat_total"] = float(q.sum())
    out["crack_length"] = crack_len
    out["heat_per_length"] = float(q.sum() / crack_len) if crack_len and crack_len > 0 else math.nan
    out["heat_per_length_over_gamma"] = out["heat_per_length"] / gamma
    # diffusion against the passage of the tip (physical units)
    a_m = theory.characteristic_length() if a_phys is None else float(a_phys)
    D = kappa / (rho * c_e)
    ct_lat = float(theory.wave_speed_T(K=K, m=m, a=a))
    v_phys = (v if v is not None and np.isfinite(v) else math.nan) / ct_lat * c_T
    out["a_phys_m"] = a_m
    out["thermal_diffusivity_m2_s"] = D
    out["crack_speed_m_s"] = v_phys
    out["peclet"] = v_phys * a_m / D
    out["diffusion_time_s"] = a_m**2 / D
    out["passage_time_s"] = a_m / v_phys
    # steady balance of the paper: Delta T = P / ((sqrt3/2) kappa d), P in W;
    # P = P_lat (K a^2)/tau with K a^2 = (4/sqrt3) rho c_T^2 d a^2 and tau = ct_lat a / c_T
    tau = ct_lat * a_m / (c_T * a)

    def steady(p_lat):
        return p_lat * (8.0 / 3.0) * rho * c_T**2 * a_m**2 / (tau * kappa)

    p_paper = K**2 * u_th**2 / eta0 if eta0 > 0 else math.inf
    out["power_paper_scale_lattice"] = p_paper
    out["power_measured_lattice"] = p_meas
    out["steady_delta_T_K_paper_scale"] = steady(p_paper)
    out["steady_delta_T_K_measured_power"] = steady(p_meas)
    return out


def heat_h5_group(hm: HeatMap, heating: dict | None = None, tip_map: HeatMap | None = None) -> dict:
    """The arrays of the /heat group (docs/results_schema.md)."""
    g = {"x_edges": hm.x_edges, "y_edges": hm.y_edges, "heat": hm.heat, "count": hm.count,
         "delta_T_lattice": hm.delta_T_lattice, "delta_T_K": hm.delta_T_K,
         "per_atom": hm.per_atom}
    src = tip_map if tip_map is not None else hm
    if src.tip is not None:
        g.update(tip=src.tip, tip_x_edges=src.tip_x_edges, tip_y_edges=src.tip_y_edges,
                 tip_heat=src.tip_heat, tip_count=src.tip_count)
    attrs = {"time": hm.time, "step": hm.step, "total": hm.total, "mapped": hm.mapped,
             "tip_map_time": src.time,
             "delta_T_formula": "Delta T = Q_i / C_node; lattice C_node = 2 k_B; PMMA "
                                "Delta T[K] = (8/3) c_T^2 / c_e * Q_i/(K a^2)"}
    for k, v in (heating or {}).items():
        attrs[k] = v
    g["attrs"] = attrs
    return g
