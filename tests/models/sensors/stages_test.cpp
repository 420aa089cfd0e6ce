// Measurement-chain stages (models/sensors/stages.hpp): misalignment and bias through the eq. 15
// compensation, quantisation, zero-order hold, analog low-pass filters, noise and drift
// statistics and the serial-line delay. Every expectation is derived here, by hand, from an
// analytic transfer function or from a statistics law, never from the code under test.
#include "models/sensors/stages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "models/sensors/suite.hpp"

namespace wtsim::models::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;  // [rad] one degree

const TickClock kClock{1e-6};  // 1 µs per tick

Vec vec1(double x) { return Vec::Constant(1, x); }

Vec vec3(double x, double y, double z) {
  Vec v(3);
  v << x, y, z;
  return v;
}

// Table 3 (SEED-DIGEST sec. 4): F in V per (deg/s), Δ in V.
Mat table3_F() {
  Mat F(3, 3);
  F << 0.0527, -0.0005, -0.0001,
      -0.0006, -0.0509, -0.0001,
      -0.0005, -0.0003, 0.0504;
  return F;
}
Vec table3_delta() { return vec3(0.426, 0.177, 0.192); }

// The three stages of eq. 13 and eq. 15: the gyros' misalignment and scale (M = F / 0.05, no
// bias), a D/A of 0.05 V per (deg/s) = 0.05·180/π V per (rad/s) with Table 3's offsets, and the
// computer's compensation C = (π/180)·F⁺ after subtracting Δ.
ErrorModelParams misalignment() {
  ErrorModelParams e;
  e.M = table3_F() / 0.05;
  e.bias = Vec::Zero(3);
  return e;
}
OutputParams dac() {
  OutputParams o;
  o.dac_V_per_unit = Vec::Constant(3, 0.05 / kDeg);
  o.dac_offset_V = table3_delta();
  return o;
}
ComputerInputParams compensation() {
  ComputerInputParams c;
  c.C = kDeg * table3_F().completeOrthogonalDecomposition().pseudoInverse();
  c.offset = table3_delta();
  return c;
}

// ---------------------------------------------------------------------------------------------
// 3. Misalignment and bias through compensation.

TEST(Compensation, DacVoltagesFollowEquation13) {
  // A 10 deg/s rate about x: λ = F·(10, 0, 0) + Δ = 10·(0.0527, −0.0006, −0.0005) + Δ
  //   = (0.527 + 0.426, −0.006 + 0.177, −0.005 + 0.192) = (0.953, 0.171, 0.187) V.
  auto em = make_stage(misalignment(), kClock, 1);
  auto out = make_stage(dac(), kClock, 2);
  const StageContext ctx;
  const Vec w = vec3(10 * kDeg, 0, 0);
  em->initialise(w, ctx);
  out->initialise(em->out(), ctx);
  em->step(0, w, ctx);
  out->step(0, em->out(), ctx);
  EXPECT_NEAR(out->out()(0), 0.953, 1e-12) << "X gyro voltage";
  EXPECT_NEAR(out->out()(1), 0.171, 1e-12) << "Y gyro voltage";
  EXPECT_NEAR(out->out()(2), 0.187, 1e-12) << "Z gyro voltage";
}

TEST(Compensation, Equation15InvertsEquation13) {
  // v = 0.05·(180/π)·(F/0.05)·ω + Δ = (180/π) F ω + Δ, then (π/180) F⁻¹ (v − Δ) = ω exactly;
  // only rounding remains (|F⁻¹| ≈ 20, volts ≈ 1: ~1e-14 rad/s), so 1e-9 rad/s is generous.
  ChainParams cp;
  cp.quantity = ChainQuantity::rate;
  cp.stages = {misalignment(), dac(), compensation()};
  Chain chain(cp, kClock, 7);
  const StageContext ctx;
  const std::vector<Vec> rates = {vec3(0.1, 0, 0), vec3(0, -0.2, 0), vec3(0, 0, 0.3),
                                  vec3(0.05, -0.17, 0.6), vec3(-1.2, 0.8, -0.4)};
  chain.initialise_raw(rates[0], ctx);
  Tick k = 0;
  for (const Vec& w : rates) {
    chain.update_raw(k, w, ctx);
    k += 1000;
    ASSERT_EQ(chain.out().size(), 3);
    EXPECT_NEAR(chain.out()(0), w(0), 1e-9) << "p recovered, input " << w.transpose();
    EXPECT_NEAR(chain.out()(1), w(1), 1e-9) << "q recovered, input " << w.transpose();
    EXPECT_NEAR(chain.out()(2), w(2), 1e-9) << "r recovered, input " << w.transpose();
  }
}

