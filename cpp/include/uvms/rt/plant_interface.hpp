#pragma once
/// @file
/// The plant boundary of the RT loop: one small interface (read the state, write the command) so
/// that a vehicle's driver can be added without touching the controller. Two implementations:
/// SimulatorPlant (the in-process simulator: software in the loop) and UdpPlant (an external
/// plant on the loopback interface, e.g. `uvms plant-server`).
///
/// UDP protocol, version 2. Every datagram is little-endian and packed:
///   header (20 bytes): char magic[4] = "UVMS"; uint16 version = 2; uint16 type;
///                      uint32 n_links; uint64 seq
///   type 1 HELLO   client → server: uint32 n_thrusters (m; 0: the ideal 6-DOF actuator).
///                  The server checks version, n_links and m against its scenario: equal, it
///                  resets the plant to its initial state and answers STATE seq 0; otherwise
///                  it answers ERROR.
///   type 2 STATE   server → client: float64 t, p0_W[3], Q0[4] (η, ε), nu0[6], q[n], qdot[n];
///                  int64 plant_ns (the server's compute time for the last command). seq = the
///                  number of commands applied = the cycle this state is for.
///   type 3 COMMAND client → server: float64 h0[6], tau[n], thrust[m]; uint64 flags (bit 0:
///                  safe command). The server applies it for one control period and answers
///                  STATE seq + 1: with thrusters (m > 0) the vehicle is pushed by the
///                  thruster model's wrench of the thrust commands (h0 is then informative),
///                  otherwise by h0. A COMMAND of another length is answered with ERROR.
///   type 4 BYE     client → server, no body: the run is over.
///   type 5 ERROR   server → client: the reason as UTF-8 text (any header version: a client
///                  of another version reads it too); handshake() throws it.
/// A STATE whose seq is not the cycle being read is discarded (counted late if older); when
/// none arrives within the receive timeout, read_state() returns false and the loop sends the
/// safe command for that cycle (and its watchdog stops the run if this persists).

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/model/chain.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/rt/fixed_rate_loop.hpp"
#include "uvms/sim/simulator.hpp"
#include "uvms/sim/thruster_loop.hpp"
#include "uvms/types.hpp"

namespace uvms::rt {

/// The plant as the controller sees it. Implementations allocate nothing in read/write.
class PlantInterface {
 public:
  virtual ~PlantInterface() = default;
  /// The state for cycle `cycle` into x (sized for the chain) and its time t [s]. Returns false
  /// when no fresh state is available (x and t are left unchanged).
  virtual bool read_state(std::int64_t cycle, State& x, double& t) noexcept = 0;
  /// Send the command of cycle `cycle` (already saturated); `safe` marks the safe command.
  /// `thrust`: with thrusters the allocated thrust per thruster [N], which then pushes the
  /// vehicle instead of h0 (zeros for the safe command); empty for the ideal actuator.
  virtual bool write_command(std::int64_t cycle, const Vector6& h0, const VectorX& tau,
                             const VectorT& thrust, bool safe) noexcept = 0;
  /// The plant's compute time for the last command [ns] (0 if unknown).
  [[nodiscard]] virtual std::int64_t plant_ns() const noexcept = 0;

 protected:
  PlantInterface() = default;
  PlantInterface(const PlantInterface&) = default;
  PlantInterface& operator=(const PlantInterface&) = default;
};

/// The in-process simulator: write_command() runs `substeps` simulator steps (the same code as
/// ClosedLoop::actuate()); with thrusters (an active ThrusterLoop, e.g. the ClosedLoop's) each
/// step gets the wrench of the plant's thruster model driven by the thrust commands received.
class SimulatorPlant final : public PlantInterface {
 public:
  SimulatorPlant(Simulator& sim, int substeps, ThrusterLoop* thrusters = nullptr) noexcept
      : sim_(sim),
        substeps_(substeps),
        thr_(thrusters != nullptr && thrusters->active() ? thrusters : nullptr) {}

  bool read_state(std::int64_t /*cycle*/, State& x, double& t) noexcept override {
    x.p0_W = sim_.state().p0_W;
    x.Q0 = sim_.state().Q0;
    x.nu0 = sim_.state().nu0;
    x.q = sim_.state().q;  // same size: no allocation
    x.qdot = sim_.state().qdot;
    t = sim_.time();
    return true;
  }
  bool write_command(std::int64_t /*cycle*/, const Vector6& h0, const VectorX& tau,
                     const VectorT& thrust, bool /*safe*/) noexcept override {
    const std::int64_t t0 = clock_.now();
    if (thr_ != nullptr && thrust.size() == thr_->size()) {
      for (int k = 0; k < substeps_; ++k)
        if (!sim_.step(thr_->plant_step(thrust, sim_.dt()), tau).ok()) break;
    } else {
      for (int k = 0; k < substeps_; ++k)
        if (!sim_.step(h0, tau).ok()) break;  // diverged: the simulator kept its last finite state
    }
    plant_ns_ = clock_.now() - t0;
    return true;
  }
  [[nodiscard]] std::int64_t plant_ns() const noexcept override { return plant_ns_; }

