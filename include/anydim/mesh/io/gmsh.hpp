#pragma once
// gmsh .msh, ASCII, versions 2.2 and 4.1: nodes, 2-node lines, 3-node triangles, 4-node tets (points
// are skipped); physical tags (and $PhysicalNames) map to models and materials through a TagMap. In
// v4.1 an element's physical tags are those of its entity ($Entities); with several, the first one
// that has a rule is used. Vertices are numbered in increasing node-tag order. Higher-order or non-simplex
// elements and binary files are io_errors.
//
//   SimplicialComplex read_msh(path, const TagMap& = {});
//   void write_msh(path, const SimplicialComplex&, std::span<const Vec3> positions = {});  // v2.2
// The writer stores exported_simplices with physical = elementary tag = material + 1 (0: untagged)
// and $PhysicalNames from the material names, so read_msh(path, tag_map_for(c)) restores the tags.
#include <anydim/core/dimension.hpp>
#include <anydim/mesh/io/detail/text.hpp>
#include <anydim/mesh/io/tag_map.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <algorithm>
#include <map>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace anydim {

namespace detail {

struct MshReadState {
  TextReader& r;
  SimplicialComplex& c;
  const TagMap& tags;
  std::unordered_map<long long, int> node;  // file node tag -> vertex id
  std::map<int, std::string> physical_name; // physical tag -> name (any dimension)

