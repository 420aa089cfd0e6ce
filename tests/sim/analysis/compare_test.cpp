#include "sim/analysis/compare.hpp"

#include <gtest/gtest.h>

#include "tests/csv_rows.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/analysis/summary_table.hpp"

namespace wtsim::sim {
namespace {

using test::csv_rows;

constexpr const char* kHead = "case,imu,seed,status,x_deg,y_s\n";

TEST(CompareSummaries, PairedDifferenceSeedBySeedWithItsStudentInterval) {
  // Three seeds. A: x = 1, 2, 4; B: x = 2, 4, 5. Differences b − a = 1, 2, 1: mean 4/3,
  // sample variance ((−1/3)² + (2/3)² + (−1/3)²)/2 = 1/3, standard error sqrt(1/9) = 1/3;
  // t(0.975, 2) = 4.302653, so the interval is 4/3 ± 1.434218.
  const SummaryTable a = parse_summary(std::string(kHead) +
                                       "19-03,fog,1,ok,1,7\n19-03,fog,2,ok,2,7\n19-03,fog,3,ok,4,7\n");
  const SummaryTable b = parse_summary(std::string(kHead) +
                                       "19-03,fog,1,ok,2,7\n19-03,fog,2,ok,4,7\n19-03,fog,3,ok,5,7\n");
  const CompareResult r = compare_summaries(a, b);
  EXPECT_EQ(r.metrics, 2u);
  EXPECT_TRUE(r.changes.empty());
  const auto rows = csv_rows(r.csv);
  ASSERT_EQ(rows.size(), 2u);
  // The CSV prints 9 significant digits: a relative error of up to 5e-9.
  constexpr double kPrinted = 1e-8;
  const auto& x = rows[0];
  EXPECT_EQ(x.at("metric"), "x_deg");
  EXPECT_EQ(x.at("seeds"), "3");
  EXPECT_NEAR(std::stod(x.at("a_mean")), 7.0 / 3, kPrinted);
  EXPECT_NEAR(std::stod(x.at("b_mean")), 11.0 / 3, kPrinted);
  EXPECT_NEAR(std::stod(x.at("diff")), 4.0 / 3, kPrinted);
  EXPECT_NEAR(std::stod(x.at("diff_ci95_low")), 4.0 / 3 - 4.302653 / 3, 1e-5);
  EXPECT_NEAR(std::stod(x.at("diff_ci95_high")), 4.0 / 3 + 4.302653 / 3, 1e-5);
  // y is the same in every run: no spread, so no interval, but a mean and a zero difference.
  const auto& y = rows[1];
  EXPECT_EQ(y.at("metric"), "y_s");
  EXPECT_NEAR(std::stod(y.at("diff")), 0.0, 1e-12);
}

TEST(CompareSummaries, OnlySeedsOkInBothArePairedAndStatusChangesAreListed) {
  // Seed 2 failed in B and seed 3 is absent from A: only seed 1 pairs.
  const SummaryTable a = parse_summary(std::string(kHead) + "c1,fog,1,ok,1,1\nc1,fog,2,ok,2,1\n");
  const SummaryTable b = parse_summary(std::string(kHead) +
                                       "c1,fog,1,ok,3,1\nc1,fog,2,diverged,,\nc1,fog,3,ok,9,1\n");
  const CompareResult r = compare_summaries(a, b);
  const auto rows = csv_rows(r.csv);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0].at("seeds"), "1");
  EXPECT_NEAR(std::stod(rows[0].at("diff")), 2.0, 1e-12);
  EXPECT_EQ(rows[0].at("diff_ci95_low"), "");  // one pair: no interval
  ASSERT_EQ(r.changes.size(), 2u);
  EXPECT_EQ(r.changes[0].seed, 2u);
  EXPECT_EQ(r.changes[0].a, "ok");
  EXPECT_EQ(r.changes[0].b, "diverged");
  EXPECT_EQ(r.changes[1].seed, 3u);
  EXPECT_EQ(r.changes[1].a, "absent");
}

TEST(CompareSummaries, ComparesTheImusBothFlewAndNamesTheRest) {
  const SummaryTable a = parse_summary(std::string(kHead) + "c1,fog,1,ok,1,1\nc1,ideal,1,ok,1,1\n");
  const SummaryTable b = parse_summary(std::string(kHead) + "c1,fog,1,ok,1,1\nc1,conv,1,ok,1,1\n");
  const CompareResult r = compare_summaries(a, b);
  EXPECT_EQ(r.imus, std::vector<std::string>{"fog"});
  EXPECT_EQ(r.only_a, std::vector<std::string>{"ideal"});
  EXPECT_EQ(r.only_b, std::vector<std::string>{"conv"});
}

TEST(CompareSummaries, DifferentCaseSetsOrNoSharedImuAreRefusedByName) {
  const SummaryTable a = parse_summary(std::string(kHead) + "19-03,fog,1,ok,1,1\n");
  const SummaryTable b = parse_summary(std::string(kHead) + "19-04,fog,1,ok,1,1\n");
  try {
    compare_summaries(a, b);
    FAIL() << "different case sets compared";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("in A only: \"19-03\""), std::string::npos) << m;
    EXPECT_NE(m.find("in B only: \"19-04\""), std::string::npos) << m;
  }
  const SummaryTable c = parse_summary(std::string(kHead) + "19-03,ideal,1,ok,1,1\n");
  EXPECT_THROW(compare_summaries(a, c), std::invalid_argument);
}

}  // namespace
}  // namespace wtsim::sim
