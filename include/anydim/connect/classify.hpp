#pragma once
// Automatic classification of the connections of a tagged, conforming, possibly non-manifold
// simplicial mesh (thesis ch. 2, Fig. 2.1 / 2.2, §5 intro; docs/design.md §1.7).
//
// Components. The tagged simplices of each model split into components:
//   rods    tagged edges joined at vertices with exactly two tagged rod edges of the same material
//           (a junction of valence 3+, or a change of material, ends a chain: DER joints live inside
//           chains, junctions are rod-rod point connections);
//   shells  tagged triangles joined across edges with exactly two tagged triangles (a non-manifold
//           edge separates the sheets that meet there: shell-shell curve connections);
//   solids  tagged tets joined across shared triangles.
// Connections. Components meet only through shared simplices (a conforming mesh):
//   surface  a shell triangle that is a face of a solid's tet: "nothing extra -- the shared
//            simplices carry both models" (§5.3); listed, no energy;
//   curve    an edge shared by components that share no triangle through it: a rod embedded in a
//            shell (boundary or interior) or solid, shell-solid, solid-solid, shell-shell at a
//            non-manifold edge; one connection per connected curve of shared edges;
//   point    a vertex shared by components that share no edge through it: rod-shell, rod-solid,
//            shell-shell, shell-solid, solid-solid and rod-rod junctions of any valence.
// Higher valence is handled by stacking pairwise connections (§2): at each shared simplex the
// components are grouped (those already joined through a higher shared simplex form one group), and
// the group of the hub -- the highest-dimensional, then lowest-numbered component -- is connected
// pairwise to every other group (a star: n groups, n - 1 connections).
// Rod junctions on a host (ClassifyOptions::rod_junctions): by the star rule, rods that meet at a
// vertex of a shell or solid they are embedded in join only through it (RodJunctions::through_host, the
// default), so two pieces of one rib split by a stretcher's joint are hinged by the cloth alone. With
// RodJunctions::direct the rods at a vertex are also stacked among themselves (a rod-rod star, hub the
// lowest-numbered rod) and count as one group in the vertex's star: an umbrella's rib stays one
// bending-stiff member through the triple joint while it stays embedded in the canopy.
//
// Settings. Each connection carries ConnectionSettings (stiffnesses, rest angle, disabled modes,
// hard); unset values take the builder's defaults. connect/classify_json.hpp converts the list to and
// from JSON (to_json / apply_settings, with nlohmann_json), so a scene file can tag connections by
// id; it is a header of its own so that a TU without JSON does not parse nlohmann/json.hpp.
#include <anydim/core/errors.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <algorithm>
#include <array>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace anydim {

enum class ConnectionType { point, curve, surface };

constexpr const char* connection_type_name(ConnectionType t) {
  switch (t) {
  case ConnectionType::point:
    return "point";
  case ConnectionType::curve:
    return "curve";
  case ConnectionType::surface:
    return "surface";
  }
  return "?";
}

/// User settings of one connection; unset values take the builder's defaults (connect/build.hpp).
struct ConnectionSettings {
  std::optional<double> twist_stiffness;   // point: k_t [J / rad^2]
  std::optional<double> bending_stiffness; // point: k_b [J / rad^2]
  std::optional<double> curve_stiffness;   // curve: k per unit length [J / (m rad^2)] (eq. 5.8)
  std::optional<double> rest_angle;        // point: delta_bar, curve: delta_bar (default: rest configuration)
  bool twist = true;                       // point: false disables the twist energy
  bool bending = true; // point: false disables the bending energy; curve: false disables it
  bool hard = false;   // hard constraint (eq. 5.1 / 5.6) instead of the energy
};

/// One connected component of one model.
struct MeshComponent {
  Model model = Model::Rod;
  std::vector<int> simplices; // ids of its tagged K-simplices (K = model dimension), ascending
  int material = -1;          // material of its first simplex
};

/// How rods that meet at a vertex shared with a higher-dimensional host are connected (header comment).
enum class RodJunctions { through_host, direct };

struct ClassifyOptions {
  RodJunctions rod_junctions = RodJunctions::through_host;
};

/// Components of every model and the component of every tagged simplex.
struct MeshComponents {
  std::vector<MeshComponent> list;
  std::vector<int> of_edge, of_triangle, of_tet; // component id of each tagged K-simplex, -1 otherwise
  [[nodiscard]] int of(Model m, int id) const {
    const auto& v = m == Model::Rod ? of_edge : m == Model::Shell ? of_triangle : of_tet;
    return v[static_cast<std::size_t>(id)];
  }
  [[nodiscard]] Model model(int component) const { return list[static_cast<std::size_t>(component)].model; }
};

