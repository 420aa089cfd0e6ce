// The verification cases of config/verification/ (docs/verification.md): the plant flown as a
// free rigid body with the aerodynamics, the cables, the SAS and (where stated) gravity switched
// off, against solutions derived here, independently of models/plant.cpp.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "sim/config/load.hpp"
#include "sim/linearize.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {
namespace {

const std::string kDir = WTSIM_SOURCE_DIR "/config/verification/";
constexpr double kDeg = M_PI / 180;

/// The run's time history in the CSV's units (deg, deg/s, m).
struct Rows final : RowSink {
  std::vector<std::string> cols;
  std::vector<std::vector<double>> rows;
  void begin(const std::vector<std::string>& c) override { cols = c; }
  void row(const double* v, std::size_t n) override { rows.emplace_back(v, v + n); }
  std::size_t idx(const std::string& name) const {
    const auto it = std::find(cols.begin(), cols.end(), name);
    EXPECT_NE(it, cols.end()) << name;
    return static_cast<std::size_t>(it - cols.begin());
  }
};

Rows fly(const std::string& file, const std::vector<std::string>& sets = {}) {
  const Scenario sc = load_scenario(kDir + file, sets);
  EXPECT_EQ(sc.cases.size(), 1u);
  Rows rows;
  const RunResult r = simulate(sc, sc.cases.front(), sc.imus.at("ideal"), 1, &rows);
  EXPECT_EQ(r.status, RunStatus::ok) << r.message;
  EXPECT_NE(r.message.find("sas.enabled is false"), std::string::npos) << r.message;
  return rows;
}

using Vec3 = std::array<double, 3>;

/// Euler's equations for principal axes, torque-free: I1 ṗ = (I2 − I3) q r and cyclically.
Vec3 euler_rhs(const Vec3& I, const Vec3& w) {
  return {(I[1] - I[2]) / I[0] * w[1] * w[2], (I[2] - I[0]) / I[1] * w[2] * w[0],
          (I[0] - I[1]) / I[2] * w[0] * w[1]};
}

/// One classical RK4 step of euler_rhs.
Vec3 rk4_step(const Vec3& I, const Vec3& w, double h) {
  auto add = [](const Vec3& a, const Vec3& b, double s) { return Vec3{a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; };
  const Vec3 k1 = euler_rhs(I, w), k2 = euler_rhs(I, add(w, k1, h / 2)), k3 = euler_rhs(I, add(w, k2, h / 2)),
             k4 = euler_rhs(I, add(w, k3, h));
  Vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = w[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return out;
}

/// R_TB of 3-2-1 Euler angles [rad], written out: Rz(ψ) Ry(θ) Rx(φ).
std::array<Vec3, 3> rotation(double phi, double theta, double psi) {
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta),
               cp = std::cos(psi), sp = std::sin(psi);
  return {{{ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp},
           {ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp},
           {-st, sf * ct, cf * ct}}};
}

TEST(Verification, TorqueFreeAsymmetricBodyFollowsEulersEquations) {
  // config/verification/torque_free.yaml: I = diag(1.4, 18, 19) kg m², rates (20, 5, 10) deg/s,
  // no load of any kind. Reference: RK4 of Euler's equations at 1e-4 s (local error ~ (|ω| h)^5,
  // about 1e-20 rad/s per step here), compared at every 200 Hz log row over 20 s.
  const Vec3 I = {1.4, 18.0, 19.0};
  const Rows h = fly("torque_free.yaml");
  ASSERT_EQ(h.rows.size(), 4001u);  // 0 .. 20 s at 200 Hz
  const std::size_t ct = h.idx("t_s"), cp = h.idx("p_deg_s"), cq = h.idx("q_deg_s"), cr = h.idx("r_deg_s"),
                    cphi = h.idx("phi_deg"), cth = h.idx("theta_deg"), cpsi = h.idx("psi_deg");
  Vec3 w = {20 * kDeg, 5 * kDeg, 10 * kDeg};
  double t = 0, worst_deg_s = 0;
  // T = ½ ωᵀ I ω and H_T = R_TB I ω (the angular momentum in the inertial frame T, constant).
  auto energy = [&](const Vec3& v) { return 0.5 * (I[0] * v[0] * v[0] + I[1] * v[1] * v[1] + I[2] * v[2] * v[2]); };
  const double T0 = energy(w);
  const Vec3 H0_T = {I[0] * w[0], I[1] * w[1], I[2] * w[2]};  // level at t = 0: R_TB = identity
  const double H0 = std::sqrt(H0_T[0] * H0_T[0] + H0_T[1] * H0_T[1] + H0_T[2] * H0_T[2]);
  double worst_T = 0, worst_Hmag = 0, worst_H_T = 0;
  for (const auto& r : h.rows) {
    while (t < r[ct] - 1e-12) {
      const double step = std::min(1e-4, r[ct] - t);
      w = rk4_step(I, w, step);
      t += step;
    }
    for (int i = 0; i < 3; ++i) worst_deg_s = std::max(worst_deg_s, std::fabs(r[cp + i] - w[i] / kDeg));
    (void)cq;
    (void)cr;
    const Vec3 ws = {r[cp] * kDeg, r[cq] * kDeg, r[cr] * kDeg};
    worst_T = std::max(worst_T, std::fabs(energy(ws) - T0) / T0);
    const Vec3 Hb = {I[0] * ws[0], I[1] * ws[1], I[2] * ws[2]};
    worst_Hmag = std::max(worst_Hmag, std::fabs(std::sqrt(Hb[0] * Hb[0] + Hb[1] * Hb[1] + Hb[2] * Hb[2]) - H0) / H0);
    const auto R = rotation(r[cphi] * kDeg, r[cth] * kDeg, r[cpsi] * kDeg);
    for (int i = 0; i < 3; ++i) {
      const double Hi = R[i][0] * Hb[0] + R[i][1] * Hb[1] + R[i][2] * Hb[2];
      worst_H_T = std::max(worst_H_T, std::fabs(Hi - H0_T[i]) / H0);
    }
  }
  std::cout << "[ measured ] rates " << worst_deg_s << " deg/s, T " << worst_T << ", |H| " << worst_Hmag << ", H_T "
            << worst_H_T << "\n";
  EXPECT_LT(worst_deg_s, 1e-3) << "body rates against Euler's equations [deg/s]";  // 1.3e-10 measured
  // The plant's RK4 at up to 5 ms conserves both to rounding (6e-15 and 3e-15 measured, gcc 12
  // -O3): 1e-11 leaves room for another compiler, and still catches any lost term.
  EXPECT_LT(worst_T, 1e-11) << "relative change of the rotational kinetic energy";
  EXPECT_LT(worst_Hmag, 1e-11) << "relative change of |H|";
  // H_T also holds its direction: checks the attitude the plant integrates, not only its rates
  // (bounded by the Euler angles' rounding and the quaternion's renormalisation; 2.5e-13 measured).
  EXPECT_LT(worst_H_T, 1e-10) << "change of H in T relative to |H|";
}

TEST(Verification, AxisymmetricBodyPrecessesAtTheClosedFormRate) {
  // config/verification/precession.yaml: I1 = I2 = 10, I3 = 18 kg m², ω0 = (10, 0, 30) deg/s.
  // Euler: ṗ = −Ω q, q̇ = Ω p, ṙ = 0 with Ω = (I3 − I1)/I1 · r0, so p = p0 cos Ωt, q = p0 sin Ωt.
  const double I1 = 10, I3 = 18, p0 = 10, r0 = 30;  // [kg m²], [deg/s]
  const double Omega = (I3 - I1) / I1 * r0 * kDeg;  // [rad/s]
  const Rows h = fly("precession.yaml");
  ASSERT_EQ(h.rows.size(), 4001u);
  const std::size_t ct = h.idx("t_s"), cp = h.idx("p_deg_s"), cq = h.idx("q_deg_s"), cr = h.idx("r_deg_s");
  double worst = 0;
  for (const auto& r : h.rows) {
    const double t = r[ct];
    worst = std::max({worst, std::fabs(r[cp] - p0 * std::cos(Omega * t)), std::fabs(r[cq] - p0 * std::sin(Omega * t)),
                      std::fabs(r[cr] - r0)});
  }
  std::cout << "[ measured ] rates " << worst << " deg/s\n";
  EXPECT_LT(worst, 1e-8) << "body rates against the closed-form precession [deg/s]";  // 1.3e-11 measured
}

TEST(Verification, BodyDroppedFromRestFallsAsHalfGTSquared) {
  // config/verification/drop.yaml: from rest, gravity only: z = g t²/2 (z down in T), x = y = 0,
  // the attitude stays level. RK4 integrates a quadratic exactly: only rounding is left.
  const double g = 9.80665;
  const Rows h = fly("drop.yaml");
  ASSERT_EQ(h.rows.size(), 401u);  // 0 .. 2 s
  const std::size_t ct = h.idx("t_s"), cx = h.idx("x_m"), cy = h.idx("y_m"), cz = h.idx("z_m"),
                    cth = h.idx("theta_deg");
  double worst_z = 0, worst_xy = 0, worst_att = 0;
  for (const auto& r : h.rows) {
    worst_z = std::max(worst_z, std::fabs(r[cz] - 0.5 * g * r[ct] * r[ct]));
    worst_xy = std::max({worst_xy, std::fabs(r[cx]), std::fabs(r[cy])});
    worst_att = std::max(worst_att, std::fabs(r[cth]));
  }
  std::cout << "[ measured ] z " << worst_z << " m, x y " << worst_xy << " m, theta " << worst_att << " deg\n";
  EXPECT_LT(worst_z, 1e-6) << "z against g t^2/2 [m]";  // 1.1e-14 measured
  EXPECT_LT(worst_xy, 1e-12) << "x, y [m]";
  EXPECT_LT(worst_att, 1e-12) << "theta [deg]";
  // The 2 s end point by hand: 9.80665 · 4 / 2 = 19.6133 m.
  EXPECT_NEAR(h.rows.back()[cz], 19.6133, 1e-6);
}

TEST(Verification, GravityComesFromTheConfig) {
  // The same drop at g = 1.62 m/s² (the Moon): z(2 s) = 1.62 · 4 / 2 = 3.24 m.
  const Rows h = fly("drop.yaml", {"environment.gravity_mps2=1.62"});
  EXPECT_NEAR(h.rows.back()[h.idx("z_m")], 3.24, 1e-6);
}

// ---- The cable rig (config/verification/cable_rig.yaml) -------------------------------------

/// The rig's small-oscillation model about the tunnel centre, level (g = 0: every cable straight
/// and carrying its pre-tension), derived here from the cables' parameters and not from
/// models/cable.cpp. Coordinates q = (d_T, θ): the CM's displacement in T and the body's small
/// rotation (at level, body axes are T's). A segment from the attachment P toward its anchor, unit
/// vector e, length l, tension T, resists a displacement u of P with K = k e eᵀ + T/l (I − e eᵀ)
/// (its stretch, and its tension turning with it); a sliding eyelet's one tension over both
/// segments gives K = k (e1 + e2)(e1 + e2)ᵀ + T Σ (I − eᵢ eᵢᵀ)/lᵢ. P moves by u = d + θ × r
/// = Γ q with Γ = [I, −[r×]], and the moment about the CM is r × F, so K6 = Σ Γᵀ K Γ. No
/// attachment carries a net force at the centre (each cable is straight through it), so
/// rotating r adds no stiffness of its own. M6 = diag(m I, I_B). Modes: K6 v = ω² M6 v.
struct RigModel {
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero(), K = Eigen::Matrix<double, 6, 6>::Zero();
};

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& r) {
  Eigen::Matrix3d X;
  X << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return X;
}

RigModel rig_model(const Scenario& sc) {
  RigModel m;
  const auto& af = sc.plant.airframe;
  m.M.topLeftCorner<3, 3>() = af.mass_kg * Eigen::Matrix3d::Identity();
  m.M.bottomRightCorner<3, 3>() = af.inertia_B;
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  for (const auto& c : sc.plant.cables) {
    const Eigen::Vector3d r = c.attach_B, d1 = c.anchor1_T - r, d2 = c.anchor2_T - r;
    const double l1 = d1.norm(), l2 = d2.norm();
    const Eigen::Vector3d e1 = d1 / l1, e2 = d2 / l2;
    EXPECT_LT((e1 + e2).norm(), 1e-12) << c.name << " must run straight through its attachment";
    Eigen::Matrix3d Kp;
    if (c.kind == models::CableKind::pulley) {
      const double T = c.pretension_N + c.stiffness_N_m * (l1 + l2 - c.rest_length1_m);
      Kp = c.stiffness_N_m * (e1 + e2) * (e1 + e2).transpose() + T / l1 * (I3 - e1 * e1.transpose()) +
           T / l2 * (I3 - e2 * e2.transpose());
    } else {
      const double T1 = c.pretension_N + c.stiffness_N_m * (l1 - c.rest_length1_m);
      const double T2 = c.pretension_N + c.stiffness_N_m * (l2 - c.rest_length2_m);
      Kp = c.stiffness_N_m * (e1 * e1.transpose() + e2 * e2.transpose()) + T1 / l1 * (I3 - e1 * e1.transpose()) +
           T2 / l2 * (I3 - e2 * e2.transpose());
    }
    Eigen::Matrix<double, 3, 6> G;
    G << I3, -cross_matrix(r);
    m.K += G.transpose() * Kp * G;
  }
  return m;
}

/// ω [rad/s] of the dominant oscillation in y (5 ms rows), by a second-order linear prediction
/// y[n] = a1 y[n−1] + a2 y[n−2] fitted over every row in least squares (Prony): the roots of
/// z² − a1 z − a2 are e^{(σ ± iω) h}. Several series fit one recurrence together.
std::complex<double> prony_root(const std::vector<std::vector<double>>& series, double h) {
  Eigen::Matrix2d AtA = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Atb = Eigen::Vector2d::Zero();
  for (const auto& y : series)
    for (std::size_t n = 2; n < y.size(); ++n) {
      const Eigen::Vector2d a(y[n - 1], y[n - 2]);
      AtA += a * a.transpose();
      Atb += a * y[n];
    }
  const Eigen::Vector2d c = AtA.ldlt().solve(Atb);
  const std::complex<double> disc = std::sqrt(std::complex<double>(c(0) * c(0) + 4 * c(1), 0));
  const std::complex<double> z = (c(0) + disc) / 2.0;
  const std::complex<double> zc = (c(0) - disc) / 2.0;
  return std::log(z.imag() >= 0 ? z : zc) / h;  // σ + iω
}

std::string vec_set(const std::string& key, const Eigen::Vector3d& v) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s=[%.17g,%.17g,%.17g]", key.c_str(), v.x(), v.y(), v.z());
  return buf;
}

