// Continuity of solid and shell models across a stiff curve connection (thesis Fig. 6.8): a
// cantilevered thin plate under gravity simulated as (a) a pure 3D solid (StVK tets, two layers),
// (b) a pure 2D shell (membrane + hinges), (c) solid left half + shell right half, (d) shell left
// half + solid right half; the halves meet along the plate's mid-line x = L/2, z = 0, a shell-solid
// curve connection with a high stiffness ("a strong penalty constraint rather than an elastic
// energy", §6).
// "As long as the two separate models have matching behaviors, connecting them ... does not damage
// the apparent homogeneity": linear tets in bending are stiffer than the Kirchhoff plate (locking),
// so the shell's hinge stiffness is first calibrated (bending scale c) so that the pure shell's
// static tip deflection equals the pure solid's; the mixed plates are then the test of the
// connection. Printed: the static tip deflections and the tip trajectories' largest deviation from
// the pure solid's, relative to its largest deflection (target: within 5 %).
//
//   ./examples/connect_continuity [--out DIR] [--quick] [--frames N]
// Why C++ and not only a scene file: this program computes the calibration (two static solves) and
// compares whole tip trajectories across the four models. scenes/continuity.json runs the same four
// plates from the file, with the calibrated bending scale as a number and the solid's trajectory as
// per-frame bands.
#include "connect_common.hpp"

#include <algorithm>
#include <cmath>

using namespace anydim;
using namespace anydim::scenes;

namespace {

const double L = 1.0, W = 0.2, H = 0.05;
const int NX = 20;
const int NY = 4;

Material plate_material() {
  return material("plate", 1e7, 100, H, 5e-3, 0.0);
}

SimplicialComplex solid_part(double x0, double x1, int nx) {
  return make_box_solid(Vec3(x0, 0, -H / 2), Vec3(x1, W, H / 2), {nx, NY, 2}, BoxSplit::six,
                        gen(plate_material()));
}
SimplicialComplex shell_part(double x0, double x1, int nx) {
  auto s = make_rectangle_shell(x1 - x0, W, nx, NY, gen(plate_material()));
  transform_vertices(s, [&](const Vec3& x) { return Vec3(x + Vec3(x0, 0, 0)); });
  return s;
}

struct Variant {
  std::string name;
  SimplicialComplex mesh;
  bool shell_clamp; // the clamped end is a shell (clamp two vertex columns) or a solid (its x = 0 face)
};

std::vector<Variant> variants() {
  std::vector<Variant> v;
  v.push_back({"solid", solid_part(0, L, NX), false});
  v.push_back({"shell", shell_part(0, L, NX), true});
  {
    auto m = solid_part(0, L / 2, NX / 2);
    merge_into(m, shell_part(L / 2, L, NX / 2), 1e-9);
    v.push_back({"solid_shell", m, false});
  }
  {
    auto m = shell_part(0, L / 2, NX / 2);
    merge_into(m, solid_part(L / 2, L, NX / 2), 1e-9);
    v.push_back({"shell_solid", m, true});
  }
  return v;
}

struct Run {
  double static_tip = 0.0;
  std::vector<double> tip;
  double ms = 0.0;
  int connections = 0;
};

Run simulate(const Variant& var, double bending_scale, int frames, double dt, bool dynamic,
             FrameWriter* out) {
  ConnectionList list = classify_connections(var.mesh);
  for (auto& c : list.connections)
    c.settings.curve_stiffness = 1e5; // stiff: ~50x the plate's D / dx
  auto cm = build_connected_model(var.mesh, list, {}, [&](ElasticScene& s) {
    for (auto& m : s.shell_materials)
      m.bending_scale = bending_scale;
  });
  IntegratorOptions o;
  o.dt = dt;
  o.mass_damping = 0.5;
  o.newton_tolerance = 1e-8;
  ImplicitEuler sim(cm.model, o);
  const double dx = L / NX;
  for (int v = 0; v < var.mesh.vertex_count(); ++v) {
    const Vec3& x = var.mesh.position(v);
    if (x.x() < 1e-9 || (var.shell_clamp && x.x() < dx + 1e-9)) sim.pin_vertex(v);
  }
  const int tip = vertex_at(var.mesh, Vec3(L, W / 2, 0));
  Run r;
  r.connections = static_cast<int>(list.connections.size());
  if (!dynamic) {
    sim.solve_static();
    r.static_tip = sim.position(tip).z();
    return r;
  }
  if (out) out->write(var.mesh, sim.dofs(), 0);
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 1; f <= frames; ++f) {
    sim.step();
    r.tip.push_back(sim.position(tip).z());
    if (out) out->write(var.mesh, sim.dofs(), f);
  }
  r.ms = 1e3 * seconds_since(t0) / frames;
  return r;
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "connect_continuity");
  int every = 10;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--frames") every = std::atoi(args.rest[i + 1].c_str());
  bench::Results res(args);
  // --quick: the same plates (the deviations depend on the resolution: at NX = 12 the shell-solid
  // plate deviates by 3.6 %), half the frames (the largest deviation falls in the first 100).
  const int frames = args.quick ? 100 : 200;
  const double dt = 0.01;
  const auto vs = variants();
  // calibrate the shell's hinge scale to the solid's static tip deflection (both linear in the load)
  const double solid_static = simulate(vs[0], 1.0, 0, dt, false, nullptr).static_tip;
  const double shell_static = simulate(vs[1], 1.0, 0, dt, false, nullptr).static_tip;
  const double c = shell_static / solid_static;
  std::printf("static tip deflection: solid %.5g m, shell (c = 1) %.5g m -> shell bending scale c = %.4g\n",
              solid_static, shell_static, c);
  res.set("solid_static_tip", solid_static);
  res.set("shell_static_tip_c1", shell_static);
  res.set("bending_scale", c);
  std::vector<Run> runs;
  for (const auto& v : vs) {
    FrameWriter out(args, v.name, every);
    runs.push_back(simulate(v, c, frames, dt, true, &out));
    runs.back().static_tip = simulate(v, c, 0, dt, false, nullptr).static_tip;
  }
  double scale = 0;
  for (double z : runs[0].tip)
    scale = std::max(scale, std::abs(z));
  bench::Table table(
      {"model", "connections", "static tip [m]", "vs solid", "max |tip - solid| / max|solid|", "ms/frame"});
  for (std::size_t i = 0; i < vs.size(); ++i) {
    double dev = 0;
    for (std::size_t f = 0; f < runs[i].tip.size(); ++f)
      dev = std::max(dev, std::abs(runs[i].tip[f] - runs[0].tip[f]));
    dev /= scale;
    table.row({vs[i].name, std::to_string(runs[i].connections), bench::fmt(runs[i].static_tip),
               bench::fmt(runs[i].static_tip / runs[0].static_tip - 1, "%+.2e"), bench::fmt(dev, "%.4f"),
               bench::fmt(runs[i].ms, "%.2f")});
    res.set(vs[i].name + "_static_tip", runs[i].static_tip);
    res.set(vs[i].name + "_trajectory_deviation", dev);
    res.set(vs[i].name + "_ms_per_frame", runs[i].ms);
  }
  std::printf("Solid / shell continuity (Fig. 6.8): plate %.1f x %.1f x %.2f, %d frames of %.2f s\n", L, W, H,
              frames, dt);
  table.print();
  res.write();
  return 0;
}
