#include "sim/analysis/stability.hpp"

#include "sim/analysis/spectrum.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace wtsim::sim {

namespace {

namespace ss = models::sensors;
using cd = std::complex<double>;
constexpr int kN = 15, kP = 9, kM = 3;

ModeRow make_row(const std::string& sas, const std::string& model, const std::string& imu, cd s,
                 const Eigen::VectorXcd& v_plant) {
  ModeRow r;
  r.sas = sas; r.model = model; r.imu = imu; r.s = s;
  const double wn = std::abs(s);
  r.freq_hz = std::fabs(s.imag()) / (2 * M_PI);
  r.damping = wn > 0 ? -s.real() / wn : 1.0;
  r.mode = mode_name(v_plant, s);
  return r;
}

/// Integer steps of `base` in `t` (the base step divides every period).
long steps(double t, double base) { return std::lround(t / base); }

double gcd_time(double a, double b, double tick) {
  long x = std::lround(a / tick), y = std::lround(b / tick);
  return static_cast<double>(std::gcd(x, y)) * tick;
}

}  // namespace

std::vector<ChannelDynamics> channel_dynamics(const models::SuiteParams& s) {
  auto of = [](const models::ChainParams& c) {
    ChannelDynamics d;
    double transit = 0;  // frame transits, added after the other delays
    for (const auto& st : c.stages) {
      const ss::LinearDynamics l = ss::linear_dynamics_of(st);
      d.hold_s = std::max(d.hold_s, l.hold_s);
      d.latency_s += l.delay_s;
      if (l.filter) d.filters.push_back(*l.filter);
      transit += l.transit_s;
    }
    d.latency_s += transit;
    d.phase_s = c.clock.phase_s;
    return d;
  };
  const ChannelDynamics g = of(s.gyro), vg = of(s.vertical_gyro), h = of(s.heading), p = of(s.position);
  std::vector<ChannelDynamics> out = {g, g, g, vg, vg, h, p, p, p};
  if (const auto& a = s.vertical_gyro.ahrs) {
    // φ, θ and ψ from the AHRS: updated at its period on the computer's clock (phase 0).
    const double T = a->period_s;
    for (int i : {3, 4, 5}) {
      ChannelDynamics d;
      d.hold_s = T;
      d.phase_s = 0.0;
      ChannelDynamics::Ahrs f;
      if (a->filter == ss::AhrsFilter::complementary) {
        f.k_x = T / ((i == 5 ? a->heading_tau_s : a->tilt_tau_s) + T);
      } else {
        const ss::AhrsKalmanParams& k = a->kalman;
        std::tie(f.k_x, f.k_b) =
            ahrs_kalman_gains(T, k.gyro_noise_rad_s_rtHz, k.bias_walk_rad_s_rts, i == 5 ? k.heading_sigma_rad : k.gravity_sigma_rad,
                              k.attitude_sigma0_rad * k.attitude_sigma0_rad, k.bias_sigma0_rad_s * k.bias_sigma0_rad_s);
      }
      d.ahrs = f;
      out[static_cast<std::size_t>(i)] = d;
    }
  }
  return out;
}

std::pair<double, double> ahrs_kalman_gains(double T, double N, double K, double sigma, double p_x0, double p_b0) {
  Eigen::Matrix2d P;
  P << p_x0, 0, 0, p_b0;
  Eigen::Matrix2d F;
  F << 1, -T, 0, 1;
  const Eigen::Matrix2d Q = Eigen::Vector2d(N * N * T, K * K * T).asDiagonal();
  Eigen::Vector2d k(0, 0);
  for (int it = 0; it < 1000000; ++it) {
    P = F * P * F.transpose() + Q;
    const Eigen::Vector2d kn = P.col(0) / (P(0, 0) + sigma * sigma);
    P = P - kn * P.row(0);
    P = 0.5 * (P + P.transpose()).eval();
    const bool done = (kn - k).cwiseAbs().maxCoeff() <= 1e-13 * std::max(kn.cwiseAbs().maxCoeff(), 1e-300);
    k = kn;
    if (done && it > 10) break;
  }
  return {k(0), k(1)};
}

std::string mode_name(const Eigen::VectorXcd& v, const cd& s) {
  // Participation by group, each state scaled by a typical amplitude (0.1 m, 0.1 m/s, 0.05 rad,
  // 0.05 rad/s, 0.05 rad of surface), so that translations and rotations compare.
  const double scale[kN] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05};
  double g[8] = {0};  // surge, sway, heave, roll, pitch, yaw, servo, (other)
  const int group[kN] = {0, 1, 2, 0, 1, 2, 3, 4, 5, 3, 4, 5, 6, 6, 6};
  double total = 0;
  for (int i = 0; i < kN && i < v.size(); ++i) {
    const double a = std::abs(v(i)) / scale[i];
    g[group[i]] += a * a;
    total += a * a;
  }
  if (!(total > 1e-30)) return "controller/sensor state";
  int k = static_cast<int>(std::max_element(g, g + 7) - g);
  const bool osc = std::fabs(s.imag()) > 1e-6;
  // A fast real mode with a visible surface share is the servo lag, whatever it moves.
  if (!osc && s.real() < -30 && g[6] > 0.05 * total) k = 6;
  // A surface-dominated mode that is not fast and visibly moves the body (at least 5 % of the
  // squared participation) is the loop acting through the servos on a slow motion: named by the
  // motion it moves most. One that moves only the surfaces stays the servo.
  std::string via;
  if (k == 6 && !(s.real() < -30)) {
    const int m = static_cast<int>(std::max_element(g, g + 6) - g);
    if (g[m] >= 0.05 * total) {
      k = m;
      via = " (via surfaces)";
    }
  }
  switch (k) {
    case 0: return "cable surge" + via;
    case 1: return (g[3] + g[5] > 0.5 * g[1] ? (osc ? "dutch roll (sway)" : "roll-sway") : "cable sway") + via;
    case 2: return (g[4] > 0.2 * g[2] ? "heave-pitch (plunge)" : "heave (plunge)") + via;
    case 3:
      // A roll oscillation is the Dutch roll only with its yaw: on the default model the Dutch
      // roll's yaw share is 0.046-0.048 of its roll share from 30 to 40.4 m/s; the roll and spiral
      // roots merged into a pair (SAS off at 30 m/s, −1.12 ± 0.75i) have 0.012, the SAS-on
      // roll-attitude loop 0.0005. The threshold lies between, at 0.025.
      // Without its yaw, a slow pair (under 1 Hz) is the roll and spiral roots merged; a fast one is
      // a roll oscillation of the loop (SAS on at 40 m/s: the roll-attitude loop at 4.6 Hz).
      if (osc)
        return (g[5] >= 0.025 * g[3]                   ? "dutch roll (roll)"
                : std::fabs(s.imag()) < 2 * M_PI * 1.0 ? "roll-spiral (coupled)"
                                                       : "roll oscillation") +
               via;
      return (std::fabs(s.real()) < 0.5 ? "spiral" : "roll") + via;
    case 4: return (osc ? "short period (pitch)" : "pitch") + via;
    case 5: return (osc ? "dutch roll (yaw)" : "yaw (heading)") + via;
    default: return "servo";
  }
}

