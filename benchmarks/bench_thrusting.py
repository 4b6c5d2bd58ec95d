"""Beck & Longuski closed forms: speed against DOP853 (issue 7 goals).

Run: ``PYTHONPATH=src python benchmarks/bench_thrusting.py [--quick]``.

Prints one table:

* Galileo spin-up (``rigidspin.example("galileo-spinup")``), 1000 output
  times over 222 s: ``solve(case, "zero-order")`` (omega + attitude + velocity
  + attitude error estimate) and its parts, next to ``numerical.propagate``
  (DOP853, full equations) at rtol 1e-4 .. 1e-6 with the error of each
  against a tight (rtol 1e-12) integration, so that speed is compared at
  matched accuracy (the zero-order solution itself is ~2.7e-3 rad and
  ~5e-5 m/s from the full equations on this case);
* one evaluation (angles + velocity) at t = 1e2, 1e4, 1e6 s: the spin-up
  keeps going, omega_z = 0.33 + 3.2e-3 t rad/s (3.2e3 rad/s at 1e6 s;
  physically meaningless, but it exercises |rho| tau^2/2 up to ~1e9);
* ``final_state_batch`` per-case cost at K = 1e3, 1e5, 1e6 dispersed
  Galileo-like cases (inertia, torque, omega0 dispersed; force and mass fixed).

Timings are wall-clock best-of-n on whatever machine runs it (the numbers
in the module docstrings were taken on a shared 2-core machine, +-30 %).
``solve`` gets angles and velocity from one evaluation
(:func:`rigidspin.analytic.thrusting.angles_and_velocity`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import rigidspin
from rigidspin.analytic import thrusting
from rigidspin.numerical import propagate
from rigidspin.rotations import rotation_angle_between

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import best_time  # noqa: E402


def best(fun, n=3):
    """Best single call of ``n``, seconds."""
    return best_time(fun, repeat=n, min_time=0.0)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="K up to 1e5 only")
    args = ap.parse_args(argv)
    case = rigidspin.example("galileo-spinup").replace(t=np.linspace(0.0, 222.0, 1000))
    I, M, F, m, w0 = case.inertia, case.torque_at_zero, case.force_body, case.mass, case.omega0
    t = case.t
    rows = []
    rows.append(("Galileo 1000 t: solve(zero-order), all parts", best(lambda: rigidspin.solve(case, "zero-order"))))
    rows.append(("  euler_angles", best(lambda: thrusting.euler_angles(t, I, M, w0))))
    rows.append(("  velocity (vz=full)", best(lambda: thrusting.velocity(t, I, M, F, m, w0))))
    rows.append(("  velocity (vz=eq85)", best(lambda: thrusting.velocity(t, I, M, F, m, w0, vz="eq85"))))
    rows.append(("  attitude_error_estimate", best(lambda: thrusting.attitude_error_estimate(t, I, M, w0))))
    ref = propagate(t, I, w0, torque=M, force=F, mass=m, v0=np.zeros(3), euler0=np.zeros(3), rtol=1e-12)
    tr = rigidspin.solve(case, "zero-order")
    an_att = rotation_angle_between(tr.R_NB, ref.R_NB).max()
    an_v = np.abs(tr.velocity - ref.velocity).max()
    print(f"zero-order vs full equations: attitude {an_att:.2e} rad, velocity {an_v:.2e} m/s")
    for rtol in (1e-4, 1e-5, 1e-6):
        P = propagate(t, I, w0, torque=M, force=F, mass=m, v0=np.zeros(3), euler0=np.zeros(3), rtol=rtol)
        ea = rotation_angle_between(P.R_NB, ref.R_NB).max()
        ev = np.abs(P.velocity - ref.velocity).max()
        dt = best(lambda rtol=rtol: propagate(t, I, w0, torque=M, force=F, mass=m, v0=np.zeros(3),
                                              euler0=np.zeros(3), rtol=rtol), 2)
        rows.append((f"DOP853 full eqs rtol {rtol:g} (att {ea:.1e} rad, v {ev:.1e} m/s)", dt))
    for T in (1e2, 1e4, 1e6):
        tau = w0[2] + M[2] / I[2] * T
        rho_phase = 0.4624 * I[2] / M[2] * tau**2 / 2
        rows.append((f"one evaluation t = {T:.0e} s (|rho| tau^2/2 = {rho_phase:.1e}): angles + velocity",
                     best(lambda T=T: (thrusting.euler_angles(T, I, M, w0),
                                       thrusting.velocity(T, I, M, F, m, w0)), 5)))
    rng = np.random.default_rng(0)
    for K in ((1000, 100_000) if args.quick else (1000, 100_000, 1_000_000)):
        Ik = I * (1 + 0.01 * rng.standard_normal((K, 3)))
        Mk = M + np.array([0.1, 0.1, 0.5]) * rng.standard_normal((K, 3))
        wk = w0 + np.array([0.005, 0.005, 0.01]) * rng.standard_normal((K, 3))
        for vz in ("full", "eq85"):
            dt = best(lambda vz=vz: thrusting.final_state_batch(222.0, Ik, Mk, wk, F, m, vz=vz), 1)
            rows.append((f"final_state_batch K = {K:.0e}, vz={vz}: per case", dt / K))
    w = max(len(r[0]) for r in rows)
    for name, sec in rows:
        val = f"{sec * 1e3:10.3f} ms" if sec >= 1e-4 else f"{sec * 1e6:10.3f} us"
        print(f"{name:<{w}}  {val}")


if __name__ == "__main__":
    main()
