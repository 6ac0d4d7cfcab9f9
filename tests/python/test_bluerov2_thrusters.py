"""The second platform (BlueROV2 Heavy + Reach Alpha 5) pushed by its 8 T200 thrusters
(scenarios/bluerov2_alpha5_thrusters.yaml), the rows of ``uvms faults --scenario`` on it: with
allocation and thruster dynamics the task converges as with the ideal actuator; with tighter
limits the adaptation of the vehicle is frozen on the limited DOFs only; a failed thruster told to
the allocator keeps the task; not told, the run stays finite and bounded.

Each run is 40 s at 1 kHz (the scenario's task: 4 x 4 s of motion, then a hold), about 1 s."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import uvms
import uvms.faults as uf

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "bluerov2_alpha5_thrusters.yaml"
ROWS = [
    "ideal",
    "thrusters",
    "thrusters_saturated",
    "thruster_failed_reconfigured",
    "thruster_failed_unknown",
]


@pytest.fixture(scope="module")
def runs() -> dict[str, uf.FaultRun]:
    return {name: uf.run_fault(name, log_every=10, scenario=SCENARIO) for name in ROWS}


@pytest.fixture(scope="module")
def metrics(runs) -> dict[str, dict]:
    return {name: uf.fault_metrics(run) for name, run in runs.items()}


def test_scenario_is_the_platform_with_the_heavy_thrusters():
    cs = uvms.load_scenario_file(SCENARIO)
    base = uvms.load_scenario_file(ROOT / "scenarios" / "bluerov2_alpha5.yaml")
    assert cs.name == "bluerov2_alpha5_thrusters"
    assert not base.thrusters.active
    assert cs.thrusters.active
    heavy = uvms.bluerov2_heavy_thrusters()
    got = cs.thrusters.layout
    assert got.name == "bluerov2_heavy"
    for t, h in zip(got.thrusters, heavy.thrusters, strict=True):
        assert t.name == h.name
        np.testing.assert_array_equal(t.position, h.position)
        np.testing.assert_array_equal(t.axis, h.axis)
        # T200 at 16 V: 5.1 kgf / 4.1 kgf; rotor time constant 0.02 s
        assert t.max_forward == pytest.approx(5.1 * 9.80665, rel=1e-15)
        assert t.max_reverse == pytest.approx(4.1 * 9.80665, rel=1e-15)
        assert t.time_constant == 0.02
    # the one gain changed: the vehicle's rotational K_v (the file's header says why)
    np.testing.assert_array_equal(np.diag(cs.controller.bodies[0].K_v), [150, 150, 150, 12, 12, 12])
    np.testing.assert_array_equal(np.diag(base.controller.bodies[0].K_v), [150, 150, 150, 6, 6, 6])
    # everything else but the thrusters and the name is the platform's scenario
    cs.controller.bodies[0].K_v = base.controller.bodies[0].K_v
    cs.thrusters = base.thrusters
    cs.name = base.name
    assert uvms.same_case_study(cs, base)


def test_the_table_rows_are_those_of_uvms_faults_scenario():
    cs = uvms.load_scenario_file(SCENARIO)
    assert [f.name for f in uf.scenario_faults(cs)] == ROWS
    with pytest.raises(ValueError, match="no thruster layout"):
        uf.scenario_faults(uvms.load_scenario_file(ROOT / "scenarios" / "bluerov2_alpha5.yaml"))
    with pytest.raises(ValueError, match="unknown"):
        uf.scenario_fault_case(SCENARIO, "payload")


def test_with_thrusters_the_task_converges_as_with_the_ideal_actuator(runs, metrics):
    """Allocation to the 8 T200 and their 20 ms lag: the end-effector error stays within 10 %
    of the ideal actuator's (measured: 14.5 mm against 14.3 mm at most, both 0.00 mm at 40 s),
    no DOF is ever short, the thrusts stay within the T200's limits (peak 8.2 N of 50 N)."""
    ideal, thr = metrics["ideal"], metrics["thrusters"]
    assert ideal["finite"]
    assert thr["finite"]
    assert ideal["ee_position_error_max_m"] < 0.016, ideal
    assert thr["ee_position_error_max_m"] < 1.1 * ideal["ee_position_error_max_m"], thr
    assert thr["ee_position_error_final_m"] < 1e-4, thr
    assert thr["ee_orientation_error_final"] < 1e-3, thr
    log = runs["thrusters"].log
    assert log["thrust"].shape[1] == 8
    assert np.all(log["dofs_limited"] == 0)
    assert 5.0 < np.abs(log["thrust"]).max() < 10.0
    assert np.all(log["thrust"] <= 5.1 * 9.80665)
    assert np.all(log["thrust"] >= -4.1 * 9.80665)
    # B u = h0: the allocation's part of the command, to the eps-regularisation's 3e-5 relative
    err = np.abs(log["h0_achieved"] - log["h0"]).max()
    assert err < 1e-4 * np.abs(log["h0"]).max(), err
    # the ideal row has no thrusters
    assert "thrust" not in runs["ideal"].log


