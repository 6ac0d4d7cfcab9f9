"""Campaign machinery at scale: throughput on 1 and 2 local Dask workers against the machine's own
ceiling (the same cases in 1 and 2 plain processes), the overhead of the campaign over the same
cases run directly in one loop, what the driver and the workers spend besides the cases, and how
time and the driver's memory grow with the number of cases.

    python bench/bench_campaign.py [--quick] [--force] [--dask-defaults] --json FILE

Every case is the paper's case study (scenarios/paper.yaml) with a random buoyancy error, run for
a fixed simulated time; "1-second cases" are run long enough to take about 1 s of wall time each
(calibrated here on one case). Four ways of running the same cases alternate in short rounds
(the order reversed every other round, so that a slow spell or a drift hits them alike): directly
in one loop in this process (``uvms.campaign.run_direct``), in 2 plain processes (no Dask) that
split them, as a campaign on a LocalCluster of 1 worker and on one of 2 (``local_cluster``, what
``uvms campaign run`` starts; ``--dask-defaults``: Dask's own settings instead). Each ratio is
formed within a round and reported as the median over the rounds with its min and max. The
clusters and the plain processes are started and warmed up before the clock starts.

CPU time is what a loaded machine does not change much: the driver's (its process holds the
scheduler, the nannies and the client), the workers' and the direct loop's are reported too. The
load: the 1-minute load average at the start and at the end (the end counts this benchmark's own
1-2 busy processes), and the CPU the *other* processes used during the rounds (all CPU time of
/proc/stat, steal included, minus this process tree's). A figure measured on a loaded machine
(load average above 1.5 at the start, or others using more than 0.25 of a core during the rounds)
is marked so and ``bench/run.py`` prints it as not measured, unless ``--force``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing as mp
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
PAPER = REPO / "scenarios" / "paper.yaml"

#: Above these the machine is loaded: the figures are recorded but give no verdict.
MAX_LOADAVG = 1.5
MAX_OTHERS_CORES = 0.25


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


def _plain_process(conn: Any) -> None:
    """A plain process (no Dask): load a campaign, then run the cases it is sent with
    ``run_direct`` and answer (wall, CPU) of each run."""
    import uvms.campaign as uc

    spec = None
    while True:
        msg = conn.recv()
        if msg[0] == "load":
            spec = uc.load_campaign(msg[1])
            cases = list(spec.cases())
            conn.send("ok")
        elif msg[0] == "run":
            mine = [cases[i] for i in msg[1]]
            c0, t0 = time.process_time(), time.perf_counter()
            rows = uc.run_direct(spec, mine)
            conn.send((time.perf_counter() - t0, time.process_time() - c0, len(rows)))
        else:
            return


class PlainPool:
    """N plain processes, started once; :meth:`run` splits cases between them and times the
    whole (from the first order sent to the last answer received)."""

    def __init__(self, n: int) -> None:
        ctx = mp.get_context("spawn")
        self.conns, self.procs = [], []
        for _ in range(n):
            a, b = ctx.Pipe()
            p = ctx.Process(target=_plain_process, args=(b,), daemon=True)
            p.start()
            self.conns.append(a)
            self.procs.append(p)

    def load(self, path: Path) -> None:
        for c in self.conns:
            c.send(("load", str(path)))
        assert all(c.recv() == "ok" for c in self.conns)

    def run(self, indices: list[int]) -> tuple[float, float]:
        """(wall, CPU summed over the processes) of running these cases, split evenly."""
        n = len(self.conns)
        t0 = time.perf_counter()
        for k, c in enumerate(self.conns):
            c.send(("run", indices[k::n]))
        answers = [c.recv() for c in self.conns]
        wall = time.perf_counter() - t0
        assert sum(a[2] for a in answers) == len(indices)
        return wall, sum(a[1] for a in answers)

    def close(self) -> None:
        for c, p in zip(self.conns, self.procs, strict=True):
            c.send(("stop",))
            p.join(10)


def _stat_busy_s() -> float:
    """CPU time of the whole machine so far [s]: every field of /proc/stat's cpu line but idle
    and iowait (steal included: time the hypervisor gave to others)."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    user, nice, system, _idle, _iowait, irq, softirq, steal = fields[:8]
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _tree_cpu_s() -> float:
    """CPU time of this process and all its living descendants [s]."""
    import psutil

    me = psutil.Process()
    total = sum(me.cpu_times()[:2])
    for ch in me.children(recursive=True):
        with contextlib.suppress(psutil.Error):  # a process that ended meanwhile
            total += sum(ch.cpu_times()[:2])
    return total


