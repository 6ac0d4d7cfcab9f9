"""The per-cycle log of ``uvms-rt`` (binary, little-endian) and the same log from Python.

File format, version 1 (written by ``cpp/include/uvms/rt/ring_log.hpp`` and by
:func:`write_rt_log`):

- bytes 0-7: magic ``b"UVMSRTLG"``;
- bytes 8-11: uint32 ``H``, the length of the header;
- next ``H`` bytes: UTF-8 JSON ``{"format": "uvms-rt-log", "version": 1, "rows": N,
  "n_links": n, "columns": [{"name", "dtype": "<f8" | "<i8", "width"}, ...], "meta": {...}}``;
- then, for each column in header order, ``N x width`` values of its dtype (row-major).

Row k is cycle k, what the controller saw and did: ``t`` and the state read (``p0_W``, ``Q0``,
``nu0``, ``q``, ``qdot``), the end-effector reference at t (``p_ref``, ``Q_ref``), the inverse
kinematics' output (``q_d``, ``qdot_d``), the command sent (``h0``, ``tau``), ``theta_hat`` after
the update (body-major, 9 (n+1)), and the timings ``controller_ns``, ``plant_ns``,
``wakeup_latency_ns``, ``period_ns`` and ``flags`` (bit 0 safe command, 1 state missing).

``meta`` holds the writer's figures (``scenario`` name, ``dt``, ``rate_hz``, ...); the Python
writer adds ``model`` (:func:`model_meta`: name, joint count, fingerprint of the plant) and
``uvms run`` the ``scenario_file`` it ran, so that a reader (``uvms animate``) can find the model
and refuse a log from another one.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _core

MAGIC = b"UVMSRTLG"

#: Columns that depend on the run's timing, not on its numbers.
TIMING_COLUMNS = ("controller_ns", "plant_ns", "wakeup_latency_ns", "period_ns", "flags")


@dataclass
class RtLog:
    """A read log: ``columns[name]`` is an (N,) or (N, width) array; ``meta`` the writer's."""

    columns: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)
    n_links: int = 0

    @property
    def rows(self) -> int:
        return int(next(iter(self.columns.values())).shape[0]) if self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: object) -> bool:
        return name in self.columns


def read_rt_log(path: str | os.PathLike[str]) -> RtLog:
    """Read a log written by ``uvms-rt --log`` or :func:`write_rt_log`."""
    data = Path(path).read_bytes()
    if data[:8] != MAGIC:
        raise ValueError(f"{path}: not a uvms-rt log (magic {data[:8]!r})")
    try:
        (hlen,) = struct.unpack_from("<I", data, 8)
        header = json.loads(data[12 : 12 + hlen].decode("utf-8"))
        if not isinstance(header, dict):
            raise TypeError("the header is not a JSON object")
        if header.get("format") != "uvms-rt-log" or header.get("version") != 1:
            raise ValueError(
                f"unsupported log format {header.get('format')!r} version {header.get('version')!r}"
            )
        rows = int(header["rows"])
        n_links = int(header["n_links"])
        offset = 12 + hlen
        cols: dict[str, np.ndarray] = {}
        for c in header["columns"]:
            dtype = np.dtype(c["dtype"])
            width = int(c["width"])
            if rows < 0 or width < 1:
                raise ValueError(f"column {c['name']!r}: rows {rows}, width {width}")
            count = rows * width
            if offset + count * dtype.itemsize > len(data):
                raise ValueError(
                    f"truncated: the header announces {rows} rows, column {c['name']!r} needs "
                    f"bytes {offset}..{offset + count * dtype.itemsize} but the file has "
                    f"{len(data)}"
                )
            a = np.frombuffer(data, dtype=dtype, count=count, offset=offset).copy()
            offset += count * dtype.itemsize
            cols[c["name"]] = (
                a if width == 1 and c["name"] in (*TIMING_COLUMNS, "t") else a.reshape(rows, width)
            )
    except (struct.error, KeyError, TypeError, ValueError, AttributeError) as e:
        raise ValueError(f"{path}: not a readable uvms-rt log ({type(e).__name__}: {e})") from e
    if offset != len(data):
        raise ValueError(f"{path}: {len(data) - offset} trailing bytes (truncated header?)")
    return RtLog(cols, dict(header.get("meta", {})), n_links)


def write_rt_log(path: str | os.PathLike[str], log: RtLog) -> None:
    """Write a log in the format above (columns in the order of the RT executable)."""
    if not isinstance(log, RtLog):
        raise TypeError(f"log: must be an RtLog (got {type(log).__name__})")
    cols = []
    blobs = []
    for name, a in log.columns.items():
        dtype = "<i8" if name in TIMING_COLUMNS else "<f8"
        arr = np.ascontiguousarray(a, dtype=dtype)
        width = 1 if arr.ndim == 1 else int(arr.shape[1])
        cols.append({"name": name, "dtype": dtype, "width": width})
        blobs.append(arr.tobytes())
    header = {
        "format": "uvms-rt-log",
        "version": 1,
        "rows": log.rows,
        "n_links": log.n_links,
        "columns": cols,
        "meta": log.meta,
    }
    h = json.dumps(header).encode("utf-8")
    Path(path).write_bytes(MAGIC + struct.pack("<I", len(h)) + h + b"".join(blobs))


