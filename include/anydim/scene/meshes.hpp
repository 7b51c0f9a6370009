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
//   polyline {points: [[x,y,z]...], closed, subdivide: n (each segment split into n edges)}   helix {radius,
//   pitch, turns, segments} circle {radius, segments}                 rectangle {size: [lx, ly], cells: [nx,
//   ny]} disk {radius, cells, dome: h (lifts it onto z = h (1 - r^2 / R^2))}                      cylinder
//   {radius, height, cells: [around, along]} sphere {radius, subdivisions}             box {min: [..], max:
//   [..], cells: [n0, n1, n2], split: "five"|"six", spherify: false (a cube mapped onto its inscribed ball)}
//   explicit {points: [[x,y,z]...], edges / triangles / tets: [[i, j, ..]...]} (tets oriented)
//   polygon {radius, sides, cells, dome}   tetmesh {shape: {sphere | ellipsoid | torus | surface}, Mesh_3
//   sizes} (scene/tetmesh.hpp; only in programs that install it)
// File meshes: {"file": "part.msh" | .obj | .ply | TetGen .node / .ele, "tags": {"by_name": {group:
// material}, "by_id": {"3": material}, "default": material, "require_rule": false}} (relative to the
// scene file's directory; gmsh physical groups and names, OBJ usemtl / g names, TetGen attributes).
// "attach": {"vertex": selection on this mesh, "to": [x,y,z] | selection on the meshes before}
// translates the mesh so that the selected vertex lands on the target (where the weld joins them).
// Every entry may have a "name" (selections by mesh use it).
// Transform order: scale, then "matrix" (a 3x3 linear map, rows), then rotate about the origin, then
// translate.
// Requires anydim::json (ANYDIM_HAS_JSON).
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/io/gmsh.hpp>
#include <anydim/mesh/io/obj.hpp>
#include <anydim/mesh/io/ply.hpp>
#include <anydim/mesh/io/tetgen.hpp>
#include <anydim/mesh/merge.hpp>
#include <anydim/mesh/validate.hpp>
#include <anydim/scene/json_node.hpp>
#include <anydim/scene/selection.hpp>

#include <charconv>
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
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
  if (auto v = n.optional("bending_scale")) (void)v->positive(); // read_scene's ShellSettings
  if (auto v = n.optional("tension_field")) (void)v->boolean();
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

/// The "tetmesh" generator (CGAL Mesh_3 tets of an implicit shape or of a closed surface's inside):
/// installed by a program that includes <anydim/scene/tetmesh.hpp> in one TU and calls
/// install_scene_tetmesh(), so that the reader itself never pays Mesh_3's compile cost (about a
/// minute and 3-4 GB per TU). `nested` reads a nested mesh entry (the surface to fill).
using SceneTetMesher = SimplicialComplex (*)(const JsonNode& entry, const GenerateOptions& o,
                                             const std::function<SimplicialComplex(const JsonNode&)>& nested);
inline SceneTetMesher& scene_tet_mesher() {
  static SceneTetMesher mesher = nullptr;
  return mesher;
}

