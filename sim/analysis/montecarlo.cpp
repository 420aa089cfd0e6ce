#include "sim/analysis/montecarlo.hpp"

#include "sim/analysis/stability.hpp"
#include "sim/analysis/summary_table.hpp"
#include "sim/linearize.hpp"
#include "sim/trim.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>
#include <nlohmann/json.hpp>

#include "sim/batch.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/io/sha256.hpp"
#include "sim/io/text.hpp"
#include "sim/metrics.hpp"
#include "sim/run_dir.hpp"
#include "sim/thread_pool.hpp"

namespace wtsim::sim {

namespace fs = std::filesystem;

namespace {

/// The drawn columns: per dispersion, each key's path (a group's keys each get a column).
std::vector<std::string> drawn_columns_of(const std::vector<Dispersion>& d) {
  std::vector<std::string> out;
  for (const auto& x : d)
    for (const auto& k : x.keys) out.push_back(k);
  return out;
}

/// The parameters of the sensitivities: per dispersion its first key (a group's keys move
/// together, so one column stands for them all).
std::vector<std::string> parameter_columns_of(const std::vector<Dispersion>& d) {
  std::vector<std::string> out;
  for (const auto& x : d) out.push_back(x.keys.front());
  return out;
}

/// Rows handed in by sample, in any order, written in sample order.
class OrderedWriter {
 public:
  OrderedWriter(io::AtomicFile& f, std::size_t first) : file_(f), next_(first) {}
  void put(std::size_t slot, std::string rows) {
    std::lock_guard<std::mutex> lock(mutex_);
    waiting_[slot] = std::move(rows);
    for (auto it = waiting_.find(next_); it != waiting_.end(); it = waiting_.find(next_)) {
      file_.write(it->second);
      waiting_.erase(it);
      ++next_;
    }
  }

 private:
  io::AtomicFile& file_;
  std::size_t next_;
  std::mutex mutex_;
  std::map<std::size_t, std::string> waiting_;
};

/// p-th quantile (0..1) of sorted values, linear between order statistics (type 7).
double quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return NAN;
  const double h = p * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

double t_quantile_975(std::size_t df) {
  return boost::math::quantile(boost::math::students_t(static_cast<double>(df)), 0.975);
}

/// Fractional ranks (ties averaged), 1-based.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = mean_rank;
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) { mx += x[i]; my += y[i]; }
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : NAN;
}

/// samples.csv as columns, grouped by (case, imu) in first-seen order.
struct Table {
  std::vector<std::string> head;
  std::vector<std::pair<std::string, std::string>> groups;                 ///< (case, imu)
  std::map<std::pair<std::string, std::string>, std::vector<std::vector<std::string>>> rows;
  std::size_t col(const std::string& n) const {
    const auto it = std::find(head.begin(), head.end(), n);
    return it == head.end() ? head.size() : static_cast<std::size_t>(it - head.begin());
  }
};

Table read_table(const std::string& text) {
  Table t;
  const auto recs = io::csv_records(text);
  if (recs.empty()) return t;
  t.head = recs.front().fields;
  const std::size_t c_case = t.col("case"), c_imu = t.col("imu");
  if (c_case == t.head.size() || c_imu == t.head.size()) throw std::runtime_error("samples.csv: no case or imu column");
  for (std::size_t i = 1; i < recs.size(); ++i) {
    const auto& f = recs[i].fields;
    if (f.size() != t.head.size()) continue;
    const auto key = std::make_pair(f[c_case], f[c_imu]);
    if (!t.rows.count(key)) t.groups.push_back(key);
    t.rows[key].push_back(f);
  }
  return t;
}

