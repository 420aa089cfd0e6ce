#include "sim/faults.hpp"

#include <chrono>
#include <limits>
#include <stdexcept>
#include <thread>

#include "sim/run_model.hpp"

namespace wtsim::sim {

namespace {

/// The right-hand side with the time-dependent faults after it.
class FaultyRhs final : public PlantRhs {
 public:
  FaultyRhs(std::unique_ptr<const PlantRhs> inner, std::vector<FaultParams> faults)
      : inner_(std::move(inner)), faults_(std::move(faults)) {}
  int derivatives(double t, const double* y, const models::PlantInputs& u, double* ydot) const override {
    if (const int r = inner_->derivatives(t, y, u, ydot); r != 0) return r;
    for (const FaultParams& f : faults_) {
      if (f.kind == FaultKind::slow_rhs) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (t < f.at_s) continue;
      if (f.kind == FaultKind::rhs_nan) ydot[f.state] = std::numeric_limits<double>::quiet_NaN();
      if (f.kind == FaultKind::rhs_error) return -1;  // the solver names it: ARK_UNREC_RHSFUNC_ERR
    }
    return 0;
  }

 private:
  std::unique_ptr<const PlantRhs> inner_;
  std::vector<FaultParams> faults_;
};

/// The law, throwing at every sample from at_s on (engaged or not: the computer fails).
class ThrowingLaw final : public ComputerLaw {
 public:
  ThrowingLaw(std::unique_ptr<const ComputerLaw> inner, double at_s) : inner_(std::move(inner)), at_s_(at_s) {}
  Eigen::Vector3d sample(double t_s, bool engaged, const models::Measurements& m, double wind_mps,
                         controllers::LawState& s) const override {
    if (t_s >= at_s_)
      throw std::runtime_error("injected fault: the control law threw at t=" + std::to_string(t_s) + " s");
    return inner_->sample(t_s, engaged, m, wind_mps, s);
  }

 private:
  std::unique_ptr<const ComputerLaw> inner_;
  double at_s_;
};

void apply_parameter_fault(const FaultParams& f, Scenario& sc) {
  switch (f.kind) {
    // The step-count and tolerance faults act on the adaptive integrator, the only one that has them.
    case FaultKind::step_limit:
      sc.integrator.kind = IntegratorKind::arkode_erk;
      sc.integrator.max_steps = 1;
      break;
    case FaultKind::impossible_tolerance:
      sc.integrator.kind = IntegratorKind::arkode_erk;
      sc.integrator.rtol = 1e-30;
      sc.integrator.atol = 1e-300;
      break;
    case FaultKind::trim_fail: sc.trim.max_iterations = 1; sc.trim.tolerance = 1e-300; break;
    case FaultKind::envelope: sc.envelope.position_limit_m = Eigen::Vector3d::Constant(1e-3); break;
    default: break;
  }
}

}  // namespace

std::optional<Scenario> faulted_scenario(const Scenario& sc, const std::string& case_id) {
  std::optional<Scenario> out;
  for (const FaultParams& f : sc.faults)
    if (f.case_id == case_id) {
      if (!out) out.emplace(sc);
      apply_parameter_fault(f, *out);
    }
  return out;
}

void install_fault_decorators(const std::vector<FaultParams>& faults, const std::string& case_id,
                              std::unique_ptr<const PlantRhs>& rhs, std::unique_ptr<const ComputerLaw>& law) {
  std::vector<FaultParams> in_rhs;
  const FaultParams* throw_fault = nullptr;
  for (const FaultParams& f : faults) {
    if (f.case_id != case_id) continue;
    if (f.kind == FaultKind::rhs_nan || f.kind == FaultKind::rhs_error || f.kind == FaultKind::slow_rhs)
      in_rhs.push_back(f);
    if (f.kind == FaultKind::controller_throw) throw_fault = &f;  // the last one named
  }
  if (!in_rhs.empty()) rhs = std::make_unique<FaultyRhs>(std::move(rhs), std::move(in_rhs));
  if (throw_fault) law = std::make_unique<ThrowingLaw>(std::move(law), throw_fault->at_s);
}

}  // namespace wtsim::sim
