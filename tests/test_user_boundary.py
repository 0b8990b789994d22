"""What a new user meets at the planners' and the command line's boundary (D124): ``random_staircase``'s
seeds as numpy takes them, counts that are not whole numbers, the step planner built on a biped it does
not design steps for, and the command line's odd values."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.gaits.mixed_staircase import random_staircase

SMALL = "tzafestas-small"


def test_a_seed_is_what_numpys_default_rng_takes():
    """An int, a SeedSequence of it and a Generator seeded with it draw the same staircase (numpy's
    ``default_rng`` convention); a Generator is drawn from, so a second call on it draws the stream's
    next staircase, which a fresh generator of the same seed reproduces."""
    a = random_staircase(SMALL, 0.362, 8, seed=3)
    assert random_staircase(SMALL, 0.362, 8, seed=np.random.SeedSequence(3)) == a
    g = np.random.default_rng(3)
    first, second = random_staircase(SMALL, 0.362, 8, seed=g), random_staircase(SMALL, 0.362, 8, seed=g)
    assert first == a and second != first
    h = np.random.default_rng(3)
    assert (random_staircase(SMALL, 0.362, 8, seed=h), random_staircase(SMALL, 0.362, 8, seed=h)) == (
        first, second)
    # the sign=0 draws (flights, and one random walk of both signs) take a generator likewise
    for kw in ({"sign": 0}, {"sign": 0, "flight": None}):
        assert random_staircase(SMALL, 0.362, 8, seed=np.random.default_rng(5), **kw) == random_staircase(
            SMALL, 0.362, 8, seed=5, **kw)


def test_seed_none_draws_fresh_rises_inside_the_same_range():
    """``seed=None`` is fresh entropy (numpy's meaning): two calls draw two staircases (40 rises each, at
    the millimetre over a 3.5 cm range: a coincidence is out of reach), both inside the range a seeded
    call draws from; the rises returned are the staircase's record."""
    a = random_staircase(SMALL, 0.362, 40, seed=None)
    b = random_staircase(SMALL, 0.362, 40, seed=None)
    assert a != b
    seeded = [r for s in range(20) for r in random_staircase(SMALL, 0.362, 40, seed=s)]
    lo, hi = min(seeded), max(seeded)
    assert all(lo <= r <= hi for r in a + b), (lo, hi, min(a + b), max(a + b))


@pytest.mark.parametrize("bad, kind", [("a", TypeError), (1.5, TypeError), (3.0, TypeError), (True, TypeError),
                                       ([1, 2], TypeError), (-1, ValueError)])  # fmt: skip
def test_a_bad_seed_is_named_with_what_is_accepted(bad, kind):
    with pytest.raises(kind) as err:
        random_staircase(SMALL, 0.362, 5, seed=bad)
    words = str(err.value)
    assert words.startswith("seed must be a non-negative integer, a numpy SeedSequence or Generator, or None")
    assert words.endswith(f"got {bad!r}"), words


def test_a_whole_float_count_is_refused_saying_int():
    """``n=50.0`` is refused, as numpy refuses a float size (``rng.uniform(0, 1, 50.0)``), with the int to
    pass; 2.5 is refused without that hint (no whole number to name)."""
    with pytest.raises(TypeError, match=r"n must be an integer, got 50\.0 \(a float, even a whole one, is not "
                                        r"a count, as for numpy's sizes: pass int\(n\) = 50\)"):
        random_staircase(SMALL, 0.362, 50.0)
    with pytest.raises(TypeError) as err:
        random_staircase(SMALL, 0.362, np.float64(2.5))
    assert str(err.value) == "n must be an integer, got np.float64(2.5)"
    with pytest.raises(TypeError, match="numpy's sizes"):
        rng = np.random.default_rng(0)
        random_staircase(SMALL, 0.362, 5, flight=np.float64(3.0), sign=0, seed=rng)
