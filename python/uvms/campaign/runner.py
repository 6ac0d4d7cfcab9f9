"""Running a campaign's cases: one case in C++ (:func:`run_case`), batches of cases as Dask tasks
(:func:`run_batch`), and the driver (:func:`run_campaign`) that streams the results to Parquet.

A case is its scenario (the base with the parameters set, :meth:`Applier.scenario`) loaded by
the C++ loader from a string, its closed loop run by ``ClosedLoop.run`` (C++, the GIL released),
and its metrics computed in NumPy from the logged rows (the per-cycle log's columns of control
periods 0, ``log_every``, 2 ``log_every``, ...: the state read at the start of each) and the plant
after the last period (``uvms.cycle_log.run_end``):

- ``ee_position_error_{max,rms,final}_m`` [m], ``ee_orientation_error_{max,rms,final}`` (norm of
  ε of the error quaternion): over the logged rows and the state after the last period, the final
  one that state's;
- ``vehicle_force_peak_N``, ``vehicle_moment_peak_Nm``, ``joint_torque_peak_Nm``: largest
  absolute entry of the applied h0 and τ;
- ``saturation_time_s``: time with any applied command at its limit (the tighter of the
  controller's and the faults' limits; 0 without limits);
- ``theta_hat_max_abs``, ``theta_hat_bounded``: largest |θ̂| and whether θ̂ stayed finite and
  inside its projection box (finite if there is no box).

Status: ``ok``; ``diverged`` when a logged row is not finite (``diverged_time_s`` is its time,
the metrics are those of the rows before it); ``error`` when building or running the case raised
(``message`` holds the error), or when the worker running it died every time it was tried.

The driver keeps a bounded number of tasks in flight, writes the rows in Parquet part files
(atomically: written aside, then renamed) every few seconds, and on a rerun skips the cases whose
``case_id`` is already in a part, so an interrupted campaign resumes where it stopped. A task lost
with its worker is retried by Dask (``distributed.scheduler.allowed-failures``); a batch that
still fails is split into single cases; a single case that still fails is run again alone (no
other task in flight, so a neighbour's crash cannot be blamed on it), and if it fails alone it is
recorded as ``error`` with the reason, never dropped.
"""

from __future__ import annotations

import contextlib
import copy
import math
import os
import socket
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from .results import (
    existing_rows,
    write_meta,
    write_part,
)
from .spec import METRICS, Applier, CampaignSpec, Case, dump_yaml, load_campaign
from .stats import wilson_interval

#: Per-step cost of the paper-sized closed loop, used to size batches [s] (measured: ~6 µs).
STEP_COST_S = 7e-6
#: Per-case cost of building the scenario (YAML dump and C++ load) [s].
BUILD_COST_S = 0.02
#: Target work per Dask task [s]: its scheduling overhead (~1-5 ms) stays well under 5 %.
TARGET_TASK_S = 1.0


@dataclass(frozen=True)
class Payload:
    """What every task needs besides its cases (plain data, pickled into each task)."""

    applier: Applier
    log_every: int
    metrics: tuple[str, ...]
    success: dict[str, dict[str, float]]


def payload_of(spec: CampaignSpec) -> Payload:
    return Payload(spec.applier, spec.log_every, spec.metrics, spec.success)


def build_case(applier: Applier, case: Case) -> Any:
    """The Scenario of a case, through the C++ scenario loader (errors name the case)."""
    from .. import _core

    text = dump_yaml(applier.scenario(case.values))
    return _core.load_scenario_string(text, f"case {case.case_id}").cs


def scenario_text(applier: Applier, case: Case) -> str:
    """The case's scenario as YAML text (``uvms run`` reads it back to the same case)."""
    return dump_yaml(applier.scenario(case.values))


def _limits(cs: Any) -> tuple[np.ndarray, np.ndarray]:
    h0 = np.minimum(np.asarray(cs.controller.h0_max, float), np.asarray(cs.faults.h0_max, float))
    tau = np.asarray(cs.controller.tau_max, float)
    f_tau = np.asarray(cs.faults.tau_max, float)
    if f_tau.size:
        tau = np.minimum(tau, f_tau)
    return h0, tau


