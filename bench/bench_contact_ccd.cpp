// Narrow-phase CCD (contact/ccd.hpp): conservative tight-inclusion CCD (Wang, Ferguson, Schneider, Jiang,
// Attene and Panozzo 2021, "A Large Scale Benchmark and an Inclusion-Based Algorithm for Continuous
// Collision Detection") against the classic floating-point cubic CCD (Provot 1997, "Collision and
// self-collision handling in cloth model dedicated to design garments"; Bridson, Fedkiw and Anderson
// 2002): solve the coplanarity cubic for its roots in [0, 1] and accept the first root at which the
// point-triangle / edge-edge distance is within the same tolerance (1e-6).
// Query families, each with exactly known answers (dyadic coordinates, exact constructions):
//   generic   : a vertex (edge) passes through a known point of the triangle (edge) at t* = k/64;
//   near-miss : distance >= 2^-10 at all times (rigid motion plus a relative motion in a plane at that
//               height, or crossing the plane beside an edge), rotated by a generic rotation;
//   parallel  : exactly parallel edges in one plane sliding onto each other (contact at t*), and
//               exactly parallel edges at height 2^-10 sliding past (no contact);
//   collinear : edges on one line at t* (contact along a segment), and a vertex sliding in the
//               triangle's plane into it (coplanar motion: the cubic is identically zero).
// Columns: queries/s of each method measured interleaved (alternating rounds over the same queries,
// best of --reps), their ratio, and each method's false negatives (no hit on a positive), late answers
// (toi after a known contact time: not conservative) and false positives (a hit on a true negative). The
// cubic baseline misses collisions: that is the comparison. Single thread.
#include <anydim/contact/ccd.hpp>
#include <anydim/contact/distance.hpp>

#include "harness.hpp"

#include <array>
#include <Eigen/Geometry>
#include <random>

using namespace anydim;
using namespace anydim::contact;

namespace {

struct Query {
  std::array<Vec3, 4> x0, x1; // VF: p, a, b, c; EE: p0, p1, q0, q1
  bool ee = false;
  bool positive = false;
  double t_first = 1; // positives: a contact time, so the first contact is no later (toi must be <= it)
};

struct Answer {
  bool hit;
  double toi;
};

Answer tight_inclusion(const Query& q) {
  const auto r =
      q.ee ? edge_edge_ccd(q.x0[0], q.x0[1], q.x0[2], q.x0[3], q.x1[0], q.x1[1], q.x1[2], q.x1[3])
           : vertex_face_ccd(q.x0[0], q.x0[1], q.x0[2], q.x0[3], q.x1[0], q.x1[1], q.x1[2], q.x1[3]);
  return {r.hit, r.toi};
}

// ---- the classic cubic baseline ------------------------------------------------------------------

/// Coefficients of det(A + t dA, B + t dB, C + t dC) = c0 + c1 t + c2 t^2 + c3 t^3.
std::array<double, 4> cubic(const Vec3& A, const Vec3& dA, const Vec3& B, const Vec3& dB, const Vec3& C,
                            const Vec3& dC) {
  return {A.dot(B.cross(C)), dA.dot(B.cross(C)) + A.dot(dB.cross(C)) + A.dot(B.cross(dC)),
          A.dot(dB.cross(dC)) + dA.dot(B.cross(dC)) + dA.dot(dB.cross(C)), dA.dot(dB.cross(dC))};
}

double eval(const std::array<double, 4>& c, double t) {
  return ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
}

/// Roots of the cubic in [0, 1], increasing: split [0, 1] at the derivative's real roots, then
/// bisect every monotone piece whose ends change sign (or hit zero exactly).
int cubic_roots(const std::array<double, 4>& c, double (&roots)[3]) {
  double cuts[4] = {0, 0, 0, 0};
  int nc = 0;
  cuts[nc++] = 0;
  const double a = 3 * c[3], b = 2 * c[2], cc = c[1]; // derivative a t^2 + b t + cc
  double crit[2];
  int ncrit = 0;
  if (a != 0) {
    const double disc = b * b - 4 * a * cc;
    if (disc >= 0) {
      const double s = std::sqrt(disc);
      crit[ncrit++] = (-b - s) / (2 * a);
      crit[ncrit++] = (-b + s) / (2 * a);
      if (crit[0] > crit[1]) std::swap(crit[0], crit[1]);
    }
  } else if (b != 0) {
    crit[ncrit++] = -cc / b;
  }
  for (int i = 0; i < ncrit; ++i)
    if (crit[i] > 0 && crit[i] < 1) cuts[nc++] = crit[i];
  cuts[nc++] = 1;
  int n = 0;
  for (int i = 0; i + 1 < nc && n < 3; ++i) {
    double lo = cuts[i], hi = cuts[i + 1], flo = eval(c, lo), fhi = eval(c, hi);
    if (flo == 0) {
      if (n == 0 || roots[n - 1] != lo) roots[n++] = lo;
      continue;
    }
    if (fhi == 0) {
      if (i + 2 == nc) roots[n++] = hi;
      continue;
    }
    if ((flo < 0) == (fhi < 0)) continue;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi), fm = eval(c, mid);
      if ((fm < 0) == (flo < 0)) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
      }
    }
    roots[n++] = 0.5 * (lo + hi);
  }
  return n;
}

