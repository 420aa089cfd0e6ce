// Test-input signals of TM-705 fig. 17 / Table 4, and the m-sequence generator behind the
// M-sequence input. Every expectation is derived by hand or from a textbook property of
// maximum-length sequences (Golomb's postulates), never by re-running the implementation.
#include "controllers/inputs.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace wtsim::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;  // [rad/deg]

// The seed's time base: 1 µs ticks. Hand conversion: t [s] / 1e-6 s = ticks.
Tick ticks(double seconds) {
  Tick out = 0;
  EXPECT_TRUE((TickClock{1e-6}.to_ticks(seconds, out))) << seconds << " s is not whole ticks";
  return out;
}

enum class Shape { doublet, s3211, mseq };

struct Params {
  Shape shape = Shape::doublet;
  double amplitude_rad = 0;
  Tick pulse_ticks = 0;
  Tick start_tick = 0;
  MseqParams mseq;
};

Params make(Shape shape, double amplitude_deg, double width_s, double start_s) {
  Params p;
  p.shape = shape;
  p.amplitude_rad = amplitude_deg * kDeg;
  p.pulse_ticks = ticks(width_s);
  p.start_tick = ticks(start_s);
  return p;
}

/// The signal as the engine places it on the run's clock (pulse width in s at 1 µs ticks).
ScheduledInput build(const Params& p) {
  const std::vector<PulseRun> runs = p.shape == Shape::doublet ? doublet_runs()
                                   : p.shape == Shape::s3211   ? s3211_runs()
                                                               : mseq_runs(p.mseq);
  return ScheduledInput(std::make_shared<PulseTrain>(runs, p.amplitude_rad, p.pulse_ticks, p.pulse_ticks * 1e-6),
                        p.start_tick);
}

// --- doublet and 3211 -------------------------------------------------------------------------

TEST(InputSignal, DoubletCase19_01) {
  // #19-01: elevator doublet, A = +4 deg, w = 0.55 s = 550000 ticks; start 0.9 s = 900000 ticks
  // (the start of fig. 18). Hand: +4 deg on [0.90, 1.45), −4 deg on [1.45, 2.00), 0 from 2.00 s.
  const ScheduledInput s = build(make(Shape::doublet, 4.0, 0.55, 0.9));
  EXPECT_EQ(s.edge_ticks(), (std::vector<Tick>{900000, 1450000, 2000000}));
  EXPECT_EQ(s.end_tick(), 2000000);
  EXPECT_EQ(s.value(0), 0.0);
  EXPECT_EQ(s.value(899999), 0.0);
  EXPECT_EQ(s.value(900000), 4.0 * kDeg);
  EXPECT_EQ(s.value(1449999), 4.0 * kDeg);
  EXPECT_EQ(s.value(1450000), -4.0 * kDeg);
  EXPECT_EQ(s.value(1999999), -4.0 * kDeg);
  EXPECT_EQ(s.value(2000000), 0.0);
  EXPECT_EQ(s.value(5000000), 0.0);
}

TEST(InputSignal, NegativeDoubletCase20_01StartsWithTheNegativePulse) {
  // #20-01: rudder doublet, A = −2 deg, w = 0.44 s = 440000 ticks, start 0 (assumed).
  // Hand: −2 deg on [0, 0.44), +2 deg on [0.44, 0.88), 0 from 0.88 s.
  const ScheduledInput s = build(make(Shape::doublet, -2.0, 0.44, 0.0));
  EXPECT_EQ(s.edge_ticks(), (std::vector<Tick>{0, 440000, 880000}));
  EXPECT_EQ(s.value(0), -2.0 * kDeg);
  EXPECT_EQ(s.value(439999), -2.0 * kDeg);
  EXPECT_EQ(s.value(440000), 2.0 * kDeg);
  EXPECT_EQ(s.value(880000), 0.0);
  EXPECT_EQ(s.value(-1), 0.0);
}

