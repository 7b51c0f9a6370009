// Exact solid boundaries by additive ramping (thesis eq. 11.8, 12.11-12.13; docs/design.md §1.5): zero normal
// velocity on the solid surface and zero analytic divergence everywhere, 2D and 3D from one code path,
// for a ball from a cut-cell flow, a rotated box (sharp corners / edges), a random star, an annulus /
// torus (genus 1), a solid through a domain wall and a solid thinner than 0.2 h.
#include "test_solid_support.hpp"

#include <string>

using namespace anydim;
using namespace cftest;

namespace {
// Normal velocity on the surface is the normal curl of the barycentric target (the eq. 12.11
// constraint residual, round-off) plus the ambient gradient's tangential part minus itself at cp = x
// (cancels to round-off of the B-spline sums, ~ 1e2 eps |u|): 1e-12 relative leaves a 40x margin.
constexpr double normal_tol = 1e-12;
// trace(J) pairs symmetric Hessian entries with opposite signs: round-off of |J| ~ max|u| / h
// (times the ramp's 1/d amplification next to sharp corners, which cancels as well).
constexpr double divergence_tol = 1e-12;
constexpr int surface_count = 10000;

template <int D>
Vec<D> centre(double x0, double y0, double z0 = 0.45) {
  Vec<D> c;
  c[0] = x0;
  c[1] = y0;
  if constexpr (D == 3) c[2] = z0;
  return c;
}

template <class F>
void check_exact(const F& f, const std::string& what, unsigned seed) {
  const auto r = exactness(f, surface_count, seed);
  INFO(what << ": normal " << r.normal << ", divergence " << r.divergence << ", KKT residual "
            << f.report().constraint_residual << " (initial " << f.report().initial_residual << ")");
  MESSAGE(what << " D=" << F::dimension << ": max |u.n|/max|u| = " << r.normal << ", max |div u| h/max|u| = "
               << r.divergence << ", KKT residual " << f.report().constraint_residual << " (from "
               << f.report().initial_residual << ", " << f.report().refinements << " passes)");
  CHECK(r.surface_points >= surface_count);
  CHECK(r.zone_points > surface_count / 4); // the divergence points really sample the ramp zone
  CHECK(r.normal <= normal_tol);
  CHECK(r.divergence <= divergence_tol);
  CHECK(f.report().constraint_residual <= 1e-14);
  // Without the ramp the surface is leaky: the comparison is real.
  double leak = 0;
  const auto pts = surface_points(f.boundary(), f.domain(), 200, seed + 1);
  for (const auto& [p, t] : pts)
    leak =
        std::max(leak, std::abs(f.ambient_velocity(p).dot(f.boundary().normal(static_cast<std::size_t>(t)))));
  CHECK(leak / r.max_speed > 1e-4);
}
} // namespace

TEST_CASE_TEMPLATE("solid ramp: ball in a cut-cell projected flow (level-set polygon / sphere mesh)", C,
                   Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  const Vec<D> c = centre<D>(0.2, 0.35);
  const auto cf = cut_cell_flow<D>(lat, c, 0.22, 11);
  CurlFlow<D, 2> flow(cf.psi);
  SolidBoundary<D> solid = [&] {
    if constexpr (D == 2)
      return SolidBoundary<2>::from_level_set(cf.ls); // the polygon of the cut cells (§11.2.3)
    else
      return round_surface<3>(c, 0.22, 32); // the original mesh, not marching cubes (§12.3.2)
  }();
  CHECK(solid.components() == 1);
  const auto f = with_solids(flow, solid);
  check_exact(f, "ball", 21);
  // 2D: the target of a closed polygon is one constant (eq. 12.11 with segment constraints).
  if constexpr (D == 2) {
    const auto& y = f.vertex_potentials();
    CHECK(y.maxCoeff() - y.minCoeff() <= 1e-14 * std::max(1.0, y.cwiseAbs().maxCoeff()));
  }
  // Far from the solid nothing changes.
  const Vec<D> far = lat.origin() + Vec<D>::Constant(0.02);
  CHECK(!f.in_ramp_zone(far));
  CHECK((f.velocity(far) - flow.velocity(far)).norm() == 0.0);
}

