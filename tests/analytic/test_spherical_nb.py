"""The compiled k < 10 kernel (analytic/_spherical_nb.py) equals the numpy batch path to round-off.

Reference: ``engine="numpy"`` of :func:`spherical.sphere_batch` / :func:`spherical.attitude_batch`
(itself equal to the scalar solutions, tests/analytic/test_batch_exact.py, which are checked
against DOP853 and mpmath in test_spherical.py). Tolerances: attitude 1e-14 rad + 1e-16 x
(angle turned), omega 1e-15 relative to max |omega|; seeded dispersions through every branch
(torque-free, rate along the torque, k < 10 with each layout of the points about the stepped
middle, k >= 10), final states and N = 5 grids; Theorems 2-4 through solve_batch.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import rigidspin
from rigidspin.analytic import spherical
from rigidspin.batch import solve_batch
from rigidspin.rotations import rotation_angle_between

pytest.importorskip("numba")

from rigidspin.analytic import _spherical_nb as nb  # noqa: E402

RAD = 1.0


def _close(t, w0, R_a, R_b, w_a=None, w_b=None, w_dot=None):
    t = np.atleast_1d(t)
    wmax = np.linalg.norm(w0, axis=-1) + np.linalg.norm(w_dot, axis=-1) * np.abs(t).max()
    turned = wmax[:, None] * np.abs(t)[None, :]  # upper bound of the angle turned, rad
    att = rotation_angle_between(R_a, R_b)
    assert np.all(np.isfinite(att))
    assert np.all(att <= 1e-14 * RAD + 1e-16 * turned), att.max()
    if w_a is not None:
        scale = np.abs(w_b).max(axis=(1, 2), keepdims=True)
        assert np.all(np.abs(w_a - w_b) <= 1e-15 * scale)
    return float(att.max())


def test_plan_equals_numpy():
    """Radius X(k) and term count of the 1/x expansion: identical to spherical._asym_plan."""
    rng = np.random.default_rng(11)
    fc = np.empty(nb._NCOEF, complex)
    gc = np.empty(nb._NCOEF, complex)
    for k in np.concatenate([rng.uniform(1e-3, 10.0, 400), np.geomspace(1e-6, 9.999, 60)]):
        X, nt = nb._plan(float(k), fc, gc)
        assert (X, nt) == spherical._asym_plan(float(k)), k
        f, g = spherical._asym_coeffs(float(k))
        np.testing.assert_allclose(fc[:nt], f[:nt], rtol=4e-16, atol=0)
        np.testing.assert_allclose(gc[:nt], g[:nt], rtol=4e-16, atol=0)


def test_plan_rejection_premise():
    """_plan rejects a radius as soon as both parts of the term grow past n0 = max(2, ceil(mu)); that
    every later term is then larger rests on the ratios |f_n / f_{n-1}|, |g_n / g_{n-1}| of the
    recurrence not decreasing from n0 on (here in logs, from the magnitude recurrences, k up to 10), and
    the plans equal numpy's on 3,000 more k (the rule rejects radii about 20 terms sooner)."""
    for k in np.concatenate([np.linspace(1e-6, 10.0, 4001), np.geomspace(1e-8, 1e-3, 50)]):
        mu = 0.25 * k * k
        n = np.arange(1, nb._NCOEF)
        c = np.hypot(-2.0 * n + 1.0, mu)  # |i mu - 2n + 1|
        lg = np.log(0.5 * k) + np.concatenate([[0.0], np.cumsum(np.log(np.hypot(mu, 2.0 * n)) + np.log(c)
                                                                - np.log(2.0 * n))])
        lf = np.concatenate([[0.0], np.log(k) + np.log(c) + lg[:-1] - np.log(4.0 * n)])
        n0 = max(2, int(np.ceil(mu)))
        assert np.diff(np.diff(lg)[n0 - 1:]).min() >= -1e-12, k
        assert np.diff(np.diff(lf)[n0 - 1:]).min() >= -1e-12, k
    rng = np.random.default_rng(12)
    fc = np.empty(nb._NCOEF, complex)
    gc = np.empty(nb._NCOEF, complex)
    for k in rng.uniform(1e-3, 9.999, 3000):
        assert nb._plan(float(k), fc, gc) == spherical._asym_plan(float(k)), k


