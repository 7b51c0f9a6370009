#pragma once
// Collision primitives of one mixed simplicial mesh (rods, shells, solids) and the rules that decide
// which pairs may collide (Bridson, Fedkiw and Anderson 2002, "Robust treatment of collisions, contact
// and friction for cloth animation": point-triangle and edge-edge pairs).
//
// Positions are NOT stored: every query takes the vertex positions as std::span<const Vec3> (vertex v
// at x[v]; SimplicialComplex::positions() is such an array), so one Primitives object serves the
// start and end positions of a step, and a candidate position during a line search, alike.
//
// Primitives (plain data, ids dense from 0):
//   triangles  shell triangles and the boundary triangles of solids;
//   edges      the triangles' edges, deduplicated, and rod edges (radius > 0 for rods: a capsule); a
//              rod edge that is also a triangle edge is stored once, as a rod (the larger radius);
//   points     every vertex used by a triangle or an edge (radius = the largest radius of its rod edges).
// Each primitive has a component id (an object: by default the connected components through shared
// vertices) and each vertex a group mask (std::uint32_t, default all bits). A primitive's mask is the
// OR of its vertices' masks: a vertex with mask 0 is "non-colliding" (it never forms a point
// primitive that collides, and primitives made only of such vertices never collide).
//
// Pair rules, may_collide(): a point-triangle or edge-edge pair is considered iff
//   (1) the two primitives share no vertex;
//   (2) their masks have a common bit;
//   (3) the CollisionFilter allows their components: not a pair marked non-colliding, and, for two
//       primitives of one component, self contact is on for that component.
#include <anydim/contact/bvh.hpp>
#include <anydim/contact/spatial_hash.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

namespace anydim::contact {

struct Primitives {
  int vertex_count = 0;
  int component_count = 0;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_component;
  std::vector<std::array<int, 2>> edges;
  std::vector<int> edge_component;
  std::vector<double> edge_radius;       ///< 0 for a triangle edge, the rod radius for a rod edge
  std::vector<std::uint8_t> edge_is_rod; ///< 1 for rod edges
  std::vector<int> points;               ///< vertex ids
  std::vector<int> point_component;
  std::vector<double> point_radius;       ///< largest radius of the point's rod edges (0 if none)
  std::vector<std::uint32_t> vertex_mask; ///< per vertex, size vertex_count (default ~0u)

  [[nodiscard]] std::uint32_t triangle_mask(int t) const {
    const auto& v = triangles[static_cast<std::size_t>(t)];
    return mask(v[0]) | mask(v[1]) | mask(v[2]);
  }
  [[nodiscard]] std::uint32_t edge_mask(int e) const {
    const auto& v = edges[static_cast<std::size_t>(e)];
    return mask(v[0]) | mask(v[1]);
  }
  [[nodiscard]] std::uint32_t point_mask(int p) const { return mask(points[static_cast<std::size_t>(p)]); }

private:
  [[nodiscard]] std::uint32_t mask(int v) const { return vertex_mask[static_cast<std::size_t>(v)]; }
};

/// Which component pairs may collide.
struct CollisionFilter {
  bool self_contact = true;                       ///< default for every component
  std::vector<std::uint8_t> self_contact_of;      ///< per component override (empty: self_contact)
  std::vector<std::pair<int, int>> non_colliding; ///< unordered component pairs that never collide

