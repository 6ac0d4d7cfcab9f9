"""The fault table: the paper's case study run with one fault at a time.

Each fault is a :class:`uvms.FaultConfig` (C++ ``sim/faults.hpp``) set on the case study of
``uvms paper``, with projection bounds on the estimates (:func:`with_projection`). The magnitudes
(:data:`FAULTS`) and the reasons for them are in the README's "Faults" section. ``uvms faults
--out DIR`` runs them all and writes ``faults.md`` and ``faults.json``; ``--scenarios DIR``
writes each as a scenario file (``scenarios/faults/*.yaml``), which ``uvms run`` and
``uvms-rt`` apply through the same C++ loop. The same from Python::

    import uvms.faults as f
    run = f.run_fault("payload")
    print(f.fault_metrics(run))
"""

from __future__ import annotations

import errno
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import _core

#: Fault time of the timed faults [s]: after the 16 s of motion, during the hold, so that the
#: errors before it are those of the fault-free run and the recovery has 40 s to show.
FAULT_TIME = 20.0

#: Half-width of the projection box of body i: max(PROJECTION_FACTOR × max |θ_i|, PROJECTION_MIN).
PROJECTION_FACTOR = 3.0
PROJECTION_MIN = 500.0


def with_projection(cs: Any) -> Any:
    """The case study with projection bounds on θ̂ (Eq. (16) projected onto a box per body)."""
    th = _core.true_restoring_parameters(_core.ChainModel(cs.plant))
    for b, t in zip(cs.controller.bodies, th, strict=True):  # live views: the writes land in cs
        half = max(PROJECTION_FACTOR * float(np.abs(t).max()), PROJECTION_MIN)
        b.theta_min = np.full(9, -half)
        b.theta_max = np.full(9, half)
    return cs


def _noise(f: Any, cs: Any) -> None:
    n = len(cs.initial.q)
    f.noise_p0_W = np.full(3, 0.02)  # INS/DVL-aided navigation [m]
    f.noise_attitude = np.full(3, math.radians(0.1))  # AHRS [rad]
    f.noise_nu0 = np.array([0.01, 0.01, 0.01, 1e-3, 1e-3, 1e-3])  # DVL [m/s], gyro [rad/s]
    f.noise_q = np.full(n, 1e-4)  # encoders [rad]
    f.noise_qdot = np.full(n, 1e-3)  # differentiated encoders [rad/s]
    f.seed = 1


def _delay(f: Any, cs: Any) -> None:
    f.delay_periods = 5  # 5 ms at 1 kHz


#: Actuator limits of the saturation faults. The fault-free run peaks in its first seconds (from
#: the 30 % initial estimation error) at h0 = 73, 484, 1070 N, 308, 779, 106 N m and τ = 203, 567,
#: 111, 6, 7, 0 N m, and holding the final pose needs 63, 362, 822 N, 280, 527, 2 N m and 103,
#: 437, 77, 3, 5, 0 N m. These limits clip the heave force, the pitch moment and joint 2 in the
#: first 1.7 s (3 % of the run) and leave the steady state feasible.
H0_MAX = np.array([500.0, 500.0, 900.0, 500.0, 650.0, 500.0])
TAU_MAX = np.array([300.0, 500.0, 200.0, 50.0, 50.0, 50.0])
#: Tight limits: 0.9 × those peaks (but ≥ 1.15 × the steady need, ≥ 1 N m): clipped most of
#: the motion, on every axis.
H0_MAX_TIGHT = np.array([72.0, 436.0, 963.0, 322.0, 701.0, 95.0])
TAU_MAX_TIGHT = np.array([183.0, 510.0, 100.0, 5.0, 6.0, 1.0])


def _saturation(f: Any, cs: Any) -> None:
    f.h0_max = H0_MAX
    f.tau_max = TAU_MAX


def _saturation_tight(f: Any, cs: Any) -> None:
    f.h0_max = H0_MAX_TIGHT
    f.tau_max = TAU_MAX_TIGHT


def _saturation_freeze(f: Any, cs: Any) -> None:
    _saturation(f, cs)
    cs.controller.freeze_adaptation_when_saturated = True


def _saturation_slow(f: Any, cs: Any) -> None:
    _saturation(f, cs)
    cs.controller.adaptation_scale_when_saturated = 0.1


def _saturation_freeze_only(f: Any, cs: Any) -> None:
    cs.controller.freeze_adaptation_when_saturated = True


def _lost_surge(f: Any, cs: Any) -> None:
    f.lost_vehicle_direction = 0
    f.lost_vehicle_direction_time = FAULT_TIME


