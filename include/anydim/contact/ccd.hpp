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
// convex hull of its 8 corner values, hence in their per-axis [min, max]. Boxes are bisected along the
// parameter with the largest image contribution and visited in order of increasing lower time bound (a
// heap), so the first accepted box has the earliest t_lo of any box that can still hold a root. A box
// is discarded when its corner range misses [-d, d] on some axis (inflated by the rounding bound), or
// when a direction found by Gilbert's iteration separates the corner hull from [-d, d]^3 (rigorous,
// docs/contact.md: this is what lets degenerate root sets -- collinear or parallel sliding edges -- be
// certified without refining along the whole root curve).
// Termination, as in the paper: a box is accepted when its image box lies inside the tolerance box
// [-(d + delta), d + delta]^3, when its image is at most delta wide, or when every parameter width is
// below the domain tolerance tol_p = delta / (3 J_p) (J_p >= max |dF/dp|); and the search stops when
// the earliest unresolved t_lo is within the time tolerance tau of a certified near contact (an
// admissible corner with |F|_inf <= d + delta), returning that t_lo.
//
// Why this method: the cubic-coplanarity formulation (solve a degree-3 polynomial in t, then test the
// closest points) needs case analysis for degenerate/coplanar motion and misses roots when the
// floating-point coefficients lose the sign change; the inclusion method has no special cases (parallel
// edges, a vertex resting on the plane, zero-length motion are the same code path), has a rigorous
// floating-point error filter, and its parameters (delta, tau) trade speed against false positives,
// never against misses.
//
// Guarantees (for finite input with |coordinates| <= 1e100; proofs in docs/contact.md):
//   * NO FALSE NEGATIVES: if some t* in [0,1] has a point of the domain with |F|_inf <= d (in exact
//     arithmetic on the given doubles), then hit = true and toi <= t*. In particular toi is never later
//     than the first true time of contact: there is no tolerance on that side.
//   * TIGHTNESS (when not capped): at t = toi there are admissible (u, v) with
//       |F(toi, u, v)|_2 <= sqrt(3) (d + delta_eff + 3 eps + J_t tau),
//     i.e. the primitives are at most that far apart at toi; in time, a near contact (|F|_inf <=
//     d + delta_eff + 3 eps) occurs in [toi, toi + tau]. Here eps = max over axes of the corner
//     evaluation error bound eps_k = 64 u M_k (u = 2^-53, M_k = max |x_k| over the 8 input points),
//     delta_eff = max(tolerance, 4 eps) (a tolerance below the rounding noise cannot be reached) and
//     J_t = CcdResult::time_derivative_bound >= max |dF_k/dt| (edge-edge: at most 2x, vertex-face:
//     6x the largest displacement component; the default tau = 1e-6 adds at most 6e-6 per unit).
//   * CAP: after max_iterations boxes the search stops and returns hit = true, capped = true and
//     toi = the smallest t_lo among the unresolved boxes: still conservative (no root earlier).
//   * toi = 1 and hit = false when there is no collision. Bad input (non-finite or huge coordinates,
//     negative or non-finite thickness or time tolerance, non-positive tolerance) raises
//     anydim::input_error.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace anydim::contact {

/// Parameters of one CCD query.
struct CcdOptions {
  double thickness = 0;                  ///< minimum separation d >= 0 (a hit is |F|_inf <= d)
  double tolerance = 1e-6;               ///< delta: a box is accepted once its image is this narrow [length]
  double time_tolerance = 1e-6;          ///< tau: stop once no root can precede a near contact by more
  std::int64_t max_iterations = 1000000; ///< boxes examined before the conservative early exit
  /// false: a hit is |F|_inf <= d (a box around the primitive); true: |F|_2 <= d (the Euclidean
  /// separation a capsule or a proximity test means). With true the hull test uses the ball's support
  /// |n|_2 d and also runs on boxes about to be accepted, "inside" means every corner within |F|_2 <=
  /// d + delta, and a witness needs |F|_2 <= d + delta: the primitives at toi are then at most about
  /// d + sqrt(3) (delta + 3 eps + J_t tau) apart (the Euclidean d is not multiplied by sqrt(3)).
  bool euclidean = false;
};

