"""The single front door: ``solve(case, method)`` picks which published result applies.

Each closed form is wrapped in a :class:`~rigidspin.solver.Solver` that says,
for a given :class:`~rigidspin.case.Case`, whether it applies (and if not, why
not), and how to run it. A named method that does not apply is refused before
any computation, with a message listing the methods that do.

What ``method="auto"`` guarantees, and what it does not
--------------------------------------------------------
1. An exact closed form is taken whenever one applies (its error is
   round-off; the README states what each reaches).
2. Otherwise each approximation that ``auto`` may use is run, and accepted
   only if the result's own error bound or estimate of **every** part it
   returns (omega relative to max |omega|, attitude in rad, velocity relative
   to max |v|) is known at **every** output time and meets the case's
   ``rtol``. A proven bound (Tsiotras & Longuski Cor. 4.1) is compared as
   it is; an estimate is first multiplied by :data:`ESTIMATE_SAFETY`, a
   factor set from the measured distribution of true error / estimate. A
   part with no estimate, or one not computed at some output time, is
   unknown, and unknown is not small: the method is rejected.
3. Otherwise the case is integrated numerically (DOP853) at two
   tolerances, the difference being the result's error estimate; the
   tolerance is tightened until that estimate meets ``rtol`` or DOP853's
   floor (1e-13) is reached, where a warning says by how much it is missed.
An estimate is not a bound: ``auto`` can still return a result outside
``rtol`` where an estimate is wrong by more than its safety factor (the
README states the measured rate). ``verify=True`` checks any result against
an independent tight integration.
"""

from __future__ import annotations

import logging
import math
import time as _time
from dataclasses import replace

import numpy as np

from . import numerical
from .analytic._common import metered
from .case import METHODS, Case, CaseError
from .solver import MethodError, Solver
from .trajectory import Trajectory

__all__ = ["Solver", "MethodError", "solve", "applicable_methods", "solvers", "numerical_reference",
           "verify_against_numerical", "assess", "safety_factor", "ESTIMATE_SAFETY", "VERIFY_RTOL"]

#: Tightest DOP853 rtol used for a case (tighter ones stall on rounding in double precision).
_RTOL_FLOOR = 1e-13

#: DOP853 tolerance of the reference that ``verify`` compares with, independent of the case's rtol.
VERIFY_RTOL = _RTOL_FLOOR

#: Factor ``auto`` applies to an error *estimate* (never to a proven bound) before comparing it with rtol.
#: Set from the measured ratio true error / estimate (README, "What auto guarantees").
ESTIMATE_SAFETY = {"omega": 200.0, "attitude": 3.0, "velocity": 3.0}

_UNITS = {"omega": "rad/s", "attitude": "rad", "velocity": "m/s"}
_NUMERICAL_KIND = "estimate: difference to DOP853 at rtol"


def numerical_reference(case: Case, *, rtol: float | None = None, model: str = "full") -> Trajectory:
    """Integrate the case once with DOP853 (``rtol`` default ``case.rtol / 100``, at least 1e-13)."""
    clamped = rtol is None and case.rtol / 100 < _RTOL_FLOOR
    r = (_RTOL_FLOOR if clamped else case.rtol / 100) if rtol is None else rtol
    tr = case.torque_body if case.torque_rotating is None else None
    p = numerical.propagate(
        case.t,
        case.inertia,
        case.omega0,
        torque=tr,
        torque_rotating=case.torque_rotating,
        R0=case.R0,
        euler0=case.euler312_0,
        force=case.force_body,
        mass=case.mass,
        v0=case.v0 if case.force_body is not None else None,
        model=model,
        rtol=r,
    )
    return Trajectory(
        t=p.t,
        omega=p.omega,
        R_NB=p.R_NB,
        velocity=p.velocity,
        euler312=p.euler312,
        method="numerical",
        solution="numerical" if model == "full" else f"numerical.{model}",
        case_name=case.name,
        extra={"nfev": p.nfev, "rtol": r},
        warnings=(_clamp_warning(case),) if clamped else (),
    )


def _clamp_warning(case: Case) -> str:
    return (f"solve.rtol = {case.rtol:g} asks DOP853 for rtol {case.rtol / 100:g}, below what it reaches "
            f"in double precision; integrated at rtol {_RTOL_FLOOR:g}")


