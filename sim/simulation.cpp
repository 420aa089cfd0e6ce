#include "sim/simulation.hpp"
#include "models/common/units.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <chrono>
#include <optional>
#include <thread>
#include <deque>
#include <limits>

#include "models/common/random.hpp"
#include "sim/sundials.hpp"

namespace wtsim::sim {

namespace sx = models::sx;
using models::PlantState;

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

namespace {
const char* const kStateNames[sx::kSize] = {"x_T", "y_T", "z_T", "vx_T", "vy_T", "vz_T",
                                            "q_w", "q_x", "q_y", "q_z", "p", "q", "r",
                                            "delta_e", "delta_a", "delta_r"};

/// The plant as the integrator sees it: parameters, the inputs held since the last event, and a
/// record of the first failure so the run can say which state and when. Nothing may throw from
/// here into SUNDIALS' C code: every failure becomes a negative (unrecoverable) return.
class PlantSystem final : public OdeSystem {
 public:
  using Clock = std::chrono::steady_clock;
  PlantSystem(const models::PlantParams& p, const std::vector<const FaultParams*>& faults,
              std::optional<Clock::time_point> deadline)
      : P_(p), deadline_(deadline) {
    for (const FaultParams* f : faults)
      if (f->kind == FaultKind::rhs_nan || f->kind == FaultKind::rhs_error || f->kind == FaultKind::slow_rhs)
        faults_.push_back(f);
  }
  models::PlantInputs inputs;
  int nonfinite_index = -1;
  double nonfinite_t = 0;
  bool timed_out = false;
  std::string error;  ///< an exception caught inside the right-hand side, or an injected error

