// Broad phase and primitives: the BVH's and the spatial hash's candidate sets equal the brute-force
// O(n^2) sets (self and two sets; the BVH after build and after refit); primitive extraction and the
// pair rules.
#include <anydim/contact/bvh.hpp>
#include <anydim/contact/mesh_primitives.hpp>
#include <anydim/contact/primitives.hpp>
#include <anydim/contact/spatial_hash.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <random>

using namespace anydim;
using namespace anydim::contact;

namespace {

std::vector<Aabb> random_soup(std::mt19937_64& g, int n) {
  std::uniform_real_distribution<double> U(0, 10), S(0, 1);
  std::vector<Aabb> boxes;
  for (int i = 0; i < n; ++i) {
    Aabb b;
    const Vec3 c(U(g), U(g), U(g));
    // Mixed sizes: mostly small, some flat (zero thickness on one axis: touching counts), a few large.
    Vec3 h = Vec3(S(g), S(g), S(g)) * (i % 17 == 0 ? 3.0 : 0.4);
    if (i % 5 == 0) h[i % 3] = 0;
    b.extend(c - h);
    b.extend(c + h);
    boxes.push_back(b);
  }
  return boxes;
}

std::vector<std::pair<int, int>> brute_self(const std::vector<Aabb>& b) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < int(b.size()); ++i)
    for (int j = i + 1; j < int(b.size()); ++j)
      if (b[size_t(i)].overlaps(b[size_t(j)])) out.emplace_back(i, j);
  return out;
}
std::vector<std::pair<int, int>> brute_two(const std::vector<Aabb>& a, const std::vector<Aabb>& b) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < int(a.size()); ++i)
    for (int j = 0; j < int(b.size()); ++j)
      if (a[size_t(i)].overlaps(b[size_t(j)])) out.emplace_back(i, j);
  return out;
}
std::vector<std::pair<int, int>> sorted(std::vector<std::pair<int, int>> v) {
  std::sort(v.begin(), v.end());
  return v;
}

} // namespace

TEST_CASE("Bvh: self and two-tree candidate sets equal brute force, after build and after refit") {
  std::mt19937_64 g(3);
  for (int leaf : {1, 4, 8}) {
    CAPTURE(leaf);
    auto A = random_soup(g, 600), B = random_soup(g, 300);
    Bvh ta(A, leaf), tb(B, leaf);
    const auto self = sorted(ta.self_pairs());
    CHECK(self == brute_self(A)); // exact equality: also catches duplicates
    CHECK(!self.empty());         // the soup is dense enough to have pairs (else the check is vacuous)
    CHECK(sorted(ta.pairs(tb)) == brute_two(A, B));
    // Refit with moved boxes (same primitives): still exact.
    A = random_soup(g, 600);
    ta.refit(A);
    CHECK(sorted(ta.self_pairs()) == brute_self(A));
    CHECK(sorted(ta.pairs(tb)) == brute_two(A, B));
  }
  Bvh empty(std::vector<Aabb>{});
  CHECK(empty.self_pairs().empty());
  Aabb bad;
  bad.extend(Vec3(NAN, 0, 0));
  CHECK_THROWS_AS(Bvh(std::vector<Aabb>{bad}), input_error);
  CHECK_THROWS_AS(Bvh(std::vector<Aabb>{Aabb{}}), input_error); // empty box
}

