"""The URDF importer (io/urdf.hpp, model/dh_from_axes.hpp) against Pinocchio's own URDF parser.

For every test URDF (the industrial 7-joint arm of tests/data, the Alpha 5 of scenarios/robots,
random chains with prismatic joints, skewed, parallel, coincident and intersecting axes and fixed
joints between), the imported standard-DH model gives, at random states of the floating base,
the end-effector pose, the mass matrix, RNEA and ABA of pinocchio.buildModelFromUrdf to 1e-9
relative. The uvms vehicle is the URDF root link (its frame the root's frame); both models are
dry, with gravity along +z of the inertial frame (the NED down of uvms; the FLU -> NED
conversion of the mount is tested on its own below).
"""

from __future__ import annotations

import json
import math
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import uvms
from urdf_gen import random_chain_urdf

ROOT = Path(__file__).resolve().parents[2]
INDUSTRIAL = ROOT / "tests" / "data" / "industrial7.urdf"
ALPHA5 = ROOT / "scenarios" / "robots" / "alpha5" / "alpha5.urdf"
ALPHA5_HYDRO = ROOT / "scenarios" / "robots" / "alpha5" / "alpha5_hydrodynamics.yaml"
REL_TOL = 1e-9
G = 9.81

pytestmark = pytest.mark.skipif(not uvms.HAVE_URDF, reason="uvms built without tinyxml2")

#: the largest relative errors met, per quantity, over every oracle comparison (printed at the end
#: of the oracle tests with -s; the report quotes them)
MAX_ERR: dict[str, float] = {}


def rel_err(ours, ref) -> float:
    ours, ref = np.asarray(ours), np.asarray(ref)
    return float(np.linalg.norm(ours - ref) / max(1.0, np.linalg.norm(ref)))


def record(name: str, err: float) -> float:
    MAX_ERR[name] = max(MAX_ERR.get(name, 0.0), err)
    return err


# --- the oracle ---------------------------------------------------------------------------------


class UrdfOracle:
    """Pinocchio's model of a URDF on a free-flyer root; joints off the chain locked at 0."""

    def __init__(self, path: Path, chain_joints: list[str], tip: str) -> None:
        full = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        lock = [
            full.getJointId(name)
            for name in full.names[2:]  # universe, root_joint
            if name not in chain_joints
        ]
        model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        model.gravity = pin.Motion(np.array([0.0, 0.0, G]), np.zeros(3))
        assert list(model.names[2:]) == chain_joints
        self.model, self.data = model, model.createData()
        self.tip = model.getFrameId(tip)
        self.nq = [model.joints[model.getJointId(j)].nq for j in chain_joints]

    def q(self, x: uvms.State) -> np.ndarray:
        parts = [x.p0_W, x.Q0[1:], x.Q0[:1]]
        for qi, nq in zip(x.q, self.nq, strict=True):
            parts.append([qi] if nq == 1 else [math.cos(qi), math.sin(qi)])  # continuous
        return np.concatenate(parts)

    def v(self, x: uvms.State) -> np.ndarray:
        return np.concatenate([x.nu0, x.qdot])


def pruned_below(path: Path, tip: str, out: Path) -> Path:
    """A copy of the URDF without the links below `tip` (what beyond_tip='ignore' leaves out:
    Pinocchio would merge them into the tip's body)."""
    tree = ET.parse(path)
    robot = tree.getroot()
    children: dict[str, list[ET.Element]] = {}
    for j in robot.findall("joint"):
        children.setdefault(j.find("parent").get("link"), []).append(j)
    drop, stack = set(), [tip]
    while stack:
        for j in children.get(stack.pop(), []):
            drop.add(j.find("child").get("link"))
            robot.remove(j)
            stack.append(j.find("child").get("link"))
    for link in robot.findall("link"):
        if link.get("name") in drop:
            robot.remove(link)
    tree.write(out)
    return out


def uvms_params(arm: uvms.UrdfArm) -> uvms.ChainParameters:
    """The imported arm on a vehicle that is the URDF root (vehicle frame = base_link frame),
    dry (make_dry: no joint friction, which Pinocchio's RNEA and ABA do not have)."""
    return uvms.make_dry(
        uvms.ChainParameters(
            name="urdf",
            environment=uvms.Environment(rho=0.0, g=G),
            vehicle=arm.base_load,
            mount=arm.base_dh0,
            joints=arm.joints,
            links=arm.links,
            tool=arm.tool,
        )
    )


