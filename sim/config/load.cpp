#include "sim/config/load.hpp"
#include "models/common/units.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "sim/config/names.hpp"
#include "sim/config/sensors_load.hpp"
#include "sim/config/variants.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/sha256.hpp"
#include "sim/io/text.hpp"

namespace wtsim::sim {

namespace {

using yamlcfg::Bounds;
using yamlcfg::Map;

// A number in a message: "0.0050005", "1e-06", "30" (std::to_string would give "0.005000").
std::string show(double v) { return io::format_number(v, 9); }

models::AirframeParams load_airframe(Map m) {
  models::AirframeParams a;
  a.mass_kg = m.num("mass_kg", Bounds::positive());
  a.length_m = m.num("length_m", Bounds::positive());
  a.span_m = m.num("span_m", Bounds::positive());
  a.area_m2 = m.num("area_m2", Bounds::positive());
  a.chord_m = m.num("chord_m", Bounds::positive());
  a.cm_datum_B = m.vec3("cm_m");
  a.moment_ref_datum_B = m.vec3("moment_reference_m");
  Map I = m.map("inertia_kg_m2");
  const double Ixx = I.num("Ixx", Bounds::positive()), Iyy = I.num("Iyy", Bounds::positive()),
               Izz = I.num("Izz", Bounds::positive());
  const double Ixy = I.num("Ixy", 0.0), Ixz = I.num("Ixz", 0.0), Iyz = I.num("Iyz", 0.0);
  I.done();
  // Inertia tensor with the products of inertia defined as Ixy = ∫xy dm (so they enter negated).
  a.inertia_B << Ixx, -Ixy, -Ixz, -Ixy, Iyy, -Iyz, -Ixz, -Iyz, Izz;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(a.inertia_B);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev.minCoeff() > 0))
    m.fail("inertia_kg_m2", "a positive-definite inertia tensor",
           "principal moments " + show(ev(0)) + ", " + show(ev(1)) + ", " + show(ev(2)));
  // Triangle inequality of principal moments: a physical body has I1 + I2 >= I3.
  if (ev(0) + ev(1) < ev(2) * (1 - 1e-9))
    m.fail("inertia_kg_m2", "principal moments satisfying I1 + I2 >= I3 (a physical body)",
           show(ev(0)) + " + " + show(ev(1)) + " < " + show(ev(2)));
  m.done();
  return a;
}

models::AeroParams load_aero(Map m) {
  models::AeroParams a;
  a.enabled = m.boolean("enabled", a.enabled);
  // Switched off, the aerodynamics need nothing else (`aero: {enabled: false}`); what is given is
  // still checked.
  if (!a.enabled && !m.has("derivatives") && !m.has("air_density_kg_m3")) {
    m.done();
    return a;
  }
  a.air_density_kg_m3 = m.num("air_density_kg_m3", Bounds::open(0.0, 10.0));
  Map d = m.map("derivatives");
  auto& x = a.d;
  struct F { const char* name; double* v; };
  const F fields[] = {
      {"CL0", &x.CL0}, {"CL_alpha", &x.CL_alpha}, {"CL_q", &x.CL_q}, {"CL_alphadot", &x.CL_alphadot}, {"CL_de", &x.CL_de},
      {"CD0", &x.CD0}, {"CD_alpha", &x.CD_alpha}, {"CD_alpha2", &x.CD_alpha2},
      {"Cm0", &x.Cm0}, {"Cm_alpha", &x.Cm_alpha}, {"Cm_q", &x.Cm_q}, {"Cm_alphadot", &x.Cm_alphadot}, {"Cm_de", &x.Cm_de},
      {"CY_beta", &x.CY_beta}, {"CY_p", &x.CY_p}, {"CY_r", &x.CY_r}, {"CY_da", &x.CY_da}, {"CY_dr", &x.CY_dr},
      {"Cl_beta", &x.Cl_beta}, {"Cl_p", &x.Cl_p}, {"Cl_r", &x.Cl_r}, {"Cl_da", &x.Cl_da}, {"Cl_dr", &x.Cl_dr},
      {"Cn_beta", &x.Cn_beta}, {"Cn_p", &x.Cn_p}, {"Cn_r", &x.Cn_r}, {"Cn_da", &x.Cn_da}, {"Cn_dr", &x.Cn_dr}};
  // Every derivative is required: a missing one must not silently become zero.
  for (const F& f : fields) *f.v = d.num(f.name, Bounds::open(-100.0, 100.0));
  if (x.CD0 < 0) d.fail("CD0", "a drag coefficient >= 0", show(x.CD0));
  d.done();
  m.done();
  return a;
}

models::CableParams load_cable(Map m, const std::string& name, const models::AirframeParams& af) {
  models::CableParams c;
  c.name = name;
  c.kind = m.choice("kind", {"pulley", "fixed"}) == "pulley" ? models::CableKind::pulley : models::CableKind::fixed;
  c.anchor1_T = m.vec3("anchor1_m");
  c.anchor2_T = m.vec3("anchor2_m");
  c.attach_B = af.from_cm(m.vec3("attach_m"));
  c.pretension_N = m.num("pretension_N", Bounds::nonnegative());
  c.stiffness_N_m = m.num("stiffness_N_m", Bounds::positive());
  c.damping_N_s_m = m.num("damping_N_s_m", c.damping_N_s_m, Bounds::nonnegative());
  // Rest lengths default to the segment lengths with the model at the tunnel centre, level.
  const double l1 = (c.anchor1_T - c.attach_B).norm(), l2 = (c.anchor2_T - c.attach_B).norm();
  // An anchor inside the model's bounding sphere (half its length around the CM) is a typo.
  const double r_model = 0.5 * af.length_m;
  for (const char* k : {"anchor1_m", "anchor2_m"}) {
    const Eigen::Vector3d& a = std::string(k) == "anchor1_m" ? c.anchor1_T : c.anchor2_T;
    if (a.norm() <= r_model)
      m.fail(k, "an anchor outside the model (more than " + show(r_model) + " m from the tunnel centre)",
             show(a.norm()) + " m from it");
  }
  if (c.kind == models::CableKind::pulley) {
    c.rest_length1_m = m.num("rest_length_m", l1 + l2, Bounds::positive());
  } else {
    c.rest_length1_m = m.num("rest_length1_m", l1, Bounds::positive());
    c.rest_length2_m = m.num("rest_length2_m", l2, Bounds::positive());
  }
  m.done();
  return c;
}

