#pragma once
// Everything one configuration describes, as plain immutable structs (STYLE.md: config as plain
// structs, loaded strictly from YAML by sim/config/load.cpp). SI units and radians throughout.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controllers/inputs.hpp"
#include "controllers/control_law.hpp"
#include "models/common/ticks.hpp"
#include "models/plant.hpp"
#include "models/sensors/suite.hpp"
#include "sim/faults.hpp"
#include "sim/integrator.hpp"

namespace wtsim::sim {

struct TurbulenceParams {
  double intensity = 0;        ///< [-] σ_u / V of each gust component (0 = smooth flow)
  double length_scale_m = 1;   ///< [m] correlation length; time constant L/V
  double update_s = 0.01;      ///< [s] gust samples, linearly interpolated between
};

struct TunnelParams {
  double width_m = 6.5;    ///< [m] test section (y)
  double height_m = 5.5;   ///< [m] test section (z)
  TurbulenceParams turbulence;
};

/// Hard limits end a run with status `envelope`; while the SAS is off, crossing
/// guard_fraction × limit re-engages it at once (the rig operator's safety catch).
struct EnvelopeParams {
  Eigen::Vector3d position_limit_m = Eigen::Vector3d(1, 1, 1);     ///< [m] |x|, |y|, |z| of the CM
  Eigen::Vector3d attitude_limit = Eigen::Vector3d(0.5, 0.5, 0.5);  ///< [rad] |φ|, |θ − θ_trim|, |ψ|
  double guard_fraction = 0.6;                                      ///< [-]
  bool enabled = true;  ///< config envelope.enabled: false turns the limits and the guard off (verification runs)
};

struct ComputerParams {
  double period_s = 0.005;        ///< [s] control computer sample period
  double output_delay_s = 0;      ///< [s] computation delay from sample to D/A output
  int command_bits = 0;           ///< PWM command resolution over ±each surface's limit (0: exact)
};

/// Where a run starts (config `initial_state`, top level or per case; docs/physics.md "Initial state and switches").
/// from trim: the SAS-engaged trim at the case's wind plus the offsets below (zero: the trim
/// itself); from given: the state below as it stands, no trim solved (only with sas.enabled false).
struct InitialStateParams {
  enum class From { trim, given };
  From from = From::trim;
  Eigen::Vector3d p_T = Eigen::Vector3d::Zero();      ///< [m] CM position in T (trim: its offset)
  Eigen::Vector3d v_T = Eigen::Vector3d::Zero();      ///< [m/s] CM velocity in T (trim: its offset)
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();    ///< [rad] φ, θ, ψ, 3-2-1 (trim: offsets added to the trim's)
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();      ///< [rad/s] body rates p, q, r (trim: its offset)
  Eigen::Vector3d surfaces = Eigen::Vector3d::Zero(); ///< [rad] δe, δa, δr (given only)
  bool has_offset = false;                            ///< trim: an `offset:` was given
};

struct CaseSpec {
  std::string id;                 ///< Table 4 id without '#' and suffix, e.g. "19-03"
  std::string table4_id;          ///< as printed in the memo, e.g. "#19-03"
  std::optional<models::Surface> surface;  ///< the surface the test input drives (none: static case)
  std::string input = "hold";     ///< config `input:`: a signal's name (controllers/inputs.hpp), hold, alpha_sweep
  std::shared_ptr<const controllers::InputSignal> signal;  ///< the test input; null for static cases
  double wind_mps = 35;           ///< [m/s] constant wind, or the ramp's start
  double wind_end_mps = 35;       ///< [m/s] α-sweep end
  double ramp_start_s = 0;        ///< [s]
  double ramp_duration_s = 0;     ///< [s]
  double duration_s = 10;         ///< [s] record length
  std::optional<double> sas_off_s;       ///< [s] control OFF (absent: stays ON)
  std::optional<double> sas_on_s;        ///< [s] control back ON at a fixed time (hold cases)
  double input_start_s = 0.9;     ///< [s] first edge of the test input (fig. 18)
  double reengage_after_s = 1.0;  ///< [s] control ON this long after the input ends
  InitialStateParams initial_state;  ///< the case's own `initial_state`, else the top level's
};

struct RunDefaults {
  double log_rate_hz = 200;                 ///< [Hz] time-history rows
  std::uint64_t seed = 1;
  std::vector<std::string> imus;            ///< variants flown when --imu is not given
  /// [s] wall-clock limit per run; unset: wall_clock_limit_s's default, proportional to the
  /// run's simulated time (sim/simulation.hpp)
  std::optional<double> timeout_s;
  /// [byte] the most a batch may write (history files over all its runs), checked before it
  /// starts (sim/batch.hpp check_output_size); default 2 GiB
  std::uint64_t max_output_bytes = std::uint64_t{2} << 30;
};


/// The default trade study of `wtsim sweep` (quantisation bits × update period of a base variant).
struct SweepDefaults {
  std::string case_id = "19-03";
  std::string base = "fog_analog";
  std::vector<int> bits = {7, 8, 10, 12, 14, 16};
  std::vector<double> update_s = {0.010, 0.005, 0.002, 0.001, 0.0005};
  int seeds = 3;
};

struct TrimParams {
  double tolerance = 1e-10;   ///< max-norm of the scaled residual
  long max_iterations = 200;
};

struct Scenario {
  TickClock clock;
  models::PlantParams plant;
  TunnelParams tunnel;
  EnvelopeParams envelope;
  ComputerParams computer;
  std::shared_ptr<const controllers::ControlLaw> law;  ///< config `sas:` (controllers/control_law.hpp)
  /// config sas.enabled: false keeps the control computer's output at the initial deflections for
  /// the whole run and ignores the cases' SAS times (the law is never engaged)
  bool sas_enabled = true;
  IntegratorParams integrator;
  TrimParams trim;
  std::map<std::string, models::SuiteParams> imus;
  std::vector<CaseSpec> cases;
  RunDefaults run;
  SweepDefaults sweep;
  std::vector<FaultParams> faults;  ///< test-only (sim/faults.hpp); empty in every real config
  std::string source;         ///< the root config file
  std::string config_sha256;  ///< digest of every file read and every override
  /// Where the configuration came from, for the manifest (README "Provenance").
  struct Override {
    std::string key;    ///< the key path as written under `overrides:`
    std::string value;  ///< its value as flow YAML: 0.5, {scale: 0.7}
    std::string place;  ///< file:line:col of the key
  };
  std::vector<Override> overrides;  ///< every file's `overrides:` entry, in the order applied
  std::vector<std::string> sets;    ///< the --set texts, in order
  /// The merged tree after includes, derived variants, overrides and --set, as YAML that
  /// load_scenario reads back into the same configuration (file paths made absolute).
  std::string resolved_yaml;
};

/// "elevator", "aileron", "rudder", or "none".
const char* to_string(std::optional<models::Surface> s);

}  // namespace wtsim::sim
