// A wtsim subcommand as data: its name, how it adds its options, how it runs. main() walks the
// registry and knows no command by name; a new command is its own file plus one line in registry.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace wtsim::cli {

struct Command {
  std::string name;
  /// Gives the subcommand its description and binds its options to values the command owns.
  std::function<void(CLI::App& sub)> add_options;
  /// Runs on the parsed values; returns the process's exit code.
  std::function<int()> run;
};

/// A Command whose two functions share one `Options` value: add_options fills in where CLI11
/// writes, run reads it after the parse.
template <class Options>
Command make_command(std::string name, void (*add_options)(CLI::App&, Options&), int (*run)(const Options&)) {
  auto options = std::make_shared<Options>();
  return {std::move(name), [options, add_options](CLI::App& sub) { add_options(sub, *options); },
          [options, run] { return run(*options); }};
}

/// Every subcommand, in the order `wtsim --help` lists them.
std::vector<Command> commands();

}  // namespace wtsim::cli