TEST(InputSignal, S3211Case19_03AsInFig18) {
  // #19-03 / fig. 18: elevator 3211, A = 3 deg, w = 0.30 s = 300000 ticks, start 0.9 s.
  // Hand: +3 on [0.9, 1.8) (3w), −3 on [1.8, 2.4) (2w), +3 on [2.4, 2.7) (w), −3 on [2.7, 3.0) (w).
  const ScheduledInput s = build(make(Shape::s3211, 3.0, 0.30, 0.9));
  EXPECT_EQ(s.edge_ticks(), (std::vector<Tick>{900000, 1800000, 2400000, 2700000, 3000000}));
  EXPECT_EQ(s.end_tick(), 3000000);
  const double a = 3.0 * kDeg;
  EXPECT_EQ(s.value(899999), 0.0);
  EXPECT_EQ(s.value(900000), a);
  EXPECT_EQ(s.value(1799999), a);
  EXPECT_EQ(s.value(1800000), -a);
  EXPECT_EQ(s.value(2399999), -a);
  EXPECT_EQ(s.value(2400000), a);
  EXPECT_EQ(s.value(2699999), a);
  EXPECT_EQ(s.value(2700000), -a);
  EXPECT_EQ(s.value(2999999), -a);
  EXPECT_EQ(s.value(3000000), 0.0);
}

TEST(InputSignal, S3211Case20_03Durations) {
  // #20-03: rudder 3211, A = 1.5 deg, w = 0.22 s = 220000 ticks, start 0.5 s (assumed).
  // Hand: durations 3w = 660000, 2w = 440000, w = 220000, w = 220000 ticks; total 7w = 1.54 s.
  const ScheduledInput s = build(make(Shape::s3211, 1.5, 0.22, 0.5));
  const auto& e = s.edge_ticks();
  ASSERT_EQ(e.size(), 5u);
  EXPECT_EQ(e[0], 500000);
  EXPECT_EQ(e[1] - e[0], 660000);
  EXPECT_EQ(e[2] - e[1], 440000);
  EXPECT_EQ(e[3] - e[2], 220000);
  EXPECT_EQ(e[4] - e[3], 220000);
  EXPECT_EQ(s.end_tick(), 500000 + 1540000);
}

TEST(InputSignal, NegativeAmplitudeFlipsTheWholeSignal) {
  // #19-04 is #19-03 with A = −3 deg: same edges, every level negated (Table 4, fig. 17).
  const ScheduledInput pos = build(make(Shape::s3211, 3.0, 0.30, 0.9));
  const ScheduledInput neg = build(make(Shape::s3211, -3.0, 0.30, 0.9));
  EXPECT_EQ(neg.edge_ticks(), pos.edge_ticks());
  EXPECT_EQ(neg.value(900000), -3.0 * kDeg);  // starts with the negative 3w pulse
  for (Tick t = 0; t <= 3100000; t += 1000) EXPECT_EQ(neg.value(t), -pos.value(t)) << "t = " << t;

  // Same for the M-sequence of #19-06 against #19-05.
  Params p = make(Shape::mseq, 2.0, 0.20, 0.0);
  const ScheduledInput mpos = build(p);
  p.amplitude_rad = -p.amplitude_rad;
  const ScheduledInput mneg = build(p);
  EXPECT_EQ(mneg.edge_ticks(), mpos.edge_ticks());
  for (Tick t = 0; t <= mpos.end_tick(); t += 50000) EXPECT_EQ(mneg.value(t), -mpos.value(t));
}

// --- M-sequence input -------------------------------------------------------------------------

