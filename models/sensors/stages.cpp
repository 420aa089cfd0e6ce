#include "models/sensors/stages.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <deque>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace wtsim::models::sensors {

namespace {

constexpr double kC = 299792458.0;  // [m/s] speed of light in vacuum

// J_n(z) by its power series, J_n(z) = Σ_k (−1)^k (z/2)^(2k+n) / (k! (k+n)!) (Abramowitz & Stegun
// 9.1.10), to the double's precision for the modulation depths a FOG uses (|z| < 10). Our own
// because libstdc++'s std::cyl_bessel_j calls lgamma, which writes the global signgam: a data race
// when runs build their sensors in parallel (found by the TSan stage of tools/test).
double bessel_j(int n, double z) {
  double term = 1;
  for (int i = 1; i <= n; ++i) term *= (z / 2) / i;
  double sum = term;
  const double q = -(z / 2) * (z / 2);
  for (int k = 1; k < 60; ++k) {
    term *= q / (k * double(k + n));
    sum += term;
    if (std::fabs(term) < 1e-17 * std::fabs(sum)) break;
  }
  return sum;
}

Tick period_ticks(double period_s, const TickClock& clock, const char* what) {
  Tick t = 0;
  if (period_s == 0) return 0;
  if (!clock.to_ticks(period_s, t) || t <= 0)
    throw std::invalid_argument(std::string(what) + " period " + std::to_string(period_s) +
                                " s is not a positive whole number of ticks");
  return t;
}

class Ideal final : public Stage {
 public:
  void initialise(const Vec& in, const StageContext&) override { out_ = in; }
  void step(Tick, const Vec& in, const StageContext&) override { out_ = in; }
};

class Fog final : public Stage {
 public:
  Fog(const FogParams& p, const TickClock& c, std::uint64_t seed) : p_(p), lockin_(p), rng_(seed) {
    period_ = period_ticks(p.period_s, c, "fog_phase_modulated");
    sigma_ = p.period_s > 0 ? p.detector_noise_W_rtHz / std::sqrt(p.period_s) : 0.0;
  }
  void initialise(const Vec& in, const StageContext&) override { out_ = measure(in, false); }
  void step(Tick k, const Vec& in, const StageContext&) override {
    if (due(k)) out_ = measure(in, true);
  }

 private:
  Vec measure(const Vec& rate, bool noisy) {
    Vec o(rate.size());
    for (int i = 0; i < rate.size(); ++i) {
      FogHarmonics h = lockin_.harmonics(rate(i));
      if (noisy && sigma_ > 0) { h.s1 += sigma_ * rng_.normal(); h.s2 += sigma_ * rng_.normal(); }
      o(i) = lockin_.demodulate(h);
    }
    return o;
  }
  FogParams p_;
  FogLockIn lockin_;
  Rng rng_;
  double sigma_;
};

class ErrorModel final : public Stage {
 public:
  ErrorModel(const ErrorModelParams& p, const TickClock& c, std::uint64_t seed) : p_(p), rng_(seed) {
    period_ = period_ticks(p.period_s, c, "error_model");
    const long q = p.M.rows();
    rw_ = Vec::Zero(q);
    gm_ = Vec::Zero(q);
    noise_ = Vec::Zero(q);
    T_ = p.period_s;
    gm_phi_ = Vec::Zero(q);
    gm_w_ = Vec::Zero(q);
    rw_step_ = Vec::Zero(q);
    white_ = Vec::Zero(q);
    if (T_ > 0) {
      for (long i = 0; i < q; ++i) {
        // Exact discretisation of the Gauss-Markov bias: independent of the sample period.
        const double tau = p.gm_tau_s.size() ? p.gm_tau_s(i) : 0.0;
        gm_phi_(i) = tau > 0 ? std::exp(-T_ / tau) : 0.0;
        gm_w_(i) = tau > 0 && p.gm_sigma.size() ? p.gm_sigma(i) * std::sqrt(1 - gm_phi_(i) * gm_phi_(i)) : 0.0;
        // Random walk: σ √T per sample; white noise of density N: σ = N / √T.
        rw_step_(i) = p.random_walk.size() ? p.random_walk(i) * std::sqrt(T_) : 0.0;
        white_(i) = p.noise_density.size() ? p.noise_density(i) / std::sqrt(T_) : 0.0;
      }
    } else if ((p.noise_density.size() && p.noise_density.maxCoeff() > 0) ||
               (p.random_walk.size() && p.random_walk.maxCoeff() > 0) ||
               (p.gm_sigma.size() && p.gm_sigma.maxCoeff() > 0)) {
      throw std::invalid_argument("error_model: noise and drift need a sample period (period_s > 0)");
    }
  }
  void initialise(const Vec& in, const StageContext& ctx) override {
    // The run starts with the drift at zero and the Gauss-Markov bias drawn from its stationary law.
    rw_.setZero();
    for (long i = 0; i < gm_.size(); ++i)
      gm_(i) = p_.gm_sigma.size() ? p_.gm_sigma(i) * rng_.normal() : 0.0;
    noise_ = rw_ + gm_;
    deterministic(in, ctx, out_);
    out_ += noise_;
  }
  void step(Tick k, const Vec& in, const StageContext& ctx) override {
    // The deterministic errors act continuously (no hold, no delay); the random ones are drawn at
    // the sample period and held in between.
    if (T_ > 0 && due(k)) {
      // A draw only for a process that is there: a zero density adds nothing.
      for (long i = 0; i < noise_.size(); ++i) {
        if (rw_step_(i) != 0) rw_(i) += rw_step_(i) * rng_.normal();
        if (gm_w_(i) != 0) gm_(i) = gm_phi_(i) * gm_(i) + gm_w_(i) * rng_.normal();
        else gm_(i) *= gm_phi_(i);
        noise_(i) = rw_(i) + gm_(i) + (white_(i) != 0 ? white_(i) * rng_.normal() : 0.0);
      }
    }
    deterministic(in, ctx, out_);
    out_ += noise_;
  }

