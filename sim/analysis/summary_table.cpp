#include "sim/analysis/summary_table.hpp"

#include <algorithm>
#include <charconv>
#include <set>
#include <stdexcept>

#include "sim/io/csv.hpp"

namespace wtsim::sim {

namespace {

/// summary.csv columns that say which run it is or what it was given, not what it measured.
const std::set<std::string_view> kNotMetrics = {"case", "imu", "seed", "surface", "input", "amplitude_deg",
                                                "pulse_width_s", "wind_mps", "wind_end_mps", "status",
                                                "sim_s", "message"};

}  // namespace

bool is_summary_metric(std::string_view column) { return !kNotMetrics.count(column); }

namespace {

std::size_t column_of(const std::vector<std::string>& header, const char* col, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), col);
  if (it == header.end()) throw std::runtime_error(name + ": no \"" + col + "\" column");
  return static_cast<std::size_t>(it - header.begin());
}

std::uint64_t seed_of(const std::string& text) {
  std::uint64_t v = 0;
  std::from_chars(text.data(), text.data() + text.size(), v);  // no seed column (one seed): 0
  return v;
}

}  // namespace

SummaryTable parse_summary(std::string_view text, const std::string& name) {
  std::vector<io::CsvRecord> recs;
  try {
    recs = io::csv_records(text);
  } catch (const io::CsvError& e) {
    throw std::runtime_error(name + ":" + e.what());
  }
  if (recs.empty()) throw std::runtime_error(name + ": empty");
  const std::vector<std::string>& h = recs.front().fields;
  const std::size_t c_case = column_of(h, "case", name), c_imu = column_of(h, "imu", name),
                    c_status = column_of(h, "status", name);
  const auto seed_it = std::find(h.begin(), h.end(), "seed");
  std::vector<std::size_t> cols;
  SummaryTable t;
  for (std::size_t i = 0; i < h.size(); ++i)
    if (!kNotMetrics.count(h[i])) {
      t.metrics.push_back(h[i]);
      cols.push_back(i);
    }
  for (std::size_t r = 1; r < recs.size(); ++r) {
    const auto& f = recs[r].fields;
    if (f.size() != h.size()) continue;  // a blank or broken line is no run
    const std::uint64_t seed = seed_it == h.end() ? 0 : seed_of(f[static_cast<std::size_t>(seed_it - h.begin())]);
    SummaryTable::Run run{f[c_status], std::vector<std::optional<double>>(cols.size())};
    if (run.status == "ok")
      for (std::size_t m = 0; m < cols.size(); ++m) {
        run.values[m] = io::parse_number(f[cols[m]], true);
        if (run.values[m] && t.metrics[m] == "reengage_s" && *run.values[m] < 0) run.values[m].reset();
      }
    t.runs[f[c_case]][f[c_imu]][seed] = std::move(run);
  }
  return t;
}

}  // namespace wtsim::sim
