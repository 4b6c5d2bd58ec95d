"""SPICE C-kernel (type 3) export and read-back (optional extra ``spice``: spiceypy, NAIF's CSPICE).

:func:`write_ck` writes three files a SPICE user loads together (``furnsh`` of each, or of the
meta-kernel-free set in the folder): ``NAME.bc``, the CK (type 3: quaternions and angular velocities with
linear interpolation between records); ``NAME.tsc``, the spacecraft clock (SCLK) kernel its times are in;
``NAME.tf``, a frame kernel defining the body frame (``RIGIDSPIN_BODY`` by default, a CK-based frame
relative to ``J2000``), so that ``pxform("J2000", "RIGIDSPIN_BODY", et)`` works. The CK's comment area
names the other two, the case, the solution and the stated errors.

Times: ET, SCLK and the case's t (a common pitfall, handled here explicitly)
-----------------------------------------------------------------------------
rigidspin's ``t`` counts seconds from ``epoch``, a calendar instant in TAI, as in the AEM export
(:data:`~rigidspin.formats.aem.EPOCH` by default, ``2000-01-01T12:00:00`` TAI). SPICE's ET is TDB seconds
past J2000. The SCLK kernel written here (type 1, parallel time TDB) counts ``t`` itself: one SCLK second is
one second of ``t``, :data:`TICKS_PER_SECOND` ticks, the encoded SCLK of a record is exactly
``t * TICKS_PER_SECOND``. Its coefficients map SCLK to ET by SPICE's own TDB - TT formula (the one its
leap-second kernel's ``DELTET`` constants feed: ``TT = TAI + 32.184 s``,
``TDB = TT + K sin(E)``, ``E = M + EB sin M``, ``M = M0 + M1 TT``), piecewise linear, to within the stated
``sclk_error`` (about 1e-10 s). So:

* reading the CK by SCLK (``ckgpav(inst, sclkdp, ...)`` with ``sclkdp = t * TICKS_PER_SECOND``) needs only
  the CK (and the SCLK kernel for ``sct2e``);
* reading it by ET (``sce2c(sc, et)``, ``pxform(..., et)``) needs the SCLK kernel, and **no leap-second
  kernel**: the SCLK holds the TAI -> TDB relation itself;
* converting a UTC calendar date to ET is the user's LSK's business, as always in SPICE (``str2et``); the
  ET of ``epoch`` is written in the comment area (``et_of_epoch``).

Sampling: how far the CK is from the solution between its records
------------------------------------------------------------------
SPICE interpolates type 3 records along the rotation of constant rate about a fixed axis from one record
to the next (the geodesic), and the angular velocity linearly. The records are chosen so that this
interpolation stays within ``tol`` (rad) of the solution everywhere: an initial step from the angular
acceleration (``h = sqrt(8 tol / max|omega_dot|)``), then every interval is checked at its quarter points
against the solution itself (:mod:`rigidspin.ephemeris`) and halved until the attitude error is at most
``tol / 2`` and the rate error at most ``tol / 2`` times the largest rate there; segment boundaries of a
timeline are records. The measured largest errors are stated in the comment area and returned. At the
records themselves the CK holds the solution to round-off. The solution's own error (its bound or
estimate) comes on top, stated beside.

Example::

    from rigidspin import example
    from rigidspin.formats.ck import write_ck
    files = write_ck("galileo.bc", example("galileo-timeline"), tol=1e-9)
    files.ck, files.sclk, files.fk, files.records, files.interpolation_error
"""

from __future__ import annotations

import datetime as _dt
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..case import Case, CaseError
from ..rotations import dcm_from_quaternion, quaternion_from_dcm, rotation_angle_between
from ._common import TrajectoryData, check_trajectory
from .aem import EPOCH, iso_seconds

__all__ = ["write_ck", "read_ck", "ck_attitude", "CKFiles", "et_of", "TICKS_PER_SECOND", "DELTET"]

#: SCLK ticks per second of ``t`` (the SCLK's second field's modulus).
TICKS_PER_SECOND = 65536
#: SPICE's TDB - TT constants (NAIF's leap-second kernels, ``DELTET/...``): K (s), EB, M0 (rad), M1 (rad/s),
#: and TT - TAI (s).
DELTET = {"K": 1.657e-3, "EB": 1.671e-2, "M0": 6.239996, "M1": 1.99096871e-7, "DELTA_T_A": 32.184}
#: Records of one CK segment (the writer starts another past it; SPICE reads across them).
SEGMENT_RECORDS = 100_000
_J2000_TAI = iso_seconds("2000-01-01T12:00:00")


