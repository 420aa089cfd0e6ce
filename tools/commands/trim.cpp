// wtsim trim: the equilibrium with the SAS engaged at one wind speed, as YAML.
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "common.hpp"
#include "models/common/units.hpp"
#include "sim/trim.hpp"

namespace wtsim::cli {
namespace {

struct Options {
  ConfigOptions config;
  double wind_mps = 0;
};

/// The trim as a YAML map, angles in degrees; numbers with 9 significant digits and -0 as 0.
std::string trim_yaml(const sim::TrimResult& t, const sim::Scenario& sc) {
  auto f = [](double v) { char b[64]; std::snprintf(b, sizeof b, "%.9g", v == 0 ? 0.0 : v); return std::string(b); };
  auto deg = [&](double rad) { return f(rad * units::kDegPerRad); };
  YAML::Emitter y;
  auto put = [&](const std::string& key, const std::string& value) { y << YAML::Key << key << YAML::Value << value; };
  y << YAML::BeginMap;
  put("wind_mps", f(t.wind_mps));
  put("alpha_deg", deg(t.alpha));
  put("beta_deg", deg(t.beta));
  put("phi_deg", deg(t.euler(0)));
  put("theta_deg", deg(t.euler(1)));
  put("psi_deg", deg(t.euler(2)));
  put("de_deg", deg(t.surfaces(0)));
  put("da_deg", deg(t.surfaces(1)));
  put("dr_deg", deg(t.surfaces(2)));
  put("x_m", f(t.x(0)));
  put("y_m", f(t.x(1)));
  put("z_m", f(t.x(2)));
  for (std::size_t i = 0; i < t.tensions_N.size(); ++i) put("T_" + sc.plant.cables[i].name + "_N", f(t.tensions_N[i]));
  put("residual_max", f(t.residual_max));
  put("iterations", std::to_string(t.iterations));
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Print the trim (equilibrium with the SAS engaged) at a wind speed as YAML:\n"
      "alpha, attitude and surfaces [deg], position [m], cable tensions [N], residual_max\n"
      "(largest state-derivative magnitude at the solution, SI units).");
  add_config_options(cmd, o.config);
  cmd.add_option("--wind", o.wind_mps, "tunnel wind speed [m/s]")->required()->check(number_in(0.1, 100.0));
}

int run(const Options& o) {
  const auto sc = load_config(o.config);
  if (!sc) return kExitUsage;
  std::cout << trim_yaml(sim::trim(*sc, o.wind_mps), *sc);
  return 0;
}

}  // namespace

Command trim_command() { return make_command<Options>("trim", add_options, run); }

}  // namespace wtsim::cli
