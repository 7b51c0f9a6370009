#pragma once
// Vertex selections of a scene file: which vertices a tag, a fixed set, a script or a connection
// override applies to. A selection is an object whose criteria are intersected (every key narrows):
//
//   "mesh": "name" | ["a", "b"]              vertices of these "meshes" entries (merged ids)
//   "box": {"min": [x,y,z], "max": [x,y,z]}  inside the closed box (widened by `tolerance`)
//   "sphere": {"centre": [x,y,z], "radius": r}
//   "plane": {"point": [x,y,z], "normal": [x,y,z]}   on the normal's side: (x - p) . n >= -tolerance
//                                            (a list of planes: on every one's side)
//   "vertices": [i, j, ...]                  these ids (each checked against the vertex count)
//   "nearest": [x,y,z]                       the one vertex nearest to the point (of those selected
//                                            by the other keys)
//   "extreme": [dx,dy,dz]                    the vertices with the largest x . d (within tolerance)
//   "line": {"point": [x,y,z], "direction": [x,y,z]}   within `tolerance` of the infinite line
//   "on_boundary": true | false              vertices on (off) the boundary: boundary edges of the
//                                            triangles, boundary triangles of the tets
//   "helix": {"axis_point": [x,y,z], "axis": [x,y,z], "rise": r, "through": [x,y,z],
//             "tolerance_degrees": t}     vertices on the helix about the axis that passes through
//                                            the point `through` and climbs r per turn (r > 0: right-
//                                            handed about the axis), angle within t (default 1e-6)
//   "tolerance": t                           metres, default 1e-9 (box, plane, sphere, line, extreme)
//
// Every position is the rest (merged, transformed) position. A selection that selects nothing is a
// scene_error at its JSON pointer: a typo in a box must not silently pin nothing.
// Requires anydim::json (ANYDIM_HAS_JSON).
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>
#include <anydim/scene/json_node.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#if defined(ANYDIM_HAS_JSON)
namespace anydim {

/// The scene's meshes welded into one: the mesh, and per "meshes" entry its name ("name", default
/// "mesh<i>") and the merged ids of its vertices (selections by mesh use them).
struct SceneMeshes {
  SimplicialComplex mesh;
  std::vector<std::string> names;
  std::vector<std::vector<int>> vertices;

