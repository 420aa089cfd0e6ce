// Controlled-versus-uncontrolled stability of the default configuration (sim/stability.hpp,
// sim/linearize.hpp): the SAS-off plant has a governed mode that is unstable or nearly so, the SAS
// makes every mode stable and damps the governed ones, the sampled loop loses phase margin in the
// order of the sensors' delays, the linear model is about an equilibrium and agrees with a second
// differentiation and with the nonlinear simulation, and the modes are named by their states.
#include "sim/analysis/stability.hpp"
#include "sim/metrics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <sstream>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "sim/config/load.hpp"
#include "sim/linearize.hpp"
#include "sim/simulation.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {
namespace {

using cd = std::complex<double>;
namespace sx = models::sx;
constexpr double kDeg = M_PI / 180.0;
constexpr int kN = 15;  // LinearModel states

const std::vector<double> kWinds = {30.0, 35.0, 40.0};
const std::vector<std::string> kImus = {"ideal", "fog_analog", "fog_digital", "conventional", "table1", "fog_14bit_1ms"};

const Scenario& config() {
  static const Scenario sc = load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml");
  return sc;
}

struct Point {
  TrimResult tr;
  LinearModel lm;
};

/// Trim and linear model of the default configuration at a wind speed (computed once).
const Point& point(double wind_mps) {
  static std::map<double, Point> cache;
  auto it = cache.find(wind_mps);
  if (it == cache.end()) {
    Point p;
    p.tr = trim(config(), wind_mps);
    p.lm = linearize(config(), p.tr);
    it = cache.emplace(wind_mps, std::move(p)).first;
  }
  return it->second;
}

bool oscillatory(const ModeRow& m) { return std::fabs(m.s.imag()) > 1e-6; }  // as mode_name decides

std::string describe(const ModeRow& m) {
  std::ostringstream o;
  o << "\"" << m.mode << "\" s = " << m.s.real() << " " << (m.s.imag() < 0 ? "-" : "+") << " "
    << std::fabs(m.s.imag()) << "j 1/s, f = " << m.freq_hz << " Hz, zeta = " << m.damping;
  if (!m.imu.empty()) o << " (" << m.model << ", " << m.imu << ")";
  return o.str();
}

const MarginRow& loop(const std::vector<MarginRow>& rows, const std::string& name) {
  for (const auto& r : rows)
    if (r.loop == name) return r;
  throw std::runtime_error("no loop " + name);
}

const CaseSpec& find_case(const Scenario& sc, const std::string& id) {
  for (const auto& c : sc.cases)
    if (c.id == id) return c;
  throw std::runtime_error("no case " + id);
}

struct Rows final : RowSink {
  std::vector<std::string> cols;
  std::vector<std::vector<double>> rows;
  void begin(const std::vector<std::string>& c) override { cols = c; }
  void row(const double* v, std::size_t n) override { rows.emplace_back(v, v + n); }
  std::size_t idx(const std::string& name) const {
    const auto it = std::find(cols.begin(), cols.end(), name);
    if (it == cols.end()) throw std::runtime_error("no column " + name);
    return static_cast<std::size_t>(it - cols.begin());
  }
};

// ---------------------------------------------------------------------------------------------
// 1. SAS off: the uncontrolled rig has a governed mode it cannot live with.

TEST(StabilitySasOff, EachWindHasAnUnstableOrLightlyDampedGovernedMode) {
  // docs/defaults.md "SAS design": with the SAS off the default rig's heave-pitch oscillation is at
  // ζ = 0.034, −0.003, −0.043 at 30, 35 and 40 m/s (the front cable's heave stiffness and the
  // lift slope couple heave and pitch, docs/defaults.md "Default airframe"), and the spiral diverges at
  // 40 m/s. The regression floor: some governed mode has Re s ≥ 0, or is oscillatory with
  // ζ < 0.05 (too lightly damped to fly a response test on), at every wind and in particular at
  // the response cases' own wind (config case_defaults), the one they fly with the control OFF.
  std::vector<double> winds = kWinds;
  for (const auto& c : config().cases)
    if (c.surface && std::find(winds.begin(), winds.end(), c.wind_mps) == winds.end()) winds.push_back(c.wind_mps);
  for (double V : winds) {
    const auto modes = continuous_modes(config(), point(V).lm, false);
    const ModeRow* worst = nullptr;
    for (const auto& m : modes)
      if (governed(m.mode) && (!worst || m.s.real() > worst->s.real())) worst = &m;
    ASSERT_NE(worst, nullptr) << "V=" << V << ": no governed mode at all";
    bool found = false;
    for (const auto& m : modes)
      found = found || (governed(m.mode) && (m.s.real() >= 0 || (oscillatory(m) && m.damping < 0.05)));
    EXPECT_TRUE(found) << "V=" << V << " m/s, SAS off: every governed mode is stable with zeta >= 0.05; "
                       << "least stable " << describe(*worst);
  }
}

// ---------------------------------------------------------------------------------------------
// 2. SAS on: every mode stable, the governed ones damped, continuous and sampled.

/// [Hz] The cable surge frequency from the rig alone: fore-and-aft motion is transverse to both
/// cables (the front one along y, the rear one along z), each of which resists it with its
/// pre-tension over its segments, k = Σ T0 (1/l1 + 1/l2), l the segment lengths from the
/// attachment at the nominal (level, centred) position; against the model's mass. The
/// aerodynamic drag and the cable dampers add damping, not stiffness.
double surge_hz() {
  const auto& P = config().plant;
  double k = 0;
  for (const auto& c : P.cables)
    k += c.pretension_N * (1 / (c.anchor1_T - c.attach_B).norm() + 1 / (c.anchor2_T - c.attach_B).norm());
  return std::sqrt(k / P.airframe.mass_kg) / (2 * M_PI);
}

/// The checks of one mode list: Re s < 0 for all; ζ ≥ 0.2 for the governed oscillatory modes;
/// the ungoverned ones are the cable modes; a cable surge near surge_hz() is among them.
void expect_sas_on_modes(const std::vector<ModeRow>& modes, const std::string& what) {
  // The floor: docs/defaults.md "SAS design" states ζ ≥ 0.28 at 35 m/s with an ideal IMU; 0.2 is the
  // enforced floor for every wind and variant. Re s < 0 strictly: the mode nearest the axis is
  // the cable surge at about −0.055 1/s, many orders above the eigen-solver's error.
  // The design floor holds for the loop as expected to fly (phases as given, or `random` ones at
  // their mean); the worst phase over one period is held to 0.15: free-running, fog_digital's
  // roll mode at 40 m/s falls to 0.18 at its worst phase (docs/defaults.md "SAS design").
  ASSERT_FALSE(modes.empty()) << what;
  const double f_surge = surge_hz();
  bool surge = false;
  for (const auto& m : modes) {
    EXPECT_LT(m.s.real(), 0.0) << what << ": unstable " << describe(m);
    if (governed(m.mode)) {
      if (oscillatory(m)) {
        const double floor = m.clock == "worst" ? 0.15 : 0.2;
        EXPECT_GE(m.damping, floor) << what << ": governed mode below the floor: " << describe(m) << " clock " << m.clock;
      }
    } else {
      EXPECT_TRUE(m.mode.find("surge") != std::string::npos || m.mode.find("cable") != std::string::npos)
          << what << ": ungoverned mode not named as a cable mode: " << describe(m);
      // surge_hz(): 1.141 Hz for the default rig; the linear model's 1.143-1.146 Hz adds the
      // pitch the rear cable couples in. 0.05 Hz is wider than that and than the 0.003 Hz it
      // moves from 30 to 40 m/s and from variant to variant.
      if (m.mode.find("surge") != std::string::npos && oscillatory(m) && std::fabs(m.freq_hz - f_surge) < 0.05)
        surge = true;
    }
  }
  EXPECT_TRUE(surge) << what << ": no cable surge mode within 0.05 Hz of " << f_surge << " Hz";
}

TEST(StabilitySasOn, ContinuousModesStableAndGovernedDamped) {
  for (double V : kWinds)
    expect_sas_on_modes(continuous_modes(config(), point(V).lm, true),
                        "V=" + std::to_string(V) + " continuous (ideal IMU)");
}

TEST(StabilitySasOn, TheSettledWindowStartsThreeTimeConstantsAfterReengagement) {
  // The settled window (sim/metrics.hpp) starts kSettleAfterOn_s after the SAS comes ON, meant to
  // be at least three time constants of every governed oscillation in its band (e^-3 = 5 % of
  // the re-engagement transient left): each oscillatory governed mode decays at Re s <= -3/3 s.
  for (double V : kWinds)
    for (const auto& m : continuous_modes(config(), point(V).lm, true))
      if (governed(m.mode) && oscillatory(m)) {
        EXPECT_LE(m.s.real(), -3.0 / kSettleAfterOn_s) << "V=" << V << ": " << describe(m);
      }
}

TEST(StabilitySasOn, SampledModesStableAndGovernedDampedForEachImu) {
  // Every variant, fog_digital too: its 26 ms of effective delay (10 ms hold, 10 ms latency, the
  // 8.3 ms frame) is why the roll gains are as low as they are (docs/defaults.md "SAS design").
  for (double V : kWinds)
    for (const auto& imu : kImus) {
      expect_sas_on_modes(sampled_modes(config(), point(V).lm, imu), "V=" + std::to_string(V) + " sampled " + imu);
    }
}

/// A channel's low-frequency delay: latency, half the hold, and each filter's group delay at DC.
/// H(s) = C (sI − A)⁻¹ B ≈ H(0) (1 − τ s) gives τ = −H'(0)/H(0) = −(C A⁻² B)/(C A⁻¹ B);
/// for a 2nd-order Butterworth at ω_c that is √2/ω_c.
double equivalent_delay_s(const ChannelDynamics& c) {
  double t = c.latency_s + c.hold_s / 2;
  for (const auto& f : c.filters) {
    const Eigen::MatrixXd Ai = f.A.inverse();
    t += -(f.C * Ai * Ai * f.B)(0) / (f.C * Ai * f.B)(0);
  }
  return t;
}

TEST(Channels, DelaysFromTheSensorChains) {
  // config/sensors.yaml: fog_analog output 5 ms update, 5 ms latency; fog_digital 10 ms update,
  // 10 ms latency, 8 bytes × 10 bits at 9600 baud = 8.333 ms on the line; conventional a 2nd-
  // order 60 Hz Butterworth, whose DC group delay is √2/ω_c = √2/(2π·60) = 3.751 ms, no hold;
  // fog_14bit_1ms 1 ms and 1 ms; the rig's VG analog (no hold in its output stage), position 20 ms.
  const auto& imus = config().imus;
  const auto q = [&](const std::string& n) { return channel_dynamics(imus.at(n))[1]; };
  EXPECT_NEAR(q("fog_analog").hold_s, 0.005, 1e-12);
  EXPECT_NEAR(q("fog_analog").latency_s, 0.005, 1e-12);
  EXPECT_NEAR(q("fog_digital").hold_s, 0.010, 1e-12);
  EXPECT_NEAR(q("fog_digital").latency_s, 0.010 + 8 * 10 / 9600.0, 1e-12);
  EXPECT_EQ(q("conventional").hold_s, 0.0);
  ASSERT_EQ(q("conventional").filters.size(), 1u);
  // plus half of the 2.5 ms line step (the simulated filter advances on its input held over a step)
  EXPECT_NEAR(equivalent_delay_s(q("conventional")), std::sqrt(2.0) / (2 * M_PI * 60) + 0.00125, 1e-9);
  EXPECT_NEAR(q("fog_14bit_1ms").hold_s, 0.001, 1e-12);
  EXPECT_NEAR(q("fog_14bit_1ms").latency_s, 0.001, 1e-12);
  EXPECT_EQ(equivalent_delay_s(q("ideal")), 0.0);
  const auto fa = channel_dynamics(imus.at("fog_analog"));
  ASSERT_EQ(fa.size(), 9u);
  EXPECT_NEAR(fa[6].hold_s, 0.02, 1e-12) << "position channel x";
}

TEST(Margins, SampledPhaseMarginOrderingAt35) {
  // The three variants differ only in the gyro chain (the VG, heading and position chains are
  // the rig's); equivalent gyro delays 7.5 ms (fog_analog), 3.75 ms (conventional), 1.5 ms
  // (fog_14bit_1ms). Less delay, less lag at crossover: PM(fog_analog) < PM(conventional) and
  // PM(fog_14bit_1ms) > PM(fog_analog). The rate path dominates the loop at crossover, so the
  // difference is 360° · f_c · Δτ to first order; asserted within 25 % of that prediction
  // (observed within 2 %), which also bounds each ordering away from a tie.
  const LinearModel& lm = point(35).lm;
  const Scenario& sc = config();
  auto tau = [&](const std::string& n) { return equivalent_delay_s(channel_dynamics(sc.imus.at(n))[1]); };
  std::map<std::string, std::vector<MarginRow>> m;
  for (const char* n : {"fog_analog", "conventional", "fog_14bit_1ms"}) m[n] = margins(sc, lm, n, true);
  for (const char* l : {"pitch", "yaw"}) {
    const MarginRow &a = loop(m["fog_analog"], l), &c = loop(m["conventional"], l), &f = loop(m["fog_14bit_1ms"], l);
    EXPECT_LT(a.phase_margin_deg, c.phase_margin_deg) << l << ": fog_analog " << a.phase_margin_deg
                                                      << " deg vs conventional " << c.phase_margin_deg;
    EXPECT_GT(f.phase_margin_deg, a.phase_margin_deg) << l << ": fog_14bit_1ms " << f.phase_margin_deg
                                                      << " deg vs fog_analog " << a.phase_margin_deg;
    const double pred_ca = 360 * a.crossover_hz * (tau("fog_analog") - tau("conventional"));
    const double pred_fa = 360 * a.crossover_hz * (tau("fog_analog") - tau("fog_14bit_1ms"));
    EXPECT_NEAR(c.phase_margin_deg - a.phase_margin_deg, pred_ca, 0.25 * pred_ca) << l;
    EXPECT_NEAR(f.phase_margin_deg - a.phase_margin_deg, pred_fa, 0.25 * pred_fa) << l;
  }
}

TEST(Margins, SampledPhaseMarginBelowContinuousForEachImu) {
  // The sampled loop adds delay (computer hold, sensor holds and latencies) and low-passes to
  // each measured channel; a delay only removes phase, so every loop's sampled phase margin is
  // below its continuous one. Strictly below: the computer's 5 ms hold alone costs
  // 360° · f_c · 2.5 ms ≈ 0.9° in pitch (f_c ≈ 1 Hz), far above the margin's grid error.
  for (double V : kWinds) {
    const auto cont = margins(config(), point(V).lm, "ideal", false);
    for (const auto& imu : kImus) {
      const auto samp = margins(config(), point(V).lm, imu, true);
      for (const char* l : {"pitch", "roll", "yaw"}) {
        const double pc = loop(cont, l).phase_margin_deg, ps = loop(samp, l).phase_margin_deg;
        ASSERT_TRUE(std::isfinite(pc)) << "V=" << V << " " << l << ": no continuous crossover";
        EXPECT_LT(ps, pc) << "V=" << V << " " << imu << " " << l << ": sampled PM " << ps
                          << " deg, continuous " << pc << " deg";
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 4. and 5. The linearisation.

/// The minimal-state derivative (sim/linearize.hpp layout) of the full plant state x: ṗ, v̇,
/// d(δθ)/dt = ω (the trim is at rest), ω̇, δ̇.
Eigen::VectorXd minimal_rate(const Scenario& sc, const TrimResult& tr, const models::PlantState& x,
                             const Eigen::Vector3d& cmd) {
  models::PlantInputs in;
  in.wind_mps = tr.wind_mps;
  in.surface_cmd = cmd;
  double xd[sx::kSize];
  models::plant_derivatives(sc.plant, 0.0, x.data(), in, xd);
  Eigen::VectorXd f(kN);
  for (int i = 0; i < 3; ++i) {
    f(i) = xd[sx::p + i];
    f(3 + i) = xd[sx::v + i];
    f(6 + i) = x(sx::w + i);
    f(9 + i) = xd[sx::w + i];
    f(12 + i) = xd[sx::d + i];
  }
  return f;
}

// ---- Free-running sensor clocks (issue 15) ----

// A hold at the computer's period T sampled φ after each computer instant is, at the computer's
// samples, the channel read (T − φ) late: the computer at nT sees y((n−1)T + φ). So the sampled
// loop with the gyro's and vertical gyro's holds at phase φ must equal the same loop with those
// holds removed and T − φ added to their latency (continuous signals, delayed, sampled by the
// computer): two routes through the model, eigenvalues equal to round-off.
TEST(ClockPhase, APhasedHoldIsTheChannelDelayedByItsAge) {
  const double T = config().computer.period_s, phi = 0.0015;
  std::vector<ChannelDynamics> held = channel_dynamics(config().imus.at("fog_analog"));
  std::vector<ChannelDynamics> delayed = held;
  for (int i = 0; i < 3; ++i) {  // p, q, r: the FOG gyros' 5 ms output hold
    ASSERT_DOUBLE_EQ(held[i].hold_s, T) << i;
    held[i].phase_s = phi;
    delayed[i].hold_s = 0;
    delayed[i].latency_s += T - phi;
  }
  for (int i = 3; i < 9; ++i) held[i].phase_s = delayed[i].phase_s = 0.0;  // φ, θ, ψ, x, y, z as they are
  const auto a = sampled_modes_of(config(), point(35).lm, "fog_analog", held);
  const auto b = sampled_modes_of(config(), point(35).lm, "fog_analog", delayed);
  auto governed_eigs = [](const std::vector<ModeRow>& rows) {
    std::vector<cd> e;
    for (const auto& r : rows)
      if (std::abs(r.z) > 1e-6 && r.mode != "controller/sensor state") e.push_back(r.z);
    std::sort(e.begin(), e.end(), [](cd x, cd y) { return x.real() < y.real() || (x.real() == y.real() && x.imag() < y.imag()); });
    return e;
  };
  const auto ea = governed_eigs(a), eb = governed_eigs(b);
  ASSERT_EQ(ea.size(), eb.size());
  for (std::size_t i = 0; i < ea.size(); ++i) EXPECT_NEAR(std::abs(ea[i] - eb[i]), 0.0, 1e-9) << i;
}

// The margins see a phase as the hold's extra delay: its age at the computer's instant, T − φ
// (phase-locked, φ = 0: none). A delay τ on the loop's channels lowers the phase margin by
// ω_c τ (180/π) degrees at an unchanged crossover; the pitch and roll loops also carry channels
// the phase does not delay (z, y), so within 15 %.
TEST(ClockPhase, PhaseMarginFallsByTheHoldsAgeTimesCrossover) {
  auto with_phase = [](double phi) {
    std::vector<std::string> set;
    for (const char* c : {"gyro", "accel", "vertical_gyro", "position", "heading"})
      set.push_back(std::string("imus.fog_analog.") + c + ".clock.phase_s=" + (std::string(c) == "gyro" || std::string(c) == "vertical_gyro" ? std::to_string(phi) : "0"));
    const Scenario sc = load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml", set);
    return margins(sc, linearize(sc, trim(sc, 35)), "fog_analog", true);
  };
  const auto locked = with_phase(0.0);
  ASSERT_EQ(locked.front().clock, "given");
  const double T = config().computer.period_s;
  for (double phi : {0.0025, 0.001}) {
    const auto m = with_phase(phi);
    for (std::size_t j = 0; j < 2; ++j) {  // pitch, roll
      const double expect = 2 * M_PI * locked[j].crossover_hz * (T - phi) * 180 / M_PI;
      EXPECT_NEAR(locked[j].phase_margin_deg - m[j].phase_margin_deg, expect, 0.15 * expect) << m[j].loop << " φ=" << phi;
    }
  }
}

// With `random` clocks (the default) the analysis states both: the mean (each hold at its mean
// age T_h/2) and the worst case over one period, and the worst is no better than the mean.
TEST(ClockPhase, RandomClocksGiveAMeanAndAWorstCase) {
  const auto rows = margins(config(), point(35).lm, "fog_analog", true);
  ASSERT_EQ(rows.size(), 6u);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(rows[j].clock, "mean");
    EXPECT_EQ(rows[j + 3].clock, "worst");
    EXPECT_LE(rows[j + 3].phase_margin_deg, rows[j].phase_margin_deg + 1e-9) << rows[j].loop;
  }
  const auto modes = sampled_modes(config(), point(35).lm, "fog_analog");
  std::size_t mean = 0, worst = 0;
  for (const auto& r : modes) { mean += r.clock == "mean"; worst += r.clock == "worst"; }
  EXPECT_GT(mean, 0u);
  EXPECT_GT(worst, 0u);
}

// The mode analysis propagates only the columns of the monodromy matrix that the step's order can
// make non-zero (a register shifted out unread, the command the computer overwrites at step 0
// are left out) and drops further zero columns before the eigenvalue problem. A second route: the
// whole matrix from the identity, its left-out columns exactly zero, and its eigenvalues from a
// plain dense eigensolver, each of the analysis's z among them to 1e-9, for every IMU and four
// clock phases, at two winds.
TEST(SampledLoop, LeftOutColumnsAreZeroAndTheModesAreTheWholeMatrixs) {
  for (double V : {30.0, 40.0})
    for (const auto& imu : kImus)
      for (double u : {0.0, 0.3, 0.5, 0.8}) {
        std::vector<ChannelDynamics> ch = channel_dynamics(config().imus.at(imu));
        for (auto& c : ch)
          if (c.hold_s > 0) c.phase_s = std::round(u * c.hold_s / 0.0005) * 0.0005;
        const std::string at = imu + " V=" + std::to_string(V) + " u=" + std::to_string(u);
        const Monodromy m = sampled_monodromy(config(), point(V).lm, ch);
        std::vector<char> live(m.M.cols(), 0);
        for (int j : m.live) live[j] = 1;
        for (Eigen::Index j = 0; j < m.M.cols(); ++j) {
          if (!live[j]) {
            EXPECT_EQ(m.M.col(j).cwiseAbs().maxCoeff(), 0.0) << at << " column " << j;
          }
        }
        const Eigen::VectorXcd whole = Eigen::EigenSolver<Eigen::MatrixXd>(m.M, false).eigenvalues();
        const auto rows = sampled_modes_of(config(), point(V).lm, imu, ch);
        ASSERT_FALSE(rows.empty()) << at;
        for (const auto& r : rows) {
          double nearest = INFINITY;
          for (Eigen::Index k = 0; k < whole.size(); ++k) nearest = std::min(nearest, std::abs(whole(k) - r.z));
          // The dense route puts its zeros as a defective cluster that rounding spreads (a
          // Jordan block of k zeros to ~(1e-16)^(1/k)) and moves the small eigenvalues near it:
          // those (|z| < 0.05, s < −150 1/s over the 20 ms period) to 1e-6.
          EXPECT_LT(nearest, std::abs(r.z) < 0.05 ? 1e-6 : 1e-9 * std::abs(r.z)) << at << " z=" << r.z;
        }
      }
}

// The phase search takes each phase's least damping from its eigenvalues and names only the modes
// it needs; a second route: every phase's whole rows (sampled_modes_at), their least-damped
// governed mode by the rows' own names. `worst` is the least damped of the ten, to 1e-9, and is
// the phase it names.
TEST(ClockPhase, TheWorstPhaseIsTheLeastDampedOfTheTenByTheirWholeRows) {
  auto least = [](const std::vector<ModeRow>& rows, const char* clock) {
    double z = INFINITY;
    for (const auto& r : rows)
      if ((clock == nullptr || r.clock == clock) && governed(r.mode) && r.mode != "controller/sensor state")
        z = std::min(z, r.s.real() > 0 && r.s.imag() == 0 ? -1.0 : r.damping);
    return z;
  };
  for (double V : {30.0, 40.0})
    for (const auto& imu : kImus) {
      const auto modes = sampled_modes(config(), point(V).lm, imu);
      if (modes.front().clock == "given") continue;
      const double worst = least(modes, "worst");
      double fraction = -1;
      for (const auto& r : modes)
        if (r.clock == "worst") fraction = r.phase_fraction;
      double lowest = INFINITY;
      for (int j = 0; j < 10; ++j) lowest = std::min(lowest, least(sampled_modes_at(config(), point(V).lm, imu, j / 10.0), nullptr));
      EXPECT_NEAR(worst, lowest, 1e-9) << imu << " V=" << V;
      EXPECT_NEAR(least(sampled_modes_at(config(), point(V).lm, imu, fraction), nullptr), worst, 1e-12) << imu << " V=" << V;
    }
}

TEST(ClockPhase, TheSummariesAreTheRowsReduced) {
  // sampled_summaries() names only the modes less damped than the least damped governed one; it
  // must give what reducing sampled_modes()'s rows gives, to the bit: every block, its stability,
  // and the first row of least damping among the governed ones.
  for (double V : {30.0, 40.0})
    for (const auto& imu : kImus) {
      const auto rows = sampled_modes(config(), point(V).lm, imu);
      const auto blocks = sampled_summaries(config(), point(V).lm, imu);
      std::vector<std::string> clocks;
      for (const auto& r : rows)
        if (std::find(clocks.begin(), clocks.end(), r.clock) == clocks.end()) clocks.push_back(r.clock);
      ASSERT_EQ(blocks.size(), clocks.size()) << imu << " V=" << V;
      for (std::size_t k = 0; k < blocks.size(); ++k) {
        const BlockSummary& b = blocks[k];
        EXPECT_EQ(b.clock, clocks[k]) << imu;
        EXPECT_EQ(b.sas, "on");
        EXPECT_EQ(b.model, "sampled");
        EXPECT_EQ(b.imu, imu);
        std::size_t n = 0;
        bool stable = true;
        const ModeRow* least = nullptr;
        for (const auto& r : rows) {
          if (r.clock != b.clock) continue;
          ++n;
          stable = stable && !unstable(r);
          if (governed(r.mode) && (!least || r.damping < least->damping)) least = &r;
        }
        EXPECT_EQ(b.modes, n) << imu << " " << b.clock;
        EXPECT_EQ(b.stable, stable) << imu << " " << b.clock;
        ASSERT_EQ(b.least.has_value(), least != nullptr) << imu << " " << b.clock;
        if (!least) continue;
        EXPECT_EQ(b.least->mode, least->mode) << imu << " " << b.clock;
        EXPECT_EQ(b.least->damping, least->damping) << imu << " " << b.clock;
        EXPECT_EQ(b.least->freq_hz, least->freq_hz) << imu << " " << b.clock;
        EXPECT_EQ(b.least->phase_fraction, least->phase_fraction) << imu << " " << b.clock;
      }
    }
}

TEST(Linearize, IsAboutAnEquilibrium) {
  // The trim's own residual, and a second evaluation of the plant at the state linearize()
  // differentiates about: every derivative vanishes (Newton tolerance 1e-10 on these terms).
  // The two step sizes' Jacobians differ by O(h²) f''' ≈ 1e-6 · (a few) of the largest entry.
  for (double V : kWinds) {
    const Point& p = point(V);
    EXPECT_LT(p.tr.residual_max, 1e-8) << "V=" << V;
    double xd[sx::kSize];
    models::PlantInputs in;
    in.wind_mps = V;
    in.surface_cmd = p.tr.surfaces;
    models::plant_derivatives(config().plant, 0.0, p.tr.x.data(), in, xd);
    double worst = 0;
    for (double d : xd) worst = std::max(worst, std::fabs(d));
    EXPECT_LT(worst, 1e-8) << "V=" << V << ": max |xdot| at the linearisation point";
    EXPECT_LT(p.lm.max_step_disagreement, 1e-5) << "V=" << V;
    EXPECT_EQ(p.lm.A.rows(), kN);
    EXPECT_EQ(p.lm.B.cols(), 3);
  }
}

TEST(Linearize, ColumnsMatchOneSidedDifferences) {
  // A second method: forward differences of models::plant_derivatives with a step of 1e-6 (m,
  // rad), against linearize()'s central differences at 1e-3. Forward truncation error ≈ h f''/2
  // ≈ 1e-6 relative, rounding ≈ ε |f|/h ≈ 1e-8 absolute: both far inside the 1e-4 tolerance,
  // relative to the column's largest entry (entries of one column carry different units, so each
  // is compared on the scale of the column it belongs to).
  const Scenario& sc = config();
  const Point& p = point(35);
  const double h = 1e-6;
  const Eigen::VectorXd f0 = minimal_rate(sc, p.tr, p.tr.x, p.tr.surfaces);
  auto compare = [&](const Eigen::VectorXd& fd, const Eigen::VectorXd& lin, const std::string& what) {
    const double scale = fd.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0) << what;
    for (int i = 0; i < kN; ++i)
      EXPECT_NEAR(lin(i), fd(i), 1e-4 * scale) << what << " row " << p.lm.states[i];
  };
  {  // ∂/∂z: the CM displaced down by h, the heave stiffness of the cables and gravity
    models::PlantState x = p.tr.x;
    x(sx::p + 2) += h;
    compare((minimal_rate(sc, p.tr, x, p.tr.surfaces) - f0) / h, p.lm.A.col(2), "column z");
  }
  {  // ∂/∂δθ_B about body y: q = q0 ⊗ (cos h/2, 0, sin h/2, 0), the body-axis perturbation
    models::PlantState x = p.tr.x;
    const double w0 = x(sx::q);
    const Eigen::Vector3d v0(x(sx::q + 1), x(sx::q + 2), x(sx::q + 3)), v1(0, std::sin(h / 2), 0);
    const double w1 = std::cos(h / 2);
    const double w = w0 * w1 - v0.dot(v1);
    const Eigen::Vector3d v = w0 * v1 + w1 * v0 + v0.cross(v1);
    x(sx::q) = w;
    for (int i = 0; i < 3; ++i) x(sx::q + 1 + i) = v(i);
    compare((minimal_rate(sc, p.tr, x, p.tr.surfaces) - f0) / h, p.lm.A.col(7), "column dtheta_B");
  }
  {  // ∂/∂δe (the deflection state): elevator lift and pitching moment, the servo's −1/τ
    models::PlantState x = p.tr.x;
    x(sx::d) += h;
    const Eigen::VectorXd fd = (minimal_rate(sc, p.tr, x, p.tr.surfaces) - f0) / h;
    compare(fd, p.lm.A.col(12), "column de");
    EXPECT_NE(fd(10), 0.0) << "the elevator deflection moves q-dot";
    const double tau = sc.plant.actuators[0].time_constant_s;
    EXPECT_NEAR(p.lm.A(12, 12), -1 / tau, 1e-6 / tau) << "servo lag: d(de)/dt = (cmd - de)/tau";
  }
  {  // ∂/∂δe_cmd (B): the command reaches only its servo, δ̇e = (δe_cmd − δe)/τ, so B's column
     // is 1/τ in the δe row and zero elsewhere (ω̇ responds through the deflection, A's column).
    const Eigen::Vector3d cmd = p.tr.surfaces + Eigen::Vector3d(h, 0, 0);
    const Eigen::VectorXd fd = (minimal_rate(sc, p.tr, p.tr.x, cmd) - f0) / h;
    compare(fd, p.lm.B.col(0), "B column de_cmd");
    const double tau = sc.plant.actuators[0].time_constant_s;
    EXPECT_NEAR(p.lm.B(12, 0), 1 / tau, 1e-6 / tau);
    for (int i = 9; i < 12; ++i) EXPECT_NEAR(p.lm.B(i, 0), 0.0, 1e-9) << "row " << p.lm.states[i];
  }
}

// ---------------------------------------------------------------------------------------------
// 6. Linear and nonlinear agree on the least damped governed mode.

struct FittedPole {
  cd s;          ///< [1/s]
  double amplitude;
};

/// Least-squares fit of a sum of m damped exponentials to samples y_k = y(t0 + k dt) (Prony's
/// method): the linear prediction y_{k+m} = Σ a_j y_{k+m−1−j} by least squares, its
/// characteristic roots z_i, s_i = ln z_i / dt; then the amplitudes by least squares on the
/// Vandermonde basis. `rel_residual` is ‖fit − y‖ / ‖y‖.
std::vector<FittedPole> prony(const std::vector<double>& y, double dt, int m, double& rel_residual) {
  const int n = static_cast<int>(y.size());
  Eigen::MatrixXd H(n - m, m);
  Eigen::VectorXd rhs(n - m);
  for (int i = 0; i < n - m; ++i) {
    for (int j = 0; j < m; ++j) H(i, j) = y[i + m - 1 - j];
    rhs(i) = y[i + m];
  }
  const Eigen::VectorXd a = H.colPivHouseholderQr().solve(rhs);
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(m, m);
  comp.row(0) = a.transpose();
  for (int i = 1; i < m; ++i) comp(i, i - 1) = 1;
  const Eigen::VectorXcd z = comp.eigenvalues();
  Eigen::MatrixXcd V(n, m);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < m; ++k) V(i, k) = std::pow(z(k), i);
  const Eigen::VectorXcd Y = Eigen::Map<const Eigen::VectorXd>(y.data(), n).cast<cd>();
  const Eigen::VectorXcd c = V.colPivHouseholderQr().solve(Y);
  rel_residual = (V * c - Y).norm() / Y.norm();
  std::vector<FittedPole> out;
  for (int k = 0; k < m; ++k) out.push_back({std::log(z(k)) / dt, std::abs(c(k))});
  return out;
}

/// The fitted pole nearest `s` in the upper half plane.
FittedPole nearest(const std::vector<FittedPole>& poles, cd s) {
  FittedPole best{cd(NAN, NAN), 0};
  for (const auto& p : poles) {
    const cd q(p.s.real(), std::fabs(p.s.imag()));
    if (!(std::abs(q - s) >= std::abs(best.s - s))) best = {q, p.amplitude};
  }
  return best;
}

TEST(LinearVsNonlinear, LeastDampedGovernedModeFromASimulatedDoublet) {
  Scenario sc = config();
  sc.tunnel.turbulence.intensity = 0;
  // The linear model leaves the PWM command quantisation out (sim/stability.hpp); at 10 bits it
  // steps 0.04 deg, a fifth of the 0.2 deg doublet, and its limit cycle puts about 3e-3 deg/s on
  // q, as large as the mode's free response a second after the input. Switched off here, so that
  // both sides model the same loop; nothing else differs from the default.
  sc.computer.command_bits = 0;
  const double V = 35;
  const Point& p = point(V);
  const auto modes = continuous_modes(sc, p.lm, true);
  const ModeRow* target = nullptr;
  for (const auto& m : modes)
    if (governed(m.mode) && oscillatory(m) && (!target || m.damping < target->damping)) target = &m;
  ASSERT_NE(target, nullptr);
  const bool yaw = target->mode.find("yaw") != std::string::npos || target->mode.find("dutch") != std::string::npos;
  const std::string column = yaw ? "r_deg_s" : "q_deg_s";

  CaseSpec cs = find_case(sc, "19-01");
  ASSERT_EQ(cs.wind_mps, V);
  cs.sas_off_s.reset();  // SAS on throughout
  cs.sas_on_s.reset();
  cs.surface = yaw ? models::kRudder : models::kElevator;
  const double amplitude_rad = 0.2 * kDeg, pulse_width_s = 0.1;
  Tick w = 0;
  ASSERT_TRUE(sc.clock.to_ticks(pulse_width_s, w));
  cs.signal = std::make_shared<controllers::PulseTrain>(controllers::doublet_runs(), amplitude_rad, w, pulse_width_s);
  cs.duration_s = 12;
  Rows rows;
  const RunResult res = simulate(sc, cs, sc.imus.at("ideal"), 1, &rows);
  ASSERT_EQ(res.status, RunStatus::ok) << res.message;

  // The free response starts when the doublet ends (input_start + 2 w = 1.1 s); the fit starts
  // 0.4 s later, when the servo lags (−44 1/s closed loop) have decayed by e^−17. Samples every
  // 50 ms (20 Hz, far above the 0.85 Hz of the fastest mode left) to 12 s.
  const double t_end_input = cs.input_start_s + 2 * pulse_width_s, t0 = t_end_input + 0.4, dt = 0.05;
  const std::size_t it = rows.idx("t_s"), iy = rows.idx(column);
  std::vector<double> y_nl;
  for (const auto& r : rows.rows) {
    const double k = (r[it] - t0) / dt;
    if (k > -1e-6 && std::fabs(k - std::round(k)) < 1e-6) y_nl.push_back(r[iy]);
  }
  ASSERT_GE(y_nl.size(), 200u) << "log rows at 50 ms steps from " << t0 << " s";

  // Several modes overlap in q: after the input the elevator leaves the heave-pitch pair
  // (ζ ≈ 0.85), a real heave-pitch mode at −0.9 1/s (as fast as the target's decay, 1.06 1/s)
  // and the lightly damped cable surge (0.85 Hz), which outlasts the target from about 5 s on.
  // No band-pass separates a real mode of the same decay rate, and peaks and zero crossings
  // would be biased by all three; so all are fitted at once, by least squares on a sum of damped
  // exponentials. Order 8: the 7 poles that carry the linear model's q response after the input
  // (three pairs and the real mode) and one spare (on the linear response it finds the servo
  // lag's e^−17 remnant; on the nonlinear one what the sampled, nonlinear loop adds).
  constexpr int kOrder = 8;
  // The method first on the linear model's own response to the same doublet (exact
  // discretisation of the continuous closed loop at the log step): a sum of exponentials, so the
  // fit must return the eigenvalue itself.
  std::vector<double> y_lin;
  {
    const Eigen::MatrixXd Acl = closed_loop_sas(sc, p.lm);
    const int n = static_cast<int>(Acl.rows());
    const int j = yaw ? 2 : 0, out = yaw ? 2 : 1;
    const double h = 0.005;  // the log step; the doublet's edges fall on it
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n + 1, n + 1);
    E.topLeftCorner(n, n) = Acl * h;
    E.block(0, n, kN, 1) = p.lm.B.col(j) * h;
    const Eigen::MatrixXd Ed = E.exp();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    const long steps = std::lround(cs.duration_s / h);
    for (long k = 0; k <= steps; ++k) {
      const double t = k * h;
      const double kk = (t - t0) / dt;
      if (kk > -1e-6 && std::fabs(kk - std::round(kk)) < 1e-6) y_lin.push_back((p.lm.C.row(out) * x.head(kN))(0) / kDeg);
      const double u = t + 1e-9 < cs.input_start_s ? 0
                       : t + 1e-9 < cs.input_start_s + pulse_width_s ? amplitude_rad
                       : t + 1e-9 < t_end_input ? -amplitude_rad : 0;
      x = Ed.topLeftCorner(n, n) * x + Ed.topRightCorner(n, 1) * u;
    }
  }
  double res_lin = 0, res_nl = 0;
  const FittedPole lin = nearest(prony(y_lin, dt, kOrder, res_lin), target->s);
  EXPECT_LT(res_lin, 1e-6) << "the linear response is a sum of exponentials";
  EXPECT_NEAR(lin.s.real(), target->s.real(), 1e-3 * std::abs(target->s)) << "fit of the linear response";
  EXPECT_NEAR(lin.s.imag(), target->s.imag(), 1e-3 * std::abs(target->s)) << "fit of the linear response";

  const auto poles = prony(y_nl, dt, kOrder, res_nl);
  const FittedPole nl = nearest(poles, target->s);
  double biggest = 0;
  for (const auto& q : poles) biggest = std::max(biggest, q.amplitude);
  // The fit explains the nonlinear record (observed residual 7e-4), and the pole it matches is
  // one of the response's main components, not a spare root.
  EXPECT_LT(res_nl, 1e-2) << "sum of " << kOrder << " exponentials does not explain " << column;
  EXPECT_GT(nl.amplitude, 0.1 * biggest) << "matched pole s = " << nl.s << " carries little of the response";
  const double f_nl = nl.s.imag() / (2 * M_PI), z_nl = -nl.s.real() / std::abs(nl.s);
  EXPECT_NEAR(f_nl, target->freq_hz, 0.10 * target->freq_hz)
      << "frequency: nonlinear " << f_nl << " Hz, linear " << describe(*target);
  EXPECT_NEAR(z_nl, target->damping, 0.10 * target->damping)
      << "damping: nonlinear " << z_nl << ", linear " << describe(*target);
}

// ---------------------------------------------------------------------------------------------
// 7. Mode naming.

TEST(ModeName, NamedByTheStatesTheEigenvectorMoves) {
  // mode_name sums each group's scaled participation and names the largest: an eigenvector that
  // lives in one group is named by it. A mode e^{st} has velocity s times position.
  const auto vec = [](std::initializer_list<std::pair<int, cd>> entries) {
    Eigen::VectorXcd v = Eigen::VectorXcd::Zero(kN);
    for (const auto& [i, a] : entries) v(i) = a;
    return v;
  };
  {
    const cd s(-0.07, 5.3);  // x, vx
    const std::string n = mode_name(vec({{0, 1.0}, {3, s}}), s);
    EXPECT_NE(n.find("surge"), std::string::npos) << n;
    EXPECT_FALSE(governed(n)) << n;
  }
  {
    const cd s(-1.5, 3.4);  // dpsi_B, r
    const std::string n = mode_name(vec({{8, 1.0}, {11, s}}), s);
    EXPECT_TRUE(n.find("dutch") != std::string::npos || n.find("yaw") != std::string::npos) << n;
    EXPECT_TRUE(governed(n)) << n;
  }
  {
    const cd s(-50, 0);  // de, da, dr
    const std::string n = mode_name(vec({{12, 1.0}, {13, 0.5}, {14, 0.2}}), s);
    EXPECT_NE(n.find("servo"), std::string::npos) << n;
  }
  {
    const cd s(-20, 30);  // surfaces only, oscillatory
    const std::string n = mode_name(vec({{12, cd(0.3, 0.1)}, {14, 1.0}}), s);
    EXPECT_NE(n.find("servo"), std::string::npos) << n;
  }
  EXPECT_FALSE(governed("cable sway"));
  EXPECT_TRUE(governed("heave (plunge)"));
}

TEST(ModeName, ARollOscillationIsTheDutchRollOnlyWithItsYaw) {
  // States 6 (dphi), 8 (dpsi) and 9 (p), 11 (r); shares are squared amplitudes over the same
  // 0.05 rad scale, so a yaw amplitude of 0.3 of the roll's is a share of 0.09 (≥ 0.025: the Dutch
  // roll) and one of 0.1 a share of 0.01 (< 0.025: the roll and spiral roots merged into a pair).
  const cd s(-1.118, 0.748);
  const auto mode = [&](double yaw) {
    Eigen::VectorXcd v = Eigen::VectorXcd::Zero(kN);
    v(6) = 1.0;
    v(9) = s;
    v(8) = yaw;
    v(11) = s * yaw;
    return mode_name(v, s);
  };
  EXPECT_EQ(mode(0.3), "dutch roll (roll)");
  EXPECT_EQ(mode(0.1), "roll-spiral (coupled)");
  EXPECT_TRUE(governed(mode(0.1)));
  // The same shape at 4.6 Hz (above 1 Hz) is no merged roll-spiral pair but a roll oscillation.
  const cd fast(-6.0, 2 * M_PI * 4.6);
  Eigen::VectorXcd v = Eigen::VectorXcd::Zero(kN);
  v(6) = 1.0;
  v(9) = fast;
  EXPECT_EQ(mode_name(v, fast), "roll oscillation");
}

TEST(ModeName, ASlowModeMostlyInTheSurfacesIsNamedByTheMotionItMoves) {
  // Elevator 2 rad-units (share (2/0.05)² = 1600); pitch 0.3 with its rate 0.3|s| = 1.08 (shares
  // 36 + 468 = 504): the surfaces dominate, but pitch is 504/2104 = 24 % of the total, above 5 %.
  const cd s(-2.0, 3.0);
  Eigen::VectorXcd v = Eigen::VectorXcd::Zero(kN);
  v(12) = 2.0;
  v(7) = 0.3;
  v(10) = 0.3 * s;
  const std::string n = mode_name(v, s);
  EXPECT_EQ(n, "short period (pitch) (via surfaces)");
  EXPECT_TRUE(governed(n));
}

}  // namespace
}  // namespace wtsim::sim