  int vertex(long long tag) const {
    auto it = node.find(tag);
    if (it == node.end()) r.fail("element references unknown node ", tag);
    return it->second;
  }
  std::vector<std::pair<long long, Vec3>> pending_nodes;
  void add_node(long long tag, const Vec3& x) {
    if (!x.allFinite()) r.fail("node ", tag, " has a non-finite coordinate");
    if (!node.emplace(tag, -1).second) r.fail("node ", tag, " is defined twice");
    pending_nodes.emplace_back(tag, x);
  }
  /// At $EndNodes: vertices are numbered in increasing node-tag order (file order may differ, v4.1).
  void finish_nodes() {
    std::sort(pending_nodes.begin(), pending_nodes.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [tag, x] : pending_nodes)
      node[tag] = c.add_vertex(x);
    pending_nodes.clear();
  }
  /// Dimension of gmsh element type, or -1 for a point (skipped); fails on unsupported types.
  int dimension_of(long long type) const {
    switch (type) {
    case 15:
      return 0;
    case 1:
      return 1;
    case 2:
      return 2;
    case 4:
      return 3;
    default:
      r.fail("unsupported gmsh element type ", type,
             " (only 2-node lines (1), 3-node triangles (2), 4-node tets (4) and points (15))");
    }
  }
  /// Adds the simplex with file node tags `nodes` and tags it from the physical tags.
  void add_element(int K, const std::vector<long long>& nodes, const std::vector<int>& physicals) {
    auto fail = [&](auto&&... a) { r.fail(a...); };
    auto one = [&]<int D>(std::integral_constant<int, D>) {
      Simplex<D> s{};
      for (int i = 0; i <= D; ++i)
        s[static_cast<std::size_t>(i)] = vertex(nodes[static_cast<std::size_t>(i)]);
      for (int i = 0; i <= D; ++i)
        for (int j = 0; j < i; ++j)
          if (s[static_cast<std::size_t>(i)] == s[static_cast<std::size_t>(j)])
            r.fail(simplex_name(D), " repeats node ", nodes[static_cast<std::size_t>(i)]);
      const int id = c.add<D>(s);
      // the first physical tag with a rule wins; none -> default / untagged
      for (int p : physicals) {
        auto it = physical_name.find(p);
        const std::string name = it == physical_name.end() ? std::string() : it->second;
        if (tags.by_dim_id.count({D, p}) || tags.by_id.count(p) ||
            (!name.empty() && tags.by_name.count(name))) {
          apply_tag<D>(c, id, tags, p, name, fail);
          return;
        }
      }
      apply_tag<D>(c, id, tags, physicals.empty() ? std::nullopt : std::optional<int>(physicals.front()), "",
                   fail);
    };
    if (K >= 1 && K <= 3) with_simplex_dimension(K, one);
  }
};

inline void skip_section(TextReader& r, std::string_view name) {
  const std::string end = "$End" + std::string(name.substr(1));
  while (true) {
    r.next_nonempty(end.c_str());
    if (r.token(0) == end) return;
  }
}

inline void expect_end(TextReader& r, const char* end) {
  r.next_nonempty(end);
  if (r.token(0) != end) r.fail("expected ", end, ", found '", r.line(), "'");
}

inline void read_physical_names(MshReadState& s) {
  s.r.next_nonempty("number of physical names");
  const long long n = s.r.integer(0);
  for (long long i = 0; i < n; ++i) {
    s.r.next_nonempty("physical name");
    const int tag = static_cast<int>(s.r.integer(1));
    const auto& line = s.r.line();
    const auto a = line.find('"'), b = line.rfind('"');
    if (a == std::string::npos || b == a) s.r.fail("physical name must be quoted");
    s.physical_name[tag] = line.substr(a + 1, b - a - 1);
  }
  expect_end(s.r, "$EndPhysicalNames");
}

inline void read_v2(MshReadState& s, std::string_view section) {
  auto& r = s.r;
  if (section == "$Nodes") {
    r.next_nonempty("number of nodes");
    const long long n = r.integer(0);
    for (long long i = 0; i < n; ++i) {
      r.next_nonempty("node");
      s.add_node(r.integer(0), Vec3(r.real(1), r.real(2), r.real(3)));
    }
    expect_end(r, "$EndNodes");
    s.finish_nodes();
  } else if (section == "$Elements") {
    r.next_nonempty("number of elements");
    const long long n = r.integer(0);
    for (long long i = 0; i < n; ++i) {
      r.next_nonempty("element");
      const int K = s.dimension_of(r.integer(1));
      const auto ntags = static_cast<std::size_t>(r.integer(2));
      std::vector<int> phys;
      if (ntags >= 1 && r.integer(3) != 0) phys.push_back(static_cast<int>(r.integer(3)));
      if (K == 0) continue;
      std::vector<long long> nodes;
      for (int a = 0; a <= K; ++a)
        nodes.push_back(r.integer(3 + ntags + static_cast<std::size_t>(a)));
      if (r.size() != 3 + ntags + static_cast<std::size_t>(K) + 1) r.fail("element has extra fields");
      s.add_element(K, nodes, phys);
    }
    expect_end(r, "$EndElements");
  } else if (section == "$PhysicalNames") {
    read_physical_names(s);
  } else {
    skip_section(r, section);
  }
}

inline void read_v4(MshReadState& s, std::string_view section,
                    std::map<std::pair<int, int>, std::vector<int>>& entity_physicals) {
  auto& r = s.r;
  if (section == "$Entities") {
    r.next_nonempty("entity counts");
    const long long counts[4] = {r.integer(0), r.integer(1), r.integer(2), r.integer(3)};
    for (int dim = 0; dim < 4; ++dim)
      for (long long i = 0; i < counts[dim]; ++i) {
        r.next_nonempty("entity");
        const int tag = static_cast<int>(r.integer(0));
        const std::size_t at = dim == 0 ? 4 : 7; // point: tag x y z; others: tag + bounding box
        const auto np = static_cast<std::size_t>(r.integer(at));
        auto& ph = entity_physicals[{dim, tag}];
        for (std::size_t k = 0; k < np; ++k)
          ph.push_back(static_cast<int>(r.integer(at + 1 + k)));
      }
    expect_end(r, "$EndEntities");
  } else if (section == "$Nodes") {
    r.next_nonempty("node block header");
    const long long blocks = r.integer(0);
    for (long long b = 0; b < blocks; ++b) {
      r.next_nonempty("node entity block");
      const bool parametric = r.integer(2) != 0;
      const long long n = r.integer(3);
      std::vector<long long> tags_in_block;
      for (long long i = 0; i < n; ++i) {
        r.next_nonempty("node tag");
        tags_in_block.push_back(r.integer(0));
      }
      for (long long i = 0; i < n; ++i) {
        r.next_nonempty("node coordinates");
        if (!parametric && r.size() != 3) r.fail("expected 3 node coordinates, found ", r.size(), " fields");
        s.add_node(tags_in_block[static_cast<std::size_t>(i)], Vec3(r.real(0), r.real(1), r.real(2)));
      }
    }
    expect_end(r, "$EndNodes");
    s.finish_nodes();
  } else if (section == "$Elements") {
    r.next_nonempty("element block header");
    const long long blocks = r.integer(0);
    for (long long b = 0; b < blocks; ++b) {
      r.next_nonempty("element entity block");
      const int edim = static_cast<int>(r.integer(0)), etag = static_cast<int>(r.integer(1));
      const int K = s.dimension_of(r.integer(2));
      if (K != 0 && K != edim) r.fail("element type of dimension ", K, " in an entity of dimension ", edim);
      const long long n = r.integer(3);
      auto it = entity_physicals.find({edim, etag});
      const std::vector<int> phys = it == entity_physicals.end() ? std::vector<int>{} : it->second;
      for (long long i = 0; i < n; ++i) {
        r.next_nonempty("element");
        if (K == 0) continue;
        if (r.size() != static_cast<std::size_t>(K) + 2)
          r.fail("expected ", K + 2, " fields (tag and nodes)");
        std::vector<long long> nodes;
        for (int a = 0; a <= K; ++a)
          nodes.push_back(r.integer(1 + static_cast<std::size_t>(a)));
        s.add_element(K, nodes, phys);
      }
    }
    expect_end(r, "$EndElements");
  } else if (section == "$PhysicalNames") {
    read_physical_names(s);
  } else {
    skip_section(r, section);
  }
}

} // namespace detail

