#pragma once
// `wtsim spec`: each sensor variant measured against the memo's Table 1 by driving its IMU chains
// with test signals (constant rates across the range, slow ramps, 10 Hz sines), never by reading
// its config back. The chains run on a fine tick grid, as the analog signal would be seen by an
// instrument at the computer's input, so the computer's own sampling period is not counted.
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace wtsim::sim {

struct SpecRow {
  std::string imu, item;
  double required = 0, measured = 0;
  bool measured_valid = true;  ///< false: not applicable (e.g. sensitivity of a digital output)
  std::string unit;
  bool pass = false;
  std::string note;
};

std::vector<SpecRow> measure_spec(const Scenario& sc, const std::string& imu);

}  // namespace wtsim::sim
