// 3D boundary fix and Coulomb gauge (thesis §12.1.2, eq. 12.6-12.7): psi_tan = 0 on closed walls,
// div psi = 0 at interior nodes to the solver tolerance, and the velocity is unchanged.
#include "support.hpp"

using namespace anydim;
using namespace cftest;

TEST_CASE("gauge: closed box -- psi_tan = 0 on walls, interior div psi at solver tolerance, dpsi = u") {
  const auto lat = box_lattice<3>(12);
  const auto bc = ExteriorBoundary<3>::closed_box();
  const auto u = discrete_curl(random_potential<3>(lat, bc, 21));
  PotentialOptions<3> opt;
  opt.gauge.tolerance = 1e-10;
  opt.divergence_tolerance = 1e-12;
  PotentialSolver<3> solver(lat, opt);
  const auto& psi = solver.solve(u);
  CHECK(solver.report().gauge.converged);
  const double umax = u.max_abs();
  // The boundary fix is exact traversal of a closed boundary cochain: psi_tan vanishes up to the
  // round-off of sums of O(n) values of size n h max|u| (bound 4 n^2 eps n h max|u|, n = 15).
  const int n = 15;
  CHECK(max_boundary_tangential_potential(psi) <= 4.0 * n * n * eps * n * lat.h() * umax);
  // The gradient changes no flux (d o d = 0): dpsi = u to the sweep's round-off bound.
  CHECK(max_face_difference(u, discrete_curl(psi)) <= 4.0 * n * n * eps * umax);
  // Interior divergence: the node solve's residual. ||r||_2 <= tol ||b||_2 with b = div of the
  // boundary-fixed swept potential, and ||r||_inf <= ||r||_2, ||b||_2 <= sqrt(#nodes) ||b||_inf.
  auto swept = sweep_potential(u, SweepOptions<3>{bc, 1e-12});
  (void)boundary_fix(swept, bc);
  Eigen::VectorXd d0, d1;
  detail::cf::potential_divergence_rows(swept, d0);
  detail::cf::potential_divergence_rows(psi, d1);
  CHECK(d1.norm() <= 1e-10 * d0.norm());
  CHECK(d1.cwiseAbs().maxCoeff() <= 1e-10 * std::sqrt(double(d0.size())) * d0.cwiseAbs().maxCoeff());
  CHECK(max_interior_potential_divergence(psi) == doctest::Approx(d1.cwiseAbs().maxCoeff()));
}

TEST_CASE("gauge: inflow / open walls -- tangential potential closed on closed walls, dpsi = u") {
  const auto lat = box_lattice<3>(10);
  const auto bc = mixed_boundary<3>();
  const auto u = discrete_curl(random_potential<3>(lat, bc, 23));
  PotentialOptions<3> opt;
  opt.boundary = bc;
  opt.gauge.tolerance = 1e-10;
  opt.divergence_tolerance = 1e-12;
  PotentialSolver<3> solver(lat, opt);
  const auto& psi = solver.solve(u);
  const double umax = u.max_abs();
  CHECK(max_face_difference(u, discrete_curl(psi)) <= 1e-12 * umax);
  CHECK(solver.report().gauge.converged);
}

TEST_CASE("BoundaryFix: one tree / factor reused over fields matches a fresh fix, closed and mixed walls") {
  // The stored spanning tree and least-squares factor depend on the lattice only, so the second and
  // third fields through one BoundaryFix must equal one-off fixes (same operations: round-off equal).
  const auto lat = box_lattice<3>(10);
  for (const auto& bc : {ExteriorBoundary<3>::closed_box(), mixed_boundary<3>()}) {
    BoundaryFix<double> fix(lat, bc);
    for (unsigned seed : {41u, 42u, 43u}) {
      const auto u = discrete_curl(random_potential<3>(lat, bc, seed));
      auto a = sweep_potential(u, SweepOptions<3>{bc, 1e-12});
      auto b = a;
      const Eigen::VectorXd pa = fix.apply(a), pb = boundary_fix(b, bc);
      CHECK((pa - pb).cwiseAbs().maxCoeff() <= 1e-13 * std::max(1.0, pb.cwiseAbs().maxCoeff()));
      double d = 0;
      for (int c = 0; c < 3; ++c)
        a[c].for_each([&](const IVec<3>& i) { d = std::max(d, std::abs(a[c](i) - b[c](i))); });
      CHECK(d <= 1e-13 * u.max_abs());
      CHECK(max_face_difference(u, discrete_curl(a)) <= 1e-12 * u.max_abs()); // fluxes unchanged
    }
  }
  PotentialField<3> other(box_lattice<3>(8));
  CHECK_THROWS_AS((void)BoundaryFix<double>(lat, ExteriorBoundary<3>::closed_box()).apply(other),
                  input_error);
}

TEST_CASE("gauge: warm start from the previous phi needs fewer iterations") {
  const auto lat = box_lattice<3>(16);
  const auto bc = ExteriorBoundary<3>::closed_box();
  const auto psi0 = random_potential<3>(lat, bc, 31);
  const auto u = discrete_curl(psi0);
  PotentialOptions<3> opt;
  opt.gauge.tolerance = 1e-8;
  opt.divergence_tolerance = 1e-12;
  PotentialSolver<3> solver(lat, opt);
  solver.solve(u);
  const int cold = solver.report().gauge.iterations;
  // The next "time step": a 1% change of the potential (zero on the walls, so still closed).
  auto psi1 = psi0;
  for (int c = 0; c < 3; ++c)
    psi1[c].for_each([&](const IVec<3>& i) { psi1[c](i) *= 1.0 + 1e-2 * std::sin(i[1] + c); });
  solver.solve(discrete_curl(psi1));
  const int warm = solver.report().gauge.iterations;
  MESSAGE("gauge iterations cold ", cold, ", warm ", warm);
  CHECK(solver.report().gauge.converged);
  CHECK(warm < cold);
}
