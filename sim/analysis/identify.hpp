#pragma once
// Aerodynamic derivative identification from the test records of `wtsim run` (issue 9; memo
// sec. 1 and 2.1: the dynamic test exists to identify the derivatives to about 1 %). Per sensor
// variant, from what that variant recorded, never from truth:
//
//   measured   p, q, r (gyros), specific force at the accelerometers, φ, θ (vertical gyro), ψ
//              (heading), x, y, z (ground tracker), surface positions, tunnel speed, cable tensions
//              (load cells), and the SAS on/off flag;
//   config     mass, inertia, reference geometry, accelerometer location and sensor ranges, cable
//              geometry and stiffness, servo time constants (the rig's own data), and, for the
//              comparison only, the true derivatives.
//
// References: Morelli & Klein, "Aircraft System Identification: Theory and Practice" (M&K),
// chapters on regression (equation error), maximum likelihood (output error), data compatibility
// and data analysis; the sandwich covariance for coloured residuals is theirs (and Morelli & Klein,
// "Determining the accuracy of maximum likelihood parameter estimates with colored residuals",
// NASA CR-194893, 1994).
//
// Time alignment: each channel's values are put back at the instants its chain sampled them
// (the chain's hold period and latencies from the variant's config, models::chain_timing) and
// interpolated onto the record's rows, so a 20 ms tracker and a 5 ms gyro share one time base.
// Data conditioning: every measured signal goes through one zero-phase low-pass (4th-order
// Butterworth run forward and backward, `lowpass_hz`); derivatives are central differences of the
// smoothed signals. The same linear filter on every signal keeps the equations consistent.
// Samples within 0.15 s of a slack cable or a saturated gyro or accelerometer are dropped.
//
// Flight-path reconstruction (data compatibility): attitude and velocity blend the rig's
// instruments (vertical gyro, heading, tracker) below `blend_hz` with the IMU's integrated rates
// and specific force above it, x̂ = x_int + LP(x_meas − x_int); the tracker's 50 Hz hold would
// otherwise put a 10 ms lag into the heave velocity and hence into α.
//
// Air data from kinematics: v_air_T = v_T + (V, 0, 0) (the air moves along −x_T at the tunnel speed
// V), v_air_B = R_BT v_air_T, α = atan2(w, u), β = asin(v/|v|). The tunnel turbulence is not
// observable and stays in the residual as process noise.
//
// Equation error: per sample the aerodynamic force and moment about the CM follow from
// Newton-Euler with the cable loads removed,
//   F_aero_B = m f_cm_B − R_BT F_cable_T,        f_cm = f_acc − ω̇ × r_acc − ω × (ω × r_acc),
//   M_aero_B = I ω̇ + ω × I ω − M_cable_B,
// the cable loads from the load cells and the measured pose (the fixed cable's split between its
// two segments from the cable model), then the coefficients (lift and drag from body axes through
// α) are regressed on
//   CL, Cm: 1, α, q̂, α̇̂, δe      (q̂ = q c̄/2V, α̇̂ = α̇ c̄/2V)
//   CY:     β, r̂, δr, 1           (CY_p and CY_da are not in the model: the set)
//   Cl, Cn: β, p̂, r̂, δa, δr, 1   (p̂ = p b/2V, r̂ = r b/2V)
// pooled over the elevator cases (longitudinal) and the rudder and aileron cases (lateral). The
// turbulence moves the body within the gusts' correlation time (the roll inertia is small), so
// the rates are correlated with the gust in the same sample and least squares is biased (Cl_p by
// about 4σ at 0.3 %); the estimator is therefore instrumental variables with the regressors
// `iv_lag_s` earlier as instruments, θ = (ZᵀX)⁻¹ Zᵀz (iv_lag_s = 0: least squares).
// Standard errors: the sandwich form for coloured residuals,
//   Cov θ̂ = (ZᵀX)⁻¹ [Σ_i Σ_j z_i R_vv(i − j) z_jᵀ] (XᵀZ)⁻¹,
// R_vv estimated from the residuals within each record, lags up to `max_lag_s` with a triangular
// lag window (Newey-West, so the matrix stays positive semi-definite).
//
// Output error: the model's own rigid-body and cable equations (models/plant) with the linear
// aerodynamic model, driven by the measured surfaces (the servo lag interpolated between samples)
// and tunnel speed, integrated by RK4 at the record's step per axis with the other axis's states
// taken from the reconstructed measurements; Gauss-Newton with a Levenberg-Marquardt safeguard on
// the outputs (q, θ, z, a_z) or (p, r, φ, ψ, y, a_y), the output covariance estimated with the
// parameters (the negative log-likelihood (N/2) Σ ln s_j), starting from the equation-error
// estimates (which also give the drag polar the longitudinal model needs). Standard errors from
// the Fisher information with the same coloured-residual correction.
//
// Identifiability: a parameter is `identifiable` when its largest pairwise correlation with
// another parameter of the same fit is at most `max_correlation` and its relative standard error
// at most `max_relative_se`; otherwise it is reported with no estimate, standard error or error.
#include <limits>
#include <string>
#include <vector>

