#pragma once
// The scene format's "tetmesh" generator: CGAL Mesh_3 tets (mesh/cgal_mesh3.hpp) of an implicit shape
// or of the inside of a closed surface given as a nested mesh entry (a generator or a file). Include it
// in ONE translation unit of a program and call install_scene_tetmesh() before reading scenes: the
// scene reader reaches it through scene_tet_mesher() (scene/meshes.hpp) and stays free of Mesh_3's
// compile cost everywhere else (the runner compiles it in apps/tetmesh.cpp).
//
//   {"generator": "tetmesh", "material": "rubber",
//    "shape": {"sphere": {"centre": [x, y, z], "radius": r}}
//           | {"ellipsoid": {"centre": [..], "radii": [a, b, c]}}
//           | {"torus": {"centre": [..], "major": R, "minor": r}}          (about the z axis)
//           | {"surface": {mesh entry: "generator" or "file", "transform"}}  (closed, oriented),
//    "cell_size": 0.1, "facet_size": 0.1, "facet_distance": 0.01, "facet_angle": 25,
//    "cell_radius_edge_ratio": 3, "perturb": true, "exude": true}
// Sizes are absolute lengths in metres (Mesh3Sizing's defaults). The tets are positively oriented and
// tagged with the entry's material; "transform" applies afterwards as for every mesh.
// Reproducibility: Mesh_3's refinement order depends on the process's memory layout (a few tets
// differ between two programs meshing the same shape), so each distinct shape and sizing is meshed
// once per process and reused: a scene read twice gets the same tets. Across processes (a run and
// its --resume) the mesh is the same when the programs do the same work before meshing; a mesh that
// must never change belongs in a file (mesh/io: .msh, TetGen).
// Requires anydim::cgal and anydim::json.
#include <anydim/mesh/cgal_mesh3.hpp>
#include <anydim/mesh/implicit_concepts.hpp>
#include <anydim/scene/meshes.hpp>

#if defined(ANYDIM_HAS_CGAL) && defined(ANYDIM_HAS_JSON)

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <string>

