// The FOG-AHRS (models/sensors/ahrs.hpp): its strapdown integration against a closed-form coning
// motion, the complementary filter's steady error under a gyro bias and its levelling under a
// constant acceleration, the Kalman filter's bias estimate on a model at rest, and, through the
// sensor suite, an ideal gyro and accelerometer at rest giving the true attitude.
#include "models/sensors/ahrs.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "models/plant.hpp"
#include "models/sensors/suite.hpp"

namespace wtsim::models::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;  // [m/s^2] standard gravity, +z (down) in T
constexpr double kDeg = kPi / 180;
const TickClock kClock{1e-6};

// At rest at attitude q_TB a body reads f = −R_BT (0, 0, g).
Eigen::Vector3d at_rest_f(const Eigen::Quaterniond& q_TB) { return -(q_TB.conjugate() * Eigen::Vector3d(0, 0, kG)); }

Tick ticks(double s) { return static_cast<Tick>(std::llround(s / kClock.tick_s)); }

AhrsParams complementary(double period_s, double tau_s) {
  AhrsParams p;
  p.filter = AhrsFilter::complementary;
  p.period_s = period_s;
  p.tilt_tau_s = tau_s;
  p.heading_tau_s = tau_s;
  return p;
}

// Coning: q_TB(t) = (cos(a/2), sin(a/2) cos Ωt, sin(a/2) sin Ωt, 0), a rotation by a about a
// horizontal axis turning at Ω: the body's z axis sweeps a cone of half-angle a about z_T. Its
// body rate, from q̇ = ½ q ⊗ (0, ω):
//   ω = 2 vec(q̄ ⊗ q̇), q̇ = (0, −s Ω sin Ωt, s Ω cos Ωt, 0), s = sin(a/2), c = cos(a/2):
//   q̄ ⊗ q̇ = (0, −c s Ω sin Ωt, c s Ω cos Ωt, −s² Ω), so
//   ω_B = (−Ω sin a sin Ωt, Ω sin a cos Ωt, −2 Ω sin²(a/2)).
struct Coning {
  double a, W;
  Eigen::Quaterniond q(double t) const {
    return Eigen::Quaterniond(std::cos(a / 2), std::sin(a / 2) * std::cos(W * t), std::sin(a / 2) * std::sin(W * t), 0);
  }
  Eigen::Vector3d w(double t) const {
    return {-W * std::sin(a) * std::sin(W * t), W * std::sin(a) * std::cos(W * t), -2 * W * std::pow(std::sin(a / 2), 2)};
  }
};

// [rad] the angle of the rotation between two attitudes.
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2 * std::asin(std::min(1.0, (a.conjugate() * b).vec().norm()));
}

// The strapdown error after `duration` of coning, the AHRS fed exact rates at period T. The
// levelling and heading aiding see exact f and ψ too, and their time constant (1e9 s) takes out
// 5e-12 of any error per update: nothing over the 2000 updates next to the tolerance below.
double coning_error(double T, double duration) {
  const Coning c{5 * kDeg, 2 * kPi * 2};
  Ahrs ahrs(complementary(T, 1e9), kClock);
  auto input = [&](double t) {
    const Eigen::Quaterniond q = c.q(t);
    return AhrsInput{c.w(t), at_rest_f(q), euler_321(q.toRotationMatrix())(2)};
  };
  ahrs.initialise(0, input(0));
  const long n = std::lround(duration / T);
  for (long k = 1; k <= n; ++k) ahrs.step(k * ticks(T), input(static_cast<double>(k) * T));
  return angle_between(ahrs.q_TB(), c.q(static_cast<double>(n) * T));
}

