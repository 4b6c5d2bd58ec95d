"""Compiling ahead of time: `rigidspin compile`, and the background compile that engine="auto" starts (a fresh
numba cache, real processes: slow)."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from rigidspin.analytic import _common, warmup
from rigidspin.cli import main


def test_compile_command_compiles_each_family_asked(monkeypatch, capsys):
    done = []
    monkeypatch.setattr(warmup, "compile_family", lambda f, wait=True: done.append(f) or 12.5)
    assert main(["compile", "thrusting", "spherical"]) == 0
    assert done == ["thrusting", "spherical"]
    out = capsys.readouterr().out
    assert "thrusting: " in out and "12.5 s" in out and "later processes load them" in out
    done.clear()
    assert main(["compile"]) == 0 and done == list(_common.FAMILIES)
    assert main(["compile", "fresnel"]) == 2 and done == list(_common.FAMILIES)
    err = capsys.readouterr().err
    assert "unknown kernel family 'fresnel'; must be one of thrusting, spherical, torque_free" in err
    monkeypatch.setattr(_common, "_numba_importable", lambda: False)
    assert main(["compile"]) == 2
    assert "numba is not installed" in capsys.readouterr().err


def test_compile_family_waits_for_another_process(monkeypatch):
    held = {"n": 3}

    def alive(family):
        held["n"] -= 1
        return held["n"] > 0

    monkeypatch.setattr(_common, "acquire_lock", lambda f: False)
    monkeypatch.setattr(_common, "_lock_alive", alive)
    monkeypatch.setattr(time, "sleep", lambda s: None)
    assert warmup.compile_family("spherical", wait=False) is None
    assert warmup.compile_family("spherical", wait=True) == 0.0 and held["n"] == 0
    with pytest.raises(ValueError, match="unknown kernel family"):
        warmup.compile_family("fresnel")


_USER = """
import sys, time
import numpy as np
import rigidspin
from rigidspin.analytic import _common
from rigidspin.batch import solve_batch
K = int(sys.argv[1])
case = rigidspin.example("romano-theorem5")
w = case.omega0 * np.linspace(1.0, 1.2, K)[:, None]
t0 = time.perf_counter()
solve_batch(case, omega0=w, t=case.t[-1:])
print(time.perf_counter() - t0, "spherical" in _common._loaded, "spherical" in _common._compiling)
"""


@pytest.mark.slow
def test_a_fresh_installation_compiles_in_the_background_then_loads(tmp_path):
    """A first batch in a fresh cache runs on the numpy path at once and starts the compile in a background
    process (announced on stderr); once that is done, a new process's large batch loads the kernels from the
    cache instead of compiling them (seconds, not the compile's 20 s)."""
    env = {k: v for k, v in os.environ.items() if k not in (_common.ENGINE_ENV, _common.BACKGROUND_ENV)}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")
    script = tmp_path / "user.py"
    script.write_text(_USER)

    def run(K):
        r = subprocess.run([sys.executable, str(script), str(K)], env=env, capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr
        took, loaded, compiling = r.stdout.split()
        return float(took), loaded == "True", compiling == "True", r.stderr

    took, loaded, compiling, err = run(3000)
    assert not loaded and compiling and took < 5.0
    assert "compiling rigidspin's spherical kernels in a background process" in err
    t0 = time.monotonic()
    old = os.environ.get("NUMBA_CACHE_DIR")
    os.environ["NUMBA_CACHE_DIR"] = env["NUMBA_CACHE_DIR"]  # the child's lock is named after its cache
    try:
        time.sleep(2.0)  # the child takes its lock once it has imported rigidspin
        while _common._lock_alive("spherical"):
            assert time.monotonic() - t0 < 240, "the background compile did not finish"
            time.sleep(1.0)
        assert _common._cache_warm("spherical")
    finally:
        if old is None:
            os.environ.pop("NUMBA_CACHE_DIR")
        else:
            os.environ["NUMBA_CACHE_DIR"] = old
    took, loaded, compiling, err = run(200000)
    assert loaded and not compiling and took < 8.0, (took, err)
    assert "compiling" not in err
