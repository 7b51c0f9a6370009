// CurlFlow<D, N> (thesis §11.1.2, §12.1.3, §12.3.1; docs/design.md §1.4-1.5): pointwise divergence free,
// exact closed walls with ramping, Jacobian consistent with the velocity, no ramp work far from
// walls -- 2D and 3D, N = 1, 2, 3 from one body.
#include "support.hpp"

using namespace anydim;
using namespace cftest;

TEST_CASE_TEMPLATE("CurlFlow: analytic divergence vanishes at random points; multilinear's does not", C,
                   Case<2, 1>, Case<2, 2>, Case<2, 3>, Case<3, 1>, Case<3, 2>, Case<3, 3>) {
  constexpr int D = C::D, N = C::N;
  static_assert(VelocityFieldWithJacobian<CurlFlow<D, N>>);
  const auto lat = box_lattice<D>(D == 2 ? 9 : 6);
  for (const auto& bc : {ExteriorBoundary<D>::closed_box(), mixed_boundary<D>()}) {
    const auto u = discrete_curl(random_potential<D>(lat, bc, 41 + N));
    CurlFlowOptions<D> o;
    o.boundary = bc;
    o.ramp_open_walls = true; // ramp zones on every wall
    const CurlFlow<D, N> cf(reconstruct<D>(u, bc), o);
    const MacMultilinear<D> ml(u);
    const double umax = u.max_abs(), h = lat.h();
    double div_cf = 0, div_ml = 0;
    for (const auto& x : test_points<D>(lat, 10000, 7)) {
      div_cf = std::max(div_cf, std::abs(cf.jacobian(x).trace()));
      div_ml = std::max(div_ml, std::abs(ml.jacobian(x).trace()));
    }
    // trace(J) sums each mixed partial twice with opposite signs from one symmetric Hessian
    // entry: round-off of O(10) terms of size max|u|/h.
    CHECK(div_cf <= 1e-12 * umax / h);
    // Direct multilinear interpolation of the same discretely divergence-free data: O(1).
    CHECK(div_ml >= 0.05 * umax / h);
  }
}

TEST_CASE_TEMPLATE("CurlFlow: normal velocity on closed walls is zero with ramping, not without", C,
                   Case<2, 1>, Case<2, 2>, Case<2, 3>, Case<3, 1>, Case<3, 2>, Case<3, 3>) {
  constexpr int D = C::D, N = C::N;
  const auto lat = box_lattice<D>(D == 2 ? 10 : 6);
  for (const auto& bc : {ExteriorBoundary<D>::closed_box(), mixed_boundary<D>()}) {
    const auto u = discrete_curl(random_potential<D>(lat, bc, 43 + N));
    const auto psi = reconstruct<D>(u, bc);
    CurlFlowOptions<D> on, on_all, off;
    on.boundary = on_all.boundary = off.boundary = bc;
    on_all.ramp_open_walls = true;
    off.ramp_closed_walls = false;
    // Quadratic ghosts: the wall is then not exact by itself (odd reflection would make it so).
    on.extrapolation = on_all.extrapolation = off.extrapolation = Extrapolation::quadratic;
    const CurlFlow<D, N> ramped(psi, on), ramped_all(psi, on_all), plain(psi, off);
    CurlFlowOptions<D> refl;
    refl.boundary = bc;
    const CurlFlow<D, N> reflected(psi, refl); // the default rule, ramped
    const double umax = u.max_abs();
    double worst = 0, worst_plain = 0;
    int tested = 0;
    // Points on walls, wall edges and box corners (test_points snaps coordinates onto walls).
    for (const auto& x : test_points<D>(lat, 6000, 13))
      for (int a = 0; a < D; ++a)
        for (int side = 0; side < 2; ++side) {
          if (!bc.closed(a, side) || x[a] != (side == 0 ? lat.origin()[a] : lat.upper()[a])) continue;
          ++tested;
          worst = std::max({worst, std::abs(ramped.velocity(x)[a]), std::abs(ramped_all.velocity(x)[a]),
                            std::abs(reflected.velocity(x)[a])});
          worst_plain = std::max(worst_plain, std::abs(plain.velocity(x)[a]));
        }
    CHECK(tested > 500);
    // On a low wall the corrected potential equals the target bit for bit; on a high wall the grid
    // coordinate of x is n up to a few ulps of n, so the residue is O(n eps) relative.
    CHECK(worst <= 1e-12 * umax);
    // Without the ramp, quadratic ghosts with N >= 2 leave an O(1) normal velocity on random data
    // (N = 1 interpolates at the wall and is exact anyway).
    if (N >= 2) CHECK(worst_plain >= 1e-3 * umax);
  }
}