TEST_CASE("SpatialHash: self and two-set candidate sets equal brute force, oversized and degenerate boxes") {
  std::mt19937_64 g(4);
  auto hash_self = [](const std::vector<Aabb>& a) {
    std::vector<std::pair<int, int>> out;
    SpatialHash::self_query(a, [&](int i, int j) { out.emplace_back(i, j); });
    return sorted(out);
  };
  auto hash_two = [](const std::vector<Aabb>& a, const std::vector<Aabb>& b) {
    std::vector<std::pair<int, int>> out;
    SpatialHash::query(a, b, [&](int i, int j) { out.emplace_back(i, j); });
    return sorted(out);
  };
  for (int round = 0; round < 3; ++round) {
    CAPTURE(round);
    auto A = random_soup(g, 600), B = random_soup(g, 300);
    if (round > 0) { // boxes spanning > 4096 cells go through the brute-force path, in either set
      Aabb big;
      big.extend(Vec3(-1, -1, -1));
      big.extend(Vec3(11, 11, 11));
      (round == 1 ? A : B).insert((round == 1 ? A : B).begin() + 7, big);
      A.push_back(big);
    }
    const auto self = hash_self(A);
    CHECK(self == brute_self(A)); // exact equality: also catches duplicates
    CHECK(!self.empty());
    CHECK(hash_two(A, B) == brute_two(A, B));
    CHECK(hash_two(B, A) == brute_two(B, A));
  }
  // Degenerate sets: all boxes one point (zero extent, zero span), and touching faces (closed boxes).
  std::vector<Aabb> same(5);
  for (Aabb& b : same)
    b.extend(Vec3(1, 2, 3));
  CHECK(hash_self(same) == brute_self(same));
  CHECK(hash_self(same).size() == 10);
  std::vector<Aabb> touch(2);
  touch[0].extend(Vec3(0, 0, 0));
  touch[0].extend(Vec3(1, 1, 1));
  touch[1].extend(Vec3(1, 0, 0));
  touch[1].extend(Vec3(2, 1, 1));
  CHECK(hash_self(touch).size() == 1);
  CHECK(hash_self({}).empty());
  Aabb bad;
  bad.extend(Vec3(NAN, 0, 0));
  CHECK_THROWS_AS(hash_self({bad, touch[0]}), input_error);
  CHECK_THROWS_AS(hash_two({touch[0]}, {Aabb{}}), input_error); // empty box
  Aabb far_lo, far_hi; // finite boxes whose union spans more than the double range
  far_lo.extend(Vec3(-1e308, 0, 0));
  far_hi.extend(Vec3(1e308, 0, 0));
  CHECK_THROWS_AS(hash_self({far_lo, far_hi}), input_error);
}

TEST_CASE("make_primitives: deduplicated edges, rods, points, components") {
  // Two triangles sharing edge (1, 2); a free rod 5-6 and a rod on triangle edge 0-1.
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {1, 3, 2}};
  const std::vector<std::array<int, 2>> rods{{5, 6}, {1, 0}};
  const std::vector<double> radii{0.1, 0.05};
  const auto P = make_primitives(8, tris, rods, radii);
  CHECK(P.triangles.size() == 2);
  CHECK(P.edges.size() == 6); // 5 triangle edges + the free rod (rod 1-0 is a triangle edge)
  int rods_found = 0;
  for (std::size_t e = 0; e < P.edges.size(); ++e)
    if (P.edge_is_rod[e]) {
      ++rods_found;
      CHECK(P.edge_radius[e] > 0);
    }
  CHECK(rods_found == 2);
  CHECK(P.points.size() == 6);   // vertex 4 and 7 are unused
  CHECK(P.component_count == 2); // the two triangles (+ rod 0-1), the free rod
  CHECK(P.triangle_component[0] == P.triangle_component[1]);
  CHECK_THROWS_AS(make_primitives(3, tris, rods, radii), input_error); // vertex out of range
  const std::vector<double> neg{-1, 0.1};
  CHECK_THROWS_AS(make_primitives(8, tris, rods, neg), input_error);
}

