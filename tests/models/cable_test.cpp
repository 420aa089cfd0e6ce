// Cable mount: tension, force and moment of one cable, each expectation derived by hand from the
// geometry (anchors, attachment point) or cross-checked against the gradient of the elastic energy.
#include "models/cable.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

namespace wtsim::models {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A pulley cable between the tunnel side walls, y = ±3 m, through the CM.
CableParams side_wall_pulley() {
  CableParams c;
  c.name = "front";
  c.kind = CableKind::pulley;
  c.anchor1_T = Eigen::Vector3d(0, 3, 0);
  c.anchor2_T = Eigen::Vector3d(0, -3, 0);
  c.attach_B = Eigen::Vector3d::Zero();
  c.pretension_N = 100;
  c.stiffness_N_m = 1000;
  c.damping_N_s_m = 0;
  c.rest_length1_m = 6;
  return c;
}

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();
const Eigen::Matrix3d kIdentity = Eigen::Matrix3d::Identity();

TEST(CablePulley, DisplacedAcrossTheCable) {
  const CableParams c = side_wall_pulley();
  const CableLoad load = cable_load(c, Eigen::Vector3d(0.1, 0, 0), kZero, kIdentity, kZero);
  // P = (0.1, 0, 0): each segment is the hypotenuse of legs 0.1 and 3, l = sqrt(9.01).
  // T = T0 + k (2 l − 6) = 100 + 1000 (2 sqrt(9.01) − 6) ≈ 103.333.
  // e1 = (−0.1, 3, 0)/l, e2 = (−0.1, −3, 0)/l ⇒ F = T (e1 + e2) = (−0.2 T / l, 0, 0).
  const double l = std::sqrt(9.01);
  const double T = 100 + 1000 * (2 * l - 6);
  EXPECT_NEAR(load.tension_N, T, 1e-10) << "tension";
  EXPECT_NEAR(load.F_T.x(), -0.2 * T / l, 1e-10) << "F_x (restoring, toward the cable line)";
  EXPECT_NEAR(load.F_T.y(), 0.0, 1e-12) << "F_y (symmetric segments cancel)";
  EXPECT_NEAR(load.F_T.z(), 0.0, 1e-12) << "F_z";
  EXPECT_NEAR(load.M_B.norm(), 0.0, 1e-12) << "moment (attachment at the CM has no lever arm)";
  EXPECT_FALSE(load.slack) << "slack";
}

TEST(CablePulley, SlidesFreelyAlongTheCable) {
  const CableParams c = side_wall_pulley();
  const CableLoad load = cable_load(c, Eigen::Vector3d(0, 0.5, 0), kZero, kIdentity, kZero);
  // P on the anchor line: l1 = 2.5, l2 = 3.5, l1 + l2 = 6 = L0 ⇒ T = T0 = 100, and
  // e1 = +y, e2 = −y ⇒ F = T0 (y − y) = 0: the pulley lets the model slide.
  EXPECT_NEAR(load.tension_N, 100.0, 1e-10) << "tension equals the pretension";
  EXPECT_NEAR(load.F_T.norm(), 0.0, 1e-10) << "net force along the cable";
  EXPECT_FALSE(load.slack) << "slack";
}

TEST(CableFixed, EachSegmentIsItsOwnSpring) {
  CableParams c = side_wall_pulley();
  c.kind = CableKind::fixed;
  c.pretension_N = 50;
  c.stiffness_N_m = 1000;
  c.rest_length1_m = 2.4;
  c.rest_length2_m = 3.3;
  const CableLoad load = cable_load(c, Eigen::Vector3d(0, 0.5, 0), kZero, kIdentity, kZero);
  // l1 = 2.5, l2 = 3.5: T1 = 50 + 1000 (2.5 − 2.4) = 150, T2 = 50 + 1000 (3.5 − 3.3) = 250.
  // Reported tension = (150 + 250)/2 = 200. F = T1 (+y) + T2 (−y) = (0, −100, 0).
  EXPECT_NEAR(load.tension_N, 200.0, 1e-9) << "mean segment tension";
  EXPECT_NEAR(load.F_T.x(), 0.0, 1e-12) << "F_x";
  EXPECT_NEAR(load.F_T.y(), -100.0, 1e-9) << "F_y (segment 2 is the tighter one)";
  EXPECT_NEAR(load.F_T.z(), 0.0, 1e-12) << "F_z";
  EXPECT_FALSE(load.slack) << "slack";
}

TEST(CableMoment, NoseAttachmentYawedNinetyDegrees) {
  CableParams c = side_wall_pulley();
  c.attach_B = Eigen::Vector3d(0.8, 0, 0);
  // Yaw ψ = 90°: the body x axis points along +y_T, the body y axis along −x_T.
  const Eigen::Matrix3d R_TB = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p_T(0.1, 0, 0);
  const CableLoad load = cable_load(c, p_T, kZero, R_TB, kZero);
  // Attachment P = p + R r = (0.1, 0.8, 0): l1 = |(−0.1, 2.2, 0)|, l2 = |(−0.1, −3.8, 0)|.
  // F_x,T = −0.1 T (1/l1 + 1/l2) (toward the line). In body axes −x_T is +y_B, so the force at
  // the nose is F_y,B = 0.1 T (1/l1 + 1/l2) and the lever arm (0.8, 0, 0) gives a positive yaw
  // moment N = 0.8 F_y,B (x × y = z); no roll or pitch moment.
  const double l1 = std::hypot(0.1, 2.2), l2 = std::hypot(0.1, 3.8);
  const double T = 100 + 1000 * (l1 + l2 - 6);
  const double Fy_B = 0.1 * T * (1 / l1 + 1 / l2);
  EXPECT_NEAR(load.tension_N, T, 1e-10) << "tension";
  EXPECT_NEAR(load.M_B.x(), 0.0, 1e-10) << "roll moment";
  EXPECT_NEAR(load.M_B.y(), 0.0, 1e-10) << "pitch moment";
  EXPECT_NEAR(load.M_B.z(), 0.8 * Fy_B, 1e-10) << "yaw moment";
}

// Elastic energy of a pulley cable, U = ∫ T dL = T0 (L − L0) + ½ k (L − L0)², computed from the
// anchor geometry alone. The cable force is −∂U/∂p and the moment satisfies M_B·δθ_B = −δU.
double pulley_energy(const CableParams& c, const Eigen::Vector3d& p_T, const Eigen::Matrix3d& R_TB) {
  const Eigen::Vector3d P = p_T + R_TB * c.attach_B;
  const double dL = (c.anchor1_T - P).norm() + (c.anchor2_T - P).norm() - c.rest_length1_m;
  return c.pretension_N * dL + 0.5 * c.stiffness_N_m * dL * dL;
}

TEST(CableMoment, ForceAndMomentAreMinusTheEnergyGradient) {
  CableParams c = side_wall_pulley();
  c.anchor1_T = Eigen::Vector3d(0.7, 3, -0.2);
  c.anchor2_T = Eigen::Vector3d(0.9, -3, 0.1);
  c.attach_B = Eigen::Vector3d(0.8, 0.05, -0.1);
  const Eigen::Vector3d p_T(0.05, -0.2, 0.15);
  const Eigen::Matrix3d R_TB = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const CableLoad load = cable_load(c, p_T, kZero, R_TB, kZero);
  // Central differences with h = 1e-6: truncation O(h²·U''') ≈ 1e-9 N, round-off ≈ ε U / h ≈ 1e-8 N.
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d dp = h * Eigen::Vector3d::Unit(i);
    const double F_fd = -(pulley_energy(c, p_T + dp, R_TB) - pulley_energy(c, p_T - dp, R_TB)) / (2 * h);
    EXPECT_NEAR(load.F_T(i), F_fd, 1e-6) << "force component " << i << " vs −∂U/∂p";
    // A small body-axis rotation: R(δθ) = R_TB exp([δθ e_i]×).
    const Eigen::Matrix3d Rp = R_TB * Eigen::AngleAxisd(h, Eigen::Vector3d::Unit(i)).toRotationMatrix();
    const Eigen::Matrix3d Rm = R_TB * Eigen::AngleAxisd(-h, Eigen::Vector3d::Unit(i)).toRotationMatrix();
    const double M_fd = -(pulley_energy(c, p_T, Rp) - pulley_energy(c, p_T, Rm)) / (2 * h);
    EXPECT_NEAR(load.M_B(i), M_fd, 1e-6) << "moment component " << i << " vs −∂U/∂θ_B";
  }
}

