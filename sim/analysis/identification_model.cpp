#include "sim/analysis/identification_model.hpp"

#include <cmath>
#include <stdexcept>

namespace wtsim::sim {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct ParamRef { const char* name; double models::AeroDerivatives::*member; };
const ParamRef kParams[] = {
    {"CL0", &models::AeroDerivatives::CL0}, {"CL_alpha", &models::AeroDerivatives::CL_alpha},
    {"CL_q", &models::AeroDerivatives::CL_q}, {"CL_alphadot", &models::AeroDerivatives::CL_alphadot},
    {"CL_de", &models::AeroDerivatives::CL_de}, {"CD0", &models::AeroDerivatives::CD0},
    {"CD_alpha", &models::AeroDerivatives::CD_alpha}, {"CD_alpha2", &models::AeroDerivatives::CD_alpha2},
    {"Cm0", &models::AeroDerivatives::Cm0}, {"Cm_alpha", &models::AeroDerivatives::Cm_alpha},
    {"Cm_q", &models::AeroDerivatives::Cm_q}, {"Cm_alphadot", &models::AeroDerivatives::Cm_alphadot},
    {"Cm_de", &models::AeroDerivatives::Cm_de}, {"CY_beta", &models::AeroDerivatives::CY_beta},
    {"CY_p", &models::AeroDerivatives::CY_p}, {"CY_r", &models::AeroDerivatives::CY_r},
    {"CY_da", &models::AeroDerivatives::CY_da}, {"CY_dr", &models::AeroDerivatives::CY_dr},
    {"Cl_beta", &models::AeroDerivatives::Cl_beta}, {"Cl_p", &models::AeroDerivatives::Cl_p},
    {"Cl_r", &models::AeroDerivatives::Cl_r}, {"Cl_da", &models::AeroDerivatives::Cl_da},
    {"Cl_dr", &models::AeroDerivatives::Cl_dr}, {"Cn_beta", &models::AeroDerivatives::Cn_beta},
    {"Cn_p", &models::AeroDerivatives::Cn_p}, {"Cn_r", &models::AeroDerivatives::Cn_r},
    {"Cn_da", &models::AeroDerivatives::Cn_da}, {"Cn_dr", &models::AeroDerivatives::Cn_dr},
};

}  // namespace

double models::AeroDerivatives::*derivative_member(const std::string& name) {
  for (const auto& p : kParams)
    if (name == p.name) return p.member;
  return nullptr;  // a bias the aerodynamic model does not have (Cl0, ...): true value 0
}

double true_derivative(const Scenario& sc, const std::string& name) {
  const auto m = derivative_member(name);
  return m ? sc.plant.aero.d.*m : 0.0;
}

double& derivative_ref(models::AeroDerivatives& d, const std::string& name) {
  const auto m = derivative_member(name);
  if (!m) throw std::invalid_argument("no aerodynamic derivative " + name);
  return d.*m;
}

std::vector<std::string> planned_derivatives(bool longitudinal) {
  if (longitudinal) return {"CL_alpha", "CL_q", "CL_alphadot", "CL_de", "Cm_alpha", "Cm_q", "Cm_alphadot", "Cm_de"};
  return {"CY_beta", "CY_r", "CY_dr", "Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cl_dr", "Cn_beta", "Cn_p", "Cn_r", "Cn_da", "Cn_dr"};
}

Eigen::MatrixXd information_inverse(const Eigen::MatrixXd& M, std::vector<bool>& rank_ok) {
  const long p = M.rows();
  VectorXd d(p);
  for (long i = 0; i < p; ++i) d(i) = M(i, i) > 0 ? 1.0 / std::sqrt(M(i, i)) : 0.0;
  const MatrixXd Ms = d.asDiagonal() * M * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(Ms);
  const VectorXd ev = es.eigenvalues();
  const double tol = 1e-10 * std::max(ev.maxCoeff(), 1e-300);
  MatrixXd inv = MatrixXd::Zero(p, p);
  rank_ok.assign(p, true);
  for (long j = 0; j < p; ++j) {
    const VectorXd u = es.eigenvectors().col(j);
    if (ev(j) > tol) inv += u * u.transpose() / ev(j);
    else
      for (long i = 0; i < p; ++i)
        if (std::fabs(u(i)) > 1e-3) rank_ok[i] = false;
  }
  for (long i = 0; i < p; ++i)
    if (d(i) == 0) rank_ok[i] = false;
  return d.asDiagonal() * inv * d.asDiagonal();
}

}  // namespace wtsim::sim
