// Scene meshes: generators, materials and transforms from JSON, welded into one conforming mesh;
// malformed entries are scene_errors naming their JSON pointer.
#include <anydim/scene.hpp>

#include <doctest/doctest.h>
#include <string>

#if defined(ANYDIM_HAS_JSON)
using namespace anydim;

TEST_CASE("scene meshes: a plate and a rod standing on it weld into one mesh with its materials") {
  const nlohmann::json j = parse_json_text(R"({
    "materials": {"rubber": {"young": 1e7, "density": 1000, "thickness": 5e-3, "rod_radius": 4e-3}},
    "meshes": [
      {"generator": "rectangle", "size": [0.3, 0.3], "cells": [6, 6], "material": "rubber",
       "transform": {"translate": [-0.15, -0.15, 0]}},
      {"generator": "polyline", "points": [[0, 0, 0], [0, 0, 0.1], [0, 0, 0.2]], "material": "rubber"}
    ]})");
  const SimplicialComplex c = read_meshes(JsonNode(j)).mesh;
  // 7 x 7 plate vertices + 2 rod vertices above the shared centre vertex (welded)
  CHECK(c.vertex_count() == 49 + 2);
  CHECK(c.simplices<2>().size() == 72);
  CHECK(c.simplices<1>().size() >= 2);
  CHECK(!c.material_table().empty());
  CHECK(c.material_at(0).young == 1e7);
  CHECK(c.material_at(0).rod_radii[0] == 4e-3);
}

TEST_CASE("scene meshes: scale, rotate, translate in that order") {
  const nlohmann::json j = parse_json_text(R"({"meshes": [{"generator": "polyline",
    "points": [[1, 0, 0], [2, 0, 0]],
    "transform": {"scale": 2, "rotate": {"axis": [0, 0, 1], "degrees": 90}, "translate": [0, 0, 1]}}]})");
  const SimplicialComplex c = read_meshes(JsonNode(j)).mesh;
  REQUIRE(c.vertex_count() == 2);
  CHECK((c.position(0) - Vec3(0, 2, 1)).norm() < 1e-15);
  CHECK((c.position(1) - Vec3(0, 4, 1)).norm() < 1e-15);
}

TEST_CASE("scene meshes: malformed entries name their JSON pointer") {
  struct Bad {
    const char* json;
    const char* path;
    const char* message;
  };
  const Bad cases[] = {
      {R"({})", "", "missing key \"meshes\""},
      {R"({"meshes": []})", "/meshes", "needs at least one mesh"},
      {R"({"meshes": [{"generator": "torus"}]})", "/meshes/0/generator", "\"torus\" is not one of"},
      {R"({"meshes": [{"generator": "rectangle", "size": [0.3, -1], "cells": [2, 2]}]})", "/meshes/0/size/1",
       "must be > 0"},
      {R"({"meshes": [{"generator": "rectangle", "size": [1, 1], "cells": [2, 2.5]}]})", "/meshes/0/cells/1",
       "must be an integer"},
      {R"({"meshes": [{"generator": "disk", "radius": 1, "cells": 4, "material": "steel"}]})",
       "/meshes/0/material", "unknown material \"steel\""},
      {R"({"materials": {"m": {"poisson": 0.5}}, "meshes": [{"generator": "disk", "radius": 1, "cells": 4}]})",
       "/materials/m/poisson", "must be in (-1, 0.5)"},
      {R"({"materials": {"m": {"yuong": 1}}, "meshes": [{"generator": "disk", "radius": 1, "cells": 4}]})",
       "/materials/m/yuong", "unknown key"},
      {R"({"meshes": [{"generator": "box", "min": [0, 0, 0], "max": [1, 0, 1], "cells": [1, 1, 1]}]})",
       "/meshes/0/max/1", "must be > min"},
      {R"({"meshes": [{"generator": "polyline", "points": [[0, 0, 0]]}]})", "/meshes/0/points",
       "needs at least 2 points"},
      {R"({"meshes": [{"generator": "sphere", "radius": 1, "subdivisions": 2,
           "transform": {"rotate": {"axis": [0, 0, 0], "degrees": 3}}}]})",
       "/meshes/0/transform/rotate/axis", "must be a non-zero vector"},
      {R"({"meshes": [{"generator": "sphere", "radius": 1, "subdivisions": 2, "transform": {"move": [1, 0, 0]}}]})",
       "/meshes/0/transform/move", "unknown key"},
      {R"({"meshes": [{"generator": "circle", "radius": 1, "segments": 2}]})", "/meshes/0/segments",
       "must be in [3,"},
      {R"({"meshes": [{"generator": "helix", "radius": 1, "pitch": 0.1, "turns": 2, "segments": 40, "sides": 3}]})",
       "/meshes/0/sides", "unknown key"},
  };
  for (const Bad& b : cases) {
    INFO("scene " << std::string(b.json));
    const nlohmann::json j = parse_json_text(b.json);
    try {
      (void)read_meshes(JsonNode(j)).mesh;
      FAIL("no error");
    } catch (const scene_error& e) {
      INFO("error: " << std::string(e.what()));
      CHECK(e.path() == b.path);
      CHECK(std::string(e.what()).find(b.message) != std::string::npos);
    }
  }
}
#endif
