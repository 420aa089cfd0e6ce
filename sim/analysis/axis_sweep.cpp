#include "sim/analysis/axis_sweep.hpp"

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>

#include "sim/analysis/paired.hpp"
#include "sim/analysis/summary_table.hpp"
#include "sim/batch.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/io/text.hpp"
#include "sim/run_dir.hpp"

namespace wtsim::sim {

namespace {

namespace fs = std::filesystem;

void cell(io::CsvWriter& csv, const std::optional<double>& v) {
  if (v) csv.cell(*v);
  else csv.cell(std::string_view(""));
}

/// The grid's points: for each, one value index per axis; the first axis slowest.
std::vector<std::vector<std::size_t>> grid(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<std::size_t>> out(1);
  for (const auto& a : axes) {
    std::vector<std::vector<std::size_t>> next;
    for (const auto& p : out)
      for (std::size_t v = 0; v < a.values.size(); ++v) {
        next.push_back(p);
        next.back().push_back(v);
      }
    out = std::move(next);
  }
  return out;
}

}  // namespace

SweepAxis parse_axis(const std::string& text) {
  const auto bad = [&](const std::string& what) {
    return std::invalid_argument("--axis " + io::quote(text) + ": expected KEY=V1,V2,... (a key path as --set takes, "
                                 "then one or more values), found " + what);
  };
  if (!io::valid_utf8(text)) throw bad("text that is not UTF-8");
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  SweepAxis a;
  a.key = std::string(io::trim_blanks(std::string_view(text).substr(0, eq)));
  if (a.key.empty()) throw bad("an empty key");
  const std::string rest = text.substr(eq + 1);
  int depth = 0;
  std::string cur;
  auto push = [&] {
    const std::string v(io::trim_blanks(cur));
    if (v.empty()) throw bad("an empty value");
    for (const auto& w : a.values)
      if (w == v) throw bad("the value " + io::quote(v) + " twice");
    a.values.push_back(v);
    cur.clear();
  };
  for (const char c : rest) {
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) push();
    else cur += c;
  }
  if (io::trim_blanks(rest).empty()) throw bad("no values");
  push();
  return a;
}

