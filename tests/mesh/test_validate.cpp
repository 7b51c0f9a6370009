// Validation: each defect raises its own error type with a message naming the element.
#include <anydim/mesh.hpp>

#include <doctest/doctest.h>

#include <limits>

using namespace anydim;

namespace {

SimplicialComplex unit_tet() {
  SimplicialComplex c;
  c.add_vertex(Vec3(0, 0, 0));
  c.add_vertex(Vec3(1, 0, 0));
  c.add_vertex(Vec3(0, 1, 0));
  c.add_vertex(Vec3(0, 0, 1));
  c.add<3>({0, 1, 2, 3});
  return c;
}

template <class E>
std::string message_of(const SimplicialComplex& c, const ValidationOptions& o = {}) {
  try {
    validate_mesh(c, o);
  } catch (const E& e) {
    return e.what();
  }
  return "no exception";
}

bool contains(const std::string& s, const std::string& sub) {
  return s.find(sub) != std::string::npos;
}

} // namespace

TEST_CASE("a valid mixed mesh passes") {
  auto c = unit_tet();
  const int v = c.add_vertex(Vec3(0, 0, 2));
  c.add<1>({3, v});
  c.add_material({});
  c.tag_all<1>(0);
  CHECK(check_mesh(c).empty());
  validate_mesh(c);
}

TEST_CASE("non-finite coordinates") {
  auto c = unit_tet();
  c.set_position(2, Vec3(0, std::numeric_limits<double>::quiet_NaN(), 0));
  const auto msg = message_of<non_finite_coordinate_error>(c);
  CHECK(contains(msg, "vertex 2"));
  CHECK_THROWS_AS(validate_mesh(c), input_error); // the typed errors are input_errors
}

TEST_CASE("duplicate vertices within the tolerance") {
  auto c = unit_tet();
  const int d = c.add_vertex(Vec3(1, 0, 1e-13)); // 1e-13 < 1e-10 * diag(= sqrt 2)
  const int far = c.add_vertex(Vec3(0.5, 0.5, 0.5));
  c.add<1>({d, far});
  const auto msg = message_of<duplicate_vertex_error>(c);
  CHECK(contains(msg, "vertex 4"));
  CHECK(contains(msg, "coincides with vertex 1"));
  try {
    validate_mesh(c);
  } catch (const duplicate_vertex_error& e) {
    CHECK(e.where().id == d);
    CHECK(e.where().other == 1);
    CHECK(e.defect() == MeshDefect::duplicate_vertex);
  }
  ValidationOptions loose;
  loose.duplicate_tolerance = 1e-15; // below the separation: now it is not a duplicate
  loose.check_conformity = false;
  CHECK(check_mesh(c, loose).empty());
}

TEST_CASE("unreferenced vertices") {
  auto c = unit_tet();
  c.add_vertex(Vec3(3, 3, 3));
  CHECK(contains(message_of<unreferenced_vertex_error>(c), "vertex 4 at (3 3 3) is in no edge"));
  ValidationOptions o;
  o.allow_unreferenced = true;
  CHECK(check_mesh(c, o).empty());
}

