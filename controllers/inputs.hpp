#pragma once
// Test-input signals of the control-surface response tests (TM-705 sec. 3.2, fig. 17, Table 4).
//
// An InputSignal is a function of its own time (ticks, 0 at its start) that knows its
// breakpoints: the ticks where it jumps, at which the engine restarts the integrator. Between
// breakpoints the engine samples it at every event (at least every control period). A signal is
// one file: its class (or its pulse pattern) and its reader, plus one line in inputs.cpp's list;
// the config's `input:` takes its name.
//
// The Table 4 signals are trains of constant levels ±A whose edges fall on the tick clock:
//   doublet : +A for w, −A for w                         (2 w in all)         inputs/doublet.cpp
//   3211    : +A for 3w, −A for 2w, +A for w, −A for w    (7 w in all)         inputs/s3211.cpp
//   mseq    : one period of an n-bit LFSR m-sequence, each bit one w; bit 1 → +A, bit 0 → −A
//             ((2^n − 1) w in all)                                             inputs/mseq.cpp
//   file    : a recorded command read from a CSV file (t_s on the run's clock, de/da/dr_deg
//             increments), held or linearly interpolated between rows         inputs/recorded.cpp
//   multisine: orthogonal phase-optimised sums of harmonics of 1/T on one or more surfaces
//             (Morelli, AIAA 2003-5426), one period T = input_duration_s        inputs/multisine.cpp
// A negative amplitude flips the whole signal (Table 4: "−4.0" starts with the negative pulse).
// The register length n is not given by the seed (SEED-DIGEST sec. 6, *assumed*); the default of
// 5 bits gives 31 bits per period.
//
// Config (a case's keys): amplitude_deg, pulse_width_s; mseq also mseq: {register_bits,
// initial_state} (from the case or case_defaults); multisine: surfaces, band_hz, harmonics,
// amplitude_deg, input_duration_s (no surface, no pulse_width_s).
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "controllers/param_reader.hpp"
#include "models/common/ticks.hpp"

namespace wtsim::controllers {

class InputSignal {
 public:
  virtual ~InputSignal() = default;
  /// [rad] at tick t of the signal's own time; 0 before 0 and from end() on.
  virtual double value(Tick t) const = 0;
  /// Every tick where the value jumps, ascending, no duplicates: the first is 0 (the start), the
  /// last end() (the return to 0).
  virtual const std::vector<Tick>& breakpoints() const = 0;
  /// [rad] signed amplitude and [s] unit pulse width (0 when the signal has none), as the run
  /// summary reports them.
  virtual double amplitude_rad() const = 0;
  virtual double pulse_width_s() const = 0;
  Tick end() const { return breakpoints().back(); }
  /// [rad] δe, δa, δr increments at tick t of the signal's own time: value(t) on `surface` for a
  /// signal of one surface (the pulse trains); a recorded command may drive several.
  virtual Eigen::Vector3d increments(Tick t, int surface) const {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    if (surface >= 0 && surface < 3) d(surface) = value(t);
    return d;
  }
  /// The surface whose increment value() gives, when the signal names it itself (a recorded
  /// command); −1 when the case's `surface:` says.
  virtual int own_surface() const { return -1; }
  /// The signal's time is the run's (a recorded command's rows carry the record's time): it is not
  /// shifted to start at the case's input_start_s, only cut off before it.
  virtual bool on_run_clock() const { return false; }
};

/// An entry of the config's `input:` list: the signal's name, its reader (which reads the case's
/// keys; the caller rejects unread ones) and the nested key holding its own parameters, which
/// case_defaults may supply (nullptr: none).
struct InputType {
  const char* name;
  std::shared_ptr<const InputSignal> (*read)(ParamReader& case_keys);
  const char* section;
  /// The signal names its surfaces itself (a recorded command, a multisine): the case may not
  /// give `surface` or `pulse_width_s`, nor `amplitude_deg` unless takes_amplitude.
  bool own_surfaces = false;
  bool takes_amplitude = false;
  /// Where the surfaces come from instead, for the refusal's message.
  const char* own_surfaces_note = "";
};

/// Every signal type, in the order the config's error messages list them.
const std::vector<InputType>& input_types();

/// A signal placed on the run's tick clock from start_tick on.
class ScheduledInput {
 public:
  /// Throws std::invalid_argument for a negative start or an end beyond the tick range.
  ScheduledInput(std::shared_ptr<const InputSignal> s, Tick start_tick);
  /// [rad] at run tick k. O(log breakpoints).
  double value(Tick k) const { return k < start_ ? 0.0 : s_->value(own_time(k)); }
  /// [rad] δe, δa, δr increments at run tick k, `surface` the case's (see InputSignal::increments).
  Eigen::Vector3d increments(Tick k, int surface) const {
    return k < start_ ? Eigen::Vector3d::Zero() : s_->increments(own_time(k), surface);
  }
  /// [tick] the breakpoints on the run's clock.
  const std::vector<Tick>& edge_ticks() const { return edges_; }
  /// [tick] when the signal returns to 0.
  Tick end_tick() const { return edges_.back(); }

