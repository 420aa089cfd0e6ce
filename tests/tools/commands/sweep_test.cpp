// `wtsim sweep --axis`: a point of the grid is the configuration with that point's --set, nothing
// else, so it flies byte-identically to `wtsim run --set`; malformed axes are usage errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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


/// The named column of a CSV's first data row (no quoted cells).
std::string first_row_cell(const std::string& text, const std::string& column) {
  std::istringstream in(text);
  std::string head, row, c;
  std::getline(in, head);
  std::getline(in, row);
  std::vector<std::string> h, r;
  for (std::istringstream s(head); std::getline(s, c, ',');) h.push_back(c);
  for (std::istringstream s(row); std::getline(s, c, ',');) r.push_back(c);
  for (std::size_t i = 0; i < h.size() && i < r.size(); ++i)
    if (h[i] == column) return r[i];
  return "";
}

TEST(SweepCommand, APresetCellIsTheBaseWithTheChainsBitsAndUpdateSet) {
  // The memo's bits x update preset flies, per cell, the base variant with gyro.bits and
  // gyro.update_s set (named <base>_<bits>bit, whose name seeds its noise): a derived variant of
  // that name written by hand must give the same osc_index in every seed, so the same mean.
  const std::string sw = scratch_dir("wtsim_preset_cell"), run = scratch_dir("wtsim_preset_cell_run");
  CliResult r = run_cli("sweep --quiet --case 19-03 --base fog_analog --bits 10 --update-ms 2 --seeds 2 --out " + sw);
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string study = ::testing::TempDir() + "wtsim_preset_cell.yaml";
  std::ofstream(study) << "include: [" << WTSIM_SOURCE_DIR << "/config/table4.yaml]\n"
                       << "imus:\n  fog_analog_10bit:\n    extends: fog_analog\n"
                       << "    set: {gyro.bits: 10, gyro.update_s: 0.002}\n";
  r = run_cli("run " + study + " --cases 19-03 --imu fog_analog_10bit --seeds 2 --no-history --out " + run);
  ASSERT_EQ(r.rc, 0) << r.out;
  std::istringstream in(file_bytes(run + "/summary.csv"));
  std::string line;
  std::getline(in, line);
  double sum = 0;
  int n = 0;
  std::size_t col = 0;
  {
    std::istringstream h(line);
    std::string c;
    for (std::size_t i = 0; std::getline(h, c, ','); ++i)
      if (c == "osc_index_deg_s") col = i;
  }
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string c;
    for (std::size_t i = 0; std::getline(l, c, ','); ++i)
      if (i == col) sum += std::stod(c);
    ++n;
  }
  ASSERT_EQ(n, 2);
  const double preset = std::stod(first_row_cell(file_bytes(sw + "/sweep.csv"), "osc_index_deg_s_mean"));
  EXPECT_NEAR(preset, sum / n, 1e-8 * preset);  // both printed to 9 digits
}

}  // namespace
}  // namespace wtsim::test
