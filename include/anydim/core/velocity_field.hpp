#pragma once
// The VelocityField concept: what particle tracing, advection and the experiments are generic over.
// Direct interpolants (baseline/), Curl-Flow (curlflow/) and procedural fields (Curl-Noise) model it,
// so a tracer never knows which interpolant it samples (thesis §13: same data, different interpolants).
#include <anydim/core/dimension.hpp>
#include <anydim/core/vec.hpp>

#include <concepts>

namespace anydim {

/// A steady velocity field in D = F::dimension dimensions: `f.velocity(x)` returns the velocity at x.
template <class F>
concept VelocityField = requires {
  { F::dimension } -> std::convertible_to<int>;
}
&&GridDimension<F::dimension>&& requires(const F& f, const Vec<F::dimension>& x) {
  { f.velocity(x) } -> std::convertible_to<Vec<F::dimension>>;
};

/// A velocity field that also provides its Jacobian J_ab = d u_a / d x_b (trace = analytic divergence).
template <class F>
concept VelocityFieldWithJacobian = VelocityField<F> && requires(const F& f, const Vec<F::dimension>& x) {
  { f.jacobian(x) } -> std::convertible_to<Eigen::Matrix<double, F::dimension, F::dimension>>;
};

} // namespace anydim
