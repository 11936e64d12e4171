"""The one-line messages of invalid cases: :class:`CaseError` and its wording.

Every problem with a case is reported as one line that names the dotted field and what is
allowed, e.g. ``plate.width: must be > 0 m (got -1.0)``: this module turns pydantic's
``ValidationError`` into that line (:func:`case_error`) and formats the values, units and bounds
that the messages and the commented TOML of :mod:`flagflutter.case.build` show.
"""

from __future__ import annotations

import difflib
import enum
from collections.abc import Mapping
from typing import Any

import annotated_types
from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

from flagflutter.errors import InputError

__all__ = ["CaseError", "case_error", "field_comment", "fmt_bound", "fmt_value", "toml_value"]


class CaseError(InputError):
    """An invalid case: unknown key, wrong type, out-of-range or inconsistent value.

    The message is one line naming the dotted field and what is allowed, e.g.
    ``"plate.thikness: unknown field (did you mean 'thickness'?)"``; ``field`` holds the dotted
    name (or ``None`` for file-level problems such as a missing file or invalid TOML).
    """


def fmt_bound(x: float) -> str:
    """A bound or parameter value for a message: ``0``, ``100``, ``0.5``, ``1e13``."""
    if isinstance(x, int) and not isinstance(x, bool):
        return str(x)
    if float(x).is_integer() and abs(x) < 1e4:
        return str(int(x))
    return _sci(float(x)) if abs(x) >= 1e4 else repr(float(x))


def fmt_value(x: Any, info: FieldInfo | None = None) -> str:
    """An offending input for a message, shown as the field's type would hold it."""
    if info is not None and info.annotation is float and type(x) is int:
        x = float(x)
    if isinstance(x, enum.Enum):
        x = x.value
    text = repr(x)
    return text if len(text) <= 60 else text[:57] + "..."


def _unit(info: FieldInfo | None) -> str:
    """Unit suffix (``" m"``) of a field, empty for dimensionless fields."""
    extra = info.json_schema_extra if info is not None else None
    unit = extra.get("unit", "1") if isinstance(extra, dict) else "1"
    return "" if unit == "1" else f" {unit}"


def _bounds(info: FieldInfo) -> list[tuple[str, Any]]:
    """The (operator, value) bounds of a field, from its annotated-types metadata."""
    out: list[tuple[str, Any]] = []
    for meta in info.metadata:
        for attr, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            value = getattr(meta, attr, None)
            if isinstance(meta, annotated_types.BaseMetadata) and value is not None:
                out.append((op, value))
    return out


def field_comment(info: FieldInfo) -> str:
    """The TOML comment of a field: unit, meaning, allowed values."""
    annotation = info.annotation
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return f"one of {_choices(annotation)}: {info.description}"
    unit = _unit(info).strip() or "-"
    text = f"[{unit}] {info.description}"
    bounds = _bounds(info)
    if bounds:
        text += "; " + " and ".join(f"{op} {fmt_bound(v)}" for op, v in bounds)
    return text


def _choices(cls: type[enum.Enum]) -> str:
    return ", ".join(repr(m.value) for m in cls)


