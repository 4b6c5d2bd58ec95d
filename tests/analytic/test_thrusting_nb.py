"""The compiled final states (analytic/_thrusting_nb.py) equal the numpy path to round-off.

The numpy path (``final_state_batch(..., engine="numpy")``) is the reference: it is checked
against DOP853 integration in test_thrusting.py. Here every branch it has is swept with a
seeded generator and the compiled rows must agree within

* omega: 1e-14 relative (to the row's largest component),
* 3-1-2 angles: 1e-13 rad,
* velocity: 1e-13 of the velocity scale ``|f| T / m`` (m/s);

the special functions the kernel re-implements are compared point by point with the numpy
functions of rigidspin.special on each of their branches (relative tolerances stated there).
"""

from __future__ import annotations

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from rigidspin.analytic import _thrusting_nb as nb  # noqa: E402
from rigidspin.analytic import thrusting  # noqa: E402
from rigidspin.analytic.thrusting import final_state_batch  # noqa: E402
from rigidspin.special import chirp  # noqa: E402
from rigidspin.special.fresnel import exp_i_pi_half_sq, fresnel_e, fresnel_tail  # noqa: E402

pytestmark = pytest.mark.skipif(not nb.available(), reason="compiled scipy bindings not usable on this platform")

OMEGA_REL = 1e-14
ANGLE_RAD = 1e-13
VEL_REL = 1e-13  # of |f| T / m
#: and, on the step series' rows, 64 ulp of |v| itself: both paths carry v0 through every step (the numpy path
#: as affine maps, the kernel step by step), so where |f| T / m is far below |v0| (a weak axial force) their
#: roundings of v0-sized numbers differ by a few ulp of |v| (measured: up to 15 ulp over 99 steps)
VEL_ULPS = 64.0


def _sweep(rng, K):
    """K random cases, one kind per row: spin-up, spin-down, minor-axis spin; forces of every direction."""
    kind = rng.integers(0, 3, K)  # 0 up, 1 down, 2 minor axis (spun up or down)
    I12 = rng.uniform(1500.0, 3500.0, (K, 2))
    I3 = np.where(kind == 2, I12.min(1) * rng.uniform(0.4, 0.9, K), I12.max(1) * rng.uniform(1.05, 1.6, K))
    I = np.c_[I12, I3]
    Mz = rng.uniform(3.0, 25.0, K) * np.where((kind == 1) | ((kind == 2) & (rng.random(K) < 0.5)), -1.0, 1.0)
    M = np.c_[rng.normal(0.0, 1.0, (K, 2)), Mz]
    w0 = np.c_[rng.normal(0.0, 0.02, (K, 2)), rng.uniform(0.1, 1.2, K)]
    # spin-down: stop before omega_z = 0 on most rows, through it on some
    T = rng.uniform(20.0, 300.0, K)
    down = Mz < 0
    T = np.where(down, rng.uniform(0.2, 1.9, K) * w0[:, 2] * I3 / np.abs(Mz), T)
    e0 = np.c_[rng.normal(0.0, 0.01, (K, 2)), rng.uniform(-3.0, 3.0, K)]
    v0 = rng.normal(0.0, 1.0, (K, 3))
    fdir = rng.integers(0, 3, K)  # 0 transverse, 1 axial, 2 both
    f = rng.normal(0.0, 10.0, (K, 3))
    f[fdir == 0, 2] = 0.0
    f[fdir == 1, :2] = 0.0
    m = rng.uniform(500.0, 3000.0, K)
    return T, I, M, w0, f, m, e0, v0


def _taylor_rows(rng, K):
    """Cases that thrusting._taylor_mask sends to the series path: spin-down stopping before omega_z = 0
    (the phase the horizon adds is below the start's) and a weak spin-up over a short horizon."""
    I = np.c_[rng.uniform(2000.0, 3000.0, (K, 2)), rng.uniform(4000.0, 5000.0, K)]
    up = np.arange(K) % 4 == 0
    Mz = np.where(up, rng.uniform(0.05, 0.2, K), -rng.uniform(3.0, 25.0, K))
    M = np.c_[rng.normal(0.0, 0.5, (K, 2)), Mz]
    w0 = np.c_[rng.normal(0.0, 0.01, (K, 2)), rng.uniform(0.5, 1.5, K)]
    T = np.where(up, rng.uniform(1.0, 10.0, K), rng.uniform(0.1, 0.9, K) * w0[:, 2] * I[:, 2] / np.abs(Mz))
    return T, I, M, w0


def _assert_equal_rows(a, b, T, f, m):
    om_scale = np.max(np.abs(b["omega"]), axis=1)
    assert np.all(np.isfinite(a["omega"]) == np.isfinite(b["omega"]))
    ok = np.isfinite(b["omega"][:, 0])
    d_om = np.max(np.abs(a["omega"][ok] - b["omega"][ok]), axis=1) / om_scale[ok]
    assert d_om.max() <= OMEGA_REL, d_om.max()
    d_ang = np.abs(a["euler312"][ok] - b["euler312"][ok]).max()
    assert d_ang <= ANGLE_RAD * 1.0, d_ang
    if b["velocity"] is not None:
        scale = (np.linalg.norm(np.broadcast_to(f, (len(ok), 3)), axis=1) * T / m)[ok]
        d_v = np.max(np.abs(a["velocity"][ok] - b["velocity"][ok]), axis=1)
        tol = VEL_REL * scale + VEL_ULPS * np.finfo(float).eps * np.max(np.abs(b["velocity"][ok]), axis=1)
        assert np.all(d_v <= tol), np.max(d_v / tol)
    assert a["errors"] == b["errors"]


def _status(T, I, M, w0, f, m, e0, v0, vz="full"):
    """The kernel's own per-case verdict: 0 compiled, 1 left to the numpy path."""
    K = len(T)
    args = [np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), s))
            for v, s in ((T, (K,)), (I, (K, 3)), (M, (K, 3)), (w0, (K, 3)), (e0, (K, 3)), (v0, (K, 3)),
                         (f, (K, 3)), (m, (K,)))]
    out = np.empty((K, 9))
    st = np.empty(K, dtype=np.int8)
    nb._batch(*args, True, vz == "full", nb._tables(), out, st)
    return st


# eq85 differs from full in v_z only (one line of each path): make test keeps full, make sweep both
@pytest.mark.parametrize("vz", ["full", pytest.param("eq85", marks=pytest.mark.slow)])
def test_sweep_equals_numpy_path(vz):
    rng = np.random.default_rng(20261215 + (vz == "eq85"))
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 600)
    a = final_state_batch(T, I, M, w0, f, m, e0, v0, vz=vz, engine="numba")
    b = final_state_batch(T, I, M, w0, f, m, e0, v0, vz=vz, engine="numpy")
    _assert_equal_rows(a, b, T, f, m)
    st = _status(T, I, M, w0, f, m, e0, v0, vz)
    P, _bad, _msgs = thrusting._params_arr(I, M, w0)
    taylor = thrusting._taylor_mask(T[:, None], P)[:, 0]
    # the series rows (most spin-down rows that stop before omega_z = 0) by the kernel's own step series, the
    # others by its Fresnel form: nearly all of each (the rest, where the constants at tau0 need chirp's growing
    # quadrature, the numpy path: 96 % and 95 % covered, measured)
    assert (st[taylor] == 0).mean() > 0.9 and taylor.mean() > 0.2
    assert (st[~taylor] == 0).mean() > 0.9