// ---------------------------------------------------------------------------------------------
// 4. Quantisation.

TEST(Quantizer, EightBitSignMagnitudeOverHundredDegPerSecond) {
  // 8 bits, 7 of magnitude: lsb = 100 deg/s / 2^7 = 0.78125 deg/s (memo sec. 3.3 (1)).
  const QuantizerParams q = quantizer_from_bits(8, 100 * kDeg, Coding::sign_magnitude, Rounding::nearest);
  EXPECT_NEAR(q.lsb / kDeg, 0.78125, 1e-12) << "lsb [deg/s]";
  // Nearest: 10 / 0.78125 = 12.8 → 13 lsb = 10.15625 deg/s; −10 → −13 lsb.
  EXPECT_NEAR(quantize(q, 10 * kDeg) / kDeg, 10.15625, 1e-12) << "+10 deg/s rounded";
  EXPECT_NEAR(quantize(q, -10 * kDeg) / kDeg, -10.15625, 1e-12) << "−10 deg/s rounded";
  // 0.3 / 0.78125 = 0.384 → 0; 0.5 / 0.78125 = 0.64 → 1 lsb.
  EXPECT_EQ(quantize(q, 0.3 * kDeg), 0.0) << "0.3 deg/s rounds to zero";
  EXPECT_NEAR(quantize(q, 0.5 * kDeg) / kDeg, 0.78125, 1e-12) << "0.5 deg/s rounds to one lsb";
  // 99.5 / 0.78125 = 127.36 → 127 lsb = 99.21875 deg/s, the largest code.
  EXPECT_NEAR(quantize(q, 99.5 * kDeg) / kDeg, 99.21875, 1e-12) << "99.5 deg/s";
  // Sign-magnitude is symmetric: ±127 lsb are the extremes (±100 deg/s would need code 128).
  EXPECT_NEAR(quantize(q, 100 * kDeg) / kDeg, 99.21875, 1e-12) << "+100 deg/s clipped";
  EXPECT_NEAR(quantize(q, 150 * kDeg) / kDeg, 99.21875, 1e-12) << "+150 deg/s clipped";
  EXPECT_NEAR(quantize(q, -150 * kDeg) / kDeg, -99.21875, 1e-12) << "−150 deg/s clipped";
}

TEST(Quantizer, TwosComplementHasOneMoreNegativeCode) {
  // Same lsb; codes −128..+127: −128 lsb = −100 deg/s, +127 lsb = 99.21875 deg/s.
  const QuantizerParams q = quantizer_from_bits(8, 100 * kDeg, Coding::twos_complement, Rounding::nearest);
  EXPECT_NEAR(q.lsb / kDeg, 0.78125, 1e-12) << "lsb [deg/s]";
  EXPECT_NEAR(quantize(q, -100 * kDeg) / kDeg, -100.0, 1e-12) << "−100 deg/s is code −128";
  EXPECT_NEAR(quantize(q, -150 * kDeg) / kDeg, -100.0, 1e-12) << "−150 deg/s clipped to −128 lsb";
  EXPECT_NEAR(quantize(q, 150 * kDeg) / kDeg, 99.21875, 1e-12) << "+150 deg/s clipped to +127 lsb";
}

