"""Issue 22: the cases an independent fuzz of valid inputs broke, one test each (each failed before its fix).

References are DOP853 of the full equations (``method="numerical"``, its own two-tolerance error estimate far
below the tolerances asserted) and, for the sphere, the closed-form angle in 40-digit mpmath.
"""

from __future__ import annotations

import importlib
import time

import mpmath
import numpy as np
import pytest

import rigidspin
from rigidspin.analytic import spinup
from rigidspin.case import Case
from rigidspin.rotations import rot_y, rotation_angle_between
from rigidspin.solve import ESTIMATE_SAFETY, assess


def _eq85_case(**kw) -> Case:
    # the minimal case: axial velocity by Eq. 85, whose own error the Eq. 84 estimate never counted
    base = dict(inertia=[0.115, 0.115, 0.14], mass=28.0, torque_body=[1e-7, -8e-7, 1e-3],
                force_body=[-1.0, -2.4, -0.6], omega0=[1e-5, 0.0, 2.9], t=[0.0, 15.0, 52.4], rtol=1e-7,
                axial_velocity="eq85")
    return Case(**{**base, **kw})


@pytest.mark.parametrize("fresnel", ["exact", "boersma"])
@pytest.mark.parametrize("vz", ["full", "eq85"])
def test_velocity_estimate_belongs_to_the_variant(vz, fresnel):
    c = _eq85_case(axial_velocity=vz, fresnel=fresnel)
    tr = rigidspin.solve(c, "zero-order")
    ref = rigidspin.solve(c, "numerical")
    true = tr.difference(ref).velocity  # m/s
    est = tr.error_bound["velocity"]
    # the estimate times auto's safety factor covers the true error at every output time
    assert np.all(true <= ESTIMATE_SAFETY["velocity"] * est + 1e-12)
    if vz == "eq85":  # Eq. 85's own error (7.5e-6 m/s here) is in the estimate, within a factor 2 of the truth
        assert 0.5 < est[-1] / true[-1] < 2.0 and true[-1] > 1e-6
    # the batch's final-state estimate is the same figure
    b = rigidspin.solve_batch(c, "zero-order", t=c.t[-1:], inertia=np.array([c.inertia]), estimate=True)
    vmax = float(np.linalg.norm(b.velocity[0, -1]))
    assert b.error_figures["velocity"][0] * vmax == pytest.approx(est[-1], rel=1e-3)
    # auto accepts only where the true error meets rtol
    a = rigidspin.solve(c)
    if a.method != "numerical":
        assert float(np.max(a.difference(ref).velocity)) <= c.rtol * float(np.max(np.linalg.norm(a.velocity, axis=1)))


def test_boersma_estimate_counts_its_own_approximation():
    # Galileo with Boersma's Fresnel approximation: the estimate is at least the exact-vs-Boersma difference
    c = rigidspin.example("galileo-spinup").replace(fresnel="boersma")
    tb = rigidspin.solve(c, "zero-order")
    te = rigidspin.solve(c.replace(fresnel="exact"), "zero-order")
    gap = rotation_angle_between(tb.R_NB, te.R_NB)
    assert np.all(tb.error_bound["attitude"] >= gap)
    assert np.all(tb.error_bound["velocity"] >= np.linalg.norm(tb.velocity - te.velocity, axis=1))


def test_deep_spin_down_is_not_accepted_on_an_estimate():
    c = Case(inertia=[46.38920023480301, 36.59634319493583, 48.63912745560679], mass=20.932037339440566,
             torque_body=[-1.0319220489059655e-05, -7.74705121488141e-06, 0.018755182571106845],
             force_body=[0.0030872462564244586, -0.010966678845617113, 0.007834593669783526],
             omega0=[1.4655394011877946e-08, -8.292184096528758e-08, -0.024947115189097015],
             t=[0.0, 64.59050261323156], rtol=7.373520136826046e-05)
    first = rigidspin.solve(c, "first-order")
    ref = rigidspin.solve(c, "numerical")
    assert first.extra["validity"]  # the spin-down and asymptotic-expansion warnings
    rel = float(np.max(first.difference(ref).omega)) / float(np.max(np.linalg.norm(ref.omega, axis=1)))
    assert rel > 10 * c.rtol  # the case really is outside rtol for the first order (1.5e-3 relative)
    ok, why = assess(first, c.rtol)
    assert not ok and "assumptions fail" in why
    a = rigidspin.solve(c)
    err = a.difference(ref)
    assert float(np.max(err.omega)) <= c.rtol * float(np.max(np.linalg.norm(a.omega, axis=1)))