TEST(AhrsStrapdown, FollowsAClosedFormConingMotion) {
  // 5° half-angle at 2 Hz, 10 s, T = 5 ms. The rates are sinusoids, the algorithm takes them as
  // linear over a period: its trapezoid shortens each in-plane increment by (ΩT)²/12 (a rotating
  // vector's chord 2 sin(ΩT/2)/Ω against its trapezoid T cos(ΩT/2)), and the rotation about the
  // cone's axis that the increments' non-commutativity builds, Ω sin²a per second (what makes the
  // body's −2Ω sin²(a/2) about z add up to a closed cone), goes with the square of their length:
  // the algorithm falls behind it by 2 (ΩT)²/12 · Ω sin²a/2 per second, 3.14e-4 rad over 10 s
  // (Ω = 4π, a = 5°). The T³ terms of the coning correction are 1e-8 of it. Tolerance 5 %.
  const double W = 4 * kPi, a = 5 * kDeg, T = 0.005, t = 10;
  const double expected = std::pow(W * T, 2) / 12 * W * std::pow(std::sin(a), 2) * t;
  const double e = coning_error(T, t);
  EXPECT_NEAR(e, expected, 0.05 * expected) << "strapdown error over 10 s of coning [rad]";
  // And it is that second-order error: halving T quarters it (±5 %).
  const double e2 = coning_error(T / 2, t);
  EXPECT_NEAR(e / e2, 4.0, 0.2) << "error ratio at T and T/2: " << e << " / " << e2;
}

// The complementary filter's tilt error e = x̂ − x on one axis of a level model at rest, gyro
// reading a constant bias b. Each update first integrates, x⁻ = x̂ + T b (the trapezoid of a
// constant), then takes out κ = T/(τ + T) of the levelling error: e_k = (1 − κ)(e_{k−1} + T b).
// The fixed point e = (1 − κ)(e + T b) is e = T b (1 − κ)/κ = T b · τ/T = b τ: the continuous
// filter's ė = b − e/τ has the same steady state. From e₀ = 0, e_k = b τ (1 − (1 − κ)^k); after
// 40 s with τ = 2 s and T = 5 ms, (1 − κ)^8000 = e^(−20.0), 2e-9 of b τ.
class ComplementaryBias : public ::testing::TestWithParam<int> {};

TEST_P(ComplementaryBias, SteadyTiltErrorIsBiasTimesTimeConstant) {
  const int axis = GetParam();  // 0: roll, 1: pitch
  const double T = 0.005, tau = 2.0, b = 0.01;  // [s], [s], [rad/s]
  Ahrs ahrs(complementary(T, tau), kClock);
  AhrsInput in{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -kG), 0.0};
  in.rate_B(axis) = b;
  ahrs.initialise(0, {Eigen::Vector3d(in.rate_B), in.f_B, 0.0});
  for (long k = 1; k <= 8000; ++k) ahrs.step(k * ticks(T), in);
  // Rotations about one axis compose exactly, so the error is the recurrence's (rounding only).
  EXPECT_NEAR(ahrs.euler()(axis), b * tau, 1e-9) << "steady error, axis " << axis;
  EXPECT_NEAR(ahrs.euler()(1 - axis), 0.0, 1e-12) << "the other tilt";
  EXPECT_NEAR(ahrs.euler()(2), 0.0, 1e-12) << "heading";
}

INSTANTIATE_TEST_SUITE_P(RollAndPitch, ComplementaryBias, ::testing::Values(0, 1));

// Levelling under a constant acceleration a along x_T of a level model at rest in attitude: the
// accelerometers read f = (a, 0, −g), which at rest would be the pitch θ with g sin θ / g cos θ
// = a/g: the filter converges to θ = atan(a/g), the roll and heading untouched. τ = 1 s, 40 s:
// the residual e^(−40) of the tilt is far below the tolerance.
TEST(AhrsLevelling, ConstantAccelerationTiltsByAtanOfAOverG) {
  const double a = 1.0;  // [m/s²]
  for (const AhrsFilter kind : {AhrsFilter::complementary, AhrsFilter::kalman}) {
    AhrsParams p = complementary(0.005, 1.0);
    p.filter = kind;
    p.kalman = {0.005 * kDeg, 1e-4 * kDeg, 1 * kDeg, 0.01 * kDeg, 0.05 * kDeg, 0.0, 0.1 * kDeg};
    Ahrs ahrs(p, kClock);
    // Aligned level on truth first (the rate of a model at rest), then the acceleration.
    ahrs.initialise(0, {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -kG), 0.0});
    const AhrsInput in{Eigen::Vector3d::Zero(), Eigen::Vector3d(a, 0, -kG), 0.0};
    for (long k = 1; k <= 8000; ++k) ahrs.step(k * ticks(0.005), in);
    const double tol = kind == AhrsFilter::complementary ? 1e-10 : 1e-6;
    EXPECT_NEAR(ahrs.euler()(1), std::atan(a / kG), tol) << "pitch, filter " << static_cast<int>(kind);
    EXPECT_NEAR(ahrs.euler()(0), 0.0, 1e-12) << "roll";
    EXPECT_NEAR(ahrs.euler()(2), 0.0, 1e-9) << "heading";
  }
}