  int rhs(double t, const double* y, double* ydot) noexcept override {
    // The wall clock is read every 64th call: cheap next to the plant, and a stalled step
    // sequence still stops within microseconds of the limit.
    if (deadline_ && (++calls_ & 63) == 0 && Clock::now() > *deadline_) { timed_out = true; return -1; }
    for (int i = 0; i < sx::kSize; ++i)
      if (!std::isfinite(y[i])) return flag_nonfinite(i, t);
    try {
      models::plant_derivatives(P_, t, y, inputs, ydot);
    } catch (const std::exception& e) {
      if (error.empty()) error = std::string("right-hand side threw: ") + e.what();
      return -1;
    }
    for (const FaultParams* f : faults_) {
      if (f->kind == FaultKind::slow_rhs) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (t < f->at_s) continue;
      if (f->kind == FaultKind::rhs_nan) ydot[f->state] = std::numeric_limits<double>::quiet_NaN();
      if (f->kind == FaultKind::rhs_error) return -1;  // the solver names it: ARK_UNREC_RHSFUNC_ERR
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
  const models::PlantParams& P_;
  std::vector<const FaultParams*> faults_;
  std::optional<Clock::time_point> deadline_;
  unsigned calls_ = 0;
};

/// The wall-clock limit of a run was reached (run.timeout_s).
struct Timeout : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A periodic event source on the tick clock.
struct Periodic {
  Tick period;
  Tick next;
  bool due(Tick k) const { return period > 0 && k == next; }
  void advance(Tick k) { if (period > 0 && k == next) next += period; }
};

Tick to_ticks_or_throw(const TickClock& c, double s, const char* what) {
  Tick t;
  if (!c.to_ticks(s, t))
    throw std::invalid_argument(std::string(what) + " (" + std::to_string(s) +
                                " s) is not a whole number of ticks");
  return t;
}

int surface_index(SurfaceSel s) {
  switch (s) {
    case SurfaceSel::elevator: return models::kElevator;
    case SurfaceSel::aileron: return models::kAileron;
    case SurfaceSel::rudder: return models::kRudder;
    case SurfaceSel::none: return -1;
  }
  return -1;
}

/// Turbulence: each component a first-order Gauss-Markov process, σ = intensity·V, τ = L/V,
/// sampled every update_s by its exact discretisation g' = φ g + σ √(1−φ²) n, φ = e^(−Δt/τ),
/// and interpolated linearly between samples so the air velocity stays continuous.
class Turbulence {
 public:
  Turbulence(const TurbulenceParams& p, std::uint64_t seed, double V) : p_(p), rng_(seed) {
    for (int i = 0; i < 3; ++i) cur_(i) = sigma(V) * rng_.normal();
    next_ = cur_;
  }
  bool active() const { return p_.intensity > 0; }
  /// Advances one sample; returns the gust at the knot and its rate until the next knot.
  void step(double V, Eigen::Vector3d& gust, Eigen::Vector3d& rate) {
    cur_ = next_;
    const double tau = p_.length_scale_m / std::max(V, 1.0);
    const double phi = std::exp(-p_.update_s / tau);
    const double s = sigma(V) * std::sqrt(1 - phi * phi);
    for (int i = 0; i < 3; ++i) next_(i) = phi * cur_(i) + s * rng_.normal();
    gust = cur_;
    rate = (next_ - cur_) / p_.update_s;
  }

 private:
  double sigma(double V) const { return p_.intensity * V; }
  TurbulenceParams p_;
  Rng rng_;
  Eigen::Vector3d cur_, next_;
};

models::SensorTruth truth_of(double t, const PlantState& x, const models::PlantOutputs& o) {
  models::SensorTruth tr;
  tr.t_s = t;
  tr.w_B = x.segment<3>(sx::w);
  tr.w_dot_B = o.w_dot_B;
  tr.f_cm_B = o.specific_force_B;
  tr.R_TB = o.R_TB;
  tr.euler = models::euler_321(o.R_TB);
  tr.p_T = x.segment<3>(sx::p);
  return tr;
}

}  // namespace

std::vector<std::string> time_history_columns(const Scenario& sc) { return RecordLayout(sc.plant).names(); }

RunResult simulate(const Scenario& sc_in, const CaseSpec& cs, const models::SuiteParams& imu,
                   std::uint64_t seed, RowSink* sink, SiRowSink* si_sink) {
  RunResult res;
  double t_now = 0;
  std::optional<PlantSystem::Clock::time_point> deadline;
  if (sc_in.run.timeout_s > 0)
    deadline = PlantSystem::Clock::now() + std::chrono::duration_cast<PlantSystem::Clock::duration>(
                                               std::chrono::duration<double>(sc_in.run.timeout_s));
  auto timeout_message = [&] {
    return "wall-clock limit run.timeout_s = " + std::to_string(sc_in.run.timeout_s) + " s reached at t=" +
           std::to_string(t_now) + " s";
  };
  // Injected faults change a copy of the scenario; a run without faults uses the original.
  std::vector<const FaultParams*> faults;
  for (const FaultParams& f : sc_in.faults)
    if (f.case_id == cs.id) faults.push_back(&f);
  std::optional<Scenario> faulted;
  const FaultParams* throw_fault = nullptr;
  if (!faults.empty()) {
    faulted.emplace(sc_in);
    for (const FaultParams* f : faults) {
      switch (f->kind) {
        // The step-count and tolerance faults act on the adaptive integrator, the only one that has them.
        case FaultKind::step_limit:
          faulted->integrator.kind = IntegratorKind::arkode_erk;
          faulted->integrator.max_steps = 1;
          break;
        case FaultKind::impossible_tolerance:
          faulted->integrator.kind = IntegratorKind::arkode_erk;
          faulted->integrator.rtol = 1e-30;
          faulted->integrator.atol = 1e-300;
          break;
        case FaultKind::trim_fail: faulted->trim.max_iterations = 1; faulted->trim.tolerance = 1e-300; break;
        case FaultKind::envelope: faulted->envelope.position_limit_m = Eigen::Vector3d::Constant(1e-3); break;
        case FaultKind::controller_throw: throw_fault = f; break;
        default: break;
      }
    }
  }
  const Scenario& sc = faulted ? *faulted : sc_in;
  try {
    const TickClock& clk = sc.clock;
    const TrimResult tr = trim(sc, cs.wind_mps);

    // --- schedule on the tick clock ---
    const Tick end_tick = to_ticks_or_throw(clk, cs.duration_s, "duration_s");
    Periodic control{to_ticks_or_throw(clk, sc.computer.period_s, "computer.period_s"), 0};
    const Tick delay_ticks = to_ticks_or_throw(clk, sc.computer.output_delay_s, "computer.output_delay_s");
    Periodic log{to_ticks_or_throw(clk, 1.0 / sc.run.log_rate_hz, "1/log_rate_hz"), 0};
    Turbulence turb(sc.tunnel.turbulence, derive_seed(seed, "turbulence"), cs.wind_mps);
    Periodic gust{turb.active() ? to_ticks_or_throw(clk, sc.tunnel.turbulence.update_s, "turbulence.update_s") : 0, 0};
    // Noise and drift: per run (case seed and variant) and per sensor (the suite derives one per chain).
    models::SensorSuite suite(imu, clk, derive_seed(seed, "sensors/" + imu.name));
    std::vector<Periodic> sensor_events;
    for (const auto& [p, phase] : suite.event_periods()) sensor_events.push_back({p, phase});

    const int surf = surface_index(cs.surface);
    std::optional<controllers::TestSignal> signal;
    if (cs.input == InputKind::doublet || cs.input == InputKind::s3211 || cs.input == InputKind::mseq) {
      controllers::InputParams ip;
      ip.shape = cs.input == InputKind::doublet ? controllers::InputShape::doublet
               : cs.input == InputKind::s3211   ? controllers::InputShape::s3211
                                                : controllers::InputShape::mseq;
      ip.amplitude_rad = cs.amplitude_rad;
      ip.pulse_ticks = to_ticks_or_throw(clk, cs.pulse_width_s, "pulse_width_s");
      ip.start_tick = to_ticks_or_throw(clk, cs.input_start_s, "input_start_s");
      ip.mseq = cs.mseq;
      signal.emplace(ip);
    }
    std::vector<Tick> oneoff;  // ticks where something switches
    Tick off_tick = -1, on_tick = -1, ramp0 = -1, ramp1 = -1;
    if (cs.sas_off_s) { off_tick = to_ticks_or_throw(clk, *cs.sas_off_s, "sas_off_s"); oneoff.push_back(off_tick); }
    if (cs.sas_on_s) { on_tick = to_ticks_or_throw(clk, *cs.sas_on_s, "sas_on_s"); oneoff.push_back(on_tick); }
    if (signal) {
      for (Tick e : signal->edge_ticks()) oneoff.push_back(e);
      if (cs.sas_off_s) {
        on_tick = signal->end_tick() + to_ticks_or_throw(clk, cs.reengage_after_s, "reengage_after_s");
        oneoff.push_back(on_tick);
      }
    }
    if (cs.ramp_duration_s > 0) {
      ramp0 = to_ticks_or_throw(clk, cs.ramp_start_s, "ramp_start_s");
      ramp1 = ramp0 + to_ticks_or_throw(clk, cs.ramp_duration_s, "ramp_duration_s");
      oneoff.push_back(ramp0);
      oneoff.push_back(ramp1);
    }
    oneoff.push_back(end_tick);
    std::sort(oneoff.begin(), oneoff.end());
    oneoff.erase(std::unique(oneoff.begin(), oneoff.end()), oneoff.end());
    std::size_t next_oneoff = 0;

    // --- initial state: the trim, SAS engaged ---
    PlantState x = tr.x;
    PlantSystem sys(sc.plant, faults, deadline);
    sys.inputs.surface_cmd = tr.surfaces;
    sys.inputs.wind_mps = cs.wind_mps;
    controllers::SasReference ref;
    ref.schedule.push_back({cs.wind_mps, tr.surfaces, tr.euler(1)});
    if (cs.wind_end_mps != cs.wind_mps) {
      // Trim schedule over the sweep: 1 m/s apart is far finer than the trim curve's curvature.
      const int n = std::max(2, static_cast<int>(std::ceil(std::fabs(cs.wind_end_mps - cs.wind_mps))) + 1);
      for (int i = 1; i < n; ++i) {
        const double V = cs.wind_mps + (cs.wind_end_mps - cs.wind_mps) * i / (n - 1);
        const TrimResult ti = trim(sc, V);
        ref.schedule.push_back({V, ti.surfaces, ti.euler(1)});
      }
      std::sort(ref.schedule.begin(), ref.schedule.end(),
                [](const auto& a, const auto& b) { return a.wind_mps < b.wind_mps; });
    }
    ref.psi_ref = 0;
    ref.p_ref_T = Eigen::Vector3d(0, 0, 0);
    controllers::SasState sas_state;
    bool sas_on = true;
    Eigen::Vector3d computer_out = tr.surfaces;  // held D/A output of the control computer
    std::deque<std::pair<Tick, Eigen::Vector3d>> pending;  // outputs waiting for the computation delay
    Eigen::Vector3d applied_out = tr.surfaces;
    double input_now = 0;
    const double dt_control = clk.seconds(control.period);
    std::array<models::sensors::QuantizerParams, 3> pwm;
    if (sc.computer.command_bits > 0)
      for (int i = 0; i < 3; ++i)
        pwm[i] = models::sensors::quantizer_from_bits(sc.computer.command_bits, sc.plant.actuators[i].limit,
                                                      models::sensors::Coding::twos_complement,
                                                      models::sensors::Rounding::nearest);

    auto wind_at = [&](Tick k) {
      if (ramp0 < 0 || k <= ramp0) return cs.wind_mps;
      if (k >= ramp1) return cs.wind_end_mps;
      return cs.wind_mps + (cs.wind_end_mps - cs.wind_mps) * double(k - ramp0) / double(ramp1 - ramp0);
    };
    const Eigen::Vector3d trim_euler = tr.euler;
    const Eigen::Vector3d trim_p = tr.x.segment<3>(sx::p);
    auto deviation = [&](const models::SensorTruth& t) {
      Eigen::Vector3d pos = t.p_T, att = t.euler - trim_euler;
      return std::make_pair(pos, att);
    };

    std::unique_ptr<Integrator> integ = make_integrator(sc.integrator, sys, sx::kSize, 0.0, x.data());
    const RecordLayout layout(sc.plant);
    const std::size_t slack_col = layout.index(Col::slack);
    Recorder recorder(layout, sink, si_sink);
    recorder.begin();

    double xdot[sx::kSize];
    models::PlantOutputs po;
    bool first = true;
    for (Tick k = 0;;) {
      t_now = clk.seconds(k);
      // 1. Truth at this instant (the state is continuous; inputs are those held until now).
      models::plant_derivatives(sc.plant, t_now, x.data(), sys.inputs, xdot, &po);
      const models::SensorTruth truth = truth_of(t_now, x, po);
      for (int i = 0; i < sx::kSize; ++i)
        if (!std::isfinite(x(i)) || !std::isfinite(xdot[i])) {
          res.status = RunStatus::nonfinite;
          res.message = std::string("state ") + kStateNames[i] + " non-finite at t=" + std::to_string(t_now) + " s";
          res.sim_s = t_now;
          return res;
        }
      if (first) { suite.initialise(truth); first = false; }

      // 2. Envelope: hard limits end the run; the guard re-engages a disengaged SAS.
      const auto [pos, att] = deviation(truth);
      const auto& env = sc.envelope;
      for (int i = 0; i < 3; ++i) {
        if (std::fabs(pos(i)) > env.position_limit_m(i) || std::fabs(att(i)) > env.attitude_limit(i)) {
          static const char* const pn[3] = {"x", "y", "z"};
          static const char* const an[3] = {"phi", "theta", "psi"};
          res.status = RunStatus::envelope;
          res.message = std::fabs(pos(i)) > env.position_limit_m(i)
              ? std::string("|") + pn[i] + "| = " + std::to_string(std::fabs(pos(i))) + " m beyond " + std::to_string(env.position_limit_m(i)) + " m"
              : std::string("|") + an[i] + " - trim| = " + std::to_string(std::fabs(att(i)) * units::kDegPerRad) + " deg beyond " + std::to_string(env.attitude_limit(i) * units::kDegPerRad) + " deg";
          res.message += " at t=" + std::to_string(t_now) + " s";
          res.sim_s = t_now;
          return res;
        }
      }
      bool changed = false;

      // 3. Schedule.
      if (k == off_tick) sas_on = false;
      if (k == on_tick && !sas_on) { sas_on = true; res.summary.reengage_s = t_now; }
      if (!sas_on && (k > off_tick)) {
        bool near = false;
        for (int i = 0; i < 3; ++i)
          near = near || std::fabs(pos(i)) > env.guard_fraction * env.position_limit_m(i) ||
                 std::fabs(att(i)) > env.guard_fraction * env.attitude_limit(i);
        if (near) { sas_on = true; res.summary.guard_reengaged = true; res.summary.reengage_s = t_now; }
      }
      // Wind ramp and gust knots re-anchor the linear input ramps at this instant.
      const bool ramp_switch = (k == ramp0 || k == ramp1);
      if (ramp_switch || gust.due(k)) {
        if (gust.due(k)) {
          turb.step(wind_at(k), sys.inputs.gust_T, sys.inputs.gust_rate_T);
        } else {
          sys.inputs.gust_T += sys.inputs.gust_rate_T * (t_now - sys.inputs.t0);
        }
        if (ramp_switch)
          sys.inputs.wind_rate_mps2 = (k == ramp0 && ramp1 > ramp0)
              ? (cs.wind_end_mps - cs.wind_mps) / cs.ramp_duration_s : 0.0;
        sys.inputs.wind_mps = wind_at(k);
        sys.inputs.t0 = t_now;
        changed = true;
      }

      // 4. Sensors, then 5. the control computer.
      suite.update(k, truth);
      if (deadline && PlantSystem::Clock::now() > *deadline) throw Timeout(timeout_message());
      if (control.due(k)) {
        if (throw_fault && t_now >= throw_fault->at_s)
          throw std::runtime_error("injected fault: the control law threw at t=" + std::to_string(t_now) + " s");
        // With the SAS off the computer holds the trim deflections of the record's start.
        const Eigen::Vector3d cmd = sas_on ? controllers::sas_step(sc.sas, ref, sas_state, suite.read(), wind_at(k), dt_control)
                                           : tr.surfaces;
        if (delay_ticks == 0) computer_out = cmd;
        else pending.emplace_back(k + delay_ticks, cmd);
      }
      while (!pending.empty() && pending.front().first <= k) { computer_out = pending.front().second; pending.pop_front(); }
      const double in = signal ? signal->value(k) : 0.0;
      Eigen::Vector3d out = computer_out;
      if (surf >= 0) out(surf) += in;
      if (sc.computer.command_bits > 0)
        for (int i = 0; i < 3; ++i) out(i) = models::sensors::quantize(pwm[i], out(i));
      input_now = in;
      if (out != applied_out) { applied_out = out; sys.inputs.surface_cmd = out; changed = true; }

      // 6. Log row and summary.
      const double V = wind_at(k);
      if (log.due(k) || k == end_tick) {
        const Instant at{t_now, x, po, truth, suite.read(), applied_out, input_now, sas_on, V};
        if (recorder.record(at)[slack_col] != 0) ++res.summary.slack_samples;
      }
      auto& S = res.summary;
      S.peak_p = std::max(S.peak_p, std::fabs(x(sx::w)));
      S.peak_q = std::max(S.peak_q, std::fabs(x(sx::w + 1)));
      S.peak_r = std::max(S.peak_r, std::fabs(x(sx::w + 2)));
      S.max_offset_m = std::max(S.max_offset_m, (truth.p_T - trim_p).norm());
      S.max_attitude = std::max(S.max_attitude, att.cwiseAbs().maxCoeff());

      control.advance(k); log.advance(k); gust.advance(k);
      for (auto& s : sensor_events) s.advance(k);
      while (next_oneoff < oneoff.size() && oneoff[next_oneoff] <= k) ++next_oneoff;
      if (k >= end_tick) break;

      // 7. Next event; restart the integrator only after a discontinuity.
      Tick next = end_tick;
      if (next_oneoff < oneoff.size()) next = std::min(next, oneoff[next_oneoff]);
      if (control.period > 0) next = std::min(next, control.next);
      if (log.period > 0) next = std::min(next, log.next);
      if (gust.period > 0) next = std::min(next, gust.next);
      for (const auto& s : sensor_events) next = std::min(next, s.next);
      if (!pending.empty()) next = std::min(next, pending.front().first);
      if (changed) {
        Eigen::Map<Eigen::Vector4d> q(x.data() + sx::q);
        q.normalize();
        integ->reset(t_now, x.data());
        ++res.resets;
      }
      try {
        integ->advance(clk.seconds(next), x.data());
      } catch (const SolverError&) {
        if (sys.timed_out) throw Timeout(timeout_message());
        if (!sys.error.empty()) {
          res.status = RunStatus::error;
          res.message = sys.error;
          res.sim_s = t_now;
          res.rhs_evals = integ->rhs_evals();
          return res;
        }
        if (sys.nonfinite_index >= 0) {
          res.status = RunStatus::nonfinite;
          res.message = std::string("state derivative or state ") + kStateNames[sys.nonfinite_index] +
                        " non-finite at t=" + std::to_string(sys.nonfinite_t) + " s";
          res.sim_s = sys.nonfinite_t;
          res.rhs_evals = integ->rhs_evals();
          return res;
        }
        throw;
      }
      k = next;
    }
    res.sim_s = clk.seconds(end_tick);
    res.rhs_evals = integ->rhs_evals();
  } catch (const Timeout& e) {
    res.status = RunStatus::timeout;
    res.message = e.what();
    res.sim_s = t_now;
  } catch (const SolverError& e) {
    res.status = RunStatus::solver_failure;
    res.message = e.what();
    res.message += " (flag " + e.flag + ", t=" + std::to_string(e.t_s) + " s, h=" + std::to_string(e.h_s) + " s)";
    res.sim_s = t_now;
  } catch (const std::exception& e) {
    res.status = RunStatus::error;
    res.message = e.what();
    res.sim_s = t_now;
  }
  return res;
}

}  // namespace wtsim::sim
