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
// References: the tunnel centre (y_ref = z_ref = 0) and heading ψ_ref = 0.
//
// Config (`sas:`, type `sas`): pitch, roll, yaw: {k_rate_s, k_attitude};
// lift, lateral: {k_p_rad_m, k_i_rad_m_s, cmd_limit_deg}.
#include "controllers/control_law.hpp"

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

class Sas final : public ControlLaw {
 public:
  explicit Sas(const SasParams& p) : P_(p) {}
  /// (∫(z − z_ref) dt, ∫(y − y_ref) dt) [m s], both 0.
  LawState initial_state() const override;
  Eigen::Vector3d step(const TrimSchedule& trim, LawState& s, const models::Measurements& m,
                       double wind_mps, double dt_s) const override;
  LinearGains linear_gains() const override;
  /// (z − z_ref, y − y_ref, ψ − ψ_ref): the integrators stop only there.
  Eigen::Vector3d trim_conditions(const Eigen::Vector3d& p_T, const Eigen::Vector3d& euler) const override;
  const SasParams& params() const { return P_; }

 private:
  SasParams P_;
  Eigen::Vector3d p_ref_T_ = Eigen::Vector3d::Zero();  ///< [m] where the model should float
  double psi_ref_ = 0;                                 ///< [rad]
};

/// Reads the SAS keys (above) and builds the law.
std::unique_ptr<const ControlLaw> read_sas(ParamReader& keys);

}  // namespace wtsim::controllers
