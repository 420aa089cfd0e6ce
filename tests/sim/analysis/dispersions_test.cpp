// Dispersions for `wtsim montecarlo`: the file's strict reading, each distribution's moments
// against their analytic values, Latin hypercube strata, determinism and the --set texts.
#include "sim/analysis/dispersions.hpp"

#include <unistd.h>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <boost/math/distributions/normal.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "models/common/random.hpp"
#include "sim/config/load.hpp"
#include "sim/config/yaml_reader.hpp"

namespace wtsim::sim {
namespace {

namespace fs = std::filesystem;

constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kPi = 3.14159265358979323846;

const Scenario& nominal_scenario() {
  static const Scenario sc = load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml");
  return sc;
}

// In a directory of this process's own, removed when it exits: ctest runs the tests of this file
// as separate processes side by side, and several write the same name ("six_forms"), which one
// could read half written.
const fs::path& process_dir() {
  struct Dir {
    fs::path path = fs::path(::testing::TempDir()) / ("dispersions_test_" + std::to_string(getpid()));
    Dir() { fs::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path p = process_dir() / ("dispersions_test_" + name + ".yaml");
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::vector<Dispersion> load_text(const std::string& name, const std::string& text) {
  return load_dispersions(write_file(name, text), nominal_scenario());
}

// The message of the ConfigError loading `text` throws (any other exception fails the test).
std::string error_of(const std::string& name, const std::string& text) {
  try {
    load_text(name, text);
  } catch (const yamlcfg::ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError thrown>";
}

double phi(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2 * kPi); }
double Phi(double x) { return 0.5 * std::erfc(-x / kSqrt2); }

// ---------------------------------------------------------------------------------------------
// Φ⁻¹

TEST(DispersionQuantile, InvertsErfInTheLowerTail) {
  // p = Φ(x) by std::erfc; Φ⁻¹(p) must give x back. The lower tail keeps p's full relative
  // precision, so the error is the quantile's own: dx = dp / φ(x), a few ulps.
  for (double x : {-8.0, -6.0, -4.0, -2.5, -1.0, -0.3, -1e-3, 0.0}) {
    const double p = Phi(x);
    EXPECT_NEAR(normal_quantile(p), x, 1e-14 * (1 + std::fabs(x))) << "x = " << x;
  }
}

TEST(DispersionQuantile, UpperTailIsTheMirrorOfTheLower) {
  for (double p : {0.5, 0.6, 0.8413447460685429, 0.975, 0.999, 1 - 1e-10}) {
    EXPECT_EQ(normal_quantile(p), -normal_quantile(1 - p)) << "p = " << p;
  }
  EXPECT_EQ(normal_quantile(0.5), 0.0);
  EXPECT_TRUE(std::isinf(normal_quantile(0.0)) && normal_quantile(0.0) < 0);
  EXPECT_TRUE(std::isinf(normal_quantile(1.0)) && normal_quantile(1.0) > 0);
  EXPECT_TRUE(std::isnan(normal_quantile(-0.1)));
  EXPECT_TRUE(std::isnan(normal_quantile(1.5)));
}

TEST(DispersionQuantile, AgreesWithBoostsQuantile) {
  // An independent implementation; 1e-14 relative is about 50 ulps.
  const boost::math::normal n01;
  for (double p : {1e-300, 1e-20, 1e-8, 0.001, 0.02425, 0.0243, 0.1, 0.3, 0.49, 0.7, 0.97575, 0.999999}) {
    const double ref = boost::math::quantile(n01, p);
    EXPECT_NEAR(normal_quantile(p), ref, 1e-14 * std::fabs(ref) + 1e-15) << "p = " << p;
  }
}

TEST(DispersionQuantile, KnownValues) {
  // The two-sided 95 % point 1.959963984540054 (e.g. NIST/SEMATECH handbook, 1.96 rounded).
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-15);
  EXPECT_NEAR(normal_cdf(1.959963984540054), 0.975, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Nominal values

TEST(DispersionNominal, ReadsNumbersByKeyPath) {
  const Scenario& sc = nominal_scenario();
  // config/aero.yaml, rig.yaml and sensors.yaml as written.
  EXPECT_EQ(nominal_value(sc, "aero.derivatives.Cm_q"), -1.15);
  EXPECT_EQ(nominal_value(sc, "cables.front.pretension_N"), 2150.0);
  EXPECT_EQ(nominal_value(sc, "imus.fog_analog.gyro.stages[1].gauss_markov.sigma_deg_s[0]"), 0.00278);
  EXPECT_EQ(nominal_value(sc, "imus.fog_analog.gyro.stages[1].F_V_per_deg_s[1][1]"), -0.0509);
  // The alias *ja5 is expanded: the accelerometers of every variant have their own copy.
  EXPECT_EQ(nominal_value(sc, "imus.conventional.accel.stages[0].nonlinearity_pct_fs"), 0.01);
}

TEST(DispersionNominal, MissingOrNonNumericIsInvalidArgument) {
  const Scenario& sc = nominal_scenario();
  for (const char* bad : {"aero.derivatives.Cm_qq", "aero.derivatives", "imus.fog_analog.description",
                          "imus.fog_analog.gyro.stages[9].period_s", "imus.fog_analog.gyro.stages", "run.imus[0]",
                          "aero..Cm_q", "aero.derivatives[0]", ""}) {
    EXPECT_THROW(nominal_value(sc, bad), std::invalid_argument) << bad;
  }
  try {
    nominal_value(sc, "aero.derivatives.Cm_qq");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("aero.derivatives.Cm_qq"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no key Cm_qq"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Each distribution's moments

// One key per form; the nominals are config/rig.yaml's, airframe.yaml's and aero.yaml's.
const char* kSixForms = R"(dispersions:
  - key: cables.front.pretension_N      # 2150: normal, absolute
    normal: {sigma: 100}
  - key: cables.rear.pretension_N       # 300: normal, 10 %
    normal: {sigma_pct: 10}
  - key: cables.front.stiffness_N_m     # 2000: uniform, absolute
    uniform: {low: 1800, high: 2300}
  - key: cables.rear.stiffness_N_m      # 2000: uniform, +-10 %
    uniform: {pct: 10}
  - key: airframe.mass_kg               # 30: lognormal, 30 %
    lognormal: {sigma_pct: 30}
  - key: aero.derivatives.Cm_q          # -1.15: normal, 20 %, truncated at 1.5 sigma
    normal: {sigma_pct: 20, truncate_sigma: 1.5}
)";

struct Moments {
  double mean, sd, kurtosis;  // kurtosis E(x − μ)⁴/σ⁴ (3 for a normal)
};

// Mean and standard deviation of values[d][0] over samples 0..n−1, two passes.
std::pair<double, double> sample_moments(const Sampler& s, std::size_t d, std::uint64_t n, double* lo, double* hi) {
  std::vector<double> x(n);
  for (std::uint64_t k = 0; k < n; ++k) x[k] = s.draw(k).values[d][0];
  double sum = 0;
  *lo = x[0], *hi = x[0];
  for (double v : x) sum += v, *lo = std::min(*lo, v), *hi = std::max(*hi, v);
  const double mean = sum / static_cast<double>(n);
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return {mean, std::sqrt(ss / static_cast<double>(n - 1))};
}

void check_six_forms(SamplingMethod method) {
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  ASSERT_EQ(d.size(), 6u);
  const double nom[] = {2150, 300, 2000, 2000, 30, -1.15};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(d[i].nominal.at(0), nom[i]) << d[i].id;

  // Analytic moments.
  std::vector<Moments> m;
  m.push_back({2150, 100, 3});           // nominal + 100 z
  m.push_back({300, 30, 3});             // 300 (1 + 0.1 z)
  m.push_back({2050, 500 / std::sqrt(12.0), 1.8});  // U(1800, 2300): σ = (b − a)/√12, κ = 9/5
  m.push_back({2000, 400 / std::sqrt(12.0), 1.8});  // U(1800, 2200)
  {
    // 30 exp(s z), s = ln 1.3: mean m e^{s²/2}, sd m √((e^{s²} − 1) e^{s²}),
    // κ = e^{4s²} + 2 e^{3s²} + 3 e^{2s²} − 3.
    const double s2 = std::log(1.3) * std::log(1.3);
    m.push_back({30 * std::exp(s2 / 2), 30 * std::sqrt((std::exp(s2) - 1) * std::exp(s2)),
                 std::exp(4 * s2) + 2 * std::exp(3 * s2) + 3 * std::exp(2 * s2) - 3});
  }
  {
    // z truncated to [−t, t], Z = 2Φ(t) − 1: E z² = 1 − 2tφ(t)/Z and, integrating z⁴φ by parts,
    // E z⁴ = 3 − 2(t³ + 3t)φ(t)/Z. Value −1.15 (1 + 0.2 z): σ = 0.23 √(E z²).
    const double t = 1.5, Z = std::erf(t / kSqrt2);
    const double m2 = 1 - 2 * t * phi(t) / Z, m4 = 3 - 2 * (t * t * t + 3 * t) * phi(t) / Z;
    m.push_back({-1.15, 0.23 * std::sqrt(m2), m4 / (m2 * m2)});
  }

  const std::uint64_t N = 10000;
  const Sampler s(d, 20261222, N, method);
  for (std::size_t i = 0; i < 6; ++i) {
    double lo, hi;
    const auto [mean, sd] = sample_moments(s, i, N, &lo, &hi);
    // Five standard errors: se(mean) = σ/√N, se(sd) = σ √((κ − 1)/(4N)) (σ/√(2N) for a normal).
    const double se_mean = m[i].sd / std::sqrt(double(N));
    const double se_sd = m[i].sd * std::sqrt((m[i].kurtosis - 1) / (4.0 * N));
    EXPECT_NEAR(mean, m[i].mean, 5 * se_mean) << d[i].id;
    EXPECT_NEAR(sd, m[i].sd, 5 * se_sd) << d[i].id;
    if (i == 2) {
      EXPECT_TRUE(lo >= 1800 && hi < 2300) << lo << " " << hi;
    }
    if (i == 3) {
      EXPECT_TRUE(lo >= 1800 && hi <= 2200) << lo << " " << hi;
    }
    if (i == 4) {
      EXPECT_GT(lo, 0);
    }
    if (i == 5) {
      // |value − nominal| ≤ 1.5 σ = 0.345, to rounding.
      EXPECT_GE(lo, -1.15 - 0.345 * (1 + 1e-12));
      EXPECT_LE(hi, -1.15 + 0.345 * (1 + 1e-12));
    }
  }
}

TEST(DispersionDistributions, RandomDrawsHaveTheAnalyticMoments) { check_six_forms(SamplingMethod::random); }
TEST(DispersionDistributions, LatinHypercubeDrawsHaveTheAnalyticMoments) { check_six_forms(SamplingMethod::lhs); }

TEST(DispersionDistributions, TruncationBoundsTheStandardDraw) {
  const std::vector<Dispersion> d = load_text("trunc", R"(dispersions:
  - key: airframe.mass_kg
    lognormal: {sigma_pct: 30, truncate_sigma: 0.5}
  - key: aero.derivatives.Cm_q
    normal: {sigma: 0.1, truncate_sigma: 2}
)");
  for (SamplingMethod method : {SamplingMethod::random, SamplingMethod::lhs}) {
    const Sampler s(d, 7, 2000, method);
    for (std::uint64_t k = 0; k < 2000; ++k) {
      const SampleDraw x = s.draw(k);
      EXPECT_LE(std::fabs(x.draw[0]), 0.5);
      EXPECT_LE(std::fabs(x.draw[1]), 2.0);
    }
  }
}

TEST(DispersionDistributions, RandomDrawIsTheDocumentedRng) {
  // The header's recipe, recomputed: Rng(derive_seed(derive_seed(seed, "dispersion/" + id),
  // "sample/" + k)), its first normal() (its first uniform() for a uniform).
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  const Sampler s(d, 99, 20, SamplingMethod::random);
  for (std::uint64_t k = 0; k < 20; ++k) {
    const SampleDraw x = s.draw(k);
    for (std::size_t i : {0, 2}) {
      Rng rng(derive_seed(derive_seed(99, "dispersion/" + d[i].id), "sample/" + std::to_string(k)));
      EXPECT_EQ(x.draw[i], i == 0 ? rng.normal() : rng.uniform());
    }
    EXPECT_EQ(x.values[0][0], 2150 + 100 * x.draw[0]);
  }
}

// ---------------------------------------------------------------------------------------------
// Latin hypercube strata

TEST(SamplerLhs, EveryStratumOnceForEveryDispersion) {
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  for (std::uint64_t N : {1u, 7u, 1000u}) {
    const Sampler s(d, 3, N, SamplingMethod::lhs);
    std::vector<std::vector<int>> hits(d.size(), std::vector<int>(N, 0));
    for (std::uint64_t k = 0; k < N; ++k) {
      const SampleDraw x = s.draw(k);
      for (std::size_t i = 0; i < d.size(); ++i) {
        // Back to u: the uniform's own draw; Φ(z) for a normal or lognormal; truncated at t,
        // (Φ(z) − Φ(−t)) / (Φ(t) − Φ(−t)).
        double u = x.draw[i];
        if (d[i].dist != Distribution::uniform) {
          const double t = d[i].truncate_sigma;
          u = t > 0 ? (Phi(x.draw[i]) - Phi(-t)) / (Phi(t) - Phi(-t)) : Phi(x.draw[i]);
        }
        ASSERT_TRUE(u >= 0 && u < 1) << u;
        const auto stratum = static_cast<std::size_t>(std::floor(u * static_cast<double>(N)));
        ++hits[i][stratum];
      }
    }
    for (std::size_t i = 0; i < d.size(); ++i)
      for (std::uint64_t j = 0; j < N; ++j) EXPECT_EQ(hits[i][j], 1) << d[i].id << " N " << N << " stratum " << j;
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism

bool same(const SampleDraw& a, const SampleDraw& b) {
  return a.sample == b.sample && a.draw == b.draw && a.values == b.values && a.sets == b.sets;
}

TEST(SamplerDeterminism, SameBuildSameDraws) {
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  for (SamplingMethod method : {SamplingMethod::random, SamplingMethod::lhs}) {
    const Sampler a(d, 42, 50, method), b(d, 42, 50, method);
    for (std::uint64_t k = 0; k < 50; ++k) EXPECT_TRUE(same(a.draw(k), b.draw(k))) << k;
    const Sampler other_seed(d, 43, 50, method);
    EXPECT_NE(a.draw(0).draw, other_seed.draw(0).draw);
  }
}

TEST(SamplerDeterminism, RandomDrawsDoNotDependOnTheSampleCount) {
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  const Sampler few(d, 42, 50, SamplingMethod::random), many(d, 42, 5000, SamplingMethod::random);
  for (std::uint64_t k = 0; k < 50; ++k) EXPECT_TRUE(same(few.draw(k), many.draw(k))) << k;
}

TEST(SamplerDeterminism, DrawsDoNotDependOnTheOrderOrThread) {
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  for (SamplingMethod method : {SamplingMethod::random, SamplingMethod::lhs}) {
    const std::uint64_t N = 64;
    const Sampler s(d, 5, N, method);
    std::vector<SampleDraw> forward, backward(N), threaded(N);
    for (std::uint64_t k = 0; k < N; ++k) forward.push_back(s.draw(k));
    for (std::uint64_t k = N; k-- > 0;) backward[k] = s.draw(k);
    std::vector<std::thread> pool;
    for (std::uint64_t t = 0; t < 4; ++t)
      pool.emplace_back([&, t] {
        for (std::uint64_t k = t; k < N; k += 4) threaded[k] = s.draw(k);
      });
    for (auto& th : pool) th.join();
    for (std::uint64_t k = 0; k < N; ++k) {
      EXPECT_TRUE(same(forward[k], backward[k])) << k;
      EXPECT_TRUE(same(forward[k], threaded[k])) << k;
      EXPECT_EQ(forward[k].sample, k);
    }
  }
}

TEST(SamplerDeterminism, SampleOutOfRangeThrows) {
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  const Sampler s(d, 5, 10, SamplingMethod::random);
  EXPECT_THROW(s.draw(10), std::out_of_range);
  EXPECT_THROW(Sampler(d, 5, 0, SamplingMethod::lhs), std::invalid_argument);
}

TEST(SamplerDeterminism, NoiseSeedIsDerivedFromSeedAndSample) {
  EXPECT_EQ(sample_noise_seed(1, 3), derive_seed(1, "noise/3"));
  EXPECT_NE(sample_noise_seed(1, 3), sample_noise_seed(1, 4));
  EXPECT_NE(sample_noise_seed(1, 3), sample_noise_seed(2, 3));
}

// ---------------------------------------------------------------------------------------------
// Values and --set texts

TEST(SamplerSets, ZeroWidthUniformGivesTheNominalExactly) {
  const std::vector<Dispersion> d = load_text("zero_width", R"(dispersions:
  - key: cables.front.pretension_N
    uniform: {low: 2150, high: 2150}
  - key: aero.derivatives.Cm_q
    uniform: {low: -1.15, high: -1.15}
  - key: imus.fog_analog.gyro.stages[1].gauss_markov.sigma_deg_s[2]
    uniform: {low: 0.00278, high: 0.00278}
)");
  for (SamplingMethod method : {SamplingMethod::random, SamplingMethod::lhs}) {
    const Sampler s(d, 11, 5, method);
    for (std::uint64_t k = 0; k < 5; ++k) {
      const SampleDraw x = s.draw(k);
      ASSERT_EQ(x.sets.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(x.values[i][0], d[i].nominal[0]);
        const std::string& set = x.sets[i];
        const std::size_t eq = set.find('=');
        ASSERT_NE(eq, std::string::npos);
        EXPECT_EQ(set.substr(0, eq), d[i].keys[0]);
        EXPECT_EQ(std::stod(set.substr(eq + 1)), d[i].nominal[0]) << set;
      }
      EXPECT_EQ(x.sets[0], "cables.front.pretension_N=2150");
      EXPECT_EQ(x.sets[1], "aero.derivatives.Cm_q=-1.1499999999999999");  // %.17g of -1.15
    }
  }
}

TEST(SamplerSets, TextsAreKeyEqualsValueWith17Digits) {
  const std::vector<Dispersion> d = load_text("six_forms", kSixForms);
  const Sampler s(d, 8, 30, SamplingMethod::random);
  for (std::uint64_t k = 0; k < 30; ++k) {
    const SampleDraw x = s.draw(k);
    ASSERT_EQ(x.sets.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", x.values[i][0]);
      EXPECT_EQ(x.sets[i], d[i].keys[0] + "=" + buf);
      EXPECT_EQ(std::stod(x.sets[i].substr(x.sets[i].find('=') + 1)), x.values[i][0]);
    }
  }
}

TEST(SamplerGroups, OneDrawEachKeyAboutItsOwnNominal) {
  const std::vector<Dispersion> d = load_text("groups", R"(dispersions:
  - keys: [aero.derivatives.Cl_p, aero.derivatives.Cn_r, aero.derivatives.Cm_q]
    normal: {sigma_pct: 20, truncate_sigma: 3}
  - keys: [cables.front.damping_N_s_m, cables.rear.damping_N_s_m]
    normal: {sigma: 2}
  - id: stiffness
    keys: [cables.front.stiffness_N_m, cables.rear.stiffness_N_m]
    uniform: {low: 1900, high: 2100}
  - keys: [airframe.inertia_kg_m2.Ixx, airframe.inertia_kg_m2.Iyy]
    lognormal: {sigma_pct: 5}
  - keys: [cables.front.pretension_N, cables.rear.pretension_N]
    uniform: {pct: 10}
)");
  ASSERT_EQ(d.size(), 5u);
  EXPECT_EQ(d[0].id, "aero.derivatives.Cl_p+3");
  EXPECT_EQ(d[1].id, "cables.front.damping_N_s_m+2");
  EXPECT_EQ(d[2].id, "stiffness");
  EXPECT_EQ(d[0].nominal, (std::vector<double>{-0.22, -0.06, -1.15}));
  for (SamplingMethod method : {SamplingMethod::random, SamplingMethod::lhs}) {
    const Sampler s(d, 1, 25, method);
    for (std::uint64_t k = 0; k < 25; ++k) {
      const SampleDraw x = s.draw(k);
      ASSERT_EQ(x.draw.size(), 5u);
      ASSERT_EQ(x.sets.size(), 11u);
      const double z = x.draw[0];
      EXPECT_DOUBLE_EQ(x.values[0][0], -0.22 * (1 + 0.2 * z));
      EXPECT_DOUBLE_EQ(x.values[0][1], -0.06 * (1 + 0.2 * z));
      EXPECT_DOUBLE_EQ(x.values[0][2], -1.15 * (1 + 0.2 * z));
      // An absolute normal: the same offset on each; an absolute uniform: the same value.
      EXPECT_DOUBLE_EQ(x.values[1][0], 20 + 2 * x.draw[1]);
      EXPECT_EQ(x.values[1][1], x.values[1][0]);  // both nominals 20 N s/m
      EXPECT_EQ(x.values[2][0], x.values[2][1]);
      EXPECT_DOUBLE_EQ(x.values[2][0], 1900 + 200 * x.draw[2]);
      // A lognormal keeps the ratio of the nominals: 18/1.4.
      EXPECT_NEAR(x.values[3][1] / x.values[3][0], 18 / 1.4, 1e-13 * 18 / 1.4);
      EXPECT_DOUBLE_EQ(x.values[3][0], 1.4 * std::exp(std::log(1.05) * x.draw[3]));
      EXPECT_DOUBLE_EQ(x.values[4][0], 2150 * (1 + 0.1 * (2 * x.draw[4] - 1)));
      EXPECT_DOUBLE_EQ(x.values[4][1], 300 * (1 + 0.1 * (2 * x.draw[4] - 1)));
      // The --set texts in dispersion then key order.
      EXPECT_EQ(x.sets[0].rfind("aero.derivatives.Cl_p=", 0), 0u);
      EXPECT_EQ(x.sets[2].rfind("aero.derivatives.Cm_q=", 0), 0u);
      EXPECT_EQ(x.sets[10].rfind("cables.rear.pretension_N=", 0), 0u);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The default file

TEST(DispersionDefaults, DefaultFileLoadsAgainstTheDefaultScenario) {
  const std::vector<Dispersion> d =
      load_dispersions(WTSIM_SOURCE_DIR "/config/dispersions.yaml", nominal_scenario());
  EXPECT_GE(d.size(), 20u);
  for (const auto& x : d) {
    EXPECT_FALSE(x.id.empty());
    EXPECT_EQ(x.keys.size(), x.nominal.size());
  }
}

TEST(DispersionDefaults, DefaultSamplesMakeValidScenarios) {
  // Every key must be one --set can change and the scenario loader accepts the drawn value for:
  // the extreme strata of a 4-sample LHS and two random samples.
  const std::vector<Dispersion> d =
      load_dispersions(WTSIM_SOURCE_DIR "/config/dispersions.yaml", nominal_scenario());
  for (SamplingMethod method : {SamplingMethod::lhs, SamplingMethod::random}) {
    const Sampler s(d, 1, 4, method);
    for (std::uint64_t k : {0u, 3u}) {
      const SampleDraw x = s.draw(k);
      Scenario drawn;
      ASSERT_NO_THROW(drawn = load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml", x.sets)) << "sample " << k;
      // The configuration flown holds each drawn value, as the same double.
      for (std::size_t i = 0; i < d.size(); ++i)
        for (std::size_t j = 0; j < d[i].keys.size(); ++j)
          EXPECT_EQ(nominal_value(drawn, d[i].keys[j]), x.values[i][j]) << d[i].keys[j];
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Errors: each a ConfigError with file:line:col, the key path, expected and found

void expect_holds(const std::string& msg, const std::vector<std::string>& parts) {
  for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "missing \"" << p << "\" in: " << msg;
}

TEST(DispersionErrors, UnknownKeyInAnEntry) {
  expect_holds(error_of("unknown_entry_key", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10}
    sigma: 3
)"),
               {"dispersions_test_unknown_entry_key.yaml:4:5: ", "dispersions[0].sigma: ",
                "unknown key (expected one of: id, key, keys, normal, uniform, lognormal)"});
}

TEST(DispersionErrors, UnknownKeyInADistribution) {
  expect_holds(error_of("unknown_dist_key", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma_pc: 10}
)"),
               {"unknown_dist_key.yaml:3:14: ", "dispersions[0].normal.sigma_pc: ",
                "unknown key (expected one of: sigma, sigma_pct, truncate_sigma)"});
}

TEST(DispersionErrors, UnknownKeyAtTheRoot) {
  expect_holds(error_of("unknown_root_key", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10}
dispersion_seed: 3
)"),
               {"unknown_root_key.yaml:4:1: ", "dispersion_seed: ", "unknown key (expected one of: dispersions)"});
}

TEST(DispersionErrors, NoDispersionsKey) {
  expect_holds(error_of("no_list", "other: 1\n"), {"no_list.yaml:1:1: ", "other: ", "unknown key"});
  expect_holds(error_of("scalar_list", "dispersions: 3\n"),
               {"scalar_list.yaml:1:14: ", "dispersions: ", "expected a sequence of mappings"});
}

TEST(DispersionErrors, NoDistribution) {
  expect_holds(error_of("no_distribution", R"(dispersions:
  - key: aero.derivatives.Cm_q
    id: cmq
)"),
               {"no_distribution.yaml:2:5: ", "dispersions[0]: ",
                "expected one distribution (normal, uniform or lognormal), found none"});
}

TEST(DispersionErrors, TwoDistributions) {
  expect_holds(error_of("two_distributions", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10}
    uniform: {pct: 20}
)"),
               {"two_distributions.yaml:4:5: ", "dispersions[0].uniform: ",
                "expected one distribution per entry, found normal and uniform"});
}

TEST(DispersionErrors, NoKeyOrBoth) {
  expect_holds(error_of("no_key", R"(dispersions:
  - normal: {sigma_pct: 10}
)"),
               {"no_key.yaml:2:5: ", "dispersions[0]: ", "expected key (a key path) or keys (a list of them), found neither"});
  expect_holds(error_of("key_and_keys", R"(dispersions:
  - key: aero.derivatives.Cm_q
    keys: [aero.derivatives.Cl_p]
    normal: {sigma_pct: 10}
)"),
               {"key_and_keys.yaml:3:5: ", "dispersions[0].keys: ", "expected either key (one) or keys (a group), found both"});
  expect_holds(error_of("empty_keys", R"(dispersions:
  - keys: []
    normal: {sigma_pct: 10}
)"),
               {"empty_keys.yaml:2:11: ", "dispersions[0].keys: ", "expected a list of at least one key path, found an empty list"});
}

TEST(DispersionErrors, KeyPathNotInTheConfig) {
  expect_holds(error_of("missing_key", R"(dispersions:
  - key: aero.derivatives.Cm_qq
    normal: {sigma_pct: 10}
)"),
               {"missing_key.yaml:2:10: ", "dispersions[0].key: ", "expected a key path of the configuration, ",
                "found \"aero.derivatives.Cm_qq\" (aero.derivatives has no key Cm_qq)"});
  expect_holds(error_of("missing_index", R"(dispersions:
  - key: imus.fog_analog.gyro.stages[9].period_s
    normal: {sigma_pct: 10}
)"),
               {"missing_index.yaml:2:10: ", "dispersions[0].key: ", "expected a key path of the configuration, ",
                "(imus.fog_analog.gyro.stages has 5 items, no [9])"});
}

TEST(DispersionErrors, KeyOfANonNumber) {
  expect_holds(error_of("string_key", R"(dispersions:
  - key: imus.fog_analog.description
    uniform: {pct: 10}
)"),
               {"string_key.yaml:2:10: ", "dispersions[0].key: ", "expected a key whose value is a number, ",
                "found \"imus.fog_analog.description\" (the string \"the memo's FOG-IMU"});
  // A mapping, as the second key of a group: the place is that key's own.
  expect_holds(error_of("mapping_key", R"(dispersions:
  - keys: [aero.derivatives.Cm_q, aero.derivatives]
    uniform: {pct: 10}
)"),
               {"mapping_key.yaml:2:35: ", "dispersions[0].keys[1]: ", "expected a key whose value is a number, ",
                "found \"aero.derivatives\" (a mapping)"});
  expect_holds(error_of("sequence_key", R"(dispersions:
  - key: airframe.cm_m
    uniform: {pct: 10}
)"),
               {"sequence_key.yaml:2:10: ", "found \"airframe.cm_m\" (a sequence)"});
}

TEST(DispersionErrors, NegativeOrZeroWidths) {
  expect_holds(error_of("negative_sigma", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma_pct: -5}
)"),
               {"negative_sigma.yaml:3:25: ", "dispersions[0].normal.sigma_pct: ", "expected a number > 0, found -5"});
  expect_holds(error_of("zero_sigma", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma: 0}
)"),
               {"zero_sigma.yaml:3:21: ", "dispersions[0].normal.sigma: ", "expected a number > 0, found 0"});
  expect_holds(error_of("zero_pct", R"(dispersions:
  - key: aero.derivatives.Cm_q
    uniform: {pct: 0}
)"),
               {"zero_pct.yaml:", "dispersions[0].uniform.pct: ", "expected a number > 0, found 0"});
  expect_holds(error_of("narrow_truncation", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma_pct: 5, truncate_sigma: 0.05}
)"),
               {"narrow_truncation.yaml:3:44: ", "dispersions[0].normal.truncate_sigma: ",
                "expected a number >= 0.1, found 0.05"});
  expect_holds(error_of("both_sigmas", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma: 1, sigma_pct: 5}
)"),
               {"both_sigmas.yaml:3:24: ", "dispersions[0].normal.sigma_pct: ",
                "expected either sigma (absolute) or sigma_pct (relative), found both"});
}

TEST(DispersionErrors, UniformLowAboveHigh) {
  expect_holds(error_of("low_above_high", R"(dispersions:
  - key: cables.front.pretension_N
    uniform: {low: 2200, high: 2100}
)"),
               {"low_above_high.yaml:3:32: ", "dispersions[0].uniform.high: ", "expected a number >= low (2200), found 2100"});
}

TEST(DispersionErrors, LognormalOfANegativeNominal) {
  expect_holds(error_of("lognormal_negative", R"(dispersions:
  - key: aero.derivatives.Cm_q
    lognormal: {sigma_pct: 30}
)"),
               {"lognormal_negative.yaml:2:10: ", "dispersions[0].key: ",
                "expected a key with a nominal value > 0 (lognormal), found \"aero.derivatives.Cm_q\" = -1.15"});
}

TEST(DispersionErrors, KeyDispersedTwice) {
  expect_holds(error_of("key_twice", R"(dispersions:
  - key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10}
  - keys: [aero.derivatives.Cl_p, aero.derivatives.Cm_q]
    normal: {sigma_pct: 10}
)"),
               {"key_twice.yaml:4:35: ", "dispersions[1].keys[1]: ",
                "expected each key dispersed once, found \"aero.derivatives.Cm_q\" also in dispersions[0] (",
                "key_twice.yaml:2:10)"});
}

TEST(DispersionErrors, IdTwice) {
  expect_holds(error_of("id_twice", R"(dispersions:
  - id: damping
    key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10}
  - id: damping
    key: aero.derivatives.Cl_p
    normal: {sigma_pct: 10}
)"),
               {"id_twice.yaml:5:9: ", "dispersions[1].id: ",
                "expected a unique id, found \"damping\", the id of dispersions[0] (", "id_twice.yaml:2:5) too"});
  // A default id (the key) against an explicit one.
  expect_holds(error_of("default_id_twice", R"(dispersions:
  - id: aero.derivatives.Cl_p
    key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10}
  - key: aero.derivatives.Cl_p
    normal: {sigma_pct: 10}
)"),
               {"default_id_twice.yaml:5:10: ", "dispersions[1].key: ", "expected a unique id, found \"aero.derivatives.Cl_p\""});
}

TEST(DispersionErrors, BadId) {
  expect_holds(error_of("bad_id", R"(dispersions:
  - id: "a,b"
    key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10}
)"),
               {"bad_id.yaml:2:9: ", "dispersions[0].id: ", "expected an id of 1-200 letters, digits and _ . + - [ ], found \"a,b\""});
}

TEST(DispersionErrors, TooManyEntries) {
  std::string text = "dispersions:\n";
  for (int i = 0; i <= 10000; ++i) text += "  - {key: aero.derivatives.Cm_q, normal: {sigma: 1}}\n";
  expect_holds(error_of("too_many", text),
               {"too_many.yaml:2:3: ", "dispersions: ", "expected at most 10000 entries, found 10001 entries"});
}

TEST(LoadDispersions, AListAtTheRootIsTheShortFormOfTheMapping) {
  // The same two entries as a root list and under `dispersions:`: the same dispersions, and an
  // error in the short form is placed and named as in the long one.
  const std::string body = "- {key: aero.derivatives.Cm_q, normal: {sigma_pct: 20}}\n"
                           "- {key: cables.front.pretension_N, uniform: {pct: 10}}\n";
  std::string indented;
  for (std::size_t at = 0; at < body.size();) {
    const std::size_t end = body.find('\n', at);
    indented += "  " + body.substr(at, end + 1 - at);
    at = end + 1;
  }
  const auto a = load_dispersions(write_file("short_form", body), nominal_scenario());
  const auto b = load_dispersions(write_file("long_form", "dispersions:\n" + indented), nominal_scenario());
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a[i].keys, b[i].keys);
    EXPECT_EQ(a[i].nominal, b[i].nominal);
    EXPECT_EQ(a[i].sigma, b[i].sigma);
    EXPECT_EQ(a[i].low, b[i].low);
  }
  try {
    load_dispersions(write_file("short_bad", "- {key: aero.derivatives.Cm_q, normal: {sigma_pct: -5}}\n"),
                     nominal_scenario());
    FAIL() << "a negative sigma_pct accepted";
  } catch (const yamlcfg::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("short_bad.yaml:1:52: "), std::string::npos) << m;
    EXPECT_NE(m.find("dispersions[0].normal.sigma_pct: expected a number > 0, found -5"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace wtsim::sim
