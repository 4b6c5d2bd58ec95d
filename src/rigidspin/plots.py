"""Matplotlib figures (needs the ``plot`` extra: ``pip install rigidspin[plot]``)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .case import Case
from .rotations import euler312_from_dcm, rotation_angle_between
from .trajectory import Trajectory

__all__ = ["plot_trajectory", "plot_difference", "plot_times", "plot_case", "layout_for", "envelope", "Envelope",
           "PlotResult", "axis_momentum_angles", "MAX_PLOT_POINTS", "ENVELOPE_PER_REVOLUTION", "ENVELOPE_COLUMNS",
           "MAX_ENVELOPE_EVALUATIONS"]

#: Most output times :func:`plot_times` asks for (a figure shows no more detail).
MAX_PLOT_POINTS = 20000


def plot_times(tr: Trajectory) -> np.ndarray | None:
    """Output times dense enough to draw ``tr`` (16 per revolution), or None if its own are.

    A plot of a fast spin sampled a few times per turn shows aliased angles
    (and ``phi_z`` cannot be unwrapped); the closed forms are cheap to
    evaluate again on a finer grid. None also when more than
    :data:`MAX_PLOT_POINTS` would be needed (the figure then says its
    ``phi_z`` is wrapped).
    """
    step = tr.max_turn_per_step()
    if step <= np.pi / 8:
        return None
    w = step / float(np.max(np.diff(tr.t)))
    n = int(np.ceil(w * float(tr.t[-1] - tr.t[0]) / (np.pi / 8))) + 1
    if n > MAX_PLOT_POINTS:
        return None
    return np.linspace(tr.t[0], tr.t[-1], max(n, len(tr)))


def _mark_segments(axes, tr: Trajectory) -> None:
    """A timeline's segment boundaries as dotted vertical lines, each segment's name (or number) and method at
    the top of the first panel."""
    segs = tr.extra.get("segments") or []
    if len(segs) < 2:
        return
    for ax in axes:
        for sg in segs[1:]:
            ax.axvline(sg["start"], color="0.35", ls=":", lw=1.0)
    top = axes[0]
    for sg in segs:
        mid = 0.5 * (sg["start"] + sg["end"])
        top.annotate(f"{sg['name'] or sg['index']}: {sg['method']}", (mid, 1.0), xycoords=("data", "axes fraction"),
                     xytext=(0, -2), textcoords="offset points", ha="center", va="top", fontsize=7, color="0.3")


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise RuntimeError("plotting needs matplotlib: pip install 'rigidspin[plot]'") from exc
    return plt


def plot_trajectory(trajs: Trajectory | Sequence[Trajectory], path: str | Path, *, title: str | None = None) -> Path:
    """Omega, attitude (3-1-2 angles of Beck & Longuski Eq. 47) and velocity against time, to a PNG.

    Several trajectories of the same case are overlaid (solid, then dashed). In each panel the axis-3
    component (omega_3, phi_z, v_z) has its own scale on the right, so that a spin or a thrust along
    axis 3 does not flatten the transverse components.
    """
    plt = _pyplot()
    trajs = [trajs] if isinstance(trajs, Trajectory) else list(trajs)
    has_v = any(t.velocity is not None for t in trajs)
    nrow = 3 if has_v else 2
    fig, axes = plt.subplots(nrow, 1, figsize=(8, 2.9 * nrow), sharex=True, layout="constrained")
    twins = [ax.twinx() for ax in axes]
    styles = ["-", "--", ":", "-."]
    wrapped = False
    for k, tr in enumerate(trajs):
        ls = styles[k % len(styles)]
        lab = f"{tr.method}"
        # the solution's own angles where it has them (continuous phi_z); else from R_NB,
        # phi_z unwrapped only where the samples are closer than half a turn
        e = tr.euler312 if tr.euler312 is not None else euler312_from_dcm(tr.R_NB)
        if tr.euler312 is None:
            if len(tr) > 1 and tr.max_turn_per_step() < np.pi:
                e = np.column_stack([e[:, :2], np.unwrap(e[:, 2])])
            else:
                wrapped = True
        panels = [(tr.omega, ("omega1", "omega2", "omega3")), (e, ("phi_x", "phi_y", "phi_z"))]
        if has_v and tr.velocity is not None:
            panels.append((tr.velocity, ("vx", "vy", "vz")))
        for p, (y, names) in enumerate(panels):
            for i in range(3):
                ax = twins[p] if i == 2 else axes[p]
                ax.plot(tr.t, y[:, i], ls, color=f"C{i}", label=f"{names[i]} ({lab})")
    axes[0].set_ylabel("omega1, omega2 [rad/s]")
    twins[0].set_ylabel("omega3 [rad/s]", color="C2")
    axes[1].set_ylabel("3-1-2 angles phi_x, phi_y [rad]")
    twins[1].set_ylabel("phi_z, wrapped to (-pi, pi] [rad]" if wrapped else "phi_z [rad]", color="C2")
    if has_v:
        axes[2].set_ylabel("vx, vy [m/s]")
        twins[2].set_ylabel("vz [m/s]", color="C2")
    axes[-1].set_xlabel("t [s]")
    for ax, tw in zip(axes, twins, strict=True):
        ax.grid(True, alpha=0.3)
        h, lab = ax.get_legend_handles_labels()
        h2, lab2 = tw.get_legend_handles_labels()
        # one legend per panel, above it, not over the curves
        ax.legend(h + h2, lab + lab2, fontsize=7, ncol=3, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                  frameon=False)
    _mark_segments(list(axes), trajs[0])
    fig.suptitle(title or f"{trajs[0].case_name}: {trajs[0].solution}")
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_difference(a: Trajectory, b: Trajectory, path: str | Path) -> Path:
    """Differences of ``a`` to ``b`` against time (log scale), to a PNG."""
    plt = _pyplot()
    d = a.difference(b)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    def pos(x):  # exact zeros (at t = 0, say) would pull a log axis down to 1e-300: leave them out
        x = np.asarray(x, dtype=float)
        return np.where(x > 0, x, np.nan)

    series = [(d.omega, "|d omega| [rad/s]"), (rotation_angle_between(a.R_NB, b.R_NB), "attitude angle [rad]")]
    if d.velocity is not None:
        series.append((d.velocity, "|d v| [m/s]"))
    for y, lab in series:
        ax.semilogy(d.t, pos(y), label=lab)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("difference (zeros not drawn)")
    if len(d.t) > 1 and d.t[-1] > d.t[0]:
        ax.set_xlim(d.t[0], d.t[-1])
    if not any(np.any(np.asarray(y) > 0) for y, _ in series):
        ax.set_ylim(1e-17, 1.0)
        ax.text(0.5, 0.5, "all differences are exactly zero", transform=ax.transAxes, ha="center", va="center")
    else:
        lo, hi = ax.get_ylim()
        ax.set_ylim(max(lo, 1e-12 * hi), hi)  # round-off near t = 0 need not squash the rest
    ax.set_title(f"{a.case_name}: {a.method} ({a.solution}) vs {b.method} ({b.solution})", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


# --------------------------------------------------------------------------- envelopes of long cases
#: Evaluations per revolution (largest rate) for an envelope: a sampled sinusoid then reaches
#: cos(pi/32) > 0.995 of its extremes, within 0.5 % of its amplitude.
ENVELOPE_PER_REVOLUTION = 32
#: Pixel columns an envelope is reduced to (min and max per column).
ENVELOPE_COLUMNS = 2000
#: Times evaluated in one call of the solution (memory: R_NB is 72 bytes a time).
ENVELOPE_CHUNK = 100_000
#: Most evaluations for an envelope, by method: closed forms cost about 1-3 us a time, the
#: approximations about 20 us, and numerical integration is run once over the whole grid.
MAX_ENVELOPE_EVALUATIONS = {"exact": 20_000_000, "numerical": 200_000}
MAX_ENVELOPE_EVALUATIONS_OTHER = 1_000_000


@dataclass(frozen=True)
class Envelope:
    """Min and max per time column of quantities evaluated on a fine grid.

    Attributes
    ----------
    edges : ndarray, shape (C + 1,)
        Column edges, s.
    lo, hi : dict of str to ndarray, shape (C, k)
        Smallest and largest value in each column (NaN in a column with no sample).
    evaluations : int
        Times evaluated.
    needed : int
        Times needed for the requested density over the whole span; ``evaluations < needed``
        means the cap was reached and the times were drawn at random in equal strata
        (no stroboscopic aliasing, but short extremes may be missed).
    """

    edges: np.ndarray
    lo: dict[str, np.ndarray]
    hi: dict[str, np.ndarray]
    evaluations: int
    needed: int

    @property
    def complete(self) -> bool:
        """True when every needed time was evaluated."""
        return self.evaluations >= self.needed

    @property
    def t(self) -> np.ndarray:
        """Column centres, s."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])


