"""Readers and writers of trajectory files: CCSDS AEM (KVN), CSV and NPZ with metadata, rigidspin JSON.

One place for outside formats, used by ``solve -o``, ``reference export`` and
``score``. Every reader returns a :class:`TrajectoryData` in rigidspin's
conventions (``R_NB`` body to inertial, omega in body components, rad/s,
times in s) after the checks of :func:`check_trajectory`: a missing column,
a missing unit, NaN, decreasing times, a repeated time with another state, a non-unit
quaternion or a non-orthonormal matrix is refused with a
:class:`~rigidspin.case.CaseError` that names the column and the row.

Example::

    from rigidspin.formats import read_trajectory, write_trajectory
    write_trajectory("ref.aem", traj, meta={"reference": "RS-THM2-OBLATE-ALONG"})
    data = read_trajectory("ref.aem")      # .t, .R_NB, .omega, .meta
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..case import CaseError
from ._common import DCM_TOL, QUATERNION_TOL, TrajectoryData, check_trajectory, continuous_quaternions
from .aem import EPOCH, aem_text, read_aem, write_aem
from .table import csv_text, read_csv, read_npz, write_csv, write_npz

__all__ = [
    "TrajectoryData",
    "check_trajectory",
    "continuous_quaternions",
    "read_trajectory",
    "write_trajectory",
    "trajectory_text",
    "format_of",
    "read_aem",
    "write_aem",
    "aem_text",
    "read_csv",
    "write_csv",
    "csv_text",
    "read_npz",
    "write_npz",
    "read_json",
    "EPOCH",
    "FORMATS",
    "QUATERNION_TOL",
    "DCM_TOL",
]

#: Formats by file extension.
FORMATS = {".aem": "aem", ".csv": "csv", ".npz": "npz", ".json": "json"}
#: Formats :func:`read_trajectory` also reads (by extension), written from a case rather than a trajectory.
_READ_ONLY = {".acm": "acm", ".bc": "ck"}


def format_of(path: str | Path, fmt: str | None = None) -> str:
    """``fmt`` if given, else the format of ``path``'s extension (CaseError for an unknown one)."""
    if fmt is not None:
        if fmt not in FORMATS.values():
            raise CaseError(f"--format: {fmt!r} is not one of {', '.join(FORMATS.values())}")
        return fmt
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise CaseError(f"{path}: unknown extension {suffix or '(none)'!r}; use one of {', '.join(FORMATS)} "
                        "or say --format")
    return FORMATS[suffix]


