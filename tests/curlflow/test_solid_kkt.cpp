// Solid-vertex potentials (thesis eq. 12.11): the equality-constrained least squares with the
// redundant constraints every closed surface has solves without NaN, satisfies every simplex's
// zero-normal-curl constraint to round-off and is the orthogonal projection of the ambient values.
#include "test_solid_support.hpp"

#include <anydim/curlflow/solid_potential.hpp>

using namespace anydim;
using namespace cftest;

namespace {
template <int D>
Eigen::VectorXd random_values(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (auto& x : v)
    x = U(rng);
  return v;
}
} // namespace

TEST_CASE_TEMPLATE("solid KKT: redundant constraints, residual at round-off, orthogonal projection", C,
                   Case<2>, Case<3>) {
  constexpr int D = C::D;
  constexpr int Cn = potential_components<D>;
  // Two closed components (a ring: two in 2D, a torus in 3D; plus a star) and one simplex listed
  // twice: A has (at least) one redundant row per closed component plus the duplicate.
  auto b = ring_surface<D>(Vec<D>::Constant(0.3), 0.2, 0.07, 24)
               .merged(round_surface<D>(Vec<D>::Constant(0.8), 0.1, 16, 0.3, 4));
  {
    auto x = b.vertices();
    auto s = b.simplices();
    s.push_back(s.front());
    b = SolidBoundary<D>(std::move(x), std::move(s));
  }
  const auto A = detail::cf::solid_constraints(b);
  const Eigen::Index n = static_cast<Eigen::Index>(b.vertex_count()) * Cn;
  // Redundancy: the rows of one closed component sum to zero (the net flux of a curl through a
  // closed surface), up to the round-off of the vertex coordinates (eps).
  {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(n);
    const Eigen::SparseMatrix<double> At = A.transpose();
    for (Eigen::Index t = 0; t + 1 < A.rows(); ++t)
      if (b.component(static_cast<std::size_t>(t)) == b.component(0)) sum += At.col(t);
    CHECK(sum.cwiseAbs().maxCoeff() <= 16 * eps);
  }
  const Eigen::VectorXd amb = random_values<D>(n, 3);
  SolidPotentialReport rep;
  const Eigen::VectorXd y = solid_vertex_potentials(b, amb, &rep);
  MESSAGE("D=" << D << ": " << rep.constraints << " constraints, " << rep.unknowns << " unknowns, "
               << rep.components << " components, residual " << rep.initial_residual << " -> "
               << rep.constraint_residual << " in " << rep.refinements << " passes");
  CHECK(y.allFinite());
  CHECK(rep.components == (D == 2 ? 3 : 2));
  CHECK(rep.initial_residual > 0.1);
  // Relative constraint residual at round-off (eps-scale rows and values).
  CHECK(rep.constraint_residual <= 1e-14);
  // Optimality: amb - y lies in range(A^T), i.e. is orthogonal to every z with A z = 0; the
  // constrained solution of any other data is such a z. Orthogonality to round-off of the sums.
  const Eigen::VectorXd z = solid_vertex_potentials(b, random_values<D>(n, 4));
  CHECK(std::abs((amb - y).dot(z)) <= 1e-12 * (amb - y).norm() * z.norm() * std::sqrt(double(n)));
  // And y is no farther from amb than z is (the minimum-distance property of eq. 12.11).
  CHECK((amb - y).norm() <= (amb - z).norm());
  if constexpr (D == 2) {
    // 2D: one constant per component, the mean of the ambient values over its vertices.
    for (int c = 0; c < b.components(); ++c) {
      double s = 0, lo = 1e300, hi = -1e300;
      int m = 0;
      std::vector<char> seen(b.vertex_count(), 0);
      for (std::size_t t = 0; t < b.simplex_count(); ++t)
        if (b.component(t) == c)
          for (int v : b.simplex(t))
            if (!seen[static_cast<std::size_t>(v)]) {
              seen[static_cast<std::size_t>(v)] = 1;
              s += amb[v];
              ++m;
              lo = std::min(lo, y[v]);
              hi = std::max(hi, y[v]);
            }
      CHECK(hi - lo <= 1e-14);
      CHECK(std::abs(lo - s / m) <= 1e-14);
    }
  }
}

TEST_CASE("solid KKT: bad input raises input_error") {
  const auto b = round_surface<2>(Vec<2>(0, 0), 1.0, 8);
  CHECK_THROWS_AS((void)solid_vertex_potentials(b, Eigen::VectorXd::Zero(3)), input_error);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(8);
  v[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS((void)solid_vertex_potentials(b, v), input_error);
  CHECK_THROWS_AS(SolidBoundary<2>({Vec<2>(0, 0), Vec<2>(1, 0)}, {{0, 2}}), input_error);
  CHECK_THROWS_AS(SolidBoundary<2>({Vec<2>(0, 0), Vec<2>(1, 0)}, {{1, 1}}), input_error);
  CHECK_THROWS_AS(SolidBoundary<2>({Vec<2>(0, std::nan("")), Vec<2>(1, 0)}, {{0, 1}}), input_error);
}
