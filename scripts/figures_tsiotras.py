"""Reproduce Tsiotras & Longuski (1996) Figs. 2-4 and print the measured errors.

Case (T&L Sec. 5): I = (3500, 1000, 4200) kg m^2, M = (-1.2, 1.5, 13.5) N m,
omega(0) = (0.1, -0.2, 0.33) rad/s. "Exact" is DOP853 integration of the full
Euler equations (rigidspin.numerical.propagate, rtol 1e-13). The time span of
the paper's figures is not in the transcription; 0-100 s is used by default
(``--tmax`` changes it).

Writes docs/figures/tl_fig2.png (zero order vs exact omega_1),
tl_fig3.png (first order vs exact omega_1) and tl_fig4.png (omega_3: zero
order Eq. 3, first order Eq. 10, exact). Needs matplotlib (the ``plot`` extra).

Usage: ``PYTHONPATH=src python scripts/figures_tsiotras.py [--tmax 100] [--out docs/figures]``
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from rigidspin.analytic.spinup import (
    first_order,
    first_order_error_estimate,
    first_order_simplified,
    validity_warnings,
    zero_order,
    zero_order_error_bound,
)
from rigidspin.numerical import propagate

I = np.array([3500.0, 1000.0, 4200.0])
M = np.array([-1.2, 1.5, 13.5])
W0 = np.array([0.1, -0.2, 0.33])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tmax", type=float, default=100.0, help="end time, s")
    ap.add_argument("--num", type=int, default=2001, help="number of output times")
    ap.add_argument("--out", default="docs/figures", help="output folder for PNGs")
    args = ap.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, args.tmax, args.num)
    exact = propagate(t, I, W0, torque=M, model="full", rtol=1e-13).omega
    w0 = zero_order(t, I, M, W0)
    w1 = first_order(t, I, M, W0)
    ws = first_order_simplified(t, I, M, W0)

    def report(name, w):
        e = np.abs(w - exact).max(axis=0)
        n = np.linalg.norm(w - exact, axis=1).max()
        print(f"{name:28s} max|err| w1 {e[0]:.4f}  w2 {e[1]:.4f}  w3 {e[2]:.4f}  "
              f"||err||_2 {n:.4f} rad/s")
        return n

    print(f"T&L Sec. 5 example, t in [0, {args.tmax:g}] s, {args.num} points; exact = DOP853 "
          "rtol 1e-13 on the full Euler equations")
    n0 = report("zero order (Eq. 6)", w0)
    n1 = report("first order (Sec. 3.3)", w1)
    report("first order simplified (3.4)", ws)
    print(f"ratio first/zero order (2-norm max): {n1 / n0:.3f}")
    est = first_order_error_estimate(t, I, M, W0)
    print(f"first-order error estimate at t_end: {est[-1]:.4f} rad/s "
          f"(true error there {np.linalg.norm(w1[-1] - exact[-1]):.4f})")
    b = zero_order_error_bound(t, I, M, W0)
    finite = t[b < 1.0]
    print(f"Cor. 4.1 bound stays below 1 rad/s only up to t = {finite.max():.2f} s "
          f"(bound at 1 s: {zero_order_error_bound(1.0, I, M, W0):.3g} rad/s)")
    for w in validity_warnings(t, I, M, W0):
        print("warning:", w)

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    def fig(name, series, ylabel, title):
        f, ax = plt.subplots(figsize=(7.0, 3.6))
        for y, style, label in series:
            ax.plot(t, y, style, lw=1.2, label=label)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        f.tight_layout()
        f.savefig(out / name, dpi=120)
        plt.close(f)
        print("wrote", out / name)

    fig("tl_fig2.png", [(exact[:, 0], "k-", "exact (DOP853)"), (w0[:, 0], "r--", "zero order")],
        r"$\omega_1$ (rad/s)", "T&L Fig. 2: zero-order vs exact $\\omega_1$")
    fig("tl_fig3.png", [(exact[:, 0], "k-", "exact (DOP853)"), (w1[:, 0], "b--", "first order")],
        r"$\omega_1$ (rad/s)", "T&L Fig. 3: first-order vs exact $\\omega_1$")
    fig("tl_fig4.png", [(exact[:, 2], "k-", "exact (DOP853)"),
                        (w0[:, 2], "r--", "zero order (Eq. 3)"),
                        (w1[:, 2], "b-.", "first order (Eq. 10)")],
        r"$\omega_3$ (rad/s)", "T&L Fig. 4: zero/first-order vs exact $\\omega_3$")
    return 0


if __name__ == "__main__":
    sys.exit(main())
