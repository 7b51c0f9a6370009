#pragma once
// The rod side of a connection (thesis §5.1.3: "For rods, the natural coordinate frame is its
// inherent material frame"; §5.2: "The coordinate frame for a rod is simply its material frame").
//
// RodSide<1> (point connections): slot 0 is the shared vertex, slot 1 the other end of the incident
// rod edge; m3 points from the shared vertex along the edge. RodSide<2> (curve connections): the rod
// edge is the shared edge, slots 0 and 1 in the curve's order; m3 runs from slot 0 to slot 1. In both
// the frame is the material frame {m1, m2, t} of the edge (time-parallel reference director rotated
// by the material angle theta, rod_frames.hpp), reversed to {m1, -m2, -t} when the edge's stored
// orientation is opposite to the slot order, so theta is one of the side's DOFs.
#include <anydim/connect/frame.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/elastic/rod_frames.hpp>

#include <array>

namespace anydim {

template <int Shared>
requires(Shared == 1 || Shared == 2) class RodSide {
public:
  static constexpr int shared_vertices = Shared;
  static constexpr int vertex_slots = 2;
  static constexpr int angle_slots = 1;
  static constexpr bool uses_rod_frames = true;
  static constexpr const char* kind = "rod";

  RodSide() = default;
  /// Rod edge `edge` of `frames`; `first` is the vertex of slot 0 (the shared vertex for a point
  /// connection, the curve's first vertex for a curve connection) and must be an end of the edge.
  RodSide(int edge, const RodFrames& frames, int first) : edge_(edge) {
    if (edge < 0 || edge >= frames.size())
      raise<input_error>("RodSide: rod edge ", edge, " does not exist (", frames.size(), " rod edges)");
    const auto [a, b] = frames.edge(edge);
    if (first == a) {
      v_ = {a, b};
      reversed_ = false;
    } else if (first == b) {
      v_ = {b, a};
      reversed_ = true;
    } else {
      raise<input_error>("RodSide: vertex ", first, " is not an end of rod edge ", edge, " (vertices ", a,
                         ", ", b, ")");
    }
  }

  [[nodiscard]] int vertex(int k) const { return v_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] int angle(int /*k*/) const { return edge_; }
  [[nodiscard]] int edge() const { return edge_; }
  [[nodiscard]] bool reversed() const { return reversed_; }

  template <class T>
  [[nodiscard]] Frame<T> frame(const std::array<Vec3T<T>, 2>& x, const std::array<T, 1>& theta,
                               const RodFrames* frames) const {
    const Vec3T<T>& tail = reversed_ ? x[1] : x[0];
    const Vec3T<T>& head = reversed_ ? x[0] : x[1];
    const auto m = frames->template material_frame<T>(edge_, tail, head, theta[0]);
    return oriented<T>(Frame<T>{m[0], m[1], m[2]}, reversed_ ? -1 : 1);
  }

  [[nodiscard]] bool admissible(const std::array<Vec3, 2>& x, const std::array<double, 1>& theta,
                                const RodFrames* frames) const {
    if (frames == nullptr || edge_ >= frames->size() || !std::isfinite(theta[0])) return false;
    const Vec3 e = reversed_ ? Vec3(x[0] - x[1]) : Vec3(x[1] - x[0]);
    if (!(e.norm() > 0.0)) return false;
    return frames->transportable(edge_, e.normalized());
  }

private:
  int edge_ = 0;
  std::array<int, 2> v_{0, 0};
  bool reversed_ = false;
};

using RodVertexSide = RodSide<1>;
using RodEdgeSide = RodSide<2>;

} // namespace anydim
