"""Stress fields of a run: per-atom stress, maps on a grid and in the tip frame,
the Cotterell-Rice quantity and the T-stress.

Input is an MDAnalysis ``Universe`` from :func:`~viscocrack.analysis.readers.universe`
(the lattice data file plus the atom dump of ``inputs/in.crack.lmp``), whose dump
holds, per atom (:data:`DUMP_COLUMNS`)::

    c_s[1] c_s[2] c_s[4]           compute stress/atom NULL bond: S_xx S_yy S_xy
    c_kba[1]                       compute kelvin/break/atom: accumulated dashpot heat
    c_kba[4] c_kba[5] c_kba[6]     ... the dashpot part of S_xx S_yy S_xy

``S`` is LAMMPS's per-atom stress times volume (here: area), tension positive,
the bond part only (no kinetic term): ``S_i = (1/2) sum_{bonds b of i} r_b f_b n_b n_b``
with ``f_b`` the bond tension. With ``bond_style kelvin/break`` (default
``virial total``) it holds the spring and the dashpot; the dashpot part is
``c_kba[4:6]``, so elastic = ``c_s`` - ``c_kba[4:6]``. Lattice units (K = m = a = 1);
stresses are 2D, force/length.

Per-atom stress and the rule at free surfaces and crack faces
-------------------------------------------------------------
``sigma_i = S_i / A0`` with ``A0 = sqrt(3)/2 a^2``, the node area of the undeformed
lattice, for every node with all six bonds. The stress is nominal (reference
area); the Cauchy stress differs by the area change, a relative O(strain).

A node with missing bonds (free edges, crack faces, the tip) uses the
**direction rule**: its three bond directions d each carry the area A0 (one
third of the node each, as in the bulk); a direction in which one of the two
bonds is missing is represented by its remaining bond alone, over half the
area. Equivalently: every missing bond is replaced by a mirror copy of its
intact partner on the same lattice line::

    sigma_i = (1/A0) sum_d (2 / n_id) sum_{intact b of i along d} (1/2) r_b f_b n_b n_b

(``n_id`` = 1 or 2 intact bonds along d). It is applied to the elastic and to
the dashpot part: ``S_i`` from LAMMPS plus the mirror copies, whose spring
force ``K (r - r0)`` comes from the dumped positions and whose dashpot force
``eta0 n.(v_i - v_j)`` from the dumped (full-step) velocities. A direction
with no intact bond at all (corners, detached fragments) contributes nothing;
such atoms are flagged ``incomplete``.

Why this rule: for any homogeneous deformation every bond along a lattice line
carries the same force, so every node with at least one bond per direction
gives exactly the homogeneous stress: the bulk value holds at free edges of
either orientation (straight close-packed edges, the zig-zag top and bottom
edges of the paper's strip) and at crack faces, which is what a local stress
has to do. Rules with one scalar area per node cannot: with ``A = (intact
bonds / 6) A0`` a crack-face node (4 bonds) reads 3/2 of the stress parallel to
the face, with ``A = (intact triangles / 6) A0`` twice; with ``A = A0`` for
every node, the crack faces and straight edges are right (the bonds a face
node lacks cross the face and carry no force when the face is traction free)
but the outer nodes of a zig-zag edge read half.

Grids and the tip frame
-----------------------
Per-atom stresses are averaged over square bins of ``bin_size`` (default 1 a):
``sigma(bin) = mean over the atoms in the bin`` (NaN for an empty bin), on a
fixed lab grid covering the strip and on a grid that moves with the tip,
``(x - x_tip, y - y_tip)`` in the lab orientation, over ``tip_window``.

The tip
-------
The main tip at the frame's time is the midpoint of the front-most broken bond
(:func:`~viscocrack.analysis.tips.tip_track`, events with time <= frame time),
moved ahead along the crack by ``tip_offset`` (default a/2: the midpoint of the
first intact bond across the crack line, those bonds being a/2 apart).
Distances r to the tip are measured from that point. The default is measured:
a static lattice crack loaded by the K_I displacement field on a ring of
radius 25 a follows ``K/sqrt(2 pi r)`` (K from the energy release rate) to 3 %
over 3 a < r < 10 a when r is measured from the first intact bond, to 8 % from
a/4 and 13 % from the last broken bond (tests/test_analysis_stress.py).

Cotterell-Rice quantity and T-stress
------------------------------------
With the crack along y, ``sigma_par = sigma_yy`` and ``sigma_perp = sigma_xx``;
``cr = sigma_par - sigma_perp`` is mapped on the grids (its sign is the lower
panels of the paper's noise figure). Ahead of a tip moving at v the steady
singular field alone gives ``sigma_par / sigma_perp = R(v) > 1``
(:func:`viscocrack.workflows.theory.dynamic_crack_line_ratio`), so a raw sign
map reads "unstable" near any fast tip. The T-stress is therefore fitted
(:func:`fit_t_stress`) on the crack-line atoms ahead of the tip (``|x - x_tip|
<= line_halfwidth``, ``r_band[0] <= y - y_tip <= r_band[1]``, default 3 a to 10 a):

1. ``K`` from the least-squares fit ``sigma_perp_i = K Sigma_22(theta_i, v) /
   sqrt(2 pi rho_i) + B sqrt(rho_i)`` (the singular term and the next term of
   the crack-line expansion), with ``(rho_i, theta_i)`` the atom's polar
   coordinates about the tip and ``Sigma`` Freund's steady mode-I angular
   functions at the measured tip speed (:func:`~viscocrack.workflows.theory.mode_I_angular_stress`;
   on the crack line ``Sigma_11 = R(v)``, ``Sigma_22 = 1``). The ``B`` term matters:
   a strip of width 42 a is far from K-dominated at 10 a, and a one-term fit
   returns a K 45 % too large; with it, a static crack in the clamped W = 50
   strip gives the K of its energy release rate to 0.1 %;
2. the non-singular rest ``res_i = cr_i - K (Sigma_11 - Sigma_22)(theta_i, v) /
   sqrt(2 pi rho_i)`` (the Cotterell-Rice quantity minus the dynamic singular
   field's excess) is fitted with ``T + c rho_i``: **T** (``t_stress``) is its
   r^0 coefficient, the T-stress. (For a static crack the odd terms of the
   Williams expansion are equal in sigma_par and sigma_perp on the crack line,
   so ``cr = T + c r + O(r^2)`` there.)

Also reported: ``t_mean``, the mean of ``res`` over the band (the non-singular
part at the band's mean distance, no extrapolation), ``t_free``, the intercept
of a free fit ``cr = T + A / sqrt(r)``, and ``cr_at_r_star``, the raw mean of
``cr`` over the crack-line atoms with ``|r - r_star| <= a/2`` (default
``r_star`` = 5 a), without any subtraction.
By default these use the **elastic** stress (the stress of the displacement
field, as the paper computes its maps); the same numbers from the total
stress are reported too. Sanity check: far ahead of the crack in a clamped
strip the state is uniaxial strain, ``cr = -2 mu eps = -(sqrt(3)/2) K eps``
(to first order; :func:`affine_stress` gives the finite-strain value).

The tip speed v at a frame is the smoothed speed of
:func:`~viscocrack.analysis.velocity.tip_velocity` (10 a window) at the frame time,
or a value given by the user.
"""

from __future__ import annotations

