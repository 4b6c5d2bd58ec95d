"""Case files: every bad input of CASES.md refused with its field and rule; round trips."""

import json
import math

import numpy as np
import pytest

import rigidspin
from rigidspin import Case, CaseError, load_case
from rigidspin.rotations import dcm_from_euler312, dcm_from_quaternion, rotation_angle_between


def base():
    return {
        "name": "t",
        "body": {"inertia": [3.0, 2.0, 4.0], "mass": 10.0},
        "torque": {"body": [0.0, 0.1, 0.5]},
        "force": {"body": [1.0, 0.0, 2.0]},
        "initial": {"omega": [0.0, 0.0, 0.3], "velocity": [1.0, 2.0, 3.0]},
        "time": {"start": 0.0, "stop": 10.0, "num": 11},
        "solve": {"method": "auto"},
    }


def with_(path, value, d=None):
    d = base() if d is None else d
    *head, last = path.split(".")
    node = d
    for k in head:
        node = node.setdefault(k, {})
    if value is DELETE:
        node.pop(last)
    else:
        node[last] = value
    return d


DELETE = object()

BAD = [
    ("colour", "blue", "colour: unknown key"),
    ("body.inertias", [1, 1, 1], "body.inertias: unknown key"),
    ("torque.rotating.speed", 1.0, "torque.rotating.speed: unknown key"),
    ("body.inertia", [1.0, 2.0], "body.inertia: must have shape 3"),
    ("body.inertia", [1.0, -2.0, 2.0], "body.inertia: all principal moments must be > 0"),
    ("body.inertia", [1.0, 1.0, 3.0], "triangle inequality I1 + I2 >= I3"),
    ("body.inertia", [1.0, math.nan, 1.0], "body.inertia: must contain only finite numbers"),
    ("body.inertia", [1.0, math.inf, 1.0], "body.inertia: must contain only finite numbers"),
    ("body.inertia", "heavy", "body.inertia: must be an array of numbers"),
    ("body.inertia", [50.0, 50.0, "30"], "body.inertia: must contain numbers, not strings"),
    ("initial.omega", [0.0, 0.0, "1e0"], "initial.omega: must contain numbers, not strings"),
    ("initial.dcm", [[1, 0, 0], [0, 1, 0], [0, 0, "1"]], "initial.dcm: must contain numbers, not strings"),
    ("torque.body", [0.0, True, 0.0], "torque.body: must contain numbers, not booleans"),
    ("body.inertia", DELETE, "body.inertia: is required"),
    ("body.mass", DELETE, "body.mass: is required when a [force] is given"),
    ("body.mass", -1.0, "body.mass: must be > 0"),
    ("body.mass", True, "body.mass: must be a number"),
    ("initial.omega", [0.0, 0.0], "initial.omega: must have shape 3"),
    ("initial.omega", DELETE, "initial.omega: is required"),
    ("initial.velocity", [0.0, 0.0, 0.0, 0.0], "initial.velocity: must have shape 3"),
    ("initial.dcm", [[1, 0, 0], [0, 1, 0], [0, 0.1, 1]], "initial.dcm: must be orthonormal"),
    ("initial.dcm", [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "initial.dcm: must be a proper rotation"),
    ("initial.dcm", [[1, 0, 0], [0, 1, 0]], "initial.dcm: must have shape 3 x 3"),
    ("initial.quaternion", [0, 0, 0, 0], "initial.quaternion: must not be zero"),
    ("initial.quaternion", [0, 0, 1], "initial.quaternion: must have shape 4"),
    ("torque.body", [0.0, math.nan, 0.0], "torque.body: must contain only finite numbers"),
    ("torque.rotating", {"magnitude": 1.0, "rate": 0.1}, "torque: give at most one of `body` and `rotating`"),
    ("force.body", [1.0, 2.0], "force.body: must have shape 3"),
    ("time.stop", -1.0, "time.stop: must be >= time.start"),
    ("time.num", 0, "time.num: must be an integer >= 1"),
    ("time.num", 2.5, "time.num: must be an integer >= 1"),
    ("time.step", 1.0, "time: give exactly one of `num` and `step`"),
    ("time.times", [0.0, 1.0], "time.times: give either `times` or start/stop"),
    ("time.start", -5.0, "time: output times must be >= 0"),
    ("solve.method", "magic", "solve.method: must be one of auto, exact"),
    ("solve.rtol", 0.0, "solve.rtol: must be in [1e-15, 1)"),
    ("solve.fresnel", "fast", "solve.fresnel: must be 'exact' or 'boersma'"),
]


# ids without object addresses (DELETE's repr differs between processes, which pytest-xdist refuses)
@pytest.mark.parametrize(("path", "value", "message"), BAD,
                         ids=[f"{p}={'(deleted)' if v is DELETE else repr(v)}" for p, v, _ in BAD])
def test_bad_input_is_refused_with_field_and_rule(path, value, message):
    with pytest.raises(CaseError) as exc:
        Case.from_dict(with_(path, value))
    assert message in str(exc.value)
    assert "\n" not in str(exc.value)


def test_two_attitude_forms_refused():
    d = with_("initial.dcm", np.eye(3).tolist())
    d["initial"]["euler312"] = [0, 0, 0]
    with pytest.raises(CaseError, match="initial: give at most one of dcm, quaternion and euler312"):
        Case.from_dict(d)


def test_unsorted_times_refused():
    d = base()
    d["time"] = {"times": [0.0, 2.0, 1.0]}
    with pytest.raises(CaseError, match="time.times: must be non-decreasing"):
        Case.from_dict(d)


def test_missing_time_refused():
    d = base()
    del d["time"]
    with pytest.raises(CaseError, match="time: is required"):
        Case.from_dict(d)


def test_toml_syntax_and_missing_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[body\ninertia = 1")
    with pytest.raises(CaseError, match="not valid TOML"):
        load_case(p)
    with pytest.raises(CaseError, match="cannot read case file"):
        load_case(tmp_path / "nope.toml")


def test_time_grids():
    d = base()
    d["time"] = {"start": 1.0, "stop": 2.0, "step": 0.25}
    assert np.allclose(Case.from_dict(d).t, [1.0, 1.25, 1.5, 1.75, 2.0], rtol=0, atol=1e-15)
    d["time"] = {"times": [0.0, 5.0, 5.0, 9.0]}
    assert Case.from_dict(d).t.tolist() == [0.0, 5.0, 5.0, 9.0]
    d["time"] = {"stop": 3.0, "num": 4}
    assert Case.from_dict(d).t.tolist() == [0.0, 1.0, 2.0, 3.0]


def test_attitude_forms_agree():
    q = np.array([0.1, -0.3, 0.2, 0.9])
    qn = q / np.linalg.norm(q)
    c = Case.from_dict(with_("initial.quaternion", (qn * (1 + 5e-7)).tolist()))  # within 1e-6 of unit: normalised
    assert rotation_angle_between(c.R0, dcm_from_quaternion(qn)) < 1e-15
    # beyond it, refused with the norm (issue 12: [0.1, 0.2, 0.3, 0.4] was silently normalised)
    with pytest.raises(CaseError, match=r"initial.quaternion: must be a unit quaternion to 1e-06 \(its norm is 0.5477"):
        Case.from_dict(with_("initial.quaternion", [0.1, 0.2, 0.3, 0.4]))
    e = [0.1, -0.2, 0.3]
    c = Case.from_dict(with_("initial.euler312", e))
    assert np.allclose(c.R0, dcm_from_euler312(e), atol=0)
    assert c.euler312_0.tolist() == e


def test_rotating_torque_and_defaults():
    d = base()
    d["torque"] = {"rotating": {"magnitude": 0.3, "rate": 0.1}}
    c = Case.from_dict(d)
    assert c.torque_rotating == (0.3, 0.1, 0.0)
    assert c.torque_kind == "rotating"
    assert c.rtol == rigidspin.case.DEFAULT_RTOL
    assert np.array_equal(c.R0, np.eye(3))


def test_case_is_immutable():
    c = Case.from_dict(base())
    with pytest.raises(AttributeError):
        c.mass = 3.0
    with pytest.raises(ValueError):
        c.inertia[0] = 1.0


def test_round_trip_dict_and_json():
    c = Case.from_dict(with_("initial.euler312", [0.01, 0.02, 0.3]))
    c2 = Case.from_dict(json.loads(json.dumps(c.to_dict())))
    for f in ("inertia", "omega0", "t", "torque_body", "force_body", "R0", "v0"):
        assert np.array_equal(getattr(c, f), getattr(c2, f)), f
    assert (c2.mass, c2.method, c2.name) == (c.mass, c.method, c.name)


def test_python_keywords_validate_too():
    with pytest.raises(CaseError, match="body.inertia: all principal moments must be > 0"):
        Case(inertia=[0, 1, 1], omega0=[0, 0, 1], t=[0.0, 1.0])
    with pytest.raises(CaseError, match="body.mass: is required when a \\[force\\] is given"):
        Case(inertia=[1, 1, 1], omega0=[0, 0, 1], t=[0.0], force_body=[1, 0, 0])


def test_examples_load():
    names = rigidspin.example_names()
    for n in ("galileo-spinup", "tsiotras-longuski", "romano-sphere", "romano-theorem2",
              "romano-theorem3", "romano-theorem4", "romano-theorem5"):
        assert n in names
        assert rigidspin.example(n).name == n
    g = rigidspin.example("galileo-spinup")
    # Beck & Longuski Eqs. 86-89, spin-up from 3.15 rpm
    assert g.inertia.tolist() == [2985.0, 2729.0, 4183.0]
    assert g.torque_body.tolist() == [-1.253, -1.494, 13.5]
    assert g.force_body.tolist() == [7.660, -6.428, 10.0]
    assert abs(g.omega0[2] - 3.15 * 2 * math.pi / 60) < 1e-15
    # the spin reaches 10 rpm at the end of the case (omega_3 = omega_30 + M3 t / I3)
    assert abs(g.omega0[2] + 13.5 * g.t[-1] / 4183.0 - 10 * 2 * math.pi / 60) < 1e-3


def _full_replace(case, **changes):
    """Case.replace by the whole validation (dataclasses.replace), as before its fast path for the times."""
    import dataclasses

    return dataclasses.replace(case, **changes)


@pytest.mark.parametrize("name", ["galileo-spinup", "romano-theorem3", "dzhanibekov-flip", "romano-sphere"])
def test_replace_times_alone_equals_the_whole_validation(name):
    """Case.replace(t=...) checks the times alone (the other fields shared, read-only): the same case, field by
    field, as the whole validation gives, the same refusals with the same messages, and the original untouched."""
    import dataclasses

    from rigidspin.case import MAX_TIMES

    case = rigidspin.example(name)
    for t in ([5.0], np.linspace(0.0, 100.0, 7), (0.0, 0.0, 3.0), np.array([2, 4, 9], dtype=np.int64), [1e8]):
        fast, full = case.replace(t=t), _full_replace(case, t=t)
        assert type(fast) is Case and fast is not case
        for f in dataclasses.fields(Case):
            a, b = getattr(fast, f.name), getattr(full, f.name)
            if isinstance(a, np.ndarray):
                assert a.dtype == b.dtype and np.array_equal(a, b) and not a.flags.writeable, f.name
            else:
                assert a == b, f.name
        assert fast.to_dict() == full.to_dict()
        assert np.array_equal(case.t, rigidspin.example(name).t)
    for bad in ([-1.0], [3.0, 2.0], [], [np.nan], [True, 2.0], "0 1", [[1.0, 2.0]], np.zeros(MAX_TIMES + 1)):
        with pytest.raises(CaseError) as fast_err:
            case.replace(t=bad)
        with pytest.raises(CaseError) as full_err:
            _full_replace(case, t=bad)
        assert str(fast_err.value) == str(full_err.value)