TEST(InputSignal, MseqThreeBitsByHand) {
  // n = 3, p(x) = x^3 + x^2 + 1 ⇒ recurrence a_{i+3} = a_{i+2} ⊕ a_i. initial_state = 1 puts
  // (a0, a1, a2) = (1, 0, 0). Then a3 = 0⊕1 = 1, a4 = a3⊕a1 = 1, a5 = a4⊕a2 = 1, a6 = a5⊕a3 = 0,
  // and a7 = a6⊕a4 = 1 = a0: one period is 1 0 0 1 1 1 0.
  MseqParams m;
  m.register_bits = 3;
  m.initial_state = 1;
  EXPECT_EQ(mseq_bits(m), (std::vector<std::uint8_t>{1, 0, 0, 1, 1, 1, 0}));

  // #19-05 levels: A = 2 deg, w = 0.2 s = 200000 ticks, start 0. Runs 1 | 00 | 111 | 0 give
  // edges at 0, 1w, 3w, 6w and the end at 7w, levels +A, −A, +A, −A.
  Params p = make(Shape::mseq, 2.0, 0.20, 0.0);
  p.mseq = m;
  const ScheduledInput s = build(p);
  EXPECT_EQ(s.edge_ticks(), (std::vector<Tick>{0, 200000, 600000, 1200000, 1400000}));
  EXPECT_EQ(s.value(0), 2.0 * kDeg);
  EXPECT_EQ(s.value(200000), -2.0 * kDeg);
  EXPECT_EQ(s.value(599999), -2.0 * kDeg);
  EXPECT_EQ(s.value(600000), 2.0 * kDeg);
  EXPECT_EQ(s.value(1200000), -2.0 * kDeg);
  EXPECT_EQ(s.value(1400000), 0.0);
}

TEST(InputSignal, MseqEachBitIsOnePulseWidth) {
  // #19-05 with the default 5-bit register: 31 bits of 0.2 s = 6.2 s after start 0.9 s.
  const ScheduledInput s = build(make(Shape::mseq, 2.0, 0.20, 0.9));
  const std::vector<std::uint8_t> bits = mseq_bits(MseqParams{});
  ASSERT_EQ(bits.size(), 31u);
  const Tick w = 200000, t0 = 900000;
  EXPECT_EQ(s.end_tick(), t0 + 31 * w);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    const double level = bits[i] ? 2.0 * kDeg : -2.0 * kDeg;  // bit 1 → +A, bit 0 → −A
    const Tick b = t0 + static_cast<Tick>(i) * w;
    EXPECT_EQ(s.value(b), level) << "bit " << i;
    EXPECT_EQ(s.value(b + w - 1), level) << "bit " << i;
  }
  // Edges: start, one per bit change, end; strictly ascending; the level really changes at each.
  std::size_t changes = 0;
  for (std::size_t i = 1; i < bits.size(); ++i) changes += bits[i] != bits[i - 1];
  const auto& e = s.edge_ticks();
  ASSERT_EQ(e.size(), changes + 2);
  for (std::size_t k = 1; k < e.size(); ++k) {
    EXPECT_LT(e[k - 1], e[k]);
    EXPECT_EQ((e[k] - t0) % w, 0) << "edge " << k << " not on a bit boundary";
    EXPECT_NE(s.value(e[k] - 1), s.value(e[k])) << "edge " << k << " without a level change";
  }
}

// --- m-sequence properties --------------------------------------------------------------------

MseqParams mseq(int n, std::uint32_t state = 1) {
  MseqParams m;
  m.register_bits = n;
  m.initial_state = state;
  return m;
}

TEST(MseqBits, PeriodAndBalanceForN2To20) {
  // A maximum-length sequence of an n-bit register has period N = 2^n − 1 and holds exactly
  // 2^(n−1) ones (every nonzero n-bit state appears once; 2^(n−1) of them have a low bit of 1).
  for (int n = 2; n <= 20; ++n) {
    const auto bits = mseq_bits(mseq(n));
    const std::size_t N = (std::size_t{1} << n) - 1;
    ASSERT_EQ(bits.size(), N) << "n = " << n;
    std::size_t ones = 0;
    for (auto b : bits) ones += b;
    EXPECT_EQ(ones, std::size_t{1} << (n - 1)) << "n = " << n;
  }
}

TEST(MseqBits, RegisterCyclesThroughAllNonzeroStatesForN2To20) {
  // The listed polynomial is maximal for n iff the register, started anywhere nonzero, returns to
  // its start after exactly 2^n − 1 steps and not before. The emitted bits are mseq_bits.
  for (int n = 2; n <= 20; ++n) {
    const std::uint32_t start = 1;
    Lfsr lfsr(mseq(n, start));
    const auto bits = mseq_bits(mseq(n, start));
    const std::uint64_t N = (std::uint64_t{1} << n) - 1;
    std::uint64_t steps = 0;
    bool same = true;
    do {
      same = same && lfsr.step() == bits[steps];
      ++steps;
    } while (lfsr.state() != start && steps <= N);
    EXPECT_EQ(steps, N) << "n = " << n;
    EXPECT_TRUE(same) << "n = " << n;
  }
}

