// Scene files as a whole: tags by selection, connection overrides, fixed sets, keyframed scripts,
// simulation / ground / contact / checks, variants and --set overrides; 41 malformed scenes, each a
// scene_error naming the JSON pointer of the bad value; and a scene run through SceneSimulation with
// its checks (a cantilever rod clamped at one end sags under gravity by the amount beam theory gives).
#include <anydim/precompiled/elastic.hpp>
#include <anydim/scene.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#if defined(ANYDIM_HAS_JSON)
using namespace anydim;

namespace {
// A 0.2 m x 0.2 m plate (4 x 4 cells) with a rod standing on its centre, welded.
const char* plate_and_rod = R"({
  "name": "plate_rod",
  "materials": {"rubber": {"young": 1e6, "density": 1000, "thickness": 2e-3, "rod_radius": 2e-3},
                "steel": {"young": 2e11, "density": 7800, "rod_radius": 1e-3}},
  "meshes": [
    {"name": "plate", "generator": "rectangle", "size": [0.2, 0.2], "cells": [4, 4], "material": "rubber",
     "transform": {"translate": [-0.1, -0.1, 0]}},
    {"name": "rod", "generator": "polyline", "points": [[0, 0, 0], [0, 0, 0.05], [0, 0, 0.1]], "material": "rubber"}
  ],
  "connections": {"all": {"twist_stiffness": 1, "bending_stiffness": 2}},
  "fixed": {"mesh": "plate", "extreme": [-1, 0, 0]},
  "simulation": {"dt": 0.01, "frames": 20, "quick_frames": 3}
})";

nlohmann::json base() {
  return parse_json_text(plate_and_rod);
}
} // namespace

TEST_CASE("scene file: meshes, selections, connection settings and fixed sets") {
  const SceneSpec s = read_scene(base());
  CHECK(s.name == "plate_rod");
  CHECK(s.mesh().vertex_count() == 25 + 2);
  // one rod-shell point connection at the plate's centre, with the "all" stiffnesses
  REQUIRE(s.connections.connections.size() == 1);
  const Connection& c = s.connections.connections.front();
  CHECK(c.type == ConnectionType::point);
  CHECK(s.connections.pair_name(c) == "rod-shell");
  CHECK(*c.settings.twist_stiffness == 1.0);
  CHECK(*c.settings.bending_stiffness == 2.0);
  // the plate's x = -0.1 edge: 5 vertices
  CHECK(s.fixed.size() == 5);
  for (int v : s.fixed)
    CHECK(std::abs(s.mesh().position(v).x() + 0.1) < 1e-12);
  CHECK(s.frames == 20);
  CHECK(s.quick_frames == 3);
}

TEST_CASE("scene file: tags by selection retag simplices, overrides by pair and selection") {
  nlohmann::json j = base();
  // the plate's middle row of edges (y = 0) becomes a steel rod embedded in the shell
  j["tags"] = nlohmann::json::parse(
      R"([{"select": {"mesh": "plate", "box": {"min": [-1, -1e-9, -1], "max": [1, 1e-9, 1]}},
                                          "model": "rod", "material": "steel"}])");
  j["connections"]["overrides"] = nlohmann::json::parse(
      R"([{"type": "curve", "curve_stiffness": 7}, {"type": "point", "pair": "rod-shell", "select": {"nearest": [0, 0, 0]}, "hard": false}])");
  const SceneSpec s = read_scene(j);
  CHECK(s.mesh().tagged<1>().size() == 2 + 4); // the standing rod's 2 edges + the embedded row's 4
  bool curve = false;
  for (const auto& c : s.connections.connections)
    if (c.type == ConnectionType::curve) {
      curve = true;
      CHECK(*c.settings.curve_stiffness == 7.0);
    }
  CHECK(curve);
  CHECK(s.connections.count(ConnectionType::curve) == 2); // the row, cut in two by the standing rod
}

