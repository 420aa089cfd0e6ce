// The default config holds every Table 4 case with the memo's values, and each class of bad
// input is rejected with its location, key path, expectation and finding.
#include "sim/config/load.hpp"
#include "sim/config/names.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

namespace wtsim::sim {
namespace {

using ::testing::HasSubstr;
const std::string kDefault = WTSIM_SOURCE_DIR "/config/table4.yaml";

TEST(DefaultConfig, EveryTable4CaseWithTheMemosAmplitudeAndWidth) {
  // SEED-DIGEST.md section 7, transcribed independently of config/table4.yaml.
  const std::map<std::string, std::tuple<models::Surface, std::string, double, double>> table4 = {
      {"19-01", {models::kElevator, "doublet", 4.0, 0.55}}, {"19-02", {models::kElevator, "doublet", -4.0, 0.55}},
      {"23-01", {models::kElevator, "doublet", 4.0, 0.55}}, {"19-03", {models::kElevator, "3211", 3.0, 0.30}},
      {"19-04", {models::kElevator, "3211", -3.0, 0.30}}, {"23-02", {models::kElevator, "3211", 3.0, 0.30}},
      {"19-05", {models::kElevator, "mseq", 2.0, 0.20}}, {"19-06", {models::kElevator, "mseq", -2.0, 0.20}},
      {"20-09", {models::kElevator, "mseq", 2.0, 0.20}}, {"23-03", {models::kElevator, "mseq", 2.0, 0.20}},
      {"20-01", {models::kRudder, "doublet", -2.0, 0.44}}, {"20-02", {models::kRudder, "doublet", 2.0, 0.44}},
      {"23-04", {models::kRudder, "doublet", -2.0, 0.44}}, {"20-03", {models::kRudder, "3211", 1.5, 0.22}},
      {"20-04", {models::kRudder, "3211", -1.5, 0.22}}, {"20-05", {models::kRudder, "3211", 1.5, 0.22}},
      {"20-06", {models::kRudder, "3211", -1.5, 0.22}}, {"23-05", {models::kRudder, "3211", 1.5, 0.22}},
      {"23-06", {models::kRudder, "mseq", 1.5, 0.22}}, {"20-07", {models::kAileron, "doublet", 2.0, 0.22}},
      {"20-08", {models::kAileron, "doublet", -2.0, 0.22}}};
  const Scenario sc = load_scenario(kDefault);
  std::map<std::string, const CaseSpec*> by_id;
  for (const auto& c : sc.cases) by_id[c.id] = &c;
  EXPECT_EQ(sc.cases.size(), 27u);
  for (const auto& [id, want] : table4) {
    ASSERT_TRUE(by_id.count(id)) << id;
    const CaseSpec& c = *by_id[id];
    EXPECT_EQ(c.surface, std::get<0>(want)) << id;
    EXPECT_EQ(c.input, std::get<1>(want)) << id;
    ASSERT_NE(c.signal, nullptr) << id;
    EXPECT_NEAR(c.signal->amplitude_rad() * 180 / M_PI, std::get<2>(want), 1e-12) << id;
    EXPECT_NEAR(c.signal->pulse_width_s(), std::get<3>(want), 1e-12) << id;
  }
  for (const char* id : {"21-1", "21-2", "21-3"}) ASSERT_TRUE(by_id.count(id)) << id;
  EXPECT_NEAR(by_id["21-1"]->wind_mps, 30.0, 1e-12);
  EXPECT_NEAR(by_id["21-2"]->wind_mps, 35.0, 1e-12);
  EXPECT_NEAR(by_id["21-3"]->wind_mps, 40.0, 1e-12);
  for (const char* id : {"21-4", "22-1", "22-2"}) {
    ASSERT_TRUE(by_id.count(id)) << id;
    EXPECT_EQ(by_id[id]->input, "alpha_sweep");
    EXPECT_NEAR(by_id[id]->wind_mps, 40.4, 1e-12);
    EXPECT_NEAR(by_id[id]->wind_end_mps, 30.0, 1e-12);
  }
}

TEST(DefaultConfig, DegreesBecomeRadiansOnce) {
  const Scenario sc = load_scenario(kDefault);
  EXPECT_NEAR(sc.plant.actuators[0].limit, 20.0 * M_PI / 180, 1e-15);
}

struct BadCase {
  const char* name;
  std::vector<std::string> sets;
  std::vector<std::string> fragments;  // each must appear in the message
};

class BadOverride : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadOverride, RejectedWithLocationPathExpectationAndFinding) {
  const BadCase& b = GetParam();
  try {
    load_scenario(kDefault, b.sets);
    FAIL() << b.name << ": accepted";
  } catch (const yamlcfg::ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& f : b.fragments) EXPECT_THAT(msg, HasSubstr(f)) << b.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Classes, BadOverride,
    ::testing::Values(
        BadCase{"unknown_key", {"airframe.mass_kgg=3"}, {"--set airframe.mass_kgg=3", "airframe.mass_kgg", "unknown key"}},
        BadCase{"wrong_type", {"airframe.mass_kg=heavy"}, {"airframe.mass_kg", "expected", "heavy"}},
        BadCase{"non_finite", {"airframe.mass_kg=.nan"}, {"airframe.mass_kg", ".nan"}},
        BadCase{"negative_mass", {"airframe.mass_kg=-30"}, {"airframe.mass_kg", "> 0", "-30"}},
        BadCase{"boolean_for_number", {"airframe.mass_kg=yes"}, {"airframe.mass_kg", "yes"}},
        BadCase{"hex", {"airframe.mass_kg=0x1E"}, {"airframe.mass_kg", "0x1E"}},
        BadCase{"inertia_not_pd", {"airframe.inertia_kg_m2.Ixz=-30"}, {"airframe.inertia_kg_m2", "positive-definite"}},
        BadCase{"pulse_not_ticks", {"clock.tick_s=0.0001", "cases[3].pulse_width_s=0.00035"}, {"cases[3].pulse_width_s", "whole number of clock ticks"}},
        BadCase{"control_period_not_ticks", {"computer.period_s=0.0050005"}, {"computer.period_s", "whole number of clock ticks"}},
        BadCase{"mseq_zero_bits", {"case_defaults.mseq.register_bits=0"}, {"register_bits", "0"}},
        BadCase{"mseq_100_bits", {"case_defaults.mseq.register_bits=100"}, {"register_bits", "100"}},
        BadCase{"anchor_inside_model", {"cables.rear.anchor1_m=[0.1,0,0]"}, {"cables.rear.anchor1_m", "outside the model"}},
        BadCase{"bad_choice", {"cables.rear.kind=elastic"}, {"cables.rear.kind", "pulley", "elastic"}},
        BadCase{"missing_parent", {"no_such_section.x=1"}, {"no_such_section"}},
        BadCase{"unknown_imu_in_run", {"run.imus=[ideal,nope]"}, {"run.imus", "nope"}},
        BadCase{"unknown_law", {"sas.type=pid"}, {"sas.type", "expected one of: sas", "pid"}},
        // Without a type the unknown-key hint lists the switch `enabled` and the law's own keys, as before laws had types.
        BadCase{"unknown_law_key", {"sas.pitchh=1"}, {"sas.pitchh", "unknown key (expected one of: enabled, pitch, roll, yaw, lift, lateral)"}},
        // Names that become parts of file names (sim/config/names.hpp).
        BadCase{"case_id_slash", {"cases[3].id=19/03"}, {"cases[3].id", "expected a name of 1 to 64 characters", "\"19/03\" (a '/')"}},
        BadCase{"case_id_dotdot", {"cases[3].id=.."}, {"cases[3].id", "\"..\" (a leading '.')"}},
        BadCase{"case_id_separator", {"cases[3].id=19__03"}, {"cases[3].id", "\"19__03\" (\"__\", which joins"}},
        BadCase{"case_id_trailing_underscore", {"cases[3].id=19-03_"}, {"cases[3].id", "(a '_' at an end)"}},
        BadCase{"case_id_wildcard", {"cases[3].id=19-*"}, {"cases[3].id", "(a '*')"}},
        // A hold case (21-1) asked no signal keys, but the list is every key a case accepts.
        BadCase{"unknown_case_key", {"cases[21].wind_mph=3"},
                {"cases[21].wind_mph", "unknown key (expected one of: id, table4, input, surface, wind_mps, duration_s, "
                 "amplitude_deg, pulse_width_s, mseq, interpolation, file, surfaces, band_hz, harmonics, input_duration_s, input_start_s, reengage_after_s, sas_off_s, sas_on_s, "
                 "wind_end_mps, ramp_start_s, ramp_duration_s, initial_state)"}},
        BadCase{"unknown_case_defaults_key", {"case_defaults.wind_mph=3"},
                {"case_defaults.wind_mph", "unknown key (expected one of: wind_mps, duration_s, sas_off_s, input_start_s, "
                 "reengage_after_s, mseq)"}},
        BadCase{"timeout_zero", {"run.timeout_s=0"}, {"run.timeout_s", "> 0", "0"}},
        BadCase{"max_output_zero", {"run.max_output_bytes=0"}, {"run.max_output_bytes", ">= 1", "0"}}));

TEST(Names, SafeNameRule) {
  for (const char* ok : {"19-03", "21-4", "fog_analog", "ideal", "a.b", "v+2", "A", "x1.5_y-2"})
    EXPECT_EQ(safe_name_problem(ok), "") << ok;
  EXPECT_EQ(safe_name_problem(""), "an empty name");
  EXPECT_EQ(safe_name_problem(std::string(64, 'a')), "");
  EXPECT_EQ(safe_name_problem(std::string(65, 'a')), "a name of 65 bytes");
  EXPECT_EQ(safe_name_problem("/../../../ESCAPED"), "a '/'");
  EXPECT_EQ(safe_name_problem("a\\b"), "a '\\'");
  EXPECT_EQ(safe_name_problem(".."), "a leading '.'");
  EXPECT_EQ(safe_name_problem(".x"), "a leading '.'");
  EXPECT_EQ(safe_name_problem("_x"), "a '_' at an end");
  EXPECT_EQ(safe_name_problem("x_"), "a '_' at an end");
  EXPECT_EQ(safe_name_problem("a__b"), "\"__\", which joins the parts of a run file's name");
  EXPECT_EQ(safe_name_problem("a b"), "a space");
  EXPECT_EQ(safe_name_problem("a\nb"), "a control character");
  EXPECT_EQ(safe_name_problem("caf\xc3\xa9"), "a non-ASCII byte");
  // With no '_' at an end and no "__" inside, "<case>__<imu>" holds exactly one "__": it splits
  // back one way only ("a_" + "__" + "b" would read as "a" and "_b").
}

TEST(DefaultConfig, NoTimeoutSetSoTheDefaultApplies) {
  const Scenario sc = load_scenario(kDefault);
  EXPECT_FALSE(sc.run.timeout_s.has_value());
  EXPECT_EQ(sc.run.max_output_bytes, std::uint64_t{2147483648});
}

TEST(LoadOptions, WithoutCasesNorDigestTheRestIsTheWholeLoads) {
  // A stability-only Monte Carlo sample reads neither: the plant, the law and the variants must
  // come out as the whole load gives them, the cases and faults empty, the digest unset.
  const Scenario whole = load_scenario(kDefault, {"aero.derivatives.Cm_q=-9.5"});
  LoadOptions o;
  o.cases = false;
  o.digest = false;
  o.resolved_text = false;
  const Scenario part = load_scenario(kDefault, {"aero.derivatives.Cm_q=-9.5"}, o);
  EXPECT_TRUE(part.cases.empty());
  EXPECT_TRUE(part.faults.empty());
  EXPECT_TRUE(part.config_sha256.empty());
  EXPECT_FALSE(whole.cases.empty());
  EXPECT_FALSE(whole.config_sha256.empty());
  EXPECT_EQ(part.plant.aero.d.Cm_q, -9.5);
  EXPECT_EQ(part.plant.aero.d.Cm_q, whole.plant.aero.d.Cm_q);
  EXPECT_EQ(part.plant.cables.size(), whole.plant.cables.size());
  EXPECT_EQ(part.computer.period_s, whole.computer.period_s);
  EXPECT_EQ(part.imus.size(), whole.imus.size());
  // A key the cases would read is taken as read, unchecked: a misspelt one elsewhere still fails.
  EXPECT_THROW(load_scenario(kDefault, {"aero.derivatives.Cm_qq=1"}, o), yamlcfg::ConfigError);
}

TEST(ControlLaw, TypeDefaultsToTheSas) {
  // An explicit `type: sas` builds the same law as the default: equal gain matrices.
  const Scenario a = load_scenario(kDefault), b = load_scenario(kDefault, {"sas.type=sas"});
  const auto ga = a.law->linear_gains(), gb = b.law->linear_gains();
  EXPECT_EQ(ga.Ky, gb.Ky);
  EXPECT_EQ(ga.Ki, gb.Ki);
  EXPECT_EQ(ga.integrates, gb.integrates);
}

TEST(InitialState, DefaultIsTheTrimWithEverySwitchOn) {
  const Scenario sc = load_scenario(kDefault);
  for (const auto& c : sc.cases) {
    EXPECT_EQ(c.initial_state.from, InitialStateParams::From::trim) << c.id;
    EXPECT_FALSE(c.initial_state.has_offset) << c.id;
  }
  EXPECT_TRUE(sc.plant.aero.enabled);
  EXPECT_TRUE(sc.envelope.enabled);
  EXPECT_TRUE(sc.sas_enabled);
  EXPECT_EQ(sc.plant.gravity_T, Eigen::Vector3d(0, 0, 9.80665));  // standard gravity, +z_T down
  EXPECT_EQ(sc.plant.cables.size(), 2u);
}

TEST(InitialState, SetReachesKeysInsideMappingsTheFilesLeaveOut) {
  // The default config has neither initial_state nor its offset: --set creates them.
  const Scenario sc = load_scenario(kDefault, {"initial_state.offset.position_m=[0,0,0.01]",
                                               "initial_state.offset.rates_deg_s=[0,2,0]"});
  for (const auto& c : sc.cases) {
    EXPECT_TRUE(c.initial_state.has_offset) << c.id;
    EXPECT_EQ(c.initial_state.p_T, Eigen::Vector3d(0, 0, 0.01)) << c.id;
    EXPECT_NEAR(c.initial_state.w_B.y(), 2 * M_PI / 180, 1e-15) << c.id;
    EXPECT_EQ(c.initial_state.v_T, Eigen::Vector3d::Zero()) << "an offset's keys default to zero";
  }
}

TEST(InitialState, TheCasesOwnWins) {
  const Scenario sc = load_scenario(kDefault, {"sas.enabled=false", "initial_state.offset.position_m=[0,0,0.01]",
                                               "cases[3].initial_state.from=given",
                                               "cases[3].initial_state.position_m=[0,0.1,0]",
                                               "cases[3].initial_state.velocity_mps=[1,0,0]",
                                               "cases[3].initial_state.attitude_deg=[0,5,0]",
                                               "cases[3].initial_state.rates_deg_s=[0,0,0]",
                                               "cases[3].initial_state.surfaces_deg=[-2,0,1]"});
  EXPECT_FALSE(sc.sas_enabled);
  const InitialStateParams& own = sc.cases[3].initial_state;
  EXPECT_EQ(own.from, InitialStateParams::From::given);
  EXPECT_EQ(own.p_T, Eigen::Vector3d(0, 0.1, 0));
  EXPECT_EQ(own.v_T, Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR(own.euler.y(), 5 * M_PI / 180, 1e-15);
  EXPECT_NEAR(own.surfaces.x(), -2 * M_PI / 180, 1e-15);
  EXPECT_NEAR(own.surfaces.z(), 1 * M_PI / 180, 1e-15);
  EXPECT_EQ(sc.cases[2].initial_state.from, InitialStateParams::From::trim);
  EXPECT_EQ(sc.cases[2].initial_state.p_T, Eigen::Vector3d(0, 0, 0.01));
}

TEST(InitialState, EveryVerificationSetIsAcceptedOnTheDefaultConfig) {
  // The free body of docs/verification.md, made from the default config by --set alone.
  const Scenario sc = load_scenario(kDefault, {"cables={}", "aero.enabled=false", "envelope.enabled=false",
                                               "sas.enabled=false", "tunnel.turbulence.intensity_pct=0",
                                               "initial_state.from=given", "initial_state.position_m=[0,0,0]",
                                               "initial_state.velocity_mps=[0,0,0]",
                                               "initial_state.attitude_deg=[0,0,0]",
                                               "initial_state.rates_deg_s=[20,5,10]", "environment.gravity_mps2=0"});
  EXPECT_TRUE(sc.plant.cables.empty());
  EXPECT_FALSE(sc.plant.aero.enabled);
  EXPECT_FALSE(sc.envelope.enabled);
  EXPECT_EQ(sc.plant.gravity_T, Eigen::Vector3d::Zero());
  EXPECT_NEAR(sc.cases[0].initial_state.w_B.x(), 20 * M_PI / 180, 1e-15);
}

TEST(InitialState, GivenSurfacesBeyondTheirLimitAreRefused) {
  try {
    load_scenario(kDefault, {"sas.enabled=false", "initial_state.from=given", "initial_state.position_m=[0,0,0]",
                             "initial_state.velocity_mps=[0,0,0]", "initial_state.attitude_deg=[0,0,0]",
                             "initial_state.rates_deg_s=[0,0,0]", "initial_state.surfaces_deg=[0,0,25]"});
    FAIL() << "accepted a rudder at 25 deg (limit 20)";
  } catch (const yamlcfg::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("initial_state.surfaces_deg: expected deflections within the actuators' limits"));
    EXPECT_THAT(e.what(), HasSubstr("found 25 deg"));
  }
}

}  // namespace
}  // namespace wtsim::sim
