// Intersection checker: known intersecting and non-intersecting configurations of triangles and rods,
// touching and coplanar cases (exact predicates), degenerate triangles, and the pair rules.
#include <anydim/contact/intersections.hpp>

#include <doctest/doctest.h>

using namespace anydim;
using namespace anydim::contact;

#if defined(ANYDIM_HAS_CGAL)

namespace {
using Kind = IntersectingPair::Kind;
/// Triangle (0, 1, 2) in z = 0 and triangle (3, 4, 5) given; the count of intersecting pairs.
int two_triangles(const Vec3& d, const Vec3& e, const Vec3& f, const CollisionFilter& filter = {}) {
  const std::vector<Vec3> x{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, d, e, f};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {3, 4, 5}};
  const auto P = make_primitives(6, tris, {}, {});
  const auto rep = count_intersections(P, x, filter);
  for (const auto& p : rep.pairs) {
    CHECK(p.kind == Kind::triangle_triangle);
    CHECK(p.a == 0);
    CHECK(p.b == 1);
  }
  return rep.count();
}
} // namespace

TEST_CASE("count_intersections: triangle pairs (exact predicates)") {
  CHECK(two_triangles({0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.3, 0.1, 1}) == 1);      // piercing
  CHECK(two_triangles({0.2, 0.2, 0.5}, {0.6, 0.2, 0.5}, {0.2, 0.6, 0.5}) == 0); // parallel, above
  CHECK(two_triangles({0.25, 0.25, 0}, {0.2, 0.2, 1}, {0.3, 0.1, 1}) == 1); // vertex touching the interior
  CHECK(two_triangles({0.1, 0.1, 0}, {2, 0.1, 0}, {0.1, 2, 0}) == 1);       // coplanar overlapping
  CHECK(two_triangles({2, 2, 0}, {3, 2, 0}, {2, 3, 0}) == 0);               // coplanar disjoint
  // 2^-40 above the plane: only exact arithmetic separates this from touching.
  CHECK(two_triangles({0.25, 0.25, 0x1p-40}, {0.2, 0.2, 1}, {0.3, 0.1, 1}) == 0);
  // Degenerate (collinear) second triangle piercing the first: decided as the segment it is.
  CHECK(two_triangles({0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.2, 0.2, 0.5}) == 1);
  CHECK(two_triangles({2, 2, -1}, {2, 2, 1}, {2, 2, 0.5}) == 0);
  // Non-colliding components are not reported.
  CollisionFilter f;
  f.non_colliding = {{0, 1}};
  CHECK(two_triangles({0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.3, 0.1, 1}, f) == 0);
}

TEST_CASE("count_intersections: pairs sharing vertices are excluded") {
  // A fan folded through itself: triangles (0,1,2) and (0,2,3) share edge 0-2 and (0,1,2), (0,4,5) share
  // vertex 0 while (0,4,5) pierces (0,1,2) away from vertex 0 -- excluded by the rule (documented).
  const std::vector<Vec3> x{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0.5, 0}, {0.3, 0.3, -1}, {0.3, 0.3, 1}};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {0, 2, 3}, {0, 4, 5}};
  const auto P = make_primitives(6, tris, {}, {});
  CHECK(count_intersections(P, x).count() == 0);
  // Without the shared vertex (a copy 6 of vertex 0) the same piercing is found.
  std::vector<Vec3> y = x;
  y.push_back(x[0]);
  const std::vector<std::array<int, 3>> tris2{{0, 1, 2}, {0, 2, 3}, {6, 4, 5}};
  const auto rep = count_intersections(make_primitives(7, tris2, {}, {}), y);
  CHECK(rep.count() == 2); // pierces (0,1,2) and touches (0,2,3) at the common point x0
}

TEST_CASE("count_intersections: rods (segment exact, capsules in double with rel_tol)") {
  // Triangle (0,1,2) in z = 0; rod 3-4.
  auto run = [](const Vec3& a, const Vec3& b, double r) {
    const std::vector<Vec3> x{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, a, b};
    const std::vector<std::array<int, 3>> tris{{0, 1, 2}};
    const std::vector<std::array<int, 2>> rods{{3, 4}};
    const std::vector<double> radii{r};
    return count_intersections(make_primitives(5, tris, rods, radii), x).count();
  };
  CHECK(run({0.2, 0.2, -1}, {0.2, 0.2, 1}, 0.0) == 1);     // zero-radius rod through the interior
  CHECK(run({0.2, 0.2, 0.005}, {0.2, 0.2, 1}, 0.01) == 1); // capsule end 0.005 above: overlaps
  CHECK(run({0.2, 0.2, 0.02}, {0.2, 0.2, 1}, 0.01) == 0);  // 0.02 above: clear
  CHECK(run({0.2, 0.2, 0.0}, {0.2, 0.2, 1}, 0.0) == 1);    // touching, exact
  // Rod-rod capsules (radii 0.1 each): centre lines 0.15 apart overlap, 0.25 apart do not, and exactly
  // 0.2 apart (resting contact, distance == radii sum, computed exactly here) is not an intersection.
  auto rods = [](double gap) {
    const std::vector<Vec3> x{{0, 0, 0}, {1, 0, 0}, {0.5, -1, gap}, {0.5, 1, gap}};
    const std::vector<std::array<int, 2>> e{{0, 1}, {2, 3}};
    const std::vector<double> r{0.1, 0.1};
    const auto rep = count_intersections(make_primitives(4, {}, e, r), x);
    for (const auto& p : rep.pairs)
      CHECK(p.kind == Kind::rod_rod);
    return rep.count();
  };
  CHECK(rods(0.15) == 1);
  CHECK(rods(0.25) == 0);
  CHECK(rods(0.2) == 0);
  CHECK_THROWS_AS(count_intersections(make_primitives(4, {}, {}, {}), std::vector<Vec3>(3)), input_error);
}

#endif