def envelope(f: Callable[[np.ndarray], Mapping[str, np.ndarray]], t0: float, t1: float, step: float, *,
             columns: int = ENVELOPE_COLUMNS, chunk: int = ENVELOPE_CHUNK,
             max_evaluations: int = MAX_ENVELOPE_EVALUATIONS["exact"], seed: int = 0) -> Envelope:
    """Min/max per column of ``f`` evaluated every ``step`` seconds (or fewer times, at random, past the cap).

    Parameters
    ----------
    f : callable
        ``f(t)`` with ``t`` of shape (n,) in s returns a dict of arrays of shape (n, k).
    t0, t1 : float
        Time span, s (``t1 > t0``).
    step : float
        Largest spacing of the evaluation grid, s.
    columns : int
        Number of equal time columns.
    chunk : int
        Times passed to ``f`` at once.
    max_evaluations : int
        Cap on the times evaluated. Past it, ``max_evaluations`` times are drawn one in each of
        as many equal strata of the span (seeded), so that each column still sees many phases.
    seed : int
        Seed of the stratified times.
    """
    if not t1 > t0:
        raise ValueError(f"envelope: needs t1 > t0, got {t0!r}, {t1!r}")
    if not step > 0:
        raise ValueError(f"envelope: step must be > 0 s, got {step!r}")
    span = t1 - t0
    needed = int(min(np.ceil(span / step), 1e18)) + 1
    n = int(max(min(needed, max_evaluations), columns + 1))
    complete = n >= needed
    rng = np.random.default_rng(seed)
    edges = np.linspace(t0, t1, columns + 1)
    lo: dict[str, np.ndarray] = {}
    hi: dict[str, np.ndarray] = {}
    prev: tuple[int, dict[str, np.ndarray]] | None = None  # the last sample of the previous chunk
    for start in range(0, n, chunk):
        i = np.arange(start, min(start + chunk, n), dtype=float)
        if complete:
            t = t0 + span * (i / (n - 1))
        else:  # one time in each of n equal strata
            t = t0 + span * ((i + rng.random(i.size)) / n)
        cols = np.minimum((t - t0) * (columns / span), columns - 1).astype(np.int64)
        first = np.concatenate([[0], np.flatnonzero(np.diff(cols)) + 1])  # t is sorted: runs of one column
        c = cols[first]
        ys: dict[str, np.ndarray] = {}
        for name, y in f(t).items():
            y = np.asarray(y, dtype=float).reshape(t.size, -1)
            if name not in lo:
                lo[name] = np.full((columns, y.shape[1]), np.inf)
                hi[name] = np.full((columns, y.shape[1]), -np.inf)
            lo[name][c] = np.minimum(lo[name][c], np.minimum.reduceat(y, first, axis=0))
            hi[name][c] = np.maximum(hi[name][c], np.maximum.reduceat(y, first, axis=0))
            # the curve crosses each column edge between the two samples beside it: each of the two
            # columns also takes its neighbour's sample, so that a column's band holds the curve up to its
            # edges (within the interpolation error of one step), as a line through the samples would
            cc = np.concatenate([[prev[0]], cols]) if prev is not None else cols
            yy = np.concatenate([prev[1][name], y]) if prev is not None else y
            k = np.flatnonzero(np.diff(cc))
            for a, b in ((cc[k], yy[k + 1]), (cc[k + 1], yy[k])):
                np.minimum.at(lo[name], a, b)
                np.maximum.at(hi[name], a, b)
            ys[name] = y[-1:]
        prev = (int(cols[-1]), ys)
    for name in lo:
        empty = ~np.isfinite(lo[name])
        lo[name][empty] = np.nan
        hi[name][empty] = np.nan
    return Envelope(edges, lo, hi, n, needed)


