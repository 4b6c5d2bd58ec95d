"""The reference suite (rigidspin.reference): every problem's exact trajectory held to tight integration.

Reference: ``numerical.propagate`` (DOP853, full Euler equations + quaternion kinematics, rtol 1e-13).
Short problems are compared over their whole span; long horizons (1e4-1e6 revolutions) over a window at
the start and a window restarted from the exact state at the end of the span, plus the flow property
(solve to t1, restart from R(t1), omega(t1)). Each problem's stated accuracy (suite.toml) must hold, and
must not be looser than 30x what is measured (so that the figures stay what the tests measure).
Torque-free problems near the separatrix (check "taylor") are compared over their whole span with the
long-double Taylor-series integrator of tests/analytic/test_torque_free.py (DOP853 at rtol 1e-13 errs by
~2e-10 rad at mc = 1e-5 and ~7e-8 rad at mc = 5e-8 there: it would measure itself).
Attitude errors are rotation angles in rad; omega errors relative to max |omega| over the compared times.
"""

from __future__ import annotations

import importlib.util
import re
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from rigidspin import reference
from rigidspin.case import Case, CaseError
from rigidspin.numerical import propagate
from rigidspin.rotations import rotation_angle_between

RTOL = 1e-13
#: A stated accuracy may be at most this much looser than the measured one (with a floor of 1 ulp).
HONESTY = 30.0
PROBLEMS = reference.problems()
SHORT = [p for p in PROBLEMS if p.check in ("dop853", "taylor")]
LONG = [p for p in PROBLEMS if p.check == "window"]


def _dop853(case: Case, t, *, t_start: float = 0.0, R0=None, omega0=None):
    """DOP853 of the case's full equations from t_start (state R0, omega0 there) to the times t."""
    tr = case.torque_rotating
    if tr is not None:  # the rotating torque's phase at t_start: M_B(t) = m [cos(rate t + phase), ...]
        tr = (tr[0], tr[1], tr[2] + tr[1] * t_start)
    return propagate(np.asarray(t) - t_start, case.inertia, case.omega0 if omega0 is None else omega0,
                     torque=case.torque_body, torque_rotating=tr, R0=case.R0 if R0 is None else R0, rtol=RTOL)


