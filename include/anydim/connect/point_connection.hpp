#pragma once
// PointConnection<SideA, SideB, Policy>: the elastic joint at a vertex shared by two components
// (thesis §5.1; docs/design.md §1.7), one template for every pair of sides -- rod-rod junctions of any
// valence (stacked pairwise), rod-shell, rod-solid, shell-shell, shell-solid, solid-solid.
//
// Frames: side A's frame is used with its axis reversed (m3 pointing INTO the shared vertex), side
// B's as given (n3 pointing away from it), so two components that continue each other at rest (a
// straight rod through a junction, a rod meeting a shell edge-on) have m3 ~ n3 and the parallel
// transport below is far from its singularity m3 = -n3. When the rest axes would still be more than
// 90 degrees apart, B's frame is reversed as well (the choice is fixed at rest, per stencil).
//
// Twist (eq. 5.2): m1 is parallel transported from m3 to n3 and its angle delta in n's frame is
// measured; Policy (frame.hpp: DirectAngle, IncrementalI, IncrementalII of eq. 5.3) tracks it over
// time from delta_old, which is updated once per accepted step in end_step, never during Newton.
//   E_t = 1/2 k_t (delta - delta_bar)^2.
// Bending (eq. 5.4-5.5): d = n3 expressed in m's frame, omega the angle between d and its rest value
// d_bar,   E_b = 1/2 k_b omega^2   (omega^2 is evaluated from the chord |d - d_bar|^2: smooth at 0).
// Twist is symmetric in the two sides; bending is measured in A's frame, so a twist of B about n3
// leaves d unchanged (no bending), and so does a twist of A when the rest axes are aligned; a twist
// of A about m3 with non-aligned rest axes turns d about m3 and reads partly as bending -- the
// builder therefore makes the rod the B side of rod-shell / rod-solid pairs (build.hpp).
// The energy is concentrated at the point (no length or area factor: "consistent deformation
// behavior independent of the resolution ... of incident simplices", §5.1.1 remark); k_t and k_b are
// independent, and either can be 0 (disabled). Rest angles default to the rest configuration.
//
// Each stencil models one pair of side instances; the duplicate-per-edge option of §5.1.3 is simply
// several stencils with rescaled stiffness (the builder does that).
#include <anydim/connect/detail/two_sided.hpp>
#include <anydim/connect/frame.hpp>
#include <anydim/connect/side_concepts.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/elastic/energy_concepts.hpp>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace anydim {

/// Per-stencil settings of a point connection.
struct PointSettings {
  double twist_stiffness = 0.0;     // k_t [J / rad^2]; 0 disables the twist energy
  double bending_stiffness = 0.0;   // k_b [J / rad^2]; 0 disables the bending energy
  std::optional<double> rest_twist; // delta_bar (default: the rest configuration's angle)
  std::optional<Vec3> rest_axis;    // d_bar: n3 in m's frame at rest (default: the rest configuration's)
};

namespace detail {
/// The point connection's energy E_t + E_b (eq. 5.2-5.5) as a function of the two oriented frames
/// and the stencil's numbers alone. Its type depends on the angle policy, not on the sides, so its
/// Dual<6> derivative code is compiled once for every point kind of a TU.
template <AnglePolicy Policy>
struct PointFrameEnergy {
  double twist_stiffness, bending_stiffness, rest_twist, previous;
  Vec3 rest_axis;
  template <class T>
  T tracked_twist(const Frame<T>& m, const Frame<T>& n) const {
    return Policy::template angle<T>([&](double r) { return transported_twist<T>(m, n, r); }, previous);
  }
  template <class T>
  T twist(const Frame<T>& m, const Frame<T>& n) const {
    if (twist_stiffness == 0.0) return T(0.0);
    const T dt = tracked_twist<T>(m, n) - T(rest_twist);
    return T(0.5 * twist_stiffness) * dt * dt; // eq. 5.2
  }
  template <class T>
  T bending(const Frame<T>& m, const Frame<T>& n) const {
    if (bending_stiffness == 0.0) return T(0.0);
    const Vec3T<T> dd = axis_in_frame<T>(m, n[2]) - rest_axis.template cast<T>();      // eq. 5.4
    return T(0.5 * bending_stiffness) * angle_squared_from_chord<T>(dd.squaredNorm()); // eq. 5.5
  }
  template <class T>
  T operator()(const Frame<T>& m, const Frame<T>& n) const {
    return twist<T>(m, n) + bending<T>(m, n);
  }
};
} // namespace detail