# --------------------------------------------------------------------------- which figure for a case
def layout_for(case: Case) -> str:
    """``"tumbling"`` for a torque-free, force-free asymmetric body, else ``"spin"``.

    A tumbling asymmetric body (Euler-Poinsot motion) turns its 3-1-2 angles into a solid band;
    its figure shows omega, the angles of the body axes to the fixed angular momentum and the
    polhode instead. Every other case (spin-ups, axisymmetric or spherical bodies) gets omega,
    the 3-1-2 angles and the velocity.
    """
    if case.torque_kind != "none" or case.force_body is not None:
        return "spin"
    if case.segments is not None and any(sg.torque_body is not None or sg.torque_rotating is not None
                                         or sg.force_body is not None for sg in case.segments):
        return "spin"  # a timeline with a loaded phase
    i = np.sort(np.asarray(case.inertia, dtype=float))
    distinct = (i[1] - i[0]) > 1e-12 * i[2] and (i[2] - i[1]) > 1e-12 * i[2]
    return "tumbling" if distinct else "spin"


def _h_hat_N(tr: Trajectory, inertia: np.ndarray) -> np.ndarray:
    """Unit inertial angular momentum h_N = R_NB I omega at the first sample (constant when torque-free)."""
    h = tr.R_NB[0] @ (np.asarray(inertia, dtype=float) * tr.omega[0])
    return h / np.linalg.norm(h)