#include "models/sensors/suite.hpp"
#include "sim/progress.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

/// both: equation and output error (the default); all: those and the filter-error method.
enum class IdentifyMethod { equation_error, output_error, both, filter_error, all };
const char* to_string(IdentifyMethod m);  ///< "equation_error", "output_error", "both", "filter_error", "all"

struct IdentifyOptions {
  std::string run_dir;                     ///< a `wtsim run` output directory (runs/, manifest.json)
  std::string out_dir;                     ///< where identify.csv goes (empty: run_dir/identify)
  std::vector<std::string> case_patterns;  ///< globs on case ids; empty: every response case
  std::vector<std::string> imus;           ///< variants; empty: every variant in the directory
  IdentifyMethod method = IdentifyMethod::both;
  std::string config;                      ///< config file; empty: DIR/config.resolved.yaml, else the one the manifest names
  std::vector<std::string> overrides;      ///< --set texts applied to that config (the resolved one holds the run's own)
  bool input_ranking = true;               ///< also fit per input type (input_ranking.csv)
  bool all_estimates = false;              ///< identify.csv: estimate and std_error also where not identifiable
  int jobs = 0;                            ///< variants identified in parallel (0: one per core)
  ProgressStyle progress = ProgressStyle::none;  ///< variants done, on stderr (sim/progress.hpp)

  // Data conditioning and decision thresholds.
  double lowpass_hz = 8.0;          ///< [Hz] cut-off of the zero-phase Butterworth
  double blend_hz = 0.2;            ///< [Hz] complementary-filter crossover (0: rig instruments only)
  double before_off_s = 0.2;        ///< [s] record used from this long before the SAS goes OFF
  double after_on_s = 2.0;          ///< [s] ... to this long after it is back ON (equation error)
  double oe_after_on_s = 1.0;       ///< [s] the same for output error (the model runs open loop)
  double fe_after_on_s = 1.0;       ///< [s] the same for filter error (the filter keeps the model on the data)
  double iv_lag_s = 0.1;            ///< [s] instruments: the regressors this much earlier (0: least squares)
  double max_lag_s = 0.5;           ///< [s] residual autocorrelation lags in the colouring correction
  double max_correlation = 0.98;    ///< [-] pairwise parameter correlation limit
  double max_relative_se = 0.05;    ///< [-] σ/|θ̂| limit: beyond it the data do not determine it
  int oe_max_iterations = 20;
  int fe_max_iterations = 15;
};