@cache
def _taylor_module():
    """tests/analytic/test_torque_free.py, for its independent long-double Taylor integrator."""
    path = Path(__file__).parent / "analytic" / "test_torque_free.py"
    spec = importlib.util.spec_from_file_location("_reference_taylor", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _taylor(case: Case, t):
    """Long-double Taylor-series integration (order 28) of the torque-free full equations to the times t."""
    assert case.torque_body is None and case.torque_rotating is None
    w, R = _taylor_module().taylor_reference(np.asarray(t), case.inertia, case.omega0, case.R0)
    return type("Ref", (), {"omega": w, "R_NB": R})


def _errors(exact, ref):
    att = float(rotation_angle_between(exact.R_NB, ref.R_NB).max())
    scale = float(np.linalg.norm(ref.omega, axis=1).max())
    om = float(np.abs(exact.omega - ref.omega).max()) / scale
    return att, om


def measure(p) -> tuple[float, float]:
    """Largest attitude (rad) and relative omega error of the problem's exact solution, as the suite states it."""
    if p.check == "dop853":
        return _errors(p.exact(), _dop853(p.case, p.case.t))
    if p.check == "taylor":
        return _errors(p.exact(), _taylor(p.case, p.case.t))
    lo, hi = p.span
    w = p.window
    t_a = np.linspace(lo, lo + w, 301)
    first = _errors(p.exact(t_a), _dop853(p.case, t_a))
    t_b = np.linspace(hi - w, hi, 301)
    ex = p.exact(t_b)
    # restart DOP853 from the exact state at the start of the last window
    last = _errors(ex, _dop853(p.case, t_b, t_start=t_b[0], R0=ex.R_NB[0], omega0=ex.omega[0]))
    flow = flow_error(p)
    return max(first[0], last[0], flow[0]), max(first[1], last[1], flow[1])


def flow_error(p) -> tuple[float, float]:
    """Solve to t1 = mid-span, restart the closed form from (R(t1), omega(t1)), compare up to the end."""
    from rigidspin import solve

    lo, hi = p.span
    t1 = 0.5 * (lo + hi)
    t = np.linspace(t1, hi, 101)
    full = p.exact(t)
    c = p.case
    tr = c.torque_rotating
    if tr is not None:
        tr = (tr[0], tr[1], tr[2] + tr[1] * t1)
    restarted = c.replace(t=t - t1, R0=full.R_NB[0], omega0=full.omega[0], torque_rotating=tr, euler312_0=None)
    again = solve(restarted, "exact")
    return _errors(again, full)


def test_suite_shape():
    ids = reference.ids()
    assert 15 <= len(ids) <= 25
    assert len(set(ids)) == len(ids)
    assert all(re.fullmatch(r"RS(-[A-Z0-9]+)+", i) for i in ids)
    assert re.fullmatch(r"\d+\.\d+", reference.SUITE_VERSION)
    for p in PROBLEMS:
        assert p.case.name == p.id and p.description and "\n" not in p.description
        assert reference.get(p.id) is p.case
        assert p.accuracy_attitude > 0 and p.accuracy_omega > 0


def test_covers_every_exact_family():
    sols = {p.solution for p in PROBLEMS}
    assert {"romano2008.theorem1", "romano2008.theorem2", "romano2008.theorem3", "romano2008.theorem4",
            "romano2008.theorem5"} <= sols
    # oblate and prolate for Theorems 2-5; axial torque along and against the spin for Theorem 2
    for thm in ("theorem2", "theorem3", "theorem4", "theorem5"):
        shapes = {"oblate" if p.case.inertia[2] > p.case.inertia[0] else "prolate"
                  for p in PROBLEMS if p.solution == f"romano2008.{thm}"}
        assert shapes == {"oblate", "prolate"}, thm
    signs = {np.sign(p.case.torque_body[2] * p.case.omega0[2]) for p in PROBLEMS if p.solution.endswith("theorem2")}
    assert signs == {-1.0, 1.0}
    # the sphere with a non-trivial R0 and a torque oblique to omega0
    sph = reference.get("RS-SPHERE-OBLIQUE")
    assert rotation_angle_between(sph.R0, np.eye(3)) > 0.5
    M, w = sph.torque_body, sph.omega0
    assert abs(M @ w) / (np.linalg.norm(M) * np.linalg.norm(w)) < 0.9


def test_covers_the_euler_poinsot_regimes():
    from rigidspin.analytic.torque_free import invariants

    ep = {p.id: p for p in PROBLEMS if p.solution == "euler_poinsot.jacobi"}
    assert set(ep) == {"RS-EP-NEAR-MINOR", "RS-EP-NEAR-MAJOR", "RS-EP-NEAR-SEPARATRIX", "RS-EP-INTERMEDIATE-FLIP",
                       "RS-EP-TESTPROBLEM7", "RS-EP-LONG"}
    inv = {i: invariants(p.case.inertia, p.case.omega0) for i, p in ep.items()}
    assert inv["RS-EP-NEAR-MINOR"]["regime"] == "minor" and inv["RS-EP-NEAR-MAJOR"]["regime"] == "major"
    assert inv["RS-EP-TESTPROBLEM7"]["regime"] == "major"
    assert np.array_equal(ep["RS-EP-LONG"].case.omega0, ep["RS-EP-NEAR-MINOR"].case.omega0)
    for i in ("RS-EP-NEAR-SEPARATRIX", "RS-EP-INTERMEDIATE-FLIP"):
        assert inv[i]["mc"] < 1e-4 and ep[i].check == "taylor"
        # at least three flips: the intermediate-axis rate changes sign, span >= 1.5 omega periods
        p = ep[i]
        assert p.span[1] >= 1.5 * inv[i]["period"]
        b = p.exact().omega[:, int(np.argsort(p.case.inertia)[1])]
        assert np.count_nonzero(np.diff(np.sign(b)) != 0) >= 3
    # the flip problem is the shipped example, unchanged
    from rigidspin import example

    ex = example("dzhanibekov-flip")
    flip = ep["RS-EP-INTERMEDIATE-FLIP"].case
    assert np.array_equal(ex.inertia, flip.inertia) and np.array_equal(ex.omega0, flip.omega0)
    assert np.array_equal(ex.t, flip.t) and np.array_equal(ex.R0, flip.R0)


def _revolutions(p) -> float:
    t = np.linspace(*p.span, 20001)
    w = np.linalg.norm(p.exact(t).omega, axis=1)
    return float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t)) / (2 * np.pi))


