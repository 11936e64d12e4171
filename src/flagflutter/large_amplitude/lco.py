"""The old home of the large-amplitude limit cycles, kept until its users import the new one.

The single-speed run is now :mod:`flagflutter.large_amplitude.limit_cycle`, the speed sweep
and its checkpoint store :mod:`flagflutter.large_amplitude.sweep`: this module only
re-imports their public names (``flagflutter.cli`` still looks them up here).
"""

from __future__ import annotations

from flagflutter.large_amplitude.limit_cycle import (
    DEFAULT_DURATION_S,
    DEFAULT_RTOL,
    DEFAULT_WINDOW_S,
    LargeAmplitudeLcoResult,
    run_large_amplitude_lco,
)
from flagflutter.large_amplitude.sweep import (
    CHECKPOINT_HISTORY_LIMIT,
    check_options,
    checkpoint_key,
    large_amplitude_sweep,
)

__all__ = [
    "CHECKPOINT_HISTORY_LIMIT",
    "DEFAULT_DURATION_S",
    "DEFAULT_RTOL",
    "DEFAULT_WINDOW_S",
    "LargeAmplitudeLcoResult",
    "check_options",
    "checkpoint_key",
    "large_amplitude_sweep",
    "run_large_amplitude_lco",
]
