"""Independent checks of the public API on seeded random cases: hunt for silently wrong numbers.

Every method that ``applicable_methods(case)`` lists must run and return
well-formed arrays; every exact claim must agree with DOP853 integration of
the full equations (``numerical_reference``, rtol 1e-13); every reported
bound must hold and every estimate must be within 10x of the true error; the
JSON output must follow CASES.md and round-trip numbers exactly. Where the
library fails, the test is an ``xfail(strict=True)`` whose reason states the
bug (input, expected, got).

Tolerances are physical: attitude error is the rotation angle between the
two R_NB (rad), omega error is the Euclidean norm of the body-rate
difference (rad/s) or that divided by |omega| (relative).
"""

from __future__ import annotations

import json
import math
import signal

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import rigidspin
from _random_cases import spinup_case
from rigidspin import Case, MethodError, applicable_methods, solve
from rigidspin.rotations import rotation_angle_between
from rigidspin.solve import numerical_reference

RAD = 1.0  # attitude tolerances in radians
EXACT_ATT = 1e-9 * RAD  # exact closed form vs DOP853 rtol 1e-13
EXACT_OMEGA_REL = 1e-11  # relative omega, exact closed form vs DOP853
ROUND_OFF = 1e-12  # initial-condition reproduction, orthonormality


# ----------------------------------------------------------------------------- case builders

def _rot(rng) -> np.ndarray:
    return Rotation.random(random_state=rng).as_matrix()


def _span(w0, revs: float) -> float:
    return revs * 2 * np.pi / float(np.linalg.norm(w0))


def _times(rng, T: float, n: int = 40) -> np.ndarray:
    t = np.sort(rng.uniform(0.0, T, n))
    t[0] = 0.0
    t[-1] = T
    return t


def exact_cases(seed: int) -> list[tuple[str, Case]]:
    """Random cases of every exact theorem, oblate and prolate, about 20 revolutions."""
    rng = np.random.default_rng(seed)
    out = []
    for shape in ("oblate", "prolate"):
        I = rng.uniform(1.0, 5.0)
        I3 = I * (rng.uniform(1.05, 1.9) if shape == "oblate" else rng.uniform(0.55, 0.95))
        w0 = rng.normal(size=3) * 0.3
        t = _times(rng, _span(w0, 20))
        R0 = _rot(rng)
        s = rng.choice([-1.0, 1.0])  # spin-up or spin-down along axis 3
        out += [
            (f"thm5-{shape}", Case(inertia=[I, I, I3], omega0=w0, t=t, R0=R0)),
            (f"thm2-{shape}", Case(inertia=[I, I, I3], omega0=w0, t=t, R0=R0,
                                   torque_body=[0, 0, s * 0.03 * I3 * abs(w0[2]) / t[-1]])),
            (f"thm4-{shape}", Case(inertia=[I, I, I3], omega0=[w0[0], w0[1], 0.0], t=t, R0=R0,
                                   torque_body=[*(rng.normal(size=2) * 0.02), 0.0])),
            (f"thm3-{shape}", Case(inertia=[I, I, I3], omega0=w0, t=t, R0=R0,
                                   torque_rotating=(0.03, (I3 - I) / I * w0[2], rng.uniform(0, 2 * np.pi)))),
        ]
    w0 = rng.normal(size=3) * 0.3
    t = _times(rng, _span(w0, 20))
    out.append(("sphere", Case(inertia=[2.0, 2.0, 2.0], omega0=w0, t=t, R0=_rot(rng),
                               torque_body=rng.normal(size=3) * 0.02)))
    # near the selection boundaries
    I, I3 = 2.0, 3.1
    w0 = np.array([0.05, -0.04, 0.3])
    t = _times(rng, _span(w0, 20))
    out += [
        ("thm2-r0-tiny", Case(inertia=[I, I, I3], omega0=[0.05, -0.04, 1e-12], t=t, torque_body=[0, 0, 0.01])),
        ("thm4-tiny-torque", Case(inertia=[I, I, I3], omega0=[0.05, -0.04, 0.0], t=t,
                                  torque_body=[1e-15, -2e-15, 0.0])),
        ("thm2-tiny-torque", Case(inertia=[I, I, I3], omega0=w0, t=t, torque_body=[0, 0, 1e-14])),
    ]
    return out


