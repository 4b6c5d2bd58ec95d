"""Matplotlib figures (needs the ``plot`` extra: ``pip install rigidspin[plot]``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .rotations import euler312_from_dcm, rotation_angle_between
from .trajectory import Trajectory

__all__ = ["plot_trajectory", "plot_difference", "plot_times", "MAX_PLOT_POINTS"]

#: Most output times :func:`plot_times` asks for (a figure shows no more detail).
MAX_PLOT_POINTS = 20000


def _turn_per_step(tr: Trajectory) -> float:
    """Largest rate times the largest output step (rad): how far the body may turn between samples."""
    if len(tr) < 2:
        return 0.0
    return float(np.max(np.linalg.norm(tr.omega, axis=1))) * float(np.max(np.diff(tr.t)))


def plot_times(tr: Trajectory) -> np.ndarray | None:
    """Output times dense enough to draw ``tr`` (16 per revolution), or None if its own are.

    A plot of a fast spin sampled a few times per turn shows aliased angles
    (and ``phi_z`` cannot be unwrapped); the closed forms are cheap to
    evaluate again on a finer grid. None also when more than
    :data:`MAX_PLOT_POINTS` would be needed (the figure then says its
    ``phi_z`` is wrapped).
    """
    step = _turn_per_step(tr)
    if step <= np.pi / 8:
        return None
    w = step / float(np.max(np.diff(tr.t)))
    n = int(np.ceil(w * float(tr.t[-1] - tr.t[0]) / (np.pi / 8))) + 1
    if n > MAX_PLOT_POINTS:
        return None
    return np.linspace(tr.t[0], tr.t[-1], max(n, len(tr)))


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
            if len(tr) > 1 and _turn_per_step(tr) < np.pi:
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