/// Rows of one block (SAS state, model, IMU, clock) together in the order they came, and within a
/// block sorted by mode name, then by real part (the least damped of a name first).
void sort_by_mode(std::vector<ModeRow>& rows) {
  std::vector<std::string> blocks;
  auto block_of = [&](const ModeRow& r) {
    const std::string b = r.sas + "|" + r.model + "|" + r.imu + "|" + r.clock;
    const auto it = std::find(blocks.begin(), blocks.end(), b);
    if (it != blocks.end()) return static_cast<std::size_t>(it - blocks.begin());
    blocks.push_back(b);
    return blocks.size() - 1;
  };
  for (const auto& r : rows) block_of(r);
  std::stable_sort(rows.begin(), rows.end(), [&](const ModeRow& a, const ModeRow& b) {
    const std::size_t ba = block_of(a), bb = block_of(b);
    if (ba != bb) return ba < bb;
    if (a.mode != b.mode) return a.mode < b.mode;
    return a.s.real() > b.s.real();
  });
}

bool unstable(const ModeRow& r) { return r.s.real() > 0; }

bool governed(const std::string& m) {
  return m.find("surge") == std::string::npos && m.find("cable") == std::string::npos;
}

std::vector<ModeRow> continuous_modes(const Scenario& sc, const LinearModel& lm, bool sas_on) {
  const Eigen::MatrixXd A = sas_on ? closed_loop_sas(sc, lm) : lm.A;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::MatrixXcd V = es.eigenvectors();
  std::vector<ModeRow> rows;
  for (int i = 0; i < A.rows(); ++i) {
    const cd l = es.eigenvalues()(i);
    if (l.imag() < -1e-9) continue;  // one row per complex pair
    const Eigen::VectorXcd v = V.col(i);
    if (v.head(kN).norm() < 1e-9 * v.norm()) {  // an integrator's own mode
      ModeRow r = make_row(sas_on ? "on" : "off", "continuous", "", l, v.head(kN));
      r.mode = "lift integrator (heave)";
      rows.push_back(r);
      continue;
    }
    rows.push_back(make_row(sas_on ? "on" : "off", "continuous", "", l, v.head(kN)));
  }
  return rows;
}

namespace {

/// Where each part of the sampled loop's state sits, and the step counts on the base step:
/// [plant 15 | filter states | holds (9) | delay registers | integrators (2) | AHRS: last gyro
/// values (3), bias (3) | u (3)]. An AHRS channel's hold is the filter's attitude state.
struct SampledLayout {
  double base = 0;                 ///< [s] base step
  long Nc = 0, Lp = 0;             ///< computer period and common period, in base steps
  std::vector<long> Nh, D, Ph;     ///< per channel: hold period (0: none), delay and clock phase, in base steps
  std::vector<int> f_off, r_off;   ///< per channel: first filter state (−1: none), first register
  int nxa = 0, o_h = 0, o_i = 0, o_w = 0, o_b = 0, o_u = 0, N = 0;
  bool ahrs = false;               ///< some channel is the AHRS's
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity();  ///< Euler rates per body rate at trim
};

SampledLayout sampled_layout(const std::vector<ChannelDynamics>& ch, double tick, double Tc) {
  SampledLayout L;
  // Base step: divides the computer period, every hold and every latency (0.5 ms at the finest, so
  // an 8.3 ms serial frame rounds to 8.5 ms: docs/analysis.md "Stability" says so).
  double base = Tc;
  // A clock phase rounds to the same 0.5 ms grid (resolve_phases: the `random` ones lie on it).
  for (const auto& c : ch) {
    if (c.hold_s > 0) base = gcd_time(base, c.hold_s, tick);
    if (c.latency_s > 0) base = gcd_time(base, std::max(std::round(c.latency_s / 0.0005) * 0.0005, 0.0005), tick);
    const double ph = c.phase_s.value_or(0.0);
    if (c.hold_s > 0 && ph > 0) base = gcd_time(base, std::max(std::round(ph / 0.0005) * 0.0005, 0.0005), tick);
  }
  L.base = base = std::max(base, 0.0005);
  L.Nc = steps(Tc, base);
  L.Lp = L.Nc;
  L.Nh.assign(kP, 0);
  L.D.assign(kP, 0);
  L.Ph.assign(kP, 0);
  for (int i = 0; i < kP; ++i) {
    L.Nh[i] = ch[i].hold_s > 0 ? std::max(1L, steps(ch[i].hold_s, base)) : 0;
    L.D[i] = steps(ch[i].latency_s, base);
    if (L.Nh[i] > 0) L.Ph[i] = steps(ch[i].phase_s.value_or(0.0), base) % L.Nh[i];
    if (L.Nh[i] > 0) L.Lp = std::lcm(L.Lp, L.Nh[i]);
  }
  int nf = 0;
  L.f_off.assign(kP, -1);
  for (int i = 0; i < kP; ++i)
    if (!ch[i].filters.empty()) {
      L.f_off[i] = kN + nf;
      for (const auto& f : ch[i].filters) nf += static_cast<int>(f.A.rows());
    }
  L.nxa = kN + nf;
  L.o_h = L.nxa;
  const int o_r = L.o_h + kP;
  int nr = 0;
  L.r_off.assign(kP, 0);
  for (int i = 0; i < kP; ++i) { L.r_off[i] = o_r + nr; nr += static_cast<int>(L.D[i]); }
  L.o_i = o_r + nr;
  L.o_w = L.o_i + 2;
  L.o_b = L.o_w + 3;
  L.o_u = L.o_b + 3;
  L.N = L.o_u + kM;
  L.ahrs = std::any_of(ch.begin(), ch.end(), [](const ChannelDynamics& c) { return c.ahrs.has_value(); });
  return L;
}

/// d(φ, θ, ψ)/d(p, q, r) at trim: the attitude outputs' rate through the plant's kinematics.
Eigen::Matrix3d euler_rate_map(const LinearModel& lm) {
  return (lm.C.middleRows(3, 3) * lm.A).middleCols(9, 3);
}

/// The sampled loop's layout for these channels, with the trim's Euler-rate map the AHRS needs.
SampledLayout loop_layout(const Scenario& sc, const LinearModel& lm, const std::vector<ChannelDynamics>& ch) {
  SampledLayout L = sampled_layout(ch, sc.clock.tick_s, sc.computer.period_s);
  L.E = euler_rate_map(lm);
  return L;
}

/// The continuous part (plant + filters), exact ZOH discretisation over the base step, and what
/// each channel's sampler sees of it.
struct ContinuousPart {
  Eigen::MatrixXd Phi, Gam, Cy;

