// Metric definitions against signals with known answers.
#include "sim/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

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
    t.push(ti, r, r + 0.01, 0.1 * ti, true);
    z.push(ti, 0, 0, 0, true);
  }
  t.input_start_s = 1.0;
  const RunMetrics m = compute_metrics(t, &z);
  EXPECT_NEAR(m.time_to_peak_s, 0.0, 1e-12);
  EXPECT_NEAR(m.rate_rms_error, 0.01, 1e-12);
  EXPECT_NEAR(m.surface_rate_rms, 0.1, 1e-9);
  EXPECT_NEAR(m.diff_vs_ideal, 0.5 * std::sqrt(40.0 / 601.0), 1e-12);  // 40 samples of 0.5 in 601
  EXPECT_GT(m.osc_index_transient, 0.0);
  EXPECT_EQ(m.osc_index, -1.0);  // a 3 s record has no 10 s settled window
}

TEST(Metrics, ALongSpilledTraceGivesWhatTheWholeRecordGives) {
  // 1000 s at 200 Hz (200,001 samples, 48 blocks on disk): each streaming metric against the same
  // quantity computed on the whole record in memory by the vector functions (bandpass,
  // median_distinct_step) and plain sums. A quantised, noisy rate; the SAS off for a stretch.
  RunTrace t;
  t.dt_s = 0.005;
  t.input_start_s = 300.0;
  std::vector<double> rate, meas, surf;
  std::vector<unsigned char> on;
  const double lsb = 0.0136;  // [rad/s] 100/128 deg/s
  std::uint64_t x = 12345;
  for (int i = 0; i <= 200000; ++i) {
    const double ti = i * 0.005;
    x = x * 6364136223846793005ull + 1442695040888963407ull;  // LCG: a fixed pseudo-noise
    const double noise = (static_cast<double>(x >> 11) * 0x1.0p-53 - 0.5) * 0.01;
    const double r = 0.2 * std::sin(2 * M_PI * 5.0 * ti) * std::exp(-0.001 * ti) + 0.05 * std::sin(0.3 * ti) + noise;
    const double m = lsb * std::round(r / lsb);
    const bool sas = !(ti > 100 && ti < 200);
    t.push(ti, r, m, 0.01 * std::sin(ti), sas);
    rate.push_back(r); meas.push_back(m); surf.push_back(0.01 * std::sin(ti)); on.push_back(sas);
  }
  ASSERT_EQ(t.size(), rate.size());
  const RunMetrics s = compute_metrics(t, &t);

  const std::vector<double> bp = bandpass(rate, 200.0, 2.0, 25.0);
  double osc = 0, err = 0, sr = 0, best = -1, ttp = -1;
  std::size_t n_on = 0;
  for (std::size_t i = 0; i < rate.size(); ++i) {
    if (on[i]) { osc += bp[i] * bp[i]; ++n_on; }
    err += (meas[i] - rate[i]) * (meas[i] - rate[i]);
    if (i > 0) sr += std::pow((surf[i] - surf[i - 1]) / 0.005, 2);
    const double ti = i * 0.005;
    if (ti >= 300.0 - 1e-12 && std::fabs(rate[i]) > best) { best = std::fabs(rate[i]); ttp = ti - 300.0; }
  }
  EXPECT_NEAR(s.osc_index_transient, std::sqrt(osc / n_on), 1e-12);
  // The index itself is the test axis's settled band RMS (the settled-window tests check that).
  EXPECT_EQ(s.osc_index, s.settled.test_rate_rms);
  EXPECT_GT(s.osc_index, 0.0);
  EXPECT_NEAR(s.rate_rms_error, std::sqrt(err / rate.size()), 1e-12);
  EXPECT_NEAR(s.surface_rate_rms, std::sqrt(sr / (rate.size() - 1)), 1e-12);
  EXPECT_NEAR(s.time_to_peak_s, ttp, 1e-9);
  EXPECT_EQ(s.diff_vs_ideal, 0.0);  // against itself
  EXPECT_NEAR(s.meas_step, median_distinct_step(meas), 1e-15);
  EXPECT_NEAR(s.meas_step, lsb, 1e-9);
}

