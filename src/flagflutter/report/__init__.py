"""``flagflutter reproduce``: the paper, figure by figure, as a report folder.

:func:`reproduce` runs the stages (:mod:`.stages`, cached by :mod:`.cache`), draws the figures
(:mod:`.figures`) and writes the page and ``summary.json`` (:mod:`.page`). Reference values of
the paper and the experiment are read from ``data/paper_reference.toml`` (:mod:`.reference`).
"""

from __future__ import annotations

from flagflutter.report.reproduce import ReproduceResult, StageTiming, reproduce

__all__ = ["ReproduceResult", "StageTiming", "reproduce"]
