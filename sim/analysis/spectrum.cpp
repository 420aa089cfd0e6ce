#include "sim/analysis/spectrum.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <stdexcept>

namespace wtsim::sim {

namespace {

using cd = std::complex<double>;

/// The eigenvalues of [a b; c d]: m ± √(p² + bc), m = (a + d)/2, p = (a − d)/2, the root's terms
/// divided by the largest of |p|, |b|, |c| against overflow. A real pair takes the root of the
/// larger magnitude without cancellation, λ₁ = m + sign(m)·√(p² + bc), and the other from the
/// determinant, λ₂ = (ad − bc)/λ₁.
void two_by_two(double a, double b, double c, double d, cd& first, cd& second) {
  const double m = 0.5 * (a + d), p = 0.5 * (a - d);
  const double big = std::max({std::fabs(p), std::fabs(b), std::fabs(c)});
  if (big == 0) {
    first = second = cd(d, 0);
    return;
  }
  const double p0 = p / big, q = p0 * p0 + (b / big) * (c / big);
  if (q >= 0) {
    const double l1 = m + std::copysign(big * std::sqrt(q), m);
    first = cd(l1, 0);
    second = cd(l1 != 0 ? std::fma(a, d, -b * c) / l1 : m, 0);
    return;
  }
  const double y = big * std::sqrt(-q);
  first = cd(m, y);
  second = cd(m, -y);
}

}  // namespace

Eigen::VectorXcd hessenberg_eigenvalues(Eigen::MatrixXd H) {
  const Eigen::Index n = H.rows();
  if (H.cols() != n) throw std::runtime_error("hessenberg_eigenvalues: the matrix is not square");
  Eigen::VectorXcd out(n);
  double norm = 0;  // the largest element of the Hessenberg part: the split test's fallback scale
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i <= std::min(j + 1, n - 1); ++i) {
      if (!std::isfinite(H(i, j))) throw std::runtime_error("hessenberg_eigenvalues: the matrix is not finite");
      norm = std::max(norm, std::fabs(H(i, j)));
    }
  const double eps = std::numeric_limits<double>::epsilon(), tiny = std::numeric_limits<double>::min();
  const long max_steps = 30 * std::max<long>(10, n);
  long steps = 0;  // Francis steps since the last split
  for (Eigen::Index hi = n - 1; hi >= 0;) {
    // The unreduced block [l, hi]: a subdiagonal element below rounding of its neighbours splits.
    Eigen::Index l = hi;
    for (; l > 0; --l) {
      double s = std::fabs(H(l - 1, l - 1)) + std::fabs(H(l, l));
      if (s == 0) s = norm;
      if (std::fabs(H(l, l - 1)) <= eps * s || std::fabs(H(l, l - 1)) < tiny) {
        H(l, l - 1) = 0;
        break;
      }
    }
    if (l == hi) {
      out(hi) = cd(H(hi, hi), 0);
      --hi;
      steps = 0;
      continue;
    }
    if (l == hi - 1) {
      two_by_two(H(l, l), H(l, hi), H(hi, l), H(hi, hi), out(l), out(hi));
      hi -= 2;
      steps = 0;
      continue;
    }
    if (++steps > max_steps)
      throw std::runtime_error("hessenberg_eigenvalues: the QR iteration did not converge");
    // The two shifts as their sum s and product t: the trailing 2×2 block's eigenvalues, or every
    // tenth step the ad hoc pair h ± i·(0.4375)^½·w, h = H(hi, hi) + 0.75 w, w the last two
    // subdiagonal magnitudes (dlahqr's exceptional shift).
    double s, t;
    if (steps % 10 == 0) {
      const double w = std::fabs(H(hi, hi - 1)) + std::fabs(H(hi - 1, hi - 2));
      const double h = H(hi, hi) + 0.75 * w;
      s = 2 * h;
      t = h * h + 0.4375 * w * w;
    } else {
      s = H(hi - 1, hi - 1) + H(hi, hi);
      t = H(hi - 1, hi - 1) * H(hi, hi) - H(hi - 1, hi) * H(hi, hi - 1);
    }
    // The first column of (H − σ₁)(H − σ₂) over the block, three nonzero elements, scaled.
    double x = H(l, l) * H(l, l) + H(l, l + 1) * H(l + 1, l) - s * H(l, l) + t;
    double y = H(l + 1, l) * (H(l, l) + H(l + 1, l + 1) - s);
    double z = H(l + 1, l) * H(l + 2, l + 1);
    // The bulge chased down the block by reflectors P_k = I − τ v vᵀ, v = (1, v₁, v₂), over rows
    // k … k + 2 (the last one over two rows): from the left on the block's columns k … hi, from
    // the right on its rows l … min(k + 3, hi).
    for (Eigen::Index k = l; k < hi; ++k) {
      const bool three = k + 2 <= hi;
      if (k > l) {
        x = H(k, k - 1);
        y = H(k + 1, k - 1);
        z = three ? H(k + 2, k - 1) : 0.0;
      }
      const double scale = std::fabs(x) + std::fabs(y) + std::fabs(z);
      if (scale == 0) continue;  // nothing to chase at this row
      x /= scale;
      y /= scale;
      z /= scale;
      const double beta = -std::copysign(std::sqrt(x * x + y * y + z * z), x);
      const double tau = (beta - x) / beta, v1 = y / (x - beta), v2 = z / (x - beta);
      if (k > l) {
        H(k, k - 1) = beta * scale;
        H(k + 1, k - 1) = 0;
        if (three) H(k + 2, k - 1) = 0;
      }
      for (Eigen::Index j = k; j <= hi; ++j) {
        double sum = H(k, j) + v1 * H(k + 1, j);
        if (three) sum += v2 * H(k + 2, j);
        sum *= tau;
        H(k, j) -= sum;
        H(k + 1, j) -= sum * v1;
        if (three) H(k + 2, j) -= sum * v2;
      }
      for (Eigen::Index i = l; i <= std::min(k + 3, hi); ++i) {
        double sum = H(i, k) + v1 * H(i, k + 1);
        if (three) sum += v2 * H(i, k + 2);
        sum *= tau;
        H(i, k) -= sum;
        H(i, k + 1) -= sum * v1;
        if (three) H(i, k + 2) -= sum * v2;
      }
    }
  }
  return out;
}

