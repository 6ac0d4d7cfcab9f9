"""Thruster layouts and the allocator against independent oracles.

- the allocator (a C++ active set) against scipy.optimize.lsq_linear(method="bvls") on the stacked
  least-squares problem [W_v B; sqrt(eps) W_u] u ~ [W_v h0; sqrt(eps) W_u u_p], bounded, for
  thousands of random, saturated and fault-masked demands, to 1e-9 relative;
- the KKT conditions checked with no solver;
- B built here from the geometry with numpy (m = r x f), against allocation_matrix();
- rank after every single and double failure against numpy.linalg.matrix_rank, and the capacity per
  DOF against scipy.optimize.linprog (HiGHS);
- the plant's thrusters: time constant, exact discretisation for dt >> tau, dead band, limits;
- bad arguments name the field and the value;
- the per-cycle log with thrusters: the allocator's columns in the schema only with thrusters,
  ClosedLoop.run / uvms.run_closed_loop rows against B u and h0 - B u, and the NPZ file
  (write_log / read_log) keeping their dtypes and the thruster count.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
import uvms
from scipy.optimize import linprog, lsq_linear

N = 8


@pytest.fixture(scope="module")
def layout() -> uvms.ThrusterLayout:
    return uvms.bluerov2_heavy_thrusters()


def b_from_geometry(layout: uvms.ThrusterLayout) -> np.ndarray:
    cols = []
    for t in layout.thrusters:
        d = np.asarray(t.axis) / np.linalg.norm(t.axis)
        cols.append(np.r_[d, np.cross(t.position, d)])
    return np.array(cols).T


def bounds_of(layout, health=None):
    lo = np.array([-t.max_reverse for t in layout.thrusters])
    hi = np.array([t.max_forward for t in layout.thrusters])
    if health is not None:
        for i, h in enumerate(health):
            if h.state == uvms.ThrusterState.failed:
                lo[i] = hi[i] = 0.0
            elif h.state == uvms.ThrusterState.stuck:
                lo[i] = hi[i] = h.stuck_thrust
    return lo, hi


def oracle(B, lo, hi, h0, cfg: uvms.AllocatorConfig) -> np.ndarray:
    """scipy BVLS on the stacked problem; thrusters with lo == hi are substituted out."""
    n = B.shape[1]
    wv = np.asarray(cfg.dof_weights)
    wu = np.asarray(cfg.thrust_weights) if len(cfg.thrust_weights) else np.ones(n)
    up = np.asarray(cfg.preferred_thrust) if len(cfg.preferred_thrust) else np.zeros(n)
    se = np.sqrt(cfg.regularization)
    A = np.vstack([wv[:, None] * B, se * np.diag(wu)])
    b = np.r_[wv * h0, se * wu * up]
    fixed = lo == hi
    u = lo.copy()
    free = ~fixed
    b = b - A[:, fixed] @ lo[fixed]
    res = lsq_linear(A[:, free], b, bounds=(lo[free], hi[free]), method="bvls", tol=1e-15)
    u[free] = res.x
    return u


def kkt_violation(B, lo, hi, h0, cfg, u) -> float:
    n = B.shape[1]
    wv = np.asarray(cfg.dof_weights)
    wu = np.asarray(cfg.thrust_weights) if len(cfg.thrust_weights) else np.ones(n)
    up = np.asarray(cfg.preferred_thrust) if len(cfg.preferred_thrust) else np.zeros(n)
    g = B.T @ (wv**2 * (B @ u - h0)) + cfg.regularization * wu**2 * (u - up)
    assert np.all(u >= lo)
    assert np.all(u <= hi)
    v = np.abs(g)  # free: zero gradient
    v = np.where(u == lo, np.maximum(-g, 0.0), v)  # at the lower bound: g >= 0
    v = np.where(u == hi, np.maximum(g, 0.0), v)  # at the upper bound: g <= 0
    v = np.where(lo == hi, 0.0, v)  # held by health
    return float(v.max() / (1.0 + np.abs(g).max() + np.abs(h0).max()))


def test_allocation_matrix_is_built_from_geometry(layout):
    B = np.asarray(uvms.allocation_matrix(layout))
    assert B.shape == (6, N)
    np.testing.assert_allclose(B, b_from_geometry(layout), atol=1e-15)
    # every column: moment = r x force, component by component
    for t, col in zip(layout.thrusters, B.T, strict=True):
        r, f = np.asarray(t.position), col[:3]
        m = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]]
        np.testing.assert_allclose(col[3:], m, atol=1e-15)
    assert np.linalg.matrix_rank(B) == 6


def random_demands(rng, count, scale):
    h = rng.uniform(-1, 1, (count, 6))
    h[:, :3] *= scale
    h[:, 3:] *= 0.2 * scale
    return h


@pytest.mark.parametrize(
    ("eps", "weights", "preferred"),
    [
        (None, None, False),  # the defaults
        (1e-3, (1.0, 1.0, 1.0, 50.0, 50.0, 1.0), False),
        (1e-5, (2.0, 1.0, 0.5, 5.0, 5.0, 2.0), True),
    ],
)
def test_allocator_matches_scipy_bvls(layout, rng, eps, weights, preferred):
    cfg = uvms.AllocatorConfig()
    cfg.max_iterations = 50  # the optimum of every call, not the default one-iteration budget
    if eps is not None:
        cfg.regularization = eps
    if weights is not None:
        cfg.dof_weights = weights
    if preferred:
        cfg.preferred_thrust = rng.uniform(-5, 5, N)
        cfg.thrust_weights = rng.uniform(0.5, 2.0, N)
    al = uvms.Allocator(layout, cfg)
    B = b_from_geometry(layout)
    lo, hi = bounds_of(layout)
    demands = np.vstack([random_demands(rng, 700, 30.0), random_demands(rng, 1300, 300.0)])
    rng.shuffle(demands)
    saturated = worst = 0
    for h0 in demands:
        r = al.allocate(h0)
        assert r.converged
        u_ref = oracle(B, lo, hi, h0, cfg)
        err = np.abs(r.thrust - u_ref).max() / max(1.0, np.abs(u_ref).max())
        worst = max(worst, err)
        assert err < 1e-9, (h0, r.thrust, u_ref)
        assert kkt_violation(B, lo, hi, h0, cfg, r.thrust) < 1e-9
        np.testing.assert_allclose(r.achieved, B @ r.thrust, atol=1e-12)
        np.testing.assert_allclose(r.unallocated, h0 - B @ r.thrust, atol=1e-12)
        saturated += any(r.thrusters_limited)
    assert saturated > 1000  # most of the large demands saturate


def test_allocator_with_faults_matches_scipy_bvls(layout, rng):
    c50 = uvms.AllocatorConfig()
    c50.max_iterations = 50  # the optimum of every call
    al = uvms.Allocator(layout, c50)
    cfg = al.config
    H = uvms.ThrusterHealth
    masks = [
        [H.failed()] + [H()] * 7,
        [H()] * 4 + [H.stuck(-12.0)] + [H()] * 3,
        [H(), H.degraded(0.4), H()] * 2 + [H.failed(), H()],
        [H.failed(), H.failed()] + [H()] * 6,  # same group: rank 5
    ]
    for mask in masks:
        al.set_health(mask)
        B = np.asarray(al.allocation_matrix)
        lo, hi = bounds_of(layout, mask)
        np.testing.assert_array_equal(al.lower, lo)
        np.testing.assert_array_equal(al.upper, hi)
        for h0 in random_demands(rng, 300, 150.0):
            r = al.allocate(h0)
            assert r.converged
            u_ref = oracle(B, lo, hi, h0, cfg)
            assert np.abs(r.thrust - u_ref).max() / max(1.0, np.abs(u_ref).max()) < 1e-9
            assert kkt_violation(B, lo, hi, h0, cfg, r.thrust) < 1e-9


def capacity_lp(B, lo, hi):
    """max s with B u = +-s e_k, lo <= u <= hi, by HiGHS."""
    cap = np.zeros((6, 2))
    for k, (j, s) in itertools.product(range(6), enumerate((1, -1))):
        A = np.c_[B, -s * np.eye(6)[:, k]]
        res = linprog(
            np.r_[np.zeros(B.shape[1]), -1.0],
            A_eq=A,
            b_eq=np.zeros(6),
            bounds=[*zip(lo, hi, strict=True), (0, None)],
            method="highs",
        )
        cap[k, j] = -res.fun if res.status == 0 else 0.0
    return cap


def test_rank_and_capacity_after_each_single_and_double_failure(layout):
    B = b_from_geometry(layout)
    H = uvms.ThrusterHealth
    lost = 0
    for failed in [(), *itertools.combinations(range(N), 1), *itertools.combinations(range(N), 2)]:
        mask = [H.failed() if i in failed else H() for i in range(N)]
        a = uvms.analyse_layout(layout, mask)
        keep = [i for i in range(N) if i not in failed]
        rank = np.linalg.matrix_rank(B[:, keep])
        assert a.rank == rank, failed
        lo, hi = bounds_of(layout, mask)
        cap = capacity_lp(B, lo, hi)
        # the bisection accepts a residual of 1e-7 s: about 1e-6 relative on the capacity
        np.testing.assert_allclose(a.capacity_positive, cap[:, 0], rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(a.capacity_negative, cap[:, 1], rtol=1e-5, atol=1e-6)
        np.testing.assert_array_equal(a.dofs_unproducible, (cap.max(axis=1) < 1e-9).tolist())
        if rank < 6:
            lost += 1
            assert a.message.startswith(f"rank {rank} < 6")
            # the lost directions are orthogonal to the remaining columns
            assert np.abs(np.asarray(a.lost_directions).T @ B[:, keep]).max() < 1e-12
        else:
            assert a.message == ""
    assert lost == 12  # two failed thrusters of the same group of four


def test_thruster_bank_dynamics(layout):
    tau = layout.thrusters[0].time_constant
    bank = uvms.ThrusterBank(layout)
    u = np.full(N, 30.0)
    w_star = np.sqrt(30.0 / layout.thrusters[0].max_forward)
    t = 0.0
    for dt in (tau / 7, tau / 3, 2 * tau, 0.3 * tau):
        bank.step(u, dt)
        t += dt
        np.testing.assert_allclose(bank.rotor_speed[0], w_star * (1 - np.exp(-t / tau)), rtol=1e-13)
    bank.reset()
    bank.step(u, 50 * tau)  # dt >> tau: the setpoint, no overshoot
    np.testing.assert_allclose(bank.thrust, u, rtol=1e-13)
    # reverse commands beyond the limit: the (smaller) reverse limit
    bank.step(np.full(N, -1e3), 50 * tau)
    np.testing.assert_allclose(bank.thrust, [-t.max_reverse for t in layout.thrusters], rtol=1e-13)
    np.testing.assert_allclose(bank.wrench, b_from_geometry(layout) @ bank.thrust, atol=1e-12)


def test_bad_arguments_name_the_field(layout):
    with pytest.raises(ValueError, match=r"axis: must be a nonzero direction \(got"):
        uvms.Thruster("a", [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match=r"max_reverse: must be > 0 \(got -1"):
        uvms.Thruster("a", [0, 0, 0], [1, 0, 0], max_reverse=-1)
    with pytest.raises(ValueError, match=r"position"):
        uvms.Thruster("a", [0, 0], [1, 0, 0])
    t = layout.thrusters
    with pytest.raises(ValueError, match=r"thrusters\[1\].name: must be unique"):
        uvms.ThrusterLayout("x", [t[0], t[0]])
    with pytest.raises(ValueError, match=r"layout: must be 'ideal' or .* \(got 'x'\)"):
        uvms.thruster_layout("x")
    H = uvms.ThrusterHealth
    al = uvms.Allocator(layout)
    with pytest.raises(ValueError, match=r"health\[2\].stuck_thrust: must be within"):
        al.set_health([H()] * 2 + [H.stuck(99)] + [H()] * 5)
    with pytest.raises(ValueError, match=r"state: must be one of"):
        uvms.ThrusterHealth("broken")
    cfg = uvms.AllocatorConfig()
    cfg.regularization = 0.0
    with pytest.raises(ValueError, match=r"regularization: must be > 0 \(got 0\)"):
        uvms.Allocator(layout, cfg)
    with pytest.raises(ValueError, match=r"h0"):
        uvms.Allocator(layout).allocate([1, 2, 3])
    with pytest.raises(ValueError, match=r"layout: has no thrusters"):
        uvms.Allocator(uvms.ThrusterLayout())


# --- the per-cycle log with thrusters -----------------------------------------------------------

ALLOCATOR_COLUMNS = {
    "thrust",
    "h0_achieved",
    "h0_unallocated",
    "thrusters_limited",
    "dofs_limited",
    "alloc_iterations",
    "alloc_converged",
    "allocation_ns",
}


def test_cycle_log_schema_has_the_allocator_columns_only_with_thrusters():
    ideal = {c["name"]: c for c in uvms.cycle_log.schema(6)}
    thr = {c["name"]: c for c in uvms.cycle_log.schema(6, 8)}
    assert not ALLOCATOR_COLUMNS & set(ideal)
    assert set(thr) == set(ideal) | ALLOCATOR_COLUMNS
    assert thr["thrust"]["shape"] == [8]
    assert {c["name"]: c for c in uvms.cycle_log.schema(6, 3)}["thrust"]["shape"] == [3]
    assert thr["h0_achieved"]["shape"] == thr["h0_unallocated"]["shape"] == [6]
    for name in ("thrusters_limited", "dofs_limited", "alloc_iterations", "alloc_converged"):
        assert thr[name]["shape"] == [], name
        assert thr[name]["dtype"] == "<i8", name
        assert thr[name]["timing"] is False, name
    assert thr["allocation_ns"]["timing"] is True
    assert "allocation_ns" in uvms.cycle_log.TIMING_COLUMNS
    for bad in (-1, 13):
        with pytest.raises(ValueError, match=rf"n_thrusters: must be in 0..12 .*{bad}"):
            uvms.cycle_log_schema(6, bad)


def saturated_case() -> uvms.Scenario:
    """The case study with the 8 thrusters of the TEST layout at +410 / -328 N (the shipped
    scenario scenarios/faults/thrusters_saturated.yaml)."""
    path = Path(__file__).resolve().parents[2] / "scenarios" / "faults" / "thrusters_saturated.yaml"
    return uvms.load_scenario(str(path))


def test_run_and_read_log_carry_the_allocator_report(tmp_path):
    cs = saturated_case()  # saturated early
    cs.duration = 0.2
    log, _ = uvms.run_closed_loop(cs, "thr", chunk_steps=70)  # chunks: the same rows
    assert log.n_thrusters == 8
    assert set(log.columns) >= ALLOCATOR_COLUMNS
    rows = uvms.ClosedLoop(cs).run(200)
    for name in log.columns:
        assert np.array_equal(log[name], rows[name]), name
    # against the definitions: B u, h0 - B u, the limits
    B = uvms.allocation_matrix(cs.thrusters.layout)
    u = rows["thrust"]
    assert u.shape == (200, 8)
    np.testing.assert_allclose(rows["h0_achieved"], u @ B.T, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(rows["h0_unallocated"], rows["h0"] - u @ B.T, atol=1e-7)
    assert np.all((u >= -328.0 - 1e-9) & (u <= 410.0 + 1e-9))
    assert np.any(rows["dofs_limited"] != 0)
    assert np.all(rows["allocation_ns"] == 0)  # not timed outside uvms-rt
    # the file keeps the dtypes and the thruster count
    path = tmp_path / "thr.npz"
    uvms.write_log(path, log)
    back = uvms.read_log(path)
    assert back.n_thrusters == 8
    assert list(back.columns) == list(log.columns)
    for name in log.columns:
        assert back[name].dtype == log[name].dtype, name
        assert np.array_equal(back[name], log[name]), name
    # the ideal actuator's run has none of them
    ideal = uvms.ClosedLoop(uvms.paper_case_study()).run(2)
    assert not ALLOCATOR_COLUMNS & set(ideal)


def test_write_log_checks_the_thruster_count(tmp_path):
    log = uvms.CycleLog({"t": np.zeros(2)}, {}, 0, -1)
    with pytest.raises(ValueError, match=r"log.n_thrusters: must be an integer >= 0 \(got -1\)"):
        uvms.write_log(tmp_path / "x.npz", log)
    log.n_thrusters = 99
    with pytest.raises(ValueError, match=r"n_thrusters: must be in 0..12"):
        uvms.write_log(tmp_path / "x.npz", log)
