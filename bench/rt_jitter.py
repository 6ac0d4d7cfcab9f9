"""Timing of the fixed-rate executable uvms-rt (issue 4): wake-up latency, period and compute
percentiles and overruns at given rates, the highest rate sustained with no overruns, the UDP
round-trip cost against `uvms plant-server`, and the lockstep wall time of the case study.

    python bench/rt_jitter.py [--uvms-rt PATH] [--duration 10] [--rates 1000 10000] [--rt try]
                              [--json out.json]

Prints a Markdown table (times in microseconds).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def run(exe: str, *args: str) -> dict[str, Any]:
    p = subprocess.run([exe, *args, "--json"], capture_output=True, text=True, check=False)
    if p.returncode != 0:
        raise SystemExit(f"uvms-rt {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    out: dict[str, Any] = json.loads(p.stdout)
    return out


def us(x: float) -> str:
    return f"{x / 1000.0:.1f}"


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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--uvms-rt", default=shutil.which("uvms-rt"))
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--rates", type=float, nargs="+", default=[1000.0, 10000.0])
    ap.add_argument("--rt", default="try")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    if not a.uvms_rt:
        raise SystemExit("uvms-rt not found (pip install . or --uvms-rt PATH)")
    results: dict[str, Any] = {}
    print(
        "| run | cycles | overruns | wake-up latency p50/p99/p99.9/max | period p50/p99/max |"
        " controller p50/p99/max | plant p50/p99 |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in a.rates:
        s = run(a.uvms_rt, "--rate-hz", str(r), "--duration", str(a.duration), "--rt", a.rt)
        results[f"sim_{int(r)}hz"] = s
        print(row(f"sim {r / 1000:g} kHz, {a.duration:g} s", s))
    # highest rate with no overruns (1 s runs, doubling then bisecting)
    best, lo, hi = 0.0, 1000.0, 100000.0
    rate = lo
    while rate <= hi:
        s = run(a.uvms_rt, "--rate-hz", str(rate), "--duration", "1", "--rt", a.rt)
        if s["overruns"] != 0:
            break
        best, rate = rate, rate * 1.5
    results["highest_rate_no_overrun_hz"] = best
    # UDP round trip against the Python plant server (1 kHz)
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "uvms",
            "plant-server",
            "--port",
            "0",
            "--idle-timeout",
            "3",
            "--max-runs",
            "1",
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
