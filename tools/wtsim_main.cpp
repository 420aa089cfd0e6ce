// wtsim: cable-mount wind-tunnel flight simulator of the NAL 5% spaceplane model (NAL TM-705).
// The command line is wired here and nowhere else.
#include <unistd.h>
#include "models/common/units.hpp"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>
#include <tuple>

#include "sim/io/csv.hpp"

#include "sim/batch.hpp"
#include "sim/analysis/calibration.hpp"
#include "sim/analysis/identify.hpp"
#include "sim/merge.hpp"
#include "sim/run_dir.hpp"
#include "sim/io/files.hpp"
#include "sim/analysis/spec.hpp"
#include "sim/analysis/stability.hpp"
#include "sim/analysis/sweep.hpp"
#include "sim/config/load.hpp"
#include "sim/trim.hpp"
#include "wtsim/version.hpp"

namespace {
constexpr int kExitUsage = 2;

/// The default config: ./config/table4.yaml, else the one beside the executable's source tree.
std::string default_config() {
  namespace fs = std::filesystem;
  if (fs::exists("config/table4.yaml")) return "config/table4.yaml";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path p = exe.parent_path().parent_path() / "config" / "table4.yaml";
    if (fs::exists(p)) return p.string();
  }
  return "config/table4.yaml";
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') { if (!cur.empty()) out.push_back(cur); cur.clear(); }
    else if (c != ' ') cur += c;
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

/// An integer option within [lo, hi], as "expected ..., found ...". CLI11's Range also says "not in
/// range" for "abc", and its NonNegativeNumber prints the largest double as the bound.
CLI::Validator integer_in(long long lo, long long hi = std::numeric_limits<long long>::max()) {
  const bool open = hi == std::numeric_limits<long long>::max();
  const std::string range = open ? ">= " + std::to_string(lo) : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec == std::errc() && end == text.data() + text.size() && v >= lo && v <= hi) return {};
        return "expected an integer " + range + ", found \"" + text + "\"";
      },
      "INT " + range);
}

void print_trim_yaml(const wtsim::sim::TrimResult& t, const wtsim::sim::Scenario& sc) {
  auto f = [](double v) { char b[64]; std::snprintf(b, sizeof b, "%.9g", v == 0 ? 0.0 : v); return std::string(b); };
  std::cout << "wind_mps: " << f(t.wind_mps) << "\n"
            << "alpha_deg: " << f(t.alpha * wtsim::units::kDegPerRad) << "\n"
            << "beta_deg: " << f(t.beta * wtsim::units::kDegPerRad) << "\n"
            << "phi_deg: " << f(t.euler(0) * wtsim::units::kDegPerRad) << "\n"
            << "theta_deg: " << f(t.euler(1) * wtsim::units::kDegPerRad) << "\n"
            << "psi_deg: " << f(t.euler(2) * wtsim::units::kDegPerRad) << "\n"
            << "de_deg: " << f(t.surfaces(0) * wtsim::units::kDegPerRad) << "\n"
            << "da_deg: " << f(t.surfaces(1) * wtsim::units::kDegPerRad) << "\n"
            << "dr_deg: " << f(t.surfaces(2) * wtsim::units::kDegPerRad) << "\n"
            << "x_m: " << f(t.x(0)) << "\n"
            << "y_m: " << f(t.x(1)) << "\n"
            << "z_m: " << f(t.x(2)) << "\n";
  for (std::size_t i = 0; i < t.tensions_N.size(); ++i)
    std::cout << "T_" << sc.plant.cables[i].name << "_N: " << f(t.tensions_N[i]) << "\n";
  std::cout << "residual_max: " << f(t.residual_max) << "\n"
            << "iterations: " << t.iterations << "\n";
}


