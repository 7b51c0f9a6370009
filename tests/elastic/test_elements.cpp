// Finite-difference, symmetry and rigid-motion checks of every element energy.
#include "fd_check.hpp"

#include <anydim/elastic/density.hpp>
#include <anydim/elastic/discrete_elastic_rod.hpp>
#include <anydim/elastic/hinge.hpp>
#include <anydim/elastic/simplex_element.hpp>

#include <Eigen/Geometry>

using namespace anydim;

namespace {
Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond qr(n(rng), n(rng), n(rng), n(rng));
  return qr.normalized().toRotationMatrix();
}
template <int K>
std::array<Vec3, K + 1> reference_simplex() {
  std::array<Vec3, K + 1> X;
  X[0] = Vec3(0.1, -0.2, 0.05);
  const Mat3 B = (Mat3() << 1.0, 0.3, 0.1, 0.0, 0.9, 0.2, 0.1, 0.0, 1.1).finished();
  for (int k = 0; k < K; ++k)
    X[static_cast<std::size_t>(k + 1)] = X[0] + B.col(k);
  if constexpr (K == 2) X[2].z() = 0.3; // not planar with the axes, to exercise the rest frame
  return X;
}
} // namespace

TEST_CASE_TEMPLATE("simplex element gradient and Hessian match finite differences", Tag,
                   std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                   std::integral_constant<int, 3>) {
  constexpr int K = Tag::value;
  std::mt19937 rng(7 + K);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  auto run = [&](auto density) {
    using Dn = decltype(density);
    SimplexEnergy<K, Dn> term;
    const auto X = reference_simplex<K>();
    std::array<int, K + 1> v;
    for (int k = 0; k <= K; ++k)
      v[static_cast<std::size_t>(k)] = k;
    term.add(v, X, density);
    DofLayout layout{K + 1, 0};
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd q(layout.size());
      for (int k = 0; k <= K; ++k)
        q.segment<3>(3 * k) = 1.3 * X[static_cast<std::size_t>(k)] + Vec3(u(rng), u(rng), u(rng));
      const auto r = test::fd_check(term, 0, q, layout);
      CHECK(r.gradient_error < 1e-6);
      CHECK(r.hessian_error < 1e-6);
      CHECK(r.asymmetry < 1e-12); // symmetric by construction up to round-off
      // rigid motion: the energy is unchanged (round-off relative 1e-12)
      const Mat3 R = random_rotation(rng);
      Eigen::VectorXd qr = q;
      for (int k = 0; k <= K; ++k)
        qr.segment<3>(3 * k) = R * q.segment<3>(3 * k) + Vec3(1, -2, 3);
      LocalEnergy<3 * (K + 1)> a, b;
      EvalRequest req{EvalOrder::value, HessianProjection::none};
      term.evaluate(0, Configuration(q, layout), req, a);
      term.evaluate(0, Configuration(qr, layout), req, b);
      CHECK(std::abs(a.value - b.value) <= 1e-12 * std::abs(a.value));
    }
  };
  if constexpr (K == 1) {
    run(RodStretch{2.5});
  } else {
    run(StVK<K>{1.3, 0.7});
    run(StableNeoHookean<K>{1.3, 0.7});
    run(NeoHookean<K>{1.3, 0.7});
  }
}

TEST_CASE("hinge bending gradient and Hessian match finite differences") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  HingeBending term;
  const std::array<Vec3, 4> X{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.4, 0.9, 0.1), Vec3(0.6, -0.8, 0.2)};
  term.add({0, 1, 2, 3}, X, 1.7);
  DofLayout layout{4, 0};
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(12);
    for (int k = 0; k < 4; ++k)
      q.segment<3>(3 * k) = X[static_cast<std::size_t>(k)] + Vec3(u(rng), u(rng), u(rng));
    const auto r = test::fd_check(term, 0, q, layout);
    CHECK(r.gradient_error < 1e-6);
    CHECK(r.hessian_error < 1e-6);
    CHECK(r.asymmetry < 1e-12);
  }
}

TEST_CASE("discrete elastic rod joint gradient and Hessian match finite differences") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  const std::array<Vec3, 3> X{Vec3(0, 0, 0), Vec3(1, 0.1, 0), Vec3(1.8, 0.5, 0.3)};
  RodFrames frames;
  frames.add_edge(0, 1, X[0], X[1], Vec3(0, 0, 1));
  const Vec3 t0 = (X[1] - X[0]).normalized(), t1 = (X[2] - X[1]).normalized();
  frames.add_edge(1, 2, X[1], X[2], parallel_transport<double>(frames.reference(0), t0, t1));
  DofLayout layout{3, 2};
  DiscreteElasticRod term(layout);
  Eigen::Matrix2d B;
  B << 1.3, 0.0, 0.0, 0.6;
  term.add({0, 1, 2}, {0, 1}, frames, X, {0.2, -0.1}, B, 0.8);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(11);
    for (int k = 0; k < 3; ++k)
      q.segment<3>(3 * k) = X[static_cast<std::size_t>(k)] + Vec3(u(rng), u(rng), u(rng));
    q[9] = 0.2 + 3 * u(rng);
    q[10] = -0.1 + 3 * u(rng);
    const auto r = test::fd_check(term, 0, q, layout, &frames);
    CHECK(r.gradient_error < 1e-6);
    CHECK(r.hessian_error < 1e-6);
    CHECK(r.asymmetry < 1e-12);
  }
}