/// One pairwise connection between two components.
struct Connection {
  int id = -1;
  ConnectionType type = ConnectionType::point;
  std::array<int, 2> components{-1, -1}; // hub first
  std::vector<int> vertices;             // point: the shared vertex; curve: the curve's vertices in order
  std::vector<int> edges;                // curve: shared edges in curve order
  std::vector<int> triangles;            // surface: shared triangles
  ConnectionSettings settings;
};

struct ConnectionList {
  MeshComponents components;
  std::vector<Connection> connections;

  /// "rod-shell", "solid-solid", ... for connection i (models of its two components, sorted).
  [[nodiscard]] std::string pair_name(const Connection& c) const {
    Model a = components.model(c.components[0]), b = components.model(c.components[1]);
    if (model_dimension(a) > model_dimension(b)) std::swap(a, b);
    return std::string(model_name(a)) + "-" + model_name(b);
  }
  /// Number of connections of a type (and, if given, a pair name such as "rod-shell").
  [[nodiscard]] int count(ConnectionType t, const std::string& pair = "") const {
    int n = 0;
    for (const auto& c : connections)
      if (c.type == t && (pair.empty() || pair_name(c) == pair)) ++n;
    return n;
  }
  [[nodiscard]] Connection& at(int id) {
    if (id < 0 || id >= static_cast<int>(connections.size()))
      raise<input_error>("ConnectionList: no connection ", id, " (", connections.size(), " connections)");
    return connections[static_cast<std::size_t>(id)];
  }
  /// Applies f(settings) to every connection of a type (and pair name, if given).
  template <class F>
  void set(ConnectionType t, const std::string& pair, F&& f) {
    for (auto& c : connections)
      if (c.type == t && (pair.empty() || pair_name(c) == pair)) f(c.settings);
  }
  /// A human-readable table, one line per connection.
  [[nodiscard]] std::string describe() const {
    std::ostringstream o;
    for (const auto& c : connections) {
      o << "connection " << c.id << ": " << pair_name(c) << " (" << connection_type_name(c.type)
        << "), components " << c.components[0] << " and " << c.components[1];
      if (c.type == ConnectionType::point) o << ", vertex " << c.vertices.front();
      if (c.type == ConnectionType::curve) o << ", " << c.edges.size() << " edges";
      if (c.type == ConnectionType::surface) o << ", " << c.triangles.size() << " triangles";
      o << "\n";
    }
    return o.str();
  }
};