  /// Over m base steps with the command held: x_m = Φ^m x_0 + Γ_m u, Γ_m = Σ_{j<m} Φ^j Γ (the
  /// exact discretisation m times); and what the channels see of it, C_y Φ^m and C_y Γ_m.
  /// Computed up to m on first use (SampledStep::advance).
  struct Powers {
    std::vector<Eigen::MatrixXd> Phi, Gam, CyPhi, CyGam;
  };
  const Powers& powers(long m) const {
    if (pow_.Phi.empty()) {
      const Eigen::Index nxa = Phi.rows();
      pow_.Phi.push_back(Eigen::MatrixXd::Identity(nxa, nxa));
      pow_.Gam.push_back(Eigen::MatrixXd::Zero(nxa, Gam.cols()));
      pow_.CyPhi.push_back(Cy);
      pow_.CyGam.push_back(Eigen::MatrixXd::Zero(Cy.rows(), Gam.cols()));
    }
    while (static_cast<long>(pow_.Phi.size()) <= m) {
      pow_.Phi.push_back(Phi * pow_.Phi.back());
      pow_.Gam.push_back(Phi * pow_.Gam.back() + Gam);
      pow_.CyPhi.push_back(Cy * pow_.Phi.back());
      pow_.CyGam.push_back(Cy * pow_.Gam.back());
    }
    return pow_;
  }

 private:
  mutable Powers pow_;
};

ContinuousPart continuous_part(const LinearModel& lm, const std::vector<ChannelDynamics>& ch, const SampledLayout& L) {
  const int nxa = L.nxa;
  Eigen::MatrixXd Aa = Eigen::MatrixXd::Zero(nxa, nxa), Ba = Eigen::MatrixXd::Zero(nxa, kM);
  Aa.topLeftCorner(kN, kN) = lm.A;
  Ba.topRows(kN) = lm.B;
  ContinuousPart c;
  c.Cy = Eigen::MatrixXd::Zero(kP, nxa);
  for (int i = 0; i < kP; ++i) {
    if (L.f_off[i] < 0) { c.Cy.row(i).head(kN) = lm.C.row(i); continue; }
    // Cascade: the first filter takes the plant output, each next one the previous output.
    int o = L.f_off[i];
    Eigen::RowVectorXd in = Eigen::RowVectorXd::Zero(nxa);
    in.head(kN) = lm.C.row(i);
    for (const auto& f : ch[i].filters) {
      const int n = static_cast<int>(f.A.rows());
      Aa.block(o, o, n, n) = f.A;
      Aa.block(o, 0, n, nxa) += f.B * in;
      in = Eigen::RowVectorXd::Zero(nxa);
      in.segment(o, n) = f.C;
      o += n;
    }
    c.Cy.row(i) = in;
  }
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nxa + kM, nxa + kM);
  E.topLeftCorner(nxa, nxa) = Aa * L.base;
  E.topRightCorner(nxa, kM) = Ba * L.base;
  const Eigen::MatrixXd Ed = E.exp();
  c.Phi = Ed.topLeftCorner(nxa, nxa);
  c.Gam = Ed.topRightCorner(nxa, kM);
  return c;
}

/// One base step n of the sampled loop, applied in place to the rows of a matrix X over the whole
/// state (X ← step(n) · X). Each part of the step rewrites only a few rows, so the step is applied
/// part by part instead of as an N×N product: a) the holds due, b) the computer at its instants,
/// c) the delay lines' shift, d) the plant and filters over the base step.
class SampledStep {
 public:
  SampledStep(const Scenario& sc, const SampledLayout& L, const ContinuousPart& c, const std::vector<ChannelDynamics>& ch,
              const controllers::LinearGains& g)
      : Tc_(sc.computer.period_s), L_(L), c_(c), ch_(ch), Ky_(g.Ky), Ki_(g.Ki) {}

  /// X ← step(n) · X, for X with the whole state's rows and any number of columns.
  void apply(long n, Eigen::MatrixXd& X) {
    const int nxa = L_.nxa;
    sample(n, X);
    // c) delay lines shift: r[d] takes the previous r[d−1], r[0] the value the channel passes on
    for (int i = 0; i < kP; ++i) {
      const int r = L_.r_off[i];
      for (long d = L_.D[i] - 1; d >= 1; --d) X.row(r + d) = X.row(r + d - 1);
      if (L_.D[i] > 0) pass(i, X, X.row(r));
    }
    // d) the plant and filters over the base step with the held command
    top_.noalias() = c_.Phi * X.topRows(nxa);
    top_.noalias() += c_.Gam * X.middleRows(L_.o_u, kM);
    X.topRows(nxa) = top_;
  }

  /// Parts a), a') and b) of step n.
  void sample(long n, Eigen::MatrixXd& X) {
    const int nxa = L_.nxa;
    const Eigen::Index cols = X.cols();
    // a) a chain with clock phase φ samples φ after the computer's instants of its period: its
    //    hold takes the channel's current value (an AHRS channel's hold is its filter's state).
    for (int i = 0; i < kP; ++i)
      if (!ch_[i].ahrs && L_.Nh[i] > 0 && ((n - L_.Ph[i]) % L_.Nh[i] + L_.Nh[i]) % L_.Nh[i] == 0)
        X.row(L_.o_h + i).noalias() = c_.Cy.row(i) * X.topRows(nxa);
    if (L_.ahrs) ahrs(n, X);
    // b) the computer samples: u = Ky y + Ki (I + e Tc), I += e Tc (controllers/sas.cpp: ControlLaw::step)
    if (n % L_.Nc == 0) {
      Y_.resize(kP, cols);
      for (int i = 0; i < kP; ++i) meas(i, X, Y_.row(i));
      auto I = X.middleRows(L_.o_i, 2);
      I.row(0) += Tc_ * Y_.row(8);
      I.row(1) += Tc_ * Y_.row(7);
      X.middleRows(L_.o_u, kM).noalias() = Ky_ * Y_;
      X.middleRows(L_.o_u, kM).noalias() += Ki_ * I;
    }
  }

  /// Whether step n holds a sample (a hold due, or the computer's instant): a) or b) act.
  bool event(long n) const {
    if (n % L_.Nc == 0) return true;
    for (int i = 0; i < kP; ++i)
      if (L_.Nh[i] > 0 && ((n - L_.Ph[i]) % L_.Nh[i] + L_.Nh[i]) % L_.Nh[i] == 0) return true;
    return false;
  }