/// What flying one mode from its own shape shows: its frequency [rad/s] and the largest of the
/// other oscillating modes' coordinates relative to its own.
struct FlownMode {
  double omega = 0, others = 0;
};

FlownMode fly_mode(const std::vector<std::string>& rig_sets, const RigModel& rig,
                   const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>& es, int i,
                   double amplitude, double log_rate_hz) {
  Eigen::Matrix<double, 6, 1> v = es.eigenvectors().col(i);
  v *= amplitude / std::max(v.head<3>().cwiseAbs().maxCoeff(), v.tail<3>().cwiseAbs().maxCoeff());
  std::vector<std::string> sets = rig_sets;
  sets.push_back(vec_set("initial_state.position_m", v.head<3>()));
  // At level, a small body rotation θ is the 3-2-1 angles' increment to first order.
  sets.push_back(vec_set("initial_state.attitude_deg", v.tail<3>() / kDeg));
  const Rows h = fly("cable_rig.yaml", sets);
  const std::size_t cx = h.idx("x_m"), cphi = h.idx("phi_deg");
  // The modal coordinates η_j = v_jᵀ M q (the eigenvectors are M-orthonormal), q from the history.
  std::vector<std::vector<double>> own(1);
  double worst_other = 0, own_peak = 0;
  for (const auto& r : h.rows) {
    Eigen::Matrix<double, 6, 1> q;
    for (int k = 0; k < 3; ++k) q(k) = r[cx + k], q(3 + k) = r[cphi + k] * kDeg;
    const Eigen::Matrix<double, 6, 1> eta = es.eigenvectors().transpose() * rig.M * q;
    own[0].push_back(eta(i));
    own_peak = std::max(own_peak, std::fabs(eta(i)));
    for (int j = 0; j < 6; ++j)
      if (j != i && std::fabs(es.eigenvalues()(j)) > 1e-9) worst_other = std::max(worst_other, std::fabs(eta(j)));
  }
  return {prony_root(own, 1.0 / log_rate_hz).imag(), worst_other / own_peak};
}

