#pragma once
// Projection of small symmetric element Hessians to positive semi-definite (DESIGN 1.8).
//
// Newton on the incremental potential needs a descent direction; per-element projection makes the
// assembled Hessian PSD whatever the configuration (Teran et al. 2005). `clamp` sets negative
// eigenvalues to zero, `absolute` replaces them by their magnitude, `none` keeps the exact Hessian.
#include <Eigen/Eigenvalues>

namespace anydim {

enum class HessianProjection { none, clamp, absolute };

/// Projects the symmetric matrix H in place through its symmetric eigendecomposition.
template <int N>
void project_psd(Eigen::Matrix<double, N, N>& H, HessianProjection mode) {
  if (mode == HessianProjection::none) return;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(H);
  auto lambda = es.eigenvalues();
  bool changed = false;
  for (int i = 0; i < lambda.size(); ++i) {
    if (lambda[i] < 0.0) {
      lambda[i] = (mode == HessianProjection::clamp) ? 0.0 : -lambda[i];
      changed = true;
    }
  }
  if (changed) H = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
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
