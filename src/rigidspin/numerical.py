"""Numerical reference propagator: the yardstick every closed form is held to.

Integrates, with scipy's DOP853, one of three models:

``"full"``
    Euler's equations (Romano Eq. 3; Tsiotras & Longuski Eq. 1), the attitude
    kinematics ``dR_NB/dt = R_NB skew(omega)`` (Romano Eq. 4) carried as a
    unit quaternion, ``dq/dt = q (x) [omega, 0] / 2``, normalised at output,
    and with a force the inertial velocity ``dv/dt = R_NB f / m``.
``"spinup"``
    The approximating equations that the spin-up solutions solve exactly:
    Euler's equations with the gyroscopic term of the third equation dropped,
    ``d omega_3/dt = M_3 / I_3`` (Tsiotras & Longuski Eq. 3 / 28; Beck &
    Longuski Eq. 3). Kinematics and velocity as in ``"full"``.
``"small-angle"``
    Beck & Longuski's full approximating system: omega from their Eq. 3,
    the small-angle 3-1-2 kinematics of their Eq. 22
    (``phi_x' = omega_x + phi_y omega_z``, ``phi_y' = omega_y - phi_x omega_z``,
    ``phi_z' = omega_z``) and the acceleration through the linearised matrix of
    their Eq. 48. ``R_NB`` is returned from the angles through Eq. 47.

Torque is either body-fixed (``torque``, N m) or the rotating transverse torque
of the case files, ``M_B(t) = m [cos(rate t + phase), sin(rate t + phase), 0]``
(``torque_rotating = (m, rate, phase)``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .rotations import (
    dcm_from_euler312,
    dcm_from_quaternion,
    euler312_from_dcm,
    quaternion_from_dcm,
)

__all__ = ["Propagation", "propagate", "rate_bound", "MODELS", "DEFAULT_RTOL", "MAX_REVOLUTIONS"]

MODELS = ("full", "spinup", "small-angle")
#: Default relative tolerance; agrees with a 10x tighter run to <= 1e-10 on the examples.
DEFAULT_RTOL = 1e-12
#: Default for ``propagate(max_revolutions=...)``: a horizon whose bound on the
#: number of revolutions passes it is refused before integrating. DOP853 here
#: costs up to about 30 ms per revolution (rtol 1e-10 on the Theorem 3 example),
#: so this is hours at most; the closed forms have no such limit.
MAX_REVOLUTIONS = 1e6


class Propagation(NamedTuple):
    """Output of :func:`propagate`, arrays time-first.

    ``R_NB`` maps body to inertial components. ``velocity`` is ``None`` without
    a force; ``euler312`` is set only by the ``"small-angle"`` model. ``dense``:
    with ``propagate(dense=True)``, scipy's ``OdeSolution`` of the run (the state
    ``[omega, q (scalar last, not normalised) or angles, v]`` at any time of it).
    """

    t: NDArray[np.float64]
    omega: NDArray[np.float64]
    R_NB: NDArray[np.float64]
    quaternion: NDArray[np.float64]
    velocity: NDArray[np.float64] | None
    euler312: NDArray[np.float64] | None
    nfev: int
    dense: Any = None


def _quat_mul_vec(q: NDArray, w: NDArray) -> NDArray:
    """``q (x) [w, 0]`` for a scalar-last quaternion ``q``."""
    x, y, z, s = q
    a, b, c = w
    return np.array(
        [
            s * a + y * c - z * b,
            s * b + z * a - x * c,
            s * c + x * b - y * a,
            -(x * a + y * b + z * c),
        ]
    )


def _body_torque(torque, torque_rotating):
    if torque_rotating is not None:
        m, rate, phase = (float(v) for v in torque_rotating)

        def M(t):
            a = rate * t + phase
            return np.array([m * np.cos(a), m * np.sin(a), 0.0])

        return M
    Mc = np.zeros(3) if torque is None else np.asarray(torque, dtype=float)
    return lambda t: Mc


def rate_bound(inertia: ArrayLike, omega0: ArrayLike, torque_norm: float, T: float) -> float:
    """Upper bound of |omega| over [0, T], rad/s: ``(|I omega0| + |M| T) / min(I)`` (the angular momentum
    grows at most by ``|M| T``; T&L Lemma 4.1)."""
    I = np.asarray(inertia, dtype=float)
    return float((np.linalg.norm(I * np.asarray(omega0, dtype=float)) + torque_norm * T) / I.min())


def propagate(
    t: ArrayLike,
    inertia: ArrayLike,
    omega0: ArrayLike,
    *,
    torque: ArrayLike | None = None,
    torque_rotating: tuple[float, float, float] | None = None,
    R0: ArrayLike | None = None,
    euler0: ArrayLike | None = None,
    force: ArrayLike | None = None,
    mass: float | None = None,
    v0: ArrayLike | None = None,
    model: str = "full",
    rtol: float = DEFAULT_RTOL,
    atol_scale: float = 1e-3,
    max_revolutions: float = MAX_REVOLUTIONS,
    dense: bool = False,
) -> Propagation:
    """Integrate the rigid-body equations from ``t = 0`` to ``max(t)``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Output times, s, ``>= 0``, non-decreasing.
    inertia : array_like, shape (3,)
        Principal moments ``I1, I2, I3``, kg m^2.
    omega0 : array_like, shape (3,)
        Initial angular velocity of B relative to N in body components, rad/s.
    torque : array_like, shape (3,), optional
        Constant body-fixed torque, N m.
    torque_rotating : (m, rate, phase), optional
        Rotating transverse torque (N m, rad/s, rad); excludes ``torque``.
    R0 : array_like, shape (3, 3), optional
        ``R_NB(0)``; identity by default. (``"full"``/``"spinup"`` models.)
    euler0 : array_like, shape (3,), optional
        Initial 3-1-2 angles for ``"small-angle"`` (else from ``R0``).
    force, mass, v0 : optional
        Body-fixed force (N), mass (kg) and initial inertial velocity (m/s).
    model : {"full", "spinup", "small-angle"}
    rtol : float
        DOP853 relative tolerance. Absolute tolerances are ``atol_scale * rtol``
        times a scale per state (the largest magnitude each can reach).
    max_revolutions : float
        Refuse (ValueError) a horizon over which the body may turn more than
        this many times: ``|omega| <= (|I omega0| + max|M| T) / min(I)``
        (angular momentum grows at most by ``|M| T``), revolutions
        ``|omega| T / 2 pi``. The cost of integration grows with them.
    dense : bool
        Also return the run's dense output (``Propagation.dense``), to evaluate it at any time of the run.

    Returns
    -------
    Propagation
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1 or np.any(np.diff(t) < 0) or (t.size and t[0] < 0):
        raise ValueError("t must be a non-decreasing 1-D array of times >= 0")
    I1, I2, I3 = (float(v) for v in np.asarray(inertia, dtype=float))
    w0 = np.asarray(omega0, dtype=float).reshape(3)
    if torque is not None and torque_rotating is not None:
        raise ValueError("give either torque or torque_rotating, not both")
    Mfun = _body_torque(torque, torque_rotating)
    has_force = force is not None
    if has_force:
        if mass is None or not mass > 0:
            raise ValueError("a force needs a positive mass")
        fm = np.asarray(force, dtype=float).reshape(3) / float(mass)
    else:
        fm = np.zeros(3)
    vel0 = np.zeros(3) if v0 is None else np.asarray(v0, dtype=float).reshape(3)
    R0 = np.eye(3) if R0 is None else np.asarray(R0, dtype=float)
    gyro3 = 0.0 if model in ("spinup", "small-angle") else 1.0
    T = float(t[-1]) if t.size else 0.0

    # torque size: Euclidean norm (for the rate bound) and largest component (for the tolerance scales)
    if torque_rotating is not None:
        Mnorm = Mmax = abs(float(torque_rotating[0]))
    elif torque is not None:
        Mnorm = float(np.linalg.norm(np.asarray(torque, dtype=float)))
        Mmax = float(np.abs(np.asarray(torque, dtype=float)).max())
    else:
        Mnorm = Mmax = 0.0
    w_bound = rate_bound((I1, I2, I3), w0, Mnorm, T)
    revs = w_bound * T / (2.0 * np.pi)
    if not revs <= max_revolutions:
        raise ValueError(
            f"time (the last output time): numerical integration to t = {T:.3g} s would cover up to {revs:.2g} "
            "revolutions "
            f"(|omega| up to {w_bound:.3g} rad/s), more than its limit of {max_revolutions:.3g}: "
            "shorten the horizon, or use a closed form where one applies"
        )

    def euler(tt, w):
        M = Mfun(tt)
        return np.array(
            [
                (M[0] + (I2 - I3) * w[1] * w[2]) / I1,
                (M[1] + (I3 - I1) * w[2] * w[0]) / I2,
                (M[2] + gyro3 * (I1 - I2) * w[0] * w[1]) / I3,
            ]
        )

    # scales for absolute tolerances
    wscale = max(np.abs(w0).max(), Mmax / min(I1, I2, I3) * T, 1e-300)
    vscale = max(np.abs(vel0).max(), np.abs(fm).max() * T, 1e-300)

    if model == "small-angle":
        ang0 = (
            np.asarray(euler0, dtype=float).reshape(3)
            if euler0 is not None
            else euler312_from_dcm(R0)
        )

        def rhs(tt, y):
            w = y[0:3]
            px, py, _ = y[3:6]
            dw = euler(tt, w)
            # Beck & Longuski Eq. 22
            dphi = np.array([w[0] + py * w[2], w[1] - px * w[2], w[2]])
            if not has_force:
                return np.concatenate([dw, dphi])
            c, s = np.cos(y[5]), np.sin(y[5])
            # Beck & Longuski Eq. 48 (small phi_x, phi_y)
            A = np.array(
                [
                    [c, -s, py * c + px * s],
                    [s, c, py * s - px * c],
                    [-py, px, 1.0],
                ]
            )
            return np.concatenate([dw, dphi, A @ fm])

        y0 = np.concatenate([w0, ang0] + ([vel0] if has_force else []))
        scale = np.concatenate(
            [np.full(3, wscale), np.full(2, max(np.abs(ang0[:2]).max(), 1.0)),
             [max(abs(ang0[2]), wscale * T, 1.0)]] + ([np.full(3, vscale)] if has_force else [])
        )
    else:
        q0 = quaternion_from_dcm(R0)

        def rhs(tt, y):
            w = y[0:3]
            q = y[3:7]
            dw = euler(tt, w)
            dq = 0.5 * _quat_mul_vec(q, w)
            if not has_force:
                return np.concatenate([dw, dq])
            R = dcm_from_quaternion(q)
            return np.concatenate([dw, dq, R @ fm])

        y0 = np.concatenate([w0, q0] + ([vel0] if has_force else []))
        scale = np.concatenate(
            [np.full(3, wscale), np.ones(4)] + ([np.full(3, vscale)] if has_force else [])
        )

    atol = atol_scale * rtol * scale
    if T > 0:
        # solve_ivp needs strictly increasing t_eval: integrate to the distinct
        # times and map repeated output times back onto them.
        t_unique, inverse = np.unique(t, return_inverse=True)
        from scipy.integrate import solve_ivp  # here: it is 0.13 s of `import rigidspin` otherwise

        sol = solve_ivp(
            rhs, (0.0, T), y0, method="DOP853", t_eval=t_unique, rtol=rtol, atol=atol, dense_output=dense
        )
        if not sol.success:  # pragma: no cover - DOP853 on smooth RHS
            raise RuntimeError(f"integration failed: {sol.message}")
        Y = sol.y.T[inverse]
        nfev = int(sol.nfev)
    else:
        Y = np.repeat(y0[None, :], t.size, axis=0)
        nfev = 0

    omega = Y[:, 0:3]
    if model == "small-angle":
        euler312 = Y[:, 3:6]
        R_NB = dcm_from_euler312(euler312)
        quat = quaternion_from_dcm(R_NB)
        vel = Y[:, 6:9] if has_force else None
    else:
        euler312 = None
        quat = Y[:, 3:7] / np.linalg.norm(Y[:, 3:7], axis=1, keepdims=True)
        R_NB = dcm_from_quaternion(quat)
        vel = Y[:, 7:10] if has_force else None
    return Propagation(t, omega, R_NB, quat, vel, euler312, nfev, sol.sol if dense and T > 0 else None)