TEST(Quantizer, TruncateRoundsTowardZero) {
  // 12.8 lsb → 12 lsb = 9.375 deg/s; −12.8 → −12 lsb; 0.64 → 0.
  const QuantizerParams q = quantizer_from_bits(8, 100 * kDeg, Coding::sign_magnitude, Rounding::truncate);
  EXPECT_NEAR(quantize(q, 10 * kDeg) / kDeg, 9.375, 1e-12) << "+10 deg/s truncated";
  EXPECT_NEAR(quantize(q, -10 * kDeg) / kDeg, -9.375, 1e-12) << "−10 deg/s truncated";
  EXPECT_EQ(quantize(q, 0.5 * kDeg), 0.0) << "0.5 deg/s truncated to zero";
}

// ---------------------------------------------------------------------------------------------
// 5. Hold period.

TEST(OutputStage, HoldsForExactlyItsPeriod) {
  // 5 ms at 1 µs per tick = 5000 ticks. The input is a ramp x(k) = k·1e-6 updated every tick; the
  // output must be x(5000·⌊k/5000⌋): it changes at k = 5000, 10000, 15000, 20000 and nowhere else.
  OutputParams o;
  o.period_s = 5e-3;
  auto s = make_stage(o, kClock, 3);
  ASSERT_EQ(s->period(), 5000) << "period in ticks";
  const StageContext ctx;
  s->initialise(vec1(0), ctx);
  std::vector<Tick> changes;
  int wrong = 0;
  double last = s->out()(0);
  for (Tick k = 0; k <= 20000; ++k) {
    s->step(k, vec1(k * 1e-6), ctx);
    const double y = s->out()(0);
    if (y != last) changes.push_back(k);
    if (y != (k / 5000) * 5000 * 1e-6) ++wrong;
    last = y;
  }
  EXPECT_EQ(changes, (std::vector<Tick>{5000, 10000, 15000, 20000})) << "ticks at which the output changes";
  EXPECT_EQ(wrong, 0) << "ticks whose output is not the ramp sampled at the last multiple of 5000";
}

TEST(OutputStage, HoldOnACoarserClock) {
  // The same 5 ms on a 10 µs clock is 500 ticks.
  OutputParams o;
  o.period_s = 5e-3;
  auto s = make_stage(o, TickClock{1e-5}, 3);
  EXPECT_EQ(s->period(), 500) << "period in ticks at 10 µs per tick";
}

TEST(OutputStage, PeriodThatIsNotAWholeNumberOfTicksIsRejected) {
  // 2.5 µs on a 1 µs clock is 2.5 ticks.
  OutputParams o;
  o.period_s = 2.5e-6;
  EXPECT_THROW(make_stage(o, kClock, 3), std::invalid_argument) << "2.5-tick period";
}

// ---------------------------------------------------------------------------------------------
// 6. Analog filter.

std::complex<double> frequency_response(const StateSpace& ss, double f_hz) {
  // H(jω) = C (jωI − A)⁻¹ B.
  const long n = ss.A.rows();
  const std::complex<double> jw(0, 2 * kPi * f_hz);
  const Eigen::MatrixXcd M = jw * Eigen::MatrixXcd::Identity(n, n) - ss.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(ss.B.cast<std::complex<double>>());
  return (ss.C.cast<std::complex<double>>() * x)(0);
}

double wrap(double a) { return std::remainder(a, 2 * kPi); }

// 4th-order Butterworth, textbook polynomial in s' = s/ω_c:
//   s'^4 + a1 s'^3 + a2 s'^2 + a1 s' + 1, a1 = 2(cos π/8 + cos 3π/8) = 2.6131259297527530,
//   a2 = 2 + √2 (the product of the two conjugate pole pairs s'^2 + 2 cos(π/8) s' + 1 and
//   s'^2 + 2 cos(3π/8) s' + 1).
std::complex<double> butterworth4(double f_over_fc) {
  const double a1 = 2.6131259297527530, a2 = 2 + std::sqrt(2.0);
  const std::complex<double> s(0, f_over_fc);
  return 1.0 / (s * s * s * s + a1 * s * s * s + a2 * s * s + a1 * s + 1.0);
}