def test_without_force_and_shared_inputs():
    rng = np.random.default_rng(7)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 200)
    a = final_state_batch(T, I, M, w0, euler0=e0, engine="numba")
    b = final_state_batch(T, I, M, w0, euler0=e0, engine="numpy")
    assert a["velocity"] is None and b["velocity"] is None
    _assert_equal_rows(a, b, T, f, m)
    # shared (3,) inputs and a scalar time broadcast as in the numpy path
    a = final_state_batch(150.0, I, (-1.2, -1.5, 13.5), (0.0, 0.0, 0.33), (7.66, -6.43, 10.0), 2000.0,
                          engine="numba")
    b = final_state_batch(150.0, I, (-1.2, -1.5, 13.5), (0.0, 0.0, 0.33), (7.66, -6.43, 10.0), 2000.0,
                          engine="numpy")
    _assert_equal_rows(a, b, np.full(len(I), 150.0), np.array([7.66, -6.43, 10.0]), 2000.0)


@pytest.mark.slow  # make test keeps test_sweep_equals_numpy_path (compiled against the numpy reference)
def test_taylor_rows_compiled_and_match():
    rng = np.random.default_rng(11)
    T, I, M, w0 = _taylor_rows(rng, 40)
    P, _bad, _msgs = thrusting._params_arr(I, M, w0)
    assert thrusting._taylor_mask(T[:, None], P).all()  # the series path is what these rows take
    # beside them, Galileo-like spin-up rows (Fresnel form, compiled)
    I2 = np.array([2985.0, 2729.0, 4183.0]) + rng.normal(0.0, 20.0, (40, 3))
    M2 = np.array([-1.253, -1.494, 13.5]) + rng.normal(0.0, 0.3, (40, 3))
    w02 = np.array([0.0, 0.0, 0.33]) + rng.normal(0.0, 0.01, (40, 3))
    T, I, M, w0 = (np.concatenate([u, v]) for u, v in ((T, rng.uniform(50.0, 250.0, 40)), (I, I2), (M, M2),
                                                       (w0, w02)))
    f = rng.normal(0.0, 10.0, (80, 3))
    m = np.full(80, 1500.0)
    e0 = np.c_[rng.normal(0.0, 0.01, (80, 2)), rng.uniform(-3.0, 3.0, 80)]
    v0 = rng.normal(0.0, 1.0, (80, 3))
    st = _status(T, I, M, w0, f, m, e0, v0)
    P, _bad, _msgs = thrusting._params_arr(I, M, w0)
    # the series rows by the kernel's step series where their constants at tau0 are covered (30 of 40 here; the
    # numpy path evaluates those too, and the kernel declines where they need chirp's growing quadrature), the
    # others by the Fresnel form
    assert (st[:40] == 0).mean() >= 0.6 and np.all(st[40:] == 0)
    assert not thrusting._taylor_mask(T[40:, None], thrusting._PArr(*(v[40:] for v in P))).any()
    for vz in ("full", "eq85"):
        a = final_state_batch(T, I, M, w0, f, m, e0, v0, vz=vz, engine="numba")
        b = final_state_batch(T, I, M, w0, f, m, e0, v0, vz=vz, engine="numpy")
        _assert_equal_rows(a, b, T, f, m)


def test_bad_samples_same_messages_and_nan_rows():
    rng = np.random.default_rng(3)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 12)
    M[1, 2] = 0.0  # M_z = 0
    I[2] = (3000.0, 2000.0, 2500.0)  # intermediate axis
    I[3, 0] = -1.0  # non-positive inertia
    w0[4, 1] = np.nan  # non-finite input
    T[5] = -1.0  # t < 0
    m[6] = 0.0  # mass <= 0
    f[7, 0] = np.inf  # non-finite force
    e0[8, 2] = np.nan  # non-finite euler0
    a = final_state_batch(T, I, M, w0, f, m, e0, v0, engine="numba")
    b = final_state_batch(T, I, M, w0, f, m, e0, v0, engine="numpy")
    assert sorted(a["errors"]) == list(range(1, 9))
    for key in ("omega", "euler312", "velocity"):
        assert np.all(np.isnan(a[key][1:9]))
    _assert_equal_rows(a, b, T, np.where(np.isfinite(f), f, 0.0), np.where(m > 0, m, 1.0))


def test_engine_selection():
    I, M, w0 = (2985.0, 2729.0, 4183.0), (-1.253, -1.494, 13.5), (0.0, 0.0, 0.33)
    for kw in ({"fresnel": "boersma"}, {"estimate": True}):
        with pytest.raises(ValueError, match="engine='numba'"):
            final_state_batch(100.0, I, M, w0, engine="numba", **kw)
        a = final_state_batch(100.0, I, M, w0, (1.0, 2.0, 3.0), 1000.0, **kw)  # auto: the numpy path
        b = final_state_batch(100.0, I, M, w0, (1.0, 2.0, 3.0), 1000.0, engine="numpy", **kw)
        for key in ("omega", "euler312", "velocity", "attitude_error", "velocity_error"):
            assert (a[key] is None and b[key] is None) or np.array_equal(a[key], b[key])
    with pytest.raises(ValueError, match="engine must be"):
        final_state_batch(100.0, I, M, w0, engine="cuda")


# ----------------------------------------------------------------------------
# the special functions, branch by branch, against rigidspin.special (numpy)
# ----------------------------------------------------------------------------
@numba.njit(cache=False)
def _map2(fun_id, x, a, b, c, tab):
    out = np.empty(x.size, dtype=np.complex128)
    ok = np.empty(x.size, dtype=np.bool_)
    for i in range(x.size):
        good = True
        if fun_id == 0:
            v, good = nb._j0(x[i], a[i], b[i], tab)
        elif fun_id == 1:
            v, good = nb._n_integral(x[i], a[i], b[i], tab)
        elif fun_id == 2:
            v, good = nb._chirp_int_j0(x[i], c[i], a[i], b[i], tab)
        elif fun_id == 3:
            v = nb._fn(x[i], int(a[i]), tab)
        elif fun_id == 4:
            v = nb._fresnel_e(x[i], tab)
        elif fun_id == 5:
            v = nb._fresnel_tail(x[i], tab)
        else:
            v = nb._exp_i_pi_half_sq(x[i])
        out[i] = v
        ok[i] = good
    return out, ok


def _run(fun_id, x, a=None, b=None, c=None):
    z = np.zeros_like(x)
    return _map2(fun_id, x, z if a is None else a, z if b is None else b, z if c is None else c, nb._tables())


def _rel(u, v):
    return np.abs(u - v) / np.maximum(np.abs(v), 1e-300)


def test_fresnel_branches():
    rng = np.random.default_rng(1)
    # |x| <= 5.5 (scipy's fresnel), the asymptotic bins 5.5/7/12/50, and x^2 >= 2^50 (two-step reduction)
    x = np.r_[rng.uniform(-5.5, 5.5, 300), rng.uniform(5.5, 60.0, 300) * rng.choice([-1, 1], 300),
              10.0 ** rng.uniform(7.6, 12.0, 100), 0.0]
    e, _ = _run(4, x)
    assert _rel(e, fresnel_e(x)).max() <= 4e-16
    tl, _ = _run(5, x)
    assert _rel(tl, fresnel_tail(x)).max() <= 4e-16
    ph, _ = _run(6, x)
    assert np.abs(ph - exp_i_pi_half_sq(x)).max() <= 4e-16


