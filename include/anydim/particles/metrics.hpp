#pragma once
// Particle-distribution metrics (thesis §13.1, Fig. 13.4: "we conceptually lay a finer grid of
// sub-cells over the domain and count the number of particles per sub-cell ... 3 x 3 sub-cells form
// a single grid cell"; Fig. 7.1 / 13.5: particles coloured by a per-particle local density estimate).
//
//  * subcell_counts: counts per sub-cell, s^D sub-cells per grid cell.
//  * count_statistics: the Fig. 13.4 histogram (number of sub-cells holding c particles), empty
//    sub-cells, maximum count, mean, variance and the index of dispersion variance / mean. For
//    independent uniformly random particles the counts are multinomial and the unbiased sample
//    variance (divisor M - 1 over M sub-cells) has expectation exactly the mean: variance / mean = 1
//    (the Poisson value). Clustering raises it; a more uniform (blue-noise, stratified) distribution
//    lowers it; a perfect lattice with the same number per sub-cell gives 0.
//  * local_density: a kernel density estimate at every particle, relative to the set's mean density
//    (1 = average), with an exact correction for the part of the kernel outside the box.
#include <anydim/core/errors.hpp>
#include <anydim/core/parallel.hpp>
#include <anydim/grid/lattice.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

namespace anydim {

/// Particle counts on the sub-cell lattice (s sub-cells per grid cell and axis).
template <int D>
struct SubcellCounts {
  Lattice<D> subcells;             ///< the sub-cell lattice (width h / s, same origin)
  std::vector<std::int64_t> count; ///< per sub-cell, Lattice offset order (axis 0 fastest)
  std::int64_t outside = 0;        ///< particles outside the box (not counted)
  [[nodiscard]] std::int64_t counted() const {
    return std::accumulate(count.begin(), count.end(), std::int64_t{0});
  }
};

/// Counts particles per sub-cell; a particle on the upper boundary belongs to the last sub-cell.
/// Throws input_error for s < 1 or a non-finite position.
template <int D>
requires GridDimension<D> SubcellCounts<D> subcell_counts(const Lattice<D>& grid, std::span<const Vec<D>> x,
                                                          int s = 3) {
  if (s < 1) raise<input_error>("subcell_counts: s = ", s, " sub-cells per cell (need >= 1)");
  IVec<D> n{};
  for (int a = 0; a < D; ++a)
    n[a] = grid.cells(a) * s;
  SubcellCounts<D> out{Lattice<D>(n, grid.h() / s, grid.origin()), {}, 0};
  out.count.assign(static_cast<std::size_t>(out.subcells.count(all_axes<D>)), 0);
  const double inv = s / grid.h();
  for (std::size_t p = 0; p < x.size(); ++p) {
    IVec<D> c{};
    bool in = true;
    for (int a = 0; a < D; ++a) {
      const double g = (x[p][a] - grid.origin()[a]) * inv;
      if (!std::isfinite(g)) raise<input_error>("subcell_counts: particle ", p, " has a non-finite position");
      if (g < 0.0 || g > n[a]) {
        in = false;
        break;
      }
      c[a] = std::min(static_cast<int>(g), n[a] - 1);
    }
    if (in)
      ++out.count[static_cast<std::size_t>(out.subcells.offset(all_axes<D>, c))];
    else
      ++out.outside;
  }
  return out;
}

/// Summary of a sub-cell count distribution (Fig. 13.4).
struct CountStatistics {
  std::int64_t subcells = 0;           ///< M
  std::int64_t particles = 0;          ///< counted particles
  std::int64_t empty = 0;              ///< sub-cells with no particle
  std::int64_t max_count = 0;          ///< largest count
  double mean = 0.0;                   ///< particles / M
  double variance = 0.0;               ///< unbiased sample variance of the counts (divisor M - 1)
  double variance_to_mean = 0.0;       ///< index of dispersion: 1 for uniform random, 0 for a lattice
  std::vector<std::int64_t> histogram; ///< histogram[c] = number of sub-cells holding c particles
};

template <int D>
CountStatistics count_statistics(const SubcellCounts<D>& c) {
  CountStatistics s;
  s.subcells = static_cast<std::int64_t>(c.count.size());
  for (const auto v : c.count) {
    s.particles += v;
    s.max_count = std::max(s.max_count, v);
    s.empty += v == 0;
  }
  s.histogram.assign(static_cast<std::size_t>(s.max_count + 1), 0);
  for (const auto v : c.count)
    ++s.histogram[static_cast<std::size_t>(v)];
  if (s.subcells > 0) s.mean = double(s.particles) / double(s.subcells);
  if (s.subcells > 1) {
    double ss = 0;
    for (const auto v : c.count)
      ss += (v - s.mean) * (v - s.mean);
    s.variance = ss / double(s.subcells - 1);
  }
  s.variance_to_mean = s.mean > 0 ? s.variance / s.mean : 0.0;
  return s;
}

/// subcell_counts + count_statistics.
template <int D>
requires GridDimension<D> CountStatistics distribution_statistics(const Lattice<D>& grid,
                                                                  std::span<const Vec<D>> x, int s = 3) {
  return count_statistics(subcell_counts<D>(grid, x, s));
}

/// Kernel density estimate at every particle, relative to the mean density n / |box|:
///   rho_i = sum_{j != i} W(x_j - x_i) / ((n - 1) / |box| * integral of W over the box),
/// W(y) = prod_a tent(y_a / R) (the linear B-spline of half-width R per axis, integral R^D). Dividing
/// by the kernel mass inside the box (a product of 1D tent CDFs) removes the drop near walls, so
/// independent uniform particles give E[rho_i] = 1 everywhere. Particles outside the box are
/// included as neighbours but get a wall factor of their clamped position. Parallel over particles.
/// Throws input_error for R <= 0 or an empty box.
template <int D>
requires GridDimension<D> std::vector<double> local_density(std::span<const Vec<D>> x, const Vec<D>& lo,
                                                            const Vec<D>& hi, double R) {
  if (!(R > 0.0) || !std::isfinite(R)) raise<input_error>("local_density: radius R = ", R, " (need > 0)");
  double volume = 1;
  for (int a = 0; a < D; ++a) {
    if (!(hi[a] > lo[a])) raise<input_error>("local_density: empty box along axis ", a);
    volume *= hi[a] - lo[a];
  }
  const auto n = static_cast<std::int64_t>(x.size());
  std::vector<double> rho(x.size(), 0.0);
  if (n < 2) return rho;
  // Bin particles into cells of width R (counting sort).
  IVec<D> nb{};
  for (int a = 0; a < D; ++a)
    nb[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / R)));
  auto bin_of = [&](const Vec<D>& p) {
    IVec<D> b{};
    for (int a = 0; a < D; ++a) {
      const double g = std::floor((p[a] - lo[a]) / R);
      b[a] = std::isfinite(g) ? std::clamp(static_cast<int>(std::clamp(g, -1.0, 1e9)), 0, nb[a] - 1) : 0;
    }
    return b;
  };
  auto lin = [&](const IVec<D>& b) {
    std::int64_t o = 0;
    for (int a = D - 1; a >= 0; --a)
      o = o * nb[a] + b[a];
    return static_cast<std::size_t>(o);
  };
  std::size_t bins = 1;
  for (int a = 0; a < D; ++a)
    bins *= static_cast<std::size_t>(nb[a]);
  std::vector<std::int64_t> start(bins + 1, 0), order(x.size());
  for (const auto& p : x)
    ++start[lin(bin_of(p)) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  {
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::int64_t i = 0; i < n; ++i)
      order[static_cast<std::size_t>(fill[lin(bin_of(x[static_cast<std::size_t>(i)]))]++)] = i;
  }
  // Mass of the 1D tent of half-width R centred at c inside [l, u] (in units of R).
  auto tent_cdf = [](double t) { // integral of tent over (-inf, t], t in units of R
    if (t <= -1) return 0.0;
    if (t >= 1) return 1.0;
    return t <= 0 ? 0.5 * (1 + t) * (1 + t) : 1.0 - 0.5 * (1 - t) * (1 - t);
  };
  const double norm = double(n - 1) / volume * std::pow(R, D);
  parallel_for(
      0, n,
      [&](std::int64_t i) {
        const Vec<D>& xi = x[static_cast<std::size_t>(i)];
        const IVec<D> b = bin_of(xi);
        IVec<D> b0{}, b1{};
        for (int a = 0; a < D; ++a)
          b0[a] = std::max(0, b[a] - 1), b1[a] = std::min(nb[a], b[a] + 2);
        double sum = 0;
        for_each_index<D>(b0, b1, [&](const IVec<D>& q) {
          const std::size_t L = lin(q);
          for (std::int64_t k = start[L]; k < start[L + 1]; ++k) {
            const std::int64_t j = order[static_cast<std::size_t>(k)];
            if (j == i) continue;
            double w = 1;
            for (int a = 0; a < D && w > 0; ++a)
              w *= std::max(0.0, 1.0 - std::abs(x[static_cast<std::size_t>(j)][a] - xi[a]) / R);
            sum += w;
          }
        });
        double inside = 1;
        for (int a = 0; a < D; ++a) {
          const double c = std::clamp(xi[a], lo[a], hi[a]);
          inside *= tent_cdf((hi[a] - c) / R) - tent_cdf((lo[a] - c) / R);
        }
        rho[static_cast<std::size_t>(i)] = sum / (norm * inside);
      },
      64);
  return rho;
}

} // namespace anydim
