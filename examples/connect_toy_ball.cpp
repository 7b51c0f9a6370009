// Toy ball (thesis Fig. 6.1, Table 6.1): a ball-and-spring toy of three point-connected parts on one
// mesh -- a rod (helical spring, DER), a shell (disk platform on the ground) and a solid (tet ball);
// the scene and its physical parameters are in connect_toy_scene.hpp. With the point-connection
// energies (rod-shell at the spring's foot, rod-solid at its top) the toy stands and the ball bobs on
// its spring; without any coupling energy both joints are ball joints and the ball collapses to the
// ground. Printed: the mesh sizes next to Table 6.1's (229 vertices, 203 rod edges, 96 shell faces,
// 226 tets), the ball centre's height and the tilt of the foot-to-ball line over time for both, the
// verdict (stands: centre above 80 % of its start height at the end; collapsed: below 2 ball radii),
// and the per-frame time next to the thesis's (1300 frames in 218.301 s on a 2.8 GHz i7: 168 ms per
// frame; target here <= 5 ms).
//
//   ./examples/connect_toy_ball [--out DIR] [--quick] [--frames N (VTU every N frames, 0: none)]
//                               [--k K (joint stiffness, J/rad^2)] [--ball-density RHO]
//                               [--spring-young E] [--platform-young E]
#include "connect_common.hpp"
#include "connect_toy_scene.hpp"

#include <cmath>
#include <cstdlib>
#include <numbers>

using namespace anydim;
using namespace anydim::scenes;

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "connect_toy_ball");
  int every = 20;
  ToyBallParameters p;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i) {
    const std::string& a = args.rest[i];
    const double v = std::atof(args.rest[i + 1].c_str());
    if (a == "--frames") every = static_cast<int>(v);
    if (a == "--k") p.joint_stiffness = v;
    if (a == "--ball-density") p.ball_density = v;
    if (a == "--spring-young") p.spring_young = v;
    if (a == "--platform-young") p.platform_young = v;
  }
  bench::Results res(args);
  const ToyBall toy = make_toy_ball(p);
  const SimplicialComplex& mesh = toy.mesh;
  // --quick: 0.75 s, long enough for the verdicts (the uncoupled toy is on the ground, ball centre
  // below 0.1 m, from ~0.5 s on; the coupled one stands within 3 % of its start height).
  const int frames = args.quick ? 75 : 1300;
  const int report_every = 25;
  std::printf(
      "Toy ball mesh: %d vertices, %d rod edges, %d shell faces, %d tets (Table 6.1: 229, 203, 96, 226)\n",
      mesh.vertex_count(), static_cast<int>(mesh.tagged<1>().size()),
      static_cast<int>(mesh.tagged<2>().size()), static_cast<int>(mesh.tagged<3>().size()));
  res.set("vertices", mesh.vertex_count());
  res.set("rod_edges", static_cast<double>(mesh.tagged<1>().size()));
  res.set("shell_faces", static_cast<double>(mesh.tagged<2>().size()));
  res.set("tets", static_cast<double>(mesh.tagged<3>().size()));
  const double thesis_ms = 1e3 * 218.301 / 1300.0;
  struct Run {
    std::vector<double> z, tilt;
    double ms = 0, newton = 0, z0 = 0;
    std::size_t connections = 0;
  };
  Run run[2];
  for (int coupled = 1; coupled >= 0; --coupled) {
    Run& r = run[coupled];
    auto cm = toy_ball_model(toy, p, coupled != 0);
    r.connections = cm.connections.connections.size();
    ImplicitEuler sim(cm.model, toy_ball_options());
    FrameWriter out(args, coupled ? "coupled" : "uncoupled", every);
    out.write(mesh, sim.dofs(), 0);
    r.z0 = toy_ball_centre(sim.dofs(), toy.ball).z();
    long iterations = 0;
    double seconds = 0;
    for (int f = 1; f <= frames; ++f) {
      const auto t0 = std::chrono::steady_clock::now();
      iterations += sim.step().newton.iterations;
      seconds += seconds_since(t0);
      if (f % report_every == 0 || f == frames) {
        r.z.push_back(toy_ball_centre(sim.dofs(), toy.ball).z());
        r.tilt.push_back(toy_ball_tilt(sim.dofs(), toy));
      }
      out.write(mesh, sim.dofs(), f);
    }
    r.ms = 1e3 * seconds / frames;
    r.newton = static_cast<double>(iterations) / frames;
  }
  const double dt = toy_ball_options().dt;
  bench::Table series({"t [s]", "coupled: ball z [m]", "coupled: tilt [deg]", "uncoupled: ball z [m]",
                       "uncoupled: tilt [deg]"});
  for (std::size_t k = 0; k < run[1].z.size(); ++k) {
    const int f = std::min(static_cast<int>(k + 1) * report_every, frames);
    series.row({bench::fmt(f * dt, "%.2f"), bench::fmt(run[1].z[k], "%.4f"),
                bench::fmt(run[1].tilt[k] * 180 / std::numbers::pi, "%.1f"), bench::fmt(run[0].z[k], "%.4f"),
                bench::fmt(run[0].tilt[k] * 180 / std::numbers::pi, "%.1f")});
  }
  std::printf(
      "Toy ball, %d frames of %.3f s (ground at z = 0; ball radius 0.1; start: ball centre z = %.4f)\n",
      frames, dt, run[1].z0);
  series.print();
  bench::Table table({"coupling", "connections", "ball z end [m]", "verdict", "Newton it/frame", "ms/frame",
                      "thesis ms/frame", "ratio"});
  for (int coupled = 1; coupled >= 0; --coupled) {
    const Run& r = run[coupled];
    const double zend = r.z.back();
    const char* verdict = zend > 0.8 * r.z0 ? "stands" : zend < 0.2 ? "collapsed" : "sagging";
    const std::string key = coupled ? "coupled" : "uncoupled";
    table.row({key, std::to_string(r.connections), bench::fmt(zend, "%.4f"), verdict,
               bench::fmt(r.newton, "%.2f"), bench::fmt(r.ms, "%.3f"), bench::fmt(thesis_ms, "%.1f"),
               bench::fmt(thesis_ms / r.ms, "%.0fx")});
    res.set(key + "_ball_z_end", zend);
    res.set(key + "_ball_z_start", r.z0);
    res.set(key + "_ball_z_end_over_start", zend / r.z0);
    res.set(key + "_tilt_end_deg", r.tilt.back() * 180 / std::numbers::pi);
    res.set(key + "_ms_per_frame", r.ms);
    res.set(key + "_newton_per_frame", r.newton);
    res.set(key + "_connections", static_cast<double>(r.connections));
  }
  table.print();
  res.set("thesis_ms_per_frame", thesis_ms);
  res.set("joint_stiffness", p.joint_stiffness);
  res.set("ball_density", p.ball_density);
  res.write();
  return 0;
}
