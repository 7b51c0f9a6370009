#pragma once
// Lattice<D>: a regular grid of n_0 x ... x n_{D-1} cells of width h with an origin (docs/design.md §1.1).
#include <anydim/core/dimension.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/grid/orientation.hpp>

#include <array>
#include <cstdint>

namespace anydim {

template <int D>
requires GridDimension<D>
class Lattice {
public:
  static constexpr int dimension = D;
  using Index = IVec<D>;
  using Point = Vec<D>;

  Lattice() = default;
  /// Throws input_error for a non-positive cell count or a non-positive / non-finite width.
  Lattice(const Index& cells, double h, const Point& origin = Point::Zero())
      : n_(cells), h_(h), origin_(origin) {
    for (int a = 0; a < D; ++a)
      if (n_[a] <= 0) raise<input_error>("Lattice: axis ", a, " has ", n_[a], " cells (need >= 1)");
    if (!(h > 0.0) || !std::isfinite(h))
      raise<input_error>("Lattice: cell width h = ", h, " is not positive");
    for (int a = 0; a < D; ++a)
      require_finite(origin[a], "Lattice origin");
  }

  [[nodiscard]] const Index& cells() const { return n_; }
  [[nodiscard]] int cells(int a) const { return n_[a]; }
  [[nodiscard]] double h() const { return h_; }
  [[nodiscard]] const Point& origin() const { return origin_; }
  [[nodiscard]] Point upper() const {
    Point p = origin_;
    for (int a = 0; a < D; ++a)
      p[a] += n_[a] * h_;
    return p;
  }

  /// Number of k-cells with orientation S along axis a: n_a if the cells span a, else n_a + 1.
  [[nodiscard]] int extent(OrientationSet S, int a) const { return n_[a] + (contains(S, a) ? 0 : 1); }
  [[nodiscard]] Index extents(OrientationSet S) const {
    Index e{};
    for (int a = 0; a < D; ++a)
      e[a] = extent(S, a);
    return e;
  }
  [[nodiscard]] std::int64_t count(OrientationSet S) const {
    std::int64_t c = 1;
    for (int a = 0; a < D; ++a)
      c *= extent(S, a);
    return c;
  }
  /// Centre of the k-cell (S, i): origin + (i + 1/2 * 1_S) * h.
  [[nodiscard]] Point center(OrientationSet S, const Index& i) const {
    Point p;
    for (int a = 0; a < D; ++a)
      p[a] = origin_[a] + (i[a] + (contains(S, a) ? 0.5 : 0.0)) * h_;
    return p;
  }
  /// True when the k-cell lies in the boundary of the box (some axis it does not span sits at 0 or n).
  [[nodiscard]] bool on_boundary(OrientationSet S, const Index& i) const {
    for (int a = 0; a < D; ++a)
      if (!contains(S, a) && (i[a] == 0 || i[a] == n_[a])) return true;
    return false;
  }
  /// Linear offset, axis 0 fastest.
  [[nodiscard]] std::int64_t offset(OrientationSet S, const Index& i) const {
    std::int64_t o = 0;
    for (int a = D - 1; a >= 0; --a)
      o = o * extent(S, a) + i[a];
    return o;
  }
  [[nodiscard]] Index index(OrientationSet S, std::int64_t o) const {
    Index i{};
    for (int a = 0; a < D; ++a) {
      const int e = extent(S, a);
      i[a] = static_cast<int>(o % e);
      o /= e;
    }
    return i;
  }
  /// Point in continuous cell coordinates: (x - origin) / h.
  [[nodiscard]] Point to_grid(const Point& x) const { return (x - origin_) / h_; }
  [[nodiscard]] bool contains_point(const Point& x) const {
    for (int a = 0; a < D; ++a)
      if (x[a] < origin_[a] || x[a] > origin_[a] + n_[a] * h_) return false;
    return true;
  }
  bool operator==(const Lattice& o) const { return n_ == o.n_ && h_ == o.h_ && origin_ == o.origin_; }

private:
  Index n_{};
  double h_ = 1.0;
  Point origin_ = Point::Zero();
};

/// Calls f(index) for every index in the box [lo, hi) (axis 0 fastest).
template <int D, class F>
void for_each_index(const IVec<D>& lo, const IVec<D>& hi, F&& f) {
  for (int a = 0; a < D; ++a)
    if (hi[a] <= lo[a]) return;
  IVec<D> i = lo;
  while (true) {
    f(const_cast<const IVec<D>&>(i));
    int a = 0;
    while (a < D) {
      if (++i[a] < hi[a]) break;
      i[a] = lo[a];
      ++a;
    }
    if (a == D) return;
  }
}

/// Calls f(index) for every index in [0, extent).
template <int D, class F>
void for_each_index(const IVec<D>& extent, F&& f) {
  for_each_index<D>(IVec<D>{}, extent, std::forward<F>(f));
}

} // namespace anydim
