#pragma once
// Stage `fog_phase_modulated`: open-loop phase-modulated interferometric FOG (memo appendix 1),
// one coil per input channel, sampled (demodulated) every period_s and held in between.
#include "models/sensors/stage.hpp"

namespace wtsim::models::sensors {

/// Sagnac phase Δθ = K Ω with K = 4π L R / (c λ) (eq. 1-1); the detector sees
/// I(t) = (P0/2) [1 + cos(2 m_p cos(p t) − Δθ)] (eqs. 1-5..1-7); synchronous detection at p and 2p
/// gives S1 = 2 P0 J1(2 m_p) sin Δθ·(1/2)·2 and S2 = −P0 J2(2 m_p) cos Δθ (eq. 1-8, see fog.cpp),
/// and the inverse function Δθ = atan2(S1/J1, −S2/J2) returns the rate Ω = Δθ / K.
struct FogParams {
  static constexpr const char* kType = "fog_phase_modulated";
  double fiber_length_m = 200;        ///< [m] L
  double coil_radius_m = 0.04;        ///< [m] R
  double wavelength_m = 0.83e-6;      ///< [m] λ
  double modulation_depth_rad = 0.9;  ///< [rad] m_p (2 m_p ≈ 1.8 maximises J1)
  double modulation_hz = 100e3;       ///< [Hz] p / 2π
  double source_power_W = 20e-6;      ///< [W] P0 at the detector
  double detector_noise_W_rtHz = 0;   ///< [W/√Hz] detector noise density
  int samples_per_period = 32;        ///< waveform samples in one modulation period (lock-in)
  double period_s = 0;                ///< [s] demodulation (averaging) period
};

std::unique_ptr<Stage> make_runtime(const FogParams& p, const TickClock& clock, std::uint64_t seed);
/// Its output is held over the demodulation period.
inline StageTiming timing(const FogParams& p) { StageTiming t; t.hold_s = p.period_s; return t; }
inline LinearDynamics linear_dynamics(const FogParams& p) { LinearDynamics d; d.hold_s = p.period_s; return d; }
inline double saturation(const FogParams&) { return 0; }
inline bool uses_specific_force(const FogParams&) { return false; }
inline Conversion conversion(const FogParams&) { return Conversion::none; }
/// A sampled FOG follows the sensor's update period.
inline Retimed retime(FogParams& p, const Retiming& r) {
  if (p.period_s > 0 && r.update_s > 0) p.period_s = r.update_s;
  return Retimed::other;
}
inline double update_period(const FogParams& p) { return p.period_s; }

/// The FOG's detector harmonics for a rate: (S1, S2) of the lock-in, noise-free, from the sampled
/// waveform; and its inverse. Exposed for the tests of eq. 1-8.
struct FogHarmonics { double s1, s2; };
FogHarmonics fog_harmonics(const FogParams& p, double rate_rad_s);
double fog_sagnac_scale(const FogParams& p);  ///< K [rad per rad/s] of eq. 1-1
double fog_demodulate(const FogParams& p, const FogHarmonics& h);

/// The same lock-in, factored for speed: with a_j = 2 m cos(p t_j), cos(a_j − Δθ) = cos a_j cos Δθ
/// + sin a_j sin Δθ, so each sum over the N samples is a fixed combination of cos Δθ and sin Δθ
/// whose coefficients depend only on the parameters. Two trigonometric calls per rate instead of
/// 3N; equal to fog_harmonics up to rounding (tests/models/sensors/fog_test.cpp).
class FogLockIn {
 public:
  explicit FogLockIn(const FogParams& p);
  FogHarmonics harmonics(double rate_rad_s) const;
  double demodulate(const FogHarmonics& h) const;  ///< as fog_demodulate, Bessel values cached

 private:
  double K_ = 0;          // Sagnac scale [rad per rad/s]
  double c1_[3] = {}, c2_[3] = {};  // S = c[0] + c[1] cos Δθ + c[2] sin Δθ
  double J1_ = 0, J2_ = 0;
};

}  // namespace wtsim::models::sensors