def test_fn_branches():
    rng = np.random.default_rng(2)
    n = np.repeat([0.0, 1.0, 2.0, 7.0], 300)
    # series |beta| <= 1, forward recurrence, backward (n - 1 > 2 |beta|, reached with n = 7)
    beta = np.tile(np.r_[rng.uniform(-1.0, 1.0, 100), rng.uniform(1.0, 3.0, 100) * rng.choice([-1, 1], 100),
                         10.0 ** rng.uniform(0.5, 4.0, 100) * rng.choice([-1, 1], 100)], 4)
    v, _ = _run(3, beta, n)
    ref = np.concatenate([chirp._Fn(beta[n == k], int(k)) for k in (0.0, 1.0, 2.0, 7.0)])
    assert _rel(v, ref).max() <= 1e-15


def _worst_ulp(fn, ref, xs, dps):
    """Largest error in ulp of the correctly rounded value over xs: ``fn(x)`` (a float) against
    ``ref(mpf x)`` at dps digits."""
    import mpmath as mp

    worst = 0.0
    with mp.workdps(dps):
        for v in xs:
            r = float(ref(mp.mpf(float(v))))
            worst = max(worst, abs(fn(float(v)) - r) / np.spacing(max(abs(r), 1e-300)))
    return worst


def test_sincos_against_mpmath():
    """The kernels' vectorisable sine and cosine: pi/2's three parts (the first two of 33
    significant bits, so n times them is exact for |n| < 2**20; their sum within 1e-36 of pi/2),
    and (sin h, cos h) within 3 ulp of the correctly rounded values (30-digit mpmath) over
    |h| <= 1e6, near multiples of pi/2 and at tiny h."""
    import mpmath as mp

    for part in (nb._PIO2_1, nb._PIO2_2):
        m, _ = np.frexp(part)
        assert float(m * 2.0**33) == np.round(m * 2.0**33)  # 33 significant bits at most
    with mp.workdps(60):
        assert abs(mp.mpf(nb._PIO2_1) + mp.mpf(nb._PIO2_2) + mp.mpf(nb._PIO2_3) - mp.pi / 2) < mp.mpf(10) ** -36
    rng = np.random.default_rng(9)
    near = np.arange(-2000, 2000, 7) * (np.pi / 2) + rng.uniform(-1e-9, 1e-9, 572)
    h = np.r_[rng.uniform(-10.0, 10.0, 600), 10.0 ** rng.uniform(-300, 6, 600) * rng.choice([-1, 1], 600),
              near, 1e6, -1e6, 0.0]
    worst = max(_worst_ulp(lambda v: nb._sincos(v)[0], mp.sin, h, 30),
                _worst_ulp(lambda v: nb._sincos(v)[1], mp.cos, h, 30))
    assert worst <= 3.0, worst


def test_atan_against_mpmath():
    """The kernels' vectorisable arctangent: within 2 ulp of the correctly rounded value (30-digit
    mpmath) over |x| in [1e-300, 1e300], on [-3, 3] and at its switches |x| = tan(pi/8), 1."""
    import mpmath as mp

    rng = np.random.default_rng(10)
    x = np.r_[10.0 ** rng.uniform(-300, 300, 1000) * rng.choice([-1, 1], 1000), rng.uniform(-3.0, 3.0, 1000),
              nb._TAN_PI_8 * (1 + rng.uniform(-1e-12, 1e-12, 50)), 1 + rng.uniform(-1e-12, 1e-12, 50),
              -1 - rng.uniform(0, 1e-12, 20), 0.0, 1.0, -1.0, np.inf, -np.inf]
    worst = _worst_ulp(nb._atan, mp.atan, x, 30)
    assert worst <= 2.0, worst


def test_log1p_and_complex_atan_against_mpmath():
    """The kernels' vectorisable ln(1 + t) (t >= 0: within 2 ulp of 40-digit mpmath over
    [0, 1e300]) and principal complex arctangent (within 6e-16 relative off the cut, over
    magnitudes 1e-6 .. 3e3 and on circles about |z| = 1; numpy's own is 5.2e-16 there)."""
    import mpmath as mp

    rng = np.random.default_rng(11)
    t = np.r_[10.0 ** rng.uniform(-300, 300, 600), rng.uniform(0.0, 3.0, 600), 0.0, 1e-17, 2.0**-53, 1.0,
              np.sqrt(2.0) - 1.0, 2.0**1000]
    worst = _worst_ulp(nb._log1p, mp.log1p, t, 40)
    assert worst <= 2.0, worst
    n = 1500
    z = (rng.uniform(-3, 3, n) + 1j * rng.uniform(-3, 3, n)) * 10.0 ** rng.uniform(-6, 3, n)
    z = np.r_[z, 0.3 * np.exp(1j * rng.uniform(0, 2 * np.pi, 200)),
              (1 + 1e-3) * np.exp(1j * rng.uniform(0, 2 * np.pi, 200)), 0.0, 0.5, -0.5j, 2.0 - 3.0j]
    z = z[~((np.abs(z.real) < 1e-3) & (np.abs(z.imag) >= 1.0))]  # off the cut and its neighbourhood
    worst = 0.0
    with mp.workdps(40):
        for v in z:
            ref = complex(mp.atan(mp.mpc(v.real, v.imag)))
            re_, im_ = nb._catan(v.real, v.imag)
            worst = max(worst, abs(complex(re_, im_) - ref) / max(abs(ref), 1e-300))
    assert worst <= 6e-16, worst


def test_j0_branches():
    rng = np.random.default_rng(4)
    N = 1500
    x = rng.uniform(0.01, 4.0, N) * rng.choice([-1, 1], N)
    b = rng.uniform(1.0, 300.0, N) * rng.choice([-1, 1], N)
    # p = a/b over [-10, 10]: GL 16/24/n points, steepest descent, the by-parts swap (0 < p < 1)
    a = b * rng.uniform(-10.0, 10.0, N)
    v, ok = _run(0, x, a, b)
    ref = chirp.j0_array(x, a, b)
    beta = np.abs(b) * 0.5 * x * x
    assert ok.mean() > 0.9 and np.any(ok & (beta > 16)) and np.any(ok & (beta <= 8))
    assert _rel(v[ok], ref[ok]).max() <= 2e-14
    # GL nodes with |h| past _SINCOS_MAX (libm's sine and cosine there): beta <= 16, a/b ~ 1e8-3e9
    xs = rng.uniform(0.05, 0.2, 50)
    bs = rng.uniform(50.0, 100.0, 50)
    as_ = bs * 10.0 ** rng.uniform(8.0, 9.5, 50)
    assert np.all(0.25 * xs * xs * as_ > nb._SINCOS_MAX)
    v, ok = _run(0, xs, as_, bs)
    assert ok.all() and _rel(v, chirp.j0_array(xs, as_, bs)).max() <= 2e-14
    # not covered (growing quadrature): beta > 1024 with a/b within 8/beta of 0 or 1
    _v, ok2 = _run(0, np.array([10.0]), np.array([50.0 * 1.00001]), np.array([50.0]))
    assert not ok2[0]


