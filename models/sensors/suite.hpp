#pragma once
// A sensor suite: the IMU's gyros and accelerometers, the vertical gyro, the ground 3-D position
// measurement and the heading, each a chain of stages from truth to what the control computer
// reads (DESIGN.md "Sensors: pluggable measurement pipelines"). The engine calls update() at
// every event tick and read() when the control computer samples; each stage decides when it acts.
// An attitude chain of type `ahrs` is fed by the other chains instead of truth: updated after
// them at the same tick, it reads their outputs, and its φ, θ, ψ replace the VG's and the heading
// chain's (which then is the tracker heading that aids it).
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "models/common/random.hpp"
#include "models/common/ticks.hpp"
#include "models/sensors/ahrs.hpp"
#include "models/sensors/measurement.hpp"
#include "models/sensors/stages.hpp"

namespace wtsim::models {

/// What a chain measures.
enum class ChainQuantity { rate, specific_force, attitude, position, heading };

/// A chain's own clock against the control computer's (issue 15: in the rig each sensor ran on its
/// own oscillator). The chain's stages run on local ticks L(k) = floor((k − φ)(1 + d)) of the
/// engine's tick k: φ = phase_s in ticks (a positive phase means the chain updates phase_s after
/// each computer sample instant of its period), d = drift_ppm · 1e-6 (positive: the chain's
/// clock runs fast, its periods are shorter by 1/(1 + d)).
struct ChainClock {
  /// [s] 0 ≤ φ < the chain's first stage period; nullopt (config `random`, the default): drawn per
  /// run from the run's seed, uniformly over the whole ticks of that period.
  std::optional<double> phase_s;
  double drift_ppm = 0;  ///< [ppm] frequency offset; 0 in the default config (assumed)
};

struct ChainParams {
  ChainQuantity quantity = ChainQuantity::rate;
  ChainClock clock;
  /// [m] sensor location relative to the CM, body axes (accelerometers: the lever arm).
  Eigen::Vector3d location_B = Eigen::Vector3d::Zero();
  std::vector<sensors::StageParams> stages;  ///< empty: ideal
  /// The attitude chain of type `ahrs` (models/sensors/ahrs.hpp): no stages; the suite computes φ,
  /// θ and ψ from the gyro, accelerometer and heading chains' outputs.
  std::optional<sensors::AhrsParams> ahrs;
};

struct SuiteParams {
  std::string name;        ///< variant name, as given to --imu
  std::string description;
  ChainParams gyro = chain(ChainQuantity::rate), accel = chain(ChainQuantity::specific_force),
              vertical_gyro = chain(ChainQuantity::attitude), position = chain(ChainQuantity::position),
              heading = chain(ChainQuantity::heading);

 private:
  static ChainParams chain(ChainQuantity q) {
    ChainParams c;
    c.quantity = q;
    return c;
  }
};

/// When the value a chain shows was sampled, for identification's time alignment (data
/// compatibility). A chain is taken as: its input delayed by `before_s` (each line filter's
/// low-frequency group delay τ = −H'(0)/H(0), plus half the step of a filtered line, whose
/// discretisation holds the input over the step), sampled and held every `hold_s` (the longest
/// hold of its stages, on the tick grid from t = 0), then delayed by `after_s` (output latencies,
/// serial frame transit). So the value shown at t was sampled at
///   S(t) = hold·floor((t − after) / hold) − before   (hold > 0),   t − after − before   (none).
struct ChainTiming {
  double hold_s = 0, after_s = 0, before_s = 0;
  double sample_time(double t) const;
};
ChainTiming chain_timing(const ChainParams& chain);

/// The rigid-body transfer of specific force [m/s²] from the CM to a point r_B [m] from it:
/// f(r) = f_cm + ω̇ × r + ω × (ω × r), body axes. With −r_B it is the exact inverse (IEEE negation
/// is exact), which is how identification takes the CM's specific force from an accelerometer's.
Eigen::Vector3d specific_force_at(const Eigen::Vector3d& f_cm_B, const Eigen::Vector3d& w_B,
                                  const Eigen::Vector3d& w_dot_B, const Eigen::Vector3d& r_B);

/// Specific force at a point r_B fixed in the body: f_cm + ω̇ × r + ω × (ω × r).
Eigen::Vector3d specific_force_at(const SensorTruth& t, const Eigen::Vector3d& r_B);

/// The quantisation steps on a chain's way to the control computer, per channel in the chain's SI
/// unit, from its parameters (issue 15: spec, the sweep and the loop must agree on what the
/// computer reads): `output` the sensor's own output step (0: none, a continuous output), `adc`
/// the computer A/D's step referred to the input through the D/A's sensitivity (0: no A/D, or no
/// D/A before it). The computer reads the coarser of the two, give or take one of the finer.
struct ChainSteps {
  sensors::Vec output, adc;
};
ChainSteps chain_steps(const ChainParams& chain);

/// A chain at another output word length and update period, stage by stage (retime_of): what
/// `wtsim sweep` flies and what a chain's `update_s` and `bits` in the config mean. Counts the
/// output stages: retimed, and (with bits) those without a range to take a word length over.
struct ChainRetimed {
  int outputs = 0;
  int outputs_without_range = 0;
};
ChainRetimed retime_chain(ChainParams& chain, const sensors::Retiming& r);

/// [tick] the period a chain's clock phase is drawn over: its first stage's sample period (the
/// first stage with one; 0 when no stage samples).
Tick chain_clock_period(const ChainParams& p, const TickClock& clock);

/// A chain's clock at run time: the phase as resolved for this run (drawn when `random`).
class ChainTime {
 public:
  ChainTime() = default;
  ChainTime(Tick phase, double drift_ppm) : phase_(phase), rate_(1 + drift_ppm * 1e-6) {}
  /// [tick] the chain's local tick at engine tick k.
  Tick local(Tick k) const {
    if (rate_ == 1) return k - phase_;
    return static_cast<Tick>(std::floor(static_cast<double>(k - phase_) * rate_));
  }
  /// [tick] the first engine tick at which the local tick reaches L.
  Tick first_at(Tick L) const;
  Tick phase() const { return phase_; }

