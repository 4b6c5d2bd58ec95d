"""The numerical reference against motions with a known answer and against invariants."""

import numpy as np
import pytest

import rigidspin
from rigidspin.numerical import propagate
from rigidspin.rotations import axis_angle_dcm, rot_z, rotation_angle_between

RAD = 1.0  # attitude errors are rotation angles in rad
RAD_S = 1.0


def test_torque_free_sphere_is_uniform_rotation():
    # Sphere, no torque: omega constant, R_NB(t) = R0 exp(skew(omega0) t).
    rng = np.random.default_rng(10)
    w = rng.normal(size=3) * 0.5
    R0 = axis_angle_dcm(rng.normal(size=3), 0.7)
    t = np.linspace(0, 200, 41)
    p = propagate(t, [5.0, 5.0, 5.0], w, R0=R0)
    R_ref = R0 @ axis_angle_dcm(w / np.linalg.norm(w), np.linalg.norm(w) * t)
    assert np.max(np.abs(p.omega - w)) < 1e-14 * RAD_S
    assert np.max(rotation_angle_between(p.R_NB, R_ref)) < 1e-10 * RAD


def test_single_axis_spin_up():
    # omega along axis 3 and torque along axis 3: omega_3 = r0 + M t / I3,
    # rotation about 3 by r0 t + M t^2 / (2 I3); with an axial force the
    # velocity grows along the inertial 3 axis: v = f t / m.
    I, r0, M, f, m = np.array([3.0, 2.0, 4.0]), 0.3, 0.5, 2.0, 10.0
    t = np.linspace(0, 100, 21)
    p = propagate(t, I, [0, 0, r0], torque=[0, 0, M], force=[0, 0, f], mass=m)
    assert np.max(np.abs(p.omega[:, 2] - (r0 + M * t / I[2]))) < 1e-12 * RAD_S
    assert np.max(np.abs(p.omega[:, :2])) == 0.0
    ang = r0 * t + M * t**2 / (2 * I[2])
    assert np.max(rotation_angle_between(p.R_NB, rot_z(ang))) < 1e-10 * RAD
    assert np.max(np.abs(p.velocity - np.outer(f * t / m, [0, 0, 1]))) < 1e-12


def test_rotating_torque_on_a_sphere():
    # Sphere: omega' = M(t)/I with M = m [cos(rate t + ph), sin(rate t + ph), 0].
    I, (m, rate, ph) = 2.0, (0.3, 0.7, 0.4)
    w0 = np.array([0.1, -0.2, 0.5])
    t = np.linspace(0, 50, 26)
    p = propagate(t, [I, I, I], w0, torque_rotating=(m, rate, ph))
    ref = w0 + (m / (I * rate)) * np.stack(
        [np.sin(rate * t + ph) - np.sin(ph), np.cos(ph) - np.cos(rate * t + ph), 0 * t], axis=-1)
    assert np.max(np.abs(p.omega - ref)) < 1e-12 * RAD_S


def test_torque_free_asymmetric_invariants():
    I = np.array([2985.0, 2729.0, 4183.0])
    w0 = np.array([0.05, -0.03, 0.33])
    t = np.linspace(0, 2000, 201)
    p = propagate(t, I, w0)
    T = 0.5 * np.sum(I * p.omega**2, axis=1)
    H_B = I * p.omega
    H_N = np.einsum("nij,nj->ni", p.R_NB, H_B)
    assert np.max(np.abs(T / T[0] - 1)) < 1e-11
    assert np.max(np.abs(np.linalg.norm(H_B, axis=1) / np.linalg.norm(H_B[0]) - 1)) < 1e-11
    # the inertial direction (and size) of H is conserved
    assert np.max(np.linalg.norm(H_N - H_N[0], axis=1)) / np.linalg.norm(H_N[0]) < 1e-10
    # R stays orthonormal
    assert np.max(np.abs(np.einsum("nji,njk->nik", p.R_NB, p.R_NB) - np.eye(3))) < 1e-14


