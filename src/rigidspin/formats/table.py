"""CSV and NPZ trajectories with their metadata.

CSV layout (written by :func:`write_csv`, read by :func:`read_csv`)::

    # rigidspin trajectory
    # key: value                  (one line each; `case` and `accuracy` are JSON)
    t [s],qx [1],qy [1],qz [1],qw [1],omega1 [rad/s],omega2 [rad/s],omega3 [rad/s]
    0,0.1,...                     (17 significant digits)

A column's unit is in brackets after its name. Recognised columns: ``t``
(``s``); the attitude as quaternion ``qx qy qz qw`` (or CCSDS ``q1 q2 q3 qc``,
any order: the names say which is the scalar) or as the matrix ``r11 ... r33``
(``R_NB[i-1, j-1]``); ``omega1 omega2 omega3`` (or ``wx wy wz``) in ``rad/s``,
``deg/s`` or ``rpm``. A header comment ``# attitude: inertial_to_body`` says the
attitude is R_BN instead of R_NB. Times and omega must say their unit.

NPZ: arrays ``t`` (N,), ``quaternion`` (N, 4) scalar-last or ``R_NB``
(N, 3, 3), ``omega`` (N, 3), and ``meta``: a JSON string whose ``units``
gives ``{"t": "s", "omega": "rad/s"}`` (and whose other keys are the same
metadata as the CSV header's).
"""

from __future__ import annotations

import io
import json
import re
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

__all__ = ["write_csv", "read_csv", "write_npz", "read_npz", "csv_text", "OMEGA_UNITS", "TIME_UNITS"]

#: Accepted units of angular rate, as factors to rad/s.
OMEGA_UNITS = {"rad/s": 1.0, "deg/s": np.pi / 180.0, "rpm": 2.0 * np.pi / 60.0}
#: Accepted units of time, as factors to s.
TIME_UNITS = {"s": 1.0}
_DIMENSIONLESS = ("", "1", "-")

_QUAT = {"qx": 0, "qy": 1, "qz": 2, "qw": 3, "q1": 0, "q2": 1, "q3": 2, "qc": 3}
_OMEGA = {"omega1": 0, "omega2": 1, "omega3": 2, "wx": 0, "wy": 1, "wz": 2}
_DCM = {f"r{i}{j}": (i - 1, j - 1) for i in (1, 2, 3) for j in (1, 2, 3)}
_HEAD = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*$")


def _meta_lines(meta: dict[str, Any]) -> list[str]:
    return ["# rigidspin trajectory", *meta_lines(meta, "# ")]


def csv_text(t, R_NB, omega, meta: dict[str, Any] | None = None) -> str:
    """CSV text: metadata comments, a header with units, rows ``t, qx, qy, qz, qw, omega1..3`` (17 digits)."""
    q = continuous_quaternions(np.asarray(R_NB, dtype=float))
    buf = io.StringIO()
    header = "t [s],qx [1],qy [1],qz [1],qw [1],omega1 [rad/s],omega2 [rad/s],omega3 [rad/s]"
    buf.write("\n".join(_meta_lines(dict(meta or {}))) + "\n")
    np.savetxt(buf, np.hstack([np.asarray(t, dtype=float)[:, None], q, np.asarray(omega, dtype=float)]),
               delimiter=",", header=header, comments="", fmt="%.17g")
    return buf.getvalue()


def write_csv(path: str | Path, t, R_NB, omega, meta: dict[str, Any] | None = None) -> Path:
    """Write :func:`csv_text` to ``path``; returns the path."""
    p = Path(path)
    p.write_text(csv_text(t, R_NB, omega, meta), encoding="utf-8")
    return p


