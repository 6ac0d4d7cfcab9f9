"""
uvms._core: C++ engine of uvms (underwater vehicle-manipulator systems): spatial algebra, models, Newton-Euler dynamics, the simulator and the adaptive controller. Names equal the C++ ones.

Attributes of the plain-data classes (ChainParameters, BodyParameters, ControllerConfig, Scenario, FaultConfig, State, ...) follow one rule, so that no write through an attribute is lost without a word: a struct attribute is a live view of its owner (cs.controller.feedforward = True changes cs); a list attribute is a live sequence view (p.links[0].mass = 2 changes p; assign a whole list to change its length; views of the elements of a replaced list keep the old values); an array attribute is a read-only copy (cs.faults.current_step_W[0] = 1 raises ValueError: assign the whole array). Views keep their owner alive. Engine objects (ChainModel, Simulator, ClosedLoop, ...) hand out copies: ChainModel.parameters, Simulator.state.
"""

from __future__ import annotations

import collections.abc
import os
import typing

import numpy
import numpy.typing

__all__: list[str] = [
    "HAVE_URDF",
    "HAVE_YAML",
    "AdaptiveController",
    "AllocationReport",
    "Allocator",
    "AllocatorConfig",
    "ArrayList",
    "BodyGains",
    "BodyGainsList",
    "BodyModel",
    "BodyParameters",
    "BodyParametersList",
    "ChainModel",
    "ChainParameters",
    "ClosedLoop",
    "ControllerConfig",
    "Damping",
    "Desired",
    "DivergenceError",
    "Environment",
    "FaultConfig",
    "IkConfig",
    "IkMode",
    "Integrator",
    "InverseKinematics",
    "JointParameters",
    "JointParametersList",
    "JointType",
    "KThetaReading",
    "LayoutAnalysis",
    "Pose",
    "PoseReference",
    "QuinticLaw",
    "Scenario",
    "Simulator",
    "State",
    "Thruster",
    "ThrusterBank",
    "ThrusterHealth",
    "ThrusterLayout",
    "Transform",
    "UrdfArm",
    "WaypointTrajectory",
    "allocation_matrix",
    "analyse_layout",
    "bluerov2_heavy_thrusters",
    "body_bias",
    "body_twists",
    "case_study_trajectory",
    "coriolis_matrix",
    "cycle_log_schema",
    "damping_wrench",
    "dh_transform",
    "dump_scenario",
    "end_effector_twist",
    "force_cross",
    "forward_dynamics",
    "forward_kinematics",
    "import_urdf",
    "integrator_from_string",
    "inverse_dynamics",
    "jacobian",
    "jacobian_world",
    "kinetic_energy",
    "load_scenario",
    "load_scenario_file",
    "load_scenario_string",
    "make_dry",
    "mass_matrix",
    "motion_cross",
    "nps_auv2_body",
    "nps_auv2_chain_parameters",
    "paper_case_study",
    "paper_controller_config",
    "paper_parameters",
    "parameters_by_name",
    "quat_conjugate",
    "quat_derivative",
    "quat_error",
    "quat_exp",
    "quat_from_axis_angle",
    "quat_multiply",
    "quat_to_rotation",
    "quintic",
    "regressor",
    "regressor_times",
    "regressor_transpose_times",
    "relative_twist",
    "restoring_wrench",
    "rigid_body_mass_matrix",
    "rotation_to_quat",
    "same_case_study",
    "scenario_to_yaml",
    "shift_inertia",
    "skew",
    "smart3s_link_body",
    "thruster_layout",
    "transport_inertia",
    "transport_twist",
    "transport_wrench",
    "true_restoring_parameters",
    "twist_transport_matrix",
    "unskew",
    "validate_state",
    "wrench_transport",
]

