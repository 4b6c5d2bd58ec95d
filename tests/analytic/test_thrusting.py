"""Beck & Longuski (1994) small-angle angles and velocity, checked twice:

* against tight DOP853 integration (rtol 1e-13) of the approximating model
  itself, ``numerical.propagate(model="small-angle")`` (Eqs. 3, 22, 48): must
  agree to round-off (angles <= 1e-11 rad, velocity <= 1e-10 of its scale);
* against integration of the full equations on the Galileo case
  (Eqs. 86-89): the differences the paper shows in Figs. 3, 5, 7 stay at the
  measured sizes (mass 2000 kg assumed; the paper does not give it).
"""

from __future__ import annotations

import numpy as np
import pytest

from rigidspin.analytic.thrusting import (
    SMALL_ANGLE_THRESHOLD,
    angular_velocity,
    attitude_error_estimate,
    euler_angles,
    final_state_batch,
    small_angle_warnings,
    velocity,
)
from rigidspin.numerical import propagate
from rigidspin.rotations import dcm_from_euler312, rotation_angle_between

RAD = 1.0  # angles in rad
MPS = 1.0  # velocities in m/s

GALILEO_I = (2985.0, 2729.0, 4183.0)
GALILEO_M = (-1.253, -1.494, 13.5)
GALILEO_F = (7.660, -6.428, 10.0)
MASS = 2000.0
RPM = 2 * np.pi / 60
GALILEO_W0 = (0.0, 0.0, 3.15 * RPM)
GALILEO_T = (10.0 - 3.15) * RPM * 4183.0 / 13.5  # 222.3 s


def _random_case(rng, kind):
    """A random thrusting case: kind in {"up", "down", "through-zero", "minor"}."""
    I1, I2 = rng.uniform(1500.0, 3500.0, 2)
    if kind == "minor":
        I3 = min(I1, I2) * rng.uniform(0.4, 0.9)
    else:
        I3 = max(I1, I2) + rng.uniform(0.05, 0.95) * (I1 + I2 - max(I1, I2))
    M = np.r_[rng.uniform(-2.0, 2.0, 2), rng.uniform(5.0, 20.0)]
    w3 = rng.uniform(0.4, 1.2)
    T = 80.0
    if kind == "down":
        M[2] = -M[2]
        T = min(T, 0.6 * w3 * I3 / abs(M[2]))  # stop before omega_z = 0
    if kind == "through-zero":
        # spin-down that passes omega_z = 0 at mid-run (tau changes sign)
        M[2] = -M[2]
        w3 = rng.uniform(0.02, 0.06)
        T = 2.0 * w3 * I3 / -M[2]
    w0 = np.r_[rng.uniform(-0.03, 0.03, 2), w3]
    e0 = np.r_[rng.uniform(-0.03, 0.03, 2), rng.uniform(-np.pi, np.pi)]
    f = rng.uniform(-10.0, 10.0, 3)
    v0 = rng.uniform(-1.0, 1.0, 3)
    return (I1, I2, I3), M, w0, e0, f, v0, T


@pytest.mark.parametrize("kind", ["up", "down", "through-zero", "minor"])
@pytest.mark.parametrize("seed", [1, 2])
def test_against_small_angle_integration(kind, seed):
    rng = np.random.default_rng(100 * seed + {"up": 0, "down": 1, "through-zero": 2, "minor": 3}[kind])
    inertia, M, w0, e0, f, v0, T = _random_case(rng, kind)
    t = np.linspace(0.0, T, 41)
    ang = euler_angles(t, inertia, M, w0, e0)
    v = velocity(t, inertia, M, f, MASS, w0, e0, v0)
    P = propagate(t, inertia, w0, torque=M, force=f, mass=MASS, euler0=e0, v0=v0,
                  model="small-angle", rtol=1e-13)
    assert np.abs(ang - P.euler312).max() <= 1e-11 * RAD
    # attitude error as a rotation angle
    assert rotation_angle_between(dcm_from_euler312(ang), P.R_NB).max() <= 1e-11 * RAD
    vscale = np.abs(P.velocity).max()
    assert np.abs(v - P.velocity).max() <= 1e-10 * vscale
    # rates of the model (Beck Eq. 9 via spinup.zero_order) against Eq. 3 integration
    assert np.abs(angular_velocity(t, inertia, M, w0) - P.omega).max() <= 1e-12


