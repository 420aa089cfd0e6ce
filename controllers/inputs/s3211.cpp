// 3211 (TM-705 fig. 17): +A for 3w, −A for 2w, +A for w, −A for w.
#include "controllers/inputs.hpp"

namespace wtsim::controllers {

std::vector<PulseRun> s3211_runs() { return {{3, +1}, {2, -1}, {1, +1}, {1, -1}}; }

std::shared_ptr<const InputSignal> read_s3211(ParamReader& keys) {
  const PulseKeys k = read_pulse_keys(keys);
  return std::make_shared<PulseTrain>(s3211_runs(), k.amplitude_rad, k.width.ticks, k.width.s);
}

}  // namespace wtsim::controllers
