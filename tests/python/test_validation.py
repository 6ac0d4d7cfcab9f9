"""Every validation rule reached from Python raises ValueError naming the field or argument:
model parameters (ChainModel), states, simulator settings, enum strings, and the shape and
finiteness of every array input of every function."""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np
import pytest
import uvms

# --- model parameters: ChainModel(params) -------------------------------------------------------


def _set_link(p: uvms.ChainParameters, i: int, attr: str, value) -> None:
    setattr(p.links[i], attr, value)  # a live view


def _set_joint(p: uvms.ChainParameters, i: int, attr: str, value) -> None:
    setattr(p.joints[i], attr, value)


def _set_link_damping(p: uvms.ChainParameters, i: int, attr: str, value) -> None:
    setattr(p.links[i].damping, attr, value)


ASYMMETRIC = np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
INDEFINITE = np.diag([1.0, -1.0, 1.0])

PARAMETER_RULES: list[tuple[str, Callable[[uvms.ChainParameters], None], str]] = [
    ("vehicle mass zero", lambda p: setattr(p.vehicle, "mass", 0.0), r"vehicle\.mass"),
    ("link mass negative", lambda p: _set_link(p, 2, "mass", -1.0), r"links\[2\]\.mass"),
    ("mass NaN", lambda p: setattr(p.vehicle, "mass", np.nan), r"vehicle\.mass.*finite"),
    ("vehicle volume negative", lambda p: setattr(p.vehicle, "volume", -1.0), r"vehicle\.volume"),
    ("link volume negative", lambda p: _set_link(p, 0, "volume", -1e-3), r"links\[0\]\.volume"),
    ("I_G asymmetric", lambda p: _set_link(p, 1, "I_G", ASYMMETRIC), r"links\[1\]\.I_G.*symm"),
    ("I_G indefinite", lambda p: _set_link(p, 3, "I_G", INDEFINITE), r"links\[3\]\.I_G.*defin"),
    ("I_G singular", lambda p: setattr(p.vehicle, "I_G", np.diag([1, 1, 0])), r"vehicle\.I_G"),
    ("M_A indefinite", lambda p: _set_link(p, 4, "M_A", -np.eye(6)), r"links\[4\]\.M_A"),
    (
        "M_A asymmetric",
        lambda p: setattr(p.vehicle, "M_A", np.triu(np.ones((6, 6)))),
        r"vehicle\.M_A.*symm",
    ),
    ("r_G NaN", lambda p: _set_link(p, 0, "r_G", [np.nan, 0, 0]), r"links\[0\]\.r_G.*finite"),
    ("r_B inf", lambda p: setattr(p.vehicle, "r_B", [0, np.inf, 0]), r"vehicle\.r_B.*finite"),
    ("too few links", lambda p: setattr(p, "links", p.links[:-1]), r"links: .*one entry per joint"),
    ("too many links", lambda p: setattr(p, "links", [*p.links, p.links[0]]), r"links: "),
    ("negative friction", lambda p: _set_joint(p, 1, "friction", -1.0), r"joints\[1\]\.friction"),
    ("DH a NaN", lambda p: _set_joint(p, 5, "a", np.nan), r"joints\[5\]\.a.*finite"),
    ("DH alpha inf", lambda p: _set_joint(p, 0, "alpha", np.inf), r"joints\[0\]\.alpha"),
    ("negative rho", lambda p: setattr(p.environment, "rho", -1.0), r"environment\.rho"),
    ("negative g", lambda p: setattr(p.environment, "g", -9.81), r"environment\.g"),
    (
        "current NaN",
        lambda p: setattr(p.environment, "current_W", [np.nan, 0, 0]),
        r"environment\.current_W",
    ),
    ("mount not a rotation", lambda p: setattr(p.mount, "R", 2 * np.eye(3)), r"mount\.R"),
    ("mount reflection", lambda p: setattr(p.mount, "R", -np.eye(3)), r"mount\.R"),
    ("tool NaN", lambda p: setattr(p.tool, "r", [0, 0, np.nan]), r"tool\.r"),
    (
        "negative quadratic damping",
        lambda p: setattr(p.vehicle.damping, "D_quad", -np.ones(6)),
        r"vehicle\.damping\.D_quad",
    ),
    (
        "indefinite linear damping",
        lambda p: _set_link_damping(p, 2, "D_lin", -np.eye(6)),
        r"links\[2\]\.damping\.D_lin",
    ),
    (
        "negative drag",
        lambda p: _set_link_damping(p, 5, "drag_norm", -0.1),
        r"links\[5\]\.damping\.drag_norm",
    ),
]


