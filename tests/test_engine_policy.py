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


def test_a_first_compile_waits_longer_and_says_so(policy, caplog):
    policy.setattr(_common, "_cache_warm", lambda family: False)
    assert _common.resolve_engine("auto", "spherical", _common.LOAD_SECONDS * 2) == "numpy"
    with caplog.at_level(logging.WARNING, logger="rigidspin"):
        assert _common.resolve_engine("auto", "spherical", _common.COMPILE_SECONDS) == "numba"
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 1 and "compiling rigidspin's spherical kernels once (about 20 s" in msgs[0]
    assert _common.ENGINE_ENV in msgs[0]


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
    """Inside a batch block "auto" is the compiled engine from the first call (the same bits in every process)."""
    with _common.pinned_auto():
        assert _common.resolve_engine("auto", "thrusting", 1e-6) == "numba"
    assert _common.resolve_engine("auto", "spherical", 1e-6) == "numpy"
