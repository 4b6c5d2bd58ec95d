"""Matplotlib figures (needs the ``plot`` extra: ``pip install rigidspin[plot]``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .rotations import euler312_from_dcm, rotation_angle_between
from .trajectory import Trajectory

__all__ = ["plot_trajectory", "plot_difference"]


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
    for k, tr in enumerate(trajs):
        ls = styles[k % len(styles)]
        lab = f"{tr.method}"
        for i in range(3):
            axes[0].plot(tr.t, tr.omega[:, i], ls, color=f"C{i}", label=f"omega{i + 1} ({lab})")
        e = euler312_from_dcm(tr.R_NB)
        axes[1].plot(tr.t, e[:, 0], ls, color="C0", label=f"phi_x ({lab})")
        axes[1].plot(tr.t, e[:, 1], ls, color="C1", label=f"phi_y ({lab})")
        twin = twin or axes[1].twinx()
        twin.plot(tr.t, np.unwrap(e[:, 2]), ls, color="C2", label=f"phi_z ({lab})")
        if has_v and tr.velocity is not None:
            for i, n in enumerate("xyz"):
                axes[2].plot(tr.t, tr.velocity[:, i], ls, color=f"C{i}", label=f"v{n} ({lab})")
    axes[0].set_ylabel("omega [rad/s]")
    axes[1].set_ylabel("3-1-2 angles phi_x, phi_y [rad]")
    twin.set_ylabel("phi_z, unwrapped [rad]", color="C2")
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
    tiny = 1e-300
    ax.semilogy(d.t, np.maximum(d.omega, tiny), label="|d omega| [rad/s]")
    ax.semilogy(d.t, np.maximum(rotation_angle_between(a.R_NB, b.R_NB), tiny), label="attitude angle [rad]")
    if d.velocity is not None:
        ax.semilogy(d.t, np.maximum(d.velocity, tiny), label="|d v| [m/s]")
    ax.set_xlabel("t [s]")
    ax.set_title(f"{a.case_name}: {a.method} ({a.solution}) vs {b.method} ({b.solution})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
