#pragma once
// Ghost layers of potential samples outside the box (thesis §11.2.2, §13.5): the B-spline stencils
// of CurlFlow<D, N> read up to (N + 1) / 2 layers beyond the walls. The thesis extrapolates them
// linearly. We extrapolate with the polynomial of degree `order` through the order + 1 samples
// nearest the wall, axis by axis (so edges and corners get the tensor-product extrapolation):
//
//   psi(-k) = sum_{j = 0..order} L_j(-k) psi(j),   L_j the Lagrange basis on the nodes 0..order.
//
// Why quadratic by default: velocity is a derivative of psi, so a ghost error e costs e / h in
// velocity. Linear extrapolation has e = O(h^2 psi_nn) -- first-order velocity in the wall layer
// unless psi_nn happens to vanish at the wall (the convergence "dip" of Table 13.5) -- while
// quadratic extrapolation has e = O(h^3): second-order velocity up to the wall. Any ghost values
// give a divergence-free field (the curl of anything is); they only decide accuracy.
#include <anydim/core/errors.hpp>
#include <anydim/grid/form.hpp>

#include <algorithm>
#include <array>

namespace anydim {

/// Polynomial degree of the ghost-layer extrapolation: 1 = linear (thesis §13.5), 2 = quadratic
/// (default: second-order velocity up to the wall), 3 = cubic.
enum class Extrapolation : int { linear = 1, quadratic = 2, cubic = 3 };

namespace detail::cf {
/// Lagrange weight of node j (nodes 0..p) at t.
inline double lagrange_weight(int p, int j, double t) {
  double w = 1.0;
  for (int m = 0; m <= p; ++m)
    if (m != j) w *= (t - m) / static_cast<double>(j - m);
  return w;
}
} // namespace detail::cf

/// Fills every ghost layer of f by polynomial extrapolation of the given degree (reduced where an
/// axis has fewer samples). Throws input_error for a degree outside 1..3.
template <int D, class T>
void fill_ghost_layers(Field<D, T>& f, Extrapolation rule = Extrapolation::quadratic) {
  const int order = static_cast<int>(rule);
  if (order < 1 || order > 3)
    raise<input_error>("fill_ghost_layers: extrapolation degree ", order, " not in 1..3");
  const int G = f.ghost();
  if (G == 0) return;
  for (int a = 0; a < D; ++a) {
    const int n = f.extent(a);
    const int p = std::min(order, n - 1);
    // Rows: axes below a span their ghosts (already filled), axes above a the interior.
    IVec<D> lo{}, hi{};
    for (int b = 0; b < D; ++b) {
      lo[b] = b < a ? -G : 0;
      hi[b] = b < a ? f.extent(b) + G : f.extent(b);
    }
    lo[a] = 0;
    hi[a] = 1;
    std::array<std::array<double, 4>, 8> wl{};
    for (int k = 1; k <= G && k <= 8; ++k)
      for (int j = 0; j <= p; ++j)
        wl[k - 1][j] = detail::cf::lagrange_weight(p, j, -k);
    const std::int64_t s = f.stride(a);
    for_each_index<D>(lo, hi, [&](const IVec<D>& r) {
      T* base = &f(r);             // sample 0 along a
      T* top = base + (n - 1) * s; // sample n - 1
      for (int k = 1; k <= G; ++k) {
        T vlo = T(0), vhi = T(0);
        for (int j = 0; j <= p; ++j) {
          vlo += static_cast<T>(wl[k - 1][j]) * base[j * s];
          vhi += static_cast<T>(wl[k - 1][j]) * top[-j * s];
        }
        base[-k * s] = vlo;
        top[k * s] = vhi;
      }
    });
  }
}

template <int D, int K, class T>
void fill_ghost_layers(Form<D, K, T>& w, Extrapolation rule = Extrapolation::quadratic) {
  for (int c = 0; c < Form<D, K, T>::components; ++c)
    fill_ghost_layers(w[c], rule);
}

} // namespace anydim
