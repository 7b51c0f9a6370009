// Solver concepts: models satisfy them, near misses do not (compiling this file is the test).
#include <anydim/solver.hpp>

#include <Eigen/SparseCore>

namespace solver_concepts_test {
using namespace anydim;

// ---- LinearOperator --------------------------------------------------------------------------
static_assert(LinearOperator<SparseMatrixOperator<double>> && LinearOperator<SparseMatrixOperator<float>>);
static_assert(LinearOperator<LatticePoisson<2>> && LinearOperator<LatticePoisson<3, float>>);
struct OperatorWithoutScalar { // near miss: no Scalar type
  Eigen::Index rows() const { return 1; }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const { y = x; }
};
static_assert(!LinearOperator<OperatorWithoutScalar>);
struct OperatorWithoutRows { // near miss: no rows()
  using Scalar = double;
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const { y = x; }
};
static_assert(!LinearOperator<OperatorWithoutRows>);
struct IntegerOperator { // near miss: Scalar is not a floating-point type
  using Scalar = int;
  Eigen::Index rows() const { return 1; }
  void apply(const Eigen::VectorXi& x, Eigen::VectorXi& y) const { y = x; }
};
static_assert(!LinearOperator<IntegerOperator>);
struct NonConstApplyOperator { // near miss: apply must work on a const operator
  using Scalar = double;
  Eigen::Index rows() const { return 1; }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) { y = x; }
};
static_assert(!LinearOperator<NonConstApplyOperator>);

// ---- Preconditioner --------------------------------------------------------------------------
static_assert(Preconditioner<IdentityPreconditioner<double>> && Preconditioner<JacobiPreconditioner<float>>);
static_assert(Preconditioner<MultigridPreconditioner<2>> &&
              Preconditioner<MultigridPreconditioner<3, float>>);
struct PreconditionerWrongVector { // near miss: applies to a fixed-size vector only
  using Scalar = double;
  void apply(const Eigen::Vector3d& r, Eigen::Vector3d& z) { z = r; }
};
static_assert(!Preconditioner<PreconditionerWrongVector>);
struct PreconditionerReturningZ { // near miss: z = p.apply(r) instead of p.apply(r, z)
  using Scalar = double;
  Eigen::VectorXd apply(const Eigen::VectorXd& r) { return r; }
};
static_assert(!Preconditioner<PreconditionerReturningZ>);
struct PreconditionerWithoutScalar { // near miss: no Scalar type
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = r; }
};
static_assert(!Preconditioner<PreconditionerWithoutScalar>);

// ---- LinearSolver ----------------------------------------------------------------------------
static_assert(LinearSolver<EigenLDLT<double>> && LinearSolver<EigenLDLT<float>>);
static_assert(LinearSolver<SparseConjugateGradient<double>>);
static_assert(LinearSolver<SparseConjugateGradient<float, IdentityPreconditioner<float>>>);
static_assert(LinearSolver<DirectSolver<double>>);
#if defined(ANYDIM_HAS_SUITESPARSE)
static_assert(LinearSolver<CholmodLLT<double>> && LinearSolver<CholmodLLT<float>>);
static_assert(LinearSolver<SpqrSolver<double>>);
#endif
// Near misses: Eigen's own solvers have compute/solve but no SolveReport; a matrix-free CG has
// no compute(SparseMatrix); MultigridPCG works on a LatticePoisson, not on a sparse matrix.
static_assert(!LinearSolver<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>);
static_assert(!LinearSolver<ConjugateGradient<LatticePoisson<2>>>);
static_assert(!LinearSolver<MultigridPCG<3>>);

// ---- class constraints ------------------------------------------------------------------------
template <int D>
concept lattice_poisson_exists = requires {
  typename LatticePoisson<D>;
  LatticePoisson<D>::dimension;
};
static_assert(lattice_poisson_exists<2> && lattice_poisson_exists<3> && !lattice_poisson_exists<4>);
template <class T>
concept cg_for = requires {
  typename ConjugateGradient<T>;
};
static_assert(cg_for<SparseMatrixOperator<double>> && !cg_for<OperatorWithoutRows>);
} // namespace solver_concepts_test
