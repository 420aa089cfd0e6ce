#pragma once
// The output directory of `wtsim run` (and of `wtsim merge`), read by identify and report:
//
//   DIR/runs/<case>__<imu>.csv   one time history per run (<case>__<imu>__s<seed>.csv with
//                                several global seeds)
//   DIR/summary.csv              one row per run, sorted by case, IMU, seed (no timings)
//   DIR/comparison.csv           each IMU against the reference IMU, paired over the seeds
//   DIR/config.resolved.yaml     the configuration as flown, resolved (includes, derived variants,
//                                overrides and --set applied)
//   DIR/manifest.json            version, config digest, seed, per-run status, timings, SHA-256s;
//                                written last, so its presence marks a finished directory
//
// The names live here only; writers and readers go through these functions.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace wtsim::sim::run_dir {

inline constexpr const char* kRuns = "runs";
inline constexpr const char* kSummary = "summary.csv";
inline constexpr const char* kManifest = "manifest.json";
inline constexpr const char* kComparison = "comparison.csv";
/// The configuration as flown, resolved (sim/scenario.hpp Scenario::resolved_yaml): what identify
/// and report read back.
inline constexpr const char* kResolvedConfig = "config.resolved.yaml";

/// "<case>__<imu>": a run's key in the manifest-derived maps and its file's stem.
std::string run_key(const std::string& case_id, const std::string& imu);
/// "runs/<case>__<imu>.csv", relative to the directory (the manifest's "files" key).
std::string run_file(const std::string& case_id, const std::string& imu);
/// "runs/<case>__<imu>__s<seed>.csv": a run of a batch flown with several global seeds.
std::string run_file(const std::string& case_id, const std::string& imu, std::uint64_t global_seed);
/// (case, imu) of a run file's stem "<case>__<imu>", split at the first "__"; none without one.
std::optional<std::pair<std::string, std::string>> split_run_key(const std::string& stem);

std::string runs_path(const std::string& dir);      ///< DIR/runs
std::string summary_path(const std::string& dir);   ///< DIR/summary.csv
std::string manifest_path(const std::string& dir);  ///< DIR/manifest.json
std::string comparison_path(const std::string& dir);  ///< DIR/comparison.csv
std::string resolved_config_path(const std::string& dir);  ///< DIR/config.resolved.yaml

/// Files computed from summary.csv alone (the comparison across IMUs, which lives in
/// sim/analysis/, out of the engine's reach): called by the batch and by merge with DIR, the
/// summary's bytes and the reference IMU after summary.csv is written and before the manifest,
/// which lists what it returns: file name (relative to DIR) → SHA-256.
using SummaryOutputs = std::function<std::map<std::string, std::string>(
    const std::string& dir, const std::string& summary, const std::string& reference)>;

/// Prepares DIR for new output: creates DIR/runs and removes a previous manifest before the first
/// file is replaced (a stale manifest would vouch for files a stopped batch left half-replaced),
/// then the previous run files (runs/*.csv), which the new manifest would not list. The caller
/// holds DIR's io::DirectoryLock.
/// Throws std::runtime_error.
void begin(const std::string& dir);

/// Writes DIR/manifest.json atomically: 2-space indented JSON and a newline. Call last.
void write_manifest(const std::string& dir, const nlohmann::json& manifest);

/// The bytes of `path`; throws std::runtime_error "<path>: cannot open" / "<path>: cannot read".
std::string read_bytes(const std::string& path);

/// A manifest or run directory that cannot be trusted (a user error: the CLI exits 2).
class ManifestError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Bounds checked before a manifest is parsed, so that no input can exhaust memory or the stack
/// (nlohmann's parser and dump() recurse): the file size, and the nesting of arrays and objects
/// counted by an iterative scan of the bytes. A manifest the batch writes is 4 levels deep.
inline constexpr std::uint64_t kMaxManifestBytes = std::uint64_t{64} << 20;  ///< [B] 64 MiB
inline constexpr int kMaxManifestDepth = 16;

/// One run of a manifest, as checked by read_manifest.
struct ManifestRun {
  std::string case_id, imu, status;
  std::uint64_t global_seed = 0;
  std::map<std::string, std::string> files;  ///< file name (relative to DIR) → SHA-256 (hex)
  const nlohmann::json* entry = nullptr;     ///< the run's object in Manifest::json
};

/// A manifest whose every field has been checked: present where required, of its JSON type,
/// names that are plain file names, SHA-256s of 64 hex digits, each run's `files` naming exactly
/// its own run file. Not copyable: the runs point into `json`.
struct Manifest {
  Manifest() = default;
  Manifest(const Manifest&) = delete;
  Manifest& operator=(const Manifest&) = delete;
  Manifest(Manifest&&) = default;  // nlohmann::json moves its heap nodes: the pointers stay valid
  Manifest& operator=(Manifest&&) = default;

  std::string path;
  nlohmann::json json;
  int shard_index = 1, shard_count = 1;
  std::uint64_t seed = 0, seeds = 1, batch_runs = 0;
  std::map<std::string, std::string> files;  ///< summary.csv, comparison.csv, config.resolved.yaml → SHA-256
  std::vector<ManifestRun> runs;
};

/// Reads and checks DIR/manifest.json (or any manifest file): at most kMaxManifestBytes, at most
/// kMaxManifestDepth deep, valid JSON, and the shape above. Every failure is a ManifestError
/// naming the file, the key path, what was expected and what was found.
Manifest read_manifest(const std::string& path);

/// A finished run directory, checked before any work reads it: DIR/manifest.json present (else
/// "unfinished") and valid, every file it lists present with its SHA-256, no run file in runs/
/// that it does not list, and summary.csv one row per run. Throws ManifestError.
Manifest verify_finished(const std::string& dir);

/// A small JSON record a command wrote (montecarlo.json): at most kMaxManifestBytes and
/// kMaxManifestDepth deep, checked before parsing (the parser and its comparisons recurse), and
/// valid JSON. Throws ManifestError naming the file.
nlohmann::json read_json_record(const std::string& path);

/// SHA-256 (hex) of a file's bytes, read in blocks; throws ManifestError naming it.
std::string file_sha256(const std::string& path);

}  // namespace wtsim::sim::run_dir
