#pragma once
// The toy ball of thesis Fig. 6.1 in C++ for the test tests/connect/test_toy_ball.cpp (the runnable
// scene is scenes/toy_ball.json): a rod (helical spring, DER), a shell (disk platform resting on
// the ground) and a solid (tet ball) on ONE mesh, point-connected at the spring's foot (rod-shell)
// and top (rod-solid) by the automatic classification.
//
// Physical parameters (defaults) and why:
//   spring   helix radius 5 cm, pitch 4 cm, 6 turns (24 cm tall), wire E = 1e11 Pa, radius 4 mm:
//            the toy is an inverted pendulum (ball centre 33 cm up), so the spring's bending
//            stiffness must beat the gravity moment m g h ~ 0.42 kg x 9.81 x 0.33 m ~ 1.4 N m/rad.
//            As a beam the coil has EI ~ 2 E I_wire L / (pi D n (2 + nu)) ~ 2.2 N m^2, i.e. about
//            EI / L ~ 9 N m/rad at its foot; with E = 1e10 (0.9 N m/rad) the coupled toy buckled
//            over (measured: tilt 55 deg at 0.5 s). Axial stiffness G d^4 / (8 D^3 n) ~ 3e3 N/m:
//            the ball settles by ~1.3 mm and bobs on the spring;
//   platform disk radius 15 cm, thickness 5 mm, E = 1e9 Pa: plate stiffness D = E t^3 / 12 (1 -
//            nu^2) ~ 11 N m carries the spring's foot moment (~0.2 N m) instead of folding locally;
//   ball     radius 10 cm, density 100 kg/m^3 (0.42 kg, a foam ball), E = 1e5 Pa;
//   joints   k_t = k_b = 50 J/rad^2 (coupled): the foot joint deflects by ~0.2 / 50 = 4e-3 rad;
//            uncoupled: both joints are ball joints (k = 0) and the spring, standing on one vertex
//            with its centre of mass 5 cm off it, falls over like an inverted pendulum;
//   ground   penalty 2e4 / s^2 per unit vertex mass (~2 mm penetration under the toy's weight).
// The ball's centre is 3 cm (horizontally) from its attachment, the helix's axis 5 cm from the foot:
// the uncoupled toy has a lever arm from the first step (no symmetric equilibrium to balance on).
#include <anydim/connect.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include "connect_materials.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace anydim::scenes {

struct ToyBallParameters {
  int rod_edges = 203; // Table 6.1
  int disk_cells = 7;  // disk shell resolution (7: 98 triangles)
  int ball_cells = 3;  // ball: ball_cells^3 cubes, six tets each
  double spring_young = 1e11, spring_density = 1000, wire_radius = 4e-3;
  double platform_young = 1e9, platform_density = 500, platform_thickness = 5e-3;
  double ball_young = 1e5, ball_density = 100;
  double joint_stiffness = 50; // k_t = k_b of both point connections when coupled [J / rad^2]
  double platform_height = 2e-3;
};

struct ToyBall {
  SimplicialComplex mesh;
  std::vector<int> ball; // ball vertices
  int foot = -1;         // the spring's foot (rod-shell joint)
};

inline ToyBall make_toy_ball(const ToyBallParameters& p = {}) {
  const double R = 0.05, pitch = 0.04, turns = 6.0, ball_r = 0.1;
  const double lift = p.platform_height;
  SimplicialComplex spring =
      make_helix_rod(R, pitch, turns, p.rod_edges,
                     gen(material("spring", p.spring_young, p.spring_density, 1e-2, p.wire_radius)));
  transform_vertices(spring, [&](const Vec3& x) { return Vec3(x + Vec3(0, 0, lift)); });
  const Vec3 foot(R, 0, lift), top = spring.position(spring.vertex_count() - 1);
  // platform: a disk shell with its vertex nearest to the foot moved onto it
  SimplicialComplex disk =
      make_disk_shell(0.15, p.disk_cells,
                      gen(material("platform", p.platform_young, p.platform_density, p.platform_thickness)));
  {
    Vec3 best = disk.position(0);
    for (int v = 1; v < disk.vertex_count(); ++v)
      if ((disk.position(v) - Vec3(R, 0, 0)).norm() < (best - Vec3(R, 0, 0)).norm()) best = disk.position(v);
    const Vec3 d = foot - best;
    transform_vertices(disk, [&](const Vec3& x) { return Vec3(x + d); });
  }
  // ball: a spherified tet cube, its lowest vertex (largest x among ties) on the spring's top
  const int n = p.ball_cells;
  SimplicialComplex ball = make_box_solid(Vec3::Constant(-1), Vec3::Constant(1), {n, n, n}, BoxSplit::six,
                                          gen(material("ball", p.ball_young, p.ball_density)));
  transform_vertices(ball, [&](const Vec3& x) {
    const double r = x.norm();
    return r > 0 ? Vec3(ball_r * x * x.cwiseAbs().maxCoeff() / r) : Vec3(x);
  });
  {
    int low = 0;
    for (int v = 1; v < ball.vertex_count(); ++v)
      if (ball.position(v).z() < ball.position(low).z() - 1e-12 ||
          (std::abs(ball.position(v).z() - ball.position(low).z()) < 1e-12 &&
           ball.position(v).x() > ball.position(low).x()))
        low = v;
    const Vec3 d = top - ball.position(low);
    transform_vertices(ball, [&](const Vec3& x) { return Vec3(x + d); });
  }
  ToyBall t;
  t.mesh = spring;
  t.foot = 0;
  merge_into(t.mesh, disk, 1e-9);
  const auto map = merge_into(t.mesh, ball, 1e-9);
  t.ball.assign(map.begin(), map.end());
  return t;
}

/// The connected model of the toy with (coupled) or without its point-connection energies.
inline ConnectedModel<> toy_ball_model(const ToyBall& toy, const ToyBallParameters& p, bool coupled) {
  ConnectionList list = classify_connections(toy.mesh);
  for (auto& c : list.connections) {
    c.settings.twist = c.settings.bending = coupled;
    c.settings.twist_stiffness = c.settings.bending_stiffness = p.joint_stiffness;
  }
  return build_connected_model(toy.mesh, list);
}

/// Integrator settings of the scene: dt = 10 ms (the thesis's 1300 frames), light mass damping
/// (0.2 / s: the bounce decays over a few seconds), penalty ground.
inline IntegratorOptions toy_ball_options() {
  IntegratorOptions o;
  o.dt = 0.01;
  o.mass_damping = 0.2;
  o.ground = GroundPlane{};
  o.ground->stiffness = 2e4;
  return o;
}

/// Centre of the ball (mean of its vertices).
inline Vec3 toy_ball_centre(const Eigen::VectorXd& q, const std::vector<int>& ball) {
  Vec3 c = Vec3::Zero();
  for (int v : ball)
    c += q.segment<3>(3 * v);
  return c / static_cast<double>(ball.size());
}

/// Tilt [rad] of the line from the spring's foot to the ball's centre against the vertical.
inline double toy_ball_tilt(const Eigen::VectorXd& q, const ToyBall& toy) {
  const Vec3 d = toy_ball_centre(q, toy.ball) - q.segment<3>(3 * toy.foot);
  return std::acos(std::clamp(d.normalized().z(), -1.0, 1.0));
}

} // namespace anydim::scenes
