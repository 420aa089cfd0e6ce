// wtsim montecarlo: the selected cases x IMUs over N samples of dispersed parameters.
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/analysis/montecarlo.hpp"
#include "sim/batch.hpp"
#include "sim/config/load.hpp"
#include "sim/config/yaml_reader.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  std::string dispersions, cases, imus, method = "random", history = "none", shard, reference, out = "montecarlo";
  std::string metric = "q_settled_rms_deg_s";
  long long samples = 100, seed = -1;
  int jobs = 1;
  double wind_mps = 0;  ///< 0: not given
  bool quiet = false, stability_only = false, margins = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Fly the selected cases x IMU variants over N samples of the parameters a dispersions file makes\n"
      "uncertain (a YAML list of {key: <key path>, normal: {sigma | sigma_pct}, uniform: {low, high | pct},\n"
      "lognormal: {sigma_pct}, truncate_sigma; keys: [...] for a group that moves together}). Sample k's\n"
      "draws and noise seed follow from (--seed, k) only: it flies identically alone, in a batch or a shard.\n"
      "  DIR/samples.csv      sample, every drawn value (a column per key path), then summary.csv's columns\n"
      "  DIR/mc_summary.csv   per case x IMU x metric: n, mean and its 95 % interval, sd, p05, p50, p95;\n"
      "                       rows status=<name>: the count and share with Wilson's 95 % interval\n"
      "  DIR/sensitivity.csv  Spearman rank correlation of each metric with each drawn value, 95 % interval\n"
      "  DIR/montecarlo.json  the inputs and every file's SHA-256, written last\n"
      "  DIR/mc_hist_<metric>.png, DIR/mc_tornado_<metric>.png  the figures (--metric)\n"
      "Exit code: 0 every run ok, 1 some run not ok or plotting failed, 2 bad command line, config or dispersions file,\n"
      "130/143 stopped by SIGINT/SIGTERM (no samples.csv).");
  add_config_options(cmd, o.config);
  cmd.add_option("--dispersions", o.dispersions, "the dispersions file (e.g. config/dispersions.yaml)")->required();
  cmd.add_option("--samples", o.samples, "N samples (default 100)")->check(integer_in(1, 10000000));
  cmd.add_option("--cases", o.cases, "comma list of case ids, '*' and '?' globs (default all)")->check(non_empty_list());
  cmd.add_option("--imu", o.imus, "comma list of sensor variants, or all (default: run.imus)")->check(non_empty_list());
  cmd.add_option("--method", o.method, "random (default) or lhs (Latin hypercube: each of N strata of every draw once)")
      ->check(CLI::IsMember({"random", "lhs"}));
  cmd.add_option("--seed", o.seed, "the study's seed (default: run.seed)")->check(integer_in(0));
  cmd.add_option("--jobs", o.jobs, "parallel samples (default 1); output identical for any value")->check(integer_in(1, 256));
  cmd.add_option("--shard", o.shard, "K/N: fly only the samples k with k mod N = K-1");
  cmd.add_option("--history", o.history, "none (default), failed (runs not ok) or all: DIR/runs/<case>__<imu>__m<k>.csv")
      ->check(CLI::IsMember({"none", "failed", "all"}));
  cmd.add_option("--reference", o.reference,
                 "ideal: also fly the ideal IMU per sample and run, for diff_vs_ideal_deg_s (doubles the cost);\n"
                 "default none (diff_vs_ideal_deg_s empty)")
      ->check(CLI::IsMember({"ideal"}));
  cmd.add_flag("--stability-only", o.stability_only,
               "no flight: per sample, the trim, the linear model and its modes SAS off and on (continuous)\n"
               "and each IMU's sampled loop, at each selected case's wind or --wind (35 m/s without either);\n"
               "samples.csv one row per sample x wind x block, mc_summary.csv P(stable), P(unstable) and\n"
               "P(zeta >= 0.2) with Wilson intervals and the least damping's percentiles");
  cmd.add_option("--wind", o.wind_mps, "[m/s] with --stability-only: the wind speed")->check(number_in(0.1, 100.0));
  cmd.add_flag("--margins", o.margins,
               "with --stability-only: also each sampled loop's smallest phase and gain margin (slower: its\n"
               "cost per sample and IMU is in docs/analysis.md, \"Monte Carlo\")");
  cmd.add_option("--metric", o.metric,
                 "the summary metric of the figures: DIR/mc_hist_<metric>.png (histogram per IMU) and\n"
                 "DIR/mc_tornado_<metric>.png (its rank correlations); default q_settled_rms_deg_s.\n"
                 "With --stability-only: DIR/mc_hist_min_damping.png. Figures need python3-matplotlib")
      ->check(CLI::IsMember(sim::summary_columns()));
  cmd.add_option("--out", o.out, "output directory (default montecarlo)");
  add_quiet_option(cmd, o.quiet);
}

int run(const Options& o) {
  io::check_output_dir(o.out);
  const sim::InterruptHandler stop_on_signal;
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  sim::MonteCarloOptions mo;
  mo.dispersions_path = o.dispersions;
  mo.sets = o.config.sets;
  mo.samples = static_cast<std::uint64_t>(o.samples);
  mo.seed = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : sc->run.seed;
  mo.method = o.method == "lhs" ? sim::SamplingMethod::lhs : sim::SamplingMethod::random;
  mo.case_patterns = split_list(o.cases);
  mo.imus = split_list(o.imus);
  mo.reference_ideal = o.reference == "ideal";
  mo.history = o.history == "all" ? sim::HistoryPolicy::all : o.history == "failed" ? sim::HistoryPolicy::failed
                                                                                    : sim::HistoryPolicy::none;
  mo.jobs = o.jobs;
  if (!o.shard.empty()) std::tie(mo.shard_index, mo.shard_count) = sim::parse_shard(o.shard);
  mo.out_dir = o.out;
  mo.progress = sim::progress_style(o.quiet);
  mo.stability_only = o.stability_only;
  if (o.wind_mps > 0) mo.wind_mps = o.wind_mps;
  mo.margins = o.margins;
  if ((o.wind_mps > 0 || o.margins) && !o.stability_only)
    throw std::invalid_argument("--wind and --margins: expected with --stability-only (a flown case has its own wind)");
  const std::string path = o.config.path.empty() ? default_config() : o.config.path;
  const io::DirectoryLock lock(o.out, "wtsim montecarlo");
  // The figures' script starts now and draws once the files are there (PlotInAdvance).
  PlotInAdvance plot("montecarlo.py", {o.out, o.metric});
  sim::MonteCarloResult r;
  try {
    r = sim::run_montecarlo(mo, [&](const std::vector<std::string>& sets, const sim::LoadOptions& options) {
      return sim::load_scenario(path, sets, options);
    });
  } catch (const yamlcfg::ConfigError& e) {
    std::cerr << "wtsim: config error: " << e.what() << "\n";
    return kExitUsage;
  }
  int rc = r.not_ok ? 1 : 0;
  // The figures are drawn from the files, after montecarlo.json: a failed plot loses no data.
  if (plot.finish() != 0) rc = plotting_failed("montecarlo");
  std::cerr << "wtsim montecarlo: " << r.samples << " samples, " << r.runs << " runs"
            << (r.not_ok ? ", " + std::to_string(r.not_ok) + " not ok" : "") << "; results in " << o.out << "/\n";
  std::cout << o.out << "\n";
  return rc;
}

}  // namespace

/// A bad selection or shard (std::invalid_argument) is the user's mistake.
Command montecarlo_command() { return make_command<Options, std::invalid_argument>("montecarlo", add_options, run); }

}  // namespace wtsim::cli
