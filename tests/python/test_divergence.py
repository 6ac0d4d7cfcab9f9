"""A simulation never hands back a non-finite state: Simulator.step/run/run_inputs and
ClosedLoop.step/run raise uvms.DivergenceError naming the step, the time and the first
non-finite value, with the rows before it kept and the state left at the last finite one; the
stability limit of the integrator on the quadratic drag (Simulator.stable_speed_limits) is
computed from the model and holds: a body just below it integrates stably, one well above it
diverges and is caught. `uvms run` and the fault table report a diverged run as diverged."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import uvms
from uvms.cli import main

PAPER = Path(__file__).resolve().parents[2] / "scenarios" / "paper.yaml"
RK4_BOUND = 2.785293563405282  # |1 + z + z^2/2 + z^3/6 + z^4/24| = 1 at z = -RK4_BOUND


def all_finite(rows: dict[str, np.ndarray]) -> bool:
    return all(bool(np.isfinite(v).all()) for v in rows.values())


def test_issue_example_raises_at_step_two_keeping_the_rows_before():
    """The absurd but finite inputs: step 2 overflows; the error names it and its time, the
    rows t = 0 and t = 0.001 are kept (finite) and the simulator holds the last finite state."""
    sim = uvms.Simulator(uvms.model("paper"), dt=1e-3)
    with pytest.raises(uvms.DivergenceError) as err:
        sim.run(100, h0=[1e12, 0, 0, 0, 0, 1e12], tau=[1e9] * 6)
    e = err.value
    assert isinstance(e, RuntimeError)
    assert e.step == 2
    assert e.time == pytest.approx(0.002, abs=1e-15)
    field, index = e.quantity.rstrip("]").split("[")
    assert field in ("p0_W", "Q0", "nu0", "q", "qdot")
    assert 0 <= int(index) < 6
    assert not math.isfinite(e.value)
    msg = str(e)
    assert msg.startswith(f"simulation diverged at step 2 (t = 0.002 s): {e.quantity} = ")
    assert "the state is kept at t = 0.001 s" in msg
    # why: the last finite state yaws far faster than RK4 is stable for at 1 kHz
    assert "times the stable limit" in msg
    assert "rk4 at dt = 0.001 s" in msg
    rows = e.rows
    assert set(rows) == {"t", "p0_W", "Q0", "nu0", "q", "qdot"}
    assert rows["t"].tolist() == pytest.approx([0.0, 0.001], abs=1e-15)
    assert rows["nu0"].shape == (2, 6)
    assert rows["q"].shape == (2, 6)
    assert all_finite(rows)
    x = sim.state
    assert np.isfinite(np.concatenate([x.p0_W, x.Q0, x.nu0, x.q, x.qdot])).all()
    assert sim.time == pytest.approx(0.001, abs=1e-15)
    assert np.array_equal(x.nu0, rows["nu0"][1])
    ratio = sim.speed_ratio()
    assert ratio["ratio"] > 1.0
    assert ratio["limit"] == sim.stable_speed_limits()[ratio["body"], ratio["axis"]]
    assert f"{ratio['ratio']:.6g} times" in msg


def test_step_raises_and_keeps_the_state_and_time():
    sim = uvms.Simulator(uvms.model("paper"), dt=1e-3)
    h0, tau = [1e12, 0, 0, 0, 0, 1e12], [1e9] * 6
    sim.step(h0, tau)  # finite, if absurd
    before = sim.state
    with pytest.raises(uvms.DivergenceError) as err:
        sim.step(h0, tau)
    e = err.value
    assert e.step == 1
    assert e.rows is None
    assert e.time == pytest.approx(0.002, abs=1e-15)
    assert sim.time == pytest.approx(0.001, abs=1e-15)
    assert np.array_equal(sim.state.nu0, before.nu0)
    assert np.array_equal(sim.state.q, before.q)
    # the simulator goes on from the kept state with sane inputs
    sim.set_state(uvms.State(6))
    sim.step([0.0] * 6, [0.0] * 6)
    assert sim.time == pytest.approx(0.002, abs=1e-15)


def test_run_inputs_raises_with_the_rows_before():
    sim = uvms.Simulator(uvms.model("paper"), dt=1e-3)
    h0 = np.zeros((20, 6))
    h0[5:, 5] = 1e12  # absurd from step 6 on
    with pytest.raises(uvms.DivergenceError) as err:
        sim.run_inputs(h0, np.zeros((20, 6)))
    e = err.value
    assert e.step > 6
    assert len(e.rows["t"]) == e.step
    assert all_finite(e.rows)
    assert e.rows["t"][-1] == pytest.approx(sim.time, abs=1e-15)


def test_the_divergence_attributes_exist_on_the_class():
    assert issubclass(uvms.DivergenceError, RuntimeError)
    e = uvms.DivergenceError("x")
    assert (e.step, e.time, e.quantity, e.value, e.rows) == (None, None, None, None, None)


def test_closed_loop_with_an_absurd_gain_raises_with_the_rows_before():
    cs = uvms.paper_case_study()
    cfg = cs.controller
    bodies = cfg.bodies
    for b in bodies:
        b.K_v = 1e12 * np.asarray(b.K_v)
    cfg.bodies = bodies
    cs.controller = cfg
    loop = uvms.ClosedLoop(cs)
    with pytest.raises(uvms.DivergenceError) as err:
        loop.run(2000, 1)
    e = err.value
    assert e.step >= 1
    assert str(e).startswith(f"closed loop diverged at control period {e.step} (t = ")
    assert len(e.rows["t"]) == e.step - 1
    assert e.rows["theta_hat"].shape == (e.step - 1, 63)
    assert all_finite(e.rows)
    x = loop.state
    assert np.isfinite(np.concatenate([x.p0_W, x.Q0, x.nu0, x.q, x.qdot])).all()
    # logging every 7th period (periods 0, 7, ...): only the rows of the periods before the one
    # that diverged (period e.step - 1, counted from 0)
    loop = uvms.ClosedLoop(cs)
    with pytest.raises(uvms.DivergenceError) as err7:
        loop.run(2000, 7)
    assert err7.value.step == e.step
    assert len(err7.value.rows["t"]) == len(range(0, e.step - 1, 7))
    for k in err7.value.rows:
        assert np.array_equal(err7.value.rows[k], e.rows[k][::7]), k
    # step() likewise
    loop = uvms.ClosedLoop(cs)
    for _ in range(e.step - 1):
        loop.step()
    with pytest.raises(uvms.DivergenceError) as err1:
        loop.step()
    assert err1.value.step == 1
    assert err1.value.rows is None
    assert err1.value.time == pytest.approx(e.time, abs=1e-12)


def test_closed_loop_with_an_absurd_sensor_noise_fault_raises():
    cs = uvms.paper_case_study()
    f = uvms.FaultConfig()
    f.noise_nu0 = [1e300] * 6  # the measured twist: absurd; the command overflows
    cs.faults = f
    with pytest.raises(uvms.DivergenceError) as err:
        uvms.ClosedLoop(cs).run(100, 1)
    assert err.value.step >= 1
    assert all_finite(err.value.rows)


def test_a_moderate_closed_loop_is_unchanged():
    """The paper's task: no divergence, every row, the state far below the stable speed."""
    cs = uvms.paper_case_study()
    log = uvms.ClosedLoop(cs).run(300, 10)
    assert len(log["t"]) == 30
    assert all_finite(log)


