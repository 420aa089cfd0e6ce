// The engine's integrators on ODEs with known solutions. Expectations come from the method's own
// algebra (RK4's stability polynomial), from the exact solution, or from a second method
// (ARKODE's adaptive ERK at a tight tolerance), never from the code under test.
#include "sim/integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

#include "sim/sundials.hpp"

namespace wtsim::sim {
namespace {

/// y' = λ y, one state.
class Linear final : public OdeSystem {
 public:
  explicit Linear(double lambda) : lambda_(lambda) {}
  int rhs(double, const double* y, double* ydot) noexcept override {
    ydot[0] = lambda_ * y[0];
    return 0;
  }

 private:
  double lambda_;
};

/// The pendulum θ'' = −(g/L) sin θ with a time-dependent forcing a cos(ω t): nonlinear and
/// non-autonomous, so both the state and the stage times matter.
class Pendulum final : public OdeSystem {
 public:
  int rhs(double t, const double* y, double* ydot) noexcept override {
    ydot[0] = y[1];
    ydot[1] = -9.81 * std::sin(y[0]) + 0.3 * std::cos(2.0 * t);
    return 0;
  }
};

/// Harmonic oscillator x'' = −ω² x: x(t) = cos ω t for x(0) = 1, x'(0) = 0.
class Oscillator final : public OdeSystem {
 public:
  explicit Oscillator(double w) : w_(w) {}
  int rhs(double, const double* y, double* ydot) noexcept override {
    ydot[0] = y[1];
    ydot[1] = -w_ * w_ * y[0];
    return 0;
  }

 private:
  double w_;
};

/// Fails from t_fail on with the given flag (< 0 unrecoverable, > 0 recoverable).
class FailsAt final : public OdeSystem {
 public:
  FailsAt(double t_fail, int flag) : t_fail_(t_fail), flag_(flag) {}
  int rhs(double t, const double* y, double* ydot) noexcept override {
    ydot[0] = -y[0];
    return t >= t_fail_ ? flag_ : 0;
  }