def case_metrics(
    cs: Any, log: Mapping[str, np.ndarray], log_every: int, end: Any = None
) -> dict[str, Any]:
    """Status and metrics of a run from its logged rows and ``end`` (a ``RunEnd``: the plant
    after the last period; None: the last row ends the run) (see the module's docstring)."""
    t = np.asarray(log["t"])
    finite = np.ones(t.shape[0], dtype=bool)
    for a in log.values():
        a = np.asarray(a)
        finite &= np.isfinite(a).reshape(a.shape[0], -1).all(axis=1)
    bad = np.flatnonzero(~finite)
    out: dict[str, Any] = {"status": "ok", "message": None, "diverged_time_s": math.nan}
    n = t.shape[0]
    if bad.size:
        out["status"] = "diverged"
        out["diverged_time_s"] = float(t[bad[0]])
        out["message"] = f"non-finite state or command at t = {t[bad[0]]:.6g} s"
        n = int(bad[0])
    out["sim_time_s"] = float(t[n - 1]) if n else 0.0
    nan = math.nan
    if n == 0:
        out.update({m: nan for m in METRICS})
        out["theta_hat_bounded"] = False
        return out
    ep = np.linalg.norm(log["e_p"][:n], axis=1)
    eo = np.linalg.norm(log["e_o"][:n], axis=1)
    if end is not None and not bad.size:  # the state after the last period (no row)
        out["sim_time_s"] = float(end.t)
        ep = np.append(ep, np.linalg.norm(end.e_p))
        eo = np.append(eo, np.linalg.norm(end.e_o))
    h0 = np.asarray(log["h0"][:n])
    tau = np.asarray(log["tau"][:n])
    th = np.asarray(log["theta_hat"][:n])
    h0_lim, tau_lim = _limits(cs)
    saturated = (np.abs(h0) >= h0_lim * (1 - 1e-12)).any(axis=1)
    if tau.shape[1]:
        saturated |= (np.abs(tau) >= tau_lim * (1 - 1e-12)).any(axis=1)
    bodies = cs.controller.bodies
    lo = np.concatenate([np.asarray(b.theta_min, float) for b in bodies])
    hi = np.concatenate([np.asarray(b.theta_max, float) for b in bodies])
    tol = 1e-9 * np.maximum(1.0, np.abs(np.where(np.isfinite(hi), hi, 0.0)))
    out.update(
        {
            "ee_position_error_max_m": float(ep.max()),
            "ee_position_error_rms_m": float(np.sqrt(np.mean(ep**2))),
            "ee_position_error_final_m": float(ep[-1]),
            "ee_orientation_error_max": float(eo.max()),
            "ee_orientation_error_rms": float(np.sqrt(np.mean(eo**2))),
            "ee_orientation_error_final": float(eo[-1]),
            "vehicle_force_peak_N": float(np.abs(h0[:, :3]).max()),
            "vehicle_moment_peak_Nm": float(np.abs(h0[:, 3:]).max()),
            "joint_torque_peak_Nm": float(np.abs(tau).max()) if tau.size else 0.0,
            "saturation_time_s": float(saturated.sum()) * cs.dt * log_every,
            "theta_hat_max_abs": float(np.abs(th).max()),
            "theta_hat_bounded": bool(
                bad.size == 0 and ((th >= lo - tol) & (th <= hi + tol)).all()
            ),
        }
    )
    return out


def _diverged(cs: Any, e: Any, log_every: int) -> dict[str, Any]:
    """Status and metrics of a run the loop stopped at a non-finite value (the rows it logged
    before, all finite, and the time it met the value)."""
    rows = getattr(e, "rows", None)
    if rows is not None and len(rows.get("t", ())):
        m = case_metrics(cs, rows, log_every)
    else:
        m = {k: math.nan for k in METRICS}
        m["sim_time_s"] = 0.0
    m["theta_hat_bounded"] = False
    m["status"] = "diverged"
    m["diverged_time_s"] = float(getattr(e, "time", math.nan))
    m["message"] = f"{type(e).__name__}: {e}"
    return m


def successful(row: Mapping[str, Any], rule: Mapping[str, Mapping[str, float]]) -> bool:
    """Whether a row meets the success rule: status ok and every criterion (NaN fails)."""
    if row.get("status") != "ok":
        return False
    for metric, bounds in rule.items():
        v = row.get(metric)
        if v is None:
            return False
        v = float(v)
        if not math.isfinite(v):
            return False
        if "max" in bounds and not v <= bounds["max"]:
            return False
        if "min" in bounds and not v >= bounds["min"]:
            return False
    return True


def _worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _base_row(case: Case) -> dict[str, Any]:
    row: dict[str, Any] = {
        "case_id": case.case_id,
        "index": case.index,
        "draw": case.draw,
        "seed": case.seed,
    }
    row.update(case.values)
    return row


