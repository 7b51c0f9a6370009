#pragma once
// Collision response for rods, shells and solids on one mixed simplicial mesh: the velocity filter of
// Bridson, Fedkiw and Anderson 2002, "Robust treatment of collisions, contact and friction for cloth
// animation", with rigid impact zones as the fail-safe (Provot 1997, "Collision and self-collision
// handling in cloth model dedicated to design garments"). Derivations: docs/contact.md.
//
// Input: vertex positions x0 at the start of the step, candidate velocities v (changed in place: the
// step's motion is x0 -> x0 + h v), inverse masses w (0: infinite mass, a fixed or scripted vertex
// whose velocity is never changed) and the step h. Every pair below obeys the pair rules of
// primitives.hpp (no shared vertex, masks, components / self contact) and is skipped when all its
// vertices have infinite mass. A pair is a point-triangle (p; a, b, c) or edge-edge (p0, p1; q0, q1)
// stencil with signed weights alpha such that sum_i alpha_i x_i = P - Q is the vector between the
// closest points (point-triangle: alpha = (1, -w_a, -w_b, -w_c); edge-edge: (1-s, s, -(1-t), -t)), so
// sum_i alpha_i = 0. A relative velocity change dv (a vector) is applied as
//     v_i += alpha_i w_i dv / sum_j alpha_j^2 w_j,
// which changes sum alpha_i v_i by exactly dv; the impulses alpha_i dv / (sum alpha^2 w) sum to zero
// (linear momentum conserved) and their moment sum_i x_i x alpha_i dv / (...) = (P - Q) x dv / (...)
// vanishes for dv along n = (P - Q) / |P - Q| (angular momentum conserved about the configuration the
// weights were taken at). A friction (tangential) impulse has the moment of a couple of arm |P - Q| <=
// thickness + radii: linear momentum is conserved, angular momentum up to that couple.
//
// Per-component thickness and friction: "thickness" and mu in this comment are the pair's values. With
// ContactOptions::component_thickness / component_friction empty (the default) every pair uses the
// scene-wide thickness and friction; otherwise a pair of primitives of components a and b uses
//     thickness max(h_a, h_b)   and   mu min(mu_a, mu_b).
// Thickness: the thicker side wins, so every pair is kept at least as far apart as either of its sides
// alone would keep it (conservative: a thin component cannot undercut a thick one's gap); the proximity
// distance D, the CCD separation 0.1 thickness (and its tolerance) and the end-of-step target 0.5
// thickness are all the pair's, and the broad phase inflates every box by the largest thickness over
// all components, so no pair within its own (smaller or equal) distance is missed. Friction:
// with_friction below applies ONE coefficient to the pair's relative tangential velocity, symmetric in
// the two sides, so the rule must be symmetric and give mu for (mu, mu) (the scene-wide path is then
// the same arithmetic); min is that, never exceeds what either side asks for, and keeps a component
// marked frictionless (mu = 0: ice, a chute) frictionless against every other; sqrt(mu_a mu_b) also
// gives 0 there but exceeds the smaller side (sqrt(0.1 * 0.9) = 0.3), which would make a slippery
// component grip a rough one. A resting pair sticks iff tan theta <= min(mu_a, mu_b).
//
//   a. Proximity (at x0): a pair closer than D = thickness + r_a + r_b (rod radii; 0 for triangles)
//      gets, with v_N = n . v_rel and overlap o = D - d,
//        inelastic part   dv_N = max(0, -v_N),
//        repulsion        dv_N += min(h k o, 0.1 o / h - v_N')  when v_N' = v_N + dv_N < 0.1 o / h
//      (Bridson et al. section 7.2: the spring k o limited so that it never separates the pair faster
//      than a tenth of the overlap per step; k = repulsion_stiffness in 1/s^2, per unit effective mass),
//      and Coulomb friction on v_T = v_rel - v_N n: static (v_T removed) when |v_T| <= mu dv_N, kinetic
//      (|v_T| reduced by mu dv_N) otherwise. Pairs are processed sequentially (Gauss-Seidel).
//   b. CCD impulses: for the linear trajectories x0 -> x0 + h v every pair is tested with the
//      conservative CCD of ccd.hpp at minimum separation d_ccd + r_a + r_b, d_ccd = 0.1 thickness
//      (after a cull: a pair whose distance at x0 minus the largest displacements of its two primitives
//      exceeds that separation cannot collide). At each hit's time of impact the closest points give n;
//      the relative normal velocity is set to max(v_N, 0, (r_a + r_b + 0.5 thickness - g0) / h), g0 the
//      gap along n at x0 (inelastic, plus the least separation that ends the step 0.5 thickness apart),
//      with friction as in a. Detection is repeated up to ccd_iterations times.
//   c. Rigid impact zones: while a detection finds hits, the vertices of each hit pair are merged into
//      zones (union-find; zones that share a vertex merge) and each zone's velocities are replaced by the
//      rigid motion v_i = V + omega x (x0_i - c) with the zone's linear and angular momentum (c the centre
//      of mass, V = P / M, omega = I^+ L; I the inertia tensor at x0, pseudo-inverse for collinear zones).
//      A zone that contains infinite-mass vertices moves instead with the rigid motion fitted (least
//      squares, equal weights) to their prescribed velocities: with a static obstacle, the zone stops;
//      those vertices keep their own velocities. Pairs whose vertices all lie in one zone moving rigidly
//      are not re-tested: the linearised rigid motion gives P - Q at time t the value
//      F0 + t h omega x F0, never shorter than F0.
// End state: the last detection found no hit, so by the CCD's no-false-negative guarantee no tested pair
// comes within d_ccd + radii during the step; together with the same invariant at the step start
// (checked for the first state when CGAL is available: an intersecting start raises input_error naming
// the pair) the state stays intersection free. A zone loop that does not end within
// max_zone_iterations (only possible with infinite-mass vertices moving non-rigidly, or pairs of
// infinite-mass vertices only) raises step_error.
//
// Energy: the inelastic and rigid-zone parts never increase kinetic energy (each is an M-orthogonal
// projection of the velocities); the repulsion and the CCD separation target add at most the energy of
// a relative normal velocity of 0.1 o / h, respectively 0.5 thickness / h, per pair.
#include <anydim/contact/ccd.hpp>
#include <anydim/contact/distance.hpp>
#include <anydim/contact/mesh_primitives.hpp>
#include <anydim/contact/primitives.hpp>
#include <anydim/contact/stage.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/timer.hpp>
#include <anydim/core/vec.hpp>
#if defined(ANYDIM_HAS_CGAL)
#include <anydim/contact/intersections.hpp>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Eigenvalues>

