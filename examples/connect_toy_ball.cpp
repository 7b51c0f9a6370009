// Toy ball (thesis Fig. 6.1, Table 6.1): a ball-and-spring toy of three point-connected parts on one
// mesh -- a rod (helical spring, DER), a shell (disk platform) and a solid (tet ball). Dropped on the
// ground: with the point-connection energies (rod-shell at the spring's foot, rod-solid at its top)
// the toy bounces on its spring; without any coupling energy both joints are ball joints and the
// ball collapses to the ground. Printed: mesh sizes next to Table 6.1's (229 vertices, 203 rod edges,
// 96 shell faces, 226 tets), the ball's height at the end and its lowest point in the second half,
// with and without coupling, and the per-frame time next to the thesis's (1300 frames in 218.301 s
// on a 2.8 GHz i7: 168 ms per frame; target here <= 5 ms).
//
//   ./examples/connect_toy_ball [--out DIR] [--quick] [--frames N (VTU every N frames, 0: none)]
//                               [--k K (joint stiffness, J/rad^2; 50)] [--ball-density RHO (100)]
//                               [--spring-young E (1e10)]
#include "connect_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

using namespace anydim;
using namespace anydim::scenes;

namespace {

struct ToyBall {
  SimplicialComplex mesh;
  std::vector<int> ball; // ball vertices
};

ToyBall make_toy_ball(double ball_density, double spring_young) {
  const double R = 0.05, pitch = 0.04, turns = 6.0, lift = 0.3, ball_r = 0.1;
  // spring: 203 rod edges (Table 6.1), axis z, from (R, 0, lift) up
  SimplicialComplex spring =
      make_helix_rod(R, pitch, turns, 203, gen(material("spring", spring_young, 1000, 1e-2, 4e-3)));
  transform_vertices(spring, [&](const Vec3& x) { return Vec3(x + Vec3(0, 0, lift)); });
  const Vec3 foot(R, 0, lift), top = spring.position(spring.vertex_count() - 1);
  // platform: a disk shell (7 x 7 cells: 98 triangles, 64 vertices) with a vertex moved onto the foot
  SimplicialComplex disk = make_disk_shell(0.15, 7, gen(material("platform", 1e7, 500, 5e-3)));
  {
    const int v = nearest_vertex(disk, Vec3(R, 0, 0));
    const Vec3 d = foot - disk.position(v);
    transform_vertices(disk, [&](const Vec3& x) { return Vec3(x + d); });
  }
  // ball: a spherified 3 x 3 x 3 tet cube (162 tets, 64 vertices), lowest vertex on the spring's top
  SimplicialComplex ball = make_box_solid(Vec3::Constant(-1), Vec3::Constant(1), {3, 3, 3}, BoxSplit::six,
                                          gen(material("ball", 1e5, ball_density)));
  transform_vertices(ball, [&](const Vec3& x) {
    const double n2 = x.norm();
    return n2 > 0 ? Vec3(ball_r * x * x.cwiseAbs().maxCoeff() / n2) : Vec3(x);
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
  merge_into(t.mesh, disk, 1e-9);
  const auto map = merge_into(t.mesh, ball, 1e-9);
  t.ball.assign(map.begin(), map.end());
  return t;
}

double mean_z(const Eigen::VectorXd& q, const std::vector<int>& vs) {
  double z = 0;
  for (int v : vs)
    z += q[3 * v + 2];
  return z / static_cast<double>(vs.size());
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "connect_toy_ball");
  int every = 20;
  double k = 50.0, ball_density = 100.0, spring_young = 1e10;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i) {
    if (args.rest[i] == "--frames") every = std::atoi(args.rest[i + 1].c_str());
    if (args.rest[i] == "--k") k = std::atof(args.rest[i + 1].c_str());
    if (args.rest[i] == "--ball-density") ball_density = std::atof(args.rest[i + 1].c_str());
    if (args.rest[i] == "--spring-young") spring_young = std::atof(args.rest[i + 1].c_str());
  }
  bench::Results res(args);
  const ToyBall toy = make_toy_ball(ball_density, spring_young);
  const SimplicialComplex& mesh = toy.mesh;
  const int frames = args.quick ? 200 : 1300;
  const double dt = 0.01;
  std::printf(
      "Toy ball mesh: %d vertices, %d rod edges, %d shell faces, %d tets (Table 6.1: 229, 203, 96, 226)\n",
      mesh.vertex_count(), static_cast<int>(mesh.tagged<1>().size()),
      static_cast<int>(mesh.tagged<2>().size()), static_cast<int>(mesh.tagged<3>().size()));
  res.set("vertices", mesh.vertex_count());
  res.set("rod_edges", static_cast<double>(mesh.tagged<1>().size()));
  res.set("shell_faces", static_cast<double>(mesh.tagged<2>().size()));
  res.set("tets", static_cast<double>(mesh.tagged<3>().size()));
  bench::Table table({"coupling", "connections", "ball z end [m]", "ball z min (2nd half)", "Newton it/frame",
                      "ms/frame", "thesis ms/frame", "ratio"});
  const double thesis_ms = 1e3 * 218.301 / 1300.0;
  for (int coupled = 1; coupled >= 0; --coupled) {
    ConnectionList list = classify_connections(mesh);
    for (auto& c : list.connections) {
      c.settings.twist = c.settings.bending = coupled != 0;
      c.settings.twist_stiffness = c.settings.bending_stiffness = k;
    }
    auto cm = build_connected_model(mesh, list);
    IntegratorOptions o;
    o.dt = dt;
    o.mass_damping = 0.2;
    o.ground = GroundPlane{};
    o.ground->stiffness = 2e4;
    ImplicitEuler sim(cm.model, o);
    FrameWriter out(args, coupled ? "coupled" : "uncoupled", every);
    out.write(mesh, sim.dofs(), 0);
    double zmin = 1e300;
    long iterations = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int f = 1; f <= frames; ++f) {
      iterations += sim.step().newton.iterations;
      if (2 * f > frames) zmin = std::min(zmin, mean_z(sim.dofs(), toy.ball));
      out.write(mesh, sim.dofs(), f);
    }
    const double ms = 1e3 * seconds_since(t0) / frames;
    const double zend = mean_z(sim.dofs(), toy.ball);
    const std::string key = coupled ? "coupled" : "uncoupled";
    table.row({key, std::to_string(list.connections.size()), bench::fmt(zend), bench::fmt(zmin),
               bench::fmt(static_cast<double>(iterations) / frames, "%.2f"), bench::fmt(ms, "%.3f"),
               bench::fmt(thesis_ms, "%.1f"), bench::fmt(thesis_ms / ms, "%.0fx")});
    res.set(key + "_ball_z_end", zend);
    res.set(key + "_ball_z_min_second_half", zmin);
    res.set(key + "_ms_per_frame", ms);
    res.set(key + "_newton_per_frame", static_cast<double>(iterations) / frames);
    res.set(key + "_connections", static_cast<double>(list.connections.size()));
  }
  res.set("thesis_ms_per_frame", thesis_ms);
  res.set("joint_stiffness", k);
  res.set("ball_density", ball_density);
  std::printf("Toy ball, %d frames of %.3f s (ground at z = 0; ball radius 0.1)\n", frames, dt);
  table.print();
  res.write();
  return 0;
}
