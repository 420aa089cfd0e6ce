// wtsim stability: modes and loop margins of the linearised plant about the trim.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "sim/progress.hpp"
#include "common.hpp"
#include "sim/analysis/stability.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/linearize.hpp"
#include "sim/trim.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  double wind_mps = 35;
  std::string imus = "fog_analog", format = "table", matrices, plot;
  bool margins = false, quiet = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Linearise about the trim at --wind (central differences, checked against a second step) and\n"
      "print the modes with the SAS off and on (continuous), and the sampled-data loop per IMU\n"
      "(computer period, sensor holds, latencies and filters, exactly discretised): real part [1/s],\n"
      "imaginary part [rad/s], frequency [Hz], damping ratio, mode name. With --margins: gain [dB],\n"
      "phase [deg] and delay [ms] margins of the pitch, roll and yaw loops broken at the actuator.");
  add_config_options(cmd, o.config);
  cmd.add_option("--wind", o.wind_mps, "tunnel wind speed [m/s] (default 35)")->check(number_in(0.1, 100.0));
  cmd.add_option("--imu", o.imus, "comma list of variants for the sampled loop (default fog_analog)")
      ->check(non_empty_list());
  cmd.add_option("--format", o.format, "table, csv or yaml")->check(CLI::IsMember({"table", "csv", "yaml"}));
  cmd.add_flag("--margins", o.margins, "print loop margins instead of modes");
  cmd.add_option("--matrices", o.matrices, "also write A, B, C, D with state, input and output names (YAML)");
  cmd.add_option("--plot", o.plot, "also draw the eigenvalue map (s-plane, SAS off and on, per IMU) to this PNG");
  add_quiet_option(cmd, o.quiet);
}

std::string num(double v) { char b[64]; std::snprintf(b, sizeof b, "%.6g", v); return std::string(b); }

/// As `std::ostream << v` writes it (6 significant digits), the format these two keys always had.
std::string stream_number(double v) { std::ostringstream o; o << v; return o.str(); }

/// A, B, C, D (one flow sequence per row, 12 significant digits) with the names of their axes.
std::string matrices_yaml(double wind_mps, const sim::LinearModel& lm) {
  YAML::Emitter y;
  auto list = [&](const char* name, const std::vector<std::string>& v) {
    y << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& s : v) y << s;
    y << YAML::EndSeq;
  };
  auto mat = [&](const char* name, const Eigen::MatrixXd& M) {
    y << YAML::Key << name << YAML::Value << YAML::BeginSeq;
    for (long i = 0; i < M.rows(); ++i) {
      y << YAML::Flow << YAML::BeginSeq;
      for (long j = 0; j < M.cols(); ++j) y << io::format_number(M(i, j), 12);
      y << YAML::EndSeq;
    }
    y << YAML::EndSeq;
  };
  y << YAML::BeginMap << YAML::Key << "wind_mps" << YAML::Value << stream_number(wind_mps);
  y << YAML::Newline << YAML::Comment("SI units: m, m/s, rad, rad/s; perturbations about the trim");
  list("states", lm.states); list("inputs", lm.inputs); list("outputs", lm.outputs);
  mat("A", lm.A); mat("B", lm.B); mat("C", lm.C); mat("D", lm.D);
  y << YAML::Key << "step_disagreement" << YAML::Value << stream_number(lm.max_step_disagreement) << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

/// A block sequence of flow maps, one per row; `row` writes the keys and values of one.
template <class Row, class Put>
std::string rows_yaml(const std::vector<Row>& rows, Put row) {
  if (rows.empty()) return "";  // no rows, no document
  YAML::Emitter y;
  y << YAML::BeginSeq;
  for (const auto& r : rows) {
    y << YAML::Flow << YAML::BeginMap;
    row(y, r);
    y << YAML::EndMap;
  }
  y << YAML::EndSeq;
  return std::string(y.c_str()) + "\n";
}

