"""Timing of the fixed-rate executable uvms-rt: the loop's own compute time against the hot
benchmark, with and without waking early (--spin-us) and warming the controller (--warm), at
1 and 10 kHz; the allocation to the thrusters inside the loop (thruster scenarios: its time
and iterations); the highest rate sustained with no overruns, the UDP round-trip cost against
`uvms plant-server`, and the lockstep wall time of the case study.

    python bench/rt_jitter.py [--uvms-rt PATH] [--duration 5] [--rates 1000 10000] [--rt try]
                              [--spin-us 1000=200 10000=30] [--hot-ns NS | --bench-controller EXE]
                              [--loop-only | --allocation-only] [--json out.json]

The in-loop controller time (uvms-rt's `controller_compute_ns`: trajectory, IK, control law,
saturation, timed inside the real-time cycle) is compared with the hot median of the same
IK + control step from `uvms_bench_controller` (kernel `uvms_control_ik_step`, case study),
measured in this run just before the loops (`--hot-ns` gives it instead). The goal: at 10 kHz,
controller p99 ≤ 5 % of the period. Prints Markdown tables (times in microseconds); run.py's
`rt` section uses the same functions.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
BENCH_CONTROLLER = ROOT / "build" / "bench" / "bench" / "uvms_bench_controller"
HOT_KERNEL = "uvms_control_ik_step"  # InverseKinematics::step + AdaptiveController::step
GOAL_RATE_HZ = 10000.0
GOAL_P99_FRACTION = 0.05  # controller p99 ≤ 5 % of the period at 10 kHz
# spin window per rate [µs] (measured on the benchmark machine, bench/README.md): long enough to
# hide the usual wake-up latency of an idle virtual CPU, short against the period
DEFAULT_SPIN_US = {1000.0: 200.0, 10000.0: 30.0}


def run(exe: str, *args: str) -> dict[str, Any]:
    p = subprocess.run([exe, *args, "--json"], capture_output=True, text=True, check=False)
    if p.returncode != 0:
        raise SystemExit(f"uvms-rt {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    out: dict[str, Any] = json.loads(p.stdout)
    return out


def cpu_model() -> str:
    """The model name of /proc/cpuinfo (what the figures were measured on)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def us(x: float) -> str:
    return f"{x / 1000.0:.1f}"


def hot_median_ns(bench_controller: str | Path) -> float:
    """The hot median of the IK + control step on the case study, from uvms_bench_controller
    (3 runs of 21 samples of 0.5 ms; every model, as in the controller section)."""
    with tempfile.TemporaryDirectory(prefix="uvms_rt_hot_") as d:
        out = Path(d) / "controller.json"
        cmd = [str(bench_controller), "--runs", "3", "--samples", "21", "--sim-time", "1"]
        cmd += ["--json", str(out)]
        print("+ " + " ".join(cmd), file=sys.stderr)
        p = subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr[-300:]!r}")
        raw = json.loads(out.read_text())
    return float(raw["kernels"][HOT_KERNEL]["paper"]["median_ns"])


def spin_for(rate_hz: float, spins: dict[float, float]) -> float:
    if rate_hz in spins:
        return spins[rate_hz]
    return min(0.2 * 1e6 / rate_hz, 200.0)  # other rates: a fifth of the period, at most 200 µs


def variants(rate_hz: float, spins: dict[float, float]) -> list[tuple[str, list[str]]]:
    """(label, extra uvms-rt arguments): sleeping until the deadline, waking early and spinning,
    and spinning with the warm-up in the window."""
    s = f"{spin_for(rate_hz, spins):g}"
    return [
        ("sleep", []),
        (f"--spin-us {s}", ["--spin-us", s]),
        (f"--spin-us {s} --warm", ["--spin-us", s, "--warm"]),
    ]


def loop_rows(
    exe: str,
    rates: list[float],
    duration: float,
    rt_policy: str,
    hot_ns: float | None,
    spins: dict[float, float],
) -> list[dict[str, Any]]:
    """One uvms-rt run per rate and variant (in-process plant); the figures of each, its ratios
    to the hot median and the goal's verdict (10 kHz only)."""
    rows = []
    for rate in rates:
        for label, extra in variants(rate, spins):
            args = ["--rate-hz", f"{rate:g}", "--duration", f"{duration:g}", "--rt", rt_policy]
            s = run(exe, *args, *extra)
            ctl = s["controller_compute_ns"]
            period_ns = 1e9 / rate
            row: dict[str, Any] = {
                "rate_hz": rate,
                "options": label,
                "args": args + extra,
                "cycles": s["cycles"],
                "overruns": s["overruns"],
                "wakeup_latency_ns": s["wakeup_latency_ns"],
                "sleep_latency_ns": s["sleep_latency_ns"],
                "controller_compute_ns": ctl,
                "plant_compute_ns": s["plant_compute_ns"],
                "period_ns": s["period_ns"],
                "rt": s["rt"],
                "controller_p99_over_period": ctl["p99"] / period_ns,
                "controller_p50_over_hot": ctl["p50"] / hot_ns if hot_ns else None,
                "controller_p99_over_hot": ctl["p99"] / hot_ns if hot_ns else None,
            }
            if rate == GOAL_RATE_HZ:
                row["goal"] = "met" if ctl["p99"] <= GOAL_P99_FRACTION * period_ns else "missed"
            rows.append(row)
            print(f"rt: {rate:g} Hz, {label}: done", file=sys.stderr)
    return rows


