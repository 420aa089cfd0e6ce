#include "sim/analysis/dispersions.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "models/common/random.hpp"
#include "sim/config/yaml_reader.hpp"
#include "sim/io/text.hpp"

namespace wtsim::sim {
namespace {

using yamlcfg::Bounds;
using yamlcfg::ConfigError;
using yamlcfg::Map;
using yamlcfg::Value;

constexpr std::size_t kMaxEntries = 10000;
constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kSqrt2Pi = 2.50662827463100050242;  // √(2π)
// Below this a truncated normal is nearly a uniform, and redrawing (--method random) would take
// more than 12 draws on average per accepted one (2Φ(0.1) − 1 = 0.080).
constexpr double kMinTruncateSigma = 0.1;

// ---------------------------------------------------------------------------------------------
// Nominal values: a key path into the resolved configuration

struct Step {
  std::string key;
  bool is_index = false;
  std::size_t index = 0;
};

// "a.b[2].c" into steps; empty when the text is not a key path.
std::vector<Step> parse_path(const std::string& path) {
  std::vector<Step> steps;
  const std::size_t n = path.size();
  std::size_t i = 0;
  while (true) {
    const std::size_t start = i;
    while (i < n && path[i] != '.' && path[i] != '[' && path[i] != ']') ++i;
    if (i == start) return {};
    steps.push_back(Step{path.substr(start, i - start), false, 0});
    while (i < n && path[i] == '[') {
      const std::size_t digits = ++i;
      while (i < n && path[i] >= '0' && path[i] <= '9') ++i;
      if (i == digits || i == n || path[i] != ']') return {};
      Step s;
      s.is_index = true;
      const auto [end, ec] = std::from_chars(path.data() + digits, path.data() + i, s.index);
      if (ec != std::errc() || end != path.data() + i) return {};
      steps.push_back(s);
      ++i;
    }
    if (i == n) break;
    if (path[i] != '.') return {};
    ++i;
  }
  return steps;
}

// A plain scalar that parses fully as a finite double (a leading '+' allowed, as YAML writes it).
bool parse_number(const YAML::Node& n, double& out) {
  if (!n.IsScalar() || n.Tag() != "?") return false;  // "!" : quoted, a string whatever it holds
  std::string t = n.Scalar();
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  if (t.empty()) return false;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out, std::chars_format::general);
  return ec == std::errc() && end == t.data() + t.size() && std::isfinite(out);
}

std::string describe_node(const YAML::Node& n) {
  if (n.IsMap()) return "a mapping";
  if (n.IsSequence()) return "a sequence";
  if (n.IsNull()) return "null";
  return "the string " + io::quote(n.Scalar());
}

// The number at `path` below `root`; false and `why` ("aero.derivatives has no key Cm_qq", "a
// mapping") when there is none.
bool find_number(const YAML::Node& root, const std::string& path, double& value, std::string& why,
                 bool& missing) {
  missing = true;
  const std::vector<Step> steps = parse_path(path);
  if (steps.empty()) {
    why = "not a key path: keys joined by '.', sequence indices like stages[2]";
    return false;
  }
  YAML::Node cur = root;  // reset() rebinds; `=` would assign into the referenced node
  std::string shown;
  for (const Step& s : steps) {
    const std::string where = shown.empty() ? "the configuration's root" : shown;
    if (s.is_index) {
      if (!cur.IsSequence()) {
        why = where + " is " + describe_node(cur) + ", not a sequence to index";
        return false;
      }
      if (s.index >= cur.size()) {
        why = where + " has " + std::to_string(cur.size()) + " items, no [" + std::to_string(s.index) + "]";
        return false;
      }
      const YAML::Node next = cur[s.index];
      cur.reset(next);
      shown += "[" + std::to_string(s.index) + "]";
    } else {
      if (!cur.IsMap()) {
        why = where + " is " + describe_node(cur) + ", not a mapping with key " + s.key;
        return false;
      }
      YAML::Node next;
      bool found = false;
      for (const auto& kv : cur)
        if (kv.first.IsScalar() && kv.first.Scalar() == s.key) {
          next.reset(kv.second);
          found = true;
          break;
        }
      if (!found) {
        why = where + " has no key " + s.key;
        return false;
      }
      cur.reset(next);
      shown += (shown.empty() ? "" : ".") + s.key;
    }
  }
  missing = false;
  if (!parse_number(cur, value)) {
    why = describe_node(cur);
    return false;
  }
  return true;
}

YAML::Node parse_resolved(const Scenario& sc) {
  if (sc.resolved_yaml.empty()) throw std::invalid_argument("dispersions: the scenario holds no resolved configuration");
  return YAML::Load(sc.resolved_yaml);
}

// ---------------------------------------------------------------------------------------------
// Reading the file

const std::vector<std::string> kEntryKeys = {"id", "key", "keys", "normal", "uniform", "lognormal"};
const std::vector<std::string> kDistributions = {"normal", "uniform", "lognormal"};

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

std::string child_path(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// Unknown keys first, before any other complaint about the mapping: a misspelt key is the likely
// cause of what else is wrong with it. Same message as Map::done().
void reject_unknown(const Value& v, const std::string& path, const std::vector<std::string>& accepted) {
  for (const auto& e : v.entries)
    if (std::find(accepted.begin(), accepted.end(), e.key) == accepted.end())
      throw ConfigError(e.key_mark, child_path(path, e.key), "unknown key (expected one of: " + join(accepted, ", ") + ")");
}

// samples.csv takes the id as a column name: letters, digits and the characters of key paths.
bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > 200) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
           c == '+' || c == '-' || c == '[' || c == ']';
  });
}

