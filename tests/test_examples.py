"""The papers' example cases end to end: each solves with the method its paper gives,
and agrees with the tight numerical reference (DOP853, rtol 1e-13)."""

import numpy as np
import pytest

import rigidspin
from rigidspin.solve import numerical_reference

ROMANO = {
    "romano-sphere": "romano2008.theorem1",
    "romano-theorem2": "romano2008.theorem2",
    "romano-theorem3": "romano2008.theorem3",
    "romano-theorem4": "romano2008.theorem4",
    "romano-theorem5": "romano2008.theorem5",
}


@pytest.mark.parametrize("name", sorted(ROMANO))
def test_romano_examples_exact(name):
    case = rigidspin.example(name)
    tr = rigidspin.solve(case)  # the case files ask for method = "exact"
    assert tr.method == "exact" and tr.solution == ROMANO[name]
    assert tr.exact and tr.exact_parts == ("omega", "attitude")
    ref = numerical_reference(case, rtol=1e-13)
    d = tr.difference(ref).max()
    scale = np.max(np.abs(ref.omega))
    assert d["omega"] < 1e-11 * scale  # rad/s
    assert d["attitude"] < 1e-9  # rad, over up to ~100 revolutions
    # auto picks the same exact solution
    assert rigidspin.solve(case, "auto").solution == ROMANO[name]
