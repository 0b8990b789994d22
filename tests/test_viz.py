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


def _funcanimation_frame(fig, anim, k, dpi):
    """Frame ``k`` as matplotlib's FuncAnimation + PillowWriter grabbed it: a full draw of the
    figure saved as raw RGBA (no tight box, as Animation.save forces)."""
    import io

    import matplotlib

    from bipedlab.viz import style

    anim._func(k)
    buf = io.BytesIO()
    with matplotlib.rc_context({**style.RC, "savefig.bbox": None}):
        fig.savefig(buf, format="rgba", dpi=dpi)
    w, h = (round(v * dpi) for v in fig.get_size_inches())
    return np.frombuffer(buf.getvalue(), np.uint8).reshape(int(h), int(w), 4)[..., :3]


def test_animation_frames_are_the_full_draws_pictures(result):
    # The blitted frames (page and overlay once, the moving artists per frame) against full
    # draws of the same figure: measured, 0.1-0.2 % of the pixels differ, by at most two
    # levels of 255 (the overlay's compositing rounding); a missed or misplaced artist or
    # caption word changes hundreds. Steps counted from 8: the caption's numbers grow a digit
    # (its end moves) within the walk.
    import dataclasses

    from bipedlab.viz.animate import StickMovie, stick_animation, style

    result = dataclasses.replace(result, step=result.step + 8)
    dpi = 40
    movie = StickMovie(result, fps=20.0, dpi=dpi)
    assert movie._parts is not None  # the caption's words drawn once (else slower, same picture)
    fig, anim, n = stick_animation(result, fps=20.0)
    anim._draw_was_started = True  # drawn by hand below: no "deleted without rendering" warning
    assert len(movie) == n
    for k in (0, n // 2, n - 1):
        new, old = movie.frame(k), _funcanimation_frame(fig, anim, k, dpi)
        assert new.shape == old.shape == (*movie.size, 3)
        diff = np.abs(new.astype(int) - old.astype(int)).max(axis=2)
        assert (diff > 0).mean() < 0.005 and (diff > 2).mean() < 0.001, k
        stance = np.array([int(style.STANCE[j : j + 2], 16) for j in (1, 3, 5)])
        assert (np.abs(new.astype(int) - stance).max(axis=2) < 8).sum() > 10  # the leg is drawn
    assert not np.array_equal(movie.frame(0), movie.frame(n - 1))  # the figure moves
    movie.close()


def test_gif_frames_keep_the_picture_with_one_palette(result, tmp_path):
    from PIL import Image

    from bipedlab.viz.animate import StickMovie, animate

    animate(result, tmp_path / "a.gif", fps=20.0, dpi=40)
    movie = StickMovie(result, fps=20.0, dpi=40)
    with Image.open(tmp_path / "a.gif") as im:
        assert im.info["duration"] == 50 and im.info["loop"] == 0  # real time, looping
        for k in (0, im.n_frames - 1):
            im.seek(k)
            got = np.asarray(im.convert("RGB")).astype(int)
            diff = np.abs(got - movie.frame(k).astype(int)).max(axis=2)
            assert np.mean(diff) < 2.0 and (diff > 16).mean() < 0.01, k  # the palette's rounding


def _fake_ffmpeg(tmp_path, body: str) -> str:
    """A directory holding an ``ffmpeg`` that runs ``body`` (Python; argv and stdin as given)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "ffmpeg"
    exe.write_text(f"#!{sys.executable}\nimport sys\n{body}\n")
    exe.chmod(0o755)
    return str(bin_dir)


@pytest.mark.parametrize("dpi", [40, 41])
def test_mp4_pipes_every_frame_to_ffmpeg(result, tmp_path, monkeypatch, dpi):
    # No ffmpeg here: a stand-in records what it was given (the real one encodes it). At 41 dpi
    # the frame is 205 pixels wide: yuv420p needs even sides, a white column is added.
    from bipedlab.viz.animate import StickMovie, animate

    body = (
        "data = sys.stdin.buffer.read()\n"
        "open(sys.argv[-1], 'w').write(str(len(data)) + '\\n' + ' '.join(sys.argv[1:]))"
    )
    monkeypatch.setenv("PATH", _fake_ffmpeg(tmp_path, body), prepend=":")
    animate(result, tmp_path / "a.mp4", fps=20.0, dpi=dpi)
    nbytes, args = (tmp_path / "a.mp4").read_text().split("\n")
    movie = StickMovie(result, fps=20.0, dpi=dpi)
    h, w = movie.size
    assert (w % 2 == 1) == (dpi == 41)
    h, w = h + h % 2, w + w % 2
    assert int(nbytes) == len(movie) * h * w * 3
    assert f"-s {w}x{h} -pix_fmt rgb24 -framerate 20.0" in args and "libx264 -pix_fmt yuv420p" in args


def test_mp4_names_ffmpegs_failure(result, tmp_path, monkeypatch):
    from bipedlab.viz.animate import animate

    body = "sys.stdin.buffer.read(10)\nsys.stderr.write('Unknown encoder libx264')\nsys.exit(3)"
    monkeypatch.setenv("PATH", _fake_ffmpeg(tmp_path, body), prepend=":")
    with pytest.raises(RuntimeError, match=r"ffmpeg failed .*exit 3.*Unknown encoder libx264"):
        animate(result, tmp_path / "a.mp4", fps=20.0, dpi=40)


def _peaked(n):
    """A walk-like result whose tracking error peaks near the end (the upper right corner of its plot),
    as the tzafestas-human stair walk's second impact does on a 3-step walk."""
    from types import SimpleNamespace

    t = np.linspace(0.0, 1.6, n)
    spike = 0.05 * np.exp(-(((t - 1.5) / 0.01) ** 2))
    return SimpleNamespace(t=t, error=np.column_stack([spike, 0.2 * spike, 0.0 * t, 0.0 * t]),
                           actuated=(1, 2, 3, 4), impacts=(), average_tracking_error=lambda: 0.0)


def test_a_short_walks_legend_does_not_hide_its_peak_a_long_ones_is_fixed(monkeypatch):
    """A short walk's legends are placed by matplotlib's "best" (the fixed place, the default walk's, hid
    the tzafestas-human stair walk's peaks; D119); past BEST_LEGEND_SAMPLES, the fixed place (D118: no
    search over a long walk's samples); a legend_loc given is kept."""
    import matplotlib.pyplot as plt

    from bipedlab.viz import plots

    r = _peaked(400)
    ax = plots.plot_errors(r)
    ax.figure.canvas.draw()
    box = ax.get_legend().get_window_extent()
    peak = ax.transData.transform((1.5, 0.06))  # the summed peak's top (0.05 + 0.01)
    assert not box.contains(*peak), (box, peak)
    plt.close(ax.figure)
    monkeypatch.setattr(plots, "BEST_LEGEND_SAMPLES", 399)  # the same walk, counted as a long one
    for fn, fixed in ((plots.plot_errors, "upper right"), (plots.plot_torques, "lower right")):
        if fn is plots.plot_torques:
            r.tau = r.error
        ax = fn(r)
        assert ax.get_legend()._loc == ax.get_legend().codes[fixed]
        plt.close(ax.figure)
    ax = plots.plot_errors(r, legend_loc="center")
    assert ax.get_legend()._loc == ax.get_legend().codes["center"]
    plt.close(ax.figure)
