// wtsim run: the batch, every selected Table 4 case with every selected IMU variant.
#include <unistd.h>

#include <iostream>
#include <tuple>

#include "command.hpp"
#include "common.hpp"
#include "sim/batch.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  sim::BatchOptions batch;  ///< out_dir and jobs straight from the command line
  std::string cases, imus, shard;
  long long seed = -1;      ///< < 0: the config's run.seed
  bool no_history = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Fly every selected Table 4 case with every selected IMU variant and write\n"
      "DIR/runs/<case>__<imu>.csv, DIR/summary.csv and DIR/manifest.json.\n"
      "Exit code: 0 every run ok, 1 some run not ok (all files still written), 2 bad command line or config.");
  add_config_options(cmd, o.config);
  cmd.add_option("--out", o.batch.out_dir, "output directory (default: results)");
  cmd.add_option("--cases", o.cases, "comma list of case ids, '*' and '?' globs (e.g. 19-*,20-0?); default all");
  cmd.add_option("--imu", o.imus, "comma list of sensor variants, or all (default: the config's run.imus)");
  cmd.add_option("--jobs", o.batch.jobs, "parallel runs (default 1); output is identical for any value")
      ->check(integer_in(1, 256));
  cmd.add_option("--seed", o.seed, "global seed (default: the config's run.seed); same seed, same bytes")
      ->check(integer_in(0));
  cmd.add_flag("--no-history", o.no_history, "write summary.csv and manifest.json only, no time histories (for timing)");
  cmd.add_option("--shard", o.shard,
                 "K/N: fly only shard K of N (runs i with i mod N = K-1 of the batch sorted by case, then\n"
                 "IMU), e.g. one per cluster job; join the N output directories with `wtsim merge`");
}

int run(const Options& o) {
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  sim::BatchOptions bo = o.batch;
  bo.case_patterns = split_list(o.cases);
  bo.imus = split_list(o.imus);
  bo.seed = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : sc->run.seed;
  bo.progress = isatty(STDERR_FILENO);
  bo.write_history = !o.no_history;
  try {
    if (!o.shard.empty()) std::tie(bo.shard_index, bo.shard_count) = sim::parse_shard(o.shard);
    sim::select_runs(*sc, bo);
  } catch (const std::invalid_argument& e) {  // only here: the batch's own invalid_argument is exit 1
    return fail("run", e, kExitUsage);
  }
  const auto br = sim::run_batch(*sc, bo);
  std::cerr << "wtsim run: " << br.summary_line << "\n";
  for (const auto& r : br.runs)
    if (r.result.status != sim::RunStatus::ok)
      std::cerr << "  " << r.cs->id << " " << r.imu << ": " << to_string(r.result.status) << ": "
                << r.result.message << "\n";
  std::cout << bo.out_dir << "\n";
  return br.exit_code;
}

}  // namespace

Command run_command() { return make_command<Options>("run", add_options, run); }

}  // namespace wtsim::cli
