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


def _max_rate(tr: Trajectory) -> float:
    return float(np.max(np.linalg.norm(tr.omega, axis=1))) if len(tr) else 0.0


def plot_times(tr: Trajectory) -> np.ndarray | None:
    """Output times dense enough to draw ``tr`` (16 per revolution), or None if its own are.

    A plot of a fast spin sampled a few times per turn shows aliased angles
    (and ``phi_z`` cannot be unwrapped); the closed forms are cheap to
    evaluate again on a finer grid. None also when more than
    :data:`MAX_PLOT_POINTS` would be needed (the figure then says its
    ``phi_z`` is wrapped).
    """
    if len(tr) < 2:
        return None
    w = _max_rate(tr)
    if w * float(np.max(np.diff(tr.t))) <= np.pi / 8:
        return None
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

    Several trajectories of the same case are overlaid (solid, then dashed).
    """
    plt = _pyplot()
    trajs = [trajs] if isinstance(trajs, Trajectory) else list(trajs)
    has_v = any(t.velocity is not None for t in trajs)
    nrow = 3 if has_v else 2
    fig, axes = plt.subplots(nrow, 1, figsize=(8, 2.6 * nrow), sharex=True)
    styles = ["-", "--", ":", "-."]
    twin = None
    wrapped = False
    for k, tr in enumerate(trajs):
        ls = styles[k % len(styles)]
        lab = f"{tr.method}"
        for i in range(3):
            axes[0].plot(tr.t, tr.omega[:, i], ls, color=f"C{i}", label=f"omega{i + 1} ({lab})")
        # the solution's own angles where it has them (continuous phi_z); else from R_NB,
        # phi_z unwrapped only where the samples are closer than half a turn
        e = tr.euler312 if tr.euler312 is not None else euler312_from_dcm(tr.R_NB)
        if tr.euler312 is None:
            if len(tr) > 1 and _max_rate(tr) * float(np.max(np.diff(tr.t))) < np.pi:
                e = np.column_stack([e[:, :2], np.unwrap(e[:, 2])])
            else:
                wrapped = True
        axes[1].plot(tr.t, e[:, 0], ls, color="C0", label=f"phi_x ({lab})")
        axes[1].plot(tr.t, e[:, 1], ls, color="C1", label=f"phi_y ({lab})")
        twin = twin or axes[1].twinx()
        twin.plot(tr.t, e[:, 2], ls, color="C2", label=f"phi_z ({lab})")
        if has_v and tr.velocity is not None:
            for i, n in enumerate("xyz"):
                axes[2].plot(tr.t, tr.velocity[:, i], ls, color=f"C{i}", label=f"v{n} ({lab})")
    axes[0].set_ylabel("omega [rad/s]")
    axes[1].set_ylabel("3-1-2 angles phi_x, phi_y [rad]")
    twin.set_ylabel("phi_z, wrapped to (-pi, pi] [rad]" if wrapped else "phi_z [rad]", color="C2")
    twin.legend(fontsize=7, loc="lower right")
    if has_v:
        axes[2].set_ylabel("velocity [m/s]")
    axes[-1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=4, loc="best")
    fig.suptitle(title or f"{trajs[0].case_name}: {trajs[0].solution}")
    fig.tight_layout()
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

    ax.semilogy(d.t, pos(d.omega), label="|d omega| [rad/s]")
    ax.semilogy(d.t, pos(rotation_angle_between(a.R_NB, b.R_NB)), label="attitude angle [rad]")
    if d.velocity is not None:
        ax.semilogy(d.t, pos(d.velocity), label="|d v| [m/s]")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("difference (zeros not drawn)")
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