TEST(CableMoment, BodyMomentIsTheTunnelMomentRotated) {
  // Second method for the moment: r × F computed in T, then rotated to B (cross products commute
  // with rotations), against the function's body-axis result.
  CableParams c = side_wall_pulley();
  c.kind = CableKind::fixed;
  c.rest_length1_m = 1.9;  // floor-to-ceiling segments ≈ 2 m long: both taut
  c.rest_length2_m = 1.8;
  c.anchor1_T = Eigen::Vector3d(-0.8, 0.2, 2);
  c.anchor2_T = Eigen::Vector3d(-0.8, -0.1, -2);
  c.attach_B = Eigen::Vector3d(-0.8, 0, 0.05);
  const Eigen::Vector3d p_T(0.03, 0.02, -0.04);
  const Eigen::Matrix3d R_TB = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(-0.15, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const CableLoad load = cable_load(c, p_T, kZero, R_TB, kZero);
  const Eigen::Vector3d r_T = R_TB * c.attach_B;
  const Eigen::Vector3d M_T = r_T.cross(load.F_T);
  const Eigen::Vector3d M_B = R_TB.transpose() * M_T;
  ASSERT_FALSE(load.slack) << "the case must load the cable";
  ASSERT_GT(load.F_T.norm(), 10.0) << "the case must load the cable";
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(load.M_B(i), M_B(i), 1e-9) << "moment component " << i;
}

TEST(CableDamping, TranslationAcrossTheCable) {
  CableParams c = side_wall_pulley();
  c.damping_N_s_m = 50;
  const Eigen::Vector3d p_T(0.1, 0, 0), v_T(0.2, 0, 0);
  const CableLoad load = cable_load(c, p_T, v_T, kIdentity, kZero);
  // l_i = sqrt(9 + x²) ⇒ l̇_i = x ẋ / l_i = 0.1·0.2/sqrt(9.01) for each segment (both lengthen).
  // T = T0 + k (2 l − 6) + c (l̇1 + l̇2).
  const double l = std::sqrt(9.01);
  const double ldot = 0.1 * 0.2 / l;
  const double T = 100 + 1000 * (2 * l - 6) + 50 * 2 * ldot;
  EXPECT_NEAR(load.tension_N, T, 1e-10) << "tension including damping";
  EXPECT_NEAR(load.F_T.x(), -0.2 * T / l, 1e-10) << "F_x";
}

TEST(CableDamping, RotationOfTheAttachmentPoint) {
  // Fixed-kind cable, attachment at the nose r = (0.8, 0, 0), CM at (−0.8, 0, 0) so P is at the
  // tunnel centre between anchors (0, ±3, 0). Yaw rate r = 0.5 rad/s: Ṗ = ω × r = (0, 0.4, 0),
  // toward anchor 1, so l̇1 = −0.4 and l̇2 = +0.4.
  CableParams c = side_wall_pulley();
  c.kind = CableKind::fixed;
  c.pretension_N = 20;
  c.rest_length1_m = 2.9;
  c.rest_length2_m = 2.9;
  c.damping_N_s_m = 30;
  c.attach_B = Eigen::Vector3d(0.8, 0, 0);
  const CableLoad load = cable_load(c, Eigen::Vector3d(-0.8, 0, 0), kZero, kIdentity,
                                    Eigen::Vector3d(0, 0, 0.5));
  // T1 = 20 + 1000·0.1 − 30·0.4 = 108, T2 = 20 + 100 + 12 = 132; F = T1 (+y) + T2 (−y) = (0, −24, 0).
  EXPECT_NEAR(load.tension_N, 120.0, 1e-9) << "mean tension (damping cancels in the mean)";
  EXPECT_NEAR(load.F_T.y(), -24.0, 1e-9) << "F_y from the damping difference";
  // Moment: r × F_B = (0.8, 0, 0) × (0, −24, 0) = (0, 0, −19.2): it opposes the yaw rate.
  EXPECT_NEAR(load.M_B.z(), -19.2, 1e-9) << "yaw damping moment";
}

TEST(CableDamping, SegmentRatesMatchTheMotionOfTheAttachmentPoint) {
  // Second method for l̇_i with a rotated, rotating body: move the body along its instantaneous
  // motion, p(t) = p + v t, R(t) = R exp([ω_B]× t), and difference the segment lengths centrally
  // (h = 1e-6: truncation ≈ 1e-12 m/s, round-off ε·3 m/h ≈ 1e-9 m/s). With k = 0 each segment's
  // tension is T0 + c l̇_i, so T_i − T0 = c l̇_i; T0 is large enough that neither goes slack.
  CableParams c = side_wall_pulley();
  c.kind = CableKind::fixed;
  c.anchor1_T = Eigen::Vector3d(0.9, 3, 0.1);
  c.anchor2_T = Eigen::Vector3d(0.7, -3, -0.1);
  c.attach_B = Eigen::Vector3d(0.8, 0.05, -0.1);
  c.pretension_N = 500;
  c.stiffness_N_m = 0;
  c.damping_N_s_m = 40;
  c.rest_length1_m = 3;
  c.rest_length2_m = 3;
  const Eigen::Vector3d p_T(0.05, -0.1, 0.08), v_T(0.3, -0.2, 0.1), w_B(0.4, -0.7, 1.3);
  const Eigen::Matrix3d R_TB = (Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX())).toRotationMatrix();
  auto lengths = [&](double t) {
    const Eigen::Matrix3d R = R_TB * Eigen::AngleAxisd(w_B.norm() * t, w_B.normalized()).toRotationMatrix();
    const Eigen::Vector3d P = p_T + v_T * t + R * c.attach_B;
    return Eigen::Vector2d((c.anchor1_T - P).norm(), (c.anchor2_T - P).norm());
  };
  const double h = 1e-6;
  const Eigen::Vector2d ldot = (lengths(h) - lengths(-h)) / (2 * h);
  // Recover the segment tensions from the load: F = T1 e1 + T2 e2 with e_i known from geometry.
  const CableLoad load = cable_load(c, p_T, v_T, R_TB, w_B);
  const Eigen::Vector3d P = p_T + R_TB * c.attach_B;
  Eigen::Matrix<double, 3, 2> E;
  E.col(0) = (c.anchor1_T - P).normalized();
  E.col(1) = (c.anchor2_T - P).normalized();
  const Eigen::Vector2d T = E.colPivHouseholderQr().solve(load.F_T);
  EXPECT_NEAR(T(0) - 500, 40 * ldot(0), 1e-6) << "segment 1 damping tension c l̇1";
  EXPECT_NEAR(T(1) - 500, 40 * ldot(1), 1e-6) << "segment 2 damping tension c l̇2";
  EXPECT_NEAR(load.tension_N - 500, 20 * (ldot(0) + ldot(1)), 1e-6) << "mean tension";
}

