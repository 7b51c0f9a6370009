// Velocity interpolants side by side: cost per query (velocity, and velocity + Jacobian) and error
// for direct staggered multilinear (MacMultilinear, the baseline of every ratio), monotone cubic
// (Fritsch-Carlson) and Curl-Flow N = 1, 2, 3 (curlflow/, with its closed-wall ramps); 2D and 3D,
// several resolutions (error vs time).
//
// Data (thesis §13.5 style): the MAC field is the discrete curl of an analytic potential sampled on
// the grid, so it is discretely divergence free and every interpolant sees the SAME data:
//   2D  psi = sin(2 pi x) sin(2 pi y) / (2 pi)  ->  u = (sin 2pi x cos 2pi y, -cos 2pi x sin 2pi y)
//   3D  psi = (sin 2pi y sin 2pi z, sin 2pi z sin 2pi x, sin 2pi x sin 2pi y) / (2 pi)
// Errors are L-infinity against the analytic u = curl psi at random points, over the whole box
// ("all": includes the half cell next to the walls where direct interpolants clamp) and over the
// interior [h, 1 - h]^D. Writes results/bench_interpolants.json and results/bench_interpolants.csv.
#include <anydim/baseline.hpp>
#include <anydim/curlflow/gauge.hpp>
#include <anydim/curlflow/interpolant.hpp>
#include <anydim/grid.hpp>

#include "harness.hpp"

#include <cmath>
#include <fstream>
#include <random>
#include <string>

using namespace anydim;

