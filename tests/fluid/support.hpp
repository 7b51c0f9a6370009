#pragma once
// Shared helpers of the fluid tests.
#include <anydim/grid/lattice.hpp>
// linked with anydim::precompiled: the library's potential solvers, interpolants and smoke solvers
#include <anydim/precompiled/fluid.hpp>

#include "../support/dim.hpp"
#include <cmath>
#include <vector>

namespace anydim::test {

template <int D>
Lattice<D> box_lattice(int n, double width = 1.0) {
  IVec<D> c{};
  c.fill(n);
  return Lattice<D>(c, width / n);
}

/// Least-squares slope of log(err) over log(h).
inline double fitted_order(const std::vector<double>& h, const std::vector<double>& e) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(h.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double x = std::log(h[k]), y = std::log(e[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

} // namespace anydim::test