def test_angular_momentum_growth_bound():
    # Tsiotras & Longuski Lemma 4.1: |H(t)| <= |H0| + |M| t.
    rng = np.random.default_rng(11)
    for _ in range(5):
        I = rng.uniform(1, 3, 3)
        I[2] = rng.uniform(max(abs(I[0] - I[1]), 0.5), I[0] + I[1])
        M = rng.normal(size=3)
        w0 = rng.normal(size=3)
        t = np.linspace(0, 30, 61)
        p = propagate(t, I, w0, torque=M)
        H = np.linalg.norm(I * p.omega, axis=1)
        assert np.all(H <= np.linalg.norm(I * w0) + np.linalg.norm(M) * t + 1e-12)


def test_dzhanibekov_flip():
    # Spin about the intermediate axis with a tiny perturbation flips over:
    # omega_2 reverses sign (torque-free, energy conserved).
    I = np.array([1.0, 2.0, 3.0])
    t = np.linspace(0, 60, 601)
    p = propagate(t, I, [1e-3, 1.0, 0.0])
    assert p.omega[0, 1] == 1.0
    assert np.min(p.omega[:, 1]) < -0.99
    T = 0.5 * np.sum(I * p.omega**2, axis=1)
    assert np.max(np.abs(T / T[0] - 1)) < 1e-11


@pytest.mark.parametrize("name", ["galileo-spinup", "tsiotras-longuski", "romano-theorem3"])
def test_default_tolerance_agrees_with_tighter_run(name):
    # Issue 2: default rtol agrees with a 10x tighter run to <= 1e-10 (rad, rad/s, m/s).
    c = rigidspin.example(name)
    kw = dict(torque=c.torque_body, torque_rotating=c.torque_rotating, R0=c.R0,
              force=c.force_body, mass=c.mass, v0=c.v0 if c.force_body is not None else None)
    a = propagate(c.t, c.inertia, c.omega0, **kw)
    b = propagate(c.t, c.inertia, c.omega0, rtol=1e-13, **kw)
    assert np.max(np.abs(a.omega - b.omega)) < 1e-10 * RAD_S
    assert np.max(rotation_angle_between(a.R_NB, b.R_NB)) < 1e-10 * RAD
    if a.velocity is not None:
        assert np.max(np.abs(a.velocity - b.velocity)) < 1e-10


def test_spinup_model_has_linear_omega3():
    # Tsiotras & Longuski Eq. 3: omega_3 = omega_30 + M3 t / I3 in the "spinup" model.
    c = rigidspin.example("tsiotras-longuski")
    p = propagate(c.t, c.inertia, c.omega0, torque=c.torque_body, model="spinup")
    assert np.max(np.abs(p.omega[:, 2] - (c.omega0[2] + c.torque_body[2] * c.t / c.inertia[2]))) < 1e-12


def test_small_angle_model_matches_full_for_symmetric_spin():
    # With zero transverse rate and torque the small-angle model is exact:
    # phi_x = phi_y = 0 and phi_z = r0 t + M t^2 / (2 I3) (Beck & Longuski Eq. 23).
    t = np.linspace(0, 10, 11)
    p = propagate(t, [2.0, 2.0, 3.0], [0, 0, 0.4], torque=[0, 0, 0.6], model="small-angle")
    assert np.max(np.abs(p.euler312[:, 2] - (0.4 * t + 0.6 * t**2 / 6.0))) < 1e-12
    assert np.max(np.abs(p.euler312[:, :2])) == 0.0


def test_bad_arguments():
    with pytest.raises(ValueError):
        propagate([0, 1], [1, 1, 1], [0, 0, 1], model="magic")
    with pytest.raises(ValueError):
        propagate([-1, 1], [1, 1, 1], [0, 0, 1])


def test_horizon_beyond_the_revolution_limit_is_refused():
    # |omega| <= (|I omega0| + |M| T) / min(I) = 1 rad/s: 1e7 s is ~1.6e6 revolutions
    with pytest.raises(ValueError, match=r"would cover up to 1.6e\+06 revolutions .* limit of 1e\+06"):
        propagate([0.0, 1e7], [50.0, 40.0, 30.0], [0.0, 0.0, 1.0])
    p = propagate([0.0, 10.0], [50.0, 40.0, 30.0], [0.0, 0.0, 1.0], max_revolutions=2.0)
    assert p.omega.shape == (2, 3)
    with pytest.raises(ValueError, match="revolutions"):
        propagate([0.0, 13.0], [50.0, 40.0, 30.0], [0.0, 0.0, 1.0], max_revolutions=2.0)