// The umbrella's keys: a polygon canopy, a rib along its own edges with a stretcher hinged to it (rod
// junctions direct, overrides by component), a tension-field membrane and the projection rule.
TEST_CASE("scene file: polygon canopy, direct rod junctions, overrides by component, tension field") {
  const char* text = R"({
    "name": "rib",
    "materials": {"cloth": {"young": 1e6, "thickness": 2e-4, "tension_field": true},
                  "steel": {"young": 2e11, "rod_radius": 1e-3}},
    "meshes": [{"name": "canopy", "generator": "polygon", "radius": 0.5, "sides": 6, "cells": 4, "dome": 0.1,
                "material": "cloth"},
               {"name": "stretcher", "generator": "polyline", "points": [[0.25, 0, 0.075], [0, 0, -0.2]],
                "material": "steel"}],
    "tags": [{"select": {"mesh": "canopy", "plane": [{"point": [0, 0, 0], "normal": [0, 1, 0]},
              {"point": [0, 0, 0], "normal": [0, -1, 0]}, {"point": [0, 0, 0], "normal": [1, 0, 0]}]},
              "model": "rod", "material": "steel"}],
    "connections": {"rod_junctions": "direct",
                    "overrides": [{"type": "point", "component": {"mesh": "stretcher"}, "bending_stiffness": 0.5}]},
    "simulation": {"projection": "absolute", "exact_hessian_first": false}
  })";
  const SceneSpec s = read_scene(parse_json_text(text));
  CHECK(s.mesh().vertex_count() == 1 + 6 * 4 * 5 / 2 + 1);
  CHECK(s.mesh().tagged<2>().size() == 6 * 16);
  CHECK(s.mesh().tagged<1>().size() == 4 + 1); // the rib (4 edges) and the stretcher
  // rib pieces (split at the joint) connected directly, the stretcher to the rib; no rod-shell point
  CHECK(s.connections.count(ConnectionType::point, "rod-rod") == 2);
  CHECK(s.connections.count(ConnectionType::point, "rod-shell") == 0);
  CHECK(s.connections.count(ConnectionType::curve, "rod-shell") == 2);
  int hinged = 0;
  for (const auto& c : s.connections.connections)
    if (c.type == ConnectionType::point) {
      const bool stretcher =
          s.connections.components.model(c.components[1]) == Model::Rod &&
          s.connections.components.list[static_cast<std::size_t>(c.components[1])].simplices.size() == 1;
      CHECK(c.settings.bending_stiffness.has_value() == stretcher); // the rib-rib joint keeps the default
      if (stretcher) {
        CHECK(*c.settings.bending_stiffness == 0.5);
        ++hinged;
      }
    }
  CHECK(hinged == 1);
  CHECK(s.shell_settings.at("cloth").tension_field);
  CHECK(s.integrator.projection == HessianProjection::absolute);
  CHECK_FALSE(s.integrator.exact_hessian_first);
}

// The material key reaches the model's membrane: the canopy alone, shrunk by 10 % in its plane, stores
// no elastic energy with tension_field (slack everywhere; the hinge angles do not change under a
// uniform scaling) and the plain membrane's compression energy without it.
TEST_CASE("scene file: tension_field makes a compressed canopy store no membrane energy") {
  for (const bool relaxed : {false, true}) {
    nlohmann::json j = parse_json_text(R"({"name": "cloth",
      "materials": {"cloth": {"young": 1e6, "thickness": 2e-4}},
      "meshes": [{"name": "c", "generator": "polygon", "radius": 0.5, "sides": 6, "cells": 4, "material": "cloth"}]})");
    j["materials"]["cloth"]["tension_field"] = relaxed;
    const SceneSpec s = read_scene(j);
    SceneSimulation sim(s);
    Eigen::VectorXd q = sim.dofs();
    q *= 0.9;
    sim.integrator().set_state(q, Eigen::VectorXd::Zero(q.size()));
    const double e = sim.integrator().elastic_energy();
    CAPTURE(relaxed);
    if (relaxed)
      CHECK(e == 0.0);
    else // Gingold's membrane at G = -0.095 I: (mu + lambda) h tr^2 G / 2 + ... summed over the area
      CHECK(e > 1e-3);
  }
}