Answer cubic_ccd(const Query& q) {
  constexpr double tolerance = 1e-6; // the same distance tolerance as the tight-inclusion default
  std::array<Vec3, 4> d;
  for (std::size_t i = 0; i < 4; ++i)
    d[i] = q.x1[i] - q.x0[i];
  const std::size_t o = q.ee ? 0 : 1; // coplanarity of (x_j - x_o) for the three other points
  std::array<Vec3, 3> A, dA;
  std::size_t k = 0;
  for (std::size_t i = 0; i < 4; ++i)
    if (i != o) {
      A[k] = q.x0[i] - q.x0[o];
      dA[k] = d[i] - d[o];
      ++k;
    }
  const auto c = cubic(A[0], dA[0], A[1], dA[1], A[2], dA[2]);
  double roots[3];
  const int n = cubic_roots(c, roots);
  for (int r = 0; r < n; ++r) {
    const double t = roots[r];
    std::array<Vec3, 4> x;
    for (std::size_t i = 0; i < 4; ++i)
      x[i] = q.x0[i] + t * d[i];
    const double d2 = q.ee ? edge_edge_distance(x[0], x[1], x[2], x[3]).d2
                           : point_triangle_distance(x[0], x[1], x[2], x[3]).d2;
    if (d2 <= tolerance * tolerance) return {true, t};
  }
  return {false, 1};
}

// ---- query families ------------------------------------------------------------------------------

struct Dyadic {
  std::mt19937_64 g;
  explicit Dyadic(unsigned seed) : g(seed) {}
  double coord(int range = 256) { return double(std::uniform_int_distribution<int>(-range, range)(g)) / 64; }
  Vec3 vec(int range = 256) { return {coord(range), coord(range), coord(range)}; }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); }
  double time() { return integer(0, 64) / 64.0; }
};

/// Vertex i at x_star at time t_star with velocity v (exact for dyadic data).
void place(Query& q, std::size_t i, const Vec3& x_star, const Vec3& v, double t_star) {
  q.x0[i] = x_star - t_star * v;
  q.x1[i] = x_star + (1 - t_star) * v;
}

void rotate(Query& q, const Mat3& rot) {
  for (std::size_t i = 0; i < 4; ++i) {
    q.x0[i] = rot * q.x0[i];
    q.x1[i] = rot * q.x1[i];
  }
}

/// A query known to collide at a random dyadic time; odd m are edge-edge.
Query positive_query(Dyadic& r, int m) {
  Query q;
  q.ee = m % 2 == 1;
  q.positive = true;
  q.t_first = r.time();
  return q;
}

std::vector<Query> generic(Dyadic& r, int n) {
  std::vector<Query> qs;
  for (int m = 0; m < n; ++m) {
    Query q = positive_query(r, m);
    std::array<Vec3, 4> xs;
    if (!q.ee) {
      const Vec3 a = r.vec(), b = r.vec(), c = r.vec();
      const int i = r.integer(1, 14), j = r.integer(1, 15 - i);
      xs = {(16 - i - j) / 16.0 * a + i / 16.0 * b + j / 16.0 * c, a, b, c};
    } else {
      const Vec3 p0 = r.vec(), p1 = r.vec(), D = r.vec();
      const Vec3 X = p0 + r.integer(1, 15) / 16.0 * (p1 - p0);
      const double w = r.integer(1, 15) / 16.0;
      xs = {p0, p1, X - w * D, X + (1 - w) * D};
    }
    for (std::size_t i = 0; i < 4; ++i)
      place(q, i, xs[i], r.vec(), q.t_first);
    qs.push_back(q);
  }
  return qs;
}

