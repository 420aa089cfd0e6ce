#pragma once
// `wtsim sweep --axis KEY=V1,V2,...`: a study over any configuration value. The grid is every
// combination of the axes' values (the first axis slowest); each point is the configuration with
// that point's `KEY=value` overrides after the user's own (the same text a `--set` takes, so a
// point flies byte-identically to `wtsim run --set KEY=value ...`), flown over the selected
// cases × IMUs with the same global seeds at every point (paired: a seed meets the same
// turbulence at every point, as it does for every IMU).
//
//   DIR/points/p<k>/         point k's run directory (summary.csv, manifest.json, runs/ with --history)
//   DIR/sweep.csv            point, one column per axis (named by its key path), case, imu, runs,
//                            runs_ok, and per metric <metric>_mean, <metric>_ci95_low,
//                            <metric>_ci95_high (the mean over the ok runs' seeds and its Student-t
//                            95 % interval; empty with fewer than 2 values or no spread)
//   DIR/sweep_paired.csv     point, the axes, case, imu, metric, diff (the metric at this point minus
//                            point 0's, seed by seed), diff_ci95_low, diff_ci95_high, seeds, p_value
//   DIR/sweep.json           the axes, the user's overrides, every point's overrides and directory
//
// Metrics are summary.csv's (sim/analysis/summary_table.hpp).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/progress.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

struct SweepAxis {
  std::string key;                  ///< a key path, as --set takes it
  std::vector<std::string> values;  ///< each as --set's value text
};

/// "KEY=V1,V2,..." → the axis. Commas inside brackets belong to a value ("k=[0,1],[1,0]" has two).
/// Throws std::invalid_argument naming the text: no '=', an empty key, no value, an empty value,
/// or a value given twice.
SweepAxis parse_axis(const std::string& text);

/// At most this many points (a grid of 10 axes of 4 values is 1 M points: a typo, not a study).
inline constexpr std::size_t kMaxSweepPoints = 10000;

struct AxisSweepOptions {
  std::vector<std::string> sets;  ///< the user's --set overrides, before every point's
  std::vector<SweepAxis> axes;
  std::vector<std::string> case_patterns, imus;  ///< as `wtsim run` (empty: all / run.imus)
  std::uint64_t seed = 1, seeds = 1;             ///< global seeds seed .. seed + seeds − 1
  int jobs = 1;
  std::string out_dir = "sweep";
  bool history = false;   ///< each point's runs/*.csv too
  ProgressStyle progress = ProgressStyle::none;  ///< runs done of the whole grid, on stderr
};

struct AxisSweepResult {
  std::size_t points = 0, runs = 0, not_ok = 0;
};

/// Loads every point's configuration first (a bad value stops the sweep before anything is
/// flown: `load` throws), checks the selection and output size of each, then flies them in
/// order. `load` is the CLI's loader (the config file, the given overrides). The caller holds
/// DIR's lock. Throws std::invalid_argument for a grid or selection that cannot be flown.
AxisSweepResult run_axis_sweep(const AxisSweepOptions& o,
                               const std::function<Scenario(const std::vector<std::string>& sets)>& load);

}  // namespace wtsim::sim
