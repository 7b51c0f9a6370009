#pragma once
// ConjugateGradient<Op, Precond>: matrix-free preconditioned conjugate gradient (Hestenes-Stiefel
// with a left SPD preconditioner), warm start, relative-residual stopping, optional null-space
// projection for singular semi-definite operators (pure Neumann Poisson problems).
//
// Stopping: ||b' - A x||_2 <= tolerance * ||b'||_2 where b' = P b is the right-hand side with its
// null-space part removed (P = identity when no projection is set). The recurrence residual is
// confirmed by a true residual at the end (residual replacement, at most 3 times, when they
// disagree in low precision); the report gives the true relative residual.
#include <anydim/core/errors.hpp>
#include <anydim/solver/detail/vector_ops.hpp>
#include <anydim/solver/linear_operator.hpp>
#include <anydim/solver/preconditioners.hpp>
#include <anydim/solver/solver_concepts.hpp>

#include <cmath>
#include <concepts>
#include <functional>
#include <utility>

namespace anydim {

struct CGOptions {
  double tolerance = 1e-6;       ///< relative residual ||b' - A x|| / ||b'||
  int max_iterations = 1000;     ///< iteration cap; reaching it gives converged = false
  bool project_constant = false; ///< A has the global constant vector as null space: keep b, x zero-mean
  bool throw_on_failure = false; ///< throw solver_error instead of returning converged = false
};

template <LinearOperator Op, Preconditioner Precond = IdentityPreconditioner<typename Op::Scalar>>
requires std::same_as<typename Op::Scalar, typename Precond::Scalar>
class ConjugateGradient {
public:
  using Scalar = typename Op::Scalar;
  using Vector = DenseVector<Scalar>;
  /// Orthogonal projector onto the complement of A's null space, applied in place.
  using Projector = std::function<void(Vector&)>;

  ConjugateGradient() requires std::default_initializable<Op> && std::default_initializable<Precond>
  = default;
  explicit ConjugateGradient(Op op, Precond precond = Precond{}, CGOptions options = {})
      : op_(std::move(op)), precond_(std::move(precond)), opt_(options) {}

  /// LinearSolver form: the operator is the sparse matrix A; a preconditioner with a
  /// compute(A) member (Jacobi) is set up from it.
  ConjugateGradient& compute(const Eigen::SparseMatrix<Scalar>& A) requires
      std::constructible_from<Op, Eigen::SparseMatrix<Scalar>> {
    op_ = Op(A);
    if constexpr (requires { precond_.compute(A); }) precond_.compute(A);
    return *this;
  }

  /// A custom null-space projector (e.g. zero mean per connected component); overrides
  /// options().project_constant. null_space_dimension is what the report states.
  void set_projector(Projector projector, int null_space_dimension) {
    projector_ = std::move(projector);
    null_dim_ = null_space_dimension;
  }

