#include "models/sensors/suite.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wtsim::models {

using sensors::Vec;

Eigen::Vector3d specific_force_at(const Eigen::Vector3d& f_cm_B, const Eigen::Vector3d& w_B,
                                  const Eigen::Vector3d& w_dot_B, const Eigen::Vector3d& r_B) {
  return f_cm_B + w_dot_B.cross(r_B) + w_B.cross(w_B.cross(r_B));
}

Eigen::Vector3d specific_force_at(const SensorTruth& t, const Eigen::Vector3d& r) {
  return specific_force_at(t.f_cm_B, t.w_B, t.w_dot_B, r);
}

ChainRetimed retime_chain(ChainParams& chain, const sensors::Retiming& r) {
  ChainRetimed out;
  for (sensors::StageParams& st : chain.stages) {
    const sensors::Retimed done = sensors::retime_of(st, r);
    if (done == sensors::Retimed::output) ++out.outputs;
    if (done == sensors::Retimed::output_without_range) ++out.outputs_without_range;
  }
  return out;
}

ChainSteps chain_steps(const ChainParams& chain) {
  ChainSteps s;
  Vec dac;  // [V per SI unit] of the last D/A seen
  for (const auto& sp : chain.stages) {
    if (const auto* o = std::get_if<sensors::OutputParams>(&sp)) {
      dac = o->dac_V_per_unit;
      const long q = dac.size() ? dac.size() : 1;
      s.output = Vec::Constant(q, o->quantizer.lsb);
    } else if (const auto* c = std::get_if<sensors::ComputerInputParams>(&sp)) {
      if (c->adc_bits > 0 && dac.size()) {
        // The A/D's step over ±range (computer_input.cpp) back through each channel's D/A.
        const double lsb_V = c->adc_range_V / std::ldexp(1.0, c->adc_bits - 1);
        s.adc = (lsb_V / dac.array().abs()).matrix();
      }
    }
  }
  return s;
}

ChainTiming chain_timing(const ChainParams& chain) {
  ChainTiming c;
  for (const auto& sp : chain.stages) {
    const sensors::StageTiming t = sensors::timing_of(sp);
    c.hold_s = std::max(c.hold_s, t.hold_s);
    c.after_s += t.latency_s;
    c.after_s += t.transit_s;
    c.before_s += t.group_delay_s;
  }
  return c;
}

double ChainTiming::sample_time(double t) const {
  // 1e-9 of a hold: t and the delays are whole ticks, so a quotient that is a whole number in
  // exact arithmetic must not floor to the one below.
  if (hold_s > 0) return hold_s * std::floor((t - after_s) / hold_s + 1e-9) - before_s;
  return t - after_s - before_s;
}

Tick chain_clock_period(const ChainParams& p, const TickClock& clock) {
  for (const auto& sp : p.stages)
    if (const Tick per = sensors::make_stage(sp, clock, 0)->period(); per > 0) return per;
  return 0;
}

Tick ChainTime::first_at(Tick L) const {
  if (rate_ == 1) return L + phase_;
  // The estimate, then the exact first tick by the floor that defines local().
  Tick k = phase_ + static_cast<Tick>(std::ceil(static_cast<double>(L) / rate_));
  while (local(k) < L) ++k;
  while (local(k - 1) >= L) --k;
  return k;
}

