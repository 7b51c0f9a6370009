#pragma once
// Form<D, K, T>: a k-cochain on a Lattice<D> — one Field per orientation set of size K, in the
// order of orientation_sets<D, K>(). Face velocities are Form<D, D-1>, potentials Form<D, D-2>
// (2D: the nodal stream function, 3D: psi on edges), pressures Form<D, D> (docs/design.md §1.1).
#include <anydim/grid/field.hpp>

#include <array>

namespace anydim {

template <int D, int K, class T = double>
requires GridDimension<D> &&(K >= 0 && K <= D) class Form {
public:
  static constexpr int dimension = D;
  static constexpr int degree = K;
  static constexpr int components = binomial(D, K);
  static constexpr auto sets = orientation_sets<D, K>();
  using field_type = Field<D, T>;

  Form() = default;
  explicit Form(const Lattice<D>& lat, int ghost = 0, T init = T(0)) : lat_(lat) {
    for (int c = 0; c < components; ++c)
      f_[c] = field_type(lat, sets[c], ghost, init);
  }
  [[nodiscard]] const Lattice<D>& lattice() const { return lat_; }
  field_type& operator[](int c) { return f_[c]; }
  const field_type& operator[](int c) const { return f_[c]; }
  /// Component on orientation set S (|S| must be K).
  field_type& by_set(OrientationSet S) { return f_[component_index<D>(S)]; }
  const field_type& by_set(OrientationSet S) const { return f_[component_index<D>(S)]; }
  void fill(T v) {
    for (auto& f : f_)
      f.fill(v);
  }
  [[nodiscard]] T max_abs() const {
    T m = T(0);
    for (auto& f : f_)
      m = std::max(m, f.max_abs());
    return m;
  }

private:
  Lattice<D> lat_{};
  std::array<field_type, components> f_{};
};

} // namespace anydim
