#include "controllers/sas.hpp"

#include <algorithm>

#include "models/common/units.hpp"

namespace wtsim::controllers {

namespace {

double position_command(const PositionLoop& L, double err, double& integ, double dt) {
  const double unclipped = L.k_p_rad_m * err + L.k_i_rad_m_s * (integ + err * dt);
  const double cmd = std::clamp(unclipped, -L.cmd_limit_rad, L.cmd_limit_rad);
  // Anti-windup: integrate only while the command is not held at its limit by that error.
  if (cmd == unclipped || (unclipped > cmd) != (err > 0)) integ += err * dt;
  return cmd;
}

AxisGains read_axis(ParamReader& m) {
  AxisGains g;
  g.k_rate_s = m.num("k_rate_s");
  g.k_attitude = m.num("k_attitude");
  m.done();
  return g;
}

PositionLoop read_position_loop(ParamReader& m) {
  PositionLoop L;
  L.k_p_rad_m = m.num("k_p_rad_m");
  L.k_i_rad_m_s = m.num("k_i_rad_m_s");
  L.cmd_limit_rad = m.num("cmd_limit_deg", Range::open_closed(0.0, 90.0)) * units::kRadPerDeg;
  m.done();
  return L;
}

}  // namespace

LawState Sas::initial_state() const { return LawState::Zero(2); }

Eigen::Vector3d Sas::step(const TrimSchedule& trim, LawState& s, const models::Measurements& m,
                          double wind_mps, double dt) const {
  const TrimPoint tp = trim.at(wind_mps);
  const double theta_cmd = tp.theta_trim + position_command(P_.lift, m.p_T.z() - p_ref_T_.z(), s(0), dt);
  const double phi_cmd = position_command(P_.lateral, m.p_T.y() - p_ref_T_.y(), s(1), dt);
  Eigen::Vector3d cmd = tp.surface_trim;
  cmd(0) += P_.pitch.k_rate_s * m.rate_B.y() + P_.pitch.k_attitude * (m.theta - theta_cmd);
  cmd(1) += P_.roll.k_rate_s * m.rate_B.x() + P_.roll.k_attitude * (m.phi - phi_cmd);
  cmd(2) += P_.yaw.k_rate_s * m.rate_B.z() + P_.yaw.k_attitude * (m.psi - psi_ref_);
  return cmd;
}

LinearGains Sas::linear_gains() const {
  // From step with the limits inactive (outputs p q r φ θ ψ x y z = columns 0..8):
  //   δe = kq q + kθ θ − kθ kp_z z − kθ ki_z ∫z
  //   δa = kp p + kφ φ − kφ kp_y y − kφ ki_y ∫y
  //   δr = kr r + kψ ψ
  LinearGains g;
  g.Ky = Eigen::MatrixXd::Zero(3, 9);
  g.Ki = Eigen::MatrixXd::Zero(3, 2);
  const SasParams& s = P_;
  g.Ky(0, 1) = s.pitch.k_rate_s; g.Ky(0, 4) = s.pitch.k_attitude; g.Ky(0, 8) = -s.pitch.k_attitude * s.lift.k_p_rad_m;
  g.Ki(0, 0) = -s.pitch.k_attitude * s.lift.k_i_rad_m_s;
  g.Ky(1, 0) = s.roll.k_rate_s; g.Ky(1, 3) = s.roll.k_attitude; g.Ky(1, 7) = -s.roll.k_attitude * s.lateral.k_p_rad_m;
  g.Ki(1, 1) = -s.roll.k_attitude * s.lateral.k_i_rad_m_s;
  g.Ky(2, 2) = s.yaw.k_rate_s; g.Ky(2, 5) = s.yaw.k_attitude;
  // An integrator with zero gain feeds nothing back.
  g.integrates = {s.lift.k_i_rad_m_s != 0, s.lateral.k_i_rad_m_s != 0};
  return g;
}

Eigen::Vector3d Sas::trim_conditions(const Eigen::Vector3d& p_T, const Eigen::Vector3d& euler) const {
  return {p_T.z() - p_ref_T_.z(), p_T.y() - p_ref_T_.y(), euler(2) - psi_ref_};
}

std::unique_ptr<const ControlLaw> read_sas(ParamReader& keys) {
  SasParams p;
  p.pitch = read_axis(*keys.map("pitch"));
  p.roll = read_axis(*keys.map("roll"));
  p.yaw = read_axis(*keys.map("yaw"));
  p.lift = read_position_loop(*keys.map("lift"));
  p.lateral = read_position_loop(*keys.map("lateral"));
  return std::make_unique<Sas>(p);
}

}  // namespace wtsim::controllers
