"""rigidspin inside Orekit: a case (or timeline) as an Orekit ``AttitudeProvider`` (optional extra ``orekit``).

Orekit's attitude laws are kinematic; a torqued rigid body's attitude is a solution of Euler's equations,
which an ``AttitudeProvider`` cannot integrate. :func:`attitude_provider` hands Orekit the closed form
instead: an object implementing ``org.orekit.attitudes.AttitudeProvider`` (JPype's interface
implementation) whose ``getAttitude(pvProvider, date, frame)`` returns, at that date, the rotation, spin and
spin acceleration of the solved case (:mod:`rigidspin.ephemeris`: the published solution that
:func:`rigidspin.solve` chose for the case's horizon, evaluated at that time), in any frame Orekit can
transform the case's inertial frame to. Give it to a propagator (``KeplerianPropagator(orbit, provider)``,
``NumericalPropagator.setAttitudeProvider``) and every ``SpacecraftState`` carries that attitude.

Conventions. ``epoch`` is the ``AbsoluteDate`` of the case's ``t = 0``; ``frame`` the inertial frame ``N`` the
case's attitude ``R_NB`` is expressed in. Orekit's attitude rotation is the frame transform from the
reference frame to the body, ``R_BN = R_NB^T``; its spin is ``omega`` in body components (rad/s), its
acceleration ``omega_dot`` (rad/s^2, Euler's equation at the solution's state). A date before the epoch or
after the case's last output time (the span ``auto`` assessed its solution for) is refused with a Java
``IllegalArgumentException`` naming the date; nothing is extrapolated.

Cost. Each uncached date costs one evaluation of the closed form (milliseconds through the numpy engine:
docs/speed.md, "Inside Orekit", gives the measured figures); every date asked is cached (``cache`` entries, least
recently used dropped), since Orekit asks the same date several times (a propagation step, its handlers and
event detectors). :meth:`prefetch` evaluates a whole grid of dates in one vectorised call (a fixed-step
propagation's dates: one call instead of one per step).

The field (``CalculusFieldElement``) variant of ``getAttitude`` raises ``UnsupportedOperationException``:
rigidspin evaluates in double precision, and a field date's derivatives would be dropped silently. The
attitude does not depend on the orbit, so a double-precision propagator loses nothing.

Example::

    import orekit_jpype; orekit_jpype.initVM()
    from org.orekit.time import AbsoluteDate, TimeScalesFactory
    from rigidspin import example
    from rigidspin.orekit import attitude_provider
    epoch = AbsoluteDate(2026, 12, 23, 0, 0, 0.0, TimeScalesFactory.getTAI())
    provider = attitude_provider(example("romano-theorem3"), epoch, "EME2000")
    propagator = KeplerianPropagator(orbit, provider)
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from .case import Case, CaseError
from .ephemeris import Ephemeris
from .rotations import quaternion_from_dcm

__all__ = ["attitude_provider", "frame_of", "date_of", "RigidspinAttitudeProvider", "start_jvm"]

#: Inertial frames by name (FramesFactory getters); an Orekit ``Frame`` object may be given instead.
FRAMES = {"EME2000": "getEME2000", "J2000": "getEME2000", "GCRF": "getGCRF", "ICRF": "getICRF"}


def start_jvm() -> None:
    """Start Orekit's JVM if it is not running (orekit_jpype.initVM); CaseError when the extra is missing."""
    try:
        import jpype
        import orekit_jpype
    except ImportError:
        raise CaseError("orekit: needs the optional extra (pip install 'rigidspin[orekit]') and a Java runtime "
                        "(Debian: default-jre-headless)") from None
    if not jpype.isJVMStarted():
        try:
            orekit_jpype.initVM()
        except Exception as exc:  # no JRE, or a broken one
            raise CaseError(f"orekit: cannot start the Java VM ({exc})") from None


