// Additive vs multiplicative ramping along a free-slip solid wall (thesis Fig. 11.6, eq. 11.8 vs
// eq. 9.17-9.18) and the flow reversal of a naive zero-target ramp (Fig. 9.5(b)).
//
// Setup: a steady rightward shear flow over a flat solid wall y = y_w that lies between node rows,
// psi = -1/2 + s (1 + a sin(pi x)) + b s^2 + e h cos(pi x), s = y - y_w, sampled on the nodes (the
// analytic extension below the wall plays the extrapolated samples of §11.2.2). The e-term is a
// small leak through the wall (the approximate no-penetration of the grid potential), the b-term
// gives the interpolated potential curvature across the wall. The solid is a thin slab (the wall
// and a parallel edge 1e-3 h below it) far longer than the box.
#include "test_solid_support.hpp"

#include <numbers>

using namespace anydim;
using namespace cftest;

TEST_CASE(
    "solid ramp comparison: additive keeps free slip (Fig. 11.6), naive zero target reverses (Fig. 9.5b)") {
  constexpr double pi = std::numbers::pi;
  const Lattice<2> lat(IVec<2>{32, 16}, 1.0 / 16.0, Vec<2>(0.0, 0.0));
  const double h = lat.h(), yw = 0.3 + 0.37 * h, a = 0.2, b = 0.5, e = 0.05;
  auto psi_of = [&](const Vec<2>& p) {
    const double s = p[1] - yw;
    return -0.5 + s * (1.0 + a * std::sin(pi * p[0])) + b * s * s + e * h * std::cos(pi * p[0]);
  };
  PotentialField<2> psi(lat);
  psi[0].for_each([&](const IVec<2>& i) { psi[0](i) = psi_of(psi[0].center(i)); });
  CurlFlowOptions<2> o;
  for (int ax = 0; ax < 2; ++ax)
    for (int s = 0; s < 2; ++s)
      o.boundary.set(ax, s, WallType::inflow); // flow through the box walls: no wall ramps
  CurlFlow<2, 2> flow(psi, o);
  std::vector<Vec<2>> poly;
  const int m = 120;
  for (int k = 0; k <= m; ++k) // bottom edge, left to right (counter-clockwise around the slab)
    poly.emplace_back(-0.5 + 3.0 * k / m, yw - 1e-3 * h);
  for (int k = m; k >= 0; --k) // the wall, right to left
    poly.emplace_back(-0.5 + 3.0 * k / m, yw);
  const auto add = with_solids(flow, SolidBoundary<2>::polygon(poly));
  const double d0 = add.influence_radius();
  const double psi_t = add.vertex_potentials()[0];
  const auto P = CurlFlowPotential<2, 2>{flow};
  const SolidDistance<2> dist{&add.proximity()};
  AffinePotential<2> target;
  target.constant[0] = psi_t;
  const auto mult = target_corrected_ramp<BridsonRamp>(P, dist, target, d0); // eq. 9.18
  const auto naive = multiplicative_ramp<BridsonRamp>(P, dist, d0);          // eq. 9.17, target 0
  double dev_add = 0, dev_mult = 0, min_add = 1e300, min_naive = 1e300, min_amb = 1e300, wall_add = 0;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 20; ++j) {
      const Vec<2> x(0.2 + 1.6 * i / 100.0, yw + d0 * j / 20.0); // the ramp band above the wall
      const double ua = add.ambient_velocity(x)[0];
      const double u1 = add.velocity(x)[0], u2 = mult.velocity(x)[0], u3 = naive.velocity(x)[0];
      dev_add = std::max(dev_add, std::abs(u1 - ua));
      dev_mult = std::max(dev_mult, std::abs(u2 - ua));
      min_add = std::min(min_add, u1);
      min_naive = std::min(min_naive, u3);
      min_amb = std::min(min_amb, ua);
      if (j == 0) wall_add = std::max(wall_add, std::abs(add.velocity(x)[1]));
    }
  MESSAGE("max tangential deviation in the band: additive "
          << dev_add << ", multiplicative (eq. 9.18) " << dev_mult << ", ratio " << dev_add / dev_mult
          << "; min u_x: ambient " << min_amb << ", additive " << min_add << ", naive " << min_naive
          << "; additive |v| on the wall " << wall_add);
  // The wall is leaky without ramping (e h pi sin term), exact with it (round-off of the sums).
  CHECK(std::abs(add.ambient_velocity(Vec<2>(0.5, yw))[1]) > 1e-3);
  CHECK(wall_add <= 1e-12);
  // Fig. 11.6: the additive ramp shifts psi by the small wall mismatch, the multiplicative one
  // rescales its normal derivative (damping the free-slip speed to ~0 at the wall).
  CHECK(dev_add <= dev_mult / 3.0);
  CHECK(dev_mult > 0.5 * min_amb);
  // Fig. 9.5(b): ramping psi ~ -1/2 to zero reverses the flow next to the wall; the others keep it.
  CHECK(min_amb > 0.5);
  CHECK(min_add > 0.5);
  CHECK(min_naive < 0.0);
}
