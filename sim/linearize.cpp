#include "sim/linearize.hpp"

#include <cmath>

#include "models/sensors/suite.hpp"

namespace wtsim::sim {

namespace {

namespace sx = models::sx;
constexpr int kN = 15, kM = 3, kP = 9;

/// Full plant state from the trim state and a minimal perturbation.
models::PlantState compose(const models::PlantState& x0, const Eigen::VectorXd& dx) {
  models::PlantState x = x0;
  for (int i = 0; i < 3; ++i) { x(sx::p + i) += dx(i); x(sx::v + i) += dx(3 + i); }
  const Eigen::Quaterniond q0(x0(sx::q), x0(sx::q + 1), x0(sx::q + 2), x0(sx::q + 3));
  const Eigen::Vector3d th = dx.segment<3>(6);
  const double a = th.norm();
  const Eigen::Quaterniond dq = a > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(a, th / a)) : Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q = q0 * dq;  // body-axis perturbation
  x(sx::q) = q.w(); x(sx::q + 1) = q.x(); x(sx::q + 2) = q.y(); x(sx::q + 3) = q.z();
  for (int i = 0; i < 3; ++i) { x(sx::w + i) += dx(9 + i); x(sx::d + i) += dx(12 + i); }
  return x;
}

/// Minimal-state derivative f(dx, du, g) with a gust velocity g [m/s, T] and the nine outputs
/// h(dx) (p, q, r, φ, θ, ψ, x, y, z); the full state and the plant's outputs for what a caller adds.
void eval_core(const Scenario& sc, const TrimResult& tr, const Eigen::VectorXd& dx, const Eigen::Vector3d& du,
               const Eigen::Vector3d& g, Eigen::VectorXd& f, Eigen::VectorXd& h, models::PlantState& x,
               models::PlantOutputs& po) {
  x = compose(tr.x, dx);
  models::PlantInputs in;
  in.wind_mps = tr.wind_mps;
  in.surface_cmd = tr.surfaces + du;
  in.gust_T = g;
  double xd[sx::kSize];
  models::plant_derivatives(sc.plant, 0.0, x.data(), in, xd, &po);
  f.resize(kN);
  for (int i = 0; i < 3; ++i) { f(i) = xd[sx::p + i]; f(3 + i) = xd[sx::v + i]; }
  // d(δθ)/dt = ω to first order about ω = 0 (the trim is at rest).
  for (int i = 0; i < 3; ++i) f(6 + i) = x(sx::w + i);
  for (int i = 0; i < 3; ++i) { f(9 + i) = xd[sx::w + i]; f(12 + i) = xd[sx::d + i]; }
  const Eigen::Vector3d eu = models::euler_321(po.R_TB);
  h.resize(kP);
  h << x(sx::w), x(sx::w + 1), x(sx::w + 2), eu(0), eu(1), eu(2), x(0), x(1), x(2);
}

/// Minimal-state derivative f(dx, du) and outputs h(dx), in still air.
void eval(const Scenario& sc, const TrimResult& tr, const Eigen::VectorXd& dx, const Eigen::Vector3d& du,
          Eigen::VectorXd& f, Eigen::VectorXd& h) {
  models::PlantState x;
  models::PlantOutputs po;
  eval_core(sc, tr, dx, du, Eigen::Vector3d::Zero(), f, h, x, po);
}

/// eval() with a gust input and the specific force at r_acc appended to the outputs.
void eval_gust(const Scenario& sc, const TrimResult& tr, const Eigen::VectorXd& dx, const Eigen::Vector3d& du,
               const Eigen::Vector3d& g, const Eigen::Vector3d& r_acc, Eigen::VectorXd& f, Eigen::VectorXd& h) {
  models::PlantState x;
  models::PlantOutputs po;
  Eigen::VectorXd h9;
  eval_core(sc, tr, dx, du, g, f, h9, x, po);
  const Eigen::Vector3d w(x(sx::w), x(sx::w + 1), x(sx::w + 2));
  h.resize(kP + 3);
  h << h9, models::specific_force_at(po.specific_force_B, w, po.w_dot_B, r_acc);
}

}  // namespace

