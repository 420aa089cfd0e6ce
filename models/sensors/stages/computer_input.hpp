#pragma once
// Stage `computer`: the control computer's input: A/D (bits over ±range, volts), then the
// calibration compensation of eq. 15, x = C (λ − Δ), C = F⁻¹ (pseudo-inverse when q > 3).
// (sim/scenario.hpp's ComputerParams is the computer's timing; this is what it reads.)
#include <algorithm>

#include "models/sensors/stage.hpp"

namespace wtsim::models::sensors {

struct ComputerInputParams {
  static constexpr const char* kType = "computer";
  int adc_bits = 0;          ///< 0: no A/D (a digital input)
  double adc_range_V = 10;   ///< [V] ± full scale
  Mat C;                     ///< [SI per signal unit] n_out × q (empty: identity)
  Vec offset;                ///< [signal unit] q, Δ subtracted before C
};

std::unique_ptr<Stage> make_runtime(const ComputerInputParams& p, const TickClock& clock, std::uint64_t seed);
/// Read at every computer sample: no hold or delay of its own.
inline StageTiming timing(const ComputerInputParams&) { return {}; }
inline LinearDynamics linear_dynamics(const ComputerInputParams&) { return {}; }
inline double saturation(const ComputerInputParams&) { return 0; }
inline bool uses_specific_force(const ComputerInputParams&) { return false; }
inline Conversion conversion(const ComputerInputParams&) { return Conversion::computer_input; }
/// The A/D gets at least the output's word length: the memo's remedy names both converters ("A/D
/// and D/A of about 14 bits", sec. 3.3 (2)), so the sweep's word length is both. This is the
/// point, not an oversight: an A/D over ±10 V reading a D/A that spans ±5 V (the OFG-3's 5 V per
/// 100 deg/s) at the same word length reads it at twice the D/A's step, so from the base A/D's
/// own word length up (12 bits for fog_analog) the computer sees one bit less than the sensor
/// gives (at 11 bits the two steps are about equal); sweep.cpp states the step it reads.
inline Retimed retime(ComputerInputParams& p, const Retiming& r) {
  if (p.adc_bits > 0 && r.bits > 0) p.adc_bits = std::max(p.adc_bits, r.bits);
  return Retimed::other;
}
/// The computer samples at its own period, not the sensor's.
inline double update_period(const ComputerInputParams&) { return 0; }

}  // namespace wtsim::models::sensors
