// Mesh module: positive and negative concept checks (compiling is passing).
#include <anydim/mesh.hpp>

namespace mesh_concepts {
using namespace anydim;

// ImplicitFunction: f(const Vec3&) -> double, negative inside.
static_assert(ImplicitFunction<SphereFunction>);
inline auto box_fn = [](const Vec3& x) { return x.cwiseAbs().maxCoeff() - 1.0; };
static_assert(ImplicitFunction<decltype(box_fn)>);
static_assert(ImplicitFunction<float (*)(const Vec3&)>);
inline auto inside_predicate = [](const Vec3& x) { return x.norm() < 1; }; // bool: no distance to search
static_assert(!ImplicitFunction<decltype(inside_predicate)>);
inline auto coordinates = [](double x, double y, double z) {
  return x * x + y * y + z * z - 1;
}; // not a point
static_assert(!ImplicitFunction<decltype(coordinates)>);
inline auto mutating = [](Vec3& x) { return x.norm(); }; // needs a non-const argument
static_assert(!ImplicitFunction<decltype(mutating)>);
static_assert(!ImplicitFunction<double>);

// Simplex<K> exists exactly for SimplexDimension<K>; faces and models are generic over K.
template <int K>
concept simplex_exists = requires {
  typename Simplex<K>;
};
static_assert(simplex_exists<1> && simplex_exists<2> && simplex_exists<3>);
static_assert(!simplex_exists<0> && !simplex_exists<4>);
static_assert(std::tuple_size_v<Simplex<3>> == 4 && std::tuple_size_v<FaceIds<3, 1>> == 6);
static_assert(std::tuple_size_v<FaceIds<3, 2>> == 4 && std::tuple_size_v<FaceIds<2, 1>> == 3);
static_assert(model_of<1> == Model::Rod && model_of<2> == Model::Shell && model_of<3> == Model::Solid);
static_assert(model_dimension(Model::Shell) == 2);
template <int K, int J>
concept faces_exist = requires(const SimplicialComplex& c) {
  c.faces<K, J>(0);
};
static_assert(faces_exist<3, 0> && faces_exist<3, 2> && faces_exist<2, 1>);
static_assert(!faces_exist<2, 2> && !faces_exist<1, 1> && !faces_exist<4, 1>);
template <int J, int K>
concept cofaces_exist = requires(const SimplicialComplex& c) {
  c.cofaces<J, K>(0);
};
static_assert(cofaces_exist<0, 3> && cofaces_exist<1, 2> && !cofaces_exist<2, 2> && !cofaces_exist<3, 4>);

// the boundary-face convention: face i of a K-simplex omits local vertex i
static_assert(local_faces<2, 1>()[0] == std::array<int, 2>{1, 2});
static_assert(local_faces<3, 2>()[1] == std::array<int, 3>{2, 0, 3}); // (-1)^1: odd faces swapped

// typed mesh errors are input_errors
static_assert(std::derived_from<duplicate_vertex_error, mesh_error> &&
              std::derived_from<mesh_error, input_error>);
static_assert(!std::same_as<inverted_simplex_error, degenerate_simplex_error>);
} // namespace mesh_concepts
