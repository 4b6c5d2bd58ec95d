"""Wiring of the closed forms into ``solve()``: one :class:`~rigidspin.solve.Solver` per published result.

The equations live in the family modules (``spherical``, ``axisymmetric``,
``spinup``, ``thrusting``); this module only maps a :class:`~rigidspin.case.Case`
onto their arguments, says when each applies, and packs a
:class:`~rigidspin.trajectory.Trajectory` with the result's metadata.
"""

from __future__ import annotations

import threading

import numpy as np

from ..case import Case
from ..rotations import dcm_from_euler312, rotation_angle_between, row_norm
from ..solver import Solver
from ..special.eft import MAX_PHASE, phase_error
from ..trajectory import Trajectory
from . import axisymmetric, spherical, spinup, thrusting, torque_free
from ._common import thread_setting

__all__ = ["SOLVERS"]

#: Relative tolerance of the equalities that select a closed form (I1 = I2, ...):
#: a few ulps, so that a body that is only nearly axisymmetric is not labelled exact
#: (the dropped asymmetry makes an error of that relative order per radian turned).
MATCH_RTOL = 4e-16

_NO_VELOCITY = (
    "Romano's solutions give omega and attitude only, and this case has a [force] "
    "(use zero-order or numerical for the velocity)"
)


#: (classification, reason none applies) of recent cases, keyed by their inputs' bytes: each of the five
#: Romano solvers asks the same question of one case (``solve``'s method lookup, ``applicable_methods``)
_VERDICTS: dict[tuple, tuple[str | None, str | None]] = {}
_LAST_VERDICT: list = []  # [case, verdict] of the last case asked


def _romano_verdict(case: Case) -> tuple[str | None, str | None]:
    """``axisymmetric.classify`` of the case and, where nothing applies, ``axisymmetric.why_not``."""
    last = _LAST_VERDICT
    if last and last[0] is case:  # the same (immutable) Case, asked by each Romano solver's applies in turn
        return last[1]
    args = (case.inertia, case.torque_body, case.torque_rotating, case.omega0)
    key = tuple(None if a is None else (np.shape(a), np.asarray(a, dtype=float).tobytes()) for a in args)
    got = _VERDICTS.get(key)
    if got is None:
        kind = axisymmetric.classify(*args, MATCH_RTOL)
        why = None if kind is not None else axisymmetric.why_not(*args, MATCH_RTOL)
        if len(_VERDICTS) >= 256:
            _VERDICTS.clear()
        got = _VERDICTS[key] = (kind, why)
    _LAST_VERDICT[:] = [case, got]
    return got


def _romano_applies(kind: str):
    def applies(case: Case) -> str | None:
        if case.force_body is not None:
            return _NO_VELOCITY
        got, why = _romano_verdict(case)
        if got == kind:
            return None
        if got is not None:
            return f"romano2008.{got} applies, not {kind}"
        return why

    return applies


def _pack(case: Case, solution: str, omega, R_NB, warnings: tuple[str, ...] = ()) -> Trajectory:
    return Trajectory(
        t=case.t,
        omega=omega,
        R_NB=R_NB,
        method="exact",
        solution=solution,
        exact_parts=("omega", "attitude"),
        warnings=warnings,
        case_name=case.name,
    )


def _sphere_moment(I):
    """The moment of a sphere's (K, 3) or (3,) inertia: the common value where the three are equal (their mean,
    (I + I + I) / 3, is 1 ulp off I for ~15 % of values, which turns the attitude by ~1e-16 of the angle: 1.7e-10
    rad at 1e8 s), else their mean (within MATCH_RTOL of each)."""
    I = np.asarray(I, dtype=float)
    same = (I[..., 0] == I[..., 1]) & (I[..., 1] == I[..., 2])
    return np.where(same, I[..., 0], I.mean(axis=-1))


def _run_sphere(case: Case) -> Trajectory:
    I = float(_sphere_moment(case.inertia))
    # Romano Theorem 1 / Corollary 2 (torque-free when torque is absent)
    omega, R = spherical.sphere(case.t, I, case.torque_at_zero, case.omega0, case.R0)
    return _pack(case, "romano2008.theorem1", omega, R)


