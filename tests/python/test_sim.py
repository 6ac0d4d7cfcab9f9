"""Simulator bindings: step/run agreement, log shapes and copies, the GIL release of run(),
conservation and equilibrium checks, and a generous real-time budget."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
import uvms

LOG_KEYS = ("t", "p0_W", "Q0", "nu0", "q", "qdot")


def conservative_parameters(dry: bool, name: str = "paper") -> uvms.ChainParameters:
    """A named system (default the paper's) with no gravity, current, damping or friction:
    kinetic energy (with the added fluid's) is conserved. dry=True also drops the water."""
    p = uvms.parameters_by_name(name)
    if dry:
        p = uvms.make_dry(p)
    p.environment.g = 0.0
    p.environment.current_W = [0.0, 0.0, 0.0]
    p.vehicle.damping = uvms.Damping()
    links = p.links
    for b in links:
        b.damping = uvms.Damping()
    p.links = links
    joints = p.joints
    for j in joints:
        j.friction = 0.0
    p.joints = joints
    return p


def test_run_equals_repeated_steps(paper_model, rng, make_state):
    """run(N) performs the same arithmetic as N calls of step(): bit-identical."""
    n = paper_model.n_links
    x0 = make_state(paper_model, rng, speed=0.2)
    h0, tau = 100.0 * rng.normal(size=6), 10.0 * rng.normal(size=n)
    a, b = uvms.Simulator(paper_model), uvms.Simulator(paper_model)
    a.set_state(x0)
    b.set_state(x0)
    N = 50
    log = a.run(N, h0, tau)
    for k in range(N):
        b.step(h0, tau)
        for key in ("p0_W", "Q0", "nu0", "q", "qdot"):
            np.testing.assert_array_equal(log[key][k + 1], getattr(b.state, key), err_msg=key)
    assert a.time == b.time == pytest.approx(N * 1e-3)
    np.testing.assert_array_equal(log["t"][-1], b.time)


def _layouts(a: np.ndarray) -> dict[str, object]:
    """The values of the float64 vector `a` in every form an array argument may take: the ones
    the bindings take in place and the ones NumPy converts first."""
    strided = np.zeros(2 * a.size)
    strided[::2] = a
    unaligned = np.frombuffer(bytearray(8 * a.size + 1), dtype=np.uint8)[1:].view(np.float64)
    unaligned[:] = a
    readonly = a.copy()
    readonly.flags.writeable = False
    return {
        "float64": a.copy(),
        "list": a.tolist(),
        "tuple": tuple(a.tolist()),
        "strided view": strided[::2],
        "big-endian": a.astype(">f8"),
        "unaligned": unaligned,
        "read-only": readonly,
        "column of a 2-D array": np.asfortranarray(np.tile(a[:, None], (1, 2)))[:, 0],
    }


def test_every_array_layout_steps_the_same(paper_model, rng, make_state):
    """Simulator.step reads an array argument in place when it already is a C-contiguous aligned
    native float64 array and converts it otherwise: every layout of the same numbers gives the
    same step, bit for bit, and the arguments are left as they were."""
    n = paper_model.n_links
    x0 = make_state(paper_model, rng, speed=0.2)
    h0 = np.round(100.0 * rng.normal(size=6))  # integers: exact in int and float32 too
    tau = np.round(10.0 * rng.normal(size=n))
    ref = uvms.Simulator(paper_model, 1e-3)
    ref.set_state(x0)
    ref.step(h0, tau)
    expected = ref.state
    forms = {**_layouts(h0), "int64": h0.astype(np.int64), "float32": h0.astype(np.float32)}
    for name, h0_form in forms.items():
        before = np.array(h0_form, dtype=float, copy=True)
        for tau_form in _layouts(tau).values():
            s = uvms.Simulator(paper_model, 1e-3)
            s.set_state(x0)
            s.step(h0_form, tau_form)
            for field in ("p0_W", "Q0", "nu0", "q", "qdot"):
                assert np.array_equal(getattr(s.state, field), getattr(expected, field)), (
                    name,
                    field,
                )
        np.testing.assert_array_equal(np.asarray(h0_form, dtype=float), before, err_msg=name)


def test_array_arguments_are_checked_on_both_paths(paper_model):
    """The in-place path checks like the converting one: the shape and finiteness of an argument
    that is already a float64 array, and TypeError for what NumPy cannot convert."""
    s = uvms.Simulator(paper_model, 1e-3)
    n = paper_model.n_links
    with pytest.raises(ValueError, match=r"h0: must have shape \(6,\) \(got shape \(5,\)\)"):
        s.step(np.zeros(5), np.zeros(n))
    with pytest.raises(ValueError, match=r"tau: must have shape"):
        s.step(np.zeros(6), np.zeros((n, 1)))
    with pytest.raises(ValueError, match="h0: must be finite"):
        s.step(np.array([0.0, 0.0, np.nan, 0.0, 0.0, 0.0]), np.zeros(n))
    with pytest.raises(ValueError, match="tau: must be finite"):
        s.step(np.zeros(6), np.full(2 * n, np.inf)[::2])
    with pytest.raises(TypeError, match="incompatible function arguments"):
        s.step("abcdef", np.zeros(n))
    with pytest.raises(ValueError, match=r"tau: must have shape \(6,\) \(got shape \(\)\)"):
        s.step(np.zeros(6), None)  # NumPy makes a 0-d array of None
    assert s.time == 0.0  # nothing was stepped


def test_run_log_shapes_and_initial_row(paper_model, rng, make_state):
    n = paper_model.n_links
    sim = uvms.Simulator(paper_model, dt=2e-3)
    x0 = make_state(paper_model, rng, speed=0.1)
    sim.set_state(x0)
    N = 25
    log = sim.run(N, np.zeros(6), np.zeros(n))
    assert set(log) == set(LOG_KEYS)
    expected = {"t": (N + 1,), "p0_W": (N + 1, 3), "Q0": (N + 1, 4), "nu0": (N + 1, 6)}
    expected |= {"q": (N + 1, n), "qdot": (N + 1, n)}
    for key, shape in expected.items():
        assert log[key].shape == shape, key
        assert log[key].dtype == np.float64
    np.testing.assert_allclose(log["t"], 2e-3 * np.arange(N + 1), atol=1e-15)
    np.testing.assert_array_equal(log["q"][0], x0.q)
    np.testing.assert_allclose(log["Q0"][0], x0.Q0 / np.linalg.norm(x0.Q0), atol=1e-15)
    # the quaternion stays unit (projection at every step)
    np.testing.assert_allclose(np.linalg.norm(log["Q0"], axis=1), 1.0, atol=1e-14)
    # run(0) logs the initial state only
    assert sim.run(0, np.zeros(6), np.zeros(n))["t"].shape == (1,)


def test_run_log_and_state_are_copies(paper_model):
    n = paper_model.n_links
    sim = uvms.Simulator(paper_model)
    log = sim.run(3, np.zeros(6), np.zeros(n))
    q_before = sim.state.q
    log["q"][:] = 99.0
    with pytest.raises(ValueError, match="read-only"):
        sim.state.q[:] = 42.0  # a read-only copy
    x = sim.state
    x.q = np.full(n, 7.0)
    np.testing.assert_array_equal(sim.state.q, q_before)
    log2 = sim.run(1, np.zeros(6), np.zeros(n))
    assert not np.shares_memory(log2["q"], log["q"])
    np.testing.assert_array_equal(log2["q"][0], q_before)


def test_run_inputs_equals_steps_with_the_same_rows(paper_model, rng):
    n = paper_model.n_links
    N = 20
    h0 = 50.0 * rng.normal(size=(N, 6))
    tau = 5.0 * rng.normal(size=(N, n))
    a, b = uvms.Simulator(paper_model), uvms.Simulator(paper_model)
    log = a.run_inputs(h0, tau)
    assert log["q"].shape == (N + 1, n)
    for k in range(N):
        b.step(h0[k], tau[k])
    np.testing.assert_array_equal(log["q"][-1], b.state.q)
    np.testing.assert_array_equal(log["nu0"][-1], b.state.nu0)
    # lists and integer arrays are accepted
    c = uvms.Simulator(paper_model)
    c.run_inputs(h0.astype(int).tolist(), np.zeros((N, n), dtype=int))
    assert c.time == pytest.approx(N * 1e-3)


def test_run_in_a_thread_does_not_block_the_main_thread(paper_model):
    """run() releases the GIL: the main thread keeps executing Python while it goes on."""
    n = paper_model.n_links
    sim = uvms.Simulator(paper_model)
    n_steps = 4000  # ~0.1-0.5 s of C++ work
    result: dict = {}

    def worker() -> None:
        t0 = time.perf_counter()
        result["log"] = sim.run(n_steps, np.zeros(6), np.zeros(n))
        result["duration"] = time.perf_counter() - t0

    thread = threading.Thread(target=worker)
    ticks = []
    thread.start()
    while thread.is_alive():
        ticks.append(time.perf_counter())  # main-thread Python work
        sum(range(200))
    thread.join()
    assert result["log"]["t"].shape == (n_steps + 1,)
    # had run() held the GIL, the main thread would have been frozen for the whole run: a few
    # ticks separated by one gap as long as the run. With the GIL released it ticks throughout.
    assert len(ticks) > 100
    gaps = np.diff(ticks)
    assert gaps.max() < 0.5 * result["duration"]


@pytest.mark.parametrize("name", ["paper", "bluerov2_alpha5"])
@pytest.mark.parametrize("dry", [True, False], ids=["dry", "added_mass"])
def test_kinetic_energy_is_conserved_in_free_motion(dry, name, rng, make_state):
    """No gravity, damping, current or friction: T (bodies + added fluid) is constant; RK4 at
    1 kHz over 1 s keeps it to ~1e-10 relative (error O(dt^4) per unit time)."""
    model = uvms.ChainModel(conservative_parameters(dry, name))
    sim = uvms.Simulator(model)
    sim.set_state(make_state(model, rng, speed=0.5))
    T0 = sim.kinetic_energy()
    assert T0 > 1.0
    assert pytest.approx(uvms.kinetic_energy(model, sim.state), rel=1e-14) == T0
    log = sim.run(1000, np.zeros(6), np.zeros(model.n_links))
    T1 = sim.kinetic_energy()
    ENERGY_TOL = 1e-8  # relative drift budget over 1 s
    assert abs(T1 - T0) < ENERGY_TOL * T0
    assert np.abs(log["nu0"][-1] - log["nu0"][0]).max() > 1e-3  # it did move


def test_neutral_vehicle_without_current_stays_at_rest():
    """NPS AUV II alone: B = W, CoB straight above the CoG, no current: an equilibrium."""
    p = uvms.nps_auv2_chain_parameters(0)
    p.environment.current_W = [0.0, 0.0, 0.0]
    model = uvms.ChainModel(p)
    assert model.body(0).buoyancy == pytest.approx(model.body(0).weight, rel=1e-12)
    sim = uvms.Simulator(model)
    log = sim.run(1000, np.zeros(6), np.zeros(0))
    REST_TOL = 1e-12  # round-off only: the forces cancel exactly in the model
    assert np.abs(log["nu0"]).max() < REST_TOL
    assert np.abs(log["p0_W"]).max() < REST_TOL


def test_paper_model_held_by_its_restoring_compensation_stays_at_rest(rng):
    """The full case study without current, with h = [h0; tau] from inverse dynamics at zero
    acceleration (the exact gravity/buoyancy compensation), stays where it is."""
    p = uvms.paper_parameters()
    p.environment.current_W = [0.0, 0.0, 0.0]
    model = uvms.ChainModel(p)
    x0 = uvms.State(model.n_links, q=rng.uniform(-1.0, 1.0, model.n_links))
    h = uvms.inverse_dynamics(model, x0, np.zeros(6), np.zeros(model.n_links))
    assert np.linalg.norm(h) > 100.0  # a real compensation, not zero
    sim = uvms.Simulator(model)
    sim.set_state(x0)
    log = sim.run(1000, h[:6], h[6:])
    REST_TOL = 1e-8  # accumulated round-off of ABA vs Newton-Euler over 1000 steps
    assert np.abs(log["q"] - x0.q).max() < REST_TOL
    assert np.abs(log["nu0"]).max() < REST_TOL
    assert np.abs(log["p0_W"]).max() < REST_TOL


def test_semi_implicit_euler_tracks_rk4_for_a_short_run(paper_model, rng, make_state):
    x0 = make_state(paper_model, rng, speed=0.1)
    runs = {}
    for scheme in (uvms.Integrator.RK4, "semi_implicit_euler"):
        sim = uvms.Simulator(paper_model, dt=1e-3, integrator=scheme)
        sim.set_state(x0)
        runs[str(scheme)] = sim.run(100, np.zeros(6), np.zeros(paper_model.n_links))
    a, b = runs.values()
    FIRST_ORDER_TOL = 1e-3  # 1st-order scheme: O(dt) global error over 0.1 s
    np.testing.assert_allclose(a["q"][-1], b["q"][-1], atol=FIRST_ORDER_TOL)
    assert uvms.Simulator(paper_model, integrator="rk4").integrator == uvms.Integrator.RK4


def test_properties_and_setters(paper_model):
    sim = uvms.Simulator(paper_model, dt=5e-3)
    assert sim.dt == 5e-3
    assert sim.time == 0.0
    assert sim.model.n_links == paper_model.n_links
    sim.set_dt(1e-3)
    sim.set_time(2.0)
    assert (sim.dt, sim.time) == (1e-3, 2.0)
    x = uvms.State(paper_model.n_links, Q0=[2.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"state\.Q0"):
        sim.set_state(x)  # far from unit: rejected
    x.Q0 = [1.0 + 1e-7, 0.0, 0.0, 0.0]
    sim.set_state(x)  # close to unit: accepted and renormalised
    np.testing.assert_array_equal(sim.state.Q0, [1.0, 0.0, 0.0, 0.0])


def test_faster_than_real_time():
    """20 s of the paper's model at 1 kHz (RK4) in run() within a generous 20 s wall budget."""
    model = uvms.model("paper")
    sim = uvms.Simulator(model, dt=1e-3)
    sim_time = 20.0
    t0 = time.perf_counter()
    log = sim.run(round(sim_time / sim.dt), np.zeros(6), np.zeros(model.n_links))
    wall = time.perf_counter() - t0
    rtf = sim_time / wall
    print(f"\n20 s of the paper model at 1 kHz: {wall:.3f} s wall, real-time factor {rtf:.1f}")
    assert log["t"][-1] == pytest.approx(sim_time)
    assert np.all(np.isfinite(log["q"]))
    assert wall < sim_time
