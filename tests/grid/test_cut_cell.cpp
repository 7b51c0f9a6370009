// Cut-cell geometry from node-based level sets (thesis ch. 10, eq. 9.9-9.10): fractions in [0, 1],
// exactness for planes, 2nd-order convergence of fluid volume, the divergence theorem per cut cell,
// and robustness for tiny fractions and solids thinner than a cell.
#include <anydim/grid/cut_cell.hpp>
#include <anydim/grid/level_set_shapes.hpp>

#include <doctest/doctest.h>

#include "../support/dim.hpp"
#include <cmath>
#include <numbers>
#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
Lattice<D> unit_box(int n) {
  IVec<D> c{};
  c.fill(n);
  return Lattice<D>(c, 1.0 / n);
}
/// Least-squares slope of log(err) over log(h).
double fitted_order(const std::vector<double>& h, const std::vector<double>& e) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(h.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double x = std::log(h[k]), y = std::log(e[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}
template <int D>
double ball_volume(double r) {
  return D == 2 ? std::numbers::pi * r * r : 4.0 / 3.0 * std::numbers::pi * r * r * r;
}
template <int D>
double ball_area(double r) {
  return D == 2 ? 2 * std::numbers::pi * r : 4.0 * std::numbers::pi * r * r;
}
/// Max over cells of |A_s n_s - sum_faces (1 - W_f) h^{D-1} n_f| (divergence theorem).
template <int D>
double divergence_theorem_defect(const CutCellGeometry<D>& g) {
  double worst = 0.0;
  const double A = std::pow(g.lattice().h(), D - 1);
  g.cell_fractions()[0].for_each([&](const IVec<D>& i) {
    Vec<D> s = Vec<D>::Zero();
    for (int a = 0; a < D; ++a) {
      IVec<D> j = i;
      ++j[a];
      s[a] += (1.0 - g.face_fraction(a, j)) * A; // outward normal +e_a
      s[a] -= (1.0 - g.face_fraction(a, i)) * A; // outward normal -e_a
    }
    worst = std::max(worst, (g.solid_area_vector(i) - s).norm());
  });
  return worst;
}
template <int D>
bool all_fractions_valid(const CutCellGeometry<D>& g) {
  bool ok = true;
  auto check = [&](const Field<D>& f) {
    f.for_each([&](const IVec<D>& i) { ok = ok && std::isfinite(f(i)) && f(i) >= 0.0 && f(i) <= 1.0; });
  };
  for (int c = 0; c < FaceField<D>::components; ++c)
    check(g.face_fractions()[c]);
  for (int c = 0; c < Form<D, 1>::components; ++c)
    check(g.edge_fractions()[c]);
  check(g.cell_fractions()[0]);
  g.cell_fractions()[0].for_each([&](const IVec<D>& i) { ok = ok && std::isfinite(g.solid_area(i)); });
  return ok;
}
} // namespace

TEST_CASE_TEMPLATE("cut cells are exact for a planar interface", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  // Solid below x_{D-1} = 0.37 + 0.1 x_0 (+ 0.05 x_1): linear on every edge and cell.
  Vec<D> n = Vec<D>::Zero();
  n[D - 1] = 1.0;
  n[0] = -0.1;
  double mean_height = 0.37 + 0.05;
  if constexpr (D == 3) {
    n[1] = -0.05;
    mean_height += 0.025;
  }
  const double len = n.norm();
  const auto lat = unit_box<D>(10);
  const auto ls = NodeLevelSet<D>::sample(lat, HalfSpace<D>(n, 0.37 / len)); // n.x/|n| = 0.37/|n|
  const CutCellGeometry<D> g(ls);
  CHECK(all_fractions_valid(g));
  // The fluid volume is 1 - mean height of the plane; the reconstruction is exact up to round-off.
  CHECK(g.fluid_volume() == doctest::Approx(1.0 - mean_height).epsilon(1e-13));
  // The solid surface is the plane's graph: total area sqrt(1 + |grad height|^2) = |n|, normal n/|n|
  // pointing into the solid (-n).
  double area = 0.0;
  Vec<D> normal_error = Vec<D>::Zero();
  g.cell_fractions()[0].for_each([&](const IVec<D>& i) {
    area += g.solid_area(i);
    if (g.solid_area(i) > 1e-14)
      normal_error = normal_error.cwiseMax((g.solid_normal(i) + n / len).cwiseAbs());
  });
  CHECK(area == doctest::Approx(len).epsilon(1e-12));
  CHECK(normal_error.maxCoeff() < 1e-12);
  CHECK(divergence_theorem_defect(g) < 1e-14);
}

TEST_CASE_TEMPLATE("fluid volume of a ball's exterior converges at second order", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const double r = 0.3;
  Vec<D> c = Vec<D>::Constant(0.5);
  c[0] += 0.0123; // off-grid centre: no lucky alignment
  const Sphere<D> s(c, r);
  std::vector<double> hs, errs, area_errs;
  const std::vector<int> res = D == 2 ? std::vector<int>{16, 32, 64} : std::vector<int>{8, 16, 32};
  for (int n : res) {
    const auto lat = unit_box<D>(n);
    const auto ls = NodeLevelSet<D>::sample(lat, s);
    const CutCellGeometry<D> g(ls);
    REQUIRE(all_fractions_valid(g));
    hs.push_back(lat.h());
    errs.push_back(std::abs(g.fluid_volume() - (1.0 - ball_volume<D>(r))));
    double area = 0.0;
    g.cell_fractions()[0].for_each([&](const IVec<D>& i) { area += g.solid_area(i); });
    area_errs.push_back(std::abs(area - ball_area<D>(r)));
    // the divergence theorem holds cell by cell to round-off (h^{D-1} scale, 64 ulps)
    CHECK(divergence_theorem_defect(g) < 64 * 2.2e-16 * std::pow(lat.h(), D - 1));
  }
  const double p = fitted_order(hs, errs);
  MESSAGE("volume errors ", errs[0], " ", errs[1], " ", errs[2], " order ", p);
  CHECK(p > 1.8); // piecewise-planar interface through exact crossings: O(h^2)
  // Surface area of the reconstructed interface (measured 2.0 in 2D and 3D): O(h^2) as well.
  const double pa = fitted_order(hs, area_errs);
  MESSAGE("area errors ", area_errs[0], " ", area_errs[1], " ", area_errs[2], " order ", pa);
  CHECK(pa > 1.8);
  CHECK(errs[2] < 1e-3);
}

TEST_CASE_TEMPLATE("random level sets: fractions in [0,1] and the divergence theorem per cell", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = unit_box<D>(6);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    NodeField<D> phi(lat);
    phi[0].for_each([&](const IVec<D>& i) {
      // mix of O(1) values and values of magnitude 1e-12 (near-degenerate crossings)
      const double v = U(rng);
      phi[0](i) = (trial % 2 == 1 && std::abs(v) < 0.3) ? v * 1e-12 : v;
    });
    const NodeLevelSet<D> ls(phi);
    const CutCellGeometry<D> g(ls);
    CHECK(all_fractions_valid(g));
    CHECK(divergence_theorem_defect(g) < 1e-14); // h^{D-1} <= 1/6; round-off of O(10) operations
    // Per cell: V = 0 when all corners are solid, 1 when all are fluid.
    g.cell_fractions()[0].for_each([&](const IVec<D>& i) {
      const auto corners = detail::kcell_corners<D, D>(ls.values(), all_axes<D>, i);
      bool any_f = false, any_s = false;
      for (double v : corners)
        (v > 0 ? any_f : any_s) = true;
      if (!any_f) CHECK(g.cell_fraction(i) == 0.0);
      if (!any_s) CHECK(g.cell_fraction(i) == 1.0);
      if (any_f && any_s) CHECK(g.solid_area(i) > 0.0);
    });
  }
}

