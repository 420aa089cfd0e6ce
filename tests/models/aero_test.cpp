// Air data and linear aerodynamic loads. Expectations come from the geometry of the flow (lift is
// perpendicular to the air velocity, drag antiparallel to it), from r × F by hand, and from the
// nondimensionalisation written out per derivative.
#include "models/aero.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace wtsim::models {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

AirframeParams test_airframe() {
  AirframeParams af;
  af.area_m2 = 0.8;  // S, c̄ and b all different, so a swapped reference length shows
  af.chord_m = 0.4;
  af.span_m = 1.49;
  af.cm_datum_B = Eigen::Vector3d(-1.9, 0, 0);
  af.moment_ref_datum_B = af.cm_datum_B;  // moment reference at the CM unless a test moves it
  return af;
}

AeroParams only(const AeroDerivatives& d) {
  AeroParams p;
  p.d = d;
  p.air_density_kg_m3 = 1.225;
  return p;
}

// Air velocity at airspeed V, angle of attack α and no sideslip: (V cos α, 0, V sin α).
Eigen::Vector3d flow(double V, double alpha) {
  return Eigen::Vector3d(V * std::cos(alpha), 0, V * std::sin(alpha));
}

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

TEST(AirData, AnglesOfAPythagoreanVector) {
  // (u, v, w) = (2, 3, 6): |v| = sqrt(4 + 9 + 36) = 7; tan α = w/u = 3 with u > 0 (first
  // quadrant); sin β = v/V = 3/7.
  const AirData a = air_data(Eigen::Vector3d(2, 3, 6));
  EXPECT_NEAR(a.airspeed, 7.0, 1e-14) << "airspeed";
  EXPECT_NEAR(std::tan(a.alpha), 3.0, 1e-12) << "tan alpha";
  EXPECT_GT(a.alpha, 0.0) << "alpha in the first quadrant";
  EXPECT_NEAR(std::sin(a.beta), 3.0 / 7.0, 1e-14) << "sin beta";
}

TEST(AirData, NoseDownAndSideslipLeft) {
  // u = 1, w = −1 ⇒ α = −45°; v = −sqrt(2) ⇒ |v| = sqrt(1 + 2 + 1) = 2, sin β = −1/sqrt(2) ⇒ β = −45°.
  const AirData a = air_data(Eigen::Vector3d(1, -std::sqrt(2.0), -1));
  EXPECT_NEAR(a.airspeed, 2.0, 1e-14) << "airspeed";
  EXPECT_NEAR(a.alpha, -45 * kDeg, 1e-14) << "alpha";
  EXPECT_NEAR(a.beta, -45 * kDeg, 1e-14) << "beta";
}

TEST(AirData, ReversedFlowUsesTheFullCircle) {
  // u = −1, w = 1: the flow comes from behind and below; atan2 puts α at 135°, not −45°.
  const AirData a = air_data(Eigen::Vector3d(-1, 0, 1));
  EXPECT_NEAR(a.alpha, 135 * kDeg, 1e-14) << "alpha";
  EXPECT_NEAR(a.beta, 0.0, 1e-14) << "beta";
}

TEST(AirData, ZeroVelocityIsFinite) {
  const AirData a = air_data(kZero);
  EXPECT_EQ(a.airspeed, 0.0) << "airspeed";
  EXPECT_EQ(a.alpha, 0.0) << "alpha";
  EXPECT_EQ(a.beta, 0.0) << "beta";
}

TEST(AeroLoads, LiftPerpendicularAndDragAntiparallelToTheFlow) {
  AeroDerivatives d;
  d.CL0 = 0.5;
  d.CD0 = 0.05;
  const AirframeParams af = test_airframe();
  const double V = 30, alpha = 10 * kDeg;
  const Eigen::Vector3d v_air = flow(V, alpha);
  const AeroLoads L = aero_loads(only(d), af, air_data(v_air), kZero, kZero);
  const double qS = 0.5 * 1.225 * V * V * 0.8;
  const double lift = qS * 0.5, drag = qS * 0.05;
  const Eigen::Vector3d v_hat = v_air / V;
  // Drag is the only part along the flow and it opposes it: F·v̂ = −D.
  EXPECT_NEAR(L.F0_B.dot(v_hat), -drag, 1e-9) << "force along the flow (drag)";
  // Lift is the part perpendicular to the flow: |F × v̂| = L.
  EXPECT_NEAR(L.F0_B.cross(v_hat).norm(), lift, 1e-9) << "force across the flow (lift)";
  // Lift points "up" relative to the flow (toward −z body) and stays in the symmetry plane.
  const Eigen::Vector3d lift_vec = L.F0_B - L.F0_B.dot(v_hat) * v_hat;
  EXPECT_LT(lift_vec.z(), -0.9 * lift) << "lift has a large −z body component (points up)";
  EXPECT_NEAR(L.F0_B.y(), 0.0, 1e-12) << "no side force without sideslip";
  EXPECT_NEAR(L.CL, 0.5, 1e-15) << "CL reported";
  EXPECT_NEAR(L.CD, 0.05, 1e-15) << "CD reported";
}