void print_margins(const std::vector<sim::MarginRow>& rows, const std::string& format) {
  if (format == "yaml") {
    std::cout << rows_yaml(rows, [](YAML::Emitter& y, const sim::MarginRow& r) {
      y << YAML::Key << "loop" << YAML::Value << r.loop << YAML::Key << "model" << YAML::Value << r.model
        << YAML::Key << "imu" << YAML::Value << r.imu << YAML::Key << "gain_margin_db" << YAML::Value << num(r.gain_margin_db)
        << YAML::Key << "phase_margin_deg" << YAML::Value << num(r.phase_margin_deg)
        << YAML::Key << "delay_margin_ms" << YAML::Value << num(r.delay_margin_ms)
        << YAML::Key << "crossover_hz" << YAML::Value << num(r.crossover_hz)
        << YAML::Key << "clock" << YAML::Value << YAML::DoubleQuoted << r.clock;
    });
    return;
  }
  if (format == "csv") std::cout << "loop,model,imu,gain_margin_db,phase_margin_deg,delay_margin_ms,crossover_hz,clock\n";
  else std::printf("%-6s %-11s %-15s %10s %10s %10s %9s  %s\n", "loop", "model", "imu", "GM_dB", "PM_deg", "DM_ms", "fc_Hz", "clock");
  for (const auto& r : rows) {
    if (format == "csv") std::cout << r.loop << "," << r.model << "," << r.imu << "," << num(r.gain_margin_db) << ","
                                   << num(r.phase_margin_deg) << "," << num(r.delay_margin_ms) << "," << num(r.crossover_hz) << ","
                                   << r.clock << "\n";
    else std::printf("%-6s %-11s %-15s %10s %10s %10s %9s  %s\n", r.loop.c_str(), r.model.c_str(), r.imu.c_str(), num(r.gain_margin_db).c_str(),
                     num(r.phase_margin_deg).c_str(), num(r.delay_margin_ms).c_str(), num(r.crossover_hz).c_str(), r.clock.c_str());
  }
}

void print_modes(const std::vector<sim::ModeRow>& rows, const std::string& format) {
  if (format == "yaml") {
    // imu and mode quoted: the continuous rows have no IMU (""), mode names hold spaces and parentheses.
    std::cout << rows_yaml(rows, [](YAML::Emitter& y, const sim::ModeRow& r) {
      y << YAML::Key << "sas" << YAML::Value << r.sas << YAML::Key << "model" << YAML::Value << r.model
        << YAML::Key << "imu" << YAML::Value << YAML::DoubleQuoted << r.imu
        << YAML::Key << "real_1_s" << YAML::Value << num(r.s.real()) << YAML::Key << "imag_rad_s" << YAML::Value << num(r.s.imag())
        << YAML::Key << "freq_hz" << YAML::Value << num(r.freq_hz) << YAML::Key << "damping" << YAML::Value << num(r.damping)
        << YAML::Key << "mode" << YAML::Value << YAML::DoubleQuoted << r.mode
        << YAML::Key << "unstable" << YAML::Value << (sim::unstable(r) ? 1 : 0)
        << YAML::Key << "clock" << YAML::Value << YAML::DoubleQuoted << r.clock
        << YAML::Key << "phase_fraction" << YAML::Value << num(r.phase_fraction);
    });
    return;
  }
  if (format == "csv") std::cout << "sas,model,imu,real_1_s,imag_rad_s,freq_hz,damping,mode,z_real,z_imag,z_period_s,clock,phase_fraction,unstable\n";
  else std::printf("%-4s %-11s %-14s %-6s %10s %10s %8s %8s  %-8s %s\n", "sas", "model", "imu", "clock", "real_1/s", "imag_rad/s", "f_Hz", "zeta", "unstable", "mode");
  for (const auto& r : rows) {
    if (format == "csv")
      std::cout << r.sas << "," << r.model << "," << r.imu << "," << num(r.s.real()) << "," << num(r.s.imag()) << "," << num(r.freq_hz) << ","
                << num(r.damping) << "," << r.mode << "," << num(r.z.real()) << "," << num(r.z.imag()) << "," << num(r.period_s) << ","
                << r.clock << "," << (r.model == "sampled" ? num(r.phase_fraction) : "") << "," << (sim::unstable(r) ? 1 : 0) << "\n";
    else
      std::printf("%-4s %-11s %-14s %-6s %10s %10s %8s %8s  %-8s %s\n", r.sas.c_str(), r.model.c_str(), r.imu.c_str(), r.clock.c_str(),
                  num(r.s.real()).c_str(), num(r.s.imag()).c_str(), num(r.freq_hz).c_str(), num(r.damping).c_str(),
                  sim::unstable(r) ? "yes" : "", r.mode.c_str());
  }
}

/// The eigenvalue map drawn by eigen_map.py from a CSV written beside the PNG (removed after).
int plot_modes(const std::vector<sim::ModeRow>& rows, const std::string& png, double wind_mps) {
  std::ostringstream csv;
  csv << "sas,model,imu,real_1_s,imag_rad_s,mode\n";
  for (const auto& r : rows) csv << r.sas << "," << r.model << "," << r.imu << "," << num(r.s.real()) << "," << num(r.s.imag()) << "," << r.mode << "\n";
  const std::string tmp = png + ".modes.csv";
  io::write_file_atomic(tmp, csv.str());
  const int rc = run_plot("eigen_map.py", {tmp, png, "Eigenvalues at " + num(wind_mps) + " m/s"});
  std::remove(tmp.c_str());
  return rc;
}