def spinup_cases(seed: int, k: int = 8) -> list[tuple[str, Case]]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(k):
        kw = dict(prolate=i % 3 == 2, down=i % 4 == 1, big=i % 2 == 0)
        name = "spinup-" + "-".join(n for n, v in kw.items() if v)
        c = spinup_case(rng, **kw)
        if i % 3 == 1:
            c = c.replace(R0=_rot(rng))
        out.append((f"{name}-{i}", c))
    return out


def _rel_omega(a, ref) -> float:
    return float(np.max(np.linalg.norm(a.omega - ref.omega, axis=1) / np.linalg.norm(ref.omega, axis=1)))


def _att(a, ref) -> float:
    return float(np.max(rotation_angle_between(a.R_NB, ref.R_NB)))


# ----------------------------------------------------------------------------- 1. well-formed results

def _check_well_formed(case: Case, tr, method: str) -> None:
    n = case.t.size
    assert tr.t.shape == (n,) and np.array_equal(tr.t, case.t)
    assert tr.omega.shape == (n, 3) and tr.R_NB.shape == (n, 3, 3) and tr.quaternion.shape == (n, 4)
    assert np.all(np.isfinite(tr.omega)) and np.all(np.isfinite(tr.R_NB))
    R = tr.R_NB
    orth = np.max(np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)))
    assert orth <= ROUND_OFF, f"{method}: R_NB not orthonormal ({orth:.2e})"
    assert np.all(np.linalg.det(R) > 0)
    assert np.max(np.abs(np.linalg.norm(tr.quaternion, axis=1) - 1)) <= ROUND_OFF
    # quaternion is the same rotation as R_NB (scalar-last)
    assert np.max(rotation_angle_between(Rotation.from_quat(tr.quaternion).as_matrix(), R)) <= 1e-12
    i0 = np.flatnonzero(case.t == 0.0)
    if i0.size:
        assert np.max(rotation_angle_between(R[i0], case.R0)) <= 1e-12, f"{method}: R_NB(0) != R0"
        d0 = np.max(np.abs(tr.omega[i0] - case.omega0))
        if tr.method == "first-order":
            # T&L Eq. 23: the first-order solution does not reproduce omega(0); its error estimate must show it
            slack = ROUND_OFF * (1 + np.linalg.norm(case.omega0))
            assert d0 <= tr.error_bound["omega"][i0].min() + slack, "first-order omega(0) mismatch not in estimate"
        else:
            assert d0 <= ROUND_OFF * (1 + np.linalg.norm(case.omega0)), f"{method}: omega(0) != omega0 ({d0:.2e})"
    for k, v in tr.error_bound.items():
        assert v.shape == (n,), f"error_bound[{k}] shape {v.shape}"
    assert isinstance(tr.warnings, tuple) and all(isinstance(w, str) and w for w in tr.warnings)
    kinds = tr.extra.get("error_bound_kind", {})
    for k in tr.error_bound:
        if tr.exact_parts and k in tr.exact_parts:
            continue
        assert k in kinds, f"{method}: error_bound[{k}] has no error_bound_kind"


def _known_listed_bug(case: Case, m: str) -> bool:
    """No listed method is known to fail any more (the former cases are fixed and tested)."""
    return False


def _listed_minus_known_bug(case: Case) -> list[str]:
    return [m for m in applicable_methods(case) if not _known_listed_bug(case, m)]


_WELL_FORMED = exact_cases(11) + spinup_cases(12, 6)


@pytest.mark.parametrize("name,case", _WELL_FORMED, ids=[n for n, _ in _WELL_FORMED])
def test_every_listed_method_runs_and_is_well_formed(name, case):
    for m in _listed_minus_known_bug(case):
        tr = solve(case, m)
        _check_well_formed(case, tr, m)


