"""An animated stick figure of a whole walk, written as GIF (and MP4 when ffmpeg is present).

The camera follows the hip; one frame every ``1/fps`` seconds of simulated time, so the
animation plays in real time. Pillow (a matplotlib dependency) writes the GIF.

The frames are drawn once each (D103): what never changes on screen (the white page, the
legend, the caption's words) is rendered once, and each frame redraws only what moves (the
ground and its marks under the moving camera, the stick figure, the COM and its trail, the
caption's numbers) and grabs the Agg buffer directly. matplotlib's ``FuncAnimation`` +
``PillowWriter`` drew every frame twice, the legend's layout and the caption's glyphs each
time, and Pillow chose a palette per frame; here one palette, chosen from a few frames,
serves them all. :func:`stick_animation` (for notebooks) is the same figure as a
``FuncAnimation``.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np

from . import style
from .plots import com_positions
from .stick import stick_parts, terrain_profile

#: The most frames an animation is drawn with: each is kept as a 360 x 302 palette image until the
#: file is written (~0.1 MB at 72 dpi, so ~2 GB here). ``fps=1e6`` on a 3-step walk asked for 1.1
#: million frames and ran 455 s into a MemoryError (D167); bipedlab walk's longest (300 s at 15 fps)
#: is 4500.
MAX_FRAMES = 20_000
#: A GIF's frame delay is in hundredths of a second: a faster one cannot be written (Pillow's
#: ``duration=int(1000 / fps)`` ms becomes 0 above 1000 fps, and viewers slow anything under 2 cs).
MAX_GIF_FPS = 100.0
#: Margin (m) around the view within which a static line is drawn (its antialiased edge).
_CULL = 0.05
#: The caption's text up to here (the model's name and this) is the same in every frame.
CAPTION_SPLIT = "   t ="
#: ... and from here on.
CAPTION_END = "   (ground marks 0.5 m)"
_DIGITS = str.maketrans("123456789", "000000000")
#: Frames sampled to choose the GIF's palette (the first, evenly spaced ones, the last).
PALETTE_SAMPLES = 5


def frame_indices(result, fps: float) -> np.ndarray:
    """Sample indices of the frames: the sample at or after each multiple of ``1/fps`` s."""
    if not fps > 0:
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    times = np.arange(result.t[0], result.t[-1] + 1e-12, 1.0 / fps)
    idx = np.searchsorted(result.t, times).clip(0, result.t.size - 1)
    if idx[-1] != result.t.size - 1:  # end on the last sample: a fall is seen to its end
        idx = np.append(idx, result.t.size - 1)
    return idx


def check_fps(fps, suffix: str = ".gif") -> None:
    """Refuse a frame rate no animation of kind ``suffix`` can be written at: not a positive finite
    number, or beyond what a GIF holds. Needs no Result, so :func:`bipedlab.walk.walk` asks it before
    it simulates (review16: ``fps=1000`` was refused only after the data and figures were written)."""
    if not (isinstance(fps, int | float | np.number) and not isinstance(fps, bool) and fps > 0
            and np.isfinite(fps)):  # fmt: skip
        raise ValueError(f"fps must be a positive finite number, got {fps!r}")
    if suffix == ".gif" and fps > MAX_GIF_FPS:
        raise ValueError(f"fps {fps:g} is beyond what a GIF holds (its frame delay is in hundredths of a "
                         f"second: at most {MAX_GIF_FPS:g} fps)")  # fmt: skip


def _check_frames(result, model, fps, path: Path) -> None:
    """Refuse, before any drawing, an animation that cannot be written: a frame rate a GIF cannot
    hold, more frames than :data:`MAX_FRAMES`, a model that is not the run's."""
    check_fps(fps, path.suffix)
    if result.t.size == 0:  # a Result sliced to nothing: an IndexError else
        raise ValueError("an animation draws a Result's samples, and this one has none")
    span = float(result.t[-1] - result.t[0])
    frames = span * float(fps)
    if frames > MAX_FRAMES:
        raise ValueError(f"fps {fps:g} over the walk's {span:.3g} s is about {frames:.3g} frames, more than "
                         f"the {MAX_FRAMES} an animation is drawn with (each is held until the file is "
                         f"written): lower fps, or animate a part of the walk")  # fmt: skip
    model = model if model is not None else result.model
    n = getattr(model, "n_links", None)
    if n != result.theta.shape[1]:
        raise ValueError(f"model {getattr(model, 'name', model)!r} has {n} links; the run's angles have "
                         f"{result.theta.shape[1]} ({result.model_name})")  # fmt: skip


