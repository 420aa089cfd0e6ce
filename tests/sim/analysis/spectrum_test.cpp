// hessenberg_eigenvalues against matrices whose eigenvalues are known by construction, against
// Eigen's EigenSolver (a second method) on random matrices, and on the cycles the standard shift
// cannot break; coupled_blocks and BlockSpectrum on permuted block triangular matrices, their
// eigenvectors by their residual.
#include "sim/analysis/spectrum.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace wtsim::sim {
namespace {

using cd = std::complex<double>;

Eigen::MatrixXd hessenberg_of(const Eigen::MatrixXd& A) {
  Eigen::MatrixXd H = Eigen::HessenbergDecomposition<Eigen::MatrixXd>(A).matrixH();
  return H;
}

/// The largest distance from each of `expected` to a distinct element of `got`, matched greedily
/// (nearest first): a permutation-free comparison of two eigenvalue lists.
double match_error(const std::vector<cd>& expected, const Eigen::VectorXcd& got) {
  std::vector<char> used(static_cast<std::size_t>(got.size()), 0);
  double worst = 0;
  for (const cd& e : expected) {
    double best = INFINITY;
    Eigen::Index at = -1;
    for (Eigen::Index i = 0; i < got.size(); ++i)
      if (!used[static_cast<std::size_t>(i)] && std::abs(got(i) - e) < best) {
        best = std::abs(got(i) - e);
        at = i;
      }
    if (at < 0) return INFINITY;
    used[static_cast<std::size_t>(at)] = 1;
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(HessenbergEigenvalues, RecoversEigenvaluesPlacedBySimilarity) {
  // A = S D S⁻¹ with D block diagonal: real eigenvalues, and 2×2 blocks [a −b; b a] whose
  // eigenvalues are a ± ib. S = I + 0.2 R (R uniform in [−1, 1]) keeps the condition number of
  // the eigenvalues near 1, so the computed ones lie within a small multiple of ε‖A‖: 1e−11
  // for ‖A‖ of order 10 allows a thousand roundings.
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<cd> want;
    const int n_real = trial % 5 + 1, n_pairs = trial % 4 + 1, n = n_real + 2 * n_pairs;
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n_real; ++i) {
      D(i, i) = 3 * u(gen);
      want.emplace_back(D(i, i), 0);
    }
    for (int p = 0; p < n_pairs; ++p) {
      const int o = n_real + 2 * p;
      const double a = 2 * u(gen), b = 0.1 + std::fabs(3 * u(gen));
      D(o, o) = D(o + 1, o + 1) = a;
      D(o, o + 1) = -b;
      D(o + 1, o) = b;
      want.emplace_back(a, b);
      want.emplace_back(a, -b);
    }
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) S(i, j) += 0.2 * u(gen);
    const Eigen::MatrixXd A = S * D * S.inverse();
    const Eigen::VectorXcd got = hessenberg_eigenvalues(hessenberg_of(A));
    ASSERT_EQ(got.size(), n);
    EXPECT_LT(match_error(want, got), 1e-11) << "trial " << trial;
  }
}

TEST(HessenbergEigenvalues, AgreesWithEigensSolverOnRandomMatrices) {
  // Random matrices of every size up to 40 (the monodromy matrices are 16 to 27): the same
  // eigenvalues as Eigen's EigenSolver to 1e−9 ‖A‖ (random matrices' eigenvalues are modestly
  // conditioned); their sum is the trace to 1e−11 ‖A‖·n; a complex pair sits at consecutive
  // positions, the positive imaginary part first.
  std::mt19937 gen(11);
  std::normal_distribution<double> g(0, 1);
  for (int n = 1; n <= 40; ++n) {
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = g(gen);
    const Eigen::VectorXcd got = hessenberg_eigenvalues(hessenberg_of(A));
    const Eigen::VectorXcd ref = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    const double scale = A.cwiseAbs().maxCoeff();
    std::vector<cd> want(ref.data(), ref.data() + ref.size());
    EXPECT_LT(match_error(want, got), 1e-9 * scale) << "n=" << n;
    EXPECT_NEAR(got.sum().real(), A.trace(), 1e-11 * scale * n) << "n=" << n;
    EXPECT_NEAR(got.sum().imag(), 0.0, 1e-11 * scale * n) << "n=" << n;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (got(i).imag() == 0) continue;
      ASSERT_GT(got(i).imag(), 0) << "n=" << n << " i=" << i;
      ASSERT_LT(i + 1, n);
      EXPECT_EQ(got(i + 1), std::conj(got(i))) << "n=" << n << " i=" << i;
      ++i;
    }
  }
}