TEST_CASE_TEMPLATE("solid ramp: rotated box with sharp corners and edges", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  Vec<D> half = Vec<D>::Constant(0.13);
  half[0] = 0.2;
  const auto f = with_solids(random_flow<D>(lat, 3), box_surface<D>(centre<D>(0.25, 0.4), half, 0.4));
  check_exact(f, "box", 31);
  // Divergence right at the corners, where the closest feature is a vertex (Hess d ~ 1/d).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0, umax = 0;
  for (const auto& v : f.boundary().vertices())
    for (int k = 0; k < 50; ++k) {
      Vec<D> q = v;
      for (int a = 0; a < D; ++a)
        q[a] += 0.3 * lat.h() * U(rng) * (k < 25 ? 1e-6 : 1.0);
      const auto s = f.sample(q);
      worst = std::max(worst, std::abs(s.jacobian.trace()));
      umax = std::max(umax, s.velocity.norm());
    }
  CHECK(worst * lat.h() / umax <= divergence_tol);
}

TEST_CASE_TEMPLATE("solid ramp: random star-shaped closed surface", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  const auto f = with_solids(random_flow<D>(lat, 4),
                             round_surface<D>(centre<D>(0.25, 0.4), 0.2, D == 2 ? 60 : 24, 0.3, 9));
  check_exact(f, "star", 41);
}

TEST_CASE_TEMPLATE("solid ramp: annulus / torus (genus 1)", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  const auto ring = ring_surface<D>(centre<D>(0.25, 0.4), 0.22, 0.08, D == 2 ? 64 : 32);
  CHECK(ring.components() == (D == 2 ? 2 : 1));
  const auto f = with_solids(random_flow<D>(lat, 6), ring);
  check_exact(f, "ring", 51);
}

TEST_CASE_TEMPLATE("solid ramp: solid through a domain wall", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  // Centred on the low-y wall: half of it lies outside the box; only points inside are tested.
  Vec<D> c = centre<D>(0.25, lat.origin()[1]);
  // The plain correction (no wall blend): the random ambient potential ignores the solid, so the
  // blend's contact-line growth (test_solid_wall.cpp) would dominate max|u| here.
  SolidRampOptions o;
  o.exact_walls = false;
  const auto f = with_solids(random_flow<D>(lat, 7), round_surface<D>(c, 0.2, D == 2 ? 60 : 32), o);
  check_exact(f, "through wall", 61);
}

TEST_CASE_TEMPLATE("solid ramp: plate thinner than 0.2 h", C, Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  Vec<D> half = Vec<D>::Constant(0.15);
  half[1] = 0.05 * lat.h(); // thickness 0.1 h
  const auto f = with_solids(random_flow<D>(lat, 8), box_surface<D>(centre<D>(0.25, 0.4), half, 0.3));
  check_exact(f, "thin plate", 71);
}

TEST_CASE_TEMPLATE("solid ramp: analytic Jacobian agrees with central differences of the velocity", C,
                   Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 16 : 10);
  // Cubic Curl-Flow (C^1 velocity) so that the ambient part is smooth; a star surface with faces,
  // edges and corners in the ramp zone.
  const auto f = with_solids(random_flow<D, 3>(lat, 12),
                             round_surface<D>(centre<D>(0.25, 0.4), 0.2, D == 2 ? 24 : 12, 0.2, 3));
  const auto& prox = f.proximity();
  std::mt19937 rng(13);
  std::normal_distribution<double> G(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double h = lat.h(), step = 1e-5 * h;
  int tested = 0, corner_regions = 0;
  double worst = 0, jmax = 0;
  const auto pts = surface_points(f.boundary(), lat, 400, 17);
  for (const auto& [p, t] : pts) {
    Vec<D> dir;
    for (int a = 0; a < D; ++a)
      dir[a] = G(rng);
    const Vec<D> x = p + (0.05 + 0.9 * U(rng)) * f.influence_radius() * dir.normalized();
    const auto c0 = prox.closest(x);
    if (!c0.found() || !(c0.distance < f.influence_radius())) continue;
    // Skip points within one step of a region switch (closest simplex or face changes there).
    bool same = true;
    for (int a = 0; a < D && same; ++a)
      for (double s : {-1.0, 1.0}) {
        Vec<D> y = x;
        y[a] += s * step;
        const auto c1 = prox.closest(y);
        same = same && c1.simplex == c0.simplex && c1.face == c0.face;
      }
    if (!same) continue;
    ++tested;
    corner_regions += std::popcount(c0.face) < D;
    const auto J = f.jacobian(x);
    const Eigen::Matrix<double, D, D> Jfd = central_jacobian<D>(f, x, step);
    worst = std::max(worst, (J - Jfd).cwiseAbs().maxCoeff());
    jmax = std::max(jmax, J.cwiseAbs().maxCoeff());
  }
  MESSAGE("D=" << D << ": " << tested << " points (" << corner_regions
               << " in edge/vertex regions), max |J - J_fd| / max|J| = " << worst / jmax);
  CHECK(tested > 200);
  CHECK(corner_regions > 10);
  // Central differences: truncation step^2 |u'''| ~ 1e-10 |J| (u varies on the scale h), round-off
  // eps |u| / step ~ 1e-11 |J| h / h; 1e-6 leaves room for the 1/d growth near corners.
  CHECK(worst <= 1e-6 * jmax);
}

