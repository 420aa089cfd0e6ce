// wtsim spec: each sensor variant measured against the memo's Table 1.
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "common.hpp"
#include "sim/analysis/spec.hpp"
#include "sim/progress.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  std::string imus;
  std::string format = "table";
  bool quiet = false;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Measure each sensor variant against the memo's Table 1 by driving its IMU chains with test\n"
      "signals (constant rates and accelerations across the range, slow ramps, 10 Hz sines) and print\n"
      "required, measured, unit and pass for each row: rate range, accuracy (%FS), resolution,\n"
      "sensitivity, gain variation and phase at 10 Hz, the delay that phase means, and the same for\n"
      "acceleration. Resolution is given at the sensor's D/A (Table 1's item) and, as *_resolution_read,\n"
      "where the control computer reads it after its A/D. An item that does not apply to a chain (the\n"
      "sensitivity of a chain with no D/A) reads n/a in both measured and pass.");
  add_config_options(cmd, o.config);
  cmd.add_option("--imu", o.imus, "comma list of variants, or all (default: every variant in the config)")
      ->check(non_empty_list());
  cmd.add_option("--format", o.format, "table or csv (columns imu,item,required,measured,unit,pass,note; pass is true, false or n/a)")
      ->check(CLI::IsMember({"table", "csv"}));
  add_quiet_option(cmd, o.quiet);
}

void print_rows(const std::vector<sim::SpecRow>& rows, const std::string& format) {
  auto num = [](double v) { char b[64]; std::snprintf(b, sizeof b, "%.6g", v); return std::string(b); };
  if (format == "csv") {
    std::cout << "imu,item,required,measured,unit,pass,note\n";
    for (const auto& r : rows)
      std::cout << r.imu << "," << r.item << "," << num(r.required) << "," << (r.applies ? num(r.measured) : "n/a")
                << ",\"" << r.unit << "\"," << (!r.applies ? "n/a" : r.pass ? "true" : "false") << ",\"" << r.note << "\"\n";
    return;
  }
  std::printf("%-16s %-22s %10s %12s  %-5s %s\n", "imu", "item", "required", "measured", "pass", "unit");
  for (const auto& r : rows)
    std::printf("%-16s %-22s %10s %12s  %-5s %s%s\n", r.imu.c_str(), r.item.c_str(), num(r.required).c_str(),
                r.applies ? num(r.measured).c_str() : "n/a", !r.applies ? "n/a" : r.pass ? "PASS" : "fail", r.unit.c_str(),
                r.note.empty() ? "" : ("  (" + r.note + ")").c_str());
}

int run(const Options& o) {
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  std::vector<std::string> names = split_list(o.imus);
  if (names.empty() || (names.size() == 1 && names[0] == "all")) {
    names.clear();
    for (const auto& [n, v] : sc->imus) names.push_back(n);
  }
  for (const auto& n : names)
    if (!sc->imus.count(n)) { std::cerr << "wtsim spec: --imu: unknown sensor variant \"" << n << "\"\n"; return kExitUsage; }
  std::vector<sim::SpecRow> rows;
  {
    sim::Progress progress(sim::progress_style(o.quiet), "wtsim spec", names.size(), "variants");
    for (const auto& n : names) {
      for (auto& r : sim::measure_spec(*sc, n)) rows.push_back(r);
      progress.advance();
    }
  }
  print_rows(rows, o.format);
  return 0;
}

}  // namespace

Command spec_command() { return make_command<Options>("spec", add_options, run); }

}  // namespace wtsim::cli