TEST_CASE("scene file: a keyframed rigid script interpolates linearly and smoothly, then holds") {
  nlohmann::json j = base();
  j["scripts"] = nlohmann::json::parse(R"([{"select": {"mesh": "rod", "extreme": [0, 0, 1]},
    "pivot": [0, 0, 0], "interpolation": "smooth",
    "keyframes": [{"time": 1, "translate": [0, 0, 0.1]}, {"time": 2, "translate": [0, 0, 0.1],
                  "rotate": {"axis": [0, 1, 0], "degrees": 90}}]}])");
  const SceneSpec s = read_scene(j);
  REQUIRE(s.scripts.size() == 1);
  const RigidScript& r = s.scripts.front();
  REQUIRE(r.vertices.size() == 1);
  const Vec3 x0(0, 0, 0.1);
  CHECK((r.position(x0, 0.0) - x0).norm() < 1e-15);               // implicit identity keyframe at t = 0
  CHECK((r.position(x0, 0.5) - Vec3(0, 0, 0.15)).norm() < 1e-15); // smoothstep(0.5) = 0.5
  CHECK((r.position(x0, 0.25) - Vec3(0, 0, 0.1 + 0.1 * 0.15625)).norm() < 1e-15); // 3u^2 - 2u^3 at 1/4
  // at t = 2: rotated by 90 degrees about y through the origin, then lifted: (0.1, 0, 0) + (0, 0, 0.1)
  CHECK((r.position(x0, 2.0) - Vec3(0.1, 0, 0.1)).norm() < 1e-15);
  CHECK((r.position(x0, 5.0) - r.position(x0, 2.0)).norm() == 0.0); // holds after the last keyframe
}

TEST_CASE("scene file: variants and --set patch the document by JSON pointer") {
  nlohmann::json j = base();
  j["variants"] = nlohmann::json::parse(
      R"({"stiff": {"description": "x", "set": {"/connections/all/bending_stiffness": 100}}})");
  CHECK(scene_variants(j) == std::vector<std::string>{"stiff"});
  nlohmann::json v = j;
  apply_variant(v, "stiff");
  apply_set(v, "/simulation/dt=0.005");
  apply_set(v, "/name=renamed");
  const SceneSpec s = read_scene(v);
  CHECK(s.name == "renamed");
  CHECK(s.integrator.dt == 0.005);
  CHECK(*s.connections.connections.front().settings.bending_stiffness == 100.0);
  nlohmann::json u = j;
  CHECK_THROWS_AS(apply_variant(u, "soft"), scene_error);
  CHECK_THROWS_AS(apply_set(u, "simulation/dt=1"), scene_error); // not a pointer
}