@pytest.mark.parametrize(
    ("mutate", "field"),
    [pytest.param(m, f, id=name) for name, m, f in PARAMETER_RULES],
)
def test_chain_model_rejects_bad_parameters(mutate, field):
    p = uvms.paper_parameters()
    uvms.ChainModel(p)  # valid before the change
    mutate(p)
    with pytest.raises(ValueError, match=field):
        uvms.ChainModel(p)


def test_body_parameters_validate_names_the_prefix():
    b = uvms.BodyParameters(mass=-2.0)
    with pytest.raises(ValueError, match=r"arm\.mass: must be > 0"):
        b.validate("arm")
    uvms.BodyParameters().validate("ok")


def test_case_study_arguments():
    with pytest.raises(ValueError, match="n_links"):
        uvms.nps_auv2_chain_parameters(-1)
    with pytest.raises(ValueError, match="k: must be >= 0"):
        uvms.smart3s_link_body(-1, 1000.0)
    for bad in ("nope", "paper_chain_", "paper_chain_x", "paper_dry_dry", "Paper"):
        with pytest.raises(ValueError, match="model name"):
            uvms.parameters_by_name(bad)
        with pytest.raises(ValueError, match="model name"):
            uvms.model(bad)


# --- states --------------------------------------------------------------------------------


def _nan_in(field: str) -> Callable[[uvms.State], None]:
    def mutate(x: uvms.State) -> None:
        v = getattr(x, field).copy()  # attributes are read-only copies
        v[0] = np.nan
        setattr(x, field, v)

    return mutate


STATE_RULES = [
    ("p0_W NaN", _nan_in("p0_W"), r"state\.p0_W: must be finite"),
    ("Q0 NaN", _nan_in("Q0"), r"state\.Q0: must be finite"),
    ("nu0 NaN", _nan_in("nu0"), r"state\.nu0: must be finite"),
    ("q NaN", _nan_in("q"), r"state\.q: must be finite"),
    ("qdot inf", lambda x: setattr(x, "qdot", np.full(x.qdot.size, np.inf)), r"state\.qdot"),
    ("zero quaternion", lambda x: setattr(x, "Q0", [0, 0, 0, 0]), r"state\.Q0: must be a unit"),
    ("long quaternion", lambda x: setattr(x, "Q0", [1, 1, 0, 0]), r"state\.Q0: must be a unit"),
    ("q too short", lambda x: setattr(x, "q", x.q[:-1]), r"state\.q: must have size n = 6"),
    ("qdot too long", lambda x: setattr(x, "qdot", np.zeros(7)), r"state\.qdot: must have size"),
]

STATE_CONSUMERS: list[tuple[str, Callable[[uvms.ChainModel, uvms.State], object]]] = [
    ("validate_state", uvms.validate_state),
    ("mass_matrix", uvms.mass_matrix),
    ("inverse_dynamics", lambda m, x: uvms.inverse_dynamics(m, x, np.zeros(6), np.zeros(6))),
    ("forward_dynamics", lambda m, x: uvms.forward_dynamics(m, x, np.zeros(6), np.zeros(6))),
    ("forward_kinematics", uvms.forward_kinematics),
    ("body_twists", uvms.body_twists),
    ("end_effector_twist", uvms.end_effector_twist),
    ("jacobian", uvms.jacobian),
    ("jacobian_world", uvms.jacobian_world),
    ("kinetic_energy", uvms.kinetic_energy),
    ("body_bias", uvms.body_bias),
    ("Simulator.set_state", lambda m, x: uvms.Simulator(m).set_state(x)),
]


