#pragma once
// From a classified mesh to energy terms: the sides of every connection (thesis §5.1.3, §5.2) and
// the PointConnection / CurveConnection stencils, appended to an elastic model (docs/design.md §1.7, 1.9).
//
//   auto cm = build_connected_model(mesh);                 // classify + model + connections
//   auto cm = build_connected_model(mesh, list, options);  // with edited settings (list from classify)
//   ImplicitEuler sim(cm.model, ...);                       // the integrator needs no change
//
// The term list is fixed at compile time by the model's ConnectionKinds (connect/connection_kinds.hpp;
// default: the kinds its parts can produce, at most every ordered pair of side kinds below):
//   point sides  SolidTetSide < ShellBoundarySide < ShellInteriorSide < RodVertexSide (kind order;
//                a pair is stored with the lower kind as side A): 10 PointConnection types. A rod is
//                side B of every rod-X pair on purpose: eq. 5.4 measures bending in side A's frame,
//                so a twist of side B about its own axis never reads as bending, while a twist of
//                side A does when the rest axes are not aligned (it turns d about m3). Rods are the
//                parts that get twisted (scripted rotations, torsion), shells and solids rarely;
//   curve sides  RodEdgeSide < ShellBoundaryEdgeSide < SurfaceEdgeSide: 5 CurveConnection types;
// a scene without a pair leaves its term empty, which costs nothing at run time (docs/design.md §1.9); a kind
// outside ConnectionKinds is not compiled at all, and a mesh that needs it is an input_error.
//
// Side choice per component at a shared vertex v:
//   rod     the incident rod edge (two edges at an interior chain vertex: one stencil each, k / 2);
//   shell   boundary vertex: SimplexSide<2> on the triangle containing the rest bisector of the
//           fan's total angle (m1 its normal); interior vertex: the one-ring vertex normal with m1
//           from one edge, or (interior_edges = every) one stencil per ring edge with k / valence;
//           valence above the ring capacity (8) falls back to SimplexSide<2> with the vertex normal axis;
//   solid   the surface vertex normal into the single penetrated tet (SolidVertexFrame::penetrated_tet)
//           or the surface one-ring (SolidVertexFrame::surface_one_ring); an interior solid vertex
//           takes the other side's rod axis, or the direction to its tets' centroid;
//   TwistingAxis::rod (Fig. 5.7): a shell or solid met by a rod builds its frame from the rod's
//           axis (anchored in the simplex as above) instead of its own twisting axis.
// Side choice per component on a shared edge e = (a, b):
//   rod     the rod edge; shell: EdgeNormalSide<1> at a boundary edge, <2> at an interior edge;
//   solid   with a rod: one EdgeNormalSide<1> per triangle of its tets around e, k / count (§5.2);
//           with a shell or solid: EdgeNormalSide<2> from the two exterior triangles at e.
// Stiffness defaults (when a connection's settings leave them unset): rod-rod point connections
// take the rods' own DER joint stiffness (k_t = GJ / l, k_b = EI / l with l the mean incident edge
// length: a junction then bends and twists like a rod joint); every other connection takes
// ConnectionDefaults. Hard connections (settings.hard) get no energy stencils: they become
// constraint rows in `hard` for the KKT solver (connect/hard_constraint.hpp).
#include <anydim/connect/classify.hpp>
#include <anydim/connect/connection_kinds.hpp>
#include <anydim/connect/curve_connection.hpp>
#include <anydim/connect/edge_normal_side.hpp>
#include <anydim/connect/hard_constraint.hpp>
#include <anydim/connect/mesh_scene.hpp>
#include <anydim/connect/point_connection.hpp>
#include <anydim/connect/rod_side.hpp>
#include <anydim/connect/side_variants.hpp>
#include <anydim/connect/simplex_side.hpp>
#include <anydim/connect/vertex_normal_side.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/elastic/model.hpp>
#include <anydim/elastic/scene.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <tuple>
#include <type_traits>
#include <variant>
#include <vector>

