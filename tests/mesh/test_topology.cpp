// Generators and topology queries: counts by Euler characteristic, boundaries, manifoldness,
// components and consistent orientation.
#include <anydim/mesh.hpp>

#include <doctest/doctest.h>

#include <numbers>
#include <random>

using namespace anydim;

namespace {

/// Signed volume enclosed by a closed, consistently oriented triangle surface: sum x0.(x1 x x2)/6.
double enclosed_volume(const SimplicialComplex& c) {
  double v = 0;
  for (const auto& t : c.simplices<2>())
    v += c.position(t[0]).dot(c.position(t[1]).cross(c.position(t[2]))) / 6;
  return v;
}

/// Every interior face of the selected K-simplices is consistently oriented (opposite induced signs).
template <int K>
bool consistently_oriented(const SimplicialComplex& c) {
  for (const auto& p : manifold_face_pairs<K>(c))
    if (c.induced_sign<K>(p.simplex[0], p.local[0]) != -c.induced_sign<K>(p.simplex[1], p.local[1]))
      return false;
  return true;
}

struct Six {
  static constexpr BoxSplit split = BoxSplit::six;
  static constexpr int tets = 6, interior_triangles = 6, body_diagonals = 1;
};
struct Five {
  static constexpr BoxSplit split = BoxSplit::five;
  static constexpr int tets = 5, interior_triangles = 4, body_diagonals = 0;
};

} // namespace

TEST_CASE_TEMPLATE("box tet grid: counts, Euler characteristic, closed boundary, positive tets", S, Six,
                   Five) {
  const int nx = 3, ny = 2, nz = 4;
  const SimplicialComplex c = make_box_solid(Vec3(0, 0, 0), Vec3(1, 2, 3), {nx, ny, nz}, S::split);
  const int cubes = nx * ny * nz;
  const int axis_edges = nx * (ny + 1) * (nz + 1) + (nx + 1) * ny * (nz + 1) + (nx + 1) * (ny + 1) * nz;
  const int grid_faces = nx * ny * (nz + 1) + nx * (ny + 1) * nz + (nx + 1) * ny * nz;
  CHECK(c.vertex_count() == (nx + 1) * (ny + 1) * (nz + 1));
  CHECK(c.count<3>() == S::tets * cubes);
  CHECK(c.count<1>() == axis_edges + grid_faces + S::body_diagonals * cubes); // one diagonal per square face
  CHECK(c.count<2>() == 2 * grid_faces + S::interior_triangles * cubes);
  CHECK(euler_characteristic(c) == 1); // a ball is contractible
  // the split conforms: no triangle has more than two tets, the volumes add up to the box volume
  CHECK(non_manifold_faces<3>(c).empty());
  double vol = 0;
  for (int t = 0; t < c.count<3>(); ++t) {
    CHECK(signed_volume(c, t) > 0);
    vol += signed_volume(c, t);
  }
  CHECK(vol == doctest::Approx(6.0).epsilon(1e-12)); // round-off of ~150 small determinants
  CHECK(consistently_oriented<3>(c));

  const auto bnd = boundary_faces<3>(c);
  CHECK(static_cast<int>(bnd.size()) == 4 * (nx * ny + ny * nz + nz * nx));
  const auto surf = extract_simplices<2>(c, bnd);
  CHECK(euler_characteristic(surf.mesh) == 2); // boundary of a ball: a sphere
  CHECK(boundary_faces<2>(surf.mesh).empty()); // closed
  CHECK(non_manifold_faces<2>(surf.mesh).empty());
  CHECK(non_manifold_vertices<2>(surf.mesh).empty());
  CHECK(consistently_oriented<2>(surf.mesh)); // faces induced by positive tets: outward normals
  CHECK(enclosed_volume(surf.mesh) == doctest::Approx(6.0).epsilon(1e-12));
  CHECK(components<3>(c).count == 1);
  validate_mesh(c);
}

