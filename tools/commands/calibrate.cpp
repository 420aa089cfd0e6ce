// wtsim calibrate: the memo's rate-table calibration, from data or simulated through a gyro chain.
#include <iostream>

#include "command.hpp"
#include "common.hpp"
#include "sim/analysis/calibration.hpp"
#include "sim/config/load.hpp"
#include "sim/config/yaml_reader.hpp"
#include "sim/io/files.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  std::string data, out, simulate, config;
  std::vector<std::string> sets;
  sim::ProcedureParams procedure;
  long long seed = 1;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "The memo's rate-table calibration (sec. 2.2, eqs. 1-15).\n"
      "  wtsim calibrate DATA.csv [--out CAL.yaml]\n"
      "      least squares for each sensor's f = C e [V per deg/s], bias [V], their standard deviations\n"
      "      (eq. 9, on the per-setting means), and the compensation of eq. 15 (pseudo-inverse for q > 3).\n"
      "      DATA.csv: columns x_deg_s, y_deg_s, z_deg_s and one column per sensor ending in _V.\n"
      "  wtsim calibrate --simulate IMU [--out DATA.csv] [--seed S]\n"
      "      runs the procedure through the variant's gyro chain: each axis in turn, -10..+10 deg/s in\n"
      "      2 deg/s steps, table accuracy 0.025 %, 4th-order 10 Hz low-pass, 10 s at 10 Hz per setting.");
  auto& p = o.procedure;
  cmd.add_option("data", o.data, "rate-table CSV to calibrate from");
  cmd.add_option("--out", o.out, "write the result (CAL.yaml, or with --simulate the data CSV) here");
  cmd.add_option("--simulate", o.simulate, "simulate the procedure with this sensor variant instead");
  cmd.add_option("--seed", o.seed, "seed of the simulated procedure (default 1)")->check(integer_in(0));
  cmd.add_option("--max-rate", p.max_rate_deg_s, "largest table rate [deg/s] (default 10)")->check(number_in(0, 1000, true));
  cmd.add_option("--step", p.step_deg_s, "table rate step [deg/s] (default 2)")->check(number_in(0, 1000, true));
  cmd.add_option("--record", p.record_s, "record per setting [s] (default 10)")->check(number_in(0, 3600, true));
  cmd.add_option("--sample-rate", p.sample_hz, "sample rate [Hz] (default 10)")->check(number_in(0, 10000, true));
  cmd.add_flag("--diagonals", p.diagonals, "also rotate about the four body diagonals (a skewed orientation)");
  cmd.add_option("--config", o.config, "config for --simulate (default config/table4.yaml)");
  cmd.add_option("--set", o.sets, "override a config value (with --simulate)")->take_all();
}

/// --simulate: the rate-table CSV of the procedure flown through the variant's gyro chain.
int simulate(const Options& o) {
  const auto sc = sim::load_scenario(o.config.empty() ? default_config() : o.config, o.sets);
  if (!sc.imus.count(o.simulate)) {
    std::cerr << "wtsim calibrate: --simulate: unknown sensor variant \"" << o.simulate << "\"\n";
    return kExitUsage;
  }
  const std::string csv = sim::simulate_rate_table(sc, o.simulate, o.procedure, static_cast<std::uint64_t>(o.seed));
  if (o.out.empty()) std::cout << csv;
  else { io::write_file_atomic(o.out, csv); std::cerr << "wtsim calibrate: rate-table data in " << o.out << "\n"; }
  return 0;
}

int run(const Options& o) {
  try {
    if (!o.simulate.empty()) return simulate(o);
    if (o.data.empty()) { std::cerr << "wtsim calibrate: give DATA.csv or --simulate IMU (see --help)\n"; return kExitUsage; }
    const auto cal = sim::calibrate(sim::read_rate_table(o.data));
    const std::string yaml = sim::calibration_yaml(cal);
    std::cout << yaml;
    if (!cal.has_compensation) std::cerr << "wtsim calibrate: no compensation: " << cal.refusal << "\n";
    if (!o.out.empty()) io::write_file_atomic(o.out, yaml);
    return 0;
  } catch (const yamlcfg::ConfigError& e) {  // --simulate's config: worded as every command's config error
    std::cerr << "wtsim: config error: " << e.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace

/// Data that cannot calibrate (sim::CalibrationError) is the user's mistake.
Command calibrate_command() { return make_command<Options, sim::CalibrationError>("calibrate", add_options, run); }

}  // namespace wtsim::cli