import json
import math
import pathlib
import warnings
from dataclasses import dataclass

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from viscocrack.workflows import theory

from .readers import Events, read_events, read_thermo, universe
from .files import atomic_savefig as _atomic_savefig
from .tips import TipTrack, tip_track

__all__ = [
    "DUMP_COLUMNS",
    "StressField",
    "TStressFit",
    "affine_stress",
    "analyze_fields",
    "crack_line",
    "fit_t_stress",
    "plot_cotterell_rice",
    "plot_stress_maps",
    "read_h5_group",
    "run_stress",
    "write_h5_groups",
]

#: Per-atom dump columns the stress and heat analyses need (inputs/in.crack.lmp).
DUMP_COLUMNS = ("c_s[1]", "c_s[2]", "c_s[4]", "c_kba[1]", "c_kba[4]", "c_kba[5]", "c_kba[6]")
_TOTAL = ("c_s[1]", "c_s[2]", "c_s[4]")
_DASHPOT = ("c_kba[4]", "c_kba[5]", "c_kba[6]")
COMPONENTS = ("xx", "yy", "xy")
GRIP_TYPES = (2, 3)
A0 = float(theory.area_per_node())


def _positive(name, value):
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} = {value!r} is out of range: need a finite {name} > 0")
    return value


# ---------------------------------------------------------------------------
# analytic reference: the finite-strain virial of a homogeneous deformation
# ---------------------------------------------------------------------------


def affine_stress(F, K: float = 1.0, a: float = 1.0, r0: float | None = None,
                  orientation: str = "paper") -> np.ndarray:
    """Virial stress of a bulk node of the lattice deformed by the gradient F.

    ``sigma = (1/A0) sum_d K (r_d - r0) r_d n_d n_d^T`` over the three bond
    directions, with ``r_d = |F a n_d|`` (finite strain, exact for a
    homogeneously deformed lattice) and ``A0 = sqrt(3)/2 a^2`` [force/length].
    To first order in the strain it is
    :func:`viscocrack.workflows.theory.affine_node_stress`.

    Parameters
    ----------
    F : array_like (2, 2)
        Deformation gradient (identity + displacement gradient).
    K, a : float
        Spring constant, lattice spacing; ``r0`` (default a) the rest length.
    orientation : {"paper", "rotated"}
        Bond directions: one along y ("paper") or one along x ("rotated").

    Returns
    -------
    numpy.ndarray (2, 2)
    """
    F = np.asarray(F, dtype=float)
    r0 = a if r0 is None else r0
    dirs = theory.BOND_DIRECTIONS
    if orientation == "rotated":
        dirs = dirs[:, ::-1]
    elif orientation != "paper":
        raise ValueError(f"orientation = {orientation!r} is not allowed: need 'paper' or 'rotated'")
    S = np.zeros((2, 2))
    for n in dirs:
        r = F @ (a * n)
        length = float(np.linalg.norm(r))
        S += K * (length - r0) * np.outer(r, r) / length
    return S / theory.area_per_node(a)


# ---------------------------------------------------------------------------
# T-stress fit on the crack line
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class TStressFit:
    """T-stress and K from the crack-line stresses ahead of a tip (:func:`fit_t_stress`).

    Attributes
    ----------
    t_stress : float
        T: the r^0 coefficient of the fit ``res = T + slope rho`` of
        ``res = cr - K (Sigma_11 - Sigma_22)/sqrt(2 pi rho)`` over the band
        (force/length). NaN with fewer than ``min_points`` atoms.
    slope : float
        Its O(r) coefficient (force/length^2).
    t_mean : float
        Mean of ``res`` over the band (force/length).
    k : float
        K from ``sigma_perp = K Sigma_22 / sqrt(2 pi rho) + b_sqrt sqrt(rho)``
        over the band (force/length^(1/2)).
    b_sqrt : float
        The coefficient of the sqrt(rho) term (force/length^(3/2)).
    t_free, a_free : float
        Free fit ``cr = T_free + a_free / sqrt(r)`` over the band.
    cr_at_r_star : float
        Raw mean of ``cr = sigma_par - sigma_perp`` at ``|r - r_star| <= a/2``.
    speed, ratio : float
        Tip speed used (length/time) and ``R(v) = Sigma_11/Sigma_22`` on the line.
    n : int
        Atoms in the band.
    r_band : tuple of float
    r_star : float
    """

    t_stress: float
    slope: float
    t_mean: float
    k: float
    b_sqrt: float
    t_free: float
    a_free: float
    cr_at_r_star: float
    speed: float
    ratio: float
    n: int
    r_band: tuple
    r_star: float


def fit_t_stress(rel_along, rel_across, sigma_par, sigma_perp, speed: float = 0.0, *,
                 r_band=(3.0, 10.0), r_star: float = 5.0, a: float = 1.0,
                 min_points: int = 4, c_L=None, c_T=None) -> TStressFit:
    """Fit T and K to stresses ahead of a crack tip (module docstring, method).

    Parameters
    ----------
    rel_along, rel_across : array_like
        Atom coordinates relative to the tip, along the crack (ahead > 0) and
        across it (length units).
    sigma_par, sigma_perp : array_like
        Stress components along and across the crack (force/length).
    speed : float
        Tip speed (length/time), ``0 <= speed < c_R``; 0 = static field.
    r_band : (float, float)
        Band of ``rel_along`` used, units of a.
    r_star : float
        Distance of the raw ``cr`` value, units of a.
    a : float
        Lattice spacing.
    min_points : int
        Fewest atoms in the band for a fit (else NaN).
    c_L, c_T : float, optional
        Wave speeds (default the lattice's).

    Returns
    -------
    TStressFit
    """
    x1 = np.asarray(rel_along, float).ravel()
    x2 = np.asarray(rel_across, float).ravel()
    spar = np.asarray(sigma_par, float).ravel()
    sperp = np.asarray(sigma_perp, float).ravel()
    r_lo, r_hi = float(r_band[0]) * a, float(r_band[1]) * a
    if not 0 < r_lo < r_hi:
        raise ValueError(f"r_band = {r_band!r} is out of range: need 0 < r_band[0] < r_band[1]")
    cR = theory.rayleigh_speed(theory.wave_speed_L() if c_L is None else c_L,
                               theory.wave_speed_T() if c_T is None else c_T)
    v = float(speed) if np.isfinite(speed) else 0.0
    if not 0 <= v < cR:
        raise ValueError(f"speed = {speed!r} is out of range: need 0 <= speed < c_R = {cR:.4f}")
    ok = np.isfinite(spar) & np.isfinite(sperp)
    cr = spar - sperp
    star = ok & (np.abs(x1 - r_star * a) <= 0.5 * a)
    cr_star = float(np.mean(cr[star])) if star.any() else math.nan
    band = ok & (x1 >= r_lo) & (x1 <= r_hi)
    ratio = theory.dynamic_crack_line_ratio(v, c_L, c_T)
    n = int(band.sum())
    nan = math.nan
    if n < min_points:
        return TStressFit(nan, nan, nan, nan, nan, nan, nan, cr_star, v, ratio, n,
                          (r_lo, r_hi), r_star * a)
    rho = np.hypot(x1[band], x2[band])
    theta = np.arctan2(x2[band], x1[band])
    if v > 0:
        s11, s22, _ = theory.mode_I_angular_stress(theta, v, c_L, c_T)
    else:   # static Williams field
        s11 = np.cos(theta / 2) * (1 - np.sin(theta / 2) * np.sin(1.5 * theta))
        s22 = np.cos(theta / 2) * (1 + np.sin(theta / 2) * np.sin(1.5 * theta))
    w = 1.0 / np.sqrt(2 * np.pi * rho)
    (k, b), *_ = np.linalg.lstsq(np.column_stack([s22 * w, np.sqrt(rho)]), sperp[band],
                                 rcond=None)
    res = cr[band] - k * (s11 - s22) * w
    (t, slope), *_ = np.linalg.lstsq(np.column_stack([np.ones(n), rho]), res, rcond=None)
    A = np.column_stack([np.ones(n), 1.0 / np.sqrt(x1[band])])
    (t_free, a_free), *_ = np.linalg.lstsq(A, cr[band], rcond=None)
    return TStressFit(float(t), float(slope), float(np.mean(res)), float(k), float(b),
                      float(t_free), float(a_free), cr_star, v, ratio, n, (r_lo, r_hi),
                      r_star * a)


