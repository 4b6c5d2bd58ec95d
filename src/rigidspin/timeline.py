"""Maneuver timelines: a sequence of constant-load phases (spin-up, coast, burn, despin) in one case.

A timeline case (:class:`~rigidspin.case.Case` with ``segments``, CASES.md ``[[segment]]``) is solved
phase by phase: each segment is a case of its own, starting from the previous segment's final omega,
attitude and velocity, with its own torque, force, mass and method, solved by :func:`rigidspin.solve`
(so ``auto`` picks the best published solution for that phase: Euler-Poinsot for a torque-free coast of
any body, Romano for axisymmetric phases, Tsiotras & Longuski / Beck & Longuski for an asymmetric spin-up,
integration otherwise). A boundary between output times is solved exactly there (its state is what the
next segment starts from), and the output times are global.

Errors accumulate, and are carried, not ignored
-----------------------------------------------
Each segment's result has its own error figure per part (a proven bound or an estimate of its method;
round-off, :data:`ROUNDOFF`, for an exact part). The state it starts from carries the error accumulated
before it, ``(e_omega, e_att, e_v)`` (rad/s, rad, m/s), which this segment propagates:

* an attitude error at the start is a fixed rotation of everything after it (``R_NB`` is
  ``R_start Phi(t)``, and ``Phi`` depends only on the body rates): it stays ``e_att`` rad, and rotates the
  velocity gained in the segment, ``|dv| <= e_att |v(t) - v_start|``;
* a velocity error at the start stays as it is;
* a rate error at the start is propagated through the segment's own solution by its sensitivity: the
  segment is solved again with ``omega_start`` moved by ``delta`` along each body axis
  (``delta = max(e_omega, 1e-8 |omega_start|)``), and the largest change of each part, divided by
  ``delta`` and multiplied by ``e_omega``, is added (a first-order perturbation estimate). A rate error at
  round-off level (every segment before exact: at most :data:`ROUNDOFF_RATE` x :data:`ROUNDOFF` of the
  rate) is propagated without re-solving, as a phase error ``2 e_omega (1 + t)`` rad (and twice the rate
  error): the timeline test of exact segments checks it against integration.

So at each output time, per part (triangle inequality): accumulated = own + propagated; the figure at the
segment's end is what the next segment inherits. ``auto`` keeps its guarantee per segment: an approximate
segment whose accumulated figure misses ``rtol`` (the rule of :func:`rigidspin.solve.assess`; the own
estimates enter times their safety factors, :data:`rigidspin.solve.ESTIMATE_SAFETY`, so the stated figures are
the conservative ones ``auto`` decides by) is integrated instead (an exact segment never is: integrating it would
not remove what it inherits); where even that misses (the error inherited from earlier segments is already
too large), the result says so in a warning. The accumulated figures are estimates (``error_bound_kind``).

A timeline of one segment gives the same numbers as the single-phase case (the same solve of the same
inputs); its result adds the segment record.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from .case import Case, CaseError, Segment, segment_boundaries
from .rotations import rotation_angle_between
from .trajectory import Trajectory

__all__ = ["solve_timeline", "segment_case", "numerical_timeline", "moved_times", "segment_boundaries",
           "ROUNDOFF", "PARTS"]

#: Relative round-off of an exact closed form per part, as its own error figure in a timeline: the attitude
#: ``ROUNDOFF (1 + |omega|max t)`` rad, omega ``ROUNDOFF |omega|max``, velocity ``ROUNDOFF (|v|max + 1)``.
ROUNDOFF = 8.0 * float(np.finfo(float).eps)
#: The parts of a result, in order.
PARTS = ("omega", "attitude", "velocity")
#: Relative size of the rate perturbation that measures a segment's sensitivity to its starting rate.
SENSITIVITY_STEP = 1e-8
_KIND = ("estimate: accumulated over the timeline's segments (own figure, estimates times their safety factor, + "
         "propagated inherited error)")


def _times_of(case: Case) -> list[NDArray[np.intp]]:
    """Indices of the output times each segment reports: [T_k, T_k+1] for the first, (T_k, T_k+1] after
    (a boundary time belongs to the segment that ends there); everything left goes to the last."""
    b = case.boundaries
    t = case.t
    out = []
    lo = 0
    n = len(case.segments)
    for k in range(n):
        hi = t.size if k == n - 1 else int(np.searchsorted(t, b[k + 1], side="right"))
        out.append(np.arange(lo, hi))
        lo = hi
    return out


def moved_times(case: Case, segments) -> NDArray[np.float64]:
    """The case's output times moved with their segments to the durations of ``segments`` (each keeps its place in
    its segment, stretched with it)."""
    return np.interp(case.t, case.boundaries, segment_boundaries(segments))


def segment_case(case: Case, k: int, omega0, R0, v0, t_local, method: str | None = None) -> Case:
    """Segment ``k`` (0-based) of a timeline as a single-phase case from the given start state."""
    seg: Segment = case.segments[k]
    label = seg.name or f"segment {k + 1}"
    first = k == 0
    return Case(
        inertia=case.inertia, omega0=omega0, t=t_local,
        torque_body=seg.torque_body, torque_rotating=seg.torque_rotating,
        force_body=seg.force_body, mass=case.segment_mass(k),
        R0=None if first and case.euler312_0 is not None else R0,
        euler312_0=case.euler312_0 if first else None,
        v0=v0, method=method or seg.method or case.method, rtol=case.rtol, fresnel=case.fresnel,
        axial_velocity=case.axial_velocity, time_budget=case.time_budget,
        name=f"{case.name}/{label}",
    )


def _floor(part: str, tr: Trajectory, rel: float, per_radian: bool = True) -> NDArray:
    """``rel`` relative in the part's scale: rad/s of max |omega|, rad (per radian turned where ``per_radian``: a
    rounding error of the phase grows with it), m/s of max |v| (+ 1)."""
    n = tr.t.size
    wmax = float(np.max(np.linalg.norm(tr.omega, axis=1), initial=0.0))
    if part == "omega":
        return np.full(n, rel * wmax)
    if part == "attitude":
        return rel * (1.0 + (wmax * np.abs(tr.t) if per_radian else 0.0))
    vmax = 0.0 if tr.velocity is None else float(np.max(np.linalg.norm(tr.velocity, axis=1), initial=0.0))
    return np.full(n, rel * (vmax + 1.0))


def _own_errors(tr: Trajectory, has_v: bool) -> dict[str, NDArray]:
    """The segment result's own error figure per part at its times (NaN where it has none), as ``auto`` weighs it:
    an exact part its round-off (:data:`ROUNDOFF`); a proven bound as it is; an approximation's estimate times its
    safety factor (:data:`rigidspin.solve.ESTIMATE_SAFETY`); an integration's two-tolerance estimate, but at least
    its tolerance in the part's scale (that estimate is 0 where both runs took the same first steps)."""
    from .solve import safety_factor

    kinds = tr.extra.get("error_bound_kind", {})
    r = tr.extra.get("rtol") if tr.method == "numerical" else None
    out = {}
    for part in PARTS:
        if part == "velocity" and not has_v:
            continue
        if part in tr.exact_parts or (part == "velocity" and tr.velocity is None):
            out[part] = _floor(part, tr, ROUNDOFF)
            continue
        b = tr.error_bound.get(part)
        if b is None:
            out[part] = np.full(tr.t.size, np.nan)
            continue
        fig = np.asarray(b, dtype=float) * safety_factor(part, kinds.get(part, ""))
        out[part] = fig if r is None else np.maximum(fig, _floor(part, tr, float(r), per_radian=False))
    return out


