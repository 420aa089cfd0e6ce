#include "models/sensors/stages/analog.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace wtsim::models::sensors {

namespace {

class Analog final : public Stage {
 public:
  Analog(const AnalogParams& p, const TickClock& c, std::uint64_t seed) : p_(p), rng_(seed) {
    period_ = period_ticks(p.period_s, c, "analog");
    if (period_ == 0) throw std::invalid_argument("analog: the line needs a simulation step period_s > 0");
    sigma_ = p.noise_V_rtHz / std::sqrt(p.period_s);
    if (p.family != FilterFamily::none) {
      const StateSpace ss = lowpass(p.family, p.order, p.cutoff_hz);
      // Zero-order-hold discretisation: exp([[A, B], [0, 0]] T) = [[Φ, Γ], [0, I]].
      const long n = ss.A.rows();
      Mat M = Mat::Zero(n + 1, n + 1);
      M.topLeftCorner(n, n) = ss.A * p.period_s;
      M.topRightCorner(n, 1) = ss.B * p.period_s;
      const Mat E = M.exp();
      Phi_ = E.topLeftCorner(n, n);
      Gam_ = E.topRightCorner(n, 1);
      C_ = ss.C;
      A_ = ss.A;
      B_ = ss.B;
    }
  }
  void initialise(const Vec& in, const StageContext&) override {
    const long q = in.size();
    x_.assign(q, Vec());
    if (Phi_.size()) {
      // Steady state for a constant input u: x = −A⁻¹ B u.
      const Vec xs = -A_.partialPivLu().solve(B_);
      for (long i = 0; i < q; ++i) x_[i] = xs * in(i);
    }
    out_ = in;
  }
  void step(Tick k, const Vec& in, const StageContext&) override {
    if (!due(k)) return;
    Vec y(in.size());
    for (long i = 0; i < in.size(); ++i) {
      // The output at k is the state reached over the last step (held input), plus line noise.
      if (Phi_.size()) {
        y(i) = (C_ * x_[i])(0);
        x_[i] = Phi_ * x_[i] + Gam_ * in(i);
      } else {
        y(i) = in(i);
      }
      if (sigma_ > 0) y(i) += sigma_ * rng_.normal();
    }
    out_ = y;
  }
  bool holds() const override { return true; }  // period_ > 0 (the constructor's)
  bool memoryless() const override { return true; }
  bool settled() const override { return true; }

 private:
  AnalogParams p_;
  Rng rng_;
  double sigma_ = 0;
  Mat Phi_, A_;
  Vec Gam_, B_;
  RowVec C_;
  std::vector<Vec> x_;
};

}  // namespace

std::unique_ptr<Stage> make_runtime(const AnalogParams& p, const TickClock& clock, std::uint64_t seed) {
  return std::make_unique<Analog>(p, clock, seed);
}

StageTiming timing(const AnalogParams& p) {
  StageTiming t;
  t.hold_s = p.period_s;
  if (p.family != FilterFamily::none) {
    // H(s) = C (sI − A)⁻¹ B: H(0) = −C A⁻¹ B, H'(0) = −C A⁻² B, so τ = −C A⁻² B / C A⁻¹ B.
    const StateSpace ss = lowpass(p.family, p.order, p.cutoff_hz);
    const Vec x1 = ss.A.partialPivLu().solve(ss.B), x2 = ss.A.partialPivLu().solve(x1);
    t.group_delay_s = -(ss.C * x2)(0) / (ss.C * x1)(0) + 0.5 * p.period_s;
  }
  return t;
}

LinearDynamics linear_dynamics(const AnalogParams& p) {
  LinearDynamics d;
  if (p.family != FilterFamily::none) {
    d.filter = lowpass(p.family, p.order, p.cutoff_hz);
    // The simulated line advances on its input held over its step: half a step of lag.
    d.delay_s = p.period_s / 2;
  }
  return d;
}

StateSpace lowpass(FilterFamily family, int order, double fc) {
  if (order < 1 || order > 10) throw std::invalid_argument("low-pass order must be 1..10");
  if (!(fc > 0)) throw std::invalid_argument("low-pass cutoff must be > 0 Hz");
  const double wc = 2 * M_PI * fc;
  // Denominator coefficients a_0..a_n (a_n = 1) of the normalised prototype, ω_c = 1.
  std::vector<double> a;
  if (family == FilterFamily::butterworth) {
    // Poles on the unit circle, s_k = exp(jπ(2k + n − 1)/(2n)), k = 1..n.
    std::vector<std::complex<double>> poly{1.0};
    for (int k = 1; k <= order; ++k) {
      const std::complex<double> s = std::polar(1.0, M_PI * (2 * k + order - 1) / (2.0 * order));
      std::vector<std::complex<double>> next(poly.size() + 1, 0.0);
      for (std::size_t i = 0; i < poly.size(); ++i) { next[i + 1] += poly[i]; next[i] -= poly[i] * s; }
      poly = next;
    }
    for (auto& c : poly) a.push_back(c.real());
  } else {
    // Reverse Bessel polynomial θ_n(s) = Σ (2n−k)! / (2^(n−k) k! (n−k)!) s^k, then scaled in
    // frequency so that |H(j1)| = 1/√2 (the −3 dB point at ω_c).
    auto fact = [](int n) { double f = 1; for (int i = 2; i <= n; ++i) f *= i; return f; };
    std::vector<double> b(order + 1);
    for (int k = 0; k <= order; ++k) b[k] = fact(2 * order - k) / (std::ldexp(1.0, order - k) * fact(k) * fact(order - k));
    auto gain = [&](double w) {
      std::complex<double> d = 0, jw(0, w);
      for (int k = order; k >= 0; --k) d = d * jw + b[k];
      return std::abs(b[0] / d);
    };
    double lo = 0.01, hi = 100;
    for (int it = 0; it < 200; ++it) { const double m = std::sqrt(lo * hi); (gain(m) > M_SQRT1_2 ? lo : hi) = m; }
    // θ_n(s) has its −3 dB point at w3, so θ_n(w3 s), coefficients b_k w3^k, has it at 1.
    const double w3 = std::sqrt(lo * hi);
    for (int k = 0; k <= order; ++k) b[k] *= std::pow(w3, k);
    for (int k = 0; k <= order; ++k) a.push_back(b[k] / b[order]);
  }
  // Scale to ω_c: s → s/ω_c, so a_k → a_k ω_c^(n−k). Controllable canonical form, DC gain 1.
  const int n = order;
  StateSpace ss;
  ss.A = Mat::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) ss.A(i, i + 1) = 1;
  for (int k = 0; k < n; ++k) ss.A(n - 1, k) = -a[k] * std::pow(wc, n - k);
  ss.B = Vec::Zero(n);
  ss.B(n - 1) = 1;
  ss.C = RowVec::Zero(n);
  ss.C(0) = a[0] * std::pow(wc, n);
  return ss;
}

}  // namespace wtsim::models::sensors