def crack_line(positions, tip, axis: str = "y", *, halfwidth: float = 0.75,
               r_max: float = 12.0):
    """Atoms on the crack line ahead of a tip.

    Parameters
    ----------
    positions : array_like (N, 2+)
    tip : (float, float)
        The tip point (length units).
    axis : {"y", "-y", "x", "-x"}
        Crack direction.
    halfwidth : float
        Atoms with ``|across - across_tip| <= halfwidth`` (length units; default
        0.75 a: the two node columns beside the crack line of the paper's strip).
    r_max : float
        Atoms with ``0 < along - along_tip <= r_max``.

    Returns
    -------
    index, rel_along, rel_across : numpy.ndarray
        Atom indices sorted by distance, and their coordinates relative to the tip.
    """
    along, across, sign = _axis(axis)
    p = np.asarray(positions, float)
    d1 = sign * (p[:, along] - tip[along])
    d2 = p[:, across] - tip[across]
    sel = np.flatnonzero((np.abs(d2) <= halfwidth) & (d1 > 0) & (d1 <= r_max))
    sel = sel[np.argsort(d1[sel], kind="stable")]
    return sel, d1[sel], d2[sel]


def _axis(axis):
    if axis not in ("x", "y", "-x", "-y"):
        raise ValueError(f"axis = {axis!r} is not allowed: need one of ('x', 'y', '-x', '-y')")
    along = 0 if axis.endswith("x") else 1
    return along, 1 - along, (-1.0 if axis.startswith("-") else 1.0)


# ---------------------------------------------------------------------------
# the analysis class
# ---------------------------------------------------------------------------


def _types_int(atoms):
    try:
        return np.asarray(atoms.types, dtype=np.int64)
    except (TypeError, ValueError):
        return np.zeros(atoms.n_atoms, dtype=np.int64)


def _edges(lo, hi, h):
    n = max(1, int(math.ceil((hi - lo) / h)))
    return lo + h * np.arange(n + 1)


def _bin_mean(x, y, values, xe, ye):
    """Mean of ``values`` (k, N) over the atoms of each bin -> (k, ny, nx), counts (ny, nx)."""
    count, _, _ = np.histogram2d(x, y, bins=[xe, ye])
    out = np.empty((values.shape[0], len(ye) - 1, len(xe) - 1))
    with np.errstate(invalid="ignore", divide="ignore"):
        for k in range(values.shape[0]):
            s, _, _ = np.histogram2d(x, y, bins=[xe, ye], weights=values[k])
            out[k] = (s / count).T
    return out, count.T.astype(np.int64)


