#pragma once
// Mixed-dimensional simplicial complex: the one mesh every model lives on (thesis ch. 4-6, docs/design.md
// §1.6-1.7).
//
// "Each example is constructed by first designing a single non-manifold geometric mesh, and then
// tagging simplices and simplex-pairs with model types and connection types" (thesis ch. 6). This
// header is that mesh: vertices (rest positions in R^3), edges (K = 1), triangles (K = 2) and
// tetrahedra (K = 3) forming a conforming, possibly non-manifold complex. Adding a K-simplex adds (or
// finds) every lower-dimensional face of it; lower-dimensional simplices may also exist on their own
// (a free rod edge, a shell triangle). Every simplex, including faces of higher simplices (a rod
// along a tet edge, a shell on an interior tet face: the sandwich composite), may carry a material
// id; a tagged K-simplex is an element of the model of dimension K (Rod, Shell, Solid).
//
// API summary (K in {1,2,3} = SimplexDimension; J < K; ids are dense ints from 0):
//   SimplicialComplex c;
//   int v  = c.add_vertex(Vec3);                 c.vertex_count(); c.position(v); c.positions();
//   int id = c.add<K>(Simplex<K>{...});          // adds / finds the simplex and all its faces
//   int id = c.find<K>(Simplex<K>) (-1 if none); c.count<K>(); c.simplex<K>(id) (stored orientation)
//   c.faces<K, J>(id)      -> std::array<int, binomial(K+1, J+1)>   ids of the J-faces (J = 0: vertices)
//                             for J = K-1 >= 1 entry i is the face OPPOSITE local vertex i, otherwise
//                             lexicographic in local vertex order (see local_faces<K, J>()).
//   c.cofaces<J, K>(j)     -> std::span<const int>  K-simplices containing J-simplex j (sorted ids)
//   c.induced_sign<K>(id, i)  +1/-1: orientation the K-simplex induces on its face faces<K,K-1>(id)[i],
//                             relative to that face's stored orientation (boundary operator sign);
//                             two K-simplices sharing a face are consistently oriented iff their
//                             induced signs on it are opposite.
//   int m = c.add_material(Material{...});       c.material_table(); c.material_at(m)
//   c.tag<K>(id, m); c.tag<K>(Simplex<K>, m)     (missing simplex -> missing_simplex_error)
//   c.material<K>(id) (-1 = untagged); c.is_tagged<K>(id); c.tagged<K>() -> std::vector<int>
//   c.rest_edges<K>(id) -> Eigen 3xK [x1-x0, ..., xK-x0];   c.rest_measure<K>(id) (length/area/volume)
//   c.describe<K>(id) -> "triangle 4 (vertices 1 5 2)" for error messages
//   Topology queries (topology.hpp): boundary_faces<K>, non_manifold_faces<K>, components<K>,
//   orient_consistently<K>, manifold_face_pairs<K> (hinges for K = 2, rod bending pairs for K = 1).
//
// Incidence tables (cofaces) are built lazily on the first query after a modification, in O(size);
// call build_incidence() before querying from several threads.
#include <anydim/core/dimension.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace anydim {

/// A K-simplex: K+1 vertex ids, in the order that defines its orientation.
template <int K>
requires SimplexDimension<K>
using Simplex = std::array<int, K + 1>;

using Edge = Simplex<1>;
using Triangle = Simplex<2>;
using Tet = Simplex<3>;

/// The single-type model a tagged K-simplex belongs to (thesis ch. 4): its value is K.
enum class Model : int { Rod = 1, Shell = 2, Solid = 3 };

constexpr int model_dimension(Model m) {
  return static_cast<int>(m);
}
template <int K>
requires SimplexDimension<K>
inline constexpr Model model_of = static_cast<Model>(K);

constexpr const char* model_name(Model m) {
  switch (m) {
  case Model::Rod:
    return "rod";
  case Model::Shell:
    return "shell";
  case Model::Solid:
    return "solid";
  }
  return "unknown";
}

/// Name of the K-simplex in messages ("vertex", "edge", "triangle", "tet").
constexpr const char* simplex_name(int K) {
  constexpr const char* names[] = {"vertex", "edge", "triangle", "tet"};
  return (K >= 0 && K <= 3) ? names[K] : "simplex";
}

