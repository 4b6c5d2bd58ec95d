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
    angles_and_velocity,
    angular_velocity,
    attitude_error_estimate,
    euler_angles,
    final_state_batch,
    small_angle_warnings,
    velocity,
    velocity_error_estimate,
)
from rigidspin.numerical import propagate
from rigidspin.rotations import dcm_from_euler312, rotation_angle_between

RAD = 1.0  # angles in rad


@pytest.fixture(autouse=True, params=["auto", pytest.param("numpy", marks=pytest.mark.slow)])
def engine(request, monkeypatch):
    """Every check on both engines: "auto" (the compiled trajectory and estimate kernels of _thrusting_nb where
    numba imports, as solve uses them) and the numpy path, the tested reference of those kernels (make sweep; make
    test compares the two engines directly, tests/analytic/test_thrusting_nb.py)."""
    if request.param == "numpy":
        from rigidspin.analytic import thrusting

        monkeypatch.setattr(thrusting, "resolve_engine", lambda engine, *args: "numpy")
    return request.param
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
    t_h = th._horizon_for_grid(th._params(GALILEO_I, torque, w0), n)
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


# ---------------------------------------------------------------------------
# Small-phase regime (weak axial torque, short horizon): the Fresnel forms of Eqs. 9, 27-45, 50-85
# cancel there; the series path (thrusting._taylor_arr) must solve the same model to round-off
# ---------------------------------------------------------------------------
def _sweep_case(rng):
    """lambda = I_z/M_z log-uniform in [1e2, 1e14] s^2 (both signs), |omega_z0| log-uniform in
    [1e-3, 1] rad/s, spin-up, spin-down (a third of those through omega_z = 0), major or minor axis,
    T log-uniform in [1e-4, 1e4] s, shortened until phi_z and the nutation phase stay below 1500 rad
    (integration cost); transverse rates and torques sized so that both move the angles."""
    minor = rng.random() < 0.3
    I1, I2 = rng.uniform(50.0, 150.0, 2)
    I3 = min(I1, I2) * rng.uniform(0.4, 0.9) if minor else max(I1, I2) + rng.uniform(0.05, 0.95) * min(I1, I2)
    w3 = 10 ** rng.uniform(-3.0, 0.0) * rng.choice([-1.0, 1.0])
    up = rng.random() < 0.5
    lam_abs = 10 ** rng.uniform(2.0, 14.0)
    lam = lam_abs * (np.sign(w3) if up else -np.sign(w3))
    T = 10 ** rng.uniform(-4.0, 4.0)
    if not up:
        t_zero = abs(w3) * lam_abs
        T = min(T, (2.0 if rng.random() < 1 / 3 else 0.8) * t_zero)

    def phase(T):  # int |omega_z| dt times (1 + k) <= 2 int |omega_z| dt
        return 2.0 * (abs(w3) * T + T * T / (2.0 * lam_abs))

    while phase(T) > 1500.0:
        T *= 0.5
    wt = 10 ** rng.uniform(-5.0, -2.0)
    w0 = np.r_[rng.uniform(-1.0, 1.0, 2) * wt, w3]
    M = np.r_[rng.uniform(-1.0, 1.0, 2) * np.array([I1, I2]) * 10 ** rng.uniform(-5.0, -2.0) / T, I3 / lam]
    e0 = np.r_[rng.uniform(-1e-3, 1e-3, 2), rng.uniform(-3.0, 3.0)]
    f = rng.uniform(-10.0, 10.0, 3)
    v0 = rng.uniform(-1.0, 1.0, 3) * 10 ** rng.uniform(-6.0, 0.0) * np.abs(f).max() / 100.0 * T
    return (I1, I2, I3), M, w0, e0, f, 100.0, v0, T


#: Agreement with the model (DOP853, rtol 1e-13) over the sweep: angles in rad, velocity relative
#: to the scale |f| T/m + |v0| (measured: <= 3e-13 rad, 1.2e-13 over 150 cases).
SWEEP_RAD = 2e-12 * RAD
SWEEP_REL = 2e-12


def _check_sweep_case(rng):
    inertia, M, w0, e0, f, m, v0, T = _sweep_case(rng)
    t = np.linspace(0.0, T, 5)
    ang, v = angles_and_velocity(t, inertia, M, w0, e0, f, m, v0)
    P = propagate(t, inertia, w0, torque=M, force=f, mass=m, euler0=e0, v0=v0, model="small-angle", rtol=1e-13)
    scale = np.abs(f).max() / m * T + np.abs(v0).max()
    msg = f"I={inertia}, M={M.tolist()}, w0={w0.tolist()}, T={T}"
    assert np.abs(ang[:, :2] - P.euler312[:, :2]).max() <= SWEEP_RAD, msg
    # the rotation angle includes phi_z (exact by Eq. 23), which the integrator carries to ~3e-15 relative
    tol_rot = SWEEP_RAD + 5e-15 * np.abs(ang[:, 2]).max()
    assert rotation_angle_between(dcm_from_euler312(ang), P.R_NB).max() <= tol_rot, msg
    assert np.abs(v - P.velocity).max() <= SWEEP_REL * scale, msg


