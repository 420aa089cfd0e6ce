#include "models/sensors/stages.hpp"

#include <stdexcept>
#include <string>

namespace wtsim::models::sensors {

Tick period_ticks(double period_s, const TickClock& clock, const char* what) {
  Tick t = 0;
  if (period_s == 0) return 0;
  if (!clock.to_ticks(period_s, t) || t <= 0)
    throw std::invalid_argument(std::string(what) + " period " + std::to_string(period_s) +
                                " s is not a positive whole number of ticks");
  return t;
}

// Each visit calls the overload for the held type exactly; none of them takes a StageParams, so
// a type without its own overload is a compile error, not a silent fall-back.
std::unique_ptr<Stage> make_stage(const StageParams& sp, const TickClock& clock, std::uint64_t seed) {
  return std::visit([&](const auto& p) { return make_runtime(p, clock, seed); }, sp);
}

StageTiming timing_of(const StageParams& sp) {
  return std::visit([](const auto& p) { return timing(p); }, sp);
}

LinearDynamics linear_dynamics_of(const StageParams& sp) {
  return std::visit([](const auto& p) { return linear_dynamics(p); }, sp);
}

bool uses_specific_force_of(const StageParams& sp) {
  return std::visit([](const auto& p) { return uses_specific_force(p); }, sp);
}

double saturation_of(const StageParams& sp) {
  return std::visit([](const auto& p) { return saturation(p); }, sp);
}

Conversion conversion_of(const StageParams& sp) {
  return std::visit([](const auto& p) { return conversion(p); }, sp);
}

Retimed retime_of(StageParams& sp, const Retiming& r) {
  return std::visit([&](auto& p) { return retime(p, r); }, sp);
}

double update_period_of(const StageParams& sp) {
  return std::visit([](const auto& p) { return update_period(p); }, sp);
}

const char* type_name(const StageParams& sp) {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::kType; }, sp);
}

}  // namespace wtsim::models::sensors