namespace anydim {

struct ConnectionDefaults {
  double twist_stiffness = 1e-2;   // point k_t [J / rad^2]
  double bending_stiffness = 1e-2; // point k_b [J / rad^2]
  double curve_stiffness = 1e-1;   // curve k [J / (m rad^2)]
  bool rod_like_junctions = true;  // rod-rod point connections default to the rods' joint stiffness
};
enum class SolidVertexFrame { penetrated_tet, surface_one_ring };
enum class InteriorEdges { one, every };
enum class TwistingAxis { own, rod };

struct ConnectionBuildOptions {
  ConnectionDefaults defaults{};
  SolidVertexFrame solid_vertex = SolidVertexFrame::penetrated_tet;
  InteriorEdges interior_edges = InteriorEdges::one;
  TwistingAxis twisting_axis = TwistingAxis::own;
};

namespace detail {
template <class Policy, class K>
struct connection_term_of;
template <class Policy, class A, class B>
struct connection_term_of<Policy, PointKind<A, B>> {
  using type = PointConnection<A, B, Policy>;
};
template <class Policy, class A, class B>
struct connection_term_of<Policy, CurveKind<A, B>> {
  using type = CurveConnection<A, B, Policy>;
};
template <class Policy, class Kinds>
struct connection_terms_of;
template <class Policy, class... K>
struct connection_terms_of<Policy, ConnectionKinds<K...>> {
  using type = std::tuple<typename connection_term_of<Policy, K>::type...>;
};
} // namespace detail

/// The connection energy terms of the kinds `Kinds` (default: all 10 point + 5 curve pair types).
template <AnglePolicy Policy = IncrementalI, class Kinds = AllConnectionKinds>
using ConnectionTerms = typename detail::connection_terms_of<Policy, Kinds>::type;

/// The model with the connection terms appended (the integrator sums them like any other term).
template <EnergyTerm... T, EnergyTerm... C>
ElasticModel<T..., C...> with_connections(ElasticModel<T...> model, std::tuple<C...> connections) {
  return ElasticModel<T..., C...>(model.layout(), model.initial_dofs(), model.mass(),
                                  std::tuple_cat(std::move(model.terms()), std::move(connections)),
                                  std::move(model.frames()));
}

/// Calls f(term) for every term of a ConnectionTerms tuple.
template <class Tuple, class F>
void for_each_connection_term(Tuple& t, F&& f) {
  std::apply([&](auto&... term) { (f(term), ...); }, t);
}

namespace detail {

/// Geometric and topological queries around one component (rest positions).
class ComponentQueries {
public:
  ComponentQueries(const SimplicialComplex& c, const MeshComponents& mc) : c_(c), mc_(mc) {}
  const Vec3& x(int v) const { return c_.position(v); }

  std::vector<int> triangles_at_vertex(int comp, int v) const {
    std::vector<int> out;
    for (int t : c_.cofaces<0, 2>(v))
      if (mc_.of_triangle[static_cast<std::size_t>(t)] == comp) out.push_back(t);
    return out;
  }
  std::vector<int> tets_at_vertex(int comp, int v) const {
    std::vector<int> out;
    for (int t : c_.cofaces<0, 3>(v))
      if (mc_.of_tet[static_cast<std::size_t>(t)] == comp) out.push_back(t);
    return out;
  }
  int tets_of_triangle(int comp, int f) const {
    int n = 0;
    for (int t : c_.cofaces<2, 3>(f))
      n += mc_.of_tet[static_cast<std::size_t>(t)] == comp ? 1 : 0;
    return n;
  }
  /// Exterior triangles of solid component comp containing vertex v.
  std::vector<int> surface_triangles_at_vertex(int comp, int v) const {
    std::vector<int> out;
    for (int f : c_.cofaces<0, 2>(v))
      if (tets_of_triangle(comp, f) == 1) out.push_back(f);
    return out;
  }
  /// Outward (area-weighted) normal of exterior triangle f of solid comp.
  Vec3 outward_normal(int comp, int f) const {
    const auto& s = c_.simplex<2>(f);
    Vec3 n = (x(s[1]) - x(s[0])).cross(x(s[2]) - x(s[0]));
    for (int t : c_.cofaces<2, 3>(f))
      if (mc_.of_tet[static_cast<std::size_t>(t)] == comp)
        for (int o : c_.simplex<3>(t))
          if (o != s[0] && o != s[1] && o != s[2] && (x(o) - x(s[0])).dot(n) > 0) n = -n;
    return n;
  }
  /// Triangles of shell comp containing edge e.
  std::vector<int> shell_triangles_at_edge(int comp, int e) const {
    std::vector<int> out;
    for (int t : c_.cofaces<1, 2>(e))
      if (mc_.of_triangle[static_cast<std::size_t>(t)] == comp) out.push_back(t);
    return out;
  }
  /// Triangles of the tets of solid comp containing edge e (all of them / only the exterior ones).
  std::vector<int> solid_triangles_at_edge(int comp, int e, bool exterior_only) const {
    std::vector<int> out;
    for (int f : c_.cofaces<1, 2>(e)) {
      const int n = tets_of_triangle(comp, f);
      if (n > 0 && (!exterior_only || n == 1)) out.push_back(f);
    }
    return out;
  }
  int opposite(int f, int a, int b) const {
    for (int v : c_.simplex<2>(f))
      if (v != a && v != b) return v;
    return -1;
  }

