"""solve_batch and the disperse CLI: per-sample results equal single solves; bad samples become NaN rows;
auto checks every sample; the per-sample table (CSV, parquet, DataFrame) and summarize."""

import csv

import numpy as np
import pytest

import rigidspin
from rigidspin.batch import dispersion, solve_batch, solve_dispersion
from rigidspin.case import CaseError
from rigidspin.rotations import rotation_angle_between
from rigidspin.solve import assess


def main(argv):
    """The CLI in-process (disperse and summarize are registered by rigidspin._cli_batch)."""
    from rigidspin.cli import main as cli_main

    return cli_main(argv)


def _csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_batch_equals_single_solves():
    case = rigidspin.example("romano-theorem5")
    case = case.replace(t=case.t[::100])
    rng = np.random.default_rng(20)
    w = case.omega0 + rng.normal(scale=0.01, size=(4, 3))
    b = solve_batch(case, "exact", omega0=w)
    assert b.solution == "romano2008.theorem5" and b.ok.all()
    for k in range(4):
        tr = rigidspin.solve(case.replace(omega0=w[k]), "exact")
        assert np.array_equal(b.omega[k], tr.omega)
        assert np.array_equal(b.R_NB[k], tr.R_NB)


def test_bad_sample_is_a_nan_row_not_an_exception():
    case = rigidspin.example("romano-theorem5")
    case = case.replace(t=case.t[:3])
    inertia = np.array([[100.0, 100.0, 180.0], [100.0, 100.0, 250.0], [100.0, 90.0, 180.0]])
    b = solve_batch(case, "exact", inertia=inertia)
    assert b.ok.tolist() == [True, False, False]
    assert "triangle inequality" in b.errors[1]
    assert "does not apply" in b.errors[2]
    assert np.all(np.isnan(b.omega[1:])) and np.all(np.isfinite(b.omega[0]))


def test_dispersion_draws_about_nominal():
    case = rigidspin.example("galileo-spinup")
    d = dispersion(case, {"inertia": {"sigma": [10.0, 10.0, 0.0]}, "mass": {"half_width": 50.0}}, 2000, seed=1)
    assert d["inertia"].shape == (2000, 3) and d["mass"].shape == (2000,)
    assert np.all(d["inertia"][:, 2] == 4183.0)
    assert abs(np.std(d["inertia"][:, 0]) - 10.0) < 1.0
    assert np.all(np.abs(d["mass"] - 2000.0) <= 50.0)
    with pytest.raises(CaseError, match="dispersion.vary.spin: unknown field"):
        dispersion(case, {"spin": {"sigma": 1.0}}, 10)
    with pytest.raises(CaseError, match="dispersion.vary.inertia.sigma: must be 3 numbers >= 0"):
        dispersion(case, {"inertia": {"sigma": [1.0, -1.0, 0.0]}}, 10)


def test_disperse_cli(tmp_path, capsys):
    spec = tmp_path / "d.toml"
    spec.write_text('samples = 6\nseed = 2\n[vary]\nomega0 = { sigma = [0.001, 0.001, 0.0] }\n')
    out = tmp_path / "o.npz"
    assert main(["disperse", "romano-theorem5", "--dispersion", str(spec), "--final", "-o", str(out),
                 "--quiet"]) == 0
    assert "6 samples with exact (romano2008.theorem5), 0 failed" in capsys.readouterr().out
    z = np.load(out)
    assert z["omega"].shape == (6, 1, 3) and z["ok"].all()
    spec.write_text('samples = 6\n')
    assert main(["disperse", "romano-theorem5", "--dispersion", str(spec), "-o", str(out)]) == 2
    assert "dispersion.vary: is required" in capsys.readouterr().err


