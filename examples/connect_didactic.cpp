// Didactic scenes of the thesis's supplemental video (ch. 6, "Didactic Examples"): every connection
// type in isolation, simulated with and without its energy. One component is held, the other hangs
// from it under gravity through the connection only:
//   point  rod-rod, rod-shell, rod-solid, shell-shell, shell-solid, solid-solid  (ball joint when off)
//   curve  rod-shell (flap on a held rod), rod-solid (box on a held rod), shell-solid (fin on a box),
//          solid-solid (box on a box edge), shell-shell (fin at a non-manifold edge)  (hinge when off)
//   surface shell skin on a solid face (no energy: the skin just adds its membrane and bending)
// Printed per scene: the drop of a marker vertex of the free part after 2 s (off / on) and the
// per-frame time. Writes VTU frames (--frames N: every N-th frame, default 10; 0 disables) and
// results/connect_didactic.json.
//
//   ./examples/connect_didactic [--out DIR] [--quick] [--frames N]
// Why C++ and not scene files: the 12 scenes are one parametric family (held part, hanging part,
// shared simplex) generated in a loop, each run twice; as files they would be 12 near-copies.
#include "connect_common.hpp"

#include <functional>

using namespace anydim;
using namespace anydim::scenes;

namespace {

struct Didactic {
  std::string name;
  SimplicialComplex mesh;
  std::function<bool(const Vec3&)> held; // held vertices (positions pinned; rod angles too)
  Vec3 marker;                           // a vertex of the free part
  ConnectionType type;
};

const Material rod_mat = material("rod", 1e8, 1000, 1e-2, 5e-3);
const Material shell_mat = material("shell", 1e6, 200, 1e-2);
const Material solid_mat = material("solid", 1e5, 20);

SimplicialComplex rod(std::vector<Vec3> p, const Material& m = rod_mat) {
  return make_polyline_rod(p, false, gen(m));
}
SimplicialComplex sheet(double lx, double ly, int nx, int ny, const std::function<Vec3(const Vec3&)>& f,
                        const Material& m = shell_mat) {
  auto s = make_rectangle_shell(lx, ly, nx, ny, gen(m));
  transform_vertices(s, f);
  return s;
}
SimplicialComplex box(const Vec3& lo, const Vec3& hi, std::array<int, 3> n) {
  return make_box_solid(lo, hi, n, BoxSplit::six, gen(solid_mat));
}
void tag_rod_along(SimplicialComplex& c, const std::vector<Vec3>& p) {
  const int m = c.add_material(rod_mat);
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    c.tag<1>(Edge{vertex_at(c, p[i]), vertex_at(c, p[i + 1])}, m);
}

std::vector<Didactic> didactic_scenes() {
  std::vector<Didactic> out;
  const double L = 0.5;
  auto left = [](const Vec3& x) { return x.x() <= 1e-9; };
  auto corner = [](const Vec3& x) { return x.x() <= 1e-9 && x.y() <= 1e-9 && x.z() <= 1e-9; };
  { // rod-rod: a held rod and a second rod (another material) continuing it horizontally
    auto m = rod({{-L, 0, 0}, {-L / 2, 0, 0}, {0, 0, 0}});
    merge_into(m, rod({{0, 0, 0}, {L / 2, 0, 0}, {L, 0, 0}}, material("rod2", 1e8, 1000, 1e-2, 5e-3)), 1e-9);
    out.push_back({"point_rod_rod", m, left, {L, 0, 0}, ConnectionType::point});
  }
  { // rod-shell: a held vertical sheet, a rod sticking out of its centre
    auto m = sheet(L, L, 2, 2, [&](const Vec3& x) { return Vec3(0, x.x() - L / 2, x.y() - L / 2); });
    merge_into(m, rod({{0, 0, 0}, {L / 2, 0, 0}, {L, 0, 0}}), 1e-9);
    out.push_back({"point_rod_shell", m, left, {L, 0, 0}, ConnectionType::point});
  }
  { // rod-solid: a held box, a rod sticking out of the centre of its x = 0 face
    auto m = box({-L, -L / 2, -L / 2}, {0, L / 2, L / 2}, {2, 2, 2});
    merge_into(m, rod({{0, 0, 0}, {L / 2, 0, 0}, {L, 0, 0}}), 1e-9);
    out.push_back({"point_rod_solid", m, left, {L, 0, 0}, ConnectionType::point});
  }
  { // shell-shell: a held sheet and a second sheet touching it at a corner
    auto m = sheet(L, L, 2, 2, [&](const Vec3& x) { return Vec3(x.x() - L, x.y() - L, 0); });
    merge_into(m,
               sheet(
                   L, L, 2, 2, [&](const Vec3& x) { return Vec3(x.x(), x.y(), 0); },
                   material("shell2", 1e6, 200, 1e-2)),
               1e-9);
    out.push_back({"point_shell_shell", m, corner, {L, L, 0}, ConnectionType::point});
  }
  { // shell-solid: a held box and a sheet at its top corner
    auto m = box({-L, -L, -L}, {0, 0, 0}, {2, 2, 2});
    merge_into(m, sheet(L, L, 2, 2, [&](const Vec3& x) { return Vec3(x.x(), x.y(), 0); }), 1e-9);
    out.push_back({"point_shell_solid", m, corner, {L, L, 0}, ConnectionType::point});
  }
  { // solid-solid: two boxes sharing a corner
    auto m = box({-L, -L, -L}, {0, 0, 0}, {1, 1, 1});
    merge_into(m, box({0, 0, 0}, {L, L, L}, {1, 1, 1}), 1e-9);
    out.push_back({"point_solid_solid", m, corner, {L, L, L}, ConnectionType::point});
  }
  { // rod-shell curve: a held rod along the edge of a horizontal flap
    auto m = sheet(L, L / 2, 2, 1, [](const Vec3& x) { return x; });
    tag_rod_along(m, {{0, 0, 0}, {L / 2, 0, 0}, {L, 0, 0}});
    out.push_back({"curve_rod_shell",
                   m,
                   [](const Vec3& x) { return std::abs(x.y()) < 1e-9; },
                   {L, L / 2, 0},
                   ConnectionType::curve});
  }
  { // rod-solid curve: a held rod along an edge of a box sticking out horizontally
    auto m = box({0, 0, -L / 4}, {L, L / 2, 0}, {2, 2, 1});
    tag_rod_along(m, {{0, 0, 0}, {L / 2, 0, 0}, {L, 0, 0}});
    out.push_back({"curve_rod_solid",
                   m,
                   [](const Vec3& x) { return std::abs(x.y()) < 1e-9 && std::abs(x.z()) < 1e-9; },
                   {L, L / 2, 0},
                   ConnectionType::curve});
  }
  { // shell-solid curve: a held box with a fin standing on its top face (on a surface curve)
    auto m = box({0, -L / 2, -L / 2}, {L, L / 2, 0}, {2, 2, 1});
    // the fin leans (slope 0.3) so that gravity has a lever arm about the hinge
    merge_into(m, sheet(L, L / 2, 2, 1, [](const Vec3& x) { return Vec3(x.x(), 0.3 * x.y(), x.y()); }), 1e-9);
    out.push_back({"curve_shell_solid",
                   m,
                   [](const Vec3& x) { return x.z() <= 1e-9; },
                   {L, 0.15 * L, L / 2},
                   ConnectionType::curve});
  }
  { // solid-solid curve: a held box and a second box sharing one of its edges
    auto m = box({-L, -L, -L / 2}, {0, 0, 0}, {1, 1, 1});
    merge_into(m, box({0, 0, -L / 2}, {L, L, 0}, {1, 1, 1}), 1e-9);
    out.push_back({"curve_solid_solid",
                   m,
                   [](const Vec3& x) { return x.x() <= 1e-9 && x.y() <= 1e-9; },
                   {L, L, 0},
                   ConnectionType::curve});
  }
  { // shell-shell curve: a held plane (two sheets) and a fin at their common edge (non-manifold)
    auto m = sheet(L, L, 2, 2, [&](const Vec3& x) { return Vec3(x.x(), x.y() - L, 0); });
    merge_into(m, sheet(L, L, 2, 2, [&](const Vec3& x) { return Vec3(x.x(), x.y(), 0); }), 1e-9);
    merge_into(m,
               sheet(
                   L, L / 2, 2, 1, [&](const Vec3& x) { return Vec3(x.x(), 0.3 * x.y(), x.y()); },
                   material("fin", 1e6, 200, 1e-2)),
               1e-9);
    out.push_back({"curve_shell_shell",
                   m,
                   [](const Vec3& x) { return std::abs(x.z()) < 1e-9; },
                   {L, 0.15 * L, L / 2},
                   ConnectionType::curve});
  }
  { // surface: a stiff skin on the top face of a cantilevered box (no energy: compare with / without skin)
    auto m = box({0, -L / 4, -L / 8}, {2 * L, L / 4, 0}, {4, 1, 1});
    out.push_back({"surface_shell_solid", m, left, {2 * L, L / 4, 0}, ConnectionType::surface});
  }
  return out;
}

/// Adds the skin (top-face triangles tagged as a stiff shell) for the surface scene.
void add_skin(SimplicialComplex& m) {
  const int s = m.add_material(material("skin", 3e7, 200, 2e-3));
  for (int f : boundary_faces<3>(m)) {
    bool top = true;
    for (int v : m.simplex<2>(f))
      top = top && std::abs(m.position(v).z()) < 1e-9;
    if (top) m.tag<2>(f, s);
  }
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "connect_didactic");
  int every = 10;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--frames") every = std::atoi(args.rest[i + 1].c_str());
  bench::Results res(args);
  const double dt = 0.02, duration = args.quick ? 0.6 : 2.0;
  const int frames = static_cast<int>(duration / dt + 0.5);
  bench::Table table(
      {"scene", "type", "connections", "drop off [m]", "drop on [m]", "ms/frame off", "ms/frame on"});
  for (auto& sc : didactic_scenes()) {
    double drop[2] = {0, 0}, ms[2] = {0, 0};
    int count = 0;
    for (int on = 0; on < 2; ++on) {
      SimplicialComplex mesh = sc.mesh;
      if (sc.type == ConnectionType::surface && on) add_skin(mesh);
      ConnectionList list = classify_connections(mesh);
      for (auto& c : list.connections) {
        c.settings.twist = c.settings.bending = on != 0;
        c.settings.twist_stiffness = c.settings.bending_stiffness = 20.0;
        c.settings.curve_stiffness = 200.0;
      }
      count = static_cast<int>(list.connections.size());
      auto cm = build_connected_model(mesh, list);
      IntegratorOptions o;
      o.dt = dt;
      o.mass_damping = 1.0;
      ImplicitEuler sim(cm.model, o);
      for (int v = 0; v < mesh.vertex_count(); ++v)
        if (sc.held(mesh.position(v))) sim.pin_vertex(v);
      for (int e = 0; e < mesh.count<1>(); ++e) {
        const int r = cm.scene.rod_edge_of[static_cast<std::size_t>(e)];
        const auto& s = mesh.simplex<1>(e);
        if (r >= 0 && sc.held(mesh.position(s[0])) && sc.held(mesh.position(s[1]))) sim.pin_angle(r);
      }
      const int marker = vertex_at(mesh, sc.marker);
      if (marker < 0) raise<input_error>("connect_didactic: scene ", sc.name, " has no vertex at its marker");
      FrameWriter out(args, sc.name + (on ? "_on" : "_off"), every);
      out.write(mesh, sim.dofs(), 0);
      const auto t0 = std::chrono::steady_clock::now();
      for (int f = 1; f <= frames; ++f) {
        sim.step();
        out.write(mesh, sim.dofs(), f);
      }
      ms[on] = 1e3 * seconds_since(t0) / frames;
      drop[on] = sc.marker.z() - sim.position(marker).z();
    }
    table.row({sc.name, connection_type_name(sc.type), std::to_string(count), bench::fmt(drop[0]),
               bench::fmt(drop[1]), bench::fmt(ms[0], "%.3f"), bench::fmt(ms[1], "%.3f")});
    res.set(sc.name + "_drop_off", drop[0]);
    res.set(sc.name + "_drop_on", drop[1]);
    res.set(sc.name + "_ms_per_frame_on", ms[1]);
  }
  std::printf(
      "Didactic connection scenes (%d frames of %.3f s; marker drop after %.1f s; off: ball joint / hinge)\n",
      frames, dt, duration);
  table.print();
  res.write();
  return 0;
}
