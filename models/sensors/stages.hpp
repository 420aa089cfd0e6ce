#pragma once
// The stages a measurement chain is built from (DESIGN.md "Sensors"): a closed set, picked in
// YAML by `type` (each params struct's kType). Each type lives in its own file under
// models/sensors/stages/ with its params, state, update and traits (models/sensors/stage.hpp);
// StageParams below is the one list of them. The *_of functions reach a stage's traits through
// one std::visit each, so a type that lacks a trait does not compile.
//
// A new stage type: its file (params with kType, make_runtime and the six traits), its line in
// StageParams, and its reader in sim/config/sensors_load.cpp (which the loader finds by type).
#include <memory>
#include <variant>

#include "models/sensors/quantizer.hpp"
#include "models/sensors/stage.hpp"
#include "models/sensors/stages/analog.hpp"
#include "models/sensors/stages/computer_input.hpp"
#include "models/sensors/stages/error_model.hpp"
#include "models/sensors/stages/fog.hpp"
#include "models/sensors/stages/ideal.hpp"
#include "models/sensors/stages/output.hpp"
#include "models/sensors/stages/serial.hpp"

namespace wtsim::models::sensors {

/// Every stage type, in the order the loader lists them in its messages.
using StageParams = std::variant<IdealParams, FogParams, ErrorModelParams, OutputParams, AnalogParams,
                                 SerialParams, ComputerInputParams>;

/// Builds a stage; throws std::invalid_argument for parameters that do not fit the clock.
std::unique_ptr<Stage> make_stage(const StageParams& p, const TickClock& clock, std::uint64_t seed);

/// The traits of whichever stage p holds (models/sensors/stage.hpp).
StageTiming timing_of(const StageParams& p);
LinearDynamics linear_dynamics_of(const StageParams& p);
double saturation_of(const StageParams& p);  ///< [SI] |output| bound before any D/A (0: none)
bool uses_specific_force_of(const StageParams& p);  ///< reads StageContext::specific_force_B
Conversion conversion_of(const StageParams& p);
Retimed retime_of(StageParams& p, const Retiming& r);
/// [s] the period at which p follows the sensor's update (what retime_of's update_s changes; 0:
/// it keeps its own timing or has none).
double update_period_of(const StageParams& p);

/// The YAML `type` of p.
const char* type_name(const StageParams& p);

}  // namespace wtsim::models::sensors