def test_saturated_run_freezes_the_vehicle_adaptation_on_the_limited_dofs_only():
    """Limits 0.12 x the T200's (6.0 / 4.8 N), freeze on: surge and sway are short about half
    of the run. Period by period (every period logged, the first 20 s): on a limited force DOF
    k, (R0^T dtheta_f,0)_k = 0 (K_theta,0 is 1/250 I, so R0^T dtheta_f,0 = 250 dt s_f,0 with
    the limited rows dropped, R0 the attitude the controller read); on a limited moment DOF,
    (R0^T dtheta_m,0)_k = 0; the free DOFs and the links keep adapting. The same run with the
    law left running moves those components."""
    moved = {}
    for freeze in (True, False):
        _spec, cs = uf.scenario_fault_case(SCENARIO, "thrusters_saturated", duration=20.0)
        cs.controller.freeze_adaptation_when_saturated = freeze
        log = uvms.ClosedLoop(cs).run(round(cs.duration / cs.dt), 1)
        lim = log["dofs_limited"].astype(int)
        th = log["theta_hat"]
        d = np.diff(th, axis=0)  # row r: the update of period r + 1
        limited_rows = np.nonzero(lim[1:])[0]
        assert len(limited_rows) > 2000, len(limited_rows)  # measured 9883 of 20000 frozen
        worst_limited, free_moves, link_moves = 0.0, 0, 0
        for r in limited_rows:
            R = uvms.quat_to_rotation(log["Q0"][r + 1])  # row r + 1: the state period r + 1 read
            mask = lim[r + 1]
            zf = R.T @ d[r, 3:6]
            zm = R.T @ d[r, 6:9]
            for k in range(6):
                v = zf[k] if k < 3 else zm[k - 3]
                if (mask >> k) & 1:
                    worst_limited = max(worst_limited, abs(v))
                elif abs(v) > 1e-9:
                    free_moves += 1
            link_moves += bool(np.any(d[r, 9:] != 0.0))
        moved[freeze] = worst_limited
        assert free_moves > len(limited_rows), free_moves  # the free DOFs adapt
        assert link_moves == len(limited_rows)  # the links adapt in every limited period
    assert moved[True] < 1e-12, moved  # frozen on the limited rows (rounding of theta - theta)
    assert moved[False] > 1e-7, moved  # and not frozen without the option


def test_saturated_row_numbers(runs, metrics):
    """The fault-table row: the task is kept but the error grows while short (measured: 105 mm
    at most, 0.00 mm at 40 s; surge and sway short in 53 % of the logged periods)."""
    m = metrics["thrusters_saturated"]
    assert m["finite"], m
    log = runs["thrusters_saturated"].log
    assert np.abs(log["thrust"]).max() <= 0.12 * 5.1 * 9.80665 * (1 + 1e-12)
    short = (log["dofs_limited"] > 0).mean()
    assert 0.3 < short < 0.8, short
    assert 0.05 < m["ee_position_error_max_m"] < 0.2, m
    assert m["ee_position_error_final_m"] < 1e-3, m


def test_failed_thruster_told_to_the_allocator_keeps_the_task(runs, metrics):
    """Thruster 4 (front-right vertical) fails at 20 s, during the hold: reconfigured, the
    other three vertical thrusters take its share at once (measured: 0.4 mm at most after the
    fault, 0.00 mm at 40 s); the failed thruster is commanded 0 from then on."""
    m = metrics["thruster_failed_reconfigured"]
    assert m["finite"], m
    assert m["fault_time_s"] == 20.0
    assert m["ee_position_error_max_after_fault_m"] < 0.002, m
    assert m["ee_position_error_final_m"] < 1e-4, m
    log = runs["thruster_failed_reconfigured"].log
    after = log["t"] > 20.0 + 0.01
    assert np.all(log["thrust"][after, 4] == 0.0)
    assert np.any(log["thrust"][~after, 4] != 0.0)


def test_failed_thruster_not_told_stays_finite_and_bounded(runs, metrics):
    """Not told, the allocator keeps commanding thruster 4, the plant gets nothing from it, and
    the adaptation absorbs the lost wrench: finite, bounded (measured: 30 mm at most after the
    fault, 0.00 mm at 40 s; peak thrust 17.5 N, within the T200's)."""
    m = metrics["thruster_failed_unknown"]
    assert m["finite"], m
    assert m["theta_hat_bounded"], m
    assert m["ee_position_error_max_after_fault_m"] < 0.06, m
    assert m["ee_position_error_final_m"] < 1e-3, m
    told = metrics["thruster_failed_reconfigured"]
    assert (
        m["ee_position_error_max_after_fault_m"] > 10 * told["ee_position_error_max_after_fault_m"]
    )
    log = runs["thruster_failed_unknown"].log
    after = log["t"] > 20.0 + 0.01
    assert np.any(log["thrust"][after, 4] != 0.0)  # still commanded
    assert np.all(np.isfinite(log["theta_hat"]))
    assert np.abs(log["thrust"]).max() <= 5.1 * 9.80665