def _transverse(case: Case) -> tuple[float, float]:
    return float(case.inertia[:2].mean()), float(case.inertia[2])


def _run_theorem2(case: Case) -> Trajectory:
    I, I3 = _transverse(case)
    omega, R = axisymmetric.theorem2(case.t, I, I3, float(case.torque_at_zero[2]), case.omega0, case.R0)
    return _pack(case, "romano2008.theorem2", omega, R)


def _run_theorem3(case: Case) -> Trajectory:
    I, I3 = _transverse(case)
    m, rate, phase = case.torque_rotating  # the rate was matched by classify(), to MATCH_RTOL
    omega, R = axisymmetric.theorem3(case.t, I, I3, m, phase, case.omega0, case.R0)
    # the difference to (I3 - I) r0 / I of the given doubles, in exact rational arithmetic (its rounding to a
    # double differs by an ulp with the order of operations)
    d = _resonance_offset(rate, case.inertia[0], case.inertia[1], I3, case.omega0[2])
    warnings: tuple[str, ...] = ()
    if d != 0.0:
        # Near this resonance the motion is ill-conditioned in the rate: say what was replaced, and from when
        # the replacement matters (the torque's phase then differs from the stated one by |d| t).
        T = float(case.t[-1])
        exact_rate = axisymmetric.theorem3_rate(I, I3, float(case.omega0[2]))
        warnings = ((
            f"torque.rotating.rate = {float(rate)!r} rad/s differs from Theorem 3's resonance (I3 - I)/I r0 "
            f"(~{exact_rate!r} rad/s) by {d:.3g} rad/s in exact arithmetic on the given values (within the "
            f"tolerance {MATCH_RTOL:g} x |I3 - I|/I |omega0| used for 'equal'); the solution is that of the exact "
            f"resonance: the torque's phase then departs from the stated one by |d| t, "
            f"1e-12 rad at t = {1e-12 / abs(d):.3g} s and {abs(d) * T:.3g} rad at t = {T:.6g} s, and near this "
            "resonance the motion is sensitive to the rate"),)
    return _pack(case, "romano2008.theorem3", omega, R, warnings)


def _resonance_offset(rate, I1, I2, I3, r0) -> float:
    """``rate - (I3 - Iq) r0 / Iq`` with ``Iq = (I1 + I2)/2``, of the given doubles in exact rational arithmetic,
    rounded once: ``(rate (I1 + I2) - (2 I3 - I1 - I2) r0) / (I1 + I2)`` on their integer ratios (Python's int
    division rounds correctly, so this is the float of the same rational as with ``fractions.Fraction``, tested
    bit for bit, in 2.6 us instead of 18: it runs on every Theorem 3 solve)."""
    (nr, dr), (n1, d1), (n2, d2), (n3, d3), (n0, d0) = (float(v).as_integer_ratio() for v in (rate, I1, I2, I3, r0))
    a, b = n1 * d2 + n2 * d1, d1 * d2  # I1 + I2 = a / b
    # rate - (2 I3 - (I1 + I2)) r0 / (I1 + I2) = nr/dr - (2 n3 b - a d3) n0 / (d3 d0 a)
    return (nr * d3 * d0 * a - (2 * n3 * b - a * d3) * n0 * dr) / (dr * d3 * d0 * a)


def _run_theorem4(case: Case) -> Trajectory:
    I, I3 = _transverse(case)
    M = case.torque_at_zero
    omega, R = axisymmetric.theorem4(case.t, I, I3, float(M[0]), float(M[1]), case.omega0, case.R0)
    return _pack(case, "romano2008.theorem4", omega, R)


def _run_theorem5(case: Case) -> Trajectory:
    I, I3 = _transverse(case)
    omega, R = axisymmetric.theorem5(case.t, I, I3, case.omega0, case.R0)
    return _pack(case, "romano2008.theorem5", omega, R)


