#pragma once
// Solid-vertex potentials (thesis §12.3.2, eq. 12.10-12.11; docs/design.md §1.5), one code path over D: the
// potential values y at the vertices of a SolidBoundary closest to the ambient (unramped)
// interpolated potential psi_amb such that the barycentric interpolant of y has zero normal curl on
// every simplex,
//     argmin_y 1/2 |y - psi_amb|^2   subject to   A y = 0,
// so that ramping to it (curlflow/solid_ramp.hpp) gives exactly zero normal velocity on the surface.
// Row t of A is the flux of the barycentric potential through simplex t, written by Stokes as the
// boundary integral of the potential over the simplex's (D-2)-faces:
//   2D (segment a -> b, scalar stream function): flux = y_b - y_a, i.e. the constraint makes y
//      constant along every connected polygon: the solution is the mean of psi_amb over each
//      component's vertices -- the "constant psi_t per static boundary" of §11.2.3;
//   3D (triangle a, b, c): flux = sum over edges (p, q) of (y_p + y_q)/2 . (x_q - x_p), so vertex p
//      carries the row (x_next - x_prev) / 2 (the exact flux of the linear field's curl, scaled by area
//      rather than the unit normal of eq. 12.11: the same constraint set).
// The optimality system [I A^T; A 0] [y; lambda] = [psi_amb; 0] (eq. 12.11) reduces to
// A A^T lambda = A psi_amb, y = psi_amb - A^T lambda. A A^T is singular: the fluxes of a curl through a
// closed surface sum to zero, so every closed component contributes (at least) one redundant
// constraint (a closed polygon in 2D as well: the differences around it sum to zero); the block
// structure is per component automatically. Solver choice: the regularized normal equations
// (A A^T + eps I) with eps = 1e-12 max diag(A A^T), factored once by DirectSolver (CHOLMOD when
// SuiteSparse is present, Eigen's LDLT otherwise, so the method needs no optional dependency), then
// iterative refinement y <- y - A^T (A A^T + eps I)^-1 (A y). The shift only moves lambda within the
// null space of A^T (which does not change y = psi_amb - A^T lambda) and multiplies each constraint
// residual mode by eps / (sigma^2 + eps) per pass, so two or three passes reach round-off; the report
// gives the final residual. (SPQR's rank-revealing QR would give the same y; it is not required.)
// Marker for the docs/design.md §1.9 compile check (tests/compile/test_curlflow_concepts.cpp).
#define ANYDIM_CURLFLOW_SOLID_POTENTIAL_INCLUDED 1
#include <anydim/core/errors.hpp>
#include <anydim/curlflow/solid_boundary.hpp>
#include <anydim/solver/sparse_direct.hpp>

#include <cmath>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace anydim {

struct SolidPotentialOptions {
  double regularization = 1e-12; ///< eps relative to max diag(A A^T)
  int max_refinements = 8;       ///< refinement passes at most (stops when the residual stalls)
};

struct SolidPotentialReport {
  Eigen::Index unknowns = 0;        ///< C x vertices
  Eigen::Index constraints = 0;     ///< simplices
  int components = 0;               ///< connected components (>= the redundant constraints of closed ones)
  int refinements = 0;              ///< refinement passes done
  double constraint_residual = 0.0; ///< max_t |A_t y| / (|A_t| max|y|, 1) after the solve: round-off
  double initial_residual = 0.0;    ///< the same for y = psi_amb
  double max_change = 0.0;          ///< max |y - psi_amb|
};

namespace detail::cf {
/// The constraint matrix A (simplices x C * vertices, unknown v * C + c) of eq. 12.11.
template <int D>
Eigen::SparseMatrix<double> solid_constraints(const SolidBoundary<D>& b) {
  constexpr int C = D == 2 ? 1 : 3;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(b.simplex_count() * D * C);
  for (std::size_t s = 0; s < b.simplex_count(); ++s) {
    const auto& S = b.simplex(s);
    const auto row = static_cast<Eigen::Index>(s);
    if constexpr (D == 2) {
      t.emplace_back(row, S[1], 1.0);
      t.emplace_back(row, S[0], -1.0);
    } else {
      for (int k = 0; k < 3; ++k) {
        const Vec<D>& next = b.vertex(static_cast<std::size_t>(S[static_cast<std::size_t>((k + 1) % 3)]));
        const Vec<D>& prev = b.vertex(static_cast<std::size_t>(S[static_cast<std::size_t>((k + 2) % 3)]));
        for (int c = 0; c < C; ++c)
          t.emplace_back(row, static_cast<Eigen::Index>(S[static_cast<std::size_t>(k)]) * C + c,
                         0.5 * (next[c] - prev[c]));
      }
    }
  }
  Eigen::SparseMatrix<double> A(static_cast<Eigen::Index>(b.simplex_count()),
                                static_cast<Eigen::Index>(b.vertex_count()) * C);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

inline double relative_constraint_residual(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& y,
                                           const Eigen::VectorXd& row_norm) {
  if (A.rows() == 0) return 0.0;
  const Eigen::VectorXd r = A * y;
  const double scale = std::max(1.0, y.size() ? y.cwiseAbs().maxCoeff() : 0.0);
  double m = 0.0;
  for (Eigen::Index t = 0; t < r.size(); ++t)
    if (row_norm[t] > 0.0) m = std::max(m, std::abs(r[t]) / (row_norm[t] * scale));
  return m;
}
} // namespace detail::cf

/// Eq. 12.11 for one SolidBoundary: the constraint matrix and the factorization of the regularized
/// A A^T are built once (they depend on the mesh only), so a static solid pays only the refinement
/// passes (sparse products and triangular solves) per set of ambient values.
template <int D>
class SolidPotentialSolver {
public:
  static constexpr int C = D == 2 ? 1 : 3;

