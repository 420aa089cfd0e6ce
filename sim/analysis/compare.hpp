#pragma once
// `wtsim compare A B`: two run directories' summaries, run by run. The directories are two
// configurations (or two builds) flown over the same cases with the same global seeds, so a
// seed's run in A and its run in B met the same turbulence and their difference is the change's
// effect plus that seed's share of its noise: paired, as comparison.hpp pairs IMUs.
//
//   compare.csv:  case, imu, metric, a_mean, b_mean, diff, diff_ci95_low, diff_ci95_high, seeds,
//                 p_value
//
// One row per case × IMU (both sorted) × metric (summary.csv's order), for the IMUs both
// directories flew. A pair is a global seed whose runs are `ok` in both with the metric present
// in both; `seeds` counts the pairs, a_mean and b_mean are the means over them, diff the mean of
// b − a (what B changed), the interval and p-value the paired t-test's (paired.hpp), empty where
// it is undefined (fewer than 2 pairs, or no spread).
#include <cstdint>
#include <string>
#include <vector>

#include "sim/analysis/summary_table.hpp"

namespace wtsim::sim {

/// A run whose status is not the same in A and B (one of them missing counts as "absent").
struct StatusChange {
  std::string case_id, imu;
  std::uint64_t seed = 0;
  std::string a, b;
};

struct CompareResult {
  std::string csv;                    ///< compare.csv
  std::vector<StatusChange> changes;  ///< sorted by case, IMU, seed
  std::vector<std::string> imus;      ///< compared (flown in both)
  std::vector<std::string> only_a, only_b;  ///< IMUs one directory flew and the other not
  std::size_t metrics = 0;
};

/// Throws std::invalid_argument when the two directories' case sets differ (naming what is in
/// one and not the other) or when they share no IMU: such directories answer no paired question.
CompareResult compare_summaries(const SummaryTable& a, const SummaryTable& b);

}  // namespace wtsim::sim