namespace anydim::contact {

/// Parameters of the contact response (see the header comment).
struct ContactOptions {
  double thickness = 1e-3; ///< proximity distance [length], > 0 (rod radii are added)
  double friction = 0.0;   ///< Coulomb coefficient mu >= 0
  /// Per component (Primitives::component_count entries) thickness h_c, each finite and > 0; empty: the
  /// scene-wide `thickness` for every component. A pair of components a, b uses max(h_a, h_b).
  std::vector<double> component_thickness;
  /// Per component Coulomb coefficient mu_c, each finite and >= 0; empty: the scene-wide `friction`
  /// for every component. A pair of components a, b uses min(mu_a, mu_b).
  std::vector<double> component_friction;
  int ccd_iterations = 4;                   ///< CCD impulse iterations before the impact zones, >= 0
  int max_zone_iterations = 500;            ///< rigid impact zone re-detections before step_error, >= 1
  bool self_contact = true;                 ///< contact between primitives of one component
  BroadPhase broad_phase = BroadPhase::bvh; ///< candidate search (same pairs either way; timing only)
  /// bvh: a contact stage refits its trees from step to step (BroadPhaseCache) instead of building
  /// them at each of a step's broad phases (same pairs either way; timing only).
  bool reuse_broad_phase = true;
  CollisionFilter filter;           ///< per-component rules (its self_contact is replaced by the above)
  double repulsion_stiffness = 1e4; ///< k [1/s^2] of the proximity spring, >= 0 (0: inelastic only)
  bool check_initial_intersections = true;   ///< first call: intersecting start raises input_error (CGAL)
  bool ignore_initial_intersections = false; ///< instead: exclude the intersecting pairs for good
  /// Exclude for good every pair closer than its thickness (+ radii) at the first call: parts built
  /// touching (the primitives around a welded connection that share no vertex, a rod lying on a
  /// shell) are not pushed apart by the proximity stage at every step, which adds energy.
  bool ignore_initial_proximity = false;
};

inline void check_contact_options(const ContactOptions& o) {
  const char* what = "ContactOptions";
  if (!(std::isfinite(o.thickness) && o.thickness > 0))
    raise<input_error>(what, ": thickness must be finite and > 0 (got ", o.thickness, ")");
  if (!(std::isfinite(o.friction) && o.friction >= 0))
    raise<input_error>(what, ": friction must be finite and >= 0 (got ", o.friction, ")");
  if (o.ccd_iterations < 0)
    raise<input_error>(what, ": ccd_iterations must be >= 0 (got ", o.ccd_iterations, ")");
  if (o.max_zone_iterations < 1)
    raise<input_error>(what, ": max_zone_iterations must be >= 1 (got ", o.max_zone_iterations, ")");
  if (!(std::isfinite(o.repulsion_stiffness) && o.repulsion_stiffness >= 0))
    raise<input_error>(what, ": repulsion_stiffness must be finite and >= 0 (got ", o.repulsion_stiffness,
                       ")");
  for (std::size_t c = 0; c < o.component_thickness.size(); ++c)
    if (!(std::isfinite(o.component_thickness[c]) && o.component_thickness[c] > 0))
      raise<input_error>(what, ": component_thickness[", c, "] (component ", c,
                         ") must be finite and > 0 (got ", o.component_thickness[c], ")");
  for (std::size_t c = 0; c < o.component_friction.size(); ++c)
    if (!(std::isfinite(o.component_friction[c]) && o.component_friction[c] >= 0))
      raise<input_error>(what, ": component_friction[", c, "] (component ", c,
                         ") must be finite and >= 0 (got ", o.component_friction[c], ")");
}

/// The checks above plus the sizes of the per-component options against the primitives' components.
inline void check_contact_options(const ContactOptions& o, const Primitives& P) {
  check_contact_options(o);
  const auto n = static_cast<std::size_t>(P.component_count);
  auto sized = [&](const std::vector<double>& a, const char* name) {
    if (!a.empty() && a.size() != n)
      raise<input_error>("ContactOptions: ", name, ": expected ", n,
                         " entries (one per component, Primitives::component_count) or none, got ", a.size());
  };
  sized(o.component_thickness, "component_thickness");
  sized(o.component_friction, "component_friction");
}

/// Point-triangle and edge-edge pairs excluded from the response (initially intersecting, ignored).
struct PairSkip {
  std::unordered_set<std::uint64_t> point_triangle, edge_edge;
  static std::uint64_t key(int a, int b) {
    return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
  }
  [[nodiscard]] bool skips(bool ee, int i, int j) const {
    if (ee) return edge_edge.count(key(std::min(i, j), std::max(i, j))) != 0;
    return point_triangle.count(key(i, j)) != 0;
  }
  [[nodiscard]] bool empty() const { return point_triangle.empty() && edge_edge.empty(); }
};

namespace detail {

constexpr double ccd_thickness_fraction = 0.1;  ///< d_ccd / thickness
constexpr double ccd_separation_fraction = 0.5; ///< end-of-step gap a CCD impulse aims at / thickness

inline std::array<int, 4> pair_vertices(const Primitives& P, bool ee, int i, int j) {
  if (ee) {
    const auto& a = P.edges[static_cast<std::size_t>(i)];
    const auto& b = P.edges[static_cast<std::size_t>(j)];
    return {a[0], a[1], b[0], b[1]};
  }
  const auto& t = P.triangles[static_cast<std::size_t>(j)];
  return {P.points[static_cast<std::size_t>(i)], t[0], t[1], t[2]};
}
inline double pair_radius(const Primitives& P, bool ee, int i, int j) {
  return ee ? P.edge_radius[static_cast<std::size_t>(i)] + P.edge_radius[static_cast<std::size_t>(j)]
            : P.point_radius[static_cast<std::size_t>(i)];
}

/// Thickness and friction of a pair (header comment, "Per-component thickness and friction"): views
/// of the options' per-component arrays (empty: the scene-wide value, no component lookup), and the
/// largest thickness, by which the broad phase inflates every box. Built once per call, no allocation.
struct PairRules {
  const Primitives* P = nullptr;
  std::span<const double> thickness_of, friction_of;
  double thickness = 0, friction = 0, max_thickness = 0;
  BroadPhase broad_phase = BroadPhase::bvh;
  BroadPhaseCache* cache = nullptr; // the caller's trees, refitted call to call (null: built per call)

