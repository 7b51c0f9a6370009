// Particle stage of the smoke solver: collision policies (§13, §13.3), wall removal, emitters,
// splatting.
#include "support.hpp"

#include <anydim/grid/level_set.hpp>
#include <anydim/grid/level_set_shapes.hpp>
#include <anydim/particles/collision.hpp>
#include <anydim/particles/emitter.hpp>
#include <anydim/particles/splat.hpp>

#include <doctest/doctest.h>

#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
struct Uniform {
  static constexpr int dimension = D;
  Vec<D> v;
  Vec<D> velocity(const Vec<D>&) const { return v; }
};
/// Flow around the ball's centre c: rotation in the (x0, x1) plane plus an inward drift.
template <int D>
struct Swirl {
  static constexpr int dimension = D;
  Vec<D> c;
  double inward = 0.2;
  Vec<D> velocity(const Vec<D>& x) const {
    Vec<D> r = x - c, v = Vec<D>::Zero();
    v[0] = -r[1];
    v[1] = r[0];
    return v - inward * r;
  }
};
template <int D>
std::vector<Vec<D>> upstream_particles(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.2, 0.8);
  std::vector<Vec<D>> x;
  for (int k = 0; k < count; ++k) {
    Vec<D> p;
    for (int a = 0; a < D; ++a)
      p[a] = U(rng);
    p[D - 1] = 0.1 + 0.1 * U(rng);
    x.push_back(p);
  }
  return x;
}
} // namespace

TEST_CASE_TEMPLATE("collision policies: halt, push out, extra substep (§13.3) and their counters", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(16);
  const Sphere<D> ball(Vec<D>::Constant(0.5), 0.2);
  const auto ls = NodeLevelSet<D>::sample(lat, ball);
  const double h = lat.h();
  TraceOptions o;
  o.scheme = RungeKutta::rk3_ralston;
  o.cell_width = h;
  const auto domain = ParticleDomain<D>::of(lat, ExteriorBoundary<D>::closed_box());
  Uniform<D> up{Vec<D>::Unit(D - 1)}; // straight up into the ball

  // halt: every particle below the ball's shadow stops at its surface; the others pass.
  {
    ParticleSet<D> p(upstream_particles<D>(200, 1));
    CollisionOptions c;
    c.policy = CollisionPolicy::halt;
    const auto rep = advance_particles(up, p, 0.6, o, domain, &ls, c);
    CHECK(rep.counters.collisions > 0);
    CHECK(rep.counters.collisions == rep.counters.halted);
    CHECK(rep.counters.pushed_out == 0);
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (p.state[k] != ParticleState::frozen) continue;
      // halted at the hit point: on the interpolated surface to the bisection precision (2^-40 of a
      // substep <= h/2), outside by the back-off
      CHECK(ls.distance(p.position[k]) >= 0.0);
      CHECK(ls.distance(p.position[k]) < 1e-9);
    }
    CHECK(rep.counters.halted == static_cast<std::int64_t>(p.count(ParticleState::frozen)));
  }
  // push out: nobody ends inside, nobody halts.
  {
    ParticleSet<D> p(upstream_particles<D>(200, 1));
    CollisionOptions c;
    c.policy = CollisionPolicy::push_out;
    const auto rep = advance_particles(up, p, 0.6, o, domain, &ls, c);
    CHECK(rep.counters.pushed_out > 0);
    CHECK(rep.counters.halted == 0);
    for (std::size_t k = 0; k < p.size(); ++k)
      CHECK(ls.distance(p.position[k]) > 0.0);
  }
  // extra substep: head-on flow collides again after the extra substep (then halts); a swirl that
  // grazes the ball mostly recovers. Every collision takes exactly one extra substep.
  {
    ParticleSet<D> p(upstream_particles<D>(200, 1));
    CollisionOptions c;
    c.policy = CollisionPolicy::extra_substep;
    const auto rep = advance_particles(up, p, 0.6, o, domain, &ls, c);
    CHECK(rep.counters.extra_substeps == rep.counters.collisions);
    CHECK(rep.counters.second_collisions > 0);
    CHECK(rep.counters.halted == rep.counters.second_collisions);
    for (std::size_t k = 0; k < p.size(); ++k)
      CHECK(ls.distance(p.position[k]) >= 0.0);

    // Rigid rotation about the (analytic) ball's centre, particles just outside its surface: the
    // field is tangent to the surface, and collisions come only from RK3's chord error (radius loss
    // ~ (omega tau)^4 / 24 per substep) -- the case the §13.3 extra substep is for.
    Swirl<D> sw{Vec<D>::Constant(0.5), 0.0};
    std::vector<Vec<D>> ring;
    for (int k = 0; k < 64; ++k) {
      Vec<D> x = Vec<D>::Constant(0.5);
      x[0] += (0.2 + 2e-6) * std::cos(0.1 * k);
      x[1] += (0.2 + 2e-6) * std::sin(0.1 * k);
      ring.push_back(x);
    }
    ParticleSet<D> q(ring);
    const auto r2 = advance_particles(sw, q, 0.3, o, domain, &ball, c);
    CHECK(r2.counters.collisions > 0);
    CHECK(r2.counters.second_collisions < r2.counters.collisions); // some extra substeps succeed
    ParticleSet<D> qh(ring);
    CollisionOptions ch;
    const auto r3 = advance_particles(sw, qh, 0.3, o, domain, &ball, ch);
    MESSAGE("swirl: extra_substep halted ", r2.counters.halted, " of 64 (collisions ", r2.counters.collisions,
            "), halt policy halted ", r3.counters.halted);
    CHECK(r2.counters.halted < r3.counters.halted);
  }
}

