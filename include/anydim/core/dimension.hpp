#pragma once
// Dimension validity concepts (docs/design.md §1.1, 1.6).
//
// A regular grid exists in D = 2 or 3 dimensions; a simplex of dimension K = 1 (rod edge),
// 2 (shell triangle) or 3 (tetrahedron) is embedded in R^3. Everything dimension-generic in
// anydim is constrained by one of these two concepts, so a near miss (D = 4, K = 0) is rejected
// at the point of use with the concept's name in the diagnostic.

#include <type_traits>

namespace anydim {

/// Models: 2, 3. The spatial dimension of a regular (MAC) grid.
template <int D>
concept GridDimension = (D == 2 || D == 3);

/// Models: 1, 2, 3. The intrinsic dimension of a simplex embedded in R^3.
template <int K>
concept SimplexDimension = (K == 1 || K == 2 || K == 3);

/// Calls f(std::integral_constant<int, K>{}) for a simplex dimension known only at run time (a cell
/// read from a file, an entry of a mixed cell list): 1 and 2 as given, anything else as 3, so the
/// caller validates K first.
template <class F>
decltype(auto) with_simplex_dimension(int K, F&& f) {
  if (K == 1) return f(std::integral_constant<int, 1>{});
  if (K == 2) return f(std::integral_constant<int, 2>{});
  return f(std::integral_constant<int, 3>{});
}

/// Ambient dimension every simplex lives in (thesis ch. 4: all models embedded in R^3).
inline constexpr int ambient_dimension = 3;

/// Hard check with a readable message, for class templates that cannot be constrained by a
/// requires-clause (e.g. when used through an alias). Fails to compile for invalid D.
template <int D>
constexpr void static_check_grid_dimension() {
  static_assert(GridDimension<D>, "anydim: grid dimension D must be 2 or 3");
}

/// Binomial coefficient at compile time (number of k-cell orientation sets in D dimensions).
constexpr int binomial(int n, int k) {
  if (k < 0 || k > n) return 0;
  int r = 1;
  for (int i = 1; i <= k; ++i)
    r = r * (n - k + i) / i;
  return r;
}

constexpr int factorial(int n) {
  return n <= 1 ? 1 : n * factorial(n - 1);
}

} // namespace anydim
