// The recorder table: names carry their unit's suffix, the two sinks see the same rows (one in
// the file's units, one in SI), and the schedule's tick arithmetic.
#include "sim/recorder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/common/units.hpp"
#include "sim/config/load.hpp"
#include "sim/schedule.hpp"
#include "sim/simulation.hpp"

namespace wtsim::sim {
namespace {

const std::string kDefault = WTSIM_SOURCE_DIR "/config/table4.yaml";

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// DESIGN.md "Frames, units": a CSV column's name ends in its unit (q_deg_s, ax_g, x_m).
TEST(Recorder, EveryNameEndsInItsUnit) {
  const RecordLayout layout(std::vector<std::string>{"front", "rear"});
  for (const Column& c : layout.columns()) {
    SCOPED_TRACE(c.name);
    switch (c.unit) {
      case Unit::s: EXPECT_TRUE(ends_with(c.name, "_s")); break;
      case Unit::m: EXPECT_TRUE(ends_with(c.name, "_m")); break;
      case Unit::m_s: EXPECT_TRUE(ends_with(c.name, "_mps")); break;
      case Unit::deg: EXPECT_TRUE(ends_with(c.name, "_deg")); break;
      case Unit::deg_s: EXPECT_TRUE(ends_with(c.name, "_deg_s")); break;
      case Unit::g: EXPECT_TRUE(ends_with(c.name, "_g")); break;
      case Unit::N: EXPECT_TRUE(ends_with(c.name, "_N")); break;
      case Unit::Nm: EXPECT_TRUE(ends_with(c.name, "_Nm")); break;
      case Unit::flag: break;
    }
  }
  // One tension column per cable, named after it, between az_g and slack.
  EXPECT_EQ(layout.columns()[layout.index(Col::tension, 1)].name, "T_rear_N");
  EXPECT_EQ(layout.index(Col::tension, 0), layout.index(Col::az) + 1);
  // The verifier's columns follow slack, the cable moment last.
  EXPECT_EQ(layout.index(Col::vx), layout.index(Col::slack) + 1);
  EXPECT_EQ(layout.columns()[layout.index(Col::vx)].name, "vx_mps");
  EXPECT_EQ(layout.columns()[layout.index(Col::L_aero)].name, "L_aero_Nm");
  EXPECT_EQ(layout.columns()[layout.index(Col::wg)].name, "wg_mps");
  EXPECT_EQ(layout.index(Col::N_cable), layout.size() - 1);
}

// 1 rad = 180/π deg and 1 g = 9.80665 m/s² by definition; to_si undoes to_user to rounding.
TEST(Recorder, UnitsConvertBothWays) {
  EXPECT_DOUBLE_EQ(to_user(Unit::deg, M_PI), 180.0);
  EXPECT_DOUBLE_EQ(to_user(Unit::g, units::kStandardGravity), 1.0);
  EXPECT_DOUBLE_EQ(to_user(Unit::N, 5.0), 5.0);
  for (Unit u : {Unit::deg, Unit::deg_s, Unit::g, Unit::m})
    EXPECT_NEAR(to_si(u, to_user(u, 0.3)), 0.3, 1e-15);
}

struct UserRows final : RowSink {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  void begin(const std::vector<std::string>& c) override { names = c; }
  void row(const double* v, std::size_t n) override { rows.emplace_back(v, v + n); }
};
struct SiRows final : SiRowSink {
  std::size_t q = 0;
  std::vector<std::vector<double>> rows;
  std::vector<std::size_t> begin(const RecordLayout& l) override {
    q = l.index(Col::q);
    return {q};
  }
  void row(const double* v, std::size_t n) override { rows.emplace_back(v, v + n); }
};

// The SI sink's q is the file's q_deg_s times π/180, row for row.
TEST(Recorder, BothSinksSeeTheSameRows) {
  const Scenario sc = load_scenario(kDefault);
  UserRows user;
  SiRows si;
  const RunResult r = simulate(sc, sc.cases.front(), sc.imus.at("ideal"), 1, &user, &si);
  ASSERT_EQ(r.status, RunStatus::ok) << r.message;
  EXPECT_EQ(user.names, time_history_columns(sc));
  ASSERT_EQ(user.rows.size(), si.rows.size());
  const std::size_t q = si.q;
  for (std::size_t i = 0; i < user.rows.size(); ++i)
    EXPECT_EQ(si.rows[i][q], user.rows[i][q] * units::kRadPerDeg) << i;
}

// Without a user sink only the columns the SI sink reads are evaluated: those are the same bits
// as in a run that records everything, and a column it does not read stays 0.
TEST(Recorder, SiOnlyRunEvaluatesWhatItReads) {
  const Scenario sc = load_scenario(kDefault);
  UserRows user;
  SiRows both, alone;
  ASSERT_EQ(simulate(sc, sc.cases.front(), sc.imus.at("ideal"), 1, &user, &both).status, RunStatus::ok);
  ASSERT_EQ(simulate(sc, sc.cases.front(), sc.imus.at("ideal"), 1, nullptr, &alone).status, RunStatus::ok);
  ASSERT_EQ(both.rows.size(), alone.rows.size());
  const std::size_t theta = RecordLayout(sc.plant).index(Col::theta);
  for (std::size_t i = 0; i < both.rows.size(); ++i) {
    EXPECT_EQ(alone.rows[i][both.q], both.rows[i][both.q]) << i;
    EXPECT_EQ(alone.rows[i][theta], 0.0) << i;
  }
  EXPECT_NE(both.rows.back()[theta], 0.0);  // the trimmed θ is not 0, so the check above can fail
}

/// The rows of one run of case `id` with the ideal IMU, turbulence off, and the column lookup.
struct History {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  Scenario sc;
  std::size_t at(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::logic_error("no column " + name);
    return static_cast<std::size_t>(it - names.begin());
  }
};
History fly(const std::string& id) {
  History h{{}, {}, load_scenario(kDefault, {"tunnel.turbulence.intensity_pct=0"})};
  const auto cs = std::find_if(h.sc.cases.begin(), h.sc.cases.end(), [&](const CaseSpec& c) { return c.id == id; });
  if (cs == h.sc.cases.end()) throw std::logic_error("no case " + id);
  UserRows user;
  const RunResult r = simulate(h.sc, *cs, h.sc.imus.at("ideal"), 1, &user, nullptr);
  if (r.status != RunStatus::ok) throw std::runtime_error(r.message);
  h.names = user.names;
  h.rows = std::move(user.rows);
  return h;
}

// At a trim point (the first row of a run: the SAS-engaged trim, no turbulence; later rows move
// off it, since the PWM command is quantised) the body is at rest, so Newton and Euler about the
// CM say F_aero_B + F_cable_B + m R_BT g_T = 0 and M_aero_B + M_cable_B = 0 (gravity acts at the
// CM). The gravity term is built here from the recorded Euler angles, not taken from the plant.
// Tolerance: 1e-6 of the weight (N, and N m for the moments): the trim solver's residual and the
// record's 9 significant digits are far below it; a wrong sign, frame or missing term is a good
// fraction of the weight. Two winds, so two trim points.
TEST(Recorder, LoadsBalanceAtTrim) {
  for (const char* id : {"21-1", "21-3"}) {
    SCOPED_TRACE(id);
    const History h = fly(id);
    const double m = h.sc.plant.airframe.mass_kg, W = m * h.sc.plant.gravity_T.norm();
    const double deg = units::kRadPerDeg;
    const std::vector<double>& r = h.rows.front();
    ASSERT_EQ(r[h.at("t_s")], 0.0);
    const Eigen::Matrix3d R_TB = (Eigen::AngleAxisd(r[h.at("psi_deg")] * deg, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(r[h.at("theta_deg")] * deg, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(r[h.at("phi_deg")] * deg, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    const Eigen::Vector3d G_B = R_TB.transpose() * (m * h.sc.plant.gravity_T);
    const char* axis[3] = {"x", "y", "z"};
    const char* moment[3] = {"L", "M", "N"};
    for (int k = 0; k < 3; ++k) {
      const double F = r[h.at(std::string("F") + axis[k] + "_aero_N")] + r[h.at(std::string("F") + axis[k] + "_cable_N")] + G_B(k);
      const double M = r[h.at(std::string(moment[k]) + "_aero_Nm")] + r[h.at(std::string(moment[k]) + "_cable_Nm")];
      EXPECT_NEAR(F, 0.0, 1e-6 * W) << axis[k];
      EXPECT_NEAR(M, 0.0, 1e-6 * W) << moment[k];
    }
    for (const char* v : {"vx_mps", "vy_mps", "vz_mps", "ug_mps", "vg_mps", "wg_mps"}) EXPECT_EQ(r[h.at(v)], 0.0) << v;
    // Not trivially balanced: the air and the cables each carry a good part of the weight.
    const Eigen::Vector3d F_aero(r[h.at("Fx_aero_N")], r[h.at("Fy_aero_N")], r[h.at("Fz_aero_N")]);
    const Eigen::Vector3d F_cable(r[h.at("Fx_cable_N")], r[h.at("Fy_cable_N")], r[h.at("Fz_cable_N")]);
    EXPECT_GT(F_aero.norm(), 0.05 * W);
    EXPECT_GT(F_cable.norm(), 0.05 * W);
  }
}

// The velocity columns are the derivative of the position columns: over one log step h the
// trapezoid rule gives x(t+h) − x(t) = h (v(t) + v(t+h))/2 with an error of at most
// h³/12 max|x'''|. The bound on x''' is read from the record's own second differences of v, with a
// factor 2 for the sampling, plus the 9-digit rounding of x (1e-9 relative, at most 1 m).
TEST(Recorder, VelocityIsTheRateOfThePosition) {
  const History h = fly("19-03");
  double vmax = 0;
  for (const char* ax : {"x", "y", "z"}) {
    SCOPED_TRACE(ax);
    const std::size_t ix = h.at(std::string(ax) + "_m"), iv = h.at(std::string("v") + ax + "_mps"), it = h.at("t_s");
    double jerk = 0;
    for (std::size_t i = 1; i + 1 < h.rows.size(); ++i) {
      const double dt = h.rows[i + 1][it] - h.rows[i][it];
      if (std::fabs(dt - (h.rows[i][it] - h.rows[i - 1][it])) > 1e-9) continue;  // the end row may be closer
      jerk = std::max(jerk, std::fabs(h.rows[i + 1][iv] - 2 * h.rows[i][iv] + h.rows[i - 1][iv]) / (dt * dt));
    }
    for (std::size_t i = 0; i + 1 < h.rows.size(); ++i) {
      const double dt = h.rows[i + 1][it] - h.rows[i][it];
      const double dx = h.rows[i + 1][ix] - h.rows[i][ix];
      const double trap = dt * 0.5 * (h.rows[i][iv] + h.rows[i + 1][iv]);
      ASSERT_NEAR(dx, trap, 2 * dt * dt * dt / 12 * jerk + 2e-9) << "t_s = " << h.rows[i][it];
      vmax = std::max(vmax, std::fabs(h.rows[i][iv]));
    }
  }
  EXPECT_GT(vmax, 1e-3);  // the 3211 moves the model: the check above compares something
}

// A recorded command (tests/fixtures/bad_input/cmd_root.yaml flies cmd_ok.csv, named relative to
// the root file: t_s,de_deg / 0,0 / 1.0,1.5 / 1.4,-1.0 / 1.8,0; input from 0.9 s) replayed on the
// run's clock: input_deg at a log row is the file's value there. hold: the row at or before t;
// linear, by hand: 0.95 s is 0.95 of the way from (0, 0) to (1.0, 1.5): 1.425; 1.2 s is half way
// from (1.0, 1.5) to (1.4, −1.0): 0.25; 1.7 s is 3/4 from (1.4, −1.0) to (1.8, 0): −0.25.
TEST(Recorder, InputDegIsTheRecordedCommand) {
  const std::string root = WTSIM_SOURCE_DIR "/tests/fixtures/bad_input/cmd_root.yaml";
  struct Expect { double t_s, hold_deg, linear_deg; };
  const Expect at[] = {{0.5, 0, 0}, {0.95, 0, 1.425}, {1.2, 1.5, 0.25}, {1.6, -1.0, -0.5}, {1.7, -1.0, -0.25},
                       {1.9, 0, 0}, {2.5, 0, 0}};
  for (const char* how : {"hold", "linear"}) {
    SCOPED_TRACE(how);
    const Scenario sc = load_scenario(root, {std::string("cases[0].interpolation=") + how});
    ASSERT_EQ(sc.cases.size(), 1u);
    EXPECT_EQ(sc.cases[0].surface, models::kElevator);
    UserRows user;
    const RunResult r = simulate(sc, sc.cases[0], sc.imus.at("ideal"), 1, &user, nullptr);
    ASSERT_EQ(r.status, RunStatus::ok) << r.message;
    const auto col = [&](const std::string& n) {
      return static_cast<std::size_t>(std::find(user.names.begin(), user.names.end(), n) - user.names.begin());
    };
    const std::size_t it = col("t_s"), in = col("input_deg"), sas = col("sas_on");
    for (const Expect& e : at) {
      const auto row = std::find_if(user.rows.begin(), user.rows.end(),
                                    [&](const std::vector<double>& v) { return std::fabs(v[it] - e.t_s) < 1e-9; });
      ASSERT_NE(row, user.rows.end()) << e.t_s;
      EXPECT_NEAR((*row)[in], std::string(how) == "hold" ? e.hold_deg : e.linear_deg, 1e-9) << "t_s = " << e.t_s;
    }
    // Control OFF from 0.8 s, ON again 1 s after the last row (1.8 s + 1.0 s).
    for (const auto& v : user.rows) {
      const bool off = v[it] >= 0.8 - 1e-9 && v[it] < 2.8 - 1e-9;
      EXPECT_EQ(v[sas], off ? 0.0 : 1.0) << "t_s = " << v[it];
    }
  }
}

// A ramp from 40 to 30 m/s over 2 s from t = 1 s on a 1 ms clock: 35 m/s at t = 2 s.
TEST(Schedule, WindRampAndSwitchesInTicks) {
  TickClock clk;
  clk.tick_s = 1e-3;
  CaseSpec cs;
  cs.input = "alpha_sweep";
  cs.wind_mps = 40;
  cs.wind_end_mps = 30;
  cs.ramp_start_s = 1;
  cs.ramp_duration_s = 2;
  cs.duration_s = 5;
  const Schedule s = make_schedule(clk, cs, EnvelopeParams{});
  EXPECT_EQ(s.ramp_begin, 1000);
  EXPECT_EQ(s.ramp_end, 3000);
  EXPECT_DOUBLE_EQ(s.wind_at(0), 40);
  EXPECT_DOUBLE_EQ(s.wind_at(2000), 35);
  EXPECT_DOUBLE_EQ(s.wind_at(4000), 30);
  EXPECT_DOUBLE_EQ(s.wind_rate_from(1000), -5);
  EXPECT_DOUBLE_EQ(s.wind_rate_from(3000), 0);
  EXPECT_EQ(s.next_switch(0), 1000);
  EXPECT_EQ(s.next_switch(1000), 3000);
  EXPECT_EQ(s.next_switch(3000), 5000);
  EXPECT_FALSE(s.signal.has_value());
}

// Default limits 1 m and 0.5 rad, guard at 0.6 of them: 0.7 m trips the guard, 1.1 m ends the run.
TEST(Schedule, EnvelopeGuardBeforeTheLimit) {
  TickClock clk;
  CaseSpec cs;
  const Schedule s = make_schedule(clk, cs, EnvelopeParams{});
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  EXPECT_FALSE(s.guard_trips(zero, zero));
  EXPECT_TRUE(s.guard_trips(Eigen::Vector3d(0, 0.7, 0), zero));
  EXPECT_TRUE(s.breach(Eigen::Vector3d(0, 0.7, 0), zero, 1).empty());
  EXPECT_EQ(s.breach(Eigen::Vector3d(0, 1.1, 0), zero, 1).rfind("|y| = 1.100000 m beyond 1.000000 m", 0), 0u);
  SasEngagement e;
  Schedule off = s;
  off.sas_off = 10;
  switch_sas(off, 10, 0.01, zero, zero, true, e);
  EXPECT_FALSE(e.engaged);
  // Between the computer's samples the guard is not looked at, however far out the model is.
  switch_sas(off, 11, 0.011, Eigen::Vector3d(0.7, 0, 0), zero, false, e);
  EXPECT_FALSE(e.engaged);
  switch_sas(off, 11, 0.011, Eigen::Vector3d(0.7, 0, 0), zero, true, e);
  EXPECT_TRUE(e.engaged);
  EXPECT_TRUE(e.guard_reengaged);
  EXPECT_DOUBLE_EQ(e.reengage_s, 0.011);
}

}  // namespace
}  // namespace wtsim::sim
