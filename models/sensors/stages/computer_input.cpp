#include "models/sensors/stages/computer_input.hpp"

#include <algorithm>

#include "models/sensors/quantizer.hpp"

namespace wtsim::models::sensors {

namespace {

class ComputerInput final : public Stage {
 public:
  explicit ComputerInput(const ComputerInputParams& p) : p_(p) {
    if (p.adc_bits > 0) adc_ = quantizer_from_bits(p.adc_bits, p.adc_range_V, Coding::twos_complement, Rounding::nearest);
  }
  void initialise(const Vec& in, const StageContext&) override { out_ = map(in); }
  void step(Tick, const Vec& in, const StageContext&) override { out_ = map(in); }
  bool memoryless() const override { return true; }  // a pure map of its input
  bool settled() const override { return true; }

 private:
  Vec map(const Vec& v) const {
    Vec a = v;
    if (p_.adc_bits > 0)
      for (long i = 0; i < a.size(); ++i) a(i) = quantize(adc_, std::clamp(a(i), -p_.adc_range_V, p_.adc_range_V));
    if (p_.offset.size()) a -= p_.offset;
    return p_.C.size() ? Vec(p_.C.lazyProduct(a)) : a;
  }
  ComputerInputParams p_;
  QuantizerParams adc_;
};

}  // namespace

std::unique_ptr<Stage> make_runtime(const ComputerInputParams& p, const TickClock&, std::uint64_t) {
  return std::make_unique<ComputerInput>(p);
}

}  // namespace wtsim::models::sensors
