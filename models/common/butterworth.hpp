#pragma once
// The one digital Butterworth design: an even-order filter as a cascade of second-order sections
// by the bilinear transform, prewarped so the −3 dB point falls at f. The metrics' band-pass and
// identification's zero-phase low-pass both take their sections from here.
#include <cmath>
#include <stdexcept>
#include <vector>

namespace wtsim {

/// One section, H(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²).
struct Biquad {
  double b0, b1, b2, a1, a2;
};

enum class Pass { low, high };

/// Sections of an order-n Butterworth (n even) at f [Hz], sampled at fs [Hz]. The analog poles
/// s_k = ω_c exp(jπ(2k + n − 1)/(2n)) pair into sections s² + 2ζ_k ω_c s + ω_c² with
/// ζ_k = cos((2k − 1)π/(2n)); s = (2/T)(z − 1)/(z + 1) with ω_c = (2/T) tan(π f/fs), K = tan(π f/fs):
///   low:  (K² + 2K² z⁻¹ + K² z⁻²) / N,   high: (1 − 2 z⁻¹ + z⁻²) / N,
///   N = 1 + 2ζK + K²,  a1 = 2(K² − 1)/N,  a2 = (1 − 2ζK + K²)/N.
inline std::vector<Biquad> butterworth_biquads(int order, double f_hz, double fs_hz, Pass pass) {
  if (order < 2 || order % 2 != 0) throw std::invalid_argument("butterworth_biquads: the order must be even");
  const double K = std::tan(M_PI * f_hz / fs_hz);
  std::vector<Biquad> s;
  for (int k = 1; 2 * k <= order; ++k) {
    const double two_zeta = 2 * std::cos(M_PI * (2 * k - 1) / (2.0 * order));
    const double norm = 1.0 / (1 + two_zeta * K + K * K);  // 1/N
    Biquad b;
    if (pass == Pass::high) { b.b0 = norm; b.b1 = -2 * norm; b.b2 = norm; }
    else { b.b0 = K * K * norm; b.b1 = 2 * b.b0; b.b2 = b.b0; }
    b.a1 = 2 * (K * K - 1) * norm;
    b.a2 = (1 - two_zeta * K + K * K) * norm;
    s.push_back(b);
  }
  return s;
}

}  // namespace wtsim
