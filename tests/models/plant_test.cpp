// The cable-mounted rigid body: attitude helpers, quaternion kinematics, and whole-run invariants
// of plant_derivatives integrated with the engine's ARKODE wrapper (energy with conservative
// cables and gravity, angular momentum of a torque-free body, the pendulum period of a pulley
// cable). Each expectation is an analytic result or a conservation law, not the code's formula.
#include "models/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "sim/integrator.hpp"

namespace wtsim::models {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// The plant as an ODE for the engine's integrators; inputs held constant.
class PlantOde final : public sim::OdeSystem {
 public:
  PlantOde(const PlantParams& P, const PlantInputs& u) : P_(P), u_(u) {}
  int rhs(double t, const double* y, double* ydot) noexcept override {
    plant_derivatives(P_, t, y, u_, ydot);
    return 0;
  }

 private:
  const PlantParams& P_;
  PlantInputs u_;
};

PlantState make_state(const Eigen::Vector3d& p_T, const Eigen::Vector3d& v_T, const Eigen::Vector4d& q_TB,
                      const Eigen::Vector3d& w_B) {
  PlantState x = PlantState::Zero();
  x.segment<3>(sx::p) = p_T;
  x.segment<3>(sx::v) = v_T;
  x.segment<4>(sx::q) = q_TB;
  x.segment<3>(sx::w) = w_B;
  return x;
}

Eigen::Matrix3d R_of(const PlantState& x) {
  return Eigen::Quaterniond(x(sx::q), x(sx::q + 1), x(sx::q + 2), x(sx::q + 3)).normalized().toRotationMatrix();
}

// No aerodynamic load: zero density (and all derivatives at their zero defaults).
PlantParams no_aero_params() {
  PlantParams P;
  P.aero.air_density_kg_m3 = 0;
  P.aero.d = AeroDerivatives{};
  P.airframe.mass_kg = 30;
  return P;
}

Eigen::Matrix3d asymmetric_inertia() {
  // Ixx = 3, Iyy = 12, Izz = 14, Ixz = 0.4 (tensor entry −Ixz), plus a small Ixy to break all
  // symmetry; positive definite (diagonally dominant).
  Eigen::Matrix3d I;
  I << 3.0, -0.1, -0.4,
       -0.1, 12.0, 0.0,
       -0.4, 0.0, 14.0;
  return I;
}

// ---------------------------------------------------------------- attitude helpers

TEST(PlantAttitude, EulerRoundTrip) {
  const double sets[][3] = {{0, 0, 0},       {10, 20, 30},    {-45, 60, 170}, {120, -80, -100},
                            {179, 5, -179},  {-3, -89, 45},   {90, 45, 90},   {-150, 30, 0}};
  for (const auto& s : sets) {
    const double phi = s[0] * kDeg, theta = s[1] * kDeg, psi = s[2] * kDeg;
    const Eigen::Vector4d q = quaternion_from_euler(phi, theta, psi);
    const Eigen::Vector3d e = euler_321(rotation_TB(q.data()));
    EXPECT_NEAR(e(0), phi, 1e-9) << "roll for (" << s[0] << ", " << s[1] << ", " << s[2] << ") deg";
    EXPECT_NEAR(e(1), theta, 1e-9) << "pitch for (" << s[0] << ", " << s[1] << ", " << s[2] << ") deg";
    EXPECT_NEAR(e(2), psi, 1e-9) << "yaw for (" << s[0] << ", " << s[1] << ", " << s[2] << ") deg";
  }
}

TEST(PlantAttitude, QuaternionIsTheZYXSequence) {
  // R_TB = Rz(ψ) Ry(θ) Rx(φ), with the elementary rotations written out by hand.
  const double phi = 0.3, theta = -0.4, psi = 1.1;
  Eigen::Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, std::cos(phi), -std::sin(phi), 0, std::sin(phi), std::cos(phi);
  Ry << std::cos(theta), 0, std::sin(theta), 0, 1, 0, -std::sin(theta), 0, std::cos(theta);
  Rz << std::cos(psi), -std::sin(psi), 0, std::sin(psi), std::cos(psi), 0, 0, 0, 1;
  const Eigen::Matrix3d expected = Rz * Ry * Rx;
  const Eigen::Vector4d q = quaternion_from_euler(phi, theta, psi);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15) << "unit quaternion";
  const Eigen::Matrix3d R = rotation_TB(q.data());
  EXPECT_NEAR((R - expected).cwiseAbs().maxCoeff(), 0.0, 1e-14) << "rotation matrix";
}

