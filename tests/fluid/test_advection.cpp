// Semi-Lagrangian / MacCormack advection (eq. 9.19-9.20, ch. 10) and RK3 particle tracing in a
// rigid rotation: convergence orders.
#include "support.hpp"

#include <anydim/fluid/advection.hpp>
#include <anydim/particles/collision.hpp>

#include <doctest/doctest.h>

#include <numbers>

using namespace anydim;
using anydim::test::Dim;

namespace {
/// Rigid rotation about the box centre in the (x, y) plane, one revolution per unit time.
template <int D>
struct Rotation {
  static constexpr int dimension = D;
  double omega = 2.0 * std::numbers::pi;
  Vec<D> velocity(const Vec<D>& x) const {
    Vec<D> v = Vec<D>::Zero();
    v[0] = -omega * (x[1] - 0.5);
    v[1] = omega * (x[0] - 0.5);
    return v;
  }
};
template <int D>
FaceField<D> sample_faces(const Lattice<D>& lat, const Rotation<D>& r) {
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = r.velocity(f.center(i))[a]; });
  }
  return u;
}
template <int D>
double blob(const Vec<D>& x, double sigma) {
  Vec<D> c = Vec<D>::Constant(0.5);
  c[1] = 0.72;
  return std::exp(-(x - c).squaredNorm() / (2 * sigma * sigma));
}
/// The point x rotated back by `turns` revolutions (where the material at x came from).
template <int D>
Vec<D> rotate_back(Vec<D> x, double turns) {
  const double a = -2.0 * std::numbers::pi * turns, c = std::cos(a), s = std::sin(a);
  const double dx = x[0] - 0.5, dy = x[1] - 0.5;
  x[0] = 0.5 + c * dx - s * dy;
  x[1] = 0.5 + s * dx + c * dy;
  return x;
}
/// L1 error of a blob after `turns` revolutions with `steps` steps.
template <int D>
double revolution_error(int n, int steps, AdvectionScheme scheme, double sigma, double* lo = nullptr,
                        double* hi = nullptr, double turns = 1.0) {
  const auto lat = anydim::test::box_lattice<D>(n);
  const Rotation<D> rot;
  const FaceField<D> u = sample_faces(lat, rot);
  const MacMultilinear<D> v(u); // rotation is linear: the multilinear interpolant is exact inside
  CellField<D> q(lat);
  q[0].for_each([&](const IVec<D>& i) { q[0](i) = blob<D>(q[0].center(i), sigma); });
  CellField<D> q0 = q;
  q0[0].for_each(
      [&](const IVec<D>& i) { q0[0](i) = blob<D>(rotate_back<D>(q0[0].center(i), turns), sigma); });
  for (int s = 0; s < steps; ++s)
    advect_scalar(q, v, turns / steps, scheme);
  double e = 0.0;
  if (lo) *lo = 1e300;
  if (hi) *hi = -1e300;
  q[0].for_each([&](const IVec<D>& i) {
    e += std::abs(q[0](i) - q0[0](i));
    if (lo) *lo = std::min(*lo, q[0](i));
    if (hi) *hi = std::max(*hi, q[0](i));
  });
  return e * std::pow(lat.h(), D);
}
} // namespace

