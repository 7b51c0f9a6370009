// LatticePoisson: the matrix-free operator equals its sparse matrix, Dirichlet elimination,
// connected components and the floating (constant null space) detection, input validation.
#include "solver_test_util.hpp"

#include <anydim/solver.hpp>
#include <doctest/doctest.h>

#include <limits>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
LatticePoisson<D> random_problem(const IVec<D>& n, unsigned seed) {
  LatticePoisson<D> P(n);
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::int64_t o = 0; o < P.size(); ++o) {
    const IVec<D> i = P.index(o);
    for (int a = 0; a < D; ++a)
      if (i[a] + 1 < n[a]) P.weights(a)[static_cast<std::size_t>(o)] = u(g) < 0.2 ? 0.0 : u(g);
    P.diagonal_terms()[static_cast<std::size_t>(o)] = u(g) < 0.9 ? 0.0 : u(g);
    P.active_mask()[static_cast<std::size_t>(o)] = u(g) < 0.15 ? 0 : 1;
  }
  return P;
}
} // namespace

TEST_CASE_TEMPLATE("LatticePoisson::apply equals to_sparse() on active samples", DimT, Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  IVec<D> n;
  for (int a = 0; a < D; ++a)
    n[a] = 5 + 2 * a;
  const auto P = random_problem<D>(n, 17);
  const Eigen::SparseMatrix<double> A = P.to_sparse();
  const DenseVector<double> x = test::random_vector<double>(P.size(), 3);
  DenseVector<double> y;
  P.apply(x, y);
  // Same sums in a different order: round-off only (entries O(1), at most 2D+1 terms).
  CHECK((P.gather(y) - A * P.gather(x)).norm() <= 1e-13 * x.norm());
  for (std::int64_t o = 0; o < P.size(); ++o)
    if (!P.is_active(o)) CHECK(y[o] == 0.0);
  // Symmetric, and the diagonal is the row sum of |off-diagonal| plus c (graph Laplacian + c).
  CHECK((A - Eigen::SparseMatrix<double>(A.transpose())).norm() == 0.0);
  const DenseVector<double> d = P.gather(P.diagonal_vector());
  CHECK((d - A.diagonal()).norm() <= 1e-14 * d.norm());
  // A random problem is positive semi-definite: x^T A x = sum w (x_i - x_j)^2 + sum c x^2 >= 0.
  CHECK(P.gather(x).dot(A * P.gather(x)) >= 0.0);
}

TEST_CASE_TEMPLATE("cells() and nodes() builders give the standard 2D+1-point Laplacian", DimT, Dim<2>,
                   Dim<3>) {
  constexpr int D = DimT::D;
  IVec<D> c;
  c.fill(6);
  const Lattice<D> lat(c, 0.25);
  const auto Pc = LatticePoisson<D>::cells(lat);
  const auto Pn = LatticePoisson<D>::nodes(lat);
  CHECK(Pc.extent() == lat.cells());
  CHECK(Pn.extent(0) == 7);
  IVec<D> mid;
  mid.fill(3);
  // Interior row: diagonal 2D / h^2, neighbours -1/h^2; a constant is in the kernel (Neumann box).
  CHECK(Pc.diagonal_vector()[Pc.offset(mid)] == doctest::Approx(2 * D * 16.0));
  DenseVector<double> one = DenseVector<double>::Ones(Pc.size()), y;
  Pc.apply(one, y);
  CHECK(y.cwiseAbs().maxCoeff() == 0.0);
  // Corner cell of the closed box has D neighbours.
  CHECK(Pc.diagonal_vector()[0] == doctest::Approx(D * 16.0));
  // An open wall adds its coupling to the wall cells only.
  auto Po = Pc;
  Po.add_dirichlet_wall(D - 1, 1, 16.0);
  IVec<D> top = mid;
  top[D - 1] = 5;
  CHECK(Po.diagonal(top) == 16.0);
  CHECK(Po.diagonal(mid) == 0.0);
}

