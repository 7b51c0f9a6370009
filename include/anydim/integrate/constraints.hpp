#pragma once
// The equality-constraint hook of ImplicitEuler (hard connections, thesis eq. 5.1 / 5.6; the KKT
// Newton step is documented at ImplicitEuler::set_constraints).
#include <Eigen/SparseCore>

#include <vector>

namespace anydim {

/// Equality constraints C(x) = 0 over the model's DOFs, imposed in every Newton solve of ImplicitEuler
/// (the hard connections of thesis eq. 5.1 / 5.6: connect/hard_constraint.hpp's HardConstraintSet).
/// Installed with ImplicitEuler::set_constraints; without it the solver takes the unconstrained path
/// unchanged (nothing is evaluated or allocated for constraints).
class EqualityConstraints {
public:
  virtual ~EqualityConstraints() = default;
  [[nodiscard]] virtual int rows() const = 0;
  /// C(x) (rows()) and its Jacobian (rows() x DOF count); false where a constraint is undefined.
  virtual bool evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& C,
                        Eigen::SparseMatrix<double>& J) const = 0;
  /// Appends the triplets (global DOF indices) of sum_k lambda_k Hess C_k(x); false where undefined.
  virtual bool lagrangian_hessian(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda,
                                  std::vector<Eigen::Triplet<double>>& out) const = 0;
  /// Solves the KKT system K step = rhs (symmetric indefinite: the free DOFs, then the constraint
  /// rows); false when K is singular. The constraint set owns the indefinite solver, so an integrator
  /// without constraints instantiates none (detail::solve_kkt_lu is the shipped one).
  virtual bool solve_kkt(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& rhs,
                         Eigen::VectorXd& step) const = 0;
};

namespace detail {
/// KKT assembly helpers shared by ImplicitEuler's constrained Newton and connect's solve_static_hard:
/// triplets over the free DOFs (free_index[d] = free number of DOF d, or -1) of
///   [ H  J^T ]
///   [ J   0  ]   with the constraint rows after the nf free DOFs.
/// Appends the global-DOF triplets `in` restricted to the free DOFs.
inline void append_free_block(const std::vector<Eigen::Triplet<double>>& in,
                              const std::vector<int>& free_index, std::vector<Eigen::Triplet<double>>& out) {
  for (const auto& t : in) {
    const int a = free_index[static_cast<std::size_t>(t.row())],
              b = free_index[static_cast<std::size_t>(t.col())];
    if (a >= 0 && b >= 0) out.emplace_back(a, b, t.value());
  }
}
/// Appends J (rows nf + k, free columns) and its transpose.
inline void append_constraint_jacobian(const Eigen::SparseMatrix<double>& J,
                                       const std::vector<int>& free_index, int nf,
                                       std::vector<Eigen::Triplet<double>>& out) {
  for (int k = 0; k < J.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator e(J, k); e; ++e) {
      const int b = free_index[static_cast<std::size_t>(e.col())];
      if (b < 0) continue;
      out.emplace_back(nf + static_cast<int>(e.row()), b, e.value());
      out.emplace_back(b, nf + static_cast<int>(e.row()), e.value());
    }
}
} // namespace detail

} // namespace anydim