// 2nd-order Bessel: H(s) = 3 / (s'^2 + 3 s' + 3), s' = s/ω0. |H(jw')|² = 9/(w'^4 + 3w'^2 + 9), equal
// to 1/2 when w'^4 + 3w'^2 − 9 = 0: w'^2 = 3(√5 − 1)/2, w' = 1.3616541287 at the cutoff, so
// ω0 = ω_c / 1.3616541287.
std::complex<double> bessel2(double f_over_fc) {
  const double w3 = std::sqrt(3 * (std::sqrt(5.0) - 1) / 2);
  const std::complex<double> s(0, f_over_fc * w3);
  return 3.0 / (s * s + 3.0 * s + 3.0);
}

TEST(Lowpass, ButterworthFourthOrderTenHertz) {
  const StateSpace ss = lowpass(FilterFamily::butterworth, 4, 10);
  // |H| = 1/√(1 + (f/fc)^8): 1/√2 at the cutoff, 1/√(1 + 1/256) at 5 Hz, 1/√257 at 20 Hz.
  EXPECT_NEAR(std::abs(frequency_response(ss, 10)), 1 / std::sqrt(2.0), 1e-9) << "|H| at 10 Hz (cutoff)";
  EXPECT_NEAR(std::abs(frequency_response(ss, 5)), 1 / std::sqrt(1 + 1.0 / 256), 1e-9) << "|H| at 5 Hz";
  EXPECT_NEAR(std::abs(frequency_response(ss, 20)), 1 / std::sqrt(257.0), 1e-9) << "|H| at 20 Hz";
  EXPECT_NEAR(std::abs(frequency_response(ss, 0)), 1.0, 1e-12) << "DC gain";
  // Phase at the cutoff: −n·π/4 = −π (each of the 4 poles contributes −π/4 on average; the
  // polynomial at s' = j is 1 − a2 + 1 + j(a1 − a1) = −√2, real negative).
  EXPECT_NEAR(wrap(std::arg(frequency_response(ss, 10)) - kPi), 0.0, 1e-9) << "arg H at 10 Hz";
  EXPECT_NEAR(wrap(std::arg(frequency_response(ss, 5)) - std::arg(butterworth4(0.5))), 0.0, 1e-9)
      << "arg H at 5 Hz against the textbook polynomial";
}

TEST(Lowpass, BesselSecondOrderFiftyHertz) {
  const StateSpace ss = lowpass(FilterFamily::bessel, 2, 50);
  EXPECT_NEAR(std::abs(frequency_response(ss, 0)), 1.0, 1e-12) << "DC gain";
  // At the cutoff |H| = 1/√2 by definition of the −3 dB frequency.
  EXPECT_NEAR(std::abs(frequency_response(ss, 50)), 1 / std::sqrt(2.0), 1e-9) << "|H| at 50 Hz (cutoff)";
  EXPECT_NEAR(wrap(std::arg(frequency_response(ss, 50)) - std::arg(bessel2(1.0))), 0.0, 1e-9)
      << "arg H at 50 Hz";
  // At 10 Hz, w' = 0.2·1.36165 = 0.27233: |H| = 3/√((3 − w'^2)^2 + 9w'^2) = 0.98757,
  // arg H = −atan2(3w', 3 − w'^2) = −atan(0.81699/2.92584) = −0.27230 rad.
  EXPECT_NEAR(std::abs(frequency_response(ss, 10)), std::abs(bessel2(0.2)), 1e-9) << "|H| at 10 Hz";
  EXPECT_NEAR(wrap(std::arg(frequency_response(ss, 10)) - std::arg(bessel2(0.2))), 0.0, 1e-9)
      << "arg H at 10 Hz";
}

