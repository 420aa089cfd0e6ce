#include "sim/analysis/montecarlo.hpp"

#include <gtest/gtest.h>

#include "tests/csv_rows.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace wtsim::sim {
namespace {

using test::csv_rows;

const std::map<std::string, std::string>& find(const std::vector<std::map<std::string, std::string>>& rows,
                                                const std::string& metric, const std::string& parameter = "") {
  for (const auto& r : rows)
    if (r.at("metric") == metric && (parameter.empty() || r.at("parameter") == parameter)) return r;
  static const std::map<std::string, std::string> none;
  ADD_FAILURE() << "no row " << metric << " " << parameter;
  return none;
}

TEST(McSummary, MomentsAndPercentilesOfTheOkRuns) {
  // x_deg = 1..100 in 100 ok samples: mean 50.5, sd sqrt(100·101/12) = 29.0115 (n − 1 form:
  // Σ(x − 50.5)² = 83325, /99 = 841.667, sd 29.01149); type-7 percentiles: p05 at h = 4.95 →
  // 5.95, p50 50.5, p95 at h = 94.05 → 95.05. t(0.975, 99) = 1.984217, so the interval is
  // 50.5 ± 1.984217 · 29.01149/10 = 50.5 ± 5.75652.
  std::string csv = "sample,k_m,case,imu,seed,status,x_deg,message\n";
  for (int i = 1; i <= 100; ++i)
    csv += std::to_string(i - 1) + ",0.5,c1,fog,7,ok," + std::to_string(i) + ",\n";
  const auto rows = csv_rows(mc_summary_csv(csv, {"k_m"}));
  const auto& x = find(rows, "x_deg");
  EXPECT_EQ(x.at("n"), "100");
  EXPECT_NEAR(std::stod(x.at("mean")), 50.5, 1e-9);
  EXPECT_NEAR(std::stod(x.at("sd")), 29.01149, 1e-5);
  EXPECT_NEAR(std::stod(x.at("p05")), 5.95, 1e-9);
  EXPECT_NEAR(std::stod(x.at("p50")), 50.5, 1e-9);
  EXPECT_NEAR(std::stod(x.at("p95")), 95.05, 1e-9);
  EXPECT_NEAR(std::stod(x.at("ci95_low")), 50.5 - 5.75652, 1e-4);
  EXPECT_NEAR(std::stod(x.at("ci95_high")), 50.5 + 5.75652, 1e-4);
  // The drawn column is no metric.
  for (const auto& r : rows) EXPECT_NE(r.at("metric"), "k_m");
}

TEST(McSummary, StatusSharesWithWilsonIntervals) {
  // 8 ok of 10: the Wilson 95 % interval of 0.8 is [0.4902, 0.9433] (Wilson 1927; tabulated).
  std::string csv = "sample,case,imu,seed,status,x_deg,message\n";
  for (int i = 0; i < 10; ++i) csv += std::to_string(i) + ",c1,fog,7," + (i < 8 ? "ok" : "envelope") + "," + std::to_string(i) + ",\n";
  const auto rows = csv_rows(mc_summary_csv(csv, {}));
  const auto& ok = find(rows, "status=ok");
  EXPECT_EQ(ok.at("n"), "8");
  EXPECT_NEAR(std::stod(ok.at("mean")), 0.8, 1e-12);
  EXPECT_NEAR(std::stod(ok.at("ci95_low")), 0.4902, 5e-5);
  EXPECT_NEAR(std::stod(ok.at("ci95_high")), 0.9433, 5e-5);
  EXPECT_EQ(find(rows, "status=envelope").at("n"), "2");
  // Only the ok runs enter the metric: x = 0..7, mean 3.5.
  EXPECT_NEAR(std::stod(find(rows, "x_deg").at("mean")), 3.5, 1e-12);
}

TEST(Sensitivity, SpearmanRankCorrelation) {
  // x = 1..5 against y = 2, 1, 4, 3, 5: rank differences −1, 1, −1, 1, 0, Σd² = 4, so
  // ρ = 1 − 6·4/(5·(25 − 1)) = 0.8. A monotone z = x³ has ρ = 1 (no interval: |ρ| = 1).
  const double y[] = {2, 1, 4, 3, 5};
  std::string csv = "sample,k_m,case,imu,seed,status,y_deg,z_deg,message\n";
  for (int i = 0; i < 5; ++i)
    csv += std::to_string(i) + "," + std::to_string(i + 1) + ",c1,fog,7,ok," + std::to_string(y[i]) + "," +
           std::to_string((i + 1) * (i + 1) * (i + 1)) + ",\n";
  const auto rows = csv_rows(sensitivity_csv(csv, {"k_m"}, {"k_m"}));
  const auto& ry = find(rows, "y_deg", "k_m");
  EXPECT_EQ(ry.at("n"), "5");
  EXPECT_NEAR(std::stod(ry.at("spearman")), 0.8, 1e-12);
  // Fisher z: atanh(0.8) = 1.098612, se = 1.03/sqrt(2) = 0.728320; ± 1.959964 se → tanh of
  // −0.328896 and 2.526121: [−0.317, 0.987].
  EXPECT_NEAR(std::stod(ry.at("ci95_low")), std::tanh(std::atanh(0.8) - 1.959964 * 1.03 / std::sqrt(2.0)), 1e-6);
  EXPECT_NEAR(std::stod(ry.at("ci95_low")), -0.3172, 1e-3);
  EXPECT_NEAR(std::stod(find(rows, "z_deg", "k_m").at("spearman")), 1.0, 1e-12);
}

}  // namespace
}  // namespace wtsim::sim
