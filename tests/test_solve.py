"""solve(): the front door, method refusal, Trajectory output."""

import dataclasses
import json

import numpy as np
import pytest

import rigidspin
from rigidspin import MethodError, solve
from rigidspin.case import CaseError


def test_numerical_trajectory_fields():
    c = rigidspin.example("galileo-spinup")
    tr = solve(c, "numerical")
    assert tr.t.shape == (223,) and tr.omega.shape == (223, 3)
    assert tr.R_NB.shape == (223, 3, 3) and tr.quaternion.shape == (223, 4)
    assert tr.velocity.shape == (223, 3)
    assert tr.exact is False and tr.solution == "numerical"
    # .rotation is the same attitude as R_NB and as the scalar-last quaternion
    assert np.allclose(tr.rotation.as_matrix(), tr.R_NB, atol=1e-15)
    # one is made from the other (issue 12: they differed in sign on 54 of 223 rows), continuous in time
    assert np.max(np.abs(tr.rotation.as_quat() - tr.quaternion)) < 1e-15
    assert np.all(np.sum(tr.quaternion[1:] * tr.quaternion[:-1], axis=1) > 0) and tr.quaternion[0, 3] >= 0
    d = json.loads(tr.to_json())
    assert d["case"] == "galileo-spinup" and len(d["velocity"]) == 223


def test_method_that_does_not_apply_lists_those_that_do():
    c = rigidspin.Case(inertia=[3.0, 2.0, 4.0], omega0=[0.1, 0.2, 0.3], t=[0.0, 1.0],
                       torque_body=[0.1, 0.2, 0.3])
    with pytest.raises(MethodError) as exc:
        solve(c, "exact")
    msg = str(exc.value)
    assert msg.startswith("solve.method: 'exact' does not apply to this case")
    assert "methods that apply: auto" in msg and "numerical" in msg


def test_verify_records_measured_difference_and_the_references_own_error():
    c = rigidspin.example("romano-theorem4")
    tr = solve(c, "exact", verify=True)
    v = tr.extra["verify"]
    assert len(v["times"]) == 5 and v["times"][-1] == c.t[-1]
    assert v["omega"] < 1e-10 and v["attitude"] < 1e-9
    # the reference is DOP853 at 1e-13 whatever the case's rtol, and says how far it is itself from 1e-12
    assert v["reference_rtol"] == 1e-13
    assert 0 < v["reference_error"]["attitude"] < 1e-8


def test_verify_reference_does_not_follow_a_loose_case_rtol():
    # issue 12 item 2: at case rtol 1e-3 the old reference ran at 1e-5 and reported its own error
    c = rigidspin.example("romano-theorem4").replace(rtol=1e-3)
    v = solve(c, "exact", verify=True).extra["verify"]
    assert v["reference_rtol"] == 1e-13 and v["attitude"] < 1e-9


def test_verify_refuses_to_check_an_integration_against_itself():
    c = rigidspin.example("romano-theorem4")
    tr = solve(c, "numerical", verify=True)
    assert "not independent" in tr.extra["verify"]["skipped"]
    assert any("not verified" in w for w in tr.warnings)
    # a loose integration is checked against the tight one
    loose = solve(c.replace(rtol=1e-4), "numerical", verify=True).extra["verify"]
    assert loose["reference_rtol"] == 1e-13 and loose["attitude"] > 0


def test_numerical_result_carries_a_two_tolerance_error_estimate():
    c = rigidspin.example("romano-theorem4")
    tr = solve(c.replace(rtol=1e-6), "numerical")
    ex = solve(c, "exact")
    true = tr.difference(ex)
    est = tr.error_bound
    assert set(est) == {"omega", "attitude"} and "estimate" in tr.extra["error_bound_kind"]["attitude"]
    # the estimate (running max of the distance to the 10x looser run) is above the running max of the
    # true error of the returned, tighter run
    assert np.all(np.maximum.accumulate(true.attitude) <= est["attitude"] + 1e-14)
    assert np.all(np.maximum.accumulate(true.omega) <= est["omega"] + 1e-15)
    assert np.max(true.attitude) < 1e-6


def test_difference_requires_same_times():
    c = rigidspin.example("romano-theorem4")
    a = solve(c, "numerical")
    b = solve(c.replace(t=c.t[:-1]), "numerical")
    with pytest.raises(ValueError, match="different output times"):
        a.difference(b)


def test_repeated_output_times():
    c = rigidspin.Case(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33],
                       torque_body=[-1.0, 1.0, 13.5], t=[0.0, 5.0, 5.0, 10.0])
    tr = solve(c, "numerical")
    assert np.array_equal(tr.omega[1], tr.omega[2]) and np.array_equal(tr.R_NB[1], tr.R_NB[2])


def test_json_is_standard_even_with_overflowing_bound():
    # A bound that overflowed (inf) or is unknown (nan) becomes null, not Infinity/NaN (RFC 8259).
    tr = solve(rigidspin.example("romano-theorem4"), "exact")
    tr = dataclasses.replace(tr, error_bound={"omega": np.where(tr.t > 100, np.inf, np.nan)})
    d = json.loads(tr.to_json(), parse_constant=lambda name: pytest.fail(f"non-standard JSON {name}"))
    assert set(d["error_bound"]["omega"]) == {None}
    c = rigidspin.example("tsiotras-longuski")
    assert "omega" not in solve(c, "first-order-simplified").error_bound  # no bound: omitted


