#pragma once
// One level of the multigrid hierarchy of MultigridPCG and its line kernels (matrix-free
// operator, red-black Gauss-Seidel, damped Jacobi, separable transfer passes). Users never name it.
//
// Storage is the level's index box, axis 0 fastest. Link weights are "effective": 0 unless both
// ends are active, 0 on the last layer along their axis; d = sum of incident links + c is the
// diagonal; inv_d = 1/d on active samples with d > 0, else 0 (such samples stay 0 in smoothing).
#include <anydim/core/parallel.hpp>
#include <anydim/core/vec.hpp>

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
    for (std::int64_t o = 0; o < size; ++o) {
      const auto u = static_cast<std::size_t>(o);
      if (!active[u]) {
        d[u] = inv_d[u] = T(0);
        continue;
      }
      ++active_count;
      T sum = c[u];
      std::int64_t r = o;
      for (int a = 0; a < D; ++a) {
        const int ia = static_cast<int>(r % n[a]);
        r /= n[a];
        sum += w[a][u];
        if (ia > 0) sum += w[a][u - static_cast<std::size_t>(s[a])];
      }
      d[u] = sum;
      inv_d[u] = sum > T(0) ? T(1) / sum : T(0);
    }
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

/// One colour of red-black Gauss-Seidel (colour 0: even index sum), in place on x.
template <int D, class T>
void level_rb_colour(const MgLevel<D, T>& L, const T* b, T* x, int colour) {
  const int n0 = L.n[0];
  parallel_for(
      0, L.lines,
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
  const int nc = (v.n + 1) / 2;
  parallel_for(
      0, v.outer * nc,
      [&](std::int64_t q) {
        const std::int64_t o = q / nc;
        const int J = static_cast<int>(q % nc);
        T* dst = out + q * v.inner;
        auto src = [&](int f) { return in + (o * v.n + f) * v.inner; };
        const T* s0 = src(2 * J);
        const T* s1 = 2 * J + 1 < v.n ? src(2 * J + 1) : nullptr;
        const T* sm = 2 * J - 1 >= 0 ? src(2 * J - 1) : nullptr;
        const T* sp = 2 * J + 2 < v.n ? src(2 * J + 2) : nullptr;
        for (std::int64_t i = 0; i < v.inner; ++i) {
          T acc = T(0.375) * s0[i];
          if (s1) acc += T(0.375) * s1[i];
          if (sm) acc += T(0.125) * sm[i];
          if (sp) acc += T(0.125) * sp[i];
          dst[i] = acc;
        }
      },
      std::max<std::int64_t>(1, 4096 / std::max<std::int64_t>(1, v.inner)));
}

/// out (fine along a, nf samples) = linear cell-centred interpolation of in (nc = ceil(nf/2))
/// along a: f <- 3/4 in[f/2] + 1/4 in[f/2 -+ 1] (the neighbour on f's side; dropped outside).
/// g(offset_out, value) receives each value (assignment or a fused accumulation).
template <class T, class G>
void prolong_axis(const T* in, const AxisView& vc, int nf, G&& g) {
  const int nc = vc.n;
  parallel_for(
      0, vc.outer * nf,
      [&](std::int64_t q) {
        const std::int64_t o = q / nf;
        const int f = static_cast<int>(q % nf);
        const int J = f / 2;
        const int nbr = (f % 2 == 0) ? J - 1 : J + 1;
        const T* s0 = in + (o * nc + J) * vc.inner;
        const T* s1 = (nbr >= 0 && nbr < nc) ? in + (o * nc + nbr) * vc.inner : nullptr;
        const std::int64_t base = q * vc.inner;
        if (s1)
          for (std::int64_t i = 0; i < vc.inner; ++i)
            g(base + i, T(0.75) * s0[i] + T(0.25) * s1[i]);
        else
          for (std::int64_t i = 0; i < vc.inner; ++i)
            g(base + i, T(0.75) * s0[i]);
      },
      std::max<std::int64_t>(1, 4096 / std::max<std::int64_t>(1, vc.inner)));
}

} // namespace anydim::detail
