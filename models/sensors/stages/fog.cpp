#include "models/sensors/stages/fog.hpp"

#include <cmath>

namespace wtsim::models::sensors {

namespace {

constexpr double kC = 299792458.0;  // [m/s] speed of light in vacuum

// J_n(z) by its power series, J_n(z) = Σ_k (−1)^k (z/2)^(2k+n) / (k! (k+n)!) (Abramowitz & Stegun
// 9.1.10), to the double's precision for the modulation depths a FOG uses (|z| < 10). Our own
// because libstdc++'s std::cyl_bessel_j calls lgamma, which writes the global signgam: a data race
// when runs build their sensors in parallel (found by the TSan stage of tools/test).
double bessel_j(int n, double z) {
  double term = 1;
  for (int i = 1; i <= n; ++i) term *= (z / 2) / i;
  double sum = term;
  const double q = -(z / 2) * (z / 2);
  for (int k = 1; k < 60; ++k) {
    term *= q / (k * double(k + n));
    sum += term;
    if (std::fabs(term) < 1e-17 * std::fabs(sum)) break;
  }
  return sum;
}

class Fog final : public Stage {
 public:
  Fog(const FogParams& p, const TickClock& c, std::uint64_t seed) : p_(p), lockin_(p), rng_(seed) {
    period_ = period_ticks(p.period_s, c, "fog_phase_modulated");
    sigma_ = p.period_s > 0 ? p.detector_noise_W_rtHz / std::sqrt(p.period_s) : 0.0;
  }
  void initialise(const Vec& in, const StageContext&) override { out_ = measure(in, false); }
  void step(Tick k, const Vec& in, const StageContext&) override {
    if (due(k)) out_ = measure(in, true);
  }
  bool holds() const override { return period_ > 0; }
  bool memoryless() const override { return true; }
  bool settled() const override { return true; }

 private:
  Vec measure(const Vec& rate, bool noisy) {
    Vec o(rate.size());
    for (int i = 0; i < rate.size(); ++i) {
      FogHarmonics h = lockin_.harmonics(rate(i));
      if (noisy && sigma_ > 0) { h.s1 += sigma_ * rng_.normal(); h.s2 += sigma_ * rng_.normal(); }
      o(i) = lockin_.demodulate(h);
    }
    return o;
  }
  FogParams p_;
  FogLockIn lockin_;
  Rng rng_;
  double sigma_;
};

}  // namespace

std::unique_ptr<Stage> make_runtime(const FogParams& p, const TickClock& clock, std::uint64_t seed) {
  return std::make_unique<Fog>(p, clock, seed);
}

double fog_sagnac_scale(const FogParams& p) {
  return 4 * M_PI * p.fiber_length_m * p.coil_radius_m / (kC * p.wavelength_m);
}

FogHarmonics fog_harmonics(const FogParams& p, double rate) {
  // Lock-in on the sampled detector waveform over one modulation period:
  //   S1 = (2/N) Σ I(t_j) cos(p t_j) = P0 J1(2 m_p) sin Δθ,  S2 = (2/N) Σ I(t_j) cos(2 p t_j) = −P0 J2(2 m_p) cos Δθ.
  const double dtheta = fog_sagnac_scale(p) * rate;
  const int N = p.samples_per_period;
  double s1 = 0, s2 = 0;
  for (int j = 0; j < N; ++j) {
    const double ph = 2 * M_PI * j / N;  // p t_j
    const double I = 0.5 * p.source_power_W * (1 + std::cos(2 * p.modulation_depth_rad * std::cos(ph) - dtheta));
    s1 += I * std::cos(ph);
    s2 += I * std::cos(2 * ph);
  }
  return {2 * s1 / N, 2 * s2 / N};
}

double fog_demodulate(const FogParams& p, const FogHarmonics& h) {
  const double z = 2 * p.modulation_depth_rad;
  const double sin_part = h.s1 / bessel_j(1, z), cos_part = -h.s2 / bessel_j(2, z);
  return std::atan2(sin_part, cos_part) / fog_sagnac_scale(p);
}

FogLockIn::FogLockIn(const FogParams& p) {
  K_ = fog_sagnac_scale(p);
  const int N = p.samples_per_period;
  const double P0 = p.source_power_W;
  // S1 = (2/N) Σ (P0/2)(1 + cos(a_j − Δθ)) cos ph_j, S2 likewise with cos 2ph_j.
  for (int j = 0; j < N; ++j) {
    const double ph = 2 * M_PI * j / N;
    const double a = 2 * p.modulation_depth_rad * std::cos(ph);
    const double w1 = P0 * std::cos(ph) / N, w2 = P0 * std::cos(2 * ph) / N;
    c1_[0] += w1; c1_[1] += w1 * std::cos(a); c1_[2] += w1 * std::sin(a);
    c2_[0] += w2; c2_[1] += w2 * std::cos(a); c2_[2] += w2 * std::sin(a);
  }
  const double z = 2 * p.modulation_depth_rad;
  J1_ = bessel_j(1, z);
  J2_ = bessel_j(2, z);
}

FogHarmonics FogLockIn::harmonics(double rate) const {
  const double d = K_ * rate, c = std::cos(d), s = std::sin(d);
  return {c1_[0] + c1_[1] * c + c1_[2] * s, c2_[0] + c2_[1] * c + c2_[2] * s};
}

double FogLockIn::demodulate(const FogHarmonics& h) const {
  return std::atan2(h.s1 / J1_, -h.s2 / J2_) / K_;
}

}  // namespace wtsim::models::sensors
