#include "sim/analysis/stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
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
  std::vector<ModeRow> rows;
  for (int i = 0; i < A.rows(); ++i) {
    const cd l = es.eigenvalues()(i);
    if (l.imag() < -1e-9) continue;  // one row per complex pair
    Eigen::VectorXcd v = es.eigenvectors().col(i);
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

/// The continuous part (plant + filters), exact ZOH discretisation over the base step, and what
/// each channel's sampler sees of it.
struct ContinuousPart {
  Eigen::MatrixXd Phi, Gam, Cy;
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

/// One base step n of the sampled loop as a matrix on the whole state.
class SampledStep {
 public:
  SampledStep(const Scenario& sc, const SampledLayout& L, const ContinuousPart& c, const std::vector<ChannelDynamics>& ch)
      : sc_(sc), L_(L), c_(c), ch_(ch) {
    const controllers::LinearGains g = sc.law->linear_gains();
    Ky_ = g.Ky;
    Ki_ = g.Ki;
  }

  Eigen::MatrixXd operator()(long n) const {
    Eigen::MatrixXd M = holds(n);
    if (L_.ahrs) M = ahrs(n) * M;
    if (n % L_.Nc == 0) M = computer() * M;
    M = shift() * M;
    // d) the plant and filters over the base step with the held command
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(L_.N, L_.N);
    P.topLeftCorner(L_.nxa, L_.nxa) = c_.Phi;
    P.block(0, L_.o_u, L_.nxa, kM) = c_.Gam;
    return Eigen::MatrixXd(P * M);
  }

 private:
  /// a) holds due at this step take the channel's current value
  Eigen::MatrixXd holds(long n) const {
    Eigen::MatrixXd H = Eigen::MatrixXd::Identity(L_.N, L_.N);
    // A chain with clock phase φ samples φ after the computer's instants of its period.
    for (int i = 0; i < kP; ++i)
      if (!ch_[i].ahrs && L_.Nh[i] > 0 && ((n - L_.Ph[i]) % L_.Nh[i] + L_.Nh[i]) % L_.Nh[i] == 0) {
        H.row(L_.o_h + i).setZero();
        H.block(L_.o_h + i, 0, 1, L_.nxa) = c_.Cy.row(i);
      }
    return H;
  }
  /// a') the AHRS channels due at this step (ChannelDynamics::Ahrs), reading the gyro channels
  /// after a) as the computer does; the last gyro values then take the current ones
  Eigen::MatrixXd ahrs(long n) const {
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(L_.N, L_.N);
    bool any = false;
    for (int i = 3; i < 6; ++i) {
      if (!ch_[i].ahrs || n % L_.Nh[i] != 0) continue;
      any = true;
      const ChannelDynamics::Ahrs& f = *ch_[i].ahrs;
      const double T = static_cast<double>(L_.Nh[i]) * L_.base;
      Eigen::RowVectorXd pred = Eigen::RowVectorXd::Zero(L_.N);
      pred(L_.o_h + i) = 1;
      for (int j = 0; j < 3; ++j) {
        Eigen::RowVectorXd w = meas(j);
        w(L_.o_w + j) += 1;
        pred += 0.5 * T * L_.E(i - 3, j) * w;
      }
      pred(L_.o_b + i - 3) -= T;
      Eigen::RowVectorXd innov = -pred;
      innov.head(L_.nxa) += c_.Cy.row(i);
      A.row(L_.o_h + i) = pred + f.k_x * innov;
      A.row(L_.o_b + i - 3) += f.k_b * innov;
    }
    if (any)
      for (int j = 0; j < 3; ++j) A.row(L_.o_w + j) = meas(j);
    return A;
  }
  /// the value each channel passes on (held or direct), as a row over the state after a)
  Eigen::RowVectorXd pass(int i) const {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(L_.N);
    if (L_.Nh[i] > 0) r(L_.o_h + i) = 1; else r.head(L_.nxa) = c_.Cy.row(i);
    return r;
  }
  /// what the computer reads of channel i: the passed value, or the end of its delay line
  Eigen::RowVectorXd meas(int i) const {
    if (L_.D[i] == 0) return pass(i);
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(L_.N);
    r(L_.r_off[i] + L_.D[i] - 1) = 1;
    return r;
  }
  /// b) the computer samples: u = Ky y + Ki (I + e Tc), I += e Tc (controllers/sas.cpp: ControlLaw::step)
  Eigen::MatrixXd computer() const {
    const int N = L_.N;
    Eigen::MatrixXd Y(kP, N);
    for (int i = 0; i < kP; ++i) Y.row(i) = meas(i);
    Eigen::MatrixXd C = Eigen::MatrixXd::Identity(N, N);
    Eigen::MatrixXd Ipos(2, N);
    Ipos.row(0) = Y.row(8);
    Ipos.row(1) = Y.row(7);
    Eigen::MatrixXd Inew = Eigen::MatrixXd::Zero(2, N);
    Inew.block(0, L_.o_i, 2, 2) = Eigen::Matrix2d::Identity();
    Inew += sc_.computer.period_s * Ipos;
    C.block(L_.o_i, 0, 2, N) = Inew;
    C.block(L_.o_u, 0, kM, N) = Ky_ * Y + Ki_ * Inew;
    return C;
  }
  /// c) delay lines shift: r[0] takes the passed value, r[d] the previous r[d-1]
  Eigen::MatrixXd shift() const {
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(L_.N, L_.N);
    for (int i = 0; i < kP; ++i)
      for (long d = L_.D[i] - 1; d >= 0; --d) {
        S.row(L_.r_off[i] + d).setZero();
        if (d == 0) S.row(L_.r_off[i]) = pass(i);
        else S(L_.r_off[i] + d, L_.r_off[i] + d - 1) = 1;
      }
    return S;
  }

  const Scenario& sc_;
  const SampledLayout& L_;
  const ContinuousPart& c_;
  const std::vector<ChannelDynamics>& ch_;
  Eigen::MatrixXd Ky_, Ki_;
};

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

/// Eigenvalues of the monodromy matrix over the common period P, as mode rows; `is_ahrs` names
/// the AHRS filter's own modes.
std::vector<ModeRow> monodromy_rows(const Eigen::MatrixXd& Mon, double P, const std::string& imu,
                                    const std::function<bool(const cd&, const Eigen::VectorXcd&)>& is_ahrs) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(Mon);
  std::vector<ModeRow> rows;
  for (int i = 0; i < Mon.rows(); ++i) {
    const cd z = es.eigenvalues()(i);
    if (std::abs(z) < 1e-8) continue;  // delay registers: deadbeat, nothing to report
    if (z.imag() < -1e-12) continue;
    const cd s = std::log(z) / P;
    Eigen::VectorXcd v = es.eigenvectors().col(i);
    ModeRow r = make_row("on", "sampled", imu, s, v.head(kN));
    if (v.head(kN).norm() < 1e-6 * v.norm()) r.mode = "controller/sensor state";
    else if (is_ahrs(s, v)) r.mode = "AHRS filter";
    r.z = z;
    r.period_s = P;
    rows.push_back(r);
  }
  return rows;
}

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

/// The smallest damping ratio of the governed modes among SAS-on rows (−1 for an unstable real mode).
double least_damping(const std::vector<ModeRow>& rows) {
  double z = INFINITY;
  for (const auto& r : rows)
    if (governed(r.mode) && r.mode != "controller/sensor state") z = std::min(z, r.s.real() > 0 && r.s.imag() == 0 ? -1.0 : r.damping);
  return z;
}

std::vector<ModeRow> sampled_rows(const Scenario& sc, const LinearModel& lm, const std::string& imu,
                                  const std::vector<ChannelDynamics>& ch) {
  SampledLayout L = sampled_layout(ch, sc.clock.tick_s, sc.computer.period_s);
  L.E = euler_rate_map(lm);
  const ContinuousPart c = continuous_part(lm, ch, L);
  const SampledStep step(sc, L, c, ch);
  Eigen::MatrixXd Mon = Eigen::MatrixXd::Identity(L.N, L.N);
  for (long n = 0; n < L.Lp; ++n) Mon = step(n) * Mon;
  // States that feed nothing back would be neutral modes: the holds of channels without a hold
  // and zero-gain integrators. Pin them.
  for (int i = 0; i < kP; ++i)
    if (L.Nh[i] == 0) Mon.row(L.o_h + i).setZero();
  const controllers::LinearGains g = sc.law->linear_gains();
  if (!g.integrates[0]) { Mon.row(L.o_i).setZero(); }
  if (!g.integrates[1]) { Mon.row(L.o_i + 1).setZero(); }
  // The AHRS's last gyro values without an AHRS, and its bias states without a bias gain.
  for (int j = 0; j < 3; ++j) {
    if (!L.ahrs) Mon.row(L.o_w + j).setZero();
    if (!ch[static_cast<std::size_t>(3 + j)].ahrs || ch[static_cast<std::size_t>(3 + j)].ahrs->k_b == 0) Mon.row(L.o_b + j).setZero();
  }
  return monodromy_rows(Mon, static_cast<double>(L.Lp) * L.base, imu,
                        [&](const cd& s, const Eigen::VectorXcd& v) { return ahrs_mode(s, v, L, c, ch); });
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

std::vector<ModeRow> sampled_modes_at(const Scenario& sc, const LinearModel& lm, const std::string& imu, double fraction) {
  return sampled_rows(sc, lm, imu, resolve_phases(channel_dynamics(sc.imus.at(imu)), fraction));
}

std::vector<ModeRow> sampled_modes(const Scenario& sc, const LinearModel& lm, const std::string& imu) {
  const auto ch = channel_dynamics(sc.imus.at(imu));
  if (!has_random_phase(ch)) return labelled(sampled_rows(sc, lm, imu, ch), "given", 0);
  // Ten fractions of the period: on the 0.5 ms grid a 5 ms hold takes each of its phases once.
  // The mean clock (u = 0.5) is the sixth of them: kept, not computed again.
  std::vector<ModeRow> worst, mean;
  double worst_z = INFINITY, worst_u = 0;
  for (int j = 0; j < 10; ++j) {
    const double u = j / 10.0;
    std::vector<ModeRow> rows = sampled_rows(sc, lm, imu, resolve_phases(ch, u));
    if (j == 5) mean = rows;
    const double z = least_damping(rows);
    if (z < worst_z) { worst_z = z; worst_u = u; worst = std::move(rows); }
  }
  std::vector<ModeRow> out = labelled(std::move(mean), "mean", 0.5);
  for (auto& r : labelled(std::move(worst), "worst", worst_u)) out.push_back(std::move(r));
  return out;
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
  const controllers::LinearGains g = sc.law->linear_gains();
  const Eigen::MatrixXd &Ky = g.Ky, &Ki = g.Ki;
  const auto ch = channel_dynamics(sc.imus.at(imu));
  const Eigen::Matrix3d E = euler_rate_map(lm);
  const double Tc = sc.computer.period_s;
  const char* names[kM] = {"pitch", "roll", "yaw"};
  std::vector<MarginRow> out;
  const int nw = 3000;
  const double w0 = 0.05, w1 = M_PI / Tc;  // up to the computer's Nyquist frequency
  for (int j = 0; j < kM; ++j) {
    MarginRow m;
    m.loop = names[j]; m.model = sampled ? "sampled" : "continuous"; m.imu = imu;
    double prev_mag = 0, prev_ph = 0, prev_w = 0;
    bool have_prev = false;
    double unwrap = 0, last_raw = 0;
    for (int k = 0; k < nw; ++k) {
      const double w = w0 * std::pow(w1 / w0, static_cast<double>(k) / (nw - 1));
      const cd s(0, w);
      const Eigen::MatrixXcd G = lm.C.cast<cd>() * (s * Eigen::MatrixXcd::Identity(kN, kN) - lm.A.cast<cd>()).inverse() * lm.B.cast<cd>();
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
      Eigen::MatrixXcd Pm = Eigen::MatrixXcd::Identity(kM, kM);
      Pm(j, j) = 0;
      const Eigen::MatrixXcd T = (Eigen::MatrixXcd::Identity(kM, kM) - H * Pm).inverse() * H;
      const cd L = -T(j, j);
      const double mag = std::abs(L);
      double raw = std::arg(L);
      if (have_prev) {
        while (raw + unwrap - last_raw > M_PI) unwrap -= 2 * M_PI;
        while (raw + unwrap - last_raw < -M_PI) unwrap += 2 * M_PI;
      }
      const double ph = raw + unwrap;
      last_raw = ph;
      if (have_prev) {
        // every gain crossover (|L| through 1, either way; the SAS-off plant is unstable, so the
        // loop may cross upward too). At each, Δ = the phase lag that would put L on −1:
        // (φ + 180°) mod 360°. Phase margin: the smallest angular distance min(Δ, 360° − Δ);
        // delay margin: the smallest Δ/ω (a delay only adds lag).
        if ((prev_mag - 1) * (mag - 1) < 0) {
          const double a = (1 - prev_mag) / (mag - prev_mag), wc = prev_w + a * (w - prev_w);
          const double phc = prev_ph + a * (ph - prev_ph);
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
        const double c0 = std::floor((prev_ph + M_PI) / (2 * M_PI)), c1 = std::floor((ph + M_PI) / (2 * M_PI));
        if (c0 != c1) {
          const double target = (std::max(c0, c1)) * 2 * M_PI - M_PI;
          const double a = (target - prev_ph) / (ph - prev_ph), mg = prev_mag + a * (mag - prev_mag);
          const double gm = -20 * std::log10(mg);
          if (mg < 1 && (gm < m.gain_margin_db || !std::isfinite(m.gain_margin_db))) m.gain_margin_db = gm;
        }
      }
      prev_mag = mag; prev_ph = ph; prev_w = w; have_prev = true;
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace

}  // namespace wtsim::sim