TEST(PlantAttitude, PositivePitchRaisesTheNose) {
  // θ = 30°, z down: the nose (x_B) points forward and up, (cos θ, 0, −sin θ) in T.
  const Eigen::Vector4d q = quaternion_from_euler(0, 30 * kDeg, 0);
  const Eigen::Vector3d nose_T = rotation_TB(q.data()) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(nose_T.x(), std::cos(30 * kDeg), 1e-15) << "nose x";
  EXPECT_NEAR(nose_T.y(), 0.0, 1e-15) << "nose y";
  EXPECT_NEAR(nose_T.z(), -0.5, 1e-15) << "nose z (up is −z)";
}

// ---------------------------------------------------------------- instantaneous derivatives

TEST(PlantKinematics, QuaternionRateMatchesTheExactRotation) {
  // With ω_B constant, q(t) = q0 ⊗ (cos(|ω|t/2), ω̂ sin(|ω|t/2)) exactly; its central difference
  // at t = 0 (h = 1e-6: truncation |ω|³h²/48 ≈ 1e-14, round-off ε/h ≈ 1e-10) is q̇(0).
  const Eigen::Vector4d q0v = quaternion_from_euler(0.4, -0.3, 2.0);
  const Eigen::Quaterniond q0(q0v(0), q0v(1), q0v(2), q0v(3));
  const Eigen::Vector3d w_B(0.3, -0.2, 0.5);
  auto q_at = [&](double t) {
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(w_B.norm() * t, w_B.normalized()));
    return Eigen::Quaterniond(q0 * dq);
  };
  const double h = 1e-6;
  const Eigen::Quaterniond qp = q_at(h), qm = q_at(-h);
  const Eigen::Vector4d qdot_fd((qp.w() - qm.w()) / (2 * h), (qp.x() - qm.x()) / (2 * h),
                                (qp.y() - qm.y()) / (2 * h), (qp.z() - qm.z()) / (2 * h));
  const PlantParams P = no_aero_params();
  const PlantState x = make_state(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), q0v, w_B);
  PlantState xdot;
  plant_derivatives(P, 0, x.data(), PlantInputs{}, xdot.data());
  const char* names[] = {"qdot_w", "qdot_x", "qdot_y", "qdot_z"};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(xdot(sx::q + i), qdot_fd(i), 1e-8) << names[i];
}

TEST(PlantKinematics, FreeFallWithoutCables) {
  // No cables, no air load: ṗ = v, v̇ = g, and the accelerometer (specific force) reads zero.
  const PlantParams P = no_aero_params();
  const Eigen::Vector3d v(1.0, -2.0, 0.5);
  const PlantState x = make_state(Eigen::Vector3d(0.1, 0.2, 0.3), v, quaternion_from_euler(0.2, 0.1, -0.3),
                                  Eigen::Vector3d::Zero());
  PlantState xdot;
  PlantOutputs out;
  plant_derivatives(P, 0, x.data(), PlantInputs{}, xdot.data(), &out);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(xdot(sx::p + i), v(i), 1e-15) << "position rate " << i;
    EXPECT_NEAR(xdot(sx::v + i), P.gravity_T(i), 1e-14) << "acceleration " << i;
    EXPECT_NEAR(out.specific_force_B(i), 0.0, 1e-14) << "specific force " << i;
  }
}

