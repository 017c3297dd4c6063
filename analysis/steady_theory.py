"""The exact steady state of a forced crack in the linearised viscous strip.

A forced crack cuts the crack-line bonds of a gripped strip one after another at the
speed v (see :mod:`~viscocrack.analysis.steady`).  In the linearised lattice its steady
state is a scalar Wiener-Hopf problem solved here without time stepping; the
derivation is ``docs/steady_state.md``.  The result that matters, the stretch of a
crack-line bond at the moment it is cut, is one real integral over the phase and the
modulus of the kernel

    Lambda(k) = det Z_cut(k) / det Z_int(k),

the ratio of the last Schur pivots of the glide-symmetric half strip with the
crack-line bonds cut or intact (``k`` the wavenumber along the crack, ``omega = k v``):

    log(s_cut/s_aff) = (1/pi) int_0^inf [b kap^2/(t (t^2+kap^2)) + a kap/(t^2+kap^2)] dt
                       - a(0)/2,

``a + i b = log Lambda(t)``, ``kap = K/(eta0 v)``; for eta0 = 0 (the causal limit) a
finite product over the radiation wavenumbers.  s_cut is the stretch at the cut that
:func:`~viscocrack.analysis.steady.cut_stretch` measures (s* there).

Functions
---------
:func:`cut_stretch_ratio` (s_cut/s_aff), :func:`steady_branch` (Delta(v)),
:func:`branch_minimum` (the trapping threshold Delta_c and the velocity gap),
:func:`kernel` (Lambda); the field of the same state, whether it is a free crack and
the side-branch onset v_c are in :mod:`~viscocrack.analysis.steady_field`.

The same strip as viscocrack's
----------------------------------
``W`` is viscocrack's W: the number of node columns across the strip (x), the grips
being the outermost column on each side (``grip_columns = 1``, the default), so the
physical width is :func:`~viscocrack.analysis.theory.strip_width` ``(W - 1) sqrt(3)/2``
[a].  W must be even: the crack line then runs between the columns W/2 - 1 and W/2,
where viscocrack's forced cracks cut (the glide symmetry of the strip about that line
is used).  The applied strain eps stretches each diagonal bond by ``s_aff = (3/4) eps``,
and Delta is viscocrack's :func:`~viscocrack.analysis.theory.delta` (clamped grips,
``G = (1/2)(lambda + 2 mu) eps^2 W_phys``, ``Gamma = K u_th^2/a``), so a free crack that
breaks at u_th runs steadily at v when

    Delta(v) = Delta_applied u_th / s_cut = sqrt(W - 1) / (s_cut/s_aff),

independent of u_th (the same rule as ``ForcedCrack.delta``).  Speeds are in units of
the Rayleigh speed c_R = :func:`~viscocrack.analysis.theory.wave_speed_R` = 0.5630 at
the API, in and out, as everywhere in viscocrack; ``0 < v < 1``.  Bonds are linearised
about their reference directions (the deck keeps the true directions: an O(eps)
difference, the geometric nonlinearity).  Lattice units K = m = a = 1 (K may be given).

Examples
--------
>>> r = cut_stretch_ratio(0.5, eta0=1.0, W=12)
>>> round(r, 4), round(float(steady_branch([0.5], 1.0, 12)["delta"][0]), 4)
(1.8607, 1.7825)
>>> cut_stretch_ratio(1.2, 1.0, 12)
Traceback (most recent call last):
...
ValueError: v = 1.2 is out of range: need the speed in units of c_R, 0 < v < 1
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from . import theory
from .checks import as_float, as_int, require

__all__ = ["S_AFF_PER_EPS", "kernel", "cut_stretch_ratio", "steady_branch", "branch_minimum"]

SQ3H = math.sqrt(3.0) / 2.0
#: affine stretch of a diagonal bond per unit strain eps_x: n_x^2 = 3/4
S_AFF_PER_EPS = 0.75
# an upper bound of the eigenvalues of the strip's stiffness (the bulk maximum is 6 K);
# it only sets where the quadrature stops resolving resonances
_LAMBDA_MAX = 9.0
_PERIOD = 4.0 * math.pi   # A(k) is 4 pi periodic


# ---- arguments ----------------------------------------------------------------------------

def _check(v, eta0, W, K):
    """Validated (v in lattice units, eta0, W, K); v is given in units of c_R."""
    W = as_int("", "W", W, 4, need="an even number of node columns W >= 4 (the crack line "
               "runs between the two middle columns)")
    require("", "W", W, W % 2 == 0, "an even number of node columns W >= 4 (the crack "
            "line runs between the two middle columns)")
    eta0 = as_float("", "eta0", eta0, 0.0, need="a dissipation eta0 >= 0")
    K = as_float("", "K", K, 0.0, lo_open=True, need="a spring constant K > 0")
    vs = np.atleast_1d(np.asarray(v, dtype=float))
    for x in vs:
        as_float("", "v", float(x), 0.0, 1.0, lo_open=True, hi_open=True,
                 need="the speed in units of c_R, 0 < v < 1")
    return vs * float(theory.wave_speed_R(K=K)), eta0, W, K


# ---- the kernel ---------------------------------------------------------------------------

def _blocks(k, v, eta0, K):
    """Column blocks of D(k) = K~ A(k) - (k v)^2, K~ = K - i k v eta0 (v lattice units).

    Diagonal block diag(d00, d11); D_{i,i+1} = [[o00, o01], [o01, o11]]; D_{i+1,i} has
    -o01 off the diagonal.
    """
    Kt = K - 1j * k * v * eta0
    w2 = (k * v) ** 2
    cs = np.cos(k / 2)
    return (Kt, 3 * Kt - w2, Kt * (3 - 2 * np.cos(k)) - w2, -1.5 * cs * Kt,
            -1j * SQ3H * np.sin(k / 2) * Kt, -0.5 * cs * Kt)


def _pivots(k, v, eta0, W, K):
    """The last pivot of the half strip (columns 1..W/2-1), crack line intact and cut."""
    Kt, d00, d11, o00, o01, o11 = _blocks(k, v, eta0, K)
    z00, z01, z10, z11 = d00, np.zeros_like(d00), np.zeros_like(d00), d11
    for _ in range(2, W // 2):
        det = z00 * z11 - z01 * z10
        i00, i01, i10, i11 = z11 / det, -z01 / det, -z10 / det, z00 / det
        a00, a01 = o00 * i00 - o01 * i10, o00 * i01 - o01 * i11
        a10, a11 = -o01 * i00 + o11 * i10, -o01 * i01 + o11 * i11
        z00, z01, z10, z11 = (d00 - (a00 * o00 + a01 * o01), -(a00 * o01 + a01 * o11),
                              -(a10 * o00 + a11 * o01), d11 - (a10 * o01 + a11 * o11))
    # intact: + D_{c,c+1} M, M = diag(-1, 1), the glide image U_{c+1} = M U_c;
    # cut: without the crack-line bonds' own stiffness K~ (n+n+ + n-n-) = K~ diag(3/2, 1/2)
    zi = (z00 - o00, z01 + o01, z10 - o01, z11 + o11)
    zc = (z00 - 1.5 * Kt, z01, z10, z11 - 0.5 * Kt)
    return zi, zc


def _kernel(k, v, eta0, W, K):
    zi, zc = _pivots(np.asarray(k, dtype=complex), v, eta0, W, K)
    return (zc[0] * zc[3] - zc[1] * zc[2]) / (zi[0] * zi[3] - zi[1] * zi[2])


def kernel(k, v, eta0, W, K=1.0):
    """The Wiener-Hopf kernel ``Lambda(k) = 1 - K~(k) G(k)`` of the strip.

    ``G(k)`` is the stretch of a crack-line bond under a unit force pattern
    ``e^{i k xi}`` on every crack-line bond of the intact strip, ``K~ = K - i k v eta0``.

    Parameters
    ----------
    k : array_like
        Wavenumbers along the crack [1/a] (complex: analytic continuation).
    v : float
        Crack speed [c_R], 0 < v < 1.
    eta0 : float
        Bond dissipation [sqrt(m K)], >= 0.
    W : int
        Node columns across the strip, grips included; even, >= 4.
    K : float
        Spring constant.

    Returns
    -------
    numpy.ndarray of complex
        ``Lambda(k)``: ``1/(W - 1)`` at k = 0, tending to 1 as ``|k| -> inf``.

    Examples
    --------
    >>> L = kernel([0.0, 1e4], 0.5, 1.0, 12)
    >>> round(float(1 / L[0].real), 9), round(float(abs(L[1])), 3)
    (11.0, 1.0)
    """
    (v,), eta0, W, K = _check(v, eta0, W, K)
    return _kernel(k, v, eta0, W, K)


# ---- the cut stretch ----------------------------------------------------------------------

def _nneg2(z):
    """Negative eigenvalues of a Hermitian 2x2 (entries as a tuple)."""
    det = (z[0] * z[3] - z[1] * z[2]).real
    tr = (z[0] + z[3]).real
    return np.where(det < 0, 1, np.where(tr < 0, 2, 0))


def _phase_count(t, v, W, K):
    """arg Lambda(t)/pi for eta0 -> 0+: every eigenvalue moves to mu - i0, so by
    Sylvester's law the phase counts the negative eigenvalues of the two pivots."""
    zi, zc = _pivots(np.asarray(t, dtype=complex), v, 0.0, W, K)
    return _nneg2(zi) - _nneg2(zc)