 private:
  double t_fail_;
  int flag_;
};

IntegratorParams rk4(double h) {
  IntegratorParams p;
  p.kind = IntegratorKind::rk4;
  p.max_step_s = h;
  return p;
}

TEST(Rk4, LinearDecayIsTheStabilityPolynomialToThePowerOfTheSteps) {
  // One classical RK4 step multiplies y' = λy by R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, z = hλ
  // (Hairer, Nørsett & Wanner I, sec. IV.2). 0.1 s in 4 equal steps of 25 ms: y = R(z)^4.
  const double lambda = -3.0, h = 0.025;
  Linear ode(lambda);
  const double y0 = 2.0;
  auto integ = make_integrator(rk4(h), ode, 1, 0.0, &y0);
  double y = 0;
  integ->advance(0.1, &y);
  const double z = h * lambda, R = 1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24;
  EXPECT_NEAR(y, y0 * std::pow(R, 4), 1e-15);
  EXPECT_EQ(integ->rhs_evals(), 16);  // four stages a step
  EXPECT_DOUBLE_EQ(integ->last_step(), h);
}

TEST(Rk4, AnIntervalLongerThanTheStepIsSplitIntoEqualSteps) {
  // 12 ms with at most 5 ms a step: ceil(12/5) = 3 steps of 4 ms, so y = R(4 ms·λ)^3.
  const double lambda = -10.0;
  Linear ode(lambda);
  const double y0 = 1.0;
  auto integ = make_integrator(rk4(0.005), ode, 1, 0.0, &y0);
  double y = 0;
  integ->advance(0.012, &y);
  const double z = 0.004 * lambda, R = 1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24;
  EXPECT_NEAR(y, std::pow(R, 3), 1e-15);
  EXPECT_EQ(integ->rhs_evals(), 12);
  EXPECT_NEAR(integ->last_step(), 0.004, 1e-17);
}

TEST(Rk4, GlobalErrorIsFourthOrder) {
  // cos(ω t) at t = 2 s with ω = 3 rad/s: halving the step divides the error by 2^4 = 16
  // (within 10 % at these steps, where the leading term dominates).
  auto error_at = [](double h) {
    Oscillator ode(3.0);
    const double y0[2] = {1.0, 0.0};
    auto integ = make_integrator(rk4(h), ode, 2, 0.0, y0);
    double y[2];
    // Advance in 10 ms events, as the engine does between samples.
    for (int k = 1; k <= 200; ++k) integ->advance(0.01 * k, y);
    return std::fabs(y[0] - std::cos(3.0 * 2.0));
  };
  const double e1 = error_at(0.01), e2 = error_at(0.005);
  EXPECT_GT(e1, 1e-9);  // large enough that rounding does not decide the ratio
  EXPECT_NEAR(e1 / e2, 16.0, 1.6);
}

TEST(Rk4, ErrorOnANonlinearForcedOdeIsWhatRichardsonPredicts) {
  // The pendulum over 2 s in 5 ms events, against ARKODE's adaptive ERK at rtol 1e-12 (a second
  // method). For a 4th-order method e(h) ≈ (y_h − y_{h/2})·16/15 (Richardson); the actual error
  // must match that estimate within 10 %, which it cannot if a stage were wrong or reused.
  auto solve = [](IntegratorParams p) {
    Pendulum ode;
    const double y0[2] = {0.8, -0.2};
    auto integ = make_integrator(p, ode, 2, 0.0, y0);
    double y[2];
    for (int k = 1; k <= 400; ++k) integ->advance(0.005 * k, y);
    return y[0];
  };
  IntegratorParams ref;
  ref.kind = IntegratorKind::arkode_erk;
  ref.rtol = 1e-12;
  ref.atol = 1e-14;
  const double exact = solve(ref), yh = solve(rk4(0.005)), yh2 = solve(rk4(0.0025));
  const double predicted = (yh - yh2) * 16 / 15;
  EXPECT_GT(std::fabs(predicted), 1e-11);  // well above the reference's own error
  EXPECT_NEAR(yh - exact, predicted, 0.1 * std::fabs(predicted));
}

TEST(Rk4, ResetRestartsFromTheGivenState) {
  Linear ode(-1.0);
  const double y0 = 1.0;
  auto integ = make_integrator(rk4(0.01), ode, 1, 0.0, &y0);
  double y = 0;
  integ->advance(0.5, &y);
  const double again = 1.0;
  integ->reset(0.5, &again);
  integ->advance(0.51, &y);
  const double z = -0.01, R = 1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24;
  EXPECT_NEAR(y, R, 1e-15);
}

TEST(Rk4, RightHandSideFailuresBecomeSolverErrorsNamingTheFlag) {
  for (const int flag : {-1, 1}) {
    FailsAt ode(0.05, flag);
    const double y0 = 1.0;
    auto integ = make_integrator(rk4(0.01), ode, 1, 0.0, &y0);
    double y = 0;
    try {
      integ->advance(0.1, &y);
      ADD_FAILURE() << "no SolverError for flag " << flag;
    } catch (const SolverError& e) {
      EXPECT_EQ(e.flag, flag < 0 ? "RK4_UNREC_RHSFUNC_ERR" : "RK4_RHSFUNC_FAIL");
      EXPECT_GE(e.t_s, 0.05);
      EXPECT_LT(e.t_s, 0.06 + 1e-12);
    }
  }
}

TEST(Rk4, TooManyStepsForOneIntervalIsASolverError) {
  Linear ode(-1.0);
  const double y0 = 1.0;
  IntegratorParams p = rk4(0.001);
  p.max_steps = 10;
  auto integ = make_integrator(p, ode, 1, 0.0, &y0);
  double y = 0;
  integ->advance(0.01, &y);  // exactly 10 steps: allowed
  try {
    integ->advance(0.0211, &y);  // 12 steps
    ADD_FAILURE() << "no SolverError";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.flag, "RK4_TOO_MUCH_WORK");
  }
}

/// Records dense output at given times inside each reported step, and the steps themselves.
class DenseProbe final : public StepObserver {
 public:
  DenseProbe(std::vector<double> times, long n) : times_(std::move(times)), n_(n) {}
  std::vector<std::vector<double>> values;  ///< one per probe time, in order
  std::vector<std::pair<double, double>> steps;
  void step_done(double t0, double t1, const Integrator& integ) override {
    steps.emplace_back(t0, t1);
    while (next_ < times_.size() && times_[next_] <= t1) {
      std::vector<double> y(static_cast<std::size_t>(n_));
      integ.dense(times_[next_++], y.data());
      values.push_back(y);
    }
  }

