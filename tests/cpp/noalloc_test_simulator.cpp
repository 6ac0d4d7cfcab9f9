// No heap allocation in the real-time path (STYLE.md §5 and §8 item 6): the simulator step (RK4
// and semi-implicit Euler) and the algorithms under it, on the paper model and a 12-link chain.
//
// Two independent guards are armed around each call:
//  - a counting replacement of the global operator new/delete (catches std containers, strings,
//    std::function, ...);
//  - Eigen's runtime malloc guard (EIGEN_RUNTIME_NO_MALLOC + set_is_malloc_allowed(false)),
//    which catches Eigen's own aligned_malloc (it calls std::malloc, not operator new).
// Eigen reports a forbidden malloc through eigen_assert, which is compiled out under NDEBUG; it is
// redefined below, before any Eigen header, to count failures in every build type.

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC  // CMake defines it for this binary; also when compiled by hand
#endif

namespace uvms_noalloc {

std::atomic<bool> g_armed{false};            // count only while a guard is armed
std::atomic<long> g_news{0};                 // operator new / new[] calls while armed
std::atomic<long> g_deletes{0};              // operator delete / delete[] calls while armed
std::atomic<long> g_eigen_asserts{0};        // failed eigen_assert (forbidden malloc) calls
std::atomic<const char*> g_last_assert{""};  // the expression of the last failed eigen_assert

inline void on_eigen_assert(const char* expr) noexcept {
  g_eigen_asserts.fetch_add(1, std::memory_order_relaxed);
  g_last_assert.store(expr, std::memory_order_relaxed);
}

inline void count_new() noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_news.fetch_add(1, std::memory_order_relaxed);
}

inline void count_delete() noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_deletes.fetch_add(1, std::memory_order_relaxed);
}

inline void* checked_malloc(std::size_t size) {
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

inline void* checked_aligned_malloc(std::size_t size, std::align_val_t align) {
  const auto a = static_cast<std::size_t>(align);
  const std::size_t rounded = ((size == 0 ? 1 : size) + a - 1) / a * a;  // aligned_alloc needs it
  if (void* p = std::aligned_alloc(a, rounded)) return p;
  throw std::bad_alloc();
}

}  // namespace uvms_noalloc

#define eigen_assert(x)                            \
  do {                                             \
    if (!(x)) ::uvms_noalloc::on_eigen_assert(#x); \
  } while (false)

// --- Counting replacements of the global allocation functions ([new.delete]) ---------------

void* operator new(std::size_t size) {
  uvms_noalloc::count_new();
  return uvms_noalloc::checked_malloc(size);
}
void* operator new[](std::size_t size) {
  uvms_noalloc::count_new();
  return uvms_noalloc::checked_malloc(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  uvms_noalloc::count_new();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  uvms_noalloc::count_new();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t align) {
  uvms_noalloc::count_new();
  return uvms_noalloc::checked_aligned_malloc(size, align);
}
void* operator new[](std::size_t size, std::align_val_t align) {
  uvms_noalloc::count_new();
  return uvms_noalloc::checked_aligned_malloc(size, align);
}
void operator delete(void* p) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}
void operator delete[](void* p) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  uvms_noalloc::count_delete();
  std::free(p);
}

// The counters' declarations and the shared helpers (their definitions are above).
// clang-format off
#include "support/alloc_counter.hpp"
// clang-format on

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "support/random.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/simulator.hpp"
#include "uvms/spatial/quaternion.hpp"

