#pragma once
// Stencil layout and exact derivatives of an energy of two sides' frames (docs/design.md §1.7).
//
// A connection stencil touches the shared vertices (1 or 2), each side's other vertex slots and each
// side's rod angles, in this local order:
//   [shared vertices | A's other vertices | B's other vertices] (3 DOFs each), [A's angles | B's angles].
// Its energy is E(f_A, f_B) with f = (m1, m2, m3) in R^9 per side and f_A = f_A(x_A, theta_A). The
// derivatives are taken in two exact forward-mode stages instead of one large dual number:
//   1. each side's frame with Dual<P> (P = 3 (vertex slots - 1) + angle slots of that side: the
//      frame reads x_k - x_0 only, side_relative_frame);
//   2. E over the 6 rotation-vector perturbations of the two frames with Dual<6>;
// combined by the chain rule of elastic/frame_energy.hpp (exact because every side's frame is an
// orthonormal function of its DOFs). This keeps the dual numbers small when a side has many slots
// (a vertex-normal one-ring) and E's dual 6-dimensional (21 packed Hessian entries instead of the
// 171 of a Dual<18> over the 18 frame entries; evaluate_reference keeps that path for the tests).
#include <anydim/connect/frame.hpp>
#include <anydim/connect/side_concepts.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/elastic/dual.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/elastic/frame_energy.hpp>
#include <anydim/elastic/projection.hpp>

#include <array>
#include <cstddef>
#include <Eigen/Core>
#include <span>

namespace anydim::detail {

template <Side S>
inline constexpr int side_dofs = 3 * S::vertex_slots + S::angle_slots;

template <Side S>
struct SideInputs {
  std::array<Vec3, S::vertex_slots> x;
  std::array<double, S::angle_slots> theta;
};

template <Side S>
SideInputs<S> gather(const S& s, const Configuration& c) {
  SideInputs<S> in;
  for (int k = 0; k < S::vertex_slots; ++k)
    in.x[static_cast<std::size_t>(k)] = c.x(s.vertex(k));
  for (int k = 0; k < S::angle_slots; ++k)
    in.theta[static_cast<std::size_t>(k)] = c.theta(s.angle(k));
  return in;
}

/// Every side's frame is translation invariant (it reads positions only through x_k - x_0, side
/// concept), so its derivatives are taken over the differences and the angles: 3 fewer variables
/// (a shell edge side's Dual<9> becomes a Dual<6>, a rod side's Dual<7> a Dual<4>: a third to a half
/// of the packed Hessian entries every operation carries). The stencil sees them through a
/// RelativeMap (x_k - x_0).
template <Side S>
inline constexpr int relative_dofs = 3 * (S::vertex_slots - 1) + S::angle_slots;

/// The side's frame, oriented by `sign` (oriented()), as a Dual function of the vertex coordinates
/// from slot `First` on, then the angles: First = 0 all local DOFs (side_dual_frame, Dual<side_dofs>),
/// First = 1 the differences x_k - x_0 (side_relative_frame, Dual<relative_dofs>: x_0 enters as a
/// constant and x_k as variables 3 (k - 1) + c, since moving x_k with x_0 held is moving x_k - x_0).
/// Free functions: one instantiation per side type, shared by every connection kind with this side.
template <Side S, int First>
DirectorFrame<Dual<3 * (S::vertex_slots - First) + S::angle_slots>>
side_frame_from(const S& s, const SideInputs<S>& in, const RodFrames* frames, int sign) {
  using D = Dual<3 * (S::vertex_slots - First) + S::angle_slots>;
  std::array<Vec3T<D>, S::vertex_slots> x;
  std::array<D, S::angle_slots> th;
  for (int k = 0; k < First; ++k)
    x[static_cast<std::size_t>(k)] = in.x[static_cast<std::size_t>(k)].template cast<D>();
  for (int k = First; k < S::vertex_slots; ++k)
    for (int j = 0; j < 3; ++j)
      x[static_cast<std::size_t>(k)][j] =
          D::variable(in.x[static_cast<std::size_t>(k)][j], 3 * (k - First) + j);
  for (int k = 0; k < S::angle_slots; ++k)
    th[static_cast<std::size_t>(k)] =
        D::variable(in.theta[static_cast<std::size_t>(k)], 3 * (S::vertex_slots - First) + k);
  return oriented<D>(s.template frame<D>(x, th, frames), sign);
}
template <Side S>
DirectorFrame<Dual<side_dofs<S>>> side_dual_frame(const S& s, const SideInputs<S>& in,
                                                  const RodFrames* frames, int sign) {
  return side_frame_from<S, 0>(s, in, frames, sign);
}
template <Side S>
DirectorFrame<Dual<relative_dofs<S>>> side_relative_frame(const S& s, const SideInputs<S>& in,
                                                          const RodFrames* frames, int sign) {
  return side_frame_from<S, 1>(s, in, frames, sign);
}

/// Layout of the stencil of two sides sharing S::shared_vertices vertices.
template <Side A, Side B>
struct TwoSided {
  static_assert(A::shared_vertices == B::shared_vertices,
                "both sides of a connection share the same simplex");
  static constexpr int shared = A::shared_vertices;
  static constexpr int vertices = A::vertex_slots + B::vertex_slots - shared;
  static constexpr int angles = A::angle_slots + B::angle_slots;
  static constexpr int dofs = 3 * vertices + angles;
  static constexpr int pa = side_dofs<A>, pb = side_dofs<B>;

