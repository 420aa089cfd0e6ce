#include "sim/config/sensors_load.hpp"
#include "models/common/units.hpp"

#include <cmath>
#include <utility>
#include <variant>

#include "sim/io/csv.hpp"
#include "sim/io/text.hpp"

// GCC 12 reports -Wmaybe-uninitialized when a sensor stage's std::variant is moved into a vector:
// a false positive on the fixed-capacity Eigen members (every constructor sets their sizes;
// valgrind's memcheck over `wtsim run --imu all` reports no uninitialised read). Silenced here,
// where the moves are.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace wtsim::sim {

namespace {

using yamlcfg::Bounds;
using yamlcfg::Map;
namespace ss = models::sensors;

// A number in a message: "0.0050005", "1e-06" (std::to_string would give "0.005000").
std::string show(double v) { return io::format_number(v, 9); }

struct Unit {
  std::string suffix;  ///< "deg_s", "g", "deg", "m"
  double to_si;        ///< SI per config unit
  long channels;       ///< truth channels entering the chain
};

Unit unit_of(models::ChainQuantity q) {
  switch (q) {
    case models::ChainQuantity::rate: return {"deg_s", units::kRadPerDeg, 3};
    case models::ChainQuantity::specific_force: return {"g", units::kStandardGravity, 3};
    case models::ChainQuantity::attitude: return {"deg", units::kRadPerDeg, 2};
    case models::ChainQuantity::position: return {"m", 1.0, 3};
    case models::ChainQuantity::heading: return {"deg", units::kRadPerDeg, 1};
  }
  return {"?", 1, 0};
}

/// The chain's key in a variant (config/sensors.yaml).
const char* chain_name(models::ChainQuantity q) {
  switch (q) {
    case models::ChainQuantity::rate: return "gyro";
    case models::ChainQuantity::specific_force: return "accel";
    case models::ChainQuantity::attitude: return "vertical_gyro";
    case models::ChainQuantity::position: return "position";
    case models::ChainQuantity::heading: return "heading";
  }
  return "?";
}

ss::Vec vec_of(Map& m, const std::string& key, long n, double scale, Bounds b = Bounds::any()) {
  const std::vector<double> v = m.num_list(key, static_cast<std::size_t>(n), static_cast<std::size_t>(n), b);
  ss::Vec out(n);
  for (long i = 0; i < n; ++i) out(i) = v[static_cast<std::size_t>(i)] * scale;
  return out;
}

/// A matrix from the config in the chains' fixed-capacity storage: at most kMaxChannels rows and
/// columns (models/sensors/stages.hpp), refused with the key's place otherwise.
ss::Mat channels_matrix(Map& m, const std::string& key, int rows, int cols) {
  const Eigen::MatrixXd M = m.matrix(key, rows, cols);
  if (M.rows() > ss::kMaxChannels || M.cols() > ss::kMaxChannels)
    m.fail(key, "at most " + std::to_string(ss::kMaxChannels) + " channels",
           std::to_string(M.rows()) + " x " + std::to_string(M.cols()));
  return M;
}

/// An optional key given in the chain's config unit; absent, the struct's default `def_si` (SI).
/// The key is asked for either way: the unknown-key message lists every key asked, in order.
double num_si(Map& m, const std::string& key, double def_si, double to_si, Bounds b) {
  const bool given = m.has(key);
  const double v = m.num(key, 0.0, b);
  return given ? v * to_si : def_si;
}

/// One YAML name per value of an enum, in the order the messages list them.
template <class E>
struct Named {
  const char* name;
  E value;
};

/// An optional enum key: absent, `def` (the struct's default).
template <class E, std::size_t N>
E enum_of(Map& m, const std::string& key, E def, const Named<E> (&table)[N]) {
  std::vector<std::string> names;
  std::string def_name;
  for (const Named<E>& t : table) {
    names.emplace_back(t.name);
    if (t.value == def) def_name = t.name;
  }
  const std::string got = m.choice(key, def_name, names);
  for (const Named<E>& t : table)
    if (got == t.name) return t.value;
  return def;
}

constexpr Named<ss::Coding> kCodings[] = {{"twos_complement", ss::Coding::twos_complement},
                                          {"sign_magnitude", ss::Coding::sign_magnitude}};
constexpr Named<ss::Rounding> kRoundings[] = {{"nearest", ss::Rounding::nearest}, {"truncate", ss::Rounding::truncate}};

/// Tracks what the signal is as the stages are read: its channel count and whether it is volts.
struct Flow {
  long q;
  bool volts = false;
  bool compensated = false;
};

/// What a stage's reader gets besides its own map: the chain's unit, the signal so far (which it
/// updates), the clock and the config's folder (for files it names).
struct StageInput {
  const Unit& u;
  Flow& f;
  const TickClock& clock;
  const std::string& dir;
};

/// The reader of one stage type, picked by overload on the params type; every alternative of
/// StageParams needs one (kStageReaders below does not compile without it).
template <class T>
struct Tag {};

ss::StageParams load(Map&, StageInput&, Tag<ss::IdealParams>) { return ss::IdealParams{}; }

ss::StageParams load(Map& s, StageInput& in, Tag<ss::FogParams>) {
  const Unit& u = in.u;
  const Flow& f = in.f;
  if (u.suffix != "deg_s") s.fail("type", "fog_phase_modulated only in a gyro chain", "it in a " + u.suffix + " chain");
  if (f.volts || f.q != 3) s.fail("type", "fog_phase_modulated as the chain's first stage", "it after other stages");
  ss::FogParams p;
  p.fiber_length_m = s.num("fiber_length_m", Bounds::positive());
  p.coil_radius_m = s.num("coil_radius_m", Bounds::positive());
  p.wavelength_m = s.num("wavelength_m", Bounds::open(0.0, 1e-4));
  p.modulation_depth_rad = s.num("modulation_depth_rad", Bounds::open(0.0, 3.0));
  p.modulation_hz = s.num("modulation_hz", Bounds::positive());
  p.source_power_W = s.num("source_power_W", Bounds::positive());
  p.detector_noise_W_rtHz = s.num("detector_noise_W_rtHz", p.detector_noise_W_rtHz, Bounds::nonnegative());
  p.samples_per_period = static_cast<int>(s.integer("samples_per_period", p.samples_per_period, 8, 4096));
  p.period_s = s.num("period_s", p.period_s, Bounds::nonnegative());
  return p;
}

ss::StageParams load(Map& s, StageInput& in, Tag<ss::ErrorModelParams>) {
  const Unit& u = in.u;
  Flow& f = in.f;
  if (f.volts) s.fail("type", "error_model before the D/A stage", "it after the D/A");
  ss::ErrorModelParams p;
  const long n = f.q;
  if (s.has("F_V_per_" + u.suffix)) {
    // Eq. 13's F as calibrated (V per unit), split as F = D M with D = diag(F): M (unit diagonal)
    // is the input-axis misalignment inside the sensor; the scale factors D, signs included, are
    // the output electronics' (give them to the D/A as its sensitivities).
    const ss::Mat F = channels_matrix(s, "F_V_per_" + u.suffix, -1, static_cast<int>(n));
    if (F.rows() != n) s.fail("F_V_per_" + u.suffix, std::to_string(n) + " rows (one per axis)", std::to_string(F.rows()));
    for (long i = 0; i < n; ++i)
      if (F(i, i) == 0) s.fail("F_V_per_" + u.suffix, "a nonzero scale factor on the diagonal", "0 in row " + std::to_string(i + 1));
    p.M = F.diagonal().cwiseInverse().asDiagonal() * F;
  } else {
    p.M = s.has("matrix") ? channels_matrix(s, "matrix", -1, static_cast<int>(n)) : ss::Mat(ss::Mat::Identity(n, n));
  }
  const long q = p.M.rows();
  p.bias = s.has("bias_" + u.suffix) ? vec_of(s, "bias_" + u.suffix, q, u.to_si) : ss::Vec::Zero(q);
  p.random_walk = s.has("random_walk_" + u.suffix + "_per_rts")
                      ? vec_of(s, "random_walk_" + u.suffix + "_per_rts", q, u.to_si, Bounds::nonnegative()) : ss::Vec::Zero(q);
  p.noise_density = s.has("noise_density_" + u.suffix + "_per_rtHz")
                        ? vec_of(s, "noise_density_" + u.suffix + "_per_rtHz", q, u.to_si, Bounds::nonnegative()) : ss::Vec::Zero(q);
  p.gm_sigma = ss::Vec::Zero(q);
  p.gm_tau_s = ss::Vec::Zero(q);
  if (s.has("gauss_markov")) {
    Map g = s.map("gauss_markov");
    p.gm_sigma = vec_of(g, "sigma_" + u.suffix, q, u.to_si, Bounds::nonnegative());
    p.gm_tau_s = vec_of(g, "tau_s", q, 1.0, Bounds::positive());
    g.done();
  }
  p.nonlinearity = s.num("nonlinearity_pct_fs", 100 * p.nonlinearity, Bounds::closed(0.0, 50.0)) / 100;
  // The default full scale is one of the chain's config units (1 deg/s, 1 g, 1 deg, 1 m), so it
  // cannot be the struct's (SI) initialiser.
  p.full_scale = s.num("full_scale_" + u.suffix, 1.0, Bounds::positive()) * u.to_si;
  if (s.has("g_sensitivity_" + u.suffix + "_per_g"))
    p.g_sensitivity = channels_matrix(s, "g_sensitivity_" + u.suffix + "_per_g", static_cast<int>(q), 3) * (u.to_si / units::kStandardGravity);
  p.period_s = s.num("period_s", p.period_s, Bounds::nonnegative());
  f.q = q;
  return p;
}

ss::StageParams load(Map& s, StageInput& in, Tag<ss::OutputParams>) {
  const Unit& u = in.u;
  Flow& f = in.f;
  const TickClock& clock = in.clock;
  if (f.volts) s.fail("type", "one output stage per chain, before any line", "a second one after the D/A");
  ss::OutputParams p;
  p.period_s = s.num("period_s", p.period_s, Bounds::nonnegative());
  p.latency_s = s.num("latency_s", p.latency_s, Bounds::nonnegative());
  if (p.latency_s > 0 && p.period_s == 0) s.fail("latency_s", "a latency only with an update period_s", show(p.latency_s) + " s");
  {
    Tick t;
    if (!clock.to_ticks(p.latency_s, t)) s.fail("latency_s", "a whole number of clock ticks", show(p.latency_s) + " s");
  }
  const bool has_bits = s.has("bits"), has_lsb = s.has("lsb_" + u.suffix);
  if (has_bits && has_lsb) s.fail("lsb_" + u.suffix, "either bits (with range) or an LSB", "both");
  const ss::Coding coding = enum_of(s, "coding", p.quantizer.coding, kCodings);
  const ss::Rounding r = enum_of(s, "rounding", p.quantizer.rounding, kRoundings);
  if (has_bits) {
    const int bits = static_cast<int>(s.integer("bits", 2, 32));
    const double range = s.num("range_" + u.suffix, Bounds::positive()) * u.to_si;
    p.quantizer = ss::quantizer_from_bits(bits, range, coding, r);
  } else if (has_lsb) {
    p.quantizer = ss::quantizer_from_lsb(s.num("lsb_" + u.suffix, Bounds::positive()) * u.to_si, 0, r);
  }
  p.saturation = num_si(s, "saturation_" + u.suffix, p.saturation, u.to_si, Bounds::nonnegative());
  if (s.has("dac")) {
    Map d = s.map("dac");
    // One sensitivity for every channel, or one per channel (Table 1: Ax, Ay 10 V/G, Az 5 V/G).
    if (d.has("sensitivities_V_per_" + u.suffix))
      {
      p.dac_V_per_unit = vec_of(d, "sensitivities_V_per_" + u.suffix, f.q, 1.0 / u.to_si);
      for (long i = 0; i < f.q; ++i)
        if (p.dac_V_per_unit(i) == 0) d.fail("sensitivities_V_per_" + u.suffix, "nonzero sensitivities (a sign reverses a channel)", "0");
    }
    else
      p.dac_V_per_unit = ss::Vec::Constant(f.q, d.num("sensitivity_V_per_" + u.suffix, Bounds::positive()) / u.to_si);
    p.dac_offset_V = d.has("offset_V") ? vec_of(d, "offset_V", f.q, 1.0) : ss::Vec::Zero(f.q);
    d.done();
    f.volts = true;
  }
  return p;
}

ss::StageParams load(Map& s, StageInput& in, Tag<ss::AnalogParams>) {
  const Flow& f = in.f;
  if (!f.volts) s.fail("type", "an analog line after a D/A stage (output with dac:)", "no D/A before it");
  ss::AnalogParams p;
  p.noise_V_rtHz = s.num("noise_V_rtHz", p.noise_V_rtHz, Bounds::nonnegative());
  p.period_s = s.num("period_s", Bounds::positive());
  if (s.has("filter")) {
    Map fl = s.map("filter");
    const std::string fam = fl.choice("family", {"butterworth", "bessel"});
    p.family = fam == "butterworth" ? ss::FilterFamily::butterworth : ss::FilterFamily::bessel;
    p.order = static_cast<int>(fl.integer("order", 1, 10));
    p.cutoff_hz = fl.num("cutoff_hz", Bounds::positive());
    if (p.cutoff_hz * p.period_s > 0.25)
      fl.fail("cutoff_hz", "a cutoff below a quarter of the line's sample rate (1/period_s)", show(p.cutoff_hz) + " Hz");
    fl.done();
  }
  return p;
}

ss::StageParams load(Map& s, StageInput& in, Tag<ss::SerialParams>) {
  const Unit& u = in.u;
  const Flow& f = in.f;
  if (f.volts) s.fail("type", "a serial line on a digital signal (no D/A before it)", "a D/A before it");
  ss::SerialParams p;
  p.baud = s.num("baud", Bounds::closed(50.0, 1e9));
  p.bytes_per_frame = static_cast<int>(s.integer("bytes_per_frame", 1, 4096));
  p.bits_per_byte = static_cast<int>(s.integer("bits_per_byte", p.bits_per_byte, 7, 16));
  p.lsb = num_si(s, "lsb_" + u.suffix, p.lsb, u.to_si, Bounds::nonnegative());
  return p;
}

ss::StageParams load(Map& s, StageInput& in, Tag<ss::ComputerInputParams>) {
  const Unit& u = in.u;
  Flow& f = in.f;
  const std::string& dir = in.dir;
  ss::ComputerInputParams p;
  if (s.has("adc")) {
    if (!f.volts) s.fail("adc", "an A/D only on an analog (volts) signal", "a digital signal");
    Map a = s.map("adc");
    p.adc_bits = static_cast<int>(a.integer("bits", 2, 32));
    p.adc_range_V = a.num("range_V", Bounds::positive());
    a.done();
  }
  if (s.has("compensation")) {
    Map c = s.map("compensation");
    ss::Mat F;
    ss::Vec bias;
    if (c.has("calibration_file")) {
      // The file `wtsim calibrate` writes: compensation.matrix_<u>_per_V and compensation.bias_V.
      std::string file = c.str("calibration_file");
      if (!file.empty() && file[0] != '/') file = dir + "/" + file;
      const yamlcfg::Loaded cal = yamlcfg::load(file);
      Map root = yamlcfg::root(cal);
      Map comp = root.map("compensation");
      const ss::Mat Cm = channels_matrix(comp, "matrix_" + u.suffix + "_per_V", 3, static_cast<int>(f.q));
      p.offset = vec_of(comp, "bias_V", f.q, 1.0);
      p.C = Cm * u.to_si;
      comp.done();
      for (const auto& k : root.keys()) root.consume(k);
      root.done();
    } else if (f.volts) {
      F = channels_matrix(c, "F_V_per_" + u.suffix, static_cast<int>(f.q), -1);
      bias = vec_of(c, "bias_V", f.q, 1.0);
    } else {
      F = channels_matrix(c, "matrix", static_cast<int>(f.q), -1);
      bias = c.has("bias_" + u.suffix) ? vec_of(c, "bias_" + u.suffix, f.q, u.to_si) : ss::Vec::Zero(f.q);
    }
    if (F.size() && c.boolean("diagonal_only", false)) {
      // Scale factor and bias per channel only (the diagonal of eq. 13); cross-axis terms left in.
      if (F.rows() != F.cols()) c.fail("diagonal_only", "a square F for a per-channel compensation", "q != axes");
      F = ss::Mat(F.diagonal().asDiagonal());
    }
    if (F.size()) {
      if (F.rows() < F.cols())
        c.fail(f.volts ? "F_V_per_" + u.suffix : "matrix", "at least as many sensors as axes (q >= " + std::to_string(F.cols()) + ")",
               std::to_string(F.rows()) + " sensors");
      // Eq. 15: x = F⁻¹ (λ − Δ); least-squares pseudo-inverse (FᵀF)⁻¹Fᵀ for a redundant set (q > 3).
      Eigen::JacobiSVD<ss::Mat> svd(F);
      const double cond = svd.singularValues()(0) / svd.singularValues()(svd.singularValues().size() - 1);
      if (!(cond < 1e8)) c.fail(f.volts ? "F_V_per_" + u.suffix : "matrix", "a well-conditioned F", "condition number " + show(cond));
      const ss::Mat pinv = F.completeOrthogonalDecomposition().pseudoInverse();
      // F maps config units to the signal: in SI, x_SI = to_si · F⁺ (λ − Δ) when λ is volts;
      // for a digital signal (already SI) F is dimensionless.
      p.C = f.volts ? ss::Mat(pinv * u.to_si) : pinv;
      p.offset = bias;
    }
    c.done();
    f.compensated = true;
    f.q = p.C.size() ? p.C.rows() : f.q;
  } else if (f.volts) {
    s.fail("compensation", "a compensation (volts back to " + u.suffix + ") after a D/A", "none");
  }
  f.volts = false;
  return p;
}

/// The loader's type list: one reader per alternative of StageParams, in its order, under the
/// alternative's YAML name (kType).
struct StageReader {
  const char* type;
  ss::StageParams (*read)(Map&, StageInput&);
};

template <std::size_t... I>
std::vector<StageReader> stage_readers(std::index_sequence<I...>) {
  return {StageReader{std::variant_alternative_t<I, ss::StageParams>::kType, [](Map& s, StageInput& in) {
    return load(s, in, Tag<std::variant_alternative_t<I, ss::StageParams>>{});
  }}...};
}

const std::vector<StageReader>& stage_types() {
  static const std::vector<StageReader> r = stage_readers(std::make_index_sequence<std::variant_size_v<ss::StageParams>>{});
  return r;
}

/// `clock: {phase_s: <s> | random, drift_ppm: <ppm>}` (suite.hpp ChainClock), checked against the
/// chain's first stage period once the stages are read.
void load_chain_clock(Map m, models::ChainParams& c, const TickClock& clock) {
  const Tick period = models::chain_clock_period(c, clock);
  if (m.has("phase_s") && m.str("phase_s") != "random") {
    double ph = 0;
    try {
      ph = m.num("phase_s", Bounds::nonnegative());
    } catch (const yamlcfg::ConfigError&) {
      m.fail("phase_s", "a phase in seconds >= 0, or random", io::quote(m.str("phase_s")));
    }
    Tick t;
    if (!clock.to_ticks(ph, t))
      m.fail("phase_s", "a whole number of clock ticks (tick_s = " + show(clock.tick_s) + " s) or random", show(ph) + " s");
    if (t > 0 && t >= period)
      m.fail("phase_s",
             period > 0 ? "a phase below the chain's first stage period (" + show(clock.seconds(period)) + " s)"
                        : "0 (no stage of this chain samples)",
             show(ph) + " s");
    c.clock.phase_s = ph;
  }
  // A crystal's tolerance is tens of ppm; beyond 1 % it would not be a clock offset.
  c.clock.drift_ppm = m.num("drift_ppm", 0.0, Bounds::closed(-1e4, 1e4));
  m.done();
}

/// "stages[3] (analog)": a stage as a message names it.
std::string stage_name(const models::ChainParams& c, std::size_t k) {
  return "stages[" + std::to_string(k) + "] (" + ss::type_name(c.stages[k]) + ")";
}

/// A chain's `update_s` and `bits` (sim/config/variants.hpp): set once for the chain, applied by
/// models::retime_chain to every stage that follows the sensor's update or word length, after the
/// checks that make the change unambiguous.
void load_chain_parameters(Map& m, models::ChainParams& c, const Unit& u, const TickClock& clock) {
  ss::Retiming r;
  if (m.has("update_s")) {
    r.update_s = m.num("update_s", Bounds::positive());
    Tick tk;
    if (!clock.to_ticks(r.update_s, tk))
      m.fail("update_s", "a whole number of clock ticks (tick_s = " + show(clock.tick_s) + " s)", show(r.update_s) + " s");
    std::vector<std::size_t> followers;
    for (std::size_t k = 0; k < c.stages.size(); ++k)
      if (ss::update_period_of(c.stages[k]) > 0) followers.push_back(k);
    if (followers.empty())
      m.fail("update_s", "a chain with a stage that samples at the sensor's update (a period_s > 0) for update_s to change",
             "none (every stage of it is continuous or keeps its own timing)");
    const double period = ss::update_period_of(c.stages[followers.front()]);
    for (const std::size_t k : followers) {
      if (ss::update_period_of(c.stages[k]) == period) continue;
      std::string list;
      for (const std::size_t j : followers)
        list += (list.empty() ? "" : ", ") + stage_name(c, j) + " " + show(ss::update_period_of(c.stages[j])) + " s";
      m.fail("update_s", "the stages that sample to share one period for update_s to change",
             list + " (set each stage's period_s instead)");
    }
    // An output's latency follows as whole update periods; part of one has no meaning at another.
    for (const std::size_t k : followers)
      if (const auto* o = std::get_if<ss::OutputParams>(&c.stages[k]); o && o->latency_s > 0) {
        const double n = o->latency_s / o->period_s;
        if (std::round(n) < 1 || std::fabs(n - std::round(n)) > 1e-9 * n)
          m.fail("update_s",
                 "a latency of whole update periods in " + stage_name(c, k) + ", which update_s scales",
                 show(o->latency_s) + " s with a period of " + show(o->period_s) + " s");
      }
  }
  if (m.has("bits")) {
    r.bits = static_cast<int>(m.integer("bits", 2, 32));
    bool word = false;
    for (std::size_t k = 0; k < c.stages.size(); ++k) {
      if (const auto* o = std::get_if<ss::OutputParams>(&c.stages[k])) {
        if (o->quantizer.range > 0) word = true;
        else if (o->quantizer.lsb > 0)
          m.fail("bits", "an output stage quantised by bits over a range, the word length bits changes",
                 stage_name(c, k) + " quantised by lsb_" + u.suffix + " (set its LSB instead)");
      }
      if (const auto* a = std::get_if<ss::ComputerInputParams>(&c.stages[k]); a && a->adc_bits > 0) word = true;
    }
    if (!word)
      m.fail("bits", "a chain with a word length (an output stage's bits over a range, a computer stage's adc.bits)",
             "none");
  }
  if (r.update_s > 0 || r.bits > 0) models::retime_chain(c, r);
}

/// The attitude chain of type `ahrs` (models/sensors/ahrs.hpp): its filter, update period and the
/// filter's parameters, in degrees and g at the boundary.
ss::AhrsParams load_ahrs(Map& m, const TickClock& clock) {
  ss::AhrsParams p;
  const std::string filter = m.choice("filter", "complementary", {"complementary", "kalman"});
  p.filter = filter == "kalman" ? ss::AhrsFilter::kalman : ss::AhrsFilter::complementary;
  p.period_s = m.num("period_s", p.period_s, Bounds::positive());
  Tick tk;
  if (!clock.to_ticks(p.period_s, tk))
    m.fail("period_s", "a whole number of clock ticks (tick_s = " + show(clock.tick_s) + " s)", show(p.period_s) + " s");
  const double deg = units::kRadPerDeg;
  if (p.filter == ss::AhrsFilter::complementary) {
    if (m.has("kalman")) m.fail("kalman", "a kalman block only with filter: kalman", "filter: complementary");
    // A time constant below one update would take out more than half the error per update.
    p.tilt_tau_s = m.num("tilt_tau_s", p.tilt_tau_s, Bounds::positive());
    p.heading_tau_s = m.num("heading_tau_s", p.heading_tau_s, Bounds::positive());
    for (const auto& [k, tau] : {std::pair{"tilt_tau_s", p.tilt_tau_s}, std::pair{"heading_tau_s", p.heading_tau_s}})
      if (tau < p.period_s)
        m.fail(k, "a time constant of at least one update period (" + show(p.period_s) + " s)", show(tau) + " s");
    return p;
  }
  for (const char* k : {"tilt_tau_s", "heading_tau_s"})
    if (m.has(k)) m.fail(k, std::string(k) + " only with filter: complementary (the Kalman filter's gains follow from its noises)", "filter: kalman");
  Map kf = m.map("kalman");
  ss::AhrsKalmanParams& c = p.kalman;
  c.gyro_noise_rad_s_rtHz = kf.num("gyro_noise_deg_s_per_rtHz", Bounds::positive()) * deg;
  c.bias_walk_rad_s_rts = kf.num("bias_walk_deg_s_per_rts", Bounds::nonnegative()) * deg;
  c.attitude_sigma0_rad = kf.num("attitude_sigma0_deg", Bounds::positive()) * deg;
  c.bias_sigma0_rad_s = kf.num("bias_sigma0_deg_s", Bounds::nonnegative()) * deg;
  c.gravity_sigma_rad = kf.num("gravity_sigma_deg", Bounds::positive()) * deg;
  c.gravity_sigma_per_g = kf.num("gravity_sigma_deg_per_g", Bounds::nonnegative()) * deg;
  c.heading_sigma_rad = kf.num("heading_sigma_deg", Bounds::positive()) * deg;
  kf.done();
  return p;
}

models::ChainParams load_chain(Map m, models::ChainQuantity q, const TickClock& clock,
                               const models::AirframeParams& af, const std::string& dir) {
  models::ChainParams c;
  c.quantity = q;
  const Unit u = unit_of(q);
  if (q == models::ChainQuantity::specific_force) c.location_B = af.from_cm(m.vec3("location_m", af.cm_datum_B));
  Flow f{u.channels};
  StageInput in{u, f, clock, dir};
  if (m.has("type")) {  // shorthand: {type: ideal}, or the attitude chain's {type: ahrs, ...}
    const std::string type = m.choice("type", {"ideal", "ahrs"});
    if (type == "ahrs" && q != models::ChainQuantity::attitude)
      m.fail("type", "ahrs only in the vertical_gyro (attitude) chain, which it replaces",
             std::string("it in the ") + chain_name(q) + " chain");
    for (const char* k : {"update_s", "bits"})
      if (m.has(k)) m.fail(k, std::string("a chain of stages for ") + k + " to change", "a chain of type " + type);
    if (type == "ahrs") {
      if (m.has("clock")) m.fail("clock", "no clock for an ahrs (it runs at phase 0 of the computer's clock)", "a clock");
      c.ahrs = load_ahrs(m, clock);
      m.done();
      return c;
    }
    if (m.has("clock")) load_chain_clock(m.map("clock"), c, clock);
    m.done();
    return c;
  }
  for (Map s : m.map_list("stages")) {
    std::vector<std::string> names;
    for (const StageReader& r : stage_types()) names.emplace_back(r.type);
    const std::string t = s.choice("type", names);
    for (const StageReader& r : stage_types())
      if (t == r.type) c.stages.push_back(r.read(s, in));
    // Periods must fit the clock: check here so the error names the key.
    if (s.has("period_s")) {
      Tick tk;
      const double per = s.num("period_s", Bounds::nonnegative());
      if (per > 0 && !clock.to_ticks(per, tk))
        s.fail("period_s", "a whole number of clock ticks (tick_s = " + show(clock.tick_s) + " s)", show(per) + " s");
    }
    s.done();
  }
  if (f.volts) m.fail("stages", "a computer stage after the D/A (volts must be read back)", "a chain ending in volts");
  if (f.q != u.channels)
    m.fail("stages", std::to_string(u.channels) + " output channels (compensate a redundant set)", std::to_string(f.q));
  load_chain_parameters(m, c, u, clock);
  if (m.has("clock")) load_chain_clock(m.map("clock"), c, clock);
  m.done();
  return c;
}

}  // namespace

models::SuiteParams load_suite(Map m, const std::string& name, const TickClock& clock,
                               const models::AirframeParams& af, const std::string& dir) {
  models::SuiteParams s;
  s.name = name;
  s.description = m.str("description", s.description);
  using Q = models::ChainQuantity;
  s.gyro = load_chain(m.map("gyro"), Q::rate, clock, af, dir);
  s.accel = load_chain(m.map("accel"), Q::specific_force, clock, af, dir);
  s.vertical_gyro = load_chain(m.map("vertical_gyro"), Q::attitude, clock, af, dir);
  s.position = load_chain(m.map("position"), Q::position, clock, af, dir);
  s.heading = load_chain(m.map("heading"), Q::heading, clock, af, dir);
  m.done();
  return s;
}

}  // namespace wtsim::sim
