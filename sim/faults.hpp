#pragma once
// Deliberate faults, for testing that a batch contains a failing run (config `faults:`,
// docs/robustness.md "Contained failures"). Each names one case; every other case flies untouched. Production code
// never branches on them: the run model (sim/run_model.hpp) asks install_faults for the case's
// scenario copy (faulted_scenario) and decorators (install_fault_decorators), which wrap the plant's right-hand side and the control law.
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace wtsim::sim {

enum class FaultKind {
  rhs_nan,          ///< the right-hand side returns NaN in `state` from `at_s` on
  rhs_error,        ///< the right-hand side reports an unrecoverable error from `at_s` on
  step_limit,       ///< the integrator may take one step per advance
  impossible_tolerance,  ///< rtol far below the double precision
  trim_fail,        ///< the trim gets one Newton iteration and a tolerance it cannot meet
  envelope,         ///< the position limit shrinks to 1 mm
  controller_throw, ///< the control law throws std::runtime_error from `at_s` on
  slow_rhs,         ///< every right-hand side evaluation also sleeps 1 ms (for run.timeout_s)
};
struct FaultParams {
  std::string case_id;
  FaultKind kind = FaultKind::rhs_nan;
  double at_s = 0;   ///< [s] when a time-dependent fault starts
  int state = 11;    ///< plant state index for rhs_nan (11 = q)
};
const char* to_string(FaultKind k);

struct Scenario;
class PlantRhs;
class ComputerLaw;

/// The scenario a case flies with its parameter faults (step_limit, impossible_tolerance,
/// trim_fail, envelope) applied; nullopt when sc.faults names none for the case.
std::optional<Scenario> faulted_scenario(const Scenario& sc, const std::string& case_id);

/// Wraps `rhs` and `law` in the time-dependent faults `faults` names for `case_id` (rhs_nan,
/// rhs_error, slow_rhs; controller_throw); leaves them alone when it names none.
void install_fault_decorators(const std::vector<FaultParams>& faults, const std::string& case_id,
                              std::unique_ptr<const PlantRhs>& rhs, std::unique_ptr<const ComputerLaw>& law);

}  // namespace wtsim::sim
