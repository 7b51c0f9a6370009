// Nylon frisbee (thesis Fig. 6.3, Table 6.1: 289 vertices, 64 rod edges, 512 shell faces, 700
// frames in 24.83 s): one disk mesh decorated three ways -- a shell alone, the shell with an
// embedded rim rod that is rotationally uncoupled (a tent pole in a sleeve: curve connection off),
// and the shell with a rotationally coupled rim (rod-shell curve connection, eq. 5.8). Two opposite
// arcs of the rim (the "red region", 60 degrees each) are held in place, and for the rod variants
// their rod edges are prescribed an axial rotation (material angle ramped to 60 degrees over 2 s).
// Expected: the bare shell hangs limply between the held arcs; the uncoupled rim supports the
// boundary but its rotation does nothing to the cloth; the coupled rim's rotation bulges the cloth.
// Printed per variant: the cloth's centre height, its lowest and highest point, the rim's lowest
// point, and the per-frame time next to the thesis's.
//
//   ./examples/connect_frisbee [--out DIR] [--quick] [--frames N]
#include "connect_common.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace anydim;
using namespace anydim::scenes;

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "connect_frisbee");
  int every = 20;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--frames") every = std::atoi(args.rest[i + 1].c_str());
  bench::Results res(args);
  const double radius = 0.2;
  const SimplicialComplex cloth = make_disk_shell(radius, 16, gen(material("nylon", 1e6, 1100, 5e-4)));
  const std::vector<int> rim_edges = boundary_faces<2>(cloth);
  auto red = [&](const Vec3& x) {
    const double a = std::atan2(x.y(), x.x());
    return std::abs(a) < std::numbers::pi / 6 ||
           std::abs(std::abs(a) - std::numbers::pi) < std::numbers::pi / 6;
  };
  std::vector<char> on_rim(static_cast<std::size_t>(cloth.vertex_count()), 0);
  for (int e : rim_edges)
    for (int v : cloth.simplex<1>(e))
      on_rim[static_cast<std::size_t>(v)] = 1;
  const int centre = nearest_vertex(cloth, Vec3::Zero());
  const int frames = args.quick ? 150 : 700;
  const double dt = 0.01, ramp = 2.0, psi_max = std::numbers::pi / 3;
  std::printf("Frisbee mesh: %d vertices, %d rim edges, %d shell faces (Table 6.1: 289, 64, 512)\n",
              cloth.vertex_count(), static_cast<int>(rim_edges.size()), cloth.count<2>());
  bench::Table table(
      {"variant", "centre z [m]", "cloth z min", "cloth z max", "rim z min", "ms/frame", "thesis ms/frame"});
  const double thesis_ms = 1e3 * 24.8301 / 700.0;
  const char* names[] = {"shell", "uncoupled_rim", "coupled_rim"};
  for (int variant = 0; variant < 3; ++variant) {
    SimplicialComplex mesh = cloth;
    if (variant > 0) {
      const int m = mesh.add_material(material("rim", 1e8, 1000, 1e-2, 3e-3));
      for (int e : rim_edges)
        mesh.tag<1>(e, m);
    }
    ConnectionList list = classify_connections(mesh);
    for (auto& c : list.connections) {
      c.settings.bending = variant == 2;
      c.settings.curve_stiffness = 2.0;
    }
    auto cm = build_connected_model(mesh, list);
    IntegratorOptions o;
    o.dt = dt;
    o.mass_damping = 0.5;
    ImplicitEuler sim(cm.model, o);
    for (int v = 0; v < mesh.vertex_count(); ++v)
      if (on_rim[static_cast<std::size_t>(v)] && red(mesh.position(v))) sim.pin_vertex(v);
    if (variant > 0)
      for (int e : rim_edges) {
        const auto& s = mesh.simplex<1>(e);
        if (!red(mesh.position(s[0])) || !red(mesh.position(s[1]))) continue;
        const int r = cm.scene.rod_edge_of[static_cast<std::size_t>(e)];
        const double theta0 = sim.dofs()[cm.model.layout().angle(r)];
        sim.script_angle(r, [=](double t) {
          const double u = std::min(1.0, t / ramp);
          return theta0 + psi_max * u * u * (3 - 2 * u); // smoothstep ramp
        });
      }
    FrameWriter out(args, names[variant], every);
    out.write(mesh, sim.dofs(), 0);
    const auto t0 = std::chrono::steady_clock::now();
    for (int f = 1; f <= frames; ++f) {
      sim.step();
      out.write(mesh, sim.dofs(), f);
    }
    const double ms = 1e3 * seconds_since(t0) / frames;
    double zmin = 1e300, zmax = -1e300, rmin = 1e300;
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      const double z = sim.position(v).z();
      if (on_rim[static_cast<std::size_t>(v)])
        rmin = std::min(rmin, z);
      else {
        zmin = std::min(zmin, z);
        zmax = std::max(zmax, z);
      }
    }
    const double zc = sim.position(centre).z();
    table.row({names[variant], bench::fmt(zc), bench::fmt(zmin), bench::fmt(zmax), bench::fmt(rmin),
               bench::fmt(ms, "%.2f"), bench::fmt(thesis_ms, "%.1f")});
    const std::string k = names[variant];
    res.set(k + "_centre_z", zc);
    res.set(k + "_cloth_z_min", zmin);
    res.set(k + "_cloth_z_max", zmax);
    res.set(k + "_rim_z_min", rmin);
    res.set(k + "_ms_per_frame", ms);
  }
  std::printf("Nylon frisbee, %d frames of %.2f s (red arcs held; rim rotated to %.0f degrees over %.1f s)\n",
              frames, dt, psi_max * 180 / std::numbers::pi, ramp);
  table.print();
  res.write();
  return 0;
}
