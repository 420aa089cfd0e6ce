#pragma once
// Stability-augmentation law of the control computer (memo sec. 3.2-3.3, DESIGN.md "The control
// computer"): body-rate feedback times gains to each surface (the memo's "angular rate outputs
// times coefficients fed back to the actuators"), attitude hold, lift control that floats the
// model at the tunnel centre, and lateral position hold. Incremental about the trim point:
//
//   θ_cmd = θ_trim + k_p (z − z_ref) + k_i ∫(z − z_ref) dt           (lift control, clipped)
//   φ_cmd =          k_p (y − y_ref) + k_i ∫(y − y_ref) dt           (lateral position hold, clipped)
//   δe = δe_trim + k_rate q + k_att (θ − θ_cmd)
//   δa = δa_trim + k_rate p + k_att (φ − φ_cmd)
//   δr = δr_trim + k_rate r + k_att (ψ − ψ_ref)
//
// Gains carry their signs (they depend on the sign conventions of the control derivatives).
// The integrators run only while the SAS is engaged, with forward-Euler at the control period.
#include <Eigen/Dense>

#include "models/sensors/measurement.hpp"

namespace wtsim::controllers {

struct AxisGains {
  double k_rate_s = 0;    ///< [rad per rad/s] surface per body rate
  double k_attitude = 0;  ///< [rad/rad] surface per attitude error
};

struct PositionLoop {
  double k_p_rad_m = 0;      ///< [rad/m] attitude command per position error
  double k_i_rad_m_s = 0;    ///< [rad/(m s)] attitude command per integrated position error
  double cmd_limit_rad = 0;  ///< [rad] |attitude command increment| max
};

struct SasParams {
  AxisGains pitch, roll, yaw;
  PositionLoop lift;     ///< z → θ_cmd
  PositionLoop lateral;  ///< y → φ_cmd
};

/// The trim the law is incremental about.
struct SasReference {
  Eigen::Vector3d surface_trim = Eigen::Vector3d::Zero();  ///< [rad] δe, δa, δr at trim
  double theta_trim = 0;                                   ///< [rad]
  double psi_ref = 0;                                      ///< [rad]
  Eigen::Vector3d p_ref_T = Eigen::Vector3d::Zero();       ///< [m] where the model should float
};

struct SasState {
  double int_z = 0;  ///< [m s] ∫(z − z_ref) dt
  double int_y = 0;  ///< [m s]
};

/// One control-law sample: returns the surface commands [rad]; advances the integrators by dt.
Eigen::Vector3d sas_step(const SasParams& P, const SasReference& ref, SasState& s,
                         const models::Measurements& m, double dt_s);

}  // namespace wtsim::controllers
