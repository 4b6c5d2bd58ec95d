"""Beck & Longuski (1994): small-angle 3-1-2 Euler angles and inertial velocity
of a spinning body under constant body-fixed torques and forces.

The approximating model (the one these closed forms solve exactly):

* Euler's equations with the gyroscopic term of the third dropped (Eq. 3),
  so ``omega_z = tau = M_z t / I_z + omega_z0`` (Eqs. 2, 4);
* small-angle 3-1-2 kinematics, Eq. 22
  (``phi_x' = omega_x + phi_y omega_z``, ``phi_y' = omega_y - phi_x omega_z``,
  ``phi_z' = omega_z``);
* inertial acceleration through the linearised attitude matrix of Eq. 48,
  ``a = A f / m``.

It is ``numerical.propagate(..., model="small-angle")``. The angles give
``R_NB = Rz(phi_z) Rx(phi_x) Ry(phi_y)`` (Eq. 47, :func:`rotations.dcm_from_euler312`),
which maps body components to inertial components.

Symbols (paper): ``lambda = I_z/M_z`` (Eq. 24, s^2), ``k_x = (I_z - I_y)/I_x``,
``k_y = (I_z - I_x)/I_y`` (Eq. 5b), ``k = sqrt(k_x k_y)`` (Eq. 5c),
``rho = k lambda`` (Eq. 7), ``mu = lambda + rho``, ``kappa = lambda - rho``
(Eq. 36), ``Omega = omega_x sqrt(k_y) + i omega_y sqrt(k_x)`` (Eq. 5a with
the square roots as corrected in the papers' errata 5), ``F`` (Eq. 8),
``k_1, k_2`` (Eq. 31). All of ``lambda, rho, mu, kappa`` are signed, so one
set of formulas serves spin-up (``M_z > 0``) and spin-down (``M_z < 0``,
Eqs. 18-19, 39, 77), and ``tau`` may pass through zero.

Generalisation beyond the paper: a body spinning about its minor axis
(``I_z < I_x, I_y``, both ``k_x, k_y < 0``) is handled with
``Omega = omega_x sqrt|k_y| + i omega_y sqrt|k_x|`` and ``rho = -k lambda``.
Spin about the intermediate axis (``k_x k_y < 0``) is refused.

Corrections to the printed equations (each checked against integration of
the small-angle model, see ``tests/analytic/test_thrusting.py``):

* Eq. 9 and Eq. 27 hold with ``Omega_0`` read as ``Omega(tau0) exp(-i rho tau0^2/2)``
  and ``phi_0`` as ``phi(tau0) exp(+i lambda tau0^2/2)`` (as printed they
  only hold for ``tau0 = 0``); Eqs. 34, 53 are consistent with this reading.
* Eq. 84 integrates ``dv_z/dt`` over ``tau``: ``dt = lambda d tau``, so
  ``v_z = v_z0 + lambda (i/2m)[f* int phi - f int phi*] + (f_z/m) lambda (tau - tau0)``;
  likewise Eq. 85 is ``v_z = v_z0 + (f_z/m) t`` (printed without the ``lambda``).
* Eq. 82 has the wrong sign (see :func:`rigidspin.special.chirp.int_i_dn`).

References
----------
R. A. Beck, J. M. Longuski, "Analytic solution for the velocity of a rigid
body during spinning-up maneuvers", AIAA (1994), Eqs. 2-85.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from scipy.integrate import cumulative_trapezoid

from ..special.chirp import chirp_int_j0, i_0, i_n, int_j0, j_0
from .spinup import zero_order

__all__ = [
    "euler_angles",
    "velocity",
    "small_angle_warnings",
    "attitude_error_estimate",
    "angular_velocity",
    "SMALL_ANGLE_THRESHOLD",
]

#: |phi_x|, |phi_y| (rad) above which the small-angle model is flagged.
#: The neglected terms of Eq. 21 -> 22 are relatively O(phi^2/2) (cos phi ~ 1,
#: tan phi ~ phi) and ``phi_y omega_x`` against ``omega_z``; at 0.1 rad the
#: relative truncation is about 0.5 %.
SMALL_ANGLE_THRESHOLD = 0.1


class _Params(NamedTuple):
    lam: float
    rho: float
    mu: float
    kappa: float
    k1: float
    k2: float
    sx: float
    sy: float
    F: complex
    tau0: float


def _params(inertia, torque, omega0) -> _Params:
    Ix, Iy, Iz = (float(v) for v in np.asarray(inertia, dtype=float).reshape(3))
    Mx, My, Mz = (float(v) for v in np.asarray(torque, dtype=float).reshape(3))
    if not (Ix > 0 and Iy > 0 and Iz > 0):
        raise ValueError(f"inertia must be positive, got {(Ix, Iy, Iz)}")
    if Mz == 0.0 or not np.isfinite(Mz):
        raise ValueError(
            "Beck & Longuski's solution needs a nonzero axial torque M_z "
            f"(it uses tau = omega_z as the independent variable); got M_z = {Mz}"
        )
    kx = (Iz - Iy) / Ix  # Eq. 5b
    ky = (Iz - Ix) / Iy
    if not kx * ky > 0:
        raise ValueError(
            "the spin axis z must be the major or the minor principal axis "
            f"(k_x k_y > 0); got k_x = {kx:.6g}, k_y = {ky:.6g}"
        )
    sigma = 1.0 if kx > 0 else -1.0
    sx, sy = np.sqrt(abs(kx)), np.sqrt(abs(ky))
    k = sx * sy  # Eq. 5c
    lam = Iz / Mz  # Eq. 24, lambda (s^2)
    rho = sigma * k * lam  # Eq. 7, rho = k I_z / M_z
    mu = lam + rho  # Eq. 36
    kappa = lam - rho
    k1 = 0.5 * (1.0 / sy + 1.0 / sx)  # Eq. 31: (sqrt k_x + sqrt k_y)/(2k)
    k2 = 0.5 * (1.0 / sy - 1.0 / sx)  # Eq. 31: (sqrt k_x - sqrt k_y)/(2k)
    # Eq. 8 (with erratum 5): F = (M_x/I_x) lambda sqrt(k_y) + i (M_y/I_y) lambda sqrt(k_x)
    F = lam * (Mx / Ix * sy + 1j * My / Iy * sx)
    tau0 = float(np.asarray(omega0, dtype=float).reshape(3)[2])
    return _Params(lam, rho, mu, kappa, k1, k2, sx, sy, F, tau0)


def _times(t):
    t = np.asarray(t, dtype=float)
    scalar = t.ndim == 0
    t = np.atleast_1d(t)
    if t.ndim != 1:
        raise ValueError("t must be a scalar or a 1-D array of times (s)")
    if not np.all(np.isfinite(t)):
        raise ValueError("t must be finite")
    return t, scalar


class _Core(NamedTuple):
    p: _Params
    tau: NDArray
    t: NDArray
    A1: complex
    Cphi: complex
    phiz: NDArray
    phi: NDArray
    J: dict  # J_0(tau; a, b) and J_0(tau0; a, b) for (a, b) = (mu, rho), (kappa, -rho)


def _core(t, inertia, torque, omega0, euler0, fresnel) -> _Core:
    p = _params(inertia, torque, omega0)
    w0 = np.asarray(omega0, dtype=float).reshape(3)
    e0 = np.asarray(euler0, dtype=float).reshape(3)
    lam, rho, mu, kappa = p.lam, p.rho, p.mu, p.kappa
    tau0 = p.tau0
    tau = tau0 + t / lam  # Eq. 4: tau = (M_z/I_z) t + omega_z0
    I0 = lambda x, a: i_0(x, a, fresnel=fresnel)  # noqa: E731  Eq. 20
    # Eq. 5a (erratum 5): Omega(tau0)
    Om0 = w0[0] * p.sy + 1j * w0[1] * p.sx
    # Eq. 9 (tau0 != 0 reading): Omega = e^{i rho tau^2/2} [A1 + F I0(tau; rho)],
    # A1 = Omega(tau0) e^{-i rho tau0^2/2} - F I0(tau0; rho)  (the bracket of Eq. 34)
    A1 = Om0 * np.exp(-0.5j * rho * tau0 * tau0) - p.F * complex(I0(np.array(tau0), rho))
    # Eq. 27 (tau0 != 0 reading): phi = e^{-i lam tau^2/2} [C_phi + lam I_phi(tau0, tau)]
    Cphi = (e0[0] + 1j * e0[1]) * np.exp(0.5j * lam * tau0 * tau0)
    t0a = np.array([tau0])

    def diff(fun, *args):
        return fun(tau, *args) - fun(t0a, *args)[0]

    J = {}
    for ab in ((mu, rho), (kappa, -rho)):
        J[ab] = (j_0(tau, *ab), complex(j_0(t0a, *ab)[0]))
    # Eq. 34: I_phi1 = A1 I0*(tau0, tau; mu) + F J0(tau0, tau; mu, rho)
    Iphi1 = A1 * diff(I0, -mu) + p.F * (J[mu, rho][0] - J[mu, rho][1])
    # Eq. 35: I_phi2 = A1* I0*(tau0, tau; kappa) + F* J0*(tau0, tau; -kappa, rho)
    #   with J0*(tau0, tau; -kappa, rho) = int e^{i kappa u^2/2} I0(u; -rho) du = j_0(., kappa, -rho)
    Iphi2 = np.conj(A1) * diff(I0, -kappa) + np.conj(p.F) * (J[kappa, -rho][0] - J[kappa, -rho][1])
    # Eq. 30
    Iphi = p.k1 * Iphi1 + p.k2 * Iphi2
    # Eq. 27
    phi = np.exp(-0.5j * lam * tau * tau) * (Cphi + lam * Iphi)
    # Eq. 23: phi_z = lam (tau^2 - tau0^2)/2 + phi_z0 = phi_z0 + t (tau + tau0)/2
    phiz = e0[2] + 0.5 * t * (tau + tau0)
    return _Core(p, tau, t, A1, Cphi, phiz, phi, J)


def euler_angles(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    euler0: ArrayLike = (0.0, 0.0, 0.0),
    *,
    fresnel: str = "exact",
) -> NDArray[np.float64]:
    """Small-angle 3-1-2 Euler angles (Beck & Longuski Eqs. 23-45).

    Parameters
    ----------
    t : array_like, shape (N,) or scalar
        Times since the initial state, s (any sign allowed; the solution is
        analytic in t).
    inertia : array_like, shape (3,)
        Principal moments ``I_x, I_y, I_z``, kg m^2; z is the spin axis
        (major or minor axis).
    torque : array_like, shape (3,)
        Constant body-fixed torque ``M_x, M_y, M_z``, N m, ``M_z != 0``.
    omega0 : array_like, shape (3,)
        Initial body rates ``omega_x, omega_y, omega_z``, rad/s.
    euler0 : array_like, shape (3,)
        Initial angles ``phi_x, phi_y, phi_z``, rad (``phi_x, phi_y`` small).
    fresnel : {"exact", "boersma"}
        Fresnel integral for the ``I_0`` terms: exact, or Boersma's
        approximation (Eqs. 58-61, ~1e-9) for fidelity to the paper.

    Returns
    -------
    ndarray, shape (N, 3) (or (3,) for scalar t)
        ``[phi_x, phi_y, phi_z]`` in rad; ``R_NB = Rz(phi_z) Rx(phi_x) Ry(phi_y)``
        (Eq. 47) maps body to inertial components.

    Raises
    ------
    ValueError
        ``M_z = 0``, intermediate-axis spin, non-positive inertia.

    Notes
    -----
    Exact solution of the small-angle model (Eqs. 3, 22); check the result
    with :func:`small_angle_warnings`.
    """
    tt, scalar = _times(t)
    c = _core(tt, inertia, torque, omega0, euler0, fresnel)
    out = np.stack([c.phi.real, c.phi.imag, c.phiz], axis=-1)
    return out[0] if scalar else out


def velocity(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    force: ArrayLike,
    mass: float,
    omega0: ArrayLike,
    euler0: ArrayLike = (0.0, 0.0, 0.0),
    v0: ArrayLike = (0.0, 0.0, 0.0),
    *,
    fresnel: str = "exact",
    vz: str = "full",
) -> NDArray[np.float64]:
    """Inertial velocity of the thrusting spinning body (Beck & Longuski Eqs. 50-85).

    Parameters
    ----------
    t : array_like, shape (N,) or scalar
        Times since the initial state, s.
    inertia, torque, omega0, euler0 :
        As in :func:`euler_angles` (kg m^2, N m, rad/s, rad).
    force : array_like, shape (3,)
        Constant body-fixed force ``f_x, f_y, f_z``, N.
    mass : float
        Mass, kg (> 0).
    v0 : array_like, shape (3,)
        Initial inertial velocity, m/s.
    fresnel : {"exact", "boersma"}
        Fresnel integral used for the ``I_0`` terms (see :func:`euler_angles`).
    vz : {"full", "eq85"}
        Axial velocity: ``"full"`` keeps the small-angle coupling terms of
        Eq. 84 (``phi`` integrated in closed form); ``"eq85"`` is the
        approximation ``v_z = v_z0 + (f_z/m) t`` of Eq. 85.

    Returns
    -------
    ndarray, shape (N, 3) (or (3,) for scalar t)
        Inertial velocity, m/s, in the frame the Euler angles are measured from.
    """
    if vz not in ("full", "eq85"):
        raise ValueError(f"vz must be 'full' or 'eq85', got {vz!r}")
    if fresnel not in ("exact", "boersma"):
        raise ValueError(f"fresnel must be 'exact' or 'boersma', got {fresnel!r}")
    if mass is None or not float(mass) > 0:
        raise ValueError(f"mass must be positive, got {mass!r}")
    m = float(mass)
    tt, scalar = _times(t)
    c = _core(tt, inertia, torque, omega0, euler0, fresnel)
    p = c.p
    lam, rho, mu, kappa = p.lam, p.rho, p.mu, p.kappa
    tau, tau0 = c.tau, p.tau0
    fb = np.asarray(force, dtype=float).reshape(3)
    f = fb[0] + 1j * fb[1]  # Eq. 49
    fz = fb[2]
    vv0 = np.asarray(v0, dtype=float).reshape(3)
    e0 = np.asarray(euler0, dtype=float).reshape(3)
    I0 = lambda x, a: i_0(x, a, fresnel=fresnel)  # noqa: E731
    t0a = np.array([tau0])
    dtau = tt / lam  # tau - tau0

    def diff(fun, *args):
        return fun(tau, *args) - fun(t0a, *args)[0]

    # exp(i phi_z0) exp(-i lam tau0^2/2): common factor of Eqs. 52-53
    ph0 = np.exp(1j * e0[2] - 0.5j * lam * tau0 * tau0)
    # Eq. 52: int e^{i phi_z} du = ph0 I0*(tau0, tau; lam)
    int_ephiz = ph0 * diff(I0, -lam)

    # Eq. 54 with Eqs. 34-35: int_{tau0}^{tau} I_phi(tau0, u) du
    def int_I0_two_point(a):
        # int_{tau0}^{tau} [I0(u;a) - I0(tau0;a)] du, K0(x) = x I0(x) - I1(x) (Eqs. 55-57)
        def K0(x, a):
            return x * I0(x, a) - i_n(x, a, 1)

        return diff(K0, a) - dtau * I0(t0a, a)[0]

    def int_J0_two_point(a, b):
        # int_{tau0}^{tau} [J0(u;a,b) - J0(tau0;a,b)] du  (integral of J0, Eqs. 78-82)
        Jt, Jt0 = c.J[a, b]
        L = int_j0(tau, a, b, j0=Jt) - int_j0(t0a, a, b, j0=np.array([Jt0]))[0]
        return L - dtau * Jt0

    A1, F = c.A1, p.F
    int_Iphi = p.k1 * (A1 * int_I0_two_point(-mu) + F * int_J0_two_point(mu, rho)) + p.k2 * (
        np.conj(A1) * int_I0_two_point(-kappa) + np.conj(F) * int_J0_two_point(kappa, -rho)
    )
    # Eq. 53: int phi e^{i phi_z} du = ph0 [phi_0 (tau - tau0) + lam int I_phi du]
    int_phi_ephiz = ph0 * (c.Cphi * dtau + lam * int_Iphi)
    # Eq. 50 (lam d tau = dt)
    vxy = (vv0[0] + 1j * vv0[1]) + (f / m) * lam * int_ephiz - 1j * (fz / m) * lam * int_phi_ephiz

    if vz == "eq85":
        # Eq. 85 (with lam (tau - tau0) = t)
        vzz = vv0[2] + fz / m * tt
    else:
        # Eq. 84: int_{tau0}^{tau} phi(u) du, phi = e^{-i lam u^2/2} [C_phi + lam I_phi(tau0, u)]
        E_lam = diff(I0, lam)  # int e^{-i lam u^2/2} du

        def S(a):
            # int e^{-i lam u^2/2} [I0(u;a) - I0(tau0;a)] du = J0(.; -lam, a) two-point - I0(tau0;a) E_lam
            return diff(j_0, -lam, a) - I0(t0a, a)[0] * E_lam

        def T(a, b):
            # int e^{-i lam u^2/2} [J0(u;a,b) - J0(tau0;a,b)] du
            return diff(chirp_int_j0, lam, a, b) - c.J[a, b][1] * E_lam

        int_e_Iphi = p.k1 * (A1 * S(-mu) + F * T(mu, rho)) + p.k2 * (
            np.conj(A1) * S(-kappa) + np.conj(F) * T(kappa, -rho)
        )
        Phi = c.Cphi * E_lam + lam * int_e_Iphi
        # Eq. 84 (dt = lam d tau): v_z = v_z0 + lam (i/2m)[f* Phi - f Phi*] + (f_z/m) t
        #   (i/2)(f* Phi - f Phi*) = -Im(f* Phi)
        vzz = vv0[2] - (lam / m) * np.imag(np.conj(f) * Phi) + fz / m * tt
    out = np.stack([vxy.real, vxy.imag, vzz], axis=-1)
    return out[0] if scalar else out


def small_angle_warnings(
    angles: ArrayLike, threshold: float = SMALL_ANGLE_THRESHOLD
) -> list[str]:
    """Warnings when the small-angle assumption of Eq. 22 is stretched.

    Parameters
    ----------
    angles : array_like, shape (N, 3) or (3,)
        ``[phi_x, phi_y, phi_z]`` (rad), e.g. from :func:`euler_angles`.
    threshold : float
        Largest acceptable ``|phi_x|``, ``|phi_y|`` (rad); default 0.1 rad,
        where the neglected ``1 - cos`` and ``tan - identity`` terms of Eq. 21
        are about 0.5 % of the kept ones.

    Returns
    -------
    list of str
        Empty when ``max |phi_x|, |phi_y| <= threshold``.
    """
    a = np.atleast_2d(np.asarray(angles, dtype=float))
    out: list[str] = []
    if not np.all(np.isfinite(a)):
        out.append("non-finite Euler angles: the small-angle solution is not valid")
        return out
    for j, name in ((0, "phi_x"), (1, "phi_y")):
        mx = float(np.max(np.abs(a[:, j]))) if a.size else 0.0
        if mx > threshold:
            out.append(
                f"small-angle assumption (Beck & Longuski Eq. 22) stretched: max |{name}| = "
                f"{mx:.3g} rad > {threshold:g} rad; attitude and velocity errors grow "
                f"like {name}^2"
            )
    return out


def angular_velocity(
    t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike
) -> NDArray[np.float64]:
    """Body rates of the model, Beck & Longuski Eq. 9 (= Tsiotras & Longuski Eq. 6), rad/s.

    Delegates to :func:`rigidspin.analytic.spinup.zero_order`; shape (N, 3).
    """
    return zero_order(t, inertia, torque, omega0)


def attitude_error_estimate(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    euler0: ArrayLike = (0.0, 0.0, 0.0),
    *,
    n_grid: int | None = None,
) -> NDArray[np.float64]:
    """First-order estimate of the attitude error of the small-angle solution, rad.

    Not a bound: a perturbation estimate of the dominant, secular error, the
    drift of ``phi_z``. Relative to the full equations the model drops

    * in the ``phi_z`` rate of Eq. 21,
      ``(omega_z cos phi_y - omega_x sin phi_y) sec phi_x - omega_z
      ~ omega_z (phi_x^2 - phi_y^2)/2 - omega_x phi_y``;
    * in Eq. 1c, ``d omega_z/dt`` gains ``(I_x - I_y) omega_x omega_y / I_z``
      (dropped in Eq. 3c), which integrates twice into ``phi_z``.

    Both are evaluated along the analytic solution and integrated
    (trapezoid on an internal grid fine enough for the nutation):
    ``delta phi_z(t) = int [omega_z (phi_x^2 - phi_y^2)/2 - omega_x phi_y] dt
    + int int (I_x - I_y) omega_x omega_y / I_z dt dt``.
    The errors in ``phi_x, phi_y`` are of third order and not included.
    On the Galileo case and on random cases with ``|phi| <= 0.07`` rad it
    matches the measured error against tight integration of the full
    equations to within a few per cent (tests).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s.
    inertia, torque, omega0, euler0 :
        As in :func:`euler_angles`.
    n_grid : int, optional
        Points of the internal grid (default: 6 per radian of nutation phase,
        at least 1001).

    Returns
    -------
    ndarray, shape (N,)
        ``|delta phi_z(t)|``, rad.
    """
    tt, scalar = _times(t)
    if np.any(tt < 0):
        raise ValueError("attitude_error_estimate needs times t >= 0")
    p = _params(inertia, torque, omega0)
    Ix, Iy, Iz = (float(v) for v in np.asarray(inertia, dtype=float).reshape(3))
    hi = float(tt.max()) if tt.size else 0.0
    tau_hi = p.tau0 + hi / p.lam
    # nutation phase ~ mu tau^2/2 (Eq. 34 kernel); 6 points per radian (trapezoid, ~1e-2 relative)
    phase = abs(p.mu) * max(abs(p.tau0), abs(tau_hi)) * abs(tau_hi - p.tau0)
    n = n_grid or int(max(1001, 6 * np.ceil(phase)))
    g = np.linspace(0.0, hi, n)
    ang = euler_angles(g, inertia, torque, omega0, euler0)
    w = zero_order(g, inertia, torque, omega0)
    rate = w[:, 2] * (ang[:, 0] ** 2 - ang[:, 1] ** 2) / 2 - w[:, 0] * ang[:, 1]
    dwz = cumulative_trapezoid((Ix - Iy) * w[:, 0] * w[:, 1] / Iz, g, initial=0.0)
    drift = cumulative_trapezoid(rate + dwz, g, initial=0.0)
    est = np.abs(np.interp(tt, g, drift))
    return est[0] if scalar else est
