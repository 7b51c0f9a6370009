// Compile-cost consumer TU: one rod + shell scene (a rod standing on a plate, joined by the automatic
// point connection) and 10 implicit Euler steps -- what a user's solver TU with one scene pays.
#include <anydim/connect.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>
// With anydim::precompiled (run --precompiled) the integrator and builder come from the library.
#if defined(ANYDIM_PRECOMPILED) && __has_include(<anydim/precompiled/elastic.hpp>)
#include <anydim/precompiled/elastic.hpp>
#endif

#include <cstdio>

int main() {
  using namespace anydim;
  Material m;
  m.young = 1e7;
  m.density = 1000;
  m.thickness = 5e-3;
  m.rod_radii = {4e-3, 4e-3};
  SimplicialComplex mesh = make_rectangle_shell(0.3, 0.3, 6, 6, {m, true});
  transform_vertices(mesh, [](const Vec3& x) { return Vec3(x - Vec3(0.15, 0.15, 0)); });
  merge_into(mesh, make_polyline_rod({Vec3(0, 0, 0), Vec3(0, 0, 0.1), Vec3(0, 0, 0.2)}, false, {m, true}),
             1e-9);
  auto cm = build_connected_model<ModelParts<RodStretch, StVK<2>, none>>(mesh);
  IntegratorOptions o;
  o.dt = 0.01;
  ImplicitEuler sim(cm.model, o);
  for (int v = 0; v < mesh.vertex_count(); ++v)
    if (mesh.position(v).z() == 0.0 && mesh.position(v).norm() > 0.14) sim.pin_vertex(v);
  int newton = 0;
  for (int s = 0; s < 10; ++s)
    newton += sim.step().newton.iterations;
  std::printf("rod_shell_scene: %d Newton iterations, tip z %.6f\n", newton,
              sim.dofs()[3 * (mesh.vertex_count() - 1) + 2]);
  return newton > 0 ? 0 : 1;
}
