#pragma once
/// @file
/// Preallocated telemetry of the RT loop (STYLE.md §5): a fixed-capacity struct of arrays filled
/// once per cycle without allocation, written to a file after the loop. When a run has more
/// cycles than the capacity, the oldest rows are overwritten (a ring); the file holds the
/// retained rows in chronological order.
///
/// Per cycle k (what the controller saw and did in that cycle):
///   t            plant time of the state read (1)            [s]
///   p0_W, Q0, nu0, q, qdot   the state read (3, 4, 6, n, n)
///   p_ref, Q_ref the end-effector reference at t (3, 4)
///   q_d, qdot_d  the inverse kinematics' output (n, n)
///   h0, tau      the command sent, after saturation / safety (6, n)
///   theta_hat    θ̂ of every body after the update, body-major (9(n+1))
///   controller_ns, plant_ns, wakeup_latency_ns, period_ns   timings (int64) [ns]
///   flags        bit 0 safe command sent, 1 state missing (lost/late packet), 2 stale state
///
/// File format (little-endian), version 1:
///   bytes 0-7   magic "UVMSRTLG"
///   bytes 8-11  uint32 H: length of the header
///   next H      UTF-8 JSON: {"format": "uvms-rt-log", "version": 1, "rows": N, "n_links": n,
///               "columns": [{"name": ..., "dtype": "<f8" | "<i8", "width": w}, ...],
///               "meta": {...}}
///   then, for each column in header order, N × w values (row-major) of its dtype.
/// Reader: uvms.read_rt_log(path) (python/uvms/rt_log.py), which also writes the format.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/types.hpp"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the RT log is written little-endian");

namespace uvms::rt {

/// Per-cycle flags of the log.
enum CycleFlags : std::int64_t {
  kFlagSafeCommand = 1,   ///< the safe command (zero wrench and torques) was sent
  kFlagStateMissing = 2,  ///< no state arrived in time (lost or late packet)
  kFlagStaleState = 4,    ///< the controller ran on the previous state
};

/// Timings of one cycle [ns].
struct CycleTiming {
  std::int64_t controller_ns = 0;
  std::int64_t plant_ns = 0;
  std::int64_t wakeup_latency_ns = 0;
  std::int64_t period_ns = 0;
  std::int64_t flags = 0;
};

class RingLog {
 public:
  struct Column {
    std::string name;
    int width;
  };

  /// @param n_links   chain size; @param capacity  rows kept (≥ 1)
  RingLog(int n_links, std::int64_t capacity)
      : n_(n_links), cap_(std::max<std::int64_t>(capacity, 1)) {
    const int n = n_links;
    dcols_ = {{"t", 1},
              {"p0_W", 3},
              {"Q0", 4},
              {"nu0", 6},
              {"q", n},
              {"qdot", n},
              {"p_ref", 3},
              {"Q_ref", 4},
              {"q_d", n},
              {"qdot_d", n},
              {"h0", 6},
              {"tau", n},
              {"theta_hat", kParamsPerBody * (n + 1)}};
    icols_ = {{"controller_ns", 1},
              {"plant_ns", 1},
              {"wakeup_latency_ns", 1},
              {"period_ns", 1},
              {"flags", 1}};
    dwidth_ = 0;
    for (const Column& c : dcols_) dwidth_ += c.width;
    d_.assign(static_cast<std::size_t>(cap_ * dwidth_), 0.0);
    i_.assign(static_cast<std::size_t>(cap_ * kInts), 0);
  }

  [[nodiscard]] std::int64_t capacity() const noexcept { return cap_; }
  /// Rows recorded since the start (may exceed the capacity).
  [[nodiscard]] std::int64_t recorded() const noexcept { return count_; }
  /// Rows retained (min(recorded, capacity)).
  [[nodiscard]] std::int64_t size() const noexcept { return std::min(count_, cap_); }
  [[nodiscard]] int n_links() const noexcept { return n_; }

