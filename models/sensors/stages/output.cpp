#include "models/sensors/stages/output.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

namespace wtsim::models::sensors {

namespace {

class Output final : public Stage {
 public:
  Output(const OutputParams& p, const TickClock& c) : p_(p) {
    period_ = period_ticks(p.period_s, c, "output");
    latency_ = period_ticks(p.latency_s, c, "output latency");
    if (latency_ > 0 && period_ == 0) throw std::invalid_argument("output: a latency needs an update period");
  }
  void initialise(const Vec& in, const StageContext&) override { out_ = map(in); queue_.clear(); }
  void step(Tick k, const Vec& in, const StageContext&) override {
    if (due(k)) {
      if (latency_ == 0) out_ = map(in);
      else queue_.emplace_back(k + latency_, map(in));  // sampled now, on the output later
    }
    while (!queue_.empty() && queue_.front().first <= k) { out_ = queue_.front().second; queue_.pop_front(); }
  }
  // Sampled: it holds, and its queue moves only at the arrival ticks events() names. Static (no
  // period, so no latency): a map of its input.
  bool holds() const override { return period_ > 0; }
  bool memoryless() const override { return true; }
  bool settled() const override { return true; }
  std::vector<std::pair<Tick, Tick>> events() const override {
    std::vector<std::pair<Tick, Tick>> e;
    if (period_ > 0) e.emplace_back(period_, 0);
    if (latency_ % std::max<Tick>(period_, 1) != 0) e.emplace_back(period_, latency_ % period_);
    return e;
  }

 private:
  Vec map(const Vec& x) const {
    Vec y(x.size());
    for (long i = 0; i < x.size(); ++i) {
      double v = x(i);
      if (p_.saturation > 0) v = std::clamp(v, -p_.saturation, p_.saturation);
      v = quantize(p_.quantizer, v);
      if (p_.dac_V_per_unit.size()) v = v * p_.dac_V_per_unit(i) + (p_.dac_offset_V.size() ? p_.dac_offset_V(i) : 0.0);
      y(i) = v;
    }
    return y;
  }
  OutputParams p_;
  Tick latency_ = 0;
  std::deque<std::pair<Tick, Vec>> queue_;
};

}  // namespace

std::unique_ptr<Stage> make_runtime(const OutputParams& p, const TickClock& clock, std::uint64_t) {
  return std::make_unique<Output>(p, clock);
}

Retimed retime(OutputParams& p, const Retiming& r) {
  const double range = p.quantizer.range;
  if (r.bits > 0) {
    if (!(range > 0)) return Retimed::output_without_range;
    p.quantizer = quantizer_from_bits(r.bits, range, p.quantizer.coding, p.quantizer.rounding);
  }
  if (r.update_s > 0 && p.period_s > 0) {
    if (p.latency_s > 0) p.latency_s = std::max(1.0, std::round(p.latency_s / p.period_s)) * r.update_s;
    p.period_s = r.update_s;
  }
  return Retimed::output;
}

}  // namespace wtsim::models::sensors