SOLVERS: list[Solver] = [
    # batch: the kernels below, late-bound (they are defined after this list)
    Solver("exact", "romano2008.theorem1", _romano_applies("sphere"), _run_sphere,
           batch=lambda case, params: _batch_sphere(case, params)),
    Solver("exact", "romano2008.theorem2", _romano_applies("theorem2"), _run_theorem2,
           batch=lambda case, params: _batch_theorem2(case, params)),
    Solver("exact", "romano2008.theorem3", _romano_applies("theorem3"), _run_theorem3,
           batch=lambda case, params: _batch_theorem3(case, params)),
    Solver("exact", "romano2008.theorem4", _romano_applies("theorem4"), _run_theorem4,
           batch=lambda case, params: _batch_theorem4(case, params)),
    Solver("exact", "romano2008.theorem5", _romano_applies("theorem5"), _run_theorem5,
           batch=lambda case, params: _batch_theorem5(case, params)),
]


def _romano_batch(kind: str, kernel):
    """A ``Solver.batch`` kernel for one of Romano's solutions (see :func:`rigidspin.batch.solve_batch`).

    Every sample is classified at once (:func:`axisymmetric.classify_batch`, to MATCH_RTOL, and
    the inertia rules of Case validation as masks); the samples that match ``kind`` are solved
    together by ``kernel(case, inertia, torque, omega0) -> (omega, R_NB, bad)``.  Only the
    samples that do not match, or that the kernel flags (``bad``: a phase of 2**52 rad or
    more, non-finite values), are returned as ``"scalar"`` for solve_batch's own scalar path,
    which gives their exact message ("sample k: romano2008.theorem2 does not apply (...)").
    None (the per-case loop) when a dispersed field is not one of inertia, torque, omega0.
    """

    def batch(case: Case, params: dict) -> dict | None:
        if set(params) - {"inertia", "torque", "omega0"} or case.force_body is not None:
            return None
        if "torque" in params and case.torque_body is None:
            return None
        K = next(iter(params.values())).shape[0]
        I = np.broadcast_to(params.get("inertia", case.inertia), (K, 3))
        w0 = np.broadcast_to(params.get("omega0", case.omega0), (K, 3))
        M = None if case.torque_body is None else np.broadcast_to(params.get("torque", case.torque_body), (K, 3))
        kinds = axisymmetric.classify_batch(I, M, case.torque_rotating, w0, MATCH_RTOL)
        with np.errstate(invalid="ignore"):
            tri = np.stack([I[:, 1] + I[:, 2] - I[:, 0] * (1 - 1e-12), I[:, 0] + I[:, 2] - I[:, 1] * (1 - 1e-12),
                            I[:, 0] + I[:, 1] - I[:, 2] * (1 - 1e-12)], 1)
        ok = (kinds == kind) & np.all(tri >= 0, 1)  # Case's triangle rule, same comparison
        N = case.t.shape[0]
        omega, R = np.full((K, N, 3), np.nan), np.full((K, N, 3, 3), np.nan)
        idx = np.flatnonzero(ok)
        if idx.size:
            o, r, bad = kernel(case, I[idx], None if M is None else M[idx], w0[idx])
            omega[idx], R[idx] = o, r
            redo = np.sort(np.concatenate([np.flatnonzero(~ok), idx[bad]]))
        else:
            redo = np.arange(K)
        # the others go through solve_batch's own scalar path, for their exact message
        return {"omega": omega, "R_NB": R, "velocity": None, "errors": {}, "scalar": redo}

    return batch


def _kernel_sphere(case, I, M, w0):
    if M is None:
        M = np.broadcast_to(case.torque_at_zero, w0.shape)
    # Romano Theorem 1 / Corollary 2, I = mean of the (matching) moments as in _run_sphere
    return spherical.sphere_batch(case.t, _sphere_moment(I), M, w0, case.R0)


def _kernel_theorem2(case, I, M, w0):
    return axisymmetric.theorem2_batch(case.t, I[:, :2].mean(axis=1), I[:, 2], M[:, 2], w0, case.R0)


def _kernel_theorem3(case, I, M, w0):
    m, _rate, phase = case.torque_rotating  # the rate was matched by classify_batch, to MATCH_RTOL
    return axisymmetric.theorem3_batch(case.t, I[:, :2].mean(axis=1), I[:, 2], m, phase, w0, case.R0)