def frame_of(frame):
    """An Orekit inertial ``Frame`` from a name (:data:`FRAMES`) or a ``Frame``; CaseError otherwise, and for a
    frame that is not (pseudo-)inertial (the case's attitude is relative to an inertial frame)."""
    from org.orekit.frames import Frame, FramesFactory

    if isinstance(frame, str):
        if frame.upper() not in FRAMES:
            raise CaseError(f"frame: {frame!r} is not an inertial frame rigidspin names; use one of "
                            f"{', '.join(FRAMES)} or pass an Orekit Frame")
        return getattr(FramesFactory, FRAMES[frame.upper()])()
    if not isinstance(frame, Frame):
        raise CaseError(f"frame: expected an Orekit Frame or a name ({', '.join(FRAMES)}), got {type(frame).__name__}")
    if not frame.isPseudoInertial():
        raise CaseError(f"frame: {frame.getName()} is not (pseudo-)inertial: the case's attitude R_NB is relative "
                        "to an inertial frame (EME2000, GCRF, ICRF)")
    return frame


def date_of(epoch):
    """An Orekit ``AbsoluteDate`` from one or an ISO string in TAI (``2026-12-23T00:00:00``); CaseError
    naming ``epoch`` otherwise."""
    from org.orekit.time import AbsoluteDate, TimeScalesFactory

    if isinstance(epoch, AbsoluteDate):
        return epoch
    if isinstance(epoch, str):
        try:
            return AbsoluteDate(epoch, TimeScalesFactory.getTAI())
        except Exception as exc:  # Orekit's IllegalArgumentException / OrekitException
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise CaseError(f"epoch: {epoch!r} is not a date Orekit reads (ISO 8601 in TAI, e.g. "
                            f"2026-12-23T00:00:00): {msg}") from None
    raise CaseError(f"epoch: expected an Orekit AbsoluteDate or an ISO string (TAI), got {type(epoch).__name__}")


class RigidspinAttitudeProvider:
    """The Python side of the provider (:func:`attitude_provider` returns its JPype implementation).

    Attributes
    ----------
    ephemeris : Ephemeris
        The solved case.
    epoch, frame :
        Orekit ``AbsoluteDate`` of t = 0 and the inertial ``Frame`` of the case.
    hits, misses : int
        Cache statistics (dates served from the cache / evaluated).
    """

    def __init__(self, eph: Ephemeris, epoch, frame, cache: int = 4096):
        self.ephemeris = eph
        self.epoch = epoch
        self.frame = frame
        self._cache: OrderedDict[float, tuple] = OrderedDict()
        self._size = int(cache)
        self.hits = 0
        self.misses = 0

    # ------------------------------------------------------------------ evaluation
    def seconds(self, date) -> float:
        return float(date.durationFrom(self.epoch))

    def _java_objects(self, R_NB, w, wd):
        from org.hipparchus.geometry.euclidean.threed import Rotation, Vector3D

        q = quaternion_from_dcm(R_NB)  # scalar-last Hamilton of R_NB = Orekit's N -> B transform (q0 scalar)
        return (Rotation(float(q[3]), float(q[0]), float(q[1]), float(q[2]), False),
                Vector3D(float(w[0]), float(w[1]), float(w[2])), Vector3D(float(wd[0]), float(wd[1]), float(wd[2])))

    def _remember(self, t: float, value: tuple) -> None:
        self._cache[t] = value
        if len(self._cache) > self._size:
            self._cache.popitem(last=False)

    def state(self, t: float) -> tuple:
        """(Rotation, spin, acceleration) Java objects at ``t`` s from the epoch, cached."""
        got = self._cache.get(t)
        if got is not None:
            self.hits += 1
            self._cache.move_to_end(t)
            return got
        self.misses += 1
        s = self.ephemeris.at(t)
        value = self._java_objects(s.R_NB[0], s.omega[0], s.omega_dot[0])
        self._remember(t, value)
        return value

    def prefetch(self, dates) -> int:
        """Evaluate many dates (``AbsoluteDate`` objects or seconds from the epoch) in one vectorised call and
        cache them; returns how many were evaluated."""
        t = np.array([d if isinstance(d, (int, float, np.floating)) else self.seconds(d) for d in dates], float)
        t = np.array([x for x in np.unique(t) if float(x) not in self._cache])
        if t.size == 0:
            return 0
        s = self.ephemeris.at(t)
        for k, x in enumerate(t):
            self._remember(float(x), self._java_objects(s.R_NB[k], s.omega[k], s.omega_dot[k]))
        return int(t.size)

    def attitude(self, date, frame):
        """Orekit ``Attitude`` at ``date`` in ``frame`` (the body of ``getAttitude``)."""
        from java.lang import IllegalArgumentException
        from org.orekit.attitudes import Attitude

        t = self.seconds(date)
        try:
            self.ephemeris.check_times(t, "date")
        except CaseError as exc:
            raise IllegalArgumentException(f"rigidspin attitude provider: {_tai(date)} ({t:.17g} s from the epoch "
                                           f"{_tai(self.epoch)}): {exc}") from None
        rot, spin, acc = self.state(t)
        att = Attitude(date, self.frame, rot, spin, acc)
        return att if frame is None or frame == self.frame else att.withReferenceFrame(frame)


