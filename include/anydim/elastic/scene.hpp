#pragma once
// Building a single-type (or simply combined) elastic model from plain arrays: vertex positions,
// rod chains, shell triangles, tetrahedra and their materials (thesis ch. 6: "tagging simplices
// with model types"). The model type is chosen at compile time by ModelParts: a part set to `none`
// instantiates none of its energies (no rods: no DER code, no theta DOFs, no frame updates).
//
// Masses are lumped from densities: a rod edge gives rho A |e_bar| / 2 to each end and rotational
// inertia rho (I1 + I2) |e_bar| to its angle DOF; a shell triangle rho h A / 3 to each corner; a
// tetrahedron rho V / 4 to each corner. Rod reference frames start as space-parallel (Bishop)
// frames along each chain; the material angles start at 0, or at the angle of a user-given
// material normal per edge. Rest curvature, twist and hinge angles are the rest configuration's.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/elastic/density.hpp>
#include <anydim/elastic/discrete_elastic_rod.hpp>
#include <anydim/elastic/hinge.hpp>
#include <anydim/elastic/material.hpp>
#include <anydim/elastic/model.hpp>
#include <anydim/elastic/rod_frames.hpp>
#include <anydim/elastic/simplex_element.hpp>

#include <array>
#include <map>
#include <optional>
#include <tuple>
#include <type_traits>
#include <vector>

namespace anydim {

struct RodMaterial {
  double young = 1e7;
  double poisson = 0.3;
  double density = 1000.0; // kg / m^3
  RodCrossSection cross_section{0.005, 0.005};
  std::optional<RodStiffness> stiffness; // overrides the values derived from young/poisson/section
  [[nodiscard]] RodStiffness resolved() const {
    return stiffness ? *stiffness : RodStiffness::from_material(young, poisson, cross_section);
  }
};

struct ShellMaterial {
  double young = 1e6;
  double poisson = 0.3;
  double thickness = 1e-3;
  double density = 1000.0;    // kg / m^3
  double bending_scale = 1.0; // c in k_e = c D |e|^2 / A_e (hinge.hpp)
  bool tension_field = false; // relaxed membrane: no compressive stress (StVK<2>, density.hpp)
};

struct SolidMaterial {
  double young = 1e5;
  double poisson = 0.3;
  double density = 1000.0;
};

/// A scene as plain arrays (the mesh module's SimplicialComplex converts to this).
struct ElasticScene {
  struct Rod {
    std::vector<int> vertices; // ordered chain
    bool closed = false;       // a loop: one more edge from the last vertex to the first
    int material = 0;
    std::vector<Vec3> material_normals; // optional rest m1 per edge (empty: theta starts at 0)
  };
  std::vector<Vec3> positions;
  std::vector<Rod> rods;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_materials; // empty: all 0
  std::vector<std::array<int, 4>> tets;
  std::vector<int> tet_materials; // empty: all 0
  std::vector<RodMaterial> rod_materials{RodMaterial{}};
  std::vector<ShellMaterial> shell_materials{ShellMaterial{}};
  std::vector<SolidMaterial> solid_materials{SolidMaterial{}};

