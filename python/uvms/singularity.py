"""Singular tasks: the paper's closed loop driven into and through the wrist singularity
and to the edge of the arm's workspace, reporting where the inverse kinematics lost accuracy.

Two tasks, both the case study (plant, gains, current, 1 kHz) with another line task:

- ``wrist``: from q5 = 0.25 rad, the end effector moves (orientation held) along the direction
  that drives q5 through 0, far enough to reach q5 ≈ -0.25 by the linearisation at the start,
  and back. At q5 = 0 joints 4 and 6 align and σ_min(J_m) → 0.
- ``reach``: from the case study's start, a 2.5 m line along the vehicle's x axis (the arm
  stretched beyond its ~1.5 m reach), and back: the reference leaves the workspace.

The damped least squares of the IK (``IkConfig.damping_max``, ``sigma_threshold``) must keep q̇_d
and the torques bounded; accuracy is lost where σ_min drops (the IK trades task error for rate).
The report says when and where the IK's task error first exceeded ``tol`` and when it came back.

    python -m uvms.singularity [--task wrist|reach] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np

from uvms import _core


def _wrist_direction(cs: _core.Scenario, q: np.ndarray) -> tuple[np.ndarray, float]:
    """The unit inertial direction of end-effector motion (orientation held) that decreases q5
    fastest at q, and dq5/ds along it (from the arm Jacobian: Δq = J_m⁻¹ [Δp; 0])."""
    model = _core.ChainModel(cs.nominal)
    x = cs.initial.copy()  # cs.initial is a live view: change a copy
    x.q = q
    J = _core.jacobian_world(model, x)[:, 6:]
    row = np.linalg.solve(J.T, np.eye(6)[:, 4])  # row 5 of J_m⁻¹, as a column
    g = row[:3]
    return -g / np.linalg.norm(g), float(np.linalg.norm(g))


def singular_case(task: str) -> _core.Scenario:
    """The case study with the line task of `task` ("wrist" or "reach")."""
    cs = _core.paper_case_study()
    x = cs.initial  # a live view: writes through it change cs
    if task == "wrist":
        q = np.array(x.q)
        q[4] = 0.25
        x.q = q
        d, rate = _wrist_direction(cs, q)
        cs.line_displacement = d * (0.5 / rate)  # Δq5 ≈ -0.5 at the start's linearisation
        cs.n_travels = 2
        cs.travel_time = 6.0
        cs.duration = 16.0
    elif task == "reach":
        R0 = np.array(_core.quat_to_rotation(x.Q0))
        cs.line_displacement = R0 @ np.array([2.5, 0.0, 0.0])
        cs.n_travels = 2
        cs.travel_time = 6.0
        cs.duration = 16.0
    else:
        raise ValueError(f"task: must be 'wrist' or 'reach' (got {task!r})")
    return cs


def run_singular_task(task: str = "wrist", tol: float = 1e-3) -> dict[str, Any]:
    """Run a singular task (module docstring) and report its figures.

    The loop is the one of `ClosedLoop` (reference → IK → control law → RK4 plant), stepped here
    piece by piece to read the IK's σ_min, damping and task error at every period.
    """
    if not (math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol: must be a positive finite number (got {tol!r})")
    cs = singular_case(task)
    model = _core.ChainModel(cs.nominal)
    plant = _core.ChainModel(cs.plant)
    traj = _core.case_study_trajectory(cs)
    ik = _core.InverseKinematics(model, cs.ik)
    ctrl = _core.AdaptiveController(model, cs.controller)
    sim = _core.Simulator(plant, cs.dt)
    sim.set_state(cs.initial)
    x0 = cs.initial
    ik.reset(x0.p0_W, x0.Q0, x0.q)
    steps = round(cs.duration / cs.dt)
    t = np.empty(steps)
    sigma = np.empty(steps)
    damping = np.empty(steps)
    task_error = np.empty(steps)
    qdot_d = np.empty(steps)
    tau = np.empty(steps)
    h0 = np.empty(steps)
    q5 = np.empty(steps)
    ee_error = np.empty(steps)
    finite = True
    for k in range(steps):
        tk = sim.time
        r = traj.evaluate(tk)
        d = ik.step(r, cs.dt)
        x = sim.state
        h, tq = ctrl.step(x, d, cs.dt)
        finite = finite and bool(np.isfinite(h).all() and np.isfinite(tq).all())
        if not finite:
            break
        sim.step(h, tq)
        t[k] = tk
        sigma[k] = ik.sigma_min
        damping[k] = ik.damping
        task_error[k] = float(np.linalg.norm(np.asarray(ik.task_error)[:3]))
        qdot_d[k] = float(np.linalg.norm(d.qdot))
        tau[k] = float(np.abs(tq).max())
        h0[k] = float(np.abs(h).max())
        q5[k] = float(np.asarray(d.q)[4])
        ee_error[k] = float(np.linalg.norm(np.asarray(r.p) - np.asarray(_ee_position(plant, x))))
    n = k + 1 if finite else k
    lost = np.flatnonzero(task_error[:n] > tol)
    report: dict[str, Any] = {
        "task": task,
        "steps": int(n),
        "finite": finite,
        "sigma_min_min": float(sigma[:n].min()),
        "damping_max_used": float(damping[:n].max()),
        "q5_d_min": float(q5[:n].min()),
        "q5_d_max": float(q5[:n].max()),
        "qdot_d_max": float(qdot_d[:n].max()),
        "tau_max": float(tau[:n].max()),
        "h0_max": float(h0[:n].max()),
        "ik_task_error_max_m": float(task_error[:n].max()),
        "ik_task_error_final_m": float(task_error[n - 1]),
        "ee_error_max_m": float(ee_error[:n].max()),
        "ee_error_final_m": float(ee_error[n - 1]),
        "tol_m": tol,
        "lost_accuracy_at_s": float(t[lost[0]]) if lost.size else None,
        "lost_accuracy_sigma_min": float(sigma[lost[0]]) if lost.size else None,
        "lost_accuracy_position_W": (
            [float(v) for v in traj.evaluate(float(t[lost[0]])).p] if lost.size else None
        ),
        "regained_accuracy_at_s": float(t[lost[-1] + 1])
        if lost.size and lost[-1] + 1 < n
        else None,
        "time_above_tol_s": float(lost.size * cs.dt),
    }
    return report


def _ee_position(model: _core.ChainModel, x: _core.State) -> np.ndarray:
    return np.asarray(_core.forward_kinematics(model, x)[-1, :3, 3])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m uvms.singularity", description=__doc__)
    ap.add_argument("--task", choices=["wrist", "reach", "both"], default="both")
    ap.add_argument("--tol", type=float, default=1e-3, help="task-error threshold [m]")
    ap.add_argument("--json", default=None, help="write the reports to this file")
    a = ap.parse_args(argv)
    tasks = ["wrist", "reach"] if a.task == "both" else [a.task]
    reports = [run_singular_task(task, a.tol) for task in tasks]
    for rep in reports:
        print(f"## {rep['task']}")
        for key, value in rep.items():
            print(f"{key:28s} {value}")
    if a.json:
        try:
            with open(a.json, "w", encoding="utf-8") as f:
                json.dump(reports, f, indent=2)
        except OSError as exc:
            print(f"{ap.prog}: error: cannot write {a.json}: {exc.strerror}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
