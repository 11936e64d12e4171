"""How the report writes numbers: the page's template filters and the summary's number test.

:func:`fnum` decides which values count as numbers (a list counts as its smallest element);
:func:`fmt`, :func:`deviation` and :func:`pct` write them for the page. The page's templates use
them as filters and functions (:mod:`flagflutter.report.page`); they return
:class:`markupsafe.Markup`, so a missing value is written ``&ndash;`` and text is escaped once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from markupsafe import Markup, escape

__all__ = ["Deviation", "deviation", "fmt", "fnum", "pct"]

DASH = Markup("&ndash;")
"""What the page writes for a value that is missing or not finite."""


def fnum(v: Any) -> float | None:
    """``v`` as a finite float, or None (text, booleans, None, non-finite values).

    Parameters
    ----------
    v : Any
        A headline number or reference value; a list stands for its smallest element.

    Returns
    -------
    float or None
    """
    if isinstance(v, list):
        v = min(v) if v else None
    if v is None or isinstance(v, str | bool):
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def fmt(v: Any, digits: int = 4) -> Markup:
    """A value as the page writes it.

    Parameters
    ----------
    v : Any
        None (``&ndash;``), text (escaped), a list (comma-separated, ``none`` when empty), a
        boolean or integer (as is) or a float (``digits`` significant digits; scientific
        notation below 1e-3 and from 1e5 on; ``&ndash;`` when not finite).
    digits : int
        Significant digits of a float.

    Returns
    -------
    Markup
    """
    if v is None:
        return DASH
    if isinstance(v, str):
        return escape(v)
    if isinstance(v, list):
        return Markup(", ").join(fmt(x, digits) for x in v) if v else Markup("none")
    if isinstance(v, bool | int):
        return Markup(str(v))
    v = float(v)
    if not math.isfinite(v):
        return DASH
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
        return Markup(f"{v:.3e}")
    return Markup(f"{v:.{digits}g}")


@dataclass(frozen=True)
class Deviation:
    """A relative deviation in per cent, and the page's class for it."""

    percent: float

    @property
    def css_class(self) -> str:
        """``ok`` within 2 %, ``bad`` beyond 10 %, else empty."""
        d = abs(self.percent)
        return "ok" if d <= 2 else ("bad" if d > 10 else "")

    def __str__(self) -> str:
        return f"{self.percent:+.1f} %"


def deviation(ours: Any, ref: Any) -> Deviation | None:
    """100 (ours - ref) / ref, or None where either is not a number or ``ref`` is zero.

    Parameters
    ----------
    ours, ref : Any
        Values as :func:`fnum` reads them.

    Returns
    -------
    Deviation or None
    """
    a, b = fnum(ours), fnum(ref)
    if a is None or b is None or b == 0:
        return None
    return Deviation(100.0 * (a - b) / b)


def pct(a: Any, b: Any) -> Markup:
    """The deviation of ``a`` from ``b`` as text (``+1.2 %``), ``&ndash;`` when there is none."""
    d = deviation(a, b)
    return DASH if d is None else Markup(str(d))
