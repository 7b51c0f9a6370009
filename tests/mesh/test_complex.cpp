// SimplicialComplex: creation, lookup, face tables, incidence and orientation signs.
#include <anydim/mesh.hpp>

#include <doctest/doctest.h>

#include <random>
#include <set>

using namespace anydim;

namespace {

/// A random mixed complex: random tets, triangles and edges over a small vertex set (many shared faces).
SimplicialComplex random_complex(unsigned seed, int nv, int ntet, int ntri, int nedge) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  SimplicialComplex c;
  for (int i = 0; i < nv; ++i)
    c.add_vertex(Vec3(u(rng), u(rng), u(rng)));
  std::uniform_int_distribution<int> pick(0, nv - 1);
  auto distinct = [&](auto& s) {
    for (;;) {
      for (auto& v : s)
        v = pick(rng);
      std::set<int> set(s.begin(), s.end());
      if (set.size() == s.size()) return;
    }
  };
  for (int i = 0; i < ntet; ++i) {
    Tet t;
    distinct(t);
    c.add<3>(t);
  }
  for (int i = 0; i < ntri; ++i) {
    Triangle t;
    distinct(t);
    c.add<2>(t);
  }
  for (int i = 0; i < nedge; ++i) {
    Edge e;
    distinct(e);
    c.add<1>(e);
  }
  return c;
}

template <int K, int J>
void check_faces_and_cofaces(const SimplicialComplex& c) {
  constexpr auto lf = local_faces<K, J>();
  std::size_t incidences = 0;
  for (int k = 0; k < c.count<K>(); ++k) {
    const auto& s = c.simplex<K>(k);
    const auto ids = c.faces<K, J>(k);
    for (std::size_t f = 0; f < lf.size(); ++f) {
      std::array<int, J + 1> fv{};
      for (int a = 0; a <= J; ++a)
        fv[static_cast<std::size_t>(a)] = s[static_cast<std::size_t>(lf[f][a])];
      if constexpr (J == 0) {
        CHECK(ids[f] == fv[0]);
      } else {
        // every face of every simplex exists and is the simplex found by its vertex set
        REQUIRE(c.find<J>(fv) == ids[f]);
        CHECK(detail::sorted(c.simplex<J>(ids[f])) == detail::sorted(fv));
      }
      const auto row = c.cofaces<J, K>(ids[f]);
      CHECK(std::binary_search(row.begin(), row.end(), k)); // the face lists the simplex as coface
    }
    incidences += lf.size();
  }
  // and no coface row lists anything else: total row length = number of (simplex, face) pairs
  std::size_t total = 0;
  for (int j = 0; j < c.count<J>(); ++j)
    total += c.cofaces<J, K>(j).size();
  CHECK(total == incidences);
}

} // namespace

TEST_CASE("local_faces: boundary faces are opposite vertex i with sign (-1)^i, others lexicographic") {
  constexpr auto tf = local_faces<3, 2>();
  static_assert(tf[0] == std::array<int, 3>{1, 2, 3} && tf[1] == std::array<int, 3>{2, 0, 3});
  static_assert(tf[2] == std::array<int, 3>{0, 1, 3} && tf[3] == std::array<int, 3>{1, 0, 2});
  constexpr auto te = local_faces<3, 1>();
  static_assert(te[0] == std::array<int, 2>{0, 1} && te[5] == std::array<int, 2>{2, 3});
  constexpr auto tre = local_faces<2, 1>();
  static_assert(tre[0] == std::array<int, 2>{1, 2} && tre[1] == std::array<int, 2>{2, 0} &&
                tre[2] == std::array<int, 2>{0, 1});
  static_assert(local_faces<1, 0>()[1] == std::array<int, 1>{1});
  CHECK(tf.size() == 4);
}

TEST_CASE("a positive tet lists its faces with outward normals") {
  SimplicialComplex c;
  c.add_vertex(Vec3(0, 0, 0));
  c.add_vertex(Vec3(1, 0, 0));
  c.add_vertex(Vec3(0, 1, 0));
  c.add_vertex(Vec3(0, 0, 1));
  const int t = c.add<3>({0, 1, 2, 3});
  CHECK(c.rest_edges<3>(t).determinant() > 0);
  const Vec3 centroid = (c.position(0) + c.position(1) + c.position(2) + c.position(3)) / 4;
  for (int f : c.faces<3, 2>(t)) {
    const auto& s = c.simplex<2>(f);
    const Vec3 n = (c.position(s[1]) - c.position(s[0])).cross(c.position(s[2]) - c.position(s[0]));
    CHECK(n.dot(c.position(s[0]) - centroid) > 0);
  }
  for (int i = 0; i < 4; ++i)
    CHECK(c.induced_sign<3>(t, i) == 1);                                  // faces created from this tet
  CHECK(c.rest_measure<3>(t) == doctest::Approx(1.0 / 6).epsilon(1e-15)); // exact up to round-off
  CHECK(c.rest_measure<2>(c.find<2>({0, 1, 2})) == doctest::Approx(0.5).epsilon(1e-15));
  CHECK(c.rest_measure<1>(c.find<1>({1, 2})) == doctest::Approx(std::sqrt(2.0)).epsilon(1e-15));

  // Flipping reverses every induced sign and keeps the face tables consistent with the vertex order.
  c.flip<3>(t);
  CHECK(c.simplex<3>(t) == Tet{0, 1, 3, 2});
  for (int i = 0; i < 4; ++i)
    CHECK(c.induced_sign<3>(t, i) == -1);
  check_faces_and_cofaces<3, 2>(c);
  check_faces_and_cofaces<3, 1>(c);
}

