#pragma once
// Linear-solver concepts (issue 2, "linear-solver concept"): one family.
//
//  * LinearOperator<Op>  -- y = A x on dense Eigen vectors, matrix-free or not (the CG operator).
//  * Preconditioner<P>   -- z = M^{-1} r, an SPD approximation of A^{-1} (the CG preconditioner).
//  * LinearSolver<S>     -- compute(A) / solve(b) on an Eigen sparse matrix, with a SolveReport
//                           (the CHOLMOD / SPQR / LDLT adapters and CG on a sparse matrix).
//
// A SolveReport is what every solver in the module returns: iterations, relative residual
// ||b - A x|| / ||b|| (2-norm, after removing the null-space part of b where the solver handles a
// null space), whether the tolerance was met, and what was done about a null space or a rank.
#include <anydim/core/scalar.hpp>

#include <concepts>
#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace anydim {

/// Dense column vector of the solver module.
template <class T>
using DenseVector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

/// What a solve did. Direct solvers report iterations = 0 and the residual they achieved.
struct SolveReport {
  int iterations = 0;             ///< CG iterations (0 for a direct solve)
  double relative_residual = 0.0; ///< ||b' - A x||_2 / ||b'||_2 with b' = b minus its null-space part
  bool converged = false;         ///< relative_residual <= tolerance (direct solvers: factorization ok)
  int null_space_dimension = 0;   ///< number of constant null-space components that were projected out
  double rhs_null_fraction = 0.0; ///< ||b - b'|| / ||b||: incompatible part of b removed by the projection
  long rank = -1;                 ///< numerical rank (rank-revealing solvers: SPQR), -1 if not computed
};

/// Models a square linear map A on dense vectors of its Scalar: rows() unknowns and
/// apply(x, y) writing y = A x (y has rows() entries afterwards). CG needs A symmetric positive
/// (semi-)definite; the concept checks the interface only.
/// Models: SparseMatrixOperator<T>, LatticePoisson<D, T>.
template <class Op>
concept LinearOperator = requires(const Op& op, const DenseVector<typename Op::Scalar>& x,
                                  DenseVector<typename Op::Scalar>& y) {
  typename Op::Scalar;
  requires Real<typename Op::Scalar>;
  { op.rows() } -> std::convertible_to<Eigen::Index>;
  op.apply(x, y);
};

/// Models an approximate inverse z = M^{-1} r of a LinearOperator with the same Scalar. For CG,
/// M^{-1} must be symmetric positive definite (on the range of A when A is singular).
/// apply may use internal scratch storage (called on a non-const object).
/// Models: IdentityPreconditioner<T>, JacobiPreconditioner<T>, MultigridPreconditioner<D, T>.
template <class P>
concept Preconditioner = requires(P& p, const DenseVector<typename P::Scalar>& r,
                                  DenseVector<typename P::Scalar>& z) {
  typename P::Scalar;
  requires Real<typename P::Scalar>;
  p.apply(r, z);
};

/// Models a solver of A x = b for an Eigen sparse matrix A: compute(A) factorizes or sets up
/// (throws solver_error when A is not of the kind the solver needs), solve(b) returns x (throws
/// input_error for a non-finite b), report() describes the last solve.
/// Models: EigenLDLT<T>, CholmodLLT<T>, SpqrSolver<T>, SparseConjugateGradient<T, P>.
template <class S>
concept LinearSolver = requires(S& s, const Eigen::SparseMatrix<typename S::Scalar>& A,
                                const DenseVector<typename S::Scalar>& b) {
  typename S::Scalar;
  requires Real<typename S::Scalar>;
  s.compute(A);
  { s.solve(b) } -> std::convertible_to<DenseVector<typename S::Scalar>>;
  { s.report() } -> std::convertible_to<SolveReport>;
};

} // namespace anydim