def error_row(case: Case, metrics: Sequence[str], message: str) -> dict[str, Any]:
    """The row of a case that could not run: status error, the message, NaN metrics."""
    row = _base_row(case)
    row.update({"status": "error", "message": message, "diverged_time_s": math.nan})
    row["sim_time_s"] = math.nan
    for m in metrics:
        row[m] = False if m == "theta_hat_bounded" else math.nan
    row["success"] = False
    row["wall_time_s"] = math.nan
    row["worker"] = _worker_name()
    return row


def run_case(payload: Payload, case: Case) -> dict[str, Any]:
    """Run one case and return its result row (a bad case gives status error, not a raise)."""
    from .. import _core
    from ..cycle_log import run_end

    t0 = time.perf_counter()
    divergence = getattr(_core, "DivergenceError", None)  # where the loop raises on non-finite
    try:
        cs = build_case(payload.applier, case)
        n_steps = round(cs.duration / cs.dt)
        try:
            loop = _core.ClosedLoop(cs)
            log = loop.run(n_steps, payload.log_every)  # C++, GIL released
            m = case_metrics(cs, log, payload.log_every, run_end(loop))
        except Exception as e:
            if divergence is None or not isinstance(e, divergence):
                raise
            m = _diverged(cs, e, payload.log_every)
    except (ValueError, RuntimeError, TypeError, KeyError, IndexError) as e:
        return error_row(case, payload.metrics, f"{type(e).__name__}: {e}")
    row = _base_row(case)
    row.update({k: m[k] for k in ("status", "message", "diverged_time_s", "sim_time_s")})
    for k in payload.metrics:
        row[k] = m[k]
    row["success"] = successful(m, payload.success)
    row["wall_time_s"] = time.perf_counter() - t0
    row["worker"] = _worker_name()
    return row


CaseFn = Callable[[Payload, Case], dict[str, Any]]


def run_batch(
    payload: Payload, cases: Sequence[Case], case_fn: CaseFn | None = None
) -> list[dict[str, Any]]:
    """A Dask task: whole cases, one after the other in this worker (default: :func:`run_case`)."""
    fn = case_fn or run_case
    return [fn(payload, c) for c in cases]


def run_direct(
    spec: CampaignSpec, cases: Sequence[Case] | None = None, case_fn: CaseFn | None = None
) -> list[dict[str, Any]]:
    """The same cases run in this process, one after the other (no Dask): the reference of the
    campaign's results and of its overhead."""
    return run_batch(payload_of(spec), list(cases if cases is not None else spec.cases()), case_fn)


def auto_batch_size(spec: CampaignSpec, n_todo: int, n_workers: int) -> int:
    """Cases per task: about :data:`TARGET_TASK_S` of work, but at least 4 tasks per worker."""
    est = round(spec.duration / float(spec.applier.base["run"]["dt"])) * STEP_COST_S + BUILD_COST_S
    by_work = max(1, round(TARGET_TASK_S / est))
    by_balance = max(1, math.ceil(n_todo / (4 * max(1, n_workers))))
    return int(min(by_work, by_balance))


# --- progress --------------------------------------------------------------------------------


def _hms(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    s = round(s)
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}h{m:02d}m{sec:02d}s" if h else (f"{m}m{sec:02d}s" if m else f"{sec}s")


class Progress:
    """A one-line progress bar with rate and ETA (a line every 10 % when not a terminal)."""

    def __init__(self, name: str, total: int, already: int, stream: TextIO | None) -> None:
        self.name, self.total, self.already = name, total, already
        self.stream = stream
        self.done = 0
        self.failed = 0
        self.t0 = time.perf_counter()
        self.tty = bool(stream is not None and getattr(stream, "isatty", lambda: False)())
        self._last = 0.0
        self._last_decile = -1

    def line(self) -> str:
        n = self.already + self.done
        frac = n / self.total if self.total else 1.0
        elapsed = time.perf_counter() - self.t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        left = self.total - n
        eta = left / rate if rate > 0 else math.inf
        bar = "#" * round(24 * frac)
        return (
            f"uvms campaign {self.name}: [{bar:<24s}] {n}/{self.total} {100 * frac:3.0f}% "
            f"{rate:.2f} cases/s ETA {_hms(eta)} failed {self.failed}"
        )

    def update(self, done: int, failed: int) -> None:
        self.done += done
        self.failed += failed
        if self.stream is None:
            return
        now = time.perf_counter()
        if self.tty:
            if now - self._last >= 0.2:
                self.stream.write("\r" + self.line())
                self.stream.flush()
                self._last = now
        else:
            decile = int(10 * (self.already + self.done) / max(1, self.total))
            if decile != self._last_decile:
                self.stream.write(self.line() + "\n")
                self.stream.flush()
                self._last_decile = decile

    def close(self) -> None:
        if self.stream is not None:
            self.stream.write(("\r" if self.tty else "") + self.line() + "\n")
            self.stream.flush()


