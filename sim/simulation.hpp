#pragma once
// One run: a Table 4 case flown with one sensor variant (DESIGN.md "Data flow of one run").
// Trim at the case's starting wind with the SAS engaged, then the hybrid loop on the integer tick
// clock: the plant ODE is integrated from stop to stop (wherever the plant's inputs change: control
// samples, input edges, schedule switches, gust knots; and log rows); at each stop the schedule
// switches, the control computer samples and outputs, and a log row is written. The sensors, each
// on its own clock, sample the state inside the steps from the integrator's dense output.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sim/recorder.hpp"
#include "sim/scenario.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {

enum class RunStatus { ok, envelope, solver_failure, nonfinite, timeout, error };
const char* to_string(RunStatus s);

struct RunSummary {
  double peak_p = 0, peak_q = 0, peak_r = 0;  ///< [rad/s] max |true body rate| over the record
  double max_offset_m = 0;    ///< [m] max distance of the CM from its trim position
  double max_attitude = 0;    ///< [rad] max of |φ−φ0|, |θ−θ0|, |ψ−ψ0| over the record
  long slack_samples = 0;     ///< log rows at which some cable was slack
  bool guard_reengaged = false;  ///< the SAS was re-engaged early by the envelope guard
  double reengage_s = -1;     ///< [s] when the SAS came back ON (−1: never switched)
};

struct RunResult {
  RunStatus status = RunStatus::ok;
  std::string message;   ///< empty when ok, but for the note every run with sas.enabled false carries
  double sim_s = 0;      ///< [s] simulated time reached
  RunSummary summary;
  long rhs_evals = 0;
  long resets = 0;       ///< integrator restarts at discontinuities
  long sensor_samples = 0;  ///< sensor updates read from the integrator's dense output
  /// [s] each chain's clock phase in this run (drawn or configured), by chain name.
  std::vector<std::pair<std::string, double>> clock_phases_s;
};

/// Names of the time-history columns for a scenario (cable tensions are T_<cable>_N): the
/// recorder table's (sim/recorder.hpp).
std::vector<std::string> time_history_columns(const Scenario& sc);

/// Never throws for a failure inside the run: it becomes the status. The one exception is a stop
/// signal (sim/interrupt.hpp): Interrupted propagates, since the run is then abandoned, not failed. `sink` receives the rows in
/// the file's units, `si_sink` the same rows in SI; either may be null.
RunResult simulate(const Scenario& sc, const CaseSpec& cs, const models::SuiteParams& imu,
                   std::uint64_t seed, RowSink* sink, SiRowSink* si_sink = nullptr);

/// Default wall-clock limit of a run: this many seconds per simulated second, and at least
/// kMinWallClockLimit_s. A run flies at about 1000 times real time on one core of this machine
/// (docs/robustness.md "Bad input"), so the default leaves a factor of several thousand for a loaded
/// machine or a sanitizer build and still ends a run that hangs.
inline constexpr double kWallClockPerSimSecond = 10.0;
inline constexpr double kMinWallClockLimit_s = 60.0;

/// [s] the wall-clock limit of one run of `cs`: run.timeout_s when the config sets it, else
/// max(kMinWallClockLimit_s, kWallClockPerSimSecond × duration_s).
double wall_clock_limit_s(const RunDefaults& run, const CaseSpec& cs);

/// The wind speed [m/s] a case starts at.
inline double initial_wind(const CaseSpec& cs) { return cs.wind_mps; }

}  // namespace wtsim::sim
