// Tests of the validation rules (STYLE.md §2): every bad model, state or simulator input throws
// std::invalid_argument whose message names the offending field and shows the value.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "support/random.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/simulator.hpp"

namespace uvms::validation_test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Expects `f` to throw std::invalid_argument whose what() starts with "<field>:" and contains
/// `value` (the offending value as printed).
void expect_rejects(const std::function<void()>& f, const std::string& field,
                    const std::string& value) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming '" << field << "'";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(field + ":", 0), 0u) << "field '" << field << "' not first in: " << what;
    EXPECT_NE(what.find(value), std::string::npos) << "value '" << value << "' not in: " << what;
  } catch (...) {
    ADD_FAILURE() << "an exception other than std::invalid_argument; expected '" << field << "'";
  }
}

void expect_model_rejects(const ChainParameters& p, const std::string& field,
                          const std::string& value) {
  expect_rejects([&] { const ChainModel model(p); }, field, value);
}

TEST(Validation, PaperModelIsAccepted) {
  EXPECT_NO_THROW(const ChainModel model(paper_parameters()));
  EXPECT_NO_THROW(const ChainModel model(make_dry(paper_parameters())));
  EXPECT_NO_THROW(const ChainModel model(nps_auv2_chain_parameters(0)));
}

TEST(Validation, NonPositiveMassNamesTheLink) {
  ChainParameters p = paper_parameters();
  p.links[2].mass = 0.0;
  expect_model_rejects(p, "links[2].mass", "got 0");
  p.links[2].mass = -1.5;
  expect_model_rejects(p, "links[2].mass", "-1.5");
  p = paper_parameters();
  p.vehicle.mass = -3.25;
  expect_model_rejects(p, "vehicle.mass", "-3.25");
}

TEST(Validation, NegativeVolume) {
  ChainParameters p = paper_parameters();
  p.vehicle.volume = -0.125;
  expect_model_rejects(p, "vehicle.volume", "-0.125");
  p = paper_parameters();
  p.links[5].volume = -1e-3;
  expect_model_rejects(p, "links[5].volume", "got -0.001");
  p = paper_parameters();
  p.links[5].volume = 0.0;  // a dry body: no buoyancy
  EXPECT_NO_THROW(ChainModel{p});
}

TEST(Validation, NonSymmetricInertia) {
  ChainParameters p = paper_parameters();
  p.links[0].I_G(0, 1) = 0.375;  // I_G(1, 0) stays 0
  expect_model_rejects(p, "links[0].I_G", "0.375");
}

TEST(Validation, IndefiniteInertia) {
  ChainParameters p = paper_parameters();
  p.links[1].I_G = Vector3(1.0, 1.0, -2.5).asDiagonal();
  expect_model_rejects(p, "links[1].I_G", "-2.5");
  // semidefinite is not enough for I_G
  p.links[1].I_G = Vector3(1.0, 1.0, 0.0).asDiagonal();
  expect_model_rejects(p, "links[1].I_G", "definite");
}

TEST(Validation, IndefiniteAddedMass) {
  ChainParameters p = paper_parameters();
  p.links[3].M_A(2, 2) = -7.5;
  expect_model_rejects(p, "links[3].M_A", "-7.5");
  p = paper_parameters();
  p.vehicle.M_A(0, 1) += 10.0;  // not symmetric
  expect_model_rejects(p, "vehicle.M_A", "10");
}

TEST(Validation, NaNInCentreOfGravity) {
  ChainParameters p = paper_parameters();
  p.vehicle.r_G.y() = kNaN;
  expect_model_rejects(p, "vehicle.r_G", "nan");
  p = paper_parameters();
  p.links[4].r_B.x() = std::numeric_limits<double>::infinity();
  expect_model_rejects(p, "links[4].r_B", "inf");
}

TEST(Validation, NegativeQuadraticDamping) {
  ChainParameters p = paper_parameters();
  p.links[3].damping.D_quad[4] = -0.75;
  expect_model_rejects(p, "links[3].damping.D_quad", "-0.75");
  p = paper_parameters();
  p.vehicle.damping.drag_norm = -2.5;
  expect_model_rejects(p, "vehicle.damping.drag_norm", "-2.5");
}

