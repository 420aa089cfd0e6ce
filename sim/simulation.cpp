#include "sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "sim/io/csv.hpp"
#include "sim/interrupt.hpp"
#include "sim/run_model.hpp"
#include "sim/sundials.hpp"

namespace wtsim::sim {

namespace sx = models::sx;

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::ok: return "ok";
    case RunStatus::envelope: return "envelope";
    case RunStatus::solver_failure: return "solver_failure";
    case RunStatus::nonfinite: return "nonfinite";
    case RunStatus::timeout: return "timeout";
    case RunStatus::error: return "error";
  }
  return "?";
}

std::vector<std::string> time_history_columns(const Scenario& sc) { return RecordLayout(sc.plant).names(); }

namespace {

const char* const kStateNames[sx::kSize] = {"x_T", "y_T", "z_T", "vx_T", "vy_T", "vz_T",
                                            "q_w", "q_x", "q_y", "q_z", "p", "q", "r",
                                            "delta_e", "delta_a", "delta_r"};

using Clock = std::chrono::steady_clock;

/// The wall-clock limit of a run was reached (run.timeout_s).
struct Timeout : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The plant as the integrator sees it: the model's right-hand side, the inputs held since the
/// last event, and a record of the first failure so the run can say which state and when.
/// Nothing may throw from here into SUNDIALS' C code: every failure becomes a negative
/// (unrecoverable) return.
class PlantSystem final : public OdeSystem {
 public:
  PlantSystem(const PlantRhs& f, const models::PlantInputs& u, std::optional<Clock::time_point> deadline)
      : f_(f), u_(u), deadline_(deadline) {}
  int nonfinite_index = -1;
  double nonfinite_t = 0;
  bool timed_out = false;
  bool stop_signal = false;  ///< SIGINT/SIGTERM arrived (sim/interrupt.hpp)
  std::string error;  ///< an exception caught inside the right-hand side

  int rhs(double t, const double* y, double* ydot) noexcept override {
    // The wall clock and the stop flag are read every 64th call: cheap next to the plant, and a
    // stalled step sequence still stops within microseconds of the limit or the signal.
    if ((++calls_ & 63) == 0) {
      if (interrupted()) { stop_signal = true; return -1; }
      if (deadline_ && Clock::now() > *deadline_) { timed_out = true; return -1; }
    }
    for (int i = 0; i < sx::kSize; ++i)
      if (!std::isfinite(y[i])) return flag_nonfinite(i, t);
    try {
      if (f_.derivatives(t, y, u_, ydot) != 0) return -1;
    } catch (const std::exception& e) {
      if (error.empty()) error = std::string("right-hand side threw: ") + e.what();
      return -1;
    }
    for (int i = 0; i < sx::kSize; ++i)
      if (!std::isfinite(ydot[i])) return flag_nonfinite(i, t);
    return 0;
  }

 private:
  int flag_nonfinite(int i, double t) {
    if (nonfinite_index < 0) { nonfinite_index = i; nonfinite_t = t; }
    return -1;  // unrecoverable: NaN must not stall the integrator into TOO_MUCH_WORK
  }
  const PlantRhs& f_;
  const models::PlantInputs& u_;
  std::optional<Clock::time_point> deadline_;
  unsigned calls_ = 0;
};

/// What the run sees of the plant at one event: truth for the sensors, outputs for the record,
/// the CM position and the attitude's deviation from trim for the envelope.
struct Observation {
  models::PlantOutputs po;
  models::SensorTruth truth;
  Eigen::Vector3d att;
  int nonfinite = -1;  ///< the first non-finite state or derivative (−1: none)
};

/// Fills `ob` at state x and time t with the inputs held since the last stop (`ob` is kept across
/// events so its cable list is not reallocated at each one).
void observe(const RunModel& m, const models::PlantState& x, const models::PlantInputs& u, double t,
             Observation& ob) {
  double xdot[sx::kSize];
  models::plant_derivatives(m.plant(), t, x.data(), u, xdot, &ob.po);
  ob.truth.t_s = t;
  ob.truth.w_B = x.segment<3>(sx::w);
  ob.truth.w_dot_B = ob.po.w_dot_B;
  ob.truth.f_cm_B = ob.po.specific_force_B;
  ob.truth.R_TB = ob.po.R_TB;
  ob.truth.euler = models::euler_321(ob.po.R_TB);
  ob.truth.p_T = x.segment<3>(sx::p);
  ob.att = ob.truth.euler - m.trim.euler;
  ob.nonfinite = -1;
  for (int i = 0; i < sx::kSize && ob.nonfinite < 0; ++i)
    if (!std::isfinite(x(i)) || !std::isfinite(xdot[i])) ob.nonfinite = i;
}

/// The sensors' samples between two stops, read from each integration step's dense output (the
/// plant's inputs do not change between stops, so nothing a sensor does there can reach the
/// plant before the next control sample). Samples at the stop itself are taken at the stop.
class SensorSampler final : public StepObserver {
 public:
  SensorSampler(const RunModel& m, RunState& s) : m_(m), s_(s) {}
  Tick stop = 0;        ///< [tick] the stop the integrator is heading for
  long samples = 0;

