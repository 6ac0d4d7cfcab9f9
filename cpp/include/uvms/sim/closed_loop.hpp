#pragma once
/// @file
/// The closed loop of the paper's Sec. 4: end-effector trajectory → inverse kinematics →
/// the modular adaptive controller (Eqs. (10)-(18)) → the plant simulator, at a fixed control
/// period with an integer number of plant steps per period, and a preallocated log; with the
/// faults of sim/faults.hpp injected between the halves (sensors, actuators, plant). run()
/// records the per-cycle log of sim/cycle_log.hpp (one row per logged period: the state read at
/// its start and what the controller did with it).
/// A non-finite command or plant state stops a period (step() returns its StepStatus, the plant
/// keeps its last finite state) and run() with a DivergenceError, the log kept up to it.
/// With a thruster layout (sim/thruster_loop.hpp) h₀ is allocated to the thrusters and the
/// plant is pushed by the thruster model's wrench; the layout `ideal` changes nothing.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/sim/cycle_log.hpp"
#include "uvms/sim/faults.hpp"
#include "uvms/sim/simulator.hpp"
#include "uvms/sim/thruster_loop.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Trajectory, inverse kinematics, controller and plant, stepped together.
class ClosedLoop {
 public:
  /// @param dt_control     control period [s]
  /// @param plant_substeps plant steps per control period (plant step = dt_control / substeps)
  /// @param faults         faults injected into the loop (none by default); actuator limits
  ///                       are installed in the controller (the tighter of its own and these)
  /// @param thrusters      the vehicle's thrusters and their faults (ideal 6-DOF actuator by
  ///                       default)
  ClosedLoop(const ChainModel& plant, const AdaptiveController& controller,
             const InverseKinematics& ik, const WaypointTrajectory& trajectory, double dt_control,
             int plant_substeps = 1, const FaultConfig& faults = FaultConfig(),
             const ThrusterConfig& thrusters = ThrusterConfig())
      : sim_(plant, check_dt(dt_control) / check_substeps(plant_substeps)),
        ctrl_(controller),
        ik_(ik),
        traj_(trajectory),
        dt_(dt_control),
        substeps_(plant_substeps),
        x_read_(plant.n_links()),
        ee_data_(plant),
        same_kinematics_(same_kinematics(plant.parameters(), controller.model().parameters())),
        ctrl_q_(VectorX::Zero(plant.n_links())),
        tau_cmd_(VectorX::Zero(plant.n_links())),
        faults_(faults, plant),
        thr_(thrusters) {
    if (controller.model().n_links() != plant.n_links() || ik.desired().q.size() != plant.n_links())
      detail::fail("controller", "must be built for the plant's number of links",
                   std::to_string(controller.model().n_links()));
    if (faults_.config().has_saturation()) {
      const ControllerConfig& c = ctrl_.config();
      ctrl_.set_output_limits(c.h0_max.cwiseMin(faults_.config().h0_max),
                              c.tau_max.cwiseMin(faults_.config().tau_max));
    }
    ik_.reset(sim_.state().p0_W, sim_.state().Q0, sim_.state().q);
  }

  /// Set the plant state and restart the inverse kinematics from it (time set to 0); the
  /// faults restart too (noise from its seed, empty delay line, plant before its faults).
  void reset(const State& x) {
    sim_.set_state(x);
    sim_.set_time(0.0);
    faults_.reset(sim_);
    thr_.reset();
    ik_.reset(x.p0_W, x.Q0, x.q);
  }

  /// One control period: reference → IK → control law → plant. No allocation.
  /// Exactly control(state, time) then actuate(h0_command(), tau_command()): the RT executable
  /// calls the two halves around its plant interface, so its lockstep runs equal this loop bit
  /// for bit. Returns the status of the plant steps: not ok() for a non-finite command (h0,
  /// tau: not applied) or plant state (the plant keeps its last finite state).
  StepStatus step() noexcept {
    control(sim_.state(), sim_.time());
    const Vector6 h0 = h0_cmd_;
    return actuate(h0, tau_cmd_);
  }

  /// The controller half of step(): the plant faults due at time t (applied to this loop's
  /// simulator), the reference at t, the IK step and the control law (with the update of θ̂)
  /// at the measured state (x through the sensor faults); then the command the actuators apply
  /// (the controller's through the actuator faults): read h0_command() and tau_command().
  /// With thrusters, the command is allocated (the thruster faults due at t first), and when
  /// the allocation leaves degrees of freedom short the update law (16) of the vehicle counts
  /// them as saturated (AdaptiveController::mark_vehicle_dofs_limited: frozen or slowed on
  /// those rows of its regressor only).
  void control(const State& x, double t) noexcept {
    NoClock clock;
    std::int64_t allocation_ns = 0;
    control(x, t, clock, allocation_ns);
  }