/// Material of a tagged simplex (thesis Table 4.1: Y, nu; shells: thickness h; rods: cross-section).
struct Material {
  std::string name;
  double young = 1.0e6;                      // Young's modulus Y [Pa]
  double poisson = 0.3;                      // Poisson ratio nu
  double density = 1.0e3;                    // mass density [kg/m^3]
  double thickness = 1.0e-3;                 // shell thickness h [m]
  Eigen::Vector2d rod_radii{1.0e-3, 1.0e-3}; // rod cross-section semi-axes along m1, m2 [m]
  double damping_mass = 0.0;                 // Rayleigh damping: C = alpha M + beta K, alpha
  double damping_stiffness = 0.0;            //                                          beta
  /// Lame parameters (lambda, mu) from (Y, nu).
  [[nodiscard]] double lame_lambda() const { return young * poisson / ((1 + poisson) * (1 - 2 * poisson)); }
  [[nodiscard]] double lame_mu() const { return young / (2 * (1 + poisson)); }
};

namespace detail {

/// Index of the (J, K) pair, 0 <= J < K <= 3, in (0,1),(0,2),(1,2),(0,3),(1,3),(2,3).
constexpr int face_pair_index(int J, int K) {
  return K * (K - 1) / 2 + J;
}
inline constexpr int face_pair_count = 6;
struct FacePair {
  int J, K;
};
constexpr FacePair face_pair(int p) {
  int K = 1;
  while ((K + 1) * K / 2 <= p)
    ++K;
  return {p - K * (K - 1) / 2, K};
}

struct SimplexKeyHash {
  /// Multiply-accumulate of the vertex ids, then one 64-bit finaliser (murmur3 fmix64).
  template <std::size_t N>
  std::size_t operator()(const std::array<int, N>& a) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (int v : a)
      h = (h ^ static_cast<std::uint32_t>(v)) * 0x100000001b3ull + 0x632be59bd9b4e019ull;
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return static_cast<std::size_t>(h);
  }
};

template <std::size_t N>
std::array<int, N> sorted(std::array<int, N> a) {
  std::sort(a.begin(), a.end());
  return a;
}

/// Parity (+1 even, -1 odd) of the permutation taking b to a (same vertex sets).
template <std::size_t N>
int permutation_sign(const std::array<int, N>& a, const std::array<int, N>& b) {
  std::array<int, N> p{};
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j)
      if (a[i] == b[j]) p[i] = static_cast<int>(j);
  int s = 1;
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = i + 1; j < N; ++j)
      if (p[i] > p[j]) s = -s;
  return s;
}

/// Compressed rows: row r holds data[offsets[r] .. offsets[r+1]).
struct Csr {
  std::vector<int> offsets{0};
  std::vector<int> data;
  [[nodiscard]] std::span<const int> row(int r) const {
    return {data.data() + offsets[static_cast<std::size_t>(r)],
            data.data() + offsets[static_cast<std::size_t>(r) + 1]};
  }
};

/// Open-addressing hash index from sorted vertex sets to dense ids (linear probing, load <= 1/2).
template <std::size_t N>
class SimplexIndex {
public:
  /// Id of `key` (sorted), inserting it with id = size() when absent; second = inserted.
  std::pair<int, bool> find_or_insert(const std::array<int, N>& key) {
    if (2 * (keys_.size() + 1) > slots_.size()) grow(std::max<std::size_t>(16, 2 * slots_.size()));
    std::size_t i = SimplexKeyHash{}(key)&mask_;
    while (true) {
      const int id = slots_[i];
      if (id < 0) {
        slots_[i] = static_cast<int>(keys_.size());
        keys_.push_back(key);
        return {slots_[i], true};
      }
      if (keys_[static_cast<std::size_t>(id)] == key) return {id, false};
      i = (i + 1) & mask_;
    }
  }
  [[nodiscard]] int find(const std::array<int, N>& key) const {
    if (slots_.empty()) return -1;
    std::size_t i = SimplexKeyHash{}(key)&mask_;
    while (true) {
      const int id = slots_[i];
      if (id < 0) return -1;
      if (keys_[static_cast<std::size_t>(id)] == key) return id;
      i = (i + 1) & mask_;
    }
  }
  void reserve(std::size_t n) {
    keys_.reserve(n);
    std::size_t cap = 16;
    while (cap < 2 * n)
      cap *= 2;
    if (cap > slots_.size()) grow(cap);
  }
  [[nodiscard]] std::size_t size() const { return keys_.size(); }

private:
  void grow(std::size_t cap) {
    slots_.assign(cap, -1);
    mask_ = cap - 1;
    for (std::size_t id = 0; id < keys_.size(); ++id) {
      std::size_t i = SimplexKeyHash{}(keys_[id]) & mask_;
      while (slots_[i] >= 0)
        i = (i + 1) & mask_;
      slots_[i] = static_cast<int>(id);
    }
  }
  std::vector<std::array<int, N>> keys_; // sorted vertex set of each id
  std::vector<int> slots_;
  std::size_t mask_ = 0;
};

} // namespace detail