TEST_CASE("adding a simplex finds existing faces; lookup ignores vertex order") {
  SimplicialComplex c;
  for (int i = 0; i < 5; ++i)
    c.add_vertex(Vec3(i, i * i, i * i * i));
  const int t0 = c.add<3>({0, 1, 2, 3});
  const int t1 = c.add<3>({1, 2, 3, 4}); // shares triangle (1 2 3) and its three edges
  CHECK(t0 == 0);
  CHECK(t1 == 1);
  CHECK(c.count<1>() == 9);
  CHECK(c.count<2>() == 7);
  CHECK(c.add<3>({3, 2, 1, 0}) == t0); // same vertex set: found, not duplicated
  CHECK(c.count<3>() == 2);
  CHECK(c.find<2>({3, 1, 2}) >= 0);
  CHECK(c.find<2>({0, 1, 4}) == -1);
  const int shared = c.find<2>({1, 2, 3});
  CHECK(c.coface_count<2, 3>(shared) == 2);
  // the two tets induce opposite orientations on the shared face when both are positive
  // (here t0 and t1 have volume signs we check explicitly)
  const double s0 = c.rest_edges<3>(t0).determinant(), s1 = c.rest_edges<3>(t1).determinant();
  int i0 = 0, i1 = 0;
  while (c.faces<3, 2>(t0)[static_cast<std::size_t>(i0)] != shared)
    ++i0;
  while (c.faces<3, 2>(t1)[static_cast<std::size_t>(i1)] != shared)
    ++i1;
  const int same_volume_sign = (s0 > 0) == (s1 > 0) ? 1 : -1;
  CHECK(c.induced_sign<3>(t0, i0) * c.induced_sign<3>(t1, i1) == -same_volume_sign);

  CHECK_THROWS_AS(c.add<2>({0, 0, 1}), input_error);
  CHECK_THROWS_WITH(c.add<1>({0, 7}), doctest::Contains("references vertex 7"));
}

TEST_CASE("incidence is consistent both ways on random mixed complexes") {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto c = random_complex(seed, 12 + static_cast<int>(seed), 30, 20, 15);
    check_faces_and_cofaces<1, 0>(c);
    check_faces_and_cofaces<2, 0>(c);
    check_faces_and_cofaces<2, 1>(c);
    check_faces_and_cofaces<3, 0>(c);
    check_faces_and_cofaces<3, 1>(c);
    check_faces_and_cofaces<3, 2>(c);
    // every lower simplex created from a tet has the tet among its cofaces (transitivity)
    for (int t = 0; t < c.count<3>(); ++t)
      for (int e : c.faces<3, 1>(t))
        for (int tri : c.cofaces<1, 2>(e)) {
          (void)tri;
          CHECK(c.coface_count<1, 3>(e) >= 1);
        }
  }
}

TEST_CASE("tags: materials, tagged lists, tags on missing simplices") {
  SimplicialComplex c;
  for (int i = 0; i < 4; ++i)
    c.add_vertex(Vec3(i == 1, i == 2, i == 3));
  c.add<3>({0, 1, 2, 3});
  Material steel;
  steel.name = "steel";
  steel.young = 2e11;
  steel.poisson = 0.25;
  const int m = c.add_material(steel);
  c.tag<2>(Triangle{2, 1, 3}, m); // a shell on a tet face
  c.tag<1>(Edge{3, 0}, m);        // a rod along a tet edge
  CHECK(c.tagged<2>() == std::vector<int>{c.find<2>({1, 2, 3})});
  CHECK(c.tagged<1>() == std::vector<int>{c.find<1>({0, 3})});
  CHECK(c.tagged<3>().empty());
  CHECK(c.material<2>(c.find<2>({1, 2, 3})) == m);
  CHECK(c.material_at(m).lame_mu() == doctest::Approx(2e11 / 2.5));
  CHECK_THROWS_AS(c.tag<2>(Triangle{0, 1, 4}, m), missing_simplex_error);
  try {
    c.tag<1>(Edge{1, 7}, m);
    FAIL("expected missing_simplex_error");
  } catch (const missing_simplex_error& e) {
    CHECK(std::string(e.what()).find("edge (1 7)") != std::string::npos);
    CHECK(e.where().dimension == 1);
  }
  CHECK_THROWS_AS((void)c.material_at(3), input_error);
}
