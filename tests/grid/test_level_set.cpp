// Analytic signed distances, CSG, transforms and the node-based level set (thesis ch. 10).
#include <anydim/grid/level_set.hpp>
#include <anydim/grid/level_set_shapes.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include "../support/dim.hpp"
#include <cmath>
#include <limits>
#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
struct NanSdf {
  static constexpr int dimension = D;
  double distance(const Vec<D>&) const { return std::numeric_limits<double>::quiet_NaN(); }
};
template <int D>
Vec<D> random_point(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> U(lo, hi);
  Vec<D> x;
  for (int a = 0; a < D; ++a)
    x[a] = U(rng);
  return x;
}
} // namespace

TEST_CASE_TEMPLATE("analytic signed distances: sphere, box, half space, CSG", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const Sphere<D> s(Vec<D>::Constant(0.5), 0.25);
  CHECK(s.distance(Vec<D>::Constant(0.5)) == doctest::Approx(-0.25));
  Vec<D> x = Vec<D>::Constant(0.5);
  x[0] = 1.0;
  CHECK(s.distance(x) == doctest::Approx(0.25));

  const Box<D> b(Vec<D>::Zero(), Vec<D>::Ones());
  CHECK(b.distance(Vec<D>::Constant(0.5)) == doctest::Approx(-0.5)); // centre: distance to every face
  Vec<D> y = Vec<D>::Constant(0.5);
  y[D - 1] = 0.9;
  CHECK(b.distance(y) == doctest::Approx(-0.1));
  // outside a corner: Euclidean distance to the corner
  CHECK(b.distance(Vec<D>::Constant(2.0)) == doctest::Approx(std::sqrt(double(D))));

  const HalfSpace<D> hs(Vec<D>::Unit(D - 1) * 3.0, 0.2); // solid below x_{D-1} = 0.2
  CHECK(hs.distance(y) == doctest::Approx(0.7));

  std::mt19937 rng(7);
  const auto u = unite(s, b);
  const auto in = intersect(s, b);
  const auto df = subtract(b, s);
  const auto cp = complement(s);
  for (int k = 0; k < 100; ++k) {
    const Vec<D> p = random_point<D>(rng, -1.0, 2.0);
    CHECK(u.distance(p) == std::min(s.distance(p), b.distance(p)));
    CHECK(in.distance(p) == std::max(s.distance(p), b.distance(p)));
    CHECK(df.distance(p) == std::max(b.distance(p), -s.distance(p)));
    CHECK(cp.distance(p) == -s.distance(p));
  }
  static_assert(SignedDistance<decltype(unite(s, b, hs))>);
}

TEST_CASE_TEMPLATE("transforms preserve Euclidean signed distance", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  using M = Eigen::Matrix<double, D, D>;
  const Box<D> b(Vec<D>::Constant(-0.2), Vec<D>::Constant(0.3));
  M R = M::Identity();
  if constexpr (D == 2)
    R = Eigen::Rotation2Dd(0.7).toRotationMatrix();
  else
    R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec<D> t = Vec<D>::Constant(0.4);
  const auto tb = transform(b, R, t, 2.0);
  std::mt19937 rng(3);
  for (int k = 0; k < 100; ++k) {
    const Vec<D> p = random_point<D>(rng, -1.0, 1.0);
    const Vec<D> q = 2.0 * R * p + t; // image of p
    // distance scales with the uniform scale (exact SDF of the image)
    CHECK(tb.distance(q) == doctest::Approx(2.0 * b.distance(p)).epsilon(1e-12));
  }
  CHECK(translate(b, t).distance(t) == doctest::Approx(b.distance(Vec<D>::Zero())));
  M shear = M::Identity();
  shear(0, 1) = 0.3;
  CHECK_THROWS_AS(transform(b, shear, t), input_error);
  CHECK_THROWS_AS(Sphere<D>(Vec<D>::Zero(), -1.0), input_error);
  CHECK_THROWS_AS(Box<D>(Vec<D>::Ones(), Vec<D>::Zero()), input_error);
}

TEST_CASE_TEMPLATE("NodeLevelSet samples, interpolates and rejects NaN", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  IVec<D> n{};
  n.fill(8);
  const Lattice<D> lat(n, 0.125);
  // A plane is reproduced exactly by the multilinear interpolant (value and gradient).
  Vec<D> nrm = Vec<D>::LinSpaced(1.0, 2.0);
  nrm.normalize();
  const HalfSpace<D> plane(nrm, 0.6);
  const auto ls = NodeLevelSet<D>::sample(lat, plane);
  static_assert(SignedDistance<NodeLevelSet<D>>);
  std::mt19937 rng(5);
  for (int k = 0; k < 100; ++k) {
    const Vec<D> p = random_point<D>(rng, 0.0, 1.0);
    CHECK(ls.distance(p) == doctest::Approx(plane.distance(p)).epsilon(1e-12));
    CHECK((ls.gradient(p) - nrm).norm() < 1e-12); // linear: exact gradient, round-off only
    CHECK((ls.normal(p) - nrm).norm() < 1e-12);
    const Vec<D> exact = p - plane.distance(p) * nrm;
    if (exact.minCoeff() < 0.0 || exact.maxCoeff() > 1.0) continue; // clamped outside the box
    const Vec<D> c = ls.project_to_surface(p);
    CHECK(std::abs(plane.distance(c)) < 1e-12);
  }
  // Sphere: multilinear interpolation error O(h^2) (curvature 1/r, h = 1/8: bound h^2 / r).
  const Sphere<D> s(Vec<D>::Constant(0.5), 0.3);
  const auto lss = NodeLevelSet<D>::sample(lat, s);
  for (int k = 0; k < 100; ++k) {
    const Vec<D> p = random_point<D>(rng, 0.0, 1.0);
    CHECK(std::abs(lss.distance(p) - s.distance(p)) < lat.h() * lat.h() / 0.3);
  }
  // NaN anywhere is a typed error naming the node.
  NodeField<D> bad(lat, 0, 1.0);
  IVec<D> j{};
  j.fill(3);
  bad[0](j) = std::numeric_limits<double>::quiet_NaN();
  bool named = false;
  try {
    NodeLevelSet<D> l(bad);
  } catch (const input_error& e) {
    named = std::string(e.what()).find("(3, 3") != std::string::npos &&
            std::string(e.what()).find("not finite") != std::string::npos;
  }
  CHECK(named);
  CHECK_THROWS_AS(NodeLevelSet<D>::sample(lat, NanSdf<D>{}), input_error);
}
