"""Wiring of the closed forms into ``solve()``: one :class:`~rigidspin.solve.Solver` per published result.

The equations live in the family modules (``spherical``, ``axisymmetric``,
``spinup``, ``thrusting``); this module only maps a :class:`~rigidspin.case.Case`
onto their arguments, says when each applies, and packs a
:class:`~rigidspin.trajectory.Trajectory` with the result's metadata.
"""

from __future__ import annotations

SOLVERS: list = []