def test_n_integral_and_chirp_int_j0_branches():
    rng = np.random.default_rng(5)
    N = 1200
    lam = rng.uniform(50.0, 3000.0, N) * rng.choice([-1, 1], N)
    rho = lam * rng.uniform(0.1, 1.5, N) * rng.choice([-1, 1], N)
    x = rng.uniform(0.01, 1.5, N) * rng.choice([-1, 1], N)
    for a, b in ((lam + rho, rho), (lam - rho, -rho)):
        v, ok = _run(1, x, a, b)
        ref = chirp.n_integral_array(x, a, b)
        assert ok.mean() > 0.8
        assert _rel(v[ok], ref[ok]).max() <= 1e-14
        v, ok = _run(2, x, a, b, lam)
        ref = chirp.chirp_int_j0_array(x, lam, a, b)
        beta = np.abs(b) * 0.5 * x * x
        assert np.any(ok & (beta > 8)) and np.any(ok & (beta <= 8))  # steepest descent and the psi rule
        assert _rel(v[ok], ref[ok]).max() <= 1e-13
    # not covered: mu - rho != lam (the growing quadrature of chirp_int_j0)
    _v, ok = _run(2, np.array([1.0]), np.array([3.0]), np.array([1.0]), np.array([5.0]))
    assert not ok[0]


@numba.njit(cache=False)
def _pair(x, lam, a1, b1, a2, b2, tab):
    v1 = np.empty(x.size, dtype=np.complex128)
    v2 = np.empty(x.size, dtype=np.complex128)
    ok = np.empty(x.size, dtype=np.bool_)
    for i in range(x.size):
        v1[i], v2[i], ok[i] = nb._chirp_int_j0_pair(x[i], lam[i], a1[i], b1[i], a2[i], b2[i], tab)
    return v1, v2, ok


def test_chirp_routing_equals_numpy():
    """The kernel's ``_ct_branch`` (which repeats chirp's routing constants) takes the numpy path's
    rule at every point: the same rule (growing quadrature, steepest descent, psi rule), the same
    Gauss-Laguerre set (6/12/20 nodes by beta min(1, |p|, |p - 1|)) and psi node count, on points
    clustered about every threshold (beta = 8, 16, 64; min(|p|, |p - 1|) = 0.25; the pole margin 8;
    beta min(1, .) = 16, 40) and matched and unmatched (lam, mu, rho)."""
    rng = np.random.default_rng(12)
    N = 6000
    beta = np.r_[np.repeat([8.0, 16.0, 64.0, 40.0, 128.0], 600) * (1 + rng.uniform(-0.05, 0.05, 3000)),
                 10.0 ** rng.uniform(-1, 3, 3000)]
    p = np.r_[rng.choice([-1, 1], N // 2) * rng.uniform(0.2, 0.3, N // 2) + rng.choice([0.0, 1.0], N // 2),
              rng.uniform(-4.0, 5.0, N // 2)]
    rng.shuffle(p)
    b = rng.uniform(1.0, 400.0, N) * rng.choice([-1, 1], N)
    x = np.sqrt(2.0 * beta / np.abs(b)) * rng.choice([-1, 1], N)
    a = p * b
    lam = np.where(rng.uniform(size=N) < 0.9, a - b, (a - b) * 1.01)  # mostly matched (mu - rho = lam)
    X = 0.5 * x * x
    neg = b < 0
    pp, bb, sd, gl = chirp._ct_rules(X, np.where(neg, -lam, lam), np.where(neg, -a, a), np.abs(b))
    d = np.minimum(1.0, np.minimum(np.abs(pp), np.abs(pp - 1.0)))
    sd_set = np.where(bb * d >= 40.0, 0, np.where(bb * d >= 16.0, 1, 2))
    seen = set()
    for i in range(N):
        br, q, ng, _, _, _ = nb._ct_branch(x[i], lam[i], a[i], b[i])
        want = 1 if sd[i] else (2 if gl[i] else 0)
        assert br == want, (x[i], lam[i], a[i], b[i])
        if br == 1:
            assert q == sd_set[i]
        elif br == 2:
            assert q == int(chirp._psi_nodes(bb[i:i + 1])[0])
        assert ng == neg[i]
        seen.add((br, q if br == 1 else 0))
    assert seen >= {(0, 0), (1, 0), (1, 1), (1, 2), (2, 0)}


@pytest.mark.slow  # make test keeps test_n_integral_and_chirp_int_j0_branches
def test_chirp_int_j0_pair_shares_loops_to_the_same_values():
    """Eq. 84's two chirp integrals (mu, rho) and (kappa, -rho) evaluated together equal chirp_int_j0_array."""
    rng = np.random.default_rng(6)
    N = 1500
    lam = rng.uniform(50.0, 3000.0, N) * rng.choice([-1, 1], N)
    rho = lam * rng.uniform(0.1, 1.5, N) * rng.choice([-1, 1], N)
    x = rng.uniform(0.01, 1.5, N) * rng.choice([-1, 1], N)
    v1, v2, ok = _pair(x, lam, lam + rho, rho, lam - rho, -rho, nb._tables())
    assert ok.mean() > 0.5  # ok: both covered
    beta = np.abs(rho) * 0.5 * x * x
    assert np.any(ok & (beta > 8)) and np.any(ok & (beta <= 8))
    assert _rel(v1[ok], chirp.chirp_int_j0_array(x, lam, lam + rho, rho)[ok]).max() <= 1e-13
    assert _rel(v2[ok], chirp.chirp_int_j0_array(x, lam, lam - rho, -rho)[ok]).max() <= 1e-13


def _bits(a):
    """The bytes of an array (NaN payloads and signed zeros included)."""
    return np.ascontiguousarray(a).tobytes()


def test_threaded_loop_is_bitwise_the_serial_loop():
    """The prange loop over cases (numba's threads) gives the one-thread loop's results bit for bit, for
    every thread count (each case is computed alone: no reduction across cases)."""
    rng = np.random.default_rng(12)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 1000)
    K = len(T)
    args = [np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), s))
            for v, s in ((T, (K,)), (I, (K, 3)), (M, (K, 3)), (w0, (K, 3)), (e0, (K, 3)), (v0, (K, 3)),
                         (f, (K, 3)), (m, (K,)))]
    for vz_full in (True, False):
        ref, st_ref = np.full((K, 9), np.nan), np.ones(K, dtype=np.int8)
        nb._batch_serial(*args, True, vz_full, nb._tables(), ref, st_ref)
        assert (st_ref == 0).mean() > 0.5
        n0 = numba.get_num_threads()
        try:
            for n in sorted({1, n0}):
                numba.set_num_threads(n)
                out, st = np.full((K, 9), np.nan), np.ones(K, dtype=np.int8)
                nb._batch(*args, True, vz_full, nb._tables(), out, st)
                assert _bits(st) == _bits(st_ref) and _bits(out) == _bits(ref), n
        finally:
            numba.set_num_threads(n0)