@pytest.mark.parametrize(
    ("mutate", "field"), [pytest.param(m, f, id=name) for name, m, f in STATE_RULES]
)
@pytest.mark.parametrize("consumer", [pytest.param(c, id=name) for name, c in STATE_CONSUMERS])
def test_bad_states_are_rejected_everywhere(paper_model, mutate, field, consumer):
    x = uvms.State(paper_model.n_links)
    consumer(paper_model, x)  # valid before the change
    mutate(x)
    with pytest.raises(ValueError, match=field):
        consumer(paper_model, x)


def test_state_constructor_checks():
    with pytest.raises(ValueError, match=r"n: must be in \[0, 9999\] \(got -1\)"):
        uvms.State(-1)
    with pytest.raises(ValueError, match=r"q: must have shape \(3,\) \(got shape \(2,\)\)"):
        uvms.State(3, q=[0.0, 0.0])
    with pytest.raises(ValueError, match=r"qdot: must have shape \(2,\)"):
        uvms.State(q=[0.0, 0.0], qdot=[0.0])


# --- simulator settings and enum strings -------------------------------------------------------


@pytest.mark.parametrize("dt", [0.0, -1e-3, 1.5, np.nan, np.inf])
def test_bad_dt(paper_model, dt):
    with pytest.raises(ValueError, match="dt: must be"):
        uvms.Simulator(paper_model, dt=dt)
    sim = uvms.Simulator(paper_model)
    with pytest.raises(ValueError, match="dt: must be"):
        sim.set_dt(dt)
    assert sim.dt == 1e-3  # unchanged


def test_bad_time_and_step_counts(paper_model):
    sim = uvms.Simulator(paper_model)
    with pytest.raises(ValueError, match="time: must be finite"):
        sim.set_time(np.nan)
    with pytest.raises(ValueError, match="n_steps: must be >= 0"):
        sim.run(-1, np.zeros(6), np.zeros(6))
    assert sim.time == 0.0


@pytest.mark.parametrize("name", ["RK4", "euler", "", "rk4 "])
def test_bad_integrator_strings(paper_model, name):
    with pytest.raises(ValueError, match="integrator: must be 'rk4' or 'semi_implicit_euler'"):
        uvms.Simulator(paper_model, integrator=name)
    with pytest.raises(ValueError, match="integrator"):
        uvms.integrator_from_string(name)


def test_bad_joint_type_strings():
    with pytest.raises(ValueError, match=r"type: must be JointType\.Revolute"):
        uvms.JointParameters(type="helical")
    j = uvms.JointParameters()
    with pytest.raises(ValueError, match=r"JointParameters\.type"):
        j.type = "Revolute"
    with pytest.raises(TypeError, match=r"JointParameters\.type"):
        j.type = 1
    with pytest.raises(TypeError, match="integrator"):
        uvms.Simulator(uvms.model("paper_chain_1"), integrator=0)
    assert j.type == uvms.JointType.Revolute


def test_bad_indices(paper_model):
    for i in (-1, 7):
        with pytest.raises(IndexError, match="body index"):
            paper_model.body(i)
    for i in (0, 7):
        with pytest.raises(IndexError, match="joint index"):
            paper_model.joint_axis(i)
        with pytest.raises(IndexError, match="joint index"):
            paper_model.joint(i)
        with pytest.raises(IndexError, match="joint index"):
            paper_model.joint_transform(i, 0.0)


# --- shapes and finiteness of every array input ------------------------------------------------

_MODEL = uvms.model("paper")
_N = _MODEL.n_links
_STATE = uvms.State(_N)
_SIM = uvms.Simulator(_MODEL)
_BODY = _MODEL.body(1)
_X = uvms.Transform()

V3, V4, V6, M3, M6 = np.ones(3), np.array([1.0, 0, 0, 0]), np.zeros(6), np.eye(3), np.eye(6)