def _lost_heave(f: Any, cs: Any) -> None:
    f.lost_vehicle_direction = 2
    f.lost_vehicle_direction_time = FAULT_TIME


def _lost_joint2(f: Any, cs: Any) -> None:
    f.lost_joint = 2  # the shoulder: 437 N m to hold the arm
    f.lost_joint_time = FAULT_TIME


def _lost_joint6(f: Any, cs: Any) -> None:
    f.lost_joint = 6  # the wrist roll: ~0 N m (its axis is nearly vertical, little drag)
    f.lost_joint_time = FAULT_TIME


def _payload(f: Any, cs: Any) -> None:
    f.payload_mass = 20.0  # [kg]
    f.payload_volume = 0.01  # 10 L: 98 N net weight in water
    f.payload_time = FAULT_TIME


def _current_step(f: Any, cs: Any) -> None:
    f.current_step_W = np.array([0.3, 0.3, 0.0])  # surge component 0.1 -> 0.3 m/s
    f.current_step_time = FAULT_TIME


def _buoyancy(f: Any, cs: Any) -> None:
    f.buoyancy_error = 0.02  # +2 % volume: 1.07 kN more buoyancy than the nominal model
    f.buoyancy_error_time = 0.0


def _no_change(f: Any, cs: Any) -> None:
    """The thruster rows change the case study through its ``thrusters:`` section only."""


#: The thrusters of the thruster rows. ASSUMPTION: the published NPS AUV II has no thrusters
#: (the paper applies h0 directly); this TEST layout places eight thrusters like the BlueROV2
#: Heavy's vectored frame (model/thrusters.hpp), its positions scaled by (10, 4, 3) to the
#: 5.3 m hull: four horizontal ones at 45° at (±1.56, ±0.44, 0.26) m, four vertical ones at
#: (±1.2, ±0.87, 0) m; reverse limit 0.8 × forward; rotor time constant 0.05 s.
THRUSTER_LIMIT = 1500.0  #: forward limit of the ample layout [N]
#: Forward limit of the saturated row [N]: 6 % below the ample run's peak thrust (435 N), which
#: holding the final pose needs too, so a DOF stays short the whole run.
THRUSTER_LIMIT_TIGHT = 410.0
THRUSTER_FAILED = 4  #: the front-right vertical thruster (index 0..7) of the failure rows


def paper_test_thrusters(limit: float, faults: str = "") -> str:
    """The ``thrusters:`` section of the test layout (see THRUSTER_LIMIT)."""
    c = math.sqrt(0.5)
    rows = [
        ("front_right_horizontal", (1.56, 0.444, 0.255), (-c, c, 0.0)),
        ("front_left_horizontal", (1.56, -0.444, 0.255), (-c, -c, 0.0)),
        ("rear_right_horizontal", (-1.56, 0.444, 0.255), (c, c, 0.0)),
        ("rear_left_horizontal", (-1.56, -0.444, 0.255), (c, -c, 0.0)),
        ("front_right_vertical", (1.2, 0.872, 0.0), (0.0, 0.0, 1.0)),
        ("front_left_vertical", (1.2, -0.872, 0.0), (0.0, 0.0, 1.0)),
        ("rear_right_vertical", (-1.2, 0.872, 0.0), (0.0, 0.0, 1.0)),
        ("rear_left_vertical", (-1.2, -0.872, 0.0), (0.0, 0.0, 1.0)),
    ]
    lines = ["thrusters:", "  layout:", "    name: paper_test", "    thrusters:"]
    for name, r, d in rows:
        lines += [
            f"      - name: {name}",
            f"        position: [{r[0]!r}, {r[1]!r}, {r[2]!r}]",
            f"        axis: [{d[0]!r}, {d[1]!r}, {d[2]!r}]",
            f"        max_forward: {limit!r}",
            f"        max_reverse: {0.8 * limit!r}",
            "        time_constant: 0.05",
        ]
    return "\n".join(lines) + "\n" + faults


def _failure(informed: bool) -> str:
    return (
        "  faults:\n"
        f"    - {{thruster: {THRUSTER_FAILED}, time: {FAULT_TIME!r}, state: failed, "
        f"allocator_informed: {'true' if informed else 'false'}}}\n"
    )


@dataclass(frozen=True)
class Fault:
    """One row of the fault table: its name, what it does, and whether it allows recovery."""

    name: str
    description: str
    apply: Callable[[Any, Any], None]
    recovers: bool
    thrusters: str = ""  #: a ``thrusters:`` section (sim/thruster_loop.hpp), "" = ideal actuator