 private:
  Tick phase_ = 0;
  double rate_ = 1;
};

/// One measurement chain at run time.
class Chain {
 public:
  Chain(const ChainParams& p, const TickClock& clock, std::uint64_t seed);
  void initialise(const SensorTruth& t);
  void update(Tick k, const SensorTruth& t);
  const sensors::Vec& out() const { return out_; }
  /// (period, phase) pairs, in the chain's local ticks, at which its stages act.
  std::vector<std::pair<Tick, Tick>> events() const;
  /// [tick] the first engine tick after k at which a stage acts (INT64_MAX: none). Inline for
  /// the cached answer: the suite asks each chain two or three times at every sample.
  Tick next_event(Tick k) const {
    if (k >= cached_from_ && k < cached_next_) return cached_next_;
    return next_event_after(k);
  }
  /// [s] this run's clock phase (drawn or configured).
  double phase_s() const { return phase_s_; }
  /// Whether its input or a stage reads the specific force or ω̇ (an accelerometer, a
  /// g-sensitive gyro): a sample then needs the plant's forces, not only its state.
  bool needs_forces() const { return needs_forces_; }
  /// Whether its input is the attitude or the heading (the Euler angles of the truth).
  bool needs_attitude() const {
    return p_.quantity == ChainQuantity::attitude || p_.quantity == ChainQuantity::heading;
  }
  /// Whether its output cannot change between its events (ticks at which none of its stages is
  /// due): a stage holds there, every stage before it only maps its input (so leaving them out
  /// loses nothing a later step reads) and every stage after it is settled on its unchanged
  /// input (models/sensors/stage.hpp). SensorSuite::update then leaves the chain alone there.
  bool holds_between_events() const { return holds_between_events_; }
  /// Feeds a raw input vector (tests and `wtsim spec` drive chains with test signals).
  void initialise_raw(const sensors::Vec& in, const sensors::StageContext& ctx);
  void update_raw(Tick k, const sensors::Vec& in, const sensors::StageContext& ctx);
  sensors::Vec input_of(const SensorTruth& t) const;
  /// Output of stage i after the last update (e.g. the D/A's volts, for `wtsim spec`).
  const sensors::Vec& stage_out(std::size_t i) const { return stages_.at(i)->out(); }
  std::size_t stage_count() const { return stages_.size(); }

 private:
  Tick next_event_after(Tick k) const;  // next_event() computed, and cached
  ChainParams p_;
  std::vector<std::unique_ptr<sensors::Stage>> stages_;
  ChainTime time_;
  double phase_s_ = 0;
  std::vector<std::pair<Tick, Tick>> events_;  // local (period, phase) pairs, from events()
  bool needs_forces_ = false;
  bool holds_between_events_ = false;
  // next_event's last answer: the same for every k in [from, next) (asked at every sample).
  mutable Tick cached_from_ = 1, cached_next_ = 0;
  sensors::Vec out_;
};

class SensorSuite {
 public:
  SensorSuite(const SuiteParams& p, const TickClock& clock, std::uint64_t seed);
  /// Settles every chain on the trim truth (filters and holds start in steady state).
  void initialise(const SensorTruth& trim);
  /// (period, phase) pairs [ticks] at which the chains' stages act, on their local clocks (the
  /// rate at which the suite is evaluated, for a run's cost).
  std::vector<std::pair<Tick, Tick>> event_periods() const;
  /// [tick] the first engine tick after k at which some chain's stage acts (INT64_MAX: none).
  Tick next_event(Tick k) const;
  /// This run's clock phase of each chain [s], by chain name (gyro, accel, vertical_gyro,
  /// position, heading).
  std::vector<std::pair<std::string, double>> clock_phases_s() const;
  void update(Tick now, const SensorTruth& truth);
  /// As update(), for the chains with a stage acting at `now` only: between the computer's
  /// samples a chain that does not sample holds what it showed, and its static stages are
  /// evaluated again at the next update() (issue 15: this halved the cost of free-running clocks).
  void sample(Tick now, const SensorTruth& truth);
  /// What of the truth the chains that sample at `now` read: the plant's forces
  /// (Chain::needs_forces) and the attitude (Chain::needs_attitude). sample() may be given a
  /// truth whose other parts are stale: the rates and position are always read.
  struct TruthNeeds {
    bool forces = false;
    bool attitude = false;
  };
  TruthNeeds needs_at(Tick now) const;
  const Measurements& read() const { return out_; }
  const SuiteParams& params() const { return p_; }

 private:
  void collect();
  SuiteParams p_;
  sensors::AhrsInput ahrs_input() const;
  Chain gyro_, accel_, vg_, pos_, heading_;
  std::optional<sensors::Ahrs> ahrs_;
  Measurements out_;
};

}  // namespace wtsim::models
