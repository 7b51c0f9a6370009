// A solid touching a closed domain wall (issue: "also a solid touching the domain wall"): inside the
// solid's ramp zone the plain additive correction beta (g o cp) leaks through the wall; the wall
// blend of AdditiveSolidRamp (curlflow/solid_ramp.hpp: beta m, m = 0 on walls the ambient potential
// ramps exactly) keeps the wall exact while the solid stays exact and the field divergence free.
// 2D and 3D from one code path; a random ambient potential that ignores the solid (the worst case)
// and a cut-cell projected flow past a ball centred on the wall.
#include "test_solid_support.hpp"

#include <bit>

using namespace anydim;
using namespace cftest;

namespace {

/// The same potential without ramped_wall(): AdditiveSolidRamp then applies the plain eq. 12.12
/// correction everywhere (what the code did before the wall blend), for the comparison.
template <class P>
struct WithoutWallInfo {
  static constexpr int dimension = P::dimension;
  P p;
  [[nodiscard]] PotentialJet<dimension> potential(const Vec<dimension>& x) const { return p.potential(x); }
};

template <int D>
Vec<D> wall_centre(const Lattice<D>& lat) {
  Vec<D> c = Vec<D>::Constant(0.45);
  c[0] = 0.3;
  c[1] = lat.origin()[1] + 0.05; // the ball (radius 0.2) crosses the low-y wall
  return c;
}

struct WallNumbers {
  double leak = 0.0; ///< max |u_y| / max|u| on the low-y wall within d0 of the solid (outside it)
  int points = 0;
};

/// Normal velocity at random points of the low-y wall that lie in the solid's ramp zone, outside the
/// solid (the fluid part of the wall).
template <class F>
WallNumbers wall_leak(const F& f, double max_speed, unsigned seed) {
  constexpr int D = F::dimension;
  const Lattice<D>& lat = f.domain();
  const auto& prox = f.proximity();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  WallNumbers w;
  for (int k = 0; k < 200000 && w.points < 10000; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = lat.origin()[a] + U(rng) * (lat.upper()[a] - lat.origin()[a]);
    x[1] = lat.origin()[1];
    const auto cp = prox.closest(x);
    if (!cp.found() || !(cp.distance < f.influence_radius()) || !(cp.distance > 1e-3 * f.influence_radius()))
      continue;
    if ((x - cp.point).dot(f.boundary().normal(static_cast<std::size_t>(cp.simplex))) <= 0.0) continue;
    ++w.points;
    w.leak = std::max(w.leak, std::abs(f.velocity(x)[1]) / max_speed);
  }
  return w;
}

/// Largest speed over random points of the box (the scale of every relative number here).
template <class F>
double max_speed(const F& f, unsigned seed) {
  constexpr int D = F::dimension;
  const Lattice<D>& lat = f.domain();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double m = 0.0;
  for (int k = 0; k < 20000; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = lat.origin()[a] + U(rng) * (lat.upper()[a] - lat.origin()[a]);
    m = std::max(m, f.velocity(x).norm());
  }
  return m;
}

// On the wall the blended potential IS the ambient one (m = 0 identically on the wall plane), so the
// wall's normal velocity is CurlFlow's own: the tangential curl of its exact wall target, zero up to
// the round-off of the B-spline sums (~1e2 eps max|u|); 1e-12 leaves a margin like the surface test.
constexpr double wall_tol = 1e-12;

} // namespace

TEST_CASE_TEMPLATE(
    "solid wall: a random flow past a solid through a closed wall -- wall exact with the blend", C, Case<2>,
    Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  const auto surface = round_surface<D>(wall_centre<D>(lat), 0.2, D == 2 ? 60 : 32);
  const auto flow = random_flow<D>(lat, 7);
  const auto f = with_solids(flow, surface);
  using Plain = WithoutWallInfo<CurlFlowPotential<D, 2>>;
  const AdditiveSolidRamp<Plain> plain(Plain{CurlFlowPotential<D, 2>{flow}}, surface, lat);
  const double umax = max_speed(f, 3);
  const auto before = wall_leak(plain, umax, 5);
  const auto after = wall_leak(f, umax, 5);
  MESSAGE("D=" << D << ": wall leak max|u.n|/max|u| at " << after.points << " wall points: plain ramp "
               << before.leak << ", with the wall blend " << after.leak);
  CHECK(after.points >= 10000);
  // The comparison is real: the plain ramp leaks (measured 17-21 % for this random ambient field).
  CHECK(before.leak > 1e-2);
  CHECK(after.leak <= wall_tol);
  // The solid stays exact and the field divergence free (blend region included: the surface sample
  // and the ramp-zone points reach the wall).
  const auto r = exactness(f, 10000, 61);
  MESSAGE("D=" << D << ": solid normal " << r.normal << ", divergence " << r.divergence);
  // Same bounds and reasons as test_solid_ramp.cpp (normal_tol, divergence_tol).
  CHECK(r.normal <= 1e-12);
  CHECK(r.divergence <= 1e-12);
}