@pytest.mark.parametrize("block", range(3))
def test_sweep_lambda_and_horizon_against_small_angle_integration(block):
    rng = np.random.default_rng(2024 + block)
    for _ in range(10):
        _check_sweep_case(rng)


@pytest.mark.slow
@pytest.mark.parametrize("block", range(20))
def test_sweep_lambda_and_horizon_slow(block):
    rng = np.random.default_rng(9000 + block)
    for _ in range(25):
        _check_sweep_case(rng)


def test_regression_weak_axial_torque_velocity():
    """The issue's case: lambda = 1e12 s^2, T = 1 ms. Before the series path v(1 ms) came out as
    [0.0236, 0.0933, 0.0002] m/s (311 times the velocity scale off); the model gives
    [3.0e-4, -1.0e-4, 2.0e-4] m/s. With torque x 1e4 and T = 10 ms the error was 7.6e-6 relative."""
    I, f, m, w0 = (80.0, 80.0, 100.0), (3.0, -1.0, 2.0), 10.0, (1e-6, -5e-7, 0.05)
    for M, t in (((2e-11, -1e-11, 1e-10), [0.0, 0.0005, 0.001]), ((2e-7, -1e-7, 1e-6), [0.0, 0.005, 0.01])):
        t = np.array(t)
        v = velocity(t, I, M, f, m, w0)
        P = propagate(t, I, w0, torque=M, force=f, mass=m, model="small-angle", rtol=1e-13)
        scale = np.abs(f).max() / m * t[-1]
        assert np.abs(v - P.velocity).max() <= 1e-14 * scale
        # the body barely turns (omega_z t = 5e-4 rad): v ~ f t/m, [3e-4, -1e-4, 2e-4] m/s at 1 ms
        assert np.allclose(v[-1], np.array(f) / m * t[-1], rtol=1e-3, atol=0)


def test_regression_very_weak_torque_attitude():
    """The issue's attitude case (lambda = 1e16 s^2, t = 0-3 s): phi_x, phi_y were off by 1.1e-8 rad
    while the estimate said 2.4e-12 rad; the closed form must now be its model to round-off, so the
    estimate (a modelling error) stays meaningful."""
    I, M, w0 = (80.0, 70.0, 100.0), (2e-15, -1e-15, 1e-14), (1e-6, -5e-7, 0.05)
    t = np.linspace(0.0, 3.0, 7)
    ang = euler_angles(t, I, M, w0)
    P = propagate(t, I, w0, torque=M, model="small-angle", rtol=1e-13)
    assert np.abs(ang[:, :2] - P.euler312[:, :2]).max() <= 1e-17 * RAD  # angles ~3e-6 rad
    est = attitude_error_estimate(t, I, M, w0)
    Pf = propagate(t, I, w0, torque=M, model="full", rtol=1e-13)
    err = rotation_angle_between(dcm_from_euler312(ang), Pf.R_NB)
    assert est[-1] < 3e-12 and err.max() < 3e-12


def test_series_path_is_continuous_with_the_fresnel_form():
    """The path is chosen per case by its horizon (series where Psi(T) <= Phi_0): the same times evaluated
    with a horizon just inside (series) and just past (Fresnel form) the switch agree with the model, and
    with each other, to round-off (Galileo-like body, tau0 = 2 rad/s, lambda = 310 s^2)."""
    from rigidspin.analytic import thrusting as th

    I, M, w0 = GALILEO_I, GALILEO_M, (0.001, -0.002, 2.0)
    P, _bad, _msgs = th._params_arr(I, M, w0)
    ends = np.linspace(1.0, 400.0, 4000)
    series = np.array([th._taylor_mask(np.array([[0.0, T]]), P)[0, -1] for T in ends])
    k = int(np.argmin(series))  # the first horizon past the switch
    assert 0 < k < ends.size - 1 and series[:k].all() and not series[k:].any()
    tt = np.linspace(0.5 * ends[k - 1], ends[k - 1], 4)
    a_s, v_s = angles_and_velocity(tt, I, M, w0, (0.0, 0.0, 0.0), GALILEO_F, MASS)  # series
    a_f, v_f = angles_and_velocity(np.append(tt, ends[k]), I, M, w0, (0.0, 0.0, 0.0), GALILEO_F, MASS)  # Fresnel
    assert th._taylor_mask(tt[None, :], P).all() and not th._taylor_mask(np.append(tt, ends[k])[None, :], P).any()
    Pn = propagate(tt, I, w0, torque=M, force=GALILEO_F, mass=MASS, model="small-angle", rtol=1e-13)
    # against DOP853 at rtol 1e-13 the limit is the integrator's own error, relative to phi_z (up to 620 rad
    # here): 1.4e-12 rad with scipy 1.17.1 (below 1e-12 with the scipy of 2026-12-15), so 1e-12 rad plus
    # 1e-14 of the angle; the two closed-form paths agree with each other to 1e-12 rad
    for a, v in ((a_s, v_s), (a_f[:-1], v_f[:-1])):
        assert np.all(np.abs(a - Pn.euler312) <= 1e-12 * RAD + 1e-14 * np.abs(Pn.euler312))
        assert np.abs(v - Pn.velocity).max() <= 1e-12 * np.abs(Pn.velocity).max()
    assert np.abs(a_s - a_f[:-1]).max() <= 1e-12 * RAD


