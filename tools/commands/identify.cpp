// wtsim identify: the aerodynamic derivatives estimated from the records of a `wtsim run`.
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/analysis/identify.hpp"
#include "sim/interrupt.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  sim::IdentifyOptions identify;  ///< run_dir, out_dir, config and overrides straight from the command line
  std::string method = "both", cases, imus;
  bool no_ranking = false, quiet = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Identify the aerodynamic derivatives from the records of a `wtsim run` directory, per IMU variant,\n"
      "from what each variant measured (rates, specific force, attitude, position, surface positions, cable\n"
      "tensions; never the truth columns), and compare them with the config's true values. Writes\n"
      "OUT/identify.csv (imu, method, derivative, estimate, std_error, true_value, error_pct [%], identifiable,\n"
      "meets_1pct, reason, ...; no estimate where the data cannot identify a derivative unless --all-estimates),\n"
      "OUT/input_ranking.csv (which input identifies which derivative best) and OUT/identify_errors.png.\n"
      "  equation-error: least squares (instrumental variables) on the force and moment coefficients with the\n"
      "                  cable loads removed; standard errors corrected for residual autocorrelation.\n"
      "  output-error:   Gauss-Newton on the equations of motion driven by the measured surfaces, from the\n"
      "                  equation-error estimates; Fisher-information standard errors, same correction.\n"
      "  filter-error:   maximum likelihood with the turbulence as process noise: the output-error model with\n"
      "                  gust states and noise on the angular-rate equations (their intensities chosen by\n"
      "                  likelihood: identify.csv gust_scale, rate_noise_rad_s_rts), a steady-state Kalman\n"
      "                  filter for the innovations, the measurement noise estimated alongside; Fisher\n"
      "                  information of the innovations, same correction. In smooth flow: output error.\n"
      "DIR may hold a batch flown with several seeds (runs/<case>__<imu>__s<seed>.csv): each seed is a record.\n"
      "DIR must be finished (its manifest.json) and unchanged since (every file's SHA-256 as the manifest\n"
      "says, no run file it does not list).\n"
      "Exit code: 0 done, 1 a failure while identifying, 2 bad command line, directory or config, or OUT in\n"
      "use by another wtsim; 130/143 stopped by SIGINT/SIGTERM.");
  auto& id = o.identify;
  add_run_dir_option(cmd, id.run_dir);
  cmd.add_option("--out", id.out_dir, "output directory (default: DIR/identify)");
  cmd.add_option("--cases", o.cases, "comma list of case ids, '*' and '?' globs (default: every response case in DIR)")
      ->check(non_empty_list());
  cmd.add_option("--imu", o.imus, "comma list of sensor variants (default: every variant in DIR)")
      ->check(non_empty_list());
  cmd.add_option("--method", o.method,
                 "equation-error, output-error, both (the two, default), filter-error, or all (the three)")
      ->check(CLI::IsMember({"equation-error", "output-error", "both", "filter-error", "all"}));
  cmd.add_option("--config", id.config,
                 "config for the true values and the rig data (default: DIR/config.resolved.yaml, the run's own;\n"
                 "in a directory without one, the config DIR/manifest.json names, with a warning)");
  cmd.add_option("--set", id.overrides,
                 "override a config value: key.path=value (repeatable); config.resolved.yaml already holds the run's")
      ->take_all();
  cmd.add_flag("--no-ranking", o.no_ranking, "skip the per-input fits (input_ranking.csv)");
  cmd.add_flag("--all-estimates", o.identify.all_estimates,
               "write estimate and std_error also for derivatives that are not identifiable (identifiable stays\n"
               "0; empty only where the data carry no information): for studies of the estimator itself");
  add_quiet_option(cmd, o.quiet);
}

int run(const Options& o) {
  sim::IdentifyOptions id = o.identify;
  id.case_patterns = split_list(o.cases);
  id.imus = split_list(o.imus);
  id.input_ranking = !o.no_ranking;
  id.progress = sim::progress_style(o.quiet);
  id.method = o.method == "equation-error" ? sim::IdentifyMethod::equation_error
            : o.method == "output-error"   ? sim::IdentifyMethod::output_error
            : o.method == "filter-error"   ? sim::IdentifyMethod::filter_error
            : o.method == "all"            ? sim::IdentifyMethod::all
                                           : sim::IdentifyMethod::both;
  const sim::InterruptHandler stop_on_signal;
  const auto r = sim::identify(id);
  for (const auto& w : r.warnings) std::cerr << "wtsim identify: warning: " << w << "\n";
  const std::string out = id.out_dir.empty() ? id.run_dir + "/identify" : id.out_dir;
  if (run_plot("identify.py", {out + "/identify.csv", out + "/identify_errors.png"}) != 0) return plotting_failed("identify");
  return 0;
}

}  // namespace

/// A bad directory, case list or config (std::invalid_argument) is the user's mistake.
Command identify_command() { return make_command<Options, std::invalid_argument>("identify", add_options, run); }

}  // namespace wtsim::cli