TEST(Lowpass, HandValuesOfTheAnalyticBessel) {
  // Guards the helper above against a slip: the numbers in its comment.
  EXPECT_NEAR(std::abs(bessel2(1.0)), 1 / std::sqrt(2.0), 1e-12) << "analytic |H| at cutoff";
  EXPECT_NEAR(std::abs(bessel2(0.2)), 0.98757, 1e-5) << "analytic |H| at 0.2 fc";
  EXPECT_NEAR(std::arg(bessel2(0.2)), -0.27230, 1e-5) << "analytic arg H at 0.2 fc";
}

struct SineFit { double amplitude, phase; };

// Drives an Analog stage with sin(2π f t) sampled every period and fits a sin + b cos + c to the
// output over the last `fit_s` seconds (a whole number of cycles).
SineFit drive_analog(const AnalogParams& p, double f, double run_s, double fit_s) {
  auto s = make_stage(p, kClock, 11);
  const Tick P = s->period();
  const double T = p.period_s;
  const StageContext ctx;
  s->initialise(vec1(0), ctx);
  const long n = std::lround(run_s / T), n_fit = std::lround(fit_s / T);
  Eigen::MatrixXd A(n_fit, 3);  // the fit is thousands of rows: not the chains' fixed-capacity Mat
  Eigen::VectorXd y(n_fit);
  for (long i = 0; i <= n; ++i) {
    const double t = i * T;
    s->step(i * P, vec1(std::sin(2 * kPi * f * t)), ctx);
    const long r = i - (n + 1 - n_fit);
    if (r >= 0) {
      A(r, 0) = std::sin(2 * kPi * f * t);
      A(r, 1) = std::cos(2 * kPi * f * t);
      A(r, 2) = 1;
      y(r) = s->out()(0);
    }
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(y);
  // a sin ωt + b cos ωt = A sin(ωt + φ), A cos φ = a, A sin φ = b.
  return {std::hypot(c(0), c(1)), std::atan2(c(1), c(0))};
}

// The ZOH discretisation sees the sampled input held over each period: its transfer function
// (1 − e^(−sT))/(sT) = e^(−sT/2)·sin(ωT/2)/(ωT/2) — half a period of delay, and an amplitude
// factor 1 − (ωT)^2/24 ≈ 1 − 7e-6 at 10 Hz, T = 0.2 ms (negligible). The images at 10 Hz ± n·5 kHz
// are attenuated by the filter to < 1e-8. So the sampled output is
//   |H(j2π·10)| sin(ωt + arg H − ωT/2),  ωT/2 = 2π·10·1e-4 = 6.28e-3 rad.
// The phase tolerance, 1e-3 rad, is tighter than the 0.01 rad of the brief so that forgetting the
// half period would fail; amplitude within 1 %.
TEST(AnalogStage, ButterworthSineResponseMatchesH) {
  AnalogParams p;
  p.family = FilterFamily::butterworth;
  p.order = 4;
  p.cutoff_hz = 10;
  p.period_s = 2e-4;
  // Slowest pole: Re = −ω_c sin(π/8) = −24 1/s; after 1 s the transient is e^−24 ≈ 4e-11.
  const SineFit fit = drive_analog(p, 10, 2.0, 1.0);
  const double f = 10, T = 2e-4, half_period = kPi * f * T;
  const std::complex<double> H = butterworth4(1.0);  // 1/√2 at −π
  EXPECT_NEAR(fit.amplitude / std::abs(H), 1.0, 0.01) << "amplitude relative to |H(j2π·10)|";
  EXPECT_NEAR(wrap(fit.phase - (std::arg(H) - half_period)), 0.0, 1e-3) << "phase against arg H − ωT/2";
}

TEST(AnalogStage, BesselSineResponseMatchesH) {
  AnalogParams p;
  p.family = FilterFamily::bessel;
  p.order = 2;
  p.cutoff_hz = 50;
  p.period_s = 2e-4;
  // Poles at ω0(−1.5 ± j0.866), ω0 = 2π·50/1.3617 = 231 rad/s: decay 346 1/s, gone within 0.1 s.
  const SineFit fit = drive_analog(p, 10, 1.5, 1.0);
  const double f = 10, T = 2e-4, half_period = kPi * f * T;
  const std::complex<double> H = bessel2(0.2);  // 0.98757 at −0.27230 rad
  EXPECT_NEAR(fit.amplitude / std::abs(H), 1.0, 0.01) << "amplitude relative to |H(j2π·10)|";
  EXPECT_NEAR(wrap(fit.phase - (std::arg(H) - half_period)), 0.0, 1e-3) << "phase against arg H − ωT/2";
}

// ---------------------------------------------------------------------------------------------
// 7. Noise and drift statistics.

std::vector<double> run_error_model(const ErrorModelParams& e, long n, std::uint64_t seed) {
  auto s = make_stage(e, kClock, seed);
  const Tick P = s->period();
  const StageContext ctx;
  const Vec zero = vec1(0);
  s->initialise(zero, ctx);
  std::vector<double> y(n);
  for (long i = 0; i < n; ++i) {
    s->step((i + 1) * P, zero, ctx);
    y[i] = s->out()(0);
  }
  return y;
}

double mean(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  return m / x.size();
}

double variance(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / (x.size() - 1);
}

double autocorrelation(const std::vector<double>& x, long lag) {
  const double m = mean(x);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    den += (x[i] - m) * (x[i] - m);
    if (i + lag < x.size()) num += (x[i] - m) * (x[i + lag] - m);
  }
  return num / den;
}

