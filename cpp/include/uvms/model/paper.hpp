#pragma once
/// @file
/// The paper's case-study model (Sec. 4): the NPS AUV II [Healey1993] carrying a six-joint
/// "Smart-3S-like arm, data of Simurv 4.0" with Simurv's simplified link hydrodynamics.
/// Numbers from shared/reference/case_study_data.md; every ASSUMPTION of ours is marked here.
/// Also: chains of any length on the same vehicle (for scaling studies) and the dry variant.

#include <cmath>
#include <stdexcept>
#include <string>

#include "uvms/model/bluerov2_alpha5.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/inertia.hpp"
#include "uvms/types.hpp"

namespace uvms {

namespace detail {

inline constexpr double kPi = 3.14159265358979323846;

/// One Smart-3S link as tabulated in Simurv 4.0 (case_study_data.md §2).
struct Smart3SLink {
  double a, alpha, d;     // DH row
  double mass;            // [kg]
  Vector3 r_c;            // CoM from o_{i-1}, in frame i [m]
  Vector3 I_c;            // principal inertia about the CoM, frame i axes [kg m²]
  double radius, length;  // cylinder [m]
  int axis;               // cylinder axis in frame i: 0 = x, 1 = y, 2 = z
  double added_inertia;   // transverse added inertia (Simurv's value) [kg m²]
  double friction;        // viscous joint friction [N m s/rad]
};

/// Row k mod 6 of the table (k ≥ 0; the public callers validate k).
inline Smart3SLink smart3s_link(int k) {
  static const Smart3SLink links[6] = {
      {0.150, -kPi / 2, 0.0, 80, {0, 0.425, 0}, {100, 30, 100}, 0.20, 0.85, 1, 7.57, 30},
      {0.610, 0.0, 0.0, 80, {0.11, 0, 0}, {20, 80, 80}, 0.10, 1.00, 0, 2.62, 20},
      {0.110, -kPi / 2, 0.0, 30, {0.055, 0, 0}, {2, 0.5, 2}, 0.15, 0.20, 1, 0.236, 5},
      {0.0, kPi / 2, 0.610, 50, {0, 0.21, 0}, {50, 9, 50}, 0.10, 0.80, 1, 1.68, 10},
      {0.0, -kPi / 2, -0.113, 20, {0, 0.055, 0}, {5, 4, 5}, 0.15, 0.20, 1, 0.236, 5},
      {0.0, 0.0, 0.103, 25, {0, 0, -0.05}, {5, 5, 3.4}, 0.10, 0.30, 2, 0.236, 6},
  };
  return links[k % 6];
}

}  // namespace detail

/// Simurv's "simplified drag" link body (case_study_data.md §2): CoM and CoB at the same point,
/// cylinder volume, added mass ρΔ transverse and 0.1 m axial, transverse added inertia as
/// tabulated, drag −(D_s v_c + ½ ρ C_D A |v_c| v_c) at the CoM with D_s = 0.4 N s/m,
/// C_D = 0.6, A = 1 m². The added mass is given at the CoM and moved to the frame origin.
[[nodiscard]] inline BodyParameters smart3s_link_body(int k, double rho) {
  if (k < 0) throw std::invalid_argument("k: must be >= 0 (got " + std::to_string(k) + ")");
  const detail::Smart3SLink L = detail::smart3s_link(k);
  BodyParameters b;
  b.name = "link" + std::to_string(k + 1);
  b.mass = L.mass;
  // r_c is measured from o_{i-1}; from o_i subtract the DH offset [a, d sin α, d cos α]
  b.r_G = L.r_c - Vector3(L.a, L.d * std::sin(L.alpha), L.d * std::cos(L.alpha));
  b.I_G = L.I_c.asDiagonal();
  b.volume = detail::kPi * L.radius * L.radius * L.length;
  b.r_B = b.r_G;
  Matrix6 MA_c = Matrix6::Zero();
  const double transverse = rho * b.volume;
  for (int a = 0; a < 3; ++a) {
    MA_c(a, a) = (a == L.axis) ? 0.1 * L.mass : transverse;
    MA_c(3 + a, 3 + a) = (a == L.axis) ? 0.0 : L.added_inertia * rho / 1000.0;
  }
  b.M_A = shift_inertia(MA_c, b.r_G);
  b.damping.D_lin.topLeftCorner<3, 3>() = 0.4 * Matrix3::Identity();
  b.damping.drag_norm = 0.5 * rho * 0.6 * 1.0;
  b.damping.r_D = b.r_G;
  return b;
}

/// NPS AUV II at hover (case_study_data.md §1) [Healey1993].
///
/// ASSUMPTIONS: g = 9.81 m/s² with m = 5454.54 kg gives W = 53 509 N; the volume is m/ρ so that
/// the vehicle stays neutral (B = W, the published W = B = 53 400 N corresponds to g ≈ 9.79);
/// linear damping diag(100, 400, 400, 2170, 1500, 1500) [N s/m, N m s]: roll's 2170 is Healey's
/// K_p at 0.5 m/s, the others are small values standing for Healey's u-linear terms at low speed.
[[nodiscard]] inline BodyParameters nps_auv2_body(double rho) {
  BodyParameters b;
  b.name = "vehicle";
  b.mass = 5454.54;
  b.r_G = Vector3(0.0, 0.0, 0.061);
  Matrix3 I_O;
  I_O << 2038.0, 13.58, 13.58,  //
      13.58, 13587.0, 13.58,    //
      13.58, 13.58, 13587.0;
  // tabulated about the origin: I_G = I_O + m S(r_G) S(r_G)
  const Matrix3 S = skew(b.r_G);
  b.I_G = I_O + b.mass * S * S;
  b.volume = b.mass / 1000.0;
  b.r_B = Vector3::Zero();
  Matrix6 MA;
  MA << 565.7, 0, 0, 0, 0, 0,           //
      0, 4094.1, 0, -47.34, 0, -473.4,  //
      0, 0, 17865.2, 0, 2682.8, 0,      //
      0, -47.34, 0, 2091.0, 0, 71.09,   //
      0, 0, 2682.8, 0, 35546.6, 0,      //
      0, -473.4, 0, 71.09, 0, 7109.3;
  b.M_A = MA * (rho / 1000.0);
  Vector6 lin;
  lin << 100.0, 400.0, 400.0, 2170.0, 1500.0, 1500.0;
  b.damping.D_lin = lin.asDiagonal();
  b.damping.D_quad << 54.1, 702.0, 843.0, 0.0, 3921.0, 3267.0;
  b.damping.D_quad *= rho / 1000.0;
  return b;
}

/// The vehicle with a chain of n links following the Smart-3S rows cyclically (n = 6 is the
/// paper's arm). Mount: arm base parallel to the body frame, 1.5 m below its origin.
[[nodiscard]] inline ChainParameters nps_auv2_chain_parameters(int n_links) {
  if (n_links < 0)
    throw std::invalid_argument("n_links: must be >= 0 (got " + std::to_string(n_links) + ")");
  ChainParameters p;
  p.name = n_links == 6 ? "paper" : "paper_chain_" + std::to_string(n_links);
  p.environment.rho = 1000.0;
  p.environment.g = 9.81;
  // the current of Eq. (19): ν_c = [0.1, 0.3, 0, 0, 0, 0] m/s (inertial)
  p.environment.current_W = Vector3(0.1, 0.3, 0.0);
  p.vehicle = nps_auv2_body(p.environment.rho);
  p.mount.r = Vector3(0.0, 0.0, 1.5);
  for (int k = 0; k < n_links; ++k) {
    const detail::Smart3SLink L = detail::smart3s_link(k);
    p.joints.push_back({JointType::Revolute, L.a, L.alpha, L.d, 0.0, L.friction});
    p.links.push_back(smart3s_link_body(k, p.environment.rho));
  }
  return p;
}

/// The paper's case-study parameters (NPS AUV II + six-joint arm, current of Eq. (19)).
[[nodiscard]] inline ChainParameters paper_parameters() { return nps_auv2_chain_parameters(6); }

/// The dry variant of a model: no water (ρ = 0: no buoyancy), no added mass, no damping, no
/// current, no joint friction. Rigid-body dynamics only: what Pinocchio or MuJoCo compute.
[[nodiscard]] inline ChainParameters make_dry(ChainParameters p) {
  p.name += "_dry";
  p.environment.rho = 0.0;
  p.environment.current_W.setZero();
  auto dry_body = [](BodyParameters& b) {
    b.M_A.setZero();
    b.damping = Damping{};
  };
  dry_body(p.vehicle);
  for (auto& b : p.links) dry_body(b);
  for (auto& j : p.joints) j.friction = 0.0;
  return p;
}

/// Models by name: "paper" (the case study), "paper_dry", "paper_chain_N" and
/// "paper_chain_N_dry" (the same vehicle with N links), "bluerov2_alpha5" and
/// "bluerov2_alpha5_dry" (the second platform, model/bluerov2_alpha5.hpp). Throws
/// std::invalid_argument otherwise.
[[nodiscard]] inline ChainParameters parameters_by_name(const std::string& name) {
  std::string base = name;
  bool dry = false;
  const std::string suffix = "_dry";
  if (base.size() > suffix.size() &&
      base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0) {
    dry = true;
    base = base.substr(0, base.size() - suffix.size());
  }
  ChainParameters p;
  const std::string chain = "paper_chain_";
  if (base == "paper") {
    p = paper_parameters();
  } else if (base == "bluerov2_alpha5") {
    p = bluerov2_alpha5_parameters();
  } else if (base.rfind(chain, 0) == 0 && base.size() > chain.size() &&
             base.find_first_not_of("0123456789", chain.size()) == std::string::npos &&
             base.size() - chain.size() <= 4) {
    p = nps_auv2_chain_parameters(std::stoi(base.substr(chain.size())));
  } else {
    throw std::invalid_argument(
        "model name: unknown (got '" + name +
        "'); known: 'paper', 'paper_dry', 'paper_chain_N', 'paper_chain_N_dry', "
        "'bluerov2_alpha5', 'bluerov2_alpha5_dry'");
  }
  return dry ? make_dry(p) : p;
}

}  // namespace uvms