TEST(AeroLoads, DragPolar) {
  // CD = CD0 + CD_alpha α + CD_alpha2 α²: at α = 0.2, 0.02 + 0.1·0.2 + 1.5·0.04 = 0.1.
  AeroDerivatives d;
  d.CD0 = 0.02;
  d.CD_alpha = 0.1;
  d.CD_alpha2 = 1.5;
  const double V = 25;
  const Eigen::Vector3d v_air = flow(V, 0.2);
  const AeroLoads L = aero_loads(only(d), test_airframe(), air_data(v_air), kZero, kZero);
  const double qS = 0.5 * 1.225 * V * V * 0.8;
  EXPECT_NEAR(L.CD, 0.1, 1e-15) << "CD";
  EXPECT_NEAR(L.F0_B.dot(v_air / V), -qS * 0.1, 1e-9) << "drag along the flow";
  EXPECT_NEAR(L.F0_B.cross(v_air / V).norm(), 0.0, 1e-9) << "no lift";
}

TEST(AeroLoads, MomentTransferFromAReferenceAheadOfTheCm) {
  AeroDerivatives d;
  d.CL0 = 0.6;
  AirframeParams af = test_airframe();
  af.moment_ref_datum_B = af.cm_datum_B + Eigen::Vector3d(0.5, 0, 0);  // 0.5 m toward the nose
  const double V = 30;
  const AeroLoads L = aero_loads(only(d), af, air_data(flow(V, 0)), kZero, kZero);
  // α = 0: lift L = q̄S CL0 along −z_B, applied 0.5 m ahead of the CM: nose-up, so
  // M_y = (0.5, 0, 0) × (0, 0, −L) = (0, +0.5 L, 0).
  const double lift = 0.5 * 1.225 * V * V * 0.8 * 0.6;
  EXPECT_NEAR(L.F0_B.z(), -lift, 1e-9) << "lift along −z at zero alpha";
  EXPECT_NEAR(L.M0_B.y(), 0.5 * lift, 1e-9) << "pitching moment about the CM (nose-up)";
  EXPECT_NEAR(L.M0_B.x(), 0.0, 1e-12) << "roll moment";
  EXPECT_NEAR(L.M0_B.z(), 0.0, 1e-12) << "yaw moment";
}

TEST(AeroLoads, PitchRateDamping) {
  AeroDerivatives d;
  d.Cm_q = -12;
  const double V = 30, q = 0.5;
  const AeroLoads L = aero_loads(only(d), test_airframe(), air_data(flow(V, 0)),
                                 Eigen::Vector3d(0, q, 0), kZero);
  // q̂ = q c̄ / 2V = 0.5·0.4/60; M_y = q̄ S c̄ Cm_q q̂.
  const double qhat = q * 0.4 / (2 * V);
  const double My = 0.5 * 1.225 * V * V * 0.8 * 0.4 * (-12) * qhat;
  EXPECT_NEAR(L.M0_B.y(), My, 1e-10) << "pitch damping moment";
  EXPECT_NEAR(L.Cm, -12 * qhat, 1e-15) << "Cm reported";
  EXPECT_NEAR(L.M0_B.x(), 0.0, 1e-12) << "roll moment";
  EXPECT_NEAR(L.M0_B.z(), 0.0, 1e-12) << "yaw moment";
}

TEST(AeroLoads, RollAndYawRatesUseTheSpan) {
  AeroDerivatives d;
  d.Cl_p = -0.4;
  d.Cn_r = -0.15;
  const double V = 20, p = 1.2, r = -0.7;
  const AeroLoads L = aero_loads(only(d), test_airframe(), air_data(flow(V, 0)),
                                 Eigen::Vector3d(p, 0, r), kZero);
  // p̂ = p b/2V, r̂ = r b/2V; L = q̄ S b Cl_p p̂, N = q̄ S b Cn_r r̂ (b = 1.49).
  const double qSb = 0.5 * 1.225 * V * V * 0.8 * 1.49;
  EXPECT_NEAR(L.M0_B.x(), qSb * -0.4 * p * 1.49 / (2 * V), 1e-10) << "roll damping moment";
  EXPECT_NEAR(L.M0_B.z(), qSb * -0.15 * r * 1.49 / (2 * V), 1e-10) << "yaw damping moment";
  EXPECT_NEAR(L.M0_B.y(), 0.0, 1e-12) << "pitch moment";
}

