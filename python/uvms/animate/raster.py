"""Rendered animations of a :class:`~uvms.animate.scene.Scene`: matplotlib's 3-D axes on the Agg
canvas draw each frame, and the frames are streamed to the file one at a time (memory does not
grow with the length of the run):

- GIF: Pillow encodes each frame against one palette (chosen from the first, middle and last
  frames) and the file is written as it goes (header, then each frame's image block);
- MP4 (H.264, yuv420p): the raw frames are piped to an ffmpeg binary, the one bundled with the
  ``imageio-ffmpeg`` wheel or else the system's ``ffmpeg``.

The picture: the vehicle (gold) and the links (blue) as the scene's shapes, shaded by their
orientation and sorted by depth, the end effector's reference (green, dashed) and its path so far
(red), the current as an arrow (cyan, length proportional to the speed), the time and the
end-effector error, and in an inset (upper left) the reference and the path magnified in a cube
around them. Depth increases downwards (NED z down; see ``scene.to_display``).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import struct
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

from .scene import AXIS_TITLES, Scene, current_arrow_base, to_display

#: Face colours (RGB in [0, 1]) of the body kinds.
COLOURS = {
    "vehicle": np.array([0.96, 0.74, 0.12]),
    "mount": np.array([0.55, 0.55, 0.55]),
    "link": np.array([0.25, 0.45, 0.80]),
}
REF_COLOUR = "#2ca02c"
#: Figure rectangle (left, bottom, width, height) of the end effector's magnified view.
INSET_BOX = (0.0, 0.50, 0.24, 0.34)
PATH_COLOUR = "#d62728"
CURRENT_COLOUR = "#17becf"


class Renderer:
    """Draws the scene's frames as RGB arrays (H, W, 3) uint8 of ``size`` = (W, H) pixels, from a
    camera at elevation ``elev`` and azimuth ``azim`` [deg] (matplotlib's, in the display
    coordinates east, north, depth)."""

    def __init__(
        self,
        scene: Scene,
        size: tuple[int, int] = (640, 480),
        elev: float = 12.0,
        azim: float = -55.0,
        dpi: int = 100,
    ) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.ticker import MaxNLocator
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        w, h = check_size(size)
        self.scene = scene
        self.size = (w, h)
        self.fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes((0.0, 0.0, 1.0, 0.92), projection="3d")
        self.ax = ax
        lo, hi = scene.bounds()
        lo_d, hi_d = to_display(lo), to_display(hi)
        ax.set_xlim(lo_d[0], hi_d[0])
        ax.set_ylim(lo_d[1], hi_d[1])
        ax.set_zlim(hi_d[2], lo_d[2])  # depth increasing downwards
        ax.set_box_aspect(tuple(hi_d - lo_d), zoom=1.15)
        fs = max(5.0, 7.0 * h / 480)
        for setter, label in zip(
            (ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), AXIS_TITLES, strict=True
        ):
            setter(label, fontsize=fs, labelpad=-4)
        ax.tick_params(labelsize=fs * 0.85, pad=0)  # a minus sign clear of its tick
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(5))
        ax.view_init(elev=elev, azim=azim)
        self._lo_d, self._hi_d = lo_d, hi_d

        self.meshes = scene.meshes()
        self._kinds = np.concatenate(
            [np.full(len(m.quads), kind, dtype=object) for _, kind, m in self.meshes]
        )
        self._base = np.array([COLOURS[k] for k in self._kinds])
        self.poly = Poly3DCollection(np.zeros((1, 4, 3)), linewidths=0.3, zsort="average")
        ax.add_collection3d(self.poly)
        ref = scene.ref_path()
        r = to_display(ref) if ref is not None else np.zeros((0, 3))
        (self.ref,) = ax.plot(r[:, 0], r[:, 1], r[:, 2], "--", color=REF_COLOUR, lw=1.8)
        self._path = to_display(scene.ee_path())
        (self.trail,) = ax.plot([], [], [], "-", color=PATH_COLOUR, lw=1.6)
        (self.tip,) = ax.plot([], [], [], "o", color=PATH_COLOUR, ms=4)
        self.arrow = [ax.plot([], [], [], "-", color=CURRENT_COLOUR, lw=2)[0] for _ in range(3)]
        speeds = [float(np.linalg.norm(scene.frame(k).current_W)) for k in (0, len(scene) - 1)]
        self._vmax = max(max(speeds), 1e-9)
        self._errors = scene.errors()
        self.text = self.fig.text(0.01, 0.985, "", va="top", fontsize=fs * 1.15, family="monospace")
        handles = [
            Line2D([], [], color=COLOURS["vehicle"], lw=6, label="vehicle"),
            Line2D([], [], color=COLOURS["link"], lw=6, label="arm"),
            Line2D([], [], color=REF_COLOUR, ls="--", label="end effector: reference"),
            Line2D([], [], color=PATH_COLOUR, label="end effector: path"),
            Line2D([], [], color=CURRENT_COLOUR, lw=2, label="current"),
        ]
        self.fig.legend(handles=handles, loc="upper right", fontsize=fs, frameon=False)
        self._inset(r, fs, elev, azim)
        # light from above (display up), ahead and to the side
        light = np.array([0.3, -0.5, -0.8])
        self._light = light / np.linalg.norm(light)
        # the camera does not move: draw the axes, grid and legend once and each frame only the
        # moving artists over them, bodies first, then the paths and the current (never hidden)
        # (the dashed reference over the path: where they coincide both stay visible)
        self._moving = [self.poly, self.trail, self.ref, self.tip, *self.arrow, self.text]
        self._moving_inset = [self.zoom_trail, self.zoom_ref_tip, self.zoom_tip]
        for a in [*self._moving, *self._moving_inset]:
            a.set_animated(True)
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.fig.bbox)

    def polygons(self, k: int) -> np.ndarray:
        """Faces of every body at frame k in display coordinates, (faces, 4, 3)."""
        T = self.scene.poses_at(k)
        return np.concatenate(
            [to_display(Scene.place(m, T[i]))[m.quads] for i, _, m in self.meshes]
        )

    def face_colours(self, faces: np.ndarray) -> np.ndarray:
        n = np.cross(faces[:, 2] - faces[:, 0], faces[:, 3] - faces[:, 1])
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        n = n / np.where(norm > 0, norm, 1.0)
        # display z is depth: flip it so that the light's "up" is up
        lam = np.abs(n @ (self._light * np.array([1.0, 1.0, -1.0])))
        shade = (0.45 + 0.55 * lam)[:, None]
        rgb = np.clip(self._base * shade, 0.0, 1.0)
        return np.column_stack([rgb, np.ones(len(rgb))])

    def render(self, k: int) -> np.ndarray:
        """Frame k as an RGB array (H, W, 3) uint8."""
        s = self.scene
        f = s.frame(k)
        faces = self.polygons(k)
        colours = self.face_colours(faces)
        self.poly.set_verts(faces)
        self.poly.set_facecolor(colours)
        self.poly.set_edgecolor(colours)
        p = self._path[: k + 1]
        self.trail.set_data_3d(p[:, 0], p[:, 1], p[:, 2])
        self.tip.set_data_3d(p[-1:, 0], p[-1:, 1], p[-1:, 2])
        self._draw_current(f.current_W)
        err = "" if self._errors is None else f"   |e_p| = {self._errors[k] * 1e3:7.1f} mm"
        speed = np.linalg.norm(f.current_W)
        title = f"{s.title}  " if s.title else ""
        self.text.set_text(f"{title}t = {f.t:7.2f} s{err}\ncurrent {speed:.2f} m/s")
        self.canvas.restore_region(self._background)
        self.poly.do_3d_projection()
        for a in self._moving:
            (self.fig if a is self.text else self.ax).draw_artist(a)
        self.zoom_trail.set_data_3d(p[:, 0], p[:, 1], p[:, 2])
        self.zoom_tip.set_data_3d(p[-1:, 0], p[-1:, 1], p[-1:, 2])
        q = np.full(3, np.nan) if f.p_ref is None else to_display(f.p_ref)
        self.zoom_ref_tip.set_data_3d(q[:1], q[1:2], q[2:])
        for a in self._moving_inset:
            self.zoom.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()

    def _inset(self, ref: np.ndarray, fs: float, elev: float, azim: float) -> None:
        """The end effector's reference and path magnified, in a cube around them (upper left,
        below the time stamp), seen from the main camera's direction: on a 5 m vehicle a
        decimetre of error is a few pixels of the main view."""
        pts = np.vstack([ref, self._path]) if len(ref) else self._path
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        half = max(0.5 * float((pts.max(axis=0) - pts.min(axis=0)).max()), 0.01) * 1.15
        zoom = self.fig.add_axes(INSET_BOX, projection="3d")
        zoom.set_xlim(centre[0] - half, centre[0] + half)
        zoom.set_ylim(centre[1] - half, centre[1] + half)
        zoom.set_zlim(centre[2] + half, centre[2] - half)  # depth increasing downwards
        zoom.set_box_aspect((1.0, 1.0, 1.0), zoom=0.9)
        zoom.view_init(elev=elev, azim=azim)
        zoom.patch.set_visible(False)  # the main view shows through around the cube
        zoom.set_xticklabels([])
        zoom.set_yticklabels([])
        zoom.set_zticklabels([])
        zoom.tick_params(length=0)
        for axis in (zoom.xaxis, zoom.yaxis, zoom.zaxis):
            axis.set_pane_color((0.87, 0.91, 0.97, 1.0))  # apart from the main view's panes
        zoom.set_title(
            f"end effector, box {2 * half * 100:.0f} cm", fontsize=fs * 0.9, pad=0, y=0.97
        )
        zoom.plot(ref[:, 0], ref[:, 1], ref[:, 2], "--", color=REF_COLOUR, lw=1.4)
        (self.zoom_trail,) = zoom.plot([], [], [], "-", color=PATH_COLOUR, lw=1.4)
        (self.zoom_tip,) = zoom.plot([], [], [], "o", color=PATH_COLOUR, ms=3.5)
        (self.zoom_ref_tip,) = zoom.plot([], [], [], "D", color=REF_COLOUR, ms=3)
        self.zoom = zoom

    def _draw_current(self, v_W: np.ndarray) -> None:
        lo, hi = self._lo_d, self._hi_d
        span = float(max(hi[0] - lo[0], hi[1] - lo[1]))
        v = to_display(v_W)
        speed = float(np.linalg.norm(v))
        base = current_arrow_base(lo, hi)
        if speed < 1e-12:
            for line in self.arrow:
                line.set_data_3d([], [], [])
            return
        d = v / speed
        tip = base + 0.3 * span * (speed / self._vmax) * d
        side = np.cross(d, [0.0, 0.0, 1.0])
        if np.linalg.norm(side) < 1e-9:
            side = np.array([1.0, 0.0, 0.0])
        side /= np.linalg.norm(side)
        head = 0.06 * span
        segs = [
            (base, tip),
            (tip, tip - head * (d + 0.5 * side)),
            (tip, tip - head * (d - 0.5 * side)),
        ]
        for line, (a, b) in zip(self.arrow, segs, strict=True):
            line.set_data_3d([a[0], b[0]], [a[1], b[1]], [a[2], b[2]])

    def close(self) -> None:
        self.fig.clear()


def check_size(size: Any) -> tuple[int, int]:
    """(W, H) in pixels, each an integer in [64, 4096]; ValueError otherwise."""
    try:
        w, h = (int(v) for v in size)
        ok = all(float(v) == int(v) for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"size: must be two integers W, H [px] (got {size!r})") from None
    if not ok or not (64 <= w <= 4096 and 64 <= h <= 4096):
        raise ValueError(f"size: W and H must be integers in [64, 4096] px (got {size!r})")
    return w, h


# --- GIF -------------------------------------------------------------------------------------

#: Palette index of "unchanged" pixels in the GIF frames after the first.
TRANSPARENT = 255


def frame_durations_cs(count: int, fps: float) -> list[int]:
    """GIF delays (centiseconds, the format's unit) of ``count`` frames at ``fps``: each frame ends
    at round(100 (k + 1) / fps) cs, so the total is the playback length to 10 ms."""
    ends = [round(100.0 * (k + 1) / fps) for k in range(count)]
    return [b - a for a, b in zip([0, *ends[:-1]], ends, strict=True)]


class GifWriter:
    """A looping GIF89a written frame by frame with one global palette (``palette_image``'s, from
    Pillow's median-cut quantisation of sample frames); after the first frame each frame stores
    only the rectangle that changed, with its unchanged pixels transparent, drawn over the
    previous one."""

    def __init__(
        self, path: str | os.PathLike[str], size: tuple[int, int], palette_image: Any
    ) -> None:
        from PIL import Image

        self._Image = Image
        self.size = size
        self.palette_image = palette_image
        pal = list(palette_image.getpalette() or [])[: 3 * 256]
        pal += [0] * (3 * 256 - len(pal))
        self._fp: IO[bytes] = open(path, "wb")  # noqa: SIM115 - closed by close()
        w, h = size
        # logical screen: global colour table of 256 entries (flag 0x80 | size 7), background 0
        self._fp.write(b"GIF89a" + struct.pack("<HHBBB", w, h, 0xF7, 0, 0) + bytes(pal))
        # NETSCAPE2.0 application extension: loop forever
        self._fp.write(b"!\xff\x0bNETSCAPE2.0\x03\x01" + struct.pack("<H", 0) + b"\x00")
        self.frames = 0
        self._last: np.ndarray | None = None

    def write(self, rgb: np.ndarray, duration_cs: int) -> None:
        from PIL import GifImagePlugin

        Image = self._Image
        if rgb.shape != (self.size[1], self.size[0], 3):
            raise ValueError(
                f"frame: shape {rgb.shape}, expected {(self.size[1], self.size[0], 3)}"
            )
        idx = np.asarray(
            Image.fromarray(rgb, "RGB").quantize(
                palette=self.palette_image, dither=Image.Dither.NONE
            )
        )
        if self._last is None:
            sub, offset, extra = idx, (0, 0), {}
        else:
            # only the rectangle that changed, its unchanged pixels transparent, drawn over the
            # previous frame (disposal 1): the static background costs nothing
            diff = idx != self._last
            rows = np.flatnonzero(diff.any(axis=1))
            cols = np.flatnonzero(diff.any(axis=0))
            if rows.size == 0:
                rows = cols = np.array([0])
            r0, r1, c0, c1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
            sub = np.where(diff, idx, TRANSPARENT)[r0:r1, c0:c1]
            offset, extra = (c0, r0), {"transparency": TRANSPARENT}
        self._last = idx
        im = Image.frombytes("P", (sub.shape[1], sub.shape[0]), np.ascontiguousarray(sub).tobytes())
        for chunk in GifImagePlugin.getdata(
            im, offset=offset, duration=10 * int(duration_cs), disposal=1, **extra
        ):
            self._fp.write(chunk)
        self.frames += 1

    def close(self) -> None:
        if not self._fp.closed:
            self._fp.write(b";")
            self._fp.close()


def palette_from(samples: list[np.ndarray]) -> Any:
    """A P-mode image whose palette is the median-cut quantisation of the sample frames into 255
    colours (index 255 stays free: the transparent index of the GIF's later frames)."""
    from PIL import Image

    stack = np.concatenate(samples, axis=0)
    return Image.fromarray(stack, "RGB").quantize(
        colors=TRANSPARENT, method=Image.Quantize.MEDIANCUT
    )


# --- MP4 -------------------------------------------------------------------------------------


def ffmpeg_exe() -> str:
    """The ffmpeg binary: the imageio-ffmpeg wheel's, else the system's; RuntimeError naming what
    to install when there is neither."""
    try:
        import imageio_ffmpeg
    except ImportError:
        imageio_ffmpeg = None
    if imageio_ffmpeg is not None:
        try:
            return str(imageio_ffmpeg.get_ffmpeg_exe())
        except RuntimeError:
            pass
    exe = shutil.which("ffmpeg")
    if exe:
        return exe
    wheel = "found no binary" if imageio_ffmpeg is not None else "is not installed"
    raise RuntimeError(
        f"MP4 output needs an ffmpeg binary: the imageio-ffmpeg package {wheel} and there is no "
        "system ffmpeg on PATH; install one (pip install imageio-ffmpeg, or apt-get install "
        "ffmpeg), or write a .gif or .html"
    )


class Mp4Writer:
    """H.264 MP4 through an ffmpeg process reading raw RGB frames on its stdin."""

    def __init__(self, path: str | os.PathLike[str], size: tuple[int, int], fps: float) -> None:
        w, h = size
        if w % 2 or h % 2:
            raise ValueError(f"size: MP4 (yuv420p) needs even W and H (got {w}x{h})")
        self.path = Path(path)
        self.size = size
        rate = f"{fps:.6f}".rstrip("0").rstrip(".")
        cmd = [
            ffmpeg_exe(),
            "-y",
            "-loglevel",
            "error",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
            f"{w}x{h}",
            "-r",
            rate,
            "-i",
            "-",
            "-an",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
            "-crf",
            "23",
            "-movflags",
            "+faststart",
            str(self.path),
        ]
        self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
        self.frames = 0

    def write(self, rgb: np.ndarray) -> None:
        assert self._proc.stdin is not None
        try:
            self._proc.stdin.write(np.ascontiguousarray(rgb, dtype=np.uint8).tobytes())
        except BrokenPipeError:
            self.close()
        self.frames += 1

    def close(self) -> None:
        if self._proc.stdin is not None and not self._proc.stdin.closed:
            with contextlib.suppress(BrokenPipeError):
                self._proc.stdin.close()
        err = self._proc.stderr.read().decode(errors="replace") if self._proc.stderr else ""
        rc = self._proc.wait()
        if self._proc.stderr is not None:
            self._proc.stderr.close()
        if rc != 0:
            raise RuntimeError(f"{self.path}: ffmpeg failed (exit {rc}): {err.strip()}")


# --- the two outputs -------------------------------------------------------------------------


def write_raster(
    scene: Scene,
    out: str | os.PathLike[str],
    kind: str,
    size: tuple[int, int] = (640, 480),
    progress: Callable[[int, int], None] | None = None,
    **view: float,
) -> dict[str, Any]:
    """Render every frame of the scene to ``out`` (``kind`` "gif" or "mp4"), streaming; returns
    the frame count, size, fps and playback duration."""
    if kind not in ("gif", "mp4"):
        raise ValueError(f"kind: must be 'gif' or 'mp4' (got {kind!r})")
    if kind == "gif" and scene.fps > 50.0:
        raise ValueError(f"fps: a GIF frame lasts at least 20 ms, so fps <= 50 (got {scene.fps})")
    out = Path(out)
    r = Renderer(scene, size, **view)
    count = len(scene)
    writer: GifWriter | Mp4Writer
    try:
        if kind == "gif":
            samples = [r.render(k) for k in sorted({0, count // 2, count - 1})]
            writer = GifWriter(out, r.size, palette_from(samples))
            durations = frame_durations_cs(count, scene.fps)
        else:
            writer = Mp4Writer(out, r.size, scene.fps)
        try:
            for k in range(count):
                rgb = r.render(k)
                if isinstance(writer, GifWriter):
                    writer.write(rgb, durations[k])
                else:
                    writer.write(rgb)
                if progress is not None:
                    progress(k + 1, count)
        finally:
            writer.close()
    finally:
        r.close()
    return {
        "file": str(out),
        "frames": count,
        "size": list(r.size),
        "fps": scene.fps,
        "duration_s": count / scene.fps if kind == "mp4" else sum(durations) / 100.0,
        "bytes": out.stat().st_size,
    }
