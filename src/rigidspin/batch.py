"""Monte Carlo: many dispersed cases of one form, solved together, in blocks, on any executor.

``solve_batch(case, inertia=..., torque=..., omega0=..., force=..., mass=...)``
replaces any of those fields by per-sample arrays (leading axis K) and solves
every sample with one method. ``solve_dispersion(case, spec, samples, seed)``
draws the samples from a ``[dispersion]`` table (Gaussian ``sigma`` or
uniform ``half_width`` about the nominal case) and solves them, as used by
``rigidspin disperse``.

Blocks and executors
--------------------
The samples are cut into blocks of ``block`` samples (default
:data:`DEFAULT_BLOCK`), each block one task for
:func:`rigidspin.executor.run_blocks`: serially, on a
:class:`concurrent.futures.ProcessPoolExecutor`, or on a Dask cluster
(``distributed.Client(...).get_executor()``). In a dispersion, block ``i``
draws its own samples inside its task from
``numpy.random.SeedSequence(seed).spawn(n_blocks)[i]``, so no sample data is
shipped and the result is the same, bit for bit, on every executor. The draws
therefore depend on ``(seed, samples, block)`` (one ``default_rng(seed)`` for
every sample would make them depend on the order in which the blocks run).
With ``out_dir`` each finished block is written there (``block-000000.npz``,
...) and a rerun of the same run skips the blocks found, so an interrupted run
resumes; blocks of a different run in that folder are refused.

A sample that cannot be solved (its inputs break a rule, or the method does
not apply to it) gets NaN rows and its message in ``errors``, instead of
stopping the batch halfway.

``auto`` in a batch
-------------------
``auto`` is decided on the nominal case (so all samples come from the same
published solution), and then every sample is checked by the rule of
``auto`` (:func:`rigidspin.solve.assess`): its own error bound or estimate of
every part (omega relative to |omega|, attitude in rad, velocity relative to
|v|; estimates times :data:`rigidspin.solve.ESTIMATE_SAFETY`) must be known and
meet the case's ``rtol``. A sample that misses, or whose figure is unknown, is
failed with a message saying so; ``method=`` that method by name keeps such
samples. The per-sample figures are in :attr:`Batch.error_figures`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .case import METHODS, Case, CaseError
from .executor import block_sizes, run_blocks
from .solve import _pick, assess, safety_factor, solvers

__all__ = ["Batch", "solve_batch", "solve_dispersion", "dispersion", "DISPERSABLE", "DEFAULT_BLOCK", "UNITS"]

#: Case fields a dispersion may vary, with their TOML names and shapes.
DISPERSABLE = {
    "inertia": ("body.inertia", (3,)),
    "torque": ("torque.body", (3,)),
    "omega0": ("initial.omega", (3,)),
    "force": ("force.body", (3,)),
    "mass": ("body.mass", ()),
}
_FIELD = {"inertia": "inertia", "torque": "torque_body", "omega0": "omega0", "force": "force_body", "mass": "mass"}
#: A timeline's dispersable segment fields, ``segment<k>.<field>`` (k from 1): TOML path, shape, Segment attribute.
SEGMENT_FIELDS = {"torque": ("torque.body", (3,), "torque_body"), "force": ("force.body", (3,), "force_body"),
                  "duration": ("duration", (), "duration"), "mass": ("mass", (), "mass")}
_SEGMENT_NAME = re.compile(r"segment(\d+)\.(torque|force|duration|mass)$")
_INPUT_UNITS = {"inertia": "kg m^2", "torque": "N m", "omega0": "rad/s", "force": "N", "mass": "kg"}

#: Samples per block (one task on an executor, one file when resuming).
DEFAULT_BLOCK = 10_000

#: Units of the columns of :meth:`Batch.columns` (inputs are named ``omega0_1``, ``mass``, ...).
UNITS = {
    "sample": "-", "ok": "-", "omega_1": "rad/s", "omega_2": "rad/s", "omega_3": "rad/s",
    "q_x": "-", "q_y": "-", "q_z": "-", "q_w": "-", "v_x": "m/s", "v_y": "m/s", "v_z": "m/s",
    "spin_rate": "rad/s", "nutation": "rad", "delta_v": "m/s", "pointing_error": "rad",
    "err_omega": "relative", "err_attitude": "rad", "err_velocity": "relative", "error": "-",
}
#: Derived quantities among the columns (summaries and histograms are of these).
DERIVED = ("spin_rate", "nutation", "delta_v", "pointing_error")

_PARTS = ("omega", "attitude", "velocity")


@dataclass(frozen=True)
class Batch:
    """Results of K samples at N times: ``omega (K,N,3)``, ``R_NB (K,N,3,3)``, ``velocity (K,N,3)``.

    Rows of failed samples are NaN; ``errors[k]`` is their message ("" when fine).
    ``params`` holds the dispersed inputs (K,3) or (K,); ``error_figures`` each
    sample's worst error figure over the output times by the result's own bound
    or estimate: ``omega`` relative to max |omega|, ``attitude`` rad,
    ``velocity`` relative to max |v| (0 for a part that is exact, NaN where the
    method has none or it was not computed); ``error_kinds`` says which parts
    are bounds and which estimates. ``case`` is the nominal case (its ``t`` the
    output times), ``seed`` and ``block`` make a dispersion repeatable.
    """

    t: NDArray[np.float64]
    omega: NDArray[np.float64]
    R_NB: NDArray[np.float64]
    velocity: NDArray[np.float64] | None
    method: str
    solution: str
    errors: tuple[str, ...]
    params: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    error_figures: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    error_kinds: Mapping[str, str] = field(default_factory=dict)
    case: Case | None = None
    seed: int | None = None
    block: int | None = None

    @property
    def ok(self) -> NDArray[np.bool_]:
        return np.array([not e for e in self.errors], dtype=bool)

    def to_npz(self, path: str, seed: int | None = None) -> None:
        """Write every array (and ``seed``, the dispersion's seed, when given) to a ``.npz`` file.

        Besides the full grids (``t``, ``omega``, ``R_NB``, ``velocity``,
        ``param_*``, ``err_*``) it holds the table of :meth:`columns` as
        ``col_<name>`` arrays, which ``rigidspin summarize`` reads.
        """
        seed = self.seed if seed is None else seed
        arrays: dict[str, Any] = {"t": self.t, "omega": self.omega, "R_NB": self.R_NB, "ok": self.ok}
        if seed is not None:
            arrays["seed"] = np.int64(seed)
        if self.block is not None:
            arrays["block"] = np.int64(self.block)
        if self.velocity is not None:
            arrays["velocity"] = self.velocity
        arrays.update({f"param_{k}": v for k, v in self.params.items()})
        arrays.update({f"err_{k}": v for k, v in self.error_figures.items()})
        arrays.update({f"col_{k}": np.asarray(v) for k, v in self.columns().items()})
        np.savez_compressed(path, **arrays, errors=np.array(self.errors, dtype=str),
                            method=self.method, solution=self.solution)

    def _nominal_delta_v(self) -> NDArray | None:
        """The nominal case's Delta-V at the final output time, by this batch's method (None if unavailable)."""
        from .solve import _named, solve

        try:
            if self.case.segments is not None:  # a timeline: solve(), segment by segment, by its method
                v = solve(self.case.replace(t=self.t[-1:]), self.solution.split("/", 1)[1]).velocity
            else:
                solver, _ = _named(self.case.replace(t=self.t[-1:]), self.method)
                v = solver.run(self.case.replace(t=self.t[-1:])).velocity
        except (CaseError, ValueError):
            return None
        if v is None:
            return None
        dv = v[-1] - self.case.v0
        return dv if np.linalg.norm(dv) > 0 else None

    def columns(self) -> dict[str, NDArray]:
        """One row per sample: inputs, final state, derived quantities, error figures, message.

        Units are in :data:`UNITS` (inputs: ``inertia_i`` kg m^2, ``torque_i``
        N m, ``omega0_i`` rad/s, ``force_i`` N, ``mass`` kg). All at the final
        output time T:

        - ``omega_i`` body rate, rad/s; ``q_x..q_w`` the quaternion of
          ``R_NB(T)`` (scalar last); ``v_x..v_z`` inertial velocity, m/s;
        - ``spin_rate`` = |omega(T)|, rad/s;
        - ``nutation``: angle between body axis 3, ``R_NB(T) e_3``, and the
          inertial angular momentum ``H_N = R_NB(T) (I omega(T))`` (the
          sample's own inertia), rad, in [0, pi];
        - ``delta_v`` = |v(T) - v0|, m/s (with a force);
        - ``pointing_error``: angle between the sample's Delta-V ``v(T) - v0``
          and the nominal case's (solved by the same method to the same T),
          rad (with a force): how far the dispersion turns the maneuver's
          Delta-V. (Not the angle to the initial thrust axis: a spinning body
          averages its transverse thrust out, so that angle is large even for
          the nominal case.)
        - ``err_omega`` (relative), ``err_attitude`` (rad), ``err_velocity``
          (relative): :attr:`error_figures`;
        - ``error``: the message of a failed sample, "" when fine.
        """
        from .rotations import quaternion_from_dcm

        K = len(self.errors)
        ok = self.ok
        cols: dict[str, NDArray] = {"sample": np.arange(K), "ok": ok}
        for name, v in self.params.items():
            if v.ndim == 1:
                cols[name] = v
            else:
                for i in range(3):
                    cols[f"{name}_{i + 1}"] = v[:, i]
        w = self.omega[:, -1]
        R = self.R_NB[:, -1]
        for i in range(3):
            cols[f"omega_{i + 1}"] = w[:, i]
        q = np.full((K, 4), np.nan)
        if ok.any():
            q[ok] = quaternion_from_dcm(R[ok])
        for i, c in enumerate("xyzw"):
            cols[f"q_{c}"] = q[:, i]
        if self.velocity is not None:
            for i, c in enumerate("xyz"):
                cols[f"v_{c}"] = self.velocity[:, -1, i]
        cols["spin_rate"] = np.linalg.norm(w, axis=1)
        if self.case is not None:
            I = self.params.get("inertia", np.broadcast_to(self.case.inertia, (K, 3)))
            H = np.einsum("kij,kj->ki", R, I * w)  # H_N = R_NB (I omega)
            cols["nutation"] = _angle(R[:, :, 2], H)
            if self.velocity is not None:
                dv = self.velocity[:, -1] - self.case.v0
                cols["delta_v"] = np.linalg.norm(dv, axis=1)
                nominal = self._nominal_delta_v()
                if nominal is not None:
                    cols["pointing_error"] = _angle(dv, np.broadcast_to(nominal, dv.shape))
        for part, v in self.error_figures.items():
            cols[f"err_{part}"] = v
        cols["error"] = np.array(self.errors, dtype=str)
        return cols

    def units(self) -> dict[str, str]:
        """Unit of each column of :meth:`columns`."""
        out = {}
        for name in self.columns():
            base = re.sub(r"_[123]$", "", name)
            out[name] = _INPUT_UNITS.get(base, UNITS.get(name, "-"))
        return out

    def to_dataframe(self):
        """:meth:`columns` as a ``pandas.DataFrame`` (one row per sample; units in ``df.attrs["units"]``)."""
        try:
            import pandas as pd
        except ImportError:
            raise RuntimeError("Batch.to_dataframe needs pandas (pip install 'rigidspin[tables]')") from None
        df = pd.DataFrame(self.columns())
        df.attrs["units"] = self.units()
        df.attrs["method"], df.attrs["solution"] = self.method, self.solution
        if self.seed is not None:
            df.attrs["seed"] = self.seed
        return df

    def to_csv(self, path: str) -> None:
        """:meth:`columns` as CSV, header ``name [unit]`` (needs no pandas)."""
        import csv

        cols = self.columns()
        units = self.units()
        with open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow([f"{n} [{units[n]}]" for n in cols])
            rows = zip(*(_csv_values(v) for v in cols.values()), strict=True)
            w.writerows(rows)

    def to_parquet(self, path: str) -> None:
        """:meth:`columns` as Parquet (pyarrow); each field's unit in its metadata (``b"unit"``)."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise RuntimeError("-o .parquet needs pyarrow (pip install 'rigidspin[tables]')") from None
        cols = self.columns()
        units = self.units()
        arrays = [pa.array(np.asarray(v)) for v in cols.values()]
        fields = [pa.field(n, a.type, metadata={b"unit": units[n].encode()}) for n, a in zip(cols, arrays,
                                                                                                strict=True)]
        meta = {b"method": self.method.encode(), b"solution": self.solution.encode()}
        if self.seed is not None:
            meta[b"seed"] = str(self.seed).encode()
        pq.write_table(pa.Table.from_arrays(arrays, schema=pa.schema(fields, metadata=meta)), path)


def _csv_values(v: NDArray) -> list:
    if v.dtype.kind == "b":
        return [int(x) for x in v]
    if v.dtype.kind in "iu":
        return v.tolist()
    if v.dtype.kind == "f":
        return [repr(float(x)) for x in v]
    return [str(x) for x in v]


def _angle(a: NDArray, b: NDArray) -> NDArray:
    """Angle between row vectors, rad, by atan2(|a x b|, a . b) (accurate near 0 and pi)."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("ki,ki->k", a, b))


# --------------------------------------------------------------------------
# One block of samples (runs inside a task: module-level and picklable)
# --------------------------------------------------------------------------

def _solver(key: tuple[str, str]):
    """The Solver of ``(method, solution)``; Solvers hold closures, so tasks carry this key instead."""
    for s in solvers():
        if (s.method, s.solution) == key:
            return s
    raise CaseError(f"solve.method: no solver {key[1]} for method {key[0]}")  # pragma: no cover


def _relabel(msg: str, k: int) -> str:
    return f"sample {k}: " + re.sub(r"^sample \d+: ", "", msg)


def _figures_of(tr) -> tuple[dict[str, float], dict[str, str]]:
    """Worst figure over the output times of each part of a trajectory (relative, rad, relative), and kinds."""
    from .solve import _is_bound, _parts, _scale

    kinds = tr.extra.get("error_bound_kind", {})
    figs, out_kinds = {}, {}
    for part in _parts(tr):
        if part in tr.exact_parts:
            figs[part], out_kinds[part] = 0.0, "exact"
            continue
        b = tr.error_bound.get(part)
        if b is None:
            figs[part], out_kinds[part] = np.nan, "none"
            continue
        b = np.asarray(b, dtype=float)
        figs[part] = float(np.max(b)) / _scale(tr, part) if b.size and not np.any(np.isnan(b)) else np.nan
        out_kinds[part] = "bound" if _is_bound(kinds.get(part, "")) else "estimate"
    return figs, out_kinds


def _auto_message(k: int, key: tuple[str, str], why: str, rtol: float) -> str:
    return (f"sample {k}: auto chose {key[0]} ({key[1]}) on the nominal case, but for this sample it misses "
            f"solve.rtol = {rtol:g} by its own error figures ({why}); --method {key[0]} keeps such samples, "
            "--method numerical integrates each one")


def _vector_misses(figs: dict[str, NDArray], kinds: dict[str, str], rtol: float, k: int,
                   invalid: set[str] = frozenset()) -> str:
    """The rule of solve.assess on one sample's figures from a vectorised kernel ("" when it meets rtol);
    ``invalid``: the parts whose assumptions fail for this sample, so that no estimate of them is accepted."""
    out = []
    for part, v in figs.items():
        kind = kinds.get(part, "none")
        if kind == "exact":
            continue
        if part in invalid and kind != "bound":
            out.append(f"{part}: an error estimate is not accepted where the method's assumptions fail "
                       "(spin-up conditions of Tsiotras & Longuski or small angles of Beck & Longuski)")
            continue
        x = float(v[k])
        if not np.isfinite(x):
            out.append(f"{part}: error {'bound' if kind == 'bound' else 'estimate'} unknown (not computed), "
                       "so not accepted")
            continue
        f = safety_factor(part, kind)
        if x * f > rtol:
            unit = "rad" if part == "attitude" else "relative"
            safety = "" if kind == "bound" else f" (x{f:g} safety: {x * f:.2g})"
            out.append(f"{part}: {kind} {x:.2g} {unit}{safety} > rtol {rtol:.2g}")
    return "; ".join(out)


def _field_spec(case: Case, name: str, where: str) -> tuple[str, tuple[int, ...], Any]:
    """(TOML path, shape, nominal value) of a dispersable field: a case field (DISPERSABLE) or, in a timeline,
    ``segment<k>.<torque|force|duration|mass>``; CaseError naming ``where`` otherwise."""
    if name in DISPERSABLE:
        toml, shape = DISPERSABLE[name]
        return toml, shape, getattr(case, _FIELD[name])
    m = _SEGMENT_NAME.match(name)
    if m is None or case.segments is None:
        allowed = ", ".join(DISPERSABLE) + (", segment<k>.torque|force|duration|mass" if case.segments else "")
        raise CaseError(f"{where}: unknown field; allowed: {allowed}")
    k, f = int(m.group(1)), m.group(2)
    if not 1 <= k <= len(case.segments):
        raise CaseError(f"{where}: the timeline has segments 1 to {len(case.segments)}")
    toml, shape, attr = SEGMENT_FIELDS[f]
    nominal = case.segment_mass(k - 1) if f == "mass" else getattr(case.segments[k - 1], attr)
    return f"segment[{k}].{toml}", shape, nominal


def _sample_case(case: Case, params: Mapping[str, NDArray], k: int) -> Case:
    """Sample ``k`` of the dispersed fields applied to the case (a timeline's output times move with its
    segments where a duration is dispersed: each keeps its place in its segment)."""
    top = {_FIELD[n]: v[k] for n, v in params.items() if n in _FIELD}
    seg_vals = [(_SEGMENT_NAME.match(n), v[k]) for n, v in params.items() if n not in _FIELD]
    if seg_vals:
        segs = list(case.segments)
        for m, val in seg_vals:
            j, attr = int(m.group(1)) - 1, SEGMENT_FIELDS[m.group(2)][2]
            segs[j] = dataclasses.replace(segs[j], **{attr: val})
        top["segments"] = segs
        if any(m.group(2) == "duration" for m, _ in seg_vals):
            from .timeline import moved_times

            top["t"] = moved_times(case, segs)
    return case.replace(**top)


def _timeline_block(case: Case, key: tuple[str, str], params: dict[str, NDArray], offset: int,
                    estimate: bool) -> dict[str, Any]:
    """A block of dispersed timelines, each sample solved segment by segment (:func:`rigidspin.timeline.
    solve_timeline`), each ``auto`` segment by the method auto chose for it on the nominal timeline (a sample that
    method does not apply to: auto itself). With ``estimate`` each sample's accumulated error figures are computed
    (three re-solves per later segment: their sensitivity) and given as ``err_*``; without, they are not (NaN; an
    exact part 0), as for the other methods. Samples are not held to rtol by them (not failed): check them."""
    from .timeline import solve_timeline

    method = key[1].split("/", 1)[1]
    # as for single-phase batches, auto is decided on the nominal case: each auto segment keeps the method auto
    # chose for it there (a sample it does not apply to is solved by auto itself, segment by segment)
    nom = solve_timeline(case.replace(t=case.boundaries), None if method == case.method else method, accumulate=False)
    nominal = nom.extra["segments"]
    pinned = [dataclasses.replace(sg, method=r["method"]) if (sg.method or method) == "auto" else sg
              for sg, r in zip(case.segments, nominal, strict=False)] + list(case.segments[len(nominal):])
    K = next(iter(params.values())).shape[0]
    N = case.t.shape[0]
    has_v = any(sg.force_body is not None for sg in case.segments)
    parts = ("omega", "attitude") + (("velocity",) if has_v else ())
    omega, R = np.full((K, N, 3), np.nan), np.full((K, N, 3, 3), np.nan)
    vel = np.full((K, N, 3), np.nan) if has_v else None
    figs = {p: np.full(K, np.nan) for p in parts}
    kinds: dict[str, str] = {}
    errors = [""] * K
    todo = range(K)
    end = float(case.boundaries[-1])
    final_only = N == 1 and abs(float(case.t[0]) - end) <= 4 * np.finfo(float).eps * end
    approx_first = case.euler312_0 is not None and pinned[0].method != "exact"
    if (final_only and not estimate and not approx_first and len(nominal) == len(case.segments)
            and not any(n.endswith(".duration") for n in params)):
        chained = _timeline_chained(case, params, pinned, offset, nom.omega)
        if chained is not None:  # the vectorised kernels, segment after segment; failed samples by the scalar path
            w_c, R_c, v_c, errs = chained
            omega[:, 0], R[:, 0] = w_c, R_c
            if vel is not None:
                vel[:, 0] = v_c
            for p in parts:
                if all(r["method"] == "exact" for r in nominal) and p != "velocity":
                    figs[p][:], kinds[p] = 0.0, "exact"
            todo = [k for k in range(K) if errs[k]]
    for k in todo:
        try:
            ck = _sample_case(case, params, k)
            with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
                try:
                    cp = ck.replace(segments=[dataclasses.replace(s_, method=p.method)
                                              for p, s_ in zip(pinned, ck.segments, strict=True)])
                    tr = solve_timeline(cp, None, accumulate=estimate)
                except CaseError:  # the nominal's method does not apply to this sample: auto, per segment
                    tr = solve_timeline(ck, None if method == ck.method else method, accumulate=estimate)
        except (CaseError, ValueError, FloatingPointError, OverflowError, ZeroDivisionError) as exc:
            errors[k] = _relabel(str(exc), offset + k)
            continue
        _store(k, tr, omega, R, vel, figs, kinds)
        if _IN_BLOCK is not None:
            _IN_BLOCK(k + 1)
    return _block_result(K, key, omega, R, vel, figs, kinds, errors, params, parts, offset)


def _store(k: int, tr, omega, R, vel, figs, kinds) -> None:
    """Sample ``k``'s trajectory into a block's arrays: its states and its error figures (and their kinds)."""
    omega[k], R[k] = tr.omega, tr.R_NB
    if vel is not None and tr.velocity is not None:
        vel[k] = tr.velocity
    f, kd = _figures_of(tr)
    for p, x in f.items():
        if p in figs:
            figs[p][k] = x
    kinds.update(kd)


def _segment_params(case: Case, params: Mapping[str, NDArray], j: int) -> dict[str, NDArray]:
    """The batch fields of segment ``j`` (0-based) of a timeline's samples: the case's dispersed inertia, the
    segment's own torque / force, and the mass in force during it (a segment's dispersed mass from it on)."""
    out = {n: v for n, v in params.items() if n == "inertia"}
    for f in ("torque", "force"):
        if f"segment{j + 1}.{f}" in params:
            out[f] = params[f"segment{j + 1}.{f}"]
    mass = params.get("mass")
    for i in range(j + 1):
        if f"segment{i + 1}.mass" in params:
            mass = params[f"segment{i + 1}.mass"]
    if mass is not None and case.segments[j].force_body is not None:
        out["mass"] = mass
    return out


def _timeline_chained(case: Case, params: dict[str, NDArray], pinned: list, offset: int, starts: NDArray):
    """Final states of K dispersed timelines by the vectorised kernels, segment after segment: each segment's
    batch (its nominal method, ``omega0`` per sample, from the identity attitude and zero velocity), then
    ``R_{j+1} = R_j Phi_j``, ``v_{j+1} = v_j + R_j dv_j`` (R_NB = R_start Phi: the motion after a segment's start
    depends on the rates only). Returns (omega, R, v, errors) at the end, or None where a segment has no batch
    path for it; samples a segment fails are left to the caller (``errors`` non-empty for them). ``starts``: the
    nominal timeline's rates at the boundaries (each segment's nominal case, for its method's applicability)."""
    from .solve import _named
    from .timeline import segment_case

    K = next(iter(params.values())).shape[0]
    w = np.broadcast_to(np.asarray(params.get("omega0", case.omega0), dtype=float), (K, 3)).copy()
    R = np.broadcast_to(np.asarray(case.R0, dtype=float), (K, 3, 3)).copy()
    v = np.broadcast_to(np.asarray(case.v0, dtype=float), (K, 3)).copy()
    errors = [""] * K
    bounds = case.boundaries
    for j, seg in enumerate(pinned):
        d = float(bounds[j + 1] - bounds[j])
        sub = segment_case(case.replace(euler312_0=None), j, starts[j], np.eye(3), np.zeros(3), np.array([d]),
                           seg.method)
        try:
            solver, _ = _named(sub, sub.method)
        except CaseError:
            return None
        if solver.batch is None:
            return None
        pj = {"omega0": w, **_segment_params(case, params, j)}
        res = _solve_block_pinned(sub, (solver.method, solver.solution), pj, offset, False, False)
        for k, msg in zip(res["error_index"], res["error_message"], strict=True):
            if not errors[k]:
                errors[k] = f"segment[{j + 1}]: {msg}"
        Phi = res["R_NB"][:, -1]
        if "velocity" in res:
            v = v + np.einsum("kij,kj->ki", R, res["velocity"][:, -1])
        R = np.einsum("kij,kjl->kil", R, Phi)
        w = res["omega"][:, -1]
    return w, R, v, errors


def _solve_block(case: Case, key: tuple[str, str], params: dict[str, NDArray], offset: int,
                 estimate: bool, check: bool, engine: str = "numba") -> dict[str, Any]:
    """Solve one block of samples on ``engine`` (the call's, :func:`_call_engine`); sample numbers in messages
    start at ``offset``."""
    from .analytic._common import pinned_auto

    with pinned_auto(engine):  # engine "auto" the same in every process that runs a block (the same bits)
        return _solve_block_pinned(case, key, params, offset, estimate, check)


def _families(key: tuple[str, str]) -> tuple[str, ...]:
    """The compiled kernel families (analytic._common.FAMILIES) a call's solution uses."""
    if key[0] == "timeline":
        return ("spherical", "torque_free", "thrusting")  # whatever its segments take (decided inside blocks)
    if key[1].startswith("romano2008"):
        return ("spherical",)
    if "tsiotras1996" in key[1] or "beck1994" in key[1]:
        return ("thrusting",)
    if key[0] == "exact":
        return ("torque_free",)
    return ()


def _call_engine(case: Case, key: tuple[str, str], K: int, estimate: bool) -> str:
    """The engine of every block of one solve_batch / disperse call (analytic._common.batch_engine): from the
    kernel families the call uses and its numpy path's estimated seconds, chosen here, once, by the caller."""
    from .analytic._common import batch_engine, numpy_work

    fams = _families(key)
    if not fams:
        return "numpy"
    N = case.t.shape[0]
    if key[0] == "timeline":
        n = len(case.segments)
        work = K * n * numpy_work("thrusting", times=max(1, N // n))
    elif fams == ("thrusting",):
        # final states: the vectorised kernel (with its estimates about 60x the cost of a final state: 2.9 ms
        # against 25-70 us a sample, measured); more times: one solve per sample
        work = (numpy_work("thrusting", cases=K * (60 if estimate else 1)) if N == 1
                else K * numpy_work("thrusting", times=N))
    else:
        work = numpy_work(fams[0], cases=K * N)
    return batch_engine(fams, work)


def _solve_block_pinned(case: Case, key: tuple[str, str], params: dict[str, NDArray], offset: int,
                        estimate: bool, check: bool) -> dict[str, Any]:
    if case.segments is not None:
        return _timeline_block(case, key, params, offset, estimate)
    solver = _solver(key)
    K = next(iter(params.values())).shape[0]
    N = case.t.shape[0]
    has_v = case.force_body is not None or "force" in params
    omega = np.full((K, N, 3), np.nan)
    R = np.full((K, N, 3, 3), np.nan)
    vel = np.full((K, N, 3), np.nan) if has_v else None
    parts = ("omega", "attitude") + (("velocity",) if has_v else ())
    figs = {p: np.full(K, np.nan) for p in parts}
    kinds: dict[str, str] = {}
    errors = [""] * K
    out = None
    if solver.batch is not None:
        import inspect

        kw = {"estimate": True} if estimate and "estimate" in inspect.signature(solver.batch).parameters else {}
        with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            out = solver.batch(case, params, **kw)  # a non-finite row is failed below, with a message
    if out is not None:  # vectorised kernel
        omega[:], R[:] = out["omega"], out["R_NB"]
        if vel is not None:
            vel[:] = out["velocity"]
        if solver.method == "exact":
            for p in parts:
                figs[p][:], kinds[p] = 0.0, "exact"
        for p, v in out.get("error", {}).items():
            kinds[p] = out["error_kind"][p]
            a = np.asarray(v, dtype=float)
            if p == "omega":  # relative to |omega| at the output times, as solve.assess
                a = a / _nonzero(np.max(np.linalg.norm(omega, axis=-1), axis=1))
            elif p == "velocity" and vel is not None:
                a = a / _nonzero(np.max(np.linalg.norm(vel, axis=-1), axis=1))
            figs[p][:] = a

    def one(k: int) -> None:  # sample k by the scalar path: its own message where it fails
        try:
            ck = case.replace(**{_FIELD[n]: v[k] for n, v in params.items()})
            why = solver.applies(ck)
            if why is not None:
                raise CaseError(f"{solver.solution} does not apply ({why})")
            with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
                tr = solver.run(ck)  # as solve(): floating-point warnings stay inside, NaN rows get a message
        except (CaseError, ValueError, FloatingPointError, OverflowError, ZeroDivisionError) as exc:
            errors[k] = _relabel(str(exc), offset + k)
            return
        _store(k, tr, omega, R, vel, figs, kinds)
        if check and solver.method != "exact":
            good, why = assess(tr, ck.rtol)
            if not good:
                errors[k] = _auto_message(offset + k, key, why, ck.rtol)

    if out is not None:
        for k, msg in out.get("errors", {}).items():
            errors[k] = _relabel(msg, offset + k)
        # the rules of Case validation hold for every sample, whichever kernel solved it (a vectorised kernel
        # computes numbers for inputs a Case would refuse: they must not come back as ok rows)
        for k, msg in _sample_rules(params).items():
            if not errors[k]:
                errors[k] = _relabel(msg, offset + k)
        for k in out.get("scalar", ()):  # samples the kernel left to the scalar path
            one(int(k))
        invalid = out.get("invalid")
        if check:
            for k in range(K):
                if not errors[k]:
                    why = _vector_misses(figs, kinds, case.rtol, k,
                                         {p for p, m in (invalid or {}).items() if bool(m[k])})
                    if why:
                        errors[k] = _auto_message(offset + k, key, why, case.rtol)
    else:
        for k in range(K):
            one(k)
            if _IN_BLOCK is not None:
                _IN_BLOCK(k + 1)
    if not estimate:
        # one rule for the err_* figures whichever path solved a sample: computed where asked for (auto always
        # asks), else NaN (not computed); an exact part is 0, known without computing
        for p in parts:
            if kinds.get(p) != "exact":
                figs[p][:] = np.nan
    return _block_result(K, key, omega, R, vel, figs, kinds, errors, params, parts, offset)


def _block_result(K, key, omega, R, vel, figs, kinds, errors, params, parts, offset) -> dict[str, Any]:
    """A solved block as its result arrays: failed samples NaN with their messages (kept sparse)."""
    nonfinite = ~np.isfinite(omega).reshape(K, -1).all(axis=1) | ~np.isfinite(R).reshape(K, -1).all(axis=1)
    if vel is not None:
        nonfinite |= ~np.isfinite(vel).reshape(K, -1).all(axis=1)
    for k in np.flatnonzero(nonfinite):  # a sample without a message must not come back NaN unexplained
        if not errors[k]:
            errors[k] = _relabel(f"{key[1]}: the result is not finite; rigidspin returns no number rather than a "
                                 "wrong one (try method 'numerical', and please report the case)", offset + k)
    bad = np.array([bool(e) for e in errors], dtype=bool)
    omega[bad] = R[bad] = np.nan
    if vel is not None:
        vel[bad] = np.nan
    # failed samples' messages kept sparse: a (K,) fixed-width string array costs 4 bytes per character of the
    # longest message for every sample (1.2 KB per case where 4 of 1e5 samples failed)
    idx = np.flatnonzero(bad)
    res: dict[str, Any] = {"omega": omega, "R_NB": R, "error_index": idx.astype(np.int64),
                           "error_message": np.array([errors[k] for k in idx], dtype=str)}
    if vel is not None:
        res["velocity"] = vel
    res.update({f"param_{n}": v for n, v in params.items()})
    res.update({f"err_{p}": v for p, v in figs.items()})
    res.update({f"kind_{p}": np.str_(kinds.get(p, "none")) for p in parts})
    return res


def _sample_rules(params: dict[str, NDArray]) -> dict[int, str]:
    """The Case rules on dispersed inputs, vectorised: {sample: message} for those that break one."""
    from .case import inertia_rule

    out: dict[int, str] = {}
    if "inertia" in params:
        I = np.asarray(params["inertia"], dtype=float)
        for k, why in enumerate(inertia_rule(I)):
            if why:
                out[k] = f"body.inertia: {why} (got {I[k].tolist()})"
    if "mass" in params:
        m = np.asarray(params["mass"], dtype=float)
        for k in np.flatnonzero(~(m > 0)):
            out.setdefault(int(k), f"body.mass: must be > 0 (got {float(m[k])!r})")
    return out


def _nonzero(s: NDArray) -> NDArray:
    return np.where(s > 0, s, 1.0)


def _dispersion_block(case: Case, key: tuple[str, str], rules: list, n: int, seq: np.random.SeedSequence,
                      offset: int, estimate: bool, check: bool, engine: str = "numba") -> dict[str, Any]:
    """Draw one block of a dispersion from its own SeedSequence, then solve it (on ``engine``)."""
    return _solve_block(case, key, _draw(rules, n, seq), offset, estimate, check, engine)


def _draw(rules: list, n: int, seq: np.random.SeedSequence) -> dict[str, NDArray[np.float64]]:
    rng = np.random.default_rng(seq)
    out = {}
    for name, kind, w, nominal, shape in rules:  # in the order of the [vary] table
        draw = rng.normal(size=(n, *shape)) if kind == "sigma" else rng.uniform(-1, 1, size=(n, *shape))
        out[name] = nominal + w * draw
    return out


# --------------------------------------------------------------------------
# Running the blocks, with resume
# --------------------------------------------------------------------------

#: In a serial run, ``_IN_BLOCK(k)`` is told after each of a block's per-sample solves (``k`` done in the block),
#: so that a long block shows progress before it ends; None otherwise (a block on an executor reports at its end).
_IN_BLOCK: Callable[[int], None] | None = None


def _block_path(out_dir: Path, i: int) -> Path:
    return out_dir / f"block-{i:06d}.npz"


def _run(case: Case, key, fn: Callable, tasks: list[tuple], sizes: list[int], fingerprint: str | None, *,
         executor, out_dir, progress) -> list[dict]:
    """Run the blocks (``fn(*task)``) on ``executor`` (here where None), resuming from and writing to ``out_dir``
    (blocks of the same ``fingerprint``: given wherever ``out_dir`` is)."""
    results: list[dict | None] = [None] * len(tasks)
    d = None if out_dir is None else Path(out_dir)
    if d is not None:
        if d.exists() and not d.is_dir():
            raise CaseError(f"out_dir {d}: is not a folder")
        d.mkdir(parents=True, exist_ok=True)
        for i in range(len(tasks)):
            p = _block_path(d, i)
            if p.exists():
                with np.load(p, allow_pickle=False) as z:
                    if str(z["fingerprint"]) != fingerprint:
                        raise CaseError(f"out_dir {d}: {p.name} is from another run (a different case, "
                                        "dispersion, seed, samples, block, times or method); use an empty folder")
                    results[i] = {k: z[k] for k in z.files if k != "fingerprint"}
    todo = [i for i in range(len(tasks)) if results[i] is None]
    done = sum(sizes) - sum(sizes[i] for i in todo)
    if progress is not None and done:
        skipped = getattr(progress, "skipped", None)
        skipped(done) if skipped is not None else progress(done, sum(sizes))
    state = {"done": done}

    def on_done(j: int, res: dict) -> None:
        i = todo[j]
        results[i] = res
        if d is not None:  # written here, by the caller's process: workers need not share its disk
            tmp = d / f".{_block_path(d, i).name}.tmp.npz"
            np.savez(tmp, **res, fingerprint=np.str_(fingerprint))
            os.replace(tmp, _block_path(d, i))
        state["done"] += sizes[i]
        if progress is not None:
            progress(state["done"], sum(sizes))

    global _IN_BLOCK
    partial = getattr(progress, "partial", None)
    if executor is None and partial is not None:  # serial: the per-sample loop reports inside its block too
        _IN_BLOCK = lambda k: partial(state["done"] + k)  # noqa: E731
    try:
        run_blocks(fn, [tasks[i] for i in todo], executor, on_done=on_done)
    finally:
        _IN_BLOCK = None
    return results  # type: ignore[return-value]


def _block_errors(r: dict) -> list[str]:
    """A block's per-sample messages ("" when fine) from its sparse index and messages."""
    if "errors" in r:  # a block written by an earlier version, resumed
        return [str(x) for x in r["errors"].tolist()]
    out = [""] * r["omega"].shape[0]
    for i, msg in zip(r["error_index"].tolist(), r["error_message"].tolist(), strict=True):
        out[i] = msg
    return out


def _assemble(case: Case, key, results: list[dict], seed, block) -> Batch:
    sparse = ("errors", "error_index", "error_message")
    cat = {k: np.concatenate([r[k] for r in results]) for k in results[0]
           if not k.startswith("kind_") and k not in sparse}
    errors = [msg for r in results for msg in _block_errors(r)]
    kinds = {}
    for k in results[0]:
        if k.startswith("kind_"):
            got = [str(r[k]) for r in results if str(r[k]) != "none"]
            kinds[k[5:]] = got[0] if got else "none"
    return Batch(
        t=case.t, omega=cat["omega"], R_NB=cat["R_NB"], velocity=cat.get("velocity"),
        method=key[0], solution=key[1], errors=tuple(errors),
        params={k[6:]: v for k, v in cat.items() if k.startswith("param_")},
        error_figures={k[4:]: v for k, v in cat.items() if k.startswith("err_")},
        error_kinds=kinds, case=case, seed=seed, block=block)


def _prepare(case: Case, method: str | None, t: ArrayLike | None):
    if t is not None:
        case = case.replace(t=t)
    method = case.method if method is None else method
    if case.segments is not None:  # a timeline: every sample solved segment by segment (each with its methods)
        if method not in METHODS:
            raise CaseError(f"solve.method: unknown method {method!r}; must be one of {', '.join(METHODS)}")
        return case, method, ("timeline", f"timeline/{method}")
    solver, _reason = _pick(case, method)
    return case, method, (solver.method, solver.solution)


def _fingerprint(*parts: Any) -> str:
    """SHA-256 of a run's inputs: arrays by their bytes, wherever they sit (inside tuples and lists too), the rest
    by repr. (The (name, array) pairs of solve_batch's inputs were hashed by repr, which numpy abbreviates past
    1,000 elements: two runs differing only inside their arrays shared a fingerprint, so a resumed out_dir could
    take another run's blocks; and the repr cost 1.2 ms a call.)"""
    h = hashlib.sha256()

    def feed(p: Any) -> None:
        if isinstance(p, np.ndarray):
            h.update(repr((p.dtype.str, p.shape)).encode())
            h.update(np.ascontiguousarray(p).tobytes())
        elif isinstance(p, tuple | list):
            h.update(f"<{type(p).__name__} {len(p)}>".encode())
            for q in p:
                feed(q)
        else:
            h.update(repr(p).encode())

    for p in parts:
        feed(p)
    return h.hexdigest()


def _samples(case: Case, overrides: Mapping[str, ArrayLike | None]) -> tuple[int, dict[str, NDArray[np.float64]]]:
    params: dict[str, NDArray[np.float64]] = {}
    K = None
    for name, value in overrides.items():
        if value is None:
            continue
        toml, shape, _nominal = _field_spec(case, name, f"solve_batch.{name}")
        a = np.asarray(value, dtype=float)
        if a.ndim != 1 + len(shape) or a.shape[1:] != shape:
            want = ", ".join(["K", *map(str, shape)]) + ("," if not shape else "")
            raise CaseError(f"{toml}: batch values must have shape ({want})")
        if K is not None and a.shape[0] != K:
            raise CaseError(f"{toml}: {a.shape[0]} samples, but other fields have {K}")
        K = a.shape[0]
        params[name] = a
    if K is None:
        raise CaseError("solve_batch: give at least one dispersed field (inertia, torque, omega0, force or mass)")
    return K, params


def solve_batch(
    case: Case,
    method: str | None = None,
    *,
    inertia: ArrayLike | None = None,
    torque: ArrayLike | None = None,
    omega0: ArrayLike | None = None,
    force: ArrayLike | None = None,
    mass: ArrayLike | None = None,
    t: ArrayLike | None = None,
    progress: Callable[[int, int], None] | None = None,
    executor: Any = None,
    block: int = DEFAULT_BLOCK,
    out_dir: str | os.PathLike | None = None,
    estimate: bool | None = None,
    segments: Mapping[str, ArrayLike] | None = None,
) -> Batch:
    """Solve K dispersed variants of ``case`` with one method.

    Parameters
    ----------
    case : Case
        The nominal case (its fields not dispersed are shared).
    method : str, optional
        As for :func:`~rigidspin.solve.solve`; ``auto`` is decided on the
        nominal case, and each sample is then checked by the rule of ``auto``
        (module docstring): those that miss ``rtol`` or whose figures are
        unknown fail with a message.
    inertia, torque, omega0, force : array_like, shape (K, 3), optional
        Per-sample principal inertia (kg m^2), body torque (N m), initial body
        rate (rad/s), body force (N).
    mass : array_like, shape (K,), optional
        Per-sample mass, kg.
    t : array_like, shape (N,), optional
        Output times (default ``case.t``), s; ``[t_final]`` gives final states.
    progress : callable, optional
        ``progress(done, total)`` called as blocks complete (a
        :class:`rigidspin.executor.Progress` is one).
    executor : concurrent.futures.Executor, optional
        Where the blocks run (default: here, in order).
    block : int
        Samples per block (one task).
    out_dir : path, optional
        Folder where each finished block is written; blocks found there from
        the same run are not solved again.
    estimate : bool, optional
        Compute each sample's error figures (:attr:`Batch.error_figures`, the
        ``err_*`` columns; in vectorised kernels they cost about a grid of 257
        points per sample); default: where ``auto`` needs them. One rule on
        every path: without it a non-exact part's figure is NaN (not computed),
        an exact part's is 0.
    segments : mapping, optional
        For a timeline: per-sample segment fields, ``{"segment2.torque": (K, 3),
        "segment3.duration": (K,), ...}`` (``torque``, ``force``: N m, N;
        ``duration``: s; ``mass``: kg, from that segment on; k from 1). Each
        sample is then solved segment by segment (:func:`rigidspin.solve`, its
        accumulated error figures as ``err_*``); where a duration is dispersed
        the output times move with their segments (the i-th time keeps its
        place in its segment; ``Batch.t`` is the nominal's).
    """
    K, params = _samples(case, {"inertia": inertia, "torque": torque, "omega0": omega0, "force": force, "mass": mass,
                                **dict(segments or {})})
    case, method, key = _prepare(case, method, t)
    check = method == "auto" and key[0] != "timeline"  # a timeline applies auto per segment, inside each sample
    est = check if estimate is None else bool(estimate)
    sizes = block_sizes(K, block)
    starts = np.cumsum([0, *sizes])
    engine = _call_engine(case, key, K, est)
    tasks = [(case, key, {n: v[starts[i]:starts[i + 1]] for n, v in params.items()}, int(starts[i]), est, check,
              engine) for i in range(len(sizes))]
    # the run's fingerprint only matters to an out_dir (resume); it hashes every input array (0.12 us a case)
    fp = None if out_dir is None else _fingerprint("batch", case.to_dict(), key, est, check, sizes,
                                                   *sorted(params.items(), key=lambda x: x[0]))
    results = _run(case, key, _solve_block, tasks, sizes, fp, executor=executor, out_dir=out_dir, progress=progress)
    return _assemble(case, key, results, None, block)


def _rules(case: Case, spec: Mapping[str, Any]) -> list:
    """Checked ``[vary]`` rules: (name, kind, width, nominal, shape) in table order."""
    if not isinstance(spec, Mapping) or not spec:
        raise CaseError("dispersion.vary: must be a table of fields to disperse")
    rules = []
    flat: list[tuple[str, Any]] = []
    for name, rule in spec.items():  # a timeline's [vary.segment2] torque = {...} (or segment2.torque = {...})
        if re.fullmatch(r"segment\d+", name) and isinstance(rule, Mapping) and all(
                isinstance(r, Mapping) for r in rule.values()):
            flat += [(f"{name}.{f}", r) for f, r in rule.items()]
        else:
            flat.append((name, rule))
    for name, rule in flat:
        if name in ("samples", "seed"):
            raise CaseError(f"dispersion.vary.{name}: unknown field; allowed: {', '.join(DISPERSABLE)} ({name} belongs "
                            "above the [vary] table: TOML puts every key after [vary] inside it)")
        toml, shape, nominal = _field_spec(case, name, f"dispersion.vary.{name}")
        if nominal is None:
            raise CaseError(f"dispersion.vary.{name}: the case has no {toml} to disperse")
        if not isinstance(rule, Mapping) or len(rule) != 1 or next(iter(rule)) not in ("sigma", "half_width"):
            raise CaseError(f"dispersion.vary.{name}: must be {{sigma = ...}} or {{half_width = ...}}")
        kind, width = next(iter(rule.items()))
        try:
            w = np.asarray(width, dtype=float)
        except (TypeError, ValueError):
            w = np.full(shape or (), np.nan)
        if w.shape != shape or not np.all(np.isfinite(w)) or np.any(w < 0):
            raise CaseError(f"dispersion.vary.{name}.{kind}: must be {'a number' if not shape else '3 numbers'} >= 0")
        rules.append((name, kind, w, np.asarray(nominal, dtype=float), shape))
    return rules


def _check_counts(samples: Any, seed: Any) -> None:
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise CaseError(f"dispersion.samples: must be an integer >= 1 (got {samples!r})")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise CaseError(f"dispersion.seed: must be an integer >= 0 (got {seed!r})")


def dispersion(
    case: Case, spec: Mapping[str, Any], samples: int, seed: int | None = None, *, block: int = DEFAULT_BLOCK
) -> dict[str, NDArray[np.float64]]:
    """Draw dispersed fields about the nominal case, as :func:`solve_dispersion` draws them.

    ``spec`` maps a field (``inertia``, ``torque``, ``omega0``, ``force``,
    ``mass``) to ``{sigma = [...]}`` (Gaussian, standard deviations) or
    ``{half_width = [...]}`` (uniform within +- half_width), in the field's
    units. Block ``i`` of ``block`` samples is drawn from
    ``SeedSequence(seed).spawn(n_blocks)[i]``, the fields in the order of
    ``spec``; the draws depend on ``(seed, samples, block)``.
    """
    _check_counts(samples, seed)
    rules = _rules(case, spec)
    sizes = block_sizes(samples, block)
    seqs = np.random.SeedSequence(seed).spawn(len(sizes))
    blocks = [_draw(rules, n, s) for n, s in zip(sizes, seqs, strict=True)]
    return {r[0]: np.concatenate([b[r[0]] for b in blocks]) for r in rules}


def solve_dispersion(
    case: Case,
    spec: Mapping[str, Any],
    samples: int,
    seed: int | None = None,
    method: str | None = None,
    t: ArrayLike | None = None,
    *,
    executor: Any = None,
    block: int = DEFAULT_BLOCK,
    out_dir: str | os.PathLike | None = None,
    progress: Callable[[int, int], None] | None = None,
    estimate: bool | None = None,
) -> Batch:
    """Draw a dispersion and solve it, each block drawn inside its own task.

    Parameters
    ----------
    case : Case
        The nominal case.
    spec : mapping
        The ``[vary]`` table, as for :func:`dispersion`.
    samples : int
        Number of samples, >= 1.
    seed : int, optional
        ``>= 0``; without one, one is drawn from the OS and returned in
        ``Batch.seed``, so that the run can be repeated.
    method, t, executor, block, out_dir, progress, estimate
        As for :func:`solve_batch`.

    Returns
    -------
    Batch
        Equal, bit for bit, whatever the executor (``None``, processes, Dask),
        and to ``solve_batch(case, method, **dispersion(case, spec, samples,
        seed, block=block))``.
    """
    _check_counts(samples, seed)
    rules = _rules(case, spec)
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % 2**63)
    case, method, key = _prepare(case, method, t)
    check = method == "auto" and key[0] != "timeline"  # a timeline applies auto per segment, inside each sample
    est = check if estimate is None else bool(estimate)
    sizes = block_sizes(samples, block)
    seqs = np.random.SeedSequence(seed).spawn(len(sizes))
    starts = np.cumsum([0, *sizes])
    engine = _call_engine(case, key, samples, est)
    tasks = [(case, key, rules, n, s, int(starts[i]), est, check, engine)
             for i, (n, s) in enumerate(zip(sizes, seqs, strict=True))]
    fp = _fingerprint("dispersion", case.to_dict(), key, est, check, sizes, seed,
                      [(r[0], r[1], r[2].tolist()) for r in rules])
    results = _run(case, key, _dispersion_block, tasks, sizes, fp, executor=executor, out_dir=out_dir,
                   progress=progress)
    return _assemble(case, key, results, seed, block)

