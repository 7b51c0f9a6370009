// Potential (psi) construction on a closed box, thesis §13.4 / Table 13.3: Curl-Flow's parallel
// sweep + boundary fix + Coulomb gauge against the dimensionally coupled vector Poisson (Ando 2015),
// the componentwise vector Poisson, and Silberman-style cell-by-cell construction + the same gauge,
// all with MultigridPCG to the same relative residual. Two accountings:
//   construction only  -- the input is already discretely divergence free (a fluid solver projects
//                         anyway), every method starts from it;
//   with projection    -- Table 13.3's: sweep and Silberman need a pressure projection of divergent
//                         input first, the vector Poisson solves remove divergence themselves.
// Cold solves (zero initial guess) and a warm "next time step" (a 1% perturbed field, every method
// warm-started from its previous solution). Error columns: flux reproduction max|curl psi - u| /
// max|u| and the potential difference to ours. Sweep throughput in cells/s and as a fraction of the
// memory bandwidth of a stream copy measured in the same run.
#include <anydim/baseline/silberman.hpp>
#include <anydim/baseline/vector_poisson.hpp>
#include <anydim/curlflow.hpp>

#include "harness.hpp"

#include <chrono>
#include <cstring>
#include <random>

using namespace anydim;

namespace {

Vec3 taylor_green(const Vec3& x) {
  const double p = 2 * M_PI;
  return Vec3(std::sin(p * x[0]) * std::cos(p * x[1]) * std::cos(p * x[2]),
              std::cos(p * x[0]) * std::sin(p * x[1]) * std::cos(p * x[2]),
              -2 * std::cos(p * x[0]) * std::cos(p * x[1]) * std::sin(p * x[2]));
}

FaceField<3> sampled(const Lattice<3>& lat, double noise, double phase, unsigned seed) {
  FaceField<3> u(lat);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int a = 0; a < 3; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<3>& i) {
      Vec3 x = f.center(i);
      x[0] += phase;
      f(i) = taylor_green(x)[a] * (1 + 0.1 * phase * std::sin(x[1] * 7)) + noise * U(rng);
    });
  }
  return u;
}

double flux_error(const PotentialField<3>& psi, const FaceField<3>& u) {
  const auto v = discrete_curl(psi);
  double m = 0;
  for (int c = 0; c < 3; ++c)
    u[c].for_each([&](const IVec<3>& i) { m = std::max(m, std::abs(v[c](i) - u[c](i))); });
  return m / u.max_abs();
}

double potential_difference(const PotentialField<3>& a, const PotentialField<3>& b) {
  double m = 0;
  for (int c = 0; c < 3; ++c)
    a[c].for_each([&](const IVec<3>& i) { m = std::max(m, std::abs(a[c](i) - b[c](i))); });
  return m / std::max(a.max_abs(), 1e-300);
}

/// Stream copy bandwidth (bytes read + written per second), parallel like the sweep.
double stream_bandwidth(int reps) {
  const std::int64_t n = std::int64_t(1) << 25; // 256 MiB per array
  std::vector<double> a(static_cast<std::size_t>(n), 1.0), b(static_cast<std::size_t>(n), 0.0);
  const std::int64_t chunk = 1 << 16;
  const double t = bench::best_of(reps, [&] {
    parallel_for(
        0, n / chunk,
        [&](std::int64_t c) {
          std::memcpy(b.data() + c * chunk, a.data() + c * chunk, chunk * sizeof(double));
        },
        1);
  });
  if (b[12345] != 1.0) std::puts("");
  return 2.0 * n * sizeof(double) / t;
}

struct Timed {
  double seconds = 0;
  long iterations = 0;
};

