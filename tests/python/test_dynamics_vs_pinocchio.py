"""Dynamics oracles (STYLE.md §8 kind 3).

1. Dry dynamics against Pinocchio: mass matrix (CRBA), inverse dynamics (RNEA) and forward
   dynamics (ABA), plus kinematics, twists, Jacobian and kinetic energy, on random states of the
   case-study dry model and of random chains of 1 to 12 revolute and prismatic links.
2. Wet dynamics (added mass, damping, current, friction), which Pinocchio cannot model, against
   identities: forward o inverse dynamics, H from inverse-dynamics columns, J zeta = nu_e,
   finite differences of the forward kinematics, T = 1/2 zeta^T H zeta.
"""

from __future__ import annotations

import numpy as np
import pytest
import uvms
from pin_oracle import PinOracle

# Relative agreement with Pinocchio: both are O(n) recursions in double precision; the largest
# condition numbers met here (heavy vehicle, light links) leave errors ~1e-12, far below this.
REL_TOL = 1e-9
# Kinematic quantities (poses, twists, Jacobian) are O(1) numbers computed by short products.
KIN_TOL = 1e-12
N_STATES = 100  # random states of the case-study dry model
N_CHAINS = 100  # random chains, one random state each
STATES_PER_CHAIN = 2


def rel_err(ours: np.ndarray, ref: np.ndarray) -> float:
    """norm(diff) / max(1, norm(ref))."""
    ours, ref = np.asarray(ours), np.asarray(ref)
    return float(np.linalg.norm(ours - ref) / max(1.0, np.linalg.norm(ref)))


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def random_spd(rng: np.random.Generator, scale: float) -> np.ndarray:
    """R diag(l) R^T with eigenvalues in [0.05, 1] * scale."""
    R = uvms.quat_to_rotation(unit(rng.normal(size=4)))
    return R @ np.diag(scale * rng.uniform(0.05, 1.0, 3)) @ R.T


def random_transform(rng: np.random.Generator, reach: float) -> uvms.Transform:
    return uvms.Transform(
        uvms.quat_to_rotation(unit(rng.normal(size=4))), rng.uniform(-reach, reach, 3)
    )


def random_body(rng: np.random.Generator, name: str, mass_range: tuple[float, float]):
    mass = rng.uniform(*mass_range)
    return uvms.BodyParameters(
        name=name,
        mass=mass,
        r_G=rng.uniform(-0.3, 0.3, 3),
        I_G=random_spd(rng, scale=0.2 * mass),
        volume=1e-3,
        r_B=rng.uniform(-0.3, 0.3, 3),
    )


def random_chain_parameters(rng: np.random.Generator, n: int) -> uvms.ChainParameters:
    """A dry chain of n links with random DH rows (revolute or prismatic), masses, CoMs, SPD
    inertias, mount and tool, on a random vehicle."""
    joints = [
        uvms.JointParameters(
            type=uvms.JointType.Prismatic if rng.random() < 0.4 else uvms.JointType.Revolute,
            a=rng.uniform(-0.6, 0.6),
            alpha=rng.uniform(-np.pi, np.pi),
            d=rng.uniform(-0.6, 0.6),
            theta=rng.uniform(-np.pi, np.pi),
        )
        for _ in range(n)
    ]
    links = [random_body(rng, f"link{i + 1}", (0.5, 50.0)) for i in range(n)]
    params = uvms.ChainParameters(
        name=f"random_{n}",
        environment=uvms.Environment(rho=0.0, g=9.81),
        vehicle=random_body(rng, "vehicle", (20.0, 2000.0)),
        mount=random_transform(rng, 1.0),
        joints=joints,
        links=links,
        tool=random_transform(rng, 0.3),
    )
    return uvms.make_dry(params)