def _difference_bound(fine: Trajectory, coarse: Trajectory) -> dict[str, np.ndarray]:
    # running maximum: the distance oscillates with the phase of the error, an envelope of it does not
    d = coarse.difference(fine)
    out = {"omega": d.omega, "attitude": d.attitude}
    if d.velocity is not None:
        out["velocity"] = d.velocity
    return {k: np.maximum.accumulate(v) if v.size else v for k, v in out.items()}


#: A numerical integration whose estimated cost passes this many seconds is announced (logger "rigidspin",
#: which the CLI prints), with its estimate, and then reports its progress every :data:`PROGRESS_SECONDS`.
NOTE_SECONDS = 5.0
#: Seconds between the progress notes of a long integration.
PROGRESS_SECONDS = 10.0

_log = logging.getLogger("rigidspin")


def _integration_cost(case: Case, rtol: float) -> float:
    """Seconds DOP853 at ``rtol`` should take over the case (a short timed run scaled by the revolutions; 0 for
    a short case, or one past the revolution limit, which the integrator refuses itself)."""
    return _verify_cost(case, rtol) if _revolutions(case) <= numerical.MAX_REVOLUTIONS else 0.0


class _Ticker:
    """Progress notes of a long integration: elapsed against the estimate, every PROGRESS_SECONDS."""

    def __init__(self, what: str, estimate: float):
        import threading

        self._stop = threading.Event()
        self._t0 = _time.perf_counter()
        self._what, self._estimate = what, estimate
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(PROGRESS_SECONDS):
            _log.info("%s: %.0f s of about %.0f s", self._what, _time.perf_counter() - self._t0, self._estimate)

    def close(self) -> None:
        self._stop.set()


def _timed_reference(case: Case, rtol: float, runs: list, estimate: float) -> Trajectory:
    """One DOP853 run, recorded in ``runs`` (rtol, seconds), with progress notes where it is long."""
    what = f"integrating with DOP853 at rtol {rtol:g}"
    tick = None
    if estimate > NOTE_SECONDS:
        _log.info("%s (%s): about %.0f s", what, case.name, estimate)
        tick = _Ticker(what, estimate)
    t0 = _time.perf_counter()
    try:
        out = numerical_reference(case, rtol=rtol)
    finally:
        if tick is not None:
            tick.close()
    runs.append({"rtol": rtol, "seconds": round(_time.perf_counter() - t0, 3)})
    return out


#: DOP853 (order 8) takes about rtol^(-1/8) steps: a run 10x tighter costs about 10^(1/8) = 1.33x.
_STEP_GROWTH = 1.0 / 8.0