/// The metric columns: summary.csv's (summary_table.hpp), not the sample number or a drawn value.
std::vector<std::string> metric_columns(const Table& t, const std::vector<std::string>& drawn) {
  std::vector<std::string> out;
  for (const auto& h : t.head)
    if (h != "sample" && is_summary_metric(h) && std::find(drawn.begin(), drawn.end(), h) == drawn.end())
      out.push_back(h);
  return out;
}

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// Wilson's 95 % score interval of k successes in n.
std::pair<double, double> wilson(std::size_t k, std::size_t n) {
  if (n == 0) return {NAN, NAN};
  const double z = 1.959963984540054, nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double centre = (p + z * z / (2 * nn)) / (1 + z * z / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / (1 + z * z / nn);
  // At k = 0 (k = n) the bound is 0 (1) exactly; the formula leaves a rounding residue there.
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

/// Rows as BlockSummary, one per block (SAS state, model, IMU, clock) in the order the blocks
/// come: stable when no row is unstable(), the least damped governed() row the first of its
/// damping. (The sampled loops' come from sampled_summaries(), which names fewer modes.)
std::vector<BlockSummary> summaries(const std::vector<ModeRow>& rows) {
  std::vector<BlockSummary> out;
  for (const auto& r : rows) {
    auto it = std::find_if(out.begin(), out.end(), [&](const BlockSummary& b) {
      return b.sas == r.sas && b.model == r.model && b.imu == r.imu && b.clock == r.clock;
    });
    if (it == out.end()) {
      BlockSummary b;
      b.sas = r.sas;
      b.model = r.model;
      b.imu = r.imu;
      b.clock = r.clock;
      out.push_back(std::move(b));
      it = out.end() - 1;
    }
    ++it->modes;
    if (unstable(r)) it->stable = false;
    if (governed(r.mode) && (!it->least || r.damping < it->least->damping)) it->least = r;
  }
  return out;
}

/// One sample's stability rows (samples.csv in stability mode), for every wind.
void stability_rows(io::CsvWriter& csv, const Scenario& sc, std::uint64_t k, const SampleDraw& d,
                    const std::vector<double>& winds, const std::vector<std::string>& imus, bool with_margins,
                    std::size_t& not_ok) {
  const auto lead = [&] {
    csv.cell(static_cast<long long>(k));
    for (const auto& v : d.values)
      for (double x : v) csv.cell(x);
  };
  const auto blank = [&](int n) {
    for (int i = 0; i < n; ++i) csv.cell(std::string_view(""));
  };
  for (const double wind : winds) {
    std::vector<BlockSummary> blocks;
    std::vector<MarginRow> margin_rows;
    std::string error;
    try {
      const LinearModel lm = linearize(sc, trim(sc, wind));
      for (const bool sas_on : {false, true}) {
        const auto b = summaries(continuous_modes(sc, lm, sas_on));
        blocks.insert(blocks.end(), b.begin(), b.end());
      }
      for (const auto& n : imus) {
        for (auto& b : sampled_summaries(sc, lm, n))
          if (b.modes > 0) blocks.push_back(std::move(b));  // a block is its rows: none, no block
        if (with_margins)
          for (const auto& r : margins(sc, lm, n, true)) margin_rows.push_back(r);
      }
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (!error.empty()) {
      ++not_ok;
      lead();
      csv.cell(wind);
      blank(4);
      csv.cell(std::string_view("error"));
      blank(with_margins ? 6 : 4);
      csv.cell(error);
      csv.end_row();
      continue;
    }
    for (const auto& b : blocks) {
      lead();
      csv.cell(wind).cell(b.sas).cell(b.model).cell(b.imu).cell(b.clock).cell(std::string_view("ok"));
      csv.cell(b.stable ? 1L : 0L);
      if (b.least) csv.cell(b.least->damping).cell(b.least->mode).cell(b.least->freq_hz);
      else blank(3);
      if (with_margins) {
        double pm = INFINITY, gm = INFINITY;
        bool any = false;
        for (const auto& m : margin_rows)
          if (b.sas == "on" && b.model == "sampled" && m.imu == b.imu && m.clock == b.clock) {
            pm = std::min(pm, m.phase_margin_deg);
            gm = std::min(gm, m.gain_margin_db);
            any = true;
          }
        if (any) csv.cell(pm).cell(gm);
        else blank(2);
      }
      csv.cell(std::string_view(""));
      csv.end_row();
    }
  }
}

/// mc_summary.csv and sensitivity.csv from DIR/samples.csv, then DIR/montecarlo.json (`meta`
/// with the files' SHA-256), last: what a run and a merge both end with.
void finish_outputs(const std::string& dir, const std::string& samples_sha, nlohmann::json meta,
                    const std::map<std::string, std::string>& history_files) {
  const std::string text = run_dir::read_bytes(dir + "/samples.csv");
  const std::vector<std::string> drawn = meta.at("drawn").get<std::vector<std::string>>();
  const bool stability = meta.at("mode") == "stability";
  nlohmann::json files = nlohmann::json::object();
  files["samples.csv"] = samples_sha;
  files["mc_summary.csv"] =
      io::write_file_atomic(dir + "/mc_summary.csv", stability ? stability_summary_csv(text) : mc_summary_csv(text, drawn));
  if (!stability)
    files["sensitivity.csv"] = io::write_file_atomic(
        dir + "/sensitivity.csv", sensitivity_csv(text, drawn, meta.at("parameters").get<std::vector<std::string>>()));
  for (const auto& [n, sha] : history_files) files[n] = sha;
  meta["files"] = files;
  io::write_file_atomic(dir + "/montecarlo.json", meta.dump(2) + "\n");
}

}  // namespace

std::string stability_summary_csv(const std::string& samples_csv) {
  const auto recs = io::csv_records(samples_csv);
  std::string out;
  io::CsvWriter csv(out);
  if (recs.empty()) return out;
  const auto& h = recs.front().fields;
  auto col = [&](const std::string& n) {
    const auto it = std::find(h.begin(), h.end(), n);
    return it == h.end() ? h.size() : static_cast<std::size_t>(it - h.begin());
  };
  const std::size_t c_wind = col("wind_mps"), c_sas = col("sas"), c_model = col("model"), c_imu = col("imu"),
                    c_clock = col("clock"), c_status = col("status"), c_stable = col("stable"),
                    c_zeta = col("min_damping"), c_pm = col("min_phase_margin_deg"), c_gm = col("min_gain_margin_db");
  const bool with_margins = c_pm < h.size();
  std::vector<std::string> head = {"wind_mps", "sas", "model", "imu", "clock", "n", "errors",
                                   "p_stable", "p_stable_ci95_low", "p_stable_ci95_high",
                                   "p_unstable", "p_unstable_ci95_low", "p_unstable_ci95_high",
                                   "p_damping_ge_0_2", "p_damping_ge_0_2_ci95_low", "p_damping_ge_0_2_ci95_high",
                                   "min_damping_p05", "min_damping_p50", "min_damping_p95"};
  if (with_margins)
    for (const char* m : {"min_phase_margin_deg_p05", "min_phase_margin_deg_p50", "min_gain_margin_db_p05",
                          "min_gain_margin_db_p50"})
      head.push_back(m);
  csv.header(head);
  struct Block {
    std::vector<std::string> id;
    std::size_t n = 0, errors = 0, stable = 0, damped = 0;
    std::vector<double> zeta, pm, gm;
  };
  std::vector<Block> blocks;
  std::map<std::string, std::size_t> errors_by_wind;
  for (std::size_t i = 1; i < recs.size(); ++i) {
    const auto& f = recs[i].fields;
    if (f.size() != h.size()) continue;
    if (f[c_status] != "ok") {
      ++errors_by_wind[f[c_wind]];
      continue;
    }
    const std::vector<std::string> id = {f[c_wind], f[c_sas], f[c_model], f[c_imu], f[c_clock]};
    auto it = std::find_if(blocks.begin(), blocks.end(), [&](const Block& b) { return b.id == id; });
    if (it == blocks.end()) {
      Block b;
      b.id = id;
      blocks.push_back(std::move(b));
      it = blocks.end() - 1;
    }
    ++it->n;
    it->stable += f[c_stable] == "1";
    if (const auto z = number(f[c_zeta])) {
      it->zeta.push_back(*z);
      it->damped += *z >= 0.2;
    }
    if (with_margins) {
      if (const auto v = number(f[c_pm])) it->pm.push_back(*v);
      if (const auto v = number(f[c_gm])) it->gm.push_back(*v);
    }
  }
  auto cell = [&](double v) {
    if (std::isfinite(v)) csv.cell(v);
    else csv.cell(std::string_view(""));
  };
  for (auto& b : blocks) {
    const std::size_t errors = errors_by_wind.count(b.id[0]) ? errors_by_wind.at(b.id[0]) : 0;
    // An analysis that failed counts against stability: n is every sample of the wind.
    const std::size_t n = b.n + errors;
    for (const auto& x : b.id) csv.cell(x);
    csv.cell(static_cast<long>(n)).cell(static_cast<long>(errors));
    for (const std::size_t k : {b.stable, n - b.stable, b.damped}) {
      const auto [lo, hi] = wilson(k, n);
      cell(n ? static_cast<double>(k) / static_cast<double>(n) : NAN);
      cell(lo);
      cell(hi);
    }
    std::sort(b.zeta.begin(), b.zeta.end());
    for (double p : {0.05, 0.5, 0.95}) cell(quantile(b.zeta, p));
    if (with_margins) {
      std::sort(b.pm.begin(), b.pm.end());
      std::sort(b.gm.begin(), b.gm.end());
      cell(quantile(b.pm, 0.05));
      cell(quantile(b.pm, 0.5));
      cell(quantile(b.gm, 0.05));
      cell(quantile(b.gm, 0.5));
    }
    csv.end_row();
  }
  return out;
}

std::string mc_summary_csv(const std::string& samples_csv, const std::vector<std::string>& drawn) {
  const Table t = read_table(samples_csv);
  std::string out;
  io::CsvWriter csv(out);
  csv.header({"case", "imu", "metric", "n", "mean", "ci95_low", "ci95_high", "sd", "p05", "p50", "p95"});
  auto cell = [&](double v) {
    if (std::isfinite(v)) csv.cell(v);
    else csv.cell(std::string_view(""));
  };
  const std::size_t c_status = t.col("status");
  const std::vector<std::string> metrics = metric_columns(t, drawn);
  for (const auto& g : t.groups) {
    const auto& rows = t.rows.at(g);
    // Status shares with Wilson's 95 % score interval.
    std::map<std::string, std::size_t> count;
    for (const auto& r : rows) ++count[r[c_status]];
    for (const auto& [status, k] : count) {
      const auto [lo, hi] = wilson(k, rows.size());
      csv.cell(g.first).cell(g.second).cell("status=" + status).cell(static_cast<long>(k));
      cell(static_cast<double>(k) / static_cast<double>(rows.size()));
      cell(lo);
      cell(hi);
      for (int i = 0; i < 4; ++i) csv.cell(std::string_view(""));
      csv.end_row();
    }
    for (const auto& m : metrics) {
      const std::size_t c = t.col(m);
      std::vector<double> v;
      for (const auto& r : rows)
        if (r[c_status] == "ok")
          if (const auto x = number(r[c])) v.push_back(*x);
      double mean = NAN, sd = NAN, lo = NAN, hi = NAN;
      if (!v.empty()) {
        mean = 0;
        for (double x : v) mean += x;
        mean /= static_cast<double>(v.size());
      }
      if (v.size() >= 2) {
        double ss = 0;
        for (double x : v) ss += (x - mean) * (x - mean);
        sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
        const double h = t_quantile_975(v.size() - 1) * sd / std::sqrt(static_cast<double>(v.size()));
        if (sd > 0) { lo = mean - h; hi = mean + h; }
      }
      std::sort(v.begin(), v.end());
      csv.cell(g.first).cell(g.second).cell(m).cell(static_cast<long>(v.size()));
      for (double x : {mean, lo, hi, sd, quantile(v, 0.05), quantile(v, 0.5), quantile(v, 0.95)}) cell(x);
      csv.end_row();
    }
  }
  return out;
}

std::string sensitivity_csv(const std::string& samples_csv, const std::vector<std::string>& drawn,
                            const std::vector<std::string>& parameters) {
  const Table t = read_table(samples_csv);
  std::string out;
  io::CsvWriter csv(out);
  csv.header({"case", "imu", "metric", "parameter", "n", "spearman", "ci95_low", "ci95_high"});
  const std::size_t c_status = t.col("status");
  const std::vector<std::string> metrics = metric_columns(t, drawn);
  for (const auto& g : t.groups) {
    const auto& rows = t.rows.at(g);
    for (const auto& m : metrics) {
      const std::size_t cm = t.col(m);
      for (const auto& p : parameters) {
        const std::size_t cp = t.col(p);
        if (cp == t.head.size()) continue;
        std::vector<double> x, y;
        for (const auto& r : rows) {
          if (r[c_status] != "ok") continue;
          const auto a = number(r[cp]), b = number(r[cm]);
          if (a && b) { x.push_back(*a); y.push_back(*b); }
        }
        const double rho = x.size() >= 3 ? pearson(ranks(x), ranks(y)) : NAN;
        csv.cell(g.first).cell(g.second).cell(m).cell(p).cell(static_cast<long>(x.size()));
        // Fisher's z with the Spearman standard error 1.03/sqrt(n − 3) (Fieller, Hartley and Pearson 1957).
        if (std::isfinite(rho) && x.size() > 3 && std::fabs(rho) < 1) {
          const double zr = std::atanh(rho), se = 1.03 / std::sqrt(static_cast<double>(x.size() - 3));
          csv.cell(rho).cell(std::tanh(zr - 1.959963984540054 * se)).cell(std::tanh(zr + 1.959963984540054 * se));
        } else {
          if (std::isfinite(rho)) csv.cell(rho);
          else csv.cell(std::string_view(""));
          csv.cell(std::string_view("")).cell(std::string_view(""));
        }
        csv.end_row();
      }
    }
  }
  return out;
}

MonteCarloResult run_montecarlo(const MonteCarloOptions& o,
                                const std::function<Scenario(const std::vector<std::string>& sets, const LoadOptions&)>& load) {
  if (o.samples == 0) throw std::invalid_argument("--samples: expected at least 1 sample, found 0");
  const Scenario nominal = load(o.sets, LoadOptions{});
  std::vector<Dispersion> disp = load_dispersions(o.dispersions_path, nominal);
  BatchOptions bo;
  bo.case_patterns = o.case_patterns;
  bo.imus = o.imus;
  const auto selection = select_runs(nominal, bo);
  if (selection.empty()) throw std::invalid_argument("--cases/--imu: the selection flies nothing");
  // Latin hypercube strata are held for every sample and dispersion (4 bytes each): bounded.
  constexpr std::uint64_t kMaxStrata = std::uint64_t{1} << 26;  // 256 MiB
  if (o.method == SamplingMethod::lhs && !disp.empty() && o.samples > kMaxStrata / disp.size())
    throw std::invalid_argument("--method lhs: expected at most " + std::to_string(kMaxStrata) +
                                " strata (samples x dispersions) in memory, found " + std::to_string(o.samples) + " x " +
                                std::to_string(disp.size()) + "; use --method random, or fewer samples per study");
  const std::vector<std::string> drawn = drawn_columns_of(disp), parameters = parameter_columns_of(disp);
  const Sampler sampler(std::move(disp), o.seed, o.samples, o.method);

  // The shard's samples, in order.
  std::vector<std::uint64_t> mine;
  for (std::uint64_t k = 0; k < o.samples; ++k)
    if (static_cast<int>(k % static_cast<std::uint64_t>(o.shard_count)) == o.shard_index - 1) mine.push_back(k);

  if (o.history == HistoryPolicy::all && !o.stability_only) {
    // Every run's history: the batch's prediction times the shard's samples, before anything is flown.
    BatchOptions hb = bo;
    hb.out_dir = o.out_dir;
    hb.write_history = true;
    check_output_size(nominal, hb, mine.size());
  }
  io::ensure_directory(o.out_dir);
  if (o.history != HistoryPolicy::none) io::ensure_directory(o.out_dir + "/runs");
  io::AtomicFile samples_file(o.out_dir + "/samples.csv", io::AtomicFile::Durability::atomic);
  // Stability mode: the winds and the IMUs whose sampled loops are analysed.
  std::vector<double> winds;
  std::vector<std::string> imus;
  for (const auto& [c, imu] : selection)
    if (std::find(imus.begin(), imus.end(), imu) == imus.end()) imus.push_back(imu);
  if (o.wind_mps) winds = {*o.wind_mps};
  else if (!o.case_patterns.empty())
    for (const auto& [c, imu] : selection)
      if (std::find(winds.begin(), winds.end(), c->wind_mps) == winds.end()) winds.push_back(c->wind_mps);
  if (winds.empty()) winds = {35.0};
  std::sort(winds.begin(), winds.end());
  {
    std::string head;
    io::CsvWriter h(head);
    std::vector<std::string> names = {"sample"};
    names.insert(names.end(), drawn.begin(), drawn.end());
    if (o.stability_only) {
      for (const char* c : {"wind_mps", "sas", "model", "imu", "clock", "status", "stable", "min_damping",
                            "min_damping_mode", "min_damping_freq_hz"})
        names.push_back(c);
      if (o.margins) {
        names.push_back("min_phase_margin_deg");
        names.push_back("min_gain_margin_db");
      }
      names.push_back("message");
    } else {
      for (const auto& c : summary_columns()) names.push_back(c);
    }
    h.header(names);
    samples_file.write(head);
  }
  // A sample's scenario: the selected variants only (and the ideal reference's), no resolved text
  // nor digest, and in stability mode no cases (it trims at the winds alone); from the files'
  // bytes as the nominal load read them, not read again.
  LoadOptions sample_load;
  sample_load.resolved_text = false;
  sample_load.digest = false;
  sample_load.reread_files = false;
  sample_load.cases = !o.stability_only;
  sample_load.only_imus = imus;
  if (o.reference_ideal) sample_load.only_imus.push_back("ideal");
  OrderedWriter writer(samples_file, 0);
  MonteCarloResult res;
  res.samples = mine.size();
  std::mutex count_mutex;
  std::map<std::string, std::string> history_files;  // name → SHA-256
  Progress progress(o.progress, "wtsim montecarlo", mine.size(), "samples");
  parallel_for(mine.size(), o.jobs, [&](std::size_t i) {
    throw_if_interrupted("no samples.csv written");
    const std::uint64_t k = mine[i];
    const SampleDraw d = sampler.draw(k);
    std::vector<std::string> sets = o.sets;
    sets.insert(sets.end(), d.sets.begin(), d.sets.end());
    const Scenario sc = load(sets, sample_load);
    const std::uint64_t noise = sample_noise_seed(o.seed, k);
    std::string rows;
    io::CsvWriter csv(rows);
    std::size_t not_ok = 0;
    std::map<std::string, std::string> files;
    if (o.stability_only) stability_rows(csv, sc, k, d, winds, imus, o.margins, not_ok);
    for (const auto& [nominal_case, imu] : selection) {
      if (o.stability_only) break;
      const CaseSpec* cs = nullptr;
      for (const auto& c : sc.cases)
        if (c.id == nominal_case->id) cs = &c;
      BatchRun r;
      r.cs = cs;
      r.imu = imu;
      r.global_seed = noise;
      r.seed = case_seed(noise, cs->id);
      const std::string name = cs->id + "__" + imu + "__m" + std::to_string(k) + ".csv";
      const std::string path = o.history == HistoryPolicy::none ? "" : o.out_dir + "/runs/" + name;
      std::string sha;
      r.result = fly(sc, *cs, sc.imus.at(imu), r.seed, path, r.trace, path.empty() ? nullptr : &sha);
      const bool ok = r.result.status == RunStatus::ok;
      if (!path.empty()) {
        if (o.history == HistoryPolicy::failed && ok) fs::remove(path);
        else files["runs/" + name] = sha;
      }
      std::optional<RunTrace> ideal;
      if (o.reference_ideal && imu != "ideal" && sc.imus.count("ideal")) {
        ideal.emplace();
        fly(sc, *cs, sc.imus.at("ideal"), r.seed, "", *ideal);
      }
      r.metrics = compute_metrics(r.trace, ideal ? &*ideal : nullptr);
      r.trace = RunTrace{};
      not_ok += !ok;
      csv.cell(static_cast<long long>(k));
      for (std::size_t j = 0; j < d.values.size(); ++j)
        for (double v : d.values[j]) csv.cell(v);
      summary_cells(csv, r);
      csv.end_row();
    }
    writer.put(i, std::move(rows));
    {
      std::lock_guard<std::mutex> lock(count_mutex);
      res.runs += o.stability_only ? winds.size() : selection.size();
      res.not_ok += not_ok;
      history_files.insert(files.begin(), files.end());
    }
    progress.advance();
  });
  progress.finish();
  throw_if_interrupted("no samples.csv written");
  const std::string samples_sha = samples_file.commit();
  nlohmann::json m;
  m["config"] = nominal.source;
  m["sets"] = o.sets;
  m["dispersions"] = o.dispersions_path;
  m["seed"] = o.seed;
  m["samples"] = o.samples;
  m["method"] = o.method == SamplingMethod::lhs ? "lhs" : "random";
  m["shard"] = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
  m["drawn"] = drawn;
  m["parameters"] = parameters;
  m["mode"] = o.stability_only ? "stability" : "flown";
  finish_outputs(o.out_dir, samples_sha, m, history_files);
  return res;
}

namespace {

/// The records of a CSV text, each with its line end, split at newlines outside quotes.
std::vector<std::string_view> raw_records(std::string_view text) {
  std::vector<std::string_view> out;
  bool quoted = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '"') quoted = !quoted;
    else if (text[i] == '\n' && !quoted) {
      out.push_back(text.substr(start, i + 1 - start));
      start = i + 1;
    }
  }
  if (start < text.size()) out.push_back(text.substr(start));
  return out;
}

}  // namespace

