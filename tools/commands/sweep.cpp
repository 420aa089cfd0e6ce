// wtsim sweep: the memo's remedy as a trade study over word length and update period.
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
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
  cmd.add_option("--bits", o.bits, "comma list of word lengths (default: sweep.bits)");
  cmd.add_option("--update-ms", o.update_ms, "comma list of update periods [ms] (default: sweep.update_ms)");
  cmd.add_option("--seeds", o.seeds, "seeds per combination (default: sweep.seeds)")->check(CLI::Range(1, 1000));
  cmd.add_option("--jobs", o.jobs, "parallel runs (default 1)")->check(integer_in(1, 256));
  cmd.add_option("--out", o.out, "output directory (default: sweep)");
}

/// --bits and --update-ms over the config's lists; throws with the offending item.
void parse_grid(const Options& o, const sim::Scenario& sc, std::vector<int>& bits, std::vector<double>& update_s) {
  if (!o.bits.empty()) {
    bits.clear();
    for (const auto& t : split_list(o.bits)) {
      std::size_t p;
      const int b = std::stoi(t, &p);
      if (p != t.size() || b < 2 || b > 24) throw std::invalid_argument(t);
      bits.push_back(b);
    }
  }
  if (!o.update_ms.empty()) {
    update_s.clear();
    for (const auto& t : split_list(o.update_ms)) {
      std::size_t p;
      const double u = std::stod(t, &p);
      Tick tk;
      if (p != t.size() || !(u > 0) || !sc.clock.to_ticks(u / 1000, tk)) throw std::invalid_argument(t);
      update_s.push_back(u / 1000);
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
    std::cerr << "wtsim sweep: --bits/--update-ms: bad value \"" << e.what() << "\" (bits 2..24; periods in ms, whole ticks)\n";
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
