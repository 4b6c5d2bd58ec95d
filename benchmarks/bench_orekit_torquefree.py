"""Outside peer for the Euler-Poinsot solution (issue 13): Orekit's ``TorqueFree`` attitude provider.

Run: ``python benchmarks/bench_orekit_torquefree.py`` (needs the optional ``orekit`` extra,
``pip install -e '.[orekit]'``, a Java runtime, and the leap-second table of ``/work/shared/orekit-data``
or ``$OREKIT_DATA``); ``make bench`` runs it when those are there and writes
``benchmarks/orekit_results.txt``. Not part of ``make test``.

For each body: 1,000 times over 100 revolutions (2 pi / |omega0| each), R0 = identity, and

* ``orekit``: the largest rotation angle (rad) between Orekit 13's ``TorqueFree`` and rigidspin's
  ``exact`` (``euler_poinsot.jacobi``), and the largest omega difference relative to ``|omega0|``;
* ``DOP853``: the same for scipy's DOP853 at rtol 1e-13, atol 1e-15 on omega and the 9 entries of
  R_NB (``dR/dt = R [omega]x``), an independent reference: where Orekit is far from rigidspin and
  DOP853 is near it, the difference is Orekit's error. rigidspin's own accuracy is measured in the
  tests against a long-double Taylor integrator and 40-digit mpmath (docs/accuracy.md);
* ``mpmath``: rigidspin against the closed form evaluated in 40-digit mpmath (the tests'
  ``mp_closed_form``) at 20 of the times, bodies in sorted axes: near the separatrix the problem is
  ill-conditioned (the motion moves about 1/mc times faster than the rounding of its inputs), and an
  integrator's or a double-precision evaluation's own rounding grows by that factor; this column shows
  that rigidspin's does not.

Orekit's attitude is the transform N -> B (``R_BN``), its spin omega in body axes; its third angle
is a stored one-period numerical quadrature. Times per 1,000 evaluations include the Python-Java
calls (about half of Orekit's), so they are indicative only.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

# engine "auto" as in a process that has done enough work: the compiled kernels (run_all.py does the same)
os.environ.setdefault("RIGIDSPIN_ENGINE", "numba")
from scipy.integrate import solve_ivp

import rigidspin
from rigidspin.analytic import torque_free
from rigidspin.rotations import rotation_angle_between

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent / "tests" / "analytic"))
from test_torque_free import mp_closed_form  # noqa: E402

DATA = Path(os.environ.get("OREKIT_DATA", "/work/shared/orekit-data"))


def bodies() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Named (inertia, omega0): outside test bodies, the shipped examples, the separatrix's neighbours."""
    out = {
        "Hipparchus TestProblem7": (np.array([0.375, 0.5, 0.625]), np.array([5.0, 0.0, 4.0])),
        "benchmark body (make bench)": (np.array([2.0, 3.1, 4.0]), np.array([0.4, 0.9, 0.2])),
    }
    for name in ("dzhanibekov-flip", "tumbling-asteroid"):
        c = rigidspin.example(name)
        out[f"example {name}"] = (c.inertia, c.omega0)
    I = np.array([1.0, 2.0, 2.5])
    wc_sep = np.sqrt(I[0] * (I[1] - I[0]) / (I[2] * (I[2] - I[1])))  # S = 0 for omega = (1, 0, wc_sep)
    for d in (1e-4, -1e-4, 1e-6, -1e-6, 1e-8, -1e-8, 1e-10, -1e-10):
        out[f"near the separatrix, wc (1 {d:+.0e})"] = (I, np.array([1.0, 0.01, wc_sep * (1.0 + d)]))
    rng = np.random.default_rng(5)
    for k in range(6):
        while True:
            Ir = np.sort(rng.uniform(1.0, 3.0, 3))
            if Ir[0] + Ir[1] > Ir[2]:
                break
        out[f"random body {k + 1}"] = (Ir, rng.normal(size=3))
    return out


