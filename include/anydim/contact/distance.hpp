#pragma once
// Closest points and squared distances between the collision primitives of a simplicial mesh:
// point-triangle, point-edge (point-segment) and edge-edge (segment-segment), with the barycentric
// weights of both closest points (what a repulsion or an impulse distributes over the vertices,
// Bridson, Fedkiw and Anderson 2002, "Robust treatment of collisions, contact and friction for cloth
// animation", section 7).
//
// Contract (every function):
//   * The returned weights are non-negative and sum to one on each primitive, so the closest points
//     ARE points of the primitives, and the returned squared distance is |P - Q|^2 computed from
//     those very points (never from a formula that could disagree with them).
//   * Degenerate input is handled, not rejected: zero-length segments (a point), zero-area and
//     collinear triangles (a segment or a point), parallel and exactly parallel segments, points on the
//     triangle's plane. The answer is then one of the (possibly several) closest pairs.
//   * No NaN ever: for finite input the result is finite; non-finite coordinates, or coordinates so
//     large that the squared distance overflows, raise anydim::input_error.
//
// Method. The closest pair of two convex primitives is either interior to both (the unconstrained
// stationary point, valid only when it is unique and inside) or has one point on a lower-dimensional
// feature (an endpoint, a triangle edge). Each function therefore takes the minimum over
//   point-segment:   t = clamp(((p - a).(b - a)) / |b - a|^2, 0, 1)   (t = 0 when |b - a| = 0);
//   point-triangle:  the orthogonal projection onto the plane when the triangle is not degenerate
//                    (|n|^2 > 0, n = (b - a) x (c - a)) and its barycentrics are all >= 0, and the three
//                    point-segment distances to the edges;
//   segment-segment: the interior stationary point when the 2x2 normal system is not singular
//                    (det = |d1|^2 |d2|^2 - (d1.d2)^2 > 0) and both parameters lie in [0, 1], and the
//                    four endpoint-to-segment distances.
// Taking the minimum over candidates that are all genuine points of the primitives is what makes the
// near-degenerate cases robust: an ill-conditioned interior solution can only lose to an endpoint
// candidate, never produce a distance smaller than the true one by more than its rounding error.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Geometry>

namespace anydim::contact {

/// Closest pair between point p and segment [a, b]: Q = (1 - t) a + t b.
struct PointEdgeDistance {
  double d2 = 0; ///< |p - Q|^2
  double t = 0;  ///< parameter of Q on the segment, in [0, 1]
  /// Barycentric weights of Q on (a, b).
  [[nodiscard]] std::array<double, 2> weights() const { return {1 - t, t}; }
};

/// Closest pair between point p and triangle (a, b, c): Q = w[0] a + w[1] b + w[2] c.
struct PointTriangleDistance {
  double d2 = 0;             ///< |p - Q|^2
  std::array<double, 3> w{}; ///< barycentric weights of Q, >= 0, summing to 1
};

/// Closest pair between segments [p0, p1] and [q0, q1]: P = (1 - s) p0 + s p1, Q = (1 - t) q0 + t q1.
struct EdgeEdgeDistance {
  double d2 = 0; ///< |P - Q|^2
  double s = 0;  ///< parameter of P, in [0, 1]
  double t = 0;  ///< parameter of Q, in [0, 1]
  /// Barycentric weights (1 - s, s, 1 - t, t) of P on (p0, p1) and Q on (q0, q1).
  [[nodiscard]] std::array<double, 4> weights() const { return {1 - s, s, 1 - t, t}; }
};

namespace detail {
/// Throws unless every coordinate is finite (one sum: NaN or inf anywhere makes it non-finite; a false
/// alarm needs coordinates near 1e308, whose squared distances overflow anyway).
inline void check_finite_input(double coordinate_sum, const char* what) {
  if (!std::isfinite(coordinate_sum)) raise<input_error>(what, ": non-finite coordinates");
}
inline double checked_d2(double d2, const char* what) {
  if (!std::isfinite(d2))
    raise<input_error>(what, ": non-finite coordinates (or a squared distance that overflows)");
  return d2;
}
/// Point-segment without the finiteness check (used as a candidate inside the other queries).
inline PointEdgeDistance point_edge_raw(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 e = b - a;
  const double ee = e.squaredNorm();
  double t = 0;
  if (ee > 0) t = std::clamp((p - a).dot(e) / ee, 0.0, 1.0); // NaN-free: ee > 0 and finite input
  const Vec3 q = (1 - t) * a + t * b;
  return {(p - q).squaredNorm(), t};
}
} // namespace detail

/// Squared distance and closest point between point p and segment [a, b] (a == b allowed).
inline PointEdgeDistance point_edge_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  detail::check_finite_input(p.sum() + a.sum() + b.sum(), "point_edge_distance");
  PointEdgeDistance r = detail::point_edge_raw(p, a, b);
  detail::checked_d2(r.d2, "point_edge_distance");
  return r;
}

