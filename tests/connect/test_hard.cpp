// Hard connections (eq. 5.1, 5.6) as Lagrange multipliers: exact constraint Jacobians (FD check),
// the KKT Newton solve holds the joint exactly, and the soft connection converges to it as its
// stiffness grows (the penalty limit, O(1/k)).
#include "support.hpp"

#include <anydim/connect.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

using namespace anydim;
using namespace anydim::test;

namespace {
/// Central-difference Jacobian of constraint i (h = 1e-6; tolerance reasoning as support.hpp).
template <class T>
double jacobian_fd_error(const T& term, const Eigen::VectorXd& q, DofLayout L, const RodFrames* f) {
  constexpr int R = T::rows, N = T::stencil_dofs;
  Eigen::Matrix<double, R, 1> C;
  Eigen::Matrix<double, R, N> J;
  REQUIRE(term.evaluate(0, Configuration(q, L, f), C, J));
  const auto dofs = term.dofs(0);
  Eigen::MatrixXd Jg = Eigen::MatrixXd::Zero(R, L.size()), Jfd = Jg;
  for (int a = 0; a < N; ++a)
    Jg.col(dofs[static_cast<std::size_t>(a)]) += J.col(a);
  for (int d : dofs) {
    Eigen::VectorXd qp = q, qm = q;
    qp[d] += 1e-6;
    qm[d] -= 1e-6;
    Eigen::Matrix<double, R, 1> Cp, Cm;
    Eigen::Matrix<double, R, N> Jp;
    REQUIRE(term.evaluate(0, Configuration(qp, L, f), Cp, Jp));
    REQUIRE(term.evaluate(0, Configuration(qm, L, f), Cm, Jp));
    Jfd.col(d) = (Cp - Cm) / 2e-6;
  }
  return (Jg - Jfd).norm() / Jg.norm();
}
} // namespace

TEST_CASE("hard constraints: exact Jacobians, zero at rest, the Lagrangian's gradient is lambda^T J") {
  Builder b;
  const int s = b.add(Vec3(0.1, -0.2, 0.3));
  const auto pa = Factory<ShellBoundarySide>::make(b, s, Vec3(0.1, 0.05, -1.0));
  const auto pb = Factory<RodVertexSide>::make(b, s, Vec3(0.3, 0.1, 1.0));
  const int e0 = b.add(Vec3(1, 1, 1)), e1 = b.add(Vec3(2, 1.2, 0.9));
  const auto ca = Factory<ShellBoundaryEdgeSide>::make(b, {e0, e1}, Vec3(0, 1, 0));
  const auto cb = Factory<RodEdgeSide>::make(b, {e0, e1}, Vec3(0, -1, 0));
  const DofLayout L = b.layout();
  const Eigen::VectorXd q0 = b.dofs();
  HardPointConstraint<ShellBoundarySide, RodVertexSide> point(L);
  HardCurveConstraint<RodEdgeSide, ShellBoundaryEdgeSide> curve(L);
  point.add(pa.first, pb.first, Configuration(q0, L, &b.frames));
  curve.add(cb.first, ca.first, Configuration(q0, L, &b.frames));
  Eigen::Matrix<double, 3, 1> C;
  Eigen::Matrix<double, 3, decltype(point)::stencil_dofs> J;
  REQUIRE(point.evaluate(0, Configuration(q0, L, &b.frames), C, J));
  CHECK(C.norm() < 1e-14); // the rest relative orientation, up to round-off
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd q = q0;
    for (int k = 0; k < L.size(); ++k)
      q[k] += 0.1 * (trial + 1) * U(rng);
    CHECK(jacobian_fd_error(point, q, L, &b.frames) < 1e-6);
    CHECK(jacobian_fd_error(curve, q, L, &b.frames) < 1e-6);
    // d(lambda . C) = lambda^T J: the Lagrangian term used in the KKT Hessian is consistent
    const Eigen::Vector3d lambda(0.3, -1.2, 0.7);
    LocalEnergy<decltype(point)::stencil_dofs> le;
    REQUIRE(point.lagrangian(0, Configuration(q, L, &b.frames), lambda, le));
    REQUIRE(point.evaluate(0, Configuration(q, L, &b.frames), C, J));
    CHECK((le.gradient - J.transpose() * lambda).norm() < 1e-12 * (1 + le.gradient.norm()));
    CHECK(std::abs(le.value - lambda.dot(C)) < 1e-14);
  }
}

