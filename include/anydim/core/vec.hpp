#pragma once
// Small fixed-size vectors: Eigen for geometry, std::array for integer grid indices.
#include <array>
#include <Eigen/Core>

namespace anydim {

template <int D, class T = double>
using Vec = Eigen::Matrix<T, D, 1>;

template <int D>
using IVec = std::array<int, D>;

using Vec2 = Vec<2>;
using Vec3 = Vec<3>;
using Mat3 = Eigen::Matrix3d;

/// True when every entry of a double matrix or array expression is finite. One vectorised pass:
/// 0 * x is +-0 for every finite x and NaN for an infinite or NaN one, so the sum of 0 * x is 0
/// exactly when all are finite (Eigen's allFinite() evaluates x - x and compares it with itself
/// element by element: 4.5 % of a rod-shell scene's frame on the stencils' 12 x 12 Hessians).
template <class Derived>
[[nodiscard]] bool all_finite(const Eigen::DenseBase<Derived>& m) {
  return (m.derived().array() * 0.0).sum() == 0.0;
}

} // namespace anydim