std::string text_of(const Value* v) { return v ? (v->kind == Value::Kind::scalar ? v->text : describe_value(*v)) : "?"; }

void read_normal(Map m, const Value& v, Dispersion& d) {
  reject_unknown(v, m.path(), {"sigma", "sigma_pct", "truncate_sigma"});
  const bool abs = m.has("sigma"), pct = m.has("sigma_pct");
  if (abs && pct) m.fail_key("sigma_pct", "either sigma (absolute) or sigma_pct (relative)", "both");
  if (!abs && !pct) m.fail_here("expected sigma (absolute) or sigma_pct (relative), found neither");
  d.dist = Distribution::normal;
  d.relative = pct;
  d.sigma = abs ? m.num("sigma", Bounds::positive()) : m.num("sigma_pct", Bounds::positive()) / 100.0;
  if (m.has("truncate_sigma")) d.truncate_sigma = m.num("truncate_sigma", Bounds::at_least(kMinTruncateSigma));
  m.done();
}

void read_uniform(Map m, const Value& v, Dispersion& d) {
  reject_unknown(v, m.path(), {"low", "high", "pct"});
  d.dist = Distribution::uniform;
  if (m.has("pct")) {
    if (m.has("low")) m.fail_key("low", "either pct or low and high", "pct and low");
    if (m.has("high")) m.fail_key("high", "either pct or low and high", "pct and high");
    const double p = m.num("pct", Bounds::positive()) / 100.0;
    d.relative = true;
    d.low = -p;
    d.high = p;
  } else {
    if (!m.has("low") && !m.has("high")) m.fail_here("expected pct or low and high, found neither");
    d.relative = false;
    d.low = m.num("low");
    d.high = m.num("high");
    if (d.low > d.high) m.fail("high", "a number >= low (" + text_of(v.find("low")) + ")", text_of(v.find("high")));
  }
  m.done();
}

void read_lognormal(Map m, const Value& v, Dispersion& d) {
  reject_unknown(v, m.path(), {"sigma_pct", "truncate_sigma"});
  d.dist = Distribution::lognormal;
  d.relative = true;
  d.sigma = std::log1p(m.num("sigma_pct", Bounds::positive()) / 100.0);
  if (m.has("truncate_sigma")) d.truncate_sigma = m.num("truncate_sigma", Bounds::at_least(kMinTruncateSigma));
  m.done();
}

// The shortest text that reads back as x, for messages.
std::string shortest(double x) {
  char buf[40];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : "?";
}

// 17 significant digits: enough for any double to read back as itself (the --set texts).
std::string format17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// Drawing

// A uniform integer in [0, bound) by rejection (no modulo bias), for Fisher-Yates.
std::uint64_t uniform_below(Rng& rng, std::uint64_t bound) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % bound;
  std::uint64_t x;
  do x = rng.next_u64();
  while (x >= limit);
  return x % bound;
}

// (stratum + v)/N kept inside [stratum/N, (stratum + 1)/N) against rounding up.
double stratum_point(std::uint64_t stratum, double v, std::uint64_t n) {
  const double nn = static_cast<double>(n);
  const double lo = static_cast<double>(stratum) / nn, hi = static_cast<double>(stratum + 1) / nn;
  double u = (static_cast<double>(stratum) + v) / nn;
  if (u < lo) u = lo;
  if (u >= hi) u = std::nextafter(hi, 0.0);
  return u;
}

double value_of(const Dispersion& d, double nominal, double x) {
  switch (d.dist) {
    case Distribution::normal: return d.relative ? nominal * (1.0 + d.sigma * x) : nominal + d.sigma * x;
    case Distribution::uniform:
      return d.relative ? nominal * (1.0 + d.low + (d.high - d.low) * x) : d.low + (d.high - d.low) * x;
    case Distribution::lognormal: return nominal * std::exp(d.sigma * x);
  }
  return nominal;
}

}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x / kSqrt2); }

