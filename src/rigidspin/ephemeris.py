"""A solved case as a function of time: the attitude, rate and spin acceleration at any time of its span.

What the adapters need (:mod:`rigidspin.orekit`'s attitude provider, the SPICE CK writer's adaptive
sampling): a case's motion at times nobody listed in advance. :func:`ephemeris` solves the case once, as
:func:`rigidspin.solve` would, to fix which solution each phase uses (``auto``'s choice, made for the case's
whole horizon, is then pinned: an evaluation at one time uses the same published solution as the solve of the
case), and for a timeline the state at each segment boundary. :meth:`Ephemeris.at` then evaluates that
solution at any times in ``[0, span]``: a closed form directly at those times; a phase whose chosen method
is integration is integrated once over the whole phase at DOP853 rtol :data:`NUMERICAL_RTOL` (tighter than
the solve may have) and evaluated from DOP853's dense output, so that it is one function of time (a run to
each asked time would end its last step there) that agrees with the solve within the solve's own error.

The span is the case's last output time: ``auto`` chose and assessed its
solution for that horizon, so a time past it (or before 0) is refused, never extrapolated.

The spin acceleration is Euler's equation at the solution's state,
``omega_dot = I^-1 (M(t) - omega x I omega)`` (body components, rad/s^2), with the phase's own torque at that
time (a rotating torque at its phase): the derivative of the closed form for an exact solution, the full
equations' derivative at the approximate state for a spin-up approximation.

Example::

    from rigidspin import example
    from rigidspin.ephemeris import ephemeris
    e = ephemeris(example("galileo-timeline"))
    s = e.at([10.0, 300.0])           # s.t, s.R_NB, s.omega, s.omega_dot
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .case import Case, CaseError
from .trajectory import Trajectory

__all__ = ["Ephemeris", "State", "ephemeris", "NUMERICAL_RTOL"]

#: DOP853 tolerance of a phase that is integrated (``numerical``) when it is evaluated at asked times.
NUMERICAL_RTOL = 1e-12


class State(NamedTuple):
    """The motion at the asked times (in the order asked): ``R_NB`` (N, 3, 3) body to inertial, ``omega``
    (N, 3) rad/s and ``omega_dot`` (N, 3) rad/s^2 in body components."""

    t: NDArray[np.float64]
    R_NB: NDArray[np.float64]
    omega: NDArray[np.float64]
    omega_dot: NDArray[np.float64]


def _torque(torque_body, torque_rotating, t: NDArray) -> NDArray:
    """Body torque at local times ``t`` (N, 3), N m."""
    if torque_body is not None:
        return np.broadcast_to(np.asarray(torque_body, dtype=float), (t.size, 3))
    if torque_rotating is not None:
        m, rate, ph = torque_rotating
        a = rate * t + ph
        return np.stack([m * np.cos(a), m * np.sin(a), np.zeros_like(a)], axis=1)
    return np.zeros((t.size, 3))


@dataclass(frozen=True, eq=False)
class _Phase:
    start: float
    end: float
    case: Case  # the phase as a single-phase case from its start state (its t: the phase's end)
    method: str
    solution: str


class Ephemeris:
    """A solved case, evaluated at any times of ``[0, span]`` (module docstring). Build with :func:`ephemeris`.

    Attributes
    ----------
    case : Case
    span : float
        The last time that may be asked, s.
    trajectory : Trajectory
        The solve of the case at its own output times (its error figures are the case's); pass
        ``trajectory=`` (``rigidspin.solve(case, method)``'s result) where it is already solved.
    phases : list of (start, end, method, solution)
        One per segment (one for a single-phase case).
    """

    def __init__(self, case: Case, method: str | None = None, *, trajectory: Trajectory | None = None):
        from .solve import solve

        self.case = case
        tr = solve(case, method) if trajectory is None else trajectory  # (a caller that has solved it already)
        self.trajectory: Trajectory = tr
        self.span = float(case.t[-1])
        # an integrated phase is integrated once, over the whole phase, at NUMERICAL_RTOL, and evaluated from
        # DOP853's dense output: one function of time (a run to each asked time would end its last step
        # there, and the solve's own tolerance tightening depends on the times asked)
        self._dense: dict[int, object] = {}
        if case.segments is None:
            pinned = case.replace(t=np.array([self.span]), method=tr.method)
            self._phases = [_Phase(0.0, self.span, pinned, tr.method, tr.solution)]
            if tr.method == "numerical":
                self._dense[0] = _dense_run(self._phases[0])
        else:
            self._phases = self._timeline_phases(case, tr)

    def _timeline_phases(self, case: Case, tr: Trajectory) -> list[_Phase]:
        """The solved segments with their methods pinned, each from the end state of the one before as this
        ephemeris evaluates it (so the motion is continuous at every boundary; for closed forms that is the
        solve's own boundary state, for an integrated segment its dense run's end, which differs from the
        solve's by the solve's integration error)."""
        from .solve import _solve_phase
        from .timeline import segment_case

        records = tr.extra["segments"]
        n = len(records)  # the segments that start after the last output time are not solved (nor asked)
        b = case.boundaries
        pinned = case.replace(segments=tuple(replace(sg, method=r["method"]) for sg, r in zip(
            case.segments[:n], records, strict=True)), t=b[:n])
        phases = []
        w, R, v = case.omega0, case.R0, case.v0  # (the first segment takes euler312_0 where the case gives it)
        for k, rec in enumerate(records):
            d = float(b[k + 1] - b[k])
            sub = segment_case(pinned, k, w, R, v, np.array([d]), rec["method"])
            ph = _Phase(float(b[k]), float(b[k + 1]), sub, rec["method"], rec["solution"])
            phases.append(ph)
            if rec["method"] == "numerical":
                self._dense[k] = _dense_run(ph)
            if k == n - 1:
                break
            if k in self._dense:
                (R,), (w,), vv = _from_dense(self._dense[k], sub, np.array([d]), velocity=True)
                v = vv[0] if vv is not None else v
            else:
                end = _solve_phase(sub, rec["method"], angles=False)
                w, R = end.omega[-1], end.R_NB[-1]
                v = end.velocity[-1] if end.velocity is not None else v
        return phases

    @property
    def phases(self) -> list[tuple[float, float, str, str]]:
        return [(p.start, p.end, p.method, p.solution) for p in self._phases]

    @property
    def solution(self) -> str:
        return self.trajectory.solution

    def check_times(self, t: ArrayLike, what: str = "t") -> NDArray[np.float64]:
        """``t`` as a float array, refused (CaseError naming ``what``) when not finite or outside ``[0, span]``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not np.all(np.isfinite(t)):
            raise CaseError(f"{what}: times must be finite")
        if t.size and (t.min() < 0 or t.max() > self.span):
            bad = t.min() if t.min() < 0 else t.max()
            raise CaseError(f"{what}: {bad:.17g} s is outside the solved span 0 .. {self.span:.17g} s of case "
                            f"{self.case.name!r} (a longer time.stop solves a longer span; nothing is extrapolated)")
        return t

    def at(self, t: ArrayLike) -> State:
        """The motion at times ``t`` (s from the case's t = 0, any order, inside ``[0, span]``)."""
        from .analytic.registry import motion_only
        from .solve import _solve_phase

        t = self.check_times(t)
        R = np.empty((t.size, 3, 3))
        w = np.empty((t.size, 3))
        wd = np.empty((t.size, 3))
        I = np.asarray(self.case.inertia, dtype=float)
        n = len(self._phases)
        k_of = np.clip(np.searchsorted([p.end for p in self._phases], t, side="left"), 0, n - 1)
        for k in np.unique(k_of):
            p = self._phases[k]
            sel = np.flatnonzero(k_of == k)
            local = np.clip(t[sel] - p.start, 0.0, p.end - p.start)
            order = np.argsort(local, kind="stable")
            idx = sel[order]
            if k in self._dense:
                R[idx], w[idx] = _from_dense(self._dense[k], p.case, local[order])
            else:  # the motion alone: this date's error estimates would be thrown away (registry.motion_only)
                with motion_only():
                    tr = _solve_phase(p.case.replace(t=local[order]), p.method, angles=False)
                R[idx], w[idx] = tr.R_NB, tr.omega
            M = _torque(p.case.torque_body, p.case.torque_rotating, local[order])
            wd[idx] = (M - np.cross(w[idx], w[idx] * I)) / I
        return State(t, R, w, wd)


def _dense_run(p: _Phase):
    """DOP853's dense output of an integrated phase, over the whole phase at :data:`NUMERICAL_RTOL`."""
    from .numerical import propagate

    c = p.case
    return propagate(np.array([p.end - p.start]), c.inertia, c.omega0, torque=c.torque_body,
                     torque_rotating=c.torque_rotating, R0=c.R0, force=c.force_body, mass=c.mass, v0=c.v0,
                     rtol=NUMERICAL_RTOL, dense=True).dense


def _from_dense(sol, case: Case, t: NDArray, velocity: bool = False):
    """``(R_NB, omega)`` (and with ``velocity``, the velocity or None) of a dense run at local times ``t``."""
    from .rotations import dcm_from_quaternion

    if sol is None:  # a phase of zero duration: its start state
        out = (np.broadcast_to(case.R0, (t.size, 3, 3)).copy(), np.broadcast_to(case.omega0, (t.size, 3)).copy())
        v = np.broadcast_to(case.v0, (t.size, 3)).copy() if case.force_body is not None else None
    else:
        y = np.asarray(sol(t)).reshape(-1, t.size).T
        q = y[:, 3:7] / np.linalg.norm(y[:, 3:7], axis=1, keepdims=True)
        out = (dcm_from_quaternion(q), y[:, 0:3])
        v = y[:, 7:10] if case.force_body is not None else None
    return (*out, v) if velocity else out


def ephemeris(case: Case, method: str | None = None) -> Ephemeris:
    """Solve ``case`` (as :func:`rigidspin.solve` with ``method``) and return its :class:`Ephemeris`."""
    return Ephemeris(case, method)