TEST(ErrorModelNoise, WhiteNoiseVarianceIsDensitySquaredOverPeriod) {
  // σ² = N²/T: a density N [unit/√Hz] is IEEE Std 952's angle-random-walk coefficient (the mean
  // over T of the rate has σ = N/√T), not the one-sided reading σ = N·√(fs/2) = N/√(2T), which
  // would give half this variance. With n = 20000 independent samples the sample variance has
  // relative standard deviation √(2/n) = 1 %, so 5 % is a 5σ band (and excludes the factor 2).
  const double N = 0.002;  // [rad/s/√Hz]
  for (double T : {1e-3, 5e-3}) {
    ErrorModelParams e;
    e.M = Mat::Identity(1, 1);
    e.noise_density = vec1(N);
    e.period_s = T;
    const std::vector<double> y = run_error_model(e, 20000, 101);
    EXPECT_NEAR(variance(y) / (N * N / T), 1.0, 0.05) << "white-noise variance / (N²/T) at T = " << T;
  }
}

TEST(AnalogNoise, LineNoiseVarianceIsDensitySquaredOverStep) {
  // The analog line's noise follows the same convention: σ = N/√T per step of period T. An
  // unfiltered line at a constant zero input: its output is the noise alone. 20000 samples: the
  // sample variance is within 5 % (5σ, as above) at two steps, 1 ms and 5 ms.
  const double N = 3.0e-6;  // [V/√Hz] the default config's line noise
  for (double T : {1e-3, 5e-3}) {
    AnalogParams a;
    a.noise_V_rtHz = N;
    a.period_s = T;
    auto s = make_stage(a, kClock, 202);
    const Tick P = s->period();
    const StageContext ctx;
    const Vec zero = vec1(0);
    s->initialise(zero, ctx);
    std::vector<double> y(20000);
    for (long i = 0; i < static_cast<long>(y.size()); ++i) {
      s->step((i + 1) * P, zero, ctx);
      y[static_cast<std::size_t>(i)] = s->out()(0);
    }
    EXPECT_NEAR(variance(y) / (N * N / T), 1.0, 0.05) << "line-noise variance / (N²/T) at T = " << T;
  }
}

