#pragma once
// TetGen .node / .ele / .face (/ .edge) ASCII files. `#` starts a comment; node numbering may start at
// 0 or 1 (the first node's number decides). Tags: the first .ele attribute (the region attribute,
// rounded to an integer) of a tet, and the boundary marker of a .face / .edge entry, are looked up in
// the TagMap for dimension 3, 2, 1 respectively (use TagMap::by_dim_id to keep them apart).
// Only 4-node tets are read (-o2 output is an io_error). Tets are kept in file order; validate_mesh
// reports any with negative orientation (pass orient_tets = true to flip them instead).
//
//   SimplicialComplex read_tetgen(base, const TagMap& = {}, bool orient_tets = false);  // base.node ...
//   void write_tetgen(base, const SimplicialComplex&);  // attribute / marker = material + 1, 0 untagged
#include <anydim/mesh/io/detail/text.hpp>
#include <anydim/mesh/io/tag_map.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace anydim {

namespace detail {
/// Reads base.<ext> listing K-simplices (.ele: K = 3 with attributes, .face / .edge: markers).
template <int K>
void read_tetgen_simplices(SimplicialComplex& c, const std::string& path, const TagMap& tags, int base,
                           bool orient) {
  TextReader r(path);
  r.next_nonempty("header", '#');
  const long long n = r.integer(0);
  std::size_t extra_attrs = 0;
  bool marker = false;
  if constexpr (K == 3) {
    const long long per = r.size() > 1 ? r.integer(1) : 4;
    if (per != 4) r.fail("only 4-node tetrahedra are supported (found ", per, " nodes per tet)");
    extra_attrs = r.size() > 2 ? static_cast<std::size_t>(r.integer(2)) : 0;
  } else {
    marker = r.size() > 1 && r.integer(1) != 0;
  }
  auto fail = [&](auto&&... a) { r.fail(a...); };
  for (long long i = 0; i < n; ++i) {
    r.next_nonempty(simplex_name(K), '#');
    Simplex<K> s{};
    for (int a = 0; a <= K; ++a) {
      const long long v = r.integer(1 + static_cast<std::size_t>(a)) - base;
      if (v < 0 || v >= c.vertex_count())
        r.fail("node ", v + base, " out of range (nodes ", base, " .. ", c.vertex_count() - 1 + base, ")");
      s[static_cast<std::size_t>(a)] = static_cast<int>(v);
    }
    for (int a = 0; a <= K; ++a)
      for (int b = 0; b < a; ++b)
        if (s[static_cast<std::size_t>(a)] == s[static_cast<std::size_t>(b)])
          r.fail(simplex_name(K), " repeats node ", s[static_cast<std::size_t>(a)] + base);
    if constexpr (K == 3) {
      if (orient) {
        Eigen::Matrix3d E;
        for (int a = 0; a < 3; ++a)
          E.col(a) = c.position(s[static_cast<std::size_t>(a) + 1]) - c.position(s[0]);
        if (E.determinant() < 0) std::swap(s[2], s[3]);
      }
    }
    const int id = c.add<K>(s);
    std::optional<int> tag;
    const std::size_t at = static_cast<std::size_t>(K) + 2;
    if (K == 3 && extra_attrs > 0) tag = static_cast<int>(std::lround(r.real(at)));
    if (K != 3 && marker && r.size() > at) tag = static_cast<int>(r.integer(at));
    if (tag)
      apply_tag<K>(c, id, tags, tag, "", fail);
    else
      apply_tag<K>(c, id, tags, std::nullopt, "", fail);
  }
}
} // namespace detail

/// Reads base.node and base.ele, and base.face / base.edge when they exist.
inline SimplicialComplex read_tetgen(const std::string& base, const TagMap& tags = {},
                                     bool orient_tets = false) {
  SimplicialComplex c;
  detail::install_materials(c, tags);
  int first = 0;
  {
    detail::TextReader r(base + ".node");
    r.next_nonempty("header", '#');
    const long long n = r.integer(0);
    if (r.size() > 1 && r.integer(1) != 3)
      r.fail("only 3D .node files are supported (dimension ", r.token(1), ")");
    for (long long i = 0; i < n; ++i) {
      r.next_nonempty("node", '#');
      const long long id = r.integer(0);
      if (i == 0) {
        first = static_cast<int>(id);
        if (first != 0 && first != 1) r.fail("node numbering must start at 0 or 1 (starts at ", first, ")");
      }
      if (id != first + i) r.fail("node numbers must be consecutive: expected ", first + i, ", found ", id);
      const Vec3 x(r.real(1), r.real(2), r.real(3));
      if (!x.allFinite()) r.fail("node ", id, " has a non-finite coordinate");
      c.add_vertex(x);
    }
  }
  detail::read_tetgen_simplices<3>(c, base + ".ele", tags, first, orient_tets);
  if (std::filesystem::exists(base + ".face"))
    detail::read_tetgen_simplices<2>(c, base + ".face", tags, first, false);
  if (std::filesystem::exists(base + ".edge"))
    detail::read_tetgen_simplices<1>(c, base + ".edge", tags, first, false);
  return c;
}

/// Writes base.node, base.ele (region attribute = material + 1), and base.face / base.edge with the
/// exported triangles / edges (marker = material + 1), numbering from 0.
inline void write_tetgen(const std::string& base, const SimplicialComplex& c) {
  {
    detail::TextWriter w(base + ".node");
    auto& o = w.stream();
    o << c.vertex_count() << " 3 0 0\n";
    for (int v = 0; v < c.vertex_count(); ++v)
      o << v << ' ' << c.position(v)[0] << ' ' << c.position(v)[1] << ' ' << c.position(v)[2] << '\n';
    w.close();
  }
  auto write = [&]<int K>(const std::string& path, const std::vector<int>& ids,
                          std::integral_constant<int, K>) {
    detail::TextWriter w(path);
    auto& o = w.stream();
    o << ids.size() << (K == 3 ? " 4 1\n" : " 1\n");
    int n = 0;
    for (int id : ids) {
      o << n++;
      for (int v : c.simplex<K>(id))
        o << ' ' << v;
      o << ' ' << c.material<K>(id) + 1 << '\n';
    }
    w.close();
  };
  std::vector<int> tets(static_cast<std::size_t>(c.count<3>()));
  for (int t = 0; t < c.count<3>(); ++t)
    tets[static_cast<std::size_t>(t)] = t;
  write(base + ".ele", tets, std::integral_constant<int, 3>{});
  write(base + ".face", exported_simplices<2>(c), std::integral_constant<int, 2>{});
  write(base + ".edge", exported_simplices<1>(c), std::integral_constant<int, 1>{});
}

} // namespace anydim
