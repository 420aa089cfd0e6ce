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
/// none of it: its drawn values are in samples.csv, it flies only the selected variants, and a
/// stability-only sample flies no case at all.
struct LoadOptions {
  /// Write Scenario::resolved_yaml (the configuration as flown, a run directory's
  /// config.resolved.yaml): a tenth of the time of loading.
  bool resolved_text = true;
  /// Non-empty: only these sensor variants are read into Scenario::imus; the others' keys are
  /// taken as read, unchecked, and their names still name variants (run.imus, sweep.base).
  std::vector<std::string> only_imus;
  /// Read the cases (Scenario::cases, faults): false leaves both empty and takes case_defaults,
  /// initial_state, cases and faults as read, unchecked (the nominal load has checked them).
  bool cases = true;
  /// Compute Scenario::config_sha256 (the digest of every byte read; a batch's manifest records
  /// it). false leaves it empty: the digest of the configuration's files costs a load as much as
  /// a tenth of the sample's other reading.
  bool digest = true;
  /// Read the configuration's files again to tell whether the tree an earlier load built from
  /// them still holds (yamlcfg::Reuse::checked). false takes that tree as it is
  /// (yamlcfg::Reuse::trusted): a Monte Carlo sample then flies the bytes its run's nominal load
  /// read and the manifest's digest covers, whatever happens to the files during the run.
  bool reread_files = true;
};

/// overrides: the command line's --set "key.path=value" texts, applied before validation.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {},
                       const LoadOptions& options = {});

}  // namespace wtsim::sim
