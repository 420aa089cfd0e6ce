// wtsim plan: the Cramér-Rao bound of each derivative a case would give, before flying it.
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/analysis/plan.hpp"
#include "sim/io/files.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  std::string cases, imus, out = "plan";
  int records = 1;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Predict, before any run, the Cramer-Rao bound of every aerodynamic derivative each case would give with\n"
      "each IMU variant: the linear model of the rig about the case's trim with the SAS off, the case's input,\n"
      "the tunnel turbulence as process noise (a steady-state Kalman filter) and each sensor chain's noise,\n"
      "quantisation (q^2/12) and delays. Writes OUT/plan.csv: case, imu, derivative, crb_std_error,\n"
      "crb_relative_pct [% of |true|], true_value, records.\n"
      "--records N: the bound of N repeats of each case pooled in one estimate, each in its own turbulence\n"
      "(fly them with `wtsim run --seeds N`; `wtsim identify` pools the seeds): 1/sqrt(N) of one record's.\n"
      "Exit code: 0 done, 2 bad command line or config.");
  add_config_options(cmd, o.config);
  cmd.add_option("--cases", o.cases, "comma list of case ids, '*' and '?' globs (default: every response case)")
      ->check(non_empty_list());
  cmd.add_option("--imu", o.imus, "comma list of sensor variants (default: every variant)")->check(non_empty_list());
  cmd.add_option("--records", o.records, "repeats of each case pooled in the estimate (default: 1)")
      ->check(CLI::Range(1, 1000000));
  cmd.add_option("--out", o.out, "output directory (default: plan)");
}

int run(const Options& o) {
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  sim::PlanOptions po;
  po.case_patterns = split_list(o.cases);
  po.imus = split_list(o.imus);
  po.records = o.records;
  const auto rows = sim::plan(*sc, po);
  io::ensure_directory(o.out);
  io::write_file_atomic(o.out + "/plan.csv", sim::plan_csv(rows));
  return 0;
}

}  // namespace

/// A case list or variant that matches nothing (std::invalid_argument) is the user's mistake.
Command plan_command() { return make_command<Options, std::invalid_argument>("plan", add_options, run); }

}  // namespace wtsim::cli
