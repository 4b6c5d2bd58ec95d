"""solve_batch throughput (issue 15): per-case time of the vectorised kernels at K = 1e5 final states.

Run: ``PYTHONPATH=src python benchmarks/bench_batch.py [--K 100000] [--quick]``.

* exact solutions: the sphere and Theorems 2-5 (``rigidspin.example("romano-...")``, dispersed
  in the fields that keep each theorem's conditions) and the Euler-Poinsot motion
  (``tumbling-asteroid``, moments and rates dispersed), ``solve_batch(case, "exact", t=[T])``;
* the Galileo-like zero order (``galileo-spinup`` with inertia, torque, omega0 dispersed),
  ``solve_batch(case, "zero-order", t=[T])``, and its attitude / omega accuracy against the
  full equations (DOP853 rtol 1e-13, ``numerical.propagate``) on a few samples;
* the peer a user would write, ``benchmarks/_rk4.py`` (numpy RK4, fixed step), at the
  largest step count tried whose accuracy matches the zero order's, timed at the same K;
* peak traced memory (tracemalloc) of solve_batch at K = 1e4 and 1e5 (chunk 65536);
* the zero order's two engines, ``thrusting.final_state_batch(..., engine="numpy" | "numba")``
  (the numba kernel of ``analytic/_thrusting_nb.py``, optional extra ``fast``), on the same
  dispersed cases; ``--engines`` times both at K = 1e3, 1e4, 1e5 (best of 3 after a warm-up).

Every solve_batch row is timed three ways in the same run: the numpy path, the compiled kernels
(``_thrusting_nb``, ``_spherical_nb``, ``_torque_free_nb``) on one numba thread, and on all of numba's threads
(``numba.get_num_threads()`` at start: ``NUMBA_NUM_THREADS``, by default the machine's cores).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _rk4 import rk4  # noqa: E402
from _timing import best_time  # noqa: E402

import rigidspin  # noqa: E402
from rigidspin.analytic import _thrusting_nb, thrusting  # noqa: E402
from rigidspin.batch import solve_batch  # noqa: E402
from rigidspin.numerical import propagate  # noqa: E402
from rigidspin.rotations import dcm_from_quaternion, quaternion_from_dcm, rotation_angle_between  # noqa: E402

# dispersions (1-sigma) that keep each theorem's conditions (I1 = I2, torque direction, r0 = 0, ...)
EXACT = {
    "romano-sphere": {"omega0": [0.05, 0.05, 0.05], "torque": [0.05, 0.05, 0.05]},
    "romano-theorem2": {"omega0": [0.01, 0.01, 0.1], "torque": [0.0, 0.0, 0.2], "inertia": [0.0, 0.0, 5.0]},
    "romano-theorem3": {"omega0": [0.01, 0.01, 0.0]},
    "romano-theorem4": {"omega0": [0.005, 0.005, 0.0], "torque": [0.02, 0.02, 0.0], "inertia": [0.0, 0.0, 5.0]},
    "romano-theorem5": {"omega0": [0.01, 0.01, 0.1], "inertia": [0.0, 0.0, 5.0]},
    # Euler-Poinsot (issue 13): a tumbling asymmetric body, moments and rates dispersed
    "tumbling-asteroid": {"omega0": [1e-7, 1e-7, 1e-7], "inertia": [1e15, 1e15, 1e15]},
}
GALILEO = {"omega0": [1e-3, 1e-3, 1e-2], "torque": [0.05, 0.05, 0.5], "inertia": [20.0, 20.0, 20.0]}
FIELD = {"inertia": "inertia", "torque": "torque_body", "omega0": "omega0"}


def disperse(case, spec, K, seed=1):
    rng = np.random.default_rng(seed)
    return {n: getattr(case, FIELD[n]) + np.asarray(s) * rng.normal(size=(K, 3)) for n, s in spec.items()}


def per_case(fn, K, repeat):
    return best_time(fn, repeat=repeat, min_time=0.0) / K * 1e6


def peak_mib(fn):
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def galileo_accuracy(case, p, n=5):
    """Worst attitude (rad) and omega (relative) error of the zero order vs DOP853 on n samples."""
    T = float(case.t[-1])
    b = solve_batch(case, "zero-order", t=[T], **{k: v[:n] for k, v in p.items()})
    att = om = 0.0
    refs = []
    for k in range(n):
        ref = propagate([T], p["inertia"][k], p["omega0"][k], torque=p["torque"][k], R0=case.R0,
                        force=case.force_body, mass=case.mass, rtol=1e-13)
        refs.append(ref)
        att = max(att, float(rotation_angle_between(ref.R_NB[-1], b.R_NB[k, -1])))
        om = max(om, float(np.abs(ref.omega[-1] - b.omega[k, -1]).max() / np.abs(ref.omega[-1]).max()))
    return att, om, refs


def rk4_accuracy(case, p, refs, steps, n=5):
    T = float(case.t[-1])
    sl = {k: v[:n] for k, v in p.items()}
    with np.errstate(all="ignore"):  # too few steps diverge
        w, q, _ = rk4(T, steps, sl["inertia"], sl["torque"], sl["omega0"], quaternion_from_dcm(case.R0),
                      force=np.broadcast_to(case.force_body, (n, 3)), mass=case.mass)
    R = dcm_from_quaternion(q)
    att = max(float(rotation_angle_between(refs[k].R_NB[-1], R[k])) for k in range(n))
    om = max(float(np.abs(refs[k].omega[-1] - w[k]).max() / np.abs(refs[k].omega[-1]).max()) for k in range(n))
    return att, om


def engine_call(case, p, engine):
    """The final_state_batch call that solve_batch's zero order makes (R0 = identity), with one engine."""
    T = float(case.t[-1])
    return lambda: thrusting.final_state_batch(T, p["inertia"], p["torque"], p["omega0"], force=case.force_body,
                                               mass=case.mass, fresnel=case.fresnel, vz=case.axial_velocity,
                                               engine=engine)