 private:
  Tick own_time(Tick k) const { return s_->on_run_clock() ? k : k - start_; }
  std::shared_ptr<const InputSignal> s_;
  Tick start_;
  std::vector<Tick> edges_;
};

// --- the pulse trains (doublet, 3211, mseq) ---------------------------------------------------

/// A run of equal levels: its length in unit widths and its sign (±1).
struct PulseRun {
  std::int64_t widths;
  int sign;
};

/// Piecewise-constant levels ±A over runs of unit width w.
class PulseTrain final : public InputSignal {
 public:
  /// Validates (std::invalid_argument naming the field: amplitude_rad finite and nonzero,
  /// pulse_ticks > 0, the train within the tick range) and precomputes the edges.
  PulseTrain(const std::vector<PulseRun>& runs, double amplitude_rad, Tick pulse_ticks, double pulse_width_s);
  double value(Tick t) const override;
  const std::vector<Tick>& breakpoints() const override { return edges_; }
  double amplitude_rad() const override { return amplitude_rad_; }
  double pulse_width_s() const override { return pulse_width_s_; }

 private:
  double amplitude_rad_, pulse_width_s_;
  std::vector<Tick> edges_;     // size levels_.size() + 1
  std::vector<double> levels_;  // [rad] levels_[k] holds on [edges_[k], edges_[k+1])
};

/// The keys every pulse train reads first: amplitude_deg (nonzero, |A| <= 30 deg) and
/// pulse_width_s (a whole number of ticks, at least one).
struct PulseKeys {
  double amplitude_rad = 0;
  Duration width;
};
PulseKeys read_pulse_keys(ParamReader& case_keys);

std::vector<PulseRun> doublet_runs();  ///< inputs/doublet.cpp
std::vector<PulseRun> s3211_runs();    ///< inputs/s3211.cpp

// --- the m-sequence (inputs/mseq.cpp) ---------------------------------------------------------

struct MseqParams {
  int register_bits = 5;             ///< [-] LFSR length n, 2..31 (seed silent: *assumed*)
  std::uint32_t initial_state = 1;   ///< [-] register contents at the first bit; nonzero, < 2^n
};

/// Feedback polynomial p(x) of the built-in n-bit table as a bit mask: bit k set ⇔ the
/// coefficient of x^k is 1 (so bit n and bit 0 are always set). Throws std::invalid_argument for
/// n outside 2..31.
std::uint32_t mseq_polynomial(int register_bits);

/// Fibonacci LFSR generating the m-sequence a_0, a_1, … of mseq_polynomial(n).
/// The register holds the n most recent future bits a_i … a_{i+n−1}, a_i in bit 0; one step outputs
/// a_i and shifts in a_{i+n} = XOR of a_{i+k} over the lower terms x^k of p(x) (the linear
/// recurrence whose characteristic polynomial is p). Hence the first n output bits are the bits of
/// initial_state, least significant first.
class Lfsr {
 public:
  explicit Lfsr(const MseqParams&);  ///< validates like mseq_bits
  std::uint8_t step();                ///< returns the next bit (0/1) and advances
  std::uint32_t state() const { return state_; }
  int register_bits() const { return n_; }

