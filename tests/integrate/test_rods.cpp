// Discrete elastic rods against closed-form mechanics: Euler-Bernoulli cantilever, uniform torsion,
// Michell's instability of a twisted ring, a helix at rest.
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <numbers>

using namespace anydim;

namespace {
using RodModel = model_type<RodParts>;

/// Straight rod along x: vertex k at x = x0 + k h.
ElasticScene straight_rod(int edges, double x0, double h, const RodMaterial& m) {
  ElasticScene s;
  ElasticScene::Rod r;
  for (int k = 0; k <= edges; ++k) {
    s.positions.emplace_back(x0 + k * h, 0.0, 0.0);
    r.vertices.push_back(k);
  }
  s.rods.push_back(r);
  s.rod_materials = {m};
  return s;
}
RodMaterial steel_like() {
  RodMaterial m;
  m.young = 1e7;
  m.poisson = 0.3;
  m.density = 1000.0;
  m.cross_section = {0.01, 0.01};
  return m;
}
} // namespace

TEST_CASE("cantilever rod: small-deflection tip displacement matches Euler-Bernoulli P L^3 / 3EI") {
  // Clamp: vertices 0, 1 and the angle of edge 0 fixed. The discrete bending of DER lives at joints
  // with Voronoi length h, so the clamp acts at the midpoint of edge 0; L is measured from there to
  // the tip (vertex 0 at -h/2). Then the discrete small-deflection tip is
  // P h^3 n(n+1)(2n+1) / (6 EI) = P L^3/(3EI) (1 - O(1/(4 n^2))) with n free joints.
  for (int n : {50, 100}) {
    const double L = 1.0, h = L / (n + 0.5);
    const RodMaterial mat = steel_like();
    RodModel model = build_model<RodParts>(straight_rod(n + 1, -0.5 * h, h, mat));
    IntegratorOptions opt;
    opt.gravity = Vec3::Zero();
    opt.newton_tolerance = 1e-9;
    ImplicitEuler<RodModel> sim(model, opt);
    sim.pin_vertex(0);
    sim.pin_vertex(1);
    sim.pin_angle(0);
    const double EI = mat.resolved().bend1;
    const double P = 3.0 * EI * 1e-3 / (L * L * L); // tip deflection 1e-3 L: nonlinearity ~1e-6
    Eigen::VectorXd f = Eigen::VectorXd::Zero(model.layout().size());
    f[3 * (n + 1) + 2] = -P;
    sim.set_external_force(f);
    sim.solve_static();
    const double tip = -sim.position(n + 1).z();
    const double beam = P * L * L * L / (3.0 * EI);
    MESSAGE("n = " << n << ": tip " << tip << " vs Euler-Bernoulli " << beam << ", rel. error "
                   << tip / beam - 1);
    CHECK(std::abs(tip / beam - 1.0) < 0.01);
    // the exact discrete value (Voronoi-length quadrature of the beam), up to the geometric
    // nonlinearity ~ (tip/L)^2 = 1e-6
    const double discrete = P * h * h * h * n * (n + 1.0) * (2.0 * n + 1.0) / (6.0 * EI);
    CHECK(std::abs(tip / discrete - 1.0) < 1e-5);
  }
}

TEST_CASE("end-rotated rod stores the torsion energy 1/2 GJ phi^2 / L") {
  // theta of the first edge fixed at 0, of the last edge scripted to phi; the twist is measured
  // between edge midpoints, so L is the distance between the centres of the two end edges.
  const int n = 40;
  const double h = 0.025;
  const RodMaterial mat = steel_like();
  for (bool pin_all : {true, false}) {
    RodModel model = build_model<RodParts>(straight_rod(n, 0.0, h, mat));
    IntegratorOptions opt;
    opt.gravity = Vec3::Zero();
    opt.newton_tolerance = 1e-10;
    ImplicitEuler<RodModel> sim(model, opt);
    const int last = n - 1;
    for (int v : {0, 1, n - 1, n})
      sim.pin_vertex(v);
    if (pin_all)
      for (int v = 2; v < n - 1; ++v)
        sim.pin_vertex(v);
    const double phi = 1.5;
    sim.pin_angle(0);
    sim.script_angle(last, [phi](double) { return phi; });
    sim.solve_static();
    const double GJ = mat.resolved().twist, Lmid = (n - 1) * h;
    const double expected = 0.5 * GJ * phi * phi / Lmid;
    const double E = sim.elastic_energy();
    MESSAGE("pin_all = " << pin_all << ": E = " << E << ", 1/2 GJ phi^2 / L = " << expected);
    // uniform twist is the exact discrete minimiser: agreement to the Newton tolerance
    CHECK(std::abs(E / expected - 1.0) < 1e-8);
    // the centreline stays straight (twist of a straight rod exerts no force)
    double off_axis = 0.0;
    for (int v = 0; v <= n; ++v)
      off_axis = std::max(off_axis, sim.position(v).tail<2>().norm());
    CHECK(off_axis < 1e-9);
  }
}

