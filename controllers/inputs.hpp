#pragma once
// Test-input signals of the control-surface response tests (TM-705 sec. 3.2, fig. 17, Table 4):
// doublet, 3211 and M-sequence (maximum-length binary sequence), each a train of constant levels
// ±A whose edges fall exactly on the integer tick clock.
//
//   doublet : +A for w, −A for w                         (2 w in all)
//   3211    : +A for 3w, −A for 2w, +A for w, −A for w    (7 w in all)
//   mseq    : one period of an n-bit LFSR m-sequence, each bit one w; bit 1 → +A, bit 0 → −A
//             ((2^n − 1) w in all)
//
// A negative amplitude flips the whole signal (Table 4: "−4.0" starts with the negative pulse).
// Before start_tick and from end_tick on the signal is 0. The register length n is not given by
// the seed (SEED-DIGEST sec. 6, *assumed*); the default of 5 bits gives 31 bits per period.
//
// Config (YAML keys, converted to these fields by the loader): shape: doublet|3211|mseq,
// amplitude_deg, pulse_width_s, start_s, mseq: {register_bits, initial_state}.
#include <cstdint>
#include <string_view>
#include <vector>

#include "models/common/ticks.hpp"

namespace wtsim::controllers {

enum class InputShape { doublet, s3211, mseq };

/// "doublet", "3211", "mseq".
const char* to_string(InputShape);
/// Inverse of to_string; returns false (and leaves `out` alone) for any other text.
bool parse_input_shape(std::string_view text, InputShape& out);

struct MseqParams {
  int register_bits = 5;             ///< [-] LFSR length n, 2..31 (seed silent: *assumed*)
  std::uint32_t initial_state = 1;   ///< [-] register contents at the first bit; nonzero, < 2^n
};

struct InputParams {
  InputShape shape = InputShape::doublet;
  double amplitude_rad = 0.0;  ///< [rad] signed, nonzero; negative flips the whole signal
  Tick pulse_ticks = 0;        ///< [tick] pulse width (unit width w), > 0
  Tick start_tick = 0;         ///< [tick] first edge, >= 0
  MseqParams mseq;             ///< used only when shape == mseq
};

/// Feedback polynomial p(x) of the built-in n-bit table as a bit mask: bit k set ⇔ the
/// coefficient of x^k is 1 (so bit n and bit 0 are always set). Throws std::invalid_argument for
/// n outside 2..31.
std::uint32_t mseq_polynomial(int register_bits);

/// Fibonacci LFSR generating the m-sequence a_0, a_1, … of mseq_polynomial(n).
/// The register holds the n most recent future bits a_i … a_{i+n−1}, a_i in bit 0; one step outputs
/// a_i and shifts in a_{i+n} = XOR of a_{i+k} over the lower terms x^k of p(x) (the linear
/// recurrence whose characteristic polynomial is p). Hence the first n output bits are the bits of
/// initial_state, least significant first.
class Lfsr {
 public:
  explicit Lfsr(const MseqParams&);  ///< validates like mseq_bits
  std::uint8_t step();                ///< returns the next bit (0/1) and advances
  std::uint32_t state() const { return state_; }
  int register_bits() const { return n_; }

 private:
  int n_;
  std::uint32_t taps_;   // lower terms of p(x) (p without x^n)
  std::uint32_t state_;
};

/// One period (2^n − 1 bits, values 0/1) of the maximum-length sequence of the n-bit Fibonacci LFSR
/// above, starting from initial_state. Memory is 2^n bytes (n = 31 needs 2 GiB; the wind-tunnel
/// cases use n of about 5..10). Throws std::invalid_argument for n outside 2..31 or a zero or
/// out-of-range initial state.
std::vector<std::uint8_t> mseq_bits(const MseqParams&);

/// A test-input signal: piecewise-constant levels between precomputed edges on the tick clock.
class TestSignal {
 public:
  /// Validates (std::invalid_argument naming the offending field) and precomputes the edges.
  explicit TestSignal(const InputParams&);

  /// [rad] the level holding on [edge_k, edge_{k+1}); 0 before start_tick and at/after end_tick.
  /// O(log edges).
  double value(Tick t) const;
  /// [tick] tick at which the signal returns to 0 (the last edge).
  Tick end_tick() const { return edges_.back(); }
  /// Every tick where the level changes (start, internal edges, end), ascending, no duplicates:
  /// a run of equal M-sequence bits has no edge inside it.
  const std::vector<Tick>& edge_ticks() const { return edges_; }
  const InputParams& params() const { return params_; }

 private:
  InputParams params_;
  std::vector<Tick> edges_;     // size levels_.size() + 1
  std::vector<double> levels_;  // [rad] levels_[k] holds on [edges_[k], edges_[k+1])
};

}  // namespace wtsim::controllers
