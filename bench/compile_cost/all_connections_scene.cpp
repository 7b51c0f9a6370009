// Compile-cost consumer TU: rods, shells and solids on ONE tagged mesh, connected by the automatic
// classification with the default `build_connected_model(mesh)` (MixedParts: every model part and
// therefore every connection kind's PointConnection / CurveConnection term is instantiated), then a
// few ImplicitEuler steps. What a user's "general scene" TU pays: the whole elastic + connect +
// integrate stack with nothing compiled out.
//
// The scene (after tests/connect/test_joints.cpp's mixed scene, plus shell-shell point and curve):
//   box1 [0,1]^3 (solid)        + fin on its top face (shell-solid curve)
//                               + rod along its bottom edge y = z = 0 (rod-solid curve)
//                               + rod at its corner (0,1,0) with a branch (rod-solid point, rod-rod junction)
//                               + skin on its x = 0 face (shell-solid surface)
//                               + box2 at its corner (1,0,0) (solid-solid point)
//   sheet1 at z = 1 on box1's corner (1,1,1) (shell-solid point)
//                               + rod along its y = 1.6 edge (rod-shell curve)
//                               + rod at its far corner (rod-shell point)
//   sheetA touching sheet1 at the corner (1.6,1,1) (shell-shell point), sheetB continuing sheetA
//   across y = 0.4 and a fin on that common edge (non-manifold: shell-shell curves)
//   box3 / box4 sharing an edge, off to the side (solid-solid curve)
// Box1's and box3's vertices are held; everything else hangs from them through the connections.
#include <anydim/connect.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>
// With anydim::precompiled (run --precompiled) the integrator and builder come from the library.
#if defined(ANYDIM_PRECOMPILED) && __has_include(<anydim/precompiled/elastic.hpp>)
#include <anydim/precompiled/elastic.hpp>
#endif

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace {
using namespace anydim;

Material material(double young, double density, double thickness = 1e-2, double radius = 5e-3) {
  Material m;
  m.young = young;
  m.density = density;
  m.thickness = thickness;
  m.rod_radii = {radius, radius};
  return m;
}
GenerateOptions gen(const Material& m) {
  return {m, true};
}

int vertex_at(const SimplicialComplex& c, const Vec3& x) {
  for (int v = 0; v < c.vertex_count(); ++v)
    if ((c.position(v) - x).norm() < 1e-9) return v;
  throw std::runtime_error("all_connections_scene: no vertex at the expected position");
}

/// A rectangle shell of lx x ly (nx x ny cells) mapped by f.
template <class F>
SimplicialComplex sheet(double lx, double ly, int nx, int ny, F&& f, const Material& m) {
  auto s = make_rectangle_shell(lx, ly, nx, ny, gen(m));
  transform_vertices(s, f);
  return s;
}

SimplicialComplex make_scene(std::vector<int>& held) {
  const Material rod = material(1e7, 1000), shell = material(1e6, 100), solid = material(1e5, 100);
  SimplicialComplex mesh = make_box_solid(Vec3::Zero(), Vec3::Ones(), {2, 2, 2}, BoxSplit::six, gen(solid));
  for (int v = 0; v < mesh.vertex_count(); ++v)
    held.push_back(v);
  merge_into(mesh,
             sheet(
                 1, 0.5, 2, 1, [](const Vec3& x) { return Vec3(x.x(), 0.5, 1.0 + x.y()); }, shell),
             1e-9);
  merge_into(mesh, make_polyline_rod({{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}}, false, gen(rod)), 1e-9);
  merge_into(mesh, make_polyline_rod({{0, 1, 0}, {-0.3, 1.3, -0.3}, {-0.6, 1.5, -0.5}}, false, gen(rod)),
             1e-9);
  merge_into(mesh, make_polyline_rod({{-0.3, 1.3, -0.3}, {-0.3, 1.6, 0.0}}, false, gen(rod)), 1e-9);
  merge_into(mesh,
             sheet(
                 0.6, 0.6, 2, 2, [](const Vec3& x) { return Vec3(1.0 + x.x(), 1.0 + x.y(), 1.0); }, shell),
             1e-9);
  merge_into(mesh, make_polyline_rod({{1.6, 1.6, 1.0}, {1.9, 1.9, 1.2}}, false, gen(rod)), 1e-9);
  {
    const int m = mesh.add_material(rod);
    mesh.tag<1>(Edge{vertex_at(mesh, Vec3(1.0, 1.6, 1.0)), vertex_at(mesh, Vec3(1.3, 1.6, 1.0))}, m);
    mesh.tag<1>(Edge{vertex_at(mesh, Vec3(1.3, 1.6, 1.0)), vertex_at(mesh, Vec3(1.6, 1.6, 1.0))}, m);
  }
  merge_into(mesh, make_box_solid(Vec3(1, -1, -1), Vec3(2, 0, 0), {1, 1, 1}, BoxSplit::six, gen(solid)),
             1e-9);
  {
    // skin: the triangles of box1's x = 0 face, tagged as a shell
    const int m = mesh.add_material(shell);
    for (int f : boundary_faces<3>(mesh)) {
      bool on_face = true;
      for (int v : mesh.simplex<2>(f))
        if (std::abs(mesh.position(v).x()) > 1e-12 || mesh.position(v).y() > 1.0 + 1e-12 ||
            mesh.position(v).z() > 1.0 + 1e-12)
          on_face = false;
      if (on_face) mesh.tag<2>(f, m);
    }
  }
  // sheetA at sheet1's corner, sheetB across y = 0.4 and a leaning fin on the common edge
  merge_into(mesh,
             sheet(
                 0.6, 0.6, 2, 2, [](const Vec3& x) { return Vec3(1.6 + x.x(), 0.4 + x.y(), 1.0); }, shell),
             1e-9);
  merge_into(mesh,
             sheet(
                 0.6, 0.6, 2, 2, [](const Vec3& x) { return Vec3(1.6 + x.x(), -0.2 + x.y(), 1.0); }, shell),
             1e-9);
  merge_into(mesh,
             sheet(
                 0.6, 0.3, 2, 1,
                 [](const Vec3& x) { return Vec3(1.6 + x.x(), 0.4 + 0.3 * x.y(), 1.0 + x.y()); }, shell),
             1e-9);
  // box3 (held) and box4 sharing its edge x = 4, z = 0
  const int before = mesh.vertex_count();
  merge_into(mesh, make_box_solid(Vec3(3, 0, 0), Vec3(4, 1, 1), {1, 1, 1}, BoxSplit::six, gen(solid)), 1e-9);
  for (int v = before; v < mesh.vertex_count(); ++v)
    held.push_back(v);
  merge_into(mesh, make_box_solid(Vec3(4, 0, -1), Vec3(5, 1, 0), {1, 1, 1}, BoxSplit::six, gen(solid)), 1e-9);
  return mesh;
}
} // namespace

int main() {
  std::vector<int> held;
  const SimplicialComplex mesh = make_scene(held);
  auto cm = build_connected_model(mesh);
  IntegratorOptions o;
  o.dt = 0.01;
  o.mass_damping = 1.0;
  ImplicitEuler sim(cm.model, o);
  for (int v : held)
    sim.pin_vertex(v);
  int newton = 0;
  const int steps = 5;
  for (int s = 0; s < steps; ++s)
    newton += sim.step().newton.iterations;
  const auto& list = cm.connections;
  std::printf("all_connections_scene: %zu connections (%d point, %d curve, %d surface), %zu stencils, "
              "%d Newton iterations in %d steps\n",
              list.connections.size(), list.count(ConnectionType::point), list.count(ConnectionType::curve),
              list.count(ConnectionType::surface), cm.connection_stencils(), newton, steps);
  return newton > 0 ? 0 : 1;
}
