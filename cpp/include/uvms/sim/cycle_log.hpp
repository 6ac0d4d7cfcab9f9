#pragma once
/// @file
/// The per-cycle log: one row per control cycle, what the controller saw and did in it. One
/// schema for every writer: `ClosedLoop::run` (Python `ClosedLoop.run`, `uvms run`, the case
/// study, the fault table, the campaigns) and the RT cycle of `uvms-rt` (rt/cycle.hpp) fill the
/// same columns from the same table, kCycleColumns below, which declares each column once: its
/// name, its width per row, its unit, its dtype and how it is read from a CycleRecord. Adding a
/// column is one entry there.
///
/// Row k is control period k as the controller met it: the state read at the start of the
/// period (plant time t = k·dt), the reference at t, the end-effector pose of that state and its
/// error against that reference, the inverse kinematics' output, the command sent for the period
/// and θ̂ after the period's update. The state after the last period is no row: read it from the
/// loop after the run (ClosedLoop::end_effector_error(), the final errors of a run).
///
/// Storage is preallocated (STYLE.md §5): record() copies a row into fixed-capacity buffers
/// without allocation; when a run has more cycles than the capacity, the oldest rows are
/// overwritten (a ring) and the retained rows are read back in chronological order.
/// The file (io/npz.hpp, written after the loop) is an NPZ that `numpy.load` reads: one array
/// per column, (N,) or (N, width), plus `meta`, a JSON string (the schema, the writer's
/// figures); reader `uvms.read_log(path)`.
///
/// With thrusters (sim/thruster_loop.hpp) a row also carries what the allocator did in the
/// cycle (control/allocation.hpp's AllocationReport): the thrust command per thruster, the
/// achieved wrench B u, the unallocated part h₀ − B u, the limited thrusters and degrees of
/// freedom, the iterations and the convergence, and the allocation's compute time. These
/// columns exist only in a log made for m > 0 thrusters: the log of the ideal 6-DOF actuator
/// (the paper's case) has exactly the columns it had without them.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/allocation.hpp"
#include "uvms/control/reference.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Per-cycle flags of the log.
enum CycleFlags : std::int64_t {
  kFlagSafeCommand = 1,   ///< the safe command (zero wrench and torques) was sent
  kFlagStateMissing = 2,  ///< no state arrived in time (lost or late packet)
  kFlagStaleState = 4,    ///< the controller ran on the previous state
};

/// Timings of one cycle [ns] and its flags (zero where nothing is measured: lockstep, Python).
struct CycleTiming {
  std::int64_t controller_ns = 0;
  std::int64_t plant_ns = 0;
  std::int64_t wakeup_latency_ns = 0;
  std::int64_t period_ns = 0;
  std::int64_t flags = 0;
  std::int64_t allocation_ns = 0;  ///< with thrusters: the allocator's compute time
};

/// The end-effector of a state read against the reference at its time: the pose of frame n+1
/// (p_e inertial, Q_e = [η, ε]) and the tracking errors e_p = p_d,e − p_e (inertial) and
/// e_o = ε of Q_e⁻¹ ⊗ Q_d,e, the errors the paper's Figs. 1-2 plot.
struct EndEffectorTracking {
  Vector3 p = Vector3::Zero();
  Vector4 Q = Vector4(1.0, 0.0, 0.0, 0.0);
  Vector3 e_p = Vector3::Zero();
  Vector3 e_o = Vector3::Zero();

  /// From the forward kinematics (1) of x on `model` (the plant's), in `data`. No allocation.
  void track(const ChainModel& model, ChainData& data, const State& x,
             const PoseReference& ref) noexcept {
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    errors(data.T_W[model.n_links() + 1], ref);
  }

  /// The same from the rotation R₀ and joint transforms X^{i−1}_i that `ctrl` computed for the
  /// state x (its last compute() was at x.q and x.Q0), when `ctrl`'s model has the kinematics of
  /// `model` (same joints' DH parameters, mount and tool): the frames composed as
  /// forward_kinematics composes them, so equal to track() bit for bit, without the joint
  /// transforms' sines and cosines. No allocation.
  void track(const ChainModel& model, ChainData& data, const State& x,
             const AdaptiveController& ctrl, const PoseReference& ref) noexcept {
    const int n = model.n_links();
    data.T_W[0].R = ctrl.body_rotation(0);
    data.T_W[0].r = x.p0_W;
    for (int i = 1; i <= n; ++i)
      detail::compose(data.T_W[i - 1], ctrl.joint_transform(i), data.T_W[i]);
    detail::compose(data.T_W[n], model.parameters().tool, data.T_W[n + 1]);
    errors(data.T_W[n + 1], ref);
  }