TEST_CASE("a helix with natural curvature and twist stays at rest") {
  ElasticScene s;
  ElasticScene::Rod r;
  const int n = 60;
  for (int k = 0; k <= n; ++k) {
    const double t = 4.0 * std::numbers::pi * k / n;
    s.positions.emplace_back(0.1 * std::cos(t), 0.1 * std::sin(t), 0.03 * t);
    r.vertices.push_back(k);
  }
  // an anisotropic cross-section with a material normal that is not the Bishop frame
  for (int k = 0; k < n; ++k)
    r.material_normals.push_back(Vec3(0.3, -0.2, 1.0));
  s.rods.push_back(r);
  RodMaterial m = steel_like();
  m.cross_section = {0.01, 0.004};
  s.rod_materials = {m};
  RodModel model = build_model<RodParts>(s);
  const Eigen::VectorXd g = model.gradient(model.initial_dofs());
  CHECK(g.norm() < 1e-10 * model.layout().size()); // rest state: exactly stationary up to round-off
  IntegratorOptions opt;
  opt.gravity = Vec3::Zero();
  ImplicitEuler<RodModel> sim(model, opt);
  for (int k = 0; k < 10; ++k)
    sim.step();
  CHECK((sim.dofs() - model.initial_dofs()).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(sim.elastic_energy() < 1e-20);
}

TEST_CASE("Michell's instability: a twisted ring buckles at total twist 2 pi sqrt(3) alpha / beta") {
  // Linear stability of the circular ring made of a straight rod (natural curvature 0): the smallest
  // non-rigid eigenvalue of the unprojected Hessian crosses zero at the critical twist. Twist is
  // imposed through the natural twist m_bar = -Phi / N of every joint, equivalent to a closed ring
  // of link Phi / 2 pi (isotropic rod). Stretching is 1e4 times stiffer than bending (Michell's
  // ring is inextensible; 1e6 changes the result by 5e-5). With alpha = R = 1 the physical
  // eigenvalues near the threshold are O(1e-2) per 0.5 rad of twist while the 6 rigid modes sit at
  // round-off (~1e-11), so "unstable" is an eigenvalue below -1e-7.
  const double R = 1.0;
  auto critical_twist = [&](int N, double ratio) {
    ElasticScene s;
    ElasticScene::Rod r;
    for (int k = 0; k < N; ++k) {
      const double t = 2.0 * std::numbers::pi * k / N;
      s.positions.emplace_back(R * std::cos(t), R * std::sin(t), 0.0);
      r.vertices.push_back(k);
    }
    r.closed = true;
    s.rods.push_back(r);
    RodMaterial m = steel_like();
    const double alpha = 1.0, beta = alpha / ratio;
    m.stiffness = RodStiffness{1e4 * alpha / (R * R), alpha, alpha, beta};
    s.rod_materials = {m};
    RodModel model = build_model<RodParts>(s);
    auto& der = model.term<DiscreteElasticRod>();
    const Eigen::VectorXd q = model.initial_dofs();
    auto unstable = [&](double Phi) {
      for (std::size_t j = 0; j < der.size(); ++j) {
        der.joint(j).rest_twist = -Phi / N;
        der.joint(j).rest_curvature.setZero();
      }
      const Eigen::MatrixXd H = Eigen::MatrixXd(model.hessian(q));
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H, Eigen::EigenvaluesOnly);
      return es.eigenvalues()[0] < -1e-7;
    };
    const double expected = 2.0 * std::numbers::pi * std::sqrt(3.0) * ratio;
    double lo = 0.5 * expected, hi = 1.5 * expected;
    REQUIRE(!unstable(lo));
    REQUIRE(unstable(hi));
    for (int it = 0; it < 30; ++it)
      (unstable(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
    return lo / expected - 1.0;
  };
  for (double ratio : {1.0, 1.3}) {
    const double err = critical_twist(64, ratio);
    MESSAGE("N = 64, alpha/beta = " << ratio << ": relative error of the critical twist " << err);
    CHECK(std::abs(err) < 0.02);
  }
  // second-order convergence in the number of segments (measured: 3.1e-2 at 32, 7.7e-3 at 64)
  const double e32 = critical_twist(32, 1.0), e64 = critical_twist(64, 1.0);
  MESSAGE("error ratio 32 -> 64 segments: " << e32 / e64);
  CHECK(e32 / e64 == doctest::Approx(4.0).epsilon(0.15));
}
