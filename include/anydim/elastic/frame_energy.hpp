#pragma once
// Exact gradient and Hessian of an energy of two orthonormal frames (docs/design.md §1.7), used by the
// discrete-elastic-rod joint (two edges' material frames, eq. 4.4-4.6) and by every connection
// energy (two sides' frames, thesis §5.1-5.2).
//
// Setting: frames F_A(p_A), F_B(p_B) (columns m1, m2, m3), each an EXACTLY orthonormal function of
// its side's P local DOFs, and an energy E(F_A, F_B) written once as a template over the scalar.
// Instead of differentiating E as a function of 18 free numbers (a Dual<18>, 171 packed Hessian
// entries per operation), E is differentiated over the 6 rotation-vector perturbations
//   F(phi) = exp([phi]) F,  m_i(phi) = m_i + phi x m_i + 1/2 phi x (phi x m_i) + O(|phi|^3)
// with a Dual<6> at phi = 0 (the truncated series is exact to second order: g~ = dE/dphi and
// H~ = d2E/dphi2 are exact). With phi(p) = log(F(p) F(p0)^T) (so E(F(p)) = E~(phi(p)) exactly),
// the skew part of log(I + X) = X - X^2/2 + ... is that of X to second order (X^2 is symmetric at
// first order), hence
//   dphi/dp_j      = 1/2 sum_i m_i x dm_i/dp_j              (the angular velocity of the frame)
//   d2phi/dp_j dp_k = 1/2 sum_i m_i x d2m_i/dp_j dp_k
// and, with w = Omega^T g~ (w_{3i+c} = 1/2 (g~ x m_i)_c, Omega = [1/2 [m_1]x, 1/2 [m_2]x, 1/2 [m_3]x]),
//   grad = Jphi^T g~,   Hess = Jphi^T H~ Jphi + sum_r w_r d2F_r/dp2.
// The frames' first and second derivatives come from Dual<P> over each side's local DOFs (P small:
// a rod edge has 7). Requirement: each frame is orthonormal as a function (unit(), cross products,
// rotations), which every rod, shell, solid and edge frame here is by construction.
#include <anydim/elastic/dual.hpp>
#include <anydim/elastic/rod_frames.hpp>

#include <array>
#include <cmath>
#include <Eigen/Core>
#include <utility>

