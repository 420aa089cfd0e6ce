// The sensor suite (models/sensors/suite.hpp): ideal chains pass truth through, the accelerometer
// reads the specific force at its own location (lever arm), and a chain starts in the state its
// first update would give for the same truth.
#include "models/sensors/suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "tests/chain_hold.hpp"

namespace wtsim::models {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;  // [m/s^2] standard gravity, +z (down) in T

const TickClock kClock{1e-6};

// A body at rest at attitude R_TB reads f = −R_BT g_T.
SensorTruth at_rest(const Eigen::Matrix3d& R_TB, const Eigen::Vector3d& euler) {
  SensorTruth t;
  t.R_TB = R_TB;
  t.euler = euler;
  t.f_cm_B = -R_TB.transpose() * Eigen::Vector3d(0, 0, kG);
  t.p_T = Eigen::Vector3d(1.5, -0.25, 0.75);
  return t;
}

TEST(IdealSuite, LevelBodyAtRestReadsMinusOneGOnZ) {
  SensorSuite suite(SuiteParams{}, kClock, 1);
  const SensorTruth t = at_rest(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  suite.initialise(t);
  suite.update(0, t);
  const Measurements& m = suite.read();
  // Level: R_TB = I, f = −(0, 0, g) = (0, 0, −9.80665) m/s².
  EXPECT_NEAR(m.accel_B.x(), 0.0, 1e-12) << "accel x, level";
  EXPECT_NEAR(m.accel_B.y(), 0.0, 1e-12) << "accel y, level";
  EXPECT_NEAR(m.accel_B.z(), -9.80665, 1e-12) << "accel z, level";
  EXPECT_NEAR(m.rate_B.norm(), 0.0, 1e-15) << "rates at rest";
  EXPECT_NEAR(m.phi, 0.0, 1e-15) << "vertical gyro phi";
  EXPECT_NEAR(m.theta, 0.0, 1e-15) << "vertical gyro theta";
  EXPECT_NEAR((m.p_T - Eigen::Vector3d(1.5, -0.25, 0.75)).norm(), 0.0, 1e-15) << "position";
}

TEST(IdealSuite, PitchedThirtyDegreesAtRest) {
  // Nose up θ = 30° about y: R_TB = [[cθ, 0, sθ], [0, 1, 0], [−sθ, 0, cθ]].
  // R_BT (0, 0, g) = (−g sθ, 0, g cθ), so f = (g sθ, 0, −g cθ) = (4.903325, 0, −8.492808026) m/s²
  // (g sin 30° = 9.80665/2; g cos 30° = 9.80665·0.8660254038).
  const double th = 30 * kPi / 180;
  const Eigen::Matrix3d R_TB = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()).toRotationMatrix();
  SensorSuite suite(SuiteParams{}, kClock, 1);
  const SensorTruth t = at_rest(R_TB, Eigen::Vector3d(0, th, 0));
  suite.initialise(t);
  EXPECT_NEAR(suite.read().accel_B.x(), 4.903325, 1e-9) << "accel x after initialise, 30° pitch";
  suite.update(0, t);
  const Measurements& m = suite.read();
  EXPECT_NEAR(m.accel_B.x(), 4.903325, 1e-9) << "accel x, 30° pitch";
  EXPECT_NEAR(m.accel_B.y(), 0.0, 1e-12) << "accel y, 30° pitch";
  EXPECT_NEAR(m.accel_B.z(), -8.492808026, 1e-9) << "accel z, 30° pitch";
  EXPECT_NEAR(m.theta, th, 1e-15) << "vertical gyro theta, 30° pitch";
  EXPECT_NEAR(m.phi, 0.0, 1e-15) << "vertical gyro phi, 30° pitch";
}

SensorTruth spinning() {
  // ω = (0, 0, 2) rad/s, ω̇ = (0, 0, 3) rad/s², no specific force at the CM.
  SensorTruth t;
  t.w_B = Eigen::Vector3d(0, 0, 2);
  t.w_dot_B = Eigen::Vector3d(0, 0, 3);
  return t;
}

TEST(LeverArm, SpecificForceAtAPointOnTheXAxis) {
  // r = (0.5, 0, 0): ω × r = (0, 1, 0), ω × (ω × r) = (−2, 0, 0) (centripetal −ω² r);
  // ω̇ × r = (0, 1.5, 0) (tangential). Sum: (−2, 1.5, 0) m/s².
  const Eigen::Vector3d f = specific_force_at(spinning(), Eigen::Vector3d(0.5, 0, 0));
  EXPECT_NEAR(f.x(), -2.0, 1e-12) << "centripetal x";
  EXPECT_NEAR(f.y(), 1.5, 1e-12) << "tangential y";
  EXPECT_NEAR(f.z(), 0.0, 1e-12) << "z";
}

TEST(LeverArm, GeneralPointAddsToTheCmForce) {
  // ω = (1, 0, 0), ω̇ = (0, 2, 0), r = (0, 0.25, 0.5), f_cm = (0.1, 0.2, −9.8):
  // ω̇ × r = (2·0.5 − 0, 0 − 0, 0 − 0) = (1, 0, 0);
  // ω × r = (0·0.5 − 0·0.25, 0·0 − 1·0.5, 1·0.25 − 0) = (0, −0.5, 0.25);
  // ω × (ω × r) = (0, −0.25, −0.5) (= −r projected off the x axis).
  // f = (0.1 + 1, 0.2 − 0.25, −9.8 − 0.5) = (1.1, −0.05, −10.3).
  SensorTruth t;
  t.w_B = Eigen::Vector3d(1, 0, 0);
  t.w_dot_B = Eigen::Vector3d(0, 2, 0);
  t.f_cm_B = Eigen::Vector3d(0.1, 0.2, -9.8);
  const Eigen::Vector3d f = specific_force_at(t, Eigen::Vector3d(0, 0.25, 0.5));
  EXPECT_NEAR(f.x(), 1.1, 1e-12) << "x";
  EXPECT_NEAR(f.y(), -0.05, 1e-12) << "y";
  EXPECT_NEAR(f.z(), -10.3, 1e-12) << "z";
}

TEST(LeverArm, IdealAccelerometerAwayFromTheCmReadsIt) {
  // The suite's accelerometer chain at location (0.5, 0, 0) reads the (−2, 1.5, 0) above.
  SuiteParams sp;
  sp.accel.location_B = Eigen::Vector3d(0.5, 0, 0);
  SensorSuite suite(sp, kClock, 1);
  suite.initialise(spinning());
  suite.update(0, spinning());
  EXPECT_NEAR(suite.read().accel_B.x(), -2.0, 1e-12) << "accel x at the lever arm";
  EXPECT_NEAR(suite.read().accel_B.y(), 1.5, 1e-12) << "accel y at the lever arm";
  EXPECT_NEAR(suite.read().accel_B.z(), 0.0, 1e-12) << "accel z at the lever arm";
  EXPECT_NEAR(suite.read().rate_B.z(), 2.0, 1e-15) << "ideal gyro z";
}

TEST(ChainStart, GSensitivitySeesTheSpecificForceAtTheSensorFromTheStart) {
  // An accelerometer at r = (0.5, 0, 0) with M = I and g-sensitivity G = 0.01·I (no noise). For the
  // spinning truth it feels f = (−2, 1.5, 0) (above), so its output is f + G f = 1.01 f =
  // (−2.02, 1.515, 0), both after initialise (the steady state for this truth) and after update.
  sensors::ErrorModelParams e;
  e.M = Eigen::MatrixXd::Identity(3, 3);
  e.g_sensitivity = 0.01 * Eigen::MatrixXd::Identity(3, 3);
  ChainParams cp;
  cp.quantity = ChainQuantity::specific_force;
  cp.location_B = Eigen::Vector3d(0.5, 0, 0);
  cp.stages = {e};
  Chain chain(cp, kClock, 3);
  chain.initialise(spinning());
  EXPECT_NEAR(chain.out()(0), -2.02, 1e-12) << "accel x after initialise";
  EXPECT_NEAR(chain.out()(1), 1.515, 1e-12) << "accel y after initialise";
  chain.update(0, spinning());
  EXPECT_NEAR(chain.out()(0), -2.02, 1e-12) << "accel x after update";
  EXPECT_NEAR(chain.out()(1), 1.515, 1e-12) << "accel y after update";
}


TEST(ChainTiming, FromTheStagesOfTheChain) {
  using namespace sensors;
  // Ideal: no hold, no delay.
  EXPECT_EQ(chain_timing(ChainParams{}).hold_s, 0.0);
  // A 20 ms tracker: held 20 ms, nothing else.
  ChainParams tracker;
  ErrorModelParams e;
  e.period_s = 0.02;
  OutputParams o;
  o.period_s = 0.02;
  tracker.stages = {e, o};
  ChainTiming t = chain_timing(tracker);
  EXPECT_EQ(t.hold_s, 0.02);
  EXPECT_EQ(t.after_s, 0.0);
  // The value shown from t = 25 ms was sampled at 20 ms, from 40 ms at 40 ms.
  EXPECT_NEAR(t.sample_time(0.025), 0.020, 1e-15);
  EXPECT_NEAR(t.sample_time(0.040), 0.040, 1e-15);
  // FOG at 10 ms, output latency 10 ms, then an 8-byte 9600-baud frame of 10-bit bytes:
  // 10 ms + 80/9600 s after the hold. The sample taken at 10 m ms arrives at 10 m + 18.3 ms, so at
  // t = 40 ms the latest arrival is m = 2's (38.3 ms): the 20 ms sample.
  ChainParams digital;
  FogParams f;
  f.period_s = 0.01;
  OutputParams lat;
  lat.period_s = 0.01;
  lat.latency_s = 0.01;
  SerialParams ser;  // 9600 baud, 8 bytes of 10 bits
  digital.stages = {f, lat, ser};
  t = chain_timing(digital);
  EXPECT_NEAR(t.after_s, 0.01 + 80.0 / 9600, 1e-15);
  EXPECT_NEAR(t.sample_time(0.040), 0.020, 1e-15);
  EXPECT_NEAR(t.sample_time(0.038), 0.010, 1e-15);  // before that frame: m = 1's
  // A 2nd-order Butterworth line at 60 Hz stepped at 2.5 ms: group delay √2/ω_c (the
  // denominator s² + √2 ω_c s + ω_c² gives τ = a1/a0 = √2/ω_c) plus half the step.
  ChainParams line;
  AnalogParams a;
  a.family = FilterFamily::butterworth;
  a.order = 2;
  a.cutoff_hz = 60;
  a.period_s = 0.0025;
  line.stages = {a};
  t = chain_timing(line);
  EXPECT_NEAR(t.before_s, std::sqrt(2.0) / (2 * kPi * 60) + 0.00125, 1e-12);
  EXPECT_NEAR(t.hold_s, 0.0025, 1e-15);
}

// ---- Chain clocks (issue 15: each sensor on its own oscillator) ----

// A rate chain whose output stage holds its sample for 5 ms (5000 ticks of 1 µs).
ChainParams held_rate_chain(std::optional<double> phase_s, double drift_ppm) {
  ChainParams c;
  c.quantity = ChainQuantity::rate;
  sensors::OutputParams o;
  o.period_s = 0.005;
  c.stages.emplace_back(o);
  c.clock.phase_s = phase_s;
  c.clock.drift_ppm = drift_ppm;
  return c;
}

SensorTruth rate_truth(double q) {
  SensorTruth t = at_rest(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  t.w_B = Eigen::Vector3d(0, q, 0);
  return t;
}

TEST(ChainClock, APhaseShiftsEverySampleByItself) {
  // φ = 1.2 ms: the chain samples at 1.2, 6.2, 11.2 ms (k = 1200 + 5000 n), not at 0, 5, 10.
  Chain c(held_rate_chain(0.0012, 0), kClock, 7);
  EXPECT_DOUBLE_EQ(c.phase_s(), 0.0012);
  EXPECT_EQ(c.next_event(-1), 1200);
  EXPECT_EQ(c.next_event(1200), 6200);
  EXPECT_EQ(c.next_event(6199), 6200);
  c.initialise(rate_truth(0.1));
  // A ramp q = 1e-6 rad/s per tick: the held value is the ramp at the last sample instant.
  for (Tick k : {Tick(0), Tick(1200), Tick(3000), Tick(6199), Tick(6200), Tick(9000)}) {
    c.update(k, rate_truth(1e-6 * static_cast<double>(k)));
    const double held = k < 1200 ? 0.1 : k < 6200 ? 1200e-6 : 6200e-6;
    EXPECT_DOUBLE_EQ(c.out()(1), held) << "k = " << k;
  }
}

TEST(ChainClock, ADrawnPhaseIsAWholeTickInsideTheFirstPeriodAndDependsOnTheSeed) {
  // Drawn uniformly over the 5000 ticks of the first stage period: over 200 seeds every phase is
  // in [0, 5 ms), and their mean is within 4 standard errors of 2.5 ms (σ of the mean of a uniform
  // over 5 ms: 5/√12/√200 = 0.102 ms).
  double sum = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const Chain c(held_rate_chain(std::nullopt, 0), kClock, seed);
    EXPECT_GE(c.phase_s(), 0.0);
    EXPECT_LT(c.phase_s(), 0.005);
    EXPECT_DOUBLE_EQ(c.phase_s() * 1e6, std::round(c.phase_s() * 1e6));
    sum += c.phase_s();
  }
  EXPECT_NEAR(sum / 200, 0.0025, 4 * 0.005 / std::sqrt(12.0) / std::sqrt(200.0));
  EXPECT_NE(Chain(held_rate_chain(std::nullopt, 0), kClock, 1).phase_s(),
            Chain(held_rate_chain(std::nullopt, 0), kClock, 2).phase_s());
}

TEST(ChainClock, AFastClockShortensThePeriodAndSkipsNoSample) {
  // +200 ppm: local ticks run 1.0002 times as fast, so the n-th sample is at the first engine tick
  // with floor(k·1.0002) >= 5000 n, i.e. k = ceil(5000 n / 1.0002): n = 200 (1 s of local time)
  // at ceil(999800.03999) = 999801. Driven from event to event, the chain samples exactly once
  // per event (the held value changes at each), 200 times in that second.
  Chain c(held_rate_chain(0.0, 200), kClock, 3);
  c.initialise(rate_truth(0));
  Tick k = 0;
  int samples = 0;
  double last = -1;
  for (int n = 0; n <= 200; ++n) {
    c.update(k, rate_truth(1e-6 * static_cast<double>(k) + 1e-3));
    if (c.out()(1) != last) ++samples;
    last = c.out()(1);
    if (n == 200) {
      EXPECT_EQ(k, 999801);
    }
    k = c.next_event(k);
  }
  EXPECT_EQ(samples, 201);
}

TEST(ChainHold, ASampledChainIsLeftAloneBetweenItsEventsAndShowsTheSame) {
  // error model (noise drawn every 5 ms, its deterministic part continuous) → output sampled every
  // 5 ms with a 5 ms latency → serial line: the output stage holds, the error model before it only
  // maps its input, and the serial line after it starts no frame on a held input.
  sensors::ErrorModelParams e;
  e.M = Eigen::MatrixXd::Identity(3, 3);
  e.noise_density = Eigen::VectorXd::Constant(3, 1e-3);
  e.period_s = 0.005;
  sensors::OutputParams o;
  o.period_s = 0.005;
  o.latency_s = 0.005;
  o.quantizer.lsb = 1e-3;
  sensors::SerialParams sp;
  sp.baud = 9600;
  sp.bytes_per_frame = 8;
  sp.bits_per_byte = 10;
  sp.lsb = 1e-3;
  ChainParams c;
  c.quantity = ChainQuantity::rate;
  c.stages = {e, o, sp};
  c.clock.phase_s = 0.0013;
  EXPECT_TRUE(Chain(c, kClock, 5).holds_between_events());
  EXPECT_GT(testing_support::compare_held_updates(c, 5), 500) << "the chain was left alone between its events";
  // A fast clock (drift) changes where the events fall, not the rule.
  c.clock.drift_ppm = 150;
  EXPECT_GT(testing_support::compare_held_updates(c, 6), 500);
}

TEST(ChainHold, AStageAfterTheHoldThatReadsTheSpecificForceIsUpdatedEveryTime) {
  // A g-sensitive error model after a sampled output: its output follows the specific force
  // between the output's samples, so the chain cannot be left alone; nor one with no hold at all.
  sensors::OutputParams o;
  o.period_s = 0.005;
  sensors::ErrorModelParams e;
  e.M = Eigen::MatrixXd::Identity(3, 3);
  e.g_sensitivity = 0.01 * Eigen::MatrixXd::Identity(3, 3);
  ChainParams c;
  c.quantity = ChainQuantity::rate;
  c.stages = {o, e};
  EXPECT_FALSE(Chain(c, kClock, 1).holds_between_events());
  EXPECT_EQ(testing_support::compare_held_updates(c, 1), 0);
  c.stages = {e};
  EXPECT_FALSE(Chain(c, kClock, 1).holds_between_events());
  // Before the hold it reads what the hold ignores between samples: the chain may be left alone.
  c.stages = {e, o};
  EXPECT_TRUE(Chain(c, kClock, 1).holds_between_events());
  EXPECT_GT(testing_support::compare_held_updates(c, 1), 500);
}

// ---- What a sample reads of the truth (SensorSuite::needs_at) ----

// Every chain held for 5 ms on its own clock phase: the gyro at 1.2 ms, the accelerometer at
// 2.0 ms, the vertical gyro at 3.1 ms, position at 4.0 ms and heading at 4.6 ms.
SuiteParams phased_suite() {
  SuiteParams p;
  const double phase[5] = {0.0012, 0.0020, 0.0031, 0.0040, 0.0046};
  ChainParams* chains[5] = {&p.gyro, &p.accel, &p.vertical_gyro, &p.position, &p.heading};
  for (int i = 0; i < 5; ++i) {
    const ChainQuantity q = chains[i]->quantity;
    *chains[i] = held_rate_chain(phase[i], 0);
    chains[i]->quantity = q;
  }
  return p;
}

TEST(TruthNeeds, EachSampleAsksForWhatItsChainsRead) {
  const SensorSuite suite(phased_suite(), kClock, 1);
  using N = SensorSuite::TruthNeeds;
  auto needs = [&](Tick k) { const N n = suite.needs_at(k); return std::make_pair(n.forces, n.attitude); };
  EXPECT_EQ(needs(6200), std::make_pair(false, false));  // gyro: the rates
  EXPECT_EQ(needs(7000), std::make_pair(true, false));   // accelerometer: the forces
  EXPECT_EQ(needs(8100), std::make_pair(false, true));   // vertical gyro: the attitude
  EXPECT_EQ(needs(9000), std::make_pair(false, false));  // position
  EXPECT_EQ(needs(9600), std::make_pair(false, true));   // heading: the yaw angle
  EXPECT_EQ(needs(9601), std::make_pair(false, false));  // nothing samples
  // A g-sensitive gyro reads the specific force too.
  SuiteParams p = phased_suite();
  sensors::ErrorModelParams e;
  e.M = Eigen::MatrixXd::Identity(3, 3);
  e.g_sensitivity = 0.01 * Eigen::MatrixXd::Identity(3, 3);
  p.gyro.stages.insert(p.gyro.stages.begin(), e);
  EXPECT_TRUE(SensorSuite(p, kClock, 1).needs_at(6200).forces);
}

TEST(TruthNeeds, WhatASampleDoesNotAskForItNeverReads) {
  // Two suites driven from event to event over 50 ms with the same truths, except that the second
  // is given NaN wherever needs_at says the samples there do not read: forces (specific force,
  // ω̇) and attitude (R_TB, Euler angles). Their outputs must stay equal and finite.
  SensorSuite full(phased_suite(), kClock, 3), partial(phased_suite(), kClock, 3);
  auto truth = [](Tick k) {
    const double s = 1e-6 * static_cast<double>(k);
    SensorTruth t = at_rest(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1 * s, -0.2 * s, 0.3 * s));
    t.w_B = Eigen::Vector3d(s, 2 * s, -s);
    t.w_dot_B = Eigen::Vector3d(1, 2, -1);
    t.p_T += Eigen::Vector3d(s, 0, -s);
    return t;
  };
  full.initialise(truth(0));
  partial.initialise(truth(0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int events = 0;
  for (Tick k = full.next_event(0); k < 50000; k = full.next_event(k), ++events) {
    const SensorSuite::TruthNeeds n = partial.needs_at(k);
    SensorTruth t = truth(k);
    if (!n.forces) { t.f_cm_B.setConstant(nan); t.w_dot_B.setConstant(nan); }
    if (!n.attitude) { t.R_TB.setConstant(nan); t.euler.setConstant(nan); }
    full.sample(k, truth(k));
    partial.sample(k, t);
    const Measurements &a = full.read(), &b = partial.read();
    ASSERT_TRUE(a.rate_B.allFinite() && b.accel_B.allFinite() && std::isfinite(b.phi) && std::isfinite(b.psi))
        << "k = " << k;
    ASSERT_EQ(a.rate_B, b.rate_B) << "k = " << k;
    ASSERT_EQ(a.accel_B, b.accel_B) << "k = " << k;
    ASSERT_EQ(a.phi, b.phi) << "k = " << k;
    ASSERT_EQ(a.theta, b.theta) << "k = " << k;
    ASSERT_EQ(a.p_T, b.p_T) << "k = " << k;
    ASSERT_EQ(a.psi, b.psi) << "k = " << k;
  }
  EXPECT_EQ(events, 50) << "five chains, ten samples each";
}

}  // namespace
}  // namespace wtsim::models