/// The rig's modes by hand, then each mode flown from its own shape at two amplitudes (at most
/// 1 mm or 1 mrad, then 0.2 mm or 0.2 mrad): the flown frequency against ω, and the other modes
/// left quiet. What separates them is the motion's nonlinearity (geometry, ω × Iω), which
/// shrinks with the amplitude; an error in the hand model would not.
void check_rig_modes(const std::vector<std::string>& rig_sets, int expected_free_modes) {
  const Scenario sc = load_scenario(kDir + "cable_rig.yaml", rig_sets);
  const RigModel rig = rig_model(sc);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(rig.K, rig.M);
  ASSERT_EQ(es.info(), Eigen::Success);
  int free_modes = 0;
  for (int i = 0; i < 6; ++i) {
    const double w2 = es.eigenvalues()(i);
    if (std::fabs(w2) < 1e-9) {  // no cable stiffness on this shape: not an oscillation
      ++free_modes;
      continue;
    }
    ASSERT_GT(w2, 0) << "the rig's stiffness must be positive semi-definite";
    const double omega = std::sqrt(w2);
    const FlownMode big = fly_mode(rig_sets, rig, es, i, 1e-3, sc.run.log_rate_hz);
    const FlownMode small = fly_mode(rig_sets, rig, es, i, 2e-4, sc.run.log_rate_hz);
    std::cout << "[ measured ] mode " << i << ": hand " << omega << " rad/s, flown " << small.omega
              << " rad/s (" << big.omega << " at 5x the amplitude), other modes " << small.others << " ("
              << big.others << ") of its amplitude\n";
    // Measured at 0.2 mm: within 2e-5 of ω, the others at most 1.4e-3 (the offset rig's 7 rad/s
    // mode; RK4 at 5 ms adds only (ωh)⁴/120 < 1e-7 to the phase).
    EXPECT_NEAR(small.omega / omega, 1.0, 1e-4) << "mode " << i << " frequency against the hand derivation";
    EXPECT_LT(small.others, 5e-3) << "mode " << i << " shape: the other modes stay quiet";
    // The residual is the nonlinearity: ∝ amplitude (4.7-5.0 x measured); 1e-9 is its floor.
    EXPECT_GT(big.others, 3 * small.others - 1e-9) << "mode " << i << ": what is left does not shrink with amplitude";
  }
  EXPECT_EQ(free_modes, expected_free_modes) << "shapes with no cable stiffness";
}

