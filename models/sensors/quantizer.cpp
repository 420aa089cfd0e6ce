#include "models/sensors/quantizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wtsim::models::sensors {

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

}  // namespace wtsim::models::sensors