# ---------------------------------------------------------------------------
# velocity_error_estimate: first-order velocity error against the full equations
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("f", [(7.660, -6.428, 0.0), (0.0, 0.0, 10.0), GALILEO_F])
def test_velocity_error_estimate_galileo(f):
    """Galileo (Eqs. 86-89), full equations at rtol 1e-13: the estimate tracks the true error
    (measured ratio true/estimate 0.98-1.017 after 50 s; 3.3e-5, 4.0e-5, 5.2e-5 m/s at most)."""
    t = np.linspace(0.0, GALILEO_T, 301)
    v = velocity(t, GALILEO_I, GALILEO_M, f, MASS, GALILEO_W0)
    P = propagate(t, GALILEO_I, GALILEO_W0, torque=GALILEO_M, force=f, mass=MASS, model="full", rtol=1e-13)
    err = np.linalg.norm(v - P.velocity, axis=1)
    est = velocity_error_estimate(t, GALILEO_I, GALILEO_M, GALILEO_W0, (0.0, 0.0, 0.0), f, MASS)
    late = t > 50.0
    assert err.max() > 3e-5 * MPS
    assert np.all(np.abs(err[late] - est[late]) <= 0.03 * err[late])


def test_velocity_error_estimate_random_cases():
    """Seeded thrusting cases of all four kinds (|phi| <= ~0.05 rad): true/estimate ratio per output time
    (measured over 40 cases, 800 times: median 1.00, 90th percentile 1.05, 99th 1.15, range 0.73-1.27)."""
    ratios = []
    for i in range(12):
        rng = np.random.default_rng(500 + i)
        inertia, M, w0, e0, f, v0, T = _random_case(rng, ["up", "down", "through-zero", "minor"][i % 4])
        t = np.linspace(0.0, T, 21)[1:]
        v = velocity(t, inertia, M, f, MASS, w0, e0, v0)
        P = propagate(t, inertia, w0, torque=M, force=f, mass=MASS, R0=dcm_from_euler312(np.array(e0)), v0=v0,
                      model="full", rtol=1e-13)
        est = velocity_error_estimate(t, inertia, M, w0, e0, f, MASS)
        assert np.all(np.isfinite(est))
        ratios.append(np.linalg.norm(v - P.velocity, axis=1) / est)
    r = np.concatenate(ratios)
    assert 0.95 <= np.median(r) <= 1.05
    assert 0.6 <= r.min() and r.max() <= 1.4


