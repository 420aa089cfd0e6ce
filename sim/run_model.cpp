#include "sim/run_model.hpp"

#include <algorithm>
#include <cmath>

#include "sim/faults.hpp"

namespace wtsim::sim {

namespace sx = models::sx;

namespace {

/// The plant model itself.
class PlantModelRhs final : public PlantRhs {
 public:
  explicit PlantModelRhs(const models::PlantParams& p) : P_(p) {}
  int derivatives(double t, const double* y, const models::PlantInputs& u, double* ydot) const override {
    models::plant_derivatives(P_, t, y, u, ydot);
    return 0;
  }

 private:
  const models::PlantParams& P_;
};

/// The config's control law about a trim schedule; disengaged, the start's trim deflections.
class ScheduledLaw final : public ComputerLaw {
 public:
  ScheduledLaw(const controllers::ControlLaw& law, controllers::TrimSchedule trim, const Eigen::Vector3d& hold,
               double dt_s)
      : law_(law), trim_(std::move(trim)), hold_(hold), dt_s_(dt_s) {}
  Eigen::Vector3d sample(double, bool engaged, const models::Measurements& m, double wind_mps,
                         controllers::LawState& s) const override {
    return engaged ? law_.step(trim_, s, m, wind_mps, dt_s_) : hold_;
  }

