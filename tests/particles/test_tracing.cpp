// Particle tracing: observed Runge-Kutta orders on a rigid rotation, CFL substepping bounds every
// substep's displacement, domain policies, typed errors.
#include <anydim/particles/tracing.hpp>

#include <doctest/doctest.h>
#include <Eigen/Geometry>

#include "../support/dim.hpp"
#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
// Rigid rotation with angular speed omega: 2D about the origin, 3D about the axis (1, 2, 2) / 3.
template <int D>
struct Rotation {
  static constexpr int dimension = D;
  double omega = 1.0;
  Vec<D> velocity(const Vec<D>& x) const {
    if constexpr (D == 2) {
      return omega * Vec2(-x[1], x[0]);
    } else {
      const Vec3 axis = Vec3(1, 2, 2) / 3.0;
      return omega * axis.cross(x);
    }
  }
};

// u_0 = 1 + x_0^2 (x_0(t) = tan(t + atan x_0(0))), other components zero: the speed grows along the path.
template <int D>
struct Accelerating {
  static constexpr int dimension = D;
  Vec<D> velocity(const Vec<D>& x) const {
    Vec<D> u = Vec<D>::Zero();
    u[0] = 1 + x[0] * x[0];
    return u;
  }
};

template <int D>
struct Uniform {
  static constexpr int dimension = D;
  Vec<D> velocity(const Vec<D>&) const {
    Vec<D> u = Vec<D>::Zero();
    u[0] = 1.0;
    return u;
  }
};

template <int D>
struct NaNField {
  static constexpr int dimension = D;
  Vec<D> velocity(const Vec<D>& x) const {
    Vec<D> u = Vec<D>::Zero();
    u[0] = x[0] > 0.6 ? std::numeric_limits<double>::quiet_NaN() : 1.0;
    return u;
  }
};

// Max distance from the start after one full revolution in `steps` steps of the scheme.
template <int D>
double revolution_error(RungeKutta m, int steps) {
  const Rotation<D> u{2.0};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Vec<D>> x0(32);
  for (auto& x : x0)
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
  ParticleSet<D> p(x0);
  TraceOptions o;
  o.scheme = m;
  o.cfl = 0; // no substepping: exactly `steps` steps of dt
  const double dt = 2 * M_PI / u.omega / steps;
  for (int s = 0; s < steps; ++s)
    trace(u, p, dt, o);
  double e = 0;
  for (std::size_t i = 0; i < x0.size(); ++i)
    e = std::max(e, (p.position[i] - x0[i]).norm());
  return e;
}
} // namespace

TEST_CASE_TEMPLATE("Runge-Kutta schemes show their order on a rigid rotation", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  struct Expect {
    RungeKutta m;
    int order, steps;
  };
  // Step counts keep the error in the asymptotic range and far above round-off (RK4 at 80 steps:
  // phase error ~ (2 pi)^5 / (120 * 80^4) ~ 2e-6).
  for (const Expect e : {Expect{RungeKutta::euler, 1, 2000}, Expect{RungeKutta::rk2, 2, 80},
                         Expect{RungeKutta::rk3_ralston, 3, 80}, Expect{RungeKutta::rk3_ssp, 3, 80},
                         Expect{RungeKutta::rk4, 4, 40}}) {
    CAPTURE(static_cast<int>(e.m));
    REQUIRE(tableau(e.m).order == e.order);
    const double e1 = revolution_error<D>(e.m, e.steps), e2 = revolution_error<D>(e.m, 2 * e.steps);
    const double observed = std::log2(e1 / e2);
    CHECK(observed >= e.order - 0.2);
    CHECK(observed <= e.order + 0.5); // not a super-convergent accident of the test field
    CHECK(e2 > 1e-12);                // measured above round-off
  }
}

TEST_CASE("Butcher tableaux are consistent (sum b = 1, row sums = c)") {
  for (const RungeKutta m :
       {RungeKutta::euler, RungeKutta::rk2, RungeKutta::rk3_ralston, RungeKutta::rk3_ssp, RungeKutta::rk4}) {
    const auto t = tableau(m);
    double sb = 0;
    for (int s = 0; s < t.stages; ++s)
      sb += t.b[s];
    CHECK(sb == doctest::Approx(1.0).epsilon(1e-15));
    // Second-order condition sum b_s c_s = 1/2 for every method of order >= 2.
    double bc = 0;
    for (int s = 0; s < t.stages; ++s) {
      double c = 0;
      for (int j = 0; j < s; ++j)
        c += t.a[s][j];
      bc += t.b[s] * c;
    }
    if (t.order >= 2) CHECK(bc == doctest::Approx(0.5).epsilon(1e-15));
  }
}