def _columns(header: list[str], where: str):
    """Map the header's names to (t index, t factor, attitude kind and indices, omega indices and factor)."""
    parsed = []
    for j, h in enumerate(header):
        m = _HEAD.match(h)
        if not m:
            raise CaseError(f"{where}: header column {j + 1} {h.strip()!r}: not a name with an optional [unit]")
        parsed.append((m.group(1).lower(), None if m.group(2) is None else m.group(2).strip(), h.strip()))
    idx = {name: j for j, (name, _, _) in enumerate(parsed)}

    def unit_of(name: str, table: dict[str, float], what: str) -> float:
        unit = parsed[idx[name]][1]
        if unit is None:
            raise CaseError(f"{where}: column {name!r}: no unit given; write it as '{name} [{next(iter(table))}]' "
                            f"({what} units: {', '.join(table)})")
        if unit not in table:
            raise CaseError(f"{where}: column {name!r}: unit {unit!r} is not one of {', '.join(table)}")
        return table[unit]

    if "t" not in idx:
        raise CaseError(f"{where}: column 't' is missing (header: {', '.join(h for *_, h in parsed)})")
    t_factor = unit_of("t", TIME_UNITS, "time")
    quat = [n for n in idx if n in _QUAT]
    dcm = [n for n in idx if n in _DCM]
    if quat:
        fam = ("qx", "qy", "qz", "qw") if quat[0] in ("qx", "qy", "qz", "qw") else ("q1", "q2", "q3", "qc")
        missing = [n for n in fam if n not in idx]
        if missing:
            raise CaseError(f"{where}: quaternion column {missing[0]!r} is missing (need {', '.join(fam)})")
        kind, att = "quaternion", [idx[n] for n in fam]
        att_names = list(fam)
    elif dcm:
        missing = [n for n in _DCM if n not in idx]
        if missing:
            raise CaseError(f"{where}: dcm column {missing[0]!r} is missing (need r11 ... r33)")
        kind, att = "dcm", [idx[n] for n in _DCM]
        att_names = list(_DCM)
    else:
        raise CaseError(f"{where}: no attitude columns: give qx, qy, qz, qw (or q1, q2, q3, qc) or r11 ... r33")
    for n in att_names:
        u = parsed[idx[n]][1]
        if u is not None and u not in _DIMENSIONLESS:
            raise CaseError(f"{where}: column {n!r}: unit {u!r}, but attitude components are dimensionless ([1])")
    om = [n for n in idx if n in _OMEGA]
    if om:
        fam = ("omega1", "omega2", "omega3") if om[0].startswith("omega") else ("wx", "wy", "wz")
        missing = [n for n in fam if n not in idx]
        if missing:
            raise CaseError(f"{where}: omega column {missing[0]!r} is missing (need {', '.join(fam)})")
        factors = {unit_of(n, OMEGA_UNITS, "angular rate") for n in fam}
        if len(factors) != 1:
            raise CaseError(f"{where}: columns {', '.join(fam)} must share one unit")
        w_idx, w_factor, w_names = [idx[n] for n in fam], factors.pop(), list(fam)
    else:
        w_idx, w_factor, w_names = None, 1.0, []
    return idx["t"], t_factor, kind, att, att_names, w_idx, w_factor, w_names


def _direction(meta: dict[str, Any], where: str) -> bool:
    """True when the file's attitude is inertial -> body (R_BN) and must be transposed."""
    d = str(meta.get("attitude", "body_to_inertial")).strip().lower()
    if d not in ("body_to_inertial", "inertial_to_body"):
        raise CaseError(f"{where}: header 'attitude: {d}': must be body_to_inertial or inertial_to_body")
    return d == "inertial_to_body"


def read_csv(path: str | Path, *, quaternion_tol: float = QUATERNION_TOL) -> TrajectoryData:
    """Read a CSV trajectory (layout in the module docstring), checked row by row.

    Raises
    ------
    CaseError
        Missing columns or units, a non-number, NaN, non-increasing times, a non-unit quaternion or a
        non-orthonormal matrix; the message names the column and the row (and the file's line).
    """
    p = Path(path)
    where, text = str(p), read_text(p)
    lines = text.splitlines()
    comments, k = [], 0
    while k < len(lines) and (lines[k].startswith("#") or not lines[k].strip()):
        comments.append(lines[k])
        k += 1
    if k == len(lines):
        raise CaseError(f"{where}: no header line (t [s], qx, ...) and no data")
    header_line = k + 1
    header = lines[k].split(",")
    ti, tf, kind, att, att_names, wi, wf, w_names = _columns(header, where)
    meta = parse_meta(c.lstrip("#") for c in comments)
    body = [(n + 1, s) for n, s in enumerate(lines[k + 1:], start=k + 1) if s.strip() and not s.startswith("#")]
    if not body:
        raise CaseError(f"{where}: no data rows after the header (line {header_line})")
    rows = np.array([n for n, _ in body])
    try:
        data = np.loadtxt(io.StringIO("\n".join(s for _, s in body)), delimiter=",", ndmin=2, dtype=float)
    except ValueError as exc:
        msg = str(exc)
        m = re.search(r"at row (\d+), column (\d+)", msg)  # numpy: 0-based data row, 1-based column
        at = ""
        if m and int(m.group(1)) < rows.size:
            j = int(m.group(2)) - 1
            col = f", column {header[j].strip()!r}" if 0 <= j < len(header) else ""
            at = f"row {int(m.group(1)) + 1} (line {int(rows[int(m.group(1))])}){col}: "
        raise CaseError(f"{where}: {at}not a table of numbers ({msg.splitlines()[0]})") from None
    if data.shape[1] != len(header):
        raise CaseError(f"{where}: rows have {data.shape[1]} values but the header (line {header_line}) names "
                        f"{len(header)} columns")
    t = data[:, ti] * tf
    attitude = data[:, att] if kind == "quaternion" else data[:, att].reshape(-1, 3, 3)
    omega = None if wi is None else data[:, wi] * wf
    t, R, omega, q = check_trajectory(t, attitude, omega, kind=kind, rows=rows, where=where,
                                      names={"t": ["t"], "attitude": att_names, "omega": w_names or ["omega"]},
                                      quaternion_tol=quaternion_tol)
    if _direction(meta, where):
        R = np.swapaxes(R, -1, -2)
        q = None if q is None else q * np.array([-1.0, -1.0, -1.0, 1.0])
    return TrajectoryData(t=t, R_NB=R, omega=omega, quaternion=q, meta=meta, format="csv", rows=rows)