namespace {

template <int D>
Vec<D> exact_velocity(const Vec<D>& x) {
  const double k = 2 * M_PI;
  if constexpr (D == 2) {
    return Vec2(std::sin(k * x[0]) * std::cos(k * x[1]), -std::cos(k * x[0]) * std::sin(k * x[1]));
  } else {
    // u = curl psi, psi_a = sin(k x_{a+1}) sin(k x_{a+2}) / k
    const double s0 = std::sin(k * x[0]), s1 = std::sin(k * x[1]), s2 = std::sin(k * x[2]);
    const double c0 = std::cos(k * x[0]), c1 = std::cos(k * x[1]), c2 = std::cos(k * x[2]);
    // d psi_z/dy - d psi_y/dz, d psi_x/dz - d psi_z/dx, d psi_y/dx - d psi_x/dy
    return Vec3(s0 * c1 - s0 * c2, s1 * c2 - c0 * s1, c0 * s2 - c1 * s2);
  }
}

template <int D>
double exact_potential(int p, const Vec<D>& x) {
  const double k = 2 * M_PI;
  if constexpr (D == 2) {
    (void)p;
    return std::sin(k * x[0]) * std::sin(k * x[1]) / k;
  } else {
    return std::sin(k * x[(p + 1) % 3]) * std::sin(k * x[(p + 2) % 3]) / k;
  }
}

template <int D>
FaceField<D> make_field(int n) {
  IVec<D> c{};
  c.fill(n);
  Lattice<D> lat(c, 1.0 / n);
  PotentialField<D> psi(lat);
  for (int p = 0; p < PotentialField<D>::components; ++p)
    psi[p].for_each([&](const IVec<D>& i) { psi[p](i) = exact_potential<D>(p, psi[p].center(i)); });
  return discrete_curl(psi);
}

struct Row {
  double ns_velocity = 0, ns_jacobian = 0, linf_all = 0, linf_interior = 0;
};

template <int D, class F>
Row measure(const F& f, const std::vector<Vec<D>>& pts, double h, int reps) {
  Row r;
  double sink = 0;
  r.ns_velocity = 1e9 / pts.size() * bench::best_of(reps, [&] {
                    for (const auto& p : pts)
                      sink += f.velocity(p)[0];
                  });
  r.ns_jacobian = 1e9 / pts.size() * bench::best_of(reps, [&] {
                    for (const auto& p : pts)
                      sink += f.velocity(p)[0] + f.jacobian(p)(0, 0);
                  });
  for (const auto& p : pts) {
    const double e = (f.velocity(p) - exact_velocity<D>(p)).template lpNorm<Eigen::Infinity>();
    r.linf_all = std::max(r.linf_all, e);
    if (p.minCoeff() >= h && p.maxCoeff() <= 1 - h) r.linf_interior = std::max(r.linf_interior, e);
  }
  if (sink == 0.123456789) std::puts(""); // keeps the timed loops alive
  return r;
}

template <int D>
void run(const bench::Args& args, bench::Results& res, bench::Table& table, std::ofstream& csv) {
  const std::vector<int> sizes = D == 2
                                     ? (args.quick ? std::vector<int>{32, 64} : std::vector<int>{32, 64, 128})
                                     : (args.quick ? std::vector<int>{16, 32} : std::vector<int>{16, 32, 64});
  const std::size_t npts = D == 2 ? (args.quick ? 20000 : 200000) : (args.quick ? 10000 : 100000);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Vec<D>> pts(npts);
  for (auto& p : pts)
    for (int a = 0; a < D; ++a)
      p[a] = U(rng);
  for (const int n : sizes) {
    const FaceField<D> u = make_field<D>(n);
    const double h = 1.0 / n;
    const Row base = measure<D>(MacMultilinear<D>(u), pts, h, args.reps);
    auto emit = [&](const std::string& name, const Row& r) {
      const std::string key = std::to_string(D) + "d_n" + std::to_string(n) + "_" + name;
      res.set(key + "_ns_velocity", r.ns_velocity);
      res.set(key + "_ns_velocity_jacobian", r.ns_jacobian);
      res.set(key + "_time_ratio", r.ns_velocity / base.ns_velocity);
      res.set(key + "_linf_all", r.linf_all);
      res.set(key + "_linf_interior", r.linf_interior);
      table.row({std::to_string(D) + "D", std::to_string(n), name, bench::fmt(r.ns_velocity, "%.1f"),
                 bench::fmt(r.ns_velocity / base.ns_velocity, "%.2f"), bench::fmt(r.ns_jacobian, "%.1f"),
                 bench::fmt(r.linf_all, "%.2e"), bench::fmt(r.linf_interior, "%.2e"),
                 bench::fmt(r.linf_interior / base.linf_interior, "%.2f")});
      csv << D << "," << n << "," << name << "," << r.ns_velocity << "," << r.ns_jacobian << "," << r.linf_all
          << "," << r.linf_interior << "\n";
    };
    emit("multilinear", base);
    emit("monotone_cubic", measure<D>(MonotoneCubic<D>(u), pts, h, args.reps));
    // Curl-Flow on the same data: the potential is recovered from u (sweep; 3D boundary fix + gauge),
    // so the Curl-Flow rows include that reconstruction's error (tiny: dpsi = u to round-off).
    PotentialSolver<D> ps(u.lattice());
    const PotentialField<D> psi = ps.solve(u);
    emit("curl_flow_N1", measure<D>(CurlFlow<D, 1>(psi), pts, h, args.reps));
    emit("curl_flow_N2", measure<D>(CurlFlow<D, 2>(psi), pts, h, args.reps));
    emit("curl_flow_N3", measure<D>(CurlFlow<D, 3>(psi), pts, h, args.reps));
  }
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_interpolants");
  bench::Results res(args);
  bench::Table table({"dim", "n", "interpolant", "ns/velocity", "x multilinear", "ns/(vel+jac)", "Linf all",
                      "Linf interior", "err x multilinear"});
  std::ofstream csv(args.file("bench_interpolants.csv"));
  csv << "dim,n,interpolant,ns_velocity,ns_velocity_jacobian,linf_all,linf_interior\n";
  run<2>(args, res, table, csv);
  run<3>(args, res, table, csv);
  table.print();
  std::printf(
      "data: discrete curl of an analytic potential (discretely divergence free); 'all' includes the\n"
      "half cell at the walls where direct interpolants clamp (first order there).\n");
  std::printf("wrote %s\n", args.file("bench_interpolants.csv").string().c_str());
  res.write();
}