class StressField(AnalysisBase):
    """Per-atom stress, stress maps, Cotterell-Rice map and T-stress of a run.

    An MDAnalysis analysis (``_prepare`` / ``_single_frame`` / ``_conclude``;
    call :meth:`run`, read :attr:`results`). Rules: module docstring.

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From ``readers.universe(data, dump, dt=..., additional_columns=True)``
        (or a list holding :data:`DUMP_COLUMNS`); atoms ordered by ID, bonds =
        the intact lattice of the data file.
    events : Events, optional
        Broken bonds (:func:`~viscocrack.analysis.readers.read_events`): a bond
        counts as broken from the step of its event on (same step included). Also
        gives the tip (:func:`~viscocrack.analysis.tips.tip_track`) if ``tip`` is None.
    tip : TipTrack, (float, float), or None
        The tip: a track over time, a fixed point (static crack), or None (the
        main tip of ``events``; no tip frame and no T-stress without events).
    speed : float or None
        Tip speed (length/time) for the T-stress fit; None: from the tip track
        (:func:`~viscocrack.analysis.velocity.tip_velocity`, 10 a window), 0 for
        a fixed tip.
    axis : {"y", "-y", "x", "-x"}, default "y"
        Crack direction (sigma_par is the component along it).
    K, r0, eta0 : float
        Spring constant, rest length and dashpot constant of the bonds (the
        deck's ``bond_coeff``); used for the mirror copies at surfaces only.
    virial : {"total", "elastic"}
        The bond style's virial setting: whether ``c_s`` holds the dashpot part.
    bin_size : float, default 1.0
        Bin edge (units of a) of the lab and tip grids.
    tip_window : ((float, float), (float, float))
        ``((x_min, x_max), (y_min, y_max))`` of the tip grid, relative to the
        tip (units of a); default ((-15, 15), (-25, 25)).
    tip_offset : float, default 0.5
        Tip point ahead of the tip bond's midpoint along the crack (units of a):
        the first intact bond across the crack line.
    r_band : (float, float), default (3, 10)
        Band of distances ahead of the tip for the T-stress fit (units of a).
    r_star : float, default 5
        Distance of the raw Cotterell-Rice value (units of a).
    line_halfwidth : float, default 0.75
        Half width of the crack-line strip of atoms (units of a).
    a : float, default 1.0
        Lattice spacing.
    store_atoms : bool, default True
        Keep the per-atom stresses of every frame in ``results``.

    Attributes
    ----------
    results.time, results.step : (F,) frame times and steps
    results.tip : (F, 2) tip point (NaN before any bond broke / without a tip)
    results.speed, results.ratio : (F,) tip speed and R(v)
    results.x_edges, results.y_edges : lab grid edges
    results.sigma_elastic, results.sigma_total : (F, 3, ny, nx) grid means of
        xx, yy, xy (force/length)
    results.count : (F, ny, nx) atoms per bin
    results.cr_elastic, results.cr_total : (F, ny, nx) sigma_par - sigma_perp
    results.tip_x_edges, results.tip_y_edges : tip grid edges (relative)
    results.tip_sigma_elastic, results.tip_sigma_total : (F, 3, nty, ntx)
    results.tip_cr_elastic, results.tip_cr_total : (F, nty, ntx)
    results.t_stress, results.t_mean, results.t_free, results.k_fit,
        results.cr_at_r_star, results.n_fit : (F,) T-stress fit (elastic stress); the same with
        suffix ``_total`` from the total stress
    results.fits : list of (TStressFit elastic, TStressFit total) per frame
    results.atoms_elastic, results.atoms_total : (F, N, 3) per-atom stress
        (if ``store_atoms``)
    results.surface, results.incomplete : (F, N) bool: atom has < 6 intact
        bonds / a bond direction with none
    results.virial_check : (F,) max |sum of per-bond elastic virials - LAMMPS|
        over the atoms, relative to the largest |S| (a check of K and r0)
    """

    def __init__(self, universe, *, events: Events | None = None, tip=None,
                 speed: float | None = None, axis: str = "y", K: float = 1.0,
                 r0: float = 1.0, eta0: float = 1.0, virial: str = "total",
                 bin_size: float = 1.0, tip_window=((-15.0, 15.0), (-25.0, 25.0)),
                 tip_offset: float = 0.5, r_band=(3.0, 10.0), r_star: float = 5.0,
                 line_halfwidth: float = 0.75, a: float = 1.0, store_atoms: bool = True,
                 verbose: bool = False):
        super().__init__(universe.trajectory, verbose=verbose)
        self._u = universe
        self.axis = axis
        self._along, self._across, self._sign = _axis(axis)
        self.K = _positive("K", K)
        self.r0 = _positive("r0", r0)
        self.eta0 = float(eta0)
        if not np.isfinite(self.eta0) or self.eta0 < 0:
            raise ValueError(f"eta0 = {eta0!r} is out of range: need eta0 >= 0")
        if virial not in ("total", "elastic"):
            raise ValueError(f"virial = {virial!r} is not allowed: need 'total' or 'elastic'")
        self.virial = virial
        self.a = _positive("a", a)
        self.bin_size = _positive("bin_size", bin_size) * self.a
        (wx0, wx1), (wy0, wy1) = tip_window
        if not (wx0 < wx1 and wy0 < wy1):
            raise ValueError(f"tip_window = {tip_window!r} is out of range: need "
                             "((x_min, x_max), (y_min, y_max)) with min < max")
        self.tip_window = ((wx0 * self.a, wx1 * self.a), (wy0 * self.a, wy1 * self.a))
        self.tip_offset = float(tip_offset) * self.a
        self.r_band = (float(r_band[0]), float(r_band[1]))
        if not 0 < self.r_band[0] < self.r_band[1]:
            raise ValueError(f"r_band = {r_band!r} is out of range: need 0 < r_band[0] < r_band[1]")
        self.r_star = _positive("r_star", r_star)
        self.line_halfwidth = _positive("line_halfwidth", line_halfwidth) * self.a
        self.store_atoms = bool(store_atoms)
        self.events = events
        if events is not None and not isinstance(events, Events):
            raise TypeError(f"events must be an Events (read_events), got {type(events).__name__}")
        self._fixed_tip = None
        self._track = None
        if tip is None and events is not None and len(events):
            tip = tip_track(events, axis=axis, a=self.a)
        if isinstance(tip, TipTrack):
            self._track = tip
        elif tip is not None:
            t = np.asarray(tip, float).ravel()
            if t.shape != (2,) or not np.all(np.isfinite(t)):
                raise ValueError(f"tip = {tip!r}: need a TipTrack, a point (x, y) or None")
            self._fixed_tip = t
        self._speed = speed
        if speed is not None and (not np.isfinite(speed) or speed < 0):
            raise ValueError(f"speed = {speed!r} is out of range: need speed >= 0 or None")

        ts = universe.trajectory.ts
        missing = [c for c in DUMP_COLUMNS if c not in ts.data]
        if missing:
            raise ValueError(
                f"StressField: the dump lacks the per-atom columns {missing}; need "
                f"{' '.join(DUMP_COLUMNS)} (inputs/in.crack.lmp dumps them; read the "
                "dump with readers.universe(..., additional_columns=True))")
        if len(universe.bonds) == 0:
            raise ValueError("StressField: the universe has no bonds (need the data file's Bonds)")

    # -- setup ------------------------------------------------------------------
    def _prepare(self):
        u = self._u
        n = u.atoms.n_atoms
        self._types = _types_int(u.atoms)
        self._grip = np.isin(self._types, GRIP_TYPES)
        bonds = np.asarray(u.bonds.indices, dtype=np.int64)
        self._bi, self._bj = bonds[:, 0], bonds[:, 1]
        # step at which each data-file bond breaks (never: max int)
        self._break_step = np.full(len(bonds), np.iinfo(np.int64).max, dtype=np.int64)
        self._break_time = np.full(len(bonds), np.inf)
        if self.events is not None and len(self.events):
            ids = np.asarray(u.atoms.ids, dtype=np.int64)
            index = {int(k): i for i, k in enumerate(ids)}
            key = {(int(min(p, q)), int(max(p, q))): b for b, (p, q) in enumerate(bonds)}
            unknown = 0
            for s, t, i1, i2 in zip(self.events.step, self.events.time, self.events.id1,
                                    self.events.id2):
                p, q = index.get(int(i1)), index.get(int(i2))
                b = key.get((min(p, q), max(p, q))) if p is not None and q is not None else None
                if b is None:
                    unknown += 1
                    continue
                if s < self._break_step[b]:
                    self._break_step[b] = s
                    self._break_time[b] = t
            if unknown:
                warnings.warn(f"StressField: {unknown} broken-bond events name no bond of "
                              "the data file; they are ignored", stacklevel=2)
        # lattice direction offset (30 deg for the paper orientation, 0 for rotated)
        x0 = np.asarray(u.trajectory.ts.positions[:, :2], float)
        d = self._bond_vectors(x0, u.trajectory.ts.dimensions)
        ang = np.arctan2(d[:, 1], d[:, 0])
        self._phase = float(np.angle(np.mean(np.exp(6j * ang)))) / 6.0
        # lab grid from the first frame's extent (+ 2 bins)
        h = self.bin_size
        lo, hi = x0.min(axis=0) - 2 * h, x0.max(axis=0) + 2 * h
        self._xe, self._ye = _edges(lo[0], hi[0], h), _edges(lo[1], hi[1], h)
        (wx0, wx1), (wy0, wy1) = self.tip_window
        self._txe, self._tye = _edges(wx0, wx1, h), _edges(wy0, wy1, h)
        self._speed_fn = self._make_speed()
        self._rows = []
        self._n = n

    def _make_speed(self):
        if self._speed is not None:
            return lambda t: float(self._speed)
        if self._track is None or len(self._track) < 3:
            return lambda t: 0.0
        from .velocity import tip_velocity
        try:
            prof = tip_velocity(self._track.t, self._track.s)
        except ValueError:
            return lambda t: 0.0
        ok = np.isfinite(prof.v)
        if ok.sum() < 1:
            return lambda t: 0.0
        tv, vv = prof.t[ok], np.clip(prof.v[ok], 0.0, None)
        cR = theory.wave_speed_R(K=self.K)

        def speed(t):
            if t < tv[0]:
                return 0.0
            return float(min(np.interp(t, tv, vv), 0.999 * cR))

        return speed

    def _bond_vectors(self, x, dims):
        d = x[self._bi] - x[self._bj]
        if dims is not None:
            box = np.asarray(dims[:2], float)
            ok = np.isfinite(box) & (box > 0)
            d[:, ok] -= box[ok] * np.round(d[:, ok] / box[ok])   # minimum image
        return d

    def _tip_at(self, time):
        if self._fixed_tip is not None:
            p = self._fixed_tip.copy()
        elif self._track is not None and len(self._track):
            k = np.searchsorted(self._track.t, time + 1e-9 * max(1.0, abs(time)), side="right") - 1
            if k < 0:
                return np.full(2, np.nan)
            p = np.array([self._track.x[k], self._track.y[k]])
        else:
            return np.full(2, np.nan)
        p[self._along] += self._sign * self.tip_offset
        return p

    # -- per-atom stress ----------------------------------------------------------
    def per_atom(self, ts, step=None):
        """Per-atom elastic and dashpot stress of one timestep (the rule of the module).

        Returns
        -------
        elastic, dashpot : numpy.ndarray (N, 3)
            sigma_xx, sigma_yy, sigma_xy (force/length); total = elastic + dashpot.
        surface, incomplete : numpy.ndarray (N,) of bool
        check : float
            max |sum of per-bond elastic virials - LAMMPS elastic S| / max |S|.
        """
        x = np.asarray(ts.positions[:, :2], float)
        v = (np.asarray(ts.velocities[:, :2], float) if ts.has_velocities
             else np.zeros_like(x))
        S_tot = np.column_stack([np.asarray(ts.data[c], float) for c in _TOTAL])
        S_d = np.column_stack([np.asarray(ts.data[c], float) for c in _DASHPOT])
        S_el = S_tot - S_d if self.virial == "total" else S_tot
        if step is None:
            step = ts.data.get("step")
        if step is not None:
            intact = self._break_step > int(step)
        else:
            intact = self._break_time > float(ts.time) + 1e-9 * max(1.0, abs(float(ts.time)))
        bi, bj = self._bi[intact], self._bj[intact]
        d = self._bond_vectors(x, ts.dimensions)[intact]
        r = np.hypot(d[:, 0], d[:, 1])
        nvec = d / r[:, None]
        nn = np.column_stack([nvec[:, 0] ** 2, nvec[:, 1] ** 2, nvec[:, 0] * nvec[:, 1]])
        f_el = self.K * (r - self.r0)
        f_d = self.eta0 * np.einsum("ij,ij->i", nvec, v[bi] - v[bj])
        T_el = 0.5 * (f_el * r)[:, None] * nn        # each end's half of r f n n
        T_d = 0.5 * (f_d * r)[:, None] * nn
        # direction class of each intact bond
        ang = np.arctan2(d[:, 1], d[:, 0]) - self._phase
        cls = np.mod(np.rint(ang / (np.pi / 3)), 3).astype(np.int64)
        n = self._n
        count = np.zeros((n, 3), dtype=np.int64)
        np.add.at(count, (bi, cls), 1)
        np.add.at(count, (bj, cls), 1)
        # consistency of the per-bond elastic virials with LAMMPS
        S_check = np.zeros((n, 3))
        np.add.at(S_check, bi, T_el)
        np.add.at(S_check, bj, T_el)
        scale = float(np.max(np.abs(S_el))) if S_el.size else 0.0
        check = float(np.max(np.abs(S_check - S_el)) / scale) if scale > 0 else 0.0
        # mirror copies for directions with one intact bond
        dS_el = np.zeros((n, 3))
        dS_d = np.zeros((n, 3))
        for end in (bi, bj):
            one = count[end, cls] == 1
            np.add.at(dS_el, end[one], T_el[one])
            np.add.at(dS_d, end[one], T_d[one])
        surface = count.sum(axis=1) < 6
        incomplete = np.any(count == 0, axis=1)
        return (S_el + dS_el) / A0, (S_d + dS_d) / A0, surface, incomplete, check

    # -- AnalysisBase -------------------------------------------------------------
    def _single_frame(self):
        ts = self._ts
        step = ts.data.get("step")
        time = float(ts.time)
        sig_el, sig_d, surface, incomplete, check = self.per_atom(ts, step)
        sig_tot = sig_el + sig_d
        x = np.asarray(ts.positions[:, :2], float)
        # lab grid
        g_el, count = _bin_mean(x[:, 0], x[:, 1], sig_el.T, self._xe, self._ye)
        g_tot, _ = _bin_mean(x[:, 0], x[:, 1], sig_tot.T, self._xe, self._ye)
        tip = self._tip_at(time)
        v = self._speed_fn(time) if np.all(np.isfinite(tip)) else math.nan
        nt = (len(self._tye) - 1, len(self._txe) - 1)
        if np.all(np.isfinite(tip)):
            rel = x - tip
            t_el, _ = _bin_mean(rel[:, 0], rel[:, 1], sig_el.T, self._txe, self._tye)
            t_tot, _ = _bin_mean(rel[:, 0], rel[:, 1], sig_tot.T, self._txe, self._tye)
            use = ~self._grip & ~incomplete
            idx, d1, d2 = crack_line(x, tip, self.axis, halfwidth=self.line_halfwidth,
                                     r_max=max(self.r_band[1], self.r_star + 1) * self.a + 1e-9)
            keep = use[idx]
            idx, d1, d2 = idx[keep], d1[keep], d2[keep]
            fits = []
            for sig in (sig_el, sig_tot):
                par, perp = self._par_perp(sig[idx])
                fits.append(fit_t_stress(d1, d2, par, perp, v, r_band=self.r_band,
                                         r_star=self.r_star, a=self.a))
        else:
            t_el = np.full((3,) + nt, np.nan)
            t_tot = np.full((3,) + nt, np.nan)
            nan = math.nan
            nanfit = TStressFit(nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, 0,
                                tuple(self.r_band), self.r_star)
            fits = [nanfit, nanfit]
        row = dict(time=time, step=(-1 if step is None else int(step)), tip=tip, speed=v,
                   g_el=g_el, g_tot=g_tot, count=count, t_el=t_el, t_tot=t_tot, fits=fits,
                   check=check)
        if self.store_atoms:
            row.update(a_el=sig_el, a_tot=sig_tot, surface=surface, incomplete=incomplete)
        self._rows.append(row)

    def _par_perp(self, sig):
        """(sigma_par, sigma_perp) of (k, 3) stresses for the crack axis."""
        if self._along == 1:
            return sig[:, 1], sig[:, 0]
        return sig[:, 0], sig[:, 1]

    def _cr(self, g):
        """sigma_par - sigma_perp of grids (..., 3, ny, nx)."""
        par, perp = (g[..., 1, :, :], g[..., 0, :, :]) if self._along == 1 else \
            (g[..., 0, :, :], g[..., 1, :, :])
        return par - perp

    def _conclude(self):
        rows = self._rows
        R = self.results
        R.time = np.array([r["time"] for r in rows])
        R.step = np.array([r["step"] for r in rows], dtype=np.int64)
        R.tip = np.array([r["tip"] for r in rows]).reshape(-1, 2)
        R.speed = np.array([r["speed"] for r in rows])
        R.x_edges, R.y_edges = self._xe, self._ye
        R.tip_x_edges, R.tip_y_edges = self._txe, self._tye
        R.sigma_elastic = np.array([r["g_el"] for r in rows])
        R.sigma_total = np.array([r["g_tot"] for r in rows])
        R.count = np.array([r["count"] for r in rows])
        R.cr_elastic = self._cr(R.sigma_elastic)
        R.cr_total = self._cr(R.sigma_total)
        R.tip_sigma_elastic = np.array([r["t_el"] for r in rows])
        R.tip_sigma_total = np.array([r["t_tot"] for r in rows])
        R.tip_cr_elastic = self._cr(R.tip_sigma_elastic)
        R.tip_cr_total = self._cr(R.tip_sigma_total)
        R.fits = [tuple(r["fits"]) for r in rows]
        for suffix, k in (("", 0), ("_total", 1)):
            R["t_stress" + suffix] = np.array([r["fits"][k].t_stress for r in rows])
            R["t_mean" + suffix] = np.array([r["fits"][k].t_mean for r in rows])
            R["t_free" + suffix] = np.array([r["fits"][k].t_free for r in rows])
            R["k_fit" + suffix] = np.array([r["fits"][k].k for r in rows])
            R["cr_at_r_star" + suffix] = np.array([r["fits"][k].cr_at_r_star for r in rows])
            R["n_fit" + suffix] = np.array([r["fits"][k].n for r in rows], dtype=np.int64)
        R.ratio = np.array([r["fits"][0].ratio for r in rows])
        R.virial_check = np.array([r["check"] for r in rows])
        if self.store_atoms:
            R.atoms_elastic = np.array([r["a_el"] for r in rows])
            R.atoms_total = np.array([r["a_tot"] for r in rows])
            R.surface = np.array([r["surface"] for r in rows])
            R.incomplete = np.array([r["incomplete"] for r in rows])
        R.settings = dict(axis=self.axis, K=self.K, r0=self.r0, eta0=self.eta0,
                          virial=self.virial, bin_size=self.bin_size,
                          tip_offset=self.tip_offset, r_band=self.r_band, r_star=self.r_star,
                          line_halfwidth=self.line_halfwidth, a=self.a, area=A0)
        bad = R.virial_check[np.isfinite(R.virial_check)]
        if bad.size and bad.max() > 0.05:
            warnings.warn(
                f"StressField: the per-bond spring virials from the dumped positions differ "
                f"from LAMMPS's elastic stress by up to {100 * bad.max():.1f} % of the largest "
                f"|S|: are K = {self.K} and r0 = {self.r0} the run's bond_coeff?", stacklevel=2)

    # -- convenience ---------------------------------------------------------------
    def h5_group(self) -> dict:
        """The arrays of the /stress group (see docs/results_schema.md)."""
        R = self.results
        g = {name: np.asarray(R[name]) for name in (
            "time", "step", "tip", "speed", "ratio", "x_edges", "y_edges", "sigma_elastic",
            "sigma_total", "count", "cr_elastic", "cr_total", "tip_x_edges", "tip_y_edges",
            "tip_sigma_elastic", "tip_sigma_total", "tip_cr_elastic", "tip_cr_total",
            "t_stress", "t_mean", "t_free", "k_fit", "cr_at_r_star", "n_fit", "t_stress_total",
            "t_mean_total", "t_free_total", "k_fit_total", "cr_at_r_star_total", "n_fit_total",
            "virial_check")}
        s = R.settings
        g["attrs"] = {
            "components": "xx,yy,xy", "axis": s["axis"], "bin_size": s["bin_size"],
            "tip_offset": s["tip_offset"], "r_band": np.array(s["r_band"]),
            "r_star": s["r_star"], "line_halfwidth": s["line_halfwidth"],
            "area_rule": "A0 = sqrt(3)/2 a^2 per node; missing bonds mirrored from their "
                         "intact partner on the same lattice line (direction rule)",
            "t_stress_method": "K from sigma_perp = K Sigma22/sqrt(2 pi rho) + B sqrt(rho) "
                               "over r_band; T = r^0 coefficient of the fit T + c rho of "
                               "cr - K (Sigma11 - Sigma22)/sqrt(2 pi rho); Freund steady "
                               "mode-I field at the tip speed; elastic stress",
            "K": s["K"], "r0": s["r0"], "eta0": s["eta0"], "virial": s["virial"],
        }
        return g