def axis_momentum_angles(tr: Trajectory, h_hat_N: np.ndarray) -> np.ndarray:
    """Angle between each body axis b_i (in N: column i of R_NB) and the unit momentum ``h_hat_N``, rad, (N, 3).

    In [0, pi] with no wrapping; for a torque-free body it equals arccos(I_i omega_i / |h|)
    (Landau & Lifshitz Sec. 37: h is fixed in N), which the attitude and omega must agree on.
    """
    c = np.einsum("nji,j->ni", tr.R_NB, np.asarray(h_hat_N, dtype=float))
    return np.arccos(np.clip(c, -1.0, 1.0))


def _quantities(tr: Trajectory, layout: str, h_hat_N: np.ndarray | None) -> dict[str, np.ndarray]:
    q = {"omega": tr.omega}
    if layout == "tumbling":
        q["axis_h"] = axis_momentum_angles(tr, h_hat_N)
    else:
        q["axis3"] = tr.R_NB[:, :, 2]  # direction cosines of body axis 3 in N: bounded, never wrap
        if tr.velocity is not None:
            q["velocity"] = tr.velocity
    return q


def _again(tr: Trajectory) -> str | None:
    """The method that solves a case again as ``tr`` was solved (a timeline: each segment's own again)."""
    return None if tr.method == "timeline" else tr.method


def _cap(method: str) -> int:
    return MAX_ENVELOPE_EVALUATIONS.get(method, MAX_ENVELOPE_EVALUATIONS_OTHER)


@dataclass(frozen=True)
class PlotResult:
    """What :func:`plot_case` drew: the file, the layout, notes for the user and the envelopes."""

    path: Path
    layout: str
    notes: tuple[str, ...]
    envelopes: tuple[Envelope, ...] = ()


