// Orthogonal phase-optimised multisine (`input: multisine`; Morelli, "Multiple input design for
// real-time parameter estimation in the frequency domain", AIAA 2003-5426): each surface flies a
// sum of equal-amplitude harmonics of f0 = 1/T over one period T = input_duration_s,
//   u_j(t) = a_j Σ_{k ∈ K_j} cos(2π k f0 t + φ_k),
// with the harmonics inside band_hz dealt out to the surfaces in turn (surface 1 takes the 1st,
// (m+1)th, ... of the chosen ones), so the sets are disjoint and the signals are orthogonal over
// T; each still covers the whole band. Phases: Schroeder's for a flat spectrum,
//   φ_i = −π i (i − 1) / M,   i = 1..M (Schroeder, IEEE Trans. IT-16, 1970),
// then peak clipping and phase re-fit (clip the signal at a fraction of its peak, take the phases
// of the clipped signal's Fourier coefficients at the surface's harmonics, amplitudes equal
// again), keeping the phases of the lowest peak factor met. a_j makes the peak over the
// continuous signal |A| (located on a fine grid and refined by Newton's method on u' = 0).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "controllers/inputs.hpp"
#include "models/common/units.hpp"

namespace wtsim::controllers {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr int kRefitIterations = 60;   // clip/re-fit passes; the peak factor levels off by ~30
constexpr double kClipFraction = 0.9;  // clip at this fraction of the current peak

/// Σ cos(2π k t/T + φ_k) and its first two t-derivatives, unit amplitudes.
void sum_of_cosines(const std::vector<int>& k, const std::vector<double>& ph, double T, double t, double& u,
                    double& du, double& d2u) {
  u = du = d2u = 0;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const double w = kTwoPi * k[i] / T;
    const double arg = w * t + ph[i];
    const double c = std::cos(arg), s = std::sin(arg);
    u += c;
    du -= w * s;
    d2u -= w * w * c;
  }
}

/// Samples per period for the phase fit: enough for the highest harmonic (>= 16 per cycle), and
/// at least 1024.
std::size_t grid_size(const std::vector<int>& k) { return std::max<std::size_t>(1024, 16 * std::size_t(k.back()) + 16); }

std::vector<double> sampled(const std::vector<int>& k, const std::vector<double>& ph, std::size_t n) {
  std::vector<double> u(n, 0.0);
  for (std::size_t i = 0; i < k.size(); ++i)
    for (std::size_t s = 0; s < n; ++s) u[s] += std::cos(kTwoPi * double(k[i]) * double(s) / double(n) + ph[i]);
  return u;
}

double peak_abs(const std::vector<double>& u) {
  double m = 0;
  for (double v : u) m = std::max(m, std::fabs(v));
  return m;
}

/// Peak clipping and phase re-fit from Schroeder's phases; returns the phases of the lowest
/// max|u| met (the rms is fixed by the equal amplitudes, Parseval: rms = √(M/2)).
std::vector<double> optimise_phases(const std::vector<int>& k) {
  const std::size_t M = k.size();
  std::vector<double> ph(M);
  for (std::size_t i = 0; i < M; ++i) ph[i] = -kPi * double(i + 1) * double(i) / double(M);
  const std::size_t n = grid_size(k);
  std::vector<double> best = ph;
  double best_peak = peak_abs(sampled(k, ph, n));
  for (int it = 0; it < kRefitIterations; ++it) {
    std::vector<double> u = sampled(k, ph, n);
    const double clip = kClipFraction * peak_abs(u);
    for (double& v : u) v = std::clamp(v, -clip, clip);
    // Phase of the clipped signal's DFT at each harmonic: Σ u_s e^{−i 2π k s/n} = C e^{iφ}.
    for (std::size_t i = 0; i < M; ++i) {
      double re = 0, im = 0;
      for (std::size_t s = 0; s < n; ++s) {
        const double a = kTwoPi * double(k[i]) * double(s) / double(n);
        re += u[s] * std::cos(a);
        im -= u[s] * std::sin(a);
      }
      ph[i] = std::atan2(im, re);
    }
    const double peak = peak_abs(sampled(k, ph, n));
    if (peak < best_peak) { best_peak = peak; best = ph; }
  }
  // Phases in (−π, π], the first harmonic's taken as given (a time shift is not a phase change
  // of the design).
  return best;
}

