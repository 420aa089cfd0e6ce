// The loop-gain study (sim/analysis/gain_study.hpp): its scaled law against the config's, its rows at
// s = 1 against the stability analysis called directly, the gain margin's exact shift with the loop
// gain, the onset rule on rows made by hand, and the delay's cost growing with the gain.
#include "sim/analysis/gain_study.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/sas.hpp"
#include "sim/config/load.hpp"
#include "sim/linearize.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {
namespace {

const Scenario& config() {
  static const Scenario sc = load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml");
  return sc;
}

/// Equal, or both the same infinity (margins() leaves a margin it never finds at +inf).
::testing::AssertionResult same(double a, double b, double tol) {
  if (a == b || std::fabs(a - b) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (tolerance " << tol << ")";
}

const GainRow& row(const std::vector<GainRow>& rows, double scale, const std::string& imu, const std::string& clock,
                   const std::string& loop) {
  for (const auto& r : rows)
    if (r.gain_scale == scale && r.imu == imu && r.clock == clock && r.loop == loop) return r;
  throw std::runtime_error("no row " + imu + " " + clock + " " + loop);
}

// ---------------------------------------------------------------------------------------------
// The scaled law

TEST(GainStudyScaling, MultipliesTheAttitudeLoopsOfTheChosenAxesOnly) {
  // Sas::linear_gains: every entry of row j (elevator, aileron, rudder) is k_rate_s or k_attitude
  // of axis j, alone or times a position-loop gain. Scaling the roll axis by 2.5 therefore scales
  // the aileron row of Ky and Ki by 2.5 exactly (one rounding: 1 ulp) and leaves the others.
  const double s = 2.5;
  const Scenario scaled = with_sas_gains_scaled(config(), s, {false, true, false});
  const auto g0 = config().law->linear_gains(), g1 = scaled.law->linear_gains();
  for (int j = 0; j < 3; ++j) {
    const double k = j == 1 ? s : 1.0;
    for (int c = 0; c < 9; ++c) EXPECT_NEAR(g1.Ky(j, c), k * g0.Ky(j, c), 1e-15 * std::fabs(k * g0.Ky(j, c))) << j << "," << c;
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(g1.Ki(j, c), k * g0.Ki(j, c), 1e-15 * std::fabs(k * g0.Ki(j, c))) << j << "," << c;
  }
  const auto& p0 = dynamic_cast<const controllers::Sas&>(*config().law).params();
  const auto& p1 = dynamic_cast<const controllers::Sas&>(*scaled.law).params();
  EXPECT_EQ(p1.lateral.k_p_rad_m, p0.lateral.k_p_rad_m) << "the position loops are not scaled";
  EXPECT_EQ(p1.lateral.k_i_rad_m_s, p0.lateral.k_i_rad_m_s);
  EXPECT_EQ(p1.lift.k_p_rad_m, p0.lift.k_p_rad_m);
  EXPECT_EQ(p1.roll.k_attitude, s * p0.roll.k_attitude);
  EXPECT_EQ(p1.pitch.k_rate_s, p0.pitch.k_rate_s);
  EXPECT_EQ(p0.roll.k_attitude, dynamic_cast<const controllers::Sas&>(*config().law).params().roll.k_attitude)
      << "the config's own law is untouched";
  for (double bad : {0.0, -1.0, double(NAN), double(INFINITY)}) EXPECT_THROW(with_sas_gains_scaled(config(), bad), std::invalid_argument) << bad;
}

TEST(GainStudyScaling, TrimDoesNotDependOnTheSasGains) {
  // The study trims once (gain_study.hpp): the engaged law's trim conditions z = z_ref, y = y_ref,
  // ψ = ψ_ref hold no gain, so the nine trim equations are the same function at any scale and
  // KINSOL, deterministic, lands on the same point. 1e-12 rad / m: far below anything that moves
  // the linear model (its finite-difference steps are 1 mm / 1 mrad).
  const TrimResult a = trim(config(), 35), b = trim(with_sas_gains_scaled(config(), 3), 35);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.surfaces(i), b.surfaces(i), 1e-12) << i;
    EXPECT_NEAR(a.euler(i), b.euler(i), 1e-12) << i;
  }
  EXPECT_NEAR((a.x - b.x).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The rows

TEST(GainStudy, ScaleOneRowsAreTheStabilityAnalysisOfTheConfig) {
  // A second path: margins() and sampled_modes() on the unscaled config, with their own trim and
  // linear model. The study's law at s = 1 is a new Sas with the same gains (x * 1 is exact), so
  // the figures agree to rounding; 1e-9 absolute on degrees, dB, ms, Hz and ζ.
  GainStudyOptions o;
  o.scales = {1};
  o.imus = {"fog_analog"};
  const GainStudy st = run_gain_study(config(), o);
  const LinearModel lm = linearize(config(), trim(config(), 35));
  std::map<std::string, const ModeRow*> least;  // by imu/clock
  for (const std::string imu : {"ideal", "fog_analog"}) {
    const auto modes = sampled_modes(config(), lm, imu);
    for (const auto& m : modes) {
      if (!governed(m.mode) || m.mode == "controller/sensor state") continue;
      const ModeRow*& l = least[imu + "/" + m.clock];
      if (!l || m.damping < l->damping) l = &m;
    }
    const auto direct = margins(config(), lm, imu, true);
    ASSERT_EQ(direct.size(), imu == "ideal" ? 3u : 6u) << imu << ": given, or mean and worst";
    for (const auto& m : direct) {
      const GainRow& r = row(st.rows, 1, imu, m.clock, m.loop);
      EXPECT_EQ(r.reference, imu == "ideal");
      EXPECT_TRUE(same(r.gain_margin_db, m.gain_margin_db, 1e-9)) << imu << " " << m.clock << " " << m.loop;
      EXPECT_TRUE(same(r.phase_margin_deg, m.phase_margin_deg, 1e-9)) << imu << " " << m.clock << " " << m.loop;
      EXPECT_TRUE(same(r.delay_margin_ms, m.delay_margin_ms, 1e-9)) << imu << " " << m.clock << " " << m.loop;
      EXPECT_TRUE(same(r.crossover_hz, m.crossover_hz, 1e-9)) << imu << " " << m.clock << " " << m.loop;
      const ModeRow* l = least[imu + "/" + m.clock];
      ASSERT_NE(l, nullptr) << imu << " " << m.clock;
      EXPECT_TRUE(same(r.min_governed_damping, l->damping, 1e-9)) << imu << " " << m.clock;
      EXPECT_EQ(r.min_governed_mode, l->mode);
      EXPECT_TRUE(same(r.min_governed_freq_hz, l->freq_hz, 1e-9));
    }
  }
  EXPECT_EQ(st.rows.size(), 9u) << "3 loops of the reference (given) and 6 of fog_analog (mean, worst)";
}

TEST(GainStudy, GainMarginShiftsByTwentyLogTheLoopsOwnScale) {
  // Loop j broken at its actuator input, the others closed: L_j = −[(I − H P_j)⁻¹ H]_jj with
  // H = K D G and P_j the identity without its (j, j) entry (stability.cpp margins_with). Scaling
  // axis j alone multiplies row j of K, so H' = S H with S = diag(1, .., s, .., 1) and, by the
  // push-through identity, (I − S H P_j)⁻¹ S H = S (I − H P_j S)⁻¹ H = S (I − H P_j)⁻¹ H, since
  // P_j S = P_j (P_j zeroes the only column S changes). So L_j' = s L_j: the phase is unchanged,
  // the phase crossovers stay where they were, |L_j| there is s times as large, and the gain
  // margin is GM − 20 log10 s, exactly up to rounding (1e-6 dB), while it stays > 0 (s > 1 admits
  // no new crossover with |L| < 1). The reference has no hold or delay, so D is the same at
  // every scale.
  const char* names[3] = {"pitch", "roll", "yaw"};
  for (int j = 0; j < 3; ++j) {
    GainStudyOptions o;
    o.scales = {1, 2, 2.5};
    o.imus = {};
    o.axes = {j == 0, j == 1, j == 2};
    const GainStudy st = run_gain_study(config(), o);
    const double gm1 = row(st.rows, 1, "ideal", "given", names[j]).gain_margin_db;
    ASSERT_TRUE(std::isfinite(gm1)) << names[j] << ": the loop needs a phase crossover for the check";
    ASSERT_GT(gm1, 20 * std::log10(2.5)) << names[j] << ": the margin must stay positive over the scales";
    for (double s : {2.0, 2.5})
      EXPECT_NEAR(row(st.rows, s, "ideal", "given", names[j]).gain_margin_db, gm1 - 20 * std::log10(s), 1e-6)
          << names[j] << " at s = " << s;
  }
}

TEST(GainStudy, DelayCostGrowsWithTheGain) {
  // A delay τ costs a loop ω_c τ of phase at its crossover ω_c; a larger roll gain moves the roll
  // crossover up, so fog_analog's 5 ms latency plus its hold's age (worst clock) cost more phase
  // margin at each larger scale, and its least governed damping falls further below the ideal
  // sensor's: by more at s = 3 than at s = 1 by at least 0.01 (a stated margin well above the
  // eigen-solver's noise, well below the effect the gain table of docs/analysis.md shows).
  GainStudyOptions o;
  o.scales = {1, 2, 3};
  o.imus = {"fog_analog"};
  const GainStudy st = run_gain_study(config(), o);
  double last_cost = -INFINITY, last_fc = 0;
  for (double s : o.scales) {
    const GainRow& ref = row(st.rows, s, "ideal", "given", "roll");
    const GainRow& fog = row(st.rows, s, "fog_analog", "worst", "roll");
    const double cost = ref.phase_margin_deg - fog.phase_margin_deg;
    EXPECT_GT(cost, last_cost + 1.0) << "roll phase-margin cost at s = " << s;
    EXPECT_GT(ref.crossover_hz, last_fc) << "roll crossover at s = " << s;
    last_cost = cost;
    last_fc = ref.crossover_hz;
  }
  auto drop = [&](double s) {
    return row(st.rows, s, "ideal", "given", "roll").min_governed_damping -
           row(st.rows, s, "fog_analog", "worst", "roll").min_governed_damping;
  };
  EXPECT_GT(drop(3), drop(1) + 0.01);
}

TEST(GainStudy, RefusesWhatItCannotStudy) {
  GainStudyOptions o;
  o.scales = {1};
  o.imus = {"nosuch"};
  EXPECT_THROW(run_gain_study(config(), o), std::invalid_argument);
  o.imus = {"fog_analog"};
  o.reference = "nosuch";
  EXPECT_THROW(run_gain_study(config(), o), std::invalid_argument);
  o.reference = "ideal";
  o.scales = {};
  EXPECT_THROW(run_gain_study(config(), o), std::invalid_argument);
  o.scales = {1, 0};
  EXPECT_THROW(run_gain_study(config(), o), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The onset rule on rows made by hand

/// Three loop rows of one variant, clock and scale: phase margins (pitch, roll, yaw) and ζ.
void add(std::vector<GainRow>& rows, double s, const std::string& imu, const std::string& clock, double zeta,
         std::array<double, 3> pm = {60, 50, 80}) {
  const char* names[3] = {"pitch", "roll", "yaw"};
  for (int j = 0; j < 3; ++j) {
    GainRow r;
    r.gain_scale = s;
    r.imu = imu;
    r.reference = imu == "ref";
    r.clock = clock;
    r.loop = names[j];
    r.phase_margin_deg = pm[j];
    r.min_governed_damping = zeta;
    r.min_governed_mode = imu + " mode";
    rows.push_back(r);
  }
}

TEST(GainOnsetRule, FirstScaleMoreThanAQuarterBelowTheReferenceAtTheWorstClock) {
  // Reference ζ 0.5 at every scale; the variant's worst clock 0.45 (10 % below), 0.375 (exactly
  // 25 %: not "more than"), 0.3 (40 %): the onset is s = 3. Its mean clock drops 80 % already at
  // s = 1, which the rule ignores (worst clock only). At s = 3 the reference's least phase margin
  // is on yaw (20°), the variant's yaw margin 7°.
  std::vector<GainRow> rows;
  for (double s : {1.0, 2.0, 3.0}) add(rows, s, "ref", "given", 0.5, {60, 50, s == 3 ? 20.0 : 70.0});
  add(rows, 1, "fog", "worst", 0.45);
  add(rows, 2, "fog", "worst", 0.375);
  add(rows, 3, "fog", "worst", 0.3, {55, 45, 7});
  for (double s : {1.0, 2.0, 3.0}) add(rows, s, "fog", "mean", 0.1);
  const auto on = find_onsets(rows, "ref", {"fog"});
  ASSERT_EQ(on.size(), 1u);
  ASSERT_TRUE(on[0].scale.has_value());
  EXPECT_EQ(*on[0].scale, 3.0);
  EXPECT_EQ(on[0].clock, "worst");
  EXPECT_EQ(on[0].reference_clock, "given");
  EXPECT_EQ(on[0].loop, "yaw");
  EXPECT_EQ(on[0].reference_phase_margin_deg, 20.0);
  EXPECT_EQ(on[0].phase_margin_deg, 7.0);
  EXPECT_DOUBLE_EQ(on[0].drop_fraction, 0.4);
  EXPECT_EQ(on[0].reference_damping, 0.5);
  EXPECT_EQ(on[0].damping, 0.3);
  EXPECT_EQ(onset_verdict(on[0]), "onset at s=3");
  EXPECT_FALSE(on[0].floor_scale.has_value()) << "0.3 is above the 0.2 floor";
}

TEST(GainOnsetRule, NotReachedSkipsAnUnstableReferenceAndUsesGivenWithoutRandomClocks) {
  // "b" has no random chain (clock given) and loses 20 % at s = 1 and 2: not an onset. At s = 4
  // the reference itself is unstable (ζ −0.05) and "b" far below: no delay cost can be told from
  // that, so no onset either. Verdict "not reached up to s=4". Floors: the reference's 0.15 at
  // s = 2 is under 0.2; "b" under it from s = 1 (0.168). Below s = 1 the floor is not counted
  // (both are under it at s = 0.5).
  std::vector<GainRow> rows;
  add(rows, 0.5, "ref", "given", 0.1);
  add(rows, 1, "ref", "given", 0.21);
  add(rows, 2, "ref", "given", 0.15);
  add(rows, 4, "ref", "given", -0.05);
  add(rows, 0.5, "b", "given", 0.09);
  add(rows, 1, "b", "given", 0.21 * 0.8);
  add(rows, 2, "b", "given", 0.15 * 0.8);
  add(rows, 4, "b", "given", -0.5);
  const auto on = find_onsets(rows, "ref", {"b"});
  ASSERT_EQ(on.size(), 1u);
  EXPECT_FALSE(on[0].scale.has_value());
  EXPECT_EQ(on[0].clock, "given");
  EXPECT_EQ(on[0].max_scale, 4.0);
  EXPECT_EQ(onset_verdict(on[0]), "not reached up to s=4");
  ASSERT_TRUE(on[0].floor_scale.has_value());
  EXPECT_EQ(*on[0].floor_scale, 1.0);
  ASSERT_TRUE(on[0].reference_floor_scale.has_value());
  EXPECT_EQ(*on[0].reference_floor_scale, 2.0);
}

}  // namespace
}  // namespace wtsim::sim
