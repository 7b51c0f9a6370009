#pragma once
// NodeLevelSet<D>: a static solid sampled on the lattice nodes (thesis ch. 10: "we represent solids
// using node-based level sets, leading to simple marching cubes cut-cells"), one code path over D.
// Between nodes it is the multilinear interpolant of the samples, whose zero set passes through
// the same edge crossings as the cut-cell reconstruction (grid/cut_cell.hpp). Models SignedDistance.
#include <anydim/core/errors.hpp>
#include <anydim/core/parallel.hpp>
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/grid/level_set_concepts.hpp>
#include <anydim/grid/mac.hpp>
#include <anydim/kernel/stencil.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace anydim {

namespace detail {
/// The same degree on every axis (a plain constexpr function: g++ 12 mishandles the lambda in
/// UniformStencil's template argument when it is named through a member alias).
template <int D>
constexpr IVec<D> uniform_degrees(int n) {
  IVec<D> d{};
  for (int a = 0; a < D; ++a)
    d[a] = n;
  return d;
}
template <int D>
std::string level_set_index_string(const IVec<D>& i) {
  std::string s = "(";
  for (int a = 0; a < D; ++a)
    s += std::to_string(i[a]) + (a + 1 < D ? ", " : ")");
  return s;
}
} // namespace detail

template <int D>
requires GridDimension<D>
class NodeLevelSet {
public:
  static constexpr int dimension = D;
  using Stencil = TensorStencil<D, detail::uniform_degrees<D>(1)>; // multilinear

  NodeLevelSet() = default;
  /// Takes nodal samples (phi < 0 solid). Throws input_error naming the first non-finite node.
  explicit NodeLevelSet(NodeField<D> phi) : phi_(std::move(phi)) { validate(); }

  /// Samples a signed distance at every lattice node (in parallel). Throws input_error naming the
  /// node where the distance is not finite.
  template <SignedDistance S>
  requires(S::dimension == D) static NodeLevelSet sample(const Lattice<D>& lat, const S& sdf) {
    NodeField<D> phi(lat);
    auto& f = phi[0];
    parallel_for_each_index<D>(
        f.extents(), [&](const IVec<D>& i) { f(i) = static_cast<double>(sdf.distance(f.center(i))); });
    return NodeLevelSet(std::move(phi));
  }

  [[nodiscard]] const Lattice<D>& lattice() const { return phi_.lattice(); }
  [[nodiscard]] const NodeField<D>& nodes() const { return phi_; }
  [[nodiscard]] const Field<D>& values() const { return phi_[0]; }
  /// Sample at node i.
  [[nodiscard]] double operator()(const IVec<D>& i) const { return phi_[0](i); }

  /// Multilinear interpolant of the samples (clamped: constant beyond the outermost nodes).
  [[nodiscard]] double distance(const Vec<D>& x) const {
    return Stencil::template evaluate_clamped<0>(phi_[0], x).value;
  }
  /// Gradient of the multilinear interpolant (zero along clamped axes outside the box).
  [[nodiscard]] Vec<D> gradient(const Vec<D>& x) const {
    return Stencil::template evaluate_clamped<1>(phi_[0], x).gradient;
  }
  [[nodiscard]] bool in_solid(const Vec<D>& x) const { return distance(x) <= 0.0; }
  /// Outward unit normal of the solid (grad phi / |grad phi|); for a vanishing gradient (a flat
  /// spot of the interpolant) the central difference of the samples over one cell width is used,
  /// and if that vanishes too the zero vector is returned (the caller decides).
  [[nodiscard]] Vec<D> normal(const Vec<D>& x) const {
    Vec<D> g = gradient(x);
    double n = g.norm();
    if (!(n > 1e-12)) {
      const double h = lattice().h();
      for (int a = 0; a < D; ++a) {
        Vec<D> e = Vec<D>::Zero();
        e[a] = h;
        g[a] = (distance(x + e) - distance(x - e)) / (2 * h);
      }
      n = g.norm();
      if (!(n > 1e-12)) return Vec<D>::Zero();
    }
    return g / n;
  }
  /// Closest-point iteration x <- x - phi(x) n(x) (a few Newton steps on the interpolant).
  [[nodiscard]] Vec<D> project_to_surface(Vec<D> x, int iterations = 4) const {
    for (int k = 0; k < iterations; ++k) {
      const double d = distance(x);
      const Vec<D> n = normal(x);
      if (n.squaredNorm() == 0.0) break;
      x -= d * n;
    }
    return x;
  }

  /// Smallest / largest nodal sample.
  [[nodiscard]] double min_value() const {
    double m = std::numeric_limits<double>::infinity();
    phi_[0].for_each([&](const IVec<D>& i) { m = std::min(m, phi_[0](i)); });
    return m;
  }
  [[nodiscard]] double max_value() const {
    double m = -std::numeric_limits<double>::infinity();
    phi_[0].for_each([&](const IVec<D>& i) { m = std::max(m, phi_[0](i)); });
    return m;
  }

private:
  void validate() const {
    const auto& f = phi_[0];
    if (f.count() == 0) raise<input_error>("NodeLevelSet: no nodes");
    f.for_each([&](const IVec<D>& i) {
      const double v = f(i);
      if (!std::isfinite(v))
        raise<input_error>("NodeLevelSet: level set value at node ", detail::level_set_index_string<D>(i),
                           " is not finite (", v, ")");
    });
  }
  NodeField<D> phi_;
};

} // namespace anydim
