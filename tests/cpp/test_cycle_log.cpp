// The per-cycle log (sim/cycle_log.hpp) and its NPZ file (io/npz.hpp, io/cycle_log_npz.hpp):
// the schema's widths, the ring's chronological order, the CRC-32 of the zip format against its
// published check value, and the bytes of the archive (numpy.load reads it in
// tests/python/test_rt.py).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "uvms/io/cycle_log_npz.hpp"
#include "uvms/io/npz.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/cycle_log.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/scenario.hpp"

namespace uvms::cycle_log_test {
namespace {

std::uint32_t le32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k)
    v = (v << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(k)]);
  return v;
}

TEST(CycleLog, SchemaWidthsFollowTheChain) {
  const int n = 6;
  int total = 0;
  for (const LogColumn& c : kCycleColumns)
    if (c.present(0)) total += c.width(n);
  // t, p0_W, Q0, nu0, 5 joint columns, p_ref, Q_ref, p_e, Q_e, e_p, e_o, h0, theta_hat,
  // 5 timings
  EXPECT_EQ(total, 1 + 3 + 4 + 6 + 5 * n + 3 + 4 + 3 + 4 + 3 + 3 + 6 + 9 * (n + 1) + 5);
  EXPECT_EQ(kCycleColumns[static_cast<std::size_t>(cycle_column_index("theta_hat"))].width(n), 63);
  EXPECT_EQ(cycle_column_index("t"), 0);
  EXPECT_EQ(cycle_column_index("nope"), -1);
  EXPECT_TRUE(kCycleColumns[0].scalar);
  EXPECT_FALSE(kCycleColumns[static_cast<std::size_t>(cycle_column_index("q"))].scalar);
  EXPECT_STREQ(kCycleColumns[static_cast<std::size_t>(cycle_column_index("flags"))].dtype(), "<i8");
  const std::string js = cycle_log_schema_json(n);
  EXPECT_NE(js.find("{\"name\": \"q\", \"shape\": [6], \"unit\": \"rad | m\", \"dtype\": \"<f8\""),
            std::string::npos)
      << js;
  EXPECT_NE(js.find("{\"name\": \"t\", \"shape\": [], "), std::string::npos) << js;
}

TEST(CycleLog, ThrusterColumnsExistOnlyWithThrusters) {
  const int n = 6, m = 8;
  int total0 = 0, total = 0, thruster_columns = 0;
  for (const LogColumn& c : kCycleColumns) {
    if (c.present(0)) total0 += c.width(n, 0);
    if (c.present(m)) total += c.width(n, m);
    thruster_columns += c.thrusters ? 1 : 0;
    EXPECT_TRUE(c.present(m)) << c.name;
  }
  // thrust (m), h0_achieved, h0_unallocated (6 each), the two masks, iterations, converged
  // and allocation_ns (1 each)
  EXPECT_EQ(thruster_columns, 8);
  EXPECT_EQ(total - total0, m + 6 + 6 + 5);
  const LogColumn& thrust = kCycleColumns[static_cast<std::size_t>(cycle_column_index("thrust"))];
  EXPECT_EQ(thrust.width(n, m), m);
  EXPECT_EQ(thrust.width(n, 3), 3);
  EXPECT_FALSE(thrust.scalar);
  EXPECT_FALSE(thrust.present(0));
  const LogColumn& at =
      kCycleColumns[static_cast<std::size_t>(cycle_column_index("allocation_ns"))];
  EXPECT_TRUE(at.timing);
  EXPECT_TRUE(at.scalar);
  EXPECT_FALSE(
      kCycleColumns[static_cast<std::size_t>(cycle_column_index("alloc_iterations"))].timing);
  const std::string js0 = cycle_log_schema_json(n), js = cycle_log_schema_json(n, m);
  EXPECT_EQ(js0.find("thrust"), std::string::npos) << js0;
  EXPECT_EQ(js0.find("alloc"), std::string::npos) << js0;
  EXPECT_NE(js.find("{\"name\": \"thrust\", \"shape\": [8], \"unit\": \"N\""), std::string::npos)
      << js;
  EXPECT_NE(js.find("{\"name\": \"dofs_limited\", \"shape\": [], "), std::string::npos) << js;
  // a log for m thrusters stores them; for 0 it has no storage for them
  CycleLog log0(n, 4), log8(n, 4, m);
  const auto ti = static_cast<std::size_t>(cycle_column_index("thrust"));
  EXPECT_FALSE(log0.present(ti));
  EXPECT_EQ(log0.width(ti), 0);
  EXPECT_TRUE(log8.present(ti));
  EXPECT_EQ(log8.width(ti), m);
  EXPECT_EQ(log8.n_thrusters(), m);
}

