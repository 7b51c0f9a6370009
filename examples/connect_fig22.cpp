// The object of thesis Fig. 2.2: one conforming simplicial mesh decorated with many connection
// types -- rod-solid (P and C), shell-solid (P, C and S), solid-solid (P and C), rod-shell (P and C),
// rod-rod (P, a junction) -- resting on the ground, with the tetrahedron at its right end scripted
// to rotate about the x axis ("the tetrahedron on the right end is scripted to rotate, leading the
// entire shape to rotate, bounce, and deform elastically", §6). The classification is automatic;
// the program prints the connection list and counts, runs the scene with and without the
// connection energies (without them every joint is a ball joint or hinge: the rotation is not
// transmitted), and reports how far the main box turned and the per-frame time.
//
//   ./examples/connect_fig22 [--out DIR] [--quick] [--frames N]
#include "connect_common.hpp"

#include <cmath>
#include <numbers>

using namespace anydim;
using namespace anydim::scenes;

namespace {

struct Fig22 {
  SimplicialComplex mesh;
  std::vector<int> tet; // the scripted tet's vertices
  std::vector<int> box; // the main box's vertices
  Vec3 axis_point;      // on the tet's rotation axis (x)
};

void tag_rod_along(SimplicialComplex& c, const std::vector<Vec3>& p, const Material& m) {
  const int id = c.add_material(m);
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    c.tag<1>(Edge{vertex_at(c, p[i]), vertex_at(c, p[i + 1])}, id);
}

Fig22 make_fig22() {
  // The rotation reaches the box only if the chain tet -> rod-solid joint -> rod -> rod-solid joint ->
  // box can carry the torque that rolls the box over its bottom edge, m g (width / 2) ~ 8 kg x 9.81 x
  // 0.25 ~ 20 N m. A rod of E = 1e8 Pa and radius 6 mm (GJ / l ~ 0.4 J/rad^2 per DER joint) with
  // 5 J/rad^2 joints wound up by 7.5 rad in 2.4 s still delivered only ~2.5 N m: the box never
  // moved. The driveshaft rod (steel-like, E = 2e11 Pa, radius 1 cm: GJ / l ~ 6e3 J/rad^2) and its
  // two rod-solid joints (drive_stiffness) now transmit the scripted rotation with a lag of a few
  // degrees; the other rods keep the soft material.
  const Material solid = material("solid", 2e5, 50), shell = material("shell", 1e6, 200, 1e-2),
                 rod = material("rod", 1e8, 1000, 1e-2, 6e-3),
                 drive = material("drive", 2e11, 1000, 1e-2, 1e-2);
  Fig22 f;
  SimplicialComplex& m = f.mesh;
  m = make_box_solid(Vec3(0, 0, 0), Vec3(1, 0.5, 0.5), {4, 2, 2}, BoxSplit::six, gen(solid));
  for (int v = 0; v < m.vertex_count(); ++v)
    f.box.push_back(v);
  // shell-solid S: a skin on the front face y = 0
  {
    const int s = m.add_material(material("skin", 1e6, 200, 5e-3));
    for (int t : boundary_faces<3>(m)) {
      bool front = true;
      for (int v : m.simplex<2>(t))
        front = front && std::abs(m.position(v).y()) < 1e-9;
      if (front) m.tag<2>(t, s);
    }
  }
  // shell-solid C: a fin standing on the top face along y = 0.25
  {
    auto fin = make_rectangle_shell(0.5, 0.25, 2, 1, gen(shell));
    transform_vertices(fin, [](const Vec3& x) { return Vec3(x.x(), 0.25, 0.5 + x.y()); });
    merge_into(m, fin, 1e-9);
  }
  // rod-solid C: a rod along the box's back bottom edge
  tag_rod_along(m, {{0, 0.5, 0}, {0.25, 0.5, 0}, {0.5, 0.5, 0}, {0.75, 0.5, 0}, {1, 0.5, 0}}, rod);
  // solid-solid P: a small box on the top back left corner; solid-solid C: one on the left edge
  merge_into(m,
             make_box_solid(Vec3(-0.25, 0.5, 0.5), Vec3(0, 0.75, 0.75), {1, 1, 1}, BoxSplit::six, gen(solid)),
             1e-9);
  merge_into(m, make_box_solid(Vec3(-0.25, -0.25, 0), Vec3(0, 0, 0.25), {1, 1, 1}, BoxSplit::six, gen(solid)),
             1e-9);
  // shell-solid P: a sheet at the top front right corner, with rod-shell C along its far edge and a
  // rod-shell P antenna (a rod junction, rod-rod P, half way up)
  {
    auto sheet = make_rectangle_shell(0.3, 0.3, 2, 2, gen(shell));
    transform_vertices(sheet, [](const Vec3& x) { return Vec3(1.0 + x.x(), -x.y(), 0.5 + 0.5 * x.y()); });
    merge_into(m, sheet, 1e-9);
    tag_rod_along(m, {{1.0, -0.3, 0.65}, {1.15, -0.3, 0.65}, {1.3, -0.3, 0.65}}, rod);
    merge_into(m, make_polyline_rod({{1.3, 0.0, 0.5}, {1.4, 0.0, 0.7}, {1.5, 0.0, 0.9}}, false, gen(rod)),
               1e-9);
    merge_into(m, make_polyline_rod({{1.4, 0.0, 0.7}, {1.5, 0.1, 0.75}}, false, gen(rod)), 1e-9);
  }
  // rod-solid P at both ends: a rod from the right face's centre to the scripted tet
  f.axis_point = Vec3(1.4, 0.25, 0.25);
  merge_into(m, make_polyline_rod({{1.0, 0.25, 0.25}, {1.2, 0.25, 0.25}, f.axis_point}, false, gen(drive)),
             1e-9);
  {
    SimplicialComplex tet;
    tet.add_material(solid);
    const Vec3 p = f.axis_point;
    tet.add_vertex(p);
    tet.add_vertex(p + Vec3(0.2, 0.12, 0.0));
    tet.add_vertex(p + Vec3(0.2, -0.06, 0.1));
    tet.add_vertex(p + Vec3(0.2, -0.06, -0.1));
    Tet t{0, 1, 2, 3};
    Eigen::Matrix3d E;
    for (int a = 0; a < 3; ++a)
      E.col(a) = tet.position(t[static_cast<std::size_t>(a) + 1]) - tet.position(0);
    if (E.determinant() < 0) std::swap(t[2], t[3]);
    tet.tag<3>(tet.add<3>(t), 0);
    const auto map = merge_into(m, tet, 1e-9);
    f.tet.assign(map.begin(), map.end());
  }
  return f;
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "connect_fig22");
  int every = 10;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--frames") every = std::atoi(args.rest[i + 1].c_str());
  bench::Results res(args);
  const Fig22 scene = make_fig22();
  const SimplicialComplex& mesh = scene.mesh;
  const ConnectionList classified = classify_connections(mesh);
  std::printf("Fig. 2.2 object: %d vertices, %d rod edges, %d shell faces, %d tets, %zu components\n%s",
              mesh.vertex_count(), static_cast<int>(mesh.tagged<1>().size()),
              static_cast<int>(mesh.tagged<2>().size()), static_cast<int>(mesh.tagged<3>().size()),
              classified.components.list.size(), classified.describe().c_str());
  for (const char* pair : {"rod-rod", "rod-shell", "rod-solid", "shell-shell", "shell-solid", "solid-solid"})
    for (ConnectionType t : {ConnectionType::point, ConnectionType::curve, ConnectionType::surface}) {
      const int n = classified.count(t, pair);
      if (n > 0) res.set(std::string("count_") + pair + "_" + connection_type_name(t), n);
    }
  const int frames = args.quick ? 100 : 400;
  const int drive_box = vertex_at(mesh, Vec3(1.0, 0.25, 0.25)), drive_tet = vertex_at(mesh, scene.axis_point);
  const double drive_stiffness = 2e3;               // J/rad^2: the shaft's own GJ / l order
  const double dt = 0.01, omega = std::numbers::pi; // half a turn per second
  bench::Table table({"energies", "stencils", "box roll [deg]", "tet turn [deg]", "roll / turn", "ms/frame"});
  std::vector<std::vector<double>> series(2);
  for (int on = 1; on >= 0; --on) {
    ConnectionList list = classified;
    for (auto& c : list.connections) {
      c.settings.twist = c.settings.bending = on != 0;
      if (!list.pair_name(c).starts_with("rod-rod"))
        c.settings.twist_stiffness = c.settings.bending_stiffness = 5.0;
      c.settings.curve_stiffness = 50.0;
    }
    // the two point joints of the driveshaft (at the box's right face centre and at the tet)
    for (auto& c : list.connections)
      if (c.type == ConnectionType::point && list.pair_name(c) == "rod-solid" &&
          (c.vertices.front() == drive_box || c.vertices.front() == drive_tet))
        c.settings.twist_stiffness = c.settings.bending_stiffness = drive_stiffness;
    auto cm = build_connected_model(mesh, list);
    IntegratorOptions o;
    o.dt = dt;
    o.mass_damping = 0.5;
    o.ground = GroundPlane{};
    o.ground->stiffness = 1e4;
    ImplicitEuler sim(cm.model, o);
    for (int v : scene.tet) {
      const Vec3 x0 = mesh.position(v), p = scene.axis_point;
      sim.script_vertex(
          v, [=](double t) { return Vec3(p + Eigen::AngleAxisd(omega * t, Vec3::UnitX()) * (x0 - p)); });
    }
    FrameWriter out(args, on ? "energies_on" : "energies_off", every);
    out.write(mesh, sim.dofs(), 0);
    // the main box's roll: the angle of its left face's diagonal about x
    const int a = vertex_at(mesh, Vec3(0, 0, 0)), b = vertex_at(mesh, Vec3(0, 0.5, 0.5));
    auto roll = [&] {
      const Vec3 d = sim.position(b) - sim.position(a);
      return std::atan2(d.z(), d.y());
    };
    const double roll0 = roll();
    double unwrapped = 0, last = roll0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int f = 1; f <= frames; ++f) {
      sim.step();
      const double r = roll();
      unwrapped += wrap_angle(r - last);
      last = r;
      if (f % 25 == 0) series[static_cast<std::size_t>(on)].push_back(unwrapped);
      out.write(mesh, sim.dofs(), f);
    }
    const double ms = 1e3 * seconds_since(t0) / frames;
    table.row({on ? "on" : "off", std::to_string(cm.connection_stencils()),
               bench::fmt(unwrapped * 180 / std::numbers::pi),
               bench::fmt(omega * frames * dt * 180 / std::numbers::pi),
               bench::fmt(unwrapped / (omega * frames * dt), "%.3f"), bench::fmt(ms, "%.2f")});
    res.set(std::string(on ? "on" : "off") + "_box_roll_deg", unwrapped * 180 / std::numbers::pi);
    res.set(std::string(on ? "on" : "off") + "_ms_per_frame", ms);
  }
  bench::Table st(
      {"t [s]", "scripted tet angle [deg]", "box roll, energies on [deg]", "box roll, off [deg]"});
  for (std::size_t k = 0; k < series[1].size(); ++k) {
    const double t = 25.0 * static_cast<double>(k + 1) * dt;
    st.row({bench::fmt(t, "%.2f"), bench::fmt(omega * t * 180 / std::numbers::pi, "%.1f"),
            bench::fmt(series[1][k] * 180 / std::numbers::pi, "%.1f"),
            bench::fmt(series[0][k] * 180 / std::numbers::pi, "%.1f")});
  }
  std::printf("Transmitted rotation: the main box's roll about x against the scripted tet's angle\n");
  st.print();
  table.print();
  res.write();
  return 0;
}