def _radiation_roots(v, W, K, rho=1e-4, nsub=400):
    """Where arg Lambda/pi jumps (zeros: modes of the cut strip, poles: of the intact
    one, at omega = k v) and by how much; the jumps are bisected to machine precision.

    A geometric grid (relative spacing rho) misses close pairs near tangencies (group
    velocity ~ v), so every local minimum of the smallest pivot eigenvalue is refined
    with nsub points.
    """
    t_hi = 1.001 * math.sqrt(_LAMBDA_MAX * K) / v
    t = np.concatenate([[0.0], np.geomspace(1e-3, t_hi, int(math.ceil(math.log(t_hi / 1e-3)
                                                                         / rho)) + 1)])
    zi, zc = _pivots(t.astype(complex), v, 0.0, W, K)
    extra = []
    for z in (zi, zc):
        tr = (z[0] + z[3]).real
        det = (z[0] * z[3] - z[1] * z[2]).real
        disc = np.sqrt(np.maximum(tr**2 - 4 * det, 0.0))
        m = np.minimum(np.abs(tr + disc), np.abs(tr - disc))
        i = np.flatnonzero((m[1:-1] <= m[:-2]) & (m[1:-1] <= m[2:])) + 1
        if len(i):
            s = np.linspace(0.0, 1.0, nsub)[1:-1]
            extra.append((t[i - 1][:, None] + (t[i + 1] - t[i - 1])[:, None] * s).ravel())
    t = np.unique(np.concatenate([t] + extra))
    N = _phase_count(t, v, W, K)
    idx = np.flatnonzero(N[1:] != N[:-1])
    lo, hi, nlo = t[idx].copy(), t[idx + 1].copy(), N[idx].copy()
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        nm = _phase_count(mid, v, W, K)
        left = nm != nlo
        hi, lo, nlo = np.where(left, mid, hi), np.where(left, lo, mid), np.where(left, nlo, nm)
    return 0.5 * (lo + hi), (N[idx + 1] - N[idx]).astype(int)