TEST(CycleLog, CopyingAnEmptyColumnCopiesNothing) {
  // the thruster columns of the ideal actuator's log have width 0 and no storage, and a log
  // before its first row has no rows: copying them writes nothing (and reads nothing)
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  loop.run(3, log);
  ASSERT_EQ(log.size(), 3);
  for (const char* name : {"thrust", "h0_achieved", "dofs_limited", "allocation_ns"}) {
    const auto c = static_cast<std::size_t>(cycle_column_index(name));
    ASSERT_FALSE(log.present(c)) << name;
    ASSERT_EQ(log.width(c), 0) << name;
    double f = -1.0;
    std::int64_t i = -1;
    if (kCycleColumns[c].type == LogColumn::kFloat64) {
      log.copy_column(c, &f);
      EXPECT_TRUE(log.column<double>(c).empty()) << name;
      EXPECT_EQ(log.matrix(name).rows(), 3) << name;
      EXPECT_EQ(log.matrix(name).cols(), 0) << name;
    } else {
      log.copy_column(c, &i);
      EXPECT_TRUE(log.column<std::int64_t>(c).empty()) << name;
    }
    EXPECT_EQ(f, -1.0) << name;
    EXPECT_EQ(i, -1) << name;
  }
  const CycleLog empty(6, 4);  // no row yet
  const auto q = static_cast<std::size_t>(cycle_column_index("q"));
  double f = -1.0;
  empty.copy_column(q, &f);
  EXPECT_EQ(f, -1.0);
  EXPECT_TRUE(empty.column<double>(q).empty());
}