  /// Local stencil DOF of side A's local DOF p (and of B's).
  static constexpr int local_a(int p) {
    if (p < 3 * A::vertex_slots) return p; // A's vertex slots are the first local vertices
    return 3 * vertices + (p - 3 * A::vertex_slots);
  }
  static constexpr int local_b(int p) {
    if (p < 3 * B::vertex_slots) {
      const int slot = p / 3, coord = p % 3;
      const int lv = slot < shared ? slot : A::vertex_slots + (slot - shared);
      return 3 * lv + coord;
    }
    return 3 * vertices + A::angle_slots + (p - 3 * B::vertex_slots);
  }

  /// Global DOFs of the stencil (layout above).
  static std::array<int, dofs> make_dofs(const A& a, const B& b, const DofLayout& L) {
    std::array<int, dofs> d{};
    for (int p = 0; p < 3 * A::vertex_slots; ++p)
      d[static_cast<std::size_t>(local_a(p))] = L.vertex(a.vertex(p / 3), p % 3);
    for (int p = 0; p < 3 * B::vertex_slots; ++p)
      d[static_cast<std::size_t>(local_b(p))] = L.vertex(b.vertex(p / 3), p % 3);
    for (int k = 0; k < A::angle_slots; ++k)
      d[static_cast<std::size_t>(local_a(3 * A::vertex_slots + k))] = L.angle(a.angle(k));
    for (int k = 0; k < B::angle_slots; ++k)
      d[static_cast<std::size_t>(local_b(3 * B::vertex_slots + k))] = L.angle(b.angle(k));
    return d;
  }

  /// Raises input_error unless both sides list the same shared vertices, all in range.
  static void check(const A& a, const B& b, const DofLayout& L, const char* who) {
    for (int k = 0; k < shared; ++k)
      if (a.vertex(k) != b.vertex(k))
        raise<input_error>(who, ": the sides do not share vertex slot ", k, " (", A::kind,
                           " side has vertex ", a.vertex(k), ", ", B::kind, " side has vertex ", b.vertex(k),
                           ")");
    auto vcheck = [&](int v, const char* kind) {
      if (v < 0 || v >= L.vertices)
        raise<input_error>(who, ": ", kind, " side references vertex ", v, " (", L.vertices, " vertices)");
    };
    auto acheck = [&](int e, const char* kind) {
      if (e < 0 || e >= L.angles)
        raise<input_error>(who, ": ", kind, " side references rod edge ", e, " (", L.angles, " rod edges)");
    };
    for (int k = 0; k < A::vertex_slots; ++k)
      vcheck(a.vertex(k), A::kind);
    for (int k = 0; k < B::vertex_slots; ++k)
      vcheck(b.vertex(k), B::kind);
    for (int k = 0; k < A::angle_slots; ++k)
      acheck(a.angle(k), A::kind);
    for (int k = 0; k < B::angle_slots; ++k)
      acheck(b.angle(k), B::kind);
  }

  /// The RelativeMap of side S's relative DOFs (side_relative_frame) into the stencil, given the
  /// stencil index of each of its full local DOFs (local_a or local_b).
  template <Side S, int (*Local)(int)>
  static constexpr RelativeMap<relative_dofs<S>> relative_map() {
    RelativeMap<relative_dofs<S>> m{};
    for (int p = 0; p < relative_dofs<S>; ++p) {
      const auto i = static_cast<std::size_t>(p);
      if (p < 3 * (S::vertex_slots - 1)) {
        m.plus[i] = Local(p + 3);  // x_k, k = p / 3 + 1
        m.minus[i] = Local(p % 3); // x_0
      } else {
        m.plus[i] = Local(p + 3); // the angle slots follow the vertex slots
        m.minus[i] = -1;
      }
    }
    return m;
  }

