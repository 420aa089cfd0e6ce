#pragma once
// What the control computer reads: the signals of the on-board sensors (IMU rates and
// accelerations, vertical-gyro attitude) and of the ground 3-D position measurement (memo fig. 3).
// The SAS sees only these, never the plant state.
#include <Eigen/Dense>

namespace wtsim::models {

/// Truth presented to the sensors at one instant (all SI, radians).
struct SensorTruth {
  double t_s = 0;
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();       ///< [rad/s] body rates
  Eigen::Vector3d w_dot_B = Eigen::Vector3d::Zero();   ///< [rad/s^2]
  Eigen::Vector3d f_cm_B = Eigen::Vector3d::Zero();    ///< [m/s^2] specific force at the CM, body axes
  Eigen::Matrix3d R_TB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();     ///< [rad] φ, θ, ψ
  Eigen::Vector3d p_T = Eigen::Vector3d::Zero();       ///< [m] CM position in T
};

struct Measurements {
  Eigen::Vector3d rate_B = Eigen::Vector3d::Zero();   ///< [rad/s] IMU gyros after compensation
  Eigen::Vector3d accel_B = Eigen::Vector3d::Zero();  ///< [m/s^2] IMU accelerometers (specific force)
  double phi = 0, theta = 0;                          ///< [rad] vertical gyro
  Eigen::Vector3d p_T = Eigen::Vector3d::Zero();      ///< [m] ground position measurement
  double psi = 0;                                     ///< [rad] heading from VG and ground data (sec. 4)
};

}  // namespace wtsim::models
