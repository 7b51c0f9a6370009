#pragma once
// Exterior boundary description of a box domain for Curl-Flow (thesis §11.1.1, §12.1, §12.3.1) and
// the input checks every potential reconstruction shares.
//
// Each of the 2D box walls (axis a, side 0 = low / 1 = high) is
//  * closed  -- zero normal flux (a static wall). Its tangential potential is constant (2D) or
//               gauge-fixed to zero (3D, eq. 12.6) and Curl-Flow ramps it exactly (eq. 11.8, 12.12);
//  * inflow  -- prescribed normal flux (inflow or outflow): the face data on the wall is kept as is;
//  * open    -- the normal flux comes out of the pressure projection (Dirichlet pressure beyond the
//               wall); for sweeping it is just data, like inflow.
// Sweeping (§11.1.1: "compatible with any standard exterior domain boundary conditions") only needs
// the face data; the wall types decide what is checked, what the projection keeps fixed and which
// walls are ramped.
#include <anydim/core/errors.hpp>
#include <anydim/grid/mac.hpp>

#include <anydim/core/parallel.hpp>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace anydim {

enum class WallType { closed, inflow, open };

inline const char* to_string(WallType w) {
  switch (w) {
  case WallType::closed:
    return "closed";
  case WallType::inflow:
    return "inflow";
  case WallType::open:
    return "open";
  }
  return "?";
}

template <int D>
requires GridDimension<D>
struct ExteriorBoundary {
  /// wall[a][side]: type of the wall normal to axis a on the low (0) / high (1) side.
  std::array<std::array<WallType, 2>, D> wall{};

  /// Every wall closed (the default, the thesis's box of §12.1).
  static ExteriorBoundary closed_box() { return ExteriorBoundary{}; }
  /// Flow along `axis`: inflow on the low wall, `outlet` (inflow = prescribed outflow, or open) on
  /// the high wall, every other wall closed (a wind tunnel, §13.2).
  static ExteriorBoundary channel(int axis, WallType outlet = WallType::inflow) {
    if (axis < 0 || axis >= D)
      raise<input_error>("ExteriorBoundary::channel: axis ", axis, " not in [0, ", D, ")");
    ExteriorBoundary b;
    b.wall[axis][0] = WallType::inflow;
    b.wall[axis][1] = outlet;
    return b;
  }
  ExteriorBoundary& set(int axis, int side, WallType t) {
    if (axis < 0 || axis >= D || side < 0 || side > 1)
      raise<input_error>("ExteriorBoundary::set: wall (axis ", axis, ", side ", side, ") does not exist");
    wall[axis][side] = t;
    return *this;
  }
  [[nodiscard]] WallType type(int axis, int side) const { return wall[axis][side]; }
  [[nodiscard]] bool closed(int axis, int side) const { return wall[axis][side] == WallType::closed; }
  [[nodiscard]] bool all_closed() const {
    for (int a = 0; a < D; ++a)
      if (!closed(a, 0) || !closed(a, 1)) return false;
    return true;
  }
  [[nodiscard]] bool any_open() const {
    for (int a = 0; a < D; ++a)
      if (wall[a][0] == WallType::open || wall[a][1] == WallType::open) return true;
    return false;
  }
  bool operator==(const ExteriorBoundary&) const = default;
};

namespace detail::cf {
template <int D>
std::string index_string(const IVec<D>& i) {
  std::string s = "(";
  for (int a = 0; a < D; ++a)
    s += std::to_string(i[a]) + (a + 1 < D ? ", " : ")");
  return s;
}
inline const char* axis_name(int a) {
  static const char* n[] = {"x", "y", "z"};
  return a >= 0 && a < 3 ? n[a] : "?";
}
} // namespace detail::cf

/// What validate_face_velocity() found: the flux scale and the worst discrete divergence.
template <int D>
struct FaceVelocityCheck {
  double max_speed = 0.0;             ///< max |u_a| over all faces
  double max_divergence = 0.0;        ///< max |div u| over all cells (eq. 10.1, per unit volume)
  IVec<D> worst_cell{};               ///< where max_divergence is attained
  double net_flux = 0.0;              ///< sum of outward normal flux through the box walls (area-weighted)
  double max_closed_wall_speed = 0.0; ///< max |u_n| on closed walls
};