Chain::Chain(const ChainParams& p, const TickClock& clock, std::uint64_t seed) : p_(p) {
  std::uint64_t s = seed;
  for (const auto& sp : p.stages) stages_.push_back(sensors::make_stage(sp, clock, s = splitmix64(s)));
  // The clock's phase: as configured, or drawn from the chain's own seed (not from the stages'
  // sequence, so that the noise draws do not depend on whether the phase is drawn).
  Tick period = 0;
  for (const auto& st : stages_)
    if (st->period() > 0) { period = st->period(); break; }
  Tick phase = 0;
  if (p.clock.phase_s) {
    phase = clock.nearest(*p.clock.phase_s);
  } else if (period > 0) {
    Rng rng(derive_seed(seed, "clock"));
    phase = std::min<Tick>(period - 1, static_cast<Tick>(rng.uniform() * static_cast<double>(period)));
  }
  needs_forces_ = p.quantity == ChainQuantity::specific_force ||
                  std::any_of(p.stages.begin(), p.stages.end(),
                              [](const sensors::StageParams& sp) { return sensors::uses_specific_force_of(sp); });
  time_ = ChainTime(phase, p.clock.drift_ppm);
  phase_s_ = clock.seconds(phase);
  // Each distinct (period, phase) once: the stages of a chain mostly share one clock, and
  // next_event() takes the least over them at every sample.
  events_ = events();
  std::sort(events_.begin(), events_.end());
  events_.erase(std::unique(events_.begin(), events_.end()), events_.end());
  const auto hold = std::find_if(stages_.begin(), stages_.end(), [](const auto& st) { return st->holds(); });
  holds_between_events_ = hold != stages_.end() &&
                          std::all_of(stages_.begin(), hold, [](const auto& st) { return st->memoryless(); }) &&
                          std::all_of(hold + 1, stages_.end(), [](const auto& st) { return st->settled(); });
}

Tick Chain::next_event_after(Tick k) const {
  Tick next = std::numeric_limits<Tick>::max();
  const Tick L = time_.local(k);
  for (const auto& [period, phase] : events_) {
    if (period <= 0) continue;
    // The next local level above L at phase (mod period), floor division for negative L.
    const Tick d = L - phase;
    const Tick n = d >= 0 ? d / period : -((-d + period - 1) / period);
    next = std::min(next, time_.first_at(phase + period * (n + 1)));
  }
  cached_from_ = k;
  cached_next_ = next;
  return next;
}

Vec Chain::input_of(const SensorTruth& t) const {
  switch (p_.quantity) {
    case ChainQuantity::rate: return t.w_B;
    case ChainQuantity::specific_force: return specific_force_at(t, p_.location_B);
    case ChainQuantity::attitude: return t.euler.head<2>();
    case ChainQuantity::position: return t.p_T;
    case ChainQuantity::heading: return t.euler.tail<1>();
  }
  return Vec();
}

void Chain::initialise_raw(const Vec& in, const sensors::StageContext& ctx) {
  Vec x = in;
  for (auto& s : stages_) { s->initialise(x, ctx); s->restart_clock(); x = s->out(); }
  out_ = x;
}

void Chain::update_raw(Tick k, const Vec& in, const sensors::StageContext& ctx) {
  // Stages in order, each on its own clock; a stage that is not due holds its output.
  const Vec* x = &in;
  for (auto& s : stages_) { s->step(k, *x, ctx); x = &s->out(); }
  out_ = *x;
}

void Chain::initialise(const SensorTruth& t) { initialise_raw(input_of(t), {specific_force_at(t, p_.location_B)}); }
void Chain::update(Tick k, const SensorTruth& t) {
  // The specific force only for a chain that reads it: between the plant's evaluations the
  // truth's forces are stale (SensorSuite::needs_at).
  const Eigen::Vector3d f = needs_forces_ ? specific_force_at(t, p_.location_B) : Eigen::Vector3d::Zero();
  update_raw(time_.local(k), input_of(t), {f});
}

std::vector<std::pair<Tick, Tick>> Chain::events() const {
  std::vector<std::pair<Tick, Tick>> ev;
  Tick upstream = 0;  // the hold period feeding the next stage
  for (const auto& s : stages_) {
    for (const auto& e : s->events()) ev.push_back(e);
    if (s->latency() > 0 && upstream > 0) ev.emplace_back(upstream, s->latency() % upstream);
    if (s->period() > 0) upstream = s->period();
  }
  return ev;
}

SensorSuite::SensorSuite(const SuiteParams& p, const TickClock& clock, std::uint64_t seed)
    : p_(p),
      gyro_(p.gyro, clock, derive_seed(seed, "gyro")),
      accel_(p.accel, clock, derive_seed(seed, "accel")),
      vg_(p.vertical_gyro, clock, derive_seed(seed, "vertical_gyro")),
      pos_(p.position, clock, derive_seed(seed, "position")),
      heading_(p.heading, clock, derive_seed(seed, "heading")) {
  if (p.vertical_gyro.ahrs) ahrs_.emplace(*p.vertical_gyro.ahrs, clock);
}