TEST(Verification, DefaultRigModesMatchTheHandDerivedCableStiffness) {
  // The default rig by hand (config/rig.yaml, g = 0): the front cable, clamped at the CM
  // (r = 0), 2 × 3.25 m along y with T0 = 2150 N and k = 2000 N/m: 2 T0 / l = 1323.1 N/m
  // in x and z, 2 k = 4000 N/m in y. The rear eyelet at r = (−0.80, 0, 0) on a vertical
  // cable 2 × 2.75 m, T0 = 300 N: 2 T0 / l = 218.18 N/m in x and y, none along z (it slides).
  // So surge ω² = (1323.1 + 218.18) / 30 (7.168 rad/s), heave ω² = 1323.1 / 30 (6.641 rad/s),
  // sway and yaw coupled through the rear eyelet (and yaw to roll through Ixz), and pitch and
  // roll have no cable stiffness at all: both attachments lie on the body's x axis and the rear
  // eyelet slides along z. The aerodynamics hold those two (docs/defaults.md "Default rig").
  const Scenario sc = load_scenario(kDir + "cable_rig.yaml");
  const RigModel rig = rig_model(sc);
  EXPECT_NEAR(rig.K(0, 0), 2 * 2150 / 3.25 + 2 * 300 / 2.75, 1e-9);  // surge [N/m]
  EXPECT_NEAR(rig.K(1, 1), 2 * 2000 + 2 * 300 / 2.75, 1e-9);       // sway
  EXPECT_NEAR(rig.K(2, 2), 2 * 2150 / 3.25, 1e-9);                 // heave
  EXPECT_NEAR(rig.K(5, 5), 0.8 * 0.8 * 2 * 300 / 2.75, 1e-9);      // yaw [N m/rad]
  EXPECT_NEAR(rig.K(3, 3), 0.0, 1e-12);                            // roll
  EXPECT_NEAR(rig.K(4, 4), 0.0, 1e-12);                            // pitch
  check_rig_modes({}, 2);
}

