// CGAL Mesh_3 tet meshing (the only test TU that includes cgal_mesh3.hpp: it is expensive to compile),
// and the scene format's "tetmesh" generator built on it (scene/tetmesh.hpp).
#include <anydim/mesh.hpp>
#include <anydim/mesh/cgal_mesh3.hpp>
#include <anydim/scene/scene_file.hpp>
#include <anydim/scene/tetmesh.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace anydim;

#if defined(ANYDIM_HAS_CGAL)

namespace {
struct TetStats {
  double volume = 0, min_volume = 1e300;
};
TetStats stats(const SimplicialComplex& c) {
  TetStats s;
  for (int t = 0; t < c.count<3>(); ++t) {
    const double v = signed_volume(c, t);
    s.volume += v;
    s.min_volume = std::min(s.min_volume, v);
  }
  return s;
}
/// The solid's boundary is a closed, orientable 2-manifold sphere (a torus for a ring).
void check_closed_ball_or_ring(const SimplicialComplex& c, bool ring) {
  CHECK(non_manifold_faces<3>(c).empty());
  const auto surf = extract_simplices<2>(c, boundary_faces<3>(c));
  CHECK(boundary_faces<2>(surf.mesh).empty());
  CHECK(non_manifold_faces<2>(surf.mesh).empty());
  CHECK(euler_characteristic(surf.mesh) == (ring ? 0 : 2));
  CHECK(components<3>(c, SimplexFilter::all).count == 1);
}
void check_closed_ball(const SimplicialComplex& c) {
  check_closed_ball_or_ring(c, false);
}
} // namespace

TEST_CASE("Mesh_3 of an implicit sphere: positive tets, volume within 3%, closed boundary") {
  const double r = 1.0;
  Mesh3Sizing s;
  s.facet_size = 0.15;
  s.facet_distance = 0.008;
  s.cell_size = 0.2;
  const auto c = mesh_implicit(SphereFunction{Vec3::Zero(), r}, Vec3::Zero(), 1.2 * r, s);
  MESSAGE("implicit sphere: ", c.vertex_count(), " vertices, ", c.count<3>(), " tets");
  const auto st = stats(c);
  CHECK(st.min_volume > 0);
  // Surface points lie on the sphere; each flat facet cuts off at most facet_distance below it, so the
  // inscribed solid misses at most 4 pi r^2 * facet_distance: relative error <= 3 * 0.008 = 2.4 % < 3 %.
  const double exact = 4.0 / 3 * std::numbers::pi * r * r * r;
  MESSAGE("implicit sphere volume relative error ", (st.volume - exact) / exact);
  CHECK(std::abs(st.volume - exact) <= 0.03 * exact);
  CHECK(st.volume < exact * 1.001); // inscribed: never more (0.1 %: the surface points' location accuracy)
  check_closed_ball(c);
  for (int v : [&] {
         std::vector<int> b;
         for (int f : boundary_faces<3>(c))
           for (int w : c.simplex<2>(f))
             b.push_back(w);
         return b;
       }())
    CHECK(c.position(v).norm() ==
          doctest::Approx(r).epsilon(1e-4)); // relative_error_bound 1e-6 of the radius
  CHECK(c.tagged<3>().size() == static_cast<std::size_t>(c.count<3>()));
  validate_mesh(c);
  CHECK_THROWS_AS(mesh_implicit(SphereFunction{Vec3(5, 0, 0), r}, Vec3::Zero(), 1.2 * r, s), input_error);
}

TEST_CASE("Mesh_3 of a closed triangle surface: fills the icosphere") {
  const auto surface = make_sphere_shell(1.0, 3);
  double enclosed = 0;
  for (const auto& t : surface.simplices<2>())
    enclosed += surface.position(t[0]).dot(surface.position(t[1]).cross(surface.position(t[2]))) / 6;
  Mesh3Sizing s;
  s.facet_size = 0.2;
  s.facet_distance = 0.01;
  s.cell_size = 0.25;
  const auto c = mesh_surface_interior(surface, s);
  MESSAGE("surface interior: ", c.vertex_count(), " vertices, ", c.count<3>(), " tets");
  const auto st = stats(c);
  CHECK(st.min_volume > 0);
  // the remeshed boundary lies on the polyhedron; facets cut off at most facet_distance: <= 3 % of volume
  MESSAGE("surface interior volume relative error ", (st.volume - enclosed) / enclosed);
  CHECK(std::abs(st.volume - enclosed) <= 0.03 * enclosed);
  check_closed_ball(c);
  auto open = make_rectangle_shell(1, 1, 2, 2);
  CHECK_THROWS_WITH_AS(mesh_surface_interior(open, s), doctest::Contains("not closed"), input_error);
}

