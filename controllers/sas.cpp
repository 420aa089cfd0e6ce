#include "controllers/sas.hpp"

#include <algorithm>

namespace wtsim::controllers {

namespace {
double position_command(const PositionLoop& L, double err, double& integ, double dt) {
  const double unclipped = L.k_p_rad_m * err + L.k_i_rad_m_s * (integ + err * dt);
  const double cmd = std::clamp(unclipped, -L.cmd_limit_rad, L.cmd_limit_rad);
  // Anti-windup: integrate only while the command is not held at its limit by that error.
  if (cmd == unclipped || (unclipped > cmd) != (err > 0)) integ += err * dt;
  return cmd;
}
}  // namespace

Eigen::Vector3d sas_step(const SasParams& P, const SasReference& ref, SasState& s,
                         const models::Measurements& m, double dt) {
  const double theta_cmd = ref.theta_trim + position_command(P.lift, m.p_T.z() - ref.p_ref_T.z(), s.int_z, dt);
  const double phi_cmd = position_command(P.lateral, m.p_T.y() - ref.p_ref_T.y(), s.int_y, dt);
  Eigen::Vector3d cmd = ref.surface_trim;
  cmd(0) += P.pitch.k_rate_s * m.rate_B.y() + P.pitch.k_attitude * (m.theta - theta_cmd);
  cmd(1) += P.roll.k_rate_s * m.rate_B.x() + P.roll.k_attitude * (m.phi - phi_cmd);
  cmd(2) += P.yaw.k_rate_s * m.rate_B.z() + P.yaw.k_attitude * (m.psi - ref.psi_ref);
  return cmd;
}

}  // namespace wtsim::controllers
