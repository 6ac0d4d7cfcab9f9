#pragma once
/// @file
/// Umbrella header: every public header of the library.

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/regressor.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/body.hpp"
#include "uvms/model/case_study.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/model/rigid_body.hpp"
#include "uvms/sim/case_study.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/integrator.hpp"
#include "uvms/sim/simulator.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/skew.hpp"
#include "uvms/spatial/wrench_transport.hpp"
#include "uvms/types.hpp"
