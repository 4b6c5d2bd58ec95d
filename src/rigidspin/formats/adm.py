"""CCSDS Attitude Parameter and Attitude Comprehensive Messages (ADM, CCSDS 504.0-B-2), KVN: writers and readers.

Written against the standard (no CCSDS library at run time); each written file is parsed by Orekit's own APM
and ACM parsers in tests/test_adm.py. Conventions are those of the AEM export (:mod:`rigidspin.formats.aem`):
``REF_FRAME_A = EME2000`` (the inertial frame N), ``REF_FRAME_B = SC_BODY_1`` (the body), the quaternion
``Q1 Q2 Q3 QC`` (scalar last) rotating A to B equals rigidspin's Hamilton quaternion of ``R_NB``; angular
velocity of B relative to A in body components, deg/s; times in TAI from ``epoch`` (t = 0).

APM (:func:`write_apm`): one state, by default the final one of the result: ``EPOCH``, a quaternion block, an
angular-velocity block, the inertia block (principal axes: the products of inertia are 0) and one maneuver block
per torqued phase (``MAN_EPOCH_START``, ``MAN_DURATION``, ``MAN_TOR_X/Y/Z`` in the body frame; a rotating
torque, which no APM maneuver can hold, is named in the header comments instead).

ACM (:func:`write_acm`): the attitude history as ``ATT`` blocks, one per timeline segment (chained by
``ATT_PREV_ID``; a boundary time ends the segment before it, as in the result), quaternion and angular
velocity per output time (seconds from ``EPOCH_TZERO``); ``PHYS`` with the inertia and the mass; one ``MAN``
block per torqued phase (``MAN_BEGIN_TIME``, ``MAN_DURATION``; the ACM maneuver has no torque keyword, so the
torque is in the block's comment, and ``TARGET_SPINRATE`` is the spin rate reached); and, for a dispersion
(``disperse ... -o out.acm``), a ``COV`` block of type ``ANGLE_ANGVEL``: at each output time the variances of
the samples' attitude error (rotation vector of ``R_nominal^T R_sample``, body axes, deg^2) and rate error
(deg/s)^2 about their mean. The ACM's covariance lines are diagonal: cross-correlations are not carried (the
largest is stated in the block's comment).
"""

from __future__ import annotations

import datetime as _dt
import re
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..case import CaseError
from ..rotations import continuous_quaternions
from ._common import TrajectoryData, check_trajectory, read_text
from .aem import EPOCH, iso_from_seconds, iso_seconds

__all__ = ["apm_text", "acm_text", "write_apm", "write_acm", "read_apm", "read_acm", "APM"]

_DEG = 180.0 / np.pi


def _f(x: float) -> str:
    return f"{float(x):.16e}"


def _iso(epoch: str, t: float) -> str:
    try:
        return iso_from_seconds(iso_seconds(epoch) + Decimal(repr(float(t))))
    except ValueError as exc:
        raise CaseError(f"epoch: {exc}") from None


def _name(traj) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", traj.case_name or "RIGIDSPIN").upper() or "RIGIDSPIN"


def _check_finite(traj) -> None:
    for what, a in (("omega", traj.omega), ("R_NB", traj.R_NB)):
        if not np.all(np.isfinite(a)):
            raise CaseError(f"-o .apm/.acm: the result's {what} is not finite: nothing written")


def _phases(case) -> list[dict[str, Any]]:
    """The torqued phases: start, duration, torque kind and value (body N m), name."""
    out = []
    if case.segments:
        b = case.boundaries
        for k, sg in enumerate(case.segments):
            if sg.torque_body is not None or sg.torque_rotating is not None:
                out.append({"start": float(b[k]), "duration": float(sg.duration), "body": sg.torque_body,
                            "rotating": sg.torque_rotating, "name": sg.name or f"segment {k + 1}", "index": k})
    elif case.torque_body is not None or case.torque_rotating is not None:
        out.append({"start": 0.0, "duration": float(case.t[-1]), "body": case.torque_body,
                    "rotating": case.torque_rotating, "name": case.name, "index": 0})
    return [p for p in out if p["start"] < case.t[-1] or case.t[-1] == 0]