models::ActuatorParams load_actuator(Map m) {
  models::ActuatorParams a;
  a.time_constant_s = m.num("time_constant_s", Bounds::positive());
  a.rate_limit = m.num("rate_limit_deg_s", Bounds::positive()) * units::kRadPerDeg;
  a.limit = m.num("limit_deg", Bounds::open_closed(0.0, 90.0)) * units::kRadPerDeg;
  m.done();
  return a;
}

std::string loaded_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

Tick whole_ticks(Map& m, const std::string& key, double seconds, const TickClock& clk, double min_s = 0) {
  // The minimum first: a duration shorter than one tick is "too short", not "a fraction of a tick".
  if (seconds < min_s)
    m.fail(key, "at least " + show(min_s) + " s" + (min_s == clk.tick_s ? " (one clock tick)" : ""),
           show(seconds) + " s");
  Tick t;
  if (!clk.to_ticks(seconds, t))
    m.fail(key, "a whole number of clock ticks (tick_s = " + show(clk.tick_s) + " s)",
           show(seconds) + " s (" + show(seconds / clk.tick_s) + " ticks)");
  return t;
}

/// The bytes of a data file a config key names (a recorded command), refused before reading when
/// it is missing, not a regular file, or over max_bytes; errors at the key's place.
std::string read_data_file(Map& m, const std::string& key, const std::string& path, std::size_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  const std::string what = "a readable CSV file (" + io::quote(path) + ")";
  if (!fs::exists(status)) m.fail(key, what, "no such file");
  if (fs::is_directory(status)) m.fail(key, what, "a directory");
  if (!fs::is_regular_file(status)) m.fail(key, what, "a device, socket or pipe");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > max_bytes)
    m.fail(key, "a CSV file of at most " + std::to_string(max_bytes) + " bytes (" + io::quote(path) + ")",
           std::to_string(size) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) m.fail(key, what, "a file that cannot be opened");
  std::string bytes;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    bytes.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > max_bytes)  // grew while read
      m.fail(key, "a CSV file of at most " + std::to_string(max_bytes) + " bytes (" + io::quote(path) + ")", "more");
  }
  return bytes;
}

/// What a case's readers see of the rest of the scenario: the actuators' limits, and where the
/// bytes of the data files they read go (the config digest).
struct CaseContext {
  const models::PlantParams* plant = nullptr;
  std::string* digest_material = nullptr;
};

/// The loader's side of controllers::ParamReader: each call is one strict Map read, so a law's or
/// a signal's own reader gives the same messages as the loader itself.
class MapReader final : public controllers::ParamReader {
 public:
  /// fallback: where map() looks when `m` lacks the key (a case's case_defaults), or nullptr.
  MapReader(Map m, const TickClock& clk, Map* fallback = nullptr, CaseContext ctx = {})
      : m_(std::move(m)), clk_(clk), fallback_(fallback), ctx_(ctx) {}
  double num(const std::string& key, const controllers::Range& r) override { return m_.num(key, bounds(r)); }
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) override {
    return m_.integer(key, lo, hi);
  }
  controllers::Duration duration(const std::string& key, Tick min_ticks) override {
    const double s = m_.num(key, min_ticks >= 1 ? Bounds::positive() : Bounds::nonnegative());
    return {s, whole_ticks(m_, key, s, clk_, static_cast<double>(min_ticks) * clk_.tick_s)};
  }
  std::string choice(const std::string& key, const std::vector<std::string>& allowed) override {
    return m_.choice(key, allowed);
  }
  std::vector<double> num_list(const std::string& key, std::size_t min_len, std::size_t max_len,
                               const controllers::Range& r) override {
    return m_.num_list(key, min_len, max_len, bounds(r));
  }
  std::vector<std::string> choice_list(const std::string& key, const std::vector<std::string>& allowed,
                                       std::size_t min_len, std::size_t max_len) override {
    const std::vector<std::string> v = m_.str_list(key);
    std::string names;
    for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
    const std::string count = min_len == max_len ? std::to_string(min_len) : std::to_string(min_len) + " to " + std::to_string(max_len);
    if (v.size() < min_len || v.size() > max_len)
      m_.fail(key, "a sequence of " + count + " of: " + names, std::to_string(v.size()) + " entries");
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (std::find(allowed.begin(), allowed.end(), v[i]) == allowed.end())
        m_.fail(key, "entries out of: " + names, io::quote(v[i]) + " (entry " + std::to_string(i) + ")");
      for (std::size_t j = 0; j < i; ++j)
        if (v[j] == v[i]) m_.fail(key, "each entry once", io::quote(v[i]) + " twice");
    }
    return v;
  }
  controllers::NumericTable csv_table(const std::string& key, std::size_t max_bytes) override;
  const TickClock& clock() const override { return clk_; }
  double surface_limit_rad(int surface) const override {
    if (!ctx_.plant || surface < 0 || surface > 2) throw std::logic_error("surface_limit_rad: no actuators here");
    return ctx_.plant->actuators[static_cast<std::size_t>(surface)].limit;
  }
  [[noreturn]] void fail_at(const std::string& file, long line, long column, const std::string& what) override {
    throw yamlcfg::ConfigError(yamlcfg::Mark{file, static_cast<int>(line), static_cast<int>(column)}, table_key_, what);
  }
  std::unique_ptr<controllers::ParamReader> map(const std::string& key) override {
    Map& from = m_.has(key) || !fallback_ ? m_ : *fallback_;
    return std::make_unique<MapReader>(from.map(key), clk_, nullptr, ctx_);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& found) override {
    m_.fail(key, expected, found);
  }
  void done() override { m_.done(); }

 private:
  static Bounds bounds(const controllers::Range& r) { return {r.lo, r.hi, r.lo_open, r.hi_open}; }
  Map m_;
  const TickClock& clk_;
  Map* fallback_;
  CaseContext ctx_;
  std::string table_key_;  // the key path of the last csv_table(), for fail_at's messages
};