def random_inputs(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    return {
        "nu0_dot": rng.normal(size=6),
        "qddot": rng.normal(size=n),
        "h0": 100.0 * rng.normal(size=6),
        "tau": 10.0 * rng.normal(size=n),
    }


def check_against_pinocchio(
    model: uvms.ChainModel, oracle: PinOracle, state: uvms.State, inputs: dict, label: str
) -> None:
    # mass matrix vs CRBA
    H = uvms.mass_matrix(model, state)
    assert rel_err(H, oracle.mass_matrix(state)) < REL_TOL, f"{label}: mass matrix"
    # inverse dynamics vs RNEA (Eqs. (1)-(5))
    h = uvms.inverse_dynamics(model, state, inputs["nu0_dot"], inputs["qddot"])
    h_pin = oracle.inverse_dynamics(state, inputs["nu0_dot"], inputs["qddot"])
    assert rel_err(h, h_pin) < REL_TOL, f"{label}: inverse dynamics"
    # forward dynamics vs ABA
    nu0_dot, qddot = uvms.forward_dynamics(model, state, inputs["h0"], inputs["tau"])
    nu0_dot_pin, qddot_pin = oracle.forward_dynamics(state, inputs["h0"], inputs["tau"])
    assert rel_err(np.concatenate([nu0_dot, qddot]), np.concatenate([nu0_dot_pin, qddot_pin])) < (
        REL_TOL
    ), f"{label}: forward dynamics"
    # kinematics, twists (2), Jacobian (7), kinetic energy
    assert rel_err(uvms.forward_kinematics(model, state), oracle.poses(state)) < KIN_TOL, label
    assert rel_err(uvms.body_twists(model, state), oracle.body_twists(state)) < KIN_TOL, label
    assert rel_err(uvms.jacobian(model, state), oracle.jacobian(state)) < KIN_TOL, label
    T, T_pin = uvms.kinetic_energy(model, state), oracle.kinetic_energy(state)
    assert abs(T - T_pin) < REL_TOL * max(1.0, abs(T_pin)), f"{label}: kinetic energy"


# --- 1. dry dynamics vs Pinocchio -------------------------------------------------------------


@pytest.mark.parametrize("name", ["paper_dry", "bluerov2_alpha5_dry"])
def test_dry_named_models_match_pinocchio(name, rng, make_state):
    """The paper's robot and the second platform (BlueROV2 Heavy + Reach Alpha 5), dry."""
    model = uvms.model(name)
    params = model.parameters
    assert params.environment.rho == 0.0
    oracle = PinOracle(params)
    n = model.n_links
    for k in range(N_STATES):
        state = make_state(model, rng)
        check_against_pinocchio(model, oracle, state, random_inputs(rng, n), f"{name} sample {k}")


def test_random_chains_match_pinocchio(rng, make_state):
    n_prismatic = 0
    for k in range(N_CHAINS):
        n = 1 + k % 12
        params = random_chain_parameters(rng, n)
        n_prismatic += sum(j.type == uvms.JointType.Prismatic for j in params.joints)
        model = uvms.ChainModel(params)
        oracle = PinOracle(params)
        for s in range(STATES_PER_CHAIN):
            state = make_state(model, rng)
            check_against_pinocchio(
                model, oracle, state, random_inputs(rng, n), f"chain {k} (n={n}) state {s}"
            )
    assert n_prismatic > 50  # both joint kinds are exercised


def test_vehicle_alone_matches_pinocchio(rng, make_state):
    """n = 0: the free-floating vehicle only."""
    params = uvms.make_dry(uvms.nps_auv2_chain_parameters(0))
    model = uvms.ChainModel(params)
    oracle = PinOracle(params)
    for k in range(10):
        check_against_pinocchio(
            model, oracle, make_state(model, rng), random_inputs(rng, 0), f"vehicle {k}"
        )


def test_pinocchio_gravity_convention_is_ned():
    """At rest, the dry vehicle alone needs an upward force m g (-z in NED) to hover."""
    params = uvms.make_dry(uvms.nps_auv2_chain_parameters(0))
    model = uvms.ChainModel(params)
    h = uvms.inverse_dynamics(model, uvms.State(0), np.zeros(6), np.zeros(0))
    W = params.vehicle.mass * params.environment.g
    np.testing.assert_allclose(h[:3], [0.0, 0.0, -W], rtol=1e-12)
    h_pin = PinOracle(params).inverse_dynamics(uvms.State(0), np.zeros(6), np.zeros(0))
    np.testing.assert_allclose(h, h_pin, rtol=1e-12)


# --- 2. wet dynamics: identities ---------------------------------------------------------------

# Round trips through two algorithms (ABA then Newton-Euler) on the heavy vehicle: round-off.
ROUND_TRIP_TOL = 1e-9
# Central differences with step FD_STEP: truncation ~ FD_STEP^2 * |third derivative| ~ 1e-10,
# round-off ~ 1e-16 * |pose| / FD_STEP ~ 1e-9.
FD_STEP = 1e-6
FD_TOL = 1e-7


def test_wet_forward_then_inverse_dynamics_round_trip(paper_model, rng, make_state):
    n = paper_model.n_links
    for k in range(50):
        state = make_state(paper_model, rng)
        h0, tau = 1e3 * rng.normal(size=6), 1e2 * rng.normal(size=n)
        nu0_dot, qddot = uvms.forward_dynamics(paper_model, state, h0, tau)
        h = uvms.inverse_dynamics(paper_model, state, nu0_dot, qddot)
        assert rel_err(h, np.concatenate([h0, tau])) < ROUND_TRIP_TOL, f"sample {k}"


def test_wet_mass_matrix_equals_inverse_dynamics_columns(paper_model, rng, make_state):
    """Inverse dynamics is affine in the accelerations: H e_k = ID(x, e_k) - ID(x, 0), added mass
    included."""
    nv = paper_model.nv
    for k in range(10):
        state = make_state(paper_model, rng)
        h_bias = uvms.inverse_dynamics(paper_model, state, np.zeros(6), np.zeros(nv - 6))
        columns = []
        for c in range(nv):
            e = np.zeros(nv)
            e[c] = 1.0
            columns.append(uvms.inverse_dynamics(paper_model, state, e[:6], e[6:]) - h_bias)
        H = uvms.mass_matrix(paper_model, state)
        assert rel_err(H, np.array(columns).T) < ROUND_TRIP_TOL, f"sample {k}"
        np.testing.assert_allclose(H, H.T, atol=1e-9)
        assert np.linalg.eigvalsh(H).min() > 0.0


def test_kinetic_energy_is_half_zeta_h_zeta_without_current(rng, make_state):
    params = uvms.paper_parameters()
    params.environment.current_W = [0.0, 0.0, 0.0]
    model = uvms.ChainModel(params)
    for k in range(20):
        state = make_state(model, rng)
        zeta = np.concatenate([state.nu0, state.qdot])
        H = uvms.mass_matrix(model, state)
        T = uvms.kinetic_energy(model, state)
        assert abs(T - 0.5 * zeta @ H @ zeta) < 1e-9 * T, f"sample {k}"


def test_jacobian_maps_zeta_to_end_effector_twist(paper_model, rng, make_state):
    """Eq. (7): nu_e^e = J zeta, and J_W = blockdiag(R_e, R_e) J."""
    for k in range(20):
        state = make_state(paper_model, rng)
        zeta = np.concatenate([state.nu0, state.qdot])
        J = uvms.jacobian(paper_model, state)
        assert J.shape == (6, paper_model.nv)
        nu_e = uvms.end_effector_twist(paper_model, state)
        np.testing.assert_allclose(J @ zeta, nu_e, atol=1e-12, err_msg=f"sample {k}")
        R_e = uvms.forward_kinematics(paper_model, state)[-1, :3, :3]
        J_W = uvms.jacobian_world(paper_model, state)
        np.testing.assert_allclose(J_W[:3], R_e @ J[:3], atol=1e-12)
        np.testing.assert_allclose(J_W[3:], R_e @ J[3:], atol=1e-12)


def _advance(state: uvms.State, h: float) -> uvms.State:
    """The configuration moved by h along zeta: p0 += h R0 v0, Q0 <- Q0 (x) exp(h w0), q += h
    qdot."""
    out = state.copy()
    R0 = uvms.quat_to_rotation(state.Q0)
    out.p0_W = state.p0_W + h * R0 @ state.nu0[:3]
    out.Q0 = uvms.quat_multiply(state.Q0, uvms.quat_exp(h * state.nu0[3:]))
    out.q = state.q + h * state.qdot
    return out


def test_body_twists_match_finite_differences_of_kinematics(paper_model, rng, make_state):
    """Eq. (2) against central differences of the poses of every frame (bodies and tool)."""
    for k in range(10):
        state = make_state(paper_model, rng)
        state.p0_W = rng.uniform(-1.0, 1.0, 3)  # O(1) positions keep the round-off small
        T = uvms.forward_kinematics(paper_model, state)
        Tp = uvms.forward_kinematics(paper_model, _advance(state, FD_STEP))
        Tm = uvms.forward_kinematics(paper_model, _advance(state, -FD_STEP))
        dT = (Tp - Tm) / (2 * FD_STEP)
        twists = []
        for i in range(T.shape[0]):
            R = T[i, :3, :3]
            v = R.T @ dT[i, :3, 3]
            w = uvms.unskew(R.T @ dT[i, :3, :3])
            twists.append(np.concatenate([v, w]))
        twists = np.array(twists)
        np.testing.assert_allclose(
            uvms.body_twists(paper_model, state), twists[:-1], atol=FD_TOL, err_msg=f"{k}"
        )
        np.testing.assert_allclose(
            uvms.end_effector_twist(paper_model, state), twists[-1], atol=FD_TOL
        )


def test_body_bias_matches_per_body_bias(paper_model, rng, make_state):
    """body_bias row i is BodyModel.bias at the body's twist and attitude (Eq. (3))."""
    state = make_state(paper_model, rng)
    T = uvms.forward_kinematics(paper_model, state)
    nu = uvms.body_twists(paper_model, state)
    b = uvms.body_bias(paper_model, state)
    assert b.shape == (paper_model.n_bodies, 6)
    current = paper_model.environment.current_W
    for i in range(paper_model.n_bodies):
        expected = paper_model.body(i).bias(nu[i], T[i, :3, :3], current)
        np.testing.assert_allclose(b[i], expected, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("name", ["paper", "paper_dry", "paper_chain_3", "paper_chain_12_dry"])
def test_integer_and_list_inputs_are_converted(name):
    model = uvms.model(name)
    n = model.n_links
    state = uvms.State(n)
    h_int = uvms.inverse_dynamics(model, state, [0, 0, 0, 0, 0, 0], np.zeros(n, dtype=int))
    h_float = uvms.inverse_dynamics(model, state, np.zeros(6), np.zeros(n))
    np.testing.assert_array_equal(h_int, h_float)
    nu0_dot, qddot = uvms.forward_dynamics(model, state, [0] * 6, [0] * n)
    assert nu0_dot.shape == (6,)
    assert qddot.shape == (n,)
