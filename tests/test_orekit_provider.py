"""Optional: rigidspin as an Orekit AttitudeProvider inside a real propagator, and Orekit's own AEM writer.

Skipped unless orekit-jpype and a Java runtime are installed (the Orekit data folder as in test_orekit_aem).
The provider is held to rigidspin.solve at the same dates (same published solution: <= 1e-12 rad), and the
AEM Orekit writes from the propagated SpacecraftStates is read back by rigidspin's reader to 1e-12 rad.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import _orekit  # noqa: E402
from _random_cases import exact_timeline
from rigidspin import CaseError, example, solve
from rigidspin.formats import read_aem
from rigidspin.rotations import rotation_angle_between

_orekit.require(module=True)


@pytest.fixture(scope="module")
def jvm():
    _orekit.require()


def _epoch():
    from org.orekit.time import AbsoluteDate, TimeScalesFactory

    return AbsoluteDate(2026, 12, 23, 6, 30, 0.0, TimeScalesFactory.getTAI())


def _orbit(epoch):
    from org.orekit.frames import FramesFactory
    from org.orekit.orbits import KeplerianOrbit, PositionAngleType
    from org.orekit.utils import Constants

    return KeplerianOrbit(7.0e6, 0.001, 0.9, 0.1, 0.2, 0.3, PositionAngleType.MEAN, FramesFactory.getEME2000(),
                          epoch, Constants.EIGEN5C_EARTH_MU)


def _matrices(attitudes):
    return np.array([[list(r) for r in a.getRotation().getMatrix()] for a in attitudes])


# a spin-up of an axisymmetric body (Romano Theorem 3, exact), and a timeline of exact phases (spin-up
# Theorem 2, a torque-free Euler-Poinsot coast of the same body, a despin: _random_cases.EXACT_TIMELINE)


@pytest.mark.parametrize("which", ["romano-theorem3", "timeline"])
def test_keplerian_propagation_carries_the_closed_form(jvm, which, tmp_path):
    from org.orekit.frames import FramesFactory
    from org.orekit.propagation.analytical import KeplerianPropagator

    from rigidspin.orekit import attitude_provider

    case = exact_timeline() if which == "timeline" else example(which)
    epoch = _epoch()
    provider = attitude_provider(case, epoch, "EME2000")
    assert all(m == "exact" for _, _, m, _ in provider.core.ephemeris.phases)
    prop = KeplerianPropagator(_orbit(epoch), provider)
    rng = np.random.default_rng(25)
    t = np.sort(np.concatenate([rng.uniform(0, case.t[-1], 30), [0.0, case.t[-1]]]))
    if which == "timeline":
        t = np.sort(np.concatenate([t, case.boundaries[1:-1]]))
    states = [prop.propagate(epoch.shiftedBy(float(x))) for x in t]
    assert [s.getDate().durationFrom(epoch) for s in states] == pytest.approx(t, abs=1e-12)
    ref = solve(case.replace(t=t))
    R_BN = _matrices([s.getAttitude() for s in states])
    assert rotation_angle_between(np.swapaxes(R_BN, 1, 2), ref.R_NB).max() <= 1e-12
    spin = np.array([list(s.getAttitude().getSpin().toArray()) for s in states])
    assert np.abs(spin - ref.omega).max() <= 1e-12 * np.abs(ref.omega).max()
    # the spin acceleration: Euler's equation at the state, checked against a central difference of omega
    acc = np.array([list(s.getAttitude().getRotationAcceleration().toArray()) for s in states])
    h = 1e-3
    inside = (t > h) & (t < case.t[-1] - h)
    if which == "timeline":
        inside &= np.all(np.abs(t[:, None] - case.boundaries[None, 1:-1]) > h, axis=1)  # the torque steps there
    fd = (solve(case.replace(t=t[inside] + h)).omega - solve(case.replace(t=t[inside] - h)).omega) / (2 * h)
    assert np.abs(acc[inside] - fd).max() <= 1e-6 * np.abs(fd).max() + 1e-12

    # another frame: the same attitude seen from GCRF (Orekit's transform)
    gcrf = FramesFactory.getGCRF()
    a = provider.getAttitude(_orbit(epoch), epoch.shiftedBy(float(t[5])), gcrf)
    assert a.getReferenceFrame().getName() == "GCRF"
    back = a.withReferenceFrame(FramesFactory.getEME2000())
    assert rotation_angle_between(_matrices([back])[0].T, ref.R_NB[5]) <= 1e-12
    assert provider.core.hits > 0  # the propagator asks a date more than once

    # Orekit's own AEM writer, fed by a propagation with this provider, read back by rigidspin
    path = _write_aem_with_orekit(case, provider, epoch, tmp_path / "orekit.aem", step=case.t[-1] / 40)
    got = read_aem(path, t0="2026-12-23T06:30:00")
    ref2 = solve(case.replace(t=got.t))
    assert got.t.size == 41 and got.t[-1] == pytest.approx(case.t[-1], abs=1e-9)
    assert rotation_angle_between(got.R_NB, ref2.R_NB).max() <= 1e-12
    assert np.abs(got.omega - ref2.omega).max() <= 1e-12 * np.abs(ref2.omega).max()


def _write_aem_with_orekit(case, provider, epoch, path: Path, step: float) -> Path:
    """A StreamingAemWriter (Orekit's CCSDS AEM writer) as the fixed-step handler of a Keplerian propagation."""
    from java.io import FileWriter
    from org.orekit.data import DataContext
    from org.orekit.files.ccsds.definitions import FrameFacade, TimeSystem
    from org.orekit.files.ccsds.ndm import WriterBuilder
    from org.orekit.files.ccsds.ndm.adm import AdmHeader, AttitudeType
    from org.orekit.files.ccsds.ndm.adm.aem import AemMetadata, StreamingAemWriter
    from org.orekit.files.ccsds.utils.generation import KvnGenerator
    from org.orekit.frames import FramesFactory
    from org.orekit.propagation.analytical import KeplerianPropagator
    from org.orekit.utils import IERSConventions

    header = AdmHeader()
    header.setFormatVersion(2.0)
    header.setOriginator("rigidspin test")
    header.setCreationDate(epoch)
    meta = AemMetadata(1)
    meta.setObjectName("RIGIDSPIN")
    meta.setObjectID("RIGIDSPIN")
    meta.setTimeSystem(TimeSystem.TAI)
    meta.getEndpoints().setFrameA(FrameFacade.map(FramesFactory.getEME2000()))
    body = FrameFacade.parse("SC_BODY_1", IERSConventions.IERS_2010, True, DataContext.getDefault(), False, False, True)
    meta.getEndpoints().setFrameB(body)
    meta.getEndpoints().setA2b(True)
    meta.setAttitudeType(AttitudeType.QUATERNION_ANGVEL)
    meta.setAngvelFrame(body)
    meta.setIsFirst(False)
    meta.setStartTime(epoch)
    meta.setStopTime(epoch.shiftedBy(float(case.t[-1])))
    out = FileWriter(str(path))
    gen = KvnGenerator(out, 25, str(path), 86400.0, 60)
    writer = StreamingAemWriter(gen, WriterBuilder().buildAemWriter(), header, meta)
    # Orekit 13.1's AemMetadata.copy (called by this constructor) drops ANGVEL_FRAME, and writing the
    # QUATERNION/ANGVEL metadata then fails on it (NullPointerException): set it again on the writer's copy
    field = writer.getClass().getDeclaredField("metadata")
    field.setAccessible(True)
    if field.get(writer).getFrameAngvelFrame() is None:
        field.get(writer).setAngvelFrame(body)
    prop = KeplerianPropagator(_orbit(epoch), provider)
    prop.setStepHandler(float(step), writer.newSegment())
    prop.propagate(epoch.shiftedBy(float(case.t[-1])))
    writer.close()
    out.close()
    return path


def test_bad_inputs_are_one_line_errors(jvm):
    from java.lang import IllegalArgumentException, UnsupportedOperationException
    from org.hipparchus.util import Binary64Field
    from org.orekit.frames import FramesFactory
    from org.orekit.time import FieldAbsoluteDate
    from org.orekit.utils import IERSConventions

    from rigidspin.orekit import attitude_provider

    case = example("romano-theorem2")
    with pytest.raises(CaseError, match=r"^epoch: 'yesterday' is not a date Orekit reads"):
        attitude_provider(case, "yesterday", "EME2000")
    with pytest.raises(CaseError, match=r"^frame: 'ITRF93' is not an inertial frame"):
        attitude_provider(case, _epoch(), "ITRF93")
    with pytest.raises(CaseError, match=r"^frame: .*ITRF.* is not \(pseudo-\)inertial"):
        attitude_provider(case, _epoch(), FramesFactory.getITRF(IERSConventions.IERS_2010, True))
    with pytest.raises(CaseError, match=r"^epoch: expected an Orekit AbsoluteDate"):
        attitude_provider(case, 0.0, "EME2000")
    p = attitude_provider(case, "2026-12-23T06:30:00", "GCRF")
    orbit = _orbit(_epoch())
    for dt in (-1.0, float(case.t[-1]) + 1.0):
        with pytest.raises(IllegalArgumentException, match="outside the solved span"):
            p.getAttitude(orbit, _epoch().shiftedBy(dt), FramesFactory.getGCRF())
    field_date = FieldAbsoluteDate(Binary64Field.getInstance(), _epoch())
    with pytest.raises(UnsupportedOperationException, match="field .* variant is not supported"):
        p.getAttitude(None, field_date, FramesFactory.getGCRF())


def test_prefetch_serves_a_grid_from_one_evaluation(jvm):
    from org.orekit.frames import FramesFactory

    from rigidspin.orekit import attitude_provider

    case = example("romano-sphere")
    epoch = _epoch()
    p = attitude_provider(case, epoch, "EME2000")
    t = np.linspace(0.0, case.t[-1], 50)
    assert p.core.prefetch([epoch.shiftedBy(float(x)) for x in t]) == 50
    eme = FramesFactory.getEME2000()
    R_BN = _matrices([p.getAttitude(None, epoch.shiftedBy(float(x)), eme) for x in t])
    assert p.core.misses == 0 and p.core.hits == 50
    assert rotation_angle_between(np.swapaxes(R_BN, 1, 2), solve(case.replace(t=t)).R_NB).max() <= 1e-12



def test_numerical_propagator_with_the_provider(jvm):
    """A NumericalPropagator (DormandPrince853, Earth point mass) carrying the provider: its states' attitudes at
    the dates propagated to are rigidspin.solve's at those dates."""
    from org.hipparchus.ode.nonstiff import DormandPrince853Integrator
    from org.orekit.orbits import OrbitType
    from org.orekit.propagation import SpacecraftState
    from org.orekit.propagation.numerical import NumericalPropagator

    from rigidspin.orekit import attitude_provider

    case = example("romano-theorem2")
    epoch = _epoch()
    provider = attitude_provider(case, epoch, "EME2000")
    orbit = _orbit(epoch)
    prop = NumericalPropagator(DormandPrince853Integrator(1e-3, 60.0, 1e-6, 1e-9))
    prop.setOrbitType(OrbitType.CARTESIAN)
    prop.setAttitudeProvider(provider)
    prop.setInitialState(SpacecraftState(orbit, provider.getAttitude(orbit, epoch, orbit.getFrame())))
    t = np.linspace(0.0, case.t[-1], 17)
    states = [prop.propagate(epoch.shiftedBy(float(x))) for x in t]
    R_BN = _matrices([s.getAttitude() for s in states])
    ref = solve(case.replace(t=t))
    assert rotation_angle_between(np.swapaxes(R_BN, 1, 2), ref.R_NB).max() <= 1e-12
    assert abs(states[-1].getDate().durationFrom(epoch) - case.t[-1]) <= 1e-9
