// Dynamic 2D flow comparison (thesis §13.1, Fig. 13.3 / 13.4): blue-noise particles in a closed 20 x 20
// box, advected for 150 frames through a time-dependent flow -- an upward velocity source at the
// bottom centre plus random velocity noise over the whole domain every frame -- by direct bilinear
// interpolation and by Curl-Flow (N = 2). Both runs see identical velocities (particles are passive;
// the noise is a deterministic hash of cell and frame). At frames 1, 50, 100, 150 it prints the
// sub-cell statistics (3 x 3 sub-cells per cell: empty sub-cells, maximum count, variance / mean),
// and at frame 150 the count histogram of Fig. 13.4 (the thesis's bilinear run: 50 empty sub-cells,
// one sub-cell with 137 particles). Writes dynamic_uniformity_<interp>_NNNN.png, the histogram as
// dynamic_uniformity_histogram.csv and results/dynamic_uniformity.json.
//
//   ./examples/dynamic_uniformity [--out DIR] [--quick] [--frames N]
#include <anydim/fluid.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>
#include <anydim/particles/metrics.hpp>
#include <anydim/particles/seeding.hpp>
// with anydim::precompiled (the test build): the solvers and interpolants come from the library
#include <anydim/precompiled/fluid.hpp>

#include "harness.hpp"
#include "png.hpp"

#include <cstdint>
#include <fstream>

using namespace anydim;

