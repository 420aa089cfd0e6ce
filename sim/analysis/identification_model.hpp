#pragma once
// What identification and its planning share: the aerodynamic derivatives by name, and the
// inverse of a Fisher information matrix.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "models/aero.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

/// The member of AeroDerivatives a config name denotes (Cm_alpha, Cn_r, CL0, ...); nullptr for a
/// bias the model does not have (Cl0, CY0, ...).
double models::AeroDerivatives::*derivative_member(const std::string& name);
/// Its value in the scenario (0 for a bias the model does not have).
double true_derivative(const Scenario& sc, const std::string& name);
/// A reference to it; throws std::invalid_argument for a name the model does not have.
double& derivative_ref(models::AeroDerivatives& d, const std::string& name);
/// The derivatives that move the perturbation dynamics of one axis (no CL0, Cm0): what `plan`
/// bounds, in the order identify.csv lists them.
std::vector<std::string> planned_derivatives(bool longitudinal);

/// Inverse of a symmetric positive semi-definite information matrix by eigen-decomposition after
/// scaling to unit diagonal; directions with eigenvalues below 1e-10 of the largest are dropped
/// (pseudo-inverse), and the parameters they involve are flagged false in rank_ok.
Eigen::MatrixXd information_inverse(const Eigen::MatrixXd& M, std::vector<bool>& rank_ok);

}  // namespace wtsim::sim