TEST(AeroLoads, SideslipSideForce) {
  // β = asin(v/V); with only CY_beta the side force is q̄ S CY_beta β along y_B.
  AeroDerivatives d;
  d.CY_beta = -0.8;
  const Eigen::Vector3d v_air(20, 5, 0);
  const double V = v_air.norm(), beta = std::asin(5 / V);
  const AeroLoads L = aero_loads(only(d), test_airframe(), air_data(v_air), kZero, kZero);
  EXPECT_NEAR(L.F0_B.y(), 0.5 * 1.225 * V * V * 0.8 * -0.8 * beta, 1e-10) << "side force";
}

TEST(AeroLoads, AlphaDotPartIsLiftPerUnitAlphaDot) {
  AeroDerivatives d;
  d.CL_alphadot = 2.0;
  d.Cm_alphadot = -3.0;
  const double V = 30, alpha = 10 * kDeg;
  const AeroLoads L = aero_loads(only(d), test_airframe(), air_data(flow(V, alpha)), kZero, kZero);
  // Lift per unit α̇: ΔCL = CL_alphadot·c̄/2V, along the lift direction, which is perpendicular to
  // the flow (cos α, 0, sin α) and points up: (sin α, 0, −cos α).
  const double qS = 0.5 * 1.225 * V * V * 0.8, k = 0.4 / (2 * V);
  EXPECT_NEAR(L.F_per_alphadot_B.x(), qS * 2.0 * k * std::sin(alpha), 1e-10) << "F_x per alpha-dot";
  EXPECT_NEAR(L.F_per_alphadot_B.y(), 0.0, 1e-12) << "F_y per alpha-dot";
  EXPECT_NEAR(L.F_per_alphadot_B.z(), -qS * 2.0 * k * std::cos(alpha), 1e-10) << "F_z per alpha-dot";
  EXPECT_NEAR(L.F_per_alphadot_B.dot(flow(1, alpha)), 0.0, 1e-12) << "alpha-dot lift is perpendicular to the flow";
  EXPECT_NEAR(L.M_per_alphadot_B.y(), qS * 0.4 * -3.0 * k, 1e-10) << "M_y per alpha-dot";
  // None of it leaks into the α̇-independent part.
  EXPECT_NEAR(L.F0_B.norm(), 0.0, 1e-12) << "F0 without static derivatives";
  EXPECT_NEAR(L.M0_B.norm(), 0.0, 1e-12) << "M0 without static derivatives";
}

TEST(AeroLoads, ZeroAirspeedGivesZeroLoads) {
  AeroDerivatives d;
  d.CL0 = 0.5;
  d.CD0 = 0.05;
  d.Cm0 = 0.1;
  d.Cm_q = -10;
  d.CL_alphadot = 2;
  d.Cl_p = -0.4;
  const AeroLoads L = aero_loads(only(d), test_airframe(), air_data(kZero), Eigen::Vector3d(0.3, 0.5, 0.1),
                                 Eigen::Vector3d(0.1, 0.1, 0.1));
  EXPECT_EQ(L.F0_B.norm(), 0.0) << "F0";
  EXPECT_EQ(L.M0_B.norm(), 0.0) << "M0";
  EXPECT_EQ(L.F_per_alphadot_B.norm(), 0.0) << "F per alpha-dot";
  EXPECT_EQ(L.M_per_alphadot_B.norm(), 0.0) << "M per alpha-dot";
}

TEST(AeroLoads, SwitchedOffGivesNoLoadAtAll) {
  // aero.enabled: false: every coefficient nonzero, a fast oblique flow, rates and deflections,
  // and still not a newton nor a newton metre, the α̇ parts included.
  AeroDerivatives d;
  d.CL0 = 0.1; d.CL_alpha = 4; d.CL_q = 3; d.CL_alphadot = 1; d.CL_de = 0.5;
  d.CD0 = 0.05; d.CD_alpha = 0.1; d.CD_alpha2 = 1; d.Cm0 = 0.02; d.Cm_alpha = -1; d.Cm_q = -8;
  d.Cm_alphadot = -2; d.Cm_de = -1; d.CY_beta = -0.5; d.Cl_beta = -0.1; d.Cn_beta = 0.1;
  d.Cl_p = -0.4; d.Cn_r = -0.2; d.Cl_da = 0.2; d.Cn_dr = -0.1;
  AeroParams p = only(d);
  p.enabled = false;
  const AirData air = air_data(Eigen::Vector3d(35, 2, 3));
  const AeroLoads L = aero_loads(p, test_airframe(), air, Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.1, 0.1, 0.1));
  EXPECT_EQ(L.F0_B, Eigen::Vector3d::Zero());
  EXPECT_EQ(L.M0_B, Eigen::Vector3d::Zero());
  EXPECT_EQ(L.F_per_alphadot_B, Eigen::Vector3d::Zero());
  EXPECT_EQ(L.M_per_alphadot_B, Eigen::Vector3d::Zero());
  p.enabled = true;  // the same with it on is not zero: the test can fail
  EXPECT_GT(aero_loads(p, test_airframe(), air, Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.1, 0.1, 0.1)).F0_B.norm(), 1.0);
}

}  // namespace
}  // namespace wtsim::models
