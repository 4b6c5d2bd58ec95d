"""What rigidspin costs inside Orekit: ``rigidspin.orekit.attitude_provider`` called through JPype (issue 25).

Run: ``python benchmarks/bench_orekit_provider.py`` (the optional ``orekit`` extra and a Java runtime; Orekit's
leap-second table from ``tests/data/orekit-data`` or ``$OREKIT_DATA``); ``make bench`` runs it where those are
there and writes ``benchmarks/orekit_provider_results.txt``. Not part of ``make test``.

For three shipped cases (an exact spin-up, the Galileo spin-up's zero order, a three-phase timeline), per date
through JPype (Orekit calling the Python provider, as a propagator does):

* ``uncached``: ``getAttitude`` at 200 new dates (one closed-form evaluation each);
* ``cached``: the same dates again (Orekit asks a date several times in a step);
* ``prefetch``: ``provider.core.prefetch(dates)`` then the 200 calls (one vectorised evaluation);
* ``propagate``: a ``KeplerianPropagator`` with the provider, ``propagate`` to 200 dates in turn, per date
  (the orbit's own cost included; Orekit asks the attitude there).

Best of 3 runs, each engine in a fresh process: ``auto`` (a one-off use: numpy) and ``numba`` pinned.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import rigidspin  # noqa: E402

DATA = Path(os.environ.get("OREKIT_DATA", ROOT / "tests" / "data" / "orekit-data"))
CASES = ("romano-theorem3", "galileo-spinup", "galileo-timeline")
N = 200


def main() -> int:
    """Both engines, each in a fresh process (auto as a one-off use chooses it: numpy; and numba pinned)."""
    import subprocess

    try:
        import orekit_jpype  # noqa: F401
    except ImportError:
        print("orekit-jpype is not installed: skipped")
        return 0
    text = []
    for engine in ("auto", "numba"):
        env = {k: v for k, v in os.environ.items() if k != "RIGIDSPIN_ENGINE"}
        if engine != "auto":
            env["RIGIDSPIN_ENGINE"] = engine
        r = subprocess.run([sys.executable, __file__, "--one"], env=env, capture_output=True, text=True, timeout=900)
        if r.returncode:
            print(r.stderr[-2000:])
            return r.returncode
        print(r.stdout, end="")
        text.append(r.stdout)
    out = ROOT / "benchmarks" / "orekit_provider_results.txt"
    out.write_text("".join(text), encoding="utf-8")
    print(f"wrote {out}")
    return 0


def one() -> int:
    import orekit_jpype

    orekit_jpype.initVM()
    from java.io import File
    from org.orekit.data import DataContext, DirectoryCrawler

    DataContext.getDefault().getDataProvidersManager().addProvider(DirectoryCrawler(File(str(DATA))))
    from org.orekit.frames import FramesFactory
    from org.orekit.orbits import KeplerianOrbit, PositionAngleType
    from org.orekit.propagation.analytical import KeplerianPropagator
    from org.orekit.time import AbsoluteDate, TimeScalesFactory
    from org.orekit.utils import Constants

    from rigidspin.orekit import attitude_provider

    epoch = AbsoluteDate(2026, 12, 23, 6, 30, 0.0, TimeScalesFactory.getTAI())
    eme = FramesFactory.getEME2000()
    orbit = KeplerianOrbit(7.0e6, 0.001, 0.9, 0.1, 0.2, 0.3, PositionAngleType.MEAN, eme, epoch,
                           Constants.EIGEN5C_EARTH_MU)
    lines = [f"# rigidspin.orekit.attitude_provider through JPype, {N} dates, best of 3, ms per date "
             f"({time.strftime('%Y-%m-%d %H:%M')}, load {os.getloadavg()[0]:.2f}, engine auto = "
             f"{os.environ.get('RIGIDSPIN_ENGINE', 'auto')})",
             f"{'case':22s} {'solution':40s} {'build':>8s} {'uncached':>9s} {'cached':>8s} {'prefetch':>9s} "
             f"{'propagate':>10s}"]
    for name in CASES:
        case = rigidspin.example(name)
        dates = [epoch.shiftedBy(float(x)) for x in np.linspace(0.25, case.t[-1] - 0.25, N)]
        best = {k: np.inf for k in ("build", "uncached", "cached", "prefetch", "propagate")}
        for _ in range(3):
            t0 = time.perf_counter()
            p = attitude_provider(case, epoch, eme)
            t1 = time.perf_counter()
            for d in dates:
                p.getAttitude(orbit, d, eme)
            t2 = time.perf_counter()
            for d in dates:
                p.getAttitude(orbit, d, eme)
            t3 = time.perf_counter()
            q = attitude_provider(p.core.ephemeris, epoch, eme)
            t4 = time.perf_counter()
            q.core.prefetch(dates)
            for d in dates:
                q.getAttitude(orbit, d, eme)
            t5 = time.perf_counter()
            prop = KeplerianPropagator(orbit, attitude_provider(p.core.ephemeris, epoch, eme))
            t6 = time.perf_counter()
            for d in dates:
                prop.propagate(d)
            t7 = time.perf_counter()
            for k, v in (("build", (t1 - t0) * 1e3), ("uncached", (t2 - t1) / N * 1e3), ("cached", (t3 - t2) / N * 1e3),
                         ("prefetch", (t5 - t4) / N * 1e3), ("propagate", (t7 - t6) / N * 1e3)):
                best[k] = min(best[k], v)
        lines.append(f"{name:22s} {p.core.ephemeris.solution[:40]:40s} {best['build']:8.1f} {best['uncached']:9.3f} "
                     f"{best['cached']:8.4f} {best['prefetch']:9.3f} {best['propagate']:10.3f}")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(one() if "--one" in sys.argv else main())
