#pragma once
// The cable-mounted rigid body (DESIGN.md "The plant"): Newton-Euler about the centre of mass with
// linear aerodynamics, the two cables, gravity and three surface servos. Immutable parameters
// (PlantParams) apart from the state vector, which the integrator owns.
//
// State layout (SI, radians):
//   p_T[3]  CM position in the tunnel frame T (x upstream, y right, z down, origin tunnel centre)
//   v_T[3]  CM velocity in T
//   q_TB[4] unit quaternion (w, x, y, z) taking body vectors to T
//   w_B[3]  body rates p, q, r
//   d[3]    surface deflections δe, δa, δr
#include <Eigen/Dense>
#include <array>
#include <vector>

#include "models/actuator.hpp"
#include "models/aero.hpp"
#include "models/airframe.hpp"
#include "models/cable.hpp"

namespace wtsim::models {

namespace sx {
constexpr int p = 0, v = 3, q = 6, w = 10, d = 13;
constexpr int kSize = 16;
}  // namespace sx

using PlantState = Eigen::Matrix<double, sx::kSize, 1>;

enum Surface { kElevator = 0, kAileron = 1, kRudder = 2 };

struct PlantParams {
  AirframeParams airframe;
  AeroParams aero;
  std::vector<CableParams> cables;          ///< the default rig has "front" and "rear"; none: a free body
  std::array<ActuatorParams, 3> actuators;  ///< elevator, aileron, rudder
  /// [m/s^2] +z_T is down; the loader sets it from environment.gravity_mps2 (config/rig.yaml)
  Eigen::Vector3d gravity_T = Eigen::Vector3d(0, 0, 9.80665);
};

/// Inputs held constant or ramped linearly between events.
struct PlantInputs {
  Eigen::Vector3d surface_cmd = Eigen::Vector3d::Zero();  ///< [rad] δe, δa, δr commands
  double wind_mps = 0;          ///< [m/s] tunnel speed V at time t0; the air moves along −x_T
  double wind_rate_mps2 = 0;    ///< [m/s^2] dV/dt
  Eigen::Vector3d gust_T = Eigen::Vector3d::Zero();       ///< [m/s] turbulence velocity at t0
  Eigen::Vector3d gust_rate_T = Eigen::Vector3d::Zero();  ///< [m/s^2]
  double t0 = 0;                ///< [s] time the ramps start from

  Eigen::Vector3d air_velocity_T(double t) const {
    const double dt = t - t0;
    return Eigen::Vector3d(-(wind_mps + wind_rate_mps2 * dt), 0, 0) + gust_T + gust_rate_T * dt;
  }
  Eigen::Vector3d air_acceleration_T() const {
    return Eigen::Vector3d(-wind_rate_mps2, 0, 0) + gust_rate_T;
  }
};

/// Everything derived from one right-hand-side evaluation, for sensors and logging.
struct PlantOutputs {
  Eigen::Matrix3d R_TB;
  AirData air;
  double alpha_dot = 0;              ///< [rad/s]
  Eigen::Vector3d F_aero_B, M_aero_B;   ///< [N], [N m] aerodynamic force in body axes, moment about the CM
  Eigen::Vector3d F_cable_B, M_cable_B; ///< [N], [N m] the cables' resultant in body axes, moment about the CM
  Eigen::Vector3d gust_T;               ///< [m/s] the turbulence velocity at t in T (the air moves at −V x_T + gust_T)
  Eigen::Vector3d specific_force_B;  ///< [m/s^2] non-gravitational acceleration of the CM, body axes
  Eigen::Vector3d w_dot_B;           ///< [rad/s^2]
  std::vector<CableLoad> cables;
  double CL = 0, CD = 0, Cm = 0;
};

Eigen::Matrix3d rotation_TB(const double* q_wxyz);

/// ẋ = f(t, x, u). Writes ẋ into xdot; fills `out` when given. Pure: no state of its own.
void plant_derivatives(const PlantParams& P, double t, const double* x, const PlantInputs& u,
                       double* xdot, PlantOutputs* out = nullptr);

/// Euler angles (roll φ, pitch θ, yaw ψ; 3-2-1 sequence) of R_TB.
Eigen::Vector3d euler_321(const Eigen::Matrix3d& R_TB);
/// Quaternion (w, x, y, z) of 3-2-1 Euler angles.
Eigen::Vector4d quaternion_from_euler(double phi, double theta, double psi);

}  // namespace wtsim::models
