#pragma once
// What the tests of a chain left alone between its events share (models/sensors/suite.hpp,
// Chain::holds_between_events): a truth that moves at every tick, and the comparison of a chain
// updated at every tick with one updated as SensorSuite::update does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "models/sensors/suite.hpp"

namespace wtsim::models::testing_support {

/// Rates, specific force, attitude and position all moving sinusoids (3 Hz), at tick k of 1 µs.
inline SensorTruth moving_truth(Tick k) {
  const double t = 1e-6 * static_cast<double>(k), w = 2 * 3.14159265358979323846 * 3.0;
  SensorTruth tr;
  tr.t_s = t;
  tr.euler = Eigen::Vector3d(0.1 * std::sin(w * t), 0.05 * std::cos(w * t), 0.02 * t);
  tr.w_B = Eigen::Vector3d(0.2 * std::sin(w * t), -0.1 * std::cos(w * t), 0.05 * std::sin(2 * w * t));
  tr.f_cm_B = Eigen::Vector3d(0.3 * std::cos(w * t), 0.2 * std::sin(w * t), -9.80665 + 0.1 * std::sin(3 * w * t));
  tr.w_dot_B = Eigen::Vector3d(0.2 * w * std::cos(w * t), 0.1 * w * std::sin(w * t), 0.1 * w * std::cos(2 * w * t));
  tr.p_T = Eigen::Vector3d(0.01 * std::sin(w * t), -0.25, 0.75);
  return tr;
}

/// Chain a updated at every visited tick, chain b (same parameters and seed) only at its events
/// unless it cannot hold, as SensorSuite::update does; the ticks visited are every event and every
/// 250th tick between (as the engine's control samples), over 0.2 s on a 1 µs clock. Any output
/// of b that differs from a's in any bit is a failure. Returns the ticks at which b was left alone.
inline long compare_held_updates(const ChainParams& p, std::uint64_t seed, const TickClock& clock = TickClock{1e-6}) {
  Chain a(p, clock, seed), b(p, clock, seed);
  a.initialise(moving_truth(0));
  b.initialise(moving_truth(0));
  long skipped = 0;
  for (Tick k = 0; k <= 200000;) {
    const bool event = b.next_event(k - 1) == k;
    a.update(k, moving_truth(k));
    if (!b.holds_between_events() || event) b.update(k, moving_truth(k));
    else ++skipped;
    for (long i = 0; i < a.out().size(); ++i)
      if (a.out()(i) != b.out()(i)) {
        ADD_FAILURE() << "output " << i << " at tick " << k << ": " << a.out()(i) << " updated, " << b.out()(i)
                      << " left alone";
        return skipped;
      }
    k = std::min(a.next_event(k), (k / 250 + 1) * 250);
  }
  return skipped;
}

}  // namespace wtsim::models::testing_support
