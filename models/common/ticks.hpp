#pragma once
// Integer simulation time. Every scheduled event (sensor update, control sample, schedule switch,
// log row, test-input edge) lives on one integer tick clock so that periods such as 5 ms, 1 ms
// and 0.22 s never drift against each other (DESIGN.md "Time"). Physics uses double seconds.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace wtsim {

using Tick = std::int64_t;

/// The clock: seconds per tick. Immutable once a scenario is loaded.
struct TickClock {
  double tick_s = 1e-6;  ///< [s] one tick

  double seconds(Tick t) const { return static_cast<double>(t) * tick_s; }

  /// Converts a duration to ticks; returns false when it is not a whole number of ticks
  /// (to within 1e-9 of a tick), so a caller can report the offending config value.
  bool to_ticks(double seconds, Tick& out) const {
    const double n = seconds / tick_s;
    const double r = std::round(n);
    if (!std::isfinite(n) || std::fabs(n - r) > 1e-6) return false;
    out = static_cast<Tick>(r);
    return true;
  }
  /// Nearest tick (for quantities that are physically continuous, such as a serial frame delay).
  Tick nearest(double seconds) const { return static_cast<Tick>(std::llround(seconds / tick_s)); }
};

}  // namespace wtsim
