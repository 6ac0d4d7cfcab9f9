// Tests of model/paper.hpp: the paper's Sec. 4 model (NPS AUV II + six-joint Smart-3S-like
// arm) against shared/reference/case_study_data.md, its dry variant and the models by name.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "support/expect.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"

namespace uvms::case_study_test {
namespace {

// The reference table rounds B − W to 0.1 N (case_study_data.md §3); half a newton covers it
// and the rounding of ρΔ.
constexpr double kTableTol = 0.5;

TEST(Scenario, PaperModelHasSixLinksAndTwelveDof) {
  const ChainModel model(paper_parameters());
  EXPECT_EQ(model.n_links(), 6);
  EXPECT_EQ(model.n_bodies(), 7);
  EXPECT_EQ(model.nv(), 12);  // ζ = [ν₀; q̇], Eq. (6)
  EXPECT_EQ(model.parameters().name, "paper");
  for (int i = 1; i <= 6; ++i) EXPECT_EQ(model.joint(i).type, JointType::Revolute) << i;
}

TEST(Scenario, Eq14LinkNetBuoyancyMatchesReferenceTable) {
  // restoring_parameters()[5] = B − W, case_study_data.md §3
  const double table[6] = {263.0, -476.6, -155.6, -243.9, -57.5, -152.8};
  const ChainModel model(paper_parameters());
  for (int i = 1; i <= 6; ++i) {
    const BodyModel& b = model.body(i);
    EXPECT_NEAR(b.restoring_parameters()[5], table[i - 1], kTableTol) << "link " << i;
    EXPECT_NEAR(b.restoring_parameters()[5], b.buoyancy - b.weight, 1e-9) << "link " << i;
  }
}

TEST(Scenario, Eq14VehicleFirstMomentIsWeightTimesZG) {
  // θ₀ = [W r_G − B r_B; ...] with r_B = 0: θ₀[2] = W z_G. The table's 3257.4 N m uses the
  // published W = 53 400 N; the model takes m g = 53 509 N (ASSUMPTION g = 9.81), i.e. 3264.0.
  const ChainModel model(paper_parameters());
  const BodyModel& v = model.body(0);
  const Vector9 th = v.restoring_parameters();
  EXPECT_NEAR(th[2], v.weight * 0.061, 1e-9);
  EXPECT_NEAR(th[2], 3257.4, 10.0);  // within 0.3 %, the W = 53 400 vs 53 509 N difference
  EXPECT_NEAR(th[0], 0.0, 1e-12);
  EXPECT_NEAR(th[1], 0.0, 1e-12);
  // neutral vehicle: B = W, so the middle block is zero
  EXPECT_NEAR(th[5], 0.0, 1e-9);
  EXPECT_NEAR(v.weight, 5454.54 * 9.81, 1e-9);
}

TEST(Scenario, PaperModelCarriesWaterTerms) {
  const ChainModel model(paper_parameters());
  EXPECT_MATRIX_NEAR(model.environment().current_W, Vector3(0.1, 0.3, 0.0), 0.0);  // Eq. (19)
  for (int i = 0; i <= 6; ++i) {
    EXPECT_GT(model.body(i).params.M_A.norm(), 0.0) << "body " << i;
    EXPECT_GT(model.body(i).buoyancy, 0.0) << "body " << i;
  }
  EXPECT_NEAR(model.body(0).params.M_A(2, 2), 17865.2, 1e-9);
  EXPECT_NEAR(model.joint(1).friction, 30.0, 0.0);
}

TEST(Scenario, MakeDryRemovesAddedMassBuoyancyDampingCurrentAndFriction) {
  const ChainModel model(make_dry(paper_parameters()));
  EXPECT_EQ(model.parameters().name, "paper_dry");
  EXPECT_EQ(model.environment().rho, 0.0);
  EXPECT_MATRIX_NEAR(model.environment().current_W, Vector3::Zero(), 0.0);
  for (int i = 0; i <= 6; ++i) {
    const BodyModel& b = model.body(i);
    EXPECT_MATRIX_NEAR(b.params.M_A, Matrix6::Zero(), 0.0) << "body " << i;
    EXPECT_MATRIX_NEAR(b.M, b.M_RB, 0.0) << "body " << i;
    EXPECT_EQ(b.buoyancy, 0.0) << "body " << i;
    EXPECT_GT(b.weight, 0.0) << "body " << i;
    EXPECT_MATRIX_NEAR(b.params.damping.D_lin, Matrix6::Zero(), 0.0) << "body " << i;
    EXPECT_MATRIX_NEAR(b.params.damping.D_quad, Vector6::Zero(), 0.0) << "body " << i;
    EXPECT_EQ(b.params.damping.drag_norm, 0.0) << "body " << i;
    if (i > 0) {
      EXPECT_EQ(model.joint(i).friction, 0.0) << "joint " << i;
    }
  }
  // the rigid-body data is untouched
  const ChainModel wet(paper_parameters());
  for (int i = 0; i <= 6; ++i) EXPECT_MATRIX_NEAR(model.body(i).M_RB, wet.body(i).M_RB, 0.0) << i;
}

TEST(Scenario, ParametersByNameAcceptsTheKnownModels) {
  const ChainParameters paper = parameters_by_name("paper");
  EXPECT_EQ(paper.joints.size(), 6u);
  EXPECT_EQ(paper.environment.rho, 1000.0);
  EXPECT_EQ(paper.vehicle.mass, paper_parameters().vehicle.mass);

  const ChainParameters paper_dry = parameters_by_name("paper_dry");
  EXPECT_EQ(paper_dry.joints.size(), 6u);
  EXPECT_EQ(paper_dry.environment.rho, 0.0);
  EXPECT_EQ(paper_dry.name, "paper_dry");

  const ChainParameters chain12 = parameters_by_name("paper_chain_12");
  EXPECT_EQ(chain12.joints.size(), 12u);
  EXPECT_EQ(chain12.links.size(), 12u);
  EXPECT_EQ(chain12.environment.rho, 1000.0);
  EXPECT_EQ(chain12.name, "paper_chain_12");
  // links cycle through the six Smart-3S rows
  EXPECT_EQ(chain12.links[7].mass, chain12.links[1].mass);
  EXPECT_EQ(chain12.joints[9].a, chain12.joints[3].a);
  EXPECT_EQ(ChainModel(chain12).nv(), 18);

  const ChainParameters chain12_dry = parameters_by_name("paper_chain_12_dry");
  EXPECT_EQ(chain12_dry.joints.size(), 12u);
  EXPECT_EQ(chain12_dry.environment.rho, 0.0);
  EXPECT_EQ(chain12_dry.name, "paper_chain_12_dry");
}

TEST(Scenario, ParametersByNameRejectsUnknownNamesNamingThem) {
  for (const std::string bad : {"bogus", "paper_chain_", "paper_chain_x", "_dry", "Paper"}) {
    try {
      (void)parameters_by_name(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos)
          << "message: " << e.what();
    }
  }
}

}  // namespace
}  // namespace uvms::case_study_test