def _toml_string(s: str) -> str:
    """A TOML basic string, escaping quotes, backslashes and control characters."""
    short = {'"': '\\"', "\\": "\\\\", "\n": "\\n", "\t": "\\t", "\r": "\\r"}
    out = []
    for ch in s:
        if ch in short:
            out.append(short[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _sci(x: float) -> str:
    """Shortest round-tripping scientific notation: ``7.2e10``, ``3.9e-4``."""
    for digits in range(17):
        text = f"{x:.{digits}e}"
        if float(text) == x:
            break
    mantissa, exponent = text.split("e")
    return f"{mantissa}e{int(exponent)}"


def _toml_float(x: float) -> str:
    """Shortest round-tripping TOML float; scientific notation outside [1e-3, 1e6)."""
    if x == 0.0 or 1e-3 <= abs(x) < 1e6:
        text = repr(float(x))
        return text if any(c in text for c in ".e") else text + ".0"
    return _sci(x)


def toml_value(value: Any) -> str:
    """A TOML literal for a case value."""
    if isinstance(value, enum.Enum):
        value = value.value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _toml_float(value)
    if isinstance(value, str):
        return _toml_string(value)
    raise TypeError(f"cannot write {value!r} as a TOML case value")  # pragma: no cover


def _sections(root: type[BaseModel]) -> dict[str, type[BaseModel]]:
    """The section models of ``root`` (the case), by name, in declaration order."""
    out = {}
    for name, info in root.model_fields.items():
        annotation = info.annotation
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            out[name] = annotation
    return out


def _locate(
    loc: tuple[Any, ...], root: type[BaseModel]
) -> tuple[type[BaseModel] | None, FieldInfo | None]:
    """The model holding the last element of ``loc`` (relative to ``root``) and its field info."""
    cls: type[BaseModel] | None = root
    info: FieldInfo | None = None
    for i, part in enumerate(loc):
        if cls is None or part not in cls.model_fields:
            return (cls if i == len(loc) - 1 else None), None
        info = cls.model_fields[part]
        if i < len(loc) - 1:
            annotation = info.annotation
            is_model = isinstance(annotation, type) and issubclass(annotation, BaseModel)
            cls = annotation if is_model else None
    return cls, info


def _unknown_key(loc: tuple[str, ...], given: Any, root: type[BaseModel]) -> str:
    """Message for a key that is not a field, with the closest valid name."""
    dotted = ".".join(loc)
    parent, _ = _locate(loc, root)
    candidates = list(parent.model_fields) if parent is not None else []
    at_top = parent is root
    kind = "unknown section" if at_top and isinstance(given, Mapping) else "unknown field"
    if not at_top and not candidates:  # pragma: no cover - every section has fields
        return f"{dotted}: {kind}"
    match = difflib.get_close_matches(loc[-1], candidates, n=1, cutoff=0.6)
    if match:
        hint = f"did you mean '{match[0]}'?"
    elif (
        at_top
        and not isinstance(given, Mapping)
        and (owners := [s for s, c in _sections(root).items() if loc[-1] in c.model_fields])
    ):
        hint = f"did you mean '{owners[0]}.{loc[-1]}'?"
    else:
        hint = "expected one of " + ", ".join(candidates)
    return f"{dotted}: {kind} ({hint})"


_OPS = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}
_CTX = {
    "greater_than": "gt",
    "greater_than_equal": "ge",
    "less_than": "lt",
    "less_than_equal": "le",
}


def case_error(
    exc: ValidationError, model: type[BaseModel], prefix: tuple[str, ...], root: type[BaseModel]
) -> CaseError:
    """Turn the first error of a pydantic ``ValidationError`` into a one-line :class:`CaseError`.

    Parameters
    ----------
    exc
        The validation error of ``model``.
    model
        The model that was validated.
    prefix
        Location of ``model`` inside ``root``, prepended to the error's location.
    root
        The whole case's model (:class:`flagflutter.case.Case`), where locations start.
    """
    err = exc.errors(include_url=False)[0]
    kind = err["type"]
    ctx = err.get("ctx") or {}
    inner = ctx.get("error")
    if kind == "value_error" and isinstance(inner, CaseError):
        return inner  # raised by a nested section's own validation, already located
    loc = prefix + tuple(str(p) for p in err["loc"])
    if kind == "case_constraint":
        loc = loc + tuple(str(ctx["field"]).split("."))
        return CaseError(f"{'.'.join(loc)}: {ctx['message']}", field=".".join(loc))
    dotted = ".".join(loc) if loc else "case"
    given = err.get("input")
    _, info = _locate(loc, root)
    got = fmt_value(given, info)
    annotation = info.annotation if info is not None else None
    if kind == "extra_forbidden":
        message = _unknown_key(loc, given, root)
        return CaseError(message, field=dotted)
    if kind in _OPS:
        bound = fmt_bound(ctx[_CTX[kind]])
        message = f"must be {_OPS[kind]} {bound}{_unit(info)} (got {got})"
    elif kind == "enum" or (isinstance(annotation, type) and issubclass(annotation, enum.Enum)):
        choices = _choices(annotation) if isinstance(annotation, type) else ctx.get("expected")
        message = f"must be one of {choices} (got {got})"
    elif kind in {"float_type", "float_parsing"}:
        message = f"must be a number{_in_unit(info)} (got {got})"
    elif kind == "finite_number":
        message = f"must be a finite number{_in_unit(info)} (got {got})"
    elif kind in {"int_type", "int_parsing", "int_from_float"}:
        message = f"must be an integer (got {got})"
    elif kind in {"string_type"}:
        message = f"must be a string (got {got})"
    elif kind == "string_too_short":
        message = "must not be empty"
    elif kind in {"model_type", "model_attributes_type", "dict_type"}:
        message = f"must be a table of fields (got {got})"
    else:
        message = f"{err['msg']} (got {got})"
    return CaseError(f"{dotted}: {message}", field=dotted)


def _in_unit(info: FieldInfo | None) -> str:
    unit = _unit(info).strip()
    return f" in {unit}" if unit else ""
