"""Burn design on a timeline: the Delta-V of each burn, its pointing error, the angular-momentum bias, and a
planner that chooses a burn's timing to minimise them.

A thrust misaligned with the spin axis (a transverse force, and the transverse torque it makes) tilts the
angular momentum during a burn: the burn's Delta-V points off its nominal direction and the spin axis is
left coning about a momentum vector that moved (the transverse *angular-momentum bias* of Longuski, Kia &
Breckenridge 1989, "Annihilation of angular momentum bias during thrusting and spinning-up maneuvers",
J. Astronaut. Sci. 37). For a spinning body the transverse torque turns with the body, so the bias it builds
up oscillates with the burn's length and can be made to vanish at the burn's end by its timing.

Definitions (inertial frame N, a burn = a segment with a force, from t_s to t_e):

* nominal direction ``n = sgn(f_z) R_NB(t_s) e_3``: along the spin axis at ignition;
* Delta-V ``dv = v(t_e) - v(t_s)``; pointing error: the angle between ``dv`` and ``n``; magnitude error
  ``|dv| - |f_z| (t_e - t_s) / m`` (against an ideal axial burn of the same length);
* momentum bias at burn end: the angle between ``H_N(t_e) = R_NB I omega`` and ``n`` (the tilt of the angular
  momentum away from the nominal spin axis);
* nutation at a time: the angle between body axis 3 (``R_NB e_3``) and ``H_N``.

Each comes with an error figure from the timeline's accumulated ones (``traj.error_bound``): a Delta-V error
``e_v(t_s) + e_v(t_e)`` and angles ``e_v / |dv| + e_att`` (pointing) and
``e_att + max(I) e_omega / |H|`` (bias, nutation): first order, estimates like the figures they come from.

:func:`plan` varies one timing of a timeline (a burn's duration, or its start: the length of the segment
before it), scans the objective on the closed forms (every evaluation a :func:`rigidspin.solve` of the
timeline up to the burn's end), refines the best point with ``scipy.optimize.minimize_scalar`` (bounded), and
checks the optimum by integrating the planned timeline (:func:`rigidspin.timeline.numerical_timeline`, DOP853
at rtol 1e-12): the result reports the objective before, after, and after as integrated.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .case import Case, CaseError
from .trajectory import Trajectory

__all__ = ["burn_report", "burn_figures", "maneuver_figures", "plan", "PlanResult", "OBJECTIVES", "VARIABLES"]

#: What :func:`plan` can minimise.
OBJECTIVES = ("pointing", "bias")
#: What :func:`plan` can vary: the burn's duration, or its start (the length of the segment before it).
VARIABLES = ("duration", "start")
#: Points of the planner's scan per revolution of the body over the varied range (the objectives oscillate with
#: the spin and the nutation), and the fewest and most of them.
SCAN_PER_REVOLUTION = 24
SCAN_POINTS = (41, 801)


def _angle(a, b) -> float:
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na == 0.0 or nb == 0.0:
        return float("nan")
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b)))


def _at(tr: Trajectory, t: float) -> int:
    i = int(np.argmin(np.abs(tr.t - t)))
    if not abs(tr.t[i] - t) <= 1e-9 * (1.0 + abs(t)):
        raise CaseError(f"time {t:g} s is not an output time of the result (give time.segment_boundaries = true)")
    return i


def _err(tr: Trajectory, part: str, i: int) -> float:
    b = tr.error_bound.get(part)
    if b is None:
        return 0.0 if part in tr.exact_parts else float("nan")
    return float(np.asarray(b)[i])


def burn_report(case: Case, tr: Trajectory) -> list[dict[str, Any]]:
    """The burns of a solved timeline (segments with a force): per burn its Delta-V vector (m/s, N), magnitude,
    magnitude error, pointing error (rad) and the momentum bias and nutation at its end (rad), each with its
    error figure (``*_error``). The boundaries must be output times (``time.segment_boundaries = true``)."""
    if not case.segments:
        raise CaseError("segment: a burn report needs a timeline ([[segment]] with a [segment.force])")
    b = case.boundaries
    out = []
    for k, seg in enumerate(case.segments):
        if seg.force_body is None:
            continue
        i_s, i_e = _at(tr, float(b[k])), _at(tr, float(b[k + 1]))
        start = (tr.R_NB[i_s], tr.velocity[i_s])
        end = (tr.R_NB[i_e], tr.omega[i_e], tr.velocity[i_e])
        errs = {"velocity": (_err(tr, "velocity", i_s), _err(tr, "velocity", i_e)),
                "attitude": (_err(tr, "attitude", i_s), _err(tr, "attitude", i_e)), "omega": _err(tr, "omega", i_e)}
        out.append(burn_figures(case, k, start, end, errs))
    if not out:
        raise CaseError("segment: no burn (no segment has a [segment.force])")
    return out


def burn_figures(case: Case, k: int, start, end, errs) -> dict[str, Any]:
    """The figures of burn ``k`` (0-based segment) from its states: ``start = (R_NB, v)`` at its start, ``end =
    (R_NB, omega, v)`` at its end, ``errs`` the error figures there (``velocity``, ``attitude``: (start, end);
    ``omega``: end). See :func:`burn_report`."""
    seg = case.segments[k]
    b = case.boundaries
    R_s, v_s = (np.asarray(x, dtype=float) for x in start)
    R_e, w_e, v_e = (np.asarray(x, dtype=float) for x in end)
    fz = float(seg.force_body[2])
    n = (1.0 if fz >= 0 else -1.0) * R_s[:, 2]
    dv = v_e - v_s
    H = R_e @ (case.inertia * w_e)
    e_dv = float(errs["velocity"][0] + errs["velocity"][1])
    e_att = float(max(errs["attitude"]))
    e_h = e_att + float(np.max(case.inertia)) * float(errs["omega"]) / max(float(np.linalg.norm(H)), 1e-300)
    nd = float(np.linalg.norm(dv))
    return {
        "segment": k + 1, "name": seg.name, "start": float(b[k]), "end": float(b[k + 1]),
        "delta_v": dv.tolist(), "delta_v_magnitude": nd, "delta_v_error": e_dv,
        "magnitude_error": nd - abs(fz) * float(b[k + 1] - b[k]) / case.segment_mass(k),
        "pointing_error": _angle(dv, n), "pointing_error_error": e_dv / max(nd, 1e-300) + e_att,
        "momentum_bias": _angle(H, n), "momentum_bias_error": e_h,
        "nutation": _angle(R_e[:, 2], H), "nutation_error": e_h,
    }


@dataclass(frozen=True)
class PlanResult:
    """What :func:`plan` found: the planned case, the objective before and after (closed forms), after as
    integrated (DOP853), the variable's old and new values, and the reports of the burn before and after."""

    case: Case
    objective: str
    variable: str
    segment: int
    value_before: float
    value_after: float
    before: float
    after: float
    after_integrated: float
    evaluations: int
    report_before: dict = field(default_factory=dict)
    report_after: dict = field(default_factory=dict)

    def summary(self) -> str:
        unit = "s"
        what = "pointing error" if self.objective == "pointing" else "momentum bias"
        return (f"{what} of the maneuver ending at segment {self.segment}: {self.before:.3g} rad with its "
                f"{self.variable} {self.value_before:.6g} {unit} -> {self.after:.3g} rad with "
                f"{self.value_after:.6g} {unit} "
                f"({self.before / max(self.after, 1e-300):.3g}x smaller; integrated: {self.after_integrated:.3g} "
                f"rad; {self.evaluations} closed-form evaluations)")