TEST_CASE_TEMPLATE(
    "solid ramp: CurlFlow::potential_jet is the full jet (curl = velocity, Hessian = d gradient)", C, Case<2>,
    Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(8);
  const auto flow = random_flow<D, 3>(lat, 12);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double wu = 0, wj = 0, wh = 0, um = 0, hm = 0;
  const double step = 1e-6;
  for (int k = 0; k < 100; ++k) {
    Vec<D> x = lat.origin();
    for (int a = 0; a < D; ++a)
      x[a] += U(rng) * (lat.upper()[a] - lat.origin()[a]);
    const auto pj = flow.potential_jet(x);
    wu = std::max(wu, (curl_of<D>(pj) - flow.velocity(x)).norm());
    wj = std::max(wj, (curl_jacobian_of<D>(pj) - flow.jacobian(x)).cwiseAbs().maxCoeff());
    um = std::max(um, flow.velocity(x).norm());
    for (int a = 0; a < D; ++a) {
      Vec<D> y0 = x, y1 = x;
      y0[a] -= step;
      y1[a] += step;
      const auto g =
          ((flow.potential_jet(y1).gradient - flow.potential_jet(y0).gradient) / (2 * step)).eval();
      for (int c = 0; c < potential_components<D>; ++c) {
        wh = std::max(
            wh,
            (g.row(c).transpose() - pj.hessian[static_cast<std::size_t>(c)].col(a)).cwiseAbs().maxCoeff());
        hm = std::max(hm, pj.hessian[static_cast<std::size_t>(c)].cwiseAbs().maxCoeff());
      }
    }
  }
  // Same sums as velocity() / jacobian(): equal to round-off (32 eps of the scale).
  CHECK(wu <= 32 * eps * um);
  CHECK(wj <= 32 * eps * hm);
  // Every Hessian entry (own-axis second derivatives included, which the curl never uses but the
  // solid ramp's P Hess P does): central differences, truncation ~ step^2, round-off eps/step.
  CHECK(wh <= 1e-6 * hm);
}

TEST_CASE_TEMPLATE("solid ramp: SolidCurlFlowInterpolation builds the exact field from a cut-cell context", C,
                   Case<2>, Case<3>) {
  constexpr int D = C::D;
  static_assert(InterpolantBuilder<SolidCurlFlowInterpolation<D, 2>, D>);
  const auto lat = box_lattice<D>(D == 2 ? 16 : 10);
  const Vec<D> c = centre<D>(0.2, 0.35);
  const auto cf = cut_cell_flow<D>(lat, c, 0.2, 19);
  FaceField<D> ones(lat);
  for (int a = 0; a < D; ++a)
    ones[a].for_each([&](const IVec<D>& i) { ones[a](i) = 1.0; });
  const auto walls = ExteriorBoundary<D>::closed_box();
  StageTimer timer;
  const InterpolantContext<D> ctx{cf.flux, ones, *cf.geometry, walls, &cf.ls, timer, 0.0};
  SolidBoundary<D> mesh;
  if constexpr (D == 3) mesh = round_surface<3>(c, 0.2, 24);
  SolidCurlFlowInterpolation<D, 2> builder(lat, walls, mesh);
  const auto f = builder(ctx);
  CHECK(f.boundary().simplex_count() > 20);
  const auto r = exactness(f, 2000, 23);
  CHECK(r.normal <= normal_tol);
  CHECK(r.divergence <= divergence_tol);
  if constexpr (D == 3) {
    SolidCurlFlowInterpolation<D, 2> no_mesh(lat, walls);
    CHECK_THROWS_AS((void)no_mesh(ctx), input_error);
  }
}