#if defined(ANYDIM_HAS_JSON)
// The "tetmesh" generator of scene files: each shape's volume against its closed form, and errors
// naming the JSON pointer. A facet lies within facet_distance d = 1 mm of the surface, so the volume
// between them is at most about 3 d / r_min of the shape's (r_min its smallest radius of curvature:
// 6 % for the 5 cm sphere and icosphere, 10 % for the ellipsoid's 3 cm axis, 20 % for the torus's
// 1.5 cm tube); measured 2.5, 3.1, 4.5 and 2.6 %. A wrong shape function (a radius off by 10 %
// changes the volume by 33 %) fails. (A relative check: doctest's Approx adds a scale of 1 to the
// tolerance, which is vacuous for volumes of 1e-4 m^3.)
TEST_CASE("scene generator tetmesh: sphere, ellipsoid, torus, surface; errors at their JSON pointer") {
  install_scene_tetmesh();
  const double pi = std::numbers::pi;
  struct Shape {
    const char* json;
    double volume, r_min;
  };
  const Shape shapes[] = {
      {R"({"sphere": {"centre": [0, 0, 0.1], "radius": 0.05}})", 4.0 / 3 * pi * 0.05 * 0.05 * 0.05, 0.05},
      {R"({"ellipsoid": {"centre": [1, 0, 0], "radii": [0.03, 0.04, 0.06]}})",
       4.0 / 3 * pi * 0.03 * 0.04 * 0.06, 0.03},
      {R"({"torus": {"centre": [0, 1, 0], "major": 0.05, "minor": 0.015}})",
       2 * pi * pi * 0.05 * 0.015 * 0.015, 0.015},
      {R"({"surface": {"generator": "sphere", "radius": 0.05, "subdivisions": 3}})", -1.0, 0.05}};
  for (const Shape& sh : shapes) {
    CAPTURE(sh.json);
    nlohmann::json j = parse_json_text(R"({"name": "t", "materials": {"rubber": {"young": 1e5}},
      "meshes": [{"generator": "tetmesh", "material": "rubber", "cell_size": 0.01, "facet_size": 0.01,
                  "facet_distance": 0.001}]})");
    j["meshes"][0]["shape"] = nlohmann::json::parse(sh.json);
    const SceneSpec spec = read_scene(j);
    const SimplicialComplex& c = spec.mesh();
    const auto st = stats(c);
    CHECK(st.min_volume > 0);
    CHECK(c.tagged<3>().size() == static_cast<std::size_t>(c.count<3>()));
    check_closed_ball_or_ring(c, sh.volume > 0 && std::string(sh.json).find("torus") != std::string::npos);
    double expected = sh.volume;
    if (expected < 0) { // the icosphere's enclosed volume
      const auto ico = make_sphere_shell(0.05, 3);
      expected = 0;
      for (const auto& t : ico.simplices<2>())
        expected += ico.position(t[0]).dot(ico.position(t[1]).cross(ico.position(t[2]))) / 6;
    }
    MESSAGE(sh.json, ": ", c.count<3>(), " tets, volume error ", (st.volume - expected) / expected);
    CHECK(std::abs(st.volume - expected) <= 3 * 0.001 / sh.r_min * expected);
  }
  struct Bad {
    const char* shape;
    const char* where;
  };
  const Bad bad[] = {
      {R"({})", "/meshes/0/shape"},
      {R"({"sphere": {"centre": [0, 0, 0], "radius": 1}, "torus": {}})", "/meshes/0/shape"},
      {R"({"cube": {"size": 1}})", "/meshes/0/shape"},
      {R"({"sphere": {"centre": [0, 0, 0], "radius": -1}})", "/meshes/0/shape/sphere/radius"},
      {R"({"sphere": {"centre": [0, 0], "radius": 1}})", "/meshes/0/shape/sphere/centre"},
      {R"({"sphere": {"centre": [0, 0, 0], "radius": 1, "r": 2}})", "/meshes/0/shape/sphere/r"},
      {R"({"torus": {"centre": [0, 0, 0], "major": 0.1, "minor": 0.2}})", "/meshes/0/shape/torus/minor"},
      {R"({"surface": {"generator": "rectangle", "size": [1, 1], "cells": [2, 2]}})",
       "/meshes/0/shape/surface"}};
  for (const Bad& b : bad) {
    CAPTURE(b.shape);
    nlohmann::json j =
        parse_json_text(R"({"name": "t", "meshes": [{"generator": "tetmesh", "cell_size": 0.5}]})");
    j["meshes"][0]["shape"] = nlohmann::json::parse(b.shape);
    try {
      (void)read_scene(j);
      FAIL("no error");
    } catch (const scene_error& e) {
      CAPTURE(e.what());
      CHECK(e.path() == b.where);
    }
  }
  // one mesh per shape and sizing per process: a scene read again (after meshing other shapes) gets
  // the same tets, tagged with its own material
  nlohmann::json again = parse_json_text(R"({"name": "t", "materials": {"gel": {"young": 3e4}},
    "meshes": [{"generator": "tetmesh", "material": "gel", "cell_size": 0.01, "facet_size": 0.01,
                "facet_distance": 0.001, "shape": {"sphere": {"centre": [0, 0, 0.1], "radius": 0.05}}}]})");
  const SceneSpec first = read_scene(again), second = read_scene(again);
  CHECK(first.mesh().positions() == second.mesh().positions());
  CHECK(first.mesh().simplices<3>() == second.mesh().simplices<3>());
  CHECK(first.mesh().material_at(first.mesh().material<3>(0)).young == 3e4);
  nlohmann::json j = parse_json_text(R"({"name": "t", "meshes": [{"generator": "tetmesh", "facet_angle": 40,
    "shape": {"sphere": {"centre": [0, 0, 0], "radius": 1}}}]})");
  CHECK_THROWS_WITH_AS((void)read_scene(j), doctest::Contains("/meshes/0/facet_angle"), scene_error);
}
#endif

#endif // without CGAL this file has no tests
