// Readers on small hand-written files (tests/data/mesh) and write/read round trips of every format.
#include <anydim/mesh.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <unistd.h>

using namespace anydim;

namespace {

const std::string data_dir = std::string(ANYDIM_TEST_DATA) + "/mesh/";

std::filesystem::path temp_dir() {
  auto d = std::filesystem::temp_directory_path() / ("anydim_mesh_io_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

/// Every simplex of dimension K as (sorted vertex set, material), for comparing complexes.
template <int K>
std::map<Simplex<K>, int> by_vertex_set(const SimplicialComplex& c, bool exported_only = false) {
  std::map<Simplex<K>, int> out;
  const auto ids = exported_only ? exported_simplices<K>(c) : [&] {
    std::vector<int> all(static_cast<std::size_t>(c.count<K>()));
    for (int i = 0; i < c.count<K>(); ++i)
      all[static_cast<std::size_t>(i)] = i;
    return all;
  }();
  for (int id : ids)
    out[detail::sorted(c.simplex<K>(id))] = c.material<K>(id);
  return out;
}

void check_same(const SimplicialComplex& a, const SimplicialComplex& b) {
  REQUIRE(a.vertex_count() == b.vertex_count());
  for (int v = 0; v < a.vertex_count(); ++v)
    CHECK((a.position(v) - b.position(v)).norm() == 0.0); // %.17g is exact
  CHECK(by_vertex_set<1>(a) == by_vertex_set<1>(b));
  CHECK(by_vertex_set<2>(a) == by_vertex_set<2>(b));
  CHECK(by_vertex_set<3>(a) == by_vertex_set<3>(b));
  // the stored orientation survives too
  for (int t = 0; t < a.count<3>(); ++t)
    CHECK(b.simplex<3>(b.find<3>(a.simplex<3>(t))) == a.simplex<3>(t));
}

Material named(const char* n, double young, double thickness = 1e-3) {
  Material m;
  m.name = n;
  m.young = young;
  m.thickness = thickness;
  m.rod_radii = {2e-3, 1e-3};
  m.damping_stiffness = 0.01;
  return m;
}

/// A sandwich-and-rods scene: a 2x2x2 box, a shell on its top face and on one interior face layer,
/// a rod along a tet edge and a free rod hanging off the top.
SimplicialComplex scene() {
  auto c =
      make_box_solid(Vec3(0, 0, 0), Vec3(1, 1, 1), {2, 2, 2}, BoxSplit::six, {named("rubber", 1e5), true});
  auto shell = make_rectangle_shell(1, 1, 2, 2, {named("cloth", 1e6, 2e-3), true});
  transform_vertices(shell, [](const Vec3& x) { return Vec3(x + Vec3(0, 0, 1)); });
  merge_into(c, shell, 1e-9);
  const int stiff = c.add_material(named("stiff layer", 1e9));
  for (int t = 0; t < c.count<2>(); ++t) { // the interior faces in the plane z = 0.5
    const auto& s = c.simplex<2>(t);
    if (std::abs(c.position(s[0]).z() - 0.5) + std::abs(c.position(s[1]).z() - 0.5) +
            std::abs(c.position(s[2]).z() - 0.5) <
        1e-12)
      c.tag<2>(t, stiff);
  }
  auto rod =
      make_polyline_rod({Vec3(1, 1, 1), Vec3(1, 1, 1.5), Vec3(1.2, 1, 2)}, false, {named("wire", 1e8), true});
  merge_into(c, rod, 1e-9);
  c.tag<1>(Edge{0, 1}, 3); // along a bottom tet edge
  return c;
}

} // namespace

TEST_CASE("gmsh 2.2 and 4.1 readers: physical tags to models and materials") {
  TagMap tags;
  tags.materials = {named("jelly", 1e4), named("skin", 1e7), named("fiber", 1e9)};
  tags.by_name["jelly"] = {0, Model::Solid};
  tags.by_name["skin"] = {1, Model::Shell};
  tags.by_id[30] = {2, Model::Rod};
  for (const char* file : {"two_tets_v2.msh", "two_tets_v4.msh"}) {
    CAPTURE(file);
    const auto c = read_msh(data_dir + file, tags);
    CHECK(c.vertex_count() == 5);
    CHECK(c.count<3>() == 2);
    CHECK(c.count<2>() == 7);
    CHECK(c.count<1>() == 9);
    CHECK(c.tagged<3>().size() == 2);
    CHECK(c.material<3>(c.find<3>({0, 1, 2, 3})) == 0);
    const int skin = c.find<2>({1, 2, 3});
    CHECK(c.tagged<2>() == std::vector<int>{skin});
    CHECK(c.material<2>(skin) == 1);
    CHECK(c.coface_count<2, 3>(skin) == 2); // a shell on an interior face: the sandwich composite
    CHECK(c.tagged<1>() == std::vector<int>{c.find<1>({0, 1})});
    CHECK(c.material<1>(c.find<1>({0, 1})) == 2);
    CHECK(c.material_at(2).name == "fiber");
    CHECK(c.position(4) == Vec3(1, 1, 1));
    validate_mesh(c);
  }
  TagMap wrong = tags;
  wrong.by_name["jelly"] = {0, Model::Shell};
  CHECK_THROWS_WITH_AS(
      read_msh(data_dir + "two_tets_v2.msh", wrong),
      doctest::Contains("two_tets_v2.msh:23: tag 10 maps to model shell but the element is a 3-simplex (tet"),
      io_error);
  TagMap strict;
  strict.require_rule = true;
  CHECK_THROWS_WITH_AS(read_msh(data_dir + "two_tets_v4.msh", strict),
                       doctest::Contains("two_tets_v4.msh:37: no tag rule"), io_error);
  // untagged read: geometry only
  const auto plain = read_msh(data_dir + "two_tets_v4.msh");
  CHECK(plain.count<3>() == 2);
  CHECK(plain.tagged<3>().empty());
}

TEST_CASE("reader errors carry file and line") {
  const auto dir = temp_dir();
  const std::string bad = (dir / "bad.msh").string();
  {
    std::ofstream o(bad);
    o << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n2 1 0 0\n$EndNodes\n$Elements\n1\n1 1 2 "
         "0 0 1 3\n"
         "$EndElements\n";
  }
  CHECK_THROWS_WITH_AS(read_msh(bad), doctest::Contains("bad.msh:11: element references unknown node 3"),
                       io_error);
  {
    std::ofstream o(bad);
    o << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n1\n1 3 2 0 0 1 1 1 "
         "1\n$EndElements\n";
  }
  CHECK_THROWS_WITH_AS(read_msh(bad), doctest::Contains("bad.msh:10: unsupported gmsh element type 3"),
                       io_error);
  const std::string obj = (dir / "bad.obj").string();
  {
    std::ofstream o(obj);
    o << "v 0 0 0\nv 1 0 0\nv 0 1 x\n";
  }
  CHECK_THROWS_WITH_AS(read_obj(obj), doctest::Contains("bad.obj:3: expected a number, found 'x'"), io_error);
  {
    std::ofstream o(obj);
    o << "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n";
  }
  CHECK_THROWS_WITH_AS(read_obj(obj), doctest::Contains("bad.obj:5: vertex index 4 out of range"), io_error);
  CHECK_THROWS_AS(read_obj((dir / "missing.obj").string()), io_error);
  std::filesystem::remove_all(dir);
}

TEST_CASE("TetGen reader: 1-based nodes, region attributes, face markers, comments") {
  TagMap tags;
  tags.materials = {named("soft", 1e4), named("hard", 1e6), named("membrane", 1e8)};
  tags.by_dim_id[{3, 1}] = {0, Model::Solid};
  tags.by_dim_id[{3, 2}] = {1, Model::Solid};
  tags.by_dim_id[{2, 7}] = {2, Model::Shell};
  const auto c = read_tetgen(data_dir + "two_tets", tags);
  CHECK(c.vertex_count() == 5);
  CHECK(c.count<3>() == 2);
  CHECK(c.material<3>(c.find<3>({0, 1, 2, 3})) == 0);
  CHECK(c.material<3>(c.find<3>({1, 2, 3, 4})) == 1);
  CHECK(c.tagged<2>() == std::vector<int>{c.find<2>({1, 2, 3})}); // marker 5 has no rule: untagged
  CHECK(c.material<2>(c.find<2>({1, 2, 3})) == 2);
  validate_mesh(c);
}

TEST_CASE("OBJ reader: polygons, lines, index forms, usemtl names") {
  TagMap tags;
  tags.materials = {named("cloth", 1e6), named("wire", 1e9)};
  tags.by_name["cloth"] = {0, Model::Shell};
  tags.by_name["wire"] = {1, Model::Rod};
  const auto c = read_obj(data_dir + "patch_with_rod.obj", tags);
  CHECK(c.vertex_count() == 6);
  CHECK(c.count<2>() == 2); // the quad, fan-triangulated
  CHECK(c.find<2>({0, 1, 2}) >= 0);
  CHECK(c.find<2>({0, 2, 3}) >= 0);
  CHECK(c.tagged<2>().size() == 2);
  const auto rods = c.tagged<1>();
  REQUIRE(rods.size() == 2);
  CHECK(c.find<1>({2, 4}) == rods[0]);
  CHECK(c.find<1>({4, 5}) == rods[1]);
  CHECK(touching_vertices<1, 2>(c) == std::vector<int>{2}); // the rod meets the patch at its corner
  TagMap wrong = tags;
  wrong.by_name["wire"] = {1, Model::Shell};
  CHECK_THROWS_WITH_AS(
      read_obj(data_dir + "patch_with_rod.obj", wrong),
      doctest::Contains(
          "patch_with_rod.obj:16: tag wire maps to model shell but the element is a 1-simplex (edge"),
      io_error);
}

TEST_CASE("round trips: msh, TetGen, VTU keep connectivity, orientation, tags and materials") {
  const auto c = scene();
  validate_mesh(c);
  REQUIRE(c.tagged<2>().size() == 8 + 8);
  const auto dir = temp_dir();
  SUBCASE("msh") {
    write_msh((dir / "s.msh").string(), c);
    check_same(c, read_msh((dir / "s.msh").string(), tag_map_for(c)));
  }
  SUBCASE("tetgen") {
    write_tetgen((dir / "s").string(), c);
    check_same(c, read_tetgen((dir / "s").string(), tag_map_for(c)));
  }
  SUBCASE("vtu with point fields") {
    std::vector<Vec3> vel;
    std::vector<double> temp;
    for (int v = 0; v < c.vertex_count(); ++v) {
      vel.push_back(c.position(v).cross(Vec3(0.1, 0.2, 0.3)));
      temp.push_back(1.0 / (1 + v));
    }
    write_vtu((dir / "s.vtu").string(), c,
              {VertexField::vector("velocity", vel), VertexField::scalar("temperature", temp)});
    const auto r = read_vtu((dir / "s.vtu").string());
    check_same(c, r.mesh);
    REQUIRE(r.mesh.material_count() == c.material_count());
    for (int m = 0; m < c.material_count(); ++m) {
      CHECK(r.mesh.material_at(m).young == c.material_at(m).young);
      CHECK(r.mesh.material_at(m).thickness == c.material_at(m).thickness);
      CHECK(r.mesh.material_at(m).rod_radii == c.material_at(m).rod_radii);
    }
    const auto& rv = r.field("velocity");
    CHECK(rv.components == 3);
    for (int v = 0; v < c.vertex_count(); ++v)
      for (int a = 0; a < 3; ++a)
        CHECK(rv.values[static_cast<std::size_t>(3 * v + a)] == vel[static_cast<std::size_t>(v)][a]);
    CHECK(r.field("temperature").values == temp);
    // the cell types: every rod, exported triangle and tet, VTK_LINE / TRIANGLE / TETRA
    std::ifstream in(dir / "s.vtu");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(text.find("NumberOfCells=\"" +
                    std::to_string(exported_simplices<1>(c).size() + exported_simplices<2>(c).size() +
                                   c.count<3>()) +
                    "\"") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("round trips: OBJ and PLY for shells and rods; PLY point clouds") {
  auto c = make_disk_shell(1.0, 4, {named("cloth", 1e6), true});
  auto rim = boundary_faces<2>(c);
  const int wire = c.add_material(named("rim", 1e9));
  for (int e : rim)
    c.tag<1>(e, wire); // the frisbee's rim rod, embedded along the shell boundary
  auto antenna = make_polyline_rod({Vec3(0, 0, 0), Vec3(0, 0, 0.5)}, false, {named("antenna", 1e8), true});
  merge_into(c, antenna, 1e-9);
  const auto dir = temp_dir();
  write_obj((dir / "d.obj").string(), c);
  check_same(c, read_obj((dir / "d.obj").string(), tag_map_for(c)));
  write_ply((dir / "d.ply").string(), c);
  check_same(c, read_ply((dir / "d.ply").string(), tag_map_for(c)));

  // deformed positions are written instead of the rest positions when given
  std::vector<Vec3> moved(c.positions());
  for (auto& x : moved)
    x += Vec3(0, 0, 1);
  write_obj((dir / "m.obj").string(), c, moved);
  CHECK(read_obj((dir / "m.obj").string()).position(3) == moved[3]);
  CHECK_THROWS_AS(write_obj((dir / "m.obj").string(), c, std::span<const Vec3>(moved).first(3)), io_error);

  std::vector<Vec3> pts = {Vec3(0, 0, 0), Vec3(1, 2, 3), Vec3(-1, 0.5, 2)};
  std::vector<Vec3> col = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.5, 0.5, 2.0)};
  std::vector<double> speed = {0.0, 1.5, 3.25};
  write_ply_points((dir / "p.ply").string(), pts, {col, {{"speed", speed}}});
  const auto p = read_ply((dir / "p.ply").string());
  REQUIRE(p.vertex_count() == 3);
  for (int i = 0; i < 3; ++i)
    CHECK(p.position(i) == pts[static_cast<std::size_t>(i)]);
  std::ifstream in(dir / "p.ply");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line))
    lines.push_back(line);
  CHECK(lines.back() == "-1 0.5 2 128 128 255 3.25"); // colour clamped to [0, 1], 0.5 -> 128
  CHECK(std::find(lines.begin(), lines.end(), "property double speed") != lines.end());
  CHECK_THROWS_AS(write_ply_points((dir / "p.ply").string(), pts, {std::span<const Vec3>(col).first(2), {}}),
                  io_error);
  std::filesystem::remove_all(dir);
}
