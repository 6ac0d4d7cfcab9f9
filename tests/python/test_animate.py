"""Animations of a run (python/uvms/animate/): the scene builder against the C++ forward
kinematics, quaternion slerp, the GIF and MP4 read back and compared with the motion they show,
the HTML viewer in a real headless browser (chromium through Selenium), the command line and
bad input. Screenshots of the browser are kept in build/test-artifacts/."""

from __future__ import annotations

import json
import math
import re
import shutil
import struct
import subprocess
import sysconfig
from pathlib import Path

import numpy as np
import pytest
import uvms
from uvms import animate as ua
from uvms.animate import html as uhtml
from uvms.animate import raster
from uvms.animate.scene import Motion, Scene, link_shapes, vehicle_ellipsoid
from uvms.cli import main

ARTIFACTS = Path(__file__).resolve().parents[2] / "build" / "test-artifacts"


# --- fixtures -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def model() -> uvms.ChainModel:
    return uvms.ChainModel(uvms.paper_case_study().plant)


def paper_log(duration: float) -> uvms.CycleLog:
    cs = uvms.paper_case_study()
    cs.duration = duration
    log, _ = uvms.run_closed_loop(cs, "paper")
    return log


@pytest.fixture(scope="module")
def log_2s() -> uvms.CycleLog:
    return paper_log(2.0)


@pytest.fixture(scope="module")
def log_file(tmp_path_factory: pytest.TempPathFactory, log_2s: uvms.CycleLog) -> Path:
    p = tmp_path_factory.mktemp("animate") / "log.npz"
    uvms.write_log(p, log_2s)
    return p


def moving_vehicle(n: int = 6, east: float = 3.0, duration: float = 2.0) -> Motion:
    """A vehicle moving `east` m along y (NED) at constant speed while turning 30 deg in yaw, its
    arm still, logged at 100 Hz."""
    t = np.linspace(0.0, duration, round(100 * duration) + 1)
    s = t / duration
    p0 = np.column_stack([np.zeros_like(t), east * s, np.zeros_like(t)])
    Q0 = np.array([uvms.quat_from_axis_angle([0.0, 0.0, 1.0], math.radians(30) * x) for x in s])
    q = np.tile([0.0, -0.5, 0.5, 0.0, 0.8, 0.0][:n], (len(t), 1))
    p_ref = np.tile([1.0, 0.0, 2.5], (len(t), 1))
    h0 = np.column_stack([100 * np.sin(t), 50 * np.cos(t), 10 * t, np.zeros((len(t), 3))])
    return Motion(t=t, p0_W=p0, Q0=Q0, q=q, p_ref=p_ref, h0=h0, source="synthetic")


def vehicle_pixels(rgb: np.ndarray, exclude: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """(row, col) of the pixels of the vehicle's colour (gold, shaded) in an RGB frame."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    gold = (r > 110) & (r - b > 70) & (g > 0.55 * r) & (g < 0.92 * r) & (b < 0.45 * r)
    if exclude is not None:
        x0, y0, x1, y1 = exclude
        gold[y0:y1, x0:x1] = False
    return np.argwhere(gold)


def projected_pixel(r: raster.Renderer, p_W: np.ndarray) -> np.ndarray:
    """(row, col) where the renderer's camera puts the inertial point p_W."""
    from mpl_toolkits.mplot3d import proj3d

    d = ua.scene.to_display(p_W)
    x, y, _ = proj3d.proj_transform(d[0], d[1], d[2], r.ax.get_proj())
    px, py = r.ax.transData.transform((x, y))
    return np.array([r.size[1] - py, px])


def legend_box(r: raster.Renderer) -> tuple[int, int, int, int]:
    r.canvas.draw()
    bb = r.fig.legends[0].get_window_extent()
    h = r.size[1]
    return int(bb.x0) - 2, int(h - bb.y1) - 2, int(bb.x1) + 2, int(h - bb.y0) + 2


# --- the scene builder ----------------------------------------------------------------------


def test_poses_at_logged_times_are_the_forward_kinematics_of_the_logged_state(
    model: uvms.ChainModel, log_2s: uvms.CycleLog
) -> None:
    motion = ua.motion_from_log(log_2s)
    scene = Scene(model, motion, fps=25.0)
    t = motion.t
    assert t[-1] == pytest.approx(1.999)
    for k in range(len(scene)):
        f = scene.frame(k)
        j = int(np.argmin(np.abs(t - f.t)))
        assert abs(t[j] - f.t) < 1e-9, "every frame time of 25 fps is a logged time of 1 kHz"
        x = uvms.State(p0_W=motion.p0_W[j], Q0=motion.Q0[j], q=motion.q[j])
        np.testing.assert_array_equal(f.state.p0_W, motion.p0_W[j])
        np.testing.assert_array_equal(f.state.Q0, motion.Q0[j])
        np.testing.assert_array_equal(f.state.q, motion.q[j])
        np.testing.assert_array_equal(f.T, uvms.forward_kinematics(model, x))
        np.testing.assert_array_equal(f.p_ref, motion.p_ref[j])
        np.testing.assert_array_equal(f.h0, motion.h0[j])


def test_end_effector_error_from_the_poses_equals_the_controllers_logged_error(
    model: uvms.ChainModel,
) -> None:
    cs = uvms.paper_case_study()
    cs.duration = 2.0
    raw = uvms.ClosedLoop(cs).run(2000, 10)  # rows every 10 ms
    scene = Scene(model, ua.motion_from_closed_loop(raw), fps=25.0)
    rows = [int(np.argmin(np.abs(raw["t"] - t))) for t in scene.times]
    np.testing.assert_allclose(
        scene.errors(), np.linalg.norm(raw["e_p"][rows], axis=1), rtol=1e-12, atol=1e-15
    )
    assert scene.errors().max() > 0.01  # the test sees a real error


def test_scene_length_counts_frames_of_the_log_span(
    model: uvms.ChainModel, log_2s: uvms.CycleLog
) -> None:
    motion = ua.motion_from_log(log_2s)
    # log 0 .. 1.999 s: 25 fps gives frames at 0, 0.04, ..., 1.96 (50 frames)
    assert len(Scene(model, motion, fps=25.0)) == 50
    # speed 2: 0.08 s of log per frame: 0 .. 1.92 (25 frames), playback 1 s
    s2 = Scene(model, motion, fps=25.0, speed=2.0)
    assert len(s2) == 25
    assert s2.duration == pytest.approx(1.0)
    s3 = Scene(model, motion, fps=10.0, start=0.5, end=1.5)
    np.testing.assert_allclose(s3.times, np.linspace(0.5, 1.5, 11), atol=1e-12)


def test_between_logged_times_positions_interpolate_linearly_and_attitude_by_slerp(
    model: uvms.ChainModel,
) -> None:
    m = moving_vehicle(duration=2.0)
    # keep every 7th row: frames at 30 fps fall between the rows
    sub = Motion(m.t[::7], m.p0_W[::7], m.Q0[::7], m.q[::7], m.p_ref[::7], m.h0[::7])
    scene = Scene(model, sub, fps=30.0)
    between = 0
    for k in range(len(scene)):
        f = scene.frame(k)
        j = min(int(np.searchsorted(sub.t, f.t, side="right")) - 1, len(sub.t) - 2)
        w = (f.t - sub.t[j]) / (sub.t[j + 1] - sub.t[j])
        between += 1e-6 < w < 1 - 1e-6
        np.testing.assert_allclose(
            f.state.p0_W, (1 - w) * sub.p0_W[j] + w * sub.p0_W[j + 1], atol=1e-12
        )
        # the slerp, independently: q0 (x) exp(w phi), phi the rotation vector of q0* (x) q1
        e = uvms.quat_error(sub.Q0[j], sub.Q0[j + 1])
        phi = (
            2 * math.atan2(np.linalg.norm(e[1:]), e[0]) * e[1:] / max(np.linalg.norm(e[1:]), 1e-300)
        )
        np.testing.assert_allclose(
            f.state.Q0, uvms.quat_multiply(sub.Q0[j], uvms.quat_exp(w * phi)), atol=1e-12
        )
        x = uvms.State(p0_W=f.state.p0_W, Q0=f.state.Q0, q=f.state.q)
        np.testing.assert_array_equal(f.T, uvms.forward_kinematics(model, x))
    assert between > len(scene) // 2


def test_slerp_properties() -> None:
    rng = np.random.default_rng(7)
    for _ in range(50):
        a, b = rng.normal(size=4), rng.normal(size=4)
        q0, q1 = a / np.linalg.norm(a), b / np.linalg.norm(b)
        np.testing.assert_array_equal(ua.slerp(q0, q1, 0.0), q0)
        end = ua.slerp(q0, q1, 1.0)
        np.testing.assert_allclose(end, q1 if q0 @ q1 >= 0 else -q1, atol=1e-12)
        # q and -q are one rotation: the same path either way, along the shorter arc
        np.testing.assert_allclose(ua.slerp(q0, -q1, 0.3), ua.slerp(q0, q1, 0.3), atol=1e-12)
        total = 2 * math.acos(min(abs(q0 @ q1), 1.0))  # rotation angle from q0 to q1 (<= pi)
        for w in (0.1, 0.25, 0.5, 0.9):
            q = ua.slerp(q0, q1, w)
            assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-15)
            e = uvms.quat_error(q0, q)
            angle = 2 * math.atan2(np.linalg.norm(e[1:]), e[0])
            assert angle == pytest.approx(w * total, abs=1e-9)  # constant angular rate
    # nearly equal quaternions: no division by sin(0)
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    q1 = uvms.quat_exp([1e-9, 0.0, 0.0])
    q = ua.slerp(q0, q1, 0.5)
    assert np.isfinite(q).all()
    np.testing.assert_allclose(q, uvms.quat_exp([0.5e-9, 0.0, 0.0]), atol=1e-15)