def compare(path: Path, base: str, tip: str, rng, n_states: int, beyond_tip="ignore", label=""):
    arm = uvms.import_urdf(path, base, tip, beyond_tip=beyond_tip)
    model = uvms.ChainModel(uvms_params(arm))
    if beyond_tip == "ignore":  # Pinocchio folds everything: give it the file without them
        path = pruned_below(path, tip, path.parent / ("pruned_" + path.name))
    oracle = UrdfOracle(path, arm.joint_names, tip)
    pm, pd = oracle.model, oracle.data
    n = model.n_links
    for k in range(n_states):
        x = uvms.State(
            n,
            p0_W=rng.uniform(-2, 2, 3),
            Q0=(lambda v: v / np.linalg.norm(v))(rng.normal(size=4)),
            nu0=rng.normal(size=6),
            q=rng.uniform(-np.pi, np.pi, n),
            qdot=rng.normal(size=n),
        )
        q, v = oracle.q(x), oracle.v(x)
        what = f"{label} state {k}"
        # end-effector pose (the tip link's frame)
        pin.framesForwardKinematics(pm, pd, q)
        T = uvms.forward_kinematics(model, x)[-1]
        assert record("pose", rel_err(T, pd.oMf[oracle.tip].homogeneous)) < REL_TOL, what
        # mass matrix (CRBA)
        H_pin = pin.crba(pm, pd, q, pin.Convention.LOCAL)
        H_pin = np.triu(H_pin) + np.triu(H_pin, 1).T
        assert record("H", rel_err(uvms.mass_matrix(model, x), H_pin)) < REL_TOL, what
        # inverse dynamics (RNEA)
        a = rng.normal(size=6 + n)
        h = uvms.inverse_dynamics(model, x, a[:6], a[6:])
        assert record("rnea", rel_err(h, pin.rnea(pm, pd, q, v, a))) < REL_TOL, what
        # forward dynamics (ABA)
        tau = np.concatenate([10 * rng.normal(size=6), rng.normal(size=n)])
        nu0_dot, qddot = uvms.forward_dynamics(model, x, tau[:6], tau[6:])
        ddq = pin.aba(pm, pd, q, v, tau, pin.Convention.LOCAL)
        assert record("aba", rel_err(np.concatenate([nu0_dot, qddot]), ddq)) < REL_TOL, what
    return arm


# --- oracle tests -------------------------------------------------------------------------------


def test_industrial_arm_matches_pinocchio(rng, tmp_path) -> None:
    path = tmp_path / INDUSTRIAL.name
    path.write_text(INDUSTRIAL.read_text())
    arm = compare(path, "base_link", "tool0", rng, 40, label="industrial7")
    assert arm.joint_names == ["a1", "a2", "a3", "a4", "a5", "a6", "a7"]
    assert arm.link_groups[0] == ["base_link", "flange"]
    assert arm.link_groups[3] == ["link_3", "elbow_cover"]
    assert arm.link_groups[7] == ["link_7", "tool0"]
    assert "camera_link" in arm.ignored_links
    assert "gripper_base" in arm.ignored_links
    assert [j.friction for j in arm.joints] == [0.8, 0.8, 0.5, 0.5, 0.3, 0.2, 0.1]


def test_industrial_arm_with_the_gripper_folded_matches_pinocchio(rng) -> None:
    # Pinocchio with the finger joints locked at 0 merges the gripper into link 7, as fold does
    arm = compare(INDUSTRIAL, "base_link", "tool0", rng, 20, beyond_tip="fold", label="fold")
    assert arm.folded_beyond_tip == ["gripper_base", "finger_left", "finger_right"]
    assert arm.links[-1].mass == pytest.approx(0.35 + 0.9 + 0.1 + 0.1, rel=1e-15)


def test_alpha5_matches_pinocchio(rng, tmp_path) -> None:
    path = tmp_path / ALPHA5.name
    path.write_text(ALPHA5.read_text())
    compare(path, "m3_inline_link", "alpha5_tcp", rng, 40, label="alpha5")


@pytest.mark.parametrize("relation", ["parallel", "antiparallel", "coincident", "intersecting"])
def test_random_chains_with_special_axes_match_pinocchio(rng, tmp_path, relation) -> None:
    for k in range(6):
        n = 2 + k % 5
        text, used = random_chain_urdf(rng, n, relations=[relation] * (n - 1))
        path = tmp_path / f"{relation}_{k}.urdf"
        path.write_text(text)
        compare(path, "base", "tip", rng, 3, label=f"{relation} chain {k} ({used})")


def test_random_chains_match_pinocchio(rng, tmp_path) -> None:
    kinds = set()
    for k in range(40):
        n = 1 + k % 8
        text, used = random_chain_urdf(rng, n, load_below_tip=k % 2 == 1)
        path = tmp_path / f"chain_{k}.urdf"
        path.write_text(text)
        mode = "fold" if k % 4 == 1 else "ignore"
        arm = compare(path, "base", "tip", rng, 3, beyond_tip=mode, label=f"chain {k} {used}")
        kinds.update(j.type for j in arm.joints)
    assert kinds == {uvms.JointType.Revolute, uvms.JointType.Prismatic}


def test_report_the_agreement_figures() -> None:
    """Runs after the oracle tests (file order): the largest relative errors met."""
    assert set(MAX_ERR) == {"pose", "H", "rnea", "aba"}
    print("\nmax relative error vs Pinocchio:", {k: f"{v:.1e}" for k, v in MAX_ERR.items()})
    assert max(MAX_ERR.values()) < REL_TOL


# --- the Alpha 5: the data sheet's DH table ------------------------------------------------------

