"""The peer a careful user writes instead of rigidspin: ``scipy.integrate.solve_ivp(method="DOP853")`` of the
full equations with a scalar right-hand side.

State: body rate omega (3), attitude quaternion q = [x, y, z, w] (scalar-last, body to inertial) and,
with a force, the inertial velocity v (3). Equations (body torque M(t), body force f, mass m):

* Euler: ``I_1 domega_1/dt = M_1 + (I_2 - I_3) omega_2 omega_3`` and cyclic;
* kinematics: ``dq/dt = q (x) [omega, 0] / 2`` (Hamilton product, omega in body components);
* translation: ``dv/dt = R_NB(q) f / m`` (the quaternion rotation written out).

The right-hand side works on Python floats (no small numpy arrays per call), the tolerances are
``rtol`` and ``atol = 1e-3 rtol`` times each component's scale (rate, 1 for q, the velocity's
``|f| T / m``), the output times go to ``t_eval``, and the attitudes come back as matrices through
``scipy.spatial.transform.Rotation`` (normalising q), as a user would read them. Not the package's own
reference propagator (``rigidspin.numerical``), which carries more checks and is slower.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation


def _torque(case):
    """M(t) as a function of t (body-fixed or the case files' rotating transverse torque)."""
    if case.torque_rotating is not None:
        mag, rate, ph = case.torque_rotating
        return lambda t: (mag * math.cos(rate * t + ph), mag * math.sin(rate * t + ph), 0.0)
    M = tuple(float(x) for x in (case.torque_body if case.torque_body is not None else (0.0, 0.0, 0.0)))
    return lambda t: M


def dop853(case, rtol: float):
    """``(omega (N, 3), R_NB (N, 3, 3), velocity (N, 3) or None)`` at ``case.t`` (increasing, from >= 0)."""
    I1, I2, I3 = (float(x) for x in case.inertia)
    torque = _torque(case)
    force = case.force_body
    has_v = force is not None
    fx, fy, fz = (float(x) / float(case.mass) for x in force) if has_v else (0.0, 0.0, 0.0)
    q0 = Rotation.from_matrix(case.R0).as_quat()  # scalar-last

    def rhs(t, y):
        w1, w2, w3, x, yq, z, s = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
        M1, M2, M3 = torque(t)
        out = [(M1 + (I2 - I3) * w2 * w3) / I1, (M2 + (I3 - I1) * w3 * w1) / I2, (M3 + (I1 - I2) * w1 * w2) / I3,
               0.5 * (s * w1 + yq * w3 - z * w2), 0.5 * (s * w2 + z * w1 - x * w3),
               0.5 * (s * w3 + x * w2 - yq * w1), -0.5 * (x * w1 + yq * w2 + z * w3)]
        if has_v:
            # v' = R(q) f: f + 2 s (u x f) + 2 u x (u x f), u = (x, y, z)
            cx, cy, cz = yq * fz - z * fy, z * fx - x * fz, x * fy - yq * fx
            out += [fx + 2.0 * (s * cx + yq * cz - z * cy), fy + 2.0 * (s * cy + z * cx - x * cz),
                    fz + 2.0 * (s * cz + x * cy - yq * cx)]
        return out

    t = np.asarray(case.t, dtype=float)
    w0 = np.asarray(case.omega0, dtype=float)
    y0 = np.concatenate([w0, q0] + ([np.asarray(case.v0, dtype=float)] if has_v else []))
    T = float(t[-1])
    wscale = max(float(np.linalg.norm(w0)), float(np.linalg.norm(case.torque_at_zero)) * T / min(I1, I2, I3), 1e-300)
    scale = [wscale] * 3 + [1.0] * 4
    if has_v:
        scale += [max(math.sqrt(fx * fx + fy * fy + fz * fz) * T, 1e-300)] * 3
    sol = solve_ivp(rhs, (0.0, T), y0, method="DOP853", t_eval=t, rtol=rtol, atol=1e-3 * rtol * np.array(scale))
    Y = sol.y.T
    R = Rotation.from_quat(Y[:, 3:7]).as_matrix()
    return Y[:, :3], R, (Y[:, 7:10] if has_v else None)


def errors(result, ref) -> dict[str, float]:
    """Largest errors of :func:`dop853`'s result against a Trajectory ``ref`` at the same times."""
    from rigidspin.rotations import rotation_angle_between

    w, R, v = result
    err = {"omega": float(np.max(np.linalg.norm(w - ref.omega, axis=1))),
           "attitude": float(np.max(rotation_angle_between(R, ref.R_NB)))}
    if v is not None and ref.velocity is not None:
        err["velocity"] = float(np.max(np.linalg.norm(v - ref.velocity, axis=1)))
    return err