# --- the driver ------------------------------------------------------------------------------


@dataclass
class RunSummary:
    """What a call of :func:`run_campaign` did."""

    out: Path
    total: int  # cases of the campaign
    skipped: int  # already in the results (resume)
    ran: int  # cases run now (rows written)
    failed: int  # of those, not successful
    stopped_by_rule: bool
    wall_time_s: float
    n_workers: int
    batch_size: int
    parts_written: int


#: Dask settings of the campaign's own LocalCluster. On a machine with as many cores as workers,
#: every CPU-second the scheduler, the nannies, the client and the workers' helper threads spend
#: is taken from the cases: Dask's defaults cost about 14 % of one core on an idle 2-worker
#: cluster (event-loop health ticks every 20 ms in each of the scheduler, nannies, client and
#: workers; a statistical profiler sampling each busy worker's stack every 10 ms; a system monitor
#: every 0.5 s; a memory check every 0.1 s; the cluster's repr refreshed every 0.5 s), these
#: about 2 % (bench/README.md, section campaign). Campaign tasks are whole cases of about a
#: second, so slower housekeeping loses nothing: a dead worker is still seen at once (its
#: connection closes) and its nanny restarts it.
LOCAL_CLUSTER_CONFIG: dict[str, Any] = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.tick.limit": "30s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.deploy.cluster-repr-interval": "1h",
    "distributed.client.scheduler-info-interval": "10s",
}


def local_cluster(n_workers: int, *, lean: bool = True, **kwargs: Any) -> Any:
    """The ``LocalCluster`` a campaign runs on by default: ``n_workers`` worker processes of one
    thread each (the cases release the GIL but a second thread would only share the core), the
    dashboard's HTTP server on any free port (``None`` would mean the fixed 8787, taken by a
    second campaign), and :data:`LOCAL_CLUSTER_CONFIG` (``lean=False``: Dask's defaults, to
    measure the difference), with the rest of this process's Dask configuration: the workers get
    them from their nannies, also when a nanny restarts its worker. ``kwargs`` go to
    ``LocalCluster`` (e.g. ``host="127.0.0.1"``)."""
    import dask
    from distributed import LocalCluster

    opts: dict[str, Any] = {
        "n_workers": n_workers,
        "threads_per_worker": 1,
        "processes": True,
        "dashboard_address": ":0",
    }
    opts.update(kwargs)
    with dask.config.set(LOCAL_CLUSTER_CONFIG if lean else {}):
        # a deep copy for the nannies: theirs is a shallow copy of the global configuration,
        # whose nested dicts the end of this block restores, and a worker restarted later (after
        # a crash) would start with Dask's defaults
        opts.setdefault("config", copy.deepcopy(dask.config.config))
        return LocalCluster(**opts)


def _open_client(client: Any, scheduler: str | None, workers: int | None) -> tuple[Any, list[Any]]:
    """The Dask client to use and the objects to close afterwards."""
    if client is not None:
        return client, []
    import dask
    from distributed import Client

    if scheduler:
        c = Client(scheduler)
        return c, [c]
    cluster = local_cluster(workers or os.cpu_count() or 1)
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        c = Client(cluster)
    return c, [c, cluster]