def _header(kind: str, comments: list[str]) -> list[str]:
    from .. import __version__

    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%S")
    lines = [f"CCSDS_{kind}_VERS = 2.0"]
    lines += [f"COMMENT {c}" for c in comments]
    lines += [f"CREATION_DATE = {now}", f"ORIGINATOR = RIGIDSPIN_{__version__.replace('.', '_')}", ""]
    return lines


def _comments(traj, case, epoch: str) -> list[str]:
    c = [f"rigidspin result of case {case.name}: {traj.solution} ({traj.method}); exact parts: "
         f"{', '.join(traj.exact_parts) or 'none'}",
         f"t = 0 at {epoch} TAI; REF_FRAME_A = EME2000 (inertial N), REF_FRAME_B = SC_BODY_1 (body); the "
         "quaternion rotates A to B (it equals the Hamilton quaternion of R_NB)"]
    for part, b in traj.error_bound.items():
        b = np.asarray(b, dtype=float)
        if b.size and np.isfinite(b).any():
            unit = {"omega": "rad/s", "attitude": "rad", "velocity": "m/s"}.get(part, "")
            c.append(f"error of {part}: up to {np.nanmax(b):.3e} {unit} "
                     f"({traj.extra.get('error_bound_kind', {}).get(part, 'bound or estimate')})")
    if traj.velocity is not None:
        c.append("the inertial velocity of the result is not in this message (ADM carries attitude): "
                 "-o .json, .csv or .npz carry every part")
    for p in _phases(case):
        if p["rotating"] is not None:
            m, rate, ph = p["rotating"]
            c.append(f"phase {p['name']}: a rotating transverse torque, magnitude {m:g} N m turning at {rate:g} "
                     f"rad/s (phase {ph:g} rad) about body axis 3, from t = {p['start']:g} s for {p['duration']:g} s "
                     "(not an APM maneuver: its torque is not constant in a frame)")
    return [re.sub(r"\s+", " ", x) for x in c]


_INERTIA_KEYS = ("IXX", "IYY", "IZZ", "IXY", "IXZ", "IYZ")


def _inertia_lines(case) -> list[str]:
    """The inertia keywords of the APM's INERTIA and the ACM's PHYS block: principal axes, products 0."""
    return ["INERTIA_REF_FRAME = SC_BODY_1",
            *(f"{n} = {_f(v)} [kg*m**2]" for n, v in zip(_INERTIA_KEYS, [*case.inertia, 0.0, 0.0, 0.0], strict=True))]


def _inertia_matrix(g: dict[str, float]) -> NDArray[np.float64]:
    """The symmetric tensor of the six inertia keywords (kg m^2)."""
    return np.array([[g["IXX"], g["IXY"], g["IXZ"]], [g["IXY"], g["IYY"], g["IYZ"]], [g["IXZ"], g["IYZ"], g["IZZ"]]])


def apm_text(traj, case, *, index: int = -1, epoch: str = EPOCH) -> str:
    """APM KVN text of the state ``traj[index]`` (default the final state) of the result of ``case``."""
    _check_finite(traj)
    k = index % len(traj)
    q = continuous_quaternions(traj.R_NB)[k]
    w = traj.omega[k] * _DEG
    name = _name(traj)
    lines = _header("APM", _comments(traj, case, epoch))
    lines += [f"OBJECT_NAME = {name}", f"OBJECT_ID = {name}", "TIME_SYSTEM = TAI", "",
              f"EPOCH = {_iso(epoch, traj.t[k])}", "",
              "QUAT_START", f"COMMENT state at t = {traj.t[k]:.17g} s", "REF_FRAME_A = EME2000",
              "REF_FRAME_B = SC_BODY_1",
              *(f"{n} = {_f(v)}" for n, v in zip(("Q1", "Q2", "Q3", "QC"), q, strict=True)), "QUAT_STOP", "",
              "ANGVEL_START", "REF_FRAME_A = EME2000", "REF_FRAME_B = SC_BODY_1", "ANGVEL_FRAME = SC_BODY_1",
              *(f"ANGVEL_{n} = {_f(v)} [deg/s]" for n, v in zip("XYZ", w, strict=True)), "ANGVEL_STOP", "",
              "INERTIA_START", "COMMENT principal axes of the body frame", *_inertia_lines(case), "INERTIA_STOP"]
    for p in _phases(case):
        if p["body"] is None:
            continue
        lines += ["", "MAN_START", f"COMMENT {p['name']}", f"MAN_EPOCH_START = {_iso(epoch, p['start'])}",
                  f"MAN_DURATION = {_f(p['duration'])} [s]", "MAN_REF_FRAME = SC_BODY_1",
                  *(f"MAN_TOR_{n} = {_f(v)} [N*m]" for n, v in zip("XYZ", p["body"], strict=True)), "MAN_STOP"]
    return "\n".join(lines) + "\n"


