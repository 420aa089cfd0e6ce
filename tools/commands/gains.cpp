// wtsim gains: loop-gain sensitivity, the delay half of finding 3 against the SAS gain scale.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/io/text.hpp"
#include "sim/analysis/gain_study.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  double wind_mps = 35;
  std::string scales, imus = "fog_analog,conventional", reference = "ideal", axes = "pitch,roll,yaw";
  std::string out = "gains", format = "table";
  bool quiet = false;
};

constexpr double kMaxScale = 100;  ///< beyond any loop this rig closes; a typo guard

/// "0.5,1,2" → {0.5, 1, 2}; nullopt unless every item is a number in (0, kMaxScale] and there is
/// one, with the first bad item in `bad` (the whole text when it holds no item).
std::optional<std::vector<double>> parse_scales(const std::string& text, std::string* bad = nullptr) {
  std::vector<double> out;
  for (const auto& t : split_list(text)) {
    double v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size() || !(v > 0 && v <= kMaxScale)) {
      if (bad) *bad = t;
      return std::nullopt;
    }
    out.push_back(v);
  }
  if (out.empty()) {
    if (bad) *bad = text;
    return std::nullopt;
  }
  return out;
}

std::string known_variants(const sim::Scenario& sc) {
  std::string known;
  for (const auto& [k, v] : sc.imus) known += (known.empty() ? "" : ", ") + k;
  return known;
}

std::optional<sim::GainAxes> parse_axes(const std::string& text) {
  sim::GainAxes a = {false, false, false};
  const char* names[3] = {"pitch", "roll", "yaw"};
  for (const auto& t : split_list(text)) {
    int j = 0;
    while (j < 3 && t != names[j]) ++j;
    if (j == 3) return std::nullopt;
    a[j] = true;
  }
  if (!a[0] && !a[1] && !a[2]) return std::nullopt;
  return a;
}

std::string scale_list(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + io::format_number(x);
  return s;
}

void add_options(CLI::App& cmd, Options& o) {
  const std::string drop = io::format_number(sim::kOnsetDrop * 100);
  cmd.description(
      "Loop-gain sensitivity of the sampled-data loop (the delay half of the memo's finding 3): the\n"
      "pitch, roll and yaw SAS gains (k_rate_s, k_attitude; not the lift and lateral position loops)\n"
      "times each --scales value, trimmed once at --wind (the trim holds no SAS gain). Per scale and\n"
      "variant (and the --reference): the pitch, roll and yaw loops' gain [dB], phase [deg] and delay\n"
      "[ms] margins and the least-damped governed sampled mode (not the cable modes), at the clocks\n"
      "`wtsim stability` uses (given; mean and worst for random chains).\n"
      "Onset of the delay half: the smallest scale at which the variant's least governed damping ratio\n"
      "(worst clock for random chains, else given) is more than " + drop + " % below the reference's at\n"
      "the same scale, where the reference is stable. The default grid 0.5..5 in steps of 0.25 locates it\n"
      "within 0.25. Relative, not the design floor zeta = 0.2: at high gain the reference itself falls\n"
      "below the floor, so a floor crossing would measure the gain, not the delay (the first scale from\n"
      "s = 1 up below 0.2 is reported beside it). Reported at the onset: the reference's loop with the\n"
      "least phase margin, that margin, the variant's on that loop, and both damping ratios.\n"
      "Writes DIR/gains.csv (one row per scale x imu x clock x loop), DIR/gains_summary.csv (the onset\n"
      "per variant) and DIR/gains.png (python3-matplotlib; skipped with a note when missing), and\n"
      "prints the summary.");
  add_config_options(cmd, o.config);
  cmd.add_option("--wind", o.wind_mps, "tunnel wind speed [m/s] (default 35)")->check(number_in(0.1, 100.0));
  cmd.add_option("--scales", o.scales, "comma list of gain scales > 0, at most 100 (default 0.5,0.75,...,5)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            std::string bad;
            if (parse_scales(text, &bad)) return {};
            return "expected a comma list of gain scales > 0 and <= 100 (e.g. 0.5,1,2), found " + io::quote(bad) +
                   (bad == text ? "" : " in " + io::quote(text));
          },
          "S,S,..."));
  cmd.add_option("--imu", o.imus, "comma list of sensor variants (default fog_analog,conventional)")
      ->check(non_empty_list());
  cmd.add_option("--reference", o.reference, "the sensor without delay the cost is measured against (default ideal)");
  cmd.add_option("--axes", o.axes, "comma list of the SAS axes scaled: pitch, roll, yaw (default all three)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return parse_axes(text) ? std::string() : "expected a comma list of pitch, roll, yaw, found " + io::quote(text);
          },
          "AXES"));
  cmd.add_option("--out", o.out, "output directory (default gains)");
  add_quiet_option(cmd, o.quiet);
  cmd.add_option("--format", o.format, "summary on stdout: table or csv (gains_summary.csv)")->check(CLI::IsMember({"table", "csv"}));
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return io::format_number(v);
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

