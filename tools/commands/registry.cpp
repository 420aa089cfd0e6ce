// The subcommands of wtsim, in the order --help lists them. A new command: its own file in this
// folder, defining `Command x_command()`, and its two lines here.
#include "command.hpp"

namespace wtsim::cli {

Command run_command();
Command merge_command();
Command trim_command();
Command spec_command();
Command calibrate_command();
Command stability_command();
Command gains_command();
Command sweep_command();
Command montecarlo_command();
Command report_command();
Command identify_command();
Command plan_command();
Command compare_command();
Command show_command();
Command plot_command();

std::vector<Command> commands() {
  return {run_command(),       merge_command(), trim_command(),  spec_command(),    calibrate_command(),
          stability_command(), gains_command(), sweep_command(), montecarlo_command(), report_command(), identify_command(),
          plan_command(),      compare_command(), show_command(), plot_command()};
}

}  // namespace wtsim::cli
