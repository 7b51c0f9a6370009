#pragma once
// The SignedDistance concept: what solids are described by (thesis ch. 10: "we represent solids
// using node-based level sets"). Analytic shapes (grid/level_set_shapes.hpp), the CGAL triangle-mesh
// distance (grid/level_set_mesh.hpp) and the sampled NodeLevelSet (grid/level_set.hpp) model it.
//
// Sign convention, everywhere in anydim: distance < 0 inside the solid, > 0 in the fluid, 0 on the
// surface. A node with distance <= 0 counts as solid (so the fluid is the open set phi > 0).
#include <anydim/core/dimension.hpp>
#include <anydim/core/vec.hpp>

#include <concepts>

namespace anydim {

/// A (signed) distance to a solid in D = S::dimension dimensions: s.distance(x) is negative inside
/// the solid and positive outside it. Exact Euclidean distance is not required (a union's min is a
/// lower bound outside), but |distance| should not exceed the true distance by much: collision
/// handling and cut cells only use the sign and the zero crossing of its nodal samples.
template <class S>
concept SignedDistance = requires {
  { S::dimension } -> std::convertible_to<int>;
}
&&GridDimension<S::dimension>&& requires(const S& s, const Vec<S::dimension>& x) {
  { s.distance(x) } -> std::convertible_to<double>;
};

} // namespace anydim
