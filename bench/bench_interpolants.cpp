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
// interior [h, 1 - h]^D. Writes results/bench_interpolants.json, .csv and .png (error vs time, log-log).
#include <anydim/baseline.hpp>
#include <anydim/curlflow/gauge.hpp>
#include <anydim/curlflow/interpolant.hpp>
#include <anydim/grid.hpp>

#include "../examples/png.hpp"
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
struct PlotPoint {
  int dim, n;
  std::string name;
  double ns, err;
};
const std::vector<std::string> kNames{"multilinear", "monotone_cubic", "curl_flow_N1", "curl_flow_N2",
                                      "curl_flow_N3"};

/// Error vs time, log-log, one panel per dimension; a line per interpolant through its resolutions.
void plot(const std::vector<PlotPoint>& pts, const std::filesystem::path& path) {
  const int W = 460, H = 380, L = 70, T = 40, B = 50, R = 20;
  std::vector<png::Rgb> pal(16, png::Rgb{255, 255, 255});
  pal[1] = {0, 0, 0};
  pal[2] = {215, 215, 215};
  const png::Rgb colours[5] = {{200, 40, 40}, {230, 140, 20}, {120, 120, 120}, {30, 90, 200}, {40, 160, 80}};
  for (int k = 0; k < 5; ++k)
    pal[3 + k] = colours[k];
  png::IndexedImage img(2 * W, H + 90, pal, 0);
  for (int d = 2; d <= 3; ++d) {
    double x0 = 1e300, x1 = 0, y0 = 1e300, y1 = 0;
    for (const auto& p : pts)
      if (p.dim == d)
        x0 = std::min(x0, p.ns), x1 = std::max(x1, p.ns), y0 = std::min(y0, p.err), y1 = std::max(y1, p.err);
    if (!(x1 > 0)) continue;
    const double lx0 = std::floor(std::log10(x0)), lx1 = std::ceil(std::log10(x1));
    const double ly0 = std::floor(std::log10(y0)), ly1 = std::ceil(std::log10(y1));
    const int ox = (d - 2) * W;
    auto X = [&](double v) {
      return ox + L + static_cast<int>((std::log10(v) - lx0) / (lx1 - lx0) * (W - L - R));
    };
    auto Y = [&](double v) {
      return T + static_cast<int>((ly1 - std::log10(v)) / (ly1 - ly0) * (H - T - B));
    };
    for (double e = lx0; e <= lx1; ++e) {
      const int x = X(std::pow(10.0, e));
      img.rect(x, T, x, H - B, 2);
      img.text(x - 12, H - B + 8, "1E" + std::to_string(static_cast<int>(e)), 1, 1);
    }
    for (double e = ly0; e <= ly1; ++e) {
      const int y = Y(std::pow(10.0, e));
      img.rect(ox + L, y, ox + W - R, y, 2);
      img.text(ox + L - 34, y - 3, "1E" + std::to_string(static_cast<int>(e)), 1, 1);
    }
    img.rect(ox + L, H - B, ox + W - R, H - B, 1);
    img.rect(ox + L, T, ox + L, H - B, 1);
    img.text(ox + L, 12, std::to_string(d) + "D: LINF ERROR VS NS PER VELOCITY QUERY", 1, 1);
    img.text(ox + L + 60, H - B + 24, "NS PER QUERY (LOG)", 1, 1);
    for (std::size_t k = 0; k < kNames.size(); ++k) {
      int px = -1, py = -1;
      for (const auto& p : pts) {
        if (p.dim != d || p.name != kNames[k]) continue;
        const int x = X(p.ns), y = Y(p.err);
        if (px >= 0) { // line segment by dense dots
          const int steps = std::max(std::abs(x - px), std::abs(y - py));
          for (int s = 0; s <= steps; ++s)
            img.dot(px + (x - px) * double(s) / steps, py + (y - py) * double(s) / steps, 2,
                    static_cast<std::uint8_t>(3 + k));
        }
        img.dot(x, y, 7, static_cast<std::uint8_t>(3 + k));
        px = x, py = y;
      }
    }
  }
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    const int x = 20 + static_cast<int>(k) * 180, y = H + 40;
    img.dot(x, y + 3, 7, static_cast<std::uint8_t>(3 + k));
    img.text(x + 10, y, kNames[k], 1, 1);
  }
  img.text(20, H + 65, "ONE POINT PER RESOLUTION: THE ERROR FALLS AS N GROWS ALONG EACH LINE", 1, 1);
  png::write(path, img);
}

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
void run(const bench::Args& args, bench::Results& res, bench::Table& table, std::ofstream& csv,
         std::vector<PlotPoint>& plot_points) {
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
      res.set(key + "_error_ratio", r.linf_interior / base.linf_interior); // "err x multilinear"
      table.row({std::to_string(D) + "D", std::to_string(n), name, bench::fmt(r.ns_velocity, "%.1f"),
                 bench::fmt(r.ns_velocity / base.ns_velocity, "%.2f"), bench::fmt(r.ns_jacobian, "%.1f"),
                 bench::fmt(r.linf_all, "%.2e"), bench::fmt(r.linf_interior, "%.2e"),
                 bench::fmt(r.linf_interior / base.linf_interior, "%.2f")});
      plot_points.push_back({D, n, name, r.ns_velocity, r.linf_interior});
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
  std::vector<PlotPoint> points;
  run<2>(args, res, table, csv, points);
  run<3>(args, res, table, csv, points);
  plot(points, args.file("bench_interpolants.png"));
  table.print();
  std::printf(
      "data: discrete curl of an analytic potential (discretely divergence free); 'all' includes the\n"
      "half cell at the walls where direct interpolants clamp (first order there).\n");
  std::printf("wrote %s and %s\n", args.file("bench_interpolants.csv").string().c_str(),
              args.file("bench_interpolants.png").string().c_str());
  res.write();
}