  /// X ← step(n + k − 1) ⋯ step(n) · X, where steps n + 1 … n + k − 1 hold no sample (event()):
  /// those only shift the delay lines and advance the plant with the same command, so the k
  /// steps are a) and b) at n, then the plant over k steps at once (Φ^k, Γ_k) and each line
  /// shifted by k, its k newest registers the values passed at the k steps (a held value, or
  /// C_y x at each step: C_y Φ^m x + C_y Γ_m u). The same as apply() k times, to rounding
  /// (tests/sim/analysis/stability_test.cpp compares the modes of the two).
  void advance(long n, long k, Eigen::MatrixXd& X) {
    const int nxa = L_.nxa;
    sample(n, X);
    const ContinuousPart::Powers& pw = c_.powers(k);
    const auto top0 = X.topRows(nxa);
    const auto U = X.middleRows(L_.o_u, kM);
    for (int i = 0; i < kP; ++i) {
      const int r = L_.r_off[i];
      const long D = L_.D[i];
      for (long d = D - 1; d >= k; --d) X.row(r + d) = X.row(r + d - k);
      for (long d = 0; d < std::min(k, D); ++d) {
        const long m = k - 1 - d;  // the step of the span whose passed value r[d] holds
        if (L_.Nh[i] > 0) {
          X.row(r + d) = X.row(L_.o_h + i);
        } else {
          X.row(r + d).noalias() = pw.CyPhi[m].row(i) * top0;
          X.row(r + d).noalias() += pw.CyGam[m].row(i) * U;
        }
      }
    }
    top_.noalias() = pw.Phi[k] * top0;
    top_.noalias() += pw.Gam[k] * U;
    X.topRows(nxa) = top_;
  }

 private:
  /// the value channel i passes on (held or direct), from the rows of X after a)
  template <class Row>
  void pass(int i, const Eigen::MatrixXd& X, Row&& out) const {
    if (L_.Nh[i] > 0) out = X.row(L_.o_h + i);
    else out.noalias() = c_.Cy.row(i) * X.topRows(L_.nxa);
  }
  /// what the computer reads of channel i: the passed value, or the end of its delay line
  template <class Row>
  void meas(int i, const Eigen::MatrixXd& X, Row&& out) const {
    if (L_.D[i] > 0) out = X.row(L_.r_off[i] + L_.D[i] - 1);
    else pass(i, X, out);
  }
  /// a') the AHRS channels due at this step (ChannelDynamics::Ahrs), reading the gyro channels
  /// after a) as the computer does: x⁻ = x + T (E (ω + ω_last)/2 − b), x ← x⁻ + k_x (y − x⁻),
  /// b ← b + k_b (y − x⁻); then the last gyro values take the current ones.
  void ahrs(long n, Eigen::MatrixXd& X) {
    const Eigen::Index cols = X.cols();
    W_.resize(3, cols);
    for (int j = 0; j < 3; ++j) meas(j, X, W_.row(j));
    bool any = false;
    for (int i = 3; i < 6; ++i) {
      if (!ch_[i].ahrs || n % L_.Nh[i] != 0) continue;
      any = true;
      const ChannelDynamics::Ahrs& f = *ch_[i].ahrs;
      const double T = static_cast<double>(L_.Nh[i]) * L_.base;
      pred_ = X.row(L_.o_h + i);
      for (int j = 0; j < 3; ++j) pred_ += 0.5 * T * L_.E(i - 3, j) * (W_.row(j) + X.row(L_.o_w + j));
      pred_ -= T * X.row(L_.o_b + i - 3);
      innov_.noalias() = c_.Cy.row(i) * X.topRows(L_.nxa);
      innov_ -= pred_;
      X.row(L_.o_h + i) = pred_ + f.k_x * innov_;
      X.row(L_.o_b + i - 3) += f.k_b * innov_;
    }
    if (any) X.middleRows(L_.o_w, 3) = W_;
  }

  double Tc_;
  const SampledLayout& L_;
  const ContinuousPart& c_;
  const std::vector<ChannelDynamics>& ch_;
  Eigen::MatrixXd Ky_, Ki_;
  Eigen::MatrixXd Y_, top_, W_;     // workspace
  Eigen::RowVectorXd pred_, innov_;
};

/// The states whose value at the start of the period can reach its end: the columns of the
/// monodromy matrix that SampledStep::apply does not leave zero by its order alone. The plant,
/// filters and integrators (read by the computer at step 0); a hold not refreshed at step 0 (it is
/// passed on then); delay register r[d] of a line of D when the computer reads it, at the end of
/// the line (k = D − 1 − d shifts later, an instant of the computer: k mod Nc = 0, k < Lp), or
/// when it is still in the line at the end (d + Lp ≤ D − 1). Not the held command u: the computer
/// writes it at step 0 before the plant reads it, nor the hold of a channel without one.
/// (tests/sim/analysis/stability_test.cpp checks this against the whole matrix's zero columns.)
std::vector<int> live_states(const SampledLayout& L, const std::vector<ChannelDynamics>& ch) {
  std::vector<char> ahrs_channel(kP, 0);
  for (int i = 0; i < kP; ++i) ahrs_channel[i] = ch[static_cast<std::size_t>(i)].ahrs.has_value();
  std::vector<int> live;
  for (int j = 0; j < L.nxa; ++j) live.push_back(j);
  // (an AHRS channel's hold, its filter's state, is read by its own update: always)
  for (int i = 0; i < kP; ++i)
    if (L.Nh[i] > 0 && (L.Ph[i] != 0 || ahrs_channel[i])) live.push_back(L.o_h + i);
  for (int i = 0; i < kP; ++i)
    for (long d = 0; d < L.D[i]; ++d) {
      const long k = L.D[i] - 1 - d;
      if ((k % L.Nc == 0 && k < L.Lp) || d + L.Lp <= L.D[i] - 1) live.push_back(L.r_off[i] + static_cast<int>(d));
    }
  live.push_back(L.o_i);
  live.push_back(L.o_i + 1);
  if (L.ahrs)  // the AHRS's first update (phase 0: step 0) reads its last gyro values and biases
    for (int j = 0; j < 3; ++j) {
      live.push_back(L.o_w + j);
      live.push_back(L.o_b + j);
    }
  std::sort(live.begin(), live.end());
  return live;
}

