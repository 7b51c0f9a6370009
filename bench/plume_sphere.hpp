#pragma once
// The plume benchmarks' solid sphere as its original triangle surface (for Curl-Flow's exact
// boundary): an icosphere of 4 subdivisions (5120 triangles), radius 0.18, centred at
// (0.5, 0.5, 0.55) of the unit box. Shared by bench_smoke_step and bench_closest_point.
#include <anydim/curlflow/solid_boundary.hpp>
#include <anydim/mesh/generate.hpp>

#include <utility>
#include <vector>

namespace anydim::bench {

inline SolidBoundary<3> plume_sphere_surface() {
  const SimplicialComplex m = make_sphere_shell(0.18, 4);
  std::vector<Vec3> x;
  std::vector<SolidBoundary<3>::Simplex> t;
  for (const auto& p : m.positions())
    x.push_back(p + Vec3(0.5, 0.5, 0.55));
  for (const auto& f : m.simplices<2>())
    t.push_back({f[0], f[1], f[2]});
  return SolidBoundary<3>(std::move(x), std::move(t));
}

} // namespace anydim::bench