# --- the model a log was written with --------------------------------------------------------


def _floats(a: Any) -> list[str]:
    return [float(x).hex() for x in np.asarray(a, dtype=float).ravel()]


def _body_fields(b: Any) -> dict[str, Any]:
    d = b.damping
    return {
        "mass": _floats(b.mass),
        "r_G": _floats(b.r_G),
        "I_G": _floats(b.I_G),
        "volume": _floats(b.volume),
        "r_B": _floats(b.r_B),
        "M_A": _floats(b.M_A),
        "damping": [_floats(d.D_lin), _floats(d.D_quad), _floats(d.drag_norm), _floats(d.r_D)],
    }


def model_fingerprint(params: Any) -> str:
    """A hash (16 hex digits) of every number of a ChainParameters (environment, vehicle, mount,
    joints, links, tool; not the names): equal models give equal fingerprints on every platform
    (the floats are hashed exactly, in hexadecimal)."""
    if not isinstance(params, _core.ChainParameters):
        raise TypeError(f"params: must be a ChainParameters (got {type(params).__name__})")
    env = params.environment
    doc = {
        "environment": [_floats(env.rho), _floats(env.g), _floats(env.current_W)],
        "vehicle": _body_fields(params.vehicle),
        "mount": [_floats(params.mount.R), _floats(params.mount.r)],
        "tool": [_floats(params.tool.R), _floats(params.tool.r)],
        "joints": [
            [str(j.type), *_floats([j.a, j.alpha, j.d, j.theta, j.friction])] for j in params.joints
        ],
        "links": [_body_fields(b) for b in params.links],
    }
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def model_meta(params: Any) -> dict[str, Any]:
    """The ``meta["model"]`` of a log written from Python: the plant's name, joint count and
    :func:`model_fingerprint` (``uvms animate`` checks a log against its model with it)."""
    return {
        "name": params.name,
        "n_links": len(params.joints),
        "fingerprint": model_fingerprint(params),
    }


