"""flagflutter: flutter and limit-cycle oscillations of cantilevered plates in axial flow.

Implements Tang, Yamamoto & Dowell (2003), J. Fluids Struct. 17, 225-242: an inextensible
cantilevered panel with nonlinear curvature and inertia (Galerkin on cantilever modes) behind a
rigid support, coupled to a linear 3D unsteady vortex lattice in discrete time.

The Python API (docs/api.md), one function per command of the ``flagflutter`` command line::

    import flagflutter as ff

    case = ff.case_with(ff.paper_case(), **{"plate.width": 0.2})   # or ff.load_case("c.toml")
    r = ff.flutter(case)              # FlutterResult: r.flutter_speed_m_s, r.to_xarray()
    r.to_dict()                       # what `flagflutter flutter --json` prints

``ff.Case``, ``ff.load_case``, ``ff.case_with``, ``ff.paper_case``; ``ff.modes``,
``ff.flutter``, ``ff.lco``, ``ff.forced``, ``ff.branches``, ``ff.sweep``, ``ff.reproduce``
(:mod:`flagflutter.api`); ``ff.InputError``. They are imported on first use, so
``import flagflutter`` loads none of the analyses (nor numba, scipy or xarray).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from flagflutter.version import __version__ as __version__

if TYPE_CHECKING:  # for type checkers and IDEs; at run time see __getattr__
    from flagflutter.api import branches, flutter, forced, lco, modes, reproduce, sweep
    from flagflutter.case import Case, case_with, load_case, paper_case
    from flagflutter.errors import InputError

_LAZY: dict[str, str] = {
    "Case": "flagflutter.case",
    "case_with": "flagflutter.case",
    "load_case": "flagflutter.case",
    "paper_case": "flagflutter.case",
    "InputError": "flagflutter.errors",
    **{name: "flagflutter.api" for name in
       ("modes", "flutter", "lco", "forced", "branches", "sweep", "reproduce")},
}
"""Public name -> the module that defines it (imported on first access)."""

__all__ = ["Case", "InputError", "__version__", "branches", "case_with", "flutter", "forced",
           "lco", "load_case", "modes", "paper_case", "reproduce", "sweep"]


def __getattr__(name: str) -> Any:
    """Import a public name of :data:`__all__` on first access (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'flagflutter' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later accesses skip this function
    return value


def __dir__() -> list[str]:
    """The public names, the dunders and the subpackages imported so far."""
    loaded = {n for n, v in globals().items()
              if getattr(v, "__name__", "").startswith("flagflutter.") and n != "annotations"
              and type(v).__name__ == "module"}
    return sorted(set(__all__) | {n for n in globals() if n.startswith("__")} | loaded)