def _sensitivity(sub: Case, tr: Trajectory, e_w: float, has_v: bool) -> dict[str, NDArray]:
    """The largest change per part, per unit of starting rate, of the segment's solution (by its own method)."""
    from .solve import _solve_phase

    w0 = np.asarray(sub.omega0, dtype=float)
    delta = max(e_w, SENSITIVITY_STEP * max(float(np.linalg.norm(w0)), 1e-300))
    out = {p: np.zeros(tr.t.size) for p in PARTS if p != "velocity" or has_v}
    for j in range(3):
        w = w0.copy()
        w[j] += delta
        alt = _solve_phase(sub.replace(omega0=w), tr.method, angles=False)
        out["omega"] = np.maximum(out["omega"], np.linalg.norm(alt.omega - tr.omega, axis=1) / delta)
        out["attitude"] = np.maximum(out["attitude"], rotation_angle_between(alt.R_NB, tr.R_NB) / delta)
        if has_v and tr.velocity is not None:
            out["velocity"] = np.maximum(out["velocity"], np.linalg.norm(alt.velocity - tr.velocity, axis=1) / delta)
    return out


def _roundoff_sensitivity(tr: Trajectory, has_v: bool, v_start) -> dict[str, NDArray]:
    """The sensitivity to a starting-rate error at round-off level, without re-solving: the rate error carried
    (x2), the attitude turned by it, ``2 (1 + t)`` rad per rad/s (a phase error growing with time), and the
    velocity gained rotated by that (see ROUNDOFF_RATE)."""
    att = 2.0 * (1.0 + np.abs(tr.t))
    out = {"omega": np.full(tr.t.size, 2.0), "attitude": att}
    if has_v:
        v = np.broadcast_to(v_start, tr.t.shape + (3,)) if tr.velocity is None else tr.velocity
        out["velocity"] = att * np.linalg.norm(v - v_start, axis=1)
    return out