template <PointSide A, PointSide B, AnglePolicy Policy = IncrementalI>
class PointConnection {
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
    double twist_stiffness = 0.0;
    double bending_stiffness = 0.0;
    double rest_twist = 0.0;        // delta_bar
    Vec3 rest_axis = Vec3::UnitZ(); // d_bar (unit)
    double previous = 0.0;          // delta_old: the tracked angle at the last accepted step
    int sign_a = -1;                // A's axis reversed: into the shared vertex
    int sign_b = 1;
    int connection = -1; // id of the connection (classification) this stencil belongs to
  };

  explicit PointConnection(DofLayout layout = {}) : layout_(layout) {}

  /// Adds the connection between sides a and b, measuring rest quantities in `rest` (the rest
  /// positions, material angles and rod frames). Returns the stencil index.
  std::size_t add(const A& a, const B& b, const Configuration& rest, const PointSettings& s,
                  int connection = -1) {
    Layout::check(a, b, layout_, "PointConnection");
    if (!(s.twist_stiffness >= 0.0) || !(s.bending_stiffness >= 0.0) || !std::isfinite(s.twist_stiffness) ||
        !std::isfinite(s.bending_stiffness))
      raise<input_error>("PointConnection at vertex ", a.vertex(0),
                         ": stiffnesses must be finite and >= 0 (twist ", s.twist_stiffness, ", bending ",
                         s.bending_stiffness, ")");
    Stencil st{a, b, s.twist_stiffness, s.bending_stiffness, 0.0, Vec3::UnitZ(), 0.0, -1, 1, connection};
    const auto ia = detail::gather(a, rest);
    const auto ib = detail::gather(b, rest);
    if (!a.admissible(ia.x, ia.theta, rest.frames()) || !b.admissible(ib.x, ib.theta, rest.frames()))
      raise<input_error>("PointConnection at vertex ", a.vertex(0), ": a side's frame (", A::kind, ", ",
                         B::kind, ") is undefined in the rest configuration");
    const Frame<double> fa = a.template frame<double>(ia.x, ia.theta, rest.frames());
    const Frame<double> fb = b.template frame<double>(ib.x, ib.theta, rest.frames());
    if ((-fa[2]).dot(fb[2]) < 0.0) st.sign_b = -1; // keep the rest axes within 90 degrees
    const Frame<double> m = oriented<double>(fa, st.sign_a), n = oriented<double>(fb, st.sign_b);
    const double phi = transported_twist<double>(m, n, 0.0);
    st.previous = phi;
    st.rest_twist = s.rest_twist.value_or(phi);
    const Vec3 d = axis_in_frame<double>(m, n[2]);
    if (s.rest_axis) {
      if (!(s.rest_axis->norm() > 0.0) || !s.rest_axis->allFinite())
        raise<input_error>("PointConnection at vertex ", a.vertex(0),
                           ": rest bending axis must be a non-zero vector");
      st.rest_axis = s.rest_axis->normalized();
    } else {
      st.rest_axis = d;
    }
    stencils_.push_back(st);
    dofs_.push_back(Layout::make_dofs(a, b, layout_));
    return stencils_.size() - 1;
  }

  [[nodiscard]] std::size_t size() const { return stencils_.size(); }
  [[nodiscard]] const std::array<int, stencil_dofs>& dofs(std::size_t i) const { return dofs_[i]; }
  [[nodiscard]] const Stencil& stencil(std::size_t i) const { return stencils_[i]; }
  [[nodiscard]] Stencil& stencil(std::size_t i) { return stencils_[i]; }
  [[nodiscard]] const DofLayout& layout() const { return layout_; }

  /// The two oriented frames {m}, {n} of stencil i in configuration c.
  [[nodiscard]] std::array<Frame<double>, 2> frames(std::size_t i, const Configuration& c) const {
    const Stencil& st = stencils_[i];
    const auto ia = detail::gather(st.a, c);
    const auto ib = detail::gather(st.b, c);
    return {oriented<double>(st.a.template frame<double>(ia.x, ia.theta, c.frames()), st.sign_a),
            oriented<double>(st.b.template frame<double>(ib.x, ib.theta, c.frames()), st.sign_b)};
  }
  /// Tracked twist angle delta (policy applied from the stored delta_old).
  [[nodiscard]] double twist_angle(std::size_t i, const Configuration& c) const {
    const auto f = frames(i, c);
    return tracked_twist<double>(stencils_[i], f[0], f[1]);
  }
  /// Direct (wrapped) twist angle, eq. 5.2 without incremental tracking.
  [[nodiscard]] double direct_twist_angle(std::size_t i, const Configuration& c) const {
    const auto f = frames(i, c);
    return transported_twist<double>(f[0], f[1], 0.0);
  }
  /// Bending angle omega (eq. 5.5).
  [[nodiscard]] double bending_angle(std::size_t i, const Configuration& c) const {
    const auto f = frames(i, c);
    return std::sqrt(angle_squared_from_chord<double>(
        (axis_in_frame<double>(f[0], f[1][2]) - stencils_[i].rest_axis).squaredNorm()));
  }
  /// Twist and bending energy of stencil i separately.
  [[nodiscard]] std::array<double, 2> energy_parts(std::size_t i, const Configuration& c) const {
    const auto f = frames(i, c);
    return {twist_energy<double>(stencils_[i], f[0], f[1]), bending_energy<double>(stencils_[i], f[0], f[1])};
  }

  // Defined out of the class (not implicitly inline): anydim/precompiled/elastic.hpp declares their
  // instantiations for the builder's kinds extern, so a TU evaluating a stencil directly reuses them.
  bool evaluate(std::size_t i, const Configuration& c, const EvalRequest& req,
                LocalEnergy<stencil_dofs>& out) const;
  /// The exact, unprojected derivatives by the direct Dual<18> chain rule (the tests' reference).
  bool evaluate_reference(std::size_t i, const Configuration& c, LocalEnergy<stencil_dofs>& out) const;

  /// After an accepted step: delta_old <- the tracked angle at the accepted state (§5.1.1).
  void end_step(const Configuration& c) {
    for (std::size_t i = 0; i < stencils_.size(); ++i) {
      if (!admissible(stencils_[i], c))
        continue; // keeps the last angle (the step was accepted, so this is rare)
      stencils_[i].previous = twist_angle(i, c);
    }
  }

  /// Checkpoint state: each stencil's tracked twist angle delta_old (what end_step updates), one double per
  /// stencil.
  [[nodiscard]] std::size_t state_size() const { return stencils_.size(); }
  void save_state(std::span<double> out) const { detail::save_previous(stencils_, out, "PointConnection"); }
  void load_state(std::span<const double> in) { detail::load_previous(stencils_, in, "PointConnection"); }