def _kernel_theorem4(case, I, M, w0):
    if M is None:  # classify_batch gives theorem4 only with a body torque
        M = np.broadcast_to(case.torque_at_zero, w0.shape)
    return axisymmetric.theorem4_batch(case.t, I[:, :2].mean(axis=1), I[:, 2], M[:, 0], M[:, 1], w0, case.R0)


def _kernel_theorem5(case, I, M, w0):
    return axisymmetric.theorem5_batch(case.t, I[:, :2].mean(axis=1), I[:, 2], w0, case.R0)


_batch_sphere = _romano_batch("sphere", _kernel_sphere)
_batch_theorem2 = _romano_batch("theorem2", _kernel_theorem2)
_batch_theorem3 = _romano_batch("theorem3", _kernel_theorem3)
_batch_theorem4 = _romano_batch("theorem4", _kernel_theorem4)
_batch_theorem5 = _romano_batch("theorem5", _kernel_theorem5)


# --------------------------------------------------------------------------
# Torque-free asymmetric body: Euler-Poinsot by Jacobi elliptic functions
# (after Romano's, so that symmetric bodies and spheres keep Theorems 5 and 1,
# with which it agrees; it serves every torque-free case they do not).
# --------------------------------------------------------------------------

def _euler_poinsot_applies(case: Case) -> str | None:
    if case.force_body is not None:
        return "the Euler-Poinsot solution gives omega and attitude only, and this case has a [force]"
    if case.torque_rotating is not None:
        return "the Euler-Poinsot solution is torque-free, and this case has a rotating torque"
    return torque_free.applies(case.inertia, case.omega0, case.torque_at_zero)


def _run_euler_poinsot(case: Case) -> Trajectory:
    omega, R = torque_free.euler_poinsot(case.t, case.inertia, case.omega0, case.R0)
    return _pack(case, torque_free.SOLUTION, omega, R)


def _batch_euler_poinsot(case: Case, params: dict) -> dict | None:
    if case.t.shape[0] != 1 or set(params) - {"inertia", "omega0"}:
        return None
    out = torque_free.final_state_batch(case.t[0], params.get("inertia", case.inertia),
                                        params.get("omega0", case.omega0), case.R0)
    return {"omega": out["omega"][:, None], "R_NB": out["R_NB"][:, None], "errors": out["errors"], "velocity": None}


SOLVERS.append(Solver("exact", torque_free.SOLUTION, _euler_poinsot_applies, _run_euler_poinsot,
                      batch=_batch_euler_poinsot))


# --------------------------------------------------------------------------
# Spin-up: Tsiotras & Longuski (1996) omega, Beck & Longuski (1994) attitude
# and velocity.
#
# Beck & Longuski's Euler angles are small-angle 3-1-2 angles from an inertial
# frame. When the case gives `initial.euler312`, that frame is N itself and the
# paper's initial angles are used as given. Otherwise the solution is written
# in the inertial frame N' = B(0) (so phi(0) = 0, the best frame for the
# small-angle assumption), and R_NB = R0 R_N'B, v_N = R0 v_N'.
# --------------------------------------------------------------------------

def _spinup_applies(case: Case) -> str | None:
    if case.torque_rotating is not None:
        return "the spin-up solutions need a constant body-fixed torque, not a rotating one"
    if case.torque_at_zero[2] == 0.0:
        return "Beck & Longuski's attitude needs an axial torque M3 != 0 (lambda = I3 / M3, their Eq. 23)"
    try:
        spinup.spinup_parameters(case.inertia, case.torque_at_zero, case.omega0)
    except ValueError as exc:
        return f"Tsiotras & Longuski's formulas are undefined here ({exc})"
    return None


def _first_order_applies(case: Case) -> str | None:
    why = _spinup_applies(case)
    if why is not None:
        return why
    w30 = case.omega0[2]
    w3_end = w30 + case.torque_at_zero[2] * case.t[-1] / case.inertia[2]  # T&L Eq. 3
    if w30 == 0.0 or np.sign(w3_end) != np.sign(w30):
        return ("Tsiotras & Longuski's first order needs omega_3 away from zero over the span "
                f"(omega_3 goes from {float(w30):.6g} to {float(w3_end):.6g} rad/s)")
    return None