def test_validity_mask_matches_the_warnings():
    # half spin-ups that meet T&L's assumptions (small transverse torque and rates, spin along M3), half
    # with each scale drawn over decades, so that every condition both holds and fails somewhere
    rng = np.random.default_rng(22)
    K = 600
    I = rng.uniform(1.0, 10.0, (K, 3))
    I[:, 2] = I[:, :2].max(axis=1) * rng.uniform(0.3, 2.0, K)
    M = rng.normal(size=(K, 3)) * 10.0 ** rng.uniform(-6, 0, (K, 3))
    w0 = rng.normal(size=(K, 3)) * 10.0 ** rng.uniform(-6, 0, (K, 3))
    nice = np.arange(K) < K // 2
    M[nice, 2] = np.abs(M[nice, 2]) + 1e-2
    w0[nice, 2] = np.abs(w0[nice, 2]) + 1.0
    T = 10.0 ** rng.uniform(-1, 3, K)
    mask = spinup.validity_mask(T, I, M, w0)
    checked = 0
    for k in range(K):
        try:
            w = spinup.validity_warnings([0.0, T[k]], I[k], M[k], w0[k], informational=False)
        except ValueError:  # no formula (intermediate axis): nothing to compare
            continue
        checked += 1
        assert bool(w) == bool(mask[k]), (k, w)
    assert checked > 300 and 30 < mask.sum() < K - 30


def test_euler_poinsot_batch_holds_samples_to_the_triangle_rule():
    c = Case(inertia=[1.0, 0.9995, 1e-3], omega0=[0.3, -0.2, 5.0], t=[0.0, 10.0])
    rng = np.random.default_rng(1)
    I = c.inertia + rng.normal(size=(200, 3)) * [0.01, 0.01, 0.0]
    b = rigidspin.solve_batch(c, t=[10.0], inertia=I)
    broken = np.array([any(I[k, i] + I[k, j] < I[k, m] * (1 - 1e-12)
                           for i, j, m in ((1, 2, 0), (0, 2, 1), (0, 1, 2))) for k in range(200)])
    assert broken.sum() > 150
    assert np.array_equal(~b.ok, broken)
    assert all("triangle inequality" in b.errors[k] for k in np.flatnonzero(broken))
    assert np.all(np.isnan(b.omega[broken]))


@pytest.mark.parametrize("engine_batch", [False, True])
def test_sphere_moment_is_not_a_rounded_mean(engine_batch):
    I, M, T = 695.950596918484, -1.492216368445973e-07, 1e8
    assert (I + I + I) / 3 != I  # the value the fuzz found: the mean is 1 ulp off
    c = Case(inertia=[I, I, I], torque_body=[0.0, M, 0.0], omega0=[0.0, 0.0, 0.0], t=[0.0, T])
    mpmath.mp.dps = 40
    angle = mpmath.mpf(M) * mpmath.mpf(T) ** 2 / (2 * mpmath.mpf(I))  # rotation about body y, from rest
    R = rot_y(float(mpmath.fmod(angle, 2 * mpmath.pi)))
    if engine_batch:
        R_got = rigidspin.solve_batch(c, t=[T], inertia=np.array([[I, I, I]] * 2)).R_NB[0, -1]
    else:
        R_got = rigidspin.solve(c).R_NB[-1]
    # the stated <= 2e-15 relative of the angle (1.75e-10 rad before the fix)
    assert float(rotation_angle_between(R_got, R)) <= 2e-15 * float(abs(angle)) + 1e-15


