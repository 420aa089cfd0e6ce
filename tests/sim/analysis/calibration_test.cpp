// The memo's rate-table calibration (sec. 2.2, eqs. 1-15): least squares on the per-setting means,
// the eq. 9 covariance, the eq. 15 compensation (pseudo-inverse for a redundant set), the strict CSV
// reader, the YAML it writes and the simulated procedure through the fog_analog chain.
//
// Every expectation is derived here, independently of sim/calibration.cpp: exact synthetic data
// from a known F and Δ, Eigen's own inverse / normal equations as the second computation, and the
// spread of the estimates over many seeds for the honesty of the reported σ.
#include "sim/analysis/calibration.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "models/common/random.hpp"
#include "sim/config/load.hpp"

namespace wtsim::sim {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;
namespace ss = models::sensors;

const std::string kDefault = WTSIM_SOURCE_DIR "/config/table4.yaml";
constexpr double kDeg = M_PI / 180;  // [rad per deg]

// Table 3 (SEED-DIGEST.md section 4): row j is gyro j, V per deg/s; Δ in V.
Eigen::Matrix3d table3_F() {
  Eigen::Matrix3d F;
  F << 0.0527, -0.0005, -0.0001,
      -0.0006, -0.0509, -0.0001,
      -0.0005, -0.0003, 0.0504;
  return F;
}
Eigen::Vector3d table3_bias() { return {0.426, 0.177, 0.192}; }

/// The memo's procedure: each axis in turn, −max..max in steps. With `zero_once` the zero rate
/// appears once (so every setting has the same number of samples), otherwise once per axis.
std::vector<Eigen::Vector3d> axis_settings(bool zero_once, double max = 10, double step = 2) {
  std::vector<Eigen::Vector3d> out;
  const int n = static_cast<int>(std::lround(max / step));
  if (zero_once) out.emplace_back(Eigen::Vector3d::Zero());
  for (int a = 0; a < 3; ++a)
    for (int k = -n; k <= n; ++k) {
      if (zero_once && k == 0) continue;
      out.push_back(Eigen::Vector3d::Unit(a) * (k * step));
    }
  return out;
}

/// The axis settings (zero once) and, in addition, positive rates first..last (step 2) along the
/// diagonals (1,1,1)/√3 and (1,1,0)/√2. The one-sided diagonals make Σx, Σxy ≠ 0, so (SᵀS)⁻¹ has
/// off-diagonal terms: with rates 6..20 the (fx, fy) correlation is −0.63, (fx, Δ) −0.19.
std::vector<Eigen::Vector3d> axis_and_diagonal_settings(int first = 2, int last = 10) {
  auto out = axis_settings(true);
  const Eigen::Vector3d d1 = Eigen::Vector3d(1, 1, 1).normalized(), d2 = Eigen::Vector3d(1, 1, 0).normalized();
  for (int r = first; r <= last; r += 2) {
    out.push_back(d1 * r);
    out.push_back(d2 * r);
  }
  return out;
}

/// Six sensors along the face normals of half a regular dodecahedron, 0.05 V/(deg/s) each.
Eigen::MatrixXd dodecahedron_F() {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  const Eigen::Vector3d n[6] = {{0, 1, phi}, {0, -1, phi}, {1, phi, 0}, {-1, phi, 0}, {phi, 0, 1}, {phi, 0, -1}};
  Eigen::MatrixXd F(6, 3);
  for (int j = 0; j < 6; ++j) F.row(j) = 0.05 * n[j].normalized().transpose();
  return F;
}
Eigen::VectorXd six_biases() {
  Eigen::VectorXd b(6);
  b << 0.426, -0.177, 0.192, 0.05, -0.3, 0.0;
  return b;
}

std::vector<std::string> names_of(long q) {
  std::vector<std::string> n;
  for (long j = 0; j < q; ++j) n.push_back("g" + std::to_string(j));
  return n;
}

/// λ = F r + Δ for every setting, `per_setting` rows each, plus
///   (setting offset ~ N(0, sigma_setting), one per setting and sensor, shared by its rows)
/// + (independent noise ~ N(0, sigma_sample), one per row and sensor).
RateTableData make_data(const std::vector<Eigen::Vector3d>& settings, const Eigen::MatrixXd& F,
                        const Eigen::VectorXd& bias, int per_setting, double sigma_setting,
                        double sigma_sample, Rng* rng) {
  const long q = F.rows();
  RateTableData d;
  d.names = names_of(q);
  d.outputs_V.resize(static_cast<long>(settings.size()) * per_setting, q);
  long r = 0;
  for (const auto& s : settings) {
    Eigen::VectorXd offset = Eigen::VectorXd::Zero(q);
    if (sigma_setting > 0)
      for (long j = 0; j < q; ++j) offset(j) = sigma_setting * rng->normal();
    for (int k = 0; k < per_setting; ++k, ++r) {
      d.input_deg_s.push_back(s);
      Eigen::VectorXd lam = F * s + bias + offset;
      if (sigma_sample > 0)
        for (long j = 0; j < q; ++j) lam(j) += sigma_sample * rng->normal();
      d.outputs_V.row(r) = lam.transpose();
    }
  }
  return d;
}

/// S with rows (x, y, z, 1), eqs. 6-7, one row per entry of `settings`.
Eigen::MatrixXd design(const std::vector<Eigen::Vector3d>& settings) {
  Eigen::MatrixXd S(static_cast<long>(settings.size()), 4);
  for (std::size_t i = 0; i < settings.size(); ++i) S.row(static_cast<long>(i)) << settings[i].transpose(), 1.0;
  return S;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

/// The CalibrationError message of f(), or "" if it did not throw one.
template <class Fn>
std::string error_of(Fn&& f) {
  try {
    f();
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// 1. Exact data, three orthogonal (Table 3) sensors.

TEST(Calibration, ExactTable3DataIsRecoveredWithZeroSigma) {
  // λ = F r + Δ exactly, r on each axis −10..10 step 2 (zero repeated on each axis: 33 rows,
  // 31 distinct settings). Least squares on consistent data returns F and Δ up to rounding:
  // |S| ~ 10, cond(S) ~ 10, so 1e-12 V/(deg/s) is ~1e3 ulps of 0.05.
  const Eigen::Matrix3d F = table3_F();
  const Eigen::Vector3d b = table3_bias();
  const RateTableData d = make_data(axis_settings(false), F, b, 1, 0, 0, nullptr);
  const Calibration c = calibrate(d);
  EXPECT_EQ(c.samples, 33) << "every row is a sample";
  EXPECT_EQ(c.settings, 31) << "the zero rate on x, y and z is one distinct setting";
  ASSERT_EQ(c.sensors.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    const auto& s = c.sensors[static_cast<std::size_t>(j)];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.f(k), F(j, k), 1e-12) << "sensor " << j << " f(" << k << ")";
    EXPECT_NEAR(s.bias, b(j), 1e-12) << "sensor " << j << " bias";
    // C = |f|, e = f / C (eqs. 2-5).
    EXPECT_NEAR(s.scale_factor, F.row(j).norm(), 1e-12) << "sensor " << j << " scale factor |f|";
    // Exact data: the residuals are zero, so σ_λ and hence eq. 9's σ are zero, not NaN. Zero up
    // to rounding: λ ~ 0.5 V carries ~1e-16 V of it, and the SVD solve another few ulps, so the
    // residual scatter is ~1e-16 V, not bit-exact 0 (an exact 0 would need a threshold the code
    // does not have). Bound: σ_λ ≤ 1e-15 V (1e-12 of the 1 mV noise floor), σ_f ≤ 1e-15 · √K with
    // √((SᵀS)⁻¹_kk) ≈ 0.05 per deg/s, σ_Δ ≤ 1e-15 · 0.18.
    ASSERT_FALSE(std::isnan(s.sigma_lambda)) << "sensor " << j << " σ_λ is a number";
    EXPECT_LE(s.sigma_lambda, 1e-15) << "sensor " << j << " σ_λ of exact data";
    for (int k = 0; k < 3; ++k) {
      ASSERT_FALSE(std::isnan(s.sigma_f(k))) << "sensor " << j << " σ_f(" << k << ") is a number";
      EXPECT_LE(s.sigma_f(k), 1e-16) << "sensor " << j << " σ_f(" << k << ") of exact data";
    }
    ASSERT_FALSE(std::isnan(s.sigma_bias)) << "sensor " << j << " σ_Δ is a number";
    EXPECT_LE(s.sigma_bias, 1e-15) << "sensor " << j << " σ_Δ of exact data";
  }
  // Alignment of the X gyro: angle between f and +x, acos(f_x / |f|) = atan(|(f_y, f_z)| / f_x).
  const double align_x = std::atan(std::hypot(0.0005, 0.0001) / 0.0527) * 1000;  // 9.675 mrad
  EXPECT_NEAR(c.sensors[0].alignment_error_mrad, align_x, 1e-6) << "X gyro misalignment [mrad]";
  EXPECT_EQ(c.sensors[1].nominal_axis, Eigen::Vector3d(0, -1, 0)) << "Y gyro reads reversed: nominal −y";
  // Eq. 15: x = F⁻¹ (λ − Δ); second method: Eigen's 3 × 3 inverse of the true F. Entries ~20, so
  // 1e-9 deg/s per V leaves room for the 1e-12 error of the estimated F amplified by |F⁻¹|² ~ 400.
  ASSERT_TRUE(c.has_compensation) << c.refusal;
  const Eigen::Matrix3d Finv = F.inverse();
  ASSERT_EQ(c.compensation.rows(), 3);
  ASSERT_EQ(c.compensation.cols(), 3);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(c.compensation(i, k), Finv(i, k), 1e-9) << "compensation(" << i << "," << k << ") = F⁻¹";
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(c.comp_bias(j), b(j), 1e-12) << "compensation bias " << j;
  // Condition number of S = σ_max / σ_min of the design, from Eigen's SVD of S built here.
  std::vector<Eigen::Vector3d> distinct = axis_settings(true);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(design(distinct));
  EXPECT_NEAR(c.condition, svd.singularValues()(0) / svd.singularValues()(3), 1e-9) << "condition of S";
}

TEST(Calibration, FourIndependentSettingsAreExactlyDeterminedWithZeroSigma) {
  // p = 4 (the minimum of eq. 6): no degrees of freedom, σ is reported 0, never 0/0.
  const std::vector<Eigen::Vector3d> settings = {Eigen::Vector3d::Zero(), {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  Rng rng(3);
  const Calibration c = calibrate(make_data(settings, table3_F(), table3_bias(), 1, 0, 1e-3, &rng));
  EXPECT_EQ(c.settings, 4) << "four distinct settings";
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(c.sensors[j].sigma_lambda, 0.0) << "sensor " << j << " σ_λ with zero dof";
    EXPECT_EQ(c.sensors[j].sigma_bias, 0.0) << "sensor " << j << " σ_Δ with zero dof";
  }
}

// ---------------------------------------------------------------------------------------------
// 2. A redundant skewed set: the compensation is the least-squares pseudo-inverse.

TEST(Calibration, RedundantDodecahedronSetGetsThePseudoInverse) {
  const Eigen::MatrixXd F = dodecahedron_F();
  const Eigen::VectorXd b = six_biases();
  Rng rng(20240601);
  const Calibration c = calibrate(make_data(axis_and_diagonal_settings(), F, b, 1, 0, 1e-3, &rng));
  ASSERT_EQ(c.sensors.size(), 6u);
  ASSERT_TRUE(c.has_compensation) << c.refusal;
  ASSERT_EQ(c.compensation.rows(), 3);
  ASSERT_EQ(c.compensation.cols(), 6);
  Eigen::MatrixXd Fhat(6, 3);
  for (int j = 0; j < 6; ++j) Fhat.row(j) = c.sensors[static_cast<std::size_t>(j)].f.transpose();
  // C F̂ = I: a left inverse of the estimated F. Six half-dodecahedron axes give Σ n nᵀ = 2 I, so
  // C ≈ Fᵀ / (2 · 0.05²), entries ≤ 10 deg/s per V, and 1e-9 is ~1e5 ulps.
  const Eigen::Matrix3d CF = c.compensation * Fhat;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(CF(i, k), i == k ? 1.0 : 0.0, 1e-9) << "(C F)(" << i << "," << k << ")";
  // The least-squares left inverse (F̂ᵀF̂)⁻¹F̂ᵀ from the normal equations (a second method: LDLᵀ
  // of the 3 × 3 Gram matrix, not an SVD / complete orthogonal decomposition).
  const Eigen::MatrixXd P = (Fhat.transpose() * Fhat).ldlt().solve(Fhat.transpose());
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(c.compensation(i, k), P(i, k), 1e-9) << "C(" << i << "," << k << ") = (FᵀF)⁻¹Fᵀ";
  // And the estimates lie near the truth: within 5 of their own reported σ (1 mV noise).
  for (int j = 0; j < 6; ++j) {
    const auto& s = c.sensors[static_cast<std::size_t>(j)];
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(s.f(k), F(j, k), 5 * s.sigma_f(k)) << "sensor " << j << " f(" << k << ") within 5σ";
    EXPECT_NEAR(s.bias, b(j), 5 * s.sigma_bias) << "sensor " << j << " bias within 5σ";
  }
  for (int j = 0; j < 6; ++j) EXPECT_EQ(c.comp_bias(j), c.sensors[static_cast<std::size_t>(j)].bias) << "comp bias " << j;
}

// ---------------------------------------------------------------------------------------------
// 3. The reported σ are honest: they match the spread of the estimates over seeds.

TEST(Calibration, ReportedSigmaMatchesTheSpreadOverSeeds) {
  // One sample per setting, independent N(0, 1 mV): exactly eq. 9's assumptions. Over n = 300
  // seeds the sample standard deviation of an estimate has a relative standard error
  // 1/√(2(n−1)) = 4.1 %, so 15 % is 3.7 of those. The average reported σ is σ̄_λ √((SᵀS)⁻¹_kk)
  // with E[s] = c4(dof) σ = 0.994 σ (dof = 47 − 4 = 43) and scatters by ~0.6 % over the average.
  const int n = 300;
  const double sigma = 1e-3;
  const auto settings = axis_and_diagonal_settings(6, 20);
  const Eigen::MatrixXd F = dodecahedron_F();
  const Eigen::VectorXd b = six_biases();
  const int q = 6;
  // Per seed and sensor: g = (fx, fy, fz, Δ).
  std::vector<std::vector<Eigen::Vector4d>> est(q);
  std::vector<Eigen::Vector4d> rep_sigma_sum(q, Eigen::Vector4d::Zero());
  std::vector<double> rep_cov03_sum(q, 0.0), rep_cov01_sum(q, 0.0), rep_lambda_sum(q, 0.0);
  double pooled_sum = 0;
  for (int seed = 0; seed < n; ++seed) {
    Rng rng(derive_seed(1234, "seed" + std::to_string(seed)));
    const Calibration c = calibrate(make_data(settings, F, b, 1, 0, sigma, &rng));
    pooled_sum += c.sigma_lambda;
    for (int j = 0; j < q; ++j) {
      const auto& s = c.sensors[static_cast<std::size_t>(j)];
      est[j].emplace_back(s.f(0), s.f(1), s.f(2), s.bias);
      rep_sigma_sum[j] += Eigen::Vector4d(s.sigma_f(0), s.sigma_f(1), s.sigma_f(2), s.sigma_bias);
      rep_cov03_sum[j] += s.covariance(0, 3);
      rep_cov01_sum[j] += s.covariance(0, 1);
      rep_lambda_sum[j] += s.sigma_lambda;
    }
  }
  const char* label[4] = {"fx", "fy", "fz", "bias"};
  // Theory (eq. 9 with the true σ): σ √((SᵀS)⁻¹_kk), from the normal equations built here.
  const Eigen::MatrixXd S = design(settings);
  const Eigen::Matrix4d K = (S.transpose() * S).inverse();
  for (int j = 0; j < q; ++j) {
    Eigen::Vector4d mean = Eigen::Vector4d::Zero();
    for (const auto& g : est[j]) mean += g;
    mean /= n;
    Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
    for (const auto& g : est[j]) cov += (g - mean) * (g - mean).transpose();
    cov /= (n - 1);
    const Eigen::Vector4d rep = rep_sigma_sum[j] / n;
    for (int k = 0; k < 4; ++k) {
      const double spread = std::sqrt(cov(k, k));
      EXPECT_NEAR(rep(k) / spread, 1.0, 0.15) << "sensor " << j << " " << label[k] << ": reported σ "
                                              << rep(k) << " vs spread over seeds " << spread;
      EXPECT_NEAR(rep(k) / (sigma * std::sqrt(K(k, k))), 1.0, 0.03)
          << "sensor " << j << " " << label[k] << ": reported σ vs eq. 9 with the true σ";
    }
    EXPECT_NEAR(rep_lambda_sum[j] / n / sigma, 1.0, 0.10) << "sensor " << j << " average σ_λ vs 1 mV";
    // Covariance (fx, fy) and (fx, Δ). For jointly normal a, b the sample covariance over n draws
    // has standard deviation σ_a σ_b √((1 + ρ²)/(n − 1)) (≤ 8.2 % of σ_a σ_b at n = 300); 4 of
    // those is the tolerance. The reported average scatters far less (~0.6 %). (fx, fy) has
    // ρ = −0.63, 2.7 tolerances from zero, so a reported covariance of 0 would fail; (fx, Δ) with
    // ρ = −0.19 checks the sign convention of the bias column only loosely.
    for (auto [k2, rep_sum] : {std::pair{1, rep_cov01_sum[j]}, std::pair{3, rep_cov03_sum[j]}}) {
      const double rep_cov = rep_sum / n;
      const double rho = rep_cov / (rep(0) * rep(k2));
      if (k2 == 1) {
        ASSERT_LT(rho, -0.5) << "the design gives (fx, fy) a strong correlation";
      }
      const double tol = 4 * rep(0) * rep(k2) * std::sqrt((1 + rho * rho) / (n - 1));
      EXPECT_NEAR(cov(0, k2), rep_cov, tol) << "sensor " << j << " cov(fx, " << label[k2]
                                            << "): empirical vs reported (ρ = " << rho << ")";
    }
  }
  EXPECT_NEAR(pooled_sum / n / sigma, 1.0, 0.10) << "pooled σ_λ vs 1 mV";
}

// ---------------------------------------------------------------------------------------------
// 4. Correlated samples within a setting: the fit to setting means keeps σ honest.

TEST(Calibration, CorrelatedSamplesWithinASettingDoNotShrinkSigma) {
  // λ = F r + Δ + e_setting + ε_sample, e ~ N(0, 1 mV) shared by the setting's 100 samples,
  // ε ~ N(0, 0.1 mV). A setting mean scatters by √(σ_s² + σ_n²/100) ≈ σ_s, so σ_f from the means
  // is σ_s √((SᵀS)⁻¹). Eq. 9 on all N = 100 m samples as if independent uses (S_allᵀS_all)⁻¹ =
  // (SᵀS)⁻¹ / 100 and a residual σ ≈ √(σ_s² + σ_n²): about 10 times too small.
  // 300 seeds: relative standard error of the spread 4.1 %, so 20 % is ~5 of those.
  const int n = 300, per = 100;
  const double sigma_s = 1e-3, sigma_n = 1e-4;
  const auto settings = axis_settings(true);
  const Eigen::Matrix3d F = table3_F();
  const Eigen::Vector3d b = table3_bias();
  std::vector<std::vector<Eigen::Vector4d>> est(3);
  std::vector<Eigen::Vector4d> rep_sum(3, Eigen::Vector4d::Zero()), naive_sum(3, Eigen::Vector4d::Zero());
  // The naive all-sample design is the same for every seed.
  std::vector<Eigen::Vector3d> all;
  for (const auto& s : settings)
    for (int k = 0; k < per; ++k) all.push_back(s);
  const Eigen::MatrixXd Sa = design(all);
  const Eigen::Matrix4d Ka = (Sa.transpose() * Sa).inverse();
  const double N = static_cast<double>(all.size());
  for (int seed = 0; seed < n; ++seed) {
    Rng rng(derive_seed(777, "seed" + std::to_string(seed)));
    const RateTableData d = make_data(settings, F, b, per, sigma_s, sigma_n, &rng);
    const Calibration c = calibrate(d);
    // Naive eq. 8-9 over every sample.
    const Eigen::MatrixXd G = (Sa.transpose() * Sa).ldlt().solve(Sa.transpose() * d.outputs_V);
    const Eigen::MatrixXd E = d.outputs_V - Sa * G;
    for (int j = 0; j < 3; ++j) {
      const auto& s = c.sensors[static_cast<std::size_t>(j)];
      est[j].emplace_back(s.f(0), s.f(1), s.f(2), s.bias);
      rep_sum[j] += Eigen::Vector4d(s.sigma_f(0), s.sigma_f(1), s.sigma_f(2), s.sigma_bias);
      const double s2 = E.col(j).squaredNorm() / (N - 4);
      naive_sum[j] += (s2 * Ka.diagonal()).cwiseSqrt();
    }
  }
  const char* label[4] = {"fx", "fy", "fz", "bias"};
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector4d mean = Eigen::Vector4d::Zero();
    for (const auto& g : est[j]) mean += g;
    mean /= n;
    Eigen::Vector4d var = Eigen::Vector4d::Zero();
    for (const auto& g : est[j]) var += (g - mean).cwiseAbs2();
    const Eigen::Vector4d spread = (var / (n - 1)).cwiseSqrt();
    const Eigen::Vector4d rep = rep_sum[j] / n, naive = naive_sum[j] / n;
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(rep(k) / spread(k), 1.0, 0.20)
          << "sensor " << j << " " << label[k] << ": reported σ " << rep(k) << " vs spread " << spread(k);
      EXPECT_GT(rep(k), 5 * naive(k)) << "sensor " << j << " " << label[k] << ": reported σ " << rep(k)
                                      << " must be far above the naive all-sample eq. 9 " << naive(k);
      // The naive value is the one that is wrong: ~1/10 of the true spread (ratio 0.1005 derived above).
      EXPECT_NEAR(naive(k) / spread(k), 0.1005, 0.025) << "sensor " << j << " " << label[k] << ": naive / spread";
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Degenerate inputs are refused.

TEST(Calibration, InputsAlongOneAxisOnlyAreRefusedForRank) {
  std::vector<Eigen::Vector3d> x_only;
  for (int k = -5; k <= 5; ++k) x_only.emplace_back(2.0 * k, 0, 0);
  const RateTableData d = make_data(x_only, table3_F(), table3_bias(), 1, 0, 0, nullptr);
  const std::string msg = error_of([&] { calibrate(d); });
  EXPECT_THAT(msg, AnyOf(HasSubstr("rank"), HasSubstr("condition"))) << "x-only inputs: 11 settings, rank 2";
}

TEST(Calibration, FewerThanFourSettingsAreRefused) {
  // Three distinct settings, many samples each: still three equations for four unknowns.
  const std::vector<Eigen::Vector3d> three = {{10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  Rng rng(5);
  const RateTableData d = make_data(three, table3_F(), table3_bias(), 50, 0, 1e-3, &rng);
  const std::string msg = error_of([&] { calibrate(d); });
  EXPECT_FALSE(msg.empty()) << "3 distinct settings (150 samples) must throw CalibrationError";
}

// ---------------------------------------------------------------------------------------------
// 6. Fewer than three sensors: estimates, but no compensation.

TEST(Calibration, TwoSensorsCalibrateButGetNoCompensation) {
  const Eigen::MatrixXd F = table3_F().topRows(2);
  const Eigen::VectorXd b = table3_bias().head(2);
  const Calibration c = calibrate(make_data(axis_settings(false), F, b, 1, 0, 0, nullptr));
  ASSERT_EQ(c.sensors.size(), 2u);
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(c.sensors[static_cast<std::size_t>(j)].f(k), F(j, k), 1e-12) << "sensor " << j << " f(" << k << ")";
  EXPECT_FALSE(c.has_compensation) << "two sensors cannot give three rates";
  EXPECT_THAT(c.refusal, HasSubstr("at least 3")) << "refusal text";
}

// ---------------------------------------------------------------------------------------------
// 7. The strict CSV reader.

TEST(CalibrationReader, ReadsAValidFile) {
  const std::string path = write_temp("wtsim_cal_ok.csv",
                                      "x_deg_s,y_deg_s,z_deg_s,gx_V,gy_V\n"
                                      "0,0,0,0.426,0.177\n"
                                      "\n"
                                      " 2 , 0,0,0.5314,-1e-3\n");
  const RateTableData d = read_rate_table(path);
  ASSERT_EQ(d.names, (std::vector<std::string>{"gx", "gy"}));
  ASSERT_EQ(d.input_deg_s.size(), 2u) << "blank lines are skipped";
  EXPECT_EQ(d.input_deg_s[1], Eigen::Vector3d(2, 0, 0)) << "second row's input (spaces trimmed)";
  EXPECT_EQ(d.outputs_V(1, 0), 0.5314) << "gx at row 2";
  EXPECT_EQ(d.outputs_V(1, 1), -1e-3) << "gy at row 2";
}

TEST(CalibrationReader, NonFiniteValueNamesFileLineColumn) {
  // Line 3, cell 2 starts at character 3 ("0," before it).
  const std::string path = write_temp("wtsim_cal_nan.csv",
                                      "x_deg_s,y_deg_s,z_deg_s,gx_V\n"
                                      "0,0,0,0.4\n"
                                      "0,nan,0,0.4\n");
  EXPECT_THAT(error_of([&] { read_rate_table(path); }), HasSubstr(path + ":3:3")) << "nan at line 3 column 3";
  const std::string path2 = write_temp("wtsim_cal_inf.csv",
                                       "x_deg_s,y_deg_s,z_deg_s,gx_V\n"
                                       "0,0,0,inf\n");
  // "0,0,0," is 6 characters: the cell starts at column 7.
  EXPECT_THAT(error_of([&] { read_rate_table(path2); }), HasSubstr(path2 + ":2:7")) << "inf at line 2 column 7";
}

TEST(CalibrationReader, MissingColumnIsAnError) {
  const std::string path = write_temp("wtsim_cal_noz.csv", "x_deg_s,y_deg_s,gx_V\n0,0,0.4\n");
  const std::string msg = error_of([&] { read_rate_table(path); });
  EXPECT_THAT(msg, HasSubstr(path + ":1:")) << "names the header line";
  EXPECT_THAT(msg, HasSubstr("z_deg_s")) << "names the missing column";
}

TEST(CalibrationReader, UnknownColumnNamesItsPosition) {
  // "x_deg_s,y_deg_s,z_deg_s," is 24 characters: temp_C starts at column 25.
  const std::string path = write_temp("wtsim_cal_unknown.csv", "x_deg_s,y_deg_s,z_deg_s,temp_C,gx_V\n0,0,0,20,0.4\n");
  const std::string msg = error_of([&] { read_rate_table(path); });
  EXPECT_THAT(msg, HasSubstr(path + ":1:25")) << "unknown column at line 1 column 25";
  EXPECT_THAT(msg, HasSubstr("temp_C")) << "names the column";
}

// DISABLED: suspected bug (report). read_rate_table accepts a second x_deg_s column silently and
// uses the later one (sim/calibration.cpp, the `h == "x_deg_s"` branch of the header loop), while a
// repeated sensor column is an error. Here the row would read x = 5 instead of 1.
TEST(CalibrationReader, RepeatedRateColumnIsAnError) {
  const std::string path = write_temp("wtsim_cal_dup.csv", "x_deg_s,y_deg_s,z_deg_s,x_deg_s,gx_V\n1,0,0,5,0.4\n");
  // "x_deg_s,y_deg_s,z_deg_s," is 24 characters: the second x_deg_s starts at column 25.
  EXPECT_THAT(error_of([&] { read_rate_table(path); }), HasSubstr(path + ":1:25")) << "repeated x_deg_s";
}

TEST(CalibrationReader, WrongCellCountNamesTheLine) {
  const std::string path = write_temp("wtsim_cal_cells.csv",
                                      "x_deg_s,y_deg_s,z_deg_s,gx_V\n"
                                      "0,0,0,0.4\n"
                                      "2,0,0,0.5\n"
                                      "4,0,0\n");
  EXPECT_THAT(error_of([&] { read_rate_table(path); }), HasSubstr(path + ":4:")) << "short row at line 4";
}

// ---------------------------------------------------------------------------------------------
// 8. The YAML it writes.

TEST(CalibrationYaml, RoundTripsTheEstimatesAndTheCompensation) {
  // Numbers are written with 9 significant digits: relative error ≤ 5e-9, so 1e-8 relative.
  Rng rng(88);
  const Calibration c = calibrate(make_data(axis_and_diagonal_settings(), dodecahedron_F(), six_biases(), 1, 0, 1e-3, &rng));
  const YAML::Node y = YAML::Load(calibration_yaml(c));
  auto rel = [](double a) { return 1e-8 * std::abs(a) + 1e-300; };
  ASSERT_TRUE(y["sensors"].IsSequence());
  ASSERT_EQ(y["sensors"].size(), c.sensors.size());
  for (std::size_t j = 0; j < c.sensors.size(); ++j) {
    const YAML::Node s = y["sensors"][j];
    EXPECT_EQ(s["name"].as<std::string>(), c.sensors[j].name) << "sensor " << j << " name";
    ASSERT_EQ(s["f_V_per_deg_s"].size(), 3u);
    for (int k = 0; k < 3; ++k) {
      const double v = s["f_V_per_deg_s"][k].as<double>();
      EXPECT_NEAR(v, c.sensors[j].f(k), rel(c.sensors[j].f(k))) << "sensor " << j << " f(" << k << ")";
    }
    EXPECT_NEAR(s["bias_V"].as<double>(), c.sensors[j].bias, rel(c.sensors[j].bias)) << "sensor " << j << " bias";
    EXPECT_NEAR(s["sigma_bias"].as<double>(), c.sensors[j].sigma_bias, rel(c.sensors[j].sigma_bias)) << "sensor " << j << " σ_Δ";
  }
  ASSERT_TRUE(y["compensation"].IsMap());
  const YAML::Node m = y["compensation"]["matrix_deg_s_per_V"];
  ASSERT_EQ(m.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(m[i].size(), 6u);
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(m[i][k].as<double>(), c.compensation(i, k), rel(c.compensation(i, k))) << "matrix(" << i << "," << k << ")";
  }
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(y["compensation"]["bias_V"][k].as<double>(), c.comp_bias(k), rel(c.comp_bias(k))) << "comp bias " << k;
  EXPECT_EQ(y["settings"].as<int>(), c.settings) << "settings";
}

TEST(CalibrationYaml, NoCompensationIsNull) {
  const Calibration c = calibrate(make_data(axis_settings(false), table3_F().topRows(2), table3_bias().head(2), 1, 0, 0, nullptr));
  const YAML::Node y = YAML::Load(calibration_yaml(c));
  EXPECT_TRUE(y["compensation"].IsNull()) << "q = 2: compensation: null";
}

// DISABLED: suspected bug (report). calibration_yaml writes sensor names unquoted, so a name the
// reader accepts (any header text ending in _V, e.g. "a: b_V") makes the file unparseable.
TEST(CalibrationYaml, NamesAreQuoted) {
  RateTableData d = make_data(axis_settings(false), table3_F(), table3_bias(), 1, 0, 0, nullptr);
  d.names = {"a: b", "g #1", "[z]"};
  YAML::Node y;
  ASSERT_NO_THROW(y = YAML::Load(calibration_yaml(calibrate(d)))) << "the YAML parses";
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_EQ(y["sensors"][j]["name"].as<std::string>(), d.names[j]) << "name " << j << " survives";
}

// ---------------------------------------------------------------------------------------------
// 9. The calibration file feeds a variant's computer stage.

TEST(CalibrationYaml, FileLoadsIntoTheComputerStage) {
  const Calibration c = calibrate(make_data(axis_settings(false), table3_F(), table3_bias(), 1, 0, 0, nullptr));
  ASSERT_TRUE(c.has_compensation);
  const std::string path = write_temp("wtsim_cal_pipeline.yaml", calibration_yaml(c));
  const Scenario sc = load_scenario(kDefault, {"imus.fog_analog_eq15.gyro.stages[4].compensation={calibration_file: " + path + "}"});
  const auto& comp = std::get<ss::ComputerInputParams>(sc.imus.at("fog_analog_eq15").gyro.stages.back());
  ASSERT_EQ(comp.C.rows(), 3);
  ASSERT_EQ(comp.C.cols(), 3);
  // C [rad/s per V] = compensation [deg/s per V] · π/180; 9 digits in the file: 1e-8 relative.
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      const double want = c.compensation(i, k) * kDeg;
      EXPECT_NEAR(comp.C(i, k), want, 1e-8 * std::abs(want) + 1e-15) << "C(" << i << "," << k << ")";
    }
  ASSERT_EQ(comp.offset.size(), 3);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(comp.offset(j), c.comp_bias(j), 1e-8 * std::abs(c.comp_bias(j))) << "offset " << j;
}

// ---------------------------------------------------------------------------------------------
// 10. The simulated procedure through fog_analog.

TEST(CalibrationProcedure, SimulatedRateTableRecoversTable3) {
  const Scenario sc = load_scenario(kDefault);
  const std::string csv = simulate_rate_table(sc, "fog_analog", ProcedureParams{}, 42);
  std::istringstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "x_deg_s,y_deg_s,z_deg_s,gx_V,gy_V,gz_V") << "header";
  // 3 axes × 11 settings (−10..10 step 2), 10 s at 10 Hz = 100 samples each.
  const std::set<double> allowed = {-10, -8, -6, -4, -2, 0, 2, 4, 6, 8, 10};
  int rows = 0, bad_rate = 0, two_axes = 0, bad_cells = 0;
  std::string text = line + "\n";
  while (std::getline(in, line)) {
    ++rows;
    text += line + "\n";
    std::vector<double> v;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() != 6) { ++bad_cells; continue; }
    int nonzero = 0;
    for (int a = 0; a < 3; ++a) {
      if (!allowed.count(v[static_cast<std::size_t>(a)])) ++bad_rate;
      if (v[static_cast<std::size_t>(a)] != 0) ++nonzero;
    }
    if (nonzero > 1) ++two_axes;
  }
  EXPECT_EQ(rows, 3300) << "33 settings × 100 samples";
  EXPECT_EQ(bad_cells, 0) << "rows with other than 6 cells";
  EXPECT_EQ(bad_rate, 0) << "rates outside {−10, …, 10}";
  EXPECT_EQ(two_axes, 0) << "rows with a rate on more than one axis";
  const std::string path = write_temp("wtsim_cal_sim.csv", text);
  const Calibration c = calibrate(read_rate_table(path));
  EXPECT_EQ(c.samples, 3300) << "every row is a sample";
  EXPECT_EQ(c.settings, 31) << "the zero rate of the three axes is one distinct input vector";
  ASSERT_EQ(c.sensors.size(), 3u);
  // The chain's F is Table 3's (F = D M, config/sensors.yaml), so the estimate must lie within 3
  // of its own reported σ of the diagonal and of Δ. (The 8-bit D/A's 0.78 deg/s step, 41 mV,
  // dominates the residuals: σ_λ comes out ≈ 5 mV and σ_f ≈ 2.5e-4, see the report.)
  const Eigen::Matrix3d F = table3_F();
  const Eigen::Vector3d b = table3_bias();
  for (int j = 0; j < 3; ++j) {
    const auto& s = c.sensors[static_cast<std::size_t>(j)];
    EXPECT_NEAR(s.f(j), F(j, j), 3 * s.sigma_f(j))
        << "gyro " << j << " scale factor: estimate " << s.f(j) << " ± " << s.sigma_f(j);
    EXPECT_NEAR(s.bias, b(j), 3 * s.sigma_bias) << "gyro " << j << " bias: estimate " << s.bias << " ± " << s.sigma_bias;
  }
}

}  // namespace
}  // namespace wtsim::sim
