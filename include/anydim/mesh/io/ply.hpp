#pragma once
// Stanford PLY, ASCII. Meshes: `vertex` (x y z), `face` (vertex_indices list, polygons fan-
// triangulated) and `edge` (vertex1 vertex2) elements, each face/edge with an int `tag` = material + 1
// (0 untagged) that read_ply maps through a TagMap (tag_map_for(c) reads back what write_ply wrote).
// Point clouds (particles): write_ply_points with optional RGB colours and named scalar properties.
//
//   void write_ply(path, const SimplicialComplex&, std::span<const Vec3> positions = {});
//   SimplicialComplex read_ply(path, const TagMap& = {});
//   void write_ply_points(path, std::span<const Vec3> points, const PlyPointAttributes& = {});
#include <anydim/mesh/io/detail/text.hpp>
#include <anydim/mesh/io/tag_map.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace anydim {

inline void write_ply(const std::string& path, const SimplicialComplex& c,
                      std::span<const Vec3> positions = {}) {
  std::vector<Vec3> storage;
  const auto& x = detail::checked_positions(c, positions, storage, path);
  const auto e1 = exported_simplices<1>(c), e2 = exported_simplices<2>(c);
  detail::TextWriter w(path);
  auto& o = w.stream();
  o << "ply\nformat ascii 1.0\ncomment anydim SimplicialComplex (tag = material + 1, 0 untagged)\n"
    << "element vertex " << x.size() << "\nproperty double x\nproperty double y\nproperty double z\n"
    << "element face " << e2.size() << "\nproperty list uchar int vertex_indices\nproperty int tag\n"
    << "element edge " << e1.size()
    << "\nproperty int vertex1\nproperty int vertex2\nproperty int tag\nend_header\n";
  for (const auto& p : x)
    o << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (int t : e2) {
    const auto& s = c.simplex<2>(t);
    o << "3 " << s[0] << ' ' << s[1] << ' ' << s[2] << ' ' << c.material<2>(t) + 1 << '\n';
  }
  for (int e : e1) {
    const auto& s = c.simplex<1>(e);
    o << s[0] << ' ' << s[1] << ' ' << c.material<1>(e) + 1 << '\n';
  }
  w.close();
}

