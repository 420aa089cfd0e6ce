#pragma once
// Stage `analog`: the analog line to the computer: added noise and a low-pass filter, simulated
// exactly (zero-order-hold discretisation) at period_s.
#include "models/sensors/stage.hpp"

namespace wtsim::models::sensors {

enum class FilterFamily { none, butterworth, bessel };

struct AnalogParams {
  static constexpr const char* kType = "analog";
  double noise_V_rtHz = 0;     ///< [V/√Hz] white noise density added on the line
  FilterFamily family = FilterFamily::none;
  int order = 0;
  double cutoff_hz = 0;        ///< [Hz] −3 dB frequency
  double period_s = 0.001;     ///< [s] simulation step of the line
};

/// Continuous low-pass as a state-space model (A, B, C) with unit DC gain.
StateSpace lowpass(FilterFamily family, int order, double cutoff_hz);

std::unique_ptr<Stage> make_runtime(const AnalogParams& p, const TickClock& clock, std::uint64_t seed);
/// Held over its step; a filtered line delays by the filter's group delay plus half its step
/// (the discretisation holds the input over the step).
StageTiming timing(const AnalogParams& p);
/// In the loop model a filtered line is its filter and half a step of lag; the step's hold is
/// left out.
LinearDynamics linear_dynamics(const AnalogParams& p);
inline double saturation(const AnalogParams&) { return 0; }
inline bool uses_specific_force(const AnalogParams&) { return false; }
inline Conversion conversion(const AnalogParams&) { return Conversion::none; }
/// An unfiltered line is sampled with the sensor's update.
inline Retimed retime(AnalogParams& p, const Retiming& r) {
  if (p.family == FilterFamily::none && r.update_s > 0) p.period_s = r.update_s;
  return Retimed::other;
}
inline double update_period(const AnalogParams& p) { return p.family == FilterFamily::none ? p.period_s : 0; }

}  // namespace wtsim::models::sensors