def test_series_rows_skip_the_fresnel_velocity(monkeypatch):
    """On cases whose every time is a series time the numpy path does not evaluate the Fresnel form of
    the velocity (its t = 0 value would be discarded; with a weak M_z its chirp integrals take the
    growing quadrature); the other cases still do."""
    rng = np.random.default_rng(13)
    T, I, M, w0 = _taylor_rows(rng, 6)
    T2, I2, M2, w02, f, m, e0, v0 = _sweep(rng, 12)
    P, _bad, _msgs = thrusting._params_arr(I2, M2, w02)
    keep = ~thrusting._taylor_mask(T2[:, None], P)[:, 0]
    T, I, M, w0 = (np.concatenate([u, v[keep][:4]]) for u, v in ((T, T2), (I, I2), (M, M2), (w0, w02)))
    seen = []
    real = thrusting._velocity_fresnel

    def spy(c, *a, **kw):
        seen.append(c.t.shape[0])
        return real(c, *a, **kw)

    monkeypatch.setattr(thrusting, "_velocity_fresnel", spy)
    r = final_state_batch(T, I, M, w0, f[:10], m[:10], e0[:10], v0[:10], engine="numpy")
    assert seen == [4] and np.all(np.isfinite(r["velocity"]))
    seen.clear()
    thrusting.velocity(T[0], I[0], M[0], f[0], m[0], w0[0])
    assert seen == []


# ----------------------------------------------------------------------------
# trajectories: one case at many times (thrusting.angles_and_velocity, error_estimates, engine="numba")
# ----------------------------------------------------------------------------
def _assert_equal_trajectory(k, T, I, M, w0, f, m, e0, v0, vz, n=60):
    t = np.linspace(0.0, T, n)
    a_ang, a_v = thrusting.angles_and_velocity(t, I, M, w0, e0, f, m, v0, vz=vz, engine="numba")
    b_ang, b_v = thrusting.angles_and_velocity(t, I, M, w0, e0, f, m, v0, vz=vz, engine="numpy")
    assert np.abs(a_ang - b_ang).max() <= ANGLE_RAD, k
    scale = np.linalg.norm(f) * T / m
    assert np.abs(a_v - b_v).max() <= VEL_REL * scale + VEL_ULPS * np.finfo(float).eps * np.abs(b_v).max(), k


def test_trajectory_sweep_equals_numpy_path():
    """The compiled trajectory (constants at tau0 once, the times on numba's threads) against the numpy path,
    on the sweep's cases at 60 times each; its omega against spinup.zero_order; and the cases it covers."""
    from rigidspin.analytic import spinup

    rng = np.random.default_rng(20261223)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 40)
    covered = 0
    for k in range(len(T)):
        vz = "full" if k % 2 == 0 else "eq85"
        _assert_equal_trajectory(k, T[k], I[k], M[k], w0[k], f[k], m[k], e0[k], v0[k], vz)
        t = np.linspace(0.0, T[k], 60)
        r = nb.trajectory(t, I[k], M[k], w0[k], e0[k], f[k], m[k], v0[k], vz=vz)
        if r is not None:
            covered += 1
            w = spinup.zero_order(t, I[k], M[k], w0[k])
            assert np.abs(r[0] - w).max() <= OMEGA_REL * np.abs(w).max(), k
    assert covered >= 25  # the rest: series horizons (spin-down rows) and growing quadratures, numpy's


def test_trajectory_series_horizon_compiled():
    """A horizon whose phase stays below the start's is the step series (the choice per case, by the last time):
    the kernel's own series (thrusting._taylor_arr's steps and outputs, in numba) against the numpy path's, with
    and without a force, both axial variants, omega against spinup.zero_order; and a series that would pass
    MAX_TAYLOR_STEPS by its last time (the numpy path then mixes series and Fresnel times) is declined."""
    from rigidspin.analytic import spinup

    rng = np.random.default_rng(5)
    T, I, M, w0 = _taylor_rows(rng, 8)
    f = rng.normal(0.0, 10.0, (8, 3))
    e0 = np.c_[rng.normal(0.0, 0.01, (8, 2)), rng.uniform(-3.0, 3.0, 8)]
    v0 = rng.normal(0.0, 1.0, (8, 3))
    covered = 0
    for k in range(8):
        t = np.linspace(0.0, T[k], 30)
        r = nb.trajectory(t, I[k], M[k], w0[k], e0[k], f[k], 100.0, v0[k])
        if r is not None:  # (else its constants at tau0 need chirp's growing quadrature: the numpy path)
            covered += 1
            w = spinup.zero_order(t, I[k], M[k], w0[k])
            assert np.abs(r[0] - w).max() <= OMEGA_REL * np.abs(w).max(), k
        for vz in ("full", "eq85"):
            _assert_equal_trajectory(k, T[k], I[k], M[k], w0[k], f[k], 100.0, e0[k], v0[k], vz, n=30)
        a = thrusting.euler_angles(t, I[k], M[k], w0[k], e0[k], engine="numba")
        b = thrusting.euler_angles(t, I[k], M[k], w0[k], e0[k], engine="numpy")
        assert np.abs(a - b).max() <= ANGLE_RAD, k
    assert covered >= 5
    # a fast start under a weak axial torque: within the series' horizon, but 1.1e5 steps by t = 2e4 s
    I1, M1, w1 = np.array([3000.0, 2500.0, 4000.0]), np.array([0.001, -0.002, 0.004]), np.array([0.0, 0.0, 10.0])
    P, _bad, _msgs = thrusting._params_arr(I1, M1, w1)
    t = np.linspace(0.0, 2e4, 5)
    assert thrusting._taylor_mask(t[None, :], P)[0, :2].all() and not thrusting._taylor_mask(t[None, :], P)[0, -1]
    assert nb.trajectory(t, I1, M1, w1, np.zeros(3)) is None


def _series_twin(t, I, M, w0, e0, f, m, v0, step_phase=None):
    """The numpy path's step series (thrusting._taylor_arr) at every time ``t``: angles (N, 2) and velocity (N, 3)
    (``step_phase``: its steps' phase, rad, for an independent set of steps)."""
    P, _bad, _msgs = thrusting._params_arr(I, M, w0)
    keep = thrusting._TAYLOR_STEP_PHASE
    thrusting._TAYLOR_STEP_PHASE = keep if step_phase is None else step_phase
    try:
        ph, vv, zz = thrusting._taylor_arr(t[None], P, w0, e0, np.asarray(f)[None], np.array([m]), v0[None],
                                           np.ones((1, t.size), bool))
    finally:
        thrusting._TAYLOR_STEP_PHASE = keep
    return np.c_[ph[0].real, ph[0].imag], np.c_[vv[0].real, vv[0].imag, zz[0]]


def _series_counts(T, I, M, w0):
    """One case's constants (lam, tau0, mu, kappa), the step series' steps over [0, T] and whether the numpy path
    itself takes the series there (thrusting._taylor_steps, _taylor_mask)."""
    P, _bad, _msgs = thrusting._params_arr(I, M, w0)
    lam, tau0, mu, kap = (float(v[0, 0]) for v in (P.lam, P.tau0, P.mu, P.kappa))
    steps = int(thrusting._taylor_steps(T, lam, tau0, mu, kap))
    return (lam, tau0, mu, kap), steps, bool(thrusting._taylor_mask(np.array([[T]]), P)[0, 0])