def _is_axisymmetric(case: Case) -> bool:
    I1, I2 = case.inertia[:2]
    return abs(I1 - I2) <= MATCH_RTOL * max(I1, I2)


def _beck_frame(case: Case):
    """Beck & Longuski's initial angles and the inertial frame they are measured from (see above)."""
    if case.euler312_0 is not None:
        return case.euler312_0, np.eye(3)
    return np.zeros(3), np.asarray(case.R0)


_motion = threading.local()


def motion_only():
    """Within the block (per thread), Beck & Longuski's attitude and velocity error estimates are not computed (NaN):
    for a caller that takes the motion alone. An :class:`~rigidspin.ephemeris.Ephemeris` evaluates a case one date
    at a time and reports its whole solve's error figures; each date's estimates integrate the nutation over
    [0, t] (on a grid of 3 points per radian, 670 on Galileo's 222 s, and past 2,049 by collocation: 0.8 ms at
    1e3 s), a cost that grows with the date and is thrown away."""
    return thread_setting(_motion, True)


def _beck_attitude_velocity(case: Case):
    """R_NB (N,3,3), velocity (N,3) or None, angles, warnings from Beck & Longuski."""
    M = case.torque_at_zero
    e0, R_frame = _beck_frame(case)
    # Beck & Longuski Eqs. 23-45 (angles) and, with a force, Eqs. 50-85 (velocity); the compiled kernel gives the
    # zero-order omega (T&L Eq. 6) of the same times with them
    w_model = None
    r = thrusting._compiled_trajectory(case.t, case.inertia, M, case.omega0, e0, case.force_body, case.mass,
                                       R_frame.T @ case.v0, case.fresnel, case.axial_velocity, "auto")
    if r is not None:
        w_model, angles, vp = r
    else:
        angles, vp = thrusting.angles_and_velocity(case.t, case.inertia, M, case.omega0, e0, case.force_body,
                                                   case.mass, R_frame.T @ case.v0,
                                                   fresnel=case.fresnel, vz=case.axial_velocity, engine="numpy")
    # as for the exact solutions: past 2**52 rad of phi_z (Eq. 23) one rounding step of t turns the body ~1 rad
    big = float(np.max(np.abs(angles[:, 2]), initial=0.0))
    if not big < MAX_PHASE:
        raise ValueError(phase_error(big, "phi_z"))
    if w_model is not None:  # the compiled path ran: its family is loaded
        from ._thrusting_nb import dcm_from_euler312 as dcm312
    else:
        dcm312 = dcm_from_euler312
    R_NB = dcm312(angles)  # Beck & Longuski Eq. 47
    vel = vp
    if not np.array_equal(R_frame, np.eye(3)):  # angles from a rotated frame N' (an identity: nothing to do)
        R_NB = R_frame @ R_NB
        vel = None if vp is None else vp @ R_frame.T
    warns = list(thrusting.small_angle_warnings(angles))
    in_N = case.euler312_0 is not None or np.array_equal(case.R0, np.eye(3))
    if getattr(_motion, "on", False):  # the motion alone (motion_only): no estimate is computed
        nan = np.full(case.t.shape, np.nan)
        return R_NB, vel, angles, in_N, warns, nan, None if vel is None else nan.copy(), w_model
    # |delta v| is a norm, the same in the frame N' of the angles and in N; both estimates from one grid
    att_est, vel_est = thrusting.error_estimates(case.t, case.inertia, M, case.omega0, e0,
                                                 None if vel is None else case.force_body, case.mass,
                                                 vz=case.axial_velocity,
                                                 model=None if r is None else (w_model, angles))
    if case.fresnel != "exact":
        # the estimates are those of the exact-Fresnel solution; Boersma's approximation (Beck & Longuski
        # Eqs. 58-61) adds its own difference to them (triangle inequality): a figure belongs to the variant
        # that was computed
        ang_ex, vp_ex = thrusting.angles_and_velocity(case.t, case.inertia, M, case.omega0, e0, case.force_body,
                                                      case.mass, R_frame.T @ case.v0, fresnel="exact",
                                                      vz=case.axial_velocity)
        att_est = att_est + rotation_angle_between(dcm_from_euler312(angles), dcm_from_euler312(ang_ex))
        if vel_est is not None:
            vel_est = vel_est + np.linalg.norm(vp - vp_ex, axis=-1)
    return R_NB, vel, angles, in_N, warns, att_est, vel_est, w_model