def test_disperse_cli_failed_samples_seed_and_csv(tmp_path, capsys):
    """Every sample failing exits 1 and says why; failed rows are NaN in the CSV; the seed is kept."""
    spec = tmp_path / "d.toml"
    # dispersing I1, I2 of an axisymmetric case breaks Romano's I1 = I2 in every sample
    spec.write_text('samples = 5\nseed = 3\n[vary]\ninertia = { sigma = [1.0, 1.0, 0.0] }\n')
    out = tmp_path / "o.csv"
    assert main(["disperse", "romano-theorem2", "--method", "auto", "--dispersion", str(spec), "-o", str(out),
                 "--quiet"]) == 1
    cap = capsys.readouterr()
    assert "5 failed, seed 3" in cap.out
    assert ("5 samples failed (every message is in the 'error' column); the first, sample 0: romano2008.theorem2 "
            "does not apply") in cap.err
    assert "every sample failed (auto chose exact on the nominal case" in cap.err
    head, rows = _csv(out)
    assert head[:3] == ["sample [-]", "ok [-]", "inertia_1 [kg m^2]"] and "error [-]" == head[-1]
    assert len(rows) == 5 and all(r[1] == "0" for r in rows)
    i_w = head.index("omega_1 [rad/s]")
    assert all(r[i_w] == "nan" and "does not apply" in r[-1] for r in rows)
    # some failing, some not: exit 0, the CSV has numbers for the good rows
    spec.write_text('samples = 40\nseed = 4\n[vary]\nmass = { sigma = 3000.0 }\n')
    out = tmp_path / "g.csv"
    assert main(["disperse", "galileo-spinup", "--dispersion", str(spec), "--final", "-o", str(out), "--quiet"]) == 0
    head, rows = _csv(out)
    num = np.array([[float(x) for x in r[:-1]] for r in rows])
    ok = num[:, 1] == 1
    assert 0 < ok.sum() < 40  # about a quarter of the masses are drawn negative
    assert np.all(num[ok, 2] > 0) and np.all(num[~ok, 2] <= 0)  # column 2 is the mass
    # zero-order named (not auto): no per-sample estimates computed, so the three err_ columns are NaN (unknown)
    assert head[-4:-1] == ["err_omega [relative]", "err_attitude [rad]", "err_velocity [relative]"]
    assert np.all(np.isfinite(num[ok, 3:-3])) and np.all(np.isnan(num[~ok, 3:]))
    assert "samples failed (every message is in the 'error' column); the first, sample" in capsys.readouterr().err
    # no seed: one is drawn, printed and stored, and reproduces the run
    spec.write_text('samples = 3\n[vary]\nomega0 = { sigma = [0.001, 0.001, 0.0] }\n')
    out = tmp_path / "s.npz"
    assert main(["disperse", "romano-theorem5", "--dispersion", str(spec), "--final", "-o", str(out), "--quiet"]) == 0
    seed = int(np.load(out)["seed"])
    assert f"seed {seed};" in capsys.readouterr().out
    spec.write_text(f'samples = 3\nseed = {seed}\n[vary]\nomega0 = {{ sigma = [0.001, 0.001, 0.0] }}\n')
    out2 = tmp_path / "s2.npz"
    assert main(["disperse", "romano-theorem5", "--dispersion", str(spec), "--final", "-o", str(out2), "--quiet"]) == 0
    assert np.array_equal(np.load(out)["param_omega0"], np.load(out2)["param_omega0"])
    spec.write_text('samples = 3\nseed = -1\n[vary]\nomega0 = { sigma = [0.001, 0.001, 0.0] }\n')
    assert main(["disperse", "romano-theorem5", "--dispersion", str(spec), "-o", str(out2), "--quiet"]) == 2
    assert "dispersion.seed: must be an integer >= 0" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["first-order", "first-order-simplified"])
def test_first_order_batch_equals_single_solves_and_flags_omega3_through_zero(method):
    case = rigidspin.example("tsiotras-longuski")
    rng = np.random.default_rng(21)
    w = case.omega0 + rng.normal(scale=0.01, size=(4, 3))
    w[2, 2] = -0.05  # omega_3 = -0.05 + 13.5 t / 4200 passes zero at t = 16 s: the first order is undefined
    b = solve_batch(case, method, omega0=w, t=[case.t[-1]])
    assert b.ok.tolist() == [True, True, False, True]
    assert "omega_3" in b.errors[2] and np.isnan(b.omega[2]).all() and np.isnan(b.R_NB[2]).all()
    for k in (0, 1, 3):
        tr = rigidspin.solve(case.replace(omega0=w[k], t=[case.t[-1]]), method)
        assert np.array_equal(b.omega[k], tr.omega)
        assert np.abs(b.R_NB[k] - tr.R_NB).max() <= 1e-13  # same Beck & Longuski kernel, vectorised


def _galileo_auto():
    return rigidspin.example("galileo-spinup").replace(rtol=0.01, method="auto")


