#pragma once
// The linear solver inside Newton (DESIGN 1.8): CHOLMOD supernodal LLT by default (when anydim is
// built with SuiteSparse, ANYDIM_HAS_SUITESPARSE), Eigen's SimplicialLDLT otherwise or on request,
// or Jacobi-preconditioned conjugate gradients (the thesis's choice, §5.3) for comparison.
// The symbolic analysis is done once per sparsity pattern and reused by every factorisation.
#include <anydim/core/errors.hpp>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <memory>
#if defined(ANYDIM_HAS_SUITESPARSE)
#include <Eigen/CholmodSupport>
#endif

namespace anydim {

enum class LinearSolverKind { cholmod, ldlt, cg };

inline const char* to_string(LinearSolverKind k) {
  switch (k) {
  case LinearSolverKind::cholmod:
    return "cholmod";
  case LinearSolverKind::ldlt:
    return "ldlt";
  case LinearSolverKind::cg:
    return "cg";
  }
  return "?";
}

/// True when CHOLMOD is compiled in (otherwise `cholmod` falls back to SimplicialLDLT).
inline constexpr bool has_cholmod =
#if defined(ANYDIM_HAS_SUITESPARSE)
    true;
#else
    false;
#endif

/// Solver for a symmetric matrix given by its lower triangle.
class SymmetricSolver {
public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  explicit SymmetricSolver(LinearSolverKind kind = LinearSolverKind::cholmod, double cg_tolerance = 1e-8,
                           int cg_max_iterations = 10000)
      : kind_(kind), cg_tolerance_(cg_tolerance), cg_max_iterations_(cg_max_iterations) {
    if (kind_ == LinearSolverKind::cholmod && !has_cholmod) kind_ = LinearSolverKind::ldlt;
  }

  /// The solver actually in use (cholmod falls back to ldlt without SuiteSparse).
  [[nodiscard]] LinearSolverKind kind() const { return kind_; }
  [[nodiscard]] bool direct() const { return kind_ != LinearSolverKind::cg; }
  [[nodiscard]] int iterations() const { return iterations_; }
  [[nodiscard]] double error() const { return error_; }

  /// Symbolic analysis of the pattern (fill-reducing ordering, supernodes); once per pattern.
  void analyze(const Matrix& lower) {
    switch (kind_) {
    case LinearSolverKind::cholmod:
#if defined(ANYDIM_HAS_SUITESPARSE)
      cholmod_ = std::make_unique<Cholmod>();
      cholmod_->cholmod().print = 0; // a non-PD matrix is reported through info(), not stderr
      cholmod_->analyzePattern(lower);
#endif
      break;
    case LinearSolverKind::ldlt:
      ldlt_ = std::make_unique<Ldlt>();
      ldlt_->analyzePattern(lower);
      break;
    case LinearSolverKind::cg:
      cg_ = std::make_unique<Cg>();
      break;
    }
    analyzed_ = true;
  }

  /// Numeric factorisation (CG: preconditioner set-up). False when the matrix is not positive
  /// definite for LLT, or the factorisation failed.
  bool factorize(const Matrix& lower) {
    if (!analyzed_) analyze(lower);
    switch (kind_) {
    case LinearSolverKind::cholmod:
#if defined(ANYDIM_HAS_SUITESPARSE)
      cholmod_->factorize(lower);
      return cholmod_->info() == Eigen::Success;
#else
      return false;
#endif
    case LinearSolverKind::ldlt: {
      ldlt_->factorize(lower);
      if (ldlt_->info() != Eigen::Success) return false;
      return (ldlt_->vectorD().array() > 0.0).all(); // PD required: Newton needs a descent direction
    }
    case LinearSolverKind::cg:
      cg_->setTolerance(cg_tolerance_);
      cg_->setMaxIterations(cg_max_iterations_);
      cg_->compute(lower);
      return cg_->info() == Eigen::Success;
    }
    return false;
  }

  /// Solves A x = b. For CG, x holds the initial guess on entry. False on failure.
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    switch (kind_) {
    case LinearSolverKind::cholmod:
#if defined(ANYDIM_HAS_SUITESPARSE)
      x = cholmod_->solve(b);
      iterations_ = 1;
      return cholmod_->info() == Eigen::Success && x.allFinite();
#else
      return false;
#endif
    case LinearSolverKind::ldlt:
      x = ldlt_->solve(b);
      iterations_ = 1;
      return ldlt_->info() == Eigen::Success && x.allFinite();
    case LinearSolverKind::cg:
      x = cg_->solveWithGuess(b, x);
      iterations_ = static_cast<int>(cg_->iterations());
      error_ = cg_->error();
      return x.allFinite() && (cg_->info() == Eigen::Success || error_ < 1e3 * cg_tolerance_);
    }
    return false;
  }

private:
#if defined(ANYDIM_HAS_SUITESPARSE)
  using Cholmod = Eigen::CholmodSupernodalLLT<Matrix, Eigen::Lower>;
  std::unique_ptr<Cholmod> cholmod_;
#endif
  using Ldlt = Eigen::SimplicialLDLT<Matrix, Eigen::Lower, Eigen::AMDOrdering<int>>;
  using Cg = Eigen::ConjugateGradient<Matrix, Eigen::Lower, Eigen::DiagonalPreconditioner<double>>;
  std::unique_ptr<Ldlt> ldlt_;
  std::unique_ptr<Cg> cg_;
  LinearSolverKind kind_;
  double cg_tolerance_;
  int cg_max_iterations_;
  bool analyzed_ = false;
  int iterations_ = 0;
  double error_ = 0.0;
};

} // namespace anydim