def _spinup_trajectory(case: Case, method: str, solution: str, omega, bound, bound_kind: str,
                       beck=None) -> Trajectory:
    R_NB, vel, angles, in_N, warns, att_est, vel_est, _w = _beck_attitude_velocity(case) if beck is None else beck
    checks = spinup.validity_checks(case.t, case.inertia, case.torque_at_zero, case.omega0)
    # the assumptions that fail (not the advice): where one does, auto accepts no error estimate; per part,
    # T&L's spin-up assumptions hold up every part (the attitude is driven by the spin-up model's rates),
    # Beck & Longuski's small angles only the attitude and the velocity
    tl = [text for text, assumption in checks if assumption]
    validity = {"omega": tl, "attitude": tl + list(warns), "velocity": tl + list(warns)}
    warns = [text for text, _ in checks] + warns
    exact_parts: tuple[str, ...] = ()
    if method == "zero-order" and _is_axisymmetric(case):
        exact_parts = ("omega",)  # T&L Eq. 6 is exact for I1 = I2
        bound = np.zeros_like(case.t)
        bound_kind = "exact (I1 = I2)"
    if method != "zero-order":
        warns.append(
            "attitude and velocity are Beck & Longuski's small-angle solution driven by the zero-order omega; "
            "the first-order correction applies to omega only"
        )
    warns.append("attitude: small-angle approximation (Beck & Longuski Eq. 22); error_bound.attitude is an "
                 "estimate, not a proven bound")
    att_nan = bool(np.any(np.isnan(att_est)))
    vel_nan = vel_est is not None and bool(np.any(np.isnan(vel_est)))
    if (att_nan or vel_nan) and not getattr(_motion, "on", False):
        # where the estimates stop: the case's own horizon of their grid (it said "beyond t = 0 s", the last output
        # time that had one, when no output time had one: a single time at 1e4 s, say). Past it the collocation
        # takes over (thrusting._levin_estimates), for the velocity only in the small-angle regime.
        both = att_nan and vel_nan
        h = thrusting.estimate_horizon(case.inertia, case.torque_at_zero, case.omega0)
        what = ("attitude and velocity error estimates" if both else
                "attitude error estimate" if att_nan else "velocity error estimate")
        why = (f"{'their' if both else 'its'} nutation grid would pass {thrusting.MAX_ESTIMATE_GRID:,} points (its "
               "cost grows with the horizon), and the collocation that takes over there ")
        why += ("could not evaluate the model at its nodes" if att_nan else
                f"does not hold with |phi_x| or |phi_y| above {thrusting._LEVIN_PHI:.2g} rad (R of Eq. 47 in series)")
        warns.append(f"{what} not computed (null) beyond t = {h:.6g} s: {why}")
    if vel is not None:
        part = "Eq. 84 (full small-angle)" if case.axial_velocity == "full" else "Eq. 85 (approximation)"
        warns.append(f"velocity: Beck & Longuski small-angle solution, axial part by {part}, "
                     f"{'exact' if case.fresnel == 'exact' else 'Boersma'} Fresnel integrals")
    return Trajectory(
        t=case.t,
        omega=omega,
        R_NB=R_NB,
        velocity=vel,
        euler312=angles if in_N else None,
        method=method,
        solution=solution,
        exact_parts=exact_parts,
        error_bound={"attitude": att_est} | ({} if bound is None else {"omega": bound})
        | ({} if vel_est is None else {"velocity": vel_est}),
        warnings=tuple(warns),
        case_name=case.name,
        extra={"error_bound_kind": {"attitude": "estimate, not a proven bound"}
               | ({} if bound is None else {"omega": bound_kind})
               | ({} if vel_est is None else {"velocity": "estimate, not a proven bound"}),
               "validity": validity},
    )