TEST_CASE("icosphere: V - E + F = 2, closed, outward, volume converges to 4/3 pi r^3") {
  double prev_err = 1;
  for (int s = 0; s <= 4; ++s) {
    const auto c = make_sphere_shell(2.0, s);
    const int p = 1 << (2 * s);
    CHECK(c.vertex_count() == 10 * p + 2);
    CHECK(c.count<1>() == 30 * p);
    CHECK(c.count<2>() == 20 * p);
    CHECK(euler_characteristic(c) == 2);
    CHECK(boundary_faces<2>(c).empty());
    CHECK(consistently_oriented<2>(c));
    CHECK(static_cast<int>(manifold_face_pairs<2>(c).size()) == c.count<1>()); // every edge is a hinge
    const double exact = 4.0 / 3 * std::numbers::pi * 8;
    const double err = std::abs(enclosed_volume(c) - exact) / exact;
    CHECK(enclosed_volume(c) > 0);
    if (s >= 1) CHECK(err < prev_err / 3); // inscribed polyhedron: error O(h^2), h halves: ~1/4 per level
    prev_err = err;
  }
  CHECK(prev_err < 0.01);
}

TEST_CASE("manifold_face_pairs: hinge wings (K = 2) and shared rod vertices (K = 1)") {
  const auto sphere = make_sphere_shell(1.0, 1);
  for (const auto& p : manifold_face_pairs<2>(sphere)) {
    const auto& e = sphere.simplex<1>(p.face);
    for (int i = 0; i < 2; ++i) {
      const auto& t = sphere.simplex<2>(p.simplex[static_cast<std::size_t>(i)]);
      const int wing = t[static_cast<std::size_t>(p.local[static_cast<std::size_t>(i)])];
      CHECK(wing != e[0]);
      CHECK(wing != e[1]);
    }
    CHECK(p.simplex[0] != p.simplex[1]);
  }
  const auto rod = make_polyline_rod({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 1, 1)});
  const auto pairs = manifold_face_pairs<1>(rod);
  REQUIRE(pairs.size() == 2);
  for (const auto& p : pairs)
    for (int i = 0; i < 2; ++i)
      CHECK(rod.simplex<1>(p.simplex[static_cast<std::size_t>(i)])[static_cast<std::size_t>(
                p.local[static_cast<std::size_t>(i)])] == p.face);
  CHECK(pairs[0].face == 1);
  CHECK(pairs[0].local == std::array<int, 2>{1, 0}); // head of edge 0, tail of edge 1
}

