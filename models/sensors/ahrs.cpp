#include "models/sensors/ahrs.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "models/common/units.hpp"
#include "models/plant.hpp"

namespace wtsim::models::sensors {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// "Up" in the tunnel frame: the direction of the specific force of a model at rest (z_T down).
const Eigen::Vector3d kUp_T(0, 0, -1);

}  // namespace

Eigen::Vector3d rotation_increment(const Eigen::Vector3d& w0, const Eigen::Vector3d& w1, double T) {
  // ω(t) = ω₀ + (ω₁ − ω₀) t/T over the period: ∫ω dt = T (ω₀ + ω₁)/2, and the Bortz equation's
  // second-order term ½ ∫ α(t) × ω(t) dt, α = ∫₀ᵗ ω, is T²/12 ω₀ × ω₁.
  return 0.5 * T * (w0 + w1) + (T * T / 12.0) * w0.cross(w1);
}

Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  const Eigen::Vector3d v = std::sin(0.5 * a) / a * phi;
  return Eigen::Quaterniond(std::cos(0.5 * a), v.x(), v.y(), v.z());
}

Eigen::Quaterniond levelled(const Eigen::Vector3d& f_B, double psi) {
  // At rest f_B = R_BT (0, 0, −g) = g (sin θ, −sin φ cos θ, −cos φ cos θ).
  const double theta = std::atan2(f_B.x(), std::hypot(f_B.y(), f_B.z()));
  const double phi = std::atan2(-f_B.y(), -f_B.z());
  const Eigen::Vector4d q = quaternion_from_euler(phi, theta, psi);
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3));
}

double wrap_angle(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a <= -M_PI ? a + 2 * M_PI : a;
}

Ahrs::Ahrs(const AhrsParams& p, const TickClock& clock) : p_(p) {
  if (!clock.to_ticks(p.period_s, period_) || period_ <= 0)
    throw std::invalid_argument("ahrs period " + std::to_string(p.period_s) + " s is not a positive whole number of ticks");
  T_ = clock.seconds(period_);
}

void Ahrs::initialise(Tick k, const AhrsInput& in) {
  q_ = levelled(in.f_B, in.psi_aid);
  b_.setZero();
  w_prev_ = in.rate_B;
  P_.setZero();
  const AhrsKalmanParams& kf = p_.kalman;
  P_.topLeftCorner<3, 3>().diagonal().setConstant(kf.attitude_sigma0_rad * kf.attitude_sigma0_rad);
  P_.bottomRightCorner<3, 3>().diagonal().setConstant(kf.bias_sigma0_rad_s * kf.bias_sigma0_rad_s);
  stepped_ = true;
  last_k_ = k;
}

Eigen::Vector3d Ahrs::euler() const { return euler_321(q_.toRotationMatrix()); }

void Ahrs::step(Tick k, const AhrsInput& in) {
  if (!due(k)) return;
  stepped_ = true;
  last_k_ = k;
  const bool kf = p_.filter == AhrsFilter::kalman;
  const Eigen::Vector3d w0 = w_prev_ - b_, w1 = in.rate_B - b_;
  q_ = (q_ * quaternion_exp(rotation_increment(w0, w1, T_))).normalized();
  w_prev_ = in.rate_B;
  if (kf) {
    // Φ = [I, −R_TB T; 0, I] for δθ̇_T = −R_TB δb_B; Q from the two random walks.
    Cov F = Cov::Identity();
    F.topRightCorner<3, 3>() = -q_.toRotationMatrix() * T_;
    Cov Q = Cov::Zero();
    const AhrsKalmanParams& c = p_.kalman;
    Q.topLeftCorner<3, 3>().diagonal().setConstant(c.gyro_noise_rad_s_rtHz * c.gyro_noise_rad_s_rtHz * T_);
    Q.bottomRightCorner<3, 3>().diagonal().setConstant(c.bias_walk_rad_s_rts * c.bias_walk_rad_s_rts * T_);
    P_ = F * P_ * F.transpose() + Q;
    correct_kalman(in);
  } else {
    correct_complementary(in);
  }
}

void Ahrs::correct_complementary(const AhrsInput& in) {
  const double kt = T_ / (p_.tilt_tau_s + T_), kh = T_ / (p_.heading_tau_s + T_);
  const double fn = in.f_B.norm();
  if (fn > 0) {
    // The rotation that takes the measured "up" (f in T axes through the estimate) onto −z_T:
    // axis y × e, angle atan2(|y × e|, y·e); κ of it is taken out.
    const Eigen::Vector3d y = q_ * (in.f_B / fn);
    const Eigen::Vector3d c = y.cross(kUp_T);
    const double s = c.norm();
    if (s > 0) q_ = quaternion_exp(kt * std::atan2(s, y.dot(kUp_T)) / s * c) * q_;
  }
  const double dpsi = wrap_angle(in.psi_aid - euler()(2));
  q_ = (quaternion_exp(Eigen::Vector3d(0, 0, kh * dpsi)) * q_).normalized();
}

void Ahrs::correct_kalman(const AhrsInput& in) {
  const AhrsKalmanParams& c = p_.kalman;
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  Eigen::Matrix<double, 4, 1> z = Eigen::Matrix<double, 4, 1>::Zero();
  Eigen::Matrix<double, 4, 6> H = Eigen::Matrix<double, 4, 6>::Zero();
  Eigen::Matrix4d Rm = Eigen::Matrix4d::Zero();
  const double fn = in.f_B.norm();
  int n = 0;
  if (fn > 0) {
    // u = R_BT (I − [δθ×]) e = û + R_BT [e×] δθ: the unit specific force against the estimate's.
    z.head<3>() = in.f_B / fn - R.transpose() * kUp_T;
    H.topLeftCorner<3, 3>() = R.transpose() * skew(kUp_T);
    const double sigma = c.gravity_sigma_rad + c.gravity_sigma_per_g * std::fabs(fn / units::kStandardGravity - 1);
    Rm.topLeftCorner<3, 3>().diagonal().setConstant(sigma * sigma);
    n = 3;
  }
  // ψ of (I + [δθ×]) R̂ moves by δθ_z (to first order in the tilt).
  z(n) = wrap_angle(in.psi_aid - euler()(2));
  H(n, 2) = 1;
  Rm(n, n) = c.heading_sigma_rad * c.heading_sigma_rad;
  ++n;
  const auto Hn = H.topRows(n);
  const Eigen::MatrixXd S = Hn * P_ * Hn.transpose() + Rm.topLeftCorner(n, n);
  const Eigen::MatrixXd K = P_ * Hn.transpose() * S.inverse();
  const Eigen::Matrix<double, 6, 1> dx = K * z.head(n);
  const Cov IKH = Cov::Identity() - K * Hn;
  // Joseph form: keeps P symmetric and positive over many updates.
  P_ = IKH * P_ * IKH.transpose() + K * Rm.topLeftCorner(n, n) * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  q_ = (quaternion_exp(dx.head<3>()) * q_).normalized();
  b_ += dx.tail<3>();
}

}  // namespace wtsim::models::sensors