def _cov_block(nominal, batch) -> tuple[list[str], float]:
    """COV block lines from a dispersion's full grids (K samples x N times) about the nominal, and the largest
    cross-correlation left out."""
    from scipy.spatial.transform import Rotation

    if np.shape(batch.R_NB)[1] != nominal.t.size or not np.array_equal(batch.t, nominal.t):
        raise CaseError("-o .acm: the dispersion must be solved on the case's output times (not --final)")
    ok = np.asarray(batch.ok, bool)
    if ok.sum() < 2:
        raise CaseError("-o .acm: a covariance needs at least two solved samples")
    R = np.asarray(batch.R_NB)[ok]
    W = np.asarray(batch.omega)[ok]
    K, N = R.shape[:2]
    rel = np.einsum("nji,knjl->knil", nominal.R_NB, R)  # R_nom^T R_sample
    dth = Rotation.from_matrix(rel.reshape(-1, 3, 3)).as_rotvec().reshape(K, N, 3) * _DEG
    dw = (W - nominal.omega[None]) * _DEG
    x = np.concatenate([dth, dw], axis=2)  # (K, N, 6)
    var = x.var(axis=0, ddof=1)
    xc = x - x.mean(axis=0)
    cov = np.einsum("kni,knj->nij", xc, xc) / (K - 1)
    s = np.sqrt(np.maximum(np.einsum("nii->ni", cov), 1e-300))
    rho = cov / (s[:, :, None] * s[:, None, :])
    off = np.abs(rho - np.eye(6)[None]).max() if N else 0.0
    lines = ["COV_START",
             f"COMMENT {K} samples: variances about their mean of the attitude error (rotation vector of "
             f"R_nominal^T R_sample, body axes, deg**2) and of the rate error ((deg/s)**2); cross-correlations are "
             f"not carried (the largest is {off:.3f})",
             # (COV_ID is optional; ccsds-ndm-py refuses it)
             "COV_BASIS = SIMULATED", "COV_REF_FRAME = SC_BODY_1", "COV_TYPE = ANGLE_ANGVEL"]
    lines += [" ".join([f"{t:.17g}", *map(_f, v)]) for t, v in zip(nominal.t, var, strict=True)]
    return lines + ["COV_STOP"], float(off)