def dop853(I, w0, t):
    """omega and R_NB by scipy DOP853 (rtol 1e-13, atol 1e-15) of Euler's equations and dR/dt = R [w]x."""

    def rhs(_, y):
        w, R = y[:3], y[3:].reshape(3, 3)
        dw = (np.cross(I * w, w)) / I
        wx = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        return np.concatenate([dw, (R @ wx).ravel()])

    s = solve_ivp(rhs, (t[0], t[-1]), np.concatenate([w0, np.eye(3).ravel()]), method="DOP853", t_eval=t,
                  rtol=1e-13, atol=1e-15)
    R = s.y[3:].T.reshape(-1, 3, 3)
    u, _, vt = np.linalg.svd(R)  # nearest rotation (the integrator's drift off SO(3) is not an angle)
    return s.y[:3].T, u @ vt


#: A Java loop over getAttitude, so that Orekit's own cost is timed inside the JVM (no Python-Java call per date).
JAVA_TIMER = """
import org.orekit.attitudes.AttitudeProvider;
import org.orekit.frames.Frame;
import org.orekit.time.AbsoluteDate;
import org.orekit.utils.PVCoordinatesProvider;

public final class RigidspinOrekitTimer {
    /** Best of `repeat` runs of getAttitude at t0 + t[i] for every i, nanoseconds per run. */
    public static long best(AttitudeProvider p, PVCoordinatesProvider pv, AbsoluteDate t0, double[] t, Frame f,
                            int repeat) {
        long best = Long.MAX_VALUE;
        double sink = 0.0;
        for (int r = 0; r < repeat; r++) {
            long c0 = System.nanoTime();
            for (double ti : t) {
                sink += p.getAttitude(pv, t0.shiftedBy(ti), f).getRotation().getQ0();
            }
            best = Math.min(best, System.nanoTime() - c0);
        }
        if (sink == 42.0) {
            System.out.print("");
        }
        return best;
    }
}
"""


def _java_timer(jars: list[str]) -> str | None:
    """Compile JAVA_TIMER against Orekit's jars into a temporary folder (its path), or None without javac."""
    import shutil
    import subprocess
    import tempfile

    javac = shutil.which("javac")
    if javac is None:
        return None
    d = tempfile.mkdtemp(prefix="rigidspin-orekit-timer-")
    src = Path(d) / "RigidspinOrekitTimer.java"
    src.write_text(JAVA_TIMER)
    r = subprocess.run([javac, "-cp", os.pathsep.join(jars), "-d", d, str(src)], capture_output=True, text=True)
    return d if r.returncode == 0 else None