def _spice():
    try:
        import spiceypy
    except ImportError:
        raise CaseError("-o .bc: a SPICE CK needs spiceypy (pip install 'rigidspin[spice]')") from None
    return spiceypy


def et_of(t: NDArray | float, epoch: str = EPOCH) -> NDArray[np.float64]:
    """ET (TDB seconds past J2000) of ``t`` seconds (TAI) after the ISO TAI instant ``epoch``, by SPICE's
    formula (module docstring); the seconds from J2000 are formed exactly, then rounded once."""
    try:
        s0 = float(iso_seconds(epoch) - _J2000_TAI)
    except ValueError as exc:
        raise CaseError(f"epoch: {exc}") from None
    tt = s0 + np.asarray(t, dtype=float) + DELTET["DELTA_T_A"]
    M = DELTET["M0"] + DELTET["M1"] * tt
    return tt + DELTET["K"] * np.sin(M + DELTET["EB"] * np.sin(M))


def _sclk_nodes(span: float, epoch: str, max_nodes: int = 20_000) -> tuple[NDArray, NDArray, float]:
    """Nodes (t, ET) of the piecewise-linear SCLK -> ET map and the largest error of that map, s."""
    curvature = DELTET["K"] * DELTET["M1"] ** 2 * (1 + DELTET["EB"]) ** 2 * 1.05  # >= |d2(TDB - TT)/dt2|
    h = math.sqrt(8 * 1e-10 / curvature)  # 1e-10 s between nodes' chords and the formula
    n = max(1, min(max_nodes, math.ceil(max(span, 1.0) / h)))
    # nodes on whole ticks (written as integers: SPICE's text-kernel parser is not correctly rounded for long
    # mantissas with exponents), the last at or past the span
    ticks = np.unique(np.ceil(np.linspace(0.0, max(span, 1.0), n + 1) * TICKS_PER_SECOND))
    t = ticks / TICKS_PER_SECOND
    err = curvature * float(np.diff(t).max()) ** 2 / 8
    return t, et_of(t, epoch), float(err)


def _sclk_text(sc: int, t: NDArray, et: NDArray, epoch: str, err: float) -> str:
    code = -sc  # SCLK variables are named by the positive code (NAIF id -999 -> _999)
    rate = np.append(np.diff(et) / np.diff(t), (et[-1] - et[-2]) / (t[-1] - t[-2]) if t.size > 1 else 1.0)
    pos = lambda x: np.format_float_positional(float(x), unique=True, trim="0")  # noqa: E731 (no exponent)
    coeff = [f"    {int(round(tk * TICKS_PER_SECOND))}  {pos(e)}  {pos(r)}"
             for tk, e, r in zip(t, et, rate, strict=True)]
    today = _dt.date.today().isoformat()
    return "\n".join([
        "KPL/SCLK", "",
        f"rigidspin SCLK kernel for spacecraft {sc}: one SCLK second is one second of the case's t, counted from",
        f"t = 0 at {epoch} TAI, {TICKS_PER_SECOND} ticks per second (encoded SCLK = t * {TICKS_PER_SECOND}).",
        "The parallel time is TDB (ET); the coefficients follow SPICE's TDB - TT formula (DELTET constants of",
        f"NAIF's leap-second kernels) piecewise linearly, to within {err:.1e} s. No leap-second kernel is needed",
        "to convert between this SCLK and ET.", "",
        "\\begindata", "",
        f"SCLK_KERNEL_ID           = ( @{today} )",
        f"SCLK_DATA_TYPE_{code}       = ( 1 )",
        f"SCLK01_TIME_SYSTEM_{code}   = ( 1 )",
        f"SCLK01_N_FIELDS_{code}      = ( 2 )",
        f"SCLK01_MODULI_{code}        = ( 10000000000 {TICKS_PER_SECOND} )",
        f"SCLK01_OFFSETS_{code}       = ( 0 0 )",
        f"SCLK01_OUTPUT_DELIM_{code}  = ( 1 )",
        f"SCLK_PARTITION_START_{code} = ( 0.0 )",
        f"SCLK_PARTITION_END_{code}   = ( {10**10 * TICKS_PER_SECOND} )",
        f"SCLK01_COEFFICIENTS_{code}  = (", *coeff, "    )", "",
        "\\begintext", ""])


