// Metric definitions against signals with known answers.
#include "sim/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace wtsim::sim {
namespace {

TEST(Metrics, BandpassOfASineHasTheAnalyticGain) {
  // A 2nd-order Butterworth by the bilinear transform has |H_lp(f)|² = 1 / (1 + (t/t_c)^4) and
  // |H_hp(f)|² = 1 / (1 + (t_c/t)^4), t = tan(π f / fs). Run forward and backward, the amplitude
  // gain is |H_lp|² |H_hp|², so the RMS of A sin(2π f t) is A/√2 times that.
  const double fs = 200, A = 1.5;
  for (double f : {5.0, 10.0, 20.0}) {
    std::vector<double> x(4000);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = A * std::sin(2 * M_PI * f * i / fs);
    const std::vector<double> y = bandpass(x, fs, 2.0, 25.0);
    double s = 0;
    int n = 0;
    for (std::size_t i = 1000; i < 3000; ++i) { s += y[i] * y[i]; ++n; }  // away from both ends
    const double t = std::tan(M_PI * f / fs), tl = std::tan(M_PI * 2.0 / fs), th = std::tan(M_PI * 25.0 / fs);
    const double gain = 1 / (1 + std::pow(t / th, 4)) / (1 + std::pow(tl / t, 4));
    EXPECT_NEAR(std::sqrt(s / n), A / std::sqrt(2.0) * gain, 2e-3 * A) << "f = " << f << " Hz";
  }
}

TEST(Metrics, BandpassRejectsASlowDrift) {
  // 0.1 Hz is 20 times below the 2 Hz corner: |H_hp|² = 1/(1 + 20^4) ≈ 6e-6.
  std::vector<double> x(4000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * 0.1 * i / 200.0);
  const std::vector<double> y = bandpass(x, 200, 2.0, 25.0);
  double m = 0;
  for (std::size_t i = 1000; i < 3000; ++i) m = std::max(m, std::fabs(y[i]));
  EXPECT_LT(m, 1e-4);
}

TEST(Metrics, StaircaseStep) {
  // A ramp quantised to 0.78125 (100/128): the distinct values are multiples of it.
  std::vector<double> x;
  for (int i = 0; i < 1000; ++i) x.push_back(std::round(0.01 * i / 0.78125) * 0.78125);
  EXPECT_NEAR(median_distinct_step(x), 0.78125, 1e-12);
  EXPECT_EQ(median_distinct_step(std::vector<double>(10, 3.0)), 0.0);
}

TEST(Metrics, RunMetricsOfAKnownTrace) {
  // Rate 0 before t = 1 s, then a 0.5 rad/s step held 0.2 s; measured = true + 0.01; surface a ramp
  // of 0.1 rad/s. Expect: peak 0.2 s after... the step starts at the input, time_to_peak = 0;
  // rate error RMS 0.01; surface rate RMS 0.1; difference from a zero "ideal" = RMS of the step.
  RunTrace t, z;
  t.dt_s = z.dt_s = 0.005;
  for (int i = 0; i <= 600; ++i) {
    const double ti = i * 0.005;
    const double r = (ti >= 1.0 && ti < 1.2) ? 0.5 : 0.0;
    t.t.push_back(ti); t.rate_true.push_back(r); t.rate_meas.push_back(r + 0.01); t.surface.push_back(0.1 * ti);
    t.sas_on.push_back(1);
    z.t.push_back(ti); z.rate_true.push_back(0); z.rate_meas.push_back(0); z.surface.push_back(0); z.sas_on.push_back(1);
  }
  t.input_start_s = 1.0;
  const RunMetrics m = compute_metrics(t, &z);
  EXPECT_NEAR(m.time_to_peak_s, 0.0, 1e-12);
  EXPECT_NEAR(m.rate_rms_error, 0.01, 1e-12);
  EXPECT_NEAR(m.surface_rate_rms, 0.1, 1e-9);
  EXPECT_NEAR(m.diff_vs_ideal, 0.5 * std::sqrt(40.0 / 601.0), 1e-12);  // 40 samples of 0.5 in 601
  EXPECT_GT(m.osc_index, 0.0);
}

}  // namespace
}  // namespace wtsim::sim
