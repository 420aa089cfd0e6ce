#include "sim/analysis/sweep.hpp"
#include "models/common/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "sim/analysis/paired.hpp"
#include "sim/batch.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/csv.hpp"
#include "sim/thread_pool.hpp"

namespace wtsim::sim {

namespace ss = models::sensors;

namespace {
/// [rad/s] the gyro chain's output step and its A/D's step, worst axis (0: none).
std::pair<double, double> gyro_steps(const models::SuiteParams& v) {
  const models::ChainSteps st = models::chain_steps(v.gyro);
  return {st.output.size() ? st.output.maxCoeff() : 0.0, st.adc.size() ? st.adc.maxCoeff() : 0.0};
}
}  // namespace

models::SuiteParams derive_variant(const models::SuiteParams& base, int bits, double update_s, const std::string& name) {
  models::SuiteParams v = base;
  v.name = name;
  v.description = base.name + " with " + std::to_string(bits) + "-bit output every " + std::to_string(update_s * 1000) + " ms";
  ss::Retiming r;
  r.bits = bits;
  r.update_s = update_s;
  const models::ChainRetimed done = models::retime_chain(v.gyro, r);
  if (done.outputs_without_range > 0)
    throw std::invalid_argument("sweep: the base variant's gyro output has no bits over a range to change");
  if (done.outputs == 0) throw std::invalid_argument("sweep: the base variant's gyro chain has no output stage");
  // What the control computer reads (issue 15: the sweep and the loop see the same chain): the
  // coarser of the output's step and the A/D's, stated, so a cell whose A/D is coarser than its
  // output does not pass for the word length alone.
  const auto [out_step, adc_step] = gyro_steps(v);
  if (out_step > 0 && adc_step > 0) {
    char b[160];
    std::snprintf(b, sizeof b, "; the computer reads %.4g deg/s (output %.4g, A/D %.4g deg/s)",
                  std::max(out_step, adc_step) * units::kDegPerRad, out_step * units::kDegPerRad,
                  adc_step * units::kDegPerRad);
    v.description += b;
  }
  return v;
}

namespace {

/// Each cell's osc_index against row 0's (the reference) seed by seed (work is in seed order within
/// a row), over the seeds where both runs are ok.
template <class Job>
void judge_against_reference(const std::vector<Job>& work, std::vector<SweepRow>& rows) {
  std::vector<const Job*> ref;
  for (const auto& w : work) if (w.row == 0) ref.push_back(&w);
  const double ref_mean = rows[0].osc_mean;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    std::vector<double> a, b;
    std::size_t k = 0;
    for (const auto& w : work) {
      if (w.row != r) continue;
      const Job& q = *ref.at(k++);
      if (w.status == RunStatus::ok && q.status == RunStatus::ok && w.m.osc_index >= 0 && q.m.osc_index >= 0) {
        a.push_back(w.m.osc_index);
        b.push_back(q.m.osc_index);
      }
    }
    const PairedTest t = paired_t_test(a, b, 0.95);
    SweepRow& row = rows[r];
    row.diff_mean = t.mean_diff;
    row.diff_low = t.ci_low;
    row.diff_high = t.ci_high;
    row.margin = kSweepEquivalenceMargin * ref_mean;
    // No spread (the reference cell itself: the same runs) has no interval; equal is equivalent.
    const bool identical = t.n > 0 && t.sd_diff.value_or(0.0) == 0 && t.mean_diff == 0;
    row.equivalent = identical || (t.ci_low && t.ci_high && *t.ci_low > -row.margin && *t.ci_high < row.margin);
  }
}

}  // namespace

