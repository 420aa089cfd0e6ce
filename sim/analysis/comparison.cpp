#include "sim/analysis/comparison.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include "sim/analysis/paired.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/run_dir.hpp"

namespace wtsim::sim {

namespace {

/// summary.csv columns that say which run it is or what it was given, not what it measured.
const std::set<std::string_view> kNotMetrics = {"case", "imu", "seed", "surface", "input", "amplitude_deg",
                                                "pulse_width_s", "wind_mps", "wind_end_mps", "status",
                                                "sim_s", "message"};

struct Metric { std::string name; std::size_t column; };

/// One run's metric values (by metric index), nothing where absent or the run not ok.
using Values = std::vector<std::optional<double>>;
/// case → imu → global seed → values. Sorted maps: the table's row order and a fixed sum order.
using Table = std::map<std::string, std::map<std::string, std::map<std::uint64_t, Values>>>;

std::size_t column_of(const std::vector<std::string>& header, const char* name) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw std::runtime_error(std::string("summary.csv: no \"") + name + "\" column");
  return static_cast<std::size_t>(it - header.begin());
}

std::uint64_t seed_of(const std::string& text) {
  std::uint64_t v = 0;
  std::from_chars(text.data(), text.data() + text.size(), v);  // no seed column (one seed): 0
  return v;
}

Table read_table(const std::vector<io::CsvRecord>& recs, std::vector<Metric>& metrics) {
  const std::vector<std::string>& h = recs.front().fields;
  const std::size_t c_case = column_of(h, "case"), c_imu = column_of(h, "imu"), c_status = column_of(h, "status");
  const auto seed_it = std::find(h.begin(), h.end(), "seed");
  for (std::size_t i = 0; i < h.size(); ++i)
    if (!kNotMetrics.count(h[i])) metrics.push_back({h[i], i});
  Table t;
  for (std::size_t r = 1; r < recs.size(); ++r) {
    const auto& f = recs[r].fields;
    if (f.size() != h.size()) continue;  // a blank or broken line is no run
    const std::uint64_t seed = seed_it == h.end() ? 0 : seed_of(f[static_cast<std::size_t>(seed_it - h.begin())]);
    Values v(metrics.size());
    if (f[c_status] == "ok")
      for (std::size_t m = 0; m < metrics.size(); ++m) {
        v[m] = io::parse_number(f[metrics[m].column], true);
        if (v[m] && metrics[m].name == "reengage_s" && *v[m] < 0) v[m].reset();  // −1: never switched
      }
    t[f[c_case]][f[c_imu]][seed] = std::move(v);
  }
  return t;
}

/// A number, or an empty cell.
void cell(io::CsvWriter& csv, const std::optional<double>& v) {
  if (v) csv.cell(*v);
  else csv.cell(std::string_view(""));
}

}  // namespace

std::optional<std::string> comparison_csv(std::string_view summary, const std::string& reference) {
  std::vector<io::CsvRecord> recs;
  try {
    recs = io::csv_records(summary);
  } catch (const io::CsvError& e) {
    throw std::runtime_error(std::string("summary.csv:") + e.what());
  }
  if (recs.empty()) throw std::runtime_error("summary.csv: empty");
  std::vector<Metric> metrics;
  const Table table = read_table(recs, metrics);
  bool flown = false;
  for (const auto& [id, imus] : table) flown = flown || imus.count(reference);
  if (!flown) return std::nullopt;

  std::string out;
  io::CsvWriter csv(out);
  csv.header({"case", "metric", "imu", "reference", "seeds", "mean", "reference_mean", "diff", "diff_ci95_low",
              "diff_ci95_high", "p_value"});
  for (const auto& [id, imus] : table) {
    const auto ref = imus.find(reference);
    for (std::size_t m = 0; m < metrics.size(); ++m)
      for (const auto& [imu, seeds] : imus) {
        if (imu == reference) continue;
        std::vector<double> a, b;
        if (ref != imus.end())
          for (const auto& [seed, v] : seeds) {
            const auto rv = ref->second.find(seed);
            if (rv == ref->second.end() || !v[m] || !rv->second[m]) continue;
            a.push_back(*v[m]);
            b.push_back(*rv->second[m]);
          }
        const PairedTest p = paired_t_test(a, b);
        const bool any = p.n > 0;
        csv.cell(id).cell(metrics[m].name).cell(imu).cell(reference).cell(static_cast<long>(p.n));
        cell(csv, any ? std::optional(p.mean_a) : std::nullopt);
        cell(csv, any ? std::optional(p.mean_b) : std::nullopt);
        cell(csv, any ? std::optional(p.mean_diff) : std::nullopt);
        cell(csv, p.ci_low);
        cell(csv, p.ci_high);
        cell(csv, p.p_value);
        csv.end_row();
      }
  }
  return out;
}

std::optional<std::string> write_comparison(const std::string& dir, std::string_view summary,
                                            const std::string& reference) {
  const auto text = comparison_csv(summary, reference);
  if (!text) {
    // An earlier batch's comparison in a re-used directory would pass for this one's.
    std::error_code ec;
    std::filesystem::remove(run_dir::comparison_path(dir), ec);
    return std::nullopt;
  }
  return io::write_file_atomic(run_dir::comparison_path(dir), *text);
}

}  // namespace wtsim::sim
