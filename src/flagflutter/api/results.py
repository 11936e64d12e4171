"""Result objects of the top-level functions that have no single analysis result of their own.

:class:`LcoSweepResult` (``ff.lco(speeds=...)``) and :class:`StudyResult` (``ff.sweep``).
Like every result, each has ``to_dict()`` and, where there are curves, ``to_xarray()``;
``ff.reproduce`` returns the report's own :class:`~flagflutter.report.reproduce.ReproduceResult`.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["LcoSweepResult", "StudyResult"]


class LcoSweepResult(Sequence):
    """The runs of a limit-cycle sweep, in the order run (a sequence of per-speed results).

    Parameters
    ----------
    results
        :class:`~flagflutter.cubic.lco.LcoResult` (``model="paper"``) or
        :class:`~flagflutter.large_amplitude.limit_cycle.LargeAmplitudeLcoResult` of each
        speed, each with ``direction`` set.
    model : {"paper", "large-amplitude"}
    direction : {"up", "down", "both"}
    """

    def __init__(self, results: Sequence[Any], *, model: str, direction: str) -> None:
        self.results = list(results)
        self.model = model
        self.direction = direction

    def __getitem__(self, index: Any) -> Any:
        return self.results[index]

    def __len__(self) -> int:
        return len(self.results)

    def __iter__(self) -> Iterator[Any]:
        return iter(self.results)

    def __repr__(self) -> str:
        speeds = ", ".join(f"{r.speed_m_s:g}" for r in self.results)
        return f"LcoSweepResult(model={self.model!r}, direction={self.direction!r}, " \
               f"speeds_m_s=[{speeds}])"

    def to_list(self) -> list[dict[str, Any]]:
        """Exactly what ``flagflutter lco --speeds ... --json`` prints: one object per run.

        The large-amplitude model's runs leave out their histories (as the command does).
        """
        if self.model == "large-amplitude":
            return [r.to_dict(history=False) for r in self.results]
        return [r.to_dict() for r in self.results]

    def to_dict(self) -> dict[str, Any]:
        """``{"model", "direction", "runs"}``, ``runs`` being :meth:`to_list`."""
        return {"model": self.model, "direction": self.direction, "runs": self.to_list()}

    def to_xarray(self):
        """The sweep's numbers against the run (dimension ``run``, coordinate ``speed``).

        Every number and string of :meth:`to_list` is a variable along ``run`` (``None`` is
        NaN, or ``""`` for strings): ``rms_tip_w_over_l`` (1), ``frequency_hz`` (Hz),
        ``outcome``, ``direction``, ... Needs xarray.
        """
        import numpy as np
        import xarray as xr

        rows = self.to_list()
        keys = [k for k in rows[0] if not isinstance(rows[0][k], dict | list)] if rows else []
        data = {}
        for k in keys:
            values = [r.get(k) for r in rows]
            if all(v is None or isinstance(v, str) for v in values):
                data[k] = (("run",), np.array(["" if v is None else v for v in values]))
            else:
                data[k] = (("run",), np.array([np.nan if v is None else v for v in values],
                                              dtype=float))
        speed = np.array([r.speed_m_s for r in self.results], dtype=float)
        return xr.Dataset(data, coords={"run": np.arange(len(rows)),
                                        "speed": (("run",), speed, {"units": "m/s"})},
                          attrs={"model": self.model, "direction": self.direction})


@dataclass(frozen=True)
class StudyResult:
    """A finished parameter study (:func:`flagflutter.api.sweep`).

    Attributes
    ----------
    dataset : xarray.Dataset
        The results, grid keys as dimensions (also in ``out/results.nc``, ``results.csv``).
    out : Path
        The study folder.
    skipped, run : int or None
        Points found on disk, points run now.
    seconds : float or None
        Wall time of the run, s.

    ``result[name]`` and the other attributes of the dataset (``result.sel(...)``) read
    :attr:`dataset`.
    """

    dataset: Any
    out: Path
    skipped: int | None = None
    run: int | None = None
    seconds: float | None = None

    @property
    def points(self) -> int:
        """Points of the grid."""
        return self.dataset.attrs["points"]

    @property
    def failed(self) -> int:
        """Points that failed."""
        return self.dataset.attrs["failed"]

    def __getitem__(self, key: Any) -> Any:
        """``result[name]`` is ``result.dataset[name]``."""
        return self.dataset[key]

    def __getattr__(self, name: str) -> Any:
        """Other attributes are the dataset's (``result.sel``, ``result.attrs``), as when
        ``flagflutter.sweep`` returned the Dataset itself; ``to_dict`` is the command's."""
        if name.startswith("__") or name == "dataset":
            raise AttributeError(name)
        return getattr(self.dataset, name)

    def to_dict(self) -> dict[str, Any]:
        """Exactly what ``flagflutter sweep STUDY --out OUT --json`` prints."""
        return {"out": str(self.out), "points": self.points, "failed": self.failed,
                "skipped": self.skipped, "run": self.run, "seconds": self.seconds}

    def to_xarray(self):
        """The results as an xarray Dataset (:attr:`dataset`)."""
        return self.dataset