# (name, function, valid keyword arguments); every ndarray argument is then corrupted in turn
FUNCTIONS: list[tuple[str, Callable[..., object], dict]] = [
    ("skew", uvms.skew, {"a": V3}),
    ("unskew", uvms.unskew, {"S": M3}),
    ("quat_to_rotation", uvms.quat_to_rotation, {"q": V4}),
    ("rotation_to_quat", uvms.rotation_to_quat, {"R": M3}),
    ("quat_multiply", uvms.quat_multiply, {"a": V4, "b": V4}),
    ("quat_conjugate", uvms.quat_conjugate, {"q": V4}),
    ("quat_error", uvms.quat_error, {"q": V4, "q_d": V4}),
    ("quat_derivative", uvms.quat_derivative, {"q": V4, "omega": V3}),
    ("quat_exp", uvms.quat_exp, {"phi": V3}),
    ("quat_from_axis_angle", uvms.quat_from_axis_angle, {"axis": V3, "angle": 0.5}),
    ("wrench_transport", uvms.wrench_transport, {"R_i_ip1": M3, "r_i_ip1": V3}),
    ("transport_wrench", uvms.transport_wrench, {"X": _X, "h": V6}),
    ("transport_twist", uvms.transport_twist, {"X": _X, "nu": V6}),
    ("transport_inertia", uvms.transport_inertia, {"X": _X, "M": M6}),
    ("motion_cross", uvms.motion_cross, {"nu": V6, "m": V6}),
    ("force_cross", uvms.force_cross, {"nu": V6, "f": V6}),
    ("coriolis_matrix", uvms.coriolis_matrix, {"M": M6, "nu": V6}),
    ("shift_inertia", uvms.shift_inertia, {"M_c": M6, "r_c": V3}),
    ("relative_twist", uvms.relative_twist, {"nu": V6, "R_W": M3, "current_W": V3}),
    ("damping_wrench", uvms.damping_wrench, {"d": uvms.Damping(), "nu_rel": V6}),
    (
        "restoring_wrench",
        uvms.restoring_wrench,
        {"R_W": M3, "weight": 1.0, "buoyancy": 1.0, "r_G": V3, "r_B": V3},
    ),
    ("rigid_body_mass_matrix", uvms.rigid_body_mass_matrix, {"mass": 1.0, "r_G": V3, "I_G": M3}),
    ("BodyModel.bias", _BODY.bias, {"nu": V6, "R_W": M3, "current_W": V3}),
    ("BodyModel.kinetic_energy", _BODY.kinetic_energy, {"nu": V6, "R_W": M3, "current_W": V3}),
    (
        "inverse_dynamics",
        uvms.inverse_dynamics,
        {"model": _MODEL, "state": _STATE, "nu0_dot": V6, "qddot": np.zeros(_N)},
    ),
    (
        "forward_dynamics",
        uvms.forward_dynamics,
        {"model": _MODEL, "state": _STATE, "h0": V6, "tau": np.zeros(_N)},
    ),
    ("ChainModel.joint_transform", _MODEL.joint_transform, {"i": 1, "q_i": 0.1}),
    ("Simulator.step", _SIM.step, {"h0": V6, "tau": np.zeros(_N)}),
    ("Simulator.run", _SIM.run, {"n_steps": 1, "h0": V6, "tau": np.zeros(_N)}),
    ("Simulator.run_inputs", _SIM.run_inputs, {"h0": np.zeros((2, 6)), "tau": np.zeros((2, _N))}),
]


def _wrong_shapes(a: np.ndarray, any_rows: bool) -> list[np.ndarray]:
    """Arrays of the wrong shape for an argument whose valid value is `a` (any_rows: the number
    of rows is free, as for run_inputs' h0)."""
    bad = [np.zeros((*a.shape[:-1], a.shape[-1] + 1)), a.reshape(-1)[:-1], np.float64(1.0)]
    bad.append(a[np.newaxis] if a.ndim == 1 else a.reshape(-1))
    if a.ndim == 2 and not any_rows:
        bad.append(np.zeros((a.shape[0] + 1, a.shape[1])))
    return bad


