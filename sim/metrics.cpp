#include "sim/metrics.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <optional>

#include "models/common/butterworth.hpp"

namespace wtsim::sim {

namespace {

/// A biquad's direct-form state, started in the steady state of its first sample so a step at
/// t = 0 does not ring.
class BiquadRun {
 public:
  explicit BiquadRun(const Biquad& b) : b_(b) {}
  double step(double x) {
    if (first_) {
      const double dc = (b_.b0 + b_.b1 + b_.b2) / (1 + b_.a1 + b_.a2);
      x1_ = x2_ = x;
      y1_ = y2_ = x * dc;
      first_ = false;
    }
    const double v = b_.b0 * x + b_.b1 * x1_ + b_.b2 * x2_ - b_.a1 * y1_ - b_.a2 * y2_;
    x2_ = x1_; x1_ = x; y2_ = y1_; y1_ = v;
    return v;
  }

 private:
  Biquad b_;
  bool first_ = true;
  double x1_ = 0, x2_ = 0, y1_ = 0, y2_ = 0;
};

/// High-pass then low-pass, one sample at a time: one direction of the zero-phase band-pass.
class BandPassRun {
 public:
  BandPassRun(const Biquad& hp, const Biquad& lp) : hp_(hp), lp_(lp) {}
  double step(double x) { return lp_.step(hp_.step(x)); }

 private:
  BiquadRun hp_, lp_;
};

/// 2nd-order Butterworth by the bilinear transform, prewarped (models/common/butterworth.hpp).
Biquad butter2(double f, double fs, bool highpass) {
  return butterworth_biquads(2, f, fs, highpass ? Pass::high : Pass::low).front();
}

/// Running mean square.
struct MeanSquare {
  double sum = 0;
  std::size_t n = 0;
  void add(double v) { sum += v * v; ++n; }
  double rms() const { return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0; }
};

}  // namespace

std::vector<double> bandpass(const std::vector<double>& x, double fs, double f_lo, double f_hi) {
  const Biquad hp = butter2(f_lo, fs, true), lp = butter2(f_hi, fs, false);
  std::vector<double> y(x.size());
  BandPassRun forward(hp, lp), backward(hp, lp);
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = forward.step(x[i]);
  for (std::size_t i = x.size(); i-- > 0;) y[i] = backward.step(y[i]);
  return y;
}

void DistinctValues::add(double v) {
  if (overflow_) return;
  v_.push_back(v);
  if (v_.size() >= 2 * unique_ + 4096) compact();
}

void DistinctValues::compact() {
  std::sort(v_.begin(), v_.end());
  v_.erase(std::unique(v_.begin(), v_.end()), v_.end());
  unique_ = v_.size();
  if (unique_ > kCap) {
    overflow_ = true;
    v_.clear();
    v_.shrink_to_fit();
  }
}

double DistinctValues::median_step() {
  compact();
  return overflow_ ? 0.0 : median_distinct_step(v_);
}

std::size_t DistinctValues::count() {
  compact();
  return overflow_ ? kCap + 1 : unique_;
}

double median_distinct_step(const std::vector<double>& x) {
  if (x.size() < 2) return 0;
  std::vector<double> v = x;
  std::sort(v.begin(), v.end());
  const double scale = std::max(std::fabs(v.front()), std::fabs(v.back()));
  std::vector<double> d;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] - v[i - 1] > 1e-9 * std::max(scale, 1e-12)) d.push_back(v[i] - v[i - 1]);
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

namespace {

/// The switches of a trace: the last OFF→ON instant (the record's start when the SAS never went
/// OFF), the last OFF interval [off_start, off_end] (−1: never OFF), and the record's end.
struct Window {
  double on_s = 0, off_start = -1, off_end = -1, end = 0;
};
Window windows(const RunTrace& tr) {
  Window w;
  bool prev_on = true, first = true;
  tr.samples.for_each([&](const TraceSample& s) {
    const bool on = s.sas_on != 0;
    if (first) w.on_s = s.t;
    if (!on && (first || prev_on)) w.off_start = s.t;
    if (!on) w.off_end = s.t;
    if (on && !prev_on && !first) w.on_s = s.t;
    prev_on = on;
    first = false;
    w.end = s.t;
  });
  return w;
}

/// The five band-passed channels of the settled window: p, q, r, φ, θ.
// p, q, r, φ, θ and the test axis's rate (osc_index).
using Five = std::array<double, 6>;
Five settled_channels(const TraceSample& s) { return {s.pqr[0], s.pqr[1], s.pqr[2], s.phi, s.theta, s.rate_true}; }

}  // namespace

