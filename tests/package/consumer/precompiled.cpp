// Consumer of anydim::precompiled: a rod hanging from a pinned end under gravity, stepped by the
// library's compiled ImplicitEuler<connected_model_type<RodParts>>. The rod must sag (tip below its
// start) and stay finite; the instantiation comes from the library (this TU declares it extern).
#include <anydim/mesh.hpp>
#include <anydim/precompiled.hpp>

#include <cmath>
#include <cstdio>

#ifndef ANYDIM_PRECOMPILED
#error "linking anydim::precompiled defines ANYDIM_PRECOMPILED"
#endif

int main() {
  using namespace anydim;
  Material m;
  m.young = 1e7;
  m.density = 1000;
  m.rod_radii = {5e-3, 5e-3};
  const SimplicialComplex rod =
      make_polyline_rod({Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.2, 0, 0)}, false, {m, true});
  auto cm = build_connected_model<RodParts>(rod);
  IntegratorOptions o;
  o.dt = 0.01;
  ImplicitEuler sim(cm.model, o);
  sim.pin_vertex(0);
  sim.pin_angle(0);
  for (int s = 0; s < 5; ++s)
    sim.step();
  const double z = sim.position(2).z();
  std::printf("precompiled consumer: tip z after 5 steps = %.6e\n", z);
  return (std::isfinite(z) && z < 0.0) ? 0 : 1;
}