TEST(HessenbergEigenvalues, BreaksTheCycleOfAPermutation) {
  // The cyclic shift (ones on the subdiagonal and in the top right corner) is Hessenberg and
  // orthogonal: a QR step with the standard shifts (its trailing 2×2 block's eigenvalues, both
  // zero) returns it unchanged, so only the ad hoc shifts make progress. Its eigenvalues are
  // the n-th roots of unity, well conditioned (a normal matrix): to 1e−12.
  for (int n = 3; n <= 12; ++n) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    for (int i = 1; i < n; ++i) H(i, i - 1) = 1;
    H(0, n - 1) = 1;
    std::vector<cd> want;
    for (int k = 0; k < n; ++k) want.push_back(std::polar(1.0, 2 * M_PI * k / n));
    EXPECT_LT(match_error(want, hessenberg_eigenvalues(H)), 1e-12) << "n=" << n;
  }
}

TEST(HessenbergEigenvalues, KeepsBothRootsOfAWidelySpreadPair) {
  // The companion matrix of λ² − (10⁸ + 10⁻⁸) λ + 1, roots 10⁸ and 10⁻⁸: the textbook formula
  // d + p − √(p² + bc) would lose the small root to cancellation entirely; from the product of
  // the roots it keeps its relative accuracy (1e−12 here).
  Eigen::MatrixXd H(2, 2);
  H << 0, 1, -1, 1e8 + 1e-8;
  const Eigen::VectorXcd got = hessenberg_eigenvalues(H);
  const double small = std::min(std::abs(got(0)), std::abs(got(1)));
  const double large = std::max(std::abs(got(0)), std::abs(got(1)));
  EXPECT_NEAR(small, 1e-8, 1e-20);
  EXPECT_NEAR(large, 1e8, 1e-4);
  EXPECT_EQ(got(0).imag(), 0);
  EXPECT_EQ(got(1).imag(), 0);
}

TEST(HessenbergEigenvalues, SplitBlocksAndSmallSizes) {
  // Zero subdiagonals split the matrix: the 1×1 blocks are eigenvalues exactly (no arithmetic),
  // the 2×2 block [1 −2; 2 1] gives 1 ± 2i. Below the first subdiagonal nothing is read.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(5, 5);
  H(0, 0) = 0.25;
  H(1, 1) = 1;
  H(1, 2) = -2;
  H(2, 1) = 2;
  H(2, 2) = 1;
  H(3, 3) = -7.5;
  H(4, 4) = 3;
  H(0, 4) = 9;  // above the diagonal: moves no eigenvalue of a triangular block structure
  H(4, 0) = 1e300;  // below the subdiagonal: ignored
  const Eigen::VectorXcd got = hessenberg_eigenvalues(H);
  EXPECT_EQ(got(0), cd(0.25, 0));
  EXPECT_EQ(got(3), cd(-7.5, 0));
  EXPECT_EQ(got(4), cd(3, 0));
  EXPECT_NEAR(std::abs(got(1) - cd(1, 2)), 0, 1e-15);
  EXPECT_NEAR(std::abs(got(2) - cd(1, -2)), 0, 1e-15);
  EXPECT_EQ(hessenberg_eigenvalues(Eigen::MatrixXd(0, 0)).size(), 0);
  EXPECT_EQ(hessenberg_eigenvalues(Eigen::MatrixXd::Constant(1, 1, -4))(0), cd(-4, 0));
  EXPECT_EQ(hessenberg_eigenvalues(Eigen::MatrixXd::Zero(3, 3)), Eigen::VectorXcd::Zero(3));
}

TEST(HessenbergEigenvalues, RefusesWhatItCannotSolve) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  H(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(hessenberg_eigenvalues(H), std::runtime_error);
  H(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(hessenberg_eigenvalues(H), std::runtime_error);
  EXPECT_THROW(hessenberg_eigenvalues(Eigen::MatrixXd::Zero(2, 3)), std::runtime_error);
}

/// A random matrix of diagonal blocks of the given sizes, each dense, with every block coupled
/// to the ones after it where `couple` (R_IJ dense for I < J), its states shuffled: the blocks
/// upper triangular before the shuffle, so coupled_blocks() must find them whatever the order.
struct Permuted {
  Eigen::MatrixXd R;
  std::vector<int> block_of;  // per state of R, its block before the shuffle
};
Permuted permuted_blocks(const std::vector<int>& sizes, bool couple, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> g(0, 1);
  const int n = std::accumulate(sizes.begin(), sizes.end(), 0);
  std::vector<int> block(static_cast<std::size_t>(n));
  for (int b = 0, at = 0; b < static_cast<int>(sizes.size()); ++b)
    for (int k = 0; k < sizes[static_cast<std::size_t>(b)]; ++k) block[static_cast<std::size_t>(at++)] = b;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, n);
  for (int a = 0; a < n; ++a)
    for (int c = 0; c < n; ++c)
      if (block[static_cast<std::size_t>(a)] == block[static_cast<std::size_t>(c)] ||
          (couple && block[static_cast<std::size_t>(a)] < block[static_cast<std::size_t>(c)]))
        T(a, c) = g(gen);
  std::vector<int> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), gen);
  Permuted p{Eigen::MatrixXd(n, n), std::vector<int>(static_cast<std::size_t>(n))};
  for (int a = 0; a < n; ++a) {
    p.block_of[static_cast<std::size_t>(perm[static_cast<std::size_t>(a)])] = block[static_cast<std::size_t>(a)];
    for (int c = 0; c < n; ++c) p.R(perm[static_cast<std::size_t>(a)], perm[static_cast<std::size_t>(c)]) = T(a, c);
  }
  return p;
}

