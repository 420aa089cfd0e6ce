// `wtsim spec` on chains whose Table 1 figures follow from their parameters by hand.
#include "sim/analysis/spec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace wtsim::sim {
namespace {

namespace ss = models::sensors;
constexpr double kDeg = M_PI / 180;

/// A gyro chain: hold `period_s`, `bits` over ±100 deg/s (sign-magnitude), saturation, D/A at
/// 0.05 V/(deg/s), computer compensation back to rad/s. Accelerometers ideal.
Scenario one_variant(double period_s, int bits, double saturation_deg_s) {
  Scenario sc;
  sc.clock.tick_s = 1e-6;
  models::SuiteParams s;
  s.name = "probe";
  ss::OutputParams o;
  o.period_s = period_s;
  o.quantizer = ss::quantizer_from_bits(bits, 100 * kDeg, ss::Coding::sign_magnitude, ss::Rounding::nearest);
  o.saturation = saturation_deg_s * kDeg;
  o.dac_V_per_unit = ss::Vec::Constant(3, 0.05 / kDeg);
  ss::ComputerInputParams c;
  c.C = ss::Mat::Identity(3, 3) * (kDeg / 0.05);
  c.offset = ss::Vec::Zero(3);
  s.gyro.stages = {o, c};
  sc.imus["probe"] = s;
  return sc;
}

std::map<std::string, SpecRow> rows_of(const Scenario& sc) {
  std::map<std::string, SpecRow> m;
  for (const auto& r : measure_spec(sc, "probe")) m[r.item] = r;
  return m;
}

TEST(Spec, HoldGivesHalfPeriodDelayAndSincGain) {
  // A zero-order hold of period T delays by T/2: phase at 10 Hz = 2π·10·T/2, gain sin(πfT)/(πfT).
  // spec reads the output on its 50 µs grid, which sees each held value from the hold's own
  // instant, so the delay it measures is (T − 50 µs)/2.
  const double T = 0.005, grid = 50e-6;
  const auto r = rows_of(one_variant(T, 20, 0));
  const double phase = 2 * M_PI * 10 * (T - grid) / 2, gain = std::sin(M_PI * 10 * T) / (M_PI * 10 * T);
  EXPECT_NEAR(r.at("phase_10hz").measured, phase, 0.002 * phase) << "phase at 10 Hz";
  EXPECT_NEAR(r.at("delay_10hz").measured, (T - grid) / 2 * 1000, 0.005) << "delay [ms]";
  EXPECT_NEAR(r.at("gain_10hz").measured, (1 - gain) * 100, 0.05) << "gain variation [%]";
  EXPECT_FALSE(r.at("phase_10hz").pass);
}

TEST(Spec, EightBitSignMagnitudeResolution) {
  // 8 bits with 7 of magnitude over ±100 deg/s: 100/128 = 0.78125 deg/s (memo sec. 3.3 (1)).
  const auto r = rows_of(one_variant(0, 8, 0));
  EXPECT_NEAR(r.at("rate_resolution").measured, 100.0 / 128, 1e-6) << "resolution";
  EXPECT_FALSE(r.at("rate_resolution").pass);
  EXPECT_NEAR(r.at("rate_sensitivity").measured, 5.0, 1e-6) << "0.05 V/(deg/s) is 5 V per 100 deg/s";
  EXPECT_FALSE(r.at("rate_sensitivity").pass);
  // Within the range the error is at most half an LSB, but sign-magnitude's top code is 127 LSB,
  // so at +-100 deg/s the output reads 99.22: one LSB, 0.78 %FS, is the largest error.
  EXPECT_NEAR(r.at("rate_accuracy").measured, 100.0 / 128, 1e-6) << "accuracy";
}

TEST(Spec, SaturationSetsTheRange) {
  // Saturating at 60 deg/s: the output follows within 2 %FS up to 60 and not at 65 (the 5 %FS grid).
  const auto r = rows_of(one_variant(0, 20, 60));
  EXPECT_NEAR(r.at("rate_range").measured, 60, 1e-9) << "range";
  EXPECT_FALSE(r.at("rate_range").pass);
}

TEST(Spec, ContinuousFineChainPassesTheRateRows) {
  // No hold, 20 bits (0.0002 deg/s), no saturation: every rate row but the 5 V sensitivity passes.
  const auto r = rows_of(one_variant(0, 20, 0));
  for (const char* item : {"rate_range", "rate_accuracy", "rate_resolution", "gain_10hz", "phase_10hz"})
    EXPECT_TRUE(r.at(item).pass) << item << " measured " << r.at(item).measured;
}

}  // namespace
}  // namespace wtsim::sim