def acm_text(traj, case, *, epoch: str = EPOCH, dispersion=None) -> str:
    """ACM KVN text of a result (module docstring); ``dispersion``: a :class:`~rigidspin.batch.Batch` of the
    same case on the same output times (its covariance block)."""
    _check_finite(traj)
    t = traj.t
    keep = np.concatenate([[True], np.diff(t) != 0])  # a repeated output time once (ACM times increase)
    q = continuous_quaternions(traj.R_NB)
    w = traj.omega * _DEG
    if case.segments:
        from ..timeline import _times_of

        groups = [(k, g[keep[g]]) for k, g in enumerate(_times_of(case))]
    else:
        groups = [(0, np.flatnonzero(keep))]
    groups = [(k, g) for k, g in groups if g.size]  # (a segment with no output time has no ATT block)
    phases = _phases(case)
    elements = ["ATT"] * len(groups) + ["PHYS"] + (["COV"] if dispersion is not None else []) + ["MAN"] * len(phases)
    name = _name(traj)
    lines = _header("ACM", _comments(traj, case, epoch))
    lines += ["META_START", f"OBJECT_NAME = {name}", "TIME_SYSTEM = TAI", f"EPOCH_TZERO = {_iso(epoch, 0.0)}",
              f"ACM_DATA_ELEMENTS = {', '.join(elements)}", f"START_TIME = {t[0]:.17g}", f"STOP_TIME = {t[-1]:.17g}",
              "META_STOP", ""]
    segs = traj.extra.get("segments") or []
    for j, (k, g) in enumerate(groups):
        label = (f"{segs[k]['name'] or 'segment ' + str(segs[k]['index'])}: {segs[k]['solution']} "
                 f"({segs[k]['method']})") if case.segments and k < len(segs) else f"{traj.solution} ({traj.method})"
        lines += ["ATT_START", f"COMMENT {label}", f"ATT_ID = ATT_{j + 1}"]
        if j:
            lines.append(f"ATT_PREV_ID = ATT_{j}")
        lines += ["ATT_BASIS = SIMULATED", "REF_FRAME_A = EME2000", "REF_FRAME_B = SC_BODY_1", "NUMBER_STATES = 7",
                  "ATT_TYPE = QUATERNION", "RATE_TYPE = ANGVEL"]
        lines += [" ".join([f"{t[i]:.17g}", *map(_f, q[i]), *map(_f, w[i])]) for i in g]
        lines += ["ATT_STOP", ""]
    lines += ["PHYS_START", "COMMENT principal axes of the body frame"]
    m = case.mass if case.mass is not None else next((sg.mass for sg in case.segments or () if sg.mass), None)
    if m is not None:
        lines.append(f"WET_MASS = {_f(m)} [kg]")
    lines += [*_inertia_lines(case), "PHYS_STOP", ""]
    if dispersion is not None:
        cov, _ = _cov_block(traj, dispersion)
        lines += cov + [""]
    for j, p in enumerate(phases):
        if p["body"] is not None:
            what = "torque " + " ".join(f"{v:.17g}" for v in p["body"]) + " N*m (body frame)"
        else:
            mag, rate, ph = p["rotating"]
            what = f"rotating transverse torque {mag:.17g} N*m at {rate:.17g} rad/s, phase {ph:.17g} rad"
        end = p["start"] + p["duration"]
        iw = int(np.searchsorted(t, end, side="right")) - 1
        lines += ["MAN_START", f"COMMENT {p['name']}: {what}", f"MAN_ID = MAN_{j + 1}",
                  "MAN_PURPOSE = SPIN_RATE_ADJUST" if p["body"] is None or abs(p["body"][2]) > 0 else
                  "MAN_PURPOSE = ATT_ADJUST",
                  # (units are optional; without them ccsds-ndm-py reads the relative times too)
                  f"MAN_BEGIN_TIME = {p['start']:.17g}", f"MAN_DURATION = {p['duration']:.17g}",
                  "ACTUATOR_USED = TORQUE"]
        if iw >= 0 and abs(t[iw] - end) <= 1e-9 * max(1.0, end):
            lines.append(f"TARGET_SPINRATE = {_f(w[iw, 2])} [deg/s]")
        lines += ["MAN_STOP", ""]
    return "\n".join(lines).rstrip() + "\n"


def _write(path, text: str) -> Path:
    p = Path(path)
    try:
        p.write_text(text, encoding="ascii", errors="replace")
    except OSError as exc:
        raise CaseError(f"-o {path}: cannot write ({exc.strerror or exc})") from None
    return p


def write_apm(path: str | Path, traj, case, *, index: int = -1, epoch: str = EPOCH) -> Path:
    """Write :func:`apm_text` to ``path``; returns the path."""
    return _write(path, apm_text(traj, case, index=index, epoch=epoch))


def write_acm(path: str | Path, traj, case, *, epoch: str = EPOCH, dispersion=None) -> Path:
    """Write :func:`acm_text` to ``path``; returns the path."""
    return _write(path, acm_text(traj, case, epoch=epoch, dispersion=dispersion))


# ---------------------------------------------------------------------------------------------------- readers
_VALUE = re.compile(r"^\s*([A-Z0-9_]+)\s*=\s*(.*?)\s*(?:\[([^\]]*)\])?\s*$")


def _kvn(path) -> tuple[str, list[tuple[int, str, str, str | None]]]:
    p = Path(path)
    where, text = str(p), read_text(p)
    out = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("COMMENT"):
            out.append((n, "COMMENT", line[7:].strip(), None))
            continue
        m = _VALUE.match(line)
        out.append((n, m.group(1), m.group(2), m.group(3)) if m else (n, "", line, None))
    return where, out


def _num(where: str, n: int, key: str, v: str) -> float:
    try:
        return float(v)
    except ValueError:
        raise CaseError(f"{where}: line {n}: {key}: not a number: {v!r}") from None


