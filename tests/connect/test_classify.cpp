// Classification of tagged meshes into point / curve / surface connections (thesis Fig. 2.1 / 2.2):
// every pair of models and every shared-simplex kind, higher valence by star stacking, and the JSON
// description of the connection list.
#include "support.hpp"

#include <set>

#include <anydim/connect.hpp>
#include <anydim/connect/classify_json.hpp> // to_json / apply_settings (not in the umbrella)
#include <anydim/precompiled/elastic.hpp>   // extern instantiations when anydim::precompiled is linked

#include <anydim/mesh.hpp>

using namespace anydim;

namespace {
Material mat(const char* name) {
  Material m;
  m.name = name;
  return m;
}
GenerateOptions gen(const char* name) {
  return {mat(name), true};
}
SimplicialComplex rod(std::vector<Vec3> p) {
  return make_polyline_rod(p, false, gen("rod"));
}
/// Tags the existing edges along the polyline p (consecutive vertices found by position) as rod edges.
void tag_rod_along(SimplicialComplex& c, const std::vector<Vec3>& p) {
  const int m = c.add_material(mat("rod"));
  auto find_vertex = [&](const Vec3& x) {
    for (int v = 0; v < c.vertex_count(); ++v)
      if ((c.position(v) - x).norm() < 1e-9) return v;
    FAIL("no vertex at " << x.transpose());
    return -1;
  };
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    c.tag<1>(Edge{find_vertex(p[i]), find_vertex(p[i + 1])}, m);
}
} // namespace

TEST_CASE("point connections: rod-shell at a boundary and an interior shell vertex") {
  auto c = make_rectangle_shell(1, 1, 2, 2, gen("shell"));
  merge_into(c, rod({{0.5, 0.5, 0}, {0.5, 0.5, 0.3}, {0.5, 0.5, 0.6}}), 1e-9); // interior vertex
  merge_into(c, rod({{0, 0, 0}, {0, 0, -0.3}}), 1e-9);                         // boundary corner
  const auto list = classify_connections(c);
  CHECK(list.components.list.size() == 3);
  CHECK(list.count(ConnectionType::point, "rod-shell") == 2);
  CHECK(list.connections.size() == 2);
}

