#pragma once
// Sparse direct LinearSolver models:
//  * EigenLDLT<T>   -- Eigen::SimplicialLDLT, always available (the fallback);
//  * CholmodLLT<T>  -- CHOLMOD supernodal Cholesky (Eigen::CholmodSupernodalLLT), SuiteSparse only;
//  * SpqrSolver<T>  -- SuiteSparseQR rank-revealing QR for (rank-deficient) least squares, with
//                      the basic or the minimum-norm solution, SuiteSparse only;
//  * DirectSolver<T> -- CholmodLLT when SuiteSparse is present, EigenLDLT otherwise.
// CHOLMOD and SPQR factorize in double; float input is converted (and the result converted back).
// compute() throws solver_error when the matrix is not symmetric positive definite (LLT, LDLT) and
// input_error for a non-square / non-symmetric / non-finite matrix; solve() throws input_error for
// a right-hand side of the wrong size or with a non-finite entry.
#include <anydim/core/errors.hpp>
#include <anydim/solver/detail/serial_openmp.hpp>
#include <anydim/solver/solver_concepts.hpp>

#include <cmath>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <memory>
#if defined(ANYDIM_HAS_SUITESPARSE)
#include <Eigen/CholmodSupport>
#include <Eigen/SPQRSupport>
#endif

namespace anydim {

namespace detail {
template <class T>
void check_square_symmetric_finite(const Eigen::SparseMatrix<T>& A, const char* who) {
  if (A.rows() != A.cols())
    raise<input_error>(who, ": matrix is ", A.rows(), " x ", A.cols(), ", not square");
  for (int k = 0; k < A.outerSize(); ++k)
    for (typename Eigen::SparseMatrix<T>::InnerIterator it(A, k); it; ++it)
      if (!std::isfinite(it.value()))
        raise<input_error>(who, ": matrix entry (", it.row(), ", ", it.col(), ") is not finite (", it.value(),
                           ")");
  const Eigen::SparseMatrix<T> At = A.transpose();
  const double asym = (A - At).norm(), scale = A.norm();
  if (asym > 1e-10 * scale)
    raise<input_error>(who, ": matrix is not symmetric (||A - A^T||_F = ", asym, ", ||A||_F = ", scale, ")");
}
template <class T>
void check_rhs(const DenseVector<T>& b, Eigen::Index n, const char* who) {
  if (b.size() != n)
    raise<input_error>(who, ": right-hand side has ", b.size(), " entries, matrix ", n, " rows");
  for (Eigen::Index i = 0; i < b.size(); ++i)
    if (!std::isfinite(b[i]))
      raise<input_error>(who, ": right-hand side entry ", i, " is not finite (", b[i], ")");
}
template <class T>
double relative_residual(const Eigen::SparseMatrix<T>& A, const DenseVector<T>& x, const DenseVector<T>& b) {
  const double bn = b.template cast<double>().norm();
  const double rn =
      (b.template cast<double>() - A.template cast<double>() * x.template cast<double>()).norm();
  return bn > 0 ? rn / bn : rn;
}
} // namespace detail

/// Eigen's simplicial LDL^T (fill-reducing AMD ordering), for SPD matrices. Always available.
template <class T = double>
requires Real<T>
class EigenLDLT {
public:
  using Scalar = T;
  using Vector = DenseVector<T>;
  using Matrix = Eigen::SparseMatrix<T>;

  EigenLDLT() = default;
  explicit EigenLDLT(const Matrix& A) { compute(A); }

  EigenLDLT& compute(const Matrix& A) {
    detail::check_square_symmetric_finite(A, "EigenLDLT");
    A_ = A;
    ldlt_ = std::make_unique<Eigen::SimplicialLDLT<Matrix>>();
    ldlt_->compute(A_);
    if (ldlt_->info() != Eigen::Success)
      raise<solver_error>("EigenLDLT: factorization failed (", A.rows(), " rows)");
    const Vector d = ldlt_->vectorD();
    for (Eigen::Index i = 0; i < d.size(); ++i)
      if (!(d[i] > T(0)))
        raise<solver_error>("EigenLDLT: matrix is not positive definite (pivot ", i, " of ", d.size(), " is ",
                            d[i], ")");
    return *this;
  }
  Vector solve(const Vector& b) {
    if (!ldlt_) raise<input_error>("EigenLDLT: solve() before compute()");
    detail::check_rhs(b, A_.rows(), "EigenLDLT");
    Vector x = ldlt_->solve(b);
    report_ = SolveReport{};
    report_.relative_residual = detail::relative_residual(A_, x, b);
    report_.converged = true;
    report_.rank = A_.rows();
    return x;
  }
  [[nodiscard]] const SolveReport& report() const { return report_; }

private:
  Matrix A_;
  std::unique_ptr<Eigen::SimplicialLDLT<Matrix>> ldlt_;
  SolveReport report_{};
};

#if defined(ANYDIM_HAS_SUITESPARSE)
/// CHOLMOD supernodal LL^T (CHOLMOD's own ordering), for SPD matrices.
template <class T = double>
requires Real<T>
class CholmodLLT {
public:
  using Scalar = T;
  using Vector = DenseVector<T>;
  using Matrix = Eigen::SparseMatrix<T>;

  CholmodLLT() = default;
  explicit CholmodLLT(const Matrix& A) { compute(A); }

