"""uvms: models, dynamics and adaptive control of underwater vehicle-manipulator systems.

The C++ engine lives in ``uvms._core``; names equal the C++ ones (see README "Equation map").
Conventions: twists [linear; angular], wrenches [force; moment], quaternions [eta, eps] scalar
first, NED inertial frame, R_i maps frame i to the inertial frame.
"""

from importlib import metadata as _metadata

from . import _core
from ._core import (
    HAVE_URDF,
    AdaptiveController,
    BodyGains,
    BodyModel,
    BodyParameters,
    ChainModel,
    ChainParameters,
    ClosedLoop,
    ControllerConfig,
    Damping,
    Desired,
    DivergenceError,
    Environment,
    FaultConfig,
    IkConfig,
    IkMode,
    Integrator,
    InverseKinematics,
    JointParameters,
    JointType,
    KThetaReading,
    Pose,
    PoseReference,
    QuinticLaw,
    Scenario,
    Simulator,
    State,
    Transform,
    UrdfArm,
    WaypointTrajectory,
    body_bias,
    body_twists,
    case_study_trajectory,
    coriolis_matrix,
    cycle_log_schema,
    damping_wrench,
    dh_transform,
    dump_scenario,
    end_effector_twist,
    force_cross,
    forward_dynamics,
    forward_kinematics,
    import_urdf,
    integrator_from_string,
    inverse_dynamics,
    jacobian,
    jacobian_world,
    kinetic_energy,
    load_scenario,
    load_scenario_file,
    load_scenario_string,
    make_dry,
    mass_matrix,
    motion_cross,
    nps_auv2_body,
    nps_auv2_chain_parameters,
    paper_case_study,
    paper_controller_config,
    paper_parameters,
    parameters_by_name,
    quat_conjugate,
    quat_derivative,
    quat_error,
    quat_exp,
    quat_from_axis_angle,
    quat_multiply,
    quat_to_rotation,
    quintic,
    regressor,
    regressor_times,
    regressor_transpose_times,
    relative_twist,
    restoring_wrench,
    rigid_body_mass_matrix,
    rotation_to_quat,
    same_case_study,
    scenario_to_yaml,
    shift_inertia,
    skew,
    smart3s_link_body,
    transport_inertia,
    transport_twist,
    transport_wrench,
    true_restoring_parameters,
    twist_transport_matrix,
    unskew,
    validate_state,
    wrench_transport,
)
from .case_study import run_paper
from .cycle_log import CycleLog, read_log, run_closed_loop, write_log


class _Itself:
    """``scenario.cs`` is the scenario itself: a loaded scenario file used to hold its study
    (then a ``CaseStudy``) under ``.cs``, and code written then keeps working. A plain
    descriptor, not a property, so that walks over a Scenario's attributes do not loop."""

    def __get__(self, obj: object, cls: type | None = None) -> object:
        return self if obj is None else obj


Scenario.cs = _Itself()  # type: ignore[attr-defined]

#: The former name of Scenario (the same class).
CaseStudy = Scenario


try:  # the version is pyproject.toml's [project] version, also compiled into _core by CMake
    __version__: str = _metadata.version("uvms")
except _metadata.PackageNotFoundError:  # a source tree on sys.path, not an installed package
    __version__ = _core.__version__


def model(name: str) -> ChainModel:
    """The validated ChainModel of a named model: ``ChainModel(parameters_by_name(name))``.

    Names: 'paper' (the Sec. 4 case study), 'paper_dry', 'paper_chain_N', 'paper_chain_N_dry',
    'bluerov2_alpha5' (BlueROV2 Heavy + Reach Alpha 5, the second platform), 'bluerov2_alpha5_dry'.
    """
    return ChainModel(parameters_by_name(name))


__all__ = [
    "HAVE_URDF",
    "AdaptiveController",
    "BodyGains",
    "BodyModel",
    "BodyParameters",
    "CaseStudy",
    "ChainModel",
    "ChainParameters",
    "ClosedLoop",
    "ControllerConfig",
    "CycleLog",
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
    "JointType",
    "KThetaReading",
    "Pose",
    "PoseReference",
    "QuinticLaw",
    "Scenario",
    "Simulator",
    "State",
    "Transform",
    "UrdfArm",
    "WaypointTrajectory",
    "__version__",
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
    "model",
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
    "read_log",
    "regressor",
    "regressor_times",
    "regressor_transpose_times",
    "relative_twist",
    "restoring_wrench",
    "rigid_body_mass_matrix",
    "rotation_to_quat",
    "run_closed_loop",
    "run_paper",
    "same_case_study",
    "scenario_to_yaml",
    "shift_inertia",
    "skew",
    "smart3s_link_body",
    "transport_inertia",
    "transport_twist",
    "transport_wrench",
    "true_restoring_parameters",
    "twist_transport_matrix",
    "unskew",
    "validate_state",
    "wrench_transport",
    "write_log",
]
