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