def test_first_order_initial_mismatch_is_visible():
    # T&L Sec. 5 example: the first order misses omega(0) (Eq. 23); the estimate at t = 0 must cover it
    c = Case(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.1, -0.2, 0.33], torque_body=[-1.2, 1.5, 13.5],
             t=[0.0, 1.0])
    tr = solve(c, "first-order")
    d0 = float(np.linalg.norm(tr.omega[0] - c.omega0))
    assert 1e-3 < d0 <= tr.error_bound["omega"][0]  # measured: 0.0063 vs estimate 0.0077 rad/s
    assert "estimate" in tr.extra["error_bound_kind"]["omega"]


_SPECIAL_TIMES = [
    ("t0-only", [0.0]),
    ("single-far", [5.0e4]),
    ("t0-and-far", [0.0, 3.0e4]),
]


@pytest.mark.parametrize("label,t", _SPECIAL_TIMES, ids=[s for s, _ in _SPECIAL_TIMES])
def test_special_time_grids_exact(label, t):
    for _name, c in exact_cases(21)[:5]:
        c = c.replace(t=t)
        for m in _listed_minus_known_bug(c):
            if max(t) > 1e3 and m not in ("auto", "exact"):
                continue  # numerical is slow out there; spin-up methods: test_far_time_does_not_hang (xfail)
            tr = solve(c, m)
            _check_well_formed(c, tr, m)


def test_special_time_grids_spinup():
    rng = np.random.default_rng(22)
    c0 = spinup_case(rng)
    for t in ([0.0], [0.0, 0.5], [2.0]):
        c = c0.replace(t=t)
        for m in applicable_methods(c):
            _check_well_formed(c, solve(c, m), m)


def test_repeated_times_numerical():
    c = Case(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33], torque_body=[-1.0, 1.0, 13.5],
             t=[0.0, 5.0, 5.0, 10.0])
    tr = solve(c, "numerical")
    assert np.array_equal(tr.omega[1], tr.omega[2])


def test_repeated_times_closed_forms():
    c = Case(inertia=[2.0, 2.0, 3.0], omega0=[0.01, -0.02, 0.33], torque_body=[0, 0, 0.1],
             t=[0.0, 5.0, 5.0, 10.0])
    for m in ("exact", "zero-order", "first-order"):
        tr = solve(c, m)
        assert np.array_equal(tr.omega[1], tr.omega[2]) and np.array_equal(tr.R_NB[1], tr.R_NB[2])


_LISTED_BUT_FAILING = [
    ("torque-free-axisymmetric", dict(inertia=[2.0, 2.0, 3.0], omega0=[0.01, -0.02, 0.33])),
    ("theorem4-r0=0", dict(inertia=[2.0, 2.0, 3.0], omega0=[0.01, -0.02, 0.0], torque_body=[0.1, 0.0, 0.0])),
    ("torque-free-asymmetric", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33])),
    ("transverse-torque-M3=0", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33],
                                    torque_body=[1.0, 1.0, 0.0])),
    ("omega3(0)=0", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.0],
                         torque_body=[1.0, 1.0, 13.5])),
    ("omega3-crosses-zero", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33],
                                 torque_body=[-1.0, 1.0, -13.5], t=np.linspace(0, 200, 11))),
]


@pytest.mark.parametrize("name,kw", _LISTED_BUT_FAILING, ids=[n for n, _ in _LISTED_BUT_FAILING])
def test_listed_methods_do_not_raise(name, kw):
    kw = {"t": np.linspace(0.0, 10.0, 11), **kw}
    c = Case(**kw)
    for m in applicable_methods(c):
        solve(c, m)


# ----------------------------------------------------------------------------- 2. exact means exact

# Nearly symmetric bodies (I1 = I2 (1 + 1e-13), a sphere to 4e-13) are no longer matched to an
# exact theorem (registry.MATCH_RTOL = 4e-16): tests/test_solve.py checks they are refused.
_EXACT = [pytest.param(n, c, id=n) for n, c in exact_cases(31)]