/// One parameter of one fit.
struct IdentifiedDerivative {
  std::string imu, method, subset;   ///< subset: "all" or an input type for the ranking
  std::string axis;                  ///< CL, Cm, CY, Cl, Cn
  std::string derivative;            ///< as named in the config: Cm_alpha, Cn_r, Cm0, ...
  double estimate = 0, std_error = 0, true_value = 0, error_pct = 0;
  double std_error_ls = 0;           ///< without the colouring correction (white residuals)
  bool identifiable = false;
  std::string reason;                ///< "ok", or why not identifiable
  double relative_std_error = 0;     ///< σ / |estimate|
  double max_correlation = 0;        ///< largest |ρ| with another parameter of the same fit
  std::string correlated_with;       ///< that parameter
  long n_samples = 0;                ///< samples in the fit
  double record_s = 0;               ///< [s] seconds of data in the fit
  std::string cases;                 ///< the case ids used, space separated
  double residual_rms = 0;           ///< of the fit's equation (coefficient units) or output
  /// Filter error only (NaN otherwise): the process noise the likelihood chose, as the factor on
  /// the configured gust intensity and the density of the noise on the angular-rate equations.
  double gust_scale = std::numeric_limits<double>::quiet_NaN();
  double rate_noise_rad_s_rts = std::numeric_limits<double>::quiet_NaN();  ///< [(rad/s)/√s]
};

/// Which input identifies each derivative best: the equation-error fit repeated on the records of
/// one surface and input shape ("elevator 3211", "rudder mseq", ...); best is the smallest σ·√T
/// (T the seconds of record in that fit, so inputs are compared per second of testing) among the
/// fits where the derivative's correlation with the others stays within the limit.
struct InputRanking {
  std::string imu, derivative, best_input;  ///< best_input "none" when no fit separates it
  struct Entry {
    std::string input;
    bool identifiable;
    double std_error, se_per_sqrt_s, error_pct, record_s, max_correlation;
  };
  std::vector<Entry> entries;
};

struct IdentifyResult {
  std::vector<IdentifiedDerivative> rows;   ///< imu, method, then axis order
  std::vector<InputRanking> ranking;
  std::vector<std::string> warnings;        ///< e.g. a config digest that differs from the manifest's
  std::vector<std::string> files;           ///< written files
};

/// Reads run_dir (manifest.json for the config and the runs, runs/<case>__<imu>.csv), identifies,
/// writes out_dir/identify.csv (and input_ranking.csv). Throws std::invalid_argument for a bad
/// directory, an unreadable manifest or config, or when no run matches (a command-line error).
IdentifyResult identify(const IdentifyOptions& o);

/// The same with the configuration given (tests; a run flown with overrides the manifest does not
/// record). Reads run_dir's files and writes out_dir (empty: run_dir/identify) like the above.
IdentifyResult identify(const Scenario& sc, const IdentifyOptions& o);

/// The CSV texts. identify.csv: imu, method, derivative, estimate, std_error, true_value, error_pct
/// [% of |true|], identifiable (1/0), meets_1pct, reason, axis, relative_std_error, std_error_ls,
/// max_correlation, correlated_with, n_samples, record_s, residual_rms, cases; estimate, std_error,
/// error_pct and meets_1pct are empty where the derivative is not identifiable (no number).
/// With all_estimates, estimate and std_error are written for every derivative the data carry
/// information on (identifiable 0 and error_pct empty as before; empty only with no information),
/// for studies of the estimator itself such as the spread over seeds (tools/identify_spread).
/// input_ranking.csv: imu, derivative, input, identifiable, std_error, std_error_per_sqrt_s,
/// error_pct, record_s, max_correlation, best (1 on the best input's row).
std::string identify_csv(const IdentifyResult& r, bool all_estimates = false);
std::string input_ranking_csv(const IdentifyResult& r);

/// A recorded channel on the record's own time base t: each value put back at the instant its
/// chain sampled it (ChainTiming::sample_time), the distinct samples interpolated linearly onto t
/// (the first and last held beyond the ends). Identity for a chain with no hold and no delay.
std::vector<double> align_to_sample_times(const std::vector<double>& t, const std::vector<double>& x,
                                          const models::ChainTiming& timing);

}  // namespace wtsim::sim