std::vector<std::vector<int>> coupled_blocks(const Eigen::MatrixXd& R) {
  const int n = static_cast<int>(R.rows());
  std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0), stack;
  std::vector<char> on_stack(static_cast<std::size_t>(n), 0);
  std::vector<std::vector<int>> emitted;
  int next = 0;
  // Depth first; the depth is at most n (a few dozen states here).
  std::function<void(int)> visit = [&](int a) {
    const auto ua = static_cast<std::size_t>(a);
    index[ua] = low[ua] = next++;
    stack.push_back(a);
    on_stack[ua] = 1;
    for (int b = 0; b < n; ++b) {
      if (R(a, b) == 0.0) continue;
      const auto ub = static_cast<std::size_t>(b);
      if (index[ub] < 0) {
        visit(b);
        low[ua] = std::min(low[ua], low[ub]);
      } else if (on_stack[ub]) {
        low[ua] = std::min(low[ua], index[ub]);
      }
    }
    if (low[ua] != index[ua]) return;  // not the root of its component
    std::vector<int>& c = emitted.emplace_back();
    for (int b = -1; b != a;) {
      b = stack.back();
      stack.pop_back();
      on_stack[static_cast<std::size_t>(b)] = 0;
      c.push_back(b);
    }
    std::sort(c.begin(), c.end());
  };
  for (int a = 0; a < n; ++a)
    if (index[static_cast<std::size_t>(a)] < 0) visit(a);
  std::reverse(emitted.begin(), emitted.end());
  return emitted;
}

BlockSpectrum::BlockSpectrum(const Eigen::MatrixXd& R) : R_(R) {
  const Eigen::Index n = R_.rows();
  if (R_.cols() != n) throw std::runtime_error("the matrix is not square");
  if (!R_.allFinite()) throw std::runtime_error("the matrix is not finite");
  values_ = Eigen::VectorXcd::Zero(n);
  owner_.assign(static_cast<std::size_t>(n), 0);
  Eigen::Index at = 0;
  for (std::vector<int>& states : coupled_blocks(R_)) {
    Block& b = blocks_.emplace_back();
    b.states = std::move(states);
    b.first = at;
    const auto m = static_cast<Eigen::Index>(b.states.size());
    Eigen::MatrixXd B(m, m);
    for (Eigen::Index r = 0; r < m; ++r)
      for (Eigen::Index c = 0; c < m; ++c) B(r, c) = R_(b.states[static_cast<std::size_t>(r)], b.states[static_cast<std::size_t>(c)]);
    b.scale = B.cwiseAbs().maxCoeff();
    if (m == 1) {
      values_(at) = B(0, 0);
    } else if (b.scale >= std::numeric_limits<double>::min()) {
      b.hess.compute(B / b.scale);
      b.H = b.hess.matrixH();
      b.tiny = std::numeric_limits<double>::epsilon() * std::max(1.0, b.H.cwiseAbs().maxCoeff());
      values_.segment(at, m) = hessenberg_eigenvalues(b.H) * b.scale;
    }
    for (Eigen::Index k = 0; k < m; ++k) owner_[static_cast<std::size_t>(at + k)] = blocks_.size() - 1;
    at += m;
  }
}