  explicit SolidPotentialSolver(const SolidBoundary<D>& b, const SolidPotentialOptions& options = {})
      : opt_(options), n_(static_cast<Eigen::Index>(b.vertex_count()) * C), components_(b.components()) {
    if (b.simplex_count() == 0) return;
    A_ = detail::cf::solid_constraints(b);
    At_ = A_.transpose();
    row_norm_.resize(A_.rows());
    for (Eigen::Index t = 0; t < A_.rows(); ++t)
      row_norm_[t] = At_.col(t).norm();
    Eigen::SparseMatrix<double> M = A_ * At_;
    M = 0.5 * (M + Eigen::SparseMatrix<double>(M.transpose())); // exactly symmetric for the factorization
    const double dmax = M.diagonal().cwiseAbs().maxCoeff();
    Eigen::SparseMatrix<double> I(M.rows(), M.rows());
    I.setIdentity();
    M += (opt_.regularization * (dmax > 0.0 ? dmax : 1.0)) * I;
    solver_ = std::make_shared<DirectSolver<double>>();
    solver_->compute(M);
  }

  [[nodiscard]] Eigen::Index unknowns() const { return n_; }

  /// The vertex potentials for ambient values psi_amb (vertex v, component c at v * C + c; C = 1 in
  /// 2D, 3 in 3D). Throws input_error for a non-finite or mis-sized psi_amb.
  [[nodiscard]] Eigen::VectorXd solve(const Eigen::VectorXd& psi_amb,
                                      SolidPotentialReport* report = nullptr) const {
    if (psi_amb.size() != n_)
      raise<input_error>("solid_vertex_potentials: ", psi_amb.size(), " ambient values for ", n_,
                         " unknowns");
    for (Eigen::Index k = 0; k < n_; ++k)
      if (!std::isfinite(psi_amb[k]))
        raise<input_error>("solid_vertex_potentials: ambient potential of vertex ", k / C, " component ",
                           k % C, " is not finite (", psi_amb[k], ")");
    SolidPotentialReport rep;
    rep.unknowns = n_;
    rep.constraints = A_.rows();
    rep.components = components_;
    Eigen::VectorXd y = psi_amb;
    if (rep.constraints == 0) {
      if (report) *report = rep;
      return y;
    }
    rep.initial_residual = detail::cf::relative_constraint_residual(A_, y, row_norm_);
    double res = rep.initial_residual;
    for (int it = 0; it < opt_.max_refinements && res > 0.0; ++it) {
      const Eigen::VectorXd lambda = solver_->solve(Eigen::VectorXd(A_ * y));
      const Eigen::VectorXd y2 = y - At_ * lambda;
      const double r2 = detail::cf::relative_constraint_residual(A_, y2, row_norm_);
      ++rep.refinements;
      if (!(r2 < res)) {
        if (r2 == res) y = y2;
        break; // stalled at round-off
      }
      y = y2;
      res = r2;
    }
    for (Eigen::Index k = 0; k < n_; ++k)
      if (!std::isfinite(y[k]))
        raise<solver_error>(
            "solid_vertex_potentials: the constrained least-squares solve produced a non-finite "
            "potential at vertex ",
            k / C);
    rep.constraint_residual = res;
    rep.max_change = (y - psi_amb).cwiseAbs().maxCoeff();
    if (report) *report = rep;
    return y;
  }

private:
  SolidPotentialOptions opt_;
  Eigen::Index n_ = 0;
  int components_ = 0;
  Eigen::SparseMatrix<double> A_, At_;
  Eigen::VectorXd row_norm_;
  std::shared_ptr<DirectSolver<double>> solver_;
};

/// The vertex potentials of eq. 12.11 for ambient values psi_amb (vertex v, component c at
/// v * C + c; C = 1 in 2D, 3 in 3D), factoring anew (SolidPotentialSolver reuses the factorization).
/// Throws input_error for a non-finite or mis-sized psi_amb.
template <int D>
Eigen::VectorXd solid_vertex_potentials(const SolidBoundary<D>& b, const Eigen::VectorXd& psi_amb,
                                        SolidPotentialReport* report = nullptr,
                                        const SolidPotentialOptions& options = {}) {
  constexpr int C = D == 2 ? 1 : 3;
  const Eigen::Index n = static_cast<Eigen::Index>(b.vertex_count()) * C;
  if (psi_amb.size() != n)
    raise<input_error>("solid_vertex_potentials: ", psi_amb.size(), " ambient values for ", n, " unknowns");
  return SolidPotentialSolver<D>(b, options).solve(psi_amb, report);
}

} // namespace anydim
