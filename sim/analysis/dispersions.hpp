#pragma once
// Parameter dispersions for `wtsim montecarlo`: which configuration values are uncertain, by how
// much, and each sample's draw of them.
//
// A dispersions file (YAML) is a list of entries at its root (or, equally, a mapping whose one
// key `dispersions:` holds that list; the root list is the short form users write, and messages
// then read "dispersions[i]..." either way). IMPORTANT for the reader: the project's strict
// reader (yamlcfg::load) insists on a mapping at the root, so read the root list with yaml-cpp
// directly (YAML::LoadFile; marks give line and column, 1-based = mark.line + 1) or wrap it.
//
//   - key: aero.derivatives.Cm_q            # one key path, as --set takes it ...
//     normal: {sigma_pct: 20}               # ... or `keys: [a, b, ...]`: a group, one draw for all
//   - key: cables.front.pretension_N
//     uniform: {pct: 10}                    # nominal × (1 ± 10 %)
//   - keys: [aero.derivatives.Cl_p, aero.derivatives.Cn_r, aero.derivatives.Cm_q]
//     normal: {sigma_pct: 20, truncate_sigma: 3}
//   - key: imus.fog_analog.gyro.stages[0].noise_density
//     lognormal: {sigma_pct: 30}            # median the nominal, nominal > 0 required
//
// Distributions (exactly one per entry), z a standard normal draw, u a uniform one in [0, 1):
//   normal:    {sigma: s} → nominal + s z (in the key's unit);  {sigma_pct: p} → nominal (1 + p/100 z)
//   uniform:   {low: a, high: b} → a + (b − a) u (a ≤ b, absolute); {pct: p} → nominal (1 + p/100 (2u − 1))
//   lognormal: {sigma_pct: p} → nominal exp(ln(1 + p/100) z)  (nominal > 0)
//   `truncate_sigma: t` (normal and lognormal, t ≥ 0.1): z is redrawn until |z| ≤ t. (Below 0.1
//   more than 12 draws in 13 would be redrawn; so narrow a normal is better written a uniform.)
// A group applies its one draw to every key, each about its own nominal (a pct or lognormal
// form; an absolute form applies the same offset or value to each). An `id` (optional) names an
// entry in samples.csv (letters, digits and _ . + - [ ]); default: its key, or the group's first
// key + "+" + its number of keys (`aero.derivatives.Cl_p+3`).
//
// Determinism: sample k's draws derive from (seed, k) only (and, with --method lhs, from the
// sample count N: the strata), never from the order or the thread that draws them, so a sample
// flies identically alone, in a batch or in any shard.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace wtsim::sim {

enum class Distribution { normal, uniform, lognormal };
enum class SamplingMethod { random, lhs };

struct Dispersion {
  std::string id;                 ///< the samples.csv column of its draw ("" never after loading)
  std::vector<std::string> keys;  ///< one key path, or a group's
  std::vector<double> nominal;    ///< each key's nominal value (from the scenario), SI as the config writes it
  Distribution dist = Distribution::normal;
  bool relative = true;           ///< a *_pct form (or lognormal): about each key's nominal
  double sigma = 0;               ///< normal: s (absolute) or p/100; lognormal: ln(1 + p/100)
  double low = 0, high = 0;       ///< uniform absolute: [low, high]; uniform pct: low = −p/100, high = +p/100
  double truncate_sigma = 0;      ///< 0: none
  std::string place;              ///< "file:line:col" of the entry, for messages
};

/// Reads a dispersions file against the nominal scenario. Throws yamlcfg::ConfigError
/// ("file:line:col: dispersions[i].<key>: expected ..., found ...") for: a file that is not such
/// a mapping, an unknown key, no or two distributions, a key path that is not in the scenario's
/// resolved configuration, a key whose value is not a number (a string, a mapping, a list), a
/// negative or zero sigma, pct or truncate_sigma, a uniform with low > high, a lognormal of a
/// nominal ≤ 0, a key dispersed twice (also across groups), an id twice, and more than 10,000
/// entries. An unknown key is reported before anything else wrong with its mapping.
///
///   d.yaml:3:10: dispersions[0].key: expected a key path of the configuration, found
///     "aero.derivatives.Cm_qq" (aero.derivatives has no key Cm_qq)
std::vector<Dispersion> load_dispersions(const std::string& path, const Scenario& nominal);

/// The value of the number at `key_path` (as --set takes it: `a.b[2].c`) in the scenario's
/// resolved configuration (Scenario::resolved_yaml); throws std::invalid_argument naming the
/// path when it is missing or not a number.
double nominal_value(const Scenario& sc, const std::string& key_path);

/// One sample's draws: per dispersion its standard draw (z for normal/lognormal, u for uniform)
/// and each key's value.
struct SampleDraw {
  std::uint64_t sample = 0;
  std::vector<double> draw;                 ///< per dispersion
  std::vector<std::vector<double>> values;  ///< per dispersion, per key
  /// The --set texts that make the scenario of this sample ("key=value", value printed with 17
  /// significant digits so that it reads back as the same double), in dispersion then key order.
  std::vector<std::string> sets;
};

/// Draws the samples of one study: `n_samples` samples of `d` from `seed` by `method`. Sample k's
/// draw for dispersion d comes from Rng(derive_seed(derive_seed(seed, "dispersion/" + id_d),
/// "sample/" + k)) (models/common/random.hpp). With lhs, u is (π_d(k) + v)/N, π_d a permutation
/// of 0..N−1 drawn once from derive_seed(seed, "lhs/" + id_d) (Fisher-Yates with that Rng), v the
/// sample's own uniform draw; a normal z is then Φ⁻¹(u), and truncation maps u into [Φ(−t), Φ(t)]
/// instead of redrawing. With random, truncation redraws z. Thread-safe: draw() is const.
/// n_samples ≥ 1 (lhs: at most 2³² − 1), else std::invalid_argument; draw(k) takes k < n_samples,
/// else std::out_of_range. An lhs u of exactly 0 (probability 2⁻⁵³/N) gives z = Φ⁻¹(2⁻⁶⁰) ≈ −8.8.
class Sampler {
 public:
  Sampler(std::vector<Dispersion> d, std::uint64_t seed, std::uint64_t n_samples, SamplingMethod method);
  SampleDraw draw(std::uint64_t sample) const;
  const std::vector<Dispersion>& dispersions() const { return d_; }

 private:
  std::vector<Dispersion> d_;
  std::uint64_t seed_, n_;
  SamplingMethod method_;
  std::vector<std::vector<std::uint32_t>> strata_;  ///< lhs: per dispersion, π_d (empty for random)
};

/// Φ(x), the standard normal distribution function, as erfc(−x/√2)/2 (accurate in the lower
/// tail to std::erfc's relative accuracy).
double normal_cdf(double x);

/// Φ⁻¹(p), the standard normal quantile: Acklam's rational approximation (relative error below
/// 1.2e-9) refined by one Halley step on normal_cdf, to within a few 1e-16 relative for p ≤ 0.5;
/// p > 0.5 as −Φ⁻¹(1 − p) (1 − p exact there). ±∞ at p = 0 and 1, NaN outside [0, 1].
double normal_quantile(double p);

/// The global noise seed of sample k: derive_seed(seed, "noise/" + k). Each case's run seed then
/// follows from it as in `wtsim run` (case_seed).
std::uint64_t sample_noise_seed(std::uint64_t seed, std::uint64_t sample);

}  // namespace wtsim::sim