bool is_montecarlo_dir(const std::string& dir) { return fs::is_regular_file(dir + "/montecarlo.json"); }

std::uint64_t merge_montecarlo(const std::vector<std::string>& shards, const std::string& out_dir) {
  if (shards.empty()) throw std::invalid_argument("merge: expected at least one shard");
  io::check_output_apart(shards, out_dir, "shards", "shard");
  struct Shard {
    std::string dir;
    nlohmann::json meta;
    std::string samples;
    int k = 0, n = 0;
  };
  std::vector<Shard> in;
  for (const auto& d : shards) {
    Shard s;
    s.dir = d;
    const std::string path = d + "/montecarlo.json";
    s.meta = run_dir::read_json_record(path);
    for (const char* k : {"config", "sets", "dispersions", "seed", "samples", "method", "shard", "drawn", "parameters", "mode",
                          "files"})
      if (!s.meta.is_object() || !s.meta.contains(k))
        throw std::invalid_argument(path + ": expected the key \"" + std::string(k) + "\" of wtsim montecarlo's record");
    const auto& files = s.meta.at("files");
    if (!files.is_object() || !files.contains("samples.csv") || !files.at("samples.csv").is_string())
      throw std::invalid_argument(path + ": files: expected samples.csv's SHA-256");
    s.samples = run_dir::read_bytes(d + "/samples.csv");
    if (io::sha256_hex(s.samples) != files.at("samples.csv").get<std::string>())
      throw std::invalid_argument(d + "/samples.csv: expected the SHA-256 recorded in " + path + ", found other bytes");
    const std::string shard = s.meta.at("shard").is_string() ? s.meta.at("shard").get<std::string>() : "";
    std::tie(s.k, s.n) = parse_shard(shard);
    in.push_back(std::move(s));
  }
  // One study: everything but the shard and the files the same; every K of N once.
  std::set<int> seen;
  for (const auto& s : in) {
    for (const char* k : {"config", "sets", "dispersions", "seed", "samples", "method", "drawn", "parameters", "mode"})
      if (s.meta.at(k) != in.front().meta.at(k))
        throw std::invalid_argument(s.dir + "/montecarlo.json: " + k + ": expected the value of " + in.front().dir +
                                    " (one study), found another");
    if (s.n != in.front().n)
      throw std::invalid_argument(s.dir + "/montecarlo.json: shard: expected K/" + std::to_string(in.front().n) + ", found " +
                                  std::to_string(s.k) + "/" + std::to_string(s.n));
    if (!seen.insert(s.k).second) throw std::invalid_argument("merge: shard " + std::to_string(s.k) + " given twice");
  }
  for (int k = 1; k <= in.front().n; ++k)
    if (!seen.count(k)) throw std::invalid_argument("merge: shard " + std::to_string(k) + "/" + std::to_string(in.front().n) + " missing");
  // The rows of every shard, in sample order (a sample's rows stay together and in their order).
  std::string header;
  std::vector<std::pair<std::uint64_t, std::string_view>> rows;
  for (const auto& s : in) {
    const auto recs = raw_records(s.samples);
    if (recs.empty()) throw std::invalid_argument(s.dir + "/samples.csv: empty");
    if (header.empty()) header = std::string(recs.front());
    else if (recs.front() != header)
      throw std::invalid_argument(s.dir + "/samples.csv: expected the header of " + in.front().dir + ", found another");
    for (std::size_t i = 1; i < recs.size(); ++i) {
      const std::string_view r = recs[i];
      std::uint64_t k = 0;
      const auto [p, ec] = std::from_chars(r.data(), r.data() + r.size(), k);
      if (ec != std::errc() || p == r.data() + r.size() || *p != ',')
        throw std::invalid_argument(s.dir + "/samples.csv:" + std::to_string(i + 1) + ":1: expected a sample number");
      rows.emplace_back(k, r);
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const io::DirectoryLock lock(out_dir, "wtsim merge");
  io::AtomicFile f(out_dir + "/samples.csv", io::AtomicFile::Durability::atomic);
  f.write(header);
  std::set<std::uint64_t> samples;
  for (const auto& [k, r] : rows) {
    f.write(r);
    samples.insert(k);
  }
  // The history files, checked against their shard's record and copied.
  std::map<std::string, std::string> history;
  for (const auto& s : in)
    for (const auto& [name, sha] : s.meta.at("files").items()) {
      if (name.rfind("runs/", 0) != 0 || name.find("..") != std::string::npos || name.find('/', 5) != std::string::npos)
        continue;
      const std::string bytes = run_dir::read_bytes(s.dir + "/" + name);
      if (!sha.is_string() || io::sha256_hex(bytes) != sha.get<std::string>())
        throw std::invalid_argument(s.dir + "/" + name + ": expected the SHA-256 recorded in its montecarlo.json, found other bytes");
      io::ensure_directory(out_dir + "/runs");
      history[name] = io::write_file_atomic(out_dir + "/" + name, bytes);
    }
  const std::string sha = f.commit();
  nlohmann::json meta = in.front().meta;
  meta.erase("files");
  meta["shard"] = "1/1";
  finish_outputs(out_dir, sha, meta, history);
  return samples.size();
}

}  // namespace wtsim::sim