TEST_CASE("rod-rod junctions of any valence are stacked pairwise (a star of n - 1 connections)") {
  for (int valence : {3, 4, 5}) {
    SimplicialComplex c;
    for (int k = 0; k < valence; ++k) {
      const double t = 2 * std::numbers::pi * k / valence;
      const Vec3 d(std::cos(t), std::sin(t), 0.1 * k);
      merge_into(c, rod({Vec3::Zero(), 0.5 * d, 1.0 * d}), 1e-9);
    }
    const auto list = classify_connections(c);
    CHECK(static_cast<int>(list.components.list.size()) == valence);
    CHECK(list.count(ConnectionType::point, "rod-rod") == valence - 1);
    for (const auto& cn : list.connections)
      CHECK(cn.vertices.front() == 0);
  }
  // a change of material along a chain is a rod-rod point connection; a valence-2 vertex is not
  SimplicialComplex c = rod({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}});
  merge_into(c, rod({{2, 0, 0}, {3, 0, 0}}), 1e-9); // a second material (merge appends the table)
  CHECK(classify_connections(c).count(ConnectionType::point, "rod-rod") == 1);
  SimplicialComplex same = rod({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
  CHECK(classify_connections(same).connections.empty());
}

// The umbrella's triple joint: a rib embedded in the canopy along an interior edge line, and a
// stretcher from the rib's middle vertex down to a runner (off the canopy).
TEST_CASE("rod junctions on a host: through the host (thesis star) or directly (RodJunctions::direct)") {
  auto c = make_rectangle_shell(1, 1, 4, 4, gen("shell"));
  tag_rod_along(c, {{0, 0.5, 0}, {0.25, 0.5, 0}, {0.5, 0.5, 0}, {0.75, 0.5, 0}, {1, 0.5, 0}}); // rib
  merge_into(c, rod({{0.5, 0.5, 0}, {0.5, 0.5, -0.4}}), 1e-9);                                 // stretcher
  merge_into(c, rod({{0.25, 0.25, 0}, {0.25, 0.25, 0.3}}), 1e-9); // a lone rod on the shell: unchanged
  const int joint = [&] {
    for (int v = 0; v < c.vertex_count(); ++v)
      if ((c.position(v) - Vec3(0.5, 0.5, 0)).norm() < 1e-12) return v;
    return -1;
  }();
  // components: the shell, the two rib pieces (split at the valence-3 joint), stretcher, lone rod
  const auto hub = classify_connections(c);
  REQUIRE(hub.components.list.size() == 5);
  CHECK(hub.count(ConnectionType::curve, "rod-shell") == 2);
  CHECK(hub.count(ConnectionType::point, "rod-shell") == 2); // stretcher and lone rod to the shell
  CHECK(hub.count(ConnectionType::point, "rod-rod") == 0);   // the rib pieces meet through the cloth only
  const auto direct = classify_connections(c, {RodJunctions::direct});
  CHECK(direct.count(ConnectionType::curve, "rod-shell") == 2);
  CHECK(direct.count(ConnectionType::point, "rod-shell") == 1); // the lone rod, as before
  CHECK(direct.count(ConnectionType::point, "rod-rod") == 2);   // rib-rib and rib-stretcher
  std::set<int> joined;
  for (const auto& cn : direct.connections)
    if (cn.type == ConnectionType::point && direct.pair_name(cn) == "rod-rod") {
      CHECK(cn.vertices == std::vector<int>{joint});
      CHECK(cn.components[0] == 1); // hub: the lowest-numbered rod (a rib piece; the shell is 0)
      joined.insert(cn.components[1]);
    }
  CHECK(joined == std::set<int>{2, 3}); // the other rib piece and the stretcher
  // only rods (no host): the same star either way
  SimplicialComplex star;
  for (int k = 0; k < 3; ++k)
    merge_into(star, rod({Vec3::Zero(), Vec3(std::cos(2.0 * k), std::sin(2.0 * k), 0)}), 1e-9);
  CHECK(classify_connections(star, {RodJunctions::direct}).connections.size() ==
        classify_connections(star).connections.size());
}

TEST_CASE("curve connections: rod along a shell boundary and through its interior") {
  auto c = make_rectangle_shell(1, 1, 3, 3, gen("shell"));
  tag_rod_along(c, {{0, 0, 0}, {1.0 / 3, 0, 0}, {2.0 / 3, 0, 0}, {1, 0, 0}}); // boundary
  tag_rod_along(c,
                {{0, 2.0 / 3, 0}, {1.0 / 3, 2.0 / 3, 0}, {2.0 / 3, 2.0 / 3, 0}, {1, 2.0 / 3, 0}}); // interior
  const auto list = classify_connections(c);
  REQUIRE(list.count(ConnectionType::curve, "rod-shell") == 2);
  CHECK(list.count(ConnectionType::point) == 0); // the curves' end vertices are covered by the curves
  for (const auto& cn : list.connections) {
    CHECK(cn.edges.size() == 3);
    CHECK(cn.vertices.size() == 4);
  }
}

TEST_CASE("shell-shell at a non-manifold edge: three sheets, two curve connections, no hinges there") {
  auto a = make_rectangle_shell(1, 1, 2, 2, gen("a"));
  auto b = make_rectangle_shell(1, 1, 2, 2, gen("b"));
  transform_vertices(b, [](const Vec3& x) { return Vec3(x.x(), -x.y(), 0.0); });
  auto f = make_rectangle_shell(1, 1, 2, 2, gen("fin"));
  transform_vertices(f, [](const Vec3& x) { return Vec3(x.x(), 0.0, x.y()); });
  merge_into(a, b, 1e-9);
  merge_into(a, f, 1e-9);
  const auto list = classify_connections(a);
  CHECK(list.components.list.size() == 3);
  REQUIRE(list.count(ConnectionType::curve, "shell-shell") == 2);
  for (const auto& cn : list.connections)
    CHECK(cn.edges.size() == 2);
  CHECK(list.count(ConnectionType::point) == 0);
}

TEST_CASE("solids: surface (shell on a face), solid-solid point and curve, shell-solid and rod-solid") {
  SUBCASE("a shell on a solid face is a surface connection and nothing else") {
    auto c = make_box_solid(Vec3::Zero(), Vec3::Ones(), {2, 2, 2}, BoxSplit::six, gen("solid"));
    const int m = c.add_material(mat("skin"));
    for (int f : boundary_faces<3>(c))
      if (std::abs(c.position(c.simplex<2>(f)[0]).z() - 1.0) +
              std::abs(c.position(c.simplex<2>(f)[1]).z() - 1.0) +
              std::abs(c.position(c.simplex<2>(f)[2]).z() - 1.0) <
          1e-12)
        c.tag<2>(f, m);
    const auto list = classify_connections(c);
    REQUIRE(list.connections.size() == 1);
    CHECK(list.connections[0].type == ConnectionType::surface);
    CHECK(list.connections[0].triangles.size() == 8); // 2 x 2 cube faces x 2 triangles
  }
  SUBCASE("two solids sharing a corner vertex / an edge") {
    auto c = make_box_solid(Vec3::Zero(), Vec3::Ones(), {1, 1, 1}, BoxSplit::six, gen("s1"));
    merge_into(c, make_box_solid(Vec3::Ones(), Vec3::Constant(2), {1, 1, 1}, BoxSplit::six, gen("s2")), 1e-9);
    auto list = classify_connections(c);
    CHECK(list.count(ConnectionType::point, "solid-solid") == 1);
    auto d = make_box_solid(Vec3::Zero(), Vec3::Ones(), {1, 1, 2}, BoxSplit::six, gen("s1"));
    merge_into(d, make_box_solid(Vec3(1, 1, 0), Vec3(2, 2, 1), {1, 1, 2}, BoxSplit::six, gen("s2")), 1e-9);
    list = classify_connections(d);
    REQUIRE(list.count(ConnectionType::curve, "solid-solid") == 1);
    CHECK(list.connections.size() == 1);
    CHECK(list.connections[0].edges.size() == 2);
  }
  SUBCASE("a shell fin on a solid surface curve, a rod along a solid edge, a rod at a corner") {
    auto c = make_box_solid(Vec3::Zero(), Vec3::Ones(), {2, 2, 2}, BoxSplit::six, gen("solid"));
    auto fin = make_rectangle_shell(1, 0.5, 2, 1, gen("fin"));
    transform_vertices(fin, [](const Vec3& x) { return Vec3(x.x(), 0.5, 1.0 + x.y()); });
    merge_into(c, fin, 1e-9);
    tag_rod_along(c, {{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}});
    merge_into(c, rod({{1, 1, 0}, {1.5, 1.5, -0.5}}), 1e-9);
    const auto list = classify_connections(c);
    CHECK(list.count(ConnectionType::curve, "shell-solid") == 1);
    CHECK(list.count(ConnectionType::curve, "rod-solid") == 1);
    CHECK(list.count(ConnectionType::point, "rod-solid") == 1);
    CHECK(list.connections.size() == 3);
  }
  SUBCASE("shell-solid and shell-shell point connections") {
    auto c = make_box_solid(Vec3::Zero(), Vec3::Ones(), {1, 1, 1}, BoxSplit::six, gen("solid"));
    auto s = make_rectangle_shell(0.5, 0.5, 1, 1, gen("sheet"));
    transform_vertices(s, [](const Vec3& x) { return Vec3(1.0 + x.x(), 1.0 + x.y(), 1.0); });
    merge_into(c, s, 1e-9);
    auto s2 = make_rectangle_shell(0.5, 0.5, 1, 1, gen("sheet2"));
    transform_vertices(s2, [](const Vec3& x) { return Vec3(1.5 + x.x(), 1.5, 1.0 + x.y()); });
    merge_into(c, s2, 1e-9);
    const auto list = classify_connections(c);
    CHECK(list.count(ConnectionType::point, "shell-solid") == 1);
    CHECK(list.count(ConnectionType::point, "shell-shell") == 1);
  }
}

#ifdef ANYDIM_HAS_JSON
TEST_CASE("the connection list round-trips its settings through JSON") {
  auto c = make_rectangle_shell(1, 1, 2, 2, gen("shell"));
  merge_into(c, rod({{0.5, 0.5, 0}, {0.5, 0.5, 0.5}}), 1e-9);
  auto list = classify_connections(c);
  auto j = to_json(list);
  CHECK(j["connections"].size() == 1);
  CHECK(j["connections"][0]["type"] == "point");
  CHECK(j["connections"][0]["pair"] == "rod-shell");
  j["connections"][0]["settings"]["twist_stiffness"] = 0.25;
  j["connections"][0]["settings"]["bending"] = false;
  apply_settings(list, j);
  CHECK(list.connections[0].settings.twist_stiffness.value() == 0.25);
  CHECK_FALSE(list.connections[0].settings.bending);
  j["connections"][0]["settings"]["stiffnes"] = 1.0;
  CHECK_THROWS_AS(apply_settings(list, j), input_error);
  j["connections"][0]["settings"].erase("stiffnes");
  j["connections"][0]["id"] = 7;
  CHECK_THROWS_AS(apply_settings(list, j), input_error);
}
#endif