def lone_body(m: float, m_a: float, d: float, q: float) -> uvms.ChainModel:
    """A neutral body alone whose surge obeys (m + m_a) du/dt = F - d u - q |u| u exactly."""
    p = uvms.nps_auv2_chain_parameters(0)
    env = p.environment
    env.current_W = [0.0, 0.0, 0.0]
    p.environment = env
    b = p.vehicle
    b.mass = m
    b.r_G = [0.0, 0.0, 0.0]
    b.r_B = [0.0, 0.0, 0.0]
    b.I_G = 100.0 * np.eye(3)
    b.volume = m / env.rho
    MA = np.zeros((6, 6))
    MA[0, 0] = m_a
    b.M_A = MA
    damp = uvms.Damping()
    D = np.zeros((6, 6))
    D[0, 0] = d
    damp.D_lin = D
    dq = np.zeros(6)
    dq[0] = q
    damp.D_quad = dq
    b.damping = damp
    p.vehicle = b
    return uvms.ChainModel(p)


M, MA, D, Q = 50.0, 10.0, 5.0, 20.0


@pytest.mark.parametrize(
    ("integrator", "bound"), [("rk4", RK4_BOUND), ("semi_implicit_euler", 2.0)]
)
def test_stable_speed_limit_is_the_linearised_bound(integrator, bound):
    dt = 0.01
    sim = uvms.Simulator(lone_body(M, MA, D, Q), dt, integrator)
    lim = sim.stable_speed_limits()
    assert lim.shape == (1, 6)
    assert lim[0, 0] == pytest.approx((bound * (M + MA) / dt - D) / (2 * Q), rel=1e-12)
    assert np.isinf(lim[0, 1:]).all()  # no quadratic damping on the other axes


