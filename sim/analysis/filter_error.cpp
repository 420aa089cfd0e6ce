#include "sim/analysis/filter_error.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wtsim::sim {

using Eigen::MatrixXd;
using Eigen::VectorXd;

FilterErrorModel pool_records(std::vector<FilterErrorModel> records) {
  if (records.empty()) throw std::invalid_argument("pool_records: no record");
  for (const FilterErrorModel& r : records)
    if (r.n_outputs != records.front().n_outputs || r.Q.rows() != records.front().Q.rows() ||
        r.Q_equation.rows() != records.front().Q_equation.rows())
      throw std::invalid_argument("pool_records: records of different outputs or states");
  FilterErrorModel m;
  m.n_outputs = records.front().n_outputs;
  m.Q = records.front().Q;
  m.Q_equation = records.front().Q_equation;
  m.linearise = records.front().linearise;
  // Each record's innovations from its own filter run; stacked, the sums over samples in
  // fit_filter_error (b_j, SᵀB̂⁻¹S, the gradient) are the sums over the records.
  m.predict = [recs = std::move(records)](const VectorXd& theta, const MatrixXd& K) {
    std::vector<VectorXd> parts;
    long n = 0;
    for (const FilterErrorModel& r : recs) {
      parts.push_back(r.predict(theta, K));
      n += parts.back().size();
    }
    VectorXd y(n);
    long at = 0;
    for (const VectorXd& v : parts) {
      y.segment(at, v.size()) = v;
      at += v.size();
    }
    return y;
  };
  return m;
}

MatrixXd discrete_process_noise(const MatrixXd& A, const MatrixXd& W, double h) {
  const long n = A.rows();
  MatrixXd M = MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -A * h;
  M.topRightCorner(n, n) = W * h;
  M.bottomRightCorner(n, n) = A.transpose() * h;
  const MatrixXd F = M.exp();
  const MatrixXd Q = F.bottomRightCorner(n, n).transpose() * F.topRightCorner(n, n);
  return 0.5 * (Q + Q.transpose());
}

MatrixXd steady_state_gain(const MatrixXd& Phi, const MatrixXd& C, const MatrixXd& Q, const MatrixXd& R, MatrixXd& CPC,
                           RiccatiStop stop) {
  MatrixXd P = Q, K;
  const long ny = C.rows();
  const MatrixXd I = MatrixXd::Identity(ny, ny);
  for (int it = 0; it < stop.max_iterations; ++it) {
    const MatrixXd B = C * P * C.transpose() + R;
    K = P * C.transpose() * B.ldlt().solve(I);
    MatrixXd Pn = Phi * (P - K * C * P) * Phi.transpose() + Q;
    Pn = 0.5 * (Pn + Pn.transpose());
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = Pn;
    if (change <= stop.relative * std::max(1e-300, P.cwiseAbs().maxCoeff())) break;
  }
  const MatrixXd B = C * P * C.transpose() + R;
  K = P * C.transpose() * B.ldlt().solve(I);
  CPC = C * P * C.transpose();
  return K;
}

MatrixXd forward_difference_information(const std::function<VectorXd(const VectorXd&)>& predict,
                                        const VectorXd& theta, const VectorXd& y, const VectorXd& w, int ny,
                                        MatrixXd& S, MatrixXd& WS) {
  for (Eigen::Index j = 0; j < theta.size(); ++j) {
    VectorXd th = theta;
    const double step = 1e-4 * std::max(std::fabs(theta(j)), 0.01);
    th(j) += step;
    S.col(j) = (predict(th) - y) / step;
  }
  for (Eigen::Index i = 0; i < y.size() / ny; ++i)
    WS.middleRows(i * ny, ny) = w.asDiagonal() * S.middleRows(i * ny, ny);
  return S.transpose() * WS;
}

bool levenberg_marquardt_step(const MatrixXd& M, const VectorXd& g, VectorXd& theta, double& J, double& lambda,
                              const std::function<double(const VectorXd&)>& cost) {
  for (int tries = 0; tries < 8; ++tries) {
    MatrixXd Md = M;
    for (Eigen::Index j = 0; j < M.rows(); ++j) Md(j, j) *= 1 + lambda;
    const VectorXd th = theta + Md.ldlt().solve(g);
    const double Jn = cost(th);
    if (Jn < J) {
      theta = th;
      J = Jn;
      lambda = std::max(lambda / 10, 1e-9);
      return true;
    }
    lambda *= 10;
  }
  return false;
}