THETA_C = math.atan2(40.0, 145.3)
DATASHEET_DH = [  # Reach data sheet Table 1 in uvms form: (a, alpha, d, theta)
    (0.020, math.pi / 2, 0.0462, math.pi),
    (math.hypot(0.040, 0.1453), math.pi, 0.0, THETA_C - math.pi / 2),
    (0.020, -math.pi / 2, 0.0, THETA_C - math.pi / 2),
    (0.0, math.pi / 2, -0.180, math.pi / 2),
]


def datasheet_chain(vehicle: uvms.BodyParameters, env: uvms.Environment) -> uvms.ChainParameters:
    """The Alpha 5 typed in from the data sheet (Tables 1-3) in its DH frames, independently of
    the URDF: CoM, inertia and CoB from Reach's inertial frame {k} = DH {k-1} Rz(theta_k) by
    p_DH = Rx(alpha)^T (p_I - [a, 0, d]); the cylinders of alpha5_hydrodynamics.yaml are not
    part of this check (rho = 0 for them: dry links with the data sheet's volumes)."""
    inertial = [  # m, CoM [mm], I diag, products (SolidWorks sign) [kg mm^2]
        (0.161, (7.746, 0.112, 25.038), (109.469, 122.362, 43.987), (0.808, 29.828, 0.544)),
        (0.38, (73.563, -0.091, -0.734), (82.697, 847.148, 868.483), (-74.836, -1.866, 0.317)),
        (0.142, (11.188, -16.660, 0.148), (63.596, 40.651, 75.158), (-21.363, -0.802, 0.337)),
        (0.355, (-0.030, -1.482, -100.881), (615.921, 625.307, 62.574), (0.067, -7.916, -0.428)),
    ]
    buoyancy = [
        (0.032, (2, -4, 31)),
        (0.218, (76, 0, -1)),
        (0.032, (2, -4, 29)),
        (0.134, (0, 0, -97)),
    ]
    joints, links = [], []
    for (a, alpha, d, theta), (m, com, diag, prod), (vol, cob) in zip(
        DATASHEET_DH, inertial, buoyancy, strict=True
    ):
        joints.append(uvms.JointParameters(a=a, alpha=alpha, d=d, theta=theta))
        c, s = math.cos(alpha), math.sin(alpha)
        Rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        inertia = np.diag(diag).astype(float)
        inertia[0, 1] = inertia[1, 0] = -prod[0]
        inertia[0, 2] = inertia[2, 0] = -prod[1]
        inertia[1, 2] = inertia[2, 1] = -prod[2]
        links.append(
            uvms.BodyParameters(
                mass=m,
                r_G=Rx.T @ (np.array(com) * 1e-3 - [a, 0, d]),
                I_G=Rx.T @ (inertia * 1e-6) @ Rx,
                volume=vol * 1e-3,
                r_B=Rx.T @ (np.array(cob) * 1e-3 - [a, 0, d]),
            )
        )
    c, s = math.cos(-math.pi / 2), math.sin(-math.pi / 2)
    tool = uvms.Transform(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), np.zeros(3))
    mount = uvms.Transform(np.eye(3), [0.19, 0.0, 0.12])  # frame 0 under the bow, axes NED
    return uvms.ChainParameters(
        name="datasheet",
        environment=env,
        vehicle=vehicle,
        mount=mount,
        joints=joints,
        links=links,
        tool=tool,
    )