/// `initial_state` (docs/physics.md "Initial state and switches"): from trim plus an optional offset, or a given state.
/// Needs the SAS's switch and the actuators' limits read first.
InitialStateParams load_initial_state(Map m, const Scenario& sc) {
  InitialStateParams p;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  if (m.choice("from", "trim", {"trim", "given"}) == "given") {
    // Asked first, so that the reason comes before any missing given value.
    if (sc.sas_enabled)
      m.fail("from", "from: trim while sas.enabled is true (a given state has no trim for the SAS to work about; "
             "set sas.enabled: false)", "given");
    p.from = InitialStateParams::From::given;
    p.p_T = m.vec3("position_m");
    p.v_T = m.vec3("velocity_mps");
    p.euler = m.vec3("attitude_deg") * units::kRadPerDeg;
    p.w_B = m.vec3("rates_deg_s") * units::kRadPerDeg;
    p.surfaces = m.vec3("surfaces_deg", zero) * units::kRadPerDeg;
    for (int i = 0; i < 3; ++i) {
      const double lim = sc.plant.actuators[i].limit;
      if (std::fabs(p.surfaces(i)) > lim)
        m.fail("surfaces_deg", "deflections within the actuators' limits (|d| <= " + show(lim * units::kDegPerRad) +
               " deg for " + (i == 0 ? "the elevator" : i == 1 ? "the aileron" : "the rudder") + ")",
               show(p.surfaces(i) * units::kDegPerRad) + " deg");
    }
  } else if (m.has("offset")) {
    Map o = m.map("offset");
    p.has_offset = true;
    p.p_T = o.vec3("position_m", zero);
    p.v_T = o.vec3("velocity_mps", zero);
    p.euler = o.vec3("attitude_deg", zero) * units::kRadPerDeg;
    p.w_B = o.vec3("rates_deg_s", zero) * units::kRadPerDeg;
    o.done();
  }
  m.done();
  return p;
}

/// `environment` (optional): gravity along +z_T, default standard gravity.
void load_environment(Map& r, models::PlantParams& plant) {
  double g = units::kStandardGravity;
  if (r.has("environment")) {
    Map e = r.map("environment");
    g = e.num("gravity_mps2", g, Bounds::nonnegative());
    e.done();
  }
  plant.gravity_T = Eigen::Vector3d(0, 0, g);
}

controllers::NumericTable MapReader::csv_table(const std::string& key, std::size_t max_bytes) {
  const std::string named = m_.str(key);
  if (named.empty()) m_.fail(key, "a file name", "an empty string");
  // Relative to the file that holds the key (an include's own directory), like `include:` itself;
  // a --set has no file: the working directory.
  const yamlcfg::Mark mk = m_.mark(key);
  const std::string path = named.front() == '/' || mk.line == 0 ? named : loaded_dir(mk.file) + "/" + named;
  table_key_ = (m_.path().empty() ? "" : m_.path() + ".") + key;
  const std::string bytes = read_data_file(m_, key, path, max_bytes);
  if (ctx_.digest_material) {
    std::string& d = *ctx_.digest_material;
    d += "file " + std::to_string(path.size()) + ":" + path + " " + std::to_string(bytes.size()) + ":";
    d += bytes;
    d += "\n";
  }
  controllers::NumericTable t;
  t.file = path;
  bool header = true;
  io::CsvLimits limits;
  limits.max_fields = 16;         // t_s and three surfaces, with room for a message about more
  limits.max_field_bytes = 64;    // a number is at most 32
  try {
    io::read_csv(bytes, [&](const io::CsvRecord& rec) {
      if (io::trim_blanks(rec.text).empty()) return;  // blank lines (a trailing one) carry nothing
      if (header) {
        header = false;
        t.header_line = rec.line;
        for (std::size_t j = 0; j < rec.fields.size(); ++j) {
          const std::string name(io::trim_blanks(rec.fields[j]));
          if (name.empty()) fail_at(path, rec.line, rec.columns[j], "expected a column name, found an empty field");
          t.names.push_back(name);
          t.name_columns.push_back(rec.columns[j]);
        }
        return;
      }
      if (rec.fields.size() != t.names.size())
        fail_at(path, rec.line, 1, "expected " + std::to_string(t.names.size()) + " fields as in the header, found " +
                                       std::to_string(rec.fields.size()));
      controllers::NumericTable::Row row;
      row.line = rec.line;
      for (std::size_t j = 0; j < rec.fields.size(); ++j) {
        const auto v = io::parse_number(rec.fields[j], false);
        if (!v)
          fail_at(path, rec.line, rec.columns[j], "column " + t.names[j] + ": expected a decimal number, found " +
                                                      io::quote(io::trim_blanks(rec.fields[j])));
        row.values.push_back(*v);
        row.columns.push_back(rec.columns[j]);
      }
      t.rows.push_back(std::move(row));
    }, limits);
  } catch (const io::CsvError& e) {
    const std::string w = e.what();  // "line:column: what"
    const auto colon = w.find(": ");
    fail_at(path, e.line, e.column, colon == std::string::npos ? w : w.substr(colon + 2));
  }
  if (header) fail_at(path, 1, 1, "expected a header line (t_s and de_deg, da_deg or dr_deg), found an empty file");
  return t;
}

