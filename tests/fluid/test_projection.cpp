// Cut-cell pressure projection (eq. 9.5-9.10, Ng et al. 2009) on LatticePoisson + MultigridPCG.
#include "support.hpp"

#include <anydim/fluid/forces.hpp>
#include <anydim/fluid/projection.hpp>
#include <anydim/grid/level_set_shapes.hpp>

#include <doctest/doctest.h>

#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
FaceField<D> random_velocity(const Lattice<D>& lat, unsigned seed) {
  FaceField<D> u(lat);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int c = 0; c < FaceField<D>::components; ++c)
    u[c].for_each([&](const IVec<D>& i) { u[c](i) = U(rng); });
  return u;
}
template <int D>
auto sphere_solid() {
  return Sphere<D>(Vec<D>::Constant(0.45), 0.21);
}
template <int D>
auto union_of_boxes() {
  Vec<D> a = Vec<D>::Constant(0.2), b = Vec<D>::Constant(0.5), c = Vec<D>::Constant(0.45),
         d = Vec<D>::Constant(0.8);
  a[0] = 0.13, d[0] = 0.71;
  return unite(Box<D>(a, b), Box<D>(c, d)); // two overlapping, off-grid boxes
}
} // namespace

TEST_CASE_TEMPLATE("projection makes the cut-cell divergence vanish in every fluid cell", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(D == 2 ? 40 : 16);
  const auto ls_sphere = NodeLevelSet<D>::sample(lat, sphere_solid<D>());
  const auto ls_boxes = NodeLevelSet<D>::sample(lat, union_of_boxes<D>());
  for (const auto* ls : {&ls_sphere, &ls_boxes})
    for (bool open_top : {false, true}) {
      const CutCellGeometry<D> g(*ls);
      REQUIRE(g.cut_cells() > 0);
      auto walls = ExteriorBoundary<D>::closed_box();
      if (open_top) walls.set(D - 1, 1, WallType::open);
      CutCellProjection<D> P(g, walls);
      auto u = random_velocity<D>(lat, 3);
      CellField<D> p(lat);
      const FaceField<D> u0 = u;
      const double before = cut_cell_divergence<D>(u, g)[0].max_abs();
      const auto rep = P.project(u, p, 0.01);
      const CellField<D> p0 = p;
      CHECK(rep.solve.converged);
      CHECK(rep.solve.null_space_dimension == (open_top ? 0 : 1));
      // eq. 9.9 / 9.10 with the geometry's own (unfloored) fractions, every cell: the residual of
      // the pressure solve bounds it (|div|_i = |r_i| / h <= tol ||b|| / h).
      const double after = cut_cell_divergence<D>(u, g)[0].max_abs();
      MESSAGE("D=", D, " open=", open_top, " div before ", before, " after ", after, " bound ",
              rep.divergence_bound, " iterations ", rep.solve.iterations);
      CHECK(before > 1.0);
      CHECK(after <= rep.divergence_bound * (1.0 + 1e-9));
      CHECK(after < 1e-7 * before);
      // A second projection of a projected field changes nothing (idempotent); the stale pressure
      // is a worse guess than zero here and is not used.
      const FaceField<D> u1 = u;
      const auto rep2 = P.project(u, p, 0.01);
      CHECK(rep2.solve.converged);
      CHECK(!rep2.warm_started);
      double change = 0.0;
      for (int c = 0; c < FaceField<D>::components; ++c)
        u[c].for_each([&](const IVec<D>& i) { change = std::max(change, std::abs(u[c](i) - u1[c](i))); });
      CHECK(change < 1e-8); // O(tol * |u| * cond): far below the O(1) velocities
      // Warm start: a slightly perturbed field converges in fewer iterations from the previous
      // pressure than from zero.
      auto pert = random_velocity<D>(lat, 5);
      FaceField<D> ua = u0, ub = u0;
      for (int c = 0; c < FaceField<D>::components; ++c)
        ua[c].for_each([&](const IVec<D>& i) {
          ua[c](i) += 1e-3 * pert[c](i);
          ub[c](i) = ua[c](i);
        });
      CellField<D> pa = p0, pb(lat);
      const auto warm = P.project(ua, pa, 0.01);
      const auto cold = P.project(ub, pb, 0.01);
      CHECK(warm.warm_started);
      MESSAGE("warm ", warm.solve.iterations, " cold ", cold.solve.iterations);
      CHECK(warm.solve.iterations < cold.solve.iterations);
    }
}