def _fk_text(sc: int, inst: int, name: str, base: str) -> str:
    return "\n".join([
        "KPL/FK", "",
        f"rigidspin frame kernel: {name}, the body frame B of the case, a CK frame (class 3) whose",
        f"orientation relative to {base} is in the CK of instrument {inst} (spacecraft {sc}, SCLK {sc}).", "",
        "\\begindata", "",
        f"FRAME_{name:<20} = {inst}",
        f"FRAME_{inst}_NAME      = '{name}'",
        f"FRAME_{inst}_CLASS     = 3",
        f"FRAME_{inst}_CLASS_ID  = {inst}",
        f"FRAME_{inst}_CENTER    = {sc}",
        f"CK_{inst}_SCLK         = {sc}",
        f"CK_{inst}_SPK          = {sc}", "",
        "\\begintext", ""])


@dataclass(frozen=True)
class CKFiles:
    """What :func:`write_ck` wrote: the paths, the record times (s of t), and the interpolation errors measured
    at the checked points (attitude rad, rate rad/s) and of the SCLK -> ET map (s)."""

    ck: Path
    sclk: Path
    fk: Path
    t: NDArray[np.float64]
    interpolation_error: dict[str, float]
    sclk_error: float
    instrument: int
    spacecraft: int
    frame: str

    @property
    def records(self) -> int:
        return int(self.t.size)


def _slerp(Ra: NDArray, Rb: NDArray, f: NDArray) -> NDArray:
    """The geodesic from Ra to Rb at fractions f (SPICE type 3's interpolation of the attitude)."""
    from scipy.spatial.transform import Rotation

    rel = Rotation.from_matrix(np.swapaxes(Ra, 1, 2) @ Rb).as_rotvec()
    return Ra @ Rotation.from_rotvec(rel * f[:, None]).as_matrix()


def _interpolation_errors(Ra, Rb, wa, wb, R, w, f) -> tuple[NDArray, NDArray]:
    """Attitude (rad) and rate (rad/s) error of type 3 interpolation at fractions f; the rate error is the larger
    of the inertial components' (the CK's av) and the body components' (av turned by the interpolated C)."""
    Ri = _slerp(Ra, Rb, f)
    wN = lambda Rm, wm: np.einsum("nij,nj->ni", Rm, wm)  # noqa: E731
    wi = wN(Ra, wa) * (1 - f)[:, None] + wN(Rb, wb) * f[:, None]
    e_inertial = np.linalg.norm(wi - wN(R, w), axis=1)
    e_body = np.linalg.norm(np.einsum("nji,nj->ni", Ri, wi) - w, axis=1)
    return rotation_angle_between(Ri, R), np.maximum(e_inertial, e_body)