def _ratio_undamped(v, W, K):
    tj, Jj = _radiation_roots(v, W, K)
    if Jj.sum() != 0:
        raise RuntimeError(f"eta0 = 0, v = {v:g} a/time, W = {W}: the kernel's index is "
                           f"{Jj.sum()}, not 0; the factorisation does not apply")
    L0 = _kernel(np.array([0.0]), v, 0.0, W, K).real[0]
    return math.exp(-0.5 * math.log(L0) - float(np.sum(Jj * np.log(tj))))


def _omega_osc(eta0, K):
    """The largest oscillation frequency of a damped mode, max sqrt(K l - eta0^2 l^2/4)."""
    lam = np.linspace(1e-9, _LAMBDA_MAX, 4001)
    return math.sqrt(max(float((K * lam - (eta0 * lam) ** 2 / 4).max()), 0.0))


def _adaptive(f, t, tol, maxround=40):
    """Refine t until log f is linear to tol at every midpoint (resolves resonances)."""
    F = f(t)
    flag = np.ones(len(t) - 1, bool)
    for _ in range(maxround):
        idx = np.flatnonzero(flag)
        if len(idx) == 0:
            break
        tm = 0.5 * (t[idx] + t[idx + 1])
        Fm = f(tm)
        bad = np.abs(np.log(Fm / F[idx]) - 0.5 * np.log(F[idx + 1] / F[idx])) > tol
        o = np.argsort(np.concatenate([t, tm]), kind="stable")
        t, F = np.concatenate([t, tm])[o], np.concatenate([F, Fm])[o]
        pos = np.searchsorted(t, tm[bad])
        flag = np.zeros(len(t) - 1, bool)
        flag[pos - 1] = True
        flag[pos] = True
    return t, F