namespace detail {
inline int scene_count(const JsonNode& n, int lo = 1) {
  return n.integer(lo, 1 << 20);
}

/// "explicit": {"points": [[x,y,z], ...], "edges" / "triangles" / "tets": [[i, j, ...], ...]} (ids
/// into points; every listed simplex tagged with the material; tets oriented positively).
inline SimplicialComplex explicit_mesh(const JsonNode& e, const GenerateOptions& o) {
  SimplicialComplex c = start_mesh(o);
  for (const JsonNode& p : e["points"].elements())
    c.add_vertex(p.vec3());
  const int nv = c.vertex_count();
  if (nv == 0) e["points"].fail("needs at least one point");
  bool any = false;
  auto read = [&]<int K>(std::integral_constant<int, K>, const char* key) {
    const auto list = e.optional(key);
    if (!list) return;
    for (const JsonNode& s : list->elements()) {
      (void)s.numbers(K + 1);
      Simplex<K> v;
      for (int i = 0; i <= K; ++i)
        v[static_cast<std::size_t>(i)] = s.at(static_cast<std::size_t>(i)).integer(0, nv - 1);
      for (int i = 0; i <= K; ++i)
        for (int j = 0; j < i; ++j)
          if (v[static_cast<std::size_t>(i)] == v[static_cast<std::size_t>(j)]) s.fail("repeats a vertex");
      if constexpr (K == 3) {
        Mat3 E;
        for (int a = 0; a < 3; ++a)
          E.col(a) = c.position(v[static_cast<std::size_t>(a) + 1]) - c.position(v[0]);
        if (E.determinant() < 0) std::swap(v[2], v[3]);
      }
      add_tagged<K>(c, v, o);
      any = true;
    }
  };
  read(std::integral_constant<int, 1>{}, "edges");
  read(std::integral_constant<int, 2>{}, "triangles");
  read(std::integral_constant<int, 3>{}, "tets");
  if (!any) e.fail("an explicit mesh needs \"edges\", \"triangles\" or \"tets\"");
  return c;
}

inline SimplicialComplex generate_mesh(const JsonNode& e, const std::string& g, const GenerateOptions& o) {
  if (g == "explicit") return explicit_mesh(e, o);
  if (g == "polyline") {
    std::vector<Vec3> pts;
    for (const JsonNode& p : e["points"].elements())
      pts.push_back(p.vec3());
    if (pts.size() < 2) e["points"].fail("needs at least 2 points (got " + std::to_string(pts.size()) + ")");
    const bool closed = e.optional("closed") ? e["closed"].boolean() : false;
    if (auto d = e.optional("subdivide")) { // every segment split into n equal edges
      const int n = d->integer(1, 1 << 16);
      if (closed) pts.push_back(pts.front());
      std::vector<Vec3> fine;
      for (std::size_t i = 0; i + 1 < pts.size(); ++i)
        for (int k = 0; k < n; ++k)
          fine.push_back(pts[i] + (pts[i + 1] - pts[i]) * (static_cast<double>(k) / n));
      if (!closed) fine.push_back(pts.back());
      pts = std::move(fine);
    }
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
  if (g == "disk" || g == "polygon") {
    const double R = e["radius"].positive();
    SimplicialComplex d = g == "disk"
                              ? make_disk_shell(R, scene_count(e["cells"]), o)
                              : make_polygon_shell(R, scene_count(e["sides"], 3), scene_count(e["cells"]), o);
    if (auto h = e.optional("dome")) { // a paraboloid cap z = h (1 - r^2 / R^2): an umbrella's canopy
      const double height = h->number();
      transform_vertices(d, [&](const Vec3& x) {
        return Vec3(x.x(), x.y(), height * (1.0 - (x.x() * x.x() + x.y() * x.y()) / (R * R)));
      });
    }
    return d;
  }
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
  SimplicialComplex box = make_box_solid(lo, hi, n, split, o);
  if (auto s = e.optional("spherify"); s && s->boolean()) {
    // a cube mapped onto its inscribed ball: x -> c + d |d|_inf / |d| (d = x - c), radius half the side
    const Vec3 h = 0.5 * (hi - lo), c = 0.5 * (hi + lo);
    if (std::abs(h[0] - h[1]) > 1e-12 * h[0] || std::abs(h[0] - h[2]) > 1e-12 * h[0])
      s->fail("spherify needs a cube (equal sides)");
    transform_vertices(box, [&](const Vec3& x) {
      const Vec3 d = x - c;
      const double r = d.norm();
      return r > 0 ? Vec3(c + d * d.cwiseAbs().maxCoeff() / r) : Vec3(x);
    });
  }
  return box;
}

/// A "rotate" object {"axis": [x, y, z], "degrees": a} as a unit quaternion.
inline Eigen::Quaterniond read_rotation(const JsonNode& r) {
  const Vec3 axis = r["axis"].vec3();
  if (!(axis.norm() > 0.0)) r["axis"].fail("must be a non-zero vector");
  const double deg = r["degrees"].number();
  r.finish();
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis.normalized()));
}

