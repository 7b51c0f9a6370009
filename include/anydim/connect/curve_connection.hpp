#pragma once
// CurveConnection<SideA, SideB, Policy>: the elastic joint along a curve of edges shared by two
// components (thesis §5.2; docs/design.md §1.7), one template for every pair of edge sides -- a rod embedded
// in a shell (boundary or interior) or in a solid, shell-solid and solid-solid along a surface
// curve, shell-shell at a non-manifold edge.
//
// Both sides' frames have m3 = n3 = the shared edge's tangent, so the only deformation mode is the
// rotation about it (the conforming mesh already fixes the curve itself; without this energy the
// joint is a free hinge, "like a tent pole through a fabric sleeve"). Per shared edge i:
//   delta_i = atan2(n1 . m2, n1 . m1)                                               (eq. 5.9)
// tracked over time by Policy (DirectAngle, IncrementalI, or IncrementalII: m's directors pre-rotated
// by delta_old; frame.hpp), with delta_old updated once per accepted step (end_step), and
//   E = sum_i 1/2 k |e_bar_i| (delta_i - delta_bar_i)^2                             (eq. 5.8)
// where |e_bar_i| is the rest length (the quadrature of the curve integral eq. 5.7 over the rest
// curve) and k the connection's stiffness per unit length [J / (m rad^2)]. One stencil per edge (and
// per incident triangle for a rod embedded in a solid: the builder divides k among them).
#include <anydim/connect/detail/two_sided.hpp>
#include <anydim/connect/frame.hpp>
#include <anydim/connect/side_concepts.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/elastic/energy_concepts.hpp>

#include <optional>
#include <span>
#include <vector>

namespace anydim {

/// Per-stencil settings of a curve connection.
struct CurveSettings {
  double stiffness = 0.0;           // k per unit rest length [J / (m rad^2)]; 0 disables the energy
  std::optional<double> rest_angle; // delta_bar (default: the rest configuration's angle)
};

namespace detail {
/// The curve connection's energy per edge (eq. 5.8-5.9) as a function of the two frames and the
/// stencil's numbers alone: one type per angle policy, so its Dual<6> derivative code
/// is compiled once for every curve kind of a TU.
template <AnglePolicy Policy>
struct CurveFrameEnergy {
  double stiffness, rest_length, rest_angle, previous;
  template <class T>
  T tracked(const Frame<T>& m, const Frame<T>& n) const {
    return Policy::template angle<T>([&](double r) { return curve_angle<T>(m, n, r); }, previous);
  }
  template <class T>
  T operator()(const Frame<T>& m, const Frame<T>& n) const {
    if (stiffness == 0.0) return T(0.0);
    const T d = tracked<T>(m, n) - T(rest_angle);
    return T(0.5 * stiffness * rest_length) * d * d; // eq. 5.8
  }
};
} // namespace detail

template <CurveSide A, CurveSide B, AnglePolicy Policy = IncrementalI>
class CurveConnection {
  using Layout = detail::TwoSided<A, B>;

public:
  using side_a = A;
  using side_b = B;
  using policy = Policy;
  static constexpr int stencil_dofs = Layout::dofs;
  static constexpr bool uses_rod_frames = A::uses_rod_frames || B::uses_rod_frames;

  struct Stencil {
    A a;
    B b;
    double stiffness = 0.0;   // k
    double rest_length = 0.0; // |e_bar|
    double rest_angle = 0.0;  // delta_bar
    double previous = 0.0;    // delta_old
    int connection = -1;
  };

  explicit CurveConnection(DofLayout layout = {}) : layout_(layout) {}

  /// Adds the connection of sides a and b along their shared edge (slots 0, 1); rest quantities are
  /// measured in `rest`. Returns the stencil index.
  std::size_t add(const A& a, const B& b, const Configuration& rest, const CurveSettings& s,
                  int connection = -1) {
    Layout::check(a, b, layout_, "CurveConnection");
    if (!(s.stiffness >= 0.0) || !std::isfinite(s.stiffness))
      raise<input_error>("CurveConnection on edge ", a.vertex(0), "-", a.vertex(1),
                         ": stiffness must be finite and >= 0 (got ", s.stiffness, ")");
    const auto ia = detail::gather(a, rest);
    const auto ib = detail::gather(b, rest);
    if (!a.admissible(ia.x, ia.theta, rest.frames()) || !b.admissible(ib.x, ib.theta, rest.frames()))
      raise<input_error>("CurveConnection on edge ", a.vertex(0), "-", a.vertex(1), ": a side's frame (",
                         A::kind, ", ", B::kind, ") is undefined in the rest configuration");
    const Frame<double> m = a.template frame<double>(ia.x, ia.theta, rest.frames());
    const Frame<double> n = b.template frame<double>(ib.x, ib.theta, rest.frames());
    Stencil st{a, b, s.stiffness, (ia.x[1] - ia.x[0]).norm(), 0.0, 0.0, connection};
    const double phi = curve_angle<double>(m, n, 0.0);
    st.previous = phi;
    st.rest_angle = s.rest_angle.value_or(phi);
    stencils_.push_back(st);
    dofs_.push_back(Layout::make_dofs(a, b, layout_));
    return stencils_.size() - 1;
  }

