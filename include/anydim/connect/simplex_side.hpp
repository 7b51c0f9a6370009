#pragma once
// A side anchored in ONE simplex, written once over its dimension K (thesis §5.1.3):
//   K = 2  shell at a boundary vertex: m3 the tangent bisecting the incident triangles' total angle
//          at rest, m1 the normal of the triangle that contains the bisector (Fig. 5.5a);
//   K = 3  solid: m3 the surface vertex normal pointing into the solid, carried by "the single
//          tetrahedron penetrated by that vector" ("the stencil involves only one simplex on each side").
// Also the twisting-axis alternative of Fig. 5.7 (the shell's frame built from the rod's axis): any
// rest axis can be given.
//
// The frame follows the simplex through its extended edge matrix
//   M(x) = [x1 - x0, ..., xK - x0, (n)]   (3 x 3; for K = 2 the third column is the unit normal n),
// F = M(x) M(X)^-1 (the deformation gradient of the simplex, extended by the normal for K = 2):
//   m3 = unit(F m3_bar),   m1 = unit(F m1_bar - (F m1_bar . m3) m3),   m2 = m3 x m1.
// For K = 2 with m1_bar the rest normal, F m1_bar is the current unit normal, orthogonal to the
// in-plane axis, so m1 is exactly the triangle normal as the thesis prescribes.
// Slot 0 is the shared vertex, slots 1..K the simplex's other vertices.
#include <anydim/connect/frame.hpp>
#include <anydim/core/dimension.hpp>
#include <anydim/core/errors.hpp>

#include <array>
#include <cmath>
#include <Eigen/LU>

namespace anydim {

template <int K>
requires(K == 2 || K == 3) class SimplexSide {
public:
  static constexpr int dimension = K;
  static constexpr int shared_vertices = 1;
  static constexpr int vertex_slots = K + 1;
  static constexpr int angle_slots = 0;
  static constexpr bool uses_rod_frames = false;
  static constexpr const char* kind = K == 2 ? "shell triangle" : "solid tet";

  /// Extended edge matrix M(x) of the header comment.
  template <class T>
  static Eigen::Matrix<T, 3, 3> extended_edges(const std::array<Vec3T<T>, K + 1>& x) {
    Eigen::Matrix<T, 3, 3> M;
    for (int k = 0; k < K; ++k)
      M.col(k) = x[static_cast<std::size_t>(k + 1)] - x[0];
    if constexpr (K == 2) M.col(2) = unit<T>(Vec3T<T>(M.col(0).cross(M.col(1))));
    return M;
  }

  SimplexSide() = default;
  /// `vertices[0]` is the shared vertex; `rest` their rest positions; `axis` the rest twisting axis
  /// (pointing away from the shared vertex); `first` a rest first-director candidate (projected
  /// orthogonal to the axis; for K = 2 pass the normal, or leave it zero to get it).
  SimplexSide(const std::array<int, K + 1>& vertices, const std::array<Vec3, K + 1>& rest, const Vec3& axis,
              Vec3 first = Vec3::Zero())
      : v_(vertices) {
    const Eigen::Matrix3d M = extended_edges<double>(rest);
    const double scale = M.leftCols<K>().colwise().norm().maxCoeff();
    if (!(std::abs(M.determinant()) > 1e-12 * scale * scale * (K == 3 ? scale : 1.0)) || !M.allFinite())
      raise<input_error>("SimplexSide: ", (K == 2 ? "triangle" : "tet"), " at vertex ", vertices[0],
                         " is degenerate in its rest shape");
    if (!(axis.norm() > 0.0) || !axis.allFinite())
      raise<input_error>("SimplexSide: zero twisting axis at vertex ", vertices[0]);
    const Vec3 m3 = axis.normalized();
    if constexpr (K == 2)
      if (first.squaredNorm() == 0.0) first = M.col(2);
    if (first.squaredNorm() == 0.0) first = any_perpendicular(m3);
    Vec3 m1 = first - first.dot(m3) * m3;
    if (!(m1.norm() > 1e-9 * first.norm())) m1 = any_perpendicular(m3);
    const Eigen::Matrix3d Minv = M.inverse();
    a3_ = Minv * m3;
    a1_ = Minv * m1.normalized();
  }

  [[nodiscard]] int vertex(int k) const { return v_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] int angle(int /*k*/) const { return -1; }
  /// Rest axis and first director in the simplex's extended edge coordinates.
  [[nodiscard]] const Vec3& axis_coordinates() const { return a3_; }
  [[nodiscard]] const Vec3& director_coordinates() const { return a1_; }

  template <class T>
  [[nodiscard]] Frame<T> frame(const std::array<Vec3T<T>, K + 1>& x, const std::array<T, 0>& /*theta*/,
                               const RodFrames* /*frames*/) const {
    const Eigen::Matrix<T, 3, 3> M = extended_edges<T>(x);
    return frame_from_axis<T>(Vec3T<T>(M * a3_.cast<T>()), Vec3T<T>(M * a1_.cast<T>()));
  }

  [[nodiscard]] bool admissible(const std::array<Vec3, K + 1>& x, const std::array<double, 0>& theta,
                                const RodFrames* frames) const {
    for (const auto& p : x)
      if (!p.allFinite()) return false;
    if constexpr (K == 2)
      if (!((x[1] - x[0]).cross(x[2] - x[0]).norm() > 0.0)) return false;
    return finite_frame<double>(frame<double>(x, theta, frames));
  }

private:
  std::array<int, K + 1> v_{};
  Vec3 a3_ = Vec3::UnitZ();
  Vec3 a1_ = Vec3::UnitX();
};

using ShellBoundarySide = SimplexSide<2>;
using SolidTetSide = SimplexSide<3>;

} // namespace anydim