  /// Index of the entry called `name`, or -1.
  [[nodiscard]] int find(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    return -1;
  }
};

/// The vertices a selection object selects, ascending (see the header comment).
inline std::vector<int> read_selection(const JsonNode& n, const SceneMeshes& m) {
  n.require_object();
  const SimplicialComplex& c = m.mesh;
  const int nv = c.vertex_count();
  std::vector<char> in(static_cast<std::size_t>(nv), 1);
  const double tol = n.optional("tolerance") ? n["tolerance"].non_negative() : 1e-9;
  auto keep = [&](auto&& pred) {
    for (int v = 0; v < nv; ++v)
      if (in[static_cast<std::size_t>(v)] && !pred(v)) in[static_cast<std::size_t>(v)] = 0;
  };
  if (auto s = n.optional("mesh")) {
    std::vector<char> of(static_cast<std::size_t>(nv), 0);
    auto add = [&](const JsonNode& name) {
      const int i = m.find(name.string());
      if (i < 0) name.fail("no mesh named \"" + name.string() + "\"");
      for (int v : m.vertices[static_cast<std::size_t>(i)])
        of[static_cast<std::size_t>(v)] = 1;
    };
    if (s->json().is_array()) {
      for (const JsonNode& e : s->elements())
        add(e);
    } else {
      add(*s);
    }
    keep([&](int v) { return of[static_cast<std::size_t>(v)] != 0; });
  }
  if (auto b = n.optional("box")) {
    const Vec3 lo = (*b)["min"].vec3(), hi = (*b)["max"].vec3();
    for (int a = 0; a < 3; ++a)
      if (!(hi[a] >= lo[a])) (*b)["max"].at(static_cast<std::size_t>(a)).fail("must be >= min");
    b->finish();
    keep([&](int v) {
      const Vec3 x = c.position(v);
      return ((x.array() >= lo.array() - tol) && (x.array() <= hi.array() + tol)).all();
    });
  }
  if (auto s = n.optional("sphere")) {
    const Vec3 o = (*s)["centre"].vec3();
    const double r = (*s)["radius"].positive();
    s->finish();
    keep([&](int v) { return (c.position(v) - o).norm() <= r + tol; });
  }
  if (auto ps = n.optional("plane")) { // one plane or a list (their sides intersected)
    const auto one = [&](const JsonNode& p) {
      const Vec3 o = p["point"].vec3(), d = p["normal"].vec3();
      if (!(d.norm() > 0)) p["normal"].fail("must be a non-zero vector");
      p.finish();
      const Vec3 u = d.normalized();
      keep([&](int v) { return (c.position(v) - o).dot(u) >= -tol; });
    };
    if (ps->json().is_array()) {
      for (const JsonNode& p : ps->elements())
        one(p);
    } else {
      one(*ps);
    }
  }
  if (auto l = n.optional("line")) {
    const Vec3 o = (*l)["point"].vec3(), d = (*l)["direction"].vec3();
    if (!(d.norm() > 0)) (*l)["direction"].fail("must be a non-zero vector");
    l->finish();
    const Vec3 u = d.normalized();
    keep([&](int v) {
      const Vec3 x = c.position(v) - o;
      return (x - x.dot(u) * u).norm() <= tol;
    });
  }
  if (auto b = n.optional("on_boundary")) {
    const bool want = b->boolean();
    std::vector<char> on(static_cast<std::size_t>(nv), 0);
    for (int e : boundary_faces<2>(c))
      for (int v : c.simplex<1>(e))
        on[static_cast<std::size_t>(v)] = 1;
    for (int f : boundary_faces<3>(c))
      for (int v : c.simplex<2>(f))
        on[static_cast<std::size_t>(v)] = 1;
    keep([&](int v) { return (on[static_cast<std::size_t>(v)] != 0) == want; });
  }
  if (auto h = n.optional("helix")) {
    const Vec3 o = (*h)["axis_point"].vec3(), d = (*h)["axis"].vec3();
    if (!(d.norm() > 0)) (*h)["axis"].fail("must be a non-zero vector");
    const double rise = (*h)["rise"].number();
    if (!(std::abs(rise) > 0)) (*h)["rise"].fail("must be non-zero");
    const Vec3 through = (*h)["through"].vec3();
    const double t = h->optional("tolerance_degrees") ? (*h)["tolerance_degrees"].positive() : 1e-6;
    h->finish();
    const Vec3 a = d.normalized(), u = a.unitOrthogonal(), w = a.cross(u);
    auto phase = [&](const Vec3& p) { // angle about the axis minus the helix's climb, degrees
      const Vec3 x = p - o;
      return std::atan2(x.dot(w), x.dot(u)) * 180.0 / std::numbers::pi - 360.0 * x.dot(a) / rise;
    };
    const double p0 = phase(through);
    keep([&](int v) {
      double e = phase(c.position(v)) - p0;
      e -= 360.0 * std::round(e / 360.0);
      return std::abs(e) <= t;
    });
  }
  if (auto l = n.optional("vertices")) {
    std::vector<char> of(static_cast<std::size_t>(nv), 0);
    for (const JsonNode& e : l->elements())
      of[static_cast<std::size_t>(e.integer(0, nv - 1))] = 1;
    keep([&](int v) { return of[static_cast<std::size_t>(v)] != 0; });
  }
  if (auto d = n.optional("extreme")) {
    const Vec3 dir = d->vec3();
    if (!(dir.norm() > 0)) d->fail("must be a non-zero direction");
    const Vec3 u = dir.normalized();
    double best = -std::numeric_limits<double>::infinity();
    for (int v = 0; v < nv; ++v)
      if (in[static_cast<std::size_t>(v)]) best = std::max(best, c.position(v).dot(u));
    keep([&](int v) { return c.position(v).dot(u) >= best - tol; });
  }
  if (auto p = n.optional("nearest")) {
    const Vec3 x = p->vec3();
    int best = -1;
    for (int v = 0; v < nv; ++v)
      if (in[static_cast<std::size_t>(v)] &&
          (best < 0 || (c.position(v) - x).squaredNorm() < (c.position(best) - x).squaredNorm()))
        best = v;
    keep([&](int v) { return v == best; });
  }
  n.finish();
  std::vector<int> out;
  for (int v = 0; v < nv; ++v)
    if (in[static_cast<std::size_t>(v)]) out.push_back(v);
  if (out.empty()) n.fail("selects no vertex");
  return out;
}

/// A list of selections (an array) or one selection (an object), united.
inline std::vector<int> read_selections(const JsonNode& n, const SceneMeshes& m) {
  if (!n.json().is_array()) return read_selection(n, m);
  std::vector<int> out;
  for (const JsonNode& e : n.elements()) {
    const auto s = read_selection(e, m);
    out.insert(out.end(), s.begin(), s.end());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) n.fail("selects no vertex");
  return out;
}

} // namespace anydim
#endif // ANYDIM_HAS_JSON