sensors::AhrsInput SensorSuite::ahrs_input() const {
  return {gyro_.out().head<3>(), accel_.out().head<3>(), heading_.out()(0)};
}

void SensorSuite::initialise(const SensorTruth& t) {
  gyro_.initialise(t); accel_.initialise(t); vg_.initialise(t); pos_.initialise(t); heading_.initialise(t);
  // Aligned at the run's start, tick 0 (an update instant).
  if (ahrs_) ahrs_->initialise(0, ahrs_input());
  collect();
}

std::vector<std::pair<Tick, Tick>> SensorSuite::event_periods() const {
  std::vector<std::pair<Tick, Tick>> ev;
  for (const Chain* c : {&gyro_, &accel_, &vg_, &pos_, &heading_})
    for (const auto& e : c->events()) ev.push_back(e);
  if (ahrs_) ev.emplace_back(ahrs_->period(), 0);
  std::sort(ev.begin(), ev.end());
  ev.erase(std::unique(ev.begin(), ev.end()), ev.end());
  return ev;
}

Tick SensorSuite::next_event(Tick k) const {
  Tick next = std::numeric_limits<Tick>::max();
  for (const Chain* c : {&gyro_, &accel_, &vg_, &pos_, &heading_}) next = std::min(next, c->next_event(k));
  if (ahrs_) {
    // The next multiple of its period after k (floor division for negative k).
    const Tick per = ahrs_->period();
    const Tick n = k >= 0 ? k / per : -((-k + per - 1) / per);
    next = std::min(next, per * (n + 1));
  }
  return next;
}

SensorSuite::TruthNeeds SensorSuite::needs_at(Tick k) const {
  // The AHRS reads the chains' outputs, not the truth.
  TruthNeeds n;
  for (const Chain* c : {&gyro_, &accel_, &vg_, &pos_, &heading_}) {
    if (c->next_event(k - 1) != k) continue;
    n.forces = n.forces || c->needs_forces();
    n.attitude = n.attitude || c->needs_attitude();
  }
  return n;
}

std::vector<std::pair<std::string, double>> SensorSuite::clock_phases_s() const {
  return {{"gyro", gyro_.phase_s()}, {"accel", accel_.phase_s()}, {"vertical_gyro", vg_.phase_s()},
          {"position", pos_.phase_s()}, {"heading", heading_.phase_s()}};
}

void SensorSuite::sample(Tick k, const SensorTruth& t) {
  for (Chain* c : {&gyro_, &accel_, &vg_, &pos_, &heading_})
    if (c->next_event(k - 1) == k) c->update(k, t);
  if (ahrs_) ahrs_->step(k, ahrs_input());
  collect();
}

void SensorSuite::update(Tick k, const SensorTruth& t) {
  // A chain that holds between its events shows at k what it showed: an update there would
  // compute the same output again, at every control sample (docs/performance.md: 14 M of a
  // 20 s fog_analog run's 118 M instructions).
  for (Chain* c : {&gyro_, &accel_, &vg_, &pos_, &heading_})
    if (!c->holds_between_events() || c->next_event(k - 1) == k) c->update(k, t);
  if (ahrs_) ahrs_->step(k, ahrs_input());
  collect();
}

void SensorSuite::collect() {
  out_.rate_B = gyro_.out().head<3>();
  out_.accel_B = accel_.out().head<3>();
  out_.phi = vg_.out()(0);
  out_.theta = vg_.out()(1);
  out_.p_T = pos_.out().head<3>();
  out_.psi = heading_.out()(0);
  if (ahrs_) {
    const Eigen::Vector3d e = ahrs_->euler();
    out_.phi = e(0);
    out_.theta = e(1);
    out_.psi = e(2);
  }
}

}  // namespace wtsim::models
