#pragma once
// The hyperelastic energy density concept of the single simplex element (docs/design.md §1.6).
#include <anydim/core/dimension.hpp>
#include <anydim/elastic/projection.hpp>

#include <concepts>
#include <Eigen/Core>

namespace anydim {

/// Psi(F), its first derivative P = dPsi/dF (3 x K) and second derivative dP/dF with respect to
/// vec(F) (column-major, 3K x 3K) at one deformation gradient.
template <int K>
struct DensityDerivatives {
  double psi = 0.0;
  Eigen::Matrix<double, 3, K> P;
  Eigen::Matrix<double, 3 * K, 3 * K> dP;
};

/// An energy density per unit rest K-volume of a K-simplex embedded in R^3, as a function of the
/// 3 x K deformation gradient F = Dc Dr^-1 (eq. 4.7-4.9). `admissible(F)` is false where the density
/// is undefined (e.g. J <= 0 for a density with log J); the element energy is vol_K * Psi(F).
template <class D, int K>
concept HyperelasticDensity = SimplexDimension<K> && std::copy_constructible<D> &&
    requires(const D& d, const Eigen::Matrix<double, 3, K>& F, bool hessian, DensityDerivatives<K>& out) {
  { d.energy(F) } -> std::convertible_to<double>;
  d.derivatives(F, hessian, out);
  { d.admissible(F) } -> std::same_as<bool>;
};

/// A density that projects its own dP to PSD (cheaper than the generic eigendecomposition, e.g.
/// StVK clamps only its stress term). Optional: SimplexEnergy falls back to project_psd otherwise.
template <class D, int K>
concept SelfProjectingDensity = HyperelasticDensity<D, K> &&
    requires(const D& d, const Eigen::Matrix<double, 3, K>& F, DensityDerivatives<K>& out,
             HessianProjection p) {
  d.project(F, p, out);
};

} // namespace anydim
