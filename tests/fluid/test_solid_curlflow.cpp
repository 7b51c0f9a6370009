// SolidCurlFlowInterpolation inside the smoke solver (thesis Alg. 2 in Alg. 1): a frozen wind
// tunnel past a disk, particles advected through Curl-Flow with exact solid boundaries.
#include <anydim/fluid.hpp>
#include <anydim/fluid/solid_curlflow_interpolation.hpp>
#include <anydim/grid/level_set_shapes.hpp>
#include <anydim/precompiled/fluid.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <random>

using namespace anydim;

namespace {

SmokeConfig<2> tunnel(bool frozen) {
  SmokeConfig<2> cfg{Lattice<2>({30, 15}, 1.0 / 15)};
  cfg.walls.set(0, 0, WallType::inflow);
  cfg.wall_velocity[0][0] = 1.0;
  cfg.walls.set(0, 1, WallType::open);
  cfg.advect_velocity = !frozen;
  cfg.emitters.emplace_back(Vec<2>(0.002, 0.002), Vec<2>(0.03, 0.998), 3000.0, 5);
  return cfg;
}

const Sphere<2> disk(Vec<2>(0.5, 0.5), 0.2);

/// Records the field of the last build.
struct Keep {
  SolidCurlFlowInterpolation<2, 2>& inner;
  std::optional<SolidCurlFlow<2, 2>>* out;
  SolidCurlFlow<2, 2> operator()(const InterpolantContext<2>& c) {
    auto f = inner(c);
    *out = f;
    return f;
  }
};

} // namespace

TEST_CASE("a frozen flow (advect_velocity = false) keeps the projected velocity from step to step") {
  SmokeSolver<2> s(tunnel(true), disk);
  s.step(0.05);
  const FaceField<2> u1 = s.velocity();
  for (int k = 0; k < 5; ++k)
    s.step(0.05);
  double diff = 0;
  for (int a = 0; a < 2; ++a)
    u1[a].for_each([&](const IVec<2>& i) { diff = std::max(diff, std::abs(u1[a](i) - s.velocity()[a](i))); });
  // The re-projection of an already projected field changes it by the solver tolerance (1e-8
  // relative residual, warm-started from the same pressure) only; self-advection would change the
  // velocity behind the disk by O(1).
  CHECK(diff < 1e-6);
  CHECK(s.timer().at("velocity advection").skipped == 6);
}

TEST_CASE("SolidCurlFlowInterpolation: divergence free, zero normal flow on the level-set polygon, fewer "
          "collisions than direct interpolation") {
  SmokeSolver<2> cf(tunnel(true), disk), direct(tunnel(true), disk);
  SolidCurlFlowInterpolation<2, 2> builder(cf.config().lattice, cf.config().walls);
  std::optional<SolidCurlFlow<2, 2>> field;
  Keep keep{builder, &field};
  for (int k = 0; k < 30; ++k) {
    cf.step(0.05, keep);
    direct.step(0.05);
  }
  REQUIRE(field.has_value());
  REQUIRE(builder.solids().simplex_count() > 0);
  const SolidBoundary<2>& poly = builder.solids();
  // Normal velocity on the polygon (the level set's marching-squares zero set): the solid potential
  // is one constant per closed polygon (eq. 12.11), so u.n = 0 up to round-off of the ramp terms.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 1);
  double un = 0, umax = 0, div = 0;
  for (int k = 0; k < 4000; ++k) {
    const auto t = static_cast<std::size_t>(U(rng) * static_cast<double>(poly.simplex_count()));
    const auto& s = poly.simplex(t);
    const double w = U(rng);
    const Vec<2> x = (1 - w) * poly.vertex(static_cast<std::size_t>(s[0])) +
                     w * poly.vertex(static_cast<std::size_t>(s[1]));
    un = std::max(un, std::abs(field->velocity(x).dot(poly.normal(t))));
    Vec<2> y(U(rng) * 2.0, U(rng));
    umax = std::max(umax, field->velocity(y).norm());
    div = std::max(div, std::abs(field->jacobian(y).trace()));
  }
  const double h = 1.0 / 15;
  CHECK(umax > 0.5); // the tunnel flows at unit speed
  CHECK(un <= 1e-12 * umax);
  CHECK(div <= 1e-12 * umax / h);
  // The thesis's headline (Fig. 11.7): direct interpolation drives particles into the disk, Curl-Flow
  // with exact boundaries almost never (RK3 substeps along the curved wall remain); measured 359 vs 9
  // with a fine polygon and ~47 with this level-set polygon in examples/obstacle_flow; assert 4x.
  INFO("collisions direct ", direct.collisions().collisions, ", Curl-Flow ", cf.collisions().collisions);
  CHECK(direct.collisions().collisions >= 4 * std::max<std::int64_t>(1, cf.collisions().collisions));
}
