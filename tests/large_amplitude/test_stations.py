"""The plate's kinematics at the lattice's stations (issue 14): the cumulative rule.

:class:`CumulativeStations` integrates r(s) = int_0^s (cos, sin) theta gap by gap between the
sorted stations (4 Gauss points a gap) instead of a 48-point rule over each [0, s_k]; checked
against a 1500-point rule (converged to round-off at these angles).
"""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.case import case_with, paper_case
from flagflutter.errors import InputError
from flagflutter.large_amplitude.common import CumulativeStations, Stations
from flagflutter.large_amplitude.plate3d import Plate3D
from flagflutter.structure.elastica.plate import elastica


@pytest.fixture(scope="module")
def stations():
    case = case_with(paper_case(), **{"lattice.chordwise": 60})
    model = elastica(case.model.modes)
    s = Plate3D(case, model).st_all.s  # the paper lattice's ring stations, colloc., edge
    return model, s, Stations(model, s, 1500)


def _error(rule, fine, a) -> float:
    r, th, jac = rule.kinematics(a)
    r0, th0, jac0 = fine.kinematics(a)
    assert np.array_equal(th, th0)  # the angle is the basis at the stations, no rule
    return max(float(np.max(np.abs(r - r0))), float(np.max(np.abs(jac - jac0))))


def test_cumulative_rule_equals_the_converged_one(stations) -> None:
    # states of the limit cycles (|theta| up to ~1.3 rad, a ~ 0.3): both rules within 2e-12
    # (units of L; measured 9e-13 and 5e-13, the fine rule's own round-off); wild states
    # (|theta| up to ~17 rad, a ~ 1): the 48-point rule is 1e-6 off, the cumulative one 5e-9
    # (its gaps are short, ~ dx / 2, whatever the angle does over the plate)
    model, s, fine = stations
    cum, old = CumulativeStations(model, s), Stations(model, s)
    rng = np.random.default_rng(1)
    for amp, bound in ((0.3, 2e-12), (1.0, 5e-8)):
        worst_cum = worst_old = 0.0
        for _ in range(10):
            a = amp * rng.standard_normal(model.n_modes)
            worst_cum = max(worst_cum, _error(cum, fine, a))
            worst_old = max(worst_old, _error(old, fine, a))
        assert worst_cum < bound
        if amp == 1.0:
            assert worst_cum < 0.1 * worst_old
    with pytest.raises(InputError, match="s: must be"):
        CumulativeStations(model, np.array([-0.1, 0.5]))
