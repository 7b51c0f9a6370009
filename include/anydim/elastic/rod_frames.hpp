#pragma once
// Rod frames (thesis §4.1, Bergou et al. 2010): parallel transport, material frames from a
// reference frame and the material angle theta, and the time-parallel reference frames of every rod
// edge (the reference director is parallel transported in time from the last accepted step).
//
// Every geometric function here is a template over the scalar type so that energies built on them
// (discrete elastic rods, the rod side of a connection) are differentiated exactly by Dual<N>.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

namespace anydim {

template <class T>
using Vec3T = Eigen::Matrix<T, 3, 1>;

/// Parallel transport of v along the rotation taking unit vector a to unit vector b (the rotation
/// about a x b by the angle between them; Rodrigues' formula written without trigonometry):
///   P v = (a.b) v + (a x b) x v + (a x b)((a x b).v) / (1 + a.b).
/// Smooth wherever a.b > -1. Used for time-parallel frames (a = old tangent, b = current tangent)
/// and for the space-parallel transport between adjacent edges in the reference twist.
template <class T>
Vec3T<T> parallel_transport(const Vec3T<T>& v, const Vec3T<T>& a, const Vec3T<T>& b) {
  const Vec3T<T> c = a.cross(b);
  const T d = a.dot(b);
  return v * d + c.cross(v) + c * (c.dot(v) / (T(1.0) + d));
}

/// Signed angle from u to v about the unit axis n (both u and v perpendicular to n).
template <class T>
T signed_angle(const Vec3T<T>& u, const Vec3T<T>& v, const Vec3T<T>& n) {
  using std::atan2;
  return atan2(u.cross(v).dot(n), u.dot(v));
}

/// Material directors of an edge: the reference director r rotated by theta about the tangent t
/// (Fig. 4.1a). Returns {m1, m2}; m3 = t.
template <class T>
std::array<Vec3T<T>, 2> material_directors(const Vec3T<T>& t, const Vec3T<T>& r, const T& theta) {
  using std::cos;
  using std::sin;
  const T c = cos(theta), s = sin(theta);
  const Vec3T<T> r2 = t.cross(r);
  return {r * c + r2 * s, r2 * c - r * s};
}

/// A unit vector perpendicular to the unit vector t (a deterministic choice).
inline Vec3 any_perpendicular(const Vec3& t) {
  const Vec3 trial = std::abs(t.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (trial - trial.dot(t) * t).normalized();
}

/// The time-parallel reference frames of every rod edge (eq. 4.4 context: "we use the
/// time-parallel reference frame"). Edge e joins vertices (a, b) and carries the material angle
/// DOF number e. Stored per edge: the unit tangent and the reference director at the last accepted
/// step. During a step the reference director is a function of the current tangent only:
///   r(t) = P_{t_old -> t} r_old,
/// so every energy using it is a smooth function of the positions, differentiated exactly.
class RodFrames {
public:
  RodFrames() = default;

  /// Adds an edge (a, b) with its tangent and reference director at rest (director made
  /// orthonormal to the tangent). Returns the edge's index (= its angle DOF index).
  int add_edge(int a, int b, const Vec3& xa, const Vec3& xb, const Vec3& reference) {
    const Vec3 e = xb - xa;
    if (!(e.norm() > 0.0))
      raise<input_error>("rod edge ", size(), " (vertices ", a, ", ", b, ") has zero length");
    const Vec3 t = e.normalized();
    Vec3 r = reference - reference.dot(t) * t;
    if (!(r.norm() > 1e-12))
      raise<input_error>("rod edge ", size(), ": reference director is parallel to the edge");
    edges_.push_back({a, b});
    tangent_.push_back(t);
    reference_.push_back(r.normalized());
    return size() - 1;
  }

  [[nodiscard]] int size() const { return static_cast<int>(edges_.size()); }
  [[nodiscard]] bool empty() const { return edges_.empty(); }
  [[nodiscard]] const std::array<int, 2>& edge(int e) const { return edges_[static_cast<std::size_t>(e)]; }
  [[nodiscard]] const Vec3& tangent(int e) const { return tangent_[static_cast<std::size_t>(e)]; }
  [[nodiscard]] const Vec3& reference(int e) const { return reference_[static_cast<std::size_t>(e)]; }

  /// The time-parallel reference director of edge e for the current unit tangent t.
  template <class T>
  [[nodiscard]] Vec3T<T> reference_director(int e, const Vec3T<T>& t) const {
    return parallel_transport<T>(reference(e).template cast<T>(), tangent(e).template cast<T>(), t);
  }

  /// Material frame {m1, m2, m3} of edge e for current endpoint positions and material angle.
  template <class T>
  [[nodiscard]] std::array<Vec3T<T>, 3> material_frame(int e, const Vec3T<T>& xa, const Vec3T<T>& xb,
                                                       const T& theta) const {
    const Vec3T<T> t = (xb - xa).normalized();
    const Vec3T<T> r = reference_director<T>(e, t);
    const auto m = material_directors<T>(t, r, theta);
    return {m[0], m[1], t};
  }

  /// True when edge e's current tangent is transportable from the stored one (not reversed).
  [[nodiscard]] bool transportable(int e, const Vec3& t) const { return 1.0 + tangent(e).dot(t) > 1e-10; }

  /// After an accepted step: transport every reference director to the current tangent and store
  /// it (re-orthonormalised against round-off). `position(v)` returns vertex v's position.
  template <class Positions>
  void update(const Positions& position) {
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      const Vec3 t = (position(edges_[e][1]) - position(edges_[e][0])).normalized();
      Vec3 r = parallel_transport<double>(reference_[e], tangent_[e], t);
      r = (r - r.dot(t) * t).normalized();
      tangent_[e] = t;
      reference_[e] = r;
    }
  }

  /// Checkpoint state (integrate/checkpoint.hpp): per edge the stored tangent and reference director,
  /// [t_x, t_y, t_z, r_x, r_y, r_z], 6 doubles per edge; load_state restores them bit for bit.
  [[nodiscard]] std::size_t state_size() const { return 6 * edges_.size(); }
  void save_state(std::span<double> out) const {
    check_state_size(out.size());
    for (std::size_t e = 0; e < edges_.size(); ++e)
      for (int c = 0; c < 3; ++c) {
        out[6 * e + static_cast<std::size_t>(c)] = tangent_[e][c];
        out[6 * e + 3 + static_cast<std::size_t>(c)] = reference_[e][c];
      }
  }
  void load_state(std::span<const double> in) {
    check_state_size(in.size());
    for (std::size_t e = 0; e < edges_.size(); ++e)
      for (int c = 0; c < 3; ++c) {
        tangent_[e][c] = in[6 * e + static_cast<std::size_t>(c)];
        reference_[e][c] = in[6 * e + 3 + static_cast<std::size_t>(c)];
      }
  }

  /// Rigidly rotates the stored frames (used to state rigid-motion invariance).
  void rotate(const Mat3& R) {
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      tangent_[e] = R * tangent_[e];
      reference_[e] = R * reference_[e];
    }
  }

private:
  void check_state_size(std::size_t n) const {
    if (n != state_size())
      raise<input_error>("RodFrames: state of ", n, " doubles for ", size(), " edges (", state_size(), ")");
  }

  std::vector<std::array<int, 2>> edges_;
  std::vector<Vec3> tangent_;
  std::vector<Vec3> reference_;
};

/// Wraps an angle difference to [-pi, pi).
inline double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  return a - two_pi * std::floor((a + std::numbers::pi) / two_pi);
}

} // namespace anydim
