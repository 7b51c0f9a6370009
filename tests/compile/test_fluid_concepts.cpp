// Positive and negative concept checks of the fluid module and its solids: compiling is passing.
#include <anydim/fluid.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>
#include <anydim/grid/cut_cell.hpp>
#include <anydim/grid/level_set.hpp>
#include <anydim/grid/level_set_mesh.hpp>
#include <anydim/grid/level_set_shapes.hpp>
#include <anydim/particles.hpp>

#include <type_traits>
#include <utility>

using namespace anydim;

// SignedDistance: analytic shapes, CSG, transforms, the nodal level set.
static_assert(SignedDistance<Sphere<2>> && SignedDistance<Sphere<3>>);
static_assert(SignedDistance<Box<2>> && SignedDistance<Box<3>> && SignedDistance<HalfSpace<3>>);
static_assert(SignedDistance<Union<Sphere<3>, Box<3>>> && SignedDistance<Difference<Box<2>, Sphere<2>>>);
static_assert(SignedDistance<Intersection<Box<3>, HalfSpace<3>>> && SignedDistance<Complement<Sphere<2>>>);
static_assert(SignedDistance<Transformed<Union<Box<3>, Box<3>>>>);
static_assert(SignedDistance<NodeLevelSet<2>> && SignedDistance<NodeLevelSet<3>>);
#if defined(ANYDIM_HAS_CGAL)
static_assert(SignedDistance<MeshSignedDistance> && MeshSignedDistance::dimension == 3);
#endif

struct NoDimension {
  double distance(const Vec2&) const { return 0.0; }
};
struct FourDimensional {
  static constexpr int dimension = 4;
  double distance(const Vec<4>&) const { return 0.0; }
};
struct GradientNotDistance {
  static constexpr int dimension = 3;
  Vec3 distance(const Vec3& x) const { return x; }
};
static_assert(!SignedDistance<NoDimension>);
static_assert(!SignedDistance<FourDimensional>);
static_assert(!SignedDistance<GradientNotDistance>);

// Mixed-dimension CSG does not form.
template <class A, class B>
concept can_unite = requires {
  typename Union<A, B>;
};
static_assert(can_unite<Sphere<2>, Box<2>> && !can_unite<Sphere<2>, Box<3>>);

// Particle policies of the fluid side model the particles module's ParticlePolicy.
static_assert(ParticlePolicy<SolidHalt<NodeLevelSet<2>>, 2> && ParticlePolicy<SolidPushOut<Sphere<3>>, 3>);
// The direct interpolant the smoke solver builds is a VelocityField (with Jacobian).
static_assert(
    VelocityFieldWithJacobian<decltype(DirectInterpolation{}(std::declval<const InterpolantContext<3>&>()))>);
// The smoke solver accepts any SignedDistance as its solid, and nothing else.
static_assert(std::is_constructible_v<SmokeSolver<2>, SmokeConfig<2>, Sphere<2>>);
static_assert(std::is_constructible_v<SmokeSolver<3>, SmokeConfig<3>, Union<Box<3>, Sphere<3>>>);
static_assert(!std::is_constructible_v<SmokeSolver<3>, SmokeConfig<3>, Sphere<2>>);
static_assert(!std::is_constructible_v<SmokeSolver<2>, SmokeConfig<2>, GradientNotDistance>);

// InterpolantBuilder: the direct interpolant, Curl-Flow, lambdas; near misses.
static_assert(InterpolantBuilder<DirectInterpolation, 2> && InterpolantBuilder<DirectInterpolation, 3>);
static_assert(InterpolantBuilder<CurlFlowInterpolation<2, 2>, 2> &&
              InterpolantBuilder<CurlFlowInterpolation<3, 2>, 3>);
static_assert(!InterpolantBuilder<CurlFlowInterpolation<3, 2>, 2>);
struct ReturnsAVelocity {
  Vec2 operator()(const InterpolantContext<2>&) const { return Vec2::Zero(); }
};
static_assert(!InterpolantBuilder<ReturnsAVelocity, 2>);
inline auto lambda_builder = [](const InterpolantContext<3>& c) { return MacMultilinear<3>(c.velocity); };
static_assert(InterpolantBuilder<decltype(lambda_builder), 3>);