namespace {

constexpr int kCells = 20;
constexpr double kH = 1.0 / kCells, kDt = 0.02;

/// Deterministic noise in [-1, 1] per (cell, frame, component): splitmix64 of the key.
double noise(int i, int j, long frame, int c) {
  std::uint64_t z = (static_cast<std::uint64_t>(frame) * 1000003u + static_cast<std::uint64_t>(i) * 7919u +
                     static_cast<std::uint64_t>(j)) *
                        4u +
                    static_cast<std::uint64_t>(c) + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return 2.0 * (static_cast<double>(z >> 11) * 0x1.0p-53) - 1.0;
}

SmokeConfig<2> config() {
  SmokeConfig<2> cfg{Lattice<2>({kCells, kCells}, kH)}; // closed box
  // Upward source at the bottom centre and random velocity noise everywhere, every frame (§13.1):
  // as accelerations over one frame, so the added velocity is 5 (source) and up to 2 (noise) per frame.
  cfg.forces.push_back([](const Vec<2>& x, double t) {
    const long frame = std::lround(t / kDt);
    const int i = std::clamp(static_cast<int>(x[0] / kH), 0, kCells - 1),
              j = std::clamp(static_cast<int>(x[1] / kH), 0, kCells - 1);
    Vec<2> f(2.0 * noise(i, j, frame, 0), 2.0 * noise(i, j, frame, 1));
    if (std::abs(x[0] - 0.5) < 0.1 && x[1] < 0.15) f[1] += 5.0;
    return Vec<2>(f / kDt);
  });
  return cfg;
}

void write_png(const std::string& path, const ParticleSet<2>& p, const std::string& caption) {
  const int side = 400;
  png::IndexedImage img(side, side + 14, {{255, 255, 255}, {30, 30, 30}, {200, 200, 200}, {40, 90, 200}}, 0);
  for (int k = 0; k <= kCells; ++k) {
    const int q = std::min(side - 1, k * side / kCells);
    img.rect(q, 14, q, side + 13, 2);
    img.rect(0, 14 + q, side - 1, 14 + q, 2);
  }
  for (const auto& x : p.position)
    img.dot(x[0] * side, 14 + (1.0 - x[1]) * side, 1, 3);
  img.text(2, 2, caption, 1, 1);
  png::write(path, img);
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "dynamic_uniformity");
  bench::Results res(args);
  int frames = args.quick ? 60 : 150;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--frames") frames = std::max(1, std::atoi(args.rest[i + 1].c_str()));
  try {
    // Blue noise with about 7 particles per sub-cell (the thesis: "most sub-cells contain 6-8").
    PoissonDiskOptions pd;
    pd.radius = 0.0046;
    pd.seed = 3;
    const auto seeds = seed_poisson_disk<2>(Vec<2>(0, 0), Vec<2>(1, 1), pd);
    SmokeSolver<2> direct(config()), curl(config());
    for (const auto& x : seeds) {
      direct.particles().add(x);
      curl.particles().add(x);
    }
    CurlFlowInterpolation<2, 2> cf(direct.config().lattice, direct.config().walls);
    const Lattice<2> lat = direct.config().lattice;
    bench::Table t({"interpolant", "frame", "particles", "mean", "empty sub-cells", "max count", "var/mean"});
    CountStatistics last_direct, last_curl;
    for (int f = 1; f <= frames; ++f) {
      direct.step(kDt);
      curl.step(kDt, cf);
      if (f == 1 || f % 50 == 0 || f == frames) {
        for (int r = 0; r < 2; ++r) {
          const auto& p = (r == 0 ? direct : curl).particles();
          const auto st = distribution_statistics<2>(lat, p.position, 3);
          const std::string name = r == 0 ? "bilinear" : "Curl-Flow";
          t.row({name, std::to_string(f), std::to_string(st.particles), bench::fmt(st.mean, "%.2f"),
                 std::to_string(st.empty), std::to_string(st.max_count),
                 bench::fmt(st.variance_to_mean, "%.3f")});
          char file[96];
          std::snprintf(file, sizeof file, "dynamic_uniformity_%s_%04d.png", r == 0 ? "bilinear" : "curlflow",
                        f);
          write_png(args.file(file).string(), p, name + " frame " + std::to_string(f));
          if (f == frames) (r == 0 ? last_direct : last_curl) = st;
        }
      }
    }
    t.print();
    // Fig. 13.4: histogram of sub-cell counts at the last frame.
    std::ofstream csv(args.file("dynamic_uniformity_histogram.csv"));
    csv << "count,subcells_bilinear,subcells_curlflow\n";
    const std::size_t nmax = std::max(last_direct.histogram.size(), last_curl.histogram.size());
    for (std::size_t c = 0; c < nmax; ++c)
      csv << c << "," << (c < last_direct.histogram.size() ? last_direct.histogram[c] : 0) << ","
          << (c < last_curl.histogram.size() ? last_curl.histogram[c] : 0) << "\n";
    std::printf(
        "frame %d: empty sub-cells bilinear %lld, Curl-Flow %lld (ratio %.1f); max count %lld vs %lld "
        "(thesis, bilinear: 50 empty, max 137)\n",
        frames, static_cast<long long>(last_direct.empty), static_cast<long long>(last_curl.empty),
        double(last_direct.empty) / std::max<std::int64_t>(1, last_curl.empty),
        static_cast<long long>(last_direct.max_count), static_cast<long long>(last_curl.max_count));
    res.set("frames", frames);
    res.set("particles", static_cast<double>(seeds.size()));
    res.set("empty_bilinear", static_cast<double>(last_direct.empty));
    res.set("empty_curlflow", static_cast<double>(last_curl.empty));
    // empty sub-cells of Curl-Flow per empty sub-cell of bilinear (0 when neither has any)
    res.set("empty_ratio_curlflow_over_bilinear",
            static_cast<double>(last_curl.empty) /
                std::max<double>(1.0, static_cast<double>(last_direct.empty)));
    res.set("max_count_bilinear", static_cast<double>(last_direct.max_count));
    res.set("max_count_curlflow", static_cast<double>(last_curl.max_count));
    res.set("variance_over_mean_bilinear", last_direct.variance_to_mean);
    res.set("variance_over_mean_curlflow", last_curl.variance_to_mean);
    res.write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dynamic_uniformity: %s\n", e.what());
    return 1;
  }
  return 0;
}
