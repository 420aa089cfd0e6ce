#pragma once
// The output directory of `wtsim run` (and of `wtsim merge`), read by identify and report:
//
//   DIR/runs/<case>__<imu>.csv   one time history per run
//   DIR/summary.csv              one row per run, sorted by case then IMU (no timings)
//   DIR/manifest.json            version, config digest, seed, per-run status, timings, SHA-256s;
//                                written last, so its presence marks a finished directory
//
// The names live here only; writers and readers go through these functions.
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <utility>

namespace wtsim::sim::run_dir {

inline constexpr const char* kRuns = "runs";
inline constexpr const char* kSummary = "summary.csv";
inline constexpr const char* kManifest = "manifest.json";

/// "<case>__<imu>": a run's key in the manifest-derived maps and its file's stem.
std::string run_key(const std::string& case_id, const std::string& imu);
/// "runs/<case>__<imu>.csv", relative to the directory (the manifest's "files" key).
std::string run_file(const std::string& case_id, const std::string& imu);
/// (case, imu) of a run file's stem "<case>__<imu>", split at the first "__"; none without one.
std::optional<std::pair<std::string, std::string>> split_run_key(const std::string& stem);

std::string runs_path(const std::string& dir);      ///< DIR/runs
std::string summary_path(const std::string& dir);   ///< DIR/summary.csv
std::string manifest_path(const std::string& dir);  ///< DIR/manifest.json

/// Prepares DIR for new output: creates DIR/runs and removes a previous manifest before the first
/// file is replaced (a stale manifest would vouch for files a stopped batch left half-replaced).
/// Throws std::runtime_error.
void begin(const std::string& dir);

/// Writes DIR/manifest.json atomically: 2-space indented JSON and a newline. Call last.
void write_manifest(const std::string& dir, const nlohmann::json& manifest);

/// The bytes of `path`; throws std::runtime_error "<path>: cannot open" / "<path>: cannot read".
std::string read_bytes(const std::string& path);

/// Parses a manifest file; throws std::runtime_error as read_bytes does, nlohmann::json::parse_error
/// for a syntax error.
nlohmann::json read_manifest(const std::string& path);

}  // namespace wtsim::sim::run_dir