TEST(MseqBits, EveryNonzeroWindowAppearsOnce) {
  // Within one period (read cyclically) each nonzero n-bit window occurs exactly once.
  for (int n = 2; n <= 16; ++n) {
    const auto a = mseq_bits(mseq(n));
    const std::size_t N = a.size();
    std::vector<bool> seen(std::size_t{1} << n, false);
    for (std::size_t i = 0; i < N; ++i) {
      std::size_t w = 0;
      for (int k = 0; k < n; ++k) w = (w << 1) | a[(i + static_cast<std::size_t>(k)) % N];
      ASSERT_NE(w, 0u) << "n = " << n;
      ASSERT_FALSE(seen[w]) << "n = " << n << " window repeats at " << i;
      seen[w] = true;
    }
  }
}

// GF(2) polynomial arithmetic modulo p (degree n ≤ 31), for an independent primitivity check.
std::uint64_t mulmod(std::uint64_t a, std::uint64_t b, std::uint64_t p, int n) {
  std::uint64_t r = 0;
  while (b) {
    if (b & 1) r ^= a;
    b >>= 1;
    a <<= 1;
    if (a >> n) a ^= p;
  }
  return r;
}
std::uint64_t powmod_x(std::uint64_t e, std::uint64_t p, int n) {
  std::uint64_t result = 1, base = 2;  // base = the polynomial x
  while (e) {
    if (e & 1) result = mulmod(result, base, p, n);
    base = mulmod(base, base, p, n);
    e >>= 1;
  }
  return result;
}

// p of degree n with p(0) = 1 is primitive iff x has order N = 2^n − 1 modulo p, i.e. x^N ≡ 1 and
// x^(N/q) ≢ 1 for every prime q dividing N. (A reducible p has fewer than N units, so x could not
// reach order N.)
bool is_primitive(std::uint64_t p, int n) {
  const std::uint64_t N = (std::uint64_t{1} << n) - 1;
  if (powmod_x(N, p, n) != 1) return false;
  std::uint64_t rest = N;
  for (std::uint64_t q = 2; q * q <= rest; ++q) {
    if (rest % q) continue;
    while (rest % q == 0) rest /= q;
    if (powmod_x(N / q, p, n) == 1) return false;
  }
  return rest == 1 || powmod_x(N / rest, p, n) != 1;
}

TEST(MseqPolynomial, PrimitivityCheckItself) {
  // Controls for the check below: x^4 + x + 1 is primitive; x^4 + x^3 + x^2 + x + 1 is irreducible
  // but x^5 ≡ 1 (it divides x^5 − 1), so its register cycles with period 5; x^4 + 1 = (x + 1)^4.
  EXPECT_TRUE(is_primitive(0b10011, 4));
  EXPECT_FALSE(is_primitive(0b11111, 4));
  EXPECT_FALSE(is_primitive(0b10001, 4));
}

TEST(MseqPolynomial, EveryTableEntryIsPrimitiveForN2To31) {
  // Covers n = 21..31 too, whose periods are too long to cycle through in a unit test.
  for (int n = 2; n <= 31; ++n) {
    const std::uint64_t p = mseq_polynomial(n);
    ASSERT_EQ(p >> n, 1u) << "n = " << n << ": degree is not n";
    ASSERT_EQ(p & 1u, 1u) << "n = " << n << ": constant term missing";
    EXPECT_TRUE(is_primitive(p, n)) << "n = " << n;
  }
}