def test_alpha5_dh_table_is_the_datasheet_s() -> None:
    arm = uvms.import_urdf(ALPHA5, "m3_inline_link", "alpha5_tcp")
    print("\n" + arm.report())
    assert arm.joint_names == ["axis_e", "axis_d", "axis_c", "axis_b"]
    for i, (j, row) in enumerate(zip(arm.joints, DATASHEET_DH, strict=True)):
        found = (j.a, j.alpha, j.d, j.theta)
        np.testing.assert_allclose(found, row, rtol=0, atol=1e-12, err_msg=f"joint {i + 1}")
    # frame 0 is the housing frame; the last frame's z is free: the tool frame's z meets axis 4 at
    # the wrist, so frame 4 takes it (alpha_4 = pi/2, as the data sheet) and the tool is the data
    # sheet's Rz(-pi/2)
    np.testing.assert_allclose(arm.base_dh0.R, np.eye(3), rtol=0, atol=1e-15)
    np.testing.assert_allclose(arm.base_dh0.r, np.zeros(3), rtol=0, atol=1e-15)
    np.testing.assert_allclose(arm.tool.R, [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(arm.tool.r, np.zeros(3), rtol=0, atol=1e-15)
    assert arm.dry_links == [
        "m3_inline_link",
        "m2_1_1_link",
        "m2_link",
        "m2_1_3_link",
        "m1_link",
        "alpha5_tcp",
    ]


def test_alpha5_urdf_and_datasheet_dh_are_one_model(rng) -> None:
    """Same vehicle, the mount of the public URDFs (base_link of the vehicle, FLU: xyz (0.19, 0,
    -0.12), rpy (pi, 0, 0)): poses of the links and the tool, mass matrix and inverse dynamics
    with buoyancy (rho = 1000) agree with the data-sheet DH chain to 1e-12."""
    hydro_free = {"volume", "r_B"}  # the data sheet's only hydrodynamic data
    arm = uvms.import_urdf(ALPHA5, "m3_inline_link", "alpha5_tcp", hydrodynamics=ALPHA5_HYDRO)
    assert arm.dry_links == ["alpha5_tcp"]  # a frame without mass
    env = uvms.Environment(rho=1000.0, g=9.82)
    vehicle = uvms.BodyParameters(
        name="vehicle",
        mass=13.5,
        I_G=np.diag([0.26, 0.23, 0.37]),
        volume=0.0134,
        r_B=[0, 0, -0.01],
    )
    base = uvms.ChainParameters(name="x", environment=env, vehicle=vehicle)
    mount_flu = uvms.Transform(
        np.diag([1.0, math.cos(math.pi), math.cos(math.pi)])
        + np.array([[0, 0, 0], [0, 0, -math.sin(math.pi)], [0, math.sin(math.pi), 0]]),
        [0.19, 0.0, -0.12],
    )
    ours = arm.attach(base, mount_flu, fold_base=False)
    # the data sheet gives volumes and CoBs only: compare with the cylinder terms removed
    for link in ours.links:
        link.M_A = np.zeros((6, 6))
        link.damping = uvms.Damping()
    assert hydro_free
    ref = datasheet_chain(vehicle, env)
    m_ours, m_ref = uvms.ChainModel(ours), uvms.ChainModel(ref)
    for k in range(30):
        x = uvms.State(
            4,
            p0_W=rng.uniform(-1, 1, 3),
            Q0=(lambda v: v / np.linalg.norm(v))(rng.normal(size=4)),
            nu0=rng.normal(size=6),
            q=rng.uniform(-np.pi, np.pi, 4),
            qdot=rng.normal(size=4),
        )
        P, P_ref = uvms.forward_kinematics(m_ours, x), uvms.forward_kinematics(m_ref, x)
        assert rel_err(P, P_ref) < 1e-12, k  # vehicle, frames 1..4, the tool frame {5}
        assert rel_err(uvms.mass_matrix(m_ours, x), uvms.mass_matrix(m_ref, x)) < 1e-12, k
        a = rng.normal(size=10)
        h = uvms.inverse_dynamics(m_ours, x, a[:6], a[6:])
        assert rel_err(h, uvms.inverse_dynamics(m_ref, x, a[:6], a[6:])) < 1e-12, k


# --- the second platform through the URDF path ---------------------------------------------------

SCENARIOS = ROOT / "scenarios"


def chain_numbers(c: uvms.ChainParameters) -> dict[str, np.ndarray]:
    """Every number of a chain but the names, by field."""
    out: dict[str, np.ndarray] = {}

    def body(prefix: str, b: uvms.BodyParameters) -> None:
        d = b.damping
        for name, v in (
            ("mass", b.mass),
            ("r_G", b.r_G),
            ("I_G", b.I_G),
            ("volume", b.volume),
            ("r_B", b.r_B),
            ("M_A", b.M_A),
            ("D_lin", d.D_lin),
            ("D_quad", d.D_quad),
            ("drag_norm", d.drag_norm),
            ("r_D", d.r_D),
        ):
            out[f"{prefix}.{name}"] = np.asarray(v, dtype=float)

    env = c.environment
    out["environment"] = np.array([env.rho, env.g, *env.current_W])
    body("vehicle", c.vehicle)
    for name, X in (("mount", c.mount), ("tool", c.tool)):
        out[f"{name}.R"], out[f"{name}.r"] = np.asarray(X.R), np.asarray(X.r)
    for i, (j, link) in enumerate(zip(c.joints, c.links, strict=True)):
        out[f"joints[{i}]"] = np.array([j.a, j.alpha, j.d, j.theta, j.friction])
        body(f"links[{i}]", link)
    return out


def max_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> tuple[float, str]:
    assert a.keys() == b.keys()
    return max((float(np.max(np.abs(a[k] - b[k]), initial=0.0)), k) for k in a)


def named_model_scenario(urdf: uvms.Scenario) -> uvms.Scenario:
    """The study of scenarios/bluerov2_alpha5.yaml on the named model bluerov2_alpha5 (the
    scenario's current in the plant, the nominal model's environment in the nominal)."""
    named = urdf.copy()
    named.plant = uvms.parameters_by_name("bluerov2_alpha5")
    named.plant.environment.current_W = urdf.plant.environment.current_W
    named.nominal = uvms.parameters_by_name("bluerov2_alpha5")
    named.nominal.environment.current_W = urdf.nominal.environment.current_W
    return named


def test_bluerov2_alpha5_through_the_urdf_is_the_named_model() -> None:
    """scenarios/bluerov2_alpha5.yaml (the arm from alpha5.urdf and its hydrodynamics file,
    the vehicle without the housing, which the URDF's base link brings) gives the named model
    bluerov2_alpha5: DH table, masses, CoMs, inertias, volumes, CoBs, added masses and damping of
    every body, mount and tool, to 1e-12, in the plant (in the current) and in the nominal model
    (the controller's, from the plant, without the current)."""
    urdf = uvms.load_scenario(SCENARIOS / "bluerov2_alpha5.yaml")
    named = named_model_scenario(urdf)
    assert np.linalg.norm(urdf.plant.environment.current_W) > 0.1
    assert not np.any(urdf.nominal.environment.current_W)
    assert urdf.plant.name == "bluerov2_alpha5"
    assert len(urdf.plant.joints) == 4
    assert [j.type for j in urdf.plant.joints] == [j.type for j in named.plant.joints]
    for label, ours, ref in (
        ("plant", urdf.plant, named.plant),
        ("nominal", urdf.nominal, named.nominal),
    ):
        err, where = max_difference(chain_numbers(ours), chain_numbers(ref))
        print(f"\n{label}: max |URDF path - named model| = {err:.1e} ({where})")
        assert err <= 1e-12, (label, where, err)
        # not the same numbers bit for bit: the comparison above is not between a file and itself
        assert err > 0.0, label


def test_bluerov2_alpha5_through_the_urdf_runs_the_same_closed_loop() -> None:
    """2 s of the closed loop (adaptive controller, CLIK, RK4 plant in the current) on the
    scenario and on the same study with the named model: every logged signal the same to
    1e-9."""
    urdf = uvms.load_scenario(SCENARIOS / "bluerov2_alpha5.yaml")
    named = named_model_scenario(urdf)
    steps = round(2.0 / named.dt)
    a, b = uvms.ClosedLoop(urdf).run(steps), uvms.ClosedLoop(named).run(steps)
    assert a.keys() == b.keys()
    assert len(a["t"]) == steps
    assert float(np.max(np.abs(b["e_p"]))) > 1e-4  # the loop does move (an error to follow)
    err, where = max_difference(a, b)
    print(f"\nclosed loop, 2 s: max |URDF path - named model| = {err:.1e} ({where})")
    assert err <= 1e-9, (where, err)


# --- FLU -> NED -------------------------------------------------------------------------------

ONE_LINK = """<?xml version="1.0"?>
<robot name="one">
  <link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.1 0.2 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="arm"><inertial><origin xyz="0.5 0.25 -0.125" rpy="0 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
</robot>
"""
ONE_LINK_HYDRO = """uvms_hydrodynamics: 1
links:
  arm: {volume: 0.001, r_B: [0.25, -0.5, 0.75]}
"""


def test_flu_to_ned_on_a_link_with_known_com_and_buoyancy(tmp_path) -> None:
    """base at the vehicle origin with the vehicle's FLU axes: a point (x, y, z) of the URDF is
    (x, -y, -z) in the NED-style vehicle frame; so are the CoM and the CoB, and with the vehicle
    level the weight (down) and buoyancy (up) act along -z and +z of the URDF."""
    (tmp_path / "one.urdf").write_text(ONE_LINK)
    (tmp_path / "one.yaml").write_text(ONE_LINK_HYDRO)
    arm = uvms.import_urdf(
        tmp_path / "one.urdf", "base", "arm", hydrodynamics=tmp_path / "one.yaml"
    )
    assert arm.dry_links == ["base"]
    env = uvms.Environment(rho=1000.0, g=9.81)
    p = arm.attach(uvms.ChainParameters(name="v", environment=env), fold_base=False)
    np.testing.assert_allclose(p.mount.R, np.diag([1.0, -1.0, -1.0]), atol=1e-15)
    model = uvms.ChainModel(p)
    x = uvms.State(1)
    T1 = uvms.forward_kinematics(model, x)[1]  # link 1 in the inertial frame (vehicle at rest)
    com_W = T1[:3, :3] @ p.links[0].r_G + T1[:3, 3]
    cob_W = T1[:3, :3] @ p.links[0].r_B + T1[:3, 3]
    np.testing.assert_allclose(com_W, [0.1 + 0.5, -(0.2 + 0.25), -(0.3 - 0.125)], atol=1e-15)
    np.testing.assert_allclose(cob_W, [0.1 + 0.25, -(0.2 - 0.5), -(0.3 + 0.75)], atol=1e-15)
    # the joint torque that holds the link: W and B at those points, about the joint axis
    # (URDF z up = NED -z): tau = -(r x f)_z(NED) ... checked against inverse dynamics at rest
    W, B = 2 * 9.81, 1000 * 0.001 * 9.81
    axis_W = np.array([0, 0, -1.0])
    joint_W = np.array([0.1, -0.2, -0.3])
    down = np.array([0, 0, 1.0])
    torque = np.cross(com_W - joint_W, W * down) + np.cross(cob_W - joint_W, -B * down)
    h = uvms.inverse_dynamics(model, x, np.zeros(6), np.zeros(1))
    assert h[6] == pytest.approx(-axis_W @ torque, abs=1e-12)
    # the vehicle's mount of the same arm 1 m forward, turned 90 degrees left (FLU yaw +pi/2):
    c, s = math.cos(math.pi / 2), math.sin(math.pi / 2)
    mount = arm.mount(uvms.Transform(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), [1, 0, 0]))
    # (DH frame 0 is the foot of base's origin on the joint axis: (0.1, 0.2, 0) in base)
    np.testing.assert_allclose(
        mount.r, [1 + 0.1 * c - 0.2 * s, -(0.1 * s + 0.2 * c), 0.0], rtol=0, atol=1e-15
    )


# --- hydrodynamics: Gazebo names, errors ----------------------------------------------------------


def test_gazebo_hydrodynamics_names_are_negated(tmp_path) -> None:
    (tmp_path / "one.urdf").write_text(ONE_LINK)
    (tmp_path / "gz.yaml").write_text(
        "uvms_hydrodynamics: 1\nlinks:\n  arm:\n    volume: 0.001\n    r_B: [0, 0, 0]\n"
        "    xDotU: -1.5\n    yDotV: -2\n    zDotW: -3\n    kDotP: -0.1\n    mDotQ: -0.2\n"
        "    nDotR: -0.3\n    xU: -4\n    nR: -0.5\n    xUabsU: -6\n    nRabsR: -0.7\n"
    )
    arm = uvms.import_urdf(tmp_path / "one.urdf", "base", "arm", hydrodynamics=tmp_path / "gz.yaml")
    b = arm.links[0]  # DH frame 1 = the link frame rotated about z only (signed permutation)
    assert sorted(np.abs(np.diag(b.M_A))[:3]) == pytest.approx([1.5, 2.0, 3.0])
    assert b.damping.D_quad.max() == pytest.approx(6.0)
    assert b.damping.D_quad.min() == 0.0
    (tmp_path / "bad.yaml").write_text(
        "uvms_hydrodynamics: 1\nlinks:\n  arm: {volume: 0.001, r_B: [0, 0, 0], xU: 4}\n"
    )
    with pytest.raises(ValueError, match=r"bad.yaml: links.arm.xU: .*<= 0 .*got 4"):
        uvms.import_urdf(tmp_path / "one.urdf", "base", "arm", hydrodynamics=tmp_path / "bad.yaml")
    (tmp_path / "twice.yaml").write_text(
        "uvms_hydrodynamics: 1\nlinks:\n  arm: {volume: 0.001, r_B: [0, 0, 0], xU: -4, "
        "D_lin: {diagonal: [1, 1, 1, 1, 1, 1]}}\n"
    )
    with pytest.raises(ValueError, match=r"links.arm.xU: is given twice"):
        uvms.import_urdf(
            tmp_path / "one.urdf", "base", "arm", hydrodynamics=tmp_path / "twice.yaml"
        )
    (tmp_path / "typo.yaml").write_text(
        "uvms_hydrodynamics: 1\nlinks:\n  armm: {volume: 0.001, r_B: [0, 0, 0]}\n"
    )
    with pytest.raises(ValueError, match=r"one.urdf: hydrodynamics: names a link .*armm"):
        uvms.import_urdf(tmp_path / "one.urdf", "base", "arm", hydrodynamics=tmp_path / "typo.yaml")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: s.replace("</robot>", ""), r"bad.urdf: line \d+: not valid XML"),
        (
            lambda s: s.replace('value="2"', 'value="-2"'),
            r"link 'arm' <inertial> <mass value>: must be >= 0 \(got -2\)",
        ),
        (
            lambda s: s.replace('xyz="0 0 1"', 'xyz="0 0 0"'),
            r"joint 'j' <axis xyz>: must not be zero",
        ),
        (
            lambda s: s.replace('iyy="0.02"', 'iyy="-0.02"'),
            r"link 'arm' <inertial> <inertia>: must be positive semidefinite",
        ),
        (
            lambda s: s.replace('<child link="arm"/>', '<child link="arn"/>'),
            r"joint 'j' <child link>: no such link \(got arn\)",
        ),
        (
            lambda s: s.replace('type="revolute"', 'type="floating"'),
            r"joint 'j': is on the chain.*floating",
        ),
        (lambda s: s.replace("<axis", '<mimic joint="x"/><axis'), r"joint 'j': is a mimic joint"),
        (
            lambda s: s.replace('value="2"', 'value="abc"'),
            r"<mass> value: must be 1 numbers \(got 'abc'\)",
        ),
    ],
)
def test_bad_urdf_files_name_the_file_the_element_and_the_value(tmp_path, edit, message) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(edit(ONE_LINK))
    with pytest.raises(ValueError, match=message):
        uvms.import_urdf(path, "base", "arm")


