"""Burn design: the burn report against integration, and the planner on the shipped split-burn example (its optimum
at least 10x better than the naive timing, confirmed by a DOP853 integration of the planned timeline)."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

import rigidspin
from rigidspin.burn import burn_report, maneuver_figures, plan
from rigidspin.case import Case, CaseError
from rigidspin.timeline import numerical_timeline


def test_burn_report_against_integration():
    case = rigidspin.example("galileo-timeline")
    tr = rigidspin.solve(case)
    ref = numerical_timeline(case, 1e-12)
    (a,) = burn_report(case, tr)
    (b,) = burn_report(case, ref)
    assert a["segment"] == 3 and a["name"] == "burn" and a["start"] == 322.0 and a["end"] == 382.0
    # each figure within its stated error of the integrated one
    assert np.linalg.norm(np.subtract(a["delta_v"], b["delta_v"])) <= a["delta_v_error"]
    for key in ("pointing_error", "momentum_bias", "nutation"):
        assert abs(a[key] - b[key]) <= a[f"{key}_error"], key
    # a 400 N, 60 s burn of 2000 kg: 12 m/s, nearly along the spin axis
    assert abs(a["delta_v_magnitude"] - 12.0) < 0.05 and a["pointing_error"] < 0.01
    # the result itself carries the same figures (from the states at the burn's ends, the JSON's "burns")
    (c,) = tr.extra["burns"]
    assert all(c[k] == a[k] for k in ("pointing_error", "momentum_bias", "nutation", "delta_v_magnitude"))


def test_planner_beats_the_naive_timing_tenfold():
    case = rigidspin.example("split-burn-plan")
    r = plan(case, objective="pointing", vary="start", segment=3, bounds=(0.001, 3.0))
    assert r.after <= r.before / 10 and r.value_before == 0.001 and 0.001 < r.value_after < 3.0
    # the optimum holds up under integration of the planned timeline (DOP853 rtol 1e-12)
    assert abs(r.after_integrated - r.after) <= 0.05 * r.after
    # the planned timeline is a case file: read back, the coast has the planned length and the rest is unchanged
    again = Case.from_dict(tomllib.loads(r.case.to_toml()))
    assert again.segments[1].duration == r.value_after
    assert [s.duration for s in again.segments[::2]] == [30.0, 30.0]
    assert np.array_equal(again.segments[2].torque_body, case.segments[2].torque_body)
    tr = rigidspin.solve(again)
    assert not any("initial.velocity" in w for w in tr.warnings)  # the coast carries the burn's velocity
    figs = maneuver_figures(again, tr, 0, 2)
    assert abs(figs["pointing"] - r.after) <= 1e-3 * r.after


def test_planner_bias_objective_and_bad_requests():
    case = rigidspin.example("split-burn-plan")
    r = plan(case, objective="bias", vary="duration", segment=1, bounds=(28.0, 32.0))
    assert r.after <= r.before and r.variable == "duration"
    with pytest.raises(CaseError, match="vary = 'start' needs a segment before the burn"):
        plan(case, vary="start", segment=1)
    with pytest.raises(CaseError, match="segment 2 is not a burn"):
        plan(case, segment=2)
    with pytest.raises(CaseError, match="objective must be one of pointing, bias"):
        plan(case, objective="spin")
    with pytest.raises(CaseError, match="plan needs a timeline"):
        plan(rigidspin.example("galileo-spinup"))


def test_cli_plan(tmp_path, capsys):
    from rigidspin.cli import main

    out = tmp_path / "planned.toml"
    assert main(["plan", "split-burn-plan", "--vary", "start", "--segment", "3", "--bounds", "0.001", "3",
                 "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "pointing error of the maneuver ending at segment 3" in err and "integrated" in err
    planned = rigidspin.load_case(out)
    assert planned.name == "split-burn-plan-planned" and len(planned.segments) == 3
    assert main(["plan", "galileo-spinup", "-o", str(out)]) == 2
    assert capsys.readouterr().err.startswith("rigidspin: error: segment: plan needs a timeline")
