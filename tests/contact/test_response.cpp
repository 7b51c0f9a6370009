// Collision response (Bridson, Fedkiw and Anderson 2002): momentum conservation of the impulses and the
// rigid impact zones, kinetic energy, Coulomb friction on an inclined plane, option errors, an
// intersecting start state, and shells / rods stepped by ImplicitEuler with set_contact staying
// intersection free.
#include <anydim/contact/response.hpp>
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include <doctest/doctest.h>

#include "../../bench/contact_scenes.hpp"

#include <cmath>
#include <numbers>
#include <vector>

using namespace anydim;
using namespace anydim::contact;

namespace {

struct Momenta {
  Vec3 p = Vec3::Zero(), l = Vec3::Zero();
  double p_scale = 0, l_scale = 0, kinetic = 0;
};
Momenta momenta(const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<double>& w) {
  Momenta m;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double mi = 1.0 / w[i];
    m.p += mi * v[i];
    m.l += mi * x[i].cross(v[i]);
    m.p_scale += mi * v[i].norm();
    m.l_scale += mi * x[i].norm() * v[i].norm();
    m.kinetic += 0.5 * mi * v[i].squaredNorm();
  }
  return m;
}

/// Triangle (0, 1, 2) at z = 0 and a second body: a point (degenerate rod edge) or a triangle above.
struct TwoBodies {
  std::vector<Vec3> x, v;
  std::vector<double> w;
  Primitives P;
};
TwoBodies point_over_triangle(double gap, const Vec3& vp) {
  TwoBodies b;
  b.x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.3, gap}};
  b.v = {{0.1, -0.2, 0.3}, {-0.05, 0.1, 0.2}, {0.02, 0.03, 0.1}, vp};
  b.w = {1.0, 0.5, 1.0 / 3, 0.25};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}};
  const std::vector<std::array<int, 2>> rods{{3, 3}};
  const std::vector<double> r{0.0};
  b.P = make_primitives(4, tris, rods, r);
  return b;
}
/// Two free triangles: edge (3, 4) of the upper one crosses edge (1, 2) of the lower one from above.
TwoBodies crossing_edges(double gap, double speed) {
  TwoBodies b;
  b.x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, gap}, {0.8, 0.8, gap}, {1.5, 1.5, 0.5 + gap}};
  b.v = {{0.1, 0, 0}, {0, 0.2, 0.1}, {0, 0, 0.3}, {0.1, 0.2, -speed}, {-0.1, 0, -speed}, {0, 0.1, -speed}};
  b.w = {1.0, 0.5, 1.0 / 3, 0.25, 0.2, 1.0};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {3, 4, 5}};
  b.P = make_primitives(6, tris, {}, {});
  return b;
}

double worst_p = 0, worst_l = 0; // largest relative momentum errors seen (reported)
void check_conserved(const TwoBodies& before, const std::vector<Vec3>& v_after, bool angular) {
  const Momenta a = momenta(before.x, before.v, before.w), b = momenta(before.x, v_after, before.w);
  worst_p = std::max(worst_p, (a.p - b.p).norm() / a.p_scale);
  if (angular) worst_l = std::max(worst_l, (a.l - b.l).norm() / a.l_scale);
  // the velocities did change (else the check is empty)
  double change = 0;
  for (std::size_t i = 0; i < v_after.size(); ++i)
    change = std::max(change, (v_after[i] - before.v[i]).norm());
  CHECK(change > 1e-6);
  // 1e-12 relative: each impulse sums to zero exactly up to rounding (~1e-16 per operation, a few
  // dozen operations per pair and iteration).
  CHECK((a.p - b.p).norm() <= 1e-12 * a.p_scale);
  if (angular) CHECK((a.l - b.l).norm() <= 1e-12 * a.l_scale);
}

} // namespace

TEST_CASE("Euclidean CCD: no hit at 1.5 d along a diagonal (the box version hits), hits a true contact") {
  // A point moving parallel to a triangle whose normal is (1, 1, 1)/sqrt(3), 1.5 d above its interior:
  // |F|_inf = 1.5 d / sqrt(3) = 0.87 d <= d (the box version hits), |F|_2 = 1.5 d > d.
  const double d = 1e-2;
  const Vec3 n = Vec3(1, 1, 1).normalized();
  const Vec3 e1 = Vec3(1, -1, 0).normalized(), e2 = n.cross(e1);
  const Vec3 A = -e1 - e2, B = 2 * e1 - e2, C = -e1 + 2 * e2; // triangle in the plane through 0, normal n
  const Vec3 p0 = 1.5 * d * n - 0.1 * e1, p1 = 1.5 * d * n + 0.1 * e1;
  CcdOptions o;
  o.thickness = d;
  CHECK(vertex_face_ccd(p0, A, B, C, p1, A, B, C, o).hit);
  o.euclidean = true;
  CHECK(!vertex_face_ccd(p0, A, B, C, p1, A, B, C, o).hit);
  const Vec3 q1 = 0.5 * d * n + 0.1 * e1; // reaches 0.5 d: a true hit, toi <= the time |F|_2 = d (t = 0.5)
  const CcdResult r = vertex_face_ccd(p0, A, B, C, q1, A, B, C, o);
  CHECK(r.hit);
  CHECK(r.toi <= 0.5);
  MESSAGE("euclidean toi ", r.toi, " capped ", r.capped, " boxes ", r.iterations);
  CHECK(r.toi >= 0.5 - 1e-3); // tight in Euclidean distance: 1e-3 of the step is 1e-5 in distance
}

TEST_CASE("contact options: typed errors for bad values") {
  const auto b = point_over_triangle(0.1, Vec3::Zero());
  auto bad = [&](auto&& edit) {
    ContactOptions o;
    edit(o);
    std::vector<Vec3> v = b.v;
    CHECK_THROWS_AS((void)resolve_contacts(b.P, o, b.x, v, b.w, 0.01), input_error);
    CHECK_THROWS_AS((void)make_contact(b.P, Eigen::VectorXd::Ones(12), o), input_error);
  };
  bad([](ContactOptions& o) { o.thickness = 0; });
  bad([](ContactOptions& o) { o.thickness = -1e-3; });
  bad([](ContactOptions& o) { o.thickness = NAN; });
  bad([](ContactOptions& o) { o.friction = -0.1; });
  bad([](ContactOptions& o) { o.ccd_iterations = -1; });
  bad([](ContactOptions& o) { o.max_zone_iterations = 0; });
  bad([](ContactOptions& o) { o.repulsion_stiffness = -1; });
  std::vector<Vec3> v = b.v;
  CHECK_THROWS_AS((void)resolve_contacts(b.P, ContactOptions{}, b.x, v, b.w, 0.0), input_error);
  std::vector<double> w = b.w;
  w[0] = -1;
  CHECK_THROWS_AS((void)resolve_contacts(b.P, ContactOptions{}, b.x, v, w, 0.01), input_error);
}

