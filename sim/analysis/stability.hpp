#pragma once
// `wtsim stability`: modes of the cable-mounted model with the SAS off and on, continuous and as
// the sampled-data loop the control computer closes, and loop-at-a-time margins.
//
// Sampled loop: the linear plant (sim/linearize.hpp) with each measured channel's sensor dynamics
// (analog filters as states, the sensor's hold at its update period, its latency as a delay line),
// the computer sampling and holding its command at its period, on a base step that divides every
// period; the monodromy matrix over the common period gives the eigenvalues in z, exactly (the
// plant and filters by the matrix exponential). Quantisation and noise are left out (linear).
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "sim/linearize.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

struct ModeRow {
  std::string sas, model, imu;     ///< sas: off|on; model: continuous|sampled
  std::complex<double> s;          ///< [1/s] equivalent s-plane eigenvalue
  std::complex<double> z;          ///< z-plane eigenvalue (sampled only), over `period_s`
  double period_s = 0;
  double freq_hz = 0, damping = 1;
  std::string mode;
};

struct MarginRow {
  std::string loop, model, imu;    ///< loop: pitch|roll|yaw
  double gain_margin_db = INFINITY, phase_margin_deg = INFINITY, delay_margin_ms = INFINITY;
  double crossover_hz = 0;
};

/// What the SAS reads through one channel, as a linear system.
struct ChannelDynamics {
  double hold_s = 0;      ///< [s] the sensor's update period (0: continuous)
  double latency_s = 0;   ///< [s] from its sample to the computer seeing it
  std::vector<models::sensors::StateSpace> filters;  ///< analog low-passes in the chain
};
/// Channels in the order of LinearModel::outputs: p, q, r, φ, θ, ψ, x, y, z.
std::vector<ChannelDynamics> channel_dynamics(const models::SuiteParams& s);

std::string mode_name(const Eigen::VectorXcd& v_plant, const std::complex<double>& s);
bool governed(const std::string& mode);

std::vector<ModeRow> continuous_modes(const Scenario& sc, const LinearModel& lm, bool sas_on);
std::vector<ModeRow> sampled_modes(const Scenario& sc, const LinearModel& lm, const std::string& imu);
std::vector<MarginRow> margins(const Scenario& sc, const LinearModel& lm, const std::string& imu, bool sampled);

}  // namespace wtsim::sim
