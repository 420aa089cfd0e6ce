// Derived sensor variants and chain-level parameters (sim/config/variants.hpp): a derived variant
// flies as the same variant written out by hand, and each rule of update_s and bits is checked on
// the stage parameters it must reach.
#include "sim/config/variants.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/scratch_test.hpp"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "sim/batch.hpp"
#include "sim/config/load.hpp"

namespace wtsim::sim {
namespace {

namespace fs = std::filesystem;
namespace ss = models::sensors;
using ::testing::HasSubstr;

const std::string kConfigDir = WTSIM_SOURCE_DIR "/config";
const std::string kDefault = kConfigDir + "/table4.yaml";

class VariantsTest : public test::ScratchTest {
 protected:
  VariantsTest() : ScratchTest("wtsim_variants_") {}
  /// An overlay of the default config: include of table4.yaml, then `text`.
  std::string overlay(const std::string& text) const { return write("study.yaml", "include: [" + kDefault + "]\n" + text); }

  static std::string read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// The SHA-256 of the run file of case `id` flown with variant `imu` of `sc` at global seed 1.
  std::string flown(const Scenario& sc, const std::string& id, const std::string& imu, const std::string& file) const {
    const CaseSpec* cs = nullptr;
    for (const auto& c : sc.cases)
      if (c.id == id) cs = &c;
    EXPECT_NE(cs, nullptr) << id;
    if (!cs) return {};
    RunTrace trace;
    std::string sha;
    const RunResult r = fly(sc, *cs, sc.imus.at(imu), case_seed(1, id), (dir_ / file).string(), trace, &sha);
    EXPECT_EQ(r.status, RunStatus::ok) << imu << ": " << r.message;
    return sha;
  }

};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const yamlcfg::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// config/sensors.yaml writes out by hand, and describes, three variants that are fog_analog with
// one thing changed: fog_8bit_1ms "fog_analog with a 1 ms update, nothing else changed" (every
// period and the one-update latency 1 ms), fog_14bit_5ms the 14-bit D/A and A/D at 5 ms, and
// fog_14bit_1ms both. Written as derivations instead (the last of one derived variant: two deep,
// and named before its base), each must fly the same bytes under the same name and seed.
TEST_F(VariantsTest, DerivedVariantsFlyAsTheHandWrittenOnes) {
  const fs::path copy = dir_ / "config";
  fs::copy(kConfigDir, copy, fs::copy_options::recursive);
  std::string sensors = read((copy / "sensors.yaml").string());
  const std::size_t at = sensors.find("\n  fog_14bit_1ms:\n");
  ASSERT_NE(at, std::string::npos);
  // The three are the file's last variants: the lines at the variants' indentation from there on.
  std::vector<std::string> tail_variants;
  std::istringstream tail(sensors.substr(at + 1));
  for (std::string line; std::getline(tail, line);)
    if (line.size() > 2 && line.compare(0, 2, "  ") == 0 && line[2] != ' ' && line[2] != '#')
      tail_variants.push_back(line.substr(2, line.find(':') - 2));
  ASSERT_EQ(tail_variants, (std::vector<std::string>{"fog_14bit_1ms", "fog_14bit_5ms", "fog_8bit_1ms"}));
  sensors.resize(at + 1);
  sensors +=
      "  fog_14bit_1ms: {extends: fog_8bit_1ms, set: {gyro.bits: 14}}\n"
      "  fog_14bit_5ms: {extends: fog_analog, set: {gyro.bits: 14}}\n"
      "  fog_8bit_1ms: {extends: fog_analog, set: {gyro.update_s: 0.001}}\n";
  write("config/sensors.yaml", sensors);

  const Scenario hand = load_scenario(kDefault);
  const Scenario derived = load_scenario((copy / "table4.yaml").string());
  for (const char* imu : {"fog_8bit_1ms", "fog_14bit_5ms", "fog_14bit_1ms"}) {
    const std::string a = flown(hand, "19-03", imu, std::string("hand_") + imu + ".csv");
    const std::string b = flown(derived, "19-03", imu, std::string("derived_") + imu + ".csv");
    EXPECT_EQ(a, b) << imu;
    EXPECT_EQ(read((dir_ / (std::string("hand_") + imu + ".csv")).string()),
              read((dir_ / (std::string("derived_") + imu + ".csv")).string()))
        << imu;
  }
  // And a derivation changes the flight: the base itself flies other bytes.
  EXPECT_NE(flown(derived, "19-03", "fog_analog", "base.csv"), flown(derived, "19-03", "fog_8bit_1ms", "d.csv"));
}

TEST_F(VariantsTest, ADerivedVariantWithoutDescriptionSaysWhatItChanged) {
  const Scenario sc = load_scenario(overlay("imus:\n  fog_2ms: {extends: fog_analog, set: {gyro.update_s: 0.002}}\n"));
  EXPECT_EQ(sc.imus.at("fog_2ms").description, "fog_analog with gyro.update_s = 0.002");
  const Scenario given =
      load_scenario(overlay("imus:\n  fog_2ms: {description: two ms, extends: fog_analog, set: {gyro.update_s: 0.002}}\n"));
  EXPECT_EQ(given.imus.at("fog_2ms").description, "two ms");
}

// update_s: every stage with a period follows it; an output's latency of n whole periods becomes
// n T (here 2 x 5 ms = 10 ms, so 2 x 2 ms = 4 ms); the continuous computer stage has no period.
TEST_F(VariantsTest, UpdatePeriodReachesEverySamplingStageAndScalesTheLatency) {
  const Scenario sc = load_scenario(overlay(
      "imus:\n  v:\n    extends: fog_analog\n    set:\n      gyro.stages[2].latency_s: 0.01\n      gyro.update_s: 0.002\n"));
  const auto& st = sc.imus.at("v").gyro.stages;
  ASSERT_EQ(st.size(), 5u);
  EXPECT_EQ(std::get<ss::FogParams>(st[0]).period_s, 0.002);
  EXPECT_EQ(std::get<ss::ErrorModelParams>(st[1]).period_s, 0.002);
  EXPECT_EQ(std::get<ss::OutputParams>(st[2]).period_s, 0.002);
  EXPECT_EQ(std::get<ss::OutputParams>(st[2]).latency_s, 0.004);
  EXPECT_EQ(std::get<ss::AnalogParams>(st[3]).period_s, 0.002);
  // The other chains are not the gyro's.
  EXPECT_EQ(sc.imus.at("v").accel.stages.size(), sc.imus.at("fog_analog").accel.stages.size());
  EXPECT_EQ(std::get<ss::ErrorModelParams>(sc.imus.at("v").accel.stages[0]).period_s, 0.005);
}

TEST_F(VariantsTest, AChainParameterBySetOnTheCommandLine) {
  const Scenario sc = load_scenario(kDefault, {"imus.fog_analog.vertical_gyro.update_s=0.01"});
  const auto& vg = sc.imus.at("fog_analog").vertical_gyro.stages;
  EXPECT_EQ(std::get<ss::ErrorModelParams>(vg[0]).period_s, 0.01);
  EXPECT_EQ(std::get<ss::AnalogParams>(vg[2]).period_s, 0.01);
  // Every other variant keeps its own copy of the rig's vertical gyro.
  EXPECT_EQ(std::get<ss::ErrorModelParams>(sc.imus.at("fog_digital").vertical_gyro.stages[0]).period_s, 0.005);
}

// A derived variant is a copy of its base with its set: edits, so an edit of the base made later
// (a file's overrides:, --set, a Monte Carlo draw) is an edit of the copy too, as if the file had
// said it: d1 and d2 (two deep) follow the base's new nonlinearity, but d1 keeps the full scale it
// sets (and d2, a copy of d1, with it), d3 the nonlinearity it sets, d4 the vertical gyro it
// replaces whole, and d2 the value an explicit --set gave it before the base's.
TEST_F(VariantsTest, AnEditOfTheBaseReachesItsDerivedVariantsButNotWhatTheySet) {
  const std::string path = overlay(
      "imus:\n"
      "  d2: {extends: d1}\n"
      "  d1:\n    extends: fog_analog\n    set:\n      gyro.stages[1].full_scale_deg_s: 200.0\n"
      "  d3:\n    extends: fog_analog\n    set:\n      gyro.stages[1].nonlinearity_pct_fs: 2.0\n"
      "  d4: {extends: fog_analog, set: {vertical_gyro: {type: ideal}}}\n"
      "overrides:\n  imus.fog_analog.accel.stages[0].period_s: 0.002\n");
  const std::string nl = "imus.fog_analog.gyro.stages[1].nonlinearity_pct_fs=3.5";
  const std::string fs = "imus.fog_analog.gyro.stages[1].full_scale_deg_s=150";
  const std::string vg = "imus.fog_analog.vertical_gyro.update_s=0.01";
  const Scenario sc = load_scenario(path, {nl, fs, vg});
  const auto em = [&](const Scenario& s, const char* imu) { return std::get<ss::ErrorModelParams>(s.imus.at(imu).gyro.stages[1]); };
  // The loader's SI: the nonlinearity a fraction of full scale, the full scale in rad/s.
  constexpr double kDeg = 3.14159265358979323846 / 180;
  EXPECT_DOUBLE_EQ(em(sc, "fog_analog").nonlinearity, 3.5 / 100);
  EXPECT_DOUBLE_EQ(em(sc, "d1").nonlinearity, 3.5 / 100);
  EXPECT_DOUBLE_EQ(em(sc, "d2").nonlinearity, 3.5 / 100);
  EXPECT_DOUBLE_EQ(em(sc, "d3").nonlinearity, 2.0 / 100);
  EXPECT_DOUBLE_EQ(em(sc, "fog_analog").full_scale, 150.0 * kDeg);
  EXPECT_DOUBLE_EQ(em(sc, "d1").full_scale, 200.0 * kDeg);
  EXPECT_DOUBLE_EQ(em(sc, "d2").full_scale, 200.0 * kDeg);
  EXPECT_DOUBLE_EQ(em(sc, "d3").full_scale, 150.0 * kDeg);
  // The file's overrides: reach the copies the same way (accelerometer period 5 ms -> 2 ms).
  for (const char* imu : {"fog_analog", "d1", "d2", "d3", "d4"})
    EXPECT_EQ(std::get<ss::ErrorModelParams>(sc.imus.at(imu).accel.stages[0]).period_s, 0.002) << imu;
  EXPECT_EQ(std::get<ss::ErrorModelParams>(sc.imus.at("d1").vertical_gyro.stages[0]).period_s, 0.01);
  EXPECT_TRUE(sc.imus.at("d4").vertical_gyro.stages.empty());  // type: ideal, a chain without stages
  // Variants not derived from fog_analog keep their own copies.
  EXPECT_DOUBLE_EQ(std::get<ss::ErrorModelParams>(sc.imus.at("fog_digital").gyro.stages[1]).nonlinearity, 0.01);
  // An explicit edit of a copy, made before the base's, stays.
  const Scenario kept = load_scenario(path, {"imus.d2.gyro.stages[1].nonlinearity_pct_fs=4", nl});
  EXPECT_DOUBLE_EQ(em(kept, "d2").nonlinearity, 4.0 / 100);
  EXPECT_DOUBLE_EQ(em(kept, "d1").nonlinearity, 3.5 / 100);
  // A misspelt key of the base is reported at the base, not copied into a variant.
  EXPECT_THAT(error_of([&] { load_scenario(path, {"imus.fog_analog.gyro.stages[1].nonlinaerity_pct_fs=3"}); }),
              HasSubstr("imus.fog_analog.gyro.stages[1].nonlinaerity_pct_fs: unknown key"));
}

TEST_F(VariantsTest, ALatencyOfPartOfAnUpdateIsRefused) {
  const std::string path = overlay(
      "imus:\n  v:\n    extends: fog_analog\n    set:\n      gyro.stages[2].latency_s: 0.0075\n      gyro.update_s: 0.002\n");
  EXPECT_THAT(error_of([&] { load_scenario(path); }),
              HasSubstr("imus.v.gyro.update_s: expected a latency of whole update periods in stages[2] (output), "
                        "which update_s scales, found 0.0075 s with a period of 0.005 s"));
}

// bits: the output's word becomes N; beside it the A/D keeps its 12 bits when N is fewer and gets
// N when it is more; a chain whose only word length is the A/D (conventional: a continuous
// analog output) gets N there.
TEST_F(VariantsTest, WordLengthReachesTheOutputAndTheAdc) {
  const Scenario sc = load_scenario(overlay(
      "imus:\n"
      "  coarse: {extends: fog_analog, set: {gyro.bits: 6}}\n"
      "  fine: {extends: fog_analog, set: {gyro.bits: 16}}\n"
      "  conv14: {extends: conventional, set: {gyro.bits: 14}}\n"));
  EXPECT_EQ(std::get<ss::OutputParams>(sc.imus.at("coarse").gyro.stages[2]).quantizer.bits, 6);
  EXPECT_EQ(std::get<ss::ComputerInputParams>(sc.imus.at("coarse").gyro.stages[4]).adc_bits, 12);
  EXPECT_EQ(std::get<ss::OutputParams>(sc.imus.at("fine").gyro.stages[2]).quantizer.bits, 16);
  EXPECT_EQ(std::get<ss::ComputerInputParams>(sc.imus.at("fine").gyro.stages[4]).adc_bits, 16);
  EXPECT_EQ(std::get<ss::OutputParams>(sc.imus.at("conv14").gyro.stages[1]).quantizer.bits, 0);
  EXPECT_EQ(std::get<ss::ComputerInputParams>(sc.imus.at("conv14").gyro.stages[3]).adc_bits, 14);
}

TEST_F(VariantsTest, AChainWithoutWhatTheParameterChangesIsRefused) {
  EXPECT_THAT(error_of([&] { load_scenario(kDefault, {"imus.ideal.gyro.update_s=0.002"}); }),
              HasSubstr("imus.ideal.gyro.update_s: expected a chain of stages for update_s to change, found a chain "
                        "of type ideal"));
  // The rig's position measurement: a digital output of 0.5 mm steps, no word over a range.
  EXPECT_THAT(error_of([&] { load_scenario(kDefault, {"imus.fog_digital.position.bits=10"}); }),
              HasSubstr("found stages[1] (output) quantised by lsb_m (set its LSB instead)"));
}

TEST_F(VariantsTest, DerivedVariantErrors) {
  // Derivation keys only: the base's own keys change through set:.
  EXPECT_THAT(error_of([&] { load_scenario(overlay("imus:\n  v: {extends: fog_analog, gyro: {type: ideal}}\n")); }),
              HasSubstr("study.yaml:3:28: imus.v.gyro: unknown key of a derived variant (expected one of: extends, "
                        "set, description"));
  EXPECT_THAT(error_of([&] { load_scenario(overlay("imus:\n  v: {extends: v}\n")); }),
              HasSubstr("study.yaml:3:16: imus.v.extends: expected a base that does not lead back to this variant, "
                        "found an extends cycle: v -> v"));
  // Three deep: the cycle is named from where it closes.
  EXPECT_THAT(error_of([&] {
                load_scenario(overlay("imus:\n  a: {extends: b}\n  b: {extends: c}\n  c: {extends: a}\n"));
              }),
              HasSubstr("study.yaml:5:16: imus.c.extends: expected a base that does not lead back to this variant, "
                        "found an extends cycle: a -> b -> c -> a"));
  EXPECT_THAT(error_of([&] { load_scenario(overlay("imus:\n  v: {extends: fog_analog, set: [gyro.update_s]}\n")); }),
              HasSubstr("imus.v.set: expected a mapping of key paths inside the variant to values"));
}

TEST_F(VariantsTest, ChainParameterKeysNameEveryChain) {
  const auto& keys = chain_parameter_keys();
  EXPECT_EQ(keys.size(), 10u);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "imus.*.heading.update_s"), keys.end());
  EXPECT_NE(std::find(keys.begin(), keys.end(), "imus.*.gyro.bits"), keys.end());
}

}  // namespace
}  // namespace wtsim::sim
