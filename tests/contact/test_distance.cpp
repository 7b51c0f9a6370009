// Closest points of point-edge, point-triangle and edge-edge: known answers, every degenerate case,
// and brute-force sampling of the primitives on random (and randomly degenerated) configurations.
#include <anydim/contact/distance.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <random>

using namespace anydim;
using namespace anydim::contact;

namespace {

Vec3 on_triangle(const PointTriangleDistance& r, const Vec3& a, const Vec3& b, const Vec3& c) {
  return r.w[0] * a + r.w[1] * b + r.w[2] * c;
}

/// The weights describe a genuine point of the simplex (>= 0, sum 1) and d2 is its squared distance.
/// Tolerance 1e-14 relative: rounding of a few flops on O(1) coordinates (u = 1.1e-16).
void check_triangle_result(const PointTriangleDistance& r, const Vec3& p, const Vec3& a, const Vec3& b,
                           const Vec3& c) {
  for (double w : r.w)
    CHECK(w >= 0);
  CHECK(std::abs(r.w[0] + r.w[1] + r.w[2] - 1) <= 1e-14);
  CHECK(std::abs(r.d2 - (p - on_triangle(r, a, b, c)).squaredNorm()) <= 1e-14 * (1 + r.d2));
}

/// Smallest distance from p to an n x n barycentric grid of the triangle (brute force).
double sampled_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int n) {
  double best = INFINITY;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      best = std::min(best, (p - ((1 - u - v) * a + u * b + v * c)).norm());
    }
  return best;
}
double sampled_edges(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1, int n) {
  double best = INFINITY;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double s = double(i) / n, t = double(j) / n;
      best = std::min(best, ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm());
    }
  return best;
}

Vec3 rnd(std::mt19937_64& g) {
  std::uniform_real_distribution<double> U(-1, 1);
  return {U(g), U(g), U(g)};
}

} // namespace

TEST_CASE("point_edge_distance: interior, endpoints, zero-length segment") {
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  auto r = point_edge_distance(Vec3(0.5, 1, 0), a, b);
  CHECK(r.d2 == 1.0); // exact: t = 0.25 is a dyadic rational, every flop is exact
  CHECK(r.t == 0.25);
  r = point_edge_distance(Vec3(-1, 1, 0), a, b);
  CHECK(r.d2 == 2.0);
  CHECK(r.t == 0.0);
  r = point_edge_distance(Vec3(3, 0, 1), a, b);
  CHECK(r.d2 == 2.0);
  CHECK(r.t == 1.0);
  r = point_edge_distance(Vec3(1, 1, 1), a, a); // degenerate segment: distance to the point
  CHECK(r.d2 == 3.0);
  CHECK(r.t == 0.0);
  CHECK(r.weights()[0] == 1.0);
}

TEST_CASE("point_triangle_distance: known answers in every Voronoi region and on the plane") {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  struct Case {
    Vec3 p;
    double d2;
    std::array<double, 3> w;
  };
  // Dyadic coordinates: all these answers are exact in double.
  const Case cases[] = {
      {{0.25, 0.25, 2}, 4, {0.5, 0.25, 0.25}}, // face interior, above
      {{0.25, 0.25, 0}, 0, {0.5, 0.25, 0.25}}, // point on the triangle (coplanar, inside)
      {{-1, -1, 0}, 2, {1, 0, 0}},             // vertex region of a, coplanar
      {{2, 0, 1}, 2, {0, 1, 0}},               // vertex region of b
      {{0.5, -1, 0}, 1, {0.5, 0.5, 0}},        // edge ab region, coplanar
      {{-0.5, 0.5, 0}, 0.25, {0.5, 0, 0.5}},   // edge ac region
      {{1, 1, 0}, 0.5, {0, 0.5, 0.5}},         // edge bc region
      {{0.5, 0, 0}, 0, {0.5, 0.5, 0}},         // on an edge
      {{0, 0, 0}, 0, {1, 0, 0}},               // on a vertex
  };
  for (const auto& k : cases) {
    CAPTURE(k.p.transpose());
    const auto r = point_triangle_distance(k.p, a, b, c);
    CHECK(r.d2 == doctest::Approx(k.d2).epsilon(1e-15)); // exact up to the last bit
    for (int i = 0; i < 3; ++i)
      CHECK(r.w[static_cast<std::size_t>(i)] ==
            doctest::Approx(k.w[static_cast<std::size_t>(i)]).epsilon(1e-15));
    check_triangle_result(r, k.p, a, b, c);
  }
}

