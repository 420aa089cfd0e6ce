#include "models/sensors/suite.hpp"

namespace wtsim::models {

SensorSuite::SensorSuite(const SuiteParams& p, const TickClock& clock, std::uint64_t seed)
    : p_(p), clock_(clock), rng_(seed) {}

void SensorSuite::initialise(const SensorTruth& trim) { update(0, trim); }

std::vector<Tick> SensorSuite::event_periods() const { return {}; }

void SensorSuite::update(Tick, const SensorTruth& truth) {
  // ideal chains: truth with no delay
  out_.rate_B = truth.w_B;
  out_.accel_B = truth.f_cm_B;
  out_.phi = truth.euler(0);
  out_.theta = truth.euler(1);
  out_.psi = truth.euler(2);
  out_.p_T = truth.p_T;
}

}  // namespace wtsim::models