  [[nodiscard]] std::size_t size() const { return stencils_.size(); }
  [[nodiscard]] const std::array<int, stencil_dofs>& dofs(std::size_t i) const { return dofs_[i]; }
  [[nodiscard]] const Stencil& stencil(std::size_t i) const { return stencils_[i]; }
  [[nodiscard]] Stencil& stencil(std::size_t i) { return stencils_[i]; }
  [[nodiscard]] const DofLayout& layout() const { return layout_; }

  [[nodiscard]] std::array<Frame<double>, 2> frames(std::size_t i, const Configuration& c) const {
    const Stencil& st = stencils_[i];
    const auto ia = detail::gather(st.a, c);
    const auto ib = detail::gather(st.b, c);
    return {st.a.template frame<double>(ia.x, ia.theta, c.frames()),
            st.b.template frame<double>(ib.x, ib.theta, c.frames())};
  }
  /// Tracked angle delta of stencil i (policy applied from the stored delta_old).
  [[nodiscard]] double angle(std::size_t i, const Configuration& c) const {
    const auto f = frames(i, c);
    return tracked<double>(stencils_[i], f[0], f[1]);
  }
  /// Direct angle of eq. 5.9 (wrapped to (-pi, pi]).
  [[nodiscard]] double direct_angle(std::size_t i, const Configuration& c) const {
    const auto f = frames(i, c);
    return curve_angle<double>(f[0], f[1], 0.0);
  }

  // Defined out of the class (not implicitly inline): anydim/precompiled/elastic.hpp declares their
  // instantiations for the builder's kinds extern, so a TU evaluating a stencil directly reuses them.
  bool evaluate(std::size_t i, const Configuration& c, const EvalRequest& req,
                LocalEnergy<stencil_dofs>& out) const;
  /// The exact, unprojected derivatives by the direct Dual<18> chain rule (the tests' reference).
  bool evaluate_reference(std::size_t i, const Configuration& c, LocalEnergy<stencil_dofs>& out) const;

  /// After an accepted step: delta_old <- the tracked angle at the accepted state.
  void end_step(const Configuration& c) {
    for (std::size_t i = 0; i < stencils_.size(); ++i)
      if (admissible(stencils_[i], c)) stencils_[i].previous = angle(i, c);
  }

  /// Checkpoint state: each stencil's tracked angle delta_old (what end_step updates), one double per
  /// stencil.
  [[nodiscard]] std::size_t state_size() const { return stencils_.size(); }
  void save_state(std::span<double> out) const { detail::save_previous(stencils_, out, "CurveConnection"); }
  void load_state(std::span<const double> in) { detail::load_previous(stencils_, in, "CurveConnection"); }

private:
  static detail::CurveFrameEnergy<Policy> energy_of(const Stencil& st) {
    return {st.stiffness, st.rest_length, st.rest_angle, st.previous};
  }
  template <class T>
  static T tracked(const Stencil& st, const Frame<T>& m, const Frame<T>& n) {
    return energy_of(st).template tracked<T>(m, n);
  }
  bool admissible(const Stencil& st, const Configuration& c) const {
    const auto ia = detail::gather(st.a, c);
    const auto ib = detail::gather(st.b, c);
    return st.a.admissible(ia.x, ia.theta, c.frames()) && st.b.admissible(ib.x, ib.theta, c.frames());
  }

  DofLayout layout_;
  std::vector<Stencil> stencils_;
  std::vector<std::array<int, stencil_dofs>> dofs_;
};

template <CurveSide A, CurveSide B, AnglePolicy Policy>
bool CurveConnection<A, B, Policy>::evaluate(std::size_t i, const Configuration& c, const EvalRequest& req,
                                             LocalEnergy<stencil_dofs>& out) const {
  const Stencil& st = stencils_[i];
  if (!admissible(st, c)) return false;
  return Layout::evaluate(st.a, st.b, 1, 1, c, req, energy_of(st), out);
}

template <CurveSide A, CurveSide B, AnglePolicy Policy>
bool CurveConnection<A, B, Policy>::evaluate_reference(std::size_t i, const Configuration& c,
                                                       LocalEnergy<stencil_dofs>& out) const {
  const Stencil& st = stencils_[i];
  if (!admissible(st, c)) return false;
  return Layout::evaluate_reference(st.a, st.b, 1, 1, c, energy_of(st), out);
}

} // namespace anydim
