#pragma once
// The Scalar concept: what energies and kernels are generic over (double, float, dual numbers).
#include <concepts>
#include <type_traits>

namespace anydim {

/// A field-like arithmetic type: closed under + - * / with itself, constructible from double.
/// Models: float, double, long double, anydim::Dual<...> (elastic/dual.hpp).
template <class T>
concept Scalar = std::regular<T> && std::constructible_from<T, double> && requires(T a, T b) {
  { a + b } -> std::convertible_to<T>;
  { a - b } -> std::convertible_to<T>;
  { a * b } -> std::convertible_to<T>;
  { a / b } -> std::convertible_to<T>;
  { -a } -> std::convertible_to<T>;
};

/// A built-in IEEE floating-point type (storage type of fields and sparse solvers).
template <class T>
concept Real = std::floating_point<T>;

} // namespace anydim
