#pragma once
// Mass properties and reference geometry of the cable-mounted model (memo TM-705 sec. 1, fig. 1).
#include <Eigen/Dense>

namespace wtsim::models {

/// Positions are in body axes (x nose, y right wing, z down) measured from a construction datum
/// (the nose tip by default config); the simulation's body origin is the centre of mass.
struct AirframeParams {
  double mass_kg = 30.0;                        ///< [kg] memo sec. 1: "about 30 kg"
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Identity();  ///< [kg m^2] about the CM, full tensor (Ixz)
  Eigen::Vector3d cm_datum_B = Eigen::Vector3d::Zero();     ///< [m] CM from the datum
  Eigen::Vector3d moment_ref_datum_B = Eigen::Vector3d::Zero();  ///< [m] aero moment reference from the datum
  double area_m2 = 1.0;    ///< [m^2] reference area S
  double chord_m = 1.0;    ///< [m] reference chord c̄
  double span_m = 1.49;    ///< [m] reference span b (memo sec. 1)
  double length_m = 3.2;   ///< [m] overall length (memo sec. 1), used by the envelope guard

  /// A point given from the datum, expressed relative to the CM (the body origin).
  Eigen::Vector3d from_cm(const Eigen::Vector3d& p_datum_B) const { return p_datum_B - cm_datum_B; }
};

}  // namespace wtsim::models