 private:
  /// y = M x + b + NL(M x) + G f. Coefficient-wise products (lazyProduct): the matrices are a
  /// few channels wide, where the blocked matrix-vector kernel costs more than it saves.
  void deterministic(const Vec& x, const StageContext& ctx, Vec& y) const {
    y.noalias() = p_.M.lazyProduct(x);
    if (p_.nonlinearity != 0) {
      // Cubic error L·FS·u³, u = x/FS: zero slope at the origin, so the small-signal scale factor
      // (what a ±10 deg/s rate-table calibration measures, Table 3) is M's, and the deviation from
      // that straight line grows to L·FS at full scale (the data sheet's ±L %FS linearity).
      const double k = p_.nonlinearity * p_.full_scale;
      for (long i = 0; i < y.size(); ++i) {
        const double u = y(i) / p_.full_scale;
        y(i) += k * u * u * u;
      }
    }
    if (p_.bias.size()) y += p_.bias;
    if (p_.g_sensitivity.size()) y.noalias() += p_.g_sensitivity.lazyProduct(ctx.specific_force_B);
  }
  ErrorModelParams p_;
  Rng rng_;
  double T_ = 0;
  Vec rw_, gm_, gm_phi_, gm_w_, rw_step_, white_, noise_;
};

class Output final : public Stage {
 public:
  Output(const OutputParams& p, const TickClock& c) : p_(p) {
    period_ = period_ticks(p.period_s, c, "output");
    latency_ = period_ticks(p.latency_s, c, "output latency");
    if (latency_ > 0 && period_ == 0) throw std::invalid_argument("output: a latency needs an update period");
  }
  void initialise(const Vec& in, const StageContext&) override { out_ = map(in); queue_.clear(); }
  void step(Tick k, const Vec& in, const StageContext&) override {
    if (due(k)) {
      if (latency_ == 0) out_ = map(in);
      else queue_.emplace_back(k + latency_, map(in));  // sampled now, on the output later
    }
    while (!queue_.empty() && queue_.front().first <= k) { out_ = queue_.front().second; queue_.pop_front(); }
  }
  std::vector<std::pair<Tick, Tick>> events() const override {
    std::vector<std::pair<Tick, Tick>> e;
    if (period_ > 0) e.emplace_back(period_, 0);
    if (latency_ % std::max<Tick>(period_, 1) != 0) e.emplace_back(period_, latency_ % period_);
    return e;
  }