TEST_CASE("contact impulses between free bodies conserve linear and angular momentum") {
  // ccd_iterations = 0: proximity impulses (moment zero about x0, the normal is along P - Q) and
  // rigid zones (built at x0) only; CCD impulses act at the time of impact (checked below, linear).
  ContactOptions o;
  o.ccd_iterations = 0;
  for (double mu : {0.0, 0.4}) {
    o.friction = mu;
    { // point-triangle in proximity (gap 0.4 thickness), approaching
      const auto b = point_over_triangle(4e-4, {0.3, -0.1, -0.5});
      std::vector<Vec3> v = b.v;
      const auto rep = resolve_contacts(b.P, o, b.x, v, b.w, 0.01);
      CHECK(rep.proximity_pairs == 1);
      check_conserved(b, v, mu == 0);
      CHECK(contact::detail::relative({3, 0, 1, 2}, {1, -0.5, -0.2, -0.3}, v).z() > -0.5); // approach reduced
    }
    { // edge-edge in proximity
      const auto b = crossing_edges(5e-4, 0.3);
      std::vector<Vec3> v = b.v;
      const auto rep = resolve_contacts(b.P, o, b.x, v, b.w, 0.01);
      CHECK(rep.proximity_pairs >= 1);
      check_conserved(b, v, mu == 0);
    }
    { // fast head-on: no proximity, CCD finds it, the rigid impact zone resolves it
      const auto b = point_over_triangle(0.05, {0.0, 0.0, -20.0});
      std::vector<Vec3> v = b.v;
      const auto rep = resolve_contacts(b.P, o, b.x, v, b.w, 0.01);
      CHECK(rep.proximity_pairs == 0);
      CHECK(rep.impact_zones == 1);
      check_conserved(b, v, true); // a zone conserves both (no friction in a zone)
    }
  }
  MESSAGE("largest relative momentum errors: linear ", worst_p, ", angular ", worst_l);
  { // CCD impulses (default iterations): linear momentum
    const auto b = crossing_edges(0.05, 20.0);
    std::vector<Vec3> v = b.v;
    const auto rep = resolve_contacts(b.P, ContactOptions{}, b.x, v, b.w, 0.01);
    REQUIRE(!rep.ccd_hits.empty());
    CHECK(rep.ccd_hits[0] >= 1);
    check_conserved(b, v, false);
  }
}

TEST_CASE("contact response never increases kinetic energy without friction (approaching pairs)") {
  // Inelastic impulses and rigid zones are M-orthogonal projections; the repulsion and the CCD
  // separation target only act on pairs that end closer than the thickness, which approaching pairs
  // starting farther apart do not: KE must not grow (1e-12 relative: rounding).
  for (int ccd : {0, 1, 4}) {
    for (double speed : {0.05, 1.0, 20.0}) {
      ContactOptions o;
      o.ccd_iterations = ccd;
      const auto b = crossing_edges(0.01, speed);
      std::vector<Vec3> v = b.v;
      (void)resolve_contacts(b.P, o, b.x, v, b.w, 0.01);
      const double k0 = momenta(b.x, b.v, b.w).kinetic, k1 = momenta(b.x, v, b.w).kinetic;
      CHECK(k1 <= k0 * (1 + 1e-12));
      const auto c = point_over_triangle(0.01, {0.1, 0.0, -speed});
      v = c.v;
      (void)resolve_contacts(c.P, o, c.x, v, c.w, 0.01);
      CHECK(momenta(c.x, v, c.w).kinetic <= momenta(c.x, c.v, c.w).kinetic * (1 + 1e-12));
    }
  }
}

namespace {
/// A point sliding on a fixed inclined square (two triangles) for `steps` steps of h under gravity,
/// starting at rest 0.999 thickness above it. Returns the downslope displacement and velocity.
/// component_friction: ContactOptions::component_friction (component 0 the square, 1 the point).
std::pair<double, double> incline(double theta, double mu, int steps, double h,
                                  std::vector<double> component_friction = {}) {
  const double L = 1.0, th = 1e-3, g = 9.81;
  const Vec3 e1 = Vec3::UnitX(), up(0, std::cos(theta), std::sin(theta)),
             n(0, -std::sin(theta), std::cos(theta));
  auto at = [&](double a, double b, double d) { return Vec3(a * e1 + b * up + d * n); };
  std::vector<Vec3> x{at(-L, -L, 0), at(L, -L, 0), at(L, L, 0), at(-L, L, 0),
                      at(0.5 * L, 0.4 * L, 0.999 * th)};
  std::vector<Vec3> v(5, Vec3::Zero());
  const std::vector<double> w{0, 0, 0, 0, 1.0};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {0, 2, 3}};
  const std::vector<std::array<int, 2>> rods{{4, 4}};
  const std::vector<double> r{0.0};
  const Primitives P = make_primitives(5, tris, rods, r);
  ContactOptions o;
  o.thickness = th;
  o.friction = mu;
  o.component_friction = std::move(component_friction);
  const Vec3 start = x[4];
  for (int k = 0; k < steps; ++k) {
    v[4] += h * Vec3(0, 0, -g);
    (void)resolve_contacts(P, o, x, v, w, h);
    for (int i = 0; i < 5; ++i)
      x[static_cast<std::size_t>(i)] += h * v[static_cast<std::size_t>(i)];
    const double d = n.dot(x[4] - x[0]);
    CHECK(d > 0.1 * th);  // never through the plane (the CCD separation d_ccd)
    CHECK(d < 1.01 * th); // and stays in contact (the repulsion only removes the 1e-6 overlap)
  }
  return {-up.dot(x[4] - start), -up.dot(v[4])};
}
} // namespace

TEST_CASE("Coulomb friction on an inclined plane: sticks for tan(theta) < mu, slides at g (sin - mu cos)") {
  const double mu = 0.5, h = 0.01, g = 9.81;
  const int steps = 50;
  for (double theta : {0.3, 0.45}) { // tan = 0.309, 0.483 < 0.5
    const auto [s, vs] = incline(theta, mu, steps, h);
    CHECK(std::abs(s) < 1e-12); // static friction removes the tangential velocity exactly
    CHECK(std::abs(vs) < 1e-12);
  }
  for (double theta : {0.5, 0.7}) { // tan = 0.546, 0.842 > 0.5
    const auto [s, vs] = incline(theta, mu, steps, h);
    const double a = vs / (steps * h), expected = g * (std::sin(theta) - mu * std::cos(theta));
    MESSAGE("theta ", theta, ": sliding acceleration ", a, " expected ", expected, " rel err ",
            std::abs(a - expected) / expected);
    // 2 %: the only deviation is the friction of the repulsion impulse (0.1 of the 1e-6 overlap per
    // step against h g cos(theta) ~ 0.08 m/s: ~1e-4 relative).
    CHECK(std::abs(a - expected) <= 0.02 * expected);
    CHECK(s > 0);
  }
  { // frictionless: slides at g sin(theta)
    const auto [s, vs] = incline(0.3, 0.0, steps, h);
    CHECK(std::abs(vs / (steps * h) - g * std::sin(0.3)) <= 0.02 * g * std::sin(0.3));
    CHECK(s > 0);
  }
}

