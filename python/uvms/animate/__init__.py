"""Animations of a run: a rendered GIF or MP4 and a self-contained interactive HTML viewer.

``uvms animate LOG --out FILE`` (FILE's suffix chooses ``.gif``, ``.mp4`` or ``.html``) and from
Python::

    import uvms.animate
    uvms.animate.animate("out/run/log.npz", "out/run/run.html")

One scene builder (:mod:`uvms.animate.scene`) resamples the log and places every body from the
C++ forward kinematics; :mod:`uvms.animate.raster` renders it with matplotlib (GIF through
Pillow, MP4 through ffmpeg) and :mod:`uvms.animate.html` builds the plotly page.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from .scene import (
    Frame,
    Motion,
    Scene,
    check_model,
    motion_from_closed_loop,
    motion_from_log,
    read_motion,
    scenario_for_log,
    slerp,
)

#: Output kinds by file suffix.
SUFFIXES = {".gif": "gif", ".mp4": "mp4", ".html": "html", ".htm": "html"}


def output_kind(out: str | os.PathLike[str]) -> str:
    """'gif', 'mp4' or 'html' from the file's suffix; ValueError naming the suffix otherwise."""
    suffix = Path(out).suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(
            f"--out: unknown output suffix {suffix or '(none)'!r} of {str(out)!r}; "
            "use .gif, .mp4 or .html"
        )
    return SUFFIXES[suffix]


def current_of(cs: Any) -> Callable[[float], np.ndarray]:
    """The ocean current of a case study at time t: the plant's, stepped to the fault's
    ``current_step_W`` from ``current_step_time`` when that fault is set."""
    base = np.asarray(cs.plant.environment.current_W, dtype=float)
    f = cs.faults
    t_step = float(f.current_step_time)
    step = np.asarray(f.current_step_W, dtype=float)
    if not math.isfinite(t_step):
        return lambda _t: base
    return lambda t: step if t >= t_step else base


def render(
    scene: Scene,
    out: str | os.PathLike[str],
    size: tuple[int, int] = (640, 480),
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Write the scene to ``out`` (kind from the suffix); returns what was written and the wall
    time."""
    kind = output_kind(out)
    if kind == "html":
        from .html import check_frame_count

        check_frame_count(scene)  # before any file is made
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if kind == "html":
        from .html import write_html

        info = write_html(scene, out)
    else:
        from .raster import write_raster

        info = write_raster(scene, out, kind, size, progress)
    info["kind"] = kind
    info["render_s"] = time.perf_counter() - t0
    return info


def animate(
    log: str | os.PathLike[str] | Any,
    out: str | os.PathLike[str],
    *,
    scenario: str | os.PathLike[str] | None = None,
    fps: float = 25.0,
    speed: float = 1.0,
    size: tuple[int, int] = (640, 480),
    start: float | None = None,
    end: float | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Animate a log (a path to a log of ``uvms run``, ``uvms-rt --log``, a campaign replay or
    ``uvms paper``'s ``paper_log.npz``, or an :class:`uvms.CycleLog`) into
    ``out``. The model comes from ``scenario`` or from the log's metadata and is checked against
    the log (ValueError: another model, a truncated or malformed log, an unknown suffix)."""
    from ..cycle_log import CycleLog

    output_kind(out)  # a bad suffix fails before any work
    if isinstance(log, CycleLog):
        motion = motion_from_log(log, "log")
    else:
        path = Path(log)
        if not path.is_file():
            raise ValueError(f"LOG: no such file (got {str(log)!r})")
        motion = read_motion(path)
    cs, name, _ = scenario_for_log(motion, scenario)
    scene = Scene(
        _core.ChainModel(cs.plant),
        motion,
        fps=fps,
        speed=speed,
        start=start,
        end=end,
        current=current_of(cs),
        title=name,
    )
    info = render(scene, out, size, progress)
    info["scenario"] = name
    return info


def animate_run(
    cs: Any,
    raw: Mapping[str, np.ndarray],
    out: str | os.PathLike[str],
    *,
    title: str = "run",
    fps: float = 25.0,
    speed: float = 1.0,
    size: tuple[int, int] = (640, 480),
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Animate a ``ClosedLoop.run`` log of the case study ``cs`` (``uvms paper --animate``,
    ``uvms faults --animate``). An HTML page of a long run gets a lower frame rate, so that it
    holds at most :data:`uvms.animate.html.MAX_FRAMES` frames."""
    kind = output_kind(out)
    motion = motion_from_closed_loop(raw, title)
    check_model(motion, cs.plant, title, "the case study")
    if kind == "html":
        from . import html

        span = float(motion.t[-1] - motion.t[0])
        if span * fps / speed >= html.MAX_FRAMES:
            fps = (html.MAX_FRAMES - 1) * speed / span
    scene = Scene(
        _core.ChainModel(cs.plant),
        motion,
        fps=fps,
        speed=speed,
        current=current_of(cs),
        title=title,
    )
    return render(scene, out, size, progress)


__all__ = [
    "SUFFIXES",
    "Frame",
    "Motion",
    "Scene",
    "animate",
    "animate_run",
    "current_of",
    "motion_from_closed_loop",
    "motion_from_log",
    "output_kind",
    "read_motion",
    "render",
    "scenario_for_log",
    "slerp",
]
