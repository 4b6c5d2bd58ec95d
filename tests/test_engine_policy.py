"""engine="auto": the rent-or-buy rule of analytic._common.resolve_engine (numpy until the process's numpy work in a
kernel family reaches the compiled kernels' cost of getting them, then compiled), its pins and its message."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from rigidspin.analytic import _common


@pytest.fixture
def policy(monkeypatch):
    """A fresh process's policy: no pin, nothing spent or loaded, numba importable, a warm cache."""
    monkeypatch.delenv(_common.ENGINE_ENV, raising=False)
    monkeypatch.setattr(_common, "_spent", {})
    monkeypatch.setattr(_common, "_loaded", set())
    monkeypatch.setattr(_common, "_announced", set())
    monkeypatch.setattr(_common, "_warm", {})
    monkeypatch.setattr(_common, "_numba_importable", lambda: True)
    monkeypatch.setattr(_common, "_cache_warm", lambda family: True)
    return monkeypatch


def test_numpy_until_the_work_pays_for_the_load_then_compiled(policy):
    one = _common.LOAD_SECONDS / 10
    picks = [_common.resolve_engine("auto", "thrusting", one) for _ in range(12)]
    # nine calls rent (0.9 of the load cost), the tenth reaches it and buys; the family stays compiled
    assert picks == ["numpy"] * 9 + ["numba"] * 3
    # families are separate; explicit engines are what they say
    assert _common.resolve_engine("auto", "spherical", one) == "numpy"
    assert _common.resolve_engine("numba", "spherical", one) == "numba"
    assert _common.resolve_engine("numpy", "thrusting", 1e9) == "numpy"
    # one large call compiles at once
    assert _common.resolve_engine("auto", "torque_free", 2 * _common.LOAD_SECONDS) == "numba"


def test_a_first_compile_runs_in_the_background_then_loads(policy, caplog):
    """Without a warm cache the work that would pay for a load starts a background compile (announced once); the
    numpy path goes on meanwhile, and once it is done the next call loads the kernels."""
    started = []

    class Proc:
        code = None

        def poll(self):
            return self.code

    proc = Proc()

    def spawn(family):
        started.append(family)
        _common._compiling[family] = proc
        return True

    policy.setattr(_common, "_compiling", {})
    policy.setattr(_common, "_cache_warm", lambda family: False)
    policy.setattr(_common, "compile_in_background", spawn)
    one = _common.LOAD_SECONDS / 4
    assert [_common.resolve_engine("auto", "spherical", one) for _ in range(3)] == ["numpy"] * 3
    assert started == []  # below the load's cost: nothing started
    assert _common.resolve_engine("auto", "spherical", one) == "numpy" and started == ["spherical"]
    assert _common.resolve_engine("auto", "spherical", 10 * _common.COMPILE_SECONDS) == "numpy"  # still running
    proc.code = 0
    policy.setattr(_common, "_cache_warm", lambda family: True)
    assert _common.resolve_engine("auto", "spherical", 1e-6) == "numba"
    assert started == ["spherical"] and "spherical" in _common._loaded


def test_a_failed_background_compile_is_not_started_again(policy):
    """A background compile that ends without a warm cache (it failed, or was killed) is not started again on
    every later call: the process falls back to compiling here once its numpy work reaches COMPILE_SECONDS."""
    import subprocess

    spawned = []

    class Failed:
        def poll(self):
            return 1

    def popen(*args, **kwargs):
        spawned.append(kwargs.get("env", {}).get("PYTHONPATH"))
        return Failed()

    policy.setattr(_common, "_compiling", {})
    policy.setattr(_common, "_bg_failed", set())
    policy.setattr(_common, "_lock_alive", lambda family: False)
    policy.setattr(_common, "_cache_warm", lambda family: False)
    policy.setattr(subprocess, "Popen", popen)
    policy.delenv(_common.BACKGROUND_ENV, raising=False)
    picks = [_common.resolve_engine("auto", "torque_free", _common.LOAD_SECONDS) for _ in range(5)]
    assert picks == ["numpy"] * 5 and len(spawned) == 1 and "torque_free" in _common._bg_failed
    import os

    import rigidspin

    assert spawned[0].split(os.pathsep)[0] == os.path.dirname(os.path.dirname(os.path.abspath(rigidspin.__file__)))
    assert _common.resolve_engine("auto", "torque_free", _common.COMPILE_SECONDS) == "numba"


def test_without_a_background_compile_the_first_compile_waits_longer_and_says_so(policy, caplog):
    policy.setenv(_common.BACKGROUND_ENV, "0")
    policy.setattr(_common, "_compiling", {})
    policy.setattr(_common, "_cache_warm", lambda family: False)
    assert _common.resolve_engine("auto", "spherical", _common.LOAD_SECONDS * 2) == "numpy"
    assert _common._compiling == {}
    with caplog.at_level(logging.WARNING, logger="rigidspin"):
        assert _common.resolve_engine("auto", "spherical", _common.COMPILE_SECONDS) == "numba"
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 1 and "compiling rigidspin's spherical kernels once (about 20 s" in msgs[0]
    assert _common.ENGINE_ENV in msgs[0] and "rigidspin compile" in msgs[0]