 private:
  void errors(const Transform& T, const PoseReference& ref) noexcept {
    p = T.r;
    Q = rotation_to_quat(T.R);
    e_p = ref.p - p;
    e_o = quat_error(Q, ref.Q).tail<3>();
  }
};

/// What one cycle saw and did: the state read at plant time t, the end-effector reference at t,
/// the end-effector pose of the state read and its errors, the inverse kinematics' output, the
/// command sent (after saturation and safety), the controller after its update, the timings, and
/// with thrusters the allocator's report of the cycle (null for the ideal layout; its thrusts are
/// the ones sent).
struct CycleRecord {
  double t;
  const State& x;
  const PoseReference& ref;
  const EndEffectorTracking& ee;
  const Desired& desired;
  const Vector6& h0;
  const VectorX& tau;
  const AdaptiveController& controller;
  const CycleTiming& timing;
  const AllocationReport* allocation;
};

/// One column of the log. Its width per row is fixed + per_link·n + per_body·(n+1) +
/// per_thruster·m for a chain of n links and m thrusters; `scalar` columns (width 1) are stored
/// as (N,), the others as (N, width). A `thrusters` column exists only in a log with m > 0.
struct LogColumn {
  enum Type { kFloat64, kInt64 };
  const char* name;
  int fixed, per_link, per_body, per_thruster;
  bool thrusters;
  bool scalar;
  Type type;
  const char* unit;
  /// Depends on the run's timing (wall clock, lost packets), not on its numbers: excluded when
  /// two runs are compared bit for bit.
  bool timing;
  const char* doc;
  void (*f8)(const CycleRecord&, double*);        ///< kFloat64: write the row's width values
  void (*i8)(const CycleRecord&, std::int64_t*);  ///< kInt64: write the row's width values

  [[nodiscard]] constexpr int width(int n_links, int n_thrusters = 0) const noexcept {
    return fixed + per_link * n_links + per_body * (n_links + 1) + per_thruster * n_thrusters;
  }
  /// Whether the column is in a log for m thrusters.
  [[nodiscard]] constexpr bool present(int n_thrusters) const noexcept {
    return !thrusters || n_thrusters > 0;
  }
  /// NumPy's dtype string.
  [[nodiscard]] constexpr const char* dtype() const noexcept {
    return type == kFloat64 ? "<f8" : "<i8";
  }
};

namespace detail {
template <typename D>
inline void put(double* p, const Eigen::MatrixBase<D>& v) noexcept {
  for (Eigen::Index k = 0; k < v.size(); ++k) p[k] = v(k);
}
constexpr LogColumn f8_column(const char* name, int fixed, int per_link, int per_body,
                              const char* unit, const char* doc,
                              void (*f)(const CycleRecord&, double*)) {
  return {name,
          fixed,
          per_link,
          per_body,
          0,
          false,
          fixed == 1 && per_link == 0 && per_body == 0,
          LogColumn::kFloat64,
          unit,
          false,
          doc,
          f,
          nullptr};
}
constexpr LogColumn i8_column(const char* name, const char* unit, bool timing, const char* doc,
                              void (*f)(const CycleRecord&, std::int64_t*)) {
  return {name, 1, 0, 0, 0, false, true, LogColumn::kInt64, unit, timing, doc, nullptr, f};
}
/// A column of the allocator's report (present with thrusters only): width fixed + m.
constexpr LogColumn thruster_f8_column(const char* name, int fixed, int per_thruster,
                                       const char* unit, const char* doc,
                                       void (*f)(const CycleRecord&, double*)) {
  return {name, fixed, 0,   0, per_thruster, true, false, LogColumn::kFloat64,
          unit, false, doc, f, nullptr};
}
constexpr LogColumn thruster_i8_column(const char* name, const char* unit, bool timing,
                                       const char* doc,
                                       void (*f)(const CycleRecord&, std::int64_t*)) {
  return {name, 1, 0, 0, 0, true, true, LogColumn::kInt64, unit, timing, doc, nullptr, f};
}
}  // namespace detail

