"""The names the report gives the structural variants (the nonlinearities of the cubic model)."""

from __future__ import annotations

__all__ = ["VARIANT_LABEL"]

VARIANT_LABEL: dict[str, str] = dict(
    full="stiffness + inertia", stiffness="stiffness only", inertia="inertia only", none="linear")
"""Variant (``full``, ``stiffness``, ``inertia``, ``none``) -> its name on the page and figures."""
