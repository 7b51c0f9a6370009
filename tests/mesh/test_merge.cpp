// Conforming unions: the mixed-dimensional scene of a rod on a shell on a solid, and welding rules.
#include <anydim/mesh.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <set>

using namespace anydim;

namespace {
Material merge_material(const char* n, double young) {
  Material m;
  m.name = n;
  m.young = young;
  return m;
}
} // namespace

TEST_CASE("rod on a shell vertex + rod along the shell boundary + shell on a tet box face") {
  // solid: unit cube, 2 x 2 x 2 cubes (vertices at 0, 0.5, 1); Kuhn split: the top-face diagonals
  // run (i, j) -> (i+1, j+1), as in make_rectangle_shell, so the shell lies on tet faces exactly.
  auto scene = make_box_solid(Vec3(0, 0, 0), Vec3(1, 1, 1), {2, 2, 2}, BoxSplit::six,
                              {merge_material("rubber", 1e5), true});
  auto shell = make_rectangle_shell(1, 1, 2, 2, {merge_material("cloth", 1e6), true});
  transform_vertices(shell, [](const Vec3& x) { return Vec3(x + Vec3(0, 0, 1)); });
  auto rod_up = make_polyline_rod({Vec3(0.5, 0.5, 1), Vec3(0.5, 0.5, 1.5), Vec3(0.5, 0.5, 2)}, false,
                                  {merge_material("spring", 1e7), true});
  auto rod_rim = make_polyline_rod({Vec3(0, 0, 1), Vec3(0.5, 0, 1), Vec3(1, 0, 1)}, false,
                                   {merge_material("rim", 1e8), true});

  const int v0 = scene.vertex_count(), e0 = scene.count<1>(), f0 = scene.count<2>();
  const auto smap = merge_into(scene, shell, 1e-9);
  const auto umap = merge_into(scene, rod_up, 1e-9);
  const auto rmap = merge_into(scene, rod_rim, 1e-9);

  // the shell adds no vertex, edge or triangle: all of it is the solid's top face
  CHECK(scene.vertex_count() == v0 + 2); // only the two new rod vertices above the shell
  CHECK(scene.count<1>() == e0 + 2);     // only the two edges of the vertical rod
  CHECK(scene.count<2>() == f0);
  CHECK(scene.material_count() == 4);
  for (int v : smap)
    CHECK(v < v0);
  CHECK(umap[0] == smap[4]); // the rod's foot is the shell's centre vertex (grid index 4)
  CHECK(umap[1] >= v0);

  // every shell triangle is a solid boundary face with exactly one tet
  const auto shell_tris = scene.tagged<2>();
  CHECK(shell_tris.size() == 8);
  for (int t : shell_tris) {
    CHECK(scene.coface_count<2, 3>(t) == 1);
    CHECK(is_boundary_face<3>(scene, t));
    CHECK(scene.material<2>(t) == 1);
  }
  CHECK(embedded_simplices<2, 3>(scene) == shell_tris); // surface connection: shared simplices

  // rods: the rim edges are shell boundary edges (one shell triangle each) and tet edges
  const auto rods = scene.tagged<1>();
  CHECK(rods.size() == 4);
  std::set<int> rim_edges;
  for (int e : rods)
    if (scene.material<1>(e) == 3) rim_edges.insert(e);
  CHECK(rim_edges.size() == 2);
  for (int e : rim_edges) {
    int shell_cofaces = 0;
    for (int t : scene.cofaces<1, 2>(e))
      shell_cofaces += scene.is_tagged<2>(t) ? 1 : 0;
    CHECK(shell_cofaces == 1); // a shell-boundary edge
    CHECK(is_boundary_face<2>(scene, e, SimplexFilter::tagged));
    CHECK(scene.coface_count<1, 3>(e) >= 1);
  }
  const auto rods_in_shell = embedded_simplices<1, 2>(scene);
  CHECK(std::set<int>(rods_in_shell.begin(), rods_in_shell.end()) == rim_edges); // curve connection
  CHECK(embedded_simplices<1, 3>(scene).size() == 2); // the same two edges lie on tets

  // the vertical rod meets the shell (and solid) at exactly one vertex
  std::vector<int> up_vertices;
  for (int e : rods)
    if (scene.material<1>(e) == 2)
      for (int v : scene.simplex<1>(e))
        up_vertices.push_back(v);
  std::vector<int> shared;
  for (int v : touching_vertices<1, 2>(scene))
    if (std::find(up_vertices.begin(), up_vertices.end(), v) != up_vertices.end()) shared.push_back(v);
  CHECK(shared == std::vector<int>{smap[4]});
  // rods-shells touch at the centre and along the rim (1 + 3 vertices); rods-solids at the same 4
  CHECK(touching_vertices<1, 2>(scene).size() == 4);
  CHECK(touching_vertices<1, 3>(scene).size() == 4);
  CHECK(touching_vertices<2, 3>(scene).size() == 9); // the shell's 3 x 3 vertices

  // components per model
  CHECK(components<1>(scene).count == 2);
  CHECK(components<2>(scene).count == 1);
  CHECK(components<3>(scene).count == 1);
  validate_mesh(scene);
  (void)rmap;
}

TEST_CASE("merge: materials remapped, conflicting tags rejected, collapsing simplices rejected") {
  auto a = make_rectangle_shell(1, 1, 1, 1, {merge_material("a", 1), true});
  auto b = make_rectangle_shell(1, 1, 1, 1, {merge_material("b", 2), true});
  CHECK_THROWS_WITH_AS(merge(a, b, 1e-9), doctest::Contains("tagged with material 0"), input_error);
  b.tag_all<2>(-1);
  const auto u = merge(a, b, 1e-9); // same triangles, b untagged: fine
  CHECK(u.count<2>() == 2);
  CHECK(u.material_count() == 2);
  CHECK(u.material_at(1).name == "b");

  auto tiny = make_polyline_rod({Vec3(0, 0, 0), Vec3(1e-12, 0, 0)});
  CHECK_THROWS_WITH_AS(merge(a, tiny, 1e-9), doctest::Contains("collapses"), input_error);

  // welding tolerance: 1e-6 apart welds at 1e-5, not at 1e-7
  auto near = make_polyline_rod({Vec3(1e-6, 0, 0), Vec3(-1, 0, 0)});
  CHECK(merge(a, near, 1e-5).vertex_count() == 5);
  CHECK(merge(a, near, 1e-7).vertex_count() == 6);
}