/// Local vertex indices of the J-faces of a K-simplex. For J = K-1 >= 1 face i omits local vertex i and
/// is ordered with the boundary-operator orientation (-1)^i (so a positively oriented tet lists its
/// faces with outward normals, a triangle its edges counter-clockwise); for J < K-1 the faces are
/// the lexicographic combinations (edges of a tet: 01 02 03 12 13 23). J = 0: the vertices in order.
template <int K, int J>
requires SimplexDimension<K> &&(J >= 0 && J < K) constexpr auto local_faces() {
  std::array<std::array<int, J + 1>, binomial(K + 1, J + 1)> out{};
  if constexpr (J == K - 1 && J >= 1) {
    for (int i = 0; i <= K; ++i) {
      int n = 0;
      for (int v = 0; v <= K; ++v)
        if (v != i) out[i][n++] = v;
      if (i % 2 == 1) std::swap(out[i][0], out[i][1]);
    }
  } else {
    std::array<int, J + 1> c{};
    for (int i = 0; i <= J; ++i)
      c[i] = i;
    int n = 0;
    while (true) {
      out[n++] = c;
      int i = J;
      while (i >= 0 && c[i] == K - J + i)
        --i;
      if (i < 0) break;
      ++c[i];
      for (int j = i + 1; j <= J; ++j)
        c[j] = c[j - 1] + 1;
    }
  }
  return out;
}

/// Ids of the J-faces of a K-simplex, in local_faces<K, J>() order.
template <int K, int J>
using FaceIds = std::array<int, binomial(K + 1, J + 1)>;

namespace detail {
/// For the J-faces of a K-simplex (local_faces<K, J>), the positions among the K-simplex's I-faces
/// (local_faces<K, I>) of each I-face of the J-face (local_faces<J, I> applied to the J-face's
/// vertices): a freshly created face inherits its own face ids from its parent without lookups.
template <int K, int J, int I>
requires(1 <= I && I < J && J < K) constexpr auto subface_map() {
  constexpr auto fk = local_faces<K, J>();
  constexpr auto fj = local_faces<J, I>();
  constexpr auto fki = local_faces<K, I>();
  std::array<std::array<int, fj.size()>, fk.size()> out{};
  for (std::size_t f = 0; f < fk.size(); ++f)
    for (std::size_t g = 0; g < fj.size(); ++g) {
      std::array<int, I + 1> verts{};
      for (int a = 0; a <= I; ++a)
        verts[a] = fk[f][fj[g][a]];
      for (std::size_t h = 0; h < fki.size(); ++h) {
        bool same = true;
        for (int a = 0; a <= I; ++a) {
          bool found = false;
          for (int b = 0; b <= I; ++b)
            found = found || fki[h][b] == verts[a];
          same = same && found;
        }
        if (same) out[f][g] = static_cast<int>(h);
      }
    }
  return out;
}
} // namespace detail

class SimplicialComplex {
  template <int K>
  struct Store {
    std::vector<Simplex<K>> simplices; // stored orientation
    detail::SimplexIndex<K + 1> index; // sorted key -> id
    std::vector<int> material;         // -1 = untagged
  };
  template <class Seq>
  struct FaceTablesOf;
  template <std::size_t... P>
  struct FaceTablesOf<std::index_sequence<P...>> {
    using type = std::tuple<std::vector<
        FaceIds<detail::face_pair(static_cast<int>(P)).K, detail::face_pair(static_cast<int>(P)).J>>...>;
  };
  using FaceTables = typename FaceTablesOf<std::make_index_sequence<detail::face_pair_count>>::type;

public:
  // ---- vertices -----------------------------------------------------------------------------------
  int add_vertex(const Vec3& x) {
    positions_.push_back(x);
    invalidate();
    return static_cast<int>(positions_.size()) - 1;
  }
  [[nodiscard]] int vertex_count() const { return static_cast<int>(positions_.size()); }
  [[nodiscard]] const Vec3& position(int v) const { return positions_[static_cast<std::size_t>(v)]; }
  [[nodiscard]] const std::vector<Vec3>& positions() const { return positions_; }
  /// Moves a vertex (rest shape edit); connectivity is unchanged.
  void set_position(int v, const Vec3& x) { positions_[static_cast<std::size_t>(v)] = x; }

