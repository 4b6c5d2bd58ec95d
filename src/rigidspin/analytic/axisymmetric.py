"""Axially symmetric rigid body: Romano's Theorems 2-5 through Hestenes' reduction.

For a body with ``I1 = I2 = I`` (Romano 2008, Eq. 20) the rotation is split
(Romano Sec. 4, after Hestenes 1999) into

- the motion of a "virtual" sphere ``S`` of inertia ``I`` with respect to the
  inertial frame ``N``, whose angular velocity is ``omega_h = h / I``
  (Eqs. 23-25), and
- the spin of the body frame ``B`` relative to ``S`` about the symmetry axis
  ``sigma_3`` at the rate ``omega_e = A (omega_h . e)``, ``A = (I - I3)/I3``
  (Eq. 26).

Conventions of this module (the project's, see ``rotations.py``): ``R_NB`` maps
body components to inertial components, ``v_N = R_NB v_B``; the papers'
``R_BN`` is its transpose. Romano's Eq. 27 is, in the paper's mapping,
``v_B = R_BS v_S`` with ``R_BS = [[c, s, 0], [-s, c, 0], [0, 0, 1]]``
(``c = cos f``, ``s = sin f``), so ``R_SB = R_BS^T = rot_z(f)``, the *active*
rotation by ``+f`` about ``sigma_3``. Then Romano's Eq. 37,
``R_BN = R_BS R_SN``, transposed, reads

    R_NB(t) = R_NS(t) @ rot_z(f(t)),        R_NS(0) = R_NB(0) = R0,

(Assumptions 1: ``R_BS(0) = I``), where ``R_NS`` obeys ``dR_NS/dt = R_NS
Omega(S omega_SN)`` (Eq. 35) with the sphere's body rate ``S omega_SN`` linear
in time for Theorems 2-4 (constant for Theorem 5). That kinematics is the
virtual-sphere primitive :func:`rigidspin.analytic.spherical.sphere_attitude`
(Romano Sec. 3, Theorem 1 / Corollary 2), used here for Theorems 2-4.
Theorem 5 is elementary (Eq. 62-64).

Angles that grow without bound (``f ~ (I - I3)/I r t``, the sphere's rotation
angle ``|omega| t``) are formed in double-double arithmetic (error-free
products) and reduced modulo ``2 pi`` with a two-part ``2 pi``, so this module's
evaluation cost and the absolute phase error (about 1e-16 rad) do not grow
with ``t`` (the sphere primitive used by Theorems 2-4 has the same property).
Phases of ``2**52`` rad or more are refused with ValueError.

References
----------
M. Romano, "Exact analytic solutions for the rotation of an axially symmetric
rigid body subjected to a constant torque", Celest. Mech. Dyn. Astr. 101,
375-390 (2008), Sections 4 and 5.
D. Hestenes, New Foundations for Classical Mechanics, Kluwer (1999).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..rotations import axis_angle_dcm, orthonormality_error
from ..special.eft import dd_add, dd_div, dd_mul, dd_sqrt, reduce_2pi
from ..special.eft import two_prod as _two_prod
from ..special.eft import two_sum as _two_sum
from ._common import as_times, numpy_work, resolve_engine

__all__ = [
    "theorem2",
    "theorem3",
    "theorem3_rate",
    "theorem4",
    "theorem5",
    "classify",
    "why_not",
    "solve_axisymmetric",
    "THEOREMS",
    "theorem2_batch",
    "theorem3_batch",
    "theorem4_batch",
    "theorem5_batch",
    "classify_batch",
]

THEOREMS = ("theorem2", "theorem3", "theorem4", "theorem5")

def _dd(x):
    """A double as a double-double pair (the ``dd_*`` helpers of :mod:`rigidspin.special.eft`)."""
    return float(x), 0.0


# ---------------------------------------------------------------------------
# input handling
# ---------------------------------------------------------------------------


def _inertia(I, I3):
    I = float(I)
    I3 = float(I3)
    if not (np.isfinite(I) and np.isfinite(I3) and I > 0 and I3 > 0):
        raise ValueError(f"moments of inertia must be finite and > 0, got I={I}, I3={I3}")
    return I, I3


def _omega0(omega0):
    w = np.asarray(omega0, dtype=float)
    if w.shape != (3,) or not np.isfinite(w).all():
        raise ValueError(f"omega0 must be 3 finite numbers (rad/s), got {omega0!r}")
    return w


def _rot0(R0):
    if R0 is None:
        return np.eye(3)
    R = np.asarray(R0, dtype=float)
    if R.shape != (3, 3) or not np.isfinite(R).all():
        raise ValueError(f"R0 must be a finite 3x3 rotation matrix, got shape {R.shape}")
    err = float(orthonormality_error(R))
    if err > 1e-9:
        raise ValueError(f"R0 is not a proper rotation matrix (orthonormality error {err:.3g})")
    return R


def _out(omega, R, scalar):
    if scalar:
        return omega[0], R[0]
    return omega, R


def _spin_ratio(I, I3):
    """``(I - I3)/I`` in double-double: ``omega_e = (I - I3)/I r`` (Romano Eq. 51)."""
    return dd_div(_two_sum(I, -I3), _dd(I))


def _body_from_sphere(f_red, pbar, qbar, r, R_NS):
    """Romano Eqs. 36-37 in this project's convention.

    Eq. 36: ``B omega_BN = B omega_BS + R_BS S omega_SN`` with ``R_BS = rot_z(-f)``
    (Eq. 27), giving ``[c pbar + s qbar, -s pbar + c qbar, r]`` (Eqs. 39, 47, 58);
    Eq. 37 transposed: ``R_NB = R_NS R_SB = R_NS rot_z(f)``.
    """
    c, s = np.cos(f_red), np.sin(f_red)
    omega = np.stack([c * pbar + s * qbar, -s * pbar + c * qbar, r], axis=-1)
    # R_NS rot_z(f) by its columns (rot_z = [[c, -s, 0], [s, c, 0], [0, 0, 1]]): the compiled body step's
    # operations in its order, so both engines and the batch give the same bits (a matmul may go through BLAS,
    # whose fused multiply-adds round differently)
    R_NS = np.asarray(R_NS)
    x, y = R_NS[..., 0], R_NS[..., 1]
    c, s = c[..., None], s[..., None]
    R_NB = np.stack([x * c + y * s, -x * s + y * c, np.broadcast_to(R_NS[..., 2], x.shape)], axis=-1)
    return omega, R_NB


def _sphere(t, omega_s0, omega_s_dot, R0, engine="auto"):
    """Virtual-sphere kinematics ``dR_NS/dt = R_NS Omega(omega_s0 + omega_s_dot t)``."""
    from .spherical import sphere_attitude  # Romano Sec. 3, Theorem 1 / Corollary 2

    R = np.asarray(sphere_attitude(t, omega_s0, omega_s_dot, R0=R0, engine=engine), dtype=float)
    return R.reshape(t.shape + (3, 3))


def _engine(engine, tt):
    """``engine`` resolved once for a theorem's whole evaluation (its sphere and its body step), as
    :func:`._common.resolve_engine` chooses for the "spherical" family."""
    return resolve_engine(engine, "spherical", numpy_work("spherical", times=tt.size))


def _compiled_body(engine, tt, R_NS, **phase):
    """The phase ``f`` and :func:`_body_from_sphere` in the compiled kernel (:func:`._spherical_nb.body_from_sphere`,
    ``phase`` its arguments) on engine "numba": (omega, R_NB), or None where the numpy path is to do it (engine
    "numpy", no times, a phase of 2**52 rad or more: the numpy path gives the message)."""
    if engine != "numba" or not tt.size:
        return None
    from ._spherical_nb import body_from_sphere

    return body_from_sphere(tt, R_NS, **phase)


# ---------------------------------------------------------------------------
# Theorems 2-5
# ---------------------------------------------------------------------------


def theorem2(
    t: ArrayLike,
    I: float,
    I3: float,
    M3: float,
    omega0: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    engine: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Romano's Theorem 2: constant torque along the symmetry axis, any ``omega0``.

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s (initial state at ``t = 0``).
    I : float
        Equal transverse moment of inertia ``I1 = I2 = I``, kg m^2.
    I3 : float
        Axial moment of inertia, kg m^2.
    M3 : float
        Body-fixed torque along ``sigma_3``, N m (Romano's ``m_3 = I U_3``).
    omega0 : array_like, shape (3,)
        Initial body rate ``[p0, q0, r0]``, rad/s, body components.
    R0 : array_like, shape (3, 3), optional
        Initial attitude ``R_NB(0)`` (body to inertial); identity by default.
    engine : {"auto", "numpy", "numba"}, optional
        "numpy": the reference; "numba": the compiled virtual-sphere kernel and body step (equal to the
        numpy path to round-off, tested); "auto" (default): as :func:`._common.resolve_engine` chooses.

    Returns
    -------
    omega : ndarray, shape (N, 3) (or (3,) for scalar t)
        Body rate of B relative to N in body components, rad/s (Eq. 39).
    R_NB : ndarray, shape (N, 3, 3) (or (3, 3))
        Attitude, maps body components to inertial (Eq. 40 transposed).
    """
    tt, scalar = as_times(t)
    I, I3 = _inertia(I, I3)
    M3 = float(M3)
    p0, q0, r0 = _omega0(omega0).tolist()  # Python floats: the scalar double-double steps 4x cheaper
    R0 = _rot0(R0)
    eng = _engine(engine, tt)
    U3 = M3 / I  # Romano Eq. 44: U_3 = m_3 / I
    # Romano Eq. 32: S omega_SN(0) = [p0, q0, I3/I r0]; Eq. 44: rbar = I3/I r0 + U3 t
    omega_s0 = np.array([p0, q0, I3 / I * r0])
    R_NS = _sphere(tt, omega_s0, np.array([0.0, 0.0, U3]), R0, eng)  # Eq. 35 via Corollary 2
    # Romano Eq. 41 / 46: f = A (I3/I r0 t + U3/2 t^2), A = (I - I3)/I3,
    # written f = (I - I3)/I (r0 t + m3/(2 I3) t^2), evaluated in double-double.
    k = _spin_ratio(I, I3)
    half_m3_over_I3 = dd_div(_dd(M3), _dd(2.0 * I3))
    # Romano Eq. 39: r = r0 + I/I3 U3 t = r0 + M3/I3 t; (pbar, qbar) = (p0, q0) (Eq. 44)
    out = _compiled_body(eng, tt, R_NS, p0=p0, q0=q0, r0=r0, rd=M3 / I3, a=r0, b=half_m3_over_I3, k=k)
    if out is None:
        g = dd_add(_two_prod(r0, tt), dd_mul(half_m3_over_I3, _two_prod(tt, tt)))
        out = _body_from_sphere(reduce_2pi(*dd_mul(k, g)), p0, q0, r0 + (M3 / I3) * tt, R_NS)
    return _out(*out, scalar)


