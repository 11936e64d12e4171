"""Animations of the plate and its wake in 3D: GIF (Pillow) and MP4 (ffmpeg, where installed).

:func:`animate` draws a :class:`~flagflutter.viz.motion.Motion` with mplot3d: the rigid support
(grey) and the plate (coloured by w/L) as surfaces of span b, the wake as a translucent sheet
along the trailing edge's convected path; axes x/L, y/L, w/L (nondimensional); the speed,
frequency and amplitude in the title. :func:`animate_flutter`, :func:`animate_lco` and
:func:`animate_large_amplitude` go from a result object to the file.

A GIF of 48 frames at 5 x 4 inches and 80 dpi takes a few seconds and some hundreds of kB.
"""

from __future__ import annotations

import math
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib import animation as mpl_animation  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from flagflutter.case import Case  # noqa: E402
from flagflutter.errors import InputError  # noqa: E402
from flagflutter.paths import check_output  # noqa: E402
from flagflutter.viz.motion import (  # noqa: E402
    Motion,
    flutter_motion,
    large_amplitude_motion,
    lco_motion,
)

__all__ = ["ANIMATION_SUFFIXES", "AnimationInfo", "animate", "animate_flutter",
           "animate_large_amplitude", "animate_lco", "ffmpeg_available"]

ANIMATION_SUFFIXES = (".gif", ".mp4")


@dataclass(frozen=True)
class AnimationInfo:
    """What :func:`animate` wrote: the file, its frames, its size (bytes) and the time (s)."""

    path: Path
    frames: int
    bytes: int
    seconds: float


def ffmpeg_available() -> bool:
    """True if matplotlib's ffmpeg writer can run (an ``ffmpeg`` executable on PATH)."""
    return shutil.which("ffmpeg") is not None and mpl_animation.writers.is_available("ffmpeg")


def check_animation_path(path: Path, option: str = "--animate") -> Path:
    """Refuse a wrong suffix, an MP4 without ffmpeg or a path that cannot be written, before
    any work (:func:`flagflutter.paths.check_output`)."""
    path = Path(path)
    check_output(path, option, ANIMATION_SUFFIXES)
    if path.suffix.lower() == ".mp4" and not ffmpeg_available():
        raise InputError(f"{option}: .mp4 needs ffmpeg on PATH (e.g. apt-get install ffmpeg); "
                         f"use .gif (got '{path}')")
    return path


def animate(motion: Motion, path: Path, *, fps: int = 16, size: tuple[float, float] = (5.0, 4.0),
            dpi: int = 80) -> AnimationInfo:
    """Write ``motion`` to ``path`` (.gif by Pillow, .mp4 by ffmpeg); returns what was written.

    Parameters
    ----------
    motion : Motion
    path : Path
        .gif or .mp4; its folder is created.
    fps : int
        Frames per second of the file.
    size, dpi
        Figure size (inches) and resolution.
    """
    path = check_animation_path(Path(path), "path")
    t0 = time.perf_counter()
    fig = Figure(figsize=size)
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.86)
    half = 0.5 * motion.span
    y = np.array([-half, half])
    zmax = max(float(np.nanmax(np.abs(motion.plate_z))), float(np.nanmax(np.abs(motion.wake_z))),
               1e-3)
    xmin, xmax = -motion.support, float(np.nanmax(motion.wake_x))
    norm = matplotlib.colors.Normalize(-zmax, zmax)
    cmap = matplotlib.colormaps["coolwarm"]

    def draw(k: int) -> list:
        ax.clear()
        if motion.support > 0:
            xs = np.array([[-motion.support] * 2, [0.0] * 2])
            ax.plot_surface(xs, np.tile(y, (2, 1)), np.zeros((2, 2)), color="0.6", shade=False)
        px, pz = motion.plate_x[k], motion.plate_z[k]
        xx, yy = np.repeat(px[:, None], 2, axis=1), np.tile(y, (px.size, 1))
        zz = np.repeat(pz[:, None], 2, axis=1)
        ax.plot_surface(xx, yy, zz, facecolors=cmap(norm(zz)), shade=False, linewidth=0)
        wx, wz = motion.wake_x[k], motion.wake_z[k]
        ax.plot_surface(np.repeat(wx[:, None], 2, axis=1), np.tile(y, (wx.size, 1)),
                        np.repeat(wz[:, None], 2, axis=1), color="C0", alpha=0.25, shade=False,
                        linewidth=0)
        for edge in y:
            ax.plot(wx, np.full_like(wx, edge), wz, color="C0", lw=0.8)
            ax.plot(px, np.full_like(px, edge), pz, color="k", lw=0.8)
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(-max(half, 0.25 * (xmax - xmin)), max(half, 0.25 * (xmax - xmin)))
        ax.set_zlim(-1.2 * zmax, 1.2 * zmax)
        ax.set_xlabel("x / L")
        ax.set_ylabel("y / L")
        ax.set_zlabel("w / L")
        ax.view_init(elev=22, azim=-60)
        ax.set_title(f"{motion.title}\nt = {motion.t[k] - motion.t[0]:.4f} s", fontsize=8)
        return []

    anim = mpl_animation.FuncAnimation(fig, draw, frames=motion.frames, blit=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".gif":
        writer = mpl_animation.PillowWriter(fps=fps)
    else:
        writer = mpl_animation.FFMpegWriter(fps=fps, codec="libx264",
                                            extra_args=["-pix_fmt", "yuv420p"])
    anim.save(str(path), writer=writer, dpi=dpi)
    return AnimationInfo(path, motion.frames, path.stat().st_size, time.perf_counter() - t0)


def animate_flutter(result, case: Case, path: Path, *, frames: int = 48, periods: float = 1.0,
                    amplitude: float = 0.1, **kw) -> AnimationInfo:
    """The flutter mode of a :class:`~flagflutter.linear.flutter.FlutterResult` to ``path``."""
    return animate(flutter_motion(result, case, frames=frames, periods=periods,
                                  amplitude=amplitude), path, **kw)


def animate_lco(result, case: Case, path: Path, *, frames: int = 48, periods: float = 2.0,
                **kw) -> AnimationInfo:
    """The last ``periods`` periods of a cubic-model run (:class:`~flagflutter.cubic.lco.
    LcoResult`) or a large-amplitude run (it has ``march``) to ``path``."""
    if hasattr(result, "march"):
        return animate_large_amplitude(result, case, path, frames=frames, periods=periods, **kw)
    return animate(lco_motion(result, case, frames=frames, periods=periods), path, **kw)


def animate_large_amplitude(result, case: Case, path: Path, *, frames: int = 48,
                            periods: float = 2.0, **kw) -> AnimationInfo:
    """The last ``periods`` periods of a large-amplitude run to ``path``."""
    return animate(large_amplitude_motion(result, case, frames=frames, periods=periods), path,
                   **kw)


def gif_frames(path: Path) -> int:
    """Number of frames of a GIF file (read back by Pillow)."""
    from PIL import Image

    with Image.open(path) as im:
        return int(getattr(im, "n_frames", 1))


def describe(info: AnimationInfo) -> str:
    """One line: the file, frames, size and time."""
    kb = info.bytes / 1024
    return (f"wrote {info.path} ({info.frames} frames, {kb:.0f} kB, "
            f"{info.seconds:.1f} s)" if math.isfinite(info.seconds) else f"wrote {info.path}")
