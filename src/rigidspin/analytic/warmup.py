"""Compile the kernel families ahead of time, into numba's on-disk cache.

``python -m rigidspin.analytic.warmup [FAMILY ...]`` (what ``engine="auto"`` starts in a background process, see
:func:`._common.compile_in_background`) and ``rigidspin compile`` (the same in the foreground, e.g. in a container
image's build step) run, with the compiled engine pinned, the operations that use each family's kernels: a solve
of each shipped example of the family and batches of its samples at one and at many output times, so that every
specialisation those calls compile is in the cache. A later process then loads the kernels (about
``LOAD_SECONDS``) instead of compiling them (``COMPILE_SECONDS`` per family). Each family is compiled under its
lock (one compile at a time per installation, whatever the number of processes asking).
"""

from __future__ import annotations

import os
import sys
import time

from . import _common

#: The shipped examples whose solves and batches use each family's kernels.
EXAMPLES = {
    "spherical": ("romano-sphere", "romano-theorem2", "romano-theorem3", "romano-theorem4", "romano-theorem5"),
    "torque_free": ("dzhanibekov-flip", "tumbling-asteroid"),
    "thrusting": ("galileo-spinup", "tsiotras-longuski"),
}


def _exercise(family: str) -> None:
    import numpy as np

    import rigidspin
    from rigidspin.batch import solve_batch

    for name in EXAMPLES[family]:
        case = rigidspin.example(name)
        t = case.t[:: max(1, case.t.size // 50)]
        short = case.replace(t=t)
        rigidspin.solve(short)
        w = case.omega0 * np.linspace(1.0, 1.01, 4)[:, None]
        for times in (t[-1:], t):
            solve_batch(short, omega0=w, t=times)
        if family == "thrusting":
            for method in ("first-order", "zero-order"):
                rigidspin.solve(short, method)
                solve_batch(short, method, omega0=w, t=t[-1:], estimate=True)
            if name == "galileo-spinup":  # past the estimates' grid: their Levin collocation kernel
                rigidspin.solve(short.replace(t=[1e3]), "zero-order")


def compile_family(family: str, *, wait: bool = True) -> float | None:
    """Compile ``family`` into the cache under its lock; the seconds it took, or None where another process's
    compile holds the lock and ``wait`` is False (with ``wait``, return once that one is done: 0.0)."""
    if family not in _common.FAMILIES:
        raise ValueError(f"unknown kernel family {family!r}; one of {', '.join(_common.FAMILIES)}")
    if not _common.acquire_lock(family):
        if not wait:
            return None
        while _common._lock_alive(family):
            time.sleep(0.5)
        return 0.0
    prev = os.environ.get(_common.ENGINE_ENV)
    os.environ[_common.ENGINE_ENV] = "numba"
    t0 = time.perf_counter()
    try:
        _exercise(family)
    finally:
        _common.release_lock(family)
        if prev is None:
            os.environ.pop(_common.ENGINE_ENV, None)
        else:
            os.environ[_common.ENGINE_ENV] = prev
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    families = list(argv if argv is not None else sys.argv[1:]) or list(_common.FAMILIES)
    for f in families:
        compile_family(f, wait=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
