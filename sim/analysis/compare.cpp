#include "sim/analysis/compare.hpp"

#include <optional>
#include <set>
#include <stdexcept>

#include "sim/analysis/paired.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/text.hpp"

namespace wtsim::sim {

namespace {

void cell(io::CsvWriter& csv, const std::optional<double>& v) {
  if (v) csv.cell(*v);
  else csv.cell(std::string_view(""));
}

/// "a, b, c" (at most 5, then "and N more").
std::string listed(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 5; ++i) s += (i ? ", " : "") + io::quote(names[i]);
  if (names.size() > 5) s += " and " + std::to_string(names.size() - 5) + " more";
  return s;
}

template <class Map>
std::vector<std::string> keys_missing(const Map& from, const Map& in) {
  std::vector<std::string> out;
  for (const auto& [k, v] : from)
    if (!in.count(k)) out.push_back(k);
  return out;
}

}  // namespace

CompareResult compare_summaries(const SummaryTable& a, const SummaryTable& b) {
  const auto a_only = keys_missing(a.runs, b.runs), b_only = keys_missing(b.runs, a.runs);
  if (!a_only.empty() || !b_only.empty())
    throw std::invalid_argument("expected the same cases in A and B, found " +
                                (a_only.empty() ? "" : "in A only: " + listed(a_only)) +
                                (!a_only.empty() && !b_only.empty() ? "; " : "") +
                                (b_only.empty() ? "" : "in B only: " + listed(b_only)));
  CompareResult res;
  std::set<std::string> ia, ib;
  for (const auto& [id, imus] : a.runs)
    for (const auto& [imu, runs] : imus) ia.insert(imu);
  for (const auto& [id, imus] : b.runs)
    for (const auto& [imu, runs] : imus) ib.insert(imu);
  for (const auto& n : ia) (ib.count(n) ? res.imus : res.only_a).push_back(n);
  for (const auto& n : ib)
    if (!ia.count(n)) res.only_b.push_back(n);
  if (res.imus.empty())
    throw std::invalid_argument("expected an IMU variant flown in both A and B, found A: " +
                                listed({ia.begin(), ia.end()}) + ", B: " + listed({ib.begin(), ib.end()}));

  // The metrics both summaries have, in A's order (the same build writes the same columns).
  std::vector<std::pair<std::size_t, std::size_t>> cols;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < a.metrics.size(); ++i)
    for (std::size_t j = 0; j < b.metrics.size(); ++j)
      if (a.metrics[i] == b.metrics[j]) {
        cols.emplace_back(i, j);
        names.push_back(a.metrics[i]);
      }
  res.metrics = names.size();

  io::CsvWriter csv(res.csv);
  csv.header({"case", "imu", "metric", "a_mean", "b_mean", "diff", "diff_ci95_low", "diff_ci95_high", "seeds",
              "p_value"});
  for (const auto& [id, a_imus] : a.runs) {
    const auto& b_imus = b.runs.at(id);
    for (const auto& imu : res.imus) {
      const auto ai = a_imus.find(imu), bi = b_imus.find(imu);
      // Status changes, over the seeds either flew.
      std::set<std::uint64_t> seeds;
      if (ai != a_imus.end()) for (const auto& [s, r] : ai->second) seeds.insert(s);
      if (bi != b_imus.end()) for (const auto& [s, r] : bi->second) seeds.insert(s);
      for (const std::uint64_t s : seeds) {
        const SummaryTable::Run* ra = nullptr;
        const SummaryTable::Run* rb = nullptr;
        if (ai != a_imus.end() && ai->second.count(s)) ra = &ai->second.at(s);
        if (bi != b_imus.end() && bi->second.count(s)) rb = &bi->second.at(s);
        const std::string sa = ra ? ra->status : "absent", sb = rb ? rb->status : "absent";
        if (sa != sb) res.changes.push_back({id, imu, s, sa, sb});
      }
      for (std::size_t m = 0; m < cols.size(); ++m) {
        std::vector<double> va, vb;
        if (ai != a_imus.end() && bi != b_imus.end())
          for (const auto& [s, ra] : ai->second) {
            const auto rb = bi->second.find(s);
            if (rb == bi->second.end()) continue;
            const auto& x = ra.values[cols[m].first];
            const auto& y = rb->second.values[cols[m].second];
            if (!x || !y) continue;
            va.push_back(*x);
            vb.push_back(*y);
          }
        // b − a: paired_t_test gives a − b of its first argument against its second.
        const PairedTest p = paired_t_test(vb, va);
        const bool any = p.n > 0;
        csv.cell(id).cell(imu).cell(names[m]);
        cell(csv, any ? std::optional(p.mean_b) : std::nullopt);
        cell(csv, any ? std::optional(p.mean_a) : std::nullopt);
        cell(csv, any ? std::optional(p.mean_diff) : std::nullopt);
        cell(csv, p.ci_low);
        cell(csv, p.ci_high);
        csv.cell(static_cast<long>(p.n));
        cell(csv, p.p_value);
        csv.end_row();
      }
    }
  }
  return res;
}

}  // namespace wtsim::sim