def _run_numerical(case: Case) -> Trajectory:
    """DOP853 at ``case.rtol / 100`` and 10x tighter; the tighter result, with the difference as its error
    estimate (DOP853's global error scales about linearly with rtol, so this over-estimates the tighter run's
    error by about 10x). Tightened further while that estimate misses ``case.rtol`` (the global error of a long
    integration can pass the local tolerance), down to DOP853's floor; a warning says where it stays missed.

    The cost is estimated before the first run (a short timed probe scaled by the revolutions): a long one is
    announced with its estimate and reports progress (logger ``rigidspin``); ``case.time_budget`` refuses a
    case whose first two runs would pass it, and stops the tightening where the next run would. The result's
    ``extra["numerical_runs"]`` lists every run (rtol, seconds) and ``extra["rtol_reason"]`` why the last
    tolerance is the one used."""
    r = max(case.rtol / 100, _RTOL_FLOOR)
    coarse_r = r if r > _RTOL_FLOOR else 10 * r
    fine_r = max(coarse_r / 10, _RTOL_FLOOR)
    est = _integration_cost(case, coarse_r)
    first_two = est * (1.0 + (coarse_r / fine_r) ** _STEP_GROWTH)
    budget = case.time_budget
    if budget is not None and first_two > budget:
        raise CaseError(
            f"solve.time_budget: integrating this case with DOP853 (rtol {coarse_r:g} and {fine_r:g}, two runs "
            f"for its error estimate) would take about {first_two:.3g} s, more than the budget of {budget:g} s; "
            "raise the budget, loosen solve.rtol or shorten the horizon")
    runs: list = []
    t_start = _time.perf_counter()
    coarse = _timed_reference(case, coarse_r, runs, est)
    why = f"rtol / 100 = {case.rtol / 100:g}" if case.rtol / 100 >= _RTOL_FLOOR else f"DOP853's floor {_RTOL_FLOOR:g}"
    stopped = ""
    while True:
        # announced from the run before it, as measured (est, the probe's figure, only covers the first)
        last = runs[-1]
        fine = _timed_reference(case, fine_r, runs, last["seconds"] * (last["rtol"] / fine_r) ** _STEP_GROWTH)
        bound = _difference_bound(fine, coarse)
        # the difference to a 10x looser run over-estimates the tighter run's error by itself: no safety factor
        missed = _misses(fine, bound, case.rtol, {k: "estimate" for k in bound}, safety=False)
        if not missed:
            reason = (f"rtol {fine_r:g}: its distance to the run at {coarse_r:g} meets solve.rtol = {case.rtol:g}"
                      + (f" (started from {why})" if len(runs) > 2 else f" ({why}, and 10x tighter)"))
            break
        if fine_r <= _RTOL_FLOOR:
            reason = f"rtol {fine_r:g}: DOP853's floor (tighter runs stall on rounding in double precision)"
            break
        # the global error falls about linearly with rtol: jump to where the estimate should meet rtol with a
        # margin of 4, but at least 10x and at most 1e4x tighter per step
        worst = max(float(np.max(v, initial=0.0)) / _scale(fine, k) for k, v in bound.items())
        factor = min(max(4 * worst / case.rtol, 10.0), 1e4)
        next_r = max(fine_r / factor, _RTOL_FLOOR)
        spent = _time.perf_counter() - t_start
        next_cost = runs[-1]["seconds"] * (fine_r / next_r) ** _STEP_GROWTH
        if budget is not None and spent + next_cost > budget:
            stopped = (f"solve.time_budget = {budget:g} s: the next run (rtol {next_r:g}, about {next_cost:.3g} s) "
                       f"would pass it after {spent:.3g} s spent")
            reason = f"rtol {fine_r:g}: the tightening stopped there ({stopped})"
            break
        coarse, coarse_r = fine, fine_r
        fine_r = next_r
    warns = [_clamp_warning(case)] if case.rtol / 100 < _RTOL_FLOOR else []
    if missed:
        warns.append("numerical: the error estimate (difference of DOP853 at rtol "
                     f"{coarse_r:g} and {fine_r:g}) misses solve.rtol = {case.rtol:g}"
                     + (f" ({stopped})" if stopped else "") + ": " + "; ".join(missed))
    kind = f"{_NUMERICAL_KIND} {coarse_r:g} (this result: rtol {fine_r:g})"
    return replace(fine, error_bound=bound, warnings=tuple(warns),
                   extra={**fine.extra, "rtol": fine_r, "error_bound_kind": {k: kind for k in bound},
                          "numerical_runs": runs, "rtol_reason": reason})


_NUMERICAL = Solver("numerical", "numerical", lambda case: None, _run_numerical)


def _analytic_solvers() -> list[Solver]:
    # Imported lazily so that a broken closed form cannot break the numerical path.
    from .analytic import registry

    return list(registry.SOLVERS)


def solvers() -> list[Solver]:
    """All solvers, closed forms first, numerical last."""
    return [*_analytic_solvers(), _NUMERICAL]


def applicable_methods(case: Case) -> list[str]:
    """Method names that apply to ``case`` (``auto`` always does)."""
    names: list[str] = []
    for s in solvers():
        if s.method not in names and s.applies(case) is None:
            names.append(s.method)
    return ["auto", *names]


def _scale(traj: Trajectory, part: str) -> float:
    """What a part's error is relative to: max |omega|, max |v| (attitude is absolute, rad)."""
    if part == "attitude":
        return 1.0
    a = traj.omega if part == "omega" else traj.velocity
    s = float(np.max(np.linalg.norm(a, axis=-1), initial=0.0)) if a is not None else 0.0
    return s if s > 0 else 1.0


def _parts(traj: Trajectory) -> list[str]:
    return ["omega", "attitude"] + (["velocity"] if traj.velocity is not None else [])


