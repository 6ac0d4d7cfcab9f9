"""Build and run the uvms benchmarks; merge their results into one JSON; print a markdown table.

    python bench/run.py [--quick] --json FILE [--markdown FILE] [--section NAME ...]

The work is split into *sections* kept in a registry (``SECTIONS``). A section measures something
and returns a partial result with the documented top-level keys of the JSON file:

    machine   {name: value}                       CPU model, clock, compiler, library versions
    kernels   {kernel: {model: {median_ns, min_ns, max_ns, ...}}}
    ratios    {ratio: {median, min, max, numerator, denominator}}
    sections  {section: {...}}                    method, checks and notes of each section
    <figure>  a number                            scalar figures, e.g. realtime_factor_sim

and renders its part of the markdown report from the merged result. The partial results are
merged key by key into FILE (an existing FILE is updated, so a section can be re-run alone with
``--section``). To add a section (the controller's control_step, a NumPy baseline, the Python
step() overhead, ...): write ``run(ctx) -> dict`` and ``render(result) -> list[str]`` and
decorate ``run`` with ``@section("name", render)``. See bench/README.md.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
BUILD_DIR = REPO / "build" / "bench"
BENCH_EXE = BUILD_DIR / "bench" / "uvms_bench_dynamics"

Result = dict[str, Any]


# --------------------------------------------------------------------------------------------
# Section registry


@dataclass(frozen=True)
class Context:
    """What a section may use: the options and the helpers shared between sections."""

    quick: bool
    force_mujoco_python: bool
    workdir: Path  # a temporary directory for the sections' files
    result: Result  # the merged result so far (earlier sections, or the existing --json FILE)


@dataclass(frozen=True)
class Section:
    name: str
    run: Callable[[Context], Result]
    render: Callable[[Result], list[str]]


SECTIONS: list[Section] = []


def section(
    name: str, render: Callable[[Result], list[str]]
) -> Callable[[Callable[[Context], Result]], Callable[[Context], Result]]:
    """Register ``run`` as the section ``name`` (run in registration order)."""

    def register(run: Callable[[Context], Result]) -> Callable[[Context], Result]:
        SECTIONS.append(Section(name, run, render))
        return run

    return register


def merge(into: Result, part: Result) -> Result:
    """Merge a section's partial result: machine and ratios by key, kernels by kernel and model,
    sections by section, scalar figures replaced."""
    for key, value in part.items():
        if key == "kernels":
            kernels = into.setdefault("kernels", {})
            for kernel, models in value.items():
                kernels.setdefault(kernel, {}).update(models)
        elif key in ("machine", "ratios", "sections"):
            into.setdefault(key, {}).update(value)
        else:
            into[key] = value
    return into


# --------------------------------------------------------------------------------------------
# Formatting helpers (shared by the renderers)


def fmt_us(ns: float | None) -> str:
    """A time in microseconds with three significant digits."""
    if ns is None:
        return "n/a"
    us = ns / 1000.0
    return f"{us:.3g}" if us < 1000 else f"{us:.0f}"


def fmt_cell(stats: dict[str, Any] | None) -> str:
    """'median (min-max)' in µs, or a dash."""
    if not stats or stats.get("median_ns") is None:
        return "n/a"
    return f"{fmt_us(stats['median_ns'])} ({fmt_us(stats['min_ns'])}-{fmt_us(stats['max_ns'])})"


def table(header: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def models_by_size(result: Result) -> list[tuple[int, str]]:
    """(n_links, model) of every model seen in any kernel, by size."""
    seen: dict[str, int] = {}
    for models in result.get("kernels", {}).values():
        for model, stats in models.items():
            if "n_links" in stats:
                seen[model] = stats["n_links"]
    return sorted((n, m) for m, n in seen.items())


def kernel_table(result: Result, columns: list[tuple[str, str]]) -> list[str]:
    """One row per model, one column per (kernel, heading) that has any data."""
    kernels = result.get("kernels", {})
    cols = [(k, h) for k, h in columns if k in kernels]
    rows = []
    for n, model in models_by_size(result):
        label = f"{n} (case study)" if model == "paper" else str(n)
        rows.append([label] + [fmt_cell(kernels[k].get(model)) for k, _ in cols])
    return table(["links n"] + [h for _, h in cols], rows)


# --------------------------------------------------------------------------------------------
# Section "dynamics": bench_dynamics.cpp (uvms, Pinocchio, MuJoCo in one process)


def cmake_build() -> None:
    """Configure (reusing build/bench) and build the benchmark executable in Release."""
    cmd = ["cmake", "-S", str(REPO), "-B", str(BUILD_DIR)]
    if not (BUILD_DIR / "CMakeCache.txt").exists() and shutil.which("ninja"):
        cmd += ["-G", "Ninja"]  # the generator of an existing build dir cannot change
    cmd += [
        "-DUVMS_BUILD_BENCH=ON",
        "-DUVMS_BUILD_TESTS=OFF",
        "-DUVMS_BUILD_APPS=OFF",
        "-DUVMS_BUILD_PYTHON=OFF",
        "-DCMAKE_BUILD_TYPE=Release",
        f"-DPython_EXECUTABLE={sys.executable}",
    ]
    print("+ " + " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=sys.stderr)
    build = ["cmake", "--build", str(BUILD_DIR), "--target", "uvms_bench_dynamics"]
    print("+ " + " ".join(build), file=sys.stderr)
    subprocess.run(build, check=True, stdout=sys.stderr)


FD_COLUMNS = [
    ("uvms_forward_dynamics", "uvms FD wet"),
    ("uvms_forward_dynamics_dry", "uvms FD dry"),
    ("pinocchio_aba", "Pinocchio ABA dry"),
    ("pinocchio_aba_world", "Pinocchio ABA dry (WORLD)"),
    ("mujoco_forward", "MuJoCo mj_forward dry"),
]
STEP_COLUMNS = [
    ("uvms_rk4_step", "uvms RK4 step wet"),
    ("uvms_rk4_step_dry", "uvms RK4 step dry"),
    ("mujoco_step_rk4_fluid", "MuJoCo mj_step RK4 fluid"),
    ("mujoco_step_rk4", "MuJoCo mj_step RK4 dry"),
    ("mujoco_step_rk4_fluid_python", "MuJoCo mj_step RK4 fluid (Python)"),
    ("mujoco_step_rk4_python", "MuJoCo mj_step RK4 dry (Python)"),
]
OTHER_COLUMNS = [
    ("uvms_inverse_dynamics", "uvms ID wet"),
    ("pinocchio_rnea", "Pinocchio RNEA dry"),
    ("uvms_mass_matrix", "uvms mass matrix"),
    ("pinocchio_crba", "Pinocchio CRBA"),
    ("uvms_kinematics_jacobian", "uvms FK + Jacobian"),
    ("mujoco_forward_fluid", "MuJoCo mj_forward fluid"),
]


def render_dynamics(result: Result) -> list[str]:
    out = ["### Dynamics: cost per call, µs, median over runs (min-max of the run medians)", ""]
    out += ["Forward dynamics", "", *kernel_table(result, FD_COLUMNS), ""]
    out += ["One RK4 step (dt = 1 ms)", "", *kernel_table(result, STEP_COLUMNS), ""]
    out += ["Other kernels", "", *kernel_table(result, OTHER_COLUMNS), ""]
    ratios = result.get("ratios", {})
    if ratios:
        rows = [
            [
                f"`{name}`",
                f"{r['median']:.3g}",
                f"{r['min']:.3g}-{r['max']:.3g}",
                f"{r.get('numerator', '')} / {r.get('denominator', '')}",
            ]
            for name, r in ratios.items()
            if r.get("median") is not None
        ]
        out += ["Ratios (per run, then median; min-max over runs)", ""]
        out += [*table(["ratio", "median", "min-max", "definition"], rows), ""]
    if result.get("realtime_factor_sim") is not None:
        out.append(
            f"Real-time factor, 20 s of the case study at 1 kHz (Simulator::step, RK4, zero "
            f"inputs): **{result['realtime_factor_sim']:.0f}** "
            f"(min {result.get('realtime_factor_sim_min', 0):.0f}, "
            f"max {result.get('realtime_factor_sim_max', 0):.0f})"
        )
        if result.get("realtime_factor_from_rk4_median"):
            out.append(
                "(1 ms over the median RK4-step cost would give "
                f"{result['realtime_factor_from_rk4_median']:.0f}: the 20 s loop runs "
                "uninterrupted for a while and pays for every other process on the machine)"
            )
        out.append("")
    return out


@section("dynamics", render_dynamics)
def run_dynamics(ctx: Context) -> Result:
    cmake_build()
    out_json = ctx.workdir / "dynamics.json"
    cmd = [str(BENCH_EXE), "--json", str(out_json)] + (["--quick"] if ctx.quick else [])
    print("+ " + " ".join(cmd), file=sys.stderr)
    rc = subprocess.run(cmd, check=False).returncode
    if rc != 0:
        why = " (the peer models do not match uvms: see above)" if rc == 2 else ""
        raise SystemExit(f"run.py: uvms_bench_dynamics failed with exit code {rc}{why}")
    raw = json.loads(out_json.read_text())
    part: Result = {
        "machine": raw["machine"],
        "kernels": raw["kernels"],
        "ratios": raw["ratios"],
        "sections": {
            "dynamics": {
                "executable": "bench/bench_dynamics.cpp",
                "method": raw["method"],
                "verification": raw["verification"],
            }
        },
    }
    for key, value in raw.items():  # scalar figures (realtime_factor_sim, ...)
        if isinstance(value, (int, float)):
            part[key] = value
    # what the loop would reach on an unshared core: 1 ms over the median RK4-step cost
    rk4 = raw["kernels"].get("uvms_rk4_step", {}).get("paper")
    if rk4 and rk4.get("median_ns"):
        part["realtime_factor_from_rk4_median"] = 1e6 / rk4["median_ns"]
    return part


# --------------------------------------------------------------------------------------------
# Section "mujoco_python": MuJoCo through its Python bindings, only if the C API was not linked


def time_python_kernels(
    kernels: dict[str, Callable[[int], None]], runs: int, samples: int, target_s: float
) -> dict[str, list[float]]:
    """The harness of bench/timing.hpp in Python: calibrated batches, round-robin samples,
    per-run medians (ns per call)."""
    iters: dict[str, int] = {}
    for name, batch in kernels.items():
        batch(1)
        n = 1
        while True:
            t0 = time.perf_counter()
            batch(n)
            t = time.perf_counter() - t0
            if t >= 0.25 * target_s:
                break
            n *= 2
        iters[name] = max(1, round(target_s / (t / n)))
    medians: dict[str, list[float]] = {name: [] for name in kernels}
    names = list(kernels)
    for _ in range(runs):
        per_call: dict[str, list[float]] = {name: [] for name in kernels}
        for s in range(samples):
            for j in range(len(names)):
                name = names[(j + s) % len(names)]
                t0 = time.perf_counter()
                kernels[name](iters[name])
                per_call[name].append((time.perf_counter() - t0) * 1e9 / iters[name])
        for name in kernels:
            medians[name].append(statistics.median(per_call[name]))
    return medians


def render_mujoco_python(result: Result) -> list[str]:
    note = result.get("sections", {}).get("mujoco_python", {}).get("note")
    return [f"> **MuJoCo through Python**: {note}", ""] if note else []


@section("mujoco_python", render_mujoco_python)
def run_mujoco_python(ctx: Context) -> Result:
    c_api = bool(ctx.result.get("machine", {}).get("mujoco_c_api", False))
    if c_api and not ctx.force_mujoco_python:
        return {}  # MuJoCo was timed in C, in the same process as uvms
    try:
        import mujoco
        import numpy as np
    except ImportError:
        print("mujoco_python: the mujoco module is not installed; skipped", file=sys.stderr)
        return {}
    if not BENCH_EXE.exists():
        cmake_build()
    mjcf = ctx.workdir / "mjcf"
    mjcf.mkdir(exist_ok=True)
    cmd = [str(BENCH_EXE), "--mjcf-dir", str(mjcf)] + (["--quick"] if ctx.quick else [])
    subprocess.run(cmd, check=True, stdout=sys.stderr)
    rng = np.random.default_rng(1)
    kernels: dict[str, Callable[[int], None]] = {}
    labels: dict[str, tuple[str, str, int]] = {}
    for path in sorted(mjcf.glob("*.xml")):
        fluid = path.stem.endswith("_fluid")
        model_name = path.stem.removesuffix("_fluid")
        m = mujoco.MjModel.from_xml_path(str(path))
        d = mujoco.MjData(m)
        n_links = m.nv - 6
        qpos0 = np.zeros(m.nq)
        qpos0[3] = 1.0
        pool = []
        for _ in range(16):  # similar states, as in the C++ pool
            qpos = qpos0.copy()
            qpos[7:] = rng.uniform(-1.0, 1.0, n_links)
            pool.append((qpos, rng.uniform(-0.3, 0.3, m.nv)))

        def step_batch(iters: int, m: Any = m, d: Any = d, pool: list[Any] = pool) -> None:
            for k in range(iters):
                qpos, qvel = pool[k % 16]
                d.qpos[:] = qpos
                d.qvel[:] = qvel
                mujoco.mj_step(m, d)

        kernel = "mujoco_step_rk4_fluid_python" if fluid else "mujoco_step_rk4_python"
        key = f"{kernel}@{model_name}"
        kernels[key] = step_batch
        labels[key] = (kernel, model_name, n_links)
    runs, samples = (2, 5) if ctx.quick else (5, 31)
    medians = time_python_kernels(kernels, runs, samples, 2e-4 if ctx.quick else 1e-3)
    part: Result = {"kernels": {}, "ratios": {}}
    for key, per_run in medians.items():
        kernel, model_name, n_links = labels[key]
        part["kernels"].setdefault(kernel, {})[model_name] = {
            "n_links": n_links,
            "median_ns": statistics.median(per_run),
            "min_ns": min(per_run),
            "max_ns": max(per_run),
        }
    uvms_rk4 = ctx.result.get("kernels", {}).get("uvms_rk4_step", {}).get("paper")
    mj = part["kernels"].get("mujoco_step_rk4_fluid_python", {}).get("paper")
    if uvms_rk4 and mj and not c_api:
        r = uvms_rk4["median_ns"] / mj["median_ns"]
        part["ratios"]["rk4_step_vs_mujoco_step"] = {
            "median": r,
            "min": r,
            "max": r,
            "numerator": "uvms_rk4_step@paper",
            "denominator": "mujoco_step_rk4_fluid_python@paper (across processes)",
        }
    note = (
        "the MuJoCo C API was not linked into the benchmark, so MuJoCo was timed through its "
        "Python bindings (per-call Python overhead included; not in the same process as uvms)"
        if not c_api
        else "MuJoCo also timed through its Python bindings (--force-mujoco-python); the C API "
        "figures above are the comparison"
    )
    print(f"NOTE: {note}", file=sys.stderr)
    part["machine"] = {"mujoco_python": mujoco.__version__}
    part["sections"] = {"mujoco_python": {"note": note, "runs": runs, "samples_per_run": samples}}
    return part


# --------------------------------------------------------------------------------------------


def render_machine(result: Result) -> list[str]:
    m = result.get("machine", {})
    keys = ["cpu_model", "cpu_mhz", "logical_cpus", "kernel", "compiler", "cxx_flags"]
    keys += ["eigen", "pinocchio", "mujoco", "mujoco_c_api", "loadavg_at_start"]
    return ["Machine: " + "; ".join(f"{k} {m[k]}" for k in keys if k in m), ""]


def main(argv: list[str] | None = None) -> int:
    names = [s.name for s in SECTIONS]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke mode: few samples and models")
    parser.add_argument("--json", required=True, type=Path, help="results file (merged into)")
    parser.add_argument("--markdown", type=Path, help="also write the markdown report here")
    parser.add_argument(
        "--section", action="append", choices=names, help="run only these (repeatable)"
    )
    parser.add_argument(
        "--force-mujoco-python",
        action="store_true",
        help="time MuJoCo through Python too, even with the C API linked",
    )
    args = parser.parse_args(argv)

    result: Result = json.loads(args.json.read_text()) if args.json.exists() else {}
    chosen = args.section or names
    with tempfile.TemporaryDirectory(prefix="uvms_bench_") as tmp:
        ctx = Context(args.quick, args.force_mujoco_python, Path(tmp), result)
        for sec in SECTIONS:
            if sec.name in chosen:
                print(f"== section {sec.name}", file=sys.stderr)
                merge(result, sec.run(ctx))
    result["generated_utc"] = dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    result["quick"] = args.quick
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2) + "\n")

    lines = ["## uvms benchmarks" + (" (quick: smoke figures only)" if args.quick else ""), ""]
    for sec in SECTIONS:
        lines += sec.render(result)
    lines += render_machine(result)
    report = "\n".join(lines)
    print(report)
    if args.markdown:
        args.markdown.write_text(report + "\n")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(main())
