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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
BUILD_DIR = REPO / "build" / "bench"
BENCH_EXE = BUILD_DIR / "bench" / "uvms_bench_dynamics"
CONTROLLER_EXE = BUILD_DIR / "bench" / "uvms_bench_controller"
ALLOCATION_EXE = BUILD_DIR / "bench" / "uvms_bench_allocation"
NATIVE_FLAGS: list[str] = []  # --native: -march=native for the library and the peers alike
COMPILER_FLAGS: list[str] = []  # --cxx: the C++ compiler of the library and the peers alike


def use_build(native: bool, cxx: str | None) -> None:
    """A separate build directory per choice: --native compiles with -march=native, --cxx with
    another compiler (uvms and the peers' headers alike, so the ratios stay like for like). The
    default (generic x86-64, CMake's default compiler) is what the wheel ships."""
    global BUILD_DIR, BENCH_EXE, CONTROLLER_EXE, ALLOCATION_EXE
    name = "bench" + ("-native" if native else "")
    if cxx:
        if shutil.which(cxx) is None:
            raise SystemExit(f"bench/run.py: --cxx {cxx}: no such compiler on PATH")
        name += "-" + Path(cxx).name
        COMPILER_FLAGS[:] = [f"-DCMAKE_CXX_COMPILER={cxx}"]
    BUILD_DIR = REPO / "build" / name
    BENCH_EXE = BUILD_DIR / "bench" / "uvms_bench_dynamics"
    CONTROLLER_EXE = BUILD_DIR / "bench" / "uvms_bench_controller"
    ALLOCATION_EXE = BUILD_DIR / "bench" / "uvms_bench_allocation"
    NATIVE_FLAGS[:] = ["-DCMAKE_CXX_FLAGS=-march=native"] if native else []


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
    ran: list[str] = field(default_factory=list)  # the sections run so far in this invocation
    force_loaded: bool = False  # a verdict on figures measured on a loaded machine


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


def model_label(model: str, n: int) -> str:
    """A table row's label: the links count, with the named models said."""
    names = {"paper": "case study", "bluerov2_alpha5": "BlueROV2 Heavy + Alpha 5"}
    return f"{n} ({names[model]})" if model in names else str(n)


def kernel_table(result: Result, columns: list[tuple[str, str]]) -> list[str]:
    """One row per model, one column per (kernel, heading) that has any data."""
    kernels = result.get("kernels", {})
    cols = [(k, h) for k, h in columns if k in kernels]
    rows = []
    for n, model in models_by_size(result):
        label = model_label(model, n)
        rows.append([label] + [fmt_cell(kernels[k].get(model)) for k, _ in cols])
    return table(["links n"] + [h for _, h in cols], rows)


# --------------------------------------------------------------------------------------------
# Section "dynamics": bench_dynamics.cpp (uvms, Pinocchio, MuJoCo in one process)


