"""Aerodynamics: the vortex lattices of support, plate and wake (incompressible, discrete time).

The paper's linear lattice (Section 2.1, Eqs. 1-5), planar and built once per case:
:mod:`~flagflutter.aero.kernel` (Biot-Savart and Eq. 2), :mod:`~flagflutter.aero.lattice`
(geometry), :mod:`~flagflutter.aero.uvlm` (the discrete-time model A, B and the loads, Eqs. 1,
3, 4), :mod:`~flagflutter.aero.interface` (downwash modes and generalised forces, Eqs. 5, 23)
and :mod:`~flagflutter.aero.rigid` (rigid-wing checks: lift slope, Theodorsen).
:mod:`flagflutter.aero.nonlinear` holds the lattices that follow the deformed plate, used by the
large-amplitude model. Lengths are in m, speeds in m/s, as the case gives them.
"""
