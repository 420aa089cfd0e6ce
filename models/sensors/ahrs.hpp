#pragma once
// The on-board FOG-AHRS (issue 21; memo sec. 4, SEED-DIGEST.md finding 5): attitude and heading
// computed in the model from the IMU's own measured body rates and specific force, so that no
// vertical gyro is carried. It is the attitude chain of type `ahrs` (config/sensors.yaml): the
// first chain fed by other chains' outputs, the gyro and accelerometer chains' values after their
// whole chains (quantisation, holds, delays, compensation) and the ground tracker's heading chain.
//
// Every update period T (a whole number of ticks, on the engine's tick clock, phase 0: the AHRS
// processor is assumed to share the control computer's clock):
//  1. strapdown: q_TB ← q_TB ⊗ exp(φ), φ the rotation vector over the last period from the two
//     latest rate samples, φ = T (ω₀ + ω₁)/2 + T²/12 ω₀ × ω₁ (the Bortz equation's coning term
//     for a rate varying linearly over the period; Savage, Strapdown Analytics, 2000, sec. 7.1);
//  2. levelling by the measured specific force f_B, whose direction is gravity's when the model
//     does not accelerate, and heading by the tracker's ψ:
//     - `complementary`: the tilt error angle ε between the estimated and the measured "up"
//       and the heading error δψ are taken out by κ = T/(τ + T) each update (backward Euler of
//       ẋ = ω + (y − x)/τ), so a constant gyro bias b leaves the steady tilt error b τ, and an
//       acceleration a the tilt atan(a/g) (the direction the filter is given as "up");
//     - `kalman`: an error-state filter on δθ_T (attitude error, tunnel axes) and δb_B (gyro
//       bias), propagated with the gyro's angle random walk and the bias's random walk, updated
//       by the unit specific force (H = [R_TBᵀ [e×], 0], e = −z_T) with a noise that grows with
//       the non-gravitational acceleration, σ = σ₀ + k | |f|/g − 1 |, and by the tracker's ψ;
//       the bias estimate is removed from the rates before the strapdown step.
// It starts aligned: tilt from f_B (static levelling), heading from the tracker, bias zero.
#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "models/common/ticks.hpp"

namespace wtsim::models::sensors {

enum class AhrsFilter { complementary, kalman };

/// The Kalman filter's noise model, SI. Densities in IEEE Std 952's reading (config/sensors.yaml
/// header): a rate density N gives an angle variance N² T per update of period T.
struct AhrsKalmanParams {
  double gyro_noise_rad_s_rtHz = 0;  ///< [rad/s/√Hz] angle random walk of the rates it is fed
  double bias_walk_rad_s_rts = 0;    ///< [rad/s/√s] gyro bias random walk
  double attitude_sigma0_rad = 0;    ///< [rad] initial attitude uncertainty (per axis)
  double bias_sigma0_rad_s = 0;      ///< [rad/s] initial bias uncertainty (per axis)
  double gravity_sigma_rad = 0;      ///< [rad] σ₀: the unit specific force's noise, model still
  double gravity_sigma_per_g = 0;    ///< [rad per g] k: its growth with | |f|/g − 1 |
  double heading_sigma_rad = 0;      ///< [rad] the tracker heading's noise
};

/// Defaults, assumed (the memo gives no AHRS design): the control computer's 5 ms period
/// (config/control.yaml) and round 10 s time constants, between the gyro's errors (which a longer
/// τ lets stand) and the accelerations' (which a shorter one lets in); the shipped variants set
/// their own (config/sensors.yaml, docs/physics.md "AHRS").
struct AhrsParams {
  AhrsFilter filter = AhrsFilter::complementary;
  double period_s = 0.005;      ///< [s] update period
  double tilt_tau_s = 10;       ///< [s] complementary: levelling time constant τ
  double heading_tau_s = 10;    ///< [s] complementary: heading-aiding time constant
  AhrsKalmanParams kalman;
};

/// What the AHRS reads at an update: the gyro and accelerometer chains' outputs (SI, body axes)
/// and the tracker's heading.
struct AhrsInput {
  Eigen::Vector3d rate_B = Eigen::Vector3d::Zero();  ///< [rad/s]
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();     ///< [m/s²] specific force
  double psi_aid = 0;                                ///< [rad]
};

/// The rotation vector over one period from two rate samples at its ends (header, step 1).
Eigen::Vector3d rotation_increment(const Eigen::Vector3d& w0, const Eigen::Vector3d& w1, double T);
/// exp of a rotation vector as a unit quaternion.
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& phi);
/// The attitude levelled from a specific force (φ, θ) with heading ψ: q_TB.
Eigen::Quaterniond levelled(const Eigen::Vector3d& f_B, double psi);
/// The angle wrapped into (−π, π].
double wrap_angle(double a);

class Ahrs {
 public:
  using Cov = Eigen::Matrix<double, 6, 6>;
  Ahrs(const AhrsParams& p, const TickClock& clock);
  /// Aligned on the input (header) at engine tick k, an update instant (the run's start); the
  /// next update integrates from this input's rate.
  void initialise(Tick k, const AhrsInput& in);
  /// Whether engine tick k is an update instant not yet taken.
  bool due(Tick k) const { return k % period_ == 0 && (!stepped_ || k != last_k_); }
  /// Updates when due(k); otherwise holds.
  void step(Tick k, const AhrsInput& in);
  Tick period() const { return period_; }
  const Eigen::Quaterniond& q_TB() const { return q_; }
  /// [rad] φ, θ, ψ of the estimate.
  Eigen::Vector3d euler() const;
  /// [rad/s] the Kalman filter's bias estimate (zero for the complementary filter).
  const Eigen::Vector3d& bias_B() const { return b_; }
  /// The Kalman filter's covariance over (δθ_T, δb_B).
  const Cov& covariance() const { return P_; }
  const AhrsParams& params() const { return p_; }

 private:
  void correct_complementary(const AhrsInput& in);
  void correct_kalman(const AhrsInput& in);
  AhrsParams p_;
  Tick period_ = 1;
  double T_ = 0;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_prev_ = Eigen::Vector3d::Zero();
  Cov P_ = Cov::Zero();
  bool stepped_ = false;
  Tick last_k_ = 0;
};

}  // namespace wtsim::models::sensors