def animate(result, path, *, model=None, terrain=None, fps: float = 15.0, dpi: int = 72, progress=None):
    """Write the walk as an animated GIF (``.gif``) or MP4 (``.mp4``, needs ffmpeg).

    Parameters
    ----------
    result : Result
        A simulated walk.
    path : str or Path
        Output file; the suffix chooses the writer.
    model : BipedModel, optional
        The plant, default ``result.model``.
    terrain : AbstractTerrain, optional
        Ground to draw (default flat at 0).
    fps : float
        Frames per second of simulated time (real-time playback).
    dpi : int
        Resolution (72: 360 x 302 pixels; a 20-step GIF of about 0.5 MB).
    progress : callable, optional
        ``progress(frame_number, total)`` after each frame (e.g. a tqdm bar's update).

    Returns
    -------
    Path
    """
    from .._paths import check_output_file

    path = Path(path)
    if path.suffix not in (".gif", ".mp4"):
        raise ValueError(f"animation path must end in .gif or .mp4, got {str(path)!r}")
    if path.suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError("writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
    _check_frames(result, model, fps, path)
    # Checked before any frame is drawn (a missing folder was Pillow's FileNotFoundError after the
    # drawing), and made, as bipedlab's other outputs make theirs.
    path = check_output_file(path, "animation path")
    path.parent.mkdir(parents=True, exist_ok=True)
    import matplotlib

    with matplotlib.rc_context(style.RC):  # the house style, read at drawing time too
        movie = StickMovie(result, model=model, terrain=terrain, fps=fps, dpi=dpi)
        try:
            if path.suffix == ".gif":
                _write_gif(movie, path, fps, progress)
            else:
                _write_mp4(movie, path, fps, progress)
        finally:
            movie.close()
    return path


def _write_gif(movie, path: Path, fps: float, progress) -> None:
    n = len(movie)
    picks = np.unique(np.linspace(0, n - 1, min(PALETTE_SAMPLES, n)).round().astype(int))
    # One palette for every frame: the picture's colours (the page, four artists' colours and
    # their antialiased blends) are the same in every frame, so a few frames show them all.
    palette = GifPalette(np.concatenate([movie.frame(k) for k in picks]))
    frames = []
    for k in range(n):
        frames.append(palette.image(movie.frame(k)))
        if progress is not None:
            progress(k, n)
    # As matplotlib's PillowWriter wrote it: one frame per 1/fps s, looping.
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0)


def _packed(rgb: np.ndarray) -> np.ndarray:
    rgb = rgb.reshape(-1, 3).astype(np.uint32)
    return (rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2]


class GifPalette:
    """One GIF palette for a whole animation, chosen from sample frames' pixels.

    The ``exact`` most frequent colours are kept as they are (the page's white, the artists'
    own colours: a median cut would average them into a grey page), the rest of the 256 come
    from a median cut of the samples (the antialiased blends). Each pixel then takes its
    nearest palette colour, exactly (Pillow's own mapping to a given palette is approximate:
    it turned the white page into (252, 252, 252)), looked up once per distinct colour.
    """

    def __init__(self, pixels: np.ndarray, exact: int = 32):
        from PIL import Image

        colours, counts = np.unique(_packed(pixels), return_counts=True)
        common = colours[np.argsort(counts, kind="stable")[::-1][:exact]]
        table = [((c >> 16) & 255, (c >> 8) & 255, c & 255) for c in common.tolist()]
        if colours.size > len(table):
            cut = Image.fromarray(pixels).quantize(256 - len(table), method=Image.Quantize.MEDIANCUT)
            flat = cut.getpalette()[: 3 * (256 - len(table))]
            table += [tuple(flat[j : j + 3]) for j in range(0, len(flat), 3)]
        self.colours = np.array(table, dtype=np.int32)
        self._lut = np.full(1 << 24, -1, dtype=np.int16)  # colour -> palette index, as met

    def indices(self, rgb: np.ndarray) -> np.ndarray:
        """The palette index of each pixel of ``rgb`` (h, w, 3), as uint8 of shape (h, w)."""
        packed = _packed(rgb)
        idx = self._lut[packed]
        new = np.unique(packed[idx < 0])
        if new.size:
            c = np.stack([(new >> 16) & 255, (new >> 8) & 255, new & 255], axis=1).astype(np.int32)
            d = ((c[:, None, :] - self.colours[None, :, :]) ** 2).sum(axis=2)
            self._lut[new] = np.argmin(d, axis=1)
            idx = self._lut[packed]
        return idx.astype(np.uint8).reshape(rgb.shape[:2])

    def image(self, rgb: np.ndarray):
        """``rgb`` as a Pillow "P" image on this palette."""
        from PIL import Image

        im = Image.fromarray(self.indices(rgb), mode="P")
        im.putpalette(self.colours.astype(np.uint8).ravel().tolist())
        return im