std::vector<Query> near_miss(Dyadic& r, int n, const Mat3& rot) {
  const double gap = 0x1p-10; // 1e-3: far above the tightness bound, so any hit is a false positive
  std::vector<Query> qs;
  for (int m = 0; m < n; ++m) {
    Query q;
    q.ee = m % 2 == 1;
    const double t_star = r.time();
    const Vec3 V = r.vec();
    std::array<Vec3, 4> xs, vs{V, V, V, V};
    const double z0 = r.coord();
    if (!q.ee) {
      const Vec3 a(r.coord(), r.coord(), z0);
      const double len = r.integer(8, 128) / 64.0, h = r.integer(8, 128) / 64.0;
      const Vec3 b = a + Vec3(len, 0, 0), c = a + Vec3(r.coord(), h, 0);
      if (m % 4 == 0) { // parallel to the plane at height gap
        xs = {Vec3(r.coord(), r.coord(), z0 + gap), a, b, c};
        vs[0] += Vec3(r.coord(), r.coord(), 0);
      } else { // crossing the plane at gap outside edge ab
        xs = {a + Vec3(r.integer(1, 15) / 16.0 * len, -gap, 0), a, b, c};
        vs[0] += Vec3(0, 0, r.coord() + (r.integer(0, 1) ? 8 : -8));
      }
    } else {
      const Vec3 p0(r.coord(), r.coord(), z0), p1(r.coord(), r.coord(), z0);
      const Vec3 q0(r.coord(), r.coord(), z0 + gap), q1(r.coord(), r.coord(), z0 + gap);
      xs = {p0, p1, q0, q1};
      const Vec3 W(r.coord(), r.coord(), 0);
      vs[2] += W;
      vs[3] += W;
    }
    for (std::size_t i = 0; i < 4; ++i)
      place(q, i, xs[i], vs[i], t_star);
    rotate(q, rot); // rounding moves points by ~1e-14, far below the gap: still true negatives
    qs.push_back(q);
  }
  return qs;
}

/// Exactly parallel edges: coplanar ones sliding onto each other (contact at t*: the edges meet at
/// t* with an overlap), and ones at height gap sliding past (no contact).
std::vector<Query> parallel(Dyadic& r, int n) {
  const double gap = 0x1p-10;
  std::vector<Query> qs;
  for (int m = 0; m < n; ++m) {
    Query q;
    q.ee = true;
    q.positive = m % 2 == 0;
    const double t_star = r.time();
    const double z0 = r.coord();
    const Vec3 p0(r.coord(), r.coord(), z0), e(r.coord() + 5, r.coord(), 0); // |e_x| >= 1 (non-degenerate)
    const Vec3 p1 = p0 + e;
    // The second edge overlaps [p0, p1] on the same line at t* (positives) or lies gap above it.
    const Vec3 q0 = p0 + r.integer(1, 7) / 16.0 * e + Vec3(0, 0, q.positive ? 0 : gap), q1 = q0 + e;
    const Vec3 V = r.vec(), W(r.coord(), r.coord(), 0); // common motion, in-plane relative motion
    const std::array<Vec3, 4> xs{p0, p1, q0, q1}, vs{V, V, V + W, V + W};
    for (std::size_t i = 0; i < 4; ++i)
      place(q, i, xs[i], vs[i], t_star);
    // Positives are in contact at t* (earlier too when W is parallel to e): t* bounds the first contact.
    q.t_first = t_star;
    qs.push_back(q);
  }
  return qs;
}

/// Edges on one line at t* (the second edge's direction parallel to the first: contact along a
/// segment), and a vertex moving inside the triangle's plane into the triangle (the coplanarity cubic
/// is identically zero).
std::vector<Query> collinear(Dyadic& r, int n) {
  std::vector<Query> qs;
  for (int m = 0; m < n; ++m) {
    Query q = positive_query(r, m);
    std::array<Vec3, 4> xs, vs;
    if (q.ee) {
      const Vec3 p0 = r.vec(), p1 = r.vec();
      const Vec3 X = p0 + r.integer(0, 16) / 16.0 * (p1 - p0);
      const Vec3 D = double(r.integer(1, 4)) / 4 * (p1 - p0);
      const double w = r.integer(0, 16) / 16.0;
      xs = {p0, p1, X - w * D, X + (1 - w) * D};
      for (auto& v : vs)
        v = r.vec();
    } else {
      const double z0 = r.coord();
      const Vec3 a(r.coord(), r.coord(), z0), b(r.coord(), r.coord(), z0), c(r.coord(), r.coord(), z0);
      const int i = r.integer(1, 14), j = r.integer(1, 15 - i);
      xs = {(16 - i - j) / 16.0 * a + i / 16.0 * b + j / 16.0 * c, a, b, c};
      for (auto& v : vs)
        v = Vec3(r.coord(), r.coord(), 0); // in-plane motion: all four points stay in z = z0
    }
    for (std::size_t i = 0; i < 4; ++i)
      place(q, i, xs[i], vs[i], q.t_first);
    // Contact at t* (maybe earlier: coplanar motion): t* bounds the first contact from above.
    qs.push_back(q);
  }
  return qs;
}