TEST(CoupledBlocks, FindsTheBlocksOfAShuffledTriangularMatrix) {
  // Dense random blocks are strongly connected (every element nonzero), so the components are
  // exactly the blocks built; the order must make R block upper triangular: R(a, b) ≠ 0 only
  // where a's block comes no later than b's. Without coupling any order of the blocks does.
  for (bool couple : {false, true})
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const std::vector<int> sizes = {4, 1, 6, 3, 1};
      const Permuted p = permuted_blocks(sizes, couple, seed);
      const auto blocks = coupled_blocks(p.R);
      ASSERT_EQ(blocks.size(), sizes.size()) << "seed " << seed;
      std::vector<int> position(static_cast<std::size_t>(p.R.rows()), -1);
      for (std::size_t k = 0; k < blocks.size(); ++k) {
        EXPECT_TRUE(std::is_sorted(blocks[k].begin(), blocks[k].end()));
        for (int a : blocks[k]) {
          position[static_cast<std::size_t>(a)] = static_cast<int>(k);
          EXPECT_EQ(p.block_of[static_cast<std::size_t>(a)], p.block_of[static_cast<std::size_t>(blocks[k][0])]);
        }
      }
      for (Eigen::Index a = 0; a < p.R.rows(); ++a)
        for (Eigen::Index b = 0; b < p.R.cols(); ++b)
          if (p.R(a, b) != 0.0) {
            EXPECT_LE(position[static_cast<std::size_t>(a)], position[static_cast<std::size_t>(b)]);
          }
    }
}

TEST(BlockSpectrum, EigenpairsOfShuffledTriangularMatrices) {
  // The eigenvalues agree with EigenSolver's on the whole matrix (1e−9 of its largest element),
  // and each eigenvector satisfies R v = λ v: residual ‖R v − λ v‖ below 1e−9 ‖R‖ ‖v‖ (a
  // backward-stable eigenpair's is a few ε; the margin covers the conditioning of random blocks),
  // for coupled blocks (the back substitution) and uncoupled ones (zeros outside the block).
  for (bool couple : {false, true})
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const Permuted p = permuted_blocks({5, 1, 8, 2, 1, 4}, couple, seed);
      const BlockSpectrum sp(p.R);
      const Eigen::VectorXcd ref = Eigen::EigenSolver<Eigen::MatrixXd>(p.R, false).eigenvalues();
      const double scale = p.R.cwiseAbs().maxCoeff();
      std::vector<cd> want(ref.data(), ref.data() + ref.size());
      EXPECT_LT(match_error(want, sp.values()), 1e-9 * scale) << "seed " << seed;
      for (Eigen::Index i = 0; i < sp.values().size(); ++i) {
        const Eigen::VectorXcd v = sp.vector(i);
        const double residual = (p.R.cast<cd>() * v - sp.values()(i) * v).norm();
        EXPECT_LT(residual, 1e-9 * scale * v.norm()) << "seed " << seed << " i=" << i << " couple=" << couple;
        if (couple) continue;
        Eigen::Index big = 0;  // uncoupled: the vector lies in one block, its largest element's
        v.cwiseAbs().maxCoeff(&big);
        for (Eigen::Index a = 0; a < v.size(); ++a)
          if (v(a) != 0.0) {
            EXPECT_EQ(p.block_of[static_cast<std::size_t>(a)], p.block_of[static_cast<std::size_t>(big)]);
          }
      }
    }
}

TEST(BlockSpectrum, AJordanBlockAcrossTwoBlocks) {
  // R = [2 1; 0 2]: two 1×1 blocks ({0} reads {1}) sharing λ = 2, one eigenvector, (1, 0). For
  // block {1}'s λ the back substitution meets the singular 0·v₀ = −1 and takes λ moved by
  // rounding: v₀ ~ 1/ε, the direction of (1, 0) to 1e−12 once normalised.
  Eigen::MatrixXd R(2, 2);
  R << 2, 1, 0, 2;
  const BlockSpectrum sp(R);
  ASSERT_EQ(sp.values().size(), 2);
  EXPECT_EQ(sp.values()(0), cd(2, 0));
  EXPECT_EQ(sp.values()(1), cd(2, 0));
  for (Eigen::Index i = 0; i < 2; ++i) {
    const Eigen::VectorXcd v = sp.vector(i).normalized();
    ASSERT_TRUE(v.allFinite()) << i;
    EXPECT_NEAR(std::abs(v(0)), 1.0, 1e-12) << i;
    EXPECT_NEAR(std::abs(v(1)), 0.0, 1e-12) << i;
  }
  EXPECT_THROW(BlockSpectrum(Eigen::MatrixXd::Zero(2, 3)), std::runtime_error);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(2, 2);
  bad(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(BlockSpectrum{bad}, std::runtime_error);
}

}  // namespace
}  // namespace wtsim::sim
