// Compile-cost consumer TU: one rod + shell scene (a rod standing on a plate, joined by the automatic
// point connection) and 10 implicit Euler steps -- what a user's solver TU with one scene pays.
// Header-only, the model holds the one connection kind this mesh has (a rod vertex inside a shell:
// PointKind<ShellInteriorSide, RodVertexSide>, "skip what a scene doesn't need"); a mesh with another
// kind would be an input_error naming it. With anydim::precompiled the standard model (every rod and
// shell kind) comes compiled from the library. rod_shell_all_kinds.cpp is this TU header-only with
// the default kinds (all 11 a rod + shell mesh can produce).
#include <anydim/connect.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>
// With anydim::precompiled (run --precompiled) the integrator and builder come from the library.
#if defined(ANYDIM_PRECOMPILED) && __has_include(<anydim/precompiled/elastic.hpp>)
#include <anydim/precompiled/elastic.hpp>
#endif

#include <cstdio>

#if defined(ANYDIM_PRECOMPILED) || defined(ANYDIM_CC_ALL_KINDS)
using SceneKinds =
    anydim::connection_kinds_for<anydim::ModelParts<anydim::RodStretch, anydim::StVK<2>, anydim::none>>;
#else
using SceneKinds =
    anydim::ConnectionKinds<anydim::PointKind<anydim::ShellInteriorSide, anydim::RodVertexSide>>;
#endif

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
  auto cm = build_connected_model<ModelParts<RodStretch, StVK<2>, none>, IncrementalI, SceneKinds>(mesh);
  IntegratorOptions o;
  o.dt = 0.01;
  ImplicitEuler sim(cm.model, o);
  for (int v = 0; v < mesh.vertex_count(); ++v)
    if (mesh.position(v).z() == 0.0 && mesh.position(v).norm() > 0.14) sim.pin_vertex(v);
  int newton = 0;
  for (int s = 0; s < 10; ++s)
    newton += sim.step().newton.iterations;
  std::printf("rod_shell_scene: %zu connection stencils, %d Newton iterations, tip z %.6f\n",
              cm.connection_stencils(), newton, sim.dofs()[3 * (mesh.vertex_count() - 1) + 2]);
  return newton > 0 ? 0 : 1;
}
