#pragma once
// Compile-time choice of the connection kinds a model holds (thesis §5.1, §5.2; "skip what a scene
// doesn't need", at compile time too).
//
// A kind is an ordered pair of side types, PointKind<A, B> (a PointConnection<A, B>) or
// CurveKind<A, B> (a CurveConnection<A, B>), stored with the lower side kind (PointSideVariant /
// CurveSideVariant order) as A. ConnectionKinds<K...> lists the kinds of a model; only those energy
// terms are instantiated, and a mesh that needs another kind is a typed error naming the connection.
//   AllConnectionKinds            the 10 point and 5 curve kinds the builder can make;
//   connection_kinds_for<Parts>   those whose two sides the model's parts can produce (a side is
//                                 produced by rods, shells or solids as `side_parts` says), the
//                                 default of build_connected_model: a rod + shell model holds no
//                                 solid-side kind;
//   ConnectionKinds<PointKind<ShellInteriorSide, RodVertexSide>>   a hand-picked list.
#include <anydim/connect/side_variants.hpp>

#include <tuple>
#include <type_traits>
#include <variant>

namespace anydim {

template <class A, class B>
struct PointKind {
  using side_a = A;
  using side_b = B;
};
template <class A, class B>
struct CurveKind {
  using side_a = A;
  using side_b = B;
};
template <class... K>
struct ConnectionKinds {};

namespace detail {
// Which model parts produce a side (bits: 1 rods, 2 shells, 4 solids): build.hpp's side choice --
// a solid vertex takes SolidTetSide or, with SolidVertexFrame::surface_one_ring, the surface
// vertex normal; a solid edge takes the exterior triangles' edge-normal sides, like a shell.
template <class S>
constexpr int side_parts_of() {
  constexpr int rods = 1, shells = 2, solids = 4;
  if constexpr (std::is_same_v<S, RodVertexSide> || std::is_same_v<S, RodEdgeSide>)
    return rods;
  else if constexpr (std::is_same_v<S, ShellBoundarySide>)
    return shells;
  else if constexpr (std::is_same_v<S, SolidTetSide>)
    return solids;
  else if constexpr (std::is_same_v<S, ShellInteriorSide> || std::is_same_v<S, ShellBoundaryEdgeSide> ||
                     std::is_same_v<S, SurfaceEdgeSide>)
    return shells | solids;
  else
    return 0; // a side the builder never makes
}
template <class S>
inline constexpr int side_parts = side_parts_of<S>();

template <class Parts>
inline constexpr int parts_mask = (Parts::rods ? 1 : 0) | (Parts::shells ? 2 : 0) | (Parts::solids ? 4 : 0);

template <template <class, class> class Kind, class V>
struct ordered_kinds;
// every ordered pair A <= B of the variant's alternatives (rod-rod curve pairs cannot occur: two
// rods never share an edge, it is one rod edge)
template <template <class, class> class Kind, class... S>
struct ordered_kinds<Kind, std::variant<S...>> {
  template <class A, class B>
  static constexpr bool used =
      variant_index<A, std::variant<S...>>::value <= variant_index<B, std::variant<S...>>::value &&
      !(std::is_same_v<A, RodEdgeSide> && std::is_same_v<B, RodEdgeSide>);
  template <class A>
  using row = decltype(std::tuple_cat(
      std::declval<std::conditional_t<used<A, S>, std::tuple<Kind<A, S>>, std::tuple<>>>()...));
  using type = decltype(std::tuple_cat(std::declval<row<S>>()...));
};

template <class Tuple>
struct kinds_from_tuple;
template <class... K>
struct kinds_from_tuple<std::tuple<K...>> {
  using type = ConnectionKinds<K...>;
};

template <int Mask, class Kinds>
struct filter_kinds;
template <int Mask, class... K>
struct filter_kinds<Mask, ConnectionKinds<K...>> {
  template <class k>
  static constexpr bool keep = (side_parts<typename k::side_a> & Mask) &&
                               (side_parts<typename k::side_b> & Mask);
  using type = typename kinds_from_tuple<decltype(std::tuple_cat(
      std::declval<std::conditional_t<keep<K>, std::tuple<K>, std::tuple<>>>()...))>::type;
};

template <class Kinds, class K>
struct has_kind;
template <class... K, class X>
struct has_kind<ConnectionKinds<K...>, X> : std::bool_constant<(std::is_same_v<K, X> || ...)> {};
} // namespace detail

/// The 10 point and 5 curve kinds the builder can make.
using AllConnectionKinds = typename detail::kinds_from_tuple<decltype(std::tuple_cat(
    std::declval<typename detail::ordered_kinds<PointKind, PointSideVariant>::type>(),
    std::declval<typename detail::ordered_kinds<CurveKind, CurveSideVariant>::type>()))>::type;

/// The kinds whose two sides the parts of a model (ModelParts) can produce.
template <class Parts>
using connection_kinds_for =
    typename detail::filter_kinds<detail::parts_mask<Parts>, AllConnectionKinds>::type;

/// Whether ConnectionKinds `Kinds` holds the kind K.
template <class Kinds, class K>
inline constexpr bool has_connection_kind = detail::has_kind<Kinds, K>::value;

/// Names of the side kinds (error messages).
template <class S>
constexpr const char* side_kind_name() {
  if constexpr (std::is_same_v<S, SolidTetSide>)
    return "SolidTetSide";
  else if constexpr (std::is_same_v<S, ShellBoundarySide>)
    return "ShellBoundarySide";
  else if constexpr (std::is_same_v<S, ShellInteriorSide>)
    return "ShellInteriorSide";
  else if constexpr (std::is_same_v<S, RodVertexSide>)
    return "RodVertexSide";
  else if constexpr (std::is_same_v<S, RodEdgeSide>)
    return "RodEdgeSide";
  else if constexpr (std::is_same_v<S, ShellBoundaryEdgeSide>)
    return "ShellBoundaryEdgeSide";
  else if constexpr (std::is_same_v<S, SurfaceEdgeSide>)
    return "SurfaceEdgeSide";
  else
    return "side";
}

} // namespace anydim
