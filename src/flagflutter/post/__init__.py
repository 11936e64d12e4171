"""Post-processing of time histories: frequency, amplitudes, steady state, classification.

Pure functions (NumPy/SciPy only, no state) for the uniformly sampled histories of the
time-marching analysis (paper Section 4.2.2, Figs. 15-16) and for the swept forced responses
of Section 4.1.1 (Fig. 3):

* :func:`dominant_frequency`, :func:`spectrum` -- Hann-windowed FFT of the mean-removed
  signal; the peak is located by zero padding plus a parabolic fit of the log magnitude.
* :func:`rms`, :func:`peak` -- the paper's r.m.s. and peak amplitude of ``w/L``.
* :func:`envelope_amplitudes`, :func:`steady_state`, :func:`classify` -- window-by-window
  amplitudes, detection of a steady limit cycle and the verdict "decay" / "lco" /
  "diverged" / "not_converged".
* :func:`rms_along_chord`, :func:`peak_along_chord` -- r.m.s. and peak of
  ``w(x)/L = q @ shapes`` at chordwise stations (Fig. 16).
* :func:`jumps`, :func:`jump_indices` -- jumps of a swept response curve (Fig. 3).

Conventions
-----------
Times are in seconds and frequencies in Hz. The signal ``y`` is whatever history is analysed,
normally the nondimensional trailing-edge deflection ``w_tip / L``; amplitudes are returned in
the units of ``y``. Time vectors must be uniformly sampled (relative spread of the steps below
1e-6), otherwise :class:`~flagflutter.errors.InputError` is raised.

Amplitudes are taken about zero (the undeflected plate, the equilibrium of the symmetric
problem) unless ``about_mean=True`` is asked for; for an LCO of the symmetric plate the mean is
zero and the two agree.

The package: :mod:`~flagflutter.post.signals`, :mod:`~flagflutter.post.steady`,
:mod:`~flagflutter.post.chord` and :mod:`~flagflutter.post.jumps`; every function is importable
from :mod:`flagflutter.post` itself.
"""

from flagflutter.post.chord import peak_along_chord, rms_along_chord
from flagflutter.post.jumps import jump_indices, jumps
from flagflutter.post.signals import dominant_frequency, peak, rms, spectrum
from flagflutter.post.steady import (
    ABSOLUTE_DECAY_FLOOR,
    SMALL_RELATIVE_AMPLITUDE,
    SteadyState,
    classify,
    envelope_amplitudes,
    steady_state,
)

__all__ = [
    "ABSOLUTE_DECAY_FLOOR",
    "SMALL_RELATIVE_AMPLITUDE",
    "SteadyState",
    "classify",
    "dominant_frequency",
    "envelope_amplitudes",
    "jump_indices",
    "jumps",
    "peak",
    "peak_along_chord",
    "rms",
    "rms_along_chord",
    "spectrum",
    "steady_state",
]
