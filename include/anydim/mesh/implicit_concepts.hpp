#pragma once
// ImplicitFunction: a solid given by a scalar function of position, negative inside, positive
// outside, zero on the surface (the input of mesh_implicit in cgal_mesh3.hpp).
#include <anydim/core/vec.hpp>

#include <concepts>

namespace anydim {

/// Models: any callable f(const Vec3&) -> double-convertible; f < 0 inside the solid.
/// Near misses: a callable of three coordinates (x, y, z), a predicate returning bool (no distance
/// information for the surface search), a callable needing a non-const argument.
template <class F>
concept ImplicitFunction = std::invocable<const F&, const Vec3&> &&
                           std::convertible_to < std::invoke_result_t<const F&, const Vec3&>,
double > &&!std::same_as<std::remove_cvref_t<std::invoke_result_t<const F&, const Vec3&>>, bool>;

/// Signed distance to a sphere: a ready model.
struct SphereFunction {
  Vec3 center = Vec3::Zero();
  double radius = 1.0;
  double operator()(const Vec3& x) const { return (x - center).norm() - radius; }
};

} // namespace anydim
