"""Perturbed plants for the uncertainty studies."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.models.uncertainty import PATTERNS, perturb

M = models.get("tzafestas-small")


def ratios(p, attr):
    base = [getattr(s, attr) for leg in M.legs for s in leg] + [getattr(M.torso, attr)]
    new = [getattr(s, attr) for leg in p.legs for s in leg] + [getattr(p.torso, attr)]
    return np.array(new) / np.array(base)


@pytest.mark.parametrize("level", [0.1, 0.45, 2.0])
def test_factors_stay_in_the_band(level):
    for pattern in PATTERNS:
        p = perturb(M, level, pattern=pattern, seed=3)
        for attr in ("mass", "inertia"):
            r = ratios(p, attr)
            assert np.all(r >= 1 / (1 + level) - 1e-12) and np.all(r <= 1 + level + 1e-12)
        assert p.total_mass > 0


def test_deterministic_patterns():
    assert np.allclose(ratios(perturb(M, 0.45, pattern="heavy"), "mass"), 1.45)
    assert np.allclose(ratios(perturb(M, 2.0, pattern="light"), "mass"), 1 / 3)
    th = perturb(M, 0.5, pattern="torso-heavy")
    assert th.torso.mass == pytest.approx(1.5 * M.torso.mass) and th.legs[0][0].mass == pytest.approx(
        M.legs[0][0].mass / 1.5
    )


def test_random_draws_are_seeded_and_differ_per_segment():
    a, b = perturb(M, 0.45, pattern="random", seed=1), perturb(M, 0.45, pattern="random", seed=1)
    c = perturb(M, 0.45, pattern="random", seed=2)
    assert a == b and a != c
    r = ratios(a, "mass")
    assert len(set(np.round(r, 12))) == r.size  # every segment its own draw


def test_lengths_and_com_stay_consistent():
    p = perturb(M, 0.45, 0.45, e_l=0.10, e_d=0.20, pattern="heavy")
    assert np.allclose(ratios(p, "length"), 1.10)
    for leg in p.legs:
        for s in leg:
            assert s.com <= s.length


def test_bad_input():
    with pytest.raises(ValueError, match="unknown uncertainty pattern 'worst'"):
        perturb(M, 0.1, pattern="worst")
    with pytest.raises(ValueError, match="needs a seed"):
        perturb(M, 0.1, pattern="random")
    with pytest.raises(ValueError, match="e_m"):
        perturb(M, -0.1)