TEST_CASE("per-component thickness and friction: typed errors naming the option, the sizes, the entry") {
  const auto b = point_over_triangle(0.1, Vec3::Zero());
  REQUIRE(b.P.component_count == 2); // the triangle and the point
  auto bad = [&](auto&& edit, const char* says) {
    ContactOptions o;
    edit(o);
    std::vector<Vec3> v = b.v;
    CHECK_THROWS_WITH_AS((void)resolve_contacts(b.P, o, b.x, v, b.w, 0.01), doctest::Contains(says),
                         input_error);
    CHECK_THROWS_WITH_AS((void)make_contact(b.P, Eigen::VectorXd::Ones(12), o), doctest::Contains(says),
                         input_error);
  };
  bad(
      [](ContactOptions& o) {
        o.component_thickness = {1e-3, 2e-3, 3e-3};
      },
      "component_thickness: expected 2 entries");
  bad([](ContactOptions& o) { o.component_thickness = {1e-3}; }, "or none, got 1");
  bad(
      [](ContactOptions& o) {
        o.component_friction = {0.1, 0.2, 0.3};
      },
      "component_friction: expected 2 entries");
  bad(
      [](ContactOptions& o) {
        o.component_thickness = {1e-3, -1e-3};
      },
      "component_thickness[1] (component 1) must be finite and > 0");
  bad([](ContactOptions& o) { o.component_thickness = {0.0, 1e-3}; }, "component_thickness[0]");
  bad([](ContactOptions& o) { o.component_thickness = {1e-3, NAN}; }, "component_thickness[1]");
  bad([](ContactOptions& o) { o.component_thickness = {INFINITY, 1e-3}; }, "component_thickness[0]");
  bad(
      [](ContactOptions& o) {
        o.component_friction = {-0.1, 0.2};
      },
      "component_friction[0] (component 0) must be finite and >= 0");
  bad([](ContactOptions& o) { o.component_friction = {0.1, NAN}; }, "component_friction[1]");
  bad([](ContactOptions& o) { o.component_friction = {INFINITY, 0.1}; }, "component_friction[0]");
  // Values alone are checked without the primitives too (the stage re-checks both on every call).
  ContactOptions neg;
  neg.component_friction = {0.1, -1.0};
  CHECK_THROWS_WITH_AS(check_contact_options(neg), doctest::Contains("component_friction[1]"), input_error);
  ContactOptions ok; // one entry per component, friction 0 allowed
  ok.component_thickness = {1e-3, 2e-3};
  ok.component_friction = {0.0, 0.5};
  std::vector<Vec3> v = b.v;
  CHECK_NOTHROW((void)resolve_contacts(b.P, ok, b.x, v, b.w, 0.01));
  CHECK_NOTHROW((void)make_contact(b.P, Eigen::VectorXd::Ones(12), ok));
}

namespace {
/// A fixed square (two triangles, component 0) at z = 0 and two free points A (component 1) and B
/// (component 2) starting at rest 1 cm above it, falling under gravity for 150 steps of 0.01 s through
/// resolve_contacts. Heights at the end and the smallest height at any step end.
struct Settled {
  double za = 0, zb = 0, min_a = 1e9, min_b = 1e9;
};
Settled settle(const ContactOptions& o) {
  const double g = 9.81, h = 0.01;
  std::vector<Vec3> x{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {-0.5, 0.2, 0.01}, {0.5, -0.2, 0.01}};
  std::vector<Vec3> v(6, Vec3::Zero());
  const std::vector<double> w{0, 0, 0, 0, 1.0, 1.0};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {0, 2, 3}};
  const std::vector<std::array<int, 2>> rods{{4, 4}, {5, 5}};
  const std::vector<double> r{0.0, 0.0};
  const Primitives P = make_primitives(6, tris, rods, r);
  REQUIRE(P.component_count == 3);
  Settled s;
  for (int k = 0; k < 150; ++k) {
    v[4].z() -= h * g;
    v[5].z() -= h * g;
    (void)resolve_contacts(P, o, x, v, w, h);
    for (std::size_t i = 4; i < 6; ++i)
      x[i] += h * v[i];
    s.min_a = std::min(s.min_a, x[4].z());
    s.min_b = std::min(s.min_b, x[5].z());
  }
  s.za = x[4].z();
  s.zb = x[5].z();
  return s;
}
} // namespace

TEST_CASE("per-component thickness: a pair rests max(h_a, h_b) apart; the thinner alone ends closer") {
  // At rest the proximity stage cancels the step's h g of approach and pushes the overlap o = D - d out
  // at 0.1 o / h (k h o = 100 o exceeds the cap 10 o), so the gap goes D - o0 0.9^n -> D from below:
  // after ~145 steps in contact 0.9^145 ~ 2e-7 of it is left. 1e-5 relative: that, with margin.
  const double thin = 1e-3, thick = 4e-3;
  auto rests_at = [](double z, double D) {
    CHECK(z >= D * (1 - 1e-5));
    CHECK(z <= D * (1 + 1e-12)); // approached from below, never pushed past D
  };
  ContactOptions o;
  o.thickness = thin;
  const Settled scene = settle(o);
  rests_at(scene.za, thin);
  rests_at(scene.zb, thin);
  o.component_thickness = {thin, thin, thin}; // the same value per component: the same arithmetic
  const Settled same = settle(o);
  CHECK(same.za == scene.za);
  CHECK(same.zb == scene.zb);
  o.component_thickness = {thin, thick, thin}; // A thick, the square and B thin
  const Settled a_thick = settle(o);
  rests_at(a_thick.za, thick); // A's pairs: max(thin, thick)
  rests_at(a_thick.zb, thin);  // B's pairs stay thin although the broad phase inflates by 4 mm
  o.component_thickness = {thick, thin, thin}; // the square thick: both points kept 4 mm away
  const Settled square_thick = settle(o);
  rests_at(square_thick.za, thick);
  rests_at(square_thick.zb, thick);
  MESSAGE("rest heights: scene-wide ", scene.za, " / ", scene.zb, "; A thick ", a_thick.za, " / ", a_thick.zb,
          "; square thick ", square_thick.za, " / ", square_thick.zb, "; lowest ", a_thick.min_a, " / ",
          a_thick.min_b, ", ", square_thick.min_a, " / ", square_thick.min_b);
  // The points arrive at 0.3-0.4 m/s (3-4 mm per step): the CCD of the pair (d_ccd = 0.1 max(h_a, h_b))
  // keeps every step end at least that far away.
  CHECK(scene.min_a >= 0.1 * thin);
  CHECK(a_thick.min_a >= 0.1 * thick);
  CHECK(a_thick.min_b >= 0.1 * thin);
  CHECK(a_thick.min_b < 0.1 * thick); // ... and the thin pair does come closer than the thick pair's
  CHECK(square_thick.min_b >= 0.1 * thick);
}