def _k_below_10(rng, K, x0, x1, T):
    """omega0, omega_dot with k = g / sqrt(U) in (0.05, 9.9) and x = s / sqrt(U) going from about
    x0 to x1 over [0, T] (s = r0 + U t; torque along a random axis)."""
    k = rng.uniform(0.05, 9.9, K)
    xa = x0 + rng.uniform(-0.5, 0.5, K)
    xb = x1 + rng.uniform(-0.5, 0.5, K)
    U = ((xb - xa) / T) ** 2
    sgn = np.sign(xb - xa)
    u = rng.normal(size=(K, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(u, rng.normal(size=(K, 3)))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    sq = np.sqrt(U)
    w0 = (xa * sq * sgn)[:, None] * u + (k * sq)[:, None] * v
    return w0, (U * sgn)[:, None] * u


@pytest.mark.parametrize("n", [1, 5])
@pytest.mark.parametrize("layout", [(-0.3, 25.0), (2.0, 5.0), (-4.0, 3.0), (30.0, -30.0), (-25.0, -40.0),
                                    (40.0, 60.0), (-12.0, 0.5), (9.5, 20.0), (-9.5, 20.0), (5.0, -20.0)])
def test_k_below_10_layouts(layout, n):
    """k < 10 route: points inside the middle only, crossing it either way, one side only; the
    middle walked from x = 0 or from an end +-X of it on either side."""
    rng = np.random.default_rng(abs(hash(layout)) % 2**32)
    T = 50.0
    w0, wd = _k_below_10(rng, 300, *layout, T)
    t = np.array([T]) if n == 1 else np.linspace(0.0, T, n)
    R0 = rigidspin.rotations.axis_angle_dcm(np.array([0.0, 0.6, 0.8]), 0.7)
    Ra, ba = spherical.attitude_batch(t, w0, wd, R0, engine="numba")
    Rb, bb = spherical.attitude_batch(t, w0, wd, R0, engine="numpy")
    assert not ba.any() and not bb.any()
    _close(t, w0, Ra, Rb, w_dot=wd)


def _sphere_params(rng, K, branch):
    I = rng.uniform(5.0, 50.0, K)
    w0 = rng.normal(0.0, 0.1, (K, 3))
    M = rng.normal(0.0, 0.5, (K, 3))
    if branch == "free":
        M *= 1e-22
    elif branch == "parallel":
        w0 = M * rng.uniform(-0.5, 0.5, (K, 1))
    elif branch == "adiabatic":
        M *= 1e-6  # k = g / sqrt(U) >= 10 (rows below dropped)
        U = np.linalg.norm(M, axis=1) / I
        keep = np.linalg.norm(np.cross(w0, M), axis=1) / np.linalg.norm(M, axis=1) / np.sqrt(U) >= 10.0
        I, M, w0 = I[keep], M[keep], w0[keep]
    return I, M, w0


@pytest.mark.parametrize("n", [1, 5])
@pytest.mark.parametrize("branch", ["free", "parallel", "oblique", "adiabatic", "mixed"])
def test_sphere_batch_branches(branch, n):
    rng = np.random.default_rng(["free", "parallel", "oblique", "adiabatic", "mixed"].index(branch) + 10 * n)
    K = 200
    if branch == "mixed":
        parts = [_sphere_params(rng, K // 4, b) for b in ("free", "parallel", "oblique", "adiabatic")]
        I, M, w0 = (np.concatenate([p[i] for p in parts]) for i in range(3))
    else:
        I, M, w0 = _sphere_params(rng, K, branch)
    T = 200.0
    t = np.array([T]) if n == 1 else np.linspace(0.0, T, n)
    U = np.linalg.norm(M, axis=1) / I
    k = np.linalg.norm(np.cross(w0, M), axis=1) / np.linalg.norm(M, axis=1) / np.sqrt(U)
    if branch == "oblique":
        assert np.all(k < 10.0)
    if branch == "adiabatic":
        assert np.all(k >= 10.0)
    oa, Ra, ba = spherical.sphere_batch(t, I, M, w0, engine="numba")
    ob, Rb, bb = spherical.sphere_batch(t, I, M, w0, engine="numpy")
    assert not ba.any() and not bb.any()
    _close(t, w0, Ra, Rb, oa, ob, M / I[:, None])


def test_auto_engine_and_validation():
    case = rigidspin.example("romano-sphere")
    rng = np.random.default_rng(3)
    I = np.full(20, float(case.inertia.mean()))
    M = case.torque_at_zero + 0.05 * rng.normal(size=(20, 3))
    w0 = case.omega0 + 0.05 * rng.normal(size=(20, 3))
    auto = spherical.sphere_batch([100.0], I, M, w0)
    comp = spherical.sphere_batch([100.0], I, M, w0, engine="numba")
    assert np.array_equal(auto[1], comp[1])  # auto is the compiled path where numba imports
    with pytest.raises(ValueError, match="engine must be"):
        spherical.sphere_batch([100.0], I, M, w0, engine="fortran")


def test_phase_too_large_flagged():
    """A phase of 2**52 rad or more: the compiled path flags the case (NaN), the others stand."""
    w0 = np.array([[0.3, 0.1, 0.2], [0.3, 0.1, 0.2]])
    wd = np.array([[1e-3, 0.0, 0.0], [1e-3, 0.0, 0.0]])
    R, bad = spherical.attitude_batch([1e10], w0[:1], wd[:1], engine="numba")
    assert bad.all() and np.all(np.isnan(R))
    R, bad = spherical.attitude_batch([100.0], w0, wd, engine="numba")
    assert not bad.any() and np.all(np.isfinite(R))


@pytest.mark.parametrize("n", [1, 5])
@pytest.mark.parametrize("name, sig", [
    ("romano-theorem2", {"omega0": [0.01, 0.01, 0.1], "torque": [0.0, 0.0, 0.2]}),
    ("romano-theorem3", {"omega0": [0.01, 0.01, 0.0]}),
    ("romano-theorem4", {"omega0": [0.005, 0.005, 0.0], "torque": [0.02, 0.02, 0.0]}),
    ("romano-sphere", {"omega0": [0.05, 0.05, 0.05], "torque": [0.05, 0.05, 0.05]}),
])
def test_theorems_through_solve_batch(name, sig, n, monkeypatch):
    """solve_batch "exact" (auto: the compiled kernel inside attitude_batch) against the numpy path;
    I1 = I2 kept (omega0 and the torque dispersed)."""
    case = rigidspin.example(name)
    t = case.t[-1:] if n == 1 else np.linspace(0.0, float(case.t[-1]), n)
    case = case.replace(t=t)
    rng = np.random.default_rng(len(name) + n)
    fld = {"omega0": "omega0", "torque": "torque_body"}
    p = {f: getattr(case, fld[f]) + np.asarray(s) * rng.normal(size=(100, 3)) for f, s in sig.items()}
    a = solve_batch(case, "exact", **p)
    monkeypatch.setattr(spherical, "_engine", lambda engine, *args: "numpy")
    b = solve_batch(case, "exact", **p)
    assert a.ok.all() and b.ok.all()
    wd = np.zeros((100, 3)) if "torque" not in p else p["torque"] / np.min(case.inertia)
    _close(t, a.omega[:, 0], a.R_NB, b.R_NB, a.omega, b.omega, wd)


@pytest.mark.parametrize("n", [1, 5])
def test_threaded_kernel_is_bitwise_the_serial_kernel(n):
    """The k < 10 kernel with the cases shared among numba's threads (blocks of nb._BLOCK) gives the
    one-thread loop's W and flags bit for bit, for every thread count (no reduction across cases)."""
    numba = pytest.importorskip("numba")
    rng = np.random.default_rng(30 + n)
    K = 3 * nb._BLOCK + 17  # a last, partial block
    k = rng.uniform(0.05, 9.9, K)
    U = 10.0 ** rng.uniform(-4.0, -1.0, K)
    r0 = rng.uniform(-30.0, 30.0, K) * np.sqrt(U)
    g2 = k * k * U
    r0[-1] = 1e30  # a phase of 2**52 rad or more: flagged
    t = np.array([50.0]) if n == 1 else np.linspace(0.0, 50.0, n)
    z = np.zeros(K)
    args = (t, r0, z, g2, z, U, z, np.sqrt(g2 / U))
    W1, b1 = nb.propagator_chi_batch(*args, threads=False)
    assert b1[-1] and not b1[:-1].any() and np.all(np.isfinite(W1[:-1]))
    n0 = numba.get_num_threads()
    try:
        for m in sorted({1, n0}):
            numba.set_num_threads(m)
            W, b = nb.propagator_chi_batch(*args)
            assert W.tobytes() == W1.tobytes() and b.tobytes() == b1.tobytes(), m
    finally:
        numba.set_num_threads(n0)


def test_origin_and_arg_gamma_equal_numpy():
    """The kernel's Phi_+(0), N (``_origin``) and Im ln Gamma (``_arg_gamma``): the numpy
    reference's operations (spherical._origin_column, _arg_gamma, checked against mpmath in
    test_spherical.py), equal within 2 ulp-level units (4e-16 absolute)."""
    rng = np.random.default_rng(43)
    mu = np.concatenate([[0.0, 1e-300, 24.99], 0.25 * rng.uniform(0.0, 10.0, 400) ** 2])
    ml = mu * rng.uniform(-1e-16, 1e-16, mu.size)
    for x0 in (0.5, 1.0):
        h, lo = spherical._arg_gamma(x0, (0.5 * mu, 0.5 * ml))
        for j in range(mu.size):
            gh, gl = nb._arg_gamma(x0, 0.5 * mu[j], 0.5 * ml[j])
            assert abs((gh - h[j]) + (gl - lo[j])) <= 4e-16, (x0, mu[j])
    a, b, na, nbc = spherical._origin_column((mu, ml))
    for j in range(mu.size):
        ka, kb, kna, knb = nb._origin(mu[j], ml[j])
        assert abs(ka - a[j]) <= 4e-16 and abs(kb - b[j]) <= 4e-16, mu[j]
        assert abs(kna - na[j]) <= 4e-16 and abs(knb - nbc[j]) <= 4e-16, mu[j]


@pytest.mark.parametrize("n", [1, 7, 700])
def test_single_case_route_is_bitwise_the_batch_of_one(n):
    """A single solve's compiled route (nb.attitude_one: set-up, W_chi and finish in one call; from
    _THREADED_POINTS times on, its asymptotic points on numba's threads) gives
    attitude_batch's result for that case bit for bit, and None exactly where the batch leaves the case to the
    numpy path (not covered: torque-free, rate along the torque, k >= 10, bad inputs) or flags its phase."""
    assert (n >= nb._THREADED_POINTS) == (n == 700)  # 700 times take the threaded branch, the others not
    rng = np.random.default_rng(70 + n)
    t = np.array([40.0]) if n == 1 else np.linspace(0.0, 40.0, n)
    R0 = rigidspin.rotations.dcm_from_quaternion(rng.normal(size=4) / 2.0)
    cases = []
    for _ in range(60):
        w0 = rng.normal(size=3) * 10.0 ** rng.uniform(-3, 1)
        m = rng.normal(size=3) * 10.0 ** rng.uniform(-6, 0)
        cases.append((w0, m, 10.0 ** rng.uniform(-1, 3)))
    w = rng.normal(size=3)
    cases += [(w, np.zeros(3), 1.0), (w, 3.0 * w, 2.0), (np.array([1e12, 0, 0]), np.array([0, 1e-3, 0]), 1.0),
              (np.array([0.0, 1e-20, 0.0]), np.array([0.0, 0.0, 1e3]), 1.0), (w, w[::-1] * 1e-30, 1.0)]
    seen = set()
    for w0, m, I in cases:
        Rb, covered, bad = nb.attitude_batch(t, w0[None], m[None], np.array([I]), R0)
        R1 = nb.attitude_one(t, w0, m, I, R0)
        if covered[0] and not bad[0]:
            assert R1 is not None and R1.tobytes() == Rb[0].tobytes()
            seen.add("computed")
        else:
            assert R1 is None
            seen.add("flagged" if covered[0] else "not covered")
    assert {"computed", "not covered"} <= seen


def test_threaded_body_step_is_the_serial_one():
    """The body step of Theorems 2, 3 and 5 (body_from_sphere) from _THREADED_POINTS times on runs its times in
    chunks on numba's threads: byte for byte the serial step of the same times taken in pieces below the
    threshold, for both phase forms (Theorem 2's k (a t + b t^2) and a t)."""
    rng = np.random.default_rng(75)
    n = 700
    assert n >= nb._THREADED_POINTS > 200
    t = np.sort(rng.uniform(0.0, 500.0, n))
    q = rng.normal(size=(n, 4))
    R_NS = rigidspin.rotations.dcm_from_quaternion(q / np.linalg.norm(q, axis=1)[:, None])
    kw = dict(p0=0.3, q0=-0.7, r0=2.5, u1=1e-3, u2=-2e-3, rd=4e-3)
    for form in (dict(a=(0.37, 1.1e-17)), dict(a=0.21, b=(1.3e-3, -4e-20), k=(0.9, 2e-17))):
        om, R = nb.body_from_sphere(t, R_NS, **kw, **form)
        for j in range(0, n, 200):
            om1, R1 = nb.body_from_sphere(t[j:j + 200], R_NS[j:j + 200], **kw, **form)
            assert om1.tobytes() == om[j:j + 200].tobytes() and R1.tobytes() == R[j:j + 200].tobytes()


_CONCURRENT = """
import concurrent.futures, sys
import numpy as np
import rigidspin

cases = []
for name in ("romano-theorem3", "romano-sphere", "romano-theorem2"):
    c = rigidspin.example(name)
    cases.append(c.replace(t=np.linspace(0.0, c.t[-1], 700)))
want = [rigidspin.solve(c, "exact").R_NB.tobytes() for c in cases]

def run(k):
    return all(rigidspin.solve(c, "exact").R_NB.tobytes() == w for _ in range(15) for c, w in zip(cases, want))

with concurrent.futures.ThreadPoolExecutor(2) as ex:
    sys.exit(0 if all(ex.map(run, range(2))) else 3)
"""


def test_threaded_single_solves_from_two_python_threads():
    """One solve of _THREADED_POINTS times or more launches numba's threads (the sphere's asymptotic points and
    finish, Theorems 2, 3 and 5's body step): from two Python threads at once, under numba's workqueue layer
    (which aborts the process on concurrent launches; measured: it did, before these launches took the shared
    PARALLEL_LOCK), each solve runs to the bytes of the same solve alone."""
    env = {**os.environ, "NUMBA_THREADING_LAYER": "workqueue", "RIGIDSPIN_ENGINE": "numba"}
    r = subprocess.run([sys.executable, "-c", _CONCURRENT], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
