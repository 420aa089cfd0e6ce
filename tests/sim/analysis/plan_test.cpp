// wtsim plan's Cramér-Rao bounds (sim/analysis/plan.hpp). Expectations from the bound's form, not
// from its code: the model is linear and its noises do not depend on the input, so the
// sensitivities ∂ŷ/∂θ scale with the input's amplitude and the bound with its inverse (exact up to
// the central differences); more measurement noise can only lose information (the data with the
// larger noise are the data with the smaller noise plus an independent noise), so a variant with
// noisier instruments never has smaller bounds; N independent records of one case carry N times
// its information (the log-likelihoods of independent data add), so their bound is 1/√N of one's;
// with an ideal IMU the measurement noise is negligible beside the gusts' noise wherever the gusts
// reach an output within a step, so there the innovation covariance B ∝ σ², the gain (set by the
// ratio of the noises) and the sensitivities do not change, and a bound is ∝ σ: twice the
// intensity, twice the bound (the β derivatives and Cn_r of the rudder 3211).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "sim/analysis/plan.hpp"
#include "sim/config/load.hpp"

namespace wtsim::sim {
namespace {

const std::string kConfig = std::string(WTSIM_SOURCE_DIR) + "/config/table4.yaml";

std::map<std::string, double> bounds(const std::vector<PlanRow>& rows, const std::string& imu) {
  std::map<std::string, double> b;
  for (const auto& r : rows)
    if (r.imu == imu) b[r.derivative] = r.crb_std_error;
  return b;
}

TEST(Plan, BoundScalesWithTheInverseOfTheInputAmplitude) {
  // Case 20-03: a 3211 of 1.5 deg on the rudder; the same at 3.0 deg.
  const Scenario a = load_scenario(kConfig);
  const Scenario b = load_scenario(kConfig, {"cases[13].amplitude_deg=3.0"});
  ASSERT_EQ(a.cases[13].id, "20-03");
  PlanOptions o;
  o.case_patterns = {"20-03"};
  o.imus = {"fog_analog"};
  const auto ba = bounds(plan(a, o), "fog_analog"), bb = bounds(plan(b, o), "fog_analog");
  ASSERT_EQ(ba.size(), 13u);
  for (const auto& [name, v] : ba) {
    if (!std::isfinite(v)) continue;  // no information at any amplitude (Cl_da, Cn_da: no aileron)
    EXPECT_NEAR(bb.at(name) / v, 0.5, 0.01) << name;
  }
}

TEST(Plan, RepeatedRecordsDivideTheBoundByTheSquareRootOfTheirNumber) {
  const Scenario sc = load_scenario(kConfig);
  PlanOptions o;
  o.case_patterns = {"20-03"};
  o.imus = {"fog_analog"};
  const auto one = plan(sc, o);
  o.records = 4;
  const auto four = plan(sc, o);
  ASSERT_EQ(one.size(), four.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(four[i].records, 4);
    if (!std::isfinite(one[i].crb_std_error)) continue;
    EXPECT_NEAR(four[i].crb_std_error / one[i].crb_std_error, 0.5, 1e-9) << one[i].derivative;
  }
  o.records = 0;
  EXPECT_THROW(plan(sc, o), std::invalid_argument);
}

TEST(Plan, AnIdealImusBoundIsSetByTheTurbulence) {
  const Scenario a = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0.3"});
  const Scenario b = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0.6"});
  PlanOptions o;
  o.case_patterns = {"20-03"};
  o.imus = {"ideal"};
  const auto ba = bounds(plan(a, o), "ideal"), bb = bounds(plan(b, o), "ideal");
  for (const char* d : {"CY_beta", "Cl_beta", "Cn_beta", "Cn_r"}) EXPECT_NEAR(bb.at(d) / ba.at(d), 2.0, 0.01) << d;
}

TEST(Plan, NoisierInstrumentsNeverGiveSmallerBounds) {
  const Scenario sc = load_scenario(kConfig);
  PlanOptions o;
  o.case_patterns = {"19-03", "20-03"};
  o.imus = {"ideal", "fog_analog"};
  const auto rows = plan(sc, o);
  std::map<std::string, double> ideal;
  for (const auto& r : rows)
    if (r.imu == "ideal") ideal[r.case_id + r.derivative] = r.crb_std_error;
  int compared = 0;
  for (const auto& r : rows)
    if (r.imu == "fog_analog" && std::isfinite(r.crb_std_error)) {
      EXPECT_GE(r.crb_std_error, ideal.at(r.case_id + r.derivative)) << r.case_id << " " << r.derivative;
      ++compared;
    }
  EXPECT_GE(compared, 15);
}

TEST(Plan, UnknownVariantsAndPatternsAreInvalidArguments) {
  const Scenario sc = load_scenario(kConfig);
  PlanOptions o;
  o.imus = {"nosuch"};
  EXPECT_THROW(plan(sc, o), std::invalid_argument);
  o.imus = {"ideal"};
  o.case_patterns = {"99-*"};
  EXPECT_THROW(plan(sc, o), std::invalid_argument);
}

}  // namespace
}  // namespace wtsim::sim
