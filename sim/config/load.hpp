#pragma once
// Loads a Scenario from the YAML config (config/table4.yaml and the files it includes),
// strictly: unknown, missing, mistyped and out-of-range keys are yamlcfg::ConfigError with
// file:line:column and the key path. Degrees become radians here, once.
#include <string>
#include <vector>

#include "sim/config/yaml_reader.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

/// Whether load_scenario writes Scenario::resolved_yaml (the configuration as flown, for a run
/// directory's config.resolved.yaml). A Monte Carlo sample needs none: its drawn values are in
/// samples.csv, and the text cost a tenth of loading it.
enum class ResolvedText { write, skip };

/// overrides: the command line's --set "key.path=value" texts, applied before validation.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {},
                       ResolvedText resolved = ResolvedText::write);

}  // namespace wtsim::sim
