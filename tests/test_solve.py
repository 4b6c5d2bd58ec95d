"""solve(): the front door, method refusal, Trajectory output."""

import json

import numpy as np
import pytest

import rigidspin
from rigidspin import MethodError, solve


def test_numerical_trajectory_fields():
    c = rigidspin.example("galileo-spinup")
    tr = solve(c, "numerical")
    assert tr.t.shape == (223,) and tr.omega.shape == (223, 3)
    assert tr.R_NB.shape == (223, 3, 3) and tr.quaternion.shape == (223, 4)
    assert tr.velocity.shape == (223, 3)
    assert tr.exact is False and tr.solution == "numerical"
    # .rotation is the same attitude as R_NB and as the scalar-last quaternion
    assert np.allclose(tr.rotation.as_matrix(), tr.R_NB, atol=1e-15)
    assert np.allclose(tr.rotation.as_quat(canonical=True), tr.quaternion, atol=1e-15)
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


def test_verify_records_measured_difference():
    c = rigidspin.example("romano-theorem4")
    tr = solve(c, "numerical", verify=True)
    v = tr.extra["verify"]
    assert len(v["times"]) == 5 and v["times"][-1] == c.t[-1]
    assert v["omega"] < 1e-10 and v["attitude"] < 1e-9


def test_difference_requires_same_times():
    c = rigidspin.example("romano-theorem4")
    a = solve(c, "numerical")
    b = solve(c.replace(t=c.t[:-1]), "numerical")
    with pytest.raises(ValueError, match="different output times"):
        a.difference(b)