void print_table(const sim::GainStudy& st, const std::vector<double>& scales, const std::string& reference) {
  std::printf("wtsim gains: %s m/s, %zu scales %s..%s, reference %s\n%s\n", io::format_number(st.wind_mps).c_str(), scales.size(),
              io::format_number(scales.front()).c_str(), io::format_number(scales.back()).c_str(), reference.c_str(),
              sim::onset_rule_text().c_str());
  std::printf("%-14s %-6s %-24s %-5s %10s %10s %9s %9s  %s\n", "imu", "clock", "verdict", "loop", "PM_ref_deg", "PM_imu_deg",
              "zeta_ref", "zeta_imu", "mode_imu");
  for (const auto& o : st.onsets) {
    if (!o.scale) {
      std::printf("%-14s %-6s %s\n", o.imu.c_str(), o.clock.c_str(), sim::onset_verdict(o).c_str());
      continue;
    }
    std::printf("%-14s %-6s %-24s %-5s %10s %10s %9s %9s  %s\n", o.imu.c_str(), o.clock.c_str(), sim::onset_verdict(o).c_str(),
                o.loop.c_str(), fixed(o.reference_phase_margin_deg, 1).c_str(), fixed(o.phase_margin_deg, 1).c_str(),
                fixed(o.reference_damping, 3).c_str(), fixed(o.damping, 3).c_str(), o.mode.c_str());
  }
}

int run(const Options& o) {
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  sim::GainStudyOptions go;
  go.wind_mps = o.wind_mps;
  go.scales = o.scales.empty() ? sim::default_gain_scales() : *parse_scales(o.scales);
  go.imus = split_list(o.imus);
  go.reference = o.reference;
  go.progress = sim::progress_style(o.quiet);
  go.axes = *parse_axes(o.axes);
  if (go.imus.empty()) { std::cerr << "wtsim gains: --imu: expected a comma list of sensor variants, found \"" << o.imus << "\"\n"; return kExitUsage; }
  for (const auto& n : go.imus)
    if (!sc->imus.count(n)) {
      std::cerr << "wtsim gains: --imu: unknown sensor variant \"" << n << "\" (known: " << known_variants(*sc) << ")\n";
      return kExitUsage;
    }
  if (!sc->imus.count(go.reference)) {
    std::cerr << "wtsim gains: --reference: unknown sensor variant \"" << go.reference << "\" (known: " << known_variants(*sc) << ")\n";
    return kExitUsage;
  }
  // Everything computed before the first byte is written: a failure leaves DIR as it was.
  const sim::GainStudy st = sim::run_gain_study(*sc, go);
  const std::string csv = sim::gains_csv(st), summary = sim::gains_summary_csv(st);

  io::ensure_directory(o.out);
  // A figure from an earlier study would sit beside the new tables if this one's plot is skipped.
  std::filesystem::remove(o.out + "/gains.png");
  io::write_file_atomic(o.out + "/gains.csv", csv);
  io::write_file_atomic(o.out + "/gains_summary.csv", summary);
  std::vector<double> scales = go.scales;
  std::sort(scales.begin(), scales.end());
  const std::string title = "SAS gain scale at " + io::format_number(o.wind_mps) + " m/s, reference " + go.reference;
  const int rc = run_plot("gains_map.py", {o.out + "/gains.csv", o.out + "/gains_summary.csv", o.out + "/gains.png", title});
  // 127: python3 could not start; 3: gains_map.py found no matplotlib. Either way the CSVs stand.
  const bool skipped = rc == 127 || rc == 3;
  if (o.format == "csv") std::cout << summary;
  else print_table(st, scales, go.reference);
  if (skipped) std::cerr << "wtsim gains: figure skipped (python3 with matplotlib not found; run tools/setup); the CSVs are written\n";
  else if (rc != 0) return plotting_failed("gains");
  std::cerr << "wtsim gains: " << scales.size() << " scales (" << scale_list(scales) << "); results in " << o.out << "/\n";
  return 0;
}

}  // namespace

/// A variant, reference or law the study cannot take (std::invalid_argument) is the user's mistake.
Command gains_command() { return make_command<Options, std::invalid_argument>("gains", add_options, run); }

}  // namespace wtsim::cli
