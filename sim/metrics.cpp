#include "sim/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace wtsim::sim {

namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;
  std::vector<double> run(const std::vector<double>& x) const {
    std::vector<double> y(x.size());
    // Start in the steady state of the first sample, so a step at t = 0 does not ring.
    const double dc = (b0 + b1 + b2) / (1 + a1 + a2);
    double x1 = x.empty() ? 0 : x[0], x2 = x1, y1 = x1 * dc, y2 = y1;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double v = b0 * x[i] + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1; x1 = x[i]; y2 = y1; y1 = v;
      y[i] = v;
    }
    return y;
  }
};

/// 2nd-order Butterworth by the bilinear transform, K = tan(π f / fs) (prewarped).
Biquad butter2(double f, double fs, bool highpass) {
  const double K = std::tan(M_PI * f / fs), q = M_SQRT2, n = 1 + q * K + K * K;
  Biquad b;
  if (highpass) { b.b0 = 1 / n; b.b1 = -2 / n; b.b2 = 1 / n; }
  else { b.b0 = K * K / n; b.b1 = 2 * K * K / n; b.b2 = K * K / n; }
  b.a1 = 2 * (K * K - 1) / n;
  b.a2 = (1 - q * K + K * K) / n;
  return b;
}

double rms(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v * v;
  return x.empty() ? 0.0 : std::sqrt(s / static_cast<double>(x.size()));
}

}  // namespace

std::vector<double> bandpass(const std::vector<double>& x, double fs, double f_lo, double f_hi) {
  const Biquad hp = butter2(f_lo, fs, true), lp = butter2(f_hi, fs, false);
  std::vector<double> y = lp.run(hp.run(x));
  std::reverse(y.begin(), y.end());
  y = lp.run(hp.run(y));
  std::reverse(y.begin(), y.end());
  return y;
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

RunMetrics compute_metrics(const RunTrace& tr, const RunTrace* ideal) {
  RunMetrics m;
  const std::size_t n = tr.t.size();
  if (n < 2) return m;
  const double fs = 1.0 / tr.dt_s;
  const std::vector<double> bp = bandpass(tr.rate_true, fs, 2.0, std::min(25.0, 0.4 * fs));
  std::vector<double> on;
  for (std::size_t i = 0; i < n; ++i)
    if (tr.sas_on[i]) on.push_back(bp[i]);
  m.osc_index = rms(on);

  if (tr.input_start_s >= 0) {
    double best = -1;
    for (std::size_t i = 0; i < n; ++i)
      if (tr.t[i] >= tr.input_start_s - 1e-12 && std::fabs(tr.rate_true[i]) > best) {
        best = std::fabs(tr.rate_true[i]);
        m.time_to_peak_s = tr.t[i] - tr.input_start_s;
      }
  }
  std::vector<double> err(n), srate(n - 1);
  for (std::size_t i = 0; i < n; ++i) err[i] = tr.rate_meas[i] - tr.rate_true[i];
  m.rate_rms_error = rms(err);
  for (std::size_t i = 1; i < n; ++i) srate[i - 1] = (tr.surface[i] - tr.surface[i - 1]) / tr.dt_s;
  m.surface_rate_rms = rms(srate);
  if (ideal && ideal->rate_true.size() == n) {
    std::vector<double> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = tr.rate_true[i] - ideal->rate_true[i];
    m.diff_vs_ideal = rms(d);
  }
  m.meas_step = median_distinct_step(tr.rate_meas);
  return m;
}

}  // namespace wtsim::sim