#: The faults of the table, in its order (``none`` is the fault-free run with projection).
FAULTS: tuple[Fault, ...] = (
    Fault("none", "no fault (projection on)", lambda f, cs: None, True),
    Fault(
        "sensor_noise",
        "white noise: p0 2 cm, attitude 0.1°, ν0 1 cm/s and 1e-3 rad/s, q 1e-4 rad, q̇ 1e-3 rad/s",
        _noise,
        False,
    ),
    Fault("delay", "measurement delay of 5 control periods (5 ms)", _delay, False),
    Fault(
        "saturation",
        "actuator limits |h0| ≤ [500, 500, 900] N, [500, 650, 500] N m; "
        "|τ| ≤ [300, 500, 200, 50, 50, 50] N m",
        _saturation,
        False,
    ),
    Fault(
        "saturation_freeze",
        "the same limits, adaptation frozen while saturated",
        _saturation_freeze,
        False,
    ),
    Fault(
        "saturation_slow",
        "the same limits, adaptation at 0.1 × its rate while saturated",
        _saturation_slow,
        False,
    ),
    Fault(
        "saturation_tight",
        "tight limits |h0| ≤ [72, 436, 963] N, [322, 701, 95] N m; "
        "|τ| ≤ [183, 510, 100, 5, 6, 1] N m",
        _saturation_tight,
        False,
    ),
    Fault("lost_surge", f"vehicle surge force lost at {FAULT_TIME:g} s", _lost_surge, False),
    Fault("lost_heave", f"vehicle heave force lost at {FAULT_TIME:g} s", _lost_heave, False),
    Fault("lost_joint2", f"joint 2 torque lost at {FAULT_TIME:g} s", _lost_joint2, False),
    Fault("lost_joint6", f"joint 6 torque lost at {FAULT_TIME:g} s", _lost_joint6, False),
    Fault("payload", f"20 kg, 10 L payload picked up at {FAULT_TIME:g} s", _payload, True),
    Fault(
        "current_step",
        f"current steps from [0.1, 0.3, 0] to [0.3, 0.3, 0] m/s at {FAULT_TIME:g} s",
        _current_step,
        True,
    ),
    Fault("buoyancy_error", "vehicle volume +2 % (plant vs nominal) from t = 0", _buoyancy, True),
    Fault(
        "thrusters",
        f"8 thrusters (test layout), limits +{THRUSTER_LIMIT:g} / -{0.8 * THRUSTER_LIMIT:g} N, "
        "tau 0.05 s, allocated",
        _no_change,
        False,
        paper_test_thrusters(THRUSTER_LIMIT),
    ),
    Fault(
        "thrusters_saturated",
        f"the same thrusters at +{THRUSTER_LIMIT_TIGHT:g} / -{0.8 * THRUSTER_LIMIT_TIGHT:g} N, "
        "adaptation frozen on limited DOFs",
        _saturation_freeze_only,
        False,
        paper_test_thrusters(THRUSTER_LIMIT_TIGHT),
    ),
    Fault(
        "thruster_failed_reconfigured",
        f"thruster {THRUSTER_FAILED} fails at {FAULT_TIME:g} s, the allocator is told",
        _no_change,
        False,
        paper_test_thrusters(THRUSTER_LIMIT, _failure(True)),
    ),
    Fault(
        "thruster_failed_unknown",
        f"thruster {THRUSTER_FAILED} fails at {FAULT_TIME:g} s, the allocator is not told",
        _no_change,
        False,
        paper_test_thrusters(THRUSTER_LIMIT, _failure(False)),
    ),
)

FAULT_NAMES = tuple(f.name for f in FAULTS)


def fault(name: str) -> Fault:
    """The fault of the table with this name (ValueError otherwise)."""
    for f in FAULTS:
        if f.name == name:
            return f
    raise ValueError(f"fault: unknown (got {name!r}); known: {', '.join(FAULT_NAMES)}")


def fault_case(name: str, duration: float | None = None) -> Any:
    """The paper's case study with projection bounds and the named fault."""
    cs = with_projection(_core.paper_case_study())
    f = _core.FaultConfig()
    spec = fault(name)
    spec.apply(f, cs)
    cs.faults = f
    if duration is not None:
        cs.duration = float(duration)
    if spec.thrusters:  # through the scenario file's thrusters: section (io/scenario_thrusters.hpp)
        text = _core.scenario_to_yaml(cs, f"paper_{name}") + spec.thrusters
        cs = _core.load_scenario_string(text, f"fault {name}")
    return cs


@dataclass
class FaultRun:
    """One run of the table: the fault, its case study, the log and the wall time; for a run
    that diverged, ``diverged`` says where (the log then holds the rows before it)."""

    fault: Fault
    case: Any
    log: dict[str, np.ndarray]
    wall_time_s: float
    diverged: dict[str, Any] | None = None


