"""Seeded random cases shared by the test modules (not a test module itself)."""

from __future__ import annotations

import numpy as np

from rigidspin import Case


def spinup_case(rng, *, prolate=False, down=False, big=False, T=None, n=41, force=False) -> Case:
    """A random asymmetric spin-up (or spin-down) case, spin about the major (or minor) axis 3.

    ``T``: end time, s (default one of 1, 5, 30 s, drawn); ``force``: add a random body force
    (10 N scale) and a 2000 kg mass, drawn after everything else.
    """
    I3 = rng.uniform(3000, 5000)
    if prolate:
        I1 = I3 * rng.uniform(1.1, 1.6)
        I2 = I1 * rng.uniform(0.85, 1.0)
    else:
        I1 = I3 * rng.uniform(0.55, 0.9)
        I2 = max(I1 * rng.uniform(0.5 if big else 0.9, 1.0), I3 - I1 + 1.0)
    w3 = rng.uniform(0.2, 0.5) * rng.choice([-1.0, 1.0])
    wt = rng.normal(size=2) * (0.05 if big else 0.01)
    M3 = rng.uniform(5, 15) * np.sign(w3) * (-1.0 if down else 1.0)
    Mt = rng.normal(size=2)
    T = float(rng.choice([1.0, 5.0, 30.0])) if T is None else T
    if down:
        T = min(T, 0.5 * abs(w3) * I3 / abs(M3))
    kw = dict(force_body=rng.normal(size=3) * 10.0, mass=2000.0) if force else {}
    return Case(inertia=[I1, I2, I3], omega0=[*wt, w3], torque_body=[*Mt, M3], t=np.linspace(0, T, n), **kw)


#: An exact three-phase timeline of an axisymmetric body (case-file text): a Theorem 2 spin-up, an Euler-Poinsot
#: coast, a Theorem 2 despin; 120 s, 13 output times. The adapters' tests write it to files and read it back.
EXACT_TIMELINE = """
name = "exact-timeline"
[body]
inertia = [1200.0, 1200.0, 400.0]
[initial]
omega = [0.002, -0.001, 0.05]
[time]
stop = 120.0
num = 13
[[segment]]
name = "spin-up"
duration = 40.0
[segment.torque]
body = [0.0, 0.0, 2.0]
[[segment]]
name = "coast"
duration = 50.0
[[segment]]
name = "despin"
duration = 30.0
[segment.torque]
body = [0.0, 0.0, -1.5]
"""


def exact_timeline() -> Case:
    """:data:`EXACT_TIMELINE` as a case."""
    import tomllib

    return Case.from_dict(tomllib.loads(EXACT_TIMELINE))