TEST(CableSlack, PulleyFarLongerThanTheGeometry) {
  CableParams c = side_wall_pulley();
  c.pretension_N = 10;
  c.rest_length1_m = 20;
  const CableLoad load = cable_load(c, Eigen::Vector3d(0.1, 0.2, -0.1), kZero, kIdentity, kZero);
  // T = 10 + 1000 (≈6 − 20) ≈ −13990 < 0: a cable cannot push, the tension clips to 0.
  EXPECT_EQ(load.tension_N, 0.0) << "tension clipped";
  EXPECT_TRUE(load.slack) << "slack reported";
  EXPECT_EQ(load.F_T.norm(), 0.0) << "no force from a slack cable";
  EXPECT_EQ(load.M_B.norm(), 0.0) << "no moment from a slack cable";
}

TEST(CableSlack, FixedOneSegmentSlack) {
  CableParams c = side_wall_pulley();
  c.kind = CableKind::fixed;
  c.pretension_N = 0;
  c.rest_length1_m = 2.0;   // l1 = 3 ⇒ T1 = 1000
  c.rest_length2_m = 10.0;  // l2 = 3 ⇒ T2 = −7000 → 0
  const CableLoad load = cable_load(c, kZero, kZero, kIdentity, kZero);
  EXPECT_NEAR(load.tension_N, 500.0, 1e-9) << "mean of (1000, 0)";
  EXPECT_TRUE(load.slack) << "slack reported for the slack segment";
  EXPECT_NEAR(load.F_T.y(), 1000.0, 1e-9) << "only segment 1 pulls (toward anchor 1, +y)";
}

}  // namespace
}  // namespace wtsim::models