  PairRules(const Primitives& prims, const ContactOptions& o)
      : P(&prims), thickness_of(o.component_thickness), friction_of(o.component_friction),
        thickness(o.thickness), friction(o.friction), max_thickness(o.thickness), broad_phase(o.broad_phase) {
    if (!thickness_of.empty()) max_thickness = *std::max_element(thickness_of.begin(), thickness_of.end());
  }
  [[nodiscard]] std::array<std::size_t, 2> components(bool ee, int i, int j) const {
    if (ee)
      return {static_cast<std::size_t>(P->edge_component[static_cast<std::size_t>(i)]),
              static_cast<std::size_t>(P->edge_component[static_cast<std::size_t>(j)])};
    return {static_cast<std::size_t>(P->point_component[static_cast<std::size_t>(i)]),
            static_cast<std::size_t>(P->triangle_component[static_cast<std::size_t>(j)])};
  }
  /// max(h_a, h_b): the thicker side wins.
  [[nodiscard]] double pair_thickness(bool ee, int i, int j) const {
    if (thickness_of.empty()) return thickness;
    const auto c = components(ee, i, j);
    return std::max(thickness_of[c[0]], thickness_of[c[1]]);
  }
  /// min(mu_a, mu_b): the slipperier side wins.
  [[nodiscard]] double pair_friction(bool ee, int i, int j) const {
    if (friction_of.empty()) return friction;
    const auto c = components(ee, i, j);
    return std::min(friction_of[c[0]], friction_of[c[1]]);
  }
};

/// Closest points of a stencil at positions y (4 points): distance, unit normal from Q to P, weights.
struct Closest {
  double d = 0;
  Vec3 n = Vec3::Zero();
  std::array<double, 4> alpha{};
  bool ok = false; ///< false: zero distance and no fallback normal (fully degenerate)
};
inline Closest closest(bool ee, const std::array<Vec3, 4>& y) {
  Closest c;
  Vec3 fallback;
  if (ee) {
    const EdgeEdgeDistance r = edge_edge_distance(y[0], y[1], y[2], y[3]);
    c.alpha = {1 - r.s, r.s, -(1 - r.t), -r.t};
    fallback = (y[1] - y[0]).cross(y[3] - y[2]);
  } else {
    const PointTriangleDistance r = point_triangle_distance(y[0], y[1], y[2], y[3]);
    c.alpha = {1, -r.w[0], -r.w[1], -r.w[2]};
    fallback = (y[2] - y[1]).cross(y[3] - y[1]);
  }
  Vec3 diff = Vec3::Zero();
  for (int k = 0; k < 4; ++k)
    diff += c.alpha[static_cast<std::size_t>(k)] * y[static_cast<std::size_t>(k)];
  c.d = diff.norm();
  if (c.d > 0) {
    c.n = diff / c.d;
    c.ok = true;
  } else if (fallback.norm() > 0) {
    c.n = fallback.normalized();
    c.ok = true;
  }
  return c;
}

/// Views of the per-vertex state the stages work on.
struct State {
  std::span<const Vec3> x0;
  std::span<Vec3> v;
  std::span<const double> w;
  double h;
};

inline Vec3 relative(const std::array<int, 4>& vid, const std::array<double, 4>& a, std::span<const Vec3> v) {
  Vec3 r = Vec3::Zero();
  for (std::size_t k = 0; k < 4; ++k)
    r += a[k] * v[static_cast<std::size_t>(vid[k])];
  return r;
}

/// v_i += alpha_i w_i dv / sum alpha^2 w: the stencil's relative velocity changes by exactly dv.
inline bool apply_relative(const std::array<int, 4>& vid, const std::array<double, 4>& a, const State& s,
                           const Vec3& dv) {
  double den = 0;
  for (std::size_t k = 0; k < 4; ++k)
    den += a[k] * a[k] * s.w[static_cast<std::size_t>(vid[k])];
  if (!(den > 0)) return false;
  for (std::size_t k = 0; k < 4; ++k)
    s.v[static_cast<std::size_t>(vid[k])] += (a[k] * s.w[static_cast<std::size_t>(vid[k])] / den) * dv;
  return true;
}

/// Normal change dvn >= 0 plus Coulomb friction on the tangential part of vrel.
inline Vec3 with_friction(const Vec3& vrel, const Vec3& n, double vn, double dvn, double mu) {
  Vec3 dv = dvn * n;
  if (mu > 0 && dvn > 0) {
    const Vec3 vt = vrel - vn * n;
    const double st = vt.norm();
    if (st <= mu * dvn)
      dv -= vt; // static: sticks
    else
      dv -= (mu * dvn / st) * vt; // kinetic
  }
  return dv;
}

inline bool all_infinite(const std::array<int, 4>& vid, std::span<const double> w) {
  for (int i : vid)
    if (w[static_cast<std::size_t>(i)] > 0) return false;
  return true;
}

inline std::array<Vec3, 4> gather(const std::array<int, 4>& vid, std::span<const Vec3> x) {
  return {x[static_cast<std::size_t>(vid[0])], x[static_cast<std::size_t>(vid[1])],
          x[static_cast<std::size_t>(vid[2])], x[static_cast<std::size_t>(vid[3])]};
}

/// Stage a: proximity repulsion and friction at x0. Returns the number of pairs closer than D.
inline int proximity_stage(const Primitives& P, const ContactOptions& o, const PairRules& pr,
                           const CollisionFilter& f, const PairSkip& skip, const State& s,
                           ContactReport& rep) {
  const Candidates C = candidate_pairs(P, s.x0, s.x0, pr.max_thickness, f, pr.broad_phase, pr.cache);
  rep.broad_phase_pairs += static_cast<int>(C.point_triangle.size() + C.edge_edge.size());
  int close = 0;
  auto one = [&](bool ee, int i, int j) {
    const auto vid = pair_vertices(P, ee, i, j);
    if (all_infinite(vid, s.w) || skip.skips(ee, i, j)) return;
    const double D = pr.pair_thickness(ee, i, j) + pair_radius(P, ee, i, j);
    const Closest c = closest(ee, gather(vid, s.x0));
    if (!c.ok || c.d >= D) return;
    ++close;
    const Vec3 vrel = relative(vid, c.alpha, s.v);
    Vec3 n = c.n;
    double vn = n.dot(vrel);
    if (c.d == 0 && vn > 0) { // fallback normal: orient against the approach
      n = -n;
      vn = -vn;
    }
    const double overlap = D - c.d;
    double dvn = vn < 0 ? -vn : 0.0;
    const double vn1 = vn + dvn, cap = 0.1 * overlap / s.h;
    if (vn1 < cap) dvn += std::min(s.h * o.repulsion_stiffness * overlap, cap - vn1);
    if (dvn <= 0) return;
    apply_relative(vid, c.alpha, s, with_friction(vrel, n, vn, dvn, pr.pair_friction(ee, i, j)));
  };
  for (const auto& [p, t] : C.point_triangle)
    one(false, p, t);
  for (const auto& [a, b] : C.edge_edge)
    one(true, a, b);
  return close;
}

/// Adds every candidate pair closer than its thickness (+ radii) at x to skip; returns how many
/// (ContactOptions::ignore_initial_proximity).
inline int exclude_proximity(const Primitives& P, std::span<const Vec3> x, const PairRules& pr,
                             const CollisionFilter& f, PairSkip& skip) {
  const Candidates C = candidate_pairs(P, x, x, pr.max_thickness, f, pr.broad_phase, pr.cache);
  int n = 0;
  auto one = [&](bool ee, int i, int j) {
    const auto vid = pair_vertices(P, ee, i, j);
    const Closest c = closest(ee, gather(vid, x));
    if (!c.ok || c.d >= pr.pair_thickness(ee, i, j) + pair_radius(P, ee, i, j)) return;
    if (ee)
      skip.edge_edge.insert(PairSkip::key(std::min(i, j), std::max(i, j)));
    else
      skip.point_triangle.insert(PairSkip::key(i, j));
    ++n;
  };
  for (const auto& [p, t] : C.point_triangle)
    one(false, p, t);
  for (const auto& [a, b] : C.edge_edge)
    one(true, a, b);
  return n;
}

struct CcdHit {
  bool ee;
  int i, j;
  double toi;
};

/// CCD detection over x0 -> x0 + h v. zone_root: per vertex the zone root (-1: none) and rigid[root]:
/// the zone moves rigidly (pairs inside it are not tested); empty spans: no zones yet.
inline std::vector<CcdHit> detect(const Primitives& P, const PairRules& pr, const CollisionFilter& f,
                                  const PairSkip& skip, const State& s, std::span<const int> zone_root,
                                  std::span<const std::uint8_t> rigid, ContactReport& rep) {
  const std::size_t nv = s.x0.size();
  std::vector<Vec3> x1(nv);
  std::vector<double> disp(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    x1[i] = s.x0[i] + s.h * s.v[i];
    disp[i] = (x1[i] - s.x0[i]).norm();
  }
  const Candidates C =
      candidate_pairs(P, s.x0, x1, ccd_thickness_fraction * pr.max_thickness, f, pr.broad_phase, pr.cache);
  rep.broad_phase_pairs += static_cast<int>(C.point_triangle.size() + C.edge_edge.size());
  std::vector<CcdHit> hits;
  CcdOptions copt;
  copt.euclidean = true; // capsules and the thickness are Euclidean distances
  auto one = [&](bool ee, int i, int j) {
    const auto vid = pair_vertices(P, ee, i, j);
    if (all_infinite(vid, s.w) || skip.skips(ee, i, j)) return;
    if (!zone_root.empty()) {
      const int r = zone_root[static_cast<std::size_t>(vid[0])];
      if (r >= 0 && rigid[static_cast<std::size_t>(r)] && std::all_of(vid.begin(), vid.end(), [&](int q) {
            return zone_root[static_cast<std::size_t>(q)] == r;
          }))
        return;
    }
    const double dccd = ccd_thickness_fraction * pr.pair_thickness(ee, i, j);
    const double dpair = dccd + pair_radius(P, ee, i, j);
    // Cull: every point of a primitive moves at most its largest vertex displacement.
    const double da =
        ee ? std::max(disp[static_cast<std::size_t>(vid[0])], disp[static_cast<std::size_t>(vid[1])])
           : disp[static_cast<std::size_t>(vid[0])];
    double db = std::max(disp[static_cast<std::size_t>(vid[2])], disp[static_cast<std::size_t>(vid[3])]);
    if (!ee) db = std::max(db, disp[static_cast<std::size_t>(vid[1])]);
    const auto y0 = gather(vid, s.x0);
    const Closest c0 = closest(ee, y0);
    if (c0.d - (da + db) > dpair * (1 + 1e-6) + 1e-12) return; // rounding margin, conservative
    const auto y1 = gather(vid, std::span<const Vec3>(x1));
    copt.thickness = dpair;
    copt.tolerance = std::min(1e-6, 0.05 * dccd);
    ++rep.ccd_queries;
    const CcdResult r = ee ? edge_edge_ccd(y0[0], y0[1], y0[2], y0[3], y1[0], y1[1], y1[2], y1[3], copt)
                           : vertex_face_ccd(y0[0], y0[1], y0[2], y0[3], y1[0], y1[1], y1[2], y1[3], copt);
    if (r.hit) hits.push_back({ee, i, j, r.toi});
  };
  for (const auto& [p, t] : C.point_triangle)
    one(false, p, t);
  for (const auto& [a, b] : C.edge_edge)
    one(true, a, b);
  std::sort(hits.begin(), hits.end(), [](const CcdHit& a, const CcdHit& b) { return a.toi < b.toi; });
  return hits;
}

/// Stage b: one impulse per hit at its time of impact (header comment). Returns impulses applied.
inline int ccd_impulses(const Primitives& P, const PairRules& pr, const std::vector<CcdHit>& hits,
                        const State& s) {
  int applied = 0;
  for (const CcdHit& hit : hits) {
    const auto vid = pair_vertices(P, hit.ee, hit.i, hit.j);
    std::array<Vec3, 4> yt;
    for (std::size_t k = 0; k < 4; ++k) {
      const auto q = static_cast<std::size_t>(vid[k]);
      yt[k] = s.x0[q] + (hit.toi * s.h) * s.v[q];
    }
    const Closest c = closest(hit.ee, yt);
    if (!c.ok) continue;
    const Vec3 vrel = relative(vid, c.alpha, s.v);
    Vec3 n = c.n;
    double vn = n.dot(vrel);
    if (c.d == 0 && vn > 0) {
      n = -n;
      vn = -vn;
    }
    const double g0 = n.dot(relative(vid, c.alpha, s.x0));
    const double target = (pair_radius(P, hit.ee, hit.i, hit.j) +
                           ccd_separation_fraction * pr.pair_thickness(hit.ee, hit.i, hit.j) - g0) /
                          s.h;
    const double vn_new = std::max({vn, 0.0, target});
    const double dvn = vn_new - vn;
    if (!(dvn > 0)) continue;
    const double mu = pr.pair_friction(hit.ee, hit.i, hit.j);
    if (apply_relative(vid, c.alpha, s, with_friction(vrel, n, vn, dvn, mu))) ++applied;
  }
  return applied;
}

/// Rigid motion of one zone (header comment, c). Returns whether the zone moves rigidly (false: its
/// infinite-mass vertices' prescribed velocities are not one rigid motion).
inline bool rigid_zone(std::span<const int> zone, const State& s) {
  bool infinite = false;
  for (int i : zone)
    if (!(s.w[static_cast<std::size_t>(i)] > 0)) infinite = true;
  auto mass = [&](int i) {
    const double w = s.w[static_cast<std::size_t>(i)];
    return infinite ? (w > 0 ? 0.0 : 1.0) : 1.0 / w;
  };
  double M = 0;
  Vec3 c = Vec3::Zero(), Pm = Vec3::Zero();
  for (int i : zone) {
    const double m = mass(i);
    M += m;
    c += m * s.x0[static_cast<std::size_t>(i)];
    Pm += m * s.v[static_cast<std::size_t>(i)];
  }
  c /= M;
  const Vec3 V = Pm / M;
  Vec3 L = Vec3::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (int i : zone) {
    const double m = mass(i);
    const Vec3 r = s.x0[static_cast<std::size_t>(i)] - c;
    L += m * r.cross(s.v[static_cast<std::size_t>(i)]);
    I += m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  // omega = I^+ L (pseudo-inverse: a collinear zone has no inertia about its line, and no L along it).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  const Vec3 lam = es.eigenvalues();
  const double cut = 1e-12 * std::max(lam.cwiseAbs().maxCoeff(), 1e-300);
  Vec3 y = es.eigenvectors().transpose() * L;
  for (int k = 0; k < 3; ++k)
    y[k] = lam[k] > cut ? y[k] / lam[k] : 0.0;
  const Vec3 omega = es.eigenvectors() * y;
  bool rigid = true;
  double scale = 0;
  for (int i : zone)
    scale = std::max(scale, s.v[static_cast<std::size_t>(i)].norm());
  for (int i : zone) {
    const Vec3 vr = V + omega.cross(s.x0[static_cast<std::size_t>(i)] - c);
    if (s.w[static_cast<std::size_t>(i)] > 0)
      s.v[static_cast<std::size_t>(i)] = vr;
    else if ((vr - s.v[static_cast<std::size_t>(i)]).norm() > 1e-12 * (1 + scale))
      rigid = false;
  }
  return rigid;
}

inline void check_state(const State& s, const Primitives& P) {
  const char* what = "resolve_contacts";
  if (static_cast<int>(s.x0.size()) != P.vertex_count || static_cast<int>(s.v.size()) != P.vertex_count ||
      static_cast<int>(s.w.size()) != P.vertex_count)
    raise<input_error>(what, ": ", s.x0.size(), " positions, ", s.v.size(), " velocities, ", s.w.size(),
                       " inverse masses for ", P.vertex_count, " vertices");
  if (!(std::isfinite(s.h) && s.h > 0))
    raise<input_error>(what, ": step must be finite and > 0 (got ", s.h, ")");
  for (std::size_t i = 0; i < s.x0.size(); ++i) {
    if (!s.x0[i].allFinite() || !s.v[i].allFinite())
      raise<input_error>(what, ": vertex ", i, " has a non-finite position or velocity");
    if (!(std::isfinite(s.w[i]) && s.w[i] >= 0))
      raise<input_error>(what, ": vertex ", i, " has inverse mass ", s.w[i], " (must be finite and >= 0)");
  }
}

} // namespace detail

/// Stages a-c of the header comment on per-vertex arrays. Modifies v in place. `cache` (optional)
/// keeps the bvh broad phase's trees from call to call on the same P (BroadPhaseCache).
template <int = 0>
ContactReport resolve_contacts(const Primitives& P, const ContactOptions& o, std::span<const Vec3> x0,
                               std::span<Vec3> v, std::span<const double> inverse_mass, double h,
                               const PairSkip& skip = {}, BroadPhaseCache* cache = nullptr) {
  const double t_start = seconds_now();
  check_contact_options(o, P);
  const detail::State s{x0, v, inverse_mass, h};
  detail::check_state(s, P);
  CollisionFilter f = o.filter;
  f.self_contact = o.self_contact;
  detail::PairRules pr(P, o);
  pr.cache = cache;
  ContactReport rep;
  double t0 = seconds_now();
  rep.proximity_pairs = detail::proximity_stage(P, o, pr, f, skip, s, rep);
  double t1 = seconds_now();
  rep.proximity_seconds = t1 - t0;
  std::vector<detail::CcdHit> hits = detail::detect(P, pr, f, skip, s, {}, {}, rep);
  for (int it = 0; it < o.ccd_iterations && !hits.empty(); ++it) {
    ++rep.iterations;
    rep.ccd_hits.push_back(detail::ccd_impulses(P, pr, hits, s));
    hits = detail::detect(P, pr, f, skip, s, {}, {}, rep);
  }
  t0 = seconds_now();
  rep.ccd_seconds = t0 - t1;
  if (!hits.empty()) {
    const auto nv = static_cast<std::size_t>(P.vertex_count);
    std::vector<int> parent(nv, -1); // -1: in no zone
    std::vector<int> root_of(nv, -1);
    std::vector<std::uint8_t> rigid(nv, 1);
    auto find = [&](int a) {
      while (parent[static_cast<std::size_t>(a)] != a) {
        parent[static_cast<std::size_t>(a)] =
            parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
        a = parent[static_cast<std::size_t>(a)];
      }
      return a;
    };
    while (!hits.empty()) {
      if (rep.zone_iterations >= o.max_zone_iterations)
        raise<step_error>("resolve_contacts: rigid impact zones unresolved after ", o.max_zone_iterations,
                          " iterations (", hits.size(),
                          " colliding pairs left; infinite-mass vertices moving "
                          "non-rigidly, or colliding pairs of infinite-mass vertices only)");
      ++rep.zone_iterations;
      for (const auto& hit : hits) {
        const auto vid = detail::pair_vertices(P, hit.ee, hit.i, hit.j);
        for (int q : vid)
          if (parent[static_cast<std::size_t>(q)] < 0) parent[static_cast<std::size_t>(q)] = q;
        for (std::size_t k = 1; k < 4; ++k) {
          const int a = find(vid[0]), b = find(vid[k]);
          if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
        }
      }
      std::unordered_map<int, std::vector<int>> zones;
      for (std::size_t q = 0; q < nv; ++q)
        if (parent[q] >= 0) zones[find(static_cast<int>(q))].push_back(static_cast<int>(q));
      for (std::size_t q = 0; q < nv; ++q)
        root_of[q] = parent[q] >= 0 ? find(static_cast<int>(q)) : -1;
      rep.impact_zones = static_cast<int>(zones.size());
      rep.zone_vertices = 0;
      for (auto& [r, zone] : zones) {
        rigid[static_cast<std::size_t>(r)] = detail::rigid_zone(zone, s) ? 1 : 0;
        rep.zone_vertices += static_cast<int>(zone.size());
      }
      hits = detail::detect(P, pr, f, skip, s, root_of, rigid, rep);
    }
  }
  t1 = seconds_now();
  rep.zone_seconds = t1 - t0;
  rep.seconds = t1 - t_start;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!v[i].allFinite()) raise<step_error>("resolve_contacts: non-finite velocity at vertex ", i);
  return rep;
}

/// The pairs of an intersecting configuration as point-triangle and edge-edge pairs to skip, and the
/// first one named, e.g. "triangles 3 and 17" (CGAL only).
#if defined(ANYDIM_HAS_CGAL)
template <int = 0>
std::string initial_intersections(const Primitives& P, std::span<const Vec3> x, const CollisionFilter& f,
                                  PairSkip* skip) {
  const IntersectionReport rep = count_intersections(P, x, f);
  if (rep.count() == 0) return {};
  auto point_of = [&](int vert) {
    const auto it = std::lower_bound(P.points.begin(), P.points.end(), vert);
    return static_cast<int>(it - P.points.begin());
  };
  std::unordered_map<std::uint64_t, int> edge_id;
  for (std::size_t e = 0; e < P.edges.size(); ++e)
    edge_id[PairSkip::key(P.edges[e][0], P.edges[e][1])] = static_cast<int>(e);
  auto tri_edges = [&](int t) {
    const auto& v = P.triangles[static_cast<std::size_t>(t)];
    std::array<int, 3> e{};
    for (int k = 0; k < 3; ++k) {
      const int a = v[static_cast<std::size_t>(k)], b = v[static_cast<std::size_t>((k + 1) % 3)];
      e[static_cast<std::size_t>(k)] = edge_id.at(PairSkip::key(std::min(a, b), std::max(a, b)));
    }
    return e;
  };
  auto ee = [&](int a, int b) { skip->edge_edge.insert(PairSkip::key(std::min(a, b), std::max(a, b))); };
  using K = IntersectingPair::Kind;
  if (skip)
    for (const auto& p : rep.pairs) {
      if (p.kind == K::triangle_triangle) {
        for (int q : P.triangles[static_cast<std::size_t>(p.a)])
          skip->point_triangle.insert(PairSkip::key(point_of(q), p.b));
        for (int q : P.triangles[static_cast<std::size_t>(p.b)])
          skip->point_triangle.insert(PairSkip::key(point_of(q), p.a));
        for (int a : tri_edges(p.a))
          for (int b : tri_edges(p.b))
            ee(a, b);
      } else if (p.kind == K::rod_triangle) {
        for (int q : P.edges[static_cast<std::size_t>(p.a)])
          skip->point_triangle.insert(PairSkip::key(point_of(q), p.b));
        for (int b : tri_edges(p.b))
          ee(p.a, b);
      } else {
        ee(p.a, p.b);
      }
    }
  const auto& p = rep.pairs.front();
  const char* kind = p.kind == K::triangle_triangle ? "triangles "
                     : p.kind == K::rod_triangle    ? "rod edge "
                                                    : "rod edges ";
  return std::string(kind) + std::to_string(p.a) + (p.kind == K::rod_triangle ? " and triangle " : " and ") +
         std::to_string(p.b) + " (" + std::to_string(rep.count()) + " intersecting pairs)";
}
#endif

/// The Bridson et al. 2002 response as a ContactStage over the integrator's DOF vectors (stage.hpp):
/// positions are the first 3 * vertex_count DOFs, masses the lumped masses of the model (a vertex
/// with a fixed DOF or a non-positive mass has infinite mass).
template <int = 0>
class BridsonContactStage final : public ContactStage {
public:
  BridsonContactStage(Primitives P, const Eigen::VectorXd& mass, ContactOptions o)
      : P_(std::move(P)), o_(std::move(o)) {
    check_contact_options(o_, P_);
    if (mass.size() < 3 * P_.vertex_count)
      raise<input_error>("make_contact: ", mass.size(), " masses for ", P_.vertex_count, " vertices");
    mass_.resize(static_cast<std::size_t>(P_.vertex_count));
    for (int i = 0; i < P_.vertex_count; ++i)
      mass_[static_cast<std::size_t>(i)] = mass[3 * i];
  }
  [[nodiscard]] const Primitives& primitives() const { return P_; }
  [[nodiscard]] ContactOptions& options() { return o_; }
  [[nodiscard]] const PairSkip& skipped() const { return skip_; }

