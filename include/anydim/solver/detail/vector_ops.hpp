#pragma once
// Parallel BLAS-1 kernels for the Krylov solvers: dot products accumulate in double (so float
// solves keep their residual estimates honest), chunks run through anydim::parallel_for.
#include <anydim/core/parallel.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <Eigen/Core>
#include <type_traits>
#include <vector>

namespace anydim::detail {

inline constexpr std::int64_t vector_chunk = 16384;

inline std::int64_t chunk_count(std::int64_t n) {
  return std::max<std::int64_t>(1, (n + vector_chunk - 1) / vector_chunk);
}

/// f(begin, end) over chunks of [0, n), in parallel.
template <class F>
void for_chunks(std::int64_t n, F&& f) {
  const std::int64_t nc = chunk_count(n);
  parallel_for(
      0, nc, [&](std::int64_t c) { f(c * vector_chunk, std::min(n, (c + 1) * vector_chunk)); }, 1);
}

/// Sum over chunks of g(begin, end) -> double, in parallel; deterministic (fixed chunking and order).
template <class G>
double reduce_chunks(std::int64_t n, G&& g) {
  const std::int64_t nc = chunk_count(n);
  std::vector<double> part(static_cast<std::size_t>(nc), 0.0);
  parallel_for(
      0, nc,
      [&](std::int64_t c) {
        part[static_cast<std::size_t>(c)] = g(c * vector_chunk, std::min(n, (c + 1) * vector_chunk));
      },
      1);
  double s = 0.0;
  for (double v : part)
    s += v;
  return s;
}

template <class T>
double dot(const Eigen::Matrix<T, -1, 1>& a, const Eigen::Matrix<T, -1, 1>& b) {
  return reduce_chunks(a.size(), [&](std::int64_t s, std::int64_t e) {
    if constexpr (std::is_same_v<T, double>) {
      return a.segment(s, e - s).dot(b.segment(s, e - s));
    } else {
      return a.segment(s, e - s).template cast<double>().dot(b.segment(s, e - s).template cast<double>());
    }
  });
}

template <class T>
double squared_norm(const Eigen::Matrix<T, -1, 1>& a) {
  return dot(a, a);
}

/// y += alpha x
template <class T>
void axpy(T alpha, const Eigen::Matrix<T, -1, 1>& x, Eigen::Matrix<T, -1, 1>& y) {
  for_chunks(x.size(),
             [&](std::int64_t s, std::int64_t e) { y.segment(s, e - s) += alpha * x.segment(s, e - s); });
}

/// p = z + beta p
template <class T>
void xpby(const Eigen::Matrix<T, -1, 1>& z, T beta, Eigen::Matrix<T, -1, 1>& p) {
  for_chunks(z.size(), [&](std::int64_t s, std::int64_t e) {
    p.segment(s, e - s) = z.segment(s, e - s) + beta * p.segment(s, e - s);
  });
}

/// y = b - y (in place residual from y = A x)
template <class T>
void residual_in_place(const Eigen::Matrix<T, -1, 1>& b, Eigen::Matrix<T, -1, 1>& y) {
  for_chunks(b.size(), [&](std::int64_t s, std::int64_t e) {
    y.segment(s, e - s) = b.segment(s, e - s) - y.segment(s, e - s);
  });
}

/// First non-finite entry, or -1 (a parallel all-finite scan; the serial search runs only on failure).
template <class T>
std::int64_t first_non_finite(const Eigen::Matrix<T, -1, 1>& v) {
  const double bad = reduce_chunks(
      v.size(), [&](std::int64_t s, std::int64_t e) { return v.segment(s, e - s).allFinite() ? 0.0 : 1.0; });
  if (bad == 0.0) return -1;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return i;
  return -1;
}

/// out = in cast to out's scalar (mixed-precision preconditioning), in parallel; out is resized.
template <class S, class T>
void cast_into(const Eigen::Matrix<S, -1, 1>& in, Eigen::Matrix<T, -1, 1>& out) {
  out.resize(in.size());
  for_chunks(in.size(), [&](std::int64_t s, std::int64_t e) {
    out.segment(s, e - s) = in.segment(s, e - s).template cast<T>();
  });
}

} // namespace anydim::detail