def test_batch_engine_is_chosen_per_call(policy):
    started = []
    policy.setattr(_common, "_compiling", {})
    policy.setattr(_common, "compile_in_background", lambda f: started.append(f) or True)
    # warm cache: numba where the call's numpy work pays for the load
    assert _common.batch_engine(("spherical",), 0.5 * _common.LOAD_SECONDS) == "numpy"
    assert _common.batch_engine(("spherical",), _common.LOAD_SECONDS) == "numba"
    assert _common.batch_engine(("spherical",), 0.0) == "numba"  # loaded now
    assert _common.batch_engine((), 1e9) == "numpy"  # numerical only
    # a cold family: the numpy path for a call that does not pay for a compile, with the compile started
    policy.setattr(_common, "_cache_warm", lambda family: False)
    assert _common.batch_engine(("thrusting",), 2 * _common.LOAD_SECONDS) == "numpy"
    assert started == ["thrusting"]
    assert _common.batch_engine(("torque_free",), 1e-3 * _common.LOAD_SECONDS) == "numpy"
    assert started == ["thrusting"]  # too small a call to start anything
    assert _common.batch_engine(("torque_free",), _common.COMPILE_SECONDS) == "numba"  # pays for it: here
    policy.setenv(_common.ENGINE_ENV, "numpy")
    assert _common.batch_engine(("torque_free",), 1e9) == "numpy"


def test_many_small_batches_switch_too(policy):
    """The numpy work of earlier batch calls counts: ten batches of a tenth of the load's cost each, then the
    kernels (the total stays within about twice the better choice)."""
    policy.setattr(_common, "_compiling", {})
    one = _common.LOAD_SECONDS / 10
    picks = [_common.batch_engine(("spherical",), one) for _ in range(12)]
    assert picks == ["numpy"] * 9 + ["numba"] * 3


def test_a_small_first_batch_runs_the_numpy_path_with_the_same_bits(policy):
    """A fresh process's first small batch with a cold cache: the numpy path for every block (the same values
    as the numpy engine pinned, bit for bit), and the family's compile started for the calls after it."""
    import rigidspin
    from rigidspin.batch import solve_batch

    started = []
    policy.setattr(_common, "_compiling", {})
    policy.setattr(_common, "_cache_warm", lambda family: False)
    policy.setattr(_common, "compile_in_background", lambda f: started.append(f) or True)
    case = rigidspin.example("romano-theorem2")
    w = case.omega0 * np.linspace(1.0, 1.2, 3000)[:, None]
    got = solve_batch(case, omega0=w, t=case.t[-1:], block=1000)
    assert started == ["spherical"] and "spherical" not in _common._loaded
    policy.setenv(_common.ENGINE_ENV, "numpy")
    ref = solve_batch(case, omega0=w, t=case.t[-1:], block=1000)
    assert np.array_equal(got.R_NB, ref.R_NB) and np.array_equal(got.omega, ref.omega)


def test_compile_locks(policy, tmp_path):
    import os
    import tempfile

    policy.setattr(tempfile, "tempdir", str(tmp_path))
    assert not _common._lock_alive("spherical")
    assert _common.acquire_lock("spherical") and _common._lock_alive("spherical")
    assert not _common.acquire_lock("spherical")  # one compile at a time
    with open(_common._lock_path("spherical")) as f:
        assert int(f.read()) == os.getpid()
    _common.release_lock("spherical")
    assert not _common._lock_alive("spherical")
    with open(_common._lock_path("thrusting"), "w") as f:  # a dead process's lock is stale
        f.write("999999999")
    assert not _common._lock_alive("thrusting") and _common.acquire_lock("thrusting")
    _common.release_lock("thrusting")


def test_pins_and_a_missing_numba(policy):
    policy.setenv(_common.ENGINE_ENV, "numpy")
    assert _common.resolve_engine("auto", "thrusting", 1e9) == "numpy"
    policy.setenv(_common.ENGINE_ENV, "numba")
    assert _common.resolve_engine("auto", "thrusting", 0.0) == "numba"
    policy.setattr(_common, "_numba_importable", lambda: False)
    assert _common.resolve_engine("auto", "thrusting", 1e9) == "numpy"
    with pytest.raises(ImportError, match="needs numba"):
        _common.resolve_engine("numba", "thrusting")
    with pytest.raises(ValueError, match="engine must be"):
        _common.resolve_engine("fast")