TEST_CASE("candidate_pairs: pair rules (shared vertices, masks, non-colliding components, self contact)") {
  // Sheet A: two triangles in z = 0; sheet B: one triangle just above (z = 0.01).
  std::vector<Vec3> x{{0, 0, 0},        {1, 0, 0},        {0, 1, 0},       {1, 1, 0},
                      {0.2, 0.2, 0.01}, {0.8, 0.2, 0.01}, {0.2, 0.8, 0.01}};
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {1, 3, 2}, {4, 5, 6}};
  auto P = make_primitives(7, tris, {}, {});
  CHECK(P.component_count == 2);
  const auto C = candidate_pairs(P, x, x, 0.05);
  for (const auto& [p, t] : C.point_triangle) {
    const int v = P.points[size_t(p)];
    const auto& tri = P.triangles[size_t(t)];
    CHECK((v != tri[0] && v != tri[1] && v != tri[2])); // rule (1)
  }
  for (const auto& [a, b] : C.edge_edge)
    CHECK(!contact::detail::share_vertex(P.edges[size_t(a)], P.edges[size_t(b)]));
  // Vertex 4 of sheet B is over triangle 0 of sheet A: that pair is a candidate.
  const int p4 = int(std::find(P.points.begin(), P.points.end(), 4) - P.points.begin());
  CHECK(std::count(C.point_triangle.begin(), C.point_triangle.end(), std::pair<int, int>{p4, 0}) == 1);
  // Non-colliding components: no cross pair at all; self contact inside sheet A's two triangles (vertex 3
  // is not near triangle 0) gives nothing either, so everything vanishes.
  CollisionFilter f;
  f.non_colliding = {{0, 1}};
  const auto C2 = candidate_pairs(P, x, x, 0.05, f);
  for (const auto& [p, t] : C2.point_triangle)
    CHECK(P.point_component[size_t(p)] == P.triangle_component[size_t(t)]);
  CHECK(C2.point_triangle.size() < C.point_triangle.size());
  // Self contact off: only cross-component pairs.
  f = {};
  f.self_contact = false;
  for (const auto& [a, b] : candidate_pairs(P, x, x, 0.05, f).edge_edge)
    CHECK(P.edge_component[size_t(a)] != P.edge_component[size_t(b)]);
  // Mask: vertex 4 non-colliding -> point 4 has no candidates.
  P.vertex_mask[4] = 0;
  for (const auto& [p, t] : candidate_pairs(P, x, x, 0.05).point_triangle)
    CHECK(P.points[size_t(p)] != 4);
}

TEST_CASE("candidate_pairs equals the brute-force set on a random moving triangle soup") {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> U(0, 4), D(-0.3, 0.3);
  const int nt = 150;
  std::vector<Vec3> x0, x1;
  std::vector<std::array<int, 3>> tris;
  for (int t = 0; t < nt; ++t) {
    const Vec3 c(U(g), U(g), U(g));
    for (int k = 0; k < 3; ++k) {
      x0.push_back(c + Vec3(D(g), D(g), D(g)));
      x1.push_back(x0.back() + Vec3(D(g), D(g), D(g)));
    }
    // Every third triangle shares a vertex with the previous one (exercises rule 1).
    tris.push_back({3 * t, 3 * t + 1, t % 3 == 2 ? 3 * t - 1 : 3 * t + 2});
  }
  const auto P = make_primitives(int(x0.size()), tris, {}, {});
  const double d = 0.02;
  const auto C = candidate_pairs(P, x0, x1, d);
  const auto B = swept_boxes(P, x0, x1, d);
  const CollisionFilter f;
  std::vector<std::pair<int, int>> pt, ee;
  for (int p = 0; p < int(P.points.size()); ++p)
    for (int t = 0; t < int(P.triangles.size()); ++t)
      if (B.points[size_t(p)].overlaps(B.triangles[size_t(t)]) && may_collide_point_triangle(P, f, p, t))
        pt.emplace_back(p, t);
  for (int a = 0; a < int(P.edges.size()); ++a)
    for (int b = a + 1; b < int(P.edges.size()); ++b)
      if (B.edges[size_t(a)].overlaps(B.edges[size_t(b)]) && may_collide_edge_edge(P, f, a, b))
        ee.emplace_back(a, b);
  CHECK(C.point_triangle == pt);
  CHECK(C.edge_edge == ee);
  CHECK(!pt.empty());
  CHECK(!ee.empty());
  const auto H = candidate_pairs(P, x0, x1, d, f, BroadPhase::hash); // the same set from the hash
  CHECK(H.point_triangle == pt);
  CHECK(H.edge_edge == ee);
}

