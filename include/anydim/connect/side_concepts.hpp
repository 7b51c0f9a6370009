#pragma once
// The Side concept: one side of a connection (thesis §5.1.3 and "Choosing Coordinate Frames at
// Edges", §5.2; docs/design.md §1.7).
//
// A side is the part of one component that a connection looks at: a fixed list of vertex slots
// (the shared vertex or edge first) and rod-angle slots, and a rule producing the orthonormal frame
// {m1, m2, m3} at the shared vertex / edge from the current positions (and material angles), written
// once over the scalar type so that Dual<N> differentiates it. Point connections need sides whose
// m3 points away from the shared vertex into the side's own component (PointSide: one shared
// vertex); curve connections need sides whose m3 runs along the shared edge from its first to its
// second vertex (CurveSide: two shared vertices).
//
// Requirements (S a side type, s a const S, x positions of its slots, th its angles, f rod frames):
//   S::shared_vertices        1 (point) or 2 (curve); slots 0 .. shared-1 are the shared vertices
//   S::vertex_slots           number of vertex slots (>= shared_vertices)
//   S::angle_slots            number of rod material angles the frame reads (0 or 1)
//   S::uses_rod_frames        true when the frame reads the time-parallel rod frames
//   S::kind                   a name for messages and descriptions ("rod", "shell boundary", ...)
//   s.vertex(k) -> int        global vertex id of slot k
//   s.angle(k) -> int         rod edge (= angle DOF) index of angle slot k
//   s.frame<T>(x, th, f)      Frame<T> for T = double and T = Dual<N>
//   s.admissible(x, th, f)    false where the frame is undefined (degenerate simplex, reversed rod edge)
#include <anydim/connect/frame.hpp>
#include <anydim/elastic/dual.hpp>
#include <anydim/elastic/rod_frames.hpp>

#include <array>
#include <concepts>

namespace anydim {

template <class S>
concept Side = requires(const S& s, int k, const std::array<Vec3, S::vertex_slots>& x,
                        const std::array<double, S::angle_slots>& th,
                        const std::array<Vec3T<Dual<2>>, S::vertex_slots>& xd,
                        const std::array<Dual<2>, S::angle_slots>& thd, const RodFrames* f) {
  requires S::shared_vertices == 1 || S::shared_vertices == 2;
  requires S::vertex_slots >= S::shared_vertices;
  requires S::angle_slots >= 0;
  { S::uses_rod_frames } -> std::convertible_to<bool>;
  { S::kind } -> std::convertible_to<const char*>;
  { s.vertex(k) } -> std::convertible_to<int>;
  { s.angle(k) } -> std::convertible_to<int>;
  { s.template frame<double>(x, th, f) } -> std::same_as<Frame<double>>;
  { s.template frame<Dual<2>>(xd, thd, f) } -> std::same_as<Frame<Dual<2>>>;
  { s.admissible(x, th, f) } -> std::same_as<bool>;
};

/// A side of a point connection: one shared vertex, m3 pointing away from it into the component.
template <class S>
concept PointSide = Side<S> && S::shared_vertices == 1;

/// A side of a curve connection: a shared edge (slots 0, 1), m3 along it from slot 0 to slot 1.
template <class S>
concept CurveSide = Side<S> && S::shared_vertices == 2;

} // namespace anydim