@pytest.mark.parametrize("name,case", _EXACT)
def test_exact_agrees_with_tight_integration(name, case):
    tr = solve(case, "exact")
    assert set(tr.exact_parts) >= {"omega", "attitude"} and tr.exact
    ref = numerical_reference(case, rtol=1e-13)
    att, om = _att(tr, ref), _rel_omega(tr, ref)
    # measured (seed 31, 20 revolutions): att <= 3e-11 rad, omega <= 5e-13 relative
    assert att <= EXACT_ATT, f"{name}: attitude {att:.2e} rad"
    assert om <= EXACT_OMEGA_REL, f"{name}: omega {om:.2e} relative"


def test_zero_order_exact_omega_when_axisymmetric():
    rng = np.random.default_rng(41)
    for _ in range(3):
        I, I3 = rng.uniform(2000, 3000), rng.uniform(3500, 4500)
        c = Case(inertia=[I, I, I3], omega0=[*(rng.normal(size=2) * 0.01), 0.3],
                 torque_body=[*(rng.normal(size=2)), 10.0], t=np.linspace(0, 30, 31))
        tr = solve(c, "zero-order")
        assert "omega" in tr.exact_parts
        ref = numerical_reference(c, rtol=1e-13)
        assert _rel_omega(tr, ref) <= EXACT_OMEGA_REL


# ----------------------------------------------------------------------------- 3. bounds hold, estimates are honest

_BOUNDS = spinup_cases(51, 8)


@pytest.mark.parametrize("name,case", _BOUNDS, ids=[n for n, _ in _BOUNDS])
def test_bounds_hold_and_estimates_within_10x(name, case):
    ref = numerical_reference(case, rtol=1e-13)
    for m in ("zero-order", "first-order", "first-order-simplified"):
        tr = solve(case, m)
        kinds = tr.extra["error_bound_kind"]
        true = {"omega": np.linalg.norm(tr.omega - ref.omega, axis=1),
                "attitude": rotation_angle_between(tr.R_NB, ref.R_NB)}
        for q, err in true.items():
            if q not in tr.error_bound:  # no bound nor estimate reported (first-order-simplified omega)
                continue
            b = tr.error_bound[q]
            if kinds[q].startswith("bound") or kinds[q].startswith("exact"):
                # a proven bound, with slack for the reference's own error
                assert np.all(err <= b + 1e-11), f"{m} {q}: error {err.max():.3g} > bound"
            elif kinds[q].startswith("estimate"):
                sig = err > 1e-9  # ratios of round-off are meaningless
                if np.any(sig):
                    ratio = float(np.max(err[sig] / b[sig]))
                    # measured (seed 51): omega first-order <= 5.2, attitude <= 1.5
                    assert ratio <= 10.0, f"{m} {q}: true/estimate = {ratio:.3g}"
            else:
                assert kinds[q] == "none" and np.all(np.isnan(b)), f"{m} {q}: kind {kinds[q]!r}"


# ----------------------------------------------------------------------------- performance (silent hang)

class _TimeoutError(Exception):
    pass


