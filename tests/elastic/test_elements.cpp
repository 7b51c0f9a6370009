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

namespace {
/// A 3 x 2 deformation gradient with principal Green strains g1, g2 along directions at angle phi
/// in the rest plane, rotated by R: F = R [U; 0] with U = sqrt(I + 2 G).
DeformationGradient<2> membrane_gradient(double g1, double g2, double phi, const Mat3& R) {
  const Eigen::Vector2d v1(std::cos(phi), std::sin(phi)), v2(-std::sin(phi), std::cos(phi));
  const Eigen::Matrix2d U =
      std::sqrt(1 + 2 * g1) * v1 * v1.transpose() + std::sqrt(1 + 2 * g2) * v2 * v2.transpose();
  DeformationGradient<2> F = DeformationGradient<2>::Zero();
  F.topRows<2>() = U;
  return R * F;
}
double min_eigenvalue(const Eigen::Matrix<double, 6, 6>& A) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(A, Eigen::EigenvaluesOnly)
      .eigenvalues()[0];
}
} // namespace

// Pipkin's relaxed membrane (StVK::membrane(..., tension_field = true), detail::RelaxedMembrane).
TEST_CASE("tension-field membrane: regions, finite differences, PSD Hessian, relaxation, C1 seams") {
  std::mt19937 rng(11);
  const StVK<2> plain = StVK<2>::membrane(2.0, 0.3, 0.5);
  StVK<2> relaxed = plain;
  relaxed.tension_field = true;
  const double mu = plain.mu, lambda = plain.lambda;
  const double kappa = detail::RelaxedMembrane::kappa(mu, lambda);
  using Region = detail::RelaxedMembrane::Region;
  // kappa is the uniaxial-stress stiffness: 1/2 Y h g^2 for the plane-stress constants (Y = 2, h = 0.5)
  CHECK(kappa == doctest::Approx(0.5 * 2.0 * 0.5).epsilon(1e-14));

  struct Case {
    double g1, g2;
    Region region;
  };
  // strains 0.03 or more from every seam (g1 = 0; s2 = 0 at g2 = -lambda g1 / (2 mu + lambda) =
  // -0.3 g1 here), far beyond the FD step, so the central differences see one smooth branch
  const Case cases[] = {{0.10, 0.05, Region::taut},      {0.12, -0.08, Region::wrinkled},
                        {0.05, -0.20, Region::wrinkled}, {-0.04, -0.10, Region::slack},
                        {0.20, 0.20, Region::taut},      {-0.05, -0.05, Region::slack}};
  for (const Case& c : cases) {
    CAPTURE(c.g1);
    CAPTURE(c.g2);
    const DeformationGradient<2> F = membrane_gradient(c.g1, c.g2, 0.7, random_rotation(rng));
    const detail::RelaxedMembrane m(mu, lambda, F);
    CHECK(m.region == c.region);
    CHECK(m.g1 == doctest::Approx(c.g1).epsilon(1e-12));
    CHECK(m.g2 == doctest::Approx(c.g2).epsilon(1e-12));
    DensityDerivatives<2> d, dp;
    relaxed.derivatives(F, true, d);
    plain.derivatives(F, true, dp);
    CHECK(d.psi == doctest::Approx(relaxed.energy(F)).epsilon(1e-14));
    // central differences of psi -> P and P -> dP (step 1e-6: truncation and round-off ~1e-12 relative)
    const double h = 1e-6, scale = std::max(d.P.norm(), 1e-300);
    double gerr = 0.0, herr = 0.0;
    for (int a = 0; a < 6; ++a) {
      DeformationGradient<2> Fp = F, Fm = F;
      Fp(a % 3, a / 3) += h;
      Fm(a % 3, a / 3) -= h;
      DensityDerivatives<2> ep, em;
      relaxed.derivatives(Fp, false, ep);
      relaxed.derivatives(Fm, false, em);
      gerr = std::max(gerr, std::abs((ep.psi - em.psi) / (2 * h) - d.P(a % 3, a / 3)));
      for (int b = 0; b < 6; ++b)
        herr = std::max(herr, std::abs((ep.P(b % 3, b / 3) - em.P(b % 3, b / 3)) / (2 * h) - d.dP(b, a)));
    }
    if (c.region == Region::slack) { // nothing stored, nothing to differentiate
      CHECK(d.psi == 0.0);
      CHECK(d.P.norm() == 0.0);
      CHECK(d.dP.norm() == 0.0);
    } else {
      CHECK(gerr <= 1e-7 * scale);
      CHECK(herr <= 1e-6 * d.dP.norm());
    }
    // the relaxed energy never exceeds StVK; taut it is StVK, bitwise
    CHECK(d.psi <= dp.psi);
    if (c.region == Region::taut) {
      CHECK(d.psi == dp.psi);
      CHECK((d.dP - dp.dP).norm() == 0.0);
    }
    // PSD in every region (round-off of a 6 x 6 eigensolve: 1e-12 relative), while plain StVK in
    // compression is indefinite -- the reason for the relaxation
    CHECK(min_eigenvalue(d.dP) >= -1e-12 * d.dP.norm());
    if (c.region != Region::taut) CHECK(min_eigenvalue(dp.dP) < -1e-3 * dp.dP.norm());
    // wrinkled: psi = min over g2' >= g2 of StVK(g1, g2'), attained at s2 = 0
    if (c.region == Region::wrinkled) {
      auto stvk = [&](double g2) {
        return mu * (c.g1 * c.g1 + g2 * g2) + 0.5 * lambda * (c.g1 + g2) * (c.g1 + g2);
      };
      const double g2star = -lambda * c.g1 / (2 * mu + lambda);
      CHECK(d.psi == doctest::Approx(stvk(g2star)).epsilon(1e-13));
      CHECK(d.psi == doctest::Approx(kappa * c.g1 * c.g1).epsilon(1e-14));
      for (double g2 = c.g2; g2 < c.g1; g2 += 0.01)
        CHECK(d.psi <= stvk(g2) * (1 + 1e-14));
    }
  }
  // C1 seams: psi and P agree to O(delta) on both sides of s2 = 0 and g1 = 0 (a jump in either would
  // show as an O(1) difference; the Hessian may jump)
  const double delta = 1e-8;
  const Mat3 R = random_rotation(rng);
  const double g1 = 0.1, seam = -lambda * g1 / (2 * mu + lambda);
  const std::pair<std::array<double, 2>, std::array<double, 2>> seams[] = {
      {{g1, seam + delta}, {g1, seam - delta}}, {{delta, -0.1}, {-delta, -0.1}}};
  for (const auto& [a, b] : seams) {
    DensityDerivatives<2> da, db;
    relaxed.derivatives(membrane_gradient(a[0], a[1], 0.3, R), false, da);
    relaxed.derivatives(membrane_gradient(b[0], b[1], 0.3, R), false, db);
    CHECK(std::abs(da.psi - db.psi) <= 10 * delta * kappa);
    CHECK((da.P - db.P).norm() <= 10 * delta * (kappa + mu + lambda));
  }
  // random states, every region: PSD, and the element (SimplexEnergy) agrees with finite differences
  SimplexEnergy<2, StVK<2>> term;
  const auto X = reference_simplex<2>();
  term.add({0, 1, 2}, X, relaxed);
  DofLayout layout{3, 0};
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  int seen[3] = {0, 0, 0};
  for (int trial = 0; trial < 60; ++trial) {
    const double s = trial % 3 == 0 ? 1.2 : (trial % 3 == 1 ? 1.0 : 0.8); // stretched, mixed, shrunk
    Eigen::VectorXd q(9);
    for (int k = 0; k < 3; ++k)
      q.segment<3>(3 * k) = s * X[static_cast<std::size_t>(k)] + Vec3(u(rng), u(rng), u(rng));
    const DeformationGradient<2> F = term.deformation_gradient(0, Configuration(q, layout));
    const detail::RelaxedMembrane m(mu, lambda, F);
    ++seen[static_cast<int>(m.region)];
    DensityDerivatives<2> d;
    relaxed.derivatives(F, true, d);
    CHECK(min_eigenvalue(d.dP) >= -1e-12 * std::max(d.dP.norm(), 1e-300));
    const double margin = std::min(std::abs(m.g1), std::abs(2 * mu * m.g2 + lambda * (m.g1 + m.g2)));
    if (margin < 1e-3) continue; // within reach of a seam: the Hessian jumps there
    const auto r = test::fd_check(term, 0, q, layout);
    if (m.region == Region::slack) {
      CHECK(r.value == 0.0);
      continue;
    }
    CHECK(r.gradient_error < 1e-6);
    CHECK(r.hessian_error < 1e-6);
  }
  CHECK(seen[0] > 0); // the sample reaches every region
  CHECK(seen[1] > 0);
  CHECK(seen[2] > 0);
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

TEST_CASE("hinge and rod energies are invariant under rigid motions") {
  std::mt19937 rng(21);
  HingeBending hb;
  const std::array<Vec3, 4> X{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.4, 0.9, 0.1), Vec3(0.6, -0.8, 0.2)};
  hb.add({0, 1, 2, 3}, X, 1.7);
  Eigen::VectorXd q(12), qr(12);
  for (int k = 0; k < 4; ++k)
    q.segment<3>(3 * k) = X[static_cast<std::size_t>(k)] + Vec3(0.1 * k, -0.05, 0.2 * (k % 2));
  const Mat3 R = random_rotation(rng);
  for (int k = 0; k < 4; ++k)
    qr.segment<3>(3 * k) = R * q.segment<3>(3 * k) + Vec3(3, 1, -2);
  LocalEnergy<12> a, b;
  const EvalRequest req{EvalOrder::value, HessianProjection::none};
  hb.evaluate(0, Configuration(q, DofLayout{4, 0}), req, a);
  hb.evaluate(0, Configuration(qr, DofLayout{4, 0}), req, b);
  CHECK(std::abs(a.value - b.value) <= 1e-12 * a.value);
  // rod joint: rotating positions AND the stored frames (the state) leaves the energy unchanged
  const std::array<Vec3, 3> Y{Vec3(0, 0, 0), Vec3(1, 0.1, 0), Vec3(1.8, 0.5, 0.3)};
  RodFrames frames;
  frames.add_edge(0, 1, Y[0], Y[1], Vec3(0, 0, 1));
  frames.add_edge(1, 2, Y[1], Y[2], Vec3(0.2, 0.1, 1));
  DofLayout layout{3, 2};
  DiscreteElasticRod der(layout);
  der.add({0, 1, 2}, {0, 1}, frames, Y, {0.0, 0.3}, Eigen::Matrix2d::Identity(), 0.8);
  Eigen::VectorXd p(11), pr(11);
  for (int k = 0; k < 3; ++k)
    p.segment<3>(3 * k) = Y[static_cast<std::size_t>(k)] + Vec3(0.05 * k, 0.1, -0.07 * k);
  p[9] = 0.4;
  p[10] = -0.2;
  pr = p;
  for (int k = 0; k < 3; ++k)
    pr.segment<3>(3 * k) = R * p.segment<3>(3 * k) + Vec3(-1, 2, 0.5);
  LocalEnergy<11> c1, c2;
  der.evaluate(0, Configuration(p, layout, &frames), req, c1);
  RodFrames rotated = frames;
  rotated.rotate(R);
  der.evaluate(0, Configuration(pr, layout, &rotated), req, c2);
  CHECK(std::abs(c1.value - c2.value) <= 1e-12 * c1.value);
}

