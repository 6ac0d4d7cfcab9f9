"""Faults (cpp/include/uvms/sim/faults.hpp) from Python: FaultConfig through the
bindings, the shipped scenarios/faults/*.yaml, and the essential property of each fault of the
README's table on the paper's case study (python/uvms/faults.py), with projection on:

- the loop never produces a non-finite value and θ̂ stays inside its projection box;
- where the fault allows it (payload, current step, buoyancy error), the end-effector error
  recovers: thresholds in test_recoverable_faults_recover.

The 60 s runs cost about 1.5 s each (Release module); the faults that do not recover run 25 s
(the timed ones strike at 20 s).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import uvms
from uvms import faults as uf
from uvms.cli import main

ROOT = Path(__file__).resolve().parents[2]
FAULT_SCENARIOS = ROOT / "scenarios" / "faults"


def test_fault_config_is_plain_data_validated_by_the_loop():
    f = uvms.FaultConfig()
    assert not f.any()
    assert np.isinf(f.payload_time)
    f.lost_joint = 7
    f.lost_joint_time = 1.0
    with pytest.raises(ValueError, match=r"faults\.lost_joint: must be in \[1, n = 6\] \(got 7\)"):
        f.validate(6)
    cs = uvms.paper_case_study()
    cs.faults = f
    with pytest.raises(ValueError, match=r"faults\.lost_joint"):
        uvms.ClosedLoop(cs)
    f = uvms.FaultConfig()
    f.noise_q = [1e-4] * 5
    with pytest.raises(ValueError, match=r"faults\.noise_q: must have size n = 6"):
        f.validate(6)
    cfg = cs.controller
    cfg.adaptation_scale_when_saturated = -0.5
    with pytest.raises(ValueError, match="adaptation_scale_when_saturated"):
        cfg.validate(6)
    # read-only copies: an in-place write raises, a copy of one's own leaves the config unchanged
    f = uvms.FaultConfig()
    with pytest.raises(ValueError, match="read-only"):
        f.noise_p0_W[0] = 1.0
    a = f.noise_p0_W.copy()
    a[0] = 1.0
    assert f.noise_p0_W[0] == 0.0


def test_no_fault_runs_bit_for_bit_like_the_plain_loop():
    cs = uvms.paper_case_study()
    cs.duration = 0.1
    a = uvms.ClosedLoop(cs).run(100)
    cs.faults = uvms.FaultConfig()
    b = uvms.ClosedLoop(cs).run(100)
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_commands_and_plant_faults_are_visible_from_python():
    cs = uvms.paper_case_study()
    f = uvms.FaultConfig()
    f.lost_vehicle_direction = 2
    f.lost_vehicle_direction_time = 0.0
    f.payload_mass = 20.0
    f.payload_time = 0.002
    cs.faults = f
    loop = uvms.ClosedLoop(cs)
    for _ in range(3):
        loop.step()
    assert loop.h0_command[2] == 0.0
    assert loop.h0[2] != 0.0  # the controller still asks for heave
    assert loop.plant_faults_applied == 1
    assert loop.faults.payload_mass == 20.0


def test_noise_is_deterministic_for_a_seed():
    cs = uf.fault_case("sensor_noise", duration=0.05)
    a = uvms.ClosedLoop(cs).run(50)
    b = uvms.ClosedLoop(cs).run(50)
    assert np.array_equal(a["h0"], b["h0"])
    f = cs.faults
    f.seed = 2
    cs.faults = f
    c = uvms.ClosedLoop(cs).run(50)
    assert not np.array_equal(a["h0"], c["h0"])


@pytest.mark.parametrize("name", [f.name for f in uf.FAULTS if f.name != "none"])
def test_shipped_fault_scenarios_are_the_table_cases(name):
    path = FAULT_SCENARIOS / f"{name}.yaml"
    sc = uvms.load_scenario_file(str(path))
    assert sc.name == f"paper_{name}"
    assert uvms.same_case_study(sc.cs, uf.fault_case(name))


@pytest.mark.parametrize(
    "name",
    [f.name for f in uf.FAULTS if not f.recovers],
)
def test_faults_stay_finite_and_bounded(name):
    run = uf.run_fault(name, duration=25.0, log_every=10)
    m = uf.fault_metrics(run)
    assert m["finite"], m
    assert m["theta_hat_bounded"], m
    f = run.case.faults
    # the applied command never exceeds the actuator limits (inf when not set)
    assert np.all(np.abs(run.log["h0"]) <= f.h0_max)
    if len(f.tau_max):
        assert np.all(np.abs(run.log["tau"]) <= f.tau_max)
    if name.startswith("lost_joint"):
        # rows of periods that started after the fault time (a row's t: its period's start)
        after = run.log["t"] > uf.FAULT_TIME + 2 * run.case.dt
        assert np.all(run.log["tau"][after, f.lost_joint - 1] == 0.0)


@pytest.mark.parametrize("name", [f.name for f in uf.FAULTS if f.recovers])
def test_recoverable_faults_recover(name):
    """Recovery, 60 s runs, projection on. The estimates' time constant is about 40 s with the
    gains of Eq. (20), so 40 s after a fault the error is still coming down; recovered means:
    (a) the final error is below half of the largest error since the fault (the fault-free run:
    9 mm against 96 mm; the error the fault made has been mostly taken back), (b) it is still
    decreasing (e_p at 60 s below e_p at 50 s), and (c) it is below 70 mm (the fault-free run
    ends at 9 mm; the largest final error, the +2 % buoyancy error present from t = 0 against
    the 30 % initial estimation error, ends at 61 mm)."""
    run = uf.run_fault(name, duration=60.0, log_every=10)
    m = uf.fault_metrics(run)
    assert m["finite"], m
    assert m["theta_hat_bounded"], m
    t = run.log["t"]
    ep = np.linalg.norm(run.log["e_p"], axis=1)
    assert m["ee_position_error_final_m"] < 0.5 * m["ee_position_error_max_after_fault_m"], m
    assert m["ee_position_error_final_m"] < ep[np.searchsorted(t, 50.0)], m  # at 60 s, 50 s
    assert m["ee_position_error_final_m"] < 0.070, m


def test_cli_faults_writes_the_table(tmp_path, capsys):
    out = tmp_path / "faults"
    assert main(["faults", "--out", str(out), "--only", "delay", "--duration", "0.5"]) == 0
    text = (out / "faults.md").read_text()
    assert "| delay |" in text
    assert main(["faults", "--only", "nope"]) == 2
    assert "unknown fault" in capsys.readouterr().err


def test_cli_faults_on_a_scenario_runs_its_thruster_rows(tmp_path, capsys):
    scenario = FAULT_SCENARIOS.parent / "bluerov2_alpha5_thrusters.yaml"
    out = tmp_path / "br"
    args = ["faults", "--scenario", str(scenario), "--out", str(out), "--duration", "0.5"]
    assert main([*args, "--only", "thrusters", "thruster_failed_unknown", "--quiet"]) == 0
    text = (out / "faults.md").read_text()
    assert "| thrusters |" in text
    assert "| thruster_failed_unknown |" in text
    assert "no box" in text  # this scenario has no projection bounds
    rows = json.loads((out / "faults.json").read_text())
    assert [r["fault"] for r in rows] == ["thrusters", "thruster_failed_unknown"]
    assert all(r["finite"] for r in rows)
    capsys.readouterr()
    # the paper's rows are not this scenario's
    assert main([*args, "--only", "payload"]) == 2
    assert "unknown fault" in capsys.readouterr().err
    # a scenario without thrusters has no such table
    plain = FAULT_SCENARIOS.parent / "bluerov2_alpha5.yaml"
    assert main(["faults", "--scenario", str(plain), "--out", str(out)]) == 2
    assert "no thruster layout" in capsys.readouterr().err
    # its scenario files, on the scenario
    assert main(["faults", "--scenario", str(scenario), "--scenarios", str(tmp_path / "s")]) == 0
    first = (tmp_path / "s" / "thrusters_saturated.yaml").read_text().splitlines()
    assert next(ln for ln in first if not ln.startswith("#")).startswith("base: ")


def test_cli_writes_the_scenarios(tmp_path):
    assert main(["faults", "--scenarios", str(tmp_path)]) == 0
    for f in uf.FAULTS:
        if f.name != "none":
            assert (tmp_path / f"{f.name}.yaml").read_text() == (
                FAULT_SCENARIOS / f"{f.name}.yaml"
            ).read_text()


@pytest.mark.long
@pytest.mark.parametrize("name", ["payload", "current_step", "buoyancy_error"])
def test_recoverable_faults_converge_in_180_s(name):
    """180 s (about 4 s each): the error keeps coming down to the fault-free run's level
    (2.0 mm at 180 s; measured 1.9, 9.1 and 3.9 mm), below 12 mm."""
    run = uf.run_fault(name, duration=180.0, log_every=100)
    m = uf.fault_metrics(run)
    assert m["finite"], m
    assert m["theta_hat_bounded"], m
    assert m["ee_position_error_final_m"] < 0.012, m


def test_shipped_fault_scenarios_are_a_few_lines_on_a_base():
    """Each fault file is `base: projection.yaml` and the keys the fault changes; a thruster
    row's is its base row's file (thrusters.yaml) or projection.yaml, and its thrusters: keys,
    one line per thruster of a layout and per thruster fault."""
    proj = uvms.load_scenario_file(FAULT_SCENARIOS / "projection.yaml")
    assert uvms.same_case_study(proj, uf.with_projection(uvms.paper_case_study()))
    for f in uf.FAULTS:
        if f.name == "none":
            continue
        lines = [
            ln
            for ln in (FAULT_SCENARIOS / f"{f.name}.yaml").read_text().splitlines()
            if not ln.startswith("#")
        ]
        base = f"{f.thrusters_base}.yaml" if f.thrusters_base else "projection.yaml"
        assert lines[0] == f"base: {base}", f.name
        section = f.thrusters or {}
        per_thruster = len(section.get("layout", {}).get("thrusters", ()))
        per_thruster += len(section.get("faults", ()))
        assert len(lines) <= 12 + per_thruster, (f.name, lines)