def test_shapes_have_the_models_volumes_and_the_vehicle_its_inertia_ratios(
    model: uvms.ChainModel,
) -> None:
    body = model.body(0).params
    c, axes, R = vehicle_ellipsoid(body)
    np.testing.assert_array_equal(c, body.r_B)
    assert 4 / 3 * math.pi * np.prod(axes) == pytest.approx(body.volume, rel=1e-12)
    # the uniform ellipsoid of these axes has I_G's principal moments up to a common factor
    a2 = axes**2
    moments = np.array([a2[1] + a2[2], a2[0] + a2[2], a2[0] + a2[1]])
    principal = np.diag(R.T @ np.asarray(body.I_G) @ R)
    np.testing.assert_allclose(moments / moments.sum(), principal / principal.sum(), rtol=1e-9)
    assert axes[0] > 2 * axes[1]  # a hull: long along its first axis...
    assert abs(R[:, 0] @ [1.0, 0.0, 0.0]) > 0.99  # ...which is the body's x (forward)
    for i, s in enumerate(link_shapes(model), start=1):
        length = np.linalg.norm(s.p1 - s.p0)
        assert math.pi * s.radius**2 * length == pytest.approx(
            model.body(i).params.volume, rel=1e-12
        )
        assert length >= 2 * s.radius * (1 - 1e-12)


def test_meshes_are_placed_by_their_bodys_pose(model: uvms.ChainModel) -> None:
    scene = Scene(model, moving_vehicle(), fps=5.0)
    meshes = scene.meshes()
    assert [kind for _, kind, _ in meshes] == ["vehicle", "mount"] + ["link"] * 6
    for k in (0, len(scene) - 1):
        T = scene.poses_at(k)
        for i, _, mesh in meshes:
            v = Scene.place(mesh, T[i])
            local = (np.linalg.inv(T[i]) @ np.column_stack([v, np.ones(len(v))]).T).T[:, :3]
            np.testing.assert_allclose(local, mesh.vertices, atol=1e-12)
    # the vehicle's mesh centre follows the logged position
    v_end = Scene.place(meshes[0][2], scene.poses_at(len(scene) - 1)[0])
    v_0 = Scene.place(meshes[0][2], scene.poses_at(0)[0])
    np.testing.assert_allclose(v_end.mean(axis=0) - v_0.mean(axis=0), [0.0, 3.0, 0.0], atol=1e-9)


# --- GIF and MP4 ----------------------------------------------------------------------------


def test_gif_durations_sum_to_the_playback_length() -> None:
    assert raster.frame_durations_cs(5, 25.0) == [4, 4, 4, 4, 4]
    d = raster.frame_durations_cs(30, 30.0)
    assert sum(d) == 100
    assert set(d) == {3, 4}