MEMORY_CASES = {
    "zero order, 32 GiB": dict(
        inertia=[8520563.4544271, 4449306.231362749, 12969869.67281998],
        torque_body=[-4255.991118651316, 3638.903229922119, 34827.49424773525],
        omega0=[0.017194641670973208, 0.07974416396304335, 2241.2723340446955], t=[0.0, 5.237382994294214e-05]),
    "weak axial torque, 19 GB RSS": dict(
        inertia=[33.9394139138881, 38.58937155233594, 72.52878539369526], mass=57.44398912975671,
        torque_body=[-1.2327038728911951e-09, 4.36257347002209e-09, 1.2044150830912954e-12],
        force_body=[-0.024274515622717045, -0.003578017486979914, 0.012170813901086097],
        omega0=[-1.9734025540056376e-06, 3.613712645875283e-07, 0.001532393379460385],
        t=[0.0, 106647.35700181626], rtol=3.577225684644489e-08),
}


@pytest.mark.parametrize("name", list(MEMORY_CASES))
def test_unbounded_quadrature_is_refused_not_allocated(name):
    c = Case(**MEMORY_CASES[name])
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="quadrature of a chirp integral .* nodes"):
        rigidspin.solve(c, "zero-order")
    assert time.perf_counter() - t0 < 30  # refused up front (it allocated 2-32 GiB before)
    # auto goes on to a method that holds
    a = rigidspin.solve(c)
    assert a.method in ("numerical", "first-order")


def test_weak_torque_refused_not_overflowed():
    c = Case(inertia=[2.0, 3.0, 4.0], torque_body=[1e-300, 0.0, 1e-300], omega0=[0.1, 0.2, 1.0], t=[0, 1, 5])
    with pytest.raises(ValueError, match=r"phase rho omega_3\^2/2 .* beyond 2\^52"):
        rigidspin.solve(c, "first-order")
    a = rigidspin.solve(c)  # auto: no OverflowError
    ref = rigidspin.solve(c, "numerical")
    assert float(np.max(a.difference(ref).attitude)) < 1e-8


# --------------------------------------------------------------------------
# first-user items of issue 22
# --------------------------------------------------------------------------

def test_npz_carries_every_part_the_result_has(tmp_path):
    import json

    c = rigidspin.example("galileo-spinup")
    tr = rigidspin.solve(c, "zero-order")
    p = tmp_path / "g.npz"
    rigidspin.formats.write_trajectory(p, tr)
    with np.load(p) as z:
        meta = json.loads(str(z["meta"]))
        assert np.array_equal(z["velocity"], tr.velocity) and np.array_equal(z["euler312"], tr.euler312)
        for part, b in tr.error_bound.items():
            assert np.array_equal(z[f"error_bound_{part}"], b)
            assert meta["units"][f"error_bound_{part}"] == {"omega": "rad/s", "attitude": "rad",
                                                            "velocity": "m/s"}[part]
    assert meta["units"]["velocity"] == "m/s" and meta["warnings"] == list(tr.warnings)
    assert rigidspin.formats.read_trajectory(p).t.size == tr.t.size  # still read back


def test_table_file_has_every_row_and_the_terminal_says_it_is_sampled(tmp_path, capsys):
    from rigidspin.cli import main

    c = tmp_path / "c.toml"
    c.write_text("[body]\ninertia = [2, 2, 3]\n[initial]\nomega = [0.1, 0.2, 1.0]\n"
                 "[time]\nstart = 0.0\nstop = 60.0\nnum = 601\n")
    assert main(["solve", str(c), "-o", str(tmp_path / "t.txt")]) == 0
    rows = [ln for ln in (tmp_path / "t.txt").read_text().splitlines() if ln[:10].strip().replace(".", "").isdigit()]
    assert len(rows) == 601
    capsys.readouterr()
    assert main(["solve", str(c)]) == 0
    assert "(sampled: 12 of 601 output times" in capsys.readouterr().out


