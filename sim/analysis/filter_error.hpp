#pragma once
// The filter-error method's estimator (Maine & Iliff, "Formulation and implementation of a
// practical algorithm for parameter estimation with process and measurement noise", NASA RP-1138
// (1985) and SIAM J. Appl. Math. 41 (1981); Jategaonkar, Flight Vehicle System Identification,
// 2006, ch. 5), apart from the model it is used with: identification's rig model (identify.cpp)
// and the linear systems of the tests.
//
// The model is a filter: given θ and a gain K, its one-step predicted outputs ŷ_k on the data z,
// x̂_k|k = x̂_k|k−1 + K (z_k − ŷ_k), x̂_k+1|k = f(x̂_k|k, u_k; θ). The gain is the steady-state
// Kalman gain of the model's linearisation (Φ, C) with process noise Q and measurement noise R,
// from the Riccati equation P = Φ (P − P Cᵀ B⁻¹ C P) Φᵀ + Q, B = C P Cᵀ + R, K = P Cᵀ B⁻¹.
// Estimation: Gauss-Newton with a Levenberg-Marquardt safeguard on the innovations' negative
// log-likelihood with their covariance concentrated out, J = (N/2) Σ_j ln b_j (b_j the mean
// squared innovation of output j), the sensitivities ∂ŷ/∂θ by forward differences with K held;
// R estimated alongside from B = C P Cᵀ + R, R = diag(B̂ − C P Cᵀ) (floored at 1 % of B̂), with K
// recomputed after each accepted step. The process-noise intensities: the factors s on Q and e on
// Q_equation (s² Q + e² Q_equation) out of the candidate pairs whose filter gives the smallest J
// (maximum likelihood on a grid), chosen at the starting θ and again at each fit's estimate, the fit
// repeated from there until the pair stays. With no process noise the gain is 0 and the method is
// output error.
//
// Several records (maneuvers) of one system are pooled in one estimate (pool_records): each record
// is its own filter run from its own initial state, the records share θ, Q, R and so the gain, and
// with their innovations stacked the likelihood and the Fisher information are the sums over the
// records, J = (N/2) Σ_j ln b_j with b_j over all N samples, M = Σ_records Sᵀ B̂⁻¹ S (Maine & Iliff,
// RP-1138, on multiple time segments; Jategaonkar 2006, ch. 5, on analysing several maneuvers
// together). Why: one maneuver excites the parameters in one pattern; records of other inputs
// excite them in others, so the pooled information has no direction that every record leaves
// weak, and the standard errors fall with the information of all of them.
#include <Eigen/Dense>
#include <functional>
#include <vector>