def _tai(date) -> str:
    from org.orekit.time import TimeScalesFactory

    return f"{date.toString(TimeScalesFactory.getTAI())} TAI"


def _unsupported():
    from java.lang import UnsupportedOperationException

    return UnsupportedOperationException(
        "rigidspin attitude provider: the field (CalculusFieldElement) variant is not supported: rigidspin "
        "evaluates in double precision and would drop the field date's derivatives; use a double-precision "
        "propagator (the attitude does not depend on the orbit)")


_CLASS = None


def _implementation():
    """The JPype class implementing AttitudeProvider (defined once the JVM runs)."""
    global _CLASS
    if _CLASS is not None:
        return _CLASS
    from jpype import JImplements, JOverride
    from org.orekit.time import FieldAbsoluteDate

    @JImplements("org.orekit.attitudes.AttitudeProvider")
    class _Provider:
        def __init__(self, core: RigidspinAttitudeProvider):
            self.core = core

        @JOverride
        def getAttitude(self, pv, date, frame):
            if isinstance(date, FieldAbsoluteDate):
                raise _unsupported()
            return self.core.attitude(date, frame)

        @JOverride
        def getAttitudeRotation(self, *args):
            if len(args) == 2:  # (SpacecraftState, parameters)
                state = args[0]
                if not hasattr(state, "getDate") or isinstance(state.getDate(), FieldAbsoluteDate):
                    raise _unsupported()
                return self.core.attitude(state.getDate(), state.getFrame()).getRotation()
            pv, date, frame = args
            if isinstance(date, FieldAbsoluteDate):
                raise _unsupported()
            return self.core.attitude(date, frame).getRotation()

        def __repr__(self) -> str:
            c = self.core
            return (f"<rigidspin AttitudeProvider: case {c.ephemeris.case.name!r}, {c.ephemeris.solution}, "
                    f"t = 0 at {_tai(c.epoch)}, frame {c.frame.getName()}, span {c.ephemeris.span:g} s>")

    _CLASS = _Provider
    return _CLASS


def attitude_provider(case: Case | Ephemeris, epoch, frame="EME2000", *, method: str | None = None,
                      cache: int = 4096):
    """An Orekit ``AttitudeProvider`` of a solved case or timeline (module docstring).

    Parameters
    ----------
    case : Case or Ephemeris
        The maneuver (solved here with ``method``, default the case's), or an already built
        :class:`~rigidspin.ephemeris.Ephemeris`.
    epoch : AbsoluteDate or str
        The date of the case's ``t = 0`` (a string: ISO 8601 in TAI).
    frame : Frame or str
        The inertial frame of the case's attitude (``EME2000``, ``GCRF``, ``ICRF`` or an Orekit ``Frame``).
    cache : int
        Dates kept in the evaluation cache.

    Returns
    -------
    An object Orekit accepts as ``org.orekit.attitudes.AttitudeProvider``; its ``core`` attribute is the
    :class:`RigidspinAttitudeProvider` (``prefetch``, ``hits``/``misses``, ``ephemeris``).

    Raises
    ------
    CaseError
        Without the extra or a JRE, or for an epoch or frame Orekit does not know (one line naming it).
    """
    start_jvm()
    eph = case if isinstance(case, Ephemeris) else Ephemeris(case, method)
    core = RigidspinAttitudeProvider(eph, date_of(epoch), frame_of(frame), cache)
    return _implementation()(core)