  /// Checkpoint state: [first call done (0 / 1), n_pt, n_ee, the n_pt excluded point-triangle keys,
  /// the n_ee excluded edge-edge keys] (keys ascending; PairSkip::key).
  [[nodiscard]] std::vector<std::uint64_t> save_state() const override {
    std::vector<std::uint64_t> pt(skip_.point_triangle.begin(), skip_.point_triangle.end());
    std::vector<std::uint64_t> ee(skip_.edge_edge.begin(), skip_.edge_edge.end());
    std::sort(pt.begin(), pt.end());
    std::sort(ee.begin(), ee.end());
    std::vector<std::uint64_t> w{checked_ ? 1u : 0u, pt.size(), ee.size()};
    w.insert(w.end(), pt.begin(), pt.end());
    w.insert(w.end(), ee.begin(), ee.end());
    return w;
  }
  void load_state(std::span<const std::uint64_t> w) override {
    if (w.size() < 3 || w[0] > 1 || w[1] > w.size() || w[2] > w.size() || 3 + w[1] + w[2] != w.size())
      raise<input_error>("BridsonContactStage::load_state: ", w.size(),
                         " words do not hold a contact state (flag, counts, excluded pairs)");
    PairSkip skip;
    skip.point_triangle.insert(w.begin() + 3, w.begin() + 3 + static_cast<std::ptrdiff_t>(w[1]));
    skip.edge_edge.insert(w.begin() + 3 + static_cast<std::ptrdiff_t>(w[1]), w.end());
    skip_ = std::move(skip);
    checked_ = w[0] == 1;
  }