namespace wtsim::sim {

struct FilterErrorModel {
  long n_outputs = 0;
  /// ŷ stacked sample by sample (n_outputs per sample) for θ and gain K, on the data.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& theta, const Eigen::MatrixXd& K)> predict;
  /// The one-step transition Φ and output matrix C linearised at θ.
  std::function<void(const Eigen::VectorXd& theta, Eigen::MatrixXd& Phi, Eigen::MatrixXd& C)> linearise;
  Eigen::MatrixXd Q;  ///< process-noise covariance at factor 1
  /// Process noise on the model's own equations at factor 1 (empty: none): what the gusts do to
  /// the states within a step and what the model leaves out, which no gust state carries.
  Eigen::MatrixXd Q_equation;
};

struct FilterErrorFit {
  Eigen::VectorXd theta;
  Eigen::MatrixXd information;   ///< Σ Sᵀ B̂⁻¹ S at the estimate (B̂ diagonal)
  Eigen::MatrixXd weighted_S;    ///< B̂⁻¹ S, sample-major rows (for a coloured-residual correction)
  Eigen::VectorXd innovations;   ///< z − ŷ at the estimate
  Eigen::VectorXd b;             ///< mean squared innovation per output
  Eigen::VectorXd R;             ///< estimated measurement-noise variance per output
  Eigen::MatrixXd K;             ///< the steady-state gain at the estimate
  double noise_scale = 1;        ///< the factor on Q chosen
  double equation_scale = 0;     ///< the factor on Q_equation chosen (0: none)
  int iterations = 0;
};

/// The records pooled as one model: predict runs each record's own filter with the shared θ and K
/// and stacks their ŷ in record order (z stacked the same way); the linearisation and Q are the
/// first record's (the records are of one system at one operating point). Every record has the
/// same n_outputs and state dimension (std::invalid_argument otherwise, or when there is none).
FilterErrorModel pool_records(std::vector<FilterErrorModel> records);

/// The covariance of the noise one sample interval h collects, Q_d = ∫₀ʰ e^{As} W e^{Aᵀs} ds, for
/// ẋ = A x + w with w white of spectral density W (Van Loan, "Computing integrals involving the
/// matrix exponential", IEEE Trans. Autom. Control 23 (1978)): e^{[−A W; 0 Aᵀ] h} = [· F12; 0 F22],
/// Q_d = F22ᵀ F12. Noise on the driven states alone (a gust's own σ²(1 − e^{−2h/τ})) is its
/// diagonal block; the rest is what the gust's change during the interval does to the states it
/// drives, which makes their one-step prediction uncertain even when the gust at the sample is known.
Eigen::MatrixXd discrete_process_noise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W, double h);

/// When steady_state_gain's Riccati iteration stops: P's largest change in an iteration within
/// `relative` of P's largest element, or after `max_iterations`.
struct RiccatiStop {
  int max_iterations = 5000;
  double relative = 1e-12;
};

/// Steady-state Kalman gain (measurement update x⁺ = x⁻ + K ν) by iterating the Riccati equation
/// from P = Q; C P Cᵀ into CPC (the innovation covariance is CPC + R).
Eigen::MatrixXd steady_state_gain(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& C, const Eigen::MatrixXd& Q,
                                  const Eigen::MatrixXd& R, Eigen::MatrixXd& CPC, RiccatiStop stop = {});

/// The Gauss-Newton information SᵀWS of a weighted output fit at θ: S = ∂ŷ/∂θ by forward
/// differences (step 1e-4 of |θ_j|, at least 1e-6), ŷ = predict(θ) given as y, W the inverse
/// variance per output w (ny outputs a sample, ŷ stacked sample by sample). S and WS = W S are
/// left in the given matrices (N ny × p) for the caller's step. Output error and filter error share it.
Eigen::MatrixXd forward_difference_information(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& predict,
                                               const Eigen::VectorXd& theta, const Eigen::VectorXd& y,
                                               const Eigen::VectorXd& w, int ny, Eigen::MatrixXd& S,
                                               Eigen::MatrixXd& WS);

/// One Levenberg-Marquardt step of a Gauss-Newton fit, as output error and filter error take it:
/// θ + (M + λ diag M)⁻¹ g tried up to 8 times, λ ×10 after each rejection; the first candidate whose
/// cost(θ') is below J is kept (θ and J take it, λ falls tenfold, not below 1e-9). Returns whether
/// one was kept.
bool levenberg_marquardt_step(const Eigen::MatrixXd& M, const Eigen::VectorXd& g, Eigen::VectorXd& theta, double& J,
                              double& lambda, const std::function<double(const Eigen::VectorXd&)>& cost);

/// The estimate from θ0 on the data z (stacked like predict's ŷ); scales: the candidate factors s on
/// Q, equation_scales the candidate factors e on Q_equation (none: e = 0); the process noise is
/// s² Q + e² Q_equation with the pair of the largest likelihood at θ0.
FilterErrorFit fit_filter_error(const FilterErrorModel& m, const Eigen::VectorXd& z, const Eigen::VectorXd& theta0,
                                const std::vector<double>& scales, int max_iterations,
                                const std::vector<double>& equation_scales = {});

}  // namespace wtsim::sim
