#pragma once
// Shell and solid sides of a curve connection (thesis §5.2, "Choosing Coordinate Frames at Edges"):
// m3 the unit tangent of the shared edge, m1 "the normal of a single triangle for shell boundary
// edges, or the average normal of two incident triangles for interior edges"; m2 = m3 x m1.
//   EdgeNormalSide<1>  shell boundary edge; one triangle of a solid around an embedded rod ("an
//                      independent energy for each triangle from the set of tetrahedra incident on
//                      the shared edge");
//   EdgeNormalSide<2>  shell interior edge; a solid's surface curve ("m1 is the average edge normal
//                      from the two incident [exterior] triangles").
// Slots: 0, 1 the shared edge (a, b), then the W wing vertices p (and q). The triangle normals are
// N1 = e x (p - a), N2 = (q - a) x e with e = b - a (the hinge convention: both agree on a flat
// pair and bisect a folded one), m1 = sign * unit(N1/|N1| (+ N2/|N2|)).
#include <anydim/connect/frame.hpp>
#include <anydim/core/errors.hpp>

#include <array>

namespace anydim {

template <int W>
requires(W == 1 || W == 2) class EdgeNormalSide {
public:
  static constexpr int wings = W;
  static constexpr int shared_vertices = 2;
  static constexpr int vertex_slots = 2 + W;
  static constexpr int angle_slots = 0;
  static constexpr bool uses_rod_frames = false;
  static constexpr const char* kind = W == 1 ? "edge (one triangle)" : "edge (two triangles)";

  EdgeNormalSide() = default;
  EdgeNormalSide(int a, int b, const std::array<int, W>& wing, int sign = 1) : sign_(sign >= 0 ? 1 : -1) {
    v_[0] = a;
    v_[1] = b;
    for (int w = 0; w < W; ++w) {
      v_[static_cast<std::size_t>(2 + w)] = wing[static_cast<std::size_t>(w)];
      if (wing[static_cast<std::size_t>(w)] == a || wing[static_cast<std::size_t>(w)] == b)
        raise<input_error>("EdgeNormalSide: wing vertex ", wing[static_cast<std::size_t>(w)],
                           " lies on the edge ", a, "-", b);
    }
  }

  [[nodiscard]] int vertex(int k) const { return v_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] int angle(int /*k*/) const { return -1; }
  [[nodiscard]] int sign() const { return sign_; }

  /// The (signed) edge normal before normalisation: sum of the unit triangle normals.
  template <class T>
  [[nodiscard]] Vec3T<T> edge_normal(const std::array<Vec3T<T>, 2 + W>& x) const {
    const Vec3T<T> e = x[1] - x[0];
    Vec3T<T> n = unit<T>(Vec3T<T>(e.cross(Vec3T<T>(x[2] - x[0]))));
    if constexpr (W == 2) n += unit<T>(Vec3T<T>(Vec3T<T>(x[3] - x[0]).cross(e)));
    return n * T(static_cast<double>(sign_));
  }

  template <class T>
  [[nodiscard]] Frame<T> frame(const std::array<Vec3T<T>, 2 + W>& x, const std::array<T, 0>& /*theta*/,
                               const RodFrames* /*frames*/) const {
    return frame_from_axis<T>(Vec3T<T>(x[1] - x[0]), edge_normal<T>(x));
  }

  [[nodiscard]] bool admissible(const std::array<Vec3, 2 + W>& x, const std::array<double, 0>& theta,
                                const RodFrames* frames) const {
    for (const auto& p : x)
      if (!p.allFinite()) return false;
    const Vec3 e = x[1] - x[0];
    if (!(e.norm() > 0.0)) return false;
    for (int w = 0; w < W; ++w)
      if (!(e.cross(x[static_cast<std::size_t>(2 + w)] - x[0]).norm() > 0.0)) return false;
    if (!(edge_normal<double>(x).norm() > 1e-12)) return false; // a fully folded pair has no average normal
    return finite_frame<double>(frame<double>(x, theta, frames));
  }

private:
  std::array<int, 2 + W> v_{};
  int sign_ = 1;
};

using ShellBoundaryEdgeSide = EdgeNormalSide<1>;
using SurfaceEdgeSide = EdgeNormalSide<2>;

} // namespace anydim