def check_vehicle_motion(
    frames: dict[int, np.ndarray], scene: Scene, size: tuple[int, int]
) -> None:
    """The centroid of the vehicle-coloured pixels sits where the camera puts the vehicle's
    centre at that frame's logged position, and moves as the logged position does."""
    r = raster.Renderer(scene, size)
    box = legend_box(r)
    centre = scene.vehicle_shape[0]
    seen, expected = {}, {}
    for k, rgb in frames.items():
        px = vehicle_pixels(rgb, box)
        assert len(px) > 200, f"frame {k}: {len(px)} vehicle pixels"
        seen[k] = px.mean(axis=0)
        T = scene.poses_at(k)[0]
        expected[k] = projected_pixel(r, T[:3, :3] @ centre + T[:3, 3])
        assert np.linalg.norm(seen[k] - expected[k]) < 0.03 * size[0], (k, seen[k], expected[k])
    k0, k1 = min(frames), max(frames)
    moved, should = seen[k1] - seen[k0], expected[k1] - expected[k0]
    assert np.linalg.norm(should) > 0.1 * size[0]  # the test shows a visible displacement
    assert np.linalg.norm(moved - should) < 0.1 * np.linalg.norm(should)


def test_gif_reads_back_with_its_frames_size_duration_and_the_vehicle_where_logged(
    tmp_path: Path, model: uvms.ChainModel
) -> None:
    from PIL import Image

    scene = Scene(model, moving_vehicle(), fps=10.0)  # 21 frames over 2 s
    size = (320, 240)
    out = tmp_path / "a.gif"
    info = ua.render(scene, out, size)
    assert info["frames"] == len(scene) == 21
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.size == size
        assert im.n_frames == 21
        assert im.info.get("loop") == 0
        durations, frames = [], {}
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
            if k in (0, 10, 20):
                frames[k] = np.asarray(im.convert("RGB"))
    assert durations == [100] * 21
    assert info["duration_s"] == pytest.approx(2.1)
    # the later frames (changed rectangles over the previous frame) composite to the rendering
    r = raster.Renderer(scene, size)
    for k, rgb in frames.items():
        err = np.abs(rgb.astype(float) - r.render(k)).mean(axis=2)
        assert err.mean() < 4.0, (k, err.mean())  # the palette's quantisation error
        assert (err > 60).mean() < 0.002, (k, (err > 60).mean())
    check_vehicle_motion(frames, scene, size)