  /// The fan of triangles `tris` around v: ring vertices in walk order, the triangles between
  /// consecutive ring vertices, and whether it closes. A branching link is walked along one fan.
  struct Fan {
    std::vector<int> ring;
    std::vector<int> triangles; // triangles[i] joins ring[i], ring[i+1] (mod size when closed)
    bool closed = false;
  };
  Fan fan(int v, const std::vector<int>& tris) const {
    std::map<int, std::vector<std::pair<int, int>>> link; // ring vertex -> (triangle, other ring vertex)
    for (int t : tris) {
      std::array<int, 2> o{-1, -1};
      int n = 0;
      for (int w : c_.simplex<2>(t))
        if (w != v) o[static_cast<std::size_t>(n++)] = w;
      link[o[0]].push_back({t, o[1]});
      link[o[1]].push_back({t, o[0]});
    }
    Fan f;
    int start = link.begin()->first;
    bool open = false;
    for (const auto& [w, ts] : link)
      if (ts.size() == 1) {
        start = w;
        open = true;
        break;
      }
    std::vector<int> used;
    int w = start;
    f.ring.push_back(w);
    while (true) {
      int next = -1, tri = -1;
      for (const auto& [t, o] : link[w])
        if (std::find(used.begin(), used.end(), t) == used.end()) {
          next = o;
          tri = t;
          break;
        }
      if (tri < 0) break;
      used.push_back(tri);
      f.triangles.push_back(tri);
      if (next == start) {
        f.closed = true;
        break;
      }
      f.ring.push_back(next);
      w = next;
    }
    (void)open;
    return f;
  }

private:
  const SimplicialComplex& c_;
  const MeshComponents& mc_;
};

struct WeightedPointSide {
  PointSideVariant side;
  double weight = 1.0;
};
struct WeightedCurveSide {
  CurveSideVariant side;
  double weight = 1.0;
};

/// Direction of the rest twisting axis of a rod side (away from the shared vertex).
inline Vec3 rod_axis(const SimplicialComplex& c, const RodVertexSide& r) {
  return (c.position(r.vertex(1)) - c.position(r.vertex(0))).normalized();
}

/// SimplexSide<K> anchored in the simplex (among `simplices`, K-simplices containing v) whose rest
/// cone at v contains `axis` best (max over simplices of the smallest edge coordinate).
template <int K>
SimplexSide<K> anchored_side(const SimplicialComplex& c, int v, const std::vector<int>& simplices,
                             const Vec3& axis, const Vec3& first = Vec3::Zero()) {
  double best = -1e300;
  SimplexSide<K> out;
  for (int s : simplices) {
    std::array<int, K + 1> vs{};
    vs[0] = v;
    int n = 1;
    for (int w : c.simplex<K>(s))
      if (w != v) vs[static_cast<std::size_t>(n++)] = w;
    std::array<Vec3, K + 1> X;
    for (int k = 0; k <= K; ++k)
      X[static_cast<std::size_t>(k)] = c.position(vs[static_cast<std::size_t>(k)]);
    const Eigen::Matrix3d M = SimplexSide<K>::template extended_edges<double>(X);
    const Vec3 a = M.inverse() * axis;
    double score = a.head<K>().minCoeff();
    if constexpr (K == 2)
      score -= std::abs(a[2]) * 1e-3; // an in-plane axis; out-of-plane only as a tie-break
    if (score > best) {
      best = score;
      out = SimplexSide<K>(vs, X, axis, first);
    }
  }
  return out;
}

} // namespace detail

/// Builds the connection terms of `list` on a model built from `mesh` (rod_edge_of from
/// mesh_scene). `rest` is the model's rest configuration (initial DOFs and rod frames).
/// Hard connections (settings.hard) go to `hard` (one constraint per side pair: the first side of
/// each duplicate list, since duplicates would make the constraints redundant); without `hard` they
/// raise input_error.
template <AnglePolicy Policy = IncrementalI, class Kinds = AllConnectionKinds>
ConnectionTerms<Policy, Kinds> build_connections(const SimplicialComplex& mesh, const ConnectionList& list,
                                                 const MeshScene& ms, const Configuration& rest,
                                                 const ConnectionBuildOptions& opt = {},
                                                 HardTerms<Kinds>* hard = nullptr) {
  ConnectionTerms<Policy, Kinds> terms;
  // adds a stencil to the term of kind Kind<A, B> (A <= B in kind order), or names the connection
  // whose kind the model's Kinds exclude
  auto reject = [&]<class Kind>(const char* what, int id) {
    raise<input_error>("build_connections: ", what, id, " joins a ", side_kind_name<typename Kind::side_a>(),
                       " and a ", side_kind_name<typename Kind::side_b>(),
                       ", a kind the model's ConnectionKinds exclude");
  };
  auto add_stencil = [&]<class Kind>(const auto& a, const auto& b, const auto& settings, int id) {
    if constexpr (has_connection_kind<Kinds, Kind>)
      std::get<typename detail::connection_term_of<Policy, Kind>::type>(terms).add(a, b, rest, settings, id);
    else
      reject.template operator()<Kind>("connection ", id);
  };
  // the same for a hard connection's constraint rows
  auto add_hard = [&]<class Kind>(const auto& a, const auto& b, int id) {
    if constexpr (has_connection_kind<Kinds, Kind>)
      std::get<typename detail::hard_term_of<Kind>::type>(*hard).add(a, b, rest, id);
    else
      reject.template operator()<Kind>("hard connection ", id);
  };
  if (hard) std::apply([&](auto&... t) { ((t = std::decay_t<decltype(t)>(rest.layout())), ...); }, *hard);
  for_each_connection_term(terms, [&](auto& t) { t = std::decay_t<decltype(t)>(rest.layout()); });
  const MeshComponents& mc = list.components;
  const detail::ComponentQueries Q(mesh, mc);
  const RodFrames* frames = rest.frames();
  auto rod_edge = [&](int e) {
    const int r = ms.rod_edge_of[static_cast<std::size_t>(e)];
    if (r < 0 || frames == nullptr)
      raise<input_error>("build_connections: mesh edge ", e, " is not a rod edge of the model");
    return r;
  };

  // ---- point sides --------------------------------------------------------------------------------
  auto rod_sides_at = [&](int comp, int v) {
    std::vector<detail::WeightedPointSide> out;
    for (int e : mesh.cofaces<0, 1>(v))
      if (mc.of_edge[static_cast<std::size_t>(e)] == comp)
        out.push_back({RodVertexSide(rod_edge(e), *frames, v), 1.0});
    for (auto& s : out)
      s.weight = 1.0 / static_cast<double>(out.size());
    return out;
  };
  // `rod`: the incoming rod axis of the other side, when it is a rod (for TwistingAxis::rod and
  // interior solid vertices)
  auto shell_sides_at = [&](int comp, int v, const std::optional<Vec3>& rod) {
    std::vector<detail::WeightedPointSide> out;
    const auto tris = Q.triangles_at_vertex(comp, v);
    const auto fan = Q.fan(v, tris);
    const Vec3 p0 = Q.x(v);
    if (!fan.closed) {
      // boundary vertex: bisector of the total angle of the fan (Fig. 5.5a)
      std::vector<double> ang;
      double total = 0.0;
      for (std::size_t i = 0; i + 1 < fan.ring.size(); ++i) {
        const Vec3 u = (Q.x(fan.ring[i]) - p0).normalized(), w = (Q.x(fan.ring[i + 1]) - p0).normalized();
        ang.push_back(std::atan2(u.cross(w).norm(), u.dot(w)));
        total += ang.back();
      }
      double half = 0.5 * total;
      std::size_t j = 0;
      while (j + 1 < ang.size() && half > ang[j])
        half -= ang[j++];
      const Vec3 u = (Q.x(fan.ring[j]) - p0).normalized(), w = Q.x(fan.ring[j + 1]) - p0;
      const Vec3 perp = (w - w.dot(u) * u).normalized();
      Vec3 axis = std::cos(half) * u + std::sin(half) * perp;
      if (opt.twisting_axis == TwistingAxis::rod && rod) axis = *rod;
      out.push_back({detail::anchored_side<2>(mesh, v, {fan.triangles[j]}, axis), 1.0});
      return out;
    }
    // interior vertex: one-ring vertex normal (Fig. 5.5b)
    if (opt.twisting_axis == TwistingAxis::rod && rod) {
      out.push_back({detail::anchored_side<2>(mesh, v, {fan.triangles.front()}, *rod), 1.0});
      return out;
    }
    if (static_cast<int>(fan.ring.size()) > ShellInteriorSide::capacity) {
      Vec3 N = Vec3::Zero();
      for (std::size_t i = 0; i < fan.ring.size(); ++i)
        N += (Q.x(fan.ring[i]) - p0).cross(Q.x(fan.ring[(i + 1) % fan.ring.size()]) - p0);
      out.push_back({detail::anchored_side<2>(mesh, v, {fan.triangles.front()}, N), 1.0});
      return out;
    }
    const int n = opt.interior_edges == InteriorEdges::every ? static_cast<int>(fan.ring.size()) : 1;
    for (int k = 0; k < n; ++k)
      out.push_back({ShellInteriorSide(v, fan.ring, true, k, 1), 1.0 / n});
    return out;
  };
  auto solid_sides_at = [&](int comp, int v, const std::optional<Vec3>& rod) {
    std::vector<detail::WeightedPointSide> out;
    const auto tets = Q.tets_at_vertex(comp, v);
    const auto surf = Q.surface_triangles_at_vertex(comp, v);
    Vec3 inward = Vec3::Zero();
    for (int f : surf)
      inward -= Q.outward_normal(comp, f);
    if (surf.empty() || !(inward.norm() > 0.0)) {
      // an interior solid vertex: the rod's axis, or towards the centroid of its tets
      if (rod)
        inward = *rod;
      else
        for (int t : tets)
          for (int w : mesh.simplex<3>(t))
            inward += Q.x(w) - Q.x(v);
    }
    if (opt.twisting_axis == TwistingAxis::rod && rod) inward = *rod;
    if (opt.solid_vertex == SolidVertexFrame::surface_one_ring && !surf.empty() &&
        !(opt.twisting_axis == TwistingAxis::rod && rod)) {
      const auto fan = Q.fan(v, surf);
      if (fan.closed && static_cast<int>(fan.ring.size()) <= ShellInteriorSide::capacity) {
        ShellInteriorSide probe(v, fan.ring, true, 0, 1);
        std::array<Vec3, ShellInteriorSide::vertex_slots> x;
        for (int k = 0; k < ShellInteriorSide::vertex_slots; ++k)
          x[static_cast<std::size_t>(k)] = Q.x(probe.vertex(k));
        const int sign = probe.normal<double>(x).dot(inward) > 0 ? 1 : -1;
        const int n = opt.interior_edges == InteriorEdges::every ? static_cast<int>(fan.ring.size()) : 1;
        for (int k = 0; k < n; ++k)
          out.push_back({ShellInteriorSide(v, fan.ring, true, k, sign), 1.0 / n});
        return out;
      }
    }
    out.push_back({detail::anchored_side<3>(mesh, v, tets, inward), 1.0});
    return out;
  };
  auto point_sides = [&](int comp, int v, const std::optional<Vec3>& rod) {
    switch (mc.model(comp)) {
    case Model::Rod:
      return rod_sides_at(comp, v);
    case Model::Shell:
      return shell_sides_at(comp, v, rod);
    case Model::Solid:
      return solid_sides_at(comp, v, rod);
    }
    return std::vector<detail::WeightedPointSide>{};
  };

  // ---- curve sides --------------------------------------------------------------------------------
  auto curve_sides = [&](int comp, int e, bool other_is_rod) {
    std::vector<detail::WeightedCurveSide> out;
    const auto& s = mesh.simplex<1>(e);
    const int a = s[0], b = s[1];
    switch (mc.model(comp)) {
    case Model::Rod:
      out.push_back({RodEdgeSide(rod_edge(e), *frames, a), 1.0});
      break;
    case Model::Shell: {
      const auto tris = Q.shell_triangles_at_edge(comp, e);
      if (tris.size() == 2)
        out.push_back({SurfaceEdgeSide(a, b, {Q.opposite(tris[0], a, b), Q.opposite(tris[1], a, b)}), 1.0});
      else
        for (int t : tris)
          out.push_back(
              {ShellBoundaryEdgeSide(a, b, {Q.opposite(t, a, b)}), 1.0 / static_cast<double>(tris.size())});
      break;
    }
    case Model::Solid: {
      const auto ext = Q.solid_triangles_at_edge(comp, e, true);
      if (!other_is_rod && ext.size() == 2) {
        out.push_back({SurfaceEdgeSide(a, b, {Q.opposite(ext[0], a, b), Q.opposite(ext[1], a, b)}), 1.0});
      } else {
        const auto all = Q.solid_triangles_at_edge(comp, e, false);
        for (int t : all)
          out.push_back(
              {ShellBoundaryEdgeSide(a, b, {Q.opposite(t, a, b)}), 1.0 / static_cast<double>(all.size())});
      }
      break;
    }
    }
    return out;
  };

  // ---- stiffness defaults -------------------------------------------------------------------------
  auto rod_stiffness = [&](const RodVertexSide& r) {
    // the rod's DER joint stiffness per unit length and its edge length
    const int e = r.edge();
    int rod = 0;
    for (std::size_t k = 0; k < ms.scene.rods.size(); ++k)
      if (ms.scene.first_rod_edge(k) <= e) rod = static_cast<int>(k);
    const auto st =
        ms.scene
            .rod_materials[static_cast<std::size_t>(ms.scene.rods[static_cast<std::size_t>(rod)].material)]
            .resolved();
    const double len = (mesh.position(r.vertex(1)) - mesh.position(r.vertex(0))).norm();
    return std::array<double, 3>{st.twist, 0.5 * (st.bend1 + st.bend2), len};
  };

  for (const Connection& cn : list.connections) {
    if (cn.type == ConnectionType::surface) continue;
    if (cn.settings.hard && !hard)
      raise<input_error>("build_connections: connection ", cn.id, " is hard but no constraint set was given");
    const ConnectionSettings& set = cn.settings;
    const int ca = cn.components[0], cb = cn.components[1];
    if (cn.type == ConnectionType::point) {
      const int v = cn.vertices.front();
      std::optional<Vec3> rod_a, rod_b; // incoming rod axes (towards v) of a rod side
      auto sa = point_sides(ca, v, std::nullopt);
      if (mc.model(ca) == Model::Rod)
        rod_a = -detail::rod_axis(mesh, std::get<RodVertexSide>(sa.front().side));
      auto sb = point_sides(cb, v, rod_a);
      if (mc.model(cb) == Model::Rod) {
        rod_b = -detail::rod_axis(mesh, std::get<RodVertexSide>(sb.front().side));
        if (mc.model(ca) != Model::Rod) sa = point_sides(ca, v, rod_b);
      }
      if (set.hard) {
        std::visit(
            [&](const auto& a, const auto& b) {
              using A = std::decay_t<decltype(a)>;
              using B = std::decay_t<decltype(b)>;
              if constexpr (detail::variant_index<A, PointSideVariant>::value <=
                            detail::variant_index<B, PointSideVariant>::value)
                add_hard.template operator()<PointKind<A, B>>(a, b, cn.id);
              else
                add_hard.template operator()<PointKind<B, A>>(b, a, cn.id);
            },
            sa.front().side, sb.front().side);
        continue;
      }
      double kt = opt.defaults.twist_stiffness, kb = opt.defaults.bending_stiffness;
      if (mc.model(ca) == Model::Rod && mc.model(cb) == Model::Rod && opt.defaults.rod_like_junctions) {
        const auto a = rod_stiffness(std::get<RodVertexSide>(sa.front().side));
        const auto b = rod_stiffness(std::get<RodVertexSide>(sb.front().side));
        const double l = 0.5 * (a[2] + b[2]);
        kt = 0.5 * (a[0] + b[0]) / l;
        kb = 0.5 * (a[1] + b[1]) / l;
      }
      kt = set.twist ? set.twist_stiffness.value_or(kt) : 0.0;
      kb = set.bending ? set.bending_stiffness.value_or(kb) : 0.0;
      for (const auto& wa : sa)
        for (const auto& wb : sb) {
          PointSettings ps;
          ps.twist_stiffness = kt * wa.weight * wb.weight;
          ps.bending_stiffness = kb * wa.weight * wb.weight;
          ps.rest_twist = set.rest_angle;
          std::visit(
              [&](const auto& a, const auto& b) {
                using A = std::decay_t<decltype(a)>;
                using B = std::decay_t<decltype(b)>;
                if constexpr (detail::variant_index<A, PointSideVariant>::value <=
                              detail::variant_index<B, PointSideVariant>::value)
                  add_stencil.template operator()<PointKind<A, B>>(a, b, ps, cn.id);
                else
                  add_stencil.template operator()<PointKind<B, A>>(b, a, ps, cn.id);
              },
              wa.side, wb.side);
        }
    } else {
      const double k = set.bending ? set.curve_stiffness.value_or(opt.defaults.curve_stiffness) : 0.0;
      const bool ra = mc.model(ca) == Model::Rod, rb = mc.model(cb) == Model::Rod;
      for (int e : cn.edges) {
        const auto sa = curve_sides(ca, e, rb);
        const auto sb = curve_sides(cb, e, ra);
        if (set.hard) {
          std::visit(
              [&](const auto& a, const auto& b) {
                using A = std::decay_t<decltype(a)>;
                using B = std::decay_t<decltype(b)>;
                if constexpr (std::is_same_v<A, RodEdgeSide> && std::is_same_v<B, RodEdgeSide>)
                  raise<input_error>("build_connections: connection ", cn.id,
                                     " joins two rods along an edge");
                else if constexpr (detail::variant_index<A, CurveSideVariant>::value <=
                                   detail::variant_index<B, CurveSideVariant>::value)
                  add_hard.template operator()<CurveKind<A, B>>(a, b, cn.id);
                else
                  add_hard.template operator()<CurveKind<B, A>>(b, a, cn.id);
              },
              sa.front().side, sb.front().side);
          continue;
        }
        for (const auto& wa : sa)
          for (const auto& wb : sb) {
            CurveSettings cs{k * wa.weight * wb.weight, set.rest_angle};
            std::visit(
                [&](const auto& a, const auto& b) {
                  using A = std::decay_t<decltype(a)>;
                  using B = std::decay_t<decltype(b)>;
                  if constexpr (std::is_same_v<A, RodEdgeSide> && std::is_same_v<B, RodEdgeSide>)
                    raise<input_error>("build_connections: connection ", cn.id,
                                       " joins two rods along an edge");
                  else if constexpr (detail::variant_index<A, CurveSideVariant>::value <=
                                     detail::variant_index<B, CurveSideVariant>::value)
                    add_stencil.template operator()<CurveKind<A, B>>(a, b, cs, cn.id);
                  else
                    add_stencil.template operator()<CurveKind<B, A>>(b, a, cs, cn.id);
                },
                wa.side, wb.side);
          }
      }
    }
  }
  return terms;
}

/// All three model parts (rod stretching + DER, membrane + hinges, StVK solids).
using MixedParts = ModelParts<>;

template <class Parts = MixedParts, AnglePolicy Policy = IncrementalI,
          class Kinds = connection_kinds_for<Parts>>
using connected_model_type = decltype(with_connections(std::declval<model_type<Parts>>(),
                                                       std::declval<ConnectionTerms<Policy, Kinds>>()));

/// A model built from a tagged mesh with its connections; Kinds lists the connection kinds it can
/// hold (connect/connection_kinds.hpp; default: every kind the parts can produce).
template <class Parts = MixedParts, AnglePolicy Policy = IncrementalI,
          class Kinds = connection_kinds_for<Parts>>
struct ConnectedModel {
  using kinds = Kinds;
  using hard_type = HardTerms<Kinds>;
  connected_model_type<Parts, Policy, Kinds> model;
  ConnectionList connections;
  MeshScene scene;
  hard_type hard; // constraints of the hard connections (solve_static_hard, HardConstraintSet)