def plot_case(case: Case, path: str | Path, *, method: str | None = None, against: str | None = None,
              max_evaluations: int | None = None, columns: int = ENVELOPE_COLUMNS,
              title: str | None = None) -> PlotResult:
    """Solve ``case`` and draw it, dense enough not to alias, to a PNG.

    The layout follows the case (:func:`layout_for`). The case's own times are used when the body
    turns at most pi/8 between them; else the solution is evaluated again at 16 times per
    revolution when that needs at most :data:`MAX_PLOT_POINTS` times; else the figure draws the
    envelope (min/max per pixel column) of an evaluation at :data:`ENVELOPE_PER_REVOLUTION` times
    per revolution, in chunks, up to a cap per method (:data:`MAX_ENVELOPE_EVALUATIONS`, or
    ``max_evaluations``). Past the cap the figure and the returned notes say it is under-sampled.

    Parameters
    ----------
    case : Case
        The case.
    path : str or Path
        PNG to write.
    method, against : str, optional
        Method (default: the case's) and a second method to overlay.
    max_evaluations : int, optional
        Cap on the envelope's evaluations for every method (default: by method).
    columns : int
        Envelope columns.
    title : str, optional
        Figure title.
    """
    from .solve import solve

    layout = layout_for(case)
    trs = [solve(case, method)]
    notes: list[str] = []
    if against:
        trs.append(solve(case, against))
    h_hat = _h_hat_N(trs[0], case.inertia) if layout == "tumbling" else None
    if trs[0].max_turn_per_step() <= np.pi / 8:
        return PlotResult(_draw_lines(trs, layout, h_hat, path, title, case), layout, ())
    dense = plot_times(trs[0])
    if dense is not None:
        notes.append(f"plotting at {dense.size} times (16 per revolution) instead of the case's {len(trs[0])}")
        c = case.replace(t=dense)
        trs = [solve(c, _again(tr)) for tr in trs]
        return PlotResult(_draw_lines(trs, layout, h_hat, path, title, case), layout, tuple(notes))
    # too long to draw as lines: envelopes
    w = max(float(np.max(np.linalg.norm(tr.omega, axis=1))) for tr in trs)
    step = 2 * np.pi / ENVELOPE_PER_REVOLUTION / w
    t0, t1 = float(case.t[0]), float(case.t[-1])
    envs = []
    for tr in trs:
        cap = int(max_evaluations) if max_evaluations is not None else _cap(tr.method)
        m = _again(tr)

        def f(t, m=m):
            return _quantities(solve(case.replace(t=t), m), layout, h_hat)

        chunk = ENVELOPE_CHUNK if m != "numerical" else max(cap, ENVELOPE_CHUNK)  # integrate once, not per chunk
        env = envelope(f, t0, t1, step, columns=columns, chunk=chunk, max_evaluations=cap)
        envs.append(env)
        if env.complete:
            notes.append(f"{m}: drawing the envelope (min/max in {columns} columns) of {env.evaluations} evaluations "
                         f"({ENVELOPE_PER_REVOLUTION} per revolution) instead of the case's {len(tr)} times")
        else:
            notes.append(f"{m}: the curve is under-sampled: {env.evaluations} evaluations (the cap for {m}) of the "
                         f"{env.needed} needed for {ENVELOPE_PER_REVOLUTION} per revolution; the bands come from "
                         f"stratified random times and may miss short extremes")
    out = _draw_envelopes(trs, envs, layout, path, title, case, [n for n in notes if "under-sampled" in n])
    return PlotResult(out, layout, tuple(notes), tuple(envs))


# --------------------------------------------------------------------------- drawing
_AXIS_NAMES = ("1", "2", "3")


def _draw_lines(trs, layout, h_hat, path, title, case) -> Path:
    if layout == "spin":
        return plot_trajectory(trs, path, title=title)
    return _draw_tumbling(trs, None, h_hat, path, title, case, ())


def _note_box(fig, ax, notes) -> None:
    if notes:
        import textwrap as _tw

        text = "\n".join(_tw.fill(n, 120) for n in notes)
        ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=8,
                bbox={"boxstyle": "round", "facecolor": "#fff3cd", "edgecolor": "#b58900"})
    ax.set_axis_off()


def _band(ax, env: Envelope, name: str, i: int, color: str, label: str, dashed: bool) -> None:
    lo, hi = env.lo[name][:, i], env.hi[name][:, i]
    # the min and max as lines (where they meet, the curve is resolved), a light fill between:
    # overlapping bands of several components stay apart by their edges
    ls = "--" if dashed else "-"
    ax.plot(env.t, lo, ls, color=color, lw=0.9, label=label)
    ax.plot(env.t, hi, ls, color=color, lw=0.9)
    if not dashed:
        ax.fill_between(env.t, lo, hi, color=color, alpha=0.12, lw=0)


