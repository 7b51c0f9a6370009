#pragma once
// Wavefront OBJ: `v` vertices, `f` faces (polygons fan-triangulated from their first corner, so
// non-convex polygons need pre-triangulation), `l` polylines as rod edges; `usemtl` (or, without it,
// `g` / `o`) names select tag rules (tag_map.hpp). Index forms a, a/b, a//c, a/b/c and negative
// (relative) indices are accepted. Errors: io_error "file:line: what".
//
//   SimplicialComplex read_obj(path, const TagMap& = {});
//   void write_obj(path, const SimplicialComplex&, std::span<const Vec3> positions = {});
// The writer stores exported_simplices (tagged or maximal triangles and edges; tets cannot be stored
// in OBJ -- write their boundary with extract_simplices if needed) grouped by `usemtl material_label(m)`,
// so read_obj(path, tag_map_for(c)) restores connectivity and tags.
#include <anydim/mesh/io/detail/text.hpp>
#include <anydim/mesh/io/tag_map.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <map>
#include <span>
#include <string>
#include <vector>

namespace anydim {

inline SimplicialComplex read_obj(const std::string& path, const TagMap& tags = {}) {
  detail::TextReader r(path);
  SimplicialComplex c;
  detail::install_materials(c, tags);
  struct Pending {
    int K;
    std::vector<int> v; // 0-based, may be >= current vertex count until the end
    int line;
    std::string name;
  };
  std::vector<Pending> pending;
  std::string mtl, group;
  auto index = [&](std::size_t i) {
    const auto t = r.token(i);
    const auto slash = t.find('/');
    const std::string_view head = t.substr(0, slash);
    long long v = 0;
    const auto res = std::from_chars(head.data(), head.data() + head.size(), v);
    if (res.ec != std::errc() || res.ptr != head.data() + head.size() || v == 0)
      r.fail("bad vertex index '", t, "'");
    return static_cast<int>(v > 0 ? v - 1 : c.vertex_count() + v); // negative: relative to the end
  };
  while (r.next('#')) {
    if (r.size() == 0) continue;
    const auto key = r.token(0);
    if (key == "v") {
      if (r.size() < 4) r.fail("vertex needs 3 coordinates");
      const Vec3 x(r.real(1), r.real(2), r.real(3));
      if (!x.allFinite()) r.fail("non-finite vertex coordinate");
      c.add_vertex(x);
    } else if (key == "f" || key == "l") {
      const int K = key == "f" ? 2 : 1;
      if (static_cast<int>(r.size()) < K + 2)
        r.fail(key == "f" ? "face needs at least 3 vertices" : "line needs at least 2 vertices");
      Pending p{K, {}, r.line_number(), mtl.empty() ? group : mtl};
      for (std::size_t i = 1; i < r.size(); ++i)
        p.v.push_back(index(i));
      pending.push_back(std::move(p));
    } else if (key == "usemtl") {
      mtl = r.size() > 1 ? std::string(r.token(1)) : "";
    } else if (key == "g" || key == "o") {
      group = r.size() > 1 ? std::string(r.token(1)) : "";
    } // vt, vn, vp, s, mtllib, ...: not geometry of the complex
  }
  for (const auto& p : pending) {
    auto fail = [&](auto&&... a) { raise<io_error>(path, ":", p.line, ": ", a...); };
    for (int v : p.v)
      if (v < 0 || v >= c.vertex_count())
        fail("vertex index ", v + 1, " out of range (", c.vertex_count(), " vertices)");
    auto checked = [&]<std::size_t N>(std::array<int, N> s) {
      constexpr int K = static_cast<int>(N) - 1;
      for (int i = 0; i <= K; ++i)
        for (int j = 0; j < i; ++j)
          if (s[static_cast<std::size_t>(i)] == s[static_cast<std::size_t>(j)])
            fail(simplex_name(K), " repeats vertex ", s[static_cast<std::size_t>(i)] + 1);
      const int id = c.add<K>(s);
      detail::apply_tag<K>(c, id, tags, std::nullopt, p.name, fail);
    };
    if (p.K == 2)
      for (std::size_t i = 1; i + 1 < p.v.size(); ++i)
        checked(Triangle{p.v[0], p.v[i], p.v[i + 1]});
    else
      for (std::size_t i = 0; i + 1 < p.v.size(); ++i)
        checked(Edge{p.v[i], p.v[i + 1]});
  }
  return c;
}

/// Writes the exported triangles and edges of c (positions: c's rest positions unless given).
inline void write_obj(const std::string& path, const SimplicialComplex& c,
                      std::span<const Vec3> positions = {}) {
  std::vector<Vec3> storage;
  const auto& x = detail::checked_positions(c, positions, storage, path);
  detail::TextWriter w(path);
  auto& o = w.stream();
  o << "# anydim SimplicialComplex: " << c.vertex_count() << " vertices, " << c.count<1>() << " edges, "
    << c.count<2>() << " triangles, " << c.count<3>() << " tets\n";
  for (int m = 0; m < c.material_count(); ++m)
    o << "# " << material_label(m) << " = '" << c.material_at(m).name << "'\n";
  for (const auto& p : x)
    o << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  std::map<int, std::pair<std::vector<int>, std::vector<int>>> groups; // material -> (triangles, edges)
  for (int t : exported_simplices<2>(c))
    groups[c.material<2>(t)].first.push_back(t);
  for (int e : exported_simplices<1>(c))
    groups[c.material<1>(e)].second.push_back(e);
  for (const auto& [m, g] : groups) {
    o << "usemtl " << material_label(m) << '\n';
    for (int t : g.first) {
      const auto& s = c.simplex<2>(t);
      o << "f " << s[0] + 1 << ' ' << s[1] + 1 << ' ' << s[2] + 1 << '\n';
    }
    for (int e : g.second) {
      const auto& s = c.simplex<1>(e);
      o << "l " << s[0] + 1 << ' ' << s[1] + 1 << '\n';
    }
  }
  w.close();
}

} // namespace anydim