def _args(case: Case):
    return case.t, case.inertia, case.torque_at_zero, case.omega0


def _capped_bound(bound, t, inertia, torque, omega0, omega):
    """T&L Cor. 4.1's bound, capped by the trivial one that holds as well: |omega_exact - omega| <=
    |omega_exact| + |omega| with |omega_exact| <= |H(t)| / I_min <= (|I omega0| + |M| t) / I_min (T&L Lemma
    4.1). Cor. 4.1 grows like e^{L t} and passes it on long spin-ups (3e161 rad/s was written, and overflowed
    the statistics); the smaller of two proven bounds is a proven bound."""
    I = np.asarray(inertia, dtype=float)
    h = np.linalg.norm(I * np.asarray(omega0, dtype=float), axis=-1)[..., None]
    m = np.linalg.norm(np.asarray(torque, dtype=float), axis=-1)[..., None]
    trivial = (h + m * np.asarray(t, dtype=float)) / I.min(axis=-1)[..., None] + row_norm(omega)
    with np.errstate(invalid="ignore"):
        return np.fmin(bound, trivial)


#: How the capped Cor. 4.1 bound is described (error_bound_kind).
_COR41 = "bound, Tsiotras & Longuski Cor. 4.1 (capped by |H0| + |M| t, their Lemma 4.1)"


def _run_zero_order(case: Case) -> Trajectory:
    beck = _beck_attitude_velocity(case)
    # T&L Eq. 6 (= Beck & Longuski Eq. 9): from the compiled kernel with the angles where it ran
    omega = beck[-1] if beck[-1] is not None else spinup.zero_order(*_args(case))
    bound = _capped_bound(spinup.zero_order_error_bound(*_args(case)), *_args(case), omega)  # T&L Cor. 4.1
    return _spinup_trajectory(case, "zero-order", "tsiotras1996.zero_order+beck1994", omega, bound, _COR41, beck)


def _run_first_order(case: Case) -> Trajectory:
    omega = spinup.first_order(*_args(case))  # T&L Sec. 3.3, Eqs. 10-23
    est = spinup.first_order_error_estimate(*_args(case))
    return _spinup_trajectory(case, "first-order", "tsiotras1996.first_order+beck1994", omega, est,
                              "estimate, not a proven bound")


def _run_first_order_simplified(case: Case) -> Trajectory:
    omega = spinup.first_order_simplified(*_args(case))  # T&L Sec. 3.4, Eq. 25
    return _spinup_trajectory(case, "first-order-simplified", "tsiotras1996.first_order_simplified+beck1994",
                              omega, None, "none")