def _sample(eph, start: float, stop: float, tol: float, max_records: int, chunk: int = 100_000):
    """Record times and states whose type 3 interpolation meets ``tol`` at every checked point."""
    probe = np.linspace(start, stop, 257)
    s = eph.at(probe)
    acc = float(np.linalg.norm(s.omega_dot, axis=1).max())
    w_max = float(np.linalg.norm(s.omega, axis=1).max())
    rate_tol = tol * max(w_max, 1e-300)
    h0 = math.sqrt(8 * tol / acc) * 0.7 if acc > 0 else stop - start
    n0 = math.ceil((stop - start) / h0) if h0 > 0 else 1
    if n0 > max_records:
        raise CaseError(f"--ck-tol: {tol:g} rad over t = {start:g} .. {stop:g} s needs about {n0:.2g} CK records "
                        f"(angular acceleration up to {acc:.3g} rad/s^2), more than {max_records:g}: raise the "
                        "tolerance or shorten the span")
    inner = [b for b in (eph.case.boundaries[1:-1] if eph.case.segments else []) if start < b < stop]
    t = np.unique(np.concatenate([np.linspace(start, stop, max(n0, 1) + 1), inner]))
    st = eph.at(t)
    R, w = st.R_NB, st.omega
    errs = {"attitude": 0.0, "omega": 0.0}
    fr = np.array([0.25, 0.5, 0.75])
    todo = np.arange(t.size - 1)  # intervals to check
    while todo.size:
        new_t, new_R, new_w = [], [], []
        worst_a = worst_w = 0.0
        for lo in range(0, todo.size, chunk):
            k = todo[lo:lo + chunk]
            a, b = t[k], t[k + 1]
            tq = (a[:, None] + (b - a)[:, None] * fr[None, :]).ravel()
            sq = eph.at(tq)
            ii = np.repeat(k, 3)
            ea, ew = _interpolation_errors(R[ii], R[ii + 1], w[ii], w[ii + 1], sq.R_NB, sq.omega, np.tile(fr, k.size))
            ea, ew = ea.reshape(-1, 3).max(axis=1), ew.reshape(-1, 3).max(axis=1)
            bad = (ea > tol / 2) | (ew > rate_tol / 2)
            good = ~bad
            if good.any():
                worst_a = max(worst_a, float(ea[good].max()))
                worst_w = max(worst_w, float(ew[good].max()))
            mid = np.flatnonzero(bad)
            # the midpoint of a failed interval becomes a record (its state is already evaluated)
            new_t.append(tq.reshape(-1, 3)[mid, 1])
            new_R.append(sq.R_NB.reshape(-1, 3, 3, 3)[mid, 1])
            new_w.append(sq.omega.reshape(-1, 3, 3)[mid, 1])
        errs = {"attitude": max(errs["attitude"], worst_a), "omega": max(errs["omega"], worst_w)}
        nt = np.concatenate(new_t)
        if nt.size == 0:
            break
        if t.size + nt.size > max_records:
            raise CaseError(f"--ck-tol: {tol:g} rad needs more than {max_records:g} CK records over t = {start:g} .. "
                            f"{stop:g} s: raise the tolerance or shorten the span")
        if np.any(np.diff(np.sort(np.concatenate([t, nt]))) <= 0):
            raise CaseError(f"--ck-tol: {tol:g} rad is not reachable (interpolation intervals shrink to round-off "
                            "before they meet it): raise the tolerance")
        order = np.argsort(np.concatenate([t, nt]), kind="stable")
        is_new = np.concatenate([np.zeros(t.size, bool), np.ones(nt.size, bool)])[order]
        t = np.concatenate([t, nt])[order]
        R = np.concatenate([R, np.concatenate(new_R)])[order]
        w = np.concatenate([w, np.concatenate(new_w)])[order]
        # check the two halves of each split interval
        pos = np.flatnonzero(is_new)
        todo = np.unique(np.concatenate([pos - 1, pos]))
    return t, R, w, errs


