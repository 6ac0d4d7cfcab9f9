"""Singular tasks: the case-study loop driven through the wrist singularity and out of
the arm's workspace (uvms.singularity)."""

from __future__ import annotations

import pytest
from uvms.singularity import run_singular_task


@pytest.fixture(scope="module")
def wrist() -> dict:
    return run_singular_task("wrist")


@pytest.fixture(scope="module")
def reach() -> dict:
    return run_singular_task("reach")


def test_wrist_task_passes_through_the_singularity_with_bounded_rates_and_torques(wrist) -> None:
    assert wrist["finite"]
    # the desired wrist joint goes through 0 (joints 4 and 6 aligned) and σ_min(J_m) with it
    assert wrist["q5_d_min"] < -0.1 < 0.1 < wrist["q5_d_max"]
    assert wrist["sigma_min_min"] < 1e-3
    assert wrist["damping_max_used"] > 0.04  # the DLS engaged (μ_max = 0.05)
    # damped least squares: q̇_d stays of the order of the task speed (0.1 m/s / σ₀ bound: 2
    # rad/s) and the torques of the order of the case study's (552 N m peak, README faults table)
    assert wrist["qdot_d_max"] < 2.0
    assert wrist["tau_max"] < 1000.0
    # what the damping costs the IK here: under 1 mm of task error, nothing at the end
    assert wrist["ik_task_error_max_m"] < 1e-3
    assert wrist["ik_task_error_final_m"] < 1e-9
    assert wrist["lost_accuracy_at_s"] is None


def test_reach_task_is_bounded_and_reports_where_accuracy_is_lost_and_regained(reach) -> None:
    # a 2.5 m line along the vehicle's x axis: the arm (about 1.5 m) stretches out and the
    # reference leaves the workspace. The DLS bounds the gain of the inverse, the IK's error clamp
    # and rate limits (IkConfig.max_error_p/o, qdot_max = 2 rad/s, qddot_max) bound the command:
    # without them q̇_d reached 769 rad/s and the torques 1e6 N m on this task
    assert reach["finite"]
    assert reach["qdot_d_max"] <= 2.0 * 6**0.5 + 1e-9  # |q̇_d,i| ≤ 2 rad/s, 6 joints
    assert reach["tau_max"] < 3000.0  # the case study peaks at 552 N m
    assert reach["h0_max"] < 3000.0
    # the report says when and where the IK's task error passed 1 mm and that it is regained on
    # the way back
    assert reach["lost_accuracy_at_s"] is not None
    assert len(reach["lost_accuracy_position_W"]) == 3
    assert reach["regained_accuracy_at_s"] > reach["lost_accuracy_at_s"]
    assert reach["ik_task_error_final_m"] < 1e-6


def test_bad_arguments_are_rejected() -> None:
    with pytest.raises(ValueError, match="task"):
        run_singular_task("elbow")
    with pytest.raises(ValueError, match="tol"):
        run_singular_task("wrist", tol=float("nan"))