/// Case keys: the case's own value, else case_defaults', else the built-in default.
struct CaseReader {
  Map c;
  Map* defaults;
  bool has(const std::string& k) { return c.has(k) || (defaults && defaults->has(k)); }
  Map& src(const std::string& k) { return c.has(k) || !defaults ? c : *defaults; }
  double num(const std::string& k, Bounds b) { return src(k).num(k, b); }
  double num(const std::string& k, double def, Bounds b) { return src(k).num(k, def, b); }
};

/// The response-test keys: the signal's own (its reader's), then when the input starts and when
/// control comes back on.
void load_response(CaseReader& r, CaseSpec& s, const controllers::InputType& type, const TickClock& clk,
                   CaseContext ctx) {
  MapReader keys(r.c, clk, r.defaults, ctx);
  s.signal = type.read(keys);
  s.input_start_s = r.num("input_start_s", Bounds::nonnegative());
  whole_ticks(r.src("input_start_s"), "input_start_s", s.input_start_s, clk);
  s.reengage_after_s = r.num("reengage_after_s", Bounds::nonnegative());
  whole_ticks(r.src("reengage_after_s"), "reengage_after_s", s.reengage_after_s, clk);
}

/// Control OFF / ON times; OFF must come before a response test's input.
void load_sas_times(CaseReader& r, CaseSpec& s, bool response, const TickClock& clk) {
  if (r.has("sas_off_s") && s.input != "alpha_sweep") {
    s.sas_off_s = r.num("sas_off_s", Bounds::nonnegative());
    whole_ticks(r.src("sas_off_s"), "sas_off_s", *s.sas_off_s, clk);
    if (response && *s.sas_off_s > s.input_start_s)
      r.src("sas_off_s").fail("sas_off_s", "control OFF at or before the input starts (" + show(s.input_start_s) + " s)",
                              show(*s.sas_off_s) + " s");
  }
  if (r.c.has("sas_on_s")) {
    s.sas_on_s = r.c.num("sas_on_s", Bounds::nonnegative());
    whole_ticks(r.c, "sas_on_s", *s.sas_on_s, clk);
  }
}

/// The α-sweep's wind ramp, which must end within the record.
void load_ramp(Map& c, CaseSpec& s, const TickClock& clk) {
  s.wind_end_mps = c.num("wind_end_mps", Bounds::open(0.0, 100.0));
  s.ramp_start_s = c.num("ramp_start_s", Bounds::nonnegative());
  s.ramp_duration_s = c.num("ramp_duration_s", Bounds::positive());
  whole_ticks(c, "ramp_start_s", s.ramp_start_s, clk);
  whole_ticks(c, "ramp_duration_s", s.ramp_duration_s, clk);
  if (s.ramp_start_s + s.ramp_duration_s > s.duration_s + 1e-12)
    c.fail("ramp_duration_s", "a ramp that ends within duration_s (" + show(s.duration_s) + " s)",
           "ends at " + show(s.ramp_start_s + s.ramp_duration_s) + " s");
}

/// The keys a signal's reader takes from a case, found by running it on stand-in values: the
/// readers stay the one list of their keys.
class KeyRecorder final : public controllers::ParamReader {
 public:
  struct Stop {};  // a reader's fail() on a stand-in value: the keys read so far are all there are
  explicit KeyRecorder(std::vector<std::string>& keys) : keys_(keys) {}
  double num(const std::string& key, const controllers::Range& r) override {
    note(key);
    return num_stand_in(r);
  }
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t) override {
    note(key);
    return lo;
  }
  controllers::Duration duration(const std::string& key, Tick min_ticks) override {
    note(key);
    return {1.0, std::max<Tick>(min_ticks, 1)};
  }
  std::string choice(const std::string& key, const std::vector<std::string>& allowed) override {
    note(key);
    return allowed.empty() ? std::string() : allowed.front();
  }
  std::vector<double> num_list(const std::string& key, std::size_t min_len, std::size_t,
                               const controllers::Range& r) override {
    note(key);
    return std::vector<double>(std::max<std::size_t>(min_len, 1), num_stand_in(r));
  }
  std::vector<std::string> choice_list(const std::string& key, const std::vector<std::string>& allowed,
                                       std::size_t min_len, std::size_t) override {
    note(key);
    return std::vector<std::string>(std::max<std::size_t>(min_len, 1), allowed.empty() ? std::string() : allowed.front());
  }
  controllers::NumericTable csv_table(const std::string& key, std::size_t) override {
    note(key);
    throw Stop{};  // no file to read: the keys so far are all
  }
  const TickClock& clock() const override { return clk_; }
  double surface_limit_rad(int) const override { return 1.0; }
  [[noreturn]] void fail_at(const std::string&, long, long, const std::string&) override { throw Stop{}; }
  std::unique_ptr<controllers::ParamReader> map(const std::string& key) override {
    note(key);
    return std::make_unique<KeyRecorder>(nested_);  // a section's own keys are not the case's
  }
  [[noreturn]] void fail(const std::string&, const std::string&, const std::string&) override { throw Stop{}; }
  void done() override {}

 private:
  void note(const std::string& key) {
    if (std::find(keys_.begin(), keys_.end(), key) == keys_.end()) keys_.push_back(key);
  }
  static double num_stand_in(const controllers::Range& r) {
    if (std::isfinite(r.hi) && !r.hi_open) return r.hi;
    if (std::isfinite(r.lo)) return std::isfinite(r.hi) ? 0.5 * (r.lo + r.hi) : r.lo + 1;
    return std::isfinite(r.hi) ? r.hi - 1 : 1;
  }
  std::vector<std::string>& keys_;
  std::vector<std::string> nested_;
  TickClock clk_;
};