  [[nodiscard]] bool allows(int ca, int cb) const {
    if (ca == cb) {
      const auto c = static_cast<std::size_t>(ca);
      return c < self_contact_of.size() ? self_contact_of[c] != 0 : self_contact;
    }
    for (const auto& [a, b] : non_colliding)
      if ((a == ca && b == cb) || (a == cb && b == ca)) return false;
    return true;
  }
};

namespace detail {
inline bool share_vertex(std::span<const int> a, std::span<const int> b) {
  for (int x : a)
    for (int y : b)
      if (x == y) return true;
  return false;
}
inline int find_root(std::vector<int>& parent, int a) {
  while (parent[static_cast<std::size_t>(a)] != a) {
    parent[static_cast<std::size_t>(a)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
    a = parent[static_cast<std::size_t>(a)];
  }
  return a;
}
} // namespace detail

/// Rules (1)-(3) for point p against triangle t.
inline bool may_collide_point_triangle(const Primitives& P, const CollisionFilter& f, int p, int t) {
  const int v = P.points[static_cast<std::size_t>(p)];
  const auto& tri = P.triangles[static_cast<std::size_t>(t)];
  if (v == tri[0] || v == tri[1] || v == tri[2]) return false;
  if ((P.point_mask(p) & P.triangle_mask(t)) == 0) return false;
  return f.allows(P.point_component[static_cast<std::size_t>(p)],
                  P.triangle_component[static_cast<std::size_t>(t)]);
}
/// Rules (1)-(3) for edges a and b.
inline bool may_collide_edge_edge(const Primitives& P, const CollisionFilter& f, int a, int b) {
  const auto& ea = P.edges[static_cast<std::size_t>(a)];
  const auto& eb = P.edges[static_cast<std::size_t>(b)];
  if (a == b || detail::share_vertex(ea, eb)) return false;
  if ((P.edge_mask(a) & P.edge_mask(b)) == 0) return false;
  return f.allows(P.edge_component[static_cast<std::size_t>(a)],
                  P.edge_component[static_cast<std::size_t>(b)]);
}
/// Rules (1)-(3) for triangles a and b (used by the intersection checker).
inline bool may_collide_triangle_triangle(const Primitives& P, const CollisionFilter& f, int a, int b) {
  const auto& ta = P.triangles[static_cast<std::size_t>(a)];
  const auto& tb = P.triangles[static_cast<std::size_t>(b)];
  if (a == b || detail::share_vertex(ta, tb)) return false;
  if ((P.triangle_mask(a) & P.triangle_mask(b)) == 0) return false;
  return f.allows(P.triangle_component[static_cast<std::size_t>(a)],
                  P.triangle_component[static_cast<std::size_t>(b)]);
}
/// Rules (1)-(3) for edge e against triangle t (used by the intersection checker).
inline bool may_collide_edge_triangle(const Primitives& P, const CollisionFilter& f, int e, int t) {
  if (detail::share_vertex(P.edges[static_cast<std::size_t>(e)], P.triangles[static_cast<std::size_t>(t)]))
    return false;
  if ((P.edge_mask(e) & P.triangle_mask(t)) == 0) return false;
  return f.allows(P.edge_component[static_cast<std::size_t>(e)],
                  P.triangle_component[static_cast<std::size_t>(t)]);
}

/// Builds the primitives from a triangle list (shells and solid boundaries) and a rod edge list with
/// one radius per rod edge (>= 0, finite). Component spans may be empty: components are then the
/// connected components through shared vertices (numbered in order of their smallest vertex);
/// otherwise they give one id >= 0 per triangle / rod edge. Vertex masks start at ~0u.
inline Primitives make_primitives(int vertex_count, std::span<const std::array<int, 3>> triangles,
                                  std::span<const std::array<int, 2>> rod_edges,
                                  std::span<const double> rod_radius,
                                  std::span<const int> triangle_component = {},
                                  std::span<const int> rod_component = {}) {
  const char* what = "make_primitives";
  if (vertex_count < 0) raise<input_error>(what, ": negative vertex count");
  if (rod_radius.size() != rod_edges.size())
    raise<input_error>(what, ": ", rod_radius.size(), " radii for ", rod_edges.size(), " rod edges");
  const bool given = !triangle_component.empty() || !rod_component.empty();
  if (given && (triangle_component.size() != triangles.size() || rod_component.size() != rod_edges.size()))
    raise<input_error>(what, ": component ids must be given for every triangle and rod edge, or for none");
  auto check_vertex = [&](int v, const char* kind, std::size_t i) {
    if (v < 0 || v >= vertex_count)
      raise<input_error>(what, ": ", kind, " ", i, " has vertex ", v, " out of range");
  };
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int v : triangles[i])
      check_vertex(v, "triangle", i);
  for (std::size_t i = 0; i < rod_edges.size(); ++i) {
    for (int v : rod_edges[i])
      check_vertex(v, "rod edge", i);
    if (!(std::isfinite(rod_radius[i]) && rod_radius[i] >= 0))
      raise<input_error>(what, ": rod edge ", i, " has radius ", rod_radius[i], " (must be finite and >= 0)");
  }
  Primitives P;
  P.vertex_count = vertex_count;
  P.vertex_mask.assign(static_cast<std::size_t>(vertex_count), ~std::uint32_t{0});
  // Components: given, or union-find over vertices.
  std::vector<int> tri_comp(triangles.size()), rod_comp(rod_edges.size());
  if (given) {
    for (std::size_t i = 0; i < triangles.size(); ++i)
      tri_comp[i] = triangle_component[i];
    for (std::size_t i = 0; i < rod_edges.size(); ++i)
      rod_comp[i] = rod_component[i];
    int mx = -1;
    for (int c : tri_comp)
      mx = std::max(mx, c);
    for (int c : rod_comp)
      mx = std::max(mx, c);
    if (std::any_of(tri_comp.begin(), tri_comp.end(), [](int c) { return c < 0; }) ||
        std::any_of(rod_comp.begin(), rod_comp.end(), [](int c) { return c < 0; }))
      raise<input_error>(what, ": negative component id");
    P.component_count = mx + 1;
  } else {
    std::vector<int> parent(static_cast<std::size_t>(vertex_count));
    std::iota(parent.begin(), parent.end(), 0);
    auto join = [&](int a, int b) {
      a = detail::find_root(parent, a);
      b = detail::find_root(parent, b);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    };
    for (const auto& t : triangles) {
      join(t[0], t[1]);
      join(t[0], t[2]);
    }
    for (const auto& e : rod_edges)
      join(e[0], e[1]);
    std::vector<int> label(static_cast<std::size_t>(vertex_count), -1);
    auto comp = [&](int v) {
      int& l = label[static_cast<std::size_t>(detail::find_root(parent, v))];
      if (l < 0) l = P.component_count++;
      return l;
    };
    // Number in order of smallest vertex: visit vertices in order.
    std::vector<std::uint8_t> used(static_cast<std::size_t>(vertex_count), 0);
    for (const auto& t : triangles)
      for (int v : t)
        used[static_cast<std::size_t>(v)] = 1;
    for (const auto& e : rod_edges)
      for (int v : e)
        used[static_cast<std::size_t>(v)] = 1;
    for (int v = 0; v < vertex_count; ++v)
      if (used[static_cast<std::size_t>(v)]) comp(v);
    for (std::size_t i = 0; i < triangles.size(); ++i)
      tri_comp[i] = comp(triangles[i][0]);
    for (std::size_t i = 0; i < rod_edges.size(); ++i)
      rod_comp[i] = comp(rod_edges[i][0]);
  }
  P.triangles.assign(triangles.begin(), triangles.end());
  P.triangle_component = tri_comp;
  // Edges, deduplicated by their sorted vertex pair.
  std::unordered_map<std::uint64_t, int> edge_id;
  auto key = [](int a, int b) {
    return (std::uint64_t(std::uint32_t(std::min(a, b))) << 32) | std::uint32_t(std::max(a, b));
  };
  auto add_edge = [&](int a, int b, int comp, double radius, bool rod) {
    const auto [it, inserted] = edge_id.try_emplace(key(a, b), static_cast<int>(P.edges.size()));
    if (inserted) {
      P.edges.push_back({std::min(a, b), std::max(a, b)});
      P.edge_component.push_back(comp);
      P.edge_radius.push_back(radius);
      P.edge_is_rod.push_back(rod ? 1 : 0);
    } else if (rod) {
      const auto e = static_cast<std::size_t>(it->second);
      P.edge_is_rod[e] = 1;
      P.edge_radius[e] = std::max(P.edge_radius[e], radius);
    }
  };
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      add_edge(triangles[i][static_cast<std::size_t>(k)], triangles[i][static_cast<std::size_t>((k + 1) % 3)],
               tri_comp[i], 0.0, false);
  for (std::size_t i = 0; i < rod_edges.size(); ++i)
    if (rod_edges[i][0] != rod_edges[i][1])
      add_edge(rod_edges[i][0], rod_edges[i][1], rod_comp[i], rod_radius[i], true);
  // Points: every used vertex, in vertex order.
  std::vector<int> vcomp(static_cast<std::size_t>(vertex_count), -1);
  std::vector<double> vrad(static_cast<std::size_t>(vertex_count), 0.0);
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int v : triangles[i])
      if (vcomp[static_cast<std::size_t>(v)] < 0) vcomp[static_cast<std::size_t>(v)] = tri_comp[i];
  for (std::size_t e = 0; e < P.edges.size(); ++e)
    for (int v : P.edges[e]) {
      if (vcomp[static_cast<std::size_t>(v)] < 0) vcomp[static_cast<std::size_t>(v)] = P.edge_component[e];
      vrad[static_cast<std::size_t>(v)] = std::max(vrad[static_cast<std::size_t>(v)], P.edge_radius[e]);
    }
  for (std::size_t i = 0; i < rod_edges.size(); ++i) // a degenerate rod edge (a == b) still makes a point
    if (vcomp[static_cast<std::size_t>(rod_edges[i][0])] < 0) {
      vcomp[static_cast<std::size_t>(rod_edges[i][0])] = rod_comp[i];
      vrad[static_cast<std::size_t>(rod_edges[i][0])] = rod_radius[i];
    }
  for (int v = 0; v < vertex_count; ++v)
    if (vcomp[static_cast<std::size_t>(v)] >= 0) {
      P.points.push_back(v);
      P.point_component.push_back(vcomp[static_cast<std::size_t>(v)]);
      P.point_radius.push_back(vrad[static_cast<std::size_t>(v)]);
    }
  return P;
}