  /// Calls f(term) for every connection term of the model.
  template <class F>
  void for_each_connection(F&& f) {
    constexpr std::size_t base = std::tuple_size_v<typename model_type<Parts>::terms_type>;
    constexpr std::size_t n = std::tuple_size_v<ConnectionTerms<Policy, Kinds>>;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (f(model.template term<base + I>()), ...);
    }
    (std::make_index_sequence<n>{});
  }
  /// Number of connection stencils.
  [[nodiscard]] std::size_t connection_stencils() {
    std::size_t n = 0;
    for_each_connection([&](const auto& t) { n += t.size(); });
    return n;
  }
};

/// The hard connections of cm as ImplicitEuler's equality constraints:
/// `sim.set_constraints(hard_constraints(cm))` (cm must outlive the simulation).
template <class Parts, AnglePolicy Policy, class Kinds>
auto hard_constraints(const ConnectedModel<Parts, Policy, Kinds>& cm) {
  using Model = connected_model_type<Parts, Policy, Kinds>;
  return std::make_shared<HardConstraintSet<Model, HardTerms<Kinds>>>(cm.model, cm.hard);
}

/// Builds the model of a tagged mesh and its connections from an (edited) classification;
/// `edit(ElasticScene&)` may change the converted scene first (e.g. a shell's bending scale, rod
/// material normals) -- it must keep the scene's vertices, rods and elements.
template <class Parts = MixedParts, AnglePolicy Policy = IncrementalI,
          class Kinds = connection_kinds_for<Parts>, class Edit>
