#pragma once
// Direct staggered multilinear interpolation of MAC face velocities (bilinear in 2D, trilinear in
// 3D): each component u_a is interpolated linearly from its own face samples (thesis §9.4, ch. 10).
// Pointwise it is NOT divergence free (eq. 9.25-9.26): its analytic divergence is O(1) inside cells
// even when the discrete divergence is zero. This is the baseline Curl-Flow is compared against and
// the interpolant of semi-Lagrangian velocity advection. Queries outside the samples are clamped
// (constant extrapolation of each component beyond its last sample).
#include <anydim/core/velocity_field.hpp>
#include <anydim/grid/mac.hpp>
#include <anydim/kernel/stencil.hpp>

namespace anydim {

template <int D>
requires GridDimension<D>
class MacMultilinear {
public:
  static constexpr int dimension = D;
  using Stencil = UniformStencil<D, 1>;

  explicit MacMultilinear(const FaceField<D>& u) : u_(&u) {}

  [[nodiscard]] Vec<D> velocity(const Vec<D>& x) const {
    Vec<D> v;
    for (int a = 0; a < D; ++a)
      v[a] = Stencil::template evaluate_clamped<0>(normal_component(*u_, a), x).value;
    return v;
  }
  /// J_ab = d u_a / d x_b (piecewise constant in the axis being differentiated).
  [[nodiscard]] Eigen::Matrix<double, D, D> jacobian(const Vec<D>& x) const {
    Eigen::Matrix<double, D, D> J;
    for (int a = 0; a < D; ++a)
      J.row(a) = Stencil::template evaluate_clamped<1>(normal_component(*u_, a), x).gradient.transpose();
    return J;
  }
  [[nodiscard]] const FaceField<D>& faces() const { return *u_; }

private:
  const FaceField<D>* u_;
};

} // namespace anydim