/// Every key a case accepts, whatever its input: what an unknown key's message lists.
const std::vector<std::string>& case_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"id", "table4", "input", "surface", "wind_mps", "duration_s"};
    for (const auto& t : controllers::input_types()) {
      KeyRecorder rec(k);
      try {
        t.read(rec);
      } catch (const KeyRecorder::Stop&) {
      } catch (const std::exception&) {
      }
    }
    for (const char* key : {"input_start_s", "reengage_after_s", "sas_off_s", "sas_on_s", "wind_end_mps",
                            "ramp_start_s", "ramp_duration_s", "initial_state"})
      k.emplace_back(key);
    return k;
  }();
  return keys;
}

/// A config name that becomes part of a file name (sim/config/names.hpp), or the error.
void check_name(Map& m, const std::string& key, const std::string& name, bool is_key) {
  const std::string problem = safe_name_problem(name);
  if (problem.empty()) return;
  const std::string found = io::quote(name) + " (" + problem + ")";
  if (is_key) m.fail_key(key, safe_name_rule(), found);
  m.fail(key, safe_name_rule(), found);
}

CaseSpec load_case(Map c, Map* defaults, const Scenario& sc, const InitialStateParams& initial,
                   std::map<std::string, yamlcfg::Mark>& ids, CaseContext ctx) {
  CaseSpec s;
  CaseReader r{c, defaults};
  s.id = c.str("id");
  check_name(c, "id", s.id, false);
  if (const auto [it, fresh] = ids.emplace(s.id, c.mark("id")); !fresh)
    c.fail("id", "a case id not used by another case",
           io::quote(s.id) + " again (first at " + yamlcfg::to_string(it->second) + ")");
  s.table4_id = c.str("table4", "#" + s.id);
  // A response test names a signal (controllers::input_types()); hold and alpha_sweep are static.
  std::vector<std::string> inputs;
  for (const auto& t : controllers::input_types()) inputs.push_back(t.name);
  inputs.insert(inputs.end(), {"hold", "alpha_sweep"});
  s.input = c.choice("input", inputs);
  const controllers::InputType* signal = nullptr;
  for (const auto& t : controllers::input_types())
    if (s.input == t.name) signal = &t;
  const bool response = signal != nullptr;
  if (signal && signal->own_surfaces) {
    // A recorded command names its surfaces and gives its deflections in its file's columns.
    for (const char* k : {"surface", "amplitude_deg", "pulse_width_s"})
      if (c.has(k) && !(signal->takes_amplitude && std::string(k) == "amplitude_deg"))
        c.fail_key(k, std::string("no ") + k + " with input: " + signal->name + " (" + signal->own_surfaces_note + ")",
                   std::string(k) + " given");
  } else {
    const std::string surf = c.choice("surface", response ? "" : "none", {"elevator", "aileron", "rudder", "none"});
    if (surf.empty()) c.fail("surface", "elevator, aileron or rudder for a response test", "nothing");
    if (surf != "none")
      s.surface = surf == "elevator" ? models::kElevator : surf == "aileron" ? models::kAileron : models::kRudder;
    if (response && !s.surface) c.fail("surface", "elevator, aileron or rudder for a response test", "none");
  }
  const TickClock& clk = sc.clock;
  s.wind_mps = r.num("wind_mps", Bounds::open(0.0, 100.0));
  s.duration_s = r.num("duration_s", Bounds::positive());
  whole_ticks(r.src("duration_s"), "duration_s", s.duration_s, clk);
  if (response) load_response(r, s, *signal, clk, ctx);
  if (signal && signal->own_surfaces) s.surface = static_cast<models::Surface>(s.signal->own_surface());
  if (signal && s.signal->on_run_clock()) {
    // The command must reach past the input's start, or nothing of it is flown.
    if (s.signal->end() <= static_cast<Tick>(std::llround(s.input_start_s / clk.tick_s)))
      c.fail("file", "a command whose last row comes after input_start_s (" + show(s.input_start_s) +
                         " s: rows before it are not flown)", "its last row at " + show(clk.seconds(s.signal->end())) + " s");
  }
  load_sas_times(r, s, response, clk);
  if (s.input == "alpha_sweep") load_ramp(c, s, clk);
  else s.wind_end_mps = s.wind_mps;
  // The case's own initial_state replaces the top level's as a whole.
  s.initial_state = c.has("initial_state") ? load_initial_state(c.map("initial_state"), sc) : initial;
  c.done(case_keys());
  return s;
}

void load_clock(Map m, TickClock& clk) {
  clk.tick_s = m.num("tick_s", Bounds::closed(1e-9, 1e-3));
  m.done();
}

void load_cables(Map m, models::PlantParams& plant) {
  const auto names = m.keys();
  // None is a free body (`cables: {}`), which needs initial_state.from: given (checked with the cases).
  if (names.size() > 8) m.fail_here("expected 0 to 8 cables, found " + std::to_string(names.size()));
  for (const auto& n : names) {
    check_name(m, n, n, true);  // it names the run files' tension columns (T_<name>_N)
    plant.cables.push_back(load_cable(m.map(n), n, plant.airframe));
  }
  m.done();
}

void load_actuators(Map m, models::PlantParams& plant) {
  plant.actuators[models::kElevator] = load_actuator(m.map("elevator"));
  plant.actuators[models::kAileron] = load_actuator(m.map("aileron"));
  plant.actuators[models::kRudder] = load_actuator(m.map("rudder"));
  m.done();
}

TunnelParams load_tunnel(Map t, const TickClock& clk) {
  TunnelParams p;
  p.width_m = t.num("width_m", Bounds::positive());
  p.height_m = t.num("height_m", Bounds::positive());
  Map tu = t.map("turbulence");
  p.turbulence.intensity = tu.num("intensity_pct", Bounds::closed(0.0, 20.0)) / 100.0;
  p.turbulence.length_scale_m = tu.num("length_scale_m", Bounds::positive());
  p.turbulence.update_s = tu.num("update_s", Bounds::positive());
  whole_ticks(tu, "update_s", p.turbulence.update_s, clk, clk.tick_s);
  tu.done();
  t.done();
  return p;
}