TEST(MseqBits, RunLengthDistribution) {
  // Golomb's run property, read cyclically over one period: one run of n ones, one run of n − 1
  // zeros, and for 1 ≤ k ≤ n − 2, 2^(n−k−2) runs of ones and as many of zeros of length k;
  // nothing else (2^(n−1) runs in all).
  for (int n = 2; n <= 16; ++n) {
    const auto a = mseq_bits(mseq(n));
    const std::size_t N = a.size();
    std::size_t first = 0;  // a run start: a bit differing from its cyclic predecessor
    while (a[first] == a[(first + N - 1) % N]) ++first;
    std::map<std::pair<int, int>, long> got;  // (bit, run length) → count
    std::size_t i = 0;
    while (i < N) {
      const int bit = a[(first + i) % N];
      int len = 0;
      while (i < N && a[(first + i) % N] == bit) {
        ++len;
        ++i;
      }
      ++got[{bit, len}];
    }
    std::map<std::pair<int, int>, long> want;
    want[{1, n}] = 1;
    want[{0, n - 1}] = 1;
    for (int k = 1; k <= n - 2; ++k) {
      want[{1, k}] = 1L << (n - k - 2);
      want[{0, k}] = 1L << (n - k - 2);
    }
    EXPECT_EQ(got, want) << "n = " << n;
  }
}

TEST(MseqBits, TwoValuedAutocorrelation) {
  // With s_i = 2 a_i − 1 ∈ {±1}, the periodic autocorrelation Σ_i s_i s_{i+τ} is N at τ = 0 and
  // −1 at every other lag (an m-sequence and its shift differ in 2^(n−1) places, agree in
  // 2^(n−1) − 1).
  for (int n : {2, 3, 4, 5, 7, 10}) {
    const auto a = mseq_bits(mseq(n));
    const std::size_t N = a.size();
    for (std::size_t tau = 0; tau < N; ++tau) {
      long r = 0;
      for (std::size_t i = 0; i < N; ++i) r += (2 * a[i] - 1) * (2 * a[(i + tau) % N] - 1);
      EXPECT_EQ(r, tau == 0 ? static_cast<long>(N) : -1L) << "n = " << n << ", lag " << tau;
    }
  }
}

TEST(MseqBits, ShiftAndAdd) {
  // The sum (XOR) of an m-sequence and a nonzero cyclic shift of itself is another cyclic shift.
  for (int n : {3, 4, 5, 6, 7}) {
    const auto a = mseq_bits(mseq(n));
    const std::size_t N = a.size();
    for (std::size_t tau = 1; tau < N; ++tau) {
      std::vector<std::uint8_t> c(N);
      for (std::size_t i = 0; i < N; ++i) c[i] = a[i] ^ a[(i + tau) % N];
      bool found = false;
      for (std::size_t s = 0; s < N && !found; ++s) {
        bool eq = true;
        for (std::size_t i = 0; i < N && eq; ++i) eq = c[i] == a[(i + s) % N];
        found = eq;
      }
      EXPECT_TRUE(found) << "n = " << n << ", lag " << tau;
    }
  }
}

TEST(MseqBits, OtherInitialStatesGiveCyclicShifts) {
  // Every nonzero state lies on the single cycle, so any start gives a rotation of the same
  // sequence, beginning where the state's bits (low bit first) appear in it.
  const int n = 5;
  const auto ref = mseq_bits(mseq(n, 1));
  const std::size_t N = ref.size();
  for (std::uint32_t s = 1; s < (1u << n); ++s) {
    const auto b = mseq_bits(mseq(n, s));
    for (int k = 0; k < n; ++k) EXPECT_EQ(b[static_cast<std::size_t>(k)], (s >> k) & 1u) << "state " << s;
    bool found = false;
    for (std::size_t r = 0; r < N && !found; ++r) {
      bool eq = true;
      for (std::size_t i = 0; i < N && eq; ++i) eq = b[i] == ref[(i + r) % N];
      found = eq;
    }
    EXPECT_TRUE(found) << "state " << s;
  }
}

// --- validation -------------------------------------------------------------------------------

