#pragma once
// Eigenvalues, and eigenvectors on demand, of the sampled loop's monodromy matrices
// (stability.cpp: Deflated), the inner loop of the Monte Carlo stability samples.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstddef>
#include <vector>

namespace wtsim::sim {

/// The eigenvalues of the upper Hessenberg matrix H (what lies below its first subdiagonal is not
/// read) by the implicit double-shift QR iteration of Francis (Golub & Van Loan, Matrix
/// Computations, 4th ed., §7.5, Algorithms 7.5.1 and 7.5.2), without the Schur form: each step
/// rewrites only the unreduced block it works on, so the cost falls as eigenvalues deflate
/// (about 10 n³ flops in all against some 25 n³ for the Schur form with its vectors). Ad hoc
/// shifts every tenth step of a block (those of LAPACK's dlahqr) break the cycles of the standard
/// shift. A real eigenvalue's imaginary part is zero; a complex pair is listed as (x + iy, x − iy),
/// y > 0, at consecutive positions. Throws std::runtime_error on a non-finite or non-square H, or
/// when a block has not split after 30·max(10, n) steps.
Eigen::VectorXcd hessenberg_eigenvalues(Eigen::MatrixXd H);

/// The states of the square matrix R in blocks that make it block upper triangular: the strongly
/// connected components of the graph with an edge a → b where R(a, b) ≠ 0 (state a reads state
/// b), by Tarjan's algorithm (SIAM J. Comput. 1(2), 1972), which emits a component after every
/// component it reads; reversed, a block reads only itself and the blocks after it. Each block's
/// states ascending. Only exact zeros split: a monodromy matrix's are structural (its steps
/// multiply and add exact zeros as zeros), so the split loses nothing.
std::vector<std::vector<int>> coupled_blocks(const Eigen::MatrixXd& R);

/// The eigenvalues of a square matrix R as those of the diagonal blocks of its block upper
/// triangular form (coupled_blocks()), each by hessenberg_eigenvalues() on its Hessenberg form
/// (the block scaled by its largest element), and the eigenvector of any of them on demand. The
/// longitudinal and lateral loops at a symmetric trim are two blocks that never meet: a quarter
/// of the arithmetic of the whole matrix at the sizes of the sampled loop.
class BlockSpectrum {
 public:
  /// Throws std::runtime_error as hessenberg_eigenvalues(), or when R is not square.
  explicit BlockSpectrum(const Eigen::MatrixXd& R);

  /// Block by block in coupled_blocks()'s order, each block's as hessenberg_eigenvalues() lists
  /// them (a 1×1 block's element as it is).
  const Eigen::VectorXcd& values() const { return values_; }

  /// An eigenvector of R for values()(i), of unit length within its own block, phase arbitrary.
  /// Within its block K by inverse iteration on the block's Hessenberg form (Golub & Van Loan,
  /// §7.6.1: two solves of (H − λ/scale) y = b, O(m²) each on a Hessenberg matrix, then Q y).
  /// The blocks after K take zero (they do not read K), and each block I before it, last first,
  /// solves its rows of R v = λ v: (B_I − λ) v_I = −Σ_(J>I) R_IJ v_J, zero when nothing couples
  /// I to the blocks already set. A λ that some B_I has too (a multiple eigenvalue across the
  /// blocks) makes that solve singular: λ is then moved by the rounding of the block, as inverse
  /// iteration takes it, for the dominant direction.
  Eigen::VectorXcd vector(Eigen::Index i) const;

 private:
  struct Block {
    std::vector<int> states;  ///< its positions in R, ascending
    Eigen::Index first = 0;   ///< its first eigenvalue's index in values()
    double scale = 0;         ///< its largest element
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> hess;  ///< of the block / scale (two states or more)
    Eigen::MatrixXd H;                                     ///< its Hessenberg matrix
    double tiny = 0;  ///< the rounding of H's elements: the inverse iteration's pivot for an exact zero
  };
  static Eigen::VectorXcd block_vector(const Block& b, Eigen::Index j, const std::complex<double>& lambda);

  Eigen::MatrixXd R_;
  std::vector<Block> blocks_;
  Eigen::VectorXcd values_;
  std::vector<std::size_t> owner_;  ///< per eigenvalue, its block
};

}  // namespace wtsim::sim