TEST(Metrics, DistinctValuesBeyondTheCapReportNoStep) {
  // kCap + 1 distinct values: not a quantised signal on any scale the metric resolves.
  DistinctValues many, few;
  for (std::size_t i = 0; i <= DistinctValues::kCap; ++i) many.add(1.0 + 1e-6 * static_cast<double>(i));
  EXPECT_EQ(many.median_step(), 0.0);
  for (int i = 0; i < 100000; ++i) few.add(0.25 * (i % 7));  // 7 levels, 0.25 apart
  EXPECT_NEAR(few.median_step(), 0.25, 1e-15);
}

/// A trace at 200 Hz of `seconds`, the SAS ON throughout unless `off` says otherwise; q = f(t).
template <class Q, class Off>
RunTrace settled_trace(double seconds, Q q, Off off) {
  RunTrace t;
  t.dt_s = 0.005;
  const int n = static_cast<int>(std::lround(seconds / t.dt_s));
  for (int i = 0; i <= n; ++i) {
    const double ti = i * t.dt_s;
    TraceSample s{ti, 0, 0, 0};
    s.pqr[1] = q(ti);
    s.sas_on = off(ti) ? 0 : 1;
    t.push(s);
  }
  return t;
}

/// The amplitude gain of the 0.2-2 Hz band-pass run forward and backward at f: |H_hp|² |H_lp|²,
/// |H|² of a bilinear 2nd-order Butterworth = 1 / (1 + (t/t_c)^±4), t = tan(π f / fs).
double settled_gain(double f, double fs) {
  const double t = std::tan(M_PI * f / fs), tl = std::tan(M_PI * kSettledBandLo_Hz / fs),
               th = std::tan(M_PI * kSettledBandHi_Hz / fs);
  return 1 / (1 + std::pow(t / th, 4)) / (1 + std::pow(tl / t, 4));
}

TEST(SettledMetrics, OneHertzSineInTheBandGivesItsRms) {
  // 1 Hz, amplitude 0.01 rad/s, 20 s with the SAS ON: the window is 3-20 s (17 s), and its RMS
  // is (a/√2)·gain(1 Hz) = 0.94 a/√2, within 2 %: the filter's start and end transients over 17 s.
  const double a = 0.01;
  const RunTrace t = settled_trace(20.0, [&](double ti) { return a * std::sin(2 * M_PI * ti); }, [](double) { return false; });
  const SettledMetrics m = settled_metrics(t);
  EXPECT_NEAR(m.start_s, kSettleAfterOn_s, 1e-9);
  EXPECT_NEAR(m.q_rms, a / std::sqrt(2.0) * settled_gain(1.0, 200), 0.02 * a / std::sqrt(2.0));
  EXPECT_EQ(m.limit_cycle_q, -1) << "not a static OFF->ON case";
}

TEST(SettledMetrics, FiveHertzIsRejectedByTheBand) {
  // 5 Hz is 2.5 times the 2 Hz corner: gain 1/(1 + 2.5^4) ≈ 0.025 (bilinear: a little less);
  // the window's edge transients (a sine cut mid-cycle) add about a third of that, so below 4 %
  // of the unfiltered RMS, against 94 % for 1 Hz.
  const double a = 0.01;
  const RunTrace t = settled_trace(20.0, [&](double ti) { return a * std::sin(2 * M_PI * 5 * ti); }, [](double) { return false; });
  const SettledMetrics m = settled_metrics(t);
  EXPECT_LT(m.q_rms, 0.04 * a / std::sqrt(2.0));
  EXPECT_LT(settled_gain(5.0, 200), 0.03);
}

TEST(SettledMetrics, AWindowShorterThanTenSecondsIsEmpty) {
  // 12 s with the SAS ON: the window 3-12 s is 9 s, too short for 0.2 Hz; 13 s gives exactly 10.
  const auto sine = [](double ti) { return 0.01 * std::sin(2 * M_PI * ti); };
  const auto on = [](double) { return false; };
  EXPECT_EQ(settled_metrics(settled_trace(12.0, sine, on)).q_rms, -1);
  EXPECT_EQ(settled_metrics(settled_trace(12.0, sine, on)).cmd_levels[2], -1);
  EXPECT_GT(settled_metrics(settled_trace(13.0, sine, on)).q_rms, 0);
}