EnvelopeParams load_envelope(Map e, const TunnelParams& tunnel) {
  EnvelopeParams p;
  p.enabled = e.boolean("enabled", p.enabled);
  // Switched off, the envelope needs no limits (`envelope: {enabled: false}`).
  if (!p.enabled && e.keys().size() == 1) {
    e.done();
    return p;
  }
  p.position_limit_m = e.vec3("position_limit_m", Bounds::positive());
  p.attitude_limit = e.vec3("attitude_limit_deg", Bounds::open_closed(0.0, 180.0)) * units::kRadPerDeg;
  p.guard_fraction = e.num("guard_fraction", Bounds::open_closed(0.0, 1.0));
  // Only y and z meet a wall (the loop skips x; its 1e9 only fills the slot).
  const Eigen::Vector3d half(0.5 * tunnel.width_m * 1e9, 0.5 * tunnel.width_m, 0.5 * tunnel.height_m);
  for (int i = 1; i < 3; ++i)
    if (p.position_limit_m(i) >= half(i))
      e.fail("position_limit_m", "limits inside the test section (|y| < " + show(half(1)) +
             " m, |z| < " + show(half(2)) + " m)", show(p.position_limit_m(i)) + " m");
  e.done();
  return p;
}

ComputerParams load_computer(Map c, const TickClock& clk) {
  ComputerParams p;
  p.period_s = c.num("period_s", Bounds::positive());
  whole_ticks(c, "period_s", p.period_s, clk, clk.tick_s);
  p.output_delay_s = c.num("output_delay_s", p.output_delay_s, Bounds::nonnegative());
  whole_ticks(c, "output_delay_s", p.output_delay_s, clk);
  p.command_bits = static_cast<int>(c.integer("command_bits", p.command_bits, 0, 24));
  if (p.command_bits == 1) c.fail("command_bits", "0 (exact) or 2..24 bits", "1");
  c.done();
  return p;
}

/// The control law: `type:` (default: the first of controllers::law_types(), sas) picks the
/// law, whose own reader takes the other keys.
std::shared_ptr<const controllers::ControlLaw> load_law(Map s, const TickClock& clk, bool& enabled) {
  enabled = s.boolean("enabled", true);
  const auto& types = controllers::law_types();
  std::string type = types.front().name;
  // Asked for only when present, so that without it the keys an unknown-key error lists are the
  // law's own, as they were before laws had a type.
  if (s.has("type")) {
    std::vector<std::string> names;
    for (const auto& t : types) names.push_back(t.name);
    type = s.choice("type", names);
  }
  MapReader keys(s, clk);
  std::shared_ptr<const controllers::ControlLaw> law;
  for (const auto& t : types)
    if (type == t.name) law = t.read(keys);
  s.done();
  return law;
}

IntegratorParams load_integrator(Map i, const TickClock& clk) {
  IntegratorParams p;
  const std::string t = i.choice("type", {"rk4", "arkode_erk", "cvode_bdf", "cvode_adams"});
  p.kind = t == "rk4" ? IntegratorKind::rk4
         : t == "arkode_erk" ? IntegratorKind::arkode_erk
         : t == "cvode_bdf" ? IntegratorKind::cvode_bdf : IntegratorKind::cvode_adams;
  // Tolerances steer the adaptive kinds only; the fixed-step one takes its longest step.
  p.rtol = i.num("rtol", p.rtol, Bounds::closed(1e-14, 1e-2));
  p.atol = i.num("atol", p.atol, Bounds::closed(1e-16, 1.0));
  // The fixed-step kinds' step; the adaptive kinds' upper bound on theirs.
  p.max_step_s = i.num("max_step_s", p.max_step_s, Bounds::open_closed(0.0, 0.1));
  whole_ticks(i, "max_step_s", p.max_step_s, clk, clk.tick_s);
  p.max_steps = i.integer("max_steps", p.max_steps, 1, 1000000000);
  i.done();
  return p;
}

TrimParams load_trim(Map t) {
  TrimParams p;
  p.tolerance = t.num("tolerance", Bounds::closed(1e-14, 1e-6));
  p.max_iterations = t.integer("max_iterations", p.max_iterations, 1, 100000);
  t.done();
  return p;
}

/// The variants' names; Scenario::imus gets those of `only` (all when it is empty).
std::set<std::string> load_imus(Map im, Scenario& sc, const std::string& dir, const std::vector<std::string>& only) {
  std::set<std::string> names;
  for (const auto& n : im.keys()) {
    check_name(im, n, n, true);
    names.insert(n);
    if (only.empty() || std::find(only.begin(), only.end(), n) != only.end())
      sc.imus[n] = load_suite(im.map(n), n, sc.clock, sc.plant.airframe, dir);
    else
      im.consume(n);
  }
  if (names.empty()) im.fail_here("expected at least one sensor variant");
  im.done();
  return names;
}

RunDefaults load_run(Map run, const Scenario& sc, const std::set<std::string>& variants) {
  RunDefaults p;
  p.log_rate_hz = run.num("log_rate_hz", Bounds::positive());
  whole_ticks(run, "log_rate_hz", 1.0 / p.log_rate_hz, sc.clock, sc.clock.tick_s);
  p.seed = static_cast<std::uint64_t>(
      run.integer("seed", static_cast<std::int64_t>(p.seed), 0, std::numeric_limits<std::int64_t>::max()));
  p.imus = run.str_list("imus");
  for (const auto& n : p.imus)
    if (!variants.count(n)) run.fail("imus", "names of variants defined under imus:", io::quote(n));
  if (p.imus.empty()) run.fail("imus", "at least one sensor variant", "an empty list");
  if (run.has("timeout_s")) p.timeout_s = run.num("timeout_s", Bounds::positive());
  p.max_output_bytes = static_cast<std::uint64_t>(run.integer(
      "max_output_bytes", static_cast<std::int64_t>(p.max_output_bytes), 1, std::numeric_limits<std::int64_t>::max()));
  run.done();
  return p;
}

