// Kernel stencil evaluation cost per point for B-spline degree N = 1, 2, 3 in 2D and 3D, with the
// reproduction error of a smooth field beside each time (value + gradient, Order = 1).
#include <anydim/kernel.hpp>

#include "harness.hpp"

#include <random>

using namespace anydim;

template <int D, int N>
void run(bench::Args& args, bench::Results& res, bench::Table& table, double& base_ns) {
  const int n = D == 2 ? 256 : 64;
  IVec<D> cells{};
  cells.fill(n);
  Lattice<D> lat(cells, 1.0 / n);
  Field<D> f(lat, 0, 3);
  auto g = [](const Vec<D>& x) {
    double s = 1;
    for (int a = 0; a < D; ++a) s *= std::sin(2.0 * M_PI * x[a] + a);
    return s;
  };
  IVec<D> lo{}, hi{};
  for (int a = 0; a < D; ++a) lo[a] = -3, hi[a] = f.extent(a) + 3;
  for_each_index<D>(lo, hi, [&](const IVec<D>& i) { f(i) = g(f.center(i)); });
  const int npts = args.quick ? 20000 : 400000;
  std::vector<Vec<D>> pts(npts);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (auto& p : pts)
    for (int a = 0; a < D; ++a) p[a] = U(rng);
  using St = UniformStencil<D, N>;
  double sink = 0;
  const double t = bench::best_of(args.reps, [&] {
    for (auto& p : pts) sink += St::template evaluate<1>(f, p).value;
  });
  double err = 0;
  for (int k = 0; k < 2000; ++k) err = std::max(err, std::abs(St::template evaluate<0>(f, pts[k]).value - g(pts[k])));
  const double ns = 1e9 * t / npts;
  if (N == 1) base_ns = ns;
  const std::string key = std::to_string(D) + "d_N" + std::to_string(N);
  res.set(key + "_ns_per_point", ns);
  res.set(key + "_ratio_vs_N1", ns / base_ns);
  res.set(key + "_linf_error", err);
  table.row({std::to_string(D) + "D", std::to_string(N), bench::fmt(ns, "%.1f"), bench::fmt(ns / base_ns, "%.2f"),
             bench::fmt(err, "%.2e")});
  if (sink == 0.123456789) std::puts(""); // keeps the timed loop alive
}

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_kernel_stencil");
  bench::Results res(args);
  bench::Table table({"dim", "N", "ns/point (value+grad)", "x N=1", "Linf err (h=1/n)"});
  double b2 = 0, b3 = 0;
  run<2, 1>(args, res, table, b2);
  run<2, 2>(args, res, table, b2);
  run<2, 3>(args, res, table, b2);
  run<3, 1>(args, res, table, b3);
  run<3, 2>(args, res, table, b3);
  run<3, 3>(args, res, table, b3);
  table.print();
  std::printf("note: B-spline approximation (not interpolation) of sin: error is O(h^2) for every N.\n");
  res.write();
}
