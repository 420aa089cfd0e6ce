// Doublet (TM-705 fig. 17): +A for w, −A for w.
#include "controllers/inputs.hpp"

namespace wtsim::controllers {

std::vector<PulseRun> doublet_runs() { return {{1, +1}, {1, -1}}; }

std::shared_ptr<const InputSignal> read_doublet(ParamReader& keys) {
  const PulseKeys k = read_pulse_keys(keys);
  return std::make_shared<PulseTrain>(doublet_runs(), k.amplitude_rad, k.width.ticks, k.width.s);
}

}  // namespace wtsim::controllers
