#pragma once
// Stage `serial`: digital serial line (RS-232C): each update travels one frame of bytes, arriving
// bytes × bits_per_byte / baud after it was sampled.
#include "models/sensors/stage.hpp"

namespace wtsim::models::sensors {

struct SerialParams {
  static constexpr const char* kType = "serial";
  double baud = 9600;
  int bytes_per_frame = 8;
  int bits_per_byte = 10;      ///< start + 8 data + stop
  double lsb = 0;              ///< [signal unit] resolution of the transmitted number (0: none)
};

/// [s] one frame's travel on the line.
inline double frame_time_s(const SerialParams& p) { return p.bytes_per_frame * p.bits_per_byte / p.baud; }

std::unique_ptr<Stage> make_runtime(const SerialParams& p, const TickClock& clock, std::uint64_t seed);
inline StageTiming timing(const SerialParams& p) { StageTiming t; t.transit_s = frame_time_s(p); return t; }
inline LinearDynamics linear_dynamics(const SerialParams& p) { LinearDynamics d; d.transit_s = frame_time_s(p); return d; }
inline double saturation(const SerialParams&) { return 0; }
inline bool uses_specific_force(const SerialParams&) { return false; }
inline Conversion conversion(const SerialParams&) { return Conversion::none; }
/// A frame's transit is the line's own (baud rate and bytes), not the sensor's update.
inline Retimed retime(SerialParams&, const Retiming&) { return Retimed::other; }
inline double update_period(const SerialParams&) { return 0; }

}  // namespace wtsim::models::sensors
