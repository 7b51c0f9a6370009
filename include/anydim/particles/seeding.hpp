#pragma once
// Particle seeding in a box (thesis §13.1-13.2: "initially uniform" particles, blue-noise seeding of
// Fig. 13.3, 8 per cell for the wind tunnel): jittered uniform sampling with k^D particles per grid
// cell, and blue-noise Poisson-disk sampling by Bridson's fast algorithm (Bridson 2007, "Fast Poisson
// disk sampling in arbitrary dimensions"), both optionally rejecting points a user predicate marks
// as solid. One code path over D.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/grid/lattice.hpp>

#include <cmath>
#include <concepts>
#include <cstdint>
#include <random>
#include <vector>

namespace anydim {

/// The default "nothing is solid" predicate.
struct NoSolid {
  template <int D>
  constexpr bool operator()(const Vec<D>&) const {
    return false;
  }
};

/// A predicate that is true where a point lies in a solid (such points are never seeded).
template <class S, int D>
concept SolidPredicate = std::predicate < const S&,
        const Vec<D>
& > ;

struct JitterOptions {
  int per_axis = 2;       ///< k: k^D particles per grid cell, one per sub-cell of width h / k
  double jitter = 1.0;    ///< 0: sub-cell centres (a regular lattice); 1: uniform in each sub-cell
  std::uint64_t seed = 1; ///< random seed (results are deterministic for a seed)
};

/// k^D particles per cell of `grid`: particle (cell i, sub-cell s) sits at
///   origin + (i + (s + 1/2 + jitter * U(-1/2, 1/2)) / k) h,
/// i.e. stratified (jittered) sampling; jitter = 0 gives the regular lattice of sub-cell centres.
/// Throws input_error for k < 1 or jitter outside [0, 1].
template <int D, class Solid = NoSolid>
requires GridDimension<D> && SolidPredicate<Solid, D> std::vector<Vec<D>>
seed_jittered(const Lattice<D>& grid, const JitterOptions& o = {}, const Solid& solid = {}) {
  if (o.per_axis < 1) raise<input_error>("seed_jittered: per_axis = ", o.per_axis, " (need >= 1)");
  if (!(o.jitter >= 0.0 && o.jitter <= 1.0))
    raise<input_error>("seed_jittered: jitter = ", o.jitter, " (need 0 <= jitter <= 1)");
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  std::vector<Vec<D>> out;
  std::int64_t cells = 1, per = 1;
  for (int a = 0; a < D; ++a)
    cells *= grid.cells(a), per *= o.per_axis;
  out.reserve(static_cast<std::size_t>(cells * per));
  IVec<D> sub{};
  sub.fill(o.per_axis);
  const double k = o.per_axis, h = grid.h();
  for_each_index<D>(grid.cells(), [&](const IVec<D>& i) {
    for_each_index<D>(sub, [&](const IVec<D>& s) {
      Vec<D> x;
      for (int a = 0; a < D; ++a) {
        const double j = o.jitter > 0.0 ? o.jitter * U(rng) : 0.0;
        x[a] = grid.origin()[a] + (i[a] + (s[a] + 0.5 + j) / k) * h;
      }
      if (!solid(x)) out.push_back(x);
    });
  });
  return out;
}

struct PoissonDiskOptions {
  double radius = 0.0;    ///< r: minimum distance between two samples (required, > 0)
  int attempts = 30;      ///< k: candidates tried around each active sample (Bridson uses 30)
  std::uint64_t seed = 1; ///< random seed
};

/// Blue-noise samples in the box [lo, hi] with pairwise distances >= r (exactly), by Bridson's
/// algorithm: a background grid of cell width r / sqrt(D) holding at most one sample, an active
/// list, and k candidates drawn uniformly (by volume) from the annulus r <= |y - x| <= 2r around a
/// random active sample. After the active list empties, every empty background cell is tried once
/// more (a few random points) and the active process restarts from any point accepted there; this
/// also reaches fluid regions disconnected by solids. Coverage guarantee: every point y whose ball
/// B(y, r) lies in the box and outside solids has a sample within 2r (B(y, r) contains a whole
/// background cell, every point of which would have been accepted). Throws input_error for r <= 0,
/// an empty box, or more than 2^31 background cells.
template <int D, class Solid = NoSolid>
requires GridDimension<D> && SolidPredicate<Solid, D> std::vector<Vec<D>>
seed_poisson_disk(const Vec<D>& lo, const Vec<D>& hi, const PoissonDiskOptions& o, const Solid& solid = {}) {
  const double r = o.radius;
  if (!(r > 0.0) || !std::isfinite(r)) raise<input_error>("seed_poisson_disk: radius = ", r, " (need > 0)");
  if (o.attempts < 1) raise<input_error>("seed_poisson_disk: attempts = ", o.attempts, " (need >= 1)");
  for (int a = 0; a < D; ++a)
    if (!(hi[a] > lo[a]) || !std::isfinite(hi[a] - lo[a]))
      raise<input_error>("seed_poisson_disk: empty box along axis ", a, " [", lo[a], ", ", hi[a], "]");
  const double cw = r / std::sqrt(double(D));
  IVec<D> n{};
  double total = 1;
  for (int a = 0; a < D; ++a) {
    n[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / cw)));
    total *= n[a];
  }
  if (total > 2147483647.0)
    raise<input_error>("seed_poisson_disk: radius ", r, " needs ", total, " background cells (too many)");
  std::vector<std::int32_t> cell(static_cast<std::size_t>(total), -1);
  auto cell_of = [&](const Vec<D>& x) {
    IVec<D> c{};
    for (int a = 0; a < D; ++a)
      c[a] = std::clamp(static_cast<int>((x[a] - lo[a]) / cw), 0, n[a] - 1);
    return c;
  };
  auto linear = [&](const IVec<D>& c) {
    std::int64_t o2 = 0;
    for (int a = D - 1; a >= 0; --a)
      o2 = o2 * n[a] + c[a];
    return static_cast<std::size_t>(o2);
  };
  std::vector<Vec<D>> out;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  std::normal_distribution<double> N01;
  constexpr int reach = 2; // ceil(sqrt(D)) background cells cover the radius r for D = 2, 3
  auto valid = [&](const Vec<D>& y) {
    for (int a = 0; a < D; ++a)
      if (!(y[a] >= lo[a] && y[a] <= hi[a])) return false;
    const IVec<D> c = cell_of(y);
    if (cell[linear(c)] >= 0) return false;
    IVec<D> b{}, e{};
    for (int a = 0; a < D; ++a)
      b[a] = std::max(0, c[a] - reach), e[a] = std::min(n[a], c[a] + reach + 1);
    bool ok = true;
    for_each_index<D>(b, e, [&](const IVec<D>& q) {
      const std::int32_t s = cell[linear(q)];
      if (ok && s >= 0 && (out[static_cast<std::size_t>(s)] - y).squaredNorm() < r * r) ok = false;
    });
    return ok && !solid(y);
  };
  std::vector<std::int32_t> active;
  auto add = [&](const Vec<D>& y) {
    cell[linear(cell_of(y))] = static_cast<std::int32_t>(out.size());
    active.push_back(static_cast<std::int32_t>(out.size()));
    out.push_back(y);
  };
  const double rD = std::pow(r, D), r2D = std::pow(2 * r, D);
  auto run_active = [&] {
    while (!active.empty()) {
      const std::size_t pick = static_cast<std::size_t>(U01(rng) * active.size()) % active.size();
      const Vec<D> x = out[static_cast<std::size_t>(active[pick])];
      bool found = false;
      for (int t = 0; t < o.attempts && !found; ++t) {
        Vec<D> dir;
        for (int a = 0; a < D; ++a)
          dir[a] = N01(rng);
        const double len = dir.norm();
        if (!(len > 0)) continue;
        const double rho = std::pow(rD + U01(rng) * (r2D - rD), 1.0 / D); // uniform by volume
        const Vec<D> y = x + (rho / len) * dir;
        if (valid(y)) {
          add(y);
          found = true;
        }
      }
      if (!found) {
        active[pick] = active.back();
        active.pop_back();
      }
    }
  };
  auto random_in = [&](const Vec<D>& a0, const Vec<D>& a1) {
    Vec<D> y;
    for (int a = 0; a < D; ++a)
      y[a] = a0[a] + U01(rng) * (a1[a] - a0[a]);
    return y;
  };
  for (int t = 0; t < 64 && out.empty(); ++t)
    if (const Vec<D> y = random_in(lo, hi); valid(y)) add(y);
  run_active();
  // Gap filling: every background cell still empty gets a few more tries.
  for_each_index<D>(n, [&](const IVec<D>& c) {
    if (cell[linear(c)] >= 0) return;
    Vec<D> c0, c1;
    for (int a = 0; a < D; ++a) {
      c0[a] = lo[a] + c[a] * cw;
      c1[a] = std::min(hi[a], c0[a] + cw);
    }
    for (int t = 0; t < 4; ++t)
      if (const Vec<D> y = random_in(c0, c1); valid(y)) {
        add(y);
        run_active();
        break;
      }
  });
  return out;
}

} // namespace anydim
