// Alternative potential reconstructions of Table 13.3 (thesis §13.4): dimensionally coupled and
// componentwise vector Poisson (Ando 2015), Silberman-style cell-by-cell + gauge -- all must give
// the same potential and interpolated velocity as sweep + boundary fix + gauge ("identical results",
// Fig. 13.8) to the solver tolerance, from divergence-free and (vector Poisson) divergent input.
#include "support.hpp"

#include <anydim/baseline/silberman.hpp>
#include <anydim/baseline/vector_poisson.hpp>

using namespace anydim;
using namespace cftest;

static_assert(PotentialReconstruction<PotentialSolver<2>> && PotentialReconstruction<PotentialSolver<3>>);
static_assert(PotentialReconstruction<CoupledVectorPoisson<3>> &&
              PotentialReconstruction<ComponentwiseVectorPoisson<3>>);
static_assert(PotentialReconstruction<SilbermanReconstruction<2>> &&
              PotentialReconstruction<SilbermanReconstruction<3>>);

namespace {
template <int D>
double max_potential_difference(const PotentialField<D>& a, const PotentialField<D>& b) {
  double m = 0;
  for (int c = 0; c < PotentialField<D>::components; ++c)
    a[c].for_each([&](const IVec<D>& i) { m = std::max(m, std::abs(a[c](i) - b[c](i))); });
  return m;
}
} // namespace

TEST_CASE_TEMPLATE("Silberman cell-by-cell: dpsi = u in 2D and 3D", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(9);
  const auto bc = ExteriorBoundary<D>::closed_box();
  const auto u = discrete_curl(random_potential<D>(lat, bc, 61));
  PotentialField<D> psi(lat);
  detail::cf::cell_by_cell_potential(u, psi);
  // Like the sweep: sums of O(n) fluxes per sample, 2 n^2 eps max|u| per face (n = longest axis + 1).
  const int n = lat.cells(D - 1) + 1;
  CHECK(max_face_difference(u, discrete_curl(psi)) <= 4.0 * n * n * eps * u.max_abs());
  if constexpr (D == 3) CHECK(psi[2].max_abs() > 0.1 * psi[0].max_abs()); // all components filled
}

TEST_CASE("reconstructions agree: sweep+gauge, coupled and componentwise vector Poisson, Silberman+gauge") {
  constexpr int D = 3;
  const auto lat = box_lattice<D>(10);
  const auto bc = ExteriorBoundary<D>::closed_box();
  const auto u = discrete_curl(random_potential<D>(lat, bc, 67));
  const double tol = 1e-10;
  PotentialOptions<D> po;
  po.gauge.tolerance = tol;
  po.divergence_tolerance = 1e-12;
  PotentialSolver<D> ours(lat, po);
  VectorPoissonOptions<D> vo;
  vo.solver.tolerance = tol;
  CoupledVectorPoisson<D> coupled(lat, vo);
  ComponentwiseVectorPoisson<D> componentwise(lat, vo);
  SilbermanOptions<D> so;
  so.gauge.tolerance = tol;
  so.divergence_tolerance = 1e-12;
  SilbermanReconstruction<D> silberman(lat, so);

  const auto& p0 = ours.solve(u);
  const auto& p1 = coupled.solve(u);
  const auto& p2 = componentwise.solve(u);
  const auto& p3 = silberman.solve(u);
  CHECK(coupled.report().converged);
  CHECK(componentwise.report().converged);
  const double pscale = p0.max_abs();
  // The Coulomb-gauge potential with psi_tan = 0 is unique; each is within the solves' relative
  // residual (1e-10), amplified by at most the Poisson condition number (~n^2 = 100): 1e-8 relative.
  CHECK(max_potential_difference(p0, p1) <= 1e-8 * pscale);
  CHECK(max_potential_difference(p0, p2) <= 1e-8 * pscale);
  CHECK(max_potential_difference(p0, p3) <= 1e-8 * pscale);
  // Interpolated velocities (Fig. 13.8 "identical results").
  const CurlFlow<D, 2> c0(p0), c1(p1), c2(p2), c3(p3);
  const double umax = u.max_abs();
  double d1 = 0, d2 = 0, d3 = 0;
  for (const auto& x : test_points<D>(lat, 2000, 17)) {
    const Vec<D> v = c0.velocity(x);
    d1 = std::max(d1, (c1.velocity(x) - v).norm());
    d2 = std::max(d2, (c2.velocity(x) - v).norm());
    d3 = std::max(d3, (c3.velocity(x) - v).norm());
  }
  MESSAGE("potential differences ", max_potential_difference(p0, p1) / pscale, " ",
          max_potential_difference(p0, p2) / pscale, " ", max_potential_difference(p0, p3) / pscale,
          "; velocity ", d1 / umax, " ", d2 / umax, " ", d3 / umax);
  // Velocity = derivatives of psi: the 1e-8 potential bound, relative to max|u| ~ pscale / h.
  CHECK(d1 <= 1e-8 * umax);
  CHECK(d2 <= 1e-8 * umax);
  CHECK(d3 <= 1e-8 * umax);
}

TEST_CASE("vector Poisson from divergent input equals projection + sweep + gauge") {
  constexpr int D = 3;
  const auto lat = box_lattice<D>(8);
  auto u = random_faces<D>(lat, 71);
  const double tol = 1e-11;
  VectorPoissonOptions<D> vo;
  vo.solver.tolerance = tol;
  ComponentwiseVectorPoisson<D> componentwise(lat, vo);
  const auto& pv = componentwise.solve(u); // curl^T u ignores the gradient part and wall fluxes
  PotentialOptions<D> po;
  po.project_first = true;
  po.projection.solver.tolerance = tol;
  po.gauge.tolerance = tol;
  PotentialSolver<D> ours(lat, po);
  const auto& p0 = ours.solve(u);
  double m = 0;
  for (int c = 0; c < 3; ++c)
    p0[c].for_each([&](const IVec<D>& i) { m = std::max(m, std::abs(p0[c](i) - pv[c](i))); });
  // Both solve the same projected problem to 1e-11 relative residual (condition ~n^2): 1e-8.
  CHECK(m <= 1e-8 * p0.max_abs());
}
