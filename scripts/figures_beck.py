"""Reproduce Beck & Longuski (1994) Figs. 2-7: the Galileo spin-up example.

"Exact" = tight DOP853 integration of the full equations (Euler Eq. 1,
attitude kinematics, acceleration Eq. 46 with the exact attitude matrix,
``numerical.propagate(model="full")``); "analytic" = the closed forms of
``rigidspin.analytic.thrusting``.

Case (Eqs. 86-89): I = (2985, 2729, 4183) kg m^2, M = (-1.253, -1.494, 13.5)
N m, f = (7.660, -6.428, 10.0) N, spin-up 3.15 -> 10 rpm, zero initial
transverse rates, angles and velocity. The paper does not state the mass;
2000 kg is assumed (velocities scale as 1/m, so the figures' shapes do not
depend on it, only the m/s scale).

Figs. 2-3: transverse forces only (f_z = 0), transverse velocity.
Figs. 4-5: axial force only (f_x = f_y = 0), transverse velocity.
Figs. 6-7: axial force only, v_z (analytic: Eq. 85, and the full Eq. 84).

Usage: ``PYTHONPATH=src python scripts/figures_beck.py [outdir]``
(matplotlib required; default outdir docs/figures). Prints the maximum
differences.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from rigidspin.analytic.thrusting import euler_angles, velocity
from rigidspin.numerical import propagate
from rigidspin.rotations import dcm_from_euler312, rotation_angle_between

INERTIA = (2985.0, 2729.0, 4183.0)  # Eq. 86
TORQUE = (-1.253, -1.494, 13.5)  # Eq. 88
FORCE = (7.660, -6.428, 10.0)  # Eq. 89
MASS = 2000.0  # not given in the paper (assumed)
RPM = 2.0 * np.pi / 60.0
OMEGA0 = (0.0, 0.0, 3.15 * RPM)  # Eq. 87 and text
DURATION = (10.0 - 3.15) * RPM * INERTIA[2] / TORQUE[2]  # 3.15 -> 10 rpm, ~222.3 s


def compute(n: int = 1001) -> dict:
    t = np.linspace(0.0, DURATION, n)
    res: dict = {"t": t}
    t0 = time.perf_counter()
    ang = euler_angles(t, INERTIA, TORQUE, OMEGA0)
    res["angles"] = ang
    for key, f in (("transverse", (FORCE[0], FORCE[1], 0.0)), ("axial", (0.0, 0.0, FORCE[2]))):
        res[key + "_analytic"] = velocity(t, INERTIA, TORQUE, f, MASS, OMEGA0)
        res[key + "_eq85"] = velocity(t, INERTIA, TORQUE, f, MASS, OMEGA0, vz="eq85")
    res["analytic_time"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    for key, f in (("transverse", (FORCE[0], FORCE[1], 0.0)), ("axial", (0.0, 0.0, FORCE[2]))):
        P = propagate(t, INERTIA, OMEGA0, torque=TORQUE, force=f, mass=MASS, model="full",
                      rtol=1e-13)
        res[key + "_exact"] = P.velocity
        res["R_exact"] = P.R_NB
    res["numerical_time"] = time.perf_counter() - t0
    res["attitude_error"] = rotation_angle_between(dcm_from_euler312(ang), res["R_exact"])
    return res


def report(res: dict) -> list[str]:
    lines = []
    d = res["transverse_exact"] - res["transverse_analytic"]
    lines.append(f"Figs. 2-3 (f_z = 0): max |v_x| = {np.abs(res['transverse_exact'][:, 0]).max():.4f},"
                 f" |v_y| = {np.abs(res['transverse_exact'][:, 1]).max():.4f} m/s;"
                 f" max |exact - analytic| v_x {np.abs(d[:, 0]).max():.3e},"
                 f" v_y {np.abs(d[:, 1]).max():.3e} m/s")
    d = res["axial_exact"] - res["axial_analytic"]
    lines.append(f"Figs. 4-5 (f_x = f_y = 0): max |v_x| = {np.abs(res['axial_exact'][:, 0]).max():.4e},"
                 f" |v_y| = {np.abs(res['axial_exact'][:, 1]).max():.4e} m/s;"
                 f" max |exact - analytic| v_x {np.abs(d[:, 0]).max():.3e},"
                 f" v_y {np.abs(d[:, 1]).max():.3e} m/s")
    d85 = res["axial_exact"][:, 2] - res["axial_eq85"][:, 2]
    d84 = res["axial_exact"][:, 2] - res["axial_analytic"][:, 2]
    lines.append(f"Figs. 6-7: max v_z = {res['axial_exact'][:, 2].max():.4f} m/s;"
                 f" max |exact - Eq. 85| {np.abs(d85).max():.3e},"
                 f" max |exact - Eq. 84| {np.abs(d84).max():.3e} m/s")
    dz = res["transverse_exact"][:, 2] - res["transverse_analytic"][:, 2]
    lines.append(f"v_z under transverse force: max |v_z| = {np.abs(res['transverse_exact'][:, 2]).max():.3e},"
                 f" max |exact - Eq. 84| {np.abs(dz).max():.3e} m/s")
    lines.append(f"attitude: max |phi_x|,|phi_y| = {np.abs(res['angles'][:, :2]).max():.4e} rad,"
                 f" max attitude error vs full = {res['attitude_error'].max():.3e} rad")
    lines.append(f"timing: analytic {res['analytic_time']:.2f} s, numerical {res['numerical_time']:.2f} s"
                 f" for {res['t'].size} points")
    return lines


def plot(res: dict, outdir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outdir.mkdir(parents=True, exist_ok=True)
    t = res["t"]
    paths = []

    def fig(num, title, series, ylabel):
        f, ax = plt.subplots(figsize=(6.4, 4.0))
        for y, lab, sty in series:
            ax.plot(t, y, sty, label=lab)
        ax.set_xlabel("time t (s)  [omega_z: 3.15 -> 10 rpm]")
        ax.set_ylabel(ylabel)
        ax.set_title(f"Beck & Longuski Fig. {num}: {title}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        f.tight_layout()
        p = outdir / f"beck_fig{num}.png"
        f.savefig(p, dpi=120)
        plt.close(f)
        paths.append(p)

    for num, key, what in ((2, "transverse", "transverse forces only"),
                           (4, "axial", "axial force only")):
        ex, an = res[key + "_exact"], res[key + "_analytic"]
        fig(num, f"v exact and analytic, {what}",
            [(ex[:, 0], "v_x exact", "b-"), (an[:, 0], "v_x analytic", "c--"),
             (ex[:, 1], "v_y exact", "r-"), (an[:, 1], "v_y analytic", "m--")], "m/s")
        fig(num + 1, f"v exact minus analytic, {what}",
            [(ex[:, 0] - an[:, 0], "v_x", "b-"), (ex[:, 1] - an[:, 1], "v_y", "r-")], "m/s")
    ex = res["axial_exact"][:, 2]
    fig(6, "v_z exact and analytic (Eq. 85), axial force",
        [(ex, "exact", "b-"), (res["axial_eq85"][:, 2], "Eq. 85", "c--"),
         (res["axial_analytic"][:, 2], "Eq. 84", "k:")], "m/s")
    fig(7, "v_z exact minus analytic, axial force",
        [(ex - res["axial_eq85"][:, 2], "exact - Eq. 85", "b-"),
         (ex - res["axial_analytic"][:, 2], "exact - Eq. 84", "r-")], "m/s")
    return paths


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    outdir = Path(argv[0]) if argv else Path("docs/figures")
    res = compute()
    for line in report(res):
        print(line)
    for p in plot(res, outdir):
        print("wrote", p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