TEST_CASE_TEMPLATE("a fluid at rest under gravity stays at rest: pressure balances gravity", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(D == 2 ? 32 : 16);
  const auto ls = NodeLevelSet<D>::sample(lat, sphere_solid<D>());
  const CutCellGeometry<D> g(ls);
  // Both V-cycle precisions. With the float V-cycle alone CG stagnated on this scene at 4.6e-10
  // (3D) and 1.2e-7 (2D) relative residual within 300 iterations; MultigridPCG then continues
  // from its iterate with the double hierarchy, so the solve converges and the physics is the same.
  for (const MultigridPrecision precision : {MultigridPrecision::working, MultigridPrecision::single}) {
    CAPTURE(static_cast<int>(precision));
    CutCellProjectionOptions po;
    po.solver.precision = precision;
    CutCellProjection<D> P(g, ExteriorBoundary<D>::closed_box(), {}, po);
    FaceField<D> u(lat);
    CellField<D> p(lat);
    const double rho = 1.3, dt = 0.05;
    Vec<D> gravity = Vec<D>::Zero();
    gravity[D - 1] = -9.81;
    for (int step = 0; step < 3; ++step) {
      add_gravity(u, gravity, dt);
      const auto rep = P.project(u, p, dt, rho);
      CHECK(rep.solve.converged);
      CHECK(rep.solve.relative_residual <= po.solver.tolerance);
    }
    // The exact discrete solution is q linear in height (u = g dt is a discrete gradient on every
    // open face, including cut faces), so u returns to 0 up to the solve tolerance (1e-10 relative
    // to |F| ~ |g| dt): bound 1e-7 |g| dt with margin for the conditioning.
    CHECK(u.max_abs() < 1e-7 * 9.81 * dt);
    // Hydrostatic pressure: dp/dy = rho g between full cells.
    double worst = 0.0;
    p[0].for_each([&](const IVec<D>& i) {
      IVec<D> j = i;
      ++j[D - 1];
      if (j[D - 1] >= lat.cells(D - 1) || g.cell_fraction(i) < 1.0 || g.cell_fraction(j) < 1.0) return;
      worst = std::max(worst, std::abs((p[0](j) - p[0](i)) / lat.h() - rho * gravity[D - 1]));
    });
    CHECK(worst < 1e-6 * rho * 9.81);
  }
}

TEST_CASE_TEMPLATE("a uniform inflow through an empty wind tunnel stays uniform", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(D == 2 ? 32 : 12);
  const CutCellGeometry<D> g(lat);
  const double U = 1.7;
  for (WallType outlet : {WallType::open, WallType::inflow}) {
    WallVelocities<D> v{};
    v[0] = {U, U};
    CutCellProjection<D> P(g, ExteriorBoundary<D>::channel(0, outlet), v);
    FaceField<D> u(lat);
    normal_component(u, 0).fill(U);
    CellField<D> p(lat);
    P.project(u, p, 0.1);
    double dev = 0.0;
    normal_component(u, 0).for_each(
        [&](const IVec<D>& i) { dev = std::max(dev, std::abs(normal_component(u, 0)(i) - U)); });
    for (int a = 1; a < D; ++a)
      dev = std::max(dev, normal_component(u, a).max_abs());
    CHECK(dev < 1e-12); // already divergence free: the right-hand side is 0 up to round-off
  }
}