class Transform:
    """
    Rigid transform of frame b in frame a: R (b -> a) (3, 3), origin r of b in a (3,) [m]. Plain data: values are checked where a model is built.
    """
    def __copy__(self) -> Transform: ...
    def __deepcopy__(self, memo: dict) -> Transform: ...
    def __init__(
        self,
        R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
    ) -> None:
        """
        Transform from R (3, 3) and r (3,) [m]; None: identity rotation, zero offset.
        """
    def __mul__(self, other: Transform) -> Transform:
        """
        Composition self * other: frame c (other's child) in frame a.
        """
    def __repr__(self) -> str: ...
    def copy(self) -> Transform:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    def inverse(self) -> Transform:
        """
        Inverse transform (frame a in frame b).
        """
    def matrix(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        4x4 homogeneous matrix [[R, r], [0, 1]].
        """
    @property
    def R(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Orientation of frame b in frame a (3, 3). A read-only copy.
        """
    @R.setter
    def R(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def r(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Origin of frame b in frame a (3,) [m]. A read-only copy.
        """
    @r.setter
    def r(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class DivergenceError(RuntimeError):
    """
    A simulation met a non-finite value (the integrator diverged, or a command was non-finite) and stopped there; nothing non-finite was handed back.

    Attributes
    ----------
    step : int
        the step (Simulator) or control period (ClosedLoop) of the call that met it, counted from 1
    time : float
        the time of the non-finite value [s] (the end of the step for the state)
    quantity : str
        the first non-finite value, e.g. 'nu0[0]' (the inputs or commands h0, tau first, then the state's velocities nu0, qdot and poses p0_W, Q0, q)
    value : float
        its value (nan, inf or -inf)
    rows : dict of arrays or None
        what the run logged before it (all finite; None for a single step); the simulator keeps the last finite state.
    """

    step: int | None
    time: float | None
    quantity: str | None
    value: float | None
    rows: dict[str, numpy.ndarray] | None

class Environment:
    """
    The water: density rho [kg/m^3] (0 = dry), gravity g [m/s^2] and a constant current current_W (3,) [m/s] (inertial, Sec. 2).
    """
    def __copy__(self) -> Environment: ...
    def __deepcopy__(self, memo: dict) -> Environment: ...
    def __init__(
        self,
        *,
        rho: typing.SupportsFloat | typing.SupportsIndex = 1000.0,
        g: typing.SupportsFloat | typing.SupportsIndex = 9.81,
        current_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
    ) -> None:
        """
        Environment (current_W None: no current).
        """
    def copy(self) -> Environment:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def current_W(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Current velocity v_c in the inertial frame (3,) [m/s]. A read-only copy.
        """
    @current_W.setter
    def current_W(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def g(self) -> float:
        """
        Gravitational acceleration [m/s^2].
        """
    @g.setter
    def g(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def rho(self) -> float:
        """
        Fluid density [kg/m^3]; 0 gives the dry system.
        """
    @rho.setter
    def rho(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class Damping:
    """
    Damping of one body at the point r_D: D_lin (6, 6), diagonal quadratic D_quad (6,), isotropic drag_norm [N s^2/m^2] (Eq. (3)).
    """
    def __copy__(self) -> Damping: ...
    def __deepcopy__(self, memo: dict) -> Damping: ...
    def __init__(
        self,
        *,
        D_lin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        D_quad: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        drag_norm: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        r_D: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
    ) -> None:
        """
        Damping (None entries: zero).
        """
    def copy(self) -> Damping:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def D_lin(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Linear damping (6, 6) [N s/m, N m s]. A read-only copy.
        """
    @D_lin.setter
    def D_lin(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def D_quad(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Diagonal quadratic damping (6,) [N s^2/m^2, N m s^2]. A read-only copy.
        """
    @D_quad.setter
    def D_quad(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def drag_norm(self) -> float:
        """
        Isotropic quadratic drag on the speed of r_D [N s^2/m^2].
        """
    @drag_norm.setter
    def drag_norm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def r_D(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Damping reference point, body frame (3,) [m]. A read-only copy.
        """
    @r_D.setter
    def r_D(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class BodyParameters:
    """
    Parameters of one body of Eq. (3) in its frame: mass [kg], r_G (3,) [m], I_G (3, 3) about the CoG [kg m^2], volume [m^3], r_B (3,) [m], added mass M_A (6, 6), damping.
    """
    def __copy__(self) -> BodyParameters: ...
    def __deepcopy__(self, memo: dict) -> BodyParameters: ...
    def __init__(
        self,
        *,
        name: str = "body",
        mass: typing.SupportsFloat | typing.SupportsIndex = 1.0,
        r_G: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        I_G: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        volume: typing.SupportsFloat | typing.SupportsIndex = 0.001,
        r_B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        M_A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        damping: Damping | None = None,
    ) -> None:
        """
        Body parameters (None entries: the C++ defaults, zero vectors, I_G = I, M_A = 0).
        """
    def copy(self) -> BodyParameters:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    def validate(self, prefix: str) -> None:
        """
        Raise ValueError naming prefix.field for any bad entry (called by ChainModel).
        """
    @property
    def I_G(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Inertia about the CoG, body axes (3, 3) [kg m^2], SPD. A read-only copy.
        """
    @I_G.setter
    def I_G(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def M_A(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Added mass about the body origin (6, 6), symmetric PSD. A read-only copy.
        """
    @M_A.setter
    def M_A(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def damping(self) -> Damping:
        """
        Damping coefficients (a live view: writes through it change this object).
        """
    @damping.setter
    def damping(self, arg1: Damping) -> None: ...
    @property
    def mass(self) -> float:
        """
        Mass [kg], > 0.
        """
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def name(self) -> str:
        """
        Body name.
        """
    @name.setter
    def name(self, arg0: str) -> None: ...
    @property
    def r_B(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Centre of buoyancy, body frame (3,) [m]. A read-only copy.
        """
    @r_B.setter
    def r_B(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def r_G(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Centre of gravity, body frame (3,) [m]. A read-only copy.
        """
    @r_G.setter
    def r_G(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def volume(self) -> float:
        """
        Displaced volume [m^3], >= 0 (0: a dry body, no buoyancy).
        """
    @volume.setter
    def volume(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class BodyModel:
    """
    A validated body of a ChainModel (read-only view: arrays are copies).
    """
    def bias(
        self,
        nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        R_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        current_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Bias wrench b(nu, R) of Eq. (3) (everything but M nu_dot) (6,) [N, N m]; nu (6,), R_W (3, 3), current_W (3,) [m/s].
        """
    def kinetic_energy(
        self,
        nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        R_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        current_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> float:
        """
        Kinetic energy 1/2 nu^T M_RB nu + 1/2 nu_r^T M_A nu_r [J].
        """
    def restoring_parameters(
        self,
    ) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[9, 1]"]:
        """
        True 9 parameters of the regressor of Eq. (14) with no current: [W r_G - B r_B; (B - W) z; 0] (9,).
        """
    @property
    def M(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        M_RB + M_A (6, 6): the inertia M_i of Eq. (3). A copy.
        """
    @property
    def M_RB(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        Rigid-body inertia about the origin (6, 6). A copy.
        """
    @property
    def buoyancy(self) -> float:
        """
        Buoyancy B = rho V g [N].
        """
    @property
    def params(self) -> BodyParameters:
        """
        Its parameters. A copy.
        """
    @property
    def weight(self) -> float:
        """
        Weight W = m g [N].
        """

class JointType:
    """
    Joint kind: Revolute adds q to the DH angle theta, Prismatic to d.

    Members:

      Revolute

      Prismatic
    """

    Prismatic: typing.ClassVar[JointType]
    Revolute: typing.ClassVar[JointType]
    __members__: typing.ClassVar[dict[str, JointType]]
    @typing.overload
    def __eq__(self, other: JointType) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: JointType) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class JointParameters:
    """
    One standard-DH joint, A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha) (revolute; prismatic adds q to d): a [m], alpha [rad], d [m], theta [rad], viscous friction >= 0.
    """
    def __copy__(self) -> JointParameters: ...
    def __deepcopy__(self, memo: dict) -> JointParameters: ...
    def __init__(
        self,
        *,
        type: JointType | str = ...,
        a: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        alpha: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        d: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        theta: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        friction: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    ) -> None:
        """
        Joint parameters; type a JointType or 'revolute' / 'prismatic'.
        """
    def copy(self) -> JointParameters:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def a(self) -> float:
        """
        Link length [m].
        """
    @a.setter
    def a(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def alpha(self) -> float:
        """
        Link twist [rad].
        """
    @alpha.setter
    def alpha(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def d(self) -> float:
        """
        Link offset [m] (prismatic: added to q).
        """
    @d.setter
    def d(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def friction(self) -> float:
        """
        Viscous joint friction [N m s/rad or N s/m], >= 0 (Eq. (5)).
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def theta(self) -> float:
        """
        Joint angle offset [rad] (revolute: added to q).
        """
    @theta.setter
    def theta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def type(self) -> JointType:
        """
        JointType (assign a JointType or 'revolute' / 'prismatic').
        """
    @type.setter
    def type(self, arg1: JointType | str) -> None: ...

class JointParametersList:
    """
    A live view of a list of JointParameters inside its owner: view[i] is a live view of the element, writes through it change the owner; view[i] = value copies value into the owner; len, iteration, slices (lists of items) and == with a sequence as a list. The length changes only by assigning a whole list to the attribute; copy() gives a list of independent copies.
    """

    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: typing.Any) -> typing.Any: ...
    @typing.overload
    def __getitem__(self, i: typing.SupportsInt | typing.SupportsIndex) -> JointParameters: ...
    @typing.overload
    def __getitem__(self, s: slice) -> list[JointParameters]: ...
    def __iter__(self) -> collections.abc.Iterator[JointParameters]: ...
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...
    def __setitem__(
        self, i: typing.SupportsInt | typing.SupportsIndex, value: JointParameters
    ) -> None: ...
    def copy(self) -> list[JointParameters]:
        """
        A list of independent copies of the elements.
        """

class BodyParametersList:
    """
    A live view of a list of BodyParameters inside its owner: view[i] is a live view of the element, writes through it change the owner; view[i] = value copies value into the owner; len, iteration, slices (lists of items) and == with a sequence as a list. The length changes only by assigning a whole list to the attribute; copy() gives a list of independent copies.
    """

    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: typing.Any) -> typing.Any: ...
    @typing.overload
    def __getitem__(self, i: typing.SupportsInt | typing.SupportsIndex) -> BodyParameters: ...
    @typing.overload
    def __getitem__(self, s: slice) -> list[BodyParameters]: ...
    def __iter__(self) -> collections.abc.Iterator[BodyParameters]: ...
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...
    def __setitem__(
        self, i: typing.SupportsInt | typing.SupportsIndex, value: BodyParameters
    ) -> None: ...
    def copy(self) -> list[BodyParameters]:
        """
        A list of independent copies of the elements.
        """

class ChainParameters:
    """
    Everything that defines a UVMS (Sec. 2), as plain data: vehicle (body 0), mount (DH frame 0 in the vehicle frame), joints and links (1..n), tool (frame n+1 in frame n), environment, name.
    """
    def __copy__(self) -> ChainParameters: ...
    def __deepcopy__(self, memo: dict) -> ChainParameters: ...
    def __init__(
        self,
        *,
        name: str = "uvms",
        environment: Environment | None = None,
        vehicle: BodyParameters | None = None,
        mount: Transform | None = None,
        joints: collections.abc.Sequence[JointParameters] | None = None,
        links: collections.abc.Sequence[BodyParameters] | None = None,
        tool: Transform | None = None,
    ) -> None:
        """
        Chain parameters (None entries: the C++ defaults).
        """
    def copy(self) -> ChainParameters:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def environment(self) -> Environment:
        """
        The water (a live view: writes through it change this object).
        """
    @environment.setter
    def environment(self, arg1: Environment) -> None: ...
    @property
    def joints(self) -> JointParametersList:
        """
        Joints 1..n: a live JointParametersList (p.joints[0].a = 0.2 changes p); assign a whole list to change their number.
        """
    @joints.setter
    def joints(self, arg1: collections.abc.Sequence[JointParameters]) -> None: ...
    @property
    def links(self) -> BodyParametersList:
        """
        Link bodies 1..n, each in its DH frame: a live BodyParametersList (p.links[0].mass = 2 changes p); assign a whole list to change their number.
        """
    @links.setter
    def links(self, arg1: collections.abc.Sequence[BodyParameters]) -> None: ...
    @property
    def mount(self) -> Transform:
        """
        Arm base (DH frame 0) in the vehicle frame (a live view).
        """
    @mount.setter
    def mount(self, arg1: Transform) -> None: ...
    @property
    def name(self) -> str:
        """
        Model name.
        """
    @name.setter
    def name(self, arg0: str) -> None: ...
    @property
    def tool(self) -> Transform:
        """
        End-effector frame n+1 in frame n (a live view).
        """
    @tool.setter
    def tool(self, arg1: Transform) -> None: ...
    @property
    def vehicle(self) -> BodyParameters:
        """
        Body 0 (a live view: writes through it change this object).
        """
    @vehicle.setter
    def vehicle(self, arg1: BodyParameters) -> None: ...

class ChainModel:
    """
    The validated, immutable UVMS model of Sec. 2 (vehicle + n links).
    """
    def __init__(self, params: ChainParameters) -> None:
        """
        Validate and build; ValueError naming the offending field.
        """
    def body(self, i: typing.SupportsInt | typing.SupportsIndex) -> BodyModel:
        """
        Body i = 0..n (0: vehicle), a read-only view (M, M_RB, weight, buoyancy, ...).
        """
    def joint(self, i: typing.SupportsInt | typing.SupportsIndex) -> JointParameters:
        """
        Parameters of joint i = 1..n. A copy.
        """
    def joint_axis(
        self, i: typing.SupportsInt | typing.SupportsIndex
    ) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Motion axis z_{i-1}^i of joint i = 1..n in frame i as the 6-vector of Eq. (2): [z x p; z] revolute, [z; 0] prismatic (6,).
        """
    def joint_transform(
        self,
        i: typing.SupportsInt | typing.SupportsIndex,
        q_i: typing.SupportsFloat | typing.SupportsIndex,
    ) -> Transform:
        """
        Transform of frame i in frame i-1 at joint value q_i (mount included for i = 1).
        """
    @property
    def environment(self) -> Environment:
        """
        The water. A copy.
        """
    @property
    def n_bodies(self) -> int:
        """
        Number of bodies n + 1.
        """
    @property
    def n_links(self) -> int:
        """
        Number of links (joints) n.
        """
    @property
    def nv(self) -> int:
        """
        Dimension 6 + n of zeta, Eq. (6).
        """
    @property
    def parameters(self) -> ChainParameters:
        """
        The parameters it was built from. A copy.
        """

class State:
    """
    State of the floating-base chain (Sec. 2): p0_W (3,) [m], Q0 = [eta, eps] (4,), nu0 = [v; w] (6,) body frame, q (n,), qdot (n,). Plain data: arrays are copies, shapes checked on assignment, values by validate_state().
    """
    def __copy__(self) -> State: ...
    def __deepcopy__(self, memo: dict[int, typing.Any]) -> State: ...
    def __init__(
        self,
        n: typing.SupportsInt | typing.SupportsIndex | None = None,
        *,
        p0_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        Q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        nu0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        qdot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
    ) -> None:
        """
        State(n) is the rest state with n joints (origin, identity attitude); keywords set entries, missing ones are zero (Q0 identity) and sized like n, q or qdot.
        """
    def __repr__(self) -> str: ...
    def copy(self) -> State:
        """
        A copy.
        """
    @property
    def Q0(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Vehicle attitude, unit quaternion [eta, eps] scalar first (4,). A read-only copy.
        """
    @Q0.setter
    def Q0(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def nu0(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Vehicle body twist nu_0^0 = [v; w] (6,) [m/s, rad/s], Eq. (6). A read-only copy.
        """
    @nu0.setter
    def nu0(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def p0_W(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Vehicle position, inertial frame (3,) [m]. A read-only copy.
        """
    @p0_W.setter
    def p0_W(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Joint positions (n,) [rad or m]. A read-only copy.
        """
    @q.setter
    def q(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def qdot(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Joint velocities (n,) [rad/s or m/s]. A read-only copy.
        """
    @qdot.setter
    def qdot(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class Integrator:
    """
    Fixed-step integration scheme.

    Members:

      RK4 : Classical 4th-order Runge-Kutta (default), 'rk4'.

      SemiImplicitEuler : Semi-implicit Euler (1st order), 'semi_implicit_euler'.
    """

    RK4: typing.ClassVar[Integrator]
    SemiImplicitEuler: typing.ClassVar[Integrator]
    __members__: typing.ClassVar[dict[str, Integrator]]
    @typing.overload
    def __eq__(self, other: Integrator) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: Integrator) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class FaultConfig:
    """
    Faults injected into a ClosedLoop (sim/faults.hpp): sensor noise and delay, actuator limits, a lost vehicle direction or joint, a payload, a current step, a buoyancy error. All off by default; a timed fault is active iff its time is finite (inf = never). Plain data: ClosedLoop validates it. Array attributes are read-only copies: assign a whole array (cs.faults.current_step_W = [0.2, 0, 0]); cs.faults is a live view.
    """

    kNever: typing.ClassVar[float]
    def __copy__(self) -> FaultConfig: ...
    def __deepcopy__(self, memo: dict) -> FaultConfig: ...
    def __init__(self) -> None: ...
    def any(self) -> bool:
        """
        True if any fault is set.
        """
    def copy(self) -> FaultConfig:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    def validate(self, n: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Raise ValueError naming faults.<field> and the value for a bad configuration.
        """
    @property
    def buoyancy_error(self) -> float:
        """
        Relative error of the plant vehicle's volume (the plant's is (1 + e) x nominal).
        """
    @buoyancy_error.setter
    def buoyancy_error(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def buoyancy_error_time(self) -> float:
        """
        Time the buoyancy error appears [s] (0: from the start).
        """
    @buoyancy_error_time.setter
    def buoyancy_error_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def current_step_W(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The new current, inertial (3,) [m/s].
        """
    @current_step_W.setter
    def current_step_W(
        self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> None: ...
    @property
    def current_step_time(self) -> float:
        """
        Time of the current step [s].
        """
    @current_step_time.setter
    def current_step_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def delay_periods(self) -> int:
        """
        Measurement delay [control periods], >= 0.
        """
    @delay_periods.setter
    def delay_periods(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def h0_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Actuator limits |h0| (6,) [N, N m]; inf = none.
        """
    @h0_max.setter
    def h0_max(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def lost_joint(self) -> int:
        """
        Joint 1..n whose torque is lost.
        """
    @lost_joint.setter
    def lost_joint(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def lost_joint_time(self) -> float:
        """
        From then on its torque is 0 [s].
        """
    @lost_joint_time.setter
    def lost_joint_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def lost_vehicle_direction(self) -> int:
        """
        Index 0..5 of the h0 entry lost ([force; moment]).
        """
    @lost_vehicle_direction.setter
    def lost_vehicle_direction(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def lost_vehicle_direction_time(self) -> float:
        """
        From then on that entry of h0 is 0 [s].
        """
    @lost_vehicle_direction_time.setter
    def lost_vehicle_direction_time(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def noise_attitude(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Std dev of a small rotation about the body axes (3,) [rad].
        """
    @noise_attitude.setter
    def noise_attitude(
        self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> None: ...
    @property
    def noise_nu0(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Std dev of the vehicle twist (6,) [m/s, rad/s].
        """
    @noise_nu0.setter
    def noise_nu0(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def noise_p0_W(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Std dev of the vehicle position (3,) [m].
        """
    @noise_p0_W.setter
    def noise_p0_W(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def noise_q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Std dev of q (n,) or empty [rad].
        """
    @noise_q.setter
    def noise_q(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def noise_qdot(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Std dev of qdot (n,) or empty [rad/s].
        """
    @noise_qdot.setter
    def noise_qdot(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def payload_mass(self) -> float:
        """
        Payload mass at the end effector [kg].
        """
    @payload_mass.setter
    def payload_mass(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def payload_time(self) -> float:
        """
        Time the payload is picked up [s].
        """
    @payload_time.setter
    def payload_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def payload_volume(self) -> float:
        """
        Payload displaced volume [m^3].
        """
    @payload_volume.setter
    def payload_volume(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def seed(self) -> int:
        """
        Seed of the noise (mt19937_64 + Box-Muller).
        """
    @seed.setter
    def seed(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def tau_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Actuator limits |tau| (n,) or empty [N m].
        """
    @tau_max.setter
    def tau_max(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class Simulator:
    """
    Fixed-step UVMS plant simulator (paper Sec. 2 dynamics, Eq. (3) per body) with inputs h0 (6,) [N, N m] on the vehicle and tau (n,) on the joints.
    """
    def __init__(
        self,
        model: ChainModel,
        dt: typing.SupportsFloat | typing.SupportsIndex = 0.001,
        integrator: Integrator | str = "rk4",
    ) -> None:
        """
        Simulator with its own copy of model, step dt in (0, 1] [s] and integrator (Integrator or 'rk4' / 'semi_implicit_euler'); starts at rest at the origin.
        """
    def kinetic_energy(self) -> float:
        """
        Kinetic energy of the bodies and their added fluid in the current state [J].
        """
    def run(
        self,
        n_steps: typing.SupportsInt | typing.SupportsIndex,
        h0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> dict[str, numpy.typing.NDArray[numpy.float64]]:
        """
        Run n_steps with constant inputs, in C++ without the GIL.

        Parameters
        ----------
        n_steps : int >= 0
        h0 : (6,) vehicle generalized force, body frame [N, N m]
        tau : (n,) joint torques [N m or N]

        Returns
        -------
        dict of NumPy arrays (copies), one row per sample (the initial state, then one per step): t (N+1,) [s], p0_W (N+1, 3), Q0 (N+1, 4), nu0 (N+1, 6), q (N+1, n), qdot (N+1, n).

        Raises
        ------
        DivergenceError at the first step whose new state holds a non-finite value: its rows are the samples before that step (all finite), and the Simulator keeps the last finite state and its time.

        The GIL is released during the loop; do not use this Simulator from another thread meanwhile.
        """
    def run_inputs(
        self,
        h0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> dict[str, numpy.typing.NDArray[numpy.float64]]:
        """
        Run N steps with per-step inputs, in C++ without the GIL.

        Parameters
        ----------
        h0 : (N, 6) vehicle generalized force per step, body frame [N, N m]
        tau : (N, n) joint torques per step [N m or N]

        Returns
        -------
        dict of NumPy arrays (copies), one row per sample (the initial state, then one per step): t (N+1,) [s], p0_W (N+1, 3), Q0 (N+1, 4), nu0 (N+1, 6), q (N+1, n), qdot (N+1, n).

        Raises
        ------
        DivergenceError at the first step whose new state holds a non-finite value: its rows are the samples before that step (all finite), and the Simulator keeps the last finite state and its time.

        The GIL is released during the loop; do not use this Simulator from another thread meanwhile.
        """
    def set_dt(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Set the step dt in (0, 1] [s].
        """
    def set_state(self, state: State) -> None:
        """
        Replace the state (validated like validate_state(); Q0 renormalised).
        """
    def set_time(self, t: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Set the simulated time [s].
        """
    def speed_ratio(self) -> dict[str, float | int]:
        """
        How close the current state is to stable_speed_limits(): {ratio, body, axis, speed, limit} of the body axis with the largest |nu_rel| / limit (ratio < 1: every body slower than the step is stable for).
        """
    def stable_speed_limits(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The largest speed of each body axis for which a step of dt is stable against the body's own damping, (n+1, 6): row i body i (0 the vehicle), columns the axes of its twist relative to the water [m/s, rad/s]. Per axis k, s_max = (c m_k / dt - d_k) / (2 q_k), with m_k the diagonal of M_RB + M_A, d_k of D_lin, q_k = D_quad,k (+ drag_norm on the linear axes) and c the real-axis stability bound of the scheme (2.785 for RK4, 2 for semi-implicit Euler); inf without quadratic damping.
        """
    def step(
        self,
        h0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> None:
        """
        One step of dt with h0 (6,) [N, N m] (vehicle body frame) and tau (n,) [N m or N] held over the step. Raises DivergenceError (step 1, rows None) if the new state would hold a non-finite value: the state and time then stay those before the step.
        """
    @property
    def dt(self) -> float:
        """
        Integration step [s].
        """
    @property
    def integrator(self) -> Integrator:
        """
        Integration scheme.
        """
    @property
    def model(self) -> ChainModel:
        """
        The (immutable) model simulated.
        """
    @property
    def state(self) -> State:
        """
        The current state. A copy.
        """
    @property
    def time(self) -> float:
        """
        Simulated time [s].
        """

class BodyGains:
    """
    Gains of one body's controller, Eqs. (13), (16).
    """
    def __copy__(self) -> BodyGains: ...
    def __deepcopy__(self, memo: dict) -> BodyGains: ...
    def __init__(self) -> None: ...
    def copy(self) -> BodyGains:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def K_theta(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        K_theta,i of Eq. (16) (the law uses its inverse).
        """
    @K_theta.setter
    def K_theta(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def K_v(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        K_v,i of Eq. (13), (6, 6), SPD.
        """
    @K_v.setter
    def K_v(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def adapt(self) -> bool:
        """
        Integrate the update law (16) for this body.
        """
    @adapt.setter
    def adapt(self, arg1: bool) -> None: ...
    @property
    def theta_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Upper projection bounds of theta_hat (9,).
        """
    @theta_max.setter
    def theta_max(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def theta_min(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Lower projection bounds of theta_hat (9,).
        """
    @theta_min.setter
    def theta_min(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class BodyGainsList:
    """
    A live view of a list of BodyGains inside its owner: view[i] is a live view of the element, writes through it change the owner; view[i] = value copies value into the owner; len, iteration, slices (lists of items) and == with a sequence as a list. The length changes only by assigning a whole list to the attribute; copy() gives a list of independent copies.
    """

    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: typing.Any) -> typing.Any: ...
    @typing.overload
    def __getitem__(self, i: typing.SupportsInt | typing.SupportsIndex) -> BodyGains: ...
    @typing.overload
    def __getitem__(self, s: slice) -> list[BodyGains]: ...
    def __iter__(self) -> collections.abc.Iterator[BodyGains]: ...
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...
    def __setitem__(
        self, i: typing.SupportsInt | typing.SupportsIndex, value: BodyGains
    ) -> None: ...
    def copy(self) -> list[BodyGains]:
        """
        A list of independent copies of the elements.
        """

class ArrayList:
    """
    A live view of a list of arrays inside its owner: view[i] is a read-only copy (assign view[i] = a to change it); view[i] = value copies value into the owner; len, iteration, slices (lists of items) and == with a sequence as a list. The length changes only by assigning a whole list to the attribute; copy() gives a list of independent copies.
    """

    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: typing.Any) -> typing.Any: ...
    @typing.overload
    def __getitem__(
        self, i: typing.SupportsInt | typing.SupportsIndex
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def __getitem__(self, s: slice) -> list[numpy.typing.NDArray[numpy.float64]]: ...
    def __iter__(self) -> collections.abc.Iterator[numpy.typing.NDArray[numpy.float64]]: ...
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...
    def __setitem__(
        self,
        i: typing.SupportsInt | typing.SupportsIndex,
        value: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> None: ...
    def copy(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[9, 1]"]]:
        """
        A list of independent copies of the elements.
        """

class ControllerConfig:
    """
    Configuration of the adaptive controller, Eqs. (10)-(18).
    """
    def __copy__(self) -> ControllerConfig: ...
    def __deepcopy__(self, memo: dict) -> ControllerConfig: ...
    def __init__(self) -> None: ...
    def copy(self) -> ControllerConfig:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    def validate(self, n: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Raise ValueError naming the field if the configuration does not fit n links.
        """
    @property
    def adaptation_scale_when_saturated(self) -> float:
        """
        While saturated, integrate Eq. (16) over this fraction of dt, in [0, 1] (1 = unchanged, 0 = freeze).
        """
    @adaptation_scale_when_saturated.setter
    def adaptation_scale_when_saturated(
        self, arg1: typing.SupportsFloat | typing.SupportsIndex
    ) -> None: ...
    @property
    def bodies(self) -> BodyGainsList:
        """
        BodyGains of bodies 0..n: a live BodyGainsList (cfg.bodies[0].adapt = False changes cfg).
        """
    @bodies.setter
    def bodies(self, arg1: collections.abc.Sequence[BodyGains]) -> None: ...
    @property
    def feedforward(self) -> bool:
        """
        Add the nominal model's inertial, Coriolis and damping terms of Y' (Eq. (13)).
        """
    @feedforward.setter
    def feedforward(self, arg1: bool) -> None: ...
    @property
    def freeze_adaptation_when_saturated(self) -> bool:
        """
        Hold theta_hat while saturated.
        """
    @freeze_adaptation_when_saturated.setter
    def freeze_adaptation_when_saturated(self, arg1: bool) -> None: ...
    @property
    def h0_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Saturation |h0| (6,) [N, N m]; inf = none.
        """
    @h0_max.setter
    def h0_max(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def lambda_(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        lambda_i of Eq. (10), (n,) [1/s].
        """
    @lambda_.setter
    def lambda_(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def lambda_o0(self) -> float:
        """
        lambda_o,0 of Eq. (10) [1/s].
        """
    @lambda_o0.setter
    def lambda_o0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def lambda_p0(self) -> float:
        """
        lambda_p,0 of Eq. (10) [1/s].
        """
    @lambda_p0.setter
    def lambda_p0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def tau_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Saturation |tau| (n,) [N m]; inf = none.
        """
    @tau_max.setter
    def tau_max(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def theta_hat0(self) -> ArrayList:
        """
        Initial estimates, n+1 arrays (9,): a live ArrayList (cfg.theta_hat0[0] = a changes cfg).
        """
    @theta_hat0.setter
    def theta_hat0(
        self,
        arg1: collections.abc.Sequence[
            typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[9, 1]"]
        ],
    ) -> None: ...

class Desired:
    """
    Desired vehicle and joint motion (IK output).
    """
    def __copy__(self) -> Desired: ...
    def __deepcopy__(self, memo: dict) -> Desired: ...
    @typing.overload
    def __init__(self) -> None: ...
    @typing.overload
    def __init__(self, n: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Desired motion at rest for n joints, n in [0, 9999].
        """
    def copy(self) -> Desired:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def Q0(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Q_d,0 = [eta, eps] (4,).
        """
    @Q0.setter
    def Q0(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def nu0(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        nu_d,0 in the desired vehicle frame (6,).
        """
    @nu0.setter
    def nu0(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def nu0_dot(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Its derivative (6,).
        """
    @nu0_dot.setter
    def nu0_dot(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def p0_W(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        p_d,0 (3,) [m], inertial.
        """
    @p0_W.setter
    def p0_W(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        q_d (n,).
        """
    @q.setter
    def q(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def qddot(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        qddot_d (n,).
        """
    @qddot.setter
    def qddot(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def qdot(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        qdot_d (n,).
        """
    @qdot.setter
    def qdot(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class AdaptiveController:
    """
    The modular adaptive controller of Sec. 3, Eqs. (10)-(18).
    """
    def __init__(self, model: ChainModel, config: ControllerConfig) -> None: ...
    def adapt(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        The update law (16) over dt with the last compute()'s s and R.
        """
    def body_rotation(
        self, i: typing.SupportsInt | typing.SupportsIndex
    ) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        R_i of body i at the last compute() (3, 3).
        """
    def compute(self, x: State, d: Desired) -> None:
        """
        Eqs. (10)-(15), (17), (18) without updating theta_hat.
        """
    def set_theta_hat(
        self, theta_hat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]
    ) -> None:
        """
        Replace the estimates, (n+1, 9).
        """
    def step(
        self, x: State, d: Desired, dt: typing.SupportsFloat | typing.SupportsIndex
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        compute() then adapt(dt); returns (h0 (6,), tau (n,)), Eqs. (17)-(18).
        """
    @property
    def e0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Vehicle error e_0 of Eq. (11) (6,).
        """
    @property
    def h0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Vehicle generalized force, Eq. (18), saturated (6,).
        """
    @property
    def h0_unsaturated(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        h0 before saturation (6,).
        """
    @property
    def h_c(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]]:
        """
        h_c,i of Eq. (15).
        """
    @property
    def h_r(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]]:
        """
        h_r,i of Eq. (13).
        """
    @property
    def nu_ref(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]]:
        """
        Reference twists nu_ref,i of Eq. (10) (the paper's nu_r), n+1 arrays (6,).
        """
    @property
    def nu_ref_dot(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]]:
        """
        Their analytic derivatives (feed-forward only), n+1 arrays (6,).
        """
    @property
    def s(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]]:
        """
        s_i of Eq. (12), n+1 (6,).
        """
    @property
    def saturated(self) -> bool:
        """
        Whether the last compute() clipped an output.
        """
    @property
    def tau(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Joint torques, Eq. (17), saturated (n,).
        """
    @property
    def tau_unsaturated(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        tau before saturation (n,).
        """
    @property
    def theta_hat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        theta_hat of every body, (n+1, 9), Eq. (16). A copy.
        """

class QuinticLaw:
    """
    s, s_dot, s_ddot of the quintic time law.
    """
    @property
    def s(self) -> float: ...
    @property
    def s_ddot(self) -> float: ...
    @property
    def s_dot(self) -> float: ...

class Pose:
    """
    A pose in the inertial frame: p (3,), Q = [eta, eps] (4,).
    """
    def __copy__(self) -> Pose: ...
    def __deepcopy__(self, memo: dict) -> Pose: ...
    @typing.overload
    def __init__(self) -> None: ...
    @typing.overload
    def __init__(
        self,
        p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"],
        Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"],
    ) -> None: ...
    def copy(self) -> Pose:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def Q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Attitude [eta, eps] (4,).
        """
    @Q.setter
    def Q(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def p(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Position (3,) [m].
        """
    @p.setter
    def p(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class PoseReference:
    """
    End-effector reference (inertial frame).
    """
    def __copy__(self) -> PoseReference: ...
    def __deepcopy__(self, memo: dict) -> PoseReference: ...
    def __init__(self) -> None: ...
    def copy(self) -> PoseReference:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def Q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Q_d,e (4,).
        """
    @Q.setter
    def Q(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def a(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        pddot_d,e (3,) [m/s^2].
        """
    @a.setter
    def a(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def omega(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        omega_d,e (3,) [rad/s].
        """
    @omega.setter
    def omega(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def omega_dot(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        omegadot_d,e (3,) [rad/s^2].
        """
    @omega_dot.setter
    def omega_dot(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def p(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        p_d,e (3,) [m].
        """
    @p.setter
    def p(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def v(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        pdot_d,e (3,) [m/s].
        """
    @v.setter
    def v(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...

class UrdfArm:
    """
    An arm imported from a URDF file (import_urdf): the ChainParameters pieces in standard DH and what the import found. Read-only; attributes are copies.
    """
    def __str__(self) -> str: ...
    def attach(
        self, params: ChainParameters, base_in_vehicle_flu: Transform = ..., fold_base: bool = True
    ) -> ChainParameters:
        """
        A copy of params with this arm: mount (see mount()), joints, links and tool; with fold_base the base load is added to the vehicle.
        """
    def mount(self, base_in_vehicle_flu: Transform = ...) -> Transform:
        """
        The engine's mount (DH frame 0 in the NED-style vehicle frame) for base_link at base_in_vehicle_flu in the vehicle's FLU frame: Rx(pi) * base_in_vehicle_flu * base_dh0.
        """
    def report(self) -> str:
        """
        The import summary: DH table, base and tool transforms, dry and ignored links.
        """
    @property
    def base_dh0(self) -> Transform:
        """
        DH frame 0 in base_link's frame (FLU).
        """
    @property
    def base_load(self) -> BodyParameters:
        """
        The links rigid with base_link as one body in base_link's frame (mass 0: none).
        """
    @property
    def dry_links(self) -> list[str]:
        """
        Links used without hydrodynamics (dry).
        """
    @property
    def folded_beyond_tip(self) -> list[str]:
        """
        Links below the tip folded into body n (beyond_tip='fold').
        """
    @property
    def ignored_links(self) -> list[str]:
        """
        Links off the chain (branches, and below the tip unless folded).
        """
    @property
    def joint_names(self) -> list[str]:
        """
        URDF names of joints 1..n.
        """
    @property
    def joints(self) -> list[JointParameters]:
        """
        Standard-DH joints 1..n (friction from <dynamics damping>).
        """
    @property
    def link_groups(self) -> list[list[str]]:
        """
        URDF links of the base ([0]) and of each body 1..n.
        """
    @property
    def links(self) -> list[BodyParameters]:
        """
        Bodies 1..n, each in its DH frame (fixed joints folded, hydrodynamics attached).
        """
    @property
    def source(self) -> str:
        """
        The URDF file.
        """
    @property
    def tool(self) -> Transform:
        """
        tip_link's frame in DH frame n.
        """

class WaypointTrajectory:
    """
    Pose waypoints joined with the quintic law, then held.
    """
    @staticmethod
    def line(
        start: Pose,
        displacement: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        n_travels: typing.SupportsInt | typing.SupportsIndex,
        travel_time: typing.SupportsFloat | typing.SupportsIndex,
    ) -> WaypointTrajectory:
        """
        The paper's task: a line travelled n_travels times, alternating direction.
        """
    def __init__(
        self,
        waypoints: collections.abc.Sequence[Pose],
        durations: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    ) -> None: ...
    def evaluate(self, t: typing.SupportsFloat | typing.SupportsIndex) -> PoseReference:
        """
        The reference at time t [s].
        """
    @property
    def duration(self) -> float:
        """
        [s]
        """
    @property
    def waypoints(self) -> list[Pose]:
        """
        A copy.
        """

class IkMode:
    """
    Which Jacobian the inverse kinematics inverts.

    Members:

      ArmOnly

      WholeSystem
    """

    ArmOnly: typing.ClassVar[IkMode]
    WholeSystem: typing.ClassVar[IkMode]
    __members__: typing.ClassVar[dict[str, IkMode]]
    @typing.overload
    def __eq__(self, other: IkMode) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: IkMode) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class IkConfig:
    """
    Gains of the closed-loop inverse kinematics.
    """
    def __copy__(self) -> IkConfig: ...
    def __deepcopy__(self, memo: dict) -> IkConfig: ...
    def __init__(self) -> None: ...
    def copy(self) -> IkConfig:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def K_o(self) -> float:
        """
        CLIK orientation gain [1/s].
        """
    @K_o.setter
    def K_o(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def K_p(self) -> float:
        """
        CLIK position gain [1/s].
        """
    @K_p.setter
    def K_p(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def K_vehicle_o(self) -> float:
        """
        WholeSystem vehicle attitude gain [1/s].
        """
    @K_vehicle_o.setter
    def K_vehicle_o(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def K_vehicle_p(self) -> float:
        """
        WholeSystem vehicle position gain [1/s].
        """
    @K_vehicle_p.setter
    def K_vehicle_p(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def damping_max(self) -> float:
        """
        Largest DLS damping.
        """
    @damping_max.setter
    def damping_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def exact_sigma_min(self) -> bool:
        """
        sigma_min(J) by an eigen-solver every step (the slow reference path) instead of tracking it by inverse iteration (default False).
        """
    @exact_sigma_min.setter
    def exact_sigma_min(self, arg1: bool) -> None: ...
    @property
    def max_error_o(self) -> float:
        """
        Norm the attitude error (eps) is clamped to in the CLIK feedback (inf: none).
        """
    @max_error_o.setter
    def max_error_o(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def max_error_p(self) -> float:
        """
        Norm the position error is clamped to in the CLIK feedback [m] (inf: none).
        """
    @max_error_p.setter
    def max_error_p(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def mode(self) -> IkMode:
        """
        IkMode.ArmOnly (paper) or IkMode.WholeSystem.
        """
    @mode.setter
    def mode(self, arg1: IkMode) -> None: ...
    @property
    def qddot_max(self) -> float:
        """
        Largest |qddot_d,i| (and |nu_dot_d,0| entries in WholeSystem), as qdot_max.
        """
    @qddot_max.setter
    def qddot_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def qdot_max(self) -> float:
        """
        Largest |qdot_d,i| (and |nu_d,0| entries in WholeSystem); larger rates are scaled down uniformly (inf: none).
        """
    @qdot_max.setter
    def qdot_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def sigma_threshold(self) -> float:
        """
        DLS active below this sigma_min.
        """
    @sigma_threshold.setter
    def sigma_threshold(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class InverseKinematics:
    """
    Closed-loop inverse kinematics of Eq. (7) with DLS.
    """
    def __init__(self, model: ChainModel, config: IkConfig) -> None: ...
    def end_effector_pose(self) -> Pose:
        """
        End-effector pose of the desired configuration.
        """
    def reset(
        self,
        p0_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        Q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> None:
        """
        Start from the actual configuration (the vehicle pose to hold is this one); p0_W (3,) [m], Q0 (4,) unit, q (n,).
        """
    def step(self, r: PoseReference, dt: typing.SupportsFloat | typing.SupportsIndex) -> Desired:
        """
        One CLIK step; returns the Desired at this instant.
        """
    @property
    def damping(self) -> float:
        """
        DLS damping used.
        """
    @property
    def rate_limited(self) -> bool:
        """
        Whether the last step scaled qdot_d or qddot_d to the limits.
        """
    @property
    def sigma_min(self) -> float:
        """
        Smallest singular value of the inverted Jacobian.
        """
    @property
    def task_error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        [p_d - p_e; eps of Q_d Q_e^-1] of the last step (6,).
        """

class KThetaReading:
    """
    How Eq. (20)'s K_theta enters Eq. (16).

    Members:

      AdaptationGain

      Literal
    """

    AdaptationGain: typing.ClassVar[KThetaReading]
    Literal: typing.ClassVar[KThetaReading]
    __members__: typing.ClassVar[dict[str, KThetaReading]]
    @typing.overload
    def __eq__(self, other: KThetaReading) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: KThetaReading) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class Scenario:
    """
    One closed-loop study (sim/scenario.hpp): plant, controller's model and gains, inverse kinematics, task, initial state, faults, rate. uvms.CaseStudy is the same class (its former name).
    """
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: dict) -> Scenario: ...
    def __init__(self) -> None: ...
    def copy(self) -> Scenario:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    @property
    def cs(self) -> Scenario:
        """
        This scenario itself (a scenario file's loaded case study under its former name).
        """
    @property
    def mode(self) -> str:
        """
        Uvms-rt default: realtime or lockstep.
        """
    @mode.setter
    def mode(self, arg1: str) -> None: ...
    @property
    def name(self) -> str:
        """
        The scenario's name.
        """
    @name.setter
    def name(self, arg1: str) -> None: ...
    @property
    def controller(self) -> ControllerConfig:
        """
        ControllerConfig (a live view: cs.controller.feedforward = True changes cs).
        """
    @controller.setter
    def controller(self, arg1: ControllerConfig) -> None: ...
    @property
    def dt(self) -> float:
        """
        Control period [s].
        """
    @dt.setter
    def dt(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def duration(self) -> float:
        """
        Run length [s].
        """
    @duration.setter
    def duration(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def faults(self) -> FaultConfig:
        """
        FaultConfig injected into the loop (a live view).
        """
    @faults.setter
    def faults(self, arg1: FaultConfig) -> None: ...
    @property
    def thrusters(self) -> ThrusterConfig:
        """
        The vehicle's thrusters (sim/thruster_loop.hpp); absent = the ideal 6-DOF actuator. A live view: writes through it change this object.
        """
    @thrusters.setter
    def thrusters(self, arg1: ThrusterConfig) -> None: ...
    @property
    def ik(self) -> IkConfig:
        """
        IkConfig (a live view).
        """
    @ik.setter
    def ik(self, arg1: IkConfig) -> None: ...
    @property
    def initial(self) -> State:
        """
        Initial State (a live view).
        """
    @initial.setter
    def initial(self, arg1: State) -> None: ...
    @property
    def line_displacement(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Line of the task (3,) [m].
        """
    @line_displacement.setter
    def line_displacement(
        self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> None: ...
    @property
    def n_travels(self) -> int:
        """
        Number of travels along the line.
        """
    @n_travels.setter
    def n_travels(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def nominal(self) -> ChainParameters:
        """
        ChainParameters of the controller's model (a live view).
        """
    @nominal.setter
    def nominal(self, arg1: ChainParameters) -> None: ...
    @property
    def plant(self) -> ChainParameters:
        """
        ChainParameters of the simulated system (a live view).
        """
    @plant.setter
    def plant(self, arg1: ChainParameters) -> None: ...
    @property
    def plant_substeps(self) -> int:
        """
        Plant steps per control period.
        """
    @plant_substeps.setter
    def plant_substeps(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def travel_time(self) -> float:
        """
        Duration of one travel [s].
        """
    @travel_time.setter
    def travel_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class ClosedLoop:
    """
    Trajectory, IK, controller and plant, stepped together.
    """
    @typing.overload
    def __init__(
        self,
        plant: ChainModel,
        controller: AdaptiveController,
        ik: InverseKinematics,
        trajectory: WaypointTrajectory,
        dt_control: typing.SupportsFloat | typing.SupportsIndex,
        plant_substeps: typing.SupportsInt | typing.SupportsIndex = 1,
        faults: FaultConfig = ...,
    ) -> None: ...
    @typing.overload
    def __init__(self, cs: Scenario) -> None:
        """
        The closed loop of a case study, set to its initial state.
        """
    def end_effector_error(
        self,
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        (e_p, e_o) of the plant's current state against the reference at the current time, as run() logs them: e_p = p_d,e - p_e (3,), e_o = eps of Q_e^-1 * Q_d,e (3,).
        """
    def end_effector_pose(self) -> Pose:
        """
        Plant end-effector pose.
        """
    def reset(self, x: State) -> None:
        """
        Set the plant state; restart the IK.
        """
    def run(
        self,
        n_steps: typing.SupportsInt | typing.SupportsIndex,
        log_every: typing.SupportsInt | typing.SupportsIndex = 1,
    ) -> dict[str, numpy.ndarray]:
        """
        Run n_steps control periods in C++ without the GIL; returns the per-cycle log (the columns of uvms-rt's log, uvms.cycle_log_schema) of every log_every-th period (periods 0, log_every, ...): row k is that period's state read at its start (t, p0_W, Q0, nu0, q, qdot), the reference at t (p_ref, Q_ref), the end-effector pose of the state and its errors (p_e, Q_e, e_p, e_o), the IK output (q_d, qdot_d), the command sent (h0, tau) and theta_hat after the update, with thrusters the allocator's report (thrust, h0_achieved, h0_unallocated, thrusters_limited, dofs_limited, alloc_iterations, alloc_converged); timing columns zero. With log_every 1 equals uvms-rt --mode lockstep bit for bit. The state after the last period is no row: end_effector_error() gives its errors. Raises DivergenceError at the first period with a non-finite command or plant state (its step is that period, counted from 1): its rows are the rows of the periods before it, all finite, and the plant keeps its last finite state.
        """
    def step(self) -> None:
        """
        One control period (reference, IK, control, plant). Raises DivergenceError (step 1, rows None) for a non-finite command or plant state; the plant keeps its last finite state.
        """
    @property
    def dt(self) -> float:
        """
        Control period [s].
        """
    @property
    def faults(self) -> FaultConfig:
        """
        The FaultConfig in use (a copy; sizes filled in).
        """
    @property
    def h0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Last h0 (6,).
        """
    @property
    def h0_command(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Last h0 applied to the plant (after the actuator faults) (6,).
        """
    @property
    def plant_faults_applied(self) -> int:
        """
        Number of plant faults (payload, current step, buoyancy error) applied so far.
        """
    @property
    def state(self) -> State:
        """
        Plant state.
        """
    @property
    def tau(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Last tau (n,).
        """
    @property
    def tau_command(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Last tau applied to the plant (after the actuator faults) (n,).
        """
    @property
    def theta_hat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        theta_hat (n+1, 9). A copy.
        """
    @property
    def time(self) -> float:
        """
        [s]
        """

class AllocationReport:
    """
    What one Allocator.allocate() did.
    """

    @property
    def thrust(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def demand(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def achieved(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def unallocated(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def thrusters_limited(self) -> list[bool]: ...
    @property
    def dofs_limited(self) -> list[bool]: ...
    @property
    def iterations(self) -> int: ...
    @property
    def converged(self) -> bool: ...
    @property
    def limited(self) -> bool: ...

class Allocator:
    """
    Box-constrained weighted least-squares allocation by a warm-started active-set method (control/allocation.hpp).
    """

    def __init__(self, layout: ThrusterLayout, config: AllocatorConfig = ...) -> None: ...
    def allocate(
        self, h0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> AllocationReport:
        """
        Allocate h0 (6,) [N, N m]; returns a copy of the report.
        """
    def set_health(self, health: collections.abc.Sequence[ThrusterHealth]) -> None: ...
    def reset(self) -> None:
        """
        Forget the warm start.
        """
    @property
    def health(self) -> list[ThrusterHealth]: ...
    @property
    def allocation_matrix(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        B with the allocator's health (6, N).
        """
    @property
    def lower(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def upper(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def max_iterations(self) -> int: ...
    @property
    def config(self) -> AllocatorConfig: ...
    @property
    def layout(self) -> ThrusterLayout: ...

class AllocatorConfig:
    """
    Options of the allocator: min ||W_v (B u - h0)||^2 + eps ||W_u (u - u_p)||^2 s.t. u_min <= u <= u_max.
    """

    def __init__(self) -> None: ...
    @property
    def dof_weights(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        W_v diagonal (6,): [force; moment] (default 1, 1, 1, 10, 10, 10).
        """
    @dof_weights.setter
    def dof_weights(
        self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> None: ...
    @property
    def regularization(self) -> float:
        """
        eps > 0.
        """
    @regularization.setter
    def regularization(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def thrust_weights(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        W_u diagonal (N,) or empty (ones).
        """
    @thrust_weights.setter
    def thrust_weights(
        self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> None: ...
    @property
    def preferred_thrust(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        u_p (N,) or empty (zeros) [N].
        """
    @preferred_thrust.setter
    def preferred_thrust(
        self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> None: ...
    @property
    def max_iterations(self) -> int:
        """
        Iteration cap (<= 0: 3 N + 6).
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def warm_start(self) -> bool: ...
    @warm_start.setter
    def warm_start(self, arg0: bool) -> None: ...
    @property
    def limit_tolerance(self) -> float: ...
    @limit_tolerance.setter
    def limit_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class LayoutAnalysis:
    """
    Rank and capacity of a layout.
    """

    @property
    def rank(self) -> int: ...
    @property
    def singular_values(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def lost_directions(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def capacity_positive(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def capacity_negative(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def dofs_unproducible(self) -> list[bool]: ...
    @property
    def message(self) -> str: ...

class ThrusterState:
    """
    Health state of a thruster.
    """

    __members__: typing.ClassVar[dict[str, ThrusterState]]
    healthy: typing.ClassVar[ThrusterState]
    failed: typing.ClassVar[ThrusterState]
    stuck: typing.ClassVar[ThrusterState]
    degraded: typing.ClassVar[ThrusterState]
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __eq__(self, other: typing.Any) -> bool: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __int__(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class ThrusterFault:
    """
    One thruster fault of a run: from `time` on thruster `thruster` has `health`; allocator_informed: the allocator is told.
    """

    def __init__(self) -> None: ...
    @property
    def thruster(self) -> int: ...
    @thruster.setter
    def thruster(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def time(self) -> float: ...
    @time.setter
    def time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def health(self) -> ThrusterHealth:
        """
        The thruster's health from then on. A live view: writes through it change this object.
        """
    @health.setter
    def health(self, arg1: ThrusterHealth) -> None: ...
    @property
    def allocator_informed(self) -> bool: ...
    @allocator_informed.setter
    def allocator_informed(self, arg1: bool) -> None: ...
    def copy(self) -> ThrusterFault:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    def __copy__(self) -> ThrusterFault: ...
    def __deepcopy__(self, memo: dict) -> ThrusterFault: ...

class ThrusterConfig:
    """
    The thrusters of a run (Scenario.thrusters; the scenario file's thrusters: section): layout, allocator options, faults.
    """

    def __init__(self) -> None: ...
    @property
    def layout(self) -> ThrusterLayout:
        """
        A named layout (ideal, bluerov2_heavy) or {name, thrusters}. A live view: writes through it change this object.
        """
    @layout.setter
    def layout(self, arg1: ThrusterLayout) -> None: ...
    @property
    def allocator(self) -> AllocatorConfig:
        """
        Options of the allocator. A live view: writes through it change this object.
        """
    @allocator.setter
    def allocator(self, arg1: AllocatorConfig) -> None: ...
    @property
    def adaptation_follows_allocation(self) -> bool: ...
    @adaptation_follows_allocation.setter
    def adaptation_follows_allocation(self, arg1: bool) -> None: ...
    @property
    def faults(self) -> ThrusterFaultList:
        """
        Thruster faults, in any order. A live list view: assign a whole list to change its length.
        """
    @faults.setter
    def faults(self, arg1: collections.abc.Sequence[ThrusterFault]) -> None: ...
    @property
    def active(self) -> bool:
        """
        True when the layout has thrusters (not the ideal actuator).
        """
    def validate(self) -> None:
        """
        ValueError naming thrusters.<field>.
        """
    def copy(self) -> ThrusterConfig:
        """
        An independent copy (struct and list attributes are views of their owner).
        """
    def __copy__(self) -> ThrusterConfig: ...
    def __deepcopy__(self, memo: dict) -> ThrusterConfig: ...

class ThrusterList:
    """
    A live list view of Thruster elements.
    """

    def __len__(self) -> int: ...
    @typing.overload
    def __getitem__(self, i: typing.SupportsInt | typing.SupportsIndex) -> Thruster: ...
    @typing.overload
    def __getitem__(self, s: slice) -> list[Thruster]: ...
    def __setitem__(
        self, i: typing.SupportsInt | typing.SupportsIndex, value: Thruster
    ) -> None: ...
    def __iter__(self) -> typing.Iterator[Thruster]: ...
    def copy(self) -> list[Thruster]:
        """
        A list of independent copies of the elements.
        """

class ThrusterFaultList:
    """
    A live list view of ThrusterFault elements.
    """

    def __len__(self) -> int: ...
    @typing.overload
    def __getitem__(self, i: typing.SupportsInt | typing.SupportsIndex) -> ThrusterFault: ...
    @typing.overload
    def __getitem__(self, s: slice) -> list[ThrusterFault]: ...
    def __setitem__(
        self, i: typing.SupportsInt | typing.SupportsIndex, value: ThrusterFault
    ) -> None: ...
    def __iter__(self) -> typing.Iterator[ThrusterFault]: ...
    def copy(self) -> list[ThrusterFault]:
        """
        A list of independent copies of the elements.
        """

class Thruster:
    """
    One thruster: position and axis in the body frame (x forward, z down), asymmetric limits [N], dead band [N], rotor time constant [s].
    """

    def __init__(
        self,
        name: str,
        position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        axis: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        max_forward: typing.SupportsFloat | typing.SupportsIndex = 50.0,
        max_reverse: typing.SupportsFloat | typing.SupportsIndex = 40.0,
        dead_band: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        time_constant: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @name.setter
    def name(self, arg0: str) -> None: ...
    @property
    def position(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        r_i, body frame (3,) [m] (a copy).
        """
    @position.setter
    def position(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def axis(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        d_i, body frame (3,), normalised when B is built (a copy).
        """
    @axis.setter
    def axis(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None: ...
    @property
    def max_forward(self) -> float: ...
    @max_forward.setter
    def max_forward(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def max_reverse(self) -> float: ...
    @max_reverse.setter
    def max_reverse(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def dead_band(self) -> float: ...
    @dead_band.setter
    def dead_band(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def time_constant(self) -> float: ...
    @time_constant.setter
    def time_constant(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class ThrusterBank:
    """
    The plant's thrusters: clamp, dead band, rotor-speed setpoint, exact first-order lag, asymmetric thrust map, wrench B T.
    """

    def __init__(self, layout: ThrusterLayout) -> None: ...
    def step(
        self,
        u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        dt: typing.SupportsFloat | typing.SupportsIndex,
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        One step with thrust commands u (N,); returns B T (6,).
        """
    def set_health(self, health: collections.abc.Sequence[ThrusterHealth]) -> None: ...
    def reset(self) -> None: ...
    @property
    def rotor_speed(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def thrust(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def wrench(self) -> numpy.typing.NDArray[numpy.float64]: ...

class ThrusterHealth:
    """
    Health of one thruster: healthy, failed (bounds [0, 0]), stuck (at stuck_thrust) or degraded (efficiency scales its column).
    """

    def __init__(
        self,
        state: str = "healthy",
        stuck_thrust: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        efficiency: typing.SupportsFloat | typing.SupportsIndex = 1.0,
    ) -> None: ...
    @staticmethod
    def failed() -> ThrusterHealth: ...
    @staticmethod
    def stuck(thrust: typing.SupportsFloat | typing.SupportsIndex) -> ThrusterHealth: ...
    @staticmethod
    def degraded(efficiency: typing.SupportsFloat | typing.SupportsIndex) -> ThrusterHealth: ...
    def __eq__(self, arg0: object) -> bool: ...
    @property
    def state(self) -> ThrusterState: ...
    @state.setter
    def state(self, arg1: ThrusterState) -> None: ...
    @property
    def stuck_thrust(self) -> float: ...
    @stuck_thrust.setter
    def stuck_thrust(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def efficiency(self) -> float: ...
    @efficiency.setter
    def efficiency(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    def copy(self) -> ThrusterHealth: ...

class ThrusterLayout:
    """
    A vehicle's thrusters; none = the ideal 6-DOF actuator ('ideal', the paper's case study).
    """

    def __init__(
        self, name: str = "ideal", thrusters: collections.abc.Sequence[Thruster] = ...
    ) -> None: ...
    def __len__(self) -> int: ...
    def validate(self) -> None:
        """
        ValueError naming thrusters[i].<field>.
        """
    @property
    def name(self) -> str: ...
    @name.setter
    def name(self, arg0: str) -> None: ...
    @property
    def thrusters(self) -> list[Thruster]:
        """
        The thrusters (a copy: assign the whole list).
        """
    @thrusters.setter
    def thrusters(self, arg1: collections.abc.Sequence[Thruster]) -> None: ...
    @property
    def ideal(self) -> bool: ...

def body_bias(
    model: ChainModel, state: State
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Per-body bias wrenches b_i(nu_i, R_i) of Eq. (3) (everything but M_i nu_dot_i), body frames, shape (n+1, 6) [N, N m].
    """

def body_twists(
    model: ChainModel, state: State
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Body twists nu_i^i = [v; w] (each in its own frame) of bodies 0..n by the recursion of Eq. (2), shape (n+1, 6) [m/s, rad/s].
    """

def cycle_log_schema(
    n_links: typing.SupportsInt | typing.SupportsIndex,
    n_thrusters: typing.SupportsInt | typing.SupportsIndex = 0,
) -> str:
    """
    The columns of the per-cycle log (sim/cycle_log.hpp) for a chain of n_links and n_thrusters thrusters (0: the ideal actuator, no allocator columns), as JSON: [{name, shape ([] or [width]), unit, dtype, timing, doc}, ...] in file order.
    """

def case_study_trajectory(cs: Scenario) -> WaypointTrajectory:
    """
    The line task of a case study, from its initial end-effector pose.
    """

def coriolis_matrix(
    M: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Skew-symmetric Coriolis matrix C(nu) (6, 6) of Eq. (3) for a symmetric inertia M (6, 6), C(nu) nu = nu x* (M nu) [Fossen1994].
    """

def damping_wrench(
    d: Damping, nu_rel: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Damping wrench -D(nu_r) nu_r of Eq. (3) about the body origin; nu_rel (6,) -> (6,) [N, N m].
    """

def dh_transform(j: JointParameters, q: typing.SupportsFloat | typing.SupportsIndex) -> Transform:
    """
    Standard-DH transform A_i of frame i in frame i-1 at joint value q [rad or m] (Sec. 2).
    """

def dump_scenario(
    cs: Scenario,
    path: os.PathLike | str | bytes,
    name: str | None = None,
    mode: str | None = None,
) -> None:
    """
    Write a Scenario as a YAML scenario file (exact round trip).
    """

def end_effector_twist(
    model: ChainModel, state: State
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    End-effector twist nu_e^e in the end-effector frame (6,) [m/s, rad/s], Eqs. (2), (7).
    """

def force_cross(
    nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Force cross product nu x* f = [w x f; v x f + w x m], [force; moment] (6,); C(nu) nu = nu x* (M nu) in Eq. (3).
    """

def forward_dynamics(
    model: ChainModel,
    state: State,
    h0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> tuple[
    typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"],
    typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"],
]:
    """
    Forward dynamics by the articulated-body algorithm (Eq. (3) for every body).

    Parameters
    ----------
    model : ChainModel
    state : State
    h0 : (6,) vehicle generalized force, body frame [N, N m]
    tau : (n,) joint torques [N m or N]

    Returns
    -------
    (nu0_dot (6,), qddot (n,)): vehicle body acceleration and joint accelerations.
    """

def forward_kinematics(model: ChainModel, state: State) -> numpy.typing.NDArray[numpy.float64]:
    """
    Poses of frames 0..n+1 (vehicle, links, end effector) in the inertial frame as 4x4 homogeneous transforms, shape (n+2, 4, 4) [m].
    """

def import_urdf(
    path: os.PathLike | str | bytes,
    base_link: str,
    tip_link: str,
    *,
    hydrodynamics: os.PathLike | str | bytes | None = None,
    beyond_tip: str = "ignore",
) -> UrdfArm:
    """
    Import the serial chain base_link -> tip_link of a URDF file as standard DH (exact; fixed joints folded); hydrodynamics: a YAML file of per-link parameters (None: every link dry); beyond_tip: 'ignore' or 'fold' the links below tip_link. ValueError naming the file, the element and the value on a bad file.
    """

def integrator_from_string(s: str) -> Integrator:
    """
    Parse 'rk4' / 'semi_implicit_euler'; ValueError otherwise.
    """

def inverse_dynamics(
    model: ChainModel,
    state: State,
    nu0_dot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    qddot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Inverse dynamics by Newton-Euler, Eqs. (1)-(5), (8).

    Parameters
    ----------
    model : ChainModel
    state : State
    nu0_dot : (6,) vehicle body acceleration [m/s^2, rad/s^2]
    qddot : (n,) joint accelerations [rad/s^2 or m/s^2]

    Returns
    -------
    (6+n,) generalized force h = [h_0^0; tau] [N, N m; N m or N], with hydrodynamics, restoring forces and joint friction.
    """

def jacobian(
    model: ChainModel, state: State
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    System Jacobian J of Eq. (7), body form: nu_e^e = J zeta, zeta = [nu_0^0; qdot] (6); shape (6, 6+n).
    """

def jacobian_world(
    model: ChainModel, state: State
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Jacobian of Eq. (7) in inertial form: [p_e_dot; w_e] (inertial) = J_W zeta; shape (6, 6+n).
    """

def kinetic_energy(model: ChainModel, state: State) -> float:
    """
    Kinetic energy of the bodies and their added fluid, sum 1/2 nu^T M_RB nu + 1/2 nu_r^T M_A nu_r [J].
    """

def load_scenario(path: os.PathLike | str | bytes) -> Scenario:
    """
    The Scenario of a YAML scenario file (as load_scenario_file).
    """

def load_scenario_file(path: os.PathLike | str | bytes) -> Scenario:
    """
    Load a YAML scenario file (its base: files merged in) as a Scenario; ValueError naming file, key path and value on a bad one.
    """

def load_scenario_string(text: str, source: str = "<string>") -> Scenario:
    """
    Parse a scenario from YAML text; `source` names it in error messages (and a base: is resolved relative to its directory).
    """

def make_dry(p: ChainParameters) -> ChainParameters:
    """
    The dry variant of p: rho = 0, no added mass, damping, current or friction.
    """

def mass_matrix(
    model: ChainModel, state: State
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Mass matrix H(q) in zeta coordinates (6), added mass included, by composite inertias; shape (6+n, 6+n).
    """

def motion_cross(
    nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Motion cross product nu x m = [w x m_l + v x m_a; w x m_a], [linear; angular] (6,).
    """

def nps_auv2_body(rho: typing.SupportsFloat | typing.SupportsIndex) -> BodyParameters:
    """
    The NPS AUV II vehicle at hover (Sec. 4) [Healey1993] in water of density rho >= 0.
    """

def nps_auv2_chain_parameters(
    n_links: typing.SupportsInt | typing.SupportsIndex,
) -> ChainParameters:
    """
    NPS AUV II with n_links in [0, 9999] Smart-3S-like links (cyclic); n = 6 is the paper's arm.
    """

def paper_case_study(reading: KThetaReading = KThetaReading.AdaptationGain) -> Scenario:
    """
    The paper's case study (Sec. 4), with the gains of Eq. (20).
    """

def paper_controller_config(
    model: ChainModel,
    estimate_factor: typing.SupportsFloat | typing.SupportsIndex = 1.3,
    reading: KThetaReading = KThetaReading.AdaptationGain,
) -> ControllerConfig:
    """
    The gains of Eq. (20) and initial estimates for a model.
    """

def paper_parameters() -> ChainParameters:
    """
    The paper's case study (Sec. 4): NPS AUV II + six-joint arm, current of Eq. (19).
    """

def parameters_by_name(name: str) -> ChainParameters:
    """
    Parameters by name: 'paper', 'paper_dry', 'paper_chain_N', 'paper_chain_N_dry', 'bluerov2_alpha5' (BlueROV2 Heavy + Reach Alpha 5), 'bluerov2_alpha5_dry'.
    """

def quat_conjugate(
    q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Conjugate [eta, -eps] (the inverse of a unit quaternion); (4,) -> (4,).
    """

def quat_derivative(
    q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    omega: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Quaternion rate 1/2 q (x) [0, omega], omega the body angular velocity [rad/s] (3,); -> (4,).
    """

def quat_error(
    q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    q_d: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Error quaternion conj(q) (x) q_d of Eq. (11), eta >= 0, vector part in the body frame; (4,), (4,) -> (4,).
    """

def quat_exp(
    phi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Quaternion of the rotation vector phi = axis * angle [rad] (3,) -> (4,).
    """

def quat_from_axis_angle(
    axis: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    angle: typing.SupportsFloat | typing.SupportsIndex,
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Quaternion of a rotation about axis (3,) (normalised here) by angle [rad]; -> (4,).
    """

def quat_multiply(
    a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Quaternion product a (x) b, scalar first; (4,), (4,) -> (4,).
    """

def quat_to_rotation(
    q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation matrix R (frame -> inertial) of a unit quaternion q = [eta, eps_x, eps_y, eps_z] (scalar first) (4,) -> (3, 3).
    """

def quintic(
    t: typing.SupportsFloat | typing.SupportsIndex, T: typing.SupportsFloat | typing.SupportsIndex
) -> QuinticLaw:
    """
    Quintic time law 10u^3 - 15u^4 + 6u^5, u = t/T (Sec. 4).
    """

def regressor(
    R_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 9]"]:
    """
    Minimum regressor Y(R) of Eq. (14), body-frame form (uses R^T), R_W (3, 3) -> (6, 9).
    """

def regressor_times(
    R_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Y(R) theta of Eq. (14); R_W (3, 3), theta (9,) -> (6,).
    """

def regressor_transpose_times(
    R_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[9, 1]"]:
    """
    Y(R)^T s, the direction of the update law (16); R_W (3, 3), s (6,) -> (9,).
    """

def relative_twist(
    nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    R_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    current_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Relative twist nu_r = nu - [R^T v_c; 0] (Sec. 2); nu (6,), R_W (3, 3), current_W (3,) [m/s] -> (6,).
    """

def restoring_wrench(
    R_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    weight: typing.SupportsFloat | typing.SupportsIndex,
    buoyancy: typing.SupportsFloat | typing.SupportsIndex,
    r_G: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    r_B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Restoring wrench -g(R) of Eq. (3): [(W - B) R^T z; (W r_G - B r_B) x R^T z] (6,) [N, N m].
    """

def rigid_body_mass_matrix(
    mass: typing.SupportsFloat | typing.SupportsIndex,
    r_G: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    I_G: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Rigid-body inertia M_RB (6, 6) about the body origin (Eq. (3)) from mass [kg], r_G (3,) [m], I_G (3, 3) [kg m^2] about the CoG.
    """

def rotation_to_quat(
    R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Unit quaternion [eta, eps] (eta >= 0, scalar first) of a rotation R (3, 3).
    """

def same_case_study(a: Scenario, b: Scenario) -> bool:
    """
    Exact equality of two scenarios (every number compared with ==; name and mode, labels, not compared).
    """

def scenario_to_yaml(
    cs: Scenario,
    name: str | None = None,
    mode: str | None = None,
    *,
    base: Scenario | None = None,
    base_path: str = "",
) -> str:
    """
    The scenario as commented YAML text (name, mode: None keeps the scenario's own); loading it gives back cs exactly. With base (the Scenario of the file base_path): only the keys that differ, after `base: base_path`.
    """

def shift_inertia(
    M_c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    r_c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    6x6 inertia M_c given at the point r_c (3,) [m] moved to the origin: X^T M_c X (6, 6).
    """

def skew(
    a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Skew-symmetric S(a) with S(a) b = a x b (paper Sec. 2); a (3,) -> (3, 3).
    """

def smart3s_link_body(
    k: typing.SupportsInt | typing.SupportsIndex, rho: typing.SupportsFloat | typing.SupportsIndex
) -> BodyParameters:
    """
    Link k >= 0 (rows cyclic, 0..5) of the Smart-3S-like arm (Simurv 4.0), simplified drag (Sec. 4), in water of density rho [kg/m^3].
    """

def transport_inertia(
    X: Transform, M: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    U M U^T: inertia M (6, 6) of frame i+1 seen in frame i.
    """

def transport_twist(
    X: Transform, nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    U^T nu of Eq. (2): twist nu (6,) [m/s, rad/s] of frame i seen at o_{i+1} in frame i+1.
    """

def transport_wrench(
    X: Transform, h: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    U h of Eq. (1): wrench h (6,) [N, N m] of frame i+1 in frame i (X: i+1 in i), moment about o_i.
    """

def true_restoring_parameters(
    model: ChainModel,
) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[9, 1]"]]:
    """
    True theta of Eq. (14) of every body with no current, n+1 arrays (9,).
    """

def twist_transport_matrix(
    X: Transform,
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Twist transport U^T of Eq. (2) (6, 6) for X = frame b in frame a: twists a -> b.
    """

def unskew(
    S: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Inverse of skew(): a from S(a) (the skew part if S is not exact); S (3, 3) -> (3,).
    """

def validate_state(model: ChainModel, state: State) -> None:
    """
    Raise ValueError naming the field if state does not fit model (sizes), is not finite or Q0 is not unit (1e-6).
    """

def wrench_transport(
    R_i_ip1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    r_i_ip1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Wrench transport U_{i+1}^i below Eq. (2): U = [[R, 0], [S(r) R, R]] (6, 6) from R (3, 3) and r (3,) [m]; U maps wrenches i+1 -> i (1), U^T twists i -> i+1 (2).
    """

HAVE_URDF: bool = True
HAVE_YAML: bool = True
__version__: str  # pyproject.toml's [project] version, through CMake

def allocation_matrix(layout: ThrusterLayout) -> numpy.typing.NDArray[numpy.float64]:
    """
    B = [d; r x d] (6, N) of a layout, built from its geometry.
    """

def analyse_layout(
    layout: ThrusterLayout, health: collections.abc.Sequence[ThrusterHealth] | None = None
) -> LayoutAnalysis:
    """
    Rank, lost directions and capacity per DOF under a health mask (default healthy).
    """

def bluerov2_heavy_thrusters() -> ThrusterLayout:
    """
    The BlueROV2 Heavy's 8 T200 (ArduSub numbering and signs; sources in the C++ header).
    """

def thruster_layout(name: str) -> ThrusterLayout:
    """
    'ideal' or 'bluerov2_heavy'.
    """
