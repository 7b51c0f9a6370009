// Cut-cell sweeping, extrapolation into solids and the approximate gauge through solids (thesis
// §11.2.1-11.2.2 eq. 11.6, §12.2.1-12.2.2 eq. 12.8-12.9; docs/design.md §1.2-1.3): the uniform sweep fed the
// stretched fluxes W u of the cut-cell projection. Zero flux through fully solid edges/faces is what
// copies psi along grid lines through a solid (the §11.2.2 extrapolation rule), so the 2D potential
// is one constant on every solid node of a static solid, and the sweep's entry and exit values
// through a solid agree.
#include "test_solid_support.hpp"

using namespace anydim;
using namespace cftest;

TEST_CASE_TEMPLATE("solid cut cells: d psi reproduces the stretched cut-cell fluxes W u", C, Case<2>,
                   Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  Vec<D> c = Vec<D>::Constant(0.3);
  c[0] = 0.2;
  const auto f = cut_cell_flow<D>(lat, c, 0.22, 3);
  const double umax = f.flux.max_abs();
  REQUIRE(umax > 0.1);
  // The input is divergence free to the projection tolerance (1e-13 relative to ||F||_2).
  CHECK(f.report.input_divergence <= 1e-10 * umax / lat.h());
  // Round-off of the line sums (test_sweep.cpp: 2 n^2 eps max|u|) plus the divergence left by the
  // projection, accumulated along one line (n h max|div|); the 3D gauge adds a gradient, which the
  // curl annihilates up to the same round-off.
  const int n = lat.cells(D - 1) + 1;
  const double bound = 2.0 * n * n * eps * umax * 4 + n * lat.h() * f.report.input_divergence;
  CHECK(max_face_difference(f.flux, discrete_curl(f.psi)) <= bound);
  // Fully solid faces carry no flux, so the curl vanishes there too (W = 0).
  int solid_faces = 0;
  for (int a = 0; a < D; ++a)
    f.geometry->face_fractions()[a].for_each(
        [&](const IVec<D>& i) { solid_faces += f.geometry->face_fractions()[a](i) == 0.0; });
  CHECK(solid_faces > 0);
}

TEST_CASE("solid cut cells: 2D psi is one constant on the solid (entry = exit of every sweep line)") {
  const auto lat = box_lattice<2>(24);
  const auto f = cut_cell_flow<2>(lat, Vec<2>(0.2, 0.35), 0.2, 5);
  const auto& phi = f.ls.values();
  double lo = 1e300, hi = -1e300;
  int solid = 0;
  phi.for_each([&](const IVec<2>& i) {
    if (phi(i) > 0.0) return;
    ++solid;
    lo = std::min(lo, f.psi[0](i));
    hi = std::max(hi, f.psi[0](i));
  });
  REQUIRE(solid > 20);
  // Two solid nodes are reached from the first slab by line sums of at most n terms of size
  // <= h max|W u| each, differing only by fluxes through W = 0 edges (exactly 0): what remains is
  // the round-off of two such sums, bounded by 2 n^2 eps h max|W u| (as in test_sweep.cpp).
  const int n = lat.cells(0) + lat.cells(1) + 2;
  CHECK(hi - lo <= 2.0 * n * n * eps * lat.h() * f.flux.max_abs());
  // And the fluid nodes are not constant (the flow is not trivial).
  CHECK(f.psi[0].max_abs() > 10 * (hi - lo) + 1e-3);
}

TEST_CASE("solid cut cells: 3D approximate gauge through the solid (sec. 12.2.2)") {
  const auto lat = box_lattice<3>(12);
  const auto f = cut_cell_flow<3>(lat, Vec<3>(0.2, 0.3, 0.35), 0.22, 7);
  // The Coulomb gauge is solved on the whole uniform grid, solid interior included (zero flux on
  // interior solid faces): div psi = 0 at interior nodes to the MGPCG tolerance (1e-10 relative
  // to the right-hand side ||div psi_swept||, which is bounded by 6 max|psi| / h per node).
  const double res = max_interior_potential_divergence(f.psi);
  CHECK(f.report.gauge.converged);
  CHECK(res <= 1e-7 * f.psi.max_abs() / lat.h());
}
