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

TrimPoint SasReference::at(double V) const {
  if (schedule.size() == 1 || V <= schedule.front().wind_mps) return schedule.front();
  if (V >= schedule.back().wind_mps) return schedule.back();
  std::size_t i = 1;
  while (schedule[i].wind_mps < V) ++i;
  const TrimPoint &a = schedule[i - 1], &b = schedule[i];
  const double w = (V - a.wind_mps) / (b.wind_mps - a.wind_mps);
  TrimPoint p;
  p.wind_mps = V;
  p.surface_trim = a.surface_trim + w * (b.surface_trim - a.surface_trim);
  p.theta_trim = a.theta_trim + w * (b.theta_trim - a.theta_trim);
  return p;
}

Eigen::Vector3d sas_step(const SasParams& P, const SasReference& ref, SasState& s,
                         const models::Measurements& m, double wind_mps, double dt) {
  const TrimPoint tp = ref.at(wind_mps);
  const double theta_cmd = tp.theta_trim + position_command(P.lift, m.p_T.z() - ref.p_ref_T.z(), s.int_z, dt);
  const double phi_cmd = position_command(P.lateral, m.p_T.y() - ref.p_ref_T.y(), s.int_y, dt);
  Eigen::Vector3d cmd = tp.surface_trim;
  cmd(0) += P.pitch.k_rate_s * m.rate_B.y() + P.pitch.k_attitude * (m.theta - theta_cmd);
  cmd(1) += P.roll.k_rate_s * m.rate_B.x() + P.roll.k_attitude * (m.phi - phi_cmd);
  cmd(2) += P.yaw.k_rate_s * m.rate_B.z() + P.yaw.k_attitude * (m.psi - ref.psi_ref);
  return cmd;
}

}  // namespace wtsim::controllers
