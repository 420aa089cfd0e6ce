// A wtsim subcommand as data: its name, how it adds its options, how it runs. main() walks the
// registry and knows no command by name; a new command is its own file plus one line in registry.cpp.
// What a command throws is reported here, in one place, with the command's name.
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common.hpp"

namespace wtsim::cli {

struct Command {
  std::string name;
  /// Gives the subcommand its description and binds its options to values the command owns.
  std::function<void(CLI::App& sub)> add_options;
  /// Runs on the parsed values; returns the process's exit code.
  std::function<int()> run;
};

/// "wtsim <command>: <what>" on stderr, then `code`: how a command reports what stopped it.
inline int fail(const std::string& command, const std::exception& e, int code) {
  std::cerr << "wtsim " << command << ": " << e.what() << "\n";
  return code;
}

/// A Command whose two functions share one `Options` value: add_options fills in where CLI11
/// writes, run reads it after the parse. What run throws is reported by fail(): a `UsageError`
/// (the user's mistake: bad input, directory or value) as exit kExitUsage, any other exception as
/// exit 1.
template <class Options, class UsageError = void>
Command make_command(std::string name, void (*add_options)(CLI::App&, Options&), int (*run)(const Options&)) {
  auto options = std::make_shared<Options>();
  return {name, [options, add_options](CLI::App& sub) { add_options(sub, *options); },
          [options, run, name] {
            try {
              if constexpr (std::is_void_v<UsageError>) {
                return run(*options);
              } else {
                try {
                  return run(*options);
                } catch (const UsageError& e) {
                  return fail(name, e, kExitUsage);
                }
              }
            } catch (const std::exception& e) {
              return fail(name, e, 1);
            }
          }};
}

/// Every subcommand, in the order `wtsim --help` lists them.
std::vector<Command> commands();

}  // namespace wtsim::cli
