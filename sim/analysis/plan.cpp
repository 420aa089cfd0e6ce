#include "sim/analysis/plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "models/aero.hpp"
#include "models/sensors/stages.hpp"
#include "models/sensors/suite.hpp"
#include "sim/analysis/filter_error.hpp"
#include "sim/analysis/identification_model.hpp"
#include "sim/batch.hpp"
#include "sim/io/csv.hpp"
#include "sim/linearize.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr int kNx = 15, kNg = 3, kNa = kNx + kNg;

/// One measured output: its row in GustLinearModel's outputs and the chain channel it comes from.
struct Channel {
  int row;
  const models::ChainParams* chain;
  int index;
};

std::vector<Channel> channels(const models::SuiteParams& s, bool longitudinal) {
  // Rows of linearize_with_gusts: p q r φ θ ψ x y z f_x f_y f_z.
  if (longitudinal) return {{1, &s.gyro, 1}, {4, &s.vertical_gyro, 1}, {8, &s.position, 2}, {11, &s.accel, 2}};
  return {{0, &s.gyro, 0}, {2, &s.gyro, 2}, {3, &s.vertical_gyro, 0}, {5, &s.heading, 0}, {7, &s.position, 1},
          {10, &s.accel, 1}};
}

double at(const models::sensors::Vec& v, int i) { return v.size() > i ? v(i) : (v.size() == 1 ? v(0) : 0.0); }

/// [SI²] per-sample variance of one channel at step dt (plan.hpp).
double noise_variance(const models::ChainParams& ch, int i, double dt) {
  namespace ms = models::sensors;
  double var = 0, dac = 0;
  for (const auto& st : ch.stages) {
    if (const auto* e = std::get_if<ms::ErrorModelParams>(&st)) {
      const double N = at(e->noise_density, i);
      var += N * N / (e->period_s > 0 ? e->period_s : dt);
    } else if (const auto* o = std::get_if<ms::OutputParams>(&st)) {
      if (o->dac_V_per_unit.size() > 0) dac = std::fabs(at(o->dac_V_per_unit, i));
    } else if (const auto* a = std::get_if<ms::AnalogParams>(&st)) {
      if (a->noise_V_rtHz > 0 && dac > 0) {
        const double bw = a->cutoff_hz > 0 ? 0.5 * 3.14159265358979323846 * a->cutoff_hz : 0.5 / a->period_s;
        var += std::pow(a->noise_V_rtHz / dac, 2) * bw;
      }
    }
  }
  const models::ChainSteps q = models::chain_steps(ch);
  const double step = std::max(at(q.output, i), at(q.adc, i));
  var += step * step / 12;
  const double hold = models::chain_timing(ch).hold_s;
  if (hold > dt) var *= hold / dt;
  return std::max(var, 1e-12);
}

int delay_steps(const models::ChainParams& ch, double dt) {
  const models::ChainTiming t = models::chain_timing(ch);
  return static_cast<int>(std::lround((t.before_s + t.after_s + 0.5 * t.hold_s) / dt));
}

/// Discrete augmented model: state (x, g), input the surface command increments.
struct Discrete {
  MatrixXd Phi, Gam, C;  // C: the selected outputs
  MatrixXd A;            // the continuous augmented dynamics (x, g) the step was taken from
};

Discrete discretise(const GustLinearModel& m, const std::vector<Channel>& ch, double tau, double dt) {
  MatrixXd E = MatrixXd::Zero(kNa + 3, kNa + 3);
  E.topLeftCorner(kNx, kNx) = m.A;
  E.block(0, kNx, kNx, kNg) = m.G;
  E.block(kNx, kNx, kNg, kNg) = -MatrixXd::Identity(kNg, kNg) / tau;
  E.block(0, kNa, kNx, 3) = m.B;
  const MatrixXd Ed = (E * dt).exp();
  Discrete d;
  d.Phi = Ed.topLeftCorner(kNa, kNa);
  d.Gam = Ed.block(0, kNa, kNa, 3);
  d.A = E.topLeftCorner(kNa, kNa);
  d.C.resize(static_cast<long>(ch.size()), kNa);
  for (std::size_t i = 0; i < ch.size(); ++i) {
    d.C.block(static_cast<long>(i), 0, 1, kNx) = m.C.row(ch[i].row);
    d.C.block(static_cast<long>(i), kNx, 1, kNg) = m.Dg.row(ch[i].row);
  }
  return d;
}