@dataclass(frozen=True)
class Progress:
    """Where a run of :func:`run_closed_loop` is: ``done`` of ``total`` control periods, the
    simulated time reached and at the end [s], and the wall time so far [s]."""

    done: int
    total: int
    t: float
    duration: float
    wall_time_s: float

    @property
    def fraction(self) -> float:
        return self.done / self.total if self.total else 1.0

    @property
    def rate(self) -> float:
        """Simulated seconds per wall-clock second (how many times real time)."""
        return self.t / self.wall_time_s if self.wall_time_s > 0 else math.inf

    @property
    def eta_s(self) -> float:
        """Wall time left at the rate so far [s] (inf before the first period)."""
        rate = self.rate
        return (self.duration - self.t) / rate if rate > 0 else math.inf


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run_closed_loop`: ``log`` holds the periods run before it (a valid
    log; ``log.rows`` may be 0) and ``wall_time_s`` the wall time until then."""

    def __init__(self, log: RtLog, wall_time_s: float) -> None:
        super().__init__(f"interrupted after {log.rows} control periods")
        self.log = log
        self.wall_time_s = wall_time_s


#: Control periods per ``ClosedLoop.run`` call of :func:`run_closed_loop` by default: 1 s of
#: simulated time at 1 kHz (about 10 ms of wall time), so progress and Ctrl-C are seen promptly.
CHUNK_STEPS = 1000


def _check_log_size(n_steps: int, width: int) -> None:
    """ValueError when the log of n_steps rows would not fit in this machine's memory (the
    chunks are allocated one by one, so ``ClosedLoop.run`` cannot check the whole run)."""
    try:
        limit = float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # not a POSIX system
        limit = 1e12
    need = 8.0 * n_steps * width
    if need > limit:
        raise ValueError(
            f"duration: its log would need {need / 1e9:.3g} GB, more than the machine's memory "
            f"({limit / 1e9:.3g} GB) (got {n_steps} control periods)"
        )


def run_closed_loop(
    cs: Any,
    name: str = "scenario",
    *,
    progress: Callable[[Progress], None] | None = None,
    chunk_steps: int = CHUNK_STEPS,
) -> tuple[RtLog, float]:
    """Run a case study's closed loop from Python (``ClosedLoop.run``, the same C++ code that
    ``uvms-rt --mode lockstep`` steps) and return its log in the RT layout and the wall time.

    ``ClosedLoop.run`` logs the state after each period; the RT log holds the state each cycle
    read, so the state rows are shifted by one (row 0 is the initial state).

    The loop runs ``chunk_steps`` periods per call (the rows are the same, bit for bit, as one
    call's); ``progress`` is called after each chunk. Ctrl-C raises :class:`RunInterrupted`
    (a KeyboardInterrupt) holding the log of the periods run so far.

    A run that diverges (a non-finite command or plant state, see ``ClosedLoop.run``) raises
    ``DivergenceError``: its ``step`` is the control period of the whole run (counted from 1),
    ``rows`` the raw rows of every period before it, and two more attributes: ``log``, the RtLog
    of those periods (all finite; its meta says ``"status": "diverged"`` and where), and
    ``wall_time_s``.
    """
    if not isinstance(cs, _core.Scenario):
        raise TypeError(f"cs: must be a CaseStudy (got {type(cs).__name__})")
    if isinstance(chunk_steps, bool) or not isinstance(chunk_steps, int) or chunk_steps < 1:
        raise ValueError(f"chunk_steps: must be an integer >= 1 (got {chunk_steps!r})")
    loop = _core.ClosedLoop(cs)
    x0 = loop.state
    r0 = _core.case_study_trajectory(cs).evaluate(0.0)
    n_steps = round(cs.duration / cs.dt)
    empty = loop.run(0)  # no period run: the columns' widths
    _check_log_size(n_steps, sum(a.shape[1] if a.ndim == 2 else 1 for a in empty.values()))
    chunks: list[dict[str, np.ndarray]] = []
    done = 0
    t0 = time.perf_counter()
    try:
        while done < n_steps:
            k = min(chunk_steps, n_steps - done)
            chunks.append(loop.run(k, 1))
            done += k
            if progress is not None:
                wall = time.perf_counter() - t0
                progress(Progress(done, n_steps, done * cs.dt, n_steps * cs.dt, wall))
    except KeyboardInterrupt:
        wall = time.perf_counter() - t0
        raise RunInterrupted(_rt_log(cs, name, x0, r0, chunks or [empty]), wall) from None
    except _core.DivergenceError as e:
        wall = time.perf_counter() - t0
        chunks.append(e.rows)
        e.rows = {key: np.concatenate([c[key] for c in chunks]) for key in chunks[0]}
        _diverged(e, done, _rt_log(cs, name, x0, r0, chunks), wall)
        raise
    wall = time.perf_counter() - t0
    return _rt_log(cs, name, x0, r0, chunks or [empty]), wall


def _diverged(e: Any, done: int, log: RtLog, wall: float) -> None:
    """A DivergenceError of the chunk after ``done`` periods, told in terms of the whole run."""
    period = done + int(e.step)
    if done:  # the message counts the periods of its chunk
        chunk_words = f"at control period {e.step} ("
        e.args = (str(e).replace(chunk_words, f"at control period {period} (", 1),)
    e.step = period
    # the errors of a diverged run are not results: only where and how it diverged
    log.meta.update(
        status="diverged",
        ee_position_error_final_m=None,
        ee_orientation_error_final=None,
        diverged={
            "control_period": period,
            "time_s": e.time,
            "quantity": e.quantity,
            "value": str(e.value),
            "message": str(e),
        },
    )
    e.log = log
    e.wall_time_s = wall


def _rt_log(cs: Any, name: str, x0: Any, r0: Any, chunks: list[dict[str, np.ndarray]]) -> RtLog:
    """The RT log of the rows of ``ClosedLoop.run`` calls (in order) from state x0."""
    raw = {key: np.concatenate([c[key] for c in chunks]) for key in chunks[0]}
    n_steps = int(raw["t"].shape[0])

    def shifted(first: Any, rows: np.ndarray) -> np.ndarray:
        if rows.shape[0] == 0:
            return rows.copy()
        head = np.asarray(first, dtype=float).reshape(1, -1)
        return (
            np.vstack([head, rows[:-1]]) if rows.ndim == 2 else np.concatenate([head[0], rows[:-1]])
        )

    n = len(x0.q)
    zeros = np.zeros(n_steps, dtype=np.int64)
    cols: dict[str, np.ndarray] = {
        "t": shifted(0.0, raw["t"]),
        "p0_W": shifted(x0.p0_W, raw["p0_W"]),
        "Q0": shifted(x0.Q0, raw["Q0"]),
        "nu0": shifted(x0.nu0, raw["nu0"]),
        "q": shifted(x0.q, raw["q"]),
        "qdot": shifted(x0.qdot, raw["qdot"]),
        "p_ref": shifted(r0.p, raw["p_e_d"]),
        "Q_ref": shifted(r0.Q, raw["Q_e_d"]),
        "q_d": raw["q_d"],
        "qdot_d": raw["qdot_d"],
        "h0": raw["h0"],
        "tau": raw["tau"],
        "theta_hat": raw["theta_hat"],
    }
    for c in TIMING_COLUMNS:
        cols[c] = zeros.copy()
    meta = {
        "scenario": name,
        "mode": "python",
        "dt": cs.dt,
        "rate_hz": 1.0 / cs.dt,
        "plant_substeps": cs.plant_substeps,
        "cycles": n_steps,
        "writer": "uvms run",
        "model": model_meta(cs.plant),
        "ee_position_error_final_m": float(np.linalg.norm(raw["e_p"][-1])) if n_steps else None,
        "ee_orientation_error_final": float(np.linalg.norm(raw["e_o"][-1])) if n_steps else None,
    }
    return RtLog(cols, meta, n)
