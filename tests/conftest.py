"""Shared test settings."""

import os

# engine "auto" means the compiled kernels here wherever numba imports (as after enough work in a user's
# process): each check of a closed form then runs the compiled path, and the numpy reference is run
# explicitly (engine="numpy", the engine fixtures); the rent-or-buy rule of "auto" itself is tested with
# this variable unset (tests/test_engine_policy.py)
os.environ.setdefault("RIGIDSPIN_ENGINE", "numba")


def pytest_configure(config):
    """A whole parallel run (``make test`` / ``make sweep``: pytest-xdist's ``-n`` with 2 or more workers) with
    numba's cache cold (a fresh clone, as CI's; or a kernel's source changed) compiles the cold kernel families first,
    each once, in parallel processes (``python -m rigidspin.analytic.warmup FAMILY``, under its lock). Without this
    every worker compiled each family its first test needed, the two workers mostly the same ones at the same time.
    A worker, a run with fewer than 2 workers (one file, say), ``--collect-only`` or ``RIGIDSPIN_ENGINE=numpy``
    leaves it to the kernels' first use. A compile that fails or passes WARMUP_TIMEOUT is said on stderr (its family
    and exit code) and left to the tests, which then compile it and report its error where it is used."""
    import subprocess
    import sys
    import time

    if hasattr(config, "workerinput") or config.option.collectonly:
        return
    if (getattr(config.option, "numprocesses", None) or 0) < 2:
        return
    if os.environ.get("RIGIDSPIN_ENGINE", "").strip().lower() == "numpy":
        return
    from rigidspin.analytic import _common

    if not _common._numba_importable():
        return
    cold = [f for f in _common.FAMILIES if not _common._cache_warm(f)]
    if not cold:
        return
    t0 = time.perf_counter()
    width = max(1, min(len(cold), os.cpu_count() or 1))
    sys.stderr.write(f"conftest: compiling numba kernels ({', '.join(cold)}; cache cold), {width} at a time\n")
    env = dict(os.environ, RIGIDSPIN_ENGINE="numba")
    running: dict = {}
    failed = []
    try:
        for family in cold:
            while len(running) >= width:
                for f, p in list(running.items()):
                    if p.poll() is not None:
                        del running[f]
                        if p.returncode:
                            failed.append(f"{f} (exit {p.returncode})")
                if len(running) >= width:
                    time.sleep(0.2)
            running[family] = subprocess.Popen([sys.executable, "-m", "rigidspin.analytic.warmup", family], env=env)
        for f, p in running.items():
            try:
                if p.wait(timeout=max(1.0, WARMUP_TIMEOUT - (time.perf_counter() - t0))):
                    failed.append(f"{f} (exit {p.returncode})")
            except subprocess.TimeoutExpired:
                p.kill()
                failed.append(f"{f} (past {WARMUP_TIMEOUT:.0f} s, stopped)")
    finally:
        for p in running.values():
            if p.poll() is None:
                p.kill()
    said = f"; not compiled: {', '.join(failed)}" if failed else ""
    sys.stderr.write(f"conftest: compiled in {time.perf_counter() - t0:.0f} s{said}\n")


#: Seconds the compiles of pytest_configure may take together (the three families took 62 s on 2 cores).
WARMUP_TIMEOUT = 600.0
