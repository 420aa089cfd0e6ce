// Surface servo: first-order lag with rate and deflection limits. Rates derived by hand from
// δ̇ = (target − δ)/τ; the lag's step response checked against the analytic 1 − e^(−t/τ).
#include "models/actuator.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace wtsim::models {
namespace {

ActuatorParams servo() {
  ActuatorParams a;
  a.time_constant_s = 0.02;
  a.rate_limit = 5.0;
  a.limit = 0.35;
  return a;
}

TEST(ActuatorRate, LinearLag) {
  // (0.05 − 0)/0.02 = 2.5 rad/s, below the 5 rad/s limit.
  EXPECT_NEAR(actuator_rate(servo(), 0.0, 0.05), 2.5, 1e-12) << "rate toward a positive command";
  // (−0.05 − 0.02)/0.02 = −3.5 rad/s, inside the limit.
  EXPECT_NEAR(actuator_rate(servo(), 0.02, -0.05), -3.5, 1e-12) << "rate toward a negative command";
  EXPECT_EQ(actuator_rate(servo(), 0.1, 0.1), 0.0) << "rate at the command";
}

TEST(ActuatorRate, RateLimit) {
  // (0.3 − 0)/0.02 = 15 rad/s > 5 ⇒ 5; symmetric for the negative side.
  EXPECT_NEAR(actuator_rate(servo(), 0.0, 0.3), 5.0, 1e-12) << "positive rate limited";
  EXPECT_NEAR(actuator_rate(servo(), 0.0, -0.3), -5.0, 1e-12) << "negative rate limited";
}

TEST(ActuatorRate, CommandBeyondTheDeflectionLimitTargetsTheLimit) {
  // δ = 0.34, command 1.0 ⇒ target 0.35: (0.35 − 0.34)/0.02 = 0.5 rad/s, not (1 − 0.34)/0.02.
  EXPECT_NEAR(actuator_rate(servo(), 0.34, 1.0), 0.5, 1e-12) << "positive side";
  EXPECT_NEAR(actuator_rate(servo(), -0.34, -1.0), -0.5, 1e-12) << "negative side";
}

TEST(ActuatorRate, AtTheStop) {
  EXPECT_EQ(actuator_rate(servo(), 0.35, 1.0), 0.0) << "at the upper stop, commanded further out";
  EXPECT_EQ(actuator_rate(servo(), -0.35, -1.0), 0.0) << "at the lower stop, commanded further out";
  // Back in from the stop: (0 − 0.35)/0.02 = −17.5 ⇒ rate limited to −5.
  EXPECT_NEAR(actuator_rate(servo(), 0.35, 0.0), -5.0, 1e-12) << "leaving the upper stop";
  // Past the stop (e.g. an integrator overshoot): the target is the limit, so it returns.
  EXPECT_NEAR(actuator_rate(servo(), 0.36, 1.0), -0.5, 1e-12) << "beyond the upper stop";
}

TEST(ActuatorRate, StepResponseOfTheLagMatchesTheExponential) {
  // δ̇ = (c − δ)/τ, δ(0) = 0 ⇒ δ(t) = c (1 − e^(−t/τ)); at t = τ, c (1 − 1/e).
  // Explicit Euler with dt = 1e-5 (τ/dt = 2000 steps): global error ≈ (dt/2τ)·t/τ·e^(−1) c
  // ≈ 1.6e-4 of c, well inside 1e-3 relative. The rate limit is raised so the lag stays linear.
  ActuatorParams a = servo();
  a.rate_limit = 100;
  const double c = 0.1, dt = 1e-5;
  const int n = static_cast<int>(std::lround(a.time_constant_s / dt));
  double delta = 0;
  for (int i = 0; i < n; ++i) delta += dt * actuator_rate(a, delta, c);
  const double expected = c * (1 - std::exp(-1.0));
  EXPECT_NEAR(delta / expected, 1.0, 1e-3) << "delta(tau) relative to c (1 − e^−1)";
}

}  // namespace
}  // namespace wtsim::models
