"""Pinocchio oracle: the rigid-body (dry) dynamics of a uvms ChainParameters, built independently.

The Pinocchio model is assembled here from the plain parameters only (no uvms kinematics is
reused), so that agreement with uvms checks its DH kinematics, twist recursion (2), Newton-Euler
(1)-(5), mass matrix and articulated-body forward dynamics against a second implementation.

Construction (paper Sec. 2, standard DH A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha)):

- joint 1 of Pinocchio is a JointModelFreeFlyer for the vehicle, placed at the world origin. Its
  configuration is [x y z qx qy qz qw] and its velocity the local [v; w]: the same as uvms' p0_W,
  Q0 (reordered, uvms is scalar first) and nu0;
- arm joint i is a JointModelRZ (revolute) or JointModelPZ (prismatic) whose frame is the parent
  DH frame i-1 (after the joint motion): it is placed at the previous body's DH tail (the mount
  for i = 1), composed with Rz(theta0) for a prismatic joint. The child body frame i is the
  joint frame composed with the tail Rz(theta0) Tz(d) Tx(a) Rx(alpha) (revolute) or
  Tz(d0) Tx(a) Rx(alpha) (prismatic, whose Tz(d0 + q) = Tz(q) Tz(d0));
- each body's inertia pin.Inertia(mass, r_G, I_G) is expressed in its joint frame;
- gravity [0, 0, +g]: NED, z down;
- an operational frame "ee" = last body frame (the vehicle's if n = 0) composed with the tool.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import uvms


def _rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _se3(R: np.ndarray | None = None, p: np.ndarray | None = None) -> pin.SE3:
    R = np.eye(3) if R is None else np.asarray(R, dtype=float)
    p = np.zeros(3) if p is None else np.asarray(p, dtype=float)
    return pin.SE3(R, p)


def _tz(d: float) -> pin.SE3:
    return _se3(p=[0.0, 0.0, d])


def _tx(a: float) -> pin.SE3:
    return _se3(p=[a, 0.0, 0.0])


def joint_head_and_tail(j: uvms.JointParameters) -> tuple[pin.SE3, pin.SE3]:
    """(head, tail): DH frame i = DH frame i-1 * head * Joint(q) * tail for joint j."""
    if j.type == uvms.JointType.Revolute:
        head = _se3()
        tail = _se3(_rot_z(j.theta)) * _tz(j.d) * _tx(j.a) * _se3(_rot_x(j.alpha))
    else:
        head = _se3(_rot_z(j.theta))
        tail = _tz(j.d) * _tx(j.a) * _se3(_rot_x(j.alpha))
    return head, tail


def _inertia(b: uvms.BodyParameters) -> pin.Inertia:
    return pin.Inertia(b.mass, np.asarray(b.r_G), np.asarray(b.I_G))


class PinOracle:
    """Pinocchio model and data of the dry rigid-body system described by `params`."""

    def __init__(self, params: uvms.ChainParameters) -> None:
        self.n = len(params.joints)
        model = pin.Model()
        model.gravity = pin.Motion(np.array([0.0, 0.0, params.environment.g]), np.zeros(3))
        jid = model.addJoint(0, pin.JointModelFreeFlyer(), _se3(), "vehicle")
        model.appendBodyToJoint(jid, _inertia(params.vehicle), _se3())
        self.joint_ids = [jid]
        self.tails = [_se3()]  # body frame i in its joint frame (vehicle: identity)
        previous_tail = _se3(params.mount.R, params.mount.r)  # DH frame 0 in the vehicle frame
        for i, (j, link) in enumerate(zip(params.joints, params.links, strict=True), start=1):
            head, tail = joint_head_and_tail(j)
            jm = pin.JointModelRZ() if j.type == uvms.JointType.Revolute else pin.JointModelPZ()
            jid = model.addJoint(jid, jm, previous_tail * head, f"joint{i}")
            model.appendBodyToJoint(jid, tail.act(_inertia(link)), _se3())
            self.joint_ids.append(jid)
            self.tails.append(tail)
            previous_tail = tail
        # the tool is given in frame n, the vehicle frame itself when n = 0 (no mount then)
        ee_placement = self.tails[-1] * _se3(params.tool.R, params.tool.r)
        self.ee_id = model.addFrame(
            pin.Frame("ee", jid, ee_placement, pin.FrameType.OP_FRAME), False
        )
        self.model = model
        self.data = model.createData()

    # --- state conversion -------------------------------------------------------------------
    @staticmethod
    def configuration(state: uvms.State) -> np.ndarray:
        """Pinocchio q = [p0_W, eps, eta, q] from uvms' scalar-first Q0 = [eta, eps]."""
        Q0 = state.Q0
        return np.concatenate([state.p0_W, Q0[1:], Q0[:1], state.q])

    @staticmethod
    def velocity(state: uvms.State) -> np.ndarray:
        """Pinocchio v = zeta = [nu0; qdot], Eq. (6)."""
        return np.concatenate([state.nu0, state.qdot])

    # --- dynamics ----------------------------------------------------------------------------
    def mass_matrix(self, state: uvms.State) -> np.ndarray:
        """CRBA; Pinocchio fills the upper triangle only, symmetrised here."""
        H = pin.crba(self.model, self.data, self.configuration(state), pin.Convention.LOCAL)
        H = np.triu(H)
        return H + np.triu(H, 1).T

    def inverse_dynamics(
        self, state: uvms.State, nu0_dot: np.ndarray, qddot: np.ndarray
    ) -> np.ndarray:
        """RNEA: [h0; tau] for the accelerations [nu0_dot; qddot]."""
        a = np.concatenate([nu0_dot, qddot])
        return pin.rnea(
            self.model, self.data, self.configuration(state), self.velocity(state), a
        ).copy()

    def forward_dynamics(
        self, state: uvms.State, h0: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """ABA: (nu0_dot, qddot) for the generalized force [h0; tau]."""
        ddq = pin.aba(
            self.model,
            self.data,
            self.configuration(state),
            self.velocity(state),
            np.concatenate([h0, tau]),
            pin.Convention.LOCAL,
        ).copy()
        return ddq[:6], ddq[6:]

    def kinetic_energy(self, state: uvms.State) -> float:
        return float(
            pin.computeKineticEnergy(
                self.model, self.data, self.configuration(state), self.velocity(state)
            )
        )

    # --- kinematics --------------------------------------------------------------------------
    def poses(self, state: uvms.State) -> np.ndarray:
        """Homogeneous transforms of the body frames 0..n and of the end effector, (n+2, 4, 4)."""
        pin.forwardKinematics(
            self.model, self.data, self.configuration(state), self.velocity(state)
        )
        pin.updateFramePlacements(self.model, self.data)
        T = [
            (self.data.oMi[jid] * tail).homogeneous
            for jid, tail in zip(self.joint_ids, self.tails, strict=True)
        ]
        T.append(self.data.oMf[self.ee_id].homogeneous)
        return np.array(T)

    def body_twists(self, state: uvms.State) -> np.ndarray:
        """Body twists [v; w] of bodies 0..n in their own frames, (n+1, 6)."""
        pin.forwardKinematics(
            self.model, self.data, self.configuration(state), self.velocity(state)
        )
        return np.array(
            [
                tail.actInv(self.data.v[jid]).vector
                for jid, tail in zip(self.joint_ids, self.tails, strict=True)
            ]
        )

    def jacobian(self, state: uvms.State) -> np.ndarray:
        """End-effector Jacobian in the end-effector frame (LOCAL), (6, 6+n), Eq. (7)."""
        q = self.configuration(state)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameJacobian(
            self.model, self.data, self.ee_id, pin.ReferenceFrame.LOCAL
        ).copy()