TEST(SettledMetrics, WindowsFollowTheSwitchesAndTheLimitCycleIsRootTwoRms) {
  // SAS OFF 1-12 s, ON after: the OFF window is 11 s and the settled one starts at 15 s. The
  // motion: 0.02 rad/s at 0.5 Hz while OFF, 0.005 after; √2 times the settled RMS is the limit
  // cycle's amplitude (a sine's).
  RunTrace t = settled_trace(
      27.0, [](double ti) { return (ti < 12 ? 0.02 : 0.005) * std::sin(2 * M_PI * 0.5 * ti); },
      [](double ti) { return ti >= 1.0 && ti < 12.0; });
  t.off_on_case = true;
  const SettledMetrics m = settled_metrics(t);
  EXPECT_NEAR(m.start_s, 15.0, 1e-9);
  const double g = settled_gain(0.5, 200);
  EXPECT_NEAR(m.q_off_rms, 0.02 / std::sqrt(2.0) * g, 0.05 * 0.02 / std::sqrt(2.0));
  EXPECT_NEAR(m.q_rms, 0.005 / std::sqrt(2.0) * g, 0.05 * 0.005 / std::sqrt(2.0));
  EXPECT_NEAR(m.limit_cycle_q, std::sqrt(2.0) * m.q_rms, 1e-15);
}

TEST(SettledMetrics, CommandLevelsAndSurfaceRateOfAStaircase) {
  // The rudder command a staircase of 7 levels (0, 0.01, …, 0.06 rad, each held 1 s, then again)
  // in the window; the rudder deflection a ramp of 0.02 rad/s: rate RMS 0.02.
  RunTrace t;
  t.dt_s = 0.005;
  for (int i = 0; i <= 4000; ++i) {
    const double ti = i * t.dt_s;
    TraceSample s{ti, 0, 0, 0};
    s.cmd[2] = 0.01 * (static_cast<int>(ti) % 7);
    s.defl[2] = 0.02 * ti;
    s.sas_on = 1;
    t.push(s);
  }
  const SettledMetrics m = settled_metrics(t);
  EXPECT_EQ(m.cmd_levels[2], 7);
  EXPECT_EQ(m.cmd_levels[0], 1) << "a constant elevator command is one level";
  EXPECT_NEAR(m.surf_rate_rms[2], 0.02, 1e-9);
}

TEST(SettledMetrics, CommandStepWeighsTheStepsThatCarryTheMotionFromTheLastSwitchOn) {
  // SAS OFF 0-2 s: the rudder command jumps between 0 and 0.5 rad every 0.1 s, ending at 0.5;
  // none of it counts, nor the jump to 0 at the switch. ON from 2 s to 12 s: each second ten
  // 0.001 rad quanta up, then one 0.01 rad step down. By hand, per second: Σ Δ² = 10·1e-6 + 1e-4
  // = 1.1e-4 rad², Σ |Δ| = 0.02 rad, so 0.0055 rad (the median step would be the quantum).
  // The elevator command never moves: 0.
  RunTrace t;
  t.dt_s = 0.005;
  double cmd = 0;
  for (int i = 0; i <= 2400; ++i) {
    const double ti = i * t.dt_s;
    TraceSample s{ti, 0, 0, 0};
    s.sas_on = i >= 400 ? 1 : 0;
    if (i < 400) {
      cmd = (i / 20) % 2 ? 0.5 : 0.0;
    } else if (i == 400) {
      cmd = 0;
    } else {
      const int k = (i - 400) % 200;  // 200 samples a second
      if (k > 0 && k <= 100 && k % 10 == 0) cmd += 0.001;
      if (k == 150) cmd -= 0.01;
    }
    s.cmd[2] = cmd;
    t.push(s);
  }
  const SettledMetrics m = settled_metrics(t);
  EXPECT_NEAR(m.cmd_step_on[2], 0.0055, 1e-12);
  EXPECT_EQ(m.cmd_step_on[0], 0.0);
}