#: The thruster scenarios of the allocation rows: the case study with eight thrusters (a test
#: layout, bench/README.md), with ample limits (the pseudo-inverse mostly) and saturated (the
#: active set iterates in every cycle of the first seconds).
ALLOCATION_SCENARIOS = {
    "thrusters": ROOT / "scenarios" / "faults" / "thrusters.yaml",
    "thrusters_saturated": ROOT / "scenarios" / "faults" / "thrusters_saturated.yaml",
}


def allocation_rows(
    exe: str,
    rates: list[float],
    duration: float,
    rt_policy: str,
    scenarios: dict[str, Path] | None = None,
) -> list[dict[str, Any]]:
    """One uvms-rt run per thruster scenario and rate (in-process plant, sleeping until the
    deadline): the allocator's in-loop time and iterations (the summary's "allocation": h0 to
    the thrusters every cycle, timed inside the controller's time) and their ratios to the
    controller's time and to the period."""
    rows = []
    for name, path in (scenarios or ALLOCATION_SCENARIOS).items():
        for rate in rates:
            args = ["--scenario", str(path), "--rate-hz", f"{rate:g}"]
            args += ["--duration", f"{duration:g}", "--rt", rt_policy]
            s = run(exe, *args)
            a = s["allocation"]
            if a is None:
                raise SystemExit(f"uvms-rt {' '.join(args)}: no allocation in the summary")
            ctl, comp = s["controller_compute_ns"], a["compute_ns"]
            rows.append(
                {
                    "scenario": name,
                    "rate_hz": rate,
                    "args": args,
                    "cycles": s["cycles"],
                    "overruns": s["overruns"],
                    "thrusters": a["thrusters"],
                    "allocation_compute_ns": comp,
                    "allocation_iterations": a["iterations"],
                    "limited_cycles": a["limited_cycles"],
                    "not_converged": a["not_converged"],
                    "controller_compute_ns": ctl,
                    "allocation_p50_over_controller_p50": comp["p50"] / ctl["p50"]
                    if ctl["p50"]
                    else None,
                    "allocation_p99_over_period": comp["p99"] / (1e9 / rate),
                }
            )
            print(f"rt: allocation, {name}, {rate:g} Hz: done", file=sys.stderr)
    return rows


def render_allocation_rows(rows: list[dict[str, Any]]) -> list[str]:
    out = [
        "| scenario | rate | cycles | limited cycles | iterations p50 / p99 / max "
        "| allocation p50 / p99 [µs] | controller p50 / p99 [µs] | alloc p50 / controller p50 "
        "| alloc p99 / period |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        a, it, c = (
            r["allocation_compute_ns"],
            r["allocation_iterations"],
            r["controller_compute_ns"],
        )
        out.append(
            f"| `{r['scenario']}` | {r['rate_hz'] / 1000:g} kHz | {r['cycles']} "
            f"| {r['limited_cycles']} | {it['p50']:g} / {it['p99']:g} / {it['max']:g} "
            f"| {us(a['p50'])} / {us(a['p99'])} | {us(c['p50'])} / {us(c['p99'])} "
            f"| {ratio(r['allocation_p50_over_controller_p50'])} "
            f"| {100 * r['allocation_p99_over_period']:.2f} % |"
        )
    return out


def ratio(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.2f}"