def run_fault(name: str, duration: float | None = None, log_every: int = 10) -> FaultRun:
    """Run the case study with the named fault; the log keeps every ``log_every``-th period."""
    cs = fault_case(name, duration)
    loop = _core.ClosedLoop(cs)
    t0 = time.perf_counter()
    try:
        log = loop.run(round(cs.duration / cs.dt), log_every)
    except _core.DivergenceError as e:
        where = {"time_s": e.time, "quantity": e.quantity, "message": str(e)}
        return FaultRun(fault(name), cs, e.rows, time.perf_counter() - t0, where)
    return FaultRun(fault(name), cs, log, time.perf_counter() - t0)


def theta_bounds(cs: Any) -> np.ndarray:
    """Half-width of each estimate's projection box, body-major ((n+1)·9,)."""
    return np.concatenate([np.maximum(-b.theta_min, b.theta_max) for b in cs.controller.bodies])


def fault_metrics(run: FaultRun) -> dict[str, Any]:
    """The row of the table: end-effector errors (max over the run, final), peak efforts, and
    whether θ̂ stayed finite and inside its box (its largest |θ̂| / box half-width). A run that
    diverged gives no figures (None), only ``diverged``: where and how."""
    if run.diverged is not None:
        figures = (
            "ee_position_error_max_m",
            "ee_position_error_final_m",
            "ee_orientation_error_max",
            "ee_orientation_error_final",
            "vehicle_force_peak_N",
            "vehicle_moment_peak_Nm",
            "joint_torque_peak_Nm",
            "theta_hat_max_over_bound",
            "ee_position_error_max_after_fault_m",
        )
        return {
            "fault": run.fault.name,
            "description": run.fault.description,
            "duration_s": run.diverged["time_s"],
            **dict.fromkeys(figures),
            "finite": False,
            "theta_hat_bounded": False,
            "wall_time_s": run.wall_time_s,
            "fault_time_s": fault_time(run.case),
            "diverged": run.diverged,
        }
    log = run.log
    t = log["t"]
    ep = np.linalg.norm(log["e_p"], axis=1)
    eo = np.linalg.norm(log["e_o"], axis=1)
    th = log["theta_hat"]
    finite = all(bool(np.isfinite(v).all()) for v in log.values())
    ratio = float(np.nanmax(np.abs(th) / theta_bounds(run.case)))
    m: dict[str, Any] = {
        "fault": run.fault.name,
        "description": run.fault.description,
        "duration_s": float(t[-1]),
        "ee_position_error_max_m": float(np.nanmax(ep)),
        "ee_position_error_final_m": float(ep[-1]),
        "ee_orientation_error_max": float(np.nanmax(eo)),
        "ee_orientation_error_final": float(eo[-1]),
        "vehicle_force_peak_N": float(np.nanmax(np.abs(log["h0"][:, :3]))),
        "vehicle_moment_peak_Nm": float(np.nanmax(np.abs(log["h0"][:, 3:]))),
        "joint_torque_peak_Nm": float(np.nanmax(np.abs(log["tau"]))),
        "finite": finite,
        "theta_hat_max_over_bound": ratio,
        "theta_hat_bounded": finite and ratio <= 1.0,
        "wall_time_s": run.wall_time_s,
    }
    m["fault_time_s"] = fault_time(run.case)
    after = t >= m["fault_time_s"]
    m["ee_position_error_max_after_fault_m"] = float(np.nanmax(ep[after])) if after.any() else None
    return m


def fault_time(cs: Any) -> float:
    """The first time a timed fault strikes, 0 for the untimed ones (noise, delay, limits)."""
    f = cs.faults
    times = [
        f.lost_vehicle_direction_time,
        f.lost_joint_time,
        f.payload_time,
        f.current_step_time,
        f.buoyancy_error_time,
    ]
    times += [tf.time for tf in cs.thrusters.faults]  # thruster faults (sim/thruster_loop.hpp)
    finite = [t for t in times if math.isfinite(t)]
    return min(finite) if finite else 0.0


def _mm(x: float | None) -> str:
    return "-" if x is None else f"{x * 1e3:.1f}"


def fault_table(rows: Sequence[dict[str, Any]]) -> str:
    """Markdown table of fault metrics."""
    head = (
        "| fault | max e_p [mm] | max e_p after the fault [mm] | final e_p [mm] | max e_o | "
        "final e_o | peak force [N] | peak moment [N m] | peak τ [N m] | θ̂ bounded (max/bound) |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n"
    )
    return head + "".join(_table_row(m) for m in rows)