TEST(InputSignal, RejectsInvalidParameters) {
  const Params good = make(Shape::doublet, 4.0, 0.55, 0.9);
  EXPECT_NO_THROW(build(good));

  Params p = good;
  p.pulse_ticks = 0;
  EXPECT_THROW(build(p), std::invalid_argument);
  p.pulse_ticks = -5;
  EXPECT_THROW(build(p), std::invalid_argument);

  p = good;
  p.amplitude_rad = 0.0;
  EXPECT_THROW(build(p), std::invalid_argument);
  p.amplitude_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(build(p), std::invalid_argument);

  p = good;
  p.start_tick = -1;
  EXPECT_THROW(build(p), std::invalid_argument);

  p = good;  // 7 w past a start near the end of the tick range overflows
  p.shape = Shape::s3211;
  p.start_tick = std::numeric_limits<Tick>::max() - 10;
  EXPECT_THROW(build(p), std::invalid_argument);

  p = good;
  p.shape = Shape::mseq;
  for (int n : {0, 1, 32, 100, -3}) {
    p.mseq.register_bits = n;
    EXPECT_THROW(build(p), std::invalid_argument) << "n = " << n;
    EXPECT_THROW(mseq_bits(p.mseq), std::invalid_argument) << "n = " << n;
    EXPECT_THROW(mseq_polynomial(n), std::invalid_argument) << "n = " << n;
  }
  p.mseq.register_bits = 5;
  p.mseq.initial_state = 0;
  EXPECT_THROW(build(p), std::invalid_argument);
  EXPECT_THROW(mseq_bits(p.mseq), std::invalid_argument);
  p.mseq.initial_state = 32;  // = 2^5: does not fit 5 bits
  EXPECT_THROW(mseq_bits(p.mseq), std::invalid_argument);
  p.mseq.initial_state = 31;
  EXPECT_NO_THROW(mseq_bits(p.mseq));
}

TEST(InputSignal, RejectionMessageNamesTheField) {
  Params p = make(Shape::mseq, 2.0, 0.2, 0.0);
  p.mseq.register_bits = 32;
  try {
    const ScheduledInput s = build(p);
    (void)s;
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("register_bits"), std::string::npos) << e.what();
  }
  p = make(Shape::doublet, 2.0, 0.2, 0.0);
  p.pulse_ticks = 0;
  try {
    const ScheduledInput s = build(p);
    (void)s;
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pulse_ticks"), std::string::npos) << e.what();
  }
}

TEST(InputTypes, NamesInTheConfigOrder) {
  // The config's `input:` names, as the loader's error message lists them; only the m-sequence
  // has a section of its own (mseq:, which case_defaults may supply).
  // The recorded command (file) and the multisine name their own surfaces; the multisine takes
  // an amplitude (each surface's peak), the file does not.
  const auto& t = input_types();
  ASSERT_EQ(t.size(), 5u);
  EXPECT_STREQ(t[0].name, "doublet");
  EXPECT_STREQ(t[1].name, "3211");
  EXPECT_STREQ(t[2].name, "mseq");
  EXPECT_STREQ(t[3].name, "file");
  EXPECT_EQ(t[0].section, nullptr);
  EXPECT_EQ(t[1].section, nullptr);
  EXPECT_STREQ(t[2].section, "mseq");
  EXPECT_EQ(t[3].section, nullptr);
  EXPECT_FALSE(t[0].own_surfaces);
  EXPECT_TRUE(t[3].own_surfaces);
  EXPECT_FALSE(t[3].takes_amplitude);
  EXPECT_STREQ(t[4].name, "multisine");
  EXPECT_EQ(t[4].section, nullptr);
  EXPECT_TRUE(t[4].own_surfaces);
  EXPECT_TRUE(t[4].takes_amplitude);
}

// The file  t_s,de_deg,dr_deg / 1.0,0,2 / 1.4,-1,0 / 2.0,0.5,-4  on 1 µs ticks.
RecordedCommand recorded(RecordedCommand::Interpolation how) {
  return RecordedCommand({ticks(1.0), ticks(1.4), ticks(2.0)},
                         {Eigen::Vector3d(0, 0, 2 * kDeg), Eigen::Vector3d(-1 * kDeg, 0, 0),
                          Eigen::Vector3d(0.5 * kDeg, 0, -4 * kDeg)},
                         {true, false, true}, how);
}