def _array_cases():
    for name, fn, kwargs in FUNCTIONS:
        for arg, value in kwargs.items():
            if isinstance(value, np.ndarray):
                any_rows = (name, arg) == ("Simulator.run_inputs", "h0")
                for k, bad in enumerate(_wrong_shapes(value, any_rows)):
                    yield pytest.param(fn, kwargs, arg, bad, "shape", id=f"{name}-{arg}-shape{k}")
                nan = value.astype(float)
                nan.reshape(-1)[0] = np.nan
                yield pytest.param(fn, kwargs, arg, nan, "finite", id=f"{name}-{arg}-nan")
                inf = value.astype(float)
                inf.reshape(-1)[-1] = -np.inf
                yield pytest.param(fn, kwargs, arg, inf, "finite", id=f"{name}-{arg}-inf")
            elif isinstance(value, float):
                yield pytest.param(fn, kwargs, arg, np.nan, "finite", id=f"{name}-{arg}-nan")


@pytest.mark.parametrize(("fn", "kwargs", "arg", "bad", "kind"), list(_array_cases()))
def test_every_array_input_is_checked(fn, kwargs, arg, bad, kind):
    fn(**kwargs)  # valid as given
    message = (
        rf"^{re.escape(arg)}: must have shape" if kind == "shape" else rf"^{arg}: must be finite"
    )
    with pytest.raises(ValueError, match=message):
        fn(**{**kwargs, arg: bad})


def test_shape_messages_give_the_expected_and_received_shapes(paper_model):
    with pytest.raises(ValueError, match=r"^qddot: must have shape \(6,\) \(got shape \(5,\)\)$"):
        uvms.inverse_dynamics(paper_model, uvms.State(6), np.zeros(6), np.zeros(5))
    with pytest.raises(ValueError, match=r"^R: must have shape \(3, 3\) \(got shape \(3, 4\)\)$"):
        uvms.rotation_to_quat(np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"^h0: must have shape \(any, 6\) \(got shape \(4,\)\)"):
        uvms.Simulator(paper_model).run_inputs(np.zeros(4), np.zeros((4, 6)))


def test_non_numeric_inputs_raise_type_error():
    """Inputs that NumPy cannot turn into float64 never reach the C++ code."""
    with pytest.raises(TypeError):
        uvms.skew("abc")
    with pytest.raises(TypeError):
        uvms.skew([[1.0, 2.0], [3.0]])


# --- plain-data setters check shapes (values are checked by the model) -------------------------

SETTERS = [
    (uvms.State, "p0_W", np.zeros(4)),
    (uvms.State, "Q0", np.zeros(3)),
    (uvms.State, "nu0", np.zeros((6, 1))),
    (uvms.State, "q", np.zeros((2, 2))),
    (uvms.State, "qdot", 1.0),
    (uvms.BodyParameters, "r_G", np.zeros(2)),
    (uvms.BodyParameters, "I_G", np.zeros(9)),
    (uvms.BodyParameters, "r_B", np.zeros(6)),
    (uvms.BodyParameters, "M_A", np.zeros((6, 5))),
    (uvms.Damping, "D_lin", np.zeros(6)),
    (uvms.Damping, "D_quad", np.zeros((6, 6))),
    (uvms.Damping, "r_D", np.zeros(2)),
    (uvms.Environment, "current_W", np.zeros(6)),
    (uvms.Transform, "R", np.zeros((3, 4))),
    (uvms.Transform, "r", np.zeros(4)),
]


@pytest.mark.parametrize(
    ("cls", "attr", "bad"), [pytest.param(c, a, b, id=f"{c.__name__}.{a}") for c, a, b in SETTERS]
)
def test_setters_check_shapes(cls, attr, bad):
    obj = cls()
    before = np.array(getattr(obj, attr))
    with pytest.raises(ValueError, match=rf"{attr}: must have shape"):
        setattr(obj, attr, bad)
    np.testing.assert_array_equal(getattr(obj, attr), before)  # unchanged
    with pytest.raises(ValueError, match=rf"^{attr}: must have shape"):
        cls(**{attr: bad})