def test_auto_checks_every_sample_and_the_named_method_keeps_them():
    """Nominal meets rtol by first-order (attitude estimate 0.0027 rad x 3 < 0.01), wider transverse rates do not."""
    case = _galileo_auto()
    spec = {"omega0": {"sigma": [0.003, 0.003, 0.0]}}
    b = solve_dispersion(case, spec, 60, seed=5, t=case.t[-1:], block=30)
    assert b.method == "first-order" and 0 < b.ok.sum() < 60
    assert b.error_kinds == {"omega": "estimate", "attitude": "estimate", "velocity": "estimate"}
    bad = np.flatnonzero(~b.ok)
    assert "auto chose first-order" in b.errors[bad[0]] and "--method first-order keeps" in b.errors[bad[0]]
    assert np.isnan(b.omega[bad]).all() and np.isfinite(b.error_figures["attitude"]).all()
    # each sample's vectorised figures and verdict against a scalar solve of that sample and solve.assess
    for k in (*bad[:3], *np.flatnonzero(b.ok)[:3]):
        tr = rigidspin.solve(case.replace(omega0=b.params["omega0"][k], t=case.t[-1:]), "first-order")
        assert assess(tr, 0.01)[0] == bool(b.ok[k])
        assert abs(b.error_figures["attitude"][k] / tr.error_bound["attitude"][-1] - 1) < 1e-9
        w = np.linalg.norm(tr.omega[-1])
        assert abs(b.error_figures["omega"][k] / (tr.error_bound["omega"][-1] / w) - 1) < 1e-9
    kept = solve_dispersion(case, spec, 60, seed=5, method="first-order", t=case.t[-1:], block=30)
    assert kept.ok.all()
    assert np.array_equal(kept.omega[b.ok], b.omega[b.ok])
    # the per-sample loop (several output times: no vectorised kernel) applies solve.assess itself
    loop = solve_dispersion(case, spec, 6, seed=5, t=[0.0, 111.0, 222.0], block=6)
    for k in range(6):
        tr = rigidspin.solve(case.replace(omega0=loop.params["omega0"][k], t=[0.0, 111.0, 222.0]), "first-order")
        assert assess(tr, 0.01)[0] == bool(loop.ok[k])


def test_table_derived_quantities_dataframe_and_parquet(tmp_path):
    case = rigidspin.example("galileo-spinup")
    b = solve_dispersion(case, {"omega0": {"sigma": [0.002, 0.002, 0.0]}}, 8, seed=1, t=case.t[-1:])
    cols = b.columns()
    assert b.units()["omega0_1"] == "rad/s" and b.units()["pointing_error"] == "rad"
    # a small dispersion turns the Delta-V a little (the old definition, from the initial thrust axis, gave
    # 0.78 rad even for the nominal case of a spinning body)
    assert np.all(cols["pointing_error"] < 0.05)
    for k in range(8):  # against a scalar solve, in the docstring's definitions
        tr = rigidspin.solve(case.replace(omega0=b.params["omega0"][k], t=case.t[-1:]), "zero-order")
        R, w, v = tr.R_NB[-1], tr.omega[-1], tr.velocity[-1]
        H = R @ (case.inertia * w)
        assert abs(cols["nutation"][k] - np.arccos(R[:, 2] @ H / np.linalg.norm(H))) < 1e-7
        dv = v - case.v0
        f = rigidspin.solve(case.replace(t=case.t[-1:]), "zero-order").velocity[-1] - case.v0  # nominal Delta-V
        assert abs(cols["pointing_error"][k] - np.arccos(dv @ f / np.linalg.norm(dv) / np.linalg.norm(f))) < 1e-7
        assert abs(cols["delta_v"][k] - np.linalg.norm(dv)) <= 1e-12 * np.linalg.norm(dv)
        q = np.array([cols[f"q_{c}"][k] for c in "xyzw"])
        assert rotation_angle_between(rigidspin.rotations.dcm_from_quaternion(q), R) < 1e-14
    pd = pytest.importorskip("pandas")
    df = b.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == 8 and df.attrs["units"]["delta_v"] == "m/s"
    pytest.importorskip("pyarrow")
    out = tmp_path / "o.parquet"
    b.to_parquet(str(out))
    back = pd.read_parquet(out)
    assert np.array_equal(back["pointing_error"].to_numpy(), cols["pointing_error"])