TEST(Validation, LinksAndJointsSizeMismatch) {
  ChainParameters p = paper_parameters();
  p.links.pop_back();
  expect_model_rejects(p, "links", "got 5");
}

TEST(Validation, NegativeJointFriction) {
  ChainParameters p = paper_parameters();
  p.joints[4].friction = -0.5;
  expect_model_rejects(p, "joints[4].friction", "-0.5");
}

TEST(Validation, NonFiniteDhParameter) {
  ChainParameters p = paper_parameters();
  p.joints[1].alpha = kNaN;
  expect_model_rejects(p, "joints[1].alpha", "nan");
}

TEST(Validation, MountAndToolMustBeRotations) {
  ChainParameters p = paper_parameters();
  p.mount.R = 2.0 * Matrix3::Identity();
  expect_model_rejects(p, "mount.R", "2");
  p.mount.R = Vector3(1.0, 1.0, -1.0).asDiagonal();  // orthogonal but a reflection
  expect_model_rejects(p, "mount.R", "-1");
  p = paper_parameters();
  p.tool.r.z() = kNaN;
  expect_model_rejects(p, "tool.r", "nan");
}

TEST(Validation, NegativeDensityOrGravity) {
  ChainParameters p = paper_parameters();
  p.environment.rho = -1000.0;
  expect_model_rejects(p, "environment.rho", "-1000");
  p = paper_parameters();
  p.environment.g = -9.81;
  expect_model_rejects(p, "environment.g", "-9.81");
  p = paper_parameters();
  p.environment.current_W.x() = kNaN;
  expect_model_rejects(p, "environment.current_W", "nan");
}

TEST(Validation, StateMustFitTheModel) {
  const ChainModel model(paper_parameters());
  State x(6);
  EXPECT_NO_THROW(validate_state(model, x));
  x.q.resize(5);
  x.q.setZero();
  expect_rejects([&] { validate_state(model, x); }, "state.q", "got 5");
  x = State(6);
  x.qdot.resize(7);
  x.qdot.setZero();
  expect_rejects([&] { validate_state(model, x); }, "state.qdot", "got 7");
  x = State(6);
  x.nu0[3] = kNaN;
  expect_rejects([&] { validate_state(model, x); }, "state.nu0", "nan");
  x = State(6);
  x.Q0.setZero();
  expect_rejects([&] { validate_state(model, x); }, "state.Q0", "[0; 0; 0; 0]");
  x = State(6);
  x.Q0 = Vector4(2.0, 0.0, 0.0, 0.0);
  expect_rejects([&] { validate_state(model, x); }, "state.Q0", "2");
  x = State(6);
  x.p0_W.z() = kNaN;
  expect_rejects([&] { validate_state(model, x); }, "state.p0_W", "nan");
}

TEST(Validation, SimulatorSetStateValidatesAndRenormalises) {
  const ChainModel model(paper_parameters());
  Simulator sim(model);
  State x(6);
  x.q[2] = kNaN;
  expect_rejects([&] { sim.set_state(x); }, "state.q", "nan");
  EXPECT_TRUE(sim.state().q.allFinite()) << "a rejected state must not be stored";
  x = State(6);
  x.Q0 = Vector4(1.0 + 5e-7, 0.0, 0.0, 0.0);  // within the 1e-6 acceptance band
  sim.set_state(x);
  EXPECT_NEAR(sim.state().Q0.norm(), 1.0, 1e-15);
}

TEST(Validation, SimulatorTimeStepMustBePositiveAndFinite) {
  const ChainModel model(paper_parameters());
  expect_rejects([&] { Simulator sim(model, 0.0); }, "dt", "got 0");
  expect_rejects([&] { Simulator sim(model, -1e-3); }, "dt", "-0.001");
  expect_rejects([&] { Simulator sim(model, kNaN); }, "dt", "nan");
  expect_rejects([&] { Simulator sim(model, 2.0); }, "dt", "2");
  Simulator sim(model, 1e-3);
  expect_rejects([&] { sim.set_dt(-0.5); }, "dt", "-0.5");
  EXPECT_EQ(sim.dt(), 1e-3);
}