/// Outcome of one CCD query.
struct CcdResult {
  bool hit = false;                 ///< a collision (or an unresolved box, when capped) was found in [0, 1]
  double toi = 1;                   ///< conservative time of impact: no contact strictly before it
  std::int64_t iterations = 0;      ///< boxes examined
  bool capped = false;              ///< the iteration cap was reached (toi is then only a lower bound)
  double error_bound = 0;           ///< eps, the largest per-axis corner evaluation error bound used
  double time_derivative_bound = 0; ///< J_t >= max |dF_k/dt| over the domain (enters the tightness bound)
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
/// Heap order: earliest lower time bound on top, then the deepest (finishes a descent before widening).
inline bool ccd_box_later(const CcdBox& a, const CcdBox& b) {
  if (a.t0 != b.t0) return a.t0 > b.t0;
  return a.depth < b.depth;
}

/// Rigorous separation test of the convex hull of the 8 computed corner values from the box
/// [-R, R]^3 along a direction n found by Gilbert's (Frank-Wolfe) iteration towards the hull point
/// nearest the origin. Any n is a valid certificate: the exact image lies in the hull of the exact
/// corner values, each within eps_k of the computed one per axis, and a root needs n . F <= sum |n_k| d,
/// so min_c fl(n . F_c) - (dot rounding, 8u sum_k |n_k F_c,k|) > sum_k |n_k| R_k proves that the box holds
/// no root.
/// With ball = {d, eps_0, eps_1, eps_2} the certificate is for the Euclidean ball |F|_2 <= d instead:
/// n . F <= |n|_2 d at a root, and the exact corners are within eps_k of the computed ones, so
/// min_c fl(n . F_c) - 8u sum_k |n_k F_c,k| > |n|_2 d + sum_k |n_k| eps_k (rounded up) separates.
inline bool ccd_hull_separated(const double (&f)[8][3], const double (&R)[3], const double* ball = nullptr) {
  constexpr double unit = 0x1p-53;
  auto dot = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  double x[3] = {f[0][0], f[0][1], f[0][2]};
  double xx = dot(x, x);
  for (int c = 1; c < 8; ++c) {
    const double cc = dot(f[c], f[c]);
    if (cc < xx) {
      xx = cc;
      x[0] = f[c][0];
      x[1] = f[c][1];
      x[2] = f[c][2];
    }
  }
  for (int iter = 0; iter < 12; ++iter) {
    int s = 0;
    double smin = dot(x, f[0]);
    for (int c = 1; c < 8; ++c) {
      const double v = dot(x, f[c]);
      if (v < smin) {
        smin = v;
        s = c;
      }
    }
    const double gap = xx - smin; // >= 0 up to rounding; 0 when x is the nearest hull point
    if (!(gap > 1e-3 * xx)) break;
    const double e[3] = {f[s][0] - x[0], f[s][1] - x[1], f[s][2] - x[2]};
    const double ee = dot(e, e);
    if (!(ee > 0)) break;
    const double lambda = std::min(1.0, gap / ee);
    for (int k = 0; k < 3; ++k)
      x[k] += lambda * e[k];
    xx = dot(x, x);
  }
  if (!(xx > 1e-200)) return false; // tiny n: products could underflow; keep the box (conservative)
  const double rhs =
      ball ? (std::sqrt(xx) * ball[0] * (1 + 4 * unit) + std::abs(x[0]) * ball[1] + std::abs(x[1]) * ball[2] +
              std::abs(x[2]) * ball[3]) *
                 (1 + 8 * unit)
           : (std::abs(x[0]) * R[0] + std::abs(x[1]) * R[1] + std::abs(x[2]) * R[2]) * (1 + 8 * unit);
  for (int c = 0; c < 8; ++c) {
    const double mag = std::abs(x[0] * f[c][0]) + std::abs(x[1] * f[c][1]) + std::abs(x[2] * f[c][2]);
    if (!(dot(x, f[c]) - 8 * unit * mag > rhs)) return false;
  }
  return true;
}

template <bool EdgeEdge>
CcdResult tight_inclusion(const CcdInput& in, const CcdOptions& opt) {
  const char* what = EdgeEdge ? "edge_edge_ccd" : "vertex_face_ccd";
  if (!(std::isfinite(opt.thickness) && opt.thickness >= 0))
    raise<input_error>(what, ": thickness must be finite and >= 0 (got ", opt.thickness, ")");
  if (!(std::isfinite(opt.tolerance) && opt.tolerance > 0))
    raise<input_error>(what, ": tolerance must be finite and > 0 (got ", opt.tolerance, ")");
  if (!(std::isfinite(opt.time_tolerance) && opt.time_tolerance >= 0))
    raise<input_error>(what, ": time_tolerance must be finite and >= 0 (got ", opt.time_tolerance, ")");
  if (opt.max_iterations < 1) raise<input_error>(what, ": max_iterations must be >= 1");
  constexpr double unit = 0x1p-53;
  double M[3] = {0, 0, 0};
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
  double eps[3], R[3];
  for (int k = 0; k < 3; ++k)
    eps[k] = 64 * unit * M[k] + 1e-300;
  res.error_bound = std::max({eps[0], eps[1], eps[2]});
  const double delta = std::max(opt.tolerance, 4 * res.error_bound);
  // Filter half-width per axis, rounded up: (d + eps_k)(1 + 8u) >= d + eps_k after rounding. A box
  // whose computed image lies in [-A_k, A_k] has |F_k| <= d + delta + eps_k at every point.
  // Witness half-width: a computed corner value within [-W_k, W_k] is exactly within d + delta.
  double A[3], W[3];
  for (int k = 0; k < 3; ++k) {
    R[k] = (opt.thickness + eps[k]) * (1 + 8 * unit);
    A[k] = opt.thickness + delta;
    W[k] = (opt.thickness + delta - eps[k]) * (1 - 8 * unit);
  }
  // Euclidean variant: the ball certificate, and a witness radius with |F_exact|_2 <= d + delta.
  const double ball[4] = {opt.thickness, eps[0], eps[1], eps[2]};
  const double eps2 = std::sqrt(eps[0] * eps[0] + eps[1] * eps[1] + eps[2] * eps[2]);
  const double W2 = std::max(0.0, (opt.thickness + delta - eps2) * (1 - 8 * unit));

  double x0[4][3], d[4][3];
  for (std::size_t i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) {
      x0[i][k] = in.x0[i][k];
      d[i][k] = in.x1[i][k] - in.x0[i][k];
    }
  // Domain tolerances (the paper's per-parameter widths): per axis |dF_k/dp| <= J_p[k] on [0, 1]^3, so
  // a box with widths w_p <= tol_p has an exact image narrower than sum_p J_p w_p <= delta. 0.999
  // absorbs the rounding of J (relative 1e-15).
  double tol[3];
  {
    double J[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const double e0[4] = {in.x0[0][k], in.x0[1][k], in.x0[2][k], in.x0[3][k]};
      const double e1[4] = {in.x1[0][k], in.x1[1][k], in.x1[2][k], in.x1[3][k]};
      double jt, ju, jv;
      if constexpr (EdgeEdge) {
        jt = std::max(std::abs(d[0][k]), std::abs(d[1][k])) + std::max(std::abs(d[2][k]), std::abs(d[3][k]));
        ju = std::max(std::abs(e0[1] - e0[0]), std::abs(e1[1] - e1[0]));
        jv = std::max(std::abs(e0[3] - e0[2]), std::abs(e1[3] - e1[2]));
      } else {
        jt = std::abs(d[0][k] - d[1][k]) + std::abs(d[2][k] - d[1][k]) + std::abs(d[3][k] - d[1][k]);
        ju = std::max(std::abs(e0[2] - e0[1]), std::abs(e1[2] - e1[1]));
        jv = std::max(std::abs(e0[3] - e0[1]), std::abs(e1[3] - e1[1]));
      }
      J[0] = std::max(J[0], jt);
      J[1] = std::max(J[1], ju);
      J[2] = std::max(J[2], jv);
    }
    res.time_derivative_bound = J[0];
    for (int p = 0; p < 3; ++p)
      tol[p] = J[p] > 0 ? 0.999 * delta / (3 * J[p]) : std::numeric_limits<double>::infinity();
  }

  std::vector<CcdBox> heap;
  heap.reserve(64);
  heap.push_back({0, 1, 0, 1, 0, 1, 0});
  double f[8][3];
  // Earliest time of a certified near contact: an admissible corner with |F|_inf <= d + delta exactly.
  double t_witness = std::numeric_limits<double>::infinity();
  double front_t0 = -1; // t_lo of the boxes popped last, and how many were popped at it
  int front_pops = 0;
  while (!heap.empty()) {
    // Time-tolerance exit: every box left starts at t_lo >= t_witness - tau, so no root precedes the
    // front, and a near contact lies at most tau after it.
    if (heap.front().t0 >= t_witness - opt.time_tolerance) {
      res.hit = true;
      res.toi = std::min(heap.front().t0, t_witness);
      return res;
    }
    if (res.iterations >= opt.max_iterations) {
      res.hit = true;
      res.capped = true;
      res.toi = heap.front().t0;
      return res;
    }
    std::pop_heap(heap.begin(), heap.end(), ccd_box_later);
    const CcdBox b = heap.back();
    heap.pop_back();
    ++res.iterations;
    if (!EdgeEdge && b.u0 + b.v0 > 1) continue; // outside the triangle (rounding is monotone: exact)
    // F at the 8 corners, index 4 it + 2 iu + iv.
    {
      const double ts[2] = {b.t0, b.t1}, us[2] = {b.u0, b.u1}, vs[2] = {b.v0, b.v1};
      for (int it = 0; it < 2; ++it) {
        double x[4][3];
        for (int i = 0; i < 4; ++i)
          for (int k = 0; k < 3; ++k)
            x[i][k] = x0[i][k] + ts[it] * d[i][k];
        for (int iu = 0; iu < 2; ++iu)
          for (int iv = 0; iv < 2; ++iv) {
            double* o = f[4 * it + 2 * iu + iv];
            for (int k = 0; k < 3; ++k) {
              if constexpr (EdgeEdge)
                o[k] = (x[0][k] + us[iu] * (x[1][k] - x[0][k])) - (x[2][k] + vs[iv] * (x[3][k] - x[2][k]));
              else
                o[k] = ((x[0][k] - x[1][k]) - us[iu] * (x[2][k] - x[1][k])) - vs[iv] * (x[3][k] - x[1][k]);
            }
          }
      }
    }
    for (int c = 0; c < 8; ++c) {
      const double uc = (c & 2) ? b.u1 : b.u0, vc = (c & 1) ? b.v1 : b.v0;
      // VF: fl(u + v) < 1 implies u + v < 1 exactly (rounding is monotone and 1 is a double).
      if (!EdgeEdge && !(uc + vc < 1 || uc == 0 || vc == 0)) continue;
      const bool near =
          opt.euclidean ? std::sqrt(f[c][0] * f[c][0] + f[c][1] * f[c][1] + f[c][2] * f[c][2]) <= W2
                        : std::abs(f[c][0]) <= W[0] && std::abs(f[c][1]) <= W[1] && std::abs(f[c][2]) <= W[2];
      if (near) t_witness = std::min(t_witness, (c & 4) ? b.t1 : b.t0);
    }
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = hi[k] = f[0][k];
      for (int c = 1; c < 8; ++c) {
        lo[k] = std::min(lo[k], f[c][k]);
        hi[k] = std::max(hi[k], f[c][k]);
      }
    }
    bool pass = true, inside = true, narrow = true;
    for (int k = 0; k < 3; ++k) {
      pass = pass && lo[k] <= R[k] && hi[k] >= -R[k];
      inside = inside && lo[k] >= -A[k] && hi[k] <= A[k];
      narrow = narrow && hi[k] - lo[k] <= delta;
    }
    if (!pass) continue;
    if (opt.euclidean) { // inside the ball of radius d + delta (convex: the corners' hull is too)
      inside = true;
      for (int c = 0; c < 8 && inside; ++c)
        inside = std::sqrt(f[c][0] * f[c][0] + f[c][1] * f[c][1] + f[c][2] * f[c][2]) <= A[0];
    }
    const bool small = b.t1 - b.t0 <= tol[0] && b.u1 - b.u0 <= tol[1] && b.v1 - b.v0 <= tol[2];
    if (opt.euclidean ? ccd_hull_separated(f, R, ball)
                      : !(inside || narrow || small) && ccd_hull_separated(f, R))
      continue;
    // Contribution of each parameter to the image width: for multilinear F the variation along an axis
    // direction is largest on a box edge, i.e. between two corners differing in that parameter only.
    double contrib[3] = {0, 0, 0};
    for (int c = 0; c < 8; ++c)
      for (int p = 0; p < 3; ++p) {
        const int bit = 4 >> p; // p = 0: t, 1: u, 2: v
        if (c & bit) continue;
        for (int k = 0; k < 3; ++k)
          contrib[p] = std::max(contrib[p], std::abs(f[c | bit][k] - f[c][k]));
      }
    const double mids[3] = {0.5 * (b.t0 + b.t1), 0.5 * (b.u0 + b.u1), 0.5 * (b.v0 + b.v1)};
    const bool splittable[3] = {mids[0] > b.t0 && mids[0]<b.t1, mids[1]> b.u0 &&
                                mids[1]<b.u1, mids[2]> b.v0 && mids[2] < b.v1};
    int axis = -1;
    for (int p = 0; p < 3; ++p)
      if (splittable[p] && (axis < 0 || contrib[p] > contrib[axis])) axis = p;
    // A box straddling t_witness - tau is bisected in t: that advances the front towards the exit
    // without multiplying boxes along a root curve or surface (collinear, parallel sliding contact).
    if (splittable[0] && b.t1 > t_witness - opt.time_tolerance) axis = 0;
    // Likewise when the front has not moved for many boxes (a root curve or surface at its time, not
    // yet witnessed): t-bisection moves the boxes' t_lo on instead of multiplying them along it.
    if (b.t0 == front_t0) {
      if (++front_pops > 64 && splittable[0] && b.t1 - b.t0 > tol[0]) axis = 0;
    } else {
      front_t0 = b.t0;
      front_pops = 0;
    }
    if (inside || narrow || small || axis < 0) {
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
    heap.push_back(lo_box);
    std::push_heap(heap.begin(), heap.end(), ccd_box_later);
    heap.push_back(hi_box);
    std::push_heap(heap.begin(), heap.end(), ccd_box_later);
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