def test_mp4_reads_back_with_its_frames_size_duration_and_the_vehicle_where_logged(
    tmp_path: Path, model: uvms.ChainModel
) -> None:
    scene = Scene(model, moving_vehicle(), fps=10.0)
    size = (320, 240)
    out = tmp_path / "a.mp4"
    info = ua.render(scene, out, size)
    assert info["frames"] == 21
    exe = raster.ffmpeg_exe()
    # the container's own figures (ffmpeg -i prints them), then every frame decoded
    probe = subprocess.run([exe, "-hide_banner", "-i", str(out)], capture_output=True, text=True)
    video = next(line for line in probe.stderr.splitlines() if "Video:" in line)
    assert "h264" in video, video
    assert f"{size[0]}x{size[1]}" in video, video
    assert " 10 fps" in video, video
    h, m, sec = re.search(r"Duration: (\d+):(\d+):([\d.]+)", probe.stderr).groups()
    assert 3600 * int(h) + 60 * int(m) + float(sec) == pytest.approx(2.1, abs=0.05)
    raw = subprocess.run(
        [exe, "-v", "error", "-i", str(out), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
        capture_output=True,
        check=True,
    ).stdout
    video_frames = np.frombuffer(raw, np.uint8).reshape(-1, size[1], size[0], 3)
    assert len(video_frames) == 21
    frames = {k: video_frames[k] for k in (0, 10, 20)}
    check_vehicle_motion(frames, scene, size)


def test_the_current_arrow_points_along_the_current_and_scales_with_its_speed(
    model: uvms.ChainModel,
) -> None:
    """The cyan pixels of a frame run from the arrow's base to base + the current (scaled to
    0.3 of the box's width at the largest speed), as the camera projects them; a current that
    doubles doubles the arrow."""
    from mpl_toolkits.mplot3d import proj3d

    def current(t: float) -> np.ndarray:
        return np.array([0.1, -0.2, 0.0]) * (1.0 if t < 1.0 else 2.0)

    scene = Scene(model, moving_vehicle(), fps=2.0, current=current)
    size = (640, 480)
    r = raster.Renderer(scene, size)
    lo, hi = r._lo_d, r._hi_d
    base = ua.scene.current_arrow_base(lo, hi)
    span = float(max(hi[0] - lo[0], hi[1] - lo[1]))
    cyan = np.array([int(raster.CURRENT_COLOUR[i : i + 2], 16) for i in (1, 3, 5)])

    def pixel(d: np.ndarray) -> np.ndarray:  # (row, col) of a point in display coordinates
        x, y, _ = proj3d.proj_transform(d[0], d[1], d[2], r.ax.get_proj())
        px, py = r.ax.transData.transform((x, y))
        return np.array([size[1] - py, px])

    x0, y0, x1, y1 = legend_box(r)  # its "current" line is cyan too
    lengths = []
    for k in (0, len(scene) - 1):
        v = ua.scene.to_display(current(float(scene.times[k])))
        tip = base + 0.3 * span * v / np.linalg.norm(current(99.0))
        rgb = r.render(k).astype(int)
        mask = np.abs(rgb - cyan).sum(axis=2) < 60
        mask[y0:y1, x0:x1] = False
        px = np.argwhere(mask)
        assert len(px) > 20, f"frame {k}: no current arrow"
        a, b = pixel(base), pixel(tip)
        u = (b - a) / np.linalg.norm(b - a)
        along = (px - a) @ u
        across = np.abs((px - a) @ np.array([-u[1], u[0]]))
        assert along.min() == pytest.approx(0.0, abs=3.0), k
        assert along.max() == pytest.approx(np.linalg.norm(b - a), abs=3.0), k
        assert np.median(across) < 2.0, k  # a line, not a blob
        lengths.append(along.max() - along.min())
    assert lengths[1] == pytest.approx(2 * lengths[0], rel=0.1)


def test_the_inset_magnifies_the_end_effectors_path_and_reference(
    model: uvms.ChainModel, log_2s: uvms.CycleLog
) -> None:
    """The inset's cube holds the whole reference and path; at a frame the red tip is drawn
    where the inset's camera puts the end effector's logged position (forward kinematics)."""
    from mpl_toolkits.mplot3d import proj3d

    scene = Scene(model, ua.motion_from_log(log_2s), fps=5.0)
    size = (640, 480)
    r = raster.Renderer(scene, size)
    pts = np.vstack([ua.scene.to_display(scene.ref_path()), ua.scene.to_display(scene.ee_path())])
    z = r.zoom
    lims = np.array([z.get_xlim(), z.get_ylim(), sorted(z.get_zlim())])
    assert (pts >= lims[:, 0]).all()
    assert (pts <= lims[:, 1]).all()
    extent = pts.max(axis=0) - pts.min(axis=0)
    assert (lims[:, 1] - lims[:, 0]).max() < 1.5 * extent.max()  # magnified, not the scene
    red = np.array([int(raster.PATH_COLOUR[i : i + 2], 16) for i in (1, 3, 5)])
    x0, y0, w, h = raster.INSET_BOX
    box = (
        int(x0 * size[0]),
        int((1 - y0 - h) * size[1]),
        int((x0 + w) * size[0]),
        int((1 - y0) * size[1]),
    )
    for k in (0, len(scene) - 1):
        rgb = r.render(k).astype(int)
        d = ua.scene.to_display(scene.frame(k).p_e)
        x, y, _ = proj3d.proj_transform(d[0], d[1], d[2], z.get_proj())
        px, py = z.transData.transform((x, y))
        row, col = size[1] - py, px
        assert box[0] < col < box[2]
        assert box[1] < row < box[3]
        near = rgb[int(row) - 3 : int(row) + 4, int(col) - 3 : int(col) + 4]
        assert (np.abs(near - red).sum(axis=2) < 80).sum() >= 6, (k, row, col)


def test_mp4_without_ffmpeg_says_what_to_install(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, model: uvms.ChainModel
) -> None:
    import builtins

    real_import = builtins.__import__

    def no_imageio_ffmpeg(name: str, *args: object, **kwargs: object) -> object:
        if name == "imageio_ffmpeg":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(builtins, "__import__", no_imageio_ffmpeg)
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    scene = Scene(model, moving_vehicle(duration=0.2), fps=10.0)
    with pytest.raises(
        RuntimeError,
        match=r"imageio-ffmpeg package is not installed.*no system "
        r"ffmpeg.*pip install imageio-ffmpeg",
    ):
        ua.render(scene, tmp_path / "a.mp4", (160, 120))


# --- the HTML viewer --------------------------------------------------------------------------


def test_html_is_self_contained_with_one_frame_per_scene_frame(
    tmp_path: Path, model: uvms.ChainModel, log_2s: uvms.CycleLog
) -> None:
    scene = Scene(model, ua.motion_from_log(log_2s), fps=5.0)
    out = tmp_path / "a.html"
    uhtml.write_html(scene, out)
    text = out.read_text()
    assert re.search(r"<script[^>]*\bsrc=", text) is None  # every script inline: no network
    assert re.search(r"<link[^>]*\bhref=", text) is None
    assert len(text) > 3_000_000  # plotly.js is in the page
    fig = uhtml.build_figure(scene)
    assert len(fig.frames) == len(scene) == 10
    tr = uhtml.TRACES
    for k in (0, 9):
        fr = fig.frames[k]
        assert list(fr.traces) == [tr[m] for m in uhtml.MOVING]
        # the vehicle's vertices of frame k are the scene's, in display coordinates
        mesh = scene.meshes(n_u=18, n_v=9)[0][2]
        v = ua.scene.to_display(Scene.place(mesh, scene.poses_at(k)[0]))
        got = np.column_stack([np.asarray(fr.data[0][a], dtype=float) for a in "xyz"])
        np.testing.assert_allclose(got, v, atol=1e-5)  # float32
        assert list(fr.data[5].x) == [scene.times[k]] * 2  # the error plot's cursor
    # the camera stands off as far as the normalised box is large, so that a near-cubic box
    # (the BlueROV2's) fits the view as the AUV's long one does; the scene right of the legend
    sc = fig.layout.scene
    aspect = np.array([sc.aspectratio.x, sc.aspectratio.y, sc.aspectratio.z])
    eye = np.array([sc.camera.eye.x, sc.camera.eye.y, sc.camera.eye.z])
    assert aspect.max() == 1.0
    assert np.linalg.norm(eye) == pytest.approx(uhtml.EYE_DISTANCE * np.linalg.norm(aspect))
    assert sc.domain.x[0] >= 0.1


def chromium_driver(tmp_path: Path) -> object:
    """Headless chromium through Selenium, WebGL by SwiftShader (software)."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.fail("selenium is missing: pip install '.[test]' (run scripts/setup.sh)")
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_exe = shutil.which("chromedriver")
    if not browser or not driver_exe:
        pytest.fail(
            "the browser test needs Debian's chromium and chromium-driver: run scripts/setup.sh "
            f"(found chromium={browser}, chromedriver={driver_exe})"
        )
    opts = webdriver.ChromeOptions()
    opts.binary_location = browser
    for a in (
        "--headless=new",
        "--no-sandbox",
        "--disable-dev-shm-usage",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--ignore-gpu-blocklist",
        "--window-size=1280,900",
        f"--user-data-dir={tmp_path / 'chromium'}",
    ):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    return webdriver.Chrome(service=Service(driver_exe), options=opts)


def scene_region(driver: object) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) CSS pixels of the 3-D scene's domain in the page."""
    return tuple(
        int(v)
        for v in driver.execute_script(  # type: ignore[attr-defined]
            f"""const gd = document.getElementById('{uhtml.DIV_ID}');
            const r = gd.getBoundingClientRect(); const L = gd._fullLayout, s = L._size;
            const d = L.scene.domain;
            return [r.left + s.l + d.x[0] * s.w, r.top + s.t + (1 - d.y[1]) * s.h,
                    r.left + s.l + d.x[1] * s.w, r.top + s.t + (1 - d.y[0]) * s.h];"""
        )
    )


def screenshot(driver: object, path: Path) -> np.ndarray:
    from PIL import Image

    driver.save_screenshot(str(path))  # type: ignore[attr-defined]
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB")).astype(float)


def test_html_in_a_headless_browser(tmp_path: Path, model: uvms.ChainModel) -> None:
    """The page loads without console errors, WebGL draws the scene (not blank), the slider at the
    last frame changes the picture and moves the time plots' cursors, Play advances the slider."""
    log = paper_log(4.0)  # the end effector travels 35 cm out in the first 4 s
    scene = Scene(model, ua.motion_from_log(log), fps=4.0, title="paper")
    page = tmp_path / "paper.html"
    uhtml.write_html(scene, page)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    driver = chromium_driver(tmp_path)
    try:
        driver.set_script_timeout(60)
        driver.get(page.as_uri())
        ready = driver.execute_async_script(
            f"""const done = arguments[arguments.length - 1];
            const t0 = Date.now();
            (function wait() {{
              const gd = document.getElementById('{uhtml.DIV_ID}');
              if (gd && gd._fullLayout && gd._fullLayout.scene && gd._fullLayout.scene._scene &&
                  gd._fullLayout.scene._scene.glplot) {{ setTimeout(() => done(true), 1500); }}
              else if (Date.now() - t0 > 30000) done(false); else setTimeout(wait, 100);
            }})();"""
        )
        assert ready, "plotly did not build the 3-D scene within 30 s"
        webgl = driver.execute_script(
            "const c = document.createElement('canvas');"
            "return !!(c.getContext('webgl') || c.getContext('experimental-webgl'));"
        )
        assert webgl, "no WebGL in headless chromium (SwiftShader flags)"
        info = driver.execute_script(
            f"""const gd = document.getElementById('{uhtml.DIV_ID}');
            return [gd._transitionData._frames.length, gd.data.length,
                    gd._fullLayout.sliders[0].active,
                    document.querySelectorAll('.updatemenu-button').length,
                    document.querySelectorAll('.gl-container canvas').length];"""
        )
        assert info == [len(scene), len(uhtml.TRACES), 0, 2, info[4]]
        assert info[4] >= 1, "no WebGL canvas in the page"
        x0, y0, x1, y1 = scene_region(driver)
        first = screenshot(driver, ARTIFACTS / "animate_html_first.png")[y0:y1, x0:x1]
        assert first.std() > 20.0, f"the 3-D scene looks blank (pixel std {first.std():.1f})"
        lit = (np.abs(first - first[2, 2]).sum(axis=2) > 60).mean()
        assert lit > 0.05, f"only {lit:.1%} of the scene differs from its background"

        last = len(scene) - 1
        driver.execute_async_script(
            f"""const done = arguments[arguments.length - 1];
            const gd = document.getElementById('{uhtml.DIV_ID}');
            Plotly.animate(gd, ['{last}'], {{mode: 'immediate',
                frame: {{duration: 0, redraw: true}}, transition: {{duration: 0}}}})
              .then(() => setTimeout(() => done(true), 1500));"""
        )
        state = driver.execute_script(
            f"""const gd = document.getElementById('{uhtml.DIV_ID}');
            return [gd._fullLayout.sliders[0].active, gd.data[{uhtml.TRACES["error_cursor"]}].x,
                    gd.data[{uhtml.TRACES["force_cursor"]}].x];"""
        )
        t_last = float(scene.times[-1])
        assert state[0] == last, "the slider follows the animation to the last frame"
        assert [float(v) for v in state[1]] == pytest.approx([t_last] * 2)
        assert [float(v) for v in state[2]] == pytest.approx([t_last] * 2)
        end = screenshot(driver, ARTIFACTS / "animate_html_last.png")[y0:y1, x0:x1]
        changed = (np.abs(end - first).sum(axis=2) > 60).mean()
        assert changed > 0.002, f"the last frame looks like the first ({changed:.2%} changed)"

        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert not errors, f"console errors: {errors}"
        # nothing fetched from the network: the browser's requests (the page's and chromium's
        # own chrome:// pages) use no network scheme
        urls = [
            json.loads(e["message"])["message"]["params"]["request"]["url"]
            for e in driver.get_log("performance")
            if '"Network.requestWillBeSent"' in e["message"]
        ]
        assert page.as_uri() in urls, "the request log does not hold the page itself"
        network = ("http", "https", "ws", "wss", "ftp")
        fetched = [u for u in urls if u.split(":", 1)[0].lower() in network]
        assert not fetched, f"the page fetched {fetched}"
        resources = driver.execute_script(
            "return performance.getEntriesByType('resource').map(e => e.name);"
        )
        assert not [u for u in resources if u.startswith(("http:", "https:"))], resources

        # Play from the start advances the slider; Pause stops it
        driver.execute_async_script(
            f"""const done = arguments[arguments.length - 1];
            const gd = document.getElementById('{uhtml.DIV_ID}');
            Plotly.animate(gd, ['0'], {{mode: 'immediate', frame: {{duration: 0, redraw: true}}}})
              .then(() => done(true));"""
        )
        play = [
            b
            for b in driver.find_elements("css selector", ".updatemenu-button")
            if b.text.strip() == "Play"
        ]
        assert play, "no Play button"
        play[0].click()
        driver.execute_async_script(
            "const done = arguments[arguments.length - 1]; setTimeout(() => done(true), 2500);"
        )
        active = driver.execute_script(
            f"return document.getElementById('{uhtml.DIV_ID}')._fullLayout.sliders[0].active;"
        )
        assert active > 0, "Play did not advance the slider"
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert not errors, f"console errors: {errors}"
    finally:
        driver.quit()


# --- the whole path: files, command line, bad input -----------------------------------------


def test_animate_a_log_file_finds_and_checks_its_model(tmp_path: Path, log_file: Path) -> None:
    info = ua.animate(log_file, tmp_path / "a.html", fps=5.0)
    assert info["scenario"] == "paper"
    assert info["frames"] == 10
    meta = uvms.read_log(log_file).meta["model"]
    assert meta["n_links"] == 6
    assert meta["fingerprint"] == uvms.cycle_log.model_fingerprint(uvms.paper_case_study().plant)


def test_animate_a_uvms_rt_log(tmp_path: Path) -> None:
    """A log of the real-time executable (no fingerprint: matched by scenario name)."""
    exe = Path(sysconfig.get_paths()["scripts"]) / "uvms-rt"
    assert exe.is_file(), f"{exe} missing: `pip install .` installs uvms-rt"
    log = tmp_path / "rt.npz"
    subprocess.run(
        [str(exe), "--mode", "lockstep", "--duration", "0.5", "--log", str(log)],
        check=True,
        capture_output=True,
    )
    assert uvms.read_log(log).meta["writer"] == "uvms-rt"
    info = ua.animate(log, tmp_path / "rt.html", fps=10.0)
    assert info["scenario"] == "paper"
    assert info["frames"] == 5


def test_a_uvms_rt_log_carries_its_scenario(tmp_path: Path) -> None:
    """uvms-rt writes the scenario it ran into the log (its file and its YAML): a log of an
    edited copy that keeps the name 'paper' is animated with the copy's model, even once the
    copy is gone, and the shipped paper.yaml is refused for it."""
    exe = Path(sysconfig.get_paths()["scripts"]) / "uvms-rt"
    shipped = Path(__file__).resolve().parents[2] / "scenarios" / "paper.yaml"
    text = shipped.read_text()
    assert "    mass: 5454.54  # [kg], > 0\n" in text
    copy = tmp_path / "edited" / "paper.yaml"
    copy.parent.mkdir()
    copy.write_text(text.replace("    mass: 5454.54  # [kg], > 0\n", "    mass: 6000  # edited\n"))
    log = tmp_path / "rt.npz"
    run = ["--scenario", str(copy), "--mode", "lockstep", "--duration", "0.5", "--log", str(log)]
    subprocess.run(
        [str(exe), *run],
        check=True,
        capture_output=True,
    )
    meta = uvms.read_log(log).meta
    assert meta["scenario"] == "paper"
    assert meta["scenario_file"] == str(copy.resolve())
    carried = uvms.load_scenario_string(meta["scenario_yaml"])
    edited = uvms.load_scenario_file(copy)
    fingerprint = uvms.cycle_log.model_fingerprint
    assert fingerprint(carried.cs.plant) == fingerprint(edited.cs.plant)
    assert fingerprint(carried.cs.plant) != fingerprint(uvms.load_scenario_file(shipped).cs.plant)
    copy.unlink()
    assert ua.animate(log, tmp_path / "rt.html", fps=10.0)["scenario"] == "paper"
    with pytest.raises(ValueError, match=r"the log belongs to another model"):
        ua.animate(log, tmp_path / "rt2.html", scenario=shipped)


def test_cli_animate_run_paper_and_faults(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = tmp_path / "run"
    assert main(["run", "paper", "--duration", "1", "--out", str(run)]) == 0
    log = run / "log.npz"
    assert uvms.read_log(log).meta["scenario_file"].endswith("paper.yaml")
    out = tmp_path / "run.gif"
    assert (
        main(
            [
                "animate",
                str(log),
                "--out",
                str(out),
                "--fps",
                "5",
                "--size",
                "160x120",
                "--quiet",
                "--json",
            ]
        )
        == 0
    )
    info = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert info["frames"] == 5
    assert info["size"] == [160, 120]
    assert out.stat().st_size > 1000
    paper = tmp_path / "paper"
    assert (
        main(
            [
                "paper",
                "--duration",
                "1",
                "--no-comparisons",
                "--no-figures",
                "--quiet",
                "--out",
                str(paper),
                "--animate",
            ]
        )
        == 0
    )
    assert (paper / "animation.html").stat().st_size > 3_000_000
    # the log `uvms paper` writes is one `uvms animate` reads, its model found and checked
    assert main(["animate", str(paper / "paper_log.npz"), "--out", str(paper / "a.html")]) == 0
    capsys.readouterr()
    faults = tmp_path / "faults"
    assert (
        main(
            [
                "faults",
                "--only",
                "payload",
                "lost_surge",
                "--duration",
                "1",
                "--quiet",
                "--out",
                str(faults),
                "--animate",
                "html",
            ]
        )
        == 0
    )
    assert (faults / "payload.html").is_file()
    assert (faults / "lost_surge.html").is_file()


def test_animate_the_log_of_uvms_paper_on_either_platform(tmp_path: Path) -> None:
    """``uvms paper`` writes ``paper_log.npz`` (ClosedLoop.run columns and ``run_meta``):
    animate reads it, finds the scenario (the paper's, or the one of ``--scenario``) and
    checks the model; the frames are the logged rows."""
    for scenario, n in ((None, 6), ("bluerov2_alpha5", 4)):
        out = tmp_path / (scenario or "paper")
        extra = [] if scenario is None else ["--scenario", scenario]
        args = ["paper", "--duration", "0.5", "--no-comparisons", "--no-figures", "--quiet"]
        assert main([*args, *extra, "--out", str(out)]) == 0
        log = out / "paper_log.npz"
        motion = ua.read_motion(log)
        with np.load(log) as z:
            np.testing.assert_array_equal(motion.q, z["q"])
            np.testing.assert_array_equal(motion.p_ref, z["p_ref"])
        assert motion.meta["writer"] == "uvms paper"
        assert motion.meta["model"]["n_links"] == n
        info = ua.animate(log, out / "a.gif", fps=10.0, size=(160, 120))
        assert info["scenario"] == (scenario or "paper")
        assert info["frames"] == 5
    # the BlueROV2's log is not the paper's model, and the reverse
    with pytest.raises(ValueError, match=r"has 6: the log belongs to another model"):
        ua.animate(
            tmp_path / "bluerov2_alpha5" / "paper_log.npz", tmp_path / "x.html", scenario="paper"
        )
    # a paper_log.npz without its run_meta (an older file): the scenario must be given
    with np.load(tmp_path / "paper" / "paper_log.npz") as z:
        raw = {k: z[k] for k in z.files if k != "run_meta"}
    bare = tmp_path / "bare.npz"
    np.savez(bare, **raw)
    with pytest.raises(ValueError, match=r"pass the run's scenario with --scenario FILE"):
        ua.animate(bare, tmp_path / "x.html")
    assert ua.animate(bare, tmp_path / "x.html", scenario="paper", fps=5.0)["frames"] == 3


def test_animate_a_campaign_replay(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A replayed case's log names its scenario.yaml (the drawn current), also when the
    directory is moved; the current drawn is the case's, not the base scenario's."""
    from uvms import campaign as uc

    paper = Path(__file__).resolve().parents[2] / "scenarios" / "paper.yaml"
    spec = tmp_path / "c.yaml"
    spec.write_text(
        f"""uvms_campaign: 1
name: tiny
base: {paper}
overrides: {{run.duration: 0.5}}
seed: 3
draws: 1
parameters:
  current_speed: {{dist: uniform, low: 0.4, high: 0.5}}
  current_direction_deg: {{dist: uniform, low: 100, high: 200}}
derived:
  plant.environment.current_W: {{horizontal_polar: [current_speed, current_direction_deg]}}
success: {{ee_position_error_final_m: {{max: 0.03}}}}
"""
    )
    case_id = next(uc.load_campaign(spec).cases()).case_id
    case = tmp_path / "case"
    assert main(["campaign", "replay", str(spec), case_id, "--out", str(case), "--json"]) == 0
    capsys.readouterr()
    current = uvms.load_scenario_file(str(case / "scenario.yaml")).cs.plant.environment.current_W
    assert np.linalg.norm(current) > 0.39  # the case's current, not the paper's 0.32 m/s
    for d in (case, tmp_path / "moved"):
        if d != case:
            case.rename(d)
        log = d / "log.npz"
        motion = ua.read_motion(log)
        cs, name, path = ua.scenario_for_log(motion)
        assert path.resolve() == (d / "scenario.yaml").resolve()
        np.testing.assert_array_equal(ua.current_of(cs)(0.0), current)
        fig = uhtml.build_figure(Scene(uvms.ChainModel(cs.plant), motion, fps=4.0))
        assert ua.animate(log, d / "a.html", fps=4.0)["scenario"] == name
        cone = fig.data[uhtml.TRACES["current"]]
        u = np.array([cone.u[0], cone.v[0], cone.w[0]])
        np.testing.assert_allclose(
            u / np.linalg.norm(u),
            ua.scene.to_display(current) / np.linalg.norm(current),
            atol=1e-12,
        )


def test_an_npz_that_is_no_log_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "other.npz"
    np.savez(path, t=np.arange(3.0), x=np.zeros(3))
    with pytest.raises(
        ValueError,
        match=r"other\.npz: neither a cycle log \(no member 'meta'\) nor a ClosedLoop\.run log "
        r"\(no column 'p0_W', 'Q0', 'q'; members: t, x\)",
    ):
        ua.animate(path, tmp_path / "a.html")
    npy = tmp_path / "array.npz"
    np.save(npy.with_suffix(".npy"), np.zeros(3))
    npy.with_suffix(".npy").rename(npy)
    with pytest.raises(ValueError, match=r"array\.npz: not a readable uvms log"):
        ua.animate(npy, tmp_path / "a.html")


def test_the_camera_frames_a_small_rov_as_it_frames_the_auv(tmp_path: Path) -> None:
    """The axes' box is the bodies' box padded by a fraction of its size: the BlueROV2 (0.4 m)
    fills the picture as the NPS AUV II (5 m) does, and neither leaves it."""
    for scenario in ("paper", "bluerov2_alpha5"):
        sc = uvms.load_scenario_file(
            str(Path(__file__).resolve().parents[2] / "scenarios" / f"{scenario}.yaml")
        )
        cs = sc.cs
        cs.duration = 0.3
        log, _ = uvms.run_closed_loop(cs, scenario)
        model = uvms.ChainModel(cs.plant)
        scene = Scene(model, ua.motion_from_log(log), fps=10.0)
        lo, hi = scene.bounds()
        body_lo, body_hi = scene.bounds(pad=0.0)
        margin = 0.06 * (body_hi - body_lo).max()
        np.testing.assert_allclose(body_lo - lo, margin, rtol=1e-12)
        np.testing.assert_allclose(hi - body_hi, margin, rtol=1e-12)
        r = raster.Renderer(scene, (320, 240))
        rgb = r.render(0)
        box = legend_box(r)
        px = vehicle_pixels(rgb, box)
        width = (px[:, 1].max() - px[:, 1].min()) / 320
        assert width > 0.25, f"{scenario}: the vehicle spans {width:.0%} of the picture"
        (top, left), (bottom, right) = px.min(axis=0), px.max(axis=0)
        assert top > 0, f"{scenario}: the vehicle leaves the picture"
        assert left > 0, f"{scenario}: the vehicle leaves the picture"
        assert bottom < 239, f"{scenario}: the vehicle leaves the picture"
        assert right < 319, f"{scenario}: the vehicle leaves the picture"


def test_an_html_page_holds_a_bounded_number_of_frames(
    tmp_path: Path, model: uvms.ChainModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    """uvms animate refuses a page of more than MAX_FRAMES frames, naming the remedies, before
    any file is made; paper/faults --animate lower the frame rate of a long run's page."""
    scene = Scene(model, moving_vehicle(duration=2.0), fps=1600.0)  # 3201 frames
    assert len(scene) > uhtml.MAX_FRAMES
    out = tmp_path / "long.html"
    with pytest.raises(
        ValueError,
        match=r"html: 3201 frames \(2\.0 s of log at 1600 fps, speed 1\) exceed the 3000 an "
        r"HTML page holds .*: lower --fps, raise --speed or choose --start/--end",
    ):
        ua.render(scene, out)
    assert not out.exists()
    monkeypatch.setattr(uhtml, "MAX_FRAMES", 12)
    cs = uvms.paper_case_study()
    cs.duration = 1.0
    raw = uvms.ClosedLoop(cs).run(1000, 10)
    info = ua.animate_run(cs, raw, tmp_path / "run.html", fps=25.0)
    assert info["frames"] == 12  # 0.99 s of log at 11 / 0.99 fps
    assert info["fps"] == pytest.approx(11 / 0.99)
    assert ua.animate_run(cs, raw, tmp_path / "run.gif", fps=25.0, size=(96, 72))["frames"] == 25


def test_current_step_fault_changes_the_current_at_its_time() -> None:
    cs = uvms.paper_case_study()
    f = uvms.FaultConfig()
    f.current_step_time = 20.0
    f.current_step_W = [0.3, 0.3, 0.0]
    cs.faults = f
    current = ua.current_of(cs)
    np.testing.assert_array_equal(current(19.99), [0.1, 0.3, 0.0])
    np.testing.assert_array_equal(current(20.0), [0.3, 0.3, 0.0])


def test_unknown_suffix_is_refused_before_any_work(tmp_path: Path, log_file: Path) -> None:
    with pytest.raises(
        ValueError, match=r"unknown output suffix '\.avi'.*use \.gif, \.mp4 or \.html"
    ):
        ua.animate(log_file, tmp_path / "a.avi")
    with pytest.raises(ValueError, match=r"unknown output suffix '\(none\)'"):
        ua.animate(log_file, tmp_path / "a")
    assert main(["animate", str(log_file), "--out", str(tmp_path / "a.avi")]) == 2


def test_a_log_of_another_model_is_refused(tmp_path: Path) -> None:
    cs = uvms.paper_case_study()
    cs.duration = 0.2
    p = cs.plant
    joints = p.joints
    joints[1].a = 0.7  # a longer upper arm
    p.joints = joints
    cs.plant = p
    log, _ = uvms.run_closed_loop(cs, "paper")
    path = tmp_path / "other.npz"
    uvms.write_log(path, log)
    with pytest.raises(
        ValueError,
        match=r"logged with model 'paper' \(fingerprint [0-9a-f]{16}\), "
        r"but .*paper\.yaml has model 'paper' \(fingerprint [0-9a-f]{16}\): the log "
        r"belongs to another model",
    ):
        ua.animate(path, tmp_path / "a.gif")


def test_a_log_with_another_joint_count_is_refused(tmp_path: Path) -> None:
    n = 200
    cols = {
        "t": np.arange(n) * 1e-3,
        "p0_W": np.zeros((n, 3)),
        "Q0": np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
        "q": np.zeros((n, 4)),
    }
    path = tmp_path / "four.npz"
    uvms.write_log(path, uvms.CycleLog(cols, {"scenario": "paper", "writer": "uvms-rt"}, 4))
    with pytest.raises(
        ValueError,
        match=r"logged with a model of 4 joints \(column 'q' has width "
        r"4\), but .*paper\.yaml \('paper'\) has 6: the log belongs to another "
        r"model",
    ):
        ua.animate(path, tmp_path / "a.html")


def test_a_log_without_a_fingerprint_is_checked_by_its_scenario_name(
    tmp_path: Path, log_2s: uvms.CycleLog
) -> None:
    meta = {k: v for k, v in log_2s.meta.items() if k != "model"}  # as uvms-rt writes it
    path = tmp_path / "rt.npz"
    uvms.write_log(path, uvms.CycleLog(log_2s.columns, meta, 6))
    assert ua.animate(path, tmp_path / "a.html", fps=2.0)["scenario"] == "paper"
    payload = Path(__file__).resolve().parents[2] / "scenarios" / "faults" / "payload.yaml"
    with pytest.raises(
        ValueError,
        match=r"logged from scenario 'paper', but .*payload\.yaml is "
        r"scenario 'paper_payload': the log belongs to another scenario",
    ):
        ua.animate(path, tmp_path / "a.html", scenario=payload)
    meta["scenario"] = "my_tank_test"
    uvms.write_log(path, uvms.CycleLog(log_2s.columns, meta, 6))
    with pytest.raises(
        ValueError,
        match=r"the log's scenario 'my_tank_test' is not a shipped scenario, .* no "
        r"scenario\.yaml beside the log: pass the run's scenario with --scenario FILE",
    ):
        ua.animate(path, tmp_path / "a.html")


def test_a_truncated_log_is_refused(tmp_path: Path, log_file: Path) -> None:
    data = log_file.read_bytes()
    path = tmp_path / "cut.npz"
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(
        ValueError,
        match=r"cut\.npz: not a readable uvms log \(BadZipFile",
    ):
        ua.animate(path, tmp_path / "a.gif")
    assert main(["animate", str(path), "--out", str(tmp_path / "a.gif")]) == 2


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda c: c.__setitem__("Q0", c["Q0"] * 2.0), r"column 'Q0': not a unit quaternion"),
        (lambda c: c["q"].__setitem__((5, 2), np.nan), r"column 'q': non-finite value in row 5"),
        (lambda c: c["t"].__setitem__(7, 0.0), r"column 't' must increase \(row 7"),
        (lambda c: c.pop("p0_W"), r"no column 'p0_W'"),
    ],
)
def test_a_malformed_log_is_refused(tmp_path: Path, log_2s: uvms.CycleLog, change, message) -> None:
    cols = {k: v.copy() for k, v in log_2s.columns.items()}
    change(cols)
    path = tmp_path / "bad.npz"
    uvms.write_log(path, uvms.CycleLog(cols, dict(log_2s.meta), 6))
    with pytest.raises(ValueError, match=message):
        ua.animate(path, tmp_path / "a.html")