def write_npz(path: str | Path, t, R_NB, omega, meta: dict[str, Any] | None = None, *,
              arrays: dict[str, Any] | None = None, units: dict[str, str] | None = None) -> Path:
    """Write ``t``, ``quaternion`` (scalar-last), ``R_NB``, ``omega``, any further ``arrays`` (a
    trajectory's ``velocity``, ``euler312``, ``error_bound_<part>``) and ``meta`` (JSON, with the unit of
    every array in ``meta["units"]``: ``units`` adds those of ``arrays``)."""
    p = Path(path)
    m = dict(meta or {})
    m["units"] = {"t": "s", "omega": "rad/s", **(units or {})}
    m.setdefault("conventions_quaternion", "scalar-last [qx, qy, qz, qw] of R_NB (body to inertial)")
    R = np.asarray(R_NB, dtype=float)
    more = {k: np.asarray(v) for k, v in (arrays or {}).items()}
    with open(p, "wb") as fh:
        np.savez(fh, t=np.asarray(t, dtype=float), quaternion=continuous_quaternions(R), R_NB=R,
                 omega=np.asarray(omega, dtype=float), **more, meta=np.array(json.dumps(m, allow_nan=False)))
    return p


def read_npz(path: str | Path, *, quaternion_tol: float = QUATERNION_TOL) -> TrajectoryData:
    """Read an NPZ trajectory (see the module docstring); the same checks as :func:`read_csv`."""
    p = Path(path)
    where = str(p)
    try:
        z = np.load(p, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise CaseError(f"{where}: not a readable .npz file ({exc})") from None
    with z:
        keys = set(z.files)
        if "meta" not in keys:
            raise CaseError(f"{where}: array 'meta' is missing: a JSON string with units = "
                            '{"t": "s", "omega": "rad/s"} (no units given)')
        try:
            meta = json.loads(str(z["meta"]))
        except json.JSONDecodeError as exc:
            raise CaseError(f"{where}: array 'meta': not JSON ({exc})") from None
        units = meta.get("units") if isinstance(meta, dict) else None
        if not isinstance(units, dict) or "t" not in units:
            raise CaseError(f"{where}: meta.units.t: no unit given for the times (e.g. \"s\")")
        if units["t"] not in TIME_UNITS:
            raise CaseError(f"{where}: meta.units.t: {units['t']!r} is not one of {', '.join(TIME_UNITS)}")
        if "t" not in keys:
            raise CaseError(f"{where}: array 't' is missing")
        if "quaternion" in keys:
            kind, att = "quaternion", z["quaternion"]
        elif "R_NB" in keys:
            kind, att = "dcm", z["R_NB"]
        else:
            raise CaseError(f"{where}: array 'quaternion' (or 'R_NB') is missing")
        omega = None
        if "omega" in keys:
            u = units.get("omega")
            if u is None:
                raise CaseError(f"{where}: meta.units.omega: no unit given for omega (rad/s, deg/s or rpm)")
            if u not in OMEGA_UNITS:
                raise CaseError(f"{where}: meta.units.omega: {u!r} is not one of {', '.join(OMEGA_UNITS)}")
            omega = np.asarray(z["omega"], dtype=float) * OMEGA_UNITS[u]
        t = np.asarray(z["t"], dtype=float) * TIME_UNITS[units["t"]]
        names = {"t": ["t"], "attitude": [f"{'quaternion' if kind == 'quaternion' else 'R_NB'}[:, {i}]"
                                          for i in range(4 if kind == "quaternion" else 9)],
                 "omega": [f"omega[:, {i}]" for i in range(3)]}
        t, R, omega, q = check_trajectory(t, att, omega, kind=kind, names=names, where=where,
                                          quaternion_tol=quaternion_tol)
    if _direction(meta, where):
        R = np.swapaxes(R, -1, -2)
        q = None if q is None else q * np.array([-1.0, -1.0, -1.0, 1.0])
    return TrajectoryData(t=t, R_NB=R, omega=omega, quaternion=q, meta=meta, format="npz")
