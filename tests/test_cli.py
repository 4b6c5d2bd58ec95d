"""The CLI in-process: each subcommand, exit codes, output shape."""

import json

import numpy as np
import pytest

import rigidspin
from rigidspin.cli import main


def test_solve_json_matches_contract(capsys):
    assert main(["solve", "romano-theorem4", "--method", "numerical", "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("case", "method", "solution", "exact", "exact_parts", "t", "omega", "R_NB",
                "quaternion", "error_bound", "warnings"):
        assert key in d
    n = len(d["t"])
    assert np.shape(d["omega"]) == (n, 3)
    assert np.shape(d["R_NB"]) == (n, 3, 3)
    assert np.shape(d["quaternion"]) == (n, 4)
    assert "velocity" not in d  # no [force]
    assert d["method"] == "numerical" and d["exact"] is False
    q = np.array(d["quaternion"])
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1)) < 1e-14


def test_solve_file_csv_to_output(tmp_path, capsys):
    case = tmp_path / "g.toml"
    assert main(["examples", "galileo-spinup"]) == 0
    case.write_text(capsys.readouterr().out)
    out = tmp_path / "g.csv"
    assert main(["solve", str(case), "--method", "numerical", "--format", "csv", "-o", str(out)]) == 0
    text = out.read_text()
    pre = [ln for ln in text.splitlines() if ln.startswith("#")]
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
    # issue 12: units in the header, the case's inputs and the method in a preamble, error bounds as columns
    assert lines[0].split(",")[:8] == ["t [s]", "qx [1]", "qy [1]", "qz [1]", "qw [1]", "omega1 [rad/s]",
                                       "omega2 [rad/s]", "omega3 [rad/s]"]
    assert "vz [m/s]" in lines[0] and "error_bound_attitude [rad]" in lines[0]
    assert "# method: numerical" in pre and any(ln.startswith('# inputs: {"name": ') for ln in pre)
    assert len(lines) == 1 + 223
    from rigidspin.formats import read_trajectory
    back = read_trajectory(out)
    assert np.array_equal(back.t, rigidspin.example("galileo-spinup").t)


