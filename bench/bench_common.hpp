#pragma once
// The default configuration trimmed at 35 m/s, loaded once per benchmark executable.
#include "sim/config/load.hpp"
#include "sim/scenario.hpp"
#include "sim/trim.hpp"

namespace wtsim::bench {

inline constexpr double kTrimWind_mps = 35.0;

struct Trimmed {
  sim::Scenario sc;
  sim::TrimResult tr;
  models::PlantInputs u;  ///< trim surfaces, constant wind
};

inline const Trimmed& trimmed() {
  static const Trimmed t = [] {
    Trimmed r{sim::load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml"), {}, {}};
    r.tr = sim::trim(r.sc, kTrimWind_mps);
    r.u.surface_cmd = r.tr.surfaces;
    r.u.wind_mps = kTrimWind_mps;
    return r;
  }();
  return t;
}

}  // namespace wtsim::bench
