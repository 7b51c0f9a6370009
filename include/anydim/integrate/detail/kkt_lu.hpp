#pragma once
// IWYU pragma: private
// Sparse LU solve of a KKT system (thesis eq. 5.1 / 5.6 hard connections: the matrix
// [[H, J^T], [J, 0]] is symmetric indefinite, so no Cholesky factorisation applies). A function
// template: only a TU that solves a constrained problem instantiates Eigen::SparseLU.
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

namespace anydim::detail {

/// step = K^-1 rhs by Eigen::SparseLU (COLAMD ordering); false when K is singular or the step is
/// not finite.
template <class Scalar>
bool solve_kkt_lu(const Eigen::SparseMatrix<Scalar>& K, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& rhs,
                  Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& step) {
  Eigen::SparseLU<Eigen::SparseMatrix<Scalar>> lu;
  lu.compute(K);
  if (lu.info() != Eigen::Success) return false;
  step = lu.solve(rhs);
  return step.allFinite();
}

} // namespace anydim::detail
