#pragma once
// `wtsim plan`: the Cramér-Rao bound of each aerodynamic derivative a case would give with an IMU
// variant, predicted before flying (issue 20; Maine & Iliff, NASA RP-1138, 1985, ch. 5-6;
// Jategaonkar, Flight Vehicle System Identification, 2006, ch. 5 and 12).
//
// Model: the rig linearised about the case's trim (sim/linearize.hpp, linearize_with_gusts) with
// the SAS off over the record, from 0.1 s before the input to reengage_after_s after it, augmented
// by the three turbulence components as first-order Gauss-Markov states,
//   ġ = −g/τ + w,  τ = L/V,  E g² = σ² = (intensity V)²,
// discretised exactly at dt (matrix exponential, inputs held over the step), the gusts' noise
// taken through the plant over each step (discrete_process_noise: a gust changing within a step
// moves the rates within it, which no sensor at the step's start foresees). The outputs are the
// ones output error fits: (q, θ, z, a_z) for an elevator case, (p, r, φ, ψ, y, a_y) otherwise.
// Measurement noise per output channel from its sensor chain: white noise N²/T (error_model),
// the analog line's noise over its bandwidth (π/2 f_c) referred through the D/A, quantisation as
// uniform noise q²/12 (the coarser of the output and A/D steps, models::chain_steps), inflated by
// hold/dt where a chain holds a sample over several steps (a repeated sample is no new
// information), floored at 1e-6 SI (the record's resolution); each channel delayed by its chain's
// before + after latency and half its hold (models::chain_timing). The steady-state Kalman filter
// of that model (process noise from the gusts) gives the innovation covariance B = C P Cᵀ + R and
// the Fisher information
//   M = Σ_k (∂ŷ_k/∂θ)ᵀ B⁻¹ (∂ŷ_k/∂θ),
// ŷ_k the filter's predicted outputs on the noise-free response, ∂/∂θ by central differences of
// the re-linearised model with K held (the gain's own sensitivity neglected);
// the bound is √(M⁻¹)_jj. `records` repeats of the case, each in its own turbulence, pooled in one
// estimate (as identify pools a multi-seed directory) have N M, so the bound √((N M)⁻¹)_jj = σ/√N.
// CL0 and Cm0 move the trim only, not the perturbation dynamics, and are
// not listed.
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace wtsim::sim {

struct PlanOptions {
  std::vector<std::string> case_patterns;  ///< globs on case ids; empty: every response case
  std::vector<std::string> imus;           ///< variants; empty: every variant in the config
  double dt_s = 0.005;                     ///< [s] step of the predicted record
  double before_input_s = 0.1;             ///< [s] record start before the input
  int records = 1;                         ///< repeats of each case pooled in the estimate (≥ 1)
};

struct PlanRow {
  std::string case_id, imu, derivative;
  double true_value = 0;
  double crb_std_error = 0;     ///< [-] predicted one-σ bound (infinite: no information)
  double crb_relative_pct = 0;  ///< [%] of |true value|
  int records = 1;              ///< repeats of the case the bound pools
};

/// Throws std::invalid_argument for a case pattern or variant that matches nothing.
std::vector<PlanRow> plan(const Scenario& sc, const PlanOptions& o);

/// plan.csv: case, imu, derivative, crb_std_error, crb_relative_pct, true_value, records.
std::string plan_csv(const std::vector<PlanRow>& rows);

}  // namespace wtsim::sim
