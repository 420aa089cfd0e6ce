#include "sim/analysis/axis_sweep.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace wtsim::sim {
namespace {

TEST(ParseAxis, KeyAndItsValuesInOrder) {
  const SweepAxis a = parse_axis("sas.pitch.k_rate_s=0.37,0.74,1.1");
  EXPECT_EQ(a.key, "sas.pitch.k_rate_s");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.37", "0.74", "1.1"}));
}

TEST(ParseAxis, CommasInsideBracketsBelongToOneValue) {
  const SweepAxis a = parse_axis("k=[0,1],[1,0]");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[0,1]", "[1,0]"}));
}

TEST(ParseAxis, MalformedAxesAreRefusedNamingTheText) {
  for (const std::string bad : {"sas.pitch.k_rate_s", "=1,2", "k=", "k=1,,2", "k=1,1"}) {
    try {
      parse_axis(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad.substr(0, 5)), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace wtsim::sim
