#pragma once
// `wtsim gains`: loop-gain sensitivity of the sampled-data loop (issue 15). Finding 3 of the memo
// blames the FOG-IMU's larger oscillation with the control ON on its quantisation AND its update
// delay. The linear loop (stability.hpp) has no quantisation, so it isolates the delay half: how
// much loop damping and margin each variant's delay (hold at a free-running phase, latency,
// filters) costs against a reference sensor without delay, as the SAS gains grow and the loop's
// own phase margin shrinks.
//
// Per gain scale s (the pitch, roll and yaw SAS gains k_rate_s and k_attitude times s; the lift and
// lateral position loops' k_p, k_i unchanged) and per sensor variant: the three loops' margins
// (margins(), sampled) and the least-damped governed sampled mode (sampled_modes(); governed():
// not the cable modes nor a controller/sensor state), at each clock the variant has (given, or
// mean and worst for `random` chains).
//
// The trim is taken once at the wind: it does not depend on the SAS gains, because the engaged
// law's steady-state conditions (Sas::trim_conditions: z = z_ref, y = y_ref, ψ = ψ_ref) hold no
// gain, and the linear plant (linearize()) reads no gain either; tests/sim/analysis/
// gain_study_test.cpp checks the trim at s = 1 against s = 3.
//
// Onset rule (the delay half "appears"): the smallest scale at which the variant's least governed
// damping ratio falls more than kOnsetDrop (25 %) below the reference's at the same scale, each
// at its rule clock (`worst` for a variant with `random` chains, else `given`):
//     ζ_ref(s) − ζ_var(s) > 0.25 ζ_ref(s),   with ζ_ref(s) > 0.
// Relative, not the absolute design floor ζ = 0.2: as the gains grow the reference itself falls
// below the floor (its heave mode, a matter of the pitch gains, not of any delay), so a floor
// crossing would measure the gain; the relative drop is what the delay alone takes. Least is
// compared with least, whatever mode each is (the rows name both). 25 %: at the design gains the
// variants' least governed damping is within a few per cent of the reference's (`wtsim gains`), so
// a quarter is no rounding, yet it flags a mode well before it is unstable. Scales where the
// reference is itself unstable (ζ_ref ≤ 0) cannot show a delay cost and are skipped. As context,
// the first scale from the design gains (s = 1) upward at which each falls below the floor.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "sim/analysis/stability.hpp"
#include "sim/progress.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

inline constexpr double kOnsetDrop = 0.25;        ///< [-] of the reference's ζ: the onset rule
inline constexpr double kDampingFloor = 0.2;      ///< [-] docs/defaults.md "SAS design": the SAS-on design floor

/// Which SAS axes a gain scale multiplies (pitch, roll, yaw).
using GainAxes = std::array<bool, 3>;
inline constexpr GainAxes kAllAxes = {true, true, true};

/// 0.5, 0.75, …, 5: steps of 0.25, so an onset is located within 0.25; the design gains (s = 1)
/// inside, and far enough up that the default config's fog_analog is unstable at its worst clock
/// at the top (`wtsim gains`).
std::vector<double> default_gain_scales();

struct GainStudyOptions {
  double wind_mps = 35;                  ///< [m/s]
  std::vector<double> scales = default_gain_scales();  ///< each > 0; sorted, repeats dropped
  std::vector<std::string> imus = {"fog_analog", "conventional"};
  std::string reference = "ideal";       ///< the sensor without delay the cost is measured against
  GainAxes axes = kAllAxes;
  ProgressStyle progress = ProgressStyle::none;  ///< variant x scale studies done, on stderr
};

/// The scenario with the `sas` law's k_rate_s and k_attitude of the chosen axes times `scale`
/// (a copy of its SasParams; the position loops as they are). Throws std::invalid_argument when
/// the law is not the `sas` law or the scale is not finite and > 0.
Scenario with_sas_gains_scaled(const Scenario& sc, double scale, const GainAxes& axes = kAllAxes);

/// One loop of one variant at one clock and gain scale, with that variant's and clock's least
/// governed mode (the same on the three loop rows).
struct GainRow {
  double gain_scale = 1;
  std::string imu;
  bool reference = false;
  std::string clock;   ///< given | mean | worst (stability.hpp ModeRow::clock)
  std::string loop;    ///< pitch | roll | yaw
  double gain_margin_db = INFINITY, phase_margin_deg = INFINITY, delay_margin_ms = INFINITY;
  double crossover_hz = 0;
  double min_governed_damping = INFINITY;  ///< [-] (−1 for an unstable real mode, as sampled_modes gives)
  std::string min_governed_mode;
  double min_governed_freq_hz = 0;
};

/// The onset of the delay half for one variant (the rule above).
struct GainOnset {
  std::string imu, reference;
  std::string clock, reference_clock;    ///< the rule clocks
  double max_scale = 0;                  ///< the largest scale studied
  std::optional<double> scale;           ///< none: not reached up to max_scale
  // At the onset scale (meaningful only with `scale`):
  std::string loop;                      ///< the reference's loop with the least phase margin there
  double reference_phase_margin_deg = 0, phase_margin_deg = 0;  ///< that loop, reference and variant
  double reference_damping = 0, damping = 0;                   ///< least governed ζ
  std::string reference_mode, mode;
  double drop_fraction = 0;              ///< (ζ_ref − ζ_var) / ζ_ref
  /// the first scale ≥ 1 with ζ < kDampingFloor, variant and reference
  std::optional<double> floor_scale, reference_floor_scale;
};

struct GainStudy {
  double wind_mps = 0;
  std::vector<GainRow> rows;             ///< by scale, then the reference, then --imu order
  std::vector<GainOnset> onsets;         ///< one per variant, in --imu order
};

/// The whole study: pure, no I/O. Throws std::invalid_argument for an unknown variant or reference,
/// an empty or non-positive scale list, or a law that is not the `sas` law.
GainStudy run_gain_study(const Scenario& sc, const GainStudyOptions& o);

/// The rule on rows (any source): per variant in `imus`, against `reference`'s rows of the same scales.
std::vector<GainOnset> find_onsets(const std::vector<GainRow>& rows, const std::string& reference,
                                   const std::vector<std::string>& imus);

/// The onset rule in words, as gains_summary.csv's `rule` column and --help state it.
std::string onset_rule_text();

std::string gains_csv(const GainStudy& st);
std::string gains_summary_csv(const GainStudy& st);
/// "onset at s=2.75" or "not reached up to s=5".
std::string onset_verdict(const GainOnset& o);

}  // namespace wtsim::sim