std::vector<SweepRow> run_sweep(const Scenario& sc, const std::string& case_id, const std::string& base,
                                const std::vector<int>& bits, const std::vector<double>& update_s, int seeds, int jobs,
                                ProgressStyle progress_style) {
  const CaseSpec* cs = nullptr;
  for (const auto& c : sc.cases) if (c.id == case_id) cs = &c;
  if (!cs) throw std::invalid_argument("--case: no case \"" + case_id + "\" in the config");
  if (!sc.imus.count(base)) throw std::invalid_argument("--base: unknown sensor variant \"" + base + "\"");
  struct Job { std::size_t row; models::SuiteParams imu; std::uint64_t seed; RunMetrics m; RunStatus status; double peak = 0; };
  std::vector<SweepRow> rows;
  std::vector<Job> work;
  // The reference cell first (row 0, not reported as a cell unless it is in the grid too).
  // Named as a grid cell of its word length is, so that its noise draws are that cell's and the
  // 14-bit / 1 ms cell, when in the grid, is the reference itself (difference 0 in every seed).
  const models::SuiteParams ref_v = derive_variant(sc.imus.at(base), kSweepReferenceBits, kSweepReferenceUpdate_s,
                                                   base + "_" + std::to_string(kSweepReferenceBits) + "bit");
  for (int s = 1; s <= seeds; ++s) work.push_back({0, ref_v, case_seed(static_cast<std::uint64_t>(s), cs->id), {}, RunStatus::ok, 0.0});
  rows.push_back(SweepRow{});
  for (int b : bits)
    for (double u : update_s) {
      SweepRow r;
      r.bits = b; r.update_s = u; r.seeds = seeds;
      const models::SuiteParams v = derive_variant(sc.imus.at(base), b, u, base + "_" + std::to_string(b) + "bit");
      std::tie(r.output_step, r.adc_step) = gyro_steps(v);
      for (int s = 1; s <= seeds; ++s) work.push_back({rows.size(), v, case_seed(static_cast<std::uint64_t>(s), cs->id), {}, RunStatus::ok, 0.0});
      rows.push_back(r);
    }
  Progress progress(progress_style, "wtsim sweep", work.size(), "runs");
  parallel_for(work.size(), jobs, [&](std::size_t i) {
    throw_if_interrupted("nothing written");  // no new run after a stop signal
    RunTrace t;
    const RunResult res = fly(sc, *cs, work[i].imu, work[i].seed, "", t);
    work[i].status = res.status;
    work[i].m = compute_metrics(t, nullptr);
    double peak = 0;
    t.samples.for_each([&](const TraceSample& x) { peak = std::max(peak, std::fabs(x.rate_true)); });
    work[i].peak = peak;
    progress.advance();
  });
  progress.finish();
  // Means and sample standard deviations in a fixed order: the same bytes for any --jobs.
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<double> o, p;
    for (const auto& w : work)
      if (w.row == r) {
        o.push_back(w.m.osc_index);
        p.push_back(w.peak);
        if (w.status != RunStatus::ok) ++rows[r].not_ok;
      }
    double m = 0, pm = 0;
    for (std::size_t k = 0; k < o.size(); ++k) { m += o[k]; pm += p[k]; }
    m /= static_cast<double>(o.size());
    pm /= static_cast<double>(o.size());
    double v = 0;
    for (double x : o) v += (x - m) * (x - m);
    rows[r].osc_mean = m;
    rows[r].osc_std = o.size() > 1 ? std::sqrt(v / static_cast<double>(o.size() - 1)) : 0.0;
    rows[r].peak_mean = pm;
  }
  judge_against_reference(work, rows);
  rows.erase(rows.begin());  // the reference's own row
  return rows;
}

std::string sweep_csv(const std::vector<SweepRow>& rows) {
  std::string out;
  io::CsvWriter csv(out);
  csv.header({"bits", "update_ms", "seeds", "osc_index_deg_s_mean", "osc_index_deg_s_std", "peak_rate_deg_s_mean", "runs_not_ok",
              "output_step_deg_s", "adc_step_deg_s", "diff_vs_reference_deg_s", "diff_ci95_low_deg_s",
              "diff_ci95_high_deg_s", "equivalence_margin_deg_s", "equivalent"});
  const double deg = units::kDegPerRad;
  auto opt = [&](const std::optional<double>& v) {
    if (v) csv.cell(*v * deg);
    else csv.cell(std::string_view(""));
  };
  for (const auto& r : rows) {
    csv.cell(static_cast<long>(r.bits)).cell(r.update_s * 1000).cell(static_cast<long>(r.seeds))
        .cell(r.osc_mean * deg).cell(r.osc_std * deg).cell(r.peak_mean * deg).cell(static_cast<long>(r.not_ok))
        .cell(r.output_step * deg).cell(r.adc_step * deg).cell(r.diff_mean * deg);
    opt(r.diff_low);
    opt(r.diff_high);
    csv.cell(r.margin * deg).cell(static_cast<long>(r.equivalent ? 1 : 0));
    csv.end_row();
  }
  return out;
}

std::string sweep_summary(const std::vector<SweepRow>& rows) {
  std::vector<double> periods;
  std::vector<int> bits;
  for (const auto& r : rows) {
    if (std::find(periods.begin(), periods.end(), r.update_s) == periods.end()) periods.push_back(r.update_s);
    if (std::find(bits.begin(), bits.end(), r.bits) == bits.end()) bits.push_back(r.bits);
  }
  char b[200];
  std::snprintf(b, sizeof b, "equivalent to %d bits / %g ms (95 %% interval of the paired difference within +-%g %%):\n",
                kSweepReferenceBits, kSweepReferenceUpdate_s * 1000, kSweepEquivalenceMargin * 100);
  std::string out = b;
  for (double u : periods) {
    int best = 0;
    for (const auto& r : rows) if (r.update_s == u && r.equivalent && (best == 0 || r.bits < best)) best = r.bits;
    if (best) std::snprintf(b, sizeof b, "  at %g ms: smallest word length %d bits\n", u * 1000, best);
    else std::snprintf(b, sizeof b, "  at %g ms: no word length\n", u * 1000);
    out += b;
  }
  for (int bt : bits) {
    double best = 0;
    for (const auto& r : rows) if (r.bits == bt && r.equivalent) best = std::max(best, r.update_s);
    if (best > 0) std::snprintf(b, sizeof b, "  at %d bits: longest update period %g ms\n", bt, best * 1000);
    else std::snprintf(b, sizeof b, "  at %d bits: no update period\n", bt);
    out += b;
  }
  return out;
}

}  // namespace wtsim::sim