def test_bad_arguments_are_refused(tmp_path: Path, model: uvms.ChainModel, log_file: Path) -> None:
    motion = moving_vehicle()
    with pytest.raises(ValueError, match=r"fps: must be a finite number > 0 \(got 0\)"):
        Scene(model, motion, fps=0)
    with pytest.raises(ValueError, match=r"speed: must be a finite number > 0 \(got nan\)"):
        Scene(model, motion, speed=math.nan)
    with pytest.raises(ValueError, match=r"start, end: must satisfy 0.0 <= start < end <= 2.0"):
        Scene(model, motion, start=1.0, end=5.0)
    with pytest.raises(ValueError, match=r"size: W and H must be integers in \[64, 4096\]"):
        ua.render(Scene(model, motion, fps=2.0), tmp_path / "a.gif", (10, 10))
    with pytest.raises(ValueError, match=r"fps: a GIF frame lasts at least 20 ms"):
        ua.render(Scene(model, motion, fps=60.0), tmp_path / "a.gif", (160, 120))
    with pytest.raises(ValueError, match=r"size: MP4 \(yuv420p\) needs even W and H"):
        ua.render(Scene(model, motion, fps=2.0), tmp_path / "a.mp4", (161, 120))
    with pytest.raises(ValueError, match=r"LOG: no such file"):
        ua.animate(tmp_path / "missing.npz", tmp_path / "a.gif")
    with pytest.raises(ValueError, match=r"--scenario: no such file or shipped scenario"):
        ua.animate(log_file, tmp_path / "a.gif", scenario="nowhere.yaml")


def test_gif_header_is_a_looping_gif89a_with_a_global_palette(
    tmp_path: Path, model: uvms.ChainModel
) -> None:
    out = tmp_path / "a.gif"
    ua.render(Scene(model, moving_vehicle(duration=0.3), fps=10.0), out, (160, 120))
    data = out.read_bytes()
    assert data[:6] == b"GIF89a"
    w, h, flags = struct.unpack_from("<HHB", data, 6)
    assert (w, h) == (160, 120)
    assert flags & 0x80  # a global colour table
    assert b"NETSCAPE2.0" in data[: 13 + 768 + 32]
    assert data[-1:] == b";"
