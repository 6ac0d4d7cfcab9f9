"""The per-cycle log of ``uvms-rt``, ``uvms run`` and ``ClosedLoop.run``: one schema, one file
format (NPZ, what :func:`numpy.load` reads).

The columns are declared once, in C++ (``cpp/include/uvms/sim/cycle_log.hpp``, the table
``kCycleColumns``; :func:`uvms.cycle_log_schema` gives it as JSON): row k is cycle k, what the
controller saw and did: ``t`` and the state read at the start of the period (``p0_W``, ``Q0``,
``nu0``, ``q``, ``qdot``), the end-effector reference at t (``p_ref``, ``Q_ref``), the end
effector of the state read (``p_e``, ``Q_e``) and its errors (``e_p`` = p_ref - p_e, ``e_o`` = eps
of Q_e^-1 * Q_ref), the inverse kinematics' output (``q_d``, ``qdot_d``), the command sent
(``h0``, ``tau``), ``theta_hat`` after the update (body-major, 9 (n+1)), and the timings
``controller_ns``, ``plant_ns``, ``wakeup_latency_ns``, ``period_ns`` and ``flags`` (bit 0 safe
command, 1 state missing, 2 stale state), int64. ``ClosedLoop.run(n, log_every)`` keeps the rows
of periods 0, log_every, 2 log_every, ...; the state after the last period is no row
(:func:`run_end` reads it from the loop: the final errors of a run).

A run with m thrusters (the scenario's ``thrusters:`` section) adds the allocator's report of
each cycle: ``thrust`` (m) the thrust command per thruster [N], ``h0_achieved`` (6) the wrench
B u, ``h0_unallocated`` (6) h0 - B u, the bit masks ``thrusters_limited`` and ``dofs_limited``,
``alloc_iterations``, ``alloc_converged`` (1 or 0) and the timing ``allocation_ns``; the header
then says ``"n_thrusters": m``. The log of the ideal actuator (the paper's) has none of them.

The file (written by ``uvms-rt --log`` from its preallocated buffers after the loop,
``cpp/include/uvms/io/cycle_log_npz.hpp``, and by :func:`write_log`) is a zip of ``.npy`` arrays,
every member stored uncompressed: one array per column, (N,) for ``t`` and the int64 columns,
(N, width) for the others, and ``meta``, a 0-d string holding JSON::

    {"format": "uvms-cycle-log", "version": 2, "n_links": n, "rows": N,
     "columns": [{"name", "shape", "unit", "dtype", "timing", "doc"}, ...], "meta": {...}}

``meta`` holds the writer's figures (``scenario`` name, ``dt``, ``rate_hz``, ``writer``,
``uvms_version``; ``uvms-rt`` adds its JSON ``summary``); the Python writer adds ``model``
(:func:`model_meta`: name, joint count, fingerprint of the plant) and ``uvms run`` the
``scenario_file`` it ran, so that a reader (``uvms animate``) can find the model and refuse a log
from another one. ``numpy.load(path)`` reads every file; :func:`read_log` gives a
:class:`CycleLog`.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core

FORMAT = "uvms-cycle-log"
VERSION = 2


def schema(n_links: int, n_thrusters: int = 0) -> list[dict[str, Any]]:
    """The columns of the per-cycle log for a chain of n_links and n_thrusters thrusters (0: the
    ideal actuator, no allocator columns) (the C++ table, in file order)."""
    return list(json.loads(_core.cycle_log_schema(n_links, n_thrusters)))


#: Columns that depend on the run's timing, not on its numbers (excluded when two runs are
#: compared bit for bit); with thrusters, ``allocation_ns`` too.
TIMING_COLUMNS = tuple(c["name"] for c in schema(0, 1) if c["timing"])


@dataclass
class CycleLog:
    """A read log: ``columns[name]`` is an (N,) or (N, width) array; ``meta`` the writer's;
    ``n_thrusters`` the thrusters of the run (0: the ideal actuator, no allocator columns)."""

    columns: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)
    n_links: int = 0
    n_thrusters: int = 0

    @property
    def rows(self) -> int:
        return int(next(iter(self.columns.values())).shape[0]) if self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: object) -> bool:
        return name in self.columns


def _path(path: Any) -> str:
    if isinstance(path, bytes) or not isinstance(path, str | os.PathLike):
        raise TypeError(f"path: must be a str or an os.PathLike (got {type(path).__name__})")
    return os.fspath(path)


def read_log(path: str | os.PathLike[str]) -> CycleLog:
    """Read a log written by ``uvms-rt --log``, ``uvms run`` or :func:`write_log`."""
    path = _path(path)
    try:
        # the file is opened here, not by np.load, so that it is closed whatever np.load meets
        with open(path, "rb") as f, np.load(f, allow_pickle=False) as z:
            if "meta" not in z.files:
                raise ValueError("no 'meta' member")
            header = json.loads(str(z["meta"][()]))
            if not isinstance(header, dict):
                raise TypeError("meta is not a JSON object")
            if header.get("format") != FORMAT or header.get("version") != VERSION:
                raise ValueError(
                    f"unsupported log format {header.get('format')!r} "
                    f"version {header.get('version')!r}"
                )
            rows = int(header["rows"])
            cols: dict[str, np.ndarray] = {}
            for c in header["columns"]:
                a = z[c["name"]]
                want = (rows, *c["shape"])
                if a.shape != want or a.dtype != np.dtype(c["dtype"]):
                    raise ValueError(
                        f"column {c['name']!r}: {a.dtype.str} {a.shape}, the header announces "
                        f"{c['dtype']} {want} (truncated?)"
                    )
                cols[c["name"]] = a
    except OSError as e:
        if e.errno is not None:  # the system's (no such file, a directory, no permission)
            raise
        raise ValueError(f"{path}: not a readable uvms log ({type(e).__name__}: {e})") from e
    except (EOFError, KeyError, TypeError, ValueError, zipfile.BadZipFile) as e:
        raise ValueError(f"{path}: not a readable uvms log ({type(e).__name__}: {e})") from e
    return CycleLog(
        cols,
        dict(header.get("meta", {})),
        int(header["n_links"]),
        int(header.get("n_thrusters", 0)),
    )


def write_log(path: str | os.PathLike[str], log: CycleLog) -> None:
    """Write a log in the format above (columns in the log's order; a column of the schema gets
    its dtype, another one float64). The file is the same for the same log (no time stamps)."""
    path = _path(path)
    if not isinstance(log, CycleLog):
        raise TypeError(f"log: must be a CycleLog (got {type(log).__name__})")
    n_thrusters = log.n_thrusters
    if isinstance(n_thrusters, bool) or not isinstance(n_thrusters, int) or n_thrusters < 0:
        raise ValueError(f"log.n_thrusters: must be an integer >= 0 (got {n_thrusters!r})")
    known = {c["name"]: c for c in schema(log.n_links, n_thrusters)}
    cols = []
    arrays = {}
    for name, a in log.columns.items():
        spec = known.get(name)
        arr = np.ascontiguousarray(a, dtype=spec["dtype"] if spec else "<f8")
        entry = dict(spec) if spec else {"name": name, "unit": "", "timing": False, "doc": ""}
        entry.update(shape=list(arr.shape[1:]), dtype=arr.dtype.str)
        cols.append(entry)
        arrays[name] = arr
    header = {
        "format": FORMAT,
        "version": VERSION,
        "n_links": log.n_links,
        **({"n_thrusters": n_thrusters} if n_thrusters else {}),
        "rows": log.rows,
        "columns": cols,
        "meta": log.meta,
    }
    arrays["meta"] = np.array(json.dumps(header))
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as z:
        for name, arr in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with z.open(info, "w", force_zip64=arr.nbytes > 2**31) as f:
                np.lib.format.write_array(f, arr, allow_pickle=False)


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

    def __init__(self, log: CycleLog, wall_time_s: float) -> None:
        super().__init__(f"interrupted after {log.rows} control periods")
        self.log = log
        self.wall_time_s = wall_time_s


@dataclass(frozen=True)
class RunEnd:
    """The plant after the last period of a run (no row of its log: a row is the state read at
    the start of a period): its time [s], its state, its end-effector errors ``e_p``, ``e_o``
    against the reference at that time (as the log's columns define them) and the estimates
    ``theta_hat`` (n+1, 9) after the last update."""

    t: float
    state: Any
    e_p: np.ndarray
    e_o: np.ndarray
    theta_hat: np.ndarray


def run_end(loop: Any) -> RunEnd:
    """The :class:`RunEnd` of a ``ClosedLoop`` after its run."""
    if not isinstance(loop, _core.ClosedLoop):
        raise TypeError(f"loop: must be a ClosedLoop (got {type(loop).__name__})")
    e_p, e_o = loop.end_effector_error()
    return RunEnd(
        float(loop.time), loop.state, np.asarray(e_p), np.asarray(e_o), np.asarray(loop.theta_hat)
    )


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
) -> tuple[CycleLog, float]:
    """Run a case study's closed loop from Python (``ClosedLoop.run``, the same C++ code
    that ``uvms-rt --mode lockstep`` steps) and return its per-cycle log and the wall time.

    The loop runs ``chunk_steps`` periods per call (the rows are the same, bit for bit, as one
    call's); ``progress`` is called after each chunk. Ctrl-C raises :class:`RunInterrupted`
    (a KeyboardInterrupt) holding the log of the periods run so far.

    A run that diverges (a non-finite command or plant state, see ``ClosedLoop.run``) raises
    ``DivergenceError``: its ``step`` is the control period of the whole run (counted from 1),
    ``rows`` the rows of every period before it, and two more attributes: ``log``, the CycleLog
    of those periods (all finite; its meta says ``"status": "diverged"`` and where), and
    ``wall_time_s``.
    """
    if not isinstance(cs, _core.Scenario):
        raise TypeError(f"cs: must be a Scenario (got {type(cs).__name__})")
    if isinstance(chunk_steps, bool) or not isinstance(chunk_steps, int) or chunk_steps < 1:
        raise ValueError(f"chunk_steps: must be an integer >= 1 (got {chunk_steps!r})")
    loop = _core.ClosedLoop(cs)
    n_steps = round(cs.duration / cs.dt)
    empty = loop.run(0)  # no period run: the columns' widths
    _check_log_size(n_steps, sum(a.shape[1] if a.ndim == 2 else 1 for a in empty.values()))
    chunks: list[dict[str, np.ndarray]] = []
    done = 0
    t0 = time.perf_counter()
    try:
        while done < n_steps:
            k = min(chunk_steps, n_steps - done)
            chunks.append(loop.run(k))
            done += k
            if progress is not None:
                wall = time.perf_counter() - t0
                progress(Progress(done, n_steps, done * cs.dt, n_steps * cs.dt, wall))
    except KeyboardInterrupt:
        wall = time.perf_counter() - t0
        raise RunInterrupted(_log(cs, name, loop, chunks or [empty]), wall) from None
    except _core.DivergenceError as e:
        wall = time.perf_counter() - t0
        chunks.append(e.rows)
        e.rows = {key: np.concatenate([c[key] for c in chunks]) for key in chunks[0]}
        _diverged(e, done, _log(cs, name, loop, chunks), wall)
        raise
    wall = time.perf_counter() - t0
    return _log(cs, name, loop, chunks or [empty]), wall


def _diverged(e: Any, done: int, log: CycleLog, wall: float) -> None:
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


def _log(cs: Any, name: str, loop: Any, chunks: list[dict[str, np.ndarray]]) -> CycleLog:
    """The log of the rows of ``ClosedLoop.run`` calls (in order); the final errors are the
    plant's state after the last period against the reference at its time (:func:`run_end`)."""
    cols = {key: np.concatenate([c[key] for c in chunks]) for key in chunks[0]}
    n_steps = int(cols["t"].shape[0])
    end = run_end(loop)
    e_p, e_o = end.e_p, end.e_o
    meta = {
        "scenario": name,
        "mode": "python",
        "dt": cs.dt,
        "rate_hz": 1.0 / cs.dt,
        "plant_substeps": cs.plant_substeps,
        "cycles": n_steps,
        "writer": "uvms run",
        "uvms_version": _core.__version__,
        "model": model_meta(cs.plant),
        "ee_position_error_final_m": float(np.linalg.norm(e_p)) if n_steps else None,
        "ee_orientation_error_final": float(np.linalg.norm(e_o)) if n_steps else None,
    }
    thr = cs.thrusters
    m = len(thr.layout) if thr.active else 0
    return CycleLog(cols, meta, len(cs.plant.joints), m)