 private:
  const controllers::ControlLaw& law_;
  controllers::TrimSchedule trim_;
  Eigen::Vector3d hold_;
  double dt_s_;
};

/// The trim the law works about: the case's, and over an α-sweep one point per m/s of the ramp
/// (far finer than the trim curve's curvature).
controllers::TrimSchedule trim_schedule(const Scenario& sc, const CaseSpec& cs, const TrimResult& tr) {
  controllers::TrimSchedule ref;
  ref.points.push_back({cs.wind_mps, tr.surfaces, tr.euler(1)});
  // A given start has no trim; its law is never engaged (sas.enabled false), one point will do.
  if (cs.wind_end_mps != cs.wind_mps && cs.initial_state.from == InitialStateParams::From::trim) {
    const int n = std::max(2, static_cast<int>(std::ceil(std::fabs(cs.wind_end_mps - cs.wind_mps))) + 1);
    for (int i = 1; i < n; ++i) {
      const double V = cs.wind_mps + (cs.wind_end_mps - cs.wind_mps) * i / (n - 1);
      const TrimResult ti = trim(sc, V);
      ref.points.push_back({V, ti.surfaces, ti.euler(1)});
    }
    std::sort(ref.points.begin(), ref.points.end(),
              [](const auto& a, const auto& b) { return a.wind_mps < b.wind_mps; });
  }
  return ref;
}

/// What the run works about: the trim (from: trim), or the given state itself (from: given, no
/// trim solved), with what a trim would report filled in from that state.
TrimResult start_reference(const Scenario& sc, const CaseSpec& cs) {
  const InitialStateParams& is = cs.initial_state;
  if (is.from == InitialStateParams::From::trim) return trim(sc, cs.wind_mps);
  TrimResult r;
  r.wind_mps = cs.wind_mps;
  r.x = models::PlantState::Zero();
  r.x.segment<3>(sx::p) = is.p_T;
  r.x.segment<3>(sx::v) = is.v_T;
  r.x.segment<4>(sx::q) = models::quaternion_from_euler(is.euler(0), is.euler(1), is.euler(2));
  r.x.segment<3>(sx::w) = is.w_B;
  r.x.segment<3>(sx::d) = is.surfaces;
  r.euler = is.euler;
  r.surfaces = is.surfaces;
  models::PlantInputs u;
  u.wind_mps = cs.wind_mps;
  u.surface_cmd = is.surfaces;
  double xdot[sx::kSize];
  models::PlantOutputs out;
  models::plant_derivatives(sc.plant, 0.0, r.x.data(), u, xdot, &out);
  r.alpha = out.air.alpha;
  r.beta = out.air.beta;
  for (const auto& c : out.cables) r.tensions_N.push_back(c.tension_N);
  return r;
}

/// The first state: the reference, plus the offsets of a from-trim start when it has any (without
/// one the trim's own bits, so a run without an offset is the run it always was).
models::PlantState start_state(const TrimResult& ref, const InitialStateParams& is) {
  models::PlantState x = ref.x;
  if (is.from != InitialStateParams::From::trim || !is.has_offset) return x;
  x.segment<3>(sx::p) += is.p_T;
  x.segment<3>(sx::v) += is.v_T;
  x.segment<3>(sx::w) += is.w_B;
  if ((is.euler.array() != 0.0).any()) {
    const Eigen::Vector3d e = ref.euler + is.euler;
    x.segment<4>(sx::q) = models::quaternion_from_euler(e(0), e(1), e(2));
  }
  return x;
}

/// The PWM command quantisers, one per surface over ± its deflection limit (none: exact commands).
/// With sas.enabled false the computer is out of the loop, its PWM with it: the servos hold the
/// initial deflections exactly (plus a test input), so a trim stays an equilibrium. Through the
/// PWM the trim's −0.92° elevator would step to the nearest 10-bit level, −0.94°, at t = 0.
std::optional<std::array<models::sensors::QuantizerParams, 3>> pwm_quantizers(const Scenario& sc) {
  if (sc.computer.command_bits <= 0 || !sc.sas_enabled) return std::nullopt;
  std::array<models::sensors::QuantizerParams, 3> q;
  for (int i = 0; i < 3; ++i)
    q[i] = models::sensors::quantizer_from_bits(sc.computer.command_bits, sc.plant.actuators[i].limit,
                                                models::sensors::Coding::twos_complement,
                                                models::sensors::Rounding::nearest);
  return q;
}

}  // namespace

Turbulence::Turbulence(const TurbulenceParams& p, std::uint64_t seed, double V) : p_(p), rng_(seed) {
  for (int i = 0; i < 3; ++i) cur_(i) = sigma(V) * rng_.normal();
  next_ = cur_;
}

void Turbulence::step(double V, Eigen::Vector3d& gust, Eigen::Vector3d& rate) {
  cur_ = next_;
  const double tau = p_.length_scale_m / std::max(V, 1.0);
  const double phi = std::exp(-p_.update_s / tau);
  const double s = sigma(V) * std::sqrt(1 - phi * phi);
  for (int i = 0; i < 3; ++i) next_(i) = phi * cur_(i) + s * rng_.normal();
  gust = cur_;
  rate = (next_ - cur_) / p_.update_s;
}

RunModel::RunModel(const Scenario& sc, const CaseSpec& c, const models::SuiteParams& v, std::uint64_t s)
    : cs(c),
      imu(v),
      seed(s),
      faulted_(faulted_scenario(sc, c.id)),
      sc_(faulted_ ? &*faulted_ : &sc),
      trim(start_reference(*sc_, c)),
      x0(start_state(trim, c.initial_state)),
      schedule(make_schedule(sc_->clock, c, sc_->envelope, sc_->sas_enabled)),
      control_period(to_ticks_or_throw(sc_->clock, sc_->computer.period_s, "computer.period_s")),
      output_delay(to_ticks_or_throw(sc_->clock, sc_->computer.output_delay_s, "computer.output_delay_s")),
      log_period(to_ticks_or_throw(sc_->clock, 1.0 / sc_->run.log_rate_hz, "1/log_rate_hz")),
      gust_period(sc_->tunnel.turbulence.intensity > 0
                      ? to_ticks_or_throw(sc_->clock, sc_->tunnel.turbulence.update_s, "turbulence.update_s")
                      : 0),
      dt_control_s(sc_->clock.seconds(control_period)),
      pwm(pwm_quantizers(*sc_)),
      layout(sc_->plant) {
  rhs = std::make_unique<PlantModelRhs>(sc_->plant);
  law = std::make_unique<ScheduledLaw>(*sc_->law, trim_schedule(*sc_, cs, trim), trim.surfaces, dt_control_s);
  install_fault_decorators(sc.faults, cs.id, rhs, law);
}

RunState::RunState(const RunModel& m)
    : x(m.x0),
      law(m.scenario().law->initial_state()),
      // Noise and drift: per run (case seed and variant) and per sensor (the suite derives one per chain).
      sensors(m.imu, m.clock(), derive_seed(m.seed, "sensors/" + m.imu.name)),
      turbulence(m.scenario().tunnel.turbulence, derive_seed(m.seed, "turbulence"), m.cs.wind_mps),
      computer_out(m.trim.surfaces),
      applied_out(m.trim.surfaces),
      control{m.control_period, 0},
      log{m.log_period, 0},
      gust{m.gust_period, 0} {
  inputs.surface_cmd = m.trim.surfaces;
  sas.engaged = m.schedule.sas_enabled;
  inputs.wind_mps = m.cs.wind_mps;
  sensor_next = sensors.next_event(-1);
}

}  // namespace wtsim::sim
