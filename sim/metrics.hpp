#pragma once
// Comparison metrics of one run (issue 4; docs/analysis.md "Metrics" defines each), computed from the
// run's own time history at the log rate and, for diff_vs_ideal, the same case flown with the
// `ideal` variant and the same seed.
#include <string>
#include <vector>

#include "sim/spill.hpp"

namespace wtsim::sim {

/// One log-rate sample of a run (SI: s, rad/s, rad): the test axis, and the true rates, attitude,
/// surfaces and commands the settled-window metrics read.
struct TraceSample {
  double t, rate_true, rate_meas, surface;
  double pqr[3] = {0, 0, 0};      ///< [rad/s] true body rates p, q, r
  double phi = 0, theta = 0;      ///< [rad] true roll and pitch attitude
  double defl[3] = {0, 0, 0};     ///< [rad] elevator, aileron, rudder deflections
  double cmd[3] = {0, 0, 0};      ///< [rad] their servo commands
  /// [rad] the largest of |φ, θ, ψ measured − true| (ψ wrapped): the attitude error of what the
  /// control computer reads (issue 21)
  double att_err = 0;
  unsigned char sas_on = 0;
};

/// The test axis of one run, sampled at the log rate. Past one block the samples live on disk
/// (sim/spill.hpp), so a 1000 s run takes no more memory than a 10 s one.
struct RunTrace {
  double dt_s = 0;
  double input_start_s = -1;  ///< [s] the test input's first edge (−1: no test input)
  bool off_on_case = false;   ///< a static case switched OFF then ON (limit_cycle_q applies)
  Spill<TraceSample> samples;
  void push(double t, double rate_true, double rate_meas, double surface, bool sas_on) {
    TraceSample s{t, rate_true, rate_meas, surface};
    s.sas_on = sas_on ? 1 : 0;
    samples.push(s);
  }
  void push(const TraceSample& s) { samples.push(s); }
  std::size_t size() const { return samples.size(); }
};

/// The settled window (docs/analysis.md "Metrics"): from kSettleAfterOn_s after the SAS last came ON (the
/// record's start if it never went OFF) to the record's end; a window shorter than
/// kSettledMinimum_s does not resolve the band's lowest frequency, and its metrics are absent.
inline constexpr double kSettleAfterOn_s = 3.0;     ///< [s] the re-engagement transient's decay
inline constexpr double kSettledMinimum_s = 10.0;   ///< [s] two periods of 0.2 Hz
inline constexpr double kSettledBandLo_Hz = 0.2;    ///< [Hz] heave/pitch and Dutch-roll band...
inline constexpr double kSettledBandHi_Hz = 2.0;    ///< [Hz] ...where the FOG's extra motion is (issue 15)

/// Metrics of the settled window; −1 where absent (window too short).
struct SettledMetrics {
  double start_s = -1;                 ///< [s] the window's first sample
  double q_rms = -1, theta_rms = -1;   ///< [rad/s], [rad] band-passed true q and θ
  double p_rms = -1, r_rms = -1, phi_rms = -1;  ///< [rad/s], [rad/s], [rad]
  double test_rate_rms = -1;           ///< [rad/s] band-passed true rate of the case's test axis
  double surf_rate_rms[3] = {-1, -1, -1};       ///< [rad/s] elevator, aileron, rudder rate
  double cmd_levels[3] = {-1, -1, -1};          ///< distinct command values of each surface
  /// [rad] each surface command's step size weighted by the step, Σ Δ² / Σ |Δ| over successive
  /// log samples, from the SAS's last ON to the record's end (the loop at work, not only settled):
  /// a staircase fed back moves the command in its own large steps, a continuous rate in command
  /// quanta (issue 15, finding 2). 0 when the command never moves; −1: no ON sample.
  double cmd_step_on[3] = {-1, -1, -1};
  double limit_cycle_q = -1;           ///< [rad/s] √2 q_rms, static OFF→ON cases only
  double q_off_rms = -1;  ///< [rad/s] band-passed true q over the last OFF interval, if ≥ 10 s
};

struct RunMetrics {
  /// [rad/s] the oscillation index: the test axis's true rate band-passed 0.2-2 Hz, RMS over the
  /// settled window (−1: no window of 10 s)
  double osc_index = -1;
  /// [rad/s] the index as issue 4 defined it: 2-25 Hz over every SAS-on sample, dominated by the
  /// forced transient; kept for the record, not reported
  double osc_index_transient = 0;
  double time_to_peak_s = -1;    ///< [s] from the input's start to the largest |rate| (−1: no input)
  double rate_rms_error = 0;     ///< [rad/s] RMS of measured minus true rate
  double surface_rate_rms = 0;   ///< [rad/s] RMS of the surface's deflection rate
  double diff_vs_ideal = -1;     ///< [rad/s] RMS of the true-rate difference from the ideal run (−1: none)
  double meas_step = 0;          ///< [rad/s] median step between distinct measured values
  double peak_transient = -1;    ///< [rad/s] largest |rate| from the input's start while the SAS is OFF
  /// [rad] the attitude error (TraceSample::att_err): RMS and peak over the record, RMS over the
  /// settled window (−1: none) and from the input's start while the SAS is OFF (−1: no input)
  double att_err_rms = 0, att_err_peak = 0, att_err_settled_rms = -1, att_err_input_rms = -1;
  SettledMetrics settled;
};

/// Zero-phase band-pass: 2nd-order Butterworth high-pass at f_lo and low-pass at f_hi (bilinear
/// transform with prewarping), run forward and backward.
std::vector<double> bandpass(const std::vector<double>& x, double fs_hz, double f_lo_hz, double f_hi_hz);

/// Median of the positive gaps (> 1e-9 of the largest |x|) between distinct sorted values; 0 if none.
double median_distinct_step(const std::vector<double>& x);

/// The distinct values of a signal, for median_distinct_step without keeping every sample: at
/// most kCap of them (a 14-bit quantiser has 16,384 levels); a signal with more is not quantised
/// on any scale the metric resolves, and its step is reported as 0.
class DistinctValues {
 public:
  static constexpr std::size_t kCap = std::size_t{1} << 15;
  void add(double v);
  double median_step();
  /// How many distinct values (exactly equal values are one); kCap + 1 when there were more.
  std::size_t count();

 private:
  void compact();
  std::vector<double> v_;
  std::size_t unique_ = 0;  // v_[0, unique_) is sorted and distinct
  bool overflow_ = false;
};

/// The settled-window metrics of a trace (SettledMetrics).
SettledMetrics settled_metrics(const RunTrace& tr);

RunMetrics compute_metrics(const RunTrace& tr, const RunTrace* ideal);

}  // namespace wtsim::sim