  // ---- simplices ----------------------------------------------------------------------------------
  /// Number of K-simplices (K = 0: vertices).
  template <int K>
  requires(K >= 0 && K <= 3) [[nodiscard]] int count() const {
    if constexpr (K == 0)
      return vertex_count();
    else
      return static_cast<int>(store<K>().simplices.size());
  }

  /// Adds the K-simplex s and every face of it that is not yet present; returns its id. When s (as a
  /// vertex set) already exists, returns the existing id and keeps the stored orientation.
  /// Throws input_error for an out-of-range or repeated vertex id.
  template <int K>
  requires SimplexDimension<K>
  int add(const Simplex<K>& s) {
    for (int i = 0; i <= K; ++i) {
      if (s[i] < 0 || s[i] >= vertex_count())
        raise<input_error>("SimplicialComplex::add: ", simplex_name(K), " ", format(s), " references vertex ",
                           s[i], " but the complex has ", vertex_count(), " vertices");
      for (int j = 0; j < i; ++j)
        if (s[i] == s[j])
          raise<input_error>("SimplicialComplex::add: ", simplex_name(K), " ", format(s), " repeats vertex ",
                             s[i]);
    }
    return insert<K>(s);
  }

  /// Id of the K-simplex with the vertex set of s (any order), or -1.
  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] int find(const Simplex<K>& s) const { return store<K>().index.find(detail::sorted(s)); }

  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] const Simplex<K>& simplex(int id) const {
    return store<K>().simplices[static_cast<std::size_t>(id)];
  }
  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] const std::vector<Simplex<K>>& simplices() const { return store<K>().simplices; }

  /// Reverses the orientation of K-simplex id (swaps its last two vertices).
  template <int K>
  requires SimplexDimension<K>
  void flip(int id) {
    auto& s = store<K>().simplices[static_cast<std::size_t>(id)];
    std::swap(s[K - 1], s[K]);
    refresh_faces<K, 1>(id); // local face order follows the vertex order
  }

  /// Ids of the J-faces of K-simplex id (J = 0: its vertices), in local_faces<K, J>() order.
  template <int K, int J>
  requires SimplexDimension<K> &&(J >= 0 && J < K) [[nodiscard]] FaceIds<K, J> faces(int id) const {
    if constexpr (J == 0)
      return simplex<K>(id);
    else
      return std::get<detail::face_pair_index(J, K)>(face_tables_)[static_cast<std::size_t>(id)];
  }

  /// Orientation sign the K-simplex id induces on its face faces<K, K-1>(id)[i], relative to the
  /// stored orientation of that face: (-1)^i [v0 .. v^i .. vK] compared with the face (K >= 2);
  /// for K = 1 the boundary operator d[v0 v1] = v1 - v0 itself: -1 on the tail v0, +1 on the head v1.
  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] int induced_sign(int id, int i) const {
    if constexpr (K == 1) {
      (void)id;
      return i == 0 ? -1 : 1;
    } else {
      const auto& s = simplex<K>(id);
      constexpr auto lf = local_faces<K, K - 1>();
      Simplex<K - 1> induced{};
      for (int a = 0; a < K; ++a)
        induced[a] = s[lf[i][a]];
      return detail::permutation_sign(induced, simplex<K - 1>(faces<K, K - 1>(id)[i]));
    }
  }

  // ---- incidence ----------------------------------------------------------------------------------
  /// Sorted ids of the K-simplices that contain J-simplex j (J = 0: vertex j).
  template <int J, int K>
  requires(J >= 0 && J < K && K <= 3) [[nodiscard]] std::span<const int> cofaces(int j) const {
    build_incidence();
    return incidence_[detail::face_pair_index(J, K)].row(j);
  }
  /// Number of K-simplices containing J-simplex j.
  template <int J, int K>
  requires(J >= 0 && J < K && K <= 3) [[nodiscard]] int coface_count(int j) const {
    return static_cast<int>(cofaces<J, K>(j).size());
  }
  /// Builds every coface table now (idempotent; O(number of simplices)).
  void build_incidence() const {
    if (incidence_valid_) return;
    build_pair<0, 1>();
    build_pair<0, 2>();
    build_pair<1, 2>();
    build_pair<0, 3>();
    build_pair<1, 3>();
    build_pair<2, 3>();
    incidence_valid_ = true;
  }

  // ---- materials and tags -------------------------------------------------------------------------
  int add_material(Material m) {
    materials_.push_back(std::move(m));
    return static_cast<int>(materials_.size()) - 1;
  }
  [[nodiscard]] const std::vector<Material>& material_table() const { return materials_; }
  [[nodiscard]] const Material& material_at(int m) const {
    if (m < 0 || m >= static_cast<int>(materials_.size()))
      raise<input_error>("material id ", m, " is not in the material table (", materials_.size(),
                         " entries)");
    return materials_[static_cast<std::size_t>(m)];
  }
  [[nodiscard]] int material_count() const { return static_cast<int>(materials_.size()); }

  /// Tags K-simplex id as an element of model_of<K> with material m (m = -1 removes the tag).
  template <int K>
  requires SimplexDimension<K>
  void tag(int id, int m) {
    if (id < 0 || id >= count<K>())
      raise<input_error>("tag: ", simplex_name(K), " id ", id, " does not exist (", count<K>(), " ",
                         simplex_name(K), "s)");
    store<K>().material[static_cast<std::size_t>(id)] = m;
  }
  /// Tags the existing K-simplex with the vertex set of s; throws missing_simplex_error if absent.
  template <int K>
  requires SimplexDimension<K>
  void tag(const Simplex<K>& s, int m);

  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] int material(int id) const { return store<K>().material[static_cast<std::size_t>(id)]; }
  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] bool is_tagged(int id) const { return material<K>(id) >= 0; }
  /// Ids of the tagged K-simplices (the elements of model_of<K>), ascending.
  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] std::vector<int> tagged() const {
    std::vector<int> out;
    const auto& m = store<K>().material;
    for (std::size_t i = 0; i < m.size(); ++i)
      if (m[i] >= 0) out.push_back(static_cast<int>(i));
    return out;
  }
  /// Tags every K-simplex with material m.
  template <int K>
  requires SimplexDimension<K>
  void tag_all(int m) { std::fill(store<K>().material.begin(), store<K>().material.end(), m); }

  // ---- rest geometry ------------------------------------------------------------------------------
  /// Rest edge matrix [x1 - x0, ..., xK - x0] (3 x K) in the stored vertex order.
  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] Eigen::Matrix<double, 3, K> rest_edges(int id) const {
    const auto& s = simplex<K>(id);
    Eigen::Matrix<double, 3, K> E;
    for (int a = 0; a < K; ++a)
      E.col(a) = position(s[a + 1]) - position(s[0]);
    return E;
  }
  /// Unsigned rest measure: length, area or volume, sqrt(det(E^T E)) / K!.
  template <int K>
  requires SimplexDimension<K>
  [[nodiscard]] double rest_measure(int id) const {
    const auto E = rest_edges<K>(id);
    const Eigen::Matrix<double, K, K> g = E.transpose() * E;
    return std::sqrt(std::max(0.0, g.determinant())) / factorial(K);
  }

  // ---- messages -----------------------------------------------------------------------------------
  template <std::size_t N>
  static std::string format(const std::array<int, N>& s) {
    std::string out = "(";
    for (std::size_t i = 0; i < N; ++i)
      out += (i ? " " : "") + std::to_string(s[i]);
    return out + ")";
  }
  /// "tet 12 (vertices 3 4 7 9)".
  template <int K>
  requires(K >= 0 && K <= 3) [[nodiscard]] std::string describe(int id) const {
    if constexpr (K == 0)
      return "vertex " + std::to_string(id);
    else {
      const auto& s = simplex<K>(id);
      std::string out = std::string(simplex_name(K)) + " " + std::to_string(id) + " (vertices";
      for (int v : s)
        out += " " + std::to_string(v);
      return out + ")";
    }
  }

  /// Reserves storage (simplices, hash index, face tables) for about n K-simplices.
  template <int K>
  requires SimplexDimension<K>
  void reserve(std::size_t n) {
    store<K>().simplices.reserve(n);
    store<K>().material.reserve(n);
    store<K>().index.reserve(n);
    reserve_face_tables<K, 1>(n);
  }

