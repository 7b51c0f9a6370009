// Cost of one ramp-zone closest-point query on a solid mesh (curlflow/solid_boundary.hpp,
// SolidProximity; thesis §12.3.2: "closest points from an AABB tree"), the work that makes Curl-Flow's
// exact solid boundaries expensive in particle advection: our sparse bucket grid at several
// sub-bucket counts k (lists per cell / k^3 sub-cell) against CGAL's AABB tree (ProximityBackend::
// cgal_aabb, when the build has CGAL), on the 5120-triangle icosphere of bench_smoke_step (radius
// 0.18 in the unit box) with d0 = h. Queries: uniform random points of the shell | |x - c| - R | < h,
// i.e. the particles that pay for the ramp. Error column: max |d - d_brute| + |cp - cp_brute| over a
// subset against a brute-force search over every triangle (0 = the same closest point).
// Sizes: 64^3 and 128^3 lattices (--quick: 64^3 only). Single thread (per-query cost).
#include <anydim/curlflow/solid_boundary.hpp>
#include <anydim/mesh/generate.hpp>

#include "harness.hpp"
#include "plume_sphere.hpp"

#include <chrono>
#include <random>

using namespace anydim;

namespace {

std::vector<Vec3> shell_points(double h, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> G(0.0, 1.0);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Vec3> p;
  for (int k = 0; k < count; ++k) {
    const Vec3 dir = Vec3(G(rng), G(rng), G(rng)).normalized();
    p.push_back(Vec3(0.5, 0.5, 0.55) + (0.18 + U(rng) * h) * dir);
  }
  return p;
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_closest_point");
  bench::Results res(args);
  const SolidBoundary<3> b = bench::plume_sphere_surface();
  std::printf("closest points on a %zu-triangle icosphere, d0 = h, queries in the ramp zone\n",
              b.simplex_count());
  bench::Table t({"n", "backend", "build s", "list entries", "mean listed", "us / query", "x buckets k=1",
                  "max error vs brute force"});
  std::vector<int> sizes = {64};
  if (!args.quick) sizes.push_back(128);
  for (const int n : sizes) {
    const Lattice<3> lat({n, n, n}, 1.0 / n);
    const double h = lat.h();
    const auto q = shell_points(h, args.quick ? 20000 : 50000, 3);
    const auto check = shell_points(h, 400, 5);
    std::vector<ClosestPoint<3>> brute;
    {
      const SolidProximity<3> any(b, lat, h, ProximityOptions{1, ProximityBackend::buckets});
      for (const auto& x : check) {
        ClosestPoint<3> best;
        for (std::size_t s = 0; s < b.simplex_count(); ++s) {
          const auto c = any.on_simplex(x, static_cast<int>(s));
          if (c.distance < best.distance) best = c;
        }
        brute.push_back(best);
      }
    }
    struct Variant {
      std::string name;
      ProximityOptions opt;
    };
    std::vector<Variant> vs = {{"buckets k=1", {1, ProximityBackend::buckets}},
                               {"buckets k=2", {2, ProximityBackend::buckets}},
                               {"buckets k=4", {4, ProximityBackend::buckets}}};
#if defined(ANYDIM_HAS_CGAL)
    vs.push_back({"CGAL AABB tree", {1, ProximityBackend::cgal_aabb}});
#endif
    double base = 0.0;
    for (const auto& v : vs) {
      const auto t0 = std::chrono::steady_clock::now();
      const SolidProximity<3> prox(b, lat, h, v.opt);
      const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      double listed = 0.0;
      for (const auto& x : q)
        listed += static_cast<double>(prox.listed(x));
      listed /= static_cast<double>(q.size());
      double sink = 0.0;
      const double sec = bench::best_of(args.reps, [&] {
        for (const auto& x : q)
          sink += prox.closest(x).distance;
      });
      const double us = 1e6 * sec / static_cast<double>(q.size());
      if (base == 0.0) base = us;
      double err = 0.0;
      for (std::size_t k = 0; k < check.size(); ++k) {
        const auto c = prox.closest(check[k]);
        if (brute[k].distance < h)
          err = std::max(err, std::abs(c.distance - brute[k].distance) + (c.point - brute[k].point).norm());
      }
      t.row({std::to_string(n), v.name, bench::fmt(build), std::to_string(prox.list_entries()),
             bench::fmt(listed, "%.1f"), bench::fmt(us, "%.3f"), bench::fmt(us / base, "%.2f"),
             bench::fmt(err, "%.1e")});
      std::string key = v.name;
      for (auto& c : key)
        if (c == ' ' || c == '=') c = '_';
      const std::string pre = "n" + std::to_string(n) + "_" + key;
      res.set(pre + "_us_per_query", us);
      res.set(pre + "_build_s", build);
      res.set(pre + "_mean_listed", listed);
      res.set(pre + "_max_error", err);
      if (sink == 0.0) std::printf(" ");
    }
  }
  t.print();
  res.write();
  return 0;
}