/// max |Σ cos(...)| over the continuous period: the grid's largest |u| samples refined by Newton
/// on u' = 0 (the grid has 16 points per cycle of the highest harmonic, so each local extremum is
/// bracketed closely enough for Newton to converge to it).
double continuous_peak(const std::vector<int>& k, const std::vector<double>& ph, double T) {
  const std::size_t n = grid_size(k);
  const std::vector<double> u = sampled(k, ph, n);
  double peak = peak_abs(u);
  for (std::size_t s = 0; s < n; ++s) {
    const double prev = std::fabs(u[(s + n - 1) % n]), next = std::fabs(u[(s + 1) % n]);
    if (std::fabs(u[s]) < prev || std::fabs(u[s]) < next || std::fabs(u[s]) < 0.8 * peak) continue;
    double t = T * double(s) / double(n);
    for (int i = 0; i < 20; ++i) {
      double v, dv, d2v;
      sum_of_cosines(k, ph, T, t, v, dv, d2v);
      if (d2v == 0) break;
      const double step = dv / d2v;
      t -= std::clamp(step, -T / double(n), T / double(n));
      if (std::fabs(step) < 1e-15 * T) break;
    }
    double v, dv, d2v;
    sum_of_cosines(k, ph, T, t, v, dv, d2v);
    peak = std::max(peak, std::fabs(v));
  }
  return peak;
}

constexpr const char* kSurfaceNames[3] = {"elevator", "aileron", "rudder"};

// Harmonics k f0 inside [lo, hi], k >= 1 (a relative tolerance so that a band edge written as a
// multiple of f0 counts).
constexpr double kEdgeTolerance = 1e-9;
long lowest_harmonic(double lo, double T) { return std::max(1L, static_cast<long>(std::ceil(lo * T - kEdgeTolerance))); }

// Shortest text that reads back as the same double (messages only).
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

long multisine_harmonics_in_band(double lo, double hi, double T) {
  const long k_hi = static_cast<long>(std::floor(hi * T + kEdgeTolerance));
  return std::max(0L, k_hi - lowest_harmonic(lo, T) + 1);
}

MultisineDesign design_multisine(const std::vector<int>& surfaces, double lo, double hi, int harmonics,
                                 double amplitude_rad, double T) {
  if (surfaces.empty()) throw std::invalid_argument("surfaces: at least one surface");
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    if (surfaces[i] < 0 || surfaces[i] > 2) throw std::invalid_argument("surfaces: elevator, aileron or rudder");
    for (std::size_t j = 0; j < i; ++j)
      if (surfaces[j] == surfaces[i]) throw std::invalid_argument("surfaces: each surface once");
  }
  if (!(T > 0) || !std::isfinite(T)) throw std::invalid_argument("input_duration_s: a positive duration");
  if (!(lo >= 0) || !(hi > lo) || !std::isfinite(hi)) throw std::invalid_argument("band_hz: [low, high] with 0 <= low < high");
  if (harmonics < 1) throw std::invalid_argument("harmonics: at least 1");
  if (!std::isfinite(amplitude_rad) || amplitude_rad == 0) throw std::invalid_argument("amplitude_deg: nonzero");
  const long k_lo = lowest_harmonic(lo, T);
  const long avail = multisine_harmonics_in_band(lo, hi, T);
  const long m = static_cast<long>(surfaces.size());
  const long need = m * harmonics;
  if (avail < need)
    throw std::invalid_argument("harmonics: at most " + std::to_string(avail / m) + " per surface over " + std::to_string(m) +
                                " surface(s): the band holds " + std::to_string(avail) + " harmonics of 1/input_duration_s (f0 = " +
                                std::to_string(1 / T) + " Hz), " + std::to_string(need) + " needed");
  // The `need` harmonics spread evenly over the available ones, dealt out to the surfaces in turn.
  MultisineDesign d;
  d.period_s = T;
  d.amplitude_rad = amplitude_rad;
  d.surfaces = surfaces;
  d.harmonics.assign(surfaces.size(), {});
  for (long i = 0; i < need; ++i) {
    const long pick = need == 1 ? 0 : std::lround(double(i) * double(avail - 1) / double(need - 1));
    d.harmonics[static_cast<std::size_t>(i % m)].push_back(static_cast<int>(k_lo + pick));
  }
  for (std::size_t j = 0; j < surfaces.size(); ++j) {
    const std::vector<int>& k = d.harmonics[j];
    d.phases.push_back(optimise_phases(k));
    const double peak = continuous_peak(k, d.phases[j], T);
    d.harmonic_amplitude.push_back(amplitude_rad / peak);
    d.peak_factor.push_back(peak / std::sqrt(0.5 * double(k.size())));  // rms of the unit sum: √(M/2)
  }
  return d;
}

