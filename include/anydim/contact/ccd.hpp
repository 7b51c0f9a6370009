#pragma once
// Conservative continuous collision detection (CCD) for point-triangle and edge-edge pairs moving on
// the linear trajectories of one step, x_i(t) = x_i^0 + t (x_i^1 - x_i^0), t in [0, 1]: the narrow
// phase under the CCD impulses and rigid impact zones of Bridson, Fedkiw and Anderson 2002, "Robust
// treatment of collisions, contact and friction for cloth animation".
//
// Method: the inclusion-based root finder of Wang, Ferguson, Schneider, Jiang, Attene and Panozzo 2021,
// "A Large Scale Benchmark and an Inclusion-Based Algorithm for Continuous Collision Detection" (tight
// inclusion), re-derived here (docs/contact.md). A collision is a zero of
//   point-triangle  F(t,u,v) = p(t) - [(1 - u - v) a(t) + u b(t) + v c(t)],  u, v >= 0, u + v <= 1,
//   edge-edge       F(t,u,v) = [(1 - u) p0(t) + u p1(t)] - [(1 - v) q0(t) + v q1(t)],  u, v in [0,1],
// with t in [0, 1]; with a minimum separation d (thickness) a collision is any |F|_inf <= d.
// F is affine in each of t, u, v separately (multilinear), so the image of a parameter box lies in the
// convex hull of its 8 corner values, hence in their per-axis [min, max]. Boxes are bisected, those
// whose inflated corner range misses [-d, d] on some axis are discarded, and they are visited in order
// of increasing lower time bound (a priority queue), so the first accepted box has the earliest t_lo of
// any box that can still hold a root.
//
// Why this method: the cubic-coplanarity formulation (solve a degree-3 polynomial in t, then test the
// closest points) needs case analysis for degenerate/coplanar motion and misses roots when the
// floating-point coefficients lose the sign change; the inclusion method has no special cases (parallel
// edges, a vertex resting on the plane, zero-length motion are the same code path), has a rigorous
// floating-point error filter, and its only parameter, the tolerance delta, trades speed against false
// positives, never against misses.
//
// Guarantees (for finite input with |coordinates| <= 1e100; proofs in docs/contact.md):
//   * NO FALSE NEGATIVES: if some t* in [0,1] has a point of the domain with |F|_inf <= d (in exact
//     arithmetic on the given doubles), then hit = true and toi <= t*. In particular toi is never later
//     than the first true time of contact: there is no tolerance on that side.
//   * TIGHTNESS (when not capped): at t = toi there are admissible (u, v) with
//       |F(toi, u, v)|_2 <= sqrt(3) (d + delta_eff + 3 eps),
//     i.e. the primitives are at most that far apart at toi. Here eps = max over axes of the corner
//     evaluation error bound eps_k = 64 u M_k (u = 2^-53, M_k = max |x_k| over the 8 input points), and
//     delta_eff = max(tolerance, 4 eps) (a tolerance below the rounding noise cannot be reached).
//   * CAP: after max_iterations boxes the search stops and returns hit = true, capped = true and
//     toi = the smallest t_lo among the unresolved boxes: still conservative (no root earlier).
//   * toi = 1 and hit = false when there is no collision. Bad input (non-finite or huge coordinates,
//     negative or non-finite thickness, non-positive tolerance) raises anydim::input_error.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

