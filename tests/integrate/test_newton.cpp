// Newton's method: quadratic convergence, failed steps keep the last good state, adaptive halving,
// scripted rod-edge rotation, projections are PSD.
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <numbers>
#include <random>

using namespace anydim;

namespace {
using RodModel = model_type<RodParts>;
ElasticScene rod_scene(int edges, double length, double young = 1e7) {
  ElasticScene s;
  ElasticScene::Rod r;
  for (int k = 0; k <= edges; ++k) {
    s.positions.emplace_back(length * k / edges, 0.0, 0.0);
    r.vertices.push_back(k);
  }
  s.rods.push_back(r);
  RodMaterial m;
  m.young = young;
  m.cross_section = {0.01, 0.01};
  s.rod_materials = {m};
  return s;
}
} // namespace

TEST_CASE("Newton converges quadratically near the solution (large-deflection cantilever)") {
  RodModel model = build_model<RodParts>(rod_scene(30, 1.0, 1e6));
  IntegratorOptions opt;
  opt.gravity = Vec3(0, 0, -9.81 * 20.0); // tip deflection ~0.5 L: strongly nonlinear
  opt.newton_tolerance = 1e-14;
  ImplicitEuler<RodModel> sim(model, opt);
  sim.pin_vertex(0);
  sim.pin_vertex(1);
  sim.pin_angle(0);
  const NewtonReport rep = sim.solve_static();
  std::vector<double> r = rep.residuals;
  REQUIRE(r.size() >= 4);
  for (double& x : r)
    x /= rep.residuals[0];
  // Quadratic: r_{k+1} <= C r_k^2 with C = O(1) once r_k < 1e-2, for every step that ends above
  // the round-off floor (1e3 times the last residual). Measured: 4.2e-3 -> 9.2e-5 -> 4.6e-10
  // (C = 5.1, 0.054); a linearly convergent method with rate 1/2 would need C ~ 1e4 here.
  const double floor = r.back();
  int checked = 0;
  for (std::size_t k = 0; k + 1 < r.size(); ++k)
    if (r[k] < 1e-2 && r[k + 1] > 1e3 * floor) {
      MESSAGE("residual " << r[k] << " -> " << r[k + 1] << ", C = " << r[k + 1] / (r[k] * r[k]));
      CHECK(r[k + 1] <= 10.0 * r[k] * r[k]);
      ++checked;
    }
  CHECK(checked >= 2);
  CHECK(-sim.position(30).z() > 0.2); // it did bend a lot
}

TEST_CASE("a failed step keeps the last good state and throws step_error") {
  RodModel model = build_model<RodParts>(rod_scene(20, 1.0));
  IntegratorOptions opt;
  opt.dt = 0.1;
  opt.max_newton_iterations = 1; // cannot converge a large swinging step in one iteration
  ImplicitEuler<RodModel> sim(model, opt);
  sim.pin_vertex(0);
  sim.pin_vertex(1);
  sim.pin_angle(0);
  const Eigen::VectorXd q0 = sim.dofs(), v0 = sim.velocity();
  CHECK_THROWS_AS(sim.step(), step_error);
  CHECK(sim.time() == 0.0);
  CHECK((sim.dofs() - q0).norm() == 0.0);
  CHECK((sim.velocity() - v0).norm() == 0.0);
  // the same step succeeds with enough iterations, or with adaptive halving of the step
  sim.options().max_newton_iterations = 2;
  CHECK_THROWS_AS(sim.step(), step_error);
  sim.options().adaptive_step_halving = true;
  const StepReport rep = sim.step();
  CHECK(rep.substeps > 1);
  CHECK(sim.time() == doctest::Approx(0.1).epsilon(1e-12));
}