  /// control(x, t), with the allocation timed on `clock` (a `std::int64_t now()` [ns], read
  /// twice around the allocator, and only with thrusters): allocation_ns is its compute time
  /// (0 for the ideal layout). The numbers are those of control(x, t).
  template <typename Clock>
  void control(const State& x, double t, Clock& clock, std::int64_t& allocation_ns) noexcept {
    allocation_ns = 0;
    faults_.plant_events(t, sim_);
    const State& x_meas = faults_.measure(x);
    ref_ = traj_.evaluate(t);
    const Desired& d = ik_.step(ref_, dt_);
    if (same_kinematics_) {  // the state whose joint transforms the controller now holds
      ctrl_q_ = x_meas.q;
      ctrl_Q0_ = x_meas.Q0;
    }
    if (!thr_.active()) {
      ctrl_.step(x_meas, d, dt_);
      faults_.command(t, ctrl_.h0(), ctrl_.tau(), h0_cmd_, tau_cmd_);
      return;
    }
    thr_.events(t);
    ctrl_.compute(x_meas, d);
    faults_.command(t, ctrl_.h0(), ctrl_.tau(), h0_cmd_, tau_cmd_);
    const std::int64_t t0 = clock.now();
    const AllocationReport& r = thr_.allocate(h0_cmd_);
    allocation_ns = clock.now() - t0;
    if (thr_.config().adaptation_follows_allocation)
      ctrl_.mark_vehicle_dofs_limited(r.dofs_limited);
    ctrl_.adapt(dt_);
  }

  /// The command of the last control(): the controller's output after the actuator faults.
  [[nodiscard]] const Vector6& h0_command() const noexcept { return h0_cmd_; }
  [[nodiscard]] const VectorX& tau_command() const noexcept { return tau_cmd_; }
  /// The fault machinery (configuration, plant events applied).
  [[nodiscard]] const FaultInjector& faults() const noexcept { return faults_; }
  /// The thrusters: allocator, its last report, the plant's thruster model.
  [[nodiscard]] const ThrusterLoop& thrusters() const noexcept { return thr_; }
  /// The thrusters, for an in-process plant that steps their model (rt/plant_interface.hpp).
  [[nodiscard]] ThrusterLoop& thrusters() noexcept { return thr_; }

  /// The plant half of step(): plant_substeps simulator steps with h₀ and τ held, up to the
  /// first one that is not ok() (its status is returned). With thrusters the vehicle gets the
  /// thruster model's wrench from the thrusts allocated in control() instead of h₀.
  StepStatus actuate(const Vector6& h0, const Eigen::Ref<const VectorX>& tau) noexcept {
    if (thr_.active()) {
      for (int k = 0; k < substeps_; ++k) {
        const StepStatus s = sim_.step(thr_.plant_step(sim_.dt()), tau);
        if (!s.ok()) return s;
      }
      return StepStatus{};
    }
    for (int k = 0; k < substeps_; ++k) {
      const StepStatus s = sim_.step(h0, tau);
      if (!s.ok()) return s;
    }
    return StepStatus{};
  }

  [[nodiscard]] int plant_substeps() const noexcept { return substeps_; }

  /// Run n_steps control periods, recording period k in `log` when k is a multiple of
  /// `log_every` (⌈n_steps / log_every⌉ rows; sim/cycle_log.hpp: the state read at the start of
  /// the period, the reference at its time, the end-effector pose and errors of that state, the
  /// IK output, the command sent, θ̂ after the update, with thrusters the allocator's report;
  /// timings zero). `log` is rebuilt when it is too small or for another chain or thruster count
  /// (allocates then, not in the loop), and cleared. With log_every 1 the rows equal those of
  /// `uvms-rt --mode lockstep` bit for bit (the same control() and actuate()).
  /// Throws DivergenceError at the first period that is not ok() (its number counted from 1),
  /// with `log` holding the rows of the periods before it and the plant at its last finite state.
  void run(Eigen::Index n_steps, CycleLog& log, int log_every = 1) {
    if (n_steps < 0) detail::fail("n_steps", "must be >= 0", std::to_string(n_steps));
    if (log_every < 1) detail::fail("log_every", "must be >= 1", std::to_string(log_every));
    const int n = sim_.model().n_links();
    const int m = thr_.active() ? thr_.size() : 0;
    const Eigen::Index rows = n_steps / log_every + (n_steps % log_every != 0 ? 1 : 0);
    if (log.n_links() != n || log.n_thrusters() != m || log.capacity() < rows)
      log = CycleLog(n, rows, m);
    log.clear();
    const CycleTiming timing;
    for (Eigen::Index k = 0; k < n_steps; ++k) {
      x_read_ = sim_.state();  // same sizes: no allocation
      const double t = sim_.time();
      control(x_read_, t);
      const bool logged = k % log_every == 0;
      if (logged) {
        // with thrusters, the stage after the faults due at t
        const AllocationReport* report = thr_.active() ? &thr_.report() : nullptr;
        log.record(CycleRecord{t, x_read_, ref_, track_end_effector(x_read_), ik_.desired(),
                               h0_cmd_, tau_cmd_, ctrl_, timing, report});
      }
      const Vector6 h0 = h0_cmd_;
      const StepStatus s = actuate(h0, tau_cmd_);
      if (!s.ok()) {
        if (logged) log.drop_last();  // the period did not complete
        throw sim_.divergence_error(s, k + 1, "closed loop", "control period");
      }
    }
  }