TEST(PlantKinematics, AlphaDotMatchesTheRateOfAlphaAlongTheMotion) {
  // Second method for the α̇ solve: α along the trajectory through x, differentiated centrally,
  // α̇ ≈ (α(x + h ẋ, t + h) − α(x − h ẋ, t − h)) / 2h. The two points are off the exact trajectory
  // by O(h²), so the difference is O(h²) ≈ 1e-10 with h = 1e-5 (round-off ε/h ≈ 2e-11).
  PlantParams P;
  P.airframe.mass_kg = 30;
  P.airframe.inertia_B = asymmetric_inertia();
  P.airframe.area_m2 = 0.8;
  P.airframe.chord_m = 0.4;
  P.aero.d.CL0 = 0.2;
  P.aero.d.CL_alpha = 4.0;
  P.aero.d.CL_alphadot = 1.5;  // large, so a wrong α̇ feedback would show
  P.aero.d.CL_q = 3.0;
  P.aero.d.CD0 = 0.05;
  P.aero.d.Cm_alpha = -0.5;
  P.aero.d.Cm_alphadot = -3.0;
  P.aero.d.CY_beta = -0.6;
  CableParams c;
  c.kind = CableKind::pulley;
  c.anchor1_T = Eigen::Vector3d(0.8, 3, 0);
  c.anchor2_T = Eigen::Vector3d(0.8, -3, 0);
  c.attach_B = Eigen::Vector3d(0.8, 0, 0);
  c.pretension_N = 300;
  c.stiffness_N_m = 2000;
  c.rest_length1_m = 6;
  P.cables.push_back(c);
  PlantInputs u;
  u.wind_mps = 30;
  u.wind_rate_mps2 = 1.5;
  u.gust_T = Eigen::Vector3d(0.3, -0.5, 1.2);
  u.gust_rate_T = Eigen::Vector3d(0.2, 0.4, -2.0);
  const double t = 0.3;
  const PlantState x = make_state(Eigen::Vector3d(0.05, -0.1, 0.08), Eigen::Vector3d(0.2, 0.3, -0.4),
                                  quaternion_from_euler(0.1, 0.15, -0.05), Eigen::Vector3d(0.2, -0.4, 0.1));
  PlantState xdot;
  PlantOutputs out;
  plant_derivatives(P, t, x.data(), u, xdot.data(), &out);
  auto alpha_at = [&](const PlantState& xs, double ts) {
    const Eigen::Vector3d v_air_B = R_of(xs).transpose() * (xs.segment<3>(sx::v) - u.air_velocity_T(ts));
    return std::atan2(v_air_B.z(), v_air_B.x());
  };
  const double h = 1e-5;
  const double alpha_dot_fd = (alpha_at(x + h * xdot, t + h) - alpha_at(x - h * xdot, t - h)) / (2 * h);
  ASSERT_GT(std::abs(alpha_dot_fd), 0.1) << "the case must have a sizeable alpha-dot";
  EXPECT_NEAR(out.alpha_dot, alpha_dot_fd, 1e-7) << "alpha-dot";
}

// ---------------------------------------------------------------- integrated invariants

struct Trajectory {
  std::vector<PlantState> states;  ///< at t = 0, 0.01, 0.02, … s
  std::vector<bool> any_slack;
};

/// Integrates with ARKODE ERK (rtol 1e-10, atol 1e-12) in 0.01 s advances.
Trajectory integrate(const PlantParams& P, const PlantState& x0, double t_end) {
  PlantOde ode(P, PlantInputs{});
  sim::IntegratorParams ip;
  ip.kind = sim::IntegratorKind::arkode_erk;
  ip.rtol = 1e-10;
  ip.atol = 1e-12;
  auto integ = sim::make_integrator(ip, ode, sx::kSize, 0.0, x0.data());
  Trajectory run;
  PlantState x = x0;
  const int n = static_cast<int>(std::lround(t_end / 0.01));
  for (int k = 0; k <= n; ++k) {
    if (k > 0) integ->advance(0.01 * k, x.data());
    run.states.push_back(x);
    PlantState xdot;
    PlantOutputs out;
    plant_derivatives(P, 0.01 * k, x.data(), PlantInputs{}, xdot.data(), &out);
    bool slack = false;
    for (const auto& c : out.cables) slack = slack || c.slack;
    run.any_slack.push_back(slack);
  }
  return run;
}

/// Elastic energy stored in one taut cable, from the geometry: U = ∫ T dl.
///   pulley: U = T0 (L − L0) + ½ k (L − L0)² with L = l1 + l2;  fixed: the same per segment.
double cable_energy(const CableParams& c, const PlantState& x) {
  const Eigen::Vector3d P = x.segment<3>(sx::p) + R_of(x) * c.attach_B;
  const double l1 = (c.anchor1_T - P).norm(), l2 = (c.anchor2_T - P).norm();
  auto spring = [&](double stretch) { return c.pretension_N * stretch + 0.5 * c.stiffness_N_m * stretch * stretch; };
  if (c.kind == CableKind::pulley) return spring(l1 + l2 - c.rest_length1_m);
  return spring(l1 - c.rest_length1_m) + spring(l2 - c.rest_length2_m);
}

double kinetic_energy(const PlantParams& P, const PlantState& x) {
  const Eigen::Vector3d v = x.segment<3>(sx::v), w = x.segment<3>(sx::w);
  return 0.5 * P.airframe.mass_kg * v.squaredNorm() + 0.5 * w.dot(P.airframe.inertia_B * w);
}