TEST_CASE("point_triangle_distance: degenerate triangles (collinear, repeated vertex, a single point)") {
  const Vec3 p(0.5, 1, 0);
  // Collinear: the triangle is the segment [0, 2] on the x axis (c in the middle).
  auto r = point_triangle_distance(p, Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 0, 0));
  CHECK(r.d2 == 1.0); // foot point (0.5, 0, 0) is exact
  check_triangle_result(r, p, Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 0, 0));
  // Repeated vertex.
  r = point_triangle_distance(p, Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(2, 0, 0));
  CHECK(r.d2 == 1.0);
  // All three vertices equal.
  r = point_triangle_distance(p, Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1));
  CHECK(r.d2 == 1.25);
  // Nearly collinear (area 1e-17): no NaN, and within rounding of the segment answer 1.
  r = point_triangle_distance(p, Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 1e-17, 0));
  CHECK(std::isfinite(r.d2));
  CHECK(r.d2 == doctest::Approx(1.0).epsilon(1e-15)); // the triangle deviates from the segment by 1e-17
}

TEST_CASE("point_triangle_distance vs brute-force sampling on random and degenerate triangles") {
  std::mt19937_64 g(7);
  for (int it = 0; it < 300; ++it) {
    Vec3 a = rnd(g), b = rnd(g), c = rnd(g), p = rnd(g);
    switch (it % 5) {
    case 1:
      c = a + 0.37 * (b - a);
      break; // collinear
    case 2:
      c = b;
      break; // repeated vertex
    case 3:
      p = a + 0.3 * (b - a) + 0.2 * (c - a) + 1e-3 * rnd(g);
      break; // near the plane
    case 4:
      p = a + 0.6 * (b - a) + 0.6 * (c - a);
      break; // coplanar, outside across edge bc
    default:
      break;
    }
    const auto r = point_triangle_distance(p, a, b, c);
    check_triangle_result(r, p, a, b, c);
    // The closest point is never farther than any sample (1e-12: rounding of the distances of O(1)
    // coordinates; any real miss is at least grid-spacing sized, ~1e-3).
    CHECK(std::sqrt(r.d2) <= sampled_triangle(p, a, b, c, 200) + 1e-12);
  }
}

