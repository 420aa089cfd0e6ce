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
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"
#include "sim/run_dir.hpp"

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

/// After a stop signal (sim/interrupt.hpp): "wtsim <command>: interrupted by SIGTERM: <what was
/// left>" on stderr, one line, and 128 + the signal (130 SIGINT, 143 SIGTERM), as a shell reports it.
inline int interrupted(const std::string& command, int sig, const std::string& left) {
  std::cerr << "wtsim " << command << ": interrupted by " << sim::signal_name(sig) << (left.empty() ? "" : ": ") << left
            << "\n";
  return 128 + sig;
}

/// A Command whose two functions share one `Options` value: add_options fills in where CLI11
/// writes, run reads it after the parse. What run throws is reported by fail(): a `UsageError`
/// (the user's mistake: bad input, directory or value), an unusable output directory
/// (io::OutputDirError) or an untrustworthy run directory (run_dir::ManifestError) as exit
/// kExitUsage, a stop signal (sim::Interrupted) as 128 + the signal, any other exception as exit 1.
/// A signal that arrived while the command finished anyway is reported too.
template <class Options, class UsageError = void>
Command make_command(std::string name, void (*add_options)(CLI::App&, Options&), int (*run)(const Options&)) {
  auto options = std::make_shared<Options>();
  return {name, [options, add_options](CLI::App& sub) { add_options(sub, *options); },
          [options, run, name] {
            int rc = 1;
            try {
              try {
                if constexpr (std::is_void_v<UsageError>) {
                  rc = run(*options);
                } else {
                  try {
                    rc = run(*options);
                  } catch (const UsageError& e) {
                    rc = fail(name, e, kExitUsage);
                  }
                }
              } catch (const io::OutputDirError& e) {
                rc = fail(name, e, kExitUsage);
              } catch (const sim::run_dir::ManifestError& e) {
                rc = fail(name, e, kExitUsage);
              }
            } catch (const sim::Interrupted& e) {
              return interrupted(name, e.signal(), e.what());
            } catch (const std::exception& e) {
              rc = fail(name, e, 1);
            }
            if (const int sig = sim::interrupt_signal()) return interrupted(name, sig, rc == 0 ? "after it had finished its work" : "");
            return rc;
          }};
}

/// Every subcommand, in the order `wtsim --help` lists them.
std::vector<Command> commands();

}  // namespace wtsim::cli
