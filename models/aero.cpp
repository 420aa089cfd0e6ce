#include "models/aero.hpp"

#include <algorithm>
#include <cmath>

namespace wtsim::models {

AirData air_data(const Eigen::Vector3d& v_air_B) {
  AirData a;
  a.v_air_B = v_air_B;
  a.airspeed = v_air_B.norm();
  a.alpha = std::atan2(v_air_B.z(), v_air_B.x());
  a.beta = a.airspeed > 0 ? std::asin(std::clamp(v_air_B.y() / a.airspeed, -1.0, 1.0)) : 0.0;
  return a;
}

AeroLoads aero_loads(const AeroParams& aero, const AirframeParams& af, const AirData& air,
                     const Eigen::Vector3d& w_B, const Eigen::Vector3d& surfaces) {
  const AeroDerivatives& d = aero.d;
  AeroLoads out;
  const double V = air.airspeed;
  // No flow (the rig at rest) or the aerodynamics switched off (aero.enabled: false): no load.
  if (!aero.enabled || !(V > 1e-6)) {
    out.F0_B.setZero(); out.M0_B.setZero();
    out.F_per_alphadot_B.setZero(); out.M_per_alphadot_B.setZero();
    return out;
  }
  const double qbar_S = 0.5 * aero.air_density_kg_m3 * V * V * af.area_m2;
  const double a = air.alpha, b = air.beta;
  const double de = surfaces(0), da = surfaces(1), dr = surfaces(2);
  const double ph = w_B(0) * af.span_m / (2 * V);
  const double qh = w_B(1) * af.chord_m / (2 * V);
  const double rh = w_B(2) * af.span_m / (2 * V);
  const double k_ad = af.chord_m / (2 * V);  // α̇ → α̇̂

  out.CL = d.CL0 + d.CL_alpha * a + d.CL_q * qh + d.CL_de * de;
  out.CD = d.CD0 + d.CD_alpha * a + d.CD_alpha2 * a * a;
  out.Cm = d.Cm0 + d.Cm_alpha * a + d.Cm_q * qh + d.Cm_de * de;
  const double CY = d.CY_beta * b + d.CY_p * ph + d.CY_r * rh + d.CY_da * da + d.CY_dr * dr;
  const double Cl = d.Cl_beta * b + d.Cl_p * ph + d.Cl_r * rh + d.Cl_da * da + d.Cl_dr * dr;
  const double Cn = d.Cn_beta * b + d.Cn_p * ph + d.Cn_r * rh + d.Cn_da * da + d.Cn_dr * dr;

  // Stability axes → body axes: X = −D cos α + L sin α, Z = −D sin α − L cos α.
  const double ca = std::cos(a), sa = std::sin(a);
  auto lift_drag_to_B = [&](double CL, double CD) {
    return Eigen::Vector3d(qbar_S * (-CD * ca + CL * sa), 0.0, qbar_S * (-CD * sa - CL * ca));
  };
  out.F0_B = lift_drag_to_B(out.CL, out.CD);
  out.F0_B.y() = qbar_S * CY;
  const Eigen::Vector3d M_ref(qbar_S * af.span_m * Cl, qbar_S * af.chord_m * out.Cm, qbar_S * af.span_m * Cn);
  // Transfer from the moment reference point to the CM: M_cm = M_ref + r_ref/cm × F.
  const Eigen::Vector3d r_ref = af.from_cm(af.moment_ref_datum_B);
  out.M0_B = M_ref + r_ref.cross(out.F0_B);

  out.F_per_alphadot_B = lift_drag_to_B(d.CL_alphadot * k_ad, 0.0);
  out.M_per_alphadot_B = Eigen::Vector3d(0.0, qbar_S * af.chord_m * d.Cm_alphadot * k_ad, 0.0) +
                         r_ref.cross(out.F_per_alphadot_B);
  return out;
}

}  // namespace wtsim::models