TEST_CASE_TEMPLATE("CFL substepping bounds every substep's displacement", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const Accelerating<D> u;
  TraceOptions o;
  o.scheme = RungeKutta::rk3_ssp;
  o.cell_width = 0.1;
  o.cfl = 0.5;
  o.max_substeps = 1000;
  const double reach = o.cfl * o.cell_width, dt = 1.2;
  ParticleSet<D> p(std::vector<Vec<D>>{Vec<D>::Zero(), Vec<D>::Constant(0.3), Vec<D>::Constant(-0.4)});
  const auto rep = trace(u, p, dt, o);
  // The accepted substeps never move a particle more than cfl * h ...
  CHECK(rep.max_displacement <= reach * (1 + 1e-9)); // a final substep may absorb a 1e-10 sliver
  CHECK(rep.max_displacement >= 0.8 * reach);        // ... and are not needlessly short
  // ... the speed grows along the path, so first estimates from u(x) were too long and got retried.
  CHECK(rep.retries > 0);
  CHECK(rep.capped == 0);
  CHECK(rep.traced == 3);
  // x(0) = 0 travels to tan(1.2) = 2.572 at speeds 1 .. 7.6: at least 2.572 / 0.05 = 52 substeps.
  CHECK(rep.max_substeps >= 52);
  // Accuracy: RK3 with substeps of <= 0.05 / |u|, error O(sum tau^4 |u''''|) ~ 1e-5 here.
  CHECK(p.position[0][0] == doctest::Approx(std::tan(1.2)).epsilon(1e-4));
  CHECK(p.position[1][0] == doctest::Approx(std::tan(1.2 + std::atan(0.3))).epsilon(1e-4));
  CHECK(p.position[0][1] == 0.0);

  // The bound on the number of substeps: with 5 the last substep takes the rest of the time.
  o.max_substeps = 5;
  ParticleSet<D> q(std::vector<Vec<D>>{Vec<D>::Zero()});
  const auto capped = trace(u, q, dt, o);
  CHECK(capped.max_substeps == 5);
  CHECK(capped.capped == 1);
  CHECK(capped.max_displacement > reach);
}

TEST_CASE_TEMPLATE("domain policies: keep, clamp, remove, chain; frozen particles are left alone", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  static_assert(ParticlePolicy<KeepOutside, D> && ParticlePolicy<ClampToBox<D>, D> &&
                ParticlePolicy<RemoveOutside<D>, D>);
  const Uniform<D> u;
  TraceOptions o;
  o.cell_width = 0.25;
  const Vec<D> start = Vec<D>::Constant(0.5);
  const std::vector<Vec<D>> x0{start, start, start};
  ParticleSet<D> keep(x0), clamp(x0), remove(x0);
  keep.state[2] = ParticleState::frozen;
  const auto rk = trace(u, keep, 1.0, o, KeepOutside{});
  CHECK(rk.traced == 2);
  CHECK(keep.position[0][0] == doctest::Approx(1.5).epsilon(1e-14)); // uniform flow: exact
  CHECK(keep.position[2] == start);                                  // frozen: untouched
  CHECK(rk.substeps == 2 * 8);                                       // 1.0 / (0.5 * 0.25) = 8 substeps each

  trace(u, clamp, 1.0, o, ClampToBox<D>{});
  CHECK(clamp.position[1][0] == 1.0);
  CHECK(clamp.count(ParticleState::active) == 3);

  const auto rr = trace(u, remove, 1.0, o, RemoveOutside<D>{});
  CHECK(rr.stopped == 3);
  CHECK(remove.count(ParticleState::removed) == 3);
  CHECK(remove.position[0][0] > 1.0);
  CHECK(remove.position[0][0] <= 1.0 + 0.5 * 0.25 + 1e-12); // stopped in the substep that left

  // compact() drops removed particles and keeps attributes in step.
  ParticleSet<D> mix(
      std::vector<Vec<D>>{Vec<D>::Constant(0.1), Vec<D>::Constant(0.95), Vec<D>::Constant(0.2)});
  std::vector<int> id{10, 11, 12};
  trace(u, mix, 0.5, o,
        PolicyChain<ClampToBox<D>, RemoveOutside<D>>{{Vec<D>::Constant(-1), Vec<D>::Constant(2)}, {}});
  CHECK(mix.count(ParticleState::removed) == 1);
  CHECK(mix.compact(id) == 1);
  CHECK(id == std::vector<int>{10, 12});
  CHECK(mix.size() == 2);
  CHECK(mix.present().size() == 2);
}

TEST_CASE("tracing reports bad input and non-finite velocities with typed errors") {
  ParticleSet<2> p(std::vector<Vec2>{Vec2(0.5, 0.5)});
  TraceOptions o; // substepping on, no cell width
  CHECK_THROWS_AS(trace(Uniform<2>{}, p, 0.1, o), input_error);
  o.cell_width = 0.1;
  CHECK_THROWS_AS(trace(Uniform<2>{}, p, std::nan(""), o), input_error);
  o.max_substeps = 0;
  CHECK_THROWS_AS(trace(Uniform<2>{}, p, 0.1, o), input_error);
  o.max_substeps = 64;
  CHECK_THROWS_AS(trace(NaNField<2>{}, p, 1.0, o), step_error);
  p.state.pop_back();
  CHECK_THROWS_AS(trace(Uniform<2>{}, p, 0.1, o), input_error);
}

TEST_CASE("backward tracing retraces a forward trace") {
  const Rotation<3> u{1.5};
  TraceOptions o;
  o.scheme = RungeKutta::rk4;
  o.cell_width = 0.1;
  ParticleSet<3> p(std::vector<Vec3>{Vec3(0.3, -0.2, 0.7), Vec3(-0.5, 0.1, 0.2)});
  const auto x0 = p.position;
  trace(u, p, 0.8, o);
  trace(u, p, -0.8, o);
  // RK4 with substeps <= 0.05 / |u|: per-substep error ~ tau^5 |u|^5 / 120 ~ 3e-9, forward + back.
  for (std::size_t i = 0; i < x0.size(); ++i)
    CHECK((p.position[i] - x0[i]).norm() <= 1e-7);
}
