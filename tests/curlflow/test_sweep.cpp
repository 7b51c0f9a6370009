// Parallel sweeping (thesis §11.1.1, §12.1.1; docs/design.md §1.2): dpsi = u for discretely divergence-free
// face velocities in 2D and 3D from one code path, every wall type, and the input checks.
#include "support.hpp"

#include <string>

using namespace anydim;
using namespace cftest;

TEST_CASE_TEMPLATE("sweep: discrete curl of the swept potential reproduces d(random potential)", C, Case<2>,
                   Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(12);
  for (const auto& bc : {ExteriorBoundary<D>::closed_box(), mixed_boundary<D>()}) {
    const auto psi0 = random_potential<D>(lat, bc, 11);
    const auto u = discrete_curl(psi0);
    SweepOptions<D> opt;
    opt.boundary = bc;
    opt.divergence_tolerance = 1e-12; // d o d = 0: the input's divergence is round-off
    const auto psi = sweep_potential(u, opt);
    const auto u2 = discrete_curl(psi);
    // Line integration accumulates at most n partial sums of size <= n h max|u| (n = longest axis),
    // each rounded with relative error eps; differencing two of them and dividing by h bounds the
    // face error by 2 n^2 eps max|u|.
    const int n = lat.cells(D - 1) + 1;
    CHECK(max_face_difference(u, u2) <= 2.0 * n * n * eps * u.max_abs());
    if constexpr (D == 3) {
      // psi_z = 0 by construction (eq. 12.3 sweep, Fig. 12.2).
      CHECK(psi.by_set(edge_set(2)).max_abs() == 0.0);
    }
  }
}

TEST_CASE_TEMPLATE("sweep: projected random fields, inflow/outflow and open walls", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(10);
  for (const auto& bc : {ExteriorBoundary<D>::closed_box(), mixed_boundary<D>()}) {
    auto u = random_faces<D>(lat, 5);
    if (!bc.any_open()) {
      // Balance the inflow through the low x wall by the high x wall (zero net flux).
      auto& ux = normal_component(u, 0);
      IVec<D> lo{}, hi = ux.extents();
      hi[0] = 1;
      for_each_index<D>(lo, hi, [&](const IVec<D>& i) {
        IVec<D> j = i;
        j[0] = lat.cells(0);
        ux(j) = ux(i);
      });
    }
    ProjectionOptions po;
    po.solver.tolerance = 1e-13;
    po.solver.max_iterations = 400;
    project_divergence_free(u, bc, po);
    const auto chk = validate_face_velocity(u, bc, -1.0, 0.0);
    // Projection leaves a residual divergence; the sweep matches every face except the slab-normal
    // faces away from the first slab, whose error is the divergence accumulated along one line
    // (<= n h max|div|), plus the 2 n^2 eps round-off bound of the exact case.
    auto div = divergence(u);
    const double maxdiv = div.max_abs();
    SweepOptions<D> opt;
    opt.boundary = bc;
    opt.divergence_tolerance = 1e-9;
    const auto psi = sweep_potential(u, opt);
    const int n = lat.cells(D - 1) + 1;
    const double bound = n * lat.h() * maxdiv + 2.0 * n * n * eps * chk.max_speed;
    CHECK(max_face_difference(u, discrete_curl(psi)) <= bound);
    CHECK(maxdiv <= 1e-10 * chk.max_speed / lat.h()); // the projection itself reached round-off scale
  }
}

TEST_CASE_TEMPLATE("sweep: project_first gives a potential of the projected field", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(8);
  const auto bc = mixed_boundary<D>();
  const auto u = random_faces<D>(lat, 9);
  SweepOptions<D> opt;
  opt.boundary = bc;
  opt.project_first = true;
  const auto psi = sweep_potential(u, opt);
  const auto v = discrete_curl(psi);
  // The curl of any potential is divergence free to round-off (d o d = 0), and the inflow walls
  // keep their prescribed flux through the projection.
  CHECK(divergence(v).max_abs() <= 64 * eps * v.max_abs() / lat.h());
  const auto& ux = normal_component(u, 0);
  const auto& vx = normal_component(v, 0);
  double wall = 0;
  ux.for_each([&](const IVec<D>& i) {
    if (i[0] == 0) wall = std::max(wall, std::abs(ux(i) - vx(i)));
  });
  CHECK(wall <= 1e-9 * u.max_abs());
}

TEST_CASE_TEMPLATE("sweep: bad input raises input_error naming what and where", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(6);
  const auto bc = ExteriorBoundary<D>::closed_box();
  auto u = discrete_curl(random_potential<D>(lat, bc, 3));
  SweepOptions<D> opt;
  opt.divergence_tolerance = 1e-10;
  SUBCASE("divergent cell") {
    IVec<D> f{};
    for (int a = 0; a < D; ++a)
      f[a] = 2;
    normal_component(u, 0)(f) += 0.5; // changes the divergence of cells (1,2,..) and (2,2,..)
    std::string msg;
    try {
      (void)sweep_potential(u, opt);
    } catch (const input_error& e) {
      msg = e.what();
    }
    CHECK(msg.find("not discretely divergence free") != std::string::npos);
    CHECK((msg.find("cell (1, 2") != std::string::npos || msg.find("cell (2, 2") != std::string::npos));
  }
  SUBCASE("NaN velocity") {
    IVec<D> f{};
    f[0] = 3;
    normal_component(u, D - 1)(f) = std::numeric_limits<double>::quiet_NaN();
    std::string msg;
    try {
      (void)sweep_potential(u, opt);
    } catch (const input_error& e) {
      msg = e.what();
    }
    CHECK(msg.find("not finite") != std::string::npos);
    CHECK(msg.find("(3, 0") != std::string::npos);
  }
  SUBCASE("flux through a closed wall") {
    IVec<D> f{};
    f[1] = 1;
    normal_component(u, 0)(f) = 0.25;
    CHECK_THROWS_AS((void)sweep_potential(u, opt), input_error);
  }
  SUBCASE("net inflow without outflow") {
    auto bc2 = ExteriorBoundary<D>::closed_box();
    bc2.set(0, 0, WallType::inflow);
    auto v = u;
    auto& vx = normal_component(v, 0);
    IVec<D> lo{}, hi = vx.extents();
    hi[0] = 1;
    for_each_index<D>(lo, hi, [&](const IVec<D>& i) { vx(i) = 1.0; });
    opt.boundary = bc2;
    std::string msg;
    try {
      (void)sweep_potential(v, opt);
    } catch (const input_error& e) {
      msg = e.what();
    }
    CHECK(msg.find("net flux") != std::string::npos);
    opt.project_first = true; // no open wall: the projection cannot fix a net inflow either
    CHECK_THROWS_AS((void)sweep_potential(v, opt), input_error);
  }
}