def _table_row(m: dict[str, Any]) -> str:
    """One row of fault_table(); a diverged run says where instead of figures."""
    if m.get("diverged"):
        d = m["diverged"]
        return (
            f"| {m['fault']} | diverged at t = {d['time_s']:.4g} s ({d['quantity']}) | "
            + "- | " * 7
            + "NO (diverged) |\n"
        )
    return (
        f"| {m['fault']} | {m['ee_position_error_max_m'] * 1e3:.1f} | "
        f"{_mm(m['ee_position_error_max_after_fault_m'])} | "
        f"{m['ee_position_error_final_m'] * 1e3:.1f} | {m['ee_orientation_error_max']:.2e} | "
        f"{m['ee_orientation_error_final']:.2e} | {m['vehicle_force_peak_N']:.0f} | "
        f"{m['vehicle_moment_peak_Nm']:.0f} | {m['joint_torque_peak_Nm']:.0f} | "
        f"{'yes' if m['theta_hat_bounded'] else 'NO'} ({m['theta_hat_max_over_bound']:.2f}) |\n"
    )


def paper_scenario_file() -> Path:
    """The shipped scenarios/paper.yaml (the case study of ``uvms paper``)."""
    here = Path(__file__).resolve()
    for base in (here.parent / "scenarios", here.parents[2] / "scenarios"):
        if (base / "paper.yaml").exists():
            return base / "paper.yaml"
    raise FileNotFoundError(errno.ENOENT, "scenarios/paper.yaml is not shipped here", str(here))


#: The scenario every fault file starts from: the paper's with projection bounds on θ̂.
PROJECTION_SCENARIO = "projection.yaml"


def write_fault_scenarios(
    out_dir: str | os.PathLike[str], paper: str | os.PathLike[str] | None = None
) -> list[Path]:
    """Each fault of the table as a scenario file ``<out_dir>/<name>.yaml`` (``none`` left out),
    a few lines each: ``base: projection.yaml`` and the keys the fault changes. projection.yaml
    (written too) is ``paper`` with the projection bounds of :func:`with_projection`, referred
    to by its path relative to ``out_dir``; ``paper`` defaults to ``<out_dir>/../paper.yaml``
    when there is one (scenarios/faults), else to the shipped scenarios/paper.yaml. Returns the
    fault files' paths (projection.yaml is :data:`PROJECTION_SCENARIO` beside them)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if paper is None:  # scenarios/faults beside scenarios/paper.yaml, else the shipped one
        beside = out / ".." / "paper.yaml"
        paper = beside if beside.exists() else paper_scenario_file()
    paper_path = Path(paper)
    paper_cs = _core.load_scenario(paper_path)
    projected = with_projection(paper_cs.copy())
    projected.name = "paper_projection"
    rel = Path(os.path.relpath(paper_path.resolve(), out.resolve())).as_posix()
    proj_path = out / PROJECTION_SCENARIO
    proj_path.write_text(
        "# The paper's case study with projection bounds on theta_hat (Eq. (16) projected onto\n"
        "# a box per body): the base of every fault scenario here.\n"
        "# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).\n"
        + _core.scenario_to_yaml(projected, base=paper_cs, base_path=rel)
    )
    base = _core.load_scenario(proj_path)
    paths = []
    for f in FAULTS:
        if f.name == "none":
            continue
        path = out / f"{f.name}.yaml"
        cs = fault_case(f.name)
        cs.name = f"paper_{f.name}"
        header = (
            f"# The paper's case study with projection bounds on theta_hat (the base,\n"
            f"# {PROJECTION_SCENARIO})"
            f" and one fault: {f.description}.\n"
            f"# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).\n"
        )
        text = _core.scenario_to_yaml(cs, base=base, base_path=PROJECTION_SCENARIO)
        path.write_text(header + text)
        paths.append(path)
    return paths


def run_faults(
    out_dir: str | os.PathLike[str],
    names: Sequence[str] | None = None,
    duration: float | None = None,
    progress: Callable[[str], None] | None = None,
    on_run: Callable[[FaultRun], None] | None = None,
) -> list[dict[str, Any]]:
    """Run the named faults (all by default); write ``faults.md`` and ``faults.json``.
    ``on_run`` is given each run as it ends (``uvms faults --animate``)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _msg: None)
    rows = []
    for name in names or FAULT_NAMES:
        say(f"running {name}")
        run = run_fault(name, duration)
        rows.append(fault_metrics(run))
        if on_run is not None:
            on_run(run)
    (out / "faults.json").write_text(json.dumps(rows, indent=2) + "\n")
    (out / "faults.md").write_text(fault_table(rows))
    return rows
