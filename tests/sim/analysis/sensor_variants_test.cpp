// The default config's sensor variants as the control computer reads them (issue 15): the step the
// loop sees, spec's items that do not apply, each A/D against its sensor's output step, and the
// sweep's retimed chain. Expectations are derived from the memo's figures and the converters'
// word lengths, never from a run's output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "models/sensors/suite.hpp"
#include "sim/analysis/spec.hpp"
#include "sim/analysis/sweep.hpp"
#include "sim/config/load.hpp"
#include "tests/chain_hold.hpp"

namespace wtsim::sim {
namespace {

namespace ss = models::sensors;
constexpr double kDeg = M_PI / 180;  // [rad] one degree

const Scenario& config() {
  static const Scenario sc = load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml");
  return sc;
}

// The OFG-3's analog output (memo sec. 3.3 (1), Table 2): 8 bits in sign-and-magnitude, one sign
// bit and 7 of magnitude, over ±100 deg/s. Each side has 2^7 steps, so LSB = 100/2^7 =
// 0.78125 deg/s (the same number as 200/256, but 255 codes, not 256: sign-magnitude has two
// zeros and tops out at 127 LSB = 99.2 deg/s).
constexpr double kOfg3StepDegS = 100.0 / 128;
// fog_analog's computer: a 12-bit A/D over ±10 V, a step of 10/2^11 V = 4.88 mV.
constexpr double kAdc12V = 10.0 / 2048;
// Table 3's scale factors [V per deg/s], the D/A's sensitivities in fog_analog.
constexpr double kSens[3] = {0.0527, 0.0509, 0.0504};

/// Median step between the distinct values the computer reads on axis i while a ramp from −30
/// to +30 deg/s is applied over 20 s, the chain updated every 1 ms (its own update).
double read_step(const models::ChainParams& p, int i) {
  const TickClock& clock = config().clock;
  models::Chain ch(p, clock, 11);
  const Tick dt = clock.nearest(0.001);
  const long n = 20000;
  auto in = [&](long k) {
    ss::Vec x = ss::Vec::Zero(3);
    x(i) = (-30 + 60.0 * static_cast<double>(k) / n) * kDeg;
    return x;
  };
  ch.initialise_raw(in(0), {});
  std::set<double> v;
  for (long k = 1; k <= n; ++k) {
    ch.update_raw(k * dt, in(k), {});
    v.insert(ch.out()(i));
  }
  std::vector<double> d;
  for (auto a = v.begin(), b = std::next(v.begin()); b != v.end(); ++a, ++b) d.push_back(*b - *a);
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2] / kDeg;
}

TEST(SensorVariants, Fog8bit1msReadsTheOfg3StepThroughTheTwelveBitAdc) {
  // The D/A's step is L·s volts (41 mV on x); the 12-bit A/D reads each D/A level to the nearest
  // 4.88 mV, so consecutive levels read ⌊L·s/a⌋ or ⌈L·s/a⌉ A/D steps apart (8 or 9 here) and
  // the median step lies between those, within 8 % of 0.78125 deg/s. The line's 95 µV of noise
  // (3 µV/√Hz over 1 ms) sometimes splits a level over two A/D codes, a 1-step pair, too rare to
  // move the median. The former 8-bit A/D (78 mV) read 1.48-1.55 deg/s steps.
  const auto& imus = config().imus;
  for (const char* v : {"fog_8bit_1ms", "fog_analog"})
    for (int i = 0; i < 3; ++i) {
      const double s = kSens[i], a = kAdc12V;
      const double lo = std::floor(kOfg3StepDegS * s / a) * a / s, hi = std::ceil(kOfg3StepDegS * s / a) * a / s;
      const double step = read_step(imus.at(v).gyro, i);
      EXPECT_GE(step, lo - 1e-9) << v << " axis " << i;
      EXPECT_LE(step, hi + 1e-9) << v << " axis " << i;
      EXPECT_NEAR(step / kOfg3StepDegS, 1.0, 0.08) << v << " axis " << i << ": " << step << " deg/s";
    }
}

TEST(SensorVariants, ChainStepsOfFogAnalogFromItsConverters) {
  // chain_steps from the parameters: the output's 0.78125 deg/s; the A/D's 4.88 mV over each
  // axis's D/A sensitivity, e.g. 4.88/52.7 = 0.0927 deg/s on x.
  const auto st = models::chain_steps(config().imus.at("fog_analog").gyro);
  ASSERT_EQ(st.output.size(), 3);
  ASSERT_EQ(st.adc.size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(st.output(i) / kDeg, kOfg3StepDegS, 1e-12);
    EXPECT_NEAR(st.adc(i) / kDeg, kAdc12V / kSens[i], 1e-12);
  }
}

TEST(SensorVariants, NoComputerAdcIsCoarserThanItsSensorsOutputStep) {
  // Wherever a chain's output is quantised and then read through a D/A and the computer's A/D,
  // the A/D must resolve the output's step, or the loop sees a coarser sensor than the one named.
  // The exception, intended: the memo's remedy names "A/D and D/A of about 14 bits" (sec. 3.3
  // (2)), and a 14-bit A/D over ±10 V reads the FOG's ±5 V output at 10/2^13 V = 1.22 mV, twice
  // the D/A's 5.04·2/2^14 = 0.62 mV (x); these variants keep the memo's word length, with the
  // step stated by spec's rate_resolution_read. fog_ahrs_14bit_1ms flies fog_14bit_1ms's gyros.
  const std::set<std::string> intended = {"fog_14bit_1ms", "fog_14bit_5ms", "fog_ahrs_14bit_1ms"};
  int checked = 0;
  for (const auto& [name, v] : config().imus)
    for (const models::ChainParams* c : {&v.gyro, &v.accel, &v.vertical_gyro, &v.position, &v.heading}) {
      const auto st = models::chain_steps(*c);
      if (!st.output.size() || !st.adc.size() || !(st.output.maxCoeff() > 0)) continue;
      ++checked;
      for (long i = 0; i < st.adc.size(); ++i) {
        if (intended.count(name)) {
          EXPECT_LE(st.adc(i), 2.0 * st.output(i)) << name << ": no coarser than the memo's 14-bit pair";
          continue;
        }
        EXPECT_LE(st.adc(i), st.output(i)) << name << " channel " << i << ": A/D "
                                           << st.adc(i) / kDeg << " coarser than output " << st.output(i) / kDeg;
      }
    }
  EXPECT_GE(checked, 5) << "fog_analog, _eq15, 8bit_1ms, 14bit_1ms, 14bit_5ms have quantised D/A outputs";
}

TEST(SensorVariants, SpecItemsThatDoNotApplyAreNotApplicable) {
  // ideal has no D/A on any chain: its two sensitivity items do not apply; every other item
  // applies and, truth having no error, passes. fog_digital's gyro has no D/A either.
  for (const auto& r : measure_spec(config(), "ideal")) {
    const bool sensitivity = r.item == "rate_sensitivity" || r.item == "accel_sensitivity";
    EXPECT_EQ(r.applies, !sensitivity) << r.item;
    if (r.applies) {
      EXPECT_TRUE(r.pass) << r.item << " measured " << r.measured;
    }
  }
  for (const auto& r : measure_spec(config(), "fog_digital")) {
    if (r.item == "rate_sensitivity") {
      EXPECT_FALSE(r.applies);
    }
    if (r.item == "accel_sensitivity") {
      EXPECT_TRUE(r.applies) << "the JA-5s have their analog output";
    }
  }
}

TEST(SensorVariants, SweepRetimingGivesTheAdcAtLeastTheWordLengthAndSaysWhatItReads) {
  // fog_analog at 8 bits keeps its 12-bit A/D (finer than the output); at 16 bits the A/D gets
  // 16 bits, whose step over ±10 V, 10/2^15 V, is 10/(100·s) = 1.9-2.0 times the D/A's: stated.
  const auto& base = config().imus.at("fog_analog");
  const auto v8 = derive_variant(base, 8, 0.001, "v8"), v16 = derive_variant(base, 16, 0.001, "v16");
  const auto s8 = models::chain_steps(v8.gyro), s16 = models::chain_steps(v16.gyro);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s8.adc(i) / kDeg, kAdc12V / kSens[i], 1e-12);
    EXPECT_NEAR(s16.output(i) / kDeg, 100.0 / 32768, 1e-12);
    EXPECT_NEAR(s16.adc(i) / kDeg, 10.0 / 32768 / kSens[i], 1e-12);
  }
  EXPECT_NE(v16.description.find("the computer reads"), std::string::npos) << v16.description;
}


TEST(SensorVariants, EveryChainLeftAloneBetweenItsEventsShowsWhatItWouldHaveComputed) {
  // SensorSuite::update leaves a chain alone between its events when Chain::holds_between_events
  // says its output cannot change there. For every chain of every configured variant: updated at
  // every tick against left alone as the suite does, the outputs must agree in every bit (the
  // comparison is in tests/chain_hold.hpp). The memo's FOG-IMU's gyros (sampled by the FOG every
  // 5 ms, first in the chain) are one such chain, so the rule is exercised, not vacuous.
  long left_alone = 0;
  for (const auto& [name, suite] : config().imus) {
    SCOPED_TRACE(name);
    for (const models::ChainParams* c : {&suite.gyro, &suite.accel, &suite.vertical_gyro, &suite.position, &suite.heading})
      left_alone += models::testing_support::compare_held_updates(*c, 11, config().clock);
  }
  EXPECT_TRUE(models::Chain(config().imus.at("fog_analog").gyro, config().clock, 1).holds_between_events());
  EXPECT_GT(left_alone, 0);
}
}  // namespace
}  // namespace wtsim::sim
