"""Blocks of Monte Carlo samples on any :class:`concurrent.futures.Executor`.

The batch layer (:mod:`rigidspin.batch`) cuts K samples into blocks and hands
each block to :func:`run_blocks` as one task: a picklable function and its
arguments. Where the tasks run is the caller's choice:

- ``executor=None``: in this process, one after the other;
- a :class:`concurrent.futures.ProcessPoolExecutor` (:func:`local_executor`);
- a Dask cluster, through ``distributed.Client(...).get_executor()``
  (:func:`dask_executor`, which needs the optional ``dask`` extra).

Results come back in block order whatever order the tasks finish in, so the
outcome does not depend on the executor. ``on_done(i, result)`` is called in
this process as each block finishes (the batch layer writes the block to disk
there, so that a stopped run can be resumed), and a :class:`Progress` reports
on stderr.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any, TextIO

from .case import CaseError

__all__ = ["run_blocks", "block_sizes", "local_executor", "dask_executor", "Progress"]

#: Seconds a Dask client waits for a scheduler before ``--scheduler`` is refused.
CONNECT_TIMEOUT = 5.0


def block_sizes(samples: int, block: int) -> list[int]:
    """Sizes of the blocks that ``samples`` samples are cut into, ``block`` each and the remainder last."""
    if isinstance(block, bool) or not isinstance(block, int) or block < 1:
        raise CaseError(f"block: must be an integer >= 1 (got {block!r})")
    full, rest = divmod(samples, block)
    return [block] * full + ([rest] if rest else [])


def run_blocks(
    fn: Callable[..., Any],
    tasks: Sequence[tuple],
    executor: cf.Executor | None = None,
    *,
    on_done: Callable[[int, Any], None] | None = None,
) -> list[Any]:
    """``[fn(*tasks[i]) for i]``, run serially or on ``executor``; results in task order.

    Parameters
    ----------
    fn : callable
        A module-level (picklable) function.
    tasks : sequence of tuple
        Arguments of each call (picklable when an executor is given).
    executor : concurrent.futures.Executor, optional
        Any executor (process pool, ``distributed.Client.get_executor()``).
        Without one, the calls run here in order.
    on_done : callable, optional
        ``on_done(i, result)``, called in this process as task ``i`` finishes.
        If it or a task raises, the tasks not yet started are cancelled and the
        exception propagates.
    """
    results: list[Any] = [None] * len(tasks)
    if executor is None:
        for i, args in enumerate(tasks):
            results[i] = fn(*args)
            if on_done is not None:
                on_done(i, results[i])
        return results
    futures = {executor.submit(fn, *args): i for i, args in enumerate(tasks)}
    try:
        for fut in cf.as_completed(futures):
            i = futures[fut]
            results[i] = fut.result()
            if on_done is not None:
                on_done(i, results[i])
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return results


def local_executor(workers: int) -> cf.ProcessPoolExecutor:
    """A pool of ``workers`` local processes (started by ``spawn``: no fork of a threaded parent)."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise CaseError(f"--workers: must be an integer >= 1 (got {workers!r})")
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_one_thread_per_worker)


def _one_thread_per_worker() -> None:
    """Each worker process runs its blocks on one thread: the compiled kernels would otherwise start a thread
    per core in every worker and oversubscribe the machine (the processes already share the cores)."""
    import os

    os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def dask_executor(address: str, timeout: float | None = None):
    """``(client, executor)`` for a running Dask scheduler at ``address`` (``tcp://host:8786``).

    Raises
    ------
    CaseError
        One line naming ``--scheduler`` when ``distributed`` is not installed or
        the scheduler does not answer within ``timeout`` seconds (default :data:`CONNECT_TIMEOUT`).
    """
    try:
        import distributed
    except ImportError:
        raise CaseError("--scheduler: needs dask.distributed (pip install 'rigidspin[dask]')") from None
    timeout = CONNECT_TIMEOUT if timeout is None else timeout
    try:
        client = distributed.Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:  # connection refused, timed out, bad address
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CaseError(f"--scheduler {address}: no Dask scheduler reachable within {timeout:g} s ({msg})") from None
    return client, client.get_executor()


#: Seconds between the plain progress lines inside a long block (without a terminal bar).
PARTIAL_SECONDS = 5.0


class Progress:
    """Progress of a run of blocks on stderr.

    A tqdm bar with ETA when ``stream`` is a terminal, tqdm is installed and the
    run is expected to take more than ``min_seconds`` (judged after the first
    block); otherwise one plain line per finished block. ``quiet`` says nothing.

    Parameters
    ----------
    total : int
        Samples in the run.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, total: int, *, quiet: bool = False, stream: TextIO | None = None,
                 min_seconds: float = 2.0, label: str = "samples") -> None:
        self.total = total
        self.quiet = quiet
        self.stream = sys.stderr if stream is None else stream
        self.min_seconds = min_seconds
        self.label = label
        self.done = 0
        self._resumed = 0
        self.blocks = 0
        self._t0 = time.perf_counter()
        self._bar: Any = None
        isatty = getattr(self.stream, "isatty", None)
        self._tty = bool(isatty and isatty())

    def skipped(self, n: int) -> None:
        """``n`` samples were already on disk (a resumed run)."""
        self.done += n
        self._resumed += n
        self._t0 = time.perf_counter()
        if not self.quiet and n:
            print(f"rigidspin: {n} of {self.total} {self.label} already done (resumed)", file=self.stream)

    def update(self, n: int) -> None:
        """A block of ``n`` samples finished."""
        self.done += n
        self.blocks += 1
        if self.quiet:
            return
        elapsed = time.perf_counter() - self._t0
        if self._bar is None and self._tty and self.done < self.total:
            ran = self.done - self._resumed  # samples solved in this run, in `elapsed` seconds
            eta = elapsed * (self.total - self.done) / max(ran, 1)
            if elapsed + eta > self.min_seconds and self._open_bar():
                return
        if self._bar is not None:
            self._bar.update(n)
            if self.done >= self.total:
                self.close()
            return
        print(f"rigidspin: block {self.blocks} done, {self.done}/{self.total} {self.label}, {elapsed:.1f} s",
              file=self.stream)

    def __call__(self, done: int, total: int) -> None:
        """The ``progress(done, total)`` callback of :func:`rigidspin.batch.solve_batch`."""
        self.update(done - self.done)

    def partial(self, done: int) -> None:
        """``done`` samples in all, inside a block still running (a serial run of per-sample solves): the bar
        moves, or a plain line every :data:`PARTIAL_SECONDS`, so that a long block is not silent."""
        if self.quiet or done <= self.done:
            return
        now = time.perf_counter()
        if now - self._t0 < self.min_seconds:
            return
        if self._bar is None and self._tty:
            self._open_bar()
        if self._bar is not None:
            self._bar.update(done - self.done)
            self.done = done
            return
        if now - getattr(self, "_last_line", self._t0) >= PARTIAL_SECONDS:
            self._last_line = now
            self.done = done
            print(f"rigidspin: {done}/{self.total} {self.label}, {now - self._t0:.1f} s", file=self.stream)

    def _open_bar(self) -> bool:
        """Start the tqdm bar at the samples done so far (False where tqdm is not installed)."""
        try:
            from tqdm import tqdm
        except ImportError:
            return False
        self._bar = tqdm(total=self.total, initial=self.done, unit=self.label[:-1] or "it", file=self.stream,
                         dynamic_ncols=True)
        return True

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