def _write_mp4(movie, path: Path, fps: float, progress) -> None:
    h, w = movie.size
    # yuv420p halves the chroma planes: an odd side gets a white row or column (matplotlib's
    # FFMpegWriter resized the figure instead).
    pad = ((0, h % 2), (0, w % 2), (0, 0))
    h, w = h + h % 2, w + w % 2
    # The arguments of matplotlib's FFMpegWriter (libx264, yuv420p), raw RGB frames on stdin.
    cmd = [
        shutil.which("ffmpeg"), "-y", "-loglevel", "error", "-f", "rawvideo", "-vcodec", "rawvideo",
        "-s", f"{w}x{h}", "-pix_fmt", "rgb24", "-framerate", str(fps), "-i", "pipe:",
        "-vcodec", "libx264", "-pix_fmt", "yuv420p", str(path),
    ]  # fmt: skip
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    n = len(movie)
    try:
        for k in range(n):
            proc.stdin.write(np.pad(movie.frame(k), pad, constant_values=255).tobytes())
            if progress is not None:
                progress(k, n)
    except BrokenPipeError:
        pass  # ffmpeg stopped early: its message follows
    finally:
        proc.stdin.close()
        err = proc.stderr.read().decode(errors="replace")
        proc.wait()
    if proc.returncode != 0:
        raise RuntimeError(f"ffmpeg failed writing {path} (exit {proc.returncode}): {err.strip()[-500:]}")