/// x -> R A (s x) + t of a "transform" object.
inline void apply_transform(SimplicialComplex& c, const JsonNode& t) {
  double s = 1.0;
  Mat3 R = Mat3::Identity();
  Vec3 shift = Vec3::Zero();
  if (auto v = t.optional("scale")) s = v->positive();
  Mat3 A = Mat3::Identity();
  if (auto m = t.optional("matrix")) { // a general linear map, rows
    for (std::size_t r = 0; r < 3; ++r) {
      const Vec3 row = m->at(r).vec3();
      A.row(static_cast<Eigen::Index>(r)) = row.transpose();
    }
    if (m->size() != 3) m->fail("must have 3 rows");
    if (!(std::abs(A.determinant()) > 1e-12)) m->fail("is singular");
  }
  if (auto r = t.optional("rotate")) R = read_rotation(*r).toRotationMatrix();
  if (auto v = t.optional("translate")) shift = v->vec3();
  t.finish();
  transform_vertices(c, [&](const Vec3& x) { return Vec3(R * (A * (s * x)) + shift); });
}
} // namespace detail

namespace detail {
/// The TagMap of a file mesh's "tags": {"by_name": {name: material}, "by_id": {"3": material},
/// "default": material}; materials by their scene names (every scene material is copied into it).
inline TagMap read_tag_map(const std::optional<JsonNode>& t,
                           const std::map<std::string, Material>& materials) {
  TagMap out;
  std::map<std::string, int> index;
  for (const auto& [name, m] : materials) {
    index[name] = static_cast<int>(out.materials.size());
    out.materials.push_back(m);
  }
  auto material = [&](const JsonNode& v) {
    const std::string name = v.string();
    const auto it = index.find(name);
    if (it == index.end()) v.fail("unknown material \"" + name + "\" (not in /materials)");
    return it->second;
  };
  if (!t) return out;
  if (auto d = t->optional("default")) out.default_material = material(*d);
  if (auto n = t->optional("by_name")) {
    n->require_object();
    for (const auto& item : n->json().items())
      out.by_name[item.key()] = TagRule{material((*n)[item.key()]), std::nullopt};
  }
  if (auto n = t->optional("by_id")) {
    n->require_object();
    for (const auto& item : n->json().items()) {
      int id = 0;
      const auto& k = item.key();
      const auto r = std::from_chars(k.data(), k.data() + k.size(), id);
      if (r.ec != std::errc{} || r.ptr != k.data() + k.size())
        (*n)[k].fail("key must be an integer file tag (got \"" + k + "\")");
      out.by_id[id] = TagRule{material((*n)[k]), std::nullopt};
    }
  }
  if (auto r = t->optional("require_rule")) out.require_rule = r->boolean();
  t->finish();
  return out;
}

/// A "file" mesh: .msh (gmsh 2.2 / 4.1 with physical groups), .obj, .ply, TetGen .node/.ele (the
/// path without extension, or the .node / .ele file); relative paths from `base_dir`.
inline SimplicialComplex read_mesh_file(const JsonNode& f, const TagMap& tags,
                                        const std::filesystem::path& base_dir) {
  std::filesystem::path path(f.string());
  if (path.is_relative()) path = base_dir / path;
  const std::string ext = path.extension().string();
  const auto exists = [&](const std::filesystem::path& p) {
    if (!std::filesystem::exists(p)) f.fail("mesh file \"" + p.string() + "\" does not exist");
  };
  try {
    if (ext == ".msh" || ext == ".obj" || ext == ".ply") {
      exists(path);
      if (ext == ".msh") return read_msh(path.string(), tags);
      if (ext == ".obj") return read_obj(path.string(), tags);
      return read_ply(path.string(), tags);
    }
    if (!ext.empty() && ext != ".node" && ext != ".ele")
      f.fail("unknown mesh file type \"" + ext + "\" (.msh, .obj, .ply, TetGen .node / .ele)");
    std::filesystem::path stem = path; // TetGen: base name
    if (!ext.empty()) stem.replace_extension();
    exists(std::filesystem::path(stem.string() + ".node"));
    return read_tetgen(stem.string(), tags);
  } catch (const scene_error&) {
    throw;
  } catch (const std::exception& e) { // io_error with file:line, missing_simplex_error, ...
    f.fail(e.what());
  }
}
} // namespace detail

