"""rigidspin.ephemeris: a solved case as one function of time (the adapters' evaluator)."""

from __future__ import annotations

import numpy as np
import pytest

from rigidspin import CaseError, example, solve
from rigidspin.ephemeris import ephemeris
from rigidspin.rotations import rotation_angle_between
from rigidspin.timeline import numerical_timeline


@pytest.mark.parametrize("name", ["romano-theorem4", "galileo-timeline"])
def test_one_function_of_time_within_the_solves_error(name):
    case = example(name)
    e = ephemeris(case)
    t = np.sort(np.random.default_rng(3).uniform(0.0, e.span, 40))
    a = e.at(t)
    # the same times asked alone, in another order, and among others: the same numbers (one function of time)
    b = e.at(t[::-1])
    c = e.at(np.concatenate([t[::2], np.linspace(0.0, e.span, 7)]))
    assert np.array_equal(a.R_NB, b.R_NB[::-1]) and np.array_equal(a.omega, b.omega[::-1])
    assert np.array_equal(a.R_NB[::2], c.R_NB[:20]) and np.array_equal(a.omega[::2], c.omega[:20])
    # against the solve at those times: the same published solution, within its own stated error (0 for closed
    # forms; an integrated phase differs by the solve's integration error)
    tr = solve(case.replace(t=t))
    bound = tr.error_bound.get("attitude", np.zeros(t.size))  # (none for an exact solution)
    assert np.all(rotation_angle_between(a.R_NB, tr.R_NB) <= bound + 1e-12)
    # and against an independent DOP853 of the full equations, segment by segment: within the stated figures
    ref = numerical_timeline(case.replace(t=t), 1e-13) if case.segments else solve(case.replace(t=t), "numerical")
    assert np.all(rotation_angle_between(a.R_NB, ref.R_NB) <= bound + 1e-9)
    # the spin acceleration is Euler's equation at the state
    I = case.inertia
    M = case.torque_at_zero if not case.segments else None
    if M is not None:
        want = (M - np.cross(a.omega, a.omega * I)) / I
        assert np.abs(a.omega_dot - want).max() <= 1e-15 * np.abs(want).max()


def test_outside_the_span_is_refused():
    e = ephemeris(example("romano-theorem2"))
    with pytest.raises(CaseError, match=r"^t: -1 s is outside the solved span 0 \.\. "):
        e.at([0.0, -1.0])
    with pytest.raises(CaseError, match=r"outside the solved span"):
        e.at(e.span * (1 + 1e-12) + 1e-9)
    with pytest.raises(CaseError, match=r"^t: times must be finite"):
        e.at([np.nan])
