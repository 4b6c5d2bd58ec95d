"""Timing helper shared by the benchmark scripts (imported from the script's folder)."""

from __future__ import annotations

import time

import numpy as np


def best_time(fn, repeat: int = 5, min_time: float = 0.2) -> float:
    """Best of ``repeat`` runs (each run loops until ``min_time``), seconds per call."""
    best = np.inf
    for _ in range(repeat):
        n, t0 = 0, time.perf_counter()
        while True:
            fn()
            n += 1
            el = time.perf_counter() - t0
            if el >= min_time:
                break
        best = min(best, el / n)
    return best


def interleaved(fns: dict, rounds: int = 5, min_time: float = 0.2) -> dict:
    """Seconds per call of each of ``fns`` (name -> function), timed in turn, round after round: the best over the
    rounds of each one's :func:`best_time` window. A burst of load on the machine then falls on every row alike,
    not on one of them, and a ratio of two rows is one of the same rounds."""
    best = dict.fromkeys(fns, np.inf)
    for _ in range(rounds):
        for name, fn in fns.items():
            best[name] = min(best[name], best_time(fn, repeat=1, min_time=min_time))
    return best
