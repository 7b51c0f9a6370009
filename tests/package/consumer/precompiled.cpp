// Consumer of anydim::precompiled: a rod hanging from a pinned end under gravity, stepped by the
// library's compiled ImplicitEuler<connected_model_type<RodParts>>, and a 2D Curl-Flow interpolant
// of a discretely divergence-free MAC field through the library's PotentialSolver<2> and
// CurlFlow<2, 2>. The rod must sag (tip below its start) and stay finite; the Curl-Flow velocity
// must be finite and pointwise divergence-free (trace of its Jacobian at round-off). The
// instantiations come from the library (this TU declares them extern).
#include <anydim/mesh.hpp>
#include <anydim/precompiled.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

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

  // stream function sin(pi x) sin(pi y) on the unit box: zero on the walls, so no wall flux
  const Lattice<2> lat({16, 16}, 1.0 / 16);
  PotentialField<2> psi(lat);
  psi[0].for_each([&](const IVec<2>& i) {
    const Vec<2> x = psi[0].center(i);
    psi[0](i) = std::sin(std::numbers::pi * x[0]) * std::sin(std::numbers::pi * x[1]);
  });
  PotentialOptions<2> po;
  po.ghost = CurlFlow<2, 2>::ghost_layers;
  PotentialSolver<2> solver(lat, po);
  const CurlFlow<2, 2> cf(solver.solve(discrete_curl(psi)));
  double div = 0.0, speed = 0.0;
  for (int k = 1; k < 10; ++k) {
    const Vec<2> x(0.1 * k, 0.37 + 0.05 * k);
    div = std::max(div, std::abs(cf.jacobian(x).trace()));
    speed = std::max(speed, cf.velocity(x).norm());
  }
  std::printf("precompiled consumer: Curl-Flow max |u| = %.6e, max |div u| = %.3e\n", speed, div);
  const bool fluid_ok = std::isfinite(speed) && speed > 0.0 && div <= 1e-10 * speed * 16;
  return (std::isfinite(z) && z < 0.0 && fluid_ok) ? 0 : 1;
}
