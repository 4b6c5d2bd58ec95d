"""Speed of ``special.hyp1f1`` vs mpmath, and of ``sphere_attitude`` vs horizon.

Run: ``PYTHONPATH=src python benchmarks/bench_hyp1f1.py``.  Prints two tables:

1. ns per point of ``hyp1f1(a, b, i y)`` (N points on one ray, one (a, b)) and
   of ``mpmath.hyp1f1`` at 17 digits (the accuracy ``hyp1f1`` delivers, checked
   in the same run against mpmath at 40 digits), with the speed ratio.
2. us per ``sphere_attitude`` evaluation at t = 1e2, 1e4, 1e6 s (batches of
   times around each t), for a small and a large sphere parameter k.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import mpmath
import numpy as np

from rigidspin.analytic.spherical import sphere_attitude
from rigidspin.special.hyp1f1 import hyp1f1

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _timing  # noqa: E402

best_time = functools.partial(_timing.best_time, repeat=3, min_time=0.1)


def bench_hyp1f1():
    print("hyp1f1(a, b, i y): fast routes vs mpmath.hyp1f1")
    print(f"{'a':>10} {'b':>4} {'y range':>14} {'N':>6} {'ns/pt':>10} {'mpmath ns/pt':>13}"
          f" {'ratio':>8} {'max rel err':>12}")
    rng = np.random.default_rng(0)
    for a, b, lo, hi in [
        (1 + 0.5j, 1.5, 0, 2),
        (1 + 0.5j, 1.5, 2, 8),
        (2 + 10j, 0.5, 0, 4),
        (1.5 - 50j, 2.5, 0, 4),
        (1.5 - 50j, 2.5, 4, 8),
    ]:
        N = 2000
        y = 10 ** rng.uniform(lo, hi, N)
        z = 1j * y
        t_fast = best_time(lambda: hyp1f1(a, b, z)) / N
        v = hyp1f1(a, b, z)
        sub = rng.choice(N, 20, replace=False)

        def mp_run():
            with mpmath.workdps(17):
                for i in sub:
                    mpmath.hyp1f1(a, b, complex(z[i]))

        t_mp = best_time(mp_run, repeat=2) / sub.size
        with mpmath.workdps(40):
            ref = np.array([complex(mpmath.hyp1f1(a, b, complex(z[i]))) for i in sub])
        err = np.max(np.abs(v[sub] - ref) / np.abs(ref))
        print(f"{a!s:>10} {b:>4} {f'1e{lo}..1e{hi}':>14} {N:>6} {t_fast * 1e9:>10.0f}"
              f" {t_mp * 1e9:>13.0f} {t_mp / t_fast:>8.0f} {err:>12.1e}")


def bench_sphere():
    print()
    print("sphere_attitude: us per evaluation (batch of 1000 times around t)")
    print(f"{'k':>8} {'t = 1e2':>10} {'t = 1e4':>10} {'t = 1e6':>10} {'max/min':>8}")
    for k, U in [(0.5, 0.01), (5.0, 0.01), (20.0, 0.01)]:
        w0 = np.array([k * np.sqrt(U), 0.0, 0.2])
        wd = np.array([0.0, 0.001, U])
        row = []
        for T in [1e2, 1e4, 1e6]:
            t = T + np.linspace(0, 10, 1000)
            row.append(best_time(lambda: sphere_attitude(t, w0, wd)) / t.size * 1e6)
        print(f"{k:>8} {row[0]:>10.2f} {row[1]:>10.2f} {row[2]:>10.2f} {max(row) / min(row):>8.2f}")
    print("single-time calls (us per call):")
    for k, U in [(0.5, 0.01), (20.0, 0.01)]:
        w0 = np.array([k * np.sqrt(U), 0.0, 0.2])
        wd = np.array([0.0, 0.001, U])
        row = [best_time(lambda: sphere_attitude(T, w0, wd)) * 1e6 for T in [1e2, 1e4, 1e6]]
        print(f"{k:>8} {row[0]:>10.0f} {row[1]:>10.0f} {row[2]:>10.0f} {max(row) / min(row):>8.2f}")


if __name__ == "__main__":
    bench_hyp1f1()
    bench_sphere()