 private:
  Vec map(const Vec& x) const {
    Vec y(x.size());
    for (long i = 0; i < x.size(); ++i) {
      double v = x(i);
      if (p_.saturation > 0) v = std::clamp(v, -p_.saturation, p_.saturation);
      v = quantize(p_.quantizer, v);
      if (p_.dac_V_per_unit.size()) v = v * p_.dac_V_per_unit(i) + (p_.dac_offset_V.size() ? p_.dac_offset_V(i) : 0.0);
      y(i) = v;
    }
    return y;
  }
  OutputParams p_;
  Tick latency_ = 0;
  std::deque<std::pair<Tick, Vec>> queue_;
};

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

 private:
  AnalogParams p_;
  Rng rng_;
  double sigma_ = 0;
  Mat Phi_, A_;
  Vec Gam_, B_;
  RowVec C_;
  std::vector<Vec> x_;
};

class Serial final : public Stage {
 public:
  Serial(const SerialParams& p, const TickClock& c) : p_(p) {
    delay_ = c.nearest(p.bytes_per_frame * p.bits_per_byte / p.baud);
    if (delay_ <= 0) throw std::invalid_argument("serial: frame time is shorter than one tick");
    q_.lsb = p.lsb;
  }
  void initialise(const Vec& in, const StageContext&) override {
    out_ = in.unaryExpr([this](double v) { return quantize(q_, v); });
    queue_.clear();
    last_in_ = out_;
  }
  void step(Tick k, const Vec& in, const StageContext&) override {
    // A new value upstream starts a frame; it arrives delay_ ticks later.
    if (in != last_in_) {
      last_in_ = in;
      queue_.emplace_back(k + delay_, in.unaryExpr([this](double v) { return quantize(q_, v); }));
    }
    while (!queue_.empty() && queue_.front().first <= k) { out_ = queue_.front().second; queue_.pop_front(); }
  }
  std::vector<std::pair<Tick, Tick>> events() const override { return {}; }
  Tick latency() const override { return delay_; }

 private:
  SerialParams p_;
  QuantizerParams q_;
  Tick delay_ = 0;
  Vec last_in_;
  std::deque<std::pair<Tick, Vec>> queue_;
};

class ComputerInput final : public Stage {
 public:
  explicit ComputerInput(const ComputerInputParams& p) : p_(p) {
    if (p.adc_bits > 0) adc_ = quantizer_from_bits(p.adc_bits, p.adc_range_V, Coding::twos_complement, Rounding::nearest);
  }
  void initialise(const Vec& in, const StageContext&) override { out_ = map(in); }
  void step(Tick, const Vec& in, const StageContext&) override { out_ = map(in); }

 private:
  Vec map(const Vec& v) const {
    Vec a = v;
    if (p_.adc_bits > 0)
      for (long i = 0; i < a.size(); ++i) a(i) = quantize(adc_, std::clamp(a(i), -p_.adc_range_V, p_.adc_range_V));
    if (p_.offset.size()) a -= p_.offset;
    return p_.C.size() ? Vec(p_.C.lazyProduct(a)) : a;
  }
  ComputerInputParams p_;
  QuantizerParams adc_;
};

}  // namespace

double quantize(const QuantizerParams& q, double x) {
  if (!(q.lsb > 0)) return x;
  double n = x / q.lsb;
  n = q.rounding == Rounding::nearest ? std::round(n) : std::trunc(n);
  double v = n * q.lsb;
  if (q.highest > q.lowest) v = std::clamp(v, q.lowest, q.highest);
  return v;
}

QuantizerParams quantizer_from_bits(int bits, double range, Coding coding, Rounding rounding) {
  if (bits < 2 || bits > 52) throw std::invalid_argument("quantizer: bits must be 2..52");
  QuantizerParams q;
  // Both codings give 2^(bits−1) steps per side of the range: LSB = range / 2^(bits−1) (memo sec.
  // 3.3 (1): 8 bits with 7 of magnitude over ±100 deg/s is about 0.78 deg/s).
  q.lsb = range / std::ldexp(1.0, bits - 1);
  q.range = range;
  q.bits = bits;
  q.coding = coding;
  q.rounding = rounding;
  const double top = (std::ldexp(1.0, bits - 1) - 1) * q.lsb;
  q.highest = top;
  q.lowest = coding == Coding::sign_magnitude ? -top : -std::ldexp(1.0, bits - 1) * q.lsb;
  return q;
}