def _check_dense(k, t, I, M, w0, e0, f, m, v0, vz="full"):
    """One case with at least as many times as series steps times threads: the kernel takes its dense path (2)
    unless the numpy path's own series applies (1) or the Fresnel form does not cover every time (0: then left as
    it was, and None; test_dense_series_declines_what_the_fresnel_form_does_not_cover). With path 2 it is checked
    against the numpy path's series (the same steps, composed as affine maps: measured within 0.95 eps x steps of
    the angles' and the velocity's scales, held to 4x) and the Fresnel form, the numpy reference, which differs by
    its own round-off of the model's phase (measured up to 30 eps x phase x the angles' scale, 7.6 in the
    velocity's, max(|f| T / m, |v|), over 2,400 fuzzed cases; held to 64).
    Returns the path."""
    eps = np.finfo(float).eps
    T = float(t[-1])
    (lam, tau0, mu, kap), steps, series = _series_counts(T, I, M, w0)
    r, path = nb.trajectory(t, I, M, w0, e0, f, m, v0, vz=vz, with_path=True)
    if r is None or path == 0:  # (not covered: the numpy path's, as before)
        return 0
    if series:
        assert path == 1, k
        return path
    assert path == 2, k
    sa, sv = _series_twin(t, I, M, w0, e0, f, m, v0)
    assert np.abs(r[1][:, :2] - sa).max() <= 4.0 * eps * steps * np.abs(sa).max() + 1e-300, k
    if vz == "full":
        assert np.abs(r[2] - sv).max() <= 4.0 * eps * steps * np.abs(sv).max(), k
    b_ang, b_v = thrusting.angles_and_velocity(t, I, M, w0, e0, f, m, v0, vz=vz, engine="numpy")
    phase = max(abs(mu), abs(kap)) * (0.5 * tau0 * tau0 + float(thrusting._int_abs_tau(tau0, tau0 + T / lam)))
    assert np.abs(r[1] - b_ang).max() <= 64.0 * eps * phase * np.abs(b_ang[:, :2]).max() + 1e-15, k
    vscale = max(np.linalg.norm(f) * T / m, np.abs(b_v).max())
    assert np.abs(r[2] - b_v).max() <= 64.0 * eps * phase * vscale + VEL_ULPS * eps * np.abs(b_v).max(), k
    return path