private:
  static detail::PointFrameEnergy<Policy> energy_of(const Stencil& st) {
    return {st.twist_stiffness, st.bending_stiffness, st.rest_twist, st.previous, st.rest_axis};
  }
  template <class T>
  static T tracked_twist(const Stencil& st, const Frame<T>& m, const Frame<T>& n) {
    return energy_of(st).template tracked_twist<T>(m, n);
  }
  template <class T>
  static T twist_energy(const Stencil& st, const Frame<T>& m, const Frame<T>& n) {
    return energy_of(st).template twist<T>(m, n);
  }
  template <class T>
  static T bending_energy(const Stencil& st, const Frame<T>& m, const Frame<T>& n) {
    return energy_of(st).template bending<T>(m, n);
  }
  bool admissible(const Stencil& st, const Configuration& c) const {
    const auto ia = detail::gather(st.a, c);
    const auto ib = detail::gather(st.b, c);
    if (!st.a.admissible(ia.x, ia.theta, c.frames()) || !st.b.admissible(ib.x, ib.theta, c.frames()))
      return false;
    const Frame<double> m =
        oriented<double>(st.a.template frame<double>(ia.x, ia.theta, c.frames()), st.sign_a);
    const Frame<double> n =
        oriented<double>(st.b.template frame<double>(ib.x, ib.theta, c.frames()), st.sign_b);
    if (!(1.0 + m[2].dot(n[2]) > 1e-8)) return false; // parallel transport singular at m3 = -n3
    if (st.bending_stiffness > 0.0 &&
        !((axis_in_frame<double>(m, n[2]) - st.rest_axis).squaredNorm() < 4.0 - 1e-8))
      return false; // bending angle pi: omega^2 is not differentiable there
    return true;
  }

  DofLayout layout_;
  std::vector<Stencil> stencils_;
  std::vector<std::array<int, stencil_dofs>> dofs_;
};

template <PointSide A, PointSide B, AnglePolicy Policy>
bool PointConnection<A, B, Policy>::evaluate(std::size_t i, const Configuration& c, const EvalRequest& req,
                                             LocalEnergy<stencil_dofs>& out) const {
  const Stencil& st = stencils_[i];
  if (!admissible(st, c)) return false;
  return Layout::evaluate(st.a, st.b, st.sign_a, st.sign_b, c, req, energy_of(st), out);
}

template <PointSide A, PointSide B, AnglePolicy Policy>
bool PointConnection<A, B, Policy>::evaluate_reference(std::size_t i, const Configuration& c,
                                                       LocalEnergy<stencil_dofs>& out) const {
  const Stencil& st = stencils_[i];
  if (!admissible(st, c)) return false;
  return Layout::evaluate_reference(st.a, st.b, st.sign_a, st.sign_b, c, energy_of(st), out);
}

} // namespace anydim
