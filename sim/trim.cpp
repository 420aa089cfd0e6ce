#include "sim/trim.hpp"

#include <kinsol/kinsol.h>
#include <kinsol/kinsol_ls.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "sim/sundials.hpp"

namespace wtsim::sim {

namespace {

using models::PlantState;
namespace sx = models::sx;
constexpr int kUnknowns = 9;

struct TrimProblem {
  const Scenario* sc;
  double wind;
  PlantState state_of(const double* u) const {
    PlantState x = PlantState::Zero();
    for (int i = 0; i < 3; ++i) x(sx::p + i) = u[i];
    const Eigen::Vector4d q = models::quaternion_from_euler(u[3], u[4], u[5]);
    for (int i = 0; i < 4; ++i) x(sx::q + i) = q(i);
    for (int i = 0; i < 3; ++i) x(sx::d + i) = u[6 + i];
    return x;
  }
  models::PlantInputs inputs_of(const double* u) const {
    models::PlantInputs in;
    in.wind_mps = wind;
    in.surface_cmd = Eigen::Vector3d(u[6], u[7], u[8]);
    return in;
  }
};

int trim_residual(N_Vector uv, N_Vector fv, void* user) {
  const auto& P = *static_cast<const TrimProblem*>(user);
  const double* u = N_VGetArrayPointer(uv);
  double* f = N_VGetArrayPointer(fv);
  const PlantState x = P.state_of(u);
  double xdot[sx::kSize];
  models::plant_derivatives(P.sc->plant, 0.0, x.data(), P.inputs_of(u), xdot);
  for (int i = 0; i < 3; ++i) f[i] = xdot[sx::v + i];      // force balance [m/s^2]
  for (int i = 0; i < 3; ++i) f[3 + i] = xdot[sx::w + i];  // moment balance [rad/s^2]
  // The engaged law's steady state (the SAS: z = z_ref, y = y_ref, ψ = ψ_ref).
  const Eigen::Vector3d c = P.sc->law->trim_conditions(Eigen::Vector3d(u[0], u[1], u[2]),
                                                       Eigen::Vector3d(u[3], u[4], u[5]));
  for (int i = 0; i < 3; ++i) f[6 + i] = c(i);
  for (int i = 0; i < kUnknowns; ++i)
    if (!std::isfinite(f[i])) return 1;  // recoverable: KINSOL shortens the step
  return 0;
}

std::string take_name(char* s) {
  std::string out = s ? s : "UNKNOWN_FLAG";
  std::free(s);
  return out;
}

}  // namespace

TrimResult trim(const Scenario& sc, double wind) {
  if (sc.plant.cables.empty())
    throw std::invalid_argument("no trim for a free body (cables: {}): it has no equilibrium; start it from "
                                "initial_state.from: given");
  const auto& af = sc.plant.airframe;
  const auto& d = sc.plant.aero.d;
  TrimProblem prob{&sc, wind};

  // Initial guess from the lift and pitch-moment equations alone:
  // W = q̄S (CL0 + CLα α) ⇒ α0; Cm0 + Cmα α0 + Cmδe δe0 = 0 ⇒ δe0.
  const double qS = 0.5 * sc.plant.aero.air_density_kg_m3 * wind * wind * af.area_m2;
  const double W = af.mass_kg * sc.plant.gravity_T.z();
  double a0 = d.CL_alpha != 0 && qS > 0 ? (W / qS - d.CL0) / d.CL_alpha : 0.0;
  a0 = std::clamp(a0, -0.5, 0.5);
  double de0 = d.Cm_de != 0 ? -(d.Cm0 + d.Cm_alpha * a0) / d.Cm_de : 0.0;
  de0 = std::clamp(de0, -sc.plant.actuators[0].limit, sc.plant.actuators[0].limit);

  Context ctx;
  Vector u(kUnknowns, ctx), scale(kUnknowns, ctx);
  double* u0 = u.data();
  std::fill(u0, u0 + kUnknowns, 0.0);
  u0[4] = a0;
  u0[6] = de0;
  std::fill(scale.data(), scale.data() + kUnknowns, 1.0);

  void* mem = KINCreate(ctx.get());
  if (!mem) throw SolverError("KINCreate", "KINCreate failed");
  struct Free { void* m; ~Free() { KINFree(&m); } } guard{mem};
  std::string message;  // KINSOL's last error text
  auto check = [&](int flag, const char* call) {
    if (flag >= 0) return;
    const std::string name = take_name(KINGetReturnFlagName(flag));
    throw SolverError(name, std::string("trim at ") + std::to_string(wind) + " m/s: " + call +
                                " returned " + name + (message.empty() ? "" : " (" + message + ")"));
  };
  check(KINSetErrHandlerFn(mem, keep_solver_message, &message), "KINSetErrHandlerFn");
  DenseMatrix J = make_dense_matrix(kUnknowns, ctx);
  LinearSolver ls = make_dense_solver(u, J, ctx);
  check(KINInit(mem, trim_residual, u.get()), "KINInit");
  check(KINSetUserData(mem, &prob), "KINSetUserData");
  check(KINSetLinearSolver(mem, ls.get(), J.get()), "KINSetLinearSolver");
  check(KINSetFuncNormTol(mem, sc.trim.tolerance), "KINSetFuncNormTol");
  check(KINSetScaledStepTol(mem, 1e-14), "KINSetScaledStepTol");
  check(KINSetNumMaxIters(mem, sc.trim.max_iterations), "KINSetNumMaxIters");
  check(KINSetMaxSetupCalls(mem, 1), "KINSetMaxSetupCalls");  // fresh Jacobian each iteration
  check(KINSol(mem, u.get(), KIN_LINESEARCH, scale.get(), scale.get()), "KINSol");

  TrimResult r;
  r.wind_mps = wind;
  KINGetNumNonlinSolvIters(mem, &r.iterations);
  r.x = prob.state_of(u0);
  double xdot[sx::kSize];
  models::PlantOutputs out;
  models::plant_derivatives(sc.plant, 0.0, r.x.data(), prob.inputs_of(u0), xdot, &out);
  r.residual_max = 0;
  for (double v : xdot) r.residual_max = std::max(r.residual_max, std::fabs(v));
  r.alpha = out.air.alpha;
  r.beta = out.air.beta;
  r.euler = Eigen::Vector3d(u0[3], u0[4], u0[5]);
  r.surfaces = Eigen::Vector3d(u0[6], u0[7], u0[8]);
  for (const auto& c : out.cables) r.tensions_N.push_back(c.tension_N);
  if (!(r.residual_max < 1e-6) || !std::isfinite(r.residual_max))
    throw SolverError("KIN_NOT_CONVERGED", "trim at " + std::to_string(wind) +
                                               " m/s did not converge: residual " + std::to_string(r.residual_max));
  for (int i = 0; i < 3; ++i)
    if (std::fabs(r.surfaces(i)) > sc.plant.actuators[i].limit)
      throw SolverError("TRIM_OUT_OF_LIMITS", "trim at " + std::to_string(wind) +
                        " m/s needs a surface deflection beyond its limit");
  return r;
}

}  // namespace wtsim::sim
