// Compile-cost consumer TU: a full 3D smoke simulation (fluid/smoke_solver.hpp: sources, buoyancy,
// cut-cell projection, extrapolation, particle and semi-Lagrangian advection) whose particles are
// advected through SolidCurlFlowInterpolation<3, 2> -- Curl-Flow with the exact boundary of a sphere
// obstacle given as its triangle mesh (fluid/solid_curlflow_interpolation.hpp,
// curlflow/solid_ramp.hpp). The scene of bench/bench_smoke_step.cpp at a toy resolution: upward
// inflow through the bottom wall, open top, a smoke source and particle emitter below the sphere.
// What a user's "smoke past an obstacle" TU pays: the solver, the projection solvers, the potential
// reconstruction, the solid ramp and its closest-point structure.
#include <anydim/fluid.hpp>
#include <anydim/fluid/solid_curlflow_interpolation.hpp>
#include <anydim/mesh/generate.hpp>
// With anydim::precompiled (run --precompiled) the solvers and interpolants come from the library.
#if defined(ANYDIM_PRECOMPILED) && __has_include(<anydim/precompiled/fluid.hpp>)
#include <anydim/precompiled/fluid.hpp>
#endif

#include <cstdio>
#include <utility>
#include <vector>

namespace {
using namespace anydim;

const Vec3 sphere_centre(0.5, 0.5, 0.55);
constexpr double sphere_radius = 0.18;

/// The obstacle's surface for the exact boundary: an icosphere (2 subdivisions, 320 triangles).
SolidBoundary<3> sphere_surface() {
  const SimplicialComplex m = make_sphere_shell(sphere_radius, 2);
  std::vector<Vec3> x;
  std::vector<SolidBoundary<3>::Simplex> t;
  for (const auto& p : m.positions())
    x.push_back(p + sphere_centre);
  for (const auto& f : m.simplices<2>())
    t.push_back({f[0], f[1], f[2]});
  return SolidBoundary<3>(std::move(x), std::move(t));
}

SmokeConfig<3> plume(int n) {
  SmokeConfig<3> cfg{Lattice<3>({n, n, n}, 1.0 / n)};
  cfg.walls.set(2, 0, WallType::inflow);
  cfg.wall_velocity[2][0] = 1.0;
  cfg.walls.set(2, 1, WallType::open);
  cfg.buoyancy.alpha = 0.1;
  cfg.buoyancy.beta = 1.0;
  const Vec3 lo(0.4, 0.4, 0.2), hi(0.6, 0.6, 0.32);
  cfg.sources.push_back({lo, hi, 1.0, 1.0, {}});
  cfg.emitters.emplace_back(lo, hi, 2.0e4, 5);
  return cfg;
}
} // namespace

int main() {
  const int n = 16;
  const SmokeConfig<3> cfg = plume(n);
  SmokeSolver<3> sim(cfg, Sphere<3>(sphere_centre, sphere_radius));
  SolidCurlFlowInterpolation<3, 2> exact(cfg.lattice, cfg.walls, sphere_surface());
  double max_div = 0;
  const int steps = 4;
  for (int k = 0; k < steps; ++k) {
    const auto r = sim.step(1.0 / 32, exact);
    max_div = std::max(max_div, r.projection.max_divergence);
  }
  std::printf(
      "smoke_solid_curlflow: %d steps on %d^3, %zu particles, %lld halted at the sphere, max div %.2e\n",
      steps, n, sim.particles().size(), static_cast<long long>(sim.collisions().halted), max_div);
  return sim.particles().size() > 0 ? 0 : 1;
}
