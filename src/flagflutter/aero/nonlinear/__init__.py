"""Nonlinear vortex lattices: the surface and its wake follow the deformed plate (issue 8).

:mod:`~flagflutter.aero.nonlinear.sheet2d` (2D point-vortex sheet, infinite span),
:mod:`~flagflutter.aero.nonlinear.rings3d` (3D vortex rings on a spanwise-uniform deformed
surface, the wake shed from the actual trailing edge) and their compiled Biot-Savart kernel
:mod:`~flagflutter.aero.nonlinear.ring_kernel`. Used by :mod:`flagflutter.large_amplitude`.
"""