def _alarm(seconds):
    def handler(signum, frame):
        raise _TimeoutError(f"took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.alarm(seconds)
    return old


def test_small_torque_does_not_hang():
    c = Case(inertia=[2907.8, 1918.9, 4597.9], omega0=[0.00165, 0.00218, -0.44],
             torque_body=[-2.33e-4, -2.56e-4, -7.36e-3], t=np.linspace(0, 1, 5))
    old = _alarm(5)
    try:
        tr = solve(c, "zero-order")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    ref = numerical_reference(c, rtol=1e-13)
    # small axial torque (cost used to grow like I3 w3^2 / M3): finite, within its Cor. 4.1 bound
    err = np.linalg.norm(tr.omega - ref.omega, axis=1)
    assert np.all(err <= tr.error_bound["omega"] + 1e-12)
    assert _rel_omega(tr, ref) < 1e-5


def test_far_time_does_not_hang():
    name, c = exact_cases(21)[1]
    assert name == "thm2-oblate"
    c = c.replace(t=[5.0e4])
    old = _alarm(5)
    try:
        solve(c, "zero-order")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


# ----------------------------------------------------------------------------- 5. bad input

def test_inapplicable_methods_raise_method_error_naming_those_that_apply():
    cases = [c for _, c in exact_cases(61)[:5]] + [c for _, c in spinup_cases(62, 3)]
    for c in cases:
        ok = applicable_methods(c)
        assert ok[0] == "auto" and "numerical" in ok
        for m in rigidspin.case.METHODS:
            if m in ok:
                continue
            with pytest.raises(MethodError) as exc:
                solve(c, m)
            msg = str(exc.value)
            assert "\n" not in msg and msg.startswith(f"solve.method: '{m}' does not apply")
            assert msg.endswith("methods that apply: " + ", ".join(ok))


def test_unknown_method_is_refused():
    c = Case(inertia=[2.0, 2.0, 3.0], omega0=[0.1, 0.0, 0.3], t=[0.0, 1.0])
    with pytest.raises(MethodError, match="solve.method"):
        solve(c, "fourth-order")
    with pytest.raises(rigidspin.CaseError, match=r"^solve\.method: must be one of"):
        Case(inertia=[2.0, 2.0, 3.0], omega0=[0.1, 0.0, 0.3], t=[0.0, 1.0], method="fourth-order")


_GOOD = dict(inertia=[2.0, 2.5, 3.0], omega0=[0.1, 0.0, 0.3], t=[0.0, 1.0])
_BAD = [
    ("body.inertia", dict(inertia=[1.0, 1.0, 3.0])),  # triangle inequality
    ("body.inertia", dict(inertia=[1.0, -1.0, 1.0])),
    ("body.inertia", dict(inertia=[1.0, 1.0])),
    ("initial.omega", dict(omega0=[0.1, np.nan, 0.3])),
    ("initial.omega", dict(omega0=[0.1, np.inf, 0.3])),
    ("initial.omega", dict(omega0=[0.1, True, 0.3])),
    ("time", dict(t=[-1.0, 1.0])),
    ("time.times", dict(t=[0.0, 2.0, 1.0])),
    ("time.times", dict(t=[])),
    ("torque.body", dict(torque_body=[1.0, 2.0])),
    ("torque.rotating.rate", dict(torque_rotating=(1.0, np.nan, 0.0))),
    ("torque", dict(torque_body=[0.0, 0.0, 1.0], torque_rotating=(1.0, 0.0, 0.0))),
    ("body.mass", dict(force_body=[1.0, 0.0, 0.0])),
    ("body.mass", dict(force_body=[1.0, 0.0, 0.0], mass=-2.0)),
    ("initial.dcm", dict(R0=np.diag([1.0, 1.0, 1.1]))),
    ("initial.dcm", dict(R0=np.diag([1.0, 1.0, -1.0]))),
    ("solve.rtol", dict(rtol=0.0)),
    ("solve.rtol", dict(rtol=2.0)),
    ("solve.fresnel", dict(fresnel="approx")),
]


@pytest.mark.parametrize("field,kw", _BAD, ids=[f"{f}-{i}" for i, (f, _) in enumerate(_BAD)])
def test_case_validation_is_one_line_naming_the_field(field, kw):
    with pytest.raises(rigidspin.CaseError) as exc:
        Case(**{**_GOOD, **kw})
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(field + ":") or msg.startswith(field + " "), msg


_BAD_DICT = [
    ("initial.quaternion", {"initial": {"omega": [0, 0, 1], "quaternion": [0, 0, 0, 0]}}),
    ("body.colour", {"body": {"inertia": [2, 2.5, 3], "colour": "red"}}),
    ("time.stop", {"time": {"start": 2.0, "stop": 1.0, "num": 3}}),
    ("time.num", {"time": {"stop": 1.0, "num": 0}}),
    ("initial", {"initial": {"omega": [0, 0, 1], "dcm": np.eye(3).tolist(), "euler312": [0, 0, 0]}}),
]


@pytest.mark.parametrize("field,patch", _BAD_DICT, ids=[f for f, _ in _BAD_DICT])
def test_case_file_validation_is_one_line_naming_the_field(field, patch):
    d = {"body": {"inertia": [2.0, 2.5, 3.0]}, "initial": {"omega": [0.0, 0.0, 1.0]},
         "time": {"stop": 1.0, "num": 3}}
    d.update(patch)
    with pytest.raises(rigidspin.CaseError) as exc:
        Case.from_dict(d)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(field), msg


# ----------------------------------------------------------------------------- 6. JSON contract

_REQUIRED = {"case": str, "method": str, "solution": str, "exact": bool, "exact_parts": list, "t": list,
             "omega": list, "R_NB": list, "quaternion": list, "error_bound": dict, "warnings": list}


def _strict_loads(s: str):
    def bad(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(s, parse_constant=bad)


def _json_cases():
    rng = np.random.default_rng(71)
    c_force = spinup_case(rng, T=5.0, n=7).replace(force_body=[7.66, -6.428, 10.0], mass=2000.0,
                                                 v0=[1.0, 2.0, 3.0])
    c_exact = exact_cases(72)[1][1].replace(t=np.linspace(0, 10, 7))
    return [("exact", c_exact, "exact"), ("zero-order", c_force, "zero-order"),
            ("first-order", c_force, "first-order"), ("numerical", c_force, "numerical")]


@pytest.mark.parametrize("name,case,method", _json_cases(), ids=[n for n, *_ in _json_cases()])
def test_json_keys_shapes_and_exact_round_trip(name, case, method):
    tr = solve(case, method)
    d = _strict_loads(tr.to_json())
    for k, typ in _REQUIRED.items():
        assert isinstance(d[k], typ), k
    n = case.t.size
    assert d["method"] == tr.method == method and d["solution"] == tr.solution
    assert d["exact"] == tr.exact and d["exact_parts"] == list(tr.exact_parts)
    assert d["exact"] == ({"omega", "attitude"} <= set(tr.exact_parts))
    for k, shape in (("t", (n,)), ("omega", (n, 3)), ("R_NB", (n, 3, 3)), ("quaternion", (n, 4))):
        a = np.array(d[k], dtype=float)
        assert a.shape == shape, k
    # numbers round-trip bit for bit (float repr)
    assert np.array_equal(np.array(d["t"]), tr.t)
    assert np.array_equal(np.array(d["omega"]), tr.omega)
    assert np.array_equal(np.array(d["R_NB"]), tr.R_NB)
    assert np.array_equal(np.array(d["quaternion"]), tr.quaternion)
    if case.force_body is not None:
        v = np.array(d["velocity"])
        assert v.shape == (n, 3) and np.array_equal(v, tr.velocity)
    else:
        assert "velocity" not in d
    for k, v in tr.error_bound.items():
        assert np.array_equal(np.array(d["error_bound"][k], dtype=float), v)
    assert d["warnings"] == list(tr.warnings)
    # quaternion is scalar-last and the same rotation as R_NB (CASES.md)
    q = np.array(d["quaternion"])
    assert np.max(rotation_angle_between(Rotation.from_quat(q).as_matrix(), np.array(d["R_NB"]))) <= 1e-12


def test_json_is_standard_for_first_order_simplified():
    c = Case(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.1, -0.2, 0.33], torque_body=[-1.2, 1.5, 13.5],
             t=[0.0, 1.0])
    _strict_loads(solve(c, "first-order-simplified").to_json())


def test_json_float_repr_round_trip_of_awkward_numbers():
    # numbers that need all 17 significant digits survive to_json -> loads
    t = np.array([0.0, 0.1, 1 / 3, math.pi, 1e-300 * 0 + 7.000000000000001])
    c = Case(inertia=[2.0, 2.0, 3.0], omega0=[0.1, 1 / 3, 0.3], t=t)
    tr = solve(c, "exact")
    d = json.loads(tr.to_json())
    assert np.array_equal(np.array(d["t"]), t)
    assert all(float(repr(float(x))) == x for x in tr.omega.ravel())
    assert np.array_equal(np.array(d["omega"]), tr.omega)
