#pragma once
// summary.csv read back as a table: each run's status and its metric values, by case, IMU and
// global seed. What the comparisons across IMUs (comparison.hpp), across run directories
// (compare.hpp) and across sweep points (sweep.hpp) are computed from.
//
// A metric is every summary column but the run's identity and inputs (case, imu, seed, surface,
// input, amplitude_deg, pulse_width_s, wind_mps, wind_end_mps, status, sim_s, message); its unit
// is the one its name ends in. A run's value is there when the run is `ok` and the cell is a
// number (reengage_s −1, "never switched", counts as absent).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wtsim::sim {

struct SummaryTable {
  struct Run {
    std::string status;
    std::vector<std::optional<double>> values;  ///< by metric index
  };
  std::vector<std::string> metrics;  ///< in summary.csv's column order
  /// case → imu → global seed → run. Sorted maps: a fixed row and sum order.
  std::map<std::string, std::map<std::string, std::map<std::uint64_t, Run>>> runs;
};

/// Whether a summary.csv column is a metric (not the run's identity or inputs, listed above).
bool is_summary_metric(std::string_view column);

/// The table from summary.csv's bytes; `name` prefixes every message (a path or "summary.csv").
/// Throws std::runtime_error when the text is not CSV, is empty, or lacks the case, imu or
/// status column.
SummaryTable parse_summary(std::string_view text, const std::string& name = "summary.csv");

}  // namespace wtsim::sim
