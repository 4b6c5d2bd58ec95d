"""CCSDS Attitude Ephemeris Message (ADM, CCSDS 504.0-B-2), KVN: writer and reader.

Written against the standard (no CCSDS library at run time). What
:func:`write_aem` writes::

    CCSDS_AEM_VERS = 2.0
    COMMENT rigidspin_epoch: 2000-01-01T12:00:00    (t = 0 of the trajectory)
    COMMENT <key>: <value>                           (the metadata: reference, accuracy, case, ...)
    CREATION_DATE = ...
    ORIGINATOR = rigidspin <version>
    META_START
    OBJECT_NAME = <reference id>     OBJECT_ID = <reference id>
    REF_FRAME_A = EME2000            (the inertial frame N)
    REF_FRAME_B = SC_BODY_1          (the body frame B; v2 rotates A to B, no ATTITUDE_DIR)
    TIME_SYSTEM = TAI
    START_TIME, STOP_TIME
    ATTITUDE_TYPE = QUATERNION/ANGVEL
    ANGVEL_FRAME = SC_BODY_1
    META_STOP
    DATA_START
    <epoch> Q1 Q2 Q3 QC ANGVEL_X ANGVEL_Y ANGVEL_Z      (17 significant digits; deg/s)
    DATA_STOP

Conventions: the A2B quaternion of the standard (Annex on rotations, the
attitude matrix of Shuster's convention, ``v_B = A(q) v_A``) numerically
equals rigidspin's scalar-last Hamilton quaternion of ``R_NB`` with A = N,
B = body, since ``A(q) = R(q)^T = R_BN``; Orekit's parser reads it back as
the frame transform N -> B (tests/test_orekit_aem.py). The angular velocity
is that of B relative to N, in body components (``ANGVEL_FRAME = SC_BODY_1``).
Epochs are ISO calendar times ``epoch + t``, written with the shortest
decimal digits that round-trip ``t`` exactly; no leap seconds are applied
between epochs (TAI has none).

The reader accepts ADM v1 and v2 quaternion messages (``QUATERNION``,
``QUATERNION/ANGVEL``, v1 ``QUATERNION/RATE``), either ``ATTITUDE_DIR``, the
body as frame A or B, ``QUATERNION_TYPE = FIRST`` (v1), the rate in either
frame, several segments, and calendar or day-of-year epochs.
"""

from __future__ import annotations

import datetime as _dt
import re
from decimal import Decimal, getcontext
from pathlib import Path
from typing import Any

import numpy as np

from ..case import CaseError
from ._common import (
    QUATERNION_TOL,
    TrajectoryData,
    check_trajectory,
    continuous_quaternions,
    meta_lines,
    parse_meta,
    read_text,
)

__all__ = ["EPOCH", "aem_text", "write_aem", "read_aem", "iso_seconds", "iso_from_seconds"]

#: Calendar time of t = 0 in written files (TIME_SYSTEM TAI), and the default t = 0 when reading
#: a file without a ``COMMENT rigidspin_epoch:`` line.
EPOCH = "2000-01-01T12:00:00"
_DAY0 = _dt.date(2000, 1, 1).toordinal()
_ISO = re.compile(r"^(\d{4})-(?:(\d{2})-(\d{2})|(\d{3}))T(\d{2}):(\d{2}):(\d{2}(?:\.\d*)?)Z?$")
getcontext().prec = 60
_DEG = 180.0 / np.pi


def iso_seconds(text: str) -> Decimal:
    """Seconds (exact decimal) from 2000-01-01T00:00:00 to an ISO epoch ``YYYY-MM-DDThh:mm:ss[.f]`` or
    ``YYYY-DDDThh:mm:ss[.f]``, in the epoch's own time scale (no leap seconds). ValueError if malformed."""
    m = _ISO.match(text.strip())
    if not m:
        raise ValueError(f"not an ISO epoch YYYY-MM-DDThh:mm:ss[.fff] or YYYY-DDDThh:mm:ss: {text.strip()!r}")
    y, mo, d, doy, hh, mm, ss = m.groups()
    if doy is not None:
        day = _dt.date(int(y), 1, 1).toordinal() + int(doy) - 1
    else:
        day = _dt.date(int(y), int(mo), int(d)).toordinal()
    if int(hh) > 23 or int(mm) > 59 or Decimal(ss) >= 61:
        raise ValueError(f"time of day out of range: {text.strip()!r}")
    return Decimal((day - _DAY0) * 86400 + int(hh) * 3600 + int(mm) * 60) + Decimal(ss)