  /// Index of the first rod edge (= angle DOF) of rod r.
  [[nodiscard]] int first_rod_edge(std::size_t r) const {
    int e = 0;
    for (std::size_t k = 0; k < r; ++k)
      e += edge_count(rods[k]);
    return e;
  }
  static int edge_count(const Rod& r) {
    const int n = static_cast<int>(r.vertices.size());
    return n < 2 ? 0 : (r.closed ? n : n - 1);
  }
};

/// Marks a part of ModelParts as absent.
struct none {};

/// Compile-time choice of the parts of a model and their densities (docs/design.md §1.9).
template <class RodDensity = RodStretch, class ShellDensity = StVK<2>, class SolidDensity = StVK<3>>
struct ModelParts {
  using rod_density = RodDensity;
  using shell_density = ShellDensity;
  using solid_density = SolidDensity;
  static constexpr bool rods = !std::is_same_v<RodDensity, none>;
  static constexpr bool shells = !std::is_same_v<ShellDensity, none>;
  static constexpr bool solids = !std::is_same_v<SolidDensity, none>;
};
using RodParts = ModelParts<RodStretch, none, none>;
using ShellParts = ModelParts<none, StVK<2>, none>;
using SolidParts = ModelParts<none, none, StVK<3>>;

namespace detail {
template <class Tuple>
struct model_from_tuple;
template <class... T>
struct model_from_tuple<std::tuple<T...>> {
  using type = ElasticModel<T...>;
};
template <bool Present, template <class> class Terms, class Density>
struct part_terms {
  using type = std::tuple<>;
};
template <template <class> class Terms, class Density>
struct part_terms<true, Terms, Density> {
  using type = typename Terms<Density>::type;
};
template <class D>
struct rod_terms {
  using type = std::tuple<SimplexEnergy<1, D>, DiscreteElasticRod>;
};
template <class D>
struct shell_terms {
  using type = std::tuple<SimplexEnergy<2, D>, HingeBending>;
};
template <class D>
struct solid_terms {
  using type = std::tuple<SimplexEnergy<3, D>>;
};
template <class Parts>
struct parts_terms {
  using rods = typename part_terms<Parts::rods, rod_terms, typename Parts::rod_density>::type;
  using shells = typename part_terms<Parts::shells, shell_terms, typename Parts::shell_density>::type;
  using solids = typename part_terms<Parts::solids, solid_terms, typename Parts::solid_density>::type;
  using all = decltype(std::tuple_cat(std::declval<rods>(), std::declval<shells>(), std::declval<solids>()));
};
template <class D>
D rod_density_from(const RodStiffness& s) {
  return D{s.stretch};
}
template <class D>
D shell_density_from(const ShellMaterial& m) {
  if constexpr (requires { D::membrane(m.young, m.poisson, m.thickness, m.tension_field); }) {
    return D::membrane(m.young, m.poisson, m.thickness, m.tension_field);
  } else {
    if (m.tension_field)
      raise<input_error>("ShellMaterial: tension_field needs a shell density with a relaxed form (StVK<2>)");
    return D::membrane(m.young, m.poisson, m.thickness);
  }
}
template <class D>
D solid_density_from(const SolidMaterial& m) {
  return D::solid(m.young, m.poisson);
}
} // namespace detail

/// The ElasticModel type of a ModelParts configuration.
template <class Parts>
using model_type = typename detail::model_from_tuple<typename detail::parts_terms<Parts>::all>::type;

/// Builds the model of `scene` (see the header comment). Raises input_error for indices out of
/// range, missing materials, unreferenced vertices, degenerate or inverted rest elements, and for
/// scene parts the configuration does not include.
template <class Parts>
model_type<Parts> build_model(const ElasticScene& scene) {
  using Model = model_type<Parts>;
  const int nv = static_cast<int>(scene.positions.size());
  if (nv == 0) raise<input_error>("build_model: the scene has no vertices");
  for (int v = 0; v < nv; ++v)
    if (!scene.positions[static_cast<std::size_t>(v)].allFinite())
      raise<input_error>("build_model: vertex ", v, " is not finite");
  auto check_vertex = [&](int v, const char* what, std::size_t i) {
    if (v < 0 || v >= nv)
      raise<input_error>("build_model: ", what, " ", i, " references vertex ", v, " (", nv, " vertices)");
  };
  auto material_of = [](const std::vector<int>& tags, std::size_t i, std::size_t count, const char* what) {
    const int m = tags.empty() ? 0 : tags[i];
    if (m < 0 || static_cast<std::size_t>(m) >= count)
      raise<input_error>("build_model: ", what, " ", i, " has material ", m, " of ", count);
    return static_cast<std::size_t>(m);
  };
  if (!Parts::rods && !scene.rods.empty())
    raise<input_error>("build_model: the scene has rods but the model has no rod part");
  if (!Parts::shells && !scene.triangles.empty())
    raise<input_error>("build_model: the scene has triangles but the model has no shell part");
  if (!Parts::solids && !scene.tets.empty())
    raise<input_error>("build_model: the scene has tetrahedra but the model has no solid part");
  if (!scene.triangle_materials.empty() && scene.triangle_materials.size() != scene.triangles.size())
    raise<input_error>("build_model: ", scene.triangle_materials.size(), " triangle materials for ",
                       scene.triangles.size(), " triangles");
  if (!scene.tet_materials.empty() && scene.tet_materials.size() != scene.tets.size())
    raise<input_error>("build_model: ", scene.tet_materials.size(), " tet materials for ", scene.tets.size(),
                       " tetrahedra");

  int angles = 0;
  for (const auto& r : scene.rods)
    angles += ElasticScene::edge_count(r);
  const DofLayout layout{nv, angles};
  Eigen::VectorXd q(layout.size()), mass = Eigen::VectorXd::Zero(layout.size());
  for (int v = 0; v < nv; ++v)
    q.segment<3>(3 * v) = scene.positions[static_cast<std::size_t>(v)];
  auto add_mass = [&](int v, double m) {
    for (int c = 0; c < 3; ++c)
      mass[3 * v + c] += m;
  };
  typename detail::parts_terms<Parts>::all terms;
  RodFrames frames;
  const auto& X = scene.positions;
  auto P = [&](int v) -> const Vec3& { return X[static_cast<std::size_t>(v)]; };

  if constexpr (Parts::rods) {
    auto& stretch = std::get<SimplexEnergy<1, typename Parts::rod_density>>(terms);
    auto& der = std::get<DiscreteElasticRod>(terms);
    der.set_layout(layout);
    for (std::size_t r = 0; r < scene.rods.size(); ++r) {
      const auto& rod = scene.rods[r];
      const int n = static_cast<int>(rod.vertices.size());
      if (n < 2) raise<input_error>("build_model: rod ", r, " has fewer than two vertices");
      if (rod.closed && n < 3)
        raise<input_error>("build_model: closed rod ", r, " needs at least three vertices");
      for (int v : rod.vertices)
        check_vertex(v, "rod", r);
      if (rod.material < 0 || static_cast<std::size_t>(rod.material) >= scene.rod_materials.size())
        raise<input_error>("build_model: rod ", r, " has material ", rod.material, " of ",
                           scene.rod_materials.size());
      const RodMaterial& mat = scene.rod_materials[static_cast<std::size_t>(rod.material)];
      const RodStiffness st = mat.resolved();
      const int ne = ElasticScene::edge_count(rod);
      if (!rod.material_normals.empty() && static_cast<int>(rod.material_normals.size()) != ne)
        raise<input_error>("build_model: rod ", r, " has ", rod.material_normals.size(),
                           " material normals for ", ne, " edges");
      const int first = frames.size();
      std::vector<int> ev(static_cast<std::size_t>(ne + 1));
      for (int k = 0; k <= ne; ++k)
        ev[static_cast<std::size_t>(k)] = rod.vertices[static_cast<std::size_t>(k % n)];
      for (int k = 0; k < ne; ++k) {
        const int a = ev[static_cast<std::size_t>(k)], b = ev[static_cast<std::size_t>(k + 1)];
        const Vec3 t = (P(b) - P(a)).normalized();
        Vec3 ref;
        if (k == 0) {
          ref = rod.material_normals.empty() ? any_perpendicular(t) : rod.material_normals[0];
          if ((ref - ref.dot(t) * t).norm() < 1e-9) ref = any_perpendicular(t);
        } else {
          ref = parallel_transport<double>(frames.reference(frames.size() - 1),
                                           frames.tangent(frames.size() - 1), t);
        }
        const int e = frames.add_edge(a, b, P(a), P(b), ref);
        double theta = 0.0;
        if (!rod.material_normals.empty()) {
          Vec3 m1 = rod.material_normals[static_cast<std::size_t>(k)];
          m1 -= m1.dot(t) * t;
          if (m1.norm() < 1e-12)
            raise<input_error>("build_model: rod ", r, " edge ", k,
                               ": material normal is parallel to the edge");
          theta = signed_angle<double>(frames.reference(e), m1.normalized(), t);
        }
        q[layout.angle(e)] = theta;
        const double len = (P(b) - P(a)).norm();
        stretch.add({a, b}, {P(a), P(b)}, detail::rod_density_from<typename Parts::rod_density>(st));
        add_mass(a, 0.5 * mat.density * mat.cross_section.area() * len);
        add_mass(b, 0.5 * mat.density * mat.cross_section.area() * len);
        mass[layout.angle(e)] = mat.density * mat.cross_section.polar() * len;
      }
      Eigen::Matrix2d B = Eigen::Matrix2d::Zero();
      B(0, 0) = st.bend1;
      B(1, 1) = st.bend2;
      const int joints = rod.closed ? ne : ne - 1;
      for (int k = 0; k < joints; ++k) {
        const int e0 = first + k, e1 = first + (k + 1) % ne;
        const int v0 = frames.edge(e0)[0], v1 = frames.edge(e0)[1], v2 = frames.edge(e1)[1];
        der.add({v0, v1, v2}, {e0, e1}, frames, {P(v0), P(v1), P(v2)},
                {q[layout.angle(e0)], q[layout.angle(e1)]}, B, st.twist);
      }
    }
  }
  if constexpr (Parts::shells) {
    auto& membrane = std::get<SimplexEnergy<2, typename Parts::shell_density>>(terms);
    auto& hinges = std::get<HingeBending>(terms);
    std::vector<double> rigidity(scene.triangles.size()), scale(scene.triangles.size()),
        area(scene.triangles.size());
    for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
      const auto& t = scene.triangles[i];
      for (int v : t)
        check_vertex(v, "triangle", i);
      const ShellMaterial& m = scene.shell_materials[material_of(scene.triangle_materials, i,
                                                                 scene.shell_materials.size(), "triangle")];
      const std::size_t idx = membrane.add(t, {P(t[0]), P(t[1]), P(t[2])},
                                           detail::shell_density_from<typename Parts::shell_density>(m));
      area[i] = membrane.element(idx).rest.volume;
      rigidity[i] = flexural_rigidity(m.young, m.poisson, m.thickness);
      scale[i] = m.bending_scale;
      for (int v : t)
        add_mass(v, m.density * m.thickness * area[i] / 3.0);
    }
    // hinges: edges with exactly two triangles; stiffness from the two triangles' materials
    std::map<std::pair<int, int>, std::vector<std::size_t>> tri_of_edge;
    for (std::size_t i = 0; i < scene.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        int a = scene.triangles[i][static_cast<std::size_t>(k)],
            b = scene.triangles[i][static_cast<std::size_t>((k + 1) % 3)];
        if (a > b) std::swap(a, b);
        tri_of_edge[{a, b}].push_back(i);
      }
    for (const auto& entry : tri_of_edge) {
      const auto& edge = entry.first;
      const auto& tris = entry.second;
      if (tris.size() != 2) continue;
      auto opposite = [&](std::size_t t) {
        for (int v : scene.triangles[t])
          if (v != edge.first && v != edge.second) return v;
        return -1;
      };
      const int p = opposite(tris[0]), o = opposite(tris[1]);
      const double len = (P(edge.second) - P(edge.first)).norm();
      const double D = 0.5 * (rigidity[tris[0]] + rigidity[tris[1]]),
                   c = 0.5 * (scale[tris[0]] + scale[tris[1]]);
      hinges.add({edge.first, edge.second, p, o}, {P(edge.first), P(edge.second), P(p), P(o)},
                 HingeBending::stiffness(D, len, area[tris[0]] + area[tris[1]], c));
    }
  }
  if constexpr (Parts::solids) {
    auto& solid = std::get<SimplexEnergy<3, typename Parts::solid_density>>(terms);
    for (std::size_t i = 0; i < scene.tets.size(); ++i) {
      const auto& t = scene.tets[i];
      for (int v : t)
        check_vertex(v, "tetrahedron", i);
      const SolidMaterial& m = scene.solid_materials[material_of(
          scene.tet_materials, i, scene.solid_materials.size(), "tetrahedron")];
      const std::size_t idx = solid.add(t, {P(t[0]), P(t[1]), P(t[2]), P(t[3])},
                                        detail::solid_density_from<typename Parts::solid_density>(m));
      for (int v : t)
        add_mass(v, m.density * solid.element(idx).rest.volume / 4.0);
    }
  }
  for (int v = 0; v < nv; ++v)
    if (!(mass[3 * v] > 0.0))
      raise<input_error>("build_model: vertex ", v, " belongs to no element (zero mass)");
  return Model(layout, q, mass, std::move(terms), std::move(frames));
}

} // namespace anydim