TEST_CASE("disk, polygon, rectangle and cylinder shells: counts, boundaries, orientation, quality") {
  const auto disk = make_disk_shell(0.5, 16); // thesis frisbee: 289 vertices, 512 faces, 64 rim edges
  CHECK(disk.vertex_count() == 289);
  CHECK(disk.count<2>() == 512);
  CHECK(boundary_faces<2>(disk).size() == 64);
  CHECK(euler_characteristic(disk) == 1);
  for (int t = 0; t < disk.count<2>(); ++t) {
    const auto E = disk.rest_edges<2>(t);
    CHECK(E.col(0).cross(E.col(1)).z() > 0);  // +z normals
    CHECK(simplex_quality<2>(disk, t) > 0.3); // elliptical map + outward diagonals: no slivers
  }
  for (int e : boundary_faces<2>(disk)) { // rim on the circle
    for (int v : disk.simplex<1>(e))
      CHECK(disk.position(v).norm() == doctest::Approx(0.5).epsilon(1e-14));
  }

  // the umbrella canopy: hexagon of 32 rows, thesis Table 6.1's 6144 faces
  const auto hex = make_polygon_shell(0.5, 6, 32);
  CHECK(hex.vertex_count() == 1 + 6 * 32 * 33 / 2);
  CHECK(hex.count<2>() == 6144);
  CHECK(boundary_faces<2>(hex).size() == 6 * 32);
  CHECK(euler_characteristic(hex) == 1);
  CHECK(consistently_oriented<2>(hex));
  for (int t = 0; t < hex.count<2>(); ++t) {
    const auto E = hex.rest_edges<2>(t);
    CHECK(E.col(0).cross(E.col(1)).z() > 0);
    CHECK(simplex_quality<2>(hex, t) > 0.3);
  }
  for (int s = 0; s < 6; ++s) { // a rib line: n edges from the centre to corner s, on its ray
    const Vec3 c(0.5 * std::cos(std::numbers::pi * s / 3), 0.5 * std::sin(std::numbers::pi * s / 3), 0);
    int on_ray = 0;
    for (int e = 0; e < hex.count<1>(); ++e) {
      const auto v = hex.simplex<1>(e);
      const Vec3 a = hex.position(v[0]), b = hex.position(v[1]);
      if (a.cross(c).norm() < 1e-12 && b.cross(c).norm() < 1e-12 && a.dot(c) >= 0 && b.dot(c) >= 0) ++on_ray;
    }
    CHECK(on_ray == 32);
  }
  CHECK_THROWS_AS(make_polygon_shell(0.5, 2, 4), input_error);
  CHECK_THROWS_AS(make_polygon_shell(0.5, 6, 0), input_error);

  const auto rect = make_rectangle_shell(2, 1, 4, 3);
  CHECK(rect.vertex_count() == 20);
  CHECK(rect.count<2>() == 24);
  CHECK(boundary_faces<2>(rect).size() == 2 * (4 + 3));
  CHECK(euler_characteristic(rect) == 1);
  CHECK(consistently_oriented<2>(rect));

  const auto cyl = make_cylinder_shell(1, 2, 12, 5);
  CHECK(cyl.vertex_count() == 12 * 6);
  CHECK(euler_characteristic(cyl) == 0); // annulus
  CHECK(boundary_faces<2>(cyl).size() == 24);
  CHECK(consistently_oriented<2>(cyl));
  for (int t = 0; t < cyl.count<2>(); ++t) {
    const auto& s = cyl.simplex<2>(t);
    const auto E = cyl.rest_edges<2>(t);
    const Vec3 mid = (cyl.position(s[0]) + cyl.position(s[1]) + cyl.position(s[2])) / 3;
    CHECK(E.col(0).cross(E.col(1)).dot(Vec3(mid.x(), mid.y(), 0)) > 0); // outward
  }
  for (const auto* m : {&disk, &rect, &cyl})
    validate_mesh(*m);
}

TEST_CASE("rods: polyline, helix, circle; rod ends are the K = 1 boundary faces") {
  const auto helix = make_helix_rod(1.0, 0.5, 3, 60);
  CHECK(helix.count<1>() == 60);
  CHECK(boundary_faces<1>(helix) == std::vector<int>{0, 60});
  CHECK(manifold_face_pairs<1>(helix).size() == 59);
  double len = 0;
  for (int e = 0; e < helix.count<1>(); ++e)
    len += helix.rest_measure<1>(e);
  // inscribed polygon of a helix of length 3 * sqrt((2 pi)^2 + 0.25): relative error ~ (dt)^2/24, dt = pi/10
  const double exact = 3 * std::sqrt(4 * std::numbers::pi * std::numbers::pi + 0.25);
  CHECK(len == doctest::Approx(exact).epsilon(0.005));
  CHECK(len < exact);

  const auto ring = make_circle_rod(1.0, 40);
  CHECK(ring.count<1>() == 40);
  CHECK(boundary_faces<1>(ring).empty());
  CHECK(euler_characteristic(ring) == 0);
  CHECK(consistently_oriented<1>(ring));
  CHECK(components<1>(ring).count == 1);
  CHECK_THROWS_AS(make_circle_rod(1.0, 2), input_error);
}