double multisine_value(const MultisineDesign& d, std::size_t j, double t) {
  double u, du, d2u;
  sum_of_cosines(d.harmonics[j], d.phases[j], d.period_s, t, u, du, d2u);
  return d.harmonic_amplitude[j] * u;
}

double relative_peak_factor(const std::vector<double>& u) {
  if (u.empty()) return 0;
  double lo = u.front(), hi = u.front(), ss = 0;
  for (double v : u) { lo = std::min(lo, v); hi = std::max(hi, v); ss += v * v; }
  const double rms = std::sqrt(ss / double(u.size()));
  return rms > 0 ? (hi - lo) / (2 * std::sqrt(2.0) * rms) : 0;
}

Multisine::Multisine(MultisineDesign d, const TickClock& clk) : d_(std::move(d)), tick_s_(clk.tick_s) {
  Tick T = 0;
  if (!clk.to_ticks(d_.period_s, T) || T <= 0) throw std::invalid_argument("input_duration_s: a whole number of ticks");
  amplitude_ = d_.amplitude_rad;
  edges_ = {0, T};
}

Eigen::Vector3d Multisine::increments(Tick t, int) const {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (t < 0 || t >= edges_.back()) return v;
  const double ts = double(t) * tick_s_;
  const double A = std::fabs(amplitude_);
  for (std::size_t j = 0; j < d_.surfaces.size(); ++j)
    // The clamp only absorbs the last bits of rounding of the located peak.
    v(d_.surfaces[j]) = std::clamp(multisine_value(d_, j, ts), -A, A);
  return v;
}

std::shared_ptr<const InputSignal> read_multisine(ParamReader& keys) {
  // Every key first (the config's list of case keys is found by running this reader).
  const std::vector<std::string> names =
      keys.choice_list("surfaces", {"elevator", "aileron", "rudder"}, 1, 3);
  const std::vector<double> band = keys.num_list("band_hz", 2, 2, Range::closed(0.0, 500.0));
  const std::int64_t n = keys.integer("harmonics", 1, 1000);
  const double A = keys.num("amplitude_deg", Range::closed(-30.0, 30.0)) * units::kRadPerDeg;
  const Duration T = keys.duration("input_duration_s", 1);
  if (A == 0) keys.fail("amplitude_deg", "a nonzero amplitude", "0");
  if (!(band[1] > band[0]))
    keys.fail("band_hz", "[low, high] with low < high", "[" + num(band[0]) + ", " + num(band[1]) + "]");
  std::vector<int> surfaces;
  for (const auto& s : names)
    for (int i = 0; i < 3; ++i)
      if (s == kSurfaceNames[i]) surfaces.push_back(i);
  const long avail = multisine_harmonics_in_band(band[0], band[1], T.s);
  const long m = static_cast<long>(surfaces.size());
  if (avail < n * m)
    keys.fail("harmonics", "at most " + std::to_string(avail / m) + " per surface (band_hz [" + num(band[0]) + ", " +
                               num(band[1]) + "] holds " + std::to_string(avail) + " harmonics of 1/input_duration_s = " +
                               num(1 / T.s) + " Hz, shared by " + std::to_string(m) + " surface(s))",
              std::to_string(n));
  MultisineDesign d = design_multisine(surfaces, band[0], band[1], static_cast<int>(n), A, T.s);
  return std::make_shared<Multisine>(std::move(d), keys.clock());
}

}  // namespace wtsim::controllers