TEST_CASE_TEMPLATE("tiny fractions and solids thinner than a cell stay finite", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = unit_box<D>(8);
  // One fluid node with phi = 1e-12 among solid nodes at -1: fractions of order 1e-12^k.
  NodeField<D> phi(lat, 0, -1.0);
  IVec<D> j{};
  j.fill(4);
  phi[0](j) = 1e-12;
  const NodeLevelSet<D> ls(phi);
  const CutCellGeometry<D> g(ls);
  CHECK(all_fractions_valid(g));
  IVec<D> cell{};
  cell.fill(4);
  const double v = g.cell_fraction(cell);
  // The corner piece is a right simplex with legs t = 1e-12 / (1 + 1e-12): volume t^D / D!.
  const double t = 1e-12 / (1.0 + 1e-12);
  CHECK(v == doctest::Approx(std::pow(t, D) / (D == 2 ? 2.0 : 6.0)).epsilon(1e-9));
  CHECK(g.face_fraction(0, cell) > 0.0); // the face through the fluid node
  CHECK(divergence_theorem_defect(g) < 1e-14);

  // A plate of thickness 0.3 h (thinner than a cell) between nodes: either no node is inside it
  // (invisible to a node-based level set) or one layer is; both give valid fractions.
  for (double z0 : {0.5 + 0.1 / 8, 0.5 - 0.15 / 8}) {
    Vec<D> lo = Vec<D>::Constant(0.2), hi = Vec<D>::Constant(0.8);
    lo[D - 1] = z0;
    hi[D - 1] = z0 + 0.3 / 8;
    const auto lsp = NodeLevelSet<D>::sample(lat, Box<D>(lo, hi));
    const CutCellGeometry<D> gp(lsp);
    CHECK(all_fractions_valid(gp));
    CHECK(divergence_theorem_defect(gp) < 1e-14);
    const bool node_inside = lsp.min_value() <= 0.0;
    CHECK(gp.has_solid() == node_inside);
  }
}

TEST_CASE_TEMPLATE("cut-cell divergence: rigid translation with the solid has zero divergence", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = unit_box<D>(12);
  const auto ls = NodeLevelSet<D>::sample(lat, unite(Sphere<D>(Vec<D>::Constant(0.4), 0.2),
                                                     Box<D>(Vec<D>::Constant(0.55), Vec<D>::Constant(0.8))));
  const CutCellGeometry<D> g(ls);
  REQUIRE(g.cut_cells() > 0);
  const Vec<D> U = Vec<D>::LinSpaced(0.3, -0.7);
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a)
    normal_component(u, a).fill(U[a]);
  // Fluid and solid translate together: sum W h^{D-1} U.n_f + U.A_s n_s = 0 (eq. 9.10, V_s = U.n_s).
  const auto div = cut_cell_divergence<D>(u, g, [&](const Vec<D>&) { return U; });
  CHECK(div[0].max_abs() < 1e-12 / lat.h());
  // Without the V_s term the cut cells see the solid's net flux; full cells see none.
  const auto div0 = cut_cell_divergence<D>(u, g);
  CHECK(div0[0].max_abs() > 1e-3);
  div0[0].for_each([&](const IVec<D>& i) {
    if (g.cell_fraction(i) == 1.0 && g.solid_area(i) == 0.0) CHECK(std::abs(div0[0](i)) < 1e-12);
  });
}
