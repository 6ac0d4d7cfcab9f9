#pragma once
/// @file
/// A second platform: the BlueROV2 Heavy [vonBenzon2022] carrying a Reach Alpha 5 [Reach2022],
/// the vehicle-arm pair of most recent UVMS experiments. The same engine, the same per-body
/// equation (3) and the same controller as the paper's robot (model/paper.hpp); only the
/// numbers differ. Every number below comes from shared/reference/bluerov2_alpha5.md (cited by
/// section, §), which names its source; our choices are marked ASSUMPTION.
///
/// Sources:
///  - [vonBenzon2022] M. von Benzon et al., "An Open-Source Benchmark Simulator: Control of a
///    BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10(12):1898, 2022, Table A1 (heavy
///    configuration), read from its transcriptions (§1.1); printed as positive magnitudes,
///    which is what uvms stores (§1.2).
///  - [Reach2022] Reach Robotics, "Reach Alpha MKII: Kinematic and Dynamic Properties", V7,
///    Aug. 2022: Table 1 (standard DH), Table 2 (link mass, CoM, inertia), Table 3 (displaced
///    volume and centre of buoyancy) (§2.3).
///  - The public URDFs of the Alpha 5 and of the BlueROV2-with-arm (RDML `reach`, edxmorgan
///    `uvms-simulator`, TUHH `uvms`; §2.1, §2.6) for the mount. Those files are FLU (x forward,
///    y left, z up); every number taken from them is converted here to the NED body frame
///    (x forward, y starboard, z down) with FLU → NED = Rx(π) = diag(1, −1, −1).
///
/// Choices between disagreeing sources:
///  - Vehicle: von Benzon's Table A1, not Wu 2018 (m 11.5 kg, damping 2-10 × smaller, §1.1):
///    it is the pool-validated set, and its mass and inertia are the ones the Gazebo models
///    use; Wu's vehicle predates the kit's extra ballast (§1.1, forum note). ρ = 1000 kg/m³ and
///    g = 9.82 m/s² as in von Benzon.
///  - Arm base height d₁: the data sheet's 46.2 mm, not the URDFs' 47.0 mm (14 + 33 mm; the only
///    disagreement between the data sheet and the URDF, 0.8 mm at the tool, §3): the data sheet
///    is the manufacturer's own document, the source of every other number of the arm here.
///  - Inertial frame {0} of the housing: Fig. 7 of the data sheet, not its text (§2.3 note): with
///    the text's "rotation π" the housing's CoM would lie outside the housing.
///  - Mount: edxmorgan's (0.19, 0, −0.12) m FLU from base_link with rpy (π, 0, 0), i.e. DH frame 0
///    parallel to the NED body axes at (0.19, 0, 0.12) m NED, moved by edx's CoG height (0.011 m
///    above base_link) to our CoG origin: (0.19, 0, 0.131) m. TUHH's (0.203, 0, 0.1317) m agrees
///    within 1.3 cm; edx's is taken because its CoG is stated, so the shift to our origin is
///    known (§2.6).
///
/// The vehicle's body frame has its origin at the vehicle's own CoG (von Benzon r_G = 0); with
/// the arm's housing and the trim float lumped in (see bluerov2_heavy_with_mount_body) the CoG of
/// body 0 moves by a few millimetres.

#include <cmath>
#include <stdexcept>
#include <string>

#include "uvms/model/chain.hpp"
#include "uvms/spatial/inertia.hpp"
#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