_ANGVEL_UNIT = {None: 1.0 / _DEG, "deg/s": 1.0 / _DEG, "rad/s": 1.0}


@dataclass(frozen=True)
class APM:
    """An APM read by :func:`read_apm`: ``t`` (s from the epoch), ``R_NB``, ``omega`` (body, rad/s), ``inertia``
    (3x3, kg m^2) and ``maneuvers`` (start s, duration s, torque N m in the body frame), ``meta``."""

    t: float
    R_NB: NDArray[np.float64]
    omega: NDArray[np.float64] | None
    inertia: NDArray[np.float64] | None
    maneuvers: list[dict[str, Any]] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)


def read_apm(path: str | Path, *, t0: str = EPOCH) -> APM:
    """Read an APM written with rigidspin's conventions (frames EME2000 -> SC_BODY_1, A2B quaternion); ``t0`` the
    ISO TAI instant of t = 0. CaseError naming the keyword and line for anything it cannot take."""
    where, rows = _kvn(path)
    if not rows or rows[0][1] != "CCSDS_APM_VERS":
        raise CaseError(f"{where}: not an APM: the first keyword must be CCSDS_APM_VERS")
    base = iso_seconds(t0)
    block, vals, comments, mans = None, {}, [], []
    cur: dict[str, Any] = {}
    for n, k, v, unit in rows:
        if k == "COMMENT":
            comments.append(v)
            continue
        if k == "" and v.endswith("_START"):
            block, cur = v[:-6], {}
            continue
        if k == "" and v.endswith("_STOP"):
            if block == "MAN":
                mans.append(cur)
            else:
                vals[block] = cur
            block = None
            continue
        if k == "":
            raise CaseError(f"{where}: line {n}: expected KEYWORD = value, got {v[:60]!r}")
        target = cur if block else vals.setdefault("", {})
        target[k] = (n, v, unit)
    top = vals.get("", {})
    if "EPOCH" not in top:
        raise CaseError(f"{where}: keyword EPOCH is missing")
    t = float(iso_seconds(top["EPOCH"][1]) - base)
    if "QUAT" not in vals:
        raise CaseError(f"{where}: no QUAT_START ... QUAT_STOP block")
    qb = vals["QUAT"]
    for key in ("REF_FRAME_A", "REF_FRAME_B", "Q1", "Q2", "Q3", "QC"):
        if key not in qb:
            raise CaseError(f"{where}: quaternion block: keyword {key} is missing")
    if not qb["REF_FRAME_B"][1].upper().startswith("SC_BODY") or qb["REF_FRAME_A"][1].upper().startswith("SC_BODY"):
        raise CaseError(f"{where}: line {qb['REF_FRAME_A'][0]}: only REF_FRAME_A inertial, REF_FRAME_B = SC_BODY_n "
                        "is read")
    q = np.array([_num(where, *qb[k][:1], k, qb[k][1]) for k in ("Q1", "Q2", "Q3", "QC")])
    _, R, _, _ = check_trajectory(np.array([t]), q[None], None, kind="quaternion", where=where)
    omega = None
    if "ANGVEL" in vals:
        ab = vals["ANGVEL"]
        if not ab.get("ANGVEL_FRAME", (0, ""))[1].upper().startswith("SC_BODY"):
            raise CaseError(f"{where}: angular velocity block: only ANGVEL_FRAME = SC_BODY_n is read")
        omega = np.array([_num(where, ab[k][0], k, ab[k][1]) * _ANGVEL_UNIT.get(ab[k][2], np.nan)
                          for k in ("ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z")])
    inertia = None
    if "INERTIA" in vals:
        ib = vals["INERTIA"]
        inertia = _inertia_matrix({k: _num(where, ib[k][0], k, ib[k][1]) for k in _INERTIA_KEYS})
    maneuvers = [{"start": float(iso_seconds(m["MAN_EPOCH_START"][1]) - base),
                  "duration": _num(where, m["MAN_DURATION"][0], "MAN_DURATION", m["MAN_DURATION"][1]),
                  "torque": np.array([_num(where, m[k][0], k, m[k][1]) for k in ("MAN_TOR_X", "MAN_TOR_Y",
                                                                                   "MAN_TOR_Z")])}
                 for m in mans]
    return APM(t=t, R_NB=R[0], omega=omega, inertia=inertia, maneuvers=maneuvers,
               meta={"comments": comments, **{k: v[1] for k, v in top.items()}})