def test_summarize_prints_statistics_and_worst_samples(tmp_path, capsys):
    spec = tmp_path / "d.toml"
    spec.write_text('samples = 50\nseed = 7\n[vary]\nforce = { sigma = [0.5, 0.5, 0.0] }\n'
                    'omega0 = { sigma = [0.0001, 0.0001, 0.0] }\n')
    out = tmp_path / "o.csv"
    assert main(["disperse", "galileo-spinup", "--dispersion", str(spec), "--final", "-o", str(out), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["summarize", str(out), "--worst", "3"]) == 0
    text = capsys.readouterr().out
    head, rows = _csv(out)
    pe = np.array([float(r[head.index("pointing_error [rad]")]) for r in rows])
    line = next(x for x in text.splitlines() if x.startswith("pointing_error"))
    got = [float(x) for x in line.split()[2:]]
    assert np.allclose(got, [pe.mean(), pe.std(ddof=1), *np.percentile(pe, [1, 50, 99, 99.73])], rtol=1e-4)
    worst = [x for x in text.splitlines() if x.startswith("  sample")]
    assert len(worst) == 3 and worst[0].startswith(f"  sample {int(np.argmax(pe))}: pointing_error")
    assert "force_1 = " in worst[0]
    pytest.importorskip("matplotlib")
    png = tmp_path / "s.png"
    assert main(["summarize", str(out), "--plot", str(png)]) == 0 and png.stat().st_size > 1000
    from rigidspin._cli_batch import most_influential, read_table

    cols, _ = read_table(out)
    assert most_influential(cols, "pointing_error")[0] in ("force_1", "force_2")  # transverse thrust tilts Delta-V


@pytest.mark.parametrize("text, field", [
    ('samples = 0\n[vary]\nmass = { sigma = 1.0 }\n', "dispersion.samples: must be an integer >= 1"),
    ('samples = 3\n[vary]\nmass = { sigma = -1.0 }\n', "dispersion.vary.mass.sigma: must be a number >= 0"),
    ('samples = 3\n[vary]\nspin = { sigma = 1.0 }\n', "dispersion.vary.spin: unknown field"),
])
def test_disperse_cli_refuses_bad_input_in_one_line(tmp_path, capsys, text, field):
    spec = tmp_path / "d.toml"
    spec.write_text(text)
    assert main(["disperse", "galileo-spinup", "--dispersion", str(spec), "-o", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"rigidspin: error: {field}") and err.count("\n") == 1
    assert main(["disperse", "galileo-spinup", "--dispersion", str(spec), "-o", str(tmp_path / "o.txt")]) == 2
    assert "-o " in capsys.readouterr().err


@pytest.mark.parametrize("frame", ["identity", "R0", "euler312_0"])
def test_zero_order_final_states_equal_single_solves_in_every_frame(frame):
    """The zero order's vectorised final states (registry._batch_zero_order) against one solve per sample, with
    the initial attitude as the identity, as a rotated R0 (the angles then measured from the frame N' = R0 and
    turned into N, velocity too) and as Beck & Longuski's own initial angles. Tolerances: attitude 1e-13 rad,
    omega 1e-14 rad/s, velocity 1e-12 m/s (|v| ~ 1 m/s here; the compiled batch kernel and the single solve are
    two implementations of the same formulas, equal to round-off)."""
    from rigidspin.rotations import dcm_from_euler312

    case = rigidspin.example("galileo-spinup")
    extra = {"identity": {}, "R0": {"R0": dcm_from_euler312(np.array([0.3, -0.2, 1.1]))},
             "euler312_0": {"euler312_0": np.array([0.01, -0.02, 0.5]), "R0": None}}[frame]
    case = case.replace(t=case.t[-1:], v0=np.array([1.0, -2.0, 0.5]), **extra)
    rng = np.random.default_rng(7)
    I = case.inertia * (1 + 0.01 * rng.normal(size=(6, 3)))
    M = case.torque_body * (1 + 0.05 * rng.normal(size=(6, 3)))
    b = solve_batch(case, "zero-order", inertia=I, torque=M)
    assert b.ok.all()
    for k in range(6):
        tr = rigidspin.solve(case.replace(inertia=I[k], torque_body=M[k]), "zero-order")
        assert rotation_angle_between(b.R_NB[k, -1], tr.R_NB[-1]) < 1e-13
        assert np.abs(b.omega[k, -1] - tr.omega[-1]).max() < 1e-14
        assert np.abs(b.velocity[k, -1] - tr.velocity[-1]).max() < 1e-12
