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
``cr = sigma_par - sigma_perp`` (crack along y: sigma_yy - sigma_xx) is mapped on the
grids; the T-stress is fitted per frame on the crack-line atoms ahead of the tip
(:mod:`viscocrack.analysis.tstress`, which explains why a raw sign map is not enough).
The tip speed v at a frame is the smoothed speed of
:func:`~viscocrack.analysis.velocity.tip_velocity` (10 a window) at the frame time,
or a value given by the user.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from . import theory
from .checks import positive as _positive
from .columns import DUMP_COLUMNS
from .columns import STRESS_DASHPOT as _DASHPOT
from .columns import STRESS_TOTAL as _TOTAL
from .readers import Events, bond_indices
from .tips import TipTrack, tip_track
from .tstress import TStressFit, fit_t_stress
from .velocity import tip_velocity

__all__ = ["StressField", "affine_stress", "crack_line", "frame_index"]

COMPONENTS = ("xx", "yy", "xy")
GRIP_TYPES = (2, 3)
A0 = float(theory.area_per_node())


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
    :func:`viscocrack.analysis.theory.affine_node_stress`.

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


def _scatter_rows(index, values, n):
    """``out[index[k]] += values[k]`` for rows of ``values`` (m, c) into (n, c); bincount
    per column, many times faster than ``np.add.at`` on large frames."""
    return np.column_stack([np.bincount(index, weights=values[:, c], minlength=n)
                            for c in range(values.shape[1])]).reshape(n, values.shape[1])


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
    max_bond : float, default 1.5
        A bond of the topology whose atoms are farther apart than this (units of r0)
        is not an intact bond in that frame: an intact brittle bond is never longer
        than r0 + u_th, so such a bond broke (its event may be missing from a cut
        file) or is the seam of a moving window, whose rows re-bond as they move.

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
                 max_bond: float = 1.5,
                 verbose: bool = False):
        super().__init__(universe.trajectory, verbose=verbose)
        self._u = universe
        self.axis = axis
        self._along, self._across, self._sign = _axis(axis)
        self.K = _positive("K", K)
        self.r0 = _positive("r0", r0)
        self.max_bond = _positive("max_bond", max_bond) * self.r0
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
        self._bonds = bond_indices(universe)
        if len(self._bonds) == 0:
            raise ValueError("StressField: the universe has no bonds (need the data file's Bonds)")

    # -- setup ------------------------------------------------------------------
    def _prepare(self):
        u = self._u
        n = u.atoms.n_atoms
        self._types = _types_int(u.atoms)
        self._grip = np.isin(self._types, GRIP_TYPES)
        bonds = self._bonds    # as the universe had them when this was made
        self._bi, self._bj = bonds[:, 0], bonds[:, 1]
        # the breaks of each bond: its step, time and where (a moving window moves a
        # broken bond's atoms to the front as an intact bond of the same atom IDs, so a
        # break holds for the bond where it happened, not for its IDs forever)
        self._axis_name = "y" if self._along == 1 else "x"
        ev_b, ev_s, ev_t, ev_y = [], [], [], []
        if self.events is not None and len(self.events):
            # events -> bond rows, by sorted keys (a dict of 2.4 M bonds took 11 s)
            ids = np.asarray(u.atoms.ids, dtype=np.int64)
            order = np.argsort(ids, kind="stable")
            sid = ids[order]

            def index_of(tags):
                tags = np.asarray(tags, dtype=np.int64)
                k = np.minimum(np.searchsorted(sid, tags), len(sid) - 1)
                return order[k], sid[k] == tags

            p, okp = index_of(self.events.id1)
            q, okq = index_of(self.events.id2)
            n_at = np.int64(len(ids))
            keys = bonds[:, 0] * n_at + bonds[:, 1]    # sorted: bond_indices' rows are
            ek = np.minimum(p, q) * n_at + np.maximum(p, q)
            k = np.minimum(np.searchsorted(keys, ek), len(keys) - 1)
            found = okp & okq & (keys[k] == ek)
            ev_b, ev_s = k[found], np.asarray(self.events.step, dtype=np.int64)[found]
            ev_t = np.asarray(self.events.time, dtype=float)[found]
            ev_y = np.asarray(getattr(self.events, self._axis_name), dtype=float)[found]
            unknown = int((~found).sum())
            if unknown:
                warnings.warn(f"StressField: {unknown} broken-bond events name no bond of "
                              "the data file; they are ignored", stacklevel=2)
        self._ev_b = np.asarray(ev_b, dtype=np.int64)
        self._ev_s = np.asarray(ev_s, dtype=np.int64)
        self._ev_t = np.asarray(ev_t, dtype=float)
        self._ev_y = np.asarray(ev_y, dtype=float)
        # lattice direction offset (30 deg for the paper orientation, 0 for rotated)
        x0 = np.asarray(u.trajectory.ts.positions[:, :2], float)
        self._reach = 0.5 * float(np.ptp(x0[:, self._along]))
        d = self._bond_vectors(x0, u.trajectory.ts.dimensions)
        ang = np.arctan2(d[:, 1], d[:, 0])
        self._phase = float(np.angle(np.mean(np.exp(6j * ang)))) / 6.0
        # lab grid over the extent of every frame (+ 2 bins): a moving window's atoms
        # travel along the strip
        h = self.bin_size
        lo, hi = x0.min(axis=0), x0.max(axis=0)
        frames = slice(self.start, self.stop, self.step)
        if hasattr(u.trajectory, "xy_bounds"):
            # the 2D dump reader's extent sets up no time step per frame
            a, b = u.trajectory.xy_bounds(frames)
            if a is not None:
                lo, hi = np.minimum(lo, a), np.maximum(hi, b)
        else:
            for ts in u.trajectory[frames]:
                xs = ts.positions[:, :2]
                lo, hi = np.minimum(lo, xs.min(axis=0)), np.maximum(hi, xs.max(axis=0))
            u.trajectory[0]
        lo, hi = lo - 2 * h, hi + 2 * h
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
            # minimum image along the periodic directions only: a shrink-wrapped strip's
            # box is no period (a moving window's seam is a box length long)
            per = np.asarray(getattr(self._u, "periodic", (True, True))[:2], bool)
            ok = np.isfinite(box) & (box > 0) & per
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

    def _intact(self, x, step, time):
        """The bonds of the topology not broken by this frame: a bond is broken once an
        event names it, for as long as it is where it broke (within half the strip's
        extent along the crack: a moving window's rows come back far away)."""
        intact = np.ones(len(self._bi), dtype=bool)
        if not len(self._ev_b):
            return intact
        done = (self._ev_s <= int(step)) if step is not None else \
            (self._ev_t <= time + 1e-9 * max(1.0, abs(time)))
        b = self._ev_b[done]
        here = 0.5 * (x[self._bi[b], self._along] + x[self._bj[b], self._along])
        near = np.abs(here - self._ev_y[done]) < self._reach
        intact[b[near]] = False
        return intact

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
        intact = self._intact(x, step, float(ts.time))
        d_all = self._bond_vectors(x, ts.dimensions)
        intact &= np.hypot(d_all[:, 0], d_all[:, 1]) < self.max_bond
        bi, bj = self._bi[intact], self._bj[intact]
        d = d_all[intact]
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
        count = (np.bincount(3 * bi + cls, minlength=3 * n)
                 + np.bincount(3 * bj + cls, minlength=3 * n)).reshape(n, 3)
        # consistency of the per-bond elastic virials with LAMMPS
        S_check = _scatter_rows(bi, T_el, n) + _scatter_rows(bj, T_el, n)
        scale = float(np.max(np.abs(S_el))) if S_el.size else 0.0
        check = float(np.max(np.abs(S_check - S_el)) / scale) if scale > 0 else 0.0
        # mirror copies for directions with one intact bond
        dS_el = np.zeros((n, 3))
        dS_d = np.zeros((n, 3))
        for end in (bi, bj):
            one = count[end, cls] == 1
            dS_el += _scatter_rows(end[one], T_el[one], n)
            dS_d += _scatter_rows(end[one], T_d[one], n)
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
        # the frames' grids are stacked one kind at a time and let go: holding them and
        # the stacks at once would double the largest arrays of the analysis
        R.sigma_elastic = np.array([r.pop("g_el") for r in rows])
        R.sigma_total = np.array([r.pop("g_tot") for r in rows])
        R.count = np.array([r.pop("count") for r in rows])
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




def frame_index(results, frame):
    n = len(results.time)
    if n == 0:
        raise ValueError("no analysed frames")
    f = int(frame)
    if not -n <= f < n:
        raise ValueError(f"frame = {frame} is out of range: the analysis has {n} frames")
    return f % n


# ---------------------------------------------------------------------------
# HDF5 helper
# ---------------------------------------------------------------------------


# ---------------------------------------------------------------------------
# the run folder
# ---------------------------------------------------------------------------