TEST_CASE_TEMPLATE("CurlFlow: Jacobian matches central differences of the velocity", C, Case<2, 1>,
                   Case<2, 2>, Case<2, 3>, Case<3, 1>, Case<3, 2>, Case<3, 3>) {
  constexpr int D = C::D, N = C::N;
  const auto lat = box_lattice<D>(D == 2 ? 8 : 6);
  const auto bc = mixed_boundary<D>();
  const auto u = discrete_curl(random_potential<D>(lat, bc, 47));
  CurlFlowOptions<D> o;
  o.boundary = bc;
  o.ramp_open_walls = true;
  const CurlFlow<D, N> cf(reconstruct<D>(u, bc), o);
  const double h = lat.h(), e = 1e-6 * h, umax = u.max_abs();
  // Skip points within 10 e of a knot (integer / half-integer grid coordinates) or of a ramp
  // zone edge, where the piecewise polynomial velocity is not differentiable.
  auto smooth_at = [&](const Vec<D>& x) {
    for (int a = 0; a < D; ++a) {
      const double t = (x[a] - lat.origin()[a]) / h;
      const double f = 2 * t - std::floor(2 * t);
      if (f < 20e-6 || f > 1 - 20e-6) return false;
      const double dist = std::min(t, lat.cells(a) - t);
      if (std::abs(dist - 1.0) < 20e-6 || dist < 20e-6) return false;
    }
    return true;
  };
  int tested = 0;
  double worst = 0;
  for (const auto& x : test_points<D>(lat, 3000, 11)) {
    if (!smooth_at(x)) continue;
    ++tested;
    const auto J = cf.jacobian(x);
    for (int b = 0; b < D; ++b) {
      Vec<D> xp = x, xm = x;
      xp[b] += e;
      xm[b] -= e;
      const Vec<D> fd = (cf.velocity(xp) - cf.velocity(xm)) / (2 * e);
      for (int a = 0; a < D; ++a)
        worst = std::max(worst, std::abs(fd[a] - J(a, b)));
    }
  }
  CHECK(tested >= 500);
  // Central differences of a piecewise polynomial: truncation e^2 |u'''| ~ 1e-12 umax/h, round-off
  // eps umax / e ~ 2e-10 umax / h: 1e-7 umax / h bounds both.
  CHECK(worst <= 1e-7 * umax / h);
}

TEST_CASE_TEMPLATE("CurlFlow: no ramp work beyond d0; ramp zones are continuous", C, Case<2, 2>, Case<3, 2>) {
  constexpr int D = C::D, N = C::N;
  const auto lat = box_lattice<D>(8);
  const auto bc = ExteriorBoundary<D>::closed_box();
  const auto u = discrete_curl(random_potential<D>(lat, bc, 53));
  const auto psi = reconstruct<D>(u, bc);
  CurlFlowOptions<D> on, off;
  off.ramp_closed_walls = false;
  const CurlFlow<D, N> ramped(psi, on), plain(psi, off);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  int interior = 0;
  for (int k = 0; k < 2000; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = lat.origin()[a] + U(rng) * lat.cells(a) * lat.h();
    if (ramped.in_ramp_zone(x)) continue;
    ++interior;
    CHECK(ramped.velocity(x) == plain.velocity(x)); // bit for bit: the ramp branch is skipped
  }
  CHECK(interior > 500);
  // Across the zone edge d = d0 the velocity is continuous (1 - alpha and its slope vanish there).
  Vec<D> x = Vec<D>::Constant(0.0);
  for (int a = 0; a < D; ++a)
    x[a] = lat.origin()[a] + 0.37 * lat.cells(a) * lat.h();
  x[0] = lat.origin()[0] + ramped.influence_radius();
  Vec<D> xi = x, xo = x;
  xi[0] -= 1e-9;
  xo[0] += 1e-9;
  CHECK((ramped.velocity(xi) - ramped.velocity(xo)).norm() <= 1e-6 * u.max_abs());
}

TEST_CASE_TEMPLATE("CurlFlow: bad input", C, Case<2, 2>, Case<3, 2>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(4);
  PotentialField<D> psi(lat);
  IVec<D> i{};
  i[0] = 1;
  psi[0](i) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS((CurlFlow<D, 2>(psi)), input_error);
  CurlFlowOptions<D> o;
  o.influence_radius = 0.6 * lat.cells(0) * lat.h();
  CHECK_THROWS_AS((CurlFlow<D, 2>(PotentialField<D>(lat), o)), input_error);
}