def run_campaign(
    spec: CampaignSpec | str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    client: Any = None,
    batch_size: int | None = None,
    progress: TextIO | None = None,
    flush_rows: int = 2000,
    flush_seconds: float = 5.0,
    case_fn: CaseFn | None = None,
    on_batch: Callable[[int, int], None] | None = None,
) -> RunSummary:
    """Run (or resume) a campaign on Dask and write its results to ``out/parts/*.parquet``.

    The cluster: ``client`` (a ``distributed.Client``) if given, else ``scheduler`` (address of
    a running scheduler), else a ``LocalCluster`` of ``workers`` processes (default: the CPU
    count) with one thread each, closed at the end. ``progress``: a stream for the progress bar
    (None: silent). Rows are written every ``flush_rows`` rows or ``flush_seconds``, and when the
    run ends or is interrupted. ``case_fn`` replaces :func:`run_case` (custom metrics; it must be
    picklable). ``on_batch(rows_done_now, rows_pending_write)`` is called after each finished
    task; if it raises, the run stops (the rows done are written first) and the error propagates.
    """
    if not isinstance(spec, CampaignSpec):
        spec = load_campaign(spec)
    out = Path(out)
    write_meta(spec, out)
    t_start = time.perf_counter()
    prior = existing_rows(out)
    done_ids = set(prior["case_id"])
    total = spec.n_cases()
    already = sum(1 for c in spec.cases() if c.case_id in done_ids)
    n_success_prior = sum(
        1 for cid, s in zip(prior["case_id"], prior["success"], strict=True) if s and cid
    )
    n_prior = len(prior["case_id"])
    todo_n = total - already
    bar = Progress(spec.name, total, already, progress)
    summary = RunSummary(out, total, already, 0, 0, False, 0.0, 0, 0, 0)
    if todo_n == 0:
        bar.close()
        summary.wall_time_s = time.perf_counter() - t_start
        return summary

    from distributed import as_completed

    c, owned = _open_client(client, scheduler, workers)
    try:
        n_workers = max(1, sum(c.nthreads().values()))
        bsize = batch_size or spec.batch_size or auto_batch_size(spec, todo_n, n_workers)
        summary.n_workers, summary.batch_size = n_workers, bsize
        payload = payload_of(spec)
        bar.t0 = time.perf_counter()  # the rate and ETA from the first task, not the start-up
        todo: Iterator[Case] = (x for x in spec.cases() if x.case_id not in done_ids)

        def batches() -> Iterator[list[Case]]:
            chunk: list[Case] = []
            for x in todo:
                chunk.append(x)
                if len(chunk) == bsize:
                    yield chunk
                    chunk = []
            if chunk:
                yield chunk

        source = batches()
        # future -> (its cases, whether it runs alone: nothing else in flight)
        pending: dict[Any, tuple[list[Case], bool]] = {}
        ac = as_completed()
        retry: list[list[Case]] = []  # cases of a failed batch, one task each
        isolate: list[Case] = []  # single cases that failed beside others: rerun alone

        def submit(cases: list[Case], alone: bool = False) -> None:
            fut = c.submit(run_batch, payload, cases, case_fn, pure=False)
            pending[fut] = (cases, alone)
            ac.add(fut)

        in_flight = 2 * n_workers + 1

        def refill() -> None:
            """Keep in_flight tasks running; a suspect case runs alone, once the others are
            done, so that a worker's death is blamed on the case that caused it."""
            if isolate:
                if not pending:
                    submit([isolate.pop(0)], alone=True)
                return
            while retry and len(pending) < in_flight:
                submit(retry.pop(0))
            while len(pending) < in_flight:
                nxt = next(source, None)
                if nxt is None:
                    break
                submit(nxt)

        refill()
        buffer: list[dict[str, Any]] = []
        last_flush = time.perf_counter()
        n_ok = n_success_prior
        n_all = n_prior
        try:
            for fut in ac:
                cases, alone = pending.pop(fut)
                rows: list[dict[str, Any]] = []
                try:
                    rows = fut.result()
                except Exception as exc:  # the task failed as a whole (its worker died...)
                    if len(cases) > 1:
                        retry.extend([x] for x in cases)  # find the case that fails
                    elif not alone:
                        isolate.append(cases[0])  # maybe a neighbour's fault: alone again
                    else:
                        msg = f"{type(exc).__name__}: {exc}"
                        if type(exc).__name__ == "KilledWorker":
                            msg = f"the worker running this case died each time it ran ({msg})"
                        rows = [error_row(cases[0], spec.metrics, msg)]
                fut.release()
                buffer.extend(rows)
                failed = sum(1 for r in rows if not r["success"])
                summary.ran += len(rows)
                summary.failed += failed
                n_all += len(rows)
                n_ok += len(rows) - failed
                bar.update(len(rows), failed)
                refill()
                now = time.perf_counter()
                if buffer and (len(buffer) >= flush_rows or now - last_flush >= flush_seconds):
                    write_part(spec, out, buffer)
                    summary.parts_written += 1
                    buffer = []
                    last_flush = now
                if on_batch is not None:
                    on_batch(len(rows), len(buffer))
                if spec.stop and n_all >= spec.stop["min_cases"]:
                    lo, hi = wilson_interval(n_ok, n_all, spec.stop["confidence"])
                    if hi - lo <= spec.stop["ci_width"]:
                        summary.stopped_by_rule = True
                        break
                if not pending:
                    break
        finally:
            if buffer:
                write_part(spec, out, buffer)
                summary.parts_written += 1
            for fut in list(pending):
                fut.cancel()
            bar.close()
    finally:
        for obj in owned:
            with contextlib.suppress(Exception):
                obj.close()
    summary.wall_time_s = time.perf_counter() - t_start
    return summary
