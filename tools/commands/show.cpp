// wtsim show: a run directory's summary as a table a person reads.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/text.hpp"
#include "sim/run_dir.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  std::string dir, columns;
};

/// The default columns: what the memo's comparison looks at first (README "Metrics").
const char* const kDefault = "peak_transient_deg_s,osc_index_deg_s,q_settled_rms_deg_s,p_settled_rms_deg_s,"
                             "r_settled_rms_deg_s,max_offset_m,max_attitude_deg,guard_reengaged";

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Print a `wtsim run` directory's summary.csv as an aligned table: one line per run (case, IMU, seed\n"
      "when the batch flew several, status) and the chosen metrics with their units in the header, then a\n"
      "tally of the statuses. DIR must be finished (its manifest.json) and unchanged since.\n"
      "Default columns: peak_transient_deg_s, osc_index_deg_s, the settled rate RMS of p q r, max_offset_m,\n"
      "max_attitude_deg, guard_reengaged. Exit code: 0, or 2 for a bad directory or column.");
  add_run_dir_option(cmd, o.dir);
  cmd.add_option("--columns", o.columns,
                 "comma list of summary.csv columns to show after case, imu, seed and status (default above)")
      ->check(non_empty_list());
}

/// "q_settled_rms_deg_s" -> {"q_settled_rms", "deg/s"}.
std::pair<std::string, std::string> split_unit(const std::string& name) {
  static const std::pair<const char*, const char*> kUnits[] = {
      {"_deg_s", "deg/s"}, {"_deg", "deg"}, {"_mps", "m/s"}, {"_m", "m"}, {"_s", "s"}, {"_g", "g"}, {"_N", "N"}};
  for (const auto& [suffix, unit] : kUnits) {
    const std::string s = suffix;
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0)
      return {name.substr(0, name.size() - s.size()), unit};
  }
  return {name, "-"};
}

/// A number cell shortened to 4 significant digits; text as it is.
std::string shown(const std::string& cell) {
  const auto v = io::parse_number(cell, true);
  if (!v) return cell;
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", *v);
  return b;
}

int run(const Options& o) {
  sim::run_dir::verify_finished(o.dir);
  const std::string text = sim::run_dir::read_bytes(sim::run_dir::summary_path(o.dir));
  std::vector<io::CsvRecord> recs;
  try {
    recs = io::csv_records(text);
  } catch (const io::CsvError& e) {
    throw std::invalid_argument(sim::run_dir::summary_path(o.dir) + ":" + e.what());
  }
  if (recs.empty()) throw std::invalid_argument(sim::run_dir::summary_path(o.dir) + ": empty");
  const auto& h = recs.front().fields;
  auto col = [&](const std::string& n) -> std::size_t {
    const auto it = std::find(h.begin(), h.end(), n);
    return it == h.end() ? h.size() : static_cast<std::size_t>(it - h.begin());
  };
  std::vector<std::string> metrics;
  // The run's identity leads every line already: named again in --columns, it is not repeated.
  for (auto& m : split_list(o.columns.empty() ? kDefault : o.columns))
    if (m != "case" && m != "imu" && m != "seed" && m != "status") metrics.push_back(std::move(m));
  for (const auto& m : metrics)
    if (col(m) == h.size())
      throw std::invalid_argument("--columns: expected a summary.csv column, found " + io::quote(m) +
                                  " (the summary has: " + [&] {
                                    std::string s;
                                    for (std::size_t i = 0; i < h.size(); ++i) s += (i ? ", " : "") + h[i];
                                    return s;
                                  }() + ")");
  // Several global seeds: the seed column is shown.
  std::map<std::string, int> seeds;
  const std::size_t c_seed = col("seed");
  for (std::size_t r = 1; r < recs.size(); ++r)
    if (c_seed < h.size() && recs[r].fields.size() == h.size()) ++seeds[recs[r].fields[c_seed]];
  std::vector<std::string> ids = {"case", "imu"};
  if (seeds.size() > 1) ids.push_back("seed");
  ids.push_back("status");
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> top, units;
  for (const auto& n : ids) {
    top.push_back(n);
    units.push_back("");
  }
  for (const auto& m : metrics) {
    const auto [name, unit] = split_unit(m);
    top.push_back(name);
    units.push_back("[" + unit + "]");
  }
  table.push_back(top);
  table.push_back(units);
  std::map<std::string, int> tally;
  for (std::size_t r = 1; r < recs.size(); ++r) {
    const auto& f = recs[r].fields;
    if (f.size() != h.size()) continue;
    std::vector<std::string> line;
    for (const auto& n : ids) line.push_back(f[col(n)]);
    for (const auto& m : metrics) line.push_back(shown(f[col(m)]));
    ++tally[f[col("status")]];
    table.push_back(line);
  }
  std::vector<std::size_t> width(top.size(), 0);
  for (const auto& line : table)
    for (std::size_t i = 0; i < line.size(); ++i) width[i] = std::max(width[i], line[i].size());
  std::string out;
  for (const auto& line : table) {
    for (std::size_t i = 0; i < line.size(); ++i) {
      const bool left = i < ids.size();  // names left, numbers right
      const std::string pad(width[i] - line[i].size(), ' ');
      out += (i ? "  " : "") + (left ? line[i] + pad : pad + line[i]);
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    out += "\n";
  }
  std::string t;
  for (const auto& [status, n] : tally) t += (t.empty() ? "" : ", ") + std::to_string(n) + " " + status;
  out += std::to_string(table.size() - 2) + " runs: " + (t.empty() ? "none" : t) + "\n";
  std::cout << out;
  return 0;
}

}  // namespace

Command show_command() { return make_command<Options, std::invalid_argument>("show", add_options, run); }

}  // namespace wtsim::cli