def test_transverse_and_axial_force_parts_separately():
    """Eq. 50: the f and f_z parts, each against integration (linear in f)."""
    rng = np.random.default_rng(7)
    inertia, M, w0, e0, _, _, T = _random_case(rng, "up")
    t = np.linspace(0.0, T, 31)
    for f in ((6.0, -4.0, 0.0), (0.0, 0.0, 9.0)):
        v = velocity(t, inertia, M, f, MASS, w0, e0)
        P = propagate(t, inertia, w0, torque=M, force=f, mass=MASS, euler0=e0,
                      model="small-angle", rtol=1e-13)
        assert np.abs(v - P.velocity).max() <= 1e-10 * np.abs(P.velocity).max()


def test_eq85_is_eq84_without_transverse_force():
    """Eq. 84's coupling terms carry f = f_x + i f_y: for an axial force alone
    Eq. 85 and Eq. 84 coincide; with a transverse force they differ."""
    t = np.linspace(0.0, GALILEO_T, 21)
    fa = (0.0, 0.0, 10.0)
    v84 = velocity(t, GALILEO_I, GALILEO_M, fa, MASS, GALILEO_W0)
    v85 = velocity(t, GALILEO_I, GALILEO_M, fa, MASS, GALILEO_W0, vz="eq85")
    assert np.abs(v84 - v85).max() <= 1e-14 * MPS
    assert np.allclose(v85[:, 2], 10.0 / MASS * t, rtol=0, atol=1e-14)
    ft = (7.66, -6.428, 0.0)
    d = velocity(t, GALILEO_I, GALILEO_M, ft, MASS, GALILEO_W0)[:, 2] - velocity(
        t, GALILEO_I, GALILEO_M, ft, MASS, GALILEO_W0, vz="eq85")[:, 2]
    assert np.abs(d).max() > 1e-3 * MPS


@pytest.fixture(scope="module")
def galileo():
    t = np.linspace(0.0, GALILEO_T, 301)
    out = {"t": t, "angles": euler_angles(t, GALILEO_I, GALILEO_M, GALILEO_W0)}
    for key, f in (("transverse", (7.660, -6.428, 0.0)), ("axial", (0.0, 0.0, 10.0))):
        out[key] = velocity(t, GALILEO_I, GALILEO_M, f, MASS, GALILEO_W0)
        out[key + "85"] = velocity(t, GALILEO_I, GALILEO_M, f, MASS, GALILEO_W0, vz="eq85")
        P = propagate(t, GALILEO_I, GALILEO_W0, torque=GALILEO_M, force=f, mass=MASS,
                      model="full", rtol=1e-13)
        out[key + "_exact"] = P.velocity
        out["R_exact"] = P.R_NB
    return out


def test_galileo_transverse_force_fig3(galileo):
    """Figs. 2-3: |v| reaches 0.025 m/s; exact - analytic stays below 3.5e-5 m/s
    (measured 2.7e-5 m/s, 0.11 % of the peak)."""
    ex, an = galileo["transverse_exact"], galileo["transverse"]
    assert 0.02 < np.abs(ex[:, :2]).max() < 0.03
    assert np.abs(ex[:, :2] - an[:, :2]).max() <= 3.5e-5 * MPS


def test_galileo_axial_force_fig5(galileo):
    """Figs. 4-5: transverse v from the axial force reaches 3.4e-3 m/s; the
    difference stays below 3e-7 m/s (measured 2.2e-7 m/s)."""
    ex, an = galileo["axial_exact"], galileo["axial"]
    assert 3.0e-3 < np.abs(ex[:, :2]).max() < 3.6e-3
    assert np.abs(ex[:, :2] - an[:, :2]).max() <= 3e-7 * MPS


