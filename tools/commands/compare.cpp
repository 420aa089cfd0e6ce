// wtsim compare: two run directories' metrics, paired seed by seed, and overlays of their histories.
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/analysis/compare.hpp"
#include "sim/batch.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/io/text.hpp"
#include "sim/run_dir.hpp"

namespace wtsim::cli {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string a, b, out = "compare", cases, imus, columns;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Compare two `wtsim run` directories flown over the same cases with the same global seeds (two\n"
      "configurations, e.g. a --set or an overlay, or two builds). Every summary metric of every case x\n"
      "IMU both flew, paired seed by seed (the same seed met the same turbulence in both):\n"
      "  OUT/compare.csv  case, imu, metric, a_mean, b_mean, diff (B - A), diff_ci95_low, diff_ci95_high,\n"
      "                   seeds (the pairs: both runs ok with the metric present), p_value (paired t-test;\n"
      "                   interval and p-value empty with fewer than 2 pairs or no spread)\n"
      "  OUT/status_changes.csv  case, imu, seed, a_status, b_status: the runs whose status differs\n"
      "                   (also listed on stderr; 'absent' where a directory did not fly it)\n"
      "  OUT/figures/<case>__<imu>.png  with --cases: A (solid) and B (dashed) histories of the\n"
      "                   --columns, control OFF shaded (python3-matplotlib)\n"
      "A and B must be finished and unchanged (their manifests), with the same case set (exit 2\n"
      "otherwise); IMUs only one of them flew are named and skipped. OUT may not be A or B, lie inside\n"
      "one or contain one.\n"
      "Exit code: 0 done, 1 plotting failed, 2 bad directories or options, 130/143 stopped by a signal.");
  cmd.add_option("a", o.a, "the first run directory (A, the baseline)")->required();
  cmd.add_option("b", o.b, "the second run directory (B, the change)")->required();
  cmd.add_option("--out", o.out, "output directory (default: compare)");
  cmd.add_option("--cases", o.cases, "case ids ('*' and '?' globs) to draw overlays of (default: none)")
      ->check(non_empty_list());
  cmd.add_option("--imu", o.imus, "IMU variants to draw overlays of (default: every one both flew)")
      ->check(non_empty_list());
  cmd.add_option("--columns", o.columns,
                 "run CSV columns of the overlays (default: the case's test-axis rate true and measured, "
                 "and its surface)")
      ->check(non_empty_list());
}

/// The history file of a run (its first global seed) when the manifest lists one, else "".
std::string history_of(const sim::run_dir::Manifest& m, const std::string& dir, const std::string& case_id,
                       const std::string& imu) {
  const sim::run_dir::ManifestRun* best = nullptr;
  for (const auto& r : m.runs)
    if (r.case_id == case_id && r.imu == imu && !r.files.empty() && (!best || r.global_seed < best->global_seed))
      best = &r;
  return best ? dir + "/" + best->files.begin()->first : "";
}

/// The default overlay columns: the rate the case's input excites, true and measured, and its surface.
std::vector<std::string> default_columns(const std::string& surface) {
  if (surface == "aileron") return {"p_deg_s", "p_meas_deg_s", "da_deg"};
  if (surface == "rudder") return {"r_deg_s", "r_meas_deg_s", "dr_deg"};
  return {"q_deg_s", "q_meas_deg_s", "de_deg"};
}

/// case → surface, from summary.csv's `surface` column.
std::map<std::string, std::string> surfaces_of(const std::string& summary) {
  std::map<std::string, std::string> out;
  const auto recs = io::csv_records(summary);
  if (recs.empty()) return out;
  const auto& h = recs.front().fields;
  std::size_t c_case = h.size(), c_surf = h.size();
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (h[i] == "case") c_case = i;
    if (h[i] == "surface") c_surf = i;
  }
  if (c_case == h.size() || c_surf == h.size()) return out;
  for (std::size_t r = 1; r < recs.size(); ++r)
    if (recs[r].fields.size() == h.size()) out[recs[r].fields[c_case]] = recs[r].fields[c_surf];
  return out;
}