 private:
  int n_;
  std::uint32_t taps_;   // lower terms of p(x) (p without x^n)
  std::uint32_t state_;
};

/// One period (2^n − 1 bits, values 0/1) of the maximum-length sequence of the n-bit Fibonacci LFSR
/// above, starting from initial_state. Memory is 2^n bytes (n = 31 needs 2 GiB; the wind-tunnel
/// cases use n of about 5..10). Throws std::invalid_argument for n outside 2..31 or a zero or
/// out-of-range initial state.
std::vector<std::uint8_t> mseq_bits(const MseqParams&);

/// One period as runs of equal bits (equal bits merge: no edge inside a run).
std::vector<PulseRun> mseq_runs(const MseqParams&);

// --- the recorded command (inputs/recorded.cpp) ------------------------------------------------

/// A recorded surface command: rows (t_k, δ_k) on the run's clock, each a whole number of ticks.
/// hold: the value of the last row at or before t; linear: interpolated between the rows around t.
/// 0 before the first row and from the last row's time on (where control comes back after
/// reengage_after_s, as after any other input).
class RecordedCommand final : public InputSignal {
 public:
  enum class Interpolation { hold, linear };
  /// `ticks` strictly ascending, at least two; `increments_rad` [rad] δe, δa, δr at each tick;
  /// `driven`: which of them the file gave (at least one). Throws std::invalid_argument otherwise
  /// (the file's reader has said where already).
  RecordedCommand(std::vector<Tick> ticks, std::vector<Eigen::Vector3d> increments_rad,
                  std::array<bool, 3> driven, Interpolation how);
  double value(Tick t) const override { return increments(t, own_)(own_); }
  Eigen::Vector3d increments(Tick t, int surface) const override;
  const std::vector<Tick>& breakpoints() const override { return ticks_; }
  double amplitude_rad() const override;
  double pulse_width_s() const override { return 0.0; }
  int own_surface() const override { return own_; }
  bool on_run_clock() const override { return true; }

 private:
  std::vector<Tick> ticks_;
  std::vector<Eigen::Vector3d> d_;
  int own_;  // the first surface the file drives, in δe, δa, δr order
  Interpolation how_;
};

// --- the orthogonal multisine (inputs/multisine.cpp) ------------------------------------------

/// Morelli's orthogonal phase-optimised multisine (AIAA 2003-5426): on surface j,
///   u_j(t) = a_j Σ_{k ∈ K_j} cos(2π k t / T + φ_k),   0 <= t < T,
/// the K_j disjoint sets of harmonics of 1/T inside the band, interleaved across the surfaces (so
/// that ∫_0^T u_i u_j dt = 0 for i ≠ j, and each covers the whole band), φ_k from Schroeder's
/// formula refined by peak clipping and phase re-fit for a low peak factor, a_j such that
/// max |u_j| = |A| (A < 0 flips the signals).
struct MultisineDesign {
  double period_s = 0;                       ///< [s] T
  double amplitude_rad = 0;                  ///< [rad] A, each surface's peak (signed)
  std::vector<int> surfaces;                 ///< 0 δe, 1 δa, 2 δr, in the config's order
  std::vector<std::vector<int>> harmonics;   ///< per surface, the harmonic numbers k (f = k/T), ascending
  std::vector<std::vector<double>> phases;   ///< [rad] per surface, one per harmonic
  std::vector<double> harmonic_amplitude;    ///< [rad] a_j, per surface (signed as A)
  std::vector<double> peak_factor;           ///< [-] max |u_j| / rms(u_j), per surface
};

/// Designs the signals. Throws std::invalid_argument naming the key: band_hz not 0 <= lo < hi,
/// fewer than harmonics × surfaces harmonics of 1/T in [lo, hi] (k >= 1), harmonics < 1, T <= 0,
/// A zero or not finite, no surface or a repeated one.
MultisineDesign design_multisine(const std::vector<int>& surfaces, double band_lo_hz, double band_hi_hz,
                                 int harmonics, double amplitude_rad, double period_s);

/// How many harmonics k/T (k >= 1) lie in [lo, hi] Hz.
long multisine_harmonics_in_band(double band_lo_hz, double band_hi_hz, double period_s);

/// [rad] surface j's signal u_j(t) of the design at t [s].
double multisine_value(const MultisineDesign& d, std::size_t j, double t_s);

/// Relative peak factor (Morelli): (max u − min u) / (2 √2 rms u), 1 for a single sinusoid.
double relative_peak_factor(const std::vector<double>& u);

/// The design flown on the tick clock: from 0 to T (T a whole number of ticks), each surface's
/// increment evaluated at the tick (between breakpoints the engine samples it at every event).
class Multisine final : public InputSignal {
 public:
  Multisine(MultisineDesign d, const TickClock& clk);
  double value(Tick t) const override { return increments(t, own_surface())(own_surface()); }
  Eigen::Vector3d increments(Tick t, int surface) const override;
  const std::vector<Tick>& breakpoints() const override { return edges_; }
  double amplitude_rad() const override { return amplitude_; }
  double pulse_width_s() const override { return 0.0; }
  int own_surface() const override { return d_.surfaces.front(); }
  const MultisineDesign& design() const { return d_; }

 private:
  MultisineDesign d_;
  double tick_s_;
  double amplitude_;
  std::vector<Tick> edges_;  // {0, T}
};

}  // namespace wtsim::controllers