TEST(CycleLog, RecordWritesTheAllocationReportOrZeros) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  const int n = loop.simulator().model().n_links();
  loop.control(cs.initial, 0.0);
  AllocationReport rep;
  rep.thrust = VectorT::LinSpaced(3, 1.0, 3.0);
  rep.achieved << 1, 2, 3, 4, 5, 6;
  rep.unallocated = -rep.achieved;
  rep.thrusters_limited = 5u;
  rep.dofs_limited = 32u;
  rep.iterations = 7;
  rep.converged = false;
  const CycleTiming tm{1, 2, 3, 4, 0, 99};
  CycleLog log(n, 3, 3);
  const auto& ik = loop.inverse_kinematics().desired();
  const EndEffectorTracking& ee = loop.track_end_effector(cs.initial);
  log.record(CycleRecord{0.0, cs.initial, loop.reference(), ee, ik, loop.h0_command(),
                         loop.tau_command(), loop.controller(), tm, &rep});
  log.record(CycleRecord{0.0, cs.initial, loop.reference(), ee, ik, loop.h0_command(),
                         loop.tau_command(), loop.controller(), tm, nullptr});
  auto f = [&](const char* name) {
    return log.column<double>(static_cast<std::size_t>(cycle_column_index(name)));
  };
  auto i = [&](const char* name) {
    return log.column<std::int64_t>(static_cast<std::size_t>(cycle_column_index(name)));
  };
  EXPECT_EQ(f("thrust"), (std::vector<double>{1, 2, 3, 0, 0, 0}));
  EXPECT_EQ(f("h0_achieved"), (std::vector<double>{1, 2, 3, 4, 5, 6, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(f("h0_unallocated"), (std::vector<double>{-1, -2, -3, -4, -5, -6, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(i("thrusters_limited"), (std::vector<std::int64_t>{5, 0}));
  EXPECT_EQ(i("dofs_limited"), (std::vector<std::int64_t>{32, 0}));
  EXPECT_EQ(i("alloc_iterations"), (std::vector<std::int64_t>{7, 0}));
  EXPECT_EQ(i("alloc_converged"), (std::vector<std::int64_t>{0, 0}));
  EXPECT_EQ(i("allocation_ns"), (std::vector<std::int64_t>{99, 0}));  // no report: zeros too
  // a report for another thruster count is not written (zeros), nothing is overrun
  rep.thrust = VectorT::Ones(5);
  log.record(CycleRecord{0.0, cs.initial, loop.reference(), ee, ik, loop.h0_command(),
                         loop.tau_command(), loop.controller(), tm, &rep});
  EXPECT_EQ(f("thrust"), (std::vector<double>{1, 2, 3, 0, 0, 0, 0, 0, 0}));
}

TEST(CycleLog, RunCyclesRecordsWhatEachPeriodRead) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  loop.run(5, log);
  ASSERT_EQ(log.size(), 5);
  const auto qi = static_cast<std::size_t>(cycle_column_index("q"));
  const auto hi = static_cast<std::size_t>(cycle_column_index("h0"));
  // the state the next period read is the plant's after this one: replay with step()
  ClosedLoop b = make_closed_loop(cs);
  for (std::int64_t k = 0; k < 5; ++k) {
    for (int j = 0; j < cs.initial.q.size(); ++j)
      EXPECT_EQ(log.at(qi, k, j), b.simulator().state().q[j]) << k;
    ASSERT_TRUE(b.step().ok());
    for (int j = 0; j < 6; ++j) EXPECT_EQ(log.at(hi, k, j), b.h0_command()[j]) << k;
  }
  // a larger preallocated log is reused, a smaller one rebuilt
  CycleLog big(cs.initial.q.size(), 100);
  loop.run(3, big);
  EXPECT_EQ(big.capacity(), 100);
  EXPECT_EQ(big.size(), 3);
  CycleLog small(cs.initial.q.size(), 2);
  loop.run(3, small);
  EXPECT_EQ(small.size(), 3);
}

TEST(Npz, Crc32CheckValue) {
  const io::Crc32 crc;
  EXPECT_EQ(crc("123456789", 9), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc("", 0), 0u);
  EXPECT_EQ(crc("56789", 5, crc("1234", 4)), 0xCBF43926u);  // incremental
}

TEST(Npz, ArchiveLayout) {
  io::NpzWriter z;
  const double v[3] = {1.0, 2.0, 3.0};
  z.add("a", "<f8", {3}, v, sizeof v);
  z.add_string("meta", "{\"x\": \"\xc3\xa9\"}");  // é: one code point
  const std::string path = ::testing::TempDir() + "uvms_npz_test.npz";
  z.write(path);
  std::ifstream in(path, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(path.c_str());
  ASSERT_GT(s.size(), 30u);
  EXPECT_EQ(le32(s, 0), 0x04034b50u);  // local file header
  EXPECT_EQ(s.substr(30, 5), "a.npy");
  const std::string npy = s.substr(35);
  EXPECT_EQ(npy.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t hlen =
      static_cast<unsigned char>(npy[8]) + 256u * static_cast<unsigned char>(npy[9]);
  EXPECT_EQ((10 + hlen) % 64, 0u);
  EXPECT_EQ(
      npy.substr(10, hlen).rfind("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }", 0),
      0u);
  EXPECT_EQ(npy[10 + hlen - 1], '\n');
  double back[3];
  std::memcpy(back, npy.data() + 10 + hlen, sizeof back);
  EXPECT_EQ(back[2], 3.0);
  EXPECT_EQ(le32(s, 14), io::Crc32()(npy.data(), 10 + hlen + sizeof v));  // the member's CRC
  EXPECT_NE(s.find("{'descr': '<U10', 'fortran_order': False, 'shape': (), }"), std::string::npos);
  EXPECT_EQ(le32(s, s.size() - 22), 0x06054b50u);                    // end of central directory
  EXPECT_EQ(static_cast<unsigned char>(s[s.size() - 22 + 10]), 2u);  // two members
}

TEST(Npz, CycleLogFileHoldsEveryColumnAndTheMeta) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  loop.run(4, log);
  const std::string path = ::testing::TempDir() + "uvms_cycle_log_test.npz";
  io::write_cycle_log(log, path, "{\"scenario\": \"paper\"}");
  std::ifstream in(path, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(path.c_str());
  for (const LogColumn& c : kCycleColumns)  // the ideal actuator's: no thruster columns
    EXPECT_EQ(s.find(std::string(c.name) + ".npy") != std::string::npos, c.present(0)) << c.name;
  EXPECT_NE(s.find("'shape': (4, 63), }"), std::string::npos);  // theta_hat
  EXPECT_NE(s.find("'shape': (4,), }"), std::string::npos);     // t
  EXPECT_NE(s.find("meta.npy"), std::string::npos);
  EXPECT_THROW(io::write_cycle_log(log, "/nonexistent-dir/x.npz"), std::runtime_error);
}

}  // namespace
}  // namespace uvms::cycle_log_test
