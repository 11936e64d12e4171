"""The command line's ``--animate`` and ``--paraview``: paths checked first, files written after.

:func:`check_outputs` runs before any computation (a wrong suffix, an MP4 without ffmpeg, a file
where a folder should be: one-line :class:`~flagflutter.errors.InputError`);
:func:`write_outputs` draws and writes from the finished result and returns one line per file
(its size and the time it took).
"""

from __future__ import annotations

import time
from pathlib import Path

from flagflutter.case import Case
from flagflutter.viz.animation import (
    animate_flutter,
    animate_lco,
    check_animation_path,
    describe,
)
from flagflutter.viz.paraview import (
    check_paraview_path,
    write_flutter_paraview,
    write_lco_paraview,
)

__all__ = ["check_outputs", "write_outputs"]


def check_outputs(animate: Path | None, paraview: Path | None) -> None:
    """Refuse bad ``--animate`` (.gif/.mp4) and ``--paraview`` (.pvd) paths before the work."""
    if animate is not None:
        check_animation_path(animate, "--animate")
    if paraview is not None:
        check_paraview_path(paraview, "--paraview")


def write_outputs(result, case: Case, animate: Path | None, paraview: Path | None,
                  kind: str) -> list[str]:
    """Write the animation and the ParaView series of ``result`` (``kind``: "flutter" or
    "lco"); returns what was written, one line each."""
    lines = []
    if animate is not None:
        draw = animate_flutter if kind == "flutter" else animate_lco
        lines.append(describe(draw(result, case, Path(animate))))
    if paraview is not None:
        t0 = time.perf_counter()
        write = write_flutter_paraview if kind == "flutter" else write_lco_paraview
        path = write(Path(paraview), case, result)
        steps = len(list(path.with_suffix("").glob("*.vtu")))
        lines.append(f"wrote {path} ({steps} steps in {path.with_suffix('')}/, "
                     f"{time.perf_counter() - t0:.1f} s)")
    return lines
