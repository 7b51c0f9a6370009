#pragma once
// One level of the multigrid hierarchy of MultigridPCG and its line kernels (matrix-free
// operator, red-black Gauss-Seidel, damped Jacobi, separable transfer passes). Users never name it.
//
// Storage is the level's index box, axis 0 fastest. Link weights are "effective": 0 unless both
// ends are active, 0 on the last layer along their axis; d = sum of incident links + c is the
// diagonal; inv_d = 1/d on active samples with d > 0, else 0 (such samples stay 0 in smoothing).
#include <anydim/core/parallel.hpp>
#include <anydim/core/vec.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace anydim::detail {

template <int D, class T>
struct MgLevel {
  IVec<D> n{};
  std::array<std::int64_t, D> s{};
  std::int64_t size = 0, lines = 0, active_count = 0;
  std::array<std::vector<T>, D> w{};
  std::vector<T> d, inv_d, c; // c: set-up only (cleared afterwards)
  std::vector<std::uint8_t> active;
  std::vector<T> pnorm;   // 1 / (interpolated coarse active indicator), 0 on inactive (transfer to l+1)
  std::vector<T> x, b, r; // work vectors (level 0 uses the caller's b and x)
  std::array<std::vector<T>, D> tmp{}; // transfer intermediates (index 1 .. D-1)
  std::vector<T> zeros;                // n[0] zeros: the missing neighbour line at box walls

  void resize(const IVec<D>& extent) {
    n = extent;
    std::int64_t st = 1;
    for (int a = 0; a < D; ++a) {
      s[a] = st;
      st *= n[a];
    }
    size = st;
    lines = size / n[0];
    for (int a = 0; a < D; ++a)
      w[a].assign(static_cast<std::size_t>(size), T(0));
    d.assign(static_cast<std::size_t>(size), T(0));
    inv_d.assign(static_cast<std::size_t>(size), T(0));
    c.assign(static_cast<std::size_t>(size), T(0));
    active.assign(static_cast<std::size_t>(size), 0);
    zeros.assign(static_cast<std::size_t>(n[0]), T(0));
  }
  /// d and inv_d from w and c.
  void finish_diagonal() {
    active_count = 0;
    for (std::int64_t o = 0; o < size; ++o)
      active_count += active[static_cast<std::size_t>(o)] ? 1 : 0;
    parallel_for(
        0, lines,
        [&](std::int64_t l) {
          const std::int64_t o0 = l * n[0];
          std::array<bool, D> has_prev{};
          std::int64_t r = l;
          for (int a = 1; a < D; ++a) {
            has_prev[a] = r % n[a] > 0;
            r /= n[a];
          }
          for (int k = 0; k < n[0]; ++k) {
            const auto u = static_cast<std::size_t>(o0 + k);
            if (!active[u]) {
              d[u] = inv_d[u] = T(0);
              continue;
            }
            T sum = c[u] + w[0][u] + (k > 0 ? w[0][u - 1] : T(0));
            for (int a = 1; a < D; ++a)
              sum += w[a][u] + (has_prev[a] ? w[a][u - static_cast<std::size_t>(s[a])] : T(0));
            d[u] = sum;
            inv_d[u] = sum > T(0) ? T(1) / sum : T(0);
          }
        },
        16);
  }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t b_ = 0;
    auto add = [&](const auto& v) { b_ += v.capacity() * sizeof(v[0]); };
    for (int a = 0; a < D; ++a)
      add(w[a]), add(tmp[a]);
    add(d), add(inv_d), add(c), add(active), add(pnorm), add(x), add(b), add(r), add(zeros);
    return b_;
  }
};

/// Per line of the box (fixed indices along axes >= 1): pointers to the weights and x of the
/// neighbouring lines (the zero line where the box ends).
template <int D, class T>
struct LineNeighbours {
  std::array<const T*, D> wl{}, xl{}, wh{}, xh{};
  int parity = 0; // sum of the line's indices along axes >= 1
  LineNeighbours(const MgLevel<D, T>& L, const T* x, std::int64_t line) {
    const std::int64_t o0 = line * L.n[0];
    std::int64_t r = line;
    for (int a = 1; a < D; ++a) {
      const int ia = static_cast<int>(r % L.n[a]);
      r /= L.n[a];
      parity += ia;
      if (ia > 0) {
        wl[a] = L.w[a].data() + o0 - L.s[a];
        xl[a] = x + o0 - L.s[a];
      } else {
        wl[a] = xl[a] = L.zeros.data();
      }
      if (ia + 1 < L.n[a]) {
        wh[a] = L.w[a].data() + o0;
        xh[a] = x + o0 + L.s[a];
      } else {
        wh[a] = xh[a] = L.zeros.data();
      }
    }
  }
  [[nodiscard]] T sum(int k) const {
    T acc = T(0);
    for (int a = 1; a < D; ++a)
      acc += wl[a][k] * xl[a][k] + wh[a][k] * xh[a][k];
    return acc;
  }
};

