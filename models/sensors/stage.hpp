#pragma once
// What every stage of a measurement chain shares (DESIGN.md "Sensors"; STYLE.md: a sensor is an
// ordered chain of small corruptions, each with its own parameters and state): the signal type,
// the run-time interface, and the traits each stage type states about itself, so the analyses
// (identification's timing, the sampled-loop model, the sweep, spec and calibration) read the
// stages through one exhaustive visit (models/sensors/stages.hpp) instead of knowing each type.
//
// Signals are vectors of q channels, SI units (rad/s, m/s^2, rad, m) until a D/A stage turns them
// into volts; the computer-input stage turns them back. Each stage has a sample period on the
// tick clock (0: it acts whenever the chain is evaluated, as a static map does). Between its
// samples a stage holds its output (zero-order hold).
#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "models/common/random.hpp"
#include "models/common/ticks.hpp"

namespace wtsim::models::sensors {

/// The most channels a chain carries (redundant sensor sets included) and the largest state of
/// an analog line filter (order 10) plus its input: signals and matrices live in fixed-capacity
/// storage, so a sensor update never allocates (docs/performance.md: the heap was 40 % of it).
/// The loader refuses a chain wider than this.
inline constexpr int kMaxChannels = 12;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxChannels, 1>;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxChannels, kMaxChannels>;
using RowVec = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxChannels>;

/// A continuous single-input single-output system ẋ = A x + B u, y = C x.
struct StateSpace { Mat A; Vec B; RowVec C; };

/// Extra inputs some stages use besides their input signal.
struct StageContext {
  Eigen::Vector3d specific_force_B = Eigen::Vector3d::Zero();  ///< for g-sensitivity
};

/// A stage's runtime: parameters, state and the held output.
class Stage {
 public:
  virtual ~Stage() = default;
  /// Steady state for a constant input (filters settled, holds loaded, drift zero).
  virtual void initialise(const Vec& in, const StageContext& ctx) = 0;
  /// Called at every chain evaluation; the stage acts when due(k).
  virtual void step(Tick k, const Vec& in, const StageContext& ctx) = 0;
  const Vec& out() const { return out_; }
  Tick period() const { return period_; }
  /// Forgets the last sample (with initialise(): the next step samples as a first one).
  void restart_clock() { seen_ = false; }
  /// Extra event ticks beyond multiples of period() (a serial frame's arrival): (period, phase).
  virtual std::vector<std::pair<Tick, Tick>> events() const {
    if (period_ > 0) return {{period_, 0}};
    return {};
  }
  /// Ticks from an input change to the output change it causes (a serial frame's transit).
  virtual Tick latency() const { return 0; }

  // What a step does between its chain's events (ticks at which no stage of the chain is due and
  // no frame arrives), so that the suite may leave a chain alone there (Chain::holds_between_events).
  // Each answers for its own stage type; false, the default, is always safe.
  /// Its output stays as it is whatever its input (a sampler between its samples).
  virtual bool holds() const { return false; }
  /// A step there changes nothing a later step reads but its output, whatever its input.
  virtual bool memoryless() const { return false; }
  /// A step there given the input of its step before leaves its output and state as they were.
  virtual bool settled() const { return false; }

 protected:
  /// Whether the stage samples at its chain's local tick k: at the first evaluation, when k is a
  /// multiple of the period; after it, when a multiple has been reached since the last
  /// evaluation. The two agree on a clock that visits every multiple; the second also keeps a
  /// chain whose clock runs fast (suite.hpp ChainClock, drift_ppm > 0) from skipping a sample
  /// when its local tick steps over a multiple. Call once per step().
  bool due(Tick k) {
    if (period_ == 0) return true;
    const Tick n = k >= 0 ? k / period_ : -((-k + period_ - 1) / period_);  // floor(k / period)
    const bool fire = seen_ ? n != last_n_ : n * period_ == k;
    seen_ = true;
    last_n_ = n;
    return fire;
  }
  Vec out_;
  Tick period_ = 0;

 private:
  bool seen_ = false;
  Tick last_n_ = 0;
};

/// A period in whole ticks; throws std::invalid_argument naming `what` when it is not one.
Tick period_ticks(double period_s, const TickClock& clock, const char* what);

// ---- Traits: every stage type defines each of these for its params (a missing one does not
// compile: models/sensors/stages.hpp visits them all).

/// How a stage moves a signal in time, for identification's time alignment (suite.hpp
/// ChainTiming): its output hold, the latency from its sample to its output, a frame's transit
/// on a line, and its low-frequency group delay τ = −H'(0)/H(0) (a line filter's, with half the
/// line's step).
struct StageTiming {
  double hold_s = 0;         ///< [s] zero-order hold period of its output (0: none)
  double latency_s = 0;      ///< [s] from its internal sample to its output showing it
  double transit_s = 0;      ///< [s] a frame's travel on a line
  double group_delay_s = 0;  ///< [s] filter group delay, before the sampling
};

/// The stage in the linear sampled-loop model (`wtsim stability`): a sampler and hold, a pure
/// delay, a frame transit (added after every other delay), a continuous filter.
struct LinearDynamics {
  double hold_s = 0;                  ///< [s] sample-and-hold period in the loop model (0: none)
  double delay_s = 0;                 ///< [s] pure delay
  double transit_s = 0;               ///< [s] a frame's travel on a line
  std::optional<StateSpace> filter;   ///< a low-pass in the loop (unit DC gain)
};

/// What a stage does to the signal's domain: a D/A turns it into volts; the computer's input
/// (A/D and compensation) reads it back into SI units. `wtsim spec` reports the D/A's volts;
/// `wtsim calibrate` replaces the computer's input by the rig's own A/D.
enum class Conversion { none, dac, computer_input };

/// A variant of a stage at another output word length and update period (`wtsim sweep`, and a
/// chain's `update_s` and `bits` in the config). Either may be left as it is.
struct Retiming {
  int bits = 0;          ///< output word length (0: keep each stage's)
  double update_s = 0;   ///< [s] update period (0: keep each stage's)
};
/// What retime() did: the sensor's output stage reports itself (the sweep needs one); an output
/// whose word length cannot change (given by an LSB, with no range) says so and stays as it was.
enum class Retimed { other, output, output_without_range };

}  // namespace wtsim::models::sensors
