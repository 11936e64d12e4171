"""``flagflutter reproduce``: the paper, figure by figure, as a report folder.

:func:`reproduce` runs the stages of :func:`.stages.plan` (by model: :mod:`.linear_stages`,
:mod:`.cubic_stages`, :mod:`.large_amplitude_stage`; cached by :mod:`.cache`), draws the figures
(:mod:`.figures`: :mod:`.linear_figures`, :mod:`.cubic_figures`, :mod:`.large_amplitude_figure`),
and writes ``summary.json`` (:mod:`.summary`) and the page (:mod:`.page`, from the Jinja2
templates in ``templates/``). Reference values of the paper and the experiment are read from
``data/paper_reference.toml`` (:mod:`.reference`).
"""

from __future__ import annotations

from flagflutter.report.reproduce import ReproduceResult, StageTiming, reproduce

__all__ = ["ReproduceResult", "StageTiming", "reproduce"]
