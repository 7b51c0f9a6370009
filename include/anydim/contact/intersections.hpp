#pragma once
// Intersection checker: which primitives of a configuration interpenetrate. The invariant the contact
// response must keep (Bridson, Fedkiw and Anderson 2002, "Robust treatment of collisions, contact and
// friction for cloth animation": an intersection-free state stays intersection free), checked after a
// step or on an input mesh, with the offending pairs named.
//
// Tests (broad phase: the BVH of bvh.hpp on the primitives' boxes at x; pair rules of primitives.hpp,
// so pairs sharing a vertex, non-colliding components and switched-off self contact are not reported):
//   triangle-triangle  CGAL do_intersect(Triangle_3, Triangle_3), EXACT predicates
//                      (Exact_predicates_inexact_constructions_kernel). Touching counts as intersecting.
//   rod-triangle       exact do_intersect(Segment_3, Triangle_3); in addition, for a rod of radius r > 0,
//                      the capsule overlaps the triangle when dist(segment, triangle) < r (1 - rel_tol).
//   rod-rod            capsules overlap when dist(segment, segment) < (r_a + r_b)(1 - rel_tol).
// Zero-area triangles and zero-length segments (on which CGAL's do_intersect has preconditions) are
// decided exactly as the segments / points they are. Distances are computed in double by distance.hpp;
// rel_tol (default 1e-9) absorbs their rounding (relative error ~1e-15 for well-scaled input), so rods
// resting exactly in contact (distance == radii sum) are not reported.
// Limitation: pairs sharing a vertex are never tested (adjacent elements touch by construction), so a
// fold of a shell through a triangle that shares one vertex with it is not detected.
//
// Without CGAL (ANYDIM_HAS_CGAL undefined, i.e. not linked to anydim::cgal) the header still compiles,
// but calling count_intersections is a compile-time error naming the missing dependency: an inexact
// fallback would silently miss the touching and coplanar cases this checker exists for.
#include <anydim/contact/bvh.hpp>
#include <anydim/contact/distance.hpp>
#include <anydim/contact/primitives.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#if defined(ANYDIM_HAS_CGAL)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Intersections_3/Segment_3_Segment_3.h>
#include <CGAL/Intersections_3/Segment_3_Triangle_3.h>
#include <CGAL/Intersections_3/Triangle_3_Triangle_3.h>
#endif

