"""CCSDS APM and ACM export: read back by rigidspin, and parsed by Orekit's own APM / ACM parsers (optional).

The covariance block of a dispersion is checked against the variances computed here from the samples
(scipy's rotation vectors of R_nominal^T R_sample). The independent Python reader is ccsds-ndm-py (a Rust NDM
parser, in the test extra); the pure-Python ccsds-ndm (3.1) reads no ADM v2 KVN (its tokenizer knows no
*_START block markers) and would be skipped.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import _orekit  # noqa: E402
from rigidspin import CaseError, example, solve, solve_dispersion
from rigidspin.case import Case
from rigidspin.cli import main
from rigidspin.formats.adm import acm_text, read_acm, read_apm, write_acm, write_apm
from rigidspin.rotations import rotation_angle_between


@pytest.fixture(scope="module")
def orekit():
    _orekit.require()
    from org.orekit.files.ccsds.ndm import ParserBuilder

    return ParserBuilder()


def _t0():
    from org.orekit.time import AbsoluteDate, TimeScalesFactory

    return AbsoluteDate(2000, 1, 1, 12, 0, 0.0, TimeScalesFactory.getTAI())


def test_apm_of_a_timeline_final_state(tmp_path, orekit):
    from org.orekit.data import DataSource

    case = example("galileo-timeline")
    tr = solve(case)
    p = write_apm(tmp_path / "g.apm", tr, case)
    back = read_apm(p)
    assert back.t == tr.t[-1]
    assert rotation_angle_between(back.R_NB, tr.R_NB[-1]) <= 1e-15
    assert np.abs(back.omega - tr.omega[-1]).max() <= 1e-15 * np.abs(tr.omega[-1]).max()
    assert np.array_equal(np.diag(back.inertia), case.inertia)
    torqued = [k for k, sg in enumerate(case.segments) if sg.torque_body is not None]
    assert len(back.maneuvers) == len(torqued) and back.maneuvers[0]["torque"] == pytest.approx(
        case.segments[torqued[0]].torque_body, rel=1e-15)
    apm = orekit.buildApmParser().parseMessage(DataSource(str(p)))
    d = apm.getSegments().get(0).getData()
    assert apm.getSegments().get(0).getData().getEpoch().durationFrom(_t0()) == pytest.approx(tr.t[-1], abs=1e-9)
    from org.hipparchus.geometry.euclidean.threed import Rotation as JRotation

    q = d.getQuaternionBlock().getQuaternion()
    R_BN = np.array([list(r) for r in JRotation(q.getQ0(), q.getQ1(), q.getQ2(), q.getQ3(), False).getMatrix()])
    assert rotation_angle_between(R_BN.T, tr.R_NB[-1]) <= 1e-15
    av = d.getAngularVelocityBlock()
    assert [av.getAngVelX(), av.getAngVelY(), av.getAngVelZ()] == pytest.approx(tr.omega[-1], rel=1e-14)
    assert np.array([list(r) for r in d.getInertiaBlock().getInertiaMatrix().getData()]) == pytest.approx(
        np.diag(case.inertia))
    assert d.getNbManeuvers() == len(torqued)
    m = d.getManeuver(0)
    assert list(m.getTorque().toArray()) == pytest.approx(case.segments[torqued[0]].torque_body, rel=1e-15)
    assert m.getDuration() == case.segments[torqued[0]].duration


def test_acm_of_a_timeline(tmp_path, orekit):
    from org.orekit.data import DataSource

    case = example("asymmetric-spinup-coast-despin")
    tr = solve(case)
    p = write_acm(tmp_path / "a.acm", tr, case)
    back = read_acm(p)
    assert np.array_equal(back.t, tr.t)
    assert rotation_angle_between(back.R_NB, tr.R_NB).max() <= 1e-15
    assert np.abs(back.omega - tr.omega).max() <= 1e-15 * np.abs(tr.omega).max()
    assert np.array_equal(np.diag(back.meta["inertia"]), case.inertia)
    acm = orekit.buildAcmParser().parseMessage(DataSource(str(p)))
    blocks = list(acm.getData().getAttitudeBlocks())
    assert len(blocks) == len(case.segments)  # one ATT block per segment
    states = [s for b in blocks for s in b.getAttitudeStates()]
    assert len(states) == tr.t.size
    t = np.array([s.getDate().durationFrom(_t0()) for s in states])
    assert np.abs(t - tr.t).max() <= 1e-9
    R_BN = np.array([[list(r) for r in s.toAngular(None).getRotation().getMatrix()] for s in states])
    assert rotation_angle_between(np.swapaxes(R_BN, 1, 2), tr.R_NB).max() <= 1e-15
    w = np.array([list(s.toAngular(None).getRotationRate().toArray()) for s in states])
    assert np.abs(w - tr.omega).max() <= 1e-14 * np.abs(tr.omega).max()
    assert len(list(acm.getData().getManeuverBlocks())) == sum(sg.torque_body is not None for sg in case.segments)
    inertia = acm.getData().getPhysicBlock().getInertiaMatrix()
    assert np.array([list(r) for r in inertia.getData()]) == pytest.approx(np.diag(case.inertia))


def test_acm_covariance_of_a_dispersion(tmp_path, orekit):
    from org.orekit.data import DataSource

    case = example("galileo-spinup").replace(t=np.linspace(0.0, 60.0, 7))
    vary = {"omega0": {"sigma": [1e-3, 1e-3, 1e-3]}, "torque": {"sigma": [0.5, 0.5, 2.0]}}
    res = solve_dispersion(case, vary, 40, 11)
    nominal = solve(case)
    p = write_acm(tmp_path / "d.acm", nominal, case, dispersion=res)
    back = read_acm(p)
    # the variances, computed here from the samples
    rel = np.einsum("nji,knjl->knil", nominal.R_NB, res.R_NB)
    dth = Rotation.from_matrix(rel.reshape(-1, 3, 3)).as_rotvec().reshape(40, 7, 3)
    dw = res.omega - nominal.omega[None]
    want = np.concatenate([dth.var(axis=0, ddof=1), dw.var(axis=0, ddof=1)], axis=1)
    assert np.array_equal(back.meta["cov_t"], case.t)
    assert back.meta["cov"] == pytest.approx(want, rel=1e-12, abs=1e-30)
    acm = orekit.buildAcmParser().parseMessage(DataSource(str(p)))
    cov = list(acm.getData().getCovarianceBlocks())[0].getCovariances()
    diag = np.array([[c.getMatrix().getEntry(i, i) for i in range(6)] for c in cov])
    assert diag == pytest.approx(want, rel=1e-12, abs=1e-30)  # Orekit: rad^2 and (rad/s)^2
    assert "cross-correlations are not carried" in p.read_text()


def test_cli_writes_apm_and_acm(tmp_path, capsys):
    assert main(["solve", "romano-theorem3", "-o", str(tmp_path / "r.apm"), "--epoch", "2026-12-23T00:00:00"]) == 0
    apm = read_apm(tmp_path / "r.apm", t0="2026-12-23T00:00:00")
    ref = solve(example("romano-theorem3"))
    assert apm.t == ref.t[-1] and rotation_angle_between(apm.R_NB, ref.R_NB[-1]) <= 1e-15
    assert main(["solve", "romano-theorem3", "-o", str(tmp_path / "r.acm")]) == 0
    assert rotation_angle_between(read_acm(tmp_path / "r.acm").R_NB, ref.R_NB).max() <= 1e-15
    spec = tmp_path / "d.toml"
    spec.write_text('samples = 20\nseed = 3\n[vary]\nomega0 = { sigma = [1e-3, 1e-3, 1e-3] }\n')
    case = tmp_path / "c.toml"
    case.write_text(example("galileo-spinup").replace(t=np.linspace(0.0, 30.0, 4)).to_toml())
    assert main(["disperse", str(case), "--dispersion", str(spec), "-o", str(tmp_path / "d.acm"), "--quiet"]) == 0
    got = read_acm(tmp_path / "d.acm")
    assert got.meta["cov"].shape == (4, 6) and np.all(got.meta["cov"][1:] > 0)
    capsys.readouterr()
    assert main(["disperse", str(case), "--dispersion", str(spec), "-o", str(tmp_path / "e.acm"), "--final"]) == 2
    assert "--final: -o e.acm holds the attitude history" in capsys.readouterr().err


def test_bad_inputs(tmp_path):
    case = example("romano-theorem2")
    tr = solve(case)
    from dataclasses import replace

    bad = replace(tr, omega=np.where(np.arange(tr.t.size)[:, None] == 3, np.nan, tr.omega))
    with pytest.raises(CaseError, match=r"^-o \.apm/\.acm: the result's omega is not finite"):
        write_apm(tmp_path / "x.apm", bad, case)
    with pytest.raises(CaseError, match=r"^epoch: "):
        acm_text(tr, case, epoch="noon")
    (tmp_path / "y.acm").write_text("CCSDS_AEM_VERS = 2.0\n")
    with pytest.raises(CaseError, match="not an ACM"):
        read_acm(tmp_path / "y.acm")
    timeline = Case.from_dict(tomllib.loads(example("galileo-timeline").to_toml()))
    res = solve_dispersion(timeline.replace(t=timeline.t[-1:]), {"omega0": {"sigma": [1e-3, 1e-3, 1e-3]}}, 4, 1)
    with pytest.raises(CaseError, match="must be solved on the case's output times"):
        write_acm(tmp_path / "z.acm", solve(timeline), timeline, dispersion=res)


@pytest.fixture(scope="module")
def ndm():
    """ccsds-ndm-py (a Rust CCSDS NDM parser; module ``ccsds_ndm``): the independent Python reader."""
    m = pytest.importorskip("ccsds_ndm")
    if not hasattr(m, "Acm"):
        pytest.skip("ccsds_ndm here is another package (ccsds-ndm), which reads no ADM v2 KVN")
    return m


def test_an_independent_reader_parses_apm_acm_aem(tmp_path, ndm):
    from rigidspin.formats import write_trajectory

    case = example("galileo-timeline")
    tr = solve(case)
    apm = ndm.from_file(str(write_apm(tmp_path / "g.apm", tr, case))).segment.data
    q = apm.quaternion_state[0]
    want_q = rigidspin_quaternion(tr)[-1]
    assert [q.q1, q.q2, q.q3, q.qc] == pytest.approx(want_q, abs=1e-15)
    av = apm.angular_velocity[0] if isinstance(apm.angular_velocity, list) else apm.angular_velocity
    assert np.radians([av.angvel_x, av.angvel_y, av.angvel_z]) == pytest.approx(tr.omega[-1], rel=1e-14)
    acm = ndm.from_file(str(write_acm(tmp_path / "g.acm", tr, case))).segment.data
    lines = np.array([row for block in acm.att for row in block.att_lines])
    assert len(acm.att) == len(case.segments) and np.array_equal(lines[:, 0], tr.t)
    assert np.abs(lines[:, 1:5] - rigidspin_quaternion(tr)).max() <= 1e-15
    assert np.abs(np.radians(lines[:, 5:]) - tr.omega).max() <= 1e-14 * np.abs(tr.omega).max()
    assert len(acm.man) == sum(sg.torque_body is not None for sg in case.segments)
    aem = ndm.from_file(str(write_trajectory(tmp_path / "g.aem", tr)))
    assert len(aem.segments) == 1
    # the dispersion's covariance lines
    short = example("galileo-spinup").replace(t=np.linspace(0.0, 60.0, 7))
    res = solve_dispersion(short, {"omega0": {"sigma": [1e-3, 1e-3, 1e-3]}}, 20, 5)
    nominal = solve(short)
    cov = np.array(ndm.from_file(str(write_acm(tmp_path / "d.acm", nominal, short, dispersion=res)))
                   .segment.data.cov[0].cov_lines)
    assert np.array_equal(cov[:, 0], short.t)
    assert np.radians(np.radians(cov[:, 1:])) == pytest.approx(read_acm(tmp_path / "d.acm").meta["cov"], rel=1e-15)


def rigidspin_quaternion(tr):
    from rigidspin.rotations import continuous_quaternions

    return continuous_quaternions(tr.R_NB)


def test_acm_blocks_name_their_segments_when_one_has_no_output_time(tmp_path):
    case = example("galileo-timeline")
    b = case.boundaries
    case = case.replace(t=np.concatenate([np.linspace(0.0, b[1], 5), np.linspace(b[2] + 1.0, b[3], 4)]))
    tr = solve(case)
    text = write_acm(tmp_path / "g.acm", tr, case).read_text()
    blocks = text.split("ATT_START\n")[1:]
    assert len(blocks) == 2  # the coast has no output time, and no ATT block
    assert blocks[0].startswith("COMMENT spin-up: ") and blocks[1].startswith("COMMENT burn: ")
    assert "ATT_PREV_ID = ATT_1" in blocks[1]
    assert np.array_equal(read_acm(tmp_path / "g.acm").t, case.t)