/// A word for /bin/sh: single-quoted, with each ' written as '\''.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs tools/plots/<script> with Debian's python3 (matplotlib from tools/setup); its exit code.
int run_plot(const std::string& script, const std::vector<std::string>& args) {
  std::string cmd = "/usr/bin/python3 " + shell_quote(std::string(WTSIM_SOURCE_DIR) + "/tools/plots/" + script);
  for (const auto& a : args) cmd += " " + shell_quote(a);
  return std::system(cmd.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wtsim " + std::string(wtsim::kVersion) +
               ": cable-mount wind-tunnel flight simulator of the NAL 5% spaceplane model (NAL TM-705).\n"
               "Units: SI inside; every YAML key and CSV column carries its unit in its name."};
  app.set_version_flag("--version", std::string("wtsim ") + wtsim::kVersion);
  app.require_subcommand(1);

  std::string config;
  std::vector<std::string> sets;
  auto add_common = [&](CLI::App* c) {
    c->add_option("config", config, "root config file (default: config/table4.yaml)");
    c->add_option("--set", sets, "override a config value: key.path=value (repeatable), e.g. "
                                 "--set airframe.mass_kg=31 --set 'cases[0].amplitude_deg=2'")
        ->take_all()->allow_extra_args(false);
  };

  wtsim::sim::BatchOptions bo;
  std::string cases_arg, imu_arg;
  long long seed = -1;
  CLI::App* run = app.add_subcommand("run",
      "Fly every selected Table 4 case with every selected IMU variant and write\n"
      "DIR/runs/<case>__<imu>.csv, DIR/summary.csv and DIR/manifest.json.\n"
      "Exit code: 0 every run ok, 1 some run not ok (all files still written), 2 bad command line or config.");
  add_common(run);
  run->add_option("--out", bo.out_dir, "output directory (default: results)");
  run->add_option("--cases", cases_arg, "comma list of case ids, '*' and '?' globs (e.g. 19-*,20-0?); default all");
  run->add_option("--imu", imu_arg, "comma list of sensor variants, or all (default: the config's run.imus)");
  run->add_option("--jobs", bo.jobs, "parallel runs (default 1); output is identical for any value")
      ->check(integer_in(1, 256));
  run->add_option("--seed", seed, "global seed (default: the config's run.seed); same seed, same bytes")
      ->check(integer_in(0));
  bool no_history = false;
  run->add_flag("--no-history", no_history, "write summary.csv and manifest.json only, no time histories (for timing)");
  std::string shard_arg;
  run->add_option("--shard", shard_arg,
                  "K/N: fly only shard K of N (runs i with i mod N = K-1 of the batch sorted by case, then\n"
                  "IMU), e.g. one per cluster job; join the N output directories with `wtsim merge`");

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  CLI::App* merge_cmd = app.add_subcommand("merge",
      "Join the output directories of `wtsim run --shard K/N` (every K of one N, same config and seed)\n"
      "into one: runs/* copied after checking each file's SHA-256 against its shard's manifest,\n"
      "summary.csv rebuilt in the batch's order (byte-identical to an unsharded run), manifest.json last.\n"
      "Exit code: 0 merged and every run ok, 1 merged but some run not ok, 2 the directories do not\n"
      "make up one batch (a shard missing, twice, unfinished, from another config or seed).");
  merge_cmd->add_option("dirs", merge_dirs, "the shard output directories")->required();
  merge_cmd->add_option("--out", merge_out, "the merged output directory")->required();

  double wind = 0;
  CLI::App* trim_cmd = app.add_subcommand("trim",
      "Print the trim (equilibrium with the SAS engaged) at a wind speed as YAML:\n"
      "alpha, attitude and surfaces [deg], position [m], cable tensions [N], residual_max\n"
      "(largest state-derivative magnitude at the solution, SI units).");
  add_common(trim_cmd);
  trim_cmd->add_option("--wind", wind, "tunnel wind speed [m/s]")->required()->check(CLI::Range(0.1, 100.0));

  std::string spec_imus, spec_format = "table";
  CLI::App* spec_cmd = app.add_subcommand("spec",
      "Measure each sensor variant against the memo's Table 1 by driving its IMU chains with test\n"
      "signals (constant rates and accelerations across the range, slow ramps, 10 Hz sines) and print\n"
      "required, measured, unit and pass for each row: rate range, accuracy (%FS), resolution,\n"
      "sensitivity, gain variation and phase at 10 Hz, the delay that phase means, and the same for\n"
      "acceleration.");
  add_common(spec_cmd);
  spec_cmd->add_option("--imu", spec_imus, "comma list of variants (default: every variant in the config)");
  spec_cmd->add_option("--format", spec_format, "table or csv (columns imu,item,required,measured,unit,pass,note)")
      ->check(CLI::IsMember({"table", "csv"}));

  std::string cal_data, cal_out, cal_sim;
  wtsim::sim::ProcedureParams proc;
  long long cal_seed = 1;
  CLI::App* cal_cmd = app.add_subcommand("calibrate",
      "The memo's rate-table calibration (sec. 2.2, eqs. 1-15).\n"
      "  wtsim calibrate DATA.csv [--out CAL.yaml]\n"
      "      least squares for each sensor's f = C e [V per deg/s], bias [V], their standard deviations\n"
      "      (eq. 9, on the per-setting means), and the compensation of eq. 15 (pseudo-inverse for q > 3).\n"
      "      DATA.csv: columns x_deg_s, y_deg_s, z_deg_s and one column per sensor ending in _V.\n"
      "  wtsim calibrate --simulate IMU [--out DATA.csv] [--seed S]\n"
      "      runs the procedure through the variant's gyro chain: each axis in turn, -10..+10 deg/s in\n"
      "      2 deg/s steps, table accuracy 0.025 %, 4th-order 10 Hz low-pass, 10 s at 10 Hz per setting.");
  cal_cmd->add_option("data", cal_data, "rate-table CSV to calibrate from");
  cal_cmd->add_option("--out", cal_out, "write the result (CAL.yaml, or with --simulate the data CSV) here");
  cal_cmd->add_option("--simulate", cal_sim, "simulate the procedure with this sensor variant instead");
  cal_cmd->add_option("--seed", cal_seed, "seed of the simulated procedure (default 1)")->check(integer_in(0));
  cal_cmd->add_option("--max-rate", proc.max_rate_deg_s, "largest table rate [deg/s] (default 10)")->check(CLI::PositiveNumber);
  cal_cmd->add_option("--step", proc.step_deg_s, "table rate step [deg/s] (default 2)")->check(CLI::PositiveNumber);
  cal_cmd->add_option("--record", proc.record_s, "record per setting [s] (default 10)")->check(CLI::PositiveNumber);
  cal_cmd->add_option("--sample-rate", proc.sample_hz, "sample rate [Hz] (default 10)")->check(CLI::PositiveNumber);
  cal_cmd->add_flag("--diagonals", proc.diagonals, "also rotate about the four body diagonals (a skewed orientation)");
  std::string cal_config;
  cal_cmd->add_option("--config", cal_config, "config for --simulate (default config/table4.yaml)");
  cal_cmd->add_option("--set", sets, "override a config value (with --simulate)")->take_all();

  double stab_wind = 35;
  std::string stab_imus = "fog_analog", stab_format = "table", stab_matrices;
  bool stab_margins = false;
  CLI::App* stab_cmd = app.add_subcommand("stability",
      "Linearise about the trim at --wind (central differences, checked against a second step) and\n"
      "print the modes with the SAS off and on (continuous), and the sampled-data loop per IMU\n"
      "(computer period, sensor holds, latencies and filters, exactly discretised): real part [1/s],\n"
      "imaginary part [rad/s], frequency [Hz], damping ratio, mode name. With --margins: gain [dB],\n"
      "phase [deg] and delay [ms] margins of the pitch, roll and yaw loops broken at the actuator.");
  add_common(stab_cmd);
  stab_cmd->add_option("--wind", stab_wind, "tunnel wind speed [m/s] (default 35)")->check(CLI::Range(0.1, 100.0));
  stab_cmd->add_option("--imu", stab_imus, "comma list of variants for the sampled loop (default fog_analog)");
  stab_cmd->add_option("--format", stab_format, "table, csv or yaml")->check(CLI::IsMember({"table", "csv", "yaml"}));
  stab_cmd->add_flag("--margins", stab_margins, "print loop margins instead of modes");
  stab_cmd->add_option("--matrices", stab_matrices, "also write A, B, C, D with state, input and output names (YAML)");
  std::string stab_plot;
  stab_cmd->add_option("--plot", stab_plot, "also draw the eigenvalue map (s-plane, SAS off and on, per IMU) to this PNG");

  std::string sw_case, sw_base, sw_bits, sw_update, sw_out = "sweep";
  int sw_seeds = 0, sw_jobs = 1;
  CLI::App* sw_cmd = app.add_subcommand("sweep",
      "Trade study of the memo's remedy (sec. 3.3 (2)): the base variant's gyro output rebuilt for\n"
      "each word length (bits) and update period, the case flown with seeds 1..N, and\n"
      "DIR/sweep.csv (bits, update_ms, seeds, osc_index_deg_s_mean, osc_index_deg_s_std, ...) and a\n"
      "heat map DIR/sweep_osc_index.png written. Defaults from the config's sweep: section.");
  add_common(sw_cmd);
  sw_cmd->add_option("--case", sw_case, "case id (default: sweep.case)");
  sw_cmd->add_option("--base", sw_base, "base sensor variant (default: sweep.base)");
  sw_cmd->add_option("--bits", sw_bits, "comma list of word lengths (default: sweep.bits)");
  sw_cmd->add_option("--update-ms", sw_update, "comma list of update periods [ms] (default: sweep.update_ms)");
  sw_cmd->add_option("--seeds", sw_seeds, "seeds per combination (default: sweep.seeds)")->check(CLI::Range(1, 1000));
  sw_cmd->add_option("--jobs", sw_jobs, "parallel runs (default 1)")->check(integer_in(1, 256));
  sw_cmd->add_option("--out", sw_out, "output directory (default: sweep)");

  std::string rep_dir;
  CLI::App* rep_cmd = app.add_subcommand("report",
      "Write DIR/report.md and DIR/figures/*.png from a `wtsim run` output directory: responses like\n"
      "figs. 18-19 (true and measured rate, surface, one line per IMU), control OFF->ON transients like\n"
      "fig. 16, alpha against wind over the quasi-static trim, a metrics table, and the memo's findings\n"
      "with the measured numbers. Uses python3-matplotlib (tools/setup installs it).");
  rep_cmd->add_option("dir", rep_dir, "the output directory of wtsim run")->required();
  rep_cmd->add_option("--config", config, "config for the trim curve (default config/table4.yaml)");

  wtsim::sim::IdentifyOptions id_opt;
  std::string id_method = "both", id_cases, id_imus;
  bool id_no_ranking = false;
  CLI::App* id_cmd = app.add_subcommand("identify",
      "Identify the aerodynamic derivatives from the records of a `wtsim run` directory, per IMU variant,\n"
      "from what each variant measured (rates, specific force, attitude, position, surface positions, cable\n"
      "tensions; never the truth columns), and compare them with the config's true values. Writes\n"
      "OUT/identify.csv (imu, method, derivative, estimate, std_error, true_value, error_pct [%], identifiable,\n"
      "meets_1pct, reason, ...; no estimate where the data cannot identify a derivative), OUT/input_ranking.csv\n"
      "(which input identifies which derivative best) and OUT/identify_errors.png.\n"
      "  equation-error: least squares (instrumental variables) on the force and moment coefficients with the\n"
      "                  cable loads removed; standard errors corrected for residual autocorrelation.\n"
      "  output-error:   Gauss-Newton on the equations of motion driven by the measured surfaces, from the\n"
      "                  equation-error estimates; Fisher-information standard errors, same correction.\n"
      "Exit code: 0 done, 1 a failure while identifying, 2 bad command line, directory or config.");
  id_cmd->add_option("dir", id_opt.run_dir, "the output directory of wtsim run")->required();
  id_cmd->add_option("--out", id_opt.out_dir, "output directory (default: DIR/identify)");
  id_cmd->add_option("--cases", id_cases, "comma list of case ids, '*' and '?' globs (default: every response case in DIR)");
  id_cmd->add_option("--imu", id_imus, "comma list of sensor variants (default: every variant in DIR)");
  id_cmd->add_option("--method", id_method, "equation-error, output-error or both (default both)")
      ->check(CLI::IsMember({"equation-error", "output-error", "both"}));
  id_cmd->add_option("--config", id_opt.config, "config for the true values and the rig data (default: the one DIR/manifest.json names)");
  id_cmd->add_option("--set", id_opt.overrides, "override a config value as the run did: key.path=value (repeatable)")->take_all();
  id_cmd->add_flag("--no-ranking", id_no_ranking, "skip the per-input fits (input_ranking.csv)");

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
    return kExitUsage;
  }
  if (*rep_cmd) {
    std::error_code ec;
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    const std::string summary = wtsim::sim::run_dir::summary_path(rep_dir);
    if (!std::filesystem::is_regular_file(summary)) {
      std::cerr << "wtsim report: " << summary << ": not found (give the directory of a wtsim run)\n";
      return kExitUsage;
    }
    const int rc = run_plot("report.py", {rep_dir, exe, config.empty() ? default_config() : config});
    if (rc != 0) { std::cerr << "wtsim report: the report script failed (python3-matplotlib; run tools/setup)\n"; return 1; }
    return 0;
  }
  if (*merge_cmd) {
    try {
      const auto r = wtsim::sim::merge_shards(merge_dirs, merge_out);
      std::cerr << "wtsim merge: " << r.summary_line << "\n";
      std::cout << merge_out << "\n";
      return r.not_ok ? 1 : 0;
    } catch (const wtsim::sim::MergeError& e) {
      std::cerr << "wtsim merge: " << e.what() << "\n";
      return kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "wtsim merge: " << e.what() << "\n";
      return 1;
    }
  }
  if (*id_cmd) {
    id_opt.case_patterns = split_list(id_cases);
    id_opt.imus = split_list(id_imus);
    id_opt.input_ranking = !id_no_ranking;
    id_opt.method = id_method == "equation-error" ? wtsim::sim::IdentifyMethod::equation_error
                  : id_method == "output-error"   ? wtsim::sim::IdentifyMethod::output_error
                                                  : wtsim::sim::IdentifyMethod::both;
    try {
      const auto r = wtsim::sim::identify(id_opt);
      for (const auto& w : r.warnings) std::cerr << "wtsim identify: warning: " << w << "\n";
      const std::string out = id_opt.out_dir.empty() ? id_opt.run_dir + "/identify" : id_opt.out_dir;
      if (run_plot("identify.py", {out + "/identify.csv", out + "/identify_errors.png"}) != 0) { std::cerr << "wtsim identify: plotting failed (python3-matplotlib; run tools/setup)\n"; return 1; }
      return 0;
    } catch (const std::invalid_argument& e) {
      std::cerr << "wtsim identify: " << e.what() << "\n";
      return kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "wtsim identify: " << e.what() << "\n";
      return 1;
    }
  }
  if (*cal_cmd) {
    try {
      if (!cal_sim.empty()) {
        const auto sc = wtsim::sim::load_scenario(cal_config.empty() ? default_config() : cal_config, sets);
        if (!sc.imus.count(cal_sim)) { std::cerr << "wtsim calibrate: --simulate: unknown sensor variant \"" << cal_sim << "\"\n"; return kExitUsage; }
        const std::string csv = wtsim::sim::simulate_rate_table(sc, cal_sim, proc, static_cast<std::uint64_t>(cal_seed));
        if (cal_out.empty()) std::cout << csv;
        else { wtsim::io::write_file_atomic(cal_out, csv); std::cerr << "wtsim calibrate: rate-table data in " << cal_out << "\n"; }
        return 0;
      }
      if (cal_data.empty()) { std::cerr << "wtsim calibrate: give DATA.csv or --simulate IMU (see --help)\n"; return kExitUsage; }
      const auto cal = wtsim::sim::calibrate(wtsim::sim::read_rate_table(cal_data));
      const std::string yaml = wtsim::sim::calibration_yaml(cal);
      std::cout << yaml;
      if (!cal.has_compensation) std::cerr << "wtsim calibrate: no compensation: " << cal.refusal << "\n";
      if (!cal_out.empty()) wtsim::io::write_file_atomic(cal_out, yaml);
      return 0;
    } catch (const wtsim::yamlcfg::ConfigError& e) {
      std::cerr << "wtsim: config error: " << e.what() << "\n";
      return kExitUsage;
    } catch (const wtsim::sim::CalibrationError& e) {
      std::cerr << "wtsim calibrate: " << e.what() << "\n";
      return kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "wtsim calibrate: " << e.what() << "\n";
      return 1;
    }
  }
  if (config.empty()) config = default_config();

  wtsim::sim::Scenario sc;
  try {
    sc = wtsim::sim::load_scenario(config, sets);
  } catch (const wtsim::yamlcfg::ConfigError& e) {
    std::cerr << "wtsim: config error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "wtsim: config error: " << config << ": " << e.what() << "\n";
    return kExitUsage;
  }

  if (*trim_cmd) {
    try {
      print_trim_yaml(wtsim::sim::trim(sc, wind), sc);
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "wtsim trim: " << e.what() << "\n";
      return 1;
    }
  }

  if (*spec_cmd) {
    std::vector<std::string> names = split_list(spec_imus);
    if (names.empty()) for (const auto& [n, v] : sc.imus) names.push_back(n);
    for (const auto& n : names)
      if (!sc.imus.count(n)) { std::cerr << "wtsim spec: --imu: unknown sensor variant \"" << n << "\"\n"; return kExitUsage; }
    std::vector<wtsim::sim::SpecRow> rows;
    try {
      for (const auto& n : names) for (auto& r : wtsim::sim::measure_spec(sc, n)) rows.push_back(r);
    } catch (const std::exception& e) {
      std::cerr << "wtsim spec: " << e.what() << "\n";
      return 1;
    }
    auto num = [](double v) { char b[64]; std::snprintf(b, sizeof b, "%.6g", v); return std::string(b); };
    if (spec_format == "csv") {
      std::cout << "imu,item,required,measured,unit,pass,note\n";
      for (const auto& r : rows)
        std::cout << r.imu << "," << r.item << "," << num(r.required) << "," << (r.measured_valid ? num(r.measured) : "n/a")
                  << ",\"" << r.unit << "\"," << (r.pass ? "true" : "false") << ",\"" << r.note << "\"\n";
    } else {
      std::printf("%-16s %-18s %10s %12s  %-5s %s\n", "imu", "item", "required", "measured", "pass", "unit");
      for (const auto& r : rows)
        std::printf("%-16s %-18s %10s %12s  %-5s %s%s\n", r.imu.c_str(), r.item.c_str(), num(r.required).c_str(),
                    r.measured_valid ? num(r.measured).c_str() : "n/a", r.pass ? "PASS" : "fail", r.unit.c_str(),
                    r.note.empty() ? "" : ("  (" + r.note + ")").c_str());
    }
    return 0;
  }

  if (*stab_cmd) {
    const std::vector<std::string> names = split_list(stab_imus);
    for (const auto& n : names)
      if (!sc.imus.count(n)) { std::cerr << "wtsim stability: --imu: unknown sensor variant \"" << n << "\"\n"; return kExitUsage; }
    try {
      const auto tr = wtsim::sim::trim(sc, stab_wind);
      const auto lm = wtsim::sim::linearize(sc, tr);
      if (!stab_matrices.empty()) {
        std::ostringstream o;
        auto mat = [&](const char* name, const Eigen::MatrixXd& M) {
          o << name << ":\n";
          for (long i = 0; i < M.rows(); ++i) {
            o << "  - [";
            for (long j = 0; j < M.cols(); ++j) o << (j ? ", " : "") << wtsim::io::format_number(M(i, j), 12);
            o << "]\n";
          }
        };
        auto list = [&](const char* name, const std::vector<std::string>& v) {
          o << name << ": [";
          for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
          o << "]\n";
        };
        o << "wind_mps: " << stab_wind << "\n# SI units: m, m/s, rad, rad/s; perturbations about the trim\n";
        list("states", lm.states); list("inputs", lm.inputs); list("outputs", lm.outputs);
        mat("A", lm.A); mat("B", lm.B); mat("C", lm.C); mat("D", lm.D);
        o << "step_disagreement: " << lm.max_step_disagreement << "\n";
        wtsim::io::write_file_atomic(stab_matrices, o.str());
      }
      auto num = [](double v) { char b[64]; std::snprintf(b, sizeof b, "%.6g", v); return std::string(b); };
      if (stab_margins) {
        std::vector<wtsim::sim::MarginRow> rows = wtsim::sim::margins(sc, lm, "ideal", false);
        for (auto& r : rows) r.imu = "none";
        for (const auto& n : names) for (const auto& r : wtsim::sim::margins(sc, lm, n, true)) rows.push_back(r);
        if (stab_format == "csv") std::cout << "loop,model,imu,gain_margin_db,phase_margin_deg,delay_margin_ms,crossover_hz\n";
        else if (stab_format == "table") std::printf("%-6s %-11s %-15s %10s %10s %10s %9s\n", "loop", "model", "imu", "GM_dB", "PM_deg", "DM_ms", "fc_Hz");
        for (const auto& r : rows) {
          if (stab_format == "csv") std::cout << r.loop << "," << r.model << "," << r.imu << "," << num(r.gain_margin_db) << ","
                                              << num(r.phase_margin_deg) << "," << num(r.delay_margin_ms) << "," << num(r.crossover_hz) << "\n";
          else if (stab_format == "yaml") std::cout << "- {loop: " << r.loop << ", model: " << r.model << ", imu: " << r.imu << ", gain_margin_db: "
                                                    << num(r.gain_margin_db) << ", phase_margin_deg: " << num(r.phase_margin_deg)
                                                    << ", delay_margin_ms: " << num(r.delay_margin_ms) << ", crossover_hz: " << num(r.crossover_hz) << "}\n";
          else std::printf("%-6s %-11s %-15s %10s %10s %10s %9s\n", r.loop.c_str(), r.model.c_str(), r.imu.c_str(), num(r.gain_margin_db).c_str(),
                           num(r.phase_margin_deg).c_str(), num(r.delay_margin_ms).c_str(), num(r.crossover_hz).c_str());
        }
        return 0;
      }
      std::vector<wtsim::sim::ModeRow> rows = wtsim::sim::continuous_modes(sc, lm, false);
      for (const auto& r : wtsim::sim::continuous_modes(sc, lm, true)) rows.push_back(r);
      for (const auto& n : names) for (const auto& r : wtsim::sim::sampled_modes(sc, lm, n)) rows.push_back(r);
      if (!stab_plot.empty()) {
        std::ostringstream csv;
        csv << "sas,model,imu,real_1_s,imag_rad_s,mode\n";
        for (const auto& r : rows) csv << r.sas << "," << r.model << "," << r.imu << "," << num(r.s.real()) << "," << num(r.s.imag()) << "," << r.mode << "\n";
        const std::string tmp = stab_plot + ".modes.csv";
        wtsim::io::write_file_atomic(tmp, csv.str());
        const int rc = run_plot("eigen_map.py", {tmp, stab_plot, "Eigenvalues at " + num(stab_wind) + " m/s"});
        std::remove(tmp.c_str());
        if (rc != 0) { std::cerr << "wtsim stability: plotting failed (python3-matplotlib; run tools/setup)\n"; return 1; }
      }
      if (stab_format == "csv") std::cout << "sas,model,imu,real_1_s,imag_rad_s,freq_hz,damping,mode,z_real,z_imag,z_period_s\n";
      else if (stab_format == "table") std::printf("%-4s %-11s %-14s %10s %10s %8s %8s  %s\n", "sas", "model", "imu", "real_1/s", "imag_rad/s", "f_Hz", "zeta", "mode");
      for (const auto& r : rows) {
        if (stab_format == "csv")
          std::cout << r.sas << "," << r.model << "," << r.imu << "," << num(r.s.real()) << "," << num(r.s.imag()) << "," << num(r.freq_hz) << ","
                    << num(r.damping) << "," << r.mode << "," << num(r.z.real()) << "," << num(r.z.imag()) << "," << num(r.period_s) << "\n";
        else if (stab_format == "yaml")
          std::cout << "- {sas: " << r.sas << ", model: " << r.model << ", imu: \"" << r.imu << "\", real_1_s: " << num(r.s.real())
                    << ", imag_rad_s: " << num(r.s.imag()) << ", freq_hz: " << num(r.freq_hz) << ", damping: " << num(r.damping)
                    << ", mode: \"" << r.mode << "\"}\n";
        else
          std::printf("%-4s %-11s %-14s %10s %10s %8s %8s  %s\n", r.sas.c_str(), r.model.c_str(), r.imu.c_str(), num(r.s.real()).c_str(),
                      num(r.s.imag()).c_str(), num(r.freq_hz).c_str(), num(r.damping).c_str(), r.mode.c_str());
      }
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "wtsim stability: " << e.what() << "\n";
      return 1;
    }
  }

  if (*sw_cmd) {
    std::vector<int> bits = sc.sweep.bits;
    std::vector<double> upd = sc.sweep.update_s;
    try {
      if (!sw_bits.empty()) { bits.clear(); for (const auto& t : split_list(sw_bits)) { std::size_t p; const int b = std::stoi(t, &p); if (p != t.size() || b < 2 || b > 24) throw std::invalid_argument(t); bits.push_back(b); } }
      if (!sw_update.empty()) {
        upd.clear();
        for (const auto& t : split_list(sw_update)) {
          std::size_t p; const double u = std::stod(t, &p);
          wtsim::Tick tk;
          if (p != t.size() || !(u > 0) || !sc.clock.to_ticks(u / 1000, tk)) throw std::invalid_argument(t);
          upd.push_back(u / 1000);
        }
      }
    } catch (const std::exception& e) {
      std::cerr << "wtsim sweep: --bits/--update-ms: bad value \"" << e.what() << "\" (bits 2..24; periods in ms, whole ticks)\n";
      return kExitUsage;
    }
    try {
      const auto rows = wtsim::sim::run_sweep(sc, sw_case.empty() ? sc.sweep.case_id : sw_case, sw_base.empty() ? sc.sweep.base : sw_base,
                                              bits, upd, sw_seeds ? sw_seeds : sc.sweep.seeds, sw_jobs);
      wtsim::io::ensure_directory(sw_out);
      wtsim::io::write_file_atomic(sw_out + "/sweep.csv", wtsim::sim::sweep_csv(rows));
      if (run_plot("sweep_map.py", {sw_out + "/sweep.csv", sw_out + "/sweep_osc_index.png"}) != 0) { std::cerr << "wtsim sweep: plotting failed (python3-matplotlib; run tools/setup)\n"; return 1; }
      std::cerr << "wtsim sweep: " << rows.size() << " combinations; results in " << sw_out << "/\n";
      std::cout << sw_out << "\n";
      return 0;
    } catch (const std::invalid_argument& e) {
      std::cerr << "wtsim sweep: " << e.what() << "\n";
      return kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "wtsim sweep: " << e.what() << "\n";
      return 1;
    }
  }

  bo.case_patterns = split_list(cases_arg);
  bo.imus = split_list(imu_arg);
  bo.seed = seed >= 0 ? static_cast<std::uint64_t>(seed) : sc.run.seed;
  bo.progress = isatty(STDERR_FILENO);
  bo.write_history = !no_history;
  try {
    if (!shard_arg.empty()) std::tie(bo.shard_index, bo.shard_count) = wtsim::sim::parse_shard(shard_arg);
    wtsim::sim::select_runs(sc, bo);
  } catch (const std::invalid_argument& e) {
    std::cerr << "wtsim run: " << e.what() << "\n";
    return kExitUsage;
  }
  try {
    const auto br = wtsim::sim::run_batch(sc, bo);
    std::cerr << "wtsim run: " << br.summary_line << "\n";
    for (const auto& r : br.runs)
      if (r.result.status != wtsim::sim::RunStatus::ok)
        std::cerr << "  " << r.cs->id << " " << r.imu << ": " << to_string(r.result.status) << ": "
                  << r.result.message << "\n";
    std::cout << bo.out_dir << "\n";
    return br.exit_code;
  } catch (const std::exception& e) {
    std::cerr << "wtsim run: " << e.what() << "\n";
    return 1;
  }
}