/// Whether a sampled-loop mode s with eigenvector v is the AHRS filter's own: within a decade of
/// its gains' rates (k_x/T, the blend's 1/τ) and with its estimate's error (the AHRS channels'
/// state against the plant attitude they estimate) or its bias state larger than the plant
/// attitude's motion.
bool ahrs_mode(const cd& s, const Eigen::VectorXcd& v, const SampledLayout& L, const ContinuousPart& c,
               const std::vector<ChannelDynamics>& ch) {
  if (!L.ahrs) return false;
  double rate = 0;
  for (int i = 3; i < 6; ++i)
    if (const auto& a = ch[static_cast<std::size_t>(i)].ahrs)
      rate = std::max(rate, a->k_x / (L.base * static_cast<double>(L.Nh[i])));
  if (!(std::abs(s) < 10 * rate)) return false;
  double err = 0, att = 0;
  for (int i = 3; i < 6; ++i) {
    if (!ch[static_cast<std::size_t>(i)].ahrs) continue;
    const std::complex<double> y = (c.Cy.row(i).cast<cd>() * v.head(L.nxa))(0);
    err = std::max({err, std::abs(v(L.o_h + i) - y), std::abs(v(L.o_b + i - 3)) * L.base * static_cast<double>(L.Nh[i])});
    att = std::max(att, std::abs(y));
  }
  return err > att;
}

/// The eigenvalue problem of the monodromy matrix M over the common period P, as mode rows, from
/// its live columns X = M[:, live] (live_states: every other column is zero).
///
/// A state whose value at the start of the period reaches nothing by its end (a delay register
/// shifted out before the computer reads it, the hold of a channel without one) is a zero column
/// of M: ordered last, M is block lower triangular, [[A, 0], [b, 0]], so its eigenvalues are those
/// of A and zeros. Those columns are left out, and then, again until none is left, the columns
/// that are zero over the states kept: a smaller eigenvalue problem, and the deadbeat zeros exact
/// instead of a defective cluster that rounding spreads to |z| ~ 1e−8. An eigenvector of A is the
/// kept part of one of M (A v = λ v); the rest follows by applying M/λ once per round.
class Deflated {
 public:
  /// `is_ahrs` (may be empty) names the AHRS filter's own modes, from s and the whole eigenvector.
  using AhrsTest = std::function<bool(const cd& s, const Eigen::VectorXcd& v)>;
  Deflated(Eigen::MatrixXd X, std::vector<int> live, double P, AhrsTest is_ahrs)
      : X_(std::move(X)), live_(std::move(live)), P_(P), is_ahrs_(std::move(is_ahrs)) {
    const int n1 = static_cast<int>(live_.size());
    std::vector<char> kept(n1, 1);  // over the live columns
    for (bool removed = true; removed;) {
      std::vector<int> zero;
      for (int b = 0; b < n1; ++b) {
        if (!kept[b]) continue;
        bool all_zero = true;
        for (int a = 0; a < n1 && all_zero; ++a) all_zero = !kept[a] || X_(live_[a], b) == 0.0;
        if (all_zero) zero.push_back(b);
      }
      for (int b : zero) kept[b] = 0;
      removed = !zero.empty();
      rounds_ += removed;
    }
    for (int b = 0; b < n1; ++b)
      if (kept[b]) idx_.push_back(b);
    const int n = static_cast<int>(idx_.size());
    R_.resize(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) R_(a, b) = X_(live_[idx_[a]], idx_[b]);
    in_kept_.assign(X_.rows(), 0);
    for (int a = 0; a < n; ++a) in_kept_[live_[idx_[a]]] = 1;
  }

  /// Every mode, each eigenvector by vector_of().
  std::vector<ModeRow> rows(const std::string& imu) const {
    const Eigen::VectorXcd& lambda = values();
    std::vector<ModeRow> out;
    for (Eigen::Index i = 0; i < lambda.size(); ++i)
      if (reported(lambda(i))) out.push_back(row(imu, lambda(i), vector_of(i)));
    return out;
  }

  /// rows() reduced to a BlockSummary (labelled sampled, SAS on): the modes in order of damping,
  /// as make_row() computes it, each named until the first governed one. Ties in damping keep the
  /// order of values(), as rows() lists them.
  BlockSummary summary(const std::string& imu, const char* clock, double fraction) const {
    BlockSummary b;
    b.sas = "on";
    b.model = "sampled";
    b.imu = imu;
    b.clock = clock;
    bool finite = true;
    const auto order = by_damping(false, &b.stable, &finite);
    b.modes = order.size();
    if (!finite) {  // no order to sort by: every mode named, the first least damped kept
      for (const auto& r : rows(imu))
        if (governed(r.mode) && (!b.least || r.damping < b.least->damping)) b.least = r;
    } else {
      const Eigen::VectorXcd& lambda = values();
      for (const auto& [damping, i] : order) {
        ModeRow r = row(imu, lambda(i), vector_of(i));
        if (!governed(r.mode)) continue;
        b.least = std::move(r);
        break;
      }
    }
    if (b.least) {
      b.least->clock = clock;
      b.least->phase_fraction = fraction;
    }
    return b;
  }

  /// The smallest damping ratio of the governed modes of rows() (−1 for an unstable real mode):
  /// the modes in order of damping, each named until the first governed one, so that only those
  /// less damped than it are named (the phase search of sampled_modes() needs no more). Ties in
  /// damping are taken in the order of values(), as rows() lists them.
  double least_damping() const {
    const Eigen::VectorXcd& lambda = values();
    for (const auto& [zeta, i] : by_damping(true)) {
      const ModeRow r = row("", lambda(i), vector_of(i));
      if (governed(r.mode) && r.mode != "controller/sensor state") return zeta;
    }
    return INFINITY;
  }

