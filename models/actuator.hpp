#pragma once
// Control-surface servo (DESIGN.md "Actuators"): first-order lag toward the held command, with a
// rate limit and a deflection limit. The rig drives the servos with PWM commands (memo fig. 3).
#include <algorithm>

namespace wtsim::models {

struct ActuatorParams {
  double time_constant_s = 0.02;  ///< [s] first-order lag τ
  double rate_limit = 5.0;        ///< [rad/s] |δ̇| max
  double limit = 0.35;            ///< [rad] |δ| max
};

/// δ̇ = sat_rate((sat_pos(δ_cmd) − δ)/τ). A surface already at its stop cannot drive further out.
inline double actuator_rate(const ActuatorParams& a, double delta, double command) {
  const double target = std::clamp(command, -a.limit, a.limit);
  double rate = std::clamp((target - delta) / a.time_constant_s, -a.rate_limit, a.rate_limit);
  if ((delta >= a.limit && rate > 0) || (delta <= -a.limit && rate < 0)) rate = 0;
  return rate;
}

}  // namespace wtsim::models
