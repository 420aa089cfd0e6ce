// The filter-error estimator (sim/analysis/filter_error.hpp) on a linear system whose noise is
// known: x_{k+1} = a x_k + b u_k + w_k, y_k = x_k + v_k, w ~ N(0, q), v ~ N(0, r), θ = (a, b).
// Expectations that do not come from the estimator:
//  - maximum likelihood is consistent and efficient: over many seeds the estimates centre on the
//    truth and their spread matches the Cramér-Rao bound the Fisher information gives (the ratio of
//    the spread to the mean reported standard error within 0.8-1.25 over 200 seeds: the sampling
//    error of a standard deviation from 200 draws is 1/√400 = 5 %);
//  - the steady-state filter of a scalar system: with q and r known the innovation variance is
//    B = P + r, P the positive root of P = a² P r/(P + r) + q, so the estimated r comes back;
//  - pooled records (pool_records) add their Fisher information, M = M₁ + M₂, so the pooled
//    standard error √(M⁻¹)_jj is below either record's alone (M⁻¹ ≤ M₁⁻¹ as M ≥ M₁);
//  - with q = 0 the filter has no gain and the method is output error: the same estimate as a
//    second method, a golden-section search on a with b from linear least squares (the output is
//    b times the unit-gain response, linear in b);
//  - the noise a step collects (discrete_process_noise) against its integral in closed form: a
//    Gauss-Markov state ġ = −g/τ + w of variance σ² (density 2σ²/τ) collects σ²(1 − e^{−2h/τ}); a
//    double integrator ẍ = w of density q collects q [h³/3, h²/2; h²/2, h].
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "sim/analysis/filter_error.hpp"

namespace wtsim::sim {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kA = 0.9, kB = 0.5;
constexpr long kN = 400;

// A deterministic input with power at low and high frequencies: a ±1 pattern of period 37.
double input(long k) { return ((k * 7) % 37) < 18 ? 1.0 : -1.0; }

// A second record's input: a slow ±1 square wave of period 80 (another pattern than input's).
double slow_input(long k) { return (k / 40) % 2 == 0 ? 1.0 : -1.0; }

using Input = double (*)(long);

VectorXd record(double q, double r, std::uint64_t seed, Input u = input, double x0 = 0) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  VectorXd z(kN);
  double x = x0;
  for (long k = 0; k < kN; ++k) {
    z(k) = x + std::sqrt(r) * n(g);
    x = kA * x + kB * u(k) + std::sqrt(q) * n(g);
  }
  return z;
}

/// The record's filter from its known initial state x0.
FilterErrorModel model(const VectorXd& z, double q, Input u = input, double x0 = 0) {
  FilterErrorModel m;
  m.n_outputs = 1;
  m.Q = MatrixXd::Constant(1, 1, q);
  m.predict = [z, u, x0](const VectorXd& th, const MatrixXd& K) {
    VectorXd y(kN);
    double x = x0;
    for (long k = 0; k < kN; ++k) {
      y(k) = x;
      x = th(0) * (x + K(0, 0) * (z(k) - y(k))) + th(1) * u(k);
    }
    return y;
  };
  m.linearise = [](const VectorXd& th, MatrixXd& Phi, MatrixXd& C) {
    Phi = MatrixXd::Constant(1, 1, th(0));
    C = MatrixXd::Identity(1, 1);
  };
  return m;
}

const VectorXd kStart = (VectorXd(2) << 0.8, 0.6).finished();

/// Estimates over seeds against the truth (a, b) and their reported standard errors: the mean
/// within 3.5 standard errors of the mean over the seeds (plus the O(1/N) bias of ML), and the
/// spread over the seeds over the mean reported standard error within 0.8-1.25.
void expect_centred_and_honest(const std::vector<VectorXd>& est, const std::vector<VectorXd>& se) {
  const double seeds = double(est.size());
  for (int j = 0; j < 2; ++j) {
    double mean = 0, mean_se = 0;
    for (std::size_t s = 0; s < est.size(); ++s) { mean += est[s](j) / seeds; mean_se += se[s](j) / seeds; }
    double var = 0;
    for (const VectorXd& e : est) var += (e(j) - mean) * (e(j) - mean) / (seeds - 1);
    const double spread = std::sqrt(var), truth = j == 0 ? kA : kB;
    EXPECT_NEAR(mean, truth, 3.5 * spread / std::sqrt(seeds) + 0.002) << "parameter " << j;
    EXPECT_GT(spread / mean_se, 0.8) << "parameter " << j;
    EXPECT_LT(spread / mean_se, 1.25) << "parameter " << j;
  }
}

