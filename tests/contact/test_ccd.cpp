// Continuous collision detection (tight inclusion): hard hand-made cases, and >= 10^4 generated
// adversarial queries with exactly known answers (no false negative, toi <= t*, tightness bound), with
// the false-positive rate of near misses reported.
#include <anydim/contact/ccd.hpp>
#include <anydim/contact/distance.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <random>
#include <string>

using namespace anydim;
using namespace anydim::contact;

namespace {

struct Query {
  std::array<Vec3, 4> x0, x1; // VF: p, a, b, c; EE: p0, p1, q0, q1
};

CcdResult run(const Query& q, bool ee, const CcdOptions& o = {}) {
  return ee ? edge_edge_ccd(q.x0[0], q.x0[1], q.x0[2], q.x0[3], q.x1[0], q.x1[1], q.x1[2], q.x1[3], o)
            : vertex_face_ccd(q.x0[0], q.x0[1], q.x0[2], q.x0[3], q.x1[0], q.x1[1], q.x1[2], q.x1[3], o);
}

/// Euclidean distance between the primitives at time t of the linear motion.
double distance_at(const Query& q, bool ee, double t) {
  std::array<Vec3, 4> x;
  for (std::size_t i = 0; i < 4; ++i)
    x[i] = q.x0[i] + t * (q.x1[i] - q.x0[i]);
  return std::sqrt(ee ? edge_edge_distance(x[0], x[1], x[2], x[3]).d2
                      : point_triangle_distance(x[0], x[1], x[2], x[3]).d2);
}

/// The header's tightness guarantee sqrt(3) (d + delta_eff + 3 eps + J_t tau), plus 4 eps for
/// evaluating distance_at itself in floating point.
double tightness_bound(const CcdResult& r, const CcdOptions& o) {
  const double delta = std::max(o.tolerance, 4 * r.error_bound);
  return std::sqrt(3.0) *
             (o.thickness + delta + 3 * r.error_bound + r.time_derivative_bound * o.time_tolerance) +
         4 * r.error_bound;
}

/// J_t recomputed from the query (at most twice the largest displacement component, header comment):
/// the bound the result reports must not exceed it.
double max_time_derivative(const Query& q) {
  double m = 0;
  for (std::size_t i = 0; i < 4; ++i)
    m = std::max(m, (q.x1[i] - q.x0[i]).cwiseAbs().maxCoeff());
  return 6 * m; // EE: two displacements (2 m); VF: three differences of displacements, each <= 2 m
}

/// Hit, toi <= t_star, and (when not capped) the tightness bound at toi.
void check_hit(const Query& q, bool ee, double t_star, const CcdOptions& o = {}) {
  const auto r = run(q, ee, o);
  CHECK(r.hit);
  CHECK(r.toi <= t_star);
  CHECK(r.toi >= 0);
  if (!r.capped) CHECK(distance_at(q, ee, r.toi) <= tightness_bound(r, o));
}

Query vf(Vec3 p0, Vec3 p1, Vec3 a0, Vec3 b0, Vec3 c0, Vec3 a1, Vec3 b1, Vec3 c1) {
  return {{p0, a0, b0, c0}, {p1, a1, b1, c1}};
}
Query vf_static(Vec3 p0, Vec3 p1) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  return vf(p0, p1, a, b, c, a, b, c);
}
Query ee_q(Vec3 p0, Vec3 p1, Vec3 q0, Vec3 q1, Vec3 P0, Vec3 P1, Vec3 Q0, Vec3 Q1) {
  return {{p0, p1, q0, q1}, {P0, P1, Q0, Q1}};
}

} // namespace

