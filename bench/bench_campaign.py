"""Campaign machinery at scale: throughput on 1 and 2 local Dask workers, the overhead of the
campaign over the same cases run directly in one loop, and how time and the driver's memory grow
with the number of cases.

    python bench/bench_campaign.py [--quick] --json FILE

Every case is the paper's case study (scenarios/paper.yaml) with a random buoyancy error, run for
a fixed simulated time; "1-second cases" are run long enough to take about 1 s of wall time each
(calibrated here on one case). The clusters are LocalClusters of worker processes with one thread
each, started before the clock starts (their start-up is reported apart). The driver's memory is
its resident set size, sampled every 20 ms during the run (psutil). Timings on a shared machine
are noisy: the script reports what it saw, and bench/README.md gives the command to re-run.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
PAPER = REPO / "scenarios" / "paper.yaml"


def campaign_text(n: int, duration: float, seed: int = 1) -> str:
    return (
        f"uvms_campaign: 1\nname: bench_{n}x{duration:g}s\nbase: {PAPER}\n"
        f"overrides: {{run.duration: {duration!r}}}\nseed: {seed}\ndraws: {n}\n"
        "parameters:\n"
        "  buoyancy_error: {path: faults.buoyancy_error, dist: uniform, low: -0.02, high: 0.02}\n"
    )


class RssSampler:
    """Peak resident set size of this process while running (sampled every 20 ms)."""

    def __init__(self) -> None:
        import psutil

        self.proc = psutil.Process()
        self.base = self.proc.memory_info().rss
        self.peak = self.base
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.wait(0.02):
            self.peak = max(self.peak, self.proc.memory_info().rss)

    def __enter__(self) -> RssSampler:
        self._t.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._t.join()
        self.peak = max(self.peak, self.proc.memory_info().rss)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few tiny cases (smoke figures)")
    ap.add_argument("--json", type=Path, required=True)
    args = ap.parse_args(argv)

    import uvms.campaign as uc

    tmp = Path(tempfile.mkdtemp(prefix="uvms_bench_campaign_"))
    q = args.quick

    def spec(n: int, duration: float, seed: int = 1) -> Any:
        path = tmp / f"c_{n}_{duration:g}_{seed}.yaml"
        path.write_text(campaign_text(n, duration, seed))
        return uc.load_campaign(path)

    # calibrate the "1-second case": simulated seconds per wall second of one case
    probe = spec(1, 5.0)
    t0 = time.perf_counter()
    uc.run_direct(probe)
    per_sim_s = (time.perf_counter() - t0) / 5.0
    work_duration = 0.2 if q else max(1.0, round(1.0 / per_sim_s))
    n_work = 4 if q else 16
    rounds = 1 if q else 3
    counts = [5, 10, 20] if q else [10, 100, 1000]
    short = 0.05 if q else 0.1
    out: dict[str, Any] = {
        "quick": q,
        "cpus": os.cpu_count(),
        "loadavg_at_start": os.getloadavg(),
        "work_case_duration_sim_s": work_duration,
        "n_work_cases": n_work,
        "short_case_duration_sim_s": short,
    }

    # The direct loop (the reference of the overhead), the campaign on 1 worker and on 2 workers,
    # measured in alternating rounds and reported as medians: on a shared machine a slow spell
    # then hits all three alike instead of one of them (a single pass has given overhead ratios
    # from 0.93 to 1.22 on the same machine). Both clusters are started before the clock starts;
    # each takes an untimed warm-up campaign of one case first (imports, unpickling).
    from distributed import Client, LocalCluster

    work = spec(n_work, work_duration, seed=2)
    clusters: dict[int, Any] = {}
    clients: dict[int, Any] = {}
    try:
        for n_workers in (1, 2):
            t0 = time.perf_counter()
            clusters[n_workers] = LocalCluster(
                n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0"
            )
            clients[n_workers] = Client(clusters[n_workers])
            clients[n_workers].wait_for_workers(n_workers)
            out[f"cluster_start_{n_workers}w_s"] = time.perf_counter() - t0
            clients[n_workers].run(lambda: __import__("uvms.campaign"))
            uc.run_campaign(
                spec(1, short, seed=100 + n_workers),
                tmp / f"warm_{n_workers}",
                client=clients[n_workers],
            )
        walls: dict[str, list[float]] = {"direct": [], "1w": [], "2w": []}
        in_cases_1w: list[float] = []
        for k in range(rounds):
            t0 = time.perf_counter()
            rows = uc.run_direct(work)
            walls["direct"].append(time.perf_counter() - t0)
            assert all(r["status"] == "ok" for r in rows)
            for n_workers in (1, 2):
                res = tmp / f"work_{n_workers}_{k}"
                t0 = time.perf_counter()
                s = uc.run_campaign(work, res, client=clients[n_workers])
                walls[f"{n_workers}w"].append(time.perf_counter() - t0)
                assert s.ran == n_work
                out[f"batch_size_{n_workers}w"] = s.batch_size
                if n_workers == 1:
                    in_cases_1w.append(float(uc.results(res)["wall_time_s"].sum()))
        med = {k: statistics.median(v) for k, v in walls.items()}
        out["rounds"] = rounds
        out["walls_s"] = walls
        out["direct_s"] = med["direct"]
        out["direct_case_s"] = med["direct"] / n_work
        for n_workers in (1, 2):
            out[f"campaign_{n_workers}w_s"] = med[f"{n_workers}w"]
            out[f"throughput_{n_workers}w_cases_per_s"] = n_work / med[f"{n_workers}w"]
        # the machinery's own share on 1 worker, from the same runs: the campaign's wall time
        # over the time its cases spent inside run_case (no second measurement, no drift)
        out["machinery_1w_over_in_case"] = statistics.median(
            w / c for w, c in zip(walls["1w"], in_cases_1w, strict=True)
        )
        out["overhead_campaign_1w_over_direct_rounds"] = [
            w / d for w, d in zip(walls["1w"], walls["direct"], strict=True)
        ]
        client = clients[2]
        scaling = []
        for n in counts:
            sp = spec(n, short, seed=3)
            with RssSampler() as rss:
                t0 = time.perf_counter()
                r = uc.run_campaign(sp, tmp / f"count_{n}", client=client)
                wall_n = time.perf_counter() - t0
            assert r.ran == n
            scaling.append(
                {
                    "cases": n,
                    "wall_s": wall_n,
                    "per_case_s": wall_n / n,
                    "driver_rss_base_mb": rss.base / 2**20,
                    "driver_rss_peak_mb": rss.peak / 2**20,
                    "driver_rss_growth_mb": (rss.peak - rss.base) / 2**20,
                    "batch_size": r.batch_size,
                    "parts": r.parts_written,
                }
            )
        out["count_scaling"] = scaling
    finally:
        for c in list(clients.values()) + list(clusters.values()):
            c.close()
    out["scaling_2w_over_1w"] = out["throughput_2w_cases_per_s"] / out["throughput_1w_cases_per_s"]
    out["overhead_campaign_1w_over_direct"] = out["campaign_1w_s"] / out["direct_s"]
    per_case_2w = 1.0 / out["throughput_2w_cases_per_s"]
    out["cost_10000_cases_this_machine_s"] = 10000 * per_case_2w
    out["per_case_core_s_paper_60s"] = 60.0 * per_sim_s
    out["loadavg_at_end"] = os.getloadavg()
    args.json.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
