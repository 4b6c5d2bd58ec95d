"""The single front door: ``solve(case, method)`` picks which published result applies.

Each closed form is wrapped in a :class:`Solver` that says, for a given
:class:`~rigidspin.case.Case`, whether it applies (and if not, why not), and
how to run it. ``method="auto"`` takes the exact closed form when one applies,
otherwise the best approximation whose error bound or estimate meets the
case's ``rtol``, otherwise numerical integration; the trajectory's ``reason``
says which and why. A named method that does not apply is refused before any
computation, with a message listing the methods that do.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from . import numerical
from .case import METHODS, Case, CaseError
from .trajectory import Trajectory

__all__ = ["Solver", "MethodError", "solve", "applicable_methods", "solvers", "numerical_reference",
           "verify_against_numerical"]


class MethodError(CaseError):
    """The requested method does not apply to the case (message lists those that do)."""


@dataclass(frozen=True)
class Solver:
    """One way of solving a case.

    Attributes
    ----------
    method : str
        Method name a user asks for (``exact``, ``zero-order``, ...).
    solution : str
        The published result, e.g. ``romano2008.theorem2``.
    applies : callable
        ``applies(case) -> None`` when the solver applies, else a sentence why not.
    run : callable
        ``run(case) -> Trajectory``.
    estimate : callable, optional
        ``estimate(case) -> float``: a cheap a-priori relative error bound or
        estimate of the result (for ``auto``); ``None`` for exact solvers.
    batch : callable, optional
        Vectorised kernel for :func:`~rigidspin.batch.solve_batch`:
        ``batch(case, params) -> {"omega", "R_NB", "velocity", "errors"}``.
    """

    method: str
    solution: str
    applies: Callable[[Case], str | None]
    run: Callable[[Case], Trajectory]
    estimate: Callable[[Case], float] | None = None
    batch: Callable[[Case, dict], dict] | None = None


#: Tightest DOP853 rtol used for a case (tighter ones stall on rounding in double precision).
_RTOL_FLOOR = 1e-13


def numerical_reference(case: Case, *, rtol: float | None = None, model: str = "full") -> Trajectory:
    """Integrate the case with DOP853 (``rtol`` default ``case.rtol / 100``, at least 1e-13)."""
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
        warnings=(f"solve.rtol = {case.rtol:g} asks DOP853 for rtol {case.rtol / 100:g}, below what it reaches "
                  f"in double precision; integrated at rtol {_RTOL_FLOOR:g}",) if clamped else (),
    )


_NUMERICAL = Solver("numerical", "numerical", lambda case: None, numerical_reference)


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


def _pick(case: Case, method: str) -> tuple[Solver, str]:
    all_ = solvers()
    if method == "auto":
        reasons = []
        for s in all_:
            if s.method == "exact" and s.applies(case) is None:
                return s, f"auto: exact closed form {s.solution} applies"
        for s in all_:
            if s.estimate is None or s.applies(case) is not None:
                continue
            try:
                est = s.estimate(case)
            except (ValueError, FloatingPointError) as exc:
                reasons.append(f"{s.solution} has no error estimate here ({exc})")
                continue
            if est <= case.rtol:
                return s, (f"auto: {s.solution} error estimate {est:.2g} (relative for omega, rad for "
                           f"attitude) meets rtol {case.rtol:.2g}")
            reasons.append(f"{s.solution} error estimate {est:.2g} (relative for omega, rad for attitude) "
                           f"exceeds rtol {case.rtol:.2g}")
        why = "; ".join(reasons) if reasons else "no closed form applies"
        return _NUMERICAL, f"auto: numerical integration ({why})"
    if method not in METHODS:
        raise MethodError(f"solve.method: unknown method {method!r}; must be one of {', '.join(METHODS)}")
    candidates = [s for s in all_ if s.method == method]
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
        ``first-order-simplified``, ``zero-order`` or ``numerical``.
    verify : bool
        Re-check the result against the numerical reference at a few sample
        times and record the measured differences in ``extra["verify"]``
        (``{"skipped": reason}`` and a warning where integration is refused,
        e.g. past :data:`rigidspin.numerical.MAX_REVOLUTIONS`).

    Raises
    ------
    MethodError
        If the method does not apply; the message lists those that do.
    """
    method = case.method if method is None else method
    solver, reason = _pick(case, method)
    traj = solver.run(case)
    traj = replace(traj, reason=reason, case_name=case.name)
    if case.force_body is None and np.any(case.v0 != 0):
        traj = replace(traj, warnings=(*traj.warnings, "initial.velocity is given but there is no [force]: the "
                                       "velocity stays at its initial value and is not in the result"))
    if verify:
        try:
            check: dict = verify_against_numerical(case, traj)
        except ValueError as exc:  # e.g. a horizon too long to integrate: the result stands, unverified
            check = {"skipped": str(exc)}
            traj = replace(traj, warnings=(*traj.warnings, f"not verified against numerical integration: {exc}"))
        traj = replace(traj, extra={**traj.extra, "verify": check})
    return traj


def verify_against_numerical(case: Case, traj: Trajectory, samples: int = 5) -> dict[str, float]:
    """Max differences of ``traj`` to the numerical reference at ``samples`` output times.

    Returns a dict with ``omega`` (rad/s), ``attitude`` (rad), ``velocity``
    (m/s, with a force) and ``times`` (the sample times).
    """
    n = len(traj)
    idx = np.unique(np.linspace(0, n - 1, min(samples, n)).round().astype(int))
    sub = case.replace(t=case.t[idx])
    ref = numerical_reference(sub)
    mine = Trajectory(
        t=traj.t[idx],
        omega=traj.omega[idx],
        R_NB=traj.R_NB[idx],
        velocity=None if traj.velocity is None else traj.velocity[idx],
    )
    out: dict[str, float | list[float]] = dict(mine.difference(ref).max())
    out["times"] = sub.t.tolist()
    return out  # type: ignore[return-value]
