// wtsim: cable-mount wind-tunnel flight simulator of the NAL 5% spaceplane model (NAL TM-705).
// The command line: each subcommand lives in tools/commands/ and is listed in its registry.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "commands/command.hpp"
#include "commands/common.hpp"
#include "wtsim/version.hpp"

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
    if (*subcommands[i]) return commands[i].run();
  return wtsim::cli::kExitUsage;  // not reached: the parse demands exactly one subcommand
}