TEST_CASE("per-component friction: a pair uses min(mu_a, mu_b) (proximity on an incline, CCD impulse)") {
  const double h = 0.01, g = 9.81, theta = std::atan(0.4); // sticks iff the pair's mu >= 0.4
  const int steps = 50;
  { // square 0.5, point 0.45: min 0.45 >= 0.4, sticks (static friction removes v_T exactly)
    const auto [s, vs] = incline(theta, 0.0, steps, h, {0.5, 0.45});
    CHECK(std::abs(s) < 1e-12);
    CHECK(std::abs(vs) < 1e-12);
  }
  // Square 0.9, point 0.2: min 0.2 slides at g (sin - 0.2 cos); the geometric mean sqrt(0.18) = 0.42,
  // the mean 0.55 and the max 0.9 would all stick.
  const auto [s1, v1] = incline(theta, 0.0, steps, h, {0.9, 0.2});
  const double a = v1 / (steps * h), expected = g * (std::sin(theta) - 0.2 * std::cos(theta));
  MESSAGE("min(0.9, 0.2) on tan theta 0.4: acceleration ", a, " expected ", expected);
  CHECK(std::abs(a - expected) <= 0.02 * expected); // 2 %: as the scene-wide incline test above
  CHECK(s1 > 0);
  const auto [s2, v2] = incline(theta, 0.0, steps, h, {0.2, 0.9}); // symmetric
  CHECK(s2 == s1);
  CHECK(v2 == v1);
  const auto [s3, v3] = incline(theta, 0.2, steps, h); // scene-wide 0.2: the same arithmetic
  CHECK(s3 == s1);
  CHECK(v3 == v1);
  { // a frictionless point on the rough square slides at g sin(theta)
    const auto [s, vs] = incline(theta, 0.0, steps, h, {0.9, 0.0});
    CHECK(std::abs(vs / (steps * h) - g * std::sin(theta)) <= 0.02 * g * std::sin(theta));
    CHECK(s > 0);
  }
  // CCD impulse: a point 1 cm above a fixed horizontal square at (0.5, 0, -2) m/s (2 cm per step, no
  // proximity pair). At the hit dv_N = 2 (inelastic; the 0.5 thickness target is below the 1 cm start
  // gap), so friction removes up to mu * 2 of |v_T| = 0.5: with min(0.9, 0.2) = 0.2 it keeps 0.1 m/s,
  // with min(0.9, 0.3) = 0.3 it sticks.
  auto ccd = [](std::vector<double> mu) {
    const std::vector<Vec3> x{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {0.3, -0.5, 0.01}};
    std::vector<Vec3> v(5, Vec3::Zero());
    v[4] = Vec3(0.5, 0, -2);
    const std::vector<double> w{0, 0, 0, 0, 1.0};
    const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {0, 2, 3}};
    const std::vector<std::array<int, 2>> rods{{4, 4}};
    const std::vector<double> r{0.0};
    ContactOptions o;
    o.component_friction = std::move(mu);
    const auto rep = resolve_contacts(make_primitives(5, tris, rods, r), o, x, v, w, 0.01);
    CHECK(rep.proximity_pairs == 0);
    REQUIRE(!rep.ccd_hits.empty());
    CHECK(rep.ccd_hits[0] == 1);
    return v[4];
  };
  const Vec3 kinetic = ccd({0.9, 0.2}), stuck = ccd({0.9, 0.3});
  MESSAGE("CCD friction: min 0.2 -> ", kinetic.transpose(), ", min 0.3 -> ", stuck.transpose());
  // The normal at the hit is the plane's (+z) and the square is fixed: the relative velocity is the
  // point's, so the results are exact up to rounding (1e-12).
  CHECK((kinetic - Vec3(0.1, 0, 0)).norm() < 1e-12);
  CHECK(stuck.norm() < 1e-12);
}

TEST_CASE("ignore_initial_proximity: parts built touching are not pushed apart") {
  // A held triangle and a vertical rod standing 0.5 mm above it (thickness 1 mm): at rest the
  // proximity stage repels the rod's foot at every step (the energy this adds drove a connected toy
  // ball from 1.3 J to 19 J in 200 frames); with ignore_initial_proximity the pairs closer than the
  // thickness at the first call are excluded for good and the velocities stay exactly zero.
  const std::vector<Vec3> x{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 5e-4}, {0.2, 0.2, 0.05}};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}};
  const std::vector<std::array<int, 2>> rods{{3, 4}};
  const std::vector<double> radii{0.0};
  Eigen::VectorXd q(15), v = Eigen::VectorXd::Zero(15);
  for (int i = 0; i < 5; ++i)
    q.segment<3>(3 * i) = x[static_cast<std::size_t>(i)];
  std::vector<char> fixed(15, 0);
  for (int c = 0; c < 9; ++c)
    fixed[static_cast<std::size_t>(c)] = 1; // the triangle is held
  ContactOptions o;
  o.thickness = 1e-3;
  Eigen::VectorXd v0 = v;
  (void)make_contact(make_primitives(5, tris, rods, radii), Eigen::VectorXd::Ones(15), o)
      ->apply(q, v0, fixed, 0.01);
  CHECK(v0[3 * 3 + 2] > 0); // repelled at rest without the option
  o.ignore_initial_proximity = true;
  auto stage = make_contact(make_primitives(5, tris, rods, radii), Eigen::VectorXd::Ones(15), o);
  Eigen::VectorXd v1 = v;
  (void)stage->apply(q, v1, fixed, 0.01);
  CHECK(v1.norm() == 0.0); // no impulse on anything (exact: nothing was touched)
  CHECK(!stage->skipped().point_triangle.empty());
  (void)stage->apply(q, v1, fixed, 0.01); // and at the next step
  CHECK(v1.norm() == 0.0);
}

#if defined(ANYDIM_HAS_CGAL)

TEST_CASE("an intersecting start state raises input_error naming the pair, unless ignored") {
  const std::vector<Vec3> x{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.3, 0.1, 1}};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {3, 4, 5}};
  Eigen::VectorXd q(18), v = Eigen::VectorXd::Zero(18);
  for (int i = 0; i < 6; ++i)
    q.segment<3>(3 * i) = x[static_cast<std::size_t>(i)];
  const std::vector<char> fixed(18, 0);
  auto stage = make_contact(make_primitives(6, tris, {}, {}), Eigen::VectorXd::Ones(18));
  CHECK_THROWS_WITH_AS((void)stage->apply(q, v, fixed, 0.01), doctest::Contains("triangles 0 and 1"),
                       input_error);
  ContactOptions o;
  o.ignore_initial_intersections = true;
  auto lenient = make_contact(make_primitives(6, tris, {}, {}), Eigen::VectorXd::Ones(18), o);
  const auto rep = lenient->apply(q, v, fixed, 0.01);
  CHECK(rep.impact_zones == 0);
  CHECK(!lenient->skipped().empty());
}

namespace {
using ShellModel = model_type<ShellParts>;
using RodModel = model_type<RodParts>;

std::vector<Vec3> positions_of(const Eigen::VectorXd& q, int nv) {
  std::vector<Vec3> x(static_cast<std::size_t>(nv));
  for (int i = 0; i < nv; ++i)
    x[static_cast<std::size_t>(i)] = q.segment<3>(3 * i);
  return x;
}
} // namespace