def read_json(path: str | Path, *, quaternion_tol: float = QUATERNION_TOL) -> TrajectoryData:
    """Read rigidspin's trajectory JSON (``Trajectory.to_json``; SI by its contract) or any JSON object with
    ``t``, ``quaternion`` (scalar-last) or ``R_NB``, ``omega`` and ``units`` (``{"t": "s", "omega": "rad/s"}``)."""
    from .table import OMEGA_UNITS, TIME_UNITS

    p = Path(path)
    where = str(p)
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise CaseError(f"{where}: cannot read ({exc.strerror or exc})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CaseError(f"{where}: not valid JSON ({exc})") from None
    if not isinstance(d, dict):
        raise CaseError(f"{where}: expected a JSON object with t, quaternion or R_NB, omega")
    ours = "solution" in d and "method" in d  # rigidspin's own output: SI by CASES.md
    units = d.get("units", {"t": "s", "omega": "rad/s"} if ours else None)
    if not isinstance(units, dict) or "t" not in units:
        raise CaseError(f"{where}: key 'units': no units given "
                        '(e.g. "units": {"t": "s", "omega": "rad/s"})')
    if units["t"] not in TIME_UNITS:
        raise CaseError(f"{where}: units.t: {units['t']!r} is not one of {', '.join(TIME_UNITS)}")
    if "t" not in d:
        raise CaseError(f"{where}: key 't' is missing")
    # rigidspin's JSON carries both; its R_NB is the primary attitude
    if "R_NB" in d:
        kind, att = "dcm", d["R_NB"]
    elif "quaternion" in d:
        kind, att = "quaternion", d["quaternion"]
    else:
        raise CaseError(f"{where}: key 'quaternion' (or 'R_NB') is missing")
    omega = None
    if "omega" in d:
        u = units.get("omega")
        if u not in OMEGA_UNITS:
            raise CaseError(f"{where}: units.omega: {u!r} is not one of {', '.join(OMEGA_UNITS)} (no unit given?)")
        omega = _floats(d["omega"], where, "omega") * OMEGA_UNITS[u]
    t = _floats(d["t"], where, "t") * TIME_UNITS[units["t"]]
    t, R, omega, q = check_trajectory(t, _floats(att, where, "R_NB" if kind == "dcm" else "quaternion"), omega,
                                      kind=kind, where=where, quaternion_tol=quaternion_tol,
                                      names={"t": ["t"], "omega": ["omega[0]", "omega[1]", "omega[2]"],
                                             "attitude": [f"{'R_NB' if kind == 'dcm' else 'quaternion'}[{i}]"
                                                          for i in range(9 if kind == "dcm" else 4)]})
    meta = {k: v for k, v in d.items() if k not in ("t", "omega", "R_NB", "quaternion", "velocity", "euler312",
                                                    "error_bound")}
    return TrajectoryData(t=t, R_NB=R, omega=omega, quaternion=q, meta=meta, format="json")


def _floats(x: Any, where: str, key: str) -> np.ndarray:
    try:
        # JSON null (rigidspin writes NaN as null) becomes NaN, which the checks then name
        return np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise CaseError(f"{where}: key {key!r}: not an array of numbers") from None


def read_trajectory(path: str | Path, *, fmt: str | None = None, t0: str | None = None,
                    quaternion_tol: float = QUATERNION_TOL) -> TrajectoryData:
    """Read a trajectory file of any supported format (by extension unless ``fmt``).

    Parameters
    ----------
    path : str or Path
        ``.aem`` (CCSDS AEM, KVN), ``.csv``, ``.npz`` or ``.json`` (rigidspin's output); also ``.acm``
        (CCSDS ACM, :func:`~rigidspin.formats.adm.read_acm`) and ``.bc`` (a SPICE CK written by rigidspin,
        :func:`~rigidspin.formats.ck.read_ck`).
    fmt : {"aem", "csv", "npz", "json"}, optional
        Overrides the extension.
    t0 : str, optional
        AEM only: ISO epoch of ``t = 0`` (default the file's ``rigidspin_epoch`` comment, else
        :data:`EPOCH`).
    quaternion_tol : float
        Largest accepted departure of a quaternion's norm from 1.

    Raises
    ------
    CaseError
        Any refusal, naming the column / keyword and the row / line.
    """
    # an ACM or a CK is written from a case (solve -o, rigidspin.formats.adm / .ck), never by write_trajectory
    f = _READ_ONLY.get(Path(path).suffix.lower()) if fmt is None else None
    f = f or format_of(path, fmt)
    if not Path(path).is_file():
        raise CaseError(f"{path}: no such file")
    if f == "acm":
        from .adm import read_acm

        return read_acm(path)
    if f == "ck":
        from .ck import read_ck

        return read_ck(path)
    if f == "aem":
        return read_aem(path, t0=t0, quaternion_tol=quaternion_tol)
    if f == "csv":
        return read_csv(path, quaternion_tol=quaternion_tol)
    if f == "npz":
        return read_npz(path, quaternion_tol=quaternion_tol)
    return read_json(path, quaternion_tol=quaternion_tol)


def trajectory_text(traj, fmt: str, meta: dict[str, Any] | None = None, *, epoch: str = EPOCH) -> str:
    """Text of a Trajectory in a text format (``aem``, ``csv``, ``json``); ``meta`` goes into the header;
    ``epoch`` (AEM): the TAI calendar instant of t = 0."""
    if fmt == "aem":
        left = [n for n, present in (("velocity", traj.velocity is not None), ("euler312", traj.euler312 is not None),
                                     ("error bounds", bool(traj.error_bound)), ("warnings", bool(traj.warnings)))
                if present]
        if left:  # AEM carries the attitude and the body rate: say what else the result had
            meta = {**(meta or {}), "not_in_this_file": ", ".join(left) + " (an AEM carries attitude and angular "
                    "velocity only; -o .json, .csv or .npz carry every part)"}
        return aem_text(traj.t, traj.R_NB, traj.omega, meta, object_name=(meta or {}).get("reference", traj.case_name),
                        epoch=epoch)
    if fmt == "csv":
        return csv_text(traj.t, traj.R_NB, traj.omega, meta)
    if fmt == "json":
        d = traj.to_dict()
        d["units"] = {"t": "s", "omega": "rad/s"}
        if meta:
            d["meta"] = meta
        return json.dumps(d, allow_nan=False)
    raise CaseError(f"--format: {fmt!r} is not a text format (aem, csv, json)")


#: Units of the error bounds (as in the JSON and CSV outputs).
_BOUND_UNITS = {"omega": "rad/s", "attitude": "rad", "velocity": "m/s"}


def _result_arrays(traj) -> dict[str, Any]:
    """Every array of a result beyond t, attitude and omega, with units (NPZ carries what JSON and CSV do):
    ``velocity`` (m/s), ``euler312`` (rad), ``error_bound_<part>`` (NaN where unknown)."""
    arrays: dict[str, Any] = {}
    units: dict[str, str] = {}
    if traj.velocity is not None:
        arrays["velocity"], units["velocity"] = traj.velocity, "m/s"
    if traj.euler312 is not None:
        arrays["euler312"], units["euler312"] = traj.euler312, "rad"
    for part, b in traj.error_bound.items():
        arrays[f"error_bound_{part}"] = np.asarray(b, dtype=float)
        units[f"error_bound_{part}"] = _BOUND_UNITS.get(part, "-")
    return {"arrays": arrays, "units": units}


def _result_meta(traj) -> dict[str, Any]:
    """The result's descriptive fields (as in its JSON), for the NPZ's meta."""
    d = {"method": traj.method, "exact_parts": list(traj.exact_parts), "reason": traj.reason,
         "warnings": list(traj.warnings)}
    for k, v in traj.extra.items():
        try:
            json.dumps(v, allow_nan=False)
        except (TypeError, ValueError):
            continue  # an array or a non-finite figure: not metadata
        d[k] = v
    return d


def write_trajectory(path: str | Path, traj, *, fmt: str | None = None, meta: dict[str, Any] | None = None,
                     epoch: str = EPOCH) -> Path:
    """Write a :class:`~rigidspin.trajectory.Trajectory` as AEM, CSV, NPZ or JSON (by extension unless ``fmt``).

    ``meta`` (the reference's metadata, the case, ...) goes into the file's header. Returns the path.
    Raises CaseError naming the option when the file cannot be written.
    """
    f = format_of(path, fmt)
    p = Path(path)
    m = dict(meta or {})
    if "rigidspin_version" not in m:
        from .. import __version__

        m = {"rigidspin_version": __version__, "case": traj.case_name, "solution": traj.solution, **m}
    for sg in traj.extra.get("segments") or []:  # a timeline: one line per phase (the AEM's COMMENTs, a CSV's #)
        m[f"segment_{sg['index']}"] = (f"{sg['name'] or 'segment ' + str(sg['index'])}: t = {sg['start']:.17g} .. "
                                       f"{sg['end']:.17g} s, {sg['method']} ({sg['solution']})")
    try:
        if f == "npz":
            write_npz(p, traj.t, traj.R_NB, traj.omega, {**_result_meta(traj), **m}, **_result_arrays(traj))
        else:
            p.write_text(trajectory_text(traj, f, m, epoch=epoch), encoding="utf-8")
    except OSError as exc:
        raise CaseError(f"-o {path}: cannot write ({exc.strerror or exc})") from None
    return p