  void step_done(double, double t1, const Integrator& integ) override {
    while (s_.sensor_next < stop && m_.clock().seconds(s_.sensor_next) <= t1) {
      const Tick j = s_.sensor_next;
      const double t = m_.clock().seconds(j);
      integ.dense(t, x_.data());
      Eigen::Map<Eigen::Vector4d>(x_.data() + sx::q).normalize();
      // The plant's forces only for a chain that reads them (accelerometers): the others need the
      // state's rates, attitude and position, not a right-hand-side evaluation; the attitude only
      // for the vertical gyro's and heading's samples (the Euler angles cost as much as the rest).
      const models::SensorSuite::TruthNeeds need = s_.sensors.needs_at(j);
      if (need.forces) observe(m_, x_, s_.inputs, t, ob_);
      else observe_state(x_, t, need.attitude);
      // A non-finite state is the next stop's to report; the sensors skip it.
      if (ob_.nonfinite < 0) { s_.sensors.sample(j, ob_.truth); ++samples; }
      s_.sensor_next = s_.sensors.next_event(j);
    }
  }

 private:
  void observe_state(const models::PlantState& x, double t, bool attitude) {
    ob_.truth.t_s = t;
    ob_.truth.w_B = x.segment<3>(sx::w);
    if (attitude) {
      ob_.truth.R_TB = models::rotation_TB(x.data() + sx::q);
      ob_.truth.euler = models::euler_321(ob_.truth.R_TB);
    }
    ob_.truth.p_T = x.segment<3>(sx::p);
    ob_.nonfinite = -1;
    for (int i = 0; i < sx::kSize && ob_.nonfinite < 0; ++i)
      if (!std::isfinite(x(i))) ob_.nonfinite = i;
  }
  const RunModel& m_;
  RunState& s_;
  models::PlantState x_;
  Observation ob_;
};

/// The schedule at this event: SAS switches, the wind ramp's and the gust's knots (which
/// re-anchor the linear input ramps here). Returns whether the plant's inputs changed.
bool follow_schedule(const RunModel& m, RunState& s, const Observation& ob, double t, RunSummary& sum) {
  const Schedule& sch = m.schedule;
  switch_sas(sch, s.k, t, ob.truth.p_T, ob.att, s.control.due(s.k), s.sas);
  sum.guard_reengaged = s.sas.guard_reengaged;
  sum.reengage_s = s.sas.reengage_s;
  const bool ramp = sch.ramp_switch(s.k), gust = s.gust.due(s.k);
  if (!ramp && !gust) return false;
  if (gust) s.turbulence.step(sch.wind_at(s.k), s.inputs.gust_T, s.inputs.gust_rate_T);
  else s.inputs.gust_T += s.inputs.gust_rate_T * (t - s.inputs.t0);
  if (ramp) s.inputs.wind_rate_mps2 = sch.wind_rate_from(s.k);
  s.inputs.wind_mps = sch.wind_at(s.k);
  s.inputs.t0 = t;
  return true;
}

/// The control computer's sample (when due) into its delay line, the D/A output it holds now,
/// the test input on its surface and the PWM resolution. Returns whether the servo commands changed.
bool command_surfaces(const RunModel& m, RunState& s, double t) {
  if (s.control.due(s.k)) {
    const Eigen::Vector3d cmd = m.law->sample(t, s.sas.engaged, s.sensors.read(), m.schedule.wind_at(s.k), s.law);
    if (m.output_delay == 0) s.computer_out = cmd;
    else s.pending.emplace_back(s.k + m.output_delay, cmd);
  }
  while (!s.pending.empty() && s.pending.front().first <= s.k) {
    s.computer_out = s.pending.front().second;
    s.pending.pop_front();
  }
  s.input_rad = m.schedule.input_at(s.k);
  Eigen::Vector3d out = s.computer_out;
  if (m.schedule.surface >= 0) out += m.schedule.increments_at(s.k);  // a recorded command may drive all three
  if (m.pwm)
    for (int i = 0; i < 3; ++i) out(i) = models::sensors::quantize((*m.pwm)[i], out(i));
  if (out == s.applied_out) return false;
  s.applied_out = out;
  s.inputs.surface_cmd = out;
  return true;
}

/// The log row (at the log rate and at the end) and the summary's running maxima.
void record(const RunModel& m, const RunState& s, const Observation& ob, double t, Recorder& rec,
            std::size_t slack_col, RunSummary& S) {
  if (s.log.due(s.k) || s.k == m.schedule.end) {
    const Instant at{t, s.x, ob.po, ob.truth, s.sensors.read(), s.applied_out, s.input_rad, s.sas.engaged,
                     m.schedule.wind_at(s.k)};
    if (rec.record(at)[slack_col] != 0) ++S.slack_samples;
  }
  S.peak_p = std::max(S.peak_p, std::fabs(s.x(sx::w)));
  S.peak_q = std::max(S.peak_q, std::fabs(s.x(sx::w + 1)));
  S.peak_r = std::max(S.peak_r, std::fabs(s.x(sx::w + 2)));
  S.max_offset_m = std::max(S.max_offset_m, (ob.truth.p_T - m.trim.x.segment<3>(sx::p)).norm());
  S.max_attitude = std::max(S.max_attitude, ob.att.cwiseAbs().maxCoeff());
}

/// Advances every periodic source past tick k and returns the next stop: where the plant's inputs
/// may change (a switch, a control sample, a pending output, a gust knot) or a log row is due.
/// The sensors' samples are not stops (SensorSampler).
Tick next_stop(const RunModel& m, RunState& s) {
  s.control.advance(s.k); s.log.advance(s.k); s.gust.advance(s.k);
  s.sensor_next = s.sensors.next_event(s.k);
  Tick next = m.schedule.next_switch(s.k);
  for (const Periodic* p : {&s.control, &s.log, &s.gust})
    if (p->period > 0) next = std::min(next, p->next);
  if (!s.pending.empty()) next = std::min(next, s.pending.front().first);
  return next;
}

/// A run that ended early with a status.
RunResult stopped(RunResult res, RunStatus status, std::string message, double t_s) {
  res.status = status;
  res.message = std::move(message);
  res.sim_s = t_s;
  return res;
}

/// The status of a failed integration step, when the plant recorded why; nullopt otherwise.
std::optional<RunResult> rhs_failure(const RunResult& res, const PlantSystem& sys, const Integrator& integ,
                                     double t) {
  std::optional<RunResult> out;
  if (!sys.error.empty()) out = stopped(res, RunStatus::error, sys.error, t);
  else if (sys.nonfinite_index >= 0)
    out = stopped(res, RunStatus::nonfinite,
                  std::string("state derivative or state ") + kStateNames[sys.nonfinite_index] +
                      " non-finite at t=" + std::to_string(sys.nonfinite_t) + " s",
                  sys.nonfinite_t);
  if (out) out->rhs_evals = integ.rhs_evals();
  return out;
}

}  // namespace