def test_a_one_off_solve_takes_the_numpy_path(policy):
    """A single Galileo solve in a fresh process is milliseconds of numpy work: no kernel is loaded for it, and
    its numbers are the numpy path's (the compiled path gives the same to round-off, tests/analytic)."""
    import rigidspin
    from rigidspin.analytic import thrusting

    calls = []
    real = thrusting._compiled_trajectory

    def spy(*args):
        out = real(*args)
        calls.append(out is not None)
        return out

    policy.setattr(thrusting, "_compiled_trajectory", spy)
    case = rigidspin.example("galileo-spinup").replace(t=np.linspace(0.0, 222.0, 200))
    tr = rigidspin.solve(case, "zero-order")
    assert calls and not any(calls)
    ang = thrusting.angles_and_velocity(case.t, case.inertia, case.torque_at_zero, case.omega0, np.zeros(3),
                                        case.force_body, case.mass, case.v0, engine="numpy")[0]
    assert np.array_equal(tr.euler312, ang)
    assert 0.0 < _common._spent["thrusting"] < _common.LOAD_SECONDS


def test_batch_blocks_are_pinned(policy):
    """Inside a batch block "auto" is the engine the call chose (the same bits in every process)."""
    with _common.pinned_auto():
        assert _common.resolve_engine("auto", "thrusting", 1e-6) == "numba"
    assert _common.resolve_engine("auto", "spherical", 1e-6) == "numpy"
    with _common.pinned_auto("numpy"):
        assert _common.resolve_engine("auto", "thrusting", 1e9) == "numpy"
    with pytest.raises(ValueError, match="engine must be"):
        with _common.pinned_auto("auto"):
            pass


def _burn(seconds: float) -> None:
    """Work this thread's CPU for ``seconds`` (what metered() measures; a sleep is not work)."""
    import time

    t0 = time.thread_time()
    while time.thread_time() - t0 < seconds:
        pass


def test_metered_charges_the_measured_numpy_time(policy):
    """Inside metered() (each solver run) the rule charges what the numpy path took where that is more than its
    estimate: a one-time solve's numpy set-up is milliseconds against the estimate's fraction of one, and a
    process of such solves (an Ephemeris, an Orekit provider) rented far past the load's cost."""
    with _common.metered():
        assert _common.resolve_engine("auto", "spherical", 1e-3) == "numpy"
        with _common.metered():  # nested: measured once, by the outermost
            assert _common.resolve_engine("auto", "spherical", 1e-3) == "numpy"
        _burn(0.05)
    assert 0.05 <= _common._spent["spherical"] < 0.5
    before_import = _common._spent["spherical"]
    # no family rented in the block: nothing charged; a family bought in the block: not charged either
    with _common.metered():
        _burn(0.02)
    assert set(_common._spent) == {"spherical"}
    with _common.metered():
        assert _common.resolve_engine("auto", "thrusting", 1e-3) == "numpy"
        assert _common.resolve_engine("auto", "thrusting", 2 * _common.LOAD_SECONDS) == "numba"
        _burn(0.02)
    assert _common._spent["thrusting"] == pytest.approx(1e-3)
    # an estimate larger than the measured time stands
    with _common.metered():
        assert _common.resolve_engine("auto", "torque_free", 0.3) == "numpy"
    assert _common._spent["torque_free"] == pytest.approx(0.3)
    # a block that imported a module (a process's first solve: 0.3-0.4 s of imports) keeps its estimate
    import sys
    import types

    policy.setitem(sys.modules, "_rigidspin_metered_probe", None)
    del sys.modules["_rigidspin_metered_probe"]
    with _common.metered():
        assert _common.resolve_engine("auto", "spherical", 1e-3) == "numpy"
        sys.modules["_rigidspin_metered_probe"] = types.ModuleType("_rigidspin_metered_probe")
        _burn(0.05)
    assert _common._spent["spherical"] == pytest.approx(before_import + 1e-3)


def test_one_time_solves_are_charged_their_numpy_time(policy):
    """A solve of one output time on the numpy path is charged at least what its estimate says and, measured, the
    double-double set-up the estimate leaves out (Euler-Poinsot: milliseconds against 0.3 ms estimated)."""
    import time

    import rigidspin

    case = rigidspin.example("tumbling-asteroid").replace(t=[10.0])
    est = _common.numpy_work("torque_free", times=1)
    spent, took = [], []
    for _ in range(3):
        before = _common._spent.get("torque_free", 0.0)
        t0 = time.perf_counter()
        rigidspin.solve(case, "exact")
        took.append(time.perf_counter() - t0)
        spent.append(_common._spent["torque_free"] - before)
    assert "torque_free" not in _common._loaded
    # each charge is the solver's run: at least the estimate, at most the whole solve around it
    assert all(est <= s <= t for s, t in zip(spent, took, strict=True))
    assert max(spent) > 2 * est


def test_metered_threads_are_charged_their_own_work(policy):
    """Threads solving at once are each charged their own CPU time: by wall time each block also counted the other
    thread's work while it waited for the interpreter lock (two threads: about twice the charge)."""
    import threading

    def solves():
        for _ in range(4):
            with _common.metered():
                assert _common.resolve_engine("auto", "torque_free", 1e-4) == "numpy"
                _burn(0.03)

    threads = [threading.Thread(target=solves) for _ in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert 8 * 0.03 <= _common._spent["torque_free"] <= 1.3 * 8 * 0.03
