// Solids: patch test, a block on the ground reaching a static state.
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include <doctest/doctest.h>

#include <random>

using namespace anydim;

TEST_CASE("solid patch test: a uniform deformation is reproduced exactly (StVK and stable Neo-Hookean)") {
  auto run = [](auto parts) {
    using Parts = decltype(parts);
    using M = model_type<Parts>;
    GenerateOptions go;
    SimplicialComplex c = make_box_solid(Vec3::Zero(), Vec3(1.0, 0.8, 0.6), {4, 3, 3}, BoxSplit::six, go);
    ElasticScene scene = scene_from_mesh(c);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-0.03, 0.03);
    std::vector<char> boundary(scene.positions.size(), 0);
    for (std::size_t v = 0; v < scene.positions.size(); ++v) {
      Vec3& p = scene.positions[v];
      const Vec3 hi(1.0, 0.8, 0.6);
      bool b = false;
      for (int a = 0; a < 3; ++a)
        b = b || p[a] < 1e-9 || p[a] > hi[a] - 1e-9;
      boundary[v] = b;
      if (!b) p += Vec3(u(rng), u(rng), u(rng));
    }
    scene.solid_materials = {SolidMaterial{1e5, 0.3, 1000.0}};
    M model = build_model<Parts>(scene);
    IntegratorOptions opt;
    opt.gravity = Vec3::Zero();
    opt.newton_tolerance = 1e-12;
    ImplicitEuler<M> sim(model, opt);
    Mat3 F0;
    F0 << 1.1, 0.05, 0.0, 0.0, 0.95, 0.1, -0.05, 0.0, 1.05;
    const Vec3 b(0.1, 0.2, -0.3);
    for (int v = 0; v < static_cast<int>(scene.positions.size()); ++v)
      if (boundary[static_cast<std::size_t>(v)]) {
        const Vec3 X = scene.positions[static_cast<std::size_t>(v)];
        sim.script_vertex(v, [F0, b, X](double) -> Vec3 { return F0 * X + b; });
      }
    sim.solve_static();
    double err = 0.0;
    for (int v = 0; v < static_cast<int>(scene.positions.size()); ++v)
      err = std::max(err, (sim.position(v) - (F0 * scene.positions[static_cast<std::size_t>(v)] + b)).norm());
    CHECK(err < 1e-10); // exact up to the Newton tolerance (1e-12 times the size)
    using Density = typename Parts::solid_density;
    const Density d = Density::solid(1e5, 0.3);
    CHECK(sim.elastic_energy() == doctest::Approx(0.48 * d.energy(F0)).epsilon(1e-10));
  };
  run(SolidParts{});
  run(ModelParts<none, none, StableNeoHookean<3>>{});
}

TEST_CASE("a block under gravity on the ground converges to a static state") {
  // 5 x 5 x 4 cubes x 6 = 600 tets (Table 6.1's sandwich solid). Penalty ground with k = 1e4 / s^2
  // per unit mass: static penetration g / k ~ 1 mm. Mass damping alpha = 2 / s so the bounce decays
  // within the simulated 3 s.
  GenerateOptions go;
  SimplicialComplex c =
      make_box_solid(Vec3(-0.1, -0.1, 0.02), Vec3(0.1, 0.1, 0.18), {5, 5, 4}, BoxSplit::six, go);
  ElasticScene scene = scene_from_mesh(c);
  scene.solid_materials = {SolidMaterial{5e4, 0.3, 500.0}};
  using M = model_type<SolidParts>;
  M model = build_model<SolidParts>(scene);
  CHECK(model.term<0>().size() == 600);
  IntegratorOptions opt;
  opt.dt = 0.01;
  opt.mass_damping = 2.0;
  opt.ground = GroundPlane{};
  ImplicitEuler<M> sim(model, opt);
  for (int k = 0; k < 300; ++k)
    sim.step();
  const double vmax = sim.velocity().cwiseAbs().maxCoeff();
  MESSAGE("max |v| after 3 s: " << vmax);
  CHECK(vmax < 1e-3); // from ~0.6 m/s at impact
  // static balance: the ground's penalty force carries the weight (to the residual acceleration)
  double weight = 0.0, support = 0.0;
  for (int v = 0; v < model.layout().vertices; ++v) {
    const double m = model.mass()[3 * v];
    weight += m * 9.81;
    const double d = sim.position(v).z();
    if (d < 0) support += -opt.ground->stiffness * m * d;
  }
  CHECK(support == doctest::Approx(weight).epsilon(1e-3));
  // it rests on its bottom face: only vertices of the initial bottom layer touch the ground
  int touching = 0, wrong = 0;
  for (int v = 0; v < model.layout().vertices; ++v)
    if (sim.position(v).z() < 0.0) {
      ++touching;
      wrong += scene.positions[static_cast<std::size_t>(v)].z() > 0.02 + 1e-9;
    }
  CHECK(touching == 36);
  CHECK(wrong == 0);
}