namespace anydim::contact {

/// One pair of intersecting primitives (ids into Primitives::triangles / edges).
struct IntersectingPair {
  enum class Kind { triangle_triangle, rod_triangle, rod_rod };
  Kind kind;
  int a; ///< triangle id (triangle_triangle), rod edge id (rod_triangle, rod_rod)
  int b; ///< triangle id (triangle_triangle, rod_triangle), rod edge id (rod_rod)
};

struct IntersectionReport {
  std::vector<IntersectingPair> pairs;
  [[nodiscard]] int count() const { return static_cast<int>(pairs.size()); }
};

#if defined(ANYDIM_HAS_CGAL)

namespace detail {
using ExactK = CGAL::Exact_predicates_inexact_constructions_kernel;
using EPoint = ExactK::Point_3;

inline EPoint to_cgal(const Vec3& x) {
  return {x[0], x[1], x[2]};
}
/// Closed segment [a, b] (a == b: a point) against closed segment [c, d], exactly.
inline bool exact_segments(const EPoint& a, const EPoint& b, const EPoint& c, const EPoint& d) {
  const bool pa = a == b, pc = c == d;
  if (pa && pc) return a == c;
  if (pa) return ExactK::Segment_3(c, d).has_on(a);
  if (pc) return ExactK::Segment_3(a, b).has_on(c);
  return CGAL::do_intersect(ExactK::Segment_3(a, b), ExactK::Segment_3(c, d));
}
/// Closed segment [a, b] (possibly a point) against triangle (p, q, r) (possibly degenerate), exactly.
inline bool exact_segment_triangle(const EPoint& a, const EPoint& b, const EPoint& p, const EPoint& q,
                                   const EPoint& r) {
  if (CGAL::collinear(p, q, r)) // the triangle is the union of its (possibly degenerate) edges
    return exact_segments(a, b, p, q) || exact_segments(a, b, q, r) || exact_segments(a, b, r, p);
  const ExactK::Triangle_3 t(p, q, r);
  if (a == b) return t.has_on(a);
  return CGAL::do_intersect(ExactK::Segment_3(a, b), t);
}
inline bool exact_triangles(const std::array<EPoint, 3>& s, const std::array<EPoint, 3>& t) {
  if (CGAL::collinear(s[0], s[1], s[2]))
    return exact_segment_triangle(s[0], s[1], t[0], t[1], t[2]) ||
           exact_segment_triangle(s[1], s[2], t[0], t[1], t[2]) ||
           exact_segment_triangle(s[2], s[0], t[0], t[1], t[2]);
  if (CGAL::collinear(t[0], t[1], t[2])) return exact_triangles(t, s);
  return CGAL::do_intersect(ExactK::Triangle_3(s[0], s[1], s[2]), ExactK::Triangle_3(t[0], t[1], t[2]));
}
/// Double-precision distance between segment [a, b] and triangle (p, q, r) when they do not intersect.
inline double segment_triangle_distance(const Vec3& a, const Vec3& b, const Vec3& p, const Vec3& q,
                                        const Vec3& r) {
  double d2 = std::min(point_triangle_distance(a, p, q, r).d2, point_triangle_distance(b, p, q, r).d2);
  d2 = std::min({d2, edge_edge_distance(a, b, p, q).d2, edge_edge_distance(a, b, q, r).d2,
                 edge_edge_distance(a, b, r, p).d2});
  return std::sqrt(d2);
}
} // namespace detail

/// Pairs of primitives that intersect at positions x (see the header comment). rel_tol in [0, 1).
inline IntersectionReport count_intersections(const Primitives& P, std::span<const Vec3> x,
                                              const CollisionFilter& filter = {}, double rel_tol = 1e-9) {
  if (!(rel_tol >= 0 && rel_tol < 1))
    raise<input_error>("count_intersections: rel_tol must be in [0, 1) (got ", rel_tol, ")");
  detail::check_positions(P, x, "count_intersections");
  for (std::size_t v = 0; v < x.size(); ++v)
    if (!x[v].allFinite())
      raise<input_error>("count_intersections: vertex ", v, " has non-finite coordinates");
  const SweptBoxes B = swept_boxes(P, x, x, 0.0); // boxes at x, rods inflated by their radius
  std::vector<int> rods;
  std::vector<Aabb> rod_boxes;
  for (std::size_t e = 0; e < P.edges.size(); ++e)
    if (P.edge_is_rod[e]) {
      rods.push_back(static_cast<int>(e));
      rod_boxes.push_back(B.edges[e]);
    }
  auto pt = [&](int v) { return detail::to_cgal(x[static_cast<std::size_t>(v)]); };
  auto X = [&](int v) -> const Vec3& { return x[static_cast<std::size_t>(v)]; };
  IntersectionReport rep;
  const Bvh tris(B.triangles);
  std::vector<std::pair<int, int>> cand = tris.self_pairs();
  std::sort(cand.begin(), cand.end());
  for (const auto& [a, b] : cand) {
    if (!may_collide_triangle_triangle(P, filter, a, b)) continue;
    const auto& s = P.triangles[static_cast<std::size_t>(a)];
    const auto& t = P.triangles[static_cast<std::size_t>(b)];
    if (detail::exact_triangles({pt(s[0]), pt(s[1]), pt(s[2])}, {pt(t[0]), pt(t[1]), pt(t[2])}))
      rep.pairs.push_back({IntersectingPair::Kind::triangle_triangle, a, b});
  }
  const Bvh rod_tree(rod_boxes);
  cand = rod_tree.pairs(tris);
  std::sort(cand.begin(), cand.end());
  for (const auto& [i, t] : cand) {
    const int e = rods[static_cast<std::size_t>(i)];
    if (!may_collide_edge_triangle(P, filter, e, t)) continue;
    const auto& s = P.edges[static_cast<std::size_t>(e)];
    const auto& tri = P.triangles[static_cast<std::size_t>(t)];
    bool hit = detail::exact_segment_triangle(pt(s[0]), pt(s[1]), pt(tri[0]), pt(tri[1]), pt(tri[2]));
    const double r = P.edge_radius[static_cast<std::size_t>(e)];
    if (!hit && r > 0)
      hit = detail::segment_triangle_distance(X(s[0]), X(s[1]), X(tri[0]), X(tri[1]), X(tri[2])) <
            r * (1 - rel_tol);
    if (hit) rep.pairs.push_back({IntersectingPair::Kind::rod_triangle, e, t});
  }
  cand = rod_tree.self_pairs();
  std::sort(cand.begin(), cand.end());
  for (const auto& [i, j] : cand) {
    const int a = rods[static_cast<std::size_t>(i)], b = rods[static_cast<std::size_t>(j)];
    if (!may_collide_edge_edge(P, filter, a, b)) continue;
    const auto& ea = P.edges[static_cast<std::size_t>(a)];
    const auto& eb = P.edges[static_cast<std::size_t>(b)];
    const double R = P.edge_radius[static_cast<std::size_t>(a)] + P.edge_radius[static_cast<std::size_t>(b)];
    const bool hit =
        R > 0 ? std::sqrt(edge_edge_distance(X(ea[0]), X(ea[1]), X(eb[0]), X(eb[1])).d2) < R * (1 - rel_tol)
              : detail::exact_segments(pt(ea[0]), pt(ea[1]), pt(eb[0]), pt(eb[1]));
    if (hit) rep.pairs.push_back({IntersectingPair::Kind::rod_rod, std::min(a, b), std::max(a, b)});
  }
  return rep;
}

#else

namespace detail {
template <class>
inline constexpr bool needs_cgal = false;
}
/// Without CGAL: a compile-time error when used (see the header comment).
template <class Dummy = void>
IntersectionReport count_intersections(const Primitives&, std::span<const Vec3>, const CollisionFilter& = {},
                                       double = 1e-9) {
  static_assert(detail::needs_cgal<Dummy>,
                "anydim::contact::count_intersections needs CGAL's exact predicates: "
                "link anydim::cgal (which defines ANYDIM_HAS_CGAL)");
  return {};
}

#endif

} // namespace anydim::contact
