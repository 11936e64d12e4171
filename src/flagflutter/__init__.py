"""flagflutter: flutter and limit-cycle oscillations of cantilevered plates in axial flow.

Implements Tang, Yamamoto & Dowell (2003), J. Fluids Struct. 17, 225-242: an inextensible
cantilevered panel with nonlinear curvature and inertia (Galerkin on cantilever modes) behind a
rigid support, coupled to a linear 3D unsteady vortex lattice in discrete time.
"""

from flagflutter.study.runner import sweep as sweep  # parameter studies
from flagflutter.version import __version__ as __version__
