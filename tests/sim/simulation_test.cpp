// Closed-loop runs of the default configuration: the SAS stabilises, the schedule switches where
// the config says, and a run is reproducible.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "sim/config/load.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {
namespace {

const std::string kDefault = WTSIM_SOURCE_DIR "/config/table4.yaml";

struct Rows final : RowSink {
  std::vector<std::string> cols;
  std::vector<std::vector<double>> rows;
  void begin(const std::vector<std::string>& c) override { cols = c; }
  void row(const double* v, std::size_t n) override { rows.emplace_back(v, v + n); }
  std::size_t idx(const std::string& name) const {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  }
  /// RMS of a column over t in [t0, t1).
  double rms(const std::string& name, double t0, double t1) const {
    const std::size_t c = idx(name), t = idx("t_s");
    double s = 0;
    int n = 0;
    for (const auto& r : rows)
      if (r[t] >= t0 && r[t] < t1) { s += r[c] * r[c]; ++n; }
    return n ? std::sqrt(s / n) : 0.0;
  }
};

const CaseSpec& find_case(const Scenario& sc, const std::string& id) {
  for (const auto& c : sc.cases)
    if (c.id == id) return c;
  throw std::runtime_error("no case " + id);
}

/// A doublet on one surface with the SAS either on throughout or off from the start.
Rows fly_doublet(Scenario sc, models::Surface surface, bool sas_off, const char* rate) {
  sc.tunnel.turbulence.intensity = 0;  // a clean perturbation: the input alone
  sc.envelope.guard_fraction = 1.0;    // never re-engage early
  CaseSpec c = find_case(sc, "19-01");
  c.surface = surface;
  Tick w = 0;
  EXPECT_TRUE(sc.clock.to_ticks(0.2, w));  // 0.2 s: whole ticks
  c.signal = std::make_shared<controllers::PulseTrain>(controllers::doublet_runs(), 1.0 * M_PI / 180, w, 0.2);
  c.duration_s = 12;
  c.sas_off_s.reset();
  if (sas_off) { c.sas_off_s = 0.0; c.reengage_after_s = 100; }
  Rows rows;
  const RunResult r = simulate(sc, c, sc.imus.at("ideal"), 1, &rows);
  (void)rate;
  EXPECT_TRUE(r.status == RunStatus::ok || (sas_off && r.status == RunStatus::envelope)) << r.message;
  return rows;
}

TEST(Simulation, PerturbationDecaysWithSasOnAndNotWithItOff) {
  const Scenario sc = load_scenario(kDefault);
  // The response just after the input against the response 8-11 s later. With the SAS on every
  // governed mode has damping >= 0.2 at >= 0.5 Hz (docs/defaults.md "SAS design"): in 8 s such a mode decays
  // by at least e^(-0.2·2π·0.5·8) ≈ 0.007, so 10 % is a loose bound. With it off some mode is
  // unstable or has damping < 0.05, so its response after 8 s is still a sizeable fraction.
  {
    const Rows on = fly_doublet(sc, models::kElevator, false, "q_deg_s");
    const Rows off = fly_doublet(sc, models::kElevator, true, "q_deg_s");
    const double on_early = on.rms("q_deg_s", 0.9, 3.0), on_late = on.rms("q_deg_s", 9.0, 12.0);
    const double off_early = off.rms("q_deg_s", 0.9, 3.0), off_late = off.rms("q_deg_s", 9.0, 12.0);
    EXPECT_LT(on_late, 0.1 * on_early) << "SAS on: " << on_early << " -> " << on_late;
    EXPECT_GT(off_late, 0.1 * off_early) << "SAS off: " << off_early << " -> " << off_late;
  }
  {
    // Lateral-directional: with the SAS off the default airframe is stable (docs/defaults.md "SAS design":
    // the unstable governed mode is heave-pitch), so only the SAS-on decay is asserted: governed
    // lateral modes have damping >= 0.28, the yaw response after 8 s is well below 10 %.
    const Rows on = fly_doublet(sc, models::kRudder, false, "r_deg_s");
    const double on_ratio = on.rms("r_deg_s", 9.0, 12.0) / on.rms("r_deg_s", 0.9, 3.0);
    EXPECT_LT(on_ratio, 0.1) << "yaw-rate decay, SAS on";
  }
}

TEST(Simulation, ScheduleSwitchesControlAsConfigured) {
  const Scenario sc = load_scenario(kDefault);
  const CaseSpec& c = find_case(sc, "19-03");
  Rows rows;
  const RunResult r = simulate(sc, c, sc.imus.at("ideal"), 7, &rows);
  ASSERT_EQ(r.status, RunStatus::ok) << r.message;
  const std::size_t t = rows.idx("t_s"), s = rows.idx("sas_on"), u = rows.idx("input_deg");
  for (const auto& row : rows.rows) {
    // Control OFF from sas_off_s (0.8 s) until 1 s after the 3211 ends (0.9 + 7 x 0.3 = 3.0 s),
    // unless the guard brought it back earlier.
    if (row[t] < *c.sas_off_s - 1e-9) { EXPECT_EQ(row[s], 1.0) << row[t]; }
    if (row[t] >= 4.0 + 1e-9) { EXPECT_EQ(row[s], 1.0) << row[t]; }
    if (row[t] < c.input_start_s - 1e-9 || row[t] >= 3.0 - 1e-9) { EXPECT_EQ(row[u], 0.0) << row[t]; }
  }
}

TEST(Simulation, SameSeedSameRows) {
  const Scenario sc = load_scenario(kDefault);
  const CaseSpec& c = find_case(sc, "20-03");
  Rows a, b;
  simulate(sc, c, sc.imus.at("ideal"), 11, &a);
  simulate(sc, c, sc.imus.at("ideal"), 11, &b);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  EXPECT_TRUE(a.rows == b.rows);
}

TEST(Simulation, LogRateAndColumns) {
  const Scenario sc = load_scenario(kDefault);
  const CaseSpec& c = find_case(sc, "20-07");
  Rows rows;
  simulate(sc, c, sc.imus.at("ideal"), 1, &rows);
  // 200 Hz over the case's record (20 s by default), both ends included: 200 · duration + 1 rows.
  EXPECT_EQ(rows.rows.size(), static_cast<std::size_t>(std::llround(sc.run.log_rate_hz * c.duration_s)) + 1);
  const std::size_t t = rows.idx("t_s");
  EXPECT_NEAR(rows.rows[1][t] - rows.rows[0][t], 0.005, 1e-12);
  for (const char* col : {"T_front_N", "T_rear_N", "p_meas_deg_s", "de_cmd_deg", "wind_mps"})
    EXPECT_LT(rows.idx(col), rows.cols.size()) << col;
}

TEST(Simulation, NonFiniteBecomesAStatusNotACrash) {
  Scenario sc = load_scenario(kDefault);
  sc.plant.airframe.inertia_B(1, 1) = std::numeric_limits<double>::quiet_NaN();
  const RunResult r = simulate(sc, find_case(sc, "19-01"), sc.imus.at("ideal"), 1, nullptr);
  EXPECT_NE(r.status, RunStatus::ok);
}

TEST(Simulation, FromTrimWithAnOffsetStartsThereAndWithoutOneAtTheTrim) {
  // initial_state.offset adds to the trim: z 1 cm lower (z down), pitch rate 3 deg/s more.
  Scenario sc = load_scenario(kDefault, {"initial_state.offset.position_m=[0,0,0.01]",
                                         "initial_state.offset.rates_deg_s=[0,3,0]"});
  const Scenario plain = load_scenario(kDefault);
  CaseSpec c = find_case(sc, "21-2");
  c.duration_s = 1;
  Rows a, b;
  ASSERT_EQ(simulate(sc, c, sc.imus.at("ideal"), 1, &a).status, RunStatus::ok);
  CaseSpec cp = find_case(plain, "21-2");
  cp.duration_s = 1;
  ASSERT_EQ(simulate(plain, cp, plain.imus.at("ideal"), 1, &b).status, RunStatus::ok);
  const auto& ra = a.rows.front();
  const auto& rb = b.rows.front();
  EXPECT_NEAR(ra[a.idx("z_m")] - rb[b.idx("z_m")], 0.01, 1e-12);
  EXPECT_NEAR(ra[a.idx("x_m")] - rb[b.idx("x_m")], 0.0, 1e-12);
  EXPECT_NEAR(ra[a.idx("q_deg_s")] - rb[b.idx("q_deg_s")], 3.0, 1e-12);
  EXPECT_NEAR(ra[a.idx("theta_deg")], rb[b.idx("theta_deg")], 1e-12) << "no attitude offset given";
  // Without an offset the first row is the trim itself: at rest.
  EXPECT_EQ(rb[b.idx("q_deg_s")], 0.0);
}

TEST(Simulation, SasDisabledHoldsTheTrimDeflectionsAndIgnoresTheCasesTimes) {
  // 21-2 switches the SAS OFF at 1 s and ON at 12 s; with sas.enabled false it is never ON, and
  // the surfaces stay at the trim's deflections to the 10-bit PWM's half step (20 deg / 512 / 2).
  Scenario sc = load_scenario(kDefault, {"sas.enabled=false"});
  CaseSpec c = find_case(sc, "21-2");
  c.duration_s = 14;
  const TrimResult tr = trim(sc, c.wind_mps);
  Rows h;
  const RunResult r = simulate(sc, c, sc.imus.at("ideal"), 1, &h);
  EXPECT_TRUE(r.status == RunStatus::ok || r.status == RunStatus::envelope) << r.message;
  EXPECT_NE(r.message.find("sas.enabled is false"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("SAS times ignored"), std::string::npos) << r.message;
  EXPECT_FALSE(r.summary.guard_reengaged);
  const double half_lsb_deg = 20.0 / 512 / 2 + 1e-9;
  for (const auto& row : h.rows) {
    EXPECT_EQ(row[h.idx("sas_on")], 0.0);
    for (int i = 0; i < 3; ++i)
      EXPECT_LE(std::fabs(row[h.idx(i == 0 ? "de_deg" : i == 1 ? "da_deg" : "dr_deg")] - tr.surfaces(i) * 180 / M_PI),
                half_lsb_deg);
  }
}

TEST(Simulation, EnvelopeDisabledLetsARunGoOnBeyondItsLimits) {
  // 1.3 m below the centre is past the 1.2 m z limit: the run ends at once with the envelope on,
  // and goes on to its end with it off.
  for (const bool enabled : {true, false}) {
    Scenario sc = load_scenario(kDefault, {"initial_state.offset.position_m=[0,0,1.3]",
                                           std::string("envelope.enabled=") + (enabled ? "true" : "false")});
    CaseSpec c = find_case(sc, "21-2");
    c.duration_s = 0.5;
    const RunResult r = simulate(sc, c, sc.imus.at("ideal"), 1, nullptr);
    EXPECT_EQ(r.status, enabled ? RunStatus::envelope : RunStatus::ok) << r.message;
  }
}

}  // namespace
}  // namespace wtsim::sim