namespace {
/// Totals over a contact scene's steps: step time, contact stage time, the summed ContactReport.
struct SceneTotals {
  double step_seconds = 0.0, contact_seconds = 0.0;
  ContactReport contact;
  [[nodiscard]] int ccd_hits() const {
    int h = 0;
    for (int k : contact.ccd_hits)
      h += k;
    return h;
  }
  [[nodiscard]] double contact_percent() const { return 100 * contact_seconds / step_seconds; }
};

/// One timed step of `sim`, added to `t`.
template <class Sim>
StepReport timed_step(Sim& sim, SceneTotals& t) {
  const double t0 = seconds_now();
  StepReport rep = sim.step();
  t.step_seconds += seconds_now() - t0;
  t.contact_seconds += rep.contact_seconds;
  t.contact.accumulate(rep.contact);
  return rep;
}
} // namespace

TEST_CASE("a cloth square dropped on a fixed obstacle and on a second cloth stays intersection free") {
  // Cloth 12 x 12 (0.4 m) at z = 0.03 over a fixed 0.16 m square at z = 0 and a second, free cloth
  // pinned at its four corners at z = -0.02 below it.
  const int n = 12;
  GenerateOptions go;
  go.material.young = 1e5;
  go.material.thickness = 1e-3;
  go.material.density = 200.0;
  SimplicialComplex cloth = make_rectangle_shell(0.4, 0.4, n, n, go);
  transform_vertices(cloth, [](const Vec3& p) { return Vec3(p.x() - 0.2, p.y() - 0.2, 0.03); });
  ElasticScene s = scene_from_mesh(cloth);
  const int nc = static_cast<int>(s.positions.size());
  // Obstacle: fixed square (2 triangles), then the lower cloth (a coarser copy).
  for (const Vec3& p :
       {Vec3(-0.08, -0.08, 0), Vec3(0.08, -0.08, 0), Vec3(0.08, 0.08, 0), Vec3(-0.08, 0.08, 0)})
    s.positions.push_back(p);
  s.triangles.push_back({nc, nc + 1, nc + 2});
  s.triangles.push_back({nc, nc + 2, nc + 3});
  s.triangle_materials.insert(s.triangle_materials.end(), 2, 0);
  const int m = 8, nl0 = nc + 4;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= m; ++i)
      s.positions.emplace_back(-0.3 + 0.6 * i / m, -0.3 + 0.6 * j / m, -0.02);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      const int a = nl0 + j * (m + 1) + i, b = a + 1, d = a + m + 1, e = d + 1;
      s.triangles.push_back({a, b, e});
      s.triangles.push_back({a, e, d});
      s.triangle_materials.insert(s.triangle_materials.end(), 2, 0);
    }
  ShellModel model = build_model<ShellParts>(s);
  IntegratorOptions opt;
  opt.dt = 1.0 / 100;
  opt.mass_damping = 0.5;
  opt.newton_tolerance = 1e-6;
  opt.max_newton_iterations = 300; // the step after an impact starts stretched (up to 63 iterations seen)
  ImplicitEuler<ShellModel> sim(model, opt);
  std::vector<int> pinned{nc, nc + 1, nc + 2, nc + 3, nl0, nl0 + m, nl0 + m * (m + 1), nl0 + m * (m + 2)};
  for (int p : pinned)
    sim.pin_vertex(p);
  const int nv = model.layout().vertices;
  const Primitives P = make_primitives(nv, s.triangles, {}, {});
  ContactOptions co;
  co.thickness = 2e-3;
  co.friction = 0.3;
  sim.set_contact(make_contact(P, model.mass(), co));
  const Eigen::VectorXd q_start = sim.dofs();
  double contact_s = 0, total_s = 0;
  int zones = 0, max_broad = 0;
  double cloth_gap = 1e9;
  for (int step = 0; step < 40; ++step) {
    const double t0 = seconds_now();
    const StepReport rep = sim.step();
    total_s += seconds_now() - t0;
    contact_s += rep.contact_seconds;
    zones += rep.contact.impact_zones;
    max_broad = std::max(max_broad, rep.contact.broad_phase_pairs);
    const auto x = positions_of(sim.dofs(), nv);
    CHECK(count_intersections(P, x).count() == 0); // after EVERY step
    for (int p : pinned)                           // fixed vertices never move (bitwise)
      CHECK(sim.position(p) == q_start.segment<3>(3 * p));
    for (int i = 0; i < nc; ++i) // closest approach of the upper cloth's vertices to the lower cloth
      for (std::size_t t = static_cast<std::size_t>(2 * n * n + 2); t < s.triangles.size(); ++t) {
        const auto& tri = s.triangles[t];
        const auto X = [&](int q) { return x[static_cast<std::size_t>(q)]; };
        cloth_gap =
            std::min(cloth_gap, std::sqrt(point_triangle_distance(X(i), X(tri[0]), X(tri[1]), X(tri[2])).d2));
      }
  }
  MESSAGE("closest approach upper cloth vertex - lower cloth: ", cloth_gap);
  CHECK(cloth_gap < 0.01); // the two cloths did come into contact (the thickness is 2 mm)
  double zmin_over = 1e9;  // cloth vertices that started within 0.04 of the centre: on the obstacle
  for (int i = 0; i < nc; ++i) {
    const Vec3 p0 = q_start.segment<3>(3 * i);
    if (std::abs(p0.x()) <= 0.04 && std::abs(p0.y()) <= 0.04)
      zmin_over = std::min(zmin_over, sim.position(i).z());
  }
  MESSAGE("cloth on obstacle + cloth: ", nv, " vertices, contact ", 1e3 * contact_s / 40, " ms/step of ",
          1e3 * total_s / 40, " ms/step, impact zones (sum) ", zones, ", max broad-phase pairs ", max_broad,
          ", lowest cloth point over the obstacle ", zmin_over);
  CHECK(zmin_over > 0.0); // resting on the obstacle, not through it
  CHECK(zmin_over < 0.01);
}