ConnectedModel<Parts, Policy, Kinds> build_connected_model(const SimplicialComplex& mesh, ConnectionList list,
                                                           const ConnectionBuildOptions& opt, Edit&& edit) {
  MeshScene ms = mesh_scene(mesh, list.components);
  edit(ms.scene);
  auto base = build_model<Parts>(ms.scene);
  const Eigen::VectorXd q0 = base.initial_dofs();
  const Configuration rest = base.configuration(q0);
  HardTerms<Kinds> hard;
  auto terms = build_connections<Policy, Kinds>(mesh, list, ms, rest, opt, &hard);
  return {with_connections(std::move(base), std::move(terms)), std::move(list), std::move(ms),
          std::move(hard)};
}
/// Builds the model of a tagged mesh and its connections from an (edited) classification.
template <class Parts = MixedParts, AnglePolicy Policy = IncrementalI,
          class Kinds = connection_kinds_for<Parts>>
ConnectedModel<Parts, Policy, Kinds> build_connected_model(const SimplicialComplex& mesh, ConnectionList list,
                                                           const ConnectionBuildOptions& opt = {}) {
  return build_connected_model<Parts, Policy, Kinds>(mesh, std::move(list), opt, [](ElasticScene&) {});
}
/// Classifies the mesh's connections and builds the model with the default settings.
template <class Parts = MixedParts, AnglePolicy Policy = IncrementalI,
          class Kinds = connection_kinds_for<Parts>>
ConnectedModel<Parts, Policy, Kinds> build_connected_model(const SimplicialComplex& mesh,
                                                           const ConnectionBuildOptions& opt = {}) {
  return build_connected_model<Parts, Policy, Kinds>(mesh, classify_connections(mesh), opt);
}

} // namespace anydim
