#pragma once
// The stages a measurement chain is built from (DESIGN.md "Sensors"; STYLE.md: a sensor is an
// ordered chain of small corruptions, each with its own parameters and state). A closed set,
// picked in YAML by `type`. Signals are vectors of q channels, SI units (rad/s, m/s^2, rad, m)
// until a D/A stage turns them into volts; the computer-input stage turns them back.
//
// Each stage has a sample period on the tick clock (0: it acts whenever the chain is evaluated,
// as a static map does). Between its samples a stage holds its output (zero-order hold).
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "models/common/random.hpp"
#include "models/common/ticks.hpp"

namespace wtsim::models::sensors {

/// The most channels a chain carries (redundant sensor sets included) and the largest state of
/// an analog line filter (order 10) plus its input: signals and matrices live in fixed-capacity
/// storage, so a sensor update never allocates (README "Performance": the heap was 40 % of it).
/// The loader refuses a chain wider than this.
inline constexpr int kMaxChannels = 12;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxChannels, 1>;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxChannels, kMaxChannels>;

/// Truth passed through unchanged.
struct IdealParams {};

/// Open-loop phase-modulated interferometric FOG (memo appendix 1), one coil per input channel.
/// Sagnac phase Δθ = K Ω with K = 4π L R / (c λ) (eq. 1-1); the detector sees
/// I(t) = (P0/2) [1 + cos(2 m_p cos(p t) − Δθ)] (eqs. 1-5..1-7); synchronous detection at p and 2p
/// gives S1 = 2 P0 J1(2 m_p) sin Δθ·(1/2)·2 and S2 = −P0 J2(2 m_p) cos Δθ (eq. 1-8, see fog.cpp),
/// and the inverse function Δθ = atan2(S1/J1, −S2/J2) returns the rate Ω = Δθ / K.
struct FogParams {
  double fiber_length_m = 200;        ///< [m] L
  double coil_radius_m = 0.04;        ///< [m] R
  double wavelength_m = 0.83e-6;      ///< [m] λ
  double modulation_depth_rad = 0.9;  ///< [rad] m_p (2 m_p ≈ 1.8 maximises J1)
  double modulation_hz = 100e3;       ///< [Hz] p / 2π
  double source_power_W = 20e-6;      ///< [W] P0 at the detector
  double detector_noise_W_rtHz = 0;   ///< [W/√Hz] detector noise density
  int samples_per_period = 32;        ///< waveform samples in one modulation period (lock-in)
  double period_s = 0;                ///< [s] demodulation (averaging) period
};

/// Scale factor and misalignment (eq. 13's F in signal units per input unit), bias, bias drift,
/// white noise, nonlinearity and g-sensitivity: y = M x + b + d(t) + n + NL(x) + G f.
struct ErrorModelParams {
  Mat M;                 ///< [-] q × n_in scale factor and misalignment (identity: none)
  Vec bias;              ///< [SI] q constant bias
  Vec random_walk;       ///< [SI/√s] q bias random-walk density
  Vec gm_sigma;          ///< [SI] q first-order Gauss-Markov bias, stationary σ
  Vec gm_tau_s;          ///< [s] q its correlation time
  Vec noise_density;     ///< [SI/√Hz] q white-noise density (σ = N/√T at sample period T)
  double nonlinearity = 0;  ///< [-] cubic error's size at full scale, fraction of full scale
  double full_scale = 1;    ///< [SI] the range the nonlinearity and %FS refer to
  Mat g_sensitivity;     ///< [SI per m/s^2] q × 3, error per unit specific force (empty: none)
  double period_s = 0;   ///< [s] sample period of the noise and drift
};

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

/// The sensor's own output electronics: internal update (hold), quantisation, saturation, and a
/// D/A to volts (sensitivity V per SI unit, offset V per channel).
struct OutputParams {
  double period_s = 0;       ///< [s] internal update period (zero-order hold)
  /// [s] from the internal sample to the output showing it: the sensor's processing (the FOG's
  /// lock-in averages over an update period, then computes). A whole number of ticks.
  double latency_s = 0;
  QuantizerParams quantizer;
  double saturation = 0;     ///< [SI] |output| max before the D/A (0: none)
  Vec dac_V_per_unit;        ///< [V per SI] per channel; empty: digital output, no D/A
  Vec dac_offset_V;          ///< [V] q offsets (Table 3's Δ)
};

enum class FilterFamily { none, butterworth, bessel };

/// Analog line to the computer: added noise and a low-pass filter, simulated exactly
/// (zero-order-hold discretisation) at period_s.
struct AnalogParams {
  double noise_V_rtHz = 0;     ///< [V/√Hz] white noise density added on the line
  FilterFamily family = FilterFamily::none;
  int order = 0;
  double cutoff_hz = 0;        ///< [Hz] −3 dB frequency
  double period_s = 0.001;     ///< [s] simulation step of the line
};

/// Digital serial line (RS-232C): each update travels one frame of bytes, arriving
/// bytes × bits_per_byte / baud after it was sampled.
struct SerialParams {
  double baud = 9600;
  int bytes_per_frame = 8;
  int bits_per_byte = 10;      ///< start + 8 data + stop
  double lsb = 0;              ///< [signal unit] resolution of the transmitted number (0: none)
};

/// The control computer's input: A/D (bits over ±range, volts), then calibration compensation
/// of eq. 15, x = C (λ − Δ), C = F⁻¹ (pseudo-inverse when q > 3). (sim/scenario.hpp's
/// ComputerParams is the computer's timing; this is what it reads.)
struct ComputerInputParams {
  int adc_bits = 0;          ///< 0: no A/D (a digital input)
  double adc_range_V = 10;   ///< [V] ± full scale
  Mat C;                     ///< [SI per signal unit] n_out × q (empty: identity)
  Vec offset;                ///< [signal unit] q, Δ subtracted before C
};

using StageParams = std::variant<IdealParams, FogParams, ErrorModelParams, OutputParams, AnalogParams,
                                 SerialParams, ComputerInputParams>;

/// Extra inputs some stages use besides their input signal.
struct StageContext {
  Eigen::Vector3d specific_force_B = Eigen::Vector3d::Zero();  ///< for g-sensitivity
};

/// A stage's runtime: parameters, state and the held output.
class Stage {
 public:
  virtual ~Stage() = default;
  /// Steady state for a constant input (filters settled, holds loaded, drift zero).
  virtual void initialise(const Vec& in, const StageContext& ctx) = 0;
  /// Called at every chain evaluation; the stage acts when due(k).
  virtual void step(Tick k, const Vec& in, const StageContext& ctx) = 0;
  const Vec& out() const { return out_; }
  Tick period() const { return period_; }
  /// Extra event ticks beyond multiples of period() (a serial frame's arrival): (period, phase).
  virtual std::vector<std::pair<Tick, Tick>> events() const {
    if (period_ > 0) return {{period_, 0}};
    return {};
  }
  /// Ticks from an input change to the output change it causes (a serial frame's transit).
  virtual Tick latency() const { return 0; }

