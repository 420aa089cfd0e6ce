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
#include <vector>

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

/// One point of the trim schedule: the equilibrium at a tunnel speed.
struct TrimPoint {
  double wind_mps = 0;                                     ///< [m/s]
  Eigen::Vector3d surface_trim = Eigen::Vector3d::Zero();  ///< [rad] δe, δa, δr
  double theta_trim = 0;                                   ///< [rad]
};

/// The trim the law is incremental about, scheduled on the tunnel speed (which the rig sets and
/// the control computer knows), so that the α-sweep follows the quasi-static trim and the
/// position loops only correct what the schedule misses.
struct SasReference {
  std::vector<TrimPoint> schedule;                    ///< ascending wind; at least one point
  double psi_ref = 0;                                 ///< [rad]
  Eigen::Vector3d p_ref_T = Eigen::Vector3d::Zero();  ///< [m] where the model should float

  /// Linear interpolation in wind speed, held constant beyond the ends.
  TrimPoint at(double wind_mps) const;
};

struct SasState {
  double int_z = 0;  ///< [m s] ∫(z − z_ref) dt
  double int_y = 0;  ///< [m s]
};

/// One control-law sample: returns the surface commands [rad]; advances the integrators by dt.
Eigen::Vector3d sas_step(const SasParams& P, const SasReference& ref, SasState& s,
                         const models::Measurements& m, double wind_mps, double dt_s);

}  // namespace wtsim::controllers
