#pragma once
// Procedural meshes for the scenes of thesis ch. 6: rods (polyline, helix, circle), shells (rectangle,
// disk, polygon, cylinder, sphere) and solids (box tet grid). Each returns a SimplicialComplex whose top
// simplices are tagged with material 0 = the given Material (pass tag = false for an untagged mesh).
// Combine them with merge.hpp (conforming unions) and tag lower-dimensional faces afterwards
// (rods along shell edges, shells on tet faces) to build non-manifold scenes.
//
// Orientation: shells are consistently oriented with normals along +z (rectangle, disk, polygon), outward
// (cylinder, sphere); tets are positively oriented (det[x1-x0, x2-x0, x3-x0] > 0).
#include <anydim/mesh/simplicial_complex.hpp>

#include <cmath>
#include <numbers>
#include <vector>

namespace anydim {

struct GenerateOptions {
  Material material{};
  bool tag = true;
};

namespace detail {
inline SimplicialComplex start_mesh(const GenerateOptions& o) {
  SimplicialComplex c;
  if (o.tag) c.add_material(o.material);
  return c;
}
template <int K>
void add_tagged(SimplicialComplex& c, const Simplex<K>& s, const GenerateOptions& o) {
  const int id = c.add<K>(s);
  if (o.tag) c.tag<K>(id, 0);
}
inline void require_count(int n, int min, const char* what, const char* fn) {
  if (n < min) raise<input_error>(fn, ": ", what, " must be at least ", min, " (got ", n, ")");
}
} // namespace detail

// ---- rods (K = 1) ---------------------------------------------------------------------------------

/// Rod through the given points; closed = true adds the edge back to the first point (a ring).
inline SimplicialComplex make_polyline_rod(const std::vector<Vec3>& points, bool closed = false,
                                           const GenerateOptions& o = {}) {
  detail::require_count(static_cast<int>(points.size()), closed ? 3 : 2, "number of points",
                        "make_polyline_rod");
  auto c = detail::start_mesh(o);
  for (const auto& p : points)
    c.add_vertex(p);
  const int n = static_cast<int>(points.size());
  for (int i = 0; i + 1 < n; ++i)
    detail::add_tagged<1>(c, {i, i + 1}, o);
  if (closed) detail::add_tagged<1>(c, {n - 1, 0}, o);
  return c;
}

/// Helix about the z axis from the origin plane: x = (r cos t, r sin t, pitch t / 2 pi), t in
/// [0, 2 pi turns], `segments` edges in total.
inline SimplicialComplex make_helix_rod(double radius, double pitch, double turns, int segments,
                                        const GenerateOptions& o = {}) {
  detail::require_count(segments, 1, "segments", "make_helix_rod");
  std::vector<Vec3> p;
  for (int i = 0; i <= segments; ++i) {
    const double t = 2 * std::numbers::pi * turns * i / segments;
    p.emplace_back(radius * std::cos(t), radius * std::sin(t), pitch * t / (2 * std::numbers::pi));
  }
  return make_polyline_rod(p, false, o);
}

/// Closed circular rod of `segments` edges in the z = 0 plane, centred at the origin.
inline SimplicialComplex make_circle_rod(double radius, int segments, const GenerateOptions& o = {}) {
  detail::require_count(segments, 3, "segments", "make_circle_rod");
  std::vector<Vec3> p;
  for (int i = 0; i < segments; ++i) {
    const double t = 2 * std::numbers::pi * i / segments;
    p.emplace_back(radius * std::cos(t), radius * std::sin(t), 0.0);
  }
  return make_polyline_rod(p, true, o);
}

// ---- shells (K = 2) -------------------------------------------------------------------------------

namespace detail {
/// (nx+1) x (ny+1) vertex grid mapped through f(u, v), u, v in [0, 1]; each cell split into two
/// triangles along the diagonal chosen by diag(i, j) (true: (i,j)-(i+1,j+1)); counter-clockwise in (u,v).
/// wrap_u identifies column nx with column 0 (a cylinder).
template <class Map, class Diag>
SimplicialComplex grid_shell(int nx, int ny, bool wrap_u, Map&& f, Diag&& diag, const GenerateOptions& o) {
  auto c = start_mesh(o);
  const int cols = wrap_u ? nx : nx + 1;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < cols; ++i)
      c.add_vertex(f(static_cast<double>(i) / nx, static_cast<double>(j) / ny));
  auto id = [&](int i, int j) { return j * cols + (wrap_u ? i % nx : i); };
  c.reserve<2>(static_cast<std::size_t>(2 * nx * ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = id(i, j), b = id(i + 1, j), d = id(i, j + 1), e = id(i + 1, j + 1);
      if (diag(i, j)) {
        add_tagged<2>(c, {a, b, e}, o);
        add_tagged<2>(c, {a, e, d}, o);
      } else {
        add_tagged<2>(c, {a, b, d}, o);
        add_tagged<2>(c, {b, e, d}, o);
      }
    }
  return c;
}
} // namespace detail

/// Rectangle [0, lx] x [0, ly] in the z = 0 plane, nx x ny cells of two triangles (2 nx ny triangles,
/// (nx+1)(ny+1) vertices), normals +z.
inline SimplicialComplex make_rectangle_shell(double lx, double ly, int nx, int ny,
                                              const GenerateOptions& o = {}) {
  detail::require_count(nx, 1, "nx", "make_rectangle_shell");
  detail::require_count(ny, 1, "ny", "make_rectangle_shell");
  return detail::grid_shell(
      nx, ny, false, [&](double u, double v) { return Vec3(lx * u, ly * v, 0.0); },
      [](int, int) { return true; }, o);
}

/// Disk of the given radius in the z = 0 plane (normals +z): an n x n square grid mapped onto the disk
/// by the elliptical grid mapping (x sqrt(1 - y^2/2), y sqrt(1 - x^2/2)), diagonals pointing away from
/// the centre so that the corner cells stay well shaped. (n+1)^2 vertices, 2 n^2 triangles, 4n
/// boundary edges: n = 16 is the thesis's frisbee (289 vertices, 512 triangles, 64 rim edges).
inline SimplicialComplex make_disk_shell(double radius, int n, const GenerateOptions& o = {}) {
  detail::require_count(n, 1, "n", "make_disk_shell");
  auto map = [&](double u, double v) {
    const double x = 2 * u - 1, y = 2 * v - 1;
    return Vec3(radius * x * std::sqrt(1 - y * y / 2), radius * y * std::sqrt(1 - x * x / 2), 0.0);
  };
  auto diag = [&](int i, int j) { return (2 * i + 1 - n) * (2 * j + 1 - n) > 0; }; // quadrants I, III
  return detail::grid_shell(n, n, false, map, diag, o);
}

/// Regular polygon with `sides` corners at the given radius in the z = 0 plane (normals +z), the
/// corners at angles 2 pi s / sides: a fan of `sides` triangles (centre, corner s, corner s + 1), each
/// split into n^2 triangles by n rows parallel to its rim, so that the centre-to-corner lines are edge
/// lines (an umbrella canopy's rib lines). 1 + sides n (n + 1) / 2 vertices, sides n^2 triangles,
/// sides n rim edges: sides = 6, n = 32 is the thesis's umbrella (3169 vertices, 6144 triangles).
inline SimplicialComplex make_polygon_shell(double radius, int sides, int n, const GenerateOptions& o = {}) {
  detail::require_count(sides, 3, "sides", "make_polygon_shell");
  detail::require_count(n, 1, "n", "make_polygon_shell");
  auto c = detail::start_mesh(o);
  auto corner = [&](int s) {
    const double t = 2 * std::numbers::pi * (s % sides) / sides;
    return Vec3(radius * std::cos(t), radius * std::sin(t), 0.0);
  };
  // vertex (s, i, j), 0 <= j <= i <= n: row i of sector s, j steps from corner s towards corner s + 1;
  // j = i is vertex (s + 1, i, 0), i = 0 the centre
  const int per_sector = n * (n + 1) / 2;
  auto id = [&](int s, int i, int j) {
    if (i == 0) return 0;
    if (j == i) {
      s = (s + 1) % sides;
      j = 0;
    }
    return 1 + s * per_sector + i * (i - 1) / 2 + j;
  };
  c.add_vertex(Vec3::Zero());
  for (int s = 0; s < sides; ++s)
    for (int i = 1; i <= n; ++i)
      for (int j = 0; j < i; ++j)
        c.add_vertex((static_cast<double>(i - j) * corner(s) + static_cast<double>(j) * corner(s + 1)) / n);
  for (int s = 0; s < sides; ++s)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        detail::add_tagged<2>(c, {id(s, i, j), id(s, i + 1, j), id(s, i + 1, j + 1)}, o);
        if (j < i) detail::add_tagged<2>(c, {id(s, i, j), id(s, i + 1, j + 1), id(s, i, j + 1)}, o);
      }
  return c;
}