def test_galileo_axial_velocity_fig7(galileo):
    """Figs. 6-7: v_z reaches 1.11 m/s; exact - Eq. 85 below 5e-5 m/s
    (measured 4.0e-5: the second-order cos(phi_x) cos(phi_y) loss)."""
    ex = galileo["axial_exact"][:, 2]
    assert abs(ex[-1] - 10.0 / MASS * GALILEO_T) < 1e-4
    assert np.abs(ex - galileo["axial85"][:, 2]).max() <= 5e-5 * MPS
    # under transverse force Eq. 84 captures v_z (4.8e-3 m/s) to 3e-7 m/s; Eq. 85 misses it
    exz = galileo["transverse_exact"][:, 2]
    assert np.abs(exz - galileo["transverse"][:, 2]).max() <= 3e-7 * MPS
    assert np.abs(exz - galileo["transverse85"][:, 2]).max() > 4e-3 * MPS


def test_galileo_attitude_and_estimate(galileo):
    """Attitude vs the full equations: 2.7e-3 rad at the end (phi_z drift), with
    |phi_x|, |phi_y| <= 0.02 rad; the first-order estimate matches within 5 %."""
    ang = galileo["angles"]
    err = rotation_angle_between(dcm_from_euler312(ang), galileo["R_exact"])
    assert np.abs(ang[:, :2]).max() < 0.021
    assert err.max() <= 3e-3 * RAD
    est = attitude_error_estimate(galileo["t"], GALILEO_I, GALILEO_M, GALILEO_W0)
    late = galileo["t"] > 50.0
    assert np.all(np.abs(est[late] - err[late]) <= 0.05 * err[late] + 1e-5)
    assert small_angle_warnings(ang) == []


def test_estimate_on_asymmetric_case():
    """Large asymmetry (I_x - I_y) omega_x omega_y / I_z drift included."""
    I, M, w0, e0 = (1985.0, 2729.0, 4183.0), (-1.253, -1.494, 3.5), (0.0, 0.0, 0.5), (0.0, -0.02, 0.1)
    t = np.linspace(0.0, 300.0, 16)
    est = attitude_error_estimate(t, I, M, w0, e0)
    P = propagate(t, I, w0, torque=M, R0=dcm_from_euler312(np.array(e0)), model="full", rtol=1e-13)
    err = rotation_angle_between(dcm_from_euler312(euler_angles(t, I, M, w0, e0)), P.R_NB)
    assert err[-1] > 0.01
    assert np.all(np.abs(est[1:] - err[1:]) <= 0.03 * err[1:])


def test_small_angle_warnings():
    big = np.array([[0.0, 0.0, 0.0], [0.15, -0.02, 1.0]])
    w = small_angle_warnings(big)
    assert len(w) == 1 and "phi_x" in w[0] and "0.15" in w[0]
    assert small_angle_warnings(big, threshold=0.2) == []
    assert SMALL_ANGLE_THRESHOLD == 0.1
    assert small_angle_warnings(np.array([np.nan, 0.0, 0.0])) != []


def test_boersma_option_close_to_exact():
    """Boersma's approximation (Eqs. 60-61, ~1e-9) changes the Galileo result at the 1e-8 level."""
    t = np.linspace(0.0, GALILEO_T, 11)
    a = euler_angles(t, GALILEO_I, GALILEO_M, GALILEO_W0, fresnel="boersma")
    b = euler_angles(t, GALILEO_I, GALILEO_M, GALILEO_W0)
    assert np.abs(a - b).max() <= 1e-7 * RAD
    va = velocity(t, GALILEO_I, GALILEO_M, GALILEO_F, MASS, GALILEO_W0, fresnel="boersma")
    vb = velocity(t, GALILEO_I, GALILEO_M, GALILEO_F, MASS, GALILEO_W0)
    assert np.abs(va - vb).max() <= 1e-7 * MPS