TEST_CASE_TEMPLATE("particles leaving through open walls are removed, closed walls clamp", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(8);
  auto walls = ExteriorBoundary<D>::closed_box();
  walls.set(D - 1, 1, WallType::open);
  const auto domain = ParticleDomain<D>::of(lat, walls);
  TraceOptions o;
  o.cell_width = lat.h();
  std::vector<Vec<D>> x(10, Vec<D>::Constant(0.5));
  for (int k = 0; k < 10; ++k)
    x[static_cast<std::size_t>(k)][D - 1] = 0.05 + 0.09 * k;
  ParticleSet<D> p(x);
  const auto rep =
      advance_particles(Uniform<D>{0.5 * Vec<D>::Unit(D - 1)}, p, 0.5, o, domain); // moves 0.25 up
  // x_{D-1} = 0.05 + 0.09 k; + 0.25 > 1 for k = 8, 9 (0.77, 0.86)
  CHECK(rep.counters.removed_at_walls == 2);
  CHECK(p.count(ParticleState::removed) == 2);
  ParticleSet<D> q(x);
  const auto rep2 =
      advance_particles(Uniform<D>{0.5 * Vec<D>::Unit(0)}, q, 1.5, o, domain); // into a closed wall
  CHECK(rep2.counters.clamped_at_walls == 10); // particles clamped (once per particle and call)
  CHECK(rep2.counters.removed_at_walls == 0);
  for (const auto& y : q.position)
    CHECK(y[0] == doctest::Approx(1.0));
}

TEST_CASE_TEMPLATE(
    "emitters seed at their rate inside the region and outside solids; splatting conserves mass", T, Dim<2>,
    Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(10);
  const Sphere<D> ball(Vec<D>::Constant(0.5), 0.15);
  ParticleEmitter<D> e(Vec<D>::Constant(0.3), Vec<D>::Constant(0.7), 25.5, 7);
  ParticleSet<D> p;
  std::int64_t total = 0;
  for (int s = 0; s < 10; ++s)
    total += e.emit(p, 0.1, ball);
  // rate * time = 25.5 particles over 10 steps of 0.1 (fractions carried): 25
  CHECK(total == 25);
  CHECK(p.size() == 25);
  for (const auto& x : p.position) {
    CHECK(ball.distance(x) > 0.0);
    CHECK(x.minCoeff() >= 0.3);
    CHECK(x.maxCoeff() <= 0.7);
  }
  CHECK_THROWS_AS(ParticleEmitter<D>(Vec<D>::Ones(), Vec<D>::Zero(), 1.0), input_error);
  CHECK_THROWS_AS(ParticleEmitter<D>(Vec<D>::Zero(), Vec<D>::Ones(), -1.0), input_error);
  // Splat: particles at least one cell from the walls keep their whole mass (partition of unity).
  const auto rho1 = splat_density<1>(p, lat, 2.0);
  const auto rho2 = splat_density<2>(p, lat, 2.0);
  double m1 = 0.0, m2 = 0.0;
  rho1[0].for_each([&](const IVec<D>& i) { m1 += rho1[0](i); });
  rho2[0].for_each([&](const IVec<D>& i) { m2 += rho2[0](i); });
  const double vol = std::pow(lat.h(), D);
  CHECK(m1 * vol == doctest::Approx(2.0 * 25).epsilon(1e-12));
  CHECK(m2 * vol == doctest::Approx(2.0 * 25).epsilon(1e-12));
  p.state[0] = ParticleState::removed; // removed particles are not splatted
  const auto rho3 = splat_density<1>(p, lat, 2.0);
  double m3 = 0.0;
  rho3[0].for_each([&](const IVec<D>& i) { m3 += rho3[0](i); });
  CHECK(m3 * vol == doctest::Approx(2.0 * 24).epsilon(1e-12));
}