/// Open cylinder of the given radius about the z axis, z in [0, height], n_around x n_along cells;
/// all diagonals go the same way, so they form helical edge lines (the toy tunnel's rods). Normals out.
inline SimplicialComplex make_cylinder_shell(double radius, double height, int n_around, int n_along,
                                             const GenerateOptions& o = {}) {
  detail::require_count(n_around, 3, "n_around", "make_cylinder_shell");
  detail::require_count(n_along, 1, "n_along", "make_cylinder_shell");
  auto map = [&](double u, double v) {
    const double t = 2 * std::numbers::pi * u;
    return Vec3(radius * std::cos(t), radius * std::sin(t), height * v);
  };
  return detail::grid_shell(
      n_around, n_along, true, map, [](int, int) { return true; }, o);
}

/// Icosphere of the given radius centred at the origin: an icosahedron with each triangle split into
/// 4^subdivisions, vertices projected to the sphere. 10 * 4^s + 2 vertices, 20 * 4^s triangles,
/// outward normals.
inline SimplicialComplex make_sphere_shell(double radius, int subdivisions, const GenerateOptions& o = {}) {
  detail::require_count(subdivisions, 0, "subdivisions", "make_sphere_shell");
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> x = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  std::vector<Triangle> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                             {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                             {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                             {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<Edge, int, detail::SimplexKeyHash> mid;
    auto midpoint = [&](int a, int b) {
      auto [it, fresh] = mid.try_emplace(detail::sorted(Edge{a, b}), static_cast<int>(x.size()));
      if (fresh) x.push_back((x[static_cast<std::size_t>(a)] + x[static_cast<std::size_t>(b)]) / 2);
      return it->second;
    };
    std::vector<Triangle> next;
    for (const auto& t : f) {
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.insert(next.end(), {Triangle{t[0], ab, ca}, Triangle{t[1], bc, ab}, Triangle{t[2], ca, bc},
                               Triangle{ab, bc, ca}});
    }
    f = std::move(next);
  }
  auto c = detail::start_mesh(o);
  for (const auto& p : x)
    c.add_vertex(radius * p.normalized());
  for (const auto& t : f)
    detail::add_tagged<2>(c, t, o);
  return c;
}

// ---- solids (K = 3) -------------------------------------------------------------------------------

/// How a box cell is split into tets.
enum class BoxSplit {
  five, // 5 tets per cube (a central tet and 4 corners), mirrored on alternate cubes to conform
  six,  // 6 tets per cube around the main diagonal (Kuhn / Freudenthal), the same in every cube
};

/// Box [lo, hi] with n[0] x n[1] x n[2] cubes split into positively oriented tets.
/// (n0+1)(n1+1)(n2+1) vertices; 5 or 6 tets per cube; 2 boundary triangles per boundary cube face.
inline SimplicialComplex make_box_solid(const Vec3& lo, const Vec3& hi, std::array<int, 3> n,
                                        BoxSplit split = BoxSplit::six, const GenerateOptions& o = {}) {
  for (int a = 0; a < 3; ++a)
    detail::require_count(n[static_cast<std::size_t>(a)], 1, "cells per axis", "make_box_solid");
  if (!((hi - lo).array() > 0).all())
    raise<input_error>("make_box_solid: empty box [", lo.transpose(), "] - [", hi.transpose(), "]");
  auto c = detail::start_mesh(o);
  const int nx = n[0], ny = n[1], nz = n[2];
  auto vid = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        c.add_vertex(
            lo + Vec3(static_cast<double>(i) / nx, static_cast<double>(j) / ny, static_cast<double>(k) / nz)
                     .cwiseProduct(hi - lo));
  const std::size_t cubes = static_cast<std::size_t>(nx) * ny * nz;
  c.reserve<3>(cubes * (split == BoxSplit::six ? 6 : 5));
  c.reserve<2>(cubes * 12);
  c.reserve<1>(cubes * 7);
  // corner b of a cube: bit 0 = +x, bit 1 = +y, bit 2 = +z
  static constexpr std::array<std::array<int, 4>, 5> five_even = {
      {{0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}}};
  static constexpr std::array<std::array<int, 4>, 5> five_odd = {
      {{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}}};
  static constexpr std::array<std::array<int, 3>, 6> perms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        auto corner = [&](int b) { return vid(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1)); };
        auto add_positive = [&](std::array<int, 4> local) {
          Tet t{corner(local[0]), corner(local[1]), corner(local[2]), corner(local[3])};
          Eigen::Matrix3d E;
          for (int a = 0; a < 3; ++a)
            E.col(a) = c.position(t[static_cast<std::size_t>(a) + 1]) - c.position(t[0]);
          if (E.determinant() < 0) std::swap(t[2], t[3]);
          detail::add_tagged<3>(c, t, o);
        };
        if (split == BoxSplit::six) {
          for (const auto& p : perms) {
            const int b1 = 1 << p[0], b2 = b1 | (1 << p[1]);
            add_positive({0, b1, b2, 7});
          }
        } else {
          const auto& pattern = ((i + j + k) % 2 == 0) ? five_even : five_odd;
          for (const auto& t : pattern)
            add_positive(t);
        }
      }
  return c;
}

/// Applies x -> f(x) to every vertex (a rigid motion or any map; a reflection inverts every tet).
template <class F>
void transform_vertices(SimplicialComplex& c, F&& f) {
  for (int v = 0; v < c.vertex_count(); ++v)
    c.set_position(v, f(c.position(v)));
}

} // namespace anydim
