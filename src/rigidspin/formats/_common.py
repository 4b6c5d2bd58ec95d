"""What every reader returns, and the checks every trajectory passes before it is scored."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..case import CaseError
from ..rotations import continuous_quaternions, dcm_from_quaternion

__all__ = ["TrajectoryData", "check_trajectory", "continuous_quaternions", "QUATERNION_TOL", "DCM_TOL"]

#: Largest accepted departure of a quaternion's norm from 1.
QUATERNION_TOL = 1e-6
#: Largest accepted departure of a DCM from orthonormality, max |R^T R - I|.
DCM_TOL = 1e-6


@dataclass(frozen=True, eq=False)
class TrajectoryData:
    """A trajectory read from a file (or given as arrays), in rigidspin's conventions.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times, s.
    R_NB : ndarray, shape (N, 3, 3)
        Attitude, maps body to inertial components.
    omega : ndarray, shape (N, 3) or None
        Body rate of B relative to N in body components, rad/s (None when the file has none).
    quaternion : ndarray, shape (N, 4) or None
        The quaternions as given (scalar-last after the file's column names were applied, not
        normalised), when the attitude came as quaternions; kept for the convention checks.
    meta : dict
        The file's metadata (header comments, NPZ/JSON ``meta``, AEM keywords).
    format : str
        ``csv``, ``npz``, ``aem``, ``json`` or ``arrays``.
    rows : ndarray of int, shape (N,) or None
        The file's line number of each row (text formats), for messages.
    """

    t: NDArray[np.float64]
    R_NB: NDArray[np.float64]
    omega: NDArray[np.float64] | None
    quaternion: NDArray[np.float64] | None = None
    meta: dict[str, Any] = field(default_factory=dict)
    format: str = "arrays"
    rows: NDArray[np.int64] | None = None


def meta_lines(meta: dict[str, Any], prefix: str) -> list[str]:
    """``prefix + "key: value"`` lines of ``meta`` (non-strings as JSON, on one line): the inverse of
    :func:`parse_meta`, for a CSV's ``# `` header and an AEM's ``COMMENT `` lines."""
    out = []
    for k, v in meta.items():
        text = v if isinstance(v, str) else json.dumps(v, allow_nan=False)
        out.append(f"{prefix}{k}: {' '.join(str(text).split())}")
    return out


def parse_meta(lines) -> dict[str, Any]:
    """``key: value`` header lines (a CSV's ``#`` comments without the ``#``, an AEM's COMMENT texts) as a
    dict; values that start with ``{`` or ``[`` are read as JSON where they parse."""
    meta: dict[str, Any] = {}
    for line in lines:
        body = line.strip()
        if ":" not in body:
            continue
        k, v = body.split(":", 1)
        v = v.strip()
        try:
            meta[k.strip()] = json.loads(v) if v[:1] in "{[" else v
        except json.JSONDecodeError:
            meta[k.strip()] = v
    return meta


def read_text(p: Path) -> str:
    """The UTF-8 text of a file, or a CaseError naming the file and why it cannot be read."""
    try:
        return p.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(f"{p}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise CaseError(f"{p}: not a UTF-8 text file (byte {exc.start})") from None


def _where(k: int, rows) -> str:
    return f"row {k + 1}" + (f" (line {int(rows[k])})" if rows is not None else "")


def check_trajectory(t, attitude, omega, *, kind: str, names: dict[str, list[str]] | None = None, rows=None,
                     quaternion_tol: float = QUATERNION_TOL, dcm_tol: float = DCM_TOL, where: str = ""):
    """Validate arrays; return ``(t, R_NB, omega, quaternion_or_None)`` or raise CaseError naming row and column.

    ``attitude`` is quaternions (N, 4) scalar-last (``kind="quaternion"``) or matrices R_NB (N, 3, 3)
    (``kind="dcm"``). ``names`` maps ``t``, ``attitude`` and ``omega`` to the column names used in messages.
    """
    pre = f"{where}: " if where else ""
    names = names or {}
    tn = names.get("t", ["t"])
    an = names.get("attitude", ["qx", "qy", "qz", "qw"] if kind == "quaternion" else
                   [f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)])
    wn = names.get("omega", ["omega1", "omega2", "omega3"])
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise CaseError(f"{pre}column {tn[0]!r}: need a non-empty 1-D array of times, got shape {t.shape}")
    n = t.size
    att = np.asarray(attitude, dtype=float)
    want = (n, 4) if kind == "quaternion" else (n, 3, 3)
    if att.shape != want:
        raise CaseError(f"{pre}attitude ({', '.join(an)}): expected shape {want}, got {att.shape}")
    if omega is not None:
        omega = np.asarray(omega, dtype=float)
        if omega.shape != (n, 3):
            raise CaseError(f"{pre}omega ({', '.join(wn)}): expected shape {(n, 3)}, got {omega.shape}")
    flat = att.reshape(n, -1)
    for arr, cols in ((t[:, None], tn), (flat, an), (omega, wn)):
        if arr is None:
            continue
        bad = ~np.isfinite(arr)
        if bad.any():
            k, j = np.argwhere(bad)[0]
            raise CaseError(f"{pre}{_where(int(k), rows)}, column {cols[int(j)]!r}: {arr[k, j]} is not a finite number")
    if np.any(t < 0):
        k = int(np.flatnonzero(t < 0)[0])
        raise CaseError(f"{pre}{_where(k, rows)}, column {tn[0]!r}: t = {float(t[k])!r} s is before the initial state "
                        "at t = 0")
    dt = np.diff(t)
    if np.any(dt < 0):
        k = int(np.flatnonzero(dt < 0)[0]) + 1
        raise CaseError(f"{pre}{_where(k, rows)}, column {tn[0]!r}: t = {float(t[k])!r} s is before the "
                        f"previous row's t = {float(t[k - 1])!r} s (times go backwards; they must not decrease)")
    # a repeated output time is valid (cases allow it), but it must repeat the same state
    for k in np.flatnonzero(dt == 0) + 1:
        same = np.max(np.abs(flat[k] - flat[k - 1])) <= 1e-12
        if omega is not None:
            scale = max(float(np.max(np.abs(omega[k - 1]))), 1e-300)
            same = same and float(np.max(np.abs(omega[k] - omega[k - 1]))) <= 1e-12 * scale
        if not same:
            raise CaseError(f"{pre}{_where(int(k), rows)}, column {tn[0]!r}: t = {float(t[k])!r} s repeats the "
                            "previous row's time with a different state (a repeated time must repeat its state)")
    q = None
    if kind == "quaternion":
        q = att
        off = np.abs(np.linalg.norm(q, axis=1) - 1.0)
        if np.any(off > quaternion_tol):
            k = int(np.argmax(off > quaternion_tol))
            raise CaseError(f"{pre}{_where(k, rows)}, quaternion ({', '.join(an)}): norm {np.linalg.norm(q[k]):.12g} "
                            f"is off unit length by {off[k]:.3g} (tolerance {quaternion_tol:g}); normalise it")
        R = dcm_from_quaternion(q)
    else:
        R = att
        err = np.max(np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)), axis=(1, 2))
        if np.any(err > dcm_tol):
            k = int(np.argmax(err > dcm_tol))
            raise CaseError(f"{pre}{_where(k, rows)}, dcm ({', '.join(an)}): not orthonormal, |R^T R - I| = "
                            f"{err[k]:.3g} (tolerance {dcm_tol:g})")
        det = np.linalg.det(R)
        if np.any(det < 0):
            k = int(np.argmax(det < 0))
            raise CaseError(f"{pre}{_where(k, rows)}, dcm ({', '.join(an)}): determinant {det[k]:.6g}, "
                            "a reflection, not a rotation")
    return t, R, omega, q