TEST_CASE("a tet block dropped on a fixed tet slab (make_contact from the complex) stays intersection free") {
  GenerateOptions go;
  go.material.young = 1e5;
  go.material.density = 500.0;
  SimplicialComplex c =
      make_box_solid(Vec3(-0.05, -0.05, 0.02), Vec3(0.05, 0.05, 0.12), {2, 2, 2}, BoxSplit::six, go);
  const int nb = c.vertex_count();
  const SimplicialComplex slab =
      make_box_solid(Vec3(-0.2, -0.2, -0.04), Vec3(0.2, 0.2, 0.0), {2, 2, 1}, BoxSplit::six, go);
  for (const Vec3& p : slab.positions())
    (void)c.add_vertex(p);
  for (int t = 0; t < slab.count<3>(); ++t) {
    auto s = slab.simplex<3>(t);
    for (int& v : s)
      v += nb;
    c.tag<3>(c.add<3>(s), 0);
  }
  using SolidModel = model_type<SolidParts>;
  SolidModel model = build_model<SolidParts>(scene_from_mesh(c));
  IntegratorOptions opt;
  opt.dt = 1.0 / 100;
  opt.max_newton_iterations = 300;
  ImplicitEuler<SolidModel> sim(model, opt);
  for (int v = nb; v < c.vertex_count(); ++v)
    sim.pin_vertex(v);
  ContactOptions co;
  co.thickness = 2e-3;
  co.friction = 0.5;
  const auto stage = make_contact(c, model.mass(), co);
  sim.set_contact(stage);
  const Eigen::VectorXd q_start = sim.dofs();
  for (int step = 0; step < 40; ++step) {
    (void)sim.step();
    const auto x = positions_of(sim.dofs(), c.vertex_count());
    CHECK(count_intersections(stage->primitives(), x).count() == 0);
  }
  double zmin = 1e9;
  for (int v = 0; v < nb; ++v)
    zmin = std::min(zmin, sim.position(v).z());
  for (int v = nb; v < c.vertex_count(); ++v)
    CHECK(sim.position(v) == q_start.segment<3>(3 * v));
  MESSAGE("tet block on slab: lowest block vertex ", zmin);
  CHECK(zmin > 0.0);   // above the slab's top face z = 0
  CHECK(zmin < 0.005); // and resting on it (started at 0.02: free fall of 0.4 s would reach z < -0.7)
}

namespace {
struct BlockIncline {
  double slip = 0;         // downslope displacement of the block's mean from the start of the tilt
  double late_slip = 0;    // ... over the last half of the steps after the tilt
  double final_speed = 0;  // |mean downslope velocity| at the end
  double acceleration = 0; // least-squares slope of the mean downslope velocity over the last half
  int intersections = 0;   // summed over every step
};
/// A tet block (2 x 2 x 1 cells, 0.1 x 0.1 x 0.02 m) on a fixed flat tet whose top face z = 0 holds the
/// whole sliding path (no seam between obstacle triangles to cross), through ImplicitEuler and the
/// contact stage. The incline is gravity rotated by theta about y (downslope: +x): the block settles
/// under g for 30 steps, the tilt ramps to theta over 30 steps (a plane tilted quasi-statically), then
/// `steps` steps at theta.
BlockIncline block_on_incline(double tan_theta, double mu, int steps) {
  const double th = 1e-3, g = 9.81, h = 0.01, theta = std::atan(tan_theta);
  GenerateOptions go;
  go.material.density = 500.0;
  SimplicialComplex c = make_box_solid(Vec3(-0.05, -0.05, 0.999 * th), Vec3(0.05, 0.05, 0.999 * th + 0.02),
                                       {2, 2, 1}, BoxSplit::six, go);
  const int nb = c.vertex_count();
  std::array<int, 4> tv{};
  int k = 0;
  for (const Vec3& p : {Vec3(3.0, 0, 0), Vec3(-0.5, -1.0, 0), Vec3(-0.5, 1.0, 0), Vec3(0.5, 0, -0.3)})
    tv[static_cast<std::size_t>(k++)] = c.add_vertex(p);
  c.tag<3>(c.add<3>(tv), 0);
  using SolidModel = model_type<SolidParts>;
  SolidModel model = build_model<SolidParts>(scene_from_mesh(c));
  IntegratorOptions opt;
  opt.dt = h;
  opt.max_newton_iterations = 300;
  opt.gravity = Vec3(0, 0, -g);
  ImplicitEuler<SolidModel> sim(model, opt);
  const int nv = c.vertex_count();
  for (int v = nb; v < nv; ++v)
    sim.pin_vertex(v);
  ContactOptions co;
  co.thickness = th;
  co.friction = mu;
  const auto stage = make_contact(c, model.mass(), co);
  sim.set_contact(stage);
  auto mean_x = [&](const Eigen::VectorXd& q) {
    double m = 0;
    for (int v = 0; v < nb; ++v)
      m += q[3 * v];
    return m / nb;
  };
  BlockIncline r;
  auto step = [&] {
    (void)sim.step();
    r.intersections += count_intersections(stage->primitives(), positions_of(sim.dofs(), nv)).count();
  };
  for (int i = 0; i < 30; ++i)
    step();
  const double x0 = mean_x(sim.dofs());
  for (int i = 1; i <= 30; ++i) {
    const double a = theta * i / 30;
    sim.options().gravity = Vec3(g * std::sin(a), 0, -g * std::cos(a));
    step();
  }
  double xh = 0, st = 0, sv = 0, stt = 0, stv = 0;
  int n = 0;
  for (int i = 0; i < steps; ++i) {
    if (i == steps / 2) xh = mean_x(sim.dofs());
    step();
    if (i >= steps / 2) {
      const double t = (i + 1) * h, v = mean_x(sim.velocity());
      st += t;
      sv += v;
      stt += t * t;
      stv += t * v;
      ++n;
    }
  }
  r.slip = mean_x(sim.dofs()) - x0;
  r.late_slip = mean_x(sim.dofs()) - xh;
  r.final_speed = std::abs(mean_x(sim.velocity()));
  r.acceleration = (n * stv - st * sv) / (n * stt - st * st);
  return r;
}
} // namespace

TEST_CASE("a tet block on an inclined plane sticks below tan(theta) = mu, slides above at g (sin - mu cos)") {
  const double mu = 0.5, g = 9.81;
  const int steps = 100;
  { // 2 % below the threshold: the block comes to rest and stays
    const BlockIncline r = block_on_incline(0.98 * mu, mu, steps);
    MESSAGE("block, tan = 0.98 mu: slip ", r.slip, ", last 0.5 s ", r.late_slip, ", speed ", r.final_speed);
    CHECK(r.intersections == 0);
    // At rest over the last 0.5 s: a block sliding at the 1.02 mu acceleration (0.087 m/s^2) moves at
    // least 1e-2 m in that time even from rest; 1e-6 m allows the block's elastic settling.
    CHECK(std::abs(r.late_slip) < 1e-6);
    CHECK(r.final_speed < 1e-5);
    // Friction acts on the bottom vertices while the top layer's tangential load reaches them through
    // the elastic block, so near the threshold the block slips briefly at the end of the tilt ramp and
    // stops (measured 1.5 mm since the ramp began); 5 mm is a tenth of the 56 mm a block sliding at
    // 1.02 mu moves over the same time.
    CHECK(std::abs(r.slip) < 5e-3);
  }
  for (const double f : {1.02, 1.5}) { // above the threshold: slides at g (sin - mu cos)
    const BlockIncline r = block_on_incline(f * mu, mu, steps);
    const double theta = std::atan(f * mu), expected = g * (std::sin(theta) - mu * std::cos(theta));
    MESSAGE("block, tan = ", f, " mu: acceleration ", r.acceleration, " expected ", expected, " rel err ",
            std::abs(r.acceleration - expected) / expected, ", slip ", r.slip);
    CHECK(r.intersections == 0);
    CHECK(r.slip > 1e-2);
    // 2 % (the tolerance): while sliding, every contact pair is kinetic, and the normal
    // impulses (inelastic part plus repulsion) average to the block's normal weight per step, so the
    // friction impulse is mu m g cos(theta) h per step; measured 3e-7 relative.
    CHECK(std::abs(r.acceleration - expected) <= 0.02 * expected);
  }
}

