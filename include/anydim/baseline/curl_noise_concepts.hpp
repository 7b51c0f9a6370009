#pragma once
// What a procedural (Curl-Noise style) velocity field is built from (thesis §9.3.1, Bridson et al.
// 2007): a potential psi(x) -- a scalar stream function in 2D, a vector potential in 3D, i.e. the
// binomial(D, D-2) components of a (D-2)-form (docs/design.md §1.1) -- and a distance d(x) to the boundary.
// Both are sampled as second-order jets (value, gradient, Hessian) so that the ramped velocity
// u = curl psi' and its Jacobian are analytic.
#include <anydim/core/dimension.hpp>
#include <anydim/core/vec.hpp>

#include <array>
#include <concepts>

namespace anydim {

/// Number of potential components in D dimensions: 1 (2D stream function), 3 (3D vector potential).
template <int D>
inline constexpr int potential_components = binomial(D, D - 2);

/// Value, gradient (row c = d value_c / dx) and Hessians of C scalar functions of x in R^D.
template <int D, int C>
struct Jet {
  Vec<C> value = Vec<C>::Zero();
  Eigen::Matrix<double, C, D> gradient = Eigen::Matrix<double, C, D>::Zero();
  std::array<Eigen::Matrix<double, D, D>, C> hessian = [] {
    std::array<Eigen::Matrix<double, D, D>, C> h;
    for (auto& m : h)
      m.setZero();
    return h;
  }();
};

/// Jet of a potential: component c of a 3D potential is psi along axis c (psi_x, psi_y, psi_z),
/// the order of PotentialField<3>; the 2D potential has the single stream-function component.
template <int D>
using PotentialJet = Jet<D, potential_components<D>>;
/// Jet of a scalar distance function.
template <int D>
using DistanceJet = Jet<D, 1>;

/// A potential psi(x) in D = P::dimension dimensions: `p.potential(x)` returns its jet.
template <class P>
concept PotentialFunction = requires {
  { P::dimension } -> std::convertible_to<int>;
}
&&GridDimension<P::dimension>&& requires(const P& p, const Vec<P::dimension>& x) {
  { p.potential(x) } -> std::convertible_to<PotentialJet<P::dimension>>;
};

/// A distance d(x) to a boundary, positive on the fluid side (d = 0 on the boundary):
/// `f.distance(x)` returns its jet (value, gradient = unit normal where smooth, Hessian).
template <class F>
concept DistanceFunction = requires {
  { F::dimension } -> std::convertible_to<int>;
}
&&GridDimension<F::dimension>&& requires(const F& f, const Vec<F::dimension>& x) {
  { f.distance(x) } -> std::convertible_to<DistanceJet<F::dimension>>;
};

} // namespace anydim