Eigen::VectorXcd BlockSpectrum::vector(Eigen::Index i) const {
  const Eigen::Index n = R_.rows();
  const cd lambda = values_(i);
  const std::size_t K = owner_[static_cast<std::size_t>(i)];
  Eigen::VectorXcd v = Eigen::VectorXcd::Zero(n);
  const Block& own = blocks_[K];
  const Eigen::VectorXcd y = block_vector(own, i - own.first, lambda);
  for (std::size_t k = 0; k < own.states.size(); ++k) v(own.states[k]) = y(static_cast<Eigen::Index>(k));
  for (std::size_t I = K; I-- > 0;) {
    const Block& b = blocks_[I];
    const auto m = static_cast<Eigen::Index>(b.states.size());
    Eigen::VectorXcd rhs(m);
    for (Eigen::Index r = 0; r < m; ++r) {
      cd sum = 0;
      for (Eigen::Index c = 0; c < n; ++c)
        if (v(c) != 0.0) sum += R_(b.states[static_cast<std::size_t>(r)], c) * v(c);
      rhs(r) = -sum;
    }
    if (rhs.isZero(0)) continue;
    Eigen::MatrixXcd A(m, m);
    for (Eigen::Index r = 0; r < m; ++r)
      for (Eigen::Index c = 0; c < m; ++c) A(r, c) = R_(b.states[static_cast<std::size_t>(r)], b.states[static_cast<std::size_t>(c)]);
    A.diagonal().array() -= lambda;
    Eigen::VectorXcd x = A.partialPivLu().solve(rhs);
    if (!x.allFinite()) {
      A.diagonal().array() -= std::numeric_limits<double>::epsilon() * std::max(1.0, b.scale);
      x = A.partialPivLu().solve(rhs);
    }
    for (Eigen::Index r = 0; r < m; ++r) v(b.states[static_cast<std::size_t>(r)]) = x(r);
  }
  return v;
}

Eigen::VectorXcd BlockSpectrum::block_vector(const Block& f, Eigen::Index j, const cd& lambda) {
  const auto n = static_cast<Eigen::Index>(f.states.size());
  if (n == 1 || !(f.scale >= std::numeric_limits<double>::min())) return Eigen::VectorXcd::Unit(n, j);
  const Eigen::MatrixXd& H = f.H;
  Eigen::MatrixXcd A = H.cast<cd>();
  A.diagonal().array() -= lambda / f.scale;
  // LU with partial pivoting between neighbouring rows (H has one subdiagonal); an exactly
  // zero pivot (λ exact to rounding) replaced by the rounding of H's elements.
  const double tiny = f.tiny;
  std::vector<char> swap(static_cast<std::size_t>(n), 0);
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (std::abs(A(k + 1, k)) > std::abs(A(k, k))) {
      A.row(k).tail(n - k).swap(A.row(k + 1).tail(n - k));
      swap[static_cast<std::size_t>(k)] = 1;
    }
    if (A(k, k) == 0.0) A(k, k) = tiny;
    const cd l = A(k + 1, k) / A(k, k);
    A(k + 1, k) = l;
    A.row(k + 1).tail(n - k - 1) -= l * A.row(k).tail(n - k - 1);
  }
  if (A(n - 1, n - 1) == 0.0) A(n - 1, n - 1) = tiny;
  Eigen::VectorXcd y = Eigen::VectorXcd::Ones(n);
  for (int it = 0; it < 2; ++it) {
    for (Eigen::Index k = 0; k + 1 < n; ++k) {  // the row swaps and L
      if (swap[static_cast<std::size_t>(k)]) std::swap(y(k), y(k + 1));
      y(k + 1) -= A(k + 1, k) * y(k);
    }
    for (Eigen::Index k = n - 1; k >= 0; --k) {  // U
      cd sum = y(k);
      for (Eigen::Index c = k + 1; c < n; ++c) sum -= A(k, c) * y(c);
      y(k) = sum / A(k, k);
    }
    y /= y.norm();
  }
  // Q y, Q = H_0 ⋯ H_(n−2) with H_k = I − τ_k w wᵀ, w = (0, …, 0, 1, the packed column k below
  // row k + 1): Eigen's HouseholderSequence of the decomposition, applied here in one pass to
  // the complex y instead of twice to its parts (its per-reflector blocks cost more than the
  // arithmetic at these sizes).
  const Eigen::MatrixXd& P = f.hess.packedMatrix();
  const Eigen::VectorXd& tau = f.hess.householderCoefficients();
  for (Eigen::Index k = n - 2; k >= 0; --k) {
    cd s = y(k + 1);
    for (Eigen::Index r = k + 2; r < n; ++r) s += P(r, k) * y(r);
    s *= tau(k);
    y(k + 1) -= s;
    for (Eigen::Index r = k + 2; r < n; ++r) y(r) -= s * P(r, k);
  }
  return y;
}

}  // namespace wtsim::sim