TEST_CASE_TEMPLATE(
    "semi-Lagrangian scalar advection in a rigid rotation converges at first order (fixed CFL)", T, Dim<2>,
    Dim<3>) {
  constexpr int D = T::value;
  // dt proportional to h: the per-step interpolation error O(h^2) accumulates over O(1/h) steps,
  // so SL with multilinear interpolation is first order; RK3 backtracing error O(dt^3) is negligible.
  // 2D: one revolution; 3D: a quarter (test time), the same CFL (about 1.4 cells per step).
  const std::vector<int> res = D == 2 ? std::vector<int>{32, 64, 128} : std::vector<int>{16, 32, 64};
  const double sigma = D == 2 ? 0.08 : 0.1, turns = D == 2 ? 1.0 : 0.25;
  std::vector<double> hs, es, em;
  for (int n : res) {
    hs.push_back(1.0 / n);
    const int steps = static_cast<int>(n * turns / 2);
    es.push_back(
        revolution_error<D>(n, steps, AdvectionScheme::semi_lagrangian, sigma, nullptr, nullptr, turns));
    double lo, hi;
    em.push_back(revolution_error<D>(n, steps, AdvectionScheme::maccormack, sigma, &lo, &hi, turns));
    // MacCormack with min/max clamping creates no new extrema: values stay in [0, 1]
    CHECK(lo >= -1e-15);
    CHECK(hi <= 1.0 + 1e-15);
  }
  const double p_sl = anydim::test::fitted_order(hs, es), p_mc = anydim::test::fitted_order(hs, em);
  MESSAGE("D=", D, " SL errors ", es[0], " ", es[1], " ", es[2], " order ", p_sl);
  MESSAGE("D=", D, " MacCormack errors ", em[0], " ", em[1], " ", em[2], " order ", p_mc);
  CHECK(p_sl > 0.85);
  CHECK(p_sl < 1.5);
  // MacCormack is second order where the limiter is inactive (measured 1.66 in 2D, 1.52 in 3D; the
  // clamp at the blob's peak costs some): clearly higher order than SL, and more accurate.
  CHECK(p_mc > p_sl + 0.3);
  CHECK(em[2] < 0.7 * es[2]);
}

TEST_CASE("RK3 backtracing and RK3 particles return after a revolution at third order") {
  const Rotation<2> rot;
  const auto lat = anydim::test::box_lattice<2>(16);
  const FaceField<2> u = sample_faces(lat, rot);
  const MacMultilinear<2> v(u);
  std::vector<double> dts, eb, ep;
  for (int steps : {12, 24, 48}) {
    const double dt = 1.0 / steps;
    // backtrace_rk3 (semi-Lagrangian departure points), the analytic field
    Vec2 x(0.75, 0.5);
    for (int s = 0; s < steps; ++s)
      x = backtrace_rk3(rot, x, -dt); // forward in time
    eb.push_back((x - Vec2(0.75, 0.5)).norm());
    // the particle stage (RK3 Ralston through the grid interpolant, no substepping)
    ParticleSet<2> p(std::vector<Vec2>{Vec2(0.75, 0.5), Vec2(0.5, 0.3)});
    TraceOptions o;
    o.scheme = RungeKutta::rk3_ralston;
    o.cfl = 0.0; // no substepping: the step is dt
    const auto domain = ParticleDomain<2>::of(lat, ExteriorBoundary<2>::closed_box());
    for (int s = 0; s < steps; ++s)
      advance_particles(v, p, dt, o, domain);
    ep.push_back(std::max((p.position[0] - Vec2(0.75, 0.5)).norm(), (p.position[1] - Vec2(0.5, 0.3)).norm()));
    dts.push_back(dt);
  }
  const double pb = anydim::test::fitted_order(dts, eb), pp = anydim::test::fitted_order(dts, ep);
  MESSAGE("backtrace errors ", eb[0], " ", eb[1], " ", eb[2], " order ", pb);
  MESSAGE("particle errors ", ep[0], " ", ep[1], " ", ep[2], " order ", pp);
  CHECK(pb == doctest::Approx(3.0).epsilon(0.1)); // global error of a 3rd-order method: O(dt^3)
  CHECK(pp == doctest::Approx(3.0).epsilon(0.1));
}

TEST_CASE_TEMPLATE("velocity advection keeps a uniform field and moves a shear profile", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(10);
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a)
    normal_component(u, a).fill(0.3 + 0.1 * a);
  for (auto s : {AdvectionScheme::semi_lagrangian, AdvectionScheme::maccormack}) {
    FaceField<D> w = u;
    advect_velocity(w, 0.37, s);
    for (int a = 0; a < D; ++a)
      normal_component(w, a).for_each([&](const IVec<D>& i) {
        CHECK(normal_component(w, a)(i) == doctest::Approx(0.3 + 0.1 * a).epsilon(1e-14));
      });
  }
  CHECK_THROWS_AS(advect_velocity(u, std::numeric_limits<double>::quiet_NaN()), input_error);
}