def test_missing_links_and_options_are_named(tmp_path) -> None:
    path = tmp_path / "one.urdf"
    path.write_text(ONE_LINK)
    with pytest.raises(
        ValueError, match=r"one.urdf: tip_link: no such link in the file \(got 'hand'\)"
    ):
        uvms.import_urdf(path, "base", "hand")
    with pytest.raises(ValueError, match=r"tip_link: is not below base_link 'arm' \(got 'base'\)"):
        uvms.import_urdf(path, "arm", "base")
    with pytest.raises(ValueError, match=r"beyond_tip: must be 'ignore' or 'fold' \(got 'keep'\)"):
        uvms.import_urdf(path, "base", "arm", beyond_tip="keep")
    with pytest.raises(ValueError, match=r"nothing.urdf: cannot open"):
        uvms.import_urdf(tmp_path / "nothing.urdf", "base", "arm")


# --- the scenario hook ---------------------------------------------------------------------------


ONE_JOINT_SCENARIO = """uvms_scenario: 1
name: one
plant:
  name: one
  environment: {rho: 1000, g: 9.81, current_W: [0, 0, 0]}
  vehicle: {name: vehicle, mass: 10, r_G: [0, 0, 0], I_G: {diagonal: [1, 1, 1]}, volume: 0.01,
            r_B: [0, 0, -0.01], M_A: {diagonal: [1, 1, 1, 0.1, 0.1, 0.1]},
            damping: {D_lin: {diagonal: [1, 1, 1, 1, 1, 1]}, D_quad: [0, 0, 0, 0, 0, 0],
                      drag_norm: 0, r_D: [0, 0, 0]}}
  ARM
nominal: {from_plant: true}
controller: {lambda_p0: 1, lambda_o0: 1, lambda: [1], feedforward: false,
             freeze_adaptation_when_saturated: false, h0_max: [.inf, .inf, .inf, .inf, .inf, .inf],
             tau_max: [.inf],
             bodies: [{K_v: {diagonal: [1, 1, 1, 1, 1, 1]}, adapt: true,
                       K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]},
                       theta_hat0: [0, 0, 0, 0, 0, 0, 0, 0, 0]},
                      {K_v: {diagonal: [1, 1, 1, 1, 1, 1]}, adapt: true,
                       K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]},
                       theta_hat0: [0, 0, 0, 0, 0, 0, 0, 0, 0]}]}
ik: {mode: arm_only, K_p: 1, K_o: 1, damping_max: 0.1, sigma_threshold: 0.01, K_vehicle_p: 1,
     K_vehicle_o: 1}
task: {type: line, displacement: [0, 0.1, 0], n_travels: 1, travel_time: 1}
initial: {p0_W: [0, 0, 0], Q0: [1, 0, 0, 0], nu0: [0, 0, 0, 0, 0, 0], q: [0.25], qdot: [0]}
run: {dt: 0.001, plant_substeps: 1, duration: 1, mode: lockstep}
"""
ARM = (
    "arm: {urdf: robots/one.urdf, base_link: base, tip_link: arm, hydrodynamics: robots/one.yaml,"
    " mount: {xyz: [0.5, 0, -0.25], rpy: [3.141592653589793, 0, 0]}}"
)