TEST_CASE("primitives_from_complex: tet boundary + shell triangle + rod") {
  SimplicialComplex c;
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(2, 0, 0),
                        Vec3(2, 1, 0), Vec3(3, 0, 0), Vec3(4, 0, 0)})
    c.add_vertex(p);
  c.add<3>(Tet{0, 1, 2, 3});
  c.add<2>(Triangle{1, 4, 5}); // a shell fin attached at vertex 1
  const int e = c.add<1>(Edge{6, 7});
  Material rod;
  rod.rod_radii = {0.01, 0.02};
  c.tag<1>(e, c.add_material(rod));
  const auto P = primitives_from_complex(c, 0.5);
  CHECK(P.triangles.size() == 5); // 4 tet faces + the shell
  int rods = 0;
  for (std::size_t k = 0; k < P.edges.size(); ++k)
    if (P.edge_is_rod[k]) {
      ++rods;
      CHECK(P.edge_radius[k] == 0.02); // the larger semi-axis of the tagged material
    }
  CHECK(rods == 1);
  CHECK(P.edges.size() == 10);   // 6 tet edges, the shell's 1-4, 4-5, 5-1, the rod
  CHECK(P.component_count == 2); // tet + shell share vertex 1; the rod is alone
}

TEST_CASE("BroadPhaseCache: refitted trees give the uncached candidates; a scrambled soup rebuilds them") {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> U(0, 4), D(-0.3, 0.3), W(-0.02, 0.02);
  const int nt = 200;
  std::vector<Vec3> x;
  std::vector<std::array<int, 3>> tris;
  for (int t = 0; t < nt; ++t) {
    const Vec3 c(U(g), U(g), U(g));
    for (int k = 0; k < 3; ++k)
      x.push_back(c + Vec3(D(g), D(g), D(g)));
    tris.push_back({3 * t, 3 * t + 1, 3 * t + 2}); // separate triangles: each keeps its size below
  }
  const auto P = make_primitives(int(x.size()), tris, {}, {});
  const CollisionFilter f;
  BroadPhaseCache cache;
  auto same = [&](const std::vector<Vec3>& x0, const std::vector<Vec3>& x1) {
    const auto ref = candidate_pairs(P, x0, x1, 0.02, f);
    const auto got = candidate_pairs(P, x0, x1, 0.02, f, BroadPhase::bvh, &cache);
    CHECK(got.point_triangle == ref.point_triangle);
    CHECK(got.edge_edge == ref.edge_edge);
    return !ref.point_triangle.empty() && !ref.edge_edge.empty();
  };
  // Twenty small steps (a jitter of 2 % of a triangle's size): refits only, one build per tree.
  for (int step = 0; step < 20; ++step) {
    std::vector<Vec3> x1 = x;
    for (Vec3& p : x1)
      p += Vec3(W(g), W(g), W(g));
    CHECK(same(x, x1));
    x = x1;
  }
  CHECK(cache.triangles.builds() == 1);
  CHECK(cache.edges.builds() == 1);
  CHECK(cache.points.builds() == 1);
  // The triangles swap places (each moved to a random other triangle's place): the refitted tree's
  // internal boxes span the whole soup, its inflation far above twice the build's, so it is rebuilt.
  std::vector<Vec3> y = x;
  std::vector<int> perm(nt);
  for (int t = 0; t < nt; ++t)
    perm[size_t(t)] = t;
  std::shuffle(perm.begin(), perm.end(), g);
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      y[size_t(3 * t + k)] = x[size_t(3 * perm[size_t(t)] + k)];
  CHECK(same(y, y));
  CHECK(cache.triangles.builds() == 2);
  CHECK(cache.edges.builds() == 2);
  CHECK(cache.points.builds() == 2);
}