  CholmodLLT& compute(const Matrix& A) {
    detail::check_square_symmetric_finite(A, "CholmodLLT");
    A_ = A.template cast<double>();
    llt_ = std::make_unique<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>>();
    llt_->cholmod().print = 0; // we report the failure ourselves
    {
      detail::SerialOpenMPScope serial; // CHOLMOD's per-supernode OpenMP regions (serial_openmp.hpp)
      llt_->compute(A_);
    }
    if (llt_->info() != Eigen::Success)
      raise<solver_error>("CholmodLLT: matrix is not positive definite (", A.rows(), " rows, CHOLMOD status ",
                          llt_->cholmod().status, ")");
    return *this;
  }
  Vector solve(const Vector& b) {
    if (!llt_) raise<input_error>("CholmodLLT: solve() before compute()");
    detail::check_rhs(b, A_.rows(), "CholmodLLT");
    const Eigen::VectorXd bd = b.template cast<double>();
    Eigen::VectorXd xd;
    {
      detail::SerialOpenMPScope serial;
      xd = llt_->solve(bd);
    }
    if (llt_->info() != Eigen::Success) raise<solver_error>("CholmodLLT: solve failed");
    report_ = SolveReport{};
    report_.relative_residual = detail::relative_residual<double>(A_, xd, bd);
    report_.converged = true;
    report_.rank = A_.rows();
    return xd.template cast<T>();
  }
  [[nodiscard]] const SolveReport& report() const { return report_; }
  /// Nonzeros of the Cholesky factor L (CHOLMOD's count from the analysis), 0 before compute().
  [[nodiscard]] double factor_nonzeros() const { return llt_ ? llt_->cholmod().lnz : 0.0; }

private:
  Eigen::SparseMatrix<double> A_;
  std::unique_ptr<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>> llt_;
  SolveReport report_{};
};

/// SuiteSparseQR: A P = Q R with numerical rank detection (SPQR's default tolerance, or
/// set_rank_tolerance). solve(b) minimises ||A x - b||_2 for any m x n A; for rank-deficient A it
/// returns the basic solution (n - rank entries zero) or, with min_norm = true, the minimum-norm
/// least-squares solution (the basic one projected onto range(A^T) by a second QR of A^T).
template <class T = double>
requires Real<T>
class SpqrSolver {
public:
  using Scalar = T;
  using Vector = DenseVector<T>;
  using Matrix = Eigen::SparseMatrix<T>;

  SpqrSolver() = default;
  explicit SpqrSolver(const Matrix& A, bool min_norm = false) : min_norm_(min_norm) { compute(A); }

  void set_min_norm(bool on) { min_norm_ = on; }
  /// Columns with norm below tol in the elimination are treated as dependent (negative: SPQR default).
  void set_rank_tolerance(double tol) { tol_ = tol; }

  SpqrSolver& compute(const Matrix& A) {
    for (int k = 0; k < A.outerSize(); ++k)
      for (typename Matrix::InnerIterator it(A, k); it; ++it)
        if (!std::isfinite(it.value()))
          raise<input_error>("SpqrSolver: matrix entry (", it.row(), ", ", it.col(), ") is not finite (",
                             it.value(), ")");
    A_ = A.template cast<double>();
    A_.makeCompressed();
    qr_ = std::make_unique<Eigen::SPQR<Eigen::SparseMatrix<double>>>();
    if (tol_ >= 0) qr_->setPivotThreshold(tol_);
    qr_->compute(A_);
    if (qr_->info() != Eigen::Success)
      raise<solver_error>("SpqrSolver: QR factorization failed (", A.rows(), " x ", A.cols(), ")");
    qrt_.reset();
    return *this;
  }
  Vector solve(const Vector& b) {
    if (!qr_) raise<input_error>("SpqrSolver: solve() before compute()");
    detail::check_rhs(b, A_.rows(), "SpqrSolver");
    const Eigen::VectorXd bd = b.template cast<double>();
    Eigen::VectorXd x = qr_->solve(bd);
    if (qr_->info() != Eigen::Success) raise<solver_error>("SpqrSolver: solve failed");
    if (min_norm_ && rank() < A_.cols()) {
      // Minimum norm: project x onto range(A^T) = span of the first rank(A) columns of Q in A^T P = Q R.
      if (!qrt_) {
        Eigen::SparseMatrix<double> At = A_.transpose();
        At.makeCompressed();
        qrt_ = std::make_unique<Eigen::SPQR<Eigen::SparseMatrix<double>>>();
        if (tol_ >= 0) qrt_->setPivotThreshold(tol_);
        qrt_->compute(At);
        if (qrt_->info() != Eigen::Success) raise<solver_error>("SpqrSolver: QR of A^T failed");
      }
      Eigen::VectorXd y = qrt_->matrixQ().transpose() * x;
      y.tail(y.size() - qrt_->rank()).setZero();
      x = qrt_->matrixQ() * y;
    }
    report_ = SolveReport{};
    // For least squares the meaningful residual is the normal-equation one, ||A^T r|| / (||A^T|| ||b||);
    // relative_residual reports ||b - A x|| / ||b||, the quantity least squares minimises.
    report_.relative_residual = detail::relative_residual<double>(A_, x, bd);
    report_.converged = true;
    report_.rank = rank();
    return x.template cast<T>();
  }
  [[nodiscard]] long rank() const { return qr_ ? static_cast<long>(qr_->rank()) : -1; }
  [[nodiscard]] const SolveReport& report() const { return report_; }

private:
  Eigen::SparseMatrix<double> A_;
  std::unique_ptr<Eigen::SPQR<Eigen::SparseMatrix<double>>> qr_, qrt_;
  bool min_norm_ = false;
  double tol_ = -1.0;
  SolveReport report_{};
};

/// The best available sparse SPD direct solver.
template <class T = double>
using DirectSolver = CholmodLLT<T>;
#else
template <class T = double>
using DirectSolver = EigenLDLT<T>;
#endif

} // namespace anydim
