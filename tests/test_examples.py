"""The papers' example cases end to end: each solves with the method its paper gives,
and agrees with the tight numerical reference (DOP853, rtol 1e-13)."""

import numpy as np
import pytest

import rigidspin
import rigidspin.rotations
from rigidspin.solve import numerical_reference

ROMANO = {
    "romano-sphere": "romano2008.theorem1",
    "romano-theorem2": "romano2008.theorem2",
    "romano-theorem3": "romano2008.theorem3",
    "romano-theorem4": "romano2008.theorem4",
    "romano-theorem5": "romano2008.theorem5",
}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "romano-theorem2" else n
                                  for n in sorted(ROMANO)])  # Theorem 2 (the slowest) in make sweep
def test_romano_examples_exact(name):
    case = rigidspin.example(name)
    tr = rigidspin.solve(case)  # the case files ask for method = "exact"
    assert tr.method == "exact" and tr.solution == ROMANO[name]
    assert tr.exact and tr.exact_parts == ("omega", "attitude")
    ref = numerical_reference(case, rtol=1e-13)
    d = tr.difference(ref).max()
    scale = np.max(np.abs(ref.omega))
    assert d["omega"] < 1e-11 * scale  # rad/s
    assert d["attitude"] < 1e-9  # rad, over up to ~100 revolutions
    # auto picks the same exact solution
    assert rigidspin.solve(case, "auto").solution == ROMANO[name]


def test_galileo_zero_order_against_full_equations():
    # Beck & Longuski on their Galileo case (Eqs. 86-89): the small-angle solution
    # agrees with the full equations to the level their Figs. 3, 5, 7 show as small.
    case = rigidspin.example("galileo-spinup")
    tr = rigidspin.solve(case, "zero-order")
    assert tr.solution == "tsiotras1996.zero_order+beck1994" and not tr.exact
    assert tr.velocity is not None and tr.euler312 is not None
    ref = numerical_reference(case, rtol=1e-13)
    d = tr.difference(ref).max()
    assert d["omega"] < 1e-4  # rad/s (zero-order omega, I1 != I2)
    assert d["attitude"] < 5e-3  # rad (small-angle kinematics)
    assert d["velocity"] < 1e-4  # m/s, against |v| ~ 1.1 m/s at 222 s
    assert tr.extra["error_bound_kind"]["omega"].startswith("bound")
    # Cor. 4.1 grows like exp(L t): the summary says from when it exceeds |omega| itself
    b = tr.error_bound["omega"]
    size = np.linalg.norm(tr.omega, axis=1).max()
    first = tr.t[np.argmax(b > size)]
    assert b[0] < size < b[-1]
    lines = tr.summary().splitlines()
    line = next(x for x in lines if x.startswith("error bound on omega"))
    assert line.startswith(f"error bound on omega: uninformative from t = {first:.3g} s on, where it passes "
                           f"max |omega| = {size:.3g} rad/s")
    # issue 12: the estimates, which inform, lead; the proven bound follows
    est = next(i for i, x in enumerate(lines) if x.startswith("error estimate on attitude"))
    assert est < lines.index(line) and "uninformative" not in lines[est]


def test_axisymmetric_zero_order_omega_is_exact_and_said_so():
    # Tsiotras & Longuski Eq. 6 is exact for I1 = I2 (general body-fixed torque, r0 != 0,
    # which no Romano theorem covers).
    case = rigidspin.Case(inertia=[100.0, 100.0, 150.0], omega0=[0.01, -0.02, 0.5], t=np.linspace(0, 100, 201),
                          torque_body=[0.05, -0.03, 1.0])
    tr = rigidspin.solve(case, "zero-order")
    assert tr.exact_parts == ("omega",) and not tr.exact
    ref = numerical_reference(case, rtol=1e-13)
    assert tr.difference(ref).max()["omega"] < 1e-11  # rad/s
    assert np.all(tr.error_bound["omega"] == 0)
    with pytest.raises(rigidspin.MethodError, match="methods that apply: auto, zero-order"):
        rigidspin.solve(case, "exact")


def test_spinup_initial_attitude_frames():
    # Without initial.euler312 the small-angle solution is written from the frame B(0):
    # a rotated initial attitude gives the same motion, rotated (R_NB = R0 R_N'B).
    case = rigidspin.example("galileo-spinup")
    a = rigidspin.solve(case, "zero-order")
    R0 = rigidspin.rotations.axis_angle_dcm([0.6, 0.0, 0.8], 1.0)
    b = rigidspin.solve(case.replace(R0=R0), "zero-order")
    assert np.max(rigidspin.rotations.rotation_angle_between(R0 @ a.R_NB, b.R_NB)) < 1e-14
    assert np.max(np.abs(b.velocity - a.velocity @ R0.T)) < 1e-14
    # the paper's angles are not from N then: the 3-1-2 angles of R_NB, unwrapped
    e = rigidspin.rotations.euler312_from_dcm(b.R_NB)
    assert np.max(np.abs(np.angle(np.exp(1j * (b.euler312 - e))))) < 1e-12
    assert b.extra["euler312_note"].endswith("unwrapped in time")
    assert np.max(np.abs(np.diff(b.euler312, axis=0))) < np.pi


def test_zero_order_far_horizon_is_cheap_and_honest():
    # One evaluation far out: the closed form stays finite and cheap; the error estimates past their grid come
    # from Levin collocation (thrusting._levin_estimates), finite there: 1e6 s is far past the small-angle
    # model's sense (omega_z 3,200 rad/s), and the attitude estimate says so (tens of rad).
    case = rigidspin.example("galileo-spinup").replace(t=[100.0, 1e6])
    tr = rigidspin.solve(case, "zero-order")
    assert np.all(np.isfinite(tr.omega)) and np.all(np.isfinite(tr.velocity))
    assert np.isfinite(tr.error_bound["attitude"][0]) and tr.error_bound["attitude"][1] > 10.0
    assert np.isfinite(tr.error_bound["velocity"][1])
    assert not any("not computed (null)" in w for w in tr.warnings)
    # where the collocation does not hold (a force, |phi| past the small-angle threshold) the velocity error
    # estimate stops at the grid's limit, and the warning names it, also when no output time has one (it said
    # "beyond t = 0 s")
    from rigidspin.analytic import thrusting

    big = case.replace(torque_body=[-12.53, -14.94, 13.5])
    h = thrusting.estimate_horizon(big.inertia, big.torque_at_zero, big.omega0)
    assert 1e3 < h < 1e6
    est = thrusting.error_estimates([h * (1 - 1e-6), h * (1 + 1e-6)], big.inertia, big.torque_at_zero,
                                    big.omega0, (0.0, 0.0, 0.0), big.force_body, big.mass)
    assert np.all(np.isfinite(est[0])) and np.isfinite(est[1][0]) and np.isnan(est[1][1])
    one = rigidspin.solve(big.replace(t=[1.01 * h]), "zero-order")
    said = [w for w in one.warnings if "not computed (null)" in w]
    assert len(said) == 1 and said[0].startswith(f"velocity error estimate not computed (null) beyond t = {h:.6g} s")
    # v_z of the axial thrust alone grows like f_z t / m (Beck & Longuski Eq. 85 corrected)
    assert abs(tr.velocity[1, 2] - 10.0 * 1e6 / 2000.0) < 1e-2 * 5000.0