def _batch_zero_order(case: Case, params: dict, estimate: bool = False) -> dict | None:
    """Vectorised final states for solve_batch (one output time); None: use the per-case loop.

    With ``estimate``, also ``error`` (K,) per part, absolute (omega rad/s, attitude rad, velocity m/s) as in
    :func:`_run_zero_order`'s error_bound, and ``error_kind`` per part ("bound", "estimate" or "exact")."""
    if case.t.shape[0] != 1:
        return None
    e0, R_frame = _beck_frame(case)
    force = params.get("force", case.force_body)
    mass = params.get("mass", case.mass)
    out = thrusting.final_state_batch(
        case.t[0], params.get("inertia", case.inertia), params.get("torque", case.torque_at_zero),
        params.get("omega0", case.omega0), force=force, mass=mass if force is not None else None,
        euler0=e0, v0=R_frame.T @ case.v0, fresnel=case.fresnel, vz=case.axial_velocity, estimate=estimate)
    R_NB = dcm_from_euler312(out["euler312"])  # Beck & Longuski Eq. 47
    vel = out["velocity"]
    if not np.array_equal(R_frame, np.eye(3)):  # angles from a rotated frame N' (as _beck_attitude_velocity: an
        R_NB = R_frame @ R_NB  # identity frame, the usual one, costs no stacked matmul, 0.15 ms at K = 1e3)
        vel = None if vel is None else vel @ R_frame.T
    errors = dict(out["errors"])
    for k in np.flatnonzero(~(np.abs(out["euler312"][:, 2]) < MAX_PHASE) & np.isfinite(out["euler312"][:, 2])):
        errors.setdefault(int(k), f"sample {k}: {phase_error(name='phi_z')}")
    res = {"omega": out["omega"][:, None], "R_NB": R_NB[:, None], "errors": errors,
           "velocity": None if vel is None else vel[:, None]}
    if estimate:
        K = out["omega"].shape[0]
        I, M, w0 = (np.broadcast_to(params.get(k, d), (K, 3)) for k, d in (
            ("inertia", case.inertia), ("torque", case.torque_at_zero), ("omega0", case.omega0)))
        w_err = np.full(K, np.nan)
        for k in range(K):
            if k in errors:
                continue
            if abs(I[k, 0] - I[k, 1]) <= MATCH_RTOL * max(I[k, 0], I[k, 1]):
                w_err[k] = 0.0  # T&L Eq. 6 is exact for I1 = I2, as in _spinup_trajectory
            else:
                w_err[k] = _capped_bound(spinup.zero_order_error_bound(case.t, I[k], M[k], w0[k]), case.t, I[k],
                                         M[k], w0[k], out["omega"][k][None])[-1]  # T&L Cor. 4.1, capped
        res["error"] = {"omega": w_err, "attitude": out["attitude_error"]}
        res["error_kind"] = {"omega": "bound", "attitude": "estimate"}
        # where an assumption fails (as extra["validity"] of a single solve), no estimate is accepted
        tl = spinup.validity_mask(case.t[-1], I, M, w0)
        small = tl | ~(out["max_small_angle"] <= thrusting.SMALL_ANGLE_THRESHOLD)
        res["invalid"] = {"omega": tl, "attitude": small, "velocity": small}
        if vel is not None:
            res["error"]["velocity"] = out["velocity_error"]  # a norm: the same in N' and in N
            res["error_kind"]["velocity"] = "estimate"
    return res


def _batch_first_order(omega_fn, estimate_fn=None):
    """Final states for solve_batch: attitude and velocity vectorised as for the zero order (Beck &
    Longuski, driven by the zero-order omega, as in :func:`_spinup_trajectory`), omega from ``omega_fn``
    (T&L first order) one sample at a time, its ValueError (omega_3 reaching 0, ...) as the sample's error.
    With ``estimate``, omega's error estimate from ``estimate_fn`` (NaN, unknown, without one)."""

    def batch(case: Case, params: dict, estimate: bool = False) -> dict | None:
        out = _batch_zero_order(case, params, estimate)
        if out is None:
            return None
        errors = out["errors"]
        I, M, w0 = (np.broadcast_to(params.get(k, d), (out["omega"].shape[0], 3))
                    for k, d in (("inertia", case.inertia), ("torque", case.torque_at_zero),
                                 ("omega0", case.omega0)))
        omega = np.full(out["omega"].shape, np.nan)
        for k in range(omega.shape[0]):
            if k in errors:
                continue
            try:
                omega[k] = omega_fn(case.t, I[k], M[k], w0[k])
            except ValueError as exc:
                errors[k] = f"sample {k}: {exc}"
        out["omega"] = omega
        if estimate:
            w_err = np.full(omega.shape[0], np.nan)
            for k in range(omega.shape[0]):
                if k not in errors and estimate_fn is not None:
                    w_err[k] = estimate_fn(case.t, I[k], M[k], w0[k])[-1]
            out["error"]["omega"] = w_err
            out["error_kind"]["omega"] = "estimate" if estimate_fn is not None else "none"
        return out

    return batch


SOLVERS += [
    Solver("zero-order", "tsiotras1996.zero_order+beck1994", _spinup_applies, _run_zero_order,
           auto=True, batch=_batch_zero_order),
    Solver("first-order-simplified", "tsiotras1996.first_order_simplified+beck1994", _first_order_applies,
           _run_first_order_simplified, batch=_batch_first_order(spinup.first_order_simplified)),
    Solver("first-order", "tsiotras1996.first_order+beck1994", _first_order_applies, _run_first_order,
           auto=True, batch=_batch_first_order(spinup.first_order, spinup.first_order_error_estimate)),
]