def eigen_config_dir() -> Path | None:
    """Where CMake will find Eigen3Config.cmake: the cmeel-eigen wheel (``pip install
    ".[test]"`` brings it; the root CMakeLists.txt adds its prefix), a CMAKE_PREFIX_PATH entry,
    or the system (Debian's libeigen3-dev). None when there is none of them."""
    import site

    prefixes = [Path(p) / "cmeel.prefix" for p in site.getsitepackages()]
    prefixes += [Path(p) for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes += [Path("/usr"), Path("/usr/local")]
    for prefix in prefixes:
        for sub in ("share/eigen3/cmake", "lib/cmake/eigen3", "share/cmake/eigen3"):
            if (prefix / sub / "Eigen3Config.cmake").is_file():
                return prefix / sub
    return None


def cmake_build(target: str = "uvms_bench_dynamics", apps: bool = False, both: bool = True) -> None:
    """Configure (reusing build/bench) and build the benchmark executables (only ``target`` when
    not ``both``), and ``target``, in Release (with ``apps``, also configure the uvms-rt
    executable, for the rt section)."""
    if eigen_config_dir() is None:
        raise SystemExit(
            "bench/run.py: Eigen 3.4 not found; install it with `pip install cmeel-eigen` "
            '(part of `pip install ".[test]"`) or `apt-get install libeigen3-dev`'
        )
    cmd = ["cmake", "-S", str(REPO), "-B", str(BUILD_DIR)]
    if not (BUILD_DIR / "CMakeCache.txt").exists() and shutil.which("ninja"):
        cmd += ["-G", "Ninja"]  # the generator of an existing build dir cannot change
    cmd += [
        "-DUVMS_BUILD_BENCH=ON",
        "-DUVMS_BUILD_TESTS=OFF",
        f"-DUVMS_BUILD_APPS={'ON' if apps else 'OFF'}",
        "-DUVMS_BUILD_PYTHON=OFF",
        "-DCMAKE_BUILD_TYPE=Release",
        f"-DPython_EXECUTABLE={sys.executable}",
        *NATIVE_FLAGS,
        *COMPILER_FLAGS,
    ]
    print("+ " + " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=sys.stderr)
    # both benchmark executables in one build (one translation unit each, compiled in
    # parallel; a no-op once built), plus the requested target
    targets = sorted({"uvms_bench_dynamics", "uvms_bench_controller", target} if both else {target})
    build = ["cmake", "--build", str(BUILD_DIR), "--parallel", "--target", *targets]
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


# ratios rendered by the controller and python sections (not in the dynamics ratio table)
OTHER_SECTION_RATIOS: set[str] = set()


def render_dynamics(result: Result) -> list[str]:
    if "dynamics" not in result.get("sections", {}):
        return []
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
            if r.get("median") is not None and name not in OTHER_SECTION_RATIOS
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
# Section "controller": bench_controller.cpp (control step, IK, closed loop, Pinocchio RNEA and
# the joint-space law on CRBA + RNEA, the FMA-peak probe, the whole case study; one process)

CONTROLLER_RATIOS = [
    "control_step_vs_pinocchio_rnea",
    "control_ik_step_vs_pinocchio_rnea",
    "control_compute_vs_pinocchio_rnea",
    "control_step_scaling_64_over_8",
    "control_ik_step_scaling_64_over_8",
    "pinocchio_rnea_scaling_64_over_8",
    "joint_space_law_scaling_64_over_8",
    "modular_vs_joint_space_law_n8",
    "modular_vs_joint_space_law_n64",
    "modular_vs_joint_space_law_nosolve_n8",
    "modular_vs_joint_space_law_nosolve_n64",
    "control_step_vs_flop_bound",
    "control_step_vs_flop_bound_muladd",
    "closed_loop_step_over_control_ik_step",
    "control_step_vs_pinocchio_rnea_bluerov2_alpha5",
    "control_ik_step_vs_pinocchio_rnea_bluerov2_alpha5",
]
PYTHON_RATIOS = ["numpy_over_cpp_control_step", "numpy_over_bindings_control_step"]
FLOP_RATIOS = ["control_step_vs_counted_flop_bound"]
OTHER_SECTION_RATIOS.update(CONTROLLER_RATIOS + PYTHON_RATIOS + FLOP_RATIOS)


def ratio_table(result: Result, names: list[str]) -> list[str]:
    ratios = result.get("ratios", {})
    rows = [
        [
            f"`{name}`",
            f"{ratios[name]['median']:.3g}",
            f"{ratios[name]['min']:.3g}-{ratios[name]['max']:.3g}",
            f"{ratios[name].get('numerator', '')} / {ratios[name].get('denominator', '')}",
        ]
        for name in names
        if name in ratios and ratios[name].get("median") is not None
    ]
    return table(["ratio", "median", "min-max", "definition"], rows) if rows else []


def fmt_ratio(r: dict[str, Any] | None) -> str:
    if not r or r.get("median") is None:
        return "n/a"
    return f"{r['median']:.3g} ({r['min']:.3g}-{r['max']:.3g})"


def median_of(result: Result, kernel: str, model: str) -> float | None:
    stats = result.get("kernels", {}).get(kernel, {}).get(model)
    return stats.get("median_ns") if stats else None


def render_controller(result: Result) -> list[str]:
    sec = result.get("sections", {}).get("controller")
    if not sec:
        return []
    kernels = result.get("kernels", {})
    by_model = sec.get("by_model", {})
    models = sorted(by_model.items(), key=lambda kv: kv[1]["n_links"])

    def label(model: str, n: int) -> str:
        return model_label(model, n)

    def cell(kernel: str, model: str) -> str:
        return fmt_cell(kernels.get(kernel, {}).get(model))

    out = ["### Controller: cost per call, µs, median over runs (min-max of the run medians)", ""]
    out += [
        "Control step (Eqs. (10)-(18), paper configuration) and inverse kinematics next to "
        "Pinocchio's RNEA on the same (dry) model, same run",
        "",
    ]
    rows = [
        [
            label(model, bm["n_links"]),
            cell("uvms_control_step", model),
            cell("uvms_control_compute", model),
            cell("uvms_inverse_kinematics_step", model),
            cell("uvms_control_ik_step", model),
            cell("pinocchio_rnea_ctrl", model),
            fmt_ratio(bm.get("control_step_vs_pinocchio_rnea")),
            fmt_ratio(bm.get("control_ik_step_vs_pinocchio_rnea")),
        ]
        for model, bm in models
    ]
    header = ["links n", "control step", "control compute (no update law)", "IK step"]
    header += ["IK + control step", "Pinocchio RNEA", "step / RNEA", "IK + step / RNEA"]
    out += [*table(header, rows), ""]

    out += [
        "Modular law against the joint-space law τ = M(q)(ζ̇_d + K_d ė + K_p e) + b(q, ζ) on "
        "Pinocchio's CRBA + RNEA (with the LLT of the (6+n)² mass matrix and one solve, and "
        "without)",
        "",
    ]
    rows = [
        [
            label(model, bm["n_links"]),
            cell("uvms_control_step", model),
            cell("pinocchio_joint_space_law", model),
            cell("pinocchio_joint_space_law_nosolve", model),
            fmt_ratio(bm.get("modular_vs_joint_space_law")),
            fmt_ratio(bm.get("modular_vs_joint_space_law_nosolve")),
        ]
        for model, bm in models
    ]
    header = ["links n", "modular control step", "joint-space law (LLT)", "joint-space law"]
    header += ["modular / law (LLT)", "modular / law"]
    out += [*table(header, rows), ""]

    flops = sec.get("flops", {})
    peak = result.get("peak_gflops")
    if flops and peak:
        out += [
            f"Flops of the control step (analysis, bench/README.md): "
            f"**{flops.get('control_step_formula')}** (n links); scalar FMA peak measured in "
            f"the same run: **{peak:.2f} Gflop/s** (mul+add probe "
            f"{result.get('muladd_peak_gflops', float('nan')):.2f})",
            "",
        ]
        rows = []
        for model, bm in models:
            t = median_of(result, "uvms_control_step", model)
            bound_ns = bm["control_step_flops"] / peak
            rows.append(
                [
                    label(model, bm["n_links"]),
                    str(bm["control_step_flops"]),
                    fmt_us(bound_ns),
                    fmt_us(t),
                    fmt_ratio(bm.get("control_step_vs_flop_bound")),
                ]
            )
        header = ["links n", "flops", "bound at peak", "measured", "measured / bound"]
        out += [*table(header, rows), ""]

    rows = [
        [
            "ClosedLoop::step (trajectory + IK + control + RK4)",
            cell("uvms_closed_loop_step", "paper"),
        ],
        ["Simulator::step (RK4)", cell("uvms_simulator_step", "paper")],
    ]
    out += ["Case study (n = 6)", "", *table(["kernel", "µs"], rows), ""]
    if result.get("case_study_wall_s") is not None:
        out.append(
            f"The whole case study in C++ ({result.get('case_study_sim_s', float('nan')):.0f} s "
            f"at 1 kHz, ClosedLoop::run with its log): **{result['case_study_wall_s']:.2f} s** "
            f"wall (min {result.get('case_study_wall_s_min', 0):.2f}, max "
            f"{result.get('case_study_wall_s_max', 0):.2f}), "
            f"**{result.get('realtime_factor_case_study_cpp', 0):.0f}× real time** (1 ms over the "
            f"median ClosedLoop::step would give "
            f"{result.get('realtime_factor_from_closed_loop_step_median') or float('nan'):.0f}×)"
        )
        out.append("")
    out += ["Ratios (per run, then median; min-max over runs)", ""]
    out += [*ratio_table(result, CONTROLLER_RATIOS), ""]
    return out


@section("controller", render_controller)
def run_controller(ctx: Context) -> Result:
    cmake_build("uvms_bench_controller")
    out_json = ctx.workdir / "controller.json"
    cmd = [str(CONTROLLER_EXE), "--json", str(out_json)] + (["--quick"] if ctx.quick else [])
    print("+ " + " ".join(cmd), file=sys.stderr)
    rc = subprocess.run(cmd, check=False).returncode
    if rc != 0:
        why = " (a start-up check failed: see above)" if rc == 2 else ""
        raise SystemExit(f"run.py: uvms_bench_controller failed with exit code {rc}{why}")
    raw = json.loads(out_json.read_text())
    known = ctx.result.get("machine", {})
    machine = {k: v for k, v in raw["machine"].items() if k not in known}
    machine["cpu_has_fma"] = raw["machine"].get("cpu_has_fma")
    part: Result = {
        "machine": machine,
        "kernels": raw["kernels"],
        "ratios": raw["ratios"],
        "sections": {
            "controller": {
                "executable": "bench/bench_controller.cpp",
                "method": raw["method"],
                "machine": raw["machine"],
                "verification": raw["verification"],
                "by_model": raw["by_model"],
                "flops": raw["flops"],
            }
        },
    }
    for key, value in raw.items():  # scalar figures (peak_gflops, case_study_wall_s, ...)
        if isinstance(value, (int, float)):
            part[key] = value
    # what the whole case study would reach on an unshared core: 1 ms over the median cost of
    # one closed-loop period (the long run pays for every other process on the machine)
    step = raw["kernels"].get("uvms_closed_loop_step", {}).get("paper")
    if step and step.get("median_ns"):
        part["realtime_factor_from_closed_loop_step_median"] = 1e6 / step["median_ns"]
    return part


# --------------------------------------------------------------------------------------------
# Section "flops": every kernel's floating-point operations, counted by the flopgrind Valgrind
# tool (bench/flopcount/), and the fraction of the scalar FMA peak each achieves in this run

FLOP_KERNELS = [  # (kernel, label) in the order of the table
    ("uvms_control_step", "uvms control step (Eqs. (10)-(18))"),
    ("uvms_control_compute", "uvms control compute (no update law)"),
    ("uvms_inverse_kinematics_step", "uvms IK step"),
    ("uvms_control_ik_step", "uvms IK + control step"),
    ("uvms_forward_dynamics", "uvms FD wet"),
    ("uvms_forward_dynamics_dry", "uvms FD dry"),
    ("uvms_inverse_dynamics", "uvms ID wet"),
    ("uvms_mass_matrix", "uvms mass matrix"),
    ("uvms_rk4_step", "uvms RK4 step wet"),
    ("uvms_rk4_step_dry", "uvms RK4 step dry"),
    ("uvms_kinematics_jacobian", "uvms FK + Jacobian"),
    ("uvms_closed_loop_step", "uvms ClosedLoop::step"),
    ("uvms_simulator_step", "uvms Simulator::step"),
    ("pinocchio_rnea_ctrl", "Pinocchio RNEA dry"),
    ("pinocchio_aba", "Pinocchio ABA dry"),
    ("pinocchio_crba", "Pinocchio CRBA"),
    ("pinocchio_joint_space_law", "Pinocchio joint-space law (LLT)"),
    ("mujoco_step_rk4_fluid", "MuJoCo mj_step RK4 fluid"),
    ("mujoco_step_rk4", "MuJoCo mj_step RK4 dry"),
]
# the linear fit a n + b over the chain lengths, for these
FLOP_SCALING_KERNELS = [
    "uvms_control_step",
    "uvms_inverse_kinematics_step",
    "uvms_forward_dynamics",
    "uvms_inverse_dynamics",
    "uvms_rk4_step",
    "pinocchio_rnea_ctrl",
    "pinocchio_aba",
]


def linear_fit(points: list[tuple[int, float]]) -> tuple[float, float]:
    """Least-squares a, b of flops = a n + b."""
    ns = [n for n, _ in points]
    fs = [f for _, f in points]
    mn, mf = statistics.fmean(ns), statistics.fmean(fs)
    sxx = sum((n - mn) ** 2 for n in ns)
    a = sum((n - mn) * (f - mf) for n, f in points) / sxx if sxx else 0.0
    return a, mf - a * mn


def render_flops(result: Result) -> list[str]:
    sec = result.get("sections", {}).get("flops")
    if not sec:
        return []
    if sec.get("skipped"):
        return [f"> **Flop counts skipped**: {sec['skipped']}", ""]
    counts = result.get("flop_counts", {})
    peak = result.get("peak_gflops")
    out = [
        "### Flops per call, counted (flopgrind, bench/flopcount/), case-study model",
        "",
        f"{sec['method']}",
        "",
        f"Scalar FMA peak in the same run: **{peak:.2f} Gflop/s**." if peak else "",
        "",
    ]
    rows = []
    for kernel, label in FLOP_KERNELS:
        c = counts.get(kernel, {}).get("paper")
        if not c:
            continue
        frac = c.get("fraction_of_peak")
        rows.append(
            [
                label,
                f"{c['flops']:.0f}",
                f"{c['div'] + c['sqrt']:.0f}",
                f"{c['libm_flops']:.0f}",
                fmt_us(c.get("median_ns")),
                f"{c['gflops']:.2f}" if c.get("gflops") else "-",
                f"{100 * frac:.0f} %" if frac else "-",
            ]
        )
    header = ["kernel", "flops", "of which div + sqrt", "libm (sin/cos)", "µs"]
    header += ["Gflop/s", "of the FMA peak"]
    out += [*table(header, rows), ""]
    fits = sec.get("scaling", {})
    if fits:
        rows = [[f"`{k}`", f"{v['per_link']:.0f} n + {v['constant']:.0f}"] for k, v in fits.items()]
        out += ["Flops against chain length (least squares over the models)", ""]
        out += [*table(["kernel", "flops(n)"], rows), ""]
    chk = sec.get("checks", {})
    if chk:
        out += [
            f"Checks: the tool counts the peak probe as {chk['probe_counted']:.1f} flops per call "
            f"(written: {chk['probe_written']:.0f}); the control step's count by analysis "
            f"(bench/bench_controller.cpp) is {chk['control_step_analysis']} flops, the tool "
            f"counts {chk['control_step_counted']:.0f} "
            f"({100 * (chk['control_step_counted'] / chk['control_step_analysis'] - 1):+.1f} %)",
            "",
        ]
    out += [*ratio_table(result, FLOP_RATIOS), ""]
    return out


@section("flops", render_flops)
def run_flops(ctx: Context) -> Result:
    sys.path.insert(0, str(REPO / "bench" / "flopcount"))
    import flopgrind  # bench/flopcount is not a package: imported from its directory

    cmake_build()
    try:
        lib_dir = flopgrind.build_tool(BUILD_DIR)
    except flopgrind.Unavailable as e:
        note = str(e)
        print(f"NOTE: flops section skipped: {note}", file=sys.stderr)
        return {"sections": {"flops": {"skipped": note}}}
    # a multiple of the benchmarks' state pool (16), so every state counts alike
    iterations = 16 if ctx.quick else 64
    extra = ["--quick"] if ctx.quick else []
    raw: dict[str, Any] = {}
    for exe in (BENCH_EXE, CONTROLLER_EXE):
        raw.update(flopgrind.count(lib_dir, exe, iterations, extra))

    peak = ctx.result.get("peak_gflops")
    kernels = ctx.result.get("kernels", {})
    flop_counts: dict[str, dict[str, Any]] = {}
    for label, sets in raw.items():
        kernel, model = label.split("@", 1)
        prog, libm = sets.get("program", {}), sets.get("libm", {})
        entry: dict[str, Any] = {k: prog.get(k, 0.0) for k in ("flops", "add", "mul", "div")}
        entry.update({k: prog.get(k, 0.0) for k in ("sqrt", "fma", "minmax")})
        entry["libm_flops"] = libm.get("flops", 0.0)
        t = kernels.get(kernel, {}).get(model, {}).get("median_ns")
        if t:
            entry["median_ns"] = t
            entry["gflops"] = entry["flops"] / t
            if peak:
                entry["fraction_of_peak"] = entry["flops"] / t / peak
        flop_counts.setdefault(kernel, {})[model] = entry

    # the tool's self-check: the probes execute exactly the flops they are written with (+ the
    # 12-accumulator sum once per batch)
    analysis = ctx.result.get("sections", {}).get("controller", {}).get("flops", {})
    written = analysis.get("probe_flops_per_call")
    checks: dict[str, Any] = {}
    probe = flop_counts.get("muladd_probe", {}).get("machine")
    if written and probe:
        checks = {"probe_written": written, "probe_counted": probe["flops"]}
        if abs(probe["flops"] - written) > 1.0:
            raise SystemExit(
                f"run.py: flopgrind counts {probe['flops']} flops per probe call, the probe is "
                f"written with {written}: the tool is miscounting"
            )
    step = flop_counts.get("uvms_control_step", {}).get("paper")
    by_model = ctx.result.get("sections", {}).get("controller", {}).get("by_model", {})
    if step and "paper" in by_model:
        checks["control_step_counted"] = step["flops"]
        checks["control_step_analysis"] = by_model["paper"]["control_step_flops"]

    n_of = {m: v["n_links"] for m, v in by_model.items()}
    scaling = {}
    for kernel in FLOP_SCALING_KERNELS:
        pts = [(n_of[m], c["flops"]) for m, c in flop_counts.get(kernel, {}).items() if m in n_of]
        if len(pts) >= 2:
            a, b = linear_fit(pts)
            scaling[kernel] = {"per_link": a, "constant": b, "points": sorted(pts)}
    ratios: Result = {}
    if step and peak and step.get("median_ns"):
        t = kernels["uvms_control_step"]["paper"]
        bound = step["flops"] / peak
        ratios["control_step_vs_counted_flop_bound"] = {
            "median": t["median_ns"] / bound,
            "min": t["min_ns"] / bound,
            "max": t["max_ns"] / bound,
            "numerator": "uvms_control_step@paper",
            "denominator": "flopgrind count of uvms_control_step@paper / fma_probe peak",
        }
    method = (
        "Counted by flopgrind (bench/flopcount/flopgrind.c): every add, sub, mul, div, sqrt and "
        "min/max the kernel executes, SIMD lanes counted one by one, an FMA as 2 flops; "
        "min/max, comparisons, negations and conversions are not flops. "
        f"{iterations} calls per kernel over the benchmarks' 16-state pool, after one warm-up "
        "call; the count includes the harness's one accumulation add per call. Code in libm "
        "(sin, cos) is counted apart. Fractions of the peak use the median times of the "
        "dynamics and controller sections of the same run."
    )
    return {
        "flop_counts": flop_counts,
        "ratios": ratios,
        "sections": {
            "flops": {
                "method": method,
                "iterations": iterations,
                "checks": checks,
                "scaling": scaling,
            }
        },
    }


# --------------------------------------------------------------------------------------------
# Section "python": bench_python.py (NumPy baseline, the bindings' per-call cost, the case study
# from Python), in its own process; the ratios against the C++ figures are formed here


def render_python(result: Result) -> list[str]:
    sec = result.get("sections", {}).get("python")
    if not sec:
        return []
    if sec.get("skipped"):
        return [f"> **Python section skipped**: {sec['skipped']}", ""]
    kernels = result.get("kernels", {})

    def cell(kernel: str) -> str:
        return fmt_cell(kernels.get(kernel, {}).get("paper"))

    out = ["### Python (case study, n = 6): cost per call, µs", ""]
    rows = [
        [
            "NumPy control step (Eqs. (10)-(18), this repo's NumPy baseline)",
            cell("numpy_control_step"),
            cell("uvms_control_step"),
        ],
        [
            "AdaptiveController.step(x, d, dt)",
            cell("python_control_step"),
            cell("uvms_control_step"),
        ],
        ["Simulator.step(h0, tau)", cell("python_simulator_step"), cell("uvms_simulator_step")],
        [
            "Simulator.run(100, ...) per step",
            cell("python_simulator_run_per_step"),
            cell("uvms_simulator_step"),
        ],
        ["ClosedLoop.step()", cell("python_closed_loop_step"), cell("uvms_closed_loop_step")],
        [
            "ClosedLoop.run(100) per step",
            cell("python_closed_loop_run_per_step"),
            cell("uvms_closed_loop_step"),
        ],
    ]
    out += [*table(["from Python", "Python", "C++ (same call, C++ process)"], rows), ""]
    lines = []
    for key, what in [
        ("python_simulator_step_overhead_ns", "Simulator.step()"),
        ("python_control_step_overhead_ns", "AdaptiveController.step()"),
        ("python_closed_loop_step_overhead_ns", "ClosedLoop.step()"),
    ]:
        cross, in_process = result.get(key), result.get(key.replace("_ns", "_ns_in_process"))
        parts = []
        if cross is not None:
            parts.append(f"over the C++ call: **{cross / 1000:.2f} µs**")
        if in_process is not None:
            parts.append(f"step() over run() per step, same process: {in_process / 1000:.2f} µs")
        if parts:
            lines.append(f"- per-call cost of {what} from Python, " + "; ".join(parts))
    if result.get("realtime_factor_python") is not None:
        lines.append(
            f"- the whole case study from Python ({sec.get('case_study_sim_s', 0):.0f} s at 1 kHz, "
            f"`uvms.ClosedLoop(uvms.paper_case_study()).run(N)`): "
            f"**{sec['case_study_wall_s_python']['median']:.2f} s** wall, "
            f"**{result['realtime_factor_python']:.0f}× real time** "
            f"(min {result.get('realtime_factor_python_min', 0):.0f}, "
            f"max {result.get('realtime_factor_python_max', 0):.0f})"
        )
    out += [*lines, "", *ratio_table(result, PYTHON_RATIOS), ""]
    return out


@section("python", render_python)
def run_python(ctx: Context) -> Result:
    out_json = ctx.workdir / "python.json"
    script = REPO / "bench" / "bench_python.py"
    cmd = [sys.executable, str(script), "--json", str(out_json)] + (
        ["--quick"] if ctx.quick else []
    )
    print("+ " + " ".join(cmd), file=sys.stderr)
    rc = subprocess.run(cmd, check=False).returncode
    if rc == 3:
        note = (
            "`import uvms` does not provide the controller bindings (AdaptiveController, "
            "ClosedLoop, paper_case_study): build them with `pip install --no-build-isolation .`; "
            "no Python figures, realtime_factor_python = null"
        )
        print(f"NOTE: python section skipped: {note}", file=sys.stderr)
        return {"sections": {"python": {"skipped": note}}, "realtime_factor_python": None}
    if rc != 0:
        why = " (the NumPy control step does not match uvms: see above)" if rc == 2 else ""
        raise SystemExit(f"run.py: bench_python.py failed with exit code {rc}{why}")
    raw = json.loads(out_json.read_text())
    part: Result = {"kernels": raw.pop("kernels"), "ratios": raw.pop("ratios")}
    rtf = raw["realtime_factor_python"]
    part["realtime_factor_python"] = rtf["median"]
    part["realtime_factor_python_min"] = rtf["min"]
    part["realtime_factor_python_max"] = rtf["max"]
    part["sections"] = {"python": {"script": "bench/bench_python.py", **raw}}
    # against the C++ figures of the controller section (another process: medians only)
    kernels = ctx.result.get("kernels", {})
    cpp = {k: kernels.get(k, {}).get("paper") for k in ("uvms_control_step", "uvms_simulator_step")}
    cpp["uvms_closed_loop_step"] = kernels.get("uvms_closed_loop_step", {}).get("paper")
    py = {k: v["paper"] for k, v in part["kernels"].items()}
    if cpp["uvms_control_step"]:
        c, p = cpp["uvms_control_step"], py["numpy_control_step"]
        part["ratios"]["numpy_over_cpp_control_step"] = {
            "median": p["median_ns"] / c["median_ns"],
            "min": p["min_ns"] / c["max_ns"],
            "max": p["max_ns"] / c["min_ns"],
            "numerator": "numpy_control_step@paper (python section)",
            "denominator": "uvms_control_step@paper (controller section; another process)",
        }
    for what in ("simulator", "closed_loop"):
        key = f"{what}_step_overhead_ns"
        if key in raw.get("in_process", {}):
            part[f"python_{key}_in_process"] = raw["in_process"][key]["median"]
    for py_kernel, cpp_kernel, key in [
        ("python_simulator_step", "uvms_simulator_step", "python_simulator_step_overhead_ns"),
        ("python_control_step", "uvms_control_step", "python_control_step_overhead_ns"),
        ("python_closed_loop_step", "uvms_closed_loop_step", "python_closed_loop_step_overhead_ns"),
    ]:
        if cpp[cpp_kernel]:
            part[key] = py[py_kernel]["median_ns"] - cpp[cpp_kernel]["median_ns"]
    return part


# --------------------------------------------------------------------------------------------
# Section "rt": the whole case study from the uvms-rt executable in lockstep, and the real-time
# loop's own compute time at 1 and 10 kHz against the hot IK + control step (bench/rt_jitter.py)


RT_SOURCE = REPO / "cpp" / "apps" / "uvms_rt.cpp"


def find_uvms_rt() -> Path | None:
    """$UVMS_RT; uvms-rt on PATH (pip install . puts it there); the newest build under build/
    of this repository; else, if its source exists, build it in build/bench."""
    env = os.environ.get("UVMS_RT")
    if env and Path(env).is_file():
        return Path(env)
    on_path = shutil.which("uvms-rt")
    if on_path:
        return Path(on_path)
    found = sorted((REPO / "build").glob("*/cpp/uvms-rt"), key=lambda p: p.stat().st_mtime)
    if found:
        return found[-1]
    if RT_SOURCE.exists():
        try:
            cmake_build("uvms-rt", apps=True)
        except subprocess.CalledProcessError as e:
            print(f"rt: building uvms-rt failed ({e}); no rt figure", file=sys.stderr)
            return None
        exe = BUILD_DIR / "cpp" / "uvms-rt"
        return exe if exe.exists() else None
    return None


def import_rt_jitter() -> Any:
    sys.path.insert(0, str(REPO / "bench"))
    import rt_jitter  # bench/ is not a package: imported from its directory

    return rt_jitter


def render_rt(result: Result) -> list[str]:
    sec = result.get("sections", {}).get("rt")
    if not sec:
        return []
    if result.get("realtime_factor_rt") is None:
        return [f"> **uvms-rt**: {sec.get('note', 'not run')}", ""]
    out = [
        f"The whole case study from `uvms-rt` in lockstep ({sec['duration_s']:.0f} s at 1 kHz): "
        f"**{sec['wall_s']:.2f} s** wall including the process start, "
        f"**{result['realtime_factor_rt']:.0f}× real time** ({sec['executable']}; its own "
        f"timing of the loop: {result.get('realtime_factor_rt_loop') or float('nan'):.0f}×)",
        "",
    ]
    loop = sec.get("loop")
    if loop:
        out.append(
            f"The real-time loop (`uvms-rt --rt {loop['rt']}`, {loop['duration_s']:g} s per run, "
            f"in-process plant; hot median from {loop.get('hot_from', 'this run')}; the machine "
            "is shared: see bench/README.md)"
        )
        out.append("")
        rt_jitter = import_rt_jitter()
        rows = rt_jitter.render_loop_rows(loop["rows"], loop.get("hot_ns"), loop.get("cpu_model"))
        out += [*rows, ""]
        if loop.get("note"):
            out += [f"> {loop['note']}", ""]
        if loop.get("allocation"):
            out += [
                "The allocation of h0 to the thrusters inside the loop (`uvms-rt --scenario S "
                f"--rt {loop['rt']}`, the summary's `allocation`; 8 thrusters, in-process plant, "
                "sleeping; timed within the controller's time; shared machine: see "
                "bench/README.md)",
                "",
                *rt_jitter.render_allocation_rows(loop["allocation"]),
                "",
            ]
    return out


def run_rt_loop(ctx: Context, exe: Path) -> Result:
    """The loop at 1 and 10 kHz, sleeping, spinning and spinning with the warm-up, against the
    hot IK + control step measured just before (uvms_bench_controller, this run)."""
    rt_jitter = import_rt_jitter()
    duration = 0.5 if ctx.quick else 5.0
    hot_ns: float | None = None
    hot_from = "uvms_bench_controller, just before the loops"
    note = ""
    if "controller" in ctx.ran:  # measured by this invocation's controller section
        hot_ns = median_of(ctx.result, rt_jitter.HOT_KERNEL, "paper")
        hot_from = "the controller section of this run"
    if hot_ns is None:
        try:
            cmake_build("uvms_bench_controller", both=False)
            hot_ns = rt_jitter.hot_median_ns(CONTROLLER_EXE)
        except (subprocess.CalledProcessError, RuntimeError, KeyError, OSError) as e:
            note = f"no hot median ({e}): the ratios are n/a"
            print(f"NOTE: rt: {note}", file=sys.stderr)
    rows = rt_jitter.loop_rows(
        str(exe), [1000.0, 10000.0], duration, "try", hot_ns, rt_jitter.DEFAULT_SPIN_US
    )
    allocation: list[dict[str, Any]] = []
    try:
        allocation = rt_jitter.allocation_rows(str(exe), [1000.0, 10000.0], duration, "try")
    except SystemExit as e:  # an executable without the thruster path: a note, no figure
        note = (note + "; " if note else "") + f"no allocation figures ({e})"
        print(f"NOTE: rt: {note}", file=sys.stderr)
    return {
        "duration_s": duration,
        "rt": "try",
        "hot_ns": hot_ns,
        "hot_from": hot_from,
        "cpu_model": rt_jitter.cpu_model(),
        "load_average_before": Path("/proc/loadavg").read_text().split()[:3],
        "rows": rows,
        "allocation": allocation,
        "note": note,
    }


@section("rt", render_rt)
def run_rt(ctx: Context) -> Result:
    exe = find_uvms_rt()
    duration = float(ctx.result.get("case_study_sim_s") or 60.0)
    if exe is None:
        why = "it does not build" if RT_SOURCE.exists() else "cpp/apps/uvms_rt.cpp is not written"
        note = (
            f"no `uvms-rt` executable exists yet ({why}; looked at $UVMS_RT, PATH and "
            "build/*/cpp/uvms-rt): realtime_factor_rt = null"
        )
        print(f"NOTE: {note}", file=sys.stderr)
        return {"realtime_factor_rt": None, "sections": {"rt": {"note": note}}}
    cmd = [str(exe), "--duration", f"{duration:g}", "--rate-hz", "1000", "--mode", "lockstep"]
    cmd.append("--json")
    print("+ " + " ".join(cmd), file=sys.stderr)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        note = f"`{' '.join(cmd)}` failed with exit code {proc.returncode}: {proc.stderr[-500:]}"
        print(f"NOTE: {note}", file=sys.stderr)
        return {"realtime_factor_rt": None, "sections": {"rt": {"note": note}}}
    summary: Any = None
    start = proc.stdout.find("{")
    if start >= 0:
        try:
            summary = json.loads(proc.stdout[start:])
        except json.JSONDecodeError:
            summary = None
    part: Result = {
        "realtime_factor_rt": duration / wall,
        "sections": {
            "rt": {
                "executable": str(exe),
                "command": cmd,
                "duration_s": duration,
                "wall_s": wall,
                "summary": summary,
                "note": "wall time of the whole process (start, scenario, run, summary)",
            }
        },
    }
    # the executable's own timing of its loop, if its summary has it
    if isinstance(summary, dict) and summary.get("wall_time_s") and summary.get("final_time_s"):
        part["realtime_factor_rt_loop"] = summary["final_time_s"] / summary["wall_time_s"]
    loop = run_rt_loop(ctx, exe)
    part["sections"]["rt"]["loop"] = loop
    for r in loop["rows"]:  # the goal's figures at the top level (10 kHz)
        if r["rate_hz"] == 10000.0:
            key = "rt_10khz_controller_p99_ns_" + (
                "warm" if "--warm" in r["args"] else "spin" if "--spin-us" in r["args"] else "sleep"
            )
            part[key] = r["controller_compute_ns"]["p99"]
    for r in loop["allocation"]:  # the allocator's in-loop p99 at 10 kHz, per scenario
        if r["rate_hz"] == 10000.0:
            part[f"rt_10khz_allocation_p99_ns_{r['scenario']}"] = r["allocation_compute_ns"]["p99"]
    return part


# --------------------------------------------------------------------------------------------
# Section "allocation": bench_allocation.cpp (the thruster allocator on the BlueROV2 Heavy's 8
# thrusters against the controller's control step, timed in the same process)

ALLOCATION_CASES = [
    "unsaturated_warm",
    "unsaturated_cold",
    "saturated_warm",
    "saturated_cold",
    "ramp_warm",
]
OTHER_SECTION_RATIOS.update(f"allocation_{c}_p99_over_control_step" for c in ALLOCATION_CASES)
OTHER_SECTION_RATIOS.add("allocation_cap_bound_over_control_step")
OTHER_SECTION_RATIOS.add("allocation_cap_x_per_iteration_over_control_step")
# like for like: a percentile of the allocator over the same percentile of the control step,
# timed in the same harness (per call with the same clock, or in the same batches), same run
ALLOCATION_LIKE_FOR_LIKE = [
    # (ratio, allocator case, allocator key, control step key, target bound, what)
    (
        "allocation_unsaturated_warm_p50_over_control_step_p50",
        "unsaturated_warm",
        "batch_p50_ns",
        "batch_p50_ns",
        0.1,
        "unsaturated warm, batched p50 / control step batched p50",
    ),
    (
        "allocation_unsaturated_warm_p99_over_control_step_p99",
        "unsaturated_warm",
        "batch_p99_ns",
        "batch_p99_ns",
        0.1,
        "unsaturated warm, batched p99 / control step batched p99",
    ),
    (
        "allocation_unsaturated_warm_call_p50_over_control_step_call_p50",
        "unsaturated_warm",
        "p50_ns",
        "p50_ns",
        None,
        "unsaturated warm, per call p50 / control step per call p50",
    ),
    (
        "allocation_unsaturated_warm_call_p99_over_control_step_call_p99",
        "unsaturated_warm",
        "p99_ns",
        "p99_ns",
        None,
        "unsaturated warm, per call p99 / control step per call p99",
    ),
    (
        "allocation_cap_p50_over_control_step_p50",
        "capped_cold",
        "at_cap_p50_ns",
        "p50_ns",
        1.0,
        "calls at the cap (hardest demands, cold), per call p50 / control step per call p50",
    ),
    (
        "allocation_cap_p99_over_control_step_p99",
        "capped_cold",
        "at_cap_p99_ns",
        "p99_ns",
        1.0,
        "calls at the cap (hardest demands, cold), per call p99 / control step per call p99",
    ),
    (
        "allocation_cap_warm_p50_over_control_step_p50",
        "capped_warm",
        "at_cap_p50_ns",
        "p50_ns",
        None,
        "calls at the cap (hardest demands, warm), per call p50 / control step per call p50",
    ),
    (
        "allocation_cap_warm_p99_over_control_step_p99",
        "capped_warm",
        "at_cap_p99_ns",
        "p99_ns",
        None,
        "calls at the cap (hardest demands, warm), per call p99 / control step per call p99",
    ),
]
OTHER_SECTION_RATIOS.update(r[0] for r in ALLOCATION_LIKE_FOR_LIKE)


# Runs of the allocation executable. Its samples are short (20000 calls of 17-300 ns: a few
# milliseconds), so one run's p99 moves with whatever else the machine did in those
# milliseconds; the like-for-like ratios (the targets) are the median over the runs, with the
# range, as the other sections report the median of their run medians.
ALLOCATION_RUNS = 5


def allocation_like_for_like(raw: dict[str, Any]) -> dict[str, float]:
    """One run's like-for-like ratios (ALLOCATION_LIKE_FOR_LIKE), by key; {} for an older run."""
    ref = allocation_reference_step(raw)
    if not ref:
        return {}
    st = ref[1]
    return {
        key: raw[case][akey] / st[skey]
        for key, case, akey, skey, _bound, _what in ALLOCATION_LIKE_FOR_LIKE
        if st[skey]
    }


def allocation_reference_step(sec: dict[str, Any]) -> tuple[str, dict[str, Any]] | None:
    """The control step the allocator's ratios divide by, timed in the same harness: the model
    with the smaller median (``control_step_reference``), or None for an older result."""
    name = sec.get("control_step_reference")
    step = sec.get(f"control_step_{name}") if name else None
    return (name, step) if isinstance(step, dict) else None


def render_allocation(result: Result) -> list[str]:
    sec = result.get("sections", {}).get("allocation")
    if not sec:
        return []
    step = sec["control_step_ns"]
    lines = [
        "### Thruster allocation (8 thrusters, BlueROV2 Heavy)",
        "",
        f"Every call timed alone (steady_clock overhead of about "
        f"{sec.get('clock_overhead_ns', float('nan')):.0f} ns included), and in batches of "
        f"{sec[ALLOCATION_CASES[0]].get('batch', 0)} consecutive calls (ns per call). Control "
        f"step (Eqs. (10)-(18)) in the same run, median of 2000-call loops: "
        f"{sec.get('control_step_paper_ns', step):.0f} ns for the paper's case study, "
        f"{sec.get('control_step_bluerov2_alpha5_ns', step):.0f} ns for the BlueROV2 + Alpha 5; "
        f"the last column divides by the smaller, {step:.0f} ns (earlier runs' figure; the "
        "like-for-like ratios below divide by the control step timed the same way).",
        "",
    ]
    rows = []
    for name in ALLOCATION_CASES:
        c = sec[name]
        rows.append(
            [
                name.replace("_", " "),
                f"{c['saturated']}/{c['calls']}",
                f"{c['p50_ns']:.0f}",
                f"{c['p99_ns']:.0f}",
                f"{c['batch_p50_ns']:.1f}",
                f"{c['batch_p99_ns']:.1f}",
                f"{c['mean_iterations']:.2f} / {c['max_iterations']}",
                f"{c['batch_p99_ns'] / step:.3f}",
            ]
        )
    head = ["case", "saturated", "p50 [ns]", "p99 [ns]", "batched p50 [ns]", "batched p99 [ns]"]
    head += ["iterations mean / max", "batched p99 / control step median"]
    out = lines + table(head, rows) + [""]
    ref = allocation_reference_step(sec)
    runs = sec.get("like_for_like_runs", [])
    if ref:
        name, st = ref
        steps = [
            [
                label,
                f"{t['p50_ns']:.0f}",
                f"{t['p99_ns']:.0f}",
                f"{t['batch_p50_ns']:.1f}",
                f"{t['batch_p99_ns']:.1f}",
                f"{t['median_ns']:.0f}",
            ]
            for key, label in (("paper", "paper's case study"), ("bluerov2_alpha5", "BlueROV2"))
            if isinstance(t := sec.get(f"control_step_{key}"), dict)
        ]
        out += [
            "The control step in the same harness (each call timed alone with the same clock, "
            f"and in the same batches of {st['batch']}), the reference of the like-for-like "
            f"ratios: the {'BlueROV2 + Alpha 5' if name == 'bluerov2_alpha5' else 'paper'}'s "
            "(the smaller median):",
            "",
            *table(
                [
                    "control step",
                    "per call p50 [ns]",
                    "per call p99 [ns]",
                    "batched p50 [ns]",
                    "batched p99 [ns]",
                    "median of 2000-call loops [ns]",
                ],
                steps,
            ),
            "",
            "Like for like (a percentile over the same percentile, timed the same way; the "
            "targets on the p50s and the p99s alike). The nanoseconds are the first run's; the "
            f"value is the median over the executable's {len(runs) or 1} runs (min-max), the "
            "figure the targets check:",
            "",
        ]
        lfl = []
        for key, case, akey, skey, bound, what in ALLOCATION_LIKE_FOR_LIKE:
            a, b = sec[case][akey], st[skey]
            values = [r[key] for r in runs if key in r]
            if len(values) > 1:
                value = f"{statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})"
            else:
                value = f"{a / b:.3f}" if b else "-"
            lfl.append(
                [
                    what,
                    f"`{key}`",
                    f"{a:.1f} / {b:.1f}",
                    value,
                    f"<= {bound:g}" if bound is not None else "info",
                ]
            )
        for key, what, value in (
            (
                "allocation_unsaturated_warm_p99_over_control_step",
                "unsaturated warm, batched p99 / control step median (earlier runs' figure)",
                sec["unsaturated_warm"]["batch_p99_ns"] / step,
            ),
            (
                "allocation_cap_bound_over_control_step",
                "at the cap, cold, per call p99 / control step median (earlier runs' figure)",
                sec["capped_cold"]["at_cap_p99_ns"] / step,
            ),
        ):
            lfl.append([what, f"`{key}`", "", f"{value:.3f}", "info"])
        out += table(["ratio", "key", "allocation / control step [ns]", "value", "target"], lfl)
        out += [""]
    cap = sec["capped_cold"]["iteration_cap"]
    cost = []
    for name in [*ALLOCATION_CASES, "capped_warm", "capped_cold"]:
        c = sec[name]
        cost.append(
            [
                name.replace("_", " "),
                f"{c['at_cap_calls']}/{c['calls']} ({100 * c['at_cap_fraction']:.2f} %)",
                f"{c['at_cap_gap_p50']:.2g} / {c['at_cap_gap_p99']:.2g} / {c['at_cap_gap_max']:.2g}"
                if c["at_cap_calls"]
                else "-",
                f"{c['capped_run_max']}" if c["at_cap_calls"] else "-",
                f"{c['uncapped_max_iterations']}",
                f"{c['at_cap_p50_ns']:.0f} / {c['at_cap_p99_ns']:.0f}"
                if c["at_cap_calls"]
                else "-",
            ]
        )
    out += [
        f"What the iteration cap ({cap}) costs (an untimed pass beside an allocator without a cap "
        "on the same demands): the calls stopped at the cap, the relative objective gap of their "
        "answers to the optimum, the longest run of consecutive capped calls (periods until the "
        "warm start reaches the optimum again), the iterations the uncapped allocator needed, "
        "and the p50 / p99 time of the capped calls (timed alone, clock included; capped warm / "
        "cold: the hardest demands):",
        "",
        *table(
            [
                "case",
                "calls at the cap",
                "objective gap p50 / p99 / max",
                "longest capped run",
                "uncapped max iterations",
                "at-cap p50 / p99 [ns]",
            ],
            cost,
        ),
        "",
    ]
    for key, how in (("cap_sweep_warm", "warm"), ("cap_sweep_cold", "cold")):
        sweep = sec.get(key, {})
        if not sweep:
            continue
        out += [
            f"Calls stopped at each cap (the hardest demands, {how}; timed alone, clock included):",
            "",
            *table(
                ["cap", "calls at the cap", "p50 [ns]", "p99 [ns]", "p50 / p99 ÷ control step"],
                [
                    [
                        k,
                        f"{v['calls']}",
                        f"{v['p50_ns']:.0f}",
                        f"{v['p99_ns']:.0f}",
                        f"{v['p50_ns'] / step:.2f} / {v['p99_ns'] / step:.2f}",
                    ]
                    for k, v in sweep.items()
                    if v["calls"]
                ],
            ),
            "",
        ]
    return out


@section("allocation", render_allocation)
def run_allocation(ctx: Context) -> Result:
    cmake_build("uvms_bench_allocation", both=False)
    raws = []
    for k in range(ALLOCATION_RUNS):
        print(f"+ {ALLOCATION_EXE}  # run {k + 1} of {ALLOCATION_RUNS}", file=sys.stderr)
        out = subprocess.run([str(ALLOCATION_EXE)], check=True, capture_output=True, text=True)
        raws.append(json.loads(out.stdout))
    raw = raws[0]  # the tables: the first run
    per_run = [allocation_like_for_like(r) for r in raws]
    step = raw["control_step_ns"]
    which = "smaller of the paper's and the BlueROV2 + Alpha 5's control step medians"

    def ratio(value: float, numerator: str) -> dict[str, Any]:
        return {
            "median": value,
            "min": value,
            "max": value,
            "numerator": numerator,
            "denominator": which,
        }

    ratios = {
        f"allocation_{name}_p99_over_control_step": ratio(
            raw[name]["batch_p99_ns"] / step,
            f"allocation {name} p99 (batches of {raw[name]['batch']} calls)",
        )
        for name in ALLOCATION_CASES
    }
    capped = raw["capped_cold"]
    ratios["allocation_cap_bound_over_control_step"] = ratio(
        capped["at_cap_p99_ns"] / step,
        f"p99 of the calls stopped at the default cap {capped['iteration_cap']} "
        "(the hardest demands, cold; timed alone, clock included)",
    )
    ratios["allocation_cap_x_per_iteration_over_control_step"] = ratio(
        max(raw[c]["cap_bound_ns"] for c in ALLOCATION_CASES) / step,
        "iteration cap x p99 time per iteration (worst case)",
    )
    ref = allocation_reference_step(raw)
    if ref:
        name = ref[0]
        for key, _case, _akey, skey, _bound, what in ALLOCATION_LIKE_FOR_LIKE:
            values = [r[key] for r in per_run if key in r]
            if not values:
                continue
            ratios[key] = {
                "median": statistics.median(values),
                "min": min(values),
                "max": max(values),
                "runs": len(values),
                "numerator": f"allocation: {what.split(' / ')[0]}",
                "denominator": f"control step of {name}, {skey} (same harness, same run)",
            }
    return {
        "ratios": ratios,
        "sections": {
            "allocation": {
                "executable": "bench/bench_allocation.cpp",
                **raw,
                "like_for_like_runs": per_run,
            }
        },
    }


# --------------------------------------------------------------------------------------------
# Section "campaign": campaigns on local Dask workers (bench/bench_campaign.py, own process)
# (Last: its Dask clusters and their teardown leave the machine busy for seconds after it
# returns, which the microsecond figures of the sections before it must not see.)


def _spread(r: dict[str, float], digits: int = 2) -> str:
    """'median (min-max)' of a ratio."""
    return f"{r['median']:.{digits}f} ({r['min']:.{digits}f}-{r['max']:.{digits}f})"


def render_campaign(result: Result) -> list[str]:
    sec = result.get("sections", {}).get("campaign")
    if not sec:
        return []
    if "skipped" in sec:
        return [f"> **campaign**: {sec['skipped']}", ""]
    if not isinstance(sec.get("scaling_2w_over_1w"), dict):
        return ["> **campaign**: figures of an older format; re-run the section", ""]
    load = (
        f"load average {sec['loadavg_at_start'][0]:.2f} at the start, "
        f"{sec['loadavg_at_end'][0]:.2f} at the end (this benchmark's own processes included); "
        f"other processes used {sec['others_cores_during_rounds']:.2f} cores during the rounds"
    )
    lines = [
        f"Campaigns on local Dask workers ({sec['dask_settings']}): {sec['n_work_cases']} cases "
        f"of {sec['work_case_duration_sim_s']:g} s simulated ({sec['direct_case_s']:.2f} s each "
        f"directly) run four ways in {sec['rounds']} alternating rounds; each ratio is formed "
        "within a round, median (min-max) over the rounds.",
        "",
        f"- **throughput 2 ÷ 1 worker {_spread(sec['scaling_2w_over_1w'])}** "
        f"({sec['throughput_1w_cases_per_s']:.2f} and {sec['throughput_2w_cases_per_s']:.2f} "
        f"cases/s); the machine's own ceiling, 2 plain processes ÷ 1 (no Dask), "
        f"{_spread(sec['ceiling_2p_over_1p'])}: the campaign reaches "
        f"{_spread(sec['scaling_fraction_of_ceiling'], 3)} of it",
        "- **campaign on 1 worker ÷ direct loop "
        f"{_spread(sec['overhead_campaign_1w_over_direct'], 3)}**; its wall ÷ the time inside "
        f"its cases {_spread(sec['machinery_1w_over_in_case'], 3)}",
        f"- CPU besides the cases: the driver (scheduler, nannies, client) "
        f"{100 * sec['driver_cores_2w']['median']:.1f} % of a core during the 2-worker runs "
        f"({100 * sec['driver_cores_1w']['median']:.1f} % on 1 worker), "
        f"{100 * sec['driver_cpu_over_case_cpu_2w']['median']:.1f} % of the cases' CPU; the "
        f"workers' CPU ÷ the direct loop's for the same cases "
        f"{_spread(sec['workers_cpu_over_direct_cpu_2w'], 3)} (2 workers), "
        f"{_spread(sec['workers_cpu_over_direct_cpu_1w'], 3)} (1 worker); 2 plain processes "
        f"{_spread(sec['plain_2p_cpu_over_direct_cpu'], 3)}",
        f"- {load}"
        + (f": **machine loaded ({sec['loaded']}), no verdict**" if sec.get("loaded") else "")
        + (" (verdict forced)" if sec.get("forced") else ""),
        f"- cluster start-up {sec['cluster_start_1w_s']:.1f} s (1 worker), "
        f"{sec['cluster_start_2w_s']:.1f} s (2 workers), not in the figures",
        "",
    ]
    rows = [
        [
            str(r["cases"]),
            f"{r['wall_s']:.2f}",
            f"{1e3 * r['per_case_s']:.1f}",
            f"{r['driver_rss_peak_mb']:.0f}",
            f"{r['driver_rss_growth_mb']:.1f}",
        ]
        for r in sec["count_scaling"]
    ]
    head = ["cases (2 workers)", "wall [s]", "per case [ms]", "driver RSS [MB]", "growth [MB]"]
    growth = []
    cs = sec["count_scaling"]
    if len(cs) >= 2:
        a, b = cs[-2], cs[-1]
        growth = [
            f"Per case at {b['cases']} ÷ at {a['cases']} cases: "
            f"{b['per_case_s'] / a['per_case_s']:.2f} (at most 1: at most linear); the driver's "
            f"memory grew {max(r['driver_rss_growth_mb'] for r in cs):.1f} MB at most (flat: "
            "the rows stream to disk).",
            "",
        ]
    return lines + table(head, rows) + [""] + growth


def _ratio(r: dict[str, float], numerator: str, denominator: str) -> dict[str, Any]:
    return {**r, "numerator": numerator, "denominator": denominator}


OTHER_SECTION_RATIOS.update(
    {
        "campaign_scaling_2w_over_1w",
        "campaign_overhead_over_direct",
        "campaign_ceiling_2p_over_1p",
        "campaign_scaling_fraction_of_ceiling",
    }
)


@section("campaign", render_campaign)
def run_campaign_section(ctx: Context) -> Result:
    try:
        import distributed  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError as e:
        note = f"needs the campaign extra (pip install '.[campaign]'): {e}"
        print(f"NOTE: campaign section skipped: {note}", file=sys.stderr)
        return {"sections": {"campaign": {"skipped": note}}}
    out_json = ctx.workdir / "campaign.json"
    cmd = [sys.executable, str(REPO / "bench" / "bench_campaign.py"), "--json", str(out_json)]
    cmd += ["--quick"] if ctx.quick else []
    cmd += ["--force"] if ctx.force_loaded else []
    print("+ " + " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    raw = json.loads(out_json.read_text())
    w1, w2 = "campaign throughput on 1 worker", "campaign throughput on 2 workers"
    return {
        "ratios": {
            "campaign_scaling_2w_over_1w": _ratio(raw["scaling_2w_over_1w"], w2, w1),
            "campaign_overhead_over_direct": _ratio(
                raw["overhead_campaign_1w_over_direct"],
                "campaign wall on 1 worker",
                "the same cases directly in one loop",
            ),
            "campaign_ceiling_2p_over_1p": _ratio(
                raw["ceiling_2p_over_1p"],
                "throughput of 2 plain processes (no Dask)",
                "throughput of 1 (the direct loop)",
            ),
            "campaign_scaling_fraction_of_ceiling": _ratio(
                raw["scaling_fraction_of_ceiling"],
                "campaign scaling 2 ÷ 1 worker",
                "the ceiling 2 ÷ 1 plain process",
            ),
        },
        "campaign_throughput_2w_cases_per_s": raw["throughput_2w_cases_per_s"],
        "sections": {"campaign": {"script": "bench/bench_campaign.py", **raw}},
    }


# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# Performance targets: each one line, checked on every run and printed as met or MISSED


@dataclass(frozen=True)
class Target:
    key: str  # a ratio (result["ratios"][key]["median"]) or a scalar figure (result[key])
    op: str  # "<=" or ">="
    bound: float
    what: str
    # the section whose "loaded" note (the machine was loaded while it measured) withholds the
    # verdict
    gate: str | None = None


BR = "bluerov2_alpha5"

TARGETS = [
    Target("control_step_vs_pinocchio_rnea", "<=", 0.5, "control step ÷ Pinocchio RNEA"),
    Target("control_ik_step_vs_pinocchio_rnea", "<=", 1.0, "control step + IK ÷ Pinocchio RNEA"),
    Target("control_step_vs_flop_bound", "<=", 3.0, "control step ÷ its flop bound (FMA peak)"),
    Target("forward_dynamics_vs_pinocchio_aba", "<=", 1.0, "forward dynamics ÷ Pinocchio ABA"),
    Target("rk4_step_vs_mujoco_step", "<=", 0.5, "RK4 step ÷ MuJoCo mj_step (RK4, fluid)"),
    # the same four on the second platform (BlueROV2 Heavy + Reach Alpha 5)
    Target(f"control_step_vs_pinocchio_rnea_{BR}", "<=", 0.5, "control step ÷ RNEA, BlueROV2"),
    Target(f"control_ik_step_vs_pinocchio_rnea_{BR}", "<=", 1.0, "control + IK ÷ RNEA, BlueROV2"),
    Target(f"forward_dynamics_vs_pinocchio_aba_{BR}", "<=", 1.0, "forward dyn. ÷ ABA, BlueROV2"),
    Target(f"rk4_step_vs_mujoco_step_{BR}", "<=", 0.5, "RK4 step ÷ mj_step, BlueROV2"),
    Target("control_step_scaling_64_over_8", "<=", 9.0, "control step, time(64) ÷ time(8)"),
    Target("forward_dynamics_scaling_64_over_8", "<=", 9.0, "forward dynamics, time(64) ÷ time(8)"),
    Target("python_control_step_overhead_ns", "<=", 1000.0, "Python control step − C++ [ns]"),
    Target("python_simulator_step_overhead_ns", "<=", 1000.0, "Python simulator step − C++ [ns]"),
    Target("realtime_factor_python", ">=", 100.0, "case study from Python, × real time"),
    Target("realtime_factor_rt", ">=", 100.0, "case study from uvms-rt, × real time"),
    Target("numpy_over_cpp_control_step", ">=", 50.0, "NumPy control step ÷ C++"),
    Target("rt_10khz_controller_p99_ns_warm", "<=", 5000.0, "uvms-rt 10 kHz controller p99 [ns]"),
    Target(
        "campaign_scaling_2w_over_1w", ">=", 1.8, "campaign throughput, 2 ÷ 1 worker", "campaign"
    ),
    Target(
        "campaign_overhead_over_direct",
        "<=",
        1.05,
        "campaign on 1 worker ÷ direct loop",
        "campaign",
    ),
    # the allocator against the control step timed in the same harness: p50 ÷ p50, p99 ÷ p99
    Target(
        "allocation_unsaturated_warm_p50_over_control_step_p50",
        "<=",
        0.1,
        "allocation, 8 thrusters unsaturated, p50 ÷ control step p50",
    ),
    Target(
        "allocation_unsaturated_warm_p99_over_control_step_p99",
        "<=",
        0.1,
        "allocation, 8 thrusters unsaturated, p99 ÷ control step p99",
    ),
    Target(
        "allocation_cap_p50_over_control_step_p50",
        "<=",
        1.0,
        "allocation at the iteration cap, p50 ÷ control step p50",
    ),
    Target(
        "allocation_cap_p99_over_control_step_p99",
        "<=",
        1.0,
        "allocation at the iteration cap, p99 ÷ control step p99",
    ),
]


def target_value(result: Result, key: str) -> float | None:
    ratio = result.get("ratios", {}).get(key)
    value = ratio["median"] if isinstance(ratio, dict) else result.get(key)
    return float(value) if isinstance(value, int | float) else None


def render_targets(result: Result) -> list[str]:
    rows, missed = [], 0
    for t in TARGETS:
        v = target_value(result, t.key)
        loaded = result.get("sections", {}).get(t.gate, {}).get("loaded") if t.gate else None
        if v is None:
            state = "not measured"
        elif loaded:
            state = f"not measured: machine loaded ({loaded})"
        elif (v <= t.bound) if t.op == "<=" else (v >= t.bound):
            state = "met"
        else:
            state, missed = "**MISSED**", missed + 1
        shown = "–" if v is None else f"{v:.3g}"
        rows.append([t.what, f"`{t.key}`", f"{t.op} {t.bound:g}", shown, state])
    head = "Performance targets" + (
        " (quick run: smoke figures, not a verdict)" if result.get("quick") else ""
    )
    lines = [f"### {head}", "", *table(["target", "figure", "bound", "median", ""], rows)]
    return [*lines, "", f"{missed} of {len(TARGETS)} targets missed.", ""]


def cpu_flags() -> dict[str, str]:
    """What tells two CPUs of one model name apart (from /proc/cpuinfo): the family, model and
    stepping numbers (virtual machines often report only "Intel(R) Xeon(R) Processor") and the
    SIMD extensions the CPU offers (the default build uses SSE2 only)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {}
    first: dict[str, str] = {}
    for line in text.splitlines():
        key, sep, value = line.partition(":")
        if not sep:
            break  # the first processor's block ends at its blank line
        first.setdefault(key.strip(), value.strip())
    out = {}
    if {"cpu family", "model", "stepping"} <= first.keys():
        out["cpu_id"] = (
            f"family {first['cpu family']} model {first['model']} stepping {first['stepping']}"
        )
    have = set(first.get("flags", "").split())
    wanted = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl", "amx_tile")
    if have:
        out["cpu_simd_flags"] = " ".join(f for f in wanted if f in have)
    return out


def render_machine(result: Result) -> list[str]:
    m = result.get("machine", {})
    keys = ["cpu_model", "cpu_id", "cpu_mhz", "cpu_simd_flags", "logical_cpus", "kernel"]
    keys += ["compiler"]
    keys += ["cxx_flags"]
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
    parser.add_argument(
        "--native",
        action="store_true",
        help="build the C++ benchmarks with -march=native in build/bench-native (measured apart)",
    )
    parser.add_argument(
        "--force-loaded",
        action="store_true",
        help="give met/missed for figures measured on a loaded machine (section campaign)",
    )
    parser.add_argument(
        "--cxx",
        metavar="COMPILER",
        help="build the C++ benchmarks with this compiler, in build/bench[-native]-COMPILER",
    )
    args = parser.parse_args(argv)
    if args.native or args.cxx:
        use_build(args.native, args.cxx)

    result: Result = json.loads(args.json.read_text()) if args.json.exists() else {}
    merge(
        result,
        {"machine": {**cpu_flags(), "native_build": args.native, "bench_cxx": args.cxx or ""}},
    )
    chosen = args.section or names
    with tempfile.TemporaryDirectory(prefix="uvms_bench_") as tmp:
        ctx = Context(
            args.quick,
            args.force_mujoco_python,
            Path(tmp),
            result,
            force_loaded=args.force_loaded,
        )
        for sec in SECTIONS:
            if sec.name in chosen:
                print(f"== section {sec.name}", file=sys.stderr)
                merge(result, sec.run(ctx))
                ctx.ran.append(sec.name)
    result["generated_utc"] = dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    result["quick"] = args.quick
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2) + "\n")

    lines = ["## uvms benchmarks" + (" (quick: smoke figures only)" if args.quick else ""), ""]
    for sec in SECTIONS:
        lines += sec.render(result)
    lines += render_targets(result)
    lines += render_machine(result)
    report = "\n".join(lines)
    print(report)
    if args.markdown:
        args.markdown.write_text(report + "\n")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(main())
