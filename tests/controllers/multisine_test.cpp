// The orthogonal phase-optimised multisine (controllers/inputs/multisine.cpp; Morelli, AIAA
// 2003-5426). Expectations from the signal's definition, not from the design code:
//  - cosines of distinct harmonics k ≠ l of 1/T are orthogonal over one period, and so are they
//    sampled at n equally spaced points when k + l < n (the discrete sums of e^{i2π(k±l)s/n}
//    vanish): the surfaces' inner products are zero but for rounding;
//  - Parseval: M cosines of amplitude a have rms a √(M/2) whatever their phases, so a signal
//    scaled to peak A has peak factor A / (a √(M/2)); one cosine's is √2 and its relative peak
//    factor (max − min)/(2√2 rms) is 1;
//  - with all phases zero the peak is M a (every cosine at 1 at t = 0): peak factor √(2M), the
//    worst; Schroeder's phases bring it near the square wave's; the design must do no worse.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "controllers/inputs.hpp"

namespace wtsim::controllers {
namespace {

std::vector<double> sample(const MultisineDesign& d, std::size_t j, std::size_t n) {
  std::vector<double> u(n);
  for (std::size_t s = 0; s < n; ++s) u[s] = multisine_value(d, j, d.period_s * double(s) / double(n));
  return u;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

TEST(Multisine, SurfacesAreOrthogonalOverTheRecord) {
  // Band 0.1-2 Hz over T = 10 s: harmonics 1..20, 15 needed for 5 on each of three surfaces.
  const MultisineDesign d = design_multisine({0, 1, 2}, 0.1, 2.0, 5, 0.02, 10.0);
  ASSERT_EQ(d.harmonics.size(), 3u);
  std::set<int> all;
  for (const auto& k : d.harmonics) {
    EXPECT_EQ(k.size(), 5u);
    for (int h : k) {
      EXPECT_GE(h, 1);
      EXPECT_LE(h, 20);
      EXPECT_TRUE(all.insert(h).second) << "harmonic " << h << " on two surfaces";
    }
  }
  const std::size_t n = 4000;  // > 2 × 20: the discrete sums vanish exactly
  std::vector<std::vector<double>> u;
  for (std::size_t j = 0; j < 3; ++j) u.push_back(sample(d, j, n));
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = i + 1; j < 3; ++j) {
      const double rho = dot(u[i], u[j]) / std::sqrt(dot(u[i], u[i]) * dot(u[j], u[j]));
      EXPECT_LT(std::fabs(rho), 1e-12) << "surfaces " << i << " and " << j;
    }
}

TEST(Multisine, PeakIsTheAmplitudeAndPeakFactorFollowsParseval) {
  const double A = 1.0 * 3.14159265358979323846 / 180;
  // The check's case: band 0.2-3 Hz over 5 s holds harmonics 1..15; 12 of them on the elevator.
  const MultisineDesign d = design_multisine({0}, 0.2, 3.0, 12, A, 5.0);
  ASSERT_EQ(d.harmonics[0].size(), 12u);
  const std::vector<double> u = sample(d, 0, 200000);
  double peak = 0, ss = 0;
  for (double v : u) { peak = std::max(peak, std::fabs(v)); ss += v * v; }
  const double rms = std::sqrt(ss / double(u.size()));
  EXPECT_LE(peak, A * (1 + 1e-12));
  EXPECT_GE(peak, A * (1 - 1e-6));  // the grid comes within 1e-6 of the located peak
  const double a = d.harmonic_amplitude[0];
  EXPECT_NEAR(rms, a * std::sqrt(12 / 2.0), 1e-12 * A);            // Parseval
  EXPECT_NEAR(d.peak_factor[0], A / (a * std::sqrt(6.0)), 1e-12);  // as reported
  EXPECT_LT(d.peak_factor[0], std::sqrt(2.0 * 12));                 // better than zero phases
  // Morelli's optimised multisines reach relative peak factors near 1; clipping and re-fit from
  // Schroeder's phases must come within 1.3 (Schroeder alone: about 1.4-1.6 for 12 harmonics).
  EXPECT_LT(relative_peak_factor(u), 1.3);
}

TEST(Multisine, OneHarmonicIsACosineOfPeakFactorRootTwo) {
  const MultisineDesign d = design_multisine({2}, 0.4, 0.5, 1, 0.1, 4.0);  // k = 2 only (1.6-2 over 4 s)
  ASSERT_EQ(d.harmonics[0], std::vector<int>{2});
  EXPECT_NEAR(d.peak_factor[0], std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(relative_peak_factor(sample(d, 0, 1000)), 1.0, 1e-12);
}

TEST(Multisine, TooFewHarmonicsInTheBandAreRefused) {
  // 0.2-3 Hz over 5 s holds 15: 8 per surface on two surfaces needs 16.
  EXPECT_THROW(design_multisine({0, 2}, 0.2, 3.0, 8, 0.01, 5.0), std::invalid_argument);
  EXPECT_NO_THROW(design_multisine({0, 2}, 0.2, 3.0, 7, 0.01, 5.0));
  EXPECT_EQ(multisine_harmonics_in_band(0.2, 3.0, 5.0), 15);
  EXPECT_EQ(multisine_harmonics_in_band(0.0, 0.1, 5.0), 0);  // k >= 1: 0.2 Hz is outside
}

TEST(Multisine, FlownOnTheTickClockAndZeroOutsideItsPeriod) {
  TickClock clk;
  clk.tick_s = 1e-6;
  const Multisine m(design_multisine({0, 1}, 0.2, 3.0, 6, 0.02, 5.0), clk);
  EXPECT_EQ(m.breakpoints(), (std::vector<Tick>{0, 5000000}));
  EXPECT_EQ(m.increments(-1, 0), Eigen::Vector3d::Zero());
  EXPECT_EQ(m.increments(5000000, 0), Eigen::Vector3d::Zero());
  const Eigen::Vector3d v = m.increments(1234567, 0);
  EXPECT_DOUBLE_EQ(v(0), multisine_value(m.design(), 0, 1.234567));
  EXPECT_DOUBLE_EQ(v(1), multisine_value(m.design(), 1, 1.234567));
  EXPECT_EQ(v(2), 0.0);
  EXPECT_EQ(m.own_surface(), 0);
}

}  // namespace
}  // namespace wtsim::controllers
