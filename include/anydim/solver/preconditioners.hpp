#pragma once
// Simple Preconditioner models: identity (plain CG) and Jacobi (diagonal scaling).
#include <anydim/core/errors.hpp>
#include <anydim/solver/solver_concepts.hpp>

#include <cmath>
#include <Eigen/SparseCore>

namespace anydim {

/// z = r. With it ConjugateGradient is plain CG.
template <class T = double>
requires Real<T>
struct IdentityPreconditioner {
  using Scalar = T;
  void compute(const Eigen::SparseMatrix<T>&) {}
  void apply(const DenseVector<T>& r, DenseVector<T>& z) const { z = r; }
};

/// z_i = r_i / A_ii. Requires a positive diagonal (an SPD matrix has one): compute() throws
/// solver_error naming the first row whose diagonal is not positive and finite.
/// Rows flagged as "no unknown" by a zero diagonal can be allowed with allow_zero = true (z_i = 0).
template <class T = double>
requires Real<T>
class JacobiPreconditioner {
public:
  using Scalar = T;

  JacobiPreconditioner() = default;
  explicit JacobiPreconditioner(const Eigen::SparseMatrix<T>& A) { compute(A); }
  explicit JacobiPreconditioner(const DenseVector<T>& diagonal, bool allow_zero = false) {
    set_diagonal(diagonal, allow_zero);
  }

  void compute(const Eigen::SparseMatrix<T>& A) {
    if (A.rows() != A.cols())
      raise<input_error>("JacobiPreconditioner: matrix is ", A.rows(), " x ", A.cols());
    set_diagonal(A.diagonal(), false);
  }
  void set_diagonal(const DenseVector<T>& d, bool allow_zero = false) {
    inv_.resize(d.size());
    for (Eigen::Index i = 0; i < d.size(); ++i) {
      if (!std::isfinite(d[i]) || d[i] < T(0) || (d[i] == T(0) && !allow_zero))
        raise<solver_error>("JacobiPreconditioner: diagonal entry ", i, " is ", d[i],
                            " (a symmetric positive definite matrix has a positive diagonal)");
      inv_[i] = d[i] == T(0) ? T(0) : T(1) / d[i];
    }
  }
  void apply(const DenseVector<T>& r, DenseVector<T>& z) const {
    if (r.size() != inv_.size())
      raise<input_error>("JacobiPreconditioner: residual has ", r.size(), " entries, diagonal ", inv_.size());
    z = inv_.cwiseProduct(r);
  }
  [[nodiscard]] const DenseVector<T>& inverse_diagonal() const { return inv_; }

private:
  DenseVector<T> inv_;
};

static_assert(Preconditioner<IdentityPreconditioner<double>> && Preconditioner<JacobiPreconditioner<float>>);

} // namespace anydim