TEST(ErrorModelNoise, GaussMarkovStationaryVarianceAndCorrelationTime) {
  // A first-order Gauss-Markov bias has variance σ² and autocorrelation e^(−|lag|/τ) whatever the
  // sample period. Record D = 100 s, τ = 20 ms (lag τ = 20 samples at 1 ms, 4 at 5 ms).
  // Sample variance: relative s.d. ≈ √(2τ/D) = 2 %, so 10 % is 5σ. Lag-τ autocorrelation:
  // Bartlett's formula for an AR(1) gives var ≈ (τ/D)(1 − 3e^−2) = 1.2e-4, s.d. 0.011, so
  // ±0.04 (≈ 10 % of e^−1) is about 3.6σ.
  const double sigma = 0.01, tau = 0.02, D = 100;
  for (double T : {1e-3, 5e-3}) {
    ErrorModelParams e;
    e.M = Mat::Identity(1, 1);
    e.gm_sigma = vec1(sigma);
    e.gm_tau_s = vec1(tau);
    e.period_s = T;
    const std::vector<double> y = run_error_model(e, std::lround(D / T), 202);
    EXPECT_NEAR(variance(y) / (sigma * sigma), 1.0, 0.10) << "Gauss-Markov variance / σ² at T = " << T;
    EXPECT_NEAR(autocorrelation(y, std::lround(tau / T)), std::exp(-1.0), 0.04)
        << "Gauss-Markov autocorrelation at lag τ, T = " << T;
  }
}

TEST(ErrorModelNoise, RandomWalkVarianceGrowsAsDensitySquaredTimesTime) {
  // b(t) is a sum of t/T independent increments of variance K²T: Var b(t) = K² t. The mean of
  // b(10 s)² over n seeds has relative s.d. √(2/n); n = 1000 makes that 4.5 %, so 15 % is 3.3σ
  // (200 seeds would make 15 % only a 1.5σ band). Also checked at t = 2.5 s (linear growth).
  const double K = 0.003, t1 = 2.5, t2 = 10;
  const int seeds = 1000;
  for (double T : {1e-3, 5e-3}) {
    ErrorModelParams e;
    e.M = Mat::Identity(1, 1);
    e.random_walk = vec1(K);
    e.period_s = T;
    const long n1 = std::lround(t1 / T), n2 = std::lround(t2 / T);
    double s1 = 0, s2 = 0;
    for (int s = 0; s < seeds; ++s) {
      const std::vector<double> y = run_error_model(e, n2, 1000 + s);
      s1 += y[n1 - 1] * y[n1 - 1];
      s2 += y[n2 - 1] * y[n2 - 1];
    }
    EXPECT_NEAR(s1 / seeds / (K * K * t1), 1.0, 0.15) << "random-walk E[b²] / K²t at t = 2.5 s, T = " << T;
    EXPECT_NEAR(s2 / seeds / (K * K * t2), 1.0, 0.15) << "random-walk E[b²] / K²t at t = 10 s, T = " << T;
  }
}

// ---------------------------------------------------------------------------------------------
// 8. Serial line.

TEST(SerialStage, FrameArrivesExactlyOneLatencyLater) {
  // 8 bytes × 10 bits / 9600 baud = 8.3333 ms → 8333 ticks of 1 µs (nearest).
  SerialParams sp;
  sp.baud = 9600;
  sp.bytes_per_frame = 8;
  sp.bits_per_byte = 10;
  auto s = make_stage(sp, kClock, 5);
  EXPECT_EQ(s->latency(), 8333) << "latency [ticks]";
  const StageContext ctx;
  s->initialise(vec1(1.0), ctx);
  const Tick k0 = 1000, arrival = k0 + 8333;
  Tick first_new = -1;
  int wrong = 0;
  for (Tick k = 0; k <= arrival + 100; ++k) {
    s->step(k, vec1(k < k0 ? 1.0 : 2.0), ctx);
    const double expected = k < arrival ? 1.0 : 2.0;
    if (s->out()(0) != expected) ++wrong;
    if (first_new < 0 && s->out()(0) == 2.0) first_new = k;
  }
  EXPECT_EQ(first_new, arrival) << "first tick showing the new value";
  EXPECT_EQ(wrong, 0) << "ticks with the wrong value around the change";
}

