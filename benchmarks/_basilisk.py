"""Basilisk (bsk on PyPI) reference runs for the benchmarks: RK4 Spacecraft hub + extForceTorque.

Optional: only used when `bsk` is installed (`pip install -e ".[bench]"`).
"""

from __future__ import annotations

import numpy as np


def available() -> bool:
    try:
        import Basilisk.simulation.spacecraft  # noqa: F401
    except ImportError:
        return False
    return True


def run(case, dt: float, sample_every: float | None = None):
    """Integrate a rigidspin Case with Basilisk's RK4 at step ``dt`` (s).

    Returns (t, omega (N,3), R_NB (N,3,3), velocity (N,3)) sampled every
    ``sample_every`` seconds (default ``dt``) from 0 to ``case.t[-1]``.
    """
    from Basilisk.simulation import extForceTorque, spacecraft
    from Basilisk.utilities import RigidBodyKinematics as rbk
    from Basilisk.utilities import SimulationBaseClass, macros

    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("p")
    step = macros.sec2nano(dt)
    proc.addTask(sim.CreateNewTask("t", step))
    sc = spacecraft.Spacecraft()
    sc.hub.mHub = case.mass if case.mass is not None else 1.0
    sc.hub.IHubPntBc_B = np.diag(case.inertia).tolist()
    sc.hub.omega_BN_BInit = [[w] for w in case.omega0]
    sc.hub.sigma_BNInit = [[s] for s in rbk.C2MRP(np.asarray(case.R0).T)]
    sc.hub.v_CN_NInit = [[v] for v in case.v0]
    sim.AddModelToTask("t", sc)
    ext = extForceTorque.ExtForceTorque()
    ext.extTorquePntB_B = [[m] for m in case.torque_at_zero]
    if case.force_body is not None:
        ext.extForce_B = [[f] for f in case.force_body]
    sc.addDynamicEffector(ext)
    sim.AddModelToTask("t", ext)
    rec = sc.scStateOutMsg.recorder(macros.sec2nano(sample_every or dt))
    sim.AddModelToTask("t", rec)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(float(case.t[-1])))
    sim.ExecuteSimulation()
    t = rec.times() * macros.NANO2SEC
    omega = np.asarray(rec.omega_BN_B)
    R_NB = np.array([np.asarray(rbk.MRP2C(s)).T for s in rec.sigma_BN])
    v = np.asarray(rec.v_BN_N)
    return t, omega, R_NB, v