 private:
  /// The eigenvalues of R (BlockSpectrum: block by block), computed once.
  const Eigen::VectorXcd& values() const {
    if (!spectrum_) {
      try {
        spectrum_.emplace(R_);
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string("sampled loop: the monodromy matrix's eigenvalues: ") + e.what());
      }
    }
    return spectrum_->values();
  }

  /// The eigenvector of R for values()(i) (BlockSpectrum::vector()).
  Eigen::VectorXcd vector_of(Eigen::Index i) const { return spectrum_->vector(i); }

  /// The reported modes as (damping ratio, eigenvalue index), least damped first, ties in the
  /// order of values() (stable sort): ζ = −Re s/|s| of s = ln z / period (1 for s = 0), or −1 for
  /// an unstable real mode when `unstable_real_first`. Into `stable` whether no mode has Re s > 0,
  /// into `finite` whether every ζ is finite (else the order means nothing).
  std::vector<std::pair<double, Eigen::Index>> by_damping(bool unstable_real_first, bool* stable = nullptr,
                                                          bool* finite = nullptr) const {
    const Eigen::VectorXcd& lambda = values();
    std::vector<std::pair<double, Eigen::Index>> order;
    for (Eigen::Index i = 0; i < lambda.size(); ++i)
      if (reported(lambda(i))) {
        const cd s = std::log(lambda(i)) / P_;
        const double wn = std::abs(s), zeta = wn > 0 ? -s.real() / wn : 1.0;
        if (stable && s.real() > 0) *stable = false;
        if (finite && !std::isfinite(zeta)) *finite = false;
        order.emplace_back(unstable_real_first && s.real() > 0 && s.imag() == 0 ? -1.0 : zeta, i);
      }
    if (!finite || *finite)
      std::stable_sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    return order;
  }

  static bool reported(const cd& z) {
    return std::abs(z) >= 1e-8        // delay registers: deadbeat, nothing to report
           && z.imag() >= -1e-12;     // one row per complex pair
  }

  ModeRow row(const std::string& imu, const cd& z, const Eigen::VectorXcd& kept_part) const {
    const int N = static_cast<int>(X_.rows()), n1 = static_cast<int>(live_.size());
    // The kept part as vector_of() gives it; the rest from it (applying M/λ to the kept part
    // too would multiply its rounding by |M|/|λ|, large for the fast modes).
    Eigen::VectorXcd v = Eigen::VectorXcd::Zero(N), w(n1), u(N);
    for (std::size_t a = 0; a < idx_.size(); ++a) v(live_[idx_[a]]) = kept_part(static_cast<Eigen::Index>(a));
    for (int r = 0; r < rounds_; ++r) {
      for (int b = 0; b < n1; ++b) w(b) = v(live_[b]);
      u.noalias() = X_ * w;  // real X times complex w, column by column
      u /= z;
      for (int j = 0; j < N; ++j)
        if (!in_kept_[j]) v(j) = u(j);
    }
    const cd s = std::log(z) / P_;
    ModeRow r = make_row("on", "sampled", imu, s, v.head(kN));
    if (v.head(kN).norm() < 1e-6 * v.norm()) r.mode = "controller/sensor state";
    else if (is_ahrs_ && is_ahrs_(s, v)) r.mode = "AHRS filter";
    r.z = z;
    r.period_s = P_;
    return r;
  }

  Eigen::MatrixXd X_;
  std::vector<int> live_;
  double P_;
  AhrsTest is_ahrs_;
  int rounds_ = 1;              // the columns outside `live`
  std::vector<int> idx_;        // positions in `live` kept
  Eigen::MatrixXd R_;           // the matrix over the kept states
  std::vector<char> in_kept_;   // over the whole state
  mutable std::optional<BlockSpectrum> spectrum_;  ///< values(), computed once
};

}  // namespace

namespace {

/// Whether some sampling channel's clock phase is `random`.
bool has_random_phase(const std::vector<ChannelDynamics>& ch) {
  return std::any_of(ch.begin(), ch.end(), [](const ChannelDynamics& c) { return c.hold_s > 0 && !c.phase_s; });
}

/// The channels with every `random` phase set to `fraction` of its hold, on the 0.5 ms grid.
std::vector<ChannelDynamics> resolve_phases(std::vector<ChannelDynamics> ch, double fraction) {
  for (auto& c : ch)
    if (c.hold_s > 0 && !c.phase_s) {
      const double grid = 0.0005, steps_in_hold = std::round(c.hold_s / grid);
      c.phase_s = std::fmod(std::round(fraction * steps_in_hold), std::max(steps_in_hold, 1.0)) * grid;
    }
  return ch;
}

/// States that feed nothing back would be neutral modes: the holds of channels without a hold,
/// zero-gain integrators, the AHRS states without an AHRS (or its bias without a bias gain).
/// Pinned: their rows of the monodromy matrix set to zero.
void pin_neutral_states(Eigen::MatrixXd& X, const SampledLayout& L, const controllers::LinearGains& g,
                        const std::vector<ChannelDynamics>& ch) {
  for (int i = 0; i < kP; ++i)
    if (L.Nh[i] == 0) X.row(L.o_h + i).setZero();
  if (!g.integrates[0]) X.row(L.o_i).setZero();
  if (!g.integrates[1]) X.row(L.o_i + 1).setZero();
  // The AHRS's last gyro values without an AHRS, and its bias states without a bias gain.
  for (int j = 0; j < 3; ++j) {
    const auto& a = ch[static_cast<std::size_t>(3 + j)].ahrs;
    if (!L.ahrs) X.row(L.o_w + j).setZero();
    if (!a || a->k_b == 0) X.row(L.o_b + j).setZero();
  }
}

/// The continuous part over each base step a study's clock phases take (sampled_modes: the ten
/// phases of a `random` clock share three or four), computed once each.
class ContinuousParts {
 public:
  const ContinuousPart& at(const LinearModel& lm, const std::vector<ChannelDynamics>& ch, const SampledLayout& L) {
    for (const auto& [base, c] : parts_)
      if (base == L.base) return c;
    parts_.emplace_back(L.base, continuous_part(lm, ch, L));
    return parts_.back().second;
  }

 private:
  std::deque<std::pair<double, ContinuousPart>> parts_;  // stable references
};

/// The sampled loop of these channel dynamics over its common period.
Deflated sampled_loop(const Scenario& sc, const LinearModel& lm, const std::vector<ChannelDynamics>& ch,
                      const controllers::LinearGains& g, ContinuousParts& parts) {
  const SampledLayout L = loop_layout(sc, lm, ch);
  const ContinuousPart& c = parts.at(lm, ch, L);
  SampledStep step(sc, L, c, ch, g);
  std::vector<int> live = live_states(L, ch);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(L.N, static_cast<Eigen::Index>(live.size()));
  for (std::size_t c = 0; c < live.size(); ++c) X(live[c], static_cast<Eigen::Index>(c)) = 1;
  for (long n = 0; n < L.Lp;) {
    long k = 1;
    while (n + k < L.Lp && !step.event(n + k)) ++k;
    step.advance(n, k, X);
    n += k;
  }
  pin_neutral_states(X, L, g, ch);
  Deflated::AhrsTest is_ahrs;
  if (L.ahrs)  // copies: the loop outlives this call's layout and channels
    is_ahrs = [L, Cy = c.Cy, ch](const cd& s, const Eigen::VectorXcd& v) {
      ContinuousPart cp;
      cp.Cy = Cy;
      return ahrs_mode(s, v, L, cp, ch);
    };
  return Deflated(std::move(X), std::move(live), static_cast<double>(L.Lp) * L.base, std::move(is_ahrs));
}

std::vector<ModeRow> sampled_rows(const Scenario& sc, const LinearModel& lm, const std::string& imu,
                                  const std::vector<ChannelDynamics>& ch) {
  ContinuousParts parts;
  return sampled_loop(sc, lm, ch, sc.law->linear_gains(), parts).rows(imu);
}

std::vector<ModeRow> labelled(std::vector<ModeRow> rows, const char* clock, double fraction) {
  for (auto& r : rows) { r.clock = clock; r.phase_fraction = fraction; }
  return rows;
}

}  // namespace

