// The open-loop phase-modulated FOG (memo appendix 1, SEED-DIGEST sec. 9): Sagnac scale (eq. 1-1),
// the lock-in harmonics of the detector signal (eq. 1-8, checked against Bessel functions and
// against an independent numerical integration), the inverse function, and the rate noise a
// detector-noise density produces.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "models/sensors/stages.hpp"

namespace wtsim::models::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

FogParams fog() {
  FogParams p;  // the FogParams defaults, written out so the test does not follow them silently
  p.fiber_length_m = 200;
  p.coil_radius_m = 0.04;
  p.wavelength_m = 0.83e-6;
  p.modulation_depth_rad = 0.9;
  p.modulation_hz = 100e3;
  p.source_power_W = 20e-6;
  p.detector_noise_W_rtHz = 0;
  p.samples_per_period = 32;
  p.period_s = 0;
  return p;
}

// K = 4π L R / (c λ) = 4π·200·0.04 / (299792458·0.83e-6) = 100.5309649 / 248.8277401
//   = 0.40401831748 rad per rad/s.
constexpr double kK = 0.40401831748466155;

TEST(FogSagnac, ScaleFactorOfEquation1_1) {
  EXPECT_NEAR(fog_sagnac_scale(fog()) / kK, 1.0, 1e-12) << "K [rad per rad/s]";
}

TEST(FogHarmonicsTest, SmallRateSlopeIsP0J1K) {
  // S1 = P0 J1(2m_p) sin(K Ω) ≈ P0 J1(1.8) K Ω for small Ω; at Ω = 1e-6 rad/s the sine's
  // curvature is (KΩ)²/6 ≈ 3e-14 relative, far inside 1e-6.
  const FogParams p = fog();
  const double rate = 1e-6;
  const double expected = p.source_power_W * std::cyl_bessel_j(1.0, 1.8) * kK * rate;
  EXPECT_NEAR(fog_harmonics(p, rate).s1 / expected, 1.0, 1e-6) << "S1 / (P0 J1 K Ω) at 1e-6 rad/s";
}

TEST(FogHarmonicsTest, HarmonicsAreBesselTermsOfEquation1_8) {
  // I = (P0/2)[1 + cos(2m_p cos pt) cos Δθ + sin(2m_p cos pt) sin Δθ], with the Jacobi-Anger
  // expansions cos(z cos φ) = J0(z) − 2J2(z) cos 2φ + …, sin(z cos φ) = 2J1(z) cos φ − … :
  // the cos pt coefficient is P0 J1 sin Δθ, the cos 2pt coefficient is −P0 J2 cos Δθ.
  // A 32-point lock-in aliases harmonics 31 and 33 into S1 (J31(1.8) ~ 1e-35): exact to rounding.
  const FogParams p = fog();
  const double P0 = p.source_power_W, J1 = std::cyl_bessel_j(1.0, 1.8), J2 = std::cyl_bessel_j(2.0, 1.8);
  for (double dtheta = -0.7; dtheta <= 0.7001; dtheta += 0.1) {
    const FogHarmonics h = fog_harmonics(p, dtheta / kK);
    const double s1 = P0 * J1 * std::sin(dtheta), s2 = -P0 * J2 * std::cos(dtheta);
    // S1 passes through zero at Δθ = 0: compare relative to its scale P0 J1 there.
    EXPECT_NEAR(h.s1, s1, 1e-9 * std::max(std::fabs(s1), P0 * J1 * 1e-3)) << "S1 at Δθ = " << dtheta;
    EXPECT_NEAR(h.s2 / s2, 1.0, 1e-9) << "S2 relative, Δθ = " << dtheta;
  }
}

TEST(FogHarmonicsTest, HarmonicsAgreeWithNumericalIntegration) {
  // Second method: S_n = (2/T_p) ∫ I(t) cos(n p t) dt over one modulation period, midpoint rule
  // with 10000 points (spectrally accurate for a smooth periodic integrand).
  const FogParams p = fog();
  const double P0 = p.source_power_W, m = p.modulation_depth_rad;
  const int N = 10000;
  for (double dtheta : {-0.7, -0.31, 0.0, 0.05, 0.42, 0.7}) {
    double s1 = 0, s2 = 0;
    for (int j = 0; j < N; ++j) {
      const double ph = 2 * kPi * (j + 0.5) / N;
      const double I = 0.5 * P0 * (1 + std::cos(2 * m * std::cos(ph) - dtheta));
      s1 += I * std::cos(ph);
      s2 += I * std::cos(2 * ph);
    }
    s1 *= 2.0 / N;
    s2 *= 2.0 / N;
    const FogHarmonics h = fog_harmonics(p, dtheta / kK);
    EXPECT_NEAR(h.s1, s1, 1e-9 * P0) << "S1 against integration, Δθ = " << dtheta;
    EXPECT_NEAR(h.s2, s2, 1e-9 * P0) << "S2 against integration, Δθ = " << dtheta;
  }
}