def engines(Ks=(1_000, 10_000, 100_000)):
    """Per-case time (us) of both engines at each K, best of 3 after a warm-up, and their largest difference."""
    case = rigidspin.example("galileo-spinup")
    print("galileo-spinup zero order, final_state_batch per engine (us/case, best of 3)")
    for K in Ks:
        p = disperse(case, GALILEO, K)
        a = engine_call(case, p, "numpy")()
        b = engine_call(case, p, "numba")()
        d = max(float(np.nanmax(np.abs(a[k] - b[k]))) for k in ("omega", "euler312", "velocity"))
        us = [best_time(engine_call(case, p, e), repeat=3, min_time=0.0) / K * 1e6 for e in ("numpy", "numba")]
        print(f"  K={K:>7d}: numpy {us[0]:7.2f}  numba {us[1]:7.2f}  ({us[0] / us[1]:.1f}x; max |diff| {d:.1e})")


@contextlib.contextmanager
def engine(name, threads=None):
    """solve_batch on one engine: "numpy" (both numpy paths) or "numba" on ``threads`` threads."""
    import numba

    from rigidspin.analytic import spherical, torque_free

    saved = spherical._engine, torque_free._engine, _thrusting_nb.available, numba.get_num_threads()
    try:
        if name == "numpy":
            spherical._engine = torque_free._engine = lambda e, *work: "numpy"
            _thrusting_nb.available = lambda: False
        elif threads:
            numba.set_num_threads(threads)
        yield
    finally:
        spherical._engine, torque_free._engine, _thrusting_nb.available = saved[:3]
        numba.set_num_threads(saved[3])


