"""Seeded random sweeps of the adapters (make sweep): the ephemeris, the SPICE CK, the CCSDS ACM and the Orekit
provider over random timelines of every body family and random single-phase spin-ups, each against an
independent reference (the solve, DOP853 segment by segment, SPICE's and Orekit's own readers).

The fast representatives are in test_ephemeris.py, test_ck.py, test_adm.py and test_orekit_provider.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from _random_cases import spinup_case
from rigidspin import CaseError, solve
from rigidspin.ephemeris import ephemeris
from rigidspin.rotations import rotation_angle_between
from rigidspin.timeline import numerical_timeline
from test_timeline import _random_timeline

pytestmark = pytest.mark.slow


def _cases(seed: int, n: int):
    rng = np.random.default_rng(seed)
    for i in range(n):
        if i % 4 == 3:
            yield spinup_case(rng, T=float(rng.choice([5.0, 30.0])), force=bool(i % 8 == 7))
        else:
            yield _random_timeline(rng, ("sphere", "axisymmetric", "asymmetric")[i % 3], int(rng.integers(2, 5)))


def test_sweep_ephemeris_is_one_function_of_time_within_the_stated_error():
    rng = np.random.default_rng(251)
    checked = 0
    for case in _cases(2512, 60):
        try:
            e = ephemeris(case)
        except CaseError:
            continue
        t = rng.uniform(0.0, e.span, 25)
        a = e.at(t)
        b = e.at(np.concatenate([t[::-1], rng.uniform(0.0, e.span, 5)]))
        assert np.array_equal(a.R_NB, b.R_NB[:25][::-1]) and np.array_equal(a.omega, b.omega[:25][::-1])
        ts = np.sort(t)
        s = e.at(ts)
        tr = solve(case.replace(t=ts))
        bound = tr.error_bound.get("attitude", np.zeros(ts.size))
        assert np.all(rotation_angle_between(s.R_NB, tr.R_NB) <= bound + 1e-12), case.name
        ref = numerical_timeline(case.replace(t=ts), 1e-13) if case.segments else solve(case.replace(t=ts),
                                                                                          "numerical")
        assert np.all(rotation_angle_between(s.R_NB, ref.R_NB) <= bound + 1e-9), case.name
        checked += 1
    assert checked >= 50


def test_sweep_ck_within_the_stated_interpolation_error(tmp_path):
    sp = pytest.importorskip("spiceypy")
    from rigidspin.formats.ck import ck_attitude, read_ck, write_ck

    rng = np.random.default_rng(252)
    checked = 0
    for k, case in enumerate(_cases(2522, 16)):
        tol = float(10 ** rng.uniform(-9, -5))
        sp.kclear()
        try:
            files = write_ck(tmp_path / f"c{k}.bc", case, tol=tol, max_records=400_000)
        except CaseError as exc:  # too many records for this tolerance: refused with a message, never wrong
            assert "CK records" in str(exc)
            continue
        e = ephemeris(case)
        d = read_ck(files.ck)
        s = e.at(d.t)
        assert rotation_angle_between(d.R_NB, s.R_NB).max() <= 1e-12
        t = rng.uniform(0.0, e.span, 120)
        R, w = ck_attitude(files.ck, t)
        s = e.at(t)
        assert rotation_angle_between(R, s.R_NB).max() <= files.interpolation_error["attitude"] * 1.01 + 1e-15 <= tol
        assert np.linalg.norm(w - s.omega, axis=1).max() <= files.interpolation_error["omega"] * 1.01 + 1e-15
        checked += 1
    assert checked >= 10


def test_sweep_acm_read_by_orekit_and_ccsds_ndm(tmp_path):
    import _orekit

    _orekit.require()
    from org.orekit.data import DataSource
    from org.orekit.files.ccsds.ndm import ParserBuilder

    from rigidspin.formats.adm import read_acm, write_acm

    parser = ParserBuilder().buildAcmParser()
    ndm = pytest.importorskip("ccsds_ndm")
    for k, case in enumerate(_cases(2532, 24)):
        tr = solve(case)
        p = write_acm(tmp_path / f"a{k}.acm", tr, case)
        assert rotation_angle_between(read_acm(p).R_NB, tr.R_NB).max() <= 4e-15
        acm = parser.parseMessage(DataSource(str(p)))
        states = [s for b in acm.getData().getAttitudeBlocks() for s in b.getAttitudeStates()]
        R_BN = np.array([[list(r) for r in s.toAngular(None).getRotation().getMatrix()] for s in states])
        assert len(states) == np.unique(tr.t).size
        first = np.unique(tr.t, return_index=True)[1]  # (a repeated output time is written once)
        # (a quaternion of 17 digits turned into a matrix on each side: a few ulps)
        assert rotation_angle_between(np.swapaxes(R_BN, 1, 2), tr.R_NB[first]).max() <= 4e-15
        if hasattr(ndm, "Acm"):
            lines = np.array([r for b in ndm.from_file(str(p)).segment.data.att for r in b.att_lines])
            assert lines.shape == (len(states), 8)


def test_sweep_orekit_provider_against_solve():
    import _orekit

    _orekit.require()
    from org.orekit.frames import FramesFactory
    from org.orekit.time import AbsoluteDate, TimeScalesFactory

    from rigidspin.orekit import attitude_provider

    epoch = AbsoluteDate(2026, 12, 23, 6, 30, 0.0, TimeScalesFactory.getTAI())
    eme = FramesFactory.getEME2000()
    rng = np.random.default_rng(254)
    for case in _cases(2542, 16):
        p = attitude_provider(case, epoch, "EME2000")
        t = np.sort(rng.uniform(0.0, p.core.ephemeris.span, 20))
        R_BN = np.array([[list(r) for r in p.getAttitude(None, epoch.shiftedBy(float(x)), eme).getRotation()
                          .getMatrix()] for x in t])
        s = p.core.ephemeris.at(t)
        assert rotation_angle_between(np.swapaxes(R_BN, 1, 2), s.R_NB).max() <= 1e-15