def test_dense_trajectory_with_a_velocity_takes_the_step_series():
    """With a force and at least as many output times as the step series has steps times numba's threads, the
    kernel takes the series for the whole trajectory (path 2; about half the cost of the Fresnel form's velocity
    integrals a time), where the numpy path keeps the Fresnel form (_check_dense: against both). Fewer times, or
    no force, keep the Fresnel form (path 0)."""
    rng = np.random.default_rng(20261224)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 40)
    dense = 0
    for k in range(len(T)):
        _c, steps, series = _series_counts(T[k], I[k], M[k], w0[k])
        t = np.linspace(0.0, T[k], steps * nb._threads() + 1 + 7 * k)
        vz = "full" if k % 2 == 0 else "eq85"
        dense += _check_dense(k, t, I[k], M[k], w0[k], e0[k], f[k], m[k], v0[k], vz) == 2
        few = np.linspace(0.0, T[k], max(steps // 2, 2))
        assert nb.trajectory(few, I[k], M[k], w0[k], e0[k], f[k], m[k], v0[k], vz=vz, with_path=True)[1] == \
            (1 if series else 0), k
        assert nb.trajectory(t, I[k], M[k], w0[k], e0[k], with_path=True)[1] == (1 if series else 0), k
    assert dense >= 15
    # an independent set of steps (a quarter of the phase each) agrees with the kernel's as closely
    k = 4
    t = np.linspace(0.0, T[k], 2000)
    sa, _sv = _series_twin(t, I[k], M[k], w0[k], e0[k], f[k], m[k], v0[k], step_phase=0.5)
    r = nb.trajectory(t, I[k], M[k], w0[k], e0[k], f[k], m[k], v0[k])
    assert np.abs(r[1][:, :2] - sa).max() <= 1e-13


@pytest.mark.slow  # make test keeps test_dense_trajectory_with_a_velocity_takes_the_step_series
@pytest.mark.parametrize("seed", [5, 7, 12])
def test_dense_trajectory_fuzz(seed):
    """_check_dense over the whole range: inertias over 4 decades (near-axisymmetric ones among them), major- and
    minor-axis spin up and down, axial torques over 6 decades and transverse ones up to as large, horizons of
    1e-3..10 times |lambda omega_z0|, 1-4 times as many output times as steps times threads; the kernel never
    answers a case the numpy path refuses (its coverage check of every time, _point_covers)."""
    rng = np.random.default_rng(seed)
    dense = 0
    for k in range(800):
        kind = rng.integers(0, 3)
        I12 = 10 ** rng.uniform(0, 4, 2)
        if rng.random() < 0.2:
            I12[1] = I12[0] * (1 + 10 ** rng.uniform(-8, -2))
        I3 = I12.min() * rng.uniform(0.3, 0.95) if kind == 2 else I12.max() * (1 + 10 ** rng.uniform(-3, 0.3))
        I = np.r_[I12, I3]
        Mz = 10 ** rng.uniform(-4, 2) * I3 * 1e-3 * rng.choice([-1, 1])
        M = np.r_[rng.normal(0, 1, 2) * abs(Mz) * 10 ** rng.uniform(-3, 0), Mz]
        w0 = np.r_[rng.normal(0, 0.02, 2), rng.uniform(0.05, 3.0) * rng.choice([-1, 1])]
        T = abs(I3 / Mz) * 10 ** rng.uniform(-3, 1) * abs(w0[2]) * rng.uniform(0.1, 2)
        f, m = rng.normal(0, 10, 3), 10 ** rng.uniform(1, 4)
        e0, v0 = np.r_[rng.normal(0, 0.01, 2), rng.uniform(-3, 3)], rng.normal(0, 1, 3)
        if thrusting._params_arr(I, M, w0)[1][0]:  # (a rule broken: intermediate-axis spin)
            continue
        _c, steps, _series = _series_counts(T, I, M, w0)
        if steps > 20000:
            continue
        t = np.linspace(0.0, T, int(steps * nb._threads() * rng.uniform(1, 4)) + 1)
        dense += _check_dense(k, t, I, M, w0, e0, f, m, v0, "full" if k % 2 else "eq85") == 2
    assert dense >= 40


@numba.njit(cache=True)
def _covers_map(fun_id, x, a, b, c):
    """The branch tests alone (nb._j0_covers, nb._n_branch, nb._ct_branch) at each point, as _map2's ids 0-2."""
    out = np.empty(x.size, dtype=np.bool_)
    for i in range(x.size):
        if fun_id == 0:
            out[i] = nb._j0_covers(x[i], a[i], b[i])
        elif fun_id == 1:
            out[i] = nb._n_branch(0.5 * x[i] * x[i], a[i], b[i]) != 0
        else:
            out[i] = nb._ct_branch(x[i], c[i], a[i], b[i])[0] != 0
    return out


@numba.njit(cache=True)
def _point_map(ts, e0, v0, fb, m, has_v, vz_full, tab, c):
    """nb._point at each time: (covered and finite, nb._point_covers, every output finite)."""
    ok = np.empty(ts.size, dtype=np.bool_)
    cov = np.empty(ts.size, dtype=np.bool_)
    fin = np.empty(ts.size, dtype=np.bool_)
    out = np.empty(9)
    for i in range(ts.size):
        out[:] = 0.0
        ok[i] = nb._point(ts[i], e0, v0, fb, m, has_v, vz_full, tab, c, out)
        cov[i] = nb._point_covers(ts[i], has_v, vz_full, c)
        fin[i] = np.all(np.isfinite(out))
    return ok, cov, fin


def test_coverage_tests_are_the_evaluations_own():
    """The dense series decides coverage without evaluating: nb._point_covers (and the branch tests it uses) says
    covered exactly where nb._point (and _j0, _n_integral, _chirp_int_j0) is (or returns a non-finite result),
    over random arguments whose beta spans the growing-quadrature bands (1024 < beta < 8 / min(|p|, |p - 1|),
    beta mp < 8 with mp < 1/4), and over every time of swept cases and of cases that cross those bands."""
    rng = np.random.default_rng(31)
    N = 4000
    x = 10.0 ** rng.uniform(-2.0, 1.5, N) * rng.choice([-1, 1], N)
    b = 10.0 ** rng.uniform(0.0, 2.5, N) * rng.choice([-1, 1], N)
    near = rng.random(N) < 0.5  # a/b near 0 or 1, where the growing quadrature begins
    a = b * np.where(near, rng.choice([0.0, 1.0], N) + 10.0 ** rng.uniform(-5.0, -1.0, N) * rng.choice([-1, 1], N),
                     rng.uniform(-10.0, 10.0, N))
    lam = a - b  # matched (Eq. 84's lam = a - b), the chirp integral's covered case
    for fun_id in (0, 1, 2):
        _v, ok = _run(fun_id, x, a, b, lam)
        cov = _covers_map(fun_id, x, a, b, lam)
        assert np.array_equal(ok, cov), fun_id
        assert 0.05 < ok.mean() < 0.999, fun_id  # both outcomes occur
    rng = np.random.default_rng(20261224)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 12)
    cases = [(T[k], I[k], M[k], w0[k], f[k], m[k], e0[k], v0[k]) for k in range(12)]
    # crossing the bands (fixed cases a review found: the first and last times covered, the middle ones not)
    for wz, T1 in ((3.0, 300.0), (2.0, 299.25)):
        cases.append((T1, np.array([1.0, 1.0, 1.995]), np.array([0.001, -0.002, 0.01]), np.array([0.001, 0.0, wz]),
                      np.array([0.3, -0.2, 1.0]), 10.0, np.array([0.001, -0.002, 0.3]), np.zeros(3)))
    # cases (a second review's) where only N (Eqs. 54-57, with Eq. 85) or only Eq. 84's chirp integrals miss times
    cases += _ONE_MISSING
    missed = {}
    for k, (T1, I1, M1, w1, f1, m1, e1, v1) in enumerate(cases):
        c = np.empty(nb._N_CONST)
        assert nb._params_nb(I1, M1, w1, c)
        for has_v, vz_full in ((False, True), (True, False), (True, True)):
            c2 = c.copy()
            if not nb._start(w1, e1, f1, m1, has_v, vz_full, nb._tables(), c2):
                continue
            ok, cov, fin = _point_map(np.linspace(0.0, T1, 3001), e1, v1, f1, m1, has_v, vz_full, nb._tables(), c2)
            assert np.all(ok <= cov) and np.all(cov & ~ok <= ~fin), k  # covered where evaluated; else not finite
            missed[k, has_v, vz_full] = int((~cov).sum())
    assert missed[12, False, True] > 0 and missed[13, True, False] > 0  # the angles' J_0 (the band cases)
    n_only, ct_only = len(cases) - 2, len(cases) - 1
    assert missed[n_only, False, True] == 0 and missed[n_only, True, False] > 0  # N alone
    assert missed[ct_only, True, False] == 0 and missed[ct_only, True, True] > 0  # the chirp integrals alone


#: (T, I, M, omega0, force, mass, euler0, v0) of two minor-axis cases found by a second review: the Fresnel form
#: misses some of their times only in N (Eqs. 54-57; the first, with Eq. 85's axial row) or only in Eq. 84's
#: chirp integrals (the second, with the full axial row)
_ONE_MISSING = [
    (66.09729752088315, np.array([1.0, 1.0, 0.04322640533388341]),
     np.array([1.0648249285664775e-05, 1.2685915973724696e-05, -0.00258567493429661]),
     np.array([0.04097174198159329, -0.0015619909394609995, 2.1786403328345307]),
     np.array([-3.493258524137298, -9.626780341280183, 7.793025574081794]), 675.8983018310163,
     np.array([-0.016693166567607602, -0.008521966443916586, -2.08247657973162]), np.zeros(3)),
    (107.58411633899037, np.array([1.0, 1.0, 0.1423053948959049]),
     np.array([-4.2327444875909403e-07, -3.912274005054672e-05, -0.0025761622589976357]),
     np.array([-0.008294199525305359, 0.004063886868486934, 1.6960284104069565]),
     np.array([-3.6800863840902567, -12.251219643551588, 23.353336406293703]), 50.87917679890311,
     np.array([0.0010791407910133266, -0.0018902682928090833, 2.8366475030937934]), np.zeros(3)),
]


def test_dense_series_declines_what_the_fresnel_form_does_not_cover():
    """Cases whose first and last times the Fresnel form covers but not some in between (found by a review): the
    dense series declines them (path 0, the numpy path's), so both engines give one outcome: here the numpy path's
    refusal of a quadrature that would grow past its bound (20,000 times), and its value (3,000 times)."""
    I, M = np.array([1.0, 1.0, 1.995]), np.array([0.001, -0.002, 0.01])
    e0, f, m, v0 = np.array([0.001, -0.002, 0.3]), np.array([0.3, -0.2, 1.0]), 10.0, np.zeros(3)
    w0 = np.array([0.001, 0.0, 3.0])
    t = np.linspace(0.0, 300.0, 20000)
    assert nb.trajectory(t, I, M, w0, e0, f, m, v0, vz="eq85", with_path=True) == (None, 0)
    for engine in ("numba", "numpy"):
        with pytest.raises(ValueError, match="would need"):
            thrusting.angles_and_velocity(t, I, M, w0, e0, f, m, v0, vz="eq85", engine=engine)
    w0 = np.array([0.001, 0.0, 2.0])
    t = np.linspace(0.0, 299.25, 3000)
    assert nb.trajectory(t, I, M, w0, e0, f, m, v0, vz="eq85", with_path=True) == (None, 0)
    a = thrusting.angles_and_velocity(t, I, M, w0, e0, f, m, v0, vz="eq85", engine="numba")
    b = thrusting.angles_and_velocity(t, I, M, w0, e0, f, m, v0, vz="eq85", engine="numpy")
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    # only N misses (Eq. 85's row), only the chirp integrals miss (Eq. 84's): declined too, at 1,000 times
    for (T1, I1, M1, w1, f1, m1, e1, v1), vz in zip(_ONE_MISSING, ("eq85", "full"), strict=True):
        t = np.linspace(0.0, T1, 1000)
        assert _series_counts(T1, I1, M1, w1)[1] * nb._threads() <= 1000  # a dense case by its counts
        assert nb.trajectory(t, I1, M1, w1, e1, f1, m1, v1, vz=vz, with_path=True) == (None, 0), vz


def test_compiled_error_estimates_equal_numpy():
    """error_estimates on the compiled kernel (the model on the grid, the rates and scipy's cumulative Simpson
    rule in numba) against attitude_error_estimate and velocity_error_estimate on the numpy path."""
    rng = np.random.default_rng(17)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 16)
    for k in range(len(T)):
        vz = "full" if k % 2 == 0 else "eq85"
        t = np.linspace(0.0, T[k], 40)
        att, vel = thrusting.error_estimates(t, I[k], M[k], w0[k], e0[k], f[k], m[k], vz=vz, engine="numba")
        att0 = thrusting.attitude_error_estimate(t, I[k], M[k], w0[k], e0[k], engine="numpy")
        vel0 = thrusting.velocity_error_estimate(t, I[k], M[k], w0[k], e0[k], f[k], m[k], vz=vz, engine="numpy")
        assert np.abs(att - att0).max() <= 1e-12 * max(att0.max(), 1e-300), k
        assert np.abs(vel - vel0).max() <= 1e-12 * max(vel0.max(), 1e-300), k