TEST_CASE("degenerate and inverted rest simplices name the element and its quality") {
  auto c = unit_tet();
  c.add_vertex(Vec3(2, 0, 0));
  c.add_vertex(Vec3(3, 0, 1e-9));
  c.add_vertex(Vec3(2.5, 1e-12, 0)); // a sliver triangle, quality ~ 1e-12
  c.add<2>({4, 5, 6});
  const auto msg = message_of<degenerate_simplex_error>(c);
  CHECK(contains(msg, "triangle"));
  CHECK(contains(msg, "(vertices 4 5 6)"));
  CHECK(contains(msg, "rest quality"));
  try {
    validate_mesh(c);
  } catch (const degenerate_simplex_error& e) {
    CHECK(e.where().dimension == 2);
    CHECK(std::abs(e.where().quality) < 1e-6);
  }

  SimplicialComplex inv;
  for (Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)})
    inv.add_vertex(p);
  inv.add<3>({0, 2, 1, 3}); // negative orientation
  const auto imsg = message_of<inverted_simplex_error>(inv);
  CHECK(contains(imsg, "tet 0 (vertices 0 2 1 3) is inverted"));
  CHECK(contains(imsg, "signed volume -0.1666"));
  try {
    validate_mesh(inv);
  } catch (const inverted_simplex_error& e) {
    // the regular-tet-normalised quality of the corner tet: 6V / (l_rms^3 sqrt(4/8)), l_rms^2 = 1.5
    CHECK(e.where().quality == doctest::Approx(-1.0 / (std::pow(1.5, 1.5) * std::sqrt(0.5))).epsilon(1e-12));
  }
  // a flat tet is degenerate, not inverted
  SimplicialComplex flat;
  for (Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.3, 0.3, 1e-9)})
    flat.add_vertex(p);
  flat.add<3>({0, 1, 2, 3});
  CHECK(contains(message_of<degenerate_simplex_error>(flat), "tet 0"));
}

TEST_CASE("non-conforming input: T-junction on an edge, vertex on a triangle, vertex inside a tet") {
  // T-junction: a shell strip whose middle vertex lies on the long edge of its neighbour
  SimplicialComplex t;
  for (Vec3 p : {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 1, 0), Vec3(1, 0, 0), Vec3(1, -1, 0)})
    t.add_vertex(p);
  t.add<2>({0, 1, 2});
  t.add<2>({0, 4, 3});
  t.add<2>({3, 4, 1});
  const auto msg = message_of<nonconforming_mesh_error>(t);
  CHECK(contains(msg, "vertex 3"));
  CHECK(contains(msg, "edge"));
  CHECK(contains(msg, "(vertices 0 1)"));
  CHECK(contains(msg, "T-junction"));

  // a rod ending in the middle of a triangle
  SimplicialComplex r;
  for (Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.25, 0.25, 0), Vec3(0.25, 0.25, 1)})
    r.add_vertex(p);
  r.add<2>({0, 1, 2});
  r.add<1>({3, 4});
  CHECK(contains(message_of<nonconforming_mesh_error>(r), "inside triangle 0 (vertices 0 1 2)"));

  // a vertex inside a tet (of another rod)
  auto s = unit_tet();
  const int a = s.add_vertex(Vec3(0.1, 0.1, 0.1)), b = s.add_vertex(Vec3(2, 2, 2));
  s.add<1>({a, b});
  try {
    validate_mesh(s);
    FAIL("expected nonconforming_mesh_error");
  } catch (const nonconforming_mesh_error& e) {
    CHECK(e.where().dimension == 3);
    CHECK(e.where().other == a);
    CHECK(contains(e.what(), "tet 0"));
  }
}

TEST_CASE("tags on missing simplices and missing materials") {
  auto c = unit_tet();
  CHECK_THROWS_WITH_AS(c.tag<2>(Triangle{0, 1, 5}, 0), doctest::Contains("triangle (0 1 5)"),
                       missing_simplex_error);
  c.tag<3>(0, 2); // material 2 does not exist
  CHECK(contains(message_of<missing_material_error>(c),
                 "tet 0 (vertices 0 1 2 3) (solid) is tagged with material 2"));
  const auto all = check_mesh(c);
  REQUIRE(all.size() == 1);
  CHECK(all[0].defect == MeshDefect::missing_material);
}

TEST_CASE("check_mesh collects several problems") {
  auto c = unit_tet();
  c.add_vertex(Vec3(5, 5, 5));
  c.add_vertex(Vec3(6, 5, 5));
  c.add<3>({0, 2, 1, 3}); // same vertex set as tet 0: found, not a new tet
  CHECK(c.count<3>() == 1);
  const auto p = check_mesh(c);
  REQUIRE(p.size() == 2);
  CHECK(p[0].defect == MeshDefect::unreferenced_vertex);
  CHECK(p[1].where.id == 5);
}
