// wtsim sweep: the memo's remedy as a trade study over word length and update period.
#include <charconv>
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/text.hpp"
#include "sim/analysis/axis_sweep.hpp"
#include "sim/analysis/sweep.hpp"
#include "sim/config/load.hpp"
#include "sim/config/yaml_reader.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  std::string case_id, base, bits, update_ms, out = "sweep";
  int seeds = 0;  ///< 0: the config's sweep.seeds (the memo's study) or 1 (--axis)
  int jobs = 1;
  // --axis: a study over any configuration value
  std::vector<std::string> axes;
  std::string imus, metric = "osc_index_deg_s";
  long long seed = -1;  ///< -1: the config's run.seed
  bool history = false, quiet = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Two studies.\n"
      "With --axis KEY=V1,V2,... (repeatable; any key path --set takes): every combination of the\n"
      "axes' values (first axis slowest), each point the config with KEY=value after the --sets (so it\n"
      "flies byte-identically to `wtsim run --set KEY=value`), flown over --case x --imu with the same\n"
      "global seeds at every point (paired). DIR/points/p<k>/ is point k's run directory; DIR/sweep.csv\n"
      "has point, one column per axis (named by its key path), case, imu, runs, runs_ok and per summary\n"
      "metric <metric>_mean, _ci95_low, _ci95_high (Student t over the seeds); DIR/sweep_paired.csv\n"
      "each point minus point 0 seed by seed with its interval; DIR/sweep.json the grid; a line plot\n"
      "(one axis) or heat map (two) of --metric in DIR/sweep_<metric>.png.\n"
      "Without --axis, the memo's remedy (sec. 3.3 (2)) as a preset: the base variant's gyro output\n"
      "rebuilt for each word length (bits) and update period, the case flown with seeds 1..N, and\n"
      "DIR/sweep.csv (bits, update_ms, seeds, osc_index_deg_s_mean, osc_index_deg_s_std, ...) and a\n"
      "heat map DIR/sweep_osc_index.png written. Each cell is paired by seed against the 14-bit / 1 ms\n"
      "reference (flown too) and marked equivalent when the 95 % interval of its difference lies within\n"
      "+-15 % of the reference's mean; the smallest equivalent word length per period and the longest\n"
      "equivalent period per word length are printed. Defaults from the config's sweep: section.\n"
      "Exit code: 0 done, 1 some run not ok or plotting failed, 2 bad options or config, 130/143 a signal.");
  add_config_options(cmd, o.config);
  cmd.add_option("--axis", o.axes, "KEY=V1,V2,...: a sweep axis over any config key path (repeatable)")
      ->take_all();
  cmd.add_option("--case", o.case_id,
                 "case id (default: sweep.case); with --axis, comma list with '*' and '?' globs (default: every case)")
      ->check(non_empty_list());
  cmd.add_option("--imu", o.imus, "with --axis: comma list of sensor variants (default: run.imus)")
      ->check(non_empty_list());
  cmd.add_option("--seed", o.seed, "with --axis: the first global seed (default: run.seed)")->check(integer_in(0));
  cmd.add_option("--metric", o.metric, "with --axis: the summary metric plotted (default osc_index_deg_s)");
  cmd.add_flag("--history", o.history, "with --axis: keep every point's time histories (points/p<k>/runs/)");
  add_quiet_option(cmd, o.quiet);
  cmd.add_option("--base", o.base, "base sensor variant (default: sweep.base)");
  cmd.add_option("--bits", o.bits, "comma list of word lengths (default: sweep.bits)")
      ->check(non_empty_list());
  cmd.add_option("--update-ms", o.update_ms, "comma list of update periods [ms] (default: sweep.update_ms)")
      ->check(non_empty_list());
  cmd.add_option("--seeds", o.seeds, "seeds per combination (default: sweep.seeds)")->check(integer_in(1, 1000));
  cmd.add_option("--jobs", o.jobs, "parallel runs (default 1)")->check(integer_in(1, 256));
  cmd.add_option("--out", o.out, "output directory (default: sweep)");
}

/// --bits and --update-ms over the config's lists; throws the whole message, naming the option,
/// the offending item and what an item must be.
void parse_grid(const Options& o, const sim::Scenario& sc, std::vector<int>& bits, std::vector<double>& update_s) {
  const auto bad = [](const char* option, const std::string& item, const std::string& list, const char* expected) {
    return std::invalid_argument(std::string(option) + ": expected " + expected + ", found " + io::quote(item) +
                                 (item == list ? "" : " in " + io::quote(list)));
  };
  if (!o.bits.empty()) {
    bits.clear();
    for (const auto& t : split_list(o.bits)) {
      int b = 0;
      const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), b);
      if (ec != std::errc() || end != t.data() + t.size() || b < 2 || b > 24)
        throw bad("--bits", t, o.bits, "word lengths, whole numbers of bits in [2, 24]");
      bits.push_back(b);
    }
  }
  if (!o.update_ms.empty()) {
    update_s.clear();
    for (const auto& t : split_list(o.update_ms)) {
      const auto u = io::parse_number(t, true);
      Tick tk;
      if (!u || !(*u > 0) || *u > 1000 || !sc.clock.to_ticks(*u / 1000, tk))
        throw bad("--update-ms", t, o.update_ms, "update periods in ms, finite, in (0, 1000] and whole ticks of clock.tick_s");
      update_s.push_back(*u / 1000);
    }
  }
}