GustLinearModel linearize_with_gusts(const Scenario& sc, const TrimResult& tr, const Eigen::Vector3d& r_acc) {
  GustLinearModel m;
  m.A.resize(kN, kN); m.B.resize(kN, kM); m.G.resize(kN, 3); m.C.resize(kP + 3, kN); m.Dg.resize(kP + 3, 3);
  Eigen::VectorXd fp, fm, hp, hm;
  const Eigen::Vector3d z3 = Eigen::Vector3d::Zero();
  const double hs = 1e-3;  // as linearize(): small against the motion, large against rounding
  for (int j = 0; j < kN; ++j) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(kN);
    d(j) = hs;
    eval_gust(sc, tr, d, z3, z3, r_acc, fp, hp);
    d(j) = -hs;
    eval_gust(sc, tr, d, z3, z3, r_acc, fm, hm);
    m.A.col(j) = (fp - fm) / (2 * hs);
    m.C.col(j) = (hp - hm) / (2 * hs);
  }
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d u = z3;
    u(j) = hs;
    eval_gust(sc, tr, Eigen::VectorXd::Zero(kN), u, z3, r_acc, fp, hp);
    eval_gust(sc, tr, Eigen::VectorXd::Zero(kN), -u, z3, r_acc, fm, hm);
    m.B.col(j) = (fp - fm) / (2 * hs);
    eval_gust(sc, tr, Eigen::VectorXd::Zero(kN), z3, u, r_acc, fp, hp);
    eval_gust(sc, tr, Eigen::VectorXd::Zero(kN), z3, -u, r_acc, fm, hm);
    m.G.col(j) = (fp - fm) / (2 * hs);
    m.Dg.col(j) = (hp - hm) / (2 * hs);
  }
  return m;
}

LinearModel linearize(const Scenario& sc, const TrimResult& tr) {
  LinearModel lm;
  lm.states = {"x", "y", "z", "vx", "vy", "vz", "dphi_B", "dtheta_B", "dpsi_B", "p", "q", "r", "de", "da", "dr"};
  lm.inputs = {"de_cmd", "da_cmd", "dr_cmd"};
  lm.outputs = {"p", "q", "r", "phi", "theta", "psi", "x", "y", "z"};
  auto jac = [&](double scale, Eigen::MatrixXd& A, Eigen::MatrixXd& B, Eigen::MatrixXd& C, Eigen::MatrixXd& D) {
    A.resize(kN, kN); B.resize(kN, kM); C.resize(kP, kN); D.resize(kP, kM);
    Eigen::VectorXd fp, fm, hp, hm;
    // Steps: 1 mm, 1 mm/s, 1 mrad, 1 mrad/s, 1 mrad (times scale): small against the motion,
    // large against rounding of quantities of order 1-100.
    const double step[kN] = {1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
    for (int j = 0; j < kN; ++j) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(kN);
      const double hs = step[j] * scale;
      d(j) = hs;
      eval(sc, tr, d, Eigen::Vector3d::Zero(), fp, hp);
      d(j) = -hs;
      eval(sc, tr, d, Eigen::Vector3d::Zero(), fm, hm);
      A.col(j) = (fp - fm) / (2 * hs);
      C.col(j) = (hp - hm) / (2 * hs);
    }
    for (int j = 0; j < kM; ++j) {
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      const double hs = 1e-3 * scale;
      u(j) = hs;
      eval(sc, tr, Eigen::VectorXd::Zero(kN), u, fp, hp);
      u(j) = -hs;
      eval(sc, tr, Eigen::VectorXd::Zero(kN), u, fm, hm);
      B.col(j) = (fp - fm) / (2 * hs);
      D.col(j) = (hp - hm) / (2 * hs);
    }
  };
  Eigen::MatrixXd A2, B2, C2, D2;
  jac(1.0, lm.A, lm.B, lm.C, lm.D);
  jac(0.5, A2, B2, C2, D2);
  lm.max_step_disagreement = (lm.A - A2).cwiseAbs().maxCoeff() / std::max(1.0, lm.A.cwiseAbs().maxCoeff());
  return lm;
}

Eigen::MatrixXd closed_loop_sas(const Scenario& sc, const LinearModel& lm) {
  // δcmd = K_y y + K_i (∫z, ∫y), the law with its limits inactive.
  const controllers::LinearGains g = sc.law->linear_gains();
  const Eigen::MatrixXd &Ky = g.Ky, &Ki = g.Ki;
  // An integrator with zero gain feeds nothing back: it is left out rather than reported as a
  // neutral mode of the closed loop.
  std::vector<int> ints;  // 0: ∫z, 1: ∫y
  if (g.integrates[0]) ints.push_back(0);
  if (g.integrates[1]) ints.push_back(1);
  const int ni = static_cast<int>(ints.size());
  Eigen::MatrixXd Acl = Eigen::MatrixXd::Zero(kN + ni, kN + ni);
  Acl.topLeftCorner(kN, kN) = lm.A + lm.B * Ky * lm.C;
  for (int k = 0; k < ni; ++k) {
    Acl.block(0, kN + k, kN, 1) = lm.B * Ki.col(ints[k]);
    Acl.block(kN + k, 0, 1, kN) = lm.C.row(ints[k] == 0 ? 8 : 7);  // ∫z' = z, ∫y' = y
  }
  return Acl;
}

}  // namespace wtsim::sim