def test_cumulative_simpson_is_scipys():
    from scipy.integrate import cumulative_simpson

    rng = np.random.default_rng(2)
    for n in (3, 4, 5, 8, 257, 258):
        y = rng.normal(size=n)
        out = np.empty(n)
        nb._cum_simpson(y, out)
        ref = cumulative_simpson(y, dx=1.0, initial=0.0)
        assert np.abs(out - ref).max() <= 4e-16 * np.abs(ref).max() * n, n


def test_estimates_on_the_output_grid():
    """Where the output times are a uniform grid from 0 with n..2n points (n: the estimates' own grid), both
    engines integrate on them (the compiled one from the model the caller already has: the same values as
    evaluating it again, to round-off: the model with a force and this many times comes from the step series,
    the estimates' own evaluation, without one, from the Fresnel form; measured 1.2e-13 of the estimate, held to
    1e-12); the estimates equal the numpy path's to
    round-off, and those on the estimates' own grid (3 points per radian of nutation, linearly interpolated to
    the output times: measured within 4.4e-3 of the largest, here held to 1e-2) where they differ by that
    interpolation; a non-uniform set of times keeps the own grid."""
    rng = np.random.default_rng(23)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 12)
    used = 0
    for k in range(len(T)):
        P, _, _ = thrusting._params_arr(I[k], M[k], w0[k])
        n = thrusting._grid_size(np.array([T[k]]), P)
        if n > 20_000:
            continue
        t = np.linspace(0.0, T[k], int(1.5 * n))
        assert thrusting._output_grid(t, n) is t
        r = nb.trajectory(t, I[k], M[k], w0[k], e0[k], f[k], m[k], v0[k])
        if r is None:
            continue
        used += 1
        att, vel = thrusting.error_estimates(t, I[k], M[k], w0[k], e0[k], f[k], m[k], engine="numba",
                                             model=r[:2])
        att1, vel1 = thrusting.error_estimates(t, I[k], M[k], w0[k], e0[k], f[k], m[k], engine="numba")
        att0, vel0 = thrusting.error_estimates(t, I[k], M[k], w0[k], e0[k], f[k], m[k], engine="numpy")
        assert np.abs(att - att1).max() <= 1e-12 * max(att1.max(), 1e-300), k
        assert np.abs(vel - vel1).max() <= 1e-12 * max(vel1.max(), 1e-300), k
        assert np.abs(att - att0).max() <= 1e-12 * max(att0.max(), 1e-300), k
        assert np.abs(vel - vel0).max() <= 1e-12 * max(vel0.max(), 1e-300), k
        own = thrusting.attitude_error_estimate(t, I[k], M[k], w0[k], e0[k], n_grid=n, engine="numpy")
        assert np.abs(att0 - own).max() <= 1e-2 * max(own.max(), 1e-300), k
    assert used >= 4
    t = np.linspace(0.0, 10.0, 1000) ** 2
    assert thrusting._output_grid(t, 257) is None and thrusting._output_grid(t[:200], 257) is None


def test_grid_size_of_one_case_and_row_norm():
    """The estimates' grid size from one case's floats (_grid_size_one) is _grid_size's from the arrays, and
    the bisected horizon of the grid limit is the last t within it; row_norm is np.linalg.norm(axis=-1) bit for
    bit (over magnitudes from 1e-200 to 1e200, NaN and infinities included)."""
    from rigidspin.rotations import row_norm

    rng = np.random.default_rng(41)
    T, I, M, w0, f, m, e0, v0 = _sweep(rng, 60)
    for k in range(len(T)):
        P, _, _ = thrusting._params_arr(I[k], M[k], w0[k])
        p = thrusting._params(I[k], M[k], w0[k])
        for t in (0.0, T[k] * 1e-3, T[k], T[k] * 1e3):
            assert thrusting._grid_size_one(t, p) == thrusting._grid_size(np.array([t]), P), (k, t)
        h = thrusting._horizon_for_grid(p, 5_000)
        assert thrusting._grid_size_one(h, p) <= 5_000 < thrusting._grid_size_one(h * (1 + 1e-9), p), k
    a = rng.normal(size=(3000, 3)) * 10.0 ** rng.uniform(-200, 200, size=(3000, 1))
    a[:3] = [[np.nan, 1, 2], [np.inf, 0, 1], [-0.0, 0.0, -0.0]]
    with np.errstate(over="ignore"):
        assert row_norm(a).tobytes() == np.linalg.norm(a, axis=-1).tobytes()


def test_steepest_descent_pair_sums_are_the_single_sums():
    """_t_pair's steepest-descent sums of two c with the nodes' square roots shared (_tsd_sums_pair) are
    _tsd_sums of each c bit for bit, for every node set."""
    rng = np.random.default_rng(43)
    for q in range(3):
        for beta, c1, c2 in zip(rng.uniform(8.0, 500.0, 40), rng.uniform(0.1, 3.0, 40), rng.uniform(0.1, 3.0, 40)):
            got = nb._tsd_sums_pair(q, beta, c1, c2)
            want = nb._tsd_sums(q, beta, c1) + nb._tsd_sums(q, beta, c2)
            assert all(complex(g) == complex(w) for g, w in zip(got, want)), (q, beta)


def test_compiled_dcm_from_euler312():
    """The compiled 3-1-2 matrix (the zero order's attitude where its trajectory ran compiled) equals
    rotations.dcm_from_euler312 to 2 ulp over angles up to 1e6 rad, and a non-contiguous angle column view."""
    from rigidspin.rotations import dcm_from_euler312

    rng = np.random.default_rng(31)
    a = rng.normal(size=(2000, 3)) * 10.0 ** rng.uniform(-3, 6, size=(2000, 1))
    R = nb.dcm_from_euler312(a)
    assert np.abs(R - dcm_from_euler312(a)).max() <= 4.5e-16
    wide = np.concatenate([a, a], axis=1)[:, 1:4]
    assert np.abs(nb.dcm_from_euler312(wide) - dcm_from_euler312(wide)).max() <= 4.5e-16