private:
  template <int K>
  Store<K>& store() {
    return std::get<K - 1>(stores_);
  }
  template <int K>
  const Store<K>& store() const {
    return std::get<K - 1>(stores_);
  }

  void invalidate() { incidence_valid_ = false; }

  template <int K, int J>
  void reserve_face_tables(std::size_t n) {
    if constexpr (J < K) {
      face_table<K, J>().reserve(n);
      reserve_face_tables<K, J + 1>(n);
    }
  }
  template <int K, int J>
  auto& face_table() {
    return std::get<detail::face_pair_index(J, K)>(face_tables_);
  }
  template <int K, int J>
  const auto& face_table() const {
    return std::get<detail::face_pair_index(J, K)>(face_tables_);
  }

  /// Finds or creates s; its faces of every dimension 1 <= J < K are found or created with the
  /// orientation given by local_faces<K, J>(). A face created here takes its own faces from s's
  /// (subface_map), so a tet costs 10 hash lookups: 6 edges and 4 triangles.
  template <int K>
  int insert(const Simplex<K>& s) {
    auto& st = store<K>();
    const auto [id, fresh] = st.index.find_or_insert(detail::sorted(s));
    if (!fresh) return id;
    st.simplices.push_back(s);
    st.material.push_back(-1);
    invalidate();
    add_faces<K, 1>(s, id);
    return id;
  }
  template <int K, int J>
  void add_faces(const Simplex<K>& s, int id) {
    if constexpr (J < K) {
      constexpr auto lf = local_faces<K, J>();
      auto& table = face_table<K, J>();
      if (table.size() <= static_cast<std::size_t>(id)) table.resize(static_cast<std::size_t>(id) + 1);
      auto& fst = store<J>();
      for (std::size_t f = 0; f < lf.size(); ++f) {
        Simplex<J> face{};
        for (int a = 0; a <= J; ++a)
          face[a] = s[lf[f][a]];
        const auto [fid, fresh] = fst.index.find_or_insert(detail::sorted(face));
        if (fresh) {
          fst.simplices.push_back(face);
          fst.material.push_back(-1);
          inherit_faces<K, J, 1>(id, static_cast<int>(f), fid);
        }
        table[static_cast<std::size_t>(id)][f] = fid;
      }
      add_faces<K, J + 1>(s, id);
    }
  }
  /// Face ids of the new J-face fid (face f of K-simplex parent) from the parent's I-faces, I < J.
  template <int K, int J, int I>
  void inherit_faces(int parent, int f, int fid) {
    if constexpr (I < J) {
      constexpr auto map = detail::subface_map<K, J, I>();
      auto& ft = face_table<J, I>();
      if (ft.size() <= static_cast<std::size_t>(fid)) ft.resize(static_cast<std::size_t>(fid) + 1);
      const auto& pt = face_table<K, I>()[static_cast<std::size_t>(parent)];
      for (std::size_t g = 0; g < map[0].size(); ++g)
        ft[static_cast<std::size_t>(fid)][g] =
            pt[static_cast<std::size_t>(map[static_cast<std::size_t>(f)][g])];
      inherit_faces<K, J, I + 1>(parent, f, fid);
    }
  }
  template <int K, int J>
  void refresh_faces(int id) {
    if constexpr (J < K) {
      constexpr auto lf = local_faces<K, J>();
      const auto& s = simplex<K>(id);
      auto& ids = std::get<detail::face_pair_index(J, K)>(face_tables_)[static_cast<std::size_t>(id)];
      for (std::size_t f = 0; f < lf.size(); ++f) {
        Simplex<J> face{};
        for (int a = 0; a <= J; ++a)
          face[a] = s[lf[f][a]];
        ids[f] = find<J>(face);
      }
      refresh_faces<K, J + 1>(id);
    }
  }

  template <int J, int K>
  void build_pair() const {
    auto& csr = incidence_[detail::face_pair_index(J, K)];
    const int nj = count<J>(), nk = count<K>();
    csr.offsets.assign(static_cast<std::size_t>(nj) + 1, 0);
    for (int k = 0; k < nk; ++k)
      for (int f : faces<K, J>(k))
        ++csr.offsets[static_cast<std::size_t>(f) + 1];
    for (int j = 0; j < nj; ++j)
      csr.offsets[static_cast<std::size_t>(j) + 1] += csr.offsets[static_cast<std::size_t>(j)];
    csr.data.resize(static_cast<std::size_t>(csr.offsets.back()));
    std::vector<int> fill(csr.offsets.begin(), csr.offsets.end() - 1);
    for (int k = 0; k < nk; ++k) // ascending k: each row comes out sorted
      for (int f : faces<K, J>(k))
        csr.data[static_cast<std::size_t>(fill[static_cast<std::size_t>(f)]++)] = k;
  }

  std::vector<Vec3> positions_;
  std::tuple<Store<1>, Store<2>, Store<3>> stores_;
  FaceTables face_tables_;
  std::vector<Material> materials_;
  mutable std::array<detail::Csr, detail::face_pair_count> incidence_;
  mutable bool incidence_valid_ = false;
};