/// The filter's predicted outputs of `model` (gain K) on the data z (ny × N).
MatrixXd predicted(const Discrete& model, const MatrixXd& K, const MatrixXd& u, const MatrixXd& z) {
  const long N = z.cols();
  MatrixXd y(z.rows(), N);
  VectorXd x = VectorXd::Zero(kNa);
  for (long k = 0; k < N; ++k) {
    y.col(k) = model.C * x;
    x = model.Phi * (x + K * (z.col(k) - y.col(k))) + model.Gam * u.col(k);
  }
  return y;
}

}  // namespace

std::vector<PlanRow> plan(const Scenario& sc, const PlanOptions& o) {
  std::vector<std::string> imus = o.imus;
  if (imus.empty())
    for (const auto& [name, s] : sc.imus) imus.push_back(name);
  for (const auto& n : imus)
    if (!sc.imus.count(n)) throw std::invalid_argument("--imu: no variant \"" + n + "\" in the config");
  std::vector<const CaseSpec*> cases;
  std::set<std::string> matched;
  for (const auto& c : sc.cases) {
    if (!c.surface || !c.signal) continue;
    bool sel = o.case_patterns.empty();
    for (const auto& p : o.case_patterns)
      if (glob_match(p, c.id)) { sel = true; matched.insert(p); }
    if (sel) cases.push_back(&c);
  }
  for (const auto& p : o.case_patterns)
    if (!matched.count(p)) throw std::invalid_argument("--cases: \"" + p + "\" matches no response case in the config");
  if (o.records < 1) throw std::invalid_argument("--records: expected a whole number of records >= 1, found " +
                                                  std::to_string(o.records));
  const double dt = o.dt_s;
  std::vector<PlanRow> rows;
  for (const CaseSpec* cs : cases) {
    const bool lon = *cs->surface == models::kElevator;
    const std::vector<std::string> names = planned_derivatives(lon);
    const TrimResult tr = trim(sc, cs->wind_mps);
    const double V = cs->wind_mps;
    const TurbulenceParams& turb = sc.tunnel.turbulence;
    const double tau = turb.length_scale_m / V, sg = std::max(turb.intensity * V, 1e-6);
    // The input on the record's steps, from before_input_s before it to reengage_after_s after.
    // A recorded command's own time is the run's (inputs.hpp, on_run_clock); a pulse train's
    // starts at the input.
    const bool run_clock = cs->signal->on_run_clock();
    const double t_in = cs->input_start_s;
    const double t_end = run_clock ? sc.clock.seconds(cs->signal->end()) : t_in + sc.clock.seconds(cs->signal->end());
    const double t0 = std::max(0.0, t_in - o.before_input_s), t1 = t_end + cs->reengage_after_s;
    const long N = static_cast<long>(std::floor((t1 - t0) / dt)) + 1;
    MatrixXd u = MatrixXd::Zero(3, N);
    for (long k = 0; k < N; ++k) {
      const double t = t0 + double(k) * dt;
      const Tick tick = static_cast<Tick>(std::llround((run_clock ? t : t - t_in) / sc.clock.tick_s));
      if (t >= t_in && tick >= 0) u.col(k) = cs->signal->increments(tick, static_cast<int>(*cs->surface));
    }
    for (const auto& imu : imus) {
      const models::SuiteParams& suite = sc.imus.at(imu);
      const std::vector<Channel> ch = channels(suite, lon);
      const long ny = static_cast<long>(ch.size());
      auto model_at = [&](const models::AeroDerivatives& d) {
        Scenario s2 = sc;
        s2.plant.aero.d = d;
        return discretise(linearize_with_gusts(s2, tr, suite.accel.location_B), ch, tau, dt);
      };
      const Discrete d0 = model_at(sc.plant.aero.d);
      MatrixXd R = MatrixXd::Zero(ny, ny);
      std::vector<int> delay(ch.size());
      for (std::size_t i = 0; i < ch.size(); ++i) {
        R(long(i), long(i)) = noise_variance(*ch[i].chain, ch[i].index, dt);
        delay[i] = delay_steps(*ch[i].chain, dt);
      }
      // Process noise: what the gusts' driving noise does over a step, to the gusts (their own
      // σ²(1 − e^{−2 dt/τ})) and to the plant within the step; a tiny floor on the plant states
      // keeps the Riccati iteration well conditioned. With the gusts' noise on the gusts alone,
      // an ideal IMU's rates would be predicted exactly a step ahead once the accelerometers have
      // shown the gust, and the bound would count them as measured without error.
      // Each gust component a Gauss-Markov process ġ = −g/τ + w of variance σ², w's density 2σ²/τ;
      // the gain is the true model's, held for the perturbed ones, so only its noise is needed.
      MatrixXd W = MatrixXd::Zero(kNa, kNa);
      for (int i = 0; i < kNg; ++i) W(kNx + i, kNx + i) = 2 * sg * sg / tau;
      MatrixXd Q = discrete_process_noise(d0.A, W, dt) + MatrixXd::Identity(kNa, kNa) * 1e-16;
      MatrixXd K, B;
      // The filter-error method's gain (sim/analysis/filter_error.hpp), iterated further: a bound
      // is read once, not re-taken at every Gauss-Newton step.
      MatrixXd CPC;
      K = steady_state_gain(d0.Phi, d0.C, Q, R, CPC, {20000, 1e-13});
      B = CPC + R;
      // Noise-free data of the true model.
      MatrixXd z(ny, N);
      {
        VectorXd x = VectorXd::Zero(kNa);
        for (long k = 0; k < N; ++k) {
          z.col(k) = d0.C * x;
          x = d0.Phi * x + d0.Gam * u.col(k);
        }
      }
      const long p = static_cast<long>(names.size());
      std::vector<MatrixXd> S(static_cast<std::size_t>(p));
      for (long j = 0; j < p; ++j) {
        models::AeroDerivatives dp = sc.plant.aero.d, dm = sc.plant.aero.d;
        const double th = true_derivative(sc, names[j]);
        const double h = 1e-3 * std::max(std::fabs(th), 0.01);
        derivative_ref(dp, names[j]) += h;
        derivative_ref(dm, names[j]) -= h;
        MatrixXd Sj = (predicted(model_at(dp), K, u, z) - predicted(model_at(dm), K, u, z)) / (2 * h);
        // The channel's delay: what it shows at k the model produced delay steps earlier.
        MatrixXd Sd = MatrixXd::Zero(ny, N);
        for (long i = 0; i < ny; ++i)
          for (long k = delay[i]; k < N; ++k) Sd(i, k) = Sj(i, k - delay[i]);
        S[static_cast<std::size_t>(j)] = Sd;
      }
      const MatrixXd Binv = B.ldlt().solve(MatrixXd::Identity(ny, ny));
      MatrixXd M = MatrixXd::Zero(p, p);
      for (long a = 0; a < p; ++a)
        for (long b = a; b < p; ++b) {
          double s = 0;
          for (long k = 0; k < N; ++k) s += S[a].col(k).dot(Binv * S[b].col(k));
          M(a, b) = M(b, a) = s * o.records;  // independent records: their information adds
        }
      std::vector<bool> ok;
      const MatrixXd C = information_inverse(M, ok);
      for (long j = 0; j < p; ++j) {
        PlanRow r;
        r.case_id = cs->id;
        r.imu = imu;
        r.derivative = names[j];
        r.true_value = true_derivative(sc, names[j]);
        r.records = o.records;
        r.crb_std_error = ok[j] ? std::sqrt(std::max(C(j, j), 0.0)) : std::numeric_limits<double>::infinity();
        r.crb_relative_pct = r.true_value != 0 ? 100 * r.crb_std_error / std::fabs(r.true_value)
                                               : std::numeric_limits<double>::infinity();
        rows.push_back(r);
      }
    }
  }
  return rows;
}

std::string plan_csv(const std::vector<PlanRow>& rows) {
  std::string s;
  io::CsvWriter w(s, 6);
  w.header({"case", "imu", "derivative", "crb_std_error", "crb_relative_pct", "true_value", "records"});
  for (const auto& r : rows) {
    w.cell(r.case_id).cell(r.imu).cell(r.derivative);
    if (std::isfinite(r.crb_std_error)) w.cell(r.crb_std_error); else w.cell("inf");
    if (std::isfinite(r.crb_relative_pct)) w.cell(r.crb_relative_pct); else w.cell("inf");
    w.cell(r.true_value).cell(r.records).end_row();
  }
  return s;
}

}  // namespace wtsim::sim