/// The columns of the per-cycle log, in file order (a new column: one more entry here; a new
/// quantity it reads: one more member of CycleRecord, filled where the record is made).
inline constexpr std::array kCycleColumns{
    detail::f8_column("t", 1, 0, 0, "s", "plant time of the state read",
                      [](const CycleRecord& r, double* p) { *p = r.t; }),
    detail::f8_column("p0_W", 3, 0, 0, "m", "vehicle position, inertial (state read)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.x.p0_W); }),
    detail::f8_column("Q0", 4, 0, 0, "1", "vehicle attitude [eta, eps] (state read)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.x.Q0); }),
    detail::f8_column("nu0", 6, 0, 0, "m/s, rad/s", "vehicle twist, body frame (state read)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.x.nu0); }),
    detail::f8_column("q", 0, 1, 0, "rad | m", "joint positions (state read)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.x.q); }),
    detail::f8_column("qdot", 0, 1, 0, "rad/s | m/s", "joint velocities (state read)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.x.qdot); }),
    detail::f8_column("p_ref", 3, 0, 0, "m", "end-effector position reference at t",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.ref.p); }),
    detail::f8_column("Q_ref", 4, 0, 0, "1", "end-effector attitude reference at t [eta, eps]",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.ref.Q); }),
    detail::f8_column("p_e", 3, 0, 0, "m", "end-effector position, inertial (state read)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.ee.p); }),
    detail::f8_column("Q_e", 4, 0, 0, "1", "end-effector attitude [eta, eps] (state read)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.ee.Q); }),
    detail::f8_column("e_p", 3, 0, 0, "m", "end-effector position error p_ref - p_e, inertial",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.ee.e_p); }),
    detail::f8_column("e_o", 3, 0, 0, "1",
                      "end-effector orientation error: eps of Q_e^-1 * Q_ref (Figs. 1-2)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.ee.e_o); }),
    detail::f8_column("q_d", 0, 1, 0, "rad | m", "desired joints (inverse kinematics)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.desired.q); }),
    detail::f8_column("qdot_d", 0, 1, 0, "rad/s | m/s", "desired joint rates (inverse kinematics)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.desired.qdot); }),
    detail::f8_column("h0", 6, 0, 0, "N, N m", "vehicle wrench sent, Eq. (18), body frame",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.h0); }),
    detail::f8_column("tau", 0, 1, 0, "N m | N", "joint torques sent, Eq. (17)",
                      [](const CycleRecord& r, double* p) { detail::put(p, r.tau); }),
    detail::f8_column("theta_hat", 0, 0, kParamsPerBody, "per Eq. (14)",
                      "theta_hat of every body after the update, body-major",
                      [](const CycleRecord& r, double* p) {
                        for (int i = 0; i < r.controller.model().n_bodies(); ++i)
                          detail::put(p + kParamsPerBody * i, r.controller.body(i).theta_hat());
                      }),
    // with thrusters (CycleRecord::allocation is then set; CycleLog::record() writes zeros
    // where it is null)
    detail::thruster_f8_column(
        "thrust", 0, 1, "N", "thrust command per thruster (allocated; zeros: safe command)",
        [](const CycleRecord& r, double* p) { detail::put(p, r.allocation->thrust); }),
    detail::thruster_f8_column(
        "h0_achieved", 6, 0, "N, N m", "achieved wrench B u of the thrust commands, body frame",
        [](const CycleRecord& r, double* p) { detail::put(p, r.allocation->achieved); }),
    detail::thruster_f8_column(
        "h0_unallocated", 6, 0, "N, N m", "unallocated part h0 - B u of the demand, body frame",
        [](const CycleRecord& r, double* p) { detail::put(p, r.allocation->unallocated); }),
    detail::thruster_i8_column(
        "thrusters_limited", "bits", false, "bit i: thruster i at a limit",
        [](const CycleRecord& r, std::int64_t* p) { *p = r.allocation->thrusters_limited; }),
    detail::thruster_i8_column(
        "dofs_limited", "bits", false, "bit k: degree of freedom k of h0 short by the limits",
        [](const CycleRecord& r, std::int64_t* p) { *p = r.allocation->dofs_limited; }),
    detail::thruster_i8_column(
        "alloc_iterations", "1", false, "active-set iterations (0: the pseudo-inverse)",
        [](const CycleRecord& r, std::int64_t* p) { *p = r.allocation->iterations; }),
    detail::thruster_i8_column(
        "alloc_converged", "1", false, "1: converged, 0: stopped at the iteration cap",
        [](const CycleRecord& r, std::int64_t* p) { *p = r.allocation->converged ? 1 : 0; }),
    detail::i8_column("controller_ns", "ns", true, "controller compute time",
                      [](const CycleRecord& r, std::int64_t* p) { *p = r.timing.controller_ns; }),
    detail::i8_column("plant_ns", "ns", true, "plant compute time for the last command",
                      [](const CycleRecord& r, std::int64_t* p) { *p = r.timing.plant_ns; }),
    detail::i8_column(
        "wakeup_latency_ns", "ns", true, "wake-up time minus deadline",
        [](const CycleRecord& r, std::int64_t* p) { *p = r.timing.wakeup_latency_ns; }),
    detail::i8_column("period_ns", "ns", true, "wake-up time minus the previous one",
                      [](const CycleRecord& r, std::int64_t* p) { *p = r.timing.period_ns; }),
    detail::i8_column("flags", "bits", true,
                      "bit 0 safe command sent, 1 state missing, 2 stale state (CycleFlags)",
                      [](const CycleRecord& r, std::int64_t* p) { *p = r.timing.flags; }),
    detail::thruster_i8_column(
        "allocation_ns", "ns",
        true, "allocator compute time (within controller_ns)",
        [](const CycleRecord& r, std::int64_t* p) { *p = r.timing.allocation_ns; }),
};

/// Index of the column called `name` in kCycleColumns, or -1.
constexpr int cycle_column_index(const char* name) {
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    const char* a = kCycleColumns[c].name;
    const char* b = name;
    while (*a != '\0' && *a == *b) ++a, ++b;
    if (*a == *b) return static_cast<int>(c);
  }
  return -1;
}

/// The schema as JSON for chain size n and m thrusters: [{"name", "shape": [] or [width],
/// "unit", "dtype", "timing", "doc"}, ...] in file order (written into every log's meta); the
/// thruster columns only for m > 0.
inline std::string cycle_log_schema_json(int n_links, int n_thrusters = 0) {
  std::string s = "[";
  bool first = true;
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    const LogColumn& col = kCycleColumns[c];
    if (!col.present(n_thrusters)) continue;
    s += std::string(first ? "" : ", ") + "{\"name\": \"" + col.name + "\", \"shape\": [" +
         (col.scalar ? "" : std::to_string(col.width(n_links, n_thrusters))) + "], \"unit\": \"" +
         col.unit + "\", \"dtype\": \"" + col.dtype() +
         "\", \"timing\": " + (col.timing ? "true" : "false") + ", \"doc\": \"" + col.doc + "\"}";
    first = false;
  }
  return s + "]";
}