SweepDefaults load_sweep(Map s, const Scenario& sc, const std::set<std::string>& variants) {
  SweepDefaults p;
  p.case_id = s.str("case", p.case_id);
  p.base = s.str("base", p.base);
  if (!variants.count(p.base)) s.fail("base", "a variant defined under imus:", io::quote(p.base));
  if (s.has("bits")) {
    p.bits.clear();
    for (double b : s.num_list("bits", 1, 64, Bounds::closed(2, 24))) {
      if (b != std::floor(b)) s.fail("bits", "whole numbers of bits", show(b));
      p.bits.push_back(static_cast<int>(b));
    }
  }
  if (s.has("update_ms")) {
    p.update_s.clear();
    for (double u : s.num_list("update_ms", 1, 64, Bounds::positive())) {
      Tick t;
      if (!sc.clock.to_ticks(u / 1000, t)) s.fail("update_ms", "periods that are whole numbers of ticks", show(u) + " ms");
      p.update_s.push_back(u / 1000);
    }
  }
  p.seeds = static_cast<int>(s.integer("seeds", p.seeds, 1, 1000));
  s.done();
  return p;
}

void load_cases(Map& r, Scenario& sc, std::string& data_digest) {
  std::optional<Map> defaults;
  if (r.has("case_defaults")) defaults = r.map("case_defaults");
  const InitialStateParams initial =
      r.has("initial_state") ? load_initial_state(r.map("initial_state"), sc) : InitialStateParams{};
  std::map<std::string, yamlcfg::Mark> ids;  // id -> where it is first defined
  const CaseContext ctx{&sc.plant, &data_digest};
  for (Map c : r.map_list("cases"))
    sc.cases.push_back(load_case(c, defaults ? &*defaults : nullptr, sc, initial, ids, ctx));
  if (sc.cases.empty()) r.fail("cases", "at least one case", "an empty list");
  // A free body has no equilibrium to trim to: every case must start from a given state.
  if (sc.plant.cables.empty())
    for (const CaseSpec& c : sc.cases)
      if (c.initial_state.from == InitialStateParams::From::trim)
        r.fail("cables", "cables, or initial_state.from: given for a free body (no cables: no trim to start from)",
               "no cables and initial_state.from: trim (case " + io::quote(c.id) + ")");
  if (defaults) {
    // Keys only the response tests use may go unread when every case overrides them.
    std::vector<std::string> keys = {"wind_mps", "duration_s", "sas_off_s", "input_start_s", "reengage_after_s"};
    for (const auto& t : controllers::input_types())
      if (t.section) keys.push_back(t.section);
    for (const auto& k : keys)
      if (defaults->has(k)) defaults->consume(k);
    defaults->done(keys);
  }
}

/// Test-only: deliberate faults in named cases (docs/robustness.md "Contained failures").
std::vector<FaultParams> load_faults(Map& r, const std::vector<CaseSpec>& cases) {
  static const std::vector<std::string> kinds = {"rhs_nan", "rhs_error", "step_limit", "impossible_tolerance",
                                                 "trim_fail", "envelope", "controller_throw", "slow_rhs"};
  std::vector<FaultParams> out;
  for (Map f : r.map_list("faults")) {
    FaultParams fp;
    fp.case_id = f.str("case");
    bool known = false;
    for (const auto& c : cases) known = known || c.id == fp.case_id;
    if (!known) f.fail("case", "the id of a case under cases:", io::quote(fp.case_id));
    const std::string k = f.choice("kind", kinds);
    fp.kind = static_cast<FaultKind>(std::find(kinds.begin(), kinds.end(), k) - kinds.begin());
    fp.at_s = f.num("at_s", fp.at_s, Bounds::nonnegative());
    fp.state = static_cast<int>(f.integer("state", fp.state, 0, models::sx::kSize - 1));
    f.done();
    out.push_back(fp);
  }
  return out;
}

}  // namespace

// The mappings the schema makes optional: a --set may reach a key inside one that the files leave
// out (yaml_reader.hpp load). Keep in step with the readers below and in sensors_load.cpp.
const std::vector<std::string>& optional_mappings() {
  static const std::vector<std::string> p = {
      "case_defaults", "case_defaults.mseq", "cases[*].mseq", "sweep", "environment",
      "initial_state", "initial_state.offset", "cases[*].initial_state", "cases[*].initial_state.offset",
      "imus.*.gyro.clock", "imus.*.accel.clock", "imus.*.vertical_gyro.clock", "imus.*.position.clock",
      "imus.*.heading.clock",
      "imus.*.*.stages[*].gauss_markov", "imus.*.*.stages[*].dac", "imus.*.*.stages[*].filter",
      "imus.*.*.stages[*].adc", "imus.*.*.stages[*].compensation"};
  return p;
}

namespace {

const yamlcfg::Schema& schema() {
  static const yamlcfg::Schema s = [] {
    yamlcfg::Schema out;
    out.optional_mappings = optional_mappings();
    out.new_keys = chain_parameter_keys();
    out.resolve = [](yamlcfg::Value& root, const yamlcfg::Editor& edit, std::vector<yamlcfg::CopiedSubtree>& copies) {
      resolve_derived_variants(root, edit, copies);
    };
    return out;
  }();
  return s;
}

std::string absolute_path(const std::string& p) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path a = fs::absolute(p, ec);
  return ec ? p : a.lexically_normal().string();
}

