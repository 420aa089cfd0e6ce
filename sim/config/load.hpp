#pragma once
// Loads a Scenario from the YAML config (config/table4.yaml and the files it includes),
// strictly: unknown, missing, mistyped and out-of-range keys are yamlcfg::ConfigError with
// file:line:column and the key path. Degrees become radians here, once.
#include <string>
#include <vector>

#include "sim/config/yaml_reader.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

/// What load_scenario may leave out. A Monte Carlo sample of a scenario already read whole needs
/// neither: its drawn values are in samples.csv, and it flies only the selected variants.
struct LoadOptions {
  /// Write Scenario::resolved_yaml (the configuration as flown, a run directory's
  /// config.resolved.yaml): a tenth of the time of loading.
  bool resolved_text = true;
  /// Non-empty: only these sensor variants are read into Scenario::imus; the others' keys are
  /// taken as read, unchecked, and their names still name variants (run.imus, sweep.base).
  std::vector<std::string> only_imus;
};

/// overrides: the command line's --set "key.path=value" texts, applied before validation.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {},
                       const LoadOptions& options = {});

}  // namespace wtsim::sim