def _bands(ax_for, env: Envelope, name: str, labels, method: str, dashed: bool) -> None:
    """Bands of the three components; components with the same band (within 0.1 % of the range) drawn once."""
    lo, hi = env.lo[name], env.hi[name]
    drawn: list[int] = []
    for i in range(3):
        same = [j for j in drawn if ax_for(j) is ax_for(i)
                and np.nanmax(np.abs(lo[:, i] - lo[:, j]) + np.abs(hi[:, i] - hi[:, j]))
                <= 1e-3 * (np.nanmax(hi[:, [i, j]]) - np.nanmin(lo[:, [i, j]]))]
        if same:
            continue
        twins = [k for k in range(i + 1, 3) if ax_for(k) is ax_for(i)
                 and np.nanmax(np.abs(lo[:, i] - lo[:, k]) + np.abs(hi[:, i] - hi[:, k]))
                 <= 1e-3 * (np.nanmax(hi[:, [i, k]]) - np.nanmin(lo[:, [i, k]]))]
        lab = " = ".join(labels[k] for k in [i] + twins) + (" (same band)" if twins else "")
        _band(ax_for(i), env, name, i, f"C{i}", f"{lab} ({method})", dashed)
        drawn.append(i)


def _legend_above(ax, extra=None) -> None:
    h, lab = ax.get_legend_handles_labels()
    if extra is not None:
        h2, lab2 = extra.get_legend_handles_labels()
        h, lab = h + h2, lab + lab2
    ax.legend(h, lab, fontsize=7, ncol=3, loc="lower left", bbox_to_anchor=(0.0, 1.0), frameon=False)


