"""Plotting hooks; and that importing bipedlab does not import matplotlib."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control import ComputedTorque


def test_import_does_not_pull_matplotlib():
    code = "import sys, bipedlab; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.fixture(scope="module")
def result():
    m = models.get("tzafestas-small")
    th0 = np.array([-0.25, -0.25, 0.0, -0.25, -0.45])
    ct = ComputedTorque(m, [0.0, 0.25, 0.25, 0.2], bandwidth=25.0)
    return simulate(m, ct, initial=(th0, [1.4, 1.4, 0, 0, 0]), steps=3, contact="record", mu=None)


@pytest.mark.parametrize("kind", ["angles", "errors", "torques", "stick"])
def test_plots_have_labelled_axes(result, kind, tmp_path):
    import matplotlib.pyplot as plt

    ax = result.plot(kind)
    assert ax.get_xlabel() and ax.get_ylabel()
    assert "(" in ax.get_xlabel() and "(" in ax.get_ylabel()  # units
    assert len(ax.lines) >= 3
    ax.figure.savefig(tmp_path / f"{kind}.png")
    assert (tmp_path / f"{kind}.png").stat().st_size > 1000
    plt.close(ax.figure)


def test_stick_points_follow_the_feet(result):
    from bipedlab.viz import stick_points

    first = stick_points(result, result.model, 0)
    assert np.allclose(first[0], result.foot[0])  # the chain starts at the stance foot
    last = stick_points(result, result.model, result.t.size - 1)
    assert np.allclose(last[0], result.foot[-1])


def test_unknown_plot_kind(result):
    with pytest.raises(ValueError, match="unknown plot kind 'pie'"):
        result.plot("pie")