  /// Exact value / gradient / Hessian of E(f_A, f_B) over the stencil. `energy(fa, fb)` is a generic
  /// callable returning T for Frame<T> arguments (T = double and Dual<6>); `sa`, `sb` orient the
  /// frames (oriented()). The derivatives go through the rotation-vector reduction of
  /// elastic/frame_energy.hpp (the frames are orthonormal functions of the DOFs): Dual<P> per side
  /// for the frames, Dual<6> for E. Returns false when a value is not finite.
  template <class Energy>
  static bool evaluate(const A& a, const B& b, int sa, int sb, const Configuration& c, const EvalRequest& req,
                       const Energy& energy, LocalEnergy<dofs>& out) {
    const RodFrames* frames = c.frames();
    const SideInputs<A> ia = gather(a, c);
    const SideInputs<B> ib = gather(b, c);
    if (!req.gradient()) {
      const Frame<double> fa = oriented<double>(a.template frame<double>(ia.x, ia.theta, frames), sa);
      const Frame<double> fb = oriented<double>(b.template frame<double>(ib.x, ib.theta, frames), sb);
      out.value = energy(fa, fb);
      return std::isfinite(out.value);
    }
    static constexpr RelativeMap<relative_dofs<A>> map_a = relative_map<A, &local_a>();
    static constexpr RelativeMap<relative_dofs<B>> map_b = relative_map<B, &local_b>();
    frame_pair_derivatives<dofs, relative_dofs<A>, relative_dofs<B>>(
        side_relative_frame(a, ia, frames, sa), side_relative_frame(b, ib, frames, sb), map_a, map_b, energy,
        req.hessian(), out.value, out.gradient, out.hessian);
    if (req.hessian()) project_psd(out.hessian, req.projection); // any size: one dynamic eigensolver
    return std::isfinite(out.value) && all_finite(out.gradient) &&
           (!req.hessian() || all_finite(out.hessian));
  }

  /// The same derivatives by the direct two-stage chain rule (frames with Dual<P>, E with Dual<18>
  /// over the 18 frame entries as free numbers): the reference the tests compare evaluate() with.
  template <class Energy>
  static bool evaluate_reference(const A& a, const B& b, int sa, int sb, const Configuration& c,
                                 const Energy& energy, LocalEnergy<dofs>& out) {
    const RodFrames* frames = c.frames();
    const auto da = side_dual_frame(a, gather(a, c), frames, sa);
    const auto db = side_dual_frame(b, gather(b, c), frames, sb);
    using D = Dual<18>;
    Frame<D> fa, fb;
    for (int r = 0; r < 3; ++r)
      for (int j = 0; j < 3; ++j) {
        fa[static_cast<std::size_t>(r)][j] =
            D::variable(da[static_cast<std::size_t>(r)][j].value(), 3 * r + j);
        fb[static_cast<std::size_t>(r)][j] =
            D::variable(db[static_cast<std::size_t>(r)][j].value(), 9 + 3 * r + j);
      }
    const D E = energy(fa, fb);
    out.value = E.value();
    const Eigen::Matrix<double, 18, 1> g = E.gradient();
    // run-time-size J: one product instantiation for every kind (a test path; its speed is moot)
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(18, dofs);
    for (int r = 0; r < 9; ++r) {
      const auto& va = da[static_cast<std::size_t>(r / 3)][r % 3];
      const auto& vb = db[static_cast<std::size_t>(r / 3)][r % 3];
      for (int p = 0; p < pa; ++p)
        J(r, local_a(p)) = va.d(p);
      for (int p = 0; p < pb; ++p)
        J(9 + r, local_b(p)) = vb.d(p);
    }
    out.gradient = J.transpose() * g;
    const Eigen::MatrixXd HJ = E.hessian() * J;
    out.hessian = J.transpose() * HJ;
    for (int r = 0; r < 9; ++r) {
      const auto& va = da[static_cast<std::size_t>(r / 3)][r % 3];
      const auto& vb = db[static_cast<std::size_t>(r / 3)][r % 3];
      for (int p = 0; p < pa; ++p)
        for (int q = 0; q < pa; ++q)
          out.hessian(local_a(p), local_a(q)) += g[r] * va.dd(p, q);
      for (int p = 0; p < pb; ++p)
        for (int q = 0; q < pb; ++q)
          out.hessian(local_b(p), local_b(q)) += g[9 + r] * vb.dd(p, q);
    }
    return std::isfinite(out.value) && all_finite(out.gradient) && all_finite(out.hessian);
  }
};

/// The cross-step state of a connection term: each stencil's tracked angle `previous` (delta_old,
/// updated in end_step), saved and loaded as one double per stencil (elastic/energy_concepts.hpp's
/// StatefulEnergyTerm).
template <class Stencils>
void save_previous(const Stencils& st, std::span<double> out, const char* term) {
  if (out.size() != st.size())
    raise<input_error>(term, ": state of ", out.size(), " doubles for ", st.size(), " stencils");
  for (std::size_t i = 0; i < st.size(); ++i)
    out[i] = st[i].previous;
}
template <class Stencils>
void load_previous(Stencils& st, std::span<const double> in, const char* term) {
  if (in.size() != st.size())
    raise<input_error>(term, ": state of ", in.size(), " doubles for ", st.size(), " stencils");
  for (std::size_t i = 0; i < st.size(); ++i)
    st[i].previous = in[i];
}

} // namespace anydim::detail
