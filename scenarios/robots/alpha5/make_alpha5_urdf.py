"""Writes alpha5.urdf: the Reach Alpha 5's joints as the public URDFs place them, with the
inertial data of Reach's data sheet re-expressed in the URDF link frames; and its hydrodynamics
file: the link hydrodynamics of uvms' named model bluerov2_alpha5 (data-sheet volumes and
centres of buoyancy, the model's assumed cylinders and jaws for the rest), taken from the
installed uvms, so that the URDF path and the named model are one model.

    python scenarios/robots/alpha5/make_alpha5_urdf.py > scenarios/robots/alpha5/alpha5.urdf
    python scenarios/robots/alpha5/make_alpha5_urdf.py hydrodynamics \
        > scenarios/robots/alpha5/alpha5_hydrodynamics.yaml

Sources (numbers only; no file copied):
- joints (names, parents, origins, axes): Robotic-Decision-Making-Lab/reach @ 5e37b9df,
  reach_description/description/alpha_5/urdf.xacro (MIT); the same geometry in
  edxmorgan/uvms-simulator @ 53c5dcd8 description/alpha/urdf/alpha_5.urdf.xacro;
- masses, centres of mass, inertias (Table 2), volumes and centres of buoyancy (Table 3) and the
  standard-DH table (Table 1): Reach Robotics, "Reach Alpha MKII - Kinematic and Dynamic
  Properties", V7, Aug 2022 (datasheets/Reach_Alpha_MK2_Kinematic_and_Dynamic_Properties_V007.pdf
  in the same reach repository).

Choices (written into the file's comment too):
- axis_e's origin is 13.2 mm above the housing frame instead of the public 14 mm, so that
  d_1 = 13.2 + 33 = 46.2 mm is the data sheet's (the public URDFs have 47.0 mm; this is the only
  disagreement between the two, found by comparing their kinematics);
- the rpy angles are written exactly (pi, 2 pi / 3 to 17 digits; the public files round them);
- Reach's link 4 includes the closed jaws: the jaw is a fixed load inside m1_link's inertial; the
  jaw mechanism (push rod, mimic fingers) is kept as massless links off the chain;
- alpha5_tcp is the data sheet's tool frame {5} = frame 4 Rz(-pi/2).
The script checks that the URDF's kinematics equals the data sheet's DH table (q_DH = q_URDF) at
random configurations before it prints anything.
"""

from __future__ import annotations

import math
import sys

import numpy as np

PI = math.pi
THETA_C = math.atan2(40.0, 145.3)
# Table 1, in the engine's form A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha): (a, alpha, d, theta)
DH = [
    (0.020, PI / 2, 0.0462, PI),
    (math.hypot(0.040, 0.1453), PI, 0.0, THETA_C - PI / 2),
    (0.020, -PI / 2, 0.0, THETA_C - PI / 2),
    (0.0, PI / 2, -0.180, PI / 2),
]
# Table 2: mass [kg], CoM [mm] and I_COM diagonal and products (SolidWorks sign, +int xy dm)
# [kg mm^2], in Reach's inertial frame {k} = DH frame {k-1} Rz(theta_k + q_k)
INERTIAL = {
    0: (0.234, (-52.425, -7.120, -0.037), (45.012, 393.932, 397.995), (2.832, -4.115, -0.010)),
    1: (0.161, (7.746, 0.112, 25.038), (109.469, 122.362, 43.987), (0.808, 29.828, 0.544)),
    2: (0.38, (73.563, -0.091, -0.734), (82.697, 847.148, 868.483), (-74.836, -1.866, 0.317)),
    3: (0.142, (11.188, -16.660, 0.148), (63.596, 40.651, 75.158), (-21.363, -0.802, 0.337)),
    4: (0.355, (-0.030, -1.482, -100.881), (615.921, 625.307, 62.574), (0.067, -7.916, -0.428)),
}
# Table 3: displaced volume [L] and centre of buoyancy [mm] in the same frames
BUOYANCY = {
    0: (0.157, (-53.0, -3.0, -1.0)),
    1: (0.032, (2.0, -4.0, 31.0)),
    2: (0.218, (76.0, 0.0, -1.0)),
    3: (0.032, (2.0, -4.0, 29.0)),
    4: (0.134, (0.0, 0.0, -97.0)),
}
LINKS = ["m3_inline_link", "m2_1_1_link", "m2_link", "m2_1_3_link", "m1_link"]
# the public joints: name, parent, child, xyz, rpy, axis
JOINTS = [
    ("axis_e", LINKS[0], LINKS[1], (0.0, 0.0, 0.0132), (0.0, 0.0, 0.0), (0, 0, 1)),
    ("axis_d", LINKS[1], LINKS[2], (-0.02, 0.0, 0.033), (0.0, 0.0, 0.0), (0, 1, 0)),
    ("axis_c", LINKS[2], LINKS[3], (-0.04, 0.0, -0.1453), (0.0, 0.0, PI), (0, 1, 0)),
    ("axis_b", LINKS[3], LINKS[4], (0.02, 0.0, 0.033), (0.0, 0.0, 2 * PI / 3), (0, 0, -1)),
]