/// The preallocated rows of a run (a ring of `capacity` rows), one buffer per column laid out
/// as its file array (row-major N × width). A column absent for the log's thrusters
/// (present(c) false) has width 0 and no storage.
class CycleLog {
 public:
  CycleLog() : CycleLog(0, 1) {}
  /// @param n_links  chain size; @param capacity  rows kept (≥ 1); @param n_thrusters  m,
  /// 0 for the ideal layout (no thruster columns), at most kMaxThrusters
  CycleLog(int n_links, std::int64_t capacity, int n_thrusters = 0)
      : n_(n_links),
        m_(std::clamp(n_thrusters, 0, kMaxThrusters)),
        cap_(std::max<std::int64_t>(capacity, 1)) {
    std::size_t nf = 0, ni = 0;
    for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
      const LogColumn& col = kCycleColumns[c];
      present_[c] = col.present(m_);
      const auto w = static_cast<std::size_t>(present_[c] ? col.width(n_, m_) : 0);
      width_[c] = static_cast<int>(w);
      offset_[c] = col.type == LogColumn::kFloat64 ? nf : ni;
      (col.type == LogColumn::kFloat64 ? nf : ni) += w * static_cast<std::size_t>(cap_);
    }
    f_.assign(nf, 0.0);
    i_.assign(ni, 0);
  }

  [[nodiscard]] int n_links() const noexcept { return n_; }
  /// m: the thrusters of the run (0: the ideal layout, no thruster columns).
  [[nodiscard]] int n_thrusters() const noexcept { return m_; }
  /// Whether column c is in this log (the thruster columns: only for m > 0).
  [[nodiscard]] bool present(std::size_t c) const noexcept { return present_[c]; }
  [[nodiscard]] std::int64_t capacity() const noexcept { return cap_; }
  /// Rows recorded since the start or the last clear() (may exceed the capacity).
  [[nodiscard]] std::int64_t recorded() const noexcept { return count_; }
  /// Rows retained: min(recorded, capacity).
  [[nodiscard]] std::int64_t size() const noexcept { return std::min(count_, cap_); }
  /// Width of column c for this log's chain and thrusters (0: absent).
  [[nodiscard]] int width(std::size_t c) const noexcept { return width_[c]; }

  /// Append one cycle's row (overwrites the oldest when full); the thruster columns from
  /// r.allocation (zeros when it is null). No allocation, no exception.
  void record(const CycleRecord& r) noexcept {
    const std::int64_t slot = count_ % cap_;
    for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
      if (!present_[c]) continue;
      const LogColumn& col = kCycleColumns[c];
      const std::int64_t at = slot * width_[c];
      if (col.thrusters && (r.allocation == nullptr || r.allocation->thrust.size() != m_)) {
        if (col.type == LogColumn::kFloat64)
          std::fill_n(f_.data() + offset_[c] + at, width_[c], 0.0);
        else
          std::fill_n(i_.data() + offset_[c] + at, width_[c], std::int64_t{0});
      } else if (col.type == LogColumn::kFloat64)
        col.f8(r, f_.data() + offset_[c] + at);
      else
        col.i8(r, i_.data() + offset_[c] + at);
    }
    ++count_;
  }
  /// Forget the last row recorded (e.g. the row of a period that diverged). No allocation.
  void drop_last() noexcept {
    if (count_ > 0) --count_;
  }
  void clear() noexcept { count_ = 0; }

  /// The retained rows of column c, chronological, row-major, into `out` (size() × width(c)
  /// values of the column's type T: double or std::int64_t). No allocation.
  template <typename T>
  void copy_column(std::size_t c, T* out) const noexcept {
    const auto w = static_cast<std::size_t>(width_[c]);
    const std::int64_t N = size();
    if (w == 0 || N == 0) return;  // nothing to copy (an absent column has no storage)
    const T* base = data<T>() + offset_[c];
    const std::int64_t start = count_ > cap_ ? count_ % cap_ : 0;
    const auto first = static_cast<std::size_t>(std::min(N, cap_ - start));
    std::memcpy(out, base + static_cast<std::size_t>(start) * w, sizeof(T) * first * w);
    std::memcpy(out + first * w, base, sizeof(T) * (static_cast<std::size_t>(N) - first) * w);
  }
  /// The retained rows of column c (allocates: after the loop).
  template <typename T>
  [[nodiscard]] std::vector<T> column(std::size_t c) const {
    std::vector<T> v(static_cast<std::size_t>(size() * width_[c]));
    copy_column(c, v.data());
    return v;
  }
  /// The retained rows of float column `name` as a size() × width matrix (allocates: after
  /// the loop). An absent column gives size() × 0; a name that is no float column, 0 × 0.
  [[nodiscard]] MatrixXr matrix(const char* name) const {
    const int c = cycle_column_index(name);
    if (c < 0 || kCycleColumns[static_cast<std::size_t>(c)].type != LogColumn::kFloat64)
      return MatrixXr();
    const auto col = static_cast<std::size_t>(c);
    MatrixXr m(size(), width_[col]);
    copy_column(col, m.data());
    return m;
  }
  /// Value k (chronological row, component j) of float column c.
  [[nodiscard]] double at(std::size_t c, std::int64_t k, int j = 0) const noexcept {
    const std::int64_t start = count_ > cap_ ? count_ % cap_ : 0;
    return f_[offset_[c] + static_cast<std::size_t>(((start + k) % cap_) * width_[c] + j)];
  }

 private:
  template <typename T>
  [[nodiscard]] const T* data() const noexcept {
    if constexpr (std::is_same_v<T, double>)
      return f_.data();
    else
      return i_.data();
  }

  int n_;
  int m_;
  std::int64_t cap_;
  std::int64_t count_ = 0;
  std::array<int, kCycleColumns.size()> width_{};
  std::array<std::size_t, kCycleColumns.size()> offset_{};
  std::array<bool, kCycleColumns.size()> present_{};
  std::vector<double> f_;
  std::vector<std::int64_t> i_;
};

}  // namespace uvms
