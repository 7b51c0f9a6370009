#pragma once
// Ghost layers of potential samples outside the box (thesis §11.2.2, §13.5): the B-spline stencils
// of CurlFlow<D, N> read up to (N + 1) / 2 layers beyond the walls. Rules, applied axis by axis (so
// edges and corners get the tensor-product extension):
//
//  * odd_reflection (default): along an axis whose samples sit ON the wall (a component tangential
//    to that wall), psi(-k) = 2 psi(0) - psi(k): the point reflection through the wall sample. For
//    the first layer this IS the thesis's linear extrapolation; deeper layers (N = 3) continue the
//    reflection instead of the line. Because B-spline weights are symmetric about a sample, the
//    interpolated potential on the wall then equals the discrete wall value exactly: the wall is
//    already exact before ramping and the ramp correction vanishes, so it adds no error. Along an
//    axis whose samples are staggered by h/2 from the wall (the component normal to the wall) the
//    ghosts only enter tangential derivatives (no 1/h amplification) and quadratic extrapolation
//    is used.
//  * linear / quadratic / cubic: the polynomial of that degree through the samples nearest the
//    wall, on every axis: psi(-k) = sum_j L_j(-k) psi(j) (Lagrange basis on the nodes 0..degree).
//
// Accuracy: velocity takes one normal derivative of the tangential components, so a ghost error e
// costs e / h next to the wall. Reflection has e = h^2 psi_nn(wall): second order whenever the
// tangential velocity has no wall-normal shear there (the convergence field of §13.5 and every
// free-slip-symmetric flow), first order in the wall layer otherwise. Quadratic extrapolation has
// e = O(h^3) but leaves the interpolated wall value off by h^2 psi_nn / 8, which the exact-wall
// ramp of width d0 = h turns back into an O(h) velocity correction; bench_curlflow_interp reports
// the measured orders of both. Any ghost values give a divergence-free field (the curl of anything
// is); they only decide accuracy.
#include <anydim/core/errors.hpp>
#include <anydim/grid/form.hpp>

#include <algorithm>
#include <array>

namespace anydim {

/// Ghost-layer rule (see the file comment): polynomial degree 1 (thesis §13.5), 2 or 3 on every axis,
/// or odd reflection through the wall sample (quadratic along staggered axes), the default.
enum class Extrapolation : int { linear = 1, quadratic = 2, cubic = 3, odd_reflection = 4 };

namespace detail::cf {
/// Lagrange weight of node j (nodes 0..p) at t.
inline double lagrange_weight(int p, int j, double t) {
  double w = 1.0;
  for (int m = 0; m <= p; ++m)
    if (m != j) w *= (t - m) / static_cast<double>(j - m);
  return w;
}
} // namespace detail::cf

/// Fills every ghost layer of f by the given rule (polynomial degrees reduced where an axis has
/// fewer samples).
template <int D, class T>
void fill_ghost_layers(Field<D, T>& f, Extrapolation rule = Extrapolation::odd_reflection) {
  const int G = f.ghost();
  if (G == 0) return;
  if (G > 8) raise<input_error>("fill_ghost_layers: ", G, " ghost layers (at most 8)");
  for (int a = 0; a < D; ++a) {
    const int n = f.extent(a);
    const bool reflect = rule == Extrapolation::odd_reflection && !contains(f.orientation(), a) && n >= G + 1;
    const int order = rule == Extrapolation::odd_reflection ? 2 : static_cast<int>(rule);
    if (order < 1 || order > 3) raise<input_error>("fill_ghost_layers: unknown extrapolation rule ", order);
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
    for (int k = 1; k <= G; ++k)
      for (int j = 0; j <= p; ++j)
        wl[k - 1][j] = detail::cf::lagrange_weight(p, j, -k);
    const std::int64_t s = f.stride(a);
    for_each_index<D>(lo, hi, [&](const IVec<D>& r) {
      T* base = &f(r);             // sample 0 along a
      T* top = base + (n - 1) * s; // sample n - 1
      for (int k = 1; k <= G; ++k) {
        T vlo = T(0), vhi = T(0);
        if (reflect) {
          vlo = T(2) * base[0] - base[k * s];
          vhi = T(2) * top[0] - top[-k * s];
        } else {
          for (int j = 0; j <= p; ++j) {
            vlo += static_cast<T>(wl[k - 1][j]) * base[j * s];
            vhi += static_cast<T>(wl[k - 1][j]) * top[-j * s];
          }
        }
        base[-k * s] = vlo;
        top[k * s] = vhi;
      }
    });
  }
}

template <int D, int K, class T>
void fill_ghost_layers(Form<D, K, T>& w, Extrapolation rule = Extrapolation::odd_reflection) {
  for (int c = 0; c < Form<D, K, T>::components; ++c)
    fill_ghost_layers(w[c], rule);
}

} // namespace anydim
