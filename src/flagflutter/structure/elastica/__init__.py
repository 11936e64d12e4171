"""The geometrically exact plate: the inextensible elastica in its rotation angle (issue 8).

:mod:`~flagflutter.structure.elastica.plate` (the Ritz model: kinematics, mass, energies,
static tip load), :mod:`~flagflutter.structure.elastica.march` (implicit midpoint in canonical
variables), :mod:`~flagflutter.structure.elastica.backbone` (free-vibration backbones, exact
against cubic) and :mod:`~flagflutter.structure.elastica.tip_load` (the classical elliptic and
boundary-value references). Nondimensional as the rest of :mod:`flagflutter.structure`.
"""