double total_energy(const PlantParams& P, const PlantState& x) {
  // Gravity +z_T (down): potential −m g·p.
  double E = kinetic_energy(P, x) - P.airframe.mass_kg * P.gravity_T.dot(x.segment<3>(sx::p));
  for (const auto& c : P.cables) E += cable_energy(c, x);
  return E;
}

TEST(PlantIntegrated, EnergyIsConservedWithElasticCablesAndGravity) {
  // Conservative forces only: no air load, undamped cables, gravity. The front cable is a pulley
  // between the side walls (L ≥ anchor distance = L0, so T ≥ T0 > 0: always taut); the rear is a
  // fixed-kind cable floor to ceiling with rest lengths 1.8 m < 2 m (600 N preload per segment);
  // the run asserts that neither segment goes slack, so both stay in their smooth regime. The start
  // is off equilibrium (the front sags under gravity), so tens of joules move between the terms.
  PlantParams P = no_aero_params();
  P.airframe.inertia_B = asymmetric_inertia();
  CableParams front;
  front.name = "front";
  front.kind = CableKind::pulley;
  front.anchor1_T = Eigen::Vector3d(0.8, 3, 0);
  front.anchor2_T = Eigen::Vector3d(0.8, -3, 0);
  front.attach_B = Eigen::Vector3d(0.8, 0, 0);
  front.pretension_N = 200;
  front.stiffness_N_m = 2000;
  front.rest_length1_m = 6;
  CableParams rear;
  rear.name = "rear";
  rear.kind = CableKind::fixed;
  rear.anchor1_T = Eigen::Vector3d(-0.8, 0, -2);
  rear.anchor2_T = Eigen::Vector3d(-0.8, 0, 2);
  rear.attach_B = Eigen::Vector3d(-0.8, 0, 0.05);
  rear.pretension_N = 0;
  rear.stiffness_N_m = 3000;
  rear.rest_length1_m = 1.8;
  rear.rest_length2_m = 1.8;
  P.cables = {front, rear};
  const PlantState x0 = make_state(Eigen::Vector3d(0.02, -0.03, 0.01), Eigen::Vector3d(0.05, -0.1, 0.08),
                                   quaternion_from_euler(0.05, -0.03, 0.04), Eigen::Vector3d(0.5, 0.3, -0.4));
  const Trajectory run = integrate(P, x0, 10.0);
  // Tolerance: with rtol 1e-10 the per-step relative state error is ~1e-10; over ~10⁴ steps it
  // accumulates to at most ~1e-6 relative of the energy being exchanged. The scale is the initial
  // kinetic energy (≈2 J), the energy that moves between the terms, not the large stored preload.
  const double E0 = total_energy(P, x0), KE0 = kinetic_energy(P, x0);
  double max_dE = 0, max_dq = 0;
  bool slack = false;
  for (std::size_t k = 0; k < run.states.size(); ++k) {
    max_dE = std::max(max_dE, std::abs(total_energy(P, run.states[k]) - E0));
    max_dq = std::max(max_dq, std::abs(run.states[k].segment<4>(sx::q).norm() - 1.0));
    slack = slack || run.any_slack[k];
  }
  EXPECT_FALSE(slack) << "cables stayed taut (the energy expression assumes it)";
  EXPECT_LT(max_dE, 1e-6 * KE0) << "total energy drift over 10 s [J], E0 = " << E0 << ", KE0 = " << KE0;
  EXPECT_LT(max_dq, 1e-6) << "quaternion norm drift over 10 s";
  // The run must actually exchange energy, or the check is empty.
  double min_KE = KE0, max_KE = KE0;
  for (const auto& x : run.states) {
    min_KE = std::min(min_KE, kinetic_energy(P, x));
    max_KE = std::max(max_KE, kinetic_energy(P, x));
  }
  EXPECT_GT(max_KE - min_KE, 0.5 * KE0) << "kinetic energy was exchanged with the potentials";
}

