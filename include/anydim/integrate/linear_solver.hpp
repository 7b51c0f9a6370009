#pragma once
// The linear solver inside Newton (docs/design.md §1.8): CHOLMOD supernodal LLT by default (when anydim is
// built with SuiteSparse, ANYDIM_HAS_SUITESPARSE), Eigen's SimplicialLDLT otherwise or on request,
// or Jacobi-preconditioned conjugate gradients (the thesis's choice, §5.3) for comparison.
// The symbolic analysis is done once per sparsity pattern and reused by every factorisation; for
// CHOLMOD it keeps the better of AMD and METIS orderings (fewest nonzeros in L: on the umbrella-sized
// shell METIS needs 25 % fewer flops than the AMD ordering CHOLMOD picks by default).
//
// Factorisation reuse (inexact Newton): solve_preconditioned() runs conjugate gradients on a new
// matrix with the last successful factorisation as preconditioner. When the matrix changed little
// since that factorisation, a few preconditioned iterations (one triangular solve pair each) replace
// a numeric factorisation.
//
// CHOLMOD runs inside detail::SerialOpenMPScope: its per-supernode OpenMP regions are serial (see
// solver/detail/serial_openmp.hpp; 68 -> 31 ms per factorisation of the umbrella-sized shell on 2 cores).
#include <anydim/core/errors.hpp>
#include <anydim/solver/detail/serial_openmp.hpp>

#include <algorithm>
#include <cmath>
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

/// Solver for a symmetric matrix given by its lower triangle. A class template of nothing, used as
/// SymmetricSolver: the members of a non-template class would instantiate Eigen's sparse Cholesky,
/// CHOLMOD and CG wrappers in every TU that includes the integrator, used or not (~0.5 s, clang 14
/// -O3); as template members they are instantiated where they are called.
template <int = 0>
class BasicSymmetricSolver {
public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  explicit BasicSymmetricSolver(LinearSolverKind kind = LinearSolverKind::cholmod, double cg_tolerance = 1e-8,
                                int cg_max_iterations = 10000)
      : kind_(kind), cg_tolerance_(cg_tolerance), cg_max_iterations_(cg_max_iterations) {
    if (kind_ == LinearSolverKind::cholmod && !has_cholmod) kind_ = LinearSolverKind::ldlt;
  }

  /// The solver actually in use (cholmod falls back to ldlt without SuiteSparse).
  [[nodiscard]] LinearSolverKind kind() const { return kind_; }
  [[nodiscard]] bool direct() const { return kind_ != LinearSolverKind::cg; }
  [[nodiscard]] int iterations() const { return iterations_; }
  [[nodiscard]] double error() const { return error_; }
  /// True when a direct solver holds a successful numeric factorisation (usable as a preconditioner).
  [[nodiscard]] bool has_factor() const { return direct() && factor_valid_; }
  /// Numeric factorisations done so far (successful or not).
  [[nodiscard]] long factorizations() const { return factorizations_; }

  /// Forgets the analysis and the factor (the pattern changed); the next factorize() analyses.
  void invalidate() {
    analyzed_ = false;
    factor_valid_ = false;
  }

  /// Forgets the numeric factor only (the analysis stays): the next reuse has no factor to precondition
  /// with, exactly as after a fresh analysis of the same pattern (checkpoints: integrate/checkpoint.hpp).
  void drop_factor() { factor_valid_ = false; }

