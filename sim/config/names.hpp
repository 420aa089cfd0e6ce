#pragma once
// Names from the config that become parts of file names: case ids and sensor-variant names (the
// keys of `imus:`) make each run's file, runs/<case>__<imu>.csv or runs/<case>__<imu>__s<seed>.csv
// (sim/run_dir.hpp), and are what --cases and --imu select. One rule for all of them, checked
// when the config is loaded, so that no name can leave the output directory, hide as a dot file,
// or make a run file's name split ambiguously at its "__":
//
//   1 to 64 bytes of A-Z a-z 0-9 . _ + -, not starting with '.', neither starting nor ending
//   with '_', and without "__".
#include <cstddef>
#include <string>
#include <string_view>

namespace wtsim::sim {

inline constexpr std::size_t kMaxNameBytes = 64;

/// The rule as a message's "expected ..." text.
std::string safe_name_rule();

/// Why `name` breaks the rule ("a '/'", "a leading '.'", ...), or "" when it is a safe name.
std::string safe_name_problem(std::string_view name);

}  // namespace wtsim::sim