 private:
  std::vector<double> times_;
  long n_;
  std::size_t next_ = 0;
};

TEST(Rk4, DenseOutputEndsOnTheStepAndIsThirdOrderInside) {
  // The continuous extension of classical RK4, b1 = θ − 3θ²/2 + 2θ³/3, b2 = b3 = θ² − 2θ³/3,
  // b4 = −θ²/2 + 2θ³/3 (HNW I, II.6), is exact at θ = 1 and of order 3 inside: one step of y' = λy
  // from y = 1, read at mid-step, is off exp(λh/2) by C h⁴, so halving h divides the error by 16
  // (within 20 % at these steps, where the leading term dominates).
  auto mid_error = [](double h, double* end_gap) {
    const double lambda = -4.0, y0 = 1.0;
    Linear ode(lambda);
    auto integ = make_integrator(rk4(h), ode, 1, 0.0, &y0);
    DenseProbe probe({0.5 * h, h}, 1);
    double y = 0;
    integ->advance(h, &y, &probe);
    *end_gap = std::fabs(probe.values.at(1)[0] - y);
    return std::fabs(probe.values.at(0)[0] - std::exp(lambda * 0.5 * h));
  };
  double gap1 = 1, gap2 = 1;
  const double e1 = mid_error(0.04, &gap1), e2 = mid_error(0.02, &gap2);
  EXPECT_LT(gap1, 1e-15);  // θ = 1: the step's own result
  EXPECT_LT(gap2, 1e-15);
  EXPECT_NEAR(e1 / e2, 16.0, 3.2);
}

TEST(Rk4, EachInternalStepIsReportedWithItsOwnInterpolant) {
  // 12 ms at 5 ms a step: three 4 ms steps, each reported; the oscillator read at 2, 6 and 10 ms
  // (inside steps 1, 2, 3) is within 1e-9 of cos(3t) (C h⁴ with h = 4 ms, ω = 3: about 1e-10).
  Oscillator ode(3.0);
  const double y0[2] = {1.0, 0.0};
  auto integ = make_integrator(rk4(0.005), ode, 2, 0.0, y0);
  DenseProbe probe({0.002, 0.006, 0.010}, 2);
  double y[2];
  integ->advance(0.012, y, &probe);
  ASSERT_EQ(probe.steps.size(), 3u);
  EXPECT_NEAR(probe.steps[1].first, 0.004, 1e-15);
  ASSERT_EQ(probe.values.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(probe.values[i][0], std::cos(3.0 * (0.002 + 0.004 * i)), 1e-9) << i;
}

/// An adaptive integrator at rtol 1e-8, atol 1e-10 on the oscillator from (1, 0) at t = 0.
std::unique_ptr<Integrator> tight_oscillator(IntegratorKind k, Oscillator& ode) {
  IntegratorParams p;
  p.kind = k;
  p.rtol = 1e-8;
  p.atol = 1e-10;
  const double y0[2] = {1.0, 0.0};
  return make_integrator(p, ode, 2, 0.0, y0);
}

TEST(AdaptiveIntegrators, DenseOutputInsideTheirStepsMeetsTheTolerance) {
  // The SUNDIALS interpolants (CVodeGetDky, ERKStepGetDky) between stops: cos(3t) read every
  // 1 ms while the integrator stops only every 50 ms, within 1e-6 at rtol 1e-8.
  for (const IntegratorKind k : {IntegratorKind::arkode_erk, IntegratorKind::cvode_adams, IntegratorKind::cvode_bdf}) {
    Oscillator ode(3.0);
    auto integ = tight_oscillator(k, ode);
    std::vector<double> times;
    for (int i = 1; i < 1000; ++i) times.push_back(0.001 * i);
    DenseProbe probe(times, 2);
    double y[2];
    for (int i = 1; i <= 20; ++i) integ->advance(0.05 * i, y, &probe);
    ASSERT_EQ(probe.values.size(), times.size()) << to_string(k);
    double worst = 0;
    for (std::size_t i = 0; i < times.size(); ++i) worst = std::max(worst, std::fabs(probe.values[i][0] - std::cos(3 * times[i])));
    EXPECT_LT(worst, 1e-6) << to_string(k);
  }
}

TEST(AdaptiveIntegrators, MeetTheirTolerancesOnTheOscillator) {
  // cos(ω t) over 2 s: the global error of a tolerance-controlled method stays within a small
  // multiple of rtol for this well-conditioned problem (factor 100 allowed).
  for (const IntegratorKind k : {IntegratorKind::arkode_erk, IntegratorKind::cvode_adams, IntegratorKind::cvode_bdf}) {
    Oscillator ode(3.0);
    auto integ = tight_oscillator(k, ode);
    double y[2];
    for (int i = 1; i <= 200; ++i) integ->advance(0.01 * i, y);
    EXPECT_NEAR(y[0], std::cos(6.0), 1e-6) << to_string(k);
  }
}

}  // namespace
}  // namespace wtsim::sim
