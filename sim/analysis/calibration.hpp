#pragma once
// The memo's rate-table calibration (sec. 2.2, eqs. 1-15): from known input vectors r_j and the
// q sensor outputs λ_j, estimate each sensor's f = C e (scale factor and input axis) and bias Δ at
// once, λ = r·f + Δ + ε, for three orthogonal sensors or any redundant skewed set.
//
// The samples within one table setting are not independent (the 10 Hz filter, the quantisation,
// the drift): eq. 9 applied to every sample as if independent would understate the spread. So the
// fit is made to the per-setting means (one equation per distinct input vector), and σ_λ is the
// residual scatter of those means, which contains the correlated part.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace wtsim::sim {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RateTableData {
  std::vector<Eigen::Vector3d> input_deg_s;  ///< per row
  Eigen::MatrixXd outputs_V;                  ///< rows × q
  std::vector<std::string> names;             ///< sensor names (the CSV columns without "_V")
  std::string source;                         ///< the file read, named by calibrate()'s errors
};

/// Strict CSV reader: columns x_deg_s, y_deg_s, z_deg_s and q >= 1 columns ending in _V, at least
/// one data row; errors name file:line:column. Refuses, before reading, anything but a regular
/// file of at most 16 MiB. Throws CalibrationError.
RateTableData read_rate_table(const std::string& path);

struct SensorEstimate {
  std::string name;
  Eigen::Vector3d f;          ///< [V per deg/s]
  double bias = 0;            ///< [V]
  double scale_factor = 0;    ///< C = |f|
  Eigen::Vector3d axis;       ///< e = f / C
  Eigen::Vector3d sigma_f;    ///< [V per deg/s]
  double sigma_bias = 0;      ///< [V]
  double sigma_lambda = 0;    ///< [V] residual standard deviation of this sensor's setting means
  Eigen::Matrix4d covariance; ///< eq. 9: σ² (SᵀS)⁻¹, order (fx, fy, fz, Δ)
  Eigen::Vector3d nominal_axis;  ///< the coordinate axis (±) nearest to e
  double alignment_error_mrad = 0;
};

struct Calibration {
  std::vector<SensorEstimate> sensors;
  double sigma_lambda = 0;       ///< [V] pooled over the sensors
  int settings = 0, samples = 0;
  double condition = 0;          ///< of S
  bool has_compensation = false;
  Eigen::MatrixXd compensation;  ///< [deg/s per V] 3 × q: eq. 15 (q = 3), pseudo-inverse (q > 3)
  Eigen::VectorXd comp_bias;     ///< [V]
  std::string refusal;           ///< why there is no compensation
};

Calibration calibrate(const RateTableData& d);
std::string calibration_yaml(const Calibration& c);

/// The memo's procedure through a variant's gyro chain up to its analog output.
struct ProcedureParams {
  double max_rate_deg_s = 10, step_deg_s = 2;  ///< settings −max..max in steps, each axis in turn
  bool diagonals = false;           ///< also along the four body diagonals (a skewed orientation)
  double table_accuracy = 2.5e-4;   ///< [-] ±0.025 % rate error of the Contraves table (uniform)
  double filter_hz = 10;            ///< 4th-order low-pass (NF) before the A/D
  int filter_order = 4;
  double sample_hz = 10, record_s = 10, settle_s = 2;
  int adc_bits = 16;                ///< assumed PC-98 A/D
  double adc_range_V = 10;
};
std::string simulate_rate_table(const Scenario& sc, const std::string& imu, const ProcedureParams& p,
                                std::uint64_t seed);

}  // namespace wtsim::sim
