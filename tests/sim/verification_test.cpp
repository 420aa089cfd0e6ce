// The verification cases of config/verification/ (README "Verification"): the plant flown as a
// free rigid body with the aerodynamics, the cables, the SAS and (where stated) gravity switched
// off, against solutions derived here, independently of models/plant.cpp.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "sim/config/load.hpp"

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

}  // namespace
}  // namespace wtsim::sim
