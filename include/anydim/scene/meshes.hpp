#pragma once
// The "materials" and "meshes" of a scene file: materials by name, meshes from the generators of
// mesh/generate.hpp, each transformed and welded into one conforming mesh (merge_into). Every value
// is checked through JsonNode (scene_error naming its JSON pointer).
//
//   "materials": {"rubber": {"young": 1e6, "poisson": 0.45, "density": 1100, "thickness": 2e-3,
//                            "rod_radius": 2e-3 | [r1, r2], "damping_mass": 0, "damping_stiffness": 0}}
//   "meshes": [{"generator": "rectangle", "size": [lx, ly], "cells": [nx, ny], "material": "rubber",
//               "transform": {"scale": s, "rotate": {"axis": [x, y, z], "degrees": a},
//                             "translate": [x, y, z]}}, ...],
//   "weld_tolerance": 1e-9                                  (m; vertices closer than this are one)
// Generators (the model follows from the simplex dimension: rods, shells, solids):
//   polyline {points: [[x,y,z]...], closed}   helix {radius, pitch, turns, segments}
//   circle {radius, segments}                 rectangle {size: [lx, ly], cells: [nx, ny]}
//   disk {radius, cells}                      cylinder {radius, height, cells: [around, along]}
//   sphere {radius, subdivisions}             box {min: [..], max: [..], cells: [n0, n1, n2], split:
//   "five"|"six"}
// Transform order: scale, then rotate about the origin, then translate.
// Requires anydim::json (ANYDIM_HAS_JSON).
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/merge.hpp>
#include <anydim/scene/json_node.hpp>