TEST_CASE("scene file: malformed scenes are scene_errors naming the JSON pointer") {
  struct Bad {
    const char* pointer; // the member to set (JSON pointer)
    const char* value;   // its JSON value
    const char* where;   // the JSON pointer the error must name
  };
  const Bad cases[] = {
      {"/tags", R"([{"select": {"mesh": "plate"}, "model": "membrane", "material": "rubber"}])",
       "/tags/0/model"},
      {"/tags", R"([{"select": {"mesh": "plate"}, "model": "rod", "material": "wood"}])", "/tags/0/material"},
      {"/tags",
       R"([{"select": {"box": {"min": [5, 5, 5], "max": [6, 6, 6]}}, "model": "rod", "material": "steel"}])",
       "/tags/0/select"},
      {"/tags", R"([{"select": {"mesh": "rod"}, "model": "solid", "material": "steel"}])", "/tags/0/select"},
      {"/tags", R"([{"select": {"msh": "plate"}, "model": "rod", "material": "steel"}])",
       "/tags/0/select/msh"},
      {"/tags", R"([{"select": {"mesh": "plate"}, "model": "rod"}])", "/tags/0"},
      {"/tags",
       R"([{"select": {"box": {"min": [1, 0, 0], "max": [0, 1, 1]}}, "model": "rod", "material": "steel"}])",
       "/tags/0/select/box/max/0"},
      {"/connections/overrides", R"([{"type": "curve", "curve_stiffness": 1}])", "/connections/overrides/0"},
      {"/connections/overrides", R"([{"pair": "rod-solid", "hard": true}])", "/connections/overrides/0"},
      {"/connections/overrides", R"([{"type": "point", "twist_stiffness": -1}])",
       "/connections/overrides/0/twist_stiffness"},
      {"/connections/overrides", R"([{"type": "point", "stifness": 1}])",
       "/connections/overrides/0/stifness"},
      {"/connections/rod_junctions", R"("sideways")", "/connections/rod_junctions"},
      {"/meshes/0/generator", R"("tetmesh")", "/meshes/0/generator"}, // not installed in this program
      {"/connections/overrides", R"([{"component": {"mesh": "plate"}, "twist": 3}])",
       "/connections/overrides/0/twist"},
      {"/materials/rubber/tension_field", R"("yes")", "/materials/rubber/tension_field"},
      {"/simulation/projection", R"("flip")", "/simulation/projection"},
      {"/connections/overrides", R"([{"type": "line"}])", "/connections/overrides/0/type"},
      {"/connections/overrides", R"([{"id": 3, "hard": true}])", "/connections/overrides/0/id"},
      {"/connections/all", R"({"bending_stiffness": "stiff"})", "/connections/all/bending_stiffness"},
      {"/connections/solid_vertex", R"("nearest")", "/connections/solid_vertex"},
      {"/fixed", R"({"vertices": [0, 99]})", "/fixed/vertices/1"},
      {"/fixed", R"({"sphere": {"centre": [1, 1, 1], "radius": 0.01}})", "/fixed"},
      {"/fixed", R"({"plane": {"point": [0, 0, 0], "normal": [0, 0, 0]}})", "/fixed/plane/normal"},
      {"/fixed", R"({"mesh": "disk"})", "/fixed/mesh"},
      {"/scripts", R"([{"select": {"mesh": "rod"}, "keyframes": []}])", "/scripts/0/keyframes"},
      {"/scripts", R"([{"select": {"mesh": "rod"}, "keyframes": [{"time": 1}, {"time": 0.5}]}])",
       "/scripts/0/keyframes/1/time"},
      {"/scripts",
       R"([{"select": {"mesh": "rod"}, "keyframes": [{"time": 1, "rotate": {"axis": [0, 0, 0], "degrees": 9}}]}])",
       "/scripts/0/keyframes/0/rotate/axis"},
      {"/scripts", R"([{"select": {"mesh": "rod"}, "interpolation": "cubic", "keyframes": [{"time": 1}]}])",
       "/scripts/0/interpolation"},
      {"/scripts", R"([{"select": {"mesh": "rod"}, "keyframes": [{"time": -1}]}])",
       "/scripts/0/keyframes/0/time"},
      {"/simulation/dt", "0", "/simulation/dt"},
      {"/simulation/frames", "0", "/simulation/frames"},
      {"/simulation/quick_frames", "50", "/simulation/quick_frames"},
      {"/simulation/linear_solver", R"("pardiso")", "/simulation/linear_solver"},
      {"/simulation/gravity", "[0, -9.81]", "/simulation/gravity"},
      {"/ground", R"({"normal": [0, 0, 0]})", "/ground/normal"},
      {"/ground", R"({"stiffness": -5})", "/ground/stiffness"},
      {"/contact", R"({"exclude": [["plate", "rod"]]})", "/contact/exclude/0"},
      {"/contact", R"({"exclude": [["plate", "lid"]]})", "/contact/exclude/0/1"},
      {"/contact", R"({"thickness": 0})", "/contact/thickness"},
      {"/checks",
       R"([{"name": "a", "reason": "b", "quantity": "centroid", "select": {"mesh": "rod"}, "component": "z"}])",
       "/checks/0"},
      {"/checks", R"([{"name": "a", "reason": "b", "quantity": "speed", "min": 0}])", "/checks/0/quantity"},
      {"/checks",
       R"([{"name": "a", "reason": "b", "quantity": "centroid", "select": {"mesh": "rod"}, "component": "w", "min": 0}])",
       "/checks/0/component"},
      {"/checks",
       R"([{"name": "a", "reason": "b", "quantity": "result", "result": "frames", "min": 2, "max": 1}])",
       "/checks/0/max"},
      {"/output", R"({"every": -1})", "/output/every"},
      {"/name", R"("a/b")", "/name"},
      {"/meshes/1/file", R"("does_not_exist.obj")", "/meshes/1/file"},
      {"/meshes/1/file", R"("mesh.stl")", "/meshes/1/file"},
      {"/meshes/1",
       R"({"generator": "polyline", "points": [[0.025, 0, 0], [0.025, 0, 0.1]], "material": "rubber"})",
       "/meshes"},
      {"/meshes/1", R"({"name": "plate", "generator": "circle", "radius": 1, "segments": 8})",
       "/meshes/1/name"},
      {"/meshes/1",
       R"({"generator": "circle", "radius": 1, "segments": 8, "attach": {"vertex": {"extreme": [0, 1, 0]}, "to": {"mesh": "plate", "extreme": [0, 0, 1]}}})",
       "/meshes/1/attach/to"},
      {"/unknown_key", "1", "/unknown_key"},
  };
  int n = 0;
  for (const Bad& b : cases) {
    nlohmann::json j = base();
    if (std::string(b.pointer) == "/meshes/1/file") j["meshes"][1] = nlohmann::json::object();
    j[nlohmann::json::json_pointer(b.pointer)] = nlohmann::json::parse(b.value);
    CAPTURE(b.pointer);
    CAPTURE(b.value);
    try {
      (void)read_scene(j, std::filesystem::path(ANYDIM_TEST_DATA));
      FAIL("no error");
    } catch (const scene_error& e) {
      CAPTURE(e.what());
      CHECK(e.path() == b.where);
      ++n;
    }
  }
  CHECK(n == static_cast<int>(std::size(cases)));
}