#: A starting-rate error at most this many times ROUNDOFF of the starting rate (every segment before exact) is
#: propagated by :func:`_roundoff_sensitivity`; a larger one by the segment's measured sensitivity (three re-solves).
ROUNDOFF_RATE = 16.0


def _accumulate(tr: Trajectory, sub: Case, inherited: dict[str, float], has_v: bool, v_start) -> dict[str, NDArray]:
    own = _own_errors(tr, has_v)
    e_w, e_att = inherited["omega"], inherited["attitude"]
    w0 = float(np.linalg.norm(sub.omega0))
    if e_w > 0 and e_w <= ROUNDOFF_RATE * ROUNDOFF * max(w0, 1e-300):
        sens = _roundoff_sensitivity(tr, has_v, v_start)
    else:
        sens = _sensitivity(sub, tr, e_w, has_v) if e_w > 0 else None
    acc = {"omega": own["omega"] + (0.0 if sens is None else e_w * sens["omega"]),
           "attitude": own["attitude"] + e_att + (0.0 if sens is None else e_w * sens["attitude"])}
    if has_v:
        v = np.broadcast_to(v_start, tr.t.shape + (3,)) if tr.velocity is None else tr.velocity
        acc["velocity"] = (own["velocity"] + inherited["velocity"] + e_att * np.linalg.norm(v - v_start, axis=1)
                           + (0.0 if sens is None else e_w * sens["velocity"]))
    return acc


def _assess_accumulated(tr: Trajectory, acc: dict[str, NDArray], rtol: float) -> tuple[bool, str]:
    """``auto``'s rule on the accumulated figures (their estimates already carry the safety factors)."""
    from .solve import _misses

    probe = replace(tr, exact_parts=(), error_bound=acc)
    missed = _misses(probe, acc, rtol, dict.fromkeys(acc, _KIND), safety=False)
    return (not missed), ("; ".join(missed) if missed else f"the accumulated figures meet rtol {rtol:g}")


