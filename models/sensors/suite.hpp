#pragma once
// A sensor suite: the IMU (gyros and accelerometers), the vertical gyro and the ground 3-D
// position measurement, each a measurement chain from truth to what the control computer reads
// (DESIGN.md "Sensors: pluggable measurement pipelines"). The engine calls update() at every
// event tick and read() when the control computer samples; each chain decides when it is due.
#include <string>
#include <vector>

#include "models/common/random.hpp"
#include "models/common/ticks.hpp"
#include "models/sensors/measurement.hpp"

namespace wtsim::models {

enum class ChainType { ideal };

struct ChainParams {
  ChainType type = ChainType::ideal;
};

struct SuiteParams {
  std::string name;        ///< variant name, as given to --imu
  std::string description;
  ChainParams gyro, accel, vertical_gyro, position;
};

class SensorSuite {
 public:
  SensorSuite(const SuiteParams& p, const TickClock& clock, std::uint64_t seed);
  /// Settles every chain on the trim truth (filters and holds start in steady state).
  void initialise(const SensorTruth& trim);
  /// Periods [ticks] at which this suite needs the engine to stop and call update().
  std::vector<Tick> event_periods() const;
  void update(Tick now, const SensorTruth& truth);
  const Measurements& read() const { return out_; }
  const SuiteParams& params() const { return p_; }

 private:
  SuiteParams p_;
  TickClock clock_;
  Rng rng_;
  Measurements out_;
};

}  // namespace wtsim::models