// ---- typed mesh errors ------------------------------------------------------------------------------

/// What is wrong with a mesh (validate.hpp raises mesh_defect<D> for the first problem found).
enum class MeshDefect {
  non_finite_coordinate,
  duplicate_vertex,
  unreferenced_vertex,
  degenerate_simplex,
  inverted_simplex,
  nonconforming,
  missing_simplex,
  missing_material,
};

constexpr const char* defect_name(MeshDefect d) {
  switch (d) {
  case MeshDefect::non_finite_coordinate:
    return "non-finite coordinate";
  case MeshDefect::duplicate_vertex:
    return "duplicate vertex";
  case MeshDefect::unreferenced_vertex:
    return "unreferenced vertex";
  case MeshDefect::degenerate_simplex:
    return "degenerate simplex";
  case MeshDefect::inverted_simplex:
    return "inverted simplex";
  case MeshDefect::nonconforming:
    return "non-conforming mesh";
  case MeshDefect::missing_simplex:
    return "missing simplex";
  case MeshDefect::missing_material:
    return "missing material";
  }
  return "mesh defect";
}

/// Where a defect is: simplex dimension (0 = vertex) and id; quality where it applies.
struct MeshLocation {
  int dimension = 0;
  int id = -1;
  double quality = 0.0;
  int other = -1; // the second element involved (duplicate vertex, the vertex inside a simplex), or -1
};

