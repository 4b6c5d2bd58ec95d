"""The case model: one maneuver, validated once, immutable.

A :class:`Case` is built from a TOML case file (:func:`load_case`), from the
same structure as a dict (:meth:`Case.from_dict`), or directly from Python
keywords. Every construction path validates every field before anything is
computed, and refuses bad input with a :class:`CaseError` whose message names
the field (by its TOML path, e.g. ``body.inertia``) and the rule it breaks.
The schema is the contract of ``CASES.md``.

Conventions: SI units; ``R0`` is ``R_NB(0)`` (body to inertial);
``omega0`` is the body rate in body components; the initial state is at
``t = 0`` and output times are ``>= 0``.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .rotations import dcm_from_euler312, dcm_from_quaternion

__all__ = ["Case", "CaseError", "Segment", "load_case", "METHODS", "DEFAULT_RTOL"]

#: Methods a case file may ask for (``[solve] method``).
METHODS = ("auto", "exact", "first-order", "first-order-simplified", "zero-order", "numerical")
#: Default accuracy asked of a result (``[solve] rtol``).
DEFAULT_RTOL = 1e-10
#: Largest allowed departure of a case-file ``quaternion``'s norm from 1 (within it, it is normalised).
QUATERNION_TOL = 1e-6
#: Largest allowed departure of a case-file ``dcm`` from orthonormality.
DCM_TOL = 1e-9
#: Most output times a case may ask for.
MAX_TIMES = 10_000_000

_SCHEMA: dict[str, Any] = {
    "name": str,
    "description": str,
    "body": {"inertia": 3, "mass": float},
    "torque": {"body": 3, "rotating": {"magnitude": float, "rate": float, "phase": float}},
    "force": {"body": 3},
    "initial": {"omega": 3, "dcm": (3, 3), "quaternion": 4, "euler312": 3, "velocity": 3},
    "time": {"start": float, "stop": float, "num": int, "step": float, "times": "vector",
             "segment_boundaries": bool},
    "solve": {"method": str, "rtol": float, "fresnel": str, "axial_velocity": str, "time_budget": float},
    "segment": "array of tables",
}
#: Keys of one ``[[segment]]`` table of a timeline.
_SEGMENT_SCHEMA: dict[str, Any] = {
    "name": str, "duration": float, "mass": float, "method": str,
    "torque": {"body": 3, "rotating": {"magnitude": float, "rate": float, "phase": float}},
    "force": {"body": 3},
}


class CaseError(ValueError):
    """Bad case input. The message names the field and the rule it breaks."""


def _fail(path: str, rule: str, got: Any = None) -> CaseError:
    msg = f"{path}: {rule}"
    if got is not None:
        msg += f" (got {got!r})"
    return CaseError(msg)


def _number(path: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise _fail(path, "must be a number", value)
    x = float(value)
    if not math.isfinite(x):
        raise _fail(path, "must be finite", value)
    return x


def _array(path: str, value: Any, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """A finite float array of exactly ``shape``; ``shape == (-1,)`` means any length >= 1."""
    if isinstance(value, (str, bytes, Mapping)):
        raise _fail(path, "must be an array of numbers", value)
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise _fail(path, "must be an array of numbers", value) from None
    if shape == (-1,):
        if arr.ndim != 1 or arr.size == 0:
            raise _fail(path, "must be a non-empty list of numbers", value)
    elif arr.shape != shape:
        want = " x ".join(map(str, shape))
        raise _fail(path, f"must have shape {want}, got shape {arr.shape}")
    if not (isinstance(value, np.ndarray) and value.dtype.kind in "fiu"):  # numeric arrays need no look inside
        flat = np.asarray(value, dtype=object).ravel()
        if any(isinstance(v, (bool, np.bool_)) for v in flat):
            raise _fail(path, "must contain numbers, not booleans", value)
        if not all(isinstance(v, (int, float, np.integer, np.floating)) for v in flat):
            raise _fail(path, "must contain numbers, not strings or other values", value)
    if not np.all(np.isfinite(arr)):
        raise _fail(path, "must contain only finite numbers", value)
    arr.setflags(write=False)
    return arr


def _checked_times(value: Any) -> NDArray[np.float64]:
    """``time.times`` as a Case holds them: finite, >= 0, non-decreasing, at most MAX_TIMES (read-only)."""
    t = _array("time.times", value, (-1,))
    if (t < 0).any():
        raise _fail("time", "output times must be >= 0 (the initial state is at t = 0)", float(t.min()))
    if (np.diff(t) < 0).any():
        raise _fail("time.times", "must be non-decreasing")
    if t.size > MAX_TIMES:
        raise _fail("time", f"at most {MAX_TIMES} output times", t.size)
    return t


def _check_keys(path: str, table: Any, schema: Mapping[str, Any]) -> None:
    if not isinstance(table, Mapping):
        raise _fail(path or "case", "must be a table", table)
    for key in table:
        if key not in schema:
            where = f"{path}.{key}" if path else key
            allowed = ", ".join(schema)
            raise _fail(where, f"unknown key; allowed here: {allowed}")
        sub = schema[key]
        if isinstance(sub, dict):
            _check_keys(f"{path}.{key}" if path else key, table[key], sub)


def _times(spec: Mapping[str, Any]) -> NDArray[np.float64]:
    if "times" in spec:
        extra = [k for k in ("start", "stop", "num", "step") if k in spec]
        if extra:
            raise _fail("time.times",
                        f"give either `times` or start/stop with num or step, not both (also got {extra})")
        return _array("time.times", spec["times"], (-1,))
    if "stop" not in spec:
        raise _fail("time", "needs `times`, or `stop` with `num` or `step`")
    start = _number("time.start", spec.get("start", 0.0))
    stop = _number("time.stop", spec["stop"])
    if stop < start:
        raise _fail("time.stop", f"must be >= time.start = {start}", stop)
    if ("num" in spec) == ("step" in spec):
        raise _fail("time", "give exactly one of `num` and `step` with start/stop")
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise _fail("time.num", "must be an integer >= 1", num)
        if num > MAX_TIMES:
            raise _fail("time.num", f"must be <= {MAX_TIMES}", num)
        if num == 1:
            return np.array([start])
        return np.linspace(start, stop, num)
    step = _number("time.step", spec["step"])
    if step <= 0:
        raise _fail("time.step", "must be > 0", step)
    n = math.floor((stop - start) / step * (1 + 1e-12)) + 1
    if n > MAX_TIMES:
        raise _fail("time.step", f"gives more than {MAX_TIMES} output times", step)
    return start + step * np.arange(n)


def inertia_rule(inertia) -> list[str]:
    """The rule every body's principal moments obey, for K rows ``(K, 3)`` at once: per row ``""`` where it
    holds, else the broken rule as a sentence. A :class:`Case` and every sample of a batch are held to it.

    All moments > 0, and the triangle inequality ``I_i + I_j >= I_k`` with a round-off slack of 1e-12
    relative."""
    I = np.asarray(inertia, dtype=float).reshape(-1, 3)
    out = [""] * I.shape[0]
    for r in np.flatnonzero(~np.all(I > 0, axis=1)):
        out[r] = "all principal moments must be > 0"
    for k in range(3):
        i, j = [m for m in range(3) if m != k]
        for r in np.flatnonzero(I[:, i] + I[:, j] < I[:, k] * (1 - 1e-12)):
            if not out[r]:
                out[r] = (f"must satisfy the triangle inequality I{i + 1} + I{j + 1} >= I{k + 1}, as every rigid "
                          "body does (some published integrator test bodies break it, e.g. Hairer, Lubich & "
                          "Wanner's (2, 1, 2/3): they are not physical bodies)")
    return out


def _torque_at_zero(torque_body, torque_rotating) -> NDArray[np.float64]:
    """Body torque at the start of a phase, N m: the body torque, the rotating one at its phase, or zeros."""
    if torque_body is not None:
        return np.array(torque_body)
    if torque_rotating is not None:
        m, _, ph = torque_rotating
        return np.array([m * math.cos(ph), m * math.sin(ph), 0.0])
    return np.zeros(3)


def segment_boundaries(segments) -> NDArray[np.float64]:
    """The boundaries from 0 of segments in order (cumulative durations, s): :attr:`Case.boundaries`."""
    return np.concatenate([[0.0], np.cumsum([sg.duration for sg in segments])])


def _loads_dict(torque_body, torque_rotating, force_body) -> dict[str, Any]:
    """The ``torque`` and ``force`` tables of a phase (case or segment) in the TOML structure."""
    d: dict[str, Any] = {}
    if torque_body is not None:
        d["torque"] = {"body": np.asarray(torque_body).tolist()}
    elif torque_rotating is not None:
        m, rate, ph = torque_rotating
        d["torque"] = {"rotating": {"magnitude": m, "rate": rate, "phase": ph}}
    if force_body is not None:
        d["force"] = {"body": np.asarray(force_body).tolist()}
    return d


@dataclass(frozen=True, eq=False)
class Segment:
    """One phase of a timeline: its duration and its own constant loads (CASES.md, ``[[segment]]``).

    Validated by the :class:`Case` that holds it (its messages name ``segment[k]``, k from 1).

    Parameters
    ----------
    duration : float
        s, > 0.
    torque_body, torque_rotating :
        As in :class:`Case` (at most one; neither: a torque-free coast).
    force_body : array_like, shape (3,), optional
        Constant body-fixed force, N, during this segment.
    mass : float, optional
        kg, > 0: the mass from this segment's start on (a stated step; no mass flow within a
        segment); default the mass before it (the body's ``mass`` for the first).
    method : str, optional
        One of :data:`METHODS` for this segment; default the case's method.
    name : str
        A label ("spin-up", "coast", ...), used in messages, plots and results.
    """

    duration: float
    torque_body: NDArray[np.float64] | None = None
    torque_rotating: tuple[float, float, float] | None = None
    force_body: NDArray[np.float64] | None = None
    mass: float | None = None
    method: str | None = None
    name: str = ""

    @property
    def torque_at_zero(self) -> NDArray[np.float64]:
        """Body torque at the segment's start, N m (zeros for a coast)."""
        return _torque_at_zero(self.torque_body, self.torque_rotating)

    def to_dict(self) -> dict[str, Any]:
        """The ``[[segment]]`` table of this segment."""
        d: dict[str, Any] = {}
        if self.name:
            d["name"] = self.name
        d["duration"] = self.duration
        if self.mass is not None:
            d["mass"] = self.mass
        if self.method is not None:
            d["method"] = self.method
        d.update(_loads_dict(self.torque_body, self.torque_rotating, self.force_body))
        return d


def _torque_rotating(path: str, tr: Any) -> tuple[float, float, float]:
    if isinstance(tr, Mapping):
        missing = [k for k in ("magnitude", "rate") if k not in tr]
        if missing:
            raise _fail(path, f"needs {' and '.join(missing)}")
        tr = (tr["magnitude"], tr["rate"], tr.get("phase", 0.0))
    if isinstance(tr, (str, bytes)) or not hasattr(tr, "__len__") or len(tr) != 3:
        raise _fail(path, "must be (magnitude, rate, phase)", tr)
    names = ("magnitude", "rate", "phase")
    return tuple(_number(f"{path}.{n}", v) for n, v in zip(names, tr, strict=True))


def _segment(k: int, seg: Any, mass_before: float | None) -> Segment:
    """Segment ``k`` (1-based, for the messages) validated; ``mass_before`` the mass in force before it."""
    p = f"segment[{k}]"
    if isinstance(seg, Mapping):
        _check_keys(p, seg, _SEGMENT_SCHEMA)
        if "duration" not in seg:
            raise _fail(f"{p}.duration", "is required (s, > 0)")
        torque, force = seg.get("torque", {}), seg.get("force", {})
        seg = Segment(duration=seg["duration"], torque_body=torque.get("body"), torque_rotating=torque.get("rotating"),
                      force_body=force.get("body"), mass=seg.get("mass"), method=seg.get("method"),
                      name=seg.get("name", ""))
    if not isinstance(seg, Segment):
        raise _fail(p, "must be a Segment or a [[segment]] table", seg)
    d = _number(f"{p}.duration", seg.duration)
    if not d > 0:
        raise _fail(f"{p}.duration", "must be > 0 (s)", d)
    if seg.torque_body is not None and seg.torque_rotating is not None:
        raise _fail(f"{p}.torque", "give at most one of `body` and `rotating`")
    tb = None if seg.torque_body is None else _array(f"{p}.torque.body", seg.torque_body, (3,))
    tr = None if seg.torque_rotating is None else _torque_rotating(f"{p}.torque.rotating", seg.torque_rotating)
    fb = None if seg.force_body is None else _array(f"{p}.force.body", seg.force_body, (3,))
    m = None
    if seg.mass is not None:
        m = _number(f"{p}.mass", seg.mass)
        if not m > 0:
            raise _fail(f"{p}.mass", "must be > 0 (kg)", m)
    if fb is not None and m is None and mass_before is None:
        raise _fail(f"{p}.mass", "a segment with a [segment.force] needs a mass (body.mass, or this segment's or an "
                                 "earlier segment's mass)")
    if seg.method is not None and (not isinstance(seg.method, str) or seg.method not in METHODS):
        raise _fail(f"{p}.method", f"must be one of {', '.join(METHODS)}", seg.method)
    if not isinstance(seg.name, str):
        raise _fail(f"{p}.name", "must be a string", seg.name)
    return Segment(duration=d, torque_body=tb, torque_rotating=tr, force_body=fb, mass=m, method=seg.method,
                   name=seg.name)


@dataclass(frozen=True, eq=False)
class Case:
    """One rigid-body maneuver: body, loads, initial state, output times, method.

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Principal moments of inertia ``I1, I2, I3``, kg m^2 (axis 3 is the
        spin / symmetry axis). Positive, and ``I_i + I_j >= I_k``.
    omega0 : array_like, shape (3,)
        Initial angular velocity of B relative to N, body components, rad/s.
    t : array_like, shape (N,)
        Output times, s, ``>= 0`` and non-decreasing; the initial state is at 0.
    torque_body : array_like, shape (3,), optional
        Constant body-fixed torque, N m.
    torque_rotating : (magnitude, rate, phase), optional
        Transverse torque turning about body axis 3,
        ``M_B(t) = magnitude [cos(rate t + phase), sin(rate t + phase), 0]``
        (N m, rad/s, rad). At most one of the two torque forms.
    force_body : array_like, shape (3,), optional
        Constant body-fixed force, N; needs ``mass``.
    mass : float, optional
        Mass, kg, > 0.
    R0 : array_like, shape (3, 3), optional
        Initial attitude ``R_NB(0)`` (maps body to inertial); identity default.
    euler312_0 : array_like, shape (3,), optional
        Initial 3-1-2 angles ``[phi_x, phi_y, phi_z]`` (Beck & Longuski Eq. 47)
        when the attitude was given that way; ``R0`` is then computed from them.
    v0 : array_like, shape (3,), optional
        Initial inertial velocity, m/s.
    method : str
        One of :data:`METHODS`.
    rtol : float
        Accuracy asked of the result (relative). The numerical method
        integrates with DOP853 at ``rtol / 100``; ``auto`` accepts an
        approximation only if its error bound or estimate meets it.
    fresnel : {"exact", "boersma"}
        Fresnel integrals for Beck & Longuski's velocity: exact (default) or
        Boersma's approximation (their Eqs. 60-61), for fidelity to the paper.
    axial_velocity : {"full", "eq85"}
        Beck & Longuski's axial velocity: full small-angle form (Eq. 84) or
        the approximation of Eq. 85.
    time_budget : float, optional
        Seconds a numerical integration (``numerical``, or ``auto`` falling
        back to it) may take: refused up front where its estimated cost passes
        it, and the tightening of its tolerance stops where the next run would
        (the result then says so). ``None``: no bound.
    segments : sequence of Segment (or ``[[segment]]`` tables), optional
        A timeline: the phases in order from t = 0, each with its own loads
        (the case's own ``torque_*`` and ``force_body`` must then be absent;
        ``mass`` is the body's mass before any segment states its own). The
        output times must lie within the sum of the durations. ``None``: a
        single phase, the case as it always was.
    """

    inertia: NDArray[np.float64]
    omega0: NDArray[np.float64]
    t: NDArray[np.float64]
    torque_body: NDArray[np.float64] | None = None
    torque_rotating: tuple[float, float, float] | None = None
    force_body: NDArray[np.float64] | None = None
    mass: float | None = None
    R0: NDArray[np.float64] | None = None
    euler312_0: NDArray[np.float64] | None = None
    v0: NDArray[np.float64] | None = None
    method: str = "auto"
    rtol: float = DEFAULT_RTOL
    fresnel: str = "exact"
    axial_velocity: str = "full"
    time_budget: float | None = None
    segments: tuple[Segment, ...] | None = None
    name: str = "case"
    description: str = ""
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        inertia = _array("body.inertia", self.inertia, (3,))
        why = inertia_rule(inertia)[0]
        if why:
            raise _fail("body.inertia", why, inertia.tolist())
        set_(self, "inertia", inertia)
        set_(self, "omega0", _array("initial.omega", self.omega0, (3,)))
        set_(self, "t", _checked_times(self.t))
        if self.torque_body is not None and self.torque_rotating is not None:
            raise _fail("torque", "give at most one of `body` and `rotating`")
        if self.torque_body is not None:
            set_(self, "torque_body", _array("torque.body", self.torque_body, (3,)))
        if self.torque_rotating is not None:
            set_(self, "torque_rotating", _torque_rotating("torque.rotating", self.torque_rotating))
        if self.force_body is not None:
            set_(self, "force_body", _array("force.body", self.force_body, (3,)))
            if self.mass is None:
                raise _fail("body.mass", "is required when a [force] is given")
        if self.mass is not None:
            m = _number("body.mass", self.mass)
            if m <= 0:
                raise _fail("body.mass", "must be > 0", m)
            set_(self, "mass", m)
        if self.euler312_0 is not None:
            e = _array("initial.euler312", self.euler312_0, (3,))
            set_(self, "euler312_0", e)
            R_from_e = dcm_from_euler312(e)
            if self.R0 is not None and not np.allclose(_array("initial.dcm", self.R0, (3, 3)), R_from_e, atol=1e-12):
                raise _fail("initial", "give at most one of dcm, quaternion and euler312")
            R_from_e.setflags(write=False)
            set_(self, "R0", R_from_e)
        if self.R0 is None:
            R = np.eye(3)
            R.setflags(write=False)
            set_(self, "R0", R)
        else:
            R = _array("initial.dcm", self.R0, (3, 3))
            err = float(np.max(np.abs(R.T @ R - np.eye(3))))
            if err > DCM_TOL:
                raise _fail("initial.dcm", f"must be orthonormal to {DCM_TOL:g} (|R^T R - I| = {err:.3g})")
            if np.linalg.det(R) < 0:
                raise _fail("initial.dcm", "must be a proper rotation (determinant +1, not -1)")
            set_(self, "R0", R)
        v0 = np.zeros(3) if self.v0 is None else self.v0
        set_(self, "v0", _array("initial.velocity", v0, (3,)))
        if not isinstance(self.method, str) or self.method not in METHODS:
            raise _fail("solve.method", f"must be one of {', '.join(METHODS)}", self.method)
        rtol = _number("solve.rtol", self.rtol)
        if not 1e-15 <= rtol < 1:
            raise _fail("solve.rtol", "must be in [1e-15, 1)", rtol)
        set_(self, "rtol", rtol)
        if self.fresnel not in ("exact", "boersma"):
            raise _fail("solve.fresnel", "must be 'exact' or 'boersma'", self.fresnel)
        if self.axial_velocity not in ("full", "eq85"):
            raise _fail("solve.axial_velocity", "must be 'full' or 'eq85'", self.axial_velocity)
        if self.time_budget is not None:
            b = _number("solve.time_budget", self.time_budget)
            if not b > 0:
                raise _fail("solve.time_budget", "must be > 0 (seconds)", b)
            set_(self, "time_budget", b)
        if self.segments is not None:
            self._check_timeline()
        if not isinstance(self.name, str):
            raise _fail("name", "must be a string", self.name)
        if not isinstance(self.description, str):
            raise _fail("description", "must be a string", self.description)

    def _check_timeline(self) -> None:
        segs = self.segments
        if isinstance(segs, (str, bytes, Mapping)) or not hasattr(segs, "__iter__"):
            raise _fail("segment", "must be a list of segments", segs)
        segs = list(segs)
        if not segs:
            raise _fail("segment", "an empty segment list: give at least one [[segment]] (or none, for a single-phase "
                                   "case)")
        for name, v in (("torque", self.torque_body if self.torque_body is not None else self.torque_rotating),
                        ("force", self.force_body)):
            if v is not None:
                raise _fail(name, f"a timeline gives its loads per segment ([segment.{name}]); remove the top-level "
                                  f"[{name}]")
        out, mass = [], self.mass
        for k, seg in enumerate(segs, start=1):
            out.append(_segment(k, seg, mass))
            mass = out[-1].mass if out[-1].mass is not None else mass
        object.__setattr__(self, "segments", tuple(out))
        end = self.boundaries[-1]
        t_last = float(self.t[-1])
        if t_last > end * (1 + 4 * np.finfo(float).eps):
            raise _fail("time", f"the last output time {t_last:g} s is past the timeline's end ({end:g} s, the sum of "
                                "the segment durations)")

    @property
    def boundaries(self) -> NDArray[np.float64]:
        """A timeline's segment boundaries from 0 (cumulative durations, s; ``[0, T]`` with ``T`` the last output
        time for a single-phase case)."""
        if self.segments is None:
            return np.array([0.0, float(self.t[-1])])
        return segment_boundaries(self.segments)

    def segment_mass(self, k: int) -> float | None:
        """The mass during segment ``k`` (0-based): the last one stated by it or an earlier segment, else the body's."""
        m = self.mass
        for seg in (self.segments or ())[: k + 1]:
            m = seg.mass if seg.mass is not None else m
        return m

    # ------------------------------------------------------------------ views
    @property
    def torque_kind(self) -> str:
        """``"none"``, ``"body"`` or ``"rotating"``."""
        if self.torque_body is not None:
            return "body"
        if self.torque_rotating is not None:
            return "rotating"
        return "none"

    @property
    def torque_at_zero(self) -> NDArray[np.float64]:
        """Body torque at ``t = 0``, N m (zeros when torque-free)."""
        return _torque_at_zero(self.torque_body, self.torque_rotating)

    def replace(self, **changes: Any) -> Case:
        """A new validated case with some fields changed."""
        if changes.keys() == {"t"} and self.segments is None:
            # Only the output times (every solve at other times, each Orekit date, each batch call): the other
            # fields are validated already and are read-only, so the copy shares them and checks the times alone,
            # with the same rules and messages (no rule of a single-phase case ties t to another field): about
            # 20 us instead of the whole validation's 0.2 ms.
            new = copy.copy(self)
            object.__setattr__(new, "t", _checked_times(changes["t"]))
            return new
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ I/O
    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | None = None) -> Case:
        """Build a case from the TOML structure of ``CASES.md`` (nested dicts)."""
        _check_keys("", data, _SCHEMA)
        body = data.get("body", {})
        if "inertia" not in body:
            raise _fail("body.inertia", "is required")
        torque = data.get("torque", {})
        force = data.get("force", {})
        initial = data.get("initial", {})
        if "omega" not in initial:
            raise _fail("initial.omega", "is required")
        given = [k for k in ("dcm", "quaternion", "euler312") if k in initial]
        if len(given) > 1:
            raise _fail("initial", f"give at most one of dcm, quaternion and euler312 (got {', '.join(given)})")
        R0 = euler = None
        if "dcm" in initial:
            R0 = initial["dcm"]
        elif "quaternion" in initial:
            q = _array("initial.quaternion", initial["quaternion"], (4,))
            nq = float(np.linalg.norm(q))
            if nq < 1e-12:
                raise _fail("initial.quaternion", "must not be zero")
            if abs(nq - 1.0) > QUATERNION_TOL:
                raise _fail("initial.quaternion", f"must be a unit quaternion to {QUATERNION_TOL:g} "
                                                  f"(its norm is {nq:.9g})")
            R0 = dcm_from_quaternion(q / nq)  # normalised within QUATERNION_TOL only
        elif "euler312" in initial:
            euler = initial["euler312"]
        if "time" not in data:
            raise _fail("time", "is required: give `times`, or `stop` with `num` or `step`")
        solve = data.get("solve", {})
        segments = data.get("segment")
        if segments is not None and (isinstance(segments, Mapping) or not isinstance(segments, list)):
            raise _fail("segment", "must be an array of tables: write each as [[segment]]", segments)
        t = _times(data["time"])
        sb = data["time"].get("segment_boundaries", False)
        if not isinstance(sb, bool):
            raise _fail("time.segment_boundaries", "must be true or false", sb)
        if sb:
            if segments is None:
                raise _fail("time.segment_boundaries", "needs a timeline ([[segment]] tables)")
            durations = [g.get("duration") if isinstance(g, Mapping) else None for g in segments]
            if all(isinstance(d, (int, float)) and not isinstance(d, bool) and d > 0 for d in durations):
                t = np.union1d(t, np.concatenate([[0.0], np.cumsum(durations)]))  # (else Case names the bad one)
        return cls(
            inertia=body["inertia"],
            mass=body.get("mass"),
            torque_body=torque.get("body"),
            torque_rotating=torque.get("rotating"),
            force_body=force.get("body"),
            omega0=initial["omega"],
            R0=R0,
            euler312_0=euler,
            v0=initial.get("velocity"),
            t=t,
            segments=segments,
            method=solve.get("method", "auto"),
            rtol=solve.get("rtol", DEFAULT_RTOL),
            fresnel=solve.get("fresnel", "exact"),
            axial_velocity=solve.get("axial_velocity", "full"),
            time_budget=solve.get("time_budget"),
            name=data.get("name", "case" if source is None else Path(source).stem),
            description=data.get("description", ""),
            source=source,
        )

    def to_toml(self) -> str:
        """This case as a TOML case file (the schema of ``CASES.md``; :func:`load_case` reads it back to the same
        case, doubles included)."""
        return to_toml(self.to_dict())

    def to_dict(self) -> dict[str, Any]:
        """The TOML structure of this case (explicit ``times``); inverse of :meth:`from_dict`."""
        d: dict[str, Any] = {"name": self.name}
        if self.description:
            d["description"] = self.description
        d["body"] = {"inertia": self.inertia.tolist()}
        if self.mass is not None:
            d["body"]["mass"] = self.mass
        d.update(_loads_dict(self.torque_body, self.torque_rotating, self.force_body))
        d["initial"] = {"omega": self.omega0.tolist()}
        if self.euler312_0 is not None:
            d["initial"]["euler312"] = self.euler312_0.tolist()
        else:
            d["initial"]["dcm"] = np.asarray(self.R0).tolist()
        d["initial"]["velocity"] = self.v0.tolist()
        d["time"] = {"times": self.t.tolist()}
        d["solve"] = {"method": self.method, "rtol": self.rtol, "fresnel": self.fresnel,
                      "axial_velocity": self.axial_velocity}
        if self.time_budget is not None:
            d["solve"]["time_budget"] = self.time_budget
        if self.segments is not None:
            d["segment"] = [seg.to_dict() for seg in self.segments]
        return d


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))  # shortest round-trip repr: the same double back
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


def to_toml(data: Mapping[str, Any]) -> str:
    """TOML text of a case structure (:meth:`Case.to_dict`): top-level keys, then tables, then the
    ``[[segment]]`` array with its sub-tables; floats as their shortest round-trip repr, so the file reads
    back to the same doubles (:func:`load_case`)."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, (Mapping, list)) or
             (isinstance(v, list) and k != "segment")]
    for k, v in data.items():
        if isinstance(v, Mapping):
            lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
    for seg in data.get("segment", []):
        lines += ["", "[[segment]]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in seg.items()
                                         if not isinstance(vv, Mapping)]
        for kk, vv in seg.items():
            if isinstance(vv, Mapping):
                lines += [f"[segment.{kk}]"] + [f"{k3} = {_toml_value(v3)}" for k3, v3 in vv.items()]
    return "\n".join(lines) + "\n"


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file (schema of ``CASES.md``).

    Raises
    ------
    CaseError
        On a missing or unreadable file, a TOML syntax error, or any rule of
        the schema; the message names the field and the rule.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(f"{p}: cannot read case file ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise CaseError(f"{p}: not a UTF-8 text file (byte {exc.start}), as TOML must be") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{p}: not valid TOML ({exc})") from None
    return Case.from_dict(data, source=str(p))