def same_chain(a: uvms.ChainParameters, b: uvms.ChainParameters) -> bool:
    """Every number of two chains equal (==)."""

    def body(x: uvms.BodyParameters) -> list:
        d = x.damping
        return [x.mass, x.r_G, x.I_G, x.volume, x.r_B, x.M_A, d.D_lin, d.D_quad, d.drag_norm, d.r_D]

    def joint(j: uvms.JointParameters) -> list:
        return [j.type, j.a, j.alpha, j.d, j.theta, j.friction]

    def flat(c: uvms.ChainParameters) -> list:
        out = [*body(c.vehicle), c.mount.R, c.mount.r, c.tool.R, c.tool.r]
        for j, link in zip(c.joints, c.links, strict=True):
            out += joint(j) + body(link)
        return out

    fa, fb = flat(a), flat(b)
    return len(fa) == len(fb) and all(np.array_equal(x, y) for x, y in zip(fa, fb, strict=True))


def _robots(tmp_path: Path) -> None:
    (tmp_path / "robots").mkdir(exist_ok=True)
    (tmp_path / "robots" / "one.urdf").write_text(ONE_LINK)
    (tmp_path / "robots" / "one.yaml").write_text(ONE_LINK_HYDRO)


def test_scenario_arm_from_urdf_loads_and_writes_the_dh_model(tmp_path) -> None:
    _robots(tmp_path)
    path = tmp_path / "one_arm.yaml"  # the URDF and hydrodynamics paths: beside this file
    path.write_text(ONE_JOINT_SCENARIO.replace("ARM", ARM))
    cs = uvms.load_scenario(path)
    arm = uvms.import_urdf(
        tmp_path / "robots" / "one.urdf",
        "base",
        "arm",
        hydrodynamics=tmp_path / "robots" / "one.yaml",
    )
    R = np.diag([1.0, math.cos(math.pi), math.cos(math.pi)])
    R[1, 2], R[2, 1] = -math.sin(math.pi), math.sin(math.pi)
    vehicle_only = cs.plant.copy()
    expected = arm.attach(vehicle_only, uvms.Transform(R, [0.5, 0, -0.25]), fold_base=True)
    assert same_chain(cs.plant, expected)
    # base_link is massless and dry here: folding it leaves the vehicle as written
    assert cs.plant.vehicle.mass == 10.0
    # FLU pi-roll -> NED: DH frame 0 (base's origin moved to axis 1, (0.1, 0.2, 0) in base) at
    # (0.5, 0, 0.25) + (0.1, 0.2, 0) in the vehicle frame, axes those of the vehicle
    np.testing.assert_allclose(cs.plant.mount.R, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(cs.plant.mount.r, [0.6, 0.2, 0.25], atol=1e-15)
    # the writer writes the resolved DH model: it reads back exactly, without the URDF
    again = uvms.load_scenario_string(uvms.scenario_to_yaml(cs), "again.yaml")
    assert uvms.same_case_study(again, cs)


@pytest.mark.parametrize(
    ("arm", "message"),
    [
        (
            ARM.replace("tip_link: arm", "tip_link: hand"),
            r"one_arm.yaml: plant.arm: .*one.urdf: tip_link: no such link",
        ),
        (
            ARM.replace("beyond_tip", "x").replace("}}", "}, beyond_tip: keep}"),
            r"plant.arm.beyond_tip: must be 'ignore' or 'fold'",
        ),
        (
            ARM.replace("urdf: robots/one.urdf", "urdf: robots/none.urdf"),
            r"none.urdf: cannot open the URDF file",
        ),
        (
            ARM.replace("hydrodynamics: robots/one.yaml", "hydrodynamic: robots/one.yaml"),
            r"plant.arm.hydrodynamic: unknown key",
        ),
        (
            ARM.replace("rpy: [3.141592653589793, 0, 0]", "rpy: [1, 2]"),
            r"plant.arm.mount.rpy: must have 3 entries",
        ),
    ],
)
def test_scenario_arm_errors_name_the_key(tmp_path, arm, message) -> None:
    _robots(tmp_path)
    path = tmp_path / "one_arm.yaml"
    path.write_text(ONE_JOINT_SCENARIO.replace("ARM", arm))
    with pytest.raises(ValueError, match=message):
        uvms.load_scenario(path)


def test_hydrodynamics_given_in_another_frame_are_the_same_body(tmp_path) -> None:
    """The same numbers given in the link frame, or in a frame placed in it (turned by pi/2
    about z and moved: D_quad's axes permuted), give the same body."""
    (tmp_path / "one.urdf").write_text(ONE_LINK)
    t, yaw = np.array([0.1, -0.05, 0.2]), math.pi / 2
    R = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    r_B, r_D = np.array([0.25, -0.5, 0.75]), np.array([0.1, 0.2, 0.3])
    M_A = np.diag([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    D_quad = np.array([4.0, 5.0, 6.0, 0.4, 0.5, 0.6])
    # the frame F in the link L: x_L = R x_F + t; a twist at L's origin seen at F's origin, in
    # F's axes: Phi = [[R^T, -R^T S(t)], [0, R^T]]; M_A(L) = Phi^T M_A(F) Phi
    S = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    Phi = np.zeros((6, 6))
    Phi[:3, :3], Phi[:3, 3:], Phi[3:, 3:] = R.T, -R.T @ S, R.T
    perm = np.abs(R.T).argmax(axis=1)  # axis k of F is axis perm[k] of L

    def entry(name: str, frame: str, rb, ma, dq, rd) -> str:
        rows = "\n".join(f"      - [{', '.join(repr(float(x)) for x in row)}]" for row in ma)
        return (
            f"  {name}:\n{frame}    volume: 0.001\n    r_B: {list(map(float, rb))}\n"
            f"    M_A:\n{rows}\n    D_quad: {list(map(float, dq))}\n"
            f"    r_D: {list(map(float, rd))}\n"
        )

    head = "uvms_hydrodynamics: 1\nlinks:\n"
    in_F = entry(
        "arm",
        f"    frame: {{xyz: {list(map(float, t))}, rpy: [0, 0, {yaw!r}]}}\n",
        r_B,
        M_A,
        D_quad,
        r_D,
    )
    in_L = entry(
        "arm",
        "",
        R @ r_B + t,
        Phi.T @ M_A @ Phi,
        np.concatenate([D_quad[:3][np.argsort(perm)], D_quad[3:][np.argsort(perm)]]),
        R @ r_D + t,
    )
    (tmp_path / "f.yaml").write_text(head + in_F)
    (tmp_path / "l.yaml").write_text(head + in_L)
    a = uvms.import_urdf(tmp_path / "one.urdf", "base", "arm", hydrodynamics=tmp_path / "f.yaml")
    b = uvms.import_urdf(tmp_path / "one.urdf", "base", "arm", hydrodynamics=tmp_path / "l.yaml")
    x, y = a.links[0], b.links[0]
    for name in ("r_B", "M_A"):
        assert rel_err(getattr(x, name), getattr(y, name)) < 1e-14, name
    assert rel_err(x.damping.D_quad, y.damping.D_quad) < 1e-15
    assert rel_err(x.damping.r_D, y.damping.r_D) < 1e-15


def test_uvms_rt_reads_the_urdf_arm_through_the_same_loader(tmp_path) -> None:
    """uvms-rt (lockstep) runs the URDF scenario: the final end-effector error it reports is that
    of the Python closed loop on the scenario Python loads (one loader, io/scenario.hpp)."""
    from test_rt import UVMS_RT

    assert UVMS_RT is not None, "uvms-rt is neither installed nor built (pip install .)"
    _robots(tmp_path)
    path = tmp_path / "one_arm.yaml"
    path.write_text(ONE_JOINT_SCENARIO.replace("ARM", ARM))
    p = subprocess.run(
        [UVMS_RT, "--scenario", str(path), "--mode", "lockstep", "--duration", "0.2", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert summary["cycles"] == 200
    loop = uvms.ClosedLoop(uvms.load_scenario(path))
    loop.run(200)
    assert summary["ee_position_error_final_m"] == pytest.approx(
        float(np.linalg.norm(loop.end_effector_error()[0])), rel=1e-12
    )
