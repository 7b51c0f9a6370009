// Thesis Fig. 5.10 as a test: a rod edge embedded in one shell triangle (a rod-shell curve
// connection), the rod's material angle prescribed to rotate at constant angular velocity while the
// shell is held, then the shell released.
//   - the incremental angles (Incremental I and II) track the accumulated rotation exactly: with the
//     edge fixed, delta = delta_0 - theta(t) identically, so the only error is round-off (1e-9 rad
//     bound: ~100 steps of 1e-15 errors, far below);
//   - the direct angle wraps to (-pi, pi]: it jumps by ~2 pi and reads the accumulated 3 pi as pi;
//   - on release at 3 pi + 0.5 the incremental connection accelerates the shell to follow the rod
//     (untwisting), while the direct one -- reading the deformation as pi - 0.5 of the other sign --
//     accelerates it backwards.
#include "support.hpp"

#include <anydim/connect.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>

using namespace anydim;

namespace {

struct Fig510 {
  std::vector<double> tracked, direct, theta;
  double release_velocity = 0.0; // velocity of the shell's free vertex along the rod's rotation direction
};

SimplicialComplex rod_in_triangle(const Vec3& c) {
  SimplicialComplex m;
  const int a = m.add_vertex(Vec3::Zero()), b = m.add_vertex(Vec3::UnitX()), w = m.add_vertex(c);
  Material shell;
  shell.young = 1e5;
  shell.thickness = 1e-2;
  shell.density = 100;
  Material rod;
  rod.rod_radii = {0.01, 0.01};
  const int ms = m.add_material(shell), mr = m.add_material(rod);
  m.tag<2>(m.add<2>({a, b, w}), ms);
  m.tag<1>(Edge{a, b}, mr);
  return m;
}

template <class Policy>
Fig510 run(double total, int steps) {
  // place the free shell vertex so that the triangle normal is the rod's rest m1 (delta_0 = 0, the
  // thesis's rest angle): probe the model's rest reference director first
  const SimplicialComplex probe = rod_in_triangle(Vec3(0.5, 0.0, -0.8));
  const auto probe_model = build_model<MixedParts>(scene_from_mesh(probe));
  const Vec3 t = Vec3::UnitX(), r = probe_model.frames().reference(0);
  const Vec3 c = 0.5 * t + 0.8 * r.cross(t); // normal e x (c - a) = 0.8 r
  const SimplicialComplex mesh = rod_in_triangle(c);
  ConnectionList list = classify_connections(mesh);
  REQUIRE(list.count(ConnectionType::curve, "rod-shell") == 1);
  list.connections[0].settings.curve_stiffness = 1.0;
  // the model with only the one connection term this scene needs (the builder makes all 15 types)
  using Term = CurveConnection<RodEdgeSide, ShellBoundaryEdgeSide, Policy>;
  MeshScene ms = mesh_scene(mesh, list.components);
  auto base = build_model<MixedParts>(ms.scene);
  const Eigen::VectorXd q0 = base.initial_dofs();
  auto terms = build_connections<Policy>(mesh, list, ms, base.configuration(q0));
  REQUIRE(std::get<Term>(terms).size() == 1);
  auto model = extend(std::move(base), std::move(std::get<Term>(terms)));
  auto& term = model.template term<Term>();
  IntegratorOptions o;
  o.dt = 0.01;
  o.gravity = Vec3::Zero();
  ImplicitEuler sim(model, o);
  for (int v = 0; v < 3; ++v)
    sim.pin_vertex(v); // the shell (and the rod's edge) held
  const double omega = total / (steps * o.dt);
  sim.script_angle(0, [omega](double time) { return omega * time; });
  Fig510 out;
  auto record = [&] {
    const Configuration cfg = model.configuration(sim.dofs());
    out.tracked.push_back(term.angle(0, cfg));
    out.direct.push_back(term.direct_angle(0, cfg));
    out.theta.push_back(sim.dofs()[model.layout().angle(0)]);
  };
  record();
  REQUIRE(std::abs(out.tracked[0]) < 1e-12);
  for (int k = 0; k < steps; ++k) {
    sim.step();
    record();
  }
  sim.release_vertex(2); // release the shell; the rod keeps rotating
  sim.step();
  // the rod rotates right-handed about t = x (theta increasing); following it moves the free vertex
  // along t x (c - a)_perp
  const Vec3 dir = t.cross(c - c.dot(t) * t).normalized();
  out.release_velocity = sim.velocity().template segment<3>(6).dot(dir);
  return out;
}

} // namespace

TEST_CASE("Fig. 5.10: incremental angles track 3 pi, the direct angle forgets it, and the shell untwists") {
  const double total = 3 * std::numbers::pi + 0.5;
  const int steps = 100; // 0.098 rad per step: far below the pi-per-step limit of both schemes
  const Fig510 inc1 = run<IncrementalI>(total, steps);
  const Fig510 inc2 = run<IncrementalII>(total, steps);
  const Fig510 dir = run<DirectAngle>(total, steps);
  double max_track_error = 0.0, max_jump_direct = 0.0, max_jump_tracked = 0.0, max_12 = 0.0;
  int at_3pi = -1;
  for (std::size_t k = 0; k < inc1.tracked.size(); ++k) {
    // delta = delta_0 - theta: the rod's m1 turns by theta about t, the shell normal stays
    max_track_error = std::max(max_track_error, std::abs(inc1.tracked[k] + inc1.theta[k]));
    max_12 = std::max(max_12, std::abs(inc1.tracked[k] - inc2.tracked[k]));
    if (k > 0) {
      max_jump_direct = std::max(max_jump_direct, std::abs(dir.direct[k] - dir.direct[k - 1]));
      max_jump_tracked = std::max(max_jump_tracked, std::abs(inc1.tracked[k] - inc1.tracked[k - 1]));
    }
    if (at_3pi < 0 && inc1.theta[k] >= 3 * std::numbers::pi) at_3pi = static_cast<int>(k);
  }
  MESSAGE("tracking error " << max_track_error << " rad; Incremental I vs II " << max_12
                            << " rad; largest direct jump " << max_jump_direct << " rad");
  CHECK(max_track_error < 1e-9);
  CHECK(max_12 < 1e-9);
  CHECK(std::abs(inc1.tracked.back() + total) < 1e-9); // the full accumulated 3 pi + 0.5
  CHECK(max_jump_tracked < 0.1);                       // smooth: the per-step increment omega dt
  CHECK(max_jump_direct > 6.0);                        // the direct angle jumps by ~2 pi when it wraps
  // at the step where the rod has turned 3 pi the direct angle reads (minus) pi + the overshoot
  REQUIRE(at_3pi > 0);
  const double over = dir.theta[static_cast<std::size_t>(at_3pi)] - 3 * std::numbers::pi;
  CHECK(std::abs(std::abs(dir.direct[static_cast<std::size_t>(at_3pi)]) - (std::numbers::pi - over)) < 1e-9);
  for (double a : dir.direct)
    CHECK(std::abs(a) <= std::numbers::pi + 1e-12);
  // on release: the incremental connections accelerate the shell along the rod's rotation, the
  // direct one against it
  MESSAGE("release velocity: incremental I " << inc1.release_velocity << ", II " << inc2.release_velocity
                                             << ", direct " << dir.release_velocity);
  CHECK(inc1.release_velocity > 0.0);
  CHECK(inc2.release_velocity > 0.0);
  CHECK(dir.release_velocity < 0.0);
  CHECK(std::abs(inc1.release_velocity - inc2.release_velocity) < 1e-9 * std::abs(inc1.release_velocity));
}
