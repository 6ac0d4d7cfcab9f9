"""Model bindings: the case-study facts of Sec. 4 (case_study_data.md), parameter round trips
through ChainParameters, copy semantics, the State, enums and named models."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import uvms

# B - W per link [N] from case_study_data.md §3 (rounded there to 0.1 N)
PAPER_NET_BUOYANCY = [263.0, -476.6, -155.6, -243.9, -57.5, -152.8]
TABLE_TOL = 0.06  # half a unit of the table's last digit, plus margin


# --- the paper's model -----------------------------------------------------------------------


def test_paper_model_facts(paper_model):
    assert paper_model.n_links == 6
    assert paper_model.n_bodies == 7
    assert paper_model.nv == 12
    p = paper_model.parameters
    assert p.name == "paper"
    assert [j.type for j in p.joints] == [uvms.JointType.Revolute] * 6
    np.testing.assert_allclose(p.environment.current_W, [0.1, 0.3, 0.0])  # Eq. (19)
    np.testing.assert_allclose(p.mount.r, [0.0, 0.0, 1.5])
    net = [paper_model.body(i).buoyancy - paper_model.body(i).weight for i in range(1, 7)]
    np.testing.assert_allclose(net, PAPER_NET_BUOYANCY, atol=TABLE_TOL)
    # the regressor's true parameters, Eq. (14): middle block z entry = B - W
    for i in range(1, 7):
        theta = paper_model.body(i).restoring_parameters()
        assert theta.shape == (9,)
        assert theta[5] == pytest.approx(net[i - 1], rel=1e-12)
    # the arm weighs about 823 N net in water
    assert -sum(net) == pytest.approx(823.0, abs=1.0)


def test_paper_vehicle_is_neutral_with_its_cog_below_the_cob(paper_model):
    v = paper_model.body(0)
    assert v.weight == pytest.approx(5454.54 * 9.81)
    assert v.buoyancy == pytest.approx(v.weight, rel=1e-12)
    theta = v.restoring_parameters()
    # [W r_G - B r_B; (B - W) z; 0] with r_G = [0, 0, 0.061], r_B = 0
    np.testing.assert_allclose(theta, [0, 0, v.weight * 0.061, 0, 0, 0, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(v.M, v.M_RB + v.params.M_A, atol=1e-9)
    assert v.M_RB[0, 0] == pytest.approx(5454.54)
    assert v.M[2, 2] == pytest.approx(5454.54 + 17865.2)  # heave added mass


def test_joint_axes_are_the_dh_z_axes(paper_model):
    # joint 1: alpha = -pi/2, a = 0.15: z_0 in frame 1 = [0, sin a, cos a] = [0, -1, 0], and
    # the revolute twist [z x p; z] with p = o_0 -> o_1 = [a, 0, 0] in frame 1: [0, 0, 0.15]
    np.testing.assert_allclose(paper_model.joint_axis(1), [0, 0, 0.15, 0, -1, 0], atol=1e-15)
    # joint 2: alpha = 0, a = 0.61: z = [0, 0, 1], z x [0.61, 0, 0] = [0, 0.61, 0]
    np.testing.assert_allclose(paper_model.joint_axis(2), [0, 0.61, 0, 0, 0, 1], atol=1e-15)
    assert paper_model.joint(2).a == pytest.approx(0.61)


def test_joint_transform_includes_the_mount_for_joint_1(paper_model):
    p = paper_model.parameters
    A1 = uvms.dh_transform(p.joints[0], 0.3)
    np.testing.assert_allclose(
        paper_model.joint_transform(1, 0.3).matrix(), (p.mount * A1).matrix(), atol=1e-15
    )
    A2 = uvms.dh_transform(p.joints[1], -0.2)
    np.testing.assert_allclose(paper_model.joint_transform(2, -0.2).matrix(), A2.matrix())
    # standard DH: A = Rz(q) Tz(d) Tx(a) Rx(alpha); joint 1 at q = 0 is Tx(0.15) Rx(-pi/2)
    A = uvms.dh_transform(p.joints[0], 0.0).matrix()
    np.testing.assert_allclose(A[:3, 3], [0.15, 0, 0], atol=1e-15)
    np.testing.assert_allclose(A[:3, :3], [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-15)


def test_prismatic_dh_adds_q_to_d():
    j = uvms.JointParameters(type="prismatic", d=0.5, theta=0.2, a=0.1)
    assert j.type == uvms.JointType.Prismatic
    T = uvms.dh_transform(j, 0.25).matrix()
    assert T[2, 3] == pytest.approx(0.75)
    np.testing.assert_allclose(T[:2, 3], [0.1 * np.cos(0.2), 0.1 * np.sin(0.2)])


def test_named_models_and_make_dry():
    assert uvms.model("paper_chain_3").n_links == 3
    assert uvms.model("paper_chain_0").n_links == 0
    assert uvms.model("paper_chain_12").n_links == 12
    dry = uvms.model("paper_dry").parameters
    assert dry.name == "paper_dry"
    assert dry.environment.rho == 0.0
    np.testing.assert_array_equal(dry.environment.current_W, np.zeros(3))
    for b in [dry.vehicle, *dry.links]:
        np.testing.assert_array_equal(b.M_A, np.zeros((6, 6)))
        np.testing.assert_array_equal(b.damping.D_lin, np.zeros((6, 6)))
    assert all(j.friction == 0.0 for j in dry.joints)
    assert uvms.model("paper_dry").body(3).buoyancy == 0.0
    # make_dry leaves its argument alone
    wet = uvms.paper_parameters()
    uvms.make_dry(wet)
    assert wet.environment.rho == 1000.0


# --- ChainParameters round trip and copy semantics ---------------------------------------------


def _assert_bodies_equal(a: uvms.BodyParameters, b: uvms.BodyParameters) -> None:
    assert (a.name, a.mass, a.volume) == (b.name, b.mass, b.volume)
    for f in ("r_G", "I_G", "r_B", "M_A"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
    for f in ("D_lin", "D_quad", "drag_norm", "r_D"):
        np.testing.assert_array_equal(getattr(a.damping, f), getattr(b.damping, f), err_msg=f)


def test_parameters_round_trip_through_python_objects(paper_model, rng):
    p = paper_model.parameters
    # rebuild every struct from its Python-visible fields
    env = uvms.Environment(
        rho=p.environment.rho, g=p.environment.g, current_W=p.environment.current_W
    )

    def body_copy(b):
        d = uvms.Damping(
            D_lin=b.damping.D_lin,
            D_quad=b.damping.D_quad,
            drag_norm=b.damping.drag_norm,
            r_D=b.damping.r_D,
        )
        return uvms.BodyParameters(
            name=b.name,
            mass=b.mass,
            r_G=b.r_G,
            I_G=b.I_G,
            volume=b.volume,
            r_B=b.r_B,
            M_A=b.M_A,
            damping=d,
        )

    joints = [
        uvms.JointParameters(
            type=j.type, a=j.a, alpha=j.alpha, d=j.d, theta=j.theta, friction=j.friction
        )
        for j in p.joints
    ]
    q = uvms.ChainParameters(
        name=p.name,
        environment=env,
        vehicle=body_copy(p.vehicle),
        mount=uvms.Transform(p.mount.R, p.mount.r),
        joints=joints,
        links=[body_copy(b) for b in p.links],
        tool=uvms.Transform(p.tool.R, p.tool.r),
    )
    _assert_bodies_equal(q.vehicle, p.vehicle)
    for a, b in zip(q.links, p.links, strict=True):
        _assert_bodies_equal(a, b)
    for a, b in zip(q.joints, p.joints, strict=True):
        assert (a.type, a.a, a.alpha, a.d, a.theta, a.friction) == (
            b.type,
            b.a,
            b.alpha,
            b.d,
            b.theta,
            b.friction,
        )
    # the rebuilt model has the same dynamics, bit for bit
    rebuilt = uvms.ChainModel(q)
    x = uvms.State(6, q=rng.uniform(-1, 1, 6), qdot=rng.normal(size=6), nu0=rng.normal(size=6))
    np.testing.assert_array_equal(uvms.mass_matrix(rebuilt, x), uvms.mass_matrix(paper_model, x))
    a0, qdd = rng.normal(size=6), rng.normal(size=6)
    np.testing.assert_array_equal(
        uvms.inverse_dynamics(rebuilt, x, a0, qdd), uvms.inverse_dynamics(paper_model, x, a0, qdd)
    )


def test_default_parameters_build_a_valid_model():
    p = uvms.ChainParameters()
    assert p.name == "uvms"
    assert p.joints == []
    m = uvms.ChainModel(p)
    assert (m.n_links, m.nv) == (0, 6)
    p.joints = [uvms.JointParameters(), uvms.JointParameters(type=uvms.JointType.Prismatic)]
    p.links = [uvms.BodyParameters(name="a"), uvms.BodyParameters(name="b")]
    m = uvms.ChainModel(p)
    assert m.n_links == 2
    assert m.body(2).params.name == "b"
    np.testing.assert_array_equal(m.joint_axis(2), [0, 0, 1, 0, 0, 0])  # prismatic along z


def test_list_and_struct_members_are_live():
    p = uvms.paper_parameters()
    joints = p.joints  # a live view: writes through it change p
    joints[0].a = 99.0
    assert p.joints[0].a == 99.0
    p.links[1].mass = 1.0
    assert p.links[1].mass == 1.0
    p.joints = joints.copy()  # whole-list assignment still works
    assert p.joints[0].a == 99.0
    p.vehicle.mass = 10.0
    p.environment.rho = 1025.0
    assert (p.vehicle.mass, p.environment.rho) == (10.0, 1025.0)


def test_returned_arrays_are_copies(paper_model):
    p = uvms.paper_parameters()
    # array attributes of plain data are read-only copies: an in-place write raises
    for get in (
        lambda: p.vehicle.r_G,
        lambda: p.vehicle.M_A,
        lambda: p.vehicle.damping.D_lin,
        lambda: p.environment.current_W,
    ):
        a = get()
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 5.0
        b = a.copy()  # a writable copy of the user's own
        b[0] = 5.0
        assert get().flat[0] != 5.0
    np.testing.assert_allclose(p.vehicle.r_G, [0.0, 0.0, 0.061])
    assert p.vehicle.damping.D_lin[0, 0] == 100.0
    # the model's parameters, bodies and axes
    params = paper_model.parameters
    params.vehicle.mass = 1.0
    assert paper_model.parameters.vehicle.mass == pytest.approx(5454.54)
    M = paper_model.body(0).M
    M[:] = 0.0
    assert paper_model.body(0).M[0, 0] > 5000.0
    z = paper_model.joint_axis(1)
    z[:] = 0.0
    assert paper_model.joint_axis(1)[4] == -1.0
    body_params = paper_model.body(1).params
    body_params.mass = 3.0
    assert paper_model.body(1).params.mass == 80.0


def test_body_view_outlives_its_python_model():
    view = uvms.model("paper").body(2)  # keeps the model alive
    assert view.weight == pytest.approx(80 * 9.81)  # link 2
    assert view.M.shape == (6, 6)
    with pytest.raises(AttributeError):
        view.weight = 1.0  # read-only


# --- State ---------------------------------------------------------------------------------


def test_state_constructors():
    x = uvms.State(3)
    np.testing.assert_array_equal(x.q, np.zeros(3))
    np.testing.assert_array_equal(x.qdot, np.zeros(3))
    np.testing.assert_array_equal(x.Q0, [1, 0, 0, 0])
    np.testing.assert_array_equal(x.p0_W, np.zeros(3))
    np.testing.assert_array_equal(x.nu0, np.zeros(6))
    y = uvms.State(q=[1, 2], p0_W=[1, 2, 3], nu0=range(6))
    np.testing.assert_array_equal(y.qdot, [0.0, 0.0])
    np.testing.assert_array_equal(y.nu0, np.arange(6.0))
    assert uvms.State(qdot=[1.0]).q.shape == (1,)
    assert uvms.State().q.shape == (0,)
    assert "State(p0_W=" in repr(y)


def test_state_copy_semantics():
    x = uvms.State(2, q=[0.5, -0.5])
    with pytest.raises(ValueError, match="read-only"):
        x.q[0] = 10.0
    q = x.q.copy()
    q[0] = 10.0
    np.testing.assert_array_equal(x.q, [0.5, -0.5])
    x.q = q
    np.testing.assert_array_equal(x.q, [10.0, -0.5])
    x.q = [0.5, -0.5]
    for y in (x.copy(), copy.copy(x), copy.deepcopy(x)):
        y.q = [1.0, 1.0]
        np.testing.assert_array_equal(x.q, [0.5, -0.5])
    x.Q0 = [0, 1, 0, 0]  # assignment is plain data (no normalisation, no check)
    np.testing.assert_array_equal(x.Q0, [0, 1, 0, 0])


def test_validate_state_accepts_valid_states(paper_model):
    uvms.validate_state(paper_model, uvms.State(6))
    uvms.validate_state(paper_model, uvms.State(6, Q0=[np.sqrt(0.5), 0, np.sqrt(0.5), 0]))


def test_enums():
    assert uvms.JointType.Revolute != uvms.JointType.Prismatic
    assert {e.name for e in (uvms.Integrator.RK4, uvms.Integrator.SemiImplicitEuler)} == {
        "RK4",
        "SemiImplicitEuler",
    }
    j = uvms.JointParameters()
    j.type = "prismatic"
    assert j.type == uvms.JointType.Prismatic
    assert uvms.integrator_from_string("semi_implicit_euler") == uvms.Integrator.SemiImplicitEuler


def test_hydrodynamic_terms():
    # restoring wrench at identity attitude: (W - B) z and (W r_G - B r_B) x z
    w = uvms.restoring_wrench(np.eye(3), 10.0, 4.0, [1.0, 0, 0], [0, 0, 0])
    # force [0, 0, 6]; moment (10 [1, 0, 0]) x [0, 0, 1] = [0, -10, 0]
    np.testing.assert_allclose(w, [0, 0, 6, 0, -10, 0], atol=1e-15)
    nu = np.array([1.0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(uvms.relative_twist(nu, np.eye(3), [1.0, 0, 0]), np.zeros(6))
    d = uvms.Damping(D_lin=np.eye(6), D_quad=np.ones(6))
    # -(v + |v| v) for a unit surge
    np.testing.assert_allclose(uvms.damping_wrench(d, nu), [-2, 0, 0, 0, 0, 0])