namespace wtsim::sim {
namespace {

// The AHRS's Kalman filter on one axis without a bias state (K = 0, no initial bias uncertainty):
// a random walk of variance q = N² T per update measured with variance r. The steady prediction
// variance P solves P = P r/(P + r) + q, P² − q P − q r = 0, P = (q + √(q² + 4 q r))/2, and the
// gain is P/(P + r).
TEST(AhrsLoop, KalmanGainOfARandomWalkIsTheClosedForm) {
  const double T = 0.005, N = 0.016 * kDeg, sigma = 0.5 * kDeg;
  const double q = N * N * T, r = sigma * sigma;
  const double P = 0.5 * (q + std::sqrt(q * q + 4 * q * r));
  const auto [kx, kb] = ahrs_kalman_gains(T, N, 0.0, sigma, std::pow(1 * kDeg, 2), 0.0);
  EXPECT_NEAR(kx, P / (P + r), 1e-9 * P / (P + r)) << "attitude gain";
  EXPECT_EQ(kb, 0.0) << "no bias gain without bias uncertainty";
}

// fog_ahrs's attitude channels are the complementary filter's, κ = T/(τ + T) (config: 5 ms, 5 s);
// in the sampled loop the blend alone would have its pole at z = 1 − κ, s = ln(1 − κ)/T =
// −0.19990 1/s. The loop around it moves it little: a stable `AHRS filter` mode within 1 % of it,
// and every sampled mode stable.
TEST(AhrsLoop, TheComplementaryFilterIsAFirstOrderBlendInTheSampledLoop) {
  const auto ch = channel_dynamics(config().imus.at("fog_ahrs"));
  const double T = 0.005, tau = 5.0, kappa = T / (tau + T);
  for (int i : {3, 4, 5}) {
    ASSERT_TRUE(ch[static_cast<std::size_t>(i)].ahrs) << "channel " << i;
    EXPECT_NEAR(ch[static_cast<std::size_t>(i)].ahrs->k_x, kappa, 1e-15) << "channel " << i;
    EXPECT_EQ(ch[static_cast<std::size_t>(i)].hold_s, T) << "channel " << i;
  }
  const double s0 = std::log(1 - kappa) / T;
  const std::vector<ModeRow> rows = sampled_modes(config(), point(35).lm, "fog_ahrs");
  int blend = 0;
  for (const ModeRow& m : rows) {
    EXPECT_LT(m.s.real(), 0) << m.mode << " " << m.clock;
    if (m.mode == "AHRS filter" && std::fabs(m.s.real() / s0 - 1) < 0.01 && std::fabs(m.s.imag()) < 1e-9) ++blend;
  }
  EXPECT_GE(blend, 1) << "an AHRS filter mode at " << s0 << " 1/s";
}

}  // namespace
}  // namespace wtsim::sim