def write_ck(path: str | Path, source: Any, *, tol: float = 1e-8, epoch: str = EPOCH, start: float = 0.0,
             stop: float | None = None, spacecraft: int = -999, frame: str = "RIGIDSPIN_BODY",
             base_frame: str = "J2000", max_records: int = 2_000_000, meta: dict[str, Any] | None = None,
             method: str | None = None) -> CKFiles:
    """Write a type 3 CK of a case (or timeline), its SCLK kernel and frame kernel (module docstring).

    Parameters
    ----------
    path : str or Path
        The ``.bc`` file; the ``.tsc`` and ``.tf`` are written beside it with the same stem.
    source : Case or Ephemeris
        What to write (solved here, as :func:`rigidspin.solve` with ``method``).
    tol : float
        Largest attitude error of SPICE's interpolation between records, rad (module docstring).
    epoch : str
        ISO calendar instant (TAI) of ``t = 0``, as for the AEM.
    start, stop : float
        The span written, s (default the whole solved span); refused outside it.
    spacecraft : int
        NAIF id of the spacecraft (negative); the CK instrument is ``1000 * spacecraft``.
    frame : str
        Name of the body frame in the frame kernel.
    base_frame : str
        SPICE name of the case's inertial frame (``J2000`` is EME2000).
    max_records : int
        Refuse (one line) where the tolerance needs more records than this.

    Returns
    -------
    CKFiles
    """
    from ..ephemeris import Ephemeris

    sp = _spice()
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise CaseError(f"--ck-tol: must be a finite number > 0 (rad), got {tol!r}")
    if not (isinstance(spacecraft, int) and spacecraft < 0 and spacecraft > -2_000_000):
        raise CaseError(f"--ck-spacecraft: a NAIF spacecraft id must be a negative integer > -2000000, got "
                        f"{spacecraft!r}")
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,31}", str(frame)):
        raise CaseError(f"--ck-frame: a SPICE frame name is a letter then up to 31 letters, digits or _, got {frame!r}")
    eph = source if isinstance(source, Ephemeris) else Ephemeris(source, method) if isinstance(source, Case) else None
    if eph is None:
        raise CaseError("-o .bc: a CK is written from a case (it samples the solution where SPICE's interpolation "
                        "needs it), not from a list of states")
    stop = eph.span if stop is None else float(stop)
    eph.check_times([start, stop], "CK span")
    if not stop > start:
        raise CaseError(f"CK span: stop {stop:g} s must be after start {start:g} s (a CK needs two records or more)")
    et_of(0.0, epoch)  # refuse a bad epoch before any work
    t, R, w, errs = _sample(eph, float(start), stop, float(tol), int(max_records))
    if not (np.all(np.isfinite(R)) and np.all(np.isfinite(w))):
        raise CaseError("-o .bc: the solution is not finite on the span (nothing written)")
    p = Path(path)
    sclk_path, fk_path = p.with_suffix(".tsc"), p.with_suffix(".tf")
    nodes_t, nodes_et, sclk_err = _sclk_nodes(stop, epoch)
    inst = 1000 * spacecraft
    tr = eph.trajectory
    bounds = {k: float(np.nanmax(v)) for k, v in tr.error_bound.items() if np.size(v) and np.isfinite(v).any()}
    lines = [
        f"rigidspin CK of case {eph.case.name!r}: {tr.solution} ({tr.method}); exact parts: "
        f"{', '.join(tr.exact_parts) or 'none'}",
        f"Load with: {sclk_path.name} (SCLK {spacecraft}), {fk_path.name} (frame {frame}, id {inst}).",
        f"t = 0 at {epoch} TAI = ET {float(et_of(0.0, epoch)):.17g} (et_of_epoch); encoded SCLK = t * "
        f"{TICKS_PER_SECOND}; SCLK -> ET within {sclk_err:.1e} s, no leap-second kernel needed.",
        f"Records: {t.size}, t = {t[0]:.17g} .. {t[-1]:.17g} s; instrument {inst}, base frame {base_frame}; "
        "quaternion of C = R_BN (J2000 -> body), angular velocity in the base frame.",
        f"Interpolation error between records (measured at the quarter points of every interval): attitude <= "
        f"{errs['attitude']:.2e} rad (asked {tol:g}), rate <= {errs['omega']:.2e} rad/s.",
        "The solution's own error (" + (", ".join(f"{k} {v:.2e}" for k, v in bounds.items()) or "round-off") +
        f"; {tr.extra.get('error_bound_kind', {}).get('attitude', 'see the result') if bounds else 'exact'}).",
    ]
    for k, v in (meta or {}).items():
        lines.append(f"{k}: {v}")
    # comment lines are at most 1000 characters, printable ASCII
    lines = [ln.encode("ascii", "replace").decode()[:1000] for ln in lines]
    p.unlink(missing_ok=True)
    try:
        sclk_path.write_text(_sclk_text(spacecraft, nodes_t, nodes_et, epoch, sclk_err), encoding="ascii")
        fk_path.write_text(_fk_text(spacecraft, inst, frame, base_frame), encoding="ascii")
        handle = sp.ckopn(str(p), "rigidspin CK", sum(len(x) + 1 for x in lines) + 100)
    except OSError as exc:
        raise CaseError(f"-o {path}: cannot write ({exc.strerror or exc})") from None
    except Exception as exc:  # SpiceyError
        raise CaseError(f"-o {path}: SPICE cannot create the CK ({str(exc).splitlines()[0]})") from None
    try:
        sp.dafac(handle, lines)
        q = quaternion_from_dcm(np.swapaxes(R, 1, 2), scalar_first=True)  # SPICE quaternion of C = R_BN
        av = np.einsum("nij,nj->ni", R, w)  # the angular velocity in the base frame
        ticks = t * TICKS_PER_SECOND
        for lo in range(0, t.size - 1, SEGMENT_RECORDS):
            hi = min(t.size, lo + SEGMENT_RECORDS + 1)  # segments share their boundary record
            sp.ckw03(handle, float(ticks[lo]), float(ticks[hi - 1]), inst, base_frame, True,
                     f"rigidspin {eph.case.name}"[:40], hi - lo, np.ascontiguousarray(ticks[lo:hi]),
                     np.ascontiguousarray(q[lo:hi]), np.ascontiguousarray(av[lo:hi]), 1,
                     np.array([ticks[lo]]))
    finally:
        sp.ckcls(handle)
    return CKFiles(p, sclk_path, fk_path, t, errs, sclk_err, inst, spacecraft, frame)


def _furnsh_beside(sp, p: Path) -> list[str]:
    loaded = []
    for ext in (".tsc", ".tf"):
        k = p.with_suffix(ext)
        if k.is_file():
            sp.furnsh(str(k))
            loaded.append(str(k))
    return loaded