TEST_CASE("vertex_face_ccd: hand-made hard cases") {
  SUBCASE("point falls through a static triangle at t* = 0.5") {
    const auto q = vf_static(Vec3(0.25, 0.25, 1), Vec3(0.25, 0.25, -1));
    check_hit(q, false, 0.5);
    // Speed 2: the tightness bound sqrt(3)(delta + 3 eps + J_t tau) with J_t = 2, tau = 1e-6 is
    // ~5.2e-6 in space, <= 3e-6 in time.
    CHECK(run(q, false).toi >= 0.5 - 3e-6);
  }
  SUBCASE("root at t = 0 (the point starts on the triangle and leaves)") {
    const auto r = run(vf_static(Vec3(0.25, 0.25, 0), Vec3(0.25, 0.25, 1)), false);
    CHECK(r.hit);
    CHECK(r.toi == 0.0);
  }
  SUBCASE("root at t = 1 (the point arrives on the triangle at the end of the step)") {
    check_hit(vf_static(Vec3(0.25, 0.25, 1), Vec3(0.25, 0.25, 0)), false, 1.0);
  }
  SUBCASE("vertex exactly on the face plane, sliding in the plane into the triangle at t* = 0.5") {
    check_hit(vf_static(Vec3(-1, 0.25, 0), Vec3(1, 0.25, 0)), false, 0.5);
  }
  SUBCASE("vertex exactly on the face plane, sliding outside the triangle (distance >= 1): no hit") {
    CHECK_FALSE(run(vf_static(Vec3(-1, 2, 0), Vec3(2, 2, 0)), false).hit);
  }
  SUBCASE("point passing just beside an edge (gap 1e-3 >> tolerance): no hit") {
    // Crosses the plane at (0.5, -1e-3, 0); the distance to the triangle is >= 1e-3 > sqrt(3) delta.
    CHECK_FALSE(run(vf_static(Vec3(0.5, -1e-3, 1), Vec3(0.5, -1e-3, -1)), false).hit);
  }
  SUBCASE("motion of 1e-12") {
    // 1e-13 above the plane, moving down by 1e-12: crosses at t* = 0.1.
    check_hit(vf_static(Vec3(0.25, 0.25, 1e-13), Vec3(0.25, 0.25, -9e-13)), false, 0.1);
    // 1e-6 above, moving 1e-12: never closer than 1e-6 - 1e-12, far above the 1e-9 tolerance used.
    CcdOptions o;
    o.tolerance = 1e-9;
    CHECK_FALSE(run(vf_static(Vec3(0.25, 0.25, 1e-6), Vec3(0.25, 0.25, 1e-6 - 1e-12)), false, o).hit);
  }
  SUBCASE("motions of 10x the object size") {
    check_hit(vf_static(Vec3(0.25, 0.25, 10), Vec3(0.25, 0.25, -10)), false, 0.5);
    // The triangle sweeps 20 units through a static point.
    const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), up(0, 0, 10);
    check_hit(vf(Vec3(0.2, 0.3, 0), Vec3(0.2, 0.3, 0), a - up, b - up, c - up, a + up, b + up, c + up), false,
              0.5);
    // A point sweeping 20 units past the triangle, 0.5 beside it: no hit.
    CHECK_FALSE(run(vf_static(Vec3(-0.5, 0.5, 10), Vec3(-0.5, 0.5, -10)), false).hit);
  }
  SUBCASE("degenerate (zero-area) triangle crossed by the point") {
    const Vec3 a(0, 0, 0), b(1, 0, 0), c(2, 0, 0); // collinear: the segment [0, 2] on the x axis
    check_hit(vf(Vec3(0.5, 0, 1), Vec3(0.5, 0, -1), a, b, c, a, b, c), false, 0.5);
  }
  SUBCASE("thickness: a hit as soon as the distance reaches d") {
    CcdOptions o;
    o.thickness = 0.6;
    // The point descends from z = 1 to z = 0.5 over the interior: distance 0.6 at t* = 0.8.
    check_hit(vf_static(Vec3(0.25, 0.25, 1), Vec3(0.25, 0.25, 0.5)), false, 0.8, o);
    // With d = 0.4 it never comes closer than 0.5: the L-inf filter excludes it too (the triangle is
    // axis-aligned, so |F|_inf >= 0.5 over the whole domain).
    o.thickness = 0.4;
    CHECK_FALSE(run(vf_static(Vec3(0.25, 0.25, 1), Vec3(0.25, 0.25, 0.5)), false, o).hit);
  }
  SUBCASE("the iteration cap stays conservative") {
    CcdOptions o;
    o.max_iterations = 3;
    const auto r = run(vf_static(Vec3(0.25, 0.25, 1), Vec3(0.25, 0.25, -1)), false, o);
    CHECK(r.capped);
    CHECK(r.hit);
    CHECK(r.toi <= 0.5);
    CHECK(r.iterations == 3);
  }
  SUBCASE("bad input raises input_error") {
    CcdOptions o;
    o.thickness = -1;
    CHECK_THROWS_AS(run(vf_static(Vec3(0, 0, 1), Vec3(0, 0, -1)), false, o), input_error);
    CHECK_THROWS_AS(run(vf_static(Vec3(NAN, 0, 1), Vec3(0, 0, -1)), false), input_error);
    CHECK_THROWS_AS(run(vf_static(Vec3(0, 0, 1), Vec3(INFINITY, 0, -1)), false), input_error);
    o = {};
    o.tolerance = 0;
    CHECK_THROWS_AS(run(vf_static(Vec3(0, 0, 1), Vec3(0, 0, -1)), false, o), input_error);
    o = {};
    o.time_tolerance = -1;
    CHECK_THROWS_AS(run(vf_static(Vec3(0, 0, 1), Vec3(0, 0, -1)), false, o), input_error);
  }
}