// Traits (models/sensors/stage.hpp), read through the StageParams visitors.
TEST(StageTraits, SerialFrameIsItsTransitAndNothingElse) {
  // 8 bytes of 10 bits at 9600 baud: 80 / 9600 s on the line, no hold, no latency, no filter.
  SerialParams sp;
  const StageParams p = sp;
  const StageTiming t = timing_of(p);
  EXPECT_DOUBLE_EQ(t.transit_s, 80 / 9600.0) << "transit [s]";
  EXPECT_EQ(t.hold_s, 0) << "hold [s]";
  EXPECT_EQ(t.latency_s, 0) << "latency [s]";
  const LinearDynamics d = linear_dynamics_of(p);
  EXPECT_DOUBLE_EQ(d.transit_s, 80 / 9600.0) << "loop-model transit [s]";
  EXPECT_FALSE(d.filter.has_value()) << "loop-model filter";
  EXPECT_STREQ(type_name(p), "serial");
}

TEST(StageTraits, OutputRetimesItsBitsAndPeriodAndSaysItIsTheOutput) {
  // 8 bits over ±100 deg/s, 5 ms update, 5 ms latency, retimed to 12 bits at 1 ms: LSB 100/2^11
  // deg/s, period and latency 1 ms. The same output given by an LSB has no range to requantise.
  OutputParams o;
  o.quantizer = quantizer_from_bits(8, 100 * kDeg, Coding::sign_magnitude, Rounding::nearest);
  o.period_s = 0.005;
  o.latency_s = 0.005;
  StageParams p = o;
  Retiming r;
  r.bits = 12;
  r.update_s = 0.001;
  EXPECT_EQ(retime_of(p, r), Retimed::output);
  const auto& q = std::get<OutputParams>(p);
  EXPECT_DOUBLE_EQ(q.quantizer.lsb, 100 * kDeg / 2048) << "LSB [rad/s]";
  EXPECT_EQ(q.period_s, 0.001) << "period [s]";
  EXPECT_EQ(q.latency_s, 0.001) << "latency [s]";
  OutputParams by_lsb;
  by_lsb.quantizer = quantizer_from_lsb(0.01, 0, Rounding::nearest);
  StageParams p2 = by_lsb;
  EXPECT_EQ(retime_of(p2, r), Retimed::output_without_range);
  EXPECT_EQ(conversion_of(p2), Conversion::none) << "no dac: digital output";
}

// A chain's `update_s` alone keeps the word length, `bits` alone the timing; a latency of two
// 5 ms updates stays two updates (2 x 2 ms = 4 ms); a continuous output stays continuous.
TEST(StageTraits, OutputRetimesOnlyWhatIsGiven) {
  OutputParams o;
  o.quantizer = quantizer_from_bits(8, 100 * kDeg, Coding::sign_magnitude, Rounding::nearest);
  o.period_s = 0.005;
  o.latency_s = 0.010;
  StageParams p = o;
  EXPECT_EQ(update_period_of(p), 0.005) << "follows the update [s]";
  Retiming period_only;
  period_only.update_s = 0.002;
  EXPECT_EQ(retime_of(p, period_only), Retimed::output);
  EXPECT_EQ(std::get<OutputParams>(p).quantizer.bits, 8);
  EXPECT_EQ(std::get<OutputParams>(p).period_s, 0.002) << "period [s]";
  EXPECT_EQ(std::get<OutputParams>(p).latency_s, 0.004) << "latency [s]";
  Retiming bits_only;
  bits_only.bits = 12;
  EXPECT_EQ(retime_of(p, bits_only), Retimed::output);
  EXPECT_EQ(std::get<OutputParams>(p).quantizer.bits, 12);
  EXPECT_EQ(std::get<OutputParams>(p).period_s, 0.002) << "period [s]";

  OutputParams continuous;  // an analog output (a D/A of the sensor's own), no update period
  StageParams c = continuous;
  EXPECT_EQ(update_period_of(c), 0) << "follows no update";
  EXPECT_EQ(retime_of(c, period_only), Retimed::output);
  EXPECT_EQ(std::get<OutputParams>(c).period_s, 0) << "still continuous";
}

}  // namespace
}  // namespace wtsim::models::sensors
