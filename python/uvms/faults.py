"""The fault table: the paper's case study run with one fault at a time.

Each fault is a :class:`uvms.FaultConfig` (C++ ``sim/faults.hpp``) set on the case study of
``uvms paper``, with projection bounds on the estimates (:func:`with_projection`). The magnitudes
(:data:`FAULTS`) and the reasons for them are in the README's "Faults" section. ``uvms faults
--out DIR`` runs them all and writes ``faults.md`` and ``faults.json``; ``--scenarios DIR``
writes each as a scenario file (``scenarios/faults/*.yaml``), which ``uvms run`` and
``uvms-rt`` apply through the same C++ loop. ``uvms faults --scenario FILE`` runs the thruster
rows of :func:`scenario_faults` on another scenario with a thruster layout (the BlueROV2 Heavy
+ Alpha 5 on its T200: scenarios/bluerov2_alpha5_thrusters.yaml). The same from Python::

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
from .cycle_log import RunEnd, run_end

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


#: The test layout's thrusters: name, position [m], axis (body frame).
_C = math.sqrt(0.5)
PAPER_TEST_THRUSTERS = (
    ("front_right_horizontal", (1.56, 0.444, 0.255), (-_C, _C, 0.0)),
    ("front_left_horizontal", (1.56, -0.444, 0.255), (-_C, -_C, 0.0)),
    ("rear_right_horizontal", (-1.56, 0.444, 0.255), (_C, _C, 0.0)),
    ("rear_left_horizontal", (-1.56, -0.444, 0.255), (_C, -_C, 0.0)),
    ("front_right_vertical", (1.2, 0.872, 0.0), (0.0, 0.0, 1.0)),
    ("front_left_vertical", (1.2, -0.872, 0.0), (0.0, 0.0, 1.0)),
    ("rear_right_vertical", (-1.2, 0.872, 0.0), (0.0, 0.0, 1.0)),
    ("rear_left_vertical", (-1.2, -0.872, 0.0), (0.0, 0.0, 1.0)),
)


def paper_test_layout(limit: float) -> dict[str, Any]:
    """The ``layout:`` of the test layout's ``thrusters:`` section (see THRUSTER_LIMIT)."""
    rows = [
        {
            "name": name,
            "position": list(r),
            "axis": list(d),
            "max_forward": limit,
            "max_reverse": 0.8 * limit,
            "time_constant": 0.05,
        }
        for name, r, d in PAPER_TEST_THRUSTERS
    ]
    return {"name": "paper_test", "thrusters": rows}