inline SimplicialComplex read_ply(const std::string& path, const TagMap& tags = {}) {
  detail::TextReader r(path);
  SimplicialComplex c;
  detail::install_materials(c, tags);
  r.next_nonempty("ply");
  if (r.token(0) != "ply") r.fail("not a PLY file (first line must be 'ply')");
  struct Element {
    std::string name;
    long long count;
    std::vector<std::pair<std::string, bool>> props; // name, is list
  };
  std::vector<Element> elements;
  while (true) {
    r.next_nonempty("end_header");
    const auto k = r.token(0);
    if (k == "end_header") break;
    if (k == "format") {
      if (r.token(1) != "ascii") r.fail("only ASCII PLY is supported (format ", r.token(1), ")");
    } else if (k == "element") {
      elements.push_back({std::string(r.token(1)), r.integer(2), {}});
    } else if (k == "property") {
      if (elements.empty()) r.fail("property before any element");
      const bool list = r.token(1) == "list";
      elements.back().props.emplace_back(std::string(r.token(list ? 4 : 2)), list);
    } else if (k != "comment" && k != "obj_info") {
      r.fail("unknown header keyword '", k, "'");
    }
  }
  for (const auto& el : elements) {
    auto index_of = [&](const std::string& n) {
      for (std::size_t i = 0; i < el.props.size(); ++i)
        if (el.props[i].first == n) return static_cast<int>(i);
      return -1;
    };
    for (long long i = 0; i < el.count; ++i) {
      r.next_nonempty(el.name.c_str());
      // split the line into per-property fields (a list property takes 1 + n tokens)
      std::vector<std::pair<std::size_t, std::size_t>> field; // first token, token count
      std::size_t t = 0;
      for (const auto& pr : el.props) {
        const std::size_t n = pr.second ? 1 + static_cast<std::size_t>(r.integer(t)) : 1;
        field.emplace_back(t, n);
        t += n;
      }
      if (t != r.size()) r.fail(el.name, " has ", r.size(), " fields, the header declares ", t);
      auto fail = [&](auto&&... a) { r.fail(a...); };
      auto vertex = [&](std::size_t tok) {
        const long long v = r.integer(tok);
        if (v < 0 || v >= c.vertex_count())
          r.fail("vertex index ", v, " out of range (", c.vertex_count(), " vertices)");
        return static_cast<int>(v);
      };
      const int tp = index_of("tag");
      const std::optional<int> tag =
          tp >= 0 ? std::optional<int>(static_cast<int>(r.integer(field[static_cast<std::size_t>(tp)].first)))
                  : std::nullopt;
      auto add = [&]<std::size_t N>(std::array<int, N> s) {
        constexpr int K = static_cast<int>(N) - 1;
        for (int a = 0; a <= K; ++a)
          for (int b = 0; b < a; ++b)
            if (s[static_cast<std::size_t>(a)] == s[static_cast<std::size_t>(b)])
              r.fail(simplex_name(K), " repeats vertex ", s[static_cast<std::size_t>(a)]);
        const int id = c.add<K>(s);
        detail::apply_tag<K>(c, id, tags, tag, "", fail);
      };
      if (el.name == "vertex") {
        const int px = index_of("x"), py = index_of("y"), pz = index_of("z");
        if (px < 0 || py < 0 || pz < 0) r.fail("vertex element needs x, y, z properties");
        const Vec3 x(r.real(field[static_cast<std::size_t>(px)].first),
                     r.real(field[static_cast<std::size_t>(py)].first),
                     r.real(field[static_cast<std::size_t>(pz)].first));
        if (!x.allFinite()) r.fail("non-finite vertex coordinate");
        c.add_vertex(x);
      } else if (el.name == "face") {
        int pl = index_of("vertex_indices");
        if (pl < 0) pl = index_of("vertex_index");
        if (pl < 0) r.fail("face element needs a vertex_indices list");
        const auto [f0, n] = field[static_cast<std::size_t>(pl)];
        if (n < 4) r.fail("face needs at least 3 vertices");
        for (std::size_t k = 2; k + 1 < n; ++k)
          add(Triangle{vertex(f0 + 1), vertex(f0 + k), vertex(f0 + k + 1)});
      } else if (el.name == "edge") {
        const int a = index_of("vertex1"), b = index_of("vertex2");
        if (a < 0 || b < 0) r.fail("edge element needs vertex1 and vertex2");
        add(Edge{vertex(field[static_cast<std::size_t>(a)].first),
                 vertex(field[static_cast<std::size_t>(b)].first)});
      } // other elements: skipped
    }
  }
  return c;
}

/// Optional per-point attributes of write_ply_points (each empty or one entry per point).
struct PlyPointAttributes {
  std::span<const Vec3> colors{}; // RGB in [0, 1], written as uchar red green blue
  std::vector<std::pair<std::string, std::span<const double>>> scalars{}; // written as double properties
};

/// Writes a point cloud (e.g. fluid particles) as ASCII PLY.
inline void write_ply_points(const std::string& path, std::span<const Vec3> points,
                             const PlyPointAttributes& a = {}) {
  if (!a.colors.empty() && a.colors.size() != points.size())
    raise<io_error>(path, ": ", a.colors.size(), " colors for ", points.size(), " points");
  for (const auto& [name, v] : a.scalars) {
    if (v.size() != points.size())
      raise<io_error>(path, ": scalar '", name, "' has ", v.size(), " values for ", points.size(), " points");
    if (name.empty() || name.find_first_of(" \t\n") != std::string::npos)
      raise<io_error>(path, ": scalar property name '", name, "' must be one word");
  }
  detail::TextWriter w(path);
  auto& o = w.stream();
  o << "ply\nformat ascii 1.0\nelement vertex " << points.size()
    << "\nproperty double x\nproperty double y\nproperty double z\n";
  if (!a.colors.empty()) o << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& s : a.scalars)
    o << "property double " << s.first << '\n';
  o << "end_header\n";
  auto byte = [](double v) {
    return static_cast<int>(std::lround(255 * std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0)));
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    o << points[i][0] << ' ' << points[i][1] << ' ' << points[i][2];
    if (!a.colors.empty())
      o << ' ' << byte(a.colors[i][0]) << ' ' << byte(a.colors[i][1]) << ' ' << byte(a.colors[i][2]);
    for (const auto& s : a.scalars)
      o << ' ' << s.second[i];
    o << '\n';
  }
  w.close();
}

} // namespace anydim
