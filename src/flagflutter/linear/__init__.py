"""The linear aeroelastic model: the coupled discrete-time system and its flutter boundary.

:mod:`~flagflutter.linear.system` assembles the paper's Eq. 24 (full lattice) and Eq. 25
(reduced-order model) from the case's structural and aerodynamic operators, built once and
evaluated at any speed; :mod:`~flagflutter.linear.transfer` and
:mod:`~flagflutter.linear.factored` give its exact z-domain structural matrix with the wake
condensed out (for fine lattices); :mod:`~flagflutter.linear.eigen` tracks the structural
eigenvalues in speed and :mod:`~flagflutter.linear.flutter` finds the flutter speed and
frequency (Section 4.1.2). :mod:`~flagflutter.linear.natural_modes` is the in-vacuo analysis.
The nonlinear models (:mod:`flagflutter.cubic`) build on this package; it imports none of them.
"""