/// Reads a gmsh ASCII mesh (format 2.2 or 4.1).
inline SimplicialComplex read_msh(const std::string& path, const TagMap& tags = {}) {
  detail::TextReader r(path);
  SimplicialComplex c;
  detail::install_materials(c, tags);
  detail::MshReadState s{r, c, tags, {}, {}, {}};
  r.next_nonempty("$MeshFormat");
  if (r.token(0) != "$MeshFormat") r.fail("not a gmsh file: expected $MeshFormat, found '", r.line(), "'");
  r.next_nonempty("format version");
  const std::string version(r.token(0));
  if (r.integer(1) != 0) r.fail("binary gmsh files are not supported (file-type ", r.token(1), ")");
  const bool v2 = version.starts_with("2.");
  if (!v2 && version != "4.1") r.fail("unsupported gmsh format version ", version, " (2.x and 4.1 are read)");
  detail::expect_end(r, "$EndMeshFormat");
  std::map<std::pair<int, int>, std::vector<int>> entity_physicals;
  // gmsh writes $PhysicalNames before $Entities/$Elements, but the format does not require it:
  // a first pass collects the names so that either order works.
  {
    detail::TextReader pre(path);
    detail::MshReadState ps{pre, c, tags, {}, {}, {}};
    while (pre.next())
      if (pre.size() && pre.token(0) == "$PhysicalNames") {
        detail::read_physical_names(ps);
        break;
      }
    s.physical_name = ps.physical_name;
  }
  while (r.next()) {
    if (r.size() == 0) continue;
    const std::string section(r.token(0));
    if (section.empty() || section[0] != '$') r.fail("expected a section ($Name), found '", r.line(), "'");
    if (section == "$PhysicalNames") {
      detail::skip_section(r, section);
      continue;
    }
    if (v2)
      detail::read_v2(s, section);
    else
      detail::read_v4(s, section, entity_physicals);
  }
  return c;
}

/// Writes c as gmsh ASCII 2.2 (positions: c's rest positions unless given).
inline void write_msh(const std::string& path, const SimplicialComplex& c,
                      std::span<const Vec3> positions = {}) {
  std::vector<Vec3> storage;
  const auto& x = detail::checked_positions(c, positions, storage, path);
  detail::TextWriter w(path);
  auto& o = w.stream();
  o << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  std::set<std::pair<int, int>> used; // (dimension, material)
  const auto e1 = exported_simplices<1>(c), e2 = exported_simplices<2>(c), e3 = exported_simplices<3>(c);
  for (int e : e1)
    if (c.is_tagged<1>(e)) used.insert({1, c.material<1>(e)});
  for (int t : e2)
    if (c.is_tagged<2>(t)) used.insert({2, c.material<2>(t)});
  for (int t : e3)
    if (c.is_tagged<3>(t)) used.insert({3, c.material<3>(t)});
  if (!used.empty()) {
    o << "$PhysicalNames\n" << used.size() << '\n';
    for (auto [d, m] : used) {
      const std::string name = m < c.material_count() && !c.material_at(m).name.empty()
                                   ? c.material_at(m).name
                                   : material_label(m);
      o << d << ' ' << m + 1 << " \"" << name << "\"\n";
    }
    o << "$EndPhysicalNames\n";
  }
  o << "$Nodes\n" << x.size() << '\n';
  for (std::size_t v = 0; v < x.size(); ++v)
    o << v + 1 << ' ' << x[v][0] << ' ' << x[v][1] << ' ' << x[v][2] << '\n';
  o << "$EndNodes\n$Elements\n" << e1.size() + e2.size() + e3.size() << '\n';
  long long n = 0;
  auto write = [&]<int K>(const std::vector<int>& ids, std::integral_constant<int, K>) {
    constexpr int type = K == 1 ? 1 : K == 2 ? 2 : 4;
    for (int id : ids) {
      const int phys = c.material<K>(id) + 1;
      o << ++n << ' ' << type << " 2 " << phys << ' ' << phys;
      for (int v : c.simplex<K>(id))
        o << ' ' << v + 1;
      o << '\n';
    }
  };
  write(e1, std::integral_constant<int, 1>{});
  write(e2, std::integral_constant<int, 2>{});
  write(e3, std::integral_constant<int, 3>{});
  o << "$EndElements\n";
  w.close();
}

} // namespace anydim