# ---------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------




def _frame_index(results, frame):
    n = len(results.time)
    if n == 0:
        raise ValueError("no analysed frames")
    f = int(frame)
    if not -n <= f < n:
        raise ValueError(f"frame = {frame} is out of range: the analysis has {n} frames")
    return f % n


def plot_stress_maps(results, frame: int = -1, *, kind: str = "elastic", where: str = "tip",
                     path=None, vmax: float | None = None):
    """sigma_xx, sigma_yy, sigma_xy maps of one frame (three panels).

    Parameters
    ----------
    results : StressField.results
    frame : int
        Index into the analysed frames.
    kind : {"elastic", "total"}
    where : {"tip", "lab"}
        Tip-frame grid or lab grid.
    path : path, optional
        Write a PNG there (atomically); otherwise return the figure.
    vmax : float, optional
        Colour range +-vmax (default: the 99th percentile of |sigma|).
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if kind not in ("elastic", "total") or where not in ("tip", "lab"):
        raise ValueError(f"kind = {kind!r}, where = {where!r}: need kind 'elastic'|'total' "
                         "and where 'tip'|'lab'")
    f = _frame_index(results, frame)
    pre = "tip_" if where == "tip" else ""
    g = results[f"{pre}sigma_{kind}"][f]
    xe, ye = results[f"{pre}x_edges"], results[f"{pre}y_edges"]
    if vmax is None:
        fin = np.abs(g[np.isfinite(g)])
        vmax = float(np.percentile(fin, 99)) if fin.size else 1.0
    aspect = (ye[-1] - ye[0]) / (xe[-1] - xe[0])
    fig, axes = plt.subplots(1, 3, figsize=(10, min(9, 1.0 + 3.0 * aspect)), sharey=True)
    for k, ax in enumerate(axes):
        im = ax.pcolormesh(xe, ye, g[k], cmap="RdBu_r", vmin=-vmax, vmax=vmax, shading="flat")
        ax.set_aspect("equal")
        ax.set_title(f"sigma_{COMPONENTS[k]} ({kind})", fontsize=9)
        ax.set_xlabel("x - x_tip / a" if where == "tip" else "x / a")
    axes[0].set_ylabel("y - y_tip / a" if where == "tip" else "y / a")
    fig.colorbar(im, ax=axes, shrink=0.8, label="2D stress [K]")
    fig.suptitle(f"t = {results.time[f]:.1f}", fontsize=9)
    if path is None:
        return fig
    _atomic_savefig(fig, path)
    plt.close(fig)
    return pathlib.Path(path)


def plot_cotterell_rice(results, frame: int = -1, *, kind: str = "elastic", path=None,
                        tip_frame: bool = False, ax=None, events: Events | None = None):
    """Sign map of sigma_par - sigma_perp (dark grey > 0, light grey < 0), as the
    lower panels of the paper's noise figure, with the tip marked.

    Parameters are those of :func:`plot_stress_maps`; ``tip_frame`` draws the
    tip grid instead of the lab grid.

    Parameters
    ----------
    ax : matplotlib Axes, optional
        Draw into this panel (and return it; ``path`` is then not allowed):
        several maps side by side, as ``viscocrack reproduce``'s noise_cr.png.
    events : Events, optional
        Overlay the bonds broken up to the frame's step (red dots at their
        midpoints [a]): the crack path at that time.
    """
    import matplotlib

    if path is not None:
        if ax is not None:
            raise ValueError("plot_cotterell_rice: give path (own figure) or ax (a panel), not both")
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    if kind not in ("elastic", "total"):
        raise ValueError(f"kind = {kind!r} is not allowed: need 'elastic' or 'total'")
    f = _frame_index(results, frame)
    pre = "tip_" if tip_frame else ""
    cr = results[f"{pre}cr_{kind}"][f]
    xe, ye = results[f"{pre}x_edges"], results[f"{pre}y_edges"]
    sign = np.where(np.isfinite(cr), np.sign(cr), np.nan)
    fig = None
    if ax is None:
        aspect = (ye[-1] - ye[0]) / (xe[-1] - xe[0])
        fig, ax = plt.subplots(figsize=(3.6, min(10, 1.2 + 3.0 * aspect)))
    ax.pcolormesh(xe, ye, sign, cmap=ListedColormap(["0.85", "0.35"]), vmin=-1, vmax=1,
                  shading="flat")
    tip = np.asarray(results.tip[f], float)
    if events is not None and len(events):
        # the same rule as StressField: a bond counts as broken from its event's step on
        step = int(results.step[f])
        sel = (np.asarray(events.step) <= step if step >= 0 else
               np.asarray(events.time) <= results.time[f] + 1e-9 * max(1.0, abs(results.time[f])))
        shift = tip if tip_frame and np.all(np.isfinite(tip)) else np.zeros(2)
        ax.plot(np.asarray(events.x)[sel] - shift[0], np.asarray(events.y)[sel] - shift[1],
                ".", color="tab:red", ms=2, mew=0)
    mark = np.zeros(2) if tip_frame else tip
    if np.all(np.isfinite(mark)):
        ax.plot(*mark, "r^", ms=6, mfc="none")
    ax.set_aspect("equal")
    ax.set_xlabel("x - x_tip / a" if tip_frame else "x / a")
    ax.set_ylabel("y - y_tip / a" if tip_frame else "y / a")
    t = results.t_stress[f] if kind == "elastic" else results.t_stress_total[f]
    ax.set_title(f"sign of sigma_par - sigma_perp ({kind})\ndark > 0, light < 0; "
                 f"t = {results.time[f]:.0f}, T = {t:.3g}", fontsize=8)
    if fig is None:
        return ax
    fig.tight_layout()
    if path is None:
        return fig
    _atomic_savefig(fig, path)
    plt.close(fig)
    return pathlib.Path(path)


# ---------------------------------------------------------------------------
# HDF5 helper
# ---------------------------------------------------------------------------


def write_h5_groups(h5, groups: dict) -> None:
    """Write ``{group name: {dataset: array, ..., "attrs": {...}}}`` into an open
    ``h5py.File`` (groups must not exist yet)."""
    for name, content in groups.items():
        g = h5.create_group(name)
        for key, val in content.items():
            if key == "attrs":
                for ak, av in val.items():
                    g.attrs[ak] = "None" if av is None else av
            else:
                g.create_dataset(key, data=np.asarray(val))


def read_h5_group(h5, name: str) -> dict | None:
    """The inverse of :func:`write_h5_groups` for one group of an open ``h5py.File``:
    ``{dataset: numpy array, ..., "attrs": {...}}``, or None if there is no such group."""
    if name not in h5:
        return None
    g = h5[name]
    out = {key: g[key][()] for key in g}
    out["attrs"] = {k: (None if isinstance(v, str) and v == "None" else v)
                    for k, v in g.attrs.items()}
    return out


# ---------------------------------------------------------------------------
# the run folder
# ---------------------------------------------------------------------------


def _check_dump_complete(path):
    """(frames started, frames complete) of a text dump; only the frame layout is
    read (the numbers are parsed by the reader)."""
    with open(path, "rb") as fh:
        text = fh.read()
    if not text.strip():
        raise ValueError(f"LAMMPS dump file {str(path)!r} is empty (the run may have "
                         "died before its first dump)")
    lines = text.splitlines()
    ends = text.endswith((b"\n", b"\r"))
    started = complete = 0
    k = 0
    while k < len(lines):
        if not lines[k].startswith(b"ITEM: TIMESTEP"):
            k += 1
            continue
        started += 1
        try:
            n = int(lines[k + 3])
        except (IndexError, ValueError):
            break
        end = k + 9 + n
        if end < len(lines) or (end == len(lines) and ends):
            complete += 1
        k = end
    return started, complete


def analyze_fields(run_dir, *, frame="half", bin_size: float = 1.0, r_band=(3.0, 10.0),
                   r_star: float = 5.0, write_figures: bool = True,
                   allow_truncated: bool = False) -> dict:
    """Stress, Cotterell-Rice, energy and heat analysis of a crack run folder.

    Reads ``strip.data``, ``dump.atoms.lammpstrj``, ``events.txt``, ``log.lammps``
    and ``params.json`` (K, eta0, dt, u_th). Every input is checked before
    anything is written; figures are written to temporary names and renamed,
    so a failure leaves every existing file as it was.

    Parameters
    ----------
    run_dir : path
    frame : "half", "last" or int
        The dump frame of the reported T-stress and of the single-frame maps:
        "half" = the frame whose tip is nearest to the middle of the strip (the
        paper's figures show the crack "advanced half the length of the
        system"), "last", or an index into the dump's frames.
    bin_size, r_band, r_star
        As :class:`StressField`.
    write_figures : bool
        Write ``stress_maps.png`` (tip frame, elastic), ``stress_maps_total.png``,
        ``cotterell_rice.png``, ``energy_budget.png`` and ``heat_map.png``.
    allow_truncated : bool
        Analyse a dump whose last frame is cut off (interrupted run) by
        dropping that frame; by default it is an error.

    Returns
    -------
    dict with keys
        ``"summary"``: JSON-ready extra keys for summary.json (``t_stress_at_tip``
        and its definition, ``energy_balance_residual``, ``n_tips``, heat totals,
        temperature rise);
        ``"stress"``, ``"heat"``, ``"energy"``: ``{dataset: numpy array, "attrs":
        {...}}`` for the HDF5 groups /stress, /heat, /energy (write them with
        :func:`write_h5_groups`);
        ``"figures"``: list of the PNG paths written.

    Raises
    ------
    FileNotFoundError
        A needed file is missing (the message names it).
    ValueError
        A file is malformed or truncated (the message names it and says why).
    """
    from . import energy as en
    from .tips import crack_path

    out = pathlib.Path(run_dir)
    if not out.is_dir():
        raise FileNotFoundError(f"run folder {str(out)!r} does not exist")
    need = {"strip.data": "lattice data file", "dump.atoms.lammpstrj": "atom dump",
            "events.txt": "broken-bond event file", "log.lammps": "LAMMPS log",
            "params.json": "run parameters"}
    for name, what in need.items():
        if not (out / name).is_file():
            raise FileNotFoundError(
                f"{what} {str(out / name)!r} is missing: analyze_fields needs "
                f"{', '.join(need)} (a crack run with dump_every > 0)")
    params = json.loads((out / "params.json").read_text())
    K = float(params.get("K", 1.0))
    eta0 = float(params.get("eta0", 1.0))
    dt = float(params.get("dt", 0.05))
    u_th = float(params.get("u_th", 0.1))
    dump = out / "dump.atoms.lammpstrj"
    n_frames, n_complete = _check_dump_complete(dump)
    if n_complete < n_frames and not allow_truncated:
        raise ValueError(
            f"LAMMPS dump file {str(dump)!r} is truncated: frame {n_frames} of {n_frames} "
            "is cut off (an interrupted run?); analyze_fields(..., allow_truncated=True) "
            "drops it")
    events = read_events(out / "events.txt")
    thermo = read_thermo(out / "log.lammps")
    log_text = (out / "log.lammps").read_bytes()
    if log_text and not log_text.endswith(b"\n") and not allow_truncated:
        raise ValueError(f"LAMMPS log file {str(out / 'log.lammps')!r} is truncated (its last "
                         "line has no newline); analyze_fields(..., allow_truncated=True) "
                         "uses its complete rows")
    budget = en.energy_budget(thermo)
    u = universe(out / "strip.data", dump, dt=dt, additional_columns=list(DUMP_COLUMNS))

    track = tip_track(events, axis="y")
    sf = StressField(u, events=events, tip=track if len(track) else None, K=K, eta0=eta0,
                     bin_size=bin_size, r_band=r_band, r_star=r_star)
    sf.run()
    R = sf.results
    nf = len(R.time)
    y0 = float(u.trajectory[0].positions[:, 1].min())
    y1 = float(u.trajectory[0].positions[:, 1].max())
    if frame == "half":
        ty = R.tip[:, 1]
        if np.any(np.isfinite(ty)):
            f = int(np.nanargmin(np.abs(np.where(np.isfinite(ty), ty, np.inf) - 0.5 * (y0 + y1))))
        else:
            f = nf - 1
    elif frame == "last":
        f = nf - 1
    else:
        f = _frame_index(R, frame)

    def tip_of(k):
        return R.tip[k] if np.all(np.isfinite(R.tip[k])) else None

    hm_last = en.heat_map(u, frame=nf - 1, bin_size=bin_size, tip=tip_of(nf - 1))
    heating = en.heating_estimate(u, events=events, frame=nf - 1, eta0=eta0, u_th=u_th, K=K)
    path = crack_path(events, axis="y")
    # thermo value of the books at the last dump step
    step_last = int(R.step[-1])
    diss_thermo = math.nan
    if "Step" in thermo and "c_kb[1]" in thermo:
        hit = np.flatnonzero(thermo["Step"] == step_last)
        if hit.size:
            diss_thermo = float(thermo["c_kb[1]"][hit[0]])
    fit = R.fits[f][0]
    summary = {
        "t_stress_at_tip": _finite(fit.t_stress),
        "t_stress_definition": (
            "T = r^0 coefficient of the fit T + c r of (sigma_yy - sigma_xx) - K (Sigma11 - "
            f"Sigma22)/sqrt(2 pi rho) over the crack-line atoms {fit.r_band[0]:g} a <= r <= "
            f"{fit.r_band[1]:g} a ahead of the tip, K from sigma_xx = K Sigma22/sqrt(2 pi rho) "
            "+ B sqrt(rho), Freund steady mode-I field at the tip speed; elastic stress, "
            "per-atom area sqrt(3)/2 a^2 with the "
            "direction rule at surfaces; tip = the first intact bond, a/2 ahead of the "
            "front-most broken bond"),
        "t_stress_r_band": list(fit.r_band),
        "t_stress_band_mean": _finite(fit.t_mean),
        "t_stress_free_fit": _finite(fit.t_free),
        "t_stress_k_fit": _finite(fit.k),
        "t_stress_total_stress": _finite(R.fits[f][1].t_stress),
        "cotterell_rice_at_r_star": _finite(fit.cr_at_r_star),
        "cotterell_rice_r_star": fit.r_star,
        "t_stress_frame_time": float(R.time[f]),
        "t_stress_tip_y": _finite(R.tip[f, 1]),
        "t_stress_tip_speed_cR": _finite(fit.speed / theory.wave_speed_R(K=K)),
        "t_stress_singular_ratio": _finite(fit.ratio),
        "energy_balance_residual": _finite(budget.residual_max),
        "energy_released": _finite(budget.released_max),
        "n_tips": int(path.n_tips),
        "heat_total": _finite(hm_last.total),
        "heat_total_thermo": _finite(diss_thermo),
        "heat_frame_time": float(hm_last.time),
        "delta_T_max_lattice": _finite(heating["delta_T_max_lattice"]),
        "delta_T_max_K_PMMA": _finite(heating["delta_T_max_K"]),
        "delta_T_crack_faces_K_PMMA": _finite(heating["delta_T_faces_mean_K"]),
        "heating_peclet_PMMA": _finite(heating["peclet"]),
    }
    stress = sf.h5_group()
    stress["attrs"]["frame_reported"] = f
    heat = en.heat_h5_group(hm_last, heating)
    energy = budget.h5_group()
    figures = []
    if write_figures:
        figures.append(plot_stress_maps(R, f, kind="elastic", where="tip",
                                        path=out / "stress_maps.png"))
        figures.append(plot_stress_maps(R, f, kind="total", where="tip",
                                        path=out / "stress_maps_total.png"))
        figures.append(plot_cotterell_rice(R, f, kind="elastic", path=out / "cotterell_rice.png"))
        figures.append(en.plot_energy_budget(budget, path=out / "energy_budget.png"))
        figures.append(en.plot_heat_map(hm_last, path=out / "heat_map.png"))
    return {"summary": summary, "stress": stress, "heat": heat, "energy": energy,
            "figures": [str(p) for p in figures]}


def run_stress(run_dir, *, compute: bool = True):
    """The stress fields of a crack run folder and the frame its report is about.

    Read from the ``/stress`` group of ``results.h5`` when the run's report wrote it
    (a run with atom dumps, :func:`viscocrack.workflows.report.write_report`);
    otherwise, if the folder has an atom dump and ``compute`` is set, computed with
    :func:`analyze_fields` (``write_figures=False``: nothing is written).

    Parameters
    ----------
    run_dir : path
        A crack run folder.
    compute : bool
        Compute the fields from the dump when ``results.h5`` lacks them.

    Returns
    -------
    (results, frame, source) or None
        ``results``: the arrays of the /stress group (docs/results_schema.md) with
        attribute access, as :attr:`StressField.results` (the group's attributes in
        ``results.attrs``), so :func:`plot_cotterell_rice` and
        :func:`plot_stress_maps` take it; ``frame``: the reported frame (the one
        whose tip is nearest the middle of the strip, ``analyze_fields(frame="half")``);
        ``source``: "results.h5" or "dump". None if the run has no atom dump.

    Raises
    ------
    ValueError
        The dump exists but cannot be analysed (e.g. truncated, too few frames;
        from :func:`analyze_fields`), or results.h5's /stress lacks the reported frame.
    """
    import h5py
    from MDAnalysis.analysis.results import Results

    out = pathlib.Path(run_dir)
    group, source = None, "results.h5"
    if (out / "results.h5").is_file():
        with h5py.File(out / "results.h5", "r") as h5:
            group = read_h5_group(h5, "stress")
    if group is None:
        if not compute or not (out / "dump.atoms.lammpstrj").is_file():
            return None
        group = analyze_fields(out, write_figures=False, allow_truncated=True)["stress"]
        source = "dump"
    attrs = group.pop("attrs")
    if attrs.get("frame_reported") is None:
        raise ValueError(f"{str(out / 'results.h5')!r}: its /stress group has no "
                         "frame_reported attribute (an older report): rerun "
                         f"`viscocrack analyze {out}`")
    res = Results(**group)
    res.attrs = attrs
    return res, _frame_index(res, int(attrs["frame_reported"])), source


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else None
