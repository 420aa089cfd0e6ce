#pragma once
// Loading of sensor variants (config/sensors.yaml): five chains per variant, each a list of
// stages picked by `type`. Stage keys carry the chain's unit in their names: a gyro chain's are
// `*_deg_s`, an accelerometer chain's `*_g`, the vertical gyro's and heading's `*_deg`, the
// position measurement's `*_m`; after a D/A stage the signal is in volts (`*_V`).
#include <string>

#include "models/airframe.hpp"
#include "models/sensors/suite.hpp"
#include "sim/config/yaml_reader.hpp"

namespace wtsim::sim {

models::SuiteParams load_suite(yamlcfg::Map m, const std::string& name, const TickClock& clock,
                               const models::AirframeParams& airframe, const std::string& config_dir);

}  // namespace wtsim::sim