int run(const Options& o) {
  io::check_output_dir(o.out);
  // A run directory holds only what its manifest lists: compare writes beside A and B, never in them.
  io::check_output_apart({o.a, o.b}, o.out, "run directories A and B", "run directory");
  const sim::run_dir::Manifest ma = sim::run_dir::verify_finished(o.a);
  const sim::run_dir::Manifest mb = sim::run_dir::verify_finished(o.b);
  const std::string sa = sim::run_dir::read_bytes(sim::run_dir::summary_path(o.a));
  const std::string sb = sim::run_dir::read_bytes(sim::run_dir::summary_path(o.b));
  sim::CompareResult res;
  try {
    res = sim::compare_summaries(sim::parse_summary(sa, sim::run_dir::summary_path(o.a)),
                                 sim::parse_summary(sb, sim::run_dir::summary_path(o.b)));
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());  // a summary that is not one: the user's directory
  }
  const sim::InterruptHandler stop_on_signal;
  const io::DirectoryLock lock(o.out, "wtsim compare");
  for (const auto& n : res.only_a) std::cerr << "wtsim compare: " << io::quote(n) << " only in A: skipped\n";
  for (const auto& n : res.only_b) std::cerr << "wtsim compare: " << io::quote(n) << " only in B: skipped\n";

  std::string status;
  io::CsvWriter csv(status);
  csv.header({"case", "imu", "seed", "a_status", "b_status"});
  for (const auto& c : res.changes) {
    csv.cell(c.case_id).cell(c.imu).cell(static_cast<long>(c.seed)).cell(c.a).cell(c.b);
    csv.end_row();
    std::cerr << "wtsim compare: status changed: " << c.case_id << " " << c.imu << " seed " << c.seed << ": " << c.a
              << " -> " << c.b << "\n";
  }
  io::write_file_atomic(o.out + "/compare.csv", res.csv);
  io::write_file_atomic(o.out + "/status_changes.csv", status);

  int rc = 0;
  if (!o.cases.empty()) {
    const auto patterns = split_list(o.cases);
    const auto wanted = split_list(o.imus);
    const auto surfaces = surfaces_of(sa);
    std::vector<std::string> ids;
    for (const auto& [id, surface] : surfaces)
      for (const auto& p : patterns)
        if (sim::glob_match(p, id)) {
          ids.push_back(id);
          break;
        }
    for (const auto& p : patterns) {
      bool hit = false;
      for (const auto& id : ids) hit = hit || sim::glob_match(p, id);
      if (!hit) throw std::invalid_argument("--cases: " + io::quote(p) + " matches no case of A and B");
    }
    for (const auto& w : wanted)
      if (std::find(res.imus.begin(), res.imus.end(), w) == res.imus.end())
        throw std::invalid_argument("--imu: expected a variant both A and B flew, found " + io::quote(w));
    io::ensure_directory(o.out + "/figures");
    const std::vector<std::string> cols_given = split_list(o.columns);
    int drawn = 0;
    for (const auto& id : ids)
      for (const auto& imu : res.imus) {
        if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), imu) == wanted.end()) continue;
        sim::throw_if_interrupted("compare.csv written, figures unfinished");
        const std::string fa = history_of(ma, o.a, id, imu), fb = history_of(mb, o.b, id, imu);
        if (fa.empty() || fb.empty()) {
          std::cerr << "wtsim compare: no history of " << id << " " << imu << " in " << (fa.empty() ? "A" : "B")
                    << " (flown with --no-history?): no figure\n";
          continue;
        }
        std::vector<std::string> args = {o.out + "/figures/" + sim::run_dir::run_key(id, imu) + ".png",
                                         id + ", " + imu + ": A " + o.a + " (solid), B " + o.b + " (dashed)",
                                         "A", fa, "B", fb};
        const auto cols = cols_given.empty() ? default_columns(surfaces.at(id)) : cols_given;
        args.insert(args.end(), cols.begin(), cols.end());
        std::vector<std::string> argv = {"overlay"};
        argv.insert(argv.end(), args.begin(), args.end());
        const int prc = run_plot("history.py", argv);
        if (prc == 2) throw std::invalid_argument("--columns: a column the run files do not have (see above)");
        if (prc != 0) rc = plotting_failed("compare");
        else ++drawn;
      }
    std::cerr << "wtsim compare: " << drawn << " figures in " << o.out << "/figures/\n";
  }
  std::cerr << "wtsim compare: " << res.imus.size() << " IMU variants x " << res.metrics << " metrics compared, "
            << res.changes.size() << " status changes; results in " << o.out << "/\n";
  std::cout << o.out << "\n";
  return rc;
}

}  // namespace

/// Directories that answer no paired question, or options naming nothing (std::invalid_argument),
/// are the user's mistake.
Command compare_command() { return make_command<Options, std::invalid_argument>("compare", add_options, run); }

}  // namespace wtsim::cli
