"""Time-step stability of the damped triangular spring lattice.

Each linear lattice mode obeys

    u'' + c u' + w^2 u = 0,      c = (eta0/K) w^2,      0 <= w <= w_max = sqrt(6 K/m),

because the Kelvin damping matrix is eta0/K times the stiffness matrix.  This
module gives the one-step amplification matrix of a mode for the integrators we
use or compare against, their spectral radii, and the critical time step

    dt_crit = sup{ dt : rho(G(w, dt)) <= 1 (+ tiny tolerance) for all 0 < w <= w_max }.

Integrators (``integrator`` argument):

``"verlet"``
    LAMMPS velocity Verlet (``fix nve``) exactly as implemented: the damping
    force is evaluated with the HALF-STEP velocity, because forces are computed
    between the two half kicks.  State (x, v, f); 3x3 matrix; its spectrum is
    {0} plus the spectrum of the 2x2 map on (x_n, v_{n-1/2}).
``"verlet_predict"``
    Velocity Verlet with the damping force taken at the predicted velocity
    v_{n+1/2} + (dt/2) a_n = v_{n+1} + O(dt^2) (``fix nve/2d predict yes``); second
    order in dt, where ``"verlet"`` is first order.  State (x, v, f), 3x3 matrix.
``"heun"``
    Heun / explicit trapezoid / RK2 on y' = A y, y = (x, v) (the paper's
    integrator).  G = I + dt A + (dt A)^2 / 2.
``"verlet_implicit"``
    Reference only, NOT what LAMMPS does: velocity Verlet with the damping force
    taken at the full-step velocity v_{n+1} (solved implicitly; Newmark
    beta = 0, gamma = 1/2).  Used to show what the half-step evaluation costs.

Closed forms (derived in docs/stability.md, checked in tests/test_stability.py):

* verlet:  dt_crit = sqrt((eta0/K)^2 + 4/w_max^2) - eta0/K
                   = (2/w_max)(sqrt(1 + xi^2) - xi),  xi = eta0 w_max/(2K),
  i.e. exactly the central-difference guideline (which is the central-difference
  scheme with the damping on the lagged velocity v_{n-1/2}: the same scheme).
* verlet_predict: dt_crit = sqrt((2 eta0/K)^2 + 4/w_max^2) - 2 eta0/K, verlet's limit
  at twice the damping: the root that leaves the unit circle first is z = -1, where
  the predicted velocity is twice the half-step one.
* verlet_implicit: dt_crit = 2/w_max for every eta0.
* heun, eta0 = 0: no stable dt > 0 (|g|^2 = 1 + (w dt)^4/4); dt_crit returns 0.0.
* heun, 0 < eta0 <= 2K/w_max (every mode underdamped): dt_crit is the single real
  root of  h^3 - 2E h^2 + 2E^2 h - 4E/w_max^2 = 0,  E = eta0/K.
* heun, eta0 >= 2K/w_max (top modes overdamped):
  dt_crit = (2/w_max)(xi - sqrt(xi^2 - 1)).
* heun: dt_crit(eta0) is not monotone; its maximum is
  dt_crit = sqrt(2 + 2 sqrt 2)/w_max = 0.8971 at eta0 = sqrt(1 + sqrt 2) K/w_max = 0.6343.
* heun vs verlet: the limits cross at eta0 = 2K/(sqrt(15) w_max) = 0.2108, where
  dt = sqrt(12/5)/w_max = 0.6325; Heun's is smaller below, larger above.
* the mode that first goes unstable as dt grows is always w_max (for every
  integrator here, see :func:`instability_threshold`).

Units: lattice units by default (K = m = a = 1, time sqrt(m/K)).  numpy + scipy only.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from .theory import omega_max

__all__ = [
    "INTEGRATORS",
    "omega_max",
    "damping_coefficient",
    "amplification_matrix_verlet",
    "amplification_matrix_verlet_reduced",
    "amplification_matrix_verlet_implicit",
    "amplification_matrix_verlet_predict",
    "amplification_matrix_heun",
    "amplification_matrix",
    "characteristic_polynomial",
    "spectral_radius",
    "mode_spectral_radius",
    "max_spectral_radius",
    "dt_crit",
    "dt_crit_closed_form",
    "dt_central_difference",
    "instability_threshold",
    "HEUN_DT_CRIT_MAX",
    "energy_growth_per_step_heun",
    "dt_for_growth",
    "integrate_mode",
    "dt_crit_table",
    "format_dt_crit_table",
]

INTEGRATORS = ("verlet", "verlet_predict", "heun", "verlet_implicit")

#: Heun's largest critical step over all eta0 and the eta0 where it occurs, as
#: (eta0 w_max/K, dt w_max): u = sqrt(1 + sqrt 2), tau = sqrt(2 + 2 sqrt 2).
#: In lattice units eta0 = 0.6343, dt_crit = 0.8971.
HEUN_DT_CRIT_MAX = (math.sqrt(1.0 + math.sqrt(2.0)), math.sqrt(2.0 + 2.0 * math.sqrt(2.0)))

#: default tolerance on the spectral radius: "stable" means rho <= 1 + RHO_TOL
RHO_TOL = 1e-12


# --------------------------------------------------------------------------- basics


def damping_coefficient(w, eta0: float, K: float = 1.0):
    """Modal damping coefficient c = (eta0/K) w^2 (units 1/time)."""
    w = np.asarray(w, dtype=float)
    return (eta0 / K) * w * w


def _check_integrator(integrator: str) -> str:
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    return integrator


def _mat(rows):
    """Stack nested lists of broadcastable arrays into an (..., n, n) array."""
    rows = [np.broadcast_arrays(*r) for r in rows]
    shape = np.broadcast_shapes(*[r[0].shape for r in rows])
    out = np.empty(shape + (len(rows), len(rows[0])))
    for i, r in enumerate(rows):
        for j, e in enumerate(r):
            out[..., i, j] = e
    return out


# ------------------------------------------------------------- amplification matrices


def amplification_matrix_verlet(w, dt, eta0, K=1.0, m=1.0):
    """One step of LAMMPS velocity Verlet (fix nve) on one mode, state (x, v, f).

    Update rules, exactly as implemented (f is the modal force, f = m * accel.)::

        v_h     = v_n + (dt/2) f_n/m
        x_{n+1} = x_n + dt v_h
        f_{n+1} = -m w^2 x_{n+1} - m c v_h          # damping on the HALF-STEP velocity
        v_{n+1} = v_h + (dt/2) f_{n+1}/m

    Returns G with (x, v, f)_{n+1} = G (x, v, f)_n; shape (3, 3), or (..., 3, 3)
    for array ``w``.  G has rank 2 (eigenvalue 0): the next state depends on
    (x_n, v_h) only.
    """
    w = np.asarray(w, dtype=float)
    h = float(dt)
    c = damping_coefficient(w, eta0, K)
    w2 = w * w
    g = w2 * h + c  # so that a_{n+1} = -w^2 x - g v - (h g / 2) a   (a = f/m)
    # in (x, v, a) coordinates
    Ga = _mat(
        [
            [1.0, h, 0.5 * h * h],
            [-0.5 * w2 * h, 1.0 - 0.5 * h * g, 0.5 * h - 0.25 * h * h * g],
            [-w2, -g, -0.5 * h * g],
        ]
    )
    # (x, v, f) = D (x, v, a), D = diag(1, 1, m):  G_f = D G_a D^-1
    Ga[..., 2, :] *= m
    Ga[..., :, 2] /= m
    return Ga


def amplification_matrix_verlet_reduced(w, dt, eta0, K=1.0, m=1.0):
    """The same LAMMPS Verlet step as a 2x2 map on (x_n, v_{n-1/2}).

    Eliminating the full-step velocity::

        v_{n+1/2} = (1 - c dt) v_{n-1/2} - w^2 dt x_n
        x_{n+1}   = x_n + dt v_{n+1/2}

    i.e. leapfrog with the damping on the lagged half-step velocity.  Its
    eigenvalues are the nonzero eigenvalues of :func:`amplification_matrix_verlet`.
    trace = 2 - (w dt)^2 - c dt, det = 1 - c dt.  (``m`` is accepted for symmetry.)
    """
    w = np.asarray(w, dtype=float)
    h = float(dt)
    c = damping_coefficient(w, eta0, K)
    s2 = (w * h) ** 2
    return _mat([[1.0 - s2, h * (1.0 - c * h)], [-w * w * h, 1.0 - c * h]])


def amplification_matrix_verlet_predict(w, dt, eta0, K=1.0, m=1.0):
    """One step of velocity Verlet with predicted dashpot velocities, state (x, v, f).

    Update rules (``fix nve/2d predict yes``)::

        v_h     = v_n + (dt/2) f_n/m
        x_{n+1} = x_n + dt v_h
        f_{n+1} = -m w^2 x_{n+1} - m c (v_h + (dt/2) f_n/m)   # damping on the prediction
        v_{n+1} = v_h + (dt/2) f_{n+1}/m

    Characteristic polynomial (s = w dt, sigma = c dt)::

        z^3 - (2 - s^2 - 3 sigma/2) z^2 + (1 - 2 sigma) z + sigma/2
    """
    w = np.asarray(w, dtype=float)
    h = float(dt)
    c = damping_coefficient(w, eta0, K)
    w2 = w * w
    # in (x, v, a) coordinates: a_{n+1} = -w^2 x_{n+1} - c (v_n + h a_n)
    ax, av, aa = -w2, -w2 * h - c, -0.5 * w2 * h * h - c * h
    Ga = _mat(
        [
            [1.0, h, 0.5 * h * h],
            [0.5 * h * ax, 1.0 + 0.5 * h * av, 0.5 * h + 0.5 * h * aa],
            [ax, av, aa],
        ]
    )
    Ga[..., 2, :] *= m
    Ga[..., :, 2] /= m
    return Ga


def amplification_matrix_verlet_implicit(w, dt, eta0, K=1.0, m=1.0):
    """Reference scheme (NOT LAMMPS): velocity Verlet with damping at v_{n+1}.

    State (x, v) (the force is a function of the state)::

        v_h     = v_n + (dt/2) a(x_n, v_n)
        x_{n+1} = x_n + dt v_h
        v_{n+1} = (v_h - (dt/2) w^2 x_{n+1}) / (1 + c dt/2)

    Equivalent to central differences with the centred velocity; characteristic
    polynomial (1 + c dt/2) z^2 - (2 - (w dt)^2) z + (1 - c dt/2).
    """
    w = np.asarray(w, dtype=float)
    h = float(dt)
    c = damping_coefficient(w, eta0, K)
    w2 = w * w
    # x_{n+1} = X1 x + X2 v ; v_h = H1 x + H2 v
    X1, X2 = 1.0 - 0.5 * w2 * h * h, h - 0.5 * c * h * h
    H1, H2 = -0.5 * w2 * h, 1.0 - 0.5 * c * h
    den = 1.0 + 0.5 * c * h
    V1 = (H1 - 0.5 * h * w2 * X1) / den
    V2 = (H2 - 0.5 * h * w2 * X2) / den
    return _mat([[X1, X2], [V1, V2]])


def amplification_matrix_heun(w, dt, eta0, K=1.0, m=1.0):
    """Heun (explicit trapezoid, RK2) on y' = A y, y = (x, v), A = [[0,1],[-w^2,-c]].

    y* = y + dt A y;  y_{n+1} = y + (dt/2)(A y + A y*)  =>  G = I + dt A + (dt A)^2/2::

        G = [[1 - (w dt)^2/2,            dt - c dt^2/2                ],
             [-w^2 dt + c w^2 dt^2/2,    1 - c dt + (c^2 - w^2) dt^2/2]]

    (``m`` is accepted for symmetry; the mode equation does not depend on it.)
    """
    w = np.asarray(w, dtype=float)
    h = float(dt)
    c = damping_coefficient(w, eta0, K)
    w2 = w * w
    return _mat(
        [
            [1.0 - 0.5 * w2 * h * h, h - 0.5 * c * h * h],
            [-w2 * h + 0.5 * c * w2 * h * h, 1.0 - c * h + 0.5 * (c * c - w2) * h * h],
        ]
    )


_MATRICES = {
    "verlet": amplification_matrix_verlet,
    "verlet_predict": amplification_matrix_verlet_predict,
    "heun": amplification_matrix_heun,
    "verlet_implicit": amplification_matrix_verlet_implicit,
}


def amplification_matrix(integrator, w, dt, eta0, K=1.0, m=1.0):
    """Dispatch to the amplification matrix of ``integrator`` (see INTEGRATORS)."""
    return _MATRICES[_check_integrator(integrator)](w, dt, eta0, K, m)


def characteristic_polynomial(integrator, w, dt, eta0, K=1.0, m=1.0):
    """Closed-form characteristic polynomial det(z I - G), highest power first.

    verlet:           z (z^2 - (2 - s^2 - sigma) z + (1 - sigma))
    verlet_predict:   z^3 - (2 - s^2 - 3 sigma/2) z^2 + (1 - 2 sigma) z + sigma/2
    heun:             z^2 - (2 - sigma - s^2 + sigma^2/2) z + (1 - sigma + sigma^2/2
                                       - sigma s^2/2 + s^4/4)   [= |R(dt lambda)|^2 form]
    verlet_implicit:  z^2 - (2 - s^2) z / (1 + sigma/2) + (1 - sigma/2)/(1 + sigma/2)

    with s = w dt, sigma = c dt.  Returns a numpy array of coefficients.
    """
    _check_integrator(integrator)
    h = float(dt)
    s2 = (float(w) * h) ** 2
    sg = float(damping_coefficient(w, eta0, K)) * h
    if integrator == "verlet":
        return np.array([1.0, -(2.0 - s2 - sg), 1.0 - sg, 0.0])
    if integrator == "verlet_predict":
        return np.array([1.0, -(2.0 - s2 - 1.5 * sg), 1.0 - 2.0 * sg, 0.5 * sg])
    if integrator == "heun":
        # eigenvalues R(z+), R(z-), R(z) = 1 + z + z^2/2, z+- = dt * roots of
        # lambda^2 + c lambda + w^2; with p = z+ + z- = -sigma, q = z+ z- = s^2:
        # R+ + R- = 2 + p + (p^2 - 2q)/2 ;  R+ R- = 1 + p + p^2/2 + p q/2 + q^2/4
        p, q = -sg, s2
        return np.array([1.0, -(2.0 + p + 0.5 * (p * p - 2 * q)), 1.0 + p + 0.5 * p * p + 0.5 * p * q + 0.25 * q * q])
    den = 1.0 + 0.5 * sg
    return np.array([1.0, -(2.0 - s2) / den, (1.0 - 0.5 * sg) / den])


# --------------------------------------------------------------------- spectral radius


def _radius_2x2(a, b, c, d):
    """Spectral radius of 2x2 matrices [[a, b], [c, d]] (vectorised).

    Uses disc = (a - d)^2 + 4 b c instead of tr^2 - 4 det: the latter cancels
    catastrophically near a double root at z = 1 (dt -> 0 or w -> 0), giving
    errors ~sqrt(eps) = 1e-8 in rho.  For a complex pair rho = sqrt(det) exactly,
    which is also robust near double roots elsewhere (z = -1 at the undamped
    Verlet limit), where general eigenvalue solvers lose sqrt(eps).
    """
    a, b, c, d = (np.asarray(t, dtype=float) for t in (a, b, c, d))
    tr = a + d
    det = a * d - b * c
    disc = (a - d) ** 2 + 4.0 * b * c
    real = 0.5 * (np.abs(tr) + np.sqrt(np.abs(disc)))
    cplx = np.sqrt(np.abs(det))
    return np.where(disc >= 0.0, real, cplx)


def spectral_radius(G):
    """Largest |eigenvalue| of G; G may be a stack (..., n, n).

    2x2 matrices use a closed form that stays accurate near double roots;
    larger ones use numpy.linalg.eigvals.
    """
    G = np.asarray(G, dtype=float)
    if G.shape[-2:] == (2, 2):
        r = _radius_2x2(G[..., 0, 0], G[..., 0, 1], G[..., 1, 0], G[..., 1, 1])
    else:
        r = np.abs(np.linalg.eigvals(G)).max(axis=-1)
    return float(r) if np.ndim(r) == 0 else r


def mode_spectral_radius(integrator, w, dt, eta0, K=1.0, m=1.0):
    """rho(G(w, dt)) for one mode (or an array of w), vectorised.

    For "verlet" this uses the 2x2 half-step form, whose eigenvalues are the
    nonzero eigenvalues of the 3x3 (x, v, f) matrix (tested).
    """
    _check_integrator(integrator)
    if integrator == "verlet":
        G = amplification_matrix_verlet_reduced(w, dt, eta0, K, m)
    else:
        G = _MATRICES[integrator](w, dt, eta0, K, m)
    return spectral_radius(G)


def max_spectral_radius(integrator, dt, eta0, K=1.0, m=1.0, n=2049, refine=True,
                        return_w=False):
    """max over modes 0 < w <= w_max of rho(G(w, dt)).

    Dense sampling of n points on (0, w_max] (w = 0 is excluded: there the mode is
    a free translation, rho = 1 exactly, neutral), then bounded scalar refinement
    around the largest few local maxima; the endpoint w_max is always sampled.

    Note: when dt is stable, rho(w) -> 1 from below as w -> 0, so the maximum is
    ~1 and sits at the smallest sampled w; the mode that first loses stability
    as dt grows is w_max for all three integrators (see docs/stability.md).

    Returns rho_max, or (rho_max, w_at_max) if ``return_w``.
    """
    wmax = omega_max(K, m)
    ws = np.linspace(0.0, wmax, int(n))[1:]
    rho = np.asarray(mode_spectral_radius(integrator, ws, dt, eta0, K, m))
    i = int(np.argmax(rho))
    best_r, best_w = float(rho[i]), float(ws[i])
    if refine and len(ws) > 2:
        # interior local maxima, largest first
        mid, left, right = rho[1:-1], rho[:-2], rho[2:]
        # strict on at least one side: plateaus (e.g. rho = 1 for undamped Verlet) skipped
        interior = np.flatnonzero((mid >= left) & (mid >= right) & ((mid > left) | (mid > right))) + 1
        interior = interior[np.argsort(rho[interior])[::-1][:4]]
        dw = ws[1] - ws[0]
        for j in interior:
            lo, hi = max(ws[j] - dw, 0.5 * ws[0]), min(ws[j] + dw, wmax)
            res = minimize_scalar(
                lambda x: -float(mode_spectral_radius(integrator, x, dt, eta0, K, m)),
                bounds=(lo, hi), method="bounded", options={"xatol": 1e-12 * wmax},
            )
            if -res.fun > best_r:
                best_r, best_w = float(-res.fun), float(res.x)
    return (best_r, best_w) if return_w else best_r


# ----------------------------------------------------------------------- critical dt


def _first_failure(pred, hi, lo_frac=1e-7, n_scan=141, xtol=1e-14, maxiter=200):
    """Largest dt in (0, hi] with pred(dt) True before pred first turns False.

    Scans a geometric grid from hi*lo_frac to hi for the first failing dt, then
    bisects between the last passing and the first failing grid point.  Returns
    hi if pred holds on the whole grid, and bisects on (0, grid[0]] if it fails
    already at the smallest grid point.
    """
    grid = hi * np.geomspace(lo_frac, 1.0, n_scan)
    ok = np.array([pred(d) for d in grid])
    if ok.all():
        return float(hi)
    i = int(np.argmin(ok))  # first False
    lo, up = (0.0 if i == 0 else float(grid[i - 1])), float(grid[i])
    for _ in range(maxiter):
        if up - lo <= xtol * max(up, 1e-300):
            break
        mid = 0.5 * (lo + up)
        if pred(mid):
            lo = mid
        else:
            up = mid
    return lo


def dt_crit(integrator, eta0, K=1.0, m=1.0, tol=RHO_TOL, n=2049, xtol=1e-14):
    """Largest dt with rho(G(w, dt)) <= 1 + tol for every mode 0 < w <= w_max.

    Found numerically: geometric scan + bisection on dt of
    :func:`max_spectral_radius` (it does not use the closed forms, which the
    tests compare against).

    Convention for Heun at eta0 = 0: every undamped mode grows for every dt > 0
    (|g|^2 = 1 + (w dt)^4/4), so there is no stable dt; returns 0.0.  (A numerical
    bisection with tolerance tol would instead return the dt at which
    (1 + (w_max dt)^4/4)^(1/2) = 1 + tol, ~7e-4 for tol = 1e-12 -- meaningless;
    use :func:`dt_for_growth` to choose a dt by the accepted energy growth.)
    """
    _check_integrator(integrator)
    if eta0 < 0:
        raise ValueError("eta0 must be >= 0")
    if integrator == "heun" and eta0 == 0:
        return 0.0
    wmax = omega_max(K, m)

    def stable(d):
        return max_spectral_radius(integrator, d, eta0, K, m, n=n) <= 1.0 + tol

    return _first_failure(stable, hi=8.0 / wmax, xtol=xtol)


def dt_central_difference(eta0, K=1.0, m=1.0):
    """Central-difference guideline dt_c = (2/w_max)(sqrt(1 + xi^2) - xi), xi = eta0 w_max/(2K).

    This is the standard bound for central differences with stiffness-
    proportional damping evaluated on the lagged velocity -- the same recurrence
    as LAMMPS velocity Verlet with half-step damping, so it equals
    dt_crit("verlet", eta0) exactly.
    """
    wmax = omega_max(K, m)
    xi = eta0 * wmax / (2.0 * K)
    return (2.0 / wmax) * (math.sqrt(1.0 + xi * xi) - xi)


def _heun_underdamped_root(E, wmax):
    """Real root of h^3 - 2E h^2 + 2E^2 h - 4E/w_max^2 = 0 (Cardano; one real root)."""
    if E == 0:
        return 0.0
    a, b, c0 = -2.0 * E, 2.0 * E * E, -4.0 * E / (wmax * wmax)
    p = b - a * a / 3.0  # = 2E^2/3 > 0
    q = 2.0 * a ** 3 / 27.0 - a * b / 3.0 + c0  # = 20E^3/27 - 4E/w^2
    r = math.sqrt(q * q / 4.0 + p ** 3 / 27.0)
    t = np.cbrt(-q / 2.0 + r) + np.cbrt(-q / 2.0 - r)
    return float(t - a / 3.0)


def dt_crit_closed_form(integrator, eta0, K=1.0, m=1.0):
    """Closed-form critical time step (derivation in docs/stability.md).

    verlet:          sqrt(E^2 + 4/w_max^2) - E,  E = eta0/K  (= dt_central_difference)
    verlet_predict:  sqrt(4 E^2 + 4/w_max^2) - 2 E
    verlet_implicit: 2/w_max
    heun:            0 if eta0 = 0;
                     real root of h^3 - 2E h^2 + 2E^2 h = 4E/w_max^2 if eta0 <= 2K/w_max;
                     (2/w_max)(xi - sqrt(xi^2 - 1)), xi = eta0 w_max/(2K), otherwise.
    """
    _check_integrator(integrator)
    wmax = omega_max(K, m)
    E = eta0 / K
    if integrator == "verlet":
        return math.sqrt(E * E + 4.0 / (wmax * wmax)) - E
    if integrator == "verlet_predict":
        return math.sqrt(4.0 * E * E + 4.0 / (wmax * wmax)) - 2.0 * E
    if integrator == "verlet_implicit":
        return 2.0 / wmax
    xi = E * wmax / 2.0
    if xi <= 1.0:
        return _heun_underdamped_root(E, wmax)
    return (2.0 / wmax) * (xi - math.sqrt(xi * xi - 1.0))


def instability_threshold(integrator, dt, eta0, K=1.0, m=1.0):
    """Lowest unstable mode frequency w*(dt): modes 0 < w < w* have rho <= 1, w > w* grow.

    Closed forms (E = eta0/K, h = dt), ignoring the cut-off w_max:

        verlet:           w* = 2 / sqrt(h (h + 2E))
        verlet_predict:   w* = 2 / sqrt(h (h + 4E))
        verlet_implicit:  w* = 2 / h
        heun:             w* = 2 / sqrt(h (2E - h))                    if h <= E
                          w* = 2 sqrt(E / (h (h^2 - 2E h + 2E^2)))     if h >= E
                          (the first branch is the overdamped modes, real
                          dt*lambda reaching -2; the second the underdamped ones;
                          w* = 0 for eta0 = 0)

    dt_crit is the h at which w*(h) = w_max.  Vectorised in dt.
    """
    _check_integrator(integrator)
    h = np.asarray(dt, dtype=float)
    E = eta0 / K
    if integrator == "verlet":
        out = 2.0 / np.sqrt(h * (h + 2.0 * E))
    elif integrator == "verlet_predict":
        out = 2.0 / np.sqrt(h * (h + 4.0 * E))
    elif integrator == "verlet_implicit":
        out = 2.0 / h
    elif E == 0:
        out = np.zeros_like(h)
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            over = 2.0 / np.sqrt(np.abs(h * (2.0 * E - h)))
            under = 2.0 * np.sqrt(E / (h * (h * h - 2.0 * E * h + 2.0 * E * E)))
        out = np.where(h <= E, over, under)
    return float(out) if out.ndim == 0 else out


# --------------------------------------------------------------------- energy growth


def energy_growth_per_step_heun(w, dt, eta0=0.0, K=1.0, m=1.0, method="closed"):
    """Per-step energy factor |g|^2 of the least-damped eigenmode under Heun.

    method="closed":  eta0 = 0 gives 1 + (w dt)^4/4.  In general, with
        sigma = c dt, s = w dt:  underdamped (c < 2w)
            |g|^2 = 1 - sigma + sigma^2/2 - sigma s^2/2 + s^4/4,
        overdamped: max over the real roots lambda of (1 + z + z^2/2)^2, z = dt lambda.
    method="matrix":  spectral_radius(G)^2.
    method="energy":  the largest energy ratio E_{n+1}/E_n over all states, with
        E = (v^2 + w^2 x^2)/2, i.e. ||S G S^-1||_2^2, S = diag(w, 1).  At eta0 = 0
        S G S^-1 is sqrt(1 + s^4/4) times a rotation, so EVERY state gains exactly
        the factor 1 + (w dt)^4/4 per step.

    Returns the factor (growth per step = factor - 1).  Vectorised in w for "closed".
    """
    if method == "closed":
        w = np.asarray(w, dtype=float)
        h = float(dt)
        c = damping_coefficient(w, eta0, K)
        sg, s2 = c * h, (w * h) ** 2
        under = 1.0 - sg + 0.5 * sg * sg - 0.5 * sg * s2 + 0.25 * s2 * s2
        disc = c * c - 4.0 * w * w
        sq = np.sqrt(np.maximum(disc, 0.0))
        z1, z2 = h * 0.5 * (-c - sq), h * 0.5 * (-c + sq)
        over = np.maximum((1 + z1 + 0.5 * z1 * z1) ** 2, (1 + z2 + 0.5 * z2 * z2) ** 2)
        out = np.where(disc < 0.0, under, over)
        return float(out) if out.ndim == 0 else out
    G = amplification_matrix_heun(w, dt, eta0, K, m)
    if method == "matrix":
        r = spectral_radius(G)
        return r * r
    if method == "energy":
        w = float(w)
        S = np.diag([w, 1.0])
        Si = np.diag([1.0 / w, 1.0])
        return float(np.linalg.norm(S @ G @ Si, 2) ** 2)
    raise ValueError("method must be 'closed', 'matrix' or 'energy'")


def dt_for_growth(tol, integrator="heun", eta0=0.0, K=1.0, m=1.0, per="step", n=2049):
    """Largest dt whose fastest-growing mode gains at most ``tol`` energy.

    per="step": max_w rho^2 - 1 <= tol           (energy growth per time step)
    per="time": max_w (rho^2 - 1)/dt <= tol      (growth rate per unit time; over a
                run of duration T the energy grows by about exp(tol T))

    Heun, eta0 = 0, closed forms: per step dt = (4 tol)^(1/4)/w_max;
    per time dt = (4 tol/w_max^4)^(1/3).  Otherwise found by scan + bisection;
    the result is >= dt_crit (below dt_crit nothing grows).
    """
    if tol <= 0:
        raise ValueError("tol must be > 0; use dt_crit for tol = 0")
    if per not in ("step", "time"):
        raise ValueError("per must be 'step' or 'time'")
    _check_integrator(integrator)
    wmax = omega_max(K, m)
    if integrator == "heun" and eta0 == 0:
        if per == "step":
            return (4.0 * tol) ** 0.25 / wmax
        return (4.0 * tol / wmax ** 4) ** (1.0 / 3.0)

    def ok(d):
        r = max_spectral_radius(integrator, d, eta0, K, m, n=n)
        g = r * r - 1.0
        return (g if per == "step" else g / d) <= tol

    return _first_failure(ok, hi=8.0 / wmax)


# -------------------------------------------------------------- direct mode integration


def integrate_mode(integrator, w, dt, eta0, y0, n_steps, K=1.0, m=1.0):
    """Integrate one mode with the update rules themselves (no matrices).

    y0: "verlet" and "verlet_predict" (x, v, f) -- f need not be consistent with
    (x, v), as in any state of the LAMMPS loop; "heun" and "verlet_implicit" (x, v).
    Returns an array of shape (n_steps + 1, len(y0)) with the trajectory.
    """
    _check_integrator(integrator)
    w = float(w)
    h = float(dt)
    c = float(damping_coefficient(w, eta0, K))
    w2 = w * w
    y = [float(v) for v in y0]
    out = [list(y)]
    for _ in range(int(n_steps)):
        if integrator == "verlet":
            x, v, f = y
            vh = v + 0.5 * h * f / m               # fix nve initial_integrate
            x = x + h * vh
            f = -m * w2 * x - m * c * vh           # force with the half-step velocity
            v = vh + 0.5 * h * f / m               # fix nve final_integrate
            y = [x, v, f]
        elif integrator == "verlet_predict":
            x, v, f = y
            vh = v + 0.5 * h * f / m               # fix nve/2d initial_integrate
            x = x + h * vh
            f = -m * w2 * x - m * c * (vh + 0.5 * h * f / m)   # the predicted velocity
            v = vh + 0.5 * h * f / m
            y = [x, v, f]
        elif integrator == "heun":
            x, v = y
            k1x, k1v = v, -w2 * x - c * v
            xs, vs = x + h * k1x, v + h * k1v
            k2x, k2v = vs, -w2 * xs - c * vs
            y = [x + 0.5 * h * (k1x + k2x), v + 0.5 * h * (k1v + k2v)]
        else:  # verlet_implicit
            x, v = y
            vh = v + 0.5 * h * (-w2 * x - c * v)
            x = x + h * vh
            v = (vh - 0.5 * h * w2 * x) / (1.0 + 0.5 * c * h)
            y = [x, v]
        out.append(list(y))
    return np.array(out)


# ----------------------------------------------------------------------------- table


def dt_crit_table(eta0s=(0.0, 0.5, 1.0, 1.5, 2.0, 7.0), K=1.0, m=1.0, tol=RHO_TOL):
    """dt_crit(eta0) for both integrators beside the central-difference guideline.

    Returns a list of dicts with keys: eta0, xi (= eta0 w_max/2K, modal damping
    ratio of the top mode), central_difference, verlet (numerical), verlet_closed,
    heun (numerical; 0.0 at eta0 = 0 by convention), heun_closed,
    verlet_implicit (numerical; reference scheme), heun_over_verlet.
    """
    wmax = omega_max(K, m)
    rows = []
    for e in eta0s:
        e = float(e)
        v = dt_crit("verlet", e, K, m, tol)
        hn = dt_crit("heun", e, K, m, tol)
        rows.append(
            {
                "eta0": e,
                "xi": e * wmax / (2.0 * K),
                "central_difference": dt_central_difference(e, K, m),
                "verlet": v,
                "verlet_closed": dt_crit_closed_form("verlet", e, K, m),
                "heun": hn,
                "heun_closed": dt_crit_closed_form("heun", e, K, m),
                "verlet_implicit": dt_crit("verlet_implicit", e, K, m, tol),
                "heun_over_verlet": hn / v if v > 0 else float("nan"),
            }
        )
    return rows


def format_dt_crit_table(rows=None):
    """Markdown table of :func:`dt_crit_table` rows."""
    if rows is None:
        rows = dt_crit_table()
    lines = [
        "| eta0 | xi | central difference | Verlet (LAMMPS, exact) | Heun (exact) | Heun / Verlet | Verlet, implicit damping |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['eta0']:g} | {r['xi']:.4f} | {r['central_difference']:.6f} | {r['verlet']:.6f} "
            f"| {r['heun']:.6f} | {r['heun_over_verlet']:.4f} | {r['verlet_implicit']:.6f} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    print(format_dt_crit_table())
