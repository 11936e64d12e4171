"""Plain JSON data of results: the one conversion behind every ``--json`` and data file.

Results (frozen dataclasses with ``to_dict()``, pydantic cases, NumPy arrays and scalars, enums,
paths, dates) become ``dict``/``list``/``str``/``int``/``float``/``bool``/``None``; non-finite
floats become ``None`` (strict JSON has no NaN), complex numbers ``{"real": x, "imag": y}``.
"""

from __future__ import annotations

import dataclasses
import datetime
import enum
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["dumps_json", "to_jsonable"]



def to_jsonable(obj: Any) -> Any:
    """Convert a result to plain JSON-compatible Python objects.

    Parameters
    ----------
    obj
        Nested mappings, sequences, numbers, strings, NumPy scalars and arrays, enums, paths,
        dates, dataclasses, pydantic models, or objects with a ``to_dict()`` method.

    Returns
    -------
    Any
        The same data as ``dict``/``list``/``str``/``int``/``float``/``bool``/``None``.
        Non-finite floats (NaN, +-inf) become ``None``: strict JSON has no such numbers. Complex
        numbers become ``{"real": x, "imag": y}``.

    Raises
    ------
    TypeError
        For an object of no known conversion.
    """
    if obj is None or isinstance(obj, bool | str):
        return obj
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, enum.Enum):
        return to_jsonable(obj.value)
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, complex):
        return {"real": to_jsonable(obj.real), "imag": to_jsonable(obj.imag)}
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, Mapping):
        return {str(to_jsonable(k)): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | set | frozenset):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, datetime.date | datetime.time):
        return obj.isoformat()
    if callable(getattr(obj, "to_dict", None)):
        return to_jsonable(obj.to_dict())
    if callable(getattr(obj, "model_dump", None)):  # pydantic models
        return to_jsonable(obj.model_dump(mode="json"))
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable({f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)})
    raise TypeError(f"cannot convert {type(obj).__name__} to JSON")


def dumps_json(obj: Any) -> str:
    """Strict JSON text of ``obj`` after :func:`to_jsonable` (one line, no NaN)."""
    return json.dumps(to_jsonable(obj), allow_nan=False, ensure_ascii=False)