namespace {

/// RMS of the five channels over the samples in [a, b], each band-passed 0.2-2 Hz zero-phase over
/// that window only (its start transient is that of the window's own data, not of what came
/// before), the forward half spilled so memory does not grow with the window.
Five band_rms(const RunTrace& tr, double a, double b) {
  const double fs = 1.0 / tr.dt_s;
  const Biquad hp = butter2(kSettledBandLo_Hz, fs, true), lp = butter2(kSettledBandHi_Hz, fs, false);
  std::vector<BandPassRun> fwd(6, BandPassRun(hp, lp)), bwd(6, BandPassRun(hp, lp));
  Spill<Five> y;
  tr.samples.for_each([&](const TraceSample& s) {
    if (s.t < a - 1e-9 || s.t > b + 1e-9) return;
    const Five x = settled_channels(s);
    Five v;
    for (int k = 0; k < 6; ++k) v[k] = fwd[k].step(x[k]);
    y.push(v);
  });
  MeanSquare ms[6];
  y.for_each_reverse([&](const Five& v) {
    for (int k = 0; k < 6; ++k) ms[k].add(bwd[k].step(v[k]));
  });
  Five out;
  for (int k = 0; k < 6; ++k) out[k] = ms[k].rms();
  return out;
}

/// A window long enough for the band's lowest frequency (a half-sample tolerance: its ends are
/// sample instants).
bool long_enough(const RunTrace& tr, double a, double b) { return b - a >= kSettledMinimum_s - 0.5 * tr.dt_s; }

/// SettledMetrics::cmd_step_on over the ON samples from `on_s`. Weighting each step by its size
/// makes the measure the size of the steps that carry the command's motion: one large step
/// outweighs as many quanta as it spans, where a median of the steps would flip between the two
/// kinds as their counts cross.
void command_steps(const RunTrace& tr, double on_s, double (&out)[3]) {
  double sq[3] = {0, 0, 0}, abs_sum[3] = {0, 0, 0}, prev[3] = {0, 0, 0};
  bool have_prev = false, any = false;
  tr.samples.for_each([&](const TraceSample& s) {
    if (s.t < on_s - 1e-9 || !s.sas_on) { have_prev = false; return; }
    any = true;
    for (int k = 0; k < 3; ++k) {
      if (have_prev) {
        const double d = std::fabs(s.cmd[k] - prev[k]);
        sq[k] += d * d;
        abs_sum[k] += d;
      }
      prev[k] = s.cmd[k];
    }
    have_prev = true;
  });
  for (int k = 0; k < 3; ++k) out[k] = !any ? -1.0 : abs_sum[k] > 0 ? sq[k] / abs_sum[k] : 0.0;
}

}  // namespace

SettledMetrics settled_metrics(const RunTrace& tr) {
  SettledMetrics m;
  if (tr.size() < 2) return m;
  const Window w = windows(tr);
  if (w.off_start >= 0 && long_enough(tr, w.off_start, w.off_end))
    m.q_off_rms = band_rms(tr, w.off_start, w.off_end)[1];
  command_steps(tr, w.on_s, m.cmd_step_on);
  const double start = w.on_s + kSettleAfterOn_s;
  if (!long_enough(tr, start, w.end)) return m;
  const Five bp = band_rms(tr, start, w.end);
  m.p_rms = bp[0]; m.q_rms = bp[1]; m.r_rms = bp[2]; m.phi_rms = bp[3]; m.theta_rms = bp[4];
  m.test_rate_rms = bp[5];
  MeanSquare rate[3];
  DistinctValues levels[3];
  double prev[3] = {0, 0, 0};
  bool first = true;
  tr.samples.for_each([&](const TraceSample& s) {
    if (s.t < start - 1e-9) return;
    if (first) m.start_s = s.t;
    for (int k = 0; k < 3; ++k) {
      if (!first) rate[k].add((s.defl[k] - prev[k]) / tr.dt_s);
      prev[k] = s.defl[k];
      levels[k].add(s.cmd[k]);
    }
    first = false;
  });
  for (int k = 0; k < 3; ++k) {
    m.surf_rate_rms[k] = rate[k].rms();
    m.cmd_levels[k] = static_cast<double>(levels[k].count());
  }
  // A limit cycle's amplitude as that of the sine with the same RMS: unlike half the
  // peak-to-peak it does not grow with the window's length under random turbulence.
  if (tr.off_on_case) m.limit_cycle_q = std::sqrt(2.0) * m.q_rms;
  return m;
}