  /// The end-effector of state x (the plant's forward kinematics) against the reference of the
  /// last control(): what a log row records with the state read. When the plant's kinematics
  /// are the controller's (decided at construction) and x is the state the last control()
  /// gave the controller (same q and Q₀: no sensor fault), the controller's joint transforms
  /// are composed instead of recomputed (the same numbers, bit for bit). No allocation.
  const EndEffectorTracking& track_end_effector(const State& x) noexcept {
    if (same_kinematics_ && x.q == ctrl_q_ && x.Q0 == ctrl_Q0_)
      ee_.track(sim_.model(), ee_data_, x, ctrl_, ref_);
    else
      ee_.track(sim_.model(), ee_data_, x, ref_);
    return ee_;
  }

  /// Whether the plant's and the controller's models have the same kinematics (joints' DH
  /// parameters and types, mount, tool), exactly: then the controller's joint transforms are
  /// the plant's.
  [[nodiscard]] static bool same_kinematics(const ChainParameters& a, const ChainParameters& b) {
    const auto same = [](const Transform& x, const Transform& y) {
      return x.R == y.R && x.r == y.r;
    };
    if (a.joints.size() != b.joints.size() || !same(a.mount, b.mount) || !same(a.tool, b.tool))
      return false;
    for (std::size_t i = 0; i < a.joints.size(); ++i) {
      const JointParameters& p = a.joints[i];
      const JointParameters& q = b.joints[i];
      if (p.type != q.type || p.a != q.a || p.alpha != q.alpha || p.d != q.d || p.theta != q.theta)
        return false;
    }
    return true;
  }
  [[nodiscard]] bool same_kinematics() const noexcept { return same_kinematics_; }

  /// End-effector tracking error of the plant's current state against the reference at the
  /// current time, as a log row has them (e_p = p_d,e − p_e inertial, e_o = ε of Q_e⁻¹ ⊗ Q_d,e):
  /// after run(), the final errors (the state after the last period is no row of its log).
  void end_effector_error(Vector3& e_p, Vector3& e_o) {
    EndEffectorTracking ee;
    ee.track(sim_.model(), ee_data_, sim_.state(), traj_.evaluate(sim_.time()));
    e_p = ee.e_p;
    e_o = ee.e_o;
  }

  /// End-effector pose of the plant's current state.
  [[nodiscard]] Pose end_effector_pose() {
    EndEffectorTracking ee;
    ee.track(sim_.model(), ee_data_, sim_.state(), ref_);
    return Pose{ee.p, ee.Q};
  }

  [[nodiscard]] Simulator& simulator() noexcept { return sim_; }
  [[nodiscard]] AdaptiveController& controller() noexcept { return ctrl_; }
  [[nodiscard]] InverseKinematics& inverse_kinematics() noexcept { return ik_; }
  [[nodiscard]] const WaypointTrajectory& trajectory() const noexcept { return traj_; }
  [[nodiscard]] const PoseReference& reference() const noexcept { return ref_; }
  [[nodiscard]] double dt() const noexcept { return dt_; }
  [[nodiscard]] double time() const noexcept { return sim_.time(); }

 private:
  static double check_dt(double dt) {
    detail::require_positive("dt_control", dt);
    return dt;
  }
  static int check_substeps(int s) {
    if (s < 1) detail::fail("plant_substeps", "must be >= 1", std::to_string(s));
    return s;
  }

  /// The clock of control(x, t): no timing.
  struct NoClock {
    [[nodiscard]] static std::int64_t now() noexcept { return 0; }
  };

  Simulator sim_;
  AdaptiveController ctrl_;
  InverseKinematics ik_;
  WaypointTrajectory traj_;
  PoseReference ref_;
  double dt_;
  int substeps_;
  State x_read_;          // run(): the state read at the start of a period
  ChainData ee_data_;     // the end-effector's forward kinematics of a logged state
  bool same_kinematics_;  // plant's kinematics = controller's
  VectorX ctrl_q_;        // q and Q₀ of the controller's last state
  Vector4 ctrl_Q0_ = Vector4::Constant(std::numeric_limits<double>::quiet_NaN());
  EndEffectorTracking ee_;
  Vector6 h0_cmd_ = Vector6::Zero();
  VectorX tau_cmd_;
  FaultInjector faults_;
  ThrusterLoop thr_;
};

}  // namespace uvms