TEST_CASE_TEMPLATE("eliminate(): Dirichlet samples fold into c and the rhs", DimT, Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  IVec<D> c;
  c.fill(D == 2 ? 9 : 5);
  auto P = LatticePoisson<D>::nodes(Lattice<D>(c, 0.1));
  // Any x on all nodes; b = (A x) with nothing eliminated; eliminating the boundary with the
  // values of x leaves a system whose unique solution is x on the interior.
  const DenseVector<double> x = test::random_vector<double>(P.size(), 21);
  DenseVector<double> b;
  P.apply(x, b);
  P.eliminate_boundary([&](const IVec<D>& i) { return x[P.offset(i)]; }, b);
  CHECK(P.components().floating_count() == 0);
  const Eigen::SparseMatrix<double> A = P.to_sparse();
  EigenLDLT<double> s(A);
  const DenseVector<double> xi = s.solve(P.gather(b));
  // kappa(A) of this small Dirichlet problem is < 100: 1e-12 is round-off with a wide margin.
  CHECK((xi - P.gather(x)).norm() <= 1e-12 * x.norm());
  // Eliminating an already inactive sample is a no-op.
  const auto c_before = P.diagonal_terms();
  P.eliminate(IVec<D>{}, 5.0, b);
  CHECK(P.diagonal_terms() == c_before);
}

TEST_CASE_TEMPLATE("components(): floating regions are detected", DimT, Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  IVec<D> c;
  c.fill(8);
  auto P = LatticePoisson<D>::cells(Lattice<D>(c, 1.0 / 8));
  auto comp = P.components();
  CHECK(comp.count() == 1);
  CHECK(comp.floating_count() == 1);
  CHECK(comp.size[0] == P.size());
  // A solid slab at i_0 = 3 (inactive cells) cuts the box in two floating regions.
  for (std::int64_t o = 0; o < P.size(); ++o)
    if (P.index(o)[0] == 3) P.active_mask()[static_cast<std::size_t>(o)] = 0;
  comp = P.components();
  CHECK(comp.count() == 2);
  CHECK(comp.floating_count() == 2);
  CHECK(comp.label[0] != comp.label[static_cast<std::size_t>(P.size() - 1)]);
  CHECK(comp.label[static_cast<std::size_t>(P.offset([] {
    IVec<D> i{};
    i[0] = 3;
    return i;
  }()))] == -1);
  // An open wall on the high side of axis 0 grounds only the right region.
  P.add_dirichlet_wall(0, 1, 64.0);
  comp = P.components();
  CHECK(comp.count() == 2);
  CHECK(comp.floating_count() == 1);
  CHECK(comp.floating[static_cast<std::size_t>(comp.label[0])] == 1);
  // Zero weights (closed faces) disconnect as well as inactive samples do.
  auto Q = LatticePoisson<D>::cells(Lattice<D>(c, 1.0 / 8));
  for (std::int64_t o = 0; o < Q.size(); ++o)
    if (Q.index(o)[1] == 4) Q.weights(1)[static_cast<std::size_t>(o)] = 0.0;
  CHECK(Q.components().floating_count() == 2);
}

TEST_CASE("LatticePoisson rejects invalid coefficients with where they are") {
  LatticePoisson<2> P({4, 3});
  CHECK_THROWS_AS(P.set_weight(0, {3, 0}, 1.0), input_error); // link leaves the box
  CHECK_THROWS_AS(P.set_weight(1, {0, 0}, -1.0), input_error);
  CHECK_THROWS_AS(P.set_diagonal({0, 0}, std::numeric_limits<double>::quiet_NaN()), input_error);
  CHECK_THROWS_AS(static_cast<void>(P.weight(0, {4, 0})), input_error);
  CHECK_THROWS_AS(LatticePoisson<3>({4, 0, 2}), input_error);
  P.weights(1)[static_cast<std::size_t>(P.offset({1, 2}))] = 1.0; // raw write past the last layer
  CHECK_THROWS_WITH_AS(P.validate(), doctest::Contains("(1, 2)"), input_error);
  P.weights(1)[static_cast<std::size_t>(P.offset({1, 2}))] = 0.0;
  P.weights(0)[static_cast<std::size_t>(P.offset({1, 1}))] = -2.0;
  CHECK_THROWS_WITH_AS(P.validate(), doctest::Contains("(1, 1)"), input_error);
}