TEST(FilterError, SpreadOverSeedsMatchesTheReportedStandardErrors) {
  const double q = 0.04, r = 0.01;  // process noise dominant, as the tunnel's gusts
  const int seeds = 200;
  std::vector<VectorXd> est, se;
  double r_mean = 0;
  for (int s = 0; s < seeds; ++s) {
    const VectorXd z = record(q, r, 1000 + s);
    const FilterErrorFit f = fit_filter_error(model(z, q), z, kStart, {1.0}, 30);
    est.push_back(f.theta);
    se.push_back(f.information.inverse().diagonal().cwiseSqrt());
    r_mean += f.R(0) / seeds;
  }
  expect_centred_and_honest(est, se);
  // R from B = P + r: within 20 % of the truth on average (r is a small part of B here).
  EXPECT_NEAR(r_mean, r, 0.2 * r);
}

TEST(FilterError, PooledRecordsAddTheirInformation) {
  const double q = 0.04, r = 0.01;
  const int seeds = 200;
  constexpr double kX0 = 2.0;  // the second record starts away from rest: its own initial state
  std::vector<VectorXd> est;
  MatrixXd info1 = MatrixXd::Zero(2, 2), info2 = MatrixXd::Zero(2, 2), info_pooled = MatrixXd::Zero(2, 2);
  VectorXd mean_se = VectorXd::Zero(2);
  for (int s = 0; s < seeds; ++s) {
    const VectorXd z1 = record(q, r, 5000 + s), z2 = record(q, r, 9000 + s, slow_input, kX0);
    const FilterErrorFit f1 = fit_filter_error(model(z1, q), z1, kStart, {1.0}, 30);
    const FilterErrorFit f2 = fit_filter_error(model(z2, q, slow_input, kX0), z2, kStart, {1.0}, 30);
    VectorXd z(2 * kN);
    z << z1, z2;
    const FilterErrorFit f = fit_filter_error(pool_records({model(z1, q), model(z2, q, slow_input, kX0)}), z, kStart,
                                              {1.0}, 30);
    const VectorXd v1 = f1.information.inverse().diagonal(), v2 = f2.information.inverse().diagonal();
    const VectorXd v = f.information.inverse().diagonal();
    for (int j = 0; j < 2; ++j) {
      // Smaller than either record's alone, seed by seed.
      EXPECT_LT(v(j), v1(j)) << "seed " << s << ", parameter " << j;
      EXPECT_LT(v(j), v2(j)) << "seed " << s << ", parameter " << j;
    }
    info1 += f1.information / seeds;
    info2 += f2.information / seeds;
    info_pooled += f.information / seeds;
    mean_se += v.cwiseSqrt() / seeds;
    est.push_back(f.theta);
  }
  // The pooled information against the sum of the records' on average over the seeds: it adds
  // exactly at a common θ and innovation variance; the three fits' estimates and variances differ
  // by a few standard errors, 10 % of the scale √(M_ii M_jj) covers that.
  const MatrixXd sum = info1 + info2;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      EXPECT_NEAR(info_pooled(i, j), sum(i, j), 0.1 * std::sqrt(sum(i, i) * sum(j, j))) << "element " << i << j;
  for (int j = 0; j < 2; ++j) {
    double mean = 0;
    for (const VectorXd& e : est) mean += e(j) / seeds;
    double var = 0;
    for (const VectorXd& e : est) var += (e(j) - mean) * (e(j) - mean) / (seeds - 1);
    const double spread = std::sqrt(var), truth = j == 0 ? kA : kB;
    EXPECT_NEAR(mean, truth, 3.5 * spread / std::sqrt(double(seeds)) + 0.002) << "parameter " << j;
    // The spread over 200 seeds against the reported standard error, as for one record.
    EXPECT_GT(spread / mean_se(j), 0.8) << "parameter " << j;
    EXPECT_LT(spread / mean_se(j), 1.25) << "parameter " << j;
  }
}

TEST(FilterError, TheEquationNoiseIsTheLikeliestOfItsCandidates) {
  // The same system with its process noise given only as an equation-noise shape of unit variance
  // and no Q: the factor e on that shape is estimated on a grid, and the true q = e² = 0.04 is the
  // grid's 0.2. Its neighbours are a factor 4 off in variance (ln 4 = 1.39): a seed picks wrong only
  // where its maximum-likelihood ln q misses by more than half of that. The innovation variance B
  // is known from N = 400 samples to √(2/N) = 7 %; q is about two thirds of B here (B = P + r with
  // P ≈ 0.045), so ln q is known to roughly 0.1-0.3, and a miss of 0.69 is a tail beyond 2 σ: at
  // least 80 of 100 seeds pick 0.2, and none the noise-free 0 (a factor ∞ off). With the noise so
  // found, the estimates' spread over the seeds matches their reported standard error as it does
  // with the noise known (0.8-1.25; 100 seeds give the spread to ±7 %). The start θ0 = (0.8, 0.6)
  // is far from the truth, so this also needs the pair chosen again at the estimate: chosen at θ0
  // alone, the model error there makes the likelihood prefer too much noise (1 seed in 100 right).
  const double q = 0.04, r = 0.01;
  const int seeds = 100;
  std::vector<VectorXd> est, se;
  int picked = 0, noise_free = 0;
  for (int s = 0; s < seeds; ++s) {
    const VectorXd z = record(q, r, 3000 + s);
    FilterErrorModel m = model(z, 0.0);
    m.Q_equation = MatrixXd::Identity(1, 1);
    const FilterErrorFit f = fit_filter_error(m, z, kStart, {1.0}, 30, {0.0, 0.1, 0.2, 0.4});
    picked += f.equation_scale == 0.2;
    noise_free += f.equation_scale == 0.0;
    est.push_back(f.theta);
    se.push_back(f.information.inverse().diagonal().cwiseSqrt());
  }
  EXPECT_GE(picked, 80);
  EXPECT_EQ(noise_free, 0);
  expect_centred_and_honest(est, se);
  // Without a shape the candidates are not tried: the old estimator, e = 0.
  const VectorXd z = record(q, r, 3000);
  EXPECT_EQ(fit_filter_error(model(z, q), z, kStart, {1.0}, 30, {0.0, 0.1, 0.2, 0.4}).equation_scale, 0.0);
}