def theorem3_rate(I: float, I3: float, r0: float) -> float:
    """Turning rate of Theorem 3's torque about ``sigma_3``: ``(I3 - I)/I r0``, rad/s.

    This is ``-omega_e`` (Romano Eq. 51 and the statement of Theorem 3): the torque
    then stays fixed in the virtual-sphere frame S (Eq. 54).
    """
    I, I3 = _inertia(I, I3)
    return (I3 - I) / I * float(r0)


def theorem3(
    t: ArrayLike,
    I: float,
    I3: float,
    magnitude: float,
    phase: float,
    omega0: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    engine: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Romano's Theorem 3: transverse torque turning about the symmetry axis.

    The body torque is ``M_B(t) = magnitude [cos(rate t + phase), sin(rate t + phase), 0]``
    with ``rate = theorem3_rate(I, I3, r0) = (I3 - I)/I r0`` (no axial torque,
    so ``r = r0`` stays constant). Romano's Eq. 53 is the case ``phase = 0``.
    The torque is taken to turn at exactly ``(I3 - I)/I r0`` of the given doubles
    (the phase ``f`` is formed in double-double); a torque model using the rounded
    double rate drifts from it by ~1e-16 ``|rate| t`` rad in angle, and that input
    difference can be amplified in the attitude over long horizons.

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s.
    I, I3 : float
        Transverse and axial moments of inertia, kg m^2.
    magnitude : float
        Torque magnitude ``m``, N m (Romano's ``U = m / I``).
    phase : float
        Torque direction at ``t = 0`` in the body 1-2 plane, rad from ``sigma_1``.
    omega0 : array_like, shape (3,)
        Initial body rate ``[p0, q0, r0]``, rad/s.
    R0 : array_like, shape (3, 3), optional
        Initial attitude ``R_NB(0)``, body to inertial.
    engine : {"auto", "numpy", "numba"}, optional
        "numpy": the reference; "numba": the compiled virtual-sphere kernel and body step (equal to the
        numpy path to round-off, tested); "auto" (default): as :func:`._common.resolve_engine` chooses.

    Returns
    -------
    omega : ndarray, shape (N, 3)
        Body rate, rad/s (Eq. 47, generalised to any phase).
    R_NB : ndarray, shape (N, 3, 3)
        Attitude, body to inertial (Eq. 48 transposed).
    """
    tt, scalar = as_times(t)
    I, I3 = _inertia(I, I3)
    m = float(magnitude)
    phase = float(phase)
    p0, q0, r0 = _omega0(omega0).tolist()
    R0 = _rot0(R0)
    U = m / I  # Romano Eq. 55: U = m / I
    # With rate = -omega_e, M_B = rot_z(-f) m [cos phase, sin phase, 0] (Eq. 53 with
    # a phase), so S m = R_SB B m = m [cos phase, sin phase, 0] is constant (Eq. 54).
    u1, u2 = U * np.cos(phase), U * np.sin(phase)
    # Romano Eq. 55: S omega_SN = [p0 + U1 t, q0 + U2 t, I3/I r0]. Corollary 2 with an
    # arbitrary constant torque direction is inside sphere_attitude (it replaces
    # the fixed R_SK of Eq. 49, which is the case phase = 0).
    omega_s0 = np.array([p0, q0, I3 / I * r0])
    eng = _engine(engine, tt)
    R_NS = _sphere(tt, omega_s0, np.array([u1, u2, 0.0]), R0, eng)
    # Romano Eq. 50-52: f = omega_e t, omega_e = (I - I3)/I r0 (double-double)
    omega_e = dd_mul(_spin_ratio(I, I3), _dd(r0))
    # Romano Eq. 47: r = r0; pbar = p0 + u1 t, qbar = q0 + u2 t
    out = _compiled_body(eng, tt, R_NS, p0=p0, q0=q0, r0=r0, u1=u1, u2=u2, a=omega_e)
    if out is None:
        f_red = reduce_2pi(*dd_mul(omega_e, (tt, np.zeros_like(tt))))
        out = _body_from_sphere(f_red, p0 + u1 * tt, q0 + u2 * tt, np.full_like(tt, r0), R_NS)
    return _out(*out, scalar)


def theorem4(
    t: ArrayLike,
    I: float,
    I3: float,
    M1: float,
    M2: float,
    omega0: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    engine: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Romano's Theorem 4: body-fixed transverse torque with ``r0 = 0``.

    With ``r(0) = 0`` and no axial torque, ``r`` stays 0, ``omega_e = 0`` and B
    stays aligned with the virtual sphere S (Romano, proof of Theorem 4): the
    body moves as a sphere of inertia ``I``.

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s.
    I, I3 : float
        Transverse and axial moments of inertia, kg m^2.
    M1, M2 : float
        Body-fixed torque components along ``sigma_1``, ``sigma_2``, N m.
        (Romano takes the torque along ``sigma_1`` without loss of generality; any
        transverse direction is accepted here.)
    omega0 : array_like, shape (3,)
        Initial body rate ``[p0, q0, r0]``, rad/s, with ``r0 == 0`` exactly.
    R0 : array_like, shape (3, 3), optional
        Initial attitude ``R_NB(0)``, body to inertial.
    engine : {"auto", "numpy", "numba"}, optional
        "numpy": the reference; "numba": the compiled virtual-sphere kernel and body step (equal to the
        numpy path to round-off, tested); "auto" (default): as :func:`._common.resolve_engine` chooses.

    Returns
    -------
    omega : ndarray, shape (N, 3)
        ``[p0 + M1/I t, q0 + M2/I t, 0]``, rad/s (Eq. 56).
    R_NB : ndarray, shape (N, 3, 3)
        Attitude, body to inertial (Eq. 57 transposed: ``R_NB = R_NS``).

    Raises
    ------
    ValueError
        If ``r0 != 0`` (and ``I != I3``): the transverse torque would then turn in
        the sphere frame and no theorem of Romano's applies.
    """
    tt, scalar = as_times(t)
    I, I3 = _inertia(I, I3)
    M1 = float(M1)
    M2 = float(M2)
    w0 = _omega0(omega0)
    if w0[2] != 0.0 and I != I3:
        raise ValueError(
            f"Theorem 4 needs r0 = 0 exactly (got r0 = {float(w0[2])!r} rad/s); with r0 != 0 a "
            "body-fixed transverse torque on an axisymmetric body matches none of "
            "Romano's Theorems 2-5"
        )
    R0 = _rot0(R0)
    # Romano Eq. 56: omega = [p0 + U t, q0, 0] (torque along sigma_1); any transverse
    # direction: omega = omega0 + [M1, M2, 0]/I t (Euler Eq. 3 with r = 0).
    w_dot = np.array([M1 / I, M2 / I, 0.0])
    omega = w0[None, :] + w_dot[None, :] * tt[:, None]
    # Romano Eq. 57: R_BN = R_SN; Eq. 32 with r0 = 0: S omega_SN(0) = omega0
    R = _sphere(tt, w0, w_dot, R0, engine)
    return _out(omega, R, scalar)


def theorem5(
    t: ArrayLike,
    I: float,
    I3: float,
    omega0: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    engine: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Romano's Theorem 5: torque-free axisymmetric body (regular precession).

    Closed form with cos/sin only: ``R_NB(t) = R0 rot(a, |wbar| t) rot_z(f(t))`` with
    ``wbar = [p0, q0, I3/I r0]`` (Eq. 32), ``a = wbar/|wbar|`` (Eq. 64) and
    ``f = (I - I3)/I r0 t`` (Eq. 60).

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s (any real value).
    I, I3 : float
        Transverse and axial moments of inertia, kg m^2.
    omega0 : array_like, shape (3,)
        Initial body rate ``[p0, q0, r0]``, rad/s.
    R0 : array_like, shape (3, 3), optional
        Initial attitude ``R_NB(0)``, body to inertial.
    engine : {"auto", "numpy", "numba"}, optional
        "numpy": the reference; "numba": the compiled virtual-sphere kernel and body step (equal to the
        numpy path to round-off, tested); "auto" (default): as :func:`._common.resolve_engine` chooses.

    Returns
    -------
    omega : ndarray, shape (N, 3)
        Body rate, rad/s (Eq. 58).
    R_NB : ndarray, shape (N, 3, 3)
        Attitude, body to inertial (Eq. 59 transposed).
    """
    tt, scalar = as_times(t)
    I, I3 = _inertia(I, I3)
    p0, q0, r0 = _omega0(omega0).tolist()
    R0 = _rot0(R0)
    zero = np.zeros_like(tt)
    # Romano Eq. 32: S omega_SN(0) = [p0, q0, I3/I r0], constant (Eq. 61: h = h0)
    rbar = dd_div(_two_prod(I3, r0), _dd(I))
    wbar = np.array([p0, q0, rbar[0]])
    # Romano Eq. 63: phi = |S omega_SN(0)| t, |.| in double-double
    n2 = dd_add(dd_add(_two_prod(p0, p0), _two_prod(q0, q0)), dd_mul(rbar, rbar))
    nrm = dd_sqrt(n2)
    if nrm[0] > 0.0:
        a = wbar / nrm[0]  # Romano Eq. 64
        phi = reduce_2pi(*dd_mul(nrm, (tt, zero)))
        # Romano Eq. 62 (R_SN = rot(a, -phi) R_SN(0)) transposed:
        # R_NS(t) = R_NS(0) rot(a, phi), with R_NS(0) = R_NB(0) = R0 (Assumptions 1)
        R_NS = R0 @ axis_angle_dcm(a, phi)
    else:
        R_NS = np.broadcast_to(R0, tt.shape + (3, 3))
    # Romano Eq. 58 / 60: omega_e = (I - I3)/I r0, f = omega_e t (double-double)
    omega_e = dd_mul(_spin_ratio(I, I3), _dd(r0))
    out = _compiled_body(_engine(engine, tt), tt, R_NS, p0=p0, q0=q0, r0=r0, a=omega_e)
    if out is None:
        out = _body_from_sphere(reduce_2pi(*dd_mul(omega_e, (tt, zero))), p0, q0, np.full_like(tt, r0), R_NS)
    return _out(*out, scalar)


# ---------------------------------------------------------------------------
# which theorem applies
# ---------------------------------------------------------------------------


def _diagnose(inertia, torque_body, torque_rotating, omega0, rtol):
    In = np.asarray(inertia, dtype=float)
    if In.shape != (3,) or not np.all(np.isfinite(In)) or np.any(In <= 0):
        raise ValueError(f"inertia must be 3 finite positive moments (kg m^2), got {inertia!r}")
    w0 = _omega0(omega0)
    if torque_body is not None and torque_rotating is not None:
        raise ValueError("give either torque_body or torque_rotating, not both")
    if not rtol >= 0:
        raise ValueError(f"rtol must be >= 0, got {rtol!r}")
    I1, I2, I3 = (float(v) for v in In)

    def close(a, b):
        return abs(a - b) <= rtol * max(abs(a), abs(b))

    M = None
    if torque_body is not None:
        M = np.asarray(torque_body, dtype=float)
        if M.shape != (3,) or not np.all(np.isfinite(M)):
            raise ValueError(f"torque_body must be 3 finite numbers (N m), got {torque_body!r}")
    rot = None
    if torque_rotating is not None:
        rot = tuple(float(v) for v in torque_rotating)
        if len(rot) != 3 or not all(np.isfinite(rot)):
            raise ValueError(
                f"torque_rotating must be (magnitude, rate, phase), got {torque_rotating!r}"
            )
    free = (M is None or not np.any(M)) and (rot is None or rot[0] == 0.0)

    if close(I1, I2) and close(I1, I3) and close(I2, I3):
        if free or M is not None:
            return "sphere", (
                "spherical body (I1 = I2 = I3): Romano's Theorem 1 / Corollary 2 "
                "(rigidspin.analytic.spherical) applies"
            )
        if rot is not None and rot[1] == 0.0:
            return "sphere", (
                "spherical body with a non-rotating (rate 0) transverse torque: a constant "
                "body torque, Romano's Theorem 1 / Corollary 2 applies"
            )
        return None, (
            f"spherical body with a torque turning in the body at rate {rot[1]!r} rad/s: "
            "the body rate is not linear in time and none of Romano's theorems applies"
        )
    if not close(I1, I2):
        other = ""
        if close(I2, I3):
            other = " (it is symmetric about axis 1: relabel the axes so the symmetry axis is 3)"
        elif close(I1, I3):
            other = " (it is symmetric about axis 2: relabel the axes so the symmetry axis is 3)"
        return None, (
            f"I1 = {I1!r} and I2 = {I2!r} differ (relative tolerance {rtol:g}): Romano's "
            f"Theorems 2-5 need an axisymmetric body with I1 = I2{other}"
        )
    shape = "oblate" if I3 > I1 else "prolate"
    if free:
        return "theorem5", f"torque-free axisymmetric ({shape}) body: Romano's Theorem 5 applies"
    p0, q0, r0 = (float(v) for v in w0)
    if M is not None:
        nM = float(np.linalg.norm(M))
        transverse = float(np.hypot(M[0], M[1]))
        if transverse <= rtol * nM:
            return "theorem2", (
                f"axisymmetric ({shape}) body with a body-fixed torque along the symmetry "
                "axis: Romano's Theorem 2 applies (any initial rate)"
            )
        if abs(M[2]) <= rtol * nM:
            if r0 == 0.0:
                return "theorem4", (
                    f"axisymmetric ({shape}) body with a body-fixed transverse torque and "
                    "r0 = 0: Romano's Theorem 4 applies"
                )
            return None, (
                f"axisymmetric ({shape}) body with a body-fixed transverse torque and "
                f"r0 = {r0!r} rad/s != 0 matches none of Romano's Theorems 2-5 (Theorem 4 "
                "needs r0 = 0 exactly)"
            )
        return None, (
            f"axisymmetric ({shape}) body with a general body-fixed torque (both axial and "
            f"transverse parts) and r0 = {r0!r} rad/s matches none of Romano's Theorems 2-5"
            + (
                ""
                if r0 != 0.0
                else " (Theorem 2 needs the torque along axis 3, Theorem 4 a transverse torque)"
            )
        )
    # rotating transverse torque
    m, rate, _ = rot
    I = 0.5 * (I1 + I2)
    rate3 = (I3 - I) / I * r0
    scale = abs(I3 - I) / I * float(np.linalg.norm(w0))
    if abs(rate - rate3) <= rtol * scale:
        return "theorem3", (
            f"axisymmetric ({shape}) body with a transverse torque turning at "
            "(I3 - I)/I r0: Romano's Theorem 3 applies"
        )
    return None, (
        f"axisymmetric ({shape}) body with a transverse torque turning at {rate!r} rad/s "
        f"matches none of Romano's Theorems 2-5: Theorem 3 needs the rate "
        f"(I3 - I)/I r0 = {rate3!r} rad/s"
    )


def classify(
    inertia: ArrayLike,
    torque_body: ArrayLike | None,
    torque_rotating: tuple[float, float, float] | None,
    omega0: ArrayLike,
    rtol: float = 1e-12,
) -> str | None:
    """Which of Romano's closed forms applies to a case, if any.

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Principal moments ``I1, I2, I3``, kg m^2 (symmetry axis must be axis 3).
    torque_body : array_like, shape (3,), or None
        Constant body-fixed torque, N m.
    torque_rotating : (magnitude, rate, phase) or None
        Transverse torque ``magnitude [cos(rate t + phase), sin(rate t + phase), 0]``
        (N m, rad/s, rad).
    omega0 : array_like, shape (3,)
        Initial body rate, rad/s.
    rtol : float
        Relative tolerance of the equalities tested: ``I1 = I2`` (and ``= I3``),
        a vanishing transverse or axial torque component relative to ``|M|``, and
        Theorem 3's rate relative to ``|I3 - I|/I |omega0|``. Theorem 4's
        ``r0 = 0`` is tested exactly. A near match within ``rtol`` makes an error
        of that relative order when the theorem is then used.

    Returns
    -------
    str or None
        ``"theorem2"`` .. ``"theorem5"``, ``"sphere"`` (``I1 = I2 = I3``: the
        spherical module's case), or None when none applies (see :func:`why_not`).
    """
    return _diagnose(inertia, torque_body, torque_rotating, omega0, rtol)[0]


def why_not(
    inertia: ArrayLike,
    torque_body: ArrayLike | None,
    torque_rotating: tuple[float, float, float] | None,
    omega0: ArrayLike,
    rtol: float = 1e-12,
) -> str:
    """Human explanation of :func:`classify`'s answer (same arguments).

    Says which theorem applies and why, or why none of Romano's Theorems 2-5
    matches the case.
    """
    return _diagnose(inertia, torque_body, torque_rotating, omega0, rtol)[1]


def solve_axisymmetric(
    t: ArrayLike,
    inertia: ArrayLike,
    omega0: ArrayLike,
    *,
    torque: ArrayLike | None = None,
    torque_rotating: tuple[float, float, float] | None = None,
    R0: ArrayLike | None = None,
    rtol: float = 1e-12,
) -> tuple[str, NDArray[np.float64], NDArray[np.float64]]:
    """Run whichever of Romano's closed forms applies (see :func:`classify`).

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s.
    inertia : array_like, shape (3,)
        Principal moments ``I1, I2, I3``, kg m^2, symmetry axis 3.
    omega0 : array_like, shape (3,)
        Initial body rate, rad/s.
    torque : array_like, shape (3,), optional
        Constant body-fixed torque, N m.
    torque_rotating : (magnitude, rate, phase), optional
        Rotating transverse torque (N m, rad/s, rad).
    R0 : array_like, shape (3, 3), optional
        ``R_NB(0)``, body to inertial.
    rtol : float
        Tolerance of :func:`classify`. Components it treats as zero (a transverse
        torque part for Theorem 2, an axial one for Theorem 4) are dropped, and
        ``I = (I1 + I2)/2``: a near match costs an error of relative order ``rtol``.

    Returns
    -------
    name : str
        The theorem used (``"theorem2"`` .. ``"theorem5"`` or ``"sphere"``).
    omega : ndarray, shape (N, 3)
        Body rate, rad/s.
    R_NB : ndarray, shape (N, 3, 3)
        Attitude, body to inertial.

    Raises
    ------
    ValueError
        When none applies; the message is :func:`why_not`'s explanation.
    """
    name, why = _diagnose(inertia, torque, torque_rotating, omega0, rtol)
    if name is None:
        raise ValueError(why)
    I1, I2, I3 = (float(v) for v in np.asarray(inertia, dtype=float))
    I = 0.5 * (I1 + I2)
    w0 = _omega0(omega0)
    if name == "sphere":
        from .spherical import sphere

        if torque_rotating is not None:  # rate 0 (classify): a constant body torque
            m, _, ph = (float(v) for v in torque_rotating)
            torque = [m * np.cos(ph), m * np.sin(ph), 0.0]
        M = np.zeros(3) if torque is None else np.asarray(torque, dtype=float)
        omega, R = sphere(t, (I1 + I2 + I3) / 3.0, M, w0, R0)
    elif name == "theorem5":
        omega, R = theorem5(t, I, I3, w0, R0)
    elif name == "theorem2":
        omega, R = theorem2(t, I, I3, float(np.asarray(torque, dtype=float)[2]), w0, R0)
    elif name == "theorem4":
        M = np.asarray(torque, dtype=float)
        omega, R = theorem4(t, I, I3, M[0], M[1], w0, R0)
    else:
        m, _, ph = (float(v) for v in torque_rotating)
        omega, R = theorem3(t, I, I3, m, ph, w0, R0)
    return name, omega, R


# ---------------------------------------------------------------------------
# K cases at once (solve_batch): Theorems 2-5 vectorised over cases
# ---------------------------------------------------------------------------


def _reduce_rows(hi, lo):
    """:func:`reduce_2pi` of (K, N) phases; rows with a phase of ``2**52`` rad or more (or not
    finite) become NaN and are flagged (the scalar theorem then gives their ValueError)."""
    from .spherical import _reduce_rows as reduce_rows

    return reduce_rows(hi, lo)


def _batch_args(t, I, I3, omega0):
    tt, _ = as_times(t)
    I = np.asarray(I, dtype=float).reshape(-1)
    I3 = np.asarray(I3, dtype=float).reshape(-1)
    w0 = np.asarray(omega0, dtype=float).reshape(-1, 3)
    bad = ~(np.isfinite(I) & np.isfinite(I3) & (I > 0) & (I3 > 0) & np.all(np.isfinite(w0), 1))
    I, I3 = np.where(bad, 1.0, I), np.where(bad, 1.0, I3)
    w0 = np.where(bad[:, None], 0.0, w0)
    return tt, I, I3, w0, bad


def _finish(omega, R, bad):
    omega[bad] = np.nan
    R[bad] = np.nan
    return omega, R, bad


def _col(x):
    return np.asarray(x)[:, None]


def theorem2_batch(t, I, I3, M3, omega0, R0=None):
    """:func:`theorem2` for K cases (shared times ``t`` (N,) and ``R0``; ``I``, ``I3``, ``M3``
    (K,), ``omega0`` (K, 3)): ``omega`` (K, N, 3), ``R_NB`` (K, N, 3, 3), ``bad`` (K,) cases
    left NaN (invalid inputs, phases of ``2**52`` rad or more: the scalar call gives the error).
    Same operations as :func:`theorem2`, vectorised over cases."""
    from .spherical import attitude_batch

    tt, I, I3, w0, bad = _batch_args(t, I, I3, omega0)
    M3 = np.asarray(M3, dtype=float).reshape(-1)
    bad |= ~np.isfinite(M3)
    M3 = np.where(bad, 0.0, M3)
    R0 = _rot0(R0)
    p0, q0, r0 = w0.T
    U3 = M3 / I  # Romano Eq. 44: U_3 = m_3 / I
    # Romano Eq. 32: S omega_SN(0) = [p0, q0, I3/I r0]; Eq. 44: rbar = I3/I r0 + U3 t
    omega_s0 = np.stack([p0, q0, I3 / I * r0], -1)
    z = np.zeros_like(U3)
    R_NS, sb = attitude_batch(tt, omega_s0, np.stack([z, z, U3], -1), R0)  # Eq. 35 via Corollary 2
    # Romano Eq. 41 / 46: f = (I - I3)/I (r0 t + m3/(2 I3) t^2), in double-double
    k = dd_div(_two_sum(I, -I3), (I, np.zeros_like(I)))  # (I - I3)/I, as _spin_ratio
    h = dd_div((M3, z), (2.0 * I3, z))
    g = dd_add(_two_prod(_col(r0), tt), dd_mul((_col(h[0]), _col(h[1])), _two_prod(tt, tt)))
    f_red, fb = _reduce_rows(*dd_mul((_col(k[0]), _col(k[1])), g))
    # Romano Eq. 39: r = r0 + M3/I3 t; (pbar, qbar) = (p0, q0) (Eq. 44)
    r = _col(r0) + _col(M3 / I3) * tt
    omega, R = _body_from_sphere(f_red, _col(p0), _col(q0), r, R_NS)
    return _finish(omega, R, bad | sb | fb)


def theorem3_batch(t, I, I3, magnitude, phase, omega0, R0=None):
    """:func:`theorem3` for K cases (``magnitude``, ``phase`` shared floats; otherwise as
    :func:`theorem2_batch`)."""
    from .spherical import attitude_batch

    tt, I, I3, w0, bad = _batch_args(t, I, I3, omega0)
    m, phase = float(magnitude), float(phase)
    R0 = _rot0(R0)
    p0, q0, r0 = w0.T
    U = m / I  # Romano Eq. 55: U = m / I
    u1, u2 = U * np.cos(phase), U * np.sin(phase)  # S m constant (Eq. 54)
    # Romano Eq. 55: S omega_SN = [p0 + U1 t, q0 + U2 t, I3/I r0]
    omega_s0 = np.stack([p0, q0, I3 / I * r0], -1)
    R_NS, sb = attitude_batch(tt, omega_s0, np.stack([u1, u2, np.zeros_like(u1)], -1), R0)
    # Romano Eq. 50-52: f = omega_e t, omega_e = (I - I3)/I r0 (double-double)
    oe = dd_mul(dd_div(_two_sum(I, -I3), (I, np.zeros_like(I))), (r0, np.zeros_like(r0)))
    f_red, fb = _reduce_rows(*dd_mul((_col(oe[0]), _col(oe[1])), (tt, np.zeros_like(tt))))
    pbar = _col(p0) + _col(u1) * tt
    qbar = _col(q0) + _col(u2) * tt
    # Romano Eq. 47: r = r0
    omega, R = _body_from_sphere(f_red, pbar, qbar, np.broadcast_to(_col(r0), pbar.shape), R_NS)
    return _finish(omega, R, bad | sb | fb)


def theorem4_batch(t, I, I3, M1, M2, omega0, R0=None):
    """:func:`theorem4` for K cases (``M1``, ``M2`` (K,)); cases with ``r0 != 0`` (and
    ``I != I3``) are flagged ``bad`` (the scalar call raises for them)."""
    from .spherical import attitude_batch

    tt, I, I3, w0, bad = _batch_args(t, I, I3, omega0)
    M1 = np.asarray(M1, dtype=float).reshape(-1)
    M2 = np.asarray(M2, dtype=float).reshape(-1)
    bad |= ~(np.isfinite(M1) & np.isfinite(M2)) | ((w0[:, 2] != 0.0) & (I != I3))
    M1, M2 = np.where(bad, 0.0, M1), np.where(bad, 0.0, M2)
    R0 = _rot0(R0)
    # Romano Eq. 56 (any transverse direction): omega = omega0 + [M1, M2, 0]/I t
    w_dot = np.stack([M1 / I, M2 / I, np.zeros_like(I)], -1)
    omega = w0[:, None, :] + w_dot[:, None, :] * tt[None, :, None]
    # Romano Eq. 57: R_BN = R_SN; Eq. 32 with r0 = 0: S omega_SN(0) = omega0
    R, sb = attitude_batch(tt, w0, w_dot, R0)
    return _finish(omega, R, bad | sb)


def theorem5_batch(t, I, I3, omega0, R0=None):
    """:func:`theorem5` for K cases (elementary: no branch, fully vectorised)."""
    tt, I, I3, w0, bad = _batch_args(t, I, I3, omega0)
    R0 = _rot0(R0)
    p0, q0, r0 = w0.T
    z = np.zeros_like(r0)
    # Romano Eq. 32: S omega_SN(0) = [p0, q0, I3/I r0], constant (Eq. 61: h = h0)
    rbar = dd_div(_two_prod(I3, r0), (I, z))
    wbar = np.stack([p0, q0, rbar[0]], -1)
    # Romano Eq. 63: phi = |S omega_SN(0)| t, |.| in double-double
    nrm = dd_sqrt(dd_add(dd_add(_two_prod(p0, p0), _two_prod(q0, q0)), dd_mul(rbar, rbar)))
    nz = nrm[0] > 0.0
    a = np.divide(wbar, nrm[0][:, None], out=np.zeros_like(wbar), where=nz[:, None])  # Romano Eq. 64
    tz = (np.broadcast_to(tt, (r0.size, tt.size)), np.zeros((r0.size, tt.size)))
    phi, pb = _reduce_rows(*dd_mul((_col(nrm[0]), _col(nrm[1])), tz))
    # Romano Eq. 62 transposed: R_NS(t) = R0 rot(a, phi)
    R_NS = R0 @ axis_angle_dcm(a[:, None, :], np.where(_col(nz), phi, 0.0))
    # Romano Eq. 58 / 60: omega_e = (I - I3)/I r0, f = omega_e t (double-double)
    oe = dd_mul(dd_div(_two_sum(I, -I3), (I, z)), (r0, z))
    f_red, fb = _reduce_rows(*dd_mul((_col(oe[0]), _col(oe[1])), tz))
    omega, R = _body_from_sphere(f_red, _col(p0), _col(q0), np.broadcast_to(_col(r0), f_red.shape), R_NS)
    return _finish(omega, R, bad | pb | fb)


def classify_batch(inertia, torque_body, torque_rotating, omega0, rtol=1e-12):
    """:func:`classify` for K cases at once (masks, no loop over cases).

    Parameters
    ----------
    inertia, omega0 : array_like, shape (K, 3)
        Principal moments (kg m^2) and initial body rates (rad/s) per case.
    torque_body : array_like, shape (K, 3), or None
        Body-fixed torques, N m.
    torque_rotating : (magnitude, rate, phase) or None
        Shared rotating transverse torque (N m, rad/s, rad).
    rtol : float
        As for :func:`classify`.

    Returns
    -------
    ndarray of object, shape (K,)
        ``"sphere"``, ``"theorem2"`` .. ``"theorem5"`` or None per case; None also for
        inputs :func:`classify` rejects (non-finite, non-positive inertia).
    """
    In = np.asarray(inertia, dtype=float).reshape(-1, 3)
    w0 = np.asarray(omega0, dtype=float).reshape(-1, 3)
    K = In.shape[0]
    valid = np.all(np.isfinite(In), 1) & np.all(In > 0, 1) & np.all(np.isfinite(w0), 1)
    I1, I2, I3 = In.T

    def close(a, b):
        return np.abs(a - b) <= rtol * np.maximum(np.abs(a), np.abs(b))

    M = None if torque_body is None else np.broadcast_to(np.asarray(torque_body, dtype=float), (K, 3))
    rot = None if torque_rotating is None else tuple(float(v) for v in torque_rotating)
    if M is not None:
        valid &= np.all(np.isfinite(M), 1)
        free = ~np.any(M != 0, 1)
    else:
        free = np.full(K, rot is None or rot[0] == 0.0)
    sph = close(I1, I2) & close(I1, I3) & close(I2, I3)
    ax = close(I1, I2) & ~sph
    out = np.full(K, None, dtype=object)
    # a sphere with a torque turning in the body (rate != 0) matches nothing
    out[sph & (free | (M is not None) | (rot is not None and rot[1] == 0.0))] = "sphere"
    out[ax & free] = "theorem5"
    tq = ax & ~free
    if M is not None:
        nM = np.linalg.norm(M, axis=1)
        t2 = tq & (np.hypot(M[:, 0], M[:, 1]) <= rtol * nM)
        out[t2] = "theorem2"
        out[tq & ~t2 & (np.abs(M[:, 2]) <= rtol * nM) & (w0[:, 2] == 0.0)] = "theorem4"
    elif rot is not None:
        I = 0.5 * (I1 + I2)
        rate3 = (I3 - I) / I * w0[:, 2]
        scale = np.abs(I3 - I) / I * np.linalg.norm(w0, axis=1)
        out[tq & (np.abs(rot[1] - rate3) <= rtol * scale)] = "theorem3"
    out[~valid] = None
    return out
