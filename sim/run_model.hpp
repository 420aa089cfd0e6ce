#pragma once
// One run as a const model and a mutable state (STYLE.md: Drake's System + Context, Pinocchio's
// Model + Data). RunModel is built once from the Scenario, a case, a sensor variant and the run's
// seed: the plant, the sensor suite's description, the control law with its trim schedule, the
// case schedule, the event periods and the recorder layout. RunState is everything the event
// loop (sim/simulation.cpp) changes: plant state and held inputs, law state, sensor states,
// turbulence, outputs waiting for the computation delay, whether the SAS is engaged.
//
// The plant's right-hand side and the control law are interfaces so that a decorator can wrap
// them; the only decorator is the test-only fault injection of sim/faults.hpp, which the model
// installs when the scenario names faults for its case.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "models/common/random.hpp"
#include "models/plant.hpp"
#include "models/sensors/suite.hpp"
#include "sim/recorder.hpp"
#include "sim/scenario.hpp"
#include "sim/schedule.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {

/// The plant's right-hand side ẏ = f(t, y, u) as the run integrates it. Returns 0, or < 0 for an
/// unrecoverable failure the solver reports by its flag; may throw (the caller records it).
class PlantRhs {
 public:
  virtual ~PlantRhs() = default;
  virtual int derivatives(double t, const double* y, const models::PlantInputs& u, double* ydot) const = 0;
};

/// The control computer at one sample: the surface commands [rad]. Engaged, the control law's
/// (controllers/control_law.hpp) feedback about the trim schedule; disengaged, the trim
/// deflections of the record's start. Advances the law's state.
class ComputerLaw {
 public:
  virtual ~ComputerLaw() = default;
  virtual Eigen::Vector3d sample(double t_s, bool engaged, const models::Measurements& m, double wind_mps,
                                 controllers::LawState& s) const = 0;
};

/// A periodic event source on the tick clock (period 0: never due).
struct Periodic {
  Tick period = 0;
  Tick next = 0;
  bool due(Tick k) const { return period > 0 && k == next; }
  void advance(Tick k) { if (period > 0 && k == next) next += period; }
};

/// Turbulence: each component a first-order Gauss-Markov process, σ = intensity·V, τ = L/V,
/// sampled every update_s by its exact discretisation g' = φ g + σ √(1−φ²) n, φ = e^(−Δt/τ),
/// and interpolated linearly between samples so the air velocity stays continuous.
class Turbulence {
 public:
  Turbulence(const TurbulenceParams& p, std::uint64_t seed, double V);
  bool active() const { return p_.intensity > 0; }
  /// Advances one sample; returns the gust at the knot and its rate until the next knot.
  void step(double V, Eigen::Vector3d& gust, Eigen::Vector3d& rate);

 private:
  double sigma(double V) const { return p_.intensity * V; }
  TurbulenceParams p_;
  Rng rng_;
  Eigen::Vector3d cur_, next_;
};

class RunModel {
 public:
  /// Trims at the case's wind (and along an α-sweep's ramp) unless the case starts from a given
  /// state, converts the schedule to ticks.
  /// Throws what the trim or the tick conversions throw.
  RunModel(const Scenario& sc, const CaseSpec& cs, const models::SuiteParams& imu, std::uint64_t seed);
  RunModel(const RunModel&) = delete;
  RunModel& operator=(const RunModel&) = delete;

  const Scenario& scenario() const { return *sc_; }  ///< as flown (with a case's parameter faults)
  const models::PlantParams& plant() const { return sc_->plant; }
  const TickClock& clock() const { return sc_->clock; }
  const CaseSpec& cs;
  const models::SuiteParams& imu;
  const std::uint64_t seed;

 private:
  std::optional<Scenario> faulted_;  // declared before sc_: sc_ may point into it
  const Scenario* sc_;

 public:
  /// The reference the run works about: with initial_state.from: trim, the SAS-engaged
  /// equilibrium at the case's wind; with from: given, no trim is solved and this holds the given
  /// state (its attitude and position are then what the attitude limits, the summary's offsets
  /// and the disengaged computer's held deflections refer to; the SAS cannot be enabled).
  const TrimResult trim;
  const models::PlantState x0;     ///< the state the run starts from: the trim plus the case's offsets, or the given state
  const Schedule schedule;
  const Tick control_period;       ///< [tick] the control computer's sample period
  const Tick output_delay;         ///< [tick] from a sample to its D/A output
  const Tick log_period;           ///< [tick] between time-history rows
  const Tick gust_period;          ///< [tick] between turbulence knots (0: smooth flow)
  const double dt_control_s;       ///< [s] the law's sample period
  const std::optional<std::array<models::sensors::QuantizerParams, 3>> pwm;  ///< command resolution
  const RecordLayout layout;
  std::unique_ptr<const PlantRhs> rhs;
  std::unique_ptr<const ComputerLaw> law;
};

struct RunState {
  explicit RunState(const RunModel& m);

  Tick k = 0;                            ///< [tick] now
  models::PlantState x;                  ///< the plant's state
  models::PlantInputs inputs;            ///< held since the last event
  controllers::LawState law;
  models::SensorSuite sensors;
  bool sensors_settled = false;          ///< the chains have been initialised on the first truth
  Turbulence turbulence;
  SasEngagement sas;
  Eigen::Vector3d computer_out;          ///< [rad] held D/A output of the control computer
  std::deque<std::pair<Tick, Eigen::Vector3d>> pending;  ///< outputs waiting for the computation delay
  Eigen::Vector3d applied_out;           ///< [rad] what the servos are commanded
  double input_rad = 0;                  ///< [rad] the test input now
  Periodic control, log, gust;
  Tick sensor_next = 0;                  ///< [tick] the sensors' next sample (any chain)
};

}  // namespace wtsim::sim
