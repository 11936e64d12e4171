"""2D large-amplitude model (exact plate + nonlinear lattice): its small-amplitude limit."""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.case import Case, case_with
from flagflutter.cubic.march import march
from flagflutter.errors import InputError
from flagflutter.large_amplitude.march2d import march_large_amplitude_2d
from flagflutter.linear.system import build_model


def _case_2d():
    return case_with(Case(), **{"lattice.chordwise": 20, "lattice.wake_rows": 400,
                                "model.aerodynamics": "2d", "lattice.force_sampling": "vortex"})


@pytest.mark.parametrize("structure", ["exact", "linear"])
def test_small_amplitude_is_the_linear_discrete_model(structure):
    """w_tip/L = 1e-5 in mode 2 at 14 m/s: the coupled march (exact or linear plate, nonlinear
    lattice) follows the linear discrete-time model (Eq. 24, 2D, the same lattice, forces at
    the vortices) step by step: 1e-5 relative over 76 steps (the nonlinear terms are O(1e-10);
    what remains is the linear model's finite relaxed wake against the kept one)."""
    case = _case_2d()
    model = build_model(case)
    u, duration = 14.0, 0.1
    res = march_large_amplitude_2d(case, u, duration, a0=np.array([0.0, 1e-5, 0.0]),
                                   structure=structure)
    assert res.stopped is None
    th0 = np.zeros(6)
    th0[4] = 1e-5
    lin = march(model.full(u), None, th0, duration, time_scale=model.time_scale,
                tip_values=model.tensors.tip)
    k = min(len(lin.tip), len(res.tip_w_over_l))
    assert k > 70
    scale = np.max(np.abs(lin.tip[:k]))
    assert np.max(np.abs(res.tip_w_over_l[:k] - lin.tip[:k])) < 1e-5 * scale
    assert np.max(np.abs(res.a[:k] - lin.q[:k])) < 1e-5 * np.max(np.abs(lin.q[:k]))


def test_bad_input_names_the_field():
    with pytest.raises(InputError, match="speed"):
        march_large_amplitude_2d(_case_2d(), -1.0, 0.1)
    with pytest.raises(InputError, match="duration"):
        march_large_amplitude_2d(_case_2d(), 10.0, 0.0)
    with pytest.raises(InputError, match="structure"):
        march_large_amplitude_2d(_case_2d(), 10.0, 0.1, structure="cubic")
