"""Speed (and optionally accuracy) of rigidspin.special's Fresnel and Ei functions.

Prints a table of ns per point on N points (default 1e6) for each function,
next to scipy.special's real ``fresnel`` and ``sici`` and complex ``exp1``,
and mpmath (timed on a few hundred points and scaled). Each time is the
minimum of ``--repeat`` runs of process CPU time (time.process_time, so that other
load on the machine counts less), the baselines timed in the same loop, so the
ratios hold on a loaded machine even when the absolute numbers do not.

    PYTHONPATH=src python benchmarks/bench_special.py [--n 1000000] [--repeat 5]
    PYTHONPATH=src python benchmarks/bench_special.py --accuracy   # vs mpmath, 60 digits

Two argument sets: ``moderate`` (uniform on [-10, 10]; |x| for Ei) and
``wide`` (log-uniform |x| on [1e-3, 1e8], random signs).
"""

from __future__ import annotations

import argparse
import time

import mpmath as mp
import numpy as np
from scipy import special as sc

from rigidspin.special import expint as X
from rigidspin.special import fresnel as F


def _time(fn, x, repeat):
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn(x)
        best = min(best, time.process_time() - t0)
    return best / x.size * 1e9


def _mp_E(x):
    x = mp.mpf(float(x))
    return mp.fresnelc(x) - 1j * mp.fresnels(x)


def _mp_Ei(x):
    x = mp.mpf(float(x))
    return -mp.ci(x) - 1j * (mp.si(x) - mp.pi / 2)


def speed(n, repeat):
    rng = np.random.default_rng(12345)
    sets = {
        "moderate": rng.uniform(-10.0, 10.0, n),
        "wide": np.exp(rng.uniform(np.log(1e-3), np.log(1e8), n)) * rng.choice([-1.0, 1.0], n),
    }
    rows = [
        ("scipy.special.fresnel (real S, C)", lambda x: sc.fresnel(x), False),
        ("fresnel_e", F.fresnel_e, False),
        ("fresnel_tail", F.fresnel_tail, False),
        ("fresnel_aux", F.fresnel_aux, False),
        ("exp_i_pi_half_sq", F.exp_i_pi_half_sq, False),
        ("fresnel_e_integral", F.fresnel_e_integral, False),
        ("fresnel_e2 (at pi x^2/2)", lambda x: F.fresnel_e2(0.5 * np.pi * x * x), False),
        ("fresnel_e_boersma", F.fresnel_e_boersma, False),
        ("scipy.special.sici (real Si, Ci)", lambda x: sc.sici(x), True),
        ("scipy.special.exp1(-1j x) (complex)", lambda x: sc.exp1(-1j * x), True),
        ("ei", X.ei, True),
        ("ei_aux", X.ei_aux, True),
        ("ei_integral", X.ei_integral, True),
        ("ei_sq_integral (rho = 2)", lambda x: X.ei_sq_integral(x, 2.0), False),
    ]
    m = 300
    print(f"ns per point, N = {n}, best of {repeat}")
    print(f"{'function':40s} {'moderate':>10s} {'wide':>10s}")
    for name, fn, positive in rows:
        vals = []
        for x in sets.values():
            xx = np.abs(x) if positive else x
            vals.append(_time(fn, xx, repeat))
        print(f"{name:40s} {vals[0]:10.1f} {vals[1]:10.1f}")
    mp.mp.dps = 20
    mp_rows = (("mpmath fresnelc + fresnels (dps 20)", _mp_E), ("mpmath ci + si (dps 20)", _mp_Ei))
    for name, fn in mp_rows:
        vals = []
        for x in sets.values():
            xs = np.abs(x[:m]) + (1e-3 if fn is _mp_Ei else 0.0)
            t0 = time.process_time()
            for v in xs:
                fn(v)
            vals.append((time.process_time() - t0) / m * 1e9)
        print(f"{name:40s} {vals[0]:10.0f} {vals[1]:10.0f}   (on {m} points)")


def accuracy(npts):
    """Max and median relative error against mpmath per region (60 digits: the
    phase pi x^2/2 at x = 1e15 eats 30 of them)."""
    mp.mp.dps = 60
    rng = np.random.default_rng(7)
    regions = [(1e-8, 1.0), (1.0, 5.5), (5.5, 12.0), (12.0, 1e3), (1e3, 1e6), (1e6, 1e8),
               (1e8, 1e15)]
    print(f"relative error vs mpmath (dps 60), {npts} points per region, log-uniform, both signs")
    print(f"{'region':>16s} {'E max':>9s} {'E med':>9s} {'tail max':>9s} {'tail med':>9s}"
          f" {'Ei max':>9s} {'Ei med':>9s} {'Boersma abs max':>16s}")
    for lo, hi in regions:
        x = np.exp(rng.uniform(np.log(lo), np.log(hi), npts)) * rng.choice([-1.0, 1.0], npts)
        E = F.fresnel_e(x)
        T = F.fresnel_tail(x)
        B = F.fresnel_e_boersma(x)
        V = X.ei(np.abs(x))
        eE, eT, eV, eB = [], [], [], []
        for xi, e, t, b, v in zip(x, E, T, B, V):
            r = _mp_E(xi)
            tr = r - mp.sign(xi) * (1 - 1j) / 2
            eE.append(float(abs(e - r) / abs(r)))
            eT.append(float(abs(t - tr) / abs(tr)))
            eB.append(float(abs(b - r)))
            rv = _mp_Ei(abs(xi))
            eV.append(float(abs(v - rv) / abs(rv)))
        print(f"{lo:7.0e}-{hi:7.0e} {max(eE):9.1e} {np.median(eE):9.1e} {max(eT):9.1e}"
              f" {np.median(eT):9.1e} {max(eV):9.1e} {np.median(eV):9.1e} {max(eB):16.1e}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1_000_000)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--accuracy", action="store_true", help="error table vs mpmath instead")
    p.add_argument("--npts", type=int, default=300, help="points per region for --accuracy")
    a = p.parse_args(argv)
    if a.accuracy:
        accuracy(a.npts)
    else:
        speed(a.n, a.repeat)


if __name__ == "__main__":
    main()