def safety_factor(part: str, kind: str) -> float:
    """What ``auto`` multiplies a part's error figure by before comparing it with rtol: 1 for a proven bound
    (or an exact part) and for a numerical result's two-tolerance estimate, :data:`ESTIMATE_SAFETY` for an
    approximation's estimate."""
    return 1.0 if _is_bound(kind) or _is_integration(kind) else ESTIMATE_SAFETY[part]


def _is_integration(kind: str) -> bool:
    """A numerical result's estimate (its distance to a 10x looser run) needs no safety factor."""
    return kind.startswith(_NUMERICAL_KIND)


def _is_bound(kind: str) -> bool:
    return kind.startswith("bound") or kind.startswith("exact")


def _misses(traj: Trajectory, bounds, rtol: float, kinds, *, safety: bool = True) -> list[str]:
    """Sentences for each part whose bound/estimate (times the safety factor for estimates) misses rtol.

    Where the method's validity conditions fail (``extra["validity"]``: the spin-up assumptions of T&L,
    the small angles of Beck & Longuski), an estimate is not trusted at all: the estimates were derived, and
    their safety factors measured, where those hold (a deep spin-down had the first-order estimate 1e5x too
    small). A proven bound still counts."""
    out = []
    validity = traj.extra.get("validity", {})
    voided: list[str] = []
    for part in _parts(traj):
        if part in traj.exact_parts:
            continue
        b = bounds.get(part)
        if b is None:
            out.append(f"{part}: no error bound or estimate")
            continue
        kind = kinds.get(part, "")
        if safety and validity.get(part) and not (_is_bound(kind) or _is_integration(kind)):
            voided.append(part)
            if len(voided) == 1:
                out.append("")  # filled in below, once for every part it voids
                at = len(out) - 1
            continue
        b = np.asarray(b, dtype=float)
        if b.size and not np.all(np.isfinite(b)):
            known = np.isfinite(b)
            upto = f"beyond t = {traj.t[known].max():.6g} s" if known.any() else "at any output time"
            what = "bound" if _is_bound(kinds.get(part, "")) else "estimate"
            if np.any(np.isnan(b)):
                out.append(f"{part}: error {what} not computed {upto} (unknown, so not accepted)")
            else:
                out.append(f"{part}: error {what} infinite (overflows) {upto}")
            continue
        worst = float(np.max(b, initial=0.0))
        rel = worst / _scale(traj, part)
        bound = _is_bound(kinds.get(part, ""))
        f = safety_factor(part, kinds.get(part, "")) if safety else 1.0
        if rel * f > rtol:
            unit = "rad" if part == "attitude" else f"{_UNITS[part]}, relative {rel:.2g}"
            note = "" if f == 1.0 else f" (x{f:g} safety: {rel * f:.2g})"
            out.append(f"{part}: {'bound' if bound else 'estimate'} {worst:.2g} {unit}{note} > rtol {rtol:.2g}")
    if voided:
        why = validity[voided[-1]][0].rstrip(".")
        out[at] = (f"{', '.join(voided)}: {'an error estimate is' if len(voided) == 1 else 'error estimates are'} "
                   f"not accepted where the method's assumptions fail ({why})")
    return out


def assess(traj: Trajectory, rtol: float) -> tuple[bool, str]:
    """Does ``traj`` meet ``rtol`` by its own error bounds/estimates (the rule of ``auto``)?

    Returns ``(ok, sentence)``: the sentence gives each part's worst figure over
    all output times (omega and velocity absolute and relative, attitude in rad),
    whether it is a bound or an estimate, and why a part fails.
    """
    kinds = traj.extra.get("error_bound_kind", {})
    missed = _misses(traj, traj.error_bound, rtol, kinds)
    figs = []
    for part in _parts(traj):
        if part in traj.exact_parts:
            figs.append(f"{part} exact")
            continue
        b = traj.error_bound.get(part)
        if b is None or not np.all(np.isfinite(b)):
            continue
        kind = "bound" if _is_bound(kinds.get(part, "")) else "estimate"
        worst = float(np.max(b, initial=0.0))
        rel = "" if part == "attitude" else f" (relative {worst / _scale(traj, part):.2g})"
        figs.append(f"{part} {kind} {worst:.2g} {_UNITS[part]}{rel}")
    if missed:
        return False, "; ".join(missed)
    scaled = [p for p in _parts(traj) if p not in traj.exact_parts and not _is_bound(kinds.get(p, ""))
              and not _is_integration(kinds.get(p, ""))]
    note = (" (estimates x safety factor " + ", ".join(f"{p} {ESTIMATE_SAFETY[p]:g}" for p in scaled) + ")"
            if scaled else "")
    return True, ", ".join(figs) + f" meet rtol {rtol:.2g}" + note


