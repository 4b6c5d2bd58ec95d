"""SPICE CK export (type 3) read back by SPICE itself (spiceypy): records, interpolation, SCLK/ET, frames.

Skipped without spiceypy (the ``spice`` extra; in the test extra). No leap-second kernel is used anywhere:
the SCLK kernel rigidspin writes carries the TAI -> TDB relation. The time handling is checked against SPICE's
own ``unitim`` (its TDB - TT constants set in the pool by hand, as NAIF's leap-second kernels set them).
"""

from __future__ import annotations

import numpy as np
import pytest

from _random_cases import EXACT_TIMELINE, exact_timeline
from rigidspin import CaseError, example, solve
from rigidspin.cli import main
from rigidspin.rotations import rotation_angle_between

sp = pytest.importorskip("spiceypy")

from rigidspin.formats.ck import DELTET, TICKS_PER_SECOND, ck_attitude, read_ck, write_ck  # noqa: E402


@pytest.fixture(autouse=True)
def _clean_pool():
    sp.kclear()
    yield
    sp.kclear()


@pytest.mark.parametrize("which, tol", [pytest.param("romano-theorem2", 1e-6, marks=pytest.mark.slow),
                                        ("timeline", 1e-8)])  # make test keeps the timeline (boundaries as records)
def test_spice_reads_back_the_solution(tmp_path, which, tol):
    case = exact_timeline() if which == "timeline" else example(which)
    case = case.replace(t=np.linspace(0.0, min(case.t[-1], 60.0 if which != "timeline" else 120.0), 13))
    files = write_ck(tmp_path / "x.bc", case, tol=tol)
    assert files.sclk.is_file() and files.fk.is_file()
    # at the records: the solution to round-off (read from the file's own data, and through ckgpav)
    d = read_ck(files.ck)
    ref = solve(case.replace(t=d.t))
    assert np.array_equal(d.t, files.t)
    assert rotation_angle_between(d.R_NB, ref.R_NB).max() <= 1e-12
    assert np.abs(d.omega - ref.omega).max() <= 1e-12 * np.abs(ref.omega).max()
    if which == "timeline":  # the boundaries are records
        assert set(case.boundaries[1:-1]) <= set(d.t)
    pick = np.linspace(0, d.t.size - 1, 40).astype(int)
    R, w = ck_attitude(files.ck, d.t[pick])
    assert rotation_angle_between(R, ref.R_NB[pick]).max() <= 1e-12
    # between the records: SPICE's interpolation within the stated (and asked) tolerance
    t = np.random.default_rng(7).uniform(0.0, case.t[-1], 300)
    R, w = ck_attitude(files.ck, t)
    ref = solve(case.replace(t=np.sort(t)))
    order = np.argsort(t)
    err_att = rotation_angle_between(R[order], ref.R_NB).max()
    err_w = np.abs(w[order] - ref.omega).max()
    assert err_att <= files.interpolation_error["attitude"] * 1.001 + 1e-15 <= tol
    assert err_w <= files.interpolation_error["omega"] * 1.001 + 1e-15
    assert files.interpolation_error["omega"] <= tol * np.linalg.norm(ref.omega, axis=1).max()
    # the comment area names the companion kernels and the solution
    text = "\n".join(d.meta["comments"])
    assert files.sclk.name in text and files.fk.name in text and ref.solution.split(" ->")[0] in text