// hold: the last row at or before t; 0 before the first row and from the last row's time on.
TEST(RecordedCommand, HoldIsTheRowAtOrBefore) {
  const RecordedCommand c = recorded(RecordedCommand::Interpolation::hold);
  EXPECT_EQ(c.own_surface(), 0);  // de_deg comes first in δe, δa, δr order
  EXPECT_TRUE(c.on_run_clock());
  EXPECT_EQ(c.value(ticks(0.5)), 0.0);
  EXPECT_EQ(c.value(ticks(1.0)), 0.0);                     // row 1: de 0
  EXPECT_EQ(c.increments(ticks(1.0), 0)(2), 2 * kDeg);      // row 1: dr 2
  EXPECT_EQ(c.value(ticks(1.399999)), 0.0);                 // still row 1
  EXPECT_EQ(c.value(ticks(1.4)), -1 * kDeg);                // row 2 from its own time
  EXPECT_EQ(c.increments(ticks(1.7), 0)(2), 0.0);
  EXPECT_EQ(c.increments(ticks(1.7), 0)(1), 0.0);           // da not in the file
  EXPECT_EQ(c.value(ticks(2.0)), 0.0);                      // the last row ends the command
  EXPECT_EQ(c.breakpoints(), (std::vector<Tick>{ticks(1.0), ticks(1.4), ticks(2.0)}));
  EXPECT_EQ(c.amplitude_rad(), -1 * kDeg);                  // the largest |de|, signed
}

// linear: between rows (t0, v0), (t1, v1) the value is v0 + (v1 − v0)(t − t0)/(t1 − t0):
// de at 1.2 s is 0 + (−1 − 0)(0.2/0.4) = −0.5 deg; dr at 1.7 s is 0 + (−4 − 0)(0.3/0.6) = −2 deg.
TEST(RecordedCommand, LinearInterpolatesBetweenRows) {
  const RecordedCommand c = recorded(RecordedCommand::Interpolation::linear);
  EXPECT_NEAR(c.value(ticks(1.2)), -0.5 * kDeg, 1e-15);
  EXPECT_NEAR(c.increments(ticks(1.2), 0)(2), 1.0 * kDeg, 1e-15);  // 2 + (0 − 2)(0.5)
  EXPECT_NEAR(c.increments(ticks(1.7), 0)(2), -2.0 * kDeg, 1e-15);
  EXPECT_NEAR(c.value(ticks(1.7)), -0.25 * kDeg, 1e-15);            // −1 + (0.5 + 1)(0.5)
  EXPECT_EQ(c.value(ticks(1.4)), -1 * kDeg);                         // at a row: the row
  EXPECT_EQ(c.value(ticks(0.9)), 0.0);
  EXPECT_EQ(c.value(ticks(2.0)), 0.0);
}

// On the run's clock: scheduled from 1.2 s, the command is cut off before 1.2 s and not shifted;
// its edges are the start and the rows after it.
TEST(RecordedCommand, ScheduledOnTheRunsClock) {
  const auto c = std::make_shared<RecordedCommand>(recorded(RecordedCommand::Interpolation::hold));
  const ScheduledInput s(c, ticks(1.2));
  EXPECT_EQ(s.value(ticks(1.1)), 0.0);
  EXPECT_EQ(s.increments(ticks(1.1), 0)(2), 0.0);            // dr's row 1 is before the start
  EXPECT_EQ(s.increments(ticks(1.2), 0)(2), 2 * kDeg);       // from the start: row 1 held
  EXPECT_EQ(s.value(ticks(1.5)), -1 * kDeg);
  EXPECT_EQ(s.edge_ticks(), (std::vector<Tick>{ticks(1.2), ticks(1.4), ticks(2.0)}));
  EXPECT_EQ(s.end_tick(), ticks(2.0));
  EXPECT_THROW(ScheduledInput(c, ticks(2.0)), std::invalid_argument);  // nothing left to fly
}

TEST(RecordedCommand, RejectsAMalformedTable) {
  using I = RecordedCommand::Interpolation;
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  EXPECT_THROW(RecordedCommand({1}, {z}, {true, false, false}, I::hold), std::invalid_argument);
  EXPECT_THROW(RecordedCommand({2, 1}, {z, z}, {true, false, false}, I::hold), std::invalid_argument);
  EXPECT_THROW(RecordedCommand({1, 2}, {z, z}, {false, false, false}, I::hold), std::invalid_argument);
}

}  // namespace
}  // namespace wtsim::controllers
