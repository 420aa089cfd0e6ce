// `wtsim compare A B`: each row's means are the two summaries' values over the paired seeds, and
// directories that answer no paired question are refused.
#include <gtest/gtest.h>

#include "tests/csv_rows.hpp"

#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/run_cli.hpp"

namespace wtsim::test {
namespace {


TEST(CompareCommand, DiffIsBMinusAOfTheSummariesValues) {
  const std::string a = scratch_dir("wtsim_cmp_a"), b = scratch_dir("wtsim_cmp_b"), c = scratch_dir("wtsim_cmp_c");
  ASSERT_EQ(run_cli("run --cases 19-03 --imu ideal --out " + a).rc, 0);
  ASSERT_EQ(run_cli("run --cases 19-03 --imu ideal --set sas.pitch.k_rate_s=0.74 --out " + b).rc, 0);
  const CliResult r = run_cli("compare " + a + " " + b + " --out " + c);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto sa = csv_rows(file_bytes(a + "/summary.csv")), sb = csv_rows(file_bytes(b + "/summary.csv"));
  const auto cmp = csv_rows(file_bytes(c + "/compare.csv"));
  ASSERT_EQ(sa.size(), 1u);
  ASSERT_FALSE(cmp.empty());
  int checked = 0;
  for (const auto& row : cmp) {
    const std::string& m = row.at("metric");
    if (row.at("a_mean").empty()) continue;
    // One seed: the means are the runs' own values, as summary.csv printed them.
    EXPECT_NEAR(std::stod(row.at("a_mean")), std::stod(sa[0].at(m)), 1e-9 * (1 + std::abs(std::stod(sa[0].at(m))))) << m;
    EXPECT_NEAR(std::stod(row.at("diff")), std::stod(sb[0].at(m)) - std::stod(sa[0].at(m)),
                1e-9 * (1 + std::abs(std::stod(sb[0].at(m))))) << m;
    EXPECT_EQ(row.at("seeds"), "1");
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(CompareCommand, DifferentCaseSetsAndAnOutputInsideAnInputAreRefused) {
  const std::string a = scratch_dir("wtsim_cmp_set_a"), b = scratch_dir("wtsim_cmp_set_b"), c = scratch_dir("wtsim_cmp_set_c");
  ASSERT_EQ(run_cli("run --cases 19-03 --imu ideal --out " + a).rc, 0);
  ASSERT_EQ(run_cli("run --cases 19-04 --imu ideal --out " + b).rc, 0);
  CliResult r = run_cli("compare " + a + " " + b + " --out " + c);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("expected the same cases in A and B"), std::string::npos) << r.out;
  EXPECT_EQ(file_bytes(c + "/compare.csv"), "");
  r = run_cli("compare " + a + " " + a + " --out " + a);
  EXPECT_EQ(r.rc, 2) << r.out;
}

}  // namespace
}  // namespace wtsim::test