def _auto(case: Case) -> tuple[Solver, str, Trajectory | None]:
    all_ = solvers()
    for s in all_:
        if s.method == "exact" and s.applies(case) is None:
            return s, f"auto: exact closed form {s.solution} applies", None
    reasons = []
    for s in all_:
        if not s.auto or s.applies(case) is not None:
            continue
        try:
            traj = _run(s, case)
        except CaseError as exc:
            reasons.append(f"{s.solution} failed ({exc})")
            continue
        ok, why = assess(traj, case.rtol)
        if ok:
            return s, f"auto: {s.solution}: {why}", traj
        reasons.append(f"{s.solution} rejected: {why}")
    why = "; ".join(reasons) if reasons else "no closed form applies"
    return _NUMERICAL, f"auto: numerical integration ({why})", None


def _pick(case: Case, method: str) -> tuple[Solver, str]:
    if method == "auto":
        s, reason, _ = _auto(case)
        return s, reason
    return _named(case, method)


def _named(case: Case, method: str) -> tuple[Solver, str]:
    if method not in METHODS:
        raise MethodError(f"solve.method: unknown method {method!r}; must be one of {', '.join(METHODS)}")
    candidates = [s for s in solvers() if s.method == method]
    why_not = []
    for s in candidates:
        r = s.applies(case)
        if r is None:
            return s, f"method {method} requested"
        why_not.append(r)
    detail = "; ".join(dict.fromkeys(why_not)) if why_not else "no solver implements it"
    raise MethodError(
        f"solve.method: '{method}' does not apply to this case ({detail}); "
        f"methods that apply: {', '.join(applicable_methods(case))}"
    )


def solve(case: Case, method: str | None = None, *, verify: bool = False) -> Trajectory:
    """Solve a case: angular velocity, attitude and (with a force) velocity.

    Parameters
    ----------
    case : Case
        The validated maneuver.
    method : str, optional
        ``auto`` (default: ``case.method``), ``exact``, ``first-order``,
        ``first-order-simplified``, ``zero-order`` or ``numerical``. What
        ``auto`` guarantees is in this module's docstring.
    verify : bool
        Re-check the result against an independent DOP853 integration at
        rtol :data:`VERIFY_RTOL` at a few sample times and record the measured
        differences, with the reference's own error, in ``extra["verify"]``
        (``{"skipped": reason}`` and a warning where that is refused, e.g. past
        :data:`rigidspin.numerical.MAX_REVOLUTIONS`, or where the result is
        itself an integration at that tolerance).

    Raises
    ------
    MethodError
        If the method does not apply; the message lists those that do.
    """
    if case.segments is not None:  # a timeline: each segment solved as a case of its own (rigidspin.timeline)
        return _solve_timeline(case, method, verify)
    return _solve_phase(case, method, verify)


def _solve_phase(case: Case, method: str | None, verify: bool = False, *, angles: bool = True) -> Trajectory:
    """:func:`solve` of a single-phase case; ``angles=False`` leaves out the 3-1-2 angles computed from ``R_NB``
    (a timeline forms them once from its whole attitude history)."""
    method = case.method if method is None else method
    _check_representable(case)
    if method == "auto":
        solver, reason, traj = _auto(case)
    else:
        solver, reason = _named(case, method)
        traj = None
    if traj is None:
        traj = _run(solver, case)
    _check_finite(traj)
    changes: dict = {"reason": reason, "case_name": case.name}
    if traj.euler312 is None and angles:  # the 3-1-2 angles for every method, from R_NB
        changes.update(_euler312_of(traj))
    if case.force_body is None and np.any(case.v0 != 0):
        changes["warnings"] = (*traj.warnings, "initial.velocity is given but there is no [force]: the velocity "
                               "stays at its initial value and is not in the result")
    traj = replace(traj, **changes)  # one new Trajectory (its checks cost about 20 us each time)
    if verify:
        try:
            check: dict = verify_against_numerical(case, traj)
        except ValueError as exc:  # e.g. a horizon too long to integrate: the result stands, unverified
            check = {"skipped": str(exc)}
            traj = replace(traj, warnings=(*traj.warnings, f"not verified against numerical integration: {exc}"))
        traj = replace(traj, extra={**traj.extra, "verify": check})
    return traj


