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

} // namespace anydim
