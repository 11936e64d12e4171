"""Structure of the inextensible cantilevered plate: modes, Galerkin tensors, backbones.

The paper's cubic model (Eqs. 6-22): :mod:`~flagflutter.structure.modes` (cantilever modes and
quadrature), :mod:`~flagflutter.structure.tensors` (the Galerkin tensors of curvature and
inertia), :mod:`~flagflutter.structure.cubic_terms` (the nonlinear terms of one time step, the
four variants) and :mod:`~flagflutter.structure.backbone` (single-mode backbones). The exact
plate of the large-amplitude model is :mod:`flagflutter.structure.elastica`.

Everything in this subpackage is nondimensional: ``x / L``, ``w / L``, time in
``tau = sqrt(m_p L^4 / D)``, energies in ``D / L`` per unit width.
"""

from flagflutter.structure.backbone import (
    BackboneCoefficient,
    backbone_coefficients,
    backbone_frequency_ratio,
)
from flagflutter.structure.modes import (
    CantileverModes,
    CompositeGauss,
    cantilever_roots,
    composite_gauss_legendre,
    default_quadrature,
    gauss_legendre,
    mode_shapes,
)
from flagflutter.structure.tensors import StructuralTensors, assemble_tensors, structural_tensors

__all__ = [
    "BackboneCoefficient",
    "CantileverModes",
    "CompositeGauss",
    "StructuralTensors",
    "assemble_tensors",
    "backbone_coefficients",
    "backbone_frequency_ratio",
    "cantilever_roots",
    "composite_gauss_legendre",
    "default_quadrature",
    "gauss_legendre",
    "mode_shapes",
    "structural_tensors",
]
