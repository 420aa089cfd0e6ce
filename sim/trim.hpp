#pragma once
// Trim: the equilibrium of the cable-mounted model at a wind speed with the SAS engaged
// (DESIGN.md data flow). Unknowns: CM position (x, y, z), attitude (φ, θ, ψ), surfaces
// (δe, δa, δr), with the model at rest. Equations: the six force and moment balances, and the
// three conditions the engaged control law enforces in steady state (ControlLaw::trim_conditions;
// the SAS: the lift control's integrator floats the model at z_ref, the lateral position hold's
// at y_ref, and heading hold ψ = ψ_ref).
// Solved with KINSOL (Newton with line search, dense difference-quotient Jacobian).
#include <string>

#include "sim/scenario.hpp"

namespace wtsim::sim {

struct TrimResult {
  double wind_mps = 0;
  models::PlantState x;       ///< full plant state at trim (v = 0, ω = 0, δ at trim)
  double alpha = 0, beta = 0;  ///< [rad]
  Eigen::Vector3d euler;       ///< [rad] φ, θ, ψ
  Eigen::Vector3d surfaces;    ///< [rad] δe, δa, δr
  std::vector<double> tensions_N;
  double residual_max = 0;     ///< largest |ẋ| component of the full plant state at the solution
  long iterations = 0;
};

TrimResult trim(const Scenario& sc, double wind_mps);

}  // namespace wtsim::sim