TEST_CASE_TEMPLATE("solid proximity: bucket closest points equal brute force; far queries skip the search", C,
                   Case<2>, Case<3>) {
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  const auto b = round_surface<D>(centre<D>(0.25, 0.4), 0.2, D == 2 ? 40 : 16, 0.3, 2)
                     .merged(box_surface<D>(centre<D>(0.55, 0.7), Vec<D>::Constant(0.08), 0.5));
  const double r = lat.h();
  std::vector<ProximityOptions> variants = {
      {1, ProximityBackend::buckets}, {2, ProximityBackend::buckets}, {3, ProximityBackend::buckets}};
#if defined(ANYDIM_HAS_CGAL)
  if constexpr (D == 3) variants.push_back({2, ProximityBackend::cgal_aabb});
#endif
  for (const auto& opt : variants) {
    const SolidProximity<D> prox(b, lat, r, opt);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    int near = 0, far = 0, skipped = 0;
    double worst = 0;
    for (int k = 0; k < 3000; ++k) {
      Vec<D> x;
      for (int a = 0; a < D; ++a)
        x[a] = lat.origin()[a] + U(rng) * (lat.upper()[a] - lat.origin()[a]);
      ClosestPoint<D> best;
      for (std::size_t t = 0; t < b.simplex_count(); ++t) {
        const auto c = prox.on_simplex(x, static_cast<int>(t));
        if (c.distance < best.distance) best = c;
      }
      if (best.distance < r) {
        ++near;
        REQUIRE(prox.near(x)); // the sub-bucket lists are a conservative distance bound
        const auto c = prox.closest(x);
        REQUIRE(c.found());
        worst = std::max(worst, std::abs(c.distance - best.distance) + (c.point - best.point).norm());
      } else {
        ++far;
        skipped += prox.near(x) ? 0 : 1;
      }
    }
    INFO("subdivision " << opt.subdivision << (opt.backend == ProximityBackend::cgal_aabb ? " (CGAL)" : ""));
    CHECK(near > 200);
    // Winner data from the same generic face search: identical up to ties between simplices sharing
    // the closest point (then both give the same point up to a few ulps of the unit box: 1e-15).
    CHECK(worst <= 1e-15);
    // Most far queries list no simplex at all (the bound is one sub-bucket coarse).
    CHECK(skipped > far / 2);
    MESSAGE("D=" << D << " k=" << opt.subdivision << ": " << near << " near, " << far << " far of which "
                 << skipped << " skip the search");
  }
  CHECK_THROWS_AS((void)SolidProximity<D>(b, lat, r, ProximityOptions{0, ProximityBackend::buckets}),
                  input_error);
  if constexpr (D == 2)
    CHECK_THROWS_AS((void)SolidProximity<D>(b, lat, r, ProximityOptions{1, ProximityBackend::cgal_aabb}),
                    input_error);
}

TEST_CASE_TEMPLATE("solid ramp: the velocity-only path equals the curl of the full potential jet", C, Case<2>,
                   Case<3>) {
  // velocity() skips every Hessian (the ambient field's own velocity far from solids, value +
  // gradient jets at x and cp(x) in ramp zones); it must agree with curl_of(potential(x)), which the
  // exactness tests above validate, to round-off of the B-spline sums (~1e2 eps |u|).
  constexpr int D = C::D;
  const auto lat = box_lattice<D>(D == 2 ? 20 : 12);
  const auto f =
      with_solids(random_flow<D>(lat, 9), round_surface<D>(centre<D>(0.45, 0.5), 0.2, D == 2 ? 60 : 16));
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst = 0, umax = 0;
  int zone = 0;
  for (int k = 0; k < 4000; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
    const Vec<D> fast = f.velocity(x), full = curl_of<D>(f.potential(x));
    worst = std::max(worst, (fast - full).norm());
    umax = std::max(umax, full.norm());
    zone += f.in_ramp_zone(x) ? 1 : 0;
  }
  CHECK(zone > 100); // the ramp zone is sampled, not only the far field
  CHECK(worst <= 1e-13 * umax);
}
