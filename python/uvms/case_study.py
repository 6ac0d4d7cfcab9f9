"""The paper's case study (Sec. 4), run end to end from Python on the C++ closed loop.

``run_paper(out_dir)`` runs the paper's controller and the comparison runs, writes Figs. 1-8 as
PNG and ``metrics.json``. The same in a few lines::

    import uvms
    cs = uvms.paper_case_study()
    loop = uvms.ClosedLoop(cs)
    log = loop.run(int(cs.duration / cs.dt))  # the per-cycle log's columns (uvms.cycle_log)
    e_p, e_o = loop.end_effector_error()  # after the last period
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .cycle_log import RunEnd, run_end

#: The comparison runs, each a change of the paper's configuration.
COMPARISONS = ("adaptation_off", "pd_only", "feedforward", "feedforward_adaptive")


def _set_adapt(cfg: Any, on: bool) -> None:
    for b in cfg.bodies:  # live views: the writes land in cfg
        b.adapt = on


def configure(name: str, reading: Any = None, base: Any = None) -> Any:
    """The case study for a named configuration: ``paper`` or one of :data:`COMPARISONS`,
    applied to the paper's case study or, given ``base`` (a CaseStudy, e.g. a scenario file's),
    to a copy of that one (``reading`` then does not apply: the gains are the scenario's).

    - ``paper``: Eqs. (10)-(18) with the gains of Eq. (20), adaptation on, no feed-forward;
    - ``adaptation_off``: the same with the update law (16) off (theta_hat frozen at its guess);
    - ``pd_only``: K_v s feedback alone (theta_hat = 0, no adaptation, no feed-forward);
    - ``feedforward``: the nominal model's feed-forward (no knowledge of the current), no
      adaptation;
    - ``feedforward_adaptive``: the feed-forward with adaptation.
    """
    if base is not None:
        if reading is not None:
            raise ValueError("reading: only for the paper's case study (base must be None)")
        cs = base.copy()
    else:
        cs = _core.paper_case_study(
            reading if reading is not None else _core.KThetaReading.AdaptationGain
        )
    cfg = cs.controller
    if name == "paper":
        pass
    elif name == "adaptation_off":
        _set_adapt(cfg, False)
    elif name == "pd_only":
        _set_adapt(cfg, False)
        cfg.theta_hat0 = [np.zeros(9) for _ in cfg.theta_hat0]
    elif name == "feedforward":
        _set_adapt(cfg, False)
        cfg.feedforward = True
    elif name == "feedforward_adaptive":
        cfg.feedforward = True
    else:
        raise ValueError(f"configuration: unknown (got {name!r}); known: paper, {COMPARISONS}")
    cs.controller = cfg
    return cs


@dataclass
class Run:
    """One closed-loop run: its case study, the log (dict of arrays: the per-cycle log's
    columns, row k the state read at the start of a logged period), the wall time and the plant
    after the last period (``end``, None when unknown: the final figures are then the last
    row's)."""

    name: str
    case: Any
    log: dict[str, np.ndarray]
    wall_time_s: float
    end: RunEnd | None = None


def run_case(cs: Any, name: str = "paper", log_every: int = 10) -> Run:
    """Run a case study for its duration; the log keeps every ``log_every``-th period."""
    loop = _core.ClosedLoop(cs)
    n_steps = round(cs.duration / cs.dt)
    t0 = time.perf_counter()
    log = loop.run(n_steps, log_every)
    wall = time.perf_counter() - t0
    return Run(name, cs, log, wall, run_end(loop))


def _norms(a: np.ndarray) -> np.ndarray:
    return np.asarray(np.linalg.norm(a, axis=1), dtype=float)


def error_metrics(run: Run) -> dict[str, float]:
    """End-effector errors during the motion (the states of 0 < t <= the motion's end, logged
    or the plant after the last period: the state at t = 0 is the start, on the reference) and
    at the end (the plant after the last period), and effort figures (the logged commands)."""
    t = run.log["t"]
    ep = _norms(run.log["e_p"])
    eo = _norms(run.log["e_o"])
    if run.end is not None:  # the state after the last period (no row of the log)
        t = np.append(t, run.end.t)
        ep = np.append(ep, np.linalg.norm(run.end.e_p))
        eo = np.append(eo, np.linalg.norm(run.end.e_o))
    motion_end = run.case.n_travels * run.case.travel_time
    motion = (t > 0.0) & (t <= motion_end + 1e-9)
    ep_final, eo_final = float(ep[-1]), float(eo[-1])
    h0 = run.log["h0"]
    tau = run.log["tau"]
    return {
        "ee_position_error_max_m": float(ep[motion].max()),
        "ee_position_error_rms_m": float(np.sqrt(np.mean(ep[motion] ** 2))),
        "ee_position_error_final_m": ep_final,
        "ee_orientation_error_max": float(eo[motion].max()),
        "ee_orientation_error_rms": float(np.sqrt(np.mean(eo[motion] ** 2))),
        "ee_orientation_error_final": eo_final,
        "vehicle_force_peak_N": float(np.abs(h0[:, :3]).max()),
        "vehicle_moment_peak_Nm": float(np.abs(h0[:, 3:]).max()),
        "joint_torque_peak_Nm": float(np.abs(tau).max()),
        "vehicle_force_rms_N": float(np.sqrt(np.mean(np.sum(h0[:, :3] ** 2, axis=1)))),
        "joint_torque_rms_Nm": float(np.sqrt(np.mean(np.sum(tau**2, axis=1)))),
        "wall_time_s": run.wall_time_s,
    }


def current_parameters(cs: Any, state: Any) -> np.ndarray:
    """The current-related entries of theta (Eq. (14)) that hold the bodies in ``state``.

    The current's wrench on body i is the difference of the body's bias with and without the
    current (damping and added-mass terms); rows are bodies, columns the 9 parameters with the
    restoring entries of the model and the current entries -f_c, -m_c (inertial frame).
    """
    plant = _core.ChainModel(cs.plant)
    still = cs.plant.copy()  # cs.plant is a live view: change a copy
    still.environment.current_W = np.zeros(3)
    no_current = _core.ChainModel(still)
    b_with = _core.body_bias(plant, state)
    b_without = _core.body_bias(no_current, state)
    frames = _core.forward_kinematics(plant, state)
    theta = np.array(_core.true_restoring_parameters(plant))
    for i in range(plant.n_bodies):
        # bias b = ... - w_current, so the current's wrench on the body is -(b_with - b_without)
        w_c = -(b_with[i] - b_without[i])
        R = frames[i][:3, :3]
        theta[i, 3:6] -= R @ w_c[:3]
        theta[i, 6:9] = -(R @ w_c[3:])
    return theta


def paper_metrics(paper: Run, comparisons: dict[str, Run]) -> dict[str, Any]:
    """The metrics file of ``uvms paper`` (interface documented in the README)."""
    cs = paper.case
    metrics: dict[str, Any] = error_metrics(paper)
    cfg = cs.controller
    metrics["n_adapted_parameters"] = int(9 * sum(1 for b in cfg.bodies if b.adapt))
    metrics["n_bodies"] = len(cfg.bodies)
    th_hat = (paper.end.theta_hat if paper.end is not None else paper.log["theta_hat"][-1]).reshape(
        len(cfg.bodies), 9
    )
    th0 = np.array(cfg.theta_hat0)
    final_state = _core.State(len(cfg.bodies) - 1)
    last = paper.end.state if paper.end is not None else None  # the plant after the last period
    final_state.p0_W = last.p0_W if last is not None else paper.log["p0_W"][-1]
    Q0 = last.Q0 if last is not None else paper.log["Q0"][-1]
    final_state.Q0 = Q0 / np.linalg.norm(Q0)
    final_state.q = last.q if last is not None else paper.log["q"][-1]
    th_true = current_parameters(cs, final_state)
    metrics["theta"] = {
        "layout": "rows: bodies 0 (vehicle)..n; columns: W r_G - B r_B (3, body), "
        "(B - W) z - f_c (3, inertial), -m_c (3, inertial); Eq. (14)",
        "initial": th0.tolist(),
        "final": th_hat.tolist(),
        "true_at_final_state": th_true.tolist(),
        "initial_error_norm": float(np.linalg.norm(th0 - th_true)),
        "final_error_norm": float(np.linalg.norm(th_hat - th_true)),
    }
    for name, run in comparisons.items():
        metrics[name] = error_metrics(run)
    return metrics


def euler_rpy(Q: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] (ZYX) of quaternions [eta, eps], for plotting only (Fig. 7)."""
    w, x, y, z = Q[:, 0], Q[:, 1], Q[:, 2], Q[:, 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=1)


def write_figures(run: Run, out: str | os.PathLike[str]) -> list[Path]:
    """Figs. 1-8 of the paper as PNG files ``fig1.png`` ... ``fig8.png`` in ``out``."""
    out = Path(out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = run.log
    t = log["t"]
    q_err = log["q_d"] - log["q"]
    n = q_err.shape[1]
    figures: list[tuple[str, np.ndarray, list[str], str]] = [
        ("End-effector position error", log["e_p"], ["x", "y", "z"], "[m]"),
        ("End-effector orientation error", log["e_o"], ["ε_x", "ε_y", "ε_z"], "[-]"),
        ("Vehicle control forces", log["h0"][:, :3], ["X", "Y", "Z"], "[N]"),
        ("Vehicle control moments", log["h0"][:, 3:], ["K", "M", "N"], "[N m]"),
        ("Joint control torques", log["tau"], [f"τ{i + 1}" for i in range(n)], "[N m]"),
        ("Vehicle position", log["p0_W"], ["x", "y", "z"], "[m]"),
        (
            "Vehicle orientation",
            np.degrees(euler_rpy(log["Q0"])),
            ["roll", "pitch", "yaw"],
            "[deg]",
        ),
        ("Joint position errors", q_err, [f"q̃{i + 1}" for i in range(n)], "[rad]"),
    ]
    paths = []
    for k, (title, data, labels, unit) in enumerate(figures, start=1):
        fig, ax = plt.subplots(figsize=(7.0, 3.6), dpi=110)
        for j, label in enumerate(labels):
            ax.plot(t, data[:, j], label=label, linewidth=1.2)
        ax.set_title(f"Fig. {k}. {title}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8, ncol=min(len(labels), 6))
        fig.tight_layout()
        path = out / f"fig{k}.png"
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths


def write_comparison_figure(
    paper: Run,
    others: dict[str, Run],
    out: str | os.PathLike[str],
    title: str = "End-effector position error, paper's controller and comparison runs",
) -> Path:
    """``comparison.png``: end-effector position error norm of every run on the same task."""
    out = Path(out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 3.6), dpi=110)
    for run in [paper, *others.values()]:
        ax.plot(run.log["t"], _norms(run.log["e_p"]) * 1e3, label=run.name, linewidth=1.2)
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|e_p| [mm]")
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    path = out / "comparison.png"
    fig.savefig(path)
    plt.close(fig)
    return path


def comparison_table(metrics: dict[str, Any], first: str = "paper (adaptive, Eq. (20))") -> str:
    """Markdown table of the paper's run (named ``first``) against the comparison runs."""
    rows = [(first, metrics)] + [(name, metrics[name]) for name in COMPARISONS if name in metrics]
    if "literal_k_theta" in metrics:
        rows.append(("literal K_θ of Eq. (20)", metrics["literal_k_theta"]))
    head = (
        "| run | RMS e_p [mm] | max e_p [mm] | final e_p [mm] | final e_o | "
        "RMS vehicle force [N] | RMS joint torque [N m] |\n|---|---|---|---|---|---|---|\n"
    )
    body = "".join(
        f"| {name} | {m['ee_position_error_rms_m'] * 1e3:.2f} | "
        f"{m['ee_position_error_max_m'] * 1e3:.2f} | {m['ee_position_error_final_m'] * 1e3:.3f} | "
        f"{m['ee_orientation_error_final']:.2e} | {m['vehicle_force_rms_N']:.1f} | "
        f"{m['joint_torque_rms_Nm']:.1f} |\n"
        for name, m in rows
    )
    return head + body


def run_paper(
    out_dir: str | os.PathLike[str],
    comparisons: bool = True,
    figures: bool = True,
    duration: float | None = None,
    progress: Callable[[str], None] | None = None,
    base: Any = None,
    scenario_file: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Run the case study, the comparison runs, write the figures and ``metrics.json``.

    With ``base`` (a CaseStudy, e.g. ``load_scenario_file(path).cs``) the same study runs on
    that system with its own gains: the adaptive controller as configured, then the same
    comparison runs (the ``literal_k_theta`` run only concerns the paper's Eq. (20), so not).

    ``paper_log.npz`` holds the controller's run (``ClosedLoop.run``'s columns) and ``run_meta``,
    a JSON string naming its scenario (``scenario_file`` when given) and model (name, joint count,
    fingerprint), so that ``uvms animate`` finds and checks the model of the log."""
    if duration is not None:
        if isinstance(duration, bool) or not isinstance(duration, int | float):
            kind = type(duration).__name__
            raise TypeError(f"duration: must be a number of seconds (got {kind})")
        if not (math.isfinite(duration) and duration > 0.0):
            raise ValueError(f"duration: must be finite and > 0 s (got {duration})")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _msg: None)

    def case(name: str, reading: Any = None) -> Any:
        cs = configure(name, reading, base)
        if duration is not None:
            cs.duration = float(duration)
        return cs

    t0 = time.perf_counter()
    say("running the paper's controller")
    paper = run_case(case("paper"), "paper" if base is None else "adaptive")
    others: dict[str, Run] = {}
    if comparisons:
        for name in COMPARISONS:
            say(f"running comparison: {name}")
            others[name] = run_case(case(name), name)
        if base is None:
            say("running comparison: literal_k_theta")
            others["literal_k_theta"] = run_case(
                case("paper", _core.KThetaReading.Literal), "literal_k_theta"
            )
    metrics = paper_metrics(paper, others)
    metrics["wall_time_s"] = paper.wall_time_s
    metrics["total_wall_time_s"] = time.perf_counter() - t0
    metrics["duration_s"] = paper.case.duration
    metrics["dt_s"] = paper.case.dt
    if figures:
        say("writing figures")
        write_figures(paper, out)
        if others and base is None:
            write_comparison_figure(paper, others, out)
        elif others:
            title = "End-effector position error, the adaptive controller and comparison runs"
            write_comparison_figure(paper, others, out, title)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if comparisons:
        first = "paper (adaptive, Eq. (20))" if base is None else "adaptive (the scenario's gains)"
        (out / "comparison.md").write_text(comparison_table(metrics, first))
    from .cycle_log import model_meta

    run_meta: dict[str, Any] = {
        "writer": "uvms paper",
        "scenario": "paper",
        "model": model_meta(paper.case.plant),
    }
    if scenario_file is not None:
        run_meta["scenario"] = _core.load_scenario_file(os.fspath(scenario_file)).name
        run_meta["scenario_file"] = str(Path(scenario_file).resolve())
    np.savez_compressed(
        out / "paper_log.npz",
        **paper.log,  # type: ignore[arg-type]
        run_meta=np.array(json.dumps(run_meta)),
    )
    return metrics
