"""Issue 12 item 4: what a new user trips over, one check each."""

from __future__ import annotations

import numpy as np
import pytest

import rigidspin
from rigidspin.cli import main


def test_submodules_are_attributes_and_hyp1f1_is_the_function():
    import importlib
    import subprocess
    import sys

    # in a fresh interpreter: `import rigidspin; rigidspin.batch` without importing rigidspin.batch
    code = "import rigidspin; print(rigidspin.batch.solve_batch.__name__, callable(rigidspin.special.hyp1f1))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["solve_batch", "True"]
    # the function agrees with its module's (1F1(1; 2; z) = (e^z - 1)/z)
    f = rigidspin.special.hyp1f1
    assert abs(complex(f(1.0, 2.0, 1.0)) - (np.e - 1)) < 1e-14
    assert importlib.import_module("rigidspin.special.hyp1f1").hyp1f1 is f
    with pytest.raises(AttributeError):
        rigidspin.no_such_thing  # noqa: B018


def test_reprs_summarise():
    c = rigidspin.example("galileo-spinup")
    tr = rigidspin.solve(c, "zero-order")
    r = repr(tr)
    assert len(r) < 300 and "223 times" in r and "zero-order" in r


def test_version_and_positional_help(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.strip() == f"rigidspin {rigidspin.__version__}"
    for cmd in ("solve", "compare", "plot", "disperse"):
        with pytest.raises(SystemExit):
            main([cmd, "--help"])
        assert "TOML case file or example name" in capsys.readouterr().out


def test_seed_after_vary_gets_a_hint(tmp_path, capsys):
    spec = tmp_path / "d.toml"
    spec.write_text("samples = 5\n[vary]\ninertia = { sigma = [1.0, 1.0, 0.0] }\nseed = 3\n")
    assert main(["disperse", "galileo-spinup", "--dispersion", str(spec), "-o", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert "dispersion.vary.seed: unknown field" in err and "belongs above the [vary] table" in err


def test_unknown_output_extension_is_refused(tmp_path, capsys):
    assert main(["solve", "romano-theorem5", "-o", str(tmp_path / "out.xlsx")]) == 2
    assert capsys.readouterr().err.startswith("rigidspin: error: -o ")
    assert not (tmp_path / "out.xlsx").exists()


def test_compare_against_names_the_option(capsys):
    assert main(["compare", "romano-theorem5", "--against", "zero-order"]) == 2
    assert capsys.readouterr().err.startswith("rigidspin: error: --against: 'zero-order' does not apply")


def test_theorem3_says_when_it_replaced_the_rate():
    # issue 12 item 7: a rate 4.6e-17 rad/s off the resonance was replaced silently
    c = rigidspin.Case(inertia=[4.702788240299869, 4.702788240299869, 2.763451232532979],
                       torque_rotating=(1.3555185780183262e-06, -1.0063125221200606, 0.24767849268913444),
                       omega0=[-0.48459772854176003, -4.757525333393415, 2.440253899213772],
                       t=[0.0, 1e5, 1e6, 1e7, 1e8])
    tr = rigidspin.solve(c)
    assert tr.solution == "romano2008.theorem3"
    w = [x for x in tr.warnings if x.startswith("torque.rotating.rate")]
    assert len(w) == 1 and "by -4.58e-17 rad/s" in w[0] and "4.58e-09 rad at t = 1e+08 s" in w[0]
    # exactly on the resonance (as the registry computes it) there is nothing to say
    from fractions import Fraction

    I, I3, r0 = 4.0, 2.5, 1.5
    rate = float((Fraction(I3) - Fraction(I)) * Fraction(r0) / Fraction(I))
    ok = rigidspin.Case(inertia=[I, I, I3], torque_rotating=(1e-3, rate, 0.0), omega0=[0.1, 0.0, r0], t=[0.0, 1.0])
    assert not [x for x in rigidspin.solve(ok).warnings if x.startswith("torque.rotating.rate")]


def test_theorem3_resonance_offset_is_the_exact_rational():
    """registry._resonance_offset (integer ratios) against fractions.Fraction, bit for bit: random doubles over
    many decades, unequal transverse moments, rates on and near the resonance, both signs."""
    from fractions import Fraction

    from rigidspin.analytic.registry import _resonance_offset

    rng = np.random.default_rng(20261224)
    for _ in range(3000):
        I1, I2, I3 = 10.0 ** rng.uniform(-6, 8, 3)
        if rng.random() < 0.5:
            I2 = I1 * (1 + rng.integers(-3, 4) * 2.0**-52)
        r0 = float(rng.choice([-1, 1]) * 10.0 ** rng.uniform(-8, 3))
        Iq = (Fraction(I1) + Fraction(I2)) / 2
        res = (Fraction(I3) - Iq) * Fraction(r0) / Iq
        rate = float(res) * (1 + rng.integers(-2, 3) * 2.0**-53) if rng.random() < 0.7 else float(rng.normal())
        want = float(Fraction(rate) - res)
        got = _resonance_offset(rate, I1, I2, I3, r0)
        assert got == want and np.signbit(got) == np.signbit(want), (rate, I1, I2, I3, r0)