RunMetrics compute_metrics(const RunTrace& tr, const RunTrace* ideal) {
  RunMetrics m;
  const std::size_t n = tr.size();
  if (n < 2) return m;
  const double fs = 1.0 / tr.dt_s;
  const Biquad hp = butter2(2.0, fs, true), lp = butter2(std::min(25.0, 0.4 * fs), fs, false);

  // Forward pass: everything but the band-pass's backward half, which needs the forward output
  // from its end (kept in a spill of its own).
  struct Forward {
    double y;
    unsigned char sas_on;
  };
  Spill<Forward> fwd;
  BandPassRun forward(hp, lp);
  MeanSquare err, srate, diff, att, att_input;
  double peak_off = -1;
  DistinctValues levels;
  double best = -1, prev_surface = 0;
  bool first = true;
  const bool with_ideal = ideal && ideal->size() == n;
  std::optional<Spill<TraceSample>::Reader> ideal_reader;
  if (with_ideal) ideal_reader.emplace(ideal->samples);
  tr.samples.for_each([&](const TraceSample& s) {
    fwd.push({forward.step(s.rate_true), s.sas_on});
    if (tr.input_start_s >= 0 && s.t >= tr.input_start_s - 1e-12 && std::fabs(s.rate_true) > best) {
      best = std::fabs(s.rate_true);
      m.time_to_peak_s = s.t - tr.input_start_s;
    }
    if (!s.sas_on) {
      if (tr.input_start_s >= 0 && s.t >= tr.input_start_s - 1e-12) {
        peak_off = std::max(peak_off, std::fabs(s.rate_true));
        att_input.add(s.att_err);
      }
    }
    att.add(s.att_err);
    m.att_err_peak = std::max(m.att_err_peak, s.att_err);
    err.add(s.rate_meas - s.rate_true);
    if (!first) srate.add((s.surface - prev_surface) / tr.dt_s);
    prev_surface = s.surface;
    first = false;
    if (with_ideal) {
      TraceSample r{};
      ideal_reader->next(r);
      diff.add(s.rate_true - r.rate_true);
    }
    levels.add(s.rate_meas);
  });
  // Backward pass: the zero-phase output, RMS over the samples with the SAS on.
  BandPassRun backward(hp, lp);
  MeanSquare osc;
  fwd.for_each_reverse([&](const Forward& f) {
    const double y = backward.step(f.y);
    if (f.sas_on) osc.add(y);
  });
  m.osc_index_transient = osc.rms();
  m.rate_rms_error = err.rms();
  m.surface_rate_rms = srate.rms();
  if (with_ideal) m.diff_vs_ideal = diff.rms();
  m.meas_step = levels.median_step();
  m.peak_transient = peak_off;
  m.att_err_rms = att.rms();
  if (att_input.n > 0) m.att_err_input_rms = att_input.rms();
  m.settled = settled_metrics(tr);
  if (m.settled.start_s >= 0) {
    MeanSquare settled;
    tr.samples.for_each([&](const TraceSample& s) {
      if (s.t >= m.settled.start_s - 1e-9) settled.add(s.att_err);
    });
    m.att_err_settled_rms = settled.rms();
  }
  // The oscillation index is the test axis's settled motion (issue 15: the 2-25 Hz RMS over the
  // whole SAS-on record was 99 % the forced transient and missed the FOG's 0.2-2 Hz motion).
  m.osc_index = m.settled.test_rate_rms;
  return m;
}

}  // namespace wtsim::sim
