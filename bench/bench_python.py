"""uvms from Python: a NumPy baseline of the control step and the cost of the bindings.

    python bench/bench_python.py --json FILE [--quick]

Run by ``bench/run.py`` (section ``python``), which adds the ratios against the C++ figures of
``bench_controller``. What is measured, in this process (see bench/README.md, "Python"):

- ``numpy_control_step``: the control step of the paper's Sec. 3, Eqs. (10)-(18) with the update
  law (16), written here from the paper with NumPy (``NumpyAdaptiveController``), for the case
  study. Before anything is timed it is checked against ``uvms.AdaptiveController`` on one state
  (h0, tau and the updated estimates to 1e-9 relative); a mismatch stops the script (exit 2).
- ``python_control_step``: ``uvms.AdaptiveController.step`` called from Python (the C++ step plus
  the bindings: argument conversion, validation, the returned copies).
- ``python_simulator_step``: ``uvms.Simulator.step(h0, tau)`` from Python.
- ``python_closed_loop_step``: ``uvms.ClosedLoop.step()`` from Python.
- ``python_simulator_run_per_step`` / ``python_closed_loop_run_per_step``: ``run()`` of 100 steps
  from Python, per step.
- the whole case study from Python: ``uvms.ClosedLoop(uvms.paper_case_study()).run(N)`` with N the
  case study's duration over its period, once per run: ``realtime_factor_python`` = simulated
  seconds / wall seconds.

Exit codes: 0 done, 2 the NumPy step does not match uvms, 3 ``import uvms`` lacks the controller
bindings (the section is then skipped).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import time_python_kernels  # the harness of timing.hpp, in Python

VERIFY_TOL = 1e-9
POOL = 16
DT = 1e-3
RUN_STEPS = 100  # steps per run() call in the *_run_per_step kernels

EX_MISMATCH = 2
EX_NO_BINDINGS = 3


# --------------------------------------------------------------------------------------------
# The control law of Sec. 3 in NumPy, from the paper (conventions of uvms: twists [v; w],
# wrenches [f; m], quaternions [eta, eps], R_i maps frame i to the inertial frame, NED).


def skew(v: np.ndarray) -> np.ndarray:
    """S(v): S(v) u = v x u."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def quat_to_rotation(Q: np.ndarray) -> np.ndarray:
    """R = (eta^2 - eps^T eps) I + 2 eps eps^T + 2 eta S(eps)."""
    eta, eps = Q[0], Q[1:]
    return (eta * eta - eps @ eps) * np.eye(3) + 2.0 * np.outer(eps, eps) + 2.0 * eta * skew(eps)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(4)
    out[0] = a[0] * b[0] - a[1:] @ b[1:]
    out[1:] = a[0] * b[1:] + b[0] * a[1:] + skew(a[1:]) @ b[1:]
    return out


def quat_error(Q: np.ndarray, Q_d: np.ndarray) -> np.ndarray:
    """Q~ = Q^-1 (x) Q_d with eta~ >= 0 (the error quaternion of Eq. (11))."""
    conj = np.array([Q[0], -Q[1], -Q[2], -Q[3]])
    e = quat_multiply(conj, Q_d)
    return -e if e[0] < 0.0 else e


