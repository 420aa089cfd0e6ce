// wtsim report: report.md and its figures from a `wtsim run` output directory.
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "common.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"
#include "sim/run_dir.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  std::string dir;
  std::string config;  ///< for the trim curve; empty: the run's own (report_config)
  bool quiet = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Write DIR/report.md and DIR/figures/*.png from a `wtsim run` output directory: responses like\n"
      "figs. 18-19 (true and measured rate, surface and its command) and control OFF->ON transients like\n"
      "fig. 16, each as the memo's pair (FOG-IMU against conventional) and the other variants apart,\n"
      "alpha against wind over the quasi-static trim, a metrics table, and the memo's findings\n"
      "as verdicts computed by stated rules from the directory (tools/plots/findings.py), an AHRS section\n"
      "(the on-board AHRS variants against the vertical gyro, paired over the cases; tools/plots/ahrs.py). Uses\n"
      "python3-matplotlib (tools/setup installs it). DIR must be finished (its manifest.json) and unchanged\n"
      "since (every file's SHA-256 as the manifest says, no run file it does not list), else exit 2.");
  add_run_dir_option(cmd, o.dir);
  cmd.add_option("--config", o.config,
                 "config for the trim curve (default: DIR/config.resolved.yaml, the run's own; in a directory\n"
                 "without one, the config DIR/manifest.json names, with a note)");
  add_quiet_option(cmd, o.quiet);
}

/// The configuration the run flew: DIR/config.resolved.yaml when the manifest lists it (its bytes
/// are checked with the others), else the config the manifest names, with a note on stderr.
std::string report_config(const Options& o, const sim::run_dir::Manifest& m) {
  if (!o.config.empty()) return o.config;
  if (m.files.count(sim::run_dir::kResolvedConfig)) return sim::run_dir::resolved_config_path(o.dir);
  const std::string named =
      m.json.contains("config") && m.json.at("config").is_string() ? m.json.at("config").get<std::string>() : "";
  if (named.empty())
    throw sim::run_dir::ManifestError(m.path + ": names no config and " + o.dir + " holds no " +
                                      sim::run_dir::kResolvedConfig + " (give --config)");
  std::cerr << "wtsim report: note: " << o.dir << " holds no " << sim::run_dir::kResolvedConfig
            << " (written since provenance was recorded): the trim curve uses the config its manifest names, "
            << named << ", without the run's --set\n";
  return named;
}

int run(const Options& o) {
  std::error_code ec;
  // The script runs this executable again for the trim curve.
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  // A finished directory whose files are what its manifest says (else run_dir::ManifestError, exit 2).
  const sim::run_dir::Manifest m = sim::run_dir::verify_finished(o.dir);
  const std::string config = report_config(o, m);
  const io::DirectoryLock lock(o.dir, "wtsim report", "DIR");  // report.md and figures/ go into DIR
  const sim::InterruptHandler stop_on_signal;
  if (run_plot("report.py", {o.dir, exe, config}, sim::progress_style(o.quiet)) != 0) {
    std::cerr << "wtsim report: the report script failed (python3-matplotlib; run tools/setup)\n";
    return 1;
  }
  return 0;
}

}  // namespace

Command report_command() { return make_command<Options>("report", add_options, run); }

}  // namespace wtsim::cli