def test_shapes_and_scalar():
    a = euler_angles(10.0, GALILEO_I, GALILEO_M, GALILEO_W0)
    assert a.shape == (3,)
    v = velocity(np.array([0.0, 10.0]), GALILEO_I, GALILEO_M, GALILEO_F, MASS, GALILEO_W0)
    assert v.shape == (2, 3)
    assert np.abs(v[0]).max() <= 1e-15 * MPS  # initial state (round-off of two-point differences)
    assert abs(a[2] - (GALILEO_W0[2] * 10.0 + 0.5 * 13.5 / 4183.0 * 100.0)) < 1e-14  # Eq. 23


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        (dict(torque=(0.1, 0.1, 0.0)), "nonzero axial torque"),
        (dict(inertia=(3000.0, 2000.0, 2500.0)), "major or the minor"),
        (dict(inertia=(3000.0, -2000.0, 2500.0)), "positive"),
    ],
)
def test_refusals(kwargs, msg):
    args = dict(inertia=GALILEO_I, torque=GALILEO_M)
    args.update(kwargs)
    with pytest.raises(ValueError, match=msg):
        euler_angles([0.0, 1.0], args["inertia"], args["torque"], GALILEO_W0)


def test_velocity_refusals():
    with pytest.raises(ValueError, match="mass"):
        velocity([1.0], GALILEO_I, GALILEO_M, GALILEO_F, 0.0, GALILEO_W0)
    with pytest.raises(ValueError, match="vz"):
        velocity([1.0], GALILEO_I, GALILEO_M, GALILEO_F, MASS, GALILEO_W0, vz="eq86")


@pytest.mark.parametrize(
    "inertia",
    [
        (2000.0, 1000.0, 2999.9),  # flat plate: k -> 1, kappa = lam (1 - k) -> 0
        (2000.0, 2000.0, 3999.99),  # symmetric flat
        (2000.0, 1000.0, 2000.5),  # I_z barely above I_x: k_y -> 0, large k_2
        (3000.0, 2990.0, 100.0),  # slender body spinning about its minor axis
    ],
)
def test_edge_inertias_against_small_angle_integration(inertia):
    M, w0, e0, f = (0.5, -0.8, 10.0), (0.01, -0.02, 0.5), (0.01, 0.02, 0.3), (3.0, -2.0, 5.0)
    t = np.linspace(0.0, 60.0, 31)
    ang = euler_angles(t, inertia, M, w0, e0)
    v = velocity(t, inertia, M, f, 1000.0, w0, e0)
    P = propagate(t, inertia, w0, torque=M, force=f, mass=1000.0, euler0=e0,
                  model="small-angle", rtol=1e-13)
    assert np.abs(ang - P.euler312).max() <= 1e-11 * RAD
    assert np.abs(v - P.velocity).max() <= 1e-10 * np.abs(P.velocity).max()


def test_eq27_reading_for_nonzero_tau0():
    """Eq. 27 as printed, phi = phi_0 exp(-i lam tau^2/2) + ..., misses phi(tau0)
    unless lam tau0^2/2 = 0 mod 2 pi; with phi_0 read as phi(tau0) e^{i lam tau0^2/2}
    (implemented) the torque-free-transverse case is phi(tau0) e^{-i lam (tau^2 - tau0^2)/2}."""
    I, M, w0, e0 = GALILEO_I, (0.0, 0.0, 13.5), (0.0, 0.0, 0.5), (0.01, -0.02, 0.0)
    lam = I[2] / M[2]
    t = np.array([0.0, 30.0, 90.0])
    tau = w0[2] + t / lam
    phi = euler_angles(t, I, M, w0, e0)
    phi = phi[:, 0] + 1j * phi[:, 1]
    phi0 = e0[0] + 1j * e0[1]
    expected = phi0 * np.exp(-0.5j * lam * (tau**2 - w0[2] ** 2))
    assert np.abs(phi - expected).max() <= 1e-15 * RAD
    printed = phi0 * np.exp(-0.5j * lam * tau**2)
    assert abs(printed[0] - phi0) > 1e-3 * RAD


