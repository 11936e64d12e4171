"""The paper's model: the linear system plus the cubic structural terms (Eqs. 21-22).

Time marching (:mod:`~flagflutter.cubic.march` with its exact aerodynamic split
:mod:`~flagflutter.cubic.split_step` and compiled loops :mod:`~flagflutter.cubic.compiled`;
:mod:`~flagflutter.cubic.direct`, the paper's direct algorithm, as the reference) and its
analyses: limit cycles and speed sweeps (:mod:`~flagflutter.cubic.lco`, Section 4.2.2), the
forced response in vacuo (:mod:`~flagflutter.cubic.forced`, Section 4.1.1). Beyond the paper:
the limit-cycle branches (:mod:`~flagflutter.cubic.branches`) by harmonic balance
(:mod:`~flagflutter.cubic.harmonic_balance`), from the Hopf point and its first Lyapunov
coefficient (:mod:`~flagflutter.cubic.hopf`), by pseudo-arclength continuation
(:mod:`~flagflutter.cubic.continuation`), with Floquet stability
(:mod:`~flagflutter.cubic.floquet`).
"""
