"""The result of every method: one :class:`Trajectory` type, arrays time-first.

``R_NB`` maps body components to inertial components; ``quaternion`` is the
same rotation, scalar-last ``[x, y, z, w]``, continuous in time (the first
row has ``w >= 0``; each next one the sign nearer its predecessor, so that
quaternions can be differenced and interpolated), and ``rotation`` is made
from it. The JSON layout is the contract of ``CASES.md``.
"""

from __future__ import annotations

import io
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # imported where it is used (0.36 s of `import rigidspin` otherwise)
    from scipy.spatial.transform import Rotation

from .rotations import continuous_quaternions, rotation_angle_between, row_norm

__all__ = ["Trajectory", "Difference"]


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Angular velocity, attitude and (with a force) velocity at the output times.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times, s.
    omega : ndarray, shape (N, 3)
        Body rate of B relative to N, body components, rad/s.
    R_NB : ndarray, shape (N, 3, 3)
        Attitude, maps body to inertial components.
    velocity : ndarray, shape (N, 3) or None
        Inertial velocity of the centre of mass, m/s (only with a force).
    method : str
        The method actually used (``exact``, ``zero-order``, ``numerical``, ...).
    solution : str
        Which published result produced it (``romano2008.theorem2``, ...) or
        ``numerical``.
    exact_parts : tuple of str
        Which of ``omega``, ``attitude``, ``velocity`` are closed forms with no
        modelling approximation.
    error_bound : dict of str to ndarray
        Per-time error bounds (or estimates, see ``warnings``/``reason``) of
        the named quantities, in their units (rad/s, rad, m/s).
    warnings : tuple of str
        Validity warnings; empty when none apply.
    reason : str
        Why this method was used (set by ``solve``).
    euler312 : ndarray, shape (N, 3) or None
        Beck & Longuski 3-1-2 angles when the method computes them, rad.
    """

    t: NDArray[np.float64]
    omega: NDArray[np.float64]
    R_NB: NDArray[np.float64]
    velocity: NDArray[np.float64] | None = None
    method: str = "numerical"
    solution: str = "numerical"
    exact_parts: tuple[str, ...] = ()
    error_bound: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    reason: str = ""
    euler312: NDArray[np.float64] | None = None
    case_name: str = "case"
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = np.shape(self.t)[0]
        for name, shape in (("omega", (n, 3)), ("R_NB", (n, 3, 3)), ("velocity", (n, 3)), ("euler312", (n, 3))):
            a = getattr(self, name)
            if a is None:
                continue
            a = np.asarray(a, dtype=float)
            if a.shape != shape:
                raise ValueError(f"Trajectory.{name}: expected shape {shape}, got {a.shape}")
            object.__setattr__(self, name, a)
        object.__setattr__(self, "t", np.asarray(self.t, dtype=float))
        object.__setattr__(self, "warnings", tuple(self.warnings))
        object.__setattr__(self, "exact_parts", tuple(self.exact_parts))
        object.__setattr__(self, "error_bound", {k: np.asarray(v, dtype=float) for k, v in self.error_bound.items()})

    # ------------------------------------------------------------------ views
    @property
    def exact(self) -> bool:
        """True when every returned quantity is a closed form without modelling approximation."""
        parts = {"omega", "attitude"} | ({"velocity"} if self.velocity is not None else set())
        return parts <= set(self.exact_parts)

    @property
    def quaternion(self) -> NDArray[np.float64]:
        """Scalar-last unit quaternions ``[x, y, z, w]`` of ``R_NB``, shape (N, 4), continuous in time."""
        return continuous_quaternions(self.R_NB)

    @property
    def rotation(self) -> Rotation:
        """``R_NB`` as a (stacked) ``scipy.spatial.transform.Rotation``, made from :attr:`quaternion`
        (so ``rotation.as_quat()`` equals it, sign included)."""
        from scipy.spatial.transform import Rotation

        return Rotation.from_quat(self.quaternion)

    def __repr__(self) -> str:
        n = len(self)
        span = f"t = {self.t[0]:g} .. {self.t[-1]:g} s" if n else "no times"
        parts = ", ".join(self.exact_parts) or "none"
        return (f"Trajectory(case={self.case_name!r}, method={self.method!r}, solution={self.solution!r}, "
                f"{n} times, {span}, exact parts: {parts}, velocity={'yes' if self.velocity is not None else 'no'}, "
                f"{len(self.warnings)} warnings)")

    def max_turn_per_step(self) -> float:
        """Largest rate times the largest output step (rad): how far the body may turn between samples
        (0 for fewer than two times)."""
        if len(self) < 2:
            return 0.0
        return float(np.max(row_norm(self.omega))) * float(np.max(np.diff(self.t)))

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def difference(self, other: Trajectory) -> Difference:
        """Pointwise differences to ``other`` at the same times."""
        same = self.t.shape == other.t.shape and np.allclose(
            self.t, other.t, rtol=0, atol=1e-12 * (1 + np.max(np.abs(self.t), initial=0.0)))
        if not same:
            raise ValueError("trajectories have different output times")
        dv = None
        if self.velocity is not None and other.velocity is not None:
            dv = np.linalg.norm(self.velocity - other.velocity, axis=-1)
        return Difference(
            t=self.t,
            omega=np.linalg.norm(self.omega - other.omega, axis=-1),
            attitude=rotation_angle_between(self.R_NB, other.R_NB),
            velocity=dv,
        )

    # ------------------------------------------------------------------ output
    def to_dict(self) -> dict[str, Any]:
        """The JSON structure of ``CASES.md`` (plain Python lists)."""
        d: dict[str, Any] = {
            "case": self.case_name,
            "method": self.method,
            "solution": self.solution,
            "exact": self.exact,
            "exact_parts": list(self.exact_parts),
            "t": self.t.tolist(),
            "omega": self.omega.tolist(),
            "R_NB": self.R_NB.tolist(),
            "quaternion": self.quaternion.tolist(),
        }
        if self.velocity is not None:
            d["velocity"] = self.velocity.tolist()
        if self.euler312 is not None:
            d["euler312"] = self.euler312.tolist()
        # JSON has no NaN/Infinity (RFC 8259): a bound that is unknown or overflowed is null.
        d["error_bound"] = {k: _finite_or_none(v) for k, v in self.error_bound.items()}
        d["warnings"] = list(self.warnings)
        d["reason"] = self.reason
        for k, v in self.extra.items():
            d[k] = v.tolist() if isinstance(v, np.ndarray) else v
        return d

    def to_json(self, *, indent: int | None = None) -> str:
        """JSON text of :meth:`to_dict` (full float precision, standard JSON: no NaN/Infinity)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def to_csv(self, meta: Mapping[str, Any] | None = None) -> str:
        """CSV text, one row per time, 17 significant digits.

        A commented preamble (``# key: value``: rigidspin version, case, method,
        solution, exact parts, error-bound kinds, warnings, and ``meta``, e.g. the
        case's inputs), then a header with units and the columns t, quaternion
        (x, y, z, w), omega, velocity, euler312 and one column per error bound.
        :func:`rigidspin.formats.read_trajectory` reads it back.
        """
        from . import __version__
        from .formats.table import _meta_lines

        cols = [self.t[:, None], self.quaternion, self.omega]
        header = ["t [s]", "qx [1]", "qy [1]", "qz [1]", "qw [1]", "omega1 [rad/s]", "omega2 [rad/s]",
                  "omega3 [rad/s]"]
        if self.velocity is not None:
            cols.append(self.velocity)
            header += ["vx [m/s]", "vy [m/s]", "vz [m/s]"]
        if self.euler312 is not None:
            cols.append(self.euler312)
            header += ["phi_x [rad]", "phi_y [rad]", "phi_z [rad]"]
        units = {"omega": "rad/s", "attitude": "rad", "velocity": "m/s"}
        for k, v in self.error_bound.items():
            cols.append(np.asarray(v, dtype=float).reshape(-1, 1))
            header.append(f"error_bound_{k} [{units.get(k, '1')}]")
        pre = {"rigidspin_version": __version__, "case": self.case_name, "method": self.method,
               "solution": self.solution, "exact_parts": list(self.exact_parts),
               "conventions": "R_NB maps body to inertial components; quaternion scalar-last [x, y, z, w] of R_NB; "
                              "omega in body components",
               "error_bound_kind": dict(self.extra.get("error_bound_kind", {})),
               "reason": self.reason, "warnings": list(self.warnings), **dict(meta or {})}
        buf = io.StringIO()
        buf.write("\n".join(_meta_lines(pre)) + "\n")
        np.savetxt(buf, np.hstack(cols), delimiter=",", header=",".join(header), comments="", fmt="%.17g")
        return buf.getvalue()

    def to_table(self, rows: int | None = 12) -> str:
        """A human-readable table: at most ``rows`` evenly spaced times (``None``: every time); a sampled
        table says so in its last line."""
        n = len(self)
        idx = np.arange(n) if rows is None else np.unique(np.linspace(0, n - 1, min(rows, n)).round().astype(int))
        angle = rotation_angle_between(self.R_NB[0], self.R_NB[idx])
        head = f"{'t [s]':>10} " + " ".join(f"{f'w{i} [rad/s]':>11}" for i in (1, 2, 3)) + f" {'angle [rad]':>12}"
        if self.velocity is not None:
            head += f" {'vx [m/s]':>11} {'vy [m/s]':>11} {'vz [m/s]':>11}"
        lines = [head]
        for k, i in enumerate(idx):
            line = f"{self.t[i]:10.4g} " + " ".join(f"{x:11.4e}" for x in self.omega[i]) + f" {angle[k]:12.5f}"
            if self.velocity is not None:
                line += " " + " ".join(f"{x:11.4e}" for x in self.velocity[i])
            lines.append(line)
        lines.append(f"w: body rate omega; angle: rotation of R_NB from its value at t = {self.t[0]:.6g} s, in [0, pi] "
                     "(the full attitude is in the JSON and CSV output)")
        if idx.size < n:
            lines.append(f"(sampled: {idx.size} of {n} output times, evenly spaced; -o FILE.txt writes every row)")
        return "\n".join(lines)

    def _vacuous_from(self, key: str, bound: NDArray[np.float64]) -> tuple[float, float] | None:
        """(size of the quantity, first time) where a bound passes the size of what it bounds, or None."""
        scale = {"omega": self.omega, "velocity": self.velocity}.get(key)
        if scale is None:
            return None
        size = float(np.max(np.linalg.norm(scale, axis=-1)))
        over = np.flatnonzero(np.asarray(bound) > size)
        return (size, float(self.t[over[0]])) if over.size else None

    def summary(self) -> str:
        """One paragraph: case, method, solution, exactness, error figures and warnings.

        Estimates come first (they are the figures that inform); a proven bound
        that passes the size of what it bounds says from when it is uninformative.
        """
        parts = ", ".join(self.exact_parts) if self.exact_parts else "none"
        s = [f"case {self.case_name}: method {self.method}, solution {self.solution}, exact parts: {parts}"]
        if self.reason:
            s.append(f"reason: {self.reason}")
        kinds = self.extra.get("error_bound_kind", {})
        units = {"omega": "rad/s", "attitude": "rad", "velocity": "m/s"}
        is_bound = {k: kinds.get(k, "").startswith(("bound", "exact")) for k in self.error_bound}
        for k in sorted(self.error_bound, key=lambda k: is_bound[k]):
            v = self.error_bound[k]
            if not v.size:
                continue
            u = units.get(k, "")
            label = f"error {'bound' if is_bound[k] else 'estimate'} on {k}"
            kind = kinds.get(k, "")
            known = ~np.isnan(v)
            if not known.any():
                s.append(f"{label}: not computed ({kind})")
                continue
            where = "" if known.all() else f" for t <= {self.t[known].max():.6g} s (not computed beyond)"
            vac = self._vacuous_from(k, v) if is_bound[k] else None
            if vac is not None:
                size, t0 = vac
                s.append(f"{label}: uninformative from t = {t0:.3g} s on, where it passes max |{k}| = {size:.3g} {u} "
                         f"(max {np.max(v[known]):.3g} {u}; {kind})")
                continue
            s.append(f"{label}: max {np.max(v[known]):.3g} {u}{where} ({kind})")
        s += [f"warning: {w}" for w in self.warnings]
        return "\n".join(s)


def _finite_or_none(a: NDArray[np.float64]) -> Any:
    """Nested lists of ``a`` with non-finite entries as ``None`` (JSON null)."""
    obj = np.asarray(a, dtype=object)
    obj[~np.isfinite(np.asarray(a, dtype=float))] = None
    return obj.tolist()


@dataclass(frozen=True)
class Difference:
    """Pointwise differences between two trajectories: |d omega| (rad/s), attitude angle (rad), |d v| (m/s)."""

    t: NDArray[np.float64]
    omega: NDArray[np.float64]
    attitude: NDArray[np.float64]
    velocity: NDArray[np.float64] | None

    def max(self) -> dict[str, float]:
        """Maximum of each difference over the output times."""
        d = {"omega": float(np.max(self.omega)), "attitude": float(np.max(self.attitude))}
        if self.velocity is not None:
            d["velocity"] = float(np.max(self.velocity))
        return d