/// Candidate pairs of one step for the narrow phase.
struct Candidates {
  std::vector<std::pair<int, int>> point_triangle; ///< (point id, triangle id)
  std::vector<std::pair<int, int>> edge_edge;      ///< (edge a, edge b), a < b
};

namespace detail {
inline void check_positions(const Primitives& P, std::span<const Vec3> x, const char* what) {
  if (static_cast<int>(x.size()) != P.vertex_count)
    raise<input_error>(what, ": ", x.size(), " positions for ", P.vertex_count, " vertices");
}
template <std::size_t N>
Aabb swept_box(const std::array<int, N>& v, std::span<const Vec3> x0, std::span<const Vec3> x1, double r) {
  Aabb b;
  for (int i : v) {
    b.extend(x0[static_cast<std::size_t>(i)]);
    b.extend(x1[static_cast<std::size_t>(i)]);
  }
  b.inflate(r);
  return b;
}
} // namespace detail

/// Swept boxes of the triangles, edges and points from x0 to x1, each inflated by thickness / 2 plus the
/// primitive's radius: two primitives that come within thickness + r_a + r_b of each other (at any time
/// of the linear motion) have overlapping boxes.
struct SweptBoxes {
  std::vector<Aabb> triangles, edges, points;
};
inline SweptBoxes swept_boxes(const Primitives& P, std::span<const Vec3> x0, std::span<const Vec3> x1,
                              double thickness) {
  if (!(std::isfinite(thickness) && thickness >= 0))
    raise<input_error>("swept_boxes: thickness must be finite and >= 0 (got ", thickness, ")");
  detail::check_positions(P, x0, "swept_boxes");
  detail::check_positions(P, x1, "swept_boxes");
  SweptBoxes B;
  const double h = 0.5 * thickness;
  for (const auto& t : P.triangles)
    B.triangles.push_back(detail::swept_box(t, x0, x1, h));
  for (std::size_t e = 0; e < P.edges.size(); ++e)
    B.edges.push_back(detail::swept_box(P.edges[e], x0, x1, h + P.edge_radius[e]));
  for (std::size_t p = 0; p < P.points.size(); ++p)
    B.points.push_back(detail::swept_box(std::array<int, 1>{P.points[p]}, x0, x1, h + P.point_radius[p]));
  return B;
}