  /// Solves A x = b starting from x (warm start; an x of the wrong size starts from zero).
  SolveReport solve(const Vector& b, Vector& x) {
    const Eigen::Index n = op_.rows();
    if (b.size() != n)
      raise<input_error>("ConjugateGradient: right-hand side has ", b.size(), " entries, operator ", n,
                         " rows");
    if (const auto i = detail::first_non_finite(b); i >= 0)
      raise<input_error>("ConjugateGradient: right-hand side entry ", i, " is not finite (", b[i], ")");
    if (x.size() != n)
      x = Vector::Zero(n);
    else if (const auto i = detail::first_non_finite(x); i >= 0)
      raise<input_error>("ConjugateGradient: initial guess entry ", i, " is not finite (", x[i], ")");

    report_ = SolveReport{};
    const bool proj = static_cast<bool>(projector_) || opt_.project_constant;
    report_.null_space_dimension = projector_ ? null_dim_ : (opt_.project_constant ? 1 : 0);
    auto project = [&](Vector& v) {
      if (projector_)
        projector_(v);
      else if (opt_.project_constant && v.size() > 0)
        v.array() -= v.mean();
    };

    // Work vectors persist across solves (no per-solve allocation or first-touch page faults).
    Vector& bp = bp_;
    bp = b;
    const double b_full = std::sqrt(detail::squared_norm(b));
    if (proj) {
      project(bp);
      project(x);
    }
    const double bn = std::sqrt(detail::squared_norm(bp));
    if (b_full > 0) report_.rhs_null_fraction = std::sqrt(std::max(0.0, b_full * b_full - bn * bn)) / b_full;
    if (bn == 0.0) { // b' = 0: x = 0 is the (minimum-norm) solution
      x.setZero();
      report_.converged = true;
      return report_;
    }
    const double tol = opt_.tolerance * bn;

    Vector &r = r_, &z = z_, &p = p_, &q = q_;
    r.resize(n), z.resize(n), p.resize(n), q.resize(n);
    op_.apply(x, r);
    detail::residual_in_place(bp, r);
    if (proj) project(r);
    double rn = std::sqrt(detail::squared_norm(r));
    int k = 0, replacements = 0;
    bool converged = rn <= tol;
    double rz = 0.0;
    auto precondition = [&]() {
      precond_.apply(r, z);
      if (proj) project(z);
      rz = detail::dot(r, z);
      if (!(rz > 0.0))
        raise<solver_error>("ConjugateGradient: preconditioner is not positive definite (r.z = ", rz,
                            " at iteration ", k, ", |r| = ", rn, ")");
    };
    if (!converged) {
      precondition();
      p = z;
    }
    while (!converged && k < opt_.max_iterations) {
      op_.apply(p, q);
      const double pq = detail::dot(p, q);
      if (!(pq > 0.0))
        raise<solver_error>("ConjugateGradient: operator is not positive definite (p.Ap = ", pq,
                            " at iteration ", k, ")");
      const Scalar alpha = static_cast<Scalar>(rz / pq);
      detail::axpy(alpha, p, x);
      detail::axpy(Scalar(-alpha), q, r);
      ++k;
      rn = std::sqrt(detail::squared_norm(r));
      if (!std::isfinite(rn))
        raise<solver_error>("ConjugateGradient: residual became non-finite at iteration ", k);
      if (rn <= tol) {
        // Confirm with the true residual (the recurrence drifts in float).
        op_.apply(x, q);
        detail::residual_in_place(bp, q);
        if (proj) project(q);
        const double tn = std::sqrt(detail::squared_norm(q));
        if (tn <= tol || replacements == 3) {
          rn = tn;
          converged = tn <= tol;
          break;
        }
        ++replacements;
        r = q;
        rn = tn;
        precondition();
        p = z;
        continue;
      }
      const double rz_old = rz;
      precondition();
      detail::xpby(z, static_cast<Scalar>(rz / rz_old), p);
    }
    if (proj) project(x);
    if (!converged) { // true residual for the report
      op_.apply(x, q);
      detail::residual_in_place(bp, q);
      if (proj) project(q);
      rn = std::sqrt(detail::squared_norm(q));
    }
    report_.iterations = k;
    report_.relative_residual = rn / bn;
    report_.converged = converged;
    if (!converged && opt_.throw_on_failure)
      raise<solver_error>("ConjugateGradient: no convergence in ", k, " iterations (relative residual ",
                          report_.relative_residual, ", tolerance ", opt_.tolerance, ")");
    return report_;
  }

  /// Solves from a zero initial guess.
  Vector solve(const Vector& b) {
    Vector x = Vector::Zero(op_.rows());
    solve(b, x);
    return x;
  }

  [[nodiscard]] const SolveReport& report() const { return report_; }
  [[nodiscard]] CGOptions& options() { return opt_; }
  [[nodiscard]] const CGOptions& options() const { return opt_; }
  [[nodiscard]] Op& op() { return op_; }
  [[nodiscard]] const Op& op() const { return op_; }
  [[nodiscard]] Precond& preconditioner() { return precond_; }

private:
  Op op_{};
  Precond precond_{};
  CGOptions opt_{};
  Projector projector_{};
  int null_dim_ = 0;
  SolveReport report_{};
  Vector bp_, r_, z_, p_, q_;
};

/// CG on an Eigen sparse matrix: models LinearSolver (compute(A), solve(b), report()).
template <class T = double, class Precond = JacobiPreconditioner<T>>
using SparseConjugateGradient = ConjugateGradient<SparseMatrixOperator<T>, Precond>;

} // namespace anydim
