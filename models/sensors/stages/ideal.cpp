#include "models/sensors/stages/ideal.hpp"

namespace wtsim::models::sensors {

namespace {

class Ideal final : public Stage {
 public:
  void initialise(const Vec& in, const StageContext&) override { out_ = in; }
  void step(Tick, const Vec& in, const StageContext&) override { out_ = in; }
  bool memoryless() const override { return true; }
  bool settled() const override { return true; }
};

}  // namespace

std::unique_ptr<Stage> make_runtime(const IdealParams&, const TickClock&, std::uint64_t) {
  return std::make_unique<Ideal>();
}

}  // namespace wtsim::models::sensors