  /// Symbolic analysis of the pattern (fill-reducing ordering, supernodes); once per pattern.
  void analyze(const Matrix& lower) {
    switch (kind_) {
    case LinearSolverKind::cholmod:
#if defined(ANYDIM_HAS_SUITESPARSE)
      cholmod_ = std::make_unique<Cholmod>();
      cholmod_->cholmod().print = 0; // a non-PD matrix is reported through info(), not stderr
      cholmod_->cholmod().nmethods = 2;
      cholmod_->cholmod().method[0].ordering = CHOLMOD_AMD;
      cholmod_->cholmod().method[1].ordering = CHOLMOD_METIS;
      {
        detail::SerialOpenMPScope serial;
        cholmod_->analyzePattern(lower);
        if (cholmod_->info() != Eigen::Success) { // e.g. CHOLMOD built without METIS: its default
          cholmod_ = std::make_unique<Cholmod>();
          cholmod_->cholmod().print = 0;
          cholmod_->analyzePattern(lower);
        }
      }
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
    factor_valid_ = false;
  }

  /// Numeric factorisation (CG: preconditioner set-up). False when the matrix is not positive
  /// definite for LLT, or the factorisation failed.
  bool factorize(const Matrix& lower) {
    if (!analyzed_) analyze(lower);
    if (direct()) ++factorizations_;
    factor_valid_ = false;
    switch (kind_) {
    case LinearSolverKind::cholmod:
#if defined(ANYDIM_HAS_SUITESPARSE)
    {
      detail::SerialOpenMPScope serial;
      cholmod_->factorize(lower);
    }
      factor_valid_ = cholmod_->info() == Eigen::Success;
      return factor_valid_;
#else
      return false;
#endif
    case LinearSolverKind::ldlt: {
      ldlt_->factorize(lower);
      if (ldlt_->info() != Eigen::Success) return false;
      // PD required: Newton needs a descent direction
      factor_valid_ = (ldlt_->vectorD().array() > 0.0).all();
      return factor_valid_;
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
    {
      detail::SerialOpenMPScope serial;
      x = cholmod_->solve(b);
    }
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

  /// Conjugate gradients on A x = b (A given by its lower triangle) preconditioned with the last
  /// successful factorisation (of an earlier matrix with the same pattern), from x = 0, until
  /// ||b - A x|| <= tolerance ||b|| or max_iterations. False (x unusable) when there is no factor,
  /// A is not positive definite along a search direction, or the tolerance was not reached (with
  /// early_exit: or is not on course to be reached within max_iterations, see below).
  /// iterations() reports the iterations run.
  /// warm_start: x holds the start iterate (else x = 0); the tolerance is still relative to ||b||.
  bool solve_preconditioned(const Matrix& lower, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                            double tolerance, int max_iterations, bool early_exit = false,
                            bool warm_start = false) {
    iterations_ = 0;
    if (!has_factor()) return false;
    const double bn = b.norm();
    if (!warm_start || x.size() != b.size()) x = Eigen::VectorXd::Zero(b.size());
    if (!(bn > 0.0)) return std::isfinite(bn);
    Eigen::VectorXd r = b, z, p, Ap;
    if (warm_start) {
      r.noalias() -= lower.selfadjointView<Eigen::Lower>() * x;
      error_ = r.norm() / bn;
      if (error_ <= tolerance) return x.allFinite();
    }
    if (!apply_factor(r, z)) return false;
    p = z;
    double rz = r.dot(z);
    for (int k = 0; k < max_iterations; ++k) {
      Ap.noalias() = lower.selfadjointView<Eigen::Lower>() * p;
      const double pAp = p.dot(Ap);
      iterations_ = k + 1;
      if (!(pAp > 0.0) || !(rz > 0.0)) return false; // not PD (or breakdown): caller factorises
      const double a = rz / pAp;
      x += a * p;
      r -= a * Ap;
      error_ = r.norm() / bn;
      if (error_ <= tolerance) return x.allFinite();
      // early exit: from the third iteration on, when the mean reduction per iteration so far
      // (error^(1/its), the start error being 1) would not reach the tolerance within
      // max_iterations, give up now -- the caller factorises, and the iterations left would be
      // wasted. On bench_elastic's umbrella-sized shell (8 frames, tolerance 1e-5) this cut the
      // preconditioned iterations from 656 to 333 for 3 more factorisations (41 -> 44), the same
      // 81 Newton iterations.
      if (early_exit && k >= 2 && error_ * std::pow(error_, (max_iterations - k - 1) / (k + 1.0)) > tolerance)
        return false;
      if (!apply_factor(r, z)) return false;
      const double rz1 = r.dot(z);
      p = z + (rz1 / rz) * p;
      rz = rz1;
    }
    return false;
  }

private:
  bool apply_factor(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    switch (kind_) {
    case LinearSolverKind::cholmod:
#if defined(ANYDIM_HAS_SUITESPARSE)
    {
      detail::SerialOpenMPScope serial;
      z = cholmod_->solve(r);
    }
      return cholmod_->info() == Eigen::Success && z.allFinite();
#else
      return false;
#endif
    case LinearSolverKind::ldlt:
      z = ldlt_->solve(r);
      return ldlt_->info() == Eigen::Success && z.allFinite();
    case LinearSolverKind::cg:
      return false;
    }
    return false;
  }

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
  bool factor_valid_ = false;
  long factorizations_ = 0;
  int iterations_ = 0;
  double error_ = 0.0;
};

using SymmetricSolver = BasicSymmetricSolver<>;

} // namespace anydim