std::vector<ModeRow> sampled_modes_of(const Scenario& sc, const LinearModel& lm, const std::string& imu,
                                      const std::vector<ChannelDynamics>& channels) {
  return sampled_rows(sc, lm, imu, channels);
}

Monodromy sampled_monodromy(const Scenario& sc, const LinearModel& lm, const std::vector<ChannelDynamics>& ch) {
  const SampledLayout L = loop_layout(sc, lm, ch);
  const ContinuousPart c = continuous_part(lm, ch, L);
  const controllers::LinearGains g = sc.law->linear_gains();
  SampledStep step(sc, L, c, ch, g);
  Monodromy m;
  m.M = Eigen::MatrixXd::Identity(L.N, L.N);
  for (long n = 0; n < L.Lp; ++n) step.apply(n, m.M);
  pin_neutral_states(m.M, L, g, ch);
  m.live = live_states(L, ch);
  m.period_s = static_cast<double>(L.Lp) * L.base;
  return m;
}

std::vector<ModeRow> sampled_modes_at(const Scenario& sc, const LinearModel& lm, const std::string& imu, double fraction) {
  return sampled_rows(sc, lm, imu, resolve_phases(channel_dynamics(sc.imus.at(imu)), fraction));
}

namespace {

/// The loops of the clock-phase search: the mean clock's and the worst phase's.
struct PhaseSearch {
  std::optional<Deflated> mean;
  std::optional<Deflated> worst;  ///< empty: the mean clock is the worst
  double worst_u = 0.5;
};

/// Ten fractions of the period: on the 0.5 ms grid a 5 ms hold takes each of its phases once.
/// The mean clock (u = 0.5) is the sixth of them, kept. Each phase's least damping comes from its
/// eigenvalues (Deflated::least_damping()): strictly less damped by more than rounding makes a
/// phase `worst`, so of phases that tie (a mode the clocks do not move) the first is, whatever
/// the last digits say.
PhaseSearch search_phases(const Scenario& sc, const LinearModel& lm, const std::vector<ChannelDynamics>& ch) {
  const controllers::LinearGains g = sc.law->linear_gains();
  ContinuousParts parts;
  PhaseSearch p;
  double worst_z = INFINITY;
  for (int j = 0; j < 10; ++j) {
    const double u = j / 10.0;
    Deflated loop = sampled_loop(sc, lm, resolve_phases(ch, u), g, parts);
    const double z = loop.least_damping();
    const bool is_worst = z < worst_z - 1e-9;
    if (is_worst) { worst_z = z; p.worst_u = u; }
    if (j == 5) {
      p.mean = std::move(loop);
      if (is_worst) p.worst.reset();
    } else if (is_worst) {
      p.worst = std::move(loop);
    }
  }
  return p;
}

}  // namespace

std::vector<ModeRow> sampled_modes(const Scenario& sc, const LinearModel& lm, const std::string& imu) {
  const auto ch = channel_dynamics(sc.imus.at(imu));
  if (!has_random_phase(ch)) return labelled(sampled_rows(sc, lm, imu, ch), "given", 0);
  // The rows are written for the mean and the worst phase only.
  const PhaseSearch p = search_phases(sc, lm, ch);
  std::vector<ModeRow> mean = p.mean->rows(imu);
  std::vector<ModeRow> worst = p.worst ? p.worst->rows(imu) : mean;
  std::vector<ModeRow> out = labelled(std::move(mean), "mean", 0.5);
  for (auto& r : labelled(std::move(worst), "worst", p.worst_u)) out.push_back(std::move(r));
  return out;
}

std::vector<BlockSummary> sampled_summaries(const Scenario& sc, const LinearModel& lm, const std::string& imu) {
  const auto ch = channel_dynamics(sc.imus.at(imu));
  if (!has_random_phase(ch)) {
    ContinuousParts parts;
    return {sampled_loop(sc, lm, ch, sc.law->linear_gains(), parts).summary(imu, "given", 0)};
  }
  const PhaseSearch p = search_phases(sc, lm, ch);
  return {p.mean->summary(imu, "mean", 0.5), (p.worst ? *p.worst : *p.mean).summary(imu, "worst", p.worst_u)};
}

namespace {

/// [s] the delay a channel's hold adds at the computer's instants (margins()): for a hold that
/// divides the computer's period, the age of its latest sample, (−φ) mod T_h, with a `random` φ
/// at its mean age T_h/2 (`worst`: T_h, a sample taken just after the computer's); otherwise T_h/2.
double hold_age(const ChannelDynamics& c, double Tc, bool worst) {
  if (c.hold_s <= 0) return 0;
  const double ratio = Tc / c.hold_s;
  if (std::fabs(ratio - std::round(ratio)) > 1e-9 || ratio < 1) return c.hold_s / 2;
  if (!c.phase_s) return worst ? c.hold_s : c.hold_s / 2;
  const double age = std::fmod(c.hold_s - *c.phase_s, c.hold_s);
  return age < 1e-12 ? 0.0 : age;
}

std::vector<MarginRow> margins_with(const Scenario& sc, const LinearModel& lm, const std::string& imu, bool sampled,
                                    bool worst);

}  // namespace

std::vector<MarginRow> margins(const Scenario& sc, const LinearModel& lm, const std::string& imu, bool sampled) {
  if (!sampled) return margins_with(sc, lm, imu, false, false);
  const auto ch = channel_dynamics(sc.imus.at(imu));
  if (!has_random_phase(ch)) {
    auto rows = margins_with(sc, lm, imu, true, false);
    for (auto& r : rows) r.clock = "given";
    return rows;
  }
  auto rows = margins_with(sc, lm, imu, true, false);
  for (auto& r : rows) r.clock = "mean";
  for (auto& r : margins_with(sc, lm, imu, true, true)) { r.clock = "worst"; rows.push_back(r); }
  return rows;
}

