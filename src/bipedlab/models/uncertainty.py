"""Parametric uncertainty: perturbed plants for the robustness studies (Tzafestas §4.4-4.5).

An uncertainty level e multiplies a parameter by a factor in [1/(1+e), 1+e], so that even
200 % uncertainty keeps every mass and inertia positive (a factor 1 - e would not). Patterns:

* ``"heavy"``: every factor 1 + e; ``"light"``: every factor 1/(1+e);
* ``"torso-heavy"``: torso 1 + e, legs 1/(1+e); ``"torso-light"``: the reverse;
* ``"random"``: independent log-uniform factors in [1/(1+e), 1+e] per segment, per leg and
  per parameter, drawn from ``numpy.random.SeedSequence(seed)`` (reproducible).

Masses and inertias use ``e_m``, ``e_I``; lengths and COM distances ``e_l``, ``e_d`` (COM
distances are clipped to stay on their link).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import _validation as check
from .description import BipedModel, Segment

PATTERNS = ("heavy", "light", "torso-heavy", "torso-light", "random")

__all__ = ["perturb", "PATTERNS"]


def _factor(level, sign):
    return (1.0 + level) ** sign


def perturb(
    model: BipedModel, e_m=0.0, e_I=None, e_l=0.0, e_d=0.0, *, pattern="heavy", seed=None
) -> BipedModel:
    """A plant perturbed at levels (e_m, e_I, e_l, e_d) with a pattern (see the module).

    Examples
    --------
    >>> from bipedlab import models
    >>> from bipedlab.models.uncertainty import perturb
    >>> p = perturb(models.get("tzafestas-small"), 0.45, pattern="heavy")
    >>> round(p.torso.mass / models.get("tzafestas-small").torso.mass, 2)
    1.45
    """
    e_m = check.nonnegative("e_m", e_m)
    e_I = e_m if e_I is None else check.nonnegative("e_I", e_I)
    e_l = check.nonnegative("e_l", e_l)
    e_d = check.nonnegative("e_d", e_d)
    if pattern not in PATTERNS:
        raise ValueError(f"unknown uncertainty pattern {pattern!r}; known: {', '.join(PATTERNS)}")
    if pattern == "random" and seed is None:
        raise ValueError("pattern 'random' needs a seed")
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed))) if pattern == "random" else None

    def sign(is_torso):
        if pattern == "heavy":
            return 1.0
        if pattern == "light":
            return -1.0
        if pattern == "torso-heavy":
            return 1.0 if is_torso else -1.0
        if pattern == "torso-light":
            return -1.0 if is_torso else 1.0
        return rng.uniform(-1.0, 1.0)  # log-uniform factor

    def scale(seg: Segment, is_torso: bool) -> Segment:
        fm, fi, fl, fd = (_factor(lv, sign(is_torso)) for lv in (e_m, e_I, e_l, e_d))
        length = seg.length * fl
        com = min(seg.com * fd, length)
        return Segment(seg.name, seg.mass * fm, length, com, seg.inertia * fi)

    legs = tuple(tuple(scale(s, False) for s in leg) for leg in model.legs)
    torso = scale(model.torso, True)
    tag = f"~e{e_m:g}-{pattern}" + (f"-{seed}" if seed is not None and pattern == "random" else "")
    return dataclasses.replace(model, name=model.name.split("~")[0] + tag, legs=legs, torso=torso)


def log_factor_bounds(level: float):
    """(1/(1+e), 1+e): the range every perturbed parameter stays in."""
    return 1.0 / (1.0 + level), 1.0 + level