TEST_CASE("edge_edge_ccd: hand-made hard cases") {
  const Vec3 p0(0, 0, 0), p1(1, 0, 0);
  SUBCASE("crossing at t* = 0.5") {
    check_hit(ee_q(p0, p1, Vec3(0.5, -1, 1), Vec3(0.5, 1, 1), p0, p1, Vec3(0.5, -1, -1), Vec3(0.5, 1, -1)),
              true, 0.5);
  }
  SUBCASE("roots at t = 0 and t = 1") {
    const auto r =
        run(ee_q(p0, p1, Vec3(0.5, -1, 0), Vec3(0.5, 1, 0), p0, p1, Vec3(0.5, -1, 1), Vec3(0.5, 1, 1)), true);
    CHECK(r.hit);
    CHECK(r.toi == 0.0);
    check_hit(ee_q(p0, p1, Vec3(0.5, -1, 1), Vec3(0.5, 1, 1), p0, p1, Vec3(0.5, -1, 0), Vec3(0.5, 1, 0)),
              true, 1.0);
  }
  SUBCASE("exactly parallel coplanar edges moving onto each other (collinear overlap at t* = 0.5)") {
    check_hit(ee_q(p0, p1, Vec3(0.5, 1, 0), Vec3(1.5, 1, 0), p0, p1, Vec3(0.5, -1, 0), Vec3(1.5, -1, 0)),
              true, 0.5);
  }
  SUBCASE("exactly parallel edges passing 0.1 apart: no hit") {
    CHECK_FALSE(
        run(ee_q(p0, p1, Vec3(0, 1, 0.1), Vec3(1, 1, 0.1), p0, p1, Vec3(0, -1, 0.1), Vec3(1, -1, 0.1)), true)
            .hit);
  }
  SUBCASE("near-parallel edges (angle 1e-10) crossing at t* = 0.5") {
    check_hit(
        ee_q(p0, p1, Vec3(0, -1e-10, 1), Vec3(1, 1e-10, 1), p0, p1, Vec3(0, -1e-10, -1), Vec3(1, 1e-10, -1)),
        true, 0.5);
  }
  SUBCASE("zero-length edge (a point) crossing an edge") {
    check_hit(ee_q(p0, p1, Vec3(0.5, 0, 1), Vec3(0.5, 0, 1), p0, p1, Vec3(0.5, 0, -1), Vec3(0.5, 0, -1)),
              true, 0.5);
  }
  SUBCASE("motions of 1e-12 and of 10x the edge length") {
    check_hit(ee_q(p0, p1, Vec3(0.5, -1, 1e-13), Vec3(0.5, 1, 1e-13), p0, p1, Vec3(0.5, -1, -9e-13),
                   Vec3(0.5, 1, -9e-13)),
              true, 0.1);
    check_hit(
        ee_q(p0, p1, Vec3(0.5, -1, 10), Vec3(0.5, 1, 10), p0, p1, Vec3(0.5, -1, -10), Vec3(0.5, 1, -10)),
        true, 0.5);
    // Passes 20 units along, but beyond the end of [p0, p1] by 0.5: no hit.
    CHECK_FALSE(
        run(ee_q(p0, p1, Vec3(1.5, -1, 10), Vec3(1.5, 1, 10), p0, p1, Vec3(1.5, -1, -10), Vec3(1.5, 1, -10)),
            true)
            .hit);
  }
}

