"""Optional: Orekit's own AEM parser reads rigidspin's AEM back with the same attitudes (1e-15 rad).

Skipped unless orekit-jpype (PyPI) and a Java runtime are installed; uses the leap-second table in
tests/data/orekit-data (or $OREKIT_DATA). Orekit's rotation of an A2B attitude with A = EME2000,
B = SC_BODY_1 is the frame transform N -> B, i.e. R_BN = R_NB^T; its rotation rate is omega in body
components (rad/s).
"""

from __future__ import annotations

import numpy as np
import pytest

import _orekit  # noqa: E402
from rigidspin import reference
from rigidspin.formats import write_trajectory
from rigidspin.rotations import rotation_angle_between

_orekit.require(module=True)


@pytest.fixture(scope="module")
def jvm():
    _orekit.require()


@pytest.mark.parametrize("pid", ["RS-SPHERE-OBLIQUE", "RS-THM3-PROLATE", "RS-THM5-OBLATE-LONG"])
def test_orekit_reads_the_same_attitudes(jvm, tmp_path, pid):
    from org.orekit.data import DataSource
    from org.orekit.files.ccsds.ndm import ParserBuilder
    from org.orekit.time import AbsoluteDate, TimeScalesFactory

    p = reference.problem(pid)
    tr = p.exact(p.case.t[:: max(1, len(p.case.t) // 500)])
    path = write_trajectory(tmp_path / "r.aem", tr, meta=p.metadata())
    aem = ParserBuilder().buildAemParser().parseMessage(DataSource(str(path)))
    coords = list(aem.getSegments().get(0).getData().getAngularCoordinates())
    t0 = AbsoluteDate(2000, 1, 1, 12, 0, 0.0, TimeScalesFactory.getTAI())
    t = np.array([c.getDate().durationFrom(t0) for c in coords])
    R_BN = np.array([[list(r) for r in c.getRotation().getMatrix()] for c in coords])
    w = np.array([list(c.getRotationRate().toArray()) for c in coords])
    assert len(coords) == len(tr)
    assert np.abs(t - tr.t).max() <= 1e-15 * max(1.0, tr.t[-1])
    assert rotation_angle_between(np.swapaxes(R_BN, 1, 2), tr.R_NB).max() <= 1e-15
    assert np.abs(w - tr.omega).max() <= 1e-15 * np.linalg.norm(tr.omega, axis=1).max()