// The Kalman filter on a model at rest, level, heading 0, its gyros reading a constant bias b (no
// noise): tilt observes the x and y bias through gravity, the tracker's heading the z bias. After
// 300 s each bias estimate is within 3 σ of its predicted covariance, and that σ is well below the
// prior's (the estimate is the data's, not the prior's).
TEST(AhrsKalman, BiasEstimateConvergesWithinItsCovariance) {
  AhrsParams p;
  p.filter = AhrsFilter::kalman;
  p.period_s = 0.005;
  p.kalman = {0.005 * kDeg, 1e-4 * kDeg, 1 * kDeg, 0.05 * kDeg, 0.05 * kDeg, 0.0, 0.1 * kDeg};
  const Eigen::Vector3d b = Eigen::Vector3d(0.02, -0.015, 0.01) * kDeg;  // [rad/s]
  Ahrs ahrs(p, kClock);
  const AhrsInput in{b, Eigen::Vector3d(0, 0, -kG), 0.0};
  ahrs.initialise(0, in);
  for (long k = 1; k <= 60000; ++k) ahrs.step(k * ticks(0.005), in);
  for (int i = 0; i < 3; ++i) {
    const double sigma = std::sqrt(ahrs.covariance()(3 + i, 3 + i));
    EXPECT_LT(std::fabs(ahrs.bias_B()(i) - b(i)), 3 * sigma) << "bias " << i << ": " << ahrs.bias_B()(i) << " vs " << b(i);
    EXPECT_LT(sigma, 0.2 * p.kalman.bias_sigma0_rad_s) << "bias sigma " << i;
  }
}

// Through the sensor suite: ideal gyro, accelerometer and heading chains, the model at rest in an
// attitude away from level; the AHRS aligns on the exact f and ψ and integrates zero rates, so it
// shows the true attitude (to rounding) at every update, for either filter.
TEST(AhrsSuite, IdealSensorsAtRestShowTheTrueAttitude) {
  const Eigen::Vector3d euler(10 * kDeg, -5 * kDeg, 40 * kDeg);
  const Eigen::Vector4d qv = quaternion_from_euler(euler(0), euler(1), euler(2));
  const Eigen::Quaterniond q(qv(0), qv(1), qv(2), qv(3));
  SensorTruth t;
  t.R_TB = q.toRotationMatrix();
  t.euler = euler;
  t.f_cm_B = at_rest_f(q);
  for (const AhrsFilter kind : {AhrsFilter::complementary, AhrsFilter::kalman}) {
    SuiteParams sp;
    AhrsParams p = complementary(0.005, 5.0);
    p.filter = kind;
    p.kalman = {0.005 * kDeg, 1e-4 * kDeg, 1 * kDeg, 0.01 * kDeg, 0.05 * kDeg, 0.5 * kDeg, 0.1 * kDeg};
    sp.vertical_gyro.ahrs = p;
    SensorSuite suite(sp, kClock, 1);
    suite.initialise(t);
    for (long k = 0; k <= 2000; ++k) {
      suite.update(k * ticks(0.005), t);
      const Measurements& m = suite.read();
      ASSERT_NEAR(m.phi, euler(0), 1e-12) << "phi at update " << k;
      ASSERT_NEAR(m.theta, euler(1), 1e-12) << "theta at update " << k;
      ASSERT_NEAR(m.psi, euler(2), 1e-12) << "psi at update " << k;
    }
  }
}

}  // namespace
}  // namespace wtsim::models::sensors
