// Curl-Flow interpolation: cost per velocity query and accuracy, side by side (thesis §13.5,
// Table 13.5; §12.1.3).
//  1. Cost per query (velocity; velocity + Jacobian) for Curl-Flow N = 1, 2, 3 in 2D and 3D against
//     staggered multilinear interpolation of the same data (the ratio target: N = 2 <= 3x), with
//     monotone cubic as a second direct baseline, uniform random points (the ramp zones included
//     in proportion) and points inside the ramp zones only; the L-inf error of each on the
//     convergence field at the same resolution.
//  2. Convergence (Table 13.5): the field is sampled on faces, projected, reconstructed (sweep [+
//     gauge]) and interpolated at s^D fine points per cell; L-inf error and observed order for
//     multilinear and Curl-Flow N = 2 from 16^2 to 512^2 (3D Taylor-Green field 16^3 .. 64^3), and
//     the ghost-layer rules side by side (odd reflection = default, linear = thesis, quadratic), plus
//     a 3D field with wall shear (the LeVeque deformation field), where every near-wall scheme is
//     first order.
// Prints the tables, writes results/bench_curlflow_interp.json and results/curlflow_interp.csv.
#include <anydim/baseline/mac_multilinear.hpp>
#include <anydim/baseline/monotone_cubic.hpp>
#include <anydim/curlflow.hpp>

#include "harness.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <random>

using namespace anydim;

namespace {

/// 2D: the field of §13.5. 3D: Taylor-Green-type (field 0) and the LeVeque deformation (field 1).
template <int D>
Vec<D> analytic(const Vec<D>& x, int field) {
  const double p = 2 * M_PI;
  Vec<D> u;
  if constexpr (D == 2) {
    (void)field;
    u << std::sin(p * x[0]) * std::cos(p * x[1]), -std::cos(p * x[0]) * std::sin(p * x[1]);
  } else if (field == 0) {
    u << std::sin(p * x[0]) * std::cos(p * x[1]) * std::cos(p * x[2]),
        std::cos(p * x[0]) * std::sin(p * x[1]) * std::cos(p * x[2]),
        -2 * std::cos(p * x[0]) * std::cos(p * x[1]) * std::sin(p * x[2]);
  } else {
    const double sx = std::sin(M_PI * x[0]), sy = std::sin(M_PI * x[1]), sz = std::sin(M_PI * x[2]);
    u << 2 * sx * sx * std::sin(p * x[1]) * std::sin(p * x[2]),
        -std::sin(p * x[0]) * sy * sy * std::sin(p * x[2]),
        -std::sin(p * x[0]) * std::sin(p * x[1]) * sz * sz;
  }
  return u;
}

template <int D>
struct Data {
  Lattice<D> lat;
  FaceField<D> u;
  PotentialField<D> psi;
};

template <int D>
Data<D> make_data(int n, int field) {
  IVec<D> c{};
  c.fill(n);
  Data<D> d{Lattice<D>(c, 1.0 / n), FaceField<D>(), PotentialField<D>()};
  d.u = FaceField<D>(d.lat);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(d.u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = analytic<D>(f.center(i), field)[a]; });
  }
  const auto bc = ExteriorBoundary<D>::closed_box();
  ProjectionOptions po;
  po.solver.tolerance = 1e-12;
  project_divergence_free(d.u, bc, po);
  PotentialOptions<D> opt;
  opt.gauge.tolerance = 1e-12;
  opt.divergence_tolerance = 1e-8;
  PotentialSolver<D> s(d.lat, opt);
  d.psi = s.solve(d.u);
  return d;
}

/// L-inf error at s^D points per cell (same relative positions at every n, walls included).
template <int D, class F>
double linf_error(const F& f, int n, int field) {
  const int s = D == 2 ? 4 : 2;
  IVec<D> pc{};
  pc.fill(n * s + 1);
  double e = 0;
  for_each_index<D>(pc, [&](const IVec<D>& k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = double(k[a]) / (n * s);
    e = std::max(e, (f.velocity(x) - analytic<D>(x, field)).template lpNorm<Eigen::Infinity>());
  });
  return e;
}

template <int D>
std::vector<Vec<D>> random_points(int count, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(lo, hi);
  std::vector<Vec<D>> p(static_cast<std::size_t>(count));
  for (auto& x : p)
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
  return p;
}

