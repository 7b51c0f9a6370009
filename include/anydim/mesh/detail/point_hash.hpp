#pragma once
// Uniform hash grid over points in R^3 (duplicate detection, welding, conformity queries).
#include <anydim/core/vec.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace anydim::detail {

class PointHash {
public:
  explicit PointHash(double cell) : cell_(cell > 0 ? cell : 1.0) {}

  void insert(const Vec3& x, int id) { cells_[key(cell_of(x))].push_back(id); }

  /// Calls f(id) for every stored id whose cell overlaps the box [lo, hi].
  template <class F>
  void for_each_in_box(const Vec3& lo, const Vec3& hi, F&& f) const {
    const auto a = cell_of(lo), b = cell_of(hi);
    for (std::int64_t i = a[0]; i <= b[0]; ++i)
      for (std::int64_t j = a[1]; j <= b[1]; ++j)
        for (std::int64_t k = a[2]; k <= b[2]; ++k) {
          auto it = cells_.find(key({i, j, k}));
          if (it == cells_.end()) continue;
          for (int id : it->second)
            f(id);
        }
  }
  /// Calls f(id) for every stored id within the 3x3x3 cells around x (covers radius <= cell).
  template <class F>
  void for_each_near(const Vec3& x, double r, F&& f) const {
    for_each_in_box(x - Vec3::Constant(r), x + Vec3::Constant(r), f);
  }
  [[nodiscard]] double cell() const { return cell_; }

private:
  using Cell = std::array<std::int64_t, 3>;
  [[nodiscard]] Cell cell_of(const Vec3& x) const {
    return {static_cast<std::int64_t>(std::floor(x[0] / cell_)),
            static_cast<std::int64_t>(std::floor(x[1] / cell_)),
            static_cast<std::int64_t>(std::floor(x[2] / cell_))};
  }
  static std::uint64_t key(const Cell& c) {
    // 21 bits per axis (cells are clamped into range; collisions only merge buckets, never lose points)
    auto m = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffffull; };
    return m(c[0]) | (m(c[1]) << 21) | (m(c[2]) << 42);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

/// Axis-aligned bounding box diagonal length of a point set (1 for an empty or single-point set).
inline double bounding_diagonal(const std::vector<Vec3>& x) {
  if (x.size() < 2) return 1.0;
  Vec3 lo = x[0], hi = x[0];
  for (const auto& p : x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double d = (hi - lo).norm();
  return d > 0 ? d : 1.0;
}

} // namespace anydim::detail