def _draw_envelopes(trs, envs, layout, path, title, case, warn) -> Path:
    if layout == "tumbling":
        return _draw_tumbling(trs, envs, _h_hat_N(trs[0], case.inertia), path, title, case, warn)
    plt = _pyplot()
    has_v = "velocity" in envs[0].lo
    nrow = 3 if has_v else 2
    fig = plt.figure(figsize=(8, 2.9 * nrow + (0.7 if warn else 0.0)), layout="constrained")
    gs = fig.add_gridspec(nrow + 1, 1, height_ratios=[0.25 if warn else 0.01] + [1.0] * nrow)
    _note_box(fig, fig.add_subplot(gs[0]), warn)
    axes = [fig.add_subplot(gs[1])]
    axes += [fig.add_subplot(gs[k + 1], sharex=axes[0]) for k in range(1, nrow)]
    panels = [("omega", ("omega1", "omega2", "omega3"), True),
              ("axis3", ("b3.n1", "b3.n2", "b3.n3"), False)]
    if has_v:
        panels.append(("velocity", ("vx", "vy", "vz"), True))
    twins = {}
    for p, (name, labels, twin3) in enumerate(panels):
        if twin3:
            twins[p] = axes[p].twinx()
        for k, (tr, env) in enumerate(zip(trs, envs, strict=True)):
            def ax_for(i, p=p, twin3=twin3):
                return twins[p] if (twin3 and i == 2) else axes[p]

            _bands(ax_for, env, name, labels, tr.method, dashed=k > 0)
    axes[0].set_ylabel("omega1, omega2 [rad/s]")
    twins[0].set_ylabel("omega3 [rad/s]", color="C2")
    axes[1].set_ylabel("body axis 3 in N:\ndirection cosines [-]")
    if has_v:
        axes[2].set_ylabel("vx, vy [m/s]")
        twins[2].set_ylabel("vz [m/s]", color="C2")
    axes[-1].set_xlabel("t [s]")
    axes[-1].set_xlim(envs[0].edges[0], envs[0].edges[-1])
    for p, ax in enumerate(axes):
        ax.grid(True, alpha=0.3)
        _legend_above(ax, twins.get(p))
    _mark_segments(axes, trs[0])
    fig.suptitle((title or f"{trs[0].case_name}: {trs[0].solution}")
                 + f"\nenvelope: min/max per column of {envs[0].evaluations:,} evaluations", fontsize=10)
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _draw_tumbling(trs, envs, h_hat, path, title, case, warn) -> Path:
    """omega, body-axis-to-momentum angles against time, and the polhode on the momentum sphere."""
    from .solve import solve

    plt = _pyplot()
    inertia = np.asarray(case.inertia, dtype=float)
    fig = plt.figure(figsize=(12, 6.4 + (0.7 if warn else 0.0)), layout="constrained")
    gs = fig.add_gridspec(3, 2, width_ratios=[1.7, 1.0], height_ratios=[0.25 if warn else 0.01, 1.0, 1.0])
    _note_box(fig, fig.add_subplot(gs[0, :]), warn)
    ax_w = fig.add_subplot(gs[1, 0])
    ax_a = fig.add_subplot(gs[2, 0], sharex=ax_w)
    ax_p = fig.add_subplot(gs[1:, 1], projection="3d")
    styles = ["-", "--", ":", "-."]
    order = np.argsort(inertia)
    kind = {order[0]: "minor", order[1]: "intermediate", order[2]: "major"}
    for k, tr in enumerate(trs):
        if envs is None:
            ang = axis_momentum_angles(tr, h_hat)
            for i in range(3):
                ax_w.plot(tr.t, tr.omega[:, i], styles[k % 4], color=f"C{i}", lw=1.0,
                          label=f"omega{i + 1} ({tr.method})")
                ax_a.plot(tr.t, ang[:, i], styles[k % 4], color=f"C{i}", lw=1.0,
                          label=f"axis {i + 1}, {kind[i]} ({tr.method})")
            pol = tr
        else:
            _bands(lambda i: ax_w, envs[k], "omega", [f"omega{i + 1}" for i in range(3)], tr.method, k > 0)
            _bands(lambda i: ax_a, envs[k], "axis_h", [f"axis {i + 1}, {kind[i]}" for i in range(3)], tr.method,
                   k > 0)
            # the polhode is a closed curve: any times trace it; as dots, since they are far apart
            n = min(len(tr) * 20, MAX_PLOT_POINTS)
            pol = solve(case.replace(t=np.linspace(case.t[0], case.t[-1], n)), tr.method)
        if k == 0:
            hb = inertia * pol.omega
            hb = hb / np.linalg.norm(hb, axis=1)[:, None]
            if envs is None:
                ax_p.plot(hb[:, 0], hb[:, 1], hb[:, 2], color="C3", lw=1.2, label="polhode h_B/|h|")
            else:
                ax_p.scatter(hb[:, 0], hb[:, 1], hb[:, 2], s=0.5, color="C3", label="polhode h_B/|h|")
            ax_p.scatter(*hb[0], color="k", s=18, label="t = start")
    # the momentum sphere, the principal axes and their names
    u, v = np.mgrid[0:2 * np.pi:37j, 0:np.pi:19j]
    ax_p.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v), color="0.8", lw=0.4)
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1.25
        ax_p.plot(*np.column_stack([-e, e]), color=f"C{i}", lw=1.0)
        ax_p.text(*(1.35 * e / 1.25), f"b{i + 1} ({kind[i]})", color=f"C{i}", fontsize=8)
    ax_p.set_box_aspect((1, 1, 1))
    lim = (-1.1, 1.1)
    ax_p.set(xlim=lim, ylim=lim, zlim=lim)
    ax_p.set_axis_off()  # the principal axes b1, b2, b3 drawn through the unit sphere stand for the box
    ax_p.set_title("polhode: h_B/|h|, the momentum direction in body axes,\non the unit sphere", fontsize=9)
    ax_p.legend(fontsize=7, loc="upper left")
    ax_w.set_ylabel("body rate omega [rad/s]")
    ax_a.set_ylabel("angle of body axis to\ninertial momentum h_N [rad]")
    ax_a.set_ylim(-0.1, np.pi + 0.1)
    ax_a.set_yticks([0, np.pi / 4, np.pi / 2, 3 * np.pi / 4, np.pi], ["0", "pi/4", "pi/2", "3pi/4", "pi"])
    ax_a.set_xlabel("t [s]")
    t = trs[0].t if envs is None else envs[0].t
    ax_a.set_xlim(t[0], t[-1])
    for ax in (ax_w, ax_a):
        ax.grid(True, alpha=0.3)
        _legend_above(ax)
    _mark_segments([ax_w, ax_a], trs[0])
    sub = "torque-free tumbling (Euler-Poinsot): h_N = R_NB I omega is constant"
    if envs is not None:
        sub += f"; envelope of {envs[0].evaluations:,} evaluations"
    fig.suptitle((title or f"{trs[0].case_name}: {trs[0].solution}") + "\n" + sub, fontsize=10)
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
