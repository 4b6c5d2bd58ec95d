"""method="auto" on seeded random cases: never a result worse than 10x the case's rtol; exact when it can.

The true error is measured against DOP853 integration of the full equations
(``numerical_reference``, rtol 1e-13): omega as max |d omega| / max |omega|
(relative, as the README defines rtol for omega), attitude as the rotation
angle between the two R_NB (rad), velocity as max |d v| / max |v| (relative).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from _random_cases import spinup_case
from rigidspin import Case, solve
from rigidspin.rotations import rotation_angle_between
from rigidspin.solve import numerical_reference

RTOLS = (1e-10, 1e-6, 1e-3, 1e-2)


def _spinup(rng, *, T=5.0, n=21, **kw) -> Case:
    """Random asymmetric spin-up (or spin-down) about the major (or minor) axis 3 (5 s, 21 times)."""
    return spinup_case(rng, T=T, n=n, **kw)


def _true_errors(tr, ref) -> dict[str, float]:
    out = {
        "omega": float(np.max(np.linalg.norm(tr.omega - ref.omega, axis=1))
                       / np.max(np.linalg.norm(ref.omega, axis=1))),
        "attitude": float(np.max(rotation_angle_between(tr.R_NB, ref.R_NB))),
    }
    if ref.velocity is not None:
        out["velocity"] = float(np.max(np.linalg.norm(tr.velocity - ref.velocity, axis=1))
                                / np.max(np.linalg.norm(ref.velocity, axis=1)))
    return out


def _cases():
    rng = np.random.default_rng(2024)
    out = []
    for i in range(6):
        kw = dict(prolate=i % 3 == 2, down=i % 4 == 1, big=i % 2 == 0, T=float(rng.choice([1.0, 5.0, 20.0])),
                  force=i % 2 == 1)
        out.append((f"spinup-{i}-" + "-".join(k for k, v in kw.items() if v is True), _spinup(rng, **kw)))
    # the papers' examples
    out.append(("tsiotras-longuski-10s", Case(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.1, -0.2, 0.33],
                                              torque_body=[-1.2, 1.5, 13.5], t=np.linspace(0, 10, 21))))
    out.append(("galileo-5s", Case(inertia=[2985.0, 2729.0, 4183.0], omega0=[0.0, 0.0, 0.3299],
                                   torque_body=[-1.253, -1.494, 13.5], force_body=[7.66, -6.428, 10.0], mass=2000.0,
                                   t=np.linspace(0, 5, 11))))
    return out


_CASES = _cases()


@pytest.mark.parametrize("name,case", _CASES, ids=[n for n, _ in _CASES])
def test_auto_error_within_10x_rtol(name, case):
    ref = numerical_reference(case, rtol=1e-13)
    picked = []
    for rtol in RTOLS:
        tr = solve(case.replace(rtol=rtol))
        assert tr.reason.startswith("auto:")
        err = _true_errors(tr, ref)
        picked.append(tr.method)
        for q, e in err.items():
            # measured (seed 2024): worst e / rtol 0.44 when auto picks first-order, 0.094 for numerical
            assert e <= 10 * rtol, f"rtol {rtol:g}: {tr.method} {q} error {e:.3g} > 10 rtol ({tr.reason})"
    # the tightest rtol must never be met by an approximation of the motion
    assert picked[0] == "numerical"


def test_auto_uses_an_approximation_when_it_is_good_enough():
    # guard against a trivially passing test above: on a short span auto does pick a closed form at loose rtol
    rng = np.random.default_rng(2025)
    used = set()
    for _ in range(4):
        c = _spinup(rng, T=1.0, n=11)
        used.add(solve(c.replace(rtol=1e-2)).method)
    assert used & {"zero-order", "first-order", "first-order-simplified"}


def _exact_cases():
    rng = np.random.default_rng(77)
    out = []
    for shape, I3 in (("oblate", 3.3), ("prolate", 1.4)):
        I = 2.0
        w0 = rng.normal(size=3) * 0.3
        t = np.linspace(0.0, 60.0, 13)
        R0 = Rotation.random(random_state=rng).as_matrix()
        out += [
            (f"theorem5-{shape}", "romano2008.theorem5", Case(inertia=[I, I, I3], omega0=w0, t=t, R0=R0)),
            (f"theorem2-{shape}", "romano2008.theorem2",
             Case(inertia=[I, I, I3], omega0=w0, t=t, R0=R0, torque_body=[0.0, 0.0, -0.004])),
            (f"theorem4-{shape}", "romano2008.theorem4",
             Case(inertia=[I, I, I3], omega0=[w0[0], w0[1], 0.0], t=t, R0=R0, torque_body=[0.01, -0.02, 0.0])),
            (f"theorem3-{shape}", "romano2008.theorem3",
             Case(inertia=[I, I, I3], omega0=w0, t=t, R0=R0, torque_rotating=(0.02, (I3 - I) / I * w0[2], 0.7))),
        ]
    out.append(("sphere", "romano2008.theorem1",
                Case(inertia=[2.0, 2.0, 2.0], omega0=[0.1, 0.2, -0.3], t=np.linspace(0, 60, 13),
                     torque_body=[0.01, 0.0, 0.02])))
    return out


_EXACT = _exact_cases()


@pytest.mark.parametrize("name,solution,case", _EXACT, ids=[n for n, *_ in _EXACT])
def test_auto_picks_exact_when_a_theorem_applies(name, solution, case):
    for rtol in (1e-15, 1e-10, 1e-2):
        tr = solve(case.replace(rtol=rtol))
        assert tr.method == "exact" and tr.solution == solution and tr.exact
        assert "exact" in tr.reason
    ref = numerical_reference(case, rtol=1e-13)
    err = _true_errors(tr, ref)
    assert err["attitude"] <= 1e-9 and err["omega"] <= 1e-11  # measured <= 1e-11 rad, 1e-14


def test_auto_with_force_on_axisymmetric_body_does_not_claim_exact():
    # Romano gives no velocity: auto must not pick exact, and what it picks must meet rtol
    c = Case(inertia=[2000.0, 2000.0, 3000.0], omega0=[0.01, 0.0, 0.3], torque_body=[0.0, 0.0, 10.0],
             force_body=[1.0, 2.0, 10.0], mass=1000.0, t=np.linspace(0, 5, 11), rtol=1e-6)
    tr = solve(c)
    assert tr.method != "exact" and tr.velocity is not None
    err = _true_errors(tr, numerical_reference(c, rtol=1e-13))
    assert max(err.values()) <= 10 * c.rtol


_AUTO_CRASHES = [
    ("torque-free-asymmetric", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33])),
    ("transverse-torque-M3=0", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33],
                                    torque_body=[1.0, 1.0, 0.0])),
    ("omega3(0)=0", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.0], torque_body=[1.0, 1.0, 13.5])),
    ("omega3-crosses-zero", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33],
                                 torque_body=[-1.0, 1.0, -13.5], t=np.linspace(0, 200, 11))),
    ("repeated-times", dict(inertia=[3500.0, 1000.0, 4200.0], omega0=[0.01, -0.02, 0.33],
                            torque_body=[-1.0, 1.0, 13.5], t=[0.0, 5.0, 5.0, 10.0])),
]


@pytest.mark.parametrize("name,kw", _AUTO_CRASHES, ids=[n for n, _ in _AUTO_CRASHES])
def test_auto_falls_back_instead_of_raising(name, kw):
    kw = {"t": np.linspace(0.0, 10.0, 11), **kw}
    c = Case(**kw)
    tr = solve(c)
    assert np.all(np.isfinite(tr.omega)) and np.all(np.isfinite(tr.R_NB))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_auto_error_within_10x_rtol_sweep(seed):
    rng = np.random.default_rng(3000 + seed)
    for i in range(6):
        c = _spinup(rng, prolate=i % 3 == 2, down=i % 4 == 1, big=i % 2 == 0,
                    T=float(rng.choice([0.5, 1.0, 5.0, 20.0])), force=i % 2 == 1)
        ref = numerical_reference(c, rtol=1e-13)
        for rtol in RTOLS:
            tr = solve(c.replace(rtol=rtol))
            for q, e in _true_errors(tr, ref).items():
                assert e <= 10 * rtol, f"seed {seed} case {i} rtol {rtol:g}: {tr.method} {q} {e:.3g}"