/// The file names a config holds, as the loader reads them, made absolute: the resolved config
/// is read from the run directory, not from where the names were relative to.
void absolute_file_names(yamlcfg::Value& root, const std::string& config_dir) {
  using yamlcfg::Value;
  const auto fix = [](Value& v, const std::string& dir) {
    if (v.kind != Value::Kind::scalar || v.text.empty() || v.text.front() == '/') return;
    v.text = absolute_path(dir.empty() ? v.text : dir + "/" + v.text);
  };
  for (yamlcfg::Entry& top : root.entries) {
    if (top.key == "cases" && top.value.kind == Value::Kind::sequence) {
      // A recorded command is relative to the file that holds its key; from a --set, to the
      // working directory (MapReader::csv_table).
      for (Value& c : top.value.items)
        for (yamlcfg::Entry& e : c.entries)
          if (e.key == "file") fix(e.value, e.value.mark.line == 0 ? "" : loaded_dir(e.value.mark.file));
    }
    if (top.key == "imus" && top.value.kind == Value::Kind::mapping) {
      // A calibration file is relative to the root config's directory (sensors_load.cpp).
      for (yamlcfg::Entry& variant : top.value.entries)
        for (yamlcfg::Entry& chain : variant.value.entries)
          for (yamlcfg::Entry& k : chain.value.entries)
            if (k.key == "stages")
              for (Value& stage : k.value.items)
                for (yamlcfg::Entry& se : stage.entries)
                  if (se.key == "compensation")
                    for (yamlcfg::Entry& ce : se.value.entries)
                      if (ce.key == "calibration_file") fix(ce.value, config_dir);
    }
  }
}

std::string resolved_text(const yamlcfg::Loaded& loaded, const std::string& path) {
  yamlcfg::Value root = *loaded.root;
  absolute_file_names(root, loaded_dir(path));
  std::string head = "# The configuration as flown, resolved by wtsim from " + io::quote(path) +
                     ": includes merged, derived variants\n# written out, "
                     "overrides and --set applied. `wtsim run` reads it as it is.\n";
  return head + yamlcfg::emit_yaml(root);
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides, const LoadOptions& options) {
  // From the earlier tree, what this load skips unread is not copied: the shared chains (read
  // through the variants' aliases), the variants not asked for, the cases when not loaded.
  std::vector<yamlcfg::Unread> unread;
  if (!options.reread_files) {
    unread.push_back({"rig_instruments", {}});
    if (!options.only_imus.empty()) unread.push_back({"imus", options.only_imus});
    if (!options.cases)
      for (const char* k : {"case_defaults", "initial_state", "cases", "faults"}) unread.push_back({k, {}});
  }
  const yamlcfg::Loaded loaded = yamlcfg::load(
      path, overrides, schema(), options.reread_files ? yamlcfg::Reuse::checked : yamlcfg::Reuse::trusted, unread);
  Map r = yamlcfg::root(loaded);
  Scenario sc;
  sc.source = path;
  if (options.digest) sc.config_sha256 = io::sha256_hex(loaded.digest_material);
  // Sections in the order they are read: a later one may check against an earlier one.
  load_clock(r.map("clock"), sc.clock);
  sc.plant.airframe = load_airframe(r.map("airframe"));
  sc.plant.aero = load_aero(r.map("aero"));
  load_cables(r.map("cables"), sc.plant);
  load_environment(r, sc.plant);
  load_actuators(r.map("actuators"), sc.plant);
  sc.tunnel = load_tunnel(r.map("tunnel"), sc.clock);
  sc.envelope = load_envelope(r.map("envelope"), sc.tunnel);
  sc.computer = load_computer(r.map("computer"), sc.clock);
  sc.law = load_law(r.map("sas"), sc.clock, sc.sas_enabled);
  sc.integrator = load_integrator(r.map("integrator"), sc.clock);
  sc.trim = load_trim(r.map("trim"));
  // Shared chain definitions the variants reuse by YAML alias; read through the variants.
  if (r.has("rig_instruments")) r.consume("rig_instruments");
  const std::set<std::string> variants = load_imus(r.map("imus"), sc, loaded_dir(path), options.only_imus);
  sc.run = load_run(r.map("run"), sc, variants);
  if (r.has("sweep")) sc.sweep = load_sweep(r.map("sweep"), sc, variants);
  // The recorded commands' bytes enter the digest too: config_sha256 covers every byte a run read.
  if (options.cases) {
    std::string data_digest;
    load_cases(r, sc, data_digest);
    if (options.digest && !data_digest.empty()) sc.config_sha256 = io::sha256_hex(loaded.digest_material + data_digest);
    if (r.has("faults")) sc.faults = load_faults(r, sc.cases);
  } else {
    for (const char* k : {"case_defaults", "initial_state", "cases", "faults"})
      if (r.has(k)) r.consume(k);
  }
  r.done();
  for (const auto& o : loaded.overrides) sc.overrides.push_back({o.key, o.value, o.place});
  sc.sets = loaded.sets;
  if (options.resolved_text) sc.resolved_yaml = resolved_text(loaded, path);
  return sc;
}

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::rhs_nan: return "rhs_nan";
    case FaultKind::rhs_error: return "rhs_error";
    case FaultKind::step_limit: return "step_limit";
    case FaultKind::impossible_tolerance: return "impossible_tolerance";
    case FaultKind::trim_fail: return "trim_fail";
    case FaultKind::envelope: return "envelope";
    case FaultKind::controller_throw: return "controller_throw";
    case FaultKind::slow_rhs: return "slow_rhs";
  }
  return "?";
}

const char* to_string(std::optional<models::Surface> s) {
  if (!s) return "none";
  switch (*s) {
    case models::kElevator: return "elevator";
    case models::kAileron: return "aileron";
    case models::kRudder: return "rudder";
  }
  return "?";
}

}  // namespace wtsim::sim
