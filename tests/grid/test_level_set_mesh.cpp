// Triangle-mesh signed distance (CGAL AABB tree + side of mesh) and the OBJ reader.
#include <anydim/grid/cut_cell.hpp>
#include <anydim/grid/level_set_mesh.hpp>
#include <anydim/grid/level_set_shapes.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <random>

using namespace anydim;

namespace {
// Unit cube [0.2, 0.7]^3 as 12 outward-oriented triangles (quads split), written as OBJ.
std::string write_cube_obj(const std::string& name, bool drop_last = false, bool quads = false) {
  const auto path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream f(path);
  f << "# cube\n";
  for (int k = 0; k < 8; ++k)
    f << "v " << (k & 1 ? 0.7 : 0.2) << " " << (k & 2 ? 0.7 : 0.2) << " " << (k & 4 ? 0.7 : 0.2) << "\n";
  // faces as quads, counter-clockwise seen from outside (1-based)
  const int q[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
  for (int i = 0; i < 6; ++i) {
    if (quads) {
      f << "f " << q[i][0] << "/1/1 " << q[i][1] << " " << q[i][2] << " " << q[i][3] << "\n";
    } else {
      f << "f " << q[i][0] << " " << q[i][1] << " " << q[i][2] << "\n";
      if (!(drop_last && i == 5)) f << "f " << q[i][0] << " " << q[i][2] << " " << q[i][3] << "\n";
    }
  }
  return path;
}
} // namespace

TEST_CASE("OBJ reader: triangles, quads, errors with line numbers") {
  const auto m = read_obj_triangles(write_cube_obj("anydim_cube.obj"));
  CHECK(m.vertices.size() == 8);
  CHECK(m.triangles.size() == 12);
  CHECK_NOTHROW(require_closed_oriented(m));
  const auto mq = read_obj_triangles(write_cube_obj("anydim_cube_quads.obj", false, true));
  CHECK(mq.triangles.size() == 12); // quads fan-triangulated
  CHECK_THROWS_AS(read_obj_triangles("/nonexistent/anydim.obj"), io_error);
  const auto bad = (std::filesystem::temp_directory_path() / "anydim_bad.obj").string();
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  bool named = false;
  try {
    read_obj_triangles(bad);
  } catch (const io_error& e) {
    named = std::string(e.what()).find(":4:") != std::string::npos; // the line of the bad record
  }
  CHECK(named);
  // An open mesh (one triangle missing) is rejected: inside/outside would be undefined.
  CHECK_THROWS_AS(require_closed_oriented(read_obj_triangles(write_cube_obj("anydim_open.obj", true))),
                  input_error);
}

#if defined(ANYDIM_HAS_CGAL)
TEST_CASE("MeshSignedDistance of a cube mesh equals the exact box distance") {
  const auto sd = MeshSignedDistance::from_obj(write_cube_obj("anydim_cube2.obj"));
  static_assert(SignedDistance<MeshSignedDistance>);
  const Box<3> box(Vec3::Constant(0.2), Vec3::Constant(0.7));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-0.2, 1.2);
  for (int k = 0; k < 300; ++k) {
    const Vec3 x(U(rng), U(rng), U(rng));
    // Triangles cover the box surface exactly: distances agree to round-off of the AABB query.
    CHECK(sd.distance(x) == doctest::Approx(box.distance(x)).epsilon(1e-12).scale(1.0));
    CHECK(std::abs(box.distance(sd.closest_point(x))) < 1e-12);
  }
  CHECK(sd.mesh().triangles.size() == 12); // the original mesh stays available
  // Its nodal level set gives the same cut cells as the analytic box.
  const Lattice<3> lat({10, 10, 10}, 0.1, Vec3::Constant(0.0123)); // no node on the surface
  const CutCellGeometry<3> gm(NodeLevelSet<3>::sample(lat, sd)), gb(NodeLevelSet<3>::sample(lat, box));
  CHECK(gm.fluid_volume() == doctest::Approx(gb.fluid_volume()).epsilon(1e-12));
  TriangleMesh open = sd.mesh();
  open.triangles.pop_back();
  CHECK_THROWS_AS(MeshSignedDistance{open}, input_error);
}
#endif
