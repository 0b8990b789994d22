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


@pytest.mark.parametrize("kind", ["angles", "errors", "torques", "stick", "com"])
def test_plots_have_labelled_axes(result, kind, tmp_path):
    import matplotlib.pyplot as plt

    axes = result.plot(kind)
    ax = axes[0] if kind == "com" else axes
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


def test_com_is_the_mass_weighted_mean_of_the_link_coms(result):
    """The COM drawn (the engine's 'com' point) against the links' COMs weighted by mass."""
    from bipedlab.viz import com_positions

    com = com_positions(result)
    m = result.model
    masses = np.array([seg.mass for seg in m.links(0)])
    for i in (0, result.t.size // 2, result.t.size - 1):
        pts = m.engine.points(result.theta[i], int(result.stance[i]))
        links = np.array([pts[f"com_{k}"] for k in range(m.n_links)]) + result.foot[i]
        assert np.allclose(com[i], masses @ links / masses.sum(), atol=1e-12)


def test_angles_plot_the_tracked_outputs(result):
    """Solid lines are y = r + e: for joint-coordinate outputs, the joints q themselves."""
    import matplotlib.pyplot as plt

    ax = result.plot("angles")
    q = result.theta @ result.joint_map.T
    solid = ax.lines[0].get_ydata()
    assert np.allclose(solid[:-1], q[:-1, result.actuated[0]], atol=1e-12)
    plt.close(ax.figure)


def test_output_labels():
    from bipedlab.control.computed_torque import torso_vertical_outputs
    from bipedlab.viz import output_labels

    m = models.get("tzafestas-small")

    class R:  # the two attributes output_labels reads
        actuated = np.array([1, 2, 3, 4])
        joint_map = m.engine.layouts[0].R

    assert output_labels(R) == ["q1", "q2", "q3", "q4"]
    assert output_labels(R, torso_vertical_outputs(m)) == ["q1", "theta3", "q3", "q4"]


def test_animation_writes_a_gif_frame_per_sample_time(result, tmp_path):
    from PIL import Image

    from bipedlab.viz import animate, frame_indices

    idx = frame_indices(result, 20.0)
    assert idx[0] == 0 and idx[-1] == result.t.size - 1 and np.all(np.diff(idx) > 0)
    animate(result, tmp_path / "a.gif", fps=20.0, dpi=40)
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == len(idx)
    with pytest.raises(ValueError, match="must end in .gif or .mp4, got"):
        animate(result, tmp_path / "a.avi")