/// One line per block: stable or not (every eigenvalue's real part < 0: |z| < 1 for the sampled
/// loop), the least-damped governed mode (not the cable surge and sway, which no loop acts on),
/// and with the SAS on the smallest phase and gain margin of the loops (`margins`, same IMU and clock).
std::string verdicts(const std::vector<sim::ModeRow>& rows, const std::vector<sim::MarginRow>& margins) {
  std::string out;
  std::vector<std::string> done;
  for (const auto& first : rows) {
    const std::string key = first.sas + "|" + first.model + "|" + first.imu + "|" + first.clock;
    if (std::find(done.begin(), done.end(), key) != done.end()) continue;
    done.push_back(key);
    const sim::ModeRow* least = nullptr;
    std::vector<const sim::ModeRow*> unstable;
    for (const auto& r : rows) {
      if (r.sas + "|" + r.model + "|" + r.imu + "|" + r.clock != key) continue;
      if (sim::unstable(r)) unstable.push_back(&r);
      if (sim::governed(r.mode) && r.mode.find("servo") == std::string::npos && (!least || r.damping < least->damping))
        least = &r;
    }
    char b[512];
    std::string what = "sas " + first.sas + ", " + first.model + (first.imu.empty() ? "" : " " + first.imu) +
                       (first.clock.empty() ? "" : " (" + first.clock + " clock phase)");
    std::string verdict = unstable.empty() ? "stable" : "UNSTABLE:";
    for (const auto* u : unstable) {
      std::snprintf(b, sizeof b, " %s at %+.4g 1/s%s", u->mode.c_str(), u->s.real(), u == unstable.back() ? "" : ",");
      verdict += b;
    }
    if (least) {
      std::snprintf(b, sizeof b, "; least damped: %s, zeta %.3g at %.3g Hz", least->mode.c_str(), least->damping,
                    least->freq_hz);
      verdict += b;
    }
    if (first.sas == "on") {
      const sim::MarginRow* pm = nullptr;
      const sim::MarginRow* gm = nullptr;
      const std::string model = first.model;
      for (const auto& m : margins) {
        if (m.model != model || (model == "sampled" && (m.imu != first.imu || m.clock != first.clock))) continue;
        if (!pm || m.phase_margin_deg < pm->phase_margin_deg) pm = &m;
        if (!gm || m.gain_margin_db < gm->gain_margin_db) gm = &m;
      }
      if (pm && gm) {
        std::snprintf(b, sizeof b, "; smallest margins: phase %.3g deg (%s), gain %.3g dB (%s)", pm->phase_margin_deg,
                      pm->loop.c_str(), gm->gain_margin_db, gm->loop.c_str());
        verdict += b;
      }
    }
    out += "verdict: " + what + ": " + verdict + "\n";
  }
  return out;
}

int run(const Options& o) {
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  const std::vector<std::string> names = split_list(o.imus);
  for (const auto& n : names)
    if (!sc->imus.count(n)) { std::cerr << "wtsim stability: --imu: unknown sensor variant \"" << n << "\"\n"; return kExitUsage; }
  const auto lm = sim::linearize(*sc, sim::trim(*sc, o.wind_mps));
  if (!o.matrices.empty()) io::write_file_atomic(o.matrices, matrices_yaml(o.wind_mps, lm));
  std::vector<sim::MarginRow> margin_rows = sim::margins(*sc, lm, "ideal", false);
  for (auto& r : margin_rows) r.imu = "none";
  // Per IMU: its sampled margins, then its sampled modes (the work that grows with --imu).
  sim::Progress progress(sim::progress_style(o.quiet), "wtsim stability", 2 * names.size(), "IMU studies");
  for (const auto& n : names) {
    for (const auto& r : sim::margins(*sc, lm, n, true)) margin_rows.push_back(r);
    progress.advance();
  }
  // The modes always: the verdict lines end the margins table too, and the map draws them.
  std::vector<sim::ModeRow> rows = sim::continuous_modes(*sc, lm, false);
  for (const auto& r : sim::continuous_modes(*sc, lm, true)) rows.push_back(r);
  for (const auto& n : names) {
    for (const auto& r : sim::sampled_modes(*sc, lm, n)) rows.push_back(r);
    progress.advance();
  }
  progress.finish();
  sim::sort_by_mode(rows);
  if (!o.plot.empty() && plot_modes(rows, o.plot, o.wind_mps) != 0) return plotting_failed("stability");
  if (o.margins) {
    print_margins(margin_rows, o.format);
    if (o.format == "table") std::cout << verdicts(rows, margin_rows);
    return 0;
  }
  print_modes(rows, o.format);
  if (o.format == "table") std::cout << verdicts(rows, margin_rows);
  return 0;
}

}  // namespace

Command stability_command() { return make_command<Options>("stability", add_options, run); }

}  // namespace wtsim::cli