namespace uvms {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSteps = 50;  // steps per guarded run: enough to hit every branch repeatedly

using test::AllocCounts;
using test::count_allocations;
using test::expect_no_allocation;

/// The two models: the paper's case study and a 12-link chain on the same vehicle.
std::vector<ChainParameters> models() {
  return {paper_parameters(), nps_auv2_chain_parameters(12)};
}

State moving_state(std::mt19937& rng, int n) {
  State x(n);
  x.p0_W = test::random_vector3(rng, -5.0, 5.0);
  x.Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
  x.nu0 = test::random_vector6(rng, -0.5, 0.5);
  x.q = test::random_vector(rng, n, -kPi, kPi);
  x.qdot = test::random_vector(rng, n, -0.5, 0.5);
  return x;
}

// Sanity checks first: each guard must see an allocation when there is one.

std::vector<double> g_sink;  // global, so the allocation below cannot be optimised away

TEST(NoAlloc, CounterSeesStdVectorAllocation) {
  const AllocCounts c = count_allocations([] { g_sink = std::vector<double>(64, 1.0); });
  EXPECT_GE(c.news, 1);
  const AllocCounts d = count_allocations([] { std::vector<double>().swap(g_sink); });
  EXPECT_GE(d.deletes, 1);
}

TEST(NoAlloc, EigenGuardSeesDynamicMatrixAllocation) {
  MatrixX m;
  const AllocCounts c = count_allocations([&] { m.resize(8, 8); });
  EXPECT_GE(c.eigen_mallocs, 1);
  EXPECT_EQ(m.size(), 64);
}

TEST(NoAlloc, SimulatorStepRk4DoesNotAllocate) {
  std::mt19937 rng(test::kSeed);
  for (const ChainParameters& p : models()) {
    const ChainModel model(p);
    Simulator sim(model, 1e-3, Integrator::RK4);
    sim.set_state(moving_state(rng, model.n_links()));
    const Vector6 h0 = test::random_vector6(rng, -100.0, 100.0);
    const VectorX tau = test::random_vector(rng, model.n_links(), -10.0, 10.0);
    expect_no_allocation(p.name + " Simulator::step (RK4)", [&] {
      for (int k = 0; k < kSteps; ++k) sim.step(h0, tau);
    });
    EXPECT_TRUE(sim.state().nu0.allFinite()) << p.name;
    EXPECT_NEAR(sim.time(), kSteps * 1e-3, 1e-12) << p.name;
  }
}

TEST(NoAlloc, SimulatorStepSemiImplicitEulerDoesNotAllocate) {
  std::mt19937 rng(test::kSeed);
  for (const ChainParameters& p : models()) {
    const ChainModel model(p);
    Simulator sim(model, 1e-3, Integrator::SemiImplicitEuler);
    sim.set_state(moving_state(rng, model.n_links()));
    const Vector6 h0 = test::random_vector6(rng, -100.0, 100.0);
    const VectorX tau = test::random_vector(rng, model.n_links(), -10.0, 10.0);
    expect_no_allocation(p.name + " Simulator::step (semi-implicit Euler)", [&] {
      for (int k = 0; k < kSteps; ++k) sim.step(h0, tau);
    });
    EXPECT_TRUE(sim.state().nu0.allFinite()) << p.name;
  }
}

TEST(NoAlloc, SimulatorStepThatDivergesDoesNotAllocate) {
  // finite but absurd inputs: the steps meet a non-finite state, keep the last finite one and
  // report it, all without allocating; so do non-finite inputs
  for (Integrator scheme : {Integrator::RK4, Integrator::SemiImplicitEuler}) {
    for (const ChainParameters& p : models()) {
      const ChainModel model(p);
      Simulator sim(model, 1e-3, scheme);
      Vector6 h0;
      h0 << 1e12, 0, 0, 0, 0, 1e12;
      const VectorX tau = VectorX::Constant(model.n_links(), 1e9);
      Vector6 h0_nan = Vector6::Zero();
      h0_nan[2] = std::numeric_limits<double>::quiet_NaN();
      int diverged = 0;
      int rejected = 0;
      expect_no_allocation(p.name + " Simulator::step diverging", [&] {
        for (int k = 0; k < kSteps; ++k) diverged += sim.step(h0, tau).ok() ? 0 : 1;
        for (int k = 0; k < 3; ++k) rejected += sim.step(h0_nan, tau).ok() ? 0 : 1;
      });
      EXPECT_GT(diverged, 0) << p.name;
      EXPECT_EQ(rejected, 3) << p.name;
      EXPECT_EQ(sim.last_status().quantity, SimQuantity::h0) << p.name;
      EXPECT_TRUE(first_non_finite(sim.state()).ok()) << p.name;
    }
  }
}

TEST(NoAlloc, SimulatorKineticEnergyDoesNotAllocate) {
  std::mt19937 rng(test::kSeed);
  for (const ChainParameters& p : models()) {
    const ChainModel model(p);
    Simulator sim(model);
    sim.set_state(moving_state(rng, model.n_links()));
    double T = 0.0;
    expect_no_allocation(p.name + " Simulator::kinetic_energy", [&] { T = sim.kinetic_energy(); });
    EXPECT_GT(T, 0.0) << p.name;
  }
}

TEST(NoAlloc, DynamicsAlgorithmsDoNotAllocate) {
  std::mt19937 rng(test::kSeed);
  for (const ChainParameters& p : models()) {
    const ChainModel model(p);
    const int n = model.n_links();
    ChainData data(model);
    const State x = moving_state(rng, n);
    const Vector6 h0 = test::random_vector6(rng, -100.0, 100.0);
    const VectorX tau = test::random_vector(rng, n, -10.0, 10.0);
    const Vector6 nu0_dot = test::random_vector6(rng);
    const VectorX qddot = test::random_vector(rng, n);
    expect_no_allocation(p.name + " forward_dynamics",
                         [&] { forward_dynamics(model, data, x, h0, tau); });
    EXPECT_TRUE(data.qddot.allFinite()) << p.name;
    double h_sum = 0.0;
    expect_no_allocation(p.name + " inverse_dynamics",
                         [&] { h_sum = inverse_dynamics(model, data, x, nu0_dot, qddot).sum(); });
    EXPECT_TRUE(std::isfinite(h_sum)) << p.name;
    double H00 = 0.0;
    expect_no_allocation(p.name + " mass_matrix", [&] { H00 = mass_matrix(model, data, x)(0, 0); });
    EXPECT_GT(H00, 0.0) << p.name;
  }
}

TEST(NoAlloc, KinematicsDoesNotAllocate) {
  std::mt19937 rng(test::kSeed);
  for (const ChainParameters& p : models()) {
    const ChainModel model(p);
    const int n = model.n_links();
    ChainData data(model);
    const State x = moving_state(rng, n);
    MatrixX J_W(6, model.nv());
    expect_no_allocation(p.name + " forward_kinematics",
                         [&] { forward_kinematics(model, data, x.p0_W, x.Q0, x.q); });
    expect_no_allocation(p.name + " forward_velocity + end_effector_twist", [&] {
      forward_velocity(model, data, x.nu0, x.qdot);
      const Vector6 nu_e = end_effector_twist(model, data);
      data.nu_dot[0] = nu_e;
    });
    double J00 = 0.0;
    expect_no_allocation(p.name + " jacobian", [&] { J00 = jacobian(model, data)(0, 0); });
    EXPECT_TRUE(std::isfinite(J00)) << p.name;
    expect_no_allocation(p.name + " jacobian_world", [&] { jacobian_world(model, data, J_W); });
    EXPECT_TRUE(J_W.allFinite()) << p.name;
    expect_no_allocation(p.name + " jacobian_world_joints",
                         [&] { jacobian_world_joints(model, data, J_W); });
    EXPECT_TRUE(J_W.allFinite()) << p.name;
  }
}

}  // namespace
}  // namespace uvms
