"""The paper's case study (Sec. 4) and its claims, held on the run of ``uvms paper``.

Thresholds (chosen from the physics of the case study, see the README "The case study"):
- "errors small in the transients": with the gains of Eq. (20) the closed loop is soft (vehicle
  stiffness K_v,0 Λ₀ ≈ 3.6 kN/m against a ~0.2 kN current force, arm joints ≈ 5 kN m/rad against
  30 % restoring errors), so the transient error is set by the initial estimation error, not by
  the tracking dynamics. We hold: max end-effector error during the motion below 15 cm (43 % of
  the 35 cm line) and below the adaptation-off and PD-only runs.
- "converging to zero at steady state": the final error is below 10 % of the adaptation-off
  final error, and the error decreases monotonically (on 5 s windows) over the hold.
- "smooth and bounded": every output finite, peaks below generous physical bounds, and no
  jump between logged samples (10 ms) larger than 5 % of the peak of its group (no chattering;
  the largest, 3 %, is in the first 20 ms as the loop takes up the initial estimation error).
- "learns the current": the vehicle's inertial x and y control forces at the end oppose the
  current (negative, as ν_c = [0.1, 0.3] m/s pushes towards +x, +y), and the current entries of
  θ̂₀ move from 0 towards their true values (the sign of θ₀[3:5] matches and the error shrinks).
- "adaptation helps": adaptation off has a final error at least 5× larger.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys

import numpy as np
import pytest
import uvms
from uvms import case_study as cs_mod
from uvms.cli import main

LINE_M = 0.35


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    metrics = cs_mod.run_paper(out)
    log = dict(np.load(out / "paper_log.npz"))
    return out, metrics, log


def test_metrics_interface(paper_run):
    out, metrics, _ = paper_run
    on_disk = json.loads((out / "metrics.json").read_text())
    keys = [
        "ee_position_error_max_m",
        "ee_position_error_rms_m",
        "ee_position_error_final_m",
        "ee_orientation_error_max",
        "ee_orientation_error_final",
        "n_adapted_parameters",
        "wall_time_s",
    ]
    for k in keys:
        assert k in on_disk, k
        assert np.isfinite(on_disk[k]), k
    for name in cs_mod.COMPARISONS:
        for k in keys[:5]:
            assert k in on_disk[name], (name, k)
    assert on_disk["n_adapted_parameters"] == 63  # 9 (n + 1), Sec. 3
    assert metrics["duration_s"] == pytest.approx(60.0)
    for name in [f"fig{k}" for k in range(1, 9)] + ["comparison"]:
        png = (out / f"{name}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(png) > 10_000  # a real plot, not an empty canvas


def test_errors_small_in_transients(paper_run):
    _, m, _ = paper_run
    assert m["ee_position_error_max_m"] < 0.15
    assert m["ee_position_error_max_m"] < m["adaptation_off"]["ee_position_error_max_m"]
    assert m["ee_position_error_max_m"] < m["pd_only"]["ee_position_error_max_m"]
    assert m["ee_orientation_error_max"] < 0.05  # ~6 degrees


def test_errors_converge_at_steady_state(paper_run):
    _, m, log = paper_run
    assert m["ee_position_error_final_m"] < 0.1 * m["adaptation_off"]["ee_position_error_final_m"]
    assert m["ee_orientation_error_final"] < m["adaptation_off"]["ee_orientation_error_final"]
    t = log["t"]
    ep = np.linalg.norm(log["e_p"], axis=1)
    windows = [ep[(t > a) & (t <= a + 5.0)].mean() for a in np.arange(20.0, 60.0, 5.0)]
    assert all(b < a for a, b in itertools.pairwise(windows)), windows


def test_efforts_smooth_and_bounded(paper_run):
    _, m, log = paper_run
    # the log holds every 10th control period (10 ms); a jump is compared with the peak of its
    # group (forces, moments, torques)
    for key, cols in (("h0", slice(0, 3)), ("h0", slice(3, 6)), ("tau", slice(None))):
        u = log[key][:, cols]
        assert np.isfinite(u).all()
        peak = np.abs(u).max()
        jumps = np.abs(np.diff(u, axis=0)).max()
        assert jumps <= 0.05 * peak, (key, cols, jumps, peak)
    assert m["vehicle_force_peak_N"] < 5_000.0
    assert m["vehicle_moment_peak_Nm"] < 5_000.0
    assert m["joint_torque_peak_Nm"] < 2_000.0


def test_controller_learns_the_current(paper_run):
    _, m, log = paper_run
    Q = log["Q0"][-1]
    R0 = uvms.quat_to_rotation(Q / np.linalg.norm(Q))
    f_W = R0 @ log["h0"][-1][:3]
    assert f_W[0] < 0.0
    assert f_W[1] < 0.0
    theta = m["theta"]
    true0 = np.array(theta["true_at_final_state"][0])
    final0 = np.array(theta["final"][0])
    initial0 = np.array(theta["initial"][0])
    assert np.all(initial0[3:5] == 0.0)  # current entries start at zero (Sec. 4)
    assert np.all(np.sign(final0[3:5]) == np.sign(true0[3:5]))
    assert np.linalg.norm(final0[3:5] - true0[3:5]) < 0.8 * np.linalg.norm(true0[3:5])


def test_adaptation_helps(paper_run):
    _, m, _ = paper_run
    assert m["adaptation_off"]["ee_position_error_final_m"] > 5.0 * m["ee_position_error_final_m"]
    # the literal reading of K_theta in Eq. (20) adapts too slowly to matter (README)
    lit = m["literal_k_theta"]["ee_position_error_final_m"]
    off = m["adaptation_off"]["ee_position_error_final_m"]
    assert lit == pytest.approx(off, rel=0.02)


def test_theta_hat_bounded(paper_run):
    _, _, log = paper_run
    th = log["theta_hat"]
    assert np.isfinite(th).all()
    assert np.abs(th).max() < 1e4


def test_few_lines_of_python_match_the_command(paper_run):
    _, m, _ = paper_run
    cs = uvms.paper_case_study()
    loop = uvms.ClosedLoop(cs)
    log = loop.run(round(cs.duration / cs.dt), 10)
    assert log["t"][-1] == pytest.approx(cs.duration - 10 * cs.dt, abs=1e-9)  # periods 0, 10, ...
    e_p, _ = loop.end_effector_error()  # the state after the last period
    assert np.linalg.norm(e_p) == pytest.approx(m["ee_position_error_final_m"], rel=1e-12)


def test_controller_step_returns_fresh_copies():
    """AdaptiveController.step returns (h0, tau), Eqs. (17)-(18): new float64 arrays equal to the
    h0 and tau properties, bit for bit, that the caller owns (writing them changes nothing)."""
    cs = uvms.paper_case_study()
    c = uvms.AdaptiveController(uvms.ChainModel(cs.nominal), cs.controller)
    d = uvms.Desired(6)
    d.q = cs.initial.q + 0.1
    first = c.step(cs.initial, d, cs.dt)
    h0, tau = first
    assert isinstance(first, tuple)
    assert len(first) == 2
    for a in (h0, tau):
        assert a.dtype == np.float64
        assert a.shape == (6,)
        assert a.flags.writeable
        assert a.flags.owndata
    assert np.array_equal(h0, c.h0)
    assert np.array_equal(tau, c.tau)
    assert np.any(tau != 0.0)
    saved = tau.copy()
    h0[:] = 1e9
    tau[:] = -1e9
    assert np.array_equal(c.tau, saved)
    h0_next, tau_next = c.step(cs.initial, d, cs.dt)
    assert h0_next is not h0
    assert tau_next is not tau
    assert np.all(np.abs(tau_next) < 1e6)


def test_cli_in_process(tmp_path, capsys):
    rc = main(["paper", "--out", str(tmp_path), "--duration", "1", "--no-comparisons", "--quiet"])
    assert rc == 0
    assert (tmp_path / "metrics.json").exists()
    assert (tmp_path / "fig8.png").exists()
    assert "ee_position_error_final_m" in capsys.readouterr().out


def test_cli_rejects_bad_duration(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["paper", "--duration", "-1"])
    assert exc.value.code == 2
    assert "-1" in capsys.readouterr().err


def test_python_m_uvms_help():
    out = subprocess.run(
        [sys.executable, "-m", "uvms", "--help"], capture_output=True, text=True, check=True
    )
    assert "paper" in out.stdout


def test_unknown_configuration_names_the_value():
    with pytest.raises(ValueError, match="bogus"):
        cs_mod.configure("bogus")