 private:
  Simulator& sim_;
  int substeps_;
  ThrusterLoop* thr_;
  MonotonicClock clock_;
  std::int64_t plant_ns_ = 0;
};

/// Counters of the UDP link.
struct UdpStats {
  std::int64_t states_received = 0;
  std::int64_t states_missing = 0;  ///< cycles whose state did not arrive in time
  std::int64_t states_late = 0;     ///< states that arrived after their cycle (discarded)
  std::int64_t bad_packets = 0;     ///< wrong magic/version/size/n_links
  std::int64_t commands_sent = 0;
  std::int64_t send_errors = 0;
};

/// An external plant over UDP on 127.0.0.1 (protocol in @file).
class UdpPlant final : public PlantInterface {
 public:
  static constexpr std::uint16_t kVersion = 2;
  static constexpr std::uint16_t kHello = 1, kState = 2, kCommand = 3, kBye = 4, kError = 5;
  static constexpr std::size_t kHeader = 20;

  /// Parse "udp://127.0.0.1:PORT" (loopback only); throws std::invalid_argument otherwise.
  static int port_from_url(const std::string& url) {
    const std::string prefix = "udp://127.0.0.1:";
    if (url.rfind(prefix, 0) != 0)
      throw std::invalid_argument("--plant: must be udp://127.0.0.1:PORT (loopback only) (got '" +
                                  url + "')");
    const std::string p = url.substr(prefix.size());
    if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos ||
        std::stoi(p) < 1 || std::stoi(p) > 65535)
      throw std::invalid_argument("--plant: port must be in [1, 65535] (got '" + p + "')");
    return std::stoi(p);
  }