def _scene(result, model=None, terrain=None, fps: float = 15.0):
    """The animation's figure (a plain Agg figure, no pyplot), its Axes, the artists that change
    at every frame, and ``update(k)``, which moves them and the camera to frame ``k``.

    Returns ``(fig, ax, moving, update, n_frames)``; the caption is the last of ``moving``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    model = model if model is not None else result.model
    idx = frame_indices(result, fps)
    hips = np.array([stick_parts(result, model, i)[1][0] for i in idx])
    height = float(np.ptp(stick_parts(result, model, 0)[1][:, 1])) + float(hips[0, 1] - result.foot[0, 1])
    base = hips[:, 1] - (hips[0, 1] - result.foot[0, 1])  # ground level under the hip, continuous
    gx, gy = terrain_profile(result, terrain)
    fig = Figure(figsize=(5.0, 4.2))
    FigureCanvasAgg(fig)
    fig.subplots_adjust(0, 0, 1, 1)  # no layout engine: it would re-run at every frame
    ax = fig.add_subplot()
    ax.plot(gx, gy, color=style.GROUND, lw=1.2)
    stance = ax.plot([], [], "-o", ms=2.5, lw=2.2, color=style.STANCE, label="stance leg")[0]
    swing = ax.plot([], [], "-o", ms=2.5, lw=2.2, color=style.SWING, label="swing leg")[0]
    torso = ax.plot([], [], "-", lw=2.6, color=style.TORSO, label="torso")[0]
    com = ax.plot([], [], "o", ms=5, color=style.COM, label="COM")[0]
    trail = ax.plot([], [], "-", lw=0.8, color=style.COM, alpha=0.6)[0]
    label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)
    # No axes, ticks or tick labels: re-laying them out at every frame of a moving camera
    # was 90 % of the writing time. A ground mark every 0.5 m (a longer one every metre)
    # gives the scale and shows the motion instead.
    ax.set_axis_off()
    ax.set_aspect("equal")
    for xm in np.arange(np.ceil(gx[0] * 2) / 2, gx[-1], 0.5):
        ym = float(np.interp(xm, gx, gy))
        ax.plot(
            [xm, xm],
            [ym, ym - (0.06 if abs(xm - round(xm)) < 1e-9 else 0.03)],
            color=style.GROUND,
            lw=0.8,
        )
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 0.91), ncol=4, fontsize=7)
    com_xy = com_positions(result, model)[idx]

    def update(k):
        i = idx[k]
        leg0, top, leg1 = stick_parts(result, model, i)
        stance.set_data(*leg0.T)
        torso.set_data(*top.T)
        swing.set_data(*leg1.T)
        com.set_data([com_xy[k, 0]], [com_xy[k, 1]])
        trail.set_data(*com_xy[: k + 1].T)
        ax.set_xlim(hips[k, 0] - 0.8, hips[k, 0] + 0.8)
        ax.set_ylim(base[k] - 0.1, base[k] + height + 0.3)  # room for the labels
        label.set_text(
            f"{result.model_name}{CAPTION_SPLIT} {result.t[i]:5.2f} s   step {int(result.step[i])}"
            f"{CAPTION_END}"
        )
        return stance, torso, swing, com, trail, label

    # What moves on screen: everything but the legend (fixed in the Axes' corner), in the
    # order Axes.draw draws it (by zorder, then as added).
    moving = sorted((a for a in ax.get_children() if a in ax.lines or a is label), key=lambda a: a.zorder)
    return fig, ax, moving, update, len(idx)


class StickMovie:
    """The animation's frames as RGB arrays, each drawn once (see the module's notes).

    ``frame(k)`` is the (height, width, 3) uint8 picture of frame ``k`` of
    :func:`frame_indices`, the same picture as :func:`stick_animation`'s frame ``k`` saved at
    ``dpi``, up to rounding where the overlay (the legend, the caption's fixed words) is laid
    over it (measured: 0.1 % of the pixels, by one level of 255).
    """

    def __init__(self, result, *, model=None, terrain=None, fps: float = 15.0, dpi: int = 72):
        import matplotlib

        with matplotlib.rc_context(style.RC):
            fig, ax, moving, update, n = _scene(result, model, terrain, fps)
        self.fig, self._ax, self._update, self._n = fig, ax, update, n
        fig.set_dpi(dpi)
        canvas = fig.canvas
        changing = update(0)
        self._label = label = moving[-1]
        # The caption's words (the model's name, "t =", the ground marks' note) are the same in
        # every frame: drawn with the legend, in the overlay, and only the numbers at each
        # frame, when the parts draw the very pixels of the whole caption (else the whole
        # caption at each frame).
        self._parts = self._caption_parts(label, canvas)
        if self._parts is not None:
            moving = moving[:-1] + [self._parts["middle"]]
            label.set_visible(False)
        self._moving = moving
        self.size = (int(fig.bbox.height), int(fig.bbox.width))
        # The page: white, as the figure's patch.
        for a in ax.get_children():
            a.set_visible(a is ax.patch and a.get_visible())
        canvas.draw()
        self._page = canvas.copy_from_bbox(fig.bbox)
        for a in ax.get_children():
            a.set_visible(True)
        label.set_visible(self._parts is None)
        self._key = None
        self._overlay()
        # The x range of each static line (the ground marks): those out of view are skipped.
        static = [a for a in moving if a not in changing and a in ax.lines]
        self._spans = [
            (float(np.min(a.get_xdata())), float(np.max(a.get_xdata()))) if a in static else (-np.inf, np.inf)
            for a in moving
        ]

    def _overlay(self) -> None:
        """Render what lies over every frame (the legend, the caption's words) on a transparent
        page: Axes.draw draws them after the lines."""
        fig, canvas = self.fig, self.fig.canvas
        hidden = [a for a in self._moving + [self._ax.patch] if a.get_visible()]
        for a in hidden:
            a.set_visible(False)
        fig.patch.set_alpha(0.0)
        canvas.draw()
        fig.patch.set_alpha(1.0)
        for a in hidden:
            a.set_visible(True)
        layer = np.asarray(canvas.buffer_rgba()).astype(np.float32) / 255.0
        rows, cols = np.nonzero(layer[..., 3] > 0)
        self._box = None
        if rows.size:
            self._box = (slice(rows.min(), rows.max() + 1), slice(cols.min(), cols.max() + 1))
            cut = layer[self._box]
            self._over_rgb, self._over_alpha = cut[..., :3], cut[..., 3:]

    @staticmethod
    def _caption_parts(label, canvas):
        """Three texts drawing ``label`` as one: its head (up to :data:`CAPTION_SPLIT`), middle
        (the numbers) and end (:data:`CAPTION_END`); None where they would not draw the same
        pixels.

        Glyphs are placed at sub-pixel positions from the text's origin, so each part drawn on
        the caption's baseline from the pen position after the parts before it is the whole
        caption's picture; the whole and the parts are drawn once here, alone, and compared,
        so a matplotlib that lays text out otherwise costs time, never a different picture.
        """
        from matplotlib.backends.backend_agg import get_hinting_flag
        from matplotlib.font_manager import findfont, get_font

        ax, fig = label.axes, label.figure
        text = label.get_text()
        if CAPTION_SPLIT not in text or not text.endswith(CAPTION_END) or label.get_rotation() != 0:
            return None
        split = text.index(CAPTION_SPLIT) + len(CAPTION_SPLIT)
        shown = [a for a in ax.get_children() if a is not label and a.get_visible()]
        for a in shown:
            a.set_visible(False)
        made = []
        try:
            renderer = canvas.get_renderer()
            # Where Text.draw puts the (single) line's baseline, in the Axes' equal-aspect box
            # (the same box in every frame: the camera's view has the same size throughout).
            ax.apply_aspect()
            _, info, _ = label._get_layout(renderer)
            posx, posy = label.get_transform().transform(label.get_unitless_position())
            x0, y0 = info[0][2][0] + posx, info[0][2][1] + posy
            prop = label.get_fontproperties()
            font = get_font(findfont(prop))

            def pen(before: str) -> float:
                """x of the glyph after ``before`` (FreeType's 26.6 pixels)."""
                font.set_size(prop.get_size_in_points(), fig.dpi)
                pens = np.asarray(font.set_text(before + "0", 0.0, flags=get_hinting_flag()))
                return x0 + float(pens[-1, 0]) / 64

            kw = dict(fontproperties=prop, color=label.get_color(), va="baseline", ha="left", transform=None)
            canvas.draw()
            whole = np.array(canvas.buffer_rgba())
            end = len(text) - len(CAPTION_END)
            made = [
                ax.text(x0, y0, text[:split], **kw),
                ax.text(pen(text[:split]), y0, text[split:end], **kw),
                ax.text(pen(text[:end]), y0, CAPTION_END, **kw),
            ]
            label.set_visible(False)
            canvas.draw()
            parts = np.array(canvas.buffer_rgba())
            label.set_visible(True)
            if not np.array_equal(whole, parts):
                raise ValueError("the caption's parts draw other pixels")
            widths = np.diff([pen("0123456789"[:j]) for j in range(11)])  # each digit's advance
            parts = dict(zip(("head", "middle", "end"), made, strict=True))
            tabular = bool(np.allclose(widths, widths[0], rtol=0, atol=1e-9))
            return {**parts, "split": split, "pen": pen, "tabular": tabular}
        except Exception:  # a matplotlib that lays text out otherwise: the whole caption each frame
            for a in made:
                a.remove()
            return None
        finally:
            for a in shown:
                a.set_visible(True)

    def __len__(self) -> int:
        return self._n

    def frame(self, k: int) -> np.ndarray:
        """The RGB picture of frame ``k`` (a new array)."""
        canvas, ax = self.fig.canvas, self._ax
        self._update(k)
        if self._parts is not None:
            text, split = self._label.get_text(), self._parts["split"]
            middle = text[split : len(text) - len(CAPTION_END)]
            self._parts["middle"].set_text(middle)
            # The end's place: the same for numbers of as many digits where the digits are all
            # as wide (tabular figures, as DejaVu Sans's), else looked up for each number.
            key = middle.translate(_DIGITS) if self._parts["tabular"] else middle
            if key != self._key:  # the numbers grew (9.99 s -> 10.00 s): the end moves
                self._parts["end"].set_x(self._parts["pen"](text[: len(text) - len(CAPTION_END)]))
                self._key = key
                self._overlay()
        ax.apply_aspect()  # what Axes.draw does first: the equal-aspect box of these limits
        canvas.restore_region(self._page)
        x0, x1 = ax.get_xlim()
        for a, (lo, hi) in zip(self._moving, self._spans, strict=True):
            if hi >= x0 - _CULL and lo <= x1 + _CULL:  # a ground mark out of view draws nothing
                ax.draw_artist(a)
        rgb = np.array(np.asarray(canvas.buffer_rgba())[..., :3])
        if self._box is not None:  # the overlay over it ("over" compositing, straight alpha)
            under = rgb[self._box].astype(np.float32) / 255.0
            over = self._over_rgb * self._over_alpha + under * (1.0 - self._over_alpha)
            rgb[self._box] = np.rint(over * 255.0).astype(np.uint8)
        return rgb

    def close(self) -> None:
        """Release the figure."""
        self.fig.clear()


def stick_animation(result, *, model=None, terrain=None, fps: float = 15.0):
    """The figure and matplotlib ``FuncAnimation`` of the walk, and its number of frames.

    :func:`animate` writes the same frames without it (:class:`StickMovie`, each frame drawn
    once); :meth:`bipedlab.sim.Result.animate` shows it inline in a notebook
    (:func:`bipedlab.viz.notebook.animate_inline`).
    """
    import matplotlib
    from matplotlib import animation

    with matplotlib.rc_context(style.RC):
        fig, _, _, update, n = _scene(result, model, terrain, fps)
        anim = animation.FuncAnimation(fig, update, frames=n, blit=False)
    return fig, anim, n