int run_axes(const Options& o) {
  if (!o.base.empty() || !o.bits.empty() || !o.update_ms.empty())
    throw std::invalid_argument("--axis: --base, --bits and --update-ms belong to the memo's study (without --axis); "
                                "sweep a variant's values with --axis imus.<name>.<key>=...");
  sim::AxisSweepOptions ao;
  for (const auto& a : o.axes) ao.axes.push_back(sim::parse_axis(a));
  const auto sc = load_config(o.config);  // the base configuration: errors before any point
  if (!sc) return kExitUsage;
  if (!o.metric.empty() && o.metric.find_first_of("/\\") != std::string::npos)
    throw std::invalid_argument("--metric: expected a summary.csv column name, found " + io::quote(o.metric));
  ao.sets = o.config.sets;
  ao.case_patterns = split_list(o.case_id);
  ao.imus = split_list(o.imus);
  ao.seed = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : sc->run.seed;
  ao.seeds = static_cast<std::uint64_t>(o.seeds ? o.seeds : 1);
  ao.jobs = o.jobs;
  ao.out_dir = o.out;
  ao.history = o.history;
  ao.progress = sim::progress_style(o.quiet);
  const std::string path = o.config.path.empty() ? default_config() : o.config.path;
  const io::DirectoryLock lock(o.out, "wtsim sweep");
  sim::AxisSweepResult r;
  try {
    r = sim::run_axis_sweep(ao, [&](const std::vector<std::string>& sets) { return sim::load_scenario(path, sets); });
  } catch (const yamlcfg::ConfigError& e) {
    std::cerr << "wtsim: config error: " << e.what() << "\n";
    return kExitUsage;
  }
  std::vector<std::string> args = {o.out + "/sweep.csv", o.out + "/sweep_" + o.metric + ".png", o.metric};
  for (const auto& a : ao.axes) args.push_back(a.key);
  int rc = r.not_ok ? 1 : 0;
  if (ao.axes.size() <= 2 && run_plot("sweep_axes.py", args) != 0) rc = plotting_failed("sweep");
  std::cerr << "wtsim sweep: " << r.points << " points, " << r.runs << " runs" << (r.not_ok ? ", " + std::to_string(r.not_ok) + " not ok" : "")
            << "; results in " << o.out << "/\n";
  std::cout << o.out << "\n";
  return rc;
}

int run(const Options& o) {
  io::check_output_dir(o.out);
  if (!o.axes.empty()) return run_axes(o);
  const sim::InterruptHandler stop_on_signal;
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  std::vector<int> bits = sc->sweep.bits;
  std::vector<double> update_s = sc->sweep.update_s;
  try {
    parse_grid(o, *sc, bits, update_s);
  } catch (const std::exception& e) {
    std::cerr << "wtsim sweep: " << e.what() << "\n";
    return kExitUsage;
  }
  const io::DirectoryLock lock(o.out, "wtsim sweep");  // before the sweep: a second writer waits for nothing
  std::vector<sim::SweepRow> rows;
  try {
    rows = sim::run_sweep(*sc, o.case_id.empty() ? sc->sweep.case_id : o.case_id, o.base.empty() ? sc->sweep.base : o.base,
                          bits, update_s, o.seeds ? o.seeds : sc->sweep.seeds, o.jobs,
                          sim::progress_style(o.quiet));
  } catch (const sim::Interrupted& e) {
    throw sim::Interrupted(e.signal(), "nothing written into " + o.out);
  }
  sim::throw_if_interrupted("nothing written");
  io::write_file_atomic(o.out + "/sweep.csv", sim::sweep_csv(rows));
  const std::string title = "osc_index, " + (o.case_id.empty() ? sc->sweep.case_id : o.case_id) + ", base " +
                            (o.base.empty() ? sc->sweep.base : o.base) + ", " +
                            std::to_string(o.seeds ? o.seeds : sc->sweep.seeds) + " seeds";
  if (run_plot("sweep_map.py", {o.out + "/sweep.csv", o.out + "/sweep_osc_index.png", title}) != 0) return plotting_failed("sweep");
  std::cerr << sim::sweep_summary(rows);
  std::cerr << "wtsim sweep: " << rows.size() << " combinations; results in " << o.out << "/\n";
  std::cout << o.out << "\n";
  return 0;
}

}  // namespace

/// A case, base variant or grid the config cannot sweep (std::invalid_argument) is the user's mistake.
Command sweep_command() { return make_command<Options, std::invalid_argument>("sweep", add_options, run); }

}  // namespace wtsim::cli
