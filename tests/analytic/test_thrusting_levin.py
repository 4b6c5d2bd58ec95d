"""Beck & Longuski's error estimates past the grid (thrusting._levin_estimates, special.levin): against the
estimates' own definition integrated on the grid at 2x and 4x its points, Richardson-extrapolated, and the
compiled twin against the numpy path.

The drift is the same integral as the grid's; the velocity error's rate has R(phi) of Eq. 47 expanded to order
4 in (R - A) f and 2 in the drift's R f (thrusting._R_ORDER, _RF_ORDER), so it differs from the grid's by about
0.13 |phi|^2 of itself (measured 2e-6 to 4e-6 on the Galileo case)."""

from __future__ import annotations

import numpy as np
import pytest

from rigidspin.analytic import thrusting as th

RAD = 1.0  # angles in rad
MPS = 1.0  # velocities in m/s
GALILEO = ((2985.0, 2729.0, 4183.0), (-1.253, -1.494, 13.5), (0.0, 0.0, 0.32986722862692824))
GALILEO_F = (7.660, -6.428, 10.0)
MASS = 2000.0


def _grid_at(t, I, M, w0, e0, f, m, vz, mult):
    """The grid's drift and velocity error at each time, each on its own grid from 0 to it (``mult`` x the grid
    rule's points), so that nothing is interpolated."""
    P, _bad, _msgs = th._params_arr(I, M, w0)
    drift, dv = np.zeros(t.shape), np.zeros(t.shape + (3,))
    for i, ti in enumerate(t):
        if ti == 0:
            continue
        hi = np.array([ti])
        n = th._grid_size(hi, P) * mult
        if f is None:
            _g, d = th._drift_arr(hi, P, I, M, w0, e0, n_grid=n)
        else:
            _g, v, d, _c = th._vel_drift_arr(hi, P, I, M, w0, e0, f, np.array([m]), n_grid=n, vz=vz)
            dv[i] = v[0, -1]
        drift[i] = d[0, -1]
    return drift, (dv if f is not None else None)