def test_summarize_refuses_a_solve_csv_clearly(tmp_path, capsys):
    from rigidspin.cli import main

    p = tmp_path / "s.csv"
    assert main(["solve", "romano-theorem2", "-o", str(p)]) == 0
    capsys.readouterr()
    assert main(["summarize", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a table written by rigidspin disperse" in err[0]


def test_disperse_table_takes_the_final_state_path_and_err_columns_follow_one_rule(tmp_path, capsys):
    from rigidspin.batch import solve_dispersion
    from rigidspin.cli import main

    d = tmp_path / "d.toml"
    d.write_text("samples = 40\nseed = 5\n[vary]\ninertia = { sigma = [30.0, 27.0, 42.0] }\n")
    out = tmp_path / "mc.csv"
    assert main(["disperse", "galileo-spinup", "--dispersion", str(d), "-o", str(out), "--quiet"]) == 0
    assert "table of final states" in capsys.readouterr().err
    case = rigidspin.example("galileo-spinup")
    spec = {"inertia": {"sigma": [30.0, 27.0, 42.0]}}
    grid = solve_dispersion(case, spec, 40, 5, "zero-order")
    final = solve_dispersion(case, spec, 40, 5, "zero-order", t=case.t[-1:])
    # a named method: not computed (NaN) on both paths; asked for, computed on both
    for b in (grid, final):
        assert all(np.all(np.isnan(v)) for v in b.error_figures.values())
    est = solve_dispersion(case, spec, 40, 5, "zero-order", t=case.t[-1:], estimate=True)
    assert all(np.all(np.isfinite(v)) for v in est.error_figures.values())
    # the table's final states are the grid's last rows
    assert np.allclose(final.omega[:, -1], grid.omega[:, -1], rtol=1e-13, atol=1e-15)


def test_zero_order_bound_is_capped_by_the_momentum_bound_and_statistics_do_not_overflow():
    # the Tsiotras & Longuski example over 200 s: Cor. 4.1 grows like e^{L t} (3e161 rad/s was written)
    c = rigidspin.example("tsiotras-longuski")
    c = c.replace(t=np.linspace(0.0, 200.0, 5))
    tr = rigidspin.solve(c, "zero-order")
    b = tr.error_bound["omega"]
    raw = spinup.zero_order_error_bound(c.t, c.inertia, c.torque_body, c.omega0)
    assert not np.isfinite(raw[-1]) and np.all(np.isfinite(b))  # Cor. 4.1 overflows by 200 s; the cap holds
    H = np.linalg.norm(c.inertia * c.omega0) + np.linalg.norm(c.torque_body) * c.t
    assert np.all(b <= H / c.inertia.min() + np.linalg.norm(tr.omega, axis=1) + 1e-12)
    ref = rigidspin.solve(c, "numerical")
    assert np.all(tr.difference(ref).omega <= b + 1e-15)  # still a bound (1e-15 rad/s: round-off at t = 0)
    from rigidspin._cli_batch import summary_text

    cols = {"sample": np.arange(3), "ok": np.ones(3, bool), "err_omega": np.array([1e300, 1.7e308, 1e-3])}
    text = summary_text(cols, {"err_omega": "relative"}, by="err_omega", worst=1)
    row = next(ln for ln in text.splitlines() if ln.startswith("err_omega")).split()
    assert row[2] == "5.6667e+307" and float(row[3]) == pytest.approx(9.815e307, rel=1e-3)  # mean, std: finite


def test_examples_ship_a_dispersion_file(capsys):
    from rigidspin.cli import main
    from rigidspin.examples import dispersion_names, example_text

    assert "galileo-spinup.dispersion" in dispersion_names()
    assert "galileo-spinup.dispersion" not in rigidspin.example_names()
    assert main(["examples"]) == 0 and "galileo-spinup.dispersion" in capsys.readouterr().out
    import tomllib

    spec = tomllib.loads(example_text("galileo-spinup.dispersion"))
    assert spec["samples"] >= 1 and set(spec["vary"]) == {"inertia", "torque"}


def test_samples_default_is_said(tmp_path, capsys):
    from rigidspin.cli import main

    d = tmp_path / "d.toml"
    d.write_text("seed = 1\n[vary]\nmass = { sigma = 1.0 }\n")
    assert main(["disperse", "galileo-spinup", "--dispersion", str(d), "-o", str(tmp_path / "o.csv"),
                 "--quiet"]) == 0
    assert "gives no samples: 1000 (the default" in capsys.readouterr().err


def test_horizon_refusal_names_the_times_not_time_stop():
    c = Case(inertia=[2.0, 3.0, 4.0], omega0=[0.1, 0.2, 1.0], t=[0.0, 1e300])
    with pytest.raises(rigidspin.CaseError, match=r"^time \(the last output time\)"):
        rigidspin.solve(c)


# --------------------------------------------------------------------------
# a long numerical integration: cost estimated first, announced, bounded by a budget, its tolerance explained
# --------------------------------------------------------------------------

def _tightening_case(**kw) -> Case:
    # DOP853 at rtol/100 misses rtol here (test_auto_holes), so the tolerance is tightened once or more
    return Case(inertia=[50.0, 40.0, 30.0], omega0=[0.1, 0.05, 2.0], torque_body=[0.01, -0.02, -0.05],
                t=np.linspace(0.0, 2000.0, 201), rtol=1e-6, **kw)


def test_numerical_result_lists_its_runs_and_why_its_tolerance():
    tr = rigidspin.solve(_tightening_case(), "numerical")
    runs = tr.extra["numerical_runs"]
    assert len(runs) >= 2 and runs[-1]["rtol"] == tr.extra["rtol"] and all(r["seconds"] >= 0 for r in runs)
    assert tr.extra["rtol_reason"].startswith(f"rtol {tr.extra['rtol']:g}: its distance to the run at")


def test_time_budget_refuses_up_front_and_stops_the_tightening(monkeypatch):
    S = importlib.import_module("rigidspin.solve")  # (the attribute rigidspin.solve is the function)
    monkeypatch.setattr(S, "_integration_cost", lambda case, rtol: 500.0)
    t0 = time.perf_counter()
    with pytest.raises(rigidspin.CaseError, match=r"solve.time_budget: .* about 1.17e\+03 s, more than the budget "
                                                  r"of 60 s"):
        rigidspin.solve(_tightening_case(time_budget=60.0), "numerical")
    assert time.perf_counter() - t0 < 5  # nothing integrated
    # within a budget that the first two runs fit but a third does not: the result says where it stopped
    # (every estimate made to miss rtol, so that a third run is wanted)
    monkeypatch.setattr(S, "_integration_cost", lambda case, rtol: 0.0)
    monkeypatch.setattr(S, "_misses", lambda *a, **k: ["attitude: estimate (made to miss)"])
    tr = rigidspin.solve(_tightening_case(time_budget=1e-6), "numerical")
    assert len(tr.extra["numerical_runs"]) == 2 and "the tightening stopped there" in tr.extra["rtol_reason"]
    assert any("solve.time_budget = 1e-06 s: the next run" in w for w in tr.warnings)


def test_long_integration_is_announced_with_progress(monkeypatch, caplog):
    import logging

    S = importlib.import_module("rigidspin.solve")

    monkeypatch.setattr(S, "NOTE_SECONDS", -1.0)
    monkeypatch.setattr(S, "PROGRESS_SECONDS", 0.02)
    monkeypatch.setattr(S, "_integration_cost", lambda case, rtol: 3.0)
    with caplog.at_level(logging.INFO, logger="rigidspin"):
        rigidspin.solve(_tightening_case(), "numerical")
    notes = [r.getMessage() for r in caplog.records]
    assert any(n.startswith("integrating with DOP853 at rtol 1e-08 (case): about 3 s") for n in notes)
    assert any(" s of about " in n for n in notes)  # progress while it runs


def test_case_time_budget_is_validated():
    with pytest.raises(rigidspin.CaseError, match=r"solve.time_budget: must be > 0"):
        _tightening_case(time_budget=0.0)
    c = rigidspin.Case.from_dict({**_tightening_case(time_budget=30.0).to_dict()})
    assert c.time_budget == 30.0


def test_score_reports_quaternion_norm_drift_instead_of_refusing(tmp_path, capsys):
    from rigidspin.cli import main
    from rigidspin.formats import write_npz
    from rigidspin.reference import get as get_case

    name = "RS-THM2-OBLATE-ALONG"
    exact = rigidspin.solve(get_case(name), "exact")
    q = exact.quaternion * (1.0 + 1e-4 * np.linspace(0.0, 1.0, len(exact.t)))[:, None]  # a drifting norm
    p = tmp_path / "drift.npz"
    write_npz(p, exact.t, exact.R_NB, exact.omega, {"reference": name})
    with np.load(p) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["quaternion"] = q
    np.savez(p, **arrays)
    assert main(["score", str(p), "--reference", name, "--format", "json"]) == 0
    import json

    s = json.loads(capsys.readouterr().out)
    assert s["quaternion_norm"]["max"] == pytest.approx(1e-4, rel=1e-6)
    assert s["attitude_rad"]["max"] < 1e-12  # scored on the normalised quaternion
    # asked to, it refuses
    assert main(["score", str(p), "--reference", name, "--quaternion-tol", "1e-6"]) == 2
    assert "off unit length" in capsys.readouterr().err


def test_a_long_serial_block_reports_progress_before_it_ends(monkeypatch):
    import io

    from rigidspin import executor as E
    from rigidspin.batch import solve_dispersion

    monkeypatch.setattr(E, "PARTIAL_SECONDS", 0.0)
    out = io.StringIO()
    prog = E.Progress(30, stream=out, min_seconds=0.0)
    case = rigidspin.example("romano-theorem2").replace(t=np.linspace(0.0, 5.0, 4))
    solve_dispersion(case, {"omega0": {"sigma": [0.01, 0.01, 0.0]}}, 30, 3, "numerical", progress=prog)
    lines = out.getvalue().splitlines()
    inside = [ln for ln in lines if "block" not in ln]  # lines before the (only) block ended
    assert len(inside) >= 5 and inside[0].startswith("rigidspin: 1/30 samples")
    assert lines[-1].startswith("rigidspin: block 1 done, 30/30 samples")


def _random_thrusting_case(rng, vz: str, fresnel: str) -> Case:
    """A spin-up with a body force: spin 0.1-5 rad/s, axial torque 1e-4..3e-2 of I3 w3 per second, transverse
    torque 1e-3..0.3 of it, forces over three decades, 2-30 revolutions, rtol 1e-9..1e-4 (Eq. 85, a cruder
    axial velocity: 1e-6..0.1)."""
    I = rng.uniform(0.1, 3000, 2)
    I3 = min(max(I) * rng.uniform(1.05, 1.6), 0.99 * (I[0] + I[1]))
    w3 = 10 ** rng.uniform(-1, 0.7)
    M3 = I3 * w3 * 10 ** rng.uniform(-4, -1.5)
    Mt = M3 * 10 ** rng.uniform(-3, -0.5) * rng.normal(size=2)
    w0 = [w3 * 10 ** rng.uniform(-5, -2) * rng.normal(), w3 * 10 ** rng.uniform(-5, -2) * rng.normal(), w3]
    return Case(inertia=[I[0], I[1], I3], torque_body=[Mt[0], Mt[1], M3],
                force_body=rng.normal(size=3) * 10 ** rng.uniform(-2, 1), mass=10 ** rng.uniform(0, 3),
                omega0=w0, t=np.linspace(0, 2 * np.pi / w3 * rng.uniform(2, 30), 30),
                rtol=10 ** (rng.uniform(-9, -4) if vz == "full" else rng.uniform(-6, -1)), axial_velocity=vz,
                fresnel=fresnel)


@pytest.mark.slow
@pytest.mark.parametrize(("vz", "fresnel"), [("full", "exact"), ("eq85", "exact"), ("full", "boersma"),
                                             ("eq85", "boersma")])
def test_sweep_auto_never_accepts_a_variant_outside_rtol(vz, fresnel):
    # every option's estimate is its own: over 80 random thrusting cases of each variant, what auto accepts meets
    # rtol in every part against DOP853 (the eq85 estimate was the Eq. 84 one: 21 of 106 accepted cases missed)
    rng = np.random.default_rng(2212)
    accepted = 0
    for _ in range(80):
        try:
            c = _random_thrusting_case(rng, vz, fresnel)
        except rigidspin.CaseError:
            continue
        a = rigidspin.solve(c)
        if a.method == "numerical":
            continue
        accepted += 1
        ref = rigidspin.solve(c.replace(rtol=min(c.rtol, 1e-9)), "numerical")
        d = a.difference(ref)
        vmax = float(np.max(np.linalg.norm(ref.velocity, axis=1)))
        wmax = float(np.max(np.linalg.norm(ref.omega, axis=1)))
        assert float(np.max(d.attitude)) <= c.rtol
        assert float(np.max(d.velocity)) <= c.rtol * vmax
        assert float(np.max(d.omega)) <= c.rtol * wmax
    assert accepted >= 3


def test_batch_messages_are_kept_sparse_and_old_blocks_still_read():
    from rigidspin.batch import _block_errors

    c = rigidspin.example("romano-theorem5")
    rng = np.random.default_rng(3)
    w0 = c.omega0 + [0.01, 0.01, 0.1] * rng.normal(size=(50, 3))
    I = np.tile(c.inertia, (50, 1))
    I[[7, 31]] = [1.0, 1.0, 5.0]  # the triangle rule broken in two samples
    b = rigidspin.solve_batch(c, "exact", t=c.t[-1:], omega0=w0, inertia=I)
    assert [k for k, e in enumerate(b.errors) if e] == [7, 31] and b.errors[7].startswith("sample 7: body.inertia")
    new = {"omega": np.zeros((3, 1, 3)), "error_index": np.array([1]), "error_message": np.array(["sample 1: x"])}
    old = {"omega": np.zeros((3, 1, 3)), "errors": np.array(["", "sample 1: x", ""])}
    assert _block_errors(new) == _block_errors(old) == ["", "sample 1: x", ""]


def test_batch_fingerprint_sees_every_element():
    # numpy's repr abbreviates past 1,000 elements: arrays differing only inside shared a fingerprint, so a
    # resumed out_dir could hand one run's blocks to another
    from rigidspin.batch import _fingerprint

    a = np.zeros((2000, 3))
    b = a.copy()
    b[1000, 1] = 1e-9
    assert _fingerprint("batch", ("inertia", a)) != _fingerprint("batch", ("inertia", b))
    assert _fingerprint("batch", ("inertia", a)) == _fingerprint("batch", ("inertia", a.copy()))


def test_resumed_batch_refuses_blocks_of_other_inputs(tmp_path):
    c = rigidspin.example("romano-theorem5")
    rng = np.random.default_rng(4)
    w0 = c.omega0 + [0.01, 0.01, 0.1] * rng.normal(size=(2400, 3))
    rigidspin.solve_batch(c, "exact", t=c.t[-1:], omega0=w0, block=1200, out_dir=tmp_path)
    w1 = w0.copy()
    w1[1500, 0] += 1e-3  # a change that numpy's abbreviated repr does not show
    with pytest.raises(rigidspin.CaseError, match="is from another run"):
        rigidspin.solve_batch(c, "exact", t=c.t[-1:], omega0=w1, block=1200, out_dir=tmp_path)