TEST_CASE("edge_edge_distance: known answers (skew, crossing, parallel, collinear, zero-length)") {
  const Vec3 p0(0, 0, 0), p1(1, 0, 0);
  // Skew, perpendicular, interior closest points at s = 0.5, t = 0.25, distance 2.
  auto r = edge_edge_distance(p0, p1, Vec3(0.5, -0.25, 2), Vec3(0.5, 0.75, 2));
  CHECK(r.d2 == 4.0);
  CHECK(r.s == 0.5);
  CHECK(r.t == 0.25);
  // Crossing (distance 0).
  r = edge_edge_distance(p0, p1, Vec3(0.5, -1, 0), Vec3(0.5, 1, 0));
  CHECK(r.d2 == 0.0);
  // Exactly parallel, overlapping in x, distance 1: any overlapping pair is a valid answer.
  r = edge_edge_distance(p0, p1, Vec3(0.5, 1, 0), Vec3(1.5, 1, 0));
  CHECK(r.d2 == 1.0);
  CHECK(((p0 + r.s * (p1 - p0)) - (Vec3(0.5, 1, 0) + r.t * Vec3(1, 0, 0))).squaredNorm() == 1.0);
  // Exactly parallel, disjoint in x: endpoint to endpoint.
  r = edge_edge_distance(p0, p1, Vec3(2, 1, 0), Vec3(3, 1, 0));
  CHECK(r.d2 == 2.0);
  CHECK(r.s == 1.0);
  CHECK(r.t == 0.0);
  // Collinear overlapping.
  r = edge_edge_distance(p0, p1, Vec3(0.5, 0, 0), Vec3(2, 0, 0));
  CHECK(r.d2 == 0.0);
  // Collinear disjoint.
  r = edge_edge_distance(p0, p1, Vec3(3, 0, 0), Vec3(2, 0, 0));
  CHECK(r.d2 == 1.0);
  // Antiparallel.
  r = edge_edge_distance(p0, p1, Vec3(1, 0, 3), Vec3(0, 0, 3));
  CHECK(r.d2 == 9.0);
  // Zero-length first, second, and both.
  r = edge_edge_distance(Vec3(0.5, 1, 0), Vec3(0.5, 1, 0), p0, p1);
  CHECK(r.d2 == 1.0);
  CHECK(r.t == 0.5);
  r = edge_edge_distance(p0, p1, Vec3(2, 0, 0), Vec3(2, 0, 0));
  CHECK(r.d2 == 1.0);
  CHECK(r.s == 1.0);
  r = edge_edge_distance(p0, p0, Vec3(0, 3, 4), Vec3(0, 3, 4));
  CHECK(r.d2 == 25.0);
  // Near-parallel (angle 2e-10): the minimum over endpoint candidates keeps the answer accurate; the
  // true distance is 1 at the middle (z changes sign), endpoint pairs give sqrt(1 + 1e-20) -> 1e-15.
  r = edge_edge_distance(p0, p1, Vec3(0, 1, -1e-10), Vec3(1, 1, 1e-10));
  CHECK(r.d2 == doctest::Approx(1.0).epsilon(1e-15));
  for (double w : r.weights())
    CHECK((w >= 0 && w <= 1));
}

TEST_CASE("edge_edge_distance vs brute-force sampling, including degenerate and near-parallel pairs") {
  std::mt19937_64 g(11);
  for (int it = 0; it < 300; ++it) {
    Vec3 p0 = rnd(g), p1 = rnd(g), q0 = rnd(g), q1 = rnd(g);
    switch (it % 6) {
    case 1:
      q1 = q0 + 0.7 * (p1 - p0);
      break; // exactly parallel (up to rounding)
    case 2:
      q0 = p0 + 0.3 * (p1 - p0);
      q1 = p0 + 1.4 * (p1 - p0);
      break; // collinear
    case 3:
      q1 = q0 + (p1 - p0) + 1e-9 * rnd(g);
      break; // near-parallel
    case 4:
      p1 = p0;
      break; // zero-length
    case 5:
      q1 = q0;
      p1 = p0;
      break; // both zero-length
    default:
      break;
    }
    const auto r = edge_edge_distance(p0, p1, q0, q1);
    CHECK((r.s >= 0 && r.s <= 1 && r.t >= 0 && r.t <= 1));
    const Vec3 P = p0 + r.s * (p1 - p0), Q = q0 + r.t * (q1 - q0);
    // d2 is the squared distance of the returned points (1e-14: rounding of O(1) coordinates).
    CHECK(std::abs(r.d2 - (P - Q).squaredNorm()) <= 1e-14 * (1 + r.d2));
    // Never farther than any sample (1e-12: rounding; a real miss would be grid-spacing sized).
    CHECK(std::sqrt(r.d2) <= sampled_edges(p0, p1, q0, q1, 300) + 1e-12);
  }
}

TEST_CASE("distance queries reject non-finite coordinates with input_error (no NaN leaks out)") {
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), bad(NAN, 0, 0), inf(INFINITY, 0, 0);
  CHECK_THROWS_AS(point_edge_distance(bad, o, x), input_error);
  CHECK_THROWS_AS(point_triangle_distance(bad, o, x, y), input_error);
  CHECK_THROWS_AS(point_triangle_distance(o, o, inf, y), input_error);
  CHECK_THROWS_AS(edge_edge_distance(o, x, bad, y), input_error);
  CHECK_THROWS_AS(edge_edge_distance(o, inf, o, y), input_error);
  CHECK_NOTHROW(point_triangle_distance(Vec3(1e150, 0, 0), o, x, y)); // large but finite distance
}