namespace {
/// A held 1 x 1 plate (2 x 2 faces, centred at the origin) with a 3-edge rod of material `rod`
/// standing on its centre vertex (vertex 4), length 0.3.
SimplicialComplex rod_on_plate(const Material& rod) {
  Material sm;
  sm.young = 1e6;
  sm.thickness = 1e-2;
  SimplicialComplex mesh = make_rectangle_shell(1, 1, 2, 2, {sm, true});
  transform_vertices(mesh, [](const Vec3& x) { return Vec3(x.x() - 0.5, x.y() - 0.5, 0.0); });
  merge_into(mesh,
             make_polyline_rod({Vec3::Zero(), Vec3(0, 0, 0.1), Vec3(0, 0, 0.2), Vec3(0, 0, 0.3)}, false,
                               {rod, true}),
             1e-9);
  return mesh;
}
} // namespace

TEST_CASE("a hard rod-shell joint holds exactly; soft joints converge to it as O(1/k)") {
  // a held horizontal plate and a 3-edge rod standing on its centre vertex, loaded at the tip by a
  // sideways force and a torque about its axis
  Material rm;
  rm.young = 1e8;
  rm.rod_radii = {5e-3, 5e-3};
  const SimplicialComplex mesh = rod_on_plate(rm);
  const int tip = mesh.vertex_count() - 1;
  auto setup = [&](bool hard, double k) {
    ConnectionList list = classify_connections(mesh);
    REQUIRE(list.connections.size() == 1);
    list.connections[0].settings.hard = hard;
    list.connections[0].settings.twist_stiffness = list.connections[0].settings.bending_stiffness = k;
    return build_connected_model(mesh, list);
  };
  const auto load = [&](const DofLayout& L) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(L.size());
    f[3 * tip + 0] = 0.05;
    f[L.angle(L.angles - 1)] = 2e-3;
    return f;
  };
  auto cm = setup(true, 0.0);
  const DofLayout L = cm.model.layout();
  REQUIRE(constraint_rows(cm.hard) == 3);
  std::vector<char> fixed(static_cast<std::size_t>(L.size()), 0);
  for (int v = 0; v < tip - 2; ++v) // the plate's vertices (the rod was merged last; its base is the centre)
    if (mesh.position(v).z() == 0.0)
      fixed[static_cast<std::size_t>(3 * v)] = fixed[static_cast<std::size_t>(3 * v + 1)] =
          fixed[static_cast<std::size_t>(3 * v + 2)] = 1;
  Eigen::VectorXd q = cm.model.initial_dofs();
  const HardSolveReport rep = solve_static_hard(cm.model, cm.hard, q, fixed, load(L));
  MESSAGE("hard solve: " << rep.iterations << " Newton iterations, |C| = " << rep.constraint_norm
                         << ", residual " << rep.residual);
  CHECK(rep.constraint_norm < 1e-10);
  // Newton on the exact Lagrangian Hessian with the l1-merit line search takes full steps and
  // converges quadratically: measured 4 iterations (residual 5e-2, 4.5, 9e-5, 5e-7, 2e-12); the
  // residual-norm line search it replaced needed 47 (steps cut to 1/32). Bound 8 leaves margin for
  // round-off differences while failing if the step is cut again.
  CHECK(rep.iterations <= 8);
  const Vec3 hard_tip = q.segment<3>(3 * tip);
  CHECK(hard_tip.x() > 1e-4); // the rod bends (its own DER joints) while the joint holds
  std::vector<double> gap;
  for (double k : {1e1, 1e2, 1e3}) {
    auto soft = setup(false, k);
    IntegratorOptions o;
    o.gravity = Vec3::Zero();
    o.newton_tolerance = 1e-11;
    ImplicitEuler sim(soft.model, o);
    for (int d = 0; d < L.size(); d += 3)
      if (fixed[static_cast<std::size_t>(d)]) sim.pin_vertex(d / 3);
    sim.set_external_force(load(L));
    sim.solve_static();
    gap.push_back((sim.position(tip) - hard_tip).norm());
  }
  MESSAGE("soft - hard tip distance for k = 10, 100, 1000: " << gap[0] << ", " << gap[1] << ", " << gap[2]);
  // penalty convergence: the gap falls about 10x per decade of k (bound: at least 5x)
  CHECK(gap[1] < gap[0] / 5);
  CHECK(gap[2] < gap[1] / 5);
}