TEST(Validation, StepCheckedRejectsBadInputsAndLeavesTheStateUntouched) {
  const ChainModel model(paper_parameters());
  Simulator sim(model);
  VectorX tau = VectorX::Zero(6);
  tau[3] = kNaN;
  expect_rejects([&] { sim.step_checked(Vector6::Zero(), tau); }, "tau", "nan");
  Vector6 h0 = Vector6::Zero();
  h0[5] = std::numeric_limits<double>::infinity();
  expect_rejects([&] { sim.step_checked(h0, VectorX::Zero(6)); }, "h0", "inf");
  expect_rejects([&] { sim.step_checked(Vector6::Zero(), VectorX::Zero(4)); }, "tau", "got 4");
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_TRUE(sim.state().nu0.allFinite());
  EXPECT_NO_THROW(sim.step_checked(Vector6::Zero(), VectorX::Zero(6)));
  EXPECT_EQ(sim.time(), 1e-3);
}

TEST(Validation, ModelNameAndIntegratorNameAreChecked) {
  expect_rejects([] { (void)parameters_by_name("bogus"); }, "model name", "'bogus'");
  expect_rejects([] { (void)integrator_from_string("euler"); }, "integrator", "'euler'");
  EXPECT_EQ(integrator_from_string("rk4"), Integrator::RK4);
  EXPECT_EQ(integrator_from_string("semi_implicit_euler"), Integrator::SemiImplicitEuler);
  expect_rejects([] { (void)nps_auv2_chain_parameters(-2); }, "n_links", "-2");
}

TEST(Validation, JacobiSmallestEigenvalueMatchesEigensSolver) {
  // symmetric_min_eigenvalue (cyclic Jacobi, used by every SPD check) against Eigen's
  // SelfAdjointEigenSolver: random symmetric matrices of the sizes the models use (3, 6, 9) and
  // others, definite, indefinite, rank-deficient, diagonal and with clustered eigenvalues.
  std::mt19937 rng(20261213);
  for (const int n : {1, 2, 3, 4, 6, 9, 12}) {
    for (int k = 0; k < 50; ++k) {
      Eigen::MatrixXd A = test::random_vector(rng, n * n, -1.0, 1.0).reshaped(n, n);
      A = (0.5 * (A + A.transpose())).eval();
      if (k % 5 == 1) A = (A * A.transpose()).eval();  // semidefinite
      if (k % 5 == 2 && n > 1) {                       // rank-deficient: λ_min = 0
        const Eigen::MatrixXd B =
            test::random_vector(rng, n * (n - 1), -1.0, 1.0).reshaped(n, n - 1);
        A = B * B.transpose();
      }
      if (k % 5 == 3) A = test::random_vector(rng, n, -5.0, 5.0).asDiagonal();
      if (k % 5 == 4) A = Eigen::MatrixXd::Identity(n, n) + 1e-9 * A;  // clustered
      A *= std::pow(10.0, (k % 7) - 3);                                // scales 1e-3 .. 1e3
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
      const double want = es.eigenvalues().minCoeff();
      const double scale = std::max(1e-300, es.eigenvalues().cwiseAbs().maxCoeff());
      EXPECT_NEAR(detail::symmetric_min_eigenvalue(A), want, 1e-13 * scale)
          << "n " << n << " sample " << k << "\n"
          << A;
    }
  }
  EXPECT_EQ(detail::symmetric_min_eigenvalue(Eigen::MatrixXd(0, 0)), 0.0);
  // only the upper triangle is read
  Eigen::Matrix3d U;
  U << 2, 1, 0, 99, 2, 0, -7, 5, 3;
  EXPECT_NEAR(detail::symmetric_min_eigenvalue(U), 1.0, 1e-14);  // eig([[2,1],[1,2]]) ∪ {3}
}

}  // namespace
}  // namespace uvms::validation_test
