"""rigidspin: closed-form rotational motion of a rigid body under constant torques.

Public API::

    from rigidspin import load_case, solve
    case = load_case("my-case.toml")      # or rigidspin.example("galileo-spinup")
    traj = solve(case)                     # method="auto" picks the published solution
    traj.omega, traj.R_NB, traj.quaternion, traj.velocity, traj.rotation
"""

from .case import Case, CaseError, Segment, load_case
from .examples import example, example_names
from .solve import MethodError, applicable_methods, solve
from .trajectory import Trajectory

__all__ = [
    "Case",
    "CaseError",
    "MethodError",
    "Trajectory",
    "applicable_methods",
    "Batch",
    "example",
    "example_names",
    "load_case",
    "solve",
    "solve_batch",
    "solve_dispersion",
    "plan",
    "Segment",
]
__version__ = "0.1.0"

#: Submodules reachable as attributes without an explicit import (``rigidspin.batch.solve_batch``).
_SUBMODULES = ("batch", "reference", "validate", "formats", "special", "analytic", "numerical", "rotations", "plots",
               "timeline", "burn", "ephemeris")


#: Top-level names imported from their module on first use (the batch module is not needed by a plain solve).
_LAZY = {"solve_batch": "batch", "solve_dispersion": "batch", "Batch": "batch", "plan": "burn"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'rigidspin' has no attribute {name!r}")
