// The hinge stiffness scaling k_e = D |e|^2 / A_e (hinge.hpp) reproduces the Kirchhoff plate energy
// 1/2 D kappa^2 per area of a cylindrical bend on regular meshes.
#include <anydim/elastic/hinge.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <vector>

using namespace anydim;

namespace {
struct PlanarMesh {
  std::vector<Vec3> x;
  std::vector<std::array<int, 3>> triangles;
};
/// Equilateral triangles of side a, n x n vertices.
PlanarMesh equilateral(int n, double a) {
  PlanarMesh m;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      m.x.emplace_back(a * (i + 0.5 * (j % 2)), a * j * std::sqrt(3.0) / 2.0, 0.0);
  auto id = [&](int i, int j) { return j * n + i; };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      if (j % 2 == 0) {
        m.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        m.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      }
    }
  return m;
}
/// Axis-aligned right triangles (square cells of side a cut along one diagonal), n x n vertices.
PlanarMesh right_triangles(int n, double a) {
  PlanarMesh m;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      m.x.emplace_back(a * i, a * j, 0.0);
  auto id = [&](int i, int j) { return j * n + i; };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}
/// Ratio of the discrete hinge energy density to 1/2 D kappa^2 when the planar mesh is wrapped onto
/// a cylinder of curvature kappa bending along the in-plane direction at angle phi. Hinges are
/// grouped by edge direction; the lattice density weighs each direction class equally (as in the
/// infinite lattice), which removes the boundary's uneven class counts.
double density_ratio(const PlanarMesh& m, double kappa, double phi) {
  const double D = 1.0;
  const Vec3 d(std::cos(phi), std::sin(phi), 0.0), w(-std::sin(phi), std::cos(phi), 0.0);
  std::vector<Vec3> X(m.x.size());
  const double R = 1.0 / kappa;
  for (std::size_t k = 0; k < m.x.size(); ++k) {
    const double s = m.x[k].dot(d), t = m.x[k].dot(w);
    X[k] = R * std::sin(s / R) * d + t * w + R * (1.0 - std::cos(s / R)) * Vec3::UnitZ();
  }
  HingeBending hb;
  const auto hinges = find_hinges(m.triangles);
  std::vector<double> owned;
  for (const auto& h : hinges) {
    const std::array<Vec3, 4> rest{m.x[static_cast<std::size_t>(h[0])], m.x[static_cast<std::size_t>(h[1])],
                                   m.x[static_cast<std::size_t>(h[2])], m.x[static_cast<std::size_t>(h[3])]};
    const double A = 0.5 * ((rest[1] - rest[0]).cross(rest[2] - rest[0]).norm() +
                            (rest[1] - rest[0]).cross(rest[3] - rest[0]).norm());
    hb.add(h, rest, HingeBending::stiffness(D, (rest[1] - rest[0]).norm(), A));
    owned.push_back(A / 3.0);
  }
  Eigen::VectorXd q(static_cast<Eigen::Index>(3 * X.size()));
  for (std::size_t k = 0; k < X.size(); ++k)
    q.segment<3>(static_cast<Eigen::Index>(3 * k)) = X[k];
  const Configuration c(q, DofLayout{static_cast<int>(X.size()), 0});
  struct Class {
    double energy = 0.0, area = 0.0;
    int count = 0;
  };
  std::map<long, Class> classes; // edge direction in multiples of 15 degrees
  for (std::size_t i = 0; i < hb.size(); ++i) {
    LocalEnergy<12> out;
    hb.evaluate(i, c, EvalRequest{EvalOrder::value, HessianProjection::none}, out);
    const auto& h = hinges[i];
    const Vec3 dir = m.x[static_cast<std::size_t>(h[1])] - m.x[static_cast<std::size_t>(h[0])];
    double ang = std::atan2(dir.y(), dir.x());
    if (ang < 0) ang += std::numbers::pi;
    Class& k = classes[std::lround(ang / (std::numbers::pi / 12)) % 12];
    k.energy += out.value;
    k.area += owned[i];
    ++k.count;
  }
  double E = 0.0, A = 0.0;
  for (const auto& [dir, k] : classes) {
    E += k.energy / k.count;
    A += k.area / k.count;
  }
  return E / A / (0.5 * D * kappa * kappa);
}
} // namespace

TEST_CASE(
    "hinge scaling: cylindrical bending of the equilateral mesh has the plate energy in every direction") {
  // kappa a = 0.01: the small-angle error of the discrete dihedral angles is O((kappa a)^2) = 1e-4.
  const auto m = equilateral(30, 0.01);
  for (double deg : {0.0, 17.0, 45.0, 90.0, 133.0}) {
    const double r = density_ratio(m, 1.0, deg * std::numbers::pi / 180.0);
    MESSAGE("equilateral, bending direction " << deg << " deg: energy / (1/2 D kappa^2) = " << r);
    CHECK(std::abs(r - 1.0) < 1e-3);
  }
}

TEST_CASE("hinge scaling: axis-aligned cylindrical bending of the right-triangle grid has the plate energy") {
  const auto m = right_triangles(30, 0.01);
  for (double deg : {0.0, 90.0}) {
    const double r = density_ratio(m, 1.0, deg * std::numbers::pi / 180.0);
    MESSAGE("right triangles, bending direction " << deg << " deg: ratio " << r);
    CHECK(std::abs(r - 1.0) < 1e-3);
  }
  // Off-axis bending of this grid is mesh dependent (the hinge model's known anisotropy): bending
  // across the cut diagonals counts them as extra folds, 3x the plate energy, along them 1x.
  CHECK(density_ratio(m, 1.0, std::numbers::pi / 4) == doctest::Approx(3.0).epsilon(1e-3));
  CHECK(density_ratio(m, 1.0, 3 * std::numbers::pi / 4) == doctest::Approx(1.0).epsilon(1e-3));
}
