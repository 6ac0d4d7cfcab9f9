"""Long runs: the case-study task repeated for an hour of simulated time, the real-time
executable for ten minutes of wall time, and determinism of the logs.

    python bench/soak.py                       # 1 h simulated + 10 min uvms-rt + determinism
    python bench/soak.py --quick               # seconds: the same checks, shortened
    python bench/soak.py --only sim --sim-seconds 3600 --json build/soak/sim.json

sim   The paper's case study (Sec. 4) with its task repeated: the 60 s task (out, back, out, back
      along the 35 cm line in 4 x 4 s, then a 44 s hold) is laid end to end as one periodic
      WaypointTrajectory, and ClosedLoop.run steps it at 1 kHz in chunks of --chunk-seconds
      (logging every step, so every step's state is checked; the log is dropped after each
      chunk, so memory does not grow with the run). Checks: every logged value finite, the
      vehicle quaternion's norm error < 1e-12 at every step, the vehicle holds the pose it
      starts from (its offset from it at each period end never exceeds the first period's, and
      its period-end position moves by < 1 mm over the second half of the run), theta_hat
      bounded (no period moves it more than the first did), and the process's RSS constant
      after the first chunk (/proc/self/status VmRSS).
rt    uvms-rt in real time at 1 kHz for --rt-seconds with the per-cycle log: every skipped grid
      point accounted for (the summary's overruns equal the skipped periods counted from the
      log's measured periods, and the wall time is (cycles - 1 + overruns) periods), RSS of the
      process constant while it runs (sampled from /proc/PID/status).
det   Determinism: uvms-rt --mode lockstep --log twice on the same scenario, and the Python run
      (uvms.run_closed_loop, then write_log) twice in two fresh interpreters: the logs are
      compared byte for byte. The uvms-rt logs hold two measured wall-clock columns
      (controller_ns, plant_ns), and a meta with the run's wall-clock summary, which are left
      out; every byte of every other column must match.

Exit status 0 when every check passes, 1 otherwise; --json writes the figures.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "scenarios" / "paper.yaml"
MEASURED_COLUMNS = ("controller_ns", "plant_ns")  # wall-clock measurements in uvms-rt logs


# --- helpers --------------------------------------------------------------------------------
def rss_kib(pid: int | str = "self") -> int:
    """Resident set size [KiB] of a process, from /proc/PID/status (0 if it has exited)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError):
        pass
    return 0


def rss_growth_kib(values: list[int]) -> int:
    """Growth of a sampled RSS: the peak of the second half minus the peak of the first half.

    Peaks rather than single samples, so that malloc's give and take of one chunk's arrays does
    not read as a trend; a leak of a constant amount per chunk shows as growth.
    """
    if len(values) < 2:
        return 0
    h = len(values) // 2
    return max(values[h:]) - max(values[:h])


def find_uvms_rt() -> str | None:
    """$UVMS_RT, the one installed beside this Python, PATH, then the build trees."""
    candidates = [
        os.environ.get("UVMS_RT"),
        str(Path(sysconfig.get_paths()["scripts"]) / "uvms-rt"),
        shutil.which("uvms-rt"),
        *(str(p) for p in sorted(REPO.glob("build/*/cpp/uvms-rt"))),
    ]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return c
    return None


def periodic_task(uvms: Any, cs: Any, n_periods: int) -> tuple[Any, float]:
    """The case study's task repeated n_periods times as one WaypointTrajectory, and its period.

    One period is the task of case_study_trajectory(cs) (n_travels travels of travel_time along
    line_displacement from the initial end-effector pose) followed by a hold at the start pose
    until cs.duration: the paper's 60 s run. The hold is a segment between equal poses.
    """
    one = uvms.case_study_trajectory(cs)
    wps = list(one.waypoints)
    period = float(cs.duration)
    hold = period - one.duration
    assert hold > 0.0, "the case study's duration must exceed its task"
    if not np.allclose(wps[-1].p, wps[0].p):  # odd n_travels: travel back before holding
        raise ValueError("a periodic task needs an even number of travels")
    poses = [wps[0]]
    durations: list[float] = []
    for _ in range(n_periods):
        poses += [*wps[1:], wps[0]]
        durations += [float(cs.travel_time)] * (len(wps) - 1) + [hold]
    return uvms.WaypointTrajectory(poses, durations), period