double normal_quantile(double p) {
  if (std::isnan(p) || p < 0 || p > 1) return std::numeric_limits<double>::quiet_NaN();
  if (p == 0) return -std::numeric_limits<double>::infinity();
  if (p == 1) return std::numeric_limits<double>::infinity();
  if (p > 0.5) return -normal_quantile(1.0 - p);
  // Acklam (2003), lower region p < 0.02425 and central region; p ≤ 0.5 here.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  // One Halley step on f(x) = Φ(x) − p: f' = φ(x), f'' = −x φ(x); e/φ = e √(2π) exp(x²/2).
  const double e = normal_cdf(x) - p;
  const double u = e * kSqrt2Pi * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

double nominal_value(const Scenario& sc, const std::string& key_path) {
  double v = 0;
  std::string why;
  bool missing = false;
  if (!find_number(parse_resolved(sc), key_path, v, why, missing))
    throw std::invalid_argument("nominal_value: " + io::quote(key_path) + ": " +
                                (missing ? why : "expected a number, found " + why));
  return v;
}

std::vector<Dispersion> load_dispersions(const std::string& path, const Scenario& nominal) {
  yamlcfg::Schema schema;
  schema.sequence_root_key = "dispersions";  // the short form: the list at the root
  const yamlcfg::Loaded loaded = yamlcfg::load(path, {}, schema);
  Map r = yamlcfg::root(loaded);
  reject_unknown(*loaded.root, "", {"dispersions"});
  if (!r.has("dispersions")) r.fail_here("expected the key dispersions (a list of entries), found none");
  const Value& list = *loaded.root->find("dispersions");
  if (list.kind == Value::Kind::sequence && list.items.size() > kMaxEntries)
    r.fail("dispersions", "at most " + std::to_string(kMaxEntries) + " entries",
           std::to_string(list.items.size()) + " entries");
  std::vector<Map> entries = r.map_list("dispersions");
  r.done();

  const YAML::Node config = parse_resolved(nominal);
  std::vector<Dispersion> out;
  std::map<std::string, std::string> key_owner;  // key path -> "dispersions[i] (place)"
  std::map<std::string, std::string> id_owner;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    Map& e = entries[i];
    const Value& ev = list.items[i];
    reject_unknown(ev, e.path(), kEntryKeys);
    Dispersion d;
    d.place = yamlcfg::to_string(e.mark());

    // The keys, each with the mark of its own text.
    std::vector<yamlcfg::Mark> marks;
    std::vector<std::string> paths;  // "dispersions[i].key" or "dispersions[i].keys[j]"
    if (e.has("key") && e.has("keys")) e.fail_key("keys", "either key (one) or keys (a group)", "both");
    if (e.has("key")) {
      d.keys.push_back(e.str("key"));
      marks.push_back(e.mark("key"));
      paths.push_back(e.path() + ".key");
    } else if (e.has("keys")) {
      d.keys = e.str_list("keys");
      if (d.keys.empty()) e.fail("keys", "a list of at least one key path", "an empty list");
      const Value& kv = *ev.find("keys");
      for (std::size_t j = 0; j < d.keys.size(); ++j) {
        marks.push_back(kv.items[j].mark);
        paths.push_back(e.path() + ".keys[" + std::to_string(j) + "]");
      }
    } else {
      e.fail_here("expected key (a key path) or keys (a list of them), found neither");
    }

    if (e.has("id")) {
      d.id = e.str("id");
      if (!valid_id(d.id))
        e.fail("id", "an id of 1-200 letters, digits and _ . + - [ ]", io::quote(d.id));
    } else {
      d.id = d.keys.size() == 1 ? d.keys[0] : d.keys[0] + "+" + std::to_string(d.keys.size());
    }

    std::vector<std::string> given;
    for (const auto& name : kDistributions)
      if (e.has(name)) given.push_back(name);
    if (given.empty())
      e.fail_here("expected one distribution (normal, uniform or lognormal), found none");
    if (given.size() > 1) e.fail_key(given[1], "one distribution per entry", join(given, " and "));
    const std::string& dist = given[0];
    if (dist == "normal") read_normal(e.map(dist), *ev.find(dist), d);
    else if (dist == "uniform") read_uniform(e.map(dist), *ev.find(dist), d);
    else read_lognormal(e.map(dist), *ev.find(dist), d);
    e.done(kEntryKeys);

    for (std::size_t j = 0; j < d.keys.size(); ++j) {
      double v = 0;
      std::string why;
      bool missing = false;
      if (!find_number(config, d.keys[j], v, why, missing)) {
        if (missing)
          throw ConfigError(marks[j], paths[j],
                            "expected a key path of the configuration, found " + io::quote(d.keys[j]) + " (" + why + ")");
        throw ConfigError(marks[j], paths[j],
                          "expected a key whose value is a number, found " + io::quote(d.keys[j]) + " (" + why + ")");
      }
      if (d.dist == Distribution::lognormal && !(v > 0))
        throw ConfigError(marks[j], paths[j],
                          "expected a key with a nominal value > 0 (lognormal), found " + io::quote(d.keys[j]) + " = " + shortest(v));
      const std::string here = e.path() + " (" + yamlcfg::to_string(marks[j]) + ")";
      const auto [it, fresh] = key_owner.emplace(d.keys[j], here);
      if (!fresh)
        throw ConfigError(marks[j], paths[j],
                          "expected each key dispersed once, found " + io::quote(d.keys[j]) + " also in " + it->second);
      d.nominal.push_back(v);
    }
    const auto [it, fresh] = id_owner.emplace(d.id, e.path() + " (" + d.place + ")");
    if (!fresh) {
      const yamlcfg::Mark at = e.has("id") ? e.mark("id") : marks[0];
      throw ConfigError(at, e.has("id") ? e.path() + ".id" : paths[0],
                        "expected a unique id, found " + io::quote(d.id) + ", the id of " + it->second + " too");
    }
    out.push_back(std::move(d));
  }
  return out;
}