def _solve_timeline(case: Case, method: str | None, verify: bool) -> Trajectory:
    from .timeline import numerical_timeline, solve_timeline

    if method is not None and method not in METHODS:
        raise MethodError(f"solve.method: unknown method {method!r}; must be one of {', '.join(METHODS)}")
    traj = solve_timeline(case, method)
    if verify:
        ref = numerical_timeline(case, VERIFY_RTOL)
        d = traj.difference(ref).max()
        check = {**{k: float(v) for k, v in d.items()}, "reference": f"DOP853 at rtol {VERIFY_RTOL:g}, segment by "
                 "segment (rigidspin.timeline.numerical_timeline)"}
        traj = replace(traj, extra={**traj.extra, "verify": check})
    return traj


def _run(solver: Solver, case: Case) -> Trajectory:
    """``solver.run(case)``: a method's refusal (a ValueError of the numeric core) comes out as a
    :class:`~rigidspin.case.CaseError` (one type to catch, the same message); floating-point warnings of
    intermediate steps stay inside (any non-finite number that reaches the result is refused by
    :func:`_check_finite`, with a message)."""
    try:
        with metered(), np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            return solver.run(case)
    except CaseError:
        raise
    except (ValueError, FloatingPointError, OverflowError, ZeroDivisionError) as exc:
        raise CaseError(str(exc)) from exc


def _check_finite(traj: Trajectory) -> None:
    """Refuse a result with a non-finite number in it (a defect of the method, never a valid answer):
    one clear error instead of NaN passed on."""
    for part, a in (("omega", traj.omega), ("attitude", traj.R_NB), ("velocity", traj.velocity)):
        if a is None or np.isfinite(a).all():  # the whole array at once first (a row-wise all costs 0.1 ms)
            continue
        bad = ~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1)
        if np.any(bad):
            t = float(traj.t[np.argmax(bad)])
            raise CaseError(f"{traj.solution}: the {part} is not finite at t = {t:g} s; rigidspin returns no "
                            "number rather than a wrong one (try method 'numerical', and please report the case)")


def _torque_norm(case: Case) -> float:
    """|M|, N m: the rotating torque's magnitude, the body torque's norm, or 0."""
    if case.torque_rotating is not None:
        return abs(float(case.torque_rotating[0]))
    return 0.0 if case.torque_body is None else float(np.linalg.norm(case.torque_body))


def _check_representable(case: Case) -> None:
    """Refuse, naming the fields, a case whose angular momentum or angle turned overflows double precision
    (every method would return NaN or fail on a NaN phase there)."""
    I = case.inertia.tolist()  # Python floats: a tenth of numpy's cost on three numbers (it runs on every solve)
    hx, hy, hz = (i * w for i, w in zip(I, case.omega0.tolist(), strict=True))
    M = _torque_norm(case)
    T = float(case.t.max()) if case.t.size else 0.0  # the times are finite and >= 0 (Case)
    # float products overflow to inf (no exception), as numpy's did here with its warnings silenced
    h = math.sqrt(hx * hx + hy * hy + hz * hz) + M * T
    turn = h / min(I) * T
    sq = h * h * max(I)
    if not (math.isfinite(h) and math.isfinite(turn) and math.isfinite(sq)):
        raise CaseError(f"initial.omega, time (the last output time): the angular momentum or the angle turned by "
                        f"t = {T:.3g} s overflows double precision (|I omega0| + |M| t = {h:.3g} kg m^2/s); no method "
                        "can represent this motion")