def three_ways(fn, K, rep, nthreads):
    """Per-case us of ``fn`` on numpy, numba 1 thread, numba ``nthreads`` threads (each after a warm-up)."""
    out = []
    for name, th in (("numpy", None), ("numba", 1), ("numba", nthreads)):
        with engine(name, th):
            fn()
            out.append(per_case(fn, K, rep))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--K", type=int, default=100_000)
    ap.add_argument("--quick", action="store_true", help="one repeat, K = 1e4, memory at 1e4 only")
    ap.add_argument("--engines", action="store_true", help="only the numpy / numba engines at K = 1e3, 1e4, 1e5")
    a = ap.parse_args(argv)
    if a.engines:
        if not _thrusting_nb.available():
            print("numba not installed (extra 'fast'): no compiled engine")
            return
        engines()
        return
    K = 10_000 if a.quick else a.K
    rep = 1 if a.quick else 2
    if not _thrusting_nb.available():
        print("numba not installed (extra 'fast'): numpy only")
        nthreads = 0
    else:
        import numba

        nthreads = numba.get_num_threads()

    def timed(fn):
        return three_ways(fn, K, rep, nthreads) if nthreads else [per_case(fn, K, rep)] + [float("nan")] * 2

    rows = []
    for name, spec in EXACT.items():
        case = rigidspin.example(name)
        p = disperse(case, spec, K)
        T = float(case.t[-1])
        b = solve_batch(case, "exact", t=[T], **p)
        us = timed(lambda case=case, p=p, T=T: solve_batch(case, "exact", t=[T], **p))
        rows.append((f"{name} (exact, {b.solution})", us, f"{int(b.ok.sum())}/{K} ok"))
    case = rigidspin.example("galileo-spinup")
    T = float(case.t[-1])
    p = disperse(case, GALILEO, K)
    zs = timed(lambda: solve_batch(case, "zero-order", t=[T], **p))
    z_us = np.nanmin(zs)
    z_att, z_om, refs = galileo_accuracy(case, p)
    rows.append(("galileo-spinup (zero-order)", zs, f"vs full eqs: att {z_att:.2g} rad, omega {z_om:.2g}"))
    matched = None
    for steps in (64, 128, 256, 384, 512, 768, 1024, 2048, 4096):
        att, om = rk4_accuracy(case, p, refs, steps)
        if att <= z_att and om <= max(z_om, 1e-300):
            matched = (steps, att, om)
            break
    if matched is None:
        matched = (steps, att, om)
    steps, att, om = matched
    force = np.broadcast_to(case.force_body, (K, 3))
    q0 = quaternion_from_dcm(case.R0)
    r_us = per_case(lambda: rk4(T, steps, p["inertia"], p["torque"], p["omega0"], q0, force=force,
                                mass=case.mass), K, rep)
    rows.append((f"numpy RK4, {steps} steps of {T / steps:.3g} s (accuracy-matched)", [r_us] + [float("nan")] * 2,
                 f"att {att:.2g} rad, omega {om:.2g}; zero order {r_us / z_us:.1f}x faster (fastest engine)"))
    print(f"solve_batch, final states, K = {K}; us/case: numpy path, numba 1 thread, numba {nthreads} threads")
    print(f"{'method':58s} {'numpy':>8s} {'nb 1 thr':>8s} {f'nb {nthreads} thr':>8s}  notes")
    for r in rows:
        print(f"{r[0]:58s} " + " ".join(f"{u:8.2f}" for u in r[1]) + f"  {r[2]}")
    print("\npeak traced memory (MiB), solve_batch final states, chunk 65536")
    for name in ("romano-theorem5", "romano-theorem2", "galileo-spinup"):
        case = rigidspin.example(name)
        spec = GALILEO if name == "galileo-spinup" else EXACT[name]
        method = "zero-order" if name == "galileo-spinup" else "exact"
        T = float(case.t[-1])
        out = []
        for Km in ((10_000,) if a.quick else (10_000, 100_000)):
            pm = disperse(case, spec, Km)
            mib = peak_mib(lambda case=case, pm=pm, method=method, T=T: solve_batch(case, method, t=[T], **pm))
            out.append(f"K={Km}: {mib:.0f}")
        print(f"  {name:20s} " + ", ".join(out))


if __name__ == "__main__":
    main()