// 2D only: the 3D cut-cell pressure solve of this support flow does not reach its 1e-13 tolerance
// with the ball cut by the wall (the 3D wall case is covered by the random ambient above).
TEST_CASE_TEMPLATE("solid wall: cut-cell flow past a ball on the wall -- wall and ball exact", C, Case<2>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 24 : 12);
  const auto cf = cut_cell_flow<D>(lat, wall_centre<D>(lat), 0.2, 9);
  CurlFlowOptions<D> o;
  o.boundary = ExteriorBoundary<D>::closed_box();
  const CurlFlow<D, 2> flow(cf.psi, o);
  const auto surface = round_surface<D>(wall_centre<D>(lat), 0.2, D == 2 ? 80 : 32);
  const auto f = with_solids(flow, surface);
  using Plain = WithoutWallInfo<CurlFlowPotential<D, 2>>;
  const AdditiveSolidRamp<Plain> plain(Plain{CurlFlowPotential<D, 2>{flow}}, surface, lat);
  const double umax = max_speed(f, 4);
  const auto before = wall_leak(plain, umax, 6);
  const auto after = wall_leak(f, umax, 6);
  MESSAGE("D=" << D << ": cut-cell flow, wall leak at " << after.points << " points: plain ramp "
               << before.leak << ", with the wall blend " << after.leak);
  CHECK(after.points >= 10000);
  CHECK(before.leak > 1e-4); // a real leak without the blend (measured 2.5 % in a 2D wind tunnel)
  CHECK(after.leak <= wall_tol);
  const auto r = exactness(f, 10000, 62);
  CHECK(r.normal <= 1e-12);
  CHECK(r.divergence <= 1e-12);
}

namespace {
/// A smooth analytic potential psi_c = 0.1 sin(w_c . x + p_c) that claims exact walls, so that the
/// wall blend is active while the ambient part stays C^infinity (CurlFlow's own wall ramp is only
/// piecewise smooth along the wall: its Whitney target kinks at grid lines).
template <int D>
struct SmoothPotential {
  static constexpr int dimension = D;
  static constexpr int C = potential_components<D>;
  [[nodiscard]] PotentialJet<D> potential(const Vec<D>& x) const {
    PotentialJet<D> j;
    for (int c = 0; c < C; ++c) {
      Vec<D> w;
      for (int a = 0; a < D; ++a)
        w[a] = 3.0 + 1.7 * a - 2.3 * c;
      const double th = w.dot(x) + 0.4 * c;
      j.value[c] = 0.1 * std::sin(th);
      j.gradient.row(c) = 0.1 * std::cos(th) * w.transpose();
      j.hessian[static_cast<std::size_t>(c)] = -0.1 * std::sin(th) * (w * w.transpose());
    }
    return j;
  }
  [[nodiscard]] bool ramped_wall(int, int) const { return true; }
};
} // namespace

TEST_CASE_TEMPLATE("solid wall: analytic Jacobian and velocity-only path in the blend region", C, Case<2>,
                   Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 16 : 10);
  // A smooth ambient potential so that central differences see the blend only.
  const AdditiveSolidRamp<SmoothPotential<D>> f(
      SmoothPotential<D>{}, round_surface<D>(wall_centre<D>(lat), 0.2, D == 2 ? 40 : 16), lat);
  const auto& prox = f.proximity();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double h = lat.h(), d0 = f.influence_radius(), step = 1e-5 * h;
  int tested = 0;
  double worst = 0, jmax = 0, path = 0, umax = 0, div = 0;
  for (int k = 0; k < 40000 && tested < 300; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = lat.origin()[a] + U(rng) * (lat.upper()[a] - lat.origin()[a]);
    x[1] = lat.origin()[1] + (0.05 + 0.9 * U(rng)) * d0; // within d0 of the wall: the blend is active
    const auto c0 = prox.closest(x);
    if (!c0.found() || !(c0.distance > 0.05 * d0 && c0.distance < 0.95 * d0)) continue;
    bool same = true; // no region switch within one step
    for (int a = 0; a < D && same; ++a)
      for (double s : {-1.0, 1.0}) {
        Vec<D> y = x;
        y[a] += s * step;
        const auto c1 = prox.closest(y);
        same = same && c1.simplex == c0.simplex && c1.face == c0.face;
      }
    if (!same) continue;
    ++tested;
    const auto J = f.jacobian(x);
    const Eigen::Matrix<double, D, D> Jfd = central_jacobian<D>(f, x, step);
    worst = std::max(worst, (J - Jfd).cwiseAbs().maxCoeff());
    jmax = std::max(jmax, J.cwiseAbs().maxCoeff());
    div = std::max(div, std::abs(J.trace()));
    const Vec<D> u = f.velocity(x);
    umax = std::max(umax, u.norm());
    path = std::max(path, (u - curl_of<D>(f.potential(x))).norm());
  }
  MESSAGE("D=" << D << ": " << tested << " blend points, |J - J_fd|/max|J| = " << worst / jmax
               << ", |u - curl psi''|/max|u| = " << path / umax << ", |div| h/max|u| = " << div * h / umax);
  CHECK(tested >= 300);
  // Central differences: as in test_solid_ramp.cpp (truncation ~1e-10, round-off ~1e-11 relative).
  CHECK(worst <= 1e-6 * jmax);
  // The velocity-only path (value + gradient jets) and the full jet agree to round-off.
  CHECK(path <= 1e-13 * umax);
  // Symmetric Hessians: the trace vanishes to round-off (test_solid_ramp.cpp's divergence_tol).
  CHECK(div * h <= 1e-12 * umax);
}