def test_estimates_past_the_grid_limit():
    """Past the grid's limit (MAX_ESTIMATE_GRID points) the estimates come from Levin collocation: finite on the
    Galileo case (|phi| <= 0.02 rad), and growing. With ten times its transverse torque (|phi| to 0.2 rad) the
    velocity's series of R does not hold: the velocity error is NaN past the limit (unknown, as before the
    collocation); the attitude estimate (no series) is still computed, the same with and without the force."""
    from rigidspin.analytic import thrusting as th

    th_h = th._horizon_for_grid(th._params(GALILEO_I, GALILEO_M, GALILEO_W0), th.MAX_ESTIMATE_GRID)
    t = np.array([0.0, 0.5 * th_h, 1.01 * th_h, 3.0 * th_h])
    att = attitude_error_estimate(t, GALILEO_I, GALILEO_M, GALILEO_W0)
    vel = velocity_error_estimate(t, GALILEO_I, GALILEO_M, GALILEO_W0, (0.0, 0.0, 0.0), GALILEO_F, MASS)
    assert np.all(np.isfinite(att)) and np.all(np.isfinite(vel)) and att[0] == 0.0 and vel[0] == 0.0
    assert np.all(np.diff(att) > 0) and np.all(np.diff(vel) > 0)
    big_M = (10 * GALILEO_M[0], 10 * GALILEO_M[1], GALILEO_M[2])
    h = th._horizon_for_grid(th._params(GALILEO_I, big_M, GALILEO_W0), th.MAX_ESTIMATE_GRID)
    t = np.array([0.0, 0.5 * h, 1.01 * h])
    assert np.abs(euler_angles(np.linspace(0.0, h, 2001), GALILEO_I, big_M, GALILEO_W0)[:, :2]).max() > 0.1
    att = attitude_error_estimate(t, GALILEO_I, big_M, GALILEO_W0, (0.0, 0.0, 0.0))
    vel = velocity_error_estimate(t, GALILEO_I, big_M, GALILEO_W0, (0.0, 0.0, 0.0), GALILEO_F, MASS)
    assert np.all(np.isfinite(att))
    assert np.isnan(vel[-1]) and np.all(np.isfinite(vel[:2])) and vel[0] == 0.0
    _a, _v = th.error_estimates(t, GALILEO_I, big_M, GALILEO_W0, (0.0, 0.0, 0.0), GALILEO_F, MASS)
    assert np.array_equal(_a, att) and np.isnan(_v[-1]) and np.all(np.isfinite(_v[:2]))
    # within the grid's limit, outside the small-angle regime: the collocation's drift, the grid's velocity error
    t = np.array([0.0, 0.2 * h, 0.4 * h])
    _a, _v = th.error_estimates(t, GALILEO_I, big_M, GALILEO_W0, (0.0, 0.0, 0.0), GALILEO_F, MASS)
    vel = velocity_error_estimate(t, GALILEO_I, big_M, GALILEO_W0, (0.0, 0.0, 0.0), GALILEO_F, MASS,
                                  n_grid=th._grid_size_one(0.4 * h, th._params(GALILEO_I, big_M, GALILEO_W0)))
    assert np.abs(_v - vel).max() <= 1e-12 * vel.max()
    assert np.array_equal(_a, attitude_error_estimate(t, GALILEO_I, big_M, GALILEO_W0, (0.0, 0.0, 0.0)))
    with pytest.raises(ValueError, match="mass"):
        velocity_error_estimate(t, GALILEO_I, GALILEO_M, GALILEO_W0, (0.0, 0.0, 0.0), GALILEO_F, 0.0)


def test_final_state_batch_velocity_estimate_and_small_phase_rows():
    """final_state_batch: the velocity estimate per sample equals the scalar one (common grid: Simpson
    error ~1e-4), and rows in the small-phase regime (the issue's cases) equal the scalar path."""
    rng = np.random.default_rng(13)
    I, M, w0 = _dispersed(rng, 4)
    out = final_state_batch(GALILEO_T, I, M, w0, GALILEO_F, MASS, estimate=True)
    for k in range(4):
        est = velocity_error_estimate(np.array([GALILEO_T]), I[k], M[k], w0[k], (0.0, 0.0, 0.0), GALILEO_F, MASS)[0]
        assert abs(out["velocity_error"][k] - est) <= 2e-3 * est
    assert final_state_batch(GALILEO_T, I, M, w0, estimate=True)["velocity_error"] is None
    Ib = [(80.0, 80.0, 100.0), (80.0, 70.0, 100.0), GALILEO_I]
    Mb = [(2e-11, -1e-11, 1e-10), (2e-15, -1e-15, 1e-14), GALILEO_M]
    wb = [(1e-6, -5e-7, 0.05), (1e-6, -5e-7, 0.05), GALILEO_W0]
    tf, fb = np.array([1e-3, 3.0, 20.0]), (3.0, -1.0, 2.0)
    out = final_state_batch(tf, Ib, Mb, wb, fb, 10.0, estimate=True)
    assert out["errors"] == {} and np.all(np.isfinite(out["velocity_error"]))
    for k in range(3):
        a = euler_angles(tf[k], Ib[k], Mb[k], wb[k])
        v = velocity(tf[k], Ib[k], Mb[k], fb, 10.0, wb[k])
        P = propagate(np.array([tf[k]]), Ib[k], wb[k], torque=Mb[k], force=fb, mass=10.0, model="small-angle",
                      rtol=1e-13)
        assert np.abs(out["euler312"][k] - a).max() <= 1e-13 * np.abs(a).max()
        assert np.abs(out["velocity"][k] - v).max() <= 1e-13 * np.abs(v).max()
        assert np.abs(out["velocity"][k] - P.velocity[0]).max() <= 1e-13 * np.abs(fb).max() / 10.0 * tf[k]