template <class Solve>
Timed timed(int reps, Solve&& solve, bool warmup = true) {
  Timed t;
  t.seconds = bench::best_of(
      reps, [&] { t.iterations = solve(); }, warmup);
  return t;
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_psi_construction");
  bench::Results res(args);
  const bool full = args.has("--full");
  std::vector<int> sizes = args.quick ? std::vector<int>{32, 48} : std::vector<int>{64, 128};
  if (full) sizes.push_back(150);
  const double tol = 1e-6;
  // Every method's Poisson solves use the same MultigridPCG options: mixed precision (float
  // V-cycle inside double CG, the library default) unless --double.
  const MultigridPrecision precision =
      args.has("--double") ? MultigridPrecision::working : MultigridPrecision::single;
  std::printf("MultigridPCG precision for every method: %s\n",
              precision == MultigridPrecision::single ? "mixed (float V-cycle)" : "double");
  res.set("mixed_precision", precision == MultigridPrecision::single ? 1.0 : 0.0);
  const double bw = stream_bandwidth(args.reps);
  res.set("stream_copy_bandwidth_GBps", bw * 1e-9);
  std::printf("stream copy bandwidth: %.2f GB/s (read + write)\n\n", bw * 1e-9);

  bench::Table table({"n^3", "method", "stage", "time [s]", "iters", "x ours", "flux err", "psi diff"});
  for (const int n : sizes) {
    const Lattice<3> lat({n, n, n}, 1.0 / n);
    const auto bc = ExteriorBoundary<3>::closed_box();
    std::string key = "n"; // (built stepwise: g++ 12 -Wrestrict false positive on operator+ chains)
    key += std::to_string(n);
    key += '_';
    // Inputs: divergent samples (TG + 5% noise), their projection (the divergence-free input), and
    // the next time step's projected field.
    const FaceField<3> divergent = sampled(lat, 0.05, 0.0, 1);
    ProjectionOptions pro;
    pro.solver.tolerance = 1e-10;
    FaceField<3> u = divergent, u_next = sampled(lat, 0.05, 0.01, 1); // same noise, shifted field
    project_divergence_free(u, bc, pro);
    project_divergence_free(u_next, bc, pro);

    // Ours: check, sweep, boundary fix, gauge (each stage timed separately).
    PotentialOptions<3> po;
    po.gauge.tolerance = tol;
    po.gauge.max_iterations = 500;
    po.gauge.precision = precision;
    po.divergence_tolerance = 1e-6;
    po.warm_start = false;
    PotentialSolver<3> ours(lat, po);
    ours.solve(u); // warm-up (first-touch of the buffers)

    // Projection of the divergent input (for the Table 13.3 accounting).
    ProjectionOptions pp;
    pp.solver.tolerance = tol;
    pp.solver.max_iterations = 500;
    pp.solver.precision = precision;
    pp.throw_on_failure = false;
    pp.warm_start = false;
    PressureProjection<3> projection(lat, bc, pp);
    FaceField<3> work = divergent;

    VectorPoissonOptions<3> vo;
    vo.solver.tolerance = tol;
    vo.solver.max_iterations = 500;
    vo.solver.precision = precision;
    vo.warm_start = false;
    CoupledVectorPoisson<3> coupled(lat, vo);
    ComponentwiseVectorPoisson<3> componentwise(lat, vo);
    SilbermanOptions<3> so;
    so.gauge.tolerance = tol;
    so.gauge.max_iterations = 500;
    so.gauge.precision = precision;
    so.divergence_tolerance = 1e-6;
    so.warm_start = false;
    SilbermanReconstruction<3> silberman(lat, so);

    // Interleaved repetitions (each round runs every method once, best of the rounds kept), so a
    // load change on the shared machine hits all methods alike and the ratios stay meaningful.
    const int reps = n >= 128 ? std::min(args.reps, 2) : args.reps;
    double best_total = 1e300;
    std::map<std::string, double> stage;
    long gauge_it = 0, proj_it = 0;
    double t_proj = 1e300, silb_construct = 1e300, silb_gauge = 1e300;
    Timed t_coupled{1e300, 0}, t_comp{1e300, 0}, t_silb{1e300, 0}, t_coupled_div{1e300, 0},
        t_comp_div{1e300, 0};
    auto keep = [](Timed& t, double s, long it) {
      if (s < t.seconds) t = {s, it};
    };
    auto seconds = [](auto&& f) {
      const auto t0 = std::chrono::steady_clock::now();
      f();
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    for (int r = 0; r < reps; ++r) {
      ours.timer().clear();
      ours.solve(u);
      double total = 0;
      for (const auto& st : {"check", "sweep", "boundary fix", "gauge"})
        total += ours.timer().at(st).seconds;
      if (total < best_total) {
        best_total = total;
        for (const auto& st : {"check", "sweep", "boundary fix", "gauge"})
          stage[st] = ours.timer().at(st).seconds;
        gauge_it = ours.report().gauge.iterations;
      }
      work = divergent;
      t_proj = std::min(t_proj, seconds([&] { proj_it = projection.project(work).iterations; }));
      keep(t_coupled, seconds([&] { coupled.solve(u); }), long(coupled.report().iterations));
      keep(t_comp, seconds([&] { componentwise.solve(u); }), long(componentwise.report().iterations));
      silberman.timer().clear();
      keep(t_silb, seconds([&] { silberman.solve(u); }), long(silberman.report().iterations));
      silb_construct = std::min(silb_construct, silberman.timer().at("initial construction").seconds);
      silb_gauge = std::min(silb_gauge, silberman.timer().at("gauge").seconds);
      if (r == 0) { // divergent input (Table 13.3 rows of the vector Poisson methods): one round
        keep(t_coupled_div, seconds([&] { coupled.solve(divergent); }), long(coupled.report().iterations));
        keep(t_comp_div, seconds([&] { componentwise.solve(divergent); }),
             long(componentwise.report().iterations));
      }
    }
    const PotentialField<3> psi_ours = ours.potential();
    const double ours_total = best_total;
    const double ours_flux = flux_error(psi_ours, u);
    coupled.solve(u);
    componentwise.solve(u);
    silberman.solve(u);
    const double coupled_flux = flux_error(coupled.potential(), u),
                 coupled_diff = potential_difference(psi_ours, coupled.potential());
    const double comp_flux = flux_error(componentwise.potential(), u),
                 comp_diff = potential_difference(psi_ours, componentwise.potential());
    const double silb_flux = flux_error(silberman.potential(), u),
                 silb_diff = potential_difference(psi_ours, silberman.potential());

    // Warm "next time step": every method starts from its previous solution.
    po.warm_start = true;
    PotentialSolver<3> ours_w(lat, po);
    ours_w.solve(u);
    const Timed w_ours = timed(
        1,
        [&] {
          ours_w.solve(u_next);
          return long(ours_w.report().gauge.iterations);
        },
        false);
    vo.warm_start = true;
    ComponentwiseVectorPoisson<3> comp_w(lat, vo);
    comp_w.solve(u);
    const Timed w_comp = timed(
        1,
        [&] {
          comp_w.solve(u_next);
          return long(comp_w.report().iterations);
        },
        false);
    CoupledVectorPoisson<3> coupled_w(lat, vo);
    coupled_w.solve(u);
    const Timed w_coupled = timed(
        1,
        [&] {
          coupled_w.solve(u_next);
          return long(coupled_w.report().iterations);
        },
        false);
    so.warm_start = true;
    SilbermanReconstruction<3> silb_w(lat, so);
    silb_w.solve(u);
    const Timed w_silb = timed(
        1,
        [&] {
          silb_w.solve(u_next);
          return long(silb_w.report().iterations);
        },
        false);

    auto row = [&](const std::string& m, const std::string& st, double t, long it, double ratio, double fe,
                   double pd) {
      table.row({std::to_string(n), m, st, bench::fmt(t, "%.4f"), it >= 0 ? std::to_string(it) : "",
                 ratio > 0 ? bench::fmt(ratio, "%.2f") : "", fe >= 0 ? bench::fmt(fe, "%.1e") : "",
                 pd >= 0 ? bench::fmt(pd, "%.1e") : ""});
    };
    row("ours", "check (div u)", stage["check"], -1, 0, -1, -1);
    row("ours", "sweep", stage["sweep"], -1, 0, -1, -1);
    row("ours", "boundary fix", stage["boundary fix"], -1, 0, -1, -1);
    row("ours", "gauge (MGPCG)", stage["gauge"], gauge_it, 0, -1, -1);
    row("ours", "total", ours_total, gauge_it, 1.0, ours_flux, 0.0);
    row("coupled vector Poisson", "total", t_coupled.seconds, t_coupled.iterations,
        t_coupled.seconds / ours_total, coupled_flux, coupled_diff);
    row("componentwise vector Poisson", "total", t_comp.seconds, t_comp.iterations,
        t_comp.seconds / ours_total, comp_flux, comp_diff);
    row("Silberman + gauge", "construction", silb_construct, -1, 0, -1, -1);
    row("Silberman + gauge", "total", t_silb.seconds, t_silb.iterations, t_silb.seconds / ours_total,
        silb_flux, silb_diff);
    row("pressure projection", "(divergent input)", t_proj, proj_it, 0, -1, -1);
    const double ours_p = ours_total + t_proj, silb_p = t_silb.seconds + t_proj;
    row("ours + projection", "Table 13.3", ours_p, -1, 1.0, -1, -1);
    row("coupled (divergent input)", "Table 13.3", t_coupled_div.seconds, t_coupled_div.iterations,
        t_coupled_div.seconds / ours_p, -1, -1);
    row("componentwise (divergent)", "Table 13.3", t_comp_div.seconds, t_comp_div.iterations,
        t_comp_div.seconds / ours_p, -1, -1);
    row("Silberman + projection", "Table 13.3", silb_p, -1, silb_p / ours_p, -1, -1);
    row("ours", "warm next step", w_ours.seconds, w_ours.iterations, 1.0, -1, -1);
    row("coupled", "warm next step", w_coupled.seconds, w_coupled.iterations,
        w_coupled.seconds / w_ours.seconds, -1, -1);
    row("componentwise", "warm next step", w_comp.seconds, w_comp.iterations, w_comp.seconds / w_ours.seconds,
        -1, -1);
    row("Silberman", "warm next step", w_silb.seconds, w_silb.iterations, w_silb.seconds / w_ours.seconds, -1,
        -1);

    // Sweep throughput: bytes of the arrays the sweep streams (reads u_x, u_y; writes psi_x, psi_y,
    // psi_z) over its time, against the stream copy's read + write bandwidth.
    const double cells = double(n) * n * n;
    const double bytes = 8.0 * (double(lat.count(face_set<3>(0))) + double(lat.count(face_set<3>(1))) +
                                double(lat.count(edge_set(0))) + double(lat.count(edge_set(1))) +
                                double(lat.count(edge_set(2))));
    PotentialField<3> psi_buf(lat);
    const double t_sweep = bench::best_of(args.reps, [&] { detail::cf::sweep_into(u, psi_buf); });
    const double frac = bytes / t_sweep / bw;
    std::printf("n = %d: sweep %.4f s = %.3g cells/s, %.2f GB/s = %.0f%% of stream copy\n", n, t_sweep,
                cells / t_sweep, bytes / t_sweep * 1e-9, 100 * frac);

    res.set(key + "check_s", stage["check"]);
    res.set(key + "sweep_s", stage["sweep"]);
    res.set(key + "boundary_fix_s", stage["boundary fix"]);
    res.set(key + "gauge_s", stage["gauge"]);
    res.set(key + "gauge_iterations", double(gauge_it));
    res.set(key + "ours_total_s", ours_total);
    res.set(key + "coupled_s", t_coupled.seconds);
    res.set(key + "componentwise_s", t_comp.seconds);
    res.set(key + "silberman_s", t_silb.seconds);
    res.set(key + "silberman_construction_s", silb_construct);
    res.set(key + "silberman_gauge_s", silb_gauge);
    res.set(key + "projection_s", t_proj);
    res.set(key + "ratio_coupled_over_ours", t_coupled.seconds / ours_total);
    res.set(key + "ratio_componentwise_over_ours", t_comp.seconds / ours_total);
    res.set(key + "ratio_silberman_over_ours", t_silb.seconds / ours_total);
    res.set(key + "table133_ratio_coupled", t_coupled_div.seconds / ours_p);
    res.set(key + "table133_ratio_componentwise", t_comp_div.seconds / ours_p);
    res.set(key + "table133_ratio_silberman", silb_p / ours_p);
    res.set(key + "warm_ratio_coupled", w_coupled.seconds / w_ours.seconds);
    res.set(key + "warm_ratio_componentwise", w_comp.seconds / w_ours.seconds);
    res.set(key + "warm_ratio_silberman", w_silb.seconds / w_ours.seconds);
    res.set(key + "ours_flux_error", ours_flux);
    res.set(key + "coupled_flux_error", coupled_flux);
    res.set(key + "componentwise_flux_error", comp_flux);
    res.set(key + "silberman_flux_error", silb_flux);
    res.set(key + "coupled_potential_difference", coupled_diff);
    res.set(key + "componentwise_potential_difference", comp_diff);
    res.set(key + "silberman_potential_difference", silb_diff);
    res.set(key + "sweep_cells_per_s", cells / t_sweep);
    res.set(key + "sweep_bandwidth_fraction", frac);
    res.set(key + "sweep_over_silberman_construction", silb_construct / t_sweep);
  }
  table.print();
  res.write();
  return 0;
}