struct Errors {
  long false_negatives = 0, late = 0, false_positives = 0;
};

template <class F>
Errors errors(const std::vector<Query>& qs, F&& ccd) {
  Errors e;
  for (const auto& q : qs) {
    const Answer a = ccd(q);
    if (q.positive && !a.hit) ++e.false_negatives;
    if (q.positive && a.hit && a.toi > q.t_first) ++e.late;
    if (!q.positive && a.hit) ++e.false_positives;
  }
  return e;
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_contact_ccd");
  bench::Results res(args);
  const int n = args.quick ? 2000 : 20000;
  Dyadic r(20210607);
  const Mat3 rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<std::pair<std::string, std::vector<Query>>> families = {
      {"generic", generic(r, n)},
      {"near_miss", near_miss(r, n, rot)},
      {"parallel", parallel(r, n)},
      {"collinear", collinear(r, n)}};
  std::printf(
      "CCD: %d queries per family (half vertex-face, half edge-edge except parallel), tolerance 1e-6\n", n);
  bench::Table t({"family", "positives", "TI q/s", "cubic q/s", "TI / cubic time", "TI FN", "TI late",
                  "TI FP", "cubic FN", "cubic late", "cubic FP"});
  for (const auto& family : families) {
    const std::string& name = family.first;
    const std::vector<Query>& qs = family.second;
    long positives = 0;
    for (const auto& q : qs)
      positives += q.positive ? 1 : 0;
    // Interleaved timing: alternate one round of each method, best of reps rounds each.
    double best_ti = std::numeric_limits<double>::infinity(), best_cubic = best_ti, sink = 0;
    for (int rep = 0; rep < std::max(1, args.reps) + 1; ++rep) { // the first round warms up
      const double ti = bench::best_of(
          1,
          [&] {
            for (const auto& q : qs)
              sink += tight_inclusion(q).toi;
          },
          false);
      const double cu = bench::best_of(
          1,
          [&] {
            for (const auto& q : qs)
              sink += cubic_ccd(q).toi;
          },
          false);
      if (rep > 0) {
        best_ti = std::min(best_ti, ti);
        best_cubic = std::min(best_cubic, cu);
      }
    }
    const double qps_ti = static_cast<double>(qs.size()) / best_ti,
                 qps_cubic = static_cast<double>(qs.size()) / best_cubic;
    const Errors e_ti = errors(qs, tight_inclusion), e_cubic = errors(qs, cubic_ccd);
    t.row({name, std::to_string(positives), bench::fmt(qps_ti, "%.3g"), bench::fmt(qps_cubic, "%.3g"),
           bench::fmt(best_ti / best_cubic, "%.2f"), std::to_string(e_ti.false_negatives),
           std::to_string(e_ti.late), std::to_string(e_ti.false_positives),
           std::to_string(e_cubic.false_negatives), std::to_string(e_cubic.late),
           std::to_string(e_cubic.false_positives)});
    res.set(name + "_queries", static_cast<double>(qs.size()));
    res.set(name + "_positives", static_cast<double>(positives));
    res.set(name + "_ti_queries_per_s", qps_ti);
    res.set(name + "_cubic_queries_per_s", qps_cubic);
    res.set(name + "_ti_over_cubic_time", best_ti / best_cubic);
    res.set(name + "_ti_false_negatives", static_cast<double>(e_ti.false_negatives));
    res.set(name + "_ti_late", static_cast<double>(e_ti.late));
    res.set(name + "_ti_false_positives", static_cast<double>(e_ti.false_positives));
    res.set(name + "_cubic_false_negatives", static_cast<double>(e_cubic.false_negatives));
    res.set(name + "_cubic_late", static_cast<double>(e_cubic.late));
    res.set(name + "_cubic_false_positives", static_cast<double>(e_cubic.false_positives));
    if (sink == -1) std::printf(" ");
  }
  t.print();
  res.write();
  return 0;
}