TEST_CASE("dual numbers: exact second derivatives of elementary functions") {
  using D = Dual<2>;
  const D x = D::variable(0.7, 0), y = D::variable(-1.3, 1);
  const D f = sin(x) * exp(y) + atan2(y, x) / sqrt(x * x + y * y) - log(x) * pow(x, 3.0);
  // reference: hand derivatives evaluated in double
  const double X = 0.7, Y = -1.3, r2 = X * X + Y * Y, r = std::sqrt(r2), at = std::atan2(Y, X);
  const double fx = std::cos(X) * std::exp(Y) + (-Y / r2) / r - at * X / (r2 * r) - (1.0 / X) * X * X * X -
                    std::log(X) * 3 * X * X;
  CHECK(f.d(0) == doctest::Approx(fx).epsilon(1e-13));
  // second derivative d2f/dx2 via a central difference of the exact first derivative (h = 1e-5:
  // error ~1e-10 relative)
  auto dfx = [](double a, double b) {
    const D xa = D::variable(a, 0), yb = D::variable(b, 1);
    return (sin(xa) * exp(yb) + atan2(yb, xa) / sqrt(xa * xa + yb * yb) - log(xa) * pow(xa, 3.0)).d(0);
  };
  const double h = 1e-5;
  CHECK(f.dd(0, 0) == doctest::Approx((dfx(X + h, Y) - dfx(X - h, Y)) / (2 * h)).epsilon(1e-8));
  CHECK(f.dd(0, 1) == doctest::Approx((dfx(X, Y + h) - dfx(X, Y - h)) / (2 * h)).epsilon(1e-8));
}
