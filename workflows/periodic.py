"""Fully periodic triangular lattices: bulk tests, waves, energy and MPI checks.

Paper orientation (one bond direction along y): ``nx`` columns a*sqrt(3)/2 apart
in x, ``ny`` nodes a apart in y, odd columns shifted by a/2.  ``nx`` must be even
for the shift pattern to close across the periodic x boundary.  Every node has
six bonds; there are 3*nx*ny bonds in all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PeriodicLattice", "build_periodic"]

SQRT3 = np.sqrt(3.0)


@dataclass(frozen=True)
class PeriodicLattice:
    """Positions (N, 2), bonds (M, 2) of 0-based index pairs, box lengths (Lx, Ly)."""

    nx: int
    ny: int
    a: float
    positions: np.ndarray
    bonds: np.ndarray
    box: tuple[float, float]


def build_periodic(nx: int, ny: int, a: float = 1.0, strain: tuple[float, float] = (0.0, 0.0)
                   ) -> PeriodicLattice:
    """Build the lattice, optionally under the affine strain (eps_xx, eps_yy).

    Parameters
    ----------
    nx, ny : int
        Columns (even, >= 4) and nodes per column (>= 4).
    a : float
        Lattice spacing [length].
    strain : (float, float)
        Affine normal strains applied to positions and box [dimensionless].
    """
    if int(nx) != nx or nx < 4 or nx % 2:
        raise ValueError(f"nx = {nx} is out of range: need an even integer nx >= 4")
    if int(ny) != ny or ny < 4:
        raise ValueError(f"ny = {ny} is out of range: need an integer ny >= 4")
    if not a > 0:
        raise ValueError(f"a = {a} is out of range: need a > 0")
    nx, ny = int(nx), int(ny)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    i, j = i.ravel(), j.ravel()
    idx = lambda ii, jj: (ii % nx) * ny + (jj % ny)  # noqa: E731
    x = i * a * SQRT3 / 2
    y = (j + 0.5 * (i % 2)) * a
    # up, and the two bonds to the next column (which sits a/2 higher for even i)
    up = np.stack([idx(i, j), idx(i, j + 1)], axis=1)
    lo = np.where(i % 2 == 0, j, j + 1)
    right_a = np.stack([idx(i, j), idx(i + 1, lo - 1)], axis=1)
    right_b = np.stack([idx(i, j), idx(i + 1, lo)], axis=1)
    bonds = np.sort(np.concatenate([up, right_a, right_b]), axis=1)
    ex, ey = strain
    pos = np.stack([x * (1 + ex), y * (1 + ey)], axis=1)
    box = (float(nx * a * SQRT3 / 2 * (1 + ex)), float(ny * a * (1 + ey)))
    return PeriodicLattice(nx, ny, float(a), pos, bonds, box)


