#pragma once
// Linear model about a trim point, for stability analysis and SAS design. Minimal state (15):
//   δp_T[3], δv_T[3], δθ_B[3] (small rotation of the body from its trim attitude, body axes),
//   δω_B[3], δd[3] (surface deflections);
// inputs: the three surface commands. Outputs: what the control law reads with an ideal sensor suite,
//   p, q, r, φ, θ, ψ, x, y, z.
// Central differences with a per-state step, checked against a second step size.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {

struct LinearModel {
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> states, inputs, outputs;
  double max_step_disagreement = 0;  ///< max |J(h) − J(h/2)| over the entries, scaled
};

LinearModel linearize(const Scenario& sc, const TrimResult& tr);

/// The same plant with the turbulence velocity gust_T as a second input, for identification
/// planning: ẋ = A x + B u + G g, y = C x + Dg g, the outputs those of LinearModel followed by the
/// specific force at r_acc_B from the CM (body axes), f = f_cm + ω̇ × r + ω × (ω × r). Central
/// differences, one step size.
struct GustLinearModel {
  Eigen::MatrixXd A, B, G, C, Dg;
};
GustLinearModel linearize_with_gusts(const Scenario& sc, const TrimResult& tr, const Eigen::Vector3d& r_acc_B);

/// The continuous control law (ControlLaw::linear_gains) closed around the linear model with an
/// ideal sensor suite: states are the plant's 15 plus the law's position-loop integrators in use
/// (∫z, ∫y).
Eigen::MatrixXd closed_loop_sas(const Scenario& sc, const LinearModel& lm);

}  // namespace wtsim::sim