def _yaml_scalar(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return ".inf" if v == math.inf else "-.inf" if v == -math.inf else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return v
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_yaml_scalar(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_yaml_scalar(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"yaml: cannot write {type(v).__name__} {v!r}")


def yaml_section(key: str, value: Any, indent: int = 0) -> str:
    """``key: value`` as YAML text: mappings in block style, a list of mappings one flow
    mapping per line (a thruster, a fault per line), anything else in flow style."""
    pad = " " * indent
    if isinstance(value, dict):
        return f"{pad}{key}:\n" + "".join(yaml_section(k, v, indent + 2) for k, v in value.items())
    if isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
        return f"{pad}{key}:\n" + "".join(f"{pad}  - {_yaml_scalar(x)}\n" for x in value)
    return f"{pad}{key}: {_yaml_scalar(value)}\n"


def merge_sections(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on ``base`` as a scenario file's ``base:`` merges them: mappings key by key at
    every depth, anything else (lists too) replaces."""
    out = dict(base)
    for k, v in over.items():
        out[k] = (
            merge_sections(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
        )
    return out


def _failure(informed: bool, thruster: int = -1, time: float = FAULT_TIME) -> dict[str, Any]:
    """The ``faults:`` of a thruster failure (THRUSTER_FAILED by default)."""
    i = THRUSTER_FAILED if thruster < 0 else thruster
    return {
        "faults": [{"thruster": i, "time": time, "state": "failed", "allocator_informed": informed}]
    }


@dataclass(frozen=True)
class Fault:
    """One row of the fault table: its name, what it does, and whether it allows recovery.
    A thruster row holds the keys of its ``thrusters:`` section (sim/thruster_loop.hpp) as data:
    ``thrusters`` on the section of the row ``thrusters_base`` (merged as a scenario file's
    ``base:`` merges), or the whole section when that is ""; ``controller`` holds keys of the
    ``controller:`` section the same way."""

    name: str
    description: str
    apply: Callable[[Any, Any], None]
    recovers: bool
    thrusters: dict[str, Any] | None = None  #: None: the ideal actuator
    thrusters_base: str = ""  #: the row whose section ``thrusters`` changes ("" = none)
    controller: dict[str, Any] | None = None  #: keys of controller: (on the base's)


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
        {"layout": paper_test_layout(THRUSTER_LIMIT)},
    ),
    Fault(
        "thrusters_saturated",
        f"the same thrusters at +{THRUSTER_LIMIT_TIGHT:g} / -{0.8 * THRUSTER_LIMIT_TIGHT:g} N, "
        "adaptation frozen on limited DOFs",
        _saturation_freeze_only,
        False,
        {"layout": paper_test_layout(THRUSTER_LIMIT_TIGHT)},
        "thrusters",
    ),
    Fault(
        "thruster_failed_reconfigured",
        f"thruster {THRUSTER_FAILED} fails at {FAULT_TIME:g} s, the allocator is told",
        _no_change,
        False,
        _failure(True),
        "thrusters",
    ),
    Fault(
        "thruster_failed_unknown",
        f"thruster {THRUSTER_FAILED} fails at {FAULT_TIME:g} s, the allocator is not told",
        _no_change,
        False,
        _failure(False),
        "thrusters",
    ),
)

FAULT_NAMES = tuple(f.name for f in FAULTS)


def fault(name: str) -> Fault:
    """The fault of the table with this name (ValueError otherwise)."""
    for f in FAULTS:
        if f.name == name:
            return f
    raise ValueError(f"fault: unknown (got {name!r}); known: {', '.join(FAULT_NAMES)}")


def thruster_section(spec: Fault, table: Sequence[Fault] = FAULTS) -> dict[str, Any] | None:
    """The whole ``thrusters:`` section of a row: its keys on its base row's section."""
    if spec.thrusters is None:
        return None
    if not spec.thrusters_base:
        return spec.thrusters
    base = next((f for f in table if f.name == spec.thrusters_base), None)
    if base is None:
        raise ValueError(f"fault {spec.name}: unknown thrusters_base {spec.thrusters_base!r}")
    return merge_sections(thruster_section(base, table) or {}, spec.thrusters)


def _ideal_fault_case(name: str, duration: float | None) -> Any:
    """fault_case() before its thrusters: section."""
    cs = with_projection(_core.paper_case_study())
    f = _core.FaultConfig()
    fault(name).apply(f, cs)
    cs.faults = f
    if duration is not None:
        cs.duration = float(duration)
    return cs


def fault_case(name: str, duration: float | None = None) -> Any:
    """The paper's case study with projection bounds and the named fault."""
    cs = _ideal_fault_case(name, duration)
    section = thruster_section(fault(name))
    if section is not None:  # through the scenario file's section (io/scenario_thrusters.hpp)
        text = _core.scenario_to_yaml(cs, f"paper_{name}") + yaml_section("thrusters", section)
        cs = _core.load_scenario_string(text, f"fault {name}")
    return cs


# --- the thruster rows of another scenario (`uvms faults --scenario FILE`) -------------------

#: Limits of the saturated row of a scenario: this fraction of its layout's limits. On the
#: BlueROV2 Heavy + Alpha 5 (scenarios/bluerov2_alpha5_thrusters.yaml): 0.12 x the T200's
#: 50.0 / 40.2 N = 6.0 / 4.8 N, below the 8.2 N peak thrust of the unlimited run: surge and
#: sway are short during half of the run (measured: 0.15 x leaves them short 11 % of the time,
#: 0.1 x loses the task).
SCENARIO_SATURATION = 0.12
#: The thruster that fails in the failure rows of a scenario, and when [s].
SCENARIO_FAILED = 4
SCENARIO_FAULT_TIME = FAULT_TIME


def _layout_rows(layout: Any, factor: float) -> dict[str, Any]:
    """A layout as a ``layout:`` mapping, its limits times ``factor``."""
    rows = [
        {
            "name": t.name,
            "position": [float(x) for x in t.position],
            "axis": [float(x) for x in t.axis],
            "max_forward": factor * t.max_forward,
            "max_reverse": factor * t.max_reverse,
            "dead_band": t.dead_band,
            "time_constant": t.time_constant,
        }
        for t in layout.thrusters
    ]
    return {"name": f"{layout.name}_x{factor:g}", "thrusters": rows}


def scenario_faults(cs: Any) -> tuple[Fault, ...]:
    """The thruster rows of a scenario with a thruster layout: the ideal actuator, the
    scenario as it is, its limits × SCENARIO_SATURATION with the adaptation frozen on the
    limited DOFs, and thruster SCENARIO_FAILED failing at SCENARIO_FAULT_TIME, told to the
    allocator or not. Each row's ``thrusters``/``controller`` keys apply on the scenario's
    (ValueError for a scenario without thrusters)."""
    thr = cs.thrusters
    if not thr.active:
        raise ValueError(
            f"--scenario: the scenario {cs.name!r} has no thruster layout (thrusters.layout: "
            "'ideal'); its fault table needs one (e.g. scenarios/bluerov2_alpha5_thrusters.yaml)"
        )
    L = thr.layout
    n = len(L.thrusters)
    if n <= SCENARIO_FAILED:
        raise ValueError(f"--scenario: the layout has {n} thrusters, fewer than the row needs")
    k, t, f = SCENARIO_SATURATION, SCENARIO_FAULT_TIME, SCENARIO_FAILED
    fwd, rev = L.thrusters[0].max_forward, L.thrusters[0].max_reverse
    failed = L.thrusters[f].name
    return (
        Fault(
            "ideal",
            "the ideal 6-DOF actuator (layout: ideal)",
            _no_change,
            False,
            {"layout": "ideal"},
        ),
        Fault(
            "thrusters",
            f"{L.name}: {n} thrusters, +{fwd:.3g} / -{rev:.3g} N, allocated",
            _no_change,
            False,
            {},
        ),
        Fault(
            "thrusters_saturated",
            f"limits x {k:g} (+{k * fwd:.3g} / -{k * rev:.3g} N), adaptation frozen on the "
            "limited DOFs",
            _no_change,
            False,
            {"layout": _layout_rows(L, k)},
            controller={"freeze_adaptation_when_saturated": True},
        ),
        Fault(
            "thruster_failed_reconfigured",
            f"thruster {f} ({failed}) fails at {t:g} s, the allocator is told",
            _no_change,
            False,
            _failure(True, f, t),
        ),
        Fault(
            "thruster_failed_unknown",
            f"thruster {f} ({failed}) fails at {t:g} s, the allocator is not told",
            _no_change,
            False,
            _failure(False, f, t),
        ),
    )


def scenario_fault_text(cs: Any, spec: Fault, base_path: str) -> str:
    """The scenario file of a row of scenario_faults(): ``base: base_path`` and its keys."""
    text = f"base: {base_path}\nname: {cs.name}_{spec.name}\n"
    if spec.controller:
        text += yaml_section("controller", spec.controller)
    if spec.thrusters:
        text += yaml_section("thrusters", spec.thrusters)
    return text


def scenario_fault_case(
    scenario: str | os.PathLike[str], name: str, duration: float | None = None
) -> tuple[Fault, Any]:
    """The row ``name`` of scenario_faults() on the scenario file, and its case."""
    path = Path(scenario).resolve()
    cs = _core.load_scenario_file(path)
    table = scenario_faults(cs)
    spec = next((f for f in table if f.name == name), None)
    if spec is None:
        known = ", ".join(f.name for f in table)
        raise ValueError(f"fault: unknown (got {name!r}); known for {path.name}: {known}")
    source = path.with_name(f"{path.stem}_{name}.yaml")  # as if beside it (error messages)
    case = _core.load_scenario_string(scenario_fault_text(cs, spec, path.as_posix()), str(source))
    if duration is not None:
        case.duration = float(duration)
    return spec, case


def write_scenario_fault_files(
    scenario: str | os.PathLike[str], out_dir: str | os.PathLike[str]
) -> list[Path]:
    """Each row of scenario_faults() as ``<out_dir>/<name>.yaml`` on the scenario (``base:``
    relative to out_dir)."""
    path = Path(scenario).resolve()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cs = _core.load_scenario_file(path)
    rel = Path(os.path.relpath(path, out.resolve())).as_posix()
    paths = []
    for f in scenario_faults(cs):
        p = out / f"{f.name}.yaml"
        p.write_text(
            f"# {path.name} with one change: {f.description}.\n"
            f"# Written by `uvms faults --scenario {path.name} --scenarios DIR` "
            "(python/uvms/faults.py).\n" + scenario_fault_text(cs, f, rel)
        )
        paths.append(p)
    return paths


@dataclass
class FaultRun:
    """One run of the table: the fault, its case study, the log and the wall time; for a run
    that diverged, ``diverged`` says where (the log then holds the rows before it)."""

    fault: Fault
    case: Any
    log: dict[str, np.ndarray]
    wall_time_s: float
    diverged: dict[str, Any] | None = None
    #: the plant after the last period (None for a diverged run): the final figures
    end: RunEnd | None = None


def run_fault(
    name: str,
    duration: float | None = None,
    log_every: int = 10,
    scenario: str | os.PathLike[str] | None = None,
) -> FaultRun:
    """Run the case study with the named fault (or, with ``scenario``, the row of
    scenario_faults() on that scenario file); the log keeps every ``log_every``-th period."""
    if scenario is None:
        spec, cs = fault(name), fault_case(name, duration)
    else:
        spec, cs = scenario_fault_case(scenario, name, duration)
    loop = _core.ClosedLoop(cs)
    t0 = time.perf_counter()
    try:
        log = loop.run(round(cs.duration / cs.dt), log_every)
    except _core.DivergenceError as e:
        where = {"time_s": e.time, "quantity": e.quantity, "message": str(e)}
        return FaultRun(spec, cs, e.rows, time.perf_counter() - t0, where)
    return FaultRun(spec, cs, log, time.perf_counter() - t0, end=run_end(loop))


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
    if run.end is not None:  # the state after the last period ends the run (no row of the log)
        t = np.append(t, run.end.t)
        ep = np.append(ep, np.linalg.norm(run.end.e_p))
        eo = np.append(eo, np.linalg.norm(run.end.e_o))
        th = np.vstack([th, run.end.theta_hat.reshape(1, -1)])
    finite = all(bool(np.isfinite(v).all()) for v in log.values())
    bounds = theta_bounds(run.case)
    boxed = np.isfinite(bounds)  # no box (no projection bounds): no ratio
    ratio = float(np.nanmax(np.abs(th[:, boxed]) / bounds[boxed])) if boxed.any() else None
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
        "theta_hat_max": float(np.nanmax(np.abs(th))),
        "theta_hat_bounded": finite and (ratio is None or ratio <= 1.0),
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


def _ratio(m: dict[str, Any]) -> str:
    r = m["theta_hat_max_over_bound"]
    return f"{r:.2f}" if r is not None else f"no box; largest θ̂ {m['theta_hat_max']:.3g}"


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
        f"{'yes' if m['theta_hat_bounded'] else 'NO'} ({_ratio(m)}) |\n"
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
        cs = _ideal_fault_case(f.name, None)
        cs.name = f"paper_{f.name}"
        on = f"{f.thrusters_base}.yaml" if f.thrusters_base else PROJECTION_SCENARIO
        header = (
            f"# The paper's case study with projection bounds on theta_hat (the base,\n"
            f"# {PROJECTION_SCENARIO}"
            + (f", through {on}" if on != PROJECTION_SCENARIO else "")
            + f") and one fault: {f.description}.\n"
            f"# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).\n"
        )
        # the keys the fault changes: against projection.yaml (a thruster row's base differs
        # from it in its thrusters: section only), then the row's own thrusters: keys
        text = _core.scenario_to_yaml(cs, base=base, base_path=on)
        if f.thrusters is not None:
            text += yaml_section("thrusters", f.thrusters)
        path.write_text(header + text)
        paths.append(path)
    return paths


def run_faults(
    out_dir: str | os.PathLike[str],
    names: Sequence[str] | None = None,
    duration: float | None = None,
    progress: Callable[[str], None] | None = None,
    on_run: Callable[[FaultRun], None] | None = None,
    scenario: str | os.PathLike[str] | None = None,
) -> list[dict[str, Any]]:
    """Run the named faults (all by default; with ``scenario`` the rows of scenario_faults()
    on that file); write ``faults.md`` and ``faults.json``. ``on_run`` is given each run as it
    ends (``uvms faults --animate``)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _msg: None)
    if scenario is None:
        all_names: Sequence[str] = FAULT_NAMES
    else:
        all_names = [f.name for f in scenario_faults(_core.load_scenario_file(Path(scenario)))]
    rows = []
    for name in names or all_names:
        say(f"running {name}")
        run = run_fault(name, duration, scenario=scenario)
        rows.append(fault_metrics(run))
        if on_run is not None:
            on_run(run)
    (out / "faults.json").write_text(json.dumps(rows, indent=2) + "\n")
    (out / "faults.md").write_text(fault_table(rows))
    return rows
