"""Wiring of the closed forms into ``solve()``: one :class:`~rigidspin.solve.Solver` per published result.

The equations live in the family modules (``spherical``, ``axisymmetric``,
``spinup``, ``thrusting``); this module only maps a :class:`~rigidspin.case.Case`
onto their arguments, says when each applies, and packs a
:class:`~rigidspin.trajectory.Trajectory` with the result's metadata.
"""

from __future__ import annotations

from ..case import Case
from ..solve import Solver
from ..trajectory import Trajectory
from . import axisymmetric, spherical

__all__ = ["SOLVERS"]

#: Relative tolerance of the equalities that select a closed form (I1 = I2, ...).
MATCH_RTOL = 1e-12

_NO_VELOCITY = (
    "Romano's solutions give omega and attitude only, and this case has a [force] "
    "(use zero-order or numerical for the velocity)"
)


def _romano_kind(case: Case) -> str | None:
    return axisymmetric.classify(case.inertia, case.torque_body, case.torque_rotating, case.omega0, MATCH_RTOL)


def _romano_applies(kind: str):
    def applies(case: Case) -> str | None:
        if case.force_body is not None:
            return _NO_VELOCITY
        got = _romano_kind(case)
        if got == kind:
            return None
        if got is not None:
            return f"romano2008.{got} applies, not {kind}"
        return axisymmetric.why_not(case.inertia, case.torque_body, case.torque_rotating, case.omega0, MATCH_RTOL)

    return applies


def _pack(case: Case, solution: str, omega, R_NB) -> Trajectory:
    return Trajectory(
        t=case.t,
        omega=omega,
        R_NB=R_NB,
        method="exact",
        solution=solution,
        exact_parts=("omega", "attitude"),
        case_name=case.name,
    )


def _run_sphere(case: Case) -> Trajectory:
    I = float(case.inertia.mean())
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
    m, _rate, phase = case.torque_rotating  # the rate was matched by classify()
    omega, R = axisymmetric.theorem3(case.t, I, I3, m, phase, case.omega0, case.R0)
    return _pack(case, "romano2008.theorem3", omega, R)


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
    Solver("exact", "romano2008.theorem1", _romano_applies("sphere"), _run_sphere),
    Solver("exact", "romano2008.theorem2", _romano_applies("theorem2"), _run_theorem2),
    Solver("exact", "romano2008.theorem3", _romano_applies("theorem3"), _run_theorem3),
    Solver("exact", "romano2008.theorem4", _romano_applies("theorem4"), _run_theorem4),
    Solver("exact", "romano2008.theorem5", _romano_applies("theorem5"), _run_theorem5),
]
