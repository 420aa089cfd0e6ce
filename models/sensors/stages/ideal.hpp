#pragma once
// Stage `ideal`: truth passed through unchanged.
#include "models/sensors/stage.hpp"

namespace wtsim::models::sensors {

struct IdealParams {
  static constexpr const char* kType = "ideal";
};

std::unique_ptr<Stage> make_runtime(const IdealParams& p, const TickClock& clock, std::uint64_t seed);
inline StageTiming timing(const IdealParams&) { return {}; }
inline LinearDynamics linear_dynamics(const IdealParams&) { return {}; }
inline double saturation(const IdealParams&) { return 0; }
inline bool uses_specific_force(const IdealParams&) { return false; }
inline Conversion conversion(const IdealParams&) { return Conversion::none; }
inline Retimed retime(IdealParams&, const Retiming&) { return Retimed::other; }
inline double update_period(const IdealParams&) { return 0; }

}  // namespace wtsim::models::sensors