namespace anydim::contact {

/// Parameters of one CCD query.
struct CcdOptions {
  double thickness = 0;                  ///< minimum separation d >= 0 (a hit is |F|_inf <= d)
  double tolerance = 1e-6;               ///< delta: a box is accepted once its image is this narrow [length]
  std::int64_t max_iterations = 1000000; ///< boxes examined before the conservative early exit
};

/// Outcome of one CCD query.
struct CcdResult {
  bool hit = false;            ///< a collision (or an unresolved box, when capped) was found in [0, 1]
  double toi = 1;              ///< conservative time of impact: no contact strictly before it
  std::int64_t iterations = 0; ///< boxes examined
  bool capped = false;         ///< the iteration cap was reached (toi is then only a lower bound)
  double error_bound = 0;      ///< eps, the largest per-axis corner evaluation error bound used
};

namespace detail {

/// The 4 vertices of a query at t = 0 (x0) and t = 1 (x1); roles: VF (p, a, b, c), EE (p0, p1, q0, q1).
struct CcdInput {
  std::array<Vec3, 4> x0, x1;
};

struct CcdBox {
  double t0, t1, u0, u1, v0, v1;
  int depth;
};
struct CcdBoxLater {
  bool operator()(const CcdBox& a, const CcdBox& b) const {
    if (a.t0 != b.t0) return a.t0 > b.t0; // earliest lower time bound on top
    return a.depth < b.depth;             // then the deepest (finishes a descent before widening)
  }
};

/// F at the 8 corners of a box, index [it][iu][iv].
template <bool EdgeEdge>
void ccd_corners(const CcdInput& in, const std::array<Vec3, 4>& d, const CcdBox& b,
                 std::array<Vec3, 8>& out) {
  const double ts[2] = {b.t0, b.t1}, us[2] = {b.u0, b.u1}, vs[2] = {b.v0, b.v1};
  for (int it = 0; it < 2; ++it) {
    std::array<Vec3, 4> x;
    for (std::size_t i = 0; i < 4; ++i)
      x[i] = in.x0[i] + ts[it] * d[i];
    for (int iu = 0; iu < 2; ++iu)
      for (int iv = 0; iv < 2; ++iv) {
        Vec3 f;
        if constexpr (EdgeEdge)
          f = (x[0] + us[iu] * (x[1] - x[0])) - (x[2] + vs[iv] * (x[3] - x[2]));
        else
          f = ((x[0] - x[1]) - us[iu] * (x[2] - x[1])) - vs[iv] * (x[3] - x[1]);
        out[static_cast<std::size_t>(4 * it + 2 * iu + iv)] = f;
      }
  }
}

template <bool EdgeEdge>
CcdResult tight_inclusion(const CcdInput& in, const CcdOptions& opt) {
  const char* what = EdgeEdge ? "edge_edge_ccd" : "vertex_face_ccd";
  if (!(std::isfinite(opt.thickness) && opt.thickness >= 0))
    raise<input_error>(what, ": thickness must be finite and >= 0 (got ", opt.thickness, ")");
  if (!(std::isfinite(opt.tolerance) && opt.tolerance > 0))
    raise<input_error>(what, ": tolerance must be finite and > 0 (got ", opt.tolerance, ")");
  if (opt.max_iterations < 1) raise<input_error>(what, ": max_iterations must be >= 1");
  constexpr double unit = 0x1p-53;
  Vec3 M = Vec3::Zero();
  for (std::size_t i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) {
      const double a = std::abs(in.x0[i][k]), b = std::abs(in.x1[i][k]);
      if (!(a <= 1e100 && b <= 1e100)) // also false for NaN
        raise<input_error>(what, ": vertex ", i, " has a non-finite or out-of-range (> 1e100) coordinate");
      M[k] = std::max({M[k], a, b});
    }
  CcdResult res;
  // Per-axis corner evaluation error bound (docs/contact.md: <= 50 u M_k to first order; 64 leaves room
  // for the second-order terms), plus an absolute term for underflow in the products.
  const Vec3 eps = (64 * unit) * M + Vec3::Constant(1e-300);
  res.error_bound = eps.maxCoeff();
  const double delta = std::max(opt.tolerance, 4 * res.error_bound);
  Vec3 R; // filter half-width per axis, rounded up: (d + eps_k)(1 + 8u) >= d + eps_k after rounding
  for (int k = 0; k < 3; ++k)
    R[k] = (opt.thickness + eps[k]) * (1 + 8 * unit);

  std::array<Vec3, 4> d;
  for (std::size_t i = 0; i < 4; ++i)
    d[i] = in.x1[i] - in.x0[i];

  std::priority_queue<CcdBox, std::vector<CcdBox>, CcdBoxLater> queue;
  queue.push({0, 1, 0, 1, 0, 1, 0});
  std::array<Vec3, 8> f;
  while (!queue.empty()) {
    if (res.iterations >= opt.max_iterations) {
      res.hit = true;
      res.capped = true;
      res.toi = queue.top().t0;
      return res;
    }
    const CcdBox b = queue.top();
    queue.pop();
    ++res.iterations;
    if (!EdgeEdge && b.u0 + b.v0 > 1) continue; // outside the triangle (rounding is monotone: exact)
    ccd_corners<EdgeEdge>(in, d, b, f);
    Vec3 lo = f[0], hi = f[0];
    for (std::size_t c = 1; c < 8; ++c) {
      lo = lo.cwiseMin(f[c]);
      hi = hi.cwiseMax(f[c]);
    }
    bool pass = true;
    for (int k = 0; k < 3; ++k)
      pass = pass && lo[k] <= R[k] && hi[k] >= -R[k];
    if (!pass) continue;
    // Contribution of each parameter to the image width: for multilinear F the variation along an axis
    // direction is largest on a box edge, i.e. between two corners differing in that parameter only.
    std::array<double, 3> contrib{0, 0, 0};
    for (int c = 0; c < 8; ++c)
      for (int p = 0; p < 3; ++p) {
        const int bit = 4 >> p; // p = 0: t, 1: u, 2: v
        if (c & bit) continue;
        const double w =
            (f[static_cast<std::size_t>(c | bit)] - f[static_cast<std::size_t>(c)]).cwiseAbs().maxCoeff();
        contrib[static_cast<std::size_t>(p)] = std::max(contrib[static_cast<std::size_t>(p)], w);
      }
    const bool narrow = (hi - lo).maxCoeff() <= delta;
    const double mids[3] = {0.5 * (b.t0 + b.t1), 0.5 * (b.u0 + b.u1), 0.5 * (b.v0 + b.v1)};
    const bool splittable[3] = {mids[0] > b.t0 && mids[0]<b.t1, mids[1]> b.u0 &&
                                mids[1]<b.u1, mids[2]> b.v0 && mids[2] < b.v1};
    int axis = -1;
    for (int p = 0; p < 3; ++p)
      if (splittable[p] &&
          (axis < 0 || contrib[static_cast<std::size_t>(p)] > contrib[static_cast<std::size_t>(axis)]))
        axis = p;
    if (narrow || axis < 0) {
      res.hit = true;
      res.toi = b.t0;
      return res;
    }
    CcdBox lo_box = b, hi_box = b;
    lo_box.depth = hi_box.depth = b.depth + 1;
    if (axis == 0) {
      lo_box.t1 = hi_box.t0 = mids[0];
    } else if (axis == 1) {
      lo_box.u1 = hi_box.u0 = mids[1];
    } else {
      lo_box.v1 = hi_box.v0 = mids[2];
    }
    queue.push(lo_box);
    queue.push(hi_box);
  }
  return res; // no box can hold a root: hit = false, toi = 1
}

} // namespace detail

/// CCD of point p against triangle (a, b, c): positions at the start (suffix 0) and end (suffix 1) of
/// the step. See the header comment for the guarantees.
inline CcdResult vertex_face_ccd(const Vec3& p0, const Vec3& a0, const Vec3& b0, const Vec3& c0,
                                 const Vec3& p1, const Vec3& a1, const Vec3& b1, const Vec3& c1,
                                 const CcdOptions& opt = {}) {
  return detail::tight_inclusion<false>({{p0, a0, b0, c0}, {p1, a1, b1, c1}}, opt);
}

/// CCD of segment [p, q] against segment [r, s] (suffix 0: start, 1: end of the step).
inline CcdResult edge_edge_ccd(const Vec3& p0, const Vec3& q0, const Vec3& r0, const Vec3& s0, const Vec3& p1,
                               const Vec3& q1, const Vec3& r1, const Vec3& s1, const CcdOptions& opt = {}) {
  return detail::tight_inclusion<true>({{p0, q0, r0, s0}, {p1, q1, r1, s1}}, opt);
}

} // namespace anydim::contact
