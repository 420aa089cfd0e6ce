#include "models/plant.hpp"

#include <algorithm>
#include <cmath>

namespace wtsim::models {

Eigen::Matrix3d rotation_TB(const double* q) {
  // Normalise here as well as at each event, so R stays orthonormal between renormalisations.
  const Eigen::Quaterniond Q(q[0], q[1], q[2], q[3]);
  return Q.normalized().toRotationMatrix();
}

Eigen::Vector3d euler_321(const Eigen::Matrix3d& R) {
  // R_TB = Rz(ψ) Ry(θ) Rx(φ): R(2,0) = −sin θ, R(2,1) = sin φ cos θ, R(1,0) = sin ψ cos θ.
  const double theta = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double phi = std::atan2(R(2, 1), R(2, 2));
  const double psi = std::atan2(R(1, 0), R(0, 0));
  return Eigen::Vector3d(phi, theta, psi);
}

Eigen::Vector4d quaternion_from_euler(double phi, double theta, double psi) {
  const Eigen::Quaterniond Q = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX());
  return Eigen::Vector4d(Q.w(), Q.x(), Q.y(), Q.z());
}

void plant_derivatives(const PlantParams& P, double t, const double* x, const PlantInputs& u,
                       double* xdot, PlantOutputs* out) {
  const AirframeParams& af = P.airframe;
  const Eigen::Map<const Eigen::Vector3d> p_T(x + sx::p), v_T(x + sx::v), w_B(x + sx::w), d(x + sx::d);
  const Eigen::Matrix3d R = rotation_TB(x + sx::q);

  // Air-relative velocity in B: v_air_B = R_BT (v_T − w_T) (DESIGN.md "Frames").
  const Eigen::Vector3d v_air_B = R.transpose() * (v_T - u.air_velocity_T(t));
  const AirData air = air_data(v_air_B);
  const AeroLoads aero = aero_loads(P.aero, af, air, w_B, d);

  Eigen::Vector3d F_cable_T = Eigen::Vector3d::Zero(), M_cable_B = Eigen::Vector3d::Zero();
  CableLoad loads[8];
  const std::size_t nc = P.cables.size() < 8 ? P.cables.size() : 8;
  for (std::size_t i = 0; i < nc; ++i) {
    loads[i] = cable_load(P.cables[i], p_T, v_T, R, w_B);
    F_cable_T += loads[i].F_T;
    M_cable_B += loads[i].M_B;
  }

  // α̇ enters the lift linearly, and the lift enters α̇ through the translational acceleration:
  // solve that linear relation exactly instead of iterating (no algebraic loop).
  //   v̇_T = v̇0_T + R F1 α̇ / m,   d/dt v_air_B = R_BT (v̇_T − ẇ_T) − ω × v_air_B,
  //   α̇ = (u ẇ − w u̇) / (u² + w²)  ⇒  α̇ (1 − (u F1z − w F1x)/(m (u² + w²))) = (u a0z − w a0x)/(u² + w²).
  const double m = af.mass_kg;
  const Eigen::Vector3d vdot0_T = (R * aero.F0_B + F_cable_T) / m + P.gravity_T;
  const Eigen::Vector3d a0_B = R.transpose() * (vdot0_T - u.air_acceleration_T()) - w_B.cross(v_air_B);
  const double uu = v_air_B.x(), ww = v_air_B.z(), uw2 = uu * uu + ww * ww;
  double alpha_dot = 0;
  if (uw2 > 1e-12) {
    const Eigen::Vector3d& F1 = aero.F_per_alphadot_B;
    const double denom = 1.0 - (uu * F1.z() - ww * F1.x()) / (m * uw2);
    alpha_dot = (uu * a0_B.z() - ww * a0_B.x()) / uw2 / denom;
  }
  const Eigen::Vector3d F_aero_B = aero.F0_B + aero.F_per_alphadot_B * alpha_dot;
  const Eigen::Vector3d M_aero_B = aero.M0_B + aero.M_per_alphadot_B * alpha_dot;

  // Translation (Newton, in T) and rotation (Euler, about the CM, in B): I ω̇ = M − ω × I ω.
  const Eigen::Vector3d vdot_T = (R * F_aero_B + F_cable_T) / m + P.gravity_T;
  const Eigen::Matrix3d& I = af.inertia_B;
  const Eigen::Vector3d M_B = M_aero_B + M_cable_B;
  const Eigen::Vector3d w_dot_B = I.inverse() * (M_B - w_B.cross(I * w_B));

  // q̇ = ½ q ⊗ (0, ω_B).
  const double qw = x[sx::q], qx = x[sx::q + 1], qy = x[sx::q + 2], qz = x[sx::q + 3];
  const double wp = w_B.x(), wq = w_B.y(), wr = w_B.z();
  for (int i = 0; i < 3; ++i) { xdot[sx::p + i] = v_T(i); xdot[sx::v + i] = vdot_T(i); xdot[sx::w + i] = w_dot_B(i); }
  xdot[sx::q + 0] = 0.5 * (-qx * wp - qy * wq - qz * wr);
  xdot[sx::q + 1] = 0.5 * (qw * wp + qy * wr - qz * wq);
  xdot[sx::q + 2] = 0.5 * (qw * wq + qz * wp - qx * wr);
  xdot[sx::q + 3] = 0.5 * (qw * wr + qx * wq - qy * wp);
  for (int i = 0; i < 3; ++i) xdot[sx::d + i] = actuator_rate(P.actuators[i], d(i), u.surface_cmd(i));

  if (out) {
    out->R_TB = R;
    out->air = air;
    out->alpha_dot = alpha_dot;
    out->F_aero_B = F_aero_B;
    out->M_aero_B = M_aero_B;
    out->F_cable_B = R.transpose() * F_cable_T;
    out->M_cable_B = M_cable_B;
    out->gust_T = u.gust_T + u.gust_rate_T * (t - u.t0);  // the gust this evaluation's air data saw
    out->specific_force_B = (F_aero_B + out->F_cable_B) / m;
    out->w_dot_B = w_dot_B;
    out->cables.assign(loads, loads + nc);
    out->CL = aero.CL; out->CD = aero.CD; out->Cm = aero.Cm;
  }
}

}  // namespace wtsim::models