TEST_CASE("scene file: a T-junction in the merged mesh is a scene_error at /meshes") {
  // a rod standing on the midpoint of a plate edge that is not a vertex of the plate
  nlohmann::json j = base();
  j["meshes"][1] = nlohmann::json::parse(
      R"({"generator": "polyline", "points": [[-0.075, -0.1, 0], [-0.075, -0.1, 0.1]], "material": "rubber"})");
  try {
    (void)read_scene(j);
    FAIL("no error");
  } catch (const scene_error& e) {
    CHECK(e.path() == "/meshes");
    CHECK(std::string(e.what()).find("not valid") != std::string::npos);
  }
}

TEST_CASE("scene simulation: a clamped steel cantilever sags by the Euler-Bernoulli tip deflection") {
  // A 0.5 m steel rod (E = 2e11, r = 2 mm, 20 edges of h = 2.5 cm) clamped by pinning its first
  // edge [-h, 0] (both vertices and the material angle), under gravity, brought to rest by mass
  // damping: the tip deflection is w = q L^4 / (8 E I), q = rho A g, with the discrete elastic rod's
  // clamp at the clamped edge's midpoint, L = 0.5 + h / 2 (measured: the sag for 10 / 20 / 40 edges is
  // 1.21 / 1.10 / 1.05 times the one for L = 0.5, i.e. (1 + h / 2L)^4). Against that L the measured
  // difference is 0.13 % (the discretisation's O(h^2) and the small-deflection assumption, w / L =
  // 0.6 %); the check allows 1 %.
  const double h = 0.5 / 20, L = 0.5 + h / 2, r = 2e-3, E = 2e11, rho = 7800, g = 9.81;
  const double A = std::numbers::pi * r * r, I = std::numbers::pi * r * r * r * r / 4;
  const double w = rho * A * g * L * L * L * L / (8 * E * I);
  nlohmann::json j = parse_json_text(R"({
    "name": "cantilever",
    "materials": {"steel": {"young": 2e11, "poisson": 0.3, "density": 7800, "rod_radius": 2e-3}},
    "meshes": [{"name": "rod", "generator": "polyline", "points": [[-0.025, 0, 0], [0, 0, 0], [0.5, 0, 0]],
                "material": "steel"}],
    "simulation": {"dt": 0.01, "frames": 200, "mass_damping": 40},
    "output": {"every": 0}
  })");
  // 20 edges: replace the polyline by a subdivided one (clamped by the first two vertices)
  auto& pts = j["meshes"][0]["points"];
  pts = nlohmann::json::array({{-h, 0, 0}});
  for (int i = 0; i <= 20; ++i)
    pts.push_back({h * i, 0, 0});
  j["fixed"] = nlohmann::json::parse(R"({"box": {"min": [-1, -1, -1], "max": [0, 1, 1]}})");
  j["checks"] = nlohmann::json::array({{{"name", "tip sag"},
                                        {"reason", "Euler-Bernoulli"},
                                        {"quantity", "displacement"},
                                        {"select", {{"extreme", {1, 0, 0}}}},
                                        {"component", "z"},
                                        {"min", -1.01 * w},
                                        {"max", -0.99 * w}}});
  const SceneSpec s = read_scene(j);
  SceneSimulation sim(s);
  for (int f = 0; f < s.frames; ++f)
    (void)sim.step_frame();
  const auto out = sim.check_outcomes();
  REQUIRE(out.size() == 1);
  CAPTURE(out.front().describe());
  CHECK(out.front().passed);
  const auto res = sim.results();
  CHECK(res.at("frames") == 200);
  CHECK(res.at("rod_edges") == 21);
  CHECK(std::isfinite(res.at("final_energy")));
}
#endif
