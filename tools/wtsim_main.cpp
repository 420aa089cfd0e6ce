// wtsim: cable-mount wind-tunnel flight simulator of the NAL 5% spaceplane model (NAL TM-705).
// The command line: each subcommand lives in tools/commands/ and is listed in its registry.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "commands/command.hpp"
#include "commands/common.hpp"
#include "wtsim/version.hpp"

namespace {

/// The command's exit code, once what it printed has reached standard output: a full disk, a
/// closed pipe or /dev/full loses the results (trim's YAML, spec's table) and must not exit 0.
/// Both streams are flushed and stdout closed, so a write error the C library has kept back
/// shows here; exit 1 with a message (the command failed; the user's input was fine).
int stdout_written(int rc) {
  errno = 0;
  std::cout.flush();
  const bool cout_ok = static_cast<bool>(std::cout);
  const int cout_errno = errno;
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0 && !std::ferror(stdout);
  const int flush_errno = errno ? errno : cout_errno;
  errno = 0;
  const bool closed = std::fclose(stdout) == 0;
  const int close_errno = errno;
  if (cout_ok && flushed && closed) return rc;
  const int e = flush_errno ? flush_errno : close_errno;
  std::fprintf(stderr, "wtsim: cannot write the results to standard output%s%s\n", e ? ": " : "", e ? std::strerror(e) : "");
  return rc == 0 ? 1 : rc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wtsim " + std::string(wtsim::kVersion) +
               ": cable-mount wind-tunnel flight simulator of the NAL 5% spaceplane model (NAL TM-705).\n"
               "Units: SI inside; every YAML key and CSV column carries its unit in its name."};
  app.set_version_flag("--version", std::string("wtsim ") + wtsim::kVersion);
  app.require_subcommand(1);

  std::vector<wtsim::cli::Command> commands = wtsim::cli::commands();
  std::vector<CLI::App*> subcommands;
  for (auto& c : commands) {
    subcommands.push_back(app.add_subcommand(c.name));
    c.add_options(*subcommands.back());
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return wtsim::cli::kExitUsage;
  }
  for (std::size_t i = 0; i < commands.size(); ++i)
    if (*subcommands[i]) return stdout_written(commands[i].run());
  return wtsim::cli::kExitUsage;  // not reached: the parse demands exactly one subcommand
}
