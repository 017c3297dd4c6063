"""Triangular spring-lattice strips and their LAMMPS data files.

This module builds the 2D triangular strip of the model (see ``DESIGN.md``,
"The model") and writes it as a LAMMPS data file for ``atom_style bond``.
It depends on numpy only.

Units
-----
Lengths are in the units of the lattice spacing ``a`` (lattice units: a = 1
unless ``StripParams.a`` says otherwise); masses in the units of
``StripParams.mass``. Strains are dimensionless.

Geometry
--------
Every node has an integer x-index ``i = 0 .. W-1`` and an integer y-index
``j = 0 .. L-1``; node ``n`` (0-based) is ``n = j*W + i`` and has the
LAMMPS atom ID ``n + 1``. So IDs run along x first, then along y. With
``s = sqrt(3)/2``:

``orientation="paper"`` (one lattice axis along y; the crack runs along it)
    W columns of L nodes each. Column ``i`` sits at ``x = i*s*a``; its nodes
    are ``a`` apart in y, and every odd column is shifted up by ``a/2``:
    ``y = (j + (i % 2)/2) * a``. The bottom and top edges are zig-zag
    (``y = 0`` / ``a/2`` and ``(L-1)a`` / ``(L-1/2)a``). The paper's 50 x 275
    strip is ``W=50, L=275``.

``orientation="rotated"`` (the same lattice turned by 90 degrees: one
lattice axis along x)
    L rows of W nodes each. Row ``j`` sits at ``y = j*s*a``; its nodes are
    ``a`` apart in x, and every odd row is shifted right by ``a/2``:
    ``x = (i + (j % 2)/2) * a``. W still counts nodes across (along x,
    per row) and L still counts along y (rows). A crack along y now runs
    across the lattice rows (a zig-zag path). The left and right edges are
    saw-toothed by ``a/2``.

Bonds
-----
Every nearest-neighbour pair (distance ``a`` in the reference state) is
bonded exactly once. Bonds come from an exact integer-index rule, not a
distance search. Bonds are stored 0-based, as ``(i, j)`` with ``i < j``,
sorted lexicographically.

Counts (both orientations; exact)::

    atoms  N = W*L
    bonds  M = W*(L-1) + (W-1)*(2L-1)     paper:   vertical + column-to-column
           M = L*(W-1) + (L-1)*(2W-1)     rotated: horizontal + row-to-row
             = 3*W*L - 2*W - 2*L + 1      (both; the formula is symmetric)

In the paper orientation each pair of neighbouring columns is joined by
``2L-1`` diagonal bonds; in the rotated one, each pair of neighbouring rows
by ``2W-1``.

Atom types (one type per group; grips win at the corners)
---------------------------------------------------------
====  =============  ====================================================
type  name           nodes
====  =============  ====================================================
1     bulk           all others
2     left_grip      ``i < grip_columns``
3     right_grip     ``i >= W - grip_columns``
4     bottom_edge    ``j == 0`` and not in a grip (free edge)
5     top_edge       ``j == L-1`` and not in a grip (free edge)
====  =============  ====================================================

A "column" for the grips means an x-index ``i``: in the paper orientation
a lattice column, in the rotated orientation the ``i``-th node of every row.
In an input deck: ``group left type 2``, ``group right type 3``.

Bond types
----------
All bonds have type 1, unless ``StripParams.seed_bond_type`` is True: then
the bonds that cross the centre line ``x = centre_x`` (see
:func:`bonds_crossing_centre`) have type 2, so a seed-crack step can select
them (for example ``delete_bonds`` with ``bond 2``, or a fix that acts on bond
type 2). ``centre_x`` is the midpoint of the reference x-extent. In the paper
orientation with odd W the centre line runs through a column of nodes and
crosses no bond, so ``seed_bond_type=True`` needs an even W there. In the
rotated orientation the line never passes through a node. Either way,
``2L-1`` bonds cross it.

Pre-strain
----------
``prestrain = eps > 0`` applies the affine uniaxial strain ``eps_x = eps``,
``eps_y = 0`` about the centre line:
``x -> centre_x + (1 + eps) * (x - centre_x)``, ``y -> y``. The centre line
stays where it is. A bond with unit reference direction ``n`` then has the
length ``a*sqrt((1+eps)**2 n_x**2 + n_y**2)``. Its stretch (new length - a)
is the largest for the bonds with the largest ``n_x**2`` (3/4 paper, 1 rotated);
see :func:`affine_bond_stretch`.

Box
---
The data file's box is the (pre-strained) x-y extent of the atoms plus
``box_margin * a`` on each of the four sides (default 5 a). It is
non-periodic in x and y (use ``boundary f f p``; atoms that leave a fixed
boundary are lost). z is ``-0.5 .. 0.5`` with every z = 0 (``dimension 2``).
The margin has to take whatever the run adds beyond the pre-strained state:
bulging free edges, opening crack faces, and any further grip travel. A deck
that moves the grips by ``dx`` during the run needs ``box_margin*a > dx``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from viscocrack.analysis import checks

__all__ = [
    "ATOM_TYPES",
    "BOND_TYPE_BULK",
    "BOND_TYPE_HELD",
    "BOND_TYPE_SEED",
    "N_ATOM_TYPES",
    "ORIENTATIONS",
    "Strip",
    "StripParams",
    "affine_bond_stretch",
    "bonds_crossing_centre",
    "build_strip",
    "centre_x",
    "expected_counts",
    "max_prestrain",
]

#: Atom type of each group (see the module docstring).
ATOM_TYPES: dict[str, int] = {
    "bulk": 1,
    "left_grip": 2,
    "right_grip": 3,
    "bottom_edge": 4,
    "top_edge": 5,
}
#: Number of atom types declared in the data file.
N_ATOM_TYPES = len(ATOM_TYPES)
#: Bond type of ordinary bonds.
BOND_TYPE_BULK = 1
#: Bond type of the bonds that cross the centre line when ``seed_bond_type``.
BOND_TYPE_SEED = 2
#: Bond type of the bonds next to the grips when ``held_columns`` > 0 (they hold).
BOND_TYPE_HELD = 3
#: Allowed values of ``StripParams.orientation``.
ORIENTATIONS = ("paper", "rotated")

Orientation = Literal["paper", "rotated"]

_S = math.sqrt(3.0) / 2.0
# Largest n_x**2 over the three bond directions of each orientation:
# paper (0, 1), (±s, 1/2) -> 3/4; rotated (1, 0), (1/2, ±s) -> 1.
_MAX_NX2 = {"paper": 0.75, "rotated": 1.0}


# ---------------------------------------------------------------------------
# Physics formulas
# ---------------------------------------------------------------------------


def affine_bond_stretch(a, eps, nx2):
    """Stretch of a bond under the affine uniaxial strain ``eps_x = eps``.

    Parameters
    ----------
    a : float or array_like
        Reference bond length (length units).
    eps : float or array_like
        Uniaxial strain ``eps_x`` (dimensionless); ``eps_y = 0``.
    nx2 : float or array_like
        Square of the x component of the bond's unit reference direction.

    Returns
    -------
    float or numpy.ndarray
        ``a*sqrt((1+eps)**2 nx2 + 1 - nx2) - a`` (length units), in a form
        that does not cancel for small strains. Roughly ``a*eps*nx2``.
    """
    eps = np.asarray(eps, dtype=float)
    g = (2.0 * eps + eps**2) * np.asarray(nx2, dtype=float)
    out = np.asarray(a, dtype=float) * g / (np.sqrt(1.0 + g) + 1.0)
    return float(out) if np.ndim(out) == 0 else out


def max_prestrain(a, u_th, orientation):
    """Strain at which the most stretched bond reaches the threshold.

    Parameters
    ----------
    a : float
        Lattice spacing (length units).
    u_th : float
        Breaking threshold on ``|r - r0|`` (length units).
    orientation : {"paper", "rotated"}
        Lattice orientation.

    Returns
    -------
    float
        ``eps_max`` such that ``affine_bond_stretch(a, eps_max, nx2_max) == u_th``,
        where ``nx2_max`` is 3/4 (paper) or 1 (rotated). A pre-strain must be
        strictly smaller.
    """
    nx2 = _MAX_NX2[orientation]
    q = (1.0 + u_th / a) ** 2
    return math.sqrt((q - 1.0 + nx2) / nx2) - 1.0


def expected_counts(W, L, orientation="paper"):
    """Closed-form atom and bond counts of a strip.

    Parameters
    ----------
    W, L : int
        Nodes across (x) and along (y).
    orientation : {"paper", "rotated"}
        Lattice orientation. Both give the same counts.

    Returns
    -------
    (int, int)
        ``N = W*L`` atoms and ``M = 3*W*L - 2*W - 2*L + 1`` bonds. That is
        ``W*(L-1) + (W-1)*(2L-1)`` in the paper orientation and
        ``L*(W-1) + (L-1)*(2W-1)`` in the rotated one.
    """
    if orientation == "paper":
        n_bonds = W * (L - 1) + (W - 1) * (2 * L - 1)
    elif orientation == "rotated":
        n_bonds = L * (W - 1) + (L - 1) * (2 * W - 1)
    else:
        raise ValueError(
            f"orientation = {orientation!r} is not allowed: need one of {ORIENTATIONS}"
        )
    return W * L, n_bonds


# ---------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------


def _bad(name, value, need):
    return checks.fail("StripParams", name, value, need)


def _as_int(name, value, need):
    return checks.as_int("StripParams", name, value, need=need)


def _as_float(name, value, need):
    return checks.as_float("StripParams", name, value, need=need)


@dataclass(frozen=True)
class StripParams:
    """Parameters of a triangular strip; validated at construction.

    Every invalid value raises ``ValueError`` with a message that names the
    field, its value and the allowed range, e.g.
    ``StripParams.W = 3 is out of range: need an integer W >= 4``.

    Parameters
    ----------
    W : int
        Nodes across the strip (x), ``W >= 4``.
    L : int
        Nodes along the strip (y), ``L >= 4``.
    a : float, default 1.0
        Lattice spacing = bond rest length r0 (length units), ``a > 0``.
    orientation : {"paper", "rotated"}, default "paper"
        ``"paper"``: one lattice axis along y (W columns of L nodes).
        ``"rotated"``: one lattice axis along x (L rows of W nodes).
    grip_columns : int, default 1
        Number of edge columns (x-indices) in each grip, ``>= 1``. At least
        two free columns must stay between the grips:
        ``grip_columns <= (W - 2) // 2``.
    prestrain : float, default 0.0
        Affine uniaxial strain ``eps_x`` (dimensionless), ``eps_y = 0``.
        0 means unstrained. It must satisfy ``0 <= prestrain < max_prestrain``
        (the most stretched bond stays below ``u_th``).
    u_th : float, default 0.1
        Bond breaking threshold on ``|r - r0|`` (length units, not a
        fraction of a), ``u_th > 0``. The paper uses ``0.1 a``.
    mass : float, default 1.0
        Mass of every node (mass units), ``mass > 0``.
    seed_bond_type : bool, default False
        If True, the bonds that cross the centre line ``x = centre_x`` get
        bond type 2 (all others type 1) so that a seed-crack step can select
        them. In the paper orientation this needs an even W.
    held_columns : int, default 0
        Bonds with an atom in the ``held_columns`` columns next to either grip get bond
        type 3 (a deck can make them unbreakable, so that the grips hold); crack-line
        bonds stay type 2.  ``0 <= held_columns``, and at least two columns between.
    box_margin : float, default 5.0
        Empty space between the atoms and each face of the x-y box, in units
        of ``a``, ``box_margin > 0``.
    """

    W: int
    L: int
    a: float = 1.0
    orientation: Orientation = "paper"
    grip_columns: int = 1
    prestrain: float = 0.0
    u_th: float = 0.1
    mass: float = 1.0
    seed_bond_type: bool = False
    held_columns: int = 0
    box_margin: float = 5.0

    def __post_init__(self):
        def set_(name, value):  # store the normalised value (frozen dataclass)
            object.__setattr__(self, name, value)

        W = _as_int("W", self.W, "an integer W >= 4")
        if W < 4:
            raise _bad("W", W, "an integer W >= 4")
        L = _as_int("L", self.L, "an integer L >= 4")
        if L < 4:
            raise _bad("L", L, "an integer L >= 4")
        set_("W", W)
        set_("L", L)

        a = _as_float("a", self.a, "a finite a > 0 (length units)")
        if a <= 0.0:
            raise _bad("a", a, "a finite a > 0 (length units)")
        set_("a", a)

        if self.orientation not in ORIENTATIONS:
            raise ValueError(
                f"StripParams.orientation = {self.orientation!r} is not allowed: "
                f"need one of {ORIENTATIONS}"
            )

        g_max = (W - 2) // 2
        need = (
            f"an integer 1 <= grip_columns <= (W - 2) // 2 = {g_max} for W = {W} "
            "(at least 2 free columns between the grips)"
        )
        g = _as_int("grip_columns", self.grip_columns, need)
        if not 1 <= g <= g_max:
            raise _bad("grip_columns", g, need)
        set_("grip_columns", g)

        u_th = _as_float("u_th", self.u_th, "a finite u_th > 0 (length units)")
        if u_th <= 0.0:
            raise _bad("u_th", u_th, "a finite u_th > 0 (length units)")
        set_("u_th", u_th)

        eps_max = max_prestrain(a, u_th, self.orientation)
        need = (
            f"0 <= prestrain < {eps_max:.6g}: 0 is unstrained, and at "
            f"{eps_max:.6g} the most stretched bond ({self.orientation} "
            f"orientation) reaches u_th = {u_th:g}"
        )
        eps = _as_float("prestrain", self.prestrain, need)
        if eps < 0.0:
            raise _bad("prestrain", eps, need)
        stretch = affine_bond_stretch(a, eps, _MAX_NX2[self.orientation])
        if stretch >= u_th:
            raise ValueError(
                f"StripParams.prestrain = {eps!r} is out of range: it stretches "
                f"the most stretched bond by {stretch:.6g} >= u_th = {u_th:g}, "
                f"so those bonds would break at once; need {need}"
            )
        set_("prestrain", eps)

        mass = _as_float("mass", self.mass, "a finite mass > 0 (mass units)")
        if mass <= 0.0:
            raise _bad("mass", mass, "a finite mass > 0 (mass units)")
        set_("mass", mass)

        if not isinstance(self.seed_bond_type, (bool, np.bool_)):
            raise ValueError(
                f"StripParams.seed_bond_type = {self.seed_bond_type!r} is not "
                "allowed: need True or False"
            )
        set_("seed_bond_type", bool(self.seed_bond_type))
        if self.seed_bond_type and self.orientation == "paper" and W % 2:
            raise ValueError(
                f"StripParams.W = {W} is out of range: need an even W when "
                "seed_bond_type=True in the paper orientation (with odd W the "
                "centre line runs through a column of nodes and crosses no bond)"
            )

        g_held = (W - 2) // 2 - g - 1
        need = (f"an integer 0 <= held_columns <= {max(g_held, 0)} (two free columns between "
                f"the held bands for W = {W}, grip_columns = {g})")
        held = _as_int("held_columns", self.held_columns, need)
        if not 0 <= held <= max(g_held, 0):
            raise _bad("held_columns", held, need)
        set_("held_columns", held)

        margin = _as_float(
            "box_margin", self.box_margin, "a finite box_margin > 0 (units of a)"
        )
        if margin <= 0.0:
            raise _bad("box_margin", margin, "a finite box_margin > 0 (units of a)")
        set_("box_margin", margin)

    @property
    def n_atoms(self) -> int:
        """Number of nodes, ``W*L``."""
        return expected_counts(self.W, self.L, self.orientation)[0]

    @property
    def n_bonds(self) -> int:
        """Number of bonds, ``3*W*L - 2*W - 2*L + 1``."""
        return expected_counts(self.W, self.L, self.orientation)[1]

    @property
    def max_prestrain(self) -> float:
        """Exclusive upper bound on ``prestrain`` (see :func:`max_prestrain`)."""
        return max_prestrain(self.a, self.u_th, self.orientation)

    @property
    def max_bond_stretch(self) -> float:
        """Largest bond stretch (length units) caused by the pre-strain."""
        return affine_bond_stretch(self.a, self.prestrain, _MAX_NX2[self.orientation])


# ---------------------------------------------------------------------------
# Strip
# ---------------------------------------------------------------------------


def _frozen(array):
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Strip:
    """A built strip: nodes, bonds, types and box. Arrays are read-only.

    Attributes
    ----------
    params : StripParams
        The parameters it was built from.
    positions : numpy.ndarray, shape (N, 2)
        Node positions (length units), pre-strained if ``params.prestrain > 0``.
    reference_positions : numpy.ndarray, shape (N, 2)
        Unstrained node positions (length units); every bond has length ``a``.
    column, row : numpy.ndarray of int, shape (N,)
        x-index ``i`` and y-index ``j`` of each node (node ``n = j*W + i``).
    types : numpy.ndarray of int, shape (N,)
        Atom types 1..5 (see :data:`ATOM_TYPES`).
    bonds : numpy.ndarray of int, shape (M, 2)
        0-based node pairs ``(i, j)``, ``i < j``, sorted, each bond once.
    bond_types : numpy.ndarray of int, shape (M,)
        1, or 2 for the bonds crossing the centre line when
        ``params.seed_bond_type``.
    box : numpy.ndarray, shape (3, 2)
        ``[[xlo, xhi], [ylo, yhi], [zlo, zhi]]`` (length units) of the data file.
    centre_x : float
        x of the centre line (length units); pre-strain leaves it in place.
    """

    params: StripParams
    positions: np.ndarray
    reference_positions: np.ndarray
    column: np.ndarray
    row: np.ndarray
    types: np.ndarray
    bonds: np.ndarray
    bond_types: np.ndarray
    box: np.ndarray
    centre_x: float

    def __post_init__(self):
        n = self.positions.shape[0]
        if self.positions.shape != (n, 2) or self.reference_positions.shape != (n, 2):
            raise ValueError("Strip: positions and reference_positions must be (N, 2)")
        for name in ("column", "row", "types"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"Strip: {name} must have shape ({n},)")
        m = self.bonds.shape[0]
        if self.bonds.shape != (m, 2) or self.bond_types.shape != (m,):
            raise ValueError("Strip: bonds must be (M, 2) and bond_types (M,)")
        if self.box.shape != (3, 2):
            raise ValueError("Strip: box must be (3, 2)")

    @property
    def n_atoms(self) -> int:
        """Number of nodes N."""
        return int(self.positions.shape[0])

    @property
    def n_bonds(self) -> int:
        """Number of bonds M."""
        return int(self.bonds.shape[0])

    @property
    def ids(self) -> np.ndarray:
        """LAMMPS atom IDs, ``1..N`` (node ``n`` has ID ``n + 1``)."""
        return np.arange(1, self.n_atoms + 1)

    def mask(self, name: str) -> np.ndarray:
        """Boolean membership (N,) of group ``name`` (a key of :data:`ATOM_TYPES`)."""
        try:
            t = ATOM_TYPES[name]
        except KeyError:
            raise ValueError(
                f"group {name!r} is not known: need one of {tuple(ATOM_TYPES)}"
            ) from None
        return self.types == t

    def group(self, name: str) -> np.ndarray:
        """0-based node indices of group ``name`` (a key of :data:`ATOM_TYPES`)."""
        return np.flatnonzero(self.mask(name))

    @property
    def groups(self) -> dict[str, np.ndarray]:
        """All groups: name -> 0-based node indices."""
        return {name: self.group(name) for name in ATOM_TYPES}


def _node_grid(p):
    """x-index, y-index and reference positions of all nodes."""
    W, L, a = p.W, p.L, p.a
    i, j = (g.ravel() for g in np.meshgrid(np.arange(W), np.arange(L), indexing="xy"))
    if p.orientation == "paper":
        x = i * (_S * a)
        y = (j + 0.5 * (i % 2)) * a
    else:
        x = (i + 0.5 * (j % 2)) * a
        y = j * (_S * a)
    return i, j, np.column_stack([x, y])


def _bond_pairs(p):
    """Nearest-neighbour pairs from the integer-index rule.

    Work in line coordinates: ``q`` numbers the lattice lines (columns in the
    paper orientation, rows in the rotated one), ``0 <= q < Q``, and ``k``
    the node along a line, ``0 <= k < P``, spacing ``a``; odd lines are
    shifted by ``+a/2`` along the line. Bonds: ``(k, q)-(k+1, q)`` along a
    line; ``(k, q)-(k, q+1)`` between lines; and ``(k, q)-(k-1, q+1)`` for
    even q or ``(k, q)-(k+1, q+1)`` for odd q.
    """
    W, L = p.W, p.L
    if p.orientation == "paper":
        P, Q = L, W

        def node(k, q):
            return k * W + q

    else:
        P, Q = W, L

        def node(k, q):
            return q * W + k

    k, q = (g.ravel() for g in np.meshgrid(np.arange(P), np.arange(Q), indexing="ij"))
    parts = []
    sel = k < P - 1
    parts.append((node(k[sel], q[sel]), node(k[sel] + 1, q[sel])))
    sel = q < Q - 1
    parts.append((node(k[sel], q[sel]), node(k[sel], q[sel] + 1)))
    sel = (q < Q - 1) & (q % 2 == 0) & (k >= 1)
    parts.append((node(k[sel], q[sel]), node(k[sel] - 1, q[sel] + 1)))
    sel = (q < Q - 1) & (q % 2 == 1) & (k <= P - 2)
    parts.append((node(k[sel], q[sel]), node(k[sel] + 1, q[sel] + 1)))
    first = np.concatenate([u for u, _ in parts])
    second = np.concatenate([v for _, v in parts])
    bonds = np.column_stack([np.minimum(first, second), np.maximum(first, second)])
    order = np.lexsort((bonds[:, 1], bonds[:, 0]))
    return bonds[order].astype(np.int64)


def _crossing(reference_positions, bonds, x_c):
    x = reference_positions[:, 0]
    return np.flatnonzero((x[bonds[:, 0]] - x_c) * (x[bonds[:, 1]] - x_c) < 0.0)


def build_strip(params: StripParams) -> Strip:
    """Build the strip described by ``params``.

    Parameters
    ----------
    params : StripParams
        Validated parameters.

    Returns
    -------
    Strip
        Nodes (pre-strained about ``centre_x`` if ``params.prestrain > 0``),
        bonds, atom and bond types, and the box (atom extent plus
        ``box_margin * a`` on each x-y side, z = -0.5 .. 0.5).
    """
    if not isinstance(params, StripParams):
        raise TypeError(f"build_strip needs a StripParams, got {type(params).__name__}")
    p = params
    i, j, ref = _node_grid(p)
    bonds = _bond_pairs(p)

    types = np.full(p.n_atoms, ATOM_TYPES["bulk"], dtype=np.int64)
    types[j == 0] = ATOM_TYPES["bottom_edge"]
    types[j == p.L - 1] = ATOM_TYPES["top_edge"]
    types[i < p.grip_columns] = ATOM_TYPES["left_grip"]
    types[i >= p.W - p.grip_columns] = ATOM_TYPES["right_grip"]

    x_c = 0.5 * (float(ref[:, 0].min()) + float(ref[:, 0].max()))
    pos = ref.copy()
    if p.prestrain > 0.0:
        pos[:, 0] = x_c + (1.0 + p.prestrain) * (ref[:, 0] - x_c)

    bond_types = np.full(len(bonds), BOND_TYPE_BULK, dtype=np.int64)
    if p.held_columns:
        near = (i < p.grip_columns + p.held_columns) | (i >= p.W - p.grip_columns - p.held_columns)
        bond_types[near[bonds[:, 0]] | near[bonds[:, 1]]] = BOND_TYPE_HELD
    if p.seed_bond_type:
        bond_types[_crossing(ref, bonds, x_c)] = BOND_TYPE_SEED

    m = p.box_margin * p.a
    box = np.array(
        [
            [pos[:, 0].min() - m, pos[:, 0].max() + m],
            [pos[:, 1].min() - m, pos[:, 1].max() + m],
            [-0.5, 0.5],
        ]
    )
    return Strip(
        params=p,
        positions=_frozen(pos),
        reference_positions=_frozen(ref),
        column=_frozen(i.astype(np.int64)),
        row=_frozen(j.astype(np.int64)),
        types=_frozen(types),
        bonds=_frozen(bonds),
        bond_types=_frozen(bond_types),
        box=_frozen(box),
        centre_x=x_c,
    )


def centre_x(strip: Strip) -> float:
    """x of the strip's centre line (length units): mid reference x-extent."""
    return strip.centre_x


def bonds_crossing_centre(strip: Strip) -> np.ndarray:
    """Indices (into ``strip.bonds``) of the bonds crossing ``x = centre_x``.

    A bond crosses when its two ends lie strictly on opposite sides of the
    line in the reference state (the same holds after the pre-strain, which is
    centred on the line). There are ``2L-1`` such bonds, except in the paper
    orientation with odd W, where the line runs through a column and none
    cross.

    Parameters
    ----------
    strip : Strip

    Returns
    -------
    numpy.ndarray of int
        Sorted bond indices.
    """
    return _crossing(strip.reference_positions, strip.bonds, strip.centre_x)