/// Squared distance and closest point between point p and triangle (a, b, c), any shape (a zero-area
/// triangle is treated as the segment or point it is).
inline PointTriangleDistance point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b,
                                                     const Vec3& c) {
  detail::check_finite_input(p.sum() + a.sum() + b.sum() + c.sum(), "point_triangle_distance");
  PointTriangleDistance best;
  best.d2 = INFINITY;
  // Interior candidate: barycentrics of the projection of p, by the normal equations
  // [e1.e1 e1.e2; e1.e2 e2.e2] (u, v) = (e1.r, e2.r), det = |e1 x e2|^2 > 0 for a non-degenerate triangle.
  const Vec3 e1 = b - a, e2 = c - a, r = p - a;
  const double a11 = e1.squaredNorm(), a12 = e1.dot(e2), a22 = e2.squaredNorm();
  const double det = e1.cross(e2).squaredNorm();
  if (det > 0) {
    const double r1 = e1.dot(r), r2 = e2.dot(r);
    const double u = (a22 * r1 - a12 * r2) / det, v = (a11 * r2 - a12 * r1) / det;
    if (u >= 0 && v >= 0 && u + v <= 1) {
      const Vec3 q = a + u * e1 + v * e2;
      best.d2 = (p - q).squaredNorm();
      best.w = {1 - u - v, u, v};
    }
  }
  // Boundary candidates (the whole answer for a degenerate triangle).
  const std::array<const Vec3*, 3> x{&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const PointEdgeDistance e =
        detail::point_edge_raw(p, *x[static_cast<std::size_t>(i)], *x[static_cast<std::size_t>(j)]);
    if (e.d2 < best.d2) {
      best.d2 = e.d2;
      best.w = {0, 0, 0};
      best.w[static_cast<std::size_t>(i)] = 1 - e.t;
      best.w[static_cast<std::size_t>(j)] = e.t;
    }
  }
  if (!(best.d2 < INFINITY)) detail::checked_d2(INFINITY, "point_triangle_distance"); // overflow
  return best;
}

/// Squared distance and closest points between segments [p0, p1] and [q0, q1], any configuration
/// (crossing, skew, parallel, collinear and overlapping, zero-length).
inline EdgeEdgeDistance edge_edge_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  detail::check_finite_input(p0.sum() + p1.sum() + q0.sum() + q1.sum(), "edge_edge_distance");
  EdgeEdgeDistance best;
  best.d2 = INFINITY;
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), b = d1.dot(d2), e = d2.squaredNorm();
  // det = |d1 x d2|^2 computed from the cross product (not a e - b^2: no cancellation to a negative).
  const double det = d1.cross(d2).squaredNorm();
  if (det > 0) {
    const double c = d1.dot(r), f = d2.dot(r);
    // Stationary point of |r + s d1 - t d2|^2: [a -b; -b e] (s, t) = (-c, f).
    const double s = (b * f - c * e) / det, t = (a * f - b * c) / det;
    if (s >= 0 && s <= 1 && t >= 0 && t <= 1) {
      const Vec3 P = p0 + s * d1, Q = q0 + t * d2;
      best = {(P - Q).squaredNorm(), s, t};
    }
  }
  auto consider = [&](double d2v, double s, double t) {
    if (d2v < best.d2) best = {d2v, s, t};
  };
  PointEdgeDistance x = detail::point_edge_raw(p0, q0, q1);
  consider(x.d2, 0, x.t);
  x = detail::point_edge_raw(p1, q0, q1);
  consider(x.d2, 1, x.t);
  x = detail::point_edge_raw(q0, p0, p1);
  consider(x.d2, x.t, 0);
  x = detail::point_edge_raw(q1, p0, p1);
  consider(x.d2, x.t, 1);
  if (!(best.d2 < INFINITY)) detail::checked_d2(INFINITY, "edge_edge_distance"); // overflow
  return best;
}

} // namespace anydim::contact
