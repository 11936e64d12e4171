"""The large-amplitude model: the exact plate in the vortex lattice that follows it (issue 8).

The geometrically exact plate (:mod:`flagflutter.structure.elastica`) in the nonlinear lattices
(:mod:`flagflutter.aero.nonlinear`): :mod:`~flagflutter.large_amplitude.march2d` (infinite
span), :mod:`~flagflutter.large_amplitude.march3d` (finite span, vortex rings), what they share
(:mod:`~flagflutter.large_amplitude.common`) and the dispatcher after the case
(:mod:`~flagflutter.large_amplitude.march`); limit cycles at one speed
(:mod:`~flagflutter.large_amplitude.limit_cycle`) and speed sweeps with checkpoints
(:mod:`~flagflutter.large_amplitude.sweep`). It uses neither the linear coupled system nor the
cubic model: its lattice and plate are its own.
"""