#include <Eigen/Geometry>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#if defined(ANYDIM_HAS_JSON)
namespace anydim {

/// A material entry (defaults: Material's).
inline Material read_material(const JsonNode& n, const std::string& name) {
  Material m;
  m.name = name;
  if (auto v = n.optional("young")) m.young = v->positive();
  if (auto v = n.optional("poisson")) {
    m.poisson = v->number();
    if (!(m.poisson > -1.0 && m.poisson < 0.5))
      v->fail("must be in (-1, 0.5) (got " + detail::shortest(m.poisson) + ")");
  }
  if (auto v = n.optional("density")) m.density = v->positive();
  if (auto v = n.optional("thickness")) m.thickness = v->positive();
  if (auto v = n.optional("rod_radius")) {
    if (v->json().is_array()) {
      const std::vector<double> r = v->numbers(2);
      for (std::size_t i = 0; i < 2; ++i)
        (void)v->at(i).positive();
      m.rod_radii = {r[0], r[1]};
    } else {
      const double r = v->positive();
      m.rod_radii = {r, r};
    }
  }
  if (auto v = n.optional("damping_mass")) m.damping_mass = v->non_negative();
  if (auto v = n.optional("damping_stiffness")) m.damping_stiffness = v->non_negative();
  n.finish();
  return m;
}

/// The "materials" object by name (empty when absent).
inline std::map<std::string, Material> read_materials(const JsonNode& root) {
  std::map<std::string, Material> out;
  const auto mats = root.optional("materials");
  if (!mats) return out;
  if (!mats->json().is_object()) mats->fail("must be an object of named materials");
  for (const auto& item : mats->json().items())
    out.emplace(item.key(), read_material((*mats)[item.key()], item.key()));
  return out;
}

namespace detail {
inline int scene_count(const JsonNode& n, int lo = 1) {
  return n.integer(lo, 1 << 20);
}

inline SimplicialComplex generate_mesh(const JsonNode& e, const std::string& g, const GenerateOptions& o) {
  if (g == "polyline") {
    std::vector<Vec3> pts;
    for (const JsonNode& p : e["points"].elements())
      pts.push_back(p.vec3());
    if (pts.size() < 2) e["points"].fail("needs at least 2 points (got " + std::to_string(pts.size()) + ")");
    const bool closed = e.optional("closed") ? e["closed"].boolean() : false;
    return make_polyline_rod(pts, closed, o);
  }
  if (g == "helix")
    return make_helix_rod(e["radius"].positive(), e["pitch"].number(), e["turns"].positive(),
                          scene_count(e["segments"]), o);
  if (g == "circle") return make_circle_rod(e["radius"].positive(), scene_count(e["segments"], 3), o);
  if (g == "rectangle") {
    const JsonNode size = e["size"], cells = e["cells"];
    (void)size.numbers(2);
    (void)cells.numbers(2);
    return make_rectangle_shell(size.at(0).positive(), size.at(1).positive(), scene_count(cells.at(0)),
                                scene_count(cells.at(1)), o);
  }
  if (g == "disk") return make_disk_shell(e["radius"].positive(), scene_count(e["cells"]), o);
  if (g == "cylinder") {
    const JsonNode cells = e["cells"];
    (void)cells.numbers(2);
    return make_cylinder_shell(e["radius"].positive(), e["height"].positive(), scene_count(cells.at(0), 3),
                               scene_count(cells.at(1)), o);
  }
  if (g == "sphere") return make_sphere_shell(e["radius"].positive(), e["subdivisions"].integer(0, 8), o);
  // box
  const Vec3 lo = e["min"].vec3(), hi = e["max"].vec3();
  for (int a = 0; a < 3; ++a)
    if (!(hi[a] > lo[a]))
      e["max"].at(static_cast<std::size_t>(a)).fail("must be > min (" + shortest(lo[a]) + ")");
  const JsonNode cells = e["cells"];
  (void)cells.numbers(3);
  const std::array<int, 3> n{scene_count(cells.at(0)), scene_count(cells.at(1)), scene_count(cells.at(2))};
  BoxSplit split = BoxSplit::six;
  if (auto s = e.optional("split"))
    split = s->choice({"five", "six"}) == "five" ? BoxSplit::five : BoxSplit::six;
  return make_box_solid(lo, hi, n, split, o);
}

/// x -> R (s x) + t of a "transform" object.
inline void apply_transform(SimplicialComplex& c, const JsonNode& t) {
  double s = 1.0;
  Mat3 R = Mat3::Identity();
  Vec3 shift = Vec3::Zero();
  if (auto v = t.optional("scale")) s = v->positive();
  if (auto r = t.optional("rotate")) {
    const Vec3 axis = (*r)["axis"].vec3();
    if (!(axis.norm() > 0.0)) (*r)["axis"].fail("must be a non-zero vector");
    const double deg = (*r)["degrees"].number();
    R = Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis.normalized()).toRotationMatrix();
    r->finish();
  }
  if (auto v = t.optional("translate")) shift = v->vec3();
  t.finish();
  transform_vertices(c, [&](const Vec3& x) { return Vec3(R * (s * x) + shift); });
}
} // namespace detail

/// One "meshes" entry: generated, tagged with its material, transformed.
inline SimplicialComplex read_mesh(const JsonNode& e, const std::map<std::string, Material>& materials) {
  GenerateOptions o;
  if (auto m = e.optional("material")) {
    const std::string name = m->string();
    const auto it = materials.find(name);
    if (it == materials.end()) m->fail("unknown material \"" + name + "\" (not in /materials)");
    o.material = it->second;
  }
  const std::string g = e["generator"].choice(
      {"polyline", "helix", "circle", "rectangle", "disk", "cylinder", "sphere", "box"});
  SimplicialComplex c = detail::generate_mesh(e, g, o);
  if (auto t = e.optional("transform")) detail::apply_transform(c, *t);
  e.finish();
  return c;
}

/// All meshes of a scene, welded into one conforming mesh (vertices within "weld_tolerance").
inline SimplicialComplex read_meshes(const JsonNode& root) {
  const auto materials = read_materials(root);
  const double tol = root.optional("weld_tolerance") ? root["weld_tolerance"].non_negative() : 1e-9;
  const JsonNode meshes = root["meshes"];
  if (meshes.size() == 0) meshes.fail("needs at least one mesh");
  SimplicialComplex out;
  bool first = true;
  for (const JsonNode& e : meshes.elements()) {
    SimplicialComplex c = read_mesh(e, materials);
    if (first)
      out = std::move(c);
    else
      (void)merge_into(out, c, tol);
    first = false;
  }
  return out;
}

} // namespace anydim
#endif // ANYDIM_HAS_JSON