TEST_CASE("two rods falling onto each other stay intersection free with their radii") {
  // Rod A along x at z = 0.03 falls onto rod B along y at z = 0, B pinned at both ends.
  RodMaterial mat;
  mat.young = 1e7;
  mat.density = 500.0;
  mat.cross_section = {0.004, 0.004};
  ElasticScene s;
  const int k = 20;
  ElasticScene::Rod a, b;
  for (int i = 0; i <= k; ++i) {
    a.vertices.push_back(static_cast<int>(s.positions.size()));
    s.positions.emplace_back(-0.2 + 0.4 * i / k, 0.013, 0.03);
  }
  for (int i = 0; i <= k; ++i) {
    b.vertices.push_back(static_cast<int>(s.positions.size()));
    s.positions.emplace_back(0.007, -0.2 + 0.4 * i / k, 0.0);
  }
  s.rods = {a, b};
  s.rod_materials = {mat};
  RodModel model = build_model<RodParts>(s);
  IntegratorOptions opt;
  opt.dt = 1.0 / 100;
  opt.mass_damping = 0.2;
  opt.max_newton_iterations = 300;
  ImplicitEuler<RodModel> sim(model, opt);
  const int nv = model.layout().vertices;
  sim.pin_vertex(k + 1);
  sim.pin_vertex(2 * k + 1);
  std::vector<std::array<int, 2>> edges;
  for (int i = 0; i < k; ++i) {
    edges.push_back({i, i + 1});
    edges.push_back({k + 1 + i, k + 2 + i});
  }
  const std::vector<double> radii(edges.size(), 0.004);
  const Primitives P = make_primitives(nv, {}, edges, radii);
  ContactOptions co;
  co.thickness = 1e-3;
  sim.set_contact(make_contact(P, model.mass(), co));
  const Eigen::VectorXd q_start = sim.dofs();
  double gap_min = 1e9;
  for (int step = 0; step < 40; ++step) {
    (void)sim.step();
    const auto x = positions_of(sim.dofs(), nv);
    CHECK(count_intersections(P, x).count() == 0);
    CHECK(sim.position(k + 1) == q_start.segment<3>(3 * (k + 1)));
    CHECK(sim.position(2 * k + 1) == q_start.segment<3>(3 * (2 * k + 1)));
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j)
        gap_min = std::min(gap_min, std::sqrt(edge_edge_distance(x[static_cast<std::size_t>(i)],
                                                                 x[static_cast<std::size_t>(i + 1)],
                                                                 x[static_cast<std::size_t>(k + 1 + j)],
                                                                 x[static_cast<std::size_t>(k + 2 + j)])
                                                  .d2));
  }
  MESSAGE("rods: smallest centre-line distance ", gap_min, " (radii sum 0.008)");
  CHECK(gap_min >= 0.008);
  CHECK(gap_min < 0.012); // they did meet (rod A rests on rod B)
}

TEST_CASE("ten rods falling into a box pile up intersection free") {
  // bench::rod_pile_scene (bench/contact_scenes.hpp, also timed by bench_contact): ten rods dropped at
  // staggered heights and angles into a box of fixed triangles whose corners are a pinned dummy rod
  using Pile = bench::RodPile;
  const bench::ContactScene cs = bench::rod_pile_scene();
  const double r = Pile::radius;
  const int nr = cs.first_pinned_vertex;
  RodModel model = build_model<RodParts>(cs.scene);
  ImplicitEuler<RodModel> sim(model, bench::contact_scene_integrator());
  const int nv = model.layout().vertices;
  for (int v : cs.pinned)
    sim.pin_vertex(v);
  const Primitives P = make_primitives(nv, cs.triangles, cs.edges, cs.radii());
  sim.set_contact(make_contact(P, model.mass(), bench::contact_scene_contact()));
  const Eigen::VectorXd q_start = sim.dofs();
  SceneTotals t;
  for (int step = 0; step < cs.steps; ++step) {
    (void)timed_step(sim, t);
    CHECK(count_intersections(P, positions_of(sim.dofs(), nv)).count() == 0);
  }
  double zmin = 1e9, zmax = -1e9, xy = 0;
  for (int v = 0; v < nr; ++v) {
    zmin = std::min(zmin, sim.position(v).z());
    zmax = std::max(zmax, sim.position(v).z());
    xy = std::max(xy, sim.position(v).head<2>().cwiseAbs().maxCoeff());
  }
  for (int v = nr; v < nv; ++v)
    CHECK(sim.position(v) == q_start.segment<3>(3 * v));
  MESSAGE("rod pile: centre lines z in [", zmin, ", ", zmax, "], max |x|,|y| ", xy, ", impact zones ",
          t.contact.impact_zones, ", contact stage ", t.contact_percent(), " % of ",
          1e3 * t.step_seconds / cs.steps, " ms per step");
  CHECK(zmin >= r);            // every centre line at least a radius above the floor (measured r + 0.5 mm)
  CHECK(xy <= Pile::half - r); // and inside the walls
  CHECK(zmax < 0.03 + 0.02 * (Pile::rods - 1)); // the top rod (started at 0.21 m) fell
  // Not all flat on the floor: the highest centre-line point is 0.143 m after 1 s, a rod leaning
  // against a wall on the pile (impact zones that contain box vertices move with the box, i.e. stop:
  // docs/contact.md)
  CHECK(zmax > 3 * r);
}

TEST_CASE("a shell falling on a grid of crossing rods comes to rest on the top layer intersection free") {
  // bench::shell_on_rods_scene (bench/contact_scenes.hpp, also timed by bench_contact): a shell square
  // dropped 2 cm onto 3 x 3 rods in two crossing layers, every rod pinned at both ends only; one mixed
  // model (rods + shells: RodShellParts), the rods' edges as capsules, the shell's triangles
  const bench::ContactScene cs = bench::shell_on_rods_scene();
  constexpr double r = bench::ShellOnRods::radius, ztop = bench::ShellOnRods::ztop;
  const int ns = cs.first_rod_vertex;
  using RodShellModel = model_type<RodShellParts>;
  RodShellModel model = build_model<RodShellParts>(cs.scene);
  ImplicitEuler<RodShellModel> sim(model, bench::contact_scene_integrator());
  const int nv = model.layout().vertices;
  for (int v : cs.pinned)
    sim.pin_vertex(v);
  const Primitives P = make_primitives(nv, cs.triangles, cs.edges, cs.radii());
  sim.set_contact(make_contact(P, model.mass(), bench::contact_scene_contact()));
  const Eigen::VectorXd q_start = sim.dofs();
  SceneTotals t;
  for (int step = 0; step < cs.steps; ++step) {
    (void)timed_step(sim, t);
    CHECK(count_intersections(P, positions_of(sim.dofs(), nv)).count() == 0);
  }
  for (int v : cs.pinned)
    CHECK(sim.position(v) == q_start.segment<3>(3 * v));
  double zmin = 1e9, zmax = -1e9, rod_top = -1e9;
  for (int v = 0; v < ns; ++v) {
    zmin = std::min(zmin, sim.position(v).z());
    zmax = std::max(zmax, sim.position(v).z());
  }
  for (int v = ns; v < nv; ++v)
    rod_top = std::max(rod_top, sim.position(v).z());
  MESSAGE("shell on rods: shell z in [", zmin, ", ", zmax, "], highest rod centre ", rod_top,
          ", proximity pairs ", t.contact.proximity_pairs, ", CCD hits ", t.ccd_hits(), ", impact zones ",
          t.contact.impact_zones, ", contact stage ", t.contact_percent(), " % of ",
          1e3 * t.step_seconds / cs.steps, " ms per step");
  // Resting on the top layer, never below its centre line minus a radius (the shell droops between the
  // top rods, 6 cm apart: lowest vertex measured 0.0104, 3.6 mm below the rods' top at ztop + r).
  CHECK(zmin >= ztop - r);
  CHECK(zmax < ztop + r + 0.01);        // it fell (started at ztop + r + 0.02; measured highest 0.0187)
  CHECK(t.contact.proximity_pairs > 0); // and it is held by contact
}