TEST(Verification, OffsetRigModesCoupleAllSixDegreesOfFreedom) {
  // The same cables moved off the body's x axis (the front 0.30 m ahead of the CM and 0.15 m
  // above it, the rear eyelet 0.10 m below), each still straight through its attachment: pitch
  // and roll now have stiffness and all six coordinates couple, which checks the moment arms
  // and the rotation terms, not only the point stiffnesses. One shape stays free: the rotation
  // about the line through the two attachments, which moves neither.
  check_rig_modes({"cables.front.attach_m=[-1.60,0,-0.15]", "cables.front.anchor1_m=[0.30,-3.25,-0.15]",
                   "cables.front.anchor2_m=[0.30,3.25,-0.15]", "cables.rear.attach_m=[-2.70,0,0.10]",
                   "cables.rear.anchor1_m=[-0.80,0,-2.75]", "cables.rear.anchor2_m=[-0.80,0,2.75]"},
                  1);
}

TEST(Verification, CableRigConservesTotalEnergyOverAMinute) {
  // Gravity back on (the model sags about 0.22 m onto the front cable: a large, nonlinear
  // motion), no damping, no aerodynamics: kinetic + gravity + strain energy is constant. A
  // segment's strain energy from its rest length L0 is ∫ (T0 + k (s − L0)) ds = T0 (l − L0)
  // + k (l − L0)²/2 (the sliding eyelet's in l1 + l2); gravity's is −m g z (z down).
  const std::vector<std::string> sets = {"environment.gravity_mps2=9.80665", "initial_state.position_m=[0.05,0.04,0]",
                                         "initial_state.attitude_deg=[0,0,3]", "initial_state.rates_deg_s=[0,0,4]"};
  const Scenario sc = load_scenario(kDir + "cable_rig.yaml", sets);
  const Rows h = fly("cable_rig.yaml", sets);
  ASSERT_EQ(h.rows.size(), 12001u);  // 0 .. 60 s
  const double m = sc.plant.airframe.mass_kg, g = 9.80665;
  const Eigen::Matrix3d& I = sc.plant.airframe.inertia_B;
  const std::size_t cx = h.idx("x_m"), cv = h.idx("vx_mps"), cphi = h.idx("phi_deg"), cp = h.idx("p_deg_s"),
                    cslack = h.idx("slack");
  double E0 = 0, worst = 0, ke_peak = 0, z_low = 0;
  for (std::size_t n = 0; n < h.rows.size(); ++n) {
    const auto& r = h.rows[n];
    ASSERT_EQ(r[cslack], 0.0) << "no cable may go slack (the strain energy assumes tension)";
    const Eigen::Vector3d p(r[cx], r[cx + 1], r[cx + 2]), v(r[cv], r[cv + 1], r[cv + 2]),
        w(r[cp] * kDeg, r[cp + 1] * kDeg, r[cp + 2] * kDeg);
    const auto Ra = rotation(r[cphi] * kDeg, r[cphi + 1] * kDeg, r[cphi + 2] * kDeg);
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = Ra[i][j];
    const double ke = 0.5 * m * v.squaredNorm() + 0.5 * w.dot(I * w);
    double E = ke - m * g * p.z();
    for (const auto& c : sc.plant.cables) {
      const Eigen::Vector3d P = p + R * c.attach_B;
      const double l1 = (c.anchor1_T - P).norm(), l2 = (c.anchor2_T - P).norm();
      auto strain = [&](double s) { return c.pretension_N * s + 0.5 * c.stiffness_N_m * s * s; };
      E += c.kind == models::CableKind::pulley ? strain(l1 + l2 - c.rest_length1_m)
                                                 : strain(l1 - c.rest_length1_m) + strain(l2 - c.rest_length2_m);
    }
    if (n == 0) E0 = E;
    worst = std::max(worst, std::fabs(E - E0));
    ke_peak = std::max(ke_peak, ke);
    z_low = std::max(z_low, p.z());
  }
  std::cout << "[ measured ] energy drift " << worst << " J against a kinetic-energy peak of " << ke_peak
            << " J; lowest z " << z_low << " m\n";
  EXPECT_GT(z_low, 0.3) << "the sag must really be flown";
  // RK4 at h = 5 ms shrinks an oscillation's energy by (ωh)⁶/72 per step: at the sway mode's
  // 11.9 rad/s, 6.3e-10, so at most 7.6e-6 over 12,000 steps if all of it were in that mode
  // (7.9e-7 measured). 2e-5 leaves room; a wrong or missing force term would show at O(1).
  EXPECT_LT(worst / ke_peak, 2e-5) << "total energy drift relative to the kinetic-energy peak";
}