namespace detail {

/// The components of the tagged simplices of every model (rules in the header comment).
inline MeshComponents mesh_components(const SimplicialComplex& c) {
  c.build_incidence();
  MeshComponents out;
  out.of_edge.assign(static_cast<std::size_t>(c.count<1>()), -1);
  out.of_triangle.assign(static_cast<std::size_t>(c.count<2>()), -1);
  out.of_tet.assign(static_cast<std::size_t>(c.count<3>()), -1);
  auto label = [&](Model m, int n, auto&& tagged, auto&& joins, std::vector<int>& of) {
    UnionFind uf(n);
    joins(uf);
    std::map<int, int> comp; // root -> component id
    for (int k = 0; k < n; ++k) {
      if (!tagged(k)) continue;
      auto [it, fresh] = comp.try_emplace(uf.root(k), static_cast<int>(out.list.size()));
      if (fresh) out.list.push_back({m, {}, -1});
      of[static_cast<std::size_t>(k)] = it->second;
      auto& mc = out.list[static_cast<std::size_t>(it->second)];
      if (mc.simplices.empty())
        mc.material = m == Model::Rod     ? c.material<1>(k)
                      : m == Model::Shell ? c.material<2>(k)
                                          : c.material<3>(k);
      mc.simplices.push_back(k);
    }
  };
  // solids first, then shells, then rods (component ids: higher dimension first)
  label(
      Model::Solid, c.count<3>(), [&](int k) { return c.is_tagged<3>(k); },
      [&](UnionFind& uf) {
        for (int f = 0; f < c.count<2>(); ++f) {
          int first = -1;
          for (int t : c.cofaces<2, 3>(f))
            if (c.is_tagged<3>(t)) {
              if (first < 0)
                first = t;
              else
                uf.join(first, t);
            }
        }
      },
      out.of_tet);
  label(
      Model::Shell, c.count<2>(), [&](int k) { return c.is_tagged<2>(k); },
      [&](UnionFind& uf) {
        for (int e = 0; e < c.count<1>(); ++e) {
          std::array<int, 3> t{-1, -1, -1};
          int n = 0;
          for (int k : c.cofaces<1, 2>(e))
            if (c.is_tagged<2>(k)) {
              if (n < 3) t[static_cast<std::size_t>(n)] = k;
              ++n;
            }
          if (n == 2) uf.join(t[0], t[1]);
        }
      },
      out.of_triangle);
  label(
      Model::Rod, c.count<1>(), [&](int k) { return c.is_tagged<1>(k); },
      [&](UnionFind& uf) {
        for (int v = 0; v < c.vertex_count(); ++v) {
          std::array<int, 3> e{-1, -1, -1};
          int n = 0;
          for (int k : c.cofaces<0, 1>(v))
            if (c.is_tagged<1>(k)) {
              if (n < 3) e[static_cast<std::size_t>(n)] = k;
              ++n;
            }
          if (n == 2 && c.material<1>(e[0]) == c.material<1>(e[1])) uf.join(e[0], e[1]);
        }
      },
      out.of_edge);
  return out;
}

inline void add_unique(std::vector<int>& v, int x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}

/// Components containing edge e (as a rod edge or as an edge of a tagged triangle / tet).
inline std::vector<int> components_of_edge(const SimplicialComplex& c, const MeshComponents& mc, int e) {
  std::vector<int> out;
  if (mc.of_edge[static_cast<std::size_t>(e)] >= 0) add_unique(out, mc.of_edge[static_cast<std::size_t>(e)]);
  for (int t : c.cofaces<1, 2>(e))
    if (mc.of_triangle[static_cast<std::size_t>(t)] >= 0)
      add_unique(out, mc.of_triangle[static_cast<std::size_t>(t)]);
  for (int t : c.cofaces<1, 3>(e))
    if (mc.of_tet[static_cast<std::size_t>(t)] >= 0) add_unique(out, mc.of_tet[static_cast<std::size_t>(t)]);
  return out;
}
inline std::vector<int> components_of_triangle(const SimplicialComplex& c, const MeshComponents& mc, int f) {
  std::vector<int> out;
  if (mc.of_triangle[static_cast<std::size_t>(f)] >= 0)
    add_unique(out, mc.of_triangle[static_cast<std::size_t>(f)]);
  for (int t : c.cofaces<2, 3>(f))
    if (mc.of_tet[static_cast<std::size_t>(t)] >= 0) add_unique(out, mc.of_tet[static_cast<std::size_t>(t)]);
  return out;
}
inline std::vector<int> components_of_vertex(const SimplicialComplex& c, const MeshComponents& mc, int v) {
  std::vector<int> out;
  for (int e : c.cofaces<0, 1>(v))
    if (mc.of_edge[static_cast<std::size_t>(e)] >= 0)
      add_unique(out, mc.of_edge[static_cast<std::size_t>(e)]);
  for (int t : c.cofaces<0, 2>(v))
    if (mc.of_triangle[static_cast<std::size_t>(t)] >= 0)
      add_unique(out, mc.of_triangle[static_cast<std::size_t>(t)]);
  for (int t : c.cofaces<0, 3>(v))
    if (mc.of_tet[static_cast<std::size_t>(t)] >= 0) add_unique(out, mc.of_tet[static_cast<std::size_t>(t)]);
  return out;
}

/// Hub order: higher model dimension first, then lower component id.
inline bool hub_before(const MeshComponents& mc, int a, int b) {
  const int da = model_dimension(mc.model(a)), db = model_dimension(mc.model(b));
  return da != db ? da > db : a < b;
}

/// Star stacking: components `at` a simplex, grouped by `joined(a, b)`; returns (hub, other) pairs.
template <class Joined>
std::vector<std::array<int, 2>> star_pairs(const MeshComponents& mc, std::vector<int> at, Joined&& joined) {
  std::sort(at.begin(), at.end(), [&](int a, int b) { return hub_before(mc, a, b); });
  const int n = static_cast<int>(at.size());
  UnionFind uf(n);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (joined(at[static_cast<std::size_t>(i)], at[static_cast<std::size_t>(j)])) uf.join(i, j);
  // representative of a group: its first member in hub order (UnionFind keeps the smallest index as root)
  std::vector<std::array<int, 2>> out;
  const int hub = uf.root(0);
  for (int i = 1; i < n; ++i)
    if (uf.root(i) == i && i != hub)
      out.push_back({at[static_cast<std::size_t>(hub)], at[static_cast<std::size_t>(i)]});
  return out;
}

/// Splits a set of edges into connected curves (through shared vertices), each ordered end to end
/// (a closed curve starts anywhere). Returns (vertices, edges) per curve.
inline std::vector<std::pair<std::vector<int>, std::vector<int>>>
split_curves(const SimplicialComplex& c, const std::vector<int>& edges) {
  std::map<int, std::vector<int>> at; // vertex -> incident edges of the set
  for (int e : edges)
    for (int v : c.simplex<1>(e))
      at[v].push_back(e);
  std::set<int> left(edges.begin(), edges.end());
  std::vector<std::pair<std::vector<int>, std::vector<int>>> out;
  auto walk = [&](int start_vertex, int start_edge) {
    std::vector<int> vs{start_vertex}, es;
    int v = start_vertex, e = start_edge;
    while (e >= 0 && left.count(e)) {
      left.erase(e);
      es.push_back(e);
      const auto& s = c.simplex<1>(e);
      v = s[0] == v ? s[1] : s[0];
      vs.push_back(v);
      int next = -1;
      for (int f : at[v])
        if (left.count(f)) {
          next = f;
          break;
        }
      e = next;
    }
    out.emplace_back(std::move(vs), std::move(es));
  };
  // open curves first: start at vertices with one incident edge of the set (or a branch point)
  for (const auto& [v, es] : at)
    if (es.size() != 2)
      for (int e : es)
        if (left.count(e)) walk(v, e);
  while (!left.empty()) {
    const int e = *left.begin();
    walk(c.simplex<1>(e)[0], e);
  }
  return out;
}

} // namespace detail

