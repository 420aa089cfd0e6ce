#include "sim/analysis/comparison.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <vector>

#include "sim/analysis/paired.hpp"
#include "sim/analysis/summary_table.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/run_dir.hpp"

namespace wtsim::sim {

namespace {

/// A number, or an empty cell.
void cell(io::CsvWriter& csv, const std::optional<double>& v) {
  if (v) csv.cell(*v);
  else csv.cell(std::string_view(""));
}

}  // namespace

std::optional<std::string> comparison_csv(std::string_view summary, const std::string& reference) {
  const SummaryTable table = parse_summary(summary);
  bool flown = false;
  for (const auto& [id, imus] : table.runs) flown = flown || imus.count(reference);
  if (!flown) return std::nullopt;

  std::string out;
  io::CsvWriter csv(out);
  csv.header({"case", "metric", "imu", "reference", "seeds", "mean", "reference_mean", "diff", "diff_ci95_low",
              "diff_ci95_high", "p_value"});
  for (const auto& [id, imus] : table.runs) {
    const auto ref = imus.find(reference);
    for (std::size_t m = 0; m < table.metrics.size(); ++m)
      for (const auto& [imu, seeds] : imus) {
        if (imu == reference) continue;
        std::vector<double> a, b;
        if (ref != imus.end())
          for (const auto& [seed, v] : seeds) {
            const auto rv = ref->second.find(seed);
            if (rv == ref->second.end() || !v.values[m] || !rv->second.values[m]) continue;
            a.push_back(*v.values[m]);
            b.push_back(*rv->second.values[m]);
          }
        const PairedTest p = paired_t_test(a, b);
        const bool any = p.n > 0;
        csv.cell(id).cell(table.metrics[m]).cell(imu).cell(reference).cell(static_cast<long>(p.n));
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
