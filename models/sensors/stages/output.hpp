#pragma once
// Stage `output`: the sensor's own output electronics: internal update (hold), quantisation,
// saturation, and a D/A to volts (sensitivity V per SI unit, offset V per channel).
#include "models/sensors/quantizer.hpp"
#include "models/sensors/stage.hpp"

namespace wtsim::models::sensors {

struct OutputParams {
  static constexpr const char* kType = "output";
  double period_s = 0;       ///< [s] internal update period (zero-order hold)
  /// [s] from the internal sample to the output showing it: the sensor's processing (the FOG's
  /// lock-in averages over an update period, then computes). A whole number of ticks.
  double latency_s = 0;
  QuantizerParams quantizer;
  double saturation = 0;     ///< [SI] |output| max before the D/A (0: none)
  Vec dac_V_per_unit;        ///< [V per SI] per channel; empty: digital output, no D/A
  Vec dac_offset_V;          ///< [V] q offsets (Table 3's Δ)
};

std::unique_ptr<Stage> make_runtime(const OutputParams& p, const TickClock& clock, std::uint64_t seed);
/// Held over its update period, shown latency_s after its sample.
inline StageTiming timing(const OutputParams& p) {
  StageTiming t;
  t.hold_s = p.period_s;
  t.latency_s = p.latency_s;
  return t;
}
inline LinearDynamics linear_dynamics(const OutputParams& p) {
  LinearDynamics d;
  d.hold_s = p.period_s;
  d.delay_s = p.latency_s;
  return d;
}
inline double saturation(const OutputParams& p) { return p.saturation; }
inline bool uses_specific_force(const OutputParams&) { return false; }
inline Conversion conversion(const OutputParams& p) { return p.dac_V_per_unit.size() ? Conversion::dac : Conversion::none; }
/// The sensor's output: new bits over the same range; a sampled output the new update period, and
/// its latency, when it has one, the same whole number of update periods (at least one).
Retimed retime(OutputParams& p, const Retiming& r);
inline double update_period(const OutputParams& p) { return p.period_s; }

}  // namespace wtsim::models::sensors