# ---------------------------------------------------------------------------
# final_state_batch: rows equal the scalar path; bad samples become NaN rows
# ---------------------------------------------------------------------------
def _dispersed(rng, K):
    I = np.c_[rng.normal(2985.0, 60.0, K), rng.normal(2729.0, 60.0, K), rng.normal(4183.0, 80.0, K)]
    M = np.c_[rng.normal(-1.253, 0.3, K), rng.normal(-1.494, 0.3, K), rng.normal(13.5, 2.0, K)]
    w0 = np.c_[rng.normal(0.0, 0.01, (K, 2)), rng.normal(3.15 * RPM, 0.02, K)]
    return I, M, w0


def test_final_state_batch_rows_equal_scalar_path():
    rng = np.random.default_rng(11)
    K = 24
    I, M, w0 = _dispersed(rng, K)
    I[3] = (2000.0, 2500.0, 1200.0)  # minor-axis spin
    M[4, 2] = -M[4, 2]  # spin-down (stops before omega_z = 0 at these times)
    f = np.c_[rng.normal(7.66, 1.0, K), rng.normal(-6.428, 1.0, K), rng.normal(10.0, 1.0, K)]
    mass = rng.uniform(1500.0, 2500.0, K)
    e0 = np.c_[rng.uniform(-0.02, 0.02, (K, 2)), rng.uniform(-np.pi, np.pi, K)]
    v0 = rng.uniform(-1.0, 1.0, (K, 3))
    tf = rng.uniform(10.0, 222.0, K)
    tf[4] = 40.0
    out = final_state_batch(tf, I, M, w0, f, mass, e0, v0)
    assert out["errors"] == {}
    for k in range(K):
        a = euler_angles(tf[k], I[k], M[k], w0[k], e0[k])
        v = velocity(tf[k], I[k], M[k], f[k], mass[k], w0[k], e0[k], v0[k])
        w = angular_velocity(np.array([tf[k]]), I[k], M[k], w0[k])[0]
        assert np.abs(out["euler312"][k] - a).max() <= 1e-13 * np.abs(a).max()
        assert np.abs(out["velocity"][k] - v).max() <= 1e-13 * np.abs(v).max()
        assert np.abs(out["omega"][k] - w).max() <= 1e-13 * np.abs(w).max()


def test_final_state_batch_shared_time_eq85_and_estimate():
    rng = np.random.default_rng(12)
    I, M, w0 = _dispersed(rng, 6)
    out = final_state_batch(GALILEO_T, I, M, w0, GALILEO_F, MASS, vz="eq85", estimate=True)
    for k in range(6):
        v = velocity(GALILEO_T, I[k], M[k], GALILEO_F, MASS, w0[k], vz="eq85")
        assert np.abs(out["velocity"][k] - v).max() <= 1e-13 * np.abs(v).max()
        est = attitude_error_estimate(np.array([GALILEO_T]), I[k], M[k], w0[k])[0]
        # common internal grid size for the chunk: same estimate to the Simpson error (~1e-4)
        assert abs(out["attitude_error"][k] - est) <= 2e-3 * est


def test_final_state_batch_bad_samples_are_nan_rows():
    I = np.array([GALILEO_I] * 5, dtype=float)
    M = np.array([GALILEO_M] * 5, dtype=float)
    w0 = np.array([GALILEO_W0] * 5, dtype=float)
    M[1, 2] = 0.0  # M_z = 0
    I[2] = (3000.0, 4183.0, 3500.0)  # intermediate axis
    I[3, 0] = -1.0  # non-positive inertia
    tf = np.array([100.0, 100.0, 100.0, 100.0, -5.0])  # t < 0
    out = final_state_batch(tf, I, M, w0, GALILEO_F, MASS)
    assert sorted(out["errors"]) == [1, 2, 3, 4]
    assert "M_z" in out["errors"][1] and "k_x k_y" in out["errors"][2]
    assert "positive" in out["errors"][3] and "t_final" in out["errors"][4]
    for key in ("omega", "euler312", "velocity"):
        assert np.all(np.isnan(out[key][1:]))
        a = euler_angles(100.0, GALILEO_I, GALILEO_M, GALILEO_W0) if key == "euler312" else None
        if a is not None:
            assert np.abs(out[key][0] - a).max() <= 1e-13 * np.abs(a).max()