TEST(FogDemodulation, InverseFunctionReturnsTheRate) {
  // ±100 deg/s is Δθ = ±0.705 rad, inside atan2's unambiguous range; noise-free round trip.
  const FogParams p = fog();
  for (double deg = -100; deg <= 100.001; deg += 12.5) {
    const double rate = deg * kDeg;
    EXPECT_NEAR(fog_demodulate(p, fog_harmonics(p, rate)), rate, 1e-9) << "rate at " << deg << " deg/s";
  }
}

TEST(FogStage, DetectorNoiseGivesThePredictedRateNoise) {
  // σ_S = N_d / √T on each harmonic. Near Ω = 0, Δθ = atan2(S1/J1, −S2/J2) ≈ δS1 / (P0 J1), so
  // σ_Ω = σ_S / (P0 J1 K). N_d = 1.5e-9 W/√Hz, T = 1 ms: σ_S = 4.74e-8 W, P0 J1 K = 4.70e-6 W per
  // rad/s, σ_Ω ≈ 0.0101 rad/s (Δθ noise 4 mrad, so the linearisation holds to ~1e-5).
  // 5000 samples: the sample s.d. has relative s.d. 1/√(2n) = 1 %; 10 % is a 10σ band.
  FogParams p = fog();
  p.detector_noise_W_rtHz = 1.5e-9;
  p.period_s = 1e-3;
  const TickClock clock{1e-6};
  auto s = make_stage(p, clock, 42);
  ASSERT_EQ(s->period(), 1000) << "period in ticks";
  const StageContext ctx;
  const Vec zero = Vec::Zero(1);
  s->initialise(zero, ctx);
  const int n = 5000;
  std::vector<double> y(n);
  double m = 0;
  for (int i = 0; i < n; ++i) {
    s->step((i + 1) * s->period(), zero, ctx);
    y[i] = s->out()(0);
    m += y[i] / n;
  }
  double v = 0;
  for (double x : y) v += (x - m) * (x - m) / (n - 1);
  const double sigma_S = p.detector_noise_W_rtHz / std::sqrt(p.period_s);
  const double expected = sigma_S / (p.source_power_W * std::cyl_bessel_j(1.0, 1.8) * kK);
  EXPECT_NEAR(std::sqrt(v) / expected, 1.0, 0.10) << "rate noise σ / (σ_S / (P0 J1 K))";
  // The mean rate at rest: 5000 samples of σ_Ω give a standard error 1.4e-4 rad/s; 1e-3 is 7σ.
  EXPECT_NEAR(m, 0.0, 1e-3) << "mean rate at rest";
}

TEST(FogStage, NoiseFreeStageIsTheInverseFunction) {
  // Without detector noise the stage output is fog_demodulate(fog_harmonics(Ω)) = Ω per channel.
  FogParams p = fog();
  p.period_s = 1e-3;
  auto s = make_stage(p, TickClock{1e-6}, 1);
  const StageContext ctx;
  Vec w(3);
  w << 0.3, -1.1, 1.7;
  s->initialise(w, ctx);
  s->step(1000, w, ctx);
  EXPECT_NEAR(s->out()(0), 0.3, 1e-9) << "channel 0 rate";
  EXPECT_NEAR(s->out()(1), -1.1, 1e-9) << "channel 1 rate";
  EXPECT_NEAR(s->out()(2), 1.7, 1e-9) << "channel 2 rate";
}

// The factored lock-in is an algebraic identity of the direct sum (cos(a − d) expanded), so the
// two agree to rounding: 1e-12 of the harmonic's scale P0 over ±full Sagnac range.
TEST(FogHarmonicsTest, FactoredLockInEqualsTheDirectSum) {
  const FogParams p = fog();
  const FogLockIn L(p);
  const double K = fog_sagnac_scale(p);
  for (double dtheta = -3.0; dtheta <= 3.0; dtheta += 0.0137) {
    const FogHarmonics a = fog_harmonics(p, dtheta / K), b = L.harmonics(dtheta / K);
    EXPECT_NEAR(b.s1, a.s1, 1e-12 * p.source_power_W) << dtheta;
    EXPECT_NEAR(b.s2, a.s2, 1e-12 * p.source_power_W) << dtheta;
    EXPECT_NEAR(L.demodulate(b), fog_demodulate(p, a), 1e-12) << dtheta;
  }
}

}  // namespace
}  // namespace wtsim::models::sensors