TEST(PlantIntegrated, TorqueFreeBodyKeepsItsAngularMomentum) {
  // No cables, no gravity, no air: the Euler equations are torque-free, so H_T = R_TB I ω_B and the
  // rotational energy ½ ωᵀ I ω are constant while ω_B itself tumbles; the CM moves uniformly.
  PlantParams P = no_aero_params();
  P.gravity_T.setZero();
  P.airframe.inertia_B = asymmetric_inertia();
  const Eigen::Vector3d p0(0.1, -0.2, 0.05), v0(0.3, 0.1, -0.2);
  const PlantState x0 = make_state(p0, v0, quaternion_from_euler(0.3, 0.2, -0.5), Eigen::Vector3d(0.7, -0.4, 1.1));
  const Trajectory run = integrate(P, x0, 10.0);
  const Eigen::Matrix3d& I = P.airframe.inertia_B;
  auto H_T = [&](const PlantState& x) { return Eigen::Vector3d(R_of(x) * (I * x.segment<3>(sx::w))); };
  const Eigen::Vector3d H0 = H_T(x0);
  const double KE0 = kinetic_energy(P, x0);
  // Tolerance 1e-7 relative: rtol 1e-10 per step accumulated over ~10⁴ steps (see the energy test).
  double max_dH = 0, max_dKE = 0, max_dq = 0, max_dp = 0, max_dw = 0;
  for (std::size_t k = 0; k < run.states.size(); ++k) {
    const PlantState& x = run.states[k];
    max_dH = std::max(max_dH, (H_T(x) - H0).norm());
    max_dKE = std::max(max_dKE, std::abs(kinetic_energy(P, x) - KE0));
    max_dq = std::max(max_dq, std::abs(x.segment<4>(sx::q).norm() - 1.0));
    max_dp = std::max(max_dp, (x.segment<3>(sx::p) - (p0 + v0 * 0.01 * k)).norm());
    max_dw = std::max(max_dw, (x.segment<3>(sx::w) - x0.segment<3>(sx::w)).norm());
  }
  EXPECT_LT(max_dH, 1e-7 * H0.norm()) << "angular momentum in T drift, |H0| = " << H0.norm();
  EXPECT_LT(max_dKE, 1e-7 * KE0) << "rotational energy drift";
  EXPECT_LT(max_dq, 1e-6) << "quaternion norm drift";
  EXPECT_LT(max_dp, 1e-8) << "uniform motion of the CM";
  EXPECT_GT(max_dw, 0.1) << "body rates change (the body tumbles), so the check is not trivial";
}

TEST(PlantIntegrated, PulleyPendulumPeriod) {
  // One pulley cable through the CM between anchors (0, ±L_half, 0), no gravity, no air. A small
  // displacement x across it: l = sqrt(L_half² + x²) ≈ L_half + x²/(2 L_half), so T = T0 + O(x²) and
  // F_x = −2 T x / l ≈ −(2 T0 / L_half) x: a spring k_t = 2 T0/L_half, period 2π sqrt(m / k_t).
  // With x0 = 1 mm the neglected terms are O(k x²/T0, x²/L_half²) ≈ 1e-6 relative; the crossing
  // interpolation over 0.01 s samples is O((ω dt)²·small) ≪ 1e-3. Tolerance 2e-3 (tighter than 2 %).
  PlantParams P = no_aero_params();
  P.gravity_T.setZero();
  const double L_half = 3, T0 = 500, m = P.airframe.mass_kg;
  CableParams c;
  c.kind = CableKind::pulley;
  c.anchor1_T = Eigen::Vector3d(0, L_half, 0);
  c.anchor2_T = Eigen::Vector3d(0, -L_half, 0);
  c.pretension_N = T0;
  c.stiffness_N_m = 2000;
  c.rest_length1_m = 2 * L_half;
  P.cables = {c};
  const PlantState x0 = make_state(Eigen::Vector3d(1e-3, 0, 0), Eigen::Vector3d::Zero(),
                                   Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector3d::Zero());
  const Trajectory run = integrate(P, x0, 10.0);
  std::vector<double> crossings;
  for (std::size_t k = 1; k < run.states.size(); ++k) {
    const double a = run.states[k - 1](sx::p), b = run.states[k](sx::p);
    if ((a > 0) != (b > 0)) crossings.push_back(0.01 * (k - 1) + 0.01 * a / (a - b));
  }
  ASSERT_GE(crossings.size(), 6u) << "several half periods in 10 s";
  const double measured = 2 * (crossings.back() - crossings.front()) / (crossings.size() - 1);
  const double expected = 2 * kPi * std::sqrt(m / (2 * T0 / L_half));
  EXPECT_NEAR(measured / expected, 1.0, 2e-3) << "period: measured " << measured << " s, expected " << expected << " s";
  double max_yz = 0;
  for (const auto& x : run.states) max_yz = std::max(max_yz, std::hypot(x(sx::p + 1), x(sx::p + 2)));
  EXPECT_LT(max_yz, 1e-12) << "motion stays along x";
}

}  // namespace
}  // namespace wtsim::models
