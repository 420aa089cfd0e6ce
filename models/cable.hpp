#pragma once
// Cable mount (memo TM-705 sec. 1, fig. 2; DESIGN.md "Cables"). A cable joins two anchors fixed in
// the tunnel frame T through one attachment point on the model.
//   pulley: the cable runs through an eyelet on the model, one tension along both segments,
//           T = T0 + k (l1 + l2 − L0) + c (l̇1 + l̇2); the model may slide along the cable.
//   fixed:  each segment is its own spring, T_i = T0 + k (l_i − L0_i) + c l̇_i.
// Tension is clipped at zero (a cable cannot push); the clip is reported as slack.
#include <Eigen/Dense>
#include <string>

namespace wtsim::models {

enum class CableKind { pulley, fixed };

struct CableParams {
  std::string name;
  CableKind kind = CableKind::pulley;
  Eigen::Vector3d anchor1_T = Eigen::Vector3d::Zero();  ///< [m] first anchor in T
  Eigen::Vector3d anchor2_T = Eigen::Vector3d::Zero();  ///< [m] second anchor in T
  Eigen::Vector3d attach_B = Eigen::Vector3d::Zero();   ///< [m] attachment relative to the CM, body axes
  double pretension_N = 0;     ///< [N] T0, the tension at the rest length
  double stiffness_N_m = 0;    ///< [N/m] k
  double damping_N_s_m = 0;    ///< [N s/m] c
  /// [m] L0: for pulley the total rest length, for fixed each segment's; the segment lengths
  /// with the model at its nominal position are used when the config leaves them out.
  double rest_length1_m = 0;
  double rest_length2_m = 0;   ///< fixed only
};

struct CableLoad {
  Eigen::Vector3d F_T = Eigen::Vector3d::Zero();  ///< [N] force on the model, tunnel axes
  Eigen::Vector3d M_B = Eigen::Vector3d::Zero();  ///< [N m] moment about the CM, body axes
  double tension_N = 0;   ///< [N] pulley: the tension; fixed: mean of the two segments
  bool slack = false;     ///< some segment's tension was clipped at zero
};

/// p_T, v_T: CM position and velocity in T; R_TB: body-to-tunnel rotation; w_B: body rates.
/// Where the cable's attachment point is relative to its two anchors: the unit vectors from the
/// point toward each anchor, the segments' lengths [m] and their rates [m/s] (negative as the point
/// moves toward an anchor). A segment of zero length has no direction (e = 0).
struct CableGeometry {
  Eigen::Vector3d e1, e2;
  double l1 = 0, l2 = 0, l1dot = 0, l2dot = 0;
};
CableGeometry cable_geometry(const CableParams& c, const Eigen::Vector3d& p_T, const Eigen::Vector3d& v_T,
                             const Eigen::Matrix3d& R_TB, const Eigen::Vector3d& w_B);

/// The moment [N m] about the CM, body axes, of the force F_T [N] (tunnel axes) at the attachment.
Eigen::Vector3d cable_moment_B(const CableParams& c, const Eigen::Matrix3d& R_TB, const Eigen::Vector3d& F_T);

CableLoad cable_load(const CableParams& c, const Eigen::Vector3d& p_T, const Eigen::Vector3d& v_T,
                     const Eigen::Matrix3d& R_TB, const Eigen::Vector3d& w_B);

}  // namespace wtsim::models