TEST_CASE("a hard rod-shell joint in time stepping: |C| at solver tolerance over many steps, energy decays") {
  // the held plate of the previous case with a 3-edge rod standing on its centre, gravity sideways
  // (the rod swings like a cantilever whose clamp is the hard joint, eq. 5.1). ImplicitEuler with
  // the joint's HardConstraintSet (KKT Newton); the same scene without it is a ball joint.
  Material rm;
  rm.young = 1e7;
  rm.density = 1000;
  rm.rod_radii = {5e-3, 5e-3};
  const SimplicialComplex mesh = rod_on_plate(rm);
  const int tip = mesh.vertex_count() - 1, base = 4; // the plate's centre vertex (3 x 3 grid)
  REQUIRE(mesh.position(base).norm() < 1e-12);
  ConnectionList list = classify_connections(mesh);
  REQUIRE(list.connections.size() == 1);
  list.connections[0].settings.hard = true;
  auto run = [&](bool constrained, double& max_c, double& max_rise, double& base_turn, double& tip_move,
                 int& newton) {
    auto cm = build_connected_model(mesh, list);
    IntegratorOptions o;
    o.dt = 0.01;
    o.gravity = Vec3(-9.81, 0, 0);
    o.newton_tolerance = 1e-9;
    ImplicitEuler sim(cm.model, o);
    for (int v = 0; v < tip - 2; ++v)
      if (mesh.position(v).z() == 0.0) sim.pin_vertex(v);
    if (constrained) sim.set_constraints(hard_constraints(cm));
    const Vec3 a0 = (sim.position(tip - 2) - sim.position(base)).normalized(); // first rod edge at rest
    const double energy0 = sim.kinetic_energy() + sim.potential_energy();
    max_c = max_rise = 0.0;
    newton = 0;
    for (int step = 0; step < 60; ++step) {
      const StepReport r = sim.step();
      newton += r.newton.iterations;
      if (constrained) max_c = std::max(max_c, sim.last_newton().constraint_norm);
      max_rise =
          std::max(max_rise, (sim.kinetic_energy() + sim.potential_energy() - energy0) / std::abs(energy0));
    }
    const Vec3 a = (sim.position(tip - 2) - sim.position(base)).normalized();
    base_turn = std::acos(std::clamp(a.dot(a0), -1.0, 1.0));
    tip_move = (sim.position(tip) - Vec3(0, 0, 0.3)).norm();
    if (constrained) {
      Eigen::VectorXd C;
      Eigen::SparseMatrix<double> J;
      REQUIRE(evaluate_constraints(cm.hard, cm.model.configuration(sim.dofs()), C, J));
      max_c = std::max(max_c, C.lpNorm<Eigen::Infinity>());
    }
  };
  double c_hard, rise_hard, turn_hard, move_hard, c_free, rise_free, turn_free, move_free;
  int newton_hard, newton_free;
  run(true, c_hard, rise_hard, turn_hard, move_hard, newton_hard);
  run(false, c_free, rise_free, turn_free, move_free, newton_free);
  MESSAGE("hard joint: max |C| " << c_hard << ", base edge turned " << turn_hard << " rad, tip moved "
                                 << move_hard << " m, max energy rise " << rise_hard << ", " << newton_hard
                                 << " Newton iterations in 60 steps");
  MESSAGE("ball joint: base edge turned " << turn_free << " rad, tip moved " << move_free
                                          << " m, max energy rise " << rise_free);
  // the constraint holds at the solver's tolerance (options().constraint_tolerance = 1e-10) at every
  // accepted step
  CHECK(c_hard <= 1e-10);
  // the joint is a clamp: the first rod edge keeps its direction to within the constraint (|C| is the
  // sine of the deviation, so 1e-10 rad; 1e-8 allows the distance from the base vertex to the
  // second rod vertex to stretch the chord's direction by round-off), while the rod still bends
  CHECK(turn_hard < 1e-8);
  CHECK(move_hard > 1e-3);
  // without the constraint the same joint is a ball joint: the rod falls over sideways
  CHECK(turn_free > 0.3);
  // implicit Euler is dissipative: the total energy (kinetic + elastic + gravity) never rises above
  // its start value (relative 1e-9: Newton tolerance); the constraint forces do no work
  CHECK(rise_hard < 1e-9);
  CHECK(rise_free < 1e-9);
}