def _retimed(case: Case, k: int, variable: str, value: float) -> Case:
    """The timeline with segment k's duration (or, for "start", segment k-1's) set to ``value``; every output time
    moves with its segment (stretched with the changed one), the boundaries stay output times."""
    from .case import segment_boundaries
    from .timeline import moved_times

    j = k if variable == "duration" else k - 1
    segs = list(case.segments)
    segs[j] = replace(segs[j], duration=float(value))
    return case.replace(segments=segs, t=np.union1d(moved_times(case, segs), segment_boundaries(segs)))


def maneuver_figures(case: Case, tr: Trajectory, first: int, last: int) -> dict[str, float]:
    """The maneuver from the start of segment ``first`` to the end of segment ``last`` (0-based; the burns and
    coasts between): its Delta-V, pointing error against the spin axis at ``first``'s start (``sgn(f_z)`` of
    ``first``'s force), and the momentum bias at ``last``'s end, in rad (see the module docstring)."""
    b = case.boundaries
    i_s, i_e = _at(tr, float(b[first])), _at(tr, float(b[last + 1]))
    f = case.segments[first].force_body
    n = (1.0 if f is None or f[2] >= 0 else -1.0) * tr.R_NB[i_s][:, 2]
    dv = tr.velocity[i_e] - tr.velocity[i_s]
    H = tr.R_NB[i_e] @ (case.inertia * tr.omega[i_e])
    return {"pointing": _angle(dv, n), "bias": _angle(H, n), "delta_v": float(np.linalg.norm(dv))}


def _objective_of(case: Case, first: int, k: int, objective: str, method: str | None) -> tuple[float, dict]:
    """The objective of the maneuver from segment ``first`` to burn ``k`` (0-based) by the closed forms: the
    timeline solved up to the burn's end with each segment's own method (no integration for what a segment
    inherits: the optimum is checked by integration), at the boundaries only."""
    from .timeline import solve_timeline

    b = case.boundaries
    short = case.replace(segments=list(case.segments[: k + 1]), t=b[: k + 2])
    tr = solve_timeline(short, method, integrate_inherited=False, accumulate=False)
    figs = maneuver_figures(short, tr, first, k)
    return figs[objective], {**figs, "solutions": [r["solution"] for r in tr.extra["segments"]]}