def _far_rule(T0, T_end, ngl=32, n_consec=8, ratio=1.08):
    """Nodes and weights for int_T0^T_end of (4 pi periodic) x (slow envelope):
    Gauss-Legendre over whole periods, the first n_consec all, then a geometric
    selection, each period weighted by the number it stands for."""
    pend = max(int(math.ceil((T_end - T0) / _PERIOD)), n_consec + 1)
    ps, p = list(range(n_consec)), n_consec
    while p < pend:
        ps.append(p)
        p = max(p + 1, int(round(p * ratio)))
    ps = np.array(sorted(set(ps + [pend])), dtype=float)
    gaps = np.diff(ps)
    c = np.empty(len(ps))
    c[0] = 1.0 if gaps[0] == 1 else 0.5 * gaps[0] + 0.5
    for m in range(1, len(ps) - 1):
        c[m] = 1.0 if gaps[m - 1] == 1 and gaps[m] == 1 else 0.5 * (gaps[m - 1] + gaps[m])
    c[-1] = 0.5 * gaps[-1] + 0.5
    x, w = np.polynomial.legendre.leggauss(ngl)
    nodes = (T0 + ps[:, None] * _PERIOD + 0.5 * (x + 1) * _PERIOD).ravel()
    return nodes, (c[:, None] * 0.5 * w * _PERIOD).ravel()


def _grids(v, eta0, W, K, tol, h0=0.05):
    """Kernel on the adaptive grid of the resonance region [0, T0]: t, Lambda, a, b."""
    T0 = (1.3 * _omega_osc(eta0, K) + 0.3) / v + 2 * _PERIOD
    t = np.linspace(0.0, T0, int(math.ceil(T0 / h0)) + 1)
    t, L = _adaptive(lambda x: _kernel(x, v, eta0, W, K), t, tol)
    a, b = np.log(np.abs(L)), np.unwrap(np.angle(L))
    if abs(b[-1] - np.angle(L[-1])) > 1e-6:
        raise RuntimeError(f"v = {v:g} a/time, eta0 = {eta0:g}, W = {W}: arg Lambda does not "
                           "return to its principal branch (nonzero index); not handled")
    T_end = 2000.0 * max(K / (eta0 * v), eta0 * _LAMBDA_MAX / v, 3.0 / v, 10.0)
    return T0, T_end, t, L, a, b


def _ratio_damped(v, eta0, W, K, tol):
    kap = K / (eta0 * v)
    T0, T_end, t, _, a, b = _grids(v, eta0, W, K, tol)
    tn, wn = _far_rule(T0, T_end)
    Ln = _kernel(tn, v, eta0, W, K)

    def integrand(tt, aa, bb):
        with np.errstate(divide="ignore", invalid="ignore"):
            return bb * kap**2 / (tt * (tt**2 + kap**2)) + aa * kap / (tt**2 + kap**2)

    g = integrand(t, a, b)
    g[0] = b[1] / t[1] + a[0] / kap          # b(t) ~ b'(0) t
    integral = np.trapezoid(g, t) + np.sum(wn * integrand(tn, np.log(np.abs(Ln)), np.angle(Ln)))
    return math.exp(integral / math.pi - 0.5 * a[0])


