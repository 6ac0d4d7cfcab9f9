"""Random serial-chain URDF files for the importer's oracle tests (test_urdf.py).

Each chain is built in the base frame at q = 0 and written as URDF origins: revolute, continuous
and prismatic joints whose axes are skewed (random), parallel, anti-parallel, coincident or
intersecting with the previous joint's axis, fixed joints (with and without mass) between them,
a massless branch off the chain and, optionally, a load below the tip (a fixed link and a
prismatic joint, for beyond_tip)."""

from __future__ import annotations

import numpy as np

RELATIONS = ("skew", "parallel", "antiparallel", "coincident", "intersecting")


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def rotation(rng: np.random.Generator) -> np.ndarray:
    q = unit(rng.normal(size=4))
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy of R = Rz(y) Ry(p) Rx(r) (never at gimbal lock for random R)."""
    p = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    return float(np.arctan2(R[2, 1], R[2, 2])), p, float(np.arctan2(R[1, 0], R[0, 0]))


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, p
    return X


def fmt(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def inertial(rng: np.random.Generator, mass_range=(0.3, 5.0)) -> str:
    m = rng.uniform(*mass_range)
    d = m * rng.uniform(0.002, 0.03, 3)
    d = np.sort(d)
    d[2] = min(d[2], 0.95 * (d[0] + d[1]))  # a physical inertia (triangle inequality)
    R = rotation(rng)
    Ic = R @ np.diag(d) @ R.T
    rpy = rpy_of(rotation(rng))
    com = rng.uniform(-0.1, 0.1, 3)
    return (
        f'<inertial><origin xyz="{fmt(com)}" rpy="{fmt(rpy)}"/><mass value="{float(m)!r}"/>'
        f'<inertia ixx="{float(Ic[0, 0])!r}" ixy="{float(Ic[0, 1])!r}" '
        f'ixz="{float(Ic[0, 2])!r}" iyy="{float(Ic[1, 1])!r}" iyz="{float(Ic[1, 2])!r}" '
        f'izz="{float(Ic[2, 2])!r}"/></inertial>'
    )


def random_chain_urdf(
    rng: np.random.Generator, n: int, relations: list[str] | None = None, load_below_tip=False
) -> tuple[str, list[str]]:
    """URDF text of a chain of n moving joints, base 'base', tip 'tip'; the relations used."""
    links = [f'<link name="base">{inertial(rng, (2.0, 20.0))}</link>']
    joints = []
    used = []
    parent, parent_pose = "base", np.eye(4)  # the parent link's frame in the base frame
    prev_p, prev_u = None, None
    for k in range(n):
        # a fixed link before this joint, half of the time (with or without mass)
        if k > 0 and rng.random() < 0.5:
            fixed_pose = parent_pose @ pose(rotation(rng), rng.uniform(-0.2, 0.2, 3))
            name = f"fixed_{k}"
            body = inertial(rng) if rng.random() < 0.6 else ""
            links.append(f'<link name="{name}">{body}</link>')
            X = np.linalg.inv(parent_pose) @ fixed_pose
            joints.append(
                f'<joint name="{name}_joint" type="fixed"><parent link="{parent}"/>'
                f'<child link="{name}"/><origin xyz="{fmt(X[:3, 3])}" '
                f'rpy="{fmt(rpy_of(X[:3, :3]))}"/></joint>'
            )
            parent, parent_pose = name, fixed_pose
        rel = "skew" if k == 0 else (relations[k - 1] if relations else rng.choice(RELATIONS))
        used.append(str(rel))
        R = rotation(rng)  # the joint frame's orientation in the base frame
        u_world = unit(rng.normal(size=3))
        p = rng.uniform(-0.4, 0.4, 3)
        if rel in ("parallel", "antiparallel", "coincident"):
            u_world = prev_u if rel != "antiparallel" else -prev_u
        if rel == "coincident":
            p = prev_p + rng.uniform(-0.3, 0.3) * prev_u
            u_world = prev_u if rng.random() < 0.5 else -prev_u
        if rel == "intersecting":
            p = prev_p + rng.uniform(-0.3, 0.3) * prev_u
        axis = R.T @ u_world  # in the joint frame
        # a URDF axis along a coordinate axis half of the time (the common case)
        if rel == "skew" and rng.random() < 0.5:
            axis = np.zeros(3)
            axis[rng.integers(3)] = rng.choice([-1.0, 1.0])
            u_world = R @ axis
        kind = rng.choice(["revolute", "continuous", "prismatic"], p=[0.45, 0.15, 0.4])
        J = pose(R, p)
        X = np.linalg.inv(parent_pose) @ J
        child = "tip" if k == n - 1 else f"link_{k + 1}"
        links.append(f'<link name="{child}">{inertial(rng)}</link>')
        limit = '<limit lower="-3" upper="3" effort="10" velocity="1"/>'
        joints.append(
            f'<joint name="j{k + 1}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{fmt(X[:3, 3])}" '
            f'rpy="{fmt(rpy_of(X[:3, :3]))}"/><axis xyz="{fmt(axis)}"/>'
            f"{limit if kind != 'continuous' else ''}</joint>"
        )
        # parse-back of what was written (rpy), so that the next relation holds for the file
        Xw = rpy_matrix(*rpy_of(X[:3, :3]))
        J = parent_pose @ pose(Xw, X[:3, 3])
        prev_p, prev_u = J[:3, 3], unit(J[:3, :3] @ axis)
        parent, parent_pose = child, J
        # a massless branch off the chain (ignored), once
        if k == 0:
            links.append('<link name="branch"/>')
            joints.append(
                '<joint name="branch_joint" type="fixed"><parent link="link_1"/>'
                '<child link="branch"/><origin xyz="0.1 0 0" rpy="0 0 0"/></joint>'
                if n > 1
                else '<joint name="branch_joint" type="fixed"><parent link="base"/>'
                '<child link="branch"/><origin xyz="0.1 0 0" rpy="0 0 0"/></joint>'
            )
    if load_below_tip:
        links.append(f'<link name="load">{inertial(rng)}</link>')
        joints.append(
            '<joint name="load_joint" type="fixed"><parent link="tip"/><child link="load"/>'
            f'<origin xyz="{fmt(rng.uniform(-0.1, 0.1, 3))}" rpy="0.1 0.2 0.3"/></joint>'
        )
        links.append(f'<link name="finger">{inertial(rng)}</link>')
        joints.append(
            '<joint name="finger_joint" type="prismatic"><parent link="load"/>'
            '<child link="finger"/><origin xyz="0 0.02 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>'
            '<limit lower="0" upper="0.04" effort="10" velocity="1"/></joint>'
        )
    text = '<?xml version="1.0"?>\n<robot name="random">\n' + "\n".join(links + joints)
    return text + "\n</robot>\n", used
