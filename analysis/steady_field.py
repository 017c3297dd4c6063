"""Every bond's stretch in the steady state of a forced crack, and whether that state is
a free crack: the field behind :func:`~viscocrack.analysis.steady_theory.cut_stretch_ratio`.

With the cut stretch known, every displacement follows from the same half-strip solve
(``docs/steady_state.md``, section 7): :func:`steady_field` gives the stretch history of
each bond class, :func:`consistency` asks whether any other bond reaches the cut
stretch first (a forced state that is no free crack), :func:`side_branch_onset` finds
the first speed where one does, v_c.  Conventions (W, speeds in c_R, Delta) are those
of :mod:`~viscocrack.analysis.steady_theory`.

Examples
--------
>>> c = consistency(0.7, 1.0, 8)
>>> c.consistent
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import erfc

from .checks import as_float, require
from .steady_theory import (S_AFF_PER_EPS, SQ3H, _blocks, _check, _far_rule, _grids, _kernel,
                            branch_minimum, cut_stretch_ratio)

__all__ = ["steady_field", "Consistency", "consistency", "side_branch_onset"]


def _bond_classes(W):
    """Bond classes of the left half (the right half is the glide image): ``('d', i, s)``
    the diagonal between columns i and i+1 with unit vector (sqrt3/2, s/2), i = 0..W/2-1
    (W/2-1: the crack line); ``('v', i, 0)`` the vertical bonds of column i."""
    c = W // 2 - 1
    return [("d", i, s) for i in range(c + 1) for s in (1, -1)] + \
        [("v", i, 0) for i in range(1, c + 1)]


def _half_solve(k, v, eta0, W, K):
    """Displacements of the columns 1..W/2-1 for unit crack-line forces (block LU)."""
    k = np.asarray(k, dtype=complex)
    n, c = k.shape[0], W // 2 - 1
    _, d00, d11, o00, o01, o11 = _blocks(k, v, eta0, K)
    Dd = np.zeros((n, 2, 2), complex)
    Dd[:, 0, 0], Dd[:, 1, 1] = d00, d11
    Do = np.zeros((n, 2, 2), complex)
    Do[:, 0, 0], Do[:, 1, 1], Do[:, 0, 1], Do[:, 1, 0] = o00, o11, o01, o01
    Du = Do.copy()
    Du[:, 0, 1] = Du[:, 1, 0] = -o01
    DoM = Do.copy()
    DoM[:, :, 0] *= -1                     # D_{c,c+1} M
    e = np.exp(0.25j * k)
    r = np.zeros((n, 2), complex)
    Zi = np.zeros((c, n, 2, 2), complex)
    y = np.zeros((n, c, 2), complex)
    for m in range(c):
        Z = Dd if m == 0 else Dd - Du @ Zi[m - 1] @ Do
        if m == c - 1:
            Z = Z + DoM
            # the force -h on column c, h = e^{ik/4} n+ + e^{-ik/4} n-
            r = np.stack([-SQ3H * (e + 1 / e), -0.5 * (e - 1 / e)], axis=1)
        rhs = r if m == 0 else r - np.einsum("nij,nj->ni", Du @ Zi[m - 1], y[:, m - 1])
        Zi[m] = np.linalg.inv(Z)
        y[:, m] = rhs
        r = np.zeros((n, 2), complex)
    U = np.zeros((n, c, 2), complex)
    U[:, c - 1] = np.einsum("nij,nj->ni", Zi[c - 1], y[:, c - 1])
    for m in range(c - 2, -1, -1):
        U[:, m] = np.einsum("nij,nj->ni", Zi[m], y[:, m] - np.einsum("nij,nj->ni", Do, U[:, m + 1]))
    return U


def _responses(k, U, W):
    """Stretch responses R_b(k) of the left-half bond classes."""
    k = np.asarray(k, dtype=complex)
    c = W // 2 - 1
    Uf = np.zeros((len(k), c + 2, 2), complex)      # columns 0..c+1, 0 the grip
    Uf[:, 1:c + 1] = U
    Uf[:, c + 1, 0], Uf[:, c + 1, 1] = -U[:, c - 1, 0], U[:, c - 1, 1]
    bonds = _bond_classes(W)
    R = np.zeros((len(k), len(bonds)), complex)
    saff = np.zeros(len(bonds))
    for j, (kind, i, s) in enumerate(bonds):
        if kind == "d":
            nv = np.array([SQ3H, 0.5 * s])
            ph = np.exp(0.25j * s * k)
            R[:, j] = ph * (Uf[:, i + 1] @ nv) - (Uf[:, i] @ nv) / ph
            saff[j] = S_AFF_PER_EPS
        else:
            R[:, j] = 2j * np.sin(k / 2) * Uf[:, i, 1]
    return bonds, R, saff


def _filon(t, xi):
    """W with sum_j W[x, j] g_j = int g e^{i t xi} dt, g piecewise linear on t."""
    h = np.diff(t)
    th = np.outer(xi, h)
    E0 = np.exp(1j * np.outer(xi, t[:-1]))
    small = np.abs(th) < 1e-3
    with np.errstate(divide="ignore", invalid="ignore"):
        eit = np.exp(1j * th)
        phi0 = np.where(small, 1 + 1j * th / 2 - th**2 / 6, (eit - 1) / (1j * th))
        phi2 = np.where(small, 0.5 + 1j * th / 3 - th**2 / 8, -1j * eit / th + (eit - 1) / th**2)
    Wm = np.zeros((len(xi), len(t)), complex)
    Wm[:, :-1] += E0 * h * (phi0 - phi2)
    Wm[:, 1:] += E0 * h * phi2
    return Wm


def _ft_linear(t, g, xi, x_small=0.5, chunk_entries=2_000_000):
    """int g(t) e^{i t xi} dt over [t_0, t_N] for g piecewise linear: summation by parts
    for |xi| >= x_small, Filon weights below."""
    out = np.empty((len(xi), g.shape[1]), complex)
    sl = np.diff(g, axis=0) / np.diff(t)[:, None]
    cj = np.zeros_like(g)
    cj[0], cj[1:-1], cj[-1] = -sl[0], sl[:-1] - sl[1:], sl[-1]
    small = np.abs(xi) < x_small
    if small.any():
        out[small] = _filon(t, xi[small]) @ g
    big = np.flatnonzero(~small)
    step = max(1, chunk_entries // len(t))
    for s in range(0, len(big), step):
        rows = big[s:s + step]
        x = xi[rows]
        E = np.exp(1j * np.outer(x, t))
        out[rows] = (E @ cj) / (x**2)[:, None] + \
            (E[:, -1:] * g[-1] - E[:, :1] * g[0]) / (1j * x)[:, None]
    return out


def _log_LL_real(tt, tg, a, b, wg, tf, af, bf, wf):
    """log Lambda_L(t - i0) at real t > 0: Plemelj, with the principal-value integrals'
    singularity subtracted."""
    KH = tg[-1]
    fb = tg * b
    da, dfb = np.gradient(a, tg), np.gradient(fb, tg)
    ia, ib = np.interp(tt, tg, a), np.interp(tt, tg, b)
    ida, idfb = np.interp(tt, tg, da), np.interp(tt, tg, dfb)
    ifb = tt * ib
    out = np.empty(len(tt), complex)
    ch = max(1, 2_000_000 // max(len(tg), 1))
    for s in range(0, len(tt), ch):
        sl = slice(s, s + ch)
        t1 = tt[sl]
        T = t1[:, None]
        den = tg[None, :] ** 2 - T**2
        close = np.abs(den) < 1e-12 * np.maximum(T**2, 1e-300)
        den = np.where(close, 1.0, den)
        Ja = np.where(close, ida[sl, None] / (2 * T), (a - ia[sl, None]) / den) @ wg
        Jb = np.where(close, idfb[sl, None] / (2 * T), (fb - ifb[sl, None]) / den) @ wg
        lg = np.log((KH - t1) / (KH + t1)) / (2 * t1)
        denf = tf[None, :] ** 2 - T**2
        Ja += ia[sl] * lg + (af / denf) @ wf
        Jb += ifb[sl] * lg + ((tf * bf) / denf) @ wf
        out[sl] = 0.5 * (ia[sl] + 1j * ib[sl]) + 1j * t1 / math.pi * Ja - Jb / math.pi
    return out


class _Field:
    """Stretch histories of all left-half bond classes at eps = 1 (eta0 > 0).

    ``Q^ = i K s_aff / (Lambda_L(0) k Lambda_U(k))``, ``R_b Q^`` inverted numerically;
    its pole at k = 0 (the far-behind change c_b of each stretch) is taken out as
    ``c_b erfc(xi/sqrt2)/2`` and added back in closed form.
    """

    def __init__(self, v, eta0, W, K, tol=1e-4, hmed=0.1):
        T0, T_end, t1, L1, _, _ = _grids(v, eta0, W, K, tol)
        KF = max(2 * T0, 200.0)           # largest k of the inverse transform
        KH = 2 * KF                       # largest k of the Plemelj integrals' grid
        t2 = np.linspace(T0, KH, int(math.ceil((KH - T0) / hmed)) + 1)[1:]
        tg = np.concatenate([t1, t2])
        Lg = np.concatenate([L1, _kernel(t2, v, eta0, W, K)])
        a, b = np.log(np.abs(Lg)), np.unwrap(np.angle(Lg))
        if abs(b[-1] - np.angle(Lg[-1])) > 1e-6:
            raise RuntimeError("arg Lambda does not return to its principal branch")
        tf, wf = _far_rule(KH, max(T_end, 4 * KH))
        Lf = _kernel(tf, v, eta0, W, K)
        af, bf = np.log(np.abs(Lf)), np.angle(Lf)
        wg = np.zeros(len(tg))
        wg[:-1] += np.diff(tg) / 2
        wg[1:] += np.diff(tg) / 2
        with np.errstate(divide="ignore", invalid="ignore"):
            gb = b / tg
        gb[0] = b[1] / tg[1]
        self.log_LL0 = 0.5 * a[0] - (np.sum(wg * gb) + np.sum(wf * bf / tf)) / math.pi
        tt = tg[tg <= KF][1:]
        LU = Lg[tg <= KF][1:] / np.exp(_log_LL_real(tt, tg, a, b, wg, tf, af, bf, wf))
        Qh = 1j * K * S_AFF_PER_EPS / (tt * np.exp(self.log_LL0) * LU)
        q_inf = K * S_AFF_PER_EPS / Lg[0].real
        self.bonds, R, self.saff = _responses(tt, _half_solve(tt, v, eta0, W, K), W)
        _, R0, _ = _responses(np.array([0.0]), _half_solve(np.array([0.0]), v, eta0, W, K), W)
        self.cb = R0[0].real * q_inf
        g = R * Qh[:, None] - self.cb * (1j * np.exp(-tt**2 / 2) / tt)[:, None]
        g0 = g[0] - (g[1] - g[0]) * tt[0] / (tt[1] - tt[0])
        self.t = np.concatenate([[0.0], tt])
        self.g = np.vstack([g0[None, :], g])

    def __call__(self, xi, cols=None):
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        cols = slice(None) if cols is None else cols
        out = _ft_linear(self.t, self.g[:, cols], xi).real / math.pi
        return out + self.saff[cols] + self.cb[cols] * 0.5 * erfc(xi[:, None] / math.sqrt(2))


def steady_field(v, eta0, W, xi, K=1.0, tol=1e-4):
    """The stretch history of every bond class of the steady state, per unit strain.

    A bond of class b with midpoint y_b has the stretch ``eps * field[:, b]`` at
    ``xi = y_b - y_tip``, its position along the crack relative to the tip (> 0 ahead).
    The right half of the strip is the glide image of the left half: the class
    ``('d', i, s)`` maps onto ``('d', W - 2 - i, -s)``, ``('v', i, 0)`` onto
    ``('v', W - 1 - i, 0)``, at ``xi + 1/2``.  The crack line (``('d', W/2 - 1, +-1)``)
    exists only ahead of the tip; behind it the value is the virtual stretch (the
    opening).

    Parameters
    ----------
    v : float
        Speed [c_R], 0 < v < 1.
    eta0 : float
        Bond dissipation, > 0.
    W, K
        As in :func:`cut_stretch_ratio`.
    xi : array_like
        Positions relative to the tip [a].
    tol : float
        Target of the wavenumber grid (values to ~1e-4 s_aff).

    Returns
    -------
    bonds : list of (kind, column, sigma)
        The left-half classes: ``('d', i, s)`` the diagonal from column i to i + 1 with
        unit vector (sqrt3/2, s/2), ``('v', i, 0)`` the vertical bonds of column i.
    field : numpy.ndarray, shape (len(xi), len(bonds))
        Linear stretch per unit strain [a].

    Examples
    --------
    >>> bonds, f = steady_field(0.7, 1.0, 8, [0.0, -400.0])
    >>> j = bonds.index(("d", 3, 1))                  # the crack line
    >>> s_cut = 0.75 * cut_stretch_ratio(0.7, 1.0, 8)
    >>> round(float(f[0, j]) / s_cut, 3), round(float(f[1, j]) / 0.75, 2)
    (1.0, 7.0)
    """
    (vl,), eta0, W, K = _check(v, eta0, W, K)
    require("", "eta0", eta0, eta0 > 0, "eta0 > 0 for the field (the undamped crack's field "
            "is not computed)")
    tol = as_float("", "tol", tol, 0.0, 1e-2, lo_open=True)
    f = _Field(vl, eta0, W, K, tol)
    return list(f.bonds), f(np.atleast_1d(np.asarray(xi, dtype=float)))


def _local_max(y, n):
    """Indices of the n largest interior local maxima (or ends) of y."""
    i = np.flatnonzero((y[1:-1] >= y[:-2]) & (y[1:-1] >= y[2:])) + 1
    i = np.concatenate([i, [0, len(y) - 1]])
    return i[np.argsort(y[i])[::-1][:n]]


@dataclass(frozen=True)
class Consistency:
    """Whether the forced steady state is a free crack (:func:`consistency`).

    Attributes
    ----------
    v : float
        Speed [c_R].
    s_cut_ratio : float
        s_cut / s_aff (closed form).
    ratio_offline, ratio_offline_tension : float
        The largest |stretch| and the largest tension of the bonds off the crack line,
        over s_cut (viscocrack's ``forced_ratio_offline`` and ``_tension``).
    offline_where : dict
        Where the largest |stretch| is: ``bond`` its class (kind, column, sigma), ``xi``
        its position along the crack from the tip [a] (> 0 ahead), ``dx`` its midpoint
        from the crack line [a] (left half; the glide image is at -dx, xi + 1/2).
    ratio_line : float
        The largest crack-line stretch ahead of the tip beyond the first minimum of S
        (xi > 0), over s_cut (viscocrack's ``forced_ratio_line``).
    slope_at_cut : float
        dS/dxi at the cut over s_aff [1/a], exact: negative when the stretch rises
        monotonically into the cut.
    consistent : bool
        Both ratios below 1, S monotone into the cut.
    """

    v: float
    s_cut_ratio: float
    ratio_offline: float
    ratio_offline_tension: float
    offline_where: dict
    ratio_line: float
    slope_at_cut: float
    consistent: bool


def consistency(v, eta0, W, K=1.0, tol=1e-4, near=12.0) -> Consistency:
    """Is the forced steady state a free crack?  No other bond may reach s_cut first.

    Scans the stretch history of every bond class over ``|xi| <= max(3 W, 40)`` (step
    ``min(0.1, v_lattice/4)`` within ``near`` of the tip, 0.25 beyond) and refines the best
    candidates.  Costs 1-15 s (W = 16 to 100; more at small v).  Needs eta0 > 0.

    Parameters
    ----------
    v : float
        Speed [c_R], 0 < v < 1.
    eta0 : float
        Bond dissipation, > 0.
    W, K
        As in :func:`cut_stretch_ratio`.
    tol : float
        Target of the field's wavenumber grid (the ratios to ~1e-4).
    near : float
        Half width of the finely scanned part around the tip [a].

    Returns
    -------
    Consistency

    Examples
    --------
    >>> c = consistency(0.7, 1.0, 8)
    >>> round(c.ratio_offline, 3), c.offline_where["bond"], c.consistent
    (0.916, ('d', 2, 1), True)
    """
    (vl,), eta0, W, K = _check(v, eta0, W, K)
    require("", "eta0", eta0, eta0 > 0, "eta0 > 0 for the field (the undamped crack's field "
            "is not computed)")
    tol = as_float("", "tol", tol, 0.0, 1e-2, lo_open=True)
    f = _Field(vl, eta0, W, K, tol)
    X = max(3 * W, 40)
    dxi = min(0.1, vl / 4)
    xin = np.arange(-near, near + dxi / 2, dxi)
    xo = np.concatenate([np.arange(-X, xin[0] - 0.125, 0.25),
                         np.arange(xin[-1] + 0.25, X + 0.125, 0.25)])
    xi = np.concatenate([xin, xo])
    o = np.argsort(xi)
    xi = xi[o]
    xi[np.abs(xi) < 1e-9] = 0.0
    F = f(xi)
    c = W // 2 - 1
    jline = f.bonds.index(("d", c, 1))
    r = cut_stretch_ratio(float(v), eta0, W, K)
    s_cut = r * S_AFF_PER_EPS
    others = [j for j, b in enumerate(f.bonds) if not (b[0] == "d" and b[1] == c)]

    def refine(j, i):
        # two zooms of 21 points: the maximum to ~dxi/100
        lo, hi = xi[max(i - 1, 0)], xi[min(i + 1, len(xi) - 1)]
        xs, fs = [], []
        for _ in range(2):
            x = np.linspace(lo, hi, 21)
            xs.append(x)
            fs.append(f(x, cols=[j])[:, 0])
            q = int(np.argmax(np.abs(fs[-1])))
            lo, hi = x[max(q - 1, 0)], x[min(q + 1, 20)]
        return np.concatenate(xs), np.concatenate(fs)

    def largest(fun, cache):
        cand = sorted(((fun(F[i, j]), j, i) for j in others for i in _local_max(fun(F[:, j]), 2)),
                      reverse=True)
        top = None
        for _, j, i in cand[:6]:
            if (j, i) not in cache:
                cache[(j, i)] = refine(j, i)
            xf, ff = cache[(j, i)]
            q = int(np.argmax(fun(ff)))
            if top is None or fun(ff[q]) > top[0]:
                top = (float(fun(ff[q])), j, float(xf[q]))
        return top

    cache = {}
    aval, aj, axi = largest(np.abs, cache)
    tval, _, _ = largest(lambda s: s, cache)
    kind, i, _ = f.bonds[aj]
    dx = ((i + 0.5) * SQ3H if kind == "d" else i * SQ3H) - (W - 1) * SQ3H / 2
    # the crack line ahead: the approach into the cut is monotone up to the first
    # minimum of S; beyond it no intact bond may reach s_cut
    S = F[xi > 0, jline]
    dmin = np.flatnonzero((S[1:-1] <= S[:-2]) & (S[1:-1] <= S[2:]))
    start = dmin[0] + 1 if len(dmin) else len(S) - 1
    monotone = bool(np.all(np.diff(S[:start + 1]) <= 0))
    ratio_line = float(S[start:].max() / s_cut)
    slope = float(K * (r - math.exp(-f.log_LL0)) / (eta0 * vl))
    ro, rt = aval / s_cut, tval / s_cut
    return Consistency(float(v), r, ro, rt, {"bond": f.bonds[aj], "xi": axi, "dx": float(dx)},
                       ratio_line, slope,
                       bool(ro < 1 and rt < 1 and ratio_line < 1 and monotone and slope < 0))


def side_branch_onset(eta0, W, K=1.0, v_from=None, step=0.1, v_max=0.95, xtol=2e-3,
                      tension=False, tol=1e-4):
    """v_c: the speed above the velocity gap at which the largest off-line stretch first
    reaches s_cut (a straight steady crack stops being self-consistent; a side branch
    starts).  The definition of ``branch_features(...)["v_c"]`` in
    :mod:`viscocrack.workflows.steady`, on the exact state.

    Scans upward from ``v_from`` in steps of ``step`` and solves ``ratio_offline = 1``
    in the first bracket (Brent, to ``xtol``).  Each step is one :func:`consistency`
    call (1-15 s).

    Parameters
    ----------
    eta0 : float
        Bond dissipation, > 0.
    W, K
        As in :func:`cut_stretch_ratio`.
    v_from : float, optional
        Where the scan starts [c_R]; default the velocity gap of :func:`branch_minimum`.
        Inconsistent speeds at the start are skipped (the limit looked for is the
        upper one).
    step, v_max : float
        Scan step and the fastest speed scanned [c_R].
    xtol : float
        Accuracy of v_c [c_R].
    tension : bool
        Use the largest tension instead of the largest |stretch| (viscocrack's break
        rule ``both`` compares |r - r0|).
    tol : float
        As in :func:`consistency`.

    Returns
    -------
    float or None
        v_c [c_R]; None if the ratio stays below 1 up to ``v_max`` (or the state is
        nowhere consistent on the scan).

    Examples
    --------
    A few minutes at W = 50 (so not run here):

    >>> round(side_branch_onset(0.5, 50), 2)  # doctest: +SKIP
    0.73
    """
    if v_from is None:
        v_from = branch_minimum(eta0, W, K)[1]
    v_from = as_float("", "v_from", v_from, 0.0, 1.0, lo_open=True, hi_open=True,
                      need="the speed in units of c_R, 0 < v < 1")
    step = as_float("", "step", step, 0.0, 0.5, lo_open=True)
    v_max = as_float("", "v_max", v_max, v_from, 1.0, hi_open=True)

    def excess(x):
        c = consistency(x, eta0, W, K, tol)
        return (c.ratio_offline_tension if tension else c.ratio_offline) - 1.0

    prev = None
    for x in np.append(np.arange(v_from, v_max, step), v_max):
        e = excess(float(x))
        if e >= 0 and prev is not None:
            return float(brentq(excess, prev, float(x), xtol=xtol))
        prev = float(x) if e < 0 else None
    return None
