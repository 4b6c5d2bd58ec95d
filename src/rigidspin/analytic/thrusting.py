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

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..rotations import dcm_from_euler312, rotation_angle_between, row_norm
from ..special import levin
from ..special.chirp import QuadratureRefusedError, _Fn, chirp_int_j0_array, j0_array, n_integral_array
from ..special.fresnel import fresnel_e, fresnel_e_boersma
from ..special.levin import int_abs_tau as _int_abs_tau  # int |tau| dtau between two taus
from ._common import as_times, numpy_work, resolve_engine
from .spinup import zero_order, zero_order_batch

__all__ = [
    "euler_angles",
    "velocity",
    "angles_and_velocity",
    "small_angle_warnings",
    "attitude_error_estimate",
    "velocity_error_estimate",
    "angular_velocity",
    "final_state_batch",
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


def _i0a(x, a, fresnel: str = "exact"):
    """``I_0(x; a)`` with array ``a`` broadcast against ``x`` (Beck & Longuski Eqs. 14, 18-20).

    Same formula as :func:`rigidspin.special.chirp.i_0`:
    ``sqrt(pi/|a|) E(sqrt(|a|/pi) x)``, conjugated for ``a < 0``, ``x`` for ``a = 0``.
    """
    x, a = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(a, dtype=float))
    ab = np.abs(a)
    nz = ab > 0
    safe = np.where(nz, ab, 1.0)
    Ef = fresnel_e if fresnel == "exact" else fresnel_e_boersma
    val = np.sqrt(np.pi / safe) * np.asarray(Ef(np.sqrt(safe / np.pi) * x), dtype=complex)
    val = np.where(a < 0, np.conj(val), val)
    return np.where(nz, val, x.astype(complex))


def _i1a(x, a):
    """``I_1(x; a) = x^2 F_1(a x^2/2) = (1 - e^{-i a x^2/2})/(i a)`` (Eq. 15), array ``a``."""
    x, a = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(a, dtype=float))
    return x * x * _Fn(0.5 * a * x * x, 1)


class _PArr(NamedTuple):
    """The constants of ``_Params`` as arrays of shape (K, 1)."""

    lam: NDArray
    rho: NDArray
    mu: NDArray
    kappa: NDArray
    k1: NDArray
    k2: NDArray
    sx: NDArray
    sy: NDArray
    F: NDArray
    tau0: NDArray


