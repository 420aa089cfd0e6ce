#include "controllers/inputs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "models/common/units.hpp"

namespace wtsim::controllers {

// The signal readers, each in its signal's own file.
std::shared_ptr<const InputSignal> read_doublet(ParamReader&);
std::shared_ptr<const InputSignal> read_s3211(ParamReader&);
std::shared_ptr<const InputSignal> read_mseq(ParamReader&);
std::shared_ptr<const InputSignal> read_recorded(ParamReader&);
std::shared_ptr<const InputSignal> read_multisine(ParamReader&);

const std::vector<InputType>& input_types() {
  // One line per signal.
  static const std::vector<InputType> types = {
      {"doublet", read_doublet, nullptr},
      {"3211", read_s3211, nullptr},
      {"mseq", read_mseq, "mseq"},
      {"file", read_recorded, nullptr, true, false,
       "the file's columns de_deg, da_deg, dr_deg name the surfaces and their increments"},
      {"multisine", read_multisine, nullptr, true, true, "surfaces: names them"},
  };
  return types;
}

ScheduledInput::ScheduledInput(std::shared_ptr<const InputSignal> s, Tick start)
    : s_(std::move(s)), start_(start) {
  if (start < 0) throw std::invalid_argument("input start_tick must be >= 0 (got " + std::to_string(start) + ")");
  if (s_->end() > std::numeric_limits<Tick>::max() - start)
    throw std::invalid_argument("input does not fit the tick range: start_tick + its length overflows");
  if (s_->on_run_clock()) {
    // On the run's clock: flown from `start` (the value there may be a row's) to the signal's end.
    if (s_->end() <= start)
      throw std::invalid_argument("the recorded command ends (t = " + std::to_string(s_->end()) +
                                  " ticks) at or before the input starts (" + std::to_string(start) + " ticks)");
    edges_.push_back(start);
    for (Tick b : s_->breakpoints())
      if (b > start) edges_.push_back(b);
    return;
  }
  edges_.reserve(s_->breakpoints().size());
  for (Tick b : s_->breakpoints()) edges_.push_back(start + b);
}

PulseTrain::PulseTrain(const std::vector<PulseRun>& runs, double amplitude_rad, Tick pulse_ticks,
                       double pulse_width_s)
    : amplitude_rad_(amplitude_rad), pulse_width_s_(pulse_width_s) {
  if (!std::isfinite(amplitude_rad) || amplitude_rad == 0.0) {
    throw std::invalid_argument("input amplitude_rad must be finite and nonzero (got " +
                                std::to_string(amplitude_rad) + ")");
  }
  if (pulse_ticks <= 0) {
    throw std::invalid_argument("input pulse_ticks must be > 0 (got " + std::to_string(pulse_ticks) + ")");
  }
  std::int64_t total_w = 0;
  for (const auto& r : runs) total_w += r.widths;
  if (total_w > std::numeric_limits<Tick>::max() / pulse_ticks) {
    throw std::invalid_argument("input does not fit the tick range: " + std::to_string(total_w) +
                                " * pulse_ticks overflows");
  }
  edges_.reserve(runs.size() + 1);
  levels_.reserve(runs.size());
  Tick t = 0;
  for (const auto& r : runs) {
    edges_.push_back(t);
    levels_.push_back(r.sign * amplitude_rad);  // a negative A flips every level
    t += r.widths * pulse_ticks;
  }
  edges_.push_back(t);
}

double PulseTrain::value(Tick t) const {
  if (t < edges_.front() || t >= edges_.back()) return 0.0;
  // First edge strictly after t; the level holding at t starts one edge earlier.
  const auto it = std::upper_bound(edges_.begin(), edges_.end(), t);
  return levels_[static_cast<std::size_t>(it - edges_.begin()) - 1];
}

PulseKeys read_pulse_keys(ParamReader& keys) {
  PulseKeys k;
  k.amplitude_rad = keys.num("amplitude_deg", Range::closed(-30.0, 30.0)) * units::kRadPerDeg;
  if (k.amplitude_rad == 0) keys.fail("amplitude_deg", "a nonzero amplitude", "0");
  k.width = keys.duration("pulse_width_s", 1);
  return k;
}

}  // namespace wtsim::controllers