/// Points inside the ramp zone of the low x wall (distance < h), elsewhere uniform.
template <int D>
std::vector<Vec<D>> ramp_points(int count, double h, unsigned seed) {
  auto p = random_points<D>(count, 0.0, 1.0, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> U(0.0, h);
  for (auto& x : p)
    x[0] = U(rng);
  return p;
}

/// One timed pass over the points (seconds).
template <class F, class Pts>
double pass(const F& f, const Pts& pts, bool jacobian, double& sink) {
  const auto t0 = std::chrono::steady_clock::now();
  // Every component is consumed (sum): no interpolant gets away with computing only one.
  if (jacobian)
    for (const auto& x : pts)
      sink += f.jacobian(x).sum() + f.velocity(x).sum();
  else
    for (const auto& x : pts)
      sink += f.velocity(x).sum();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct CostRow {
  std::string dim, method;
  double ns = 0, ns_sorted = 0, ns_ramp = 0, ns_jac = 0, err = 0;
};

template <int D>
void cost_table(const bench::Args& args, bench::Results& res, std::vector<CostRow>& rows) {
  const int n = D == 2 ? 128 : 32;
  const Data<D> d = make_data<D>(n, 0);
  const int npts = args.quick ? 20000 : (D == 2 ? 200000 : 100000);
  const auto pts = random_points<D>(npts, 0.0, 1.0, 3);
  const auto rpts = ramp_points<D>(npts, d.lat.h(), 4);
  // The same points sorted by cell: the coherent access of particles traced in cell order.
  auto spts = pts;
  std::sort(spts.begin(), spts.end(), [&](const Vec<D>& p, const Vec<D>& q) {
    auto key = [&](const Vec<D>& x) {
      long k = 0;
      for (int a = D - 1; a >= 0; --a)
        k = k * n + std::min(n - 1, static_cast<int>(x[a] * n));
      return k;
    };
    return key(p) < key(q);
  });
  const MacMultilinear<D> ml(d.u);
  const MonotoneCubic<D> mc(d.u);
  const CurlFlow<D, 1> c1(d.psi);
  const CurlFlow<D, 2> c2(d.psi);
  const CurlFlow<D, 3> c3(d.psi);
  const std::string dim = std::to_string(D) + "D";
  const std::size_t first = rows.size();
  for (const char* m : {"multilinear", "monotone cubic", "Curl-Flow N=1", "Curl-Flow N=2", "Curl-Flow N=3"})
    rows.push_back(CostRow{dim, m, 1e300, 1e300, 1e300, 1e300, 0});
  // Rounds interleave the interpolants (best of each), so load changes on a shared machine hit all
  // of them alike and the ratios stay meaningful.
  double sink = 0;
  const int rounds = std::max(3, 2 * args.reps);
  auto each = [&](auto&& g) {
    g(rows[first + 0], ml);
    g(rows[first + 1], mc);
    g(rows[first + 2], c1);
    g(rows[first + 3], c2);
    g(rows[first + 4], c3);
  };
  for (int r = 0; r < rounds; ++r)
    each([&](CostRow& row, const auto& f) {
      row.ns = std::min(row.ns, 1e9 * pass(f, pts, false, sink) / npts);
      row.ns_sorted = std::min(row.ns_sorted, 1e9 * pass(f, spts, false, sink) / npts);
      row.ns_ramp = std::min(row.ns_ramp, 1e9 * pass(f, rpts, false, sink) / npts);
      row.ns_jac = std::min(row.ns_jac, 1e9 * pass(f, pts, true, sink) / npts);
    });
  each([&](CostRow& row, const auto& f) { row.err = linf_error<D>(f, n, 0); });
  if (sink == 0.123456789) std::puts("");
  const double base = rows[first].ns;
  for (std::size_t k = first; k < rows.size(); ++k) {
    auto& r = rows[k];
    std::string key = dim + "_" + r.method;
    for (auto& ch : key)
      if (ch == ' ' || ch == '=') ch = '_';
    res.set(key + "_ns_per_query", r.ns);
    res.set(key + "_ns_per_query_cell_order", r.ns_sorted);
    res.set(key + "_ratio_vs_multilinear_cell_order", r.ns_sorted / rows[first].ns_sorted);
    res.set(key + "_ns_per_query_ramp_zone", r.ns_ramp);
    res.set(key + "_ns_per_query_with_jacobian", r.ns_jac);
    res.set(key + "_ratio_vs_multilinear", r.ns / base);
    res.set(key + "_linf_error_n" + std::to_string(n), r.err);
  }
}

template <int D, int N>
void convergence(const std::vector<int>& sizes, int field, bench::Results& res, bench::Table& table) {
  std::array<double, 4> prev{};
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const int n = sizes[k];
    const Data<D> d = make_data<D>(n, field);
    CurlFlowOptions<D> lin, quad;
    lin.extrapolation = Extrapolation::linear;
    quad.extrapolation = Extrapolation::quadratic;
    const std::array<double, 4> e{linf_error<D>(MacMultilinear<D>(d.u), n, field),
                                  linf_error<D>(CurlFlow<D, N>(d.psi), n, field),
                                  linf_error<D>(CurlFlow<D, N>(d.psi, lin), n, field),
                                  linf_error<D>(CurlFlow<D, N>(d.psi, quad), n, field)};
    std::vector<std::string> row{
        std::to_string(D) + "D f" + std::to_string(field) + " N=" + std::to_string(N), std::to_string(n)};
    for (int m = 0; m < 4; ++m) {
      const std::string order =
          k ? bench::fmt(std::log(prev[m] / e[m]) / std::log(double(n) / sizes[k - 1]), "%.3f") : "-";
      row.push_back(bench::fmt(e[m], "%.3e") + " (" + order + ")");
    }
    row.push_back(bench::fmt(e[1] / e[0], "%.3f"));
    table.row(row);
    const std::string key = std::to_string(D) + "d_field" + std::to_string(field) + "_N" + std::to_string(N) +
                            "_n" + std::to_string(n) + "_";
    res.set(key + "multilinear_linf", e[0]);
    res.set(key + "curlflow_linf", e[1]);
    res.set(key + "curlflow_linear_ghosts_linf", e[2]);
    res.set(key + "curlflow_quadratic_ghosts_linf", e[3]);
    res.set(key + "ratio_curlflow_over_multilinear", e[1] / e[0]);
    if (k) {
      const double lr = std::log(double(n) / sizes[k - 1]);
      res.set(key + "order_multilinear", std::log(prev[0] / e[0]) / lr);
      res.set(key + "order_curlflow", std::log(prev[1] / e[1]) / lr);
    }
    prev = e;
  }
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_curlflow_interp");
  bench::Results res(args);

  std::vector<CostRow> rows;
  cost_table<2>(args, res, rows);
  cost_table<3>(args, res, rows);
  bench::Table cost({"dim", "interpolant", "ns/query random", "x multilinear", "ns/query cell order",
                     "x multilinear", "ns/query in ramp zone", "ns/query vel+Jacobian",
                     "Linf err (2D 128^2, 3D 32^3)"});
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& b = rows[k - k % 5];
    cost.row({rows[k].dim, rows[k].method, bench::fmt(rows[k].ns, "%.1f"),
              bench::fmt(rows[k].ns / b.ns, "%.2f"), bench::fmt(rows[k].ns_sorted, "%.1f"),
              bench::fmt(rows[k].ns_sorted / b.ns_sorted, "%.2f"), bench::fmt(rows[k].ns_ramp, "%.1f"),
              bench::fmt(rows[k].ns_jac, "%.1f"), bench::fmt(rows[k].err, "%.3e")});
  }
  cost.print();
  std::printf("\n");

  bench::Table conv({"case", "n", "multilinear (order)", "Curl-Flow, reflection ghosts (order)",
                     "Curl-Flow, linear ghosts (order)", "Curl-Flow, quadratic ghosts (order)", "CF / ML"});
  const std::vector<int> s2 =
      args.quick ? std::vector<int>{16, 32, 64} : std::vector<int>{16, 32, 64, 128, 256, 512};
  const std::vector<int> s3 = args.quick ? std::vector<int>{8, 16} : std::vector<int>{16, 32, 64};
  convergence<2, 2>(s2, 0, res, conv);
  convergence<3, 2>(s3, 0, res, conv);
  convergence<3, 2>(args.quick ? std::vector<int>{8, 16} : std::vector<int>{16, 32, 48}, 1, res, conv);
  conv.print();

  const auto csv = args.file("curlflow_interp.csv");
  std::ofstream f(csv);
  f << "dim,interpolant,ns_per_query,ratio_vs_multilinear,ns_per_query_cell_order,ratio_cell_order,"
       "ns_per_query_ramp_zone,ns_per_query_with_jacobian,linf_error\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& b = rows[k - k % 5];
    f << rows[k].dim << ',' << rows[k].method << ',' << rows[k].ns << ',' << rows[k].ns / b.ns << ','
      << rows[k].ns_sorted << ',' << rows[k].ns_sorted / b.ns_sorted << ',' << rows[k].ns_ramp << ','
      << rows[k].ns_jac << ',' << rows[k].err << '\n';
  }
  std::printf("wrote %s\n", csv.string().c_str());
  res.write();
  return 0;
}
