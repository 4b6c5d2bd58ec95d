"""Score any integrator's output against an exact reference, and measure its order of convergence.

:func:`score` evaluates the exact solution at the user's own times and
reports the attitude error (rotation angle, rad), the relative omega error,
the drift of kinetic energy and of the inertial angular momentum (magnitude
and direction) from the exact ones, and when the worst errors occur. Before
scoring it refuses, with a sentence saying what it found, inputs that would
be mis-scored: times outside the reference's span, a quaternion of the
other handedness or in scalar-first order, an attitude inverted
(inertial -> body instead of body -> inertial), omega in deg/s or in
inertial components.

:func:`convergence` runs a user's integrator at several step sizes, scores
each run and fits the observed order.

Example::

    from rigidspin import validate
    s = validate.score(t, q, omega, "RS-THM2-OBLATE-ALONG")   # q scalar-last (N, 4), or R_NB (N, 3, 3)
    print(s.table())
    c = validate.convergence(my_rk4, "RS-THM5-OBLATE", steps=[0.4, 0.2, 0.1, 0.05])
    c.order_attitude
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .case import Case, CaseError
from .formats._common import QUATERNION_TOL, TrajectoryData, check_trajectory
from .rotations import dcm_from_quaternion, rotation_angle_between

__all__ = ["Score", "ScoreError", "Convergence", "score", "score_file", "convergence", "resolve_reference"]

#: An attitude whose max error passes this (rad) is tried under the other conventions.
SUSPECT_ATTITUDE = 1e-3
#: An alternative convention is reported when it fits this many times better than the one given.
CONVENTION_MARGIN = 100.0


class ScoreError(CaseError):
    """A trajectory that cannot be scored as given (the message says why and what fits instead)."""


@dataclass(frozen=True)
class _Ref:
    name: str
    case: Case
    span: tuple[float, float]
    accuracy_attitude: float | None
    accuracy_omega: float | None
    solution: str | None


def resolve_reference(reference: Any) -> _Ref:
    """A reference id, a :class:`~rigidspin.reference.Problem` or a :class:`~rigidspin.case.Case`."""
    from . import reference as suite

    if isinstance(reference, str):
        reference = suite.problem(reference)
    if isinstance(reference, suite.Problem):
        return _Ref(reference.id, reference.case, reference.span, reference.accuracy_attitude,
                    reference.accuracy_omega, reference.solution)
    if isinstance(reference, Case):
        from .solve import MethodError, solve

        try:
            solve(reference.replace(t=reference.t[:1]), "exact")
        except MethodError as exc:
            raise ScoreError(f"--case: no exact solution applies, so there is nothing exact to score against "
                             f"({exc})") from None
        return _Ref(reference.name, reference, (0.0, float(reference.t[-1])), None, None, None)
    raise TypeError(f"reference must be a suite id, a Problem or a Case, not {type(reference).__name__}")


@dataclass(frozen=True, eq=False)
class Score:
    """Errors of a trajectory against the exact solution at its own times.

    Attributes
    ----------
    reference : str
        The suite id (or the case name).
    t : ndarray, shape (N,)
        The scored times, s.
    attitude_error : ndarray, shape (N,)
        Rotation angle between the given and the exact attitude, rad.
    omega_error : ndarray, shape (N,) or None
        ``|omega - omega_exact| / max|omega_exact|`` (None without omega).
    energy_error : ndarray or None
        ``|T - T_exact| / max T_exact``, kinetic energy ``T = omega . I omega / 2``.
    momentum_magnitude_error : ndarray or None
        ``| |H| - |H_exact| | / max |H_exact|``, inertial angular momentum ``H = R_NB I omega``.
    momentum_direction_error : ndarray or None
        Angle between ``H`` and ``H_exact``, rad.
    quaternion_norm_error : ndarray or None
        ``| |q| - 1 |`` of the given quaternions (None where the attitude is a matrix): an integrator's norm
        drift, reported as a figure (the attitude is scored on the normalised quaternion).
    reference_accuracy : dict
        The reference's stated accuracy (``attitude`` rad, ``omega`` relative), or empty for a case.
    solution : str or None
        The closed form used.
    """

    reference: str
    t: NDArray[np.float64]
    attitude_error: NDArray[np.float64]
    omega_error: NDArray[np.float64] | None
    energy_error: NDArray[np.float64] | None
    momentum_magnitude_error: NDArray[np.float64] | None
    momentum_direction_error: NDArray[np.float64] | None
    reference_accuracy: dict[str, float] = field(default_factory=dict)
    solution: str | None = None
    quaternion_norm_error: NDArray[np.float64] | None = None

    @staticmethod
    def _stats(e: NDArray[np.float64] | None, t: NDArray[np.float64]) -> dict[str, float] | None:
        if e is None:
            return None
        k = int(np.argmax(e))
        return {"max": float(e[k]), "rms": float(np.sqrt(np.mean(e * e))), "t_max": float(t[k])}

    def summary(self) -> dict[str, Any]:
        """Max, RMS and the time of the max of each error, plus the reference's stated accuracy."""
        d: dict[str, Any] = {"reference": self.reference, "solution": self.solution, "n": int(self.t.size),
                             "t_first": float(self.t[0]), "t_last": float(self.t[-1])}
        for name, e in (("attitude_rad", self.attitude_error), ("omega_relative", self.omega_error),
                        ("energy_relative", self.energy_error),
                        ("momentum_magnitude_relative", self.momentum_magnitude_error),
                        ("momentum_direction_rad", self.momentum_direction_error),
                        ("quaternion_norm", self.quaternion_norm_error)):
            d[name] = self._stats(e, self.t)
        d["reference_accuracy"] = dict(self.reference_accuracy)
        return d

    @property
    def attitude_max(self) -> float:
        """Largest attitude error, rad."""
        return float(np.max(self.attitude_error))

    @property
    def attitude_rms(self) -> float:
        """RMS attitude error, rad."""
        return float(np.sqrt(np.mean(self.attitude_error ** 2)))

    @property
    def omega_max(self) -> float:
        """Largest relative omega error (nan without omega)."""
        return float("nan") if self.omega_error is None else float(np.max(self.omega_error))

    def table(self) -> str:
        """A short text report."""
        s = self.summary()
        lines = [f"score against {self.reference} ({self.solution or 'exact'}): {s['n']} times, "
                 f"t = {s['t_first']:.6g} .. {s['t_last']:.6g} s"]
        rows = (("attitude error", "attitude_rad", "rad"), ("omega error", "omega_relative", "relative"),
                ("energy drift", "energy_relative", "relative"),
                ("|H| drift", "momentum_magnitude_relative", "relative"),
                ("H direction drift", "momentum_direction_rad", "rad"),
                ("quaternion |q| - 1", "quaternion_norm", "-"))
        lines.append(f"  {'':20s} {'max':>10s} {'rms':>10s} {'t of max [s]':>14s}")
        for label, key, unit in rows:
            st = s[key]
            if st is None:
                if key != "quaternion_norm":  # a matrix attitude has no norm to drift
                    lines.append(f"  {label:20s} {'(no omega in the result)':>36s}")
                continue
            lines.append(f"  {label:20s} {st['max']:10.3e} {st['rms']:10.3e} {st['t_max']:14.6g}  {unit}")
        acc = self.reference_accuracy
        if acc:
            lines.append(f"  reference's own accuracy: attitude {acc['attitude']:.1e} rad, omega {acc['omega']:.1e} "
                         "(relative); errors below these are not resolved")
        return "\n".join(lines)

    def plot(self, path: str | Path) -> Path:
        """Errors against time on log axes (needs matplotlib); returns the path."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(8, 4.5))
        t = self.t
        keep = t > 0
        for e, label in ((self.attitude_error, "attitude [rad]"), (self.omega_error, "omega [relative]"),
                         (self.energy_error, "energy [relative]"),
                         (self.momentum_direction_error, "H direction [rad]")):
            if e is None:
                continue
            y = np.where(e[keep] > 0, e[keep], np.nan)
            if np.isfinite(y).any():
                ax.loglog(t[keep], y, label=label, lw=1)
        if self.reference_accuracy:
            ax.axhline(self.reference_accuracy["attitude"], color="k", ls=":", lw=0.8,
                       label="reference accuracy (attitude)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("error")
        ax.set_title(f"errors against {self.reference}")
        ax.legend(fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        out = Path(path)
        fig.savefig(out, dpi=120)
        plt.close(fig)
        return out


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise RuntimeError("plotting needs matplotlib: pip install rigidspin[plot]") from None
    return plt


def _conj(q: NDArray[np.float64]) -> NDArray[np.float64]:
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def _check_conventions(R: NDArray, q: NDArray | None, omega: NDArray | None, ref_R: NDArray, ref_w: NDArray,
                       err: NDArray, name: str) -> None:
    """Raise ScoreError when another convention fits the exact solution far better than the one given."""
    given = float(np.max(err))
    if given > SUSPECT_ATTITUDE:
        alts: list[tuple[str, NDArray]] = [
            ("the transposed attitude (R_BN, inertial -> body, instead of R_NB, body -> inertial)"
             + (", or a quaternion of the other handedness (JPL/Shuster product: the conjugate)" if q is not None
                else ""), np.swapaxes(R, -1, -2))]
        if q is not None:
            alts += [
                ("the quaternion in scalar-first order [w, x, y, z] (labelled scalar-last)",
                 dcm_from_quaternion(q[:, [1, 2, 3, 0]])),
                ("the quaternion in scalar-last order [x, y, z, w] (labelled scalar-first)",
                 dcm_from_quaternion(q[:, [3, 0, 1, 2]])),
                ("the quaternion scalar-first and conjugated (other handedness or inverted direction)",
                 dcm_from_quaternion(_conj(q[:, [1, 2, 3, 0]]))),
            ]
        for what, R_alt in alts:
            alt = float(np.max(rotation_angle_between(R_alt, ref_R)))
            if alt * CONVENTION_MARGIN < given:
                raise ScoreError(f"attitude: not scored: as given its max error against {name} is {given:.3g} rad, "
                                 f"but read as {what} it is {alt:.3g} rad; fix the convention of the result "
                                 "(rigidspin: R_NB body -> inertial, quaternion scalar-last [qx, qy, qz, qw], "
                                 "Hamilton)")
    if omega is None:
        return
    scale = float(np.max(np.linalg.norm(ref_w, axis=1)))
    if scale == 0.0:
        return
    given_w = float(np.max(np.linalg.norm(omega - ref_w, axis=1))) / scale
    if given_w <= 1e-2:
        return
    for what, w_alt in (("deg/s (labelled rad/s)", omega * np.pi / 180.0),
                        ("rad/s (labelled deg/s)", omega * 180.0 / np.pi),
                        ("inertial components (not body components)", np.einsum("nji,nj->ni", ref_R, omega)),
                        ("the opposite sign (rate of N relative to B)", -omega)):
        alt = float(np.max(np.linalg.norm(w_alt - ref_w, axis=1))) / scale
        if alt * CONVENTION_MARGIN < given_w:
            raise ScoreError(f"omega: not scored: as given its max relative error against {name} is {given_w:.3g}, "
                             f"but read as {what} it is {alt:.3g}; fix the units or frame of omega "
                             "(rigidspin: body components, rad/s)")


def score(t: ArrayLike, attitude: ArrayLike, omega: ArrayLike | None, reference: Any, *,
          scalar_first: bool = False, check_conventions: bool = True, quaternion_tol: float = QUATERNION_TOL,
          _rows=None, _where: str = "") -> Score:
    """Score a trajectory against the exact solution at its own times.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s (strictly increasing, inside the reference's span).
    attitude : array_like, shape (N, 4) or (N, 3, 3)
        Unit quaternions of R_NB (scalar-last unless ``scalar_first``) or matrices R_NB (body to inertial).
    omega : array_like, shape (N, 3), or None
        Body rate in body components, rad/s.
    reference : str, Problem or Case
        A suite id (``"RS-THM2-OBLATE-ALONG"``), a :class:`~rigidspin.reference.Problem`, or a case
        an exact solution applies to.
    scalar_first : bool
        Quaternions are ``[w, x, y, z]``.
    check_conventions : bool
        Refuse (ScoreError) when another convention fits far better (see the module docstring).
    quaternion_tol : float
        Largest accepted departure of a quaternion's norm from 1.

    Returns
    -------
    Score

    Raises
    ------
    CaseError
        Bad input (naming the column and the row), times outside the span, an unknown reference id
        (listing the known ones), or (ScoreError) a convention mix-up.
    """
    a = np.asarray(attitude, dtype=float)
    kind = "quaternion" if a.ndim == 2 and a.shape[-1] == 4 else "dcm"
    if kind == "quaternion" and scalar_first:
        a = a[:, [1, 2, 3, 0]]
    t, R, w, q = check_trajectory(t, a, omega, kind=kind, rows=_rows, where=_where, quaternion_tol=quaternion_tol)
    return _score(TrajectoryData(t=t, R_NB=R, omega=w, quaternion=q, rows=_rows), reference, check_conventions,
                  _where)


#: The largest quaternion norm drift ``score`` accepts by default (the drift is reported, the attitude scored on
#: the normalised quaternion); past it a "quaternion" is no drifted rotation but something else.
SCORE_QUATERNION_TOL = 0.5


def score_file(path: str | Path, reference: Any, *, t0: str | None = None, check_conventions: bool = True,
               quaternion_tol: float = SCORE_QUATERNION_TOL) -> Score:
    """Read a result file (:func:`rigidspin.formats.read_trajectory`) and :func:`score` it.

    An integrator's quaternion norm drift is part of its error: it is reported
    (:attr:`Score.quaternion_norm_error`) up to ``quaternion_tol`` (default
    :data:`SCORE_QUATERNION_TOL`); give a small one to refuse a drifted file instead.

    ``reference`` None: the problem the file's own header names (``reference: ID``, as
    ``rigidspin reference export`` writes it)."""
    from .formats import read_trajectory

    data = read_trajectory(path, t0=t0, quaternion_tol=quaternion_tol)
    if reference is None:  # a file exported from the suite names its problem
        reference = (data.meta or {}).get("reference")
        if not reference:
            raise CaseError(f"{path}: names no reference problem in its header: give --reference ID or --case "
                            "CASE.toml")
    return _score(data, reference, check_conventions, str(path))


def _score(data: TrajectoryData, reference: Any, check_conventions: bool, where: str) -> Score:
    ref = resolve_reference(reference)
    pre = f"{where}: " if where else ""
    t = data.t
    lo, hi = ref.span
    slack = 1e-12 * max(1.0, abs(hi))
    outside = (t < lo - slack) | (t > hi + slack)
    if outside.any():
        k = int(np.argmax(outside))
        row = f"row {k + 1}" + (f" (line {int(data.rows[k])})" if data.rows is not None else "")
        hint = ""
        if data.format == "aem":
            hint = f"; AEM epochs are read as seconds from {data.meta.get('t0')} (give another t = 0 with --epoch)"
        raise ScoreError(f"{pre}{row}, column 't': t = {float(t[k])!r} s is outside the reference's time span "
                         f"[{lo:g}, {hi:g}] s ({int(outside.sum())} of {t.size} times are; the reference's "
                         f"accuracy is stated over that span){hint}")
    from .solve import solve

    exact = solve(ref.case.replace(t=t), "exact")
    if ref.solution is not None and exact.solution != ref.solution:
        raise ScoreError(f"reference {ref.name}: solved by {exact.solution}, not {ref.solution}")
    err = rotation_angle_between(data.R_NB, exact.R_NB)
    if check_conventions:
        _check_conventions(data.R_NB, data.quaternion, data.omega, exact.R_NB, exact.omega, err, ref.name)
    w_err = e_err = hm_err = hd_err = None
    if data.omega is not None:
        I = ref.case.inertia
        scale = float(np.max(np.linalg.norm(exact.omega, axis=1)))
        scale = scale if scale > 0 else 1.0
        w_err = np.linalg.norm(data.omega - exact.omega, axis=1) / scale
        T_u = 0.5 * np.sum(I * data.omega ** 2, axis=1)
        T_x = 0.5 * np.sum(I * exact.omega ** 2, axis=1)
        e_err = np.abs(T_u - T_x) / max(float(np.max(T_x)), np.finfo(float).tiny)
        H_u = np.einsum("nij,nj->ni", data.R_NB, I * data.omega)  # inertial angular momentum H_N = R_NB I omega
        H_x = np.einsum("nij,nj->ni", exact.R_NB, I * exact.omega)
        nu, nx = np.linalg.norm(H_u, axis=1), np.linalg.norm(H_x, axis=1)
        hm_err = np.abs(nu - nx) / max(float(np.max(nx)), np.finfo(float).tiny)
        # angle between the two momenta, atan2(|u x v|, u . v): accurate at small angles
        hd_err = np.arctan2(np.linalg.norm(np.cross(H_u, H_x), axis=1), np.sum(H_u * H_x, axis=1))
    acc = {} if ref.accuracy_attitude is None else {"attitude": ref.accuracy_attitude, "omega": ref.accuracy_omega}
    q_err = None if data.quaternion is None else np.abs(np.linalg.norm(data.quaternion, axis=1) - 1.0)
    return Score(reference=ref.name, t=t, attitude_error=err, omega_error=w_err, energy_error=e_err,
                 momentum_magnitude_error=hm_err, momentum_direction_error=hd_err, reference_accuracy=acc,
                 solution=exact.solution, quaternion_norm_error=q_err)


# ---------------------------------------------------------------------------
# convergence studies
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Convergence:
    """Errors of one integrator at several step sizes, and its fitted order.

    Attributes
    ----------
    reference : str
    steps : ndarray, shape (K,)
        Step sizes, s.
    attitude_max : ndarray, shape (K,)
        Max attitude error of each run, rad.
    omega_max : ndarray, shape (K,)
        Max relative omega error of each run (nan without omega).
    order_attitude, order_omega : float
        Least-squares slope of log(error) against log(step) over the runs whose error is above
        ``floor`` (nan when fewer than two are).
    floor : float
        Errors below this (10 x the reference's stated attitude accuracy, or 1e-13) are not used in the fit.
    scores : tuple of Score
    """

    reference: str
    steps: NDArray[np.float64]
    attitude_max: NDArray[np.float64]
    omega_max: NDArray[np.float64]
    order_attitude: float
    order_omega: float
    floor: float
    scores: tuple[Score, ...]
    label: str = ""

    def table(self) -> str:
        """Step, errors and the fitted orders as text."""
        lines = [f"convergence on {self.reference}{' (' + self.label + ')' if self.label else ''}",
                 f"  {'step [s]':>10s} {'attitude [rad]':>15s} {'omega [rel]':>12s}"]
        for h, a, w in zip(self.steps, self.attitude_max, self.omega_max, strict=True):
            lines.append(f"  {h:10.4g} {a:15.3e} {w:12.3e}")
        lines.append(f"  observed order: attitude {self.order_attitude:.2f}, omega {self.order_omega:.2f}")
        return "\n".join(lines)

    def plot(self, path: str | Path, *, others: Sequence[Convergence] = ()) -> Path:
        """Error against step size, log-log, with reference slopes 1, 2 and 4 (needs matplotlib)."""
        return plot_convergence([self, *others], path)


def _fit(h: NDArray, e: NDArray, floor: float) -> float:
    ok = np.isfinite(e) & (e > floor) & (h > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(h[ok]), np.log(e[ok]), 1)[0])


def _unpack(out: Any) -> tuple[Any, Any, Any]:
    if isinstance(out, tuple) and len(out) == 3:
        return out
    if hasattr(out, "t") and hasattr(out, "R_NB"):
        return out.t, out.R_NB, getattr(out, "omega", None)
    raise TypeError("step_fn must return (t, attitude, omega) or an object with t, R_NB and omega")


def convergence(step_fn: Callable[[Case, float], Any], reference: Any, steps: Sequence[float], *,
                label: str = "", check_conventions: bool = True) -> Convergence:
    """Run an integrator at each step size, score every run, and fit the observed order.

    Parameters
    ----------
    step_fn : callable
        ``step_fn(case, h) -> (t, attitude, omega)``: the user's integrator, run on the reference's
        case (``case.inertia``, ``case.omega0``, ``case.R0``, ``case.torque_body`` /
        ``case.torque_rotating``, from 0 to ``case.t[-1]``) with step ``h`` (s). ``attitude`` is
        (N, 4) scalar-last quaternions or (N, 3, 3) matrices R_NB; it may also return any object
        with ``t``, ``R_NB`` and ``omega``.
    reference : str, Problem or Case
        As for :func:`score`.
    steps : sequence of float
        Step sizes, s.
    label : str
        Name of the integrator, for tables and figures.

    Returns
    -------
    Convergence
    """
    ref = resolve_reference(reference)
    h = np.asarray(steps, dtype=float)
    if h.ndim != 1 or h.size == 0 or np.any(~(h > 0)):
        raise CaseError("steps: need a non-empty list of step sizes > 0")
    scores = []
    for hk in h:
        t, att, w = _unpack(step_fn(ref.case, float(hk)))
        scores.append(score(t, att, w, reference, check_conventions=check_conventions,
                            _where=f"step {hk:g}"))
    att_max = np.array([s.attitude_max for s in scores])
    w_max = np.array([s.omega_max for s in scores])
    floor = 10.0 * ref.accuracy_attitude if ref.accuracy_attitude else 1e-13
    w_floor = 10.0 * ref.accuracy_omega if ref.accuracy_omega else 1e-13
    return Convergence(reference=ref.name, steps=h, attitude_max=att_max, omega_max=w_max,
                       order_attitude=_fit(h, att_max, floor), order_omega=_fit(h, w_max, w_floor), floor=floor,
                       scores=tuple(scores), label=label)


def plot_convergence(studies: Sequence[Convergence], path: str | Path) -> Path:
    """One log-log panel per reference: max attitude error against step, reference slopes 1, 2, 4."""
    plt = _pyplot()
    refs = list(dict.fromkeys(c.reference for c in studies))
    fig, axes = plt.subplots(1, len(refs), figsize=(4.2 * len(refs), 3.8), squeeze=False)
    for ax, r in zip(axes[0], refs, strict=True):
        mine = [c for c in studies if c.reference == r]
        for c in mine:
            ax.loglog(c.steps, c.attitude_max, "o-", label=f"{c.label or 'integrator'} (order {c.order_attitude:.2f})")
        c0 = mine[0]
        hmin, hmax = float(c0.steps.min()), float(c0.steps.max())
        e_top = float(np.nanmax([c.attitude_max.max() for c in mine]))
        hh = np.array([hmin, hmax])
        for p, ls in ((1, ":"), (2, "--"), (4, "-.")):
            ax.loglog(hh, e_top * (hh / hmax) ** p, "k", ls=ls, lw=0.7, label=f"slope {p}")
        ax.axhline(c0.floor, color="grey", lw=0.6)
        ax.set_title(r, fontsize=9)
        ax.set_xlabel("step [s]")
        ax.set_ylabel("max attitude error [rad]")
        ax.legend(fontsize=7)
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
