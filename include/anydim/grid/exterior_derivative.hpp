#pragma once
// The discrete exterior derivative (coboundary) d : C^K -> C^{K+1} on the cubical complex of a
// Lattice<D>, written once over D and K (docs/design.md §1.1; eq. 10.1, 11.2, 12.3).
//
//   (d w)_T(i) = sum_{a in T} s(a, T) [ w_{T\a}(i + e_a) - w_{T\a}(i) ],  s(a,T) = (-1)^{#{b in T, b < a}}
//
// d o d = 0 exactly (each pair of axes appears twice with opposite signs). The physical operators
// (divergence of MAC velocities, curl of potentials) are `coboundary` with per-component scales.
#include <anydim/core/parallel.hpp>
#include <anydim/grid/form.hpp>

#include <array>

namespace anydim {

/// Calls f(index) for every index of `extent`, in parallel over the slowest axis.
template <int D, class F>
void parallel_for_each_index(const IVec<D>& extent, F&& f) {
  for (int a = 0; a < D; ++a)
    if (extent[a] <= 0) return;
  parallel_for(
      0, extent[D - 1],
      [&](std::int64_t k) {
        IVec<D> lo{}, hi = extent;
        lo[D - 1] = static_cast<int>(k);
        hi[D - 1] = static_cast<int>(k) + 1;
        for_each_index<D>(lo, hi, f);
      },
      1);
}

/// out_T = out_scale[T] * sum_{a in T} s(a,T) in_scale[T\a] (w(i+e_a) - w(i)), over interior indices.
/// Ghost layers of `out` are left untouched.
template <int D, int K, class T>
void coboundary(const Form<D, K, T>& w, Form<D, K + 1, T>& out,
                const std::array<T, Form<D, K, T>::components>& in_scale,
                const std::array<T, Form<D, K + 1, T>::components>& out_scale) {
  using Out = Form<D, K + 1, T>;
  for (int c = 0; c < Out::components; ++c) {
    const OrientationSet Tset = Out::sets[c];
    auto& o = out[c];
    // Gather the (up to D) contributing components: strides and signed scales.
    struct Term {
      const Field<D, T>* f;
      std::int64_t step;
      T coef;
    };
    std::array<Term, D> terms{};
    int nt = 0;
    for (int a = 0; a < D; ++a) {
      if (!contains(Tset, a)) continue;
      const OrientationSet S = Tset & ~(1u << a);
      const int ci = component_index<D>(S);
      terms[nt++] = Term{&w[ci], w[ci].stride(a), T(coboundary_sign(Tset, a)) * in_scale[ci] * out_scale[c]};
    }
    parallel_for_each_index<D>(o.extents(), [&](const IVec<D>& i) {
      T s = T(0);
      for (int t = 0; t < nt; ++t) {
        const std::int64_t off = terms[t].f->offset(i);
        s += terms[t].coef * (terms[t].f->at_offset(off + terms[t].step) - terms[t].f->at_offset(off));
      }
      o(i) = s;
    });
  }
}

/// d : C^K -> C^{K+1} with unit scales.
template <int D, int K, class T>
Form<D, K + 1, T> d(const Form<D, K, T>& w) {
  Form<D, K + 1, T> out(w.lattice());
  std::array<T, Form<D, K, T>::components> in{};
  std::array<T, Form<D, K + 1, T>::components> os{};
  in.fill(T(1));
  os.fill(T(1));
  coboundary(w, out, in, os);
  return out;
}

} // namespace anydim