 protected:
  bool due(Tick k) const { return period_ == 0 || k % period_ == 0; }
  Vec out_;
  Tick period_ = 0;
};

/// Builds a stage; throws std::invalid_argument for parameters that do not fit the clock.
std::unique_ptr<Stage> make_stage(const StageParams& p, const TickClock& clock, std::uint64_t seed);

/// Quantiser shared by the output and computer stages (and the tests).
double quantize(const QuantizerParams& q, double x);
QuantizerParams quantizer_from_bits(int bits, double range, Coding coding, Rounding rounding);
QuantizerParams quantizer_from_lsb(double lsb, double range, Rounding rounding);

/// Continuous low-pass as a state-space model (A, B, C) with unit DC gain.
using RowVec = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxChannels>;
struct StateSpace { Mat A; Vec B; RowVec C; };
StateSpace lowpass(FilterFamily family, int order, double cutoff_hz);

/// The FOG's detector harmonics for a rate: (S1, S2) of the lock-in, noise-free, from the sampled
/// waveform; and its inverse. Exposed for the tests of eq. 1-8.
struct FogHarmonics { double s1, s2; };
FogHarmonics fog_harmonics(const FogParams& p, double rate_rad_s);
double fog_sagnac_scale(const FogParams& p);  ///< K [rad per rad/s] of eq. 1-1
double fog_demodulate(const FogParams& p, const FogHarmonics& h);

/// The same lock-in, factored for speed: with a_j = 2 m cos(p t_j), cos(a_j − Δθ) = cos a_j cos Δθ
/// + sin a_j sin Δθ, so each sum over the N samples is a fixed combination of cos Δθ and sin Δθ
/// whose coefficients depend only on the parameters. Two trigonometric calls per rate instead of
/// 3N; equal to fog_harmonics up to rounding (tests/models/sensors/fog_test.cpp).
class FogLockIn {
 public:
  explicit FogLockIn(const FogParams& p);
  FogHarmonics harmonics(double rate_rad_s) const;
  double demodulate(const FogHarmonics& h) const;  ///< as fog_demodulate, Bessel values cached

 private:
  double K_ = 0;          // Sagnac scale [rad per rad/s]
  double c1_[3] = {}, c2_[3] = {};  // S = c[0] + c[1] cos Δθ + c[2] sin Δθ
  double J1_ = 0, J2_ = 0;
};

}  // namespace wtsim::models::sensors
