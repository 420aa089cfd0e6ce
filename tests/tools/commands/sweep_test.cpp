// `wtsim sweep --axis`: a point of the grid is the configuration with that point's --set, nothing
// else, so it flies byte-identically to `wtsim run --set`; malformed axes are usage errors.
#include <gtest/gtest.h>

#include <string>

#include "tests/tools/run_cli.hpp"

namespace wtsim::test {
namespace {

TEST(SweepCommand, APointFliesByteIdenticallyToTheSameSetRun) {
  const std::string sw = scratch_dir("wtsim_axis_sweep"), one = scratch_dir("wtsim_axis_sweep_set");
  const CliResult s = run_cli("sweep --quiet --axis sas.pitch.k_rate_s=0.37,0.74 --case 19-03 --imu ideal --history --out " + sw);
  ASSERT_EQ(s.rc, 0) << s.out;
  const CliResult r = run_cli("run --cases 19-03 --imu ideal --set sas.pitch.k_rate_s=0.74 --out " + one);
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string a = file_bytes(sw + "/points/p1/runs/19-03__ideal.csv"), b = file_bytes(one + "/runs/19-03__ideal.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "point 1 (k_rate 0.74) and the --set run differ";
  EXPECT_EQ(file_bytes(sw + "/points/p1/summary.csv"), file_bytes(one + "/summary.csv"));
  // Point 0 is another gain: its history must differ, or the axis did nothing.
  EXPECT_FALSE(file_bytes(sw + "/points/p0/runs/19-03__ideal.csv") == b);
  const std::string csv = file_bytes(sw + "/sweep.csv");
  EXPECT_EQ(csv.rfind("point,sas.pitch.k_rate_s,case,imu,runs,runs_ok,", 0), 0u) << csv.substr(0, 200);
}

TEST(SweepCommand, AnAxisWithoutValuesOrAnUnknownKeyIsAUsageError) {
  const std::string sw = scratch_dir("wtsim_axis_sweep_bad");
  CliResult r = run_cli("sweep --axis sas.pitch.k_rate_s= --case 19-03 --imu ideal --out " + sw);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("sas.pitch.k_rate_s="), std::string::npos) << r.out;
  r = run_cli("sweep --axis sas.pitch.no_such_gain=1,2 --case 19-03 --imu ideal --out " + sw);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("no_such_gain"), std::string::npos) << r.out;
  EXPECT_EQ(file_bytes(sw + "/sweep.csv"), "") << "nothing written for a refused grid";
}

}  // namespace
}  // namespace wtsim::test
