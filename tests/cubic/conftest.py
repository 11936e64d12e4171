"""Fixtures shared by the tests of the paper's cubic model: the built-in case's operators."""

from __future__ import annotations

import pytest

from flagflutter.case import Case
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model


@pytest.fixture(scope="package")
def model():
    """The speed-independent operators of the paper's case (read only: built once)."""
    return build_model(Case())


@pytest.fixture(scope="package")
def rom_flutter(model):
    """The ROM's flutter point of the paper's case (Ra = 11), around which the LCO runs."""
    return run_flutter(Case(), aero="rom", model=model, speed_range=(15.0, 45.0), points=16)