def _grid_ref(t, I, M, w0, e0, f, m, vz, mult=4):
    """:func:`_grid_at` at ``mult``/2 and ``mult`` x the grid rule's points, Richardson-extrapolated (cumulative
    Simpson: error ~h^4): the reference. A spin through zero converges more slowly (the grid rule spaces its
    points by the average phase rate; on this generator's cases its own values are 3e-5 of the drift off, on
    another up to 1.35e-2; 4x and Richardson 1e-5, 16x 4e-7)."""
    d2, v2 = _grid_at(t, I, M, w0, e0, f, m, vz, mult // 2)
    d4, v4 = _grid_at(t, I, M, w0, e0, f, m, vz, mult)
    return d4 + (d4 - d2) / 15.0, None if f is None else v4 + (v4 - v2) / 15.0


def _random_case(rng, kind):
    """Inertias over two decades, near-axisymmetric and near-degenerate bodies, major and minor axis, spin up,
    down and through zero, torques over three decades, and a horizon whose grid has 3e3 to 3e4 points."""
    scale = 10.0 ** rng.uniform(1.0, 4.0)
    I1, I2 = scale * rng.uniform(0.5, 1.5, 2)
    if kind == "axisym":
        I2 = I1 * (1.0 + 10.0 ** rng.uniform(-9.0, -4.0))
    if kind == "minor":
        I3 = min(I1, I2) * rng.uniform(0.3, 0.95)
    elif kind == "flat":  # I3 near I1 + I2 (k near 1) or near max(I1, I2) (k near 0)
        I3 = max(I1, I2) + (I1 + I2 - max(I1, I2)) * rng.choice([1e-3, 0.999])
    else:
        I3 = max(I1, I2) + rng.uniform(0.05, 0.95) * (I1 + I2 - max(I1, I2))
    Mz = scale * 10.0 ** rng.uniform(-3.0, -1.0) * rng.choice([-1.0, 1.0])
    M = np.r_[Mz * rng.uniform(-0.2, 0.2, 2), Mz]
    w3 = rng.uniform(0.2, 2.0) * (1.0 if Mz > 0 else 1.0)
    if kind == "through":
        w3 = abs(w3) * 0.2
        Mz = -abs(Mz)
        M[2] = Mz
    w0 = np.r_[rng.uniform(-0.01, 0.01, 2) * w3, w3]
    e0 = np.r_[rng.uniform(-0.02, 0.02, 2), rng.uniform(-np.pi, np.pi)]
    p = th._params((I1, I2, I3), M, w0)
    target = 10.0 ** rng.uniform(np.log10(3e3), np.log10(3e4))  # grid points
    lo, hi = 0.0, 1.0
    while th._grid_size_one(hi, p) < target:
        lo, hi = hi, 2 * hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if th._grid_size_one(mid, p) < target else (lo, mid)
    T = hi
    if Mz < 0 and kind != "through":  # spin-down: stop before omega_z = 0
        T = min(T, 0.8 * w3 * I3 / -Mz)
    f = rng.uniform(-10.0, 10.0, 3) * (scale / 1e3)
    # the model is linear in the transverse torque, rates and angles together: scaled so that |phi| stays
    # within 0.05 rad (the small-angle regime, where the velocity's series of R holds)
    ang = th.euler_angles(np.linspace(0.0, T, 4001), (I1, I2, I3), M, w0, e0)
    k = min(1.0, 0.05 / np.abs(ang[:, :2]).max())
    M[:2], w0[:2], e0[:2] = k * M[:2], k * w0[:2], k * e0[:2]
    return (I1, I2, I3), M, w0, e0, f, T


def _check(I, M, w0, e0, f, T, vz, engine, n_times=5, mult=4):
    t = np.linspace(0.0, T, n_times)
    d, v = th._levin_estimates(t, I, M, w0, e0, f, MASS, vz, engine)
    dg, vg = _grid_ref(t, I, M, w0, e0, f, MASS, vz, mult)
    derr = np.abs(d - dg).max() / np.abs(dg).max()
    verr = np.linalg.norm(v - vg, axis=1).max() / np.linalg.norm(vg, axis=1).max() if f is not None else 0.0
    return derr, verr, d, v


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_galileo_estimates_past_the_grid_match_a_dense_grid(engine):
    """Galileo (Eqs. 86-89) to 3,000 s (68,062 grid points): the drift within 1e-7 of the dense grid's
    (the grid rule's own is 2e-6 off), the velocity error within 1e-5."""
    I, M, w0 = GALILEO
    for T in (1000.0, 3000.0):
        derr, verr, d, v = _check(I, M, w0, (0.0, 0.0, 0.0), GALILEO_F, T, "full", engine)
        assert derr <= 1e-7 * RAD and verr <= 1e-5 * MPS
        assert np.abs(d[-1]) > 0.04 * RAD  # a drift that counts: 0.041 rad at 1,000 s


def test_compiled_levin_equals_numpy():
    """The compiled twin against the numpy path: round-off (measured 1e-14 of the largest value)."""
    rng = np.random.default_rng(7)
    for kind in ("up", "minor", "through", "axisym"):
        I, M, w0, e0, f, T = _random_case(rng, kind)
        t = np.sort(rng.uniform(0.0, T, 9))
        for vz in ("full", "eq85"):
            a = th._levin_estimates(t, I, M, w0, e0, f, MASS, vz, "numpy")
            b = th._levin_estimates(t, I, M, w0, e0, f, MASS, vz, "numba")
            assert np.abs(a[0] - b[0]).max() <= 1e-12 * np.abs(a[0]).max()
            assert np.abs(a[1] - b[1]).max() <= 1e-12 * np.abs(a[1]).max()
        a = th._levin_estimates(t, I, M, w0, e0, None, None, "full", "numpy")
        b = th._levin_estimates(t, I, M, w0, e0, None, None, "full", "numba")
        assert b[1] is None and np.abs(a[0] - b[0]).max() <= 1e-12 * np.abs(a[0]).max()


def _sweep(seed, n, kinds):
    rng = np.random.default_rng(seed)
    worst = [0.0, 0.0]
    done = refused = 0
    while done < n:
        kind = kinds[done % len(kinds)]
        I, M, w0, e0, f, T = _random_case(rng, kind)
        vz = ("full", "eq85")[done % 2]
        try:
            derr, verr, _d, _v = _check(I, M, w0, e0, f, T, vz, "numba", mult=16 if kind == "through" else 4)
        except ValueError as exc:  # the model itself refuses the case (its J_0 quadrature bound, dense grids)
            assert "refused rather than run unbounded" in str(exc)
            refused += 1
            assert refused <= n // 4
            continue
        done += 1
        assert derr <= 1e-6 * RAD, (kind, I, M, w0, T, derr)
        # R's series: the velocity error off by about 0.13 |phi|^2 of itself, 3.3e-4 at the cases' 0.05 rad
        # (measured up to 1.2e-4 here, 3.2e-4 by an independent fuzz; 2e-8 with one order more, tried)
        assert verr <= 5e-4 * MPS, (kind, I, M, w0, T, verr)
        worst = [max(worst[0], derr), max(worst[1], verr)]
    return worst


KINDS = ("up", "down", "through", "minor", "axisym", "flat")


def test_estimates_past_the_grid_random_cases():
    """Six seeded cases, one of each kind, against the dense grid (the slow sweep has 120)."""
    _sweep(11, 6, KINDS)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [21, 22, 23])
