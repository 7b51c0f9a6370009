#pragma once
// Concept of a 1D interpolation kernel with a static interface (STYLE: OpenVDB Sampler<Order>).
#include <array>
#include <concepts>
#include <cstddef>

namespace anydim {

/// A separable 1D kernel: compile-time degree and support (samples touched), the base-index rule
/// and weights / derivative weights for the local parameter. Models: BSpline<N> for N >= 1.
template <class K>
concept Kernel1D = requires(double x, int b) {
  { K::degree } -> std::convertible_to<int>;
  { K::support } -> std::convertible_to<int>;
  { K::base(x) } -> std::same_as<int>;
  { K::local(x, b) } -> std::convertible_to<double>;
  { K::template weights<0>(x)[0] } -> std::convertible_to<double>;
  { K::template weights<1>(x)[0] } -> std::convertible_to<double>;
  requires std::tuple_size<decltype(K::template weights<0>(x))>::value == static_cast<std::size_t>(K::support);
};

} // namespace anydim