TEST(FilterError, PoolingRefusesRecordsOfDifferentShape) {
  FilterErrorModel a = model(record(0.04, 0.01, 1), 0.04), b = a;
  b.n_outputs = 2;
  EXPECT_THROW(pool_records({}), std::invalid_argument);
  EXPECT_THROW(pool_records({a, b}), std::invalid_argument);
}

/// a on [lo, hi] by golden-section search on the output-error cost, b by least squares given a.
VectorXd output_error_by_search(const VectorXd& z) {
  auto fit_b = [&](double a, double& cost) {
    VectorXd g(kN);  // unit-gain response
    double x = 0;
    for (long k = 0; k < kN; ++k) { g(k) = x; x = a * x + input(k); }
    const double b = g.dot(z) / g.dot(g);
    cost = (z - b * g).squaredNorm();
    return b;
  };
  double lo = 0.5, hi = 0.99;
  const double phi = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double a1 = hi - phi * (hi - lo), a2 = lo + phi * (hi - lo);
    double c1, c2;
    fit_b(a1, c1);
    fit_b(a2, c2);
    if (c1 < c2) hi = a2; else lo = a1;
  }
  const double a = 0.5 * (lo + hi);
  double c;
  const double b = fit_b(a, c);
  return (VectorXd(2) << a, b).finished();
}

TEST(FilterError, WithoutProcessNoiseItIsOutputError) {
  const VectorXd z = record(0.0, 0.01, 7);
  const FilterErrorFit f = fit_filter_error(model(z, 0.0), z, kStart, {1.0}, 50);
  EXPECT_EQ(f.K(0, 0), 0.0);  // P = 0: no gain
  const VectorXd oe = output_error_by_search(z);
  // Gauss-Newton stops when a step gains less than 1e-6 in the per-residual log-likelihood: within
  // 1e-5 of the optimum here, a five-hundredth of the estimates' standard error (about 5e-3).
  EXPECT_NEAR(f.theta(0), oe(0), 1e-5);
  EXPECT_NEAR(f.theta(1), oe(1), 1e-5);
  EXPECT_NEAR(f.theta(0), kA, 0.02);
  EXPECT_NEAR(f.theta(1), kB, 0.05);
}

TEST(DiscreteProcessNoise, AGaussMarkovStateCollectsItsOwnStepVariance) {
  const double sigma = 0.105, tau = 0.0143, h = 0.005;  // [m/s], [s], [s]: the default gust at 35 m/s
  const MatrixXd A = MatrixXd::Constant(1, 1, -1 / tau), W = MatrixXd::Constant(1, 1, 2 * sigma * sigma / tau);
  const double expected = sigma * sigma * (1 - std::exp(-2 * h / tau));
  EXPECT_NEAR(discrete_process_noise(A, W, h)(0, 0), expected, 1e-12 * expected);
}

TEST(DiscreteProcessNoise, ADoubleIntegratorCollectsTheClosedFormIntegral) {
  const double q = 0.3, h = 0.01;
  MatrixXd A = MatrixXd::Zero(2, 2), W = MatrixXd::Zero(2, 2);
  A(0, 1) = 1;
  W(1, 1) = q;
  const MatrixXd Q = discrete_process_noise(A, W, h);
  // ∫₀ʰ [s; 1] q [s 1] ds: the position, which the noise reaches only through the velocity, gets
  // q h³/3; without the integral through the dynamics it would get nothing.
  EXPECT_NEAR(Q(0, 0), q * h * h * h / 3, 1e-12 * q * h * h * h);
  EXPECT_NEAR(Q(0, 1), q * h * h / 2, 1e-12 * q * h * h);
  EXPECT_NEAR(Q(1, 0), q * h * h / 2, 1e-12 * q * h * h);
  EXPECT_NEAR(Q(1, 1), q * h, 1e-12 * q * h);
}

}  // namespace
}  // namespace wtsim::sim
