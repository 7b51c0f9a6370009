#pragma once
// The side kinds the connection builder uses, in kind order (a pair is stored with the lower kind as
// side A; see build.hpp for why rods come last), and a compile-time index of a type in a variant.
#include <anydim/connect/edge_normal_side.hpp>
#include <anydim/connect/rod_side.hpp>
#include <anydim/connect/simplex_side.hpp>
#include <anydim/connect/vertex_normal_side.hpp>

#include <type_traits>
#include <variant>

namespace anydim {

using PointSideVariant = std::variant<SolidTetSide, ShellBoundarySide, ShellInteriorSide, RodVertexSide>;
using CurveSideVariant = std::variant<RodEdgeSide, ShellBoundaryEdgeSide, SurfaceEdgeSide>;

namespace detail {
template <class T, class V>
struct variant_index;
template <class T, class... U>
struct variant_index<T, std::variant<U...>> {
  static constexpr int value = [] {
    int i = 0, r = -1;
    ((std::is_same_v<T, U> ? (r = i, ++i) : ++i), ...);
    return r;
  }();
};
} // namespace detail

} // namespace anydim