namespace {

/// Dyadic random numbers: every coordinate below is m / 64 with small m, so all the constructions
/// (x* - t* v, x* + (1 - t*) v, barycentric combinations with weights i / 16) are exact in double.
struct Dyadic {
  std::mt19937_64 g{20210607};
  double coord(int range = 256) { return double(std::uniform_int_distribution<int>(-range, range)(g)) / 64; }
  Vec3 vec(int range = 256) { return {coord(range), coord(range), coord(range)}; }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); }
  /// A random permutation of the axes (exact), so that the axis-aligned constructions are not all z.
  Vec3 permute(const Vec3& x, int p) const {
    static constexpr int perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    return {x[perm[p][0]], x[perm[p][1]], x[perm[p][2]]};
  }
};

/// Vertex positions at t = 0 and t = 1 of a vertex that is at x_star at time t_star with velocity v.
void place(Query& q, std::size_t i, const Vec3& x_star, const Vec3& v, double t_star, double scale) {
  q.x0[i] = scale * (x_star - t_star * v);
  q.x1[i] = scale * (x_star + (1 - t_star) * v);
}

/// Velocity of a generated vertex: usually O(1), sometimes zero, tiny (1e-12 motions) or 16x larger.
Vec3 velocity(Dyadic& r) {
  switch (r.integer(0, 7)) {
  case 0:
    return Vec3::Zero();
  case 1:
    return 0x1p-30 * r.vec(); // |v| <= 2^-28: still exact after x* - t* v
  case 2:
    return 16 * r.vec();
  default:
    return r.vec();
  }
}

} // namespace

