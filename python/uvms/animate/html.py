"""An interactive viewer of a :class:`~uvms.animate.scene.Scene`: one self-contained HTML file
(plotly, its JavaScript embedded: no network, no server).

The page holds the 3-D scene (the vehicle and the arm as meshes placed by the scene's poses, the
end effector's reference and path, the current as an arrow; depth increasing downwards), play and
pause buttons, a time slider and plotly's camera control (drag to turn, scroll to zoom), and
beside it the time plots of the end-effector position error and the vehicle force h0 (body
frame) with a cursor at the frame's time. Each animation frame updates the moving traces of both
the scene and the plots, so the slider drives them together. Vertex coordinates travel as float32
(plotly encodes NumPy arrays as base64 typed arrays).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .scene import AXIS_TITLES, Scene, current_arrow_base, to_display

#: Index of each trace in the figure (frames update the moving ones by index).
TRACES = {
    "vehicle": 0,
    "arm": 1,
    "reference": 2,
    "path": 3,
    "ee": 4,
    "ee_ref": 5,
    "current": 6,
    "error": 7,
    "error_cursor": 8,
    "force_x": 9,
    "force_y": 10,
    "force_z": 11,
    "force_cursor": 12,
    "current_line": 13,
}
MOVING = (
    "vehicle",
    "arm",
    "ee",
    "ee_ref",
    "current",
    "error_cursor",
    "force_cursor",
    "current_line",
)
#: id of the plot's div in the page.
DIV_ID = "uvms-animation"
#: The camera's initial eye: its direction (display coordinates east, north, up the screen) and
#: its distance in units of the normalised box's diagonal.
EYE_DIRECTION = np.array([-0.95, -1.1, 0.5])
EYE_DISTANCE = 1.3
#: Most frames a page holds: each costs about 7 kB of the file and 0.1 MB of memory while the
#: page is built (every frame's vertices are in the page); 3000 frames make a 25 MB page.
MAX_FRAMES = 3000
#: The 3-D scene's horizontal extent in the page (the legend to its left).
SCENE_DOMAIN_X = (0.14, 0.62)


def _f32(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32)


class _Meshes:
    """The scene's meshes merged per trace: the vehicle, and the mount and links (the arm)."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.parts: dict[str, list[tuple[int, Any]]] = {"vehicle": [], "arm": []}
        for i, kind, mesh in scene.meshes(n_u=18, n_v=9):
            self.parts["vehicle" if kind == "vehicle" else "arm"].append((i, mesh))
        self.faces = {}
        for name, parts in self.parts.items():
            offset, tris = 0, []
            for _, mesh in parts:
                tris.append(mesh.triangles() + offset)
                offset += len(mesh.vertices)
            self.faces[name] = np.vstack(tris) if tris else np.zeros((0, 3), dtype=np.int64)

    def vertices(self, name: str, k: int) -> np.ndarray:
        T = self.scene.poses_at(k)
        parts = self.parts[name]
        if not parts:
            return np.zeros((0, 3))
        return to_display(np.vstack([Scene.place(m, T[i]) for i, m in parts]))