  /// @param timeout_ns  how long read_state() waits for the cycle's state
  /// @param n_thrusters m: thrust commands per COMMAND (0: the ideal actuator, h0 only)
  UdpPlant(int port, int n_links, std::int64_t timeout_ns, int n_thrusters = 0)
      : n_(n_links), m_(n_thrusters), timeout_ns_(timeout_ns) {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const std::string err = std::strerror(errno);
      close(fd_);
      throw std::runtime_error("connect udp://127.0.0.1:" + std::to_string(port) + ": " + err);
    }
    state_size_ = kHeader + 8 * (1 + 3 + 4 + 6 + 2 * static_cast<std::size_t>(n_)) + 8;
    command_size_ = kHeader + 8 * (6 + static_cast<std::size_t>(n_ + m_)) + 8;
    rx_.assign(std::max<std::size_t>(state_size_ + 64, 2048), 0);
    tx_.assign(command_size_, 0);
  }
  ~UdpPlant() override {
    if (fd_ >= 0) close(fd_);
  }
  UdpPlant(const UdpPlant&) = delete;
  UdpPlant& operator=(const UdpPlant&) = delete;

  /// Send HELLO until STATE seq 0 arrives (before the loop); throws std::runtime_error after
  /// `wait_ns` without an answer, or with the server's reason when it answers ERROR (another
  /// protocol version, chain or thruster count). The state received is what read_state(0)
  /// returns.
  void handshake(std::int64_t wait_ns) {
    first_ = State(n_);
    const std::int64_t end = clock_.now() + wait_ns;
    while (clock_.now() < end) {
      header(tx_.data(), kHello, 0);
      const auto m = static_cast<std::uint32_t>(m_);
      std::memcpy(tx_.data() + kHeader, &m, 4);
      if (::send(fd_, tx_.data(), kHeader + 4, 0) < 0) ++stats_.send_errors;
      const std::int64_t until = std::min<std::int64_t>(end, clock_.now() + 100000000LL);
      in_handshake_ = true;
      const bool got = receive(0, first_, first_t_, until);
      in_handshake_ = false;
      if (got) {
        have_first_ = true;
        return;
      }
      if (!error_.empty())
        throw std::runtime_error("the plant at udp://127.0.0.1 refused the run: " + error_);
    }
    throw std::runtime_error(
        "no answer from the plant at udp://127.0.0.1 (is `uvms plant-server` running on that "
        "port?)");
  }

  bool read_state(std::int64_t cycle, State& x, double& t) noexcept override {
    if (cycle == 0 && have_first_) {  // the handshake's answer (sizes match: no allocation)
      have_first_ = false;
      x.p0_W = first_.p0_W;
      x.Q0 = first_.Q0;
      x.nu0 = first_.nu0;
      x.q = first_.q;
      x.qdot = first_.qdot;
      t = first_t_;
      return true;
    }
    if (receive(static_cast<std::uint64_t>(cycle), x, t, clock_.now() + timeout_ns_)) return true;
    ++stats_.states_missing;
    return false;
  }

  bool write_command(std::int64_t cycle, const Vector6& h0, const VectorX& tau,
                     const VectorT& thrust, bool safe) noexcept override {
    unsigned char* p = header(tx_.data(), kCommand, static_cast<std::uint64_t>(cycle));
    p = put(p, h0.data(), 6);
    p = put(p, tau.data(), static_cast<std::size_t>(n_));
    if (m_ > 0) {
      if (thrust.size() == m_)
        p = put(p, thrust.data(), static_cast<std::size_t>(m_));
      else  // not the run's thrusters: send none rather than garbage
        for (int i = 0; i < m_; ++i) p = put(p, &kZero, 1);
    }
    const std::uint64_t flags = safe ? 1u : 0u;
    std::memcpy(p, &flags, 8);
    const bool ok =
        ::send(fd_, tx_.data(), command_size_, 0) == static_cast<ssize_t>(command_size_);
    ok ? ++stats_.commands_sent : ++stats_.send_errors;
    return ok;
  }

  /// Tell the server the run is over.
  void bye(std::int64_t seq) noexcept {
    send_header(kBye, static_cast<std::uint64_t>(seq), kHeader);
  }

  [[nodiscard]] std::int64_t plant_ns() const noexcept override { return plant_ns_; }
  [[nodiscard]] const UdpStats& stats() const noexcept { return stats_; }
  /// The reason of the last ERROR the server sent ("" if none).
  [[nodiscard]] const std::string& server_error() const noexcept { return error_; }

 private:
  static constexpr double kZero = 0.0;

  unsigned char* header(unsigned char* p, std::uint16_t type, std::uint64_t seq) const noexcept {
    std::memcpy(p, "UVMS", 4);
    std::memcpy(p + 4, &kVersion, 2);
    std::memcpy(p + 6, &type, 2);
    const auto n = static_cast<std::uint32_t>(n_);
    std::memcpy(p + 8, &n, 4);
    std::memcpy(p + 12, &seq, 8);
    return p + kHeader;
  }
  static unsigned char* put(unsigned char* p, const double* v, std::size_t k) noexcept {
    std::memcpy(p, v, 8 * k);
    return p + 8 * k;
  }
  void send_header(std::uint16_t type, std::uint64_t seq, std::size_t size) noexcept {
    header(tx_.data(), type, seq);
    if (::send(fd_, tx_.data(), size, 0) < 0) ++stats_.send_errors;
  }

  /// Receive until a STATE with seq == want arrives or `until` passes.
  bool receive(std::uint64_t want, State& x, double& t, std::int64_t until) noexcept {
    for (;;) {
      const ssize_t got = recv(fd_, rx_.data(), rx_.size(), MSG_DONTWAIT);
      if (got < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != ECONNREFUSED && errno != EINTR)
          ++stats_.bad_packets;
        const std::int64_t left = until - clock_.now();
        if (left <= 0) return false;
        pollfd pfd{fd_, POLLIN, 0};
        timespec ts{static_cast<time_t>(left / 1000000000LL),
                    static_cast<long>(left % 1000000000LL)};
        ppoll(&pfd, 1, &ts, nullptr);
        continue;
      }
      if (got >= static_cast<ssize_t>(kHeader) && std::memcmp(rx_.data(), "UVMS", 4) == 0 &&
          rx_[6] == kError && rx_[7] == 0) {  // the server's reason, whatever its version
        ++stats_.bad_packets;
        if (!in_handshake_) continue;  // in the loop: counted, not kept (that would allocate)
        error_.assign(reinterpret_cast<const char*>(rx_.data()) + kHeader,
                      static_cast<std::size_t>(got) - kHeader);
        return false;
      }
      if (static_cast<std::size_t>(got) != state_size_ || std::memcmp(rx_.data(), "UVMS", 4) != 0) {
        ++stats_.bad_packets;
        continue;
      }
      std::uint16_t version = 0, type = 0;
      std::uint32_t n = 0;
      std::uint64_t seq = 0;
      std::memcpy(&version, rx_.data() + 4, 2);
      std::memcpy(&type, rx_.data() + 6, 2);
      std::memcpy(&n, rx_.data() + 8, 4);
      std::memcpy(&seq, rx_.data() + 12, 8);
      if (version != kVersion || type != kState || n != static_cast<std::uint32_t>(n_)) {
        ++stats_.bad_packets;
        continue;
      }
      if (seq != want) {
        if (seq < want) ++stats_.states_late;
        continue;
      }
      const unsigned char* p = rx_.data() + kHeader;
      auto get = [&p](double* v, std::size_t k) {
        std::memcpy(v, p, 8 * k);
        p += 8 * k;
      };
      get(&t, 1);
      get(x.p0_W.data(), 3);
      get(x.Q0.data(), 4);
      get(x.nu0.data(), 6);
      get(x.q.data(), static_cast<std::size_t>(n_));
      get(x.qdot.data(), static_cast<std::size_t>(n_));
      std::memcpy(&plant_ns_, p, 8);
      ++stats_.states_received;
      return true;
    }
  }

  int fd_ = -1;
  int n_;
  int m_ = 0;
  std::int64_t timeout_ns_;
  std::size_t state_size_ = 0, command_size_ = 0;
  std::vector<unsigned char> rx_, tx_;
  MonotonicClock clock_;
  std::int64_t plant_ns_ = 0;
  UdpStats stats_;
  State first_;
  double first_t_ = 0.0;
  bool have_first_ = false;
  bool in_handshake_ = false;
  std::string error_;
};

}  // namespace uvms::rt