def plan(case: Case, *, objective: str = "pointing", vary: str = "duration", segment: int | None = None,
         bounds: tuple[float, float] | None = None, method: str | None = None) -> PlanResult:
    """Choose a burn's timing to minimise its pointing error or the momentum bias at its end.

    Parameters
    ----------
    case : Case
        A timeline with at least one burn (a segment with a force).
    objective : {"pointing", "bias"}
        The angle to minimise (see the module docstring).
    vary : {"duration", "start"}
        The burn's duration, or its start (the duration of the segment before it; the burn keeps its own).
    segment : int, optional
        The burn (1-based segment number); default the first segment with a force.
    bounds : (float, float), optional
        The range of the varied duration, s; default 0.5x to 1.5x its value in the case (at least 1e-3 s).
    method : str, optional
        The method of the segments (default: each segment's own, else the case's).

    Returns
    -------
    PlanResult
        ``.case`` is the planned timeline (write it with ``.case.to_toml()``).
    """
    from scipy.optimize import minimize_scalar

    from .timeline import numerical_timeline

    if not case.segments:
        raise CaseError("segment: plan needs a timeline ([[segment]] tables) with a burn")
    if objective not in OBJECTIVES:
        raise CaseError(f"plan: objective must be one of {', '.join(OBJECTIVES)} (got {objective!r})")
    if vary not in VARIABLES:
        raise CaseError(f"plan: vary must be one of {', '.join(VARIABLES)} (got {vary!r})")
    burns = [i for i, s in enumerate(case.segments) if s.force_body is not None]
    if segment is None:
        if not burns:
            raise CaseError("segment: no burn to plan (no segment has a [segment.force])")
        k = burns[0]
    else:
        k = int(segment) - 1
        if k not in burns:
            raise CaseError(f"plan: segment {segment} is not a burn (the burns: "
                            f"{', '.join(str(i + 1) for i in burns) or 'none'})")
    if vary == "start" and k == 0:
        raise CaseError("plan: vary = 'start' needs a segment before the burn (its duration is what moves the start)")
    j = k if vary == "duration" else k - 1
    v0 = float(case.segments[j].duration)
    lo, hi = bounds if bounds is not None else (max(0.5 * v0, 1e-3), 1.5 * v0)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise CaseError(f"plan: bounds must satisfy 0 < low < high (got {lo!r}, {hi!r})")
    first = min(i for i in burns if i <= k)  # the maneuver: from the first burn up to this one
    # each segment keeps the method auto chose for it on the nominal timeline (the scan then evaluates those
    # closed forms, not auto's trials); the optimum is checked by integration below
    from .timeline import solve_timeline

    original = case
    nominal = case.replace(segments=list(case.segments[: k + 1]), t=case.boundaries[: k + 2])
    chosen = solve_timeline(nominal, method, integrate_inherited=False, accumulate=False).extra["segments"]
    pinned = [replace(sg, method=r["method"]) if (method or sg.method or case.method) == "auto" else sg
              for sg, r in zip(case.segments[: k + 1], chosen, strict=True)]
    case = case.replace(segments=pinned + list(case.segments[k + 1:]))
    wmax = float(np.linalg.norm(case.omega0)) + float(max(np.linalg.norm(sg.torque_at_zero) * sg.duration
                                                          for sg in case.segments)) / float(np.min(case.inertia))
    n_scan = int(np.clip(np.ceil(SCAN_PER_REVOLUTION * (hi - lo) * wmax / (2 * np.pi)), *SCAN_POINTS))
    n_eval = [0]

    def f(x: float) -> float:
        n_eval[0] += 1
        return _objective_of(_retimed(case, k, vary, x), first, k, objective, method)[0]

    before, rep0 = _objective_of(_retimed(case, k, vary, v0), first, k, objective, method)
    grid = np.linspace(lo, hi, n_scan)
    vals = np.array([f(x) for x in grid])
    i = int(np.nanargmin(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": 1e-9 * max(1.0, hi)})
    x = float(res.x) if res.fun <= vals[i] else float(grid[i])
    after, rep1 = _objective_of(_retimed(case, k, vary, x), first, k, objective, method)
    planned = _retimed(original, k, vary, x)  # the user's timeline with the new timing (its own methods)
    # the optimum as integrated: the same objective from DOP853 of the planned timeline up to the burn's end
    bb = planned.boundaries
    short = planned.replace(segments=list(planned.segments[: k + 1]), t=bb[: k + 2])
    integrated = maneuver_figures(short, numerical_timeline(short, 1e-12), first, k)[objective]
    return PlanResult(case=planned.replace(name=f"{case.name}-planned"), objective=objective, variable=vary,
                      segment=k + 1, value_before=v0, value_after=x, before=float(before), after=float(after),
                      after_integrated=float(integrated), evaluations=n_eval[0] + 2, report_before=rep0,
                      report_after=rep1)