def cut_stretch_ratio(v, eta0, W, K=1.0, tol=1e-5):
    """``s_cut / s_aff``: the stretch of a crack-line bond at its cut over the affine one.

    ``s_cut/s_aff = Lambda_L(-i K/(eta0 v)) / Lambda_L(0)`` with ``Lambda_L`` the
    lower-half-plane factor of the kernel; the linear steady state is proportional to
    the applied strain eps, and ``s_cut = ratio * (3/4) eps`` [a].

    Parameters
    ----------
    v : float or array_like
        Crack speed(s) [c_R], 0 < v < 1.
    eta0 : float
        Bond dissipation [sqrt(m K)], >= 0; 0 is the causal undamped limit (a finite
        product over the radiation wavenumbers, about 1 s per speed at W = 50).
    W : int
        Node columns across the strip (viscocrack's W), even, >= 4.
    K : float
        Spring constant.
    tol : float
        Target of the adaptive wavenumber grid; the relative error of the result is
        about tol/10 (1e-5 gives ~1e-6).

    Returns
    -------
    float or numpy.ndarray
        Dimensionless; an array if ``v`` is one.

    Examples
    --------
    >>> [round(float(r), 4) for r in cut_stretch_ratio([0.2, 0.5], 2.0, 26)]
    [2.743, 2.252]
    """
    vl, eta0, W, K = _check(v, eta0, W, K)
    tol = as_float("", "tol", tol, 0.0, 1e-2, lo_open=True)
    out = np.array([_ratio_undamped(x, W, K) if eta0 == 0 else
                    _ratio_damped(x, eta0, W, K, tol) for x in vl])
    return float(out[0]) if np.ndim(v) == 0 else out


def steady_branch(v, eta0, W, K=1.0, tol=1e-5) -> dict:
    """The steady branch Delta(v) of the free crack (the threshold rule of viscocrack).

    A free crack breaks each crack-line bond when its stretch reaches u_th; by
    linearity it is the forced crack at ``eps = u_th / (s_cut/eps)``, so
    ``Delta(v) = sqrt(W - 1) / (s_cut/s_aff)``, for any u_th.  It is a free crack only
    where the state is self-consistent (:func:`~viscocrack.analysis.steady_field.consistency`).

    Parameters
    ----------
    v : array_like
        Speeds [c_R], 0 < v < 1.
    eta0, W, K, tol
        As in :func:`cut_stretch_ratio`.

    Returns
    -------
    dict
        ``v`` [c_R], ``ratio`` (s_cut/s_aff), ``delta`` (Delta(v)), ``strain_per_u_th``
        (the strain eps/u_th [1/a] of the free steady crack).

    Examples
    --------
    >>> b = steady_branch([0.3, 0.6], 1.0, 50)
    >>> [round(float(d), 3) for d in b["delta"]]
    [1.711, 2.035]
    """
    vs = np.atleast_1d(np.asarray(v, dtype=float))
    r = np.atleast_1d(cut_stretch_ratio(vs, eta0, W, K, tol))
    return {"v": vs, "ratio": r, "delta": math.sqrt(W - 1) / r,
            "strain_per_u_th": 1.0 / (S_AFF_PER_EPS * r)}


def branch_minimum(eta0, W, K=1.0, v_range=(0.05, 0.95), n=19, tol=1e-5):
    """The lattice-trapping threshold Delta_c (the smallest Delta of the branch) and the
    velocity gap v_gap (the speed where Delta(v) has its minimum).

    The branch is sampled at n speeds in ``v_range`` and its smallest sample refined by
    a bounded scalar minimisation (to ~1e-4 c_R).  At a minimum at an end of the range
    the range's end is returned (a bound, not a gap).

    Parameters
    ----------
    eta0, W, K, tol
        As in :func:`cut_stretch_ratio`.
    v_range : (float, float)
        Speeds searched [c_R], inside (0, 1).
    n : int
        Samples of the coarse scan, >= 3.

    Returns
    -------
    delta_c : float
    v_gap : float
        [c_R].

    Examples
    --------
    >>> d, vg = branch_minimum(1.0, 26)
    >>> round(d, 3), round(vg, 2)
    (1.699, 0.29)
    """
    n = as_int("", "n", n, 3)
    lo, hi = (float(x) for x in v_range)
    require("", "v_range", v_range, lo < hi, "(lo, hi) with lo < hi, inside 0 < v < 1")
    vs = np.linspace(lo, hi, n)
    d = steady_branch(vs, eta0, W, K, tol)["delta"]
    k = int(np.argmin(d))
    if k in (0, n - 1):
        return float(d[k]), float(vs[k])
    res = minimize_scalar(lambda x: float(steady_branch([x], eta0, W, K, tol)["delta"][0]),
                          bounds=(vs[k - 1], vs[k + 1]), method="bounded",
                          options={"xatol": 1e-4})
    return float(min(res.fun, d[k])), float(res.x if res.fun <= d[k] else vs[k])