def dh(joint: Any, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Standard DH A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha): rotation and origin of frame i in i-1."""
    revolute = str(joint.type).endswith("Revolute")
    theta = joint.theta + (q if revolute else 0.0)
    d = joint.d + (0.0 if revolute else q)
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(joint.alpha), math.sin(joint.alpha)
    R = np.array([[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0.0, sa, ca]])
    return R, np.array([joint.a * ct, joint.a * st, d])


def joint_axis(joint: Any) -> np.ndarray:
    """z_{i-1}^i of Eqs. (2), (10), (17) in frame i as a 6-vector: the axis z_{i-1} = [0, sa, ca]
    through o_{i-1}, so [z x p; z] for a revolute joint (p: o_{i-1} -> o_i in frame i) and [z; 0]
    for a prismatic one."""
    sa, ca = math.sin(joint.alpha), math.cos(joint.alpha)
    z = np.array([0.0, sa, ca])
    if str(joint.type).endswith("Revolute"):
        p = np.array([joint.a, joint.d * sa, joint.d * ca])
        return np.concatenate((skew(z) @ p, z))
    return np.concatenate((z, np.zeros(3)))


def transport_twist(R: np.ndarray, r: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """U^T nu (Eq. (2)): twist of frame i seen at o_{i+1} in frame i+1."""
    v = nu[:3] + skew(nu[3:]) @ r
    return np.concatenate((R.T @ v, R.T @ nu[3:]))


def transport_wrench(R: np.ndarray, r: np.ndarray, h: np.ndarray) -> np.ndarray:
    """U h (Eq. (15)): wrench of frame i+1 in frame i, moment about o_i."""
    f = R @ h[:3]
    return np.concatenate((f, R @ h[3:] + skew(r) @ f))


class NumpyAdaptiveController:
    """Eqs. (10)-(18) and the update law (16) for a vehicle with an n-link arm, in NumPy.

    Built from the model's parameters (DH joints and mount) and the gains of a
    uvms.ControllerConfig (Eq. (20) for the case study); feed-forward and saturation are not
    implemented (the paper's configuration has neither)."""

    def __init__(self, params: Any, config: Any) -> None:
        self.joints = list(params.joints)
        self.n = len(self.joints)
        self.mount_R = np.array(params.mount.R)
        self.mount_r = np.array(params.mount.r)
        self.axes = np.array([joint_axis(j) for j in self.joints])  # (n, 6)
        self.lam_p0, self.lam_o0 = config.lambda_p0, config.lambda_o0
        self.lam = np.array(config.lambda_)
        bodies = config.bodies
        self.K_v = np.array([b.K_v for b in bodies])  # (n+1, 6, 6)
        self.K_theta_inv = np.array([np.linalg.inv(b.K_theta) for b in bodies])  # (n+1, 9, 9)
        self.adapt = np.array([b.adapt for b in bodies])
        self.theta_min = np.array([b.theta_min for b in bodies])
        self.theta_max = np.array([b.theta_max for b in bodies])
        self.theta_hat = np.array(config.theta_hat0, dtype=float)  # (n+1, 9)
        self.h0 = np.zeros(6)
        self.tau = np.zeros(self.n)

    def step(self, x: dict[str, np.ndarray], d: dict[str, np.ndarray], dt: float) -> None:
        n = self.n
        # poses and twists of every body: frame i in i-1 (X), orientation R_i, twist nu_i (2)
        R = np.empty((n + 1, 3, 3))
        XR = np.empty((n + 1, 3, 3))
        Xr = np.empty((n + 1, 3))
        nu = np.empty((n + 1, 6))
        R[0] = quat_to_rotation(x["Q0"])
        nu[0] = x["nu0"]
        for i in range(1, n + 1):
            A_R, A_r = dh(self.joints[i - 1], x["q"][i - 1])
            if i == 1:  # the mount in front of A_1
                A_R, A_r = self.mount_R @ A_R, self.mount_R @ A_r + self.mount_r
            XR[i], Xr[i] = A_R, A_r
            R[i] = R[i - 1] @ A_R
            nu[i] = transport_twist(A_R, A_r, nu[i - 1]) + x["qdot"][i - 1] * self.axes[i - 1]

        # vehicle error e0 (11) and reference velocity (10)
        Q_err = quat_error(x["Q0"], d["Q0"])
        R_err = quat_to_rotation(Q_err)
        e0 = np.concatenate((R[0].T @ (d["p0_W"] - x["p0_W"]), Q_err[1:]))
        nu_d0 = np.concatenate((R_err @ d["nu0"][:3], R_err @ d["nu0"][3:]))
        nu_ref = np.empty((n + 1, 6))
        nu_ref[0, :3] = nu_d0[:3] + self.lam_p0 * e0[:3]
        nu_ref[0, 3:] = nu_d0[3:] + self.lam_o0 * e0[3:]
        qdot_ref = d["qdot"] + self.lam * (d["q"] - x["q"])
        for i in range(1, n + 1):
            nu_ref[i] = (
                transport_twist(XR[i], Xr[i], nu_ref[i - 1]) + qdot_ref[i - 1] * self.axes[i - 1]
            )
        s = nu_ref - nu  # (12)

        # regressor (14), body-frame form: Y = [[0, R^T, 0], [S(R^T z), 0, R^T]]
        Rt = R.transpose(0, 2, 1)
        Y = np.zeros((n + 1, 6, 9))
        Y[:, :3, 3:6] = Rt
        Y[:, 3:, 6:9] = Rt
        zb = Rt[:, :, 2]  # R^T z, (n+1, 3)
        Y[:, 3, 1], Y[:, 3, 2] = -zb[:, 2], zb[:, 1]
        Y[:, 4, 0], Y[:, 4, 2] = zb[:, 2], -zb[:, 0]
        Y[:, 5, 0], Y[:, 5, 1] = -zb[:, 1], zb[:, 0]
        # required wrench (13): h_r = Y theta_hat + K_v s
        h_r = np.einsum("bij,bj->bi", Y, self.theta_hat) + np.einsum("bij,bj->bi", self.K_v, s)

        # backward recursion (15), joint torques (17), vehicle force (18)
        h_c = h_r[n].copy()
        for i in range(n, 0, -1):
            self.tau[i - 1] = self.axes[i - 1] @ h_c
            h_c = h_r[i - 1] + transport_wrench(XR[i], Xr[i], h_c)
        self.h0 = h_c

        # update law (16), explicit Euler over dt, projection onto the bounds
        if dt > 0.0:
            theta_dot = np.einsum(
                "bij,bj->bi", self.K_theta_inv, np.einsum("bji,bj->bi", Y, s)
            )  # K_theta^-1 Y^T s
            self.theta_hat += dt * theta_dot * self.adapt[:, None]
            np.clip(self.theta_hat, self.theta_min, self.theta_max, out=self.theta_hat)


# --------------------------------------------------------------------------------------------


def state_dict(x: Any) -> dict[str, np.ndarray]:
    return {k: np.array(getattr(x, k)) for k in ("p0_W", "Q0", "nu0", "q", "qdot")}


def desired_dict(d: Any) -> dict[str, np.ndarray]:
    return {k: np.array(getattr(d, k)) for k in ("p0_W", "Q0", "nu0", "nu0_dot", "q", "qdot")}


def unit(q: np.ndarray) -> np.ndarray:
    return q / np.linalg.norm(q)


def make_pool(uvms: Any, cs: Any, rng: np.random.Generator) -> list[tuple[Any, Any]]:
    """16 states near the case study's initial one, with desired motions near them."""
    base = cs.initial
    n = len(base.q)
    pool = []
    for _ in range(POOL):
        x = uvms.State(
            n,
            p0_W=np.array([1.0, -2.0, 10.0]) + rng.uniform(-0.01, 0.01, 3),
            Q0=unit(np.array([1.0, 0.0, 0.0, 0.0]) + rng.uniform(-0.05, 0.05, 4)),
            nu0=rng.uniform(-0.05, 0.05, 6),
            q=np.array(base.q) + rng.uniform(-0.01, 0.01, n),
            qdot=rng.uniform(-0.05, 0.05, n),
        )
        d = uvms.Desired(n)
        d.p0_W = np.array(x.p0_W) + rng.uniform(-0.01, 0.01, 3)
        d.Q0 = unit(np.array(x.Q0) + rng.uniform(-0.01, 0.01, 4))
        d.nu0 = rng.uniform(-0.01, 0.01, 6)
        d.nu0_dot = rng.uniform(-0.01, 0.01, 6)
        d.q = np.array(x.q) + rng.uniform(-0.01, 0.01, n)
        d.qdot = rng.uniform(-0.05, 0.05, n)
        d.qddot = rng.uniform(-0.05, 0.05, n)
        pool.append((x, d))
    return pool


def rel(a: np.ndarray, ref: np.ndarray) -> float:
    return float(np.linalg.norm(np.asarray(a) - np.asarray(ref)) / max(np.linalg.norm(ref), 1e-300))


def verify(uvms: Any, cs: Any, pool: list[tuple[Any, Any]]) -> dict[str, float]:
    """The NumPy step against uvms.AdaptiveController on one state of the pool (two steps, so
    that the second uses estimates updated by the first)."""
    model = uvms.ChainModel(cs.nominal)
    ref = uvms.AdaptiveController(model, cs.controller)
    mine = NumpyAdaptiveController(cs.nominal, cs.controller)
    errors: dict[str, float] = {}
    for k, (x, d) in enumerate(pool[:2]):
        h0, tau = ref.step(x, d, DT)
        mine.step(state_dict(x), desired_dict(d), DT)
        errors[f"h0_step{k + 1}"] = rel(mine.h0, h0)
        errors[f"tau_step{k + 1}"] = rel(mine.tau, tau)
        errors[f"theta_hat_step{k + 1}"] = rel(mine.theta_hat, ref.theta_hat)
    return errors


def summary(values: list[float]) -> dict[str, float]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", required=True, type=Path)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)

    try:
        import uvms

        needed = ("AdaptiveController", "ClosedLoop", "paper_case_study", "Desired", "Simulator")
        missing = [name for name in needed if not hasattr(uvms, name)]
    except ImportError as e:
        print(f"bench_python: import uvms failed ({e})", file=sys.stderr)
        return EX_NO_BINDINGS
    if missing:
        print(f"bench_python: uvms ({uvms.__file__}) lacks {', '.join(missing)}", file=sys.stderr)
        return EX_NO_BINDINGS

    rng = np.random.default_rng(5)
    cs = uvms.paper_case_study()
    pool = make_pool(uvms, cs, rng)
    errors = verify(uvms, cs, pool)
    worst = max(errors.values())
    if not worst <= VERIFY_TOL:
        print(
            f"\n*** FATAL: NumPy control step does not match uvms.AdaptiveController: {errors} "
            f"(tolerance {VERIFY_TOL}) ***\n",
            file=sys.stderr,
        )
        return EX_MISMATCH
    print(f"verified: NumPy control step = uvms.AdaptiveController to {worst:.1e}", file=sys.stderr)

    model = uvms.ChainModel(cs.nominal)
    ctrl = uvms.AdaptiveController(model, cs.controller)
    np_ctrl = NumpyAdaptiveController(cs.nominal, cs.controller)
    np_pool = [(state_dict(x), desired_dict(d)) for x, d in pool]
    theta0_np = np_ctrl.theta_hat.copy()
    theta0 = ctrl.theta_hat

    def numpy_step(iters: int) -> None:
        np_ctrl.theta_hat[:] = theta0_np  # as in C++: estimates restored once per batch
        for k in range(iters):
            x, d = np_pool[k % POOL]
            np_ctrl.step(x, d, DT)

    def python_control_step(iters: int) -> None:
        ctrl.set_theta_hat(theta0)
        for k in range(iters):
            x, d = pool[k % POOL]
            ctrl.step(x, d, DT)

    plant = uvms.ChainModel(cs.plant)
    sim = uvms.Simulator(plant, DT)
    sim_run = uvms.Simulator(plant, DT)
    h0 = np.zeros(6)
    tau = np.zeros(plant.n_links)
    rest = uvms.State(plant.n_links)

    def restart(s: Any) -> None:
        if s.time > 20.0:  # zero inputs from the default state, as uvms_simulator_step in C++
            s.set_state(rest)
            s.set_time(0.0)

    def simulator_step(iters: int) -> None:
        restart(sim)
        for _ in range(iters):
            sim.step(h0, tau)

    def simulator_run(iters: int) -> None:
        restart(sim_run)
        for _ in range(iters):
            sim_run.run(RUN_STEPS, h0, tau)

    loop = uvms.ClosedLoop(cs)
    loop_run = uvms.ClosedLoop(cs)

    def closed_loop_step(iters: int) -> None:
        if loop.time > cs.duration:
            loop.reset(cs.initial)
        for _ in range(iters):
            loop.step()

    def closed_loop_run(iters: int) -> None:
        if loop_run.time > cs.duration:
            loop_run.reset(cs.initial)
        for _ in range(iters):
            loop_run.run(RUN_STEPS)

    kernels: dict[str, Callable[[int], None]] = {
        "numpy_control_step": numpy_step,
        "python_control_step": python_control_step,
        "python_simulator_step": simulator_step,
        "python_simulator_run_per_step": simulator_run,
        "python_closed_loop_step": closed_loop_step,
        "python_closed_loop_run_per_step": closed_loop_run,
    }
    per_call_div = {"python_simulator_run_per_step": RUN_STEPS}
    per_call_div["python_closed_loop_run_per_step"] = RUN_STEPS
    runs, samples, target_s = (2, 5, 2e-4) if args.quick else (5, 31, 1e-3)
    t_start = time.perf_counter()
    medians = time_python_kernels(kernels, runs, samples, target_s)
    for name, div in per_call_div.items():
        medians[name] = [m / div for m in medians[name]]

    # the whole case study from Python, once per run
    steps = round(cs.duration / cs.dt)
    rtf, walls = [], []
    for _ in range(1 if args.quick else runs):
        whole = uvms.ClosedLoop(uvms.paper_case_study())
        t0 = time.perf_counter()
        log = whole.run(steps)
        wall = time.perf_counter() - t0
        if not np.all(np.isfinite(log["e_p"])):
            print("*** FATAL: the case study diverged from Python ***", file=sys.stderr)
            return 1
        walls.append(wall)
        rtf.append(whole.time / wall)
    final_error = float(np.linalg.norm(whole.end_effector_error()[0]))  # after the last period

    kernel_out: dict[str, Any] = {}
    for name, per_run in medians.items():
        kernel_out[name] = {
            "paper": {
                "n_links": 6,
                "median_ns": statistics.median(per_run),
                "min_ns": min(per_run),
                "max_ns": max(per_run),
            }
        }
    ratio_runs = [
        a / b
        for a, b in zip(medians["numpy_control_step"], medians["python_control_step"], strict=True)
    ]
    # per-call cost of step() over run()'s per-step cost, per run, in this process: a less noisy
    # estimate of the bindings' per-call cost than the difference with the C++ process (slightly
    # low: run() also records the state at every step)
    in_process = {
        f"{what}_step_overhead_ns": summary(
            [
                a - b
                for a, b in zip(
                    medians[f"python_{what}_step"],
                    medians[f"python_{what}_run_per_step"],
                    strict=True,
                )
            ]
        )
        for what in ("simulator", "closed_loop")
    }
    out = {
        "kernels": kernel_out,
        "in_process": in_process,
        "ratios": {
            "numpy_over_bindings_control_step": {
                **summary(ratio_runs),
                "numerator": "numpy_control_step@paper",
                "denominator": "python_control_step@paper (same process)",
            }
        },
        "verification": errors,
        "runs": runs,
        "samples_per_run": samples,
        "target_sample_s": target_s,
        "case_study_runs": len(rtf),
        "case_study_sim_s": steps * cs.dt,
        "case_study_wall_s_python": summary(walls),
        "case_study_ee_error_final_m_python": final_error,
        "realtime_factor_python": summary(rtf),
        "wall_s": time.perf_counter() - t_start,
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "uvms": getattr(uvms, "__version__", "?"),
        "uvms_file": uvms.__file__,
    }
    args.json.write_text(json.dumps(out, indent=2) + "\n")
    for name, per_run in medians.items():
        print(f"{name:36s} {statistics.median(per_run):12.0f} ns", file=sys.stderr)
    print(f"case study from Python: {statistics.median(rtf):.0f} x real time", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
