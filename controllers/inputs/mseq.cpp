// M-sequence input (TM-705 Table 4): one period of a maximum-length binary sequence from an
// n-bit LFSR, each bit one pulse width w; bit 1 → +A, bit 0 → −A.
#include <array>
#include <stdexcept>
#include <string>

#include "controllers/inputs.hpp"

namespace wtsim::controllers {

namespace {

constexpr std::uint32_t X(int k) { return std::uint32_t{1} << k; }

// Primitive feedback polynomials p(x), n = 2..31, from the standard maximal-length tap table of
// P. Alfke, "Efficient Shift Registers, LFSR Counters, and Long Pseudo-Random Sequence Generators",
// Xilinx XAPP052 (1996), Table 3 (taps n,k ↔ x^n + x^k + 1; trinomials where one exists, else
// pentanomials); n = 2 is the only primitive quadratic. inputs_test checks that every entry is
// primitive (the order of x mod p is 2^n − 1) and, for n ≤ 20, that the register really cycles
// through all 2^n − 1 nonzero states.
constexpr std::array<std::uint32_t, 32> kPolynomials = {
    0,
    0,
    X(2) | X(1) | X(0),
    X(3) | X(2) | X(0),
    X(4) | X(3) | X(0),
    X(5) | X(3) | X(0),
    X(6) | X(5) | X(0),
    X(7) | X(6) | X(0),
    X(8) | X(6) | X(5) | X(4) | X(0),
    X(9) | X(5) | X(0),
    X(10) | X(7) | X(0),
    X(11) | X(9) | X(0),
    X(12) | X(6) | X(4) | X(1) | X(0),
    X(13) | X(4) | X(3) | X(1) | X(0),
    X(14) | X(5) | X(3) | X(1) | X(0),
    X(15) | X(14) | X(0),
    X(16) | X(15) | X(13) | X(4) | X(0),
    X(17) | X(14) | X(0),
    X(18) | X(11) | X(0),
    X(19) | X(6) | X(2) | X(1) | X(0),
    X(20) | X(17) | X(0),
    X(21) | X(19) | X(0),
    X(22) | X(21) | X(0),
    X(23) | X(18) | X(0),
    X(24) | X(23) | X(22) | X(17) | X(0),
    X(25) | X(22) | X(0),
    X(26) | X(6) | X(2) | X(1) | X(0),
    X(27) | X(5) | X(2) | X(1) | X(0),
    X(28) | X(25) | X(0),
    X(29) | X(27) | X(0),
    X(30) | X(6) | X(4) | X(1) | X(0),
    X(31) | X(28) | X(0),
};

constexpr int kMinBits = 2;
constexpr int kMaxBits = 31;

void check_register_bits(int n) {
  if (n < kMinBits || n > kMaxBits) {
    throw std::invalid_argument("mseq.register_bits must be in " + std::to_string(kMinBits) + ".." +
                                std::to_string(kMaxBits) + " (got " + std::to_string(n) + ")");
  }
}

void check_mseq(const MseqParams& p) {
  check_register_bits(p.register_bits);
  const std::uint64_t limit = std::uint64_t{1} << p.register_bits;
  if (p.initial_state == 0 || p.initial_state >= limit) {
    // The all-zero state is the LFSR's fixed point: it would emit zeros forever.
    throw std::invalid_argument("mseq.initial_state must be nonzero and < 2^" +
                                std::to_string(p.register_bits) + " = " + std::to_string(limit) +
                                " (got " + std::to_string(p.initial_state) + ")");
  }
}

std::uint32_t parity(std::uint32_t v) {
  v ^= v >> 16;
  v ^= v >> 8;
  v ^= v >> 4;
  v ^= v >> 2;
  v ^= v >> 1;
  return v & 1u;
}

}  // namespace

std::uint32_t mseq_polynomial(int register_bits) {
  check_register_bits(register_bits);
  return kPolynomials[static_cast<std::size_t>(register_bits)];
}

Lfsr::Lfsr(const MseqParams& p) {
  check_mseq(p);
  n_ = p.register_bits;
  taps_ = kPolynomials[static_cast<std::size_t>(n_)] & ~X(n_);
  state_ = p.initial_state;
}

std::uint8_t Lfsr::step() {
  const std::uint32_t out = state_ & 1u;
  const std::uint32_t feedback = parity(state_ & taps_);  // a_{i+n} = Σ_k c_k a_{i+k} (mod 2)
  state_ = (state_ >> 1) | (feedback << (n_ - 1));
  return static_cast<std::uint8_t>(out);
}

std::vector<std::uint8_t> mseq_bits(const MseqParams& p) {
  Lfsr lfsr(p);
  const std::size_t period = (std::size_t{1} << p.register_bits) - 1;
  std::vector<std::uint8_t> bits(period);
  for (auto& b : bits) b = lfsr.step();
  return bits;
}

std::vector<PulseRun> mseq_runs(const MseqParams& p) {
  Lfsr lfsr(p);  // validates register_bits and initial_state
  const std::int64_t period = (std::int64_t{1} << p.register_bits) - 1;
  std::vector<PulseRun> runs;
  for (std::int64_t i = 0; i < period; ++i) {
    const int sign = lfsr.step() ? +1 : -1;
    if (!runs.empty() && runs.back().sign == sign) {
      ++runs.back().widths;  // equal bits merge: no edge inside a run
    } else {
      runs.push_back({1, sign});
    }
  }
  return runs;
}

std::shared_ptr<const InputSignal> read_mseq(ParamReader& keys) {
  const PulseKeys k = read_pulse_keys(keys);
  MseqParams m;
  const auto mm = keys.map("mseq");
  m.register_bits = static_cast<int>(mm->integer("register_bits", 2, 20));
  m.initial_state = static_cast<std::uint32_t>(mm->integer("initial_state", 1, (std::int64_t{1} << m.register_bits) - 1));
  mm->done();
  return std::make_shared<PulseTrain>(mseq_runs(m), k.amplitude_rad, k.width.ticks, k.width.s);
}

}  // namespace wtsim::controllers
