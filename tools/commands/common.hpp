// What several subcommands share: the default config, comma lists, integer options, loading the
// scenario (a config error is exit 2) and running a plotting script.
#pragma once

#include <CLI/CLI.hpp>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sim/progress.hpp"
#include "sim/run_dir.hpp"
#include "sim/scenario.hpp"

namespace wtsim::cli {

/// Bad command line, config or input: the exit code every command uses for the user's mistakes.
constexpr int kExitUsage = 2;

/// The default config: ./config/table4.yaml, else the one beside the executable's source tree.
std::string default_config();

/// "a, b,,c" -> {a, b, c}: commas separate, spaces are dropped, empty items skipped.
std::vector<std::string> split_list(const std::string& s);

/// An integer option within [lo, hi], as "expected ..., found ...". CLI11's Range also says "not in
/// range" for "abc", and its NonNegativeNumber prints the largest double as the bound.
CLI::Validator integer_in(long long lo, long long hi = std::numeric_limits<long long>::max());

/// A real-number option: a finite decimal (no nan, inf or hexadecimal) within [lo, hi] (or
/// (lo, hi] with `lo_open`), as "expected ..., found ...". CLI11's Range lets nan through.
CLI::Validator number_in(double lo, double hi, bool lo_open = false);

/// A comma list that names at least one item: `--imu ''` selects nothing, which is a mistake,
/// not "everything".
CLI::Validator non_empty_list();

/// The positional config file and the repeatable --set overrides.
struct ConfigOptions {
  std::string path;               ///< empty: default_config()
  std::vector<std::string> sets;  ///< key.path=value
};
void add_config_options(CLI::App& cmd, ConfigOptions& o);

/// The required positional DIR: the output directory of a `wtsim run` that the command reads.
void add_run_dir_option(CLI::App& cmd, std::string& dir);

/// --quiet. Without it a command that works for more than about 2 s shows its progress on stderr
/// (sim/progress.hpp: a bar on a terminal, a line every 5 s otherwise); never on stdout.
void add_quiet_option(CLI::App& cmd, bool& quiet);

/// The scenario, or nothing after printing "wtsim: config error: ..." (the caller exits kExitUsage).
std::optional<sim::Scenario> load_config(const ConfigOptions& o);

/// DIR/comparison.csv (sim/analysis/comparison.hpp) as the batch's and merge's summary output;
/// when the reference was not flown, no file and a one-line note "wtsim <command>: ..." on stderr.
sim::run_dir::SummaryOutputs comparison_outputs(const std::string& command);

/// Runs tools/plots/<script> with Debian's python3 (matplotlib from tools/setup) and waits for it:
/// 0 when it exited 0, otherwise non-zero (its exit code, 128 + signal, or 127 if it could not start).
/// `progress` reaches the script as WTSIM_PROGRESS=none|bar|lines (tools/plots/progress.py).
int run_plot(const std::string& script, const std::vector<std::string>& args,
             sim::ProgressStyle progress = sim::ProgressStyle::none);

/// A run_plot() started before its data exists, so that Python's start and matplotlib's import
/// (about 0.4 s) overlap the command's own work. The script runs with WTSIM_PLOT_WHEN_READY=1:
/// after its imports it waits for a line "go" on its standard input (tools/plots/ready.py),
/// SIGINT ignored meanwhile, and an end of input instead ends it without drawing. finish() sends
/// "go" and waits for it as run_plot() does, returning the same codes; a script gone before
/// then (it could not start, or a signal ended it) is run again by run_plot(). Without finish()
/// (an error on the way), the destructor ends and reaps it: no figure, no zombie.
class PlotInAdvance {
 public:
  PlotInAdvance(std::string script, std::vector<std::string> args, sim::ProgressStyle progress = sim::ProgressStyle::none);
  ~PlotInAdvance();
  PlotInAdvance(const PlotInAdvance&) = delete;
  PlotInAdvance& operator=(const PlotInAdvance&) = delete;
  int finish();

 private:
  std::string script_;
  std::vector<std::string> args_;
  sim::ProgressStyle progress_;
  int pid_ = -1;  ///< the started script, −1 when none is pending
  int fd_ = -1;   ///< our end of its standard input
};

/// After a failed run_plot: "wtsim <command>: plotting failed (...)" on stderr; returns exit code 1.
int plotting_failed(const std::string& command);

}  // namespace wtsim::cli
