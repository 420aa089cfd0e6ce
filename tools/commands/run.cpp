// wtsim run: the batch, every selected Table 4 case with every selected IMU variant.
#include <unistd.h>

#include <iostream>
#include <tuple>

#include "command.hpp"
#include "common.hpp"
#include "sim/batch.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  sim::BatchOptions batch;  ///< out_dir and jobs straight from the command line
  std::string cases, imus, shard;
  long long seed = -1;      ///< < 0: the config's run.seed
  std::string seeds = "1";  ///< checked with the first seed known (it may come from the config)
  std::string reference = "conventional";
  bool no_history = false, quiet = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Fly every selected Table 4 case with every selected IMU variant and write\n"
      "DIR/runs/<case>__<imu>.csv (<case>__<imu>__s<seed>.csv with --seeds > 1), DIR/summary.csv,\n"
      "DIR/comparison.csv (each IMU against --reference, when it is flown), DIR/config.resolved.yaml (the\n"
      "configuration as flown: includes, derived variants, overrides and --set resolved) and DIR/manifest.json.\n"
      "Exit code: 0 every run ok, 1 some run not ok (all files still written), 2 bad command line or config,\n"
      "or DIR in use by another wtsim (DIR/.wtsim.lock), 130/143 stopped by SIGINT/SIGTERM (no manifest).");
  add_config_options(cmd, o.config);
  cmd.add_option("--out", o.batch.out_dir, "output directory (default: results)");
  cmd.add_option("--cases", o.cases, "comma list of case ids, '*' and '?' globs (e.g. 19-*,20-0?); default all")
      ->check(non_empty_list());
  cmd.add_option("--imu", o.imus, "comma list of sensor variants, or all (default: the config's run.imus)")
      ->check(non_empty_list());
  cmd.add_option("--jobs", o.batch.jobs, "parallel runs (default 1); output is identical for any value")
      ->check(integer_in(1, 256));
  cmd.add_option("--seed", o.seed, "global seed (default: the config's run.seed); same seed, same bytes")
      ->check(integer_in(0));
  cmd.add_option("--seeds", o.seeds,
                 "N: fly every run with each of the global seeds S..S+N-1, S = --seed (default 1). A case's\n"
                 "runs of one seed share its turbulence whatever the IMU, so IMUs compare in pairs (comparison.csv)")
      ->type_name("INT >= 1");
  cmd.add_option("--reference", o.reference,
                 "IMU variant the others are compared with in DIR/comparison.csv: per case and metric the\n"
                 "mean paired difference over the seeds (in the metric's unit), its 95 % t interval and the\n"
                 "paired t-test's p-value (default conventional; not flown: no comparison.csv)");
  add_quiet_option(cmd, o.quiet);
  cmd.add_flag("--no-history", o.no_history, "write summary.csv and manifest.json only, no time histories (for timing)");
  cmd.add_option("--shard", o.shard,
                 "K/N: fly only shard K of N (runs i with i mod N = K-1 of the batch sorted by case, then\n"
                 "IMU), e.g. one per cluster job; join the N output directories with `wtsim merge`");
}

int run(const Options& o) {
  io::check_output_dir(o.batch.out_dir);
  const sim::InterruptHandler stop_on_signal;
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  sim::BatchOptions bo = o.batch;
  bo.case_patterns = split_list(o.cases);
  bo.imus = split_list(o.imus);
  bo.seed = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : sc->run.seed;
  bo.progress = sim::progress_style(o.quiet);
  bo.write_history = !o.no_history;
  bo.reference = o.reference;
  bo.summary_outputs = comparison_outputs("run");
  try {
    if (!o.shard.empty()) std::tie(bo.shard_index, bo.shard_count) = sim::parse_shard(o.shard);
    bo.seed_count = sim::parse_seed_count(o.seeds, bo.seed);
    if (!sc->imus.count(o.reference)) {
      std::string known;
      for (const auto& [k, v] : sc->imus) known += (known.empty() ? "" : ", ") + k;
      throw std::invalid_argument("--reference: unknown sensor variant \"" + o.reference + "\" (known: " + known + ")");
    }
    sim::select_runs(*sc, bo);
    sim::check_output_size(*sc, bo);
  } catch (const std::invalid_argument& e) {  // only here: the batch's own invalid_argument is exit 1
    return fail("run", e, kExitUsage);
  }
  const auto br = sim::run_batch(*sc, bo);
  if (!sc->sas_enabled)
    std::cerr << "wtsim run: sas.enabled is false: the SAS never engages; the surfaces stay at their initial "
                 "deflections and the cases' SAS times are ignored (each run's message says so)\n";
  std::cerr << "wtsim run: " << br.summary_line << "\n";
  for (const auto& r : br.runs)
    if (r.result.status != sim::RunStatus::ok)
      std::cerr << "  " << r.cs->id << " " << r.imu
                << (bo.seed_count > 1 ? " seed " + std::to_string(r.global_seed) : "") << ": " << to_string(r.result.status) << ": "
                << r.result.message << "\n";
  std::cout << bo.out_dir << "\n";
  return br.exit_code;
}

}  // namespace

Command run_command() { return make_command<Options>("run", add_options, run); }

}  // namespace wtsim::cli