Sampler::Sampler(std::vector<Dispersion> d, std::uint64_t seed, std::uint64_t n_samples, SamplingMethod method)
    : d_(std::move(d)), seed_(seed), n_(n_samples), method_(method) {
  if (n_ == 0) throw std::invalid_argument("Sampler: no samples (n_samples = 0)");
  for (const auto& x : d_)
    if (x.id.empty() || x.keys.empty() || x.keys.size() != x.nominal.size())
      throw std::invalid_argument("Sampler: dispersion " + io::quote(x.id) + " has no id, no keys or no nominal per key");
  if (method_ != SamplingMethod::lhs) return;
  if (n_ > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("Sampler: lhs takes at most 4294967295 samples, found " + std::to_string(n_));
  strata_.reserve(d_.size());
  for (const auto& x : d_) {
    std::vector<std::uint32_t> pi(n_);
    for (std::uint64_t i = 0; i < n_; ++i) pi[i] = static_cast<std::uint32_t>(i);
    Rng rng(derive_seed(seed_, "lhs/" + x.id));
    for (std::uint64_t i = n_ - 1; i > 0; --i) std::swap(pi[i], pi[uniform_below(rng, i + 1)]);
    strata_.push_back(std::move(pi));
  }
}

SampleDraw Sampler::draw(std::uint64_t sample) const {
  if (sample >= n_)
    throw std::out_of_range("Sampler::draw: sample " + std::to_string(sample) + " of " + std::to_string(n_));
  SampleDraw s;
  s.sample = sample;
  for (std::size_t i = 0; i < d_.size(); ++i) {
    const Dispersion& d = d_[i];
    Rng rng(derive_seed(derive_seed(seed_, "dispersion/" + d.id), "sample/" + std::to_string(sample)));
    double x;
    if (method_ == SamplingMethod::lhs) {
      double u = stratum_point(strata_[i][sample], rng.uniform(), n_);
      if (d.dist == Distribution::uniform) {
        x = u;
      } else {
        const double t = d.truncate_sigma;
        if (t > 0) u = normal_cdf(-t) + (normal_cdf(t) - normal_cdf(-t)) * u;
        // u = 0 (probability 2^-53 / N): the far end of the first stratum's tail, not −∞.
        x = normal_quantile(std::max(u, 0x1.0p-60));
        if (t > 0) x = std::clamp(x, -t, t);
      }
    } else if (d.dist == Distribution::uniform) {
      x = rng.uniform();
    } else {
      do x = rng.normal();
      while (d.truncate_sigma > 0 && std::fabs(x) > d.truncate_sigma);
    }
    s.draw.push_back(x);
    std::vector<double> values;
    for (std::size_t j = 0; j < d.keys.size(); ++j) {
      values.push_back(value_of(d, d.nominal[j], x));
      s.sets.push_back(d.keys[j] + "=" + format17(values.back()));
    }
    s.values.push_back(std::move(values));
  }
  return s;
}

std::uint64_t sample_noise_seed(std::uint64_t seed, std::uint64_t sample) {
  return derive_seed(seed, "noise/" + std::to_string(sample));
}

}  // namespace wtsim::sim