TEST(Metrics, AttitudeErrorOverTheRecordTheInputAndTheSettledWindow) {
  // 20 s at 200 Hz. The SAS OFF from 1 s to 4 s with an input from 2 s; the attitude error 0.01 rad
  // to 2 s, 0.04 rad from 2 s to 4 s, then 0.02 rad; one sample of 0.1 rad at 10 s. By hand:
  // peak 0.1; during the input (2 s up to the last OFF sample before 4 s: 400 samples of 0.04)
  // 0.04; the settled window from 4 + 3 = 7 s to 20 s (2601 samples, one of them 0.1) RMS
  // √((2600·0.02² + 0.1²)/2601); the record's, 4001 samples: 400 of 0.01, 400 of 0.04, 3200 of
  // 0.02 and the one of 0.1.
  RunTrace t;
  t.dt_s = 0.005;
  t.input_start_s = 2.0;
  double sum = 0;
  for (int i = 0; i <= 4000; ++i) {
    const double ti = i * t.dt_s;
    TraceSample s{ti, 0, 0, 0};
    s.sas_on = (i >= 200 && i < 800) ? 0 : 1;
    s.att_err = i < 400 ? 0.01 : i < 800 ? 0.04 : i == 2000 ? 0.1 : 0.02;
    sum += s.att_err * s.att_err;
    t.push(s);
  }
  const RunMetrics m = compute_metrics(t, nullptr);
  EXPECT_DOUBLE_EQ(m.att_err_peak, 0.1);
  EXPECT_NEAR(m.att_err_input_rms, 0.04, 1e-15);
  EXPECT_NEAR(m.att_err_settled_rms, std::sqrt((2600 * 0.02 * 0.02 + 0.01) / 2601), 1e-12);
  EXPECT_NEAR(m.att_err_rms, std::sqrt((400 * 1e-4 + 400 * 16e-4 + 3200 * 4e-4 + 0.01) / 4001), 1e-12);
  EXPECT_NEAR(m.att_err_rms, std::sqrt(sum / 4001), 1e-12) << "the same sum, accumulated here";
}

TEST(SettledMetrics, ASpilledWindowGivesWhatTheWholeWindowGives) {
  // 60 s (12,001 samples, past one spill block): the settled q RMS against bandpass() of the
  // window's samples in memory, 0.2-2 Hz.
  const auto q = [](double ti) { return 0.01 * std::sin(2 * M_PI * 0.7 * ti) + 0.004 * std::sin(2 * M_PI * 3.1 * ti + 1); };
  const RunTrace t = settled_trace(60.0, q, [](double) { return false; });
  std::vector<double> w;
  for (int i = 600; i <= 12000; ++i) w.push_back(q(i * 0.005));
  const std::vector<double> y = bandpass(w, 200, kSettledBandLo_Hz, kSettledBandHi_Hz);
  double s = 0;
  for (double v : y) s += v * v;
  EXPECT_NEAR(settled_metrics(t).q_rms, std::sqrt(s / static_cast<double>(y.size())), 1e-12);
}

TEST(Metrics, TransientPeakIsTheControlOffResponse) {
  // The input at 1 s, the SAS OFF 0.8-2 s: the peak counts the OFF samples after the input only,
  // not the larger rate at 3 s with the SAS back ON.
  RunTrace t;
  t.dt_s = 0.005;
  t.input_start_s = 1.0;
  for (int i = 0; i <= 800; ++i) {
    const double ti = i * 0.005;
    t.push(ti, ti < 1.0 ? 0.9 : ti < 2.0 ? 0.3 * std::sin(M_PI * (ti - 1.0)) : 0.5, 0, 0, !(ti >= 0.8 && ti < 2.0));
  }
  EXPECT_NEAR(compute_metrics(t, nullptr).peak_transient, 0.3, 1e-9);
}

TEST(Spill, KeepsOrderForwardAndBackwardAcrossBlocks) {
  Spill<int> s;
  const int n = 3 * static_cast<int>(Spill<int>::kBlock) + 17;
  for (int i = 0; i < n; ++i) s.push(i);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(n));
  int expect = 0;
  s.for_each([&](int v) { EXPECT_EQ(v, expect); ++expect; });
  EXPECT_EQ(expect, n);
  s.for_each_reverse([&](int v) { --expect; EXPECT_EQ(v, expect); });
  EXPECT_EQ(expect, 0);
  Spill<int>::Reader r(s);
  int v = -1, count = 0;
  while (r.next(v)) { EXPECT_EQ(v, count); ++count; }
  EXPECT_EQ(count, n);
}

TEST(Spill, FallsBackToTmpWhenTmpdirCannotTakeTheFile) {
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", "/nonexistent/wtsim-test", 1);
  Spill<double> s;
  for (std::size_t i = 0; i < 2 * Spill<double>::kBlock + 1; ++i) s.push(static_cast<double>(i));
  double sum = 0;
  s.for_each([&](double v) { sum += v; });
  const double n = 2.0 * Spill<double>::kBlock + 1;
  EXPECT_EQ(sum, n * (n - 1) / 2);  // 0 + 1 + … + (n − 1)
  if (old) ::setenv("TMPDIR", saved.c_str(), 1);
  else ::unsetenv("TMPDIR");
}

}  // namespace
}  // namespace wtsim::sim
