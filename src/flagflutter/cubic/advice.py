"""What to tell a user whose limit-cycle run did not end in a limit cycle.

``flagflutter lco`` (the paper's cubic model) ends "diverged" when the trailing edge passes
|w/L| = 1, the end of the cubic expansion. Why it does depends on the structural
nonlinearities kept, and the package knows it (docs/branches.md, docs/validation.md):

- with the inertia terms (``full``, ``inertia``) the Hopf bifurcation is **subcritical**: the
  branch from the flutter point bends back to lower speeds and is unstable, so beyond U_f the
  cubic model has no bounded cycle, and below U_f a disturbance above the unstable cycle grows;
- with the curvature (stiffness) term alone it is **supercritical**: a stable cycle grows from
  U_f; a divergence then means a cycle (or a start) beyond |w/L| = 1;
- with none the model is linear: above U_f the flutter mode grows without bound.

The large-amplitude model (``--model large-amplitude``, exact plate + nonlinear lattice) is
supercritical for the paper's plate, with a bounded cycle from 28.5 to 36 m/s
(docs/branches.md). :func:`lco_advice` says this in two sentences, for the case at hand.
"""

from __future__ import annotations

from typing import Any

LARGE_AMPLITUDE = "flagflutter lco --model large-amplitude --speed {speed:.4g}"
"""The command that runs the large-amplitude model at the same speed."""


def lco_advice(result: Any, initial_amplitude: float | None = None) -> str | None:
    """Why a paper-model LCO run did not give a limit cycle, and what to run instead.

    Parameters
    ----------
    result
        A :class:`flagflutter.cubic.lco.LcoResult` (its ``outcome``, ``nonlinearity``,
        ``speed_m_s``, ``speed_ratio``, ``flutter_speed_m_s``, ``divergence``, ``duration_s``).
    initial_amplitude
        The run's initial trailing-edge w/L, if known (named in the advice below U_f).

    Returns
    -------
    str or None
        The advice, or ``None`` when the outcome needs none ("lco", "decay").
    """
    outcome = getattr(result, "outcome", None)
    if outcome == "not_converged":
        return (f"The response was still changing after {result.duration_s:g} s of simulated "
                f"time; run longer, e.g. --duration {2 * result.duration_s:g}.")
    if outcome != "diverged":
        return None
    ratio = float(result.speed_ratio)
    speed = float(result.speed_m_s)
    where = (f"U = {speed:.4g} m/s is {ratio:.3f} U_f (U_f = {result.flutter_speed_m_s:.4g} m/s "
             f"of this model)")
    cause = (result.divergence or {}).get("cause", "the march stopped")
    la = (f"For a bounded cycle run the large-amplitude model (exact plate, nonlinear lattice; "
          f"supercritical for the paper's plate, bounded cycles from 28.5 to 36 m/s, "
          f"docs/large_amplitude_cli.md): {LARGE_AMPLITUDE.format(speed=speed)} with the same "
          f"case")
    nonlinearity = str(result.nonlinearity)
    if nonlinearity in ("full", "inertia"):
        terms = "inertia terms" if nonlinearity == "inertia" else "inertia and curvature terms"
        if ratio > 1.0:
            why = (f"Diverged ({cause}): {where}, and with the {terms} the cubic model is "
                   f"subcritical: its limit-cycle branch from the flutter point bends back to "
                   f"lower speeds and is unstable (flagflutter branches; docs/branches.md), so "
                   f"beyond U_f it has no bounded cycle.")
        else:
            start = "" if initial_amplitude is None else f" ({initial_amplitude:g})"
            why = (f"Diverged ({cause}): {where}, below flutter, but with the {terms} the cubic "
                   f"model is subcritical: the flat plate is stable only for disturbances "
                   f"smaller than the unstable cycle of its branch (flagflutter branches; "
                   f"docs/branches.md), and the initial amplitude{start} was above it.")
        return (f"{why} {la}; or keep the cubic model with the curvature term alone, "
                f"--nonlinearity stiffness, which is supercritical.")
    if nonlinearity == "none":
        return (f"Diverged ({cause}): {where}, and with --nonlinearity none the model is "
                f"linear: "
                + ("above U_f the flutter mode grows without bound. " if ratio > 1.0 else
                   "it should decay below U_f; the march may be too coarse. ")
                + f"Keep a nonlinearity (--nonlinearity stiffness gives a bounded cycle near "
                  f"U_f), or: {la}.")
    return (f"Diverged ({cause}): {where}. With the curvature term alone the cubic model is "
            f"supercritical (a stable cycle grows from U_f, docs/branches.md), but here the "
            f"motion passed |w/L| = 1, beyond the range of the cubic expansion: try a speed "
            f"nearer U_f or a smaller --initial-amplitude. {la}.")
