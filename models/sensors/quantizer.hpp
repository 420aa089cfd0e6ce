#pragma once
// The quantiser shared by the output, serial and computer-input stages (and the tests).
#include <algorithm>
#include <cmath>

namespace wtsim::models::sensors {

enum class Coding { twos_complement, sign_magnitude };
enum class Rounding { nearest, truncate };

struct QuantizerParams {
  double lsb = 0;  ///< [signal unit] 0: no quantisation
  int levels_half = 0;  ///< magnitude codes on each side: 2^(bits−1) − 1 (sign-magnitude) ...
  Coding coding = Coding::twos_complement;
  Rounding rounding = Rounding::nearest;
  double lowest = 0, highest = 0;  ///< [signal unit] representable extremes (from bits)
  double range = 0;     ///< [signal unit] the ± range the bits span (0: given by an LSB)
  int bits = 0;         ///< word length (0: given by an LSB)
};

/// Inline: every stage's step calls it per channel (a call across files cost 2 % of a run).
inline double quantize(const QuantizerParams& q, double x) {
  if (!(q.lsb > 0)) return x;
  double n = x / q.lsb;
  n = q.rounding == Rounding::nearest ? std::round(n) : std::trunc(n);
  double v = n * q.lsb;
  if (q.highest > q.lowest) v = std::clamp(v, q.lowest, q.highest);
  return v;
}
QuantizerParams quantizer_from_bits(int bits, double range, Coding coding, Rounding rounding);
QuantizerParams quantizer_from_lsb(double lsb, double range, Rounding rounding);

}  // namespace wtsim::models::sensors
