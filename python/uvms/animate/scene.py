"""The scene of an animation: the logged motion resampled to the output frame rate and every body
placed by the C++ forward kinematics (``uvms._core.forward_kinematics``), shared by the raster
(GIF, MP4) and HTML renderers.

- :class:`Motion` holds what a log records of the motion: the times, the vehicle pose (p0_W, Q0
  scalar first), the joint positions q, the end-effector reference p_ref and the vehicle command
  h0. It is read from a ``uvms-rt``/``uvms run`` log (:func:`motion_from_log`) or taken from a
  ``ClosedLoop.run`` dictionary (:func:`motion_from_closed_loop`);
- :class:`Scene` resamples it (positions and joints linearly, the attitude by quaternion slerp; a
  frame time equal to a logged time within 1 ns takes the logged row itself) and evaluates the
  forward kinematics of the model at each frame: frames 0..n+1 (vehicle, links, end effector) in
  the inertial NED frame;
- the bodies' shapes are fixed in their own frames, from the model alone: the vehicle is the
  ellipsoid of its displaced volume whose axis ratios are those of the uniform solid ellipsoid
  with its inertia I_G (principal axes of I_G, centred at its centre of buoyancy, the centroid of
  the displaced volume); link i is a cylinder on its DH segment o_{i-1} -> o_i (fixed in frame i)
  of the link's displaced volume (radius sqrt(V / (pi L)); a segment shorter than the cylinder's
  diameter gets the cylinder of that volume whose length is its diameter, centred on the segment,
  along the joint axis when the segment has no length).

Display convention (both renderers): NED is right handed with z down, so a plot with its vertical
axis pointing up shows (east y, north x, depth z) with the depth axis increasing downwards: the
picture is the world seen from outside, not its mirror image.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from ..cycle_log import model_fingerprint, model_meta

#: Frame times closer than this to a logged time [s] take the logged row itself.
SNAP_S = 1e-9


# --- the logged motion -----------------------------------------------------------------------


@dataclass
class Motion:
    """The motion a log recorded, one row per logged time (arrays of shape (N, width)).

    ``p_ref`` (the end-effector reference position) and ``h0`` (the vehicle command [force;
    moment]) are optional; ``source`` names the log in error messages, ``meta`` is the log's
    metadata (scenario name, model identity)."""

    t: np.ndarray
    p0_W: np.ndarray
    Q0: np.ndarray
    q: np.ndarray
    p_ref: np.ndarray | None = None
    h0: np.ndarray | None = None
    source: str = "log"
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        return int(self.t.shape[0])

    @property
    def n_links(self) -> int:
        return int(self.q.shape[1])

    def check(self) -> None:
        """Raise ValueError naming the source and the column for a malformed motion."""
        src = self.source
        t = self.t
        if t.ndim != 1:
            raise ValueError(f"{src}: column 't' must be one value per row (shape {t.shape})")
        n = t.shape[0]
        if n < 2:
            raise ValueError(f"{src}: {n} logged row(s); an animation needs at least 2")
        widths = {"p0_W": 3, "Q0": 4}
        for name, width in widths.items():
            a = getattr(self, name)
            if a.ndim != 2 or a.shape != (n, width):
                raise ValueError(
                    f"{src}: column {name!r} must have shape ({n}, {width}) (got {a.shape})"
                )
        if self.q.ndim != 2 or self.q.shape[0] != n:
            raise ValueError(
                f"{src}: column 'q' must have shape ({n}, n_links) (got {self.q.shape})"
            )
        for name, width in (("p_ref", 3), ("h0", 6)):
            a = getattr(self, name)
            if a is not None and a.shape != (n, width):
                raise ValueError(
                    f"{src}: column {name!r} must have shape ({n}, {width}) (got {a.shape})"
                )
        for name in ("t", "p0_W", "Q0", "q"):
            a = getattr(self, name)
            bad = np.flatnonzero(~np.isfinite(a).reshape(n, -1).all(axis=1))
            if bad.size:
                k = int(bad[0])
                raise ValueError(
                    f"{src}: column {name!r}: non-finite value in row {k} "
                    f"(t = {t[k]!r}; {bad.size} such rows)"
                )
        dt = np.diff(t)
        if (dt <= 0).any():
            k = int(np.flatnonzero(dt <= 0)[0])
            raise ValueError(
                f"{src}: column 't' must increase (row {k + 1}: {t[k + 1]!r} after {t[k]!r})"
            )
        norm = np.linalg.norm(self.Q0, axis=1)
        bad = np.flatnonzero(np.abs(norm - 1.0) > 1e-6)
        if bad.size:
            k = int(bad[0])
            raise ValueError(
                f"{src}: column 'Q0': not a unit quaternion [eta, eps] in row {k} "
                f"(norm {norm[k]!r})"
            )


def _col(cols: Mapping[str, np.ndarray], name: str, src: str) -> np.ndarray:
    if name not in cols:
        raise ValueError(f"{src}: no column {name!r} (columns: {', '.join(cols)})")
    a = np.asarray(cols[name], dtype=float)
    return a.reshape(-1, 1) if a.ndim == 1 and name != "t" else a


def _motion(cols: Mapping[str, np.ndarray], source: str, meta: dict[str, Any]) -> Motion:
    """The motion of the per-cycle log's columns (row k: the state period k read and the
    reference at its time; ``p_e_d``, the reference's name in ``paper_log.npz`` files written
    before the one schema, is read too)."""
    ref = "p_ref" if "p_ref" in cols else "p_e_d"
    return Motion(
        t=_col(cols, "t", source),
        p0_W=_col(cols, "p0_W", source),
        Q0=_col(cols, "Q0", source),
        q=_col(cols, "q", source),
        p_ref=_col(cols, ref, source) if ref in cols else None,
        h0=_col(cols, "h0", source) if "h0" in cols else None,
        source=source,
        meta=meta,
    )


def motion_from_log(log: Any, source: str = "log") -> Motion:
    """The motion of an :class:`uvms.CycleLog` (``uvms-rt --log``, ``uvms run``): row k is the state
    cycle k read and the reference at its time."""
    from ..cycle_log import CycleLog

    if not isinstance(log, CycleLog):
        raise TypeError(f"log: must be an CycleLog (got {type(log).__name__})")
    m = _motion(log.columns, source, dict(log.meta))
    if log.n_links != m.q.shape[1]:
        raise ValueError(
            f"{source}: header says {log.n_links} links but column 'q' has width {m.q.shape[1]}"
        )
    m.check()
    return m


#: The columns a ``ClosedLoop.run`` dictionary saved as an NPZ (``uvms paper``'s
#: ``paper_log.npz``) has at least.
CLOSED_LOOP_COLUMNS = ("t", "p0_W", "Q0", "q")


def read_motion(path: str | os.PathLike[str]) -> Motion:
    """The motion of a log file of any writer: a cycle log (``uvms run``, ``uvms-rt --log``, a
    campaign replay; :func:`uvms.read_log`) or a ``ClosedLoop.run`` dictionary saved as an NPZ
    (``uvms paper``'s ``paper_log.npz``, its ``run_meta`` member the JSON of its scenario and
    model). ValueError naming the file and the problem for anything else."""
    import json
    import zipfile

    from ..cycle_log import read_log

    src = os.fspath(path)
    members: list[str] = []
    raw: dict[str, np.ndarray] = {}
    meta_text = None
    try:
        # the file is opened here, not by np.load, so that it is closed whatever np.load meets
        with open(src, "rb") as f, np.load(f, allow_pickle=False) as z:
            members = list(z.files)
            if "meta" not in members and all(c in members for c in CLOSED_LOOP_COLUMNS):
                raw = {k: z[k] for k in members if k != "run_meta"}
                if "run_meta" in members:
                    meta_text = str(z["run_meta"][()])
    except OSError as e:
        if e.errno is not None:  # the system's (no such file, a directory, no permission)
            raise
        members = []  # not an NPZ: read_log names the problem
    except (AttributeError, EOFError, KeyError, TypeError, ValueError, zipfile.BadZipFile) as e:
        if members:  # an NPZ whose members do not read
            raise ValueError(f"{src}: not a readable uvms log ({type(e).__name__}: {e})") from e
        # not an NPZ (a .npy, text, a truncated file): read_log names the problem
    if raw:
        meta: Any = {}
        if meta_text is not None:
            try:
                meta = json.loads(meta_text)
            except ValueError as e:
                raise ValueError(f"{src}: member 'run_meta' is not JSON ({e})") from e
            if not isinstance(meta, dict):
                raise ValueError(f"{src}: member 'run_meta' is not a JSON object")
        return motion_from_closed_loop(raw, src, meta)
    if members and "meta" not in members:
        missing = [c for c in CLOSED_LOOP_COLUMNS if c not in members]
        raise ValueError(
            f"{src}: neither a cycle log (no member 'meta') nor a ClosedLoop.run log (no column "
            f"{', '.join(repr(c) for c in missing)}; members: {', '.join(members) or 'none'})"
        )
    return motion_from_log(read_log(src), src)


def motion_from_closed_loop(
    raw: Mapping[str, np.ndarray], source: str = "run", meta: dict[str, Any] | None = None
) -> Motion:
    """The motion of a ``ClosedLoop.run`` dictionary (the same columns as a log's)."""
    m = _motion(raw, source, dict(meta or {}))
    m.check()
    return m


# --- which model a log belongs to ------------------------------------------------------------


def _shipped_scenario(name: str) -> Path | None:
    """The shipped scenario file named ``name`` (its file name or its top-level ``name:``)."""
    bases = (Path(__file__).parents[1] / "scenarios", Path(__file__).parents[3] / "scenarios")
    files = [p for b in bases if b.is_dir() for p in sorted(b.rglob("*.yaml"))]
    for p in files:
        if p.stem == name:
            return p
    for p in files:
        m = re.search(r"^name:\s*(\S+)\s*$", p.read_text(errors="replace"), re.MULTILINE)
        if m and m.group(1).strip("'\"") == name:
            return p
    return None


def scenario_for_log(
    motion: Motion, scenario: str | os.PathLike[str] | None = None
) -> tuple[Any, str, Path]:
    """The case study of the scenario the log was written from, checked against the log.

    ``scenario`` (a file or a shipped name) if given, else the scenario the log carries
    (``scenario_yaml``, written by ``uvms-rt``: the model it ran, even if its file has changed
    since), else the log's ``scenario_file`` (written by ``uvms run``, ``uvms paper`` and a
    campaign replay), else the shipped scenario of the log's scenario name, else the
    ``scenario.yaml`` beside the log (a replay's directory moved elsewhere). Raises ValueError
    when none is found or when the log does not belong to it: the joint count, and the model
    fingerprint when the log stores one (Python writers) or carries its scenario (``uvms-rt``),
    else the scenario name."""
    src = motion.source
    meta = motion.meta
    carried = meta.get("scenario_yaml")
    if carried is not None and not isinstance(carried, str):
        raise ValueError(
            f"{src}: meta.scenario_yaml must be a YAML text (got {type(carried).__name__})"
        )
    if carried is not None:
        where = f"{src} (meta.scenario_yaml)"
        try:
            logged = _core.load_scenario_string(carried, where)
        except ValueError as e:
            raise ValueError(f"{src}: the scenario the log carries does not load: {e}") from e
        if scenario is None:
            check_model(motion, logged.cs.plant, logged.name, where)
            return logged.cs, logged.name, Path(src)
        # the log carries its model: the scenario given is checked against it by fingerprint
        motion = replace(motion, meta={**meta, "model": model_meta(logged.cs.plant)})
    if scenario is not None:
        p = Path(scenario)
        path = p if p.exists() else _shipped_scenario(str(scenario).removesuffix(".yaml"))
        if path is None:
            raise ValueError(
                f"--scenario: no such file or shipped scenario (got {str(scenario)!r})"
            )
    else:
        path = None
        sf = meta.get("scenario_file")
        beside = Path(src).parent / "scenario.yaml"  # a campaign replay's directory
        if isinstance(sf, str) and Path(sf).exists():
            path = Path(sf)
        elif isinstance(meta.get("scenario"), str) and _shipped_scenario(meta["scenario"]):
            path = _shipped_scenario(meta["scenario"])
        elif Path(src).is_file() and beside.is_file():
            path = beside
        if path is None:
            raise ValueError(
                f"{src}: the log's scenario {meta.get('scenario')!r} is not a shipped scenario, "
                f"its file {sf!r} does not exist and there is no scenario.yaml beside the log: "
                "pass the run's scenario with --scenario FILE"
            )
    sc = _core.load_scenario_file(str(path))
    check_model(motion, sc.cs.plant, sc.name, str(path))
    return sc.cs, sc.name, path


def check_model(motion: Motion, params: Any, scenario_name: str, where: str) -> None:
    """Raise ValueError when the motion was not logged with the model ``params``."""
    src = motion.source
    n = len(params.joints)
    if motion.n_links != n:
        raise ValueError(
            f"{src}: logged with a model of {motion.n_links} joints (column 'q' has width "
            f"{motion.n_links}), but {where} ({params.name!r}) has {n}: the log belongs to "
            "another model"
        )
    model = motion.meta.get("model")
    if isinstance(model, dict) and "fingerprint" in model:
        fp = model_fingerprint(params)
        if model["fingerprint"] != fp:
            raise ValueError(
                f"{src}: logged with model {model.get('name')!r} (fingerprint "
                f"{model['fingerprint']}), but {where} has model {params.name!r} (fingerprint "
                f"{fp}): the log belongs to another model"
            )
    elif "scenario" in motion.meta and motion.meta["scenario"] != scenario_name:
        raise ValueError(
            f"{src}: logged from scenario {motion.meta['scenario']!r}, but {where} is scenario "
            f"{scenario_name!r}: the log belongs to another scenario"
        )


# --- quaternions -----------------------------------------------------------------------------


def slerp(q0: np.ndarray, q1: np.ndarray, w: float) -> np.ndarray:
    """Spherical linear interpolation of unit quaternions [eta, eps] (scalar first) along the
    shorter arc: q0 at w = 0 (returned as given), q1 or -q1 at w = 1, constant angular rate."""
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    if w == 0.0:
        return q0.copy()
    d = float(q0 @ q1)
    if d < 0.0:  # q and -q are the same rotation: take the shorter way
        q1 = -q1
        d = -d
    if d > 1.0 - 1e-12:  # (nearly) the same rotation: the chord is the arc
        q = q0 + w * (q1 - q0)
    else:
        omega = math.acos(min(d, 1.0))
        s = math.sin(omega)
        q = (math.sin((1.0 - w) * omega) / s) * q0 + (math.sin(w * omega) / s) * q1
    return np.asarray(q / np.linalg.norm(q), dtype=float)


# --- shapes ----------------------------------------------------------------------------------


@dataclass
class Mesh:
    """A surface in its body's frame: vertices (V, 3) and quadrilateral faces (F, 4) (a
    triangle repeats its last vertex)."""

    vertices: np.ndarray
    quads: np.ndarray

    def triangles(self) -> np.ndarray:
        """Faces as triangles (2F', 3), degenerate ones dropped."""
        q = self.quads
        tri = np.vstack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
        keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
        return tri[keep]


def _ellipsoid_mesh(
    centre: np.ndarray, axes: np.ndarray, R: np.ndarray, n_u: int, n_v: int
) -> Mesh:
    u = np.linspace(0.0, 2.0 * np.pi, n_u, endpoint=False)
    v = np.linspace(0.0, np.pi, n_v + 1)[1:-1]
    ring = np.stack(
        [
            np.outer(np.cos(v), np.ones_like(u)),
            np.outer(np.sin(v), np.cos(u)),
            np.outer(np.sin(v), np.sin(u)),
        ],
        axis=-1,
    ).reshape(-1, 3)  # x along the first principal axis (the long one for a hull)
    pts = np.vstack([[1.0, 0.0, 0.0], ring, [-1.0, 0.0, 0.0]]) * axes
    verts = pts @ R.T + centre
    quads = []
    last = 1 + len(ring)
    for j in range(n_u):
        k = (j + 1) % n_u
        quads.append([0, 1 + j, 1 + k, 1 + k])
        for i in range(n_v - 2):
            a, b = 1 + i * n_u, 1 + (i + 1) * n_u
            quads.append([a + j, b + j, b + k, a + k])
        a = 1 + (n_v - 2) * n_u
        quads.append([a + j, last, a + k, a + k])
    return Mesh(verts, np.asarray(quads, dtype=np.int64))


def _cylinder_mesh(p0: np.ndarray, p1: np.ndarray, radius: float, n_u: int) -> Mesh:
    axis = p1 - p0
    axis = axis / np.linalg.norm(axis)
    ref = np.eye(3)[int(np.argmin(np.abs(axis)))]
    e1 = np.cross(axis, ref)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    u = np.linspace(0.0, 2.0 * np.pi, n_u, endpoint=False)
    circle = radius * (np.outer(np.cos(u), e1) + np.outer(np.sin(u), e2))
    verts = np.vstack([p0 + circle, p1 + circle, p0, p1])
    c0, c1 = 2 * n_u, 2 * n_u + 1
    quads = []
    for j in range(n_u):
        k = (j + 1) % n_u
        quads.append([j, k, n_u + k, n_u + j])
        quads.append([c0, k, j, j])
        quads.append([c1, n_u + j, n_u + k, n_u + k])
    return Mesh(verts, np.asarray(quads, dtype=np.int64))


def vehicle_ellipsoid(body: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre (3,), semi-axes (3,), R (3, 3) whose columns are the axes) of the vehicle's shape in
    its frame: the ellipsoid of the displaced volume with the axis ratios of the uniform solid
    ellipsoid of inertia I_G (I_1 = m (b^2 + c^2) / 5 ...), centred at the centre of buoyancy; a
    sphere when I_G fits no ellipsoid."""
    m = float(body.mass)
    vals, vecs = np.linalg.eigh(np.asarray(body.I_G, dtype=float))
    sq = np.array(
        [vals[1] + vals[2] - vals[0], vals[0] + vals[2] - vals[1], vals[0] + vals[1] - vals[2]]
    ) * (5.0 / (2.0 * m))
    axes = np.sqrt(sq) if (sq > 0).all() else np.ones(3)
    order = np.argsort(-axes)  # the longest axis first
    axes, vecs = axes[order], vecs[:, order]
    axes = axes * (float(body.volume) / (4.0 / 3.0 * np.pi * np.prod(axes))) ** (1.0 / 3.0)
    return np.asarray(body.r_B, dtype=float), axes, vecs


@dataclass
class LinkShape:
    """Link i's cylinder in frame i: end points (3,) and radius [m]."""

    p0: np.ndarray
    p1: np.ndarray
    radius: float


def link_shapes(model: Any) -> list[LinkShape]:
    """The cylinder of each link 1..n in its own frame (see the module docstring), the DH
    segments taken from the bound forward kinematics at q = 0 (a segment is fixed in frame i)."""
    n = model.n_links
    T = _core.forward_kinematics(model, _core.State(n))
    mount = model.parameters.mount
    base_W = T[0] @ np.vstack([np.column_stack([mount.R, mount.r]), [0, 0, 0, 1]])
    shapes = []
    for i in range(1, n + 1):
        prev = base_W if i == 1 else T[i - 1]
        inv = np.linalg.inv(T[i])
        a = (inv @ prev[:, 3])[:3]  # o_{i-1} in frame i
        z = inv[:3, :3] @ prev[:3, 2]  # the joint axis z_{i-1} in frame i
        b = np.zeros(3)
        volume = float(model.body(i).params.volume)
        length = float(np.linalg.norm(b - a))
        r_cap = (volume / (2.0 * np.pi)) ** (1.0 / 3.0)  # length = diameter
        if length >= 2.0 * r_cap:
            shapes.append(LinkShape(a, b, math.sqrt(volume / (np.pi * length))))
        else:
            mid = 0.5 * (a + b)
            d = (b - a) / length if length > 1e-9 else z / np.linalg.norm(z)
            shapes.append(LinkShape(mid - r_cap * d, mid + r_cap * d, r_cap))
    return shapes


# --- the scene -------------------------------------------------------------------------------


@dataclass
class Frame:
    """One output frame: its index, log time t [s], the interpolated state, the poses of frames
    0..n+1 (n+2, 4, 4) from the C++ forward kinematics, the end-effector position and reference,
    the vehicle command h0 and the current [m/s]."""

    index: int
    t: float
    state: Any
    T: np.ndarray
    p_e: np.ndarray
    p_ref: np.ndarray | None
    h0: np.ndarray | None
    current_W: np.ndarray


class Scene:
    """The motion resampled to ``fps`` output frames per second of playback; ``speed`` seconds of
    log per second of playback, from ``start`` to ``end`` (log times, default the whole log).

    ``current`` gives the ocean current at a time (default: the model's constant current)."""

    def __init__(
        self,
        model: Any,
        motion: Motion,
        *,
        fps: float = 25.0,
        speed: float = 1.0,
        start: float | None = None,
        end: float | None = None,
        current: Callable[[float], np.ndarray] | None = None,
        title: str = "",
    ) -> None:
        if not isinstance(model, _core.ChainModel):
            raise TypeError(f"model: must be a ChainModel (got {type(model).__name__})")
        for name, v in (("fps", fps), ("speed", speed)):
            if (
                isinstance(v, bool)
                or not isinstance(v, int | float)
                or not (math.isfinite(v) and v > 0)
            ):
                raise ValueError(f"{name}: must be a finite number > 0 (got {v!r})")
        motion.check()
        if motion.n_links != model.n_links:
            raise ValueError(
                f"{motion.source}: {motion.n_links} joints logged, the model has {model.n_links}"
            )
        t = motion.t
        t0 = float(t[0]) if start is None else float(start)
        t1 = float(t[-1]) if end is None else float(end)
        if not (t[0] - SNAP_S <= t0 < t1 <= t[-1] + SNAP_S):
            raise ValueError(
                f"start, end: must satisfy {t[0]} <= start < end <= {t[-1]} (the "
                f"logged times; got {t0}, {t1})"
            )
        self.model = model
        self.motion = motion
        self.fps = float(fps)
        self.speed = float(speed)
        self.title = title
        step = self.speed / self.fps
        count = math.floor((t1 - t0) / step + 1e-9) + 1
        self.times = t0 + step * np.arange(count)
        env_current = np.asarray(model.environment.current_W, dtype=float)
        self._current = current or (lambda _t: env_current)
        self.vehicle_shape = vehicle_ellipsoid(model.body(0).params)
        self.links = link_shapes(model)
        self._T = np.empty((count, model.n_links + 2, 4, 4))
        self._states = []
        for k, tk in enumerate(self.times):
            x = self.state_at(float(tk))
            self._states.append(x)
            self._T[k] = _core.forward_kinematics(model, x)

    def __len__(self) -> int:
        return int(self.times.shape[0])

    @property
    def duration(self) -> float:
        """Playback length [s]: frame count / fps."""
        return len(self) / self.fps

    @property
    def poses(self) -> np.ndarray:
        """Poses of frames 0..n+1 at every output frame, (F, n+2, 4, 4) (a copy)."""
        return self._T.copy()

    def poses_at(self, k: int) -> np.ndarray:
        """Poses of frames 0..n+1 at output frame k, (n+2, 4, 4) (a view: do not modify)."""
        return self._T[k]

    def _row(self, tk: float) -> tuple[int, float]:
        t = self.motion.t
        j = int(np.searchsorted(t, tk, side="right")) - 1
        j = min(max(j, 0), len(t) - 2)
        if abs(tk - t[j]) <= SNAP_S:
            return j, 0.0
        if abs(tk - t[j + 1]) <= SNAP_S:
            return j + 1, 0.0
        return j, float(np.clip((tk - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0))

    def _lerp(self, a: np.ndarray | None, j: int, w: float) -> np.ndarray | None:
        if a is None:
            return None
        if w == 0.0:
            return np.array(a[j], dtype=float)
        return np.asarray(a[j] + w * (a[j + 1] - a[j]), dtype=float)

    def state_at(self, tk: float) -> Any:
        """The logged state at log time tk: the logged row at a logged time, else p0_W and q
        linearly and Q0 by slerp between the neighbouring rows (velocities zero: not drawn)."""
        m = self.motion
        j, w = self._row(tk)
        Q = m.Q0[j].copy() if w == 0.0 else slerp(m.Q0[j], m.Q0[j + 1], w)
        return _core.State(p0_W=self._lerp(m.p0_W, j, w), Q0=Q, q=self._lerp(m.q, j, w))

    def frame(self, k: int) -> Frame:
        if not 0 <= k < len(self):
            raise IndexError(f"frame: index must be in [0, {len(self)}) (got {k})")
        tk = float(self.times[k])
        j, w = self._row(tk)
        T = self._T[k]
        return Frame(
            index=k,
            t=tk,
            state=self._states[k],
            T=T,
            p_e=T[-1][:3, 3].copy(),
            p_ref=self._lerp(self.motion.p_ref, j, w),
            h0=self._lerp(self.motion.h0, j, w),
            current_W=np.asarray(self._current(tk), dtype=float),
        )

    def __iter__(self) -> Iterator[Frame]:
        for k in range(len(self)):
            yield self.frame(k)

    # --- shapes placed by the poses ---

    def meshes(self, n_u: int = 24, n_v: int = 12) -> list[tuple[int, str, Mesh]]:
        """The body meshes in their own frames, each with the index of the frame that carries it
        and its kind: (0, "vehicle", ...), (0, "mount", ...) (a strut from the vehicle's centre of
        buoyancy to the arm's base, half the thinnest link's radius), (i, "link", ...) i = 1..n."""
        c, axes, R = self.vehicle_shape
        out = [(0, "vehicle", _ellipsoid_mesh(c, axes, R, n_u, n_v))]
        n_c = max(8, n_u // 2)
        base = np.asarray(self.model.parameters.mount.r, dtype=float)
        if self.links and np.linalg.norm(base - c) > 1e-6:
            r = 0.5 * min(s.radius for s in self.links)
            out.append((0, "mount", _cylinder_mesh(c, base, r, n_c)))
        out += [
            (i, "link", _cylinder_mesh(s.p0, s.p1, s.radius, n_c))
            for i, s in enumerate(self.links, start=1)
        ]
        return out

    @staticmethod
    def place(mesh: Mesh, T: np.ndarray) -> np.ndarray:
        """The mesh's vertices in the inertial frame for its body's pose T (4, 4)."""
        return np.asarray(mesh.vertices @ T[:3, :3].T + T[:3, 3], dtype=float)

    def ee_path(self) -> np.ndarray:
        """End-effector positions at every frame (F, 3) (forward kinematics)."""
        return self._T[:, -1, :3, 3].copy()

    def ref_path(self) -> np.ndarray | None:
        """End-effector reference at every frame (F, 3), or None."""
        if self.motion.p_ref is None:
            return None
        rows = [self._row(float(tk)) for tk in self.times]
        return np.array([self._lerp(self.motion.p_ref, j, w) for j, w in rows])

    def bounds(self, pad: float = 0.06) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box (lo, hi) (3,) holding every body at every frame, padded on each side
        by ``pad`` times the box's largest extent (the camera frames a 0.5 m ROV as it frames a
        5 m AUV)."""
        meshes = self.meshes(12, 6)
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        stride = max(1, len(self) // 200)
        for k in [*range(0, len(self), stride), len(self) - 1]:
            for i, _kind, mesh in meshes:
                v = self.place(mesh, self._T[k, i])
                lo = np.minimum(lo, v.min(axis=0))
                hi = np.maximum(hi, v.max(axis=0))
        ref = self.ref_path()
        if ref is not None:
            lo = np.minimum(lo, ref.min(axis=0))
            hi = np.maximum(hi, ref.max(axis=0))
        margin = pad * float((hi - lo).max())
        return lo - margin, hi + margin

    def errors(self) -> np.ndarray | None:
        """|p_ref - p_e| at every frame (F,) [m], or None without a reference."""
        ref = self.ref_path()
        return None if ref is None else np.linalg.norm(ref - self.ee_path(), axis=1)


def to_display(p: np.ndarray) -> np.ndarray:
    """NED points (..., 3) as the plot's (east, north, depth) coordinates; the depth axis is then
    drawn increasing downwards."""
    p = np.asarray(p, dtype=float)
    return p[..., [1, 0, 2]]


def current_arrow_base(lo_d: np.ndarray, hi_d: np.ndarray) -> np.ndarray:
    """Where both renderers root the current's arrow, in display coordinates: near the box's
    (west, south) corner, just below its top face (on the face itself a WebGL line fights with
    the face's grid and is drawn dashed)."""
    lo_d, hi_d = np.asarray(lo_d, dtype=float), np.asarray(hi_d, dtype=float)
    return lo_d + np.array([0.12, 0.12, 0.04]) * (hi_d - lo_d)


#: Axis titles of the display coordinates.
AXIS_TITLES = ("east y [m]", "north x [m]", "depth z [m]")
