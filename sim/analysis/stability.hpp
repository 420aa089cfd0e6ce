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
#include <optional>
#include <string>
#include <vector>

#include "sim/linearize.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

struct ModeRow {
  std::string sas, model, imu;     ///< sas: off|on; model: continuous|sampled
  /// sampled only: how the chains' clock phases were taken: "given" (every sampling chain has a
  /// configured phase_s), else "mean" (the `random` chains at half their period, the mean age of
  /// a held sample) or "worst" (the fraction of their period that damps the governed modes least).
  std::string clock;
  double phase_fraction = 0;       ///< sampled, random chains: their phase over their period
  std::complex<double> s;          ///< [1/s] equivalent s-plane eigenvalue
  std::complex<double> z;          ///< z-plane eigenvalue (sampled only), over `period_s`
  double period_s = 0;
  double freq_hz = 0, damping = 1;
  std::string mode;
};

struct MarginRow {
  std::string loop, model, imu;    ///< loop: pitch|roll|yaw
  std::string clock;               ///< sampled: given | mean | worst, as for ModeRow
  double gain_margin_db = INFINITY, phase_margin_deg = INFINITY, delay_margin_ms = INFINITY;
  double crossover_hz = 0;
};

/// What the SAS reads through one channel, as a linear system.
struct ChannelDynamics {
  double hold_s = 0;      ///< [s] the sensor's update period (0: continuous)
  double latency_s = 0;   ///< [s] from its sample to the computer seeing it
  /// [s] its clock's phase after the computer's sample instants (suite.hpp ChainClock); nullopt:
  /// `random`, taken by the analyses at a stated fraction of the hold.
  std::optional<double> phase_s;
  std::vector<models::sensors::StateSpace> filters;  ///< analog low-passes in the chain
  /// An attitude channel computed by the AHRS (models/sensors/ahrs.hpp) from the gyro channels:
  /// its value is the filter's recurrence at its period (hold_s), not a sample of the plant.
  struct Ahrs {
    /// Per update, for small angles about trim: x⁻ = x + T (E (ω₀ + ω₁)/2 − b); then
    /// x ← x⁻ + k_x (y − x⁻), b ← b + k_b (y − x⁻), with ω the gyro channels as the computer reads
    /// them, E the Euler-rate map at trim, y the plant's attitude (ideal levelling: the
    /// accelerometer's tilt under the model's own accelerations is left out).
    double k_x = 0;  ///< complementary: T/(τ + T); Kalman: its steady-state attitude gain
    double k_b = 0;  ///< [1/s] Kalman: its steady-state bias gain, ≤ 0 (complementary: 0)
  };
  std::optional<Ahrs> ahrs;
};
/// Channels in the order of LinearModel::outputs: p, q, r, φ, θ, ψ, x, y, z.
std::vector<ChannelDynamics> channel_dynamics(const models::SuiteParams& s);

/// The steady-state gains (k_x, k_b) of the AHRS's Kalman filter on one axis at rest: attitude
/// and bias, F = [1 −T; 0 1], Q = diag(N² T, K² T), H = [1 0], measurement noise σ², from the
/// Riccati recursion iterated to convergence (at most 10⁶ updates).
std::pair<double, double> ahrs_kalman_gains(double T, double N, double K, double sigma, double p_x0, double p_b0);

std::string mode_name(const Eigen::VectorXcd& v_plant, const std::complex<double>& s);
bool governed(const std::string& mode);
/// A root in the right half plane (for the sampled loop, ln(z)/P: |z| > 1).
bool unstable(const ModeRow& r);
/// Rows of one block (SAS state, model, IMU, clock) kept together in the order the blocks came,
/// each block sorted by mode name, then by real part (the least damped of a name first): the order
/// `wtsim stability` prints.
void sort_by_mode(std::vector<ModeRow>& rows);

std::vector<ModeRow> continuous_modes(const Scenario& sc, const LinearModel& lm, bool sas_on);
/// The sampled loop's modes. A variant whose sampling chains all have a configured phase gives one
/// set ("given"); one with `random` chains gives two: "mean" (those chains at half their period)
/// and "worst" (their phase swept together over one period, as the same fraction of each chain's
/// period on the 0.5 ms grid of the base step, the fraction whose least-damped governed mode is
/// least damped, the first of those that tie within 1e-9). Phases on the base step's grid: a
/// configured one is rounded to it.
std::vector<ModeRow> sampled_modes(const Scenario& sc, const LinearModel& lm, const std::string& imu);
/// One block of modes (SAS state, model, IMU, clock) as a Monte Carlo sample records it: whether
/// every mode is stable (unstable()), and the least damped governed() mode, the first of equal
/// damping in the block's order: what reducing the block's rows gives, with only the modes less
/// damped than that one named (naming every mode of the mean and worst loops was a tenth of a
/// stability-only sample).
struct BlockSummary {
  std::string sas, model, imu, clock;
  std::size_t modes = 0;  ///< rows the block would have
  bool stable = true;
  std::optional<ModeRow> least;
};
/// sampled_modes() as BlockSummary: "given", or "mean" then "worst" (the same search).
std::vector<BlockSummary> sampled_summaries(const Scenario& sc, const LinearModel& lm, const std::string& imu);
/// The sampled modes of given channel dynamics (phases as given; a `random` one taken as 0).
std::vector<ModeRow> sampled_modes_of(const Scenario& sc, const LinearModel& lm, const std::string& imu,
                                      const std::vector<ChannelDynamics>& channels);
/// The sampled loop's whole monodromy matrix over its common period (every column, from the
/// identity; the neutral states pinned, as the modes take it), and the states whose columns the mode analysis propagates (the others are zero by
/// the step's order): for tests of that shortcut.
struct Monodromy {
  Eigen::MatrixXd M;
  std::vector<int> live;
  double period_s = 0;
};
Monodromy sampled_monodromy(const Scenario& sc, const LinearModel& lm, const std::vector<ChannelDynamics>& channels);
/// The sampled modes with every `random` chain's phase at `fraction` of its hold period.
std::vector<ModeRow> sampled_modes_at(const Scenario& sc, const LinearModel& lm, const std::string& imu, double fraction);
/// Loop-at-a-time margins. Sampled: a sensor hold that divides the computer's period adds the
/// age of its latest sample at each computer instant, (−φ) mod T_h (a phase-locked hold, φ = 0,
/// adds nothing); one that does not is taken at its mean age T_h/2. `random` chains give two
/// rows per loop: "mean" (age T_h/2) and "worst" (age T_h, less one base step).
std::vector<MarginRow> margins(const Scenario& sc, const LinearModel& lm, const std::string& imu, bool sampled);

}  // namespace wtsim::sim