/// Classifies every connection of the tagged mesh c (header comment).
inline ConnectionList classify_connections(const SimplicialComplex& c, const ClassifyOptions& options = {}) {
  ConnectionList out;
  out.components = detail::mesh_components(c);
  const MeshComponents& mc = out.components;
  // --- surface: triangles carried by a shell and a solid -------------------------------------------
  std::map<std::array<int, 2>, std::vector<int>> surface, curve;
  for (int f = 0; f < c.count<2>(); ++f) {
    const auto at = detail::components_of_triangle(c, mc, f);
    if (at.size() < 2) continue;
    for (const auto& p : detail::star_pairs(mc, at, [](int, int) { return false; }))
      surface[p].push_back(f);
  }
  // two components joined through a shared triangle containing edge e / vertex v
  auto share_triangle_with_edge = [&](int e, int a, int b) {
    for (int f : c.cofaces<1, 2>(e)) {
      const auto at = detail::components_of_triangle(c, mc, f);
      if (std::find(at.begin(), at.end(), a) != at.end() && std::find(at.begin(), at.end(), b) != at.end())
        return true;
    }
    return false;
  };
  // --- curve: edges shared by components not joined through a triangle ------------------------------
  for (int e = 0; e < c.count<1>(); ++e) {
    const auto at = detail::components_of_edge(c, mc, e);
    if (at.size() < 2) continue;
    for (const auto& p :
         detail::star_pairs(mc, at, [&](int a, int b) { return share_triangle_with_edge(e, a, b); }))
      curve[p].push_back(e);
  }
  // --- point: vertices shared by components not joined through an edge -----------------------------
  std::vector<std::pair<std::array<int, 2>, int>> points;
  for (int v = 0; v < c.vertex_count(); ++v) {
    const auto at = detail::components_of_vertex(c, mc, v);
    if (at.size() < 2) continue;
    auto share_edge = [&](int a, int b) {
      for (int e : c.cofaces<0, 1>(v)) {
        const auto ce = detail::components_of_edge(c, mc, e);
        if (std::find(ce.begin(), ce.end(), a) != ce.end() && std::find(ce.begin(), ce.end(), b) != ce.end())
          return true;
      }
      return false;
    };
    auto rod = [&](int a) { return mc.model(a) == Model::Rod; };
    if (options.rod_junctions == RodJunctions::direct) {
      std::vector<int> rods;
      std::copy_if(at.begin(), at.end(), std::back_inserter(rods), rod);
      if (rods.size() >= 2 && rods.size() < at.size()) { // rods on a host: their own star first
        for (const auto& p : detail::star_pairs(mc, rods, [](int, int) { return false; }))
          points.emplace_back(p, v);
        for (const auto& p :
             detail::star_pairs(mc, at, [&](int a, int b) { return share_edge(a, b) || (rod(a) && rod(b)); }))
          points.emplace_back(p, v);
        continue;
      }
    }
    for (const auto& p : detail::star_pairs(mc, at, share_edge))
      points.emplace_back(p, v);
  }
  auto push = [&](Connection cn) {
    cn.id = static_cast<int>(out.connections.size());
    out.connections.push_back(std::move(cn));
  };
  for (const auto& [p, v] : points) {
    Connection cn;
    cn.type = ConnectionType::point;
    cn.components = p;
    cn.vertices = {v};
    push(std::move(cn));
  }
  for (const auto& [p, edges] : curve)
    for (auto& [vs, es] : detail::split_curves(c, edges)) {
      Connection cn;
      cn.type = ConnectionType::curve;
      cn.components = p;
      cn.vertices = std::move(vs);
      cn.edges = std::move(es);
      push(std::move(cn));
    }
  for (const auto& [p, tris] : surface) {
    Connection cn;
    cn.type = ConnectionType::surface;
    cn.components = p;
    cn.triangles = tris;
    std::set<int> vs;
    for (int f : tris)
      for (int v : c.simplex<2>(f))
        vs.insert(v);
    cn.vertices.assign(vs.begin(), vs.end());
    push(std::move(cn));
  }
  return out;
}

} // namespace anydim
