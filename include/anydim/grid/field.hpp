#pragma once
// Field<D, T>: one scalar component of a cochain — values on every k-cell of one orientation set S,
// contiguous, axis 0 fastest, with `ghost` extra layers on every side for extrapolated samples
// (B-spline stencils read them; docs/design.md §1.4). Valid indices are [-ghost, extent + ghost).
#include <anydim/core/errors.hpp>
#include <anydim/grid/lattice.hpp>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <vector>

namespace anydim {

template <int D, class T = double>
class Field {
public:
  using value_type = T;
  using Index = IVec<D>;
  static constexpr int dimension = D;

  Field() = default;
  Field(const Lattice<D>& lat, OrientationSet S, int ghost = 0, T init = T(0))
      : lat_(lat), S_(S), ghost_(ghost) {
    if (ghost < 0) raise<input_error>("Field: negative ghost layer count ", ghost);
    if (S > all_axes<D>) raise<input_error>("Field: orientation set ", S, " has axes beyond D = ", D);
    std::int64_t s = 1;
    for (int a = 0; a < D; ++a) {
      extent_[a] = lat.extent(S, a);
      stride_[a] = s;
      s *= extent_[a] + 2 * ghost;
    }
    data_.assign(static_cast<std::size_t>(s), init);
    base_ = 0;
    for (int a = 0; a < D; ++a)
      base_ += ghost * stride_[a];
  }

  [[nodiscard]] const Lattice<D>& lattice() const { return lat_; }
  [[nodiscard]] OrientationSet orientation() const { return S_; }
  [[nodiscard]] int ghost() const { return ghost_; }
  [[nodiscard]] const Index& extents() const { return extent_; }
  [[nodiscard]] int extent(int a) const { return extent_[a]; }
  [[nodiscard]] std::int64_t stride(int a) const { return stride_[a]; }
  /// Number of interior (non-ghost) samples.
  [[nodiscard]] std::int64_t count() const {
    std::int64_t c = 1;
    for (int a = 0; a < D; ++a)
      c *= extent_[a];
    return c;
  }
  [[nodiscard]] bool in_range(const Index& i) const {
    for (int a = 0; a < D; ++a)
      if (i[a] < -ghost_ || i[a] >= extent_[a] + ghost_) return false;
    return true;
  }
  [[nodiscard]] bool interior(const Index& i) const {
    for (int a = 0; a < D; ++a)
      if (i[a] < 0 || i[a] >= extent_[a]) return false;
    return true;
  }
  /// Storage offset of index i (ghost indices allowed).
  [[nodiscard]] std::int64_t offset(const Index& i) const {
    assert(in_range(i));
    std::int64_t o = base_;
    for (int a = 0; a < D; ++a)
      o += i[a] * stride_[a];
    return o;
  }
  T& operator()(const Index& i) { return data_[static_cast<std::size_t>(offset(i))]; }
  const T& operator()(const Index& i) const { return data_[static_cast<std::size_t>(offset(i))]; }
  T& at_offset(std::int64_t o) { return data_[static_cast<std::size_t>(o)]; }
  const T& at_offset(std::int64_t o) const { return data_[static_cast<std::size_t>(o)]; }
  /// Bounds-checked access: throws input_error naming the index.
  const T& at(const Index& i) const {
    if (!in_range(i)) raise<input_error>("Field: index out of range on orientation set ", S_);
    return (*this)(i);
  }

  [[nodiscard]] Vec<D> center(const Index& i) const { return lat_.center(S_, i); }
  [[nodiscard]] T* data() { return data_.data(); }
  [[nodiscard]] const T* data() const { return data_.data(); }
  [[nodiscard]] std::vector<T>& storage() { return data_; }
  [[nodiscard]] const std::vector<T>& storage() const { return data_; }

  void fill(T v) { std::fill(data_.begin(), data_.end(), v); }
  /// Calls f(index) for every interior sample.
  template <class F>
  void for_each(F&& f) const {
    for_each_index<D>(extent_, std::forward<F>(f));
  }
  /// Max |value| over interior samples.
  [[nodiscard]] T max_abs() const {
    T m = T(0);
    for_each([&](const Index& i) { m = std::max<T>(m, std::abs((*this)(i))); });
    return m;
  }
  [[nodiscard]] bool same_layout(const Field& o) const {
    return S_ == o.S_ && extent_ == o.extent_ && ghost_ == o.ghost_;
  }

private:
  Lattice<D> lat_{};
  OrientationSet S_ = 0;
  int ghost_ = 0;
  Index extent_{};
  std::array<std::int64_t, D> stride_{};
  std::int64_t base_ = 0;
  std::vector<T> data_;
};

} // namespace anydim