TEST_CASE_TEMPLATE("bad projection input raises typed errors naming the problem", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(8);
  // Inflow with no open wall and no matching outflow: net flux != 0, unsolvable.
  WallVelocities<D> v{};
  v[0][0] = 1.0;
  auto walls = ExteriorBoundary<D>::closed_box();
  walls.set(0, 0, WallType::inflow);
  const CutCellGeometry<D> g(lat);
  std::string msg;
  try {
    CutCellProjection<D> P(g, walls, v);
  } catch (const input_error& e) {
    msg = e.what();
  }
  CHECK(msg.find("unsolvable") != std::string::npos);
  // Balanced inflow / outflow is fine.
  walls.set(0, 1, WallType::inflow);
  v[0][1] = 1.0;
  CHECK_NOTHROW(CutCellProjection<D>(g, walls, v));
  // A solid covering the whole domain.
  const auto ls = NodeLevelSet<D>::sample(lat, Box<D>(Vec<D>::Constant(-1.0), Vec<D>::Constant(2.0)));
  const CutCellGeometry<D> gs(ls);
  msg.clear();
  try {
    CutCellProjection<D> P(gs, ExteriorBoundary<D>::closed_box());
  } catch (const input_error& e) {
    msg = e.what();
  }
  CHECK(msg.find("covers the whole domain") != std::string::npos);
  // A grid with zero cells.
  IVec<D> zero{};
  zero.fill(4);
  zero[0] = 0;
  CHECK_THROWS_AS(Lattice<D>(zero, 0.1), input_error);
  // A non-finite velocity.
  CutCellProjection<D> P(g, ExteriorBoundary<D>::closed_box());
  FaceField<D> u(lat);
  CellField<D> p(lat);
  IVec<D> mid{};
  mid.fill(3);
  normal_component(u, 0)(mid) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(P.project(u, p, 0.1), input_error);
}

TEST_CASE_TEMPLATE("projection with fractions down to 1e-12 and a solid thinner than a cell stays finite", T,
                   Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(D == 2 ? 24 : 10);
  // Level set of a sphere whose nodal values near the surface are pushed to +-1e-12: face fractions
  // of order 1e-12 (below the 1e-3 floor: closed) next to ordinary cut faces.
  auto ls0 = NodeLevelSet<D>::sample(lat, sphere_solid<D>());
  NodeField<D> phi = ls0.nodes();
  phi[0].for_each([&](const IVec<D>& i) {
    if (std::abs(phi[0](i)) < 0.3 * lat.h()) phi[0](i) = phi[0](i) > 0 ? 1e-12 : -1e-12;
  });
  const NodeLevelSet<D> ls(phi);
  // ... and a plate 0.2 h thick through one layer of nodes.
  Vec<D> lo = Vec<D>::Constant(0.1), hi = Vec<D>::Constant(0.9);
  lo[D - 1] = 0.75 * 1.0 - 0.1 * lat.h();
  hi[D - 1] = 0.75 * 1.0 + 0.1 * lat.h();
  const auto plate = NodeLevelSet<D>::sample(lat, Box<D>(lo, hi));
  for (const auto* l : {&ls, &plate}) {
    const CutCellGeometry<D> g(*l);
    auto walls = ExteriorBoundary<D>::closed_box();
    walls.set(D - 1, 1, WallType::open);
    CutCellProjection<D> P(g, walls);
    auto u = random_velocity<D>(lat, 9);
    CellField<D> p(lat);
    const auto rep = P.project(u, p, 0.01);
    CHECK(rep.solve.converged);
    bool finite = true;
    for (int c = 0; c < FaceField<D>::components; ++c)
      u[c].for_each([&](const IVec<D>& i) { finite = finite && std::isfinite(u[c](i)); });
    p[0].for_each([&](const IVec<D>& i) { finite = finite && std::isfinite(p[0](i)); });
    CHECK(finite);
    CHECK(cut_cell_divergence<D>(u, g)[0].max_abs() <= rep.divergence_bound * (1.0 + 1e-9));
  }
}