TEST_CASE(
    "a twisted rod clamped at both ends writhes into a plectoneme with self-contact, intersection free") {
  // A rod (0.4 m, 40 segments of 1 cm, radius 2 mm, E 1e8), clamped at both ends (the two end vertices
  // and the end edge's material angle at each end), no gravity. Over the first second the far end moves
  // 75 % of the length towards the near one (the rod buckles into a slack loop); from 0.6 s to 1.6 s the
  // far end's material angle turns 4 turns (both scripted); then 0.4 s at rest. The twist converts into
  // writhe: the loop's legs wind around each other, and only self-contact (rod-rod capsule pairs of one
  // component) keeps them apart. (Twisting the straight rod past the Greenhill threshold first, then
  // shortening it, snapped it into a kink that Newton could not follow, even with step halving.)
  const double L = 0.4, r = 0.002, shorten = 0.75 * L, turns = 4.0;
  const int n = 40;
  RodMaterial mat;
  mat.young = 1e8;
  mat.poisson = 0.3;
  mat.density = 1000.0;
  mat.cross_section = {r, r};
  ElasticScene s;
  ElasticScene::Rod rod;
  std::vector<std::array<int, 2>> edges;
  for (int i = 0; i <= n; ++i) {
    rod.vertices.push_back(i);
    if (i > 0) edges.push_back({i - 1, i});
    const double x = L * i / n; // a 0.5 mm bump out of the line, so that buckling has a direction
    s.positions.emplace_back(x, 5e-4 * std::sin(std::numbers::pi * x / L),
                             2e-4 * std::sin(2 * std::numbers::pi * x / L));
  }
  s.rods = {rod};
  s.rod_materials = {mat};
  RodModel model = build_model<RodParts>(s);
  IntegratorOptions opt;
  opt.dt = 1.0 / 100;
  opt.gravity = Vec3::Zero();
  opt.mass_damping = 0.5;
  opt.max_newton_iterations = 300;
  opt.exact_hessian_retry = 1;
  // the legs winding round each other is a sequence of small snaps: halve the steps Newton cannot
  // finish (without halving the step at t = 0.93 s fails its line search; with 6 halvings, a
  // round-off change of the DER Hessian's summation order made the step at t = 1.315 s fail)
  opt.adaptive_step_halving = true;
  opt.max_halvings = 10;
  ImplicitEuler<RodModel> sim(model, opt);
  const int nv = model.layout().vertices;
  auto ramp = [](double t, double t0, double t1) { return std::clamp((t - t0) / (t1 - t0), 0.0, 1.0); };
  sim.pin_vertex(0);
  sim.pin_vertex(1);
  sim.pin_angle(0);
  for (int v : {n - 1, n}) {
    const Vec3 p = sim.position(v);
    sim.script_vertex(v,
                      [p, ramp, shorten](double t) { return Vec3(p - Vec3(shorten * ramp(t, 0, 1), 0, 0)); });
  }
  const double theta0 = sim.dofs()[model.layout().angle(n - 1)];
  sim.script_angle(n - 1, [theta0, ramp, turns](double t) {
    return theta0 + 2 * std::numbers::pi * turns * ramp(t, 0.6, 1.6);
  });
  const std::vector<double> radii(edges.size(), r);
  const Primitives P = make_primitives(nv, {}, edges, radii);
  ContactOptions co;
  co.thickness = 1e-3;
  co.friction = 0.2;
  co.self_contact = true;
  sim.set_contact(make_contact(P, model.mass(), co));
  const Eigen::VectorXd q_start = sim.dofs();
  const int steps = 200;
  double gap_min = 1e9, turn_max = 0;
  SceneTotals t;
  for (int step = 0; step < steps; ++step) {
    (void)timed_step(sim, t);
    const auto x = positions_of(sim.dofs(), nv);
    CHECK(count_intersections(P, x).count() == 0);
    auto at = [&](int i) { return x[static_cast<std::size_t>(i)]; };
    // centre-line distance of segments at least 3 apart along the rod (closer ones are joined by a
    // 1 cm segment and cannot meet without a kink)
    for (int i = 0; i < n; ++i)
      for (int j = i + 3; j < n; ++j)
        gap_min = std::min(gap_min, std::sqrt(edge_edge_distance(at(i), at(i + 1), at(j), at(j + 1)).d2));
    for (int i = 1; i < n; ++i) {
      const Vec3 e1 = at(i) - at(i - 1), e2 = at(i + 1) - at(i);
      turn_max = std::max(turn_max, std::acos(std::clamp(e1.dot(e2) / (e1.norm() * e2.norm()), -1.0, 1.0)));
    }
  }
  for (int v : {0, 1})
    CHECK(sim.position(v) == q_start.segment<3>(3 * v));
  CHECK(sim.dofs()[model.layout().angle(0)] == q_start[model.layout().angle(0)]);
  MESSAGE("plectoneme: smallest centre-line distance of segments >= 3 apart ", gap_min, " (2 r = ", 2 * r,
          "), largest turning angle between edges ", turn_max, " rad, proximity pairs ",
          t.contact.proximity_pairs, ", CCD hits ", t.ccd_hits(), ", impact zones ", t.contact.impact_zones,
          ", contact stage ", t.contact_percent(), " % of ", 1e3 * t.step_seconds / steps, " ms per step");
  CHECK(gap_min >= 2 * r);              // capsules never overlapped (measured 1.04 x 2 r)
  CHECK(gap_min < 1.2 * 2 * r);         // the rod touched itself: within thickness-scale of contact
  CHECK(t.ccd_hits() > 0);              // the CCD impulses acted on self-contact pairs
  CHECK(t.contact.proximity_pairs > 0); // and repulsion held the touching legs
}

#endif