def test_estimates_past_the_grid_sweep(seed):
    """40 cases a seed over every kind (|phi| <= 0.05 rad): drift within 1e-6, velocity error within 5e-4 of the
    dense grid's."""
    _sweep(seed, 40, KINDS)


def test_an_output_time_does_not_depend_on_the_others():
    """Past LEVIN_FROM the collocation serves however many output times are asked (the grid only where they are
    its points): the grid's linear interpolation between its points had made one case's attitude estimate 4.2 %
    different at the same times asked among 1,017 or 255 (an independent review's case, a spin through zero)."""
    I = (2985.0, 2729.0, 4183.0)
    Mz = I[2] / -310.0
    M, w0 = (-1e-4 * Mz, 1.2e-4 * Mz, Mz), (1e-4, -2e-4, 1.0)
    tt = np.sort(np.random.default_rng(0).uniform(0.0, 1000.0, 1017))
    a = th.attitude_error_estimate(tt, I, M, w0)
    b = th.attitude_error_estimate(tt[::4], I, M, w0)
    assert np.abs(a[::4] - b).max() <= 1e-12 * np.abs(a).max() * RAD


def test_a_node_the_model_refuses_leaves_the_estimates_unknown():
    """Past the grid's limit the collocation evaluates the model at its nodes over [0, t]; where the model refuses
    one (its chirp quadrature's bound, k near 1 here) the solve still returns, with the estimates past the grid's
    limit null and the warning saying why (it raised, an independent review found)."""
    import rigidspin

    c = rigidspin.example("galileo-spinup").replace(inertia=[2985.0, 2729.0, 5714.0 * (1 - 1e-7)], t=[100.0, 2.6e4])
    tr = rigidspin.solve(c, "zero-order")
    assert np.isfinite(tr.error_bound["attitude"][0]) and np.isnan(tr.error_bound["attitude"][1])
    assert np.isnan(tr.error_bound["velocity"][1])
    said = [w for w in tr.warnings if "not computed (null)" in w]
    assert len(said) == 1 and "could not evaluate the model at its nodes" in said[0]
    # a time within the grid's limit among them: the collocation to it (its nodes are fine; the grid would
    # refuse), as when asked without the far one (a second review found the solve raising)
    three = rigidspin.solve(c.replace(t=[100.0, 3000.0, 2.6e4]), "zero-order").error_bound["attitude"]
    two = rigidspin.solve(c.replace(t=[100.0, 3000.0]), "zero-order").error_bound["attitude"]
    assert np.array_equal(three[:2], two) and np.isnan(three[2])
    # bad input is an error, not a refusal taken for unknown estimates
    with pytest.raises(ValueError, match="reshape"):
        th.attitude_error_estimate([1.05e4], c.inertia, c.torque_at_zero, c.omega0, [0.0, 0.0])
