"""First calls in a fresh environment: each user-facing operation in a new process with an empty numba cache
(``NUMBA_CACHE_DIR`` a new folder, ``RIGIDSPIN_ENGINE`` unset: what ``pip install rigidspin`` gives), then the
same in a new process once the background compile it started is done, then with ``rigidspin compile`` run ahead;
last, the cache load of each kernel family in a new process (numba's own start apart).

Writes ``benchmarks/first_call_results.txt`` (included in docs/speed.md). About 4 minutes on 2 cores (each
family is compiled twice: once in the background, once by ``rigidspin compile``).

    PYTHONPATH=src python benchmarks/bench_first_call.py
"""

from __future__ import annotations

import datetime
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: One operation per line: label, then Python code run in a fresh process (after ``import rigidspin``); the
#: code's own time (the operation's first call) is measured inside the process.
OPS = [
    ("solve(galileo-spinup), 1,000 times", "rigidspin.solve(rigidspin.example('galileo-spinup'))"),
    ("solve(romano-theorem3)", "rigidspin.solve(rigidspin.example('romano-theorem3'))"),
    ("solve(dzhanibekov-flip)", "rigidspin.solve(rigidspin.example('dzhanibekov-flip'))"),
    ("solve_batch(romano-theorem2), K=1e4 final states",
     "c = rigidspin.example('romano-theorem2'); "
     "rigidspin.solve_batch(c, omega0=c.omega0 * np.linspace(1, 1.2, 10000)[:, None], t=c.t[-1:])"),
    ("solve_batch(romano-theorem2), K=1e5 final states",
     "c = rigidspin.example('romano-theorem2'); "
     "rigidspin.solve_batch(c, omega0=c.omega0 * np.linspace(1, 1.2, 100000)[:, None], t=c.t[-1:])"),
    ("solve_batch(dzhanibekov-flip), K=1e4 final states",
     "c = rigidspin.example('dzhanibekov-flip'); "
     "rigidspin.solve_batch(c, omega0=c.omega0 * np.linspace(1, 1.01, 10000)[:, None], t=c.t[-1:])"),
    ("disperse galileo-spinup, 2,000 samples (shipped file)",
     "import tomllib; from rigidspin.examples import example_text; c = rigidspin.example('galileo-spinup'); "
     "d = tomllib.loads(example_text('galileo-spinup.dispersion')); "
     "rigidspin.solve_dispersion(c, d['vary'], d['samples'], d['seed'], t=c.t[-1:])"),
]

_RUN = """
import sys, time
t0 = time.perf_counter()
import numpy as np
import rigidspin
from rigidspin.analytic import _common
t1 = time.perf_counter()
{code}
t2 = time.perf_counter()
print(f"{{t1 - t0:.3f}} {{t2 - t1:.3f}} {{','.join(sorted(_common._loaded)) or '-'}} "
      f"{{','.join(sorted(_common._compiling)) or '-'}}")
"""


def _run(code: str, env: dict) -> tuple[float, float, float, str, str]:
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", _RUN.format(code=code)], env=env, capture_output=True, text=True,
                       timeout=600)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    imp, call, loaded, compiling = r.stdout.split()
    return wall, float(imp), float(call), loaded, compiling


#: A new process with a warm cache loading the three kernel families in turn (RIGIDSPIN_ENGINE=numba): numba's
#: import, then each family's first solve (the first one also sets up numba's CPU target, once per process).
_LOADS = """
import os, sys, time
import numpy as np, scipy.special, scipy.integrate
import rigidspin
from rigidspin.analytic import axisymmetric, spherical, spinup, thrusting, torque_free
os.environ["RIGIDSPIN_ENGINE"] = "numba"
ex = {{"spherical": ("romano-theorem2", "exact"), "torque_free": ("tumbling-asteroid", "exact"),
      "thrusting": ("galileo-spinup", "zero-order")}}
cases = {{f: rigidspin.example(n) for f, (n, _m) in ex.items()}}
t0 = time.perf_counter()
import numba
out = [f"{{time.perf_counter() - t0:.3f}}"]
for f in {order!r}:
    t0 = time.perf_counter()
    rigidspin.solve(cases[f], ex[f][1])
    out.append(f"{{f}}={{time.perf_counter() - t0:.3f}}")
print(" ".join(out))
"""


def _loads(env: dict, order: tuple[str, ...]) -> str:
    r = subprocess.run([sys.executable, "-c", _LOADS.format(order=order)], env=env, capture_output=True, text=True,
                       timeout=600)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    imp, *fams = r.stdout.split()
    return f"numba import {imp} s; first solve on " + ", then ".join(
        f"{f.split('=')[0]} {f.split('=')[1]} s" for f in fams)


def _wait_for_compiles(env: dict) -> float:
    """Wait until no background compile holds its lock (their lock files name the cache folder)."""
    from rigidspin.analytic import _common

    old = os.environ.get("NUMBA_CACHE_DIR")
    os.environ["NUMBA_CACHE_DIR"] = env["NUMBA_CACHE_DIR"]
    t0 = time.perf_counter()
    try:
        time.sleep(2.0)
        while any(_common._lock_alive(f) for f in _common.FAMILIES):
            time.sleep(0.5)
    finally:
        if old is None:
            os.environ.pop("NUMBA_CACHE_DIR")
        else:
            os.environ["NUMBA_CACHE_DIR"] = old
    return time.perf_counter() - t0


def _env(cache: str) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("RIGIDSPIN_")}
    env["NUMBA_CACHE_DIR"] = cache
    env["PYTHONPATH"] = str(HERE.parent / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


def main() -> None:
    lines = [f"# first calls in a fresh environment, {datetime.datetime.now():%Y-%m-%d %H:%M} "
             f"(load {os.getloadavg()[0]:.2f}), {os.cpu_count()} cores",
             "# wall: the whole new process; call: the operation inside it; engine: the kernel families loaded "
             "(- : the numpy path); compiling: started in the background",
             f"{'operation':56s} {'state':22s} {'wall s':>7s} {'call s':>7s}  engine / compiling"]
    with tempfile.TemporaryDirectory() as tmp:
        for label, code in OPS:
            env = _env(os.path.join(tmp, f"cache-{len(lines)}"))
            for state in ("empty cache", "after its compile"):
                wall, _imp, call, loaded, compiling = _run(code, env)
                lines.append(f"{label:56s} {state:22s} {wall:7.2f} {call:7.2f}  {loaded} / {compiling}")
                print(lines[-1], flush=True)
                if state == "empty cache":
                    _wait_for_compiles(env)
        env = _env(os.path.join(tmp, "ahead"))
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "rigidspin.cli", "compile"], env=env, check=True, capture_output=True)
        ahead = time.perf_counter() - t0
        lines.append(f"{'rigidspin compile (every family, empty cache)':56s} {'':22s} {ahead:7.2f}")
        print(lines[-1], flush=True)
        for label, code in OPS:
            wall, _imp, call, loaded, compiling = _run(code, env)
            lines.append(f"{label:56s} {'after rigidspin compile':22s} {wall:7.2f} {call:7.2f}  {loaded} / {compiling}")
            print(lines[-1], flush=True)
        lines.append("# cache load in a new process (warm cache, RIGIDSPIN_ENGINE=numba; the first family's solve also "
                     "sets up numba's CPU target, once per process):")
        for order in (("spherical", "torque_free", "thrusting"), ("thrusting", "spherical", "torque_free"),
                      ("torque_free", "thrusting", "spherical")):
            lines.append(_loads(env, order))
            print(lines[-1], flush=True)
    (HERE / "first_call_results.txt").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