def main() -> int:
    try:
        import orekit_jpype as orekit
    except ImportError:
        print("orekit-jpype not installed (pip install -e '.[orekit]'): skipped")
        return 0
    if not (DATA / "tai-utc.dat").is_file():
        print(f"no Orekit data folder with tai-utc.dat at {DATA} (set OREKIT_DATA): skipped")
        return 0
    jar_dir = Path(orekit.__file__).parent / "jars"
    timer_dir = _java_timer([str(p) for p in jar_dir.glob("*.jar")])
    orekit.initVM(additional_classpaths=[timer_dir] if timer_dir else None)
    from java.io import File
    from org.hipparchus.geometry.euclidean.threed import Rotation, Vector3D
    from org.orekit.attitudes import Attitude, Inertia, InertiaAxis, TorqueFree
    from org.orekit.data import DataContext, DirectoryCrawler
    from org.orekit.frames import FramesFactory
    from org.orekit.time import AbsoluteDate, TimeScalesFactory
    from org.orekit.utils import ConstantPVCoordinatesProvider

    DataContext.getDefault().getDataProvidersManager().addProvider(DirectoryCrawler(File(str(DATA))))
    frame = FramesFactory.getEME2000()
    t0 = AbsoluteDate(2000, 1, 1, 12, 0, 0.0, TimeScalesFactory.getTAI())
    pv = ConstantPVCoordinatesProvider(Vector3D(7.0e6, 0.0, 0.0), frame)  # TorqueFree does not use it

    def provider(I, w0):
        att = Attitude(t0, frame, Rotation(np.eye(3).tolist(), 1e-13), Vector3D(*map(float, w0)), Vector3D.ZERO)
        axes = (Vector3D.PLUS_I, Vector3D.PLUS_J, Vector3D.PLUS_K)
        return TorqueFree(att, Inertia(*(InertiaAxis(float(I[k]), axes[k]) for k in range(3))))

    timer = None
    if timer_dir:
        import jpype

        timer = jpype.JClass("RigidspinOrekitTimer")

    def in_java(I, w0, t):
        """Orekit's seconds per 1,000 evaluations inside the JVM (best of 5, after a warm-up run), and to build
        the provider (TorqueFree's constructor), or None without javac."""
        if timer is None:
            return None, None
        tj = jpype.JArray(jpype.JDouble)(list(map(float, t)))
        b0 = time.perf_counter()
        p = provider(I, w0)
        build = time.perf_counter() - b0
        timer.best(p, pv, t0, tj, frame, 3)  # the JIT's warm-up
        return timer.best(p, pv, t0, tj, frame, 5) * 1e-9 * 1000 / len(t), build

    def orekit_torque_free(I, w0, t):
        tf = provider(I, w0)
        R, W = np.empty((len(t), 3, 3)), np.empty((len(t), 3))
        for k, tk in enumerate(t):
            a = tf.getAttitude(pv, t0.shiftedBy(float(tk)), frame)
            R[k] = np.array([list(r) for r in a.getRotation().getMatrix()]).T  # R_NB = R_BN^T
            W[k] = list(a.getSpin().toArray())
        return W, R

    lines = ["Euler-Poinsot: Orekit 13 TorqueFree, scipy DOP853 (rtol 1e-13, atol 1e-15) and the closed form in "
             "40-digit mpmath (20 of the times)",
             "against rigidspin's exact, 1,000 times over 100 revolutions: largest attitude difference (rad) and "
             "omega difference / |omega0|; times per 1,000 evaluations: rigidspin's solve, Orekit's getAttitude "
             "timed inside the JVM (a Java loop, best of 5 after a warm-up; 'build' its TorqueFree constructor, "
             "from Python) and through JPype (a Python loop: one Python-Java call per date)",
             f"{'body':38s} {'mc':>8s} {'regime':>7s} {'Orekit att':>11s} {'omega':>9s} {'DOP853 att':>11s} "
             f"{'omega':>9s} {'mpmath att':>11s} {'omega':>9s} {'rigidspin':>10s} {'Orekit JVM':>10s} "
             f"{'build':>7s} {'via JPype':>9s}"]
    for name, (I, w0) in bodies().items():
        inv = torque_free.invariants(I, w0)
        wn = float(np.linalg.norm(w0))
        t = np.linspace(0.0, 100 * 2 * np.pi / wn, 1000)
        case = rigidspin.Case(inertia=I, omega0=w0, t=t)
        tr = rigidspin.solve(case, "exact")
        c0 = time.perf_counter()
        rigidspin.solve(case, "exact")
        c1 = time.perf_counter()
        W, R = orekit_torque_free(I, w0, t)
        c2 = time.perf_counter()
        jvm, build = in_java(I, w0, t)
        Wd, Rd = dop853(I, w0, t)
        sel = np.linspace(0, len(t) - 1, 20).astype(int)
        assert np.all(np.diff(I) > 0), name  # mp_closed_form takes sorted axes (every body here has them)
        Wm, Rm = mp_closed_form(I, w0, t[sel], attitude=True)

        def diff(W_, R_, k=slice(None)):
            a, o = rotation_angle_between(R_, tr.R_NB[k]).max(), np.abs(W_ - tr.omega[k]).max() / wn
            return f"{a:11.1e} {o:9.1e}" if np.isfinite(a) and np.isfinite(o) else f"{'not finite':>11s} {'':9s}"

        lines.append(f"{name:38s} {inv.get('mc', np.nan):8.1e} {inv['regime']:>7s} {diff(W, R)} {diff(Wd, Rd)} "
                     f"{diff(Wm, Rm, sel)} "
                     f"{(c1 - c0) * 1e3:8.2f}ms "
                     + (f"{jvm * 1e3:8.2f}ms {build * 1e3:5.1f}ms " if jvm is not None
                        else f"{'no javac':>10s} {'':7s} ")
                     + f"{(c2 - c1) * 1e3:7.0f}ms")
        print(lines[-1], flush=True)
    (HERE / "orekit_results.txt").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
