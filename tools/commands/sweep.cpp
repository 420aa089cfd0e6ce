// wtsim sweep: the memo's remedy as a trade study over word length and update period.
#include <charconv>
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/text.hpp"
#include "sim/analysis/sweep.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  std::string case_id, base, bits, update_ms, out = "sweep";
  int seeds = 0;  ///< 0: the config's sweep.seeds
  int jobs = 1;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Trade study of the memo's remedy (sec. 3.3 (2)): the base variant's gyro output rebuilt for\n"
      "each word length (bits) and update period, the case flown with seeds 1..N, and\n"
      "DIR/sweep.csv (bits, update_ms, seeds, osc_index_deg_s_mean, osc_index_deg_s_std, ...) and a\n"
      "heat map DIR/sweep_osc_index.png written. Each cell is paired by seed against the 14-bit / 1 ms\n"
      "reference (flown too) and marked equivalent when the 95 % interval of its difference lies within\n"
      "+-15 % of the reference's mean; the smallest equivalent word length per period and the longest\n"
      "equivalent period per word length are printed. Defaults from the config's sweep: section.");
  add_config_options(cmd, o.config);
  cmd.add_option("--case", o.case_id, "case id (default: sweep.case)");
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

int run(const Options& o) {
  io::check_output_dir(o.out);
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
                          bits, update_s, o.seeds ? o.seeds : sc->sweep.seeds, o.jobs);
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