def test_final_state_batch_long_horizons():
    """t = 1e2 .. 1e6 s (omega_z grows to ~3e3 rad/s): finite, and equal to the scalar path."""
    for T in (1e2, 1e4, 1e6):
        out = final_state_batch(T, GALILEO_I, GALILEO_M, GALILEO_W0, GALILEO_F, MASS)
        a = euler_angles(T, GALILEO_I, GALILEO_M, GALILEO_W0)
        v = velocity(T, GALILEO_I, GALILEO_M, GALILEO_F, MASS, GALILEO_W0)
        assert np.all(np.isfinite(out["velocity"])) and not out["errors"]
        assert np.abs(out["euler312"][0] - a).max() <= 1e-13 * np.abs(a).max()
        assert np.abs(out["velocity"][0] - v).max() <= 1e-13 * np.abs(v).max()


def test_long_horizon_against_small_angle_integration():
    """At t = 1000 s (|rho| tau^2/2 ~ 900: the steepest-descent branches) the closed forms still solve the model."""
    t = np.linspace(0.0, 1000.0, 9)
    I, M, w0 = GALILEO_I, (-0.2, 0.15, 13.5), GALILEO_W0
    ang = euler_angles(t, I, M, w0)
    v = velocity(t, I, M, GALILEO_F, MASS, w0)
    P = propagate(t, np.array(I), np.array(w0), torque=np.array(M), force=np.array(GALILEO_F), mass=MASS,
                  v0=np.zeros(3), euler0=np.zeros(3), model="small-angle", rtol=1e-13)
    assert np.abs(ang - P.euler312).max() <= 1e-10 * RAD
    assert np.abs(v - P.velocity).max() <= 1e-9 * np.abs(P.velocity).max()


@pytest.mark.parametrize("torque, w0", [((-1.253, -1.494, 13.5), (0.0, 0.0, 0.33)),     # spin-up
                                        ((0.5, 0.2, -13.5), (0.01, 0.0, 0.33)),        # spin-down through 0
                                        ((0.5, 0.2, 13.5), (0.0, 0.01, -0.2))])        # from negative spin
def test_estimate_horizon_matches_grid_size(torque, w0):
    """The horizon past which the attitude error estimate is not computed (thrusting._horizon_for_grid, a
    float bisection) is where thrusting._grid_size (the array version) first exceeds MAX_ESTIMATE_GRID."""
    from rigidspin.analytic import thrusting as th

    P, _bad, _msgs = th._params_arr(GALILEO_I, torque, w0)
    n = th.MAX_ESTIMATE_GRID
    t_h = th._horizon_for_grid(P, n)
    assert th._grid_size(np.array([t_h]), P) <= n < th._grid_size(np.array([t_h * (1 + 1e-9)]), P)


@pytest.mark.parametrize("t", [np.linspace(0.0, GALILEO_T, 57), 100.0])
def test_angles_and_velocity_equal_the_separate_calls(t):
    """angles_and_velocity (one shared evaluation, used by solve) returns exactly what euler_angles and
    velocity return, for array and scalar t, with and without a force."""
    from rigidspin.analytic.thrusting import angles_and_velocity

    e0, v0 = (0.01, -0.02, 0.3), (1.0, 2.0, -0.5)
    a, v = angles_and_velocity(t, GALILEO_I, GALILEO_M, GALILEO_W0, e0, GALILEO_F, 2000.0, v0, vz="full")
    assert np.array_equal(a, euler_angles(t, GALILEO_I, GALILEO_M, GALILEO_W0, e0))
    assert np.array_equal(v, velocity(t, GALILEO_I, GALILEO_M, GALILEO_F, 2000.0, GALILEO_W0, e0, v0))
    a2, v2 = angles_and_velocity(t, GALILEO_I, GALILEO_M, GALILEO_W0, e0)
    assert v2 is None and np.array_equal(a2, a)
    with pytest.raises(ValueError, match="mass must be positive"):
        angles_and_velocity(t, GALILEO_I, GALILEO_M, GALILEO_W0, e0, GALILEO_F, None)