  ContactReport apply(const Eigen::VectorXd& q0, Eigen::VectorXd& v, const std::vector<char>& fixed,
                      double h) override {
    const int nv = P_.vertex_count;
    if (q0.size() < 3 * nv || v.size() != q0.size() || static_cast<Eigen::Index>(fixed.size()) != q0.size())
      raise<input_error>("ContactStage::apply: ", q0.size(), " DOFs, ", v.size(), " velocities, ",
                         fixed.size(), " fixed flags for ", nv, " vertices");
    std::vector<Vec3> x0(static_cast<std::size_t>(nv)), vel(static_cast<std::size_t>(nv));
    std::vector<double> w(static_cast<std::size_t>(nv));
    for (int i = 0; i < nv; ++i) {
      const auto k = static_cast<std::size_t>(i);
      x0[k] = q0.segment<3>(3 * i);
      vel[k] = v.segment<3>(3 * i);
      const bool fx = fixed[3 * k] || fixed[3 * k + 1] || fixed[3 * k + 2];
      w[k] = (fx || !(mass_[k] > 0)) ? 0.0 : 1.0 / mass_[k];
    }
    if (!checked_) {
      CollisionFilter f = o_.filter;
      f.self_contact = o_.self_contact;
#if defined(ANYDIM_HAS_CGAL)
      if (o_.check_initial_intersections || o_.ignore_initial_intersections) {
        const std::string first =
            initial_intersections(P_, x0, f, o_.ignore_initial_intersections ? &skip_ : nullptr);
        if (!first.empty() && !o_.ignore_initial_intersections)
          raise<input_error>("contact: the start state intersects: ", first,
                             " (ContactOptions::ignore_initial_intersections excludes such pairs)");
      }
#endif
      if (o_.ignore_initial_proximity)
        (void)detail::exclude_proximity(P_, x0, detail::PairRules(P_, o_), f, skip_);
      checked_ = true;
    }
    ContactReport rep =
        resolve_contacts(P_, o_, x0, vel, w, h, skip_, o_.reuse_broad_phase ? &cache_ : nullptr);
    for (int i = 0; i < nv; ++i)
      for (int c = 0; c < 3; ++c)
        if (!fixed[static_cast<std::size_t>(3 * i + c)]) v[3 * i + c] = vel[static_cast<std::size_t>(i)][c];
    return rep;
  }

private:
  Primitives P_;
  ContactOptions o_;
  std::vector<double> mass_;
  PairSkip skip_;
  BroadPhaseCache cache_; // the broad phase's trees, refitted step to step (same candidates)
  bool checked_ = false;
};
using BridsonContact = BridsonContactStage<>;

/// The contact stage of a model on primitives P with lumped masses `mass` (ElasticModel::mass()).
template <int = 0>
std::shared_ptr<BridsonContact> make_contact(Primitives P, const Eigen::VectorXd& mass,
                                             ContactOptions o = {}) {
  return std::make_shared<BridsonContact>(std::move(P), mass, std::move(o));
}
/// The contact stage of a model built from the mesh c (primitives_from_complex).
template <int = 0>
std::shared_ptr<BridsonContact> make_contact(const SimplicialComplex& c, const Eigen::VectorXd& mass,
                                             ContactOptions o = {}, double default_rod_radius = 0) {
  return make_contact(primitives_from_complex(c, default_rod_radius), mass, std::move(o));
}

} // namespace anydim::contact