/// The broad phase of candidate_pairs: both report exactly the overlapping swept boxes, so the
/// candidates (and everything after them) are the same; only the time differs (bench_contact).
enum class BroadPhase {
  bvh,  ///< bvh.hpp: median-split AABB tree, built per call
  hash, ///< spatial_hash.hpp: uniform grid of the mean box size
};

/// The bvh broad phase's trees kept across candidate_pairs calls on one Primitives (BvhCache).
struct BroadPhaseCache {
  BvhCache points, triangles, edges;
};

/// Candidate point-triangle and edge-edge pairs for the step x0 -> x1 (x0 == x1: proximity at one
/// configuration): broad phase on the swept boxes, then the pair rules. Sorted. With a cache (bvh
/// broad phase) the trees of the previous call on the same P are refitted instead of built: the same
/// candidates.
inline Candidates candidate_pairs(const Primitives& P, std::span<const Vec3> x0, std::span<const Vec3> x1,
                                  double thickness, const CollisionFilter& filter = {},
                                  BroadPhase broad = BroadPhase::bvh, BroadPhaseCache* cache = nullptr) {
  const SweptBoxes B = swept_boxes(P, x0, x1, thickness);
  Candidates C;
  auto on_point_triangle = [&](int p, int t) {
    if (may_collide_point_triangle(P, filter, p, t)) C.point_triangle.emplace_back(p, t);
  };
  auto on_edge_edge = [&](int a, int b) {
    if (may_collide_edge_edge(P, filter, a, b)) C.edge_edge.emplace_back(a, b);
  };
  if (broad == BroadPhase::hash) {
    SpatialHash::query(B.points, B.triangles, on_point_triangle);
    SpatialHash::self_query(B.edges, on_edge_edge);
  } else if (cache != nullptr) {
    const Bvh& tris = cache->triangles.update(B.triangles);
    cache->points.update(B.points).query(tris, on_point_triangle);
    cache->edges.update(B.edges).self_query(on_edge_edge);
  } else {
    const Bvh points(B.points), tris(B.triangles), edges(B.edges);
    points.query(tris, on_point_triangle);
    edges.self_query(on_edge_edge);
  }
  std::sort(C.point_triangle.begin(), C.point_triangle.end());
  std::sort(C.edge_edge.begin(), C.edge_edge.end());
  return C;
}

} // namespace anydim::contact