def surge(integrator: str, u0: float, force: float, steps: int) -> tuple[float, int]:
    """Surge speed after `steps` steps, and 0; or the kept speed and the number of the step
    that diverged (the first non-finite value must be the surge speed, the kept one finite)."""
    sim = uvms.Simulator(lone_body(M, MA, D, Q), 0.01, integrator)
    x = uvms.State(0)
    x.nu0 = [u0, 0, 0, 0, 0, 0]
    sim.set_state(x)
    h0 = [force, 0, 0, 0, 0, 0]
    try:
        sim.run(steps, h0, [])
    except uvms.DivergenceError as e:
        if e.quantity != "nu0[0]" or not np.isfinite(sim.state.nu0).all():
            raise AssertionError(f"unexpected divergence: {e}") from e
        return float(sim.state.nu0[0]), e.step
    return float(sim.state.nu0[0]), 0


@pytest.mark.parametrize("integrator", ["rk4", "semi_implicit_euler"])
def test_just_below_the_limit_stays_finite_well_above_it_diverges(integrator):
    s_max = uvms.Simulator(lone_body(M, MA, D, Q), 0.01, integrator).stable_speed_limits()[0, 0]

    def force(u: float) -> float:  # the constant force whose steady speed is u
        return D * u + Q * u * u

    u_ss = 0.95 * s_max
    u, diverged = surge(integrator, 1.001 * u_ss, force(u_ss), 3000)
    assert diverged == 0
    assert u == pytest.approx(u_ss, rel=1e-9)  # settles on the steady speed
    u, diverged = surge(integrator, 0.95 * s_max, 0.0, 3000)  # coasting to rest
    assert diverged == 0
    assert 0.0 < u < 0.01 * s_max
    _, diverged = surge(integrator, 0.0, force(2.0 * s_max), 3000)
    assert diverged > 0


def test_paper_limits_are_far_above_the_case_study_speeds():
    sim = uvms.Simulator(uvms.model("paper"), dt=1e-3)
    lim = sim.stable_speed_limits()
    assert lim.shape == (7, 6)
    # the vehicle's surge from NPS AUV II: m + X_u = 6020.24 kg, d = 100, q = 54.1
    assert lim[0, 0] == pytest.approx((RK4_BOUND * 6020.24 / 1e-3 - 100) / (2 * 54.1), rel=1e-12)
    assert np.isinf(lim[0, 3])  # roll: no quadratic damping
    assert (lim > 10.0).all()  # m/s, rad/s: far above a vehicle's speeds at 1 kHz
    cs = uvms.paper_case_study()
    log = uvms.ClosedLoop(cs).run(2000, 100)
    assert np.abs(log["nu0"]).max() < 1e-3 * lim[0].min()


def diverging_scenario(tmp_path: Path) -> Path:
    """The paper's scenario with the vehicle yawing at 3e5 rad/s: 34x its stable limit at 1 kHz."""
    text = PAPER.read_text()
    old = "  nu0: [0, 0, 0, 0, 0, 0]  # body twist"
    assert old in text
    path = tmp_path / "diverging.yaml"
    path.write_text(text.replace(old, "  nu0: [0, 0, 0, 0, 0, 3e5]", 1))
    return path


def test_cli_run_reports_a_diverged_run_and_writes_the_cycles_before(tmp_path, capsys):
    out = tmp_path / "o"
    status = main(["run", str(diverging_scenario(tmp_path)), "--out", str(out), "--duration", "1"])
    assert status == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged"
    d = summary["diverged"]
    assert err[0].startswith(f"uvms run: diverged at t = {d['time_s']:g} s ({d['quantity']} = ")
    assert f"control period {d['control_period']})" in err[0]
    assert summary["ee_position_error_final_m"] is None
    log = uvms.read_log(out / "log.npz")
    assert log.rows == d["control_period"] - 1 == summary["cycles"]
    assert log.meta["status"] == "diverged"
    assert all(np.isfinite(log[c]).all() for c in ("t", "p0_W", "Q0", "nu0", "q", "qdot", "h0"))