  /// One cycle's row. No allocation, no exception.
  void record(double t, const State& x, const PoseReference& ref, const Desired& d,
              const Vector6& h0, const VectorX& tau, const AdaptiveController& ctrl,
              const CycleTiming& timing) noexcept {
    const std::int64_t r = count_ % cap_;
    double* p = d_.data() + r * dwidth_;
    *p++ = t;
    p = put(p, x.p0_W);
    p = put(p, x.Q0);
    p = put(p, x.nu0);
    p = put(p, x.q);
    p = put(p, x.qdot);
    p = put(p, ref.p);
    p = put(p, ref.Q);
    p = put(p, d.q);
    p = put(p, d.qdot);
    p = put(p, h0);
    p = put(p, tau);
    for (int i = 0; i < ctrl.model().n_bodies(); ++i) p = put(p, ctrl.body(i).theta_hat());
    std::int64_t* q = i_.data() + r * kInts;
    q[0] = timing.controller_ns;
    q[1] = timing.plant_ns;
    q[2] = timing.wakeup_latency_ns;
    q[3] = timing.period_ns;
    q[4] = timing.flags;
    ++count_;
  }

  /// The retained values of integer column c (0 controller_ns, 1 plant_ns, 2 wakeup_latency_ns,
  /// 3 period_ns, 4 flags) in chronological order (allocates: after the loop).
  [[nodiscard]] std::vector<std::int64_t> int_column(int c) const {
    std::vector<std::int64_t> v;
    v.reserve(static_cast<std::size_t>(size()));
    for (std::int64_t k = 0; k < size(); ++k) v.push_back(i_[row_index(k) * kInts + c]);
    return v;
  }
  /// Row k (chronological) of the double block: pointer to its dwidth() values.
  [[nodiscard]] const double* row(std::int64_t k) const noexcept {
    return d_.data() + row_index(k) * dwidth_;
  }
  [[nodiscard]] int dwidth() const noexcept { return dwidth_; }
  [[nodiscard]] const std::vector<Column>& double_columns() const noexcept { return dcols_; }

  /// Write the retained rows in the format of @file; `meta_json` is a JSON object text.
  void write(const std::string& path, const std::string& meta_json = "{}") const {
    const std::int64_t N = size();
    std::string h = "{\"format\": \"uvms-rt-log\", \"version\": 1, \"rows\": " + std::to_string(N) +
                    ", \"n_links\": " + std::to_string(n_) + ", \"columns\": [";
    bool first = true;
    for (const Column& c : dcols_) {
      h += std::string(first ? "" : ", ") + "{\"name\": \"" + c.name +
           "\", \"dtype\": \"<f8\", \"width\": " + std::to_string(c.width) + "}";
      first = false;
    }
    for (const Column& c : icols_)
      h += ", {\"name\": \"" + c.name + "\", \"dtype\": \"<i8\", \"width\": 1}";
    h += "], \"meta\": " + meta_json + "}";
    std::ofstream out(path, std::ios::binary);
    if (!out) throw std::runtime_error(path + ": cannot write the log");
    out.write("UVMSRTLG", 8);
    const auto hl = static_cast<std::uint32_t>(h.size());
    out.write(reinterpret_cast<const char*>(&hl), 4);
    out.write(h.data(), static_cast<std::streamsize>(h.size()));
    std::vector<double> buf;
    int off = 0;
    for (const Column& c : dcols_) {
      buf.resize(static_cast<std::size_t>(N * c.width));
      for (std::int64_t k = 0; k < N; ++k)
        std::memcpy(buf.data() + k * c.width, row(k) + off, sizeof(double) * c.width);
      out.write(reinterpret_cast<const char*>(buf.data()),
                static_cast<std::streamsize>(buf.size() * sizeof(double)));
      off += c.width;
    }
    for (int c = 0; c < kInts; ++c) {
      const std::vector<std::int64_t> v = int_column(c);
      out.write(reinterpret_cast<const char*>(v.data()),
                static_cast<std::streamsize>(v.size() * sizeof(std::int64_t)));
    }
    if (!out) throw std::runtime_error(path + ": error while writing the log");
  }

 private:
  static constexpr int kInts = 5;

  template <typename D>
  static double* put(double* p, const Eigen::MatrixBase<D>& v) noexcept {
    for (Eigen::Index k = 0; k < v.size(); ++k) *p++ = v(k);
    return p;
  }
  [[nodiscard]] std::int64_t row_index(std::int64_t k) const noexcept {
    const std::int64_t start = count_ > cap_ ? count_ % cap_ : 0;
    return (start + k) % cap_;
  }

  int n_;
  std::int64_t cap_;
  std::int64_t count_ = 0;
  int dwidth_ = 0;
  std::vector<Column> dcols_, icols_;
  std::vector<double> d_;
  std::vector<std::int64_t> i_;
};

}  // namespace uvms::rt