/// Base of every mesh defect error (an input_error): what() says what and where.
class mesh_error : public input_error {
public:
  mesh_error(MeshDefect d, MeshLocation where, const std::string& what)
      : input_error(what), defect_(d), where_(where) {}
  [[nodiscard]] MeshDefect defect() const { return defect_; }
  [[nodiscard]] const MeshLocation& where() const { return where_; }

private:
  MeshDefect defect_;
  MeshLocation where_;
};

/// One exception type per defect, so callers (and tests) can catch exactly one kind.
template <MeshDefect D>
class mesh_defect : public mesh_error {
public:
  mesh_defect(MeshLocation where, const std::string& what) : mesh_error(D, where, what) {}
};

using non_finite_coordinate_error = mesh_defect<MeshDefect::non_finite_coordinate>;
using duplicate_vertex_error = mesh_defect<MeshDefect::duplicate_vertex>;
using unreferenced_vertex_error = mesh_defect<MeshDefect::unreferenced_vertex>;
using degenerate_simplex_error = mesh_defect<MeshDefect::degenerate_simplex>;
using inverted_simplex_error = mesh_defect<MeshDefect::inverted_simplex>;
using nonconforming_mesh_error = mesh_defect<MeshDefect::nonconforming>;
using missing_simplex_error = mesh_defect<MeshDefect::missing_simplex>;
using missing_material_error = mesh_defect<MeshDefect::missing_material>;

/// Throws the typed error for defect D with the concatenated message.
template <MeshDefect D, class... A>
[[noreturn]] void raise_defect(MeshLocation where, A&&... a) {
  throw mesh_defect<D>(where, detail::concat(defect_name(D), ": ", std::forward<A>(a)...));
}

template <int K>
requires SimplexDimension<K>
void SimplicialComplex::tag(const Simplex<K>& s, int m) {
  const int id = find<K>(s);
  if (id < 0)
    raise_defect<MeshDefect::missing_simplex>({K, -1, 0.0, -1}, "cannot tag ", simplex_name(K), " ",
                                              format(s), " with material ", m, ": no such ", simplex_name(K),
                                              " in the complex");
  tag<K>(id, m);
}

} // namespace anydim