def test_sclk_maps_t_to_et_without_a_leap_second_kernel(tmp_path):
    files = write_ck(tmp_path / "x.bc", example("romano-sphere").replace(t=np.linspace(0, 50.0, 3)), tol=1e-6)
    sp.furnsh(str(files.sclk))
    sp.furnsh(str(files.fk))
    sp.furnsh(str(files.ck))
    t = np.array([0.0, 0.5, 17.25, 50.0])
    et = np.array([sp.sct2e(files.spacecraft, x * TICKS_PER_SECOND) for x in t])
    # SPICE's own TAI -> TDB (unitim), with the constants NAIF's leap-second kernels put in the pool
    sp.pdpool("DELTET/DELTA_T_A", [DELTET["DELTA_T_A"]])
    sp.pdpool("DELTET/K", [DELTET["K"]])
    sp.pdpool("DELTET/EB", [DELTET["EB"]])
    sp.pdpool("DELTET/M", [DELTET["M0"], DELTET["M1"]])
    tai = np.array([sp.unitim(e, "TDB", "TAI") for e in et])  # TAI seconds past 2000-01-01T12:00:00 TAI
    assert np.abs(tai - t).max() <= 1e-9  # the default epoch is 2000-01-01T12:00:00 TAI
    # the body frame through the frame kernel, by ET (no LSK): the same attitude
    ref = solve(example("romano-sphere").replace(t=t))
    for k in range(t.size):
        M = np.array(sp.pxform("J2000", files.frame, float(et[k])))
        bound = 1e-12 if t[k] in files.t else files.interpolation_error["attitude"] * 1.001
        assert rotation_angle_between(M.T, ref.R_NB[k]) <= bound


def test_bad_inputs_are_one_line_errors(tmp_path):
    case = example("romano-theorem2").replace(t=np.linspace(0.0, 20.0, 5))
    with pytest.raises(CaseError, match=r"^--ck-tol: must be a finite number > 0"):
        write_ck(tmp_path / "a.bc", case, tol=0.0)
    with pytest.raises(CaseError, match=r"^CK span: 30 s is outside the solved span 0 \.\. 20 s"):
        write_ck(tmp_path / "a.bc", case, stop=30.0)
    with pytest.raises(CaseError, match=r"^--ck-tol: 1e-15 rad .* needs about .* CK records"):
        write_ck(tmp_path / "a.bc", case, tol=1e-15)
    with pytest.raises(CaseError, match=r"^epoch: not an ISO epoch"):
        write_ck(tmp_path / "a.bc", case, epoch="tomorrow")
    files = write_ck(tmp_path / "a.bc", case, tol=1e-6)
    with pytest.raises(CaseError, match=r"^t: 25 s is outside the CK's coverage \(0 \.\. 20 s\)"):
        ck_attitude(files.ck, [1.0, 25.0])
    (tmp_path / "b.bc").write_text("not a kernel")
    with pytest.raises(CaseError, match="not a SPICE DAF file"):
        read_ck(tmp_path / "b.bc")


def test_cli_writes_the_three_kernels(tmp_path, capsys):
    src = tmp_path / "c.toml"
    src.write_text(EXACT_TIMELINE)
    assert main(["solve", str(src), "-o", str(tmp_path / "c.bc"), "--ck-tol", "1e-7"]) == 0
    err = capsys.readouterr().err
    assert "c.tsc" in err and "c.tf" in err and "records" in err
    assert read_ck(tmp_path / "c.bc").t[-1] == 120.0
    # rigidspin score reads the CK's records back against the case's exact solution
    capsys.readouterr()
    assert main(["score", str(tmp_path / "c.bc"), "--case", str(src)]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.strip().startswith("attitude error"))
    assert float(line.split()[2]) <= 1e-12
    assert main(["solve", str(src), "-o", str(tmp_path / "c.json"), "--ck-tol", "1e-7"]) == 2
    assert "--ck-tol: applies to -o FILE.bc" in capsys.readouterr().err
    # your own spacecraft id and frame name
    assert main(["solve", str(src), "-o", str(tmp_path / "d.bc"), "--ck-tol", "1e-7", "--ck-spacecraft", "-77",
                 "--ck-frame", "MY_BODY"]) == 0
    assert "FRAME_MY_BODY" in (tmp_path / "d.tf").read_text()
    assert "SCLK_DATA_TYPE_77" in (tmp_path / "d.tsc").read_text()
    sp.furnsh(str(tmp_path / "d.tsc"))
    sp.furnsh(str(tmp_path / "d.tf"))
    sp.furnsh(str(tmp_path / "d.bc"))
    assert np.array(sp.pxform("J2000", "MY_BODY", sp.sct2e(-77, 30.0 * TICKS_PER_SECOND))).shape == (3, 3)
    assert main(["solve", str(src), "-o", str(tmp_path / "e.bc"), "--ck-frame", "my body"]) == 2
    assert "--ck-frame: a SPICE frame name" in capsys.readouterr().err