namespace detail {

inline constexpr double kAlphaPi = 3.14159265358979323846;

/// Rotation about x by `angle`.
[[nodiscard]] inline Matrix3 rot_x(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Matrix3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

/// One row of the data sheet: its DH parameters (Table 1, uvms form, §3) and the link's inertial
/// data (Tables 2-3) in the data sheet's inertial frame {k} = DH frame {k−1} after Rz(θ_k + q_k).
struct AlphaLink {
  double a, alpha, d, theta;  // DH row [m, rad]
  double mass;                // [kg]
  Vector3 com_mm;             // CoM in {k} [mm]
  Vector3 I_diag;             // I_COM xx, yy, zz [kg mm²]
  Vector3 products;           // I_COM products xy, xz, yz, SolidWorks sign +∫xy dm [kg mm²]
  double volume_L;            // displaced volume [L]
  Vector3 cob_mm;             // centre of buoyancy in {k} [mm]
};

/// θ_c = atan(40 / 145.3) and a₂ = √(40² + 145.3²) mm: the elbow's offset in the data sheet's
/// Table 1 (§3).
inline const double kAlphaThetaC = std::atan2(40.0, 145.3);
inline const double kAlphaA2 = std::sqrt(40.0 * 40.0 + 145.3 * 145.3) * 1e-3;

// The data sheet's rows, two lines each: a, α, d, θ offset; mass; CoM; I_COM diagonal; products;
// volume; CoB.
// clang-format off

/// Links 1..4 of the Alpha 5 (k = 0..3); link 4 includes the closed jaws, as in Table 2.
inline AlphaLink alpha5_link(int k) {
  const double pi = kAlphaPi;
  const AlphaLink links[4] = {
      {0.020, pi / 2, 0.0462, pi, 0.161, {7.746, 0.112, 25.038}, {109.469, 122.362, 43.987},
       {0.808, 29.828, 0.544}, 0.032, {2, -4, 31}},
      {kAlphaA2, pi, 0.0, kAlphaThetaC - pi / 2, 0.38, {73.563, -0.091, -0.734},
       {82.697, 847.148, 868.483}, {-74.836, -1.866, 0.317}, 0.218, {76, 0, -1}},
      {0.020, -pi / 2, 0.0, kAlphaThetaC - pi / 2, 0.142, {11.188, -16.660, 0.148},
       {63.596, 40.651, 75.158}, {-21.363, -0.802, 0.337}, 0.032, {2, -4, 29}},
      {0.0, pi / 2, -0.180, pi / 2, 0.355, {-0.030, -1.482, -100.881}, {615.921, 625.307, 62.574},
       {0.067, -7.916, -0.428}, 0.134, {0, 0, -97}},
  };
  return links[k];
}

/// The housing (Reach link 0, fixed to the vehicle), in DH frame {0} (Table 2-3, §2.3 note).
inline AlphaLink alpha5_housing() {
  return {0, 0, 0, 0, 0.234, {-52.425, -7.120, -0.037}, {45.012, 393.932, 397.995},
          {2.832, -4.115, -0.010}, 0.157, {-53, -3, -1}};
}

// clang-format on

/// The inertia tensor of a data-sheet row [kg m²]: the off-diagonals are minus the SolidWorks
/// products (§2.3).
[[nodiscard]] inline Matrix3 alpha5_tensor(const AlphaLink& L) {
  Matrix3 I;
  I << L.I_diag[0], -L.products[0], -L.products[1],  //
      -L.products[0], L.I_diag[1], -L.products[2],   //
      -L.products[1], -L.products[2], L.I_diag[2];
  return I * 1e-6;
}

/// Parallel-axis inertia of a point mass m at offset r: m (|r|² I − r rᵀ).
[[nodiscard]] inline Matrix3 point_inertia(double m, const Vector3& r) {
  return m * (r.squaredNorm() * Matrix3::Identity() - r * r.transpose());
}

/// A slender circular cylinder as a hydrodynamic element of a link (ASSUMPTION, §2.5: the
/// Alpha 5's link hydrodynamics are not published).
struct AlphaCylinder {
  Vector3 axis;    // unit axis in the link's DH frame
  Vector3 centre;  // centre in the link's DH frame [m]
  double length;   // [m]
};

/// The links' cylinders (§2.5 table; the data sheet's 40 mm tube, radius r = 0.020 m).
inline AlphaCylinder alpha5_cylinder(int k) {
  const double c = std::cos(kAlphaThetaC), s = std::sin(kAlphaThetaC);
  const AlphaCylinder cyl[4] = {
      {{0, 1, 0}, {-0.020, -0.0165, 0}, 0.040},  // knuckle M2-1-1, along the shoulder axis y₁
      {{c, s, 0}, {-0.0755, 0, 0}, 0.150},       // upper-arm tube M2, 15.4° from x₂
      {{0, 0, 1}, {0, 0, -0.0165}, 0.040},       // knuckle M2-1-3, along z₃
      {{0, 1, 0}, {0, 0.092, 0}, 0.110},         // forearm RS1, along the wrist axis y₄
  };
  return cyl[k];
}

inline constexpr double kAlphaRadius = 0.020;   ///< tube radius [m] (product sheet: 40 mm OD)
inline constexpr double kCylinderCd = 1.1;      ///< transverse C_D, subcritical cylinder
inline constexpr double kEndCd = 0.8;           ///< axial C_D of a free end (link 4 only)
inline constexpr double kJawDragArea = 0.0054;  ///< two closed plates ≈ 90 × 30 mm [m²]
inline constexpr double kJawCd = 1.2;           ///< flat plate
inline constexpr double kJawAddedMass = 0.13;   ///< [kg], transverse (§2.5 table)

}  // namespace detail

/// Link k (k = 0..3: Alpha 5 links 1..4) in its DH frame k+1.
///
/// Inertial data: the data sheet's Tables 2-3 re-expressed from its inertial frame {k} into the
/// DH frame by p_DH = Rx(α)ᵀ (p_I − [a, 0, d]) and I_DH = Rx(α)ᵀ I_I Rx(α) (§2.4); buoyancy
/// uses the data sheet's volumes and CoBs (not the cylinders').
///
/// Hydrodynamics, ASSUMPTION (§2.5; nothing is published for the Alpha 5's links): each link is
/// a circular cylinder of radius 0.020 m along its tube, in water of density ρ:
///  - added mass: ρπr²L on the two transverse translations, 0 axial; ρπr²L³/12 on the two
///    transverse rotations about the centre; exact for the tilted tube of link 2 (rotated into
///    the DH axes) and moved from the cylinder's centre to the frame origin;
///  - quadratic drag at the cylinder's centre: ½ρC_D(2rL), C_D = 1.1, on the transverse axes,
///    ρC_D r L⁴/32 on the transverse rotations; no linear damping. Damping is diagonal in the
///    body axes, so the drag of link 2's tube (15.4° from x₂) is taken along x₂ (its transverse
///    area seen along y₂ is off by cos² 15.4° ≈ 0.93);
///  - link 4 also carries the closed jaws (a fixed load, as in Table 2): a plate of 0.0054 m²,
///    C_D = 1.2, at the frame-4 origin on both transverse axes (the plates' roll at the wrist
///    zero is not known, §3 caveat 1), 0.13 kg transverse added mass there, and the free end's
///    axial drag ½ρ 0.8 πr². The forearm and jaw drags act at their drag-weighted centre on the
///    wrist axis; the rotational drag adds Σ C_i |y_i − y_D|³ of the two elements.
[[nodiscard]] inline BodyParameters alpha5_link_body(int k, double rho) {
  using namespace detail;
  if (k < 0 || k > 3)
    throw std::invalid_argument("k: must be in [0, 3] (got " + std::to_string(k) + ")");
  const AlphaLink L = alpha5_link(k);
  const Matrix3 Rt = rot_x(L.alpha).transpose();
  const Vector3 offset(L.a, 0.0, L.d);
  BodyParameters b;
  b.name = "alpha_link" + std::to_string(k + 1);
  b.mass = L.mass;
  b.r_G = Rt * (L.com_mm * 1e-3 - offset);
  b.I_G = Rt * alpha5_tensor(L) * Rt.transpose();
  b.volume = L.volume_L * 1e-3;
  b.r_B = Rt * (L.cob_mm * 1e-3 - offset);

  const AlphaCylinder c = alpha5_cylinder(k);
  const double r = kAlphaRadius, area = kAlphaPi * r * r;
  const Matrix3 transverse = Matrix3::Identity() - c.axis * c.axis.transpose();
  Matrix6 MA_c = Matrix6::Zero();
  MA_c.topLeftCorner<3, 3>() = rho * area * c.length * transverse;
  MA_c.bottomRightCorner<3, 3>() = rho * area * std::pow(c.length, 3) / 12.0 * transverse;
  b.M_A = shift_inertia(MA_c, c.centre);

  // drag along the DH axis closest to the cylinder's axis (x₂ for link 2, see above)
  int axial = 0;
  c.axis.cwiseAbs().maxCoeff(&axial);
  const double drag = 0.5 * rho * kCylinderCd * 2.0 * r * c.length;
  const double rot_drag = rho * kCylinderCd * r * std::pow(c.length, 4) / 32.0;
  b.damping.r_D = c.centre;
  for (int a = 0; a < 3; ++a) {
    b.damping.D_quad[a] = a == axial ? 0.0 : drag;
    b.damping.D_quad[3 + a] = a == axial ? 0.0 : rot_drag;
  }
  if (k == 3) {
    const double jaw_drag = 0.5 * rho * kJawCd * kJawDragArea;
    const Vector3 jaw(0.0, 0.0, 0.0);
    const double y_D = (drag * c.centre[1] + jaw_drag * jaw[1]) / (drag + jaw_drag);
    b.damping.r_D = Vector3(0.0, y_D, 0.0);
    const double lever = std::pow(std::abs(c.centre[1] - y_D), 3) * drag +
                         std::pow(std::abs(jaw[1] - y_D), 3) * jaw_drag;
    for (int a : {0, 2}) {
      b.damping.D_quad[a] += jaw_drag;
      b.damping.D_quad[3 + a] += lever;
    }
    b.damping.D_quad[1] = 0.5 * rho * kEndCd * area;  // the free end, along the wrist axis
    Matrix6 MA_jaw = Matrix6::Zero();
    MA_jaw(0, 0) = MA_jaw(2, 2) = kJawAddedMass * rho / 1000.0;
    b.M_A += shift_inertia(MA_jaw, jaw);
  }
  return b;
}

/// The BlueROV2 Heavy alone, von Benzon Table A1 (§1.3), body frame at its CoG, NED:
/// m = 13.5 kg, V = 0.0134 m³ (B − W = −0.98 N with ρ = 1000, g = 9.82), r_B = (0, 0, −0.01) m,
/// I_G = diag(0.26, 0.23, 0.37) kg m², M_A = diag(6.36, 7.12, 18.68, 0.189, 0.135, 0.222),
/// D_lin = diag(13.7, 0, 33.0, 0, 0.8, 0), D_quad = (141, 217, 190, 1.19, 0.47, 1.5).
/// M_A and the damping scale with ρ / 1000 (0 in the dry model).
[[nodiscard]] inline BodyParameters bluerov2_heavy_body(double rho) {
  BodyParameters b;
  b.name = "vehicle";
  b.mass = 13.5;
  b.r_G = Vector3::Zero();
  b.I_G = Vector3(0.26, 0.23, 0.37).asDiagonal();
  b.volume = 0.0134;
  b.r_B = Vector3(0.0, 0.0, -0.01);
  Vector6 ma, lin;
  ma << 6.36, 7.12, 18.68, 0.189, 0.135, 0.222;
  lin << 13.7, 0.0, 33.0, 0.0, 0.8, 0.0;
  const double s = rho / 1000.0;
  b.M_A = (s * ma).asDiagonal();
  b.damping.D_lin = (s * lin).asDiagonal();
  b.damping.D_quad << 141.0, 217.0, 190.0, 1.19, 0.47, 1.5;
  b.damping.D_quad *= s;
  return b;
}

/// Where the Alpha 5's DH frame 0 sits in the vehicle frame (see "Mount" in @file): parallel to
/// the NED body axes (z₀ down, the housing pointing aft), 0.19 m forward and 0.131 m below the
/// vehicle's CoG, under the bow.
[[nodiscard]] inline Transform alpha5_mount() {
  Transform m;
  m.r = Vector3(0.19, 0.0, 0.131);
  return m;
}

/// The float that trims the arm (ASSUMPTION, as §1.3 recommends; TUHH carry 0.899 kg-equivalent
/// and Reach's product sheet gives 0.9 kg in water): a displaced volume whose buoyancy cancels
/// the wet weight of the housing and links 1-4 (the data sheet's masses minus ρ × volumes), its
/// own mass neglected, centred at the mount's x, 0.10 m above the CoG (near the top of the
/// 0.254 m high frame).
/// With it the whole system is as buoyant as the vehicle alone: B − W = −0.98 N.
struct TrimFloat {
  double volume;   ///< [m³]
  Vector3 centre;  ///< in the vehicle frame [m]
};

[[nodiscard]] inline TrimFloat alpha5_trim_float() {
  // wet mass [kg] in fresh water (ρ = 1000 kg/m³, that of von Benzon's set: 1 L weighs 1 kg)
  double wet_mass = detail::alpha5_housing().mass - detail::alpha5_housing().volume_L;
  for (int k = 0; k < 4; ++k)
    wet_mass += detail::alpha5_link(k).mass - detail::alpha5_link(k).volume_L;
  return {wet_mass / 1000.0, Vector3(alpha5_mount().r[0], 0.0, -0.10)};
}

/// Body 0 of the platform: the BlueROV2 Heavy with the Alpha 5's housing (Reach link 0, fixed
/// at the mount) and the trim float lumped in: masses, first moments and inertias added about
/// the common CoG, volumes and centres of buoyancy added. The added mass and damping are the
/// vehicle's (ASSUMPTION: the housing's and the float's are negligible beside them).
[[nodiscard]] inline BodyParameters bluerov2_heavy_with_mount_body(double rho) {
  const BodyParameters v = bluerov2_heavy_body(rho);
  const detail::AlphaLink h = detail::alpha5_housing();
  const Transform mount = alpha5_mount();
  const TrimFloat f = alpha5_trim_float();
  const Vector3 h_G = mount.r + mount.R * (h.com_mm * 1e-3);
  const Vector3 h_B = mount.r + mount.R * (h.cob_mm * 1e-3);
  const Matrix3 h_I = mount.R * detail::alpha5_tensor(h) * mount.R.transpose();
  BodyParameters b = v;
  b.mass = v.mass + h.mass;
  b.r_G = (v.mass * v.r_G + h.mass * h_G) / b.mass;
  b.I_G = v.I_G + detail::point_inertia(v.mass, v.r_G - b.r_G) + h_I +
          detail::point_inertia(h.mass, h_G - b.r_G);
  const double h_V = h.volume_L * 1e-3;
  b.volume = v.volume + h_V + f.volume;
  b.r_B = (v.volume * v.r_B + h_V * h_B + f.volume * f.centre) / b.volume;
  return b;
}

/// The platform: BlueROV2 Heavy (body 0, with the arm's housing and trim float), the Alpha 5's
/// four joints in standard DH (data sheet Table 1, §3: a, α, d, θ offset per row, q_DH = q_URDF),
/// links 1-4 from alpha5_link_body, the tool frame Rz(−π/2) at frame 4's origin (Table 1's
/// tool row; x₅ is the approach direction), no current (a scenario sets it).
///
/// No joint friction (ASSUMPTION). edxmorgan's identified viscous values (2.396, 2.236, 0.820,
/// 0.357 N m s/rad, §2.3) belong with the gear motors' reflected rotor inertia, which neither
/// the data sheet nor this model has: on the bare links they give time constants I/b down to
/// 0.2 ms (wrist roll: 6.3e-5 kg m² against 0.357 N m s/rad), a stiffness that RK4 at 1 ms
/// cannot integrate (it diverges in a few steps).
[[nodiscard]] inline ChainParameters bluerov2_alpha5_parameters() {
  ChainParameters p;
  p.name = "bluerov2_alpha5";
  p.environment.rho = 1000.0;
  p.environment.g = 9.82;
  p.vehicle = bluerov2_heavy_with_mount_body(p.environment.rho);
  p.mount = alpha5_mount();
  for (int k = 0; k < 4; ++k) {
    const detail::AlphaLink L = detail::alpha5_link(k);
    p.joints.push_back({JointType::Revolute, L.a, L.alpha, L.d, L.theta, 0.0});
    p.links.push_back(alpha5_link_body(k, p.environment.rho));
  }
  const double c = std::cos(-detail::kAlphaPi / 2), s = std::sin(-detail::kAlphaPi / 2);
  p.tool.R << c, -s, 0, s, c, 0, 0, 0, 1;
  return p;
}

}  // namespace uvms
