"""The T-stress of a running crack, fitted on the crack-line atoms ahead of its tip.

Cotterell-Rice quantity and T-stress
------------------------------------
With the crack along y, ``sigma_par = sigma_yy`` and ``sigma_perp = sigma_xx``;
``cr = sigma_par - sigma_perp`` is mapped on the grids (its sign is the lower
panels of the paper's noise figure). Ahead of a tip moving at v the steady
singular field alone gives ``sigma_par / sigma_perp = R(v) > 1``
(:func:`viscocrack.analysis.theory.dynamic_crack_line_ratio`), so a raw sign
map reads "unstable" near any fast tip. The T-stress is therefore fitted
(:func:`fit_t_stress`) on the crack-line atoms ahead of the tip (``|x - x_tip|
<= line_halfwidth``, ``r_band[0] <= y - y_tip <= r_band[1]``, default 3 a to 10 a):

1. ``K`` from the least-squares fit ``sigma_perp_i = K Sigma_22(theta_i, v) /
   sqrt(2 pi rho_i) + B sqrt(rho_i)`` (the singular term and the next term of
   the crack-line expansion), with ``(rho_i, theta_i)`` the atom's polar
   coordinates about the tip and ``Sigma`` Freund's steady mode-I angular
   functions at the measured tip speed (:func:`~viscocrack.analysis.theory.mode_I_angular_stress`;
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

"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import theory

__all__ = ["TStressFit", "fit_t_stress"]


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
    cR = theory.rayleigh_root(theory.wave_speed_L() if c_L is None else c_L,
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