def test_long_horizons_span_1e4_to_1e6_revolutions():
    revs = sorted(_revolutions(p) for p in LONG)
    assert revs[0] >= 1e4 * 0.99 and revs[-1] >= 1e6 * 0.99 and revs[-1] <= 1.1e6


def test_unknown_id_lists_the_known_ones():
    with pytest.raises(CaseError, match="unknown id 'RS-NOPE'.*RS-THM5-OBLATE"):
        reference.problem("RS-NOPE")
    with pytest.raises(CaseError, match="known ids"):
        reference.get("thm2")


@pytest.mark.parametrize("p", PROBLEMS, ids=lambda p: p.id)
def test_solved_by_the_stated_closed_form(p):
    assert p.exact(p.case.t[:3]).solution == p.solution


def _one_per_solution(problems):
    """Every problem, those after the first of each solution behind the slow marker (make sweep runs them all)."""
    seen: set[str] = set()
    out = []
    for p in problems:
        out.append(p if p.solution not in seen else pytest.param(p, marks=pytest.mark.slow, id=p.id))
        seen.add(p.solution)
    return out


@pytest.mark.parametrize("p", _one_per_solution(PROBLEMS), ids=lambda p: p.id)
def test_stated_accuracy_holds_and_is_what_is_measured(p):
    att, om = measure(p)
    assert att <= p.accuracy_attitude, f"attitude error {att:.3g} rad > stated {p.accuracy_attitude:g}"
    assert om <= p.accuracy_omega, f"omega error {om:.3g} > stated {p.accuracy_omega:g}"
    assert p.accuracy_attitude <= HONESTY * max(att, 1e-16), f"stated {p.accuracy_attitude:g} vs measured {att:.3g}"
    assert p.accuracy_omega <= HONESTY * max(om, 1e-16), f"stated {p.accuracy_omega:g} vs measured {om:.3g}"


@pytest.mark.parametrize("p", LONG, ids=lambda p: p.id)
def test_flow_property_over_the_long_horizon(p):
    att, om = flow_error(p)
    assert att <= p.accuracy_attitude and om <= p.accuracy_omega, (att, om)


@pytest.mark.slow
def test_long_horizon_against_full_integration():
    """The 1e4-revolution problem against DOP853 over its whole span (minutes)."""
    p = reference.problem("RS-THM2-OBLATE-LONG")
    t = np.linspace(*p.span, 2001)
    ref = _dop853(p.case, t)
    att, om = _errors(p.exact(t), ref)
    # DOP853's own error grows over 1e4 revolutions and dominates here: measure it (distance to a 10x looser
    # run, an upper estimate of the tighter run's error) and hold the closed form to it plus its stated figure
    loose = propagate(t, p.case.inertia, p.case.omega0, torque=p.case.torque_body, R0=p.case.R0, rtol=10 * RTOL)
    att_ref, om_ref = _errors(loose, ref)
    assert att <= p.accuracy_attitude + att_ref and om <= p.accuracy_omega + om_ref, (att, om, att_ref, om_ref)


def test_problem_metadata_is_complete():
    m = reference.problem("RS-THM3-PROLATE-LONG").metadata()
    for k in ("rigidspin_version", "suite_version", "reference", "description", "solution", "accuracy",
              "conventions", "case"):
        assert k in m
    again = Case.from_dict(m["case"])
    assert np.array_equal(again.t, reference.get("RS-THM3-PROLATE-LONG").t)
    assert np.allclose(again.R0, reference.get("RS-THM3-PROLATE-LONG").R0, atol=0, rtol=0)