namespace anydim {

/// Three directors {m1, m2, m3} (connect/frame.hpp names the same type Frame<T>).
template <class T>
using DirectorFrame = std::array<Vec3T<T>, 3>;

namespace detail {

/// The frame f perturbed by the rotation vector phi = (variables offset .. offset + 2) of Dual<N>,
/// evaluated at phi = 0 to second order: m_i + phi x m_i + 1/2 phi x (phi x m_i). Each component is
/// a quadratic in phi, so its Dual is written down instead of multiplied out (three Dual cross
/// products per director were 12 % of a rod-shell scene's step): with
/// 1/2 phi x (phi x m) = 1/2 (phi (phi . m) - m |phi|^2),
///   d m_c / d phi_k           = (e_k x m)_c,
///   d2 m_c / d phi_k d phi_l  = 1/2 (delta_ck m_l + delta_cl m_k) - m_c delta_kl.
template <int N>
DirectorFrame<Dual<N>> perturbed_frame(const DirectorFrame<double>& f, int offset) {
  using D = Dual<N>;
  DirectorFrame<Dual<N>> out;
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3& m = f[i];
    for (int c = 0; c < 3; ++c) {
      std::array<double, N> g{};
      std::array<double, D::packed> h{};
      for (int k = 0; k < 3; ++k) {
        g[static_cast<std::size_t>(offset + k)] = Vec3::Unit(k).cross(m)[c];
        for (int l = k; l < 3; ++l)
          h[static_cast<std::size_t>(D::hindex(offset + k, offset + l))] =
              0.5 * ((c == k ? m[l] : 0.0) + (c == l ? m[k] : 0.0)) - (k == l ? m[c] : 0.0);
      }
      out[i][c] = D::with_derivatives(m[c], g, h);
    }
  }
  return out;
}

template <int P>
DirectorFrame<double> frame_values(const DirectorFrame<Dual<P>>& f) {
  DirectorFrame<double> v;
  for (std::size_t i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c)
      v[i][c] = f[i][c].value();
  return v;
}

/// Angular-velocity Jacobian Jphi (3 x P): column p = 1/2 sum_i m_i x dm_i/dp.
template <int P>
Eigen::Matrix<double, 3, P> rotation_jacobian(const DirectorFrame<Dual<P>>& f,
                                              const DirectorFrame<double>& m) {
  Eigen::Matrix<double, 3, P> J = Eigen::Matrix<double, 3, P>::Zero();
  for (std::size_t i = 0; i < 3; ++i) {
    Eigen::Matrix<double, 3, P> Ji;
    for (int c = 0; c < 3; ++c)
      for (int p = 0; p < P; ++p)
        Ji(c, p) = f[i][c].d(p);
    // m x v = [m]x v
    J.row(0) += 0.5 * (m[i][1] * Ji.row(2) - m[i][2] * Ji.row(1));
    J.row(1) += 0.5 * (m[i][2] * Ji.row(0) - m[i][0] * Ji.row(2));
    J.row(2) += 0.5 * (m[i][0] * Ji.row(1) - m[i][1] * Ji.row(0));
  }
  return J;
}

/// sum_r w_r d2F_r/dp2 with w = Omega^T g (g the 3 rotation-gradient entries of this side), packed
/// (upper triangle, Dual<P>'s order).
template <int P>
std::array<double, Dual<P>::packed> curvature_term(const DirectorFrame<Dual<P>>& f,
                                                   const DirectorFrame<double>& m, const Vec3& g) {
  std::array<double, Dual<P>::packed> acc{};
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 w = 0.5 * g.cross(m[i]);
    for (int c = 0; c < 3; ++c) {
      if (w[c] == 0.0) continue;
      const auto& h = f[i][c].hessian_packed();
      for (int k = 0; k < Dual<P>::packed; ++k)
        acc[static_cast<std::size_t>(k)] += w[c] * h[static_cast<std::size_t>(k)];
    }
  }
  return acc;
}

} // namespace detail

/// How a frame's P local DOFs enter the N stencil DOFs: local DOF p is stencil DOF plus[p] minus
/// stencil DOF minus[p] (minus[p] < 0: plus[p] alone). Every frame here is translation invariant, so
/// its local DOFs are the coordinates of x_k - x_0 and its angles: a rod edge's (x_1 - x_0, theta),
/// a connection side's (connect/detail/two_sided.hpp), 3 fewer Dual variables than the positions.
template <int P>
struct RelativeMap {
  std::array<int, P> plus{}, minus{};
};
template <int P>
void scatter_columns(const Eigen::Matrix<double, 3, P>& Jl, const RelativeMap<P>& m, int row0, auto& J) {
  for (int p = 0; p < P; ++p) {
    const auto i = static_cast<std::size_t>(p);
    J.template block<3, 1>(row0, m.plus[i]) += Jl.col(p);
    if (m.minus[i] >= 0) J.template block<3, 1>(row0, m.minus[i]) -= Jl.col(p);
  }
}
template <int P, int N>
void scatter_packed(const std::array<double, Dual<P>::packed>& acc, const RelativeMap<P>& m,
                    Eigen::Matrix<double, N, N>& hess) {
  int k = 0;
  for (int p = 0; p < P; ++p)
    for (int q = p; q < P; ++q, ++k) {
      const double v = acc[static_cast<std::size_t>(k)];
      if (v == 0.0) continue;
      const std::array<std::pair<int, double>, 2> rp{
          {{m.plus[static_cast<std::size_t>(p)], 1.0}, {m.minus[static_cast<std::size_t>(p)], -1.0}}};
      const std::array<std::pair<int, double>, 2> rq{
          {{m.plus[static_cast<std::size_t>(q)], 1.0}, {m.minus[static_cast<std::size_t>(q)], -1.0}}};
      for (const auto& [a, sa] : rp)
        for (const auto& [b, sb] : rq) {
          if (a < 0 || b < 0) continue;
          hess(a, b) += sa * sb * v;
          if (p != q) hess(b, a) += sa * sb * v;
        }
    }
}