TEST_CASE("CCD on >= 10^4 generated adversarial queries: no false negative, toi <= t*, FP rate") {
  Dyadic r;
  // Tolerance 1e-6, time tolerance 1e-6, thickness 0, cap 10^6: the defaults.
  const CcdOptions o;
  long positives = 0, false_negatives = 0, late = 0, loose = 0, capped = 0;
  double capped_gap = 0; // largest t* - toi among capped answers (how early the conservative exit is)
  std::int64_t iterations = 0;
  // ---- positives: the point (edge) passes exactly through a known point of the triangle (edge) at a
  // known t* = k / 64 (k = 0 and 64 included: roots at both ends of the step).
  for (int n = 0; n < 8000; ++n) {
    const bool ee = n % 2 == 1;
    const double t_star = r.integer(0, 64) / 64.0;
    // Scales 2^-20 (the whole scene within a few tolerances), 1 and 2^4 (large coordinates), all exact.
    const double scale = std::array<double, 3>{0x1p-20, 1.0, 16.0}[static_cast<std::size_t>(r.integer(0, 2))];
    const int family =
        r.integer(0, 3); // 0: generic, 1: coplanar/parallel, 2: degenerate, 3: all in one plane
    Query q;
    std::array<Vec3, 4> xs, vs;
    for (auto& v : vs)
      v = velocity(r);
    if (!ee) {
      Vec3 a = r.vec(), b = r.vec(), c = r.vec();
      if (family == 2) c = a; // zero-area triangle
      int i = r.integer(0, 16), j = r.integer(0, 16 - i);
      const Vec3 x = (16 - i - j) / 16.0 * a + i / 16.0 * b + j / 16.0 * c; // exact
      xs = {x, a, b, c};
      if (family == 1 || family == 3) {
        for (auto& y : xs) // put everything in the plane z = z0 at t*, the point included
          y[2] = xs[1][2];
        if (family == 3)
          for (auto& v : vs)
            v[2] = 0; // and keep it there: coplanar motion
        xs[0] = (16 - i - j) / 16.0 * xs[1] + i / 16.0 * xs[2] + j / 16.0 * xs[3];
      }
    } else {
      const Vec3 p0 = r.vec(), p1 = r.vec();
      const double s = r.integer(0, 16) / 16.0, w = r.integer(0, 16) / 16.0;
      const Vec3 X = p0 + s * (p1 - p0); // exact
      Vec3 D = r.vec();
      if (family == 1) D = double(r.integer(1, 4)) / 4 * (p1 - p0); // exactly parallel: collinear at t*
      if (family == 2) D = Vec3::Zero();                            // zero-length second edge
      xs = {p0, p1, X - w * D, X + (1 - w) * D};
      if (family == 3)
        for (auto& v : vs)
          v = vs[0]; // rigid translation: in contact over the whole step
    }
    const int perm = r.integer(0, 5);
    for (std::size_t i = 0; i < 4; ++i)
      place(q, i, r.permute(xs[i], perm), r.permute(vs[i], perm), t_star, scale);
    const double t_first = family == 3 && ee ? 0.0 : t_star; // translation: contact from t = 0 on
    const auto res = run(q, ee, o);
    ++positives;
    iterations += res.iterations;
    if (!res.hit) ++false_negatives;
    if (res.hit && res.toi > t_first) ++late;
    if (res.capped) {
      ++capped;
      capped_gap = std::max(capped_gap, t_first - res.toi);
    }
    if (res.hit && !res.capped && distance_at(q, ee, res.toi) > tightness_bound(res, o)) ++loose;
    if (res.time_derivative_bound > max_time_derivative(q)) ++loose;
  }
  CHECK(false_negatives == 0);
  CHECK(late == 0);
  CHECK(loose == 0);
  // The collinear-at-t* family (1/8 of the positives) reached a 10^5 cap 591 times before the hull
  // separation and the time-tolerance exit; no query reaches the cap now (deterministic input).
  CHECK(capped == 0);
  MESSAGE("CCD positives: ", positives, " queries, ", capped, " capped (largest t* - toi when capped ",
          capped_gap, "), mean iterations ", double(iterations) / double(positives));

  // ---- near misses: rigid translation of the triangle (edge) plus a relative motion that keeps the
  // distance >= gap at all times (relative motion parallel to the plane at height gap; or crossing the
  // plane perpendicularly at distance gap outside an edge). Any hit is a false positive; for
  // gap >> sqrt(3) delta a hit would break the tightness guarantee, so it is asserted absent.
  // Half of them are rotated by a fixed generic rotation: axis-aligned gaps are seen exactly by the
  // per-axis filter (no false positive at all), rotated ones show the L-inf box's real slack. Rotating
  // moves points by rounding only (~1e-14 on these coordinates), far below the smallest gap 9.3e-10,
  // so the rotated queries are still true negatives.
  const Mat3 rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  long near_total = 0, near_loose = 0, near_capped = 0;
  for (const int gap_exp : {-8, -20, -30}) {
    const double gap = std::ldexp(1.0, gap_exp);
    long hits[2] = {0, 0}, count[2] = {0, 0}, capped_near[2] = {0, 0}, uncapped_hits = 0;
    for (int n = 0; n < 2000; ++n) {
      const bool ee = n % 2 == 1;
      const double t_star = r.integer(0, 64) / 64.0;
      const Vec3 V = velocity(r);
      Query q;
      std::array<Vec3, 4> xs, vs{V, V, V, V};
      if (!ee) {
        const double z0 = r.coord();
        const Vec3 a(r.coord(), r.coord(), z0);
        const double len = r.integer(8, 128) / 64.0, h = r.integer(8, 128) / 64.0;
        const Vec3 b = a + Vec3(len, 0, 0), c = a + Vec3(r.coord(), h, 0);
        if (n % 4 == 0) { // parallel to the plane at height gap, any in-plane relative motion
          xs = {Vec3(r.coord(), r.coord(), z0 + gap), a, b, c};
          vs[0] += Vec3(r.coord(), r.coord(), 0);
        } else { // crossing the plane at gap outside edge ab, perpendicular relative motion
          xs = {a + Vec3(r.integer(1, 15) / 16.0 * len, -gap, 0), a, b, c};
          vs[0] += Vec3(0, 0, r.coord() + (r.integer(0, 1) ? 8 : -8)); // nonzero crossing speed
        }
      } else {
        const double z0 = r.coord();
        const Vec3 p0(r.coord(), r.coord(), z0), p1(r.coord(), r.coord(), z0);
        Vec3 q0(r.coord(), r.coord(), z0 + gap), q1(r.coord(), r.coord(), z0 + gap);
        if (n % 4 == 1) q1 = q0 + (p1 - p0); // exactly parallel edges in parallel planes
        xs = {p0, p1, q0, q1};
        const Vec3 W(r.coord(), r.coord(), 0);
        vs[2] += W;
        vs[3] += W;
      }
      const int perm = r.integer(0, 5);
      const bool rotated = n % 8 >= 4;
      for (std::size_t i = 0; i < 4; ++i) {
        place(q, i, r.permute(xs[i], perm), r.permute(vs[i], perm), t_star, 1.0);
        if (rotated) {
          q.x0[i] = rot * q.x0[i];
          q.x1[i] = rot * q.x1[i];
        }
      }
      const auto res = run(q, ee, o);
      if (res.hit && !res.capped && distance_at(q, ee, res.toi) > tightness_bound(res, o)) ++near_loose;
      hits[rotated] += res.hit ? 1 : 0;
      capped_near[rotated] += res.capped ? 1 : 0;
      near_capped += res.capped ? 1 : 0;
      uncapped_hits += res.hit && !res.capped ? 1 : 0;
      ++count[rotated];
    }
    near_total += count[0] + count[1];
    for (int k = 0; k < 2; ++k)
      MESSAGE("CCD near misses at gap 2^", gap_exp, " = ", gap, std::string(k ? " rotated" : " axis-aligned"),
              ": false-positive rate ", double(hits[k]) / double(count[k]), " (", hits[k], " / ", count[k],
              "), of which capped ", capped_near[k], ", tolerance ", o.tolerance);
    CHECK(count[1] > 0);
    // gap 3.9e-3 > sqrt(3) (delta + 3 eps + J_t tau) <= 5e-4 (J_t <= 4 x 68, the largest displacement
    // component here): an uncapped hit would contradict the tightness guarantee (capped answers are
    // only conservative: exactly parallel edges sliding at a small gap may reach the cap).
    if (gap_exp == -8) CHECK(uncapped_hits == 0);
  }
  CHECK(near_loose == 0);
  CHECK(near_capped == 0); // exactly parallel edges sliding at 2^-30 reached a 10^5 cap 43 times before //
                           // every uncapped false positive is within the tightness bound at its toi
  CHECK(positives + near_total >= 10000);
}
