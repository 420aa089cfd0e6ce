// wtsim merge: the output directories of `wtsim run --shard K/N` joined into one.
#include <iostream>

#include "command.hpp"
#include "common.hpp"
#include "sim/interrupt.hpp"
#include "sim/analysis/montecarlo.hpp"
#include "sim/merge.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  std::vector<std::string> dirs;
  std::string out;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Join the output directories of `wtsim run --shard K/N` (every K of one N, same config, --seed,\n"
      "--seeds and --reference) into one: runs/* copied after checking each file's SHA-256 against its\n"
      "shard's manifest, summary.csv rebuilt in the batch's order (byte-identical to an unsharded run),\n"
      "comparison.csv computed from it (shards write none), manifest.json last. Every shard is checked\n"
      "before anything is written; the output is staged beside --out and moved into it at the end.\n"
      "Exit code: 0 merged and every run ok, 1 merged but some run not ok, 2 the directories do not\n"
      "make up one batch (a shard missing, twice, unfinished, from another config, seed, seeds or\n"
      "selection, a manifest malformed, a file changed), --out is a shard or in use; 130/143 stopped by\n"
      "SIGINT/SIGTERM (--out untouched).\n"
      "Shards of `wtsim montecarlo --shard K/N` (directories with montecarlo.json) merge the same way:\n"
      "samples.csv in sample order and the statistics from it, byte-identical to an unsharded run.");
  cmd.add_option("dirs", o.dirs, "the shard output directories")->required();
  cmd.add_option("--out", o.out, "the merged output directory")->required();
}

int run(const Options& o) {
  const sim::InterruptHandler stop_on_signal;
  if (!o.dirs.empty() && sim::is_montecarlo_dir(o.dirs.front())) {
    try {
      const std::uint64_t n = sim::merge_montecarlo(o.dirs, o.out);
      std::cerr << "wtsim merge: " << o.dirs.size() << " montecarlo shards, " << n << " samples; results in " << o.out << "/\n";
    } catch (const std::invalid_argument& e) {
      throw sim::MergeError(e.what());
    }
    std::cout << o.out << "\n";
    return 0;
  }
  const auto r = sim::merge_shards(o.dirs, o.out, comparison_outputs("merge"));
  std::cerr << "wtsim merge: " << r.summary_line << "\n";
  std::cout << o.out << "\n";
  return r.not_ok ? 1 : 0;
}

}  // namespace

/// Directories that do not make up one batch (sim::MergeError) are the user's mistake.
Command merge_command() { return make_command<Options, sim::MergeError>("merge", add_options, run); }

}  // namespace wtsim::cli
