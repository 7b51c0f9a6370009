// CGAL Mesh_3 tet meshing (the only test TU that includes cgal_mesh3.hpp: it is expensive to compile).
#include <anydim/mesh.hpp>
#include <anydim/mesh/cgal_mesh3.hpp>

#include <doctest/doctest.h>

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
/// The solid's boundary is a closed, orientable 2-manifold sphere.
void check_closed_ball(const SimplicialComplex& c) {
  CHECK(non_manifold_faces<3>(c).empty());
  const auto surf = extract_simplices<2>(c, boundary_faces<3>(c));
  CHECK(boundary_faces<2>(surf.mesh).empty());
  CHECK(non_manifold_faces<2>(surf.mesh).empty());
  CHECK(euler_characteristic(surf.mesh) == 2);
  CHECK(components<3>(c, SimplexFilter::all).count == 1);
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
  CHECK(st.volume == doctest::Approx(exact).epsilon(0.03));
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
  CHECK(st.volume == doctest::Approx(enclosed).epsilon(0.03));
  check_closed_ball(c);
  auto open = make_rectangle_shell(1, 1, 2, 2);
  CHECK_THROWS_WITH_AS(mesh_surface_interior(open, s), doctest::Contains("not closed"), input_error);
}

#endif // without CGAL this file has no tests