def iso_from_seconds(sec: Decimal) -> str:
    """Inverse of :func:`iso_seconds`: ``YYYY-MM-DDThh:mm:ss[.digits]`` with every digit of ``sec``."""
    days = int(sec // 86400)
    rem = sec - days * 86400
    h = int(rem // 3600)
    rem -= h * 3600
    m = int(rem // 60)
    s = rem - m * 60
    date = _dt.date.fromordinal(_DAY0 + days)
    whole = int(s)
    frac = format(s - whole, "f")[1:] if s != whole else ""  # ".xxx" or ""
    frac = frac.rstrip("0") if "." in frac else frac
    frac = "" if frac == "." else frac
    return f"{date.isoformat()}T{h:02d}:{m:02d}:{whole:02d}{frac}"


def _epochs(t: np.ndarray, epoch: str) -> list[str]:
    base = iso_seconds(epoch)
    # repr() is the shortest decimal that rounds back to the same double: exact round trip
    return [iso_from_seconds(base + Decimal(repr(float(x)))) for x in t]


def _fmt(x: float) -> str:
    return f"{x:.16e}"  # 17 significant digits


def aem_text(t, R_NB, omega, meta: dict[str, Any] | None = None, *, object_name: str = "RIGIDSPIN",
             epoch: str = EPOCH) -> str:
    """AEM KVN text of a trajectory (layout in the module docstring).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s from ``epoch``, increasing.
    R_NB : array_like, shape (N, 3, 3)
        Attitude, body to inertial.
    omega : array_like, shape (N, 3)
        Body rate, body components, rad/s (written in deg/s).
    meta : dict, optional
        Written as ``COMMENT key: value`` lines (non-strings as JSON).
    object_name : str
        OBJECT_NAME and OBJECT_ID.
    epoch : str
        ISO calendar time of ``t = 0`` (TAI).
    """
    from .. import __version__

    t = np.asarray(t, dtype=float)
    R_NB, omega = np.asarray(R_NB, dtype=float), np.asarray(omega, dtype=float)
    # AEM data lines are in increasing time: a repeated output time (valid in a case) is written once
    keep = np.concatenate([[True], np.diff(t) != 0]) if t.size else np.zeros(0, bool)
    dropped = int(t.size - keep.sum())
    t, R_NB, omega = t[keep], R_NB[keep], omega[keep]
    q = continuous_quaternions(R_NB)
    w = omega * _DEG
    ep = _epochs(t, epoch)
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%S")
    lines = ["CCSDS_AEM_VERS = 2.0", f"COMMENT rigidspin_epoch: {epoch} (t = 0 s, TIME_SYSTEM TAI)"]
    if dropped:
        lines.append(f"COMMENT {dropped} repeated output time(s) written once (AEM epochs increase strictly)")
    lines.append("COMMENT quaternion Q1 Q2 Q3 QC (scalar last) rotates REF_FRAME_A (inertial N) to REF_FRAME_B "
                 "(body); it equals the Hamilton quaternion of R_NB (body to inertial)")
    lines += meta_lines(meta or {}, "COMMENT ")
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", object_name) or "RIGIDSPIN"
    lines += [
        f"CREATION_DATE = {now}",
        f"ORIGINATOR = rigidspin {__version__}",
        "",
        "META_START",
        f"OBJECT_NAME = {name}",
        f"OBJECT_ID = {name}",
        "REF_FRAME_A = EME2000",
        "REF_FRAME_B = SC_BODY_1",  # (ADM v2 has no ATTITUDE_DIR: the rotation is always from A to B)
        "TIME_SYSTEM = TAI",
        f"START_TIME = {ep[0]}",
        f"STOP_TIME = {ep[-1]}",
        "ATTITUDE_TYPE = QUATERNION/ANGVEL",
        "ANGVEL_FRAME = SC_BODY_1",
        "META_STOP",
        "",
        "DATA_START",
    ]
    lines += [" ".join([e, *map(_fmt, qk), *map(_fmt, wk)]) for e, qk, wk in zip(ep, q, w, strict=True)]
    lines.append("DATA_STOP")
    return "\n".join(lines) + "\n"


def write_aem(path: str | Path, t, R_NB, omega, meta: dict[str, Any] | None = None, **kw) -> Path:
    """Write :func:`aem_text` to ``path``; returns the path."""
    p = Path(path)
    p.write_text(aem_text(t, R_NB, omega, meta, **kw), encoding="utf-8")
    return p


def _is_body(frame: str) -> bool:
    return frame.upper().startswith("SC_BODY")


def _segment_to_arrays(meta: dict[str, str], rows: list[tuple[int, list[str]]], version: str, where: str):
    def need(key: str) -> str:
        if key not in meta:
            raise CaseError(f"{where}: metadata keyword {key} is missing")
        return meta[key]

    fa, fb = need("REF_FRAME_A"), need("REF_FRAME_B")
    att_type = need("ATTITUDE_TYPE").upper().replace(" ", "")
    if att_type not in ("QUATERNION", "QUATERNION/ANGVEL", "QUATERNION/RATE"):
        raise CaseError(f"{where}: ATTITUDE_TYPE = {meta['ATTITUDE_TYPE']}: only QUATERNION, QUATERNION/ANGVEL "
                        "(and v1 QUATERNION/RATE) are read")
    a2b = meta.get("ATTITUDE_DIR", "A2B").upper()
    if a2b not in ("A2B", "B2A"):
        raise CaseError(f"{where}: ATTITUDE_DIR = {meta['ATTITUDE_DIR']}: must be A2B or B2A")
    if version.startswith("1") and "ATTITUDE_DIR" not in meta:
        raise CaseError(f"{where}: metadata keyword ATTITUDE_DIR is missing (required in ADM v1)")
    src, dst = (fa, fb) if a2b == "A2B" else (fb, fa)
    if _is_body(dst) == _is_body(src):
        raise CaseError(f"{where}: REF_FRAME_A = {fa}, REF_FRAME_B = {fb}: exactly one must be a spacecraft "
                        "body frame (SC_BODY_n)")
    first = meta.get("QUATERNION_TYPE", "LAST").upper() == "FIRST"
    n_val = 4 if att_type == "QUATERNION" else 7
    lines = np.array([n for n, _ in rows])
    epochs, vals = [], np.empty((len(rows), n_val))
    for k, (line, parts) in enumerate(rows):
        if len(parts) != 1 + n_val:
            raise CaseError(f"{where}: line {line}: {len(parts)} fields, {att_type} needs an epoch and {n_val} values")
        try:
            epochs.append(iso_seconds(parts[0]))
        except ValueError as exc:
            raise CaseError(f"{where}: line {line}: epoch: {exc}") from None
        try:
            vals[k] = [float(x) for x in parts[1:]]
        except ValueError:
            raise CaseError(f"{where}: line {line}: not a number among {' '.join(parts[1:])!r}") from None
    q = vals[:, [1, 2, 3, 0]] if first else vals[:, :4]
    names = ["Q1", "Q2", "Q3", "QC"]  # q is scalar-last from here on
    if _is_body(src):
        # the quaternion rotates body -> inertial: its conjugate rotates inertial -> body (rigidspin's R_NB)
        q = q * np.array([-1.0, -1.0, -1.0, 1.0])
    rate = None
    if n_val == 7:
        rate = vals[:, 4:] / _DEG
        frame = meta.get("ANGVEL_FRAME") or meta.get("RATE_FRAME")
        if frame is None:
            raise CaseError(f"{where}: metadata keyword ANGVEL_FRAME is missing")
        frame = {"REF_FRAME_A": fa, "REF_FRAME_B": fb}.get(frame.upper(), frame)
        rate_in_body = _is_body(frame)
    return epochs, q, names, rate, (None if rate is None else rate_in_body), lines


def read_aem(path: str | Path, *, t0: str | None = None, quaternion_tol: float = QUATERNION_TOL) -> TrajectoryData:
    """Read an AEM (KVN) into rigidspin's conventions.

    Parameters
    ----------
    path : str or Path
    t0 : str, optional
        ISO epoch of ``t = 0``; default the file's ``COMMENT rigidspin_epoch:`` line, else :data:`EPOCH`.
    quaternion_tol : float
        Largest accepted departure of a quaternion's norm from 1.

    Returns
    -------
    TrajectoryData
        ``t`` in s from ``t0``; ``R_NB`` body to inertial; ``omega`` in body components, rad/s
        (None for ``ATTITUDE_TYPE = QUATERNION``); ``meta`` with the header comments and keywords.

    Raises
    ------
    CaseError
        A malformed message, a missing keyword, an unsupported attitude type, or the checks of
        :func:`~rigidspin.formats.check_trajectory`; the message names the keyword or the line.
    """
    p = Path(path)
    where, text = str(p), read_text(p)
    header: dict[str, Any] = {}
    comments: list[str] = []
    segments: list[tuple[dict[str, str], list[tuple[int, list[str]]]]] = []
    state = "header"
    meta: dict[str, str] = {}
    rows: list[tuple[int, list[str]]] = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("COMMENT"):
            if state == "header":
                comments.append(line[7:].strip())
            continue
        if line in ("META_START", "META_STOP", "DATA_START", "DATA_STOP"):
            expect = {"META_START": ("header", "after_data"), "META_STOP": ("meta",),
                      "DATA_START": ("after_meta",), "DATA_STOP": ("data",)}[line]
            if state not in expect:
                raise CaseError(f"{where}: line {n}: {line} out of place")
            state = {"META_START": "meta", "META_STOP": "after_meta", "DATA_START": "data",
                     "DATA_STOP": "after_data"}[line]
            if line == "META_START":
                meta, rows = {}, []
            elif line == "DATA_STOP":
                segments.append((meta, rows))
            continue
        if state == "data":
            rows.append((n, line.split()))
            continue
        if "=" not in line:
            raise CaseError(f"{where}: line {n}: expected KEYWORD = value, got {line[:60]!r}")
        k, v = (s.strip() for s in line.split("=", 1))
        if state == "header":
            header[k] = v
        elif state == "meta":
            meta[k] = v
        else:
            raise CaseError(f"{where}: line {n}: {k} outside a header or metadata section")
    if "CCSDS_AEM_VERS" not in header:
        raise CaseError(f"{where}: not an AEM: the first keyword must be CCSDS_AEM_VERS")
    if state == "data":
        raise CaseError(f"{where}: DATA_STOP is missing at the end of the file")
    if not segments:
        raise CaseError(f"{where}: no META_START ... DATA_STOP segment")
    info = parse_meta(comments)
    if t0 is None:
        t0 = str(info.get("rigidspin_epoch", EPOCH)).split(" (")[0].strip()
    try:
        base = iso_seconds(t0)
    except ValueError as exc:
        raise CaseError(f"{where}: epoch of t = 0: {exc}") from None
    ts, qs, ws, lines_all, names = [], [], [], [], None
    has_rate = None
    for meta_k, rows_k in segments:
        epochs, q, names, rate, rate_in_body, lines = _segment_to_arrays(meta_k, rows_k, header["CCSDS_AEM_VERS"],
                                                                         where)
        if has_rate is None:
            has_rate = rate is not None
        elif has_rate != (rate is not None):
            raise CaseError(f"{where}: segments mix attitude types with and without angular velocity")
        ts.append(np.array([float(e - base) for e in epochs]))
        qs.append(q)
        ws.append((rate, rate_in_body))
        lines_all.append(lines)
    t = np.concatenate(ts)
    q = np.concatenate(qs)
    rows_arr = np.concatenate(lines_all)
    t, R, _, q = check_trajectory(t, q, None, kind="quaternion", rows=rows_arr, where=where,
                                  names={"t": ["epoch"], "attitude": names or ["Q1", "Q2", "Q3", "QC"]},
                                  quaternion_tol=quaternion_tol)
    omega = None
    if has_rate:
        parts, start = [], 0
        for (rate, in_body), tk in zip(ws, ts, strict=True):
            Rk = R[start:start + tk.size]
            # a rate given in the inertial frame: omega_B = R_NB^T omega_N
            parts.append(rate if in_body else np.einsum("nji,nj->ni", Rk, rate))
            start += tk.size
        omega = np.concatenate(parts)
        _, _, omega, _ = check_trajectory(t, q, omega, kind="quaternion", rows=rows_arr, where=where,
                                          names={"t": ["epoch"], "attitude": names,
                                                 "omega": ["ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z"]},
                                          quaternion_tol=quaternion_tol)
    allmeta = {**info, "aem_header": header, "aem_metadata": [m for m, _ in segments], "t0": t0}
    return TrajectoryData(t=t, R_NB=R, omega=omega, quaternion=q, meta=allmeta, format="aem", rows=rows_arr)