def solve_timeline(case: Case, method: str | None = None, *, integrate_inherited: bool = True,
                   accumulate: bool = True) -> Trajectory:
    """Solve a timeline case segment by segment (see the module docstring); ``method`` (default each
    segment's own, else the case's) names the method of the segments that do not name their own.
    ``integrate_inherited=False`` keeps each segment's own ``auto`` choice where the accumulated figure misses
    rtol (the planner's scans: the closed forms, checked by integration at the optimum); it still warns.
    ``accumulate=False`` skips the error figures altogether (no sensitivity re-solves; ``error_bound`` NaN): the
    values alone, for the planner's scans."""
    from .solve import _euler312_of, _solve_phase

    if not case.segments:
        raise CaseError("segment: not a timeline (no segments)")
    n = len(case.segments)
    has_v = any(seg.force_body is not None for seg in case.segments)
    parts_idx = _times_of(case)
    bounds = case.boundaries
    N = case.t.size
    omega = np.empty((N, 3))
    R = np.empty((N, 3, 3))
    vel = np.empty((N, 3)) if has_v else None
    acc_all = {p: np.empty(N) for p in PARTS if p != "velocity" or has_v}
    w, Rk, v = np.asarray(case.omega0, dtype=float), np.asarray(case.R0, dtype=float), np.asarray(case.v0, dtype=float)
    inherited = dict.fromkeys(PARTS, 0.0)
    records, warnings, reasons, burns = [], [], [], []
    exact_parts = set(PARTS)
    single = None
    for k in range(n):
        seg = case.segments[k]
        idx = parts_idx[k]
        last = k == n - 1
        d = float(bounds[k + 1] - bounds[k])
        local = case.t[idx] - bounds[k]
        if last and idx.size == 0:
            break  # no output time in the last segment: nothing after it to carry
        if last:
            t_local = local
        else:
            t_local = np.append(local, d) if not (local.size and local[-1] >= d) else local
        label = seg.name or f"segment {k + 1}"
        where = f"segment[{k + 1}] ({label}, t = {bounds[k]:g} .. {bounds[k + 1]:g} s)"
        asked = method or seg.method or case.method
        try:
            sub = segment_case(case, k, w, Rk, v, t_local, asked)
            tr = _solve_phase(sub, asked, angles=n == 1)  # (one segment: today's result, angles included)
            acc = _accumulate(tr, sub, inherited, has_v, v) if accumulate else {
                p: np.full(tr.t.size, np.nan) for p in acc_all}
            computed = {"omega", "attitude"} | ({"velocity"} if tr.velocity is not None else set())
            if (integrate_inherited and accumulate and asked == "auto" and tr.method != "numerical"
                    and not computed <= set(tr.exact_parts)):
                ok, why = _assess_accumulated(tr, acc, case.rtol)
                if not ok:  # the segment's own approximation is too coarse for what it inherits: integrate it
                    tr = replace(_solve_phase(sub, "numerical", angles=n == 1), reason=(
                        f"auto: numerical integration (the accumulated error of {tr.solution} misses rtol: {why})"))
                    acc = _accumulate(tr, sub, inherited, has_v, v)
        except CaseError as exc:
            raise CaseError(f"{where}: {exc}") from None
        ok, why = _assess_accumulated(tr, acc, case.rtol) if accumulate else (True, "")
        if not ok and asked == "auto":
            warnings.append(f"{where}: the accumulated error misses rtol {case.rtol:g} ({why}); it is inherited from "
                            "the segments before (integrating this one does not remove it)")
        m = idx.size
        omega[idx], R[idx] = tr.omega[:m], tr.R_NB[:m]
        if has_v:
            vel[idx] = tr.velocity[:m] if tr.velocity is not None else v
        for p in acc_all:
            acc_all[p][idx] = acc[p][:m]
        # (a coast after a burn starts with a velocity and no force: the timeline carries it, constant)
        warnings += [f"{where}: {x}" for x in tr.warnings if not x.startswith("initial.velocity is given but there is "
                                                                            "no [force]")]
        reasons.append(f"{label}: {tr.reason}")
        exact_parts &= set(tr.exact_parts) | ({"velocity"} if tr.velocity is None else set())
        records.append({"index": k + 1, "name": seg.name, "start": float(bounds[k]), "end": float(bounds[k + 1]),
                        "method": tr.method, "solution": tr.solution, "exact_parts": list(tr.exact_parts),
                        "reason": tr.reason})
        single = tr
        at_end = not last or (t_local.size and t_local[-1] >= d * (1 - 4 * np.finfo(float).eps))
        if seg.force_body is not None and at_end:  # a burn: its Delta-V, pointing error, bias (rigidspin.burn)
            from .burn import burn_figures

            burns.append(burn_figures(case, k, (Rk, v), (tr.R_NB[-1], tr.omega[-1], tr.velocity[-1]), {
                "velocity": (inherited["velocity"], float(acc["velocity"][-1])),
                "attitude": (inherited["attitude"], float(acc["attitude"][-1])), "omega": float(acc["omega"][-1])}))
        # the state at the segment's end, and the error it carries into the next
        w, Rk = tr.omega[-1], tr.R_NB[-1]
        if tr.velocity is not None:
            v = tr.velocity[-1]
        inherited = {p: float(acc[p][-1]) if p in acc else 0.0 for p in PARTS}
    if n == 1 and single is not None:
        # a timeline of one segment: today's solve of the same inputs, with the segment's record added
        return replace(single, extra={**single.extra, "segments": records} | ({"burns": burns} if burns else {}),
                       case_name=case.name)
    if not has_v:
        exact_parts.discard("velocity")
    traj = Trajectory(
        t=case.t, omega=omega, R_NB=R, velocity=vel, method="timeline",
        solution=" -> ".join(r["solution"] for r in records),
        exact_parts=tuple(p for p in PARTS if p in exact_parts),
        error_bound=acc_all, warnings=tuple(warnings), reason="timeline: " + "; ".join(reasons),
        case_name=case.name,
        extra={"segments": records, "error_bound_kind": dict.fromkeys(acc_all, _KIND)}
        | ({"burns": burns} if burns else {}),
    )
    return replace(traj, **_euler312_of(traj))