def _euler312_of(traj: Trajectory) -> dict:
    """``euler312`` from ``R_NB``, unwrapped in time where the body turns by less than pi between output times
    (else wrapped to (-pi, pi], and ``extra["euler312_note"]`` says so): the changes to make to ``traj``."""
    from .rotations import euler312_unwrapped

    turn = traj.max_turn_per_step()
    e, unwrapped = euler312_unwrapped(traj.R_NB, turn)
    note = ("3-1-2 angles of R_NB (Beck & Longuski Eq. 47), unwrapped in time" if unwrapped else
            f"3-1-2 angles of R_NB wrapped to (-pi, pi]: the body may turn by up to {turn:.3g} rad between output "
            "times, too far to unwrap")
    return {"euler312": e, "extra": {**traj.extra, "euler312_note": note}}


#: A verification whose estimated cost passes this many seconds is refused (it says the estimate).
VERIFY_MAX_SECONDS = 300.0


def _revolutions(case: Case) -> float:
    """Revolutions the body may turn by the last output time, by the rate bound of the integrator."""
    T = float(case.t[-1])
    return numerical.rate_bound(case.inertia, case.omega0, _torque_norm(case), T) * T / (2 * np.pi)


def _verify_cost(case: Case, rtol: float) -> float:
    """Rough seconds for DOP853 at ``rtol`` over the case: a short timed run scaled by the revolutions."""
    T = float(case.t[-1])
    revs = _revolutions(case)
    if revs <= 20:
        return 0.0
    t_probe = T * 10 / revs
    t0 = _time.perf_counter()
    numerical_reference(case.replace(t=np.array([0.0, t_probe])), rtol=rtol)
    return (_time.perf_counter() - t0) * revs / 10


def verify_against_numerical(case: Case, traj: Trajectory, samples: int = 5) -> dict:
    """Max differences of ``traj`` to an independent tight integration at ``samples`` output times.

    The reference is DOP853 at rtol :data:`VERIFY_RTOL`, whatever the case's
    rtol; its own error is estimated by a second integration at 10x that
    tolerance and returned with the differences, so a difference at the level
    of the reference's own error is recognisable as such.

    Returns a dict with ``omega`` (rad/s), ``attitude`` (rad), ``velocity``
    (m/s, with a force), ``times`` (the sample times), ``reference_rtol`` and
    ``reference_error`` (the same keys: the reference's estimated own error).

    Raises
    ------
    ValueError
        Where the verification is refused: the result is itself DOP853 at
        that tolerance (it cannot check itself), or the integration would take
        more than :data:`VERIFY_MAX_SECONDS` (the estimate is in the message),
        or past :data:`rigidspin.numerical.MAX_REVOLUTIONS`.
    """
    if traj.method == "numerical" and float(traj.extra.get("rtol", 1.0)) <= VERIFY_RTOL * 10:
        raise ValueError(
            f"the result is itself DOP853 at rtol {traj.extra.get('rtol'):g}, so a DOP853 reference at rtol "
            f"{VERIFY_RTOL:g} is not independent of it; its own error estimate (two tolerances) is in error_bound")
    n = len(traj)
    idx = np.unique(np.linspace(0, n - 1, min(samples, n)).round().astype(int))
    sub = case.replace(t=case.t[idx])
    cost = _verify_cost(sub, VERIFY_RTOL)
    if cost > VERIFY_MAX_SECONDS:
        raise ValueError(f"time (the last output time): integrating {case.t[-1]:.3g} s at rtol {VERIFY_RTOL:g} "
                         f"would take about {cost:.0f} s (more than {VERIFY_MAX_SECONDS:.0f} s)")
    ref = numerical_reference(sub, rtol=VERIFY_RTOL)
    loose = numerical_reference(sub, rtol=VERIFY_RTOL * 10)
    mine = Trajectory(
        t=traj.t[idx],
        omega=traj.omega[idx],
        R_NB=traj.R_NB[idx],
        velocity=None if traj.velocity is None else traj.velocity[idx],
    )
    out: dict = dict(mine.difference(ref).max())
    # the 10x looser run's distance bounds the reference's own error from above (DOP853's global error
    # falls about linearly with rtol)
    out["reference_error"] = loose.difference(ref).max()
    out["reference_rtol"] = VERIFY_RTOL
    out["times"] = sub.t.tolist()
    if cost > 10:
        out["cost_estimate_s"] = cost
    return out
