#pragma once
// Stage `error_model`: scale factor and misalignment (eq. 13's F in signal units per input unit),
// bias, bias drift, white noise, nonlinearity and g-sensitivity: y = M x + b + d(t) + n + NL(x) + G f.
// The deterministic part acts continuously; the random part is drawn every period_s and held.
#include "models/sensors/stage.hpp"

namespace wtsim::models::sensors {

struct ErrorModelParams {
  static constexpr const char* kType = "error_model";
  Mat M;                 ///< [-] q × n_in scale factor and misalignment (identity: none)
  Vec bias;              ///< [SI] q constant bias
  Vec random_walk;       ///< [SI/√s] q bias random-walk density
  Vec gm_sigma;          ///< [SI] q first-order Gauss-Markov bias, stationary σ
  Vec gm_tau_s;          ///< [s] q its correlation time
  Vec noise_density;     ///< [SI/√Hz] q white-noise density (σ = N/√T at sample period T)
  double nonlinearity = 0;  ///< [-] cubic error's size at full scale, fraction of full scale
  double full_scale = 1;    ///< [SI] the range the nonlinearity and %FS refer to (the config's default: 1 chain unit)
  Mat g_sensitivity;     ///< [SI per m/s^2] q × 3, error per unit specific force (empty: none)
  double period_s = 0;   ///< [s] sample period of the noise and drift
};

std::unique_ptr<Stage> make_runtime(const ErrorModelParams& p, const TickClock& clock, std::uint64_t seed);
/// Only the noise is held: the signal passes without hold or delay.
inline StageTiming timing(const ErrorModelParams&) { return {}; }
inline LinearDynamics linear_dynamics(const ErrorModelParams&) { return {}; }
inline double saturation(const ErrorModelParams&) { return 0; }
/// Reads the specific force (its g-sensitivity), so a sample needs the plant's forces.
inline bool uses_specific_force(const ErrorModelParams& p) { return p.g_sensitivity.size() > 0; }
inline Conversion conversion(const ErrorModelParams&) { return Conversion::none; }
/// Noise drawn at the sensor's update period follows it.
inline Retimed retime(ErrorModelParams& p, const Retiming& r) {
  if (p.period_s > 0 && r.update_s > 0) p.period_s = r.update_s;
  return Retimed::other;
}
inline double update_period(const ErrorModelParams& p) { return p.period_s; }

}  // namespace wtsim::models::sensors