FilterErrorFit fit_filter_error(const FilterErrorModel& m, const VectorXd& z, const VectorXd& theta0,
                                const std::vector<double>& scales, int max_iterations,
                                const std::vector<double>& equation_scales) {
  const long ny = m.n_outputs, N = z.size() / ny, p = theta0.size();
  auto variances = [&](const VectorXd& v) {
    VectorXd b(ny);
    for (long j = 0; j < ny; ++j) {
      double s = 0;
      for (long i = 0; i < N; ++i) s += v(i * ny + j) * v(i * ny + j);
      b(j) = std::max(s / double(N), 1e-30);
    }
    return b;
  };
  auto cost = [&](const VectorXd& v) {
    if (!v.allFinite()) return std::numeric_limits<double>::infinity();
    const VectorXd b = variances(v);
    double J = 0;
    for (long j = 0; j < ny; ++j) J += 0.5 * double(N) * std::log(b(j));
    return J;
  };
  FilterErrorFit f;
  MatrixXd R = MatrixXd::Zero(ny, ny), K;
  double scale = 1, equation = 0;
  // R and K at θ: a few passes of R = diag(B̂ − C P Cᵀ) from the innovations of the current gain.
  auto update_gain = [&](const VectorXd& th) {
    MatrixXd Phi, C, CPC;
    m.linearise(th, Phi, C);
    MatrixXd Q = scale * scale * m.Q;
    if (equation != 0) Q += equation * equation * m.Q_equation;
    if (R.isZero()) K = MatrixXd::Zero(Phi.rows(), ny);
    for (int pass = 0; pass < 4; ++pass) {
      const VectorXd b = variances(z - m.predict(th, K));
      if (pass == 0 && R.isZero()) R = b.asDiagonal();
      K = steady_state_gain(Phi, C, Q, R, CPC);
      const VectorXd bn = variances(z - m.predict(th, K));
      for (long j = 0; j < ny; ++j) R(j, j) = std::max(bn(j) - CPC(j, j), 0.01 * bn(j));
    }
    K = steady_state_gain(Phi, C, Q, R, CPC);
  };
  // The intensities by maximum likelihood over the candidate pairs at θ (R and K re-estimated
  // for each); the pair of the largest likelihood at θ0 starts the fit, and after each fit the
  // pairs are compared again at its estimate: a start far from the truth leaves model error in the
  // innovations, which more process noise would track, so a pair chosen there alone is too noisy.
  // The fit is repeated from its own estimate until the pair stays (at most kRounds fits).
  const std::vector<double> es = equation_scales.empty() || m.Q_equation.size() == 0 ? std::vector<double>{0.0}
                                                                                     : equation_scales;
  auto select = [&](const VectorXd& th) {
    double best = std::numeric_limits<double>::infinity(), best_scale = scales.empty() ? 1.0 : scales.front();
    double best_equation = es.front();
    for (const double sc : scales)
      for (const double e : es) {
        scale = sc;
        equation = e;
        R.setZero();
        update_gain(th);
        const double Jc = cost(z - m.predict(th, K));
        if (Jc < best) { best = Jc; best_scale = sc; best_equation = e; }
      }
    scale = best_scale;
    equation = best_equation;
    R.setZero();
    update_gain(th);
  };
  VectorXd theta = theta0;
  select(theta);
  VectorXd y = m.predict(theta, K);
  VectorXd v = z - y;
  if (!v.allFinite()) v = VectorXd::Constant(v.size(), 1e3);
  VectorXd w = variances(v).cwiseInverse();
  double J = cost(v);
  MatrixXd S(N * ny, p), WS(N * ny, p);
  auto information = [&]() -> MatrixXd {
    return forward_difference_information([&](const VectorXd& th) { return m.predict(th, K); }, theta, y, w,
                                          static_cast<int>(ny), S, WS);
  };
  constexpr int kRounds = 4;
  for (int round = 0; round < kRounds; ++round) {
    double lambda = 1e-3;
    for (int it = 0; it < max_iterations; ++it) {
      ++f.iterations;
      const MatrixXd M = information();
      const VectorXd g = WS.transpose() * v;
      const double J0 = J;
      if (!levenberg_marquardt_step(M, g, theta, J, lambda, [&](const VectorXd& th) { return cost(z - m.predict(th, K)); }))
        break;
      const double gain = (J0 - J) / double(N * ny);
      update_gain(theta);  // R and K at the new estimate; the cost is re-taken with them
      y = m.predict(theta, K);
      v = z - y;
      w = variances(v).cwiseInverse();
      J = cost(v);
      if (gain < 1e-6) break;
    }
    if (scales.size() * es.size() <= 1) break;
    const double was_scale = scale, was_equation = equation;
    select(theta);
    y = m.predict(theta, K);
    v = z - y;
    w = variances(v).cwiseInverse();
    J = cost(v);
    if (scale == was_scale && equation == was_equation) break;
  }
  f.noise_scale = scale;
  f.equation_scale = equation;
  f.information = information();
  f.theta = theta;
  f.weighted_S = WS;
  f.innovations = v;
  f.b = w.cwiseInverse();
  f.R = R.diagonal();
  f.K = K;
  return f;
}

}  // namespace wtsim::sim
