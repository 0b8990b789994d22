"""The planner's clearance distance (planning.planner._polyline_distance) against a brute-force one."""

import math

import numpy as np
import pytest

from bipedlab.planning.planner import _polyline_distance


def _brute(p, poly):
    """Least distance of p to every segment of poly, by the projection written out."""
    best = math.inf
    for (ax, ay), (bx, by) in zip(poly[:-1], poly[1:], strict=True):
        dx, dy = bx - ax, by - ay
        L2 = dx * dx + dy * dy
        t = 0.0 if L2 == 0.0 else min(1.0, max(0.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
        best = min(best, math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy)))
    return best


@pytest.mark.parametrize("kind", ["smooth", "stairs", "zigzag"])
def test_distance_matches_brute_force(kind):
    rng = np.random.default_rng({"smooth": 1, "stairs": 2, "zigzag": 3}[kind])
    xs = np.sort(rng.uniform(-0.3, 0.9, 120))
    if kind == "smooth":
        ys = 0.03 * np.sin(7 * xs)
    elif kind == "stairs":  # vertical risers: repeated x
        xs = np.repeat(np.arange(-0.3, 0.9, 0.1), 2)[1:]
        ys = 0.08 * np.repeat(np.arange(len(xs) // 2 + 1), 2)[: len(xs)]
    else:  # x not monotone: the general path
        xs = rng.uniform(-0.3, 0.9, 60)
        ys = rng.uniform(-0.05, 0.05, 60)
    poly = np.column_stack([xs, ys])
    pts = np.column_stack([rng.uniform(-0.5, 1.1, 150), rng.uniform(-0.1, 0.3, 150)])
    got = _polyline_distance(pts, poly)
    want = np.array([_brute(p, poly) for p in pts])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    assert (got > 0.0).all()
