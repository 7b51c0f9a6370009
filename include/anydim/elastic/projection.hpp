#pragma once
// Projection of small symmetric element Hessians to positive semi-definite (docs/design.md §1.8).
//
// Newton on the incremental potential needs a descent direction; per-element projection makes the
// assembled Hessian PSD whatever the configuration (Teran et al. 2005). `clamp` sets negative
// eigenvalues to zero, `absolute` replaces them by their magnitude, `none` keeps the exact Hessian.
#include <anydim/core/symmetric_eigen.hpp>

#include <cmath>

#include <Eigen/Core>

namespace anydim {

enum class HessianProjection { none, clamp, absolute };

namespace detail {
/// The eigenvalue rule on a symmetric matrix of any size through ONE small dense eigensolver
/// (core/symmetric_eigen.hpp: plain loops, per-thread storage reused across calls, no allocation
/// once warm), whatever the stencil sizes of a scene. Only the negative eigenpairs change H:
/// H <- H - c lambda_k q_k q_k^T with c = 1 (clamp: lambda_k -> 0) or 2 (absolute: -> -lambda_k),
/// equal to Q diag(lambda') Q^T and exact on the non-negative part; the lower triangle is read and
/// the changed H is exactly symmetric. True when an eigenvalue was negative (H changed). A matrix with a
/// non-finite entry is left as it is (false): the caller's finiteness check reports it. A template, so a TU
/// that never projects compiles nothing.
template <int = 0>
bool project_psd_dynamic(Eigen::Ref<Eigen::MatrixXd> H, HessianProjection mode) {
  if (mode == HessianProjection::none) return false;
  const auto n = static_cast<int>(H.rows());
  thread_local SymmetricEigen es;
  // the full decomposition at once, read in place: an eigenvalues-only first pass measured 2.8 us
  // against 3.3 us for the whole decomposition (n = 9), so it would save little on a PSD stencil and
  // make an indefinite one pay nearly twice
  if (!symmetric_eigen_strided(H.data(), n, static_cast<int>(H.outerStride()), es)) return false;
  const double c = mode == HessianProjection::clamp ? 1.0 : 2.0;
  bool changed = false;
  for (int k = 0; k < n && es.lambda[static_cast<std::size_t>(k)] < 0.0; ++k) { // ascending
    changed = true;
    const double s = -c * es.lambda[static_cast<std::size_t>(k)];
    for (int j = 0; j < n; ++j) {
      const double qj = s * es.vector(j, k);
      for (int i = j; i < n; ++i)
        H(i, j) += es.vector(i, k) * qj;
    }
  }
  if (changed) // the lower triangle was read and updated; the result is exactly symmetric
    for (int j = 0; j < n; ++j)
      for (int i = j + 1; i < n; ++i)
        H(j, i) = H(i, j);
  return changed;
}
} // namespace detail

/// Projects the symmetric matrix H in place through its symmetric eigendecomposition: negative
/// eigenvalues become 0 (`clamp`) or their magnitude (`absolute`).
template <int N>
void project_psd(Eigen::Matrix<double, N, N>& H, HessianProjection mode) {
  detail::project_psd_dynamic(H, mode);
}

/// Same result as project_psd<3P> for the Hessian of a translation-invariant energy of P points
/// (H annihilates the three rigid translations), at the cost of a (3P - 3)-dimensional eigenproblem:
/// with the orthonormal Helmert basis W (P x (P-1), columns orthogonal to (1, ..., 1)) and
/// Q = W (x) I_3, H = Q (Q^T H Q) Q^T exactly, and the translations are eigenvectors of eigenvalue 0,
/// which neither clamp nor absolute changes. The caller guarantees translation invariance.
template <int P>
void project_psd_translation_invariant(Eigen::Matrix<double, 3 * P, 3 * P>& H, HessianProjection mode) {
  static_assert(P >= 2);
  if (mode == HessianProjection::none) return;
  constexpr int R = 3 * (P - 1);
  // Helmert basis: w_k = (1, ..., 1, -k, 0, ..., 0) / sqrt(k (k + 1)), k = 1 .. P-1
  static const Eigen::Matrix<double, 3 * P, R> Q = [] {
    Eigen::Matrix<double, 3 * P, R> q = Eigen::Matrix<double, 3 * P, R>::Zero();
    for (int k = 1; k < P; ++k) {
      const double s = 1.0 / std::sqrt(static_cast<double>(k * (k + 1)));
      for (int i = 0; i <= k; ++i)
        for (int c = 0; c < 3; ++c)
          q(3 * i + c, 3 * (k - 1) + c) = (i < k ? 1.0 : -static_cast<double>(k)) * s;
    }
    return q;
  }();
  // coefficient-based (lazy) products: at these sizes (e.g. 9 x 12 x 12) Eigen's default would
  // take its blocked GEMM path, ~3 s of compile time per product shape for no run-time gain
  const Eigen::Matrix<double, R, 3 * P> QtH = Q.transpose().lazyProduct(H);
  Eigen::Matrix<double, R, R> Hr = QtH.lazyProduct(Q);
  if (detail::project_psd_dynamic(Hr, mode)) {
    const Eigen::Matrix<double, 3 * P, R> QHr = Q.lazyProduct(Hr);
    H.noalias() = QHr.lazyProduct(Q.transpose());
  }
}

inline const char* to_string(HessianProjection p) {
  switch (p) {
  case HessianProjection::none:
    return "none";
  case HessianProjection::clamp:
    return "clamp";
  case HessianProjection::absolute:
    return "absolute";
  }
  return "?";
}

} // namespace anydim
