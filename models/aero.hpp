#pragma once
// Linear aerodynamic derivatives (DESIGN.md "Aerodynamics"). Coefficients are nondimensional,
// angles in radians, rates nondimensionalised as p̂ = p b/2V, q̂ = q c̄/2V, r̂ = r b/2V and
// α̇̂ = α̇ c̄/2V. Lift and drag act in stability axes and are resolved to body axes; side force
// and the three moment coefficients are body-axis quantities about the moment reference point.
#include <Eigen/Dense>

#include "models/airframe.hpp"

namespace wtsim::models {

struct AeroDerivatives {
  // Longitudinal
  double CL0 = 0, CL_alpha = 0, CL_q = 0, CL_alphadot = 0, CL_de = 0;
  double CD0 = 0, CD_alpha = 0, CD_alpha2 = 0;  ///< CD = CD0 + CD_alpha α + CD_alpha2 α² (polar)
  double Cm0 = 0, Cm_alpha = 0, Cm_q = 0, Cm_alphadot = 0, Cm_de = 0;
  // Lateral-directional
  double CY_beta = 0, CY_p = 0, CY_r = 0, CY_da = 0, CY_dr = 0;
  double Cl_beta = 0, Cl_p = 0, Cl_r = 0, Cl_da = 0, Cl_dr = 0;
  double Cn_beta = 0, Cn_p = 0, Cn_r = 0, Cn_da = 0, Cn_dr = 0;
};

struct AeroParams {
  AeroDerivatives d;
  double air_density_kg_m3 = 1.225;  ///< [kg/m^3] tunnel air density
  bool enabled = true;               ///< config aero.enabled: false, no aerodynamic force or moment at all
};

/// Air-relative flow state seen by the airframe, all in body axes.
struct AirData {
  Eigen::Vector3d v_air_B;  ///< [m/s] velocity of the CM relative to the air
  double airspeed = 0;      ///< [m/s]
  double alpha = 0;         ///< [rad] atan2(w, u)
  double beta = 0;          ///< [rad] asin(v / V)
};

AirData air_data(const Eigen::Vector3d& v_air_B);

/// Aerodynamic force and moment about the CM in body axes, split into the part independent of α̇
/// and the part per unit α̇ (so the caller can solve the α̇ dependence exactly, without an
/// algebraic loop): F = F0 + F_per_alphadot·α̇, M likewise.
struct AeroLoads {
  Eigen::Vector3d F0_B, M0_B;
  Eigen::Vector3d F_per_alphadot_B, M_per_alphadot_B;
  double CL = 0, CD = 0, Cm = 0;  ///< coefficients without the α̇ terms (for logging)
};

/// surfaces = (δe, δa, δr) [rad]; w_B = body rates [rad/s].
AeroLoads aero_loads(const AeroParams& aero, const AirframeParams& airframe, const AirData& air,
                     const Eigen::Vector3d& w_B, const Eigen::Vector3d& surfaces);

}  // namespace wtsim::models