def test_spinup_methods_listed_only_where_they_run():
    base = dict(inertia=[3500.0, 1000.0, 4200.0], t=np.linspace(0, 10, 11))
    # no axial torque: Beck & Longuski's lambda = I3/M3 is undefined
    c = rigidspin.Case(omega0=[0.01, 0.0, 0.3], torque_body=[0.1, 0.2, 0.0], **base)
    assert rigidspin.applicable_methods(c) == ["auto", "numerical"]
    assert solve(c).method == "numerical"
    # omega_3 crosses zero within the span: zero order only
    c = rigidspin.Case(omega0=[0.01, 0.0, 0.01], torque_body=[0.1, 0.2, -13.5], **base)
    assert rigidspin.applicable_methods(c) == ["auto", "zero-order", "numerical"]
    for m in rigidspin.applicable_methods(c):
        assert np.all(np.isfinite(solve(c, m).omega))


def test_nearly_axisymmetric_body_is_not_labelled_exact():
    c = rigidspin.Case(inertia=[2.0 * (1 + 4e-13), 2.0, 2.0 * (1 - 4e-13)], omega0=[0.05, -0.04, 0.3],
                       torque_body=[0.01, 0.0, -0.02], t=[0.0, 1.0])
    assert "exact" not in rigidspin.applicable_methods(c)
    assert solve(c).method != "exact"


def test_spinup_refuses_unresolvable_phase_and_says_what_it_did_not_estimate():
    galileo = rigidspin.example("galileo-spinup")
    with pytest.raises(ValueError, match=r"phase angle phi_z = 1.61e\+21 rad exceeds 2\*\*52"):
        rigidspin.solve(galileo.replace(t=[0.0, 1e12]), "zero-order")
    from rigidspin.batch import solve_batch

    b = solve_batch(galileo, "zero-order", omega0=np.tile(galileo.omega0, (2, 1)), t=[3e9])
    assert not b.ok.any() and "phi_z exceeds 2**52 rad" in b.errors[1] and np.isnan(b.omega).all()
    # far beyond its grid, where the collocation that takes over does not hold (|phi| past 0.1 rad with a force),
    # the velocity error estimate is null, and the summary says so instead of "nan"
    big = galileo.replace(torque_body=[-12.53, -14.94, 13.5])
    tr = rigidspin.solve(big.replace(t=[0.0, 1e4]), "zero-order")
    assert np.isnan(tr.error_bound["velocity"][1]) and np.isfinite(tr.error_bound["attitude"][1])
    lines = {x.split(":")[0]: x for x in tr.summary().splitlines()}
    assert "max 0 m/s for t <= 0 s (not computed beyond)" in lines["error estimate on velocity"]
    tr = rigidspin.solve(big.replace(t=[1e4]), "zero-order")
    assert "error estimate on velocity: not computed (estimate" in tr.summary()


def test_initial_velocity_without_force_is_flagged():
    c = rigidspin.example("romano-theorem5")
    assert not any("initial.velocity" in w for w in rigidspin.solve(c).warnings)
    tr = rigidspin.solve(c.replace(v0=[1.0, 2.0, 3.0]))
    assert tr.velocity is None  # CASES.md: velocity only with [force]
    assert any(w.startswith("initial.velocity is given but there is no [force]") for w in tr.warnings)


def test_table_units_and_what_the_angle_is():
    tr = rigidspin.solve(rigidspin.example("romano-theorem5").replace(t=[5.0, 6.0]))
    lines = tr.to_table().splitlines()
    assert lines[0].split() == ["t", "[s]", "w1", "[rad/s]", "w2", "[rad/s]", "w3", "[rad/s]", "angle", "[rad]"]
    assert float(lines[1].split()[-1]) == 0.0  # measured from the first row, which the footnote says
    assert lines[-1].startswith("w: body rate omega; angle: rotation of R_NB from its value at t = 5 s")


def test_verify_skipped_where_integration_is_refused():
    c = rigidspin.example("romano-theorem2").replace(t=[0.0, 1e7])
    tr = rigidspin.solve(c, verify=True)  # the exact result stands; integrating 1e7 s is refused
    assert tr.exact and tr.extra["verify"]["skipped"].startswith("time (the last output time): ")
    assert tr.warnings[-1].startswith("not verified against numerical integration: time (the last output time): "
                                      "integrating 1e+07 s")
    assert json.loads(tr.to_json())["verify"]["skipped"] == tr.extra["verify"]["skipped"]
    ok = rigidspin.solve(rigidspin.example("romano-theorem5"), verify=True)
    assert ok.extra["verify"]["attitude"] < 1e-9 and len(ok.extra["verify"]["times"]) == 5


@pytest.mark.parametrize("inertia, omega0, t_end", [
    ([1e200, 1e200, 1e200], [1e200, 0.0, 0.0], 1.0),  # |I omega0| itself overflows
    ([1e150, 1e150, 1e150], [1e10, 0.0, 0.0], 1.0),  # |H|^2 I_max overflows (|H| = 1e160 finite)
    ([1e-10, 1.0, 1.0], [0.0, 0.0, 1e100], 1e200),  # only the angle turned |H|/I_min t overflows
])
def test_unrepresentable_motion_is_refused_naming_the_fields(inertia, omega0, t_end):
    case = rigidspin.Case(inertia=inertia, omega0=omega0, t=[0.0, t_end])
    with pytest.raises(CaseError, match=r"^initial\.omega, time \(the last output time\): the angular momentum or "
                                        r"the angle turned by t = .* overflows double precision"):
        rigidspin.solve(case)


def test_representable_extremes_are_solved():
    """Inside _check_representable's limits although the rate is huge: |H| = 1e140, |H|^2 I_max = 1e270, the angle
    turned 1e-10 rad: solved, finite."""
    case = rigidspin.Case(inertia=[1e-10, 1e-10, 1e-10], omega0=[1e150, 0.0, 0.0], t=[0.0, 1e-160])
    tr = rigidspin.solve(case)
    assert tr.solution == "romano2008.theorem1" and np.isfinite(tr.R_NB).all()
