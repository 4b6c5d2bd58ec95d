"""A process of one-time evaluations under ``engine="auto"``: what an Ephemeris (and so an Orekit provider) costs.

``auto`` rents the numpy path until this process's numpy work in a kernel family pays for loading the compiled
kernels (``analytic._common.resolve_engine``; docs/speed.md, "Engines"); its promise is a total of about twice the
better choice in hindsight. A single output time's numpy path is milliseconds of double-double set-up, so a
process asking one date after another is where that promise is tested.

For each case, 1,000 dates (uniform random over the case's span, seeded) are asked one by one of
``rigidspin.ephemeris.ephemeris(case).at([t])``, each engine in a new process with numba's cache warm:
``auto`` (``RIGIDSPIN_ENGINE`` unset), ``numpy`` and ``numba`` pinned. Each total is the ephemeris' build (one
solve over the span; where numba is pinned, the kernels' load) and the 1,000 dates, so the better choice in
hindsight is the smaller of the two pinned totals; the last column is ``auto`` against it. ``switched`` is the
date at which ``auto`` took the compiled kernels (0: in the build).

Writes ``benchmarks/repeated_calls_results.txt``; in ``make bench``. About a minute.

    PYTHONPATH=src python benchmarks/bench_repeated_calls.py
"""

from __future__ import annotations

import datetime
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: (label, example, time.stop or None for the example's own): the last, Galileo's zero order over 3,000 s, where each
#: date's error estimates (a nutation grid over [0, t], which an Ephemeris throws away) cost up to 70 ms before
#: registry.motion_only
CASES = (("romano-theorem3", "romano-theorem3", None), ("romano-sphere", "romano-sphere", None),
         ("tumbling-asteroid", "tumbling-asteroid", None), ("galileo-spinup", "galileo-spinup", None),
         ("galileo-spinup, 3,000 s", "galileo-spinup", 3000.0))
N = 1000

_ONE = """
import json, sys, time
import numpy as np
import rigidspin
from rigidspin.analytic import _common
from rigidspin.ephemeris import ephemeris
c = rigidspin.example({name!r})
if {stop!r} is not None:
    c = c.replace(t=np.linspace(0.0, {stop!r}, 301))
t0 = time.perf_counter()
e = ephemeris(c)  # one solve over the whole span (the provider's build)
ts = np.random.default_rng(20261224).uniform(0.0, e.span, {n})
switched = 0 if _common._loaded else None
for k, t in enumerate(ts):
    e.at([t])
    if switched is None and _common._loaded:
        switched = k
total = time.perf_counter() - t0
print(json.dumps({{"total": total, "switched": switched}}))
"""


def _run(name: str, stop, engine: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "RIGIDSPIN_ENGINE"}
    if engine != "auto":
        env["RIGIDSPIN_ENGINE"] = engine
    r = subprocess.run([sys.executable, "-c", _ONE.format(name=name, stop=stop, n=N)], env=env, capture_output=True,
                       text=True, timeout=600, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    subprocess.run([sys.executable, "-m", "rigidspin.cli", "compile"], check=True, capture_output=True)  # warm
    load = os.getloadavg()[0]
    lines = [f"# {N:,} one-time Ephemeris evaluations in a new process, s in total "
             f"({datetime.datetime.now():%Y-%m-%d %H:%M}, load {load:.2f}, {os.cpu_count()} cores, warm numba cache)",
             f"{'case':24s} {'auto':>7s} {'numpy':>7s} {'numba':>7s} {'switched':>9s} {'auto / best':>12s}"]
    for label, name, stop in CASES:
        got = {eng: _run(name, stop, eng) for eng in ("auto", "numpy", "numba")}
        best = min(got["numpy"]["total"], got["numba"]["total"])
        sw = got["auto"]["switched"]
        lines.append(f"{label:24s} {got['auto']['total']:7.2f} {got['numpy']['total']:7.2f} "
                     f"{got['numba']['total']:7.2f} {('-' if sw is None else f'date {sw}'):>9s} "
                     f"{got['auto']['total'] / best:12.2f}")
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    (HERE / "repeated_calls_results.txt").write_text(text, encoding="utf-8")
    print(text, end="")


if __name__ == "__main__":
    main()