def _params_arr(inertia, torque, omega0):
    """Vectorised :func:`_params`: ``(params (K,1) arrays, bad (K,) bool, messages)``.

    Samples that break a rule (``M_z = 0``, intermediate-axis spin, non-positive
    or non-finite input) get ``bad = True``, a message, and harmless stand-in
    values so that the arithmetic stays finite; their rows must be set to NaN.
    """
    I = np.asarray(inertia, dtype=float).reshape(-1, 3)
    M = np.asarray(torque, dtype=float).reshape(-1, 3)
    w0 = np.asarray(omega0, dtype=float).reshape(-1, 3)
    K = max(I.shape[0], M.shape[0], w0.shape[0])
    I, M, w0 = (np.broadcast_to(v, (K, 3)) for v in (I, M, w0))
    Ix, Iy, Iz = I.T
    Mx, My, Mz = M.T
    msgs: dict[int, str] = {}
    finite = np.all(np.isfinite(I), axis=1) & np.all(np.isfinite(M), axis=1) & np.all(np.isfinite(w0), axis=1)
    pos = finite & np.all(I > 0, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        kx = (Iz - Iy) / Ix  # Eq. 5b
        ky = (Iz - Ix) / Iy
    bad_mz = pos & (Mz == 0)
    bad_ax = pos & ~bad_mz & ~(kx * ky > 0)
    bad = ~pos | bad_mz | bad_ax
    for k in np.flatnonzero(bad):
        if not finite[k]:
            msgs[int(k)] = "inertia, torque and omega0 must be finite"
        elif not pos[k]:
            msgs[int(k)] = f"inertia must be positive, got {tuple(I[k].tolist())}"
        elif bad_mz[k]:
            msgs[int(k)] = ("Beck & Longuski's solution needs a nonzero axial torque M_z "
                            "(it uses tau = omega_z as the independent variable); got M_z = 0")
        else:
            msgs[int(k)] = ("the spin axis z must be the major or the minor principal axis "
                            f"(k_x k_y > 0); got k_x = {kx[k]:.6g}, k_y = {ky[k]:.6g}")
    # stand-ins for bad samples (a valid Galileo-like body); rows set to NaN later
    Ix, Iy, Iz = (np.where(bad, d, v) for v, d in ((Ix, 2985.0), (Iy, 2729.0), (Iz, 4183.0)))
    Mx, My, Mz = (np.where(bad, d, v) for v, d in ((Mx, 0.0), (My, 0.0), (Mz, 13.5)))
    tau0 = np.where(bad, 0.33, w0[:, 2])
    kx = (Iz - Iy) / Ix  # Eq. 5b
    ky = (Iz - Ix) / Iy
    sigma = np.where(kx > 0, 1.0, -1.0)
    sx, sy = np.sqrt(np.abs(kx)), np.sqrt(np.abs(ky))
    k = sx * sy  # Eq. 5c
    lam = Iz / Mz  # Eq. 24, lambda (s^2)
    rho = sigma * k * lam  # Eq. 7
    mu = lam + rho  # Eq. 36
    kappa = lam - rho
    k1 = 0.5 * (1.0 / sy + 1.0 / sx)  # Eq. 31
    k2 = 0.5 * (1.0 / sy - 1.0 / sx)
    # Eq. 8 (erratum 5): F = lambda [(M_x/I_x) sqrt(k_y) + i (M_y/I_y) sqrt(k_x)]
    F = lam * (Mx / Ix * sy + 1j * My / Iy * sx)
    col = lambda v: np.asarray(v)[:, None]  # noqa: E731
    P = _PArr(*(col(v) for v in (lam, rho, mu, kappa, k1, k2, sx, sy, F, tau0)))
    return P, bad, msgs


# ----------------------------------------------------------------------------
# Small-phase regime: the same solution by its Taylor series about t = 0
# ----------------------------------------------------------------------------
# The Fresnel / chirp forms above (Eqs. 9, 27-45, 50-85) are built from integrals with
# origin tau = 0 (where omega_z = 0), so every term carries the absolute phase
# nu |lambda| tau^2/2 (nu |lambda| = max(|mu|, |kappa|)) and the result is a difference
# of such terms: I_0(tau0, tau) = I_0(tau) - I_0(tau0) (Eqs. 10, 62), A_1 J_0-type
# two-point differences minus I_0(tau0) products (Eqs. 34-35, 54, 84), multiplied
# back by lambda (Eqs. 27, 50, 84). When the phase the horizon adds,
# Psi = nu int_0^t |omega_z| dt, is smaller than the phase at the start,
# Phi_0 = nu |lambda| tau0^2/2 (weak axial torque, short horizon), those differences
# cancel: relative errors ~ eps Phi_0 / Psi^p (measured: 1e-4 to 1e+18 of the
# velocity scale for lambda = 1e5 .. 1e13 s^2, 1e-8 rad in the angles). There the
# model equations (Eqs. 3, 22, 48, with Eq. 4 for omega_z) are solved instead by their
# Taylor series in t, an entire function, summed on steps of at most 2 rad of phase
# (_TAYLOR_TERMS terms: truncation below 1e-24) and composed step by step as an affine
# map of the state; no origin at tau = 0 enters, so no large phase is formed.
#: Phase of one step of the series path, rad.
_TAYLOR_STEP_PHASE = 2.0
#: Terms of the step series (step phase <= 2 rad: 2^31/31! ~ 3e-25; measured: 40 terms change
#: no result by more than 1 ulp).
_TAYLOR_TERMS = 30
#: Largest number of steps of the series path; beyond it the Fresnel form is used.
MAX_TAYLOR_STEPS = 65_536


class _TaylorConst(NamedTuple):
    """Per-sample constants of the series recurrences, shape (K, 1, 1)."""

    sk: NDArray  # rho/lambda = sigma k
    mul: NDArray  # mu/lambda = 1 + sigma k
    kap: NDArray  # kappa/lambda = 1 - sigma k
    k1: NDArray
    k2: NDArray
    Fl: NDArray  # F/lambda = (M_x/I_x) sqrt k_y + i (M_y/I_y) sqrt k_x  (Eq. 8 without lambda)
    il: NDArray  # 1/lambda
    fm: NDArray  # (f_x + i f_y)/m
    fzm: NDArray  # f_z/m


def _taylor_sum(s, W, cz, Om, phi, v, vz, g, C: _TaylorConst):
    """State after a step of length ``s`` from ``t_j`` by the Taylor series of the model.

    ``W = omega_z(t_j)``, ``cz = exp(i phi_z(t_j))``; ``Om = Omega(t_j)`` (Eq. 5a, erratum 5),
    ``phi = phi_x + i phi_y``, ``v = v_x + i v_y``, ``vz`` at ``t_j``; ``g`` (0 or 1) switches
    the forcing (transverse torque, force) on. With ``omega_z = W + s/lambda`` (Eq. 4) the
    model is, in t (``' = d/dt``):

    * ``Omega' = i (rho/lambda) omega_z Omega + F/lambda`` (Eq. 6 in t);
    * ``phi' = k_1 Omega + k_2 Omega* - i omega_z phi`` (Eq. 22 with Eq. 29);
    * ``(v_x + i v_y)' = e^{i phi_z} (f - i f_z phi)/m`` (Eq. 48 in Eq. 49's notation);
    * ``v_z' = f_z/m - Im(f* phi)/m`` (Eq. 48, third row).

    With ``E = e^{i (phi_z - phi_z(t_j))}`` (``E' = i omega_z E``), ``A = E Omega``,
    ``B = E Omega*`` and ``psi = E phi`` every product is removed from the recurrences
    (derived here): ``A' = i (mu/lambda) omega_z A + (F/lambda) E``,
    ``B' = i (kappa/lambda) omega_z B + (F*/lambda) E``, ``psi' = k_1 A + k_2 B``,
    ``(v_x + i v_y)' = e^{i phi_z(t_j)} (f E - i f_z psi)/m``. The coefficients of
    ``x = sum_n x_n s^n`` follow from ``(n+1) x_{n+1} = [x']_n``, here scaled by ``s^n``.
    """
    cplx = np.complex128
    Ws = W * s
    s2l = s * s * C.il
    e_p, e = np.zeros_like(Ws, dtype=cplx), np.ones_like(Ws, dtype=cplx)
    a_p, a = np.zeros_like(Om), Om
    A_p, A = np.zeros_like(Om), Om
    B_p, B = np.zeros_like(Om), np.conj(Om)
    p_p, p = np.zeros_like(phi), phi
    psi = phi
    So, Sp, Su, Sz = Om, phi, v, vz
    sg = s * g
    for n in range(_TAYLOR_TERMS):
        r = 1.0 / (n + 1)
        a_n = 1j * C.sk * (Ws * a + s2l * a_p)
        A_n = 1j * C.mul * (Ws * A + s2l * A_p) + sg * C.Fl * e
        B_n = 1j * C.kap * (Ws * B + s2l * B_p) + sg * np.conj(C.Fl) * e
        p_n = s * (C.k1 * a + C.k2 * np.conj(a)) - 1j * (Ws * p + s2l * p_p)
        psi_n = s * (C.k1 * A + C.k2 * B)
        u_n = s * cz * (g * C.fm * e - 1j * C.fzm * psi)
        z_n = -s * np.imag(np.conj(C.fm) * p)
        e_n = 1j * (Ws * e + s2l * e_p)
        if n == 0:
            a_n = a_n + sg * C.Fl
            z_n = z_n + sg * C.fzm
        e_p, e = e, e_n * r
        a_p, a = a, a_n * r
        A_p, A = A, A_n * r
        B_p, B = B, B_n * r
        p_p, p = p, p_n * r
        psi = psi_n * r
        u, z = u_n * r, z_n * r
        So, Sp, Su, Sz = So + a, Sp + p, Su + u, Sz + z
    return So, Sp, Su, Sz


def _taylor_steps(T, lam, tau0, mu, kappa):
    """Steps on [0, T] (arguments broadcast): the count n needed so that on each step
    ``nu (max |omega_z| h + h^2/(2 |lambda|)) <= _TAYLOR_STEP_PHASE`` rad (nu = max(|mu|, |kappa|)/|lambda| = 1 + k,
    the fastest of the rates 1, rho/lambda, mu/lambda, kappa/lambda of :func:`_taylor_sum`)."""
    nu = np.maximum(np.abs(mu), np.abs(kappa)) / np.abs(lam)
    wmax = np.maximum(np.abs(tau0), np.abs(tau0 + T / lam))
    # with a = nu wmax T, b = sqrt(nu/(2 |lam|)) T, n >= a + b gives a/n + (b/n)^2 <= 1 (in units of the step phase)
    q = _TAYLOR_STEP_PHASE
    need = nu * wmax * T / q + np.sqrt(0.5 * nu / (np.abs(lam) * q)) * T
    return np.maximum(1.0, np.ceil(need))


def _taylor_mask(t, P: _PArr) -> NDArray:
    """Where (K, N) the series path is used: ``Psi(t) <= Phi_0`` and at most MAX_TAYLOR_STEPS steps.

    ``Phi_0 = max(|mu|, |kappa|) tau0^2/2`` is the largest absolute phase that the Fresnel
    form starts from, ``Psi(t) = max(|mu|, |kappa|) int_{tau0}^{tau} |u| du`` the phase the
    horizon adds (see the block comment above).
    """
    t = np.broadcast_to(np.asarray(t, dtype=float), (P.lam.shape[0], np.shape(t)[-1]))
    nl = np.maximum(np.abs(P.mu), np.abs(P.kappa))
    phi0 = 0.5 * nl * P.tau0 * P.tau0
    # Decided per case by its whole horizon, not per time: the Fresnel form's cancellation error is about
    # eps Phi_0 in the horizon's own scale (|f| T / m, rad), so at early times of a case whose horizon adds
    # more phase than Phi_0 it stays at round-off of that scale (and the series would cost steps for nothing:
    # 2.6x on the Galileo case at 1,000 times, in numpy; the compiled kernel, whose series costs less than its
    # velocity integrals, also sums it for dense output with a force: _thrusting_nb._trajectory).
    with np.errstate(invalid="ignore"):
        t_end = np.max(np.where(np.isfinite(t), t, 0.0), axis=-1, initial=0.0, keepdims=True)
    lam, tau0 = np.reshape(P.lam, (-1, 1)), np.reshape(P.tau0, (-1, 1))
    psi = np.reshape(nl, (-1, 1)) * _int_abs_tau(tau0, tau0 + t_end / lam)
    with np.errstate(invalid="ignore", over="ignore"):
        n = _taylor_steps(t, P.lam, P.tau0, P.mu, P.kappa)
    return (psi <= np.reshape(phi0, (-1, 1))) & (n <= MAX_TAYLOR_STEPS) & np.isfinite(t)


def _taylor_arr(t, P: _PArr, w0, e0, force, mass, v0, mask):
    """Angles and velocity (K, N) by the step series where ``mask``; zeros elsewhere.

    Returns ``(phi, v_xy, v_z)``: ``phi_x + i phi_y``, ``v_x + i v_y`` (complex), ``v_z``.
    """
    K = P.lam.shape[0]
    t = np.broadcast_to(np.asarray(t, dtype=float), (K, np.shape(t)[-1]))
    phi_out = np.zeros(t.shape, dtype=complex)
    v_out = np.zeros(t.shape, dtype=complex)
    z_out = np.zeros(t.shape)
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return phi_out, v_out, z_out
    w0 = np.broadcast_to(np.asarray(w0, dtype=float).reshape(-1, 3), (K, 3))[rows]
    e0 = np.broadcast_to(np.asarray(e0, dtype=float).reshape(-1, 3), (K, 3))[rows]
    v0 = np.broadcast_to(np.asarray(v0, dtype=float).reshape(-1, 3), (K, 3))[rows]
    fb = np.broadcast_to(np.asarray(force, dtype=float).reshape(-1, 3), (K, 3))[rows]
    m = np.broadcast_to(np.asarray(mass, dtype=float).reshape(-1), (K,))[rows]
    Pr = _PArr(*(v[rows] for v in P))
    col = lambda v: np.asarray(v)[:, None, None]  # noqa: E731
    lam = Pr.lam[:, 0]
    C = _TaylorConst(col(Pr.rho[:, 0] / lam), col(Pr.mu[:, 0] / lam), col(Pr.kappa[:, 0] / lam),
                     col(Pr.k1[:, 0]), col(Pr.k2[:, 0]), col(Pr.F[:, 0] / lam), col(1.0 / lam),
                     col((fb[:, 0] + 1j * fb[:, 1]) / m), col(fb[:, 2] / m))
    tr, mr = t[rows], mask[rows]
    Tmax = np.where(mr, tr, 0.0).max(axis=1)
    n = _taylor_steps(Tmax, lam, Pr.tau0[:, 0], Pr.mu[:, 0], Pr.kappa[:, 0]).astype(np.int64)
    h = Tmax / n
    nmax = int(n.max())
    tau0, phz0 = Pr.tau0[:, 0], e0[:, 2]

    def start(j):
        """omega_z and exp(i phi_z) at t_j = j h (Eqs. 4, 23)."""
        tj = j * h[:, None]
        W = tau0[:, None] + tj / lam[:, None]
        return tj, W, np.exp(1j * (phz0[:, None] + 0.5 * tj * (tau0[:, None] + W)))

    # one affine map per step of the real state x = [Re Omega, Im Omega, Re phi, Im phi, v_x, v_y, v_z, 1]:
    # responses to the first four components and to the forcing (v enters only additively)
    j = np.arange(nmax)[None, :]
    tj, W, cz = start(j)
    s = np.where(j < n[:, None], h[:, None], 0.0)[..., None]  # steps past n: identity
    shp = s.shape[:2] + (5,)
    one = lambda v: np.broadcast_to(np.asarray(v, dtype=complex), shp)  # noqa: E731
    Om1, ph1, v1, z1 = _taylor_sum(s, W[..., None], cz[..., None], one([1, 1j, 0, 0, 0]), one([0, 0, 1, 1j, 0]),
                                   one(0.0), np.zeros(shp), np.array([0.0, 0.0, 0.0, 0.0, 1.0]), C)
    Mmap = np.zeros(s.shape[:2] + (8, 8))
    cols = [0, 1, 2, 3, 7]
    for r, val in enumerate((Om1.real, Om1.imag, ph1.real, ph1.imag, v1.real, v1.imag, z1)):
        Mmap[:, :, r, cols] = val
    Mmap[:, :, 4, 4] = Mmap[:, :, 5, 5] = Mmap[:, :, 6, 6] = Mmap[:, :, 7, 7] = 1.0
    # Eq. 5a (erratum 5): Omega(0)
    Om0 = w0[:, 0] * Pr.sy[:, 0] + 1j * w0[:, 1] * Pr.sx[:, 0]
    X = np.stack([Om0.real, Om0.imag, e0[:, 0], e0[:, 1], v0[:, 0], v0[:, 1], v0[:, 2], np.ones(rows.size)], -1)
    states = np.empty((rows.size, nmax, 8))
    for jj in range(nmax):
        states[:, jj] = X
        X = np.einsum("kab,kb->ka", Mmap[:, jj], X)
    # outputs: from the start of their step
    js = np.where(h[:, None] > 0, np.floor(tr / np.where(h > 0, h, 1.0)[:, None]), 0.0)
    js = np.clip(js, 0, (n - 1)[:, None]).astype(np.int64)
    tj, W, cz = start(js)
    Xs = np.take_along_axis(states, js[..., None], axis=1)
    so = np.where(mr, tr - tj, 0.0)
    _Om, ph, vv, zz = _taylor_sum(so, W, cz, Xs[..., 0] + 1j * Xs[..., 1], Xs[..., 2] + 1j * Xs[..., 3],
                                  Xs[..., 4] + 1j * Xs[..., 5], Xs[..., 6], 1.0,
                                  _TaylorConst(*(v[:, :, 0] for v in C)))
    phi_out[rows] = np.where(mr, ph, 0.0)
    v_out[rows] = np.where(mr, vv, 0.0)
    z_out[rows] = np.where(mr, zz, 0.0)
    return phi_out, v_out, z_out


class _Core(NamedTuple):
    p: _PArr
    tau: NDArray  # (K, N)
    t: NDArray  # (K, N) or (N,)
    A1: NDArray  # (K, 1)
    Cphi: NDArray
    phiz: NDArray
    phi: NDArray
    J: dict  # (a, b) name -> (J_0(tau; a, b) (K,N), J_0(tau0; a, b) (K,1))
    T0: NDArray  # tau0 (K, 1)
    I0: dict  # "mu", "kappa" -> I_0(x; -mu), I_0(x; -kappa) at x = [tau0, tau] (K, N+1)
    taylor: NDArray  # (K, N) bool: entries taken by the step series (_taylor_arr), not the Fresnel form
    t_true: NDArray  # (K, N): the output times (``t`` and ``tau`` hold 0 and tau0 where ``taylor``)
    w0: NDArray  # (K, 3)
    tay: tuple | None  # (phi, v_xy, v_z) of _taylor_arr where ``taylor``, with the force given to _core_arr


def _core_arr(t, P: _PArr, w0, e0, fresnel, force=None, mass=None, v0=None) -> _Core:
    """Euler angles for K cases at times t ((N,) shared or (K, N)); Eqs. 4, 9, 23, 27-35.

    ``force`` (K, 3), ``mass`` (K,), ``v0`` (K, 3): the velocity's inputs, if a velocity will be
    asked of :func:`_velocity_arr` (the series path then computes it together with the angles).
    """
    w0 = np.asarray(w0, dtype=float).reshape(-1, 3)
    e0 = np.asarray(e0, dtype=float).reshape(-1, 3)
    lam, rho, mu, kappa, tau0 = P.lam, P.rho, P.mu, P.kappa, P.tau0
    t_true = np.broadcast_to(np.asarray(t, dtype=float), (lam.shape[0], np.shape(t)[-1]))
    # small-phase regime: series path (see _taylor_arr); the Fresnel form is evaluated at t = 0 there
    taylor = _taylor_mask(t_true, P)
    t = np.where(taylor, 0.0, t_true)
    tau = tau0 + t / lam  # Eq. 4: tau = (M_z/I_z) t + omega_z0
    # evaluate every two-point function once on [tau0, tau] (column 0 is tau0)
    xx = np.concatenate([np.broadcast_to(tau0, (tau.shape[0], 1)), tau], axis=1)

    def pair(vals):
        return vals[:, 1:] - vals[:, :1]

    # Eq. 5a (erratum 5): Omega(tau0)
    Om0 = w0[:, :1] * P.sy + 1j * w0[:, 1:2] * P.sx
    I0rho = _i0a(tau0, rho, fresnel)
    # Eq. 9 (tau0 != 0 reading): A1 = Omega(tau0) e^{-i rho tau0^2/2} - F I0(tau0; rho)
    A1 = Om0 * np.exp(-0.5j * rho * tau0 * tau0) - P.F * I0rho
    # Eq. 27 (tau0 != 0 reading)
    Cphi = (e0[:, :1] + 1j * e0[:, 1:2]) * np.exp(0.5j * lam * tau0 * tau0)
    J = {}
    for name, a, b in (("mu", mu, rho), ("kappa", kappa, -rho)):
        v = j0_array(xx, a, b)
        J[name] = (v[:, 1:], v[:, :1])
    # Eq. 34: I_phi1 = A1 I0*(tau0, tau; mu) + F J0(tau0, tau; mu, rho)
    i0 = {"mu": _i0a(xx, -mu, fresnel), "kappa": _i0a(xx, -kappa, fresnel)}  # reused by the velocity
    Iphi1 = A1 * pair(i0["mu"]) + P.F * (J["mu"][0] - J["mu"][1])
    # Eq. 35: I_phi2 = A1* I0*(tau0, tau; kappa) + F* J0(tau0, tau; kappa, -rho)
    Iphi2 = np.conj(A1) * pair(i0["kappa"]) + np.conj(P.F) * (J["kappa"][0] - J["kappa"][1])
    # Eq. 30
    Iphi = P.k1 * Iphi1 + P.k2 * Iphi2
    # Eq. 27
    phi = np.exp(-0.5j * lam * tau * tau) * (Cphi + lam * Iphi)
    tay = None
    if np.any(taylor):
        zero = np.zeros((1, 3))
        tay = _taylor_arr(t_true, P, w0, e0, zero if force is None else force, np.ones(1) if mass is None else mass,
                          zero if v0 is None else v0, taylor)
        phi = np.where(taylor, tay[0], phi)
    # Eq. 23: phi_z = phi_z0 + t (tau + tau0)/2
    phiz = e0[:, 2:3] + 0.5 * t_true * ((tau0 + t_true / lam) + tau0)
    return _Core(P, tau, t, A1, Cphi, phiz, phi, J, tau0, i0, taylor, t_true,
                 np.broadcast_to(w0, (lam.shape[0], 3)), tay if force is not None else None)


def _core(t, inertia, torque, omega0, euler0, fresnel, force=None, mass=None, v0=None) -> _Core:
    """Scalar-case core (validated by :func:`_params`) at times t (N,); force, mass, v0 as in :func:`_core_arr`."""
    _params(inertia, torque, omega0)  # raises ValueError on bad input
    P, _bad, _msgs = _params_arr(inertia, torque, omega0)
    if force is not None:
        force, mass, v0 = (np.asarray(force, dtype=float).reshape(1, 3), np.array([float(mass)]),
                           np.asarray(v0, dtype=float).reshape(1, 3))
    return _core_arr(np.asarray(t, dtype=float)[None, :], P, omega0, euler0, fresnel, force, mass, v0)


def euler_angles(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    euler0: ArrayLike = (0.0, 0.0, 0.0),
    *,
    fresnel: str = "exact",
    engine: str = "auto",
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
    engine : {"auto", "numpy", "numba"}
        As in :func:`angles_and_velocity`.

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
    tt, scalar = as_times(t)
    r = _compiled_trajectory(tt, inertia, torque, omega0, euler0, None, None, None, fresnel, "full", engine)
    if r is not None:
        out = r[1]
    else:
        c = _core(tt, inertia, torque, omega0, euler0, fresnel)
        out = np.stack([c.phi.real, c.phi.imag, c.phiz], axis=-1)[0]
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
    engine: str = "auto",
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
    engine : {"auto", "numpy", "numba"}
        As in :func:`angles_and_velocity`.

    Returns
    -------
    ndarray, shape (N, 3) (or (3,) for scalar t)
        Inertial velocity, m/s, in the frame the Euler angles are measured from.
    """
    m = _check_velocity_options(fresnel, vz, mass)
    tt, scalar = as_times(t)
    r = _compiled_trajectory(tt, inertia, torque, omega0, euler0, force, m, v0, fresnel, vz, engine)
    if r is not None:
        out = r[2]
    else:
        c = _core(tt, inertia, torque, omega0, euler0, fresnel, force, m, v0)
        out = _velocity_arr(c, force, np.array([[m]]), euler0, v0, fresnel, vz)[0]
    return out[0] if scalar else out


def angles_and_velocity(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    euler0: ArrayLike = (0.0, 0.0, 0.0),
    force: ArrayLike | None = None,
    mass: float | None = None,
    v0: ArrayLike = (0.0, 0.0, 0.0),
    *,
    fresnel: str = "exact",
    vz: str = "full",
    engine: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """:func:`euler_angles` and :func:`velocity` from one evaluation of their common part.

    The velocity integrals (Eqs. 50-85) reuse the angles' constants and ``J_0``
    values (Eqs. 27-35), so asking for both costs less than two calls.

    ``engine``: "numba" evaluates ``fresnel="exact"`` in the compiled trajectory kernel
    (:func:`._thrusting_nb.trajectory`: the values at the first time, shared by every time, once;
    the times on numba's threads; equal to the numpy path to round-off, tested), falling back to
    the numpy path for a trajectory it does not cover (the step series of short horizons, the
    growing quadratures); "numpy" the vectorised reference; "auto" (default) "numba" where numba
    imports and the process's work pays for loading it (:func:`._common.resolve_engine`).

    Returns
    -------
    (angles, velocity)
        As from :func:`euler_angles` and :func:`velocity`; ``velocity`` is None
        when ``force`` is None.
    """
    tt, scalar = as_times(t)
    m = None if force is None else _check_velocity_options(fresnel, vz, mass)
    r = _compiled_trajectory(tt, inertia, torque, omega0, euler0, force, m, v0, fresnel, vz, engine)
    if r is not None:
        _w, angles, vel = r
        return (angles[0], None if vel is None else vel[0]) if scalar else (angles, vel)
    c = _core(tt, inertia, torque, omega0, euler0, fresnel, force, m, v0)
    angles = np.stack([c.phi.real, c.phi.imag, c.phiz], axis=-1)[0]
    vel = None
    if force is not None:
        vel = _velocity_arr(c, force, np.array([[m]]), euler0, v0, fresnel, vz)[0]
    return (angles[0], None if vel is None else vel[0]) if scalar else (angles, vel)


def _compiled_trajectory(tt, inertia, torque, omega0, euler0, force, mass, v0, fresnel, vz, engine):
    """``(omega, angles, velocity)`` of one case at the times ``tt`` from the compiled kernel, or None where it
    does not apply (numpy engine, Boersma's Fresnel integrals, numba absent, a time it does not cover)."""
    if fresnel != "exact" or resolve_engine(engine, "thrusting", numpy_work("thrusting", times=tt.size)) != "numba":
        return None
    _params(inertia, torque, omega0)  # raises ValueError on bad input, as the numpy path
    from . import _thrusting_nb

    if not _thrusting_nb.available():
        return None
    return _thrusting_nb.trajectory(tt, inertia, torque, omega0, euler0, force, mass, v0, vz=vz)


def _check_velocity_options(fresnel: str, vz: str, mass) -> float:
    """The mass as a float, after checking the velocity options (ValueError naming the rule)."""
    if vz not in ("full", "eq85"):
        raise ValueError(f"vz must be 'full' or 'eq85', got {vz!r}")
    if fresnel not in ("exact", "boersma"):
        raise ValueError(f"fresnel must be 'exact' or 'boersma', got {fresnel!r}")
    if mass is None or not float(mass) > 0:
        raise ValueError(f"mass must be positive, got {mass!r}")
    return float(mass)


def _core_rows(c: _Core, rows) -> _Core:
    """The cases ``rows`` of a core (every field has the cases first)."""
    pick = lambda v: None if v is None else v[rows]  # noqa: E731
    return _Core(_PArr(*(v[rows] for v in c.p)), c.tau[rows], c.t[rows], c.A1[rows], c.Cphi[rows], c.phiz[rows],
                 c.phi[rows], {k: (v[0][rows], v[1][rows]) for k, v in c.J.items()}, c.T0[rows],
                 {k: v[rows] for k, v in c.I0.items()}, c.taylor[rows], c.t_true[rows], c.w0[rows],
                 None if c.tay is None else tuple(pick(v) for v in c.tay))


def _velocity_arr(c: _Core, force, mass, euler0, v0, fresnel: str, vz: str) -> NDArray[np.float64]:
    """Velocity (K, N, 3) of K cases from their angle core (Beck & Longuski Eqs. 49-85).

    The Fresnel form (:func:`_velocity_fresnel`) is evaluated only on the cases that have a
    time outside the series path (``c.taylor``): on a case whose every time is a series time
    (weak ``M_z``, short horizon) its value at t = 0 would be discarded, and the chirp
    integrals of Eq. 84 there can take their growing quadrature (seconds per case).
    """
    fb = np.asarray(force, dtype=float).reshape(-1, 3)
    m = np.asarray(mass, dtype=float).reshape(-1, 1)
    vv0 = np.asarray(v0, dtype=float).reshape(-1, 3)
    e0 = np.asarray(euler0, dtype=float).reshape(-1, 3)
    rows = np.flatnonzero(~np.all(c.taylor, axis=1))
    if rows.size == c.taylor.shape[0]:
        vxy, vzz = _velocity_fresnel(c, fb, m, e0, vv0, fresnel, vz)
    else:
        vxy = np.zeros(c.taylor.shape, dtype=complex)
        vzz = np.zeros(c.taylor.shape)
        if rows.size:
            pick = lambda v: v if v.shape[0] == 1 else v[rows]  # noqa: E731  (shared (1, .) inputs stay)
            vxy[rows], vzz[rows] = _velocity_fresnel(_core_rows(c, rows), pick(fb), pick(m), pick(e0), pick(vv0),
                                                     fresnel, vz)
    if not np.any(c.taylor):
        return np.stack([vxy.real, vxy.imag, vzz], axis=-1)
    # the series path's velocity, computed with the angles when _core_arr had the force
    _phi, vs, zs = c.tay if c.tay is not None else _taylor_arr(c.t_true, c.p, c.w0, e0, fb, m[:, 0], vv0, c.taylor)
    vxy = np.where(c.taylor, vs, vxy)
    # Eq. 85 (with the true times) where asked for, else the series' Eq. 84 value
    zs = vv0[:, 2:3] + fb[:, 2:3] / m * c.t_true if vz == "eq85" else zs
    vzz = np.where(c.taylor, zs, vzz)
    return np.stack([vxy.real, vxy.imag, vzz], axis=-1)


def _velocity_fresnel(c: _Core, fb, m, e0, vv0, fresnel: str, vz: str) -> tuple[NDArray, NDArray]:
    """The Fresnel form of the velocity at every entry of the core (Eqs. 49-85): ``v_x + i v_y``, ``v_z`` (K, N)."""
    p = c.p
    lam, rho, mu, kappa = p.lam, p.rho, p.mu, p.kappa
    tau, tau0, tt = c.tau, c.T0, c.t
    f = fb[:, :1] + 1j * fb[:, 1:2]  # Eq. 49
    fz = fb[:, 2:3]
    dtau = tt / lam  # tau - tau0
    xx = np.concatenate([np.broadcast_to(tau0, (tau.shape[0], 1)), tau], axis=1)

    def pair(vals):
        return vals[:, 1:] - vals[:, :1]

    i0_lam = _i0a(xx, -lam, fresnel)  # I_0 at [tau0, tau], Eq. 20; I_0(x; lam) is its conjugate
    # exp(i phi_z0) exp(-i lam tau0^2/2): common factor of Eqs. 52-53
    ph0 = np.exp(1j * e0[:, 2:3] - 0.5j * lam * tau0 * tau0)
    # Eq. 52: int e^{i phi_z} du = ph0 I0*(tau0, tau; lam)
    int_ephiz = ph0 * pair(i0_lam)

    # Eq. 54 with Eqs. 34-35: int_{tau0}^{tau} I_phi(tau0, u) du
    def int_I0_two_point(a, i0):
        # int_{tau0}^{tau} [I0(u;a) - I0(tau0;a)] du, K0(x) = x I0(x) - I1(x) (Eqs. 55-57); i0 = I0(xx; a)
        return pair(xx * i0 - _i1a(xx, a)) - dtau * i0[:, :1]

    def int_J0_two_point(name, a, b):
        # int_{tau0}^{tau} [J0(u;a,b) - J0(tau0;a,b)] du; int_0^x J0 = x J0 - N (by parts)
        Jt, Jt0 = c.J[name]
        Jx = np.concatenate([Jt0, Jt], axis=1)
        L = pair(xx * Jx - n_integral_array(xx, a, b))
        return L - dtau * Jt0

    A1, F = c.A1, p.F
    int_Iphi = p.k1 * (A1 * int_I0_two_point(-mu, c.I0["mu"]) + F * int_J0_two_point("mu", mu, rho)) + p.k2 * (
        np.conj(A1) * int_I0_two_point(-kappa, c.I0["kappa"]) + np.conj(F) * int_J0_two_point("kappa", kappa, -rho)
    )
    # Eq. 53: int phi e^{i phi_z} du = ph0 [phi_0 (tau - tau0) + lam int I_phi du]
    int_phi_ephiz = ph0 * (c.Cphi * dtau + lam * int_Iphi)
    # Eq. 50 (lam d tau = dt)
    vxy = (vv0[:, :1] + 1j * vv0[:, 1:2]) + (f / m) * lam * int_ephiz - 1j * (fz / m) * lam * int_phi_ephiz

    if vz == "eq85":
        # Eq. 85 (with lam (tau - tau0) = t)
        vzz = vv0[:, 2:3] + fz / m * tt
    else:
        # Eq. 84: int_{tau0}^{tau} phi(u) du, phi = e^{-i lam u^2/2} [C_phi + lam I_phi(tau0, u)]
        E_lam = pair(np.conj(i0_lam))  # int e^{-i lam u^2/2} du = I0(tau0, tau; lam)

        def S(a):
            # int e^{-i lam u^2/2} [I0(u;a) - I0(tau0;a)] du = J0(.; -lam, a) two-point - I0(tau0;a) E_lam
            return pair(j0_array(xx, -lam, a)) - _i0a(tau0, a, fresnel) * E_lam

        def T(name, a, b):
            # int e^{-i lam u^2/2} [J0(u;a,b) - J0(tau0;a,b)] du
            return pair(chirp_int_j0_array(xx, lam, a, b)) - c.J[name][1] * E_lam

        int_e_Iphi = p.k1 * (A1 * S(-mu) + F * T("mu", mu, rho)) + p.k2 * (
            np.conj(A1) * S(-kappa) + np.conj(F) * T("kappa", kappa, -rho)
        )
        Phi = c.Cphi * E_lam + lam * int_e_Iphi
        # Eq. 84 (dt = lam d tau): v_z = v_z0 + lam (i/2m)[f* Phi - f Phi*] + (f_z/m) t
        #   (i/2)(f* Phi - f Phi*) = -Im(f* Phi)
        vzz = vv0[:, 2:3] - (lam / m) * np.imag(np.conj(f) * Phi) + fz / m * tt
    return vxy, np.broadcast_to(vzz, vxy.shape)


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
    engine: str = "auto",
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
    (cumulative Simpson on an internal grid fine enough for the nutation, up to
    LEVIN_FROM points; past it by Levin collocation, whose cost grows like log t,
    within 1e-6 of the grid's integral on a grid 4-16 times finer, tests):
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
        Points of the internal grid (default: 3 per radian of nutation phase,
        at least 257, and Levin collocation instead past LEVIN_FROM points;
        cumulative Simpson rule). Given, the grid always.
    engine : {"auto", "numpy", "numba"}
        Where the model is evaluated on the grid: the compiled trajectory kernel
        (:mod:`._thrusting_nb`, the same values to round-off) or the numpy path;
        "auto" as :func:`._common.resolve_engine` chooses (numpy for a one-off call).

    Returns
    -------
    ndarray, shape (N,)
        ``|delta phi_z(t)|``, rad.
    """
    tt, scalar = as_times(t)
    if np.any(tt < 0):
        raise ValueError("attitude_error_estimate needs times t >= 0")
    est, _vel = _estimates(tt, inertia, torque, omega0, euler0, None, None, n_grid, "full", engine)
    return est[0] if scalar else est


def velocity_error_estimate(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    euler0: ArrayLike,
    force: ArrayLike,
    mass: float,
    *,
    n_grid: int | None = None,
    vz: str = "full",
    engine: str = "auto",
) -> NDArray[np.float64]:
    """First-order estimate of the velocity error of the small-angle solution, m/s.

    Not a bound: a perturbation estimate against the full equations
    (``dv/dt = R_NB f/m`` with the exact attitude), like :func:`attitude_error_estimate`,
    whose drift it uses. The model's acceleration ``A f/m`` (Eq. 48) differs from the
    true one by

    * the linearisation of Eq. 48: ``(R(phi) - A(phi)) f/m``, with ``R(phi)`` the exact
      3-1-2 matrix of Eq. 47 at the model's own angles (second order in ``phi_x, phi_y``);
    * the attitude error, dominated by the ``phi_z`` drift ``delta phi_z`` of
      :func:`attitude_error_estimate`: a turn about the inertial z axis (the first rotation
      of Eq. 47), ``delta(R f) = delta phi_z e_z x (R f)`` (first order).

    Both are evaluated along the analytic solution on the attitude estimate's grid and
    integrated (cumulative Simpson, signed, so that the oscillating parts average as they
    do in the true error): ``delta v(t) = int_0^t [(R - A) f/m + delta phi_z e_z x R f/m] ds``;
    the result is ``|delta v(t)|``. The errors of ``phi_x, phi_y`` (third order) are left out.

    With ``vz="eq85"`` the axial model is Eq. 85's ``dv_z/dt = f_z/m`` instead of the third row
    of Eq. 48, so the axial rate of the error is ``(R f)_z - f_z`` (the coupling
    ``-phi_y f_x + phi_x f_y`` that Eq. 85 drops is part of it): the estimate belongs to the
    variant that was computed.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s, ``>= 0``.
    inertia, torque, omega0, euler0 :
        As in :func:`euler_angles` (kg m^2, N m, rad/s, rad).
    force : array_like, shape (3,)
        Body force, N.
    mass : float
        kg, > 0.
    n_grid : int, optional
        As in :func:`attitude_error_estimate`.
    vz : {"full", "eq85"}
        The axial-velocity variant whose error is estimated (as in :func:`velocity`).
    engine : {"auto", "numpy", "numba"}
        As in :func:`attitude_error_estimate`.

    Returns
    -------
    ndarray, shape (N,)
        ``|delta v(t)|``, m/s. Past LEVIN_FROM grid points by Levin collocation with R(phi)
        in Taylor series (about 0.13 |phi|^2 of itself off the grid's: 3.2e-4 at ``|phi| =
        0.05`` rad, tests), while ``|phi_x|, |phi_y| <= 0.8 SMALL_ANGLE_THRESHOLD`` at its
        nodes; else on the grid, and NaN where it would pass MAX_ESTIMATE_GRID points (or
        where :func:`attitude_error_estimate` is NaN).
    """
    tt, scalar = as_times(t)
    if np.any(tt < 0):
        raise ValueError("velocity_error_estimate needs times t >= 0")
    m = _check_velocity_options("exact", vz, mass)
    _att, est = _estimates(tt, inertia, torque, omega0, euler0, force, m, n_grid, vz, engine)
    return est[0] if scalar else est


def error_estimates(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    euler0: ArrayLike,
    force: ArrayLike | None = None,
    mass: float | None = None,
    *,
    vz: str = "full",
    engine: str = "auto",
    model: tuple | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """:func:`attitude_error_estimate` and (with a force) :func:`velocity_error_estimate` from one grid.

    ``model``: the compiled kernel's ``(omega, euler312)`` at the times ``t`` (N, 3) each, where the caller has
    them: on a grid of output times the estimates take (:func:`_output_grid`) they are not evaluated again.

    The velocity estimate integrates the attitude estimate's drift on the same grid, so both come
    from one evaluation of the model there: the same values as the two calls, at the cost of one.

    Returns
    -------
    (attitude, velocity)
        rad and m/s, shape (N,); ``velocity`` None without a force; NaN where the two functions
        give NaN.
    """
    tt, scalar = as_times(t)
    if np.any(tt < 0):
        raise ValueError("error estimates need times t >= 0")
    m = None if force is None else _check_velocity_options("exact", vz, mass)
    att, vel = _estimates(tt, inertia, torque, omega0, euler0, force, m, None, vz, engine, model)
    return (att[0], vel[0]) if scalar else (att, vel)


def _output_grid(tt, n: int):
    """The output times as the estimates' grid where they can serve as it: uniform from 0 (to 8 ulp of the
    last), increasing, with at least the ``n`` points the grid rule asks for (a finer grid integrates the same
    rates more closely) and at most 2n (more would cost the numpy path more than its own grid). Then both
    engines integrate on them (the compiled one without evaluating the model again, where the caller has it
    at the output times) and interpolate nothing; else None."""
    N = tt.shape[0]
    if N < max(n, 3) or N > 2 * n or tt[0] != 0.0 or not tt[-1] > 0.0:
        return None
    g = tt[-1] * np.linspace(0.0, 1.0, N)
    if np.max(np.abs(tt - g)) > 8.0 * np.finfo(float).eps * tt[-1]:
        return None
    return tt


def _estimates(tt, inertia, torque, omega0, euler0, force, mass, n_grid, vz: str, engine: str, model=None):
    """The attitude (N,) and, with a force, velocity (N,) error estimates at the times ``tt`` (times and options
    already checked; the case's inputs here, :func:`_params`'s ValueError): one grid for both
    (:func:`_drift_one`; the output times themselves where :func:`_output_grid` takes them, with ``model``, the
    compiled model at them, if given), interpolated to the times."""
    p = _params(inertia, torque, omega0)  # raises ValueError on bad input; the grid's size from its floats
    hi = np.array([float(tt.max()) if tt.size else 0.0])
    n_rule = _grid_size_one(float(hi[0]), p)
    if n_grid is None and n_rule > LEVIN_FROM and (n_rule > MAX_ESTIMATE_GRID or _output_grid(tt, n_rule) is None):
        # past LEVIN_FROM points the grid costs more than Levin collocation, whose cost grows like the log of the
        # horizon; the grid still where the output times are its points (nothing interpolated: linearly between
        # its points the grid's values are off by up to 1e-2 of their oscillating part). The same choice on
        # either engine.
        try:
            drift, dv = _levin_estimates(tt, inertia, torque, omega0, euler0, force, mass, vz, engine, model)
        except QuadratureRefusedError:  # the model refused a node (its quadrature's bound): as without the collocation
            drift = dv = None
        if drift is not None and (dv is None or not np.isnan(dv[0, 0])):
            return np.abs(drift), None if dv is None else row_norm(dv)
        if drift is not None:
            # outside the small-angle regime: the velocity error on the grid, at the times it reaches (NaN past its
            # limit); the drift stays the collocation's, the same as without a force
            ok = tt <= _estimate_horizon(p) if n_rule > MAX_ESTIMATE_GRID else np.ones(tt.shape, dtype=bool)
            vel = np.full(tt.shape, np.nan)
            if np.any(ok):
                sub = None if model is None else (model[0][ok], model[1][ok])
                n_ok = _grid_size_one(float(tt[ok].max()), p)
                vel[ok] = _estimates(tt[ok], inertia, torque, omega0, euler0, force, mass, n_ok, vz, engine, sub)[1]
            return np.abs(drift), vel
    if n_grid is None and n_rule > MAX_ESTIMATE_GRID:
        # The grid integrates the nutation with 3 points per radian; past MAX_ESTIMATE_GRID points its cost would
        # grow with the horizon, so where the collocation did not serve either (the model refused one of its
        # nodes) the estimates are not computed there (NaN: unknown), rather than returned under-resolved; the
        # times within the limit get the grid's.
        ok = tt <= _estimate_horizon(p)
        att = np.full(tt.shape, np.nan)
        vel = None if force is None else np.full(tt.shape, np.nan)
        if np.any(ok):  # the collocation again to the last of them (its nodes there may be fine), else the grid
            sub = None if model is None else (model[0][ok], model[1][ok])
            a, v = _estimates(tt[ok], inertia, torque, omega0, euler0, force, mass, None, vz, engine, sub)
            att[ok] = a
            if vel is not None:
                vel[ok] = v
        return att, vel
    grid = None if n_grid else _output_grid(tt, n_rule)
    if grid is not None:  # on the output times: nothing to interpolate
        _g, drift, dv = _drift_one(hi, inertia, torque, omega0, euler0, force, mass, vz, engine, grid, model)
        return np.abs(drift[0]), None if dv is None else row_norm(dv[0])
    grid = float(hi[0]) * np.linspace(0.0, 1.0, int(n_grid) if n_grid else n_rule)
    g, drift, dv = _drift_one(hi, inertia, torque, omega0, euler0, force, mass, vz, engine, grid)
    att = np.abs(np.interp(tt, g[0], drift[0]))
    if dv is None:
        return att, None
    return att, row_norm(np.stack([np.interp(tt, g[0], dv[0, :, j]) for j in range(3)], axis=-1))


#: Largest internal grid of :func:`attitude_error_estimate`; beyond, Levin collocation (the velocity error in the
#: small-angle regime only; else NaN).
MAX_ESTIMATE_GRID = 200_001


def estimate_horizon(inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike) -> float:
    """The largest time, s, of the estimates' grid (3 points per radian of nutation, at most MAX_ESTIMATE_GRID
    points). Beyond it :func:`attitude_error_estimate` is computed by Levin collocation, and so is
    :func:`velocity_error_estimate` while |phi_x|, |phi_y| stay within 0.8 SMALL_ANGLE_THRESHOLD at the
    collocation's nodes; else the velocity error is NaN there (and both where the model refuses one of the
    nodes). ValueError on inputs :func:`euler_angles` refuses."""
    return _estimate_horizon(_params(inertia, torque, omega0))


@lru_cache(maxsize=64)
def _estimate_horizon(p: _Params) -> float:
    """:func:`estimate_horizon` of one case's constants, kept: a solve past it asks twice (its estimates, to know
    which times get one; its warning, to say where they stop), and the bisection costs about 0.13 ms."""
    return _horizon_for_grid(p, MAX_ESTIMATE_GRID)


def _horizon_for_grid(p: _Params, n: int) -> float:
    """Largest t whose estimate grid has at most ``n`` points (bisection on :func:`_grid_size_one`), some
    80 steps on Python floats."""
    lo, hi = 0.0, 1.0
    while _grid_size_one(hi, p) <= n:
        lo, hi = hi, 2.0 * hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _grid_size_one(mid, p) <= n else (lo, mid)
    return lo


def _grid_size_one(hi: float, p: _Params) -> int:
    """:func:`_grid_size` of one case from its floats (:func:`_params`): the same operations on the same
    values (the same size), without the arrays."""
    tau0 = float(p.tau0)
    a, b = sorted((tau0, tau0 + hi / p.lam))
    int_abs_tau = 0.5 * abs(b * b - a * a) if a * b >= 0 else 0.5 * (a * a + b * b)  # as _int_abs_tau
    return _grid_points(max(abs(p.mu), abs(p.kappa)) * int_abs_tau)


def _grid_points(phase: float) -> int:
    """3 points per radian of nutation phase, at least 257."""
    return int(max(257, 3 * np.ceil(phase) + 1))


def _grid_size(hi, P: _PArr) -> int:
    """Points of the internal grid of :func:`attitude_error_estimate`: 3 per radian of nutation phase."""
    tau0 = P.tau0[:, 0]
    lam = P.lam[:, 0]
    # nutation phase: int |nu| |tau| dtau over [tau0, tau_hi] with the faster of the two
    # kernels, nu = mu (Eq. 34) or kappa (Eq. 35; the faster one for minor-axis spin)
    nu = np.maximum(np.abs(P.mu[:, 0]), np.abs(P.kappa[:, 0]))
    phase = nu * _int_abs_tau(tau0, tau0 + hi / lam)
    return _grid_points(phase.max() if phase.size else 0.0)


def _drift_one(hi, inertia, torque, omega0, euler0, force, mass, vz: str, engine: str, grid, model=None):
    """One case's estimate grid ``g`` (1, n), phi_z drift (1, n) and, with a force, velocity error (1, n, 3) or
    None: :func:`_drift_arr` / :func:`_vel_drift_arr`, from the compiled kernel (:func:`._thrusting_nb.drift`,
    the same rates and rule, equal to round-off, tested) where ``engine`` and the case allow. ``grid``: the
    grid itself (n,), uniform from 0 (its own, ``hi`` x linspace(0, 1, n), or the output times);
    ``model``: the compiled model's ``(omega, euler312)`` on it, where the caller has them."""
    if resolve_engine(engine, "thrusting", numpy_work("thrusting", times=grid.shape[0])) == "numba":
        from . import _thrusting_nb

        r = _thrusting_nb.drift(grid, inertia, torque, omega0, euler0, force, mass, vz=vz, model=model) \
            if _thrusting_nb.available() else None
        if r is not None:
            return grid[None, :], r[0][None], None if r[1] is None else r[1][None]
    P, _bad, _msgs = _params_arr(inertia, torque, omega0)
    if force is None:
        g, drift = _drift_arr(hi, P, inertia, torque, omega0, euler0, grid=grid)
        return g, drift, None
    g, dv, drift, _c = _vel_drift_arr(hi, P, inertia, torque, omega0, euler0, force, np.array([float(mass)]),
                                      vz=vz, grid=grid)
    return g, drift, dv


def _drift_arr(hi, P: _PArr, inertia, torque, omega0, euler0, n_grid=None, want_core=False, grid=None):
    """Grid (K, n) on [0, hi_k] and the first-order phi_z drift on it (see :func:`attitude_error_estimate`).

    Cumulative Simpson rule (3 points per radian of nutation phase, at least
    257 points): relative quadrature error ~ (1/3)^4/180 ~ 1e-4 of the drift.
    """
    from scipy.integrate import cumulative_simpson

    I = np.broadcast_to(np.asarray(inertia, dtype=float).reshape(-1, 3), (P.lam.shape[0], 3))
    if grid is not None:  # one case's uniform grid from 0 (_drift_one's: its own, or its output times)
        g = np.asarray(grid, dtype=float)[None, :]
    else:
        n = int(n_grid) if n_grid else _grid_size(hi, P)
        g = np.asarray(hi, dtype=float)[:, None] * np.linspace(0.0, 1.0, n)
    c = _core_arr(g, P, omega0, euler0, "exact")
    w, _err = zero_order_batch(g, inertia, torque, omega0)
    ax, ay = c.phi.real, c.phi.imag
    Ix, Iy, Iz = (I[:, j:j + 1] for j in range(3))
    # dropped terms of Eq. 21 (phi_z rate) and of Eq. 1c (integrated once into omega_z)
    rate = w[..., 2] * (ax**2 - ay**2) / 2 - w[..., 0] * ay
    h = g[:, 1:2] - g[:, :1]
    dwz = _cumsimpson(cumulative_simpson, (Ix - Iy) * w[..., 0] * w[..., 1] / Iz, h)
    drift = _cumsimpson(cumulative_simpson, rate + dwz, h)
    return (g, drift, c) if want_core else (g, drift)


def _vel_drift_arr(hi, P: _PArr, inertia, torque, omega0, euler0, force, mass, n_grid=None, vz="full", grid=None):
    """Grid (K, n) and the first-order velocity error (K, n, 3) on it (see :func:`velocity_error_estimate`);
    ``vz`` the axial variant whose error it is (Eq. 84's linearised row, or Eq. 85's ``f_z/m``)."""
    from scipy.integrate import cumulative_simpson

    g, drift, c = _drift_arr(hi, P, inertia, torque, omega0, euler0, n_grid, want_core=True, grid=grid)
    K = g.shape[0]
    fm = np.broadcast_to(np.asarray(force, dtype=float).reshape(-1, 3), (K, 3)) / np.broadcast_to(
        np.asarray(mass, dtype=float).reshape(-1), (K,))[:, None]
    fx, fy, fz = (fm[:, j:j + 1] for j in range(3))
    px, py, pz = c.phi.real, c.phi.imag, c.phiz
    cx, sx, cy, sy, cz, sz = np.cos(px), np.sin(px), np.cos(py), np.sin(py), np.cos(pz), np.sin(pz)
    # R_NB f with R_NB = Rz(phi_z) Rx(phi_x) Ry(phi_y) (Eq. 47), applied right to left
    b0, b2 = cy * fx + sy * fz, -sy * fx + cy * fz  # Ry f
    b1, b2 = cx * fy - sx * b2, sx * fy + cx * b2  # Rx (Ry f)
    r0, r1 = cz * b0 - sz * b1, sz * b0 + cz * b1  # Rz (...)
    # A f with the linearised matrix of Eq. 48
    a0 = cz * fx - sz * fy + (py * cz + px * sz) * fz
    a1 = sz * fx + cz * fy + (py * sz - px * cz) * fz
    # the axial row: Eq. 48's (kept by Eq. 84), or Eq. 85's f_z alone (its coupling terms dropped)
    a2 = fz if vz == "eq85" else -py * fx + px * fy + fz
    # d(dv)/dt = (R(phi) - A(phi)) f + dphi_z e_z x (R(phi) f)   (first order; see velocity_error_estimate)
    rate = np.stack([r0 - a0 - drift * r1, r1 - a1 + drift * r0, b2 - a2], axis=-1)
    h = (g[:, 1:2] - g[:, :1])[..., None]
    hs = np.where(h > 0, h, 1.0)
    dv = np.where(h > 0, cumulative_simpson(rate, dx=1.0, axis=1, initial=0.0) * hs, 0.0)
    return g, dv, drift, c


def _cumsimpson(fun, y, h):
    """Cumulative Simpson along axis 1 with per-row spacing h (K, 1); rows with h = 0 give 0."""
    hs = np.where(h > 0, h, 1.0)
    out = fun(y, dx=1.0, axis=1, initial=0.0) * hs
    return np.where(h > 0, out, 0.0)


# ----------------------------------------------------------------------------
# The estimates past the grid: Levin collocation on the model's products (special.levin)
# ----------------------------------------------------------------------------
# The rates the estimates integrate are polynomials in the model's Omega, phi and E = exp(i phi_z) (and their
# conjugates), which solve a triangular linear system with chirped diagonal (the series path's equations in
# _taylor_sum): Omega' = i (rho/lambda) omega_z Omega + F/lambda, phi' = k_1 Omega + k_2 Omega* - i omega_z phi,
# E' = i omega_z E, with omega_z = tau0 + t/lambda. special.levin integrates such polynomials on O(log t) panels
# at any frequency, where the grid needs 3 points per radian (its size grows like t^2).
#
# * The attitude drift's rates are quadratic in them, so its integral is the same definition as the grid's.
# * The velocity error's rate holds the exact R(phi) of Eq. 47 (cosines and sines of phi_x, phi_y). Here R is
#   expanded in Taylor series, to order _R_ORDER in (R - A) f (its first terms are of order 2) and to order
#   _RF_ORDER in the drift's R f (order 0). Measured against a dense grid, the velocity error is then off by
#   about 0.13 |phi|^2 of itself (3.2e-4 at |phi| = 0.05, 1.2e-3 at 0.095; 2e-6 to 4e-6 on the Galileo case from
#   222 to 3,000 s; with orders 6 and 4, 4.5e-8, at three times the cost), so it is collocated only while |phi|
#   at the nodes stays within _LEVIN_PHI.
#: Grid points (the grid rule's, :func:`_grid_size_one`) above which the estimates are integrated by Levin
#: collocation instead of on the grid; both engines take the same path, so they agree as before.
LEVIN_FROM = 2_049
_R_ORDER, _RF_ORDER = 4, 2
#: Largest |phi_x|, |phi_y| at the collocation's nodes for which the velocity error is collocated (R's series):
#: the small-angle threshold with a margin for the nutation between the nodes (a case whose nodes missed a
#: peak of 0.118 rad by 15 % was found).
_LEVIN_PHI = 0.8 * SMALL_ANGLE_THRESHOLD
# variables (Omega, Omega*, phi, phi*, E): rates i (ds sigma + d1) omega_z with sigma = rho/lambda; levels
# (Omega 1, phi 2, E 0); params (k_1, k_2, F/lambda, F*/lambda)
_LV_DS, _LV_D1, _LV_LEVEL = (1.0, -1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, 1.0, 1.0), (1, 1, 2, 2, 0)
_LV_COUPLINGS = ((2, 0, 0), (2, 1, 1), (3, 1, 0), (3, 0, 1))
_LV_FORCING = ((0, 2), (1, 3))
# attitude drift (see attitude_error_estimate): omega_z (phi^2 + phi*^2)/4 - (Omega + Omega*)(phi - phi*)/(4 i s_y)
# [omega_x phi_y with omega_x = Re Omega / s_y, phi_y = Im phi], and (I_x - I_y)/I_z omega_x omega_y
# = (I_x - I_y)/I_z (Omega^2 - Omega*^2)/(4 i s_x s_y), integrated twice
_LV_W = ((0, 0, 2, 0, 0), (0, 0, 0, 2, 0))  # times omega_z / 4
_LV_C = (((1, 0, 1, 0, 0), -1.0), ((1, 0, 0, 1, 0), 1.0), ((0, 1, 1, 0, 0), -1.0), ((0, 1, 0, 1, 0), 1.0))
_LV_Q2 = (((2, 0, 0, 0, 0), 1.0), ((0, 2, 0, 0, 0), -1.0))


class _LevinPlans(NamedTuple):
    """special.levin plans of the estimates, and where their monomials meet. The velocity's are two: the
    horizontal rate's monomials all hold E once and the axial rate's none, and no coupling changes E's power."""

    drift: object  # the attitude drift's Plan
    ve: object  # the horizontal velocity error's: E phi^a phi*^b (the rates Q and i delta phi_z B), closed
    vz: object  # the axial one's: phi^a phi*^b (the rate Z)
    ab: NDArray  # (k, 2) the (phi, phi*) exponents of the expansions' terms
    q_rows: NDArray  # rows in ve of E phi^a phi*^b, per ab
    z_rows: NDArray  # rows in vz of phi^a phi*^b, per ab
    times_e: NDArray  # (n_drift, k) rows in ve of E phi^a phi*^b times each drift monomial (-1: not needed)
    nb: object  # _LevinFlat: the plans as the compiled kernel takes them


class _LevinFlat(NamedTuple):
    flat: tuple  # special.levin.flatten of drift, ve, vz (None without a force)
    keys: NDArray  # their distinct betas (special.levin.beta_keys)
    exps: tuple  # their exponents, (n, 5) int arrays


def _levin_flat(plans) -> _LevinFlat:
    keys = levin.beta_keys(*plans)
    return _LevinFlat(tuple(levin.flatten(q, keys) for q in plans) + (None,) * (3 - len(plans)), keys,
                      tuple(np.array(q.exps, dtype=np.int64) for q in plans))


@lru_cache(maxsize=2)
def _levin_plans(has_v: bool) -> _LevinPlans:
    targets = list(_LV_W) + [e for e, _c in _LV_C] + [e for e, _c in _LV_Q2]
    pd = levin.plan(_LV_DS, _LV_D1, _LV_LEVEL, _LV_COUPLINGS, _LV_FORCING, targets)
    dmax = max(_R_ORDER, _RF_ORDER + 2)
    ab = np.array([(a, b) for a in range(dmax + 1) for b in range(dmax + 1 - a)], dtype=np.int64)
    none = ab[:0, 0]
    if not has_v:
        return _LevinPlans(pd, None, None, ab, none, none, ab[:0], _levin_flat([pd]))
    mk = lambda tg: levin.plan(_LV_DS, _LV_D1, _LV_LEVEL, _LV_COUPLINGS, _LV_FORCING, tg)  # noqa: E731
    pe = mk([(0, 0, a, b, 1) for a, b in ab] + [(e[0], e[1], e[2], e[3], 1) for e in pd.exps])
    pz = mk([(0, 0, a, b, 0) for a, b in ab])
    q_rows = np.array([pe.index[(0, 0, a, b, 1)] for a, b in ab])
    z_rows = np.array([pz.index[(0, 0, a, b, 0)] for a, b in ab])
    times_e = np.full((len(pd.exps), len(ab)), -1, dtype=np.int64)
    for r, e in enumerate(pd.exps):
        for j, (a, b) in enumerate(ab):
            if a + b <= _RF_ORDER:
                times_e[r, j] = pe.index[(e[0], e[1], e[2] + a, e[3] + b, 1)]
    return _LevinPlans(pd, pe, pz, ab, q_rows, z_rows, times_e, _levin_flat([pd, pe, pz]))


def _poly_mul(a, b, d):
    """Product of two polynomials in (x, y), arrays ``[i, j]`` of ``x^i y^j``, truncated to total degree d."""
    out = np.zeros((d + 1, d + 1), dtype=complex)
    for i in range(d + 1):
        for j in range(d + 1 - i):
            if a[i, j] != 0:
                out[i:, j:] += a[i, j] * b[: d + 1 - i, : d + 1 - j]
    out[np.add.outer(np.arange(d + 1), np.arange(d + 1)) > d] = 0.0
    return out


def _to_phi(a, d):
    """A polynomial in (phi_x, phi_y) as one in (phi, phi*): phi_x = (phi + phi*)/2, phi_y = (phi - phi*)/(2i)."""
    from math import comb

    out = np.zeros((d + 1, d + 1), dtype=complex)
    for i in range(d + 1):
        for j in range(d + 1 - i):
            if a[i, j] == 0:
                continue
            for u in range(i + 1):
                for v in range(j + 1):
                    out[u + v, i - u + j - v] += a[i, j] * comb(i, u) * comb(j, v) * (-1) ** (j - v) / (
                        2**i * (2j) ** j)
    return out


@lru_cache(maxsize=64)
def _rate_polys(fx: float, fy: float, fz: float, vz: str):
    """The velocity error's rates (see velocity_error_estimate) as polynomials in (phi, phi*), arrays ``[a, b]``:
    ``Q`` with ``(r - a)_x + i (r - a)_y = E Q`` to order _R_ORDER; ``Z = (R f)_z - a_z`` to order _R_ORDER; and
    ``B = (Rx(phi_x) Ry(phi_y) f)_x + i (...)_y`` to order _RF_ORDER (the drift's ``i delta phi_z E B``)."""
    from math import factorial

    d = max(_R_ORDER, _RF_ORDER)
    cx, sx, cy, sy = (np.zeros((d + 1, d + 1), dtype=complex) for _ in range(4))
    for k in range(d + 1):  # Taylor series of cos, sin
        c = 0.0 if k % 2 else (-1) ** (k // 2) / factorial(k)
        s = (-1) ** ((k - 1) // 2) / factorial(k) if k % 2 else 0.0
        cx[k, 0], sx[k, 0], cy[0, k], sy[0, k] = c, s, c, s
    one, px, py = (np.zeros((d + 1, d + 1), dtype=complex) for _ in range(3))
    one[0, 0] = px[1, 0] = py[0, 1] = 1.0
    # b = Rx(phi_x) Ry(phi_y) f (Eq. 47 without Rz, as in _vel_drift_arr)
    b0 = cy * fx + sy * fz
    b1 = cx * fy + _poly_mul(sx, sy, d) * fx - _poly_mul(sx, cy, d) * fz
    b2 = sx * fy - _poly_mul(cx, sy, d) * fx + _poly_mul(cx, cy, d) * fz
    bc = b0 + 1j * b1
    # A f / E (Eq. 48): f_x + i f_y - i f_z phi
    q = bc - (fx + 1j * fy) * one + 1j * fz * px - fz * py
    a2 = fz * one if vz == "eq85" else -py * fx + px * fy + fz * one
    deg = np.add.outer(np.arange(d + 1), np.arange(d + 1))
    cut = lambda a, k: np.where(deg <= k, a, 0.0)  # noqa: E731
    return _to_phi(cut(q, _R_ORDER), d), _to_phi(cut(b2 - a2, _R_ORDER), d), _to_phi(cut(bc, _RF_ORDER), d)


def _levin_model(tq, inertia, torque, omega0, euler0, engine: str, p: _Params):
    """The model's (Omega, Omega*, phi, phi*, E) (N, 5) at the times ``tq``: the compiled trajectory where the
    engine allows, else the numpy path (the same values to round-off); ``p`` the case's :func:`_params`."""
    r = None
    if resolve_engine(engine, "thrusting", numpy_work("thrusting", times=tq.shape[0])) == "numba":
        from . import _thrusting_nb

        r = _thrusting_nb.trajectory(tq, inertia, torque, omega0, euler0) if _thrusting_nb.available() else None
    if r is None:
        c = _core(tq, inertia, torque, omega0, euler0, "exact")
        w = zero_order(tq, inertia, torque, omega0)
        phi, phiz = c.phi[0], c.phiz[0]
    else:
        w, ang = r[0], r[1]
        phi, phiz = ang[:, 0] + 1j * ang[:, 1], ang[:, 2]
    return _levin_x(w, phi, phiz, p)


def _levin_x(w, phi, phiz, p: _Params):
    Om = w[:, 0] * p.sy + 1j * w[:, 1] * p.sx  # Eq. 5a (erratum 5)
    return np.stack([Om, np.conj(Om), phi, np.conj(phi), np.exp(1j * phiz)], axis=-1)


def _monomials(X, exps):
    """``prod_v X[:, v] ** exps[n, v]`` (n, N) by a table of powers."""
    E = np.asarray(exps, dtype=np.int64)
    top = int(E.max(initial=0))
    pw = np.ones((X.shape[1], top + 1, X.shape[0]), dtype=complex)
    for k in range(1, top + 1):
        pw[:, k] = pw[:, k - 1] * X.T
    out = pw[0, E[:, 0]]
    for v in range(1, X.shape[1]):
        out = out * pw[v, E[:, v]]
    return out


def _levin_estimates(tt, inertia, torque, omega0, euler0, force, mass, vz: str, engine: str, model=None):
    """The phi_z drift (N,) and, with a force, velocity error (N, 3) at the times ``tt`` (>= 0) by Levin
    collocation (see the block comment above; the grid's definitions, :func:`_drift_arr`, :func:`_vel_drift_arr`);
    the velocity error NaN where |phi_x| or |phi_y| passes _LEVIN_PHI at a node (R's series would no longer be
    within about 1e-3 of R). ValueError where the model refuses a node (its quadratures' bounds).
    ``model``: the compiled model's ``(omega, euler312)`` at ``tt`` where the caller has them. Below the set-up,
    numpy (``special.levin.solve``, the reference) or the compiled twin (:func:`._thrusting_nb.levin_estimates`,
    the same to round-off, tested) as ``engine`` resolves."""
    p = _params(inertia, torque, omega0)
    Ix, Iy, Iz = (float(v) for v in np.asarray(inertia, dtype=float).reshape(3))
    has_v = force is not None
    pl = _levin_plans(has_v)
    sigma = p.rho / p.lam
    params = np.array([p.k1, p.k2, p.F / p.lam, np.conj(p.F / p.lam)])
    used = [pl.drift] if not has_v else [pl.drift, pl.ve, pl.vz]
    unknown_v = None  # the velocity error where R's series does not hold (below)
    # the same panels with and without a force (the velocity's plans' largest beta), so that the drift is too
    pv = _levin_plans(True)
    bmax = max(float(np.max(np.abs(q.bs * sigma + q.b1))) for q in (pv.drift, pv.ve, pv.vz))
    pn = levin.panels(float(tt.max()), p.tau0, p.lam, bmax)
    P, m = pn.s.shape
    # the drift's three integrals: of the Eq. 21 rates (q1), of the Eq. 1c rate (q2) and of s q2:
    # delta phi_z(t) = int_0^t q1 + t int_0^t q2 - int_0^t s q2
    c = np.zeros((len(pl.drift.exps), P, m, 3), dtype=complex)
    for e in _LV_W:
        c[pl.drift.index[e], :, :, 0] = 0.25 * pn.w
    for e, sgn in _LV_C:
        c[pl.drift.index[e], :, :, 0] = sgn / (4j * p.sy)
    for e, sgn in _LV_Q2:
        c[pl.drift.index[e], :, :, 1] = sgn * (Ix - Iy) / Iz / (4j * p.sx * p.sy)
        c[pl.drift.index[e], :, :, 2] = c[pl.drift.index[e], :, :, 1] * pn.s
    # the model at every node (the panel ends among them: the sums' ends; |phi| for R's series) and at the
    # output times where the caller has not given it: one evaluation
    nodes = pn.s.reshape(-1)
    X = _levin_model(nodes if model is not None else np.concatenate([nodes, tt]), inertia, torque, omega0,
                     euler0, engine, p)
    Xn = X[:nodes.size].reshape(P, m, 5)
    Xe = np.concatenate([Xn[:, 0], Xn[-1:, -1]])
    Xt = X[nodes.size:] if model is None else _levin_x(model[0], model[1][:, 0] + 1j * model[1][:, 1],
                                                        model[1][:, 2], p)
    if has_v:  # R's series (see the block comment) holds in the small-angle regime only
        # sampled at the nodes (10 a panel, against up to ~1e3 rad of nutation in one), hence the margin
        big = max(np.max(np.abs(Xn[..., 2].real)), np.max(np.abs(Xn[..., 2].imag)))
        if not big <= _LEVIN_PHI:  # the drift alone (the same panels, targets and model); the velocity error NaN
            has_v, pl = False, _levin_plans(False)
            used = [pl.drift]
            unknown_v = np.full(tt.shape + (3,), np.nan)
    a_, b_ = pl.ab[:, 0], pl.ab[:, 1]
    if has_v:
        fm = np.asarray(force, dtype=float).reshape(3) / float(mass)
        Q, Z, B = _rate_polys(float(fm[0]), float(fm[1]), float(fm[2]), vz)
    if resolve_engine(engine, "thrusting", numpy_work("thrusting", times=64 * P)) == "numba":
        from . import _thrusting_nb as nb

        if nb.available():
            rates = (Q[a_, b_], Z[a_, b_], B[a_, b_]) if has_v else None
            drift, dv = nb.levin_estimates(pl, pn, sigma, params, c, Xe, rates, tt, Xt)
            return drift, dv if unknown_v is None else unknown_v
    ps = [levin.solve(pl.drift, pn, c, sigma, params)]
    Ye = [_monomials(Xe, q.exps) for q in used]  # (n, P + 1) at the panel ends
    ends = []  # per plan: (the integrals from 0 to each panel's start, p.Y at each panel's start), (P, R) each

    def add_ends(k):
        start = np.einsum("npr,np->pr", ps[k][:, :, 0, :], Ye[k][:, :-1])
        tot = np.einsum("npr,np->pr", ps[k][:, :, -1, :], Ye[k][:, 1:]) - start
        ends.append((np.concatenate([np.zeros((1, tot.shape[1])), np.cumsum(tot, axis=0)])[:-1], start))

    add_ends(0)
    if has_v:
        # i delta phi_z E B, with delta phi_z(s) = sum_a pi_a(s) x^a(s) + kappa(s) on each panel
        pd_ = ps[0]
        pi = pd_[..., 0] + pn.s[None] * pd_[..., 1] - pd_[..., 2]  # (n_drift, P, m)
        K = ends[0][0] - ends[0][1]
        kappa = K[:, :1] + pn.s * K[:, 1:2] - K[:, 2:3]
        ce = np.zeros((len(pl.ve.exps), P, m, 1), dtype=complex)
        ce[pl.q_rows, :, :, 0] += Q[a_, b_][:, None, None] + 1j * B[a_, b_][:, None, None] * kappa[None]
        r_, j_ = np.nonzero(pl.times_e >= 0)
        np.add.at(ce[..., 0], pl.times_e[r_, j_], 1j * B[a_[j_], b_[j_]][:, None, None] * pi[r_])
        cz = np.zeros((len(pl.vz.exps), P, m, 1), dtype=complex)
        cz[pl.z_rows, :, :, 0] = Z[a_, b_][:, None, None]
        ps += [levin.solve(pl.ve, pn, ce, sigma, params), levin.solve(pl.vz, pn, cz, sigma, params)]
        add_ends(1)
        add_ends(2)
    drift = np.zeros(tt.shape)
    dv = np.zeros(tt.shape + (3,)) if has_v else None
    chunk = 2048
    for lo in range(0, tt.size, chunk):  # the monomials at the output times, a chunk at a time (n x chunk)
        ts, Xs = tt[lo:lo + chunk], Xt[lo:lo + chunk]
        k = levin.panel_of(pn, ts)
        ints = [ends[j][0][k] - ends[j][1][k]
                + np.einsum("nNr,nN->Nr", levin.interp(pn, k, ts, ps[j]), _monomials(Xs, q.exps))
                for j, q in enumerate(used)]
        on = ts > 0  # at t = 0 exactly 0, as on the grid
        drift[lo:lo + chunk] = np.where(on, (ints[0][:, 0] + ts * ints[0][:, 1] - ints[0][:, 2]).real, 0.0)
        if has_v:
            dvs = np.stack([ints[1][:, 0].real, ints[1][:, 0].imag, ints[2][:, 0].real], axis=-1)
            dv[lo:lo + chunk] = np.where(on[:, None], dvs, 0.0)
    return drift, dv if unknown_v is None else unknown_v


def _batch_inputs(t_final, inertia, torque, omega0, force, mass, euler0, v0):
    """:func:`final_state_batch`'s arguments broadcast to K samples: ``K``, the (K, 3) arrays ``I, M, w0,
    euler0, v0, force`` (zeros where absent), the (K,) arrays ``t_final, mass`` (ones where absent), and
    whether there is a force (read-only broadcast views; the compiled engine makes them contiguous)."""
    I = np.asarray(inertia, dtype=float).reshape(-1, 3)
    M = np.asarray(torque, dtype=float).reshape(-1, 3)
    w0 = np.asarray(omega0, dtype=float).reshape(-1, 3)
    tf = np.atleast_1d(np.asarray(t_final, dtype=float)).reshape(-1)
    e0 = np.zeros((1, 3)) if euler0 is None else np.asarray(euler0, dtype=float).reshape(-1, 3)
    vv0 = np.zeros((1, 3)) if v0 is None else np.asarray(v0, dtype=float).reshape(-1, 3)
    has_v = force is not None
    if has_v and mass is None:
        raise ValueError("final_state_batch: a force needs a mass")
    fb = np.zeros((1, 3)) if force is None else np.asarray(force, dtype=float).reshape(-1, 3)
    ms = np.ones(1) if mass is None else np.atleast_1d(np.asarray(mass, dtype=float)).reshape(-1)
    K = max(a.shape[0] for a in (I, M, w0, tf, e0, vv0, fb, ms))
    vec3 = tuple(np.broadcast_to(a, (K, 3)) for a in (I, M, w0, e0, vv0, fb))
    return K, vec3, (np.broadcast_to(tf, (K,)), np.broadcast_to(ms, (K,))), has_v


def final_state_batch(
    t_final: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    force: ArrayLike | None = None,
    mass: ArrayLike | None = None,
    euler0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    *,
    fresnel: str = "exact",
    vz: str = "full",
    estimate: bool = False,
    chunk: int = 16384,
    engine: str = "auto",
) -> dict:
    """Final states of K dispersed cases at once (Beck & Longuski Eqs. 9, 23-45, 50-85).

    Parameters
    ----------
    t_final : float or array_like, shape (K,)
        Final time of each case (a scalar is shared), s, ``>= 0``.
    inertia, torque, omega0 : array_like, shape (K, 3) (or (3,), shared)
        ``I_x, I_y, I_z`` (kg m^2), body torque (N m, ``M_z != 0``), initial
        body rate (rad/s), as in :func:`euler_angles`.
    force : array_like, shape (K, 3) or (3,), optional
        Body force, N; with ``mass`` gives the velocity.
    mass : array_like, shape (K,) or scalar, optional
        kg, > 0.
    euler0 : array_like, shape (K, 3) or (3,), optional
        Initial 3-1-2 angles, rad (default 0).
    v0 : array_like, shape (K, 3) or (3,), optional
        Initial inertial velocity, m/s (default 0).
    fresnel, vz :
        As in :func:`velocity`.
    estimate : bool
        Also return :func:`attitude_error_estimate` and, with a force,
        :func:`velocity_error_estimate` at ``t_final`` (costs a grid of >= 257
        points per case; off by default).
    chunk : int
        Cases evaluated together (memory ~ chunk x 100 complex values per array).
    engine : {"auto", "numpy", "numba"}
        ``"auto"``: the compiled kernel of :mod:`rigidspin.analytic._thrusting_nb` where
        :func:`._common.resolve_engine` chooses it (always inside a batch block; for other calls
        once the process's work pays for loading it) and the request is covered
        (``fresnel="exact"``, ``estimate=False``), else the numpy path (the tested
        reference). ``"numpy"`` or ``"numba"`` force one (``"numba"`` raises if it cannot).

    Returns
    -------
    dict
        ``omega`` (K, 3) rad/s (T&L Eq. 6 = Beck & Longuski Eq. 9),
        ``euler312`` (K, 3) rad, ``velocity`` (K, 3) m/s or None,
        ``attitude_error`` (K,) rad or None, ``velocity_error`` (K,) m/s or None
        (with ``estimate`` and a force), ``max_small_angle`` (K,) rad or None (with
        ``estimate``: the largest ``|phi_x|, |phi_y|`` on the estimate's grid over
        ``[0, t_final]``, as :func:`small_angle_warnings` tests), ``errors`` dict[int, str].
        A case that cannot be solved (``M_z = 0``, intermediate-axis spin,
        non-positive inertia or mass, non-finite input, ``t < 0``) gets NaN
        rows and its message in ``errors``; nothing is raised for it.

    Notes
    -----
    With ``engine="numpy"`` each row equals the scalar path (:func:`euler_angles`,
    :func:`velocity`, :func:`rigidspin.analytic.spinup.zero_order`) to rounding (tests:
    1e-13), the small-phase series path included (the same :func:`_core_arr`). The
    compiled engine (:mod:`rigidspin.analytic._thrusting_nb`) is a second, scalar
    implementation of the same branches, not the same code: it agrees with the numpy
    path to round-off, tested (tests/analytic/test_thrusting_nb.py) to 1e-14 relative
    in omega (of the row's largest component), 1e-13 rad in the angles and 1e-13 of
    ``|f| t_final / m`` in the velocity; the cases it does not cover (the series path,
    the growing quadratures, every refused case) are computed by the numpy path.
    """
    if vz not in ("full", "eq85"):
        raise ValueError(f"vz must be 'full' or 'eq85', got {vz!r}")
    if fresnel not in ("exact", "boersma"):
        raise ValueError(f"fresnel must be 'exact' or 'boersma', got {fresnel!r}")
    if engine not in ("auto", "numpy", "numba"):
        raise ValueError(f"engine must be 'auto', 'numpy' or 'numba', got {engine!r}")
    covered = fresnel == "exact" and not estimate
    n_cases = max(np.size(t_final), np.size(inertia) // 3, np.size(torque) // 3, np.size(omega0) // 3, 1)
    if engine == "numba" or (covered and resolve_engine(engine, "thrusting",
                                                        numpy_work("thrusting", cases=n_cases)) == "numba"):
        from . import _thrusting_nb

        if engine == "numba" and not (covered and _thrusting_nb.available()):
            raise ValueError("engine='numba' needs numba and fresnel='exact', estimate=False")
        if covered and _thrusting_nb.available():
            return _thrusting_nb.final_state_batch(t_final, inertia, torque, omega0, force, mass, euler0, v0,
                                                   vz=vz, chunk=chunk)
    K, (I, M, w0, e0, vv0, fb), (tf, ms), has_v = _batch_inputs(t_final, inertia, torque, omega0, force, mass,
                                                                euler0, v0)
    omega = np.full((K, 3), np.nan)
    ang = np.full((K, 3), np.nan)
    vel = np.full((K, 3), np.nan) if has_v else None
    att = np.full(K, np.nan) if estimate else None
    verr = np.full(K, np.nan) if estimate and has_v else None
    phimax = np.full(K, np.nan) if estimate else None
    errors: dict[int, str] = {}
    for a in range(0, K, chunk):
        sl = slice(a, min(K, a + chunk))
        P, bad, msgs = _params_arr(I[sl], M[sl], w0[sl])
        extra = ~np.isfinite(tf[sl]) | (tf[sl] < 0) | ~np.all(np.isfinite(e0[sl]), axis=1)
        if has_v:
            extra |= ~(ms[sl] > 0) | ~np.all(np.isfinite(fb[sl]), axis=1) | ~np.all(np.isfinite(vv0[sl]), axis=1)
        for k in np.flatnonzero(extra & ~bad):
            msgs[int(k)] = ("t_final must be finite and >= 0, euler0 finite"
                            + (", mass > 0, force and v0 finite" if has_v else ""))
        bad = bad | extra
        tk = np.where(bad, 0.0, tf[sl])[:, None]
        e0k = np.where(bad[:, None], 0.0, e0[sl])
        fk = np.where(bad[:, None], 0.0, fb[sl])
        mk = np.where(bad, 1.0, ms[sl])
        v0k = np.where(bad[:, None], 0.0, vv0[sl])
        c = _core_arr(tk, P, np.where(bad[:, None], 0.0, w0[sl]), e0k, fresnel, *((fk, mk, v0k) if has_v else ()))
        ang[sl] = np.stack([c.phi.real, c.phi.imag, c.phiz], axis=-1)[:, 0]
        Ik = np.where(bad[:, None], (2985.0, 2729.0, 4183.0), I[sl])
        Mk = np.where(bad[:, None], (0.0, 0.0, 13.5), M[sl])
        wk, _ = zero_order_batch(tk, Ik, Mk, np.where(bad[:, None], (0.0, 0.0, 0.33), w0[sl]))
        omega[sl] = wk[:, 0]
        if has_v:
            vel[sl] = _velocity_arr(c, fk, mk, e0k, v0k, fresnel, vz)[:, 0]
        if estimate:
            w0e = np.where(bad[:, None], (0.0, 0.0, 0.33), w0[sl])
            if has_v:
                _g, dv, drift, cg = _vel_drift_arr(tk[:, 0], P, Ik, Mk, w0e, e0k, fk, mk, vz=vz)
                verr[sl] = np.linalg.norm(dv[:, -1], axis=-1)
            else:
                _g, drift, cg = _drift_arr(tk[:, 0], P, Ik, Mk, w0e, e0k, want_core=True)
            att[sl] = np.abs(drift[:, -1])
            # the largest |phi_x|, |phi_y| over [0, t_final] on the estimate's grid (small_angle_warnings' test)
            phimax[sl] = np.maximum(np.max(np.abs(cg.phi.real), axis=1), np.max(np.abs(cg.phi.imag), axis=1))
            if fresnel != "exact":
                # the estimate is that of the exact-Fresnel solution; Boersma's approximation (Eqs. 58-61) adds
                # its own difference to it (triangle inequality), so the figure belongs to the variant computed
                ce = _core_arr(tk, P, np.where(bad[:, None], 0.0, w0[sl]), e0k, "exact",
                               *((fk, mk, v0k) if has_v else ()))
                ang_ex = np.stack([ce.phi.real, ce.phi.imag, ce.phiz], axis=-1)[:, 0]
                att[sl] += rotation_angle_between(dcm_from_euler312(ang[sl]), dcm_from_euler312(ang_ex))
                if has_v:
                    v_ex = _velocity_arr(ce, fk, mk, e0k, v0k, "exact", vz)[:, 0]
                    verr[sl] += np.linalg.norm(vel[sl] - v_ex, axis=-1)
        for k, msg in msgs.items():
            errors[a + k] = msg
        idx = np.flatnonzero(bad) + a
        for arr in (omega, ang, vel, att, verr, phimax):
            if arr is not None:
                arr[idx] = np.nan
    return {"omega": omega, "euler312": ang, "velocity": vel, "attitude_error": att, "velocity_error": verr,
            "max_small_angle": phimax, "errors": errors}