/// Checks MAC face velocities before a potential reconstruction:
///  * every value finite, else input_error naming the face (component and index);
///  * |u_n| <= wall_tolerance * max|u| on closed walls, else input_error naming the wall face;
///  * if divergence_tolerance >= 0: max |div u| <= divergence_tolerance * max|u| / h, else
///    input_error naming the worst cell, its divergence and the threshold (and the net flux through
///    the box when that is what makes the field divergent: a divergence-free field has zero net flux).
namespace detail::cf {
/// Per-slab partial results of the parallel input scan.
template <int D>
struct SlabScan {
  double max_speed = 0, max_div = 0;
  IVec<D> worst{};
  bool bad = false;
  int bad_comp = 0;
  IVec<D> bad_face{};
  double bad_value = 0;
};

/// One parallel pass over the face data: max |u|, the first non-finite face, and (if wanted) the
/// largest cell divergence, parallel over slabs of the last axis.
template <int D, class T>
SlabScan<D> scan_faces(const FaceField<D, T>& u, bool divergence) {
  const Lattice<D>& lat = u.lattice();
  const int nk = lat.cells(D - 1) + 1;
  std::vector<SlabScan<D>> part(static_cast<std::size_t>(nk));
  const double ih = 1.0 / lat.h();
  parallel_for(
      0, nk,
      [&](std::int64_t kk) {
        const int k = static_cast<int>(kk);
        SlabScan<D>& r = part[static_cast<std::size_t>(k)];
        for (int a = 0; a < D; ++a) {
          const auto& ua = normal_component(u, a);
          if (k >= ua.extent(D - 1)) continue;
          IVec<D> lo{}, hi = ua.extents();
          lo[D - 1] = k;
          hi[D - 1] = k + 1;
          hi[0] = 1;
          for_each_index<D>(lo, hi, [&](const IVec<D>& row) {
            const T* p = &ua(row);
            for (int i = 0; i < ua.extent(0); ++i) {
              const double v = static_cast<double>(p[i]);
              if (!std::isfinite(v) && !r.bad) {
                r.bad = true;
                r.bad_comp = a;
                r.bad_face = row;
                r.bad_face[0] = i;
                r.bad_value = v;
              }
              r.max_speed = std::max(r.max_speed, std::abs(v));
            }
          });
        }
        if (!divergence || k >= lat.cells(D - 1)) return;
        IVec<D> lo{}, hi = lat.cells();
        lo[D - 1] = k;
        hi[D - 1] = k + 1;
        hi[0] = 1;
        std::array<const T*, D> p0{}, p1{};
        for_each_index<D>(lo, hi, [&](const IVec<D>& row) {
          for (int a = 0; a < D; ++a) {
            const auto& ua = normal_component(u, a);
            IVec<D> up = row;
            up[a] += 1;
            p0[a] = &ua(row);
            p1[a] = a == 0 ? p0[a] + 1 : &ua(up);
          }
          for (int i = 0; i < lat.cells(0); ++i) {
            double d = 0;
            for (int a = 0; a < D; ++a)
              d += static_cast<double>(p1[a][i]) - static_cast<double>(p0[a][i]);
            d = std::abs(d) * ih;
            if (d > r.max_div) {
              r.max_div = d;
              r.worst = row;
              r.worst[0] = i;
            }
          }
        });
      },
      1);
  SlabScan<D> out;
  for (const auto& r : part) {
    if (r.bad && !out.bad) {
      out.bad = true;
      out.bad_comp = r.bad_comp;
      out.bad_face = r.bad_face;
      out.bad_value = r.bad_value;
    }
    out.max_speed = std::max(out.max_speed, r.max_speed);
    if (r.max_div > out.max_div) {
      out.max_div = r.max_div;
      out.worst = r.worst;
    }
  }
  return out;
}
} // namespace detail::cf

template <int D, class T>
FaceVelocityCheck<D> validate_face_velocity(const FaceField<D, T>& u, const ExteriorBoundary<D>& bc,
                                            double divergence_tolerance, double wall_tolerance = 1e-12) {
  const Lattice<D>& lat = u.lattice();
  const double h = lat.h();
  FaceVelocityCheck<D> r;
  const auto scan = detail::cf::scan_faces(u, divergence_tolerance >= 0);
  if (scan.bad)
    raise<input_error>("face velocity u_", detail::cf::axis_name(scan.bad_comp), " at face ",
                       detail::cf::index_string<D>(scan.bad_face), " is not finite (", scan.bad_value, ")");
  r.max_speed = scan.max_speed;
  r.max_divergence = scan.max_div;
  r.worst_cell = scan.worst;
  const double area = std::pow(h, D - 1);
  for (int a = 0; a < D; ++a) {
    const auto& ua = normal_component(u, a);
    for (int side = 0; side < 2; ++side) {
      IVec<D> lo{}, hi = ua.extents();
      lo[a] = side == 0 ? 0 : lat.cells(a);
      hi[a] = lo[a] + 1;
      const double outward = side == 0 ? -1.0 : 1.0;
      for_each_index<D>(lo, hi, [&](const IVec<D>& i) {
        const double v = static_cast<double>(ua(i));
        r.net_flux += outward * v * area;
        if (bc.closed(a, side)) {
          r.max_closed_wall_speed = std::max(r.max_closed_wall_speed, std::abs(v));
          if (std::abs(v) > wall_tolerance * r.max_speed)
            raise<input_error>("closed wall ", side == 0 ? "low " : "high ", detail::cf::axis_name(a),
                               " has normal velocity ", v, " at face ", detail::cf::index_string<D>(i),
                               " (tolerance ", wall_tolerance * r.max_speed,
                               "); declare the wall inflow/open or zero the flux");
        }
      });
    }
  }
  if (divergence_tolerance < 0) return r;
  const double threshold = divergence_tolerance * r.max_speed / h;
  if (r.max_divergence > threshold) {
    const double total = std::pow(h, D) * static_cast<double>(lat.count(all_axes<D>));
    const double mean_div = r.net_flux / total;
    std::string why;
    if (std::abs(mean_div) > threshold)
      why = detail::concat("; the net flux through the box walls is ", r.net_flux,
                           " (a divergence-free field needs zero net flux: balance inflow and outflow)");
    raise<input_error>("face velocity is not discretely divergence free: |div u| = ", r.max_divergence,
                       " at cell ", detail::cf::index_string<D>(r.worst_cell), " exceeds ", threshold,
                       " (tolerance ", divergence_tolerance, " x max|u|/h)", why,
                       "; project it first (project_first)");
  }
  return r;
}

} // namespace anydim
