// The SAS as a ControlLaw: its linear gains against its own step (two computations of one law),
// and its trim conditions.
#include "controllers/sas.hpp"

#include <gtest/gtest.h>

namespace wtsim::controllers {
namespace {

SasParams gains() {
  SasParams p;
  p.pitch = {0.37, 0.29};
  p.roll = {-0.20, -1.5};
  p.yaw = {0.47, 0.17};
  p.lift = {0.010, 0.50, 0.14};
  p.lateral = {0.02, 0.3, 0.17};
  return p;
}

TEST(Sas, LinearGainsMatchOneStepInsideTheLimits) {
  // With the limits inactive, one step from empty integrators is
  //   δcmd − δtrim = Ky y + Ki (z dt, y dt)
  // (the integral includes the current sample). Check column by column with unit-free small
  // measurements y = 1e-3 e_j, so the position commands stay well inside their limits.
  const Sas law(gains());
  TrimSchedule trim;
  trim.points.push_back({35.0, Eigen::Vector3d(0.01, -0.02, 0.003), 0.05});
  const LinearGains g = law.linear_gains();
  const double dt = 0.005;
  for (int j = 0; j < 9; ++j) {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(9);
    y(j) = 1e-3;
    models::Measurements m;
    m.rate_B = Eigen::Vector3d(y(0), y(1), y(2));
    m.phi = y(3);
    m.theta = 0.05 + y(4);  // about θ_trim
    m.psi = y(5);
    m.p_T = Eigen::Vector3d(y(6), y(7), y(8));
    LawState s = law.initial_state();
    const Eigen::Vector3d d = law.step(trim, s, m, 35.0, dt) - trim.points[0].surface_trim;
    const Eigen::Vector3d want = g.Ky * y + g.Ki * Eigen::Vector2d(y(8) * dt, y(7) * dt);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(d(i), want(i), 1e-15) << "surface " << i << ", output " << j;
  }
  EXPECT_TRUE(g.integrates[0]);
  EXPECT_TRUE(g.integrates[1]);
}

TEST(Sas, ZeroIntegralGainIsNotAnIntegrator) {
  SasParams p = gains();
  p.lateral.k_i_rad_m_s = 0;
  EXPECT_FALSE(Sas(p).linear_gains().integrates[1]);
}

TEST(Sas, TrimConditionsAreTheReferences) {
  // Tunnel centre and heading 0: the residuals are z, y and ψ themselves.
  const Sas law(gains());
  const Eigen::Vector3d c = law.trim_conditions(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_EQ(c, Eigen::Vector3d(0.3, -0.2, 0.03));
}

TEST(LawTypes, SasIsTheDefault) {
  ASSERT_FALSE(law_types().empty());
  EXPECT_STREQ(law_types().front().name, "sas");
}

}  // namespace
}  // namespace wtsim::controllers