/// Jphi (6 x N): the angular-velocity Jacobians of both frames (Dual<PA>, Dual<PB> functions of the
/// sides' local DOFs) scattered to the stencil (ia, ib: stencil index of each local DOF). A function
/// C(F_A, F_B) evaluated on perturbed_frame<6> frames has the stencil Jacobian dC/dphi * Jphi.
template <int N, int PA, int PB, class MapA, class MapB>
Eigen::Matrix<double, 6, N> pair_rotation_jacobian(const DirectorFrame<Dual<PA>>& fa,
                                                   const DirectorFrame<Dual<PB>>& fb, const MapA& ia,
                                                   const MapB& ib) {
  Eigen::Matrix<double, 6, N> J = Eigen::Matrix<double, 6, N>::Zero();
  scatter_columns<PA>(detail::rotation_jacobian<PA>(fa, detail::frame_values(fa)), ia, 0, J);
  scatter_columns<PB>(detail::rotation_jacobian<PB>(fb, detail::frame_values(fb)), ib, 3, J);
  return J;
}

namespace detail {
/// The chain rule of the header comment for a 6 x n Jacobian J (column-major, the two frames'
/// rotation-vector Jacobians over the stencil), the 6-gradient g and (when H is not null) the
/// symmetric 6 x 6 Hessian H (column-major) of E over the perturbations:
///   grad = J^T g (n entries),   hess = J^T H J (n x n, column-major, symmetric by construction).
/// Written once for every stencil size with a run-time n (Eigen's dynamic-size product, which a TU
/// already has): the fixed-size products it replaces were compiled once per connection kind, 15-20 %
/// of a scene TU's compile time and memory (bench/compile_cost); bench_connect times are unchanged.
inline void frame_pair_chain_rule(int n, const double* J, const double* g, const double* H, double* grad,
                                  double* hess) {
  using Jac = Eigen::Matrix<double, 6, Eigen::Dynamic>;
  const Eigen::Map<const Jac> Jm(J, 6, n);
  Eigen::Map<Eigen::VectorXd>(grad, n).noalias() =
      Jm.transpose() * Eigen::Map<const Eigen::Matrix<double, 6, 1>>(g);
  if (H == nullptr) return;
  const Jac HJ = Eigen::Map<const Eigen::Matrix<double, 6, 6>>(H) * Jm;
  Eigen::Map<Eigen::MatrixXd>(hess, n, n).noalias() = Jm.transpose() * HJ;
}
} // namespace detail

/// Value, gradient and (optionally) Hessian of energy(F_A, F_B) over an N-DOF stencil, given the
/// two frames as Dual<PA> / Dual<PB> functions of their sides' local DOFs and the stencil index of
/// each local DOF (ia, ib: RelativeMap; the sides may share stencil DOFs). `energy` is a
/// generic callable (T = double and Dual<6>). grad and hess are overwritten.
template <int N, int PA, int PB, class MapA, class MapB, class Energy>
void frame_pair_derivatives(const DirectorFrame<Dual<PA>>& fa, const DirectorFrame<Dual<PB>>& fb,
                            const MapA& ia, const MapB& ib, const Energy& energy, bool hessian, double& value,
                            Eigen::Matrix<double, N, 1>& grad, Eigen::Matrix<double, N, N>& hess) {
  using D6 = Dual<6>;
  const DirectorFrame<double> ma = detail::frame_values(fa), mb = detail::frame_values(fb);
  const D6 E = energy(detail::perturbed_frame<6>(ma, 0), detail::perturbed_frame<6>(mb, 3));
  value = E.value();
  const Eigen::Matrix<double, 6, 1> g = E.gradient();
  const Eigen::Matrix<double, 6, N> J = pair_rotation_jacobian<N, PA, PB>(fa, fb, ia, ib);
  const Eigen::Matrix<double, 6, 6> H = hessian ? E.hessian() : Eigen::Matrix<double, 6, 6>::Zero();
  detail::frame_pair_chain_rule(N, J.data(), g.data(), hessian ? H.data() : nullptr, grad.data(),
                                hess.data());
  if (!hessian) return;
  scatter_packed<PA, N>(detail::curvature_term<PA>(fa, ma, g.template head<3>()), ia, hess);
  scatter_packed<PB, N>(detail::curvature_term<PB>(fb, mb, g.template tail<3>()), ib, hess);
}

} // namespace anydim
