#include "models/sensors/stages/serial.hpp"

#include <deque>
#include <stdexcept>

#include "models/sensors/quantizer.hpp"

namespace wtsim::models::sensors {

namespace {

class Serial final : public Stage {
 public:
  Serial(const SerialParams& p, const TickClock& c) : p_(p) {
    delay_ = c.nearest(frame_time_s(p));
    if (delay_ <= 0) throw std::invalid_argument("serial: frame time is shorter than one tick");
    q_.lsb = p.lsb;
  }
  void initialise(const Vec& in, const StageContext&) override {
    out_ = in.unaryExpr([this](double v) { return quantize(q_, v); });
    queue_.clear();
    // The value it settled on: the same input next starts no frame (one would carry this value).
    last_in_ = in;
  }
  void step(Tick k, const Vec& in, const StageContext&) override {
    // A new value upstream starts a frame; it arrives delay_ ticks later.
    if (in != last_in_) {
      last_in_ = in;
      queue_.emplace_back(k + delay_, in.unaryExpr([this](double v) { return quantize(q_, v); }));
    }
    while (!queue_.empty() && queue_.front().first <= k) { out_ = queue_.front().second; queue_.pop_front(); }
  }
  bool settled() const override { return true; }
  std::vector<std::pair<Tick, Tick>> events() const override { return {}; }
  Tick latency() const override { return delay_; }

 private:
  SerialParams p_;
  QuantizerParams q_;
  Tick delay_ = 0;
  Vec last_in_;
  std::deque<std::pair<Tick, Vec>> queue_;
};

}  // namespace

std::unique_ptr<Stage> make_runtime(const SerialParams& p, const TickClock& clock, std::uint64_t) {
  return std::make_unique<Serial>(p, clock);
}

}  // namespace wtsim::models::sensors