inline constexpr std::int64_t line_grain = 8;

/// f(offset, (A x)_offset) for every sample of the level.
template <int D, class T, class F>
void level_rows(const MgLevel<D, T>& L, const T* x, F&& f) {
  const int n0 = L.n[0];
  parallel_for(
      0, L.lines,
      [&](std::int64_t l) {
        const std::int64_t o0 = l * n0;
        const LineNeighbours<D, T> nb(L, x, l);
        const T* w0 = L.w[0].data() + o0;
        const T* xc = x + o0;
        const T* d = L.d.data() + o0;
        if (n0 == 1) {
          f(o0, d[0] * xc[0] - nb.sum(0));
          return;
        }
        f(o0, d[0] * xc[0] - w0[0] * xc[1] - nb.sum(0));
        for (int k = 1; k < n0 - 1; ++k)
          f(o0 + k, d[k] * xc[k] - w0[k - 1] * xc[k - 1] - w0[k] * xc[k + 1] - nb.sum(k));
        f(o0 + n0 - 1, d[n0 - 1] * xc[n0 - 1] - w0[n0 - 2] * xc[n0 - 2] - nb.sum(n0 - 1));
      },
      line_grain);
}

/// One colour of red-black Gauss-Seidel (colour 0: even index sum) on the lines [l0, l1), in place.
template <int D, class T>
void level_rb_lines(const MgLevel<D, T>& L, const T* b, T* x, int colour, std::int64_t l0, std::int64_t l1) {
  const int n0 = L.n[0];
  parallel_for(
      l0, l1,
      [&](std::int64_t l) {
        const std::int64_t o0 = l * n0;
        const LineNeighbours<D, T> nb(L, x, l);
        const T* w0 = L.w[0].data() + o0;
        T* xc = x + o0;
        const T* bc = b + o0;
        const T* id = L.inv_d.data() + o0;
        int k = (colour + nb.parity) & 1;
        if (k == 0) {
          xc[0] = id[0] * (bc[0] + (n0 > 1 ? w0[0] * xc[1] : T(0)) + nb.sum(0));
          k = 2;
        }
        for (; k < n0 - 1; k += 2)
          xc[k] = id[k] * (bc[k] + w0[k - 1] * xc[k - 1] + w0[k] * xc[k + 1] + nb.sum(k));
        if (k == n0 - 1 && k > 0) xc[k] = id[k] * (bc[k] + w0[k - 1] * xc[k - 1] + nb.sum(k));
      },
      line_grain);
}

/// One red-black Gauss-Seidel sweep: colour `first` on every sample, then the other colour.
/// Fused as a wavefront over slabs of the last axis (colour `first` on slab [p, p+B), then the
/// other colour on [p-1, p+B-1), whose neighbours of colour `first` are all final), so each
/// slab is read from memory once per sweep instead of twice. Same result as two full passes.
template <int D, class T>
void level_rb_sweep(const MgLevel<D, T>& L, const T* b, T* x, int first) {
  const int nl = L.n[D - 1];
  const std::int64_t per_plane = L.lines / nl; // lines in one slab layer (1 in 2D)
  const int B =
      static_cast<int>(std::max<std::int64_t>(1, 16384 / std::max<std::int64_t>(1, L.n[0] * per_plane)));
  for (int p = 0; p < nl + B; p += B) {
    if (p < nl) level_rb_lines(L, b, x, first, p * per_plane, std::min(p + B, nl) * per_plane);
    const int q0 = std::max(p - 1, 0), q1 = std::min(p + B - 1, nl);
    if (q0 < q1) level_rb_lines(L, b, x, 1 - first, q0 * per_plane, q1 * per_plane);
  }
}

/// Separable transfer passes over one axis a. The box is viewed as (outer, axis a, inner) with
/// inner = prod_{b<a} n_b contiguous.
struct AxisView {
  std::int64_t inner = 1, outer = 1;
  int n = 1;
};
template <int D>
AxisView axis_view(const IVec<D>& e, int a) {
  AxisView v;
  for (int b = 0; b < a; ++b)
    v.inner *= e[b];
  for (int b = a + 1; b < D; ++b)
    v.outer *= e[b];
  v.n = e[a];
  return v;
}