/// One "meshes" entry: generated or read from a file, tagged with its material, transformed.
inline SimplicialComplex read_mesh(const JsonNode& e, const std::map<std::string, Material>& materials,
                                   const std::filesystem::path& base_dir = {}) {
  (void)e.has("name"); // name and attach: read by read_meshes
  (void)e.has("attach");
  SimplicialComplex c;
  if (auto f = e.optional("file")) {
    if (e.has("generator")) e["generator"].fail("a mesh has either \"generator\" or \"file\"");
    c = detail::read_mesh_file(*f, detail::read_tag_map(e.optional("tags"), materials), base_dir);
  } else {
    GenerateOptions o;
    if (auto m = e.optional("material")) {
      const std::string name = m->string();
      const auto it = materials.find(name);
      if (it == materials.end()) m->fail("unknown material \"" + name + "\" (not in /materials)");
      o.material = it->second;
    }
    const std::string g =
        e["generator"].choice({"polyline", "helix", "circle", "rectangle", "disk", "polygon", "cylinder",
                               "sphere", "box", "explicit", "tetmesh"});
    if (g != "tetmesh") {
      c = detail::generate_mesh(e, g, o);
    } else {
      if (!scene_tet_mesher())
        e["generator"].fail("\"tetmesh\" needs CGAL Mesh_3, which this program was built without "
                            "(<anydim/scene/tetmesh.hpp>, install_scene_tetmesh())");
      c = scene_tet_mesher()(e, o, [&](const JsonNode& n) { return read_mesh(n, materials, base_dir); });
    }
  }
  if (auto t = e.optional("transform")) detail::apply_transform(c, *t);
  e.finish();
  return c;
}

namespace detail {
/// "attach": {"vertex": selection on this mesh, "to": [x, y, z] | selection on the meshes before it}:
/// translates the mesh so that the (one) selected vertex lands on the target point, where the weld
/// joins them.
inline void attach(SimplicialComplex& c, const JsonNode& at, const SceneMeshes& before) {
  SceneMeshes self;
  self.mesh = c; // selections by position on this mesh alone
  const auto one = [](const JsonNode& n, const SceneMeshes& m) {
    const auto v = read_selection(n, m);
    if (v.size() != 1) n.fail("must select exactly one vertex (selects " + std::to_string(v.size()) + ")");
    return m.mesh.position(v.front());
  };
  const Vec3 from = one(at["vertex"], self);
  const JsonNode to = at["to"];
  Vec3 target;
  if (to.json().is_array()) {
    target = to.vec3();
  } else {
    if (before.names.empty()) to.fail("the first mesh has nothing to attach to");
    target = one(to, before);
  }
  at.finish();
  const Vec3 d = target - from;
  transform_vertices(c, [&](const Vec3& x) { return Vec3(x + d); });
}
} // namespace detail

/// All meshes of a scene, welded into one conforming mesh (vertices within "weld_tolerance"), then
/// validated (validate_mesh: duplicate vertices, degenerate or inverted simplices, T-junctions), a
/// problem being a scene_error at /meshes.
inline SceneMeshes read_meshes(const JsonNode& root, const std::filesystem::path& base_dir = {}) {
  const auto materials = read_materials(root);
  const double tol = root.optional("weld_tolerance") ? root["weld_tolerance"].non_negative() : 1e-9;
  const JsonNode meshes = root["meshes"];
  meshes.require_array();
  if (meshes.size() == 0) meshes.fail("needs at least one mesh");
  SceneMeshes out;
  for (const JsonNode& e : meshes.elements()) {
    std::string name = "mesh" + std::to_string(out.names.size());
    if (auto n = e.optional("name")) {
      name = n->string();
      if (out.find(name) >= 0) n->fail("duplicate mesh name \"" + name + "\"");
    }
    SimplicialComplex c = read_mesh(e, materials, base_dir);
    if (auto at = e.optional("attach")) detail::attach(c, *at, out);
    if (out.names.empty()) {
      out.mesh = std::move(c);
      std::vector<int> all(static_cast<std::size_t>(out.mesh.vertex_count()));
      std::iota(all.begin(), all.end(), 0);
      out.vertices.push_back(std::move(all));
    } else {
      out.vertices.push_back(merge_into(out.mesh, c, tol));
    }
    out.names.push_back(std::move(name));
  }
  try {
    ValidationOptions vo;
    vo.allow_unreferenced = false;
    validate_mesh(out.mesh, vo);
  } catch (const std::exception& e) {
    meshes.fail(std::string("the merged mesh is not valid: ") + e.what());
  }
  return out;
}

} // namespace anydim
#endif // ANYDIM_HAS_JSON