def closed_loop(uvms: Any, cs: Any, trajectory: Any) -> Any:
    """ClosedLoop of a case study (as make_closed_loop builds it) with another trajectory."""
    nominal = uvms.ChainModel(cs.nominal)
    loop = uvms.ClosedLoop(
        uvms.ChainModel(cs.plant),
        uvms.AdaptiveController(nominal, cs.controller),
        uvms.InverseKinematics(nominal, cs.ik),
        trajectory,
        cs.dt,
        cs.plant_substeps,
    )
    loop.reset(cs.initial)
    return loop


# --- (a) one hour of simulated time -----------------------------------------------------------
def soak_sim(sim_seconds: float, chunk_seconds: float) -> dict[str, Any]:
    import uvms

    cs = uvms.paper_case_study()
    n_periods = max(1, math.ceil(sim_seconds / cs.duration))
    traj, period = periodic_task(uvms, cs, n_periods)
    loop = closed_loop(uvms, cs, traj)
    p0_start = np.array(loop.state.p0_W)
    steps_total = round(sim_seconds / cs.dt)
    steps_chunk = max(1, round(chunk_seconds / cs.dt))
    steps_period = round(period / cs.dt)

    t0 = time.perf_counter()
    done = 0
    non_finite = 0
    quat_err_max = 0.0
    p0_dev_max = 0.0  # max |p0_W - p0_W(0)| over the run [m]
    e_p_end: list[float] = []  # |e_p| at the end of each period [m]
    p0_end: list[list[float]] = []  # vehicle position at the end of each period [m]
    theta_lo = theta_hi = None
    theta_range_per_period: list[float] = []  # max over entries of (max - min) within a period
    th_period_lo = th_period_hi = None
    rss: list[tuple[float, int]] = []
    while done < steps_total:
        n = min(steps_chunk, steps_total - done)
        log = loop.run(n, 1)  # row k: the state read at the start of period done + k
        e_p_after, _ = loop.end_effector_error()  # the state after the chunk's last period
        p0_after = loop.state.p0_W
        for name, a in log.items():
            bad = int(np.count_nonzero(~np.isfinite(a)))
            if bad:
                non_finite += bad
                print(f"sim: {bad} non-finite values in {name} near t = {loop.time:.3f} s")
        quat_err_max = max(
            quat_err_max, float(np.max(np.abs(np.linalg.norm(log["Q0"], axis=1) - 1)))
        )
        p0_dev_max = max(p0_dev_max, float(np.max(np.linalg.norm(log["p0_W"] - p0_start, axis=1))))
        th = log["theta_hat"]
        lo, hi = th.min(axis=0), th.max(axis=0)
        theta_lo = lo if theta_lo is None else np.minimum(theta_lo, lo)
        theta_hi = hi if theta_hi is None else np.maximum(theta_hi, hi)
        # per-period figures: split the chunk at the period ends it holds
        ends = [k for k in range(n) if (done + k + 1) % steps_period == 0]
        start = 0
        for end in [*ends, n - 1]:
            if end < start:
                continue
            lo_k, hi_k = th[start : end + 1].min(axis=0), th[start : end + 1].max(axis=0)
            th_period_lo = lo_k if th_period_lo is None else np.minimum(th_period_lo, lo_k)
            th_period_hi = hi_k if th_period_hi is None else np.maximum(th_period_hi, hi_k)
            if end in ends:  # the state after period done + end: the next row's, or the loop's
                last = end + 1 == n
                e_p_end.append(float(np.linalg.norm(e_p_after if last else log["e_p"][end + 1])))
                p0_end.append([float(v) for v in (p0_after if last else log["p0_W"][end + 1])])
                theta_range_per_period.append(float(np.max(th_period_hi - th_period_lo)))
                th_period_lo = th_period_hi = None
            start = end + 1
        done += n
        del log, th
        rss.append((time.perf_counter() - t0, rss_kib()))
    wall = time.perf_counter() - t0

    p0_end_a = np.array(p0_end) if p0_end else np.zeros((0, 3))
    drift = [float(np.linalg.norm(p - p0_end_a[0])) for p in p0_end_a] if len(p0_end_a) else [0.0]
    # the vehicle holds its initial pose: its offset from it at each period end
    offset_end = [float(np.linalg.norm(p - p0_start)) for p in p0_end_a] or [0.0]
    tail = p0_end_a[-10:] if len(p0_end_a) else np.zeros((1, 3))
    settle_span = float(np.max(np.linalg.norm(tail - tail.mean(axis=0), axis=1)))
    second = p0_end_a[len(p0_end_a) // 2 :] if len(p0_end_a) else np.zeros((1, 3))
    half_drift = float(np.max(np.linalg.norm(second - second[0], axis=1)))
    # trend of the period-end offset over the last 10 periods [m per period]
    last = offset_end[-10:]
    offset_slope = float(np.polyfit(np.arange(len(last)), last, 1)[0]) if len(last) > 1 else 0.0
    rss_vals = [r for _, r in rss]
    rss_after_first = rss_vals[1] if len(rss_vals) > 1 else rss_vals[0]
    rss_growth = rss_growth_kib(rss_vals[1:])  # the first chunk's allocations excluded
    theta_abs_max = float(max(np.max(np.abs(theta_lo)), np.max(np.abs(theta_hi))))
    ranges = theta_range_per_period or [float("nan")]
    later = ranges[1:] or ranges
    checks = {
        "finite": non_finite == 0,
        "quaternion_norm_error_below_1e-12": quat_err_max < 1e-12,
        # the vehicle holds its initial pose: at the end of every later period it is closer to
        # it than at the end of the first (the adaptation has learnt the current by then), and
        # over the second half of the run its period-end position moves by less than 1 mm
        "vehicle_holds_its_pose": max(offset_end[1:], default=0.0) <= offset_end[0],
        "vehicle_no_drift_over_second_half": half_drift < 1e-3,
        # the estimates settle: no period moves them more than the first one did
        "theta_hat_bounded": bool(np.isfinite(theta_abs_max))
        and (len(ranges) < 2 or max(later) <= ranges[0] + 1e-9),
        # the RSS peak of the second half exceeds the first half's (first chunk excluded) by
        # less than 1 MiB
        "memory_constant": rss_growth < 1024,
    }
    return {
        "sim_seconds": steps_total * cs.dt,
        "steps": steps_total,
        "periods": len(p0_end),
        "period_s": period,
        "chunk_steps": steps_chunk,
        "wall_s": wall,
        "steps_per_s": steps_total / wall if wall > 0 else None,
        "non_finite_values": non_finite,
        "quaternion_norm_error_max": quat_err_max,
        "vehicle_offset_max_m": p0_dev_max,
        "vehicle_drift_max_m": max(drift),
        "vehicle_drift_last_m": drift[-1],
        "vehicle_offset_end_of_period_m": offset_end,
        "vehicle_end_of_period_spread_last_10_m": settle_span,
        "vehicle_drift_second_half_m": half_drift,
        "vehicle_offset_slope_last_10_m_per_period": offset_slope,
        "ee_error_end_of_period_m": {
            "first": e_p_end[0] if e_p_end else None,
            "last": e_p_end[-1] if e_p_end else None,
            "max": max(e_p_end) if e_p_end else None,
        },
        "theta_hat_abs_max": theta_abs_max,
        "theta_hat_range_first_period": theta_range_per_period[0]
        if theta_range_per_period
        else None,
        "theta_hat_range_last_period": theta_range_per_period[-1]
        if theta_range_per_period
        else None,
        "rss_kib": {
            "after_first_chunk": rss_after_first,
            "max": max(rss_vals),
            "last": rss_vals[-1],
            "growth_peak_second_half_minus_first_half": rss_growth,
        },
        "checks": checks,
        "ok": all(checks.values()),
    }


# --- (b) uvms-rt for minutes of wall time -----------------------------------------------------
def soak_rt(exe: str, seconds: float, rate_hz: float, workdir: Path) -> dict[str, Any]:
    log_path = workdir / "soak_rt.npz"
    cmd = [exe, "--scenario", str(PAPER), "--duration", str(seconds), "--rate-hz", str(rate_hz)]
    cmd += ["--mode", "realtime", "--rt", "try", "--json", "--log", str(log_path)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    samples: list[tuple[float, int]] = []
    stop = threading.Event()

    def sample() -> None:
        while not stop.is_set():
            r = rss_kib(proc.pid)
            if r:
                samples.append((time.perf_counter() - t0, r))
            stop.wait(0.25 if seconds < 20.0 else 1.0)

    th = threading.Thread(target=sample, daemon=True)
    th.start()
    out, err = proc.communicate(timeout=seconds * 2 + 120)
    stop.set()
    th.join()
    wall_outside = time.perf_counter() - t0
    if proc.returncode != 0:
        return {"ok": False, "returncode": proc.returncode, "stderr": err[-2000:]}
    s = json.loads(out)
    period_s = 1.0 / rate_hz
    n_expected = round(seconds * rate_hz)

    # skipped grid points counted from the log: cycle k woke at grid point g_k plus its latency,
    # so sum(period[1:]) = (g_last - g_0) P + lat_last - lat_0, and every grid point between the
    # first and the last wake that no cycle used was skipped (an overrun)
    import uvms

    log = uvms.read_log(log_path)
    per_ns = np.asarray(log["period_ns"][1:], dtype=np.int64)
    lat_ns = np.asarray(log["wakeup_latency_ns"], dtype=np.int64)
    p_ns = round(period_s * 1e9)
    grid_span = round((int(per_ns.sum()) - int(lat_ns[-1]) + int(lat_ns[0])) / p_ns)
    skipped_from_log = grid_span - (log.rows - 1)
    late_cycles = int(np.count_nonzero(per_ns > 1.5 * p_ns))
    last_latency = float(lat_ns[-1]) * 1e-9
    log_rows = log.rows
    del log
    log_path.unlink(missing_ok=True)

    # RSS while the loop runs: from 5 s in (1 s for short runs) until 1 s before the end
    # (start-up and log writing excluded)
    t_from = 5.0 if seconds > 20.0 else 1.0
    during = [r for t, r in samples if t_from <= t <= seconds - 1.0] or [r for _, r in samples]
    rss_growth = rss_growth_kib(during)
    accounted_wall = (s["cycles"] - 1 + s["overruns"]) * period_s
    checks = {
        "all_cycles_ran": s["cycles"] == n_expected and s["stopped"] == "completed",
        # the summary's overruns are the skipped grid points of the log, plus at most one
        # deadline missed by the last cycle (counted after its wake, so not in the log)
        "overruns_equal_skipped_periods_in_log": 0 <= s["overruns"] - skipped_from_log <= 1,
        # every late wake-up is in the summary: the wall time is what the cycles and the
        # overruns account for, plus the last cycle's wake-up latency, to 5 ms
        "wall_time_accounted": abs(s["wall_time_s"] - accounted_wall - last_latency) < 5e-3,
        "no_safe_commands": s["safe_commands"] == 0 and s["fault"] is None,
        "memory_constant": rss_growth < 1024,
    }
    return {
        "seconds": seconds,
        "rate_hz": rate_hz,
        "cycles": s["cycles"],
        "overruns": s["overruns"],
        "late_cycles": late_cycles,
        "skipped_periods_from_log": skipped_from_log,
        "log_rows": log_rows,
        "wall_time_s": s["wall_time_s"],
        "wall_time_accounted_s": accounted_wall,
        "wall_time_outside_s": wall_outside,
        "period_ns": s["period_ns"],
        "wakeup_latency_ns": s["wakeup_latency_ns"],
        "controller_compute_ns": s["controller_compute_ns"],
        "rt": s["rt"],
        "ee_position_error_final_m": s["ee_position_error_final_m"],
        "rss_kib": {
            "samples": len(samples),
            "first": during[0] if during else None,
            "max": max(during) if during else None,
            "last": during[-1] if during else None,
            "growth": rss_growth,
        },
        "checks": checks,
        "ok": all(checks.values()),
    }


# --- (c) determinism ----------------------------------------------------------------------------
def masked_log_bytes(path: Path) -> bytes:
    """The bytes of a uvms-rt log's columns, in file order, with the measured wall-clock columns
    left out (the meta, which holds the run's wall-clock summary, too)."""
    import uvms

    log = uvms.read_log(path)
    return b"".join(a.tobytes() for name, a in log.columns.items() if name not in MEASURED_COLUMNS)


PY_RUN = """
import sys, uvms
cs = uvms.load_scenario(sys.argv[1])
cs.duration = float(sys.argv[2])
log, _ = uvms.run_closed_loop(cs, "paper")
uvms.write_log(sys.argv[3], log)
"""


def determinism(exe: str | None, seconds: float, workdir: Path) -> dict[str, Any]:
    res: dict[str, Any] = {"seconds": seconds}
    checks: dict[str, bool] = {}
    if exe is not None:
        paths = [workdir / f"det_rt{k}.npz" for k in (1, 2)]
        for p in paths:
            cmd = [exe, "--scenario", str(PAPER), "--mode", "lockstep"]
            cmd += ["--duration", str(seconds), "--log", str(p)]
            subprocess.run(cmd, check=True, capture_output=True)
        a, b = (masked_log_bytes(p) for p in paths)
        res["rt_bytes"] = len(a)
        res["rt_sha256"] = hashlib.sha256(a).hexdigest()
        res["rt_raw_identical"] = paths[0].read_bytes() == paths[1].read_bytes()
        checks["rt_logs_identical_outside_measured_columns"] = a == b
        for p in paths:
            p.unlink()
    paths = [workdir / f"det_py{k}.npz" for k in (1, 2)]
    for p in paths:
        subprocess.run(
            [sys.executable, "-c", PY_RUN, str(PAPER), str(seconds), str(p)],
            check=True,
            capture_output=True,
        )
    a, b = (p.read_bytes() for p in paths)
    res["python_bytes"] = len(a)
    res["python_sha256"] = hashlib.sha256(a).hexdigest()
    checks["python_logs_byte_identical"] = a == b
    for p in paths:
        p.unlink()
    res["checks"] = checks
    res["ok"] = all(checks.values())
    return res


# --- main ---------------------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="shorten everything to seconds")
    ap.add_argument("--only", default="sim,rt,det", help="comma list of sim, rt, det")
    ap.add_argument("--sim-seconds", type=float, default=None, help="simulated time (3600)")
    ap.add_argument("--chunk-seconds", type=float, default=None, help="per chunk (10; quick 5)")
    ap.add_argument("--rt-seconds", type=float, default=None, help="uvms-rt wall time (600)")
    ap.add_argument("--rate-hz", type=float, default=1000.0)
    ap.add_argument("--det-seconds", type=float, default=None, help="determinism runs (60)")
    ap.add_argument("--json", type=Path, default=None, help="write the figures here")
    a = ap.parse_args(argv)
    sim_s = a.sim_seconds or (65.0 if a.quick else 3600.0)
    rt_s = a.rt_seconds or (3.0 if a.quick else 600.0)
    det_s = a.det_seconds or (2.0 if a.quick else 60.0)
    only = {s.strip() for s in a.only.split(",")}
    exe = find_uvms_rt()
    out: dict[str, Any] = {"uvms_rt": exe}
    with tempfile.TemporaryDirectory(prefix="uvms_soak_") as tmp:
        work = Path(tmp)
        if "sim" in only:
            chunk = a.chunk_seconds or (5.0 if a.quick else 10.0)
            out["sim"] = soak_sim(sim_s, min(chunk, sim_s))
            print("sim:", json.dumps(out["sim"], indent=1), flush=True)
        if "rt" in only:
            if exe is None:
                out["rt"] = {"ok": False, "note": "uvms-rt not found"}
            else:
                out["rt"] = soak_rt(exe, rt_s, a.rate_hz, work)
            print("rt:", json.dumps(out["rt"], indent=1), flush=True)
        if "det" in only:
            out["det"] = determinism(exe, det_s, work)
            print("det:", json.dumps(out["det"], indent=1), flush=True)
    ok = all(v.get("ok", False) for k, v in out.items() if k in ("sim", "rt", "det"))
    out["ok"] = ok
    if a.json is not None:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(out, indent=1) + "\n")
    print("soak:", "all checks passed" if ok else "CHECKS FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
