#pragma once
// `wtsim montecarlo`: the selected cases × IMUs flown over N samples of the dispersed parameters
// (dispersions.hpp), each sample with its own configuration and its own noise seed.
//
//   DIR/samples.csv     sample, one column per dispersion (its id; a group's keys each get their
//                       own column, named by the key path), then summary.csv's columns for each
//                       case × IMU of the sample (one row per sample × case × IMU, in sample,
//                       case, IMU order; `seed` is the sample's noise seed)
//   DIR/mc_summary.csv  per case × IMU × metric: n (ok runs with the metric), mean and its 95 %
//                       Student-t interval, sd, p05, p50, p95 (linear interpolation between order
//                       statistics); and per case × IMU × status, rows with metric
//                       `status=<name>`: n the count, mean the share, the interval Wilson's 95 %
//   DIR/sensitivity.csv per case × IMU × metric × dispersion (a group by its first key): Spearman's rank correlation
//                       over the ok samples, its 95 % interval (Fisher z, se 1.03/√(n−3))
//   DIR/runs/<case>__<imu>__m<k>.csv  with --history failed (runs not ok) or all
//   DIR/montecarlo.json the inputs (config, dispersions, seed, samples, method, shard) and the
//                       files' SHA-256, written last
//
// Rows are written in sample order as the samples finish, so memory holds only the samples that
// finished ahead of an unfinished one; the summary reads samples.csv back one (case, IMU) at a
// time. Sample k's scenario is the config with the sample's --set texts after the user's: its
// draws and noise depend on (seed, k) only, so it flies identically alone, in a batch or in a
// shard (`--shard K/N` flies the samples k with k mod N = K − 1).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sim/analysis/dispersions.hpp"
#include "sim/config/load.hpp"
#include "sim/progress.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

enum class HistoryPolicy { none, failed, all };

struct MonteCarloOptions {
  std::string dispersions_path;
  std::vector<std::string> sets;                 ///< the user's --set texts, before each sample's
  std::uint64_t samples = 100, seed = 1;
  SamplingMethod method = SamplingMethod::random;
  std::vector<std::string> case_patterns, imus;  ///< as `wtsim run` (empty: all / run.imus)
  bool reference_ideal = false;                  ///< also fly ideal per sample, for diff_vs_ideal
  HistoryPolicy history = HistoryPolicy::none;
  int jobs = 1, shard_index = 1, shard_count = 1;
  std::string out_dir = "montecarlo";
  ProgressStyle progress = ProgressStyle::none;
  /// Robust stability instead of flying: per sample and wind, the trim, the linear model with the
  /// drawn parameters, its modes SAS off and on (continuous) and each IMU's sampled loop (clock
  /// phases as `wtsim stability` takes them). Winds: every selected case's (its start), or
  /// `wind_mps` when given.
  bool stability_only = false;
  std::optional<double> wind_mps;  ///< [m/s]
  bool margins = false;            ///< with stability_only: the smallest phase and gain margin too
};

struct MonteCarloResult {
  std::uint64_t samples = 0, runs = 0, not_ok = 0;
};

/// `load` is the CLI's loader (the config file with the given --set texts; a sample's scenario is
/// loaded without its resolved text and with the selected variants only, LoadOptions). Checks the
/// dispersions against the nominal scenario and the selection before anything is flown; the
/// caller holds DIR's lock. Throws yamlcfg::ConfigError for a bad dispersions file and
/// std::invalid_argument for a bad selection.
MonteCarloResult run_montecarlo(const MonteCarloOptions& o,
                                const std::function<Scenario(const std::vector<std::string>& sets, const LoadOptions&)>& load);

/// Whether DIR is a montecarlo output (it holds montecarlo.json).
bool is_montecarlo_dir(const std::string& dir);

/// `wtsim merge` of montecarlo shards: every K of one N, of one study (config, --set, dispersions,
/// seed, samples, method, mode the same), each samples.csv as its montecarlo.json records it;
/// samples.csv rebuilt in sample order and the rest computed from it, so the output is
/// byte-identical to the unsharded run's (montecarlo.json included, shard "1/1"). Throws
/// std::invalid_argument naming the shard and what is wrong, before anything is written.
/// Returns the number of samples merged.
std::uint64_t merge_montecarlo(const std::vector<std::string>& shards, const std::string& out_dir);

/// With stability_only, samples.csv has per sample × wind × block (sas, model, imu, clock): status
/// (ok, or error with its message when the trim or the analysis failed), stable (1: every
/// eigenvalue's real part < 0), min_damping with its mode and frequency (the least-damped
/// governed mode, stability.hpp), and with margins the smallest phase [deg] and gain [dB] margin of
/// the loops; and mc_summary.csv per wind × block: n, p_stable, p_unstable and p_damping_ge_0_2
/// (each with Wilson's 95 % interval), and min_damping's p05/p50/p95 (and the margins').
std::string stability_summary_csv(const std::string& samples_csv);

/// The statistics files from samples.csv's text (exposed for tests).
std::string mc_summary_csv(const std::string& samples_csv, const std::vector<std::string>& drawn_columns);
/// `parameters`: the drawn columns to correlate with (a group's first key stands for the group).
std::string sensitivity_csv(const std::string& samples_csv, const std::vector<std::string>& drawn_columns,
                            const std::vector<std::string>& parameters);

}  // namespace wtsim::sim