TEST_CASE("non-manifold faces and vertices, components") {
  SimplicialComplex c;
  for (Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(5, 5, 5)})
    c.add_vertex(p);
  // three triangles on edge (0 1): a fin
  c.add<2>({0, 1, 2});
  c.add<2>({1, 0, 3});
  c.add<2>({0, 1, 4});
  CHECK(non_manifold_faces<2>(c) == std::vector<int>{c.find<1>({0, 1})});
  // two tets touching only at vertex 0; a rod junction of valence 3 at vertex 5
  SimplicialComplex d;
  for (Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(-1, 0, 0), Vec3(0, -1, 0),
                 Vec3(0, 0, -1), Vec3(3, 0, 0), Vec3(4, 0, 0), Vec3(3, 1, 0), Vec3(3, 0, 1)})
    d.add_vertex(p);
  d.add<3>({0, 1, 2, 3});
  d.add<3>({0, 5, 4, 6});
  d.add_material({});
  for (int w : {8, 9, 10})
    d.tag<1>(d.add<1>({7, w}), 0);
  d.tag_all<3>(0);
  CHECK(non_manifold_vertices<3>(d) == std::vector<int>{0});
  CHECK(non_manifold_faces<1>(d, SimplexFilter::tagged) == std::vector<int>{7}); // valence-3 rod junction
  CHECK(non_manifold_vertices<1>(d, SimplexFilter::tagged) == std::vector<int>{7});
  // with every edge counted, the tets' corners are rod-like junctions too (valence 3 and 6)
  CHECK(non_manifold_faces<1>(d).size() == 8);
  CHECK(components<3>(d).count == 2);
  CHECK(components<3>(d, SimplexFilter::tagged, Adjacency::through_vertices).count == 1);
  CHECK(components<1>(d).count == 1);
  CHECK(components<1>(d).members(0).size() == 3);
  CHECK(components<2>(d).count == 0); // no tagged triangles
}

TEST_CASE("orient_consistently repairs random flips and detects a Moebius strip") {
  auto sphere = make_sphere_shell(1.0, 2);
  std::mt19937 rng(7);
  for (int t = 0; t < sphere.count<2>(); ++t)
    if (rng() % 2) sphere.flip<2>(t);
  CHECK_FALSE(consistently_oriented<2>(sphere));
  const bool first_flipped = sphere.rest_edges<2>(0)
                                 .col(0)
                                 .cross(sphere.rest_edges<2>(0).col(1))
                                 .dot(sphere.position(sphere.simplex<2>(0)[0])) < 0;
  const auto rep = orient_consistently<2>(sphere);
  CHECK(rep.components == 1);
  CHECK(rep.non_orientable.empty());
  CHECK(consistently_oriented<2>(sphere));
  // triangle 0 kept its orientation, so the whole surface is outward iff triangle 0 was
  const double vol = enclosed_volume(sphere);
  CHECK(std::abs(vol) > 3.5); // ~ 4/3 pi minus the inscribed-polyhedron deficit
  CHECK((vol < 0) == first_flipped);

  // Moebius strip: a 10 x 1 strip whose last column is the first with the rows swapped
  SimplicialComplex m;
  const int n = 10;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 2; ++j) {
      const double t = 2 * std::numbers::pi * i / n, w = j - 0.5;
      m.add_vertex(Vec3((2 + w * std::cos(t / 2)) * std::cos(t), (2 + w * std::cos(t / 2)) * std::sin(t),
                        w * std::sin(t / 2)));
    }
  auto id = [&](int i, int j) { return i < n ? 2 * i + j : 2 * 0 + (1 - j); };
  for (int i = 0; i < n; ++i) {
    m.add<2>({id(i, 0), id(i + 1, 0), id(i + 1, 1)});
    m.add<2>({id(i, 0), id(i + 1, 1), id(i, 1)});
  }
  m.tag_all<2>(-1);
  const auto mr = orient_consistently<2>(m, SimplexFilter::all);
  CHECK(mr.components == 1);
  CHECK(mr.non_orientable == std::vector<int>{0});
  CHECK(boundary_faces<2>(m).size() == 2 * n); // one boundary curve of twice the length
}