def build_figure(scene: Scene) -> Any:
    """The plotly Figure of the viewer (frames, slider, buttons, linked time plots)."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    n = len(scene)
    times = scene.times
    meshes = _Meshes(scene)
    lo, hi = scene.bounds()
    lo_d, hi_d = to_display(lo), to_display(hi)
    path = to_display(scene.ee_path())
    ref = scene.ref_path()
    err = scene.errors()
    frames = [scene.frame(k) for k in range(n)]
    h0 = None if frames[0].h0 is None else np.array([f.h0 for f in frames])
    currents = np.array([to_display(f.current_W) for f in frames])
    vmax = max(float(np.linalg.norm(currents, axis=1).max()), 1e-9)
    span = float(max(hi_d[0] - lo_d[0], hi_d[1] - lo_d[1]))
    c_base = current_arrow_base(lo_d, hi_d)

    fig = make_subplots(
        rows=2,
        cols=2,
        column_widths=[0.62, 0.38],
        specs=[[{"type": "scene", "rowspan": 2}, {"type": "xy"}], [None, {"type": "xy"}]],
        subplot_titles=("", "end-effector position error |e_p|", "vehicle force h0 (body frame)"),
        horizontal_spacing=0.07,
        vertical_spacing=0.14,
    )

    def mesh(name: str, colour: str) -> Any:
        v = meshes.vertices(name, 0)
        f = meshes.faces[name]
        return go.Mesh3d(
            x=_f32(v[:, 0]),
            y=_f32(v[:, 1]),
            z=_f32(v[:, 2]),
            i=f[:, 0].astype(np.int32),
            j=f[:, 1].astype(np.int32),
            k=f[:, 2].astype(np.int32),
            color=colour,
            flatshading=True,
            name=name,
            showlegend=True,
            hoverinfo="name",
            lighting={"ambient": 0.45, "diffuse": 0.7, "specular": 0.2},
        )

    def ee_marker(p: np.ndarray | None) -> dict[str, Any]:
        p = np.full(3, np.nan) if p is None else to_display(p)
        return {"x": _f32([p[0]]), "y": _f32([p[1]]), "z": _f32([p[2]])}

    def arrow(v: np.ndarray) -> np.ndarray:
        """The current's arrow in display coordinates: 0.3 of the scene's width at the largest
        speed."""
        s = float(np.linalg.norm(v))
        return v / s * (0.3 * span * s / vmax) if s > 1e-12 else np.zeros(3)

    def cone(v: np.ndarray) -> dict[str, Any]:
        u = arrow(v)
        tip = c_base + u
        return {"x": [tip[0]], "y": [tip[1]], "z": [tip[2]], "u": [u[0]], "v": [u[1]], "w": [u[2]]}

    def shaft(v: np.ndarray) -> dict[str, Any]:
        tip = c_base + arrow(v)
        return {"x": [c_base[0], tip[0]], "y": [c_base[1], tip[1]], "z": [c_base[2], tip[2]]}

    fig.add_trace(mesh("vehicle", "#f5bd1f"), row=1, col=1)
    fig.add_trace(mesh("arm", "#4073cc"), row=1, col=1)
    r = to_display(ref) if ref is not None else np.full((1, 3), np.nan)
    fig.add_trace(
        go.Scatter3d(
            x=_f32(r[:, 0]),
            y=_f32(r[:, 1]),
            z=_f32(r[:, 2]),
            mode="lines",
            line={"color": "#2ca02c", "width": 4, "dash": "dash"},
            name="end effector: reference",
        ),
        row=1,
        col=1,
    )
    fig.add_trace(
        go.Scatter3d(
            x=_f32(path[:, 0]),
            y=_f32(path[:, 1]),
            z=_f32(path[:, 2]),
            mode="lines",
            line={"color": "#d62728", "width": 3},
            name="end effector: path",
        ),
        row=1,
        col=1,
    )
    fig.add_trace(
        go.Scatter3d(
            mode="markers",
            marker={"color": "#d62728", "size": 4},
            name="end effector",
            **ee_marker(frames[0].p_e),
        ),
        row=1,
        col=1,
    )
    fig.add_trace(
        go.Scatter3d(
            mode="markers",
            marker={"color": "#2ca02c", "size": 4, "symbol": "diamond"},
            name="reference",
            **ee_marker(frames[0].p_ref),
        ),
        row=1,
        col=1,
    )
    fig.add_trace(
        go.Cone(
            anchor="tip",
            sizemode="absolute",
            sizeref=0.05 * span,
            showscale=False,
            colorscale=[[0, "#17becf"], [1, "#17becf"]],
            name="current",
            showlegend=False,
            hoverinfo="name",
            **cone(currents[0]),
        ),
        row=1,
        col=1,
    )
    e_mm = err * 1e3 if err is not None else np.full(n, np.nan)
    e_top = float(np.nanmax(e_mm)) * 1.05 if np.isfinite(e_mm).any() else 1.0
    fig.add_trace(
        go.Scatter(x=times, y=e_mm, mode="lines", line={"color": "#d62728"}, name="|e_p| [mm]"),
        row=1,
        col=2,
    )
    fig.add_trace(
        go.Scatter(
            x=[times[0]] * 2,
            y=[0.0, e_top],
            mode="lines",
            line={"color": "black", "width": 1},
            showlegend=False,
            hoverinfo="skip",
        ),
        row=1,
        col=2,
    )
    hh = h0 if h0 is not None else np.full((n, 6), np.nan)
    for axis, colour in zip("xyz", ("#1f77b4", "#ff7f0e", "#9467bd"), strict=True):
        fig.add_trace(
            go.Scatter(
                x=times,
                y=hh[:, "xyz".index(axis)],
                mode="lines",
                line={"color": colour},
                name=f"h0 {axis} [N]",
            ),
            row=2,
            col=2,
        )
    f_lo = float(np.nanmin(hh[:, :3])) if np.isfinite(hh).any() else -1.0
    f_hi = float(np.nanmax(hh[:, :3])) if np.isfinite(hh).any() else 1.0
    fig.add_trace(
        go.Scatter(
            x=[times[0]] * 2,
            y=[f_lo, f_hi],
            mode="lines",
            line={"color": "black", "width": 1},
            showlegend=False,
            hoverinfo="skip",
        ),
        row=2,
        col=2,
    )

    fig.add_trace(
        go.Scatter3d(
            mode="lines",
            line={"color": "#17becf", "width": 6},
            name="current",
            hoverinfo="name",
            **shaft(currents[0]),
        ),
        row=1,
        col=1,
    )
    idx = [TRACES[m] for m in MOVING]
    fig_frames = []
    for k, f in enumerate(frames):
        v0 = meshes.vertices("vehicle", k)
        v1 = meshes.vertices("arm", k)
        fig_frames.append(
            go.Frame(
                name=str(k),
                traces=idx,
                data=[
                    go.Mesh3d(x=_f32(v0[:, 0]), y=_f32(v0[:, 1]), z=_f32(v0[:, 2])),
                    go.Mesh3d(x=_f32(v1[:, 0]), y=_f32(v1[:, 1]), z=_f32(v1[:, 2])),
                    go.Scatter3d(**ee_marker(f.p_e)),
                    go.Scatter3d(**ee_marker(f.p_ref)),
                    go.Cone(**cone(currents[k])),
                    go.Scatter(x=[f.t, f.t]),
                    go.Scatter(x=[f.t, f.t]),
                    go.Scatter3d(**shaft(currents[k])),
                ],
            )
        )
    fig.frames = fig_frames

    frame_ms = 1000.0 / scene.fps
    steps = [
        {
            "method": "animate",
            "label": f"{t:.2f}",
            "args": [
                [str(k)],
                {
                    "mode": "immediate",
                    "frame": {"duration": 0, "redraw": True},
                    "transition": {"duration": 0},
                },
            ],
        }
        for k, t in enumerate(times)
    ]
    ext = hi_d - lo_d
    aspect = ext / ext.max()
    # the camera from the south-west and above, as far out as the box is large (plotly's eye is
    # in units of the normalised box): a near-cubic box fits the view as an elongated one does
    eye = EYE_DIRECTION / np.linalg.norm(EYE_DIRECTION) * EYE_DISTANCE * np.linalg.norm(aspect)
    title = scene.title or scene.motion.source
    fig.update_layout(
        title={
            "text": f"{title}: {times[-1] - times[0]:.1f} s of log at {scene.fps:g} fps"
            + (f", speed x{scene.speed:g}" if scene.speed != 1 else "")
        },
        height=640,
        margin={"l": 10, "r": 10, "t": 50, "b": 70},
        uirevision="uvms",
        legend={"x": 0.0, "y": 1.0, "font": {"size": 10}, "bgcolor": "rgba(255,255,255,0.6)"},
        scene={
            "xaxis": {"title": {"text": AXIS_TITLES[0]}, "range": [lo_d[0], hi_d[0]]},
            "yaxis": {"title": {"text": AXIS_TITLES[1]}, "range": [lo_d[1], hi_d[1]]},
            "zaxis": {"title": {"text": AXIS_TITLES[2]}, "range": [hi_d[2], lo_d[2]]},
            "aspectmode": "manual",
            "aspectratio": dict(zip("xyz", aspect.tolist(), strict=True)),
            "camera": {"eye": dict(zip("xyz", eye.tolist(), strict=True))},
            "domain": {"x": list(SCENE_DOMAIN_X), "y": [0.0, 1.0]},
            "uirevision": "uvms",
        },
        updatemenus=[
            {
                "type": "buttons",
                "direction": "left",
                "x": 0.0,
                "y": -0.03,
                "xanchor": "left",
                "yanchor": "top",
                "pad": {"t": 0, "r": 8},
                "buttons": [
                    {
                        "label": "Play",
                        "method": "animate",
                        "args": [
                            None,
                            {
                                "frame": {"duration": frame_ms, "redraw": True},
                                "fromcurrent": True,
                                "transition": {"duration": 0},
                            },
                        ],
                    },
                    {
                        "label": "Pause",
                        "method": "animate",
                        "args": [
                            [None],
                            {
                                "mode": "immediate",
                                "frame": {"duration": 0, "redraw": False},
                                "transition": {"duration": 0},
                            },
                        ],
                    },
                ],
            }
        ],
        sliders=[
            {
                "active": 0,
                "x": 0.12,
                "len": 0.5,
                "y": -0.01,
                "yanchor": "top",
                "pad": {"t": 0, "b": 0},
                "ticklen": 0,
                "minorticklen": 0,
                "font": {"color": "rgba(0,0,0,0)"},
                "currentvalue": {
                    "prefix": "t = ",
                    "suffix": " s",
                    "visible": True,
                    "font": {"color": "black", "size": 13},
                },
                "steps": steps,
            }
        ],
    )
    fig.update_xaxes(title_text="t [s]", row=2, col=2)
    fig.update_xaxes(title_text="t [s]", row=1, col=2)
    fig.update_yaxes(title_text="mm", range=[0.0, e_top], row=1, col=2)
    fig.update_yaxes(title_text="N", row=2, col=2)
    return fig


def check_frame_count(scene: Scene) -> None:
    """ValueError naming the remedies when the scene has more frames than a page holds."""
    n = len(scene)
    if n > MAX_FRAMES:
        span = float(scene.times[-1] - scene.times[0])
        raise ValueError(
            f"html: {n} frames ({span:.1f} s of log at {scene.fps:g} fps, speed {scene.speed:g}) "
            f"exceed the {MAX_FRAMES} an HTML page holds (each frame's vertices are in the page): "
            "lower --fps, raise --speed or choose --start/--end"
        )


def write_html(scene: Scene, out: str | os.PathLike[str]) -> dict[str, Any]:
    """Write the viewer to ``out``; returns the frame count and the file size. ValueError for more
    than :data:`MAX_FRAMES` frames (the page would not be bounded by the run's length)."""
    check_frame_count(scene)
    fig = build_figure(scene)
    out = Path(out)
    fig.write_html(
        out,
        include_plotlyjs=True,
        full_html=True,
        auto_play=False,
        div_id=DIV_ID,
        config={"displaylogo": False, "responsive": True},
    )
    return {"file": str(out), "frames": len(scene), "fps": scene.fps, "bytes": out.stat().st_size}