namespace anydim {
namespace detail {
inline Mesh3Sizing read_mesh3_sizing(const JsonNode& e) {
  Mesh3Sizing s;
  if (auto v = e.optional("cell_size")) s.cell_size = v->positive();
  if (auto v = e.optional("facet_size")) s.facet_size = v->positive();
  if (auto v = e.optional("facet_distance")) s.facet_distance = v->positive();
  if (auto v = e.optional("facet_angle")) {
    s.facet_angle = v->positive();
    if (s.facet_angle > 30) v->fail("must be <= 30 degrees (Mesh_3 terminates only then)");
  }
  if (auto v = e.optional("cell_radius_edge_ratio")) {
    s.cell_radius_edge_ratio = v->positive();
    if (s.cell_radius_edge_ratio < 2) v->fail("must be >= 2 (Mesh_3 terminates only then)");
  }
  if (auto v = e.optional("perturb")) s.perturb = v->boolean();
  if (auto v = e.optional("exude")) s.exude = v->boolean();
  return s;
}

/// The tets of one shape and sizing (untagged), meshed once per process (header comment).
inline SimplicialComplex memoized_tetmesh(const std::string& key,
                                          const std::function<SimplicialComplex()>& mesh) {
  static std::mutex m;
  static std::map<std::string, SimplicialComplex> done;
  {
    const std::lock_guard<std::mutex> lock(m);
    if (const auto it = done.find(key); it != done.end()) return it->second;
  }
  SimplicialComplex c = mesh();
  const std::lock_guard<std::mutex> lock(m);
  return done.try_emplace(key, std::move(c)).first->second;
}

/// A copy of the untagged tets c with every tet tagged by the entry's material (unless o.tag is false).
inline SimplicialComplex tag_tets(const SimplicialComplex& c, const GenerateOptions& o) {
  SimplicialComplex out = start_mesh(o);
  for (const Vec3& x : c.positions())
    out.add_vertex(x);
  for (const auto& t : c.simplices<3>())
    add_tagged<3>(out, t, o);
  return out;
}

template <
    class = void> // compiled only where installed (a TU that merely includes this header pays no Mesh_3)
SimplicialComplex scene_tetmesh(const JsonNode& e, const GenerateOptions& o,
                                const std::function<SimplicialComplex(const JsonNode&)>& nested) {
  const Mesh3Sizing s = read_mesh3_sizing(e);
  const JsonNode shape = e["shape"];
  shape.require_object();
  if (shape.json().size() != 1)
    shape.fail("needs exactly one of \"sphere\", \"ellipsoid\", \"torus\", \"surface\"");
  std::ostringstream key; // the sizing and the shape (a surface by its geometry, not its file name)
  key.precision(17);
  key << s.facet_angle << ' ' << s.facet_size << ' ' << s.facet_distance << ' ' << s.cell_radius_edge_ratio
      << ' ' << s.cell_size << ' ' << s.perturb << s.exude << ' ' << s.relative_error_bound << ' ';
  const GenerateOptions untagged{o.material, false};
  SimplicialComplex c;
  auto mesh = [&](const JsonNode& at, auto&& f, const Vec3& inside, double bound) {
    key << shape.json().dump();
    try {
      c = memoized_tetmesh(key.str(), [&] { return mesh_implicit(f, inside, bound, s, untagged); });
    } catch (const input_error& x) {
      at.fail(x.what());
    }
  };
  if (auto n = shape.optional("sphere")) {
    const Vec3 x0 = (*n)["centre"].vec3();
    const double r = (*n)["radius"].positive();
    n->finish();
    mesh(*n, SphereFunction{x0, r}, x0, 1.1 * r);
  } else if (auto n = shape.optional("ellipsoid")) {
    const Vec3 x0 = (*n)["centre"].vec3();
    const JsonNode rn = (*n)["radii"];
    (void)rn.numbers(3);
    const Vec3 r(rn.at(0).positive(), rn.at(1).positive(), rn.at(2).positive());
    n->finish();
    // |(x - x0) / r| - 1 scaled by the smallest semi-axis: negative exactly inside
    mesh(
        *n, [x0, r](const Vec3& x) { return ((x - x0).cwiseQuotient(r).norm() - 1.0) * r.minCoeff(); }, x0,
        1.1 * r.maxCoeff());
  } else if (auto n = shape.optional("torus")) {
    const Vec3 x0 = (*n)["centre"].vec3();
    const double R = (*n)["major"].positive(), r = (*n)["minor"].positive();
    if (!(r < R)) (*n)["minor"].fail("must be < major (a ring torus)");
    n->finish();
    // the bounding sphere is centred in the tube (CGAL needs its centre inside the solid)
    mesh(
        *n,
        [x0, R, r](const Vec3& x) {
          const Vec3 d = x - x0;
          return std::hypot(std::hypot(d.x(), d.y()) - R, d.z()) - r;
        },
        x0 + Vec3(R, 0, 0), 1.05 * (2 * R + r));
  } else if (auto n = shape.optional("surface")) {
    const SimplicialComplex surface = nested(*n);
    if (surface.count<2>() == 0) n->fail("the surface has no triangles");
    key << "surface";
    for (const Vec3& x : surface.positions())
      key << ' ' << x.x() << ' ' << x.y() << ' ' << x.z();
    for (const auto& t : surface.simplices<2>())
      key << ' ' << t[0] << ' ' << t[1] << ' ' << t[2];
    try {
      c = memoized_tetmesh(key.str(), [&] { return mesh_surface_interior(surface, s, untagged); });
    } catch (const input_error& x) {
      n->fail(x.what());
    }
  } else {
    shape.fail("needs exactly one of \"sphere\", \"ellipsoid\", \"torus\", \"surface\"");
  }
  shape.finish();
  if (c.count<3>() == 0) e.fail("Mesh_3 produced no tetrahedra (a size larger than the shape?)");
  return tag_tets(c, o);
}
} // namespace detail

/// Makes the scene reader's "tetmesh" generator available (scene_tet_mesher()). A template for the
/// same reason as detail::scene_tetmesh: the call instantiates Mesh_3, the include does not.
template <class = void>
void install_scene_tetmesh() {
  scene_tet_mesher() = &detail::scene_tetmesh<>;
}

} // namespace anydim

#endif