def test_bad_case_exits_2_with_one_line(tmp_path, capsys):
    case = tmp_path / "bad.toml"
    case.write_text('[body]\ninertia = [1.0, 1.0, 3.0]\n[initial]\nomega = [0,0,1]\n[time]\nstop = 1.0\nnum = 2\n')
    assert main(["solve", str(case)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert err.startswith("rigidspin: error: body.inertia: must satisfy the triangle inequality")
    assert "Traceback" not in err


def test_unknown_case_name(capsys):
    assert main(["solve", "no-such-case"]) == 2
    assert "not an example name" in capsys.readouterr().err


def test_examples_list_and_show(capsys):
    assert main(["examples"]) == 0
    out = capsys.readouterr().out
    for n in rigidspin.example_names():
        assert n in out
    assert main(["examples", "nope"]) == 2


def test_compare_table(capsys):
    assert main(["compare", "romano-theorem4", "--method", "numerical", "--against", "numerical"]) == 0
    out = capsys.readouterr().out
    assert "max |d omega|        0.000e+00 rad/s" in out
    assert "max attitude angle" in out


def test_solve_verify(capsys):
    assert main(["solve", "romano-theorem4", "--method", "exact", "--verify"]) == 0
    assert "verify against DOP853 at rtol 1e-13, 5 times" in capsys.readouterr().err


def test_plot_compare_plot_and_demo(tmp_path, capsys, monkeypatch):
    pytest.importorskip("matplotlib")
    png = tmp_path / "p.png"
    assert main(["plot", "romano-theorem4", "-o", str(png), "--method", "numerical"]) == 0
    assert png.stat().st_size > 10_000
    png2 = tmp_path / "d.png"
    assert main(["compare", "romano-theorem4", "--method", "numerical", "--against", "numerical",
                 "--plot", str(png2)]) == 0
    assert png2.stat().st_size > 10_000
    monkeypatch.chdir(tmp_path)
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert "galileo-spinup" in out
    assert "figure written to" in out
    assert (tmp_path / "rigidspin-demo.png").stat().st_size > 10_000


def test_numerical_horizon_refused_and_interrupt_is_clean(tmp_path, capsys, monkeypatch):
    case = tmp_path / "a.toml"
    case.write_text("[body]\ninertia = [50.0, 40.0, 30.0]\n[torque]\nbody = [0.1, 0.0, 0.0]\n"
                    "[initial]\nomega = [0.1, 0.0, 1.0]\n[time]\nstop = 1e12\nnum = 3\n")
    assert main(["solve", str(case)]) == 2  # auto: no closed form, and integration would never end
    err = capsys.readouterr().err
    assert err.startswith("rigidspin: error: time (the last output time): numerical integration to t = 1e+12 s")
    assert "Traceback" not in err

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr("rigidspin.cli.solve", interrupted)
    assert main(["solve", "romano-theorem5"]) == 130
    assert capsys.readouterr().err == "rigidspin: interrupted\n"


def test_solve_output_format_from_extension(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["solve", "romano-theorem5", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["solution"] == "romano2008.theorem5"
    out = tmp_path / "r.csv"
    assert main(["solve", "romano-theorem5", "-o", str(out)]) == 0
    assert out.read_text().startswith("# rigidspin trajectory")
    out = tmp_path / "r.txt"  # explicit --format wins over the extension; unknown extension: table
    assert main(["solve", "romano-theorem5", "--format", "json", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["method"] == "exact"
    assert main(["solve", "romano-theorem5", "-o", str(out)]) == 0
    assert out.read_text().startswith("case romano-theorem5: method exact")


def test_compare_uses_the_case_method_and_flags_identical_sides(capsys):
    assert main(["compare", "galileo-spinup"]) == 0  # the case file says zero-order
    cap = capsys.readouterr()
    assert "zero-order (tsiotras1996.zero_order+beck1994) against numerical" in cap.out
    assert cap.err == ""
    assert main(["compare", "romano-theorem4", "--method", "numerical"]) == 0  # (7 revolutions: 0.1 s a side)
    assert "both sides are numerical, so the differences are zero by construction" in capsys.readouterr().err


def test_unreadable_inputs_named(tmp_path, capsys):
    bad = tmp_path / "bin.toml"
    bad.write_bytes(b"\xff\xfe[body]\n")
    assert main(["solve", str(bad)]) == 2
    assert capsys.readouterr().err == f"rigidspin: error: {bad}: not a UTF-8 text file (byte 0), as TOML must be\n"
    with pytest.raises(rigidspin.CaseError, match="unknown method 'rk4'; must be one of auto, exact"):
        rigidspin.solve(rigidspin.example("romano-theorem5"), "rk4")


def test_plot_times_dense_enough_for_the_spin(tmp_path, capsys):
    from rigidspin.plots import MAX_PLOT_POINTS, plot_times

    tr = rigidspin.solve(rigidspin.example("romano-theorem2"))  # up to 9 rad/s sampled every 0.6 s
    t = plot_times(tr)
    dense = rigidspin.solve(rigidspin.example("romano-theorem2").replace(t=t))
    w = np.linalg.norm(dense.omega, axis=1).max()
    assert t[0] == tr.t[0] and t[-1] == tr.t[-1]
    assert w * np.diff(t).max() <= np.pi / 8 * (1 + 1e-9)  # 16 samples per revolution
    # phi_z from the dense R_NB, unwrapped, follows the spin integral int omega3 dt (omega3 >> omega_perp)
    from rigidspin.rotations import euler312_from_dcm

    phiz = np.unwrap(euler312_from_dcm(dense.R_NB)[:, 2])
    spin = np.concatenate([[0.0], np.cumsum(0.5 * (dense.omega[1:, 2] + dense.omega[:-1, 2]) * np.diff(t))])
    assert abs(phiz[-1] - spin[-1]) < 0.01 * spin[-1]
    fine = rigidspin.example("romano-theorem5")
    fine = fine.replace(t=np.linspace(0.0, 10.0, 2001))
    assert plot_times(rigidspin.solve(fine)) is None  # already 16 or more per revolution: as it is
    far = rigidspin.example("romano-theorem5").replace(t=[0.0, 1e6])
    assert plot_times(rigidspin.solve(far)) is None  # would need more than MAX_PLOT_POINTS
    assert MAX_PLOT_POINTS == 20000
    pytest.importorskip("matplotlib")
    assert main(["plot", "romano-theorem2", "-o", str(tmp_path / "t2.png")]) == 0
    assert f"plotting at {t.size} times (16 per revolution) instead of the case's {len(tr)}" in capsys.readouterr().err


def test_small_messages(tmp_path, capsys):
    # -o into a folder that does not exist: the option and the reason, no errno dump
    assert main(["solve", "romano-theorem5", "-o", str(tmp_path / "no" / "r.json")]) == 2
    target = tmp_path / "no" / "r.json"
    assert capsys.readouterr().err == f"rigidspin: error: -o {target}: cannot write (No such file or directory)\n"
    # rtol tighter than DOP853 reaches: integrated at 1e-13, and the result says so
    c = rigidspin.example("romano-theorem5").replace(t=[0.0, 1.0], rtol=1e-15)
    tr = rigidspin.solve(c, "numerical")
    assert tr.extra["rtol"] == 1e-13
    assert any("solve.rtol = 1e-15 asks DOP853 for rtol 1e-17" in w for w in tr.warnings)
    assert not rigidspin.solve(c.replace(rtol=1e-10), "numerical").warnings
    # auto's reason says what its estimate measures
    tr = rigidspin.solve(rigidspin.example("tsiotras-longuski"), "auto")
    # (issue 12 item 1: omega and attitude reported separately, a proven bound called a bound)
    assert "zero_order+beck1994 rejected: omega: bound" in tr.reason and "relative" in tr.reason
    assert "first_order+beck1994 rejected: omega: estimate" in tr.reason
    # (issue 22: where the small angles are stretched, no attitude estimate is accepted, and auto says so)
    assert "attitude: an error estimate is not accepted where the method's assumptions fail (small-angle" in tr.reason


def test_compare_plot_of_identical_sides(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    png = tmp_path / "d.png"
    assert main(["compare", "romano-theorem5", "--against", "exact", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000