def test_cli_run_json_reports_the_divergence(tmp_path, capsys):
    out = tmp_path / "o"
    argv = ["run", str(diverging_scenario(tmp_path)), "--out", str(out), "--json"]
    assert main([*argv, "--duration", "1"]) == 3
    summary = json.loads(capsys.readouterr().out)
    assert summary["status"] == "diverged"
    assert summary["diverged"]["quantity"]


def test_fault_table_reports_a_diverged_run(monkeypatch):
    from uvms import faults

    def absurd(f: uvms.FaultConfig, cs: uvms.CaseStudy) -> None:
        f.noise_nu0 = [1e300] * 6

    extra = faults.Fault("absurd", "absurd noise", absurd, False)
    monkeypatch.setattr(faults, "FAULTS", (*faults.FAULTS, extra))
    run = faults.run_fault("absurd", duration=0.05)
    assert run.diverged is not None
    m = faults.fault_metrics(run)
    assert m["finite"] is False
    assert m["ee_position_error_max_m"] is None
    assert m["diverged"]["quantity"]
    row = faults.fault_table([m]).splitlines()[-1]
    assert row.startswith(f"| absurd | diverged at t = {m['diverged']['time_s']:.4g} s (")
    assert row.count("|") == 11


def test_plant_server_answers_a_diverging_command_with_the_non_finite_value():
    """The server keeps its simulator finite and shows the client where it diverged."""
    import socket
    import struct
    import threading

    from uvms import plant_server as ps

    cs = uvms.paper_case_study()
    ports: list[int] = []
    ready = threading.Event()

    def on_ready(port: int) -> None:
        ports.append(port)
        ready.set()

    stats: list[ps.ServerStats] = []
    server = threading.Thread(
        target=lambda: stats.append(ps.serve(cs, 0, idle_timeout=1.0, max_runs=1, ready=on_ready))
    )
    server.start()
    assert ready.wait(10.0)
    addr = ("127.0.0.1", ports[0])
    n = 6
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(5.0)
    try:
        sock.sendto(ps.HEADER.pack(b"UVMS", ps.VERSION, ps.HELLO, n, 0), addr)
        sock.recvfrom(65536)
        command = np.array([1e12, 0, 0, 0, 0, 1e12] + [1e9] * n, dtype="<f8").tobytes()
        bodies = []
        for seq in range(3):
            head = ps.HEADER.pack(b"UVMS", ps.VERSION, ps.COMMAND, n, seq)
            sock.sendto(head + command + struct.pack("<Q", 0), addr)
            data, _ = sock.recvfrom(65536)
            bodies.append(np.frombuffer(data, "<f8", 14 + 2 * n, ps.HEADER.size))
        sock.sendto(ps.HEADER.pack(b"UVMS", ps.VERSION, ps.BYE, n, 3), addr)
    finally:
        sock.close()
        server.join(10.0)
    assert np.isfinite(bodies[0]).all()  # step 1 is finite, if absurd
    assert not np.isfinite(bodies[1]).all()  # step 2 diverged: the client sees it
    assert np.isfinite(bodies[1][0])  # at the time of the last finite state
    assert stats[0].diverged >= 1


@pytest.mark.parametrize("chunk_steps", [1, 1000])
def test_run_closed_loop_counts_the_periods_of_the_whole_run(tmp_path, chunk_steps):
    """uvms run's loop runs in chunks: the period named is the run's, not the chunk's."""
    cs = uvms.load_scenario_file(str(diverging_scenario(tmp_path))).cs
    cs.duration = 0.01
    with pytest.raises(uvms.DivergenceError) as err:
        uvms.run_closed_loop(cs, "diverging", chunk_steps=chunk_steps)
    e = err.value
    assert e.step == 2
    assert str(e).startswith("closed loop diverged at control period 2 (t = 0.002 s): ")
    assert len(e.rows["t"]) == 1
    assert e.log.rows == 1
    assert e.log.meta["diverged"]["control_period"] == 2
    assert e.wall_time_s >= 0.0