def rot(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def T(R: np.ndarray | None = None, p: tuple | np.ndarray = (0, 0, 0)) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3] = np.eye(3) if R is None else R
    X[:3, 3] = p
    return X


def rpy(r: float, p: float, y: float) -> np.ndarray:
    return rot([0, 0, 1], y) @ rot([0, 1, 0], p) @ rot([1, 0, 0], r)


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """rpy with R = Rz(y) Ry(p) Rx(r); at p = +-pi/2 (gimbal lock) r = 0."""
    if abs(R[2, 0]) > 1.0 - 1e-12:
        return 0.0, -math.copysign(PI / 2, R[2, 0]), math.atan2(-R[0, 1], R[1, 1])
    p = math.asin(-R[2, 0])
    return math.atan2(R[2, 1], R[2, 2]), p, math.atan2(R[1, 0], R[0, 0])


def dh(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    return T(rot([0, 0, 1], theta)) @ T(p=(0, 0, d)) @ T(p=(a, 0, 0)) @ T(rot([1, 0, 0], alpha))


def urdf_frames(q: np.ndarray) -> list[np.ndarray]:
    """Link frames 1..4 in the housing frame."""
    X, out = np.eye(4), []
    for (_, _, _, xyz, r, axis), qi in zip(JOINTS, q, strict=True):
        X = X @ T(rpy(*r), xyz) @ T(rot(axis, qi))
        out.append(X)
    return out


def dh_frames(q: np.ndarray) -> list[np.ndarray]:
    """DH frames 0..4 (frame 0 = the housing frame) and Reach's inertial frames {1..4}."""
    F, frames, inertial = np.eye(4), [np.eye(4)], [np.eye(4)]
    for (a, alpha, d, theta), qi in zip(DH, q, strict=True):
        inertial.append(F @ T(rot([0, 0, 1], theta + qi)))
        F = F @ dh(a, alpha, d, theta + qi)
        frames.append(F)
    return frames, inertial


def check() -> None:
    rng = np.random.default_rng(5)
    for _ in range(200):
        q = rng.uniform(-math.pi, math.pi, 4)
        L = urdf_frames(q)
        F, _ = dh_frames(q)
        L0 = urdf_frames(np.zeros(4))
        F0, _ = dh_frames(np.zeros(4))
        for k in range(4):  # DH frame k+1 is fixed in link k+1
            Xk = np.linalg.inv(L0[k]) @ F0[k + 1]
            err = np.abs(L[k] @ Xk - F[k + 1]).max()
            assert err < 1e-12, (k, err)


def num(x: float) -> str:
    """Shortest repr; rounding residues below 1e-15 written as 0."""
    return repr(float(x)) if abs(x) > 1e-15 else "0"


def fmt(v) -> str:
    return " ".join(num(x) for x in v)


def main() -> None:
    check()
    q0 = np.zeros(4)
    L = [np.eye(4), *urdf_frames(q0)]  # link frames 0..4 in the housing frame
    _, inertial = dh_frames(q0)
    tool = dh_frames(q0)[0][4] @ T(rot([0, 0, 1], -PI / 2))
    out = []
    w = out.append
    w('<?xml version="1.0"?>')
    w("<!--")
    w("  Reach Alpha 5 (RA-5001), written for uvms by scenarios/robots/alpha5/make_alpha5_urdf.py")
    w("  from published numbers (nothing copied):")
    w("  - joints as the public URDFs place them: Robotic-Decision-Making-Lab/reach @ 5e37b9df,")
    w("    reach_description/description/alpha_5/urdf.xacro (MIT); the same geometry in")
    w("    edxmorgan/uvms-simulator @ 53c5dcd8, description/alpha/urdf/alpha_5.urdf.xacro;")
    w("  - masses, centres of mass and inertias (Table 2; products of inertia given there with the")
    w("    SolidWorks sign, negated here), and the DH table (Table 1): Reach Robotics, 'Reach")
    w("    Alpha MKII - Kinematic and Dynamic Properties', V7, Aug 2022, re-expressed exactly in")
    w("    the URDF link frames (inertial origin and rpy = Reach's inertial frames);")
    w("  - volumes and centres of buoyancy (Table 3): alpha5_hydrodynamics.yaml beside this file.")
    w("  Choices: axis_e's origin is 13.2 mm above the housing frame (public URDFs: 14 mm) so that")
    w("  d_1 = 46.2 mm is the data sheet's (the only disagreement between the sources, 0.8 mm);")
    w("  rpy written to full precision (pi, 2 pi / 3); Reach's link 4 includes the closed jaws, so")
    w("  the jaw is a fixed load inside m1_link's inertial and the jaw mechanism (push rod axis_a,")
    w("  mimic fingers) is massless and off the chain; alpha5_tcp is the data sheet's tool frame")
    w("  {5} = frame 4 Rz(-pi/2). The housing m3_inline_link is DH frame 0. FLU frames (URDF).")
    w("-->")
    w('<robot name="alpha5">')
    for k, name in enumerate(LINKS):
        m, com, diag, prod = INERTIAL[k]
        inertia = np.diag(diag).astype(float)
        inertia[0, 1] = inertia[1, 0] = -prod[0]
        inertia[0, 2] = inertia[2, 0] = -prod[1]
        inertia[1, 2] = inertia[2, 1] = -prod[2]
        inertia *= 1e-6
        X = np.linalg.inv(L[k]) @ inertial[k]  # Reach's inertial frame {k} in link k
        com_L = X[:3, :3] @ (np.array(com) * 1e-3) + X[:3, 3]
        w(f'  <link name="{name}">')
        w("    <inertial>")
        w(f'      <origin xyz="{fmt(com_L)}" rpy="{fmt(rpy_of(X[:3, :3]))}"/>')
        w(f'      <mass value="{m!r}"/>')
        names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        values = (inertia[0, 0], inertia[0, 1], inertia[0, 2], inertia[1, 1], inertia[1, 2])
        values = (*values, inertia[2, 2])
        attrs = " ".join(f'{k}="{num(v)}"' for k, v in zip(names, values, strict=True))
        w(f"      <inertia {attrs}/>")
        w("    </inertial>")
        w("  </link>")
    for name, parent, child, xyz, r, axis in JOINTS:
        w(f'  <joint name="{name}" type="revolute">')
        w(f'    <parent link="{parent}"/>')
        w(f'    <child link="{child}"/>')
        w(f'    <origin xyz="{fmt(xyz)}" rpy="{fmt(r)}"/>')
        w(f'    <axis xyz="{fmt(axis)}"/>')
        w('    <limit lower="0" upper="6.1" effort="9" velocity="0.5"/>')
        w("  </joint>")
    Xt = np.linalg.inv(L[4]) @ tool
    w('  <joint name="tcp_joint" type="fixed">')
    w('    <parent link="m1_link"/>')
    w('    <child link="alpha5_tcp"/>')
    w(f'    <origin xyz="{fmt(Xt[:3, 3])}" rpy="{fmt(rpy_of(Xt[:3, :3]))}"/>')
    w("  </joint>")
    w('  <link name="alpha5_tcp"/>')
    # the jaw mechanism, massless (its mass is in m1_link), off the chain
    w('  <joint name="jaws_joint" type="fixed">')
    w('    <parent link="m1_link"/>')
    w('    <child link="rs1_124_link"/>')
    w('    <origin xyz="0 0 0.09975" rpy="0 0 0"/>')
    w("  </joint>")
    w('  <link name="rs1_124_link"/>')
    w('  <joint name="axis_a" type="prismatic">')
    w('    <parent link="rs1_124_link"/>')
    w('    <child link="push_rod"/>')
    w('    <origin xyz="0 0 0.009" rpy="0 0 0"/>')
    w('    <axis xyz="0 0 1"/>')
    w('    <limit lower="0" upper="0.015" effort="9" velocity="0.5"/>')
    w("  </joint>")
    w('  <link name="push_rod"/>')
    for side, y, ax in (("rs1_130", 0.0155, -1), ("rs1_139", -0.0155, 1)):
        w(f'  <joint name="{side}_joint" type="revolute">')
        w('    <parent link="rs1_124_link"/>')
        w(f'    <child link="{side}_link"/>')
        w(f'    <origin xyz="0 {y!r} 0.0069" rpy="0 0 0"/>')
        w(f'    <axis xyz="{ax} 0 0"/>')
        w('    <limit lower="0" upper="0.5" effort="9" velocity="0.5"/>')
        w('    <mimic joint="axis_a" multiplier="51" offset="0"/>')
        w("  </joint>")
        w(f'  <link name="{side}_link"/>')
    w("</robot>")
    sys.stdout.write("\n".join(out) + "\n")


def hydrodynamics() -> None:
    """The hydrodynamics of uvms' named model bluerov2_alpha5 (model/bluerov2_alpha5.hpp: the
    data sheet's volumes and CoBs, its cylinder ASSUMPTION for added mass and drag), written in
    the data sheet's DH frames (frame: DH frame k placed in link k), so that the numbers are the
    model's own and the URDF path gives the same model."""
    import uvms  # only this mode needs the built package

    check()
    model = uvms.parameters_by_name("bluerov2_alpha5")
    L = [np.eye(4), *urdf_frames(np.zeros(4))]
    F, _ = dh_frames(np.zeros(4))
    w = []
    w.append(
        "# Reach Alpha 5 hydrodynamics for uvms (io/urdf_scenario.hpp), per link of alpha5.urdf,"
    )
    w.append(
        "# magnitudes (the engine's signs), each in the data sheet's DH frame k (frame: its place"
    )
    w.append("# in the URDF link frame), about its origin. Written by make_alpha5_urdf.py")
    w.append(
        "# hydrodynamics from uvms' named model bluerov2_alpha5 (model/bluerov2_alpha5.hpp), where"
    )
    w.append(
        "# the sources and the ASSUMPTIONS are: volumes and centres of buoyancy from the Reach"
    )
    w.append(
        "# data sheet (Table 3); added mass and quadratic drag of a 20 mm cylinder per link, plus"
    )
    w.append("# the closed jaws on link 4 (nothing is published). The housing's volume and CoB")
    w.append("# (m3_inline_link, DH frame 0) join the vehicle with base_links: fold.")
    w.append("uvms_hydrodynamics: 1")
    w.append("links:")
    vol, cob = BUOYANCY[0]
    w.append(f"  {LINKS[0]}:")
    w.append(f"    volume: {num(vol * 1e-3)}")
    w.append(f"    r_B: [{', '.join(num(x * 1e-3) for x in cob)}]")
    for k in range(1, 5):
        b = model.links[k - 1]
        X = np.linalg.inv(L[k]) @ F[k]  # DH frame k in link k
        d = b.damping
        w.append(f"  {LINKS[k]}:")
        w.append(f"    frame: {{xyz: [{', '.join(num(x) for x in X[:3, 3])}],")
        w.append(f"            rpy: [{', '.join(num(x) for x in rpy_of(X[:3, :3]))}]}}")
        w.append(f"    volume: {num(b.volume)}")
        w.append(f"    r_B: [{', '.join(num(x) for x in b.r_B)}]")
        for key, M in (("M_A", b.M_A), ("D_lin", d.D_lin)):
            if np.any(M):
                w.append(f"    {key}:")
                for row in M:
                    w.append(f"      - [{', '.join(num(x) for x in row)}]")
        w.append(f"    D_quad: [{', '.join(num(x) for x in d.D_quad)}]")
        w.append(f"    drag_norm: {num(d.drag_norm)}")
        w.append(f"    r_D: [{', '.join(num(x) for x in d.r_D)}]")
    sys.stdout.write("\n".join(w) + "\n")


if __name__ == "__main__":
    if sys.argv[1:] == ["hydrodynamics"]:
        hydrodynamics()
    else:
        main()
