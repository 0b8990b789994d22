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
    segments = [seg for leg in model.legs for seg in leg] + [model.torso]
    count = 4 * len(segments)  # (mass, inertia, length, com) per segment, legs first, then the torso
    if pattern == "random":
        # Log-uniform factors: one stream, drawn at once. The same doubles, in the same order,
        # as one scalar uniform(-1, 1) per parameter (numpy fills an array draw by draw).
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
        signs = rng.uniform(-1.0, 1.0, size=count).tolist()
    else:
        legs_sign, torso_sign = {
            "heavy": (1.0, 1.0), "light": (-1.0, -1.0),
            "torso-heavy": (-1.0, 1.0), "torso-light": (1.0, -1.0),
        }[pattern]  # fmt: skip
        signs = [legs_sign] * (count - 4) + [torso_sign] * 4
    tag = f"~e{e_m:g}-{pattern}" + (f"-{seed}" if seed is not None and pattern == "random" else "")
    return scaled_model(model, (e_m, e_I, e_l, e_d), signs, model.name.split("~")[0] + tag)


def scaled_model(model: BipedModel, levels, signs, name: str) -> BipedModel:
    """``model`` with each parameter p scaled to p (1 + level)^sign: ``levels`` (e_m, e_I, e_l, e_d),
    ``signs`` four per segment (mass, inertia, length, COM distance), the legs' segments first, then
    the torso (COM distances clipped to their link). What :func:`perturb`'s patterns and the path
    law's box vertices (:func:`bipedlab.control.path_tracking.box_vertices`) are made of."""
    segments = [seg for leg in model.legs for seg in leg] + [model.torso]

    def scale(k: int, seg: Segment) -> Segment:
        fm, fi, fl, fd = (_factor(lv, signs[4 * k + j]) for j, lv in enumerate(levels))
        length = seg.length * fl
        com = min(seg.com * fd, length)
        return Segment(seg.name, seg.mass * fm, length, com, seg.inertia * fi)

    scaled = [scale(k, seg) for k, seg in enumerate(segments)]
    per_leg = len(model.legs[0])
    legs = tuple(tuple(scaled[i * per_leg : (i + 1) * per_leg]) for i in range(len(model.legs)))
    return dataclasses.replace(model, name=name, legs=legs, torso=scaled[-1])


def log_factor_bounds(level: float):
    """(1/(1+e), 1+e): the range every perturbed parameter stays in."""
    return 1.0 / (1.0 + level), 1.0 + level