def numerical_timeline(case: Case, rtol: float = 1e-13, model: str = "full") -> Trajectory:
    """The timeline integrated segment by segment with DOP853 (:func:`rigidspin.numerical.propagate` at ``rtol``,
    each segment from the previous one's final state): the reference the closed forms are held to."""
    from . import numerical

    parts_idx = _times_of(case)
    bounds = case.boundaries
    has_v = any(seg.force_body is not None for seg in case.segments)
    N = case.t.size
    omega, R = np.empty((N, 3)), np.empty((N, 3, 3))
    vel = np.empty((N, 3)) if has_v else None
    w, Rk, v = np.asarray(case.omega0, dtype=float), np.asarray(case.R0, dtype=float), np.asarray(case.v0, dtype=float)
    for k, seg in enumerate(case.segments):
        idx = parts_idx[k]
        d = float(bounds[k + 1] - bounds[k])
        t_local = np.append(case.t[idx] - bounds[k], d)
        p = numerical.propagate(t_local, case.inertia, w, torque=seg.torque_body, torque_rotating=seg.torque_rotating,
                                R0=Rk, force=seg.force_body,
                                mass=case.segment_mass(k), v0=v if seg.force_body is not None else None,
                                model=model, rtol=rtol)
        m = idx.size
        omega[idx], R[idx] = p.omega[:m], p.R_NB[:m]
        if has_v:
            vel[idx] = p.velocity[:m] if p.velocity is not None else v
        w, Rk = p.omega[-1], p.R_NB[-1]
        if p.velocity is not None:
            v = p.velocity[-1]
    return Trajectory(t=case.t, omega=omega, R_NB=R, velocity=vel, method="numerical", solution="numerical",
                      case_name=case.name, extra={"rtol": rtol})
