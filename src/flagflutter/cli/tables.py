"""Generic rich tables of JSON-like results: the human-readable output of the commands."""

from __future__ import annotations

import json
from typing import Any

from rich.table import Table


def fmt_cell(value: Any) -> str:
    """One table cell: ``-`` for nothing, 6 significant digits, short JSON for lists/objects."""
    if value is None or value == []:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, dict) and set(value) == {"real", "imag"}:
        re, im = value["real"], value["imag"]
        if isinstance(re, float | int) and isinstance(im, float | int):
            return f"{re:.6g}{im:+.6g}j"
    if isinstance(value, list | dict):
        text = json.dumps(value)
        return text if len(text) <= 60 else text[:57] + "..."
    return str(value)


def tables(data: Any, title: str) -> list[Table]:
    """Generic rich tables of a JSON-like result.

    Scalars form a two-column table; lists of equal length form one table with a column each;
    lists of records form a table with a column per key; nested objects recurse.

    Parameters
    ----------
    data
        Plain JSON data (:func:`flagflutter.jsonable.to_jsonable` of a result).
    title
        Title of the first table; nested objects add ``": key"``.

    Returns
    -------
    list[Table]
        The tables, in print order.
    """
    if not isinstance(data, dict):
        table = Table(title=title)
        table.add_column("value")
        table.add_row(fmt_cell(data))
        return [table]
    scalars: dict[str, Any] = {}
    columns: dict[int, dict[str, list[Any]]] = {}
    nested: list[Table] = []
    for key, value in data.items():
        is_complex = isinstance(value, dict) and set(value) == {"real", "imag"}
        if isinstance(value, dict) and not is_complex:
            nested += tables(value, f"{title}: {key}")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            nested += _records(value, f"{title}: {key}")
        elif isinstance(value, list) and value and all(isinstance(v, str) for v in value):
            scalars[key] = "; ".join(value)
        elif isinstance(value, list) and value and not any(isinstance(v, list) for v in value):
            columns.setdefault(len(value), {})[key] = value
        else:
            scalars[key] = value
    out: list[Table] = []
    if scalars:
        table = Table(title=title)
        table.add_column("quantity")
        table.add_column("value", justify="right")
        for key, value in scalars.items():
            table.add_row(key, fmt_cell(value))
        out.append(table)
    for group in columns.values():
        table = Table(title=title if not out else None)
        table.add_column("#", justify="right")
        for key in group:
            table.add_column(key, justify="right")
        for i, row in enumerate(zip(*group.values(), strict=True)):
            table.add_row(str(i + 1), *(fmt_cell(v) for v in row))
        out.append(table)
    return out + nested


def _records(rows: list[dict[str, Any]], title: str) -> list[Table]:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    table = Table(title=title)
    for key in keys:
        table.add_column(key, justify="right")
    for row in rows:
        table.add_row(*(fmt_cell(row.get(k)) for k in keys))
    return [table]