TEST_CASE("an inverted element of a density that cannot handle inversion fails the step") {
  // One classic Neo-Hookean tet; vertex 3 is scripted through the opposite face in one step.
  using M = model_type<ModelParts<none, none, NeoHookean<3>>>;
  ElasticScene s;
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  s.tets = {{0, 1, 2, 3}};
  M model = build_model<ModelParts<none, none, NeoHookean<3>>>(s);
  IntegratorOptions opt;
  opt.dt = 0.01;
  ImplicitEuler<M> sim(model, opt);
  for (int v = 0; v < 3; ++v)
    sim.pin_vertex(v);
  sim.script_vertex(3, [](double t) { return Vec3(0.2, 0.2, 1.0 - 150.0 * t); });
  const Eigen::VectorXd q0 = sim.dofs();
  CHECK_THROWS_AS(sim.step(), step_error);
  CHECK((sim.dofs() - q0).norm() == 0.0);
  // the stable Neo-Hookean density handles the same motion
  using S = model_type<ModelParts<none, none, StableNeoHookean<3>>>;
  S stable = build_model<ModelParts<none, none, StableNeoHookean<3>>>(s);
  ImplicitEuler<S> sim2(stable, opt);
  for (int v = 0; v < 3; ++v)
    sim2.pin_vertex(v);
  sim2.script_vertex(3, [](double t) { return Vec3(0.2, 0.2, 1.0 - 150.0 * t); });
  CHECK_NOTHROW(sim2.step());
  CHECK(sim2.position(3).z() < 0.0);
}

TEST_CASE("a scripted rod-edge rotation twists the rod uniformly through more than a full turn") {
  // theta of the last edge rotates at omega (1.5 turns); the first edge's angle is pinned. The
  // torsional wave speed sqrt(G/rho) ~ 60 m/s makes the response quasi-static: every joint carries
  // 3 pi / 19 and the energy is 1/2 GJ phi^2 / L_mid (lag ~ 1e-4 relative).
  RodModel model = build_model<RodParts>(rod_scene(20, 1.0));
  IntegratorOptions opt;
  opt.dt = 0.01;
  opt.gravity = Vec3::Zero();
  ImplicitEuler<RodModel> sim(model, opt);
  for (int v = 0; v <= 20; ++v)
    sim.pin_vertex(v);
  sim.pin_angle(0);
  const double omega = 2.0 * std::numbers::pi; // one turn per second
  sim.script_angle(19, [omega](double t) { return omega * t; });
  for (int k = 0; k < 150; ++k)
    sim.step(); // 1.5 turns
  const auto& der = model.term<DiscreteElasticRod>();
  const Configuration c = model.configuration(sim.dofs());
  const double phi = omega * 1.5;
  double worst = 0.0;
  for (std::size_t j = 0; j < der.size(); ++j)
    worst = std::max(worst, std::abs(der.parts(j, c).twist - phi / 19.0));
  CHECK(worst < 1e-3 * phi / 19.0);
  const double GJ = RodStiffness::from_material(1e7, 0.3, {0.01, 0.01}).twist;
  CHECK(sim.elastic_energy() == doctest::Approx(0.5 * GJ * phi * phi / (19.0 / 20.0)).epsilon(2e-3));
}

TEST_CASE("projected Hessians are positive semi-definite and exact when not compressed") {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  SimplexEnergy<3, StVK<3>> solid;
  solid.add({0, 1, 2, 3}, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}, StVK<3>{1.0, 0.5});
  HingeBending hinge;
  hinge.add({0, 1, 2, 3}, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.4, 0.9, 0.1), Vec3(0.6, -0.8, 0.2)}, 1.0);
  DofLayout L{4, 0};
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(12);
    q << 0, 0, 0, 1, 0, 0, 0.4, 0.9, 0.1, 0.6, -0.8, 0.2;
    for (int i = 0; i < 12; ++i)
      q[i] += u(rng);
    const Configuration c(q, L);
    for (auto p : {HessianProjection::clamp, HessianProjection::absolute}) {
      LocalEnergy<12> a, b;
      solid.evaluate(0, c, EvalRequest{EvalOrder::hessian, p}, a);
      hinge.evaluate(0, c, EvalRequest{EvalOrder::hessian, p}, b);
      for (const auto* H : {&a.hessian, &b.hessian}) {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(*H);
        CHECK(es.eigenvalues().minCoeff() >= -1e-10 * std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff()));
      }
    }
  }
  // a stretched (not compressed) tet: the StVK projection leaves the exact Hessian unchanged
  Eigen::VectorXd q(12);
  q << 0, 0, 0, 1.2, 0, 0, 0, 1.1, 0, 0, 0, 1.3;
  const Configuration c(q, L);
  LocalEnergy<12> exact, proj;
  solid.evaluate(0, c, EvalRequest{EvalOrder::hessian, HessianProjection::none}, exact);
  solid.evaluate(0, c, EvalRequest{EvalOrder::hessian, HessianProjection::clamp}, proj);
  CHECK((exact.hessian - proj.hessian).norm() <= 1e-14 * exact.hessian.norm());
}
