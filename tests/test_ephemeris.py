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


def test_dates_of_a_zero_order_case_skip_the_error_estimates():
    """An Ephemeris takes the motion alone (registry.motion_only): a Galileo date is the solve's motion at that
    time, bit for bit, without the error estimates' grid over [0, t] (NaN inside the block, computed outside it)."""
    from rigidspin.analytic import registry, thrusting

    case = example("galileo-spinup")
    t = np.array([3.0, 150.0, 222.0])
    full = solve(case.replace(t=t), "zero-order")
    with registry.motion_only():
        bare = solve(case.replace(t=t), "zero-order")
    for part in ("omega", "R_NB", "velocity"):
        assert np.array_equal(getattr(bare, part), getattr(full, part)), part
    assert np.isnan(bare.error_bound["attitude"]).all() and np.isnan(bare.error_bound["velocity"]).all()
    assert np.isfinite(full.error_bound["attitude"]).all() and np.isfinite(full.error_bound["velocity"]).all()
    # the block ends with its exception too
    with pytest.raises(RuntimeError), registry.motion_only():
        raise RuntimeError
    assert np.isfinite(solve(case.replace(t=t), "zero-order").error_bound["attitude"]).all()
    # the ephemeris' dates never ask for the estimates
    calls = []
    real = thrusting.error_estimates

    def spy(*a, **k):
        calls.append(1)
        return real(*a, **k)

    e = ephemeris(case)
    try:
        thrusting.error_estimates = spy
        got = e.at(t)
    finally:
        thrusting.error_estimates = real
    assert not calls
    assert np.array_equal(got.R_NB, full.R_NB) and np.array_equal(got.omega, full.omega)