// ---- The free response, aerodynamics on and the SAS off (config/verification/free_response.yaml)

/// The small body rotation [rad, body axes] that takes R0 to R: R = R0 (I + [θ×]) to first order.
Eigen::Vector3d small_rotation(const Eigen::Matrix3d& R0, const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d D = R0.transpose() * R;
  return 0.5 * Eigen::Vector3d(D(2, 1) - D(1, 2), D(0, 2) - D(2, 0), D(1, 0) - D(0, 1));
}

Eigen::Matrix3d rotation_matrix(double phi, double theta, double psi) {
  const auto Ra = rotation(phi, theta, psi);
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = Ra[i][j];
  return R;
}

TEST(Verification, FreeResponseWithTheSasOffFliesTheLinearModelsModes) {
  // Each oscillatory mode λ = σ ± iω of the SAS-off linear model (sim/linearize.cpp, central
  // differences of the plant about the trim) is flown, by the nonlinear plant, from the initial
  // state trim + Re(v) (v its eigenvector, at most 1 mm or 1 mrad). Its modal coordinate
  // η(t) = wᴴ δx(t) (w the left eigenvector, δx rebuilt from the history) then goes as ½ e^{λt};
  // a first-order linear prediction η[n] = z η[n−1] fitted over the record gives z = e^{λh}.
  // The flown σ and ω must be the linear model's, to the motion's nonlinearity.
  const Scenario sc = load_scenario(kDir + "free_response.yaml");
  const double wind = sc.cases.front().wind_mps;
  const TrimResult tr = trim(sc, wind);
  const LinearModel lm = linearize(sc, tr);
  ASSERT_EQ(lm.A.rows(), 15);
  const Eigen::EigenSolver<Eigen::MatrixXd> es(lm.A);
  ASSERT_EQ(es.info(), Eigen::Success);
  const Eigen::MatrixXcd V = es.eigenvectors(), W = V.inverse();  // rows of W: left eigenvectors
  const Eigen::Vector3d e0 = tr.euler;
  // Small Euler-angle increments from a small body rotation: ω_B = E(φ, θ) (φ̇, θ̇, ψ̇).
  Eigen::Matrix3d E;
  E << 1, 0, -std::sin(e0.y()), 0, std::cos(e0.x()), std::sin(e0.x()) * std::cos(e0.y()), 0, -std::sin(e0.x()),
      std::cos(e0.x()) * std::cos(e0.y());
  const Eigen::Matrix3d R0 = rotation_matrix(e0.x(), e0.y(), e0.z());
  int flown = 0;
  for (int i = 0; i < 15; ++i) {
    const std::complex<double> lambda = es.eigenvalues()(i);
    if (lambda.imag() < 0.5) continue;  // one of each oscillatory pair
    Eigen::VectorXcd v = V.col(i);
    // Scale and turn the phase so the largest displacement or angle is real and 1e-3.
    int k = 0;
    for (int j = 0; j < 9; ++j)
      if ((j < 3 || j >= 6) && std::abs(v(j)) > std::abs(v(k))) k = j;
    v *= 1e-3 * std::abs(v(k)) / v(k) / std::abs(v(k));
    const Eigen::VectorXd x0 = v.real();
    ASSERT_LT(x0.tail<3>().norm(), 1e-12) << "an airframe mode must not move the held surfaces";
    const std::vector<std::string> sets = {
        vec_set("initial_state.offset.position_m", x0.segment<3>(0)),
        vec_set("initial_state.offset.velocity_mps", x0.segment<3>(3)),
        vec_set("initial_state.offset.attitude_deg", E.inverse() * x0.segment<3>(6) / kDeg),
        vec_set("initial_state.offset.rates_deg_s", x0.segment<3>(9) / kDeg)};
    const Rows h = fly("free_response.yaml", sets);
    const std::size_t cx = h.idx("x_m"), cv = h.idx("vx_mps"), cphi = h.idx("phi_deg"), cp = h.idx("p_deg_s"),
                      cd = h.idx("de_deg");
    std::vector<std::complex<double>> eta;
    for (const auto& r : h.rows) {
      Eigen::VectorXd dx(15);
      for (int j = 0; j < 3; ++j) {
        dx(j) = r[cx + j] - tr.x(models::sx::p + j);
        dx(3 + j) = r[cv + j];
        dx(9 + j) = r[cp + j] * kDeg;
        dx(12 + j) = r[cd + j] * kDeg - tr.surfaces(j);
      }
      dx.segment<3>(6) = small_rotation(R0, rotation_matrix(r[cphi] * kDeg, r[cphi + 1] * kDeg, r[cphi + 2] * kDeg));
      eta.push_back(W.row(i) * dx.cast<std::complex<double>>());
    }
    std::complex<double> num = 0;
    double den = 0;
    for (std::size_t n = 1; n < eta.size(); ++n) {
      num += eta[n] * std::conj(eta[n - 1]);
      den += std::norm(eta[n - 1]);
    }
    const std::complex<double> measured = std::log(num / den) * sc.run.log_rate_hz;
    const double zeta_lin = -lambda.real() / std::abs(lambda), zeta_flown = -measured.real() / std::abs(measured);
    std::cout << "[ measured ] mode " << lambda << " 1/s (zeta " << zeta_lin << "): flown " << measured
              << " (zeta " << zeta_flown << "), |eta(0)| " << std::abs(eta.front()) << "\n";
    // Measured: within 1.5e-5 rad/s of ω and 1.3e-6 1/s of σ at 1 mm / 1 mrad, ζ within 1.2e-6
    // (the nonlinearity, which shrinks with the amplitude, and the 5 ms RK4). 1e-4 of |λ| leaves
    // room and still sees a wrong derivative: with the PWM's 0.017° elevator step at t = 0 (the
    // computer in the loop) the heave mode came out as −0.40 ± 1.03i.
    EXPECT_NEAR(measured.imag(), lambda.imag(), 1e-4 * std::abs(lambda)) << "frequency of mode " << lambda;
    EXPECT_NEAR(measured.real(), lambda.real(), 1e-4 * std::abs(lambda)) << "decay rate of mode " << lambda;
    EXPECT_NEAR(zeta_flown, zeta_lin, 1e-4) << "damping ratio of mode " << lambda;
    ++flown;
  }
  // The default rig at 35 m/s has five oscillatory SAS-off modes (docs/defaults.md "Default rig"): the
  // cable surge and sway, heave, heave-pitch and the Dutch roll.
  EXPECT_EQ(flown, 5);
}

}  // namespace
}  // namespace wtsim::sim