def _stats(values: list[float]) -> dict[str, float]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few tiny cases (smoke figures)")
    ap.add_argument("--force", action="store_true", help="give a verdict even when loaded")
    ap.add_argument(
        "--dask-defaults", action="store_true", help="clusters with Dask's default settings"
    )
    ap.add_argument("--json", type=Path, required=True)
    args = ap.parse_args(argv)

    import dask
    import psutil
    import uvms.campaign as uc
    from distributed import Client

    loadavg_at_start = os.getloadavg()
    tmp = Path(tempfile.mkdtemp(prefix="uvms_bench_campaign_"))
    q = args.quick

    def spec_file(n: int, duration: float, seed: int = 1) -> Path:
        path = tmp / f"c_{n}_{duration:g}_{seed}.yaml"
        path.write_text(campaign_text(n, duration, seed))
        return path

    def spec(n: int, duration: float, seed: int = 1) -> Any:
        return uc.load_campaign(spec_file(n, duration, seed))

    # calibrate the "1-second case": simulated seconds per wall second of one case
    probe = spec(1, 5.0)
    t0 = time.perf_counter()
    uc.run_direct(probe)
    per_sim_s = (time.perf_counter() - t0) / 5.0
    work_duration = 0.2 if q else max(1.0, round(1.0 / per_sim_s))
    n_work = 4 if q else 6
    rounds = 2 if q else 7
    counts = [5, 10, 20] if q else [10, 100, 1000]
    short = 0.05 if q else 0.1
    out: dict[str, Any] = {
        "quick": q,
        "cpus": os.cpu_count(),
        "loadavg_at_start": loadavg_at_start,
        "dask_settings": "Dask defaults" if args.dask_defaults else "uvms.campaign.local_cluster",
        "work_case_duration_sim_s": work_duration,
        "n_work_cases": n_work,
        "short_case_duration_sim_s": short,
    }

    work_path = spec_file(n_work, work_duration, seed=2)
    work = uc.load_campaign(work_path)
    clusters: dict[int, Any] = {}
    clients: dict[int, Any] = {}
    pids: dict[int, list[int]] = {}
    plain = PlainPool(2)
    try:
        plain.load(spec_file(2, short, seed=99))
        plain.run([0, 1])  # warm-up: imports, first run
        plain.load(work_path)
        for n_workers in (1, 2):
            t0 = time.perf_counter()
            clusters[n_workers] = uc.local_cluster(n_workers, lean=not args.dask_defaults)
            with dask.config.set(uc.LOCAL_CLUSTER_CONFIG if not args.dask_defaults else {}):
                clients[n_workers] = Client(clusters[n_workers])
            clients[n_workers].wait_for_workers(n_workers)
            out[f"cluster_start_{n_workers}w_s"] = time.perf_counter() - t0
            pids[n_workers] = list(clients[n_workers].run(os.getpid).values())
            uc.run_campaign(
                spec(1, short, seed=100 + n_workers),
                tmp / f"warm_{n_workers}",
                client=clients[n_workers],
            )
        driver = psutil.Process()

        def campaign(n_workers: int, k: int) -> dict[str, float]:
            res = tmp / f"work_{n_workers}_{k}"
            procs = [psutil.Process(p) for p in pids[n_workers]]
            w0 = sum(sum(p.cpu_times()[:2]) for p in procs)
            d0 = sum(driver.cpu_times()[:2])
            t0 = time.perf_counter()
            s = uc.run_campaign(work, res, client=clients[n_workers])
            wall = time.perf_counter() - t0
            assert s.ran == n_work
            out[f"batch_size_{n_workers}w"] = s.batch_size
            return {
                "wall": wall,
                "driver_cpu": sum(driver.cpu_times()[:2]) - d0,
                "workers_cpu": sum(sum(p.cpu_times()[:2]) for p in procs) - w0,
                "in_cases": float(uc.results(res)["wall_time_s"].sum()),
            }

        def direct(k: int) -> dict[str, float]:
            c0, t0 = time.thread_time(), time.perf_counter()
            rows = uc.run_direct(work)
            wall = time.perf_counter() - t0
            assert all(r["status"] == "ok" for r in rows)
            return {"wall": wall, "cpu": time.thread_time() - c0}

        def plain2(k: int) -> dict[str, float]:
            wall, cpu = plain.run(list(range(n_work)))
            return {"wall": wall, "cpu": cpu}

        ways = {
            "direct": direct,
            "plain_2p": plain2,
            "campaign_1w": lambda k: campaign(1, k),
            "campaign_2w": lambda k: campaign(2, k),
        }
        per_round: list[dict[str, Any]] = []
        busy0, own0, t_rounds = _stat_busy_s(), _tree_cpu_s(), time.perf_counter()
        for k in range(rounds):
            order = list(ways) if k % 2 == 0 else list(reversed(ways))
            b0, o0, r0 = _stat_busy_s(), _tree_cpu_s(), time.perf_counter()
            got = {name: ways[name](k) for name in order}
            others = (_stat_busy_s() - b0) - (_tree_cpu_s() - o0)
            got["others_cores"] = max(0.0, others) / (time.perf_counter() - r0)
            got["order"] = order
            per_round.append(got)
        others_all = (_stat_busy_s() - busy0) - (_tree_cpu_s() - own0)
        out["others_cores_during_rounds"] = max(0.0, others_all) / (time.perf_counter() - t_rounds)

        def each(f: Any) -> list[float]:
            return [f(r) for r in per_round]

        wall = {w: each(lambda r, w=w: r[w]["wall"]) for w in ways}
        scaling = each(lambda r: r["campaign_1w"]["wall"] / r["campaign_2w"]["wall"])
        ceiling = each(lambda r: r["direct"]["wall"] / r["plain_2p"]["wall"])
        overhead = each(lambda r: r["campaign_1w"]["wall"] / r["direct"]["wall"])
        out["rounds"] = rounds
        out["per_round"] = per_round
        out["walls_s"] = wall
        out["direct_s"] = statistics.median(wall["direct"])
        out["direct_case_s"] = out["direct_s"] / n_work
        for n_workers in (1, 2):
            med = statistics.median(wall[f"campaign_{n_workers}w"])
            out[f"campaign_{n_workers}w_s"] = med
            out[f"throughput_{n_workers}w_cases_per_s"] = n_work / med
        out["plain_2p_s"] = statistics.median(wall["plain_2p"])
        # every ratio formed within a round (the four ways of that round saw the same machine)
        out["scaling_2w_over_1w"] = _stats(scaling)
        out["ceiling_2p_over_1p"] = _stats(ceiling)
        out["scaling_fraction_of_ceiling"] = _stats(
            [s / c for s, c in zip(scaling, ceiling, strict=True)]
        )
        out["overhead_campaign_1w_over_direct"] = _stats(overhead)
        # the machinery's own share on 1 worker, from the same runs: the campaign's wall time
        # over the time its cases spent inside run_case (no second measurement, no drift)
        out["machinery_1w_over_in_case"] = _stats(
            each(lambda r: r["campaign_1w"]["wall"] / r["campaign_1w"]["in_cases"])
        )
        # CPU: the driver's (scheduler, nannies, client, this loop) per wall second of the
        # campaign [cores] and per CPU second of the same cases run directly; the workers' CPU
        # over the direct loop's for the same cases (1: nothing besides the cases)
        for n_workers in (1, 2):
            key = f"campaign_{n_workers}w"
            out[f"driver_cores_{n_workers}w"] = _stats(
                each(lambda r, key=key: r[key]["driver_cpu"] / r[key]["wall"])
            )
            out[f"driver_cpu_over_case_cpu_{n_workers}w"] = _stats(
                each(lambda r, key=key: r[key]["driver_cpu"] / r["direct"]["cpu"])
            )
            out[f"workers_cpu_over_direct_cpu_{n_workers}w"] = _stats(
                each(lambda r, key=key: r[key]["workers_cpu"] / r["direct"]["cpu"])
            )
        out["plain_2p_cpu_over_direct_cpu"] = _stats(
            each(lambda r: r["plain_2p"]["cpu"] / r["direct"]["cpu"])
        )
        client = clients[2]
        count_scaling = []
        for n in counts:
            sp = spec(n, short, seed=3)
            with RssSampler() as rss:
                t0 = time.perf_counter()
                r = uc.run_campaign(sp, tmp / f"count_{n}", client=client)
                wall_n = time.perf_counter() - t0
            assert r.ran == n
            count_scaling.append(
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
        out["count_scaling"] = count_scaling
    finally:
        plain.close()
        for c in list(clients.values()) + list(clusters.values()):
            c.close()
        shutil.rmtree(tmp, ignore_errors=True)
    per_case_2w = 1.0 / out["throughput_2w_cases_per_s"]
    out["cost_10000_cases_this_machine_s"] = 10000 * per_case_2w
    out["per_case_core_s_paper_60s"] = 60.0 * per_sim_s
    out["loadavg_at_end"] = os.getloadavg()
    reasons = []
    if loadavg_at_start[0] > MAX_LOADAVG:
        reasons.append(f"load {loadavg_at_start[0]:.2f} at the start")
    if out["others_cores_during_rounds"] > MAX_OTHERS_CORES:
        reasons.append(f"others used {out['others_cores_during_rounds']:.2f} cores in the rounds")
    out["forced"] = args.force
    out["loaded"] = "; ".join(reasons) if reasons and not args.force else None
    args.json.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