/// out (coarse along a, nc = ceil(n/2)) = transpose of linear cell-centred interpolation along a,
/// scaled by 1/2: J <- 3/8 (in[2J] + in[2J+1]) + 1/8 (in[2J-1] + in[2J+2]) (terms outside dropped).
template <class T>
void restrict_axis(const T* in, const AxisView& v, T* out) {
  const int n = v.n, nc = (n + 1) / 2;
  const std::int64_t inner = v.inner;
  parallel_for(
      0, v.outer,
      [&](std::int64_t o) {
        const T* src = in + o * n * inner;
        T* dst = out + o * nc * inner;
        if (inner == 1) { // contiguous axis: a scalar 4-tap filter with boundary taps peeled
          for (int J = 0; J < nc; ++J) {
            const int f = 2 * J;
            T acc = T(0.375) * src[f];
            if (f + 1 < n) acc += T(0.375) * src[f + 1];
            if (f >= 1) acc += T(0.125) * src[f - 1];
            if (f + 2 < n) acc += T(0.125) * src[f + 2];
            dst[J] = acc;
          }
          return;
        }
        for (int J = 0; J < nc; ++J) {
          const int f = 2 * J;
          const T* s0 = src + f * inner;
          T* d = dst + J * inner;
          if (f >= 1 && f + 2 < n) { // interior: all four taps
            const T* sm = s0 - inner;
            const T* s1 = s0 + inner;
            const T* sp = s0 + 2 * inner;
            for (std::int64_t i = 0; i < inner; ++i)
              d[i] = T(0.375) * (s0[i] + s1[i]) + T(0.125) * (sm[i] + sp[i]);
          } else {
            for (std::int64_t i = 0; i < inner; ++i) {
              T acc = T(0.375) * s0[i];
              if (f + 1 < n) acc += T(0.375) * s0[i + inner];
              if (f >= 1) acc += T(0.125) * s0[i - inner];
              if (f + 2 < n) acc += T(0.125) * s0[i + 2 * inner];
              d[i] = acc;
            }
          }
        }
      },
      std::max<std::int64_t>(1, 8192 / std::max<std::int64_t>(1, n * inner)));
}

/// Linear cell-centred interpolation along a, from nc = vc.n samples to nf (nc = ceil(nf/2)):
/// f <- 3/4 in[f/2] + 1/4 in[f/2 -+ 1] (the neighbour on f's side; dropped outside the box).
/// g(offset_out, value) receives each value (an assignment or a fused accumulation).
template <class T, class G>
void prolong_axis(const T* in, const AxisView& vc, int nf, G&& g) {
  const int nc = vc.n;
  const std::int64_t inner = vc.inner;
  parallel_for(
      0, vc.outer,
      [&](std::int64_t o) {
        const T* src = in + o * nc * inner;
        const std::int64_t base = o * nf * inner;
        if (inner == 1) { // contiguous axis
          for (int J = 0; J < nc; ++J) {
            const T c = T(0.75) * src[J];
            g(base + 2 * J, c + (J > 0 ? T(0.25) * src[J - 1] : T(0)));
            if (2 * J + 1 < nf) g(base + 2 * J + 1, c + (J + 1 < nc ? T(0.25) * src[J + 1] : T(0)));
          }
          return;
        }
        for (int J = 0; J < nc; ++J) {
          const T* s0 = src + J * inner;
          const std::int64_t o0 = base + 2 * J * inner, o1 = o0 + inner;
          const bool lo = J > 0, hi = J + 1 < nc, second = 2 * J + 1 < nf;
          if (lo && hi) { // interior: both children, both neighbours
            const T* sl = s0 - inner;
            const T* sh = s0 + inner;
            for (std::int64_t i = 0; i < inner; ++i) {
              g(o0 + i, T(0.75) * s0[i] + T(0.25) * sl[i]);
              g(o1 + i, T(0.75) * s0[i] + T(0.25) * sh[i]);
            }
          } else {
            for (std::int64_t i = 0; i < inner; ++i) {
              g(o0 + i, T(0.75) * s0[i] + (lo ? T(0.25) * s0[i - inner] : T(0)));
              if (second) g(o1 + i, T(0.75) * s0[i] + (hi ? T(0.25) * s0[i + inner] : T(0)));
            }
          }
        }
      },
      std::max<std::int64_t>(1, 8192 / std::max<std::int64_t>(1, nf * inner)));
}

} // namespace anydim::detail