namespace {

std::vector<MarginRow> margins_with(const Scenario& sc, const LinearModel& lm, const std::string& imu, bool sampled,
                                    bool worst) {
  // L_j(jω) = −e_jᵀ (I − H P_j)⁻¹ H e_j with H = K(jω) D(jω) G(jω): the loop broken at surface j's
  // actuator input, the other loops closed. G = C (jωI − A)⁻¹ B; D the measured channels'
  // dynamics (sampled: filters, latency and the sensor's hold as e^(−jω(τ + age)), hold_age(), and the
  // computer's zero-order hold (1 − e^(−jωT))/(jωT)); K = K_y + K_i / (jω) on z and y.
  // H is the same for the three loops: computed once per frequency.
  const controllers::LinearGains g = sc.law->linear_gains();
  const Eigen::MatrixXd &Ky = g.Ky, &Ki = g.Ki;
  const auto ch = channel_dynamics(sc.imus.at(imu));
  const Eigen::Matrix3d E = euler_rate_map(lm);
  const double Tc = sc.computer.period_s;
  const char* names[kM] = {"pitch", "roll", "yaw"};
  struct Track {  // one loop's sweep
    MarginRow m;
    double prev_mag = 0, prev_ph = 0, prev_w = 0, unwrap = 0, last_raw = 0;
    bool have_prev = false;
  };
  std::vector<Track> loops(kM);
  for (int j = 0; j < kM; ++j) {
    loops[j].m.loop = names[j];
    loops[j].m.model = sampled ? "sampled" : "continuous";
    loops[j].m.imu = imu;
  }
  const int nw = 3000;
  const double w0 = 0.05, w1 = M_PI / Tc;  // up to the computer's Nyquist frequency
  const Eigen::MatrixXcd Ac = lm.A.cast<cd>(), Bc = lm.B.cast<cd>(), Cc = lm.C.cast<cd>();
  for (int k = 0; k < nw; ++k) {
    const double w = w0 * std::pow(w1 / w0, static_cast<double>(k) / (nw - 1));
    const cd s(0, w);
    const Eigen::MatrixXcd G = Cc * (s * Eigen::MatrixXcd::Identity(kN, kN) - Ac).partialPivLu().solve(Bc);
    Eigen::MatrixXcd Dm = Eigen::MatrixXcd::Identity(kP, kP);
    if (sampled) {
      const cd zoh = (1.0 - std::exp(-s * Tc)) / (s * Tc);
      for (int i = 0; i < kP; ++i) {
        cd d = std::exp(-s * (ch[i].latency_s + hold_age(ch[i], Tc, worst)));
        for (const auto& f : ch[i].filters)
          d *= (f.C.cast<cd>() * (s * Eigen::MatrixXcd::Identity(f.A.rows(), f.A.rows()) - f.A.cast<cd>()).inverse() * f.B.cast<cd>())(0, 0);
        Dm(i, i) = d;
      }
      for (int i = 3; i < 6; ++i) {
        if (!ch[i].ahrs) continue;
        // The AHRS recurrence (ChannelDynamics::Ahrs) in z = e^(sT), with c = T z⁻¹ k_b/(1 − z⁻¹):
        //   X = [(1 − k_x) T E (1 + z⁻¹)/2 W + (k_x − c) Y] / [(1 − c) − (1 − k_x) z⁻¹],
        // W the gyro channels as read (their own dynamics), Y the plant's attitude.
        const ChannelDynamics::Ahrs& f = *ch[i].ahrs;
        const double T = ch[i].hold_s;
        const cd zi = std::exp(-s * T);
        const cd c = T * zi * f.k_b / (1.0 - zi);
        const cd den = (1.0 - c) - (1.0 - f.k_x) * zi;
        const cd aw = (1.0 - f.k_x) * T * (1.0 + zi) / 2.0 / den, ay = (f.k_x - c) / den;
        const cd age = Dm(i, i);
        for (int j = 0; j < 3; ++j) Dm(i, j) = age * aw * E(i - 3, j) * Dm(j, j);
        Dm(i, i) = age * ay;
      }
      Dm *= zoh;
    }
    Eigen::MatrixXcd K = Ky.cast<cd>();
    K.col(8) += Ki.col(0).cast<cd>() / s;
    K.col(7) += Ki.col(1).cast<cd>() / s;
    const Eigen::MatrixXcd H = K * Dm * G;
    for (int j = 0; j < kM; ++j) {
      Track& t = loops[j];
      MarginRow& m = t.m;
      Eigen::MatrixXcd Pm = Eigen::MatrixXcd::Identity(kM, kM);
      Pm(j, j) = 0;
      const Eigen::MatrixXcd T = (Eigen::MatrixXcd::Identity(kM, kM) - H * Pm).inverse() * H;
      const cd L = -T(j, j);
      const double mag = std::abs(L);
      double raw = std::arg(L);
      if (t.have_prev) {
        while (raw + t.unwrap - t.last_raw > M_PI) t.unwrap -= 2 * M_PI;
        while (raw + t.unwrap - t.last_raw < -M_PI) t.unwrap += 2 * M_PI;
      }
      const double ph = raw + t.unwrap;
      t.last_raw = ph;
      if (t.have_prev) {
        // every gain crossover (|L| through 1, either way; the SAS-off plant is unstable, so the
        // loop may cross upward too). At each, Δ = the phase lag that would put L on −1:
        // (φ + 180°) mod 360°. Phase margin: the smallest angular distance min(Δ, 360° − Δ);
        // delay margin: the smallest Δ/ω (a delay only adds lag).
        if ((t.prev_mag - 1) * (mag - 1) < 0) {
          const double a = (1 - t.prev_mag) / (mag - t.prev_mag), wc = t.prev_w + a * (w - t.prev_w);
          const double phc = t.prev_ph + a * (ph - t.prev_ph);
          double lag = std::fmod(phc + M_PI, 2 * M_PI);
          if (lag < 0) lag += 2 * M_PI;
          const double pm = std::min(lag, 2 * M_PI - lag) * 180 / M_PI;
          if (!std::isfinite(m.phase_margin_deg) || pm < m.phase_margin_deg) {
            m.phase_margin_deg = pm;
            m.crossover_hz = wc / (2 * M_PI);
          }
          m.delay_margin_ms = std::min(m.delay_margin_ms, lag / wc * 1000);
        }
        // phase crossover (through −180° + n 360°): the gain margin is the smallest over those with |L| < 1
        const double c0 = std::floor((t.prev_ph + M_PI) / (2 * M_PI)), c1 = std::floor((ph + M_PI) / (2 * M_PI));
        if (c0 != c1) {
          const double target = (std::max(c0, c1)) * 2 * M_PI - M_PI;
          const double a = (target - t.prev_ph) / (ph - t.prev_ph), mg = t.prev_mag + a * (mag - t.prev_mag);
          const double gm = -20 * std::log10(mg);
          if (mg < 1 && (gm < m.gain_margin_db || !std::isfinite(m.gain_margin_db))) m.gain_margin_db = gm;
        }
      }
      t.prev_mag = mag; t.prev_ph = ph; t.prev_w = w; t.have_prev = true;
    }
  }
  std::vector<MarginRow> out;
  for (const Track& t : loops) out.push_back(t.m);
  return out;
}

}  // namespace

}  // namespace wtsim::sim