QuantizerParams quantizer_from_lsb(double lsb, double range, Rounding rounding) {
  QuantizerParams q;
  q.lsb = lsb;
  q.rounding = rounding;
  if (range > 0) { q.highest = range; q.lowest = -range; }
  return q;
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

double fog_sagnac_scale(const FogParams& p) {
  return 4 * M_PI * p.fiber_length_m * p.coil_radius_m / (kC * p.wavelength_m);
}

FogHarmonics fog_harmonics(const FogParams& p, double rate) {
  // Lock-in on the sampled detector waveform over one modulation period:
  //   S1 = (2/N) Σ I(t_j) cos(p t_j) = P0 J1(2 m_p) sin Δθ,  S2 = (2/N) Σ I(t_j) cos(2 p t_j) = −P0 J2(2 m_p) cos Δθ.
  const double dtheta = fog_sagnac_scale(p) * rate;
  const int N = p.samples_per_period;
  double s1 = 0, s2 = 0;
  for (int j = 0; j < N; ++j) {
    const double ph = 2 * M_PI * j / N;  // p t_j
    const double I = 0.5 * p.source_power_W * (1 + std::cos(2 * p.modulation_depth_rad * std::cos(ph) - dtheta));
    s1 += I * std::cos(ph);
    s2 += I * std::cos(2 * ph);
  }
  return {2 * s1 / N, 2 * s2 / N};
}

double fog_demodulate(const FogParams& p, const FogHarmonics& h) {
  const double z = 2 * p.modulation_depth_rad;
  const double sin_part = h.s1 / bessel_j(1, z), cos_part = -h.s2 / bessel_j(2, z);
  return std::atan2(sin_part, cos_part) / fog_sagnac_scale(p);
}

FogLockIn::FogLockIn(const FogParams& p) {
  K_ = fog_sagnac_scale(p);
  const int N = p.samples_per_period;
  const double P0 = p.source_power_W;
  // S1 = (2/N) Σ (P0/2)(1 + cos(a_j − Δθ)) cos ph_j, S2 likewise with cos 2ph_j.
  for (int j = 0; j < N; ++j) {
    const double ph = 2 * M_PI * j / N;
    const double a = 2 * p.modulation_depth_rad * std::cos(ph);
    const double w1 = P0 * std::cos(ph) / N, w2 = P0 * std::cos(2 * ph) / N;
    c1_[0] += w1; c1_[1] += w1 * std::cos(a); c1_[2] += w1 * std::sin(a);
    c2_[0] += w2; c2_[1] += w2 * std::cos(a); c2_[2] += w2 * std::sin(a);
  }
  const double z = 2 * p.modulation_depth_rad;
  J1_ = bessel_j(1, z);
  J2_ = bessel_j(2, z);
}

FogHarmonics FogLockIn::harmonics(double rate) const {
  const double d = K_ * rate, c = std::cos(d), s = std::sin(d);
  return {c1_[0] + c1_[1] * c + c1_[2] * s, c2_[0] + c2_[1] * c + c2_[2] * s};
}

double FogLockIn::demodulate(const FogHarmonics& h) const {
  return std::atan2(h.s1 / J1_, -h.s2 / J2_) / K_;
}

std::unique_ptr<Stage> make_stage(const StageParams& sp, const TickClock& clock, std::uint64_t seed) {
  return std::visit(
      [&](const auto& p) -> std::unique_ptr<Stage> {
        using T = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<T, IdealParams>) return std::make_unique<Ideal>();
        else if constexpr (std::is_same_v<T, FogParams>) return std::make_unique<Fog>(p, clock, seed);
        else if constexpr (std::is_same_v<T, ErrorModelParams>) return std::make_unique<ErrorModel>(p, clock, seed);
        else if constexpr (std::is_same_v<T, OutputParams>) return std::make_unique<Output>(p, clock);
        else if constexpr (std::is_same_v<T, AnalogParams>) return std::make_unique<Analog>(p, clock, seed);
        else if constexpr (std::is_same_v<T, SerialParams>) return std::make_unique<Serial>(p, clock);
        else return std::make_unique<ComputerInput>(p);
      },
      sp);
}

}  // namespace wtsim::models::sensors