def read_acm(path: str | Path) -> TrajectoryData:
    """Read an ACM's quaternion/angular-velocity ``ATT`` blocks (rigidspin's conventions, relative times) into a
    trajectory; ``meta`` holds the inertia (``inertia``, 3x3), the covariance diagonals (``cov_t``, ``cov``:
    rad^2 and (rad/s)^2), the maneuvers and the comments."""
    where, rows = _kvn(path)
    if not rows or rows[0][1] != "CCSDS_ACM_VERS":
        raise CaseError(f"{where}: not an ACM: the first keyword must be CCSDS_ACM_VERS")
    block = None
    cur: dict[str, Any] = {}
    data: list = []
    atts, covs, mans, phys, meta, comments = [], [], [], {}, {}, []
    for n, k, v, unit in rows:
        if k == "COMMENT":
            comments.append(v)
            continue
        if k == "" and re.fullmatch(r"[A-Z]+_START", v):
            block, cur, data = v[:-6], {}, []
            continue
        if k == "" and re.fullmatch(r"[A-Z]+_STOP", v):
            if block == "ATT":
                atts.append((cur, data))
            elif block == "COV":
                covs.append((cur, data))
            elif block == "MAN":
                mans.append(cur)
            elif block == "PHYS":
                phys = cur
            elif block == "META":
                meta = cur
            block = None
            continue
        if k == "" and block in ("ATT", "COV"):
            data.append((n, v.split()))
            continue
        if k == "":
            raise CaseError(f"{where}: line {n}: expected KEYWORD = value, got {v[:60]!r}")
        cur[k] = (n, v, unit)
    if not atts:
        raise CaseError(f"{where}: no ATT_START ... ATT_STOP block")
    ts, qs, ws, lines = [], [], [], []
    for hdr, d in atts:
        for key, want in (("ATT_TYPE", "QUATERNION"), ("RATE_TYPE", "ANGVEL")):
            if hdr.get(key, (0, ""))[1].upper() != want:
                raise CaseError(f"{where}: ATT block: {key} must be {want} (rigidspin's attitude history)")
        if not hdr.get("REF_FRAME_B", (0, ""))[1].upper().startswith("SC_BODY"):
            raise CaseError(f"{where}: ATT block: only REF_FRAME_B = SC_BODY_n is read")
        for n, parts in d:
            if len(parts) != 8:
                raise CaseError(f"{where}: line {n}: {len(parts)} fields, a quaternion/angvel state needs a time "
                                "and 7 values")
            x = [_num(where, n, "ATT data", p) for p in parts]
            ts.append(x[0])
            qs.append(x[1:5])
            ws.append(np.array(x[5:]) / _DEG)
            lines.append(n)
    t, R, omega, q = check_trajectory(np.array(ts), np.array(qs), np.array(ws), kind="quaternion",
                                      rows=np.array(lines), where=where,
                                      names={"t": ["time"], "attitude": ["Q1", "Q2", "Q3", "QC"],
                                             "omega": ["ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z"]})
    out: dict[str, Any] = {"comments": comments, "metadata": {k: v[1] for k, v in meta.items()}}
    if phys:
        g = {k: float(phys[k][1]) for k in _INERTIA_KEYS if k in phys}
        if len(g) == 6:
            out["inertia"] = _inertia_matrix(g)
        if "WET_MASS" in phys:
            out["mass"] = float(phys["WET_MASS"][1])
    if covs:
        hdr, d = covs[0]
        arr = np.array([[_num(where, n, "COV data", p) for p in parts] for n, parts in d])
        out["cov_t"] = arr[:, 0]
        out["cov"] = arr[:, 1:] / _DEG**2
    out["maneuvers"] = [{"start": float(m["MAN_BEGIN_TIME"][1]), "duration": float(m["MAN_DURATION"][1])}
                        for m in mans if "MAN_BEGIN_TIME" in m and "MAN_DURATION" in m]
    return TrajectoryData(t=t, R_NB=R, omega=omega, quaternion=q, meta=out, format="acm", rows=np.array(lines))