def read_ck(path: str | Path) -> TrajectoryData:
    """Read the records of a type 3 CK written by :func:`write_ck` (all segments, in time order), in rigidspin's
    conventions (``t`` s from the epoch, ``R_NB``, ``omega`` body components). CaseError for anything else."""
    sp = _spice()
    p = Path(path)
    if not p.is_file():
        raise CaseError(f"{p}: no such file")
    try:
        handle = sp.dafopr(str(p))
    except Exception as exc:
        raise CaseError(f"{p}: not a SPICE DAF file ({str(exc).splitlines()[0]})") from None
    comments: list[str] = []
    ts, qs, avs = [], [], []
    try:
        comments = list(sp.dafec(handle, 200, 1000)[1])
        sp.dafbfs(handle)
        while sp.daffna():
            dc, ic = sp.dafus(sp.dafgs(), 2, 6)
            if ic[2] != 3:
                raise CaseError(f"{p}: segment of CK type {ic[2]}: only type 3 is read")
            begin, end = int(ic[4]), int(ic[5])
            n_int, n_rec = (int(x) for x in sp.dafgda(handle, end - 1, end))
            per = 7 if ic[3] else 4
            data = np.array(sp.dafgda(handle, begin, begin + n_rec * per - 1)).reshape(n_rec, per)
            ticks = np.array(sp.dafgda(handle, begin + n_rec * per, begin + n_rec * per + n_rec - 1))
            ts.append(ticks)
            qs.append(data[:, :4])
            avs.append(data[:, 4:] if per == 7 else np.full((n_rec, 3), np.nan))
    finally:
        sp.dafcls(handle)
    if not any("rigidspin CK" in c for c in comments[:1]):
        raise CaseError(f"{p}: not a CK written by rigidspin (its comment area does not say so): read it with SPICE")
    if not ts:
        raise CaseError(f"{p}: no segments")
    ticks = np.concatenate(ts)
    order = np.argsort(ticks, kind="stable")
    ticks, q, av = ticks[order], np.concatenate(qs)[order], np.concatenate(avs)[order]
    keep = np.concatenate([[True], np.diff(ticks) > 0])  # the records segments share
    ticks, q, av = ticks[keep], q[keep], av[keep]
    R_BN = dcm_from_quaternion(q, scalar_first=True)
    R_NB = np.swapaxes(R_BN, 1, 2)
    omega = np.einsum("nji,nj->ni", R_NB, av)
    t = ticks / TICKS_PER_SECOND
    t, R_NB, omega, _ = check_trajectory(t, R_NB, omega, kind="dcm", where=str(p))
    return TrajectoryData(t=t, R_NB=R_NB, omega=omega, meta={"comments": comments}, format="ck")


def ck_attitude(path: str | Path, t, *, instrument: int | None = None, base_frame: str = "J2000"):
    """``(R_NB, omega)`` from SPICE itself (``ckgpav``, tolerance 0: interpolated between records) at times
    ``t`` (s of the case's t) of a CK written by :func:`write_ck`; the SCLK and frame kernels beside it are
    loaded (and unloaded after). CaseError naming the time for one outside the CK's coverage."""
    sp = _spice()
    from spiceypy.utils.exceptions import NotFoundError

    p = Path(path)
    data = read_ck(p)
    inst = instrument if instrument is not None else _instrument(data.meta["comments"])
    t = np.atleast_1d(np.asarray(t, dtype=float))
    loaded = _furnsh_beside(sp, p)
    sp.furnsh(str(p))
    try:
        R = np.empty((t.size, 3, 3))
        w = np.empty((t.size, 3))
        for k, x in enumerate(t):
            if not np.isfinite(x):
                raise CaseError(f"t: {x} is not a finite time")
            try:
                cmat, av, _ = sp.ckgpav(inst, float(x) * TICKS_PER_SECOND, 0.0, base_frame)
            except NotFoundError:
                raise CaseError(f"t: {x:.17g} s is outside the CK's coverage ({data.t[0]:.17g} .. {data.t[-1]:.17g} "
                                "s)") from None
            R[k] = np.array(cmat).T
            w[k] = R[k].T @ np.array(av)
    finally:
        for k in [*loaded, str(p)]:
            sp.unload(k)
    return R, w


def _instrument(comments: list[str]) -> int:
    for c in comments:
        m = re.search(r"instrument (-?\d+)", c)
        if m:
            return int(m.group(1))
    raise CaseError("CK: the comment area does not name the instrument: pass instrument=")