def render_loop_rows(
    rows: list[dict[str, Any]], hot_ns: float | None, cpu: str | None = None
) -> list[str]:
    hot = f"{hot_ns / 1000:.2f} µs" if hot_ns else "not measured"
    out = [
        f"In-loop controller time on {cpu or cpu_model()} against the hot IK + control step "
        f"({HOT_KERNEL}, case study, median of the same run: **{hot}**); goal at 10 kHz: "
        "controller p99 ≤ 5 % of the period "
        "(5 µs). Times in µs; wake-up = cycle start − deadline, sleep = how late the kernel ended "
        "the sleep (to the deadline − spin).",
        "",
        "| rate | options | cycles | overruns | wake-up p50 / p99 | sleep p50 / p99 "
        "| controller p50 / p99 | p50 / hot | p99 / hot | p99 / period | goal |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        w, sl, c = r["wakeup_latency_ns"], r["sleep_latency_ns"], r["controller_compute_ns"]
        goal = r.get("goal", "(none at this rate)")
        if goal == "missed":
            goal = "**missed**"
        out.append(
            f"| {r['rate_hz'] / 1000:g} kHz | `{r['options']}` | {r['cycles']} | {r['overruns']} "
            f"| {us(w['p50'])} / {us(w['p99'])} | {us(sl['p50'])} / {us(sl['p99'])} "
            f"| {us(c['p50'])} / {us(c['p99'])} | {ratio(r['controller_p50_over_hot'])} "
            f"| {ratio(r['controller_p99_over_hot'])} "
            f"| {100 * r['controller_p99_over_period']:.1f} % | {goal} |"
        )
    return out


def row(label: str, s: dict[str, Any]) -> str:
    lat, per, ctl, pl = (
        s[k]
        for k in ("wakeup_latency_ns", "period_ns", "controller_compute_ns", "plant_compute_ns")
    )
    return (
        f"| {label} | {s['cycles']} | {s['overruns']} | {us(lat['p50'])} / {us(lat['p99'])}"
        f" / {us(lat['p999'])} / {us(lat['max'])} | {us(per['p50'])} / {us(per['p99'])} / "
        f"{us(per['max'])} | {us(ctl['p50'])} / {us(ctl['p99'])} / {us(ctl['max'])} | "
        f"{us(pl['p50'])} / {us(pl['p99'])} |"
    )


def parse_spins(items: list[str]) -> dict[float, float]:
    spins = dict(DEFAULT_SPIN_US)
    for item in items:
        rate, sep, spin = item.partition("=")
        try:
            spins[float(rate)] = float(spin)
        except ValueError:
            raise SystemExit(f"--spin-us: expected RATE=MICROSECONDS (got {item!r})") from None
        if not sep:
            raise SystemExit(f"--spin-us: expected RATE=MICROSECONDS (got {item!r})")
    return spins


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--uvms-rt", default=shutil.which("uvms-rt"))
    ap.add_argument("--duration", type=float, default=5.0, help="seconds per loop run")
    ap.add_argument("--rates", type=float, nargs="+", default=[1000.0, 10000.0])
    ap.add_argument("--rt", default="try")
    ap.add_argument("--spin-us", nargs="*", default=[], help="RATE=US spin windows per rate")
    ap.add_argument("--hot-ns", type=float, default=None, help="the hot median, not measured")
    ap.add_argument("--bench-controller", default=str(BENCH_CONTROLLER))
    ap.add_argument("--loop-only", action="store_true", help="only the loop table")
    ap.add_argument(
        "--allocation-only", action="store_true", help="only the allocation table (thrusters)"
    )
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    if not a.uvms_rt:
        raise SystemExit("uvms-rt not found (pip install . or --uvms-rt PATH)")
    spins = parse_spins(a.spin_us)
    if a.allocation_only:
        alloc = allocation_rows(a.uvms_rt, a.rates, a.duration, a.rt)
        print("\n".join(render_allocation_rows(alloc)))
        if a.json:
            Path(a.json).write_text(json.dumps({"cpu_model": cpu_model(), "allocation": alloc}))
        return 0
    hot_ns = a.hot_ns
    if hot_ns is None:
        if not Path(a.bench_controller).is_file():
            raise SystemExit(
                f"{a.bench_controller} not built: `python bench/run.py --section controller "
                "--json build/bench.json` builds it (or give --hot-ns)"
            )
        hot_ns = hot_median_ns(a.bench_controller)
    results: dict[str, Any] = {"cpu_model": cpu_model(), "hot_control_ik_step_ns": hot_ns}
    rows = loop_rows(a.uvms_rt, a.rates, a.duration, a.rt, hot_ns, spins)
    results["loop"] = rows
    print("\n".join(render_loop_rows(rows, hot_ns)))
    if not a.loop_only:
        print(
            "\n| run | cycles | overruns | wake-up latency p50/p99/p99.9/max | period p50/p99/max |"
            " controller p50/p99/max | plant p50/p99 |"
        )
        print("|---|---|---|---|---|---|---|")
        # highest rate with no overrun (1 s runs, growing by half)
        best, rate = 0.0, 1000.0
        while rate <= 100000.0:
            s = run(a.uvms_rt, "--rate-hz", str(rate), "--duration", "1", "--rt", a.rt)
            if s["overruns"] != 0:
                break
            best, rate = rate, rate * 1.5
        results["highest_rate_no_overrun_hz"] = best
        # UDP round trip against the Python plant server (1 kHz)
        server = subprocess.Popen(
            [
                *(sys.executable, "-m", "uvms", "plant-server", "--port", "0"),
                *("--idle-timeout", "3", "--max-runs", "1"),
            ],
            stdout=subprocess.PIPE,
            text=True,
        )
        assert server.stdout is not None
        port = int(server.stdout.readline().rsplit(":", 1)[1])
        s = run(
            a.uvms_rt,
            "--plant",
            f"udp://127.0.0.1:{port}",
            "--duration",
            str(min(a.duration, 5)),
            "--rt",
            a.rt,
            "--plant-timeout-ms",
            "0.8",
        )
        server.wait(timeout=10)
        results["udp_1000hz"] = s
        print(row("udp 1 kHz (python plant-server)", s))
        ls = run(a.uvms_rt, "--mode", "lockstep")
        results["lockstep_case_study"] = ls
        print(
            f"\nhighest rate with no overrun in 1 s: {best:g} Hz; lockstep case study "
            f"({ls['cycles']} cycles): {ls['wall_time_s']:.2f} s wall; UDP missing states "
            f"{s['states_missing']}, late {s['states_late']}"
        )
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
