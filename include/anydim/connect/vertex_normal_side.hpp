#pragma once
// A side whose twisting axis is a vertex normal of a triangle fan (thesis §5.1.3):
//   shell interior vertex  m3 the vertex normal of the one-ring, m1 one incident edge projected
//                          orthogonal to m3 (Fig. 5.5b);
//   solid, one-ring option the solid's exterior triangulation around the vertex plays the shell's
//                          role ("mimic the shell interior case").
// "Using only a single edge ... can slightly bias the behavior with respect to that edge ... it can
// be avoided by creating a duplicate twisting energy for each incident edge, and re-scaling the
// stiffness": the side stores which ring edge gives m1, and the connection builder can make one
// stencil per ring edge with stiffness / valence.
//
// Slots: 0 the centre c, 1..n the ring vertices w_1..w_n in fan order, padded with the centre up to
// the capacity R (the stencil has a fixed size; padded slots do not enter the frame). The normal is
// the area-weighted sum  N = sum_i (w_i - c) x (w_{i+1} - c)  over the fan's triangles (closed fans
// wrap around), times `sign` (the builder chooses it: into the solid, or away from the other side).
#include <anydim/connect/frame.hpp>
#include <anydim/core/errors.hpp>

#include <array>
#include <vector>

namespace anydim {

template <int R>
requires(R >= 2) class VertexNormalSide {
public:
  static constexpr int capacity = R;
  static constexpr int shared_vertices = 1;
  static constexpr int vertex_slots = R + 1;
  static constexpr int angle_slots = 0;
  static constexpr bool uses_rod_frames = false;
  static constexpr const char* kind = "vertex normal";

  VertexNormalSide() = default;
  /// `centre`, the ring vertices in fan order, whether the fan is closed, the ring vertex whose edge
  /// gives m1 (an index into `ring`), and the sign of the normal.
  VertexNormalSide(int centre, const std::vector<int>& ring, bool closed, int edge_choice, int sign)
      : count_(static_cast<int>(ring.size())), closed_(closed), edge_(edge_choice),
        sign_(sign >= 0 ? 1 : -1) {
    if (count_ < 2 || (closed && count_ < 3))
      raise<input_error>("VertexNormalSide: vertex ", centre, " has a fan of ", count_, " ring vertices");
    if (count_ > R)
      raise<input_error>("VertexNormalSide: vertex ", centre, " has valence ", count_,
                         " above the side's capacity ", R);
    if (edge_choice < 0 || edge_choice >= count_)
      raise<input_error>("VertexNormalSide: edge choice ", edge_choice, " out of range (", count_,
                         " ring vertices)");
    v_.fill(centre);
    for (int i = 0; i < count_; ++i)
      v_[static_cast<std::size_t>(i + 1)] = ring[static_cast<std::size_t>(i)];
  }

  [[nodiscard]] int vertex(int k) const { return v_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] int angle(int /*k*/) const { return -1; }
  [[nodiscard]] int valence() const { return count_; }
  [[nodiscard]] bool closed() const { return closed_; }
  [[nodiscard]] int edge_choice() const { return edge_; }
  [[nodiscard]] int sign() const { return sign_; }

  /// The (unnormalised, signed) area-weighted vertex normal N.
  template <class T>
  [[nodiscard]] Vec3T<T> normal(const std::array<Vec3T<T>, R + 1>& x) const {
    Vec3T<T> N = Vec3T<T>::Zero();
    const int tris = closed_ ? count_ : count_ - 1;
    for (int i = 0; i < tris; ++i) {
      const int j = (i + 1) % count_;
      N += Vec3T<T>(x[static_cast<std::size_t>(i + 1)] - x[0])
               .cross(Vec3T<T>(x[static_cast<std::size_t>(j + 1)] - x[0]));
    }
    return N * T(static_cast<double>(sign_));
  }

  template <class T>
  [[nodiscard]] Frame<T> frame(const std::array<Vec3T<T>, R + 1>& x, const std::array<T, 0>& /*theta*/,
                               const RodFrames* /*frames*/) const {
    return frame_from_axis<T>(normal<T>(x), Vec3T<T>(x[static_cast<std::size_t>(edge_ + 1)] - x[0]));
  }

  [[nodiscard]] bool admissible(const std::array<Vec3, R + 1>& x, const std::array<double, 0>& theta,
                                const RodFrames* frames) const {
    for (const auto& p : x)
      if (!p.allFinite()) return false;
    if (!(normal<double>(x).norm() > 0.0)) return false;
    return finite_frame<double>(frame<double>(x, theta, frames));
  }

private:
  std::array<int, R + 1> v_{};
  int count_ = 0;
  bool closed_ = false;
  int edge_ = 0;
  int sign_ = 1;
};

/// The ring capacity the connection builder uses (valence up to 8, which covers regular triangle
/// grids (6), icospheres (5, 6) and box surfaces (<= 8); larger valences fall back to a SimplexSide
/// with the vertex normal as its axis). It fixes the stencil size: 3 (8 + 1) DOFs per side.
inline constexpr int default_ring_capacity = 8;
using ShellInteriorSide = VertexNormalSide<default_ring_capacity>;

} // namespace anydim