double wall_clock_limit_s(const RunDefaults& run, const CaseSpec& cs) {
  if (run.timeout_s) return *run.timeout_s;
  return std::max(kMinWallClockLimit_s, kWallClockPerSimSecond * cs.duration_s);
}

namespace {

RunResult simulate_run(const Scenario& sc, const CaseSpec& cs, const models::SuiteParams& imu,
                       std::uint64_t seed, RowSink* sink, SiRowSink* si_sink) {
  RunResult res;
  double t = 0;
  // Always finite: the configured limit or the default for this case's length.
  const double limit_s = wall_clock_limit_s(sc.run, cs);
  // (capped at 1e9 s, about 30 years, so that the clock's 64-bit nanoseconds cannot overflow)
  const std::optional<Clock::time_point> deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::min(limit_s, 1e9)));
  auto timeout = [&] {
    return Timeout("wall-clock limit " + std::string(sc.run.timeout_s ? "run.timeout_s" : "(default)") + " = " +
                   io::format_number(limit_s, 9) + " s reached at t=" + std::to_string(t) + " s");
  };
  try {
    // Trim (SAS on), schedule, law, recorder layout: once. Then the hybrid loop on the tick clock.
    const RunModel m(sc, cs, imu, seed);
    RunState s(m);
    PlantSystem sys(*m.rhs, s.inputs, deadline);
    std::unique_ptr<Integrator> integ = make_integrator(m.scenario().integrator, sys, sx::kSize, 0.0, s.x.data());
    const std::size_t slack_col = m.layout.index(Col::slack);
    Recorder rec(m.layout, sink, si_sink, {slack_col});
    rec.begin();
    Observation ob;
    SensorSampler sampler(m, s);
    res.clock_phases_s = s.sensors.clock_phases_s();
    for (;;) {
      t = m.clock().seconds(s.k);
      // 1. Truth at this instant (the state is continuous; inputs are those held until now).
      observe(m, s.x, s.inputs, t, ob);
      if (ob.nonfinite >= 0)
        return stopped(res, RunStatus::nonfinite,
                       std::string("state ") + kStateNames[ob.nonfinite] + " non-finite at t=" + std::to_string(t) + " s", t);
      if (!s.sensors_settled) { s.sensors.initialise(ob.truth); s.sensors_settled = true; }
      // 2. Envelope: hard limits end the run.
      if (m.schedule.beyond(ob.truth.p_T, ob.att, 1.0))
        return stopped(res, RunStatus::envelope, m.schedule.breach(ob.truth.p_T, ob.att, t), t);
      // 3. Schedule: SAS off/on and the guard, wind ramp, gusts.
      bool changed = follow_schedule(m, s, ob, t, res.summary);
      // 4. Sensors sample truth; 5. the control computer and the test input drive the servos.
      s.sensors.update(s.k, ob.truth);
      // The wall clock every 64th tick (a clock read a tick cost 1 % of a run); the right-hand side
      // reads it too, so a run still ends within a few milliseconds of its limit.
      if (deadline && (s.k & 63) == 0 && Clock::now() > *deadline) throw timeout();
      if (interrupted()) throw_if_interrupted("the run stopped at t=" + std::to_string(t) + " s");  // text only then
      changed = command_surfaces(m, s, t) || changed;
      // 6. Log row and summary.
      record(m, s, ob, t, rec, slack_col, res.summary);
      const Tick next = next_stop(m, s);
      if (s.k >= m.schedule.end) break;
      // 7. Integrate to the next event; restart the integrator only after a discontinuity.
      if (changed) {
        Eigen::Map<Eigen::Vector4d>(s.x.data() + sx::q).normalize();
        integ->reset(t, s.x.data());
        ++res.resets;
      }
      try {
        sampler.stop = next;
        integ->advance(m.clock().seconds(next), s.x.data(), &sampler);
      } catch (const SolverError&) {
        if (sys.stop_signal) throw_if_interrupted("the run stopped at t=" + std::to_string(t) + " s");
        if (sys.timed_out) throw timeout();
        if (auto r = rhs_failure(res, sys, *integ, t)) return *r;
        throw;
      }
      s.k = next;
    }
    res.sim_s = m.clock().seconds(m.schedule.end);
    res.rhs_evals = integ->rhs_evals();
    res.sensor_samples = sampler.samples;
  } catch (const Interrupted&) {
    throw;  // not a status of this run: the batch stops (sim/interrupt.hpp)
  } catch (const Timeout& e) {
    return stopped(res, RunStatus::timeout, e.what(), t);
  } catch (const SolverError& e) {
    return stopped(res, RunStatus::solver_failure,
                   std::string(e.what()) + " (flag " + e.flag + ", t=" + std::to_string(e.t_s) +
                       " s, h=" + std::to_string(e.h_s) + " s)", t);
  } catch (const std::exception& e) {
    return stopped(res, RunStatus::error, e.what(), t);
  }
  return res;
}

}  // namespace

RunResult simulate(const Scenario& sc, const CaseSpec& cs, const models::SuiteParams& imu,
                   std::uint64_t seed, RowSink* sink, SiRowSink* si_sink) {
  RunResult res = simulate_run(sc, cs, imu, seed, sink, si_sink);
  if (!sc.sas_enabled) {
    // Say so in every run's message: the case's SAS times did not happen.
    const std::string note = std::string("sas.enabled is false: the SAS never engaged, the surfaces were held at their "
                                         "initial deflections") + (cs.signal ? " (plus the case's test input)" : "") +
                             " for the whole run, the case's SAS times ignored";
    res.message = res.message.empty() ? note : res.message + " (" + note + ")";
  }
  return res;
}

}  // namespace wtsim::sim