AxisSweepResult run_axis_sweep(const AxisSweepOptions& o,
                               const std::function<Scenario(const std::vector<std::string>& sets)>& load) {
  if (o.axes.empty()) throw std::invalid_argument("--axis: expected at least one axis");
  std::set<std::string> keys;
  std::size_t n_points = 1;
  for (const auto& a : o.axes) {
    if (!keys.insert(a.key).second) throw std::invalid_argument("--axis: the key " + io::quote(a.key) + " twice");
    n_points *= a.values.size();
    if (n_points > kMaxSweepPoints)
      throw std::invalid_argument("--axis: expected a grid of at most " + std::to_string(kMaxSweepPoints) +
                                  " points, found more");
  }
  const auto points = grid(o.axes);
  // Every point loaded and checked before anything is flown or removed.
  std::vector<Scenario> scenarios;
  std::vector<std::vector<std::string>> point_sets;
  BatchOptions bo;
  bo.case_patterns = o.case_patterns;
  bo.imus = o.imus;
  bo.jobs = o.jobs;
  bo.seed = o.seed;
  bo.seed_count = o.seeds;
  bo.write_history = o.history;
  std::size_t total_runs = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    std::vector<std::string> sets = o.sets;
    for (std::size_t i = 0; i < o.axes.size(); ++i) sets.push_back(o.axes[i].key + "=" + o.axes[i].values[points[k][i]]);
    scenarios.push_back(load(sets));
    point_sets.push_back(sets);
    bo.out_dir = o.out_dir + "/points/p" + std::to_string(k);
    total_runs += select_runs(scenarios.back(), bo).size() * o.seeds;
    check_output_size(scenarios.back(), bo);
  }
  // An earlier sweep's points would pass for this one's.
  std::error_code ec;
  fs::remove_all(o.out_dir + "/points", ec);
  if (ec) throw std::runtime_error(o.out_dir + "/points: cannot remove the previous sweep's points: " + ec.message());
  io::ensure_directory(o.out_dir + "/points");

  AxisSweepResult res;
  res.points = points.size();
  // One count over the whole grid: points of a few runs each would never show a bar of their own.
  Progress progress(o.progress, "wtsim sweep", total_runs, "runs");
  bo.progress_to = &progress;
  std::vector<SummaryTable> tables;
  for (std::size_t k = 0; k < points.size(); ++k) {
    throw_if_interrupted("the sweep stopped before point " + std::to_string(k) + "; no sweep.csv written");
    bo.out_dir = o.out_dir + "/points/p" + std::to_string(k);
    const BatchResult br = run_batch(scenarios[k], bo);
    res.runs += br.runs.size();
    for (const auto& r : br.runs) res.not_ok += r.result.status != RunStatus::ok;
    tables.push_back(parse_summary(run_dir::read_bytes(run_dir::summary_path(bo.out_dir)),
                                   run_dir::summary_path(bo.out_dir)));
  }
  progress.finish();
  throw_if_interrupted("every point flown, no sweep.csv written");

  // sweep.csv: per point × case × IMU, each metric's mean and its interval over the seeds.
  const std::vector<std::string>& metrics = tables.front().metrics;
  std::string out, paired;
  io::CsvWriter csv(out), pcsv(paired);
  std::vector<std::string> head = {"point"};
  for (const auto& a : o.axes) head.push_back(a.key);
  std::vector<std::string> phead = head;
  for (const char* c : {"case", "imu", "runs", "runs_ok"}) head.push_back(c);
  for (const auto& m : metrics)
    for (const char* s : {"_mean", "_ci95_low", "_ci95_high"}) head.push_back(m + s);
  csv.header(head);
  for (const char* c : {"case", "imu", "metric", "diff", "diff_ci95_low", "diff_ci95_high", "seeds", "p_value"})
    phead.push_back(c);
  pcsv.header(phead);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const SummaryTable& t = tables[k];
    if (t.metrics != metrics) throw std::runtime_error("sweep: point " + std::to_string(k) + "'s summary has other columns");
    for (const auto& [id, imus] : t.runs)
      for (const auto& [imu, runs] : imus) {
        auto lead = [&](io::CsvWriter& w) {
          w.cell(static_cast<long>(k));
          for (std::size_t i = 0; i < o.axes.size(); ++i) w.cell(std::string_view(o.axes[i].values[points[k][i]]));
          w.cell(id).cell(imu);
        };
        lead(csv);
        long ok = 0;
        for (const auto& [s, r] : runs) ok += r.status == "ok";
        csv.cell(static_cast<long>(runs.size())).cell(ok);
        // Point 0's runs of this case and IMU, for the paired differences.
        const std::map<std::uint64_t, SummaryTable::Run>* base = nullptr;
        if (const auto c0 = tables[0].runs.find(id); c0 != tables[0].runs.end())
          if (const auto i0 = c0->second.find(imu); i0 != c0->second.end()) base = &i0->second;
        for (std::size_t m = 0; m < metrics.size(); ++m) {
          std::vector<double> v, zero, a, b;
          for (const auto& [s, r] : runs)
            if (r.values[m]) {
              v.push_back(*r.values[m]);
              zero.push_back(0.0);
              if (base)
                if (const auto q = base->find(s); q != base->end() && q->second.values[m]) {
                  a.push_back(*r.values[m]);
                  b.push_back(*q->second.values[m]);
                }
            }
          // The interval of a mean is the paired test's against zero.
          const PairedTest mt = paired_t_test(v, zero);
          cell(csv, mt.n ? std::optional(mt.mean_a) : std::nullopt);
          cell(csv, mt.ci_low);
          cell(csv, mt.ci_high);
          const PairedTest d = paired_t_test(a, b);
          lead(pcsv);
          pcsv.cell(metrics[m]);
          cell(pcsv, d.n ? std::optional(d.mean_diff) : std::nullopt);
          cell(pcsv, d.ci_low);
          cell(pcsv, d.ci_high);
          pcsv.cell(static_cast<long>(d.n));
          cell(pcsv, d.p_value);
          pcsv.end_row();
        }
        csv.end_row();
      }
  }
  nlohmann::json j;
  j["sets"] = o.sets;
  j["axes"] = nlohmann::json::array();
  for (const auto& a : o.axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
  j["seed"] = o.seed;
  j["seeds"] = o.seeds;
  j["points"] = nlohmann::json::array();
  for (std::size_t k = 0; k < points.size(); ++k)
    j["points"].push_back({{"dir", "points/p" + std::to_string(k)}, {"sets", point_sets[k]}});
  j["files"]["sweep.csv"] = io::write_file_atomic(o.out_dir + "/sweep.csv", out);
  j["files"]["sweep_paired.csv"] = io::write_file_atomic(o.out_dir + "/sweep_paired.csv", paired);
  io::write_file_atomic(o.out_dir + "/sweep.json", j.dump(2) + "\n");
  return res;
}

}  // namespace wtsim::sim
