#pragma once
// The batch: every selected case × sensor variant, run in parallel, written deterministically
// (DESIGN.md "Outputs"). A failing run is reported with its status; it never stops the batch.
//
//   DIR/runs/<case>__<imu>.csv   one time history per run (<case>__<imu>__s<seed>.csv when the
//                                batch flies more than one global seed)
//   DIR/summary.csv              one row per run, sorted by case, IMU, global seed (no timings)
//   DIR/comparison.csv           (BatchOptions::summary_outputs) each IMU against the reference
//   DIR/manifest.json            version, config digest, seeds, per-run status, timings, SHA-256s
//                                (written last)
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sim/metrics.hpp"
#include "sim/run_dir.hpp"
#include "sim/scenario.hpp"
#include "sim/io/csv.hpp"
#include "sim/progress.hpp"
#include "sim/simulation.hpp"

namespace wtsim::sim {

struct BatchOptions {
  std::string out_dir = "results";
  std::vector<std::string> case_patterns;  ///< globs on case ids; empty = all
  std::vector<std::string> imus;           ///< empty = the config's run.imus
  int jobs = 1;
  std::uint64_t seed = 1;                  ///< the first global seed
  std::uint64_t seed_count = 1;            ///< --seeds N: global seeds seed .. seed+N-1, each flown by every run
  std::string reference;                   ///< IMU the others are compared with (manifest "reference"; empty: none)
  /// Called after summary.csv when the batch is whole (no --shard), with `reference`; see run_dir.
  run_dir::SummaryOutputs summary_outputs;
  ProgressStyle progress = ProgressStyle::none;  ///< runs done of total, on stderr (progress.hpp)
  Progress* progress_to = nullptr;         ///< count the runs into this one instead (a sweep's, over its points)
  bool write_history = true;               ///< false: no DIR/runs/*.csv (summary and manifest only)
  int shard_index = 1;                     ///< --shard K/N: this is shard K (1-based) ...
  int shard_count = 1;                     ///< ... of N; runs i with i mod N == K-1 of the sorted list
};

struct BatchRun {
  const CaseSpec* cs = nullptr;
  std::string imu;
  std::uint64_t global_seed = 0;  ///< the batch's seed this run belongs to (BatchOptions::seed + k)
  std::uint64_t seed = 0;         ///< the run's own, case_seed(global_seed, case id)
  RunResult result;
  double wall_s = 0;
  std::map<std::string, std::string> files;  ///< file name (relative to DIR) → SHA-256
  RunTrace trace;       ///< the test axis, for the metrics (emptied once they are computed)
  RunMetrics metrics;
  bool reference_only = false;  ///< a case's ideal run flown only as the diff_vs_ideal reference
};

/// summary.csv's columns, and one run's cells in that order (the row without its end): shared by
/// the batch and by montecarlo's samples.csv.
const std::vector<std::string>& summary_columns();
void summary_cells(io::CsvWriter& csv, const BatchRun& r);

/// The test axis of a case: the rate and surface its input excites (elevator → q, aileron → p,
/// rudder → r; static cases → q). Columns of the recorder table.
struct TestAxis { Col rate, meas, surface; };
TestAxis test_axis(const CaseSpec& c);

/// Flies one run, writing its time history to `path` (empty: no file) and capturing its trace.
RunResult fly(const Scenario& sc, const CaseSpec& c, const models::SuiteParams& imu, std::uint64_t seed,
              const std::string& path, RunTrace& trace, std::string* sha256 = nullptr);

struct BatchResult {
  std::vector<BatchRun> runs;  ///< sorted by case id, IMU, global seed
  int exit_code = 0;           ///< 0: every run ok; 1: some not
  std::string summary_line;
};

/// Glob with '*' and '?' (the only wildcards --cases takes).
bool glob_match(const std::string& pattern, const std::string& text);

/// Selects the runs, checking that every pattern and IMU name matches something; throws
/// std::invalid_argument naming the unmatched one (a command-line error).
/// The list is sorted by case id, then IMU name, and holds the whole batch (every shard).
std::vector<std::pair<const CaseSpec*, std::string>> select_runs(const Scenario& sc, const BatchOptions& o);

/// Parses "K/N" (1 <= K <= N <= 100000); throws std::invalid_argument quoting the text.
std::pair<int, int> parse_shard(const std::string& text);

/// Parses --seeds N (1 <= N <= kMaxSeeds, and first + N − 1 within 64 bits); throws
/// std::invalid_argument quoting the text.
inline constexpr std::uint64_t kMaxSeeds = 100000;
std::uint64_t parse_seed_count(const std::string& text, std::uint64_t first_seed);

/// The seed a case's runs share, so that every IMU variant meets the same turbulence.
std::uint64_t case_seed(std::uint64_t global_seed, const std::string& case_id);

/// Bytes one time-history cell takes at most, but for a three-digit exponent: a number of 9
/// significant digits with its sign, point, exponent and the comma after it ("-1.23456789e-05,");
/// most cells are shorter (the default batch's files average about 11).
inline constexpr std::uint64_t kHistoryCellBytes = 16;

/// [byte] the time history of one run, at most: rows (one per log period, from 0 to the end:
/// floor(duration_s × log_rate_hz) + 1) × columns × kHistoryCellBytes; saturates at 2^64 − 1.
std::uint64_t predicted_history_bytes(double duration_s, double log_rate_hz, std::size_t columns);

/// What a batch (this shard of it) will write into DIR/runs, before it runs.
struct OutputPrediction {
  std::uint64_t bytes = 0;        ///< over every history file, saturating
  std::size_t files = 0;          ///< history files
  std::size_t columns = 0;        ///< per file (one record layout for every variant)
  const CaseSpec* largest = nullptr;  ///< the case of the largest file
  double largest_rows = 0;        ///< its rows
};
OutputPrediction predict_output(const Scenario& sc, const BatchOptions& o);

/// Refuses a batch, before anything is written, whose predicted output (predict_output) is above
/// run.max_output_bytes or above the free space of the filesystem holding DIR (its nearest
/// existing parent while DIR does not exist yet): std::invalid_argument with both sizes.
/// `repeat`: the batch that many times over (montecarlo's samples with --history all).
void check_output_size(const Scenario& sc, const BatchOptions& o, std::uint64_t repeat = 1);

BatchResult run_batch(const Scenario& sc, const BatchOptions& o);

}  // namespace wtsim::sim
